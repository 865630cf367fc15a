"""Lessons 01-03's checks (other lessons: test_checks_lessonNN.py): full marks for the reference and for every
valid form of answer; every catalogued mistake fails with its own diagnosis, also when written as a student
would; every visible and hidden case is failed by some mistake; the course's references are refused."""

import numpy as np
import pytest
from scipy.optimize import linprog

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, closure
from gradelib.checks import framework, lesson01, lesson02, lesson03
from gradelib.checks.framework import FORBIDDEN_MESSAGE

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def closed_form(h, c, a):
    return (c - a) / h if c > a else np.inf


REFERENCE = {
    "check_wrench": closure.wrench,
    "check_cone_edges": closure.cone_edges,
    "check_form_closure": closure.is_in_form_closure,
    "check_force_closure": closure.is_in_force_closure,
    "check_two_contact": closure.two_contact_force_closure,
    "check_min_friction_square": closed_form,
}

MISTAKES = {
    "check_wrench": lesson01.WRENCH_MISTAKES,
    "check_cone_edges": lesson01.CONE_MISTAKES,
    "check_form_closure": lesson02.FORM_MISTAKES,
    "check_force_closure": lesson03.FORCE_MISTAKES,
    "check_two_contact": lesson03.TWO_MISTAKES,
    "check_min_friction_square": lesson03.MIN_FRICTION_MISTAKES,
}
CATALOGUE = [(name, m) for name, ms in MISTAKES.items() for m in ms]


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_reference_scores_full_marks(name, hidden_cases):
    result = getattr(checks, name)(REFERENCE[name])
    assert name in hidden_cases and any(label.startswith("hidden case") for label, _, _ in result.rows)
    assert result.score == result.total > 3 and not result.diagnosis, repr(result)


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_stub_is_not_attempted(name):
    def stub(*args):
        raise NotImplementedError

    result = getattr(checks, name)(stub)
    assert result.score == 0 and not result.attempted and not result.diagnosis
    assert "not attempted" in repr(result)


def test_hidden_expected_values_never_printed():
    def wrong(f, p):
        return np.zeros(3) + 12345.678

    text = repr(checks.check_wrench(wrong))
    assert "expected" in text  # visible cases show expected values
    hidden_lines = [line for line in text.splitlines() if "hidden case" in line]
    assert hidden_lines and all("expected" not in line and "12345" not in line for line in hidden_lines)


def test_the_package_holds_visible_cases_only():
    from gradelib.checks import ALL_CASES

    for name in REFERENCE:
        assert all(not case.hidden for case in ALL_CASES[name]()), name


# ---------------------------------------------------------------- the catalogue
@pytest.mark.parametrize("name,mistake", CATALOGUE, ids=[f"{n}-{m.name}" for n, m in CATALOGUE])
def test_each_mistake_fails_with_its_own_diagnosis(name, mistake):
    result = getattr(checks, name)(mistake.impl)
    assert result.score < result.total and result.diagnosis == mistake.message, (mistake.name, repr(result))
    text = repr(result)
    assert text.count(mistake.message) == 1 and "(see the diagnosis above)" in text


def test_the_diagnoses_are_registered_and_distinct():
    for name, ms in MISTAKES.items():
        assert getattr(checks, name).mistakes == ms
        assert len({m.message for m in ms}) == len(ms) and len({m.name for m in ms}) == len(ms)


def _outcomes(name, fn):
    return [status == "passed" for _, status, _ in getattr(checks, name)(fn).rows]


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_every_case_is_failed_by_some_mistake(name):
    """A case no catalogued mistake fails adds nothing (visible and hidden alike)."""
    labels = [label for label, _, _ in getattr(checks, name)(REFERENCE[name]).rows]
    failed = np.zeros(len(labels), bool)
    for mistake in MISTAKES[name]:
        failed |= ~np.array(_outcomes(name, mistake.impl))
    assert failed.all(), [label for label, f in zip(labels, failed) if not f]


