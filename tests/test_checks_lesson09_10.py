"""Exercise checks of lessons 09 and 10: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lessons 09 and 10
from gradelib import servo

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def impedance_ref(x, v, f, x_d, M, B, K, m):
    return m * ((-f - B * v - K * (x - x_d)) / M) + f


def test_lesson_09_10_references_score_full_marks():
    metrics = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), K * ke / (K + ke) * (xd - xe))  # noqa: E731
    for check, ref in [(checks.check_impedance_law, impedance_ref), (checks.check_contact_metrics, metrics),
                       (checks.check_interaction_matrix, servo.interaction_matrix),
                       (checks.check_ibvs_step, lambda s, ss, Z, g: servo.ibvs_step(s, ss, Z, gain=g))]:
        result = check(ref)
        assert result.score == result.total >= 3, repr(result)


def test_impedance_mistakes():
    seed_signs = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * (0 - v) - K * (x_d - x)) / M) + f  # noqa: E731
    assert failed_with(checks.check_impedance_law(seed_signs), "free space, behind x_d", "pulls x toward x_d")
    no_cancel = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * v - K * (x - x_d)) / M)  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_cancel), "in contact", "F_ext = -f_meas")
    no_mass = lambda x, v, f, x_d, M, B, K, m: ((-f - B * v - K * (x - x_d)) / M) + f  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_mass), "a heavier robot", "mass m")


def test_contact_metric_mistakes():
    no_wall = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * K)), np.sqrt(K / M), K * ke / (K + ke) * (xd - xe))  # noqa: E731
    assert failed_with(checks.check_contact_metrics(no_wall), "damping ratio", "adds to K_d")
    parallel = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), (K + ke) * (xd - xe))  # noqa: E731
    assert failed_with(checks.check_contact_metrics(parallel), "steady contact force", "springs in series")
    no_offset = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), K * ke / (K + ke) * xd)  # noqa: E731
    r = checks.check_contact_metrics(no_offset)
    assert rows(r)["hidden case 1"][0] == "FAILED" and "x_d - x_e" in rows(r)["hidden case 1"][1]


def seed_L(x, y, Z):
    return np.array([[-1 / Z, 0, x / Z, x * y / Z, -(1 + x**2 / Z**2), y / Z], [0, -1 / Z, y / Z, 1 + y**2 / Z**2, -x * y / Z**2, -x / Z]])


def test_interaction_matrix_mistakes():
    assert failed_with(checks.check_interaction_matrix(seed_L), "the published case (normalised)", "no 1/Z")
    flipped = lambda x, y, Z: -servo.interaction_matrix(x, y, Z)  # noqa: E731
    assert failed_with(checks.check_interaction_matrix(flipped), "feature at the image centre", "-1/Z")
    transposed = lambda x, y, Z: servo.interaction_matrix(x, y, Z).T  # noqa: E731
    assert failed_with(checks.check_interaction_matrix(transposed), "shape (2, 6)", "2 x 6")


def test_ibvs_mistakes():
    seed_error = lambda s, ss, Z, g: servo.ibvs_step(ss, s, Z, gain=g, depth="desired", Z_star=Z)  # noqa: E731
    assert failed_with(checks.check_ibvs_step(seed_error), "the error shrinks", "e = s - s*")
    no_gain = lambda s, ss, Z, g: servo.ibvs_step(s, ss, Z, gain=1.0)  # noqa: E731
    assert failed_with(checks.check_ibvs_step(no_gain), "proportional to the gain", "linear in the gain")

    def transpose_not_pinv(s, ss, Z, g):
        L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, Z)])
        return -g * 50.0 * L.T @ (np.asarray(s) - np.asarray(ss)).ravel()  # a gradient step, badly scaled

    assert failed_with(checks.check_ibvs_step(transpose_not_pinv), "four points converge", "pseudo-inverse")




def test_impedance_contact_case_catches_a_missing_force_term():
    no_force = lambda x, v, f, x_d, M, B, K, m: m * ((-B * v - K * (x - x_d)) / M)  # noqa: E731
    assert failed_with(checks.check_impedance_law(no_force), "in contact", "F_ext = -f_meas")
    assert failed_with(checks.check_impedance_law(no_force), "rest position in simulation", "short of x_d")
    wrong_sign = lambda x, v, f, x_d, M, B, K, m: m * ((f - B * v - K * (x - x_d)) / M) - f  # noqa: E731
    assert failed_with(checks.check_impedance_law(wrong_sign), "in contact", "F_ext = -f_meas")
