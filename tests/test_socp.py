"""gradelib.socp against closed forms, cvxpy, an LP for frictionless grasps, and the constraints themselves."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from gradelib.closure import is_in_force_closure
from gradelib.geometry import contact_frame, wrench
from gradelib.socp import (
    InfeasibleGraspError,
    grasp_map,
    grasp_optimization,
    grasp_optimization_cvxpy,
    heuristic_worst_ratio,
    is_admissible,
    precompute_force_closure,
    socp_canonical_form,
    solve_socp_canonical,
    unit_wrenches,
)


def closure_grasp(rng, M, d, mu):
    while True:
        p = rng.normal(size=(M, d))
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        n = -p + 0.3 * rng.normal(size=(M, d))
        if is_in_force_closure(n, p, mu):
            return n, p


def assert_admissible(forces, normals, points, mus, w, tol=1e-6):
    """Equilibrium, friction cones and pushing (f . n >= 0) of world-frame forces, checked without gradelib.socp."""
    total = wrench(forces, points).sum(axis=0) + w
    assert np.abs(total).max() <= tol * (1 + np.abs(w).max()), f"equilibrium residual {total}"
    n_hat = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    fn = np.sum(forces * n_hat, axis=1)
    ft = np.linalg.norm(forces - fn[:, None] * n_hat, axis=1)
    slack = tol * (1 + np.abs(forces).max())
    assert np.all(ft <= np.broadcast_to(mus, fn.shape) * fn + slack)
    assert np.all(fn >= -slack), f"a contact pulls: f . n = {fn}"


def seed_form_cvxpy(normals, points, mus, w):
    """The homework's program (7) as written: cones ||f_t|| <= mu f_n, no f_n >= 0. Returns world forces or None."""
    import cvxpy as cp

    normals, points = np.asarray(normals, float), np.asarray(points, float)
    M, d = normals.shape
    mus = np.broadcast_to(np.asarray(mus, float), (M,))
    Phi = grasp_map(normals, points)
    f, s = cp.Variable(M * d), cp.Variable()
    cons = [Phi @ f + w == 0]
    for i in range(M):
        fi = f[i * d : (i + 1) * d]
        cons += [cp.norm(fi[: d - 1]) <= mus[i] * fi[d - 1], cp.norm(fi) <= s]
    problem = cp.Problem(cp.Minimize(s), cons)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None
    return np.einsum("mij,mj->mi", contact_frame(normals), f.value.reshape(M, d))


def frictionless_lp(normals, points, w, push=True):
    """Independent LP (HiGHS) for frictionless contacts: f_i = lambda_i n_i, min max lambda_i s.t. balance.

    The wrench columns are written out here (not from gradelib): ``(n, p x n)``. Returns the
    optimal largest force, or None when infeasible. ``push=False`` lets lambda take either sign.
    """
    n = np.asarray(normals, float)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    p = np.asarray(points, float)
    torque = (p[:, 0] * n[:, 1] - p[:, 1] * n[:, 0])[:, None] if n.shape[1] == 2 else np.cross(p, n)
    G = np.hstack([n, torque]).T  # (3 or 6, M)
    M = len(n)
    if push:  # variables (lambda, t): min t, lambda_i <= t, lambda >= 0
        A_ub = np.hstack([np.eye(M), -np.ones((M, 1))])
        bounds = [(0, None)] * M + [(0, None)]
    else:  # |lambda_i| <= t
        A_ub = np.vstack([np.hstack([np.eye(M), -np.ones((M, 1))]), np.hstack([-np.eye(M), -np.ones((M, 1))])])
        bounds = [(None, None)] * M + [(0, None)]
    res = linprog(np.r_[np.zeros(M), 1.0], A_ub=A_ub, b_ub=np.zeros(len(A_ub)), A_eq=np.hstack([G, np.zeros((len(G), 1))]),
                  b_eq=-np.asarray(w, float), bounds=bounds, method="highs")
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    return float(res.x[-1])


def solve_three_ways(n, p, mus, w):
    """Largest force and forces from the fast path, cvxpy and the canonical data, or None for each infeasible one."""
    out = []
    for solve in (lambda: grasp_optimization(n, p, mus, w), lambda: grasp_optimization_cvxpy(n, p, mus, w)):
        try:
            out.append(solve())
        except InfeasibleGraspError:
            out.append(None)
    try:
        x = solve_socp_canonical(socp_canonical_form(n, p, mus, w))
        M, d = np.shape(n)
        out.append(np.einsum("mij,mj->mi", contact_frame(n), x[: M * d].reshape(M, d)))
    except InfeasibleGraspError:
        out.append(None)
    return out


# ------------------------------------------------------------------ grasp map
def test_grasp_map_equals_sum_of_wrenches():
    rng = np.random.default_rng(0)
    for d in (2, 3):
        n, p = rng.normal(size=(2, 4, d))
        f = rng.normal(size=4 * d)
        T = contact_frame(n)
        world = np.einsum("mij,mj->mi", T, f.reshape(4, d))
        np.testing.assert_allclose(grasp_map(n, p) @ f, wrench(world, p).sum(axis=0), atol=1e-12)
    assert grasp_map(rng.normal(size=(3, 3)), rng.normal(size=(3, 3))).shape == (6, 9)
    assert grasp_map(rng.normal(size=(3, 2)), rng.normal(size=(3, 2))).shape == (3, 6)


