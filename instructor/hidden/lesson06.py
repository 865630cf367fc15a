"""Hidden cases of lesson 06's check (instructor only).

Random grasps drawn until they are in force closure with a clear margin (epsilon above 0.05), so
that an answer returning 0 for every unseen grasp fails, and one outside closure whose edge
wrenches span a full-dimensional hull (a signed distance would be negative there).
"""

import numpy as np

from gradelib import metrics
from gradelib.checks import Case


def _in_closure(rng, contacts: int, dim: int, mu: float, rho: float, margin: float = 0.05):
    """Points (about 5 cm from the origin) and inward forces of random lengths, redrawn until epsilon > margin."""
    while True:
        P = (0.05 * rng.normal(size=(contacts, dim))).round(3)
        N = -P / np.linalg.norm(P, axis=1, keepdims=True) + 0.5 * rng.normal(size=(contacts, dim))
        N = (N * rng.uniform(0.3, 3.0, size=(contacts, 1))).round(3)
        if metrics.ferrari_canny(N, P, mu, "L1", 8, rho) > margin:
            return N, P


def ferrari_hidden() -> list:
    rng = np.random.default_rng(106)
    N3, P3 = _in_closure(rng, 3, 3, 0.8, 0.05)
    N4, P4 = _in_closure(rng, 4, 3, 0.6, 0.07)
    N2, P2 = _in_closure(rng, 3, 2, 0.4, 0.05)
    # three contacts under the object, all pushing up: no downward force, so not in closure
    Pu = np.array([[0.03, 0.0, -0.02], [-0.02, 0.03, -0.02], [-0.01, -0.03, -0.02]])
    Nu = np.array([[0.1, 0.0, 1.0], [0.0, -0.2, 1.5], [0.1, 0.1, 0.8]])

    def ref(N, P, mu, rho):
        return lambda: metrics.ferrari_canny(N, P, mu, "L1", 8, rho)

    edges = "8 edges of cone_edges(f / |f|, mu, num_edges=8) per contact, torques / torque_scale, the L1 hull"
    return [
        Case("fc/spatial-3", "", (N3, P3, 0.8, 0.05), "a 3-D grasp in force closure: " + edges, kind="scalar", hidden=True,
             reference=ref(N3, P3, 0.8, 0.05)),
        Case("fc/spatial-4", "", (N4, P4, 0.6, 0.07), "a 3-D grasp of four contacts in force closure: " + edges, kind="scalar",
             hidden=True, reference=ref(N4, P4, 0.6, 0.07)),
        Case("fc/planar-3", "", (N2, P2, 0.4, 0.05), "a planar grasp of three contacts, forces of unequal lengths: normalise each", kind="scalar",
             hidden=True, reference=ref(N2, P2, 0.4, 0.05)),
        Case("fc/spatial-outside", "", (Nu, Pu, 0.3, 0.05), "outside force closure epsilon is 0, not negative", kind="scalar",
             hidden=True, reference=ref(Nu, Pu, 0.3, 0.05)),
    ]


HIDDEN = {"check_ferrari_canny": ferrari_hidden}
