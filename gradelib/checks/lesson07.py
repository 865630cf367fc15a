"""Exercise checks of lesson 07: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _recorded, run_check

def _grasp_frame_cases() -> list:
    from .. import planning

    rng = np.random.default_rng(107)
    c1, c2, com = rng.normal(size=(3, 3)).round(3)

    def frame(args, part, hint_value):
        def judge(fn):
            X = np.asarray(fn(*args), float)
            ref = planning.grasp_frame(*args)
            if X.shape != (4, 4):
                return False
            if part == "origin":
                return bool(np.allclose(X[:3, 3], ref[:3, 3]))
            if part == "y":
                return bool(np.allclose(X[:3, 1], ref[:3, 1]))
            if part == "z":
                return bool(np.allclose(X[:3, 2], ref[:3, 2]))
            if part == "degenerate":
                return bool(np.all(np.isfinite(X)) and np.allclose(X, ref))
            return bool(np.allclose(X, ref) and np.isclose(np.linalg.det(X[:3, :3]), 1.0))

        return judge

    simple = (np.array([0.0, -0.02, 0.05]), np.array([0.0, 0.02, 0.05]), np.zeros(3))
    return [
        Case("frame/origin", "origin at the midpoint", (), "the frame's origin is the midpoint of the two contacts", judge=frame(simple, "origin", None)),
        Case("frame/y", "y along the contact line", (), "y = (c2 - c1) / |c2 - c1|, from the first contact to the second", judge=frame(simple, "y", None)),
        Case("frame/z", "z toward the centre of mass", (), "z points from the midpoint toward the centre of mass, with its y component removed",
             judge=frame((c1, c2, com), "z", None)),
        Case("frame/full", "a right-handed rotation", (), "x = y cross z (not z cross y): the rotation must have determinant +1",
             judge=frame((c1, c2, com), "full", None)),
        Case("frame/degenerate", "centre of mass on the contact line", (),
             "z - (z . y) y is zero here: fall back to the most downward direction orthogonal to y, (0, 0, -1) with its y "
             "component removed, instead of dividing by a zero norm (the textbook chapter's frame turns NaN this way)",
             judge=frame((np.array([-0.02, 0.0, 0.05]), np.array([0.02, 0.0, 0.05]), np.array([0.01, 0.0, 0.05])), "degenerate", None)),
    ]


@_recorded
def check_grasp_frame(fn) -> CheckResult:
    """Check ``fn(c1, c2, com)`` -> the 4x4 parallel-jaw grasp frame (lesson 07)."""
    return run_check("check_grasp_frame", lambda: fn, _grasp_frame_cases())
