"""Hidden cases of lesson 03's checks (instructor only).

Against the catalogued mistakes of ``gradelib/checks/lesson03.py`` (``tests/test_checks.py``
checks that every hidden case fails at least one): two hard fingers in 3-D (no rank test), random
planar grasps with non-unit forces and per-contact friction (unscaled tangents, one coefficient for
all), random planar and spatial pairs for the two-finger test (non-unit normals, per-contact
friction), and five placements of f1 for the minimum friction (one with c = a), valued by bisection on the LP (not
by the closed form; ``tests/test_checks.py`` checks that the two agree).
"""

import numpy as np

from gradelib import closure
from gradelib.checks import Case, square_grasp
from gradelib.checks.lesson03 import DECIMALS


def force_hidden() -> list:
    rng = np.random.default_rng(103)
    hard_n, hard_p = np.array([[1.0, 0, 0], [-1, 0, 0]]), np.array([[-1.0, 0, 0], [1, 0, 0]])
    cases = [
        Case("force/3d-two-hard", "", (hard_n, hard_p, 1.0),
             "two hard point contacts are never force closure in 3-D (no torque about their line)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure(hard_n, hard_p, 1.0)),
    ]
    for k in range(6):
        f = rng.normal(size=(3, 2)).round(3) * rng.uniform(0.3, 3.0, (3, 1)).round(2)
        p = rng.normal(size=(3, 2)).round(3)
        m = (rng.uniform(0.0, 1.0, 3) * (rng.uniform(size=3) > 0.3)).round(3)
        cases.append(Case(f"force/planar-random-{k + 1}", "", (f, p, m), "planar case, forces of any length, one mu per contact",
                          kind="bool", hidden=True, reference=lambda f=f, p=p, m=m: closure.is_in_force_closure(f, p, m)))
    return cases


def two_contact_hidden() -> list:
    rng = np.random.default_rng(104)
    P = rng.normal(size=(20, 2, 2)).round(3)
    N = ((-P + 0.6 * rng.normal(size=(20, 2, 2))) * rng.uniform(0.3, 3.0, (20, 2, 1))).round(3)
    MU = rng.uniform(0.1, 1.0, (20, 2)).round(3)
    P3 = rng.normal(size=(20, 2, 3)).round(3)
    N3 = (-P3 + 0.4 * rng.normal(size=(20, 2, 3))).round(3)
    MU3 = rng.uniform(0.1, 1.0, (20, 2)).round(3)
    return [
        Case("two/random", "", (P, N, MU), "compare with the LP is_in_force_closure on random planar pairs",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(P, N, MU)),
        Case("two/random-3d", "", (P3, N3, MU3), "the same test on random spatial (soft-finger) pairs",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(P3, N3, MU3)),
    ]


def _bisected_min_friction(h, c, a):
    """The square's minimum friction by bisection on the LP verdict (a second method, not the closed form)."""
    forces, points = square_grasp(h, c, a)
    value = closure.minimum_friction(lambda mu: closure.is_in_force_closure(forces, points, [mu, 0.0, 0.0]))
    return round(value, DECIMALS) if np.isfinite(value) else value


MIN_FRICTION_PLACEMENTS = {"mu/right": (0.4, 0.35, 0.05), "mu/left": (0.8, 0.2, -0.3), "mu/steep": (0.25, 0.45, 0.05),
                           "mu/low": (0.8, -0.2, -0.4), "mu/boundary-left": (0.7, -0.2, -0.2)}


def min_friction_hidden() -> list:
    offset = "f1 is at (a, 0) now: the line from f1 to (c, h), where f2 and f3 meet, has horizontal run c - a, not c"
    hints = {"mu/right": offset, "mu/left": offset + " (a < 0 adds to the run: the sign of a matters)",
             "mu/steep": "check which length goes on top of your ratio: mu is the tangent of the angle from f1's (vertical) "
                         "normal, run over rise",
             "mu/low": offset + "; c may be negative too, only c > a matters",
             "mu/boundary-left": "with c = a no friction suffices (strict): np.inf"}
    return [Case(cid, "", args, hints[cid], kind="scalar", hidden=True, reference=lambda args=args: _bisected_min_friction(*args))
            for cid, args in MIN_FRICTION_PLACEMENTS.items()]


HIDDEN = {"check_force_closure": force_hidden, "check_two_contact": two_contact_hidden,
          "check_min_friction_square": min_friction_hidden}
