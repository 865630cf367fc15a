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
)
from gradelib.socp import grasp_map
from gradelib.stats import wilson_interval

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
    r = grasp_matrix_measures(N, P, torque_scale=1.0)  # unscaled: the plain grasp map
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


def test_edge_wrench_scaling_and_bad_input():
    W = edge_wrenches([[1, 0]], [[0, 2]], 0.5, torque_scale=4.0)
    np.testing.assert_allclose(W[0], [[1, -0.5, -0.5], [1, 0.5, -0.5]])  # p x e = -2 for both edges, over 4
    with pytest.raises(ValueError, match="torque_scale must be positive"):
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


def test_pad_gamma_against_numerical_integration_over_the_disc():
    from scipy.integrate import dblquad

    from gradelib.metrics import PAD_GAMMA, PAD_PATCH_RADIUS, pad_gamma

    mu, a, fz = 0.5, 0.004, 1.0
    # spin about the normal: every patch element slides tangentially, friction mu p dA at lever |r|
    uniform = lambda y, x: mu * fz / (np.pi * a * a) * np.hypot(x, y)  # noqa: E731
    p0 = 3 * fz / (2 * np.pi * a * a)
    hertz = lambda y, x: mu * p0 * np.sqrt(max(0.0, 1 - (x * x + y * y) / (a * a))) * np.hypot(x, y)  # noqa: E731
    edge = (lambda x: -np.sqrt(a * a - x * x), lambda x: np.sqrt(a * a - x * x))
    for pressure, fn in (("uniform", uniform), ("hertz", hertz)):
        moment = dblquad(fn, -a, a, *edge, epsabs=1e-14)[0]
        assert pad_gamma(mu, a, pressure) == pytest.approx(moment / fz, rel=1e-6)
    total = dblquad(lambda y, x: p0 * np.sqrt(max(0.0, 1 - (x * x + y * y) / (a * a))), -a, a, *edge, epsabs=1e-14)[0]
    assert total == pytest.approx(fz, rel=1e-6)  # the Hertz pressure used above carries f_z
    assert PAD_PATCH_RADIUS == 0.004 and PAD_GAMMA == pytest.approx(0.5 * 0.004 * 2 / 3)
    with pytest.raises(ValueError, match="pressure must be"):
        pad_gamma(0.5, 0.004, "cone")


def test_hertz_contact_radius_from_the_force_indentation_law():
    from scipy.optimize import brentq

    from gradelib.metrics import hertz_contact_radius

    for F, R, E in [(10.0, 0.01, 2e6), (30.0, 0.02, 5e6), (20.0, 0.015, 3e6)]:
        e_star = E / (1 - 0.25)
        # Hertz: F = (4/3) E* sqrt(R) delta^(3/2) and a = sqrt(R delta): solve for delta, a second route to a
        delta = brentq(lambda d: 4 / 3 * e_star * np.sqrt(R) * d**1.5 - F, 1e-9, 0.01, xtol=1e-15)
        assert float(hertz_contact_radius(F, R, E)) == pytest.approx(np.sqrt(R * delta), rel=1e-6)
    a = hertz_contact_radius(np.array([10.0, 30.0]), 0.015, 3e6)
    assert 0.002 < a[0] < a[1] < 0.006  # the 4 mm pad patch is inside the 10-30 N range
    with pytest.raises(ValueError, match="force must be positive"):
        hertz_contact_radius(0.0, 0.01, 2e6)


@pytest.mark.parametrize("gamma, d", [(0.0013333, 0.0), (0.0013333, 0.002), (0.0013333, 0.02), (0.005, 0.01), (0.003, 0.006)])
def test_soft_hold_closed_forms_against_the_cone_program(gamma, d):
    from gradelib.metrics import soft_hold_force

    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    m, mu = 0.25, 0.5
    W = 9.81 * m
    for torsion, expected in (("decoupled", max(W / (2 * mu), W * d / (2 * gamma))), ("elliptic", np.hypot(W / (2 * mu), W * d / (2 * gamma)))):
        closed = soft_hold_force(m, mu, gamma, d, torsion)
        assert closed == pytest.approx(expected, rel=1e-12)
        socp = gravity_resistance(n, p, mu, m, [0, d, 0], gamma=gamma, soft=True, torsion=torsion)
        assert socp == pytest.approx(closed, rel=1e-4)
    if d > 0:  # coupling always costs force when both slip and spin are loaded
        assert soft_hold_force(m, mu, gamma, d, "elliptic") > soft_hold_force(m, mu, gamma, d) * (1 + 1e-6)