# ---------------------------------------------------------------- the same mistakes, written as students write them
def wrench_f_cross_p(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    tau = f[0] * p[1] - f[1] * p[0] if f.size == 2 else np.cross(f, p)
    return np.r_[f, tau]


def wrench_torque_first(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[closure.wrench(f, p)[f.size:], f]


def wrench_no_asarray(f, p):
    return f + [p[0] * f[1] - p[1] * f[0]] if len(f) == 2 else closure.wrench(f, p)


def edges_unscaled_tangent(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    T = closure.contact_frame(f)
    if f.size == 2:
        return np.array([f + mu * T[:, 0], f - mu * T[:, 0]])
    return np.array([f + mu * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in np.arange(4) * np.pi / 2])


def edges_linspace_list(f, mu):
    if mu == 0:
        return [f]
    n = np.linalg.norm(f)
    T = closure.contact_frame(f)
    if len(f) == 2:
        return [f + mu * n * T[:, 0], f - mu * n * T[:, 0]]
    return [f + mu * n * (np.cos(a) * T[:, 1] + np.sin(a) * T[:, 0]) for a in np.linspace(0, 2 * np.pi, 4)]


def edges_degrees(f, mu):
    if mu == 0 or len(f) == 3:
        return closure.cone_edges(f, mu)
    a = np.degrees(np.arctan(mu))
    return [np.array([[np.cos(s * a), -np.sin(s * a)], [np.sin(s * a), np.cos(s * a)]]) @ f for s in (1, -1)]


def _lp_only(F):
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1, None), method="highs")
    return res.status == 0


def form_without_rank(normals, points):
    return _lp_only(closure.grasp_wrench_matrix(normals, points))


def form_k_nonnegative(normals, points):
    F = closure.grasp_wrench_matrix(normals, points)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), method="highs")  # default bounds (0, None)
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0  # k = 0 is always feasible


def form_non_strict_cvxpy(normals, points):
    import cvxpy as cp

    F = np.column_stack([closure.wrench(n, p) for n, p in zip(normals, points)])
    if np.linalg.matrix_rank(F) < F.shape[0]:
        return False
    k = cp.Variable(F.shape[1])
    prob = cp.Problem(cp.Minimize(0), [F @ k == 0, k >= 0, cp.sum(k) == 1])
    prob.solve(solver=cp.CLARABEL)
    return prob.status == "optimal"


def form_planar_only(normals, points):
    normals = np.asarray(normals, float)
    if normals.shape[1] == 3:
        raise ValueError("planar only")
    return closure.is_in_form_closure(normals, points)


def force_ignores_friction(forces, points, mus):
    return closure.is_in_form_closure(forces, points)


def force_k_nonnegative_tolerance(forces, points, mus):
    F = closure.grasp_wrench_matrix(forces, points, mus)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1e-12, None), method="highs")
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0


def force_one_mu(forces, points, friction_coeffs):
    mu = friction_coeffs[0] if np.ndim(friction_coeffs) else friction_coeffs
    return closure.is_in_force_closure(forces, points, mu)


def force_skips_frictionless(forces, points, friction_coeffs):
    mus = np.broadcast_to(np.asarray(friction_coeffs, float), (len(forces),))
    keep = mus > 0
    if not keep.any():
        return False
    return closure.is_in_force_closure(np.asarray(forces)[keep], np.asarray(points)[keep], mus[keep])


def two_uses_mu_as_angle(points, normals, mus):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    mus = np.broadcast_to(mus, points.shape[:-1])
    a0 = np.arccos(np.clip(np.sum(n[..., 0, :] * u, -1), -1, 1))
    a1 = np.arccos(np.clip(np.sum(n[..., 1, :] * -u, -1), -1, 1))
    b0 = np.arccos(np.clip(np.sum(n[..., 0, :] * -u, -1), -1, 1))
    b1 = np.arccos(np.clip(np.sum(n[..., 1, :] * u, -1), -1, 1))
    return ((a0 < mus[..., 0]) & (a1 < mus[..., 1])) | ((b0 < mus[..., 0]) & (b1 < mus[..., 1]))