def test_canonical_form_shapes_and_meaning():
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    data = socp_canonical_form(n, p, [0.5, 0.8], np.arange(6.0))
    assert data.h.shape == (7,) and data.h[-1] == 1 and data.h[:-1].sum() == 0
    assert len(data.A) == 6 and data.F.shape == (6, 7)  # 2 friction, 2 epigraph, 2 push cones
    assert data.num_contacts == 2 and data.dim == 3
    np.testing.assert_array_equal(data.g, -np.arange(6.0))
    # at x = [f; s] the cones read ||f_t|| <= mu f_n, ||f|| <= s and ||0|| <= f_n
    x = np.array([0.3, 0.4, 1.0, 0.0, 0.0, 2.0, 1.5])
    lhs = [np.linalg.norm(A @ x + b) for A, b in zip(data.A, data.b)]
    rhs = [c @ x + d for c, d in zip(data.c, data.d)]
    np.testing.assert_allclose(lhs, [0.5, 0.0, np.linalg.norm([0.3, 0.4, 1.0]), 2.0, 0.0, 0.0])
    np.testing.assert_allclose(rhs, [0.5, 1.6, 1.5, 1.5, 1.0, 2.0])
    planar = socp_canonical_form([[0.0, 1.0]] * 3, [[0.0, 0.0]] * 3, 0.0, np.zeros(3))
    assert len(planar.A) == 9 and planar.num_contacts == 3 and planar.dim == 2
    assert [A.shape for A in planar.A[6:]] == [(0, 7)] * 3  # push cones: empty A, c picks f_n
    assert [int(np.flatnonzero(c)[0]) for c in planar.c[6:]] == [1, 3, 5]


# ------------------------------------------------------------------ closed forms
@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 3.0])
@pytest.mark.parametrize("d", [2, 3])
def test_two_finger_hold_closed_form(mu, d):
    W, r = 4.0, 0.05
    n = np.zeros((2, d)); n[0, 0], n[1, 0] = 1.0, -1.0
    p = np.zeros((2, d)); p[0, 0], p[1, 0] = -r, r
    w = np.zeros(3 if d == 2 else 6); w[d - 1] = -W  # weight along -y (planar) or -z (spatial)
    f = grasp_optimization(n, p, mu, w)
    expected = W / 2 * np.sqrt(1 + 1 / mu**2)
    np.testing.assert_allclose(np.linalg.norm(f, axis=1).max(), expected, rtol=1e-6)
    assert_admissible(f, n, p, mu, w)


def test_homework_planar_case():
    f = grasp_optimization([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 1.0, [0.0, -1.0, 0.0])
    np.testing.assert_allclose(f, [[0.5, 0.5], [-0.5, 0.5]], atol=1e-6)


def test_three_contact_ring_closed_form():
    """Three fingers 120 degrees apart on a horizontal ring hold weight W: (W/3) sqrt(1 + 1/mu^2)."""
    a = 2 * np.pi * np.arange(3) / 3
    p = np.stack([np.cos(a), np.sin(a), 0 * a], axis=1) * 0.04
    W, mu = 3.0, 0.6
    f = grasp_optimization(-p, p, mu, [0, 0, -W, 0, 0, 0])
    np.testing.assert_allclose(np.linalg.norm(f, axis=1), W / 3 * np.sqrt(1 + 1 / mu**2), rtol=1e-5)


def test_off_axis_centre_of_mass_is_infeasible_for_point_contacts():
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.05, 0, 0], [0.05, 0, 0]])
    m_g = np.array([0, 0, -9.81 * 0.5])
    c = np.array([0.0, 0.02, 0.0])  # centre of mass off the grasp axis: torque about the axis
    with pytest.raises(InfeasibleGraspError) as err:
        grasp_optimization(n, p, 1.0, np.r_[m_g, np.cross(c, m_g)])
    assert "Infeasible" in err.value.status


# ------------------------------------------------------------------ second method
def test_fast_path_equals_cvxpy_and_canonical_on_random_grasps():
    rng = np.random.default_rng(1)
    for M, d in [(2, 2), (3, 2), (3, 3), (4, 3)]:
        mu = 0.8
        n, p = closure_grasp(rng, M, d, mu)
        for _ in range(5):
            w = rng.normal(size=3 if d == 2 else 6)
            fast = grasp_optimization(n, p, mu, w)
            ref = grasp_optimization_cvxpy(n, p, mu, w)
            x = solve_socp_canonical(socp_canonical_form(n, p, mu, w))
            best = np.linalg.norm(ref, axis=1).max()
            np.testing.assert_allclose(np.linalg.norm(fast, axis=1).max(), best, rtol=1e-5)
            np.testing.assert_allclose(x[-1], best, rtol=1e-5)
            assert_admissible(fast, n, p, mu, w)


def test_solver_cache_handles_changing_grasps_of_one_shape():
    rng = np.random.default_rng(2)
    grasps = [closure_grasp(rng, 3, 3, 0.7) for _ in range(4)]
    w = rng.normal(size=6)
    for n, p in grasps + grasps[::-1]:  # alternate grasps of the same shape, then repeat one
        for mu in (0.7, 1.2, [0.7, 0.0, 1.2]):  # a frictionless contact changes the values, not the pattern
            try:
                fresh = solve_socp_canonical(socp_canonical_form(n, p, mu, w))
            except InfeasibleGraspError:
                with pytest.raises(InfeasibleGraspError):
                    grasp_optimization(n, p, mu, w)
                continue
            fast = grasp_optimization(n, p, mu, w)
            np.testing.assert_allclose(np.linalg.norm(fast, axis=1).max(), fresh[-1], rtol=1e-6)
            assert_admissible(fast, n, p, mu, w)


