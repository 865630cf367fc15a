"""Exercise checks of lesson 12: full marks for the reference and for loop-style answers, the intended hint
for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import bandits, checks

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


# ---------------------------------------------------------------- the Beta posterior
def test_beta_update_reference_and_mistakes():
    assert checks.check_beta_update(bandits.beta_update).score == 5

    def loop(alpha, beta, outcomes):
        for x in outcomes:
            if x:
                alpha += 1
            else:
                beta += 1
        return alpha, beta

    def counts_tests(alpha, beta, outcomes):  # beta + n instead of beta + (n - s)
        return alpha + sum(outcomes), beta + len(outcomes)

    def forgets_prior(alpha, beta, outcomes):
        return 1 + sum(outcomes), 1 + len(outcomes) - sum(outcomes)

    def swapped(alpha, beta, outcomes):  # successes counted into beta
        return alpha + len(outcomes) - sum(outcomes), beta + sum(outcomes)

    assert checks.check_beta_update(loop).score == 5
    assert failed_with(checks.check_beta_update(counts_tests), "failures are n - s, not n", "n - s")
    assert failed_with(checks.check_beta_update(forgets_prior), "an informative prior is kept", "do not restart")
    assert failed_with(checks.check_beta_update(swapped), "uniform prior, 2 closures in 3 tests", "alpha counts the successes")
    assert checks.check_beta_update(swapped).score <= 2


# ---------------------------------------------------------------- Thompson sampling's choice
def test_thompson_choice_reference_and_mistakes():
    ref = lambda a, b, seed: bandits.thompson_choice(a, b, np.random.default_rng(seed))
    assert checks.check_thompson_choice(ref).score == 4

    def loop(alpha, beta, seed):  # one draw per arm in a loop: the same stream as one vectorised call
        rng = np.random.default_rng(seed)
        draws = [rng.beta(a, b) for a, b in zip(alpha, beta)]
        return max(range(len(draws)), key=lambda k: draws[k])

    def greedy(alpha, beta, seed):  # the largest posterior mean: never explores
        a, b = np.asarray(alpha), np.asarray(beta)
        return int(np.argmax(a / (a + b)))

    def swapped(alpha, beta, seed):
        return int(np.argmax(np.random.default_rng(seed).beta(beta, alpha)))

    assert checks.check_thompson_choice(loop).score == 4
    assert failed_with(checks.check_thompson_choice(greedy), "an uncertain arm whose draw wins", "not the largest posterior mean")
    assert failed_with(checks.check_thompson_choice(swapped), "three arms", "(alpha, beta) in that order")


def test_thompson_cases_are_not_vacuous():
    """The exploring case really separates Thompson sampling from greedy, and the order case the swapped call."""
    cases = {c.id: c for c in checks.ALL_CASES["check_thompson_choice"]()}
    a, b, seed = cases["ts/explore"].args
    assert cases["ts/explore"].expected == 1 != int(np.argmax(np.asarray(a) / (np.asarray(a) + np.asarray(b))))
    a, b, seed = cases["ts/order"].args
    assert cases["ts/order"].expected != int(np.argmax(np.random.default_rng(seed).beta(b, a)))


# ---------------------------------------------------------------- the crop's alignment angle
def _projected(camera, center, axis):
    c, a = np.asarray(center, float), np.asarray(axis, float)
    uv, _ = camera.project(np.stack([c, c + 0.01 * a]))
    return uv[1] - uv[0]


def test_crop_angle_reference_and_mistakes():
    from gradelib import gqcnn

    assert checks.check_crop_angle(gqcnn.grasp_angle).score == 6

    def two_points(camera, center, axis):  # the projection of a line is a line: any two of its points will do
        d = _projected(camera, center, axis)
        return np.arctan2(d[1], d[0]) + 2 * np.pi  # a full turn more is the same angle

    def table_xy(camera, center, axis):  # the table's x, y instead of the image's u, v
        return np.arctan2(axis[1], axis[0])

    def no_perspective(camera, center, axis):  # the camera's y flip, but the axis's (x, y) components only
        return np.arctan2(-axis[1], axis[0])

    def folded(camera, center, axis):
        d = _projected(camera, center, axis)
        return np.arctan(d[1] / d[0]) if d[0] != 0 else np.pi / 2 * np.sign(d[1])

    def degrees(camera, center, axis):
        return np.degrees(gqcnn.grasp_angle(camera, center, axis))

    assert checks.check_crop_angle(two_points).score == 6
    assert failed_with(checks.check_crop_angle(table_xy), "jaw axis along +y of the table", "points DOWN the image")
    assert failed_with(checks.check_crop_angle(no_perspective), "a tilted axis off the optical axis, fx != fy", "project two points")
    assert checks.check_crop_angle(no_perspective).score == 4
    assert failed_with(checks.check_crop_angle(folded), "the axis reversed", "np.arctan(dv / du)")
    assert failed_with(checks.check_crop_angle(degrees), "30 degrees in the table plane", "radians")


def test_crop_angle_aligns_the_crop():
    """The angle the check asks for is the one that makes the crop's bar horizontal (gqcnn's own crop)."""
    from gradelib import gqcnn

    cam = gqcnn.Camera.overhead(height=0.5, focal=500.0, size=96)
    D = np.full((96, 96), 0.5)
    axis = np.array([np.cos(0.7), np.sin(0.7), 0.0])
    # a ridge 1 cm high along the jaw axis through the origin, drawn in the image
    uv, _ = cam.project(np.stack([np.zeros(3), axis]))
    d = (uv[1] - uv[0]) / np.linalg.norm(uv[1] - uv[0])
    v, u = np.mgrid[0:96, 0:96]
    dist = np.abs((u - cam.cx) * d[1] - (v - cam.cy) * d[0])
    D[dist < 2.5] = 0.49
    crop = gqcnn.grasp_crop(D, cam, [0.0, 0.0, 0.0], axis, size=15, scale=0.001)
    assert np.all(crop[7, :] < -0.005)  # the middle row runs along the ridge
    assert np.all(crop[0, :] > -0.005) and np.all(crop[-1, :] > -0.005)
    assert np.arctan2(d[1], d[0]) == pytest.approx(gqcnn.grasp_angle(cam, np.zeros(3), axis), abs=1e-9)


@pytest.mark.parametrize("name", ["check_beta_update", "check_thompson_choice", "check_crop_angle"])
def test_stub_is_not_attempted(name):
    def stub(*args):
        raise NotImplementedError

    result = getattr(checks, name)(stub)
    assert result.score == 0 and not result.attempted
