"""gradelib.socp against closed forms, cvxpy, and the constraints themselves."""

import numpy as np
import pytest

from gradelib.closure import is_in_force_closure
from gradelib.geometry import contact_frame, wrench
from gradelib.socp import (
    InfeasibleGraspError,
    grasp_map,
    grasp_optimization,
    grasp_optimization_cvxpy,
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
    """Equilibrium and friction cones of world-frame forces, checked without gradelib.socp."""
    total = wrench(forces, points).sum(axis=0) + w
    assert np.abs(total).max() <= tol * (1 + np.abs(w).max()), f"equilibrium residual {total}"
    n_hat = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    fn = np.sum(forces * n_hat, axis=1)
    ft = np.linalg.norm(forces - fn[:, None] * n_hat, axis=1)
    assert np.all(ft <= np.broadcast_to(mus, fn.shape) * fn + tol * (1 + np.abs(forces).max()))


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
    assert len(data.A) == 4 and data.F.shape == (6, 7)
    np.testing.assert_array_equal(data.g, -np.arange(6.0))
    # at x = [f; s] the cones read ||f_t|| <= mu f_n and ||f|| <= s
    x = np.array([0.3, 0.4, 1.0, 0.0, 0.0, 2.0, 1.5])
    lhs = [np.linalg.norm(A @ x + b) for A, b in zip(data.A, data.b)]
    rhs = [c @ x + d for c, d in zip(data.c, data.d)]
    np.testing.assert_allclose(lhs, [0.5, 0.0, np.linalg.norm([0.3, 0.4, 1.0]), 2.0])
    np.testing.assert_allclose(rhs, [0.5, 1.6, 1.5, 1.5])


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
        for mu in (0.7, 1.2):
            fast = grasp_optimization(n, p, mu, w)
            fresh = solve_socp_canonical(socp_canonical_form(n, p, mu, w))
            np.testing.assert_allclose(np.linalg.norm(fast, axis=1).max(), fresh[-1], rtol=1e-6)


def test_frictionless_contacts_are_handled():
    n = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    p = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0]])
    f = grasp_optimization(n, p, 0.0, [0.0, -1.0, 0.0])
    np.testing.assert_allclose(f, [[0, 0], [0, 0], [0, 1.0]], atol=1e-6)
    with pytest.raises(InfeasibleGraspError):
        grasp_optimization(n[:2], p[:2], 0.0, [0.0, -1.0, 0.0])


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