def test_elliptic_model_without_torsion_is_the_hard_contact():
    from gradelib.metrics import soft_hold_force

    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    assert gravity_resistance(n, p, 0.5, 0.25, [0, 0.01, 0], gamma=0.0, soft=True, torsion="elliptic") == np.inf
    assert soft_hold_force(0.25, 0.5, 0.0, 0.01, "elliptic") == np.inf
    assert gravity_resistance(n, p, 0.5, 0.25, [0, 0, 0], gamma=0.0, soft=True, torsion="elliptic") == pytest.approx(
        gravity_resistance(n, p, 0.5, 0.25, [0, 0, 0]), rel=1e-5)
    with pytest.raises(ValueError, match="torsion must be"):
        gravity_resistance(n, p, 0.5, 0.25, [0, 0, 0], soft=True, torsion="box")
    for torsion in ("decoupled", "elliptic"):  # frictionless fingers neither lift nor pull (f_z >= 0 is explicit)
        assert gravity_resistance(n, p, 0.0, 0.25, [0, 0, 0], gamma=0.001, soft=True, torsion=torsion) == np.inf


def test_grasp_matrix_measures_use_the_torque_scale_and_are_unit_invariant():
    rng = np.random.default_rng(7)
    P = 0.05 * rng.normal(size=(3, 3))
    N = -P + 0.01 * rng.normal(size=(3, 3))
    metres, mm = grasp_matrix_measures(N, P), grasp_matrix_measures(N, 1000 * P)  # the object in millimetres
    np.testing.assert_allclose(metres["singular_values"], mm["singular_values"], rtol=1e-9)
    unscaled_m, unscaled_mm = grasp_matrix_measures(N, P, 1.0), grasp_matrix_measures(N, 1000 * P, 1.0)
    assert unscaled_mm["min_singular_value"] > 10 * unscaled_m["min_singular_value"]  # without the scale, units decide
    rho = float(np.max(np.linalg.norm(P, axis=1)))
    G = grasp_map(N, P)
    S = np.diag([1, 1, 1, 1 / rho, 1 / rho, 1 / rho])  # a second route: scale the rows by hand
    np.testing.assert_allclose(metres["singular_values"], np.linalg.svd(S @ G, compute_uv=False), rtol=1e-12)
    np.testing.assert_allclose(grasp_matrix_measures(N, P, 0.02)["singular_values"],
                               np.linalg.svd(np.diag([1, 1, 1, 50, 50, 50.0]) @ G, compute_uv=False), rtol=1e-12)
    with pytest.raises(ValueError, match="torque_scale must be positive"):
        grasp_matrix_measures(N, P, -1.0)


def test_grasp_map_measures_ignore_the_normals():
    """Why "one finger pulling" scores like the real grasp: G G' does not depend on the contact frames."""
    a = 2 * np.pi * np.arange(3) / 3
    ring = 0.04 * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    pulling = -ring / 0.04 * np.array([[-1.0], [1.0], [1.0]])  # finger 0's normal flipped outward
    assert np.allclose(pulling[1:], -ring[1:] / 0.04) and np.allclose(pulling[0], ring[0] / 0.04)
    r, q = grasp_matrix_measures(-ring, ring), grasp_matrix_measures(pulling, ring)
    np.testing.assert_allclose(r["singular_values"], q["singular_values"], rtol=1e-12)
    assert is_in_force_closure(-ring, ring, 0.5) and not is_in_force_closure(pulling, ring, 0.5)


def test_more_edges_can_lower_epsilon_unless_the_pyramids_are_nested():
    a = 2 * np.pi * np.arange(3) / 3
    ring = 0.04 * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    e = {m: ferrari_canny(-ring, ring, 0.5, "L1", m) for m in (4, 5, 8)}
    assert e[5] < e[4] - 0.02  # 5 edges are not a superset of 4: "more edges never lower epsilon" is false
    assert e[8] >= e[4]
    rng = np.random.default_rng(11)
    for _ in range(15):  # nested pyramids (m edges inside 2m edges) never lower it
        P = rng.normal(size=(3, 3))
        N = -P + 0.4 * rng.normal(size=(3, 3))
        for m in (3, 4, 5):
            assert ferrari_canny(N, P, 0.7, "L1", 2 * m) >= ferrari_canny(N, P, 0.7, "L1", m) - 1e-12