def test_frictionless_contacts_are_handled():
    n = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    p = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0]])
    f = grasp_optimization(n, p, 0.0, [0.0, -1.0, 0.0])
    # the support carries the 1 N; the side fingers may squeeze (equal and opposite, at most 1 N: not unique)
    np.testing.assert_allclose(f[2], [0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(f[0], -f[1], atol=1e-6)
    assert -1e-7 <= f[0, 0] <= 1 + 1e-6 and abs(f[0, 1]) <= 1e-6
    assert_admissible(f, n, p, 0.0, np.array([0.0, -1.0, 0.0]))
    with pytest.raises(InfeasibleGraspError):
        grasp_optimization(n[:2], p[:2], 0.0, [0.0, -1.0, 0.0])


# ------------------------------------------------------------------ frictionless contacts push (issue 13)
def test_one_frictionless_finger_cannot_pull():
    """Normal (1, 0) at (-1, 0), w_ext = (1, 0, 0): only the pull f = (-1, 0) balances it."""
    n, p, w = np.array([[1.0, 0.0]]), np.array([[-1.0, 0.0]]), np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(seed_form_cvxpy(n, p, 0.0, w), [[-1.0, 0.0]], atol=1e-7)  # the homework's (7) pulls
    assert frictionless_lp(n, p, w) is None and frictionless_lp(n, p, w, push=False) == pytest.approx(1.0)
    assert solve_three_ways(n, p, 0.0, w) == [None, None, None]
    with pytest.raises(InfeasibleGraspError) as err:
        grasp_optimization(n, p, 0.0, w)
    assert "Infeasible" in err.value.status
    assert not is_admissible([[-1.0, 0.0]], n, p, 0.0, w)  # the pull is rejected...
    assert not is_admissible([[-1e-7, 0.0]], n, p, 0.0, [1e-7, 0.0, 0.0])  # ...at any scale (the test is relative)...
    # ...but a squeeze (1 N) beside a frictionless support that pulls by 1e-8 N is within tolerance
    n3, p3 = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]), np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0]])
    assert is_admissible([[1.0, 0.0], [-1.0, 0.0], [0.0, -1e-8]], n3, p3, 0.0, [0.0, 1e-8, 0.0])
    assert not is_admissible([[1.0, 0.0], [-1.0, 0.0], [0.0, -1e-4]], n3, p3, 0.0, [0.0, 1e-4, 0.0])
    # the opposite push is resisted by pushing with 1 N
    np.testing.assert_allclose(grasp_optimization(n, p, 0.0, -w), [[1.0, 0.0]], atol=1e-7)
    np.testing.assert_allclose(grasp_optimization(n, p, 0.0, -w), grasp_optimization_cvxpy(n, p, 0.0, -w), atol=1e-7)


def support_grasp(support_point=(0.0, 0.0, -0.05)):
    """Two fingers on the x axis (mu = 0.5) and a frictionless support under the object (normal +z)."""
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    p = np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.0], list(support_point)])
    return n, p, np.array([0.5, 0.5, 0.0])


def test_frictionless_support_under_an_upward_push_does_not_pull():
    """Upward push of 1 N. Closed forms: pushing, the support rests (0 N) and each finger carries 1/2 by friction,
    largest force (1/2) sqrt(1 + 1/mu^2) = sqrt(5)/2; the homework's form lets the support pull t, the fingers
    carry (1 - t)/2 each, and max(t, (1 - t) sqrt(5)/2) is least at t = (sqrt(5)/2) / (1 + sqrt(5)/2) = 0.528."""
    n, p, mus = support_grasp()
    w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    r = np.sqrt(5) / 2
    seed = seed_form_cvxpy(n, p, mus, w)
    assert seed[2] @ n[2] == pytest.approx(-r / (1 + r), rel=1e-5)  # the support pulls 0.528 N
    fast, cvx, canon = solve_three_ways(n, p, mus, w)
    for f in (fast, cvx, canon):
        assert np.linalg.norm(f, axis=1).max() == pytest.approx(r, rel=1e-6)
        assert abs(f[2] @ n[2]) <= 1e-6  # the support neither pulls nor (at the optimum) pushes
        assert_admissible(f, n, p, mus, w)
    assert not is_admissible(seed, n, p, mus, w)


