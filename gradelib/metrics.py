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
  sets ``conv({0} U edges_i)``. Outside force closure (origin not interior) epsilon is 0.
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
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .closure import is_in_force_closure_batch, two_contact_force_closure
from .geometry import contact_frame, cross_matrix, wrench
from .socp import grasp_map
from .validation import as_coefficients, as_float_array, as_unit_vectors, as_vectors

__all__ = [
    "edge_wrenches",
    "ferrari_canny",
    "grasp_matrix_measures",
    "soft_finger_basis",
    "soft_grasp_map",
    "gravity_resistance",
    "two_contact_soft",
    "robust_force_closure",
    "wilson_interval",
    "two_finger_metrics",
    "roc_auc",
    "bootstrap_auc",
    "PAD_PATCH_RADIUS",
    "PAD_GAMMA",
    "pad_gamma",
    "hertz_contact_radius",
    "soft_hold_force",
    "lab_report_qp",
    "REPORT_A0",
    "LAB_METRICS",
    "LOWER_IS_BETTER",
    "lab_trial_rows",
    "grasp_separation",
    "separation_table",
    "gamma_sensitivity",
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
    mu = float(as_coefficients(mu, "mu", ()))
    radius = float(as_coefficients(radius, "radius", ()))
    if pressure == "uniform":
        return 2.0 / 3.0 * mu * radius
    if pressure == "hertz":
        return 3.0 * np.pi / 16.0 * mu * radius
    raise ValueError(f"pressure must be 'uniform' or 'hertz', got {pressure!r}")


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
    nu = float(as_float_array(poisson_ratio, "poisson_ratio"))
    if not 0.0 <= nu <= 0.5:
        raise ValueError(f"poisson_ratio must be in [0, 0.5], got {nu:g}")
    e_star = E / (1.0 - nu * nu)
    return np.cbrt(3.0 * F * R / (4.0 * e_star))


def _contacts(forces, points, friction_coeffs):
    normals = as_unit_vectors(forces, "forces", ndim=2)
    points = as_vectors(points, "points", ndim=2)
    if points.shape != normals.shape:
        raise ValueError(f"points must have the shape of forces {normals.shape}, got {points.shape}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (normals.shape[0],))
    return normals, points, mus


def edge_wrenches(forces, points, friction_coeffs, num_edges: int = 8, torque_scale=None, gamma=None):
    """Edge wrenches of unit normal force, torques divided by ``torque_scale``: (M, k, n).

    ``torque_scale=None`` uses the largest contact distance from the origin. With ``gamma`` (3-D
    soft fingers) every edge appears twice, with the torsional moment ``+-gamma n`` added (the
    soft-finger set is the product of the friction cone and ``|tau| <= gamma f_z``): k = 2 num_edges.
    """
    normals, points, mus = _contacts(forces, points, friction_coeffs)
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
        gamma = float(as_coefficients(gamma, "gamma", ()))
        twist = np.concatenate([np.zeros_like(normals), gamma * normals], axis=1)[:, None, :]
        W = np.concatenate([W + twist, W - twist], axis=1)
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


def ferrari_canny(forces, points, friction_coeffs, norm: str = "L1", num_edges: int = 8, torque_scale=None, gamma=None) -> float:
    """Ferrari-Canny epsilon in the L1 or L-infinity norm (see the module docstring).

    ``gamma`` switches to soft-finger contacts (3-D), for which two fingers can be force closure.

    Examples
    --------
    Planar antipodal pair at (-+1, 0), mu = 1, torque scale 1: 1/sqrt(1 + 1 + 1).

    >>> round(ferrari_canny([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 1.0), 6)
    0.57735
    """
    W = edge_wrenches(forces, points, friction_coeffs, num_edges, torque_scale, gamma)
    M, k, n = W.shape
    if norm == "L1":
        return _epsilon(W.reshape(-1, n), n)
    if norm == "Linf":
        sets = [np.vstack([np.zeros(n), W[i]]) for i in range(M)]
        total = sets[0]
        for s in sets[1:]:
            total = (total[:, None, :] + s[None, :, :]).reshape(-1, n)
            if len(total) > 20000:  # keep only the hull's vertices between sums
                try:
                    total = total[ConvexHull(total).vertices]
                except QhullError:
                    pass
        return _epsilon(total, n)
    raise ValueError(f"norm must be 'L1' or 'Linf', got {norm!r}")


def _torque_scale(points: np.ndarray, torque_scale) -> float:
    rho = float(np.max(np.linalg.norm(points, axis=1))) if torque_scale is None else float(torque_scale)
    if not np.isfinite(rho) or rho <= 0:
        raise ValueError(f"torque_scale must be a positive length, got {torque_scale!r}")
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
    if points.shape != normals.shape:
        raise ValueError(f"points must have the shape of normals {normals.shape}, got {points.shape}")
    rho = _torque_scale(points, torque_scale)
    G = grasp_map(normals, points).copy()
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

    normals, points, mus = _contacts(normals, points, friction_coeffs)
    if normals.shape[1] != 3:
        raise ValueError(f"normals must be 3-D for gravity resistance, got shape {normals.shape}")
    mass = float(mass)
    if not np.isfinite(mass) or mass <= 0:
        raise ValueError(f"mass must be positive, got {mass!r}")
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    gamma = float(as_coefficients(gamma, "gamma", ()))
    if torsion not in ("decoupled", "elliptic"):
        raise ValueError(f"torsion must be 'decoupled' or 'elliptic', got {torsion!r}")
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
    mass = float(as_float_array(mass, "mass"))
    if mass <= 0:
        raise ValueError(f"mass must be positive, got {mass!r}")
    mu = float(as_coefficients(mu, "mu", ()))
    gamma = float(as_coefficients(gamma, "gamma", ()))
    offset = abs(float(as_float_array(offset, "offset")))
    W = 9.81 * mass
    slip = W / (2 * mu) if mu > 0 else float("inf")
    spin = 0.0 if offset == 0 else (W * offset / (2 * gamma) if gamma > 0 else float("inf"))
    if torsion == "decoupled":
        return float(max(slip, spin))
    if torsion == "elliptic":
        return float(np.hypot(slip, spin))
    raise ValueError(f"torsion must be 'decoupled' or 'elliptic', got {torsion!r}")


REPORT_A0 = np.array([
    [0, 0, -1, 0, 1, 1, 0, 0],   # t_1 + t_2 - mu f_3 <= 0 (mu put in by lab_report_qp)
    [1, 0, 0, 0, -1, 0, 0, 0],   # f_1 <= t_1
    [0, 1, 0, 0, 0, -1, 0, 0],   # f_2 <= t_2
    [-1, 0, 0, 0, -1, 0, 0, 0],  # -f_1 <= t_1
    [0, -1, 0, 0, 0, -1, 0, 0],  # -f_2 <= t_2 (printed with t_1: a slip, see REPORT_A0_ROW5_PRINTED)
    [0, 0, -1, 0, 0, 0, 0, 0],   # f_3 >= 0
    [0, 0, 0, 1, 0, 0, -1, 0],   # f_4 <= t_4
    [0, 0, 0, -1, 0, 0, -1, 0],  # -f_4 <= t_4
    [0, 0, 0, -1, 0, 0, 0, 1],   # -f_4 + 0 <= 0 (printed with nine entries; its last 0 dropped)
], float)
"""The lab report's per-contact constraint block ``A_0`` (9 x 8) on ``(f_1, f_2, f_3, f_4, t_1, t_2, t_4, 0)``
(``mu = 1`` here; :func:`lab_report_qp` puts in ``mu``), with its two typesetting slips read as
intended: rows 1-5 are the 4-sided pyramid ``|f_1| + |f_2| <= mu f_3`` inscribed in the friction
cone, rows 7-8 only define ``t_4 >= |f_4|``: no row bounds ``t_4`` by ``gamma f_3``. Lesson 06."""

REPORT_A0_ROW5_PRINTED = np.array([0, -1, 0, 0, -1, 0, 0, 0], float)
"""Row 5 of ``A_0`` as the report prints it (``-f_2 <= t_1``); read literally, ``-f_2`` is unbounded."""


def lab_report_qp(normals, points, friction_coeffs, mass: float, com, gamma=None, q_sign: float = -1.0,
                  per_contact: bool = False) -> dict:
    """The lab report's gravity-resistance QP, as written (defaults) or with its errors corrected.

    Variables per contact: the soft-finger force ``(f_1, f_2, f_3, f_4)`` (tangential, normal,
    torsion; :func:`soft_finger_basis`) and the report's slacks ``(t_1, t_2, t_4, 0)``, constrained by
    :data:`REPORT_A0` (row 1 with ``mu``). Objective ``1/2 f' G'G f + q' f`` with
    ``q = q_sign G' w`` and ``w = (m g, c x m g)`` the weight's wrench: the report writes
    ``q = -G' w`` (``q_sign = -1``), whose minimiser has ``G f = +w``; holding needs
    ``G f = -w`` (``q_sign = +1``). ``gamma`` adds the missing torsion row ``t_4 <= gamma f_3``
    (``None``: no row, as written). ``per_contact=True`` imposes the report's text instead,
    ``G_i f_i = -w / M`` for each contact separately (the only split the report suggests is
    unstated; an equal share is used). Solved with cvxpy (Clarabel). Taught in lesson 06.

    Returns
    -------
    dict
        ``forces`` (M, 4) contact-frame forces (N, N m), ``holds`` (``||G f + w|| <= 1e-6 (1 + |w|)``:
        the forces cancel the weight), ``residual_hold`` ``||G f + w||``, ``net_force`` (3,) N the
        contacts' total force on the object, ``status`` (cvxpy's).
    """
    import cvxpy as cp

    normals, points, mus = _contacts(normals, points, friction_coeffs)
    if normals.shape[1] != 3:
        raise ValueError(f"normals must be 3-D for the report's QP, got shape {normals.shape}")
    mass = float(as_float_array(mass, "mass"))
    if mass <= 0:
        raise ValueError(f"mass must be positive, got {mass!r}")
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    if q_sign not in (-1, 1, -1.0, 1.0):
        raise ValueError(f"q_sign must be -1 (as written) or +1 (corrected), got {q_sign!r}")
    weight = np.array([0.0, 0.0, -9.81 * mass])
    w = np.concatenate([weight, np.cross(com, weight)])
    M = len(points)
    blocks = [soft_finger_basis(n, p) for n, p in zip(normals, points)]
    x = cp.Variable(8 * M)
    cons = []
    for i in range(M):
        A0 = REPORT_A0.copy()
        A0[0, 2] = -mus[i]
        xi = x[8 * i : 8 * (i + 1)]
        cons += [A0 @ xi <= 0, xi[7] == 0]
        if gamma is not None:
            cons += [xi[6] <= float(as_coefficients(gamma, "gamma", ())) * xi[2]]
    forces = [x[8 * i : 8 * i + 4] for i in range(M)]
    # 1/2 f'G'G f + q'f with q = q_sign G'w is 1/2 ||G f + q_sign w||^2 minus a constant
    if per_contact:
        objective = sum(cp.sum_squares(B @ fi + q_sign * w / M) for B, fi in zip(blocks, forces))
    else:
        objective = cp.sum_squares(sum(B @ fi for B, fi in zip(blocks, forces)) + q_sign * w)
    problem = cp.Problem(cp.Minimize(objective), cons)
    problem.solve(solver=cp.CLARABEL)
    F = np.array([fi.value for fi in forces]) if x.value is not None else np.full((M, 4), np.nan)
    Gf_val = sum(B @ fi for B, fi in zip(blocks, F))
    residual = float(np.linalg.norm(Gf_val + w))
    return {"forces": F, "holds": bool(residual <= 1e-6 * (1 + np.linalg.norm(w))), "residual_hold": residual,
            "net_force": np.asarray(Gf_val[:3], float), "status": str(problem.status)}


def two_contact_soft(points, normals, friction_coeffs, gamma) -> np.ndarray:
    """Two soft fingers in 3-D: force closure when ``gamma > 0`` and the contact line lies strictly
    inside both friction cones (:func:`gradelib.closure.two_contact_force_closure`); with
    ``gamma = 0`` (hard contacts) never. Vectorised over leading axes.
    """
    points = as_vectors(points, "points", dims=(3,))
    gamma = as_coefficients(gamma, "gamma", points.shape[:-2] if points.ndim > 2 else ())
    return two_contact_force_closure(points, normals, friction_coeffs) & (gamma > 0)


def wilson_interval(successes: int, n: int, z: float = 1.96):
    """Wilson score interval of a binomial proportion (default 95%)."""
    if n <= 0:
        raise ValueError(f"n must be positive, got {n}")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def robust_force_closure(points, normals, friction_coeffs, sigma_position=0.0, sigma_normal=0.0, sigma_mu=0.0,
                         samples: int = 1000, gamma=None, mesh=None, seed: int = 0, num_edges: int = 4) -> dict:
    """Probability of force closure under Gaussian noise, by Monte Carlo with a 95% interval.

    Each sample perturbs every contact position by N(0, sigma_position^2 I) (metres); with a
    ``mesh`` (trimesh) the perturbed point is projected back to the surface and takes that point's
    (flipped, inward) face normal, or the contact's own normal on a zero-area face. The face normals
    are taken as the mesh gives them: a scan wound inside out (the lab's pawn) gives outward normals,
    which the two-finger tests accept (they are symmetric under flipping both), but three or more
    hard contacts need a consistently oriented mesh (``trimesh.repair.fix_normals``); without one, each normal is tilted by N(0, sigma_normal^2)
    radians about a random tangent axis. Friction is multiplied by ``exp(N(0, sigma_mu^2))``, so
    it never turns negative. Two contacts with ``gamma`` use the soft-finger test; otherwise
    hard contacts and the batch LP. All samples are decided at once (vectorised).

    Returns ``{"p": estimate, "ci": (low, high), "samples": n}``.
    """
    points = as_vectors(points, "points", ndim=2)
    normals = as_unit_vectors(normals, "normals", ndim=2)
    M, d = points.shape
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (M,))
    if int(samples) != samples or samples < 1:
        raise ValueError(f"samples must be a positive integer, got {samples!r}")
    for name, value in (("sigma_position", sigma_position), ("sigma_normal", sigma_normal), ("sigma_mu", sigma_mu)):
        if not np.isfinite(value) or value < 0:
            raise ValueError(f"{name} must be a non-negative finite number, got {value!r}")
    rng = np.random.default_rng(seed)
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
                T = contact_frame(Nn)
                phi = rng.uniform(0, 2 * np.pi, (samples, M))
                axis = np.cos(phi)[..., None] * T[..., :, 0] + np.sin(phi)[..., None] * T[..., :, 1]
                Nn = np.cos(angle)[..., None] * Nn + np.sin(angle)[..., None] * np.cross(axis, Nn)
    MU = mus[None] * np.exp(sigma_mu * rng.normal(size=(samples, M)))
    if M == 2 and gamma is not None and d == 3:
        ok = two_contact_soft(P, Nn, MU, np.full(samples, float(gamma)))
    elif M == 2 and d == 2:
        ok = two_contact_force_closure(P, Nn, MU)
    else:
        ok = is_in_force_closure_batch(Nn, P, MU, num_edges=num_edges)
    k = int(np.sum(ok))
    return {"p": k / samples, "ci": wilson_interval(k, samples), "samples": int(samples)}


def _pair_frame(contacts, outward, com, mesh):
    inward = -outward
    rel = contacts - com  # torques about the centre of mass
    radius = float(np.max(np.linalg.norm(mesh.vertices - com, axis=1))) if mesh is not None \
        else float(np.max(np.linalg.norm(rel, axis=1)))
    return inward, rel, radius


def two_finger_metrics(contacts, outward_normals, mu: float, gamma: float, mass: float, com, mesh=None,
                       sigma_position: float = 0.002, sigma_mu: float = 0.2, samples: int = 1000, seed: int = 0) -> dict:
    """Every course metric of one parallel-jaw grasp, as used against lift trials.

    Parameters
    ----------
    contacts : (2, 3) contact points, object frame, metres.
    outward_normals : (2, 3) mesh normals at the contacts (outward; flipped here).
    mu, gamma : friction coefficient and torsional friction length (m) of the fingers (the course's
        pad: :data:`PAD_GAMMA`).
    mass : kg. com : (3,) centre of mass, object frame. mesh : optional trimesh for robust closure.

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
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    inward, rel, radius = _pair_frame(contacts, outward, com, mesh)
    axis = (contacts[1] - contacts[0]) / np.linalg.norm(contacts[1] - contacts[0])
    rfc = robust_force_closure(contacts, inward, mu, sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples,
                               gamma=gamma, mesh=mesh, seed=seed)
    G = soft_grasp_map(inward, rel)
    G[3:, :] /= radius  # torques in newtons at the object's radius ...
    G[:, 3::4] *= radius  # ... and the torsion as a force at that radius: unchanged by the unit of length
    return {
        "force_closure": float(two_contact_soft(contacts, inward, mu, gamma)),
        "ferrari_canny_L1": ferrari_canny(inward, rel, mu, "L1", 8, radius, gamma=gamma),
        "gravity_resistance_N": gravity_resistance(inward, rel, mu, mass, [0, 0, 0], gamma=gamma, soft=True),
        "robust_force_closure": rfc["p"],
        "min_singular_value": float(np.linalg.svd(G, compute_uv=False).min()),
        "lever_arm_m": float(abs(np.cross(axis, [0.0, 0.0, 1.0]) @ (com - contacts[0]))),
    }


LAB_METRICS = ("force_closure", "ferrari_canny_L1", "gravity_resistance_N", "robust_force_closure",
               "min_singular_value", "lever_arm_m")
"""The metrics of :func:`two_finger_metrics`, in the order lesson 06 and ``benchmarks/real_trials.py`` list them."""

LOWER_IS_BETTER = ("gravity_resistance_N", "lever_arm_m")
"""Metrics whose small values predict success: negated before ranking (``inf`` ranks last)."""


def _object_com(mesh) -> np.ndarray:
    return np.asarray(mesh.center_mass if mesh.is_watertight else mesh.vertices.mean(axis=0), float)


def lab_trial_rows(grasps: dict, meshes: dict, mu: float = 0.5, gamma: float = PAD_GAMMA, mass: float = 0.25,
                   sigma_position: float = 0.002, sigma_mu: float = 0.2, samples: int = 2000) -> list:
    """:func:`two_finger_metrics` of every recorded grasp, beside its real lift outcomes.

    Parameters
    ----------
    grasps : dict name -> the dict of :func:`gradelib.datasets.lab_grasps` (contacts, outward
        normals, ``results`` (K, R) 1 = lifted).
    meshes : dict name -> trimesh of the same object (:func:`gradelib.planning.lab_mesh`); the
        centre of mass is the mesh's (the vertex mean when the scan is not watertight).
    mu, gamma, mass : friction, torsional length (m, default :data:`PAD_GAMMA`) and mass (kg).
    sigma_position, sigma_mu, samples : robust force closure's noise and Monte Carlo size (seed =
        the grasp's index).

    Returns
    -------
    list of dict, one per grasp: the metrics, ``object``, ``grasp``, ``trials`` (R,) int and
    ``successes``. Taught in lesson 06; ``benchmarks/real_trials.py`` writes the same table.
    """
    rows = []
    for name, z in grasps.items():
        if name not in meshes:
            raise ValueError(f"meshes has no mesh for object {name!r}")
        mesh = meshes[name]
        com = _object_com(mesh)
        results = np.asarray(z["results"]).astype(int)
        for g in range(len(results)):
            m = two_finger_metrics(z["grasp_vertices"][g], z["normals"][g], mu, gamma, mass, com, mesh=mesh,
                                   sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples, seed=g)
            m.update(object=name, grasp=g, trials=results[g].tolist(), successes=int(results[g].sum()))
            rows.append(m)
    return rows


def _ranking_score(values, name: str) -> np.ndarray:
    v = np.asarray(values, float)
    sign = -1.0 if name in LOWER_IS_BETTER else 1.0
    return sign * np.where(np.isinf(v), np.sign(v) * 1e6, v)


def _batch_auc_spearman(S: np.ndarray, C: np.ndarray, R: int):
    """Row-wise ROC AUC over lifts and Spearman of scores vs success counts: S, C (B, K) -> (B,), (B,).

    Each of the K grasps contributes ``C`` positive and ``R - C`` negative lifts sharing its score, so
    the AUC is ``sum_ij C_i (R - C_j) [S_i > S_j] + 1/2 [S_i = S_j]`` over the positive-negative pairs
    (equal to :func:`roc_auc` on the repeated scores; tested).
    """
    from scipy.stats import rankdata

    F = R - C
    cmp = (S[:, :, None] > S[:, None, :]) + 0.5 * (S[:, :, None] == S[:, None, :])
    wins = np.einsum("bi,bij,bj->b", C, cmp, F)
    pairs = C.sum(axis=1) * F.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        auc = np.where(pairs > 0, wins / np.where(pairs > 0, pairs, 1), np.nan)
        rs, rc = rankdata(S, axis=1), rankdata(C, axis=1)
        rs, rc = rs - rs.mean(axis=1, keepdims=True), rc - rc.mean(axis=1, keepdims=True)
        den = np.sqrt((rs * rs).sum(axis=1) * (rc * rc).sum(axis=1))
        rho = np.where(den > 0, (rs * rc).sum(axis=1) / np.where(den > 0, den, 1), np.nan)
    return auc, rho


def grasp_separation(scores, outcomes, resamples: int = 2000, permutations: int = 5000, seed: int = 0) -> dict:
    """How well per-grasp ``scores`` separate real outcomes, with intervals over GRASPS.

    Parameters
    ----------
    scores : (K,) one value per grasp, higher = predicted success.
    outcomes : (K, R) 0/1, the R repeated lifts of each grasp (1 = success).
    resamples : bootstrap size: each resample draws K grasps with replacement, each with all its
        lifts (repeats of one grasp share its score and are not independent samples).
    permutations : random permutations of the scores over the grasps (the null "the metric says
        nothing about the outcome"), for two-sided p-values.

    Returns
    -------
    dict with ``auc`` (ROC AUC over the K R lifts, :func:`roc_auc`), ``auc_ci`` (95% percentile
    bootstrap), ``auc_p`` (permutation p-value of ``|AUC - 1/2|``), ``spearman`` (rank correlation
    of the scores with the success counts), ``spearman_ci``, ``spearman_p``, and ``excludes_chance``
    (both intervals exclude chance and both p-values are below 0.05). A constant score gives AUC
    1/2, nan correlations and p = 1. Taught in lesson 06.
    """
    s = as_float_array(scores, "scores").ravel()
    y = np.asarray(outcomes)
    if y.ndim != 2 or y.shape[0] != s.shape[0]:
        raise ValueError(f"outcomes must have shape (K, R) with K = {s.shape[0]} grasps, got {y.shape}")
    y = _labels(y, y.shape)
    for name, value in (("resamples", resamples), ("permutations", permutations)):
        if int(value) != value or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    K, R = y.shape
    counts = y.sum(axis=1).astype(float)
    rng = np.random.default_rng(seed)
    boot_idx = rng.integers(0, K, (int(resamples), K))
    perm_idx = np.array([rng.permutation(K) for _ in range(int(permutations))])
    auc_b, rho_b = _batch_auc_spearman(s[boot_idx], counts[boot_idx], R)
    auc_q, rho_q = _batch_auc_spearman(s[perm_idx], np.broadcast_to(counts, perm_idx.shape), R)
    auc_0, rho_0 = _batch_auc_spearman(s[None], counts[None], R)
    auc, rho = float(auc_0[0]), float(rho_0[0])
    boot = np.stack([auc_b, rho_b], axis=1)
    perm = np.stack([auc_q, rho_q], axis=1)

    def interval(v):
        v = v[np.isfinite(v)]
        return (float(np.percentile(v, 2.5)), float(np.percentile(v, 97.5))) if len(v) else (float("nan"), float("nan"))

    def p_value(observed, null, values):
        if not np.isfinite(observed):
            return 1.0
        d = np.abs(np.nan_to_num(values, nan=null) - null)
        return float((1 + np.sum(d >= abs(observed - null) - 1e-12)) / (1 + len(values)))

    auc_ci, rho_ci = interval(boot[:, 0]), interval(boot[:, 1])
    auc_p, rho_p = p_value(auc, 0.5, perm[:, 0]), p_value(rho, 0.0, perm[:, 1])
    excludes = bool((auc_ci[0] > 0.5 or auc_ci[1] < 0.5) and (rho_ci[0] > 0 or rho_ci[1] < 0) and auc_p < 0.05 and rho_p < 0.05)
    return {"auc": auc, "auc_ci": auc_ci, "auc_p": auc_p, "spearman": rho, "spearman_ci": rho_ci, "spearman_p": rho_p,
            "excludes_chance": excludes}


def separation_table(rows, names=LAB_METRICS, resamples: int = 2000, permutations: int = 5000, seed: int = 0) -> dict:
    """:func:`grasp_separation` of every metric in ``names`` over the rows of :func:`lab_trial_rows`.

    Metrics in :data:`LOWER_IS_BETTER` are negated (``inf``, an impossible hold, ranks last).
    Returns ``{name: grasp_separation(...)}``. Taught in lesson 06.
    """
    outcomes = np.array([r["trials"] for r in rows], int)
    return {n: grasp_separation(_ranking_score([r[n] for r in rows], n), outcomes, resamples, permutations, seed)
            for n in names}


def gamma_sensitivity(grasps: dict, meshes: dict, gammas, mu: float = 0.5, mass: float = 0.25,
                      resamples: int = 2000, permutations: int = 2000, seed: int = 0) -> dict:
    """How the gamma-dependent metrics of the real grasps and their separation move with ``gamma``.

    For each ``gamma`` (m): Ferrari-Canny L1 and gravity resistance (soft fingers, as in
    :func:`two_finger_metrics`) of every grasp, and their :func:`grasp_separation`. Force closure,
    robust force closure (two soft contacts: any ``gamma > 0``), the singular value and the lever arm
    do not depend on ``gamma``. Returns ``{gamma: {"ferrari_canny_L1": {..., "values"}, "gravity_resistance_N": ...}}``.
    Taught in lesson 06.
    """
    gammas = [float(g) for g in np.atleast_1d(as_float_array(gammas, "gammas"))]
    if any(g <= 0 for g in gammas):
        raise ValueError(f"gammas must be positive lengths (m), got {gammas}")
    pairs, outcomes = [], []
    for name, z in grasps.items():
        mesh = meshes[name]
        com = _object_com(mesh)
        for g in range(len(z["results"])):
            pairs.append(_pair_frame(np.asarray(z["grasp_vertices"][g], float), np.asarray(z["normals"][g], float), com, mesh))
            outcomes.append(np.asarray(z["results"][g]).astype(int))
    outcomes = np.array(outcomes)
    out = {}
    for gamma in gammas:
        values = {"ferrari_canny_L1": [ferrari_canny(n, p, mu, "L1", 8, r, gamma=gamma) for n, p, r in pairs],
                  "gravity_resistance_N": [gravity_resistance(n, p, mu, mass, [0, 0, 0], gamma=gamma, soft=True) for n, p, _ in pairs]}
        out[gamma] = {k: {**grasp_separation(_ranking_score(v, k), outcomes, resamples, permutations, seed), "values": v}
                      for k, v in values.items()}
    return out


def _labels(labels, shape) -> np.ndarray:
    y = np.asarray(labels)
    if y.shape != shape:
        raise ValueError(f"labels must have the shape of scores {shape}, got {y.shape}")
    if y.dtype != bool and not np.isin(y, (0, 1)).all():
        raise ValueError("labels must be booleans or 0/1 (1 = success)")
    return y.astype(bool)


def roc_auc(scores, labels, strata=None) -> float:
    """ROC AUC of ``scores`` (higher = predicted success) against boolean ``labels``.

    The Mann-Whitney statistic: the probability that a random positive scores above a random
    negative, ties counted 1/2; nan when one class is empty. With ``strata`` (one id per sample,
    for example the object), only pairs within a stratum are compared: a metric then gets no
    credit for ranking whole objects (easy ones above hard ones), only for ranking grasps on the
    same object.

    Examples
    --------
    >>> roc_auc([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1])
    0.75
    """
    from scipy.stats import rankdata

    s = as_float_array(scores, "scores").ravel()
    y = _labels(np.ravel(labels), s.shape)
    if strata is None:
        npos, nneg = int(y.sum()), int((~y).sum())
        if npos == 0 or nneg == 0:
            return float("nan")
        r = rankdata(s)
        return float((r[y].sum() - npos * (npos + 1) / 2) / (npos * nneg))
    g = np.asarray(strata).ravel()
    if g.shape != s.shape:
        raise ValueError(f"strata must have the shape of scores {s.shape}, got {g.shape}")
    wins = pairs = 0.0
    for k in np.unique(g):
        m = g == k
        n = float(y[m].sum() * (~y[m]).sum())
        if n:
            wins += roc_auc(s[m], y[m]) * n
            pairs += n
    return float(wins / pairs) if pairs else float("nan")


def bootstrap_auc(scores, labels, groups=None, resamples: int = 2000, seed: int = 0, strata=None) -> dict:
    """ROC AUC with a 95% percentile bootstrap interval, resampling whole ``groups``.

    Repeats of one grasp share its metric value and are not independent; resampling grasps
    (``groups``: one id per trial) rather than trials keeps the interval honest. ``strata`` as in
    :func:`roc_auc`. Returns ``{"auc", "ci": (low, high), "se"}``.
    """
    s = as_float_array(scores, "scores").ravel()
    y = _labels(np.ravel(labels), s.shape)
    g = np.arange(len(s)) if groups is None else np.asarray(groups).ravel()
    if g.shape != s.shape:
        raise ValueError(f"groups must have the shape of scores {s.shape}, got {g.shape}")
    st = None if strata is None else np.asarray(strata).ravel()
    if int(resamples) != resamples or resamples < 1:
        raise ValueError(f"resamples must be a positive integer, got {resamples!r}")
    ids, inv = np.unique(g, return_inverse=True)
    members = [np.flatnonzero(inv == i) for i in range(len(ids))]
    rng = np.random.default_rng(seed)
    values = []
    for _ in range(int(resamples)):
        pick = np.concatenate([members[i] for i in rng.integers(0, len(ids), len(ids))])
        a = roc_auc(s[pick], y[pick], None if st is None else st[pick])
        if np.isfinite(a):
            values.append(a)
    auc = roc_auc(s, y, st)
    if not values:
        return {"auc": auc, "ci": (float("nan"), float("nan")), "se": float("nan")}
    return {"auc": auc, "ci": (float(np.percentile(values, 2.5)), float(np.percentile(values, 97.5))),
            "se": float(np.std(values))}
