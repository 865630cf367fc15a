"""Interactive lesson widgets (ipywidgets): thin layers over the same computations as the static cells.

Used in lessons 03 (closure), 04 (grasp forces) and 05 (the physics net). Each widget is split
into a pure *view* function, ``*_view(...)``, which takes the slider values and returns the figure
and the numbers it shows (tested against the static computation), and a builder that wires
sliders to it. Static figures for the rendered course still come from the lessons' own cells.

The builders put each figure into their ``Output`` widget as its state, from the kernel
(:func:`_figure_output`), never by capturing ``plt.show()`` in ``with out:``. Captured output
makes a headless front end answer: nbclient (``jupyter nbconvert --execute``, the course build, the
tests) mimics the Output widget and sends the widget's new state back to the kernel on the shell
socket, synchronously, while it waits for the cell's reply on that same socket; with nbclient 0.11
and pyzmq 27 that send can swallow the reply's wake-up, and the client then sleeps until the cell's
timeout (with none, indefinitely) although the reply is there (issue 28: lesson 04's widget cell
waited 603 s under a 600 s timeout, and 777 s under nbconvert).
:func:`notebook_client` is the course's nbclient client, which cannot sleep through a reply that
way (for notebooks that still capture output) and bounds every widget cell.
"""

from __future__ import annotations

import base64
import io
import re
import time
from functools import cache
from queue import Empty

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


def _figure_output(fig) -> dict:
    """``fig`` as one display_data output (PNG, as the inline backend shows it), the figure closed.

    Given to an ``Output`` widget as ``out.outputs = (...,)``: a state the kernel sends, which a
    front end only displays (no ``with out:`` capture for it to echo back; see the module docstring).
    """
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    text = repr(fig)
    plt.close(fig)  # or the inline backend would show it again below the widget
    return {"output_type": "display_data", "metadata": {},
            "data": {"image/png": base64.b64encode(buf.getvalue()).decode("ascii"), "text/plain": text}}


def closure_widget(positions=(0.5, 2.25, 1.5), mu=0.6):
    """Sliders for each contact's perimeter position and the friction coefficient (lesson 03)."""
    positions = as_shape(positions, "positions", (None,))
    mu = as_nonnegative(mu, "mu", maximum=1.5)
    W = _output_widgets()

    sliders = [W.FloatSlider(value=s, min=0.0, max=3.99, step=0.01, description=f"contact {k + 1}") for k, s in enumerate(positions)]
    mu_slider = W.FloatSlider(value=mu, min=0.0, max=1.5, step=0.01, description="mu")
    out = W.Output()
    verdict = W.HTML()

    def redraw(*_):
        fig, regions, lp = closure_view([s.value for s in sliders], mu_slider.value)
        verdict.value = f"<b>{'force closure' if lp else 'not force closure'}</b> (graphical: {regions.closure})"
        out.outputs = (_figure_output(fig),)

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

    angle = W.FloatSlider(value=-90.0, min=-180.0, max=180.0, step=1.0, description="direction")
    friction = W.FloatSlider(value=mu, min=0.05, max=2.0, step=0.05, description="mu")
    out = W.Output()

    def redraw(*_):
        out.outputs = (_figure_output(grasp_force_view(angle.value, 1.0, friction.value)[0]),)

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

    index = W.IntSlider(value=0, min=0, max=len(data) - 1, description="clip")
    out = W.Output()

    def redraw(*_):
        out.outputs = (_figure_output(physics_view(model, data, index.value)[0]),)

    index.observe(redraw, names="value")
    redraw()
    return W.VBox([index, out])


# ------------------------------------------------------------- running notebooks with widgets headless (issue 28)
WIDGET_CELL_TIMEOUT = 120
"""Seconds a cell that builds a widget may take under :func:`notebook_client` before it fails (a bound,
not a budget: lessons 03-05's widget cells take well under 10 s on a loaded 2-core machine)."""

