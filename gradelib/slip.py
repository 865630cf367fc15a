"""Tactile slip: a taxel pad under a growing tangential load, slip detectors judged on a benchmark of episodes,
and a grip-force controller that reacts to them.

Taught in lesson ``09_force_and_impedance_control`` (its slip sections). Forces in newtons, times in seconds; a
reading is the pad's normal and shear force per taxel. The simulation helpers are :mod:`gradelib.control`'s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import as_choice, as_count, as_float_array, as_probability, as_shape, check_work
from .control import _callable, _n_steps, _non_negative, _positive, _seed

__all__ = ["TaxelArray", "slip_episode", "SlipDetector", "RimSlipDetector", "slip_benchmark_episodes", "evaluate_slip_detector",
           "grip_force_controller"]


# ----------------------------------------------------------------------------- tactile slip
@dataclass
class TaxelArray:
    """An ``n x n`` taxel pad under a Hertz-like pressure profile (highest at the centre).

    ``weights`` (n*n,) sum to 1: taxel ``i`` carries ``weights[i] N`` of the normal force ``N``.
    """

    n: int = 5

    def __post_init__(self):
        self.n = as_count(self.n, "n", minimum=2, maximum=100)
        g = np.linspace(-1, 1, self.n)
        r2 = g[:, None] ** 2 + g[None, :] ** 2
        w = np.sqrt(np.clip(1.2 - r2, 0.05, None))
        self.weights = (w / w.sum()).ravel()


def _taxel_shears(L, normal, share, mu):
    """Shear per taxel (rows, taxels) for loads ``L`` (rows,): each taxel takes its share of the load
    up to its limit ``mu n_i``; slipping taxels pass their excess to the stuck ones."""
    cap = mu * normal
    shear = np.minimum(share * L[:, None], cap)
    active = np.ones(len(L), dtype=bool)
    for _ in range(share.size):
        deficit = L - shear.sum(axis=1)
        stuck = shear < cap - 1e-12
        active &= (deficit > 1e-12) & stuck.any(axis=1)
        if not active.any():
            break
        w_stuck = np.where(stuck, share, 0.0)
        denom = np.where(active, w_stuck.sum(axis=1), 1.0)
        grown = np.minimum(cap, shear + deficit[:, None] * w_stuck / denom[:, None])
        shear = np.where(active[:, None] & stuck, grown, shear)
    return shear


def slip_episode(pad: TaxelArray, mu: float, load_rate: float, N0: float, T: float = 2.0, dt: float = 1e-3,
                 noise: float = 0.01, controller=None, seed: int = 0, L_max: float = None):
    """One grasp episode: tangential load ``L(t) = min(load_rate t, L_max)`` on an object held with normal force ``N``.

    Each taxel sees normal ``n_i = w_i N`` and shear ``s_i``; the shears always sum to ``L``. The load
    is spread more evenly than the pressure (``s_i`` proportional to ``w_i^0.3``), so the rim taxels,
    lightly pressed, reach their local limit ``s_i = mu n_i`` first and pass their excess to the
    stuck taxels (incipient slip, spreading inward); gross slip starts when ``L >= mu N``, when no
    taxel is left stuck. ``controller(t, taxels)`` may return a new normal force ``N``
    (grip-force reaction); sensor noise is Gaussian, relative to ``N0`` (standard deviation
    ``noise * N0`` newtons on every reading).

    ``mu``, ``N0`` (N), ``T`` and ``dt`` (s) are positive; ``load_rate`` (N/s), ``noise`` and
    ``L_max`` (N) non-negative; episodes of more than :data:`gradelib.validation.MAX_STEPS` readings
    (steps times taxels) are refused before they start.

    Returns a dict: ``t``, ``N``, ``L``, ``shear`` (n_steps, taxels), ``normal``, ``slip`` (bool per
    step: gross slip), ``onset`` (first gross-slip time or None).
    """
    if not isinstance(pad, TaxelArray):
        raise TypeError(f"pad must be a TaxelArray, got {type(pad).__name__}")
    mu = _positive(mu, "mu")
    load_rate, N0 = _non_negative(load_rate, "load_rate"), _positive(N0, "N0")
    T, dt, noise = _positive(T, "T"), _positive(dt, "dt"), _non_negative(noise, "noise")
    if controller is not None:
        _callable(controller, "controller")
    L_max = None if L_max is None else _non_negative(L_max, "L_max")
    steps = _n_steps(T, dt, per_step=pad.weights.size)
    rng = np.random.default_rng(_seed(seed))
    w = pad.weights
    share = w**0.3 / np.sum(w**0.3)  # the load spreads more evenly than the pressure: rim taxels carry
    t = np.arange(steps) * dt        # more shear per unit normal force and reach their limit first
    L = load_rate * t if L_max is None else np.minimum(load_rate * t, float(L_max))
    sd = noise * N0
    if controller is None:  # the grip never changes: all steps at once (same noise stream as the loop below)
        N = np.full(steps, float(N0))
        normal = np.outer(N, w)
        shear = _taxel_shears(L, normal, share, mu)
        draws = rng.normal(0, sd, (steps, 2, w.size))
        out = {"t": t, "N": N, "L": L, "shear": shear + draws[:, 0], "normal": normal + draws[:, 1], "slip": L >= mu * N}
    else:
        N = float(N0)
        rec = {k: [] for k in ("N", "shear", "normal")}
        for k in range(steps):
            normal = w * N
            shear = _taxel_shears(L[k:k + 1], normal[None, :], share, mu)[0]
            meas_s = shear + rng.normal(0, sd, shear.shape)
            meas_n = normal + rng.normal(0, sd, normal.shape)
            for key, val in zip(rec, (N, meas_s, meas_n)):
                rec[key].append(val)
            N = float(controller(t[k], meas_n, meas_s, N))
        out = {"t": t, "L": L, **{k: np.array(v) for k, v in rec.items()}}
        out["slip"] = out["L"] >= mu * out["N"]
    idx = np.flatnonzero(out["slip"])
    out["onset"] = float(out["t"][idx[0]]) if idx.size else None
    return out


def _held(raw: np.ndarray, hold: int) -> np.ndarray:
    """True where ``raw`` has been true for at least ``hold`` consecutive steps (a detector's alarm)."""
    run = np.zeros(len(raw), dtype=int)
    for k in range(len(raw)):
        run[k] = run[k - 1] + 1 if raw[k] and k > 0 else int(raw[k])
    return run >= hold


def _first_alarm(t, alarms: np.ndarray):
    """Time of the first true entry of ``alarms``, or None."""
    found = np.flatnonzero(alarms)
    return float(t[found[0]]) if found.size else None


class SlipDetector:
    """Flags incipient slip when the fraction of taxels at their friction limit exceeds ``frac``.

    A taxel is "at its limit" when ``s_i >= ratio * mu_est * n_i``; the alarm needs ``hold``
    consecutive samples (rejects single noisy samples).
    """

    def __init__(self, mu_est: float, ratio: float = 0.95, frac: float = 0.5, hold: int = 3):
        self.mu_est = _positive(mu_est, "mu_est")
        self.ratio, self.frac = _positive(ratio, "ratio"), as_probability(frac, "frac")
        self.hold = as_count(hold, "hold", minimum=1)

    def detect(self, normal: np.ndarray, shear: np.ndarray) -> np.ndarray:
        """Alarm per time step for arrays (steps, taxels)."""
        normal, shear = _readings(normal, shear, 2)
        at_limit = shear >= self.ratio * self.mu_est * np.maximum(normal, 1e-9)
        return _held(at_limit.mean(axis=1) >= self.frac, self.hold)

    def first_alarm(self, t, normal, shear):
        """Time of the first alarm in a recorded episode, or None."""
        return _first_alarm_time(t, self.detect(normal, shear))

    def reset(self) -> None:
        self._run = 0

    def update(self, normal, shear) -> bool:
        """Online version of :meth:`detect` for one sample (taxels,); call :meth:`reset` first."""
        normal, shear = _readings(normal, shear, 1)
        at_limit = shear >= self.ratio * self.mu_est * np.maximum(normal, 1e-9)
        self._run = getattr(self, "_run", 0) + 1 if at_limit.mean() >= self.frac else 0
        return self._run >= self.hold

    def friction_estimate(self) -> float:
        """The friction coefficient this detector assumes (``mu_est``)."""
        return self.mu_est


def _readings(normal, shear, ndim):
    """Taxel readings ``normal`` and ``shear`` of one shape: (steps, taxels) or (taxels,)."""
    normal, shear = as_float_array(normal, "normal"), as_float_array(shear, "shear")
    shape = "(steps, taxels)" if ndim == 2 else "(taxels,)"
    if normal.ndim != ndim or normal.shape != shear.shape or normal.size == 0:
        raise ValueError(f"normal and shear must be non-empty arrays {shape} of one shape, got {normal.shape} and {shear.shape}")
    return normal, shear


def _first_alarm_time(t, alarms):
    t = as_shape(t, "t", (None,))
    if len(t) != len(alarms):
        raise ValueError(f"t must have one time per reading: t has {len(t)}, normal and shear have {len(alarms)}")
    return _first_alarm(t, alarms)


def _ema_coefficient(tau, dt, name="tau"):
    return dt / (_positive(tau, name) + dt)


class RimSlipDetector:
    """Incipient-slip alarm that needs no friction coefficient: it measures ``mu`` on the slipping rim.

    In a Hertz-like contact under a growing tangential load the lightly pressed periphery slips
    first, and in a slipping annulus the traction equals ``mu`` times the pressure (Cattaneo and
    Mindlin; used to estimate friction from incipient slip by Tremblay and Cutkosky, ICRA 1993).
    So once the rim slips, ``mu_hat = sum_rim s_i / sum_rim n_i`` *is* the friction coefficient,
    and the utilisation of the whole contact is ``u = (sum s_i / sum n_i) / mu_hat`` (1 at gross
    slip). Before the rim slips, ``mu_hat`` underestimates ``mu`` in proportion to the load, and
    ``u`` stays at a constant below 1 (0.54 on the 5 x 5 pad of :class:`TaxelArray`).

    Every taxel reading is smoothed by two exponential filters (time constants ``tau_fast`` and
    ``tau_slow``, s). The rim is the set of taxels pressed less than ``rim_fraction`` times the mean
    (slow) pressure; ``mu_hat`` uses the slow filter, and is trusted only when the rim's smoothed
    shear exceeds ``z`` standard deviations of its noise (``sigma``: the per-taxel sensor noise, N,
    measured on the unloaded sensor). The alarm needs ``u_fast >= threshold`` (fast utilisation,
    little lag) and ``u_slow >= slow_threshold`` (both filters agree: rejects the start of a ramp,
    where the slow rim estimate lags), for ``hold`` consecutive samples.

    Taught in lesson 09, where its miss and false-alarm rates are measured with intervals on
    :func:`slip_benchmark_episodes`; ``tests/test_control.py`` pins them.
    """

    def __init__(self, sigma: float, dt: float = 1e-3, tau_fast: float = 0.01, tau_slow: float = 0.1,
                 threshold: float = 0.95, slow_threshold: float = 0.7, rim_fraction: float = 0.6,
                 z: float = 10.0, hold: int = 5):
        self.sigma, self.dt = _positive(sigma, "sigma"), _positive(dt, "dt")
        self.a_fast, self.a_slow = _ema_coefficient(tau_fast, dt, "tau_fast"), _ema_coefficient(tau_slow, dt, "tau_slow")
        self.threshold, self.slow_threshold = _positive(threshold, "threshold"), _non_negative(slow_threshold, "slow_threshold")
        self.rim_fraction, self.z = _positive(rim_fraction, "rim_fraction"), _non_negative(z, "z")
        self.hold = as_count(hold, "hold", minimum=1)
        self.reset()

    def _statistics(self, nf, sf, ns, ss):
        """Utilisations and ``mu_hat`` from smoothed readings (..., taxels); NaN where not trusted."""
        rim = ns < self.rim_fraction * ns.mean(axis=-1, keepdims=True)
        rim_n, rim_s = np.sum(ns * rim, axis=-1), np.sum(ss * rim, axis=-1)
        a = self.a_slow
        rim_sd = self.sigma * np.sqrt(np.sum(rim, axis=-1)) * np.sqrt(a / (2 - a))  # stationary EMA noise
        trusted = (rim_s > self.z * rim_sd) & (rim_n > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            mu_hat = np.where(trusted, rim_s / rim_n, np.nan)
            u_fast = np.sum(sf, axis=-1) / np.sum(nf, axis=-1) / mu_hat
            u_slow = np.sum(ss, axis=-1) / np.sum(ns, axis=-1) / mu_hat
        return u_fast, u_slow, mu_hat

    def _raw(self, u_fast, u_slow):
        return np.nan_to_num(u_fast) >= self.threshold, np.nan_to_num(u_slow) >= self.slow_threshold

    def statistics(self, normal: np.ndarray, shear: np.ndarray) -> dict:
        """Filtered statistics of a recorded episode (steps, taxels): ``u_fast``, ``u_slow``, ``mu_hat`` (steps,)."""
        from scipy.signal import lfilter

        normal, shear = _readings(normal, shear, 2)
        ema = lambda x, a: lfilter([a], [1.0, a - 1.0], x, axis=0)  # noqa: E731  y_k = y_{k-1} + a (x_k - y_{k-1}), y_{-1} = 0
        u_fast, u_slow, mu_hat = self._statistics(ema(normal, self.a_fast), ema(shear, self.a_fast),
                                                  ema(normal, self.a_slow), ema(shear, self.a_slow))
        return {"u_fast": u_fast, "u_slow": u_slow, "mu_hat": mu_hat}

    def detect(self, normal: np.ndarray, shear: np.ndarray) -> np.ndarray:
        """Alarm per time step for arrays (steps, taxels)."""
        st = self.statistics(normal, shear)
        fast, slow = self._raw(st["u_fast"], st["u_slow"])
        return _held(fast & slow, self.hold)

    def first_alarm(self, t, normal, shear):
        """Time of the first alarm in a recorded episode, or None."""
        return _first_alarm_time(t, self.detect(normal, shear))

    def reset(self) -> None:
        self._filters = None
        self._run = 0
        self.mu_hat = None

    def update(self, normal, shear) -> bool:
        """Online version of :meth:`detect` for one sample (taxels,); call :meth:`reset` first."""
        x = list(_readings(normal, shear, 1))
        if self._filters is not None and self._filters[0].shape != x[0].shape:
            raise ValueError(f"normal must have as many taxels as the earlier samples ({self._filters[0].shape[0]}), got {x[0].shape[0]}; call reset() first")
        if self._filters is None:
            self._filters = [np.zeros_like(x[0]) for _ in range(4)]
        nf, sf, ns, ss = self._filters
        nf += self.a_fast * (x[0] - nf)
        sf += self.a_fast * (x[1] - sf)
        ns += self.a_slow * (x[0] - ns)
        ss += self.a_slow * (x[1] - ss)
        u_fast, u_slow, mu_hat = self._statistics(nf, sf, ns, ss)
        if np.isfinite(mu_hat):
            self.mu_hat = float(mu_hat)
        fast, slow = self._raw(u_fast, u_slow)
        self._run = self._run + 1 if (fast and slow) else 0
        return self._run >= self.hold

    def friction_estimate(self):
        """The current ``mu_hat`` (None until the rim has slipped measurably)."""
        return self.mu_hat


def slip_benchmark_episodes(n: int = 40, seed: int = 0, mu: float = 0.5, N0: float = 5.0, pad: TaxelArray = None,
                            rates=(2.0, 6.0), peaks=(0.8, 0.9), T: float = 2.0, noise: float = 0.01,
                            quiet: str = "ramp") -> dict:
    """A fixed, seeded set of ``n`` slipping and ``n`` non-slipping episodes of :func:`slip_episode`.

    Slipping: load rates uniform in ``rates`` (N/s), gross slip at ``mu N0 / rate``. Non-slipping,
    ``quiet="ramp"``: the load rises for ``T`` seconds to a peak uniform in ``peaks`` (fractions of
    ``mu N0``), so it comes close to the limit without reaching it; ``quiet="hold"``: it rises at a
    rate drawn from ``rates`` to that peak and stays there (the harder case: a long time near the
    limit). Returns ``{"slipping", "quiet", "rates", "peaks", "mu", "N0"}``. Used by lesson 09 and
    by the tests that pin the detectors' rates.
    """
    as_choice(quiet, "quiet", ("ramp", "hold"))
    n = as_count(n, "n", minimum=1, maximum=10_000)
    seed, mu, N0, T, noise = _seed(seed), _positive(mu, "mu"), _positive(N0, "N0"), _positive(T, "T"), _non_negative(noise, "noise")
    rates, peaks = _interval(rates, "rates"), _interval(peaks, "peaks")
    if peaks[1] >= 1:
        raise ValueError(f"peaks must be fractions of mu N0 below 1 (non-slipping episodes), got {peaks}")
    pad = TaxelArray(5) if pad is None else pad
    if not isinstance(pad, TaxelArray):
        raise TypeError(f"pad must be a TaxelArray, got {type(pad).__name__}")
    check_work(2 * n * T / 1e-3 * pad.weights.size, "n x T / dt (times the pad's taxels)")
    rng = np.random.default_rng(seed)
    r = rng.uniform(*rates, size=int(n))
    p = rng.uniform(*peaks, size=int(n))
    slipping = [slip_episode(pad, mu, float(r[k]), N0, T=T, noise=noise, seed=seed * 10007 + k) for k in range(int(n))]
    if quiet == "ramp":
        quiet_eps = [slip_episode(pad, mu, float(p[k] * mu * N0 / T), N0, T=T, noise=noise, seed=seed * 10007 + 5000 + k)
                     for k in range(int(n))]
    else:
        quiet_eps = [slip_episode(pad, mu, float(r[k]), N0, T=T, noise=noise, seed=seed * 10007 + 5000 + k, L_max=float(p[k] * mu * N0))
                     for k in range(int(n))]
    return {"slipping": slipping, "quiet": quiet_eps, "rates": r, "peaks": p, "mu": float(mu), "N0": float(N0)}


def _interval(pair, name):
    """A (low, high) pair of positive finite numbers with low <= high."""
    arr = as_shape(pair, name, (2,))
    if not 0 < arr[0] <= arr[1]:
        raise ValueError(f"{name} must be (low, high) with 0 < low <= high, got {arr.tolist()}")
    return float(arr[0]), float(arr[1])


def _detector(detector, name="detector", methods=("first_alarm",)):
    missing = [m for m in methods if not callable(getattr(detector, m, None))]
    if missing:
        raise TypeError(f"{name} must be a slip detector (SlipDetector, RimSlipDetector) with {', '.join(missing)}, got {type(detector).__name__}")
    return detector


def evaluate_slip_detector(detector, episodes: dict) -> dict:
    """Warning and false-alarm rates of a detector on :func:`slip_benchmark_episodes`, with Wilson 95% intervals
    (:func:`gradelib.stats.wilson_interval`).

    A slipping episode counts as *warned* when the first alarm comes before gross slip; a
    non-slipping episode raises a *false alarm* if it alarms at all. Also returns the lead times
    (s, slipping episodes with an alarm), and the load at the first alarm as a fraction of
    ``mu N0`` (``alarm_load``, every episode with an alarm).
    """
    from .stats import wilson_interval

    _detector(detector)
    if not isinstance(episodes, dict):
        raise TypeError(f"episodes must be the dict of slip_benchmark_episodes, got {type(episodes).__name__}")
    for key in ("slipping", "quiet", "mu", "N0"):
        if key not in episodes:
            raise ValueError(f"episodes has no entry {key!r} (expected the dict of slip_benchmark_episodes)")
    if not episodes["slipping"] or not episodes["quiet"]:
        raise ValueError("episodes must hold at least one slipping and one quiet episode")
    mu_N = episodes["mu"] * episodes["N0"]
    warned, leads, loads = 0, [], []
    for ep in episodes["slipping"]:
        alarm = detector.first_alarm(ep["t"], ep["normal"], ep["shear"])
        if alarm is not None:
            k = int(round(alarm / (ep["t"][1] - ep["t"][0])))
            loads.append(ep["L"][k] / mu_N)
            leads.append(ep["onset"] - alarm)
            warned += alarm < ep["onset"]
    false = 0
    for ep in episodes["quiet"]:
        alarm = detector.first_alarm(ep["t"], ep["normal"], ep["shear"])
        if alarm is not None:
            k = int(round(alarm / (ep["t"][1] - ep["t"][0])))
            loads.append(ep["L"][k] / mu_N)
            false += 1
    n_s, n_q = len(episodes["slipping"]), len(episodes["quiet"])
    return {"warned": warned, "n_slipping": n_s, "warning_rate": warned / n_s, "warning_ci": wilson_interval(warned, n_s),
            "missed": n_s - warned, "miss_rate": 1 - warned / n_s, "miss_ci": wilson_interval(n_s - warned, n_s),
            "false_alarms": false, "n_quiet": n_q, "false_alarm_rate": false / n_q, "false_alarm_ci": wilson_interval(false, n_q),
            "leads": np.array(leads), "alarm_load": np.array(loads)}


def grip_force_controller(detector, margin: float = 1.5, N_max: float = 60.0):
    """Grip reaction for :func:`slip_episode`: on an alarm raise the normal force to
    ``margin * (measured total shear) / mu`` (never lower it, never above ``N_max``), with ``mu``
    the detector's :meth:`friction_estimate` (``mu_est`` of :class:`SlipDetector`, the measured
    ``mu_hat`` of :class:`RimSlipDetector`)."""
    _detector(detector, methods=("reset", "update", "friction_estimate"))
    margin, N_max = _positive(margin, "margin"), _positive(N_max, "N_max")
    detector.reset()

    def controller(t, normal, shear, N):
        if detector.update(normal, shear):
            mu = detector.friction_estimate()
            return float(min(N_max, max(N, margin * np.sum(shear) / mu)))
        return N

    return controller
