"""Exercise checks of lessons 09 and 10: full marks for the reference and for other valid answers; every catalogued
mistake (the textbook chapter's signs, its six wrong entries of L, its error sign) fails with its own diagnosis;
every case is failed by some mistake."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, control, servo
from gradelib.checks import lesson09, lesson10

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too

CATALOGUE = [(checks.check_impedance_law, m) for m in lesson09.IMPEDANCE_MISTAKES] + \
            [(checks.check_contact_metrics, m) for m in lesson09.CONTACT_MISTAKES] + \
            [(checks.check_interaction_matrix, m) for m in lesson10.INTERACTION_MISTAKES] + \
            [(checks.check_ibvs_step, m) for m in lesson10.IBVS_MISTAKES]


def impedance_ref(x, v, f, x_d, M, B, K, m):
    return m * ((-f - B * v - K * (x - x_d)) / M) + f


def impedance_controller(x, v, f, x_d, M, B, K, m):  # the course's controller, called as the simulator calls it
    return control.ImpedanceController(M, B, K, m)(0.0, x, v, f, x_d, 1e-3)


def impedance_numpy(x, v, f_meas, x_d, M_d, B_d, K_d, m):  # the target written out, a numpy scalar returned
    F_ext = -np.float64(f_meas)
    return (m / M_d) * (F_ext - B_d * v + K_d * (x_d - x)) - F_ext


def metrics_ref(M, B, K, ke, xd, xe):
    r = control.second_order_metrics(M, B, K + ke)
    return r["zeta"], r["wn"], control.impedance_steady_state(K, ke, xd, xe)["f_ss"]


def metrics_array(M_d, B_d, K_d, k_e, x_d, x_e):  # one array, w_n first computed, zeta = B / (2 M w_n)
    w_n = np.sqrt((K_d + k_e) / M_d)
    return np.array([B_d / (2 * M_d * w_n), w_n, (x_d - x_e) / (1 / K_d + 1 / k_e)])


def L_lists(x, y, Z):  # a list of lists, Z^-1 written as a power
    iz = Z ** -1
    return [[-iz, 0, x * iz, x * y, -(1 + x ** 2), y], [0, -iz, y * iz, 1 + y ** 2, -x * y, -x]]


def L_blocks(x, y, Z):  # translation and rotation blocks joined
    return np.block([np.array([[-1, 0, x], [0, -1, y]]) / Z, np.array([[x * y, -(1 + x * x), y], [1 + y * y, -x * y, -x]])])


def ibvs_worked(s, s_star, Z, gain):  # the lesson's worked answer
    L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, Z)])
    return -gain * np.linalg.pinv(L) @ (np.asarray(s) - np.asarray(s_star)).ravel()


def ibvs_lstsq(s, s_star, Z, gain):  # least squares instead of the pseudo-inverse (the same for a full-rank L)
    L = np.concatenate([L_blocks(p[0], p[1], z) for p, z in zip(s, Z)])
    e = np.concatenate([np.subtract(a, b) for a, b in zip(s, s_star)])
    return -gain * np.linalg.lstsq(L, e, rcond=None)[0]


def ibvs_column(s, s_star, Z, gain):  # arrays only (s - s_star), a (6, 1) column returned
    L = np.vstack([L_lists(x, y, z) for (x, y), z in zip(s, Z)])
    return -gain * np.linalg.pinv(L) @ (s - s_star).reshape(-1, 1)


@pytest.mark.parametrize("check, answer", [
    (checks.check_impedance_law, impedance_ref), (checks.check_impedance_law, impedance_controller),
    (checks.check_impedance_law, impedance_numpy),
    (checks.check_contact_metrics, metrics_ref), (checks.check_contact_metrics, metrics_array),
    (checks.check_interaction_matrix, servo.interaction_matrix), (checks.check_interaction_matrix, L_lists),
    (checks.check_interaction_matrix, L_blocks),
    (checks.check_ibvs_step, lambda s, ss, Z, g: servo.ibvs_step(s, ss, Z, gain=g)), (checks.check_ibvs_step, ibvs_worked),
    (checks.check_ibvs_step, ibvs_lstsq), (checks.check_ibvs_step, ibvs_column),
], ids=["law", "ImpedanceController", "law, numpy scalar", "metrics", "metrics array", "L", "L lists", "L blocks",
        "ibvs_step", "ibvs worked", "ibvs lstsq", "ibvs column"])
def test_valid_answers_score_full_marks(check, answer):
    result = check(answer)
    assert result.score == result.total >= 4, repr(result)
    assert any(label.startswith("hidden") for label, _, _ in result.rows)


@pytest.mark.parametrize("check, mistake", CATALOGUE, ids=[f"{c.__name__}-{m.name}" for c, m in CATALOGUE])
def test_each_mistake_fails_with_its_own_diagnosis(check, mistake):
    result = check(mistake.impl)
    assert result.score < result.total
    assert result.diagnosis == mistake.message, (mistake.name, result.diagnosis)


@pytest.mark.guarded
def test_diagnoses_hold_under_the_guard_and_the_references_are_refused():
    assert checks.check_impedance_law(impedance_controller).score == 0
    assert checks.check_contact_metrics(metrics_ref).score == 0
    assert checks.check_interaction_matrix(servo.interaction_matrix).score == 0
    assert checks.check_ibvs_step(ibvs_worked).score == 0  # the exercise asks for the learner's own L
    for check, mistake in CATALOGUE:
        assert check(mistake.impl).diagnosis == mistake.message, mistake.name


@pytest.mark.parametrize("check, mistakes", [(checks.check_impedance_law, lesson09.IMPEDANCE_MISTAKES),
                                             (checks.check_contact_metrics, lesson09.CONTACT_MISTAKES),
                                             (checks.check_interaction_matrix, lesson10.INTERACTION_MISTAKES),
                                             (checks.check_ibvs_step, lesson10.IBVS_MISTAKES)],
                         ids=["impedance", "metrics", "L", "ibvs"])
def test_every_case_is_failed_by_some_mistake(check, mistakes):
    results = [check(m.impl) for m in mistakes]
    for i, (label, _, _) in enumerate(results[0].rows):
        assert any(r.rows[i][1] != "passed" for r in results), label


def test_the_variants_defaults_are_the_course_functions():
    for args in [(0.0, 0.0, 2.0), (-0.375, -0.25, 2.0), (0.3, -0.1, 0.7)]:
        assert np.allclose(lesson10.interaction_variant(*args), servo.interaction_matrix(*args))
    for s, s_star, Z in lesson10.ibvs_states().values():
        assert np.allclose(lesson10.ibvs_variant(s, s_star, Z, 0.8), servo.ibvs_step(s, s_star, Z, gain=0.8))
    law = control.ImpedanceController(2.0, 30.0, 400.0, 3.0)
    assert np.isclose(lesson09.impedance_variant(0.001, 0.2, 5.0, 0.01, 2.0, 30.0, 400.0, 3.0), law(0.0, 0.001, 0.2, 5.0, 0.01, 1e-3))


# ---------------------------------------------------------------- the wrong answers, written as students write them
def seed_L(x, y, Z):  # the textbook chapter's matrix
    return np.array([[-1 / Z, 0, x / Z, x * y / Z, -(1 + x**2 / Z**2), y / Z], [0, -1 / Z, y / Z, 1 + y**2 / Z**2, -x * y / Z**2, -x / Z]])


def test_ibvs_with_a_wrong_interaction_matrix_fails():
    def with_L(matrix, at_goal=False):
        def step(s, s_star, Z, gain):
            where = s_star if at_goal else s
            L = np.vstack([matrix(x, y, z) for (x, y), z in zip(where, Z)])
            return -gain * np.linalg.pinv(L) @ (np.asarray(s) - np.asarray(s_star)).ravel()
        return step

    no_depth = lambda x, y, Z: servo.interaction_matrix(x, y, 1.0)  # noqa: E731  (no 1/Z on the translation)
    for answer, name in [(with_L(seed_L), "textbook-L"), (with_L(no_depth), "no-depth"),
                         (with_L(servo.interaction_matrix, at_goal=True), "at-goal")]:
        result = checks.check_ibvs_step(answer)
        assert result.score == 0, repr(result)
        assert result.diagnosis == next(m.message for m in lesson10.IBVS_MISTAKES if m.name == name)


def test_interaction_matrix_mistakes_as_written():
    assert checks.check_interaction_matrix(seed_L).diagnosis.startswith("your matrix has the textbook chapter's six wrong entries")
    assert checks.check_interaction_matrix(lambda x, y, Z: -servo.interaction_matrix(x, y, Z)).diagnosis.startswith("all your signs")
    assert checks.check_interaction_matrix(lambda x, y, Z: servo.interaction_matrix(x, y, Z).T).diagnosis.startswith("your matrix is transposed")


def test_impedance_mistakes_as_written():
    seed_signs = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * (0 - v) - K * (x_d - x)) / M) + f  # noqa: E731
    assert checks.check_impedance_law(seed_signs).diagnosis.startswith("your errors have the textbook chapter's signs")
    no_cancel = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * v - K * (x - x_d)) / M)  # noqa: E731
    assert checks.check_impedance_law(no_cancel).diagnosis.startswith("your law does not cancel")
    sensor = lambda x, v, f, x_d, M, B, K, m: m * ((f - B * v - K * (x - x_d)) / M) - f  # noqa: E731
    assert checks.check_impedance_law(sensor).diagnosis.startswith("you took the sensor's reading")
    no_force = lambda x, v, f, x_d, M, B, K, m: m * ((-B * v - K * (x - x_d)) / M)  # noqa: E731  (unknown: hints)
    result = checks.check_impedance_law(no_force)
    assert result.diagnosis == "" and failed_with(result, "rest position in simulation", "short of x_d")


def test_contact_metric_mistakes_as_written():
    no_offset = lambda M, B, K, ke, xd, xe: (B / (2 * np.sqrt(M * (K + ke))), np.sqrt((K + ke) / M), K * ke / (K + ke) * xd)  # noqa: E731
    result = checks.check_contact_metrics(no_offset)
    assert rows(result)["steady force, wall at x_e = 1 mm"][0] == "FAILED"  # visible now, so it is diagnosed
    assert result.diagnosis.startswith("your steady force uses x_d")
