"""gradelib.metrics against closed forms and second methods."""

import numpy as np
import pytest
from scipy.stats import norm

from gradelib.closure import is_in_force_closure
from gradelib.geometry import wrench
from gradelib.metrics import (
    edge_wrenches,
    ferrari_canny,
    grasp_matrix_measures,
    gravity_resistance,
    robust_force_closure,
    soft_finger_basis,
    soft_grasp_map,
    two_contact_soft,
    wilson_interval,
)
from gradelib.socp import grasp_map


@pytest.mark.parametrize("mu, r, rho", [(0.5, 1.0, 1.0), (1.0, 0.05, 0.05), (0.3, 0.04, 0.1), (2.0, 2.0, 1.0)])
def test_ferrari_canny_l1_closed_form(mu, r, rho):
    eps = ferrari_canny([[1, 0], [-1, 0]], [[-r, 0], [r, 0]], mu, norm="L1", torque_scale=rho)
    assert eps == pytest.approx(1 / np.sqrt(1 + mu**-2 + (rho / (mu * r)) ** 2), rel=1e-9)


def test_linf_bounds_l1_and_both_vanish_outside_closure():
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(40):
        P = rng.normal(size=(3, 3))
        N = -P + 0.3 * rng.normal(size=(3, 3))
        l1 = ferrari_canny(N, P, 0.8, "L1", num_edges=6)
        linf = ferrari_canny(N, P, 0.8, "Linf", num_edges=6)
        closed = is_in_force_closure(N, P, 0.8, num_edges=6)
        assert (l1 > 0) == closed and (linf > 0) == closed
        if closed:
            assert l1 <= linf + 1e-12 <= 3 * l1 + 1e-9  # conv(union) is inside the sum, the sum inside 3 conv(union)
            checked += 1
    assert checked > 5


def test_rank_deficient_gives_zero_not_a_crash():
    assert ferrari_canny([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 1.0) == 0.0  # two hard fingers in 3-D
    assert ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.0) == 0.0  # frictionless pair
    assert ferrari_canny([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 1.0, norm="Linf") == 0.0


def test_relabelling_contacts_changes_nothing():
    rng = np.random.default_rng(1)
    P = rng.normal(size=(4, 3))
    N = -P + 0.2 * rng.normal(size=(4, 3))
    perm = [2, 0, 3, 1]
    for nrm in ("L1", "Linf"):
        assert ferrari_canny(N, P, 0.7, nrm, 6) == pytest.approx(ferrari_canny(N[perm], P[perm], 0.7, nrm, 6), rel=1e-9)


def test_more_edges_approach_the_cone_from_below():
    vals = [ferrari_canny([[1, 0, 0], [-1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [1, 0, 0], [0, -1, 0.3]], 0.5, "L1", m) for m in (4, 8, 32)]
    assert vals[0] <= vals[1] + 1e-12 <= vals[2] + 2e-12


def test_grasp_matrix_measures_against_numpy():
    rng = np.random.default_rng(2)
    N, P = rng.normal(size=(2, 3, 3))
    r = grasp_matrix_measures(N, P)
    G = grasp_map(N, P)
    s = np.linalg.svd(G, compute_uv=False)
    assert r["min_singular_value"] == pytest.approx(s.min())
    assert r["ellipsoid_volume"] == pytest.approx(np.sqrt(np.linalg.det(G @ G.T)))
    assert 0 < r["isotropy"] <= 1


def test_soft_finger_basis_adds_torsion_about_the_normal():
    n, p = np.array([0.0, 0.0, 2.0]), np.array([0.1, -0.2, 0.3])
    B = soft_finger_basis(n, p)
    np.testing.assert_allclose(B[:, 3], [0, 0, 0, 0, 0, 1])
    f_local = np.array([0.2, -0.1, 1.0])
    np.testing.assert_allclose(B[:, :3] @ f_local, wrench(f_local, p))  # frame of (0, 0, 1) is the identity
    assert soft_grasp_map(np.tile(n, (3, 1)), np.tile(p, (3, 1))).shape == (6, 12)


def test_gravity_resistance_closed_forms():
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    m, mu = 0.25, 0.5
    W = 9.81 * m
    assert gravity_resistance(n, p, mu, m, [0, 0, 0]) == pytest.approx(W / (2 * mu), rel=1e-5)
    for d, gamma in [(0.01, 0.1), (0.02, 0.005), (0.03, 0.002)]:  # both branches of the max
        off = [0.0, d, 0.0]  # off the jaw axis: torque W d about it
        assert gravity_resistance(n, p, mu, m, off) == np.inf  # hard fingers cannot
        expected = max(W / (2 * mu), W * d / (2 * gamma))
        assert gravity_resistance(n, p, mu, m, off, gamma=gamma, soft=True) == pytest.approx(expected, rel=1e-4)


def test_two_contact_soft():
    p = np.array([[0, 0, -0.05], [0, 0, 0.05]])
    n = np.array([[0, 0, 1.0], [0, 0, -1.0]])
    assert bool(two_contact_soft(p, n, 0.5, 0.1)) and not bool(two_contact_soft(p, n, 0.5, 0.0))


def test_robust_force_closure_converges_to_the_known_probability():
    mu, sigma = 0.4, 0.3
    alpha = np.arctan(mu)
    exact = (2 * norm.cdf(alpha / sigma) - 1) ** 2  # each normal within the cone half-angle, independently
    r = robust_force_closure([[-1, 0], [1, 0]], [[1, 0], [-1, 0]], mu, sigma_normal=sigma, samples=40000, seed=3)
    assert r["ci"][0] <= exact <= r["ci"][1] and abs(r["p"] - exact) < 0.01


def test_robust_force_closure_on_a_mesh_and_friction_noise():
    import trimesh

    box = trimesh.creation.box((0.06, 0.04, 0.04))
    p = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0]])
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    r = robust_force_closure(p, n, 0.5, sigma_position=0.004, sigma_mu=0.5, samples=500, gamma=0.1, mesh=box, seed=1)
    assert 0.0 < r["p"] <= 1.0 and r["samples"] == 500
    exact = robust_force_closure(p, n, 0.5, samples=10, gamma=0.1)
    assert exact["p"] == 1.0
    with pytest.raises(ValueError, match="sigma_mu must be"):
        robust_force_closure(p, n, 0.5, sigma_mu=-1.0)


