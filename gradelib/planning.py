"""Grasp planning: the parallel-jaw grasp frame, candidates on meshes and point clouds, accessibility.

Taught in lessons 07 (meshes: ray-cast candidates, the grasp frame, the face-size closed form) and
08 (point clouds: PCA normals, antipodal pairs, accessibility at the current and the target pose).

Conventions: contact points in the object (mesh) frame, metres; poses are 4x4 transforms. The
grasp frame ``X_OG`` of a parallel-jaw grasp with contacts ``c1, c2`` has its origin at their
midpoint, ``y`` along the contact line (from ``c1`` to ``c2``), ``z`` the approach direction (from
the gripper toward the object: toward the centre of mass, made orthogonal to ``y``; the most
downward direction orthogonal to ``y`` when that degenerates) and ``x = y cross z``.
"""

from __future__ import annotations

import os

import numpy as np

from .validation import (
    as_bool,
    as_choice,
    as_count,
    as_float_array,
    as_nonnegative,
    as_positive,
    as_real_scalar,
    as_shape,
    as_vectors,
)

__all__ = ["grasp_frame", "rotation_angle", "course_objects", "load_mesh", "lab_mesh", "sample_mesh_grasps", "rank_grasps",
           "sample_jaw_grasps", "percentile_among", "lab_grasp_ranks", "parallel_face_closure", "estimate_normals", "antipodal_pairs", "accessible", "accessible_at_pose", "transform_points"]


def grasp_frame(c1, c2, com) -> np.ndarray:
    """Grasp frame ``X_OG`` (4x4) of a parallel-jaw grasp (see the module docstring).

    Examples
    --------
    >>> np.round(grasp_frame([0, -0.02, 0.05], [0, 0.02, 0.05], [0, 0, 0]), 6) + 0.0
    array([[-1.  ,  0.  ,  0.  ,  0.  ],
           [ 0.  ,  1.  ,  0.  ,  0.  ],
           [ 0.  ,  0.  , -1.  ,  0.05],
           [ 0.  ,  0.  ,  0.  ,  1.  ]])
    """
    c1 = as_vectors(c1, "c1", dims=(3,), ndim=1)
    c2 = as_vectors(c2, "c2", dims=(3,), ndim=1)
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    y = c2 - c1
    if np.linalg.norm(y) < 1e-12:
        raise ValueError("c1 and c2 must be distinct contact points")
    y /= np.linalg.norm(y)
    mid = 0.5 * (c1 + c2)
    z = com - mid
    z -= (z @ y) * y
    if np.linalg.norm(z) < 1e-9:  # the centre of mass is on the contact line: approach from above
        z = np.array([0.0, 0.0, -1.0]) - (-y[2]) * y
        if np.linalg.norm(z) < 1e-9:  # contact line vertical: any horizontal approach
            z = np.array([1.0, 0.0, 0.0]) - y[0] * y
    z /= np.linalg.norm(z)
    x = np.cross(y, z)
    X = np.eye(4)
    X[:3, :3] = np.stack([x, y, z], axis=1)
    X[:3, 3] = mid
    return X


def rotation_angle(R1, R2) -> float:
    """Angle (radians, in [0, pi]) of the rotation ``R1^T R2`` between two 3x3 rotations.

    Examples
    --------
    >>> round(rotation_angle(np.eye(3), np.diag([1.0, -1.0, -1.0])), 6)
    3.141593
    """
    R1, R2 = as_shape(R1, "R1", (3, 3)), as_shape(R2, "R2", (3, 3))
    c = (np.trace(R1.T @ R2) - 1) / 2
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


# ----------------------------------------------------------------------------- objects
def _revolve(profile, sections=48):
    """Solid of revolution about z from a (r, z) profile that starts and ends on the axis."""
    import trimesh

    mesh = trimesh.creation.revolve(np.asarray(profile, float), sections=sections)
    mesh.fix_normals()
    return mesh


