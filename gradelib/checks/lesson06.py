"""Exercise checks of lesson 06: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _run_split

def _ferrari_cases() -> list:
    from .. import metrics

    rng = np.random.default_rng(106)
    P = rng.normal(size=(3, 3)).round(3)
    N = (-P + 0.3 * rng.normal(size=(3, 3))).round(3)

    def value(args, expected):
        return lambda fn: bool(np.isclose(float(fn(*args)), expected, rtol=1e-6, atol=1e-9))

    pair = (np.array([[1.0, 0], [-1.0, 0]]), np.array([[-0.05, 0], [0.05, 0]]))
    return [
        Case("fc/closed-form", "planar antipodal pair", (), "epsilon is the distance from the origin to the nearest facet of the hull of the edge wrenches",
             judge=value((*pair, 1.0, 0.05), 1 / np.sqrt(3.0))),
        Case("fc/torque-scale", "torque scale 0.1 m", (), "divide every torque by torque_scale before taking the hull",
             judge=value((*pair, 1.0, 0.1), 1 / np.sqrt(1 + 1 + 4.0))),
        Case("fc/outside", "not force closure", (), "outside force closure the origin is not inside the hull: epsilon is 0, not negative",
             judge=value((*pair, 0.0, 0.05), 0.0)),
        Case("fc/spatial", "", (N, P, 0.8, 1.0), "spatial case: 8 pyramid edges of unit normal force per contact, 6-D hull",
             kind="scalar", hidden=True, reference=lambda: metrics.ferrari_canny(N, P, 0.8, "L1", 8, 1.0)),
    ]


def check_ferrari_canny(fn) -> CheckResult:
    """Check ``fn(forces, points, mu, torque_scale)`` -> L1 Ferrari-Canny epsilon, 8 edges in 3-D (lesson 06)."""
    return _run_split("check_ferrari_canny", _ferrari_cases(), lambda: fn, fn)