def two_non_strict(points, normals, mus):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    lim = 1 / np.sqrt(1 + np.broadcast_to(np.asarray(mus, float), points.shape[:-1]) ** 2)
    c0, c1 = np.sum(n[..., 0, :] * u, -1), np.sum(n[..., 1, :] * u, -1)
    return ((c0 >= lim[..., 0]) & (-c1 >= lim[..., 1])) | ((-c0 >= lim[..., 0]) & (c1 >= lim[..., 1]))


def two_not_vectorised(points, normals, mus):
    if np.asarray(points).ndim > 2:
        raise ValueError("one grasp only")
    return closure.two_contact_force_closure(points, normals, mus)


def two_squeeze_only(points, normals, friction_coeffs):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    half = np.arctan(np.broadcast_to(np.asarray(friction_coeffs, float), points.shape[:-1]))
    return (np.sum(n[..., 0, :] * u, -1) > np.cos(half[..., 0])) & (np.sum(-n[..., 1, :] * u, -1) > np.cos(half[..., 1]))


def two_lab_report_loop(points, normals, mus):
    """The lab report's equations (1)-(2) as printed, for one grasp at a time."""
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    out = []
    for P, N in zip(points.reshape(-1, 2, points.shape[-1]), normals.reshape(-1, 2, points.shape[-1])):
        ab = P[1] - P[0]
        cos1 = ab @ N[0] / (2 * np.linalg.norm(ab) * np.linalg.norm(N[0]))
        cos2 = -ab @ N[1] / (2 * np.linalg.norm(ab) * np.linalg.norm(N[1]))
        out.append(cos1 >= np.cos(0.2) and cos2 >= np.cos(0.2))
    return np.array(out).reshape(points.shape[:-2])


STUDENT_MISTAKES = [
    ("check_wrench", wrench_f_cross_p, lesson01.F_CROSS_P),
    ("check_wrench", wrench_torque_first, lesson01.TORQUE_FIRST),
    ("check_wrench", wrench_no_asarray, lesson01.PLUS_LIST),
    ("check_cone_edges", edges_unscaled_tangent, lesson01.UNSCALED_TANGENT),
    ("check_cone_edges", edges_linspace_list, lesson01.LINSPACE),
    ("check_cone_edges", edges_degrees, lesson01.DEGREES),
    ("check_form_closure", form_without_rank, lesson02.NO_RANK),
    ("check_form_closure", form_k_nonnegative, lesson02.DEFAULT_BOUNDS),
    ("check_form_closure", form_non_strict_cvxpy, lesson02.NON_STRICT),
    ("check_form_closure", form_planar_only, lesson02.PLANAR_ONLY),
    ("check_force_closure", force_ignores_friction, lesson03.IGNORES_FRICTION),
    ("check_force_closure", force_k_nonnegative_tolerance, lesson03.FORCE_DEFAULT_BOUNDS),  # k >= 1e-12 is k >= 0 to HiGHS
    ("check_force_closure", force_one_mu, lesson03.FIRST_COEFFICIENT),
    ("check_force_closure", force_skips_frictionless, lesson03.FRICTIONLESS_DROPPED),
    ("check_two_contact", two_uses_mu_as_angle, lesson03.TWO_MU_AS_ANGLE),
    ("check_two_contact", two_non_strict, lesson03.TWO_NON_STRICT),
    ("check_two_contact", two_not_vectorised, lesson03.TWO_NOT_VECTORISED),
    ("check_two_contact", two_squeeze_only, lesson03.TWO_SQUEEZE_ONLY),
    ("check_two_contact", two_lab_report_loop, lesson03.TWO_LAB_REPORT),
    ("check_min_friction_square", lambda h, c, a: c / h, lesson03.IGNORES_A),  # the section-2 answer, unchanged
    ("check_min_friction_square", lambda h, c, a: (c + a) / h if c > a else np.inf, lesson03.PLUS_A),
    ("check_min_friction_square", lambda h, c, a: h / (c - a) if c > a else np.inf, lesson03.INVERTED),
    ("check_min_friction_square", lambda h, c, a: abs(c - a) / h, lesson03.ABS_NEVER),
    ("check_min_friction_square", lambda h, c, a: np.arctan((c - a) / h) if c > a else np.inf, lesson03.ANGLE),
    ("check_min_friction_square", lambda h, c, a: (c - a) / h if c > a else np.nan, lesson03.NAN_NEVER),
    ("check_min_friction_square", lambda h, c, a: max(c - a, 0.0) / h, lesson03.ZERO_NEVER),
    ("check_min_friction_square", lambda h, c, a: np.inf if c < a else (c - a) / h, lesson03.INCLUSIVE),
]