_WIDGET_CELL = re.compile(r"\b(?:closure_widget|grasp_force_widget|physics_browser|interactive|interact)\s*\(|\bipywidgets\b")

_POLL_SLICE = 1.0
"""Longest single wait on a kernel socket under :func:`notebook_client` (seconds)."""


def is_widget_cell(source: str) -> bool:
    """Whether a code cell's ``source`` builds a widget (a ``gradelib.widgets`` builder, ``interact``, ``ipywidgets``)."""
    return bool(_WIDGET_CELL.search(source))


def _sliced(get_msg, slice_s: float = _POLL_SLICE):
    """``get_msg(timeout)`` of a kernel channel, waiting in slices of at most ``slice_s`` seconds.

    A zmq socket's file descriptor is edge-triggered: a wake-up consumed elsewhere leaves an asyncio
    poll asleep with the message already queued. pyzmq's poll checks the socket once more when its
    own timeout ends, so with slices a missed wake-up costs at most one slice, not the cell's timeout.
    """

    async def get_msg_in_slices(timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = slice_s if deadline is None else min(slice_s, max(0.0, deadline - time.monotonic()))
            try:
                return await get_msg(timeout=left)
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise

    return get_msg_in_slices


@cache
def _client_class():
    from nbclient import NotebookClient
    from nbclient.jsonutil import json_clean
    from nbclient.output_widget import OutputWidget
    from nbclient.util import run_sync

    class AsyncSendOutputWidget(OutputWidget):
        """nbclient's Output-widget mimic, sending its state through the asyncio socket.

        nbclient's own sends with ``Session.send``, which writes to a synchronous shadow of the
        shell socket: libzmq then processes the socket's pending commands, which can include the
        cell's execute_reply arriving, and the asyncio poll waiting for that reply is not told.
        ``send_multipart`` on the asyncio socket itself re-checks the socket for waiting receivers.
        """

        def _publish_msg(self, msg_type, data=None, metadata=None, buffers=None, **keys):
            kc = self.kernel_client
            content = json_clean(dict(data={} if data is None else data, comm_id=self.comm_id, **keys))
            msg = kc.session.msg(msg_type, content=content, parent=self.parent_header, metadata=metadata or {})
            kc.shell_channel.socket.send_multipart(kc.session.serialize(msg) + list(buffers or []))

    class HeadlessClient(NotebookClient):
        def __init__(self, nb, **kw):
            super().__init__(nb, **kw)
            self.widget_registry = {**self.widget_registry, "@jupyter-widgets/output": {"OutputModel": AsyncSendOutputWidget}}

        async def async_start_new_kernel_client(self):
            kc = await super().async_start_new_kernel_client()
            for channel in (kc.shell_channel, kc.iopub_channel):
                channel.get_msg = _sliced(channel.get_msg)
            return kc

        start_new_kernel_client = run_sync(async_start_new_kernel_client)  # setup_kernel()'s path too

    return HeadlessClient


def notebook_client(nb, path, timeout: int, widget_timeout: int = WIDGET_CELL_TIMEOUT, **kwargs):
    """An nbclient ``NotebookClient`` for ``nb``, run in ``path``'s folder, for notebooks with widgets.

    Unlike nbclient's own client it never sleeps through a reply that has arrived (its Output-widget
    mimic sends through the asyncio socket, and it waits on the kernel's sockets in slices of at
    most a second: see :func:`_sliced`), and a widget cell (:func:`is_widget_cell`) fails with
    ``CellTimeoutError`` after ``min(timeout, widget_timeout)`` s instead of waiting up to ``timeout``.
    """
    from pathlib import Path

    bound = min(timeout, widget_timeout)
    return _client_class()(nb, timeout=timeout, kernel_name=kwargs.pop("kernel_name", "python3"),
                           timeout_func=lambda cell: bound if is_widget_cell(cell.source) else timeout,
                           resources={"metadata": {"path": str(Path(path).parent)}}, **kwargs)
