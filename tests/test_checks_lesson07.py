"""Exercise checks of lesson 07: full marks for the reference and for other valid answers; every catalogued
mistake fails with its own diagnosis; every case is failed by some mistake."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, planning
from gradelib.checks import lesson07

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too

MISTAKES = {m.name: m for m in lesson07.MISTAKES}


def worked_answer(c1, c2, com):  # the lesson's worked answer
    c1, c2, com = (np.asarray(v, dtype=float) for v in (c1, c2, com))
    y = (c2 - c1) / np.linalg.norm(c2 - c1)
    mid = (c1 + c2) / 2
    z = com - mid
    z = z - (z @ y) * y
    if np.linalg.norm(z) < 1e-9:
        z = np.array([0.0, 0.0, -1.0]) + y[2] * y
    z = z / np.linalg.norm(z)
    X = np.eye(4)
    X[:3, :3] = np.stack([np.cross(y, z), y, z], axis=1)
    X[:3, 3] = mid
    return X


def from_first_contact(c1, c2, com):
    """z from c1 (the same once the y component is removed), Gram-Schmidt fallback, R as a transposed row array,
    a list of lists returned."""
    c1, c2, com = np.array(c1, float), np.array(c2, float), np.array(com, float)
    y = c2 - c1
    y = y / np.sqrt(y @ y)
    z = (com - c1) - np.dot(com - c1, y) * y
    if np.allclose(z, 0.0):
        down = np.array([0.0, 0.0, -1.0])
        z = down - np.dot(down, y) * y
    z = z / np.linalg.norm(z)
    R = np.array([np.cross(y, z), y, z]).T
    return [list(R[0]) + [(c1[0] + c2[0]) / 2], list(R[1]) + [(c1[1] + c2[1]) / 2], list(R[2]) + [(c1[2] + c2[2]) / 2],
            [0.0, 0.0, 0.0, 1.0]]


def any_array_like(c1, c2, com):  # lists, tuples and arrays in, float64 out
    return np.asarray(worked_answer(list(c1), tuple(c2), np.asarray(com)), dtype=np.float64)


@pytest.mark.parametrize("answer", [planning.grasp_frame, worked_answer, from_first_contact, any_array_like],
                         ids=["reference", "worked answer", "from c1, list of lists", "any array-like"])
def test_valid_answers_score_full_marks(answer):
    result = checks.check_grasp_frame(answer)
    assert result.score == result.total == 9, repr(result)
    assert result.diagnosis == ""


@pytest.mark.parametrize("name", list(MISTAKES))
def test_each_mistake_fails_with_its_own_diagnosis(name):
    mistake = MISTAKES[name]
    result = checks.check_grasp_frame(mistake.impl)
    assert result.score < result.total
    assert result.diagnosis == mistake.message, (name, result.diagnosis)
    assert repr(result).count(mistake.message) == 1


@pytest.mark.guarded
def test_diagnoses_hold_under_the_guard_and_the_reference_is_refused():
    assert checks.check_grasp_frame(planning.grasp_frame).score == 0
    for mistake in lesson07.MISTAKES:  # the mistakes are written without the forbidden reference
        assert checks.check_grasp_frame(mistake.impl).diagnosis == mistake.message


def test_every_case_is_failed_by_some_mistake():
    results = [checks.check_grasp_frame(m.impl) for m in lesson07.MISTAKES]
    for i, (label, _, _) in enumerate(results[0].rows):
        assert any(r.rows[i][1] != "passed" for r in results), label


def test_the_textbook_nan_frame_fails_only_where_the_centre_of_mass_is_on_the_line():
    result = checks.check_grasp_frame(MISTAKES["no-fallback"].impl)
    failed = [label for label, status, _ in result.rows if status != "passed"]
    assert failed == ["centre of mass on the contact line", "centre of mass at the midpoint, tilted line", "hidden case 2"]
    assert "diagnosis: your frame is NaN" in repr(result)


def test_an_unknown_mistake_gets_the_case_hints():
    def swapped_x_and_z(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        X[:3, [0, 2]] = X[:3, [2, 0]]
        return X

    result = checks.check_grasp_frame(swapped_x_and_z)
    assert result.diagnosis == ""
    assert failed_with(result, "z toward the centre of mass", "third column")


def test_a_wrong_shape_is_named():
    result = checks.check_grasp_frame(lambda c1, c2, com: planning.grasp_frame(c1, c2, com)[:3, :3])
    assert result.score == 0 and "4 x 4 homogeneous transform" in rows(result)["origin at the midpoint"][1]
