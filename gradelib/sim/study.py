"""Studies of simulated trials: candidate grasps, a grasp study over objects, reruns of recorded rows, the lab's grasps
simulated, and the metrics scored against simulated lifts (statistics from :mod:`gradelib.stats`).

Taught in lesson ``11_simulated_grasp_trials``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .. import stats
from ..metrics import LOWER_IS_BETTER, METRICS as ALL_METRICS
from ..validation import ArgumentTypeError, as_bool, as_choice, as_count, as_positive, as_shape
from .scene import Gripper, Settings, SimObject, TUNED, _check_scene_args, approach_frame, sim_object
from .engine import APPROACH_SPEED, COLLISION, COLLISION_OPTIONS, METHODS, STUDY_NOISE, TrialNoise, TrialSettings, _check_noise, _run_jobs, pose_collides
from .trial import _seed, run_trials


# ----------------------------------------------------------------------------- studies
METRICS = ("force_closure", "ferrari_canny_L1", "robust_force_closure", "gravity_resistance_N", "lever_arm_m")
"""The five of :data:`gradelib.metrics.METRICS` that lesson 11 scores against simulated lifts, in its table's order
(a selection, not a second list of names; the minimum singular value is scored in lessons 06 and 07)."""
assert set(METRICS) <= set(ALL_METRICS), "sim.METRICS must be names of gradelib.metrics.METRICS"


def candidate_grasps(obj, count: int = 20, seed: int = 0, width=(0.005, 0.075), approach=(0.0, 0.0, -1.0),
                     gripper: Gripper = Gripper(), settings: Settings = TUNED) -> dict:
    """Up to ``count`` collision-free top-down parallel-jaw candidates on a standing object.

    Candidates come from :func:`gradelib.planning.sample_mesh_grasps` (contacts at least 1 cm above
    the table); each gets the :func:`approach_frame` from ``approach``, and poses whose open
    gripper would overlap the object or table are dropped (a planner would not try them).
    Returns ``{"contacts" (K, 2, 3), "normals" (K, 2, 3) outward, "poses" (K, 4, 4), "sampled": n}``.
    """
    from ..planning import sample_mesh_grasps

    count, seed = as_count(count, "count", 1, 10_000), as_count(seed, "seed")
    width = as_shape(width, "width", (2,))
    if not 0 <= width[0] < width[1]:
        raise ValueError(f"width must be (smallest, largest) jaw widths with 0 <= smallest < largest (m), got {width.tolist()}")
    approach = as_shape(approach, "approach", (3,))
    if not np.linalg.norm(approach) > 0:
        raise ValueError("approach must be a nonzero 3-vector")
    _check_scene_args(gripper, settings, 0.5)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    mesh = obj.mesh
    C, N = sample_mesh_grasps(mesh, count=20 * int(count), width=width, table_z=float(mesh.bounds[0][2]),
                              clearance=0.01, seed=seed)
    keep_c, keep_n, poses = [], [], []
    for c, n in zip(C, N):
        y = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
        if abs(y @ np.asarray(approach, float)) > 0.95:  # jaw axis along the approach: not a top-down grasp
            continue
        X = approach_frame(c[0], c[1], approach)
        if pose_collides(obj, X, gripper, settings):
            continue
        keep_c.append(c), keep_n.append(n), poses.append(X)
        if len(poses) == count:
            break
    return {"contacts": np.array(keep_c).reshape(-1, 2, 3), "normals": np.array(keep_n).reshape(-1, 2, 3),
            "poses": np.array(poses).reshape(-1, 4, 4), "sampled": len(C)}


def grasp_study(objects, count: int = 20, repeats: int = 5, noise: TrialNoise = STUDY_NOISE,
                friction: float = 0.5, grip_force: float = 10.0, mass: float = 0.25, seed: int = 0,
                gripper: Gripper = Gripper(), settings: Settings = TUNED, decompose: bool = True,
                metrics: bool = True, samples: int = 500, method: str = "fast") -> list:
    """Candidates on each object, noisy repeated trials, and every course metric per grasp.

    Each object gets its own seed, derived from ``seed`` and its position in ``objects``, for its
    candidates, its trials and its Monte Carlo metric. Returns one dict per grasp: ``object``,
    ``grasp``, ``seed`` (the object's), ``contacts``, ``normals`` (outward), ``pose``,
    ``successes`` (of ``repeats``), ``outcomes`` (bool list), ``reasons``, ``collisions`` (how many of
    the trials are :data:`COLLISION`: the noisy open gripper overlaps object or table, so nothing was
    lifted or tried; they count among the failures of ``outcomes``), and (with ``metrics``)
    the values of :func:`gradelib.metrics.two_finger_metrics` with the trials' friction, the
    fingers' torsional friction length (:meth:`Gripper.gamma`, the same value MuJoCo's contacts
    use; :data:`gradelib.metrics.PAD_GAMMA` at friction 0.5 with the default patch), the mass and the noise sizes (robust force closure moves
    each contact by ``noise.position`` on the mesh and draws friction per contact; the trials move
    the whole gripper and also turn it). ``method`` (:data:`METHODS`) steps the trials; the default
    ``"fast"`` gives the reference's outcomes (the rows hold only successes and outcome kinds).
    Taught in lesson 11.
    """
    from ..metrics import two_finger_metrics

    from concurrent.futures import ThreadPoolExecutor

    objects = _check_objects(objects)
    count, repeats, seed = as_count(count, "count", 1, 10_000), as_count(repeats, "repeats", 1, 1000), as_count(seed, "seed")
    samples = as_count(samples, "samples", 1, 1_000_000)
    decompose, metrics = as_bool(decompose, "decompose"), as_bool(metrics, "metrics")
    method = as_choice(method, "method", METHODS)
    if not isinstance(noise, TrialNoise):
        raise ArgumentTypeError(f"noise must be a TrialNoise (the metrics use its sizes), got {type(noise).__name__}")
    trial = TrialSettings(friction=friction, grip_force=grip_force, gripper=gripper, settings=settings)  # once, for every trial
    friction, mass = trial.friction, as_positive(mass, "mass")
    gamma = gripper.gamma(friction)  # the fingers' own torsional length: metrics.PAD_GAMMA at friction 0.5
    rows = []
    with ThreadPoolExecutor(1) as background:  # the trials step natively (no GIL) while the metrics are computed here
        for i, name in enumerate(objects):
            s = _seed(seed, i)
            obj = sim_object(name, mass=mass, decompose=decompose)
            cand = candidate_grasps(obj, count, seed=s % 2**31, gripper=gripper, settings=settings)
            running = background.submit(run_trials, obj, cand["poses"], repeats=repeats, noise=noise, seed=s, trial=trial,
                                        method=method)
            scores = [two_finger_metrics(cand["contacts"][k], cand["normals"][k], friction, gamma, obj.mass, obj.com,
                                         mesh=obj.mesh, sigma_position=noise.position, sigma_mu=noise.friction,
                                         samples=samples, seed=_seed(s, k)) if metrics else {}
                      for k in range(len(cand["poses"]))]
            for k, row in enumerate(running.result()):
                r = {"object": obj.name, "grasp": k, "seed": s, "contacts": cand["contacts"][k], "normals": cand["normals"][k],
                     "pose": cand["poses"][k], "successes": sum(t.success for t in row),
                     "outcomes": [t.success for t in row], "reasons": [t.reason for t in row],
                     "collisions": sum(t.reason == COLLISION for t in row)}
                r.update(scores[k])
                rows.append(r)
    return rows


def _check_objects(objects, name="objects") -> list:
    """A non-empty list of course-object names or meshes (a lone string is refused: it is not a list)."""
    if isinstance(objects, (str, bytes)) or not hasattr(objects, "__iter__"):
        raise ArgumentTypeError(f"{name} must be a list of course object names or meshes, got {type(objects).__name__}")
    import trimesh

    objects = list(objects)
    if not objects:
        raise ValueError(f"{name} must not be empty")
    for o in objects:
        if not isinstance(o, (str, trimesh.Trimesh)):
            raise ArgumentTypeError(f"{name} must hold course object names or trimesh meshes, got {type(o).__name__}")
    return objects


def _check_rows(rows, keys, name="rows") -> list:
    """``rows`` as a non-empty list of dicts that have ``keys`` (the rows of :func:`grasp_study`)."""
    if isinstance(rows, (str, bytes, dict)) or not hasattr(rows, "__iter__"):
        raise ArgumentTypeError(f"{name} must be a list of dicts (grasp_study's rows), got {type(rows).__name__}")
    rows = list(rows)
    if not rows:
        raise ValueError(f"{name} must not be empty")
    for r in rows:
        if not isinstance(r, dict) or not set(keys) <= set(r):
            missing = sorted(set(keys) - set(r)) if isinstance(r, dict) else keys
            raise ValueError(f"{name} must be dicts with keys {sorted(keys)} (grasp_study's rows); missing {missing}")
    return rows


def rerun(rows, repeats: int = 5, noise: TrialNoise = STUDY_NOISE, friction: float = 0.5,
          grip_force: float = 10.0, mass: float = 0.25, decompose: bool = True,
          gripper: Gripper = Gripper(), settings: Settings = TUNED, approach: float = 0.0,
          approach_speed: float = APPROACH_SPEED, reasons: bool = False, workers=None, method: str = "fast"):
    """Success counts (K,) of the poses of :func:`grasp_study` rows under another model variant.

    The same grasps, seeds (stored in the rows) and noise as the study, but another gripper
    (pads), collision model (``decompose=False``: the convex hull), solver settings or an
    approach (``approach`` m at ``approach_speed`` m/s, :func:`run_trial`): the reality-gap
    experiments of lesson 11. ``reasons=True`` returns ``(counts, reasons)``, ``reasons`` a list
    of K lists of the trials' :attr:`Trial.reason`, in the order of the rows' own ``reasons``.
    ``method`` (:data:`METHODS`, default ``"fast"``) and ``workers`` as in :func:`run_trials`.
    """
    rows = _check_rows(rows, ("object", "grasp", "seed", "pose"))
    method = as_choice(method, "method", METHODS)
    repeats = as_count(repeats, "repeats", 1, 1000)
    mass, decompose, reasons = as_positive(mass, "mass"), as_bool(decompose, "decompose"), as_bool(reasons, "reasons")
    _check_noise(noise)
    trial = TrialSettings(friction=friction, grip_force=grip_force, gripper=gripper, settings=settings, approach=approach,
                          approach_speed=approach_speed)  # once, for every trial
    out = np.zeros(len(rows), int)
    why = [None] * len(rows)
    for name in dict.fromkeys(r["object"] for r in rows):
        obj = sim_object(name, mass=mass, decompose=decompose)
        idx = [i for i, r in enumerate(rows) if r["object"] == name]
        # run_trials seeds trial (k, r) from (seed, k, r): keep each grasp's own k
        jobs = [(rows[i]["pose"], trial, noise, _seed(rows[i]["seed"], rows[i]["grasp"], r)) for i in idx for r in range(repeats)]
        trials = _run_jobs(obj, jobs, workers, method)
        for j, i in enumerate(idx):
            mine = trials[j * repeats:(j + 1) * repeats]
            out[i] = sum(t.success for t in mine)
            why[i] = [t.reason for t in mine]
    return (out, why) if reasons else out


def _recorded_trials(path) -> dict:
    """``tip_poses`` (K, 4, 4) and ``results`` (K, R) of a recorded-trials ``.npz``; errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"recorded trials not found: {path}")
    try:
        with np.load(path) as z:
            data = {k: np.array(z[k]) for k in ("tip_poses", "results") if k in z.files}
    except Exception as exc:
        raise ValueError(f"{path} is not a readable .npz ({type(exc).__name__}: {exc})") from None
    if set(data) != {"tip_poses", "results"}:
        raise ValueError(f"{path} must hold arrays 'tip_poses' (K, 4, 4) and 'results' (K, R)")
    K = len(data["tip_poses"])
    if data["tip_poses"].shape != (K, 4, 4) or data["results"].ndim != 2 or len(data["results"]) != K:
        raise ValueError(f"{path}: tip_poses must be (K, 4, 4) and results (K, R), got {data['tip_poses'].shape} and {data['results'].shape}")
    return data