@pytest.mark.parametrize("name,fn,mistake", STUDENT_MISTAKES, ids=[f"{n}-{f.__name__}-{m.name}" for n, f, m in STUDENT_MISTAKES])
def test_mistakes_written_as_students_write_them_get_their_diagnosis(name, fn, mistake):
    result = getattr(checks, name)(fn)
    assert result.score < result.total and result.diagnosis == mistake.message, repr(result)


def test_an_uncatalogued_mistake_gets_the_case_hints():
    def uneven(f, mu):  # edges on the cone at the angles 0, 1, 2, 4 rad
        f = np.asarray(f, float)
        if mu == 0 or f.size == 2:
            return closure.cone_edges(f, mu)
        T = closure.contact_frame(f)
        n = np.linalg.norm(f)
        return np.array([f + mu * n * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in (0, 1, 2, 4)])

    result = checks.check_cone_edges(uneven)
    assert result.diagnosis == "" and failed_with(result, "tilted force, 4 edges", "evenly spaced")


def test_the_issues_non_strict_answer_fails_form_closure():
    """Issue 26: rank test plus some k >= 0 with sum k = 1 and F k = 0 scored 10/10."""
    case = next(c for c in checks.ALL_CASES["check_form_closure"]() if c.id == "form/translates")
    normals, points = case.args
    F = np.column_stack([closure.wrench(n, p) for n, p in zip(normals, points)])
    assert np.linalg.matrix_rank(F) == 3 and np.allclose(F @ [0.5, 0.5, 0, 0], 0)  # rank 3, a non-strict balance
    assert all(np.dot(n, [0.0, 1.0]) >= 0 for n in normals)  # the +y translation lifts off every finger
    result = checks.check_form_closure(lesson02._form_non_strict)
    assert rows(result)["rank 3, free to slide up"][0] == "FAILED" and result.diagnosis == lesson02.NON_STRICT.message


# ---------------------------------------------------------------- valid forms that must score full marks
def wrench_lists(f, p):
    f, p = list(map(float, f)), list(map(float, p))
    if len(f) == 2:
        return [f[0], f[1], p[0] * f[1] - p[1] * f[0]]
    return f + list(np.cross(p, f))


def wrench_float32(f, p):
    return closure.wrench(np.asarray(f, np.float32), np.asarray(p, np.float32)).astype(np.float32)


def edges_four_copies(f, mu):
    """gradelib's batch builder: a frictionless contact gives 4 copies of f in 3-D (the same cone)."""
    f = np.asarray(f, float)
    return closure._edges(f, np.asarray(mu), 4) if f.size == 3 else closure.cone_edges(f, mu)


def edges_repeated_and_rescaled(f, mu):
    E = closure.cone_edges(f, mu)
    return [(k % 3 + 0.5) * e for k, e in enumerate(np.vstack([E, E[::-1]]))]


def edges_turned_pyramid(f, mu):
    f = np.asarray(f, float)
    if mu == 0 or f.size == 2:
        return [f, f] if mu == 0 else closure.cone_edges(f, mu)[::-1]
    T = closure.contact_frame(f)
    n = np.linalg.norm(f)
    return tuple(f + mu * n * (np.cos(a) * T[:, 1] - np.sin(a) * T[:, 0]) for a in 0.3 + np.arange(4) * np.pi / 2)


def edges_single_vector_at_zero(f, mu):
    return np.asarray(f, float) if mu == 0 else closure.cone_edges(f, mu)


