"""The check framework and lessons 01-03 (other lessons: test_checks_lessonNN.py): full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest
from scipy.optimize import linprog

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, closure

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


REFERENCE = {
    "check_wrench": closure.wrench,
    "check_cone_edges": closure.cone_edges,
    "check_form_closure": closure.is_in_form_closure,
    "check_force_closure": closure.is_in_force_closure,
    "check_two_contact": closure.two_contact_force_closure,
    "check_min_friction_square": lambda h, c, a: (c - a) / h if c > a else np.inf,
}


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_reference_scores_full_marks(name):
    result = getattr(checks, name)(REFERENCE[name])
    assert result.score == result.total > 3, repr(result)


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_stub_is_not_attempted(name):
    def stub(*args):
        raise NotImplementedError

    result = getattr(checks, name)(stub)
    assert result.score == 0 and not result.attempted
    assert "not attempted" in repr(result)


def test_hidden_expected_values_never_printed():
    def wrong(f, p):
        return np.zeros(3) + 12345.678

    text = repr(checks.check_wrench(wrong))
    assert "expected" in text  # visible cases show expected values
    hidden_lines = [line for line in text.splitlines() if "hidden case" in line]
    assert hidden_lines and all("expected" not in line and "12345" not in line for line in hidden_lines)


# ---------------------------------------------------------------- realistic mistakes
def wrench_f_cross_p(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    tau = f[0] * p[1] - f[1] * p[0] if f.size == 2 else np.cross(f, p)
    return np.r_[f, tau]


def wrench_torque_first(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[closure.wrench(f, p)[f.size :], f]


def wrench_no_asarray(f, p):
    return f + [f[0] * p[1] - f[1] * p[0]] if len(f) == 2 else closure.wrench(f, p)


def test_wrench_mistakes_get_their_hints():
    assert failed_with(checks.check_wrench(wrench_f_cross_p), "planar torque sign", "order of the cross product")
    assert failed_with(checks.check_wrench(wrench_torque_first), "spatial layout", "force first")
    assert failed_with(checks.check_wrench(wrench_no_asarray), "integer arrays", "f + [tau] adds tau")


def edges_unscaled_tangent(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    T = closure.contact_frame(f)
    if f.size == 2:
        return np.array([f + mu * T[:, 0], f - mu * T[:, 0]])
    return np.array([f + mu * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in np.arange(4) * np.pi / 2])


def edges_mu_zero_four_copies(f, mu):
    f = np.asarray(f, float)
    return closure._edges(f, np.asarray(mu), 4) if f.size == 3 else closure.cone_edges(f, mu)


def edges_uneven(f, mu):
    f = np.asarray(f, float)
    if mu == 0 or f.size == 2:
        return closure.cone_edges(f, mu)
    T = closure.contact_frame(f)
    n = np.linalg.norm(f)
    return np.array([f + mu * n * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in (0, 1, 2, 4)])


def test_cone_edge_mistakes_get_their_hints():
    assert failed_with(checks.check_cone_edges(edges_unscaled_tangent), "planar edges", "scale the tangent by |f|")
    assert failed_with(checks.check_cone_edges(edges_unscaled_tangent), "spatial edges on the cone", "not on the cone")
    assert failed_with(checks.check_cone_edges(edges_mu_zero_four_copies), "mu = 0", "single edge")
    assert failed_with(checks.check_cone_edges(edges_uneven), "tilted force, 4 edges", "evenly spaced")


def _lp_only(F):
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1, None), method="highs")
    return res.status == 0


def form_without_rank(normals, points):
    return _lp_only(closure.grasp_wrench_matrix(normals, points))


def form_k_nonnegative(normals, points):
    F = closure.grasp_wrench_matrix(normals, points)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(0, None), method="highs")
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0  # k = 0 is always feasible


def form_planar_only(normals, points):
    normals = np.asarray(normals, float)
    if normals.shape[1] == 3:
        raise ValueError("planar only")
    return closure.is_in_form_closure(normals, points)


def test_form_closure_mistakes_get_their_hints():
    assert failed_with(checks.check_form_closure(form_without_rank), "collinear opposed fingers", "missing rank test")
    assert failed_with(checks.check_form_closure(form_k_nonnegative), "three planar contacts", "at least 4")
    assert failed_with(checks.check_form_closure(form_planar_only), "cube, seven contacts", "spatial case")


def force_ignores_friction(forces, points, mus):
    return closure.is_in_form_closure(forces, points)


def force_k_nonnegative_tolerance(forces, points, mus):
    F = closure.grasp_wrench_matrix(forces, points, mus)
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), bounds=(1e-12, None), method="highs")
    return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0


def force_frictionless_gets_edges(forces, points, mus):
    mus = np.broadcast_to(np.asarray(mus, float), (len(forces),))
    return closure.is_in_force_closure(forces, points, np.where(mus == 0, 1e-3, mus))


def test_force_closure_mistakes_get_their_hints():
    assert failed_with(checks.check_force_closure(force_ignores_friction), "antipodal pair, mu = 0.5", "cone edges")
    assert failed_with(checks.check_force_closure(force_k_nonnegative_tolerance), "square, mu at threshold", "strict")
    assert failed_with(checks.check_force_closure(force_frictionless_gets_edges), "antipodal pair, mu = 0", "only its normal")


def two_uses_mu_as_angle(points, normals, mus):
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    u = points[..., 1, :] - points[..., 0, :]
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    mus = np.broadcast_to(mus, points.shape[:-1])
    a0 = np.arccos(np.clip(np.sum(n[..., 0, :] * u, -1), -1, 1))
    a1 = np.arccos(np.clip(np.sum(n[..., 1, :] * -u, -1), -1, 1))
    return (a0 < mus[..., 0]) & (a1 < mus[..., 1])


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


def test_two_contact_mistakes_get_their_hints():
    assert failed_with(checks.check_two_contact(two_uses_mu_as_angle), "line outside one cone", "atan(mu)")
    assert failed_with(checks.check_two_contact(two_non_strict), "mu = 0", "strict inequality")
    assert failed_with(checks.check_two_contact(two_not_vectorised), "stack of three grasps", "stacks of grasps")
    squeeze_only = lambda p, n, mu: closure.two_contact_force_closure(p, n, mu) & ~closure.two_contact_force_closure(p, -np.asarray(n, float), mu)
    assert failed_with(checks.check_two_contact(squeeze_only), "expanding pair", "expanding grasp")


def test_min_friction_hidden_values_are_the_closed_form():
    """The hidden values are sealed from a bisection on the LP; the derivation gives (c - a) / h."""
    from gradelib.checks.lesson03 import _min_friction_cases

    hidden = [case for case in _min_friction_cases() if case.hidden]
    assert len(hidden) == 4 and any(case.args[2] < 0 for case in hidden) and any(case.args[2] > 0 for case in hidden)
    for case in hidden:
        h, c, a = case.args
        assert np.isclose(case.reference(), (c - a) / h, rtol=1e-7)
        assert not np.isclose(case.reference(), c / h)  # the homework's c / h (f1 at the origin) fails every hidden case


def test_min_friction_mistakes():
    ignores_a = checks.check_min_friction_square(lambda h, c, a: c / h)  # the section-2 answer, unchanged
    assert rows(ignores_a)["the homework: a = 0"][0] == "passed" and ignores_a.score == 1
    assert "horizontal run c - a" in rows(ignores_a)["hidden case 1"][1]
    plus_a = checks.check_min_friction_square(lambda h, c, a: (c + a) / h if c > a else np.inf)
    assert failed_with(plus_a, "hidden case 2", "the sign of a matters")
    inverted = checks.check_min_friction_square(lambda h, c, a: h / (c - a) if c > a else np.inf)
    assert failed_with(inverted, "hidden case 3", "which length goes on top")
    assert inverted.score == 1  # only the never case
    absolute = checks.check_min_friction_square(lambda h, c, a: abs(c - a) / h)
    assert failed_with(absolute, "c < a: no friction suffices", "return np.inf")
    assert absolute.score == absolute.total - 1
    as_angle = checks.check_min_friction_square(lambda h, c, a: np.arctan((c - a) / h) if c > a else np.inf)
    assert failed_with(as_angle, "the homework: a = 0", "the line from f1")
    nan_never = checks.check_min_friction_square(lambda h, c, a: (c - a) / h if c > a else np.nan)
    assert failed_with(nan_never, "c < a: no friction suffices", "np.inf")
    numeric = checks.check_min_friction_square(  # a bisection on the LP is a correct answer too
        lambda h, c, a: closure.minimum_friction(lambda mu: closure.is_in_force_closure(*checks.square_grasp(h, c, a), [mu, 0, 0]))
    )
    assert numeric.score == numeric.total


def test_every_quiz_has_exactly_one_right_option():
    for qid, (question, options, explanation) in checks.QUIZZES.items():
        right = [k for k in options if checks.quiz(qid, lambda k=k: k).score == 1]
        assert len(right) == 1, qid
        wrong = next(k for k in options if k != right[0])
        result = checks.quiz(qid, lambda: wrong)
        assert result.score == 0 and explanation in result.rows[0][2]
    assert checks.quiz("01.1", lambda: "z").rows[0][1] == "FAILED"
