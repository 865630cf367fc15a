"""gradelib.closure against hand derivations, closed forms and a convex-hull second method."""

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from gradelib.checks import CUBE7, TRIANGLE, square_grasp
import itertools

from scipy.optimize import linprog

from gradelib.closure import (
    balance_wrench,
    cone_edges,
    form_closure_program,
    form_closure_program_batch,
    grasp_wrench_matrix,
    grasp_wrench_matrix_batch,
    is_in_force_closure,
    is_in_force_closure_batch,
    is_in_form_closure,
    minimum_friction,
    pyramid_friction,
    two_contact_force_closure,
)
from gradelib.geometry import contact_frame, cross_matrix, flip_torque, reference_shift, rotation_2d
from gradelib.planar import region_centroid

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def hull_margin(F):
    """Signed radius of the largest ball about 0 inside conv(normalised columns) (Qhull).

    Positive exactly when the columns positively span R^n (0 interior to their hull): a second
    method, independent of the LP.
    """
    W = (F / np.linalg.norm(F, axis=0)).T
    try:
        hull = ConvexHull(W)
    except QhullError:  # flat hull: 0 is not interior
        return -1.0
    return float(np.min(-hull.equations[:, -1]))


def random_grasp(rng, M, d, mu_max=1.0):
    points = rng.normal(size=(M, d))
    forces = -points + 0.7 * rng.normal(size=(M, d))
    return forces, points, rng.uniform(0.0, mu_max, M)


# ------------------------------------------------------------------ cone edges
def test_cone_edges_planar_hand_values():
    np.testing.assert_allclose(cone_edges([0.0, 2.0], 0.5), [[1.0, 2.0], [-1.0, 2.0]])
    np.testing.assert_array_equal(cone_edges([0.0, 0.0, 3.0], 0.0), [[0.0, 0.0, 3.0]])


@pytest.mark.parametrize("m", [3, 4, 8, 16])
def test_cone_edges_spatial_on_cone_and_inscribed(m):
    f = np.array([1.0, -2.0, 0.5])
    mu = 0.7
    E = cone_edges(f, mu, num_edges=m)
    n = f / np.linalg.norm(f)
    normal = E @ n
    tangential = np.linalg.norm(E - normal[:, None] * n, axis=1)
    np.testing.assert_allclose(normal, np.linalg.norm(f))
    np.testing.assert_allclose(tangential, mu * np.linalg.norm(f))
    np.testing.assert_allclose(E.mean(axis=0), f, atol=1e-12)
    # worst direction: the inscribed polygon's inradius is mu cos(pi/m) |f|
    T = contact_frame(f)
    tang2d = (E - f) @ T[:, :2]
    angles = np.linspace(0, 2 * np.pi, 2881)  # 0.125 degree steps hit every edge midpoint
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    # support of the polygon in direction u = max over vertices of u . v
    support = (dirs @ tang2d.T).max(axis=1)
    assert np.isclose(support.min(), mu * np.linalg.norm(f) * np.cos(np.pi / m), rtol=1e-4)


def test_pyramid_losses_quoted_in_lesson_01():
    """29%, 7.6%, 1.9%: the worst-direction friction of gradelib's pyramids, brute force."""
    angles = np.linspace(0, 2 * np.pi, 2881)
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    losses = []
    for m in (4, 8, 16):
        E = cone_edges([0.0, 0.0, 1.0], 1.0, num_edges=m)
        tangential = E[:, :2] @ contact_frame([0.0, 0.0, 1.0])[:2, :2]
        losses.append(1 - (dirs @ tangential.T).max(axis=1).min())
    np.testing.assert_allclose(np.round(losses, 3), [0.293, 0.076, 0.019])


@pytest.mark.parametrize(
    "args, match",
    [(([0.0, 0.0], 0.5), "f must not contain zero"), (([0.0, 1.0], -0.1), "mu must be non-negative"),
     (([0.0, 1.0, 0.0, 0.0], 0.1), "f must have vectors"), (([0.0, 0.0, 1.0], 0.3, 2), "num_edges")],
)
def test_cone_edges_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        cone_edges(*args)