def course_objects() -> dict:
    """The procedural objects of lesson 07 (metres, watertight trimesh meshes, density 1000 kg/m^3).

    ``pawn`` (a chess pawn as a solid of revolution), ``nozzle`` (a tapered tube-like spout),
    ``gear`` (an extruded 12-tooth gear), ``box`` and ``cylinder``.
    """
    import trimesh
    from shapely.geometry import Polygon

    pawn = _revolve([[0, 0], [0.022, 0], [0.022, 0.006], [0.016, 0.012], [0.009, 0.03], [0.007, 0.045],
                     [0.012, 0.05], [0.008, 0.055], [0.011, 0.065], [0.009, 0.075], [0.0, 0.078]])
    nozzle = _revolve([[0, 0], [0.018, 0], [0.018, 0.03], [0.01, 0.06], [0.006, 0.09], [0.0, 0.09]])
    teeth, r_in, r_out = 12, 0.025, 0.031
    angles = np.linspace(0, 2 * np.pi, 4 * teeth, endpoint=False)
    radii = np.where((np.arange(4 * teeth) // 2) % 2 == 0, r_in, r_out)
    gear = trimesh.creation.extrude_polygon(Polygon(np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)), 0.015)
    objects = {"pawn": pawn, "nozzle": nozzle, "gear": gear,
               "box": trimesh.creation.box((0.05, 0.03, 0.08)), "cylinder": trimesh.creation.cylinder(0.02, 0.1, sections=64)}
    for mesh in objects.values():
        mesh.density = 1000.0
    return objects


def load_mesh(path):
    """Load a user mesh file (any format trimesh reads) as one triangle mesh; errors name the file."""
    return _read_mesh(path, "path")


def _read_mesh(path, name, **kwargs):
    """Read a mesh file; every failure is a ValueError naming the argument ``name`` and the file."""
    import trimesh

    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path to a mesh file, got {type(path).__name__}")
    try:
        mesh = trimesh.load(path, force="mesh", **kwargs)
    except Exception as exc:
        raise ValueError(f"{name}: could not read a mesh from {str(path)!r} ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"{name}: {str(path)!r} holds no triangles")
    return mesh


def _mesh(mesh, name="mesh"):
    """A ``trimesh.Trimesh`` with at least one face, or a path to a mesh file (read here)."""
    import trimesh

    if isinstance(mesh, (str, os.PathLike)):
        return _read_mesh(mesh, name)
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(f"{name} must be a trimesh.Trimesh or a path to a mesh file, got {type(mesh).__name__}")
    if len(mesh.faces) == 0:
        raise ValueError(f"{name} holds no triangles")
    return mesh


def _opening(width, name="width"):
    """An opening range (min, max) in metres with 0 <= min < max."""
    w = as_shape(width, name, (2,))
    if not 0 <= w[0] < w[1]:
        raise ValueError(f"{name} must be (min, max) with 0 <= min < max, got {w.tolist()}")
    return float(w[0]), float(w[1])


def _candidate_arguments(count, width, table_z, clearance, seed):
    count = as_count(count, "count", minimum=1, maximum=10**6)
    lo, hi = _opening(width)
    table_z = None if table_z is None else as_real_scalar(table_z, "table_z")
    return count, lo, hi, table_z, as_nonnegative(clearance, "clearance"), as_count(seed, "seed")


def lab_mesh(name: str, path=None):
    """The lab report's scanned mesh ``"pawn"`` or ``"nozzle"`` (metres, mesh frame), as shipped.

    Read from ``data/lab/<name>.ply`` (see :mod:`gradelib.shipped_data`) with ``process=False``, so the
    triangles are the lab's own, in its order. The pawn's scan has holes (not watertight); the
    nozzle's, with its duplicate vertices merged in the shipped file, is closed. Taught in lessons
    06, 07 and 11.

    Examples
    --------
    >>> m = lab_mesh("nozzle")
    >>> len(m.faces), m.is_watertight, lab_mesh("pawn").is_watertight
    (1868, True, False)
    """
    import trimesh

    from .shipped_data import LAB_OBJECTS, data_file

    if not isinstance(name, str) or name not in LAB_OBJECTS:
        raise ValueError(f"name must be one of {LAB_OBJECTS}, got {name!r}")
    if path is None:
        return _read_mesh(data_file(f"lab/{name}.ply"), "name", process=False)
    return _read_mesh(path, "path", process=False)


# ----------------------------------------------------------------------------- candidates
def sample_mesh_grasps(mesh, count: int = 200, width=(0.0, 0.075), table_z=None, clearance: float = 0.01, seed: int = 0):
    """Parallel-jaw grasp candidates on a mesh by ray casting through the object.

    Samples ``count`` surface points; from each, a ray along the inward normal finds where it leaves
    the object, the second contact. Pairs are kept when their distance is inside ``width`` (the
    gripper's opening range, metres) and, with ``table_z``, both contacts are at least
    ``clearance`` above the table.

    Returns ``(contacts (K, 2, 3), outward_normals (K, 2, 3))`` (mesh normals point outward; flip
    them before handing contacts to :mod:`gradelib.closure` or :mod:`gradelib.metrics`).
    """
    import trimesh

    mesh = _mesh(mesh)
    count, lo, hi, table_z, clearance, seed = _candidate_arguments(count, width, table_z, clearance, seed)
    points, faces = trimesh.sample.sample_surface(mesh, count, seed=seed)
    n1 = mesh.face_normals[faces]
    origins = points - 1e-6 * n1
    hits, ray_index, tri = mesh.ray.intersects_location(origins, -n1, multiple_hits=True)
    contacts, normals = [], []
    for i in range(len(points)):
        sel = np.flatnonzero(ray_index == i)
        if sel.size == 0:
            continue
        dist = np.linalg.norm(hits[sel] - points[i], axis=1)
        ok = dist > 1e-5
        if not ok.any():
            continue
        j = sel[ok][np.argmin(dist[ok])]  # the first exit along the ray
        q, n2 = hits[j], mesh.face_normals[tri[j]]
        w = np.linalg.norm(q - points[i])
        if not lo <= w <= hi:
            continue
        if table_z is not None and min(points[i][2], q[2]) < table_z + clearance:
            continue
        contacts.append([points[i], q])
        normals.append([n1[i], n2])
    return np.array(contacts).reshape(-1, 2, 3), np.array(normals).reshape(-1, 2, 3)


def rank_grasps(contacts, normals, metric) -> np.ndarray:
    """Indices of the candidates sorted by ``metric(contacts_k, outward_normals_k)``, best first.

    ``contacts`` and ``normals`` (K, 2, 3) as :func:`sample_mesh_grasps` returns them; ``metric``
    a callable returning one real score per grasp (higher is better; ``inf`` allowed, NaN refused).
    """
    contacts = as_vectors(contacts, "contacts", dims=(3,), ndim=3)
    normals = as_vectors(normals, "normals", dims=(3,), ndim=3)
    if contacts.shape[1] != 2 or normals.shape != contacts.shape:
        raise ValueError(f"contacts and normals must both have shape (K, 2, 3), got {contacts.shape} and {normals.shape}")
    if not callable(metric):
        raise TypeError(f"metric must be callable, got {type(metric).__name__}")
    scores = _scores([metric(c, n) for c, n in zip(contacts, normals)], "metric's scores")
    return np.argsort(-scores, kind="stable")


def _scores(x, name) -> np.ndarray:
    """Real scores (..., may be +-inf, never NaN), as floats."""
    if x is None or isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be numbers, got {type(x).__name__}")
    try:
        raw = np.asarray(x)
    except ValueError:
        raise ValueError(f"{name} must be a rectangular array of numbers (got a ragged sequence)") from None
    if raw.dtype.kind not in "iuf":
        as_float_array(x, name)  # raises the kind error (complex, bools, strings)
        raw = np.asarray(x, float)
    arr = raw.astype(float)
    if np.isnan(arr).any():
        raise ValueError(f"{name} must not contain NaN")
    return arr


def sample_jaw_grasps(mesh, count: int = 200, width=(0.03, 0.075), table_z=None, clearance: float = 0.01, seed: int = 0):
    """Parallel-jaw candidates where closing jaws touch a mesh first: the two ends of a line through it.

    Samples ``count`` surface points. A point is a jaw contact only when one side of its face is open
    (a ray from it along that side's normal hits nothing): that side is outside, whatever the mesh's
    winding (the lab's pawn scan has holes and inward-wound faces). Along the opposite direction the
    line crosses the object; the jaw closing from that end touches the **farthest** hit (a hollow
    part's inner walls are never touched, unlike :func:`sample_mesh_grasps`'s first exit). Pairs are
    kept when their distance is inside ``width`` (opening range, m) and, with ``table_z``, both
    contacts are at least ``clearance`` above the table. Points with both sides blocked (no straight
    jaw line from outside) or both open (a loose sheet) are dropped. Finger collisions along the
    approach are not checked. Taught in lesson 07 (the lab's meshes).

    Returns ``(contacts (K, 2, 3), outward_normals (K, 2, 3))``: each normal points out of the object,
    away from the other contact (flip them before :mod:`gradelib.closure` / :mod:`gradelib.metrics`).
    """
    import trimesh

    mesh = _mesh(mesh)
    count, lo, hi, table_z, clearance, seed = _candidate_arguments(count, width, table_z, clearance, seed)
    tol = 1e-5 * float(np.ptp(mesh.bounds, axis=0).max())  # hits closer than this are the start face itself
    points, faces = trimesh.sample.sample_surface(mesh, int(count), seed=seed)
    n = np.asarray(mesh.face_normals[faces], float)
    far = {}  # sign -> (distance of the farthest hit along sign * n, its point, its face); distance 0 = open
    for sign in (1.0, -1.0):
        hits, index, tri = mesh.ray.intersects_location(points, sign * n, multiple_hits=True)
        dist = np.linalg.norm(hits - points[index], axis=1) if len(index) else np.zeros(0)
        best = np.zeros(len(points))
        where, face = np.zeros((len(points), 3)), np.full(len(points), -1)
        for h, i, t, d in zip(hits, index, tri, dist):
            if d > tol and d > best[i]:
                best[i], where[i], face[i] = d, h, t
        far[sign] = (best, where, face)
    contacts, normals = [], []
    for i in range(len(points)):
        open_plus, open_minus = far[1.0][0][i] == 0, far[-1.0][0][i] == 0
        if open_plus == open_minus:  # both sides blocked, or a loose sheet
            continue
        sign = 1.0 if open_plus else -1.0  # outward = sign * n; the line goes through along -sign * n
        w, q, t = far[-sign][0][i], far[-sign][1][i], far[-sign][2][i]
        if not lo <= w <= hi:
            continue
        if table_z is not None and min(points[i][2], q[2]) < float(table_z) + clearance:
            continue
        out = sign * n[i]
        nq = np.asarray(mesh.face_normals[t], float)
        nq = nq if nq @ out < 0 else -nq  # outward at q: away from the first contact
        contacts.append([points[i], q])
        normals.append([out, nq])
    return np.array(contacts, float).reshape(-1, 2, 3), np.array(normals, float).reshape(-1, 2, 3)


def _compare(values, candidates, lower_is_better: bool, rtol: float):
    """(G, K) boolean ``worse`` and ``tied`` of each candidate against each value (ties within ``rtol``)."""
    v = np.atleast_1d(_scores(values, "values"))
    c = _scores(candidates, "candidates").ravel()
    if v.ndim != 1:
        raise ValueError(f"values must be one-dimensional, got shape {np.shape(values)}")
    if c.size == 0:
        raise ValueError("candidates must hold at least one value")
    rtol = as_nonnegative(rtol, "rtol")
    lower_is_better = as_bool(lower_is_better, "lower_is_better")
    sign = -1.0 if lower_is_better else 1.0
    v, c = sign * v[:, None], sign * c[None, :]
    with np.errstate(invalid="ignore"):
        tied = (c == v) | (np.isfinite(v) & np.isfinite(c) & (np.abs(c - v) <= rtol * np.maximum(1.0, np.abs(v))))
    return (c < v) & ~tied, tied, (c > v) & ~tied


def percentile_among(values, candidates, lower_is_better: bool = False, rtol: float = 1e-6) -> np.ndarray:
    """Mid-rank percentile of each value among candidate values: the share of candidates it beats.

    ``100 (#{c worse than v} + #{c tied with v} / 2) / K`` for ``K`` candidates, so a value tied with
    every candidate scores 50, one better than all scores 100, one worse than all 0. Values within
    ``rtol`` (relative, absolute below 1) tie: the metrics come from LP and QP solvers whose equal
    optima differ in the eighth digit. ``inf`` compares as itself (an impossible hold, gravity
    resistance ``inf``, is worst when ``lower_is_better``). ``values`` (G,), ``candidates`` (K,) ->
    (G,) percent. Taught in lesson 07.

    Examples
    --------
    >>> percentile_among([2.0, 0.0, 9.0], [1.0, 2.0, 3.0, 4.0])
    array([ 37.5,   0. , 100. ])
    """
    worse, tied, _ = _compare(values, candidates, lower_is_better, rtol)
    return 100.0 * (worse.sum(axis=1) + 0.5 * tied.sum(axis=1)) / worse.shape[1]


def lab_grasp_ranks(mesh, lab: dict, count: int = 300, samples: int = 200, gamma=None, table: bool = True,
                    clearance: float = 0.01, candidates=None, seed: int = 0, torsion: str = "elliptic") -> dict:
    """Where recorded grasps rank among the course's candidates on the same mesh, under every metric.

    Parameters
    ----------
    mesh : trimesh of the object (mesh frame, metres; :func:`lab_mesh`).
    lab : dict of :func:`gradelib.shipped_data.lab_grasps`: ``grasp_vertices`` (G, 2, 3), outward
        ``normals`` (G, 2, 3), ``mu``, ``mass`` (kg), ``min_opening``, ``max_opening`` (m).
    count : surface samples for :func:`sample_jaw_grasps` (opening range = the lab's; with ``table``,
        a table at the mesh's lowest point and ``clearance`` m above it).
    samples : robust force closure's Monte Carlo size, the same for candidates and recorded grasps
        (recorded grasp ``g`` uses seed ``g`` as :func:`gradelib.lab_report.lab_trial_rows` does; every
        candidate uses ``seed``: common random numbers, so a candidate's score does not depend on its
        place in the list).
    gamma : torsional friction length (m); default :data:`gradelib.metrics.PAD_GAMMA`.
    candidates : optional ``(contacts (K, 2, 3), outward_normals (K, 2, 3))`` to score instead of sampling.
    torsion : the soft-finger torsion model of :func:`gradelib.metrics.two_finger_metrics`, default
        ``"elliptic"`` as in :func:`gradelib.lab_report.lab_trial_rows` (``"decoupled"``: the box).

    Every grasp is scored by :func:`gradelib.metrics.two_finger_metrics` (the lesson-06 numbers)
    with the centre of mass of :func:`gradelib.lab_report.lab_trial_rows` (the mesh's, or the vertex
    mean when the scan is not watertight) and the same ``mesh`` for robust closure, less its
    zero-area faces (the pawn scan has two): they have no normal, so a perturbed contact projected
    onto one has no direction; the vertices, and so the closest surface points, are unchanged.

    Returns
    -------
    dict with ``contacts``, ``normals`` (the candidates), ``com`` (3,), ``table_z`` (or None),
    ``candidate_metrics`` and ``lab_metrics`` ({metric: (K,) / (G,)}), ``percentile`` ({metric: (G,)}
    :func:`percentile_among`, metrics in :data:`gradelib.metrics.LOWER_IS_BETTER` reversed) and
    ``rank`` ({metric: (G,) int}, 1 + the number of candidates better beyond the tie tolerance),
    ``degenerate_faces`` (how many zero-area faces were left out) and ``lab_line_ends``
    (G,) bool: whether each recorded pair is the two ends of its jaw line through the mesh, as every
    candidate is (False: the closing jaws would touch another part of the surface first). Taught in
    lesson 07.
    """
    from .metrics import METRICS, LOWER_IS_BETTER, PAD_GAMMA, _object_com, two_finger_metrics

    mesh = _mesh(mesh)
    if not isinstance(lab, dict):
        raise TypeError(f"lab must be the dict of shipped_data.lab_grasps, got {type(lab).__name__}")
    for key in ("grasp_vertices", "normals", "mu", "mass", "min_opening", "max_opening"):
        if key not in lab:
            raise ValueError(f"lab has no entry {key!r} (expected the dict of shipped_data.lab_grasps)")
    samples = as_count(samples, "samples", minimum=1, maximum=10**6)
    count, seed = as_count(count, "count", minimum=1, maximum=10**6), as_count(seed, "seed")
    table, clearance = as_bool(table, "table"), as_nonnegative(clearance, "clearance")
    gamma = PAD_GAMMA if gamma is None else as_nonnegative(gamma, "gamma")
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    mu, mass = as_nonnegative(lab["mu"], "lab['mu']"), as_positive(lab["mass"], "lab['mass']")
    com = _object_com(mesh)
    table_z = float(mesh.bounds[0, 2]) if table else None
    good = np.linalg.norm(mesh.face_normals, axis=1) > 0.5  # trimesh gives zero-area faces a zero normal
    scoring = mesh
    if not good.all():
        scoring = mesh.copy()
        scoring.update_faces(good)
    if candidates is None:
        contacts, normals = sample_jaw_grasps(mesh, count, width=(lab["min_opening"], lab["max_opening"]), table_z=table_z,
                                              clearance=clearance, seed=seed)
    else:
        contacts = as_vectors(candidates[0], "candidates[0]", dims=(3,), ndim=3)
        normals = as_vectors(candidates[1], "candidates[1]", dims=(3,), ndim=3)
        if contacts.shape[1:] != (2, 3) or normals.shape != contacts.shape:
            raise ValueError(f"candidates must be two arrays of shape (K, 2, 3), got {contacts.shape} and {normals.shape}")
    if len(contacts) == 0:
        raise ValueError("no candidate grasp to compare with: sample more points (count) or check the opening range")

    def score(pairs, normal_pairs, seeds):
        rows = [two_finger_metrics(c, n, mu, gamma, mass, com, mesh=scoring, samples=int(samples), seed=int(s), torsion=torsion)
                for c, n, s in zip(pairs, normal_pairs, seeds)]
        return {m: np.array([r[m] for r in rows], float) for m in METRICS}

    cand = score(contacts, normals, np.full(len(contacts), int(seed)))
    rec = score(np.asarray(lab["grasp_vertices"], float), np.asarray(lab["normals"], float), range(len(lab["grasp_vertices"])))
    percentile, rank = {}, {}
    for m in METRICS:
        low = m in LOWER_IS_BETTER
        percentile[m] = percentile_among(rec[m], cand[m], lower_is_better=low)
        rank[m] = 1 + _compare(rec[m], cand[m], low, 1e-6)[2].sum(axis=1)
    return {"contacts": contacts, "normals": normals, "com": com, "table_z": table_z, "candidate_metrics": cand,
            "lab_metrics": rec, "percentile": percentile, "rank": rank, "degenerate_faces": int(np.sum(~good)),
            "lab_line_ends": _line_ends(mesh, np.asarray(lab["grasp_vertices"], float))}


def _line_ends(mesh, pairs) -> np.ndarray:
    """(G,) bool: no surface on the line through each contact pair beyond either contact."""
    tol = 1e-5 * float(np.ptp(mesh.bounds, axis=0).max())
    axis = pairs[:, 1] - pairs[:, 0]
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    ends = np.ones(len(pairs), bool)
    for origin, direction in ((pairs[:, 0], -axis), (pairs[:, 1], axis)):
        hits, index, _ = mesh.ray.intersects_location(origin, direction, multiple_hits=True)
        for h, i in zip(hits, index):
            if np.linalg.norm(h - origin[i]) > tol:
                ends[i] = False
    return ends


def parallel_face_closure(width: float, mu: float, sigma_position: float, sigma_mu: float = 0.0) -> float:
    """Probability that a squeeze across two parallel, unbounded faces stays in force closure under noise.

    The closed form behind lesson 07's "large faces" computation: the limit of
    :func:`gradelib.metrics.robust_force_closure` on a mesh whose faces are much larger than the
    position noise. The contacts sit opposite each other ``width`` apart (metres); each moves by
    N(0, ``sigma_position``^2 I) and is projected back onto its face, so the in-face offsets
    ``d1, d2`` are N(0, sigma^2 I_2) and the contact line tilts from the normals by ``theta`` with
    ``tan theta = |d2 - d1| / width``, where ``|d2 - d1|`` is Rayleigh with scale ``sigma sqrt 2``:
    ``P(|d2 - d1| < r) = 1 - exp(-r^2 / (4 sigma^2))``. Two soft fingers hold when the line is
    inside both cones (lesson 03), ``tan theta < min(mu_1, mu_2)`` with ``mu_i = mu exp(sigma_mu X_i)``,
    ``X_i ~ N(0, 1)``; the minimum of two standard normals has density ``2 phi(x) (1 - Phi(x))``, so

    ``P = int 2 phi(x) (1 - Phi(x)) [1 - exp(-(width mu e^(sigma_mu x))^2 / (4 sigma^2))] dx``

    (with ``sigma_mu = 0``: ``1 - exp(-(width mu)^2 / (4 sigma^2))``).

    Examples
    --------
    >>> round(parallel_face_closure(0.03, 0.5, 0.005), 4)  # 1 - exp(-2.25)
    0.8946
    """
    from scipy import integrate, stats

    width, mu, sigma_position = as_positive(width, "width"), as_positive(mu, "mu"), as_positive(sigma_position, "sigma_position")
    sigma_mu = as_nonnegative(sigma_mu, "sigma_mu")

    def hold(x):
        r = float(width) * float(mu) * np.exp(float(sigma_mu) * x)
        return 1.0 - np.exp(-(r * r) / (4.0 * float(sigma_position) ** 2))

    if sigma_mu == 0:
        return float(hold(0.0))
    density = lambda x: 2.0 * stats.norm.pdf(x) * stats.norm.sf(x)  # noqa: E731
    value, _ = integrate.quad(lambda x: density(x) * hold(x), -12.0, 12.0, limit=200)
    return float(value)


# ----------------------------------------------------------------------------- point clouds
def estimate_normals(points, k: int = 16, interior=None) -> np.ndarray:
    """Outward unit normals of a point cloud by local PCA over the ``k`` nearest neighbours.

    The normal of each point is the direction of least variance of its neighbourhood (the
    eigenvector of the smallest eigenvalue of the local covariance); PCA leaves its sign open, so
    each normal is flipped to point away from ``interior`` (default: the cloud's centroid), which
    is right for convex-ish objects seen from all sides.
    """
    from scipy.spatial import cKDTree

    points = as_vectors(points, "points", dims=(3,), ndim=2)
    if len(points) < 3:
        raise ValueError(f"points must hold at least 3 points, got {len(points)}")
    k = as_count(k, "k", minimum=3, maximum=len(points))
    _, idx = cKDTree(points).query(points, k=k)
    nb = points[idx] - points[idx].mean(axis=1, keepdims=True)  # (N, k, 3)
    cov = np.einsum("nki,nkj->nij", nb, nb)
    _, vecs = np.linalg.eigh(cov)
    normals = vecs[:, :, 0]
    centre = points.mean(axis=0) if interior is None else as_vectors(interior, "interior", dims=(3,), ndim=1)
    flip = np.sum(normals * (points - centre), axis=1) < 0
    normals[flip] *= -1
    return normals


def antipodal_pairs(points, outward_normals, mu: float, width=(0.0, 0.075), count: int = 500, seed: int = 0):
    """Antipodal parallel-jaw contact pairs from a point cloud with outward normals.

    A pair ``(i, j)`` squeezed by the jaws is antipodal when the line from ``p_i`` to ``p_j`` lies
    strictly inside both friction cones: with inward normals ``n = -outward`` and ``u`` the unit
    vector from ``p_i`` to ``p_j``, ``n_i . u > cos(atan mu)`` and ``n_j . (-u) > cos(atan mu)``.
    Samples ``count`` first contacts at random and tests every partner within the opening range.

    Returns index pairs (K, 2), each unordered pair once.
    """
    from scipy.spatial import cKDTree

    from .validation import as_unit_vectors

    points = as_vectors(points, "points", dims=(3,), ndim=2)
    n_in = -as_unit_vectors(outward_normals, "outward_normals", dims=(3,), ndim=2)
    if len(n_in) != len(points):
        raise ValueError(f"points and outward_normals must have the same length ({len(points)} and {len(n_in)})")
    mu = as_nonnegative(mu, "mu")
    lo, hi = _opening(width)
    count = as_count(count, "count", minimum=1)
    limit = 1.0 / np.sqrt(1.0 + mu**2)
    rng = np.random.default_rng(as_count(seed, "seed"))
    tree = cKDTree(points)
    found = set()
    for i in rng.choice(len(points), size=min(int(count), len(points)), replace=False):
        js = np.array(tree.query_ball_point(points[i], hi), dtype=int)
        if js.size == 0:
            continue
        d = points[js] - points[i]
        dist = np.linalg.norm(d, axis=1)
        keep = dist >= max(lo, 1e-9)
        js, d, dist = js[keep], d[keep], dist[keep]
        u = d / dist[:, None]
        ok = (u @ n_in[i] > limit) & (np.sum(n_in[js] * -u, axis=1) > limit)
        for j in js[ok]:
            found.add((min(i, j), max(i, j)))
    return np.array(sorted(found), dtype=int).reshape(-1, 2)


def accessible(contacts, approach, cloud, finger_radius: float = 0.006, finger_length: float = 0.04,
               workspace=None, exclude: float = 0.004, clearance: float = 0.001) -> bool:
    """Can a parallel-jaw gripper reach these two contacts along ``approach`` without hitting the cloud?

    Each finger is a cylinder of radius ``finger_radius`` whose axis runs through the point just
    outside its contact (``finger_radius + clearance`` beyond it, away from the other contact),
    swept back against the approach direction for ``finger_length``; any cloud point inside a swept
    cylinder (beyond ``exclude`` behind the contact) blocks the grasp. With ``workspace = (lo, hi)``
    (two 3-vectors) both contacts must also lie inside that box.
    """
    from .validation import as_unit_vectors

    contacts = as_shape(contacts, "contacts", (2, 3))
    if np.allclose(contacts[0], contacts[1], rtol=0, atol=1e-12):
        raise ValueError("contacts must be two distinct points")
    z = as_unit_vectors(approach, "approach", dims=(3,), ndim=1)
    cloud = as_vectors(cloud, "cloud", dims=(3,), ndim=2)
    finger_radius, finger_length = as_positive(finger_radius, "finger_radius"), as_positive(finger_length, "finger_length")
    exclude, clearance = as_nonnegative(exclude, "exclude"), as_nonnegative(clearance, "clearance")
    if workspace is not None:
        lo, hi = as_shape(workspace, "workspace", (2, 3))
        if np.any(contacts < lo) or np.any(contacts > hi):
            return False
    for c, other in ((contacts[0], contacts[1]), (contacts[1], contacts[0])):
        out = (c - other) / np.linalg.norm(c - other)
        rel = cloud - (c + (finger_radius + clearance) * out)
        along = -(rel @ z)  # distance back along the approach (toward the gripper)
        radial = np.linalg.norm(rel + along[:, None] * z, axis=1)
        blocked = (along > exclude) & (along < finger_length) & (radial < finger_radius)
        if blocked.any():
            return False
    return True


def transform_points(X, points) -> np.ndarray:
    """Points (N, 3) or (3,) moved by the 4x4 pose ``X``: ``R p + t``.

    Examples
    --------
    >>> transform_points(np.eye(4), [1.0, 2.0, 3.0])
    array([1., 2., 3.])
    """
    X = _rigid(X, "X")
    p = as_vectors(points, "points", dims=(3,))
    if p.ndim > 2:
        raise ValueError(f"points must have shape (N, 3) or (3,), got {p.shape}")
    return p @ X[:3, :3].T + X[:3, 3]


def _rigid(X, name) -> np.ndarray:
    """A 4x4 rigid transform (rotation to 1e-9, determinant +1)."""
    X = as_shape(X, name, (4, 4))
    if not np.allclose(X[:3, :3].T @ X[:3, :3], np.eye(3), atol=1e-9) or np.linalg.det(X[:3, :3]) < 0:
        raise ValueError(f"{name} must be a 4x4 rigid transform (rotation and translation), got {np.round(X, 4).tolist()}")
    return X


def accessible_at_pose(contacts, approach, cloud, X_WO, obstacles=None, **kwargs) -> bool:
    """:func:`accessible` for a grasp fixed on the object, with the object moved to the pose ``X_WO``.

    ``contacts`` (2, 3), ``approach`` (3,) and the object's ``cloud`` (N, 3) are in the object frame;
    ``X_WO`` (4x4) places the object in the world, where ``obstacles`` (K, 3, world frame: a
    table, neighbours) also stand; ``kwargs`` go to :func:`accessible` (a ``workspace`` is in the
    world frame). The grasp is rigid on the object, so its approach turns with it. A pick-and-place
    plan needs the grasp to pass at the current pose *and* at the target pose (lesson 08: the
    textbook chapter's ``plan_grasp_sequence`` takes a target but never reads it).
    """
    contacts = as_vectors(contacts, "contacts", dims=(3,), ndim=2)
    approach = as_vectors(approach, "approach", dims=(3,), ndim=1)
    cloud = as_vectors(cloud, "cloud", dims=(3,), ndim=2)
    X_WO = _rigid(X_WO, "X_WO")
    scene = transform_points(X_WO, cloud)
    if obstacles is not None:
        scene = np.vstack([scene, as_vectors(obstacles, "obstacles", dims=(3,), ndim=2)])
    return accessible(transform_points(X_WO, contacts), X_WO[:3, :3] @ approach, scene, **kwargs)
