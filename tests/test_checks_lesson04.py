"""Exercise checks of lesson 04: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 04
from gradelib import socp
from gradelib.geometry import cross_matrix

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def test_lesson_04_references_score_full_marks():
    for check, ref in [(checks.check_grasp_map, socp.grasp_map), (checks.check_canonical_form, socp.socp_canonical_form),
                       (checks.check_grasp_optimization, socp.grasp_optimization), (checks.check_precompute, socp.precompute_force_closure)]:
        result = check(ref)
        assert result.score == result.total >= 4, repr(result)


def map_f_cross_p(normals, points):
    Phi = socp.grasp_map(normals, points)
    d = np.asarray(points).shape[1]
    Phi[d:] *= -1  # torque rows with the wrong sign
    return Phi


def map_interleaved(normals, points):
    Phi = socp.grasp_map(normals, points)
    d = np.asarray(points).shape[1]
    M = len(points)
    order = np.arange(M * d).reshape(M, d).T.ravel()
    return Phi[:, order]


def map_no_frame(normals, points):
    n, p = np.asarray(normals, float), np.asarray(points, float)
    if n.shape[1] == 2:
        return np.vstack([np.hstack([np.eye(2)] * len(p)), np.concatenate([[-q[1], q[0]] for q in p])])
    return np.vstack([np.hstack([np.eye(3)] * len(p)), np.hstack([cross_matrix(q) for q in p])])


def test_grasp_map_mistakes():
    assert failed_with(checks.check_grasp_map(map_f_cross_p), "planar, one contact", "torque row")
    assert failed_with(checks.check_grasp_map(map_interleaved), "two contacts side by side", "contact by contact")
    assert failed_with(checks.check_grasp_map(map_no_frame), "spatial, one contact", "stack T_i")


def canonical_wrong_sign(*args):
    data = socp.socp_canonical_form(*args)
    return data.h, data.A, data.b, data.c, data.d, data.F, -data.g


def canonical_no_epigraph(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 2
    h = np.zeros_like(data.h)
    h[[i * 3 + 2 for i in range(M)]] = 1.0  # minimise the sum of normal forces instead
    return h, data.A[:M], data.b[:M], data.c[:M], data.d[:M], data.F, data.g


def canonical_friction_only_normal(*args):
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 2
    c = [ci / max(ci.max(), 1e-12) for ci in data.c[:M]] + data.c[M:]  # mu dropped: ||f_t|| <= f_n
    return data.h, data.A, data.b, c, data.d, data.F, data.g


def canonical_no_push(*args):
    """The homework's canonical form (iii): friction and epigraph cones only, no f_n >= 0."""
    data = socp.socp_canonical_form(*args)
    M = len(data.A) // 3
    return data.h, data.A[: 2 * M], data.b[: 2 * M], data.c[: 2 * M], data.d[: 2 * M], data.F, data.g


def test_canonical_form_mistakes():
    assert failed_with(checks.check_canonical_form(canonical_wrong_sign), "equality constraints", "g = -w_ext")
    r = checks.check_canonical_form(canonical_no_epigraph)
    assert failed_with(r, "objective picks s", "h = e_s") and failed_with(r, "sizes for two contacts", "2M = 4 cones")
    assert failed_with(checks.check_canonical_form(canonical_friction_only_normal), "solves the two-finger hold", "friction cones")


def test_canonical_form_without_push_cones_gets_the_f_n_hint():
    r = checks.check_canonical_form(canonical_no_push)
    for label in ("frictionless finger, only a pull balances", "frictionless support under an upward push"):
        assert failed_with(r, label, "f_n >= 0") and failed_with(r, label, "||0|| <= e_n'x")
    assert rows(r)["hidden case 2"][0] == "FAILED"  # the hidden planar support: the homework's form lets it pull
    # everything that does not involve a frictionless contact still passes
    assert r.score == r.total - 3, repr(r)