def test_only_pulling_would_balance_is_infeasible():
    # a box on three frictionless supports under it, pushed upwards: the supports would have to pull
    n = np.array([[0.0, 0.0, 1.0]] * 3)
    p = np.array([[0.1, 0.0, -0.05], [-0.05, 0.08, -0.05], [-0.05, -0.08, -0.05]])
    up = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    assert seed_form_cvxpy(n, p, 0.0, up) is not None and frictionless_lp(n, p, up) is None
    assert solve_three_ways(n, p, 0.0, up) == [None, None, None]
    f = grasp_optimization(n, p, 0.0, -up)  # pushed down: the supports push, as the LP says
    assert np.linalg.norm(f, axis=1).max() == pytest.approx(frictionless_lp(n, p, -up), rel=1e-6)
    assert_admissible(f, n, p, 0.0, -up)
    # with friction at the fingers: the support off the axis can make only +tau_x by pushing
    n, p, mus = support_grasp((0.0, 0.03, -0.05))
    for tau in (0.01, -0.01):
        w = np.array([0.0, 0.0, 0.0, tau, 0.0, 0.0])
        seed = seed_form_cvxpy(n, p, mus, w)
        assert seed is not None and seed[2] @ n[2] == pytest.approx(-tau / 0.03, rel=1e-5)  # support force from tau_x
        results = solve_three_ways(n, p, mus, w)
        if tau > 0:  # needs the support to pull
            assert results == [None, None, None]
        else:
            for f in results:
                assert f[2] @ n[2] == pytest.approx(-tau / 0.03, rel=1e-5)
                assert_admissible(f, n, p, mus, w)


def random_contacts(rng, M, d, frictionless_share=0.5):
    p = rng.normal(size=(M, d))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    n = -p + 0.5 * rng.normal(size=(M, d))
    mus = np.where(rng.random(M) < frictionless_share, 0.0, rng.uniform(0.2, 1.2, M))
    return n, p, mus


@pytest.mark.parametrize("d", [2, 3])
def test_random_grasps_with_frictionless_contacts_push_and_three_solvers_agree(d):
    """Property over 100 seeds per dimension: fast path, cvxpy and canonical data agree on feasibility and on the
    optimum, every returned force pushes (f . n >= 0) and is admissible; the homework's form is a relaxation."""
    feasible = infeasible = pulled = 0
    for seed in range(100):
        rng = np.random.default_rng(1000 * d + seed)
        M = int(rng.integers(2, 6 if d == 2 else 7))
        n, p, mus = random_contacts(rng, M, d)
        w = rng.normal(size=3 if d == 2 else 6)
        if seed % 2:  # minus the wrench of pushing forces inside the cones: resistible by construction
            fn = rng.uniform(0.1, 1.0, M)
            ft = mus * fn * rng.uniform(-1, 1, size=(d - 1, M)) / np.sqrt(d - 1)
            local = np.vstack([ft, fn]).T
            w = -wrench(np.einsum("mij,mj->mi", contact_frame(n), local), p).sum(axis=0)
        results = solve_three_ways(n, p, mus, w)
        seed_f = seed_form_cvxpy(n, p, mus, w)
        if results[0] is None:
            assert results == [None, None, None], f"seed {seed}: solvers disagree on feasibility"
            infeasible += 1
            if seed_f is not None:
                pulled += 1
            continue
        feasible += 1
        best = [np.linalg.norm(f, axis=1).max() for f in results]
        np.testing.assert_allclose(best, best[1], rtol=1e-5, atol=1e-8)
        n_hat = n / np.linalg.norm(n, axis=1, keepdims=True)
        for f in results:
            assert np.all(np.sum(f * n_hat, axis=1) >= -1e-7 * (1 + np.abs(w).max())), f"seed {seed}: a contact pulls"
            assert_admissible(f, n, p, mus, w)
            assert is_admissible(f, n, p, mus, w, tol=1e-6 * (1 + np.abs(f).max()))
        assert seed_f is not None and np.linalg.norm(seed_f, axis=1).max() <= best[1] * (1 + 1e-5)
        if np.min(np.sum(seed_f * n_hat, axis=1)) < -1e-4:
            pulled += 1
    # the property is exercised on both sides, and on cases where the homework's form pulls
    print("feasible, infeasible, homework form pulls:", feasible, infeasible, pulled)
    assert feasible >= 20 and infeasible >= 20 and pulled >= 10, (feasible, infeasible, pulled)


@pytest.mark.parametrize("d", [2, 3])
def test_frictionless_grasps_match_an_independent_lp(d):
    """All contacts frictionless: the SOCP is the LP min max lambda_i, lambda >= 0 (HiGHS, wrench columns by hand)."""
    agree = only_pull = 0
    for seed in range(80):
        rng = np.random.default_rng(5000 + 100 * d + seed)
        M = int(rng.integers(3, 6) if d == 2 else rng.integers(4, 10))
        n, p, _ = random_contacts(rng, M, d)
        w = rng.normal(size=3 if d == 2 else 6)
        if seed % 2:  # minus the wrench of pushing frictionless forces: resistible by construction
            n_hat = n / np.linalg.norm(n, axis=1, keepdims=True)
            w = -wrench(rng.uniform(0.1, 1.0, M)[:, None] * n_hat, p).sum(axis=0)
        lp = frictionless_lp(n, p, w)
        results = solve_three_ways(n, p, 0.0, w)
        if lp is None:
            assert results == [None, None, None], f"seed {seed}: the LP is infeasible, the SOCP is not"
            only_pull += frictionless_lp(n, p, w, push=False) is not None
        else:
            for f in results:
                assert np.linalg.norm(f, axis=1).max() == pytest.approx(lp, rel=1e-5, abs=1e-8)
                assert_admissible(f, n, p, 0.0, w)
            agree += 1
    print("LP agrees, only pulling would balance:", agree, only_pull)
    assert agree >= 40 and only_pull >= 10, (agree, only_pull)


