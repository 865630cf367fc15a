"""Exercise checks of lesson 08: full marks for the reference and for other valid answers; every catalogued
mistake (the textbook chapter's test above all) fails with its own diagnosis; every case is failed by some mistake."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, planning
from gradelib.checks import lesson08

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too

MISTAKES = {m.name: m for m in lesson08.MISTAKES}


def reference(p1, p2, n1, n2, mu):  # the course's sampler asked about the pair itself
    return planning.antipodal_pairs(np.array([p1, p2], float), np.array([n1, n2], float), mu, width=(0, 1), count=2).size > 0


def worked_answer(p1, p2, n1_out, n2_out, mu):  # the lesson's worked answer
    p1, p2, n1, n2 = (np.asarray(v, dtype=float) for v in (p1, p2, n1_out, n2_out))
    u = (p2 - p1) / np.linalg.norm(p2 - p1)
    limit = 1 / np.sqrt(1 + mu**2)
    return bool(-n1 @ u / np.linalg.norm(n1) > limit and n2 @ u / np.linalg.norm(n2) > limit)


def angles(p1, p2, n1_out, n2_out, mu):  # angles to the line, strictly below atan(mu)
    u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
    a1 = np.arccos(np.clip(-np.dot(n1_out, u) / np.linalg.norm(n1_out), -1, 1))
    a2 = np.arccos(np.clip(np.dot(n2_out, u) / np.linalg.norm(n2_out), -1, 1))
    return max(a1, a2) < np.arctan(mu)


def tangent_ratio(p1, p2, n1_out, n2_out, mu):  # |tangential| < mu * normal part, per contact, in plain Python lists
    u = [b - a for a, b in zip(p1, p2)]

    def inside(n, direction):
        n = [float(v) for v in n]
        along = sum(a * b for a, b in zip(n, direction))
        across = np.linalg.norm(np.cross(n, direction))
        return along > 0 and across < mu * along

    return inside([-v for v in n1_out], u) and inside([-v for v in n2_out], [-v for v in u])


def numpy_bool(p1, p2, n1_out, n2_out, mu):  # returns a numpy bool, the cosines vectorised over both contacts
    n = -np.array([n1_out, -np.asarray(n2_out, float)], float)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    u = np.subtract(p2, p1) / np.linalg.norm(np.subtract(p2, p1))
    return np.all(n @ u > np.cos(np.arctan(mu)))


@pytest.mark.parametrize("answer", [reference, worked_answer, angles, tangent_ratio, numpy_bool],
                         ids=["reference", "worked answer", "angles", "tangent ratio, lists", "numpy bool"])
def test_valid_answers_score_full_marks(answer):
    result = checks.check_antipodal(answer)
    assert result.score == result.total == 14, repr(result)


@pytest.mark.parametrize("name", list(MISTAKES))
def test_each_mistake_fails_with_its_own_diagnosis(name):
    mistake = MISTAKES[name]
    result = checks.check_antipodal(mistake.impl)
    assert result.score < result.total
    assert result.diagnosis == mistake.message, (name, result.diagnosis)


def test_the_textbook_test_as_a_student_writes_it():
    def textbook(p1, p2, n1, n2, mu):  # the chapter's generate_antipodal_grasps, on the normals as given
        direction = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        dot1 = np.dot(n1, direction)
        dot2 = np.dot(n2, -direction)
        return bool(dot1 > 0.5 and dot2 > 0.5)

    result = checks.check_antipodal(textbook)
    assert result.score == 7 and result.diagnosis == MISTAKES["textbook"].message
    assert "recall is 1/4" in repr(result)


def test_testing_only_the_first_contact_fails():
    def first_only(p1, p2, n1, n2, mu):
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(-np.dot(n1, u) / np.linalg.norm(n1) > 1 / np.sqrt(1 + mu * mu))

    result = checks.check_antipodal(first_only)
    assert rows(result)["20 degrees off at the second contact, mu = 0.3"][0] == "FAILED"
    assert result.diagnosis == MISTAKES["first-only"].message


@pytest.mark.guarded
def test_diagnoses_hold_under_the_guard_and_the_reference_is_refused():
    assert checks.check_antipodal(reference).score == 0
    for mistake in lesson08.MISTAKES:
        assert checks.check_antipodal(mistake.impl).diagnosis == mistake.message


def test_every_case_is_failed_by_some_mistake():
    results = [checks.check_antipodal(m.impl) for m in lesson08.MISTAKES]
    for i, (label, _, _) in enumerate(results[0].rows):
        assert any(r.rows[i][1] != "passed" for r in results), label


def test_the_hidden_cases_hold_both_verdicts(hidden_cases):
    cases = hidden_cases["check_antipodal"]()
    assert {c.reference() for c in cases} == {True, False}
