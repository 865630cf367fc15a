"""Hidden cases of lesson 08's check (instructor only)."""

import numpy as np

from gradelib import planning
from gradelib.checks import Case


def _off_axis(axis, angle, rng):
    """A unit vector ``angle`` radians off the unit vector ``axis``, turned about it by a random amount."""
    t = np.cross(axis, rng.normal(size=3))
    t /= np.linalg.norm(t)
    return np.cos(angle) * axis + np.sin(angle) * t


def _antipodal_reference(p1, p2, n1_out, n2_out, mu):
    """The course's sampler asked for the pair itself: antipodal when it keeps it."""
    pairs = planning.antipodal_pairs(np.array([p1, p2], float), np.array([n1_out, n2_out], float), mu, width=(0.0, 10.0), count=2)
    return bool(pairs.size > 0)


def antipodal_hidden() -> list:
    rng = np.random.default_rng(1081)
    cases = []
    for k, (f1, f2, mu) in enumerate([(0.8, 0.7, 0.6), (0.5, 1.15, 0.4), (1.2, 0.3, 0.9)]):
        p1 = rng.normal(size=3).round(3) * 0.03
        p2 = p1 + rng.normal(size=3).round(3) * 0.02
        u = (p2 - p1) / np.linalg.norm(p2 - p1)
        half = np.arctan(mu)
        n1_out = -_off_axis(u, f1 * half, rng) * rng.uniform(0.3, 3.0)  # outward normals of any length
        n2_out = _off_axis(u, f2 * half, rng) * rng.uniform(0.3, 3.0)
        args = (p1, p2, n1_out, n2_out, mu)
        cases.append(Case(f"anti/hidden-{k}", "", args, "inward normals -n_out, normalised; u from p1 to p2; both contacts "
                          "strictly inside cones of half-angle atan(mu)", kind="bool", hidden=True,
                          reference=lambda args=args: _antipodal_reference(*args)))
    return cases


HIDDEN = {"check_antipodal": antipodal_hidden}
