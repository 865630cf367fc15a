"""Interactive 3-D views (plotly): friction cones, wrench columns, grasp wrench spaces, clouds.

Taught in lessons 01 (cones, wrench columns), 03 and 06 (grasp wrench spaces), 07 (meshes with
candidate and executed grasps), 08 (point clouds), 10 (camera paths) and 11 (a simulated
lift played back). Each view function returns a :class:`View3D`: a plotly figure as plain JSON plus the
text alternative its lesson cell prints (counts, the radius drawn). A lesson cell is one call;
the next cell shows the view.

Conventions (lesson 00): forces act on the object, normals point into it, a wrench is
``(force, torque)`` about the object origin, SI units; torques are divided by a length
``torque_scale`` (metres) so that force and torque axes are comparable, as in ``metrics``.

Offline everywhere. In JupyterLab the view is drawn by the ``jupyterlab-plotly`` extension that the
``plotly`` wheel installs (its plotly.js ships with it); the course site copies the wheel's
``plotly.min.js`` into ``_static`` once, checks its SHA-256 (:data:`PLOTLY_JS_SHA256`) and loads it
only on pages that contain a view (``gradelib.course``). The HTML of a view carries its figure as
JSON and a few lines of script; it never asks the network for anything (no CDN, no MathJax), its
element ids are a hash of the figure (deterministic outputs), and the keyboard turns and zooms it
(arrow keys, ``+`` and ``-``, ``0`` resets) once it has focus (Tab).

Example
-------
>>> view = friction_cone_view(0.5, edges=(4, 8))
>>> print(view.summary)
friction cone mu = 0.5 (half-angle 26.6 deg); pyramids with 4, 8 edges (slider); inscribed keeps 0.707, 0.924 of mu in its worst direction, circumscribed reaches 1.414, 1.082
"""

from __future__ import annotations

import hashlib
import html
import json
from dataclasses import dataclass, field

import numpy as np

from .validation import as_count, as_positive, as_vectors

__all__ = ["View3D", "friction_cone_view", "wrench_columns_view", "wrench_space_view", "point_cloud_view",
           "mesh_grasps_view", "decimate", "servo_view", "lift_view", "PLOTLY_JS_SHA256", "MAX_TRIANGLES", "plotly_js_path"]

PLOTLY_JS_SHA256 = "4b29097454a18212a93c807946f475714bbc18c54cada8ae062589156330013f"
"""SHA-256 of the ``plotly.min.js`` (plotly.js 4.4.0) in the pinned ``plotly`` 7.3.0 wheel (environment.txt); checked when the site copies it."""

DIGITS = 5
"""Decimals kept in a view's JSON (sub-micrometre at metre scale): smaller outputs, identical across runs."""

HEIGHT = 480
"""Height of a view in pixels (its width follows the page)."""

PALETTE = {"cone": "#4477aa", "inscribed": "#228833", "circumscribed": "#ee6677", "force": "#4477aa",
           "torque": "#aa3377", "hull": "#4477aa", "ball": "#ee6677", "cloud": "#bbbbbb", "pair": "#228833",
           "chosen": "#ee6677", "obstacle": "#ccbb44"}
"""Paul Tol's bright scheme: told apart in grey scale and by the common colour-vision deficiencies."""


def plotly_js_path():
    """Path of ``plotly.min.js`` inside the installed ``plotly`` package (what the site copies)."""
    from pathlib import Path

    import plotly

    return Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"


def _finite_matrix(x, name: str) -> np.ndarray:
    """``x`` as a finite 2-D float array, or a ValueError/TypeError naming ``name``."""
    if isinstance(x, (str, bytes)) or x is None:
        raise TypeError(f"{name} must be a 2-D array of numbers, got {type(x).__name__}")
    try:
        a = np.asarray(x)
    except ValueError as exc:  # ragged
        raise ValueError(f"{name} must be a 2-D array of numbers: {exc}") from None
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must hold real numbers (not booleans, complex numbers or strings), got dtype {a.dtype}")
    a = a.astype(float)
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty 2-D array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return a