# ------------------------------------------------------------------ precompute
def test_precomputed_heuristic_is_admissible_and_never_better_than_optimum():
    rng = np.random.default_rng(3)
    n, p = closure_grasp(rng, 3, 3, 0.8)
    force_closure = precompute_force_closure(n, p, 0.8)
    assert force_closure.unresisted == ()
    for _ in range(20):
        w = rng.normal(size=6)
        heuristic = force_closure(w)
        assert_admissible(heuristic, n, p, 0.8, w)
        optimum = np.linalg.norm(grasp_optimization(n, p, 0.8, w), axis=1).max()
        assert np.linalg.norm(heuristic, axis=1).max() >= optimum * (1 - 1e-6)
    # linear in positive scaling, additive over components of one sign
    np.testing.assert_allclose(force_closure(2.5 * w), 2.5 * force_closure(w), rtol=1e-12)


def test_precompute_with_frictionless_contacts_pushes_and_records_pull_only_unit_wrenches():
    # frictionless grasps: a unit wrench is unresisted exactly when the independent LP is infeasible
    for seed in range(6):
        rng = np.random.default_rng(7000 + seed)
        n, p, _ = random_contacts(rng, 7, 3)
        fc = precompute_force_closure(n, p, 0.0)
        lp_unresisted = tuple(j for j, u in enumerate(unit_wrenches(3)) if frictionless_lp(n, p, u) is None)
        assert fc.unresisted == lp_unresisted
        for j, u in enumerate(unit_wrenches(3)):
            if j not in fc.unresisted:
                assert np.linalg.norm(fc.solutions[j], axis=1).max() == pytest.approx(frictionless_lp(n, p, u), rel=1e-5, abs=1e-8)
    # a mixed grasp: the support can only push, so +e4 (tau_x > 0 to balance) is unresisted, -e4 is not
    n, p, mus = support_grasp((0.0, 0.03, -0.05))
    fc = precompute_force_closure(n, p, mus)
    assert 6 in fc.unresisted and 7 not in fc.unresisted
    w = np.array([0.0, 0.0, -1.0, -0.01, 0.0, 0.0])
    f = fc(w)
    assert_admissible(f, n, p, mus, w)
    assert f[2] @ n[2] == pytest.approx(1 / 3, rel=1e-5)  # the support pushes
    # a force-closure grasp with a frictionless contact: every query pushes at every contact
    a = 2 * np.pi * np.arange(3) / 3
    ring = 0.04 * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    n4, p4, mu4 = np.vstack([-ring, [0, 0, -1.0]]), np.vstack([ring, [0, 0, 0.04]]), np.array([0.6, 0.6, 0.6, 0.0])
    fc = precompute_force_closure(n4, p4, mu4)
    assert fc.unresisted == ()
    rng = np.random.default_rng(8)
    for w in rng.normal(size=(30, 6)) * [1, 1, 1, 0.04, 0.04, 0.04]:
        assert_admissible(fc(w), n4, p4, mu4, w)


def test_precompute_records_unresisted_unit_wrenches():
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.05, 0, 0], [0.05, 0, 0]])
    force_closure = precompute_force_closure(n, p, 1.0)
    # torque about the grasp axis (index 3 -> +e4, -e4) can not be produced
    assert set(force_closure.unresisted) == {6, 7}
    f = force_closure([0, 0, -1.0, 0, 0.01, 0])  # needs only resisted unit wrenches
    assert_admissible(f, n, p, 1.0, np.array([0, 0, -1.0, 0, 0.01, 0]))
    with pytest.raises(InfeasibleGraspError, match=r"\+e4"):
        force_closure([0, 0, 0, 0.1, 0, 0])


def test_unit_wrenches():
    U = unit_wrenches(3)
    assert U.shape == (12, 6)
    np.testing.assert_array_equal(U[0], [1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(U[1], [-1, 0, 0, 0, 0, 0])
    assert unit_wrenches(2).shape == (6, 3)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "args, match",
    [
        (([[1, 0]], [[0, 0]], 0.5, [0, 0, 0, 0, 0, 0]), "wrench_ext must have shape \\(3,\\)"),
        (([[1, 0]], [[0, 0], [1, 0]], 0.5, [0, 0, 0]), "points must have the shape"),
        (([[0, 0]], [[0, 0]], 0.5, [0, 0, 0]), "grasp_normals must not contain zero"),
        (([[1, 0]], [[0, 0]], -0.5, [0, 0, 0]), "friction_coeffs must be non-negative"),
        (([[1, 0]], [[0, 0]], 0.5, [0, np.nan, 0]), "wrench_ext must be finite"),
    ],
)
def test_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        grasp_optimization(*args)
    with pytest.raises(ValueError, match=match):
        socp_canonical_form(*args)


def test_is_admissible_agrees_with_the_independent_check():
    rng = np.random.default_rng(4)
    n, p = closure_grasp(rng, 3, 3, 0.8)
    w = rng.normal(size=6)
    f = grasp_optimization(n, p, 0.8, w)
    from gradelib.socp import is_admissible

    assert is_admissible(f, n, p, 0.8, w)
    assert not is_admissible(f, n, p, 0.8, -w)  # wrong wrench: equilibrium fails
    assert not is_admissible(f, n, p, 0.1, w) or np.all(np.linalg.norm(f, axis=1) == 0)  # cones too narrow
    # a frictionless pull: inside the degenerate cone ||f_t|| <= 0 f_n, balancing, but f . n < 0
    n2, p2 = np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-1.0, 0.0], [1.0, 0.0]])
    pull = np.array([[-1.0, 0.0], [1.0, 0.0]])  # both fingers pull outwards: balanced, zero torque
    assert np.abs(wrench(pull, p2).sum(axis=0)).max() == 0
    assert not is_admissible(pull, n2, p2, 0.0, np.zeros(3))
    assert is_admissible(-pull, n2, p2, 0.0, np.zeros(3))  # the same squeeze pushing is fine