# ------------------------------------------------------------------ form closure
def test_form_closure_program_small_cases():
    assert form_closure_program([[1.0, -1.0]])
    assert not form_closure_program([[1.0, 0.0], [0.0, 1.0]])
    # LP feasible but rank deficient
    assert not form_closure_program([[1.0, -1.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match="F must be a 2-D"):
        form_closure_program([1.0, 2.0])


def test_triangle_subsets_hand_derived():
    """Lesson 02: the homework's triangle, derived by hand with centres of rotation.

    Lines of the normals: L1 y = 1, L2 x = -1, L3 y = x + 4, L4 y = x - 4, L5 through (4, -2)
    along n5 = (-s, c), s = sin 22.5, c = cos 22.5. A + CoR must lie left of every directed line.
    * without 1: v = (-1, 0) has v . n >= 0 for 2, 3, 4, 5, a free translation.
    * without 3: the - region y <= 1, x >= -1, y >= x - 4, s (y + 2) + c (x - 4) >= 0 is the triangle
      (5, 1), (2.757, 1), (3.414, -0.586); its centroid (3.724, 0.471) is interior (test_planar),
      while (5, 1) is a vertex, on L1 and L4.
    * without 4: the + region y >= 1, x <= -1, y <= x + 4 is the triangle (-1, 1), (-3, 1), (-1, 3),
      centroid (-5/3, 5/3); (-1, 1) is a vertex, on L1 and L2.
    * without 2: + needs y >= 1 and y <= x - 4, so x >= 5, but then L5 fails; - needs x <= -3, and L5
      fails again; n1, n3, n5 positively span the plane, so no translation: closure.
    * without 5: + needs y >= 1, x <= -1, y <= x - 4 (empty); - needs x >= -1, y <= 1, y >= x + 4
      (empty); n1, n2, n3 positively span: closure.
    """
    n, p = TRIANGLE["normals"], TRIANGLE["points"]
    assert is_in_form_closure(n, p)
    verdicts = {drop + 1: is_in_form_closure(np.delete(n, drop, 0), np.delete(p, drop, 0)) for drop in range(5)}
    assert verdicts == {1: False, 2: True, 3: False, 4: False, 5: True}


def test_cube_seven_and_six():
    assert is_in_form_closure(CUBE7["normals"], CUBE7["points"])
    for drop in range(7):
        assert not is_in_form_closure(np.delete(CUBE7["normals"], drop, 0), np.delete(CUBE7["points"], drop, 0))


def test_form_closure_matches_convex_hull_on_random_grasps():
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(300):
        d = rng.choice([2, 3])
        M = rng.integers(4, 9) if d == 2 else rng.integers(7, 12)
        normals, points, _ = random_grasp(rng, M, d)
        F = grasp_wrench_matrix(normals, points)
        margin = hull_margin(F)
        if abs(margin) < 1e-7:
            continue
        assert is_in_form_closure(normals, points) == (margin > 0)
        agree += 1
    assert agree > 280


# ------------------------------------------------------------------ force closure
def test_square_minimum_friction_is_c_over_h():
    """Lesson 03: mu_min = c / h, strictly (the boundary is not closure)."""
    for h, c in [(0.5, 0.25), (0.8, 0.2), (0.3, 0.45)]:
        forces, points = square_grasp(h, c)
        mu_min = c / h
        assert not is_in_force_closure(forces, points, [mu_min, 0, 0])
        assert is_in_force_closure(forces, points, [mu_min * 1.001, 0, 0])
        assert not is_in_force_closure(forces, points, [mu_min * 0.999, 0, 0])
    forces, points = square_grasp(0.5, -0.25)  # f2 left of the centre line: never
    assert not is_in_force_closure(forces, points, [10.0, 0, 0])


# ------------------------------------------------------------------ friction along a direction
def _pyramid_lp(theta, mu, m, measure):
    """Second method: an LP over the pyramid edges of cone_edges (unit normal force).

    radial: max s with s u + n = sum lambda_j e_j, lambda >= 0 (s u is the friction of a force
    of the pyramid); support: max u . (sum lambda_j e_j)_t with sum lambda_j e_j . n = 1.
    """
    E = cone_edges([0.0, 0.0, 1.0], mu, num_edges=m)  # contact frame of +z is the identity
    u = np.array([np.cos(theta), np.sin(theta)])
    if measure == "radial":
        A = np.zeros((3, m + 1))
        A[:2, 0], A[:, 1:] = u, -E.T
        res = linprog(np.r_[-1.0, np.zeros(m)], A_eq=A, b_eq=[0.0, 0.0, -1.0], bounds=(0, None), method="highs")
        return res.x[0]
    res = linprog(-(E[:, :2] @ u), A_eq=E[:, 2][None], b_eq=[1.0], bounds=(0, None), method="highs")
    return -res.fun


@pytest.mark.parametrize("m", [3, 4, 6, 8, 16])
def test_pyramid_friction_closed_forms_and_lp(m):
    mu = 0.7
    rng = np.random.default_rng(m)
    theta = np.r_[rng.uniform(-np.pi, 3 * np.pi, 40), 2 * np.pi * np.arange(m) / m, (2 * np.arange(m) + 1) * np.pi / m]
    radial = pyramid_friction(theta, mu, m)
    support = pyramid_friction(theta, mu, m, measure="support")
    # closed forms: phi = angle from the nearest side midpoint, psi = angle from the nearest edge
    phi = np.mod(theta, 2 * np.pi / m) - np.pi / m
    psi = np.abs(np.mod(theta + np.pi / m, 2 * np.pi / m) - np.pi / m)
    np.testing.assert_allclose(radial, mu * np.cos(np.pi / m) / np.cos(phi), rtol=1e-12)
    np.testing.assert_allclose(support, mu * np.cos(psi), rtol=1e-12)
    np.testing.assert_allclose(radial, [_pyramid_lp(t, mu, m, "radial") for t in theta], rtol=1e-7)
    np.testing.assert_allclose(support, [_pyramid_lp(t, mu, m, "support") for t in theta], rtol=1e-7)
    assert np.all(radial <= support + 1e-12)
    assert np.isclose(radial.min(), mu * np.cos(np.pi / m)) and np.isclose(support.min(), mu * np.cos(np.pi / m))


def test_pyramid_friction_quoted_in_lesson_01():
    """m = 4 at 22.5 degrees: along u 0.765 mu, support 0.924 mu (they differ: the old text used h)."""
    a = np.deg2rad(22.5)
    assert round(float(pyramid_friction(a, 1.0, 4)), 3) == 0.765
    assert round(float(pyramid_friction(a, 1.0, 4, measure="support")), 3) == 0.924
    assert np.isclose(_pyramid_lp(a, 1.0, 4, "radial"), np.cos(np.pi / 4) / np.cos(a))
    with pytest.raises(ValueError, match="measure must be"):
        pyramid_friction(a, 1.0, 4, measure="width")
    with pytest.raises(ValueError, match="mu must be non-negative"):
        pyramid_friction(a, -1.0, 4)


# ------------------------------------------------------------------ f x p instead of p x f
def test_flipped_torque_keeps_every_closure_verdict():
    """Lesson 01: D = diag(1, 1, -1) is invertible, so f x p changes no verdict (a count)."""
    n, p = TRIANGLE["normals"], TRIANGLE["points"]
    subsets = [list(s) for r in range(2, 6) for s in itertools.combinations(range(5), r)]
    assert len(subsets) == 26
    for s in subsets:
        F = grasp_wrench_matrix(n[s], p[s])
        assert form_closure_program(flip_torque(F.T).T) == form_closure_program(F) == is_in_form_closure(n[s], p[s])
    rng = np.random.default_rng(11)
    both = set()
    for M, d, friction in [(3, 2, True), (5, 2, False), (3, 3, True), (8, 3, False)]:
        P = rng.normal(size=(250, M, d))
        N = -P + 0.7 * rng.normal(size=P.shape)
        mus = rng.uniform(0, 1, (250, M)) if friction else np.zeros((250, M))
        F = grasp_wrench_matrix_batch(N, P, mus)
        right = form_closure_program_batch(F)
        np.testing.assert_array_equal(form_closure_program_batch(flip_torque(F.swapaxes(1, 2)).swapaxes(1, 2)), right)
        np.testing.assert_array_equal(right[:25], [is_in_force_closure(N[i], P[i], mus[i]) for i in range(25)])
        both |= set(right.tolist())
    assert both == {True, False}


def test_flipped_torque_breaks_balance_and_cor_labels():
    """What f x p does break: the balance of a given wrench (residual 2 tau) and the CoR signs."""
    F = grasp_wrench_matrix(TRIANGLE["normals"], TRIANGLE["points"])
    for w in ([0.0, 0.0, 1.0], [0.3, -0.2, 0.5]):
        w = np.array(w)
        k = balance_wrench(F, w)
        assert np.all(k >= -1e-12) and np.allclose(F @ k + w, 0, atol=1e-9)
        k_wrong = balance_wrench(flip_torque(F.T).T, w)
        np.testing.assert_allclose(F @ k_wrong + w, [0, 0, 2 * w[2]], atol=1e-9)
    keep = [0, 1, 3, 4]
    W = grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep])
    minus = region_centroid(W, -1)
    assert region_centroid(W, +1) is None and region_centroid(flip_torque(W.T).T, -1) is None
    np.testing.assert_allclose(region_centroid(flip_torque(W.T).T, +1), -minus)