def test_wilson_interval():
    lo, hi = wilson_interval(50, 100)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(0.192, abs=0.002)
    assert wilson_interval(0, 10)[0] == 0.0


def test_edge_wrench_scaling_and_bad_input():
    W = edge_wrenches([[1, 0]], [[0, 2]], 0.5, torque_scale=4.0)
    np.testing.assert_allclose(W[0], [[1, -0.5, -0.5], [1, 0.5, -0.5]])  # p x e = -2 for both edges, over 4
    with pytest.raises(ValueError, match="torque_scale must be a positive"):
        edge_wrenches([[1, 0]], [[0, 2]], 0.5, torque_scale=0.0)
    with pytest.raises(ValueError, match="norm must be"):
        ferrari_canny([[1, 0]], [[0, 1]], 0.5, norm="L2")


def test_metrics_invariant_under_rigid_motion_of_the_whole_grasp():
    from gradelib.geometry import rotation_2d
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(5)
    P = rng.normal(size=(3, 2))
    N = -P + 0.3 * rng.normal(size=(3, 2))
    R = rotation_2d(0.7)
    for nrm in ("L1", "Linf"):  # planar cones are exact: any rotation about the torque origin
        assert ferrari_canny(N @ R.T, P @ R.T, 0.6, nrm, torque_scale=1.0) == pytest.approx(ferrari_canny(N, P, 0.6, nrm, torque_scale=1.0), rel=1e-9)
    P3 = rng.normal(size=(3, 3))
    N3 = -P3 + 0.3 * rng.normal(size=(3, 3))
    Q = Rotation.from_rotvec([0.3, -0.5, 0.9]).as_matrix()
    a, b = grasp_matrix_measures(N3, P3), grasp_matrix_measures(N3 @ Q.T, P3 @ Q.T)
    np.testing.assert_allclose(a["singular_values"], b["singular_values"], rtol=1e-9)
    shift = np.array([0.1, -0.2, 0.05])  # moving the grasp and the centre of mass together changes nothing
    n2 = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p2 = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    g0 = gravity_resistance(n2, p2, 0.5, 0.2, [0, 0.004, 0], gamma=0.002, soft=True)
    g1 = gravity_resistance(n2, p2 + shift, 0.5, 0.2, shift + [0, 0.004, 0], gamma=0.002, soft=True)
    assert g0 == pytest.approx(g1, rel=1e-6)


