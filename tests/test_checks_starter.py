"""Issue 14, section 2: answers written the homework's way (tests/starter_answers.py) score full marks on the
checks of problems 1-2 (lessons 01-04); the checks call them the homework's way, on copies, and judge what the
homework asks (cones by the rays they span, grasp maps up to each contact's tangent axes); hints name the
common bugs (linprog's default bounds, local-frame forces, degrees for radians)."""

import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import starter_answers
from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, closure, socp
from gradelib.checks.framework import calling, grasp_map_invariant, homework_args

CASES = [(name, label, fn) for name, answers in starter_answers.ANSWERS.items() for label, fn in answers]

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


@pytest.mark.parametrize("name,label,fn", CASES, ids=[f"{name}-{label}" for name, label, _ in CASES])
def test_starter_style_answer_scores_full_marks(name, label, fn):
    result = getattr(checks, name)(fn)
    assert result.score == result.total >= 4, repr(result)


GUARDED = [case for case in CASES if case[0] in {"check_wrench", "check_cone_edges", "check_form_closure", "check_force_closure",
                                                  "check_min_friction_square"}]


@pytest.mark.guarded
@pytest.mark.parametrize("name,label,fn", GUARDED, ids=[f"{name}-{label}" for name, label, _ in GUARDED])
def test_starter_style_answers_of_lessons_01_03_score_full_marks_guarded(name, label, fn):
    """As a student's kernel runs them: the course's references refused, the hidden cases registered."""
    result = getattr(checks, name)(fn)
    assert result.score == result.total >= 4 and not result.diagnosis, repr(result)


def test_every_homework_exercise_of_problems_1_and_2_has_starter_answers():
    homework = {"check_wrench", "check_cone_edges", "check_form_closure", "check_force_closure", "check_min_friction_square",
                "check_grasp_map", "check_canonical_form", "check_grasp_optimization", "check_precompute"}
    assert homework <= set(starter_answers.ANSWERS)
    assert len(starter_answers.ANSWERS["check_grasp_optimization"]) >= 3


def test_starter_frames_differ_from_gradelibs():
    """The answers' tangent axes are not gradelib's, so the grasp-map check must accept another frame."""
    n = np.array([0.3, -0.5, 0.8])
    T = starter_answers.compute_local_transformation(n)
    assert np.allclose(T.T @ T, np.eye(3)) and np.isclose(np.linalg.det(T), 1.0) and np.allclose(T[:, 2], n / np.linalg.norm(n))
    assert not np.allclose(T, closure.contact_frame(n))


# ---------------------------------------------------------------- how the checks call a learner's function
def test_homework_args_are_lists_of_arrays_and_per_contact_friction():
    normals = np.array([[1.0, 0.0], [-1.0, 0.0]])
    out = homework_args((normals, normals, 0.5, np.zeros(3)), ("vectors", "vectors", "coeffs", "keep"))
    assert isinstance(out[0], list) and all(isinstance(v, np.ndarray) and v.shape == (2,) for v in out[0])
    assert out[2] == [0.5, 0.5]
    out[0][0][0] = 99.0
    out[3][0] = 99.0
    assert normals[0, 0] == 1.0  # copies


def test_calling_falls_back_to_the_lessons_types_and_keeps_typed_answers():
    seen = []

    def arrays_only(normals, mu):  # a correct answer in the lesson's style: needs arrays
        seen.append(type(normals))
        return normals.shape[0] * np.asarray(mu).size

    wrapped = calling(arrays_only, ("vectors", "coeffs"))
    assert wrapped(np.zeros((3, 2)), 0.5) == 3 and seen == [list, np.ndarray]

    def infeasible(normals, mu):
        raise socp.InfeasibleGraspError("no forces", "infeasible")

    with pytest.raises(socp.InfeasibleGraspError):
        calling(infeasible, ("vectors", "coeffs"), passthrough=(socp.InfeasibleGraspError,))(np.zeros((3, 2)), 0.5)

    def broken(normals, mu):
        raise KeyError("first")

    with pytest.raises(KeyError, match="first"):
        calling(broken, ("vectors", "coeffs"))(np.zeros((3, 2)), 0.5)