def test_balance_wrench_infeasible_and_bad_input():
    opposed = [[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]]
    assert balance_wrench(opposed, [0.0, 0.0, 1.0]) is None
    np.testing.assert_allclose(balance_wrench(opposed, [-2.0, 0.0, 0.0]), [2.0, 0.0])
    with pytest.raises(ValueError, match="w must have shape"):
        balance_wrench(opposed, [0.0, 1.0])
    with pytest.raises(ValueError, match="F must be a 2-D"):
        balance_wrench([1.0, 2.0], [0.0])


def test_batch_builders_match_the_single_ones():
    rng = np.random.default_rng(12)
    for d, M in ((2, 4), (3, 3)):
        P = rng.normal(size=(30, M, d))
        N = -P + 0.7 * rng.normal(size=P.shape)
        mus = rng.uniform(0, 1, (30, M)) * (rng.random((30, M)) < 0.7)
        F = grasp_wrench_matrix_batch(N, P, mus)
        assert F.shape == (30, 3 if d == 2 else 6, M * (2 if d == 2 else 4))
        singles = [form_closure_program(grasp_wrench_matrix(N[i], P[i], mus[i])) for i in range(30)]
        np.testing.assert_array_equal(form_closure_program_batch(F), singles)
    assert form_closure_program_batch(np.zeros((0, 3, 4))).shape == (0,)
    with pytest.raises(ValueError, match="F must have shape"):
        form_closure_program_batch(np.ones((3, 4)))


