"""Exercise checks of lesson 04: the catalogue of mistakes (issue 26).

Every catalogued mistake (``gradelib.checks.lesson04.*_MISTAKES``) fails its check and gets its own
diagnosis, also where the course's references refuse (a learner's kernel); the same mistakes written as
students write them (cvxpy, the starter's helpers and frames, lists) get the same diagnosis; every valid
alternative (other frames, orders, types, solvers, formulations) scores full marks; every hidden case fails
at least one mistake; and the issue's items: left-handed frames are named, an answer returning ``None``
for an infeasible grasp is reported without a crash, and an answer that solves a new SOCP for every query
fails the precomputation.
"""

import cvxpy as cp
import numpy as np
import pytest

import starter_answers
from conftest import failed_with, rows  # noqa: F401
from gradelib import checks, socp
from gradelib.checks import lesson04 as L
from gradelib.geometry import contact_frame, cross_matrix

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too

CHECKS = {"check_grasp_map": (checks.check_grasp_map, L.MAP_MISTAKES, socp.grasp_map),
          "check_canonical_form": (checks.check_canonical_form, L.CANON_MISTAKES, socp.socp_canonical_form),
          "check_grasp_optimization": (checks.check_grasp_optimization, L.OPT_MISTAKES, socp.grasp_optimization),
          "check_precompute": (checks.check_precompute, L.PRE_MISTAKES, socp.precompute_force_closure)}
CATALOGUE = [(name, m) for name, (_, mistakes, _) in CHECKS.items() for m in mistakes]


def test_lesson_04_references_score_full_marks():
    for check, _, ref in CHECKS.values():
        result = check(ref)
        assert result.score == result.total >= 6 and not result.diagnosis, repr(result)


@pytest.fixture(scope="module")
def catalogue():
    """``{(check, mistake name): result}`` of every catalogued mistake, run once as a learner's kernel runs it
    (the forbidden references refuse: the mistakes are written without them) with the hidden cases registered."""
    import instructor.hidden
    from gradelib.checks import framework

    assert framework._GUARD["enabled"]  # module fixtures are set up before the tests' references_allowed
    framework.clear_hidden()
    instructor.hidden.register_all()
    try:
        return {(name, m.name): CHECKS[name][0](m.impl) for name, m in CATALOGUE}
    finally:
        framework.clear_hidden()


@pytest.mark.parametrize("name,mistake", CATALOGUE, ids=[f"{n}-{m.name}" for n, m in CATALOGUE])
def test_every_catalogued_mistake_fails_with_its_own_diagnosis(catalogue, name, mistake):
    from gradelib.checks.framework import FORBIDDEN_MESSAGE

    result = catalogue[name, mistake.name]
    assert result.score < result.total and result.diagnosis == mistake.message, repr(result)
    assert not any(FORBIDDEN_MESSAGE in message for _, _, message in result.rows)
    text = repr(result)
    assert text.count(mistake.message) == 1 and "(see the diagnosis above)" in text


def test_every_case_fails_some_catalogued_mistake(catalogue, hidden_cases):
    """A case that no mistake fails adds nothing: every visible and every hidden case fails at least one."""
    for name, (_, mistakes, _) in CHECKS.items():
        failed = {label for m in mistakes for label, status, _ in catalogue[name, m.name].rows if status != "passed"}
        labels = [case.label for case in checks.ALL_CASES[name]()] + [f"hidden case {i + 1}" for i in range(len(hidden_cases[name]()))]
        assert len(labels) > len(checks.ALL_CASES[name]()) and set(labels) <= failed, (name, set(labels) - failed)


# ---------------------------------------------------------------- exercise 1: the grasp map, as students write it
def starter_map(normals, points, torque_sign=1.0, swap=False):
    """The starter's frames (other tangent axes than contact_frame's), lists in."""
    blocks = []
    for n, p in zip(normals, points):
        T = starter_answers.compute_local_transformation(np.asarray(n, float))
        if swap and len(n) == 3:
            T = T[:, [1, 0, 2]]
        blocks.append(np.vstack((T, torque_sign * starter_answers.cross_matrix(np.asarray(p, float)) @ T)))
    return np.hstack(blocks)