def lab_trials(folder=None, repeats: int = 5, noise: TrialNoise = STUDY_NOISE, friction: float = 0.5,
               grip_force: float = 10.0, mass: float = 0.25, seed: int = 0, objects=("pawn", "nozzle"),
               gripper: Gripper = Gripper(), approach: float = 0.0, approach_speed: float = APPROACH_SPEED,
               method: str = "fast") -> list:
    """Simulate the lab report's recorded grasps and set them beside its real lift outcomes.

    By default the shipped lab data (:func:`gradelib.planning.lab_mesh`, :func:`gradelib.shipped_data.lab_grasps`;
    convex parts committed in ``data/convex_parts.npz``). ``folder``, when given, holds ``<name>.ply``
    or ``<name>.obj`` (mesh, metres) and ``<name>_grasps.npz`` (``tip_poses`` (K, 4, 4) in the mesh frame,
    ``results`` (K, R) real lifts, 1 = success). Lab values: friction 0.5 and mass 0.25 kg; the grip
    force is not recorded (10 N assumed). The meshes are scans with holes: the hull's inertia.
    ``approach`` (m) and ``approach_speed`` (m/s): the lab's straight approach from its pre-grasp
    waypoint (:func:`run_trial`; default none, the open gripper placed at the recorded pose).
    Returns one dict per grasp: ``object``, ``grasp``, ``real`` (successes), ``real_trials``, ``sim`` (successes of
    ``repeats``), ``reasons``, ``collisions`` (trials whose open gripper overlaps the scan at the recorded pose,
    :data:`COLLISION`: a mismatch of geometry, counted as not lifted in ``sim``; lesson 11 compares the
    grasps without any apart), and per trial the approach's ``push`` (m) and ``turn`` (rad) (:class:`Trial`; 0 without one).
    ``method``: :data:`METHODS` (the default ``"fast"`` computes the reference's outcomes, pushes and turns).
    """
    from ..shipped_data import lab_grasps
    from ..planning import lab_mesh, load_mesh

    repeats, seed, mass = as_count(repeats, "repeats", 1, 1000), as_count(seed, "seed"), as_positive(mass, "mass")
    _check_noise(noise)
    trial = TrialSettings(friction=friction, grip_force=grip_force, gripper=gripper, approach=approach,
                          approach_speed=approach_speed)  # once, for every trial
    method = as_choice(method, "method", METHODS)
    objects = _check_objects(objects)
    if not all(isinstance(o, str) for o in objects):
        raise ArgumentTypeError("objects must be names (strings) of lab objects")
    from ..shipped_data import LAB_OBJECTS

    if folder is None and not set(objects) <= set(LAB_OBJECTS):
        raise ValueError(f"objects must be lab objects {tuple(LAB_OBJECTS)} (or give folder), got {tuple(objects)}")
    if folder is not None and not isinstance(folder, (str, os.PathLike)):
        raise ArgumentTypeError(f"folder must be a path or None, got {type(folder).__name__}")
    rows = []
    for name in objects:
        if folder is None:
            mesh, data = lab_mesh(name), lab_grasps(name)
        else:
            folder = Path(folder)
            mesh_path = next((folder / f"{name}{ext}" for ext in (".ply", ".obj") if (folder / f"{name}{ext}").is_file()), None)
            if mesh_path is None:
                raise FileNotFoundError(f"lab mesh not found: {folder / name}.ply (or .obj)")
            mesh, data = load_mesh(mesh_path), _recorded_trials(folder / f"{name}_grasps.npz")
        obj = sim_object(mesh, mass=mass, name=name)
        recorded, results = np.asarray(data["tip_poses"], float), np.asarray(data["results"])
        poses = []
        for X in recorded:
            U, _, Vt = np.linalg.svd(X[:3, :3])  # recorded rotations are orthonormal to ~1e-5 only
            X = X.copy()
            X[:3, :3] = U @ Vt
            poses.append(X)
        trials = run_trials(obj, np.array(poses), repeats=repeats, noise=noise, seed=seed, trial=trial, method=method)
        for k, row in enumerate(trials):
            real = results[k].astype(bool)
            rows.append({"object": name, "grasp": k, "real": int(real.sum()), "real_trials": int(real.size),
                         "sim": sum(t.success for t in row), "reasons": [t.reason for t in row],
                         "collisions": sum(t.reason == COLLISION for t in row),
                         "push": [t.push for t in row], "turn": [t.turn for t in row]})
    return rows