def optimization_local_frame(n, p, mu, w):
    n = np.asarray(n, float)
    world = socp.grasp_optimization(n, p, mu, w)
    return np.einsum("mji,mj->mi", socp.contact_frame(n), world)  # returns local forces


def optimization_sum_norms(n, p, mu, w):
    import cvxpy as cp

    n, p = np.asarray(n, float), np.asarray(p, float)
    M, d = n.shape
    Phi = socp.grasp_map(n, p)
    f = cp.Variable(M * d)
    cons = [Phi @ f + w == 0] + [cp.norm(f[i * d : i * d + d - 1]) <= mu * f[i * d + d - 1] for i in range(M)]
    cp.Problem(cp.Minimize(cp.sum(f[d - 1 :: d])), cons).solve(solver=cp.CLARABEL)
    return np.einsum("mij,mj->mi", socp.contact_frame(n), f.value.reshape(M, d))


def optimization_sum_normal_forces(n, p, mu, w):
    """Minimises the sum of normal forces (with f_n >= 0 and the typed infeasible answer): not min-max."""
    import cvxpy as cp

    n, p = np.asarray(n, float), np.asarray(p, float)
    M, d = n.shape
    mus = np.broadcast_to(np.asarray(mu, float), (M,))
    f = cp.Variable(M * d)
    cons = [socp.grasp_map(n, p) @ f + w == 0, f[d - 1 :: d] >= 0]
    cons += [cp.norm(f[i * d : i * d + d - 1]) <= mus[i] * f[i * d + d - 1] for i in range(M)]
    problem = cp.Problem(cp.Minimize(cp.sum(f[d - 1 :: d])), cons)
    problem.solve(solver=cp.CLARABEL)
    if problem.status != cp.OPTIMAL:
        raise socp.InfeasibleGraspError("infeasible", problem.status)
    return np.einsum("mij,mj->mi", socp.contact_frame(n), f.value.reshape(M, d))


def optimization_wrong_sign(n, p, mu, w):
    return socp.grasp_optimization(n, p, mu, -np.asarray(w, float))  # solves Phi f = w_ext


def optimization_seed_form(n, p, mu, w, push=False, raise_infeasible=True, epigraph=True):
    """The homework's program (7) in cvxpy (``push=False``: no f_n >= 0); ``push=True`` is a correct answer."""
    import cvxpy as cp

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


def test_grasp_optimization_mistakes():
    assert failed_with(checks.check_grasp_optimization(optimization_wrong_sign), "equilibrium and cones (3-D)", "Phi f + w_ext = 0")
    assert failed_with(checks.check_grasp_optimization(optimization_local_frame), "homework planar case", "world-frame")
    assert failed_with(checks.check_grasp_optimization(optimization_sum_norms), "three fingers, min-max optimum", "max_i ||f_i||")
    assert failed_with(checks.check_grasp_optimization(optimization_sum_normal_forces), "three fingers, min-max optimum", "max_i ||f_i||")


def test_the_sum_hint_is_only_given_where_sums_and_min_max_differ():
    """On the two-finger hold min-max, sum of norms and sum of normal forces coincide (symmetry): the hold case
    passes sum-of-forces answers and must not tell min-max answers with another bug to stop minimising a sum."""
    for sum_mutant in (optimization_sum_norms, optimization_sum_normal_forces):
        r = checks.check_grasp_optimization(sum_mutant)
        assert rows(r)["two-finger hold optimum"][0] == "passed"
        assert failed_with(r, "three fingers, min-max optimum", "not a sum of norms or normal forces")
        assert rows(r)["equilibrium and cones (3-D)"][0] == "passed"  # so the conditional hint applies
    for min_max_mutant in (optimization_wrong_sign, optimization_local_frame):  # they minimise the max, with another bug
        r = checks.check_grasp_optimization(min_max_mutant)
        status, message = rows(r)["two-finger hold optimum"]
        assert status == "FAILED" and "sum" not in message and "balance the weight" in message
        # where the three-finger case fails too, its hint is conditional on the admissibility case, which failed
        assert rows(r)["three fingers, min-max optimum"][0] == "passed" or (
            rows(r)["three fingers, min-max optimum"][1].startswith("if 'equilibrium and cones (3-D)' passed")
            and rows(r)["equilibrium and cones (3-D)"][0] != "passed")


