"""The lab report's analysis: its grasp QP as written and corrected, and its 50 real lifts scored by every metric.

Taught in lesson ``06_grasp_quality_metrics`` (sections on the report's QP and on the real trials) and used by
lesson ``07_grasp_planning_on_meshes``. The metrics come from :mod:`gradelib.metrics`, the statistics from
:mod:`gradelib.stats`; the lab's grasps and meshes from :func:`gradelib.shipped_data.lab_grasps` and
:func:`gradelib.planning.lab_mesh`. Conventions as in :mod:`gradelib.geometry`.
"""

from __future__ import annotations

import numpy as np

from . import stats
from .metrics import (LOWER_IS_BETTER, METRICS, PAD_GAMMA, _held_contacts, _object_com, _pair_frame, ferrari_canny, gravity_resistance,
                      soft_finger_basis, two_finger_metrics)
from .validation import ArgumentTypeError, as_choice, as_bool, as_float_array, as_nonnegative, as_positive, as_real_scalar, as_shape


__all__ = ["lab_report_qp", "REPORT_A0", "REPORT_A0_ROW5_PRINTED", "lab_trial_rows", "separation_table", "gamma_sensitivity"]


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

    normals, points, mus, mass, com = _held_contacts(normals, points, friction_coeffs, mass, com, "the report's QP")
    q_sign = as_real_scalar(q_sign, "q_sign")
    if q_sign not in (-1.0, 1.0):
        raise ValueError(f"q_sign must be -1 (as written) or +1 (corrected), got {q_sign!r}")
    gamma = None if gamma is None else as_nonnegative(gamma, "gamma")
    per_contact = as_bool(per_contact, "per_contact")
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
            cons += [xi[6] <= gamma * xi[2]]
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



def lab_trial_rows(grasps: dict, meshes: dict, mu: float = 0.5, gamma: float = PAD_GAMMA, mass: float = 0.25,
                   sigma_position: float = 0.002, sigma_mu: float = 0.2, samples: int = 2000, torsion: str = "elliptic") -> list:
    """:func:`two_finger_metrics` of every recorded grasp, beside its real lift outcomes.

    Parameters
    ----------
    grasps : dict name -> the dict of :func:`gradelib.shipped_data.lab_grasps` (contacts, outward
        normals, ``results`` (K, R) 1 = lifted).
    meshes : dict name -> trimesh of the same object (:func:`gradelib.planning.lab_mesh`); the
        centre of mass is the mesh's (the vertex mean when the scan is not watertight).
    mu, gamma, mass : friction, torsional length (m, default :data:`PAD_GAMMA`) and mass (kg).
    sigma_position, sigma_mu, samples : robust force closure's noise and Monte Carlo size (seed =
        the grasp's index).
    torsion : the soft-finger model of :func:`two_finger_metrics`, default ``"elliptic"`` (lesson 06
        argues the box ``"decoupled"`` too generous; ``"decoupled"`` gives the earlier table).

    Returns
    -------
    list of dict, one per grasp: the metrics, ``object``, ``grasp``, ``trials`` (R,) int and
    ``successes``. Taught in lesson 06; ``benchmarks/real_trials.py`` writes the same table.
    """
    _check_lab_grasps(grasps, meshes)
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
    rows = []
    for name, z in grasps.items():
        mesh = meshes[name]
        com = _object_com(mesh)
        results = np.asarray(z["results"]).astype(int)
        for g in range(len(results)):
            m = two_finger_metrics(z["grasp_vertices"][g], z["normals"][g], mu, gamma, mass, com, mesh=mesh,
                                   sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples, seed=g, torsion=torsion)
            m.update(object=name, grasp=g, trials=results[g].tolist(), successes=int(results[g].sum()))
            rows.append(m)
    return rows


def _check_lab_grasps(grasps, meshes, nonempty: bool = False) -> None:
    """Check the dicts of :func:`lab_trial_rows` and :func:`gamma_sensitivity`, naming the caller's argument."""
    for arg, value in (("grasps", grasps), ("meshes", meshes)):
        if not isinstance(value, dict):
            raise ArgumentTypeError(f"{arg} must be a dict keyed by object name, got {type(value).__name__}")
    for name, z in grasps.items():
        if not isinstance(z, dict):
            raise ArgumentTypeError(f"grasps[{name!r}] must be the dict of shipped_data.lab_grasps, got {type(z).__name__}")
        if name not in meshes:
            raise ValueError(f"meshes has no mesh for object {name!r}")
        missing = [k for k in ("grasp_vertices", "normals", "results") if k not in z]
        if missing:
            raise ValueError(f"grasps[{name!r}] has no {', '.join(missing)} (expected the dict of shipped_data.lab_grasps)")
        mesh = meshes[name]
        if not all(hasattr(mesh, a) for a in ("nearest", "face_normals", "is_watertight", "vertices")):
            raise ArgumentTypeError(f"meshes[{name!r}] must be a trimesh.Trimesh, got {type(mesh).__name__}")
        results = stats._common._labels(z["results"], None, f"grasps[{name!r}]['results']")
        if results.ndim != 2 or results.shape[1] == 0:
            raise ValueError(f"grasps[{name!r}]['results'] must have shape (K, R) with R >= 1 lifts, got {results.shape}")
        for key in ("grasp_vertices", "normals"):
            as_shape(z[key], f"grasps[{name!r}][{key!r}]", (results.shape[0], 2, 3))
    if nonempty and not any(len(z["results"]) for z in grasps.values()):
        raise ValueError("grasps must hold at least one recorded grasp, got none")