def test_arrays_only_answers_still_score_full_marks():
    def force_closure_arrays_only(forces, points, mus):
        if not isinstance(forces, np.ndarray):
            raise AttributeError("'list' object has no attribute 'shape'")
        return closure.is_in_force_closure(forces, points, mus)

    result = checks.check_force_closure(force_closure_arrays_only)
    assert result.score == result.total, repr(result)


def test_an_answer_that_modifies_its_inputs_is_judged_on_copies():
    def normalising_in_place(forces, points, friction_coeffs):  # correct, but scales the caller's arrays
        for i in range(len(forces)):
            forces[i] /= np.linalg.norm(forces[i])
            points[i] *= 1.0
        friction_coeffs[0] = friction_coeffs[0]
        return starter_answers.is_in_force_closure(forces, points, friction_coeffs)

    from gradelib.checks.lesson03 import _force_cases

    before = [np.copy(a) if isinstance(a, np.ndarray) else a for case in _force_cases() for a in case.args]
    result = checks.check_force_closure(normalising_in_place)
    assert result.score == result.total, repr(result)
    after = [a for case in _force_cases() for a in case.args]
    assert all(np.array_equal(x, y) for x, y in zip(before, after))


def test_solver_warnings_do_not_reach_the_cell():
    def warns(f, p):
        warnings.warn("solver chatter", UserWarning)
        return closure.wrench(f, p)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = checks.check_wrench(warns)
    assert result.score == result.total and not caught


# ---------------------------------------------------------------- what is judged
def test_cone_edges_judged_by_the_cone_they_span():
    def rescaled(f, mu):  # every edge of the reference, each with its own positive length
        E = closure.cone_edges(f, mu)
        return [(k + 1.5) * e for k, e in enumerate(E)]

    assert checks.check_cone_edges(rescaled).score == checks.check_cone_edges(rescaled).total

    def degrees(f, mu):  # the rotation by atan(mu) with the angle in degrees
        if mu == 0 or len(f) == 3:
            return closure.cone_edges(f, mu)
        a = np.degrees(np.arctan(mu))
        return [np.array([[np.cos(s * a), -np.sin(s * a)], [np.sin(s * a), np.cos(s * a)]]) @ f for s in (1, -1)]

    r = checks.check_cone_edges(degrees)
    assert failed_with(r, "planar edges", "radians") and rows(r)["hidden case 1"][0] == "FAILED"

    def inward_edges(f, mu):  # pointing away from f: not the cone
        return [-e for e in closure.cone_edges(f, mu)]

    assert checks.check_cone_edges(inward_edges).score == 0


def test_grasp_map_invariant_is_the_frame_freedom_exactly():
    rng = np.random.default_rng(0)
    n, p = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    Phi = socp.grasp_map(n, p)
    a = rng.uniform(0, 2 * np.pi, 3)
    R = [np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1.0]]) for t in a]
    turned = np.hstack([Phi[:, 3 * i : 3 * i + 3] @ R[i] for i in range(3)])
    assert not np.allclose(turned, Phi) and np.allclose(grasp_map_invariant(turned), grasp_map_invariant(Phi))
    swapped = Phi[:, [1, 0, 2, 3, 4, 5, 6, 7, 8]]  # contact 1 with a left-handed frame
    assert not np.allclose(grasp_map_invariant(swapped), grasp_map_invariant(Phi))
    moved = socp.grasp_map(n, p + [0.1, 0, 0])
    assert not np.allclose(grasp_map_invariant(moved), grasp_map_invariant(Phi))


def test_grasp_map_left_handed_frame_fails():
    def left_handed(normals, points):
        Phi = socp.grasp_map(normals, points)
        d = np.shape(points)[1]
        if d == 2:
            Phi[:, 0::2] *= -1  # tangent reversed
        else:
            Phi[:, 0::3], Phi[:, 1::3] = Phi[:, 1::3].copy(), Phi[:, 0::3].copy()
        return Phi

    assert checks.check_grasp_map(left_handed).score == 0


