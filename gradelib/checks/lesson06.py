"""Exercise checks of lesson 06: visible cases, hints, catalogued mistakes and the check function.

``my_ferrari_canny(forces, points, mu, torque_scale)`` is the L1 Ferrari-Canny epsilon: the edges
of :func:`gradelib.closure.cone_edges` (2 in the plane, 8 in 3-D) of a unit normal force at each
contact, their wrenches with the torques divided by ``torque_scale``, and the distance from the
origin to the nearest facet of their convex hull, 0 outside force closure. Hidden cases (3-D and
planar grasps in closure, an outside grasp whose hull is full-dimensional) are in the instructor's
``instructor/hidden/lesson06.py``.
"""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check

forbids("check_ferrari_canny", "gradelib.metrics.ferrari_canny", "gradelib.metrics.edge_wrenches", "gradelib.metrics._epsilon",
        "gradelib.metrics._epsilon_linf_hull", "gradelib.metrics._epsilon_linf_facets")

SPEC = ("vectors", "vectors", "mu", "torque_scale")
"""Argument roles (:func:`gradelib.checks.framework.homework_args`): forces and points as lists of arrays first."""

RING_POINTS = 0.04 * np.array([[1.0, 0.0, 0.0], [-0.5, np.sqrt(3) / 2, 0.0], [-0.5, -np.sqrt(3) / 2, 0.0]])
"""Lesson 04's ring (lesson 06, section 2): three fingers 120 degrees apart, radius 4 cm."""

# a 3-D grasp in force closure with no symmetry: three contacts, inward forces of unequal lengths (N)
SKEW_POINTS = np.array([[-0.013, 0.057, 0.052], [-0.036, -0.015, -0.039], [0.053, -0.023, -0.017]])
SKEW_FORCES = np.array([[0.351, -2.262, -1.479], [0.826, 0.109, 0.787], [-2.208, 0.462, 1.023]])


def _reference(forces, points, mu, torque_scale) -> float:
    """The course's epsilon (evaluated when the cases are built, outside any check's guard)."""
    from .. import metrics

    return float(metrics.ferrari_canny(forces, points, mu, "L1", 8, torque_scale))


def _ferrari_cases() -> list:
    pair = (np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-0.05, 0.0], [0.05, 0.0]]))
    # planar, not in closure, yet the four edge wrenches span a tetrahedron: the origin lies outside it
    corner = (np.array([[1.0, 0.0], [0.0, 1.0]]), np.array([[-0.05, 0.0], [0.0, -0.05]]))
    ring = (-RING_POINTS, RING_POINTS)  # inward forces of length 0.04, not 1: normalise them
    skew = (SKEW_FORCES, SKEW_POINTS)
    edges_hint = ("in 3-D the 8 edges of cone_edges(f / |f|, mu, num_edges=8) at every contact (cone_edges' default is 4; "
                  "a pyramid rotated about the normal, from your own tangent axes, gives another epsilon)")
    return [
        Case("fc/closed-form", "planar antipodal pair, mu = 1", (*pair, 1.0, 0.05),
             "epsilon is the distance from the origin to the nearest facet of the hull of the edge wrenches: "
             "here 1/sqrt(1 + 1/mu^2 + (rho/(mu r))^2), each edge of unit normal force (f + mu t, not (f + mu t)/|f + mu t|)",
             kind="scalar", expected=1 / np.sqrt(3.0)),
        Case("fc/torque-scale", "torque scale 0.1 m", (*pair, 1.0, 0.1), "divide every torque by torque_scale before taking the hull",
             kind="scalar", expected=1 / np.sqrt(6.0)),
        Case("fc/flat", "mu = 0: a flat wrench set", (*pair, 0.0, 0.05),
             "without friction the two wrenches span a line: the hull is not full-dimensional (qhull raises QhullError), "
             "the origin is not interior, and epsilon is 0",
             kind="scalar", expected=0.0),
        Case("fc/outside", "outside closure, full-dimensional hull", (*corner, 0.3, 0.05),
             "the origin lies outside the hull, so some facet offset is negative: outside force closure epsilon is 0, not negative",
             kind="scalar", expected=_reference(*corner, 0.3, 0.05)),
        Case("fc/ring", "3-D ring of three fingers, mu = 0.5", (*ring, 0.5, 0.04),
             "three fingers in force closure in 3-D: " + edges_hint + "; forces of any length count as unit normal forces",
             kind="scalar", expected=_reference(*ring, 0.5, 0.04)),
        Case("fc/skew", "3-D grasp, forces of unequal lengths", (*skew, 0.7, 0.06),
             "normalise each force before building its cone (unit normal force at every contact); " + edges_hint,
             kind="scalar", expected=_reference(*skew, 0.7, 0.06)),
    ]


