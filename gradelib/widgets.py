"""Interactive lesson widgets (ipywidgets): thin layers over the same computations as the static cells.

Used in lessons 03 (closure), 04 (grasp forces) and 05 (the physics net). Each widget is split
into a pure *view* function, ``*_view(...)``, which takes the slider values and returns the figure
and the numbers it shows (tested against the static computation), and a builder that wires
sliders to it. Static figures for the rendered course still come from the lessons' own cells.
"""

from __future__ import annotations

import numpy as np

from .closure import is_in_force_closure
from .planar import plot_cor_regions
from .socp import InfeasibleGraspError, grasp_optimization
from .validation import as_coefficients, as_count, as_nonnegative, as_positive, as_real_scalar, as_shape

__all__ = ["square_contact", "closure_view", "closure_widget", "grasp_force_view", "grasp_force_widget",
           "physics_view", "physics_browser"]

SQUARE = np.array([[-0.5, 0.0], [0.5, 0.0], [0.5, 1.0], [-0.5, 1.0]])
"""The unit square of lesson 03 (origin at the midpoint of the bottom face)."""


def square_contact(s: float):
    """Point and inward normal at perimeter coordinate ``s`` in [0, 4) of the lesson's unit square.

    ``s`` runs counter-clockwise from the bottom-left corner: bottom face [0, 1), right [1, 2),
    top [2, 3), left [3, 4).

    Examples
    --------
    >>> square_contact(0.5)
    (array([0., 0.]), array([0., 1.]))
    """
    s = as_real_scalar(s, "s") % 4.0
    side, t = int(s), s - int(s)
    a, b = SQUARE[side], SQUARE[(side + 1) % 4]
    point = a + t * (b - a)
    edge = (b - a) / np.linalg.norm(b - a)
    normal = np.array([-edge[1], edge[0]])  # left of a counter-clockwise edge: into the square
    return point + 0.0, normal + 0.0


def closure_view(positions, friction_coeffs, ax=None):
    """Contacts at perimeter coordinates ``positions`` with friction ``friction_coeffs``.

    Draws the square, the cones and the labelled centre-of-rotation regions on ``ax`` (a new
    figure when None) and returns ``(fig, regions, lp_verdict)``.
    """
    import matplotlib.pyplot as plt

    positions = as_shape(positions, "positions", (None,))
    if not 1 <= len(positions) <= 12:
        raise ValueError(f"positions must hold 1 to 12 perimeter coordinates, got {len(positions)}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (len(positions),))
    contacts = [square_contact(s) for s in positions]
    points = np.array([c[0] for c in contacts])
    normals = np.array([c[1] for c in contacts])
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.0, 5.0))
    regions = plot_cor_regions(ax, normals, points, mus, outline=SQUARE, box=(-1.5, 1.5, -1.0, 2.0), arrow=0.3)
    verdict = is_in_force_closure(normals, points, mus)
    ax.set_title(f"LP: {'force closure' if verdict else 'not force closure'}")
    return (fig or ax.figure), regions, verdict


def _output_widgets():
    import ipywidgets as W

    return W


def closure_widget(positions=(0.5, 2.25, 1.5), mu=0.6):
    """Sliders for each contact's perimeter position and the friction coefficient (lesson 03)."""
    positions = as_shape(positions, "positions", (None,))
    mu = as_nonnegative(mu, "mu", maximum=1.5)
    W = _output_widgets()
    import matplotlib.pyplot as plt

    sliders = [W.FloatSlider(value=s, min=0.0, max=3.99, step=0.01, description=f"contact {k + 1}") for k, s in enumerate(positions)]
    mu_slider = W.FloatSlider(value=mu, min=0.0, max=1.5, step=0.01, description="mu")
    out = W.Output()
    verdict = W.HTML()

    def redraw(*_):
        with out:
            out.clear_output(wait=True)
            fig, regions, lp = closure_view([s.value for s in sliders], mu_slider.value)
            verdict.value = f"<b>{'force closure' if lp else 'not force closure'}</b> (graphical: {regions.closure})"
            plt.show()

    for w in sliders + [mu_slider]:
        w.observe(redraw, names="value")
    redraw()
    return W.VBox([W.HBox([W.VBox(sliders), mu_slider]), verdict, out])


