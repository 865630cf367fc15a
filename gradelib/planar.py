"""The graphical planar method: centres of rotation and Mason's moment labelling, done exactly.

Taught in lessons ``02_form_closure`` (centres of rotation of frictionless contacts) and
``03_force_closure`` (moment labelling of friction cones). Reference: Mason, *Mechanics of
Robotic Manipulation*, ch. 5; Kao, Lynch and Burdick, Springer Handbook of Robotics (2016),
ch. 37 (the homework's [1], sec. "graphical planar method").

Theory, in the conventions of :mod:`gradelib.geometry`
------------------------------------------------------
A planar twist ``t = (vx, vy, omega)`` moves the object point ``p`` with velocity
``v + omega z x p``; its power against a wrench ``w = (f, p x f)`` is ``w . t``. A contact wrench
``w`` (a normal for form closure, a cone edge for force closure) forbids the motions with
``w . t < 0`` and allows those with ``w . t >= 0``. The allowed twists form the polyhedral cone
``K = {t : W^T t >= 0}``; the grasp is first-order closure exactly when ``K = {0}`` (Farkas'
lemma: then the columns of ``W`` positively span the wrench space, the LP's criterion).

A twist with ``omega != 0`` is a rotation about its centre of rotation (CoR)
``c = (-vy, vx) / omega``, labelled ``+`` (counter-clockwise) or ``-`` (clockwise); ``omega = 0``
is a translation, a CoR "at infinity". For ``omega = +1`` the condition ``w . t >= 0`` reads
``(p - c) x f >= 0``: **c lies left of the directed line of action of f** (or on it). So each
wrench keeps the ``+`` CoRs in its left closed half-plane and the ``-`` CoRs in its right one; for
a friction cone the two edges together give Mason's labelling (``+`` left of both edges, ``-``
right of both). The feasible CoRs are the intersection of these half-planes over all contacts.

The verdict is exact: ``K`` is pointed when ``rank W = 3``, and a pointed cone in R^3 other than
``{0}`` has an extreme ray on two independent constraint planes, ``t = +-(w_i x w_j)``. So the
vertices of the labelled regions (and their directions at infinity) are found by checking every
pair; no pixel grid. Boundary cases (a single feasible point, concurrent lines) count as motion,
so closure is strict, as in :mod:`gradelib.closure`.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .closure import _normalised_points, grasp_wrench_matrix
from .validation import ArgumentTypeError, as_float_array, as_positive, as_vectors

__all__ = [
    "CoRRegions",
    "feasible_cor_regions",
    "region_polygon",
    "region_centroid",
    "rotation_power",
    "vertex_inward_normals",
    "is_inward_normal_at_vertex",
    "graphical_form_closure",
    "graphical_force_closure",
    "plot_cor_regions",
]


@dataclass(frozen=True)
class CoRRegions:
    """Exact description of the feasible centres of rotation of a planar grasp.

    Attributes
    ----------
    plus : ndarray, shape (k, 2)
        Vertices of the region of feasible counter-clockwise CoRs (``+``).
    minus : ndarray, shape (k, 2)
        Vertices of the region of feasible clockwise CoRs (``-``).
    translations : ndarray, shape (k, 2)
        Unit velocities of feasible pure translations (CoRs at infinity in the perpendicular
        direction); each non-empty ``+`` or ``-`` region is unbounded exactly when this is
        non-empty.
    full_rank : bool
        False when the wrenches span less than the plane's 3-D wrench space: then a whole line
        of twists is feasible and no vertex list describes it.
    """

    plus: np.ndarray
    minus: np.ndarray
    translations: np.ndarray
    full_rank: bool

    def __post_init__(self):
        for name in ("plus", "minus", "translations"):
            value = as_float_array(getattr(self, name), name)
            if value.size == 0:
                value = value.reshape(0, 2)
            if value.ndim != 2 or value.shape[1] != 2:
                raise ValueError(f"{name} must have shape (k, 2), got {value.shape}")
            object.__setattr__(self, name, value)
        if not isinstance(self.full_rank, (bool, np.bool_)):
            raise ArgumentTypeError(f"full_rank must be True or False, got {type(self.full_rank).__name__}")
        object.__setattr__(self, "full_rank", bool(self.full_rank))

    @property
    def closure(self) -> bool:
        """True when no CoR at all, finite or at infinity, is feasible."""
        return self.full_rank and len(self.plus) == 0 and len(self.minus) == 0 and len(self.translations) == 0


def _as_wrenches(wrenches) -> np.ndarray:
    W = as_float_array(wrenches, "wrenches")
    if W.ndim != 2 or W.shape[0] != 3:
        raise ValueError(f"wrenches must have shape (3, j), one planar wrench per column, got {W.shape}")
    return W


def _as_sign(sign) -> int:
    if isinstance(sign, (bool, np.bool_)) or not isinstance(sign, (int, np.integer)):
        raise ArgumentTypeError(f"sign must be the integer +1 or -1, got {type(sign).__name__} {sign!r:.20}")
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    return int(sign)


def _unique_rows(X: np.ndarray, tol: float) -> np.ndarray:
    out = []
    for x in X:
        if not any(np.linalg.norm(x - y) <= tol * (1.0 + np.linalg.norm(y)) for y in out):
            out.append(x)
    return np.array(out).reshape(-1, X.shape[1] if X.ndim == 2 else 2)


def feasible_cor_regions(wrenches, tol: float = 1e-9) -> CoRRegions:
    """Feasible centres of rotation allowed by the planar wrenches (columns of ``wrenches``).

    Parameters
    ----------
    wrenches : array_like, shape (3, j)
        Contact wrenches ``(fx, fy, tau)``: normals for form closure, cone edges for force
        closure (see :func:`gradelib.closure.grasp_wrench_matrix`).
    tol : float
        Tolerance of the sign test ``w . t >= 0`` on unit wrenches and unit twists, positive.
        It is relative to the wrenches' own scale: pass wrenches about a point near the contacts,
        in units of the object's size (as :func:`graphical_form_closure` and
        :func:`graphical_force_closure` do, centring and scaling the contacts as
        :mod:`gradelib.closure` does), for verdicts that do not depend on where the object is.

    Examples
    --------
    Two opposed frictionless fingers on a line leave every rotation about a point of that line:

    >>> r = feasible_cor_regions([[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]])
    >>> r.full_rank, r.closure
    (False, False)
    """
    W = _as_wrenches(wrenches)
    tol = as_positive(tol, "tol")
    norms = np.linalg.norm(W, axis=0, keepdims=True)
    if np.any(norms == 0):
        raise ValueError("wrenches must not contain zero columns")
    Wn = W / norms
    if np.linalg.matrix_rank(Wn) < 3:
        empty = np.zeros((0, 2))
        return CoRRegions(empty, empty, empty, False)
    rays = []
    for i, j in combinations(range(Wn.shape[1]), 2):
        t = np.cross(Wn[:, i], Wn[:, j])
        norm = np.linalg.norm(t)
        if norm <= 1e-12:
            continue
        t = t / norm
        for s in (t, -t):
            if np.all(Wn.T @ s >= -tol):
                rays.append(s)
    rays = np.array(rays).reshape(-1, 3)
    omega = rays[:, 2]
    rot = np.abs(omega) > tol
    centres = np.stack([-rays[rot, 1], rays[rot, 0]], axis=1) / omega[rot, None]
    plus = _unique_rows(centres[omega[rot] > 0], 1e-9)
    minus = _unique_rows(centres[omega[rot] < 0], 1e-9)
    v = rays[~rot, :2]
    v = v / np.linalg.norm(v, axis=1, keepdims=True) if len(v) else v.reshape(0, 2)
    return CoRRegions(plus, minus, _unique_rows(v, 1e-9), True)


def _as_box(box) -> np.ndarray:
    """``box = (xmin, xmax, ymin, ymax)`` as finite floats with ``xmin < xmax`` and ``ymin < ymax``."""
    box = as_float_array(box, "box")
    if box.shape != (4,) or box[0] >= box[1] or box[2] >= box[3]:
        raise ValueError(f"box must be (xmin, xmax, ymin, ymax) with xmin < xmax and ymin < ymax, got {box.tolist()}")
    return box


def region_polygon(wrenches, sign: int, box) -> np.ndarray:
    """Polygon of the ``sign`` (+1 or -1) CoR region clipped to ``box = (xmin, xmax, ymin, ymax)``.

    Half-plane clipping (Sutherland-Hodgman) of the box by ``sign * ((p - c) x f) >= 0`` for each
    wrench; exact inside the box. Returns the vertices (k, 2) in order; empty when the region
    misses the box (or is a point or segment, which has no area to draw).
    """
    W = _as_wrenches(wrenches)
    sign = _as_sign(sign)
    xmin, xmax, ymin, ymax = _as_box(box)
    poly = [np.array(v, float) for v in [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)]]
    for fx, fy, tau in W.T:
        # (p - c) x f = tau - (c_x fy - c_y fx) >= 0 for sign +1
        def value(c):
            return sign * (tau - (c[0] * fy - c[1] * fx))

        out = []
        for a, b in zip(poly, poly[1:] + poly[:1]):
            va, vb = value(a), value(b)
            if va >= 0:
                out.append(a)
            if (va >= 0) != (vb >= 0):
                out.append(a + (b - a) * va / (va - vb))
        poly = out
        if not poly:
            break
    return np.array(poly).reshape(-1, 2)


def _polygon_centroid(poly: np.ndarray):
    """Area centroid of a simple polygon (vertices in order) by the shoelace formula; None if flat."""
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    if abs(area) <= 1e-12 * (1.0 + np.ptp(poly, axis=0).max() ** 2):
        return None
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)


def region_centroid(wrenches, sign: int, box=None):
    """Area centroid of the ``sign`` (+1 or -1) region of feasible centres of rotation.

    Taught in lesson ``02_form_closure``: the vertices of a region lie on two normal lines
    (a rotation about them slides along two contacts); the centroid of a region with area is an
    **interior** point, about which the rotation lifts off every contact (``w_i . t > 0`` for
    all ``i``).

    A bounded region (no feasible translation) is the convex hull of its exact vertices from
    :func:`feasible_cor_regions`; an unbounded one needs ``box`` and is clipped to it by
    :func:`region_polygon`.

    Parameters
    ----------
    wrenches : array_like, shape (3, j)
    sign : int
        +1 for counter-clockwise, -1 for clockwise centres of rotation.
    box : (xmin, xmax, ymin, ymax), optional
        Required when the region is unbounded; checked (finite, ``xmin < xmax``, ``ymin < ymax``)
        whenever it is given.

    Returns
    -------
    ndarray, shape (2,), or None when the region is empty or has no area (a point, a segment).
    """
    W = _as_wrenches(wrenches)
    sign = _as_sign(sign)
    if box is not None:
        box = _as_box(box)  # validated even when the region is bounded and box is not used
    r = feasible_cor_regions(W)
    if not r.full_rank:
        raise ValueError("wrenches must span the planar wrench space (rank 3) for the regions to be polygons")
    verts = r.plus if sign == 1 else r.minus
    if len(verts) == 0:
        return None
    if len(r.translations) == 0:
        if len(verts) < 3:
            return None
        centre = verts.mean(axis=0)
        order = np.argsort(np.arctan2(verts[:, 1] - centre[1], verts[:, 0] - centre[0]))
        return _polygon_centroid(verts[order])
    if box is None:
        raise ValueError("the region is unbounded (a translation is feasible): pass box = (xmin, xmax, ymin, ymax)")
    poly = region_polygon(W, sign, box)
    return _polygon_centroid(poly) if len(poly) >= 3 else None


def rotation_power(wrenches, centre, sign: int) -> np.ndarray:
    """Power ``w_i . t`` of each wrench against the unit rotation ``sign`` about ``centre``.

    The twist of a rotation with angular velocity ``sign`` (+1 counter-clockwise) about ``c`` is
    ``t = sign (c_y, -c_x, 1)``, and ``w . t = sign ((p - c) x f)``. The rotation is first-order
    feasible when every value is ``>= 0``; a zero means ``c`` is on that contact's line (the
    contact slides), all positive means ``c`` is interior to the region (every contact lifts off).

    Parameters
    ----------
    wrenches : array_like, shape (3, j)
    centre : array_like, shape (2,)
    sign : int, +1 or -1

    Returns
    -------
    ndarray, shape (j,)

    Examples
    --------
    >>> rotation_power([[0.0], [1.0], [0.0]], [-1.0, 0.0], +1)  # push +y at the origin, CoR to its left
    array([1.])
    """
    W = _as_wrenches(wrenches)
    sign = _as_sign(sign)
    c = as_float_array(centre, "centre")
    if c.shape != (2,):
        raise ValueError(f"centre must have shape (2,), got {c.shape}")
    return sign * (W.T @ np.array([c[1], -c[0], 1.0]))


def vertex_inward_normals(vertices, k: int) -> np.ndarray:
    """Inward unit normals of the two edges of a convex polygon that meet at vertex ``k``.

    Taught in lesson ``02_form_closure``: a frictionless finger at a vertex can push only along
    a direction of the cone spanned by these two normals (any other direction has a component
    along one of the edges that nothing resists); lesson 02 uses it to decide the homework's
    ambiguous "normal 5 is 22.5 degrees from the vertical".

    Parameters
    ----------
    vertices : array_like, shape (V, 2)
        Vertices of a convex polygon, in order (either orientation).
    k : int
        Index of the vertex.

    Returns
    -------
    ndarray, shape (2, 2)
        Rows: the inward normal of the edge (k-1, k), then of the edge (k, k+1).

    Examples
    --------
    >>> vertex_inward_normals([[0, 0], [1, 0], [1, 1], [0, 1]], 0)
    array([[1., 0.],
           [0., 1.]])
    """
    V = as_float_array(vertices, "vertices")
    if V.ndim != 2 or V.shape[1] != 2 or V.shape[0] < 3:
        raise ValueError(f"vertices must have shape (V, 2) with V >= 3, got {V.shape}")
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -len(V) <= k < len(V):
        raise ValueError(f"k must be a vertex index in [0, {len(V)}), got {k!r}")
    x, y = V[:, 0], V[:, 1]
    orientation = np.sign(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))  # +1 counter-clockwise
    if orientation == 0:
        raise ValueError("vertices must enclose an area")
    if np.any(np.all(V == np.roll(V, -1, axis=0), axis=1)):
        raise ValueError("vertices must not repeat a vertex (consecutive vertices coincide)")
    prev, here, nxt = V[k - 1], V[k], V[(k + 1) % len(V)]
    out = []
    for a, b in ((prev, here), (here, nxt)):
        e = (b - a) / np.linalg.norm(b - a)
        out.append(orientation * np.array([-e[1], e[0]]) + 0.0)  # left of the edge for a CCW polygon
    return np.array(out)


def is_inward_normal_at_vertex(vertices, k: int, direction, tol: float = 1e-12) -> bool:
    """True when ``direction`` lies in the cone of inward normals at vertex ``k`` (closed).

    The cone is spanned by :func:`vertex_inward_normals`; membership is
    ``direction = a n_1 + b n_2`` with ``a, b >= 0`` (a 2 x 2 solve).
    """
    N = vertex_inward_normals(vertices, k)
    d = as_float_array(direction, "direction")
    tol = as_positive(tol, "tol")
    if d.shape != (2,) or not np.any(d):
        raise ValueError(f"direction must be a non-zero vector of shape (2,), got {d.tolist()}")
    d = d / np.max(np.abs(d))
    d = d / np.linalg.norm(d)
    det = N[0, 0] * N[1, 1] - N[0, 1] * N[1, 0]
    if abs(det) <= 1e-12:  # a straight angle: the cone is the single normal of both edges
        return bool(np.all(np.abs(d - N[0]) <= tol))
    coeffs = np.linalg.solve(N.T, d)
    return bool(np.all(coeffs >= -tol))


def graphical_form_closure(normals, points) -> bool:
    """Form closure by the graphical method: True when no centre of rotation is feasible.

    Parameters
    ----------
    normals : array_like, shape (M, 2)
        Inward contact normals.
    points : array_like, shape (M, 2)
        Contact points (any unit, anywhere: they are centred and scaled to unit RMS radius
        first, as :mod:`gradelib.closure` does, so the verdict agrees with the LP's for grasps
        translated by 1e6 or scaled by 1e-6).

    Examples
    --------
    >>> graphical_form_closure([[1, 0], [-1, 0], [0, 1], [0, -1]], [[-1, -0.5], [1, 0.5], [-0.5, -1], [0.5, 1]])
    True
    """
    return feasible_cor_regions(_planar_wrenches(normals, points, 0.0, names=("normals", "points"), normalise=True)).closure


def graphical_force_closure(forces, points, friction_coeffs) -> bool:
    """Force closure by Mason's moment labelling: True when no point gets a common label.

    Parameters
    ----------
    forces : array_like, shape (M, 2)
        Inward contact forces (normals).
    points : array_like, shape (M, 2)
        Contact points (centred and scaled first, as in :func:`graphical_form_closure`).
    friction_coeffs : float or array_like, shape (M,)

    Examples
    --------
    >>> graphical_force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5)
    True
    """
    return feasible_cor_regions(_planar_wrenches(forces, points, friction_coeffs, normalise=True)).closure


def _planar_wrenches(forces, points, friction_coeffs, names=("forces", "points"), normalise=False) -> np.ndarray:
    forces = as_float_array(forces, names[0])
    if forces.ndim != 2 or forces.shape[1] != 2:
        raise ValueError(f"{names[0]} must have shape (M, 2) for the planar method, got {forces.shape}")
    points = as_vectors(points, names[1], ndim=2)
    if normalise and points.shape == forces.shape:
        points = _normalised_points(points)
    return grasp_wrench_matrix(forces, points, friction_coeffs, names=names)


def plot_cor_regions(
    ax, forces, points, friction_coeffs=0.0, outline=None, box=None, title=None, labels=None, arrow=0.8
):
    """Draw a planar grasp and its labelled CoR regions on the matplotlib axes ``ax``.

    Draws the object ``outline`` (polygon vertices, optional), each contact with its inward normal
    (frictionless) or its two cone edges, the dashed lines of action, the ``+`` region (blue) and
    ``-`` region (red) clipped to ``box``, their exact vertices, and the verdict in the title.
    ``labels`` names the contacts (default 1, 2, ...); ``arrow`` is the drawn force length.

    Returns
    -------
    CoRRegions
        The exact regions, so a caller can print or test what is drawn.
    """
    W = _planar_wrenches(forces, points, friction_coeffs)
    forces = np.asarray(forces, float)
    points = np.asarray(points, float)
    arrow = as_positive(arrow, "arrow")
    if not all(hasattr(ax, attr) for attr in ("fill", "plot", "annotate", "set_xlim")):
        raise ArgumentTypeError(f"ax must be matplotlib axes, got {type(ax).__name__}")
    if labels is not None and (isinstance(labels, str) or not hasattr(labels, "__len__")):
        raise ArgumentTypeError(f"labels must be a sequence with one label per contact, got {type(labels).__name__}")
    if labels is not None and len(labels) != len(points):
        raise ValueError(f"labels must name each of the {len(points)} contacts, got {len(labels)}")
    if outline is not None:
        outline = as_float_array(outline, "outline")
        if outline.ndim != 2 or outline.shape[1] != 2:
            raise ValueError(f"outline must have shape (V, 2), got {outline.shape}")
    regions = feasible_cor_regions(W)
    if box is None:
        lo, hi = points.min(axis=0), points.max(axis=0)
        pad = 0.6 * max(hi - lo) + 1.0
        box = (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)
    if outline is not None:
        o = np.asarray(outline, float)
        ax.fill(o[:, 0], o[:, 1], facecolor="0.9", edgecolor="0.3", lw=1.2, zorder=1)
    for sign, colour, name in ((1, "tab:blue", "+"), (-1, "tab:red", "\N{MINUS SIGN}")):
        poly = region_polygon(W, sign, box)
        if len(poly) >= 3:
            ax.fill(poly[:, 0], poly[:, 1], facecolor=colour, alpha=0.25, edgecolor=colour, zorder=2)
            cx, cy = poly.mean(axis=0)
            ax.text(cx, cy, name, color=colour, fontsize=18, ha="center", va="center", weight="bold", zorder=5)
        verts = regions.plus if sign == 1 else regions.minus
        if len(verts):
            ax.plot(verts[:, 0], verts[:, 1], "o", color=colour, ms=4, zorder=4)
    mus = np.broadcast_to(np.asarray(friction_coeffs, float), (len(points),))
    labels = [str(k + 1) for k in range(len(points))] if labels is None else [str(x) for x in labels]
    col = 0
    for k, (p, mu) in enumerate(zip(points, mus)):
        ncols = 1 if mu == 0 else 2
        for f in W[:2, col : col + ncols].T:
            u = f / np.linalg.norm(f)
            ends = np.array([p - 20 * u, p + 20 * u])
            ax.plot(ends[:, 0], ends[:, 1], ls="--", lw=0.7, color="0.45", zorder=2)
            ax.annotate("", xy=p, xytext=p - arrow * u, arrowprops=dict(arrowstyle="->", lw=1.6, color="k"), zorder=6)
        col += ncols
        ax.plot(*p, "ko", ms=4, zorder=6)
        ax.annotate(labels[k], p, textcoords="offset points", xytext=(6, 6), fontsize=10, zorder=6)
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    ax.set_aspect("equal")
    verdict = "closure" if regions.closure else "not closure"
    ax.set_title(f"{title}: {verdict}" if title else verdict)
    return regions