def test_two_finger_singular_value_is_unit_free():
    from gradelib.metrics import two_finger_metrics

    c = np.array([[0.03, -0.02, 0.05], [0.03, 0.02, 0.05]])
    n = np.array([[0, -1.0, 0], [0, 1.0, 0]])
    a = two_finger_metrics(c, n, 0.5, 0.0013, 0.25, [0, 0, 0], samples=20)
    b = two_finger_metrics(1000 * c, n, 0.5, 1.3, 0.25, [0, 0, 0], samples=20)  # millimetres, gamma in mm
    assert a["min_singular_value"] == pytest.approx(b["min_singular_value"], rel=1e-9)
    assert a["ferrari_canny_L1"] == pytest.approx(b["ferrari_canny_L1"], rel=1e-9)


def test_robust_force_closure_on_inside_out_and_degenerate_meshes():
    """Two soft fingers on a mesh wound inside out (the lab's pawn) get the same estimate as on the
    right one (flipping both normals keeps the two-finger verdict), and a zero-area face under a
    sample does not crash (it keeps the contact's own normal)."""
    import trimesh

    box = trimesh.creation.box((0.04, 0.04, 0.04))
    inverted = trimesh.Trimesh(box.vertices, box.faces[:, ::-1], process=False)
    contacts = np.array([[-0.02, 0.0, 0.0], [0.02, 0.0, 0.0]])
    inward = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    kw = dict(sigma_position=0.004, samples=300, seed=3, gamma=0.001)
    right = robust_force_closure(contacts, inward, 0.5, mesh=box, **kw)
    wrong_way = robust_force_closure(contacts, inward, 0.5, mesh=inverted, **kw)
    assert right["p"] == wrong_way["p"] and 0 < right["p"] <= 1
    v = np.vstack([box.vertices, box.vertices[:1], box.vertices[:1], box.vertices[:1]])
    f = np.vstack([box.faces, [[8, 9, 10]]])  # a zero-area face
    degenerate = trimesh.Trimesh(v, f, process=False)
    assert 0 <= robust_force_closure(contacts, inward, 0.5, mesh=degenerate, **kw)["p"] <= 1


def _random_grasp(rng, M, d, spread=0.3):
    P = rng.normal(size=(M, d))
    return -P + spread * rng.normal(size=(M, d)), P


def _assert_same_epsilon(a, b):
    if b > 1e-12:
        assert a == pytest.approx(b, rel=1e-9)
    else:  # outside closure: the hull gives round-off (~1e-17), the facet method an exact 0
        assert a == 0.0 and b < 1e-12


@pytest.mark.parametrize("M, d, edges, gamma, mu, count", [
    (3, 3, 4, None, 0.8, 8), (3, 3, 5, None, 0.8, 4), (3, 3, 8, None, 0.8, 1), (4, 3, 3, None, 0.8, 3),
    (3, 2, 8, None, 0.6, 8), (5, 2, 8, None, 0.6, 6), (2, 3, 4, 0.05, 0.6, 4),
])
def test_linf_facets_equal_the_hull(M, d, edges, gamma, mu, count):
    rng = np.random.default_rng(M * 100 + d * 10 + edges)
    closed = 0
    for _ in range(count):
        N, P = _random_grasp(rng, M, d)
        if gamma:  # two soft fingers: nearly opposed
            P[1] = -P[0] + 0.1 * rng.normal(size=d)
            N = -P + 0.1 * rng.normal(size=(M, d))
        a = ferrari_canny(N, P, mu, "Linf", edges, gamma=gamma)
        b = ferrari_canny(N, P, mu, "Linf", edges, gamma=gamma, method="hull")
        _assert_same_epsilon(a, b)
        closed += b > 1e-12
    assert closed >= 1  # the comparison is not only of zeros