# ------------------------------------------------------------------ minimum friction, reference point
def test_minimum_friction_bisection():
    assert minimum_friction(lambda mu: True) == 0.0
    assert minimum_friction(lambda mu: False) == np.inf
    assert np.isclose(minimum_friction(lambda mu: mu > 0.37), 0.37, atol=1e-10)
    with pytest.raises(TypeError, match="closure_at must be callable"):
        minimum_friction(0.5)


@pytest.mark.parametrize("h, c, a", [(0.5, 0.25, 0.0), (0.8, 0.2, 0.0), (0.3, 0.45, 0.0), (0.5, 0.4, 0.1), (0.8, 0.2, -0.3)])
def test_square_threshold_is_the_same_about_f1_and_about_the_centre(h, c, a):
    """Lesson 03: moving the reference point is invertible (reference_shift), so the threshold
    (c - a) / h (closed form) is found by bisection about f1's origin and about the centre alike.
    form_closure_program is used directly: is_in_force_closure would re-centre the points itself."""
    forces, points = square_grasp(h, c, a)
    centre = np.array([0.0, 0.5])

    def about(q):
        return lambda mu: form_closure_program(grasp_wrench_matrix(forces, points - q, [mu, 0, 0]))

    at_f1, at_centre = minimum_friction(about(np.zeros(2))), minimum_friction(about(centre))
    np.testing.assert_allclose([at_f1, at_centre], (c - a) / h, rtol=1e-7)
    F = grasp_wrench_matrix(forces, points, [0.3, 0, 0])
    np.testing.assert_allclose(reference_shift(centre) @ F, grasp_wrench_matrix(forces, points - centre, [0.3, 0, 0]), atol=1e-12)
    assert np.isclose(minimum_friction(lambda mu: is_in_force_closure(forces, points, [mu, 0, 0])), at_f1, rtol=1e-7)
    never_f, never_p = square_grasp(h, a - 0.05, a)
    assert minimum_friction(lambda mu: is_in_force_closure(never_f, never_p, [mu, 0, 0])) == np.inf


def test_two_hard_contacts_never_force_closure_in_3d():
    rng = np.random.default_rng(6)
    for _ in range(50):
        p = rng.normal(size=(2, 3))
        n = np.array([p[1] - p[0], p[0] - p[1]])  # perfectly antipodal
        assert not is_in_force_closure(n, p, 5.0)
        assert np.linalg.matrix_rank(grasp_wrench_matrix(n, p, 5.0)) <= 5


def test_force_closure_matches_convex_hull_on_random_grasps():
    rng = np.random.default_rng(7)
    checked = positives = 0
    for _ in range(300):
        d = rng.choice([2, 3])
        M = rng.integers(2, 5) if d == 2 else rng.integers(3, 5)
        forces, points, mus = random_grasp(rng, M, d)
        margin = hull_margin(grasp_wrench_matrix(forces, points, mus))
        if abs(margin) < 1e-7:
            continue
        verdict = is_in_force_closure(forces, points, mus)
        assert verdict == (margin > 0)
        checked += 1
        positives += verdict
    assert checked > 280 and 30 < positives < checked - 30


