"""Hidden cases of lesson 04's checks (instructor only).

Against the catalogued mistakes of ``gradelib/checks/lesson04.py`` (``tests/test_checks_lesson04.py``
checks that every hidden case fails at least one of them): a spatial grasp map of three contacts
with normals not of unit length and a planar one of three contacts (the frame, torque and layout
mistakes); the canonical form and the optimisation on the ring (weight) and on grasps with a
frictionless contact (a planar support under a load with a torque, the ring with a finger on top:
the programs without f_n >= 0, with one friction coefficient for all, with f x p); the
precomputation on a tilted three-finger grasp with normals not of unit length (the combination
rules, exact on the axes).

Expected values are computed from the course's references when the case is judged (``reference``),
in the grader, outside the student's code; the precomputation's cases are judged by a property, so
the optima they compare with are computed here, before the check runs.
"""

import numpy as np

from gradelib import socp
from gradelib.checks import Case
from gradelib.checks.lesson04 import PUSH_HINT, _admissible, ring_grasp, tilted_grasp, topped_ring


def _largest(forces) -> float:
    return float(np.linalg.norm(np.asarray(forces, float), axis=1).max())


def map_hidden() -> list:
    rng = np.random.default_rng(105)
    n3, p3 = rng.normal(size=(3, 3)).round(3), rng.normal(size=(3, 3)).round(3)
    n2, p2 = rng.normal(size=(3, 2)).round(3), rng.normal(size=(3, 2)).round(3)
    return [
        Case("map/random", "", (n3, p3), "spatial case with three contacts (normalise the normals first)",
             kind="grasp_map", hidden=True, reference=lambda: socp.grasp_map(n3, p3)),
        Case("map/planar-random", "", (n2, p2), "planar case with three contacts: blocks [t_i, n_i; p_i x t_i, p_i x n_i]",
             kind="grasp_map", hidden=True, reference=lambda: socp.grasp_map(n2, p2)),
    ]


def _objective(args) -> float:
    return float(socp.solve_socp_canonical(socp.socp_canonical_form(*args))[-1])


def canonical_hidden() -> list:
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.4, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]))
    planar_support = (np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]), np.array([[-1.0, 0.0], [1.0, 0.0], [0.3, -1.0]]),
                      np.array([0.5, 0.5, 0.0]), np.array([0.2, 1.0, -0.3]))
    return [
        Case("canon/ring", "", ring, "three contacts: one friction cone and one epigraph cone per contact",
             kind="scalar", hidden=True, reference=lambda: _objective(ring)),
        Case("canon/planar-support", "", planar_support, PUSH_HINT, kind="scalar", hidden=True,
             reference=lambda: _objective(planar_support)),
    ]


def optimization_hidden() -> list:
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.6, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]))
    topped = (*topped_ring(), np.array([0.5, 0.0, -3.0, 0.0, 0.02, 0.0]))
    return [
        Case("opt/ring", "", ring, "three contacts on a ring: each carries a third of the weight",
             kind="scalar", hidden=True, reference=lambda: _largest(socp.grasp_optimization(*ring))),
        Case("opt/topped-ring", "", topped, PUSH_HINT + " (here a frictionless finger on top)",
             kind="scalar", hidden=True, reference=lambda: _largest(socp.grasp_optimization(*topped))),
    ]


def precompute_hidden() -> list:
    normals, points, mu, _ = tilted_grasp()
    grasp = (normals, points, mu)
    units = socp.unit_wrenches(3)
    optima = np.array([_largest(socp.grasp_optimization(*grasp, 1.5 * u)) for u in units])
    queries = np.random.default_rng(108).normal(size=(4, 6)) * np.array([1, 1, 1, 0.05, 0.05, 0.05])

    def heuristic(fc):
        on_axes = np.array([_largest(fc(1.5 * u)) for u in units])
        if not np.allclose(on_axes, optima, rtol=1e-4):
            return False
        solutions = np.array([np.asarray(fc(u), float) for u in units])
        for w in queries:
            got = np.asarray(fc(w), float)
            want = (np.einsum("j,jmd->md", np.maximum(w, 0.0), solutions[0::2])
                    + np.einsum("j,jmd->md", np.maximum(-w, 0.0), solutions[1::2]))
            if not (_admissible(got, *grasp, w) and np.allclose(got, want, rtol=1e-6, atol=1e-9 * max(1.0, np.abs(got).max()))):
                return False
        return True

    return [
        Case("pre/tilted", "", grasp, "three tilted fingers (normals not of unit length): the heuristic of (9), exact on "
             "the axes, admissible everywhere", hidden=True, judge=heuristic),
    ]


HIDDEN = {"check_grasp_map": map_hidden, "check_canonical_form": canonical_hidden,
          "check_grasp_optimization": optimization_hidden, "check_precompute": precompute_hidden}