def test_grasp_optimization_without_f_n_geq_0_gets_the_hint():
    r = checks.check_grasp_optimization(optimization_seed_form)
    for label in ("frictionless finger, only a pull balances", "frictionless support under an upward push"):
        assert failed_with(r, label, "f_n >= 0")
    assert rows(r)["hidden case 2"][0] == "FAILED"  # the ring with a frictionless finger on top
    assert r.score == r.total - 3, repr(r)
    # with f_n >= 0 but no typed answer for the infeasible case: an error with the hint to raise InfeasibleGraspError
    r = checks.check_grasp_optimization(lambda *a: optimization_seed_form(*a, push=True, raise_infeasible=False))
    assert failed_with(r, "frictionless finger, only a pull balances", "raise InfeasibleGraspError")
    assert r.score == r.total - 1, repr(r)


def test_grasp_optimization_accepts_valid_alternatives():
    alternatives = [
        lambda *a: optimization_seed_form(*a, push=True),  # f_n >= 0 as the cone ||0|| <= f_n
        lambda *a: optimization_seed_form(*a, push=True, epigraph=False),  # cp.max of the norms, no epigraph variable
        socp.grasp_optimization_cvxpy,
    ]
    for fn in alternatives:
        result = checks.check_grasp_optimization(fn)
        assert result.score == result.total, repr(result)


def precompute_positive_only(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)

    def f(w):
        w = np.asarray(w, float)
        return fc(np.maximum(w, 0.0))  # ignores the negative parts

    return f


def precompute_abs(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)
    plus = fc.solutions[0::2]

    def f(w):
        return np.einsum("j,jmd->md", np.abs(np.asarray(w, float)), plus)  # |w_j| f_j^+ for every sign

    return f


def precompute_signed(n, p, mu):
    fc = socp.precompute_force_closure(n, p, mu)
    plus = fc.solutions[0::2]
    return lambda w: np.einsum("j,jmd->md", np.asarray(w, float), plus)  # w_j f_j^+ with signed w_j


def precompute_resolve_each(n, p, mu):
    return lambda w: socp.grasp_optimization(n, p, mu, w) * 1.0 + 0.0


def precompute_seed_form(n, p, mu):
    """The heuristic right, on unit-wrench solutions of the homework's program (7): no f_n >= 0."""
    units = socp.unit_wrenches(np.shape(n)[1])
    sols = np.array([optimization_seed_form(n, p, mu, u) for u in units])

    def f(w):
        w = np.asarray(w, float)
        return np.einsum("j,jmd->md", np.maximum(w, 0.0), sols[0::2]) + np.einsum("j,jmd->md", np.maximum(-w, 0.0), sols[1::2])

    return f


def test_precompute_mistakes():
    assert failed_with(checks.check_precompute(precompute_positive_only), "negative components", "(x)- = max(0, -x)")
    assert failed_with(checks.check_precompute(precompute_abs), "balances random wrenches", "positive and negative parts")
    assert failed_with(checks.check_precompute(precompute_signed), "negative components", "(x)- = max(0, -x)")
    # solving the SOCP every time is optimal, not the heuristic: it passes the bound and balance cases
    assert checks.check_precompute(precompute_resolve_each).score >= 3


def test_precompute_on_solutions_without_f_n_geq_0_gets_the_hint():
    r = checks.check_precompute(precompute_seed_form)
    assert failed_with(r, "a frictionless finger on top", "f_n >= 0")
    assert r.score == r.total - 1, repr(r)  # on the ring (mu = 0.6 everywhere) the homework's form is right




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

    for fn in (s_first, negated_equality, push_as_zero_row, push_only_where_frictionless):
        result = checks.check_canonical_form(fn)
        assert result.score == result.total, repr(result)
