"""Interaction control, simulated: impedance, admittance, PID force and hybrid control.

Tactile slip detection and the grip-force controller are in :mod:`gradelib.slip`.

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

The textbook chapter's target equation ``M_d (xdd_d - xdd) + D_d (xd_d - xd) + K_d (x_d - x) = F``
is the standard form (Siciliano et al. 2009, section 9.3) when ``F`` is the force the robot exerts
on the environment, the sensor's ``f``: then it is the law above. Its code solves it for ``xddot``
with ``+`` where the target gives ``-``, so its stiffness pushes the robot away from ``x_d`` and its
damper injects energy, whichever force ``F`` is; it also integrates its own velocity inside the
controller instead of using the measured one. Lesson 09 shows both.

Extreme magnitudes (issue 28). Finite arguments give finite answers or a ``ValueError`` saying
which result overflows float64 and naming the arguments. The formulas are evaluated as written
(the lessons' numbers, bit for bit); only where that gives inf or NaN (an intermediate over- or
underflows, ``0 * inf`` in a selection) is the step recomputed with an unbounded exponent
(:class:`_Wide`), which returns the representable answer or raises.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .validation import as_bool, as_count, as_nonnegative, as_positive, as_real_scalar, as_shape, check_same_length, check_work


__all__ = [
    "Wall",
    "simulate_1d",
    "ImpedanceController",
    "AdmittanceController",
    "PIDForceController",
    "second_order_metrics",
    "impedance_steady_state",
    "moving_average_lag",
    "step_metrics",
    "HybridController",
    "simulate_planar",
]


_positive = as_positive  # step sizes, masses, time constants: positive and finite
_non_negative = as_nonnegative  # gains, damping, noise: non-negative and finite


def _step(dt, name="dt") -> float:
    """A controller's step ``dt`` (positive, finite), checked cheaply on the per-step path."""
    if type(dt) is float and 0.0 < dt < np.inf:
        return dt
    return as_positive(dt, name)


def _real(x, name) -> float:
    """A finite real reading (fast path for Python floats: controllers run once per step)."""
    if type(x) is float and -np.inf < x < np.inf:
        return x
    return as_real_scalar(x, name)


def _positive_or_inf(value, name) -> float:
    """A saturation limit: positive, ``np.inf`` meaning none."""
    if isinstance(value, (float, np.floating)) and not isinstance(value, bool) and value == np.inf:
        return float("inf")
    return as_positive(value, name)


def _callable(value, name):
    if not callable(value):
        raise TypeError(f"{name} must be callable, got {type(value).__name__}")
    return value


def _seed(seed, name="seed") -> int:
    return as_count(seed, name, minimum=0)


def _n_steps(T, dt, name="T / dt", per_step: int = 1) -> int:
    """Number of fixed steps of a run, refused up front when it would run away."""
    check_work(T / dt * per_step, name if per_step == 1 else f"{name} (times {per_step} values per step)")
    return int(round(T / dt))


_INF = float("inf")
_TINY = float(np.finfo(float).tiny)  # the smallest normal float64


