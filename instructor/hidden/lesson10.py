"""Hidden cases of lesson 10's checks (instructor only)."""

import numpy as np

from gradelib import servo
from gradelib.checks import Case
from gradelib.checks.lesson10 import _camera_features


def interaction_hidden() -> list:
    rng = np.random.default_rng(110)
    x, y, Z = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0.5, 3.0)
    return [Case("L/random", "", (x, y, Z), "check your matrix against finite differences of the projection", hidden=True,
                 reference=lambda: servo.interaction_matrix(x, y, Z))]


def ibvs_hidden() -> list:
    rng = np.random.default_rng(1101)
    P = np.c_[rng.uniform(-0.15, 0.15, (5, 2)), np.zeros(5)].round(3)  # five points on the target plane
    X_star = servo.pose((np.pi, 0, 0), (0, 0, 0.8))
    X = X_star @ servo.pose(rng.uniform(-0.2, 0.2, 3).round(3), rng.uniform(-0.1, 0.1, 3).round(3))
    s, Z = _camera_features(X, P)
    s_star, _ = _camera_features(X_star, P)
    return [Case("ibvs/hidden-five", "", (s, s_star, Z, 0.7), "-lambda L(s, Z)^+ (s - s*), one 2 x 6 block per point at its "
                 "current feature and depth", hidden=True, reference=lambda: servo.ibvs_step(s, s_star, Z, gain=0.7))]


HIDDEN = {"check_interaction_matrix": interaction_hidden, "check_ibvs_step": ibvs_hidden}
