"""Exercise checks of lesson 08: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _recorded, run_check

def _antipodal_cases() -> list:
    def verdict(args, expected):
        return lambda fn: bool(fn(*args)) == expected

    a, b35, b45 = np.deg2rad(20.0), np.deg2rad(35.0), np.deg2rad(45.0)
    side = ([-0.02, 0, 0], [0.02, 0, 0])
    return [
        Case("anti/box", "opposite box faces", (), "use inward normals: -n_out . u > cos(atan mu) at the first contact",
             judge=verdict((*side, [-1, 0, 0], [1, 0, 0], 0.3), True)),
        Case("anti/outward", "normals pointing at each other", (), "outward normals that point toward each other mean the line leaves the object: not antipodal",
             judge=verdict((*side, [1, 0, 0], [-1, 0, 0], 0.3), False)),
        Case("anti/cone", "20 degrees off, mu = 0.3", (), "the cone half-angle is atan(mu) = 16.7 deg here, not a fixed 60 deg",
             judge=verdict((*side, [-np.cos(a), np.sin(a), 0], [1, 0, 0], 0.3), False)),
        Case("anti/inside", "20 degrees off, mu = 0.5", (), "atan(0.5) = 26.6 deg: 20 deg is inside the cone",
             judge=verdict((*side, [-np.cos(a), np.sin(a), 0], [1, 0, 0], 0.5), True)),
        Case("anti/textbook_mu_in", "35 degrees off, mu = 0.8", (), "atan(0.8) = 38.7 deg: 35 deg is inside the cone (compare cosines, not mu)",
             judge=verdict((*side, [-np.cos(b35), np.sin(b35), 0], [np.cos(b35), np.sin(b35), 0], 0.8), True)),
        Case("anti/textbook_mu_out", "45 degrees off, mu = 0.8", (),
             "atan(0.8) = 38.7 deg: 45 deg is outside; the textbook chapter's fixed threshold (dot > 0.5, 60 deg) accepts it",
             judge=verdict((*side, [-np.cos(b45), np.sin(b45), 0], [np.cos(b45), -np.sin(b45), 0], 0.8), False)),
    ]


@_recorded
def check_antipodal(fn) -> CheckResult:
    """Check ``fn(p1, p2, n1_out, n2_out, mu)`` -> bool, the antipodal test with outward normals (lesson 08)."""
    return run_check("check_antipodal", lambda: fn, _antipodal_cases())