class _Wide:
    """A real number ``m 2^e`` with a float mantissa (``0.5 <= |m| < 1``, or 0) and an unbounded exponent.

    The slow path of the formulas here: each operation rounds as the float64 one does, but no
    intermediate over- or underflows; :meth:`value` rounds the result to float64 (``inf`` if it
    does not fit) and :meth:`checked` raises a ``ValueError`` naming the arguments instead.
    """

    __slots__ = ("m", "e")

    def __init__(self, x=0.0, e=0):
        m, k = math.frexp(float(x))
        self.m, self.e = m, e + k

    @staticmethod
    def of(x) -> "_Wide":
        return x if isinstance(x, _Wide) else _Wide(x)

    def __mul__(self, other):
        other = _Wide.of(other)
        return _Wide(self.m * other.m, self.e + other.e)

    __rmul__ = __mul__

    def __truediv__(self, other):
        other = _Wide.of(other)
        if other.m == 0:
            raise ZeroDivisionError("division by zero")
        return _Wide(self.m / other.m, self.e - other.e)

    def __rtruediv__(self, other):
        return _Wide.of(other) / self

    def __add__(self, other):
        other = _Wide.of(other)
        if other.m == 0:
            return self
        if self.m == 0:
            return other
        big, small = (self, other) if self.e >= other.e else (other, self)
        return _Wide(big.m + math.ldexp(small.m, max(small.e - big.e, -1100)), big.e)

    __radd__ = __add__

    def __neg__(self):
        return _Wide(-self.m, self.e)

    def __sub__(self, other):
        return self + (-_Wide.of(other))

    def __rsub__(self, other):
        return _Wide.of(other) - self

    def __abs__(self):
        return _Wide(abs(self.m), self.e)

    def sqrt(self) -> "_Wide":
        m, e = (self.m * 2.0, self.e - 1) if self.e % 2 else (self.m, self.e)
        return _Wide(math.sqrt(m), e // 2)

    def sign(self) -> float:
        return float(np.sign(self.m))

    def value(self) -> float:
        """The nearest float64 (``inf`` with the sign when it overflows, 0 or subnormal when it underflows)."""
        try:
            return math.ldexp(self.m, self.e)
        except OverflowError:
            return math.copysign(_INF, self.m)

    def checked(self, what: str, names: str) -> float:
        """:meth:`value`, or a ``ValueError`` (``what`` overflows float64, with ``names``) when it does not fit."""
        out = self.value()
        if not -_INF < out < _INF:
            raise ValueError(f"{what} overflows float64 ({names}): use smaller magnitudes")
        return out


def _args(**values) -> str:
    """``"name = value, ..."`` for the messages of results that overflow."""
    return ", ".join(f"{k} = {v:g}" for k, v in values.items())


@dataclass(frozen=True)
class Wall:
    """A compliant wall at ``x_e`` with stiffness ``k_e`` (N/m) and damping ``b_e`` (N s/m)."""

    x_e: float = 0.0
    k_e: float = 5000.0
    b_e: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "x_e", as_real_scalar(self.x_e, "x_e"))
        object.__setattr__(self, "k_e", as_nonnegative(self.k_e, "k_e"))
        object.__setattr__(self, "b_e", as_nonnegative(self.b_e, "b_e"))

    def force_on_robot(self, x: float, v: float) -> float:
        """``F_ext``: zero out of contact, ``-k_e (x - x_e) - b_e v`` (never pulling) in contact."""
        if x <= self.x_e:
            return 0.0
        return min(0.0, -self.k_e * (x - self.x_e) - self.b_e * v)


