"""gradelib.servo: interaction matrices by finite differences and a published case; IBVS, PBVS."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gradelib.servo import (
    ibvs_step,
    interaction_matrix,
    interaction_matrix_pixels,
    intrinsics,
    pose,
    project,
    simulate_ibvs,
    simulate_pbvs,
    twist_exp,
)

K = intrinsics(800, 500, 500)
X_STAR = pose((np.pi, 0, 0), (0, 0, 1.0))  # camera 1 m above the target plane, looking down


def test_published_pixel_case():
    L = interaction_matrix_pixels(200, 300, 2.0, K)
    np.testing.assert_allclose(L, [[-400, 0, -150, 75, -912.5, -200], [0, -400, -100, 850, -75, 300]])


def test_interaction_matrix_by_finite_differences():
    rng = np.random.default_rng(0)
    for _ in range(20):
        P = np.r_[rng.uniform(-0.5, 0.5, 2), rng.uniform(0.5, 3.0)]
        twist = rng.normal(size=6)
        h = 1e-6
        X = twist_exp(twist, h)  # camera moves by the twist for h seconds
        P_after = (np.linalg.inv(X) @ np.r_[P, 1.0])[:3]
        fd = (project(P_after) - project(P))[0] / h
        x, y = project(P)[0]
        np.testing.assert_allclose(fd, interaction_matrix(x, y, P[2]) @ twist, rtol=1e-4, atol=1e-6)
        fd_pix = (project(P_after, K) - project(P, K))[0] / h
        u, v = project(P, K)[0]
        np.testing.assert_allclose(fd_pix, interaction_matrix_pixels(u, v, P[2], K) @ twist, rtol=1e-4, atol=1e-3)


def test_depth_guard():
    with pytest.raises(ValueError, match="Z must be positive"):
        interaction_matrix(0.1, 0.2, 0.0)
    with pytest.raises(ValueError, match="Z must be positive"):
        interaction_matrix_pixels(1, 2, -1.0, K)
    with pytest.raises(ValueError, match="K must be the 3x3"):
        interaction_matrix_pixels(1, 2, 1.0, np.eye(2))


def test_twist_exp_matches_scipy_rotation():
    w = np.array([0.3, -0.2, 0.5])
    X = twist_exp(np.r_[0, 0, 0, w], 1.0)
    np.testing.assert_allclose(X[:3, :3], Rotation.from_rotvec(w).as_matrix(), atol=1e-12)


def test_ibvs_decays_at_the_predicted_rate_with_six_features():
    P_W = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0]])  # 3 points: L is 6 x 6
    X0 = X_STAR @ pose((0.1, -0.05, 0.2), (0.05, 0.03, -0.1))
    dt, gain = 0.005, 1.5
    run = simulate_ibvs(P_W, X0, X_STAR, T=2.0, dt=dt, gain=gain)
    e = np.linalg.norm(run["error"], axis=1)
    predicted = e[0] * np.exp(-gain * run["t"])
    # discrete steps decay by (1 - gain dt) per step to first order: exp(-gain t) within gain^2 dt t / 2
    np.testing.assert_allclose(e[::40], predicted[::40], rtol=0.02, atol=1e-9)


def test_error_sign_matters():
    P_W = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0], [0.1, -0.1, 0]])
    P_C = (np.linalg.inv(X_STAR @ pose((0, 0, 0.2), (0.02, 0, 0))) @ np.c_[P_W, np.ones(4)].T).T[:, :3]
    P_S = (np.linalg.inv(X_STAR) @ np.c_[P_W, np.ones(4)].T).T[:, :3]
    s, s_star = project(P_C), project(P_S)
    good = ibvs_step(s, s_star, P_C[:, 2])
    L = np.vstack([interaction_matrix(x, y, z) for (x, y), z in zip(s, P_C[:, 2])])
    seed_sign = -np.linalg.pinv(L) @ (s_star - s).ravel()  # the seed: e = s* - s with the same law
    np.testing.assert_allclose(seed_sign, -good, atol=1e-12)
    assert (s - s_star).ravel() @ (L @ good) < 0  # the error shrinks to first order
    assert (s - s_star).ravel() @ (L @ seed_sign) > 0  # ... and grows with the seed's sign


def test_180_degree_rotation_fails_with_ibvs_but_not_pbvs():
    P4 = np.array([[0.1, 0.1, 0], [-0.1, 0.1, 0], [-0.1, -0.1, 0], [0.1, -0.1, 0]])
    start = X_STAR @ pose((0, 0, np.pi), (0, 0, 0))
    ibvs = simulate_ibvs(P4, start, X_STAR, T=10.0, dt=0.01)
    assert ibvs["failed"]  # the camera retreats along its optical axis without turning
    assert ibvs["X_WC"][-1][2, 3] > 100
    pbvs = simulate_pbvs(X_STAR @ pose((0, 0, 0.99 * np.pi), (0, 0, 0)), X_STAR, T=10.0, dt=0.01, P_W=P4)
    assert np.linalg.norm(pbvs["error"][-1]) < 1e-3


def test_pbvs_moves_on_a_straight_line():
    start = X_STAR @ pose((0.3, 0.2, -0.4), (0.2, -0.1, 0.3))
    run = simulate_pbvs(start, X_STAR, T=6.0, dt=0.01)
    path = run["X_WC"][:, :3, 3]
    d = path[-1] - path[0]
    resid = np.cross(path - path[0], d / np.linalg.norm(d))
    # each 10 ms step follows the screw of a constant twist, off the line by O(|omega| dt): 1 mm bound
    assert np.abs(resid).max() < 1e-3 and np.linalg.norm(path[-1] - X_STAR[:3, 3]) < 1e-2
    finer = simulate_pbvs(start, X_STAR, T=6.0, dt=0.001)["X_WC"][:, :3, 3]
    resid_fine = np.cross(finer - finer[0], d / np.linalg.norm(d))
    assert np.abs(resid_fine).max() < 0.2 * np.abs(resid).max()  # shrinks with the step