def form_f_cross_p(normals, points):
    """f x p negates every torque: an invertible map of wrench space, the same verdicts (lesson 01)."""
    F = np.column_stack([wrench_f_cross_p(n, p) for n, p in zip(normals, points)])
    return np.linalg.matrix_rank(F) == F.shape[0] and _lp_only(F)


def form_unnormalised_about_centroid(normals, points):
    P = np.asarray(points, float)
    F = np.column_stack([closure.wrench(3.0 * np.asarray(n, float), p) for n, p in zip(normals, P - P.mean(axis=0))])
    return np.linalg.matrix_rank(F) == F.shape[0] and _lp_only(F)


def form_cvxpy_clarabel(normals, points):
    import cvxpy as cp

    F = np.column_stack([closure.wrench(n, p) for n, p in zip(normals, points)])
    if np.linalg.matrix_rank(F) < F.shape[0]:
        return False
    k = cp.Variable(F.shape[1])
    prob = cp.Problem(cp.Minimize(cp.sum(k)), [F @ k == 0, k >= 1])
    prob.solve(solver="CLARABEL")
    return prob.status == cp.OPTIMAL


def force_normalised_first(forces, points, friction_coeffs):
    forces = [np.asarray(f, float) / np.linalg.norm(f) for f in forces]
    cols = [closure.wrench(e, p) for f, p, mu in zip(forces, points, friction_coeffs) for e in edges_turned_pyramid(f, mu)]
    F = np.array(cols).T
    return np.linalg.matrix_rank(F) == F.shape[0] and _lp_only(F)


def two_with_angles(points, normals, friction_coeffs):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    alpha = np.arctan(np.broadcast_to(np.asarray(friction_coeffs, float), points.shape[:-1]))
    angle = lambda a, b: np.arccos(np.clip(np.sum(a * b, -1), -1, 1))  # noqa: E731
    squeeze = (angle(n[..., 0, :], u) < alpha[..., 0]) & (angle(n[..., 1, :], -u) < alpha[..., 1])
    expand = (angle(n[..., 0, :], -u) < alpha[..., 0]) & (angle(n[..., 1, :], u) < alpha[..., 1])
    return (squeeze | expand).tolist()


def min_friction_bisection_1e5(h, c, a):
    """A bisection on the LP to a bracket of 1e-5 (issue 26: the exercise allows it)."""
    forces, points = checks.square_grasp(h, c, a)
    closed = lambda mu: closure.is_in_force_closure(forces, points, [mu, 0.0, 0.0])  # noqa: E731
    lo, hi = 0.0, 10.0
    if not closed(hi):
        return np.inf
    while hi - lo > 1e-5:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if closed(mid) else (mid, hi)
    return hi


VALID = [
    ("check_wrench", wrench_lists), ("check_wrench", wrench_float32),
    ("check_cone_edges", edges_four_copies), ("check_cone_edges", edges_repeated_and_rescaled),
    ("check_cone_edges", edges_turned_pyramid), ("check_cone_edges", edges_single_vector_at_zero),
    ("check_form_closure", form_f_cross_p), ("check_form_closure", form_unnormalised_about_centroid),
    ("check_form_closure", form_cvxpy_clarabel),
    ("check_force_closure", force_normalised_first),
    ("check_two_contact", two_with_angles),
    ("check_min_friction_square", min_friction_bisection_1e5),
    ("check_min_friction_square", lambda h, c, a: np.float32((c - a) / h) if c > a else float("inf")),
]


@pytest.mark.parametrize("name,fn", VALID, ids=[f"{n}-{getattr(f, '__name__', 'lambda')}" for n, f in VALID])
def test_valid_forms_score_full_marks(name, fn):
    result = getattr(checks, name)(fn)
    assert result.score == result.total, repr(result)


