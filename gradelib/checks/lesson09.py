"""Exercise checks of lesson 09: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _run_split, run_check

def _impedance_cases() -> list:
    from .. import control

    def law_value(args, expected):
        return lambda fn: bool(np.isclose(float(fn(*args)), expected, rtol=1e-9, atol=1e-9))

    def steady(fn):
        ctrl = lambda t, x, v, f, x_d, dt: fn(x, v, f, x_d, 1.0, 60.0, 500.0, 3.0)  # noqa: E731
        run = control.simulate_1d(ctrl, control.Wall(0.0, 5000.0), 0.01, T=1.0, m=3.0)
        return bool(abs(run["f"][-1] - 500 * 5000 / 5500 * 0.01) < 1e-3)

    def rest_position(fn):
        ctrl = lambda t, x, v, f, x_d, dt: fn(x, v, f, x_d, 1.0, 60.0, 500.0, 3.0)  # noqa: E731
        run = control.simulate_1d(ctrl, control.Wall(0.0, 5000.0), 0.01, T=1.0, m=3.0)
        return bool(abs(run["x"][-1] - control.impedance_steady_state(500.0, 5000.0, 0.01)["x_ss"]) < 1e-6)

    ref = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * v - K * (x - x_d)) / M) + f  # noqa: E731
    return [
        Case("imp/free", "free space, behind x_d", (), "the stiffness pulls x toward x_d: -K_d (x - x_d), not -K_d (x_d - x)",
             judge=law_value((0.0, 0.0, 0.0, 0.01, 1.0, 20.0, 500.0, 1.0), ref(0.0, 0.0, 0.0, 0.01, 1.0, 20.0, 500.0, 1.0))),
        Case("imp/damping", "moving, free space", (), "the damper opposes the measured velocity: -B_d xdot",
             judge=law_value((0.0, 0.3, 0.0, 0.0, 1.0, 20.0, 500.0, 1.0), ref(0.0, 0.3, 0.0, 0.0, 1.0, 20.0, 500.0, 1.0))),
        Case("imp/contact", "in contact", (), "F_ext = -f_meas: the sensor reports the force on the wall; cancel F_ext with -F_ext",
             judge=law_value((0.002, 0.0, 10.0, 0.01, 1.0, 20.0, 500.0, 3.0), ref(0.002, 0.0, 10.0, 0.01, 1.0, 20.0, 500.0, 3.0))),
        Case("imp/mass", "a heavier robot", (), "u = m a_ref - F_ext: scale the reference acceleration by the robot's mass m",
             judge=law_value((0.0, 0.1, 0.0, 0.01, 1.0, 20.0, 500.0, 4.0), ref(0.0, 0.1, 0.0, 0.01, 1.0, 20.0, 500.0, 4.0))),
        Case("imp/steady", "steady force in simulation", (), "in contact the steady force must be K_d k_e / (K_d + k_e) (x_d - x_e)",
             judge=steady),
        Case("imp/rest", "rest position in simulation", (),
             "the robot yields to the wall: it rests at K_d x_d / (K_d + k_e), f / K_d short of x_d (a law that reaches x_d is a position controller)",
             judge=rest_position),
    ]


def check_impedance_law(fn) -> CheckResult:
    """Check ``fn(x, v, f_meas, x_d, M_d, B_d, K_d, m)`` -> control force (lesson 09)."""
    return run_check("check_impedance_law", lambda: fn, _impedance_cases())


def _contact_metric_cases() -> list:
    def metric(index, args, expected, rtol=1e-9):
        return lambda fn: bool(np.isclose(float(fn(*args)[index]), expected, rtol=rtol))

    a = (1.0, 60.0, 500.0, 5000.0, 0.01, 0.0)
    b = (2.0, 40.0, 300.0, 500.0, 0.004, 0.001)
    return [
        Case("cm/zeta", "damping ratio", (), "zeta = B_d / (2 sqrt(M_d (K_d + k_e))): the wall's stiffness adds to K_d",
             judge=metric(0, a, 60.0 / (2 * np.sqrt(5500.0)))),
        Case("cm/wn", "natural frequency", (), "w_n = sqrt((K_d + k_e) / M_d)", judge=metric(1, a, np.sqrt(5500.0))),
        Case("cm/force", "steady contact force", (), "springs in series: f = K_d k_e / (K_d + k_e) (x_d - x_e)",
             judge=metric(2, a, 500 * 5000 / 5500 * 0.01)),
        Case("cm/offset", "", b, "use x_d - x_e, not x_d alone", kind="scalar", hidden=True,
             reference=lambda: 300 * 500 / 800 * 0.003),
    ]


def check_contact_metrics(fn) -> CheckResult:
    """Check ``fn(M_d, B_d, K_d, k_e, x_d, x_e)`` -> ``(zeta, w_n, f_ss)`` (lesson 09)."""
    return _run_split("check_contact_metrics", _contact_metric_cases(), lambda: fn, lambda *args: fn(*args)[2])
