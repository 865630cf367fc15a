"""Exercise checks of lesson 07: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 07
from gradelib import planning


def test_grasp_frame_check_and_mistakes():
    assert checks.check_grasp_frame(planning.grasp_frame).score == 4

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