def test_cone_view_is_the_cone_spanned():
    f = np.array([0.3, -0.4, 1.2])
    E = closure.cone_edges(f, 0.7)
    assert np.allclose(np.sort(lesson01.cone_view(f, E[::-1] * [[1.0], [2.0], [3.0], [0.5]]), axis=0), np.sort(E, axis=0))
    assert lesson01.cone_view(f, [f, 2 * f, f]).shape == (1, 3)
    assert lesson01.cone_view(f, -E).shape == (4, 3) and np.allclose(lesson01.cone_view(f, -E), -E)  # returned as given
    assert lesson01.cone_view(f, np.zeros((0, 3))).shape == (0, 3)


def test_a_bisection_to_1e5_differs_from_the_closed_form_beyond_the_frameworks_tolerance():
    """Not vacuous: compared at the framework's 1e-6, the bisection would lose cases; rounded to 4 decimals it does not."""
    h, c, a = 0.5, 0.4, 0.1
    value = min_friction_bisection_1e5(h, c, a)
    assert 1e-6 < abs(value - 0.6) / 0.6 and round(value, lesson03.DECIMALS) == 0.6


def test_min_friction_hidden_values_are_the_closed_form():
    """The hidden values come from a bisection on the LP; the derivation gives (c - a) / h."""
    from instructor.hidden.lesson03 import min_friction_hidden

    hidden = min_friction_hidden()
    assert any(case.args[2] < 0 for case in hidden) and any(case.args[2] > 0 for case in hidden)
    for case in hidden:
        h, c, a = case.args
        assert case.reference() == closed_form(h, c, a) or np.isclose(case.reference(), closed_form(h, c, a), rtol=1e-9)
        assert case.reference() == round(case.reference(), lesson03.DECIMALS) or np.isinf(case.reference())
    assert sum(not np.isclose(case.reference(), case.args[1] / case.args[0]) for case in hidden) >= 4  # c / h fails them


# ---------------------------------------------------------------- the course's references are refused
CHEATS = {
    "check_wrench": lambda f, p: closure.wrench(f, p),
    "check_cone_edges": lambda f, mu: closure.cone_edges(f, mu),
    "check_form_closure": lambda n, p: closure.is_in_form_closure(n, p),
    "check_force_closure": lambda f, p, mu: closure.is_in_form_closure(
        np.vstack([closure.cone_edges(fi, m) for fi, m in zip(f, mu)]),
        np.vstack([np.repeat([pi], len(closure.cone_edges(fi, m)), axis=0) for fi, pi, m in zip(f, p, mu)])),
    "check_two_contact": lambda p, n, mu: closure.is_in_force_closure_batch(n, p, mu) if np.ndim(p) > 2
    else closure.is_in_force_closure(n, p, mu),
    "check_min_friction_square": lambda h, c, a: closure.minimum_friction(
        lambda mu: closure.is_in_force_closure(*checks.square_grasp(h, c, a), [mu, 0, 0])),
}


@pytest.mark.guarded
@pytest.mark.parametrize("name", sorted(CHEATS))
def test_the_course_functions_an_exercise_reimplements_are_refused(name):
    result = getattr(checks, name)(CHEATS[name])
    refused = [label for label, status, message in result.rows if FORBIDDEN_MESSAGE in message]
    assert refused and result.score <= result.total - len(refused), repr(result)
    assert name in framework.FORBIDDEN


@pytest.mark.guarded
@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_the_mistakes_use_no_forbidden_reference(name):
    """Each mistake's impl runs guarded, as a student's code does: it must fail as the mistake, not as a refusal."""
    for mistake in MISTAKES[name]:
        result = getattr(checks, name)(mistake.impl)
        assert not any(FORBIDDEN_MESSAGE in message for _, _, message in result.rows), (mistake.name, repr(result))
        assert result.diagnosis == mistake.message, (mistake.name, repr(result))


def test_every_quiz_has_exactly_one_right_option():
    for qid, (question, options, explanation) in checks.QUIZZES.items():
        right = [k for k in options if checks.quiz(qid, lambda k=k: k).score == 1]
        assert len(right) == 1, qid
        wrong = next(k for k in options if k != right[0])
        result = checks.quiz(qid, lambda: wrong)
        assert result.score == 0 and explanation in result.rows[0][2]
    assert checks.quiz("01.1", lambda: "z").rows[0][1] == "FAILED"