OBJECT_BASELINE = "object_success_rate"
"""Name of the oracle score "the success rate of the grasp's object" (it knows the outcomes)."""


def _scores(rows, name):
    if name == OBJECT_BASELINE:
        rate = {o: np.mean([x for r in rows if r["object"] == o for x in r["outcomes"]]) for o in {r["object"] for r in rows}}
        return np.array([rate[r["object"]] for r in rows])
    v = np.array([r[name] for r in rows], float)
    v = np.where(np.isinf(v), np.sign(v) * 1e9, v)  # infinities rank last (or first when negated)
    return -v if name in LOWER_IS_BETTER else v


def _check_scored(rows, names):
    """Rows with ``object`` and ``outcomes``, and metric ``names`` each present in every row (or the oracle)."""
    rows = _check_rows(rows, ("object", "outcomes"))
    if isinstance(names, (str, bytes)) or not hasattr(names, "__iter__"):
        raise ArgumentTypeError(f"names must be a list of metric names, got {type(names).__name__}")
    names = list(names)
    for n in names:
        if not isinstance(n, str) or (n != OBJECT_BASELINE and not all(n in r for r in rows)):
            raise ValueError(f"names must be metrics every row has ({', '.join(METRICS)}) or {OBJECT_BASELINE!r}, got {n!r}")
    return rows, names