def grasp_force_view(direction_deg: float, magnitude: float = 1.0, mu: float = 0.8, ax=None):
    """Optimal forces of the lesson-04 planar two-finger grasp against a force at ``direction_deg``.

    Returns ``(fig, forces or None, largest_norm or inf)``; an unresistable wrench shows as inf.
    """
    import matplotlib.pyplot as plt

    direction_deg = as_real_scalar(direction_deg, "direction_deg")
    magnitude, mu = as_positive(magnitude, "magnitude"), as_nonnegative(mu, "mu")
    normals = np.array([[1.0, 0.0], [-1.0, 0.0]])
    points = np.array([[-1.0, 0.0], [1.0, 0.0]])
    a = np.deg2rad(direction_deg)
    w = np.array([magnitude * np.cos(a), magnitude * np.sin(a), 0.0])
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.0, 3.6))
    ax.fill([-1, 1, 1, -1], [-0.6, -0.6, 0.6, 0.6], color="0.9", ec="0.3")
    ax.annotate("", xy=w[:2] * 0.6, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="k", lw=2))
    try:
        forces = grasp_optimization(normals, points, mu, w)
        largest = float(np.linalg.norm(forces, axis=1).max())
        for p, f in zip(points, forces):
            ax.annotate("", xy=p, xytext=p - f, arrowprops=dict(arrowstyle="->", color="tab:red", lw=2))
        ax.set_title(f"largest contact force {largest:.3f}")
    except InfeasibleGraspError:
        forces, largest = None, float("inf")
        ax.set_title("no admissible forces")
    ax.set_aspect("equal")
    ax.set_xlim(-2.5, 2.5)
    ax.set_ylim(-1.5, 1.5)
    return (fig or ax.figure), forces, largest


def grasp_force_widget(mu: float = 0.8):
    """A slider for the external force direction; shows the optimal contact forces (lesson 04)."""
    mu = as_positive(mu, "mu", maximum=2.0)
    W = _output_widgets()
    import matplotlib.pyplot as plt

    angle = W.FloatSlider(value=-90.0, min=-180.0, max=180.0, step=1.0, description="direction")
    friction = W.FloatSlider(value=mu, min=0.05, max=2.0, step=0.05, description="mu")
    out = W.Output()

    def redraw(*_):
        with out:
            out.clear_output(wait=True)
            grasp_force_view(angle.value, 1.0, friction.value)
            plt.show()

    angle.observe(redraw, names="value")
    friction.observe(redraw, names="value")
    redraw()
    return W.VBox([W.HBox([angle, friction]), out])


def physics_view(model, data, index: int):
    """Image ``index`` of ``data`` with its label and the model's ``p_class`` and ``mu`` (lesson 05).

    Returns ``(fig, info)`` with ``info`` holding label, prediction, mu and the top classes.
    """
    import matplotlib.pyplot as plt

    from . import physics
    from .phys101 import MATERIALS

    index = as_count(index, "index", minimum=0, maximum=len(data) - 1)
    one = data.subset([index])
    outs = physics.layer_outputs(model, one)
    p = outs["p_class"][0]
    info = {"material": MATERIALS[int(one.material[0])], "angle_deg": int(one.angle_deg()[0]), "label": float(one.accel[0]),
            "prediction": float(physics.predict(model, one)[0]), "mu": float(outs["mu"][0, 0]),
            "top_classes": [(int(k), float(p[k])) for k in np.argsort(p)[::-1][:3]]}
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2))
    axes[0].imshow(one.images[0])
    axes[0].set_axis_off()
    axes[0].set_title(f"{info['material']}, {info['angle_deg']} deg: a = {info['label']:.2f}")
    axes[1].bar(np.arange(len(p)), p)
    axes[1].set_xlabel("class")
    axes[1].set_ylabel("p_class")
    axes[1].set_title(f"predicted a = {info['prediction']:.2f}, mu = {info['mu']:.3f}")
    return fig, info


def physics_browser(model, data):
    """A slider over the dataset's clips showing image, label, ``p_class`` and ``mu`` (lesson 05)."""
    W = _output_widgets()
    import matplotlib.pyplot as plt

    index = W.IntSlider(value=0, min=0, max=len(data) - 1, description="clip")
    out = W.Output()

    def redraw(*_):
        with out:
            out.clear_output(wait=True)
            physics_view(model, data, index.value)
            plt.show()

    index.observe(redraw, names="value")
    redraw()
    return W.VBox([index, out])
