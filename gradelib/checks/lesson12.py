"""Exercise checks of lesson 12: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _recorded, run_check


def _pair(value):
    a, b = (float(v) for v in np.asarray(value, float).ravel())
    return np.array([a, b])


def _beta_update_cases() -> list:
    from .. import bandits

    rng = np.random.default_rng(112)
    a0, b0 = rng.uniform(0.5, 4.0, 2).round(2)
    outcomes = (rng.random(23) < 0.7).astype(int)
    return [
        Case("beta/uniform", "uniform prior, 2 closures in 3 tests", (1.0, 1.0, [1, 0, 1]),
             "alpha counts the successes (closures), beta the failures: Beta(1 + 2, 1 + 1)", expected=[3.0, 2.0]),
        Case("beta/prior", "an informative prior is kept", (4.0, 2.0, [0, 0]),
             "add the counts to the prior's alpha and beta, do not restart from Beta(1, 1)", expected=[4.0, 4.0]),
        Case("beta/none", "no tests: the posterior is the prior", (2.5, 0.5, []),
             "with no outcomes nothing changes (and an empty list must not raise)", expected=[2.5, 0.5]),
        Case("beta/failures", "failures are n - s, not n", (1.0, 1.0, [1, 1, 1, 0]),
             "beta grows by the number of failures n - s, not by the number of tests n", expected=[4.0, 2.0]),
        Case("beta/hidden", "", (float(a0), float(b0), outcomes.tolist()), "add successes to alpha and failures to beta",
             hidden=True, reference=lambda: list(bandits.beta_update(float(a0), float(b0), outcomes))),
    ]


def _thompson_cases() -> list:
    from .. import bandits

    def reference(alpha, beta, seed):
        return bandits.thompson_choice(alpha, beta, np.random.default_rng(seed))

    # a seed at which Thompson sampling explores: it picks the uncertain arm, not the best posterior mean
    alpha, beta = [30.0, 2.0], [10.0, 1.0]  # means 0.75 and 0.67
    explore = next(s for s in range(1000) if reference(alpha, beta, s) == 1)
    # a seed at which rng.beta(beta, alpha) (parameters swapped) gives another arm than rng.beta(alpha, beta)
    a3, b3 = [3.0, 5.0, 2.0], [4.0, 2.0, 6.0]
    swapped = next(s for s in range(1000) if reference(a3, b3, s) != int(np.argmax(np.random.default_rng(s).beta(b3, a3))))
    rng = np.random.default_rng(1212)
    a5, b5 = rng.uniform(1, 20, 6).round(1).tolist(), rng.uniform(1, 20, 6).round(1).tolist()
    return [
        Case("ts/sure", "one arm is surely best", ([1000.0, 1.0], [1.0, 1000.0], 0),
             "pull the arm with the largest sampled theta (Beta(1000, 1) draws are near 1)", kind="scalar", expected=0),
        Case("ts/explore", "an uncertain arm whose draw wins", (alpha, beta, explore),
             "Thompson sampling pulls the largest DRAW theta_k ~ Beta(alpha_k, beta_k), not the largest posterior mean "
             "(that is greedy and never explores): rng = np.random.default_rng(seed); theta = rng.beta(alpha, beta)",
             kind="scalar", expected=reference(alpha, beta, explore)),
        Case("ts/order", "three arms", (a3, b3, swapped),
             "rng.beta takes (alpha, beta) in that order: Beta(alpha, beta) has mean alpha / (alpha + beta)",
             kind="scalar", expected=reference(a3, b3, swapped)),
        Case("ts/hidden", "", (a5, b5, 77), "one draw per arm from one generator seeded once, in arm order; return the index",
             kind="scalar", hidden=True, reference=lambda: reference(a5, b5, 77)),
    ]


@_recorded
def check_beta_update(fn) -> CheckResult:
    """Check ``fn(alpha, beta, outcomes)`` -> ``(alpha', beta')``, the Beta posterior (lesson 12)."""
    return run_check("check_beta_update", lambda *args: _pair(fn(*args)), _beta_update_cases())


@_recorded
def check_thompson_choice(fn) -> CheckResult:
    """Check ``fn(alpha, beta, seed)`` -> the arm Thompson sampling pulls with ``np.random.default_rng(seed)`` (lesson 12)."""
    return run_check("check_thompson_choice", lambda *args: int(fn(*args)), _thompson_cases())


def _wrap(angle) -> float:
    """An angle in (-pi, pi]."""
    a = float(np.asarray(angle, float).item())
    return float(np.pi - np.mod(np.pi - a, 2 * np.pi))


def _crop_angle_cases() -> list:
    from .. import gqcnn

    cam = gqcnn.Camera.overhead(height=0.5, focal=500.0, size=160)
    side = gqcnn.Camera(520.0, 480.0, 70.0, 90.0, 160, 160, cam.pose)  # fx != fy, principal point off centre

    def angle_judge(args):
        want = gqcnn.grasp_angle(*args)

        def judge(value):
            return abs(_wrap(float(value) - want)) < 1e-6

        return judge

    c30 = (np.cos(np.radians(30)), np.sin(np.radians(30)), 0.0)
    tilted = (side, (0.03, 0.02, 0.05), (1 / np.sqrt(2), 0.0, 1 / np.sqrt(2)))
    rng = np.random.default_rng(1213)
    hc = np.r_[rng.uniform(-0.04, 0.04, 2), rng.uniform(0.02, 0.08)].round(3)
    ha = np.array([0.6, -0.5, 0.62])
    ha = ha / np.linalg.norm(ha)
    return [
        Case("angle/x", "jaw axis along +x of the table", (cam, (0.0, 0.0, 0.03), (1.0, 0.0, 0.0)),
             "the angle is atan2(dv, du) of the projected axis in pixels: u is the column (right), v the row (down)",
             judge=angle_judge((cam, (0.0, 0.0, 0.03), (1.0, 0.0, 0.0)))),
        Case("angle/y", "jaw axis along +y of the table", (cam, (0.0, 0.0, 0.03), (0.0, 1.0, 0.0)),
             "the overhead camera's y axis points DOWN the image and y_C = -y_W: a jaw axis along +y of the table points up "
             "the image, so dv < 0 (use the camera's projection, not the table's x and y)",
             judge=angle_judge((cam, (0.0, 0.0, 0.03), (0.0, 1.0, 0.0)))),
        Case("angle/30", "30 degrees in the table plane", (cam, (0.01, -0.01, 0.02), c30),
             "return radians (np.arctan2), not degrees", judge=angle_judge((cam, (0.01, -0.01, 0.02), c30))),
        Case("angle/reversed", "the axis reversed", (cam, (0.0, 0.0, 0.03), (-1.0, 0.0, 0.0)),
             "the axis has a direction (contact 1 toward contact 2): use np.arctan2(dv, du), not np.arctan(dv / du), which "
             "folds the angle into (-pi/2, pi/2) and loses it",
             judge=angle_judge((cam, (0.0, 0.0, 0.03), (-1.0, 0.0, 0.0)))),
        Case("angle/tilted", "a tilted axis off the optical axis, fx != fy", tilted,
             "project two points of the jaw line, the centre and centre + t * axis (camera.project), and take atan2 of their "
             "pixel difference: off the optical axis a tilted axis does not project along its (x, y) components, and fx, fy scale du, dv",
             judge=angle_judge(tilted)),
        Case("angle/hidden", "", (side, tuple(hc), tuple(ha)), "project the centre and centre + t * axis, atan2(dv, du) in pixels",
             kind="scalar", hidden=True, reference=lambda: _wrap(gqcnn.grasp_angle(side, hc, ha))),
    ]


@_recorded
def check_crop_angle(fn) -> CheckResult:
    """Check ``fn(camera, center, axis)`` -> the image angle (radians) that aligns the crop with the jaw axis (lesson 12).

    The angle of the projected jaw axis, ``atan2(dv, du)`` in pixels (``u`` right, ``v`` down), as
    :func:`gradelib.gqcnn.grasp_angle`; judged modulo a full turn.
    """
    return run_check("check_crop_angle", lambda *args: _wrap(fn(*args)), _crop_angle_cases())