def test_linf_facets_on_symmetric_and_frictionless_grasps():
    """Degenerate geometry (parallel edges across contacts, coplanar contacts, mu = 0) is where an
    enumeration could miss a facet: the lesson's ring, a square of four, planar frictionless form closure."""
    a = 2 * np.pi * np.arange(3) / 3
    ring = 0.04 * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    for m in (3, 4, 6):  # 8 edges: the value lesson 06 prints, below (the hull's takes a second)
        _assert_same_epsilon(ferrari_canny(-ring, ring, 0.5, "Linf", m), ferrari_canny(-ring, ring, 0.5, "Linf", m, method="hull"))
    assert ferrari_canny(-ring, ring, 0.5, "Linf", 8) == pytest.approx(0.6708203932, abs=1e-10)  # the hull's (lesson 06: 0.6708)
    square = np.array([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0.0]])
    _assert_same_epsilon(ferrari_canny(-square, square, 0.5, "Linf", 4), ferrari_canny(-square, square, 0.5, "Linf", 4, method="hull"))
    P = np.array([[1.0, 0.2], [-1.0, -0.3], [0.1, 1.0], [-0.2, -1.0]])  # four frictionless planar fingers
    N = -P + np.array([[0, 0.3], [0, 0.3], [0.3, 0], [0.3, 0]])
    mus = np.array([0.0, 0.0, 0.5, 0.0])
    _assert_same_epsilon(ferrari_canny(N, P, mus, "Linf"), ferrari_canny(N, P, mus, "Linf", method="hull"))
    assert ferrari_canny(N, P, mus, "Linf") > 0
    assert ferrari_canny([[1, 0]], [[0, 1]], 0.5, "Linf") == 0.0  # one finger: flat set


def test_candidate_normals_contain_every_facet_normal_of_the_sum():
    """The lemma behind the method, checked directly: qhull's facet normals of the Minkowski sum are
    all among the candidates (up to round-off), not only the minimising one."""
    from scipy.spatial import ConvexHull

    from gradelib.metrics import _candidate_normals, _face_spans

    rng = np.random.default_rng(3)
    N, P = _random_grasp(rng, 3, 3)
    W = edge_wrenches(N, P, 0.7, 4)
    V = [np.vstack([np.zeros(6), w]) for w in W]
    total = V[0]
    for v in V[1:]:
        total = (total[:, None, :] + v[None, :, :]).reshape(-1, 6)
    normals = ConvexHull(total).equations[:, :-1]
    facets = normals[np.unique(np.round(normals, 8), axis=0, return_index=True)[1]]
    cand = np.concatenate(list(_candidate_normals([_face_spans(v, True) for v in V], 6)))
    cand = np.concatenate([cand, -cand])
    nearest = np.max(facets @ cand.T, axis=1)  # cosine to the closest candidate, per facet
    assert len(facets) > 100 and np.all(nearest > 1 - 1e-9)


def test_linf_size_limits_fail_before_any_work(monkeypatch):
    from gradelib import metrics

    rng = np.random.default_rng(8)
    N, P = _random_grasp(rng, 5, 3)
    with pytest.raises(ValueError, match="LINF_HULL_MAX_POINTS"):  # 9^5 points: ran 88 s inside qhull (issue 18)
        ferrari_canny(N, P, 0.8, "Linf", 8, method="hull")
    l1, linf = ferrari_canny(N, P, 0.8, "L1", 4), ferrari_canny(N, P, 0.8, "Linf", 4)  # 5 contacts: the facet method answers
    assert 0 < l1 <= linf + 1e-12 <= 5 * l1 + 1e-9
    monkeypatch.setattr(metrics, "LINF_MAX_NORMALS", 1000)
    with pytest.raises(ValueError, match="candidate facet normals, more than the limit"):
        ferrari_canny(N, P, 0.8, "Linf", 4)


def _closed_grasp_3d():
    P = np.array([[-0.031, 0.834, -0.551], [-0.659, 0.652, 0.376], [-0.669, 0.042, 0.742]])
    N = np.array([[-0.433, -0.576, 0.586], [0.466, -0.051, -0.148], [0.309, -0.019, -0.569]])
    return P, N


