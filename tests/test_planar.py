"""The graphical planar method against the LP and against hand-drawn regions."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from gradelib.checks import TRIANGLE, square_grasp
from gradelib.closure import grasp_wrench_matrix, is_in_force_closure, is_in_force_closure_batch, is_in_form_closure
from gradelib.planar import (
    feasible_cor_regions,
    graphical_force_closure,
    graphical_form_closure,
    is_inward_normal_at_vertex,
    plot_cor_regions,
    region_centroid,
    region_polygon,
    rotation_power,
    vertex_inward_normals,
)


def test_graphical_equals_lp_on_thousands_of_random_grasps():
    """2,500 random planar grasps (2-6 contacts, 30% frictionless): the graphical verdicts equal the LP's.

    The LP verdicts come from the batch simplex, grouped by contact count (its verdicts equal the
    single-call HiGHS LP's: tests/test_closure.py); form closure is the LP with every contact
    frictionless. The first 200 grasps are also checked against the single-call LPs.
    """
    rng = np.random.default_rng(20)
    grasps = []
    for _ in range(2500):
        M = int(rng.integers(2, 7))
        points = rng.normal(size=(M, 2))
        forces = -points + 0.8 * rng.normal(size=(M, 2))
        mus = rng.uniform(0, 1, M) * (rng.random(M) < 0.7)
        grasps.append((forces, points, mus))
    lp_force, lp_form = np.zeros(len(grasps), bool), np.zeros(len(grasps), bool)
    for M in range(2, 7):
        idx = [i for i, g in enumerate(grasps) if len(g[1]) == M]
        F, P, MU = (np.array([grasps[i][k] for i in idx]) for k in range(3))
        lp_force[idx] = is_in_force_closure_batch(F, P, MU, method="simplex")
        lp_form[idx] = is_in_force_closure_batch(F, P, np.zeros_like(MU), method="simplex")
    for i, (forces, points, mus) in enumerate(grasps):
        assert graphical_force_closure(forces, points, mus) == lp_force[i], i
        assert graphical_form_closure(forces, points) == lp_form[i], i
        if i < 200:
            assert is_in_force_closure(forces, points, mus) == lp_force[i], i
            assert is_in_form_closure(forces, points) == lp_form[i], i
    assert 300 < lp_force.sum() < 2200 and 50 < lp_form.sum() < lp_force.sum()


def test_single_contact_regions_by_hand():
    # one finger at the origin pushing +y: + CoRs left of the upward line (x <= 0), - CoRs right
    W = grasp_wrench_matrix([[0.0, 1.0]], [[0.0, 0.0]])
    plus = region_polygon(W, +1, (-1, 1, -1, 1))
    minus = region_polygon(W, -1, (-1, 1, -1, 1))
    assert np.all(plus[:, 0] <= 1e-12) and np.isclose(plus[:, 0].min(), -1)
    assert np.all(minus[:, 0] >= -1e-12) and np.isclose(minus[:, 0].max(), 1)


def test_triangle_without_finger_3_has_the_derived_minus_region():
    keep = [0, 1, 3, 4]
    W = grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep])
    r = feasible_cor_regions(W)
    assert not r.closure and len(r.plus) == 0 and len(r.translations) == 0
    # hand derivation (test_closure): the - region is a triangle with the vertex (5, 1)
    poly = region_polygon(W, -1, (-10, 10, -10, 10))
    from matplotlib.path import Path

    centre = region_centroid(W, -1)
    assert Path(poly).contains_point(centre) and np.all(rotation_power(W, centre, -1) > 0.1)
    for c in r.minus:  # every vertex lies on the closed - side of every line, on two of them
        assert np.all(rotation_power(W, c, -1) >= -1e-9)
        assert np.sum(np.isclose(rotation_power(W, c, -1), 0, atol=1e-9)) == 2
    assert any(np.allclose(c, [5.0, 1.0]) for c in r.minus)  # lesson 02's old example was a vertex


@pytest.mark.parametrize("drop, sign", [(3, -1), (4, +1)])
def test_region_centroid_by_clipping_and_by_sampling(drop, sign):
    """Lesson 02's interior points: exact vertices' centroid == clipped box polygon's == Monte Carlo."""
    keep = [i for i in range(5) if i != drop - 1]
    W = grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep])
    centre = region_centroid(W, sign)
    clipped = region_polygon(W, sign, (-20, 20, -20, 20))  # Sutherland-Hodgman, not the pair vertices
    x, y = clipped[:, 0], clipped[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    by_clip = np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (3 * cross.sum())
    np.testing.assert_allclose(centre, by_clip, atol=1e-9)
    rng = np.random.default_rng(drop)
    pts = rng.uniform(-6, 8, size=(400_000, 2))
    inside = np.all(sign * (W[2] - (pts[:, :1] * W[1] - pts[:, 1:] * W[0])) >= 0, axis=1)
    np.testing.assert_allclose(pts[inside].mean(axis=0), centre, atol=0.02)
    expected = {3: [3.724, 0.471], 4: [-5 / 3, 5 / 3]}[drop]
    np.testing.assert_allclose(centre, expected, atol=5e-4)
    assert np.all(rotation_power(W, centre, sign) > 0)
    assert region_centroid(W, -sign) is None


def test_region_centroid_unbounded_needs_a_box():
    keep = [1, 2, 3, 4]  # finger 1 removed: a translation is feasible, the regions are unbounded
    W = grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep])
    sign = 1 if len(feasible_cor_regions(W).plus) else -1
    with pytest.raises(ValueError, match="unbounded"):
        region_centroid(W, sign)
    c = region_centroid(W, sign, box=(-10, 10, -10, 10))
    assert c is not None and np.all(rotation_power(W, c, sign) > 0)
    with pytest.raises(ValueError, match="sign must be"):
        region_centroid(W, 2)