def test_precomputed_heuristic_is_exact_on_the_axes_and_below_the_weighted_l1_bound():
    """Lesson 04's statement: exact for w = a e_j (positive homogeneity of the optimum), never below the optimum,
    and at most L(w) = sum_j (w_j)+ m_j^+ + (w_j)- m_j^- (triangle inequality), m_j^+- the optimal largest forces."""
    rng = np.random.default_rng(11)
    for d in (2, 3):
        n, p = closure_grasp(rng, 4, d, 0.7)
        fc = precompute_force_closure(n, p, 0.7)
        m = np.linalg.norm(fc.solutions, axis=2).max(axis=1)
        for u, m_u in zip(unit_wrenches(d), m):
            for a in (0.2, 3.0):
                opt = np.linalg.norm(grasp_optimization(n, p, 0.7, a * u), axis=1).max()
                assert np.linalg.norm(fc(a * u), axis=1).max() == pytest.approx(opt, rel=1e-6) == pytest.approx(a * m_u, rel=1e-6)
        strictly_between = 0
        for w in rng.normal(size=(40, 3 if d == 2 else 6)):
            h = np.linalg.norm(fc(w), axis=1).max()
            opt = np.linalg.norm(grasp_optimization(n, p, 0.7, w), axis=1).max()
            bound = np.maximum(w, 0) @ m[0::2] + np.maximum(-w, 0) @ m[1::2]
            assert opt * (1 - 1e-6) <= h <= bound * (1 + 1e-9)
            strictly_between += h > opt * 1.01
        assert strictly_between >= 20  # off the axes it is in general above the optimum


def _heuristic_ratio(n, p, mu):
    fc = precompute_force_closure(n, p, mu)
    return lambda u: np.linalg.norm(fc(u), axis=1).max() / np.linalg.norm(grasp_optimization(n, p, mu, u), axis=1).max()


@pytest.mark.parametrize("case", ["planar", "planar, one frictionless", "ring"])
def test_heuristic_worst_ratio_brackets_an_independent_search(case):
    """heuristic_worst_ratio (lesson 04, section 7) against scipy's Nelder-Mead over wrench directions and random
    samples: no search exceeds the bound, Nelder-Mead from the 3 largest of 1,000 samples reaches the attained ratio
    (to 1e-4), and the attained ratio is the ratio at its direction with cvxpy's optimum."""
    from scipy.optimize import minimize

    from gradelib.checks import ring_grasp

    a = np.deg2rad([90, 200, 340])
    P = np.stack([np.cos(a), np.sin(a)], axis=1)
    N = -P + np.array([[0.1, 0.0], [0.0, 0.2], [0.1, -0.1]])
    n, p, mu = {"planar": (N, P, 0.5), "planar, one frictionless": (N, P, [0.3, 0.8, 0.0]), "ring": (*ring_grasp(), 0.6)}[case]
    worst = heuristic_worst_ratio(n, p, mu)
    ratio = _heuristic_ratio(n, p, mu)
    U = np.random.default_rng(0).normal(size=(1000, 3 if n.shape[1] == 2 else 6))
    if n.shape[1] == 3:
        U *= [1, 1, 1, 0.04, 0.04, 0.04]  # the ring's torques in N m (4 cm)
    sampled = np.array([ratio(u) for u in U])
    searched = max(-minimize(lambda u: -ratio(u), U[k], method="Nelder-Mead", options={"maxiter": 400}).fun
                   for k in np.argsort(sampled)[-3:])
    assert 1.0 <= sampled.max() <= worst.attained * (1 + 1e-9)
    assert worst.attained == pytest.approx(searched, abs=1e-4)
    assert searched <= worst.bound * (1 + 1e-9) and worst.attained <= worst.bound
    fc = precompute_force_closure(n, p, mu)
    cvxpy_opt = np.linalg.norm(grasp_optimization_cvxpy(n, p, mu, worst.direction), axis=1).max()
    assert np.linalg.norm(fc(worst.direction), axis=1).max() / cvxpy_opt == pytest.approx(worst.attained, rel=1e-4)
    assert np.linalg.norm(worst.direction) == pytest.approx(1.0)


def test_heuristic_worst_ratio_refuses_a_grasp_that_cannot_resist_every_unit_wrench():
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    p = np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.0]])
    with pytest.raises(InfeasibleGraspError, match="every unit wrench"):
        heuristic_worst_ratio(n, p, 0.5)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([2, 3]), M=st.integers(1, 6),
       frictionless_share=st.sampled_from([0.0, 0.5, 1.0]), resistible=st.booleans())