@pytest.mark.parametrize(
    "args, match",
    [
        (([[1, 0], [0, 1]], [[0, 0]], 0.5), "points must have the shape"),
        (([[1, 0], [0, 0]], [[0, 0], [1, 1]], 0.5), "forces must not contain zero"),
        (([[1, 0], [0, 1]], [[0, 0], [1, 1]], -1.0), "friction_coeffs must be non-negative"),
        (([[1, 0], [0, 1]], [[0, 0], [1, 1]], [0.1, 0.2, 0.3]), "friction_coeffs must be a scalar or have shape"),
        (([[1, 0], [0, 1]], [[0, np.inf], [1, 1]], 0.5), "points must be finite"),
        (([[1, 0, 0, 0]], [[0, 0, 0, 0]], 0.5), "forces must have vectors"),
    ],
)
def test_force_closure_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        is_in_force_closure(*args)


# ------------------------------------------------------------------ batch
@pytest.mark.parametrize("d, M", [(3, 3), (3, 4), (2, 3), (2, 2), (2, 5)])
def test_batch_equals_single(d, M):
    rng = np.random.default_rng(10 * d + M)
    N = 300
    forces = np.empty((N, M, d))
    points = rng.normal(size=(N, M, d))
    forces[:] = -points + 0.6 * rng.normal(size=(N, M, d))
    mus = rng.uniform(0.0, 1.0, (N, M)) * (rng.random((N, M)) < 0.85)
    batch = is_in_force_closure_batch(forces, points, mus)
    single = np.array([is_in_force_closure(forces[i], points[i], mus[i]) for i in range(N)])
    np.testing.assert_array_equal(batch, single)
    assert 0 < batch.sum() < N  # both verdicts occur, so the comparison means something


def test_batch_highs_fallback_equals_simplex():
    rng = np.random.default_rng(11)
    points = rng.normal(size=(200, 3, 3))
    forces = -points + 0.4 * rng.normal(size=points.shape)
    mus = rng.uniform(0.2, 1.0, (200, 3))
    fast = is_in_force_closure_batch(forces, points, mus)
    highs = is_in_force_closure_batch(forces, points, mus, max_pivots=0, chunk=64)
    np.testing.assert_array_equal(fast, highs)
    assert fast.any()


def test_batch_shapes_and_errors():
    assert is_in_force_closure_batch(np.zeros((0, 3, 3)) + 1, np.zeros((0, 3, 3)), 0.5).shape == (0,)
    with pytest.raises(ValueError, match="forces must be a 3-D"):
        is_in_force_closure_batch(np.ones((3, 3)), np.ones((3, 3)), 0.5)
    with pytest.raises(ValueError, match="friction_coeffs must be a scalar or have shape"):
        is_in_force_closure_batch(np.ones((2, 3, 3)), np.ones((2, 3, 3)), np.ones(3))


# ------------------------------------------------------------------ two-contact test
def test_two_contact_equals_lp_in_the_plane():
    rng = np.random.default_rng(12)
    P = rng.normal(size=(2000, 2, 2))
    N = -P + 0.8 * rng.normal(size=P.shape)
    MU = rng.uniform(0.0, 1.2, (2000, 2))
    closed = two_contact_force_closure(P, N, MU)
    lp = np.array([is_in_force_closure(N[i], P[i], MU[i]) for i in range(len(P))])
    np.testing.assert_array_equal(closed, lp)
    assert 200 < closed.sum() < 1800


def test_two_contact_cases():
    line = np.array([[-1.0, 0.0], [1.0, 0.0]])
    assert two_contact_force_closure(line, [[1, 0], [-1, 0]], 0.01)  # squeeze
    assert two_contact_force_closure(line, [[-1, 0], [1, 0]], 0.01)  # expand
    assert not two_contact_force_closure(line, [[1, 0], [1, 0]], 0.5)  # both push +x
    assert not two_contact_force_closure(line, [[1, 0], [-1, 0]], 0.0)  # frictionless
    # the line at angle a from the normal: closure iff tan(a) < mu, strictly
    a = 0.4
    n0 = [np.cos(a), np.sin(a)]
    assert two_contact_force_closure(line, [n0, [-1, 0]], np.tan(a) * 1.0001)
    assert not two_contact_force_closure(line, [n0, [-1, 0]], np.tan(a) * 0.9999)
    assert not two_contact_force_closure([[0, 0], [0, 0]], [[1, 0], [-1, 0]], 1.0)  # coincident
    with pytest.raises(ValueError, match="points must have shape"):
        two_contact_force_closure(np.zeros((3, 2)), np.ones((3, 2)), 0.5)


# ------------------------------------------------------------------ properties
def _margin_ok(F):
    return abs(hull_margin(F)) > 1e-4


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([2, 3]), theta=st.floats(-np.pi, np.pi),
       shift=st.lists(st.floats(-3, 3), min_size=3, max_size=3), scale=st.floats(0.05, 20.0))