class ImpedanceController:
    """``u = m a_ref - F_ext`` with ``a_ref = (F_ext - B_d xdot - K_d (x - x_d)) / M_d``.

    Uses the measured force (``F_ext = -f``) and the measured velocity; ``m`` is the robot's mass
    (model-based cancellation of the real inertia). ``force_window`` > 1 replaces the measured
    force by the mean of its last ``force_window`` samples, as the textbook chapter does with 10:
    a moving average delays a ramp by ``(n - 1) dt / 2`` (:func:`moving_average_lag`), and lesson
    09 shows what that lag does against a stiff wall.
    """

    def __init__(self, M_d: float, B_d: float, K_d: float, m: float, force_window: int = 1):
        self.M_d, self.B_d, self.K_d, self.m = _positive(M_d, "M_d"), _non_negative(B_d, "B_d"), _non_negative(K_d, "K_d"), _positive(m, "m")
        self.force_window = as_count(force_window, "force_window", minimum=1, maximum=10**6)
        self._forces = []

    def __call__(self, t, x, v, f_meas, x_d, dt):
        x, v, f_meas, x_d = _real(x, "x"), _real(v, "v"), _real(f_meas, "f_meas"), _real(x_d, "x_d")
        if self.force_window > 1:
            self._forces = (self._forces + [float(f_meas)])[-self.force_window:]
            f_meas = float(np.mean(self._forces))
        F_ext = -f_meas
        a_ref = (F_ext - self.B_d * v - self.K_d * (x - x_d)) / self.M_d
        u = self.m * a_ref - F_ext
        if -_INF < u < _INF:
            return u
        W = _Wide  # an intermediate overflowed: the command again, without over- or underflow
        a_w = (-W(f_meas) - W(self.B_d) * W(v) - W(self.K_d) * (W(x) - W(x_d))) / W(self.M_d)
        return (W(self.m) * a_w + W(f_meas)).checked(
            "the impedance command u", _args(M_d=self.M_d, B_d=self.B_d, K_d=self.K_d, m=self.m))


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
        dt = _step(dt)
        x, v, f_meas, x_d = _real(x, "x"), _real(v, "v"), _real(f_meas, "f_meas"), _real(x_d, "x_d")
        if self.xr is None:
            self.xr = x
        before = (self.xr, self.vr)
        F_ext = -f_meas
        ar = (F_ext - self.B_d * self.vr - self.K_d * (self.xr - x_d)) / self.M_d
        self.vr += ar * dt
        self.xr += self.vr * dt
        u = self.m * (self.kp * (self.xr - x) + self.kv * (self.vr - v)) - F_ext
        if -_INF < u < _INF and -_INF < self.xr < _INF and -_INF < self.vr < _INF:
            return u
        W = _Wide  # an intermediate overflowed: the step again from its state, without over- or underflow
        names = _args(M_d=self.M_d, B_d=self.B_d, K_d=self.K_d, m=self.m, kp=self.kp, kv=self.kv, dt=dt)
        xr, vr = W(before[0]), W(before[1])
        ar = (-W(f_meas) - W(self.B_d) * vr - W(self.K_d) * (xr - W(x_d))) / W(self.M_d)
        vr = vr + ar * W(dt)
        xr = xr + vr * W(dt)
        self.vr = vr.checked("the admittance's reference velocity", names)
        self.xr = xr.checked("the admittance's reference position", names)
        return (W(self.m) * (W(self.kp) * (xr - W(x)) + W(self.kv) * (vr - W(v))) + W(f_meas)).checked(
            "the admittance command u", names)