def _ranking_score(values, name: str) -> np.ndarray:
    v = np.asarray(values, float)
    sign = -1.0 if name in LOWER_IS_BETTER else 1.0
    return sign * np.where(np.isinf(v), np.sign(v) * 1e6, v)


def separation_table(rows, names=METRICS, resamples: int = 2000, permutations: int = 5000, seed: int = 0) -> dict:
    """:func:`gradelib.stats.grasp_separation` of every metric in ``names`` over the rows of :func:`lab_trial_rows`.

    Metrics in :data:`LOWER_IS_BETTER` are negated (``inf``, an impossible hold, ranks last).
    ``names`` is a list or tuple of keys present in every row (a bare string is refused: pass
    ``(name,)``). Returns ``{name: grasp_separation(...)}``. Taught in lesson 06.
    """
    if isinstance(names, (str, bytes)) or not isinstance(names, (list, tuple)):
        raise ArgumentTypeError(f"names must be a list or tuple of metric names (one name: (name,)), got {type(names).__name__}")
    if not names or not all(isinstance(n, str) for n in names):
        raise ValueError(f"names must be a non-empty list of metric names (strings), got {list(names)}")
    if not isinstance(rows, (list, tuple)) or not rows or any(not isinstance(r, dict) or "trials" not in r for r in rows):
        raise ValueError("rows must be the non-empty list of lab_trial_rows, each a dict with 'trials'")
    unknown = [n for n in names if any(n not in r for r in rows)]
    if unknown:
        raise ValueError(f"names {unknown} are not metrics of every row (rows have {sorted(set(rows[0]) - {'trials'})})")
    try:
        outcomes = np.array([r["trials"] for r in rows], int)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"rows' 'trials' must be lists of 0/1 lifts of one length R ({exc})") from None
    scores = {}
    for n in names:
        try:
            scores[n] = _ranking_score([r[n] for r in rows], n)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"rows' {n!r} must be one number per row ({exc})") from None
        if scores[n].shape != (len(rows),) or np.isnan(scores[n]).any():
            raise ValueError(f"rows' {n!r} must be one number per row (inf allowed, no NaN)")
    return {n: stats.grasp_separation(scores[n], outcomes, resamples, permutations, seed) for n in names}


def gamma_sensitivity(grasps: dict, meshes: dict, gammas, mu: float = 0.5, mass: float = 0.25,
                      resamples: int = 2000, permutations: int = 2000, seed: int = 0, torsion: str = "elliptic") -> dict:
    """How the gamma-dependent metrics of the real grasps and their separation move with ``gamma``.

    For each ``gamma`` (m): Ferrari-Canny L1 and gravity resistance (soft fingers, as in
    :func:`two_finger_metrics`) of every grasp, and their :func:`gradelib.stats.grasp_separation`. Force closure,
    robust force closure (two soft contacts: any ``gamma > 0``), the singular value and the lever arm
    do not depend on ``gamma``. ``torsion`` as in :func:`lab_trial_rows` (default ``"elliptic"``).
    Returns ``{gamma: {"ferrari_canny_L1": {..., "values"}, "gravity_resistance_N": ...}}``.
    Taught in lesson 06.
    """
    gammas = [float(g) for g in np.atleast_1d(as_float_array(gammas, "gammas", allow_empty=False))]
    if any(g <= 0 for g in gammas):
        raise ValueError(f"gammas must be positive lengths (m), got {gammas}")
    _check_lab_grasps(grasps, meshes, nonempty=True)
    mu, mass = as_nonnegative(mu, "mu"), as_positive(mass, "mass")
    torsion = as_choice(torsion, "torsion", ("decoupled", "elliptic"))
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
        values = {"ferrari_canny_L1": [ferrari_canny(n, p, mu, "L1", 8, r, gamma=gamma, torsion=torsion) for n, p, r in pairs],
                  "gravity_resistance_N": [gravity_resistance(n, p, mu, mass, [0, 0, 0], gamma=gamma, soft=True, torsion=torsion)
                                           for n, p, _ in pairs]}
        out[gamma] = {k: {**stats.grasp_separation(_ranking_score(v, k), outcomes, resamples, permutations, seed), "values": v}
                      for k, v in values.items()}
    return out