def test_closure_invariant_under_rigid_motion_and_scaling(seed, d, theta, shift, scale):
    """Planar cones: any rigid motion and scaling. Spatial: the inscribed pyramid's orientation
    follows the world frame (contact_frame), so a rotation may change a pyramid verdict; there
    rotations are tested on frictionless contacts (form closure) and translations with friction."""
    rng = np.random.default_rng(seed)
    M = int(rng.integers(2, 5)) if d == 2 else int(rng.integers(3, 9))
    forces, points, mus = random_grasp(rng, M, d)
    if d == 3 and M >= 7:
        mus = np.zeros(M)
    assume(_margin_ok(grasp_wrench_matrix(forces, points, mus)))
    if d == 2:
        R = rotation_2d(theta)
    elif M >= 7:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        K = cross_matrix(axis)
        R = np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K
    else:
        R = np.eye(3)
    moved_points = scale * points @ R.T + np.asarray(shift[:d])  # rigid motion and uniform scaling
    moved_forces = scale * forces @ R.T
    assert is_in_force_closure(moved_forces, moved_points, mus) == is_in_force_closure(forces, points, mus)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([2, 3]))
def test_adding_a_contact_never_breaks_closure(seed, d):
    rng = np.random.default_rng(seed)
    M = int(rng.integers(3, 5))
    forces, points, mus = random_grasp(rng, M + 1, d)
    assume(_margin_ok(grasp_wrench_matrix(forces[:M], points[:M], mus[:M])))
    if is_in_force_closure(forces[:M], points[:M], mus[:M]):
        assert is_in_force_closure(forces, points, mus)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([2, 3]), mu=st.floats(0.0, 2.0))
def test_form_closure_implies_force_closure(seed, d, mu):
    rng = np.random.default_rng(seed)
    M = 5 if d == 2 else 8
    normals, points, _ = random_grasp(rng, M, d)
    assume(_margin_ok(grasp_wrench_matrix(normals, points)))
    if is_in_form_closure(normals, points):
        assert is_in_force_closure(normals, points, mu)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), d=st.sampled_from([2, 3]))
def test_too_few_frictionless_contacts_never_form_closure(seed, d):
    rng = np.random.default_rng(seed)
    M = 3 if d == 2 else 6
    normals, points, _ = random_grasp(rng, M, d)
    assert not is_in_form_closure(normals, points)


# ------------------------------------------------------------------ review findings: robustness
def test_bisection_near_threshold_never_raises():
    """Close to a closure threshold HiGHS may report status 4; the bounded LP then decides."""
    rng = np.random.default_rng(7)
    P = rng.normal(size=(30, 3, 3))
    N = -P + 0.5 * rng.normal(size=P.shape)
    for forces, points in zip(N, P):
        if not is_in_force_closure(forces, points, 5.0):
            continue
        lo, hi = 0.0, 5.0
        for _ in range(45):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if is_in_force_closure(forces, points, mid) else (mid, hi)
        assert is_in_force_closure(forces, points, hi * (1 + 1e-4))
        assert not is_in_force_closure(forces, points, lo * (1 - 1e-4))


def test_near_threshold_agreement_outside_the_tolerance_band():
    """Batch, single and graphical agree at 1e-4 relative distance from the square's threshold."""
    for h, c in [(0.3, 0.45), (0.5, 0.25), (0.7, 0.1)]:
        forces, points = square_grasp(h, c)
        for factor, expected in [(1 + 1e-4, True), (1 - 1e-4, False)]:
            mus = np.array([c / h * factor, 0.0, 0.0])
            assert is_in_force_closure(forces, points, mus) == expected
            assert is_in_force_closure_batch(forces[None], points[None], mus[None])[0] == expected
            from gradelib.planar import graphical_force_closure

            assert graphical_force_closure(forces, points, mus) == expected


@pytest.mark.parametrize("scale", [1e-8, 1e-4, 1.0, 1e4, 1e6])
def test_verdicts_do_not_depend_on_object_size(scale):
    rng = np.random.default_rng(14)
    P = rng.normal(size=(400, 3, 3))
    N = -P + 0.5 * rng.normal(size=P.shape)
    mus = rng.uniform(0.2, 1.0, (400, 3))
    ref = is_in_force_closure_batch(N, P, mus)
    np.testing.assert_array_equal(is_in_force_closure_batch(N, scale * P + 3.0 * scale, mus), ref)
    single = [is_in_force_closure(N[i], scale * P[i], mus[i]) for i in range(0, 400, 8)]
    np.testing.assert_array_equal(single, ref[::8])