class PIDForceController:
    """PID on the force error ``e = f_d - f``, output saturated to ``|u| <= u_max``.

    * derivative on the measurement, low-pass filtered with time constant ``tau_d`` (no kick when
      ``f_d`` steps, and sensor noise is not differentiated raw);
    * anti-windup by back-calculation: the integrator also integrates ``(u_sat - u) / T_t``, so it
      stops growing while the output is saturated (``anti_windup=False`` disables it). A step ``dt``
      longer than ``T_t`` tracks with ``T_t = dt``: the whole excess ``u - u_sat`` is removed in one
      step (the explicit step would overshoot, and diverge for ``T_t < dt / 2``).

    The default ``T_t`` is ``T_i = kp / ki``, or ``sqrt(T_i T_d) = sqrt(kd / ki)`` with a D term
    (``T_d = kd / kp``), computed without over- or underflow. A command ``u``, filtered derivative
    or integral that overflows float64 raises ``ValueError`` naming the gains.
    """

    def __init__(self, kp, ki, kd=0.0, u_max=np.inf, tau_d=0.005, T_t=None, anti_windup=True, bias=0.0):
        self.kp, self.ki, self.kd = _non_negative(kp, "kp"), _non_negative(ki, "ki"), _non_negative(kd, "kd")
        kp, ki, kd = self.kp, self.ki, self.kd
        self.u_max = _positive_or_inf(u_max, "u_max")
        self.tau_d = _positive(tau_d, "tau_d")
        # default tracking time constant: T_t = T_i = kp / ki (the PI rule; sqrt(T_i T_d) with a D term)
        T_i = kp / ki if ki > 0 and kp > 0 else 1.0
        self.T_t = _positive(T_t, "T_t") if T_t is not None else (np.sqrt(T_i * kd / kp) if kd > 0 and kp > 0 else T_i)
        self._gain = None  # ki T_t when the product of the floats is not it (a default T_t that under- or overflows)
        if T_t is None and not _TINY <= self.T_t < _INF:
            if kd > 0 and kp > 0:
                T_w = (_Wide(kd) / _Wide(ki if ki > 0 else kp)).sqrt()  # sqrt(kd / ki); T_i = 1 without I
            else:
                T_w = _Wide(kp) / _Wide(ki)  # T_i (kp, ki > 0: the other cases are 1.0)
            self.T_t = min(T_w.value(), float(np.finfo(float).max))  # the nearest float (0 if it underflows)
            self._gain = (_Wide(ki) * T_w).value() if ki > 0 else None  # kp, or sqrt(ki kd): finite and positive
        self.anti_windup = as_bool(anti_windup, "anti_windup")
        self.bias = as_real_scalar(bias, "bias")
        self.integral = 0.0
        self.d_filtered = 0.0
        self.prev_f = None
        self.history = []

    def __call__(self, t, x, v, f_meas, f_d, dt):
        dt = _step(dt)
        t, f_meas, f_d = _real(t, "t"), _real(f_meas, "f_meas"), _real(f_d, "f_d")
        e = f_d - f_meas
        if self.prev_f is None:
            self.prev_f = f_meas
        before = (self.prev_f, self.d_filtered, self.integral)
        raw_d = -(f_meas - self.prev_f) / dt
        alpha = dt / (self.tau_d + dt)
        self.d_filtered += alpha * (raw_d - self.d_filtered)
        self.prev_f = f_meas
        u = self.bias + self.kp * e + self.ki * self.integral + self.kd * self.d_filtered
        u_sat = float(np.clip(u, -self.u_max, self.u_max))
        back = 0.0
        if self.anti_windup and self.ki > 0 and u_sat != u:
            gain = self.ki * dt if self.T_t < dt else (self.ki * self.T_t if self._gain is None else self._gain)
            back = (u_sat - u) / gain if gain > 0 else math.copysign(_INF, u_sat - u)
        self.integral += (e + back) * dt
        if not (-_INF < self.integral < _INF and -_INF < u < _INF):
            u, u_sat = self._wide_step(before, f_meas, f_d, dt)
        self.history.append((t, self.integral, u, u_sat))
        return u_sat

    def _wide_step(self, before, f_meas, f_d, dt):
        """The step of :meth:`__call__` again from its state ``before``, without over- or underflow."""
        prev_f, d_before, integral = before
        names = _args(kp=self.kp, ki=self.ki, kd=self.kd, bias=self.bias, dt=dt)
        W = _Wide
        e = W(f_d) - W(f_meas)
        raw_d = -(W(f_meas) - W(prev_f)) / W(dt)
        d = W(d_before) + W(dt) / (W(self.tau_d) + W(dt)) * (raw_d - W(d_before))
        u_w = W(self.bias) + W(self.kp) * e + W(self.ki) * W(integral) + W(self.kd) * d
        self.d_filtered = d.checked("the filtered force derivative", names)
        u = u_w.checked("the PID command u", names)
        u_sat = float(np.clip(u, -self.u_max, self.u_max))
        step = e * W(dt)
        if self.anti_windup and self.ki > 0 and u_sat != u:
            excess = W(u_sat) - u_w
            if self.T_t < dt:
                step = step + excess / W(self.ki)
            else:
                step = step + excess * W(dt) / (W(self.ki) * W(self.T_t) if self._gain is None else W(self._gain))
        self.integral = (W(integral) + step).checked("the integral of the force error", names)
        return u, u_sat


def moving_average_lag(n: int, dt: float) -> float:
    """Delay (s) of an ``n``-sample moving average sampled every ``dt`` on a ramp: ``(n - 1) dt / 2``.

    The mean of ``r (t - k dt)`` for ``k = 0..n-1`` is ``r (t - (n - 1) dt / 2)``. Lesson 09 uses it
    for the textbook chapter's 10-sample force buffer (4.5 ms at 1 kHz).

    Examples
    --------
    >>> round(moving_average_lag(10, 1e-3) * 1000, 3)
    4.5
    """
    n = as_count(n, "n", minimum=1)
    return (n - 1) * _positive(dt, "dt") / 2


