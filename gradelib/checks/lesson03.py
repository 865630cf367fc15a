"""Exercise checks of lesson 03: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .. import closure
from .grasps import square_grasp
from .framework import Case, CheckResult, _recorded, calling, run_check
from .lesson02 import LINPROG_HINT

def _force_cases() -> list:
    rng = np.random.default_rng(103)
    fs, ps, ms = rng.normal(size=(3, 2)).round(3), rng.normal(size=(3, 2)).round(3), rng.uniform(0.1, 1.0, 3).round(3)
    sq_f, sq_p = square_grasp(0.5, 0.25)
    angles = 2 * np.pi * np.arange(3) / 3
    ring = np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    antipodal = (np.array([[1.0, 0], [-1, 0]]), np.array([[-1.0, 0], [1, 0]]))
    return [
        Case("force/antipodal", "antipodal pair, mu = 0.5", (*antipodal, 0.5),
             "use the cone edges of every contact as the columns of F, then the form-closure LP",
             kind="bool", expected=True),
        Case("force/frictionless", "antipodal pair, mu = 0", (*antipodal, 0.0),
             "a frictionless contact contributes only its normal; two normals cannot resist a sideways force "
             "(and if your LP finds k anyway: " + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("force/square-06", "square, mu = 0.6", (sq_f, sq_p, np.array([0.6, 0.0, 0.0])),
             "only f1 has friction here: frictionless contacts keep one column each",
             kind="bool", expected=True),
        Case("force/square-boundary", "square, mu at threshold", (sq_f, sq_p, np.array([0.5, 0.0, 0.0])),
             "closure is strict: with k >= 1 (not k >= 0) the boundary case is infeasible (" + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("force/3d-two-hard", "", (np.array([[1.0, 0, 0], [-1, 0, 0]]), np.array([[-1.0, 0, 0], [1, 0, 0]]), 1.0),
             "two hard point contacts are never force closure in 3-D (no torque about their line)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 1.0)),
        Case("force/3d-ring", "", (-ring, ring, 0.3),
             "spatial case: 4-edge pyramids, 6-D wrenches (f, p x f)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure(-ring, ring, 0.3)),
        Case("force/planar-random", "", (fs, ps, ms), "planar case with friction on every contact",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure(fs, ps, ms)),
    ]


@_recorded
def check_force_closure(fn) -> CheckResult:
    """Check ``fn(forces, points, friction_coeffs)`` -> bool (lesson 03).

    ``fn`` gets the homework's argument types (lists of arrays, one friction coefficient per
    contact), or the lesson's (arrays, a number for all) if it fails on those.
    """
    return run_check("check_force_closure", calling(fn, ("vectors", "vectors", "coeffs")), _force_cases())


def _two_contact_cases() -> list:
    rng = np.random.default_rng(104)
    P = rng.normal(size=(20, 2, 2)).round(3)
    N = (-P + 0.6 * rng.normal(size=(20, 2, 2))).round(3)
    MU = rng.uniform(0.1, 1.0, (20, 2)).round(3)
    line = np.array([[-1.0, 0.0], [1.0, 0.0]])
    tilt = np.array([[np.cos(0.48), np.sin(0.48)], [-1.0, 0.0]])  # between atan(0.5) and 0.5 rad
    batch_p = np.stack([line, line, line])
    batch_n = np.stack([[[1.0, 0], [-1, 0]], tilt, [[-1.0, 0], [1, 0]]])
    soft_p = np.array([[0.0, 0.0, -1.0], [0.0, 0.1, 1.0]])
    return [
        Case("two/squeeze", "squeezing pair", (line, np.array([[1.0, 0], [-1, 0]]), 0.2),
             "squeezing: the unit vector from contact 0 to 1 must lie inside cone 0, its opposite inside cone 1",
             kind="bools", expected=True),
        Case("two/expand", "expanding pair", (line, np.array([[-1.0, 0], [1, 0]]), 0.2),
             "expanding grasp (fingers push apart, as inside a ring): test the opposite directions too",
             kind="bools", expected=True),
        Case("two/outside", "line outside one cone", (line, tilt, 0.5),
             "compare the angle between normal and line with atan(mu), not with mu itself",
             kind="bools", expected=False),
        Case("two/frictionless", "mu = 0", (line, np.array([[1.0, 0], [-1, 0]]), 0.0),
             "strict inequality: with mu = 0 the cone is a ray and two frictionless fingers are never force closure",
             kind="bools", expected=False),
        Case("two/batch", "stack of three grasps", (batch_p, batch_n, 0.5),
             "accept stacks of grasps, shape (..., 2, d), and return one verdict per grasp",
             kind="bools", expected=[True, False, True]),
        Case("two/soft-3d", "", (soft_p, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]), 0.3),
             "the same test in 3-D (soft fingers): nothing in it is planar-only",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(soft_p, [[0, 0, 1.0], [0, 0, -1.0]], 0.3)),
        Case("two/random", "", (P, N, MU), "compare with the LP is_in_force_closure on random planar pairs",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(P, N, MU)),
    ]


@_recorded
def check_two_contact(fn) -> CheckResult:
    """Check ``fn(points, normals, friction_coeffs)`` -> verdicts of the two-finger test (lesson 03)."""
    return run_check("check_two_contact", fn, _two_contact_cases())


def _bisected_min_friction(h, c, a):
    """The square's minimum friction by bisection on the LP verdict (sealing only; a second method)."""
    forces, points = square_grasp(h, c, a)
    return closure.minimum_friction(lambda mu: closure.is_in_force_closure(forces, points, [mu, 0.0, 0.0]))