def planar_left_map(normals, points):
    """t = (-n_y, n_x): the normal turned by +90 degrees, a reflection [t, n] (spatial right)."""
    blocks = []
    for n, p in zip(normals, points):
        n, p = np.asarray(n, float) / np.linalg.norm(n), np.asarray(p, float)
        if len(n) == 2:
            T = np.column_stack([[-n[1], n[0]], n])
            blocks.append(np.vstack([T, [p[0] * T[1] - p[1] * T[0]]]))
        else:
            T = contact_frame(n)
            blocks.append(np.vstack([T, cross_matrix(p) @ T]))
    return np.hstack(blocks)


def world_map(normals, points):
    n, p = np.asarray(normals, float), np.asarray(points, float)
    if n.shape[1] == 2:
        return np.vstack([np.hstack([np.eye(2)] * len(p)), np.concatenate([[-q[1], q[0]] for q in p])])
    return np.vstack([np.hstack([np.eye(3)] * len(p)), np.hstack([cross_matrix(q) for q in p])])


def test_grasp_map_mistakes_as_students_write_them_get_their_diagnosis():
    assert checks.check_grasp_map(lambda n, p: starter_map(n, p, torque_sign=-1.0)).diagnosis == L.MAP_F_CROSS_P.message
    assert checks.check_grasp_map(lambda n, p: starter_map(n, p, swap=True)).diagnosis == L.MAP_LEFT_SPATIAL.message
    assert checks.check_grasp_map(planar_left_map).diagnosis == L.MAP_LEFT_PLANAR.message
    assert checks.check_grasp_map(world_map).diagnosis == L.MAP_NO_FRAME.message
    r = checks.check_grasp_map(lambda n, p: [list(col) for col in socp.grasp_map(n, p).T])  # transposed, as lists
    assert r.diagnosis == L.MAP_TRANSPOSED.message


def test_grasp_map_hint_names_the_handedness():
    r = checks.check_grasp_map(planar_left_map)
    assert failed_with(r, "planar, one contact", "a rotation") and "det -1" in r.diagnosis
    assert rows(r)["spatial, one contact"][0] == "passed"
    r = checks.check_grasp_map(lambda n, p: starter_map(n, p, swap=True))
    assert failed_with(r, "spatial, one contact", "right-handed, det T_i = +1")


def test_grasp_map_accepts_valid_alternatives():
    rng = np.random.default_rng(4)

    def turned(normals, points):  # each contact's tangent axes turned by its own angle about the normal
        Phi = socp.grasp_map(normals, points)
        d = np.shape(points)[1]
        if d == 2:
            return Phi
        for i in range(Phi.shape[1] // 3):
            a = rng.uniform(0, 2 * np.pi)
            R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])
            Phi[:, 3 * i : 3 * i + 3] = Phi[:, 3 * i : 3 * i + 3] @ R
        return Phi

    for fn in (starter_answers.grasp_map, starter_map, turned, lambda n, p: socp.grasp_map(n, p).tolist(),
               lambda n, p: socp.grasp_map(n, p).astype(np.float32)):
        result = checks.check_grasp_map(fn)
        assert result.score == result.total, repr(result)


def test_left_handed_frames_lose_no_marks_in_the_optimisation():
    """The optimisation judges world-frame forces: any frame will do there (the grasp map asks for rotations)."""
    def left_handed_optimization(normals, points, mus, w):
        n = np.asarray(normals, float)
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        M, d = n.shape
        T = contact_frame(n)
        T = T * np.array([-1.0, 1.0]) if d == 2 else T[:, :, [1, 0, 2]]
        blocks = [np.vstack([Ti, [p[0] * Ti[1] - p[1] * Ti[0]] if d == 2 else cross_matrix(p) @ Ti]) for Ti, p in zip(T, np.asarray(points, float))]
        f, s = cp.Variable(M * d), cp.Variable()
        cons = [np.hstack(blocks) @ f + np.asarray(w, float) == 0]
        for i in range(M):
            fi = f[i * d : (i + 1) * d]
            cons += [cp.norm(fi[: d - 1]) <= mus[i] * fi[d - 1], fi[d - 1] >= 0, cp.norm(fi) <= s]
        problem = cp.Problem(cp.Minimize(s), cons)
        problem.solve(solver=cp.CLARABEL)
        if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            raise socp.InfeasibleGraspError("infeasible", problem.status)
        return np.einsum("mij,mj->mi", T, f.value.reshape(M, d))

    result = checks.check_grasp_optimization(left_handed_optimization)
    assert result.score == result.total, repr(result)


