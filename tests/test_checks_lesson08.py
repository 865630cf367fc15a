"""Exercise checks of lesson 08: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, planning

# ---------------------------------------------------------------- lesson 08
def test_antipodal_check_and_mistakes():
    def ref(p1, p2, n1, n2, mu):
        return planning.antipodal_pairs(np.array([p1, p2], float), np.array([n1, n2], float), mu, width=(0, 1), count=2).size > 0

    assert checks.check_antipodal(ref).score == 6

    def textbook(p1, p2, n1, n2, mu):  # outward normals used as if inward, fixed 60-degree cone
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(np.dot(n1, u) > 0.5 and np.dot(n2, -u) > 0.5)

    def fixed_cone(p1, p2, n1, n2, mu):  # right orientation, wrong half-angle
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(-np.dot(n1, u) > 0.5 and np.dot(n2, u) > 0.5)

    def mu_as_angle(p1, p2, n1, n2, mu):
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        n1 = np.asarray(n1, float) / np.linalg.norm(n1)
        return bool(np.arccos(-n1 @ u) < np.degrees(mu) and np.arccos(np.asarray(n2) @ u) < np.degrees(mu))

    assert failed_with(checks.check_antipodal(textbook), "opposite box faces", "inward normals")
    assert failed_with(checks.check_antipodal(fixed_cone), "20 degrees off, mu = 0.3", "not a fixed 60 deg")
    assert failed_with(checks.check_antipodal(mu_as_angle), "20 degrees off, mu = 0.3", "atan(mu)")

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def test_antipodal_check_at_the_textbook_friction():
    def fixed_cone(p1, p2, n1, n2, mu):  # the textbook chapter's 0.5 threshold with the orientation fixed
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        return bool(-np.dot(n1, u) > 0.5 and np.dot(n2, u) > 0.5)

    result = checks.check_antipodal(fixed_cone)
    assert failed_with(result, "45 degrees off, mu = 0.8", "fixed threshold")
    assert ("35 degrees off, mu = 0.8", "passed") in [(label, status) for label, status, _ in result.rows]

    def mu_cone_strict_angle(p1, p2, n1, n2, mu):  # a correct answer written with angles instead of cosines
        u = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
        a1 = np.arccos(np.clip(-np.dot(n1, u) / np.linalg.norm(n1), -1, 1))
        a2 = np.arccos(np.clip(np.dot(n2, u) / np.linalg.norm(n2), -1, 1))
        return bool(max(a1, a2) < np.arctan(mu))

    assert checks.check_antipodal(mu_cone_strict_angle).score == 6
