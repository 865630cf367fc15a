"""gradelib.widgets: the views behind the sliders equal the static computations."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from gradelib import widgets
from gradelib.checks import square_grasp
from gradelib.closure import grasp_wrench_matrix, is_in_force_closure
from gradelib.planar import feasible_cor_regions
from gradelib.socp import grasp_optimization


def test_square_contact_points_and_inward_normals():
    for s, point, normal in [(0.5, (0, 0), (0, 1)), (1.5, (0.5, 0.5), (-1, 0)), (2.25, (0.25, 1), (0, -1)), (3.5, (-0.5, 0.5), (1, 0))]:
        p, n = widgets.square_contact(s)
        np.testing.assert_allclose(p, point, atol=1e-12)
        np.testing.assert_allclose(n, normal, atol=1e-12)


def test_closure_view_equals_static_square_of_lesson_03():
    # s = 0.5 (f1 at the bottom midpoint), 2.25 (top, c = 1/4), 1.5 (right face, h = 1/2)
    forces, points = square_grasp(0.5, 0.25)
    for mu in (0.3, 0.5, 0.6):
        fig, regions, verdict = widgets.closure_view([0.5, 2.25, 1.5], [mu, 0.0, 0.0])
        assert verdict == is_in_force_closure(forces, points, [mu, 0, 0])
        static = feasible_cor_regions(grasp_wrench_matrix(forces, points, [mu, 0, 0]))
        np.testing.assert_allclose(np.sort(regions.plus, axis=0), np.sort(static.plus, axis=0))
        np.testing.assert_allclose(np.sort(regions.minus, axis=0), np.sort(static.minus, axis=0))
        plt.close(fig)


@pytest.mark.parametrize("angle", [-90.0, 0.0, 45.0, 170.0])
def test_grasp_force_view_equals_socp(angle):
    fig, forces, largest = widgets.grasp_force_view(angle, 2.0, 0.8)
    a = np.deg2rad(angle)
    ref = grasp_optimization([[1.0, 0], [-1.0, 0]], [[-1.0, 0], [1.0, 0]], 0.8, [2 * np.cos(a), 2 * np.sin(a), 0.0])
    assert largest == pytest.approx(np.linalg.norm(ref, axis=1).max(), rel=1e-6)
    plt.close(fig)


def test_widgets_build_and_react():
    w = widgets.closure_widget(mu=0.0)  # three frictionless contacts: never closure
    sliders = w.children[0].children[0].children
    mu_slider = w.children[0].children[1]
    assert "not force closure" in w.children[1].value
    mu_slider.value = 0.6
    assert w.children[1].value.startswith("<b>force closure")
    assert len(sliders) == 3
    g = widgets.grasp_force_widget()
    g.children[0].children[0].value = 0.0
    plt.close("all")


def _figure(out):
    """The one PNG an Output widget holds as its state."""
    assert len(out.outputs) == 1 and out.outputs[0]["output_type"] == "display_data"
    png = out.outputs[0]["data"]["image/png"]
    assert png.startswith("iVBORw0KGgo")  # base64 of the PNG signature
    return png


def test_builders_set_their_figure_as_output_state():
    """Issue 28: no figure through ``with out:`` capture (a headless front end would echo it back to the kernel)."""
    plt.close("all")
    w = widgets.closure_widget(mu=0.0)
    before = _figure(w.children[2])
    assert plt.get_fignums() == []  # closed: the inline backend does not show it again below the widget
    w.children[0].children[1].value = 0.6
    assert _figure(w.children[2]) != before and plt.get_fignums() == []
    g = widgets.grasp_force_widget()
    before = _figure(g.children[1])
    g.children[0].children[0].value = 0.0
    assert _figure(g.children[1]) != before and plt.get_fignums() == []


def test_physics_view_reports_the_model():
    from gradelib import phys101, physics

    data, _ = phys101.default_datasets()
    model = physics.build_model()
    fig, info = widgets.physics_view(model, data, 5)
    assert info["label"] == pytest.approx(float(data.accel[5]))
    assert info["prediction"] == pytest.approx(float(physics.predict(model, data.subset([5]))[0]), rel=1e-5)
    assert len(info["top_classes"]) == 3
    plt.close(fig)
    browser = widgets.physics_browser(model, data)
    before = _figure(browser.children[1])
    browser.children[0].value = 5
    assert _figure(browser.children[1]) != before and plt.get_fignums() == []


# ---------------------------------------------------------------- issue 18: bad input
@pytest.mark.parametrize("call, exc, match", [
    (lambda: widgets.square_contact(np.nan), ValueError, "s must be finite"),
    (lambda: widgets.square_contact("1"), TypeError, "s must be numeric"),
    (lambda: widgets.closure_view([], 0.5), ValueError, "positions must hold 1 to 12"),
    (lambda: widgets.closure_view([0.5, 1.5], -0.1), ValueError, "friction_coeffs must be non-negative"),
    (lambda: widgets.closure_view([0.5, 1.5], [0.1, 0.2, 0.3]), ValueError, "friction_coeffs must be a scalar or have shape"),
    (lambda: widgets.grasp_force_view(None), TypeError, "direction_deg must be numeric"),
    (lambda: widgets.grasp_force_view(90.0, magnitude=0.0), ValueError, "magnitude must be positive"),
    (lambda: widgets.grasp_force_view(90.0, mu=-1.0), ValueError, "mu must be non-negative"),
])
def test_views_name_the_bad_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
    plt.close("all")


def test_square_contact_accepts_numpy_scalars():
    for s in (np.float32(0.5), np.int64(2), 4.5):
        p, n = widgets.square_contact(s)
        q, m = widgets.square_contact(float(s) % 4.0)
        np.testing.assert_allclose(p, q, atol=1e-7)
        np.testing.assert_array_equal(n, m)