def test_rotation_power_by_hand():
    # finger at the origin pushing +y: a + rotation about (-1, 0) moves the origin with v = z x (0 - c) = (0, 1)
    W = grasp_wrench_matrix([[0.0, 1.0]], [[0.0, 0.0]])
    np.testing.assert_allclose(rotation_power(W, [-1.0, 0.0], +1), [1.0])
    np.testing.assert_allclose(rotation_power(W, [2.0, 5.0], -1), [2.0])
    with pytest.raises(ValueError, match="centre must have shape"):
        rotation_power(W, [0.0, 0.0, 1.0], 1)


def test_vertex_normal_cone_decides_the_homeworks_normal_5():
    """Lesson 02: of the four directions 22.5 degrees from the vertical, only (-sin, cos) is a
    normal of the triangle at (4, -2). Second method: the angle interval [90, 225] degrees."""
    V = TRIANGLE["vertices"]
    np.testing.assert_allclose(vertex_inward_normals(V, 2), [[-1 / np.sqrt(2), -1 / np.sqrt(2)], [0.0, 1.0]], atol=1e-12)
    np.testing.assert_allclose(vertex_inward_normals(V[::-1], 0), vertex_inward_normals(V, 2)[::-1], atol=1e-12)  # orientation
    s, c = np.sin(np.pi / 8), np.cos(np.pi / 8)
    readings = [(-s, c), (s, c), (-s, -c), (s, -c)]
    verdicts = [is_inward_normal_at_vertex(V, 2, n) for n in readings]
    assert verdicts == [True, False, False, False]
    angles = np.degrees(np.arctan2([n[1] for n in readings], [n[0] for n in readings])) % 360
    assert verdicts == [bool(90 <= a <= 225) for a in angles]
    np.testing.assert_allclose(TRIANGLE["normals"][4], readings[0])
    for k in range(3):  # every edge normal is in its own vertex cones
        for n in vertex_inward_normals(V, k):
            assert is_inward_normal_at_vertex(V, k, n)
    with pytest.raises(ValueError, match="enclose an area"):
        vertex_inward_normals([[0, 0], [1, 0], [2, 0]], 1)
    with pytest.raises(ValueError, match="k must be"):
        vertex_inward_normals(V, 3)


def test_translation_detected_as_cor_at_infinity():
    keep = [1, 2, 3, 4]  # finger 1 removed: free translation along -x
    r = feasible_cor_regions(grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep]))
    assert len(r.translations) >= 1
    for v in r.translations:
        assert np.all(TRIANGLE["normals"][keep] @ v >= -1e-9)


def test_square_moment_labels_switch_at_c_over_h():
    forces, points = square_grasp(0.5, 0.25)
    assert not graphical_force_closure(forces, points, [0.5, 0, 0])  # boundary: a single point remains
    assert graphical_force_closure(forces, points, [0.51, 0, 0])
    r = feasible_cor_regions(grasp_wrench_matrix(forces, points, [0.5, 0, 0]))
    labelled = np.concatenate([r.plus, r.minus])
    assert any(np.allclose(c, [0.25, 0.5]) for c in labelled)  # the point (c, h) where f2 and f3 meet


def test_rank_deficient_regions():
    r = feasible_cor_regions([[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]])
    assert not r.full_rank and not r.closure


def test_bad_input():
    with pytest.raises(ValueError, match="wrenches must have shape"):
        feasible_cor_regions(np.ones((6, 3)))
    with pytest.raises(ValueError, match="forces must have shape"):
        graphical_force_closure(np.ones((3, 3)), np.ones((3, 3)), 0.1)
    with pytest.raises(ValueError, match="sign must be"):
        region_polygon(np.ones((3, 2)), 0, (0, 1, 0, 1))


def test_plot_returns_what_it_draws():
    fig, ax = plt.subplots()
    r = plot_cor_regions(ax, TRIANGLE["normals"], TRIANGLE["points"], outline=TRIANGLE["vertices"], title="all five")
    assert r.closure and ax.get_title() == "all five: closure"
    plt.close(fig)