def _is_never(value) -> bool:
    return bool(np.isposinf(np.asarray(value, dtype=float).item()))


def _min_friction_cases() -> list:
    """``fn(h, c, a)``: f1 moved to (a, 0) on the bottom face; the answer is (c - a) / h for c > a.

    The hidden values are sealed from a bisection with the LP (``closure.minimum_friction``),
    not from the closed form; ``tests/test_checks.py`` checks that the two agree.
    """
    offset = "f1 is at (a, 0) now: the line from f1 to (c, h), where f2 and f3 meet, has horizontal run c - a, not c"
    return [
        Case("mu/homework", "the homework: a = 0", (0.5, 0.25, 0.0),
             "with a = 0 this is the derivation of section 2: f2 and f3 meet at (c, h); f1's cone must contain the line from f1 to that point",
             kind="scalar", expected=0.5),
        Case("mu/never", "c < a: no friction suffices", (0.5, 0.1, 0.3),
             "with c <= a the balance needs k_3 = mu (a_+ - a_-) <= 0 (f1's friction would have to push left, "
             "like f3): not closure for any mu, return np.inf (not abs(c - a) / h, 0 or nan)",
             judge=_is_never),
        Case("mu/right", "", (0.5, 0.4, 0.1), offset, kind="scalar", hidden=True,
             reference=lambda: _bisected_min_friction(0.5, 0.4, 0.1)),
        Case("mu/left", "", (0.8, 0.2, -0.3), offset + " (a < 0 adds to the run: the sign of a matters)",
             kind="scalar", hidden=True, reference=lambda: _bisected_min_friction(0.8, 0.2, -0.3)),
        Case("mu/steep", "", (0.25, 0.45, 0.05),
             "check which length goes on top of your ratio: mu is the tangent of the angle from f1's (vertical) normal, run over rise",
             kind="scalar", hidden=True, reference=lambda: _bisected_min_friction(0.25, 0.45, 0.05)),
        Case("mu/low", "", (0.9, -0.2, -0.35), offset + "; c may be negative too, only c > a matters",
             kind="scalar", hidden=True, reference=lambda: _bisected_min_friction(0.9, -0.2, -0.35)),
    ]


@_recorded
def check_min_friction_square(fn) -> CheckResult:
    """Check ``fn(h, c, a)`` -> the minimum friction of the square grasp with f1 at (a, 0) (lesson 03, exercise 3)."""
    return run_check("check_min_friction_square", fn, _min_friction_cases())