def test_batch_fallback_survives_solver_trouble():
    rng = np.random.default_rng(9)
    P = rng.normal(size=(300, 3, 3))
    N = -P + 0.5 * rng.normal(size=P.shape)
    mus = rng.uniform(0.2, 1.0, (300, 3))
    np.testing.assert_array_equal(is_in_force_closure_batch(N, P, mus, max_pivots=0, chunk=1000), is_in_force_closure_batch(N, P, mus))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: is_in_form_closure([[0, 0], [1, 0]], [[0, 0], [1, 0]]), "normals must not contain zero"),
        (lambda: is_in_force_closure(np.zeros((0, 2)), np.zeros((0, 2)), 0.5), "forces must hold at least one contact"),
        (lambda: cone_edges([0, 0, 1.0], 0.5, num_edges=None), "num_edges"),
        (lambda: cone_edges([0, 0, 1.0], 0.5, num_edges=np.inf), "num_edges"),
        (lambda: is_in_force_closure_batch(np.ones((2, 3, 3)), np.ones((2, 3, 3)), 0.5, chunk=0), "chunk must be"),
        (lambda: form_closure_program(np.zeros((0, 3))), "F must be a 2-D"),
    ],
)
def test_more_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------ compiled batch kernel (issue 17)
from gradelib import closure as closure_module  # noqa: E402


def mixed_batch(rng, N, M, d):
    points = rng.normal(size=(N, M, d))
    forces = -points + 0.6 * rng.normal(size=(N, M, d))
    mus = rng.uniform(0.0, 1.0, (N, M)) * (rng.random((N, M)) < 0.85)  # some frictionless contacts
    return forces, points, mus


@pytest.mark.parametrize("d, M", [(3, 3), (3, 4), (3, 6), (2, 3), (2, 5)])
def test_compiled_batch_equals_the_numpy_simplex_and_the_single_lp(d, M):
    rng = np.random.default_rng(100 + 10 * d + M)
    forces, points, mus = mixed_batch(rng, 1500, M, d)
    compiled = is_in_force_closure_batch(forces, points, mus, method="compiled")
    simplex = is_in_force_closure_batch(forces, points, mus, method="simplex")
    np.testing.assert_array_equal(compiled, simplex)
    single = [is_in_force_closure(forces[i], points[i], mus[i]) for i in range(0, 1500, 15)]
    np.testing.assert_array_equal(compiled[::15], single)
    assert 0 < compiled.sum() < len(compiled)
    # the kernel builds the very matrices of grasp_wrench_matrix_batch, bit for bit
    f, p, m, k = closure_module._batch_contacts(forces, points, mus, 4)
    p = closure_module._normalised_points(p)
    np.testing.assert_array_equal(closure_module._wrench_columns_compiled(f, p, m, k), grasp_wrench_matrix_batch(f, p, m, k))


def test_compiled_form_closure_batch_and_highs_fallback_equal_the_reference():
    rng = np.random.default_rng(101)
    forces, points, mus = mixed_batch(rng, 400, 4, 3)
    F = grasp_wrench_matrix_batch(forces, points, mus)
    reference = form_closure_program_batch(F, method="simplex")
    np.testing.assert_array_equal(form_closure_program_batch(F, method="compiled"), reference)
    # max_pivots=0 hands every grasp that is not optimal at the start to HiGHS
    np.testing.assert_array_equal(form_closure_program_batch(F, max_pivots=0, chunk=64, method="compiled"), reference)
    assert 0 < reference.sum() < len(reference)


def test_compiled_kernel_sends_rank_deficient_feasible_grasps_to_the_reference():
    """Two hard contacts in 3-D: phase 1 finds F k = 0, k >= 1 (the columns positively span a 5-D
    subspace), but the rank is 5, so the QR ratio is ~0 and the reference (SVD) says not closure."""
    rng = np.random.default_rng(102)
    p = rng.normal(size=(50, 2, 3))
    n = -p + 0.05 * rng.normal(size=p.shape)
    mus = np.full((50, 2), 1.5)
    f, pts, m, k = closure_module._batch_contacts(n, p, mus, 4)
    F = closure_module._wrench_columns_compiled(f, closure_module._normalised_points(pts), m, k)
    feasible, finished = np.zeros(50, bool), np.zeros(50, bool)
    closure_module._kernels()["simplex"](F, 60, 1e-9, feasible, finished, np.zeros(50, np.int64))
    check = np.flatnonzero(feasible & finished)
    assert check.size > 10  # phase 1 alone would say closure for these
    ratios = np.zeros(check.size)
    closure_module._kernels()["rank"](F, check, ratios)
    assert ratios.max() < 1e-12
    assert not is_in_force_closure_batch(n, p, mus, method="compiled").any()
    # and a full-rank matrix: the ratio is |R_66| / |R_11| of a pivoted QR, within the SVD's bounds
    G = rng.normal(size=(1, 6, 12))
    ratio = np.zeros(1)
    closure_module._kernels()["rank"](G, np.array([0]), ratio)
    s = np.linalg.svd(G[0], compute_uv=False)
    assert s[-1] / s[0] / 3 <= ratio[0] <= 21 * s[-1] / np.linalg.norm(G[0], axis=1).max()