def test_property_returned_forces_always_push(seed, d, M, frictionless_share, resistible):
    """Any grasp, any wrench: grasp_optimization either raises InfeasibleGraspError or returns admissible forces
    with f . n >= 0 at every contact; a resistible wrench (minus the wrench of pushing forces in the cones) is solved."""
    rng = np.random.default_rng(seed)
    n, p, mus = random_contacts(rng, M, d, frictionless_share)
    if resistible:
        local = np.hstack([rng.uniform(-1, 1, size=(M, d - 1)) * (mus / np.sqrt(d - 1))[:, None] * 0.9, np.ones((M, 1))])
        local *= rng.uniform(0.1, 1.0, size=(M, 1))
        w = -wrench(np.einsum("mij,mj->mi", contact_frame(n), local), p).sum(axis=0)
    else:
        w = rng.normal(size=3 if d == 2 else 6)
    try:
        f = grasp_optimization(n, p, mus, w)
    except InfeasibleGraspError:
        assert not resistible, "a wrench with a known admissible answer was called infeasible"
        return
    n_hat = n / np.linalg.norm(n, axis=1, keepdims=True)
    assert np.all(np.sum(f * n_hat, axis=1) >= -1e-6 * (1 + np.abs(f).max())), "a contact pulls"
    assert_admissible(f, n, p, mus, w, tol=1e-5)


# ---------------------------------------------------------------- the homework starter's solve_socp helper (issue 14)
@pytest.mark.parametrize("solver", [None, "ECOS", "CLARABEL"])
def test_solve_socp_matches_the_canonical_solver(solver):
    """The starter's helper (cvxpy, any solver) and Clarabel on the same canonical data agree on the optimum."""
    import cvxpy as cp

    from gradelib.socp import socp_canonical_form, solve_socp, solve_socp_canonical

    rng = np.random.default_rng(14)
    a = 2 * np.pi * np.arange(3) / 3
    points = 0.04 * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    for _ in range(3):
        w = rng.normal(size=6) * [1, 1, 1, 0.01, 0.01, 0.01]
        data = socp_canonical_form(-points, points, [0.6, 0.5, 0.7], w)
        x = cp.Variable(len(data.h))
        got = solve_socp(x, data.A, data.b, data.c, data.d, data.F, data.g, data.h, solver=solver)
        want = solve_socp_canonical(data)
        assert np.isclose(data.h @ got, data.h @ want, rtol=1e-5)
        assert np.allclose(data.F @ got, data.g, atol=1e-6) and np.allclose(x.value, got)


def test_solve_socp_raises_the_typed_answer_when_infeasible():
    import cvxpy as cp

    from gradelib.socp import InfeasibleGraspError, socp_canonical_form, solve_socp

    data = socp_canonical_form([[1.0, 0.0]], [[-1.0, 0.0]], 0.0, [1.0, 0.0, 0.0])  # only a pull would balance
    with pytest.raises(InfeasibleGraspError) as err:
        solve_socp(cp.Variable(3), data.A, data.b, data.c, data.d, data.F, data.g, data.h, solver="ECOS")
    assert "infeasible" in err.value.status
    # the starter's scalar b_i = 0 and square A_i with zero rows are accepted
    n = 3
    A = np.zeros((n, n))
    A[0, 0] = 1.0
    x = cp.Variable(n)
    got = solve_socp(x, [A], [0], [np.array([0.0, 0.0, 1.0])], [0], np.array([[1.0, 0.0, 0.0]]), np.array([2.0]), np.array([0.0, 0.0, 1.0]))
    assert np.isclose(got[2], 2.0, rtol=1e-6)


# ------------------------------------------------------------------ scale (issue 18)
from gradelib import socp as socp_module  # noqa: E402
from gradelib.socp import SOCPData, solve_socp  # noqa: E402

SCALE_SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def moved(points, w, shift, length, magnitude):
    """The same physical problem with lengths times ``length``, the object moved by ``length * shift``, loads times ``magnitude``."""
    d = points.shape[1]
    t = length * np.asarray(shift, float)[:d]
    P = length * points + t
    f, tau = w[:d], w[d:]
    moment = t[0] * f[1] - t[1] * f[0] if d == 2 else np.cross(t, f)
    return P, magnitude * np.concatenate([f, length * tau + np.atleast_1d(moment)])


@SCALE_SETTINGS
@given(seed=st.integers(0, 10**6), d=st.sampled_from([2, 3]), log_mag=st.floats(-8, 6), log_len=st.floats(-6, 6),
       log_shift=st.floats(-1, 6))
def test_property_optimum_is_right_at_any_scale_and_position(seed, d, log_mag, log_len, log_shift):
    """Issue 18: |w_ext| = 1e-6 or 1e-8 gave forces violating equilibrium or the cones. The forces for the
    moved, scaled problem balance it inside the cones (relative check, and the independent one), and their
    largest norm is magnitude times the unit problem's optimum."""
    rng = np.random.default_rng(seed)
    n, p = closure_grasp(rng, 3, d, 0.8)
    w = rng.normal(size=3 if d == 2 else 6)
    unit = np.linalg.norm(grasp_optimization(n, p, 0.8, w), axis=1).max()
    mag, length = 10.0**log_mag, 10.0**log_len
    shift = 10.0**log_shift * rng.normal(size=3) / np.sqrt(3)
    P, W = moved(p, w, shift, length, mag)
    f = grasp_optimization(n, P, 0.8, W)
    assert is_admissible(f, n, P, 0.8, W)
    # independent check in the object's own units (torques about the centroid, lengths / length)
    assert_admissible(f / mag, n, p, np.full(3, 0.8), w, tol=1e-5)
    assert np.linalg.norm(f, axis=1).max() / mag == pytest.approx(unit, rel=1e-5)