def test_robust_force_closure_batch_equals_the_per_sample_loop_and_the_old_draws():
    """Same seed, same sampling model: the vectorised verdicts equal one test per sample, and the
    counts equal those of the implementation before issue 17 (the draws did not move)."""
    import trimesh

    P3, N3 = _closed_grasp_3d()
    P2 = np.array([[-0.266, 0.964], [-0.099, 0.995], [0.905, -0.425]])
    N2 = np.array([[0.327, -1.103], [0.137, -1.351], [-1.079, 0.366]])
    box = trimesh.creation.box((0.04, 0.04, 0.04))
    cases = [  # (args, kwargs, successes before issue 17)
        ((P3, N3, 0.8), dict(sigma_position=0.05, sigma_normal=0.2, sigma_mu=0.2, samples=100, seed=4), 54),
        ((P2, N2, 0.8), dict(sigma_position=0.05, sigma_normal=0.2, sigma_mu=0.2, samples=150, seed=5), 108),
        (([[-1, 0], [1, 0.1]], [[1, 0], [-1, 0]], 0.4), dict(sigma_normal=0.3, sigma_position=0.1, samples=600, seed=6), 356),
        (([[-0.03, 0, 0], [0.03, 0, 0.002]], [[1, 0, 0], [-1, 0, 0]], 0.5),
         dict(sigma_position=0.004, sigma_normal=0.3, sigma_mu=0.3, samples=600, gamma=0.001, seed=7), 413),
        (([[-0.02, 0, 0], [0.02, 0, 0]], [[1, 0, 0], [-1, 0, 0]], 0.3),
         dict(sigma_position=0.006, sigma_mu=0.3, samples=500, gamma=0.001, mesh=box, seed=8), 250),
    ]
    for args, kw, before in cases:
        batch = robust_force_closure(*args, **kw)
        loop = robust_force_closure(*args, method="loop", **kw)
        assert round(batch["p"] * kw["samples"]) == round(loop["p"] * kw["samples"]) == before
        assert batch["ci"] == loop["ci"]


def test_pair_closure_equals_the_closure_module_on_every_sample():
    from gradelib.closure import two_contact_force_closure
    from gradelib.metrics import _pair_closure

    rng = np.random.default_rng(9)
    for d in (2, 3):
        P = rng.normal(size=(3000, 2, d))
        N = (P[:, ::-1] - P) * rng.uniform(0.5, 2, (3000, 1, 1)) + 0.4 * rng.normal(size=(3000, 2, d))
        P[:50, 1] = P[:50, 0]  # coincident contacts
        mu = rng.uniform(0, 1, (3000, 2))
        expected = two_contact_force_closure(P, N, mu)
        np.testing.assert_array_equal(_pair_closure(P, N, mu), expected)
        assert 0.1 < expected.mean() < 0.9


