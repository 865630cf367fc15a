"""Grasp quality metrics: Ferrari-Canny, grasp-matrix measures, soft fingers, gravity resistance,
and robust (Monte Carlo) force closure.

Taught in lesson ``06_grasp_quality_metrics``. Conventions as in :mod:`gradelib.geometry`:
normals point into the object (mesh and point-cloud normals point outward: callers flip them),
wrench = (force, torque) about the object origin, SI units.

Definitions used here (each is one of several in the literature; the lesson compares them):

* **Ferrari-Canny epsilon** (Ferrari and Canny 1992): the radius of the largest ball about the
  origin inside the set of wrenches the grasp can apply with bounded contact forces. Each
  contact's cone is replaced by ``num_edges`` edges of unit normal force; torques are divided by
  the length ``torque_scale`` so forces and torques are comparable. ``norm="L1"``: the sum of
  normal forces is at most 1, the set is the convex hull of the union of all edge wrenches.
  ``norm="Linf"``: each normal force is at most 1, the set is the Minkowski sum of the contacts'
  sets ``conv({0} U edges_i)``, evaluated exactly through its support function over candidate facet
  normals (:func:`ferrari_canny` argues why; qhull on the whole sum is kept as ``method="hull"``).
  Outside force closure (origin not interior) epsilon is 0.
* **Grasp-matrix measures** of the hard-contact grasp map ``G`` (6 x 3M, :func:`gradelib.socp.grasp_map`)
  with its torque rows divided by the same length ``torque_scale`` as Ferrari-Canny (newtons and
  newton-metres are not comparable otherwise, and the numbers would change with the unit of
  length): the minimum singular value; the wrench-ellipsoid volume ``prod(sigma_i) = sqrt(det(G G^T))``,
  the volume (up to the unit ball's constant) of the wrenches produced by unit-norm stacked contact
  forces; the isotropy index ``sigma_min / sigma_max``.
* **Soft fingers**: a contact transmits ``(f_x, f_y, f_z)`` in its frame and a torsional moment
  ``tau`` about the normal, with ``||(f_x, f_y)|| <= mu f_z`` and ``|tau| <= gamma f_z``; ``gamma``
  is a length (metres), ``(2/3) mu a`` for a patch of radius ``a`` under uniform pressure
  (:func:`pad_gamma`). That box-shaped set treats slip and spin as independent ("decoupled"); a
  patch that slides and spins at once uses the same friction for both, which the elliptic model
  ``||(f_x/mu, f_y/mu, tau/gamma)|| <= f_z`` (MuJoCo's elliptic cone with ``condim=4``) captures.

The statistics live in :mod:`gradelib.stats`; the lab report's QP and its real trials scored by these metrics in
:mod:`gradelib.lab_report`.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .closure import _force_closure_batch, _two_contact_verdicts, _unit, is_in_force_closure, two_contact_force_closure
from .geometry import contact_frame, cross_matrix, wrench
from .socp import grasp_map
from . import stats
from .validation import ArgumentTypeError, as_choice, as_coefficients, as_bool, as_count, as_float_array, as_nonnegative, as_positive, as_real_scalar, as_unit_vectors, as_vectors, check_work

__all__ = [
    "edge_wrenches",
    "ferrari_canny",
    "MAX_EDGES",
    "L1_MAX_POINTS",
    "LINF_MAX_NORMALS",
    "LINF_HULL_MAX_POINTS",
    "grasp_matrix_measures",
    "soft_finger_basis",
    "soft_grasp_map",
    "gravity_resistance",
    "two_contact_soft",
    "robust_force_closure",
    "ROBUST_MAX_CONTACT_SAMPLES",
    "two_finger_metrics",
    "PAD_PATCH_RADIUS",
    "PAD_GAMMA",
    "pad_gamma",
    "hertz_contact_radius",
    "soft_hold_force",
    "METRICS",
    "LOWER_IS_BETTER",
]

PAD_PATCH_RADIUS = 0.004
"""Radius (m) of a fingertip pad's contact patch used by the course: 4 mm. A rubber pad (Young's
modulus 2-5 MPa) of a parallel-jaw gripper pressed with 10-30 N on a rigid object whose surface is
curved with radius 1-2 cm gives Hertz radii of about 2-5 mm (:func:`hertz_contact_radius`;
lesson 06 prints the table). Lesson 06 argues the value and shows how its conclusions move with it."""


def pad_gamma(mu: float, radius: float = PAD_PATCH_RADIUS, pressure: str = "uniform") -> float:
    """Torsional friction length ``gamma`` (m) of a circular patch of ``radius`` with friction ``mu``.

    The patch spins about its normal when the friction moment ``int mu p(r) r dA`` is used up.
    With uniform pressure ``f_z / (pi a^2)`` over the disc of radius ``a``,
    ``int_0^a mu (f_z / (pi a^2)) r 2 pi r dr = (2/3) mu a f_z``, so ``gamma = (2/3) mu a``.
    With Hertz's pressure ``p0 sqrt(1 - r^2/a^2)``, ``p0 = 3 f_z / (2 pi a^2)`` (Johnson,
    *Contact Mechanics*, 1985, ch. 4), ``gamma = (3 pi / 16) mu a``, 11.6% less. Taught in lesson 06.

    Parameters
    ----------
    mu : float, friction coefficient (>= 0).
    radius : float, patch radius ``a`` in metres (default :data:`PAD_PATCH_RADIUS`).
    pressure : ``"uniform"`` (default) or ``"hertz"``.

    Examples
    --------
    >>> round(pad_gamma(0.5, 0.004), 6)
    0.001333
    >>> round(pad_gamma(0.5, 0.004, "hertz"), 6)
    0.001178
    """
    mu = as_nonnegative(mu, "mu")
    radius = as_nonnegative(radius, "radius")
    if as_choice(pressure, "pressure", ("uniform", "hertz")) == "uniform":
        return 2.0 / 3.0 * mu * radius
    return 3.0 * np.pi / 16.0 * mu * radius


PAD_GAMMA = pad_gamma(0.5)
"""The course's soft-finger ``gamma`` (m): ``pad_gamma(0.5)`` = 1.33 mm, for the lab's friction 0.5.
The lab's own value 0.1, read as a length, would be a 30 cm patch (lesson 06). Used by lessons 06,
07, 08, 11, :mod:`gradelib.sim` and ``benchmarks/real_trials.py``."""


def hertz_contact_radius(force, curvature_radius, youngs_modulus, poisson_ratio: float = 0.5):
    """Hertz contact radius (m) of an elastic pad pressed on a rigid curved surface.

    ``a = (3 F R / (4 E*))^(1/3)`` with ``E* = E / (1 - nu^2)`` (the object rigid), for a sphere of
    radius ``R`` on a flat, or equivalently a flat pad on a surface curved with radius ``R``
    (Johnson, *Contact Mechanics*, 1985, eq. 4.22). Rubber: ``E`` 1-5 MPa, ``nu`` 0.5. Valid while
    ``a << R``. Vectorised over its arguments. Taught in lesson 06 (the pad's ``gamma``).

    Parameters
    ----------
    force : float or array, normal force F (N, > 0).
    curvature_radius : float or array, R (m, > 0).
    youngs_modulus : float or array, E of the pad (Pa, > 0).
    poisson_ratio : float, nu of the pad, in [0, 0.5].

    Examples
    --------
    >>> round(1000 * float(hertz_contact_radius(20.0, 0.015, 3e6)), 2)
    3.83
    """
    F = as_float_array(force, "force")
    R = as_float_array(curvature_radius, "curvature_radius")
    E = as_float_array(youngs_modulus, "youngs_modulus")
    for name, v in (("force", F), ("curvature_radius", R), ("youngs_modulus", E)):
        if np.any(v <= 0):
            raise ValueError(f"{name} must be positive, got min {np.min(v):g}")
    nu = as_real_scalar(poisson_ratio, "poisson_ratio")
    if not 0.0 <= nu <= 0.5:
        raise ValueError(f"poisson_ratio must be in [0, 0.5], got {nu:g}")
    e_star = E / (1.0 - nu * nu)
    return np.cbrt(3.0 * F * R / (4.0 * e_star))


def _contacts(normals, points, friction_coeffs, names=("normals", "points", "friction_coeffs")):
    """Validated (M, d) unit normals, (M, d) points and (M,) friction; ``names`` are the caller's."""
    normals = as_unit_vectors(normals, names[0], ndim=2)
    points = as_vectors(points, names[1], ndim=2)
    if normals.shape[0] == 0:
        raise ValueError(f"{names[0]} must hold at least one contact, got shape {normals.shape}")
    if points.shape != normals.shape:
        raise ValueError(f"{names[1]} must have the shape of {names[0]} {normals.shape}, got {points.shape}")
    mus = as_coefficients(friction_coeffs, names[2], (normals.shape[0],))
    return normals, points, mus


def _held_contacts(normals, points, friction_coeffs, mass, com, what: str):
    """Checked 3-D contacts (:func:`_contacts`), mass (kg) and centre of mass (3,) of a grasp holding its weight."""
    normals, points, mus = _contacts(normals, points, friction_coeffs)
    if normals.shape[1] != 3:
        raise ValueError(f"normals must be 3-D for {what}, got shape {normals.shape}")
    return normals, points, mus, as_positive(mass, "mass"), as_vectors(com, "com", dims=(3,), ndim=1)


def edge_wrenches(normals, points, friction_coeffs, num_edges: int = 8, torque_scale=None, gamma=None,
                  torsion: str = "decoupled"):
    """Edge wrenches of unit normal force, torques divided by ``torque_scale``: (M, k, n).

    ``torque_scale=None`` uses the largest contact distance from the origin. With ``gamma`` (3-D
    soft fingers, a length in metres) the torsional moment about the normal joins the edges,
    limited by ``torsion`` (see :func:`gravity_resistance`):

    * ``"decoupled"`` (the box ``||f_t|| <= mu f_z``, ``|tau| <= gamma f_z``): every edge appears
      twice, with ``+-gamma n`` added, k = 2 num_edges. These corners lie outside the elliptic cone
      (full slip force and full spin moment at once).
    * ``"elliptic"`` (``||(f_t / mu, tau / gamma)|| <= f_z``): points on that cone, inscribed in it:
      the ``num_edges`` friction edges at latitude 0, the same azimuths at latitudes ``+-45`` degrees
      (``f_t = mu cos(45) t``, ``tau = +-gamma sin(45)``) and the two pure twists ``tau = +-gamma``:
      k = 3 num_edges + 2. The ``(||f_t|| / mu, tau / gamma)`` section is the regular octagon
      inscribed in the unit circle, so no edge lies outside the elliptic cone.

    Taught in lesson 06 (``torsion`` in section 4).
    """
    normals, points, mus = _contacts(normals, points, friction_coeffs)
    num_edges = as_count(num_edges, "num_edges", minimum=3, maximum=MAX_EDGES)
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    d = normals.shape[1]
    rho = _torque_scale(points, torque_scale)
    T = contact_frame(normals)
    if d == 2:
        dirs = np.array([[1.0], [-1.0]])  # (2, 1): +t, -t
        tang = dirs[None, :, :] * T[:, None, :, 0]  # (M, 2, 2)
    else:
        a = 2 * np.pi * np.arange(num_edges) / num_edges
        tang = np.cos(a)[None, :, None] * T[:, None, :, 0] + np.sin(a)[None, :, None] * T[:, None, :, 1]
    edges = normals[:, None, :] + mus[:, None, None] * tang
    W = wrench(edges, points[:, None, :])
    if gamma is not None and d == 3:
        gamma = as_nonnegative(gamma, "gamma")
        twist = np.concatenate([np.zeros_like(normals), gamma * normals], axis=1)[:, None, :]
        if torsion == "decoupled":
            W = np.concatenate([W + twist, W - twist], axis=1)
        else:
            c = np.sqrt(0.5)  # cos 45 = sin 45
            mid = wrench(normals[:, None, :] + c * mus[:, None, None] * tang, points[:, None, :])
            pure = wrench(normals[:, None, :], points[:, None, :])
            W = np.concatenate([W, mid + c * twist, mid - c * twist, pure + twist, pure - twist], axis=1)
    W[..., d:] /= rho
    return W


def _epsilon(points: np.ndarray, dim: int) -> float:
    """Largest ball about 0 inside conv(points), or 0 when 0 is not interior (or the hull is flat)."""
    if np.linalg.matrix_rank(points - points.mean(axis=0)) < dim:
        return 0.0
    try:
        hull = ConvexHull(points)
    except QhullError:
        return 0.0
    offsets = -hull.equations[:, -1]  # unit normals: distance of each facet plane from the origin
    return float(max(0.0, offsets.min()))


def ferrari_canny(normals, points, friction_coeffs, norm: str = "L1", num_edges: int = 8, torque_scale=None, gamma=None,
                  method: str = "facets", torsion: str = "decoupled") -> float:
    """Ferrari-Canny epsilon in the L1 or L-infinity norm (see the module docstring).

    Parameters
    ----------
    normals : (M, d) inward contact normals (any positive length), d = 2 or 3.
    points : (M, d) contact points, object frame, metres.
    friction_coeffs : float or (M,), non-negative.
    norm : ``"L1"`` (the hull of the union of the edge wrenches) or ``"Linf"`` (their Minkowski sum).
    num_edges : int >= 3, edges per friction cone in 3-D (the plane always has 2).
    torque_scale : positive length (m) dividing the torques; ``None``: the largest contact distance.
    gamma : non-negative torsional friction length (m) for 3-D soft fingers, or ``None`` (hard).
    method : ``"facets"`` (default) or ``"hull"`` (the reference: qhull on the whole Minkowski sum).
        Only ``norm="Linf"`` has two methods; ``"L1"`` always takes the hull of its M k points.
    torsion : ``"decoupled"`` (default, the box) or ``"elliptic"`` (edges inscribed in the
        elliptic soft-finger cone): how :func:`edge_wrenches` bounds the torsion when ``gamma`` is given.

    Returns
    -------
    float, dimensionless (newtons per newton of normal force); 0 outside force closure.

    Notes
    -----
    **L-infinity by the support function (``method="facets"``), and why it is exact.** The set is
    ``S = P_1 + ... + P_M`` with ``P_i = conv({0} U edges_i)``, and the support function of a
    Minkowski sum is the sum of the supports: ``h_S(u) = sum_i max(0, max_j u . w_ij)``.

    1. If the ball of radius ``r`` about 0 lies in ``S``, then ``h_S(u) >= r`` for every unit ``u``;
       and a full-dimensional ``S`` is the intersection of its facet half-spaces, so epsilon is
       ``min h_S(u)`` over the unit facet normals. Hence epsilon is ``min h_S(u)`` over ANY finite
       set of unit vectors that contains the facet normals: extra candidates cannot lower it.
    2. The face of ``S`` maximising ``u`` is ``F_1 + ... + F_M``, ``F_i`` the face of ``P_i``
       maximising ``u``. At a facet the spans ``lin(F_i)`` add up to a hyperplane (dimension
       n - 1). Faces ``G_i`` of ``F_i`` can be chosen with dimensions summing to n - 1 and
       independent spans (add the contacts one at a time: for a subspace ``A`` and a polytope ``F``
       some face ``G`` of ``F`` has ``lin G`` meeting ``A`` only in 0 and ``dim G = dim(A + lin F) -
       dim A``: the face holding a vertex of the fibre of ``F`` over a generic point of its
       projection along ``A``). The facet normal is then the unit vector orthogonal to all of the
       ``lin G_i``.
    3. So the candidates are the two unit normals of every tuple of faces, one face per contact
       (a vertex contributes nothing), whose dimensions sum to n - 1. Each ``P_i`` is one contact's
       pyramid (num_edges + 1 points spanning 3 dimensions, 4 with ``gamma``): its faces come from
       qhull in its own span. Three spatial contacts with 8 edges give about 3,400 tuples, where
       the Minkowski sum's hull has 690 vertices and about 72,000 simplicial facets.

    The two methods agree to round-off (``tests/test_metrics.py``; ``benchmarks/metrics.py`` on
    1,000 random grasps). Values below ``1e-12`` times the size of ``S`` are round-off of a zero
    epsilon (the origin on the boundary) and reported as 0. Size limits, checked before any work:
    :data:`LINF_MAX_NORMALS` (facets), :data:`LINF_HULL_MAX_POINTS` (hull), :data:`L1_MAX_POINTS` (L1)
    and :data:`MAX_EDGES`. Taught in lesson 06.

    Examples
    --------
    Planar antipodal pair at (-+1, 0), mu = 1, torque scale 1: 1/sqrt(1 + 1 + 1).

    >>> round(ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 1.0), 6)
    0.57735
    >>> round(ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 1.0, "Linf"), 6)
    0.816497
    """
    norm = as_choice(norm, "norm", ("L1", "Linf"))
    method = as_choice(method, "method", ("facets", "hull"))
    W = edge_wrenches(normals, points, friction_coeffs, num_edges, torque_scale, gamma, torsion)
    M, k, n = W.shape
    if norm == "L1":
        if M * k > L1_MAX_POINTS:
            raise ValueError(f"ferrari_canny(norm='L1') with {M} contacts and {k} edge wrenches each needs the hull of "
                             f"{M * k} points, more than the limit L1_MAX_POINTS = {L1_MAX_POINTS}; use fewer contacts or num_edges")
        return _epsilon(W.reshape(-1, n), n)
    if method == "facets":
        return _epsilon_linf_facets(W, pyramid=gamma is None)
    return _epsilon_linf_hull(W)


def _epsilon_linf_hull(W: np.ndarray) -> float:
    """The reference L-infinity epsilon: qhull on every point of the Minkowski sum."""
    M, k, n = W.shape
    if float(k + 1) ** M > LINF_HULL_MAX_POINTS:
        raise ValueError(f"ferrari_canny(norm='Linf', method='hull') with {M} contacts and {k} edge wrenches each "
                         f"needs the hull of {(k + 1) ** M} points, more than the limit LINF_HULL_MAX_POINTS = "
                         f"{LINF_HULL_MAX_POINTS}; use method='facets'")
    sets = [np.vstack([np.zeros(n), W[i]]) for i in range(M)]
    total = sets[0]
    for s in sets[1:]:
        total = (total[:, None, :] + s[None, :, :]).reshape(-1, n)
    return _epsilon(total, n)


MAX_EDGES = 64
"""Largest ``num_edges`` per friction cone accepted by :func:`edge_wrenches`, :func:`ferrari_canny` and
:func:`robust_force_closure` (lesson 06 goes up to 64). The L1 hull of many edges on few contacts is
qhull's hardest case: lesson 06's ring with 64 edges (192 points in 6-D) takes seconds, 256 edges
did not finish in minutes."""

L1_MAX_POINTS = 1000
"""Size limit of :func:`ferrari_canny` with ``norm="L1"``: the largest number of edge wrenches
(contacts times edges, twice that for soft fingers) handed to qhull (50 random contacts with 8 edges,
400 points, take about a second); a larger grasp raises ``ValueError`` before qhull starts."""

LINF_MAX_NORMALS = 2_000_000
"""Size limit of :func:`ferrari_canny` with ``norm="Linf"``: the largest number of candidate facet
normals (tuples of the contacts' faces) it examines. Three spatial contacts with 8 edges need about
3,400, five about 6e5 (a second or two); a larger grasp raises ``ValueError`` before any work."""

LINF_HULL_MAX_POINTS = 3000
"""Size limit of the reference ``ferrari_canny(..., norm="Linf", method="hull")``: the largest
Minkowski sum, in points ``(k + 1)^M`` (k edge wrenches per contact, M contacts), that it hands to
qhull (3 spatial contacts with 8 edges: 729 points, about half a second; 4 with 6 edges: 2,401,
a few seconds; 5 with 8 edges, 59,049 points, ran 88 s before this limit)."""


def _unit_rows(X: np.ndarray) -> np.ndarray:
    return X / np.linalg.norm(X, axis=-1, keepdims=True)


def _pyramid_spans(base: np.ndarray, whole: np.ndarray) -> dict:
    """Face spans of the pyramid ``conv({0} U base)``, ``base`` (k, n) the vertices of a convex
    polygon in cyclic order (k >= 3) or a segment (k = 2), in a plane that misses the origin.

    Its faces: the apex edges ``[0, w_j]``, the base edges ``[w_j, w_j+1]``, the triangles
    ``[0, w_j, w_j+1]``, the base, and the pyramid (``whole``: a basis of its span).
    """
    k = len(base)
    lines = _unit_rows(np.vstack([base, np.roll(base, -1, axis=0) - base]))
    sign = np.where(lines[np.arange(len(lines)), np.argmax(np.abs(lines), axis=1)] < 0, -1.0, 1.0)
    _, first = np.unique(np.round(sign[:, None] * lines, 12), axis=0, return_index=True)  # parallel edges: one line
    spans = {1: lines[np.sort(first)][:, None, :], whole.shape[0]: whole[None]}
    if k >= 3:
        a = np.vstack([base, base[1:2] - base[:1]])  # triangles (0, w_j, w_j+1) and the base plane
        b = np.vstack([np.roll(base, -1, axis=0), base[2:3] - base[:1]])
        q1 = _unit_rows(a)
        q2 = _unit_rows(b - np.sum(b * q1, axis=1, keepdims=True) * q1)
        spans[2] = np.stack([q1, q2], axis=1)
    return spans


def _face_spans(V: np.ndarray, pyramid: bool) -> dict:
    """Linear spans of the faces of one contact's polytope ``conv(V)``, grouped by dimension.

    ``V`` (m, n) holds the origin first, then the contact's edge wrenches (in cyclic order when
    ``pyramid``: hard contacts with friction). Returns ``{d: (c, d, n)}``: for every dimension
    ``d >= 1``, orthonormal bases (rows) of the subspaces ``lin(G) = span(G - G)`` of the faces
    ``G`` of dimension ``d``, the polytope itself included. A pyramid's faces are listed
    (:func:`_pyramid_spans`); otherwise (soft fingers, or a degenerate cone) they are the
    intersections of the facets, found by qhull in the polytope's own span (at most 4-D), or,
    should qhull fail, the spans of all vertex simplices (a superset: harmless, see
    :func:`ferrari_canny`).
    """
    scale = float(np.max(np.linalg.norm(V, axis=1)))
    _, s, Vt = np.linalg.svd(V)
    r = int(np.sum(s > 1e-12 * s[0]))
    basis = Vt[:r]  # (r, n), orthonormal rows: the polytope's span
    if r == 1:
        return {1: basis[None]}
    if pyramid and r == min(3, len(V) - 1):
        return _pyramid_spans(V[1:], basis)
    X = V @ basis.T  # (m, r) coordinates in the span
    tol = 1e-9 * scale
    try:
        eq = ConvexHull(X).equations
        on = np.abs(X @ eq[:, :-1].T + eq[:, -1]) <= tol  # (m, facets): the vertices on each facet plane
        facets = {frozenset(np.flatnonzero(c).tolist()) for c in on.T}
        faces, frontier = set(), set(facets)
        while frontier:  # every face is an intersection of facets
            faces |= frontier
            frontier = {a & b for a in frontier for b in facets if len(a & b) >= 2} - faces
    except QhullError:
        faces = {frozenset(c) for d in range(1, r) for c in itertools.combinations(range(len(X)), d + 1)}
    spans = {r: {b"whole": basis}}
    for G in faces:
        idx = sorted(G)
        _, s, Wt = np.linalg.svd(X[idx[1:]] - X[idx[0]])
        d = int(np.sum(s > tol))
        if 1 <= d < r:
            Q = Wt[:d] @ basis  # (d, n), orthonormal rows
            spans.setdefault(d, {})[np.round(Q.T @ Q, 12).tobytes()] = Q
    return {d: np.array(list(v.values())) for d, v in spans.items()}


def _compositions(total: int, options: list):
    """Tuples ``(d_1, ..., d_M)`` with ``d_i`` in ``options[i]`` (0 always allowed) summing to ``total``."""
    if not options:
        if total == 0:
            yield ()
        return
    for d in sorted({0} | set(options[0])):
        if d <= total:
            for rest in _compositions(total - d, options[1:]):
                yield (d,) + rest


def _leaf_normals(C: np.ndarray, leaf: list) -> np.ndarray:
    """Unit vectors in ``span(C[p])`` (P, r, n) orthogonal to the leaf faces' spans: one face of
    dimension r - 1 = 1 or 2 (``leaf[0]`` (L, r - 1, n)) or two lines (r = 3, ``leaf`` (La, 1, n) and
    (Lb, 1, n), every pair): the 2-D perpendicular or the 3-D cross product in the coordinates of
    ``C``. Returns (P L, n) or (P La Lb, n)."""
    Y = [np.einsum("prn,lqn->plqr", C, b) for b in leaf]  # (P, L, d, r)
    if len(leaf) == 2:
        v = np.cross(Y[0][:, :, None, 0, :], Y[1][:, None, :, 0, :]).reshape(len(C), -1, 3)
    elif leaf[0].shape[1] == 1:
        v = np.stack([-Y[0][..., 0, 1], Y[0][..., 0, 0]], axis=-1)
    else:
        v = np.cross(Y[0][..., 0, :], Y[0][..., 1, :])
    u = np.einsum("plr,prn->pln", v, C).reshape(-1, C.shape[-1])
    length = np.linalg.norm(u, axis=1)
    keep = length > 1e-14  # dependent spans (a tuple that is no facet's) give no direction
    return u[keep] / length[keep, None]


def _candidate_count(spans: list, n: int) -> int:
    return sum(int(np.prod([len(spans[i][d]) for i, d in enumerate(c) if d]))
               for c in _compositions(n - 1, [list(s) for s in spans]))


def _candidate_normals(spans: list, n: int, chunk: int = 50_000):
    """Batches of unit normals orthogonal to the spans of every tuple of faces, one per contact, whose
    dimensions sum to ``n - 1``. The faces of all but the last one or two contacts fix an orthonormal
    complement (SVD); the leaf (two lines, or one face of dimension 1 or 2: some part of n - 1 <= 5
    with parts of at most 4 always is) leaves one direction in it."""
    for comp in _compositions(n - 1, [list(s) for s in spans]):
        used = [spans[i][d] for i, d in enumerate(comp) if d]
        lines = [j for j, b in enumerate(used) if b.shape[1] == 1]
        if len(lines) >= 2 and n - 1 > 2:
            leaf = [used[j] for j in lines[-2:]]
            used = [b for j, b in enumerate(used) if j not in lines[-2:]]
        else:
            leaf = [used.pop(max(j for j, b in enumerate(used) if b.shape[1] <= 2))]
        if not used:
            yield _leaf_normals(np.eye(n)[None], leaf)
            continue
        shape = [len(b) for b in used]
        total = int(np.prod(shape))
        step = max(1, chunk // int(np.prod([len(b) for b in leaf])))
        for start in range(0, total, step):
            idx = np.unravel_index(np.arange(start, min(total, start + step)), shape)
            A = np.concatenate([b[j] for b, j in zip(used, idx)], axis=1)  # (P, s, n)
            C = np.linalg.svd(A, full_matrices=True)[2][:, A.shape[1]:]  # (P, n - s, n): orthogonal to A's rows
            yield _leaf_normals(C, leaf)


def _batched(arrays, rows: int):
    """Concatenate consecutive arrays of a stream into blocks of at least ``rows`` rows (the last may be smaller)."""
    pending, size = [], 0
    for a in arrays:
        pending.append(a)
        size += len(a)
        if size >= rows:
            yield np.concatenate(pending)
            pending, size = [], 0
    if pending:
        yield np.concatenate(pending)


def _epsilon_linf_facets(W: np.ndarray, pyramid: bool) -> float:
    """L-infinity epsilon from the support function of the Minkowski sum (see :func:`ferrari_canny`)."""
    M, k, n = W.shape
    if np.linalg.matrix_rank(W.reshape(-1, n)) < n:
        return 0.0
    V = [np.vstack([np.zeros(n), W[i]]) for i in range(M)]  # each contact's polytope: 0, then its edges
    spans = [_face_spans(v, pyramid) for v in V]
    count = _candidate_count(spans, n)
    if count > LINF_MAX_NORMALS:
        raise ValueError(f"ferrari_canny(norm='Linf') with {M} contacts and {k} edge wrenches each needs {count} "
                         f"candidate facet normals, more than the limit LINF_MAX_NORMALS = {LINF_MAX_NORMALS}; "
                         "use fewer contacts or num_edges, or norm='L1'")
    best = np.inf
    for U in _batched(_candidate_normals(spans, n), 50_000):
        up, down = np.zeros(len(U)), np.zeros(len(U))
        for v in V:  # the support of the sum is the sum of the supports; v holds 0, so each max is >= 0
            D = np.einsum("kn,mn->km", U, v)  # einsum, not BLAS: threaded BLAS stalls on shared cores
            up += D.max(axis=1)
            down -= D.min(axis=1)
        if len(U):
            best = min(best, float(up.min()), float(down.min()))
    size = sum(float(np.max(np.linalg.norm(v, axis=1))) for v in V)  # the radius of a ball holding the sum
    return 0.0 if best <= 1e-12 * size else best


def _torque_scale(points: np.ndarray, torque_scale) -> float:
    if torque_scale is not None:
        return as_positive(torque_scale, "torque_scale")
    rho = float(np.max(np.linalg.norm(points, axis=1))) if len(points) else 0.0
    if not np.isfinite(rho) or rho <= 0:
        raise ValueError("torque_scale=None uses the largest contact distance from the origin, which is 0 here: "
                         "pass a positive torque_scale (m)")
    return rho


def grasp_matrix_measures(normals, points, torque_scale=None) -> dict:
    """Minimum singular value, ellipsoid volume ``prod sigma`` and isotropy of the scaled grasp map.

    The grasp map ``G`` (6 x 3M, or 3 x 2M in the plane; :func:`gradelib.socp.grasp_map`) maps
    stacked contact forces (N) to a wrench (N, N m); its torque rows are divided by the length
    ``torque_scale`` (m) so that every row is in newtons, as in :func:`ferrari_canny`. The default
    ``None`` uses the same length as Ferrari-Canny's default, the largest contact distance from the
    origin; the measures are then unchanged when the grasp is described in millimetres instead of
    metres. ``torque_scale=1.0`` gives the unscaled map (its numbers depend on the unit of length).
    Taught in lesson 06.

    Returns
    -------
    dict
        ``min_singular_value``, ``ellipsoid_volume`` (product of the singular values; 0 when rank
        deficient), ``isotropy`` (``sigma_min / sigma_max``) and ``singular_values`` (6,) or (3,),
        all in newtons per newton (dimensionless).

    Examples
    --------
    >>> r = grasp_matrix_measures([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    >>> round(r["min_singular_value"], 6)
    0.0
    """
    normals = as_unit_vectors(normals, "normals", ndim=2)
    points = as_vectors(points, "points", ndim=2)
    if normals.shape[0] == 0:
        raise ValueError(f"normals must hold at least one contact, got shape {normals.shape}")
    if points.shape != normals.shape:
        raise ValueError(f"points must have the shape of normals {normals.shape}, got {points.shape}")
    rho = _torque_scale(points, torque_scale)
    G = grasp_map(normals, points).copy()  # both already checked: grasp_map's own names never show
    d = points.shape[1]
    G[d:] /= rho
    s = np.linalg.svd(G, compute_uv=False)
    s[s <= s.max() * max(G.shape) * np.finfo(float).eps] = 0.0  # numpy's rank tolerance: round-off is rank loss
    n = G.shape[0]
    s = np.concatenate([s, np.zeros(max(0, n - len(s)))])[:n]
    return {"min_singular_value": float(s.min()), "ellipsoid_volume": float(np.prod(s)),
            "isotropy": float(s.min() / s.max()) if s.max() > 0 else 0.0, "singular_values": s}


def soft_finger_basis(normal, point) -> np.ndarray:
    """Wrench basis (6, 4) of a soft-finger contact: columns map ``(f_x, f_y, f_z, tau)`` to a wrench.

    ``[T, 0; [p]x T, n]``: the local force rotated by the contact frame ``T`` and its moment, plus
    the torsional moment about the inward normal ``n``.
    """
    n = as_unit_vectors(normal, "normal", dims=(3,), ndim=1)
    p = as_vectors(point, "point", dims=(3,), ndim=1)
    T = contact_frame(n)
    B = np.zeros((6, 4))
    B[:3, :3] = T
    B[3:, :3] = cross_matrix(p) @ T
    B[3:, 3] = n
    return B


def soft_grasp_map(normals, points) -> np.ndarray:
    """Soft-finger grasp map (6, 4M): the contacts' :func:`soft_finger_basis` side by side."""
    normals = as_unit_vectors(normals, "normals", dims=(3,), ndim=2)
    points = as_vectors(points, "points", dims=(3,), ndim=2)
    if normals.shape[0] == 0:
        raise ValueError(f"normals must hold at least one contact, got shape {normals.shape}")
    if points.shape != normals.shape:
        raise ValueError(f"points must have the shape of normals {normals.shape}, got {points.shape}")
    return np.hstack([soft_finger_basis(n, p) for n, p in zip(normals, points)])


def gravity_resistance(normals, points, friction_coeffs, mass: float, com, gamma: float = 0.0, soft: bool = False,
                       torsion: str = "decoupled") -> float:
    """Smallest largest normal force (N) with which the contacts hold the object against gravity.

    Gravity is ``-z`` at 9.81 m/s^2, so the wrench to resist is ``(m g, c x m g)``; the contact
    forces must satisfy ``G f = -(m g, c x m g)`` inside their cones. Soft fingers (``soft=True``)
    add a torsional moment ``tau`` about each normal, limited by ``torsion``:

    * ``"decoupled"``: ``||(f_x, f_y)|| <= mu f_z`` and ``|tau| <= gamma f_z`` separately (a box:
      the patch could use all its friction to resist slip and all of it again to resist spin);
    * ``"elliptic"``: ``||(f_x / mu, f_y / mu, tau / gamma)|| <= f_z``, one friction budget for
      both (MuJoCo's elliptic cone with ``condim=4``; ``gamma = 0`` forbids torsion).

    Solved as a second-order cone program (cvxpy, Clarabel); an infeasible grasp returns ``inf``,
    not an exception. Taught in lesson 06 (closed form: :func:`soft_hold_force`).
    """
    import cvxpy as cp

    normals, points, mus, mass, com = _held_contacts(normals, points, friction_coeffs, mass, com, "gravity resistance")
    gamma = as_nonnegative(gamma, "gamma")
    soft = as_bool(soft, "soft")
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    weight = np.array([0.0, 0.0, -9.81 * mass])
    w_g = np.concatenate([weight, np.cross(com, weight)])
    M = len(points)
    G = soft_grasp_map(normals, points) if soft else grasp_map(normals, points)
    k = 4 if soft else 3
    f = cp.Variable(k * M)
    t = cp.Variable()
    cons = [G @ f + w_g == 0]
    for i in range(M):
        fi = f[k * i : k * (i + 1)]
        cons += [fi[2] >= 0, fi[2] <= t]
        elliptic = soft and torsion == "elliptic" and gamma > 0 and mus[i] > 0
        if elliptic:  # ||(f_t / mu, tau / gamma)|| <= f_z
            cons += [cp.norm(cp.hstack([fi[:2] / mus[i], fi[3] / gamma])) <= fi[2]]
        else:
            cons += [cp.norm(fi[:2]) <= mus[i] * fi[2]]
            if soft:
                cons += [cp.abs(fi[3]) <= gamma * fi[2]]  # elliptic with mu = 0 or gamma = 0 reduces to this too
    problem = cp.Problem(cp.Minimize(t), cons)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return float("inf")
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return float("inf")
    return float(t.value)


def soft_hold_force(mass: float, mu: float, gamma: float, offset: float, torsion: str = "decoupled") -> float:
    """Closed form: the normal force (N) two opposed soft fingers need to hold an object.

    The fingers press along a horizontal jaw axis; the centre of mass lies a horizontal distance
    ``offset`` (m) off that axis. Each finger carries half the weight ``W = 9.81 mass`` as friction
    and half the twist ``W offset`` as torsion (the symmetric split is optimal by convexity), so

    * decoupled (``|f_t| <= mu f_n`` and ``|tau| <= gamma f_n``): ``max(W/(2 mu), W offset/(2 gamma))``;
    * elliptic (``||(f_t/mu, tau/gamma)|| <= f_n``, MuJoCo's ``condim=4`` elliptic cone):
      ``hypot(W/(2 mu), W offset/(2 gamma))``.

    ``inf`` when no force suffices (``mu = 0``, or ``gamma = 0`` with an offset). Checked against the
    cone program :func:`gravity_resistance` in ``tests/test_metrics.py``. Taught in lesson 06.

    Examples
    --------
    >>> round(soft_hold_force(0.25, 0.5, 0.005, 0.02), 4), round(soft_hold_force(0.25, 0.5, 0.005, 0.02, "elliptic"), 4)
    (4.905, 5.484)
    """
    mass = as_positive(mass, "mass")
    mu = as_nonnegative(mu, "mu")
    gamma = as_nonnegative(gamma, "gamma")
    offset = abs(as_real_scalar(offset, "offset"))
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    W = 9.81 * mass
    slip = W / (2 * mu) if mu > 0 else float("inf")
    spin = 0.0 if offset == 0 else (W * offset / (2 * gamma) if gamma > 0 else float("inf"))
    if torsion == "decoupled":
        return float(max(slip, spin))
    return float(np.hypot(slip, spin))



def two_contact_soft(points, normals, friction_coeffs, gamma) -> np.ndarray:
    """Two soft fingers in 3-D: force closure when ``gamma > 0`` and the contact line lies strictly
    inside both friction cones (:func:`gradelib.closure.two_contact_force_closure`); with
    ``gamma = 0`` (hard contacts) never. Vectorised over leading axes.

    Parameters
    ----------
    points, normals : (..., 2, 3) contacts and inward normals, metres.
    friction_coeffs : float or (..., 2), non-negative. gamma : non-negative length (m), scalar or (...).

    Returns bool or (...) bool. Taught in lessons 06 and 07.

    Examples
    --------
    >>> bool(two_contact_soft([[0, 0, -0.05], [0, 0, 0.05]], [[0, 0, 1], [0, 0, -1]], 0.5, 0.001))
    True
    """
    points = as_vectors(points, "points", dims=(3,))
    gamma = as_coefficients(gamma, "gamma", points.shape[:-2] if points.ndim > 2 else ())
    return two_contact_force_closure(points, normals, friction_coeffs) & (gamma > 0)


ROBUST_MAX_CONTACT_SAMPLES = 10_000_000
"""Size limit of :func:`robust_force_closure`: ``samples`` times the number of contacts (the noisy
contacts drawn and held in memory at once; 10 million is about a gigabyte of arrays)."""


def _check_mesh(mesh, d: int):
    if mesh is None:
        return None
    if not (hasattr(mesh, "nearest") and hasattr(mesh, "face_normals")):
        raise ArgumentTypeError(f"mesh must be a trimesh.Trimesh or None, got {type(mesh).__name__}")
    if d != 3:
        raise ValueError(f"mesh needs 3-D contacts, got points of dimension {d}")
    return mesh


def _noisy_contacts(points, normals, mus, sigma_position, sigma_normal, sigma_mu, samples, mesh, rng):
    """The Monte Carlo draws of :func:`robust_force_closure`: points (S, M, d), inward normals, friction (S, M)."""
    M, d = points.shape
    P = points[None] + sigma_position * rng.normal(size=(samples, M, d))
    if mesh is not None:
        closest, _, faces = mesh.nearest.on_surface(P.reshape(-1, 3))
        P = closest.reshape(samples, M, 3)
        Nn = -mesh.face_normals[faces].reshape(samples, M, 3)
        # a zero-area face has no normal (trimesh gives a zero vector): keep the contact's own there
        degenerate = np.linalg.norm(Nn, axis=-1) < 0.5
        Nn[degenerate] = np.broadcast_to(normals, (samples, M, 3))[degenerate]
    else:
        Nn = np.broadcast_to(normals, (samples, M, d)).copy()
        if sigma_normal > 0:
            angle = sigma_normal * rng.normal(size=(samples, M))
            if d == 2:
                c, s = np.cos(angle), np.sin(angle)
                Nn = np.stack([c * Nn[..., 0] - s * Nn[..., 1], s * Nn[..., 0] + c * Nn[..., 1]], axis=-1)
            else:
                T = contact_frame(normals)  # (M, 3, 3): the same frame for every sample
                phi = rng.uniform(0, 2 * np.pi, (samples, M))
                axis = np.cos(phi)[..., None] * T[None, :, :, 0] + np.sin(phi)[..., None] * T[None, :, :, 1]
                Nn = np.cos(angle)[..., None] * Nn + np.sin(angle)[..., None] * np.cross(axis, Nn)
    MU = mus[None] * np.exp(sigma_mu * rng.normal(size=(samples, M)))
    return P, Nn, MU


def _pair_closure(points: np.ndarray, normals: np.ndarray, mus: np.ndarray) -> np.ndarray:
    """:func:`gradelib.closure.two_contact_force_closure` on checked (S, 2, d) samples: its own
    arithmetic (``closure._two_contact_verdicts``, the normals normalised first), without checking
    the S samples' arrays again. Equal to it on every sample (``tests/test_metrics.py``)."""
    return _two_contact_verdicts(points, _unit(normals), mus)


def robust_force_closure(points, normals, friction_coeffs, sigma_position=0.0, sigma_normal=0.0, sigma_mu=0.0,
                         samples: int = 1000, gamma=None, mesh=None, seed: int = 0, num_edges: int = 4,
                         method: str = "batch", closure_method: str = "auto", verdicts: bool = False) -> dict:
    """Probability of force closure under Gaussian noise, by Monte Carlo with a 95% interval.

    Each sample perturbs every contact position by N(0, sigma_position^2 I) (metres); with a
    ``mesh`` (trimesh) the perturbed point is projected back to the surface and takes that point's
    (flipped, inward) face normal, or the contact's own normal on a zero-area face. The face normals
    are taken as the mesh gives them: a scan wound inside out (the lab's pawn) gives outward normals,
    which the two-finger tests accept (they are symmetric under flipping both), but three or more
    hard contacts need a consistently oriented mesh (``trimesh.repair.fix_normals``); without one, each normal is tilted by N(0, sigma_normal^2)
    radians about a random tangent axis. Friction is multiplied by ``exp(N(0, sigma_mu^2))``, so
    it never turns negative. Two 3-D contacts with ``gamma`` use the soft-finger closed form
    (:func:`two_contact_soft`), two planar contacts the planar closed form
    (:func:`gradelib.closure.two_contact_force_closure`); otherwise (``gamma`` is then ignored)
    hard contacts and the homework's LP with ``num_edges``-sided pyramids.

    Parameters
    ----------
    points, normals : (M, d) contacts and inward normals, object frame, metres, d = 2 or 3.
    friction_coeffs : float or (M,), non-negative.
    sigma_position (m), sigma_normal (rad), sigma_mu : non-negative noise levels.
    samples : int >= 1; ``samples * M`` at most :data:`ROBUST_MAX_CONTACT_SAMPLES`.
    gamma : non-negative torsional length (m) of soft fingers, or ``None``.
    mesh : ``trimesh.Trimesh`` or ``None``. seed : int >= 0. num_edges : int >= 3.
    method : ``"batch"`` (default: every sample decided at once, by
        :func:`gradelib.closure.is_in_force_closure_batch` or the closed forms vectorised over the
        samples) or ``"loop"`` (the reference: one test per sample, :func:`gradelib.closure.is_in_force_closure`
        or the closed form on that sample). Both decide the same draws, so their counts are equal
        (``tests/test_metrics.py``; ``benchmarks/metrics.py`` times them).
    closure_method : the ``method`` of :func:`gradelib.closure.is_in_force_closure_batch` for the
        batch of hard-contact samples: ``"auto"`` (default: the compiled kernel when numba is
        installed; its load is paid once per process, ``benchmarks/results/defaults.md``),
        ``"compiled"`` or ``"simplex"`` (the numpy simplex). All three give the same verdicts.

    verdicts : also return ``"verdicts"``, the (samples,) bool verdict of every draw. The draws
        depend only on ``seed``, ``samples`` and the number of contacts, so two grasps run with
        the same seed face the same noise (common random numbers) and their verdicts pair draw by
        draw: compare them with :func:`gradelib.stats.sign_test` (``lower_is_better=False``, the
        exact McNemar test), as lesson 07 does.

    Returns ``{"p": estimate, "ci": (low, high), "samples": n}`` (and ``"verdicts"``), ``ci`` the
    95% Wilson interval (:func:`gradelib.stats.wilson_interval`). Taught in lessons 06 and 07.
    """
    points = as_vectors(points, "points", ndim=2)
    normals = as_unit_vectors(normals, "normals", ndim=2)
    M, d = points.shape
    if M == 0:
        raise ValueError(f"points must hold at least one contact, got shape {points.shape}")
    if normals.shape != points.shape:
        raise ValueError(f"normals must have the shape of points {points.shape}, got {normals.shape}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (M,))
    sigma_position = as_nonnegative(sigma_position, "sigma_position")
    sigma_normal = as_nonnegative(sigma_normal, "sigma_normal")
    sigma_mu = as_nonnegative(sigma_mu, "sigma_mu")
    samples = as_count(samples, "samples", minimum=1)
    check_work(samples * M, "samples * len(points)", limit=ROBUST_MAX_CONTACT_SAMPLES)
    gamma = None if gamma is None else as_nonnegative(gamma, "gamma")
    mesh = _check_mesh(mesh, d)
    rng = np.random.default_rng(as_count(seed, "seed"))
    num_edges = as_count(num_edges, "num_edges", minimum=3, maximum=MAX_EDGES)
    method = as_choice(method, "method", ("batch", "loop"))
    closure_method = as_choice(closure_method, "closure_method", ("auto", "compiled", "simplex"))
    verdicts = as_bool(verdicts, "verdicts")
    P, Nn, MU = _noisy_contacts(points, normals, mus, sigma_position, sigma_normal, sigma_mu, samples, mesh, rng)
    soft, planar_pair = M == 2 and gamma is not None and d == 3, M == 2 and d == 2
    if method == "loop":
        if soft:
            ok = [bool(two_contact_soft(P[s], Nn[s], MU[s], gamma)) for s in range(samples)]
        elif planar_pair:
            ok = [bool(two_contact_force_closure(P[s], Nn[s], MU[s])) for s in range(samples)]
        else:
            ok = [is_in_force_closure(Nn[s], P[s], MU[s], num_edges=num_edges) for s in range(samples)]
    elif soft:
        ok = _pair_closure(P, Nn, MU) & (gamma > 0)
    elif planar_pair:
        ok = _pair_closure(P, Nn, MU)
    else:
        ok = _force_closure_batch(_unit(Nn), P, MU, num_edges, method=closure_method)  # checked above: once
    k = int(np.sum(ok))
    out = {"p": k / samples, "ci": stats.wilson_interval(k, samples), "samples": samples}
    if verdicts:
        out["verdicts"] = np.asarray(ok, bool).reshape(samples)
    return out


def _pair_frame(contacts, outward, com, mesh):
    inward = -outward
    rel = contacts - com  # torques about the centre of mass
    radius = float(np.max(np.linalg.norm(mesh.vertices - com, axis=1))) if mesh is not None \
        else float(np.max(np.linalg.norm(rel, axis=1)))
    return inward, rel, radius


def two_finger_metrics(contacts, outward_normals, mu: float, gamma: float, mass: float, com, mesh=None,
                       sigma_position: float = 0.002, sigma_mu: float = 0.2, samples: int = 1000, seed: int = 0,
                       torsion: str = "decoupled") -> dict:
    """Every course metric of one parallel-jaw grasp, as used against lift trials.

    Parameters
    ----------
    contacts : (2, 3) contact points, object frame, metres.
    outward_normals : (2, 3) mesh normals at the contacts (outward; flipped here).
    mu, gamma : friction coefficient and torsional friction length (m) of the fingers (the course's
        pad: :data:`PAD_GAMMA`).
    mass : kg. com : (3,) centre of mass, object frame. mesh : optional trimesh for robust closure.
    torsion : ``"decoupled"`` (default: the box, what lessons 11 and 12 score with) or
        ``"elliptic"`` (one friction budget for slip and spin, the physical model lesson 06 argues
        for, MuJoCo's ``condim=4``; the lab analysis :func:`gradelib.lab_report.lab_trial_rows` uses it): the torsion
        bound of Ferrari-Canny and gravity resistance. Force closure, robust force closure, the
        singular value and the lever arm do not depend on it.

    Returns a dict: ``force_closure`` (soft two-contact test, 0 or 1), ``ferrari_canny_L1`` (soft,
    torques over the object's radius about ``com``), ``gravity_resistance_N`` (smallest largest
    normal force holding the weight, soft fingers, inf when impossible), ``robust_force_closure``
    (Monte Carlo probability: ``sigma_position`` m on the mesh, friction times exp(N(0, sigma_mu^2))),
    ``min_singular_value`` of the soft grasp map with torques over the same radius (the torsion
    column as a force at that radius: unit-free), ``lever_arm_m``: the moment arm of gravity about the
    jaw axis, ``|(a x z) . (com - c1)|`` for jaw axis ``a`` and object-frame up ``z`` (the object
    stands as in its mesh frame); gravity twists the grasp about the jaw axis with ``m g`` times it.
    Taught in lessons 06 (the metrics) and 11 (scored against simulated trials).
    """
    contacts = as_vectors(contacts, "contacts", dims=(3,), ndim=2)
    outward = as_unit_vectors(outward_normals, "outward_normals", dims=(3,), ndim=2)
    if contacts.shape != (2, 3) or outward.shape != (2, 3):
        raise ValueError(f"contacts and outward_normals must have shape (2, 3), got {contacts.shape} and {outward.shape}")
    width = float(np.linalg.norm(contacts[1] - contacts[0]))
    if not width > 1e-12 * max(1.0, float(np.max(np.abs(contacts)))):
        raise ValueError(f"contacts must be two distinct points (the jaws' contacts), got {contacts.tolist()}")
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    mu, gamma, mass = as_nonnegative(mu, "mu"), as_nonnegative(gamma, "gamma"), as_positive(mass, "mass")
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    mesh = _check_mesh(mesh, 3)
    inward, rel, radius = _pair_frame(contacts, outward, com, mesh)
    axis = (contacts[1] - contacts[0]) / width
    rfc = robust_force_closure(contacts, inward, mu, sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples,
                               gamma=gamma, mesh=mesh, seed=seed)
    G = soft_grasp_map(inward, rel)
    G[3:, :] /= radius  # torques in newtons at the object's radius ...
    G[:, 3::4] *= radius  # ... and the torsion as a force at that radius: unchanged by the unit of length
    return {
        "force_closure": float(two_contact_soft(contacts, inward, mu, gamma)),
        "ferrari_canny_L1": ferrari_canny(inward, rel, mu, "L1", 8, radius, gamma=gamma, torsion=torsion),
        "gravity_resistance_N": gravity_resistance(inward, rel, mu, mass, [0, 0, 0], gamma=gamma, soft=True, torsion=torsion),
        "robust_force_closure": rfc["p"],
        "min_singular_value": float(np.linalg.svd(G, compute_uv=False).min()),
        "lever_arm_m": float(abs(np.cross(axis, [0.0, 0.0, 1.0]) @ (com - contacts[0]))),
    }


METRICS = ("force_closure", "ferrari_canny_L1", "gravity_resistance_N", "robust_force_closure",
               "min_singular_value", "lever_arm_m")
"""The course's one list of metric names: the keys of :func:`two_finger_metrics`, in the order lesson 06,
:mod:`gradelib.lab_report`, the grasp dataset's columns and ``benchmarks/real_trials.py`` list them."""

LOWER_IS_BETTER = ("gravity_resistance_N", "lever_arm_m")
"""Metrics whose small values predict success: negated before ranking (``inf`` ranks last)."""


def _object_com(mesh) -> np.ndarray:
    return np.asarray(mesh.center_mass if mesh.is_watertight else mesh.vertices.mean(axis=0), float)