def _without_collisions(rows, collisions):
    """``rows`` as scored: unchanged for ``"fail"``; for ``"exclude"`` each row's :data:`COLLISION` trials
    removed from ``outcomes`` and ``reasons`` (copies; rows left without trials dropped)."""
    collisions = as_choice(collisions, "collisions", COLLISION_OPTIONS)
    if collisions == "fail":
        return rows
    out = []
    for r in rows:
        reasons = r.get("reasons")
        if not isinstance(reasons, (list, tuple)) or len(reasons) != len(r["outcomes"]):
            raise ValueError("collisions='exclude' needs rows with 'reasons', one per outcome (grasp_study's rows)")
        keep = [i for i, x in enumerate(reasons) if x != COLLISION]
        if keep:
            out.append(dict(r, outcomes=[r["outcomes"][i] for i in keep], reasons=[reasons[i] for i in keep],
                            successes=sum(bool(r["outcomes"][i]) for i in keep), collisions=0))
    if not out:
        raise ValueError("rows hold no trial but collisions: nothing to score with collisions='exclude'")
    return out


def metric_aucs(rows, names=METRICS, resamples: int = 1000, seed: int = 0, within_object: bool = False,
                collisions: str = "fail") -> dict:
    """ROC AUC of each metric against the trials of :func:`grasp_study`, bootstrapped over grasps.

    Every trial is one sample with its grasp's metric value (lower-is-better metrics negated,
    infinities ranked last). ``within_object=True`` compares only trials on the same object
    (:func:`gradelib.stats.roc_auc` with strata): pooled over objects, a metric also gets credit
    for ranking easy objects above hard ones, which :data:`OBJECT_BASELINE` (the object's own
    success rate, an oracle) measures. ``collisions``: ``"fail"`` (default) scores a :data:`COLLISION`
    trial as a failed lift, as ``outcomes`` records it; ``"exclude"`` leaves those trials out (the noisy
    open gripper overlapped the object, so no lift was tried; lesson 11 reports both). Returns
    ``{name: {"auc", "ci", "se"}}`` (:func:`gradelib.stats.bootstrap_auc`, resampling grasps).
    """
    rows, names = _check_scored(rows, names)
    rows = _without_collisions(rows, collisions)
    resamples, seed = as_count(resamples, "resamples", 1, 1_000_000), as_count(seed, "seed")
    within_object = as_bool(within_object, "within_object")
    labels = np.concatenate([r["outcomes"] for r in rows]).astype(bool)
    groups = np.concatenate([[i] * len(r["outcomes"]) for i, r in enumerate(rows)])
    strata = np.array([rows[i]["object"] for i in groups]) if within_object else None
    return {name: stats.bootstrap_auc(_scores(rows, name)[groups], labels, groups, resamples=resamples, seed=seed, strata=strata)
            for name in names}