def test_grasp_map_none_is_reported_without_a_crash():
    r = checks.check_grasp_map(lambda n, p: None)
    assert r.score == 0 and all(status == "error" and "returned None" in message for _, status, message in r.rows)


# ---------------------------------------------------------------- exercise 2: the canonical form
def canonical_wrong_sign(*args):
    data = socp.socp_canonical_form(*args)
    return data.h, data.A, data.b, data.c, data.d, data.F, -data.g


def canonical_no_epigraph(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 3
    h = np.zeros_like(data.h)
    d = (len(h) - 1) // M
    h[[i * d + d - 1 for i in range(M)]] = 1.0  # minimise the sum of normal forces instead
    keep = list(range(M)) + list(range(2 * M, 3 * M))
    return h, [data.A[k] for k in keep], [data.b[k] for k in keep], [data.c[k] for k in keep], [data.d[k] for k in keep], data.F, data.g


def canonical_friction_only_normal(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 3
    c = [ci / max(ci.max(), 1e-12) if ci.any() else ci for ci in data.c[:M]] + data.c[M:]  # mu dropped: ||f_t|| <= f_n
    return data.h, data.A, data.b, c, data.d, data.F, data.g


def canonical_no_push(*args):
    """The homework's canonical form (iii): friction and epigraph cones only, no f_n >= 0."""
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 3
    return data.h, data.A[: 2 * M], data.b[: 2 * M], data.c[: 2 * M], data.d[: 2 * M], data.F, data.g


def canonical_starter_sign(*args):
    As, bs, cs, ds, F, g, h = starter_answers.socp_data_starter_order(*args)
    return As, bs, cs, ds, F, -g, h


def canonical_starter_no_s_column(*args):
    As, bs, cs, ds, F, g, h = starter_answers.socp_data_starter_order(*args)
    return As, bs, cs, ds, F[:, :-1], g, h


def test_canonical_mistakes_as_students_write_them_get_their_diagnosis():
    for fn, mistake in [(canonical_wrong_sign, L.CANON_SIGN), (canonical_starter_sign, L.CANON_SIGN),
                        (canonical_no_epigraph, L.CANON_SUM_NORMALS), (canonical_friction_only_normal, L.CANON_NO_MU),
                        (canonical_no_push, L.CANON_NO_PUSH), (canonical_starter_no_s_column, L.CANON_NO_S_COLUMN)]:
        r = checks.check_canonical_form(fn)
        assert r.diagnosis == mistake.message, (fn.__name__, repr(r))


def test_canonical_form_case_hints():
    assert failed_with(checks.check_canonical_form(canonical_wrong_sign), "equality constraints", "g = -w_ext")
    r = checks.check_canonical_form(canonical_no_epigraph)
    assert failed_with(r, "objective picks s", "h = e_s")
    assert failed_with(checks.check_canonical_form(canonical_friction_only_normal), "solves the two-finger hold", "friction cones")


def test_canonical_form_without_push_cones_gets_the_f_n_hint():
    r = checks.check_canonical_form(canonical_no_push)
    for label in ("frictionless finger, only a pull balances", "frictionless support under an upward push"):
        assert failed_with(r, label, "f_n >= 0") and failed_with(r, label, "||0|| <= e_n'x")
    assert rows(r)["hidden case 2"][0] == "FAILED"  # the hidden planar support: the homework's form lets it pull
    assert r.score == r.total - 3, repr(r)  # everything that does not involve a frictionless contact still passes


def test_canonical_form_accepts_valid_alternatives():
    def s_first(*args):  # x = [s; f]
        d = socp.socp_canonical_form(*args)
        perm = np.r_[len(d.h) - 1, np.arange(len(d.h) - 1)]
        return d.h[perm], [A[:, perm] for A in d.A], d.b, [c[perm] for c in d.c], d.d, d.F[:, perm], d.g

    def negated_equality(*args):  # -F x = -g
        d = socp.socp_canonical_form(*args)
        return d.h, d.A, d.b, d.c, d.d, -d.F, -d.g

    def push_as_zero_row(*args):  # ||0 x + 0|| <= f_n with a 1 x n zero A_i instead of an empty one
        d = socp.socp_canonical_form(*args)
        M = len(d.A) // 3
        A = d.A[: 2 * M] + [np.zeros((1, len(d.h)))] * M
        return d.h, A, d.b[: 2 * M] + [np.zeros(1)] * M, d.c, d.d, d.F, d.g

    def push_only_where_frictionless(*args):  # mu > 0 implies f_n >= 0: push cones only at mu = 0
        d = socp.socp_canonical_form(*args)
        M = len(d.A) // 3
        mus = np.broadcast_to(np.asarray(args[2], float), (M,))
        keep = list(range(2 * M)) + [2 * M + i for i in range(M) if mus[i] == 0]
        return d.h, [d.A[k] for k in keep], [d.b[k] for k in keep], [d.c[k] for k in keep], [d.d[k] for k in keep], d.F, d.g

    def as_dict(*args):
        d = socp.socp_canonical_form(*args)
        return {"h": d.h, "A": d.A, "b": d.b, "c": d.c, "d": d.d, "F": d.F, "g": d.g}

    for fn in (s_first, negated_equality, push_as_zero_row, push_only_where_frictionless, as_dict, socp.socp_canonical_form,
               starter_answers.socp_data_starter_order, starter_answers.socp_data_s_first):
        result = checks.check_canonical_form(fn)
        assert result.score == result.total, repr(result)


# ---------------------------------------------------------------- exercise 3: the optimisation, as students write it
def cvxpy_forces(n, p, mu, w, push=True, objective="max", sign=1.0, frames=None, infeasible="raise", rotate=True, back=None):
    """A learner's cvxpy model with one bug at a time (its own frames from contact_frame, CLARABEL)."""
    n, p, w = np.asarray(n, float), np.asarray(p, float), np.asarray(w, float)
    M, d = n.shape
    mus = np.broadcast_to(np.asarray(mu, float), (M,))
    T = contact_frame(n) if frames is None else frames(n)
    Phi = np.hstack([np.vstack([Ti, [q[0] * Ti[1] - q[1] * Ti[0]] if d == 2 else cross_matrix(q) @ Ti]) for Ti, q in zip(T, p)])
    f = cp.Variable(M * d)
    norms = [cp.norm(f[i * d : (i + 1) * d]) for i in range(M)]
    cons = [Phi @ f + sign * w == 0] + [cp.norm(f[i * d : i * d + d - 1]) <= mus[i] * f[i * d + d - 1] for i in range(M)]
    cons += [f[d - 1 :: d] >= 0] if push else []
    goal = {"max": cp.max(cp.hstack(norms)), "sum norms": cp.sum(cp.hstack(norms)), "sum normals": cp.sum(f[d - 1 :: d])}[objective]
    problem = cp.Problem(cp.Minimize(goal), cons)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        if infeasible == "raise":
            raise socp.InfeasibleGraspError("infeasible", problem.status)
        if infeasible == "none":
            return None
        x = None  # the starter: solve_socp returns None, then f = x[:-1]
        return x[:-1]
    local = f.value.reshape(M, d)
    return np.einsum("mij,mj->mi", T if back is None else back(n), local) if rotate else local


def optimization_seed_form(n, p, mu, w, push=False, raise_infeasible=True, epigraph=True):
    """The homework's program (7) in cvxpy (``push=False``: no f_n >= 0); ``push=True`` is a correct answer."""
    n, p = np.asarray(n, float), np.asarray(p, float)
    M, d = n.shape
    mus = np.broadcast_to(np.asarray(mu, float), (M,))
    f, s = cp.Variable(M * d), cp.Variable()
    cons = [socp.grasp_map(n, p) @ f + w == 0]
    for i in range(M):
        fi = f[i * d : (i + 1) * d]
        cons += [cp.norm(fi[: d - 1]) <= mus[i] * fi[d - 1]]
        cons += [cp.norm(fi) <= s] if epigraph else []
        cons += [cp.SOC(fi[d - 1], cp.Constant(np.zeros(1)))] if push else []  # ||0|| <= f_n, written as a cone
    objective = s if epigraph else cp.max(cp.hstack([cp.norm(f[i * d : (i + 1) * d]) for i in range(M)]))
    problem = cp.Problem(cp.Minimize(objective), cons)
    problem.solve(solver=cp.CLARABEL)
    if raise_infeasible and problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise socp.InfeasibleGraspError("no admissible forces", problem.status)
    return np.einsum("mij,mj->mi", socp.contact_frame(n), f.value.reshape(M, d))


STUDENT_OPT = [
    ("local frame", lambda *a: cvxpy_forces(*a, rotate=False), L.OPT_LOCAL),
    ("Phi f = w", lambda *a: cvxpy_forces(*a, sign=-1.0), L.OPT_SIGN),
    ("sum of norms", lambda *a: cvxpy_forces(*a, objective="sum norms"), L.OPT_SUM_NORMS),
    ("no push (7)", optimization_seed_form, L.OPT_NO_PUSH),
    ("None", lambda *a: cvxpy_forces(*a, infeasible="none"), L.OPT_NONE),
    ("x[:-1] of None", lambda *a: cvxpy_forces(*a, infeasible="index"), L.OPT_NONE),
    ("first mu", lambda n, p, mu, w: cvxpy_forces(n, p, [mu[0]] * len(n), w), L.OPT_ONE_MU),
    ("T' f", lambda *a: cvxpy_forces(*a, back=lambda n: np.swapaxes(contact_frame(n), 1, 2)), L.OPT_T_TRANSPOSED),
    ("no frames", lambda *a: cvxpy_forces(*a, frames=lambda n: np.broadcast_to(np.eye(n.shape[1]), (len(n),) + (n.shape[1],) * 2)),
     L.OPT_NO_FRAMES),
]


@pytest.mark.parametrize("label,fn,mistake", STUDENT_OPT, ids=[s[0] for s in STUDENT_OPT])
def test_optimization_mistakes_as_students_write_them_get_their_diagnosis(label, fn, mistake):
    r = checks.check_grasp_optimization(fn)
    assert r.score < r.total and r.diagnosis == mistake.message, repr(r)


def test_local_frame_forces_get_their_diagnosis_not_the_push_hint():
    r = checks.check_grasp_optimization(lambda *a: cvxpy_forces(*a, rotate=False))
    text = repr(r)
    assert "world-frame" in r.diagnosis and "f_n >= 0" not in text.split("\n")[1]
    assert failed_with(r, "homework planar case", "local-frame forces")


def test_the_sum_hint_is_only_given_where_sums_and_min_max_differ():
    """On the two-finger hold min-max, sum of norms and sum of normal forces coincide (symmetry): the hold case
    passes sum-of-forces answers and must not tell min-max answers with another bug to stop minimising a sum."""
    for objective in ("sum norms", "sum normals"):
        r = checks.check_grasp_optimization(lambda *a, o=objective: cvxpy_forces(*a, objective=o))
        assert rows(r)["two-finger hold optimum"][0] == "passed"
        assert failed_with(r, "three fingers, min-max optimum", "not a sum of norms or normal forces")
        assert rows(r)["equilibrium and cones (3-D)"][0] == "passed"
    for mutant in (lambda *a: cvxpy_forces(*a, sign=-1.0), lambda *a: cvxpy_forces(*a, rotate=False)):
        status, message = rows(checks.check_grasp_optimization(mutant))["two-finger hold optimum"]
        assert status == "FAILED" and "sum" not in message and "balance the weight" in message


def test_grasp_optimization_without_f_n_geq_0_gets_the_hint():
    r = checks.check_grasp_optimization(optimization_seed_form)
    for label in ("frictionless finger, only a pull balances", "frictionless support under an upward push"):
        assert failed_with(r, label, "f_n >= 0")
    assert rows(r)["hidden case 2"][0] == "FAILED"  # the ring with a frictionless finger on top
    assert r.score == r.total - 3, repr(r)


def test_an_answer_returning_none_when_infeasible_is_reported_without_a_crash():
    """The homework starter's habit: solve_socp returns None for an infeasible program."""
    for infeasible in ("none", "index"):
        r = checks.check_grasp_optimization(lambda *a, i=infeasible: cvxpy_forces(*a, infeasible=i))
        assert r.score == r.total - 1, repr(r)
        assert failed_with(r, "frictionless finger, only a pull balances", "raise InfeasibleGraspError")
        assert "returning None" in rows(r)["frictionless finger, only a pull balances"][1]
    r = checks.check_grasp_optimization(lambda *a: None)  # None everywhere: said, not a TypeError of the check
    assert r.score == 0
    assert all("returned None" in message for label, _, message in r.rows if label != "frictionless finger, only a pull balances")


def test_grasp_optimization_accepts_valid_alternatives():
    alternatives = [
        lambda *a: optimization_seed_form(*a, push=True),  # f_n >= 0 as the cone ||0|| <= f_n
        lambda *a: optimization_seed_form(*a, push=True, epigraph=False),  # cp.max of the norms, no epigraph variable
        lambda *a: [list(f) for f in cvxpy_forces(*a)],  # a list of lists
        lambda n, p, mu, w: cvxpy_forces(n, p, mu, w, frames=lambda m: np.array([starter_answers.compute_local_transformation(x) for x in m])),
        socp.grasp_optimization_cvxpy,
        *[fn for _, fn in starter_answers.ANSWERS["check_grasp_optimization"]],
    ]
    for fn in alternatives:
        result = checks.check_grasp_optimization(fn)
        assert result.score == result.total, repr(result)


# ---------------------------------------------------------------- exercise 4: precomputation
def starter_units(n, p, mu, solve=starter_answers.grasp_optimization_world):
    return [np.array(solve(n, p, mu, u)) for u in socp.unit_wrenches(len(p[0]))]


def precompute_resolve_each(n, p, mu):
    return lambda w: starter_answers.grasp_optimization_world(n, p, mu, np.asarray(w, float))


def precompute_positive_only(n, p, mu):
    units = starter_units(n, p, mu)
    return lambda w: sum(max(wj, 0.0) * units[2 * j] for j, wj in enumerate(w))


def precompute_signed(n, p, mu):
    units = starter_units(n, p, mu)
    return lambda w: sum(wj * units[2 * j] for j, wj in enumerate(w))


def precompute_seed_form(n, p, mu):
    """The heuristic right, on unit-wrench solutions of the homework's program (7): no f_n >= 0."""
    sols = np.array([optimization_seed_form(n, p, mu, u) for u in socp.unit_wrenches(np.shape(n)[1])])

    def f(w):
        w = np.asarray(w, float)
        return np.einsum("j,jmd->md", np.maximum(w, 0.0), sols[0::2]) + np.einsum("j,jmd->md", np.maximum(-w, 0.0), sols[1::2])

    return f


def precompute_fixed_six(n, p, mu):
    units = [np.array(starter_answers.grasp_optimization_world(n, p, mu, u)) for u in socp.unit_wrenches(3)]
    return lambda w: sum(max(wj, 0.0) * units[2 * j] + max(-wj, 0.0) * units[2 * j + 1] for j, wj in enumerate(w))


STUDENT_PRE = [("re-solve", precompute_resolve_each, L.PRE_RESOLVE), ("positive only", precompute_positive_only, L.PRE_POSITIVE_ONLY),
               ("signed", precompute_signed, L.PRE_SIGNED), ("program (7)", precompute_seed_form, L.PRE_NO_PUSH),
               ("np.eye(6)", precompute_fixed_six, L.PRE_SPATIAL_ONLY)]


@pytest.mark.parametrize("label,fn,mistake", STUDENT_PRE, ids=[s[0] for s in STUDENT_PRE])
def test_precompute_mistakes_as_students_write_them_get_their_diagnosis(label, fn, mistake):
    r = checks.check_precompute(fn)
    assert r.score < r.total and r.diagnosis == mistake.message, repr(r)


def test_solving_a_new_socp_per_query_fails_the_precomputation():
    """The issue's item: it scored 5/5; the optimum is below the combination off the axes, so it fails there."""
    for fn in (precompute_resolve_each, lambda n, p, mu: (lambda w: socp.grasp_optimization(n, p, mu, w))):
        r = checks.check_precompute(fn)
        assert failed_with(r, "answers from the 12 solutions", "solving a new SOCP for every w")
        assert rows(r)["exact on the axes (frictionless finger on top)"][0] == "passed"  # exact on the axes, like the heuristic
        assert rows(r)["hidden case 1"][0] == "FAILED"


def test_precompute_on_solutions_without_f_n_geq_0_gets_the_hint():
    r = checks.check_precompute(precompute_seed_form)
    assert failed_with(r, "a frictionless finger on top", "f_n >= 0")
    assert r.score == r.total - 2, repr(r)  # on the ring (mu = 0.6 everywhere) the homework's form is right


def test_precompute_accepts_valid_alternatives():
    def with_own_optimization(n, p, mu):  # the worked answer's way: the learner's own optimisation, a dict of solutions
        plus = {j: cvxpy_forces(n, p, mu, e) for j, e in enumerate(np.eye(3 * len(p[0]) - 3))}
        minus = {j: cvxpy_forces(n, p, mu, -e) for j, e in enumerate(np.eye(3 * len(p[0]) - 3))}
        return lambda w: [sum(max(w[j], 0.0) * plus[j][i] + max(-w[j], 0.0) * minus[j][i] for j in plus) for i in range(len(p))]

    for fn in (with_own_optimization, *[fn for _, fn in starter_answers.ANSWERS["check_precompute"]]):
        result = checks.check_precompute(fn)
        assert result.score == result.total, repr(result)


def test_precompute_that_returns_no_function_is_told_so():
    r = checks.check_precompute(lambda n, p, mu: None)
    assert r.score == 0 and all("returned None" in message for _, _, message in r.rows)
    r = checks.check_precompute(lambda n, p, mu: np.zeros((2, 3)))
    assert r.score == 0 and all("not a function force_closure" in message for _, _, message in r.rows)


# ---------------------------------------------------------------- forbidden references (as a learner's kernel runs them)
@pytest.mark.guarded
@pytest.mark.parametrize("name", list(CHECKS))
def test_the_references_score_zero_where_an_exercise_forbids_them(name):
    check, _, ref = CHECKS[name]
    result = check(ref)
    assert result.score == 0 and all("write it yourself" in message for _, _, message in result.rows), repr(result)


@pytest.mark.guarded
def test_close_equivalents_of_the_references_are_refused_too():
    via_canonical = lambda n, p: socp.socp_canonical_form(n, p, 0.5, np.zeros(3 * len(p[0]) - 3)).F[:, :-1]  # noqa: E731
    assert checks.check_grasp_map(via_canonical).score == 0

    def via_canonical_solver(n, p, mu, w):
        n = np.asarray(n, float)
        x = socp.solve_socp_canonical(socp.socp_canonical_form(n, p, mu, w))
        return np.einsum("mij,mj->mi", contact_frame(n), x[:-1].reshape(n.shape))

    assert checks.check_grasp_optimization(via_canonical_solver).score == 0
    assert checks.check_precompute(lambda n, p, mu: (lambda w: socp.grasp_optimization_cvxpy(n, p, mu, w))).score == 0


@pytest.mark.guarded
def test_starter_style_answers_score_full_marks_with_the_references_refused():
    for name in CHECKS:
        for label, fn in starter_answers.ANSWERS[name]:
            result = CHECKS[name][0](fn)
            assert result.score == result.total, (label, repr(result))