@SCALE_SETTINGS
@given(seed=st.integers(0, 10**6), log_mag=st.floats(-8, 8), log_len=st.floats(-6, 6), log_shift=st.floats(-1, 6))
def test_property_is_admissible_is_scale_free(seed, log_mag, log_len, log_shift):
    rng = np.random.default_rng(seed)
    n, p = closure_grasp(rng, 3, 3, 0.8)
    w = rng.normal(size=6)
    f = grasp_optimization(n, p, 0.8, w)
    P, W = moved(p, w, 10.0**log_shift * rng.normal(size=3) / np.sqrt(3), 10.0**log_len, 10.0**log_mag)
    mag = 10.0**log_mag
    assert is_admissible(mag * f, n, P, 0.8, W)
    assert not is_admissible(np.zeros_like(f), n, P, 0.8, W)  # zero forces never balance a load
    assert not is_admissible(mag * f * 1.01, n, P, 0.8, W)  # 1% off: equilibrium fails
    pull = mag * f.copy()
    pull[0] = -pull[0]
    assert not is_admissible(pull, n, P, 0.8, W)


def test_posed_problem_is_accurate_inside_the_solver_range():
    """SOLVER_RANGE's claim: solved as posed from 0.1 N (ten times above where it was measured to fail) and
    radii 1e-3..1e3, the forces equal the normalised solve's optimum to 1e-6."""
    rng = np.random.default_rng(31)
    for mag, length in [(0.2, 2e-3), (0.2, 5e2), (5e5, 2e-3), (5e5, 5e2), (1.0, 0.05)]:
        n, p = closure_grasp(rng, 3, 3, 0.8)
        w = rng.normal(size=6)
        P, W = moved(p, w, np.zeros(3), length, mag / np.abs(w[:3]).max())
        assert socp_module._solver_units(P, W)[2] == 1.0  # posed as is
        f = grasp_optimization(n, P, 0.8, W)
        points, unit_w, m = socp_module._normalised_problem(P, W)
        ref = m * socp_module._world_forces(socp_module._FAST.solve(n / np.linalg.norm(n, axis=1, keepdims=True), points,
                                                                    np.full(3, 0.8), unit_w), n / np.linalg.norm(n, axis=1, keepdims=True))
        assert np.linalg.norm(f, axis=1).max() == pytest.approx(np.linalg.norm(ref, axis=1).max(), rel=1e-6)


def test_socp_bad_input_names_the_argument():
    with pytest.raises(TypeError, match="data must be an SOCPData"):
        solve_socp_canonical(None)
    good = socp_canonical_form([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5, [0.0, -1.0, 0.0])
    with pytest.raises(ValueError, match="A, b, c and d must have one entry per cone"):
        SOCPData(good.h, good.A[:-1], good.b, good.c, good.d, good.F, good.g)
    with pytest.raises(ValueError, match="g must have shape"):
        SOCPData(good.h, good.A, good.b, good.c, good.d, good.F, good.g[:2])
    with pytest.raises(ValueError, match="dim must be at most 3"):
        unit_wrenches(4)
    with pytest.raises(TypeError, match="dim must be an integer"):
        unit_wrenches(True)
    with pytest.raises(ValueError, match="forces must have the shape of normals"):
        is_admissible([[1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="tol must be positive"):
        is_admissible([[1.0, 0.0]], [[1.0, 0.0]], [[-1.0, 0.0]], 0.5, [-1.0, 0.0, 0.0], tol=0.0)
    with pytest.raises(ValueError, match="normals must not contain zero"):
        grasp_map([[0.0, 0.0]], [[1.0, 0.0]])
    with pytest.raises(ValueError, match="wrench_ext is too large"):
        grasp_optimization([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 1e300], [1.0, 1e300]], 0.5, [1e300, 0.0, 0.0])
    import cvxpy as cp

    x = cp.Variable(3)
    with pytest.raises(ValueError, match="As, bs, cs and ds must have one entry per cone"):
        solve_socp(x, [np.eye(3)], [0, 0], [np.ones(3)], [0], np.ones((1, 3)), [1.0], np.ones(3))
    with pytest.raises(TypeError, match="x must be a one-dimensional cvxpy.Variable"):
        solve_socp(None, [], [], [], [], np.ones((1, 3)), [1.0], np.ones(3))
    with pytest.raises(ValueError, match="h must have 3 entries"):
        solve_socp(x, [], [], [], [], np.ones((1, 3)), [1.0], np.ones(2))


def test_friction_coeffs_none_is_refused_by_name_in_every_function():
    """friction_coeffs=None is a bad value, not "no friction given" (it once failed to unpack, naming nothing)."""
    n, p, w = [[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], [0.0, -1.0, 0.0]
    calls = [
        lambda: socp_canonical_form(n, p, None, w),
        lambda: grasp_optimization(n, p, None, w),
        lambda: grasp_optimization_cvxpy(n, p, None, w),
        lambda: is_admissible([[0.0, 0.5], [0.0, 0.5]], n, p, None, w),
        lambda: precompute_force_closure(n, p, None),
    ]
    for call in calls:
        with pytest.raises(TypeError, match="friction_coeffs must be numeric, got None"):
            call()
    # grasp_map takes no friction and still works: its normal-force columns (the second of each contact frame) are (n_i, p_i x n_i)
    np.testing.assert_allclose(grasp_map(n, p)[:, [1, 3]], [[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]], atol=1e-15)