def test_roc_auc_equals_pairwise_count_with_ties():
    from gradelib.metrics import roc_auc

    rng = np.random.default_rng(3)
    s = rng.integers(0, 5, 60).astype(float)
    y = rng.random(60) < 0.4
    pairs = [(a > b) + 0.5 * (a == b) for a in s[y] for b in s[~y]]
    assert roc_auc(s, y) == pytest.approx(np.mean(pairs), abs=1e-12)
    assert roc_auc([1, 2, 3], [False, False, True]) == 1.0 and roc_auc([3, 2, 1], [False, False, True]) == 0.0
    assert np.isnan(roc_auc([1, 2], [True, True]))
    with pytest.raises(ValueError, match="labels must have the shape"):
        roc_auc([1, 2], [True])


def test_bootstrap_auc_resamples_whole_groups():
    from gradelib.metrics import bootstrap_auc

    rng = np.random.default_rng(0)
    score = rng.normal(size=40)
    groups = np.repeat(np.arange(40), 5)  # 5 repeats per grasp
    latent = 3 * score + 2 * rng.normal(size=40)  # what the metric misses is shared by a grasp's repeats
    labels = rng.random(200) < 1 / (1 + np.exp(-latent[groups]))
    grouped = bootstrap_auc(score[groups], labels, groups, resamples=400)
    naive = bootstrap_auc(score[groups], labels, resamples=400)
    assert grouped["ci"][0] < grouped["auc"] < grouped["ci"][1]
    assert 0.55 < grouped["auc"] < 0.95
    assert grouped["se"] > 1.3 * naive["se"]  # repeats are not independent: the honest interval is wider


def test_two_finger_metrics_lever_arm_and_values():
    from gradelib.metrics import two_finger_metrics

    c = np.array([[0.03, -0.02, 0.05], [0.03, 0.02, 0.05]])  # jaw along y, 3 cm beside and 5 cm above the com
    n = np.array([[0, -1.0, 0], [0, 1.0, 0]])  # outward
    m = two_finger_metrics(c, n, 0.5, 0.001, 0.25, [0, 0, 0], samples=200)
    assert m["lever_arm_m"] == pytest.approx(0.03)  # the height above the com does not twist the grasp
    assert m["force_closure"] == 1.0 and m["robust_force_closure"] == 1.0
    above = two_finger_metrics(c - [0.03, 0, 0], n, 0.5, 0.001, 0.25, [0, 0, 0], samples=50)
    assert above["lever_arm_m"] == pytest.approx(0.0, abs=1e-12)
    assert above["gravity_resistance_N"] == pytest.approx(0.25 * 9.81 / (2 * 0.5), rel=1e-3)  # m g / (2 mu)
    assert m["gravity_resistance_N"] > above["gravity_resistance_N"]


def test_roc_auc_within_strata_ignores_between_object_ranking():
    from gradelib.metrics import bootstrap_auc, roc_auc

    # object A: all low scores, half succeed; object B: all high scores, all but one succeed
    s = np.array([1.0, 2.0, 3.0, 4.0, 10.0, 11.0, 12.0, 13.0])
    y = np.array([0, 1, 0, 1, 1, 1, 0, 1], bool)
    strata = np.array(list("AAAABBBB"))
    pooled, within = roc_auc(s, y), roc_auc(s, y, strata)
    pairs_a = [(a > b) + 0.5 * (a == b) for a in s[:4][y[:4]] for b in s[:4][~y[:4]]]
    pairs_b = [(a > b) + 0.5 * (a == b) for a in s[4:][y[4:]] for b in s[4:][~y[4:]]]
    assert within == pytest.approx(np.mean(pairs_a + pairs_b))
    assert pooled > within  # ranking B above A earns pooled credit
    assert bootstrap_auc(s, y, strata=strata, resamples=50)["auc"] == pytest.approx(within)


def test_roc_auc_rejects_labels_that_are_not_outcomes():
    from gradelib.metrics import bootstrap_auc, roc_auc

    with pytest.raises(ValueError, match="labels must be booleans or 0/1"):
        roc_auc([0.1, 0.2], [0.3, 0.9])
    with pytest.raises(ValueError, match="resamples must be a positive integer"):
        bootstrap_auc([0.1, 0.2], [0, 1], resamples=0)
    with pytest.raises(ValueError, match="strata must have the shape"):
        roc_auc([0.1, 0.2], [0, 1], strata=[0])