def simulate_1d(controller, wall: Wall, target, T: float = 1.0, dt: float = 1e-4, m: float = 1.0, x0: float = None,
                v0: float = 0.0, noise: float = 0.0, seed: int = 0, u_max: float = np.inf):
    """Simulate the 1-D plant under ``controller(t, x, v, f_meas, target(t) or target, dt)``.

    ``T`` and ``dt`` (s) are positive and finite; runs longer than
    :data:`gradelib.validation.MAX_STEPS` steps are refused before they start. ``noise`` is the
    force sensor's standard deviation (N), ``u_max`` the actuator limit (N, ``np.inf``: none).

    Returns a dict of arrays ``t, x, v, f`` (true contact force on the wall) and ``u``, each of
    shape (round(T / dt),).
    """
    _callable(controller, "controller")
    if not isinstance(wall, Wall):
        raise TypeError(f"wall must be a Wall, got {type(wall).__name__}")
    if not callable(target):
        as_real_scalar(target, "target")
    dt, T, m = _positive(dt, "dt"), _positive(T, "T"), _positive(m, "m")
    noise, seed, u_max = _non_negative(noise, "noise"), _seed(seed), _positive_or_inf(u_max, "u_max")
    n = _n_steps(T, dt)
    rng = np.random.default_rng(seed)
    x = wall.x_e if x0 is None else as_real_scalar(x0, "x0")
    v = as_real_scalar(v0, "v0")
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

    Any positive finite ``M``, ``K`` and non-negative ``B`` give finite values (``settling_2pct`` is
    inf only for ``B = 0``), heavily overdamped systems included: there the slow pole is ``K / q``
    with ``q = -(B + sqrt(B^2 - 4 M K)) / 2`` (no cancellation; ``np.roots`` gave 0 for
    ``(0.01, 1e300, 0.09)``). A value that does not fit in float64 raises ``ValueError`` naming it.

    Examples
    --------
    >>> r = second_order_metrics(1.0, 2.0, 100.0)
    >>> round(float(r["zeta"]), 3), round(float(r["wn"]), 3)
    (0.1, 10.0)
    """
    M, K = _positive(M, "M"), _positive(K, "K")
    B = _non_negative(B, "B")
    out = _second_order_direct(M, B, K)
    return out if out is not None else _second_order_wide(M, B, K)


def _second_order_direct(M, B, K):
    """The closed forms and ``np.roots`` as the lessons use them, or None where they are not to be trusted:
    ``M K`` or ``K / M`` outside the normal float64 range, a non-finite value, or poles whose sum and
    product are not ``-B / M`` and ``K / M`` (np.roots loses the slow pole of a heavily overdamped system)."""
    MK, KM = M * K, K / M
    if not (_TINY <= MK < _INF and _TINY <= KM < _INF):
        return None
    with np.errstate(all="ignore"):
        try:
            poles = np.roots([M, B, K])
        except np.linalg.LinAlgError:  # the normalised coefficients overflow
            return None
        if poles.shape != (2,) or not np.all(np.isfinite(poles)):
            return None
        wn = np.sqrt(K / M)
        zeta = B / (2 * np.sqrt(M * K))
        overshoot = float(np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))) if zeta < 1 else 0.0
        slow = float(np.min(np.abs(poles.real)))
        if zeta <= 0:
            settling = np.inf
        elif zeta < 1:
            settling = 4.0 / (zeta * wn)  # the envelope exp(-zeta w_n t) falls to 2%
        elif slow > 0:
            settling = 4.0 / slow  # overdamped: the slow real pole dominates
        else:
            return None
        wd = wn * np.sqrt(max(0.0, 1 - zeta**2))
        size = float(np.sum(np.abs(poles)))
        sound = (abs(poles[0] * poles[1] - KM) <= 1e-9 * KM and abs(poles[0] + poles[1] + B / M) <= 1e-9 * size
                 and all(np.isfinite(x) for x in (wn, zeta, overshoot, wd)) and (np.isfinite(settling) or B == 0))
    if not sound:
        return None
    return {"poles": poles, "wn": wn, "zeta": zeta, "overshoot": overshoot, "settling_2pct": settling, "wd": wd}


def _second_order_wide(M, B, K):
    """:func:`second_order_metrics` without over- or underflow: the poles from the stable forms (overdamped:
    ``q = -(B + sqrt(B^2 - 4 M K)) / 2``, poles ``q / M`` and ``K / q``, no cancellation), each result
    rounded to float64 once, a ``ValueError`` naming the arguments for one that does not fit."""
    names = _args(M=M, B=B, K=K)
    Mw, Bw, Kw = _Wide(M), _Wide(B), _Wide(K)
    wn_w = (Kw / Mw).sqrt()
    zeta_w = Bw / (2.0 * (Mw * Kw).sqrt())
    wn = np.float64(wn_w.checked("the natural frequency sqrt(K / M)", names))
    zeta = np.float64(zeta_w.checked("the damping ratio B / (2 sqrt(M K))", names))
    if B == 0:  # undamped: never settles (documented inf); a zeta that underflows to 0 still settles
        return {"poles": np.array([1j * wn, -1j * wn]), "wn": wn, "zeta": zeta, "overshoot": 1.0,
                "settling_2pct": np.inf, "wd": wn}
    if zeta < 1:
        s = math.sqrt((1.0 - zeta) * (1.0 + zeta))
        re = -(zeta_w * wn_w).checked("the poles' real part -B / (2 M)", names)
        wd = np.float64((wn_w * s).checked("the damped frequency", names))
        settling = (4.0 / (zeta_w * wn_w)).checked("the 2% settling time 8 M / B", names)
        return {"poles": np.array([complex(re, wd), complex(re, -wd)]), "wn": wn, "zeta": zeta,
                "overshoot": float(np.exp(-zeta * np.pi / s)), "settling_2pct": settling, "wd": wd}
    r = 1.0 / float(zeta)
    q = -(Bw * 0.5) * (1.0 + math.sqrt((1.0 - r) * (1.0 + r)))  # -(B + sqrt(B^2 - 4 M K)) / 2
    fast = (q / Mw).checked("the fast pole q / M", names)
    slow = (Kw / q).checked("the slow pole K / q", names)
    settling = (4.0 * abs(q) / Kw).checked("the 2% settling time 4 / |K / q|", names)
    return {"poles": np.array([fast, slow]), "wn": wn, "zeta": zeta, "overshoot": 0.0, "settling_2pct": settling,
            "wd": np.float64(0.0)}


def impedance_steady_state(K_d: float, k_e: float, x_d: float, x_e: float = 0.0) -> dict:
    """Rest point of impedance control against the wall: position, force and the offset from ``x_d``.

    At rest the controller's spring and the wall balance, ``K_d (x_d - x) = k_e (x - x_e) = f``, so
    ``x_ss = (K_d x_d + k_e x_e) / (K_d + k_e)``, ``f_ss = K_d k_e / (K_d + k_e) (x_d - x_e)`` and the
    robot stops short of its set point by ``x_d - x_ss = f_ss / K_d`` (m). Lesson 09 checks it
    against :func:`simulate_1d`.

    Examples
    --------
    >>> r = impedance_steady_state(500.0, 5000.0, 0.01)
    >>> round(r["x_ss"] * 1000, 3), round(r["f_ss"], 3), round(r["offset"] * 1000, 3)
    (0.909, 4.545, 9.091)
    """
    K_d, k_e = _positive(K_d, "K_d"), _positive(k_e, "k_e")
    x_d, x_e = as_real_scalar(x_d, "x_d"), as_real_scalar(x_e, "x_e")
    if x_d <= x_e:  # the set point is outside the wall: no contact at rest
        return {"x_ss": x_d, "f_ss": 0.0, "offset": 0.0}
    x_ss = (K_d * x_d + k_e * x_e) / (K_d + k_e)
    f_ss = K_d * k_e / (K_d + k_e) * (x_d - x_e)
    return {"x_ss": x_ss, "f_ss": f_ss, "offset": x_d - x_ss}


def step_metrics(t, y, y_final=None, band=0.02) -> dict:
    """Measured overshoot (fraction of the step) and settling time (within ``band``) of a step response.

    ``t`` (n,) increasing times (s) and ``y`` (n,) the response, n >= 2; ``y_final`` the value the
    step goes to (default ``y[-1]``), which must differ from ``y[0]``; ``band`` a positive fraction
    of the step. Returns ``{"overshoot", "settling"}`` (settling ``inf`` if it never settles).
    """
    t, y = as_shape(t, "t", (None,)), as_shape(y, "y", (None,))
    check_same_length(t=t, y=y)
    if len(t) < 2:
        raise ValueError(f"t and y must hold at least two samples, got {len(t)}")
    band = _positive(band, "band")
    y0 = y[0]
    y_final = y[-1] if y_final is None else as_real_scalar(y_final, "y_final")
    step = y_final - y0
    if step == 0:
        raise ValueError(f"y_final must differ from y[0] (a step response needs a step), both are {y0:g}")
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
        self.kp, self.kv, self.kf, self.ki, self.bv = (_non_negative(g, name) for g, name in
                                                       ((kp, "kp"), (kv, "kv"), (kf, "kf"), (ki, "ki"), (bv, "bv")))
        S = as_shape(S, "S", (2,))
        if np.any((S < 0) | (S > 1)):
            raise ValueError(f"S must hold selection weights in [0, 1] (1 = position-controlled), got {S.tolist()}")
        self.S = np.diag(S)
        self.integral = 0.0

    def __call__(self, t, p, v, f_meas, ref, dt):
        dt = _step(dt)
        x_d, v_d, f_d = ref
        integral = self.integral
        u_pos = self.m * (self.kp * (np.asarray(x_d) - p) + self.kv * (np.asarray(v_d) - v))
        e_f = f_d - f_meas[1]  # normal force error (pressing is positive)
        self.integral += e_f * dt
        # press with f_d plus PI correction, and damp the normal velocity
        u_force = np.array([0.0, -(f_d + self.kf * e_f + self.ki * self.integral) - self.bv * v[1]])
        I = np.eye(2)
        u = self.S @ u_pos + (I - self.S) @ u_force
        if math.isfinite(u[0] + u[1] + self.integral):  # inf or NaN in any of them (or a harmless overflow of the sum)
            return u
        return self._wide(integral, p, v, f_meas, (x_d, v_d, f_d), dt)

    def _wide(self, integral, p, v, f_meas, ref, dt):
        """The command again from the integral ``integral`` before the step, without over- or underflow; an
        axis whose selection weight is 0 contributes nothing (the float ``0 * inf`` was NaN)."""
        W = _Wide
        names = _args(m=self.m, kp=self.kp, kv=self.kv, kf=self.kf, ki=self.ki, bv=self.bv, dt=dt)
        (x_d, v_d), f_d = (np.broadcast_to(np.asarray(r, float), (2,)) for r in ref[:2]), float(ref[2])
        p, v, f_meas = (np.asarray(a, float) for a in (p, v, f_meas))
        e_f = W(f_d) - W(f_meas[1])
        integral = W(integral) + e_f * W(dt)
        self.integral = integral.checked("the integral of the normal-force error", names)
        u_force = (W(0.0), -(W(f_d) + W(self.kf) * e_f + W(self.ki) * integral) - W(self.bv) * W(v[1]))
        out = np.empty(2)
        for i in range(2):
            s = float(self.S[i, i])
            u_i = W(0.0)
            if s != 0:
                u_i = u_i + W(s) * (W(self.m) * (W(self.kp) * (W(x_d[i]) - W(p[i])) + W(self.kv) * (W(v_d[i]) - W(v[i]))))
            if s != 1:
                u_i = u_i + W(1.0 - s) * u_force[i]
            out[i] = u_i.checked(f"the hybrid command u[{i}]", names)
        return out


def simulate_planar(controller, reference, T=2.0, dt=1e-4, m=1.0, y_e=0.0, k_e=2.0e4, b_e=20.0, mu_table=0.2,
                    p0=(0.0, 0.0), noise=0.0, seed=0):
    """Planar point mass over a compliant table (normal ``+y``, surface at ``y_e``) with Coulomb
    friction ``mu_table`` opposing sliding. ``reference(t)`` returns ``(x_d (2,), v_d (2,), f_d)``.

    ``T``, ``dt`` (s), ``m`` (kg) positive; ``k_e``, ``b_e``, ``mu_table`` and ``noise``
    non-negative; runs longer than :data:`gradelib.validation.MAX_STEPS` steps are refused.

    Returns arrays ``t, p (n, 2), v (n, 2), f_normal, f_tangential`` with ``n = round(T / dt)``.
    """
    _callable(controller, "controller")
    _callable(reference, "reference")
    T, dt, m = _positive(T, "T"), _positive(dt, "dt"), _positive(m, "m")
    y_e = as_real_scalar(y_e, "y_e")
    k_e, b_e, mu_table, noise = (_non_negative(x, name) for x, name in
                                 ((k_e, "k_e"), (b_e, "b_e"), (mu_table, "mu_table"), (noise, "noise")))
    p0 = as_shape(p0, "p0", (2,))
    n = _n_steps(T, dt)
    rng = np.random.default_rng(_seed(seed))
    p, v = np.array(p0, float), np.zeros(2)
    out = {"t": np.empty(n), "p": np.empty((n, 2)), "v": np.empty((n, 2)), "f_normal": np.empty(n), "f_tangential": np.empty(n)}
    for k in range(n):
        t = k * dt
        pen = y_e - p[1]
        fn = max(k_e * pen - b_e * v[1], 0.0) if pen > 0 else 0.0  # table pushes up (NaN stays NaN)
        ft = -mu_table * fn * np.tanh(v[0] / 1e-3)  # regularised Coulomb friction
        if not -_INF < fn + ft < _INF:
            fn, ft = _table_forces(y_e, p, v, k_e, b_e, mu_table)
        F_ext = np.array([ft, fn])
        f_meas = np.array([-ft, fn]) + (rng.normal(0, noise, 2) if noise > 0 else 0.0)
        u = controller(t, p, v, f_meas, reference(t), dt)
        v_next = v + (u + F_ext) / m * dt
        p_next = p + v_next * dt
        if not math.isfinite(p_next[0] + p_next[1]):  # a non-finite v makes p non-finite too
            v_next, p_next = _planar_step(u, F_ext, p, v, m, dt)
        v, p = v_next, p_next
        out["t"][k], out["p"][k], out["v"][k], out["f_normal"][k], out["f_tangential"][k] = t, p, v, fn, ft
    return out


def _table_forces(y_e, p, v, k_e, b_e, mu_table):
    """:func:`simulate_planar`'s table forces ``(f_n, f_t)`` without over- or underflow (or a ValueError)."""
    W = _Wide
    names = _args(k_e=k_e, b_e=b_e, mu_table=mu_table, y_e=y_e)
    pen = W(y_e) - W(p[1])
    fn = W(0.0)
    if pen.sign() > 0:
        fn = W(k_e) * pen - W(b_e) * W(v[1])
        fn = fn if fn.sign() > 0 else W(0.0)
    ft = -(W(mu_table) * fn) * float(np.tanh(v[0] / 1e-3))
    return fn.checked("the table's normal force", names), ft.checked("the table's friction force", names)


def _planar_step(u, F_ext, p, v, m, dt):
    """:func:`simulate_planar`'s ``v, p`` update without over- or underflow (or a ValueError)."""
    u = np.asarray(u, float)
    if u.shape != (2,) or not np.isfinite(u).all():
        raise ValueError(f"controller must return a finite command u of shape (2,), got {u!r}")
    W = _Wide
    names = _args(m=m, dt=dt)
    v_next, p_next = np.empty(2), np.empty(2)
    for i in range(2):
        v_i = W(v[i]) + (W(u[i]) + W(F_ext[i])) / W(m) * W(dt)
        v_next[i] = v_i.checked(f"the velocity v[{i}]", names)
        p_next[i] = (W(p[i]) + v_i * W(dt)).checked(f"the position p[{i}]", names)
    return v_next, p_next