# ---------------------------------------------------------------- hints that name the common bugs
def test_linprog_default_bounds_get_their_own_hint():
    def k_zero(normals, points):  # linprog without bounds: k >= 0 and k = 0 solves F k = 0
        F = np.column_stack([closure.wrench(n, p) for n, p in zip(normals, points)])
        res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), method="highs")
        return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0

    r = checks.check_form_closure(k_zero)
    assert failed_with(r, "three planar contacts", "bounds=(1, None)") and failed_with(r, "three planar contacts", "(0, None)")

    def force_k_zero(forces, points, mus):
        F = closure.grasp_wrench_matrix(np.asarray(forces), np.asarray(points), mus)
        res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=np.zeros(F.shape[0]), method="highs")
        return np.linalg.matrix_rank(F) == F.shape[0] and res.status == 0

    r = checks.check_force_closure(force_k_zero)
    assert failed_with(r, "square, mu at threshold", "bounds=(1, None)")


def test_local_frame_forces_get_their_hint():
    def local(normals, points, mus, w):
        world = socp.grasp_optimization(normals, points, mus, w)
        return [T.T @ f for T, f in zip(closure.contact_frame(np.asarray(normals, float)), world)]

    assert failed_with(checks.check_grasp_optimization(local), "homework planar case", "local-frame forces")


def test_the_starters_none_for_infeasible_gets_the_typed_answer_hint():
    def returns_none_then_crashes(normals, points, mus, w):
        try:
            return starter_answers.grasp_optimization(normals, points, mus, w)
        except socp.InfeasibleGraspError:
            x = None  # the starter's solve_socp returns None, then f = x[:-1] fails
            return x[:-1]

    r = checks.check_grasp_optimization(returns_none_then_crashes)
    assert failed_with(r, "frictionless finger, only a pull balances", "raise InfeasibleGraspError")
    assert r.score == r.total - 1


def test_an_answer_naming_a_solver_the_environment_lacks_is_judged_all_the_same():
    import cvxpy as cp

    assert "MOSEK" not in cp.installed_solvers()

    def mosek_form_closure(normals, points):
        F = np.column_stack([starter_answers.wrench(n, p) for n, p in zip(normals, points)])
        if np.linalg.matrix_rank(F) < F.shape[0]:
            return False
        k = cp.Variable(F.shape[1])
        prob = cp.Problem(cp.Minimize(cp.sum(k)), [F @ k == 0, k >= 1])
        prob.solve(solver=cp.MOSEK)
        return prob.status not in ["infeasible", "unbounded"]

    solve = cp.Problem.solve
    result = checks.check_form_closure(mosek_form_closure)
    assert result.score == result.total, repr(result)
    assert cp.Problem.solve is solve  # unpatched afterwards
    with pytest.raises(cp.error.SolverError):
        mosek_form_closure(checks.TRIANGLE["normals"], checks.TRIANGLE["points"])


def test_zero_edges_fail_without_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = checks.check_cone_edges(lambda f, mu: [0 * np.asarray(f, float)] * (1 if mu == 0 else 2 if len(f) == 2 else 4))
    assert result.score == 0 and not caught, [str(w.message) for w in caught]


def test_the_starter_answers_need_what_the_checks_now_give():
    """Not vacuous: called the lesson's way, or judged by one implementation's form, these answers fail."""
    n = [np.array([1.0, 0.0]), np.array([-1.0, 0.0])]
    p = [np.array([-1.0, 0.0]), np.array([1.0, 0.0])]
    with pytest.raises(TypeError):  # friction_coeffs[i] on one number
        starter_answers.is_in_force_closure(n, p, 0.5)
    with pytest.raises(AttributeError):  # points[0].shape on a list of lists
        starter_answers.grasp_optimization([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], [1.0, 1.0], np.array([0.0, -1.0, 0.0]))
    f = np.array([0.0, 2.0])
    assert not np.allclose(np.sort(np.array(starter_answers.cone_edges_rotated(f, 0.5)), axis=0),
                           np.sort(closure.cone_edges(f, 0.5), axis=0))  # same cone, other lengths
    normals, points = checks.ring_grasp()
    assert not np.allclose(starter_answers.grasp_map(list(normals), list(points)), socp.grasp_map(normals, points))  # other frames
