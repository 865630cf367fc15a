"""Exercise checks of lesson 07: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 07
from gradelib import planning

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def test_grasp_frame_check_and_mistakes():
    assert checks.check_grasp_frame(planning.grasp_frame).score == 5

    def left_handed(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        X[:3, 0] *= -1  # x = z cross y
        return X

    def y_reversed(c1, c2, com):
        return planning.grasp_frame(c2, c1, com)

    def z_not_orthogonalised(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        z = np.asarray(com, float) - X[:3, 3]
        X[:3, 2] = z / np.linalg.norm(z)
        return X

    def origin_at_first_contact(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        X[:3, 3] = c1
        return X

    assert failed_with(checks.check_grasp_frame(left_handed), "a right-handed rotation", "determinant +1")
    assert failed_with(checks.check_grasp_frame(y_reversed), "y along the contact line", "from the first contact")
    assert failed_with(checks.check_grasp_frame(z_not_orthogonalised), "z toward the centre of mass", "y component removed")
    assert failed_with(checks.check_grasp_frame(origin_at_first_contact), "origin at the midpoint", "midpoint")


def test_grasp_frame_check_requires_the_downward_fallback():
    def no_fallback(c1, c2, com):  # divides by the zero norm when the centre of mass is on the contact line
        c1, c2, com = (np.asarray(v, dtype=float) for v in (c1, c2, com))
        y = (c2 - c1) / np.linalg.norm(c2 - c1)
        z = com - (c1 + c2) / 2
        z = z - (z @ y) * y
        with np.errstate(invalid="ignore", divide="ignore"):
            z = z / np.linalg.norm(z)
        X = np.eye(4)
        X[:3, :3] = np.stack([np.cross(y, z), y, z], axis=1)
        X[:3, 3] = (c1 + c2) / 2
        return X

    def upward_fallback(c1, c2, com):
        X = planning.grasp_frame(c1, c2, com)
        if np.allclose(np.cross(np.subtract(com, c1), np.subtract(c2, c1)), 0):
            X[:3, 0] *= -1
            X[:3, 2] *= -1
        return X

    result = checks.check_grasp_frame(no_fallback)
    assert failed_with(result, "centre of mass on the contact line", "zero norm")
    assert result.score == 4  # every other case passes: only the fallback separates them
    assert failed_with(checks.check_grasp_frame(upward_fallback), "centre of mass on the contact line", "most downward")