def _round(obj):
    """JSON-ready copy of ``obj``: arrays to lists, floats rounded to :data:`DIGITS` decimals."""
    if isinstance(obj, dict):
        return {k: _round(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_round(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "iub":
            return obj.tolist()
        return _round(np.round(obj.astype(float), DIGITS).tolist())
    if isinstance(obj, (float, np.floating)):
        v = round(float(obj), DIGITS)
        return 0.0 if v == 0 else v
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


_SCRIPT = """(function () {
  var id = "%(id)s", tries = 0;
  function draw() {
    var el = document.getElementById(id), spec = document.getElementById(id + "-data");
    if (!el || !spec) return;
    if (typeof window.Plotly === "undefined") {
      if (++tries < 200) { setTimeout(draw, 50); return; }
      el.textContent = "This 3-D view needs plotly.js: open the lesson in JupyterLab or on the course site.";
      return;
    }
    var fig = JSON.parse(spec.textContent);
    window.Plotly.newPlot(el, fig).then(function () {  // the whole figure: data, layout, config and animation frames
      var scenes = Object.keys(fig.layout).filter(function (k) { return k.indexOf("scene") === 0; });
      el.addEventListener("keydown", function (ev) {
        var turn = {ArrowLeft: [-0.2, 0], ArrowRight: [0.2, 0], ArrowUp: [0, 0.2], ArrowDown: [0, -0.2]}[ev.key];
        var zoom = {"+": 0.85, "=": 0.85, "-": 1.18}[ev.key];
        if (!turn && !zoom && ev.key !== "0") return;
        ev.preventDefault();
        ev.stopPropagation();  // the site's arrow-key page navigation must not see these keys
        var update = {};
        scenes.forEach(function (s) {
          var full = el._fullLayout[s], eye = (full && full.camera && full.camera.eye) || {x: 1.5, y: 1.5, z: 1.0};
          if (ev.key === "0") { update[s + ".camera"] = fig.layout[s].camera || {eye: {x: 1.5, y: 1.5, z: 1.0}}; return; }
          var r = Math.sqrt(eye.x * eye.x + eye.y * eye.y), a = Math.atan2(eye.y, eye.x), z = eye.z;
          if (turn) { a += turn[0]; z += turn[1] * Math.max(r, 0.5); }
          var k = zoom || 1;
          update[s + ".camera.eye"] = {x: k * r * Math.cos(a), y: k * r * Math.sin(a), z: k * z};
        });
        window.Plotly.relayout(el, update);
      });
    });
  }
  draw();
})();"""


@dataclass(frozen=True)
class View3D:
    """A 3-D view: a plotly figure as plain JSON and its text alternative.

    Attributes
    ----------
    figure : dict
        ``{"data": [...], "layout": {...}, "config": {...}}`` in plotly's JSON schema, floats rounded.
    summary : str
        What the view shows, in words and numbers (printed by the lesson cell; also the view's
        accessible name and caption).
    facts : dict
        The numbers behind the summary (for tests and for the lesson's text), e.g. the radius drawn.
    """

    figure: dict
    summary: str
    facts: dict = field(default_factory=dict)

    def to_json(self) -> str:
        """The figure as compact, key-sorted JSON (identical for identical views)."""
        return json.dumps(self.figure, sort_keys=True, separators=(",", ":"), allow_nan=False)

    @property
    def element_id(self) -> str:
        """Deterministic HTML id: a hash of the figure and summary."""
        digest = hashlib.sha256((self.to_json() + self.summary).encode()).hexdigest()[:12]
        return f"gl3d-{digest}"

    def html(self) -> str:
        """Self-contained HTML (needs ``window.Plotly``; asks the network for nothing)."""
        i, text = self.element_id, html.escape(self.summary)
        data = self.to_json().replace("</", "<\\/")
        keys = "Tab to the view, then arrow keys turn it, + and - zoom, 0 resets."
        return (f'<figure class="gradelib-view3d" style="margin:0">'
                f'<div id="{i}" class="gradelib-view3d-plot" tabindex="0" role="group" aria-roledescription="3-D view" '
                f'aria-label="{text}" aria-describedby="{i}-keys" style="width:100%;height:{HEIGHT}px"></div>'
                f'<figcaption>{text} <span id="{i}-keys">{keys}</span></figcaption>'
                f'<script type="application/json" id="{i}-data">{data}</script>'
                f'<script>{_SCRIPT % {"id": i}}</script></figure>')

    def _repr_mimebundle_(self, include=None, exclude=None):
        return {"application/vnd.plotly.v1+json": self.figure, "text/html": self.html(), "text/plain": self.summary}

    def __repr__(self) -> str:
        return f"View3D({self.summary!r})"


# ----------------------------------------------------------------------------------------------- building blocks

def _scene(title: str, labels=("x", "y", "z"), aspect="data", eye=(1.5, 1.5, 1.0)) -> dict:
    axis = lambda t: {"title": {"text": t}, "backgroundcolor": "#ffffff", "gridcolor": "#dddddd", "zerolinecolor": "#999999"}
    return {"xaxis": axis(labels[0]), "yaxis": axis(labels[1]), "zaxis": axis(labels[2]), "aspectmode": aspect,
            "camera": {"eye": {"x": eye[0], "y": eye[1], "z": eye[2]}}, "annotations": [],
            "_title": title}


def _figure(data: list, scenes: list, title: str, extra_layout=None) -> dict:
    """A figure with one or two scenes side by side; each scene's title goes in an annotation."""
    layout = {"title": {"text": title, "x": 0.02, "font": {"size": 14}}, "height": HEIGHT, "showlegend": True,
              "legend": {"orientation": "h", "y": -0.02}, "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
              "paper_bgcolor": "#ffffff", "font": {"color": "#222222"}}
    n = len(scenes)
    annotations = []
    for k, sc in enumerate(scenes):
        name = "scene" if k == 0 else f"scene{k + 1}"
        sc = dict(sc)
        sub = sc.pop("_title")
        sc["domain"] = {"x": [k / n, (k + 1) / n], "y": [0.05, 1.0]}
        layout[name] = sc
        if n > 1:
            annotations.append({"text": sub, "x": (k + 0.5) / n, "y": 1.0, "xref": "paper", "yref": "paper",
                                "showarrow": False, "font": {"size": 12}})
    if annotations:
        layout["annotations"] = annotations
    layout.update(extra_layout or {})
    config = {"displaylogo": False, "responsive": True, "modeBarButtonsToRemove": ["toImage"]}
    return _round({"data": data, "layout": layout, "config": config})


def _mesh(vertices, faces, name, color, opacity=0.35, scene="scene", showlegend=True, visible=True) -> dict:
    v, f = np.asarray(vertices, float), np.asarray(faces, int)
    return {"type": "mesh3d", "x": v[:, 0], "y": v[:, 1], "z": v[:, 2], "i": f[:, 0], "j": f[:, 1], "k": f[:, 2],
            "name": name, "color": color, "opacity": opacity, "flatshading": True, "scene": scene,
            "showlegend": showlegend, "visible": visible, "hoverinfo": "name"}


def _segments(starts, ends, name, color, scene="scene", width=4, text=None, showlegend=True, visible=True) -> dict:
    """Line segments as one scatter3d trace (None-separated)."""
    a, b = np.asarray(starts, float), np.asarray(ends, float)
    xyz = np.full((len(a) * 3, 3), np.nan)
    xyz[0::3], xyz[1::3] = a, b
    coords = [[None if np.isnan(c) else float(c) for c in xyz[:, j]] for j in range(3)]
    trace = {"type": "scatter3d", "mode": "lines", "x": coords[0], "y": coords[1], "z": coords[2], "name": name,
             "line": {"color": color, "width": width}, "scene": scene, "showlegend": showlegend, "visible": visible,
             "hoverinfo": "name" if text is None else "text"}
    if text is not None:
        trace["text"] = [t for t in text for _ in range(3)]
    return trace


def _points(p, name, color, scene="scene", size=3, text=None, symbol="circle") -> dict:
    p = np.asarray(p, float)
    trace = {"type": "scatter3d", "mode": "markers", "x": p[:, 0], "y": p[:, 1], "z": p[:, 2], "name": name,
             "marker": {"color": color, "size": size, "symbol": symbol}, "scene": scene,
             "hoverinfo": "name" if text is None else "text"}
    if text is not None:
        trace["text"] = list(text)
    return trace


def _sphere(center, radius, n=16):
    """Vertices and triangles of a UV sphere of ``radius`` about ``center`` (every vertex at exactly ``radius``)."""
    th = np.linspace(0, np.pi, n // 2 + 1)[1:-1]
    ph = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([np.sin(th)[:, None] * np.cos(ph), np.sin(th)[:, None] * np.sin(ph), np.cos(th)[:, None] + 0 * ph],
                    axis=-1).reshape(-1, 3)
    v = np.vstack([[0, 0, 1], ring, [0, 0, -1]]) * radius + np.asarray(center, float)
    rows, faces = len(th), []
    for j in range(n):
        faces.append([0, 1 + j, 1 + (j + 1) % n])
        faces.append([1 + (rows - 1) * n + j, len(v) - 1, 1 + (rows - 1) * n + (j + 1) % n])
    for r in range(rows - 1):
        for j in range(n):
            a, b = 1 + r * n + j, 1 + r * n + (j + 1) % n
            faces += [[a, a + n, b], [b, a + n, b + n]]
    return v, np.array(faces)


def _hull(points):
    """Triangles of the convex hull of 3-D ``points`` (qhull), or None when the points span less than 3-D."""
    from scipy.spatial import ConvexHull, QhullError

    P = np.asarray(points, float)
    if len(P) < 4 or np.linalg.matrix_rank(P - P.mean(axis=0), tol=1e-9) < 3:
        return None
    try:
        return ConvexHull(P).simplices
    except QhullError:
        return None


def _pyramid(mu: float, m: int, radius: float, height: float = 1.0):
    """Apex at the origin, ``m`` base vertices at ``radius * mu`` about the z axis at ``height`` (side faces only)."""
    a = 2 * np.pi * np.arange(m) / m
    base = np.stack([radius * mu * height * np.cos(a), radius * mu * height * np.sin(a), np.full(m, height)], axis=1)
    v = np.vstack([[0.0, 0.0, 0.0], base])
    f = np.array([[0, 1 + j, 1 + (j + 1) % m] for j in range(m)])
    return v, f


# ----------------------------------------------------------------------------------------------- lesson 01

def friction_cone_view(mu, edges=tuple(range(3, 13)), shown=None) -> View3D:
    """The friction cone ``|f_t| <= mu f_n`` with its inscribed and circumscribed pyramids.

    Taught in lesson 01 (section 3). The contact frame's normal is +z (into the object); the cone
    is drawn up to unit normal force. For each edge count ``m`` in ``edges`` the inscribed pyramid
    has its ``m`` edges on the cone (radius ``mu``); the circumscribed one has its faces tangent to
    the cone, edges at radius ``mu / cos(pi / m)``. A slider picks ``m``.

    Parameters
    ----------
    mu : float
        Friction coefficient, ``0 < mu <= 10``.
    edges : sequence of int
        Edge counts on the slider, each 3 to 64.
    shown : int, optional
        Edge count shown first (default: the first of ``edges``).

    Returns
    -------
    View3D
        ``facts``: ``half_angle_deg``, ``edges``, ``inscribed`` (``cos(pi/m)``: the share of ``mu``
        the inscribed pyramid keeps in its worst direction), ``circumscribed`` (``1 / cos(pi/m)``).
    """
    mu = as_positive(mu, "mu", maximum=10.0)
    edges = [as_count(m, "edges", minimum=3, maximum=64) for m in np.atleast_1d(np.asarray(edges, dtype=object))]
    if not edges or len(set(edges)) != len(edges):
        raise ValueError(f"edges must be a non-empty sequence of distinct edge counts, got {edges!r}")
    shown = edges[0] if shown is None else as_count(shown, "shown", minimum=3, maximum=64)
    if shown not in edges:
        raise ValueError(f"shown must be one of edges {edges}, got {shown}")
    ring = 48
    cv, cf = _pyramid(mu, ring, 1.0)  # a 48-gon pyramid stands for the round cone
    data = [_mesh(cv, cf, f"friction cone, mu = {mu:g}", PALETTE["cone"], opacity=0.2)]
    data.append(_segments(np.zeros((1, 3)), [[0, 0, 1.2]], "normal (into the object)", "#222222", width=6))
    for m in edges:
        vis = m == shown
        iv, i_f = _pyramid(mu, m, 1.0)
        ov, of = _pyramid(mu, m, 1.0 / np.cos(np.pi / m))
        data.append(_mesh(iv, i_f, f"inscribed pyramid ({m} edges)", PALETTE["inscribed"], 0.45, visible=vis))
        data.append(_mesh(ov, of, f"circumscribed pyramid ({m} edges)", PALETTE["circumscribed"], 0.25, visible=vis))
    steps = []
    for k, m in enumerate(edges):
        visible = [True, True] + [j == k for j in range(len(edges)) for _ in (0, 1)]
        steps.append({"method": "restyle", "label": str(m), "args": [{"visible": visible}]})
    slider = {"active": edges.index(shown), "currentvalue": {"prefix": "edges: "}, "steps": steps, "pad": {"t": 10}}
    lim = 1.15 * mu / np.cos(np.pi / min(edges))
    scene = _scene("cone", ("f_x (tangent)", "f_y (tangent)", "f_z (normal)"), aspect="manual")
    scene["aspectratio"] = {"x": 1, "y": 1, "z": 1.0 / max(lim, 1e-3) * 0.6}
    scene["xaxis"]["range"], scene["yaxis"]["range"] = [-lim, lim], [-lim, lim]
    fig = _figure(data, [scene], f"Friction cone and pyramids, mu = {mu:g}", {"sliders": [slider]})
    inscribed = [float(np.cos(np.pi / m)) for m in edges]
    half = float(np.degrees(np.arctan(mu)))
    summary = (f"friction cone mu = {mu:g} (half-angle {half:.1f} deg); pyramids with {', '.join(map(str, edges))} edges "
               f"(slider); inscribed keeps {', '.join(f'{c:.3f}' for c in inscribed)} of mu in its worst direction, "
               f"circumscribed reaches {', '.join(f'{1 / c:.3f}' for c in inscribed)}")
    return View3D(fig, summary, {"half_angle_deg": half, "edges": edges, "inscribed": inscribed,
                                 "circumscribed": [1 / c for c in inscribed]})


def wrench_columns_view(G, names=None) -> View3D:
    """A grasp wrench matrix's columns as arrows in force space and in torque space.

    Taught in lesson 01 (section 2). Column ``j`` of ``G`` is the wrench ``(f_j, p_j x f_j)`` of
    contact force ``j`` about the object origin (newtons, newton-metres).

    Parameters
    ----------
    G : array_like, shape (6, k)
        Spatial grasp wrench matrix, finite, 1 <= k <= 200.
    names : sequence of str, optional
        One label per column (hover text); default ``w1 ... wk``.

    Returns
    -------
    View3D
        ``facts``: ``columns`` (k), ``rank`` (of ``G``), ``force_rank``, ``torque_rank``.
    """
    G = _finite_matrix(G, "G")
    if G.shape[0] != 6 or not 1 <= G.shape[1] <= 200:
        raise ValueError(f"G must have shape (6, k) with 1 <= k <= 200 (a spatial grasp wrench matrix), got {G.shape}")
    k = G.shape[1]
    names = [f"w{j + 1}" for j in range(k)] if names is None else [str(n) for n in names]
    if len(names) != k:
        raise ValueError(f"names must give one label per column of G ({k}), got {len(names)}")
    F, T = G[:3].T, G[3:].T
    zero = np.zeros((k, 3))
    hover_f = [f"{n}: f = ({a:.3g}, {b:.3g}, {c:.3g}) N" for n, (a, b, c) in zip(names, F)]
    hover_t = [f"{n}: torque = ({a:.3g}, {b:.3g}, {c:.3g}) N m" for n, (a, b, c) in zip(names, T)]
    data = [_segments(zero, F, "forces", PALETTE["force"], "scene", 5, hover_f),
            _points(F, "force tips", PALETTE["force"], "scene", 4, hover_f),
            _segments(zero, T, "torques", PALETTE["torque"], "scene2", 5, hover_t),
            _points(T, "torque tips", PALETTE["torque"], "scene2", 4, hover_t)]
    scenes = [_scene("force space (N)", ("f_x", "f_y", "f_z"), "cube"),
              _scene("torque space (N m)", ("tau_x", "tau_y", "tau_z"), "cube")]
    fig = _figure(data, scenes, f"The {k} columns of the grasp wrench matrix")
    rank, rf, rt = (int(np.linalg.matrix_rank(M, tol=1e-9)) for M in (G, G[:3], G[3:]))
    summary = (f"{k} wrench columns: rank {rank} of 6 (forces span {rf} dimensions, torques {rt}); "
               f"left force space, right torque space")
    return View3D(fig, summary, {"columns": k, "rank": rank, "force_rank": rf, "torque_rank": rt})


# ----------------------------------------------------------------------------------------------- lessons 03 and 06

def wrench_space_view(normals, points, friction_coeffs, num_edges: int = 8, torque_scale=None, gamma=None) -> View3D:
    """The grasp wrench space (L1): the hull of the primitive wrenches and the Ferrari-Canny ball.

    Taught in lessons 03 and 06. The primitive wrenches are :func:`gradelib.metrics.edge_wrenches`
    (unit normal force, torques over ``torque_scale``); epsilon is
    :func:`gradelib.metrics.ferrari_canny` with ``norm="L1"``: the radius of the largest ball about
    the origin inside their convex hull, 0 outside force closure. Planar grasps have 3-D wrenches
    ``(f_x, f_y, tau/rho)``, drawn as they are. Spatial wrenches are 6-D: the view shows the hull's
    projections onto force space and onto torque space; the 6-D ball projects onto a ball of the
    same radius inside each projection (a projection can hold a larger ball, so a ball that fits a
    projection does not prove closure).

    Parameters
    ----------
    normals, points, friction_coeffs, num_edges, torque_scale, gamma
        As for :func:`gradelib.metrics.ferrari_canny`: (M, d) inward normals and points (object frame,
        metres), d = 2 or 3.

    Returns
    -------
    View3D
        ``facts``: ``epsilon`` (the radius drawn), ``wrenches`` (count of distinct primitive wrenches), ``dimension`` (3 or 6),
        ``in_closure`` (epsilon > 0).
    """
    from .metrics import edge_wrenches, ferrari_canny

    W = edge_wrenches(normals, points, friction_coeffs, num_edges=num_edges, torque_scale=torque_scale, gamma=gamma)
    W = np.unique(np.round(W.reshape(-1, W.shape[-1]), 12), axis=0)  # a frictionless contact repeats its normal
    eps = float(ferrari_canny(normals, points, friction_coeffs, norm="L1", num_edges=num_edges,
                              torque_scale=torque_scale, gamma=gamma))
    dim = W.shape[1]
    if dim == 3:
        parts = [(W, "wrench space (f_x, f_y, tau/rho)", ("f_x", "f_y", "tau / rho"))]
    else:
        parts = [(W[:, :3], "force projection", ("f_x", "f_y", "f_z")),
                 (W[:, 3:], "torque projection (over rho)", ("tau_x/rho", "tau_y/rho", "tau_z/rho"))]
    data, scenes = [], []
    for k, (P, title, labels) in enumerate(parts):
        scene = "scene" if k == 0 else f"scene{k + 1}"
        faces = _hull(P)
        if faces is not None:
            data.append(_mesh(P, faces, "convex hull of the primitive wrenches", PALETTE["hull"], 0.25, scene, k == 0))
        data.append(_points(P, "primitive wrenches", PALETTE["hull"], scene, 3))
        data[-1]["showlegend"] = k == 0
        if eps > 0:
            sv, sf = _sphere(np.zeros(3), eps)
            data.append(_mesh(sv, sf, f"largest ball about 0: epsilon = {eps:.4f}", PALETTE["ball"], 0.6, scene, k == 0))
        data.append(_points(np.zeros((1, 3)), "origin", "#222222", scene, 4, symbol="cross"))
        data[-1]["showlegend"] = k == 0
        scenes.append(_scene(title, labels, "cube"))
    fig = _figure(data, scenes, f"Grasp wrench space: epsilon = {eps:.4f}")
    closure = eps > 0
    summary = (f"{len(W)} distinct primitive wrenches in {dim}-D; " +
               (f"force closure: the largest ball about the origin has radius epsilon = {eps:.4f}" if closure else
                "not force closure: the origin is not inside the hull, epsilon = 0 (no ball drawn)") +
               ("" if dim == 3 else "; left the force projection, right the torque projection"))
    return View3D(fig, summary, {"epsilon": eps, "wrenches": len(W), "dimension": dim, "in_closure": closure})


# ----------------------------------------------------------------------------------------------- lesson 08

def point_cloud_view(cloud, normals=None, pairs=None, chosen=None, obstacle=None, rejected=None, approach=None,
                     normal_length: float = 0.01, finger_length: float = 0.04, max_points: int = 3000,
                     max_normals: int = 300, max_pairs: int = 200, seed: int = 0) -> View3D:
    """A point cloud with its estimated normals, antipodal pairs, an obstacle box and the chosen grasp.

    Taught in lesson 08. Points in metres (the cloud's frame). Display budget: at most
    ``max_points`` points, ``max_normals`` normals and ``max_pairs`` pairs are drawn, picked at random
    with ``seed`` (the summary says how many of each).

    Parameters
    ----------
    cloud : array_like, shape (N, 3)
        Points, N >= 1, finite.
    normals : array_like, shape (N, 3), optional
        One unit normal per point (drawn inward, as estimated: the course orients them into the object).
    pairs : array_like of int, shape (P, 2), optional
        Index pairs into ``cloud``: antipodal contact pairs, drawn as jaw segments.
    chosen : array_like of int, shape (2,), optional
        The chosen pair (drawn thick, with its two finger tips).
    obstacle : array_like, shape (2, 3), optional
        Lower and upper corners of an axis-aligned obstacle box (metres).
    rejected : array_like of int, shape (2,), optional
        A pair to show as rejected (dashed), e.g. the best by quality that the gripper cannot reach.
    approach : array_like, shape (3,), optional
        Approach direction of the gripper (unit, the way the fingers move in; lesson 08 comes from
        above, ``(0, 0, -1)``). With ``chosen``, the gripper is drawn: one finger per contact,
        ``finger_length`` long, back along the approach from just outside its contact, and the
        palm joining them (the swept fingers of :func:`gradelib.planning.accessible`).
    normal_length, finger_length : float
        Lengths of a drawn normal and of a finger (metres).

    Returns
    -------
    View3D
        ``facts``: ``points``, ``drawn_points``, ``normals_drawn``, ``pairs``, ``pairs_drawn``, ``chosen``.
    """
    P = as_vectors(cloud, "cloud", ndim=2)
    if P.shape[1] != 3 or len(P) < 1:
        raise ValueError(f"cloud must have shape (N, 3) with N >= 1, got {P.shape}")
    n_len = as_positive(normal_length, "normal_length", maximum=10.0)
    L = as_positive(finger_length, "finger_length", maximum=1.0)
    budgets = {k: as_count(v, k, minimum=1, maximum=10 ** 6)
               for k, v in (("max_points", max_points), ("max_normals", max_normals), ("max_pairs", max_pairs))}
    rng = np.random.default_rng(as_count(seed, "seed"))

    def pick(n, budget):
        return np.arange(n) if n <= budget else np.sort(rng.choice(n, budget, replace=False))
    shown = pick(len(P), budgets["max_points"])
    data = [_points(P[shown], f"cloud ({len(shown)} of {len(P)} points)", PALETTE["cloud"], size=2)]
    facts = {"points": len(P), "drawn_points": len(shown), "normals_drawn": 0, "pairs": 0, "pairs_drawn": 0, "chosen": None}
    if normals is not None:
        Nn = as_vectors(normals, "normals", ndim=2)
        if Nn.shape != P.shape:
            raise ValueError(f"normals must have the shape of cloud {P.shape}, got {Nn.shape}")
        k = pick(len(P), budgets["max_normals"])
        data.append(_segments(P[k], P[k] + n_len * Nn[k], f"normals ({len(k)} drawn, into the object)", PALETTE["force"], width=2))
        facts["normals_drawn"] = len(k)
    def as_pairs(x, name, shape, ndim):
        a = np.asarray(x)
        if a.dtype.kind not in "iu" or a.shape[-1:] != (2,) or a.ndim != ndim:
            raise ValueError(f"{name} must be integer indices of shape {shape}, got dtype {a.dtype} shape {a.shape}")
        if a.size and (a.min() < 0 or a.max() >= len(P)):
            raise ValueError(f"{name} must index cloud (0 to {len(P) - 1}), got values from {a.min()} to {a.max()}")
        return a
    if pairs is not None:
        pr = as_pairs(pairs, "pairs", "(P, 2)", 2)
        k = pick(len(pr), budgets["max_pairs"])
        data.append(_segments(P[pr[k, 0]], P[pr[k, 1]], f"antipodal pairs ({len(k)} of {len(pr)})", PALETTE["pair"], width=2))
        facts["pairs"], facts["pairs_drawn"] = len(pr), len(k)
    if chosen is not None:
        c = as_pairs(chosen, "chosen", "(2,)", 1)
        a, b = P[c[0]], P[c[1]]
        data.append(_segments([a], [b], f"chosen grasp (width {np.linalg.norm(b - a) * 1000:.1f} mm)", PALETTE["chosen"], width=8))
        data.append(_points(np.stack([a, b]), "finger tips", PALETTE["chosen"], size=7, symbol="diamond"))
        facts["chosen"] = [int(c[0]), int(c[1])]
        if approach is not None:
            z = as_vectors(approach, "approach", dims=(3,), ndim=1)
            if not np.linalg.norm(z) > 1e-12:
                raise ValueError("approach must be a non-zero 3-vector")
            z = z / np.linalg.norm(z)
            out = (a - b) / np.linalg.norm(a - b)
            tips = np.stack([a + 0.007 * out, b - 0.007 * out])  # finger axes just outside the contacts
            tops = tips - L * z
            data.append(_segments(tips, tops, "gripper fingers", "#222222", width=10))
            data.append(_segments(tops[:1], tops[1:], "gripper palm", "#222222", width=10))
            facts["gripper"] = True
    if rejected is not None:
        r = as_pairs(rejected, "rejected", "(2,)", 1)
        seg = _segments([P[r[0]]], [P[r[1]]], "rejected pair", PALETTE["obstacle"], width=6)
        seg["line"]["dash"] = "dash"
        data.append(seg)
        facts["rejected"] = [int(r[0]), int(r[1])]
    if obstacle is not None:
        box = as_vectors(obstacle, "obstacle", ndim=2)
        if box.shape != (2, 3) or np.any(box[1] <= box[0]):
            raise ValueError(f"obstacle must be [[x0, y0, z0], [x1, y1, z1]] with upper > lower corner, got {box.tolist()}")
        corners = np.array([[box[i, 0], box[j, 1], box[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        faces = _hull(corners)
        data.append(_mesh(corners, faces, "obstacle", PALETTE["obstacle"], 0.35))
    fig = _figure(data, [_scene("cloud", ("x (m)", "y (m)", "z (m)"), "data")], "Point cloud, normals and grasps")
    summary = (f"{len(P)} cloud points ({len(shown)} drawn)" +
               (f", {facts['normals_drawn']} normals" if normals is not None else "") +
               (f", {facts['pairs_drawn']} of {facts['pairs']} antipodal pairs" if pairs is not None else "") +
               (", the chosen grasp" if chosen is not None else "") + (" with the gripper" if facts.get("gripper") else "") +
               (", a rejected pair (dashed)" if rejected is not None else "") + (", the obstacle" if obstacle is not None else ""))
    return View3D(fig, summary, facts)


# ----------------------------------------------------------------------------------------------- lesson 07

MAX_TRIANGLES = 4000
"""Display budget of a mesh: at most this many triangles per object (vertex clustering, :func:`decimate`)."""


def decimate(vertices, faces, max_triangles: int = MAX_TRIANGLES):
    """Fewer triangles for display, by vertex clustering (Rossignac and Borrel 1993).

    Vertices are snapped to a cubic grid and each occupied cell is replaced by the mean of its
    vertices; triangles whose corners fall in fewer than three cells vanish. The cell starts at
    1/200 of the bounding box's longest side and grows by 15% until at most ``max_triangles`` remain.
    A display simplification only: no metric is computed on the result.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
    faces : array_like of int, shape (F, 3), F >= 1
    max_triangles : int

    Returns
    -------
    (ndarray (V', 3), ndarray (F', 3))
        Unchanged when F <= ``max_triangles``.
    """
    V = as_vectors(vertices, "vertices", dims=(3,), ndim=2)
    F = np.asarray(faces)
    if F.ndim != 2 or F.shape[1:] != (3,) or len(F) == 0 or F.dtype.kind not in "iu":
        raise ValueError(f"faces must be integer triangles of shape (F, 3) with F >= 1, got dtype {F.dtype} shape {F.shape}")
    if F.min() < 0 or F.max() >= len(V):
        raise ValueError(f"faces must index vertices (0 to {len(V) - 1}), got values from {F.min()} to {F.max()}")
    budget = as_count(max_triangles, "max_triangles", minimum=4)
    if len(F) <= budget:
        return V.copy(), F.copy()
    size = np.ptp(V, axis=0).max() / 200
    while True:
        cell = np.floor((V - V.min(axis=0)) / size).astype(np.int64)
        _, label = np.unique(cell, axis=0, return_inverse=True)
        label = label.ravel()
        T = label[F]
        keep = (T[:, 0] != T[:, 1]) & (T[:, 1] != T[:, 2]) & (T[:, 0] != T[:, 2])
        T = T[keep]
        if len(T) <= budget:
            counts = np.bincount(label)
            centres = np.zeros((counts.size, 3))
            np.add.at(centres, label, V)
            centres /= counts[:, None]
            used, T = np.unique(T, return_inverse=True)
            return centres[used], T.reshape(-1, 3)
        size *= 1.15


def mesh_grasps_view(mesh, contacts, scores, score_name: str = "P(robust force closure)", lab_contacts=None,
                     lab_lifts=None, trials: int = 5, metrics=None, com=None, max_triangles: int = MAX_TRIANGLES,
                     title: str = "") -> View3D:
    """A mesh with candidate grasps as jaw segments coloured by a score, and the lab's executed grasps.

    Taught in lesson 07 (section 5). Object frame, metres.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object (decimated for display to ``max_triangles``, :func:`decimate`).
    contacts : array_like, shape (K, 2, 3)
        Candidate contact pairs, K >= 1.
    scores : array_like, shape (K,)
        One score per candidate in [0, 1] (colour: 0 red, 1 green).
    lab_contacts : array_like, shape (G, 2, 3), optional
        The executed grasps (drawn thick, labelled 0..G-1), with ``lab_lifts`` (G,) the number of
        successful lifts out of ``trials``.
    metrics : dict of str -> array_like (K,), optional
        Shown in each candidate's hover text.
    com : array_like, shape (3,), optional
        Centre of mass (a cross).

    Returns
    -------
    View3D
        ``facts``: ``triangles`` (drawn), ``triangles_mesh``, ``candidates``, ``lab_grasps``, ``best`` (index of
        the top-scored candidate), ``best_score``.
    """
    faces = getattr(mesh, "faces", None)
    verts = getattr(mesh, "vertices", None)
    if faces is None or verts is None:
        raise TypeError(f"mesh must be a trimesh.Trimesh (vertices and faces), got {type(mesh).__name__}")
    if len(faces) == 0:
        raise ValueError("mesh has no faces: nothing to draw")
    C = as_vectors(contacts, "contacts", dims=(3,), ndim=3)
    if C.shape[1] != 2 or len(C) < 1:
        raise ValueError(f"contacts must have shape (K, 2, 3) with K >= 1, got {C.shape}")
    s = np.asarray(scores)
    if s.dtype.kind not in "iuf" or s.shape != (len(C),) or not np.all(np.isfinite(s)) or s.min() < 0 or s.max() > 1:
        raise ValueError(f"scores must be {len(C)} finite numbers in [0, 1] (one per candidate), got shape {s.shape}")
    s = s.astype(float)
    trials = as_count(trials, "trials", minimum=1)
    v, f = decimate(verts, faces, max_triangles)
    data = [_mesh(v, f, f"object ({len(f)} of {len(faces)} triangles drawn)", "#bbbbbb", 0.35)]
    metrics = {} if metrics is None else dict(metrics)
    for k, m in metrics.items():
        m = np.asarray(m, dtype=float)
        if m.shape != (len(C),):
            raise ValueError(f"metrics[{k!r}] must have one value per candidate ({len(C)}), got shape {m.shape}")
        metrics[k] = m
    text = [f"candidate {j}: {score_name} {s[j]:.2f}" + "".join(f"<br>{k} {metrics[k][j]:.3g}" for k in metrics)
            for j in range(len(C))]
    mid = C.mean(axis=1)
    data.append({"type": "scatter3d", "mode": "markers", "x": mid[:, 0], "y": mid[:, 1], "z": mid[:, 2],
                 "name": f"candidates (colour: {score_name})", "text": text, "hoverinfo": "text", "scene": "scene",
                 "marker": {"size": 3, "color": s, "cmin": 0, "cmax": 1, "colorscale": "RdYlGn", "showscale": True,
                            "colorbar": {"title": {"text": score_name}, "len": 0.6}}})
    # jaw segments in 5 colour bins (one trace per bin keeps the JSON small)
    bins = np.clip((s * 5).astype(int), 0, 4)
    colours = ["#d73027", "#fc8d59", "#fee08b", "#91cf60", "#1a9850"]
    for b in range(5):
        sel = np.flatnonzero(bins == b)
        if len(sel):
            data.append(_segments(C[sel, 0], C[sel, 1], f"jaws, {score_name} {b / 5:.1f}-{(b + 1) / 5:.1f}", colours[b],
                                  width=2, text=[text[j] for j in sel]))
    facts = {"triangles": len(f), "triangles_mesh": len(faces), "candidates": len(C), "lab_grasps": 0,
             "best": int(np.argmax(s)), "best_score": float(s.max())}
    if lab_contacts is not None:
        L = as_vectors(lab_contacts, "lab_contacts", dims=(3,), ndim=3)
        lifts = np.asarray(lab_lifts if lab_lifts is not None else [], dtype=object)
        if L.shape[1] != 2 or lifts.shape != (len(L),):
            raise ValueError(f"lab_contacts (G, 2, 3) and lab_lifts (G,) must match, got {L.shape} and {lifts.shape}")
        lifts = np.array([as_count(x, "lab_lifts", minimum=0, maximum=trials) for x in lifts])
        for g in range(len(L)):
            axis = (L[g, 1] - L[g, 0]) / np.linalg.norm(L[g, 1] - L[g, 0])
            jaw = np.stack([L[g, 0] - 0.015 * axis, L[g, 1] + 0.015 * axis])
            colour = colours[min(int(lifts[g] / trials * 5), 4)]
            tr = _segments(jaw[:1], jaw[1:], f"lab grasp {g}: {lifts[g]} of {trials} lifted", colour, width=9,
                           text=[f"lab grasp {g}: {lifts[g]} of {trials} real lifts"])
            data.append(tr)
            data.append(_points(L[g], f"lab grasp {g} contacts", "#222222", size=5, symbol="diamond"))
            data[-1]["showlegend"] = False
        facts["lab_grasps"] = len(L)
        facts["lab_lifts"] = lifts.tolist()
    if com is not None:
        data.append(_points(as_vectors(com, "com", dims=(3,), ndim=1)[None], "centre of mass", "#222222", size=6, symbol="cross"))
    fig = _figure(data, [_scene("object", ("x (m)", "y (m)", "z (m)"), "data")], title or "Candidate grasps on the mesh")
    summary = (f"{len(C)} candidates coloured by {score_name} (best {s.max():.2f}, candidate {facts['best']})"
               + (f"; {facts['lab_grasps']} lab grasps, lifts {facts['lab_lifts']} of {trials}" if lab_contacts is not None else "")
               + f"; mesh drawn with {len(f)} of {len(faces)} triangles")
    return View3D(fig, summary, facts)


# ----------------------------------------------------------------------------------------------- lesson 10

def _poses(X, name):
    X = np.asarray(X, dtype=float) if not isinstance(X, (str, bytes)) else None
    if X is None or X.ndim != 3 or X.shape[1:] != (4, 4) or len(X) < 1:
        raise ValueError(f"{name} must be camera poses of shape (steps, 4, 4), got {getattr(X, 'shape', None)}")
    if not np.all(np.isfinite(X)):
        raise ValueError(f"{name} must be finite (a NaN or inf pose)")
    return X


def servo_view(P_W, runs: dict, plane_depth: float = 0.05, plane_half_width: float = 0.04, frames: int = 6) -> View3D:
    """Camera trajectories of visual-servoing runs in 3-D: the target points, each run's optical centre
    path, and its camera at a few instants with the image plane (a rectangle ``plane_depth`` in front
    of the centre, along the optical axis z).

    Taught in lesson 10 (IBVS and PBVS, the 180-degree rotation about the optical axis above all).

    Parameters
    ----------
    P_W : array_like, shape (N, 3)
        Target points, world frame, metres.
    runs : dict of str -> dict
        Each run as returned by :func:`gradelib.servo.simulate_ibvs` / ``simulate_pbvs``: needs ``X_WC``
        (steps, 4, 4), the camera pose in the world at each step.
    plane_depth, plane_half_width : float
        Where and how large the image plane is drawn (metres).
    frames : int
        Cameras drawn per run (evenly spaced in time, first and last included), 2 to 20.

    Returns
    -------
    View3D
        ``facts``: per run ``path_length_m``, ``retreat_m`` (largest distance of the optical centre
        behind its start, along the starting optical axis) and ``end_error_m`` (final centre to the
        last pose of the first run, 0 for it).
    """
    P = as_vectors(P_W, "P_W", dims=(3,), ndim=2)
    if not isinstance(runs, dict) or not runs:
        raise TypeError("runs must be a non-empty dict of name -> run (a dict with 'X_WC')")
    d = as_positive(plane_depth, "plane_depth", maximum=10.0)
    h = as_positive(plane_half_width, "plane_half_width", maximum=10.0)
    frames = as_count(frames, "frames", minimum=2, maximum=20)
    colours = ["#4477aa", "#ee6677", "#228833", "#ccbb44", "#aa3377"]
    data = [_points(P, "target points", "#222222", size=5)]
    facts = {}
    corners_C = np.array([[-h, -h, d], [h, -h, d], [h, h, d], [-h, h, d]])
    first_end = None
    for j, (name, run) in enumerate(runs.items()):
        if not isinstance(run, dict) or "X_WC" not in run:
            raise ValueError(f"runs[{name!r}] must be a run dict with 'X_WC' (camera poses), got {type(run).__name__}")
        X = _poses(run["X_WC"], f"runs[{name!r}]['X_WC']")
        c = X[:, :3, 3]
        colour = colours[j % len(colours)]
        line = {"type": "scatter3d", "mode": "lines", "x": c[:, 0], "y": c[:, 1], "z": c[:, 2], "name": f"{name}: optical centre",
                "line": {"color": colour, "width": 5}, "scene": "scene", "hoverinfo": "name"}
        data.append(line)
        pick = np.unique(np.linspace(0, len(X) - 1, frames).round().astype(int))
        starts, ends = [], []
        for k in pick:
            R, t = X[k, :3, :3], X[k, :3, 3]
            W = corners_C @ R.T + t
            for a in range(4):
                starts += [t, W[a]]
                ends += [W[a], W[(a + 1) % 4]]
        data.append(_segments(starts, ends, f"{name}: camera and image plane ({len(pick)} instants)", colour, width=2))
        axis0 = X[0, :3, 2]
        retreat = float(max(0.0, -np.min((c - c[0]) @ axis0)))
        if first_end is None:
            first_end = c[-1]
        facts[name] = {"path_length_m": float(np.sum(np.linalg.norm(np.diff(c, axis=0), axis=1))),
                       "retreat_m": retreat, "end_error_m": float(np.linalg.norm(c[-1] - first_end))}
    fig = _figure(data, [_scene("world", ("x (m)", "y (m)", "z (m)"), "data")], "Camera paths: " + ", ".join(runs))
    summary = "; ".join(f"{n}: optical centre travels {f['path_length_m'] * 100:.1f} cm, retreats {f['retreat_m'] * 100:.1f} cm "
                        f"along its starting axis" for n, f in facts.items())
    return View3D(fig, summary, facts)


# ----------------------------------------------------------------------------------------------- lesson 11

def _box(X, half):
    """The 8 corners (world) and 12 triangles of a box of half sizes ``half`` at the pose ``X``."""
    h = np.asarray(half, float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return corners @ X[:3, :3].T + X[:3, 3], faces


def lift_view(recording, parts, title: str = "", max_triangles: int = 1500) -> View3D:
    """A recorded grasp-and-lift played back: object, fingertips, palm and table, with a time slider and Play.

    Taught in lesson 11. ``recording`` is a :class:`gradelib.sim.Recording` (poses from MuJoCo's
    trajectory, no OpenGL); ``parts`` the object's geometry in its own frame, as
    :attr:`gradelib.sim.SimObject.parts` (a list of ``(vertices (V, 3), faces (F, 3))``), drawn with
    at most ``max_triangles`` triangles (:func:`decimate`).

    Returns
    -------
    View3D
        ``facts``: ``frames``, ``seconds``, ``rise_m`` (the object frame's height at the last frame
        minus the first), ``heights_m`` (its height in every frame).
    """
    for name in ("t", "object", "left", "right", "palm", "tip_size", "palm_size"):
        if not hasattr(recording, name):
            raise TypeError(f"recording must be a gradelib.sim.Recording (from sim.record_trial), got {type(recording).__name__}")
    t = np.asarray(recording.t, float)
    poses = {k: _poses(getattr(recording, k), f"recording.{k}") for k in ("object", "left", "right", "palm")}
    if t.ndim != 1 or len(t) < 1 or any(len(p) != len(t) for p in poses.values()) or not np.all(np.isfinite(t)):
        raise ValueError("recording must hold one finite time and one pose of each body per frame")
    if not isinstance(parts, (list, tuple)) or not parts:
        raise ValueError("parts must be a non-empty list of (vertices, faces) in the object's frame")
    Vs, Fs, offset = [], [], 0
    for v, f in parts:
        v = as_vectors(v, "parts vertices", dims=(3,), ndim=2)
        f = np.asarray(f)
        if f.ndim != 2 or f.shape[1:] != (3,) or len(f) == 0:
            raise ValueError(f"parts faces must have shape (F, 3) with F >= 1, got {f.shape}")
        Vs.append(v)
        Fs.append(f + offset)
        offset += len(v)
    V, F = decimate(np.vstack(Vs), np.vstack(Fs).astype(np.int64), max_triangles)
    tip_half, palm_half = np.asarray(recording.tip_size, float), np.asarray(recording.palm_size, float)

    def bodies(k):
        X = poses["object"][k]
        out = [V @ X[:3, :3].T + X[:3, 3]]
        for name, half in (("left", tip_half), ("right", tip_half), ("palm", palm_half)):
            out.append(_box(poses[name][k], half)[0])
        return out

    _, box_faces = _box(np.eye(4), np.ones(3))
    first = bodies(0)
    table = np.array([[-0.15, -0.15, 0], [0.15, -0.15, 0], [0.15, 0.15, 0], [-0.15, 0.15, 0]])
    data = [_mesh(first[0], F, "object", PALETTE["cone"], 0.8),
            _mesh(first[1], box_faces, "left fingertip", "#222222", 0.9),
            _mesh(first[2], box_faces, "right fingertip", "#222222", 0.9),
            _mesh(first[3], box_faces, "palm", "#777777", 0.9),
            _mesh(table, np.array([[0, 1, 2], [0, 2, 3]]), "table", "#cccccc", 0.5)]
    frames, steps = [], []
    for k in range(len(t)):
        b = bodies(k)
        name = f"{t[k]:.2f} s"
        frames.append({"name": name, "traces": [0, 1, 2, 3],
                       "data": [{"type": "mesh3d", "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]} for p in b]})
        steps.append({"method": "animate", "label": name,
                      "args": [[name], {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}]})
    everything = np.vstack([np.vstack(bodies(k)) for k in (0, len(t) - 1)] + [table])
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    scene = _scene("trial", ("x (m)", "y (m)", "z (m)"), "data", eye=(1.6, 0.9, 0.5))
    pad = 0.02
    for ax, a, b_ in zip(("xaxis", "yaxis", "zaxis"), lo, hi):
        scene[ax]["range"] = [float(a - pad), float(b_ + pad)]
    play = {"type": "buttons", "showactive": False, "x": 0.02, "y": 0.02, "xanchor": "left", "yanchor": "bottom",
            "buttons": [{"label": "Play", "method": "animate",
                         "args": [None, {"frame": {"duration": 60, "redraw": True}, "fromcurrent": True, "transition": {"duration": 0}}]},
                        {"label": "Pause", "method": "animate",
                         "args": [[None], {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}]}]}
    slider = {"active": 0, "currentvalue": {"prefix": "t = "}, "steps": steps, "pad": {"t": 30}, "x": 0.15, "len": 0.85}
    fig = _figure(data, [scene], title or "Grasp and lift, played back", {"sliders": [slider], "updatemenus": [play]})
    fig["frames"] = _round(frames)
    heights = poses["object"][:, 2, 3]
    rise = float(heights[-1] - heights[0])
    summary = (f"{len(t)} frames over {t[-1]:.2f} s: the object's frame rises {rise * 1000:.1f} mm "
               f"(from {heights[0] * 1000:.1f} to {heights[-1] * 1000:.1f} mm); object drawn with {len(F)} triangles")
    return View3D(fig, summary, {"frames": len(t), "seconds": float(t[-1]), "rise_m": rise, "heights_m": heights.tolist()})