# ---------------------------------------------------------------- the catalogue of classic mistakes
def _edge_wrenches(forces, points, mu, torque_scale, num_edges=8, normalise=True, unit_magnitude=False, torque="divide"):
    """(M * k, n) edge wrenches built with numpy and cone_edges (no forbidden reference), with the variations of the mistakes."""
    from ..closure import cone_edges

    forces, points = np.asarray(forces, float), np.asarray(points, float)
    d = forces.shape[1]
    rows = []
    for f, p in zip(forces, points):
        for e in cone_edges(f / np.linalg.norm(f) if normalise else f, mu, num_edges=num_edges):
            if unit_magnitude:
                e = e / np.linalg.norm(e)
            tau = p[0] * e[1] - p[1] * e[0] if d == 2 else np.cross(p, e)
            tau = np.atleast_1d(tau) / torque_scale if torque == "divide" else np.atleast_1d(tau) * (torque_scale if torque == "multiply" else 1.0)
            rows.append(np.concatenate([e, tau]))
    return np.array(rows)


def _offsets(W):
    from scipy.spatial import ConvexHull

    return -ConvexHull(W).equations[:, -1]


def _hull_epsilon(W, clamp=True, guard=True) -> float:
    from scipy.spatial import QhullError

    if guard and np.linalg.matrix_rank(W - W.mean(axis=0)) < W.shape[1]:
        return 0.0
    try:
        offsets = _offsets(W)
    except QhullError:
        if not guard:
            raise
        return 0.0
    return float(max(0.0, offsets.min())) if clamp else float(offsets.min())


def _mistake(**options):
    hull = {k: options.pop(k) for k in ("clamp", "guard") if k in options}
    return lambda f, p, mu, rho: _hull_epsilon(_edge_wrenches(f, p, mu, rho, **options), **hull)


_LINF_SEEN: dict = {}


def _linf(f, p, mu, rho) -> float:
    """The L-infinity epsilon: the Minkowski sum of conv({0} U edges_i) over the contacts (qhull on
    729 points in 6-D for three spatial contacts, about a second: remembered per grasp)."""
    forces = np.asarray(f, float)
    key = (forces.tobytes(), np.asarray(p, float).tobytes(), float(mu), float(rho))
    if key not in _LINF_SEEN:
        _LINF_SEEN[key] = _linf_hull(forces, p, mu, rho)
    return _LINF_SEEN[key]


def _linf_hull(forces, p, mu, rho) -> float:
    n = 3 if forces.shape[1] == 2 else 6
    W = _edge_wrenches(forces, p, mu, rho)
    per = len(W) // len(forces)
    total = np.zeros((1, n))
    for i in range(len(forces)):
        own = np.vstack([np.zeros(n), W[i * per:(i + 1) * per]])
        total = (total[:, None, :] + own[None, :, :]).reshape(-1, n)
    return _hull_epsilon(total)


LINF = Mistake("Linf", "you computed the L-infinity epsilon (the Minkowski sum of the contacts' cones, each normal force at most 1): "
               "the exercise asks for L1, the convex hull of the union of all edge wrenches (the normal forces sum to at most 1)", _linf)
NO_TORQUE_SCALE = Mistake("no torque scale", "your torques are not divided by torque_scale: divide the torque part of every "
                          "edge wrench (tau / rho) before taking the hull", _mistake(torque="none"))
TORQUE_TIMES_SCALE = Mistake("torque times scale", "you multiplied the torques by torque_scale: divide them (tau / rho), "
                             "which makes them forces of the same units", _mistake(torque="multiply"))
UNIT_MAGNITUDE = Mistake("unit-magnitude edges", "your edges have length 1 (f + mu t normalised): each edge must have unit NORMAL "
                         "force, e = n + mu t with |n| = 1, of length sqrt(1 + mu^2)", _mistake(unit_magnitude=True))
NOT_NORMALISED = Mistake("forces not normalised", "you built the cones on the forces as given: normalise each force first "
                         "(cone_edges(f / |f|, mu, 8)), epsilon is per unit normal force", _mistake(normalise=False))
FOUR_EDGES = Mistake("4 edges", "you used 4 edges per cone in 3-D (cone_edges' default): the exercise asks for 8, "
                     "cone_edges(f, mu, num_edges=8)", _mistake(num_edges=4))
SIGNED = Mistake("negative outside closure", "outside force closure you return the nearest facet's signed offset, which is "
                 "negative: epsilon is 0 there, max(0, min offset)", _mistake(clamp=False))
FLAT_CRASH = Mistake("flat hull", "your function fails on a wrench set that is not full-dimensional (qhull's QhullError): "
                     "such a grasp is not in closure, return 0 (check the rank or catch QhullError)", _mistake(guard=False))

MISTAKES = (LINF, NO_TORQUE_SCALE, TORQUE_TIMES_SCALE, UNIT_MAGNITUDE, NOT_NORMALISED, FOUR_EDGES, SIGNED, FLAT_CRASH)


@_recorded
@diagnoses(*MISTAKES)
def check_ferrari_canny(fn) -> CheckResult:
    """Check ``fn(forces, points, mu, torque_scale)`` -> the L1 Ferrari-Canny epsilon (lesson 06).

    2 cone edges in the plane, the 8 of ``cone_edges(f / |f|, mu, num_edges=8)`` in 3-D, unit normal
    force, torques divided by ``torque_scale``; 0 outside force closure. Forces and points may be
    taken as (M, d) arrays or lists of M arrays; any length of force counts as a unit normal force.
    """
    return run_check("check_ferrari_canny", calling(fn, SPEC), _ferrari_cases())
