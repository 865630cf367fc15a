"""Exercise checks of lesson 04: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 04
from gradelib import socp
from gradelib.geometry import cross_matrix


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


def test_canonical_form_mistakes():
    assert failed_with(checks.check_canonical_form(canonical_wrong_sign), "equality constraints", "g = -w_ext")
    r = checks.check_canonical_form(canonical_no_epigraph)
    assert failed_with(r, "objective picks s", "h = e_s") and failed_with(r, "sizes for two contacts", "2M = 4 cones")
    assert failed_with(checks.check_canonical_form(canonical_friction_only_normal), "solves the two-finger hold", "friction cones")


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


def optimization_wrong_sign(n, p, mu, w):
    return socp.grasp_optimization(n, p, mu, -np.asarray(w, float))  # solves Phi f = w_ext


def test_grasp_optimization_mistakes():
    assert failed_with(checks.check_grasp_optimization(optimization_wrong_sign), "equilibrium and cones (3-D)", "Phi f + w_ext = 0")
    assert failed_with(checks.check_grasp_optimization(optimization_local_frame), "homework planar case", "world-frame")
    assert failed_with(checks.check_grasp_optimization(optimization_sum_norms), "three fingers, min-max optimum", "max_i ||f_i||")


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


def test_precompute_mistakes():
    assert failed_with(checks.check_precompute(precompute_positive_only), "negative components", "(x)- = max(0, -x)")
    assert failed_with(checks.check_precompute(precompute_abs), "balances random wrenches", "positive and negative parts")
    assert failed_with(checks.check_precompute(precompute_signed), "negative components", "(x)- = max(0, -x)")
    # solving the SOCP every time is optimal, not the heuristic: it passes the bound and balance cases
    assert checks.check_precompute(precompute_resolve_each).score >= 3




def test_canonical_form_accepts_valid_alternatives():
    def s_first(*args):  # x = [s; f]
        d = socp.socp_canonical_form(*args)
        perm = np.r_[len(d.h) - 1, np.arange(len(d.h) - 1)]
        return d.h[perm], [A[:, perm] for A in d.A], d.b, [c[perm] for c in d.c], d.d, d.F[:, perm], d.g

    def negated_equality(*args):  # -F x = -g
        d = socp.socp_canonical_form(*args)
        return d.h, d.A, d.b, d.c, d.d, -d.F, -d.g

    for fn in (s_first, negated_equality):
        result = checks.check_canonical_form(fn)
        assert result.score == result.total, repr(result)