def per_object_aucs(rows, names=METRICS, resamples: int = 1000, seed: int = 0, collisions: str = "fail",
                    permutations: int = 0, reference: str | None = None) -> dict:
    """``{name: {object: {"auc", "ci", "se"}}}``: each metric's ROC AUC over one object's trials.

    The interval is :func:`gradelib.stats.bootstrap_auc`'s, resampling that object's grasps (its
    repeats share one metric value); ``auc`` and ``ci`` are nan where an object has one outcome
    only. With 16-20 grasps per object the intervals are wide: claim a metric ranks an object's
    grasps better than a coin only where ``ci[0] > 0.5``. Two metrics scored on the same grasps
    are compared paired (:func:`gradelib.stats.paired_auc_difference`, one bootstrap of the
    difference), not by whether their intervals overlap (lesson 11). ``collisions`` as in
    :func:`metric_aucs`; an object left with one failing grasp has an AUC that is that grasp's rank.
    ``permutations`` > 0 adds ``"p"``, the two-sided permutation p-value of
    :func:`gradelib.stats.permutation_auc` permuting the object's grasps (exact when they allow it):
    with one failing grasp among G it cannot fall below about 2 / G, whatever its interval says.
    ``reference``, a metric every row has, adds ``"vs_reference"``: AUC(name) - AUC(reference) on the
    object's grasps with its paired bootstrap interval (:func:`gradelib.stats.paired_auc_difference`,
    the same grasps drawn for both): the comparison of two metrics, which overlapping intervals are not.
    """
    rows, names = _check_scored(rows, names)
    rows = _without_collisions(rows, collisions)
    resamples, seed = as_count(resamples, "resamples", 1, 1_000_000), as_count(seed, "seed")
    permutations = as_count(permutations, "permutations", 0, 10_000_000)
    if reference is not None and (not isinstance(reference, str) or reference == OBJECT_BASELINE
                                  or not all(reference in r for r in rows)):
        raise ValueError(f"reference must be None or a metric every row has ({', '.join(METRICS)}), got {reference!r}")
    out = {}
    for name in names:
        out[name] = {}
        for o in dict.fromkeys(r["object"] for r in rows):
            mine = [r for r in rows if r["object"] == o]
            groups = np.repeat(np.arange(len(mine)), [len(r["outcomes"]) for r in mine])
            scores, labels = _scores(mine, name)[groups], np.concatenate([r["outcomes"] for r in mine]).astype(bool)
            out[name][o] = stats.bootstrap_auc(scores, labels, groups, resamples=resamples, seed=seed)
            if permutations:
                out[name][o]["p"] = stats.permutation_auc(scores, labels, groups, permutations=permutations, seed=seed)["p"]
            if reference is not None:
                out[name][o]["vs_reference"] = stats.paired_auc_difference(scores, _scores(mine, reference)[groups], labels, groups,
                                                                     resamples=resamples, seed=seed)
    return out
