"""Interaction control, simulated: impedance, admittance, PID force and hybrid control; slip.

Taught in lesson ``09_force_and_impedance_control``. Everything runs on a small fixed-step
simulator, so every law can be checked against the second-order theory it is designed from.

Plant and sign conventions
--------------------------
The end effector is a point mass ``m`` (1-D: position ``x``; planar: ``(x, y)``) driven by the
control force ``u``. A compliant wall occupies ``x > x_e`` (1-D) or ``y < y_e`` (planar table);
in contact it pushes back with ``F_ext = -k_e (x - x_e) - b_e xdot`` (the environment's force
**on the robot**, negative when the robot presses into the wall). The force sensor reports the
force the robot applies **to** the wall, ``f = -F_ext`` (positive when pressing), plus optional
Gaussian noise. Dynamics ``m xddot = u + F_ext``, integrated by semi-implicit Euler with step
``dt``.

Impedance control makes the robot behave like ``M_d xddot + B_d xdot + K_d (x - x_d) = F_ext``
(a mass-spring-damper around ``x_d``). Against the wall the closed loop is
``M_d xddot + (B_d + b_e) xdot + (K_d + k_e) x = K_d x_d + k_e x_e``: natural frequency
``w_n = sqrt((K_d + k_e) / M_d)``, damping ratio ``zeta = (B_d + b_e) / (2 sqrt(M_d (K_d + k_e)))``,
and the steady contact force ``K_d k_e / (K_d + k_e) (x_d - x_e)``.

The textbook chapter in the sources writes the law with errors ``x_d - x`` but the signs of a
law written for ``x - x_d`` (so its stiffness pushes the robot away from ``x_d``), and integrates
its own velocity inside the controller instead of using the measured one; lesson 09 shows both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import as_float_array

__all__ = [
    "Wall",
    "simulate_1d",
    "ImpedanceController",
    "AdmittanceController",
    "PIDForceController",
    "second_order_metrics",
    "step_metrics",
    "HybridController",
    "simulate_planar",
    "TaxelArray",
    "slip_episode",
    "SlipDetector",
    "grip_force_controller",
]


def _positive(value, name):
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _non_negative(value, name):
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a non-negative finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class Wall:
    """A compliant wall at ``x_e`` with stiffness ``k_e`` (N/m) and damping ``b_e`` (N s/m)."""

    x_e: float = 0.0
    k_e: float = 5000.0
    b_e: float = 0.0

    def force_on_robot(self, x: float, v: float) -> float:
        """``F_ext``: zero out of contact, ``-k_e (x - x_e) - b_e v`` (never pulling) in contact."""
        if x <= self.x_e:
            return 0.0
        return min(0.0, -self.k_e * (x - self.x_e) - self.b_e * v)


class ImpedanceController:
    """``u = m a_ref - F_ext`` with ``a_ref = (F_ext - B_d xdot - K_d (x - x_d)) / M_d``.

    Uses the measured force (``F_ext = -f``) and the measured velocity; ``m`` is the robot's mass
    (model-based cancellation of the real inertia).
    """

    def __init__(self, M_d: float, B_d: float, K_d: float, m: float):
        self.M_d, self.B_d, self.K_d, self.m = _positive(M_d, "M_d"), _non_negative(B_d, "B_d"), _non_negative(K_d, "K_d"), _positive(m, "m")

    def __call__(self, t, x, v, f_meas, x_d, dt):
        F_ext = -f_meas
        a_ref = (F_ext - self.B_d * v - self.K_d * (x - x_d)) / self.M_d
        return self.m * a_ref - F_ext


class AdmittanceController:
    """Measured force -> reference motion through the admittance, tracked by a stiff PD loop.

    ``M_d xr'' + B_d xr' + K_d (xr - x_d) = F_ext`` is integrated inside the controller (the
    reference is the controller's state, which is correct here: it is a filter of the measured
    force), and ``u = m (kp (xr - x) + kv (xr' - v)) - F_ext`` tracks it.
    """

    def __init__(self, M_d, B_d, K_d, m, kp=4.0e4, kv=400.0):
        self.M_d, self.B_d, self.K_d, self.m = _positive(M_d, "M_d"), _non_negative(B_d, "B_d"), _non_negative(K_d, "K_d"), _positive(m, "m")
        self.kp, self.kv = _positive(kp, "kp"), _positive(kv, "kv")
        self.xr = None
        self.vr = 0.0

    def __call__(self, t, x, v, f_meas, x_d, dt):
        if self.xr is None:
            self.xr = x
        F_ext = -f_meas
        ar = (F_ext - self.B_d * self.vr - self.K_d * (self.xr - x_d)) / self.M_d
        self.vr += ar * dt
        self.xr += self.vr * dt
        return self.m * (self.kp * (self.xr - x) + self.kv * (self.vr - v)) - F_ext


class PIDForceController:
    """PID on the force error ``e = f_d - f``, output saturated to ``|u| <= u_max``.

    * derivative on the measurement, low-pass filtered with time constant ``tau_d`` (no kick when
      ``f_d`` steps, and sensor noise is not differentiated raw);
    * anti-windup by back-calculation: the integrator also integrates ``(u_sat - u) / T_t``, so it
      stops growing while the output is saturated (``anti_windup=False`` disables it).
    """

    def __init__(self, kp, ki, kd=0.0, u_max=np.inf, tau_d=0.005, T_t=None, anti_windup=True, bias=0.0):
        self.kp, self.ki, self.kd = _non_negative(kp, "kp"), _non_negative(ki, "ki"), _non_negative(kd, "kd")
        self.u_max = float(u_max)
        if not self.u_max > 0:
            raise ValueError(f"u_max must be positive, got {u_max!r}")
        self.tau_d = _positive(tau_d, "tau_d")
        # default tracking time constant: T_t = T_i = kp / ki (the PI rule; sqrt(T_i T_d) with a D term)
        T_i = kp / ki if ki > 0 and kp > 0 else 1.0
        self.T_t = _positive(T_t, "T_t") if T_t is not None else (np.sqrt(T_i * kd / kp) if kd > 0 and kp > 0 else T_i)
        self.anti_windup = bool(anti_windup)
        self.bias = float(bias)
        self.integral = 0.0
        self.d_filtered = 0.0
        self.prev_f = None
        self.history = []

    def __call__(self, t, x, v, f_meas, f_d, dt):
        e = f_d - f_meas
        if self.prev_f is None:
            self.prev_f = f_meas
        raw_d = -(f_meas - self.prev_f) / dt
        alpha = dt / (self.tau_d + dt)
        self.d_filtered += alpha * (raw_d - self.d_filtered)
        self.prev_f = f_meas
        u = self.bias + self.kp * e + self.ki * self.integral + self.kd * self.d_filtered
        u_sat = float(np.clip(u, -self.u_max, self.u_max))
        back = (u_sat - u) / (self.ki * self.T_t) if (self.anti_windup and self.ki > 0) else 0.0
        self.integral += (e + back) * dt
        self.history.append((t, self.integral, u, u_sat))
        return u_sat


def simulate_1d(controller, wall: Wall, target, T: float = 1.0, dt: float = 1e-4, m: float = 1.0, x0: float = None,
                v0: float = 0.0, noise: float = 0.0, seed: int = 0, u_max: float = np.inf):
    """Simulate the 1-D plant under ``controller(t, x, v, f_meas, target(t) or target, dt)``.

    Returns a dict of arrays ``t, x, v, f`` (true contact force on the wall) and ``u``.
    """
    dt, T, m = _positive(dt, "dt"), _positive(T, "T"), _positive(m, "m")
    rng = np.random.default_rng(seed)
    n = int(round(T / dt))
    x = wall.x_e if x0 is None else float(x0)
    v = float(v0)
    out = {k: np.empty(n) for k in ("t", "x", "v", "f", "u")}
    for k in range(n):
        t = k * dt
        F_ext = wall.force_on_robot(x, v)
        f_meas = -F_ext + (rng.normal(0, noise) if noise > 0 else 0.0)
        ref = target(t) if callable(target) else target
        u = float(np.clip(controller(t, x, v, f_meas, ref, dt), -u_max, u_max))
        v += (u + F_ext) / m * dt
        x += v * dt
        for key, val in zip(("t", "x", "v", "f", "u"), (t, x, v, -F_ext, u)):
            out[key][k] = val
    return out


def second_order_metrics(M: float, B: float, K: float) -> dict:
    """Poles, natural frequency, damping ratio, overshoot and 2% settling time of ``M s^2 + B s + K``.

    Examples
    --------
    >>> r = second_order_metrics(1.0, 2.0, 100.0)
    >>> round(float(r["zeta"]), 3), round(float(r["wn"]), 3)
    (0.1, 10.0)
    """
    M, K = _positive(M, "M"), _positive(K, "K")
    B = _non_negative(B, "B")
    poles = np.roots([M, B, K])
    wn = np.sqrt(K / M)
    zeta = B / (2 * np.sqrt(M * K))
    overshoot = float(np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))) if zeta < 1 else 0.0
    if zeta <= 0:
        settling = np.inf
    elif zeta < 1:
        settling = 4.0 / (zeta * wn)  # the envelope exp(-zeta w_n t) falls to 2%
    else:
        settling = 4.0 / float(np.min(np.abs(poles.real)))  # overdamped: the slow real pole dominates
    return {"poles": poles, "wn": wn, "zeta": zeta, "overshoot": overshoot, "settling_2pct": settling,
            "wd": wn * np.sqrt(max(0.0, 1 - zeta**2))}


def step_metrics(t, y, y_final=None, band=0.02) -> dict:
    """Measured overshoot (fraction of the step) and settling time (within ``band``) of a step response."""
    t, y = np.asarray(t), np.asarray(y)
    y0 = y[0]
    y_final = y[-1] if y_final is None else y_final
    step = y_final - y0
    overshoot = max(0.0, float(np.max((y - y0) / step) - 1.0))
    outside = np.flatnonzero(np.abs(y - y_final) > band * abs(step))
    settling = float(t[outside[-1] + 1] - t[0]) if outside.size and outside[-1] + 1 < len(t) else (0.0 if not outside.size else np.inf)
    return {"overshoot": overshoot, "settling": settling}


class HybridController:
    """Hybrid force/position control of the planar point mass on a table ``y <= y_e``.

    The task frame has the table tangent ``x`` and normal ``y``; the selection matrix ``S``
    (diagonal, 1 = position-controlled axis) splits the command: ``u = S u_pos + (I - S) u_force``,
    with a PD on position along ``x`` and, along ``y``, a feed-forward ``f_d`` with PI correction on
    the normal force and velocity damping ``bv`` (``f_d`` presses into the table). Tangential table
    friction is rejected by the position loop only.
    """

    def __init__(self, m, kp=400.0, kv=40.0, kf=0.5, ki=20.0, bv=40.0, S=(1.0, 0.0)):
        self.m = _positive(m, "m")
        self.kp, self.kv, self.kf, self.ki, self.bv = kp, kv, kf, ki, bv
        self.S = np.diag(as_float_array(S, "S"))
        self.integral = 0.0

    def __call__(self, t, p, v, f_meas, ref, dt):
        x_d, v_d, f_d = ref
        u_pos = self.m * (self.kp * (np.asarray(x_d) - p) + self.kv * (np.asarray(v_d) - v))
        e_f = f_d - f_meas[1]  # normal force error (pressing is positive)
        self.integral += e_f * dt
        # press with f_d plus PI correction, and damp the normal velocity
        u_force = np.array([0.0, -(f_d + self.kf * e_f + self.ki * self.integral) - self.bv * v[1]])
        I = np.eye(2)
        return self.S @ u_pos + (I - self.S) @ u_force


def simulate_planar(controller, reference, T=2.0, dt=1e-4, m=1.0, y_e=0.0, k_e=2.0e4, b_e=20.0, mu_table=0.2,
                    p0=(0.0, 0.0), noise=0.0, seed=0):
    """Planar point mass over a compliant table (normal ``+y``, surface at ``y_e``) with Coulomb
    friction ``mu_table`` opposing sliding. ``reference(t)`` returns ``(x_d (2,), v_d (2,), f_d)``.

    Returns arrays ``t, p (n, 2), v (n, 2), f_normal, f_tangential``.
    """
    rng = np.random.default_rng(seed)
    n = int(round(_positive(T, "T") / _positive(dt, "dt")))
    p, v = np.array(p0, float), np.zeros(2)
    out = {"t": np.empty(n), "p": np.empty((n, 2)), "v": np.empty((n, 2)), "f_normal": np.empty(n), "f_tangential": np.empty(n)}
    for k in range(n):
        t = k * dt
        pen = y_e - p[1]
        fn = max(0.0, k_e * pen - b_e * v[1]) if pen > 0 else 0.0  # table pushes up
        ft = -mu_table * fn * np.tanh(v[0] / 1e-3)  # regularised Coulomb friction
        F_ext = np.array([ft, fn])
        f_meas = np.array([-ft, fn]) + (rng.normal(0, noise, 2) if noise > 0 else 0.0)
        u = controller(t, p, v, f_meas, reference(t), dt)
        v = v + (u + F_ext) / m * dt
        p = p + v * dt
        out["t"][k], out["p"][k], out["v"][k], out["f_normal"][k], out["f_tangential"][k] = t, p, v, fn, ft
    return out


# ----------------------------------------------------------------------------- tactile slip
@dataclass
class TaxelArray:
    """An ``n x n`` taxel pad under a Hertz-like pressure profile (highest at the centre).

    ``weights`` (n*n,) sum to 1: taxel ``i`` carries ``weights[i] N`` of the normal force ``N``.
    """

    n: int = 5

    def __post_init__(self):
        if int(self.n) != self.n or self.n < 2:
            raise ValueError(f"n must be an integer >= 2, got {self.n!r}")
        g = np.linspace(-1, 1, self.n)
        r2 = g[:, None] ** 2 + g[None, :] ** 2
        w = np.sqrt(np.clip(1.2 - r2, 0.05, None))
        self.weights = (w / w.sum()).ravel()


def slip_episode(pad: TaxelArray, mu: float, load_rate: float, N0: float, T: float = 2.0, dt: float = 1e-3,
                 noise: float = 0.01, controller=None, seed: int = 0):
    """One grasp episode: tangential load ``L(t) = load_rate t`` on an object held with normal force ``N``.

    Each taxel sees normal ``n_i = w_i N`` and shear ``s_i``; the shears always sum to ``L``. The load
    is spread more evenly than the pressure (``s_i`` proportional to ``w_i^0.3``), so the rim taxels,
    lightly pressed, reach their local limit ``s_i = mu n_i`` first and pass their excess to the
    stuck taxels (incipient slip, spreading inward); gross slip starts when ``L >= mu N``, when no
    taxel is left stuck. ``controller(t, taxels)`` may return a new normal force ``N``
    (grip-force reaction); sensor noise is Gaussian, relative to ``N0``.

    Returns a dict: ``t``, ``N``, ``L``, ``shear`` (n_steps, taxels), ``normal``, ``slip`` (bool per
    step: gross slip), ``onset`` (first gross-slip time or None).
    """
    mu = _positive(mu, "mu")
    rng = np.random.default_rng(seed)
    steps = int(round(T / dt))
    w = pad.weights
    share = w**0.3 / np.sum(w**0.3)  # the load spreads more evenly than the pressure: rim taxels carry
    N = float(N0)                    # more shear per unit normal force and reach their limit first
    rec = {k: [] for k in ("t", "N", "L", "shear", "normal", "slip")}
    for k in range(steps):
        t = k * dt
        L = load_rate * t
        normal = w * N
        cap = mu * normal
        shear = np.minimum(share * L, cap)
        for _ in range(len(w)):  # slipping taxels pass their excess load to the stuck ones
            deficit = L - shear.sum()
            stuck = shear < cap - 1e-12
            if deficit <= 1e-12 or not stuck.any():
                break
            shear[stuck] = np.minimum(cap[stuck], shear[stuck] + deficit * share[stuck] / share[stuck].sum())
        slipping = L >= mu * N
        meas_s = shear + rng.normal(0, noise * N0, shear.shape)
        meas_n = normal + rng.normal(0, noise * N0, normal.shape)
        for key, val in zip(rec, (t, N, L, meas_s, meas_n, slipping)):
            rec[key].append(val)
        if controller is not None:
            N = float(controller(t, meas_n, meas_s, N))
    out = {k: np.array(v) for k, v in rec.items()}
    idx = np.flatnonzero(out["slip"])
    out["onset"] = float(out["t"][idx[0]]) if idx.size else None
    return out


class SlipDetector:
    """Flags incipient slip when the fraction of taxels at their friction limit exceeds ``frac``.

    A taxel is "at its limit" when ``s_i >= ratio * mu_est * n_i``; the alarm needs ``hold``
    consecutive samples (rejects single noisy samples).
    """

    def __init__(self, mu_est: float, ratio: float = 0.95, frac: float = 0.5, hold: int = 3):
        self.mu_est = _positive(mu_est, "mu_est")
        self.ratio, self.frac, self.hold = float(ratio), float(frac), int(hold)

    def detect(self, normal: np.ndarray, shear: np.ndarray) -> np.ndarray:
        """Alarm per time step for arrays (steps, taxels)."""
        at_limit = shear >= self.ratio * self.mu_est * np.maximum(normal, 1e-9)
        raw = at_limit.mean(axis=1) >= self.frac
        run = np.zeros(len(raw), dtype=int)
        for k in range(len(raw)):
            run[k] = run[k - 1] + 1 if raw[k] and k > 0 else int(raw[k])
        return run >= self.hold

    def first_alarm(self, t, normal, shear):
        """Time of the first alarm in a recorded episode, or None."""
        alarms = np.flatnonzero(self.detect(normal, shear))
        return float(t[alarms[0]]) if alarms.size else None

    def reset(self) -> None:
        self._run = 0

    def update(self, normal, shear) -> bool:
        """Online version of :meth:`detect` for one sample (taxels,); call :meth:`reset` first."""
        at_limit = np.asarray(shear) >= self.ratio * self.mu_est * np.maximum(np.asarray(normal), 1e-9)
        self._run = getattr(self, "_run", 0) + 1 if at_limit.mean() >= self.frac else 0
        return self._run >= self.hold


def grip_force_controller(detector: SlipDetector, margin: float = 1.5, N_max: float = 60.0):
    """Grip reaction for :func:`slip_episode`: on an alarm raise the normal force to
    ``margin * (measured total shear) / mu_est`` (never lower it, never above ``N_max``)."""
    detector.reset()

    def controller(t, normal, shear, N):
        if detector.update(normal, shear):
            return float(min(N_max, max(N, margin * np.sum(shear) / detector.mu_est)))
        return N

    return controller
