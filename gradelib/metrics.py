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
* **Grasp-matrix measures** of the hard-contact grasp map ``G`` (6 x 3M, :func:`gradelib.socp.grasp_map`):
  the minimum singular value; the wrench-ellipsoid volume ``prod(sigma_i) = sqrt(det(G G^T))``, the
  volume (up to the unit ball's constant) of the wrenches produced by unit-norm stacked contact
  forces; the isotropy index ``sigma_min / sigma_max``.
* **Soft fingers**: a contact transmits ``(f_x, f_y, f_z)`` in its frame and a torsional moment
  ``tau`` about the normal, with ``||(f_x, f_y)|| <= mu f_z`` and ``|tau| <= gamma f_z``; ``gamma``
  is a length (metres), roughly the radius of the contact patch times its friction.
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
]

PAD_PATCH_RADIUS = 0.004
"""Radius (m) of a fingertip pad's contact patch used by the course: 4 mm, a rubber pad of a
parallel-jaw gripper (Baxter's fingertips are about 1-2 cm wide) pressed with 10-30 N on a rigid
object. Lesson 06 argues the value and shows how its conclusions move with it."""


def pad_gamma(mu: float, radius: float = PAD_PATCH_RADIUS) -> float:
    """Torsional friction length ``gamma`` (m) of a flat circular patch of ``radius`` with friction ``mu``.

    With uniform pressure ``f_z / (pi a^2)`` over the disc of radius ``a``, the largest moment
    about the normal before the patch spins is ``int_0^a mu (f_z / (pi a^2)) r 2 pi r dr = (2/3) mu a f_z``,
    so ``gamma = (2/3) mu a`` (Hertzian pressure gives ``(3 pi / 16) mu a``, 12% less).

    Examples
    --------
    >>> round(pad_gamma(0.5, 0.004), 6)
    0.001333
    """
    mu = float(as_coefficients(mu, "mu", ()))
    radius = float(as_coefficients(radius, "radius", ()))
    return 2.0 / 3.0 * mu * radius


PAD_GAMMA = pad_gamma(0.5)
"""The course's soft-finger ``gamma`` (m): ``pad_gamma(0.5)`` = 1.33 mm, for the lab's friction 0.5.
The lab's own value 0.1, read as a length, would be a 30 cm patch (lesson 06). Used by lessons 06,
07, 08, 11, :mod:`gradelib.sim` and ``benchmarks/real_trials.py``."""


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
    rho = float(np.max(np.linalg.norm(points, axis=1))) if torque_scale is None else float(torque_scale)
    if not np.isfinite(rho) or rho <= 0:
        raise ValueError(f"torque_scale must be a positive length, got {torque_scale!r}")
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


def grasp_matrix_measures(normals, points) -> dict:
    """Minimum singular value, ellipsoid volume ``prod sigma`` and isotropy of the grasp map.

    Examples
    --------
    >>> r = grasp_matrix_measures([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    >>> round(r["min_singular_value"], 6)
    0.0
    """
    G = grasp_map(normals, points)
    s = np.linalg.svd(G, compute_uv=False)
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


def gravity_resistance(normals, points, friction_coeffs, mass: float, com, gamma: float = 0.0, soft: bool = False) -> float:
    """Smallest largest normal force (N) with which the contacts hold the object against gravity.

    Gravity is ``-z`` at 9.81 m/s^2, so the wrench to resist is ``(m g, c x m g)``; the contact
    forces must satisfy ``G f = -(m g, c x m g)`` inside their cones (and ``|tau| <= gamma f_z`` for
    soft fingers). Solved as a second-order cone program (cvxpy, Clarabel); an infeasible grasp
    returns ``inf``, not an exception.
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
        cons += [cp.norm(fi[:2]) <= mus[i] * fi[2], fi[2] <= t]
        if soft:
            cons += [cp.abs(fi[3]) <= gamma * fi[2]]
    problem = cp.Problem(cp.Minimize(t), cons)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return float("inf")
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return float("inf")
    return float(t.value)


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
    (flipped, inward) face normal; without one, each normal is tilted by N(0, sigma_normal^2)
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


def two_finger_metrics(contacts, outward_normals, mu: float, gamma: float, mass: float, com, mesh=None,
                       sigma_position: float = 0.002, sigma_mu: float = 0.2, samples: int = 1000, seed: int = 0) -> dict:
    """Every course metric of one parallel-jaw grasp, as used against lift trials.

    Parameters
    ----------
    contacts : (2, 3) contact points, object frame, metres.
    outward_normals : (2, 3) mesh normals at the contacts (outward; flipped here).
    mu, gamma : friction coefficient and torsional friction length (m) of the fingers.
    mass : kg. com : (3,) centre of mass, object frame. mesh : optional trimesh for robust closure.

    Returns a dict: ``force_closure`` (soft two-contact test, 0 or 1), ``ferrari_canny_L1`` (soft,
    torques over the object's radius about ``com``), ``gravity_resistance_N`` (smallest largest
    normal force holding the weight, soft fingers, inf when impossible), ``robust_force_closure``
    (Monte Carlo probability: ``sigma_position`` m on the mesh, friction times exp(N(0, sigma_mu^2))),
    ``min_singular_value`` of the soft grasp map, ``lever_arm_m``: the moment arm of gravity about the
    jaw axis, ``|(a x z) . (com - c1)|`` for jaw axis ``a`` and object-frame up ``z`` (the object
    stands as in its mesh frame); gravity twists the grasp about the jaw axis with ``m g`` times it.
    Taught in lessons 06 (the metrics) and 11 (scored against simulated trials).
    """
    contacts = as_vectors(contacts, "contacts", dims=(3,), ndim=2)
    outward = as_unit_vectors(outward_normals, "outward_normals", dims=(3,), ndim=2)
    if contacts.shape != (2, 3) or outward.shape != (2, 3):
        raise ValueError(f"contacts and outward_normals must have shape (2, 3), got {contacts.shape} and {outward.shape}")
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    inward = -outward
    rel = contacts - com  # torques about the centre of mass
    radius = float(np.max(np.linalg.norm(mesh.vertices - com, axis=1))) if mesh is not None \
        else float(np.max(np.linalg.norm(rel, axis=1)))
    axis = (contacts[1] - contacts[0]) / np.linalg.norm(contacts[1] - contacts[0])
    rfc = robust_force_closure(contacts, inward, mu, sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples,
                               gamma=gamma, mesh=mesh, seed=seed)
    return {
        "force_closure": float(two_contact_soft(contacts, inward, mu, gamma)),
        "ferrari_canny_L1": ferrari_canny(inward, rel, mu, "L1", 8, radius, gamma=gamma),
        "gravity_resistance_N": gravity_resistance(inward, rel, mu, mass, [0, 0, 0], gamma=gamma, soft=True),
        "robust_force_closure": rfc["p"],
        "min_singular_value": float(np.linalg.svd(soft_grasp_map(inward, rel), compute_uv=False).min()),
        "lever_arm_m": float(abs(np.cross(axis, [0.0, 0.0, 1.0]) @ (com - contacts[0]))),
    }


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
