"""Hidden cases of lesson 12's checks (instructor only)."""

import numpy as np

from gradelib import bandits, gqcnn
from gradelib.checks import Case
from gradelib.checks.lesson12 import _wrap


def beta_update_hidden() -> list:
    rng = np.random.default_rng(112)
    a0, b0 = rng.uniform(0.5, 4.0, 2).round(2)
    outcomes = (rng.random(23) < 0.7).astype(int)
    return [Case("beta/hidden", "", (float(a0), float(b0), outcomes.tolist()), "add successes to alpha and failures to beta",
                 hidden=True, reference=lambda: list(bandits.beta_update(float(a0), float(b0), outcomes)))]


def thompson_hidden() -> list:
    rng = np.random.default_rng(1212)
    a5, b5 = rng.uniform(1, 20, 6).round(1).tolist(), rng.uniform(1, 20, 6).round(1).tolist()
    return [Case("ts/hidden", "", (a5, b5, 77), "one draw per arm from one generator seeded once, in arm order; return the index",
                 kind="scalar", hidden=True, reference=lambda: bandits.thompson_choice(a5, b5, np.random.default_rng(77)))]


def crop_angle_hidden() -> list:
    cam = gqcnn.Camera.overhead(height=0.5, focal=500.0, size=160)
    side = gqcnn.Camera(520.0, 480.0, 70.0, 90.0, 160, 160, cam.pose)
    rng = np.random.default_rng(1213)
    hc = np.r_[rng.uniform(-0.04, 0.04, 2), rng.uniform(0.02, 0.08)].round(3)
    ha = np.array([0.6, -0.5, 0.62])
    ha = ha / np.linalg.norm(ha)
    return [Case("angle/hidden", "", (side, tuple(hc), tuple(ha)), "project the centre and centre + t * axis, atan2(dv, du) in pixels",
                 kind="scalar", hidden=True, reference=lambda: _wrap(gqcnn.grasp_angle(side, hc, ha)))]


HIDDEN = {"check_beta_update": beta_update_hidden, "check_thompson_choice": thompson_hidden, "check_crop_angle": crop_angle_hidden}
