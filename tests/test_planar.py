"""The graphical planar method against the LP and against hand-drawn regions."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from gradelib.checks import TRIANGLE, square_grasp
from gradelib.closure import grasp_wrench_matrix, is_in_force_closure, is_in_form_closure
from gradelib.planar import (
    feasible_cor_regions,
    graphical_force_closure,
    graphical_form_closure,
    plot_cor_regions,
    region_polygon,
)


def test_graphical_equals_lp_on_thousands_of_random_grasps():
    rng = np.random.default_rng(20)
    n_closure = 0
    for _ in range(2500):
        M = int(rng.integers(2, 7))
        points = rng.normal(size=(M, 2))
        forces = -points + 0.8 * rng.normal(size=(M, 2))
        mus = rng.uniform(0, 1, M) * (rng.random(M) < 0.7)
        lp_force = is_in_force_closure(forces, points, mus)
        assert graphical_force_closure(forces, points, mus) == lp_force
        assert graphical_form_closure(forces, points) == is_in_form_closure(forces, points)
        n_closure += lp_force
    assert 300 < n_closure < 2200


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
    # hand derivation (test_closure): the - region contains (5, 1); its vertices satisfy all lines
    poly = region_polygon(W, -1, (-10, 10, -10, 10))
    from matplotlib.path import Path

    assert Path(poly).contains_point((5.0, 1.0))
    for c in r.minus:  # every vertex lies on the closed - side of every line
        for fx, fy, tau in W.T:
            assert tau - (c[0] * fy - c[1] * fx) <= 1e-9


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