def test_kernel_loops_in_plain_python_match_the_numpy_simplex():
    """The kernel's source run uncompiled (no numba): the same feasible/finished flags as _phase_one_simplex."""
    rng = np.random.default_rng(103)
    forces, points, mus = mixed_batch(rng, 40, 3, 3)
    F = grasp_wrench_matrix_batch(forces, points, mus)
    feasible, finished = np.zeros(40, bool), np.zeros(40, bool)
    closure_module._phase_one_loops(F, 60, 1e-9, feasible, finished, np.zeros(40, np.int64))
    ref_feasible, ref_finished = closure_module._phase_one_simplex(F, max_pivots=60)
    np.testing.assert_array_equal(finished, ref_finished)
    np.testing.assert_array_equal(feasible, ref_feasible)


def test_batch_method_choice_and_bad_options(monkeypatch):
    forces, points, mus = mixed_batch(np.random.default_rng(104), 5, 3, 3)
    for bad, match in [("fast", "method must be one of"), (None, "method must be one of")]:
        with pytest.raises(ValueError, match=match):
            is_in_force_closure_batch(forces, points, mus, method=bad)
    with pytest.raises(TypeError, match="max_pivots must be an integer"):
        is_in_force_closure_batch(forces, points, mus, max_pivots=2.5)
    with pytest.raises(ValueError, match="max_pivots must be at most"):
        is_in_force_closure_batch(forces, points, mus, max_pivots=10**9)
    monkeypatch.setattr(closure_module, "_KERNELS", {})
    assert closure_module._use_compiled("auto")  # the default reaches the compiled kernel whenever numba is installed
    assert not closure_module._use_compiled("simplex")
    monkeypatch.setattr(closure_module, "_numba_installed", lambda: False)
    assert not closure_module._use_compiled("auto")  # the student wheel without the scale extra: the numpy simplex
    with pytest.raises(ValueError, match="needs numba"):
        is_in_force_closure_batch(forces, points, mus, method="compiled")


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e200, 1e300])
def test_verdicts_at_the_ends_of_the_float_range(scale):
    """Issue 18: points at 1e300 overflowed the RMS radius (every grasp 'not closure'); forces at 1e300 named an internal `f`."""
    rng = np.random.default_rng(105)
    P = rng.normal(size=(60, 3, 3))
    N = -P + 0.5 * rng.normal(size=P.shape)
    mus = rng.uniform(0.2, 1.0, (60, 3))
    ref = is_in_force_closure_batch(N, P, mus, method="simplex")
    assert 0 < ref.sum() < 60
    np.testing.assert_array_equal(is_in_force_closure_batch(N, scale * P, mus, method="simplex"), ref)
    np.testing.assert_array_equal(is_in_force_closure_batch(N, scale * P, mus, method="compiled"), ref)
    np.testing.assert_array_equal(is_in_force_closure_batch(scale * N, P, mus), ref)
    np.testing.assert_array_equal([is_in_force_closure(scale * N[i], scale * P[i], mus[i]) for i in range(0, 60, 6)], ref[::6])


def test_bad_input_names_the_callers_argument():
    with pytest.raises(ValueError, match="^forces must be finite"):
        is_in_force_closure([[np.inf, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5)
    with pytest.raises(TypeError, match="friction_coeffs must be real"):
        is_in_force_closure([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5 + 1j)
    with pytest.raises(TypeError, match="num_edges must be an integer"):
        is_in_force_closure_batch(np.ones((2, 3, 3)), np.ones((2, 3, 3)), 0.5, num_edges=True)
    with pytest.raises(ValueError, match="num_edges must be at most"):
        cone_edges([0.0, 0.0, 1.0], 0.5, num_edges=10**7)
    with pytest.raises(ValueError, match="measure must be one of"):
        pyramid_friction(0.1, 0.5, measure="area")
    with pytest.raises(ValueError, match="rtol must be finite"):
        minimum_friction(lambda mu: mu > 0.3, rtol=np.nan)
    with pytest.raises(ValueError, match="mu_max must be positive"):
        minimum_friction(lambda mu: mu > 0.3, mu_max=0.0)
    with pytest.raises(TypeError, match="names must be"):
        grasp_wrench_matrix([[1.0, 0.0]], [[0.0, 0.0]], names="forces")