def test_issue18_examples_in_metrics():
    from gradelib.metrics import two_finger_metrics
    from gradelib.stats import bootstrap_auc

    s, y = [0.1, 0.5, 0.3, 0.9], [0, 1, 0, 1]
    with pytest.raises(ValueError, match="strata must have the shape of scores"):  # was IndexError
        bootstrap_auc(s, y, strata=[0, 1], resamples=10)
    with pytest.raises(TypeError, match="resamples must be an integer"):  # was OverflowError
        bootstrap_auc(s, y, resamples=np.inf)
    with pytest.raises(TypeError, match="mesh must be a trimesh"):  # was AttributeError
        robust_force_closure([[0, 0, -1], [0, 0, 1]], [[0, 0, 1], [0, 0, -1]], 0.5, mesh="box")
    with pytest.raises(TypeError, match="num_edges must be an integer"):  # returned 0.125
        ferrari_canny([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, num_edges=2.5)
    with pytest.raises(ValueError, match="num_edges must be at least 3"):  # returned 0.0
        ferrari_canny([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, num_edges=0)
    with pytest.raises(ValueError, match="successes must be at most n = 3"):  # returned (0, 1)
        wilson_interval(5, 3)
    c, n = [[0.01, 0, 0], [0.01, 0, 0]], [[0, -1.0, 0], [0, 1.0, 0]]
    with pytest.raises(ValueError, match="contacts must be two distinct points"):  # returned NaN
        two_finger_metrics(c, n, 0.5, 0.001, 0.25, [0, 0, 0], samples=10)
    for bad in ([[1, 0, 0], [0, 1, 0]], [[0, 0, 0]]):  # the caller's names, not grasp_map's grasp_normals
        with pytest.raises(ValueError) as err:
            grasp_matrix_measures(bad, [[1, 0, 0]])
        assert "grasp_normals" not in str(err.value) and ("normals" in str(err.value) or "points" in str(err.value))


@pytest.mark.parametrize("call, name", [
    (lambda v: ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], v), "friction_coeffs"),
    (lambda v: ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5, torque_scale=v), "torque_scale"),
    (lambda v: ferrari_canny([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, gamma=v), "gamma"),
    (lambda v: ferrari_canny([[1, 0], [-1, 0]], v, 0.5), "points"),
    (lambda v: robust_force_closure([[-1, 0], [1, 0]], [[1, 0], [-1, 0]], 0.5, sigma_normal=v, samples=5), "sigma_normal"),
    (lambda v: robust_force_closure([[-1, 0], [1, 0]], [[1, 0], [-1, 0]], 0.5, samples=v), "samples"),
    (lambda v: robust_force_closure([[-1, 0], [1, 0]], [[1, 0], [-1, 0]], 0.5, samples=5, seed=v), "seed"),
    (lambda v: gravity_resistance([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 0.5, v, [0, 0, 0]), "mass"),
    (lambda v: grasp_matrix_measures([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], torque_scale=v), "torque_scale"),
])
@pytest.mark.parametrize("value", [None, "0.5", 1 + 2j, np.nan, np.inf, -1.0, True])
def test_bad_values_name_the_argument(call, name, value):
    if value is None and name in ("torque_scale", "gamma"):
        return  # None is their documented default
    if value is True and name in ("friction_coeffs", "points"):
        value = [True, False]
    with pytest.raises((ValueError, TypeError), match=name):
        call(value)


def test_l1_and_edge_size_limits():
    from gradelib.metrics import L1_MAX_POINTS, MAX_EDGES

    rng = np.random.default_rng(12)
    N, P = _random_grasp(rng, L1_MAX_POINTS // 8 + 1, 3)
    with pytest.raises(ValueError, match="L1_MAX_POINTS"):
        ferrari_canny(N, P, 0.8, "L1", 8)
    with pytest.raises(ValueError, match=f"num_edges must be at most {MAX_EDGES}"):
        ferrari_canny(N[:3], P[:3], 0.8, "L1", MAX_EDGES + 1)


def test_robust_force_closure_closure_methods_give_the_same_counts():
    """closure_method picks the batch kernel only: compiled, simplex and auto decide the same draws."""
    a = np.radians([0, 120, 240])
    for z, mu, sn in [(0.0, 0.3, 0.3), (0.01, 0.2, 0.3), (0.005, 0.25, 0.4)]:  # P = 0.44, 0.21, 0.18: mixed verdicts
        P = np.stack([0.03 * np.cos(a), 0.03 * np.sin(a), [z, -z, 0]], axis=1)
        N = -P / np.linalg.norm(P, axis=1, keepdims=True)
        kw = dict(sigma_position=0.002, sigma_normal=sn, sigma_mu=0.1, samples=300, seed=1)
        counts = {m: robust_force_closure(P, N, mu, closure_method=m, **kw)["p"] for m in ("auto", "simplex", "compiled")}
        loop = robust_force_closure(P, N, mu, method="loop", **kw)["p"]
        assert 0.1 < loop < 0.5
        assert counts["auto"] == counts["simplex"] == counts["compiled"] == loop
    with pytest.raises(ValueError, match="closure_method"):
        robust_force_closure(P, N, 0.5, closure_method="fast")


def test_elliptic_edges_lie_on_the_elliptic_cone_inside_the_box():
    """Issue 27: the elliptic soft-finger edges are points of ||(f_t/mu, tau/gamma)|| = f_z, inside the box."""

    rng = np.random.default_rng(5)
    n = rng.normal(size=(2, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p = rng.normal(size=(2, 3)) * 0.03
    mu, gamma, rho = np.array([0.5, 0.8]), 0.002, 1.0
    W = edge_wrenches(n, p, mu, 8, rho, gamma=gamma, torsion="elliptic")
    assert W.shape == (2, 3 * 8 + 2, 6)
    for i in range(2):
        f = W[i, :, :3]
        fz = f @ n[i]
        tau = W[i, :, 3:] - np.cross(p[i], f)  # what is left of the moment: the torsion about n
        np.testing.assert_allclose(np.cross(tau, n[i]), 0, atol=1e-12)
        ft = f - fz[:, None] * n[i]
        radius = np.hypot(np.linalg.norm(ft, axis=1) / mu[i], (tau @ n[i]) / gamma)
        np.testing.assert_allclose(fz, 1.0)
        np.testing.assert_allclose(radius, 1.0)  # on the elliptic cone
    box = edge_wrenches(n, p, mu, 8, rho, gamma=gamma)
    assert box.shape == (2, 16, 6)
    tau_box = np.einsum("ikj,ij->ik", box[..., 3:] - np.cross(p[:, None], box[..., :3]), n)
    assert np.allclose(np.abs(tau_box), gamma)  # the box's corners: full slip force and full spin at once (radius sqrt 2)
    # epsilon: the inscribed elliptic set is inside the box, so its epsilon is never larger; hard (no gamma) below both
    c = np.array([[-0.03, 0.002, 0.0], [0.03, -0.001, 0.001]])
    nn = np.array([[1.0, 0.05, 0.0], [-1.0, 0.0, 0.02]])
    for g in (0.0005, 0.002, 0.01):
        e_box = ferrari_canny(nn, c, 0.5, "L1", 8, 0.05, gamma=g)
        e_ell = ferrari_canny(nn, c, 0.5, "L1", 8, 0.05, gamma=g, torsion="elliptic")
        assert 0 < e_ell < e_box
    with pytest.raises(ValueError, match="torsion"):
        edge_wrenches(n, p, mu, 8, rho, gamma=gamma, torsion="box")


def test_elliptic_epsilon_of_a_pure_twist_is_the_closed_form():
    """Two opposed soft fingers on the x axis: against a pure torque about x only the torsion acts.

    Each finger's torsion is at most gamma f_z (the elliptic cone's pole, an edge of the set, as in the
    box); under L1 (f_z1 + f_z2 <= 1) the largest twist is gamma, i.e. gamma / rho after scaling: the
    support of the wrench set along +tau_x, checked from the edges themselves."""
    n2, p2 = np.array([[1.0, 0, 0], [-1.0, 0, 0]]), np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    for torsion in ("decoupled", "elliptic"):
        W = edge_wrenches(n2, p2, 0.5, 8, 0.05, gamma=0.002, torsion=torsion).reshape(-1, 6)
        assert W[:, 3].max() == pytest.approx(0.002 / 0.05)


def test_robust_force_closure_verdicts_are_its_draws_and_pair_on_a_shared_seed():
    from gradelib.stats import sign_test

    c, n = [[0, 0, -0.02], [0, 0, 0.02]], [[0, 0.1, 1], [0, 0, -1]]
    r = robust_force_closure(c, n, 0.5, sigma_position=0.002, sigma_mu=0.3, samples=500, gamma=0.001, seed=3, verdicts=True)
    assert r["verdicts"].shape == (500,) and r["verdicts"].dtype == bool and r["verdicts"].mean() == r["p"]
    loop = robust_force_closure(c, n, 0.5, sigma_position=0.002, sigma_mu=0.3, samples=500, gamma=0.001, seed=3, method="loop", verdicts=True)
    np.testing.assert_array_equal(loop["verdicts"], r["verdicts"])
    assert "verdicts" not in robust_force_closure(c, n, 0.5, samples=5, gamma=0.001)
    # the same seed: the same friction draws, so a grasp tilted further fails on a superset of the draws
    worse = robust_force_closure(c, [[0, 0.3, 1], [0, 0, -1]], 0.5, sigma_position=0.0, sigma_mu=0.3, samples=500, gamma=0.001, seed=3,
                                 verdicts=True)
    better = robust_force_closure(c, n, 0.5, sigma_position=0.0, sigma_mu=0.3, samples=500, gamma=0.001, seed=3, verdicts=True)
    assert np.all(better["verdicts"] >= worse["verdicts"]) and better["p"] > worse["p"]
    s = sign_test(worse["verdicts"].astype(float), better["verdicts"].astype(float), lower_is_better=False)
    assert s["baseline_better"] == 0 and s["new_better"] == int(np.sum(better["verdicts"] & ~worse["verdicts"])) == 19
    assert s["p"] == pytest.approx(2 * 0.5**19)  # exact McNemar: 19 discordant draws, all one way
    with pytest.raises(TypeError, match="verdicts"):
        robust_force_closure(c, n, 0.5, samples=5, gamma=0.001, verdicts="yes")

