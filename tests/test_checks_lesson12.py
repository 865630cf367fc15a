"""Exercise checks of lesson 12: full marks for the reference and for other valid answers (loops, numpy types);
every catalogued mistake fails with its own diagnosis; every case is failed by some mistake."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import bandits, checks
from gradelib.checks import lesson12

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


CATALOGUE = [(checks.check_beta_update, m) for m in lesson12.BETA_MISTAKES] + \
            [(checks.check_thompson_choice, m) for m in lesson12.THOMPSON_MISTAKES] + \
            [(checks.check_crop_angle, m) for m in lesson12.CROP_MISTAKES]


@pytest.mark.parametrize("check, mistake", CATALOGUE, ids=[f"{c.__name__}-{m.name}" for c, m in CATALOGUE])
def test_each_mistake_fails_with_its_own_diagnosis(check, mistake):
    result = check(mistake.impl)
    assert result.score < result.total
    assert result.diagnosis == mistake.message, (mistake.name, result.diagnosis)


@pytest.mark.parametrize("check, mistakes", [(checks.check_beta_update, lesson12.BETA_MISTAKES),
                                             (checks.check_thompson_choice, lesson12.THOMPSON_MISTAKES),
                                             (checks.check_crop_angle, lesson12.CROP_MISTAKES)], ids=["beta", "thompson", "angle"])
def test_every_case_is_failed_by_some_mistake(check, mistakes):
    results = [check(m.impl) for m in mistakes]
    for i, (label, _, _) in enumerate(results[0].rows):
        assert any(r.rows[i][1] != "passed" for r in results), label


@pytest.mark.guarded
def test_diagnoses_hold_under_the_guard_and_the_references_are_refused():
    from gradelib import gqcnn

    assert checks.check_beta_update(bandits.beta_update).score == 0
    assert checks.check_thompson_choice(lambda a, b, seed: bandits.thompson_choice(a, b, seed)).score == 0
    assert checks.check_crop_angle(gqcnn.grasp_angle).score == 0
    for check, mistake in CATALOGUE:
        assert check(mistake.impl).diagnosis == mistake.message, mistake.name


def test_the_variants_defaults_are_the_course_functions():
    from gradelib import gqcnn

    for case in checks.ALL_CASES["check_beta_update"]():
        assert np.allclose(lesson12.beta_update_variant(*case.args), bandits.beta_update(*case.args))
    for case in checks.ALL_CASES["check_thompson_choice"]():
        a, b, seed = case.args
        assert lesson12.thompson_variant(a, b, seed) == bandits.thompson_choice(a, b, np.random.default_rng(seed))
    for case in checks.ALL_CASES["check_crop_angle"]():
        assert lesson12.crop_angle_variant(*case.args) == pytest.approx(gqcnn.grasp_angle(*case.args), abs=1e-12)


# ---------------------------------------------------------------- the Beta posterior
def test_beta_update_reference_and_valid_forms():
    assert checks.check_beta_update(bandits.beta_update).score == 6

    def loop(alpha, beta, outcomes):
        for x in outcomes:
            if x:
                alpha += 1
            else:
                beta += 1
        return alpha, beta

    def counts(alpha, beta, outcomes):  # list.count would miss numpy bools; np.count_nonzero does not
        s = int(np.count_nonzero(outcomes))
        return [alpha + s, beta + len(outcomes) - s]

    def as_array(alpha, beta, outcomes):
        x = np.asarray(outcomes, dtype=float)
        return np.array([alpha + x.sum(), beta + (1 - x).sum()])

    for answer in (loop, counts, as_array):
        assert checks.check_beta_update(answer).score == 6, answer.__name__


def test_beta_update_mistakes_as_written():
    def counts_tests(alpha, beta, outcomes):  # beta + n instead of beta + (n - s)
        return alpha + sum(outcomes), beta + len(outcomes)

    def forgets_prior(alpha, beta, outcomes):
        return 1 + sum(outcomes), 1 + len(outcomes) - sum(outcomes)

    def swapped(alpha, beta, outcomes):  # successes counted into beta
        return alpha + len(outcomes) - sum(outcomes), beta + sum(outcomes)

    names = {m.name: m.message for m in lesson12.BETA_MISTAKES}
    assert checks.check_beta_update(counts_tests).diagnosis == names["tests-not-failures"]
    assert checks.check_beta_update(forgets_prior).diagnosis == names["prior-ignored"]
    assert checks.check_beta_update(swapped).diagnosis == names["swapped"]


# ---------------------------------------------------------------- Thompson sampling's choice
def test_thompson_choice_reference_and_valid_forms():
    ref = lambda a, b, seed: bandits.thompson_choice(a, b, np.random.default_rng(seed))  # noqa: E731
    assert checks.check_thompson_choice(ref).score == 7

    def loop(alpha, beta, seed):  # one draw per arm in a loop: the same stream as one vectorised call
        rng = np.random.default_rng(seed)
        draws = [rng.beta(a, b) for a, b in zip(alpha, beta)]
        return max(range(len(draws)), key=lambda k: draws[k])

    def numpy_int(alpha, beta, seed):  # returns a numpy integer
        return np.argmax(np.random.default_rng(seed).beta(alpha, beta))

    for answer in (loop, numpy_int):
        assert checks.check_thompson_choice(answer).score == 7, answer.__name__


def test_thompson_mistakes_as_written():
    def greedy(alpha, beta, seed):  # the largest posterior mean: never explores
        a, b = np.asarray(alpha), np.asarray(beta)
        return int(np.argmax(a / (a + b)))

    def per_arm(alpha, beta, seed):  # a fresh generator for every arm
        return int(np.argmax([np.random.default_rng(seed).beta(a, b) for a, b in zip(alpha, beta)]))

    def legacy(alpha, beta, seed):
        np.random.seed(seed)
        return int(np.argmax(np.random.beta(alpha, beta)))

    names = {m.name: m.message for m in lesson12.THOMPSON_MISTAKES}
    assert checks.check_thompson_choice(greedy).diagnosis == names["greedy"]
    assert checks.check_thompson_choice(per_arm).diagnosis == names["reseeded-per-arm"]
    assert checks.check_thompson_choice(legacy).diagnosis == names["legacy"]


def test_thompson_seeds_are_the_telling_ones():
    cases = {c.id: c for c in checks.ALL_CASES["check_thompson_choice"]()}
    for cid, mistake in [("ts/explore", "greedy"), ("ts/order", "swapped"), ("ts/one-generator", "reseeded-per-arm"),
                         ("ts/seed", "seed-ignored"), ("ts/stream", "legacy")]:
        a, b, seed = cases[cid].args
        assert seed == lesson12.TELLING_SEEDS[mistake] == lesson12._telling_seed(a, b, mistake, lesson12.thompson_variant), cid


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


def test_crop_angle_reference_and_valid_forms():
    from gradelib import gqcnn

    assert checks.check_crop_angle(gqcnn.grasp_angle).score == 7

    def two_points(camera, center, axis):  # the projection of a line is a line: any two of its points will do
        d = _projected(camera, center, axis)
        return np.arctan2(d[1], d[0]) + 2 * np.pi  # a full turn more is the same angle

    def far_points(camera, center, axis):  # two points 5 cm either side of the centre
        c, a = np.asarray(center, float), np.asarray(axis, float)
        uv, _ = camera.project(np.stack([c - 0.05 * a, c + 0.05 * a]))
        return float(np.arctan2(*(uv[1] - uv[0])[::-1]))

    for answer in (two_points, far_points):
        assert checks.check_crop_angle(answer).score == 7, answer.__name__


def test_crop_angle_mistakes_as_written():
    from gradelib import gqcnn

    def table_xy(camera, center, axis):  # the table's x, y instead of the image's u, v
        return np.arctan2(axis[1], axis[0])

    def folded(camera, center, axis):
        d = _projected(camera, center, axis)
        return np.arctan(d[1] / d[0]) if d[0] != 0 else np.pi / 2 * np.sign(d[1])

    def degrees(camera, center, axis):
        return np.degrees(gqcnn.grasp_angle(camera, center, axis))

    names = {m.name: m.message for m in lesson12.CROP_MISTAKES}
    assert checks.check_crop_angle(table_xy).diagnosis == names["table-xy"]
    assert checks.check_crop_angle(folded).diagnosis == names["atan"]
    assert checks.check_crop_angle(degrees).diagnosis == names["degrees"]
    assert failed_with(checks.check_crop_angle(table_xy), "jaw axis along +y of the table", "points DOWN the image")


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