# ------------------------------------------------------------------ scale (issue 18)
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def well_separated(forces, points, mus):
    """The LP's verdict does not move when every friction coefficient moves by 1e-4 (relative) or the normals turn by 1e-4 rad."""
    verdict = is_in_force_closure(forces, points, mus)
    turn = np.array([[1.0, -1e-4], [1e-4, 1.0]])
    for f, m in ((forces, mus * (1 + 1e-4)), (forces, mus * (1 - 1e-4)), (forces @ turn.T, mus), (forces @ turn, mus)):
        if is_in_force_closure(f, points, m) != verdict:
            return None
    return verdict


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(seed=st.integers(0, 10**6), M=st.integers(3, 5), log_shift=st.floats(0, 6), log_scale=st.floats(-6, 6),
       frictionless=st.booleans())
def test_property_graphical_method_agrees_with_the_lp_far_from_the_origin(seed, M, log_shift, log_scale, frictionless):
    """Issue 18: the graphical method disagreed with the LP on grasps translated by 1e4 (10 of 400), 1e5 (114),
    1e6 (116). Translated to 1e6 and scaled by 1e-6..1e6, a well-separated grasp keeps its verdict by both."""
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(M, 2))
    forces = -points + 0.5 * rng.normal(size=(M, 2))
    mus = np.zeros(M) if frictionless else rng.uniform(0.1, 1.0, M)
    verdict = well_separated(forces, points, mus)
    assume(verdict is not None)
    direction = rng.normal(size=2)
    moved = 10.0**log_scale * (points + 10.0**log_shift * direction / np.linalg.norm(direction))
    assert is_in_force_closure(forces, moved, mus) == verdict
    assert graphical_force_closure(forces, moved, mus) == verdict
    if frictionless:
        assert graphical_form_closure(forces, moved) == is_in_form_closure(forces, moved) == verdict


def test_graphical_method_at_1e6_agrees_with_the_lp():
    """The issue's experiment (400 grasps there, 120 here for time): translated by 1e4, 1e5, 1e6, none disagrees."""
    rng = np.random.default_rng(21)
    grasps = []
    while len(grasps) < 120:
        M = int(rng.integers(3, 6))
        points = rng.normal(size=(M, 2))
        forces = -points + 0.5 * rng.normal(size=(M, 2))
        verdict = is_in_form_closure(forces, points)
        grasps.append((forces, points, verdict))
    assert 5 < sum(v for _, _, v in grasps) < 115
    for shift in (1e4, 1e5, 1e6):
        disagree = sum(graphical_form_closure(f, p + shift * np.array([0.6, -0.8])) != is_in_form_closure(f, p + shift * np.array([0.6, -0.8]))
                       for f, p, _ in grasps)
        assert disagree == 0


def test_planar_bad_input_names_the_argument():
    W = np.array([[1.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.5, 0.5, 0.0]])
    for bad in (np.nan, 0.0, -1e-9, "1e-9"):
        with pytest.raises(ValueError, match="tol must be"):
            feasible_cor_regions(W, tol=bad)
    for bad, kind in ((True, TypeError), (1.0, TypeError), (2, ValueError)):
        with pytest.raises(kind, match="sign must be"):
            region_polygon(W, bad, (-1, 1, -1, 1))
    with pytest.raises(ValueError, match="vertices must not repeat a vertex"):
        vertex_inward_normals([[0, 0], [1, 0], [1, 0], [0, 1]], 1)
    # a straight angle (collinear neighbours) is answered, not a LinAlgError
    square_with_midpoint = [[0, 0], [1, 0], [2, 0], [2, 2], [0, 2]]
    assert is_inward_normal_at_vertex(square_with_midpoint, 1, [0.0, 1.0])
    assert not is_inward_normal_at_vertex(square_with_midpoint, 1, [0.3, 1.0])
    with pytest.raises(ValueError, match="tol must be"):
        is_inward_normal_at_vertex(square_with_midpoint, 1, [0.0, 1.0], tol=np.inf)
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="labels must name each"):
        plot_cor_regions(ax, [[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5, labels=["a"])
    with pytest.raises(ValueError, match="arrow must be positive"):
        plot_cor_regions(ax, [[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5, arrow=0)
    with pytest.raises(TypeError, match="ax must be matplotlib axes"):
        plot_cor_regions(None, [[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 0.5)
    plt.close(fig)


def test_region_centroid_checks_box_even_when_the_region_is_bounded():
    """A bad box is refused by name even when the bounded region does not need it (it was once ignored)."""
    keep = [0, 1, 3, 4]  # the bounded - region of test_triangle_without_finger_3_has_the_derived_minus_region
    W = grasp_wrench_matrix(TRIANGLE["normals"][keep], TRIANGLE["points"][keep])
    for bad, kind in (("box", TypeError), ((1, 0, 0, 1), ValueError), ((0, np.inf, 0, 1), ValueError), ((0, 1, 0), ValueError)):
        with pytest.raises(kind, match="box must"):
            region_centroid(W, -1, box=bad)
    # a good box changes nothing for a bounded region: the exact vertices' centroid is returned
    np.testing.assert_array_equal(region_centroid(W, -1, box=(-1, 1, -1, 1)), region_centroid(W, -1))
