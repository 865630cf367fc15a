"""One shard of the grasp dataset: its columns (names, shapes, units), the defaults of a build, and the computation
of one shard's objects (candidates, analytic metrics, simulated lifts) into npz bytes.

Part of :mod:`gradelib.grasp_dataset`; taught in lesson 12.
"""

from __future__ import annotations

import io
import json
import os
import sys
import time
import zipfile

import numpy as np

from ..metrics import METRICS
from ..sim.engine import STUDY_NOISE
from .objects import FORMAT, ObjectSpec, object_seed, sim_object


# ----------------------------------------------------------------------------- columns
COLUMNS = {
    "object_id": "(G,) int64: the grasp's object (ObjectSpec.object_id)",
    "grasp_id": "(G,) int64: the candidate's index on its object (sim.candidate_grasps order)",
    "contacts": "(G, 2, 3) float64: the two contact points, object frame, m",
    "normals": "(G, 2, 3) float64: unit surface normals at the contacts pointing OUT of the object, as "
               "sim.candidate_grasps returns them (negate them for gradelib.closure and gradelib.metrics)",
    "pose": "(G, 4, 4) float64: gripper pose X_OG in the object frame (sim.approach_frame: y the jaw axis, z straight down)",
    "center": "(G, 3) float64: grasp centre, the contacts' midpoint (the pose's origin), m",
    "axis": "(G, 3) float64: unit jaw-closing direction, contacts[:, 0] -> contacts[:, 1] (the pose's y axis)",
    "width": "(G,) float64: distance between the contacts, m",
    **{name: "(G,) float64: gradelib.metrics.two_finger_metrics" for name in METRICS},
    "robust_fc": "(G,) float64: robust force closure probability (the robust_force_closure column)",
    "lift_successes": "(G,) int64: simulated lifts that succeeded, of `repeats`",
    "lift": "(G,) float64: simulated lift rate, lift_successes / repeats",
    "lift_outcomes": "(G, repeats) bool: each simulated trial's success",
    "lift_reasons": "(G, repeats) str: each trial's sim.Trial.reason",
}
"""Column name -> shape, dtype and meaning (G grasps in all)."""

DEFAULTS = {"grasps_per_object": 20, "repeats": 5, "friction": 0.5, "grip_force": 10.0, "noise_position": STUDY_NOISE.position,
            "noise_rotation": STUDY_NOISE.rotation, "noise_friction": STUDY_NOISE.friction, "robust_samples": 500, "approach": 0.0,
            "shard_size": 1}
"""Default build parameters: lesson 11's study (friction 0.5, 10 N, noise 2 mm / 3 degrees / 20%, 500
Monte Carlo samples; no approach phase) and one object per shard."""


def _empty_columns(repeats: int) -> dict:
    c = {"object_id": np.zeros(0, np.int64), "grasp_id": np.zeros(0, np.int64), "contacts": np.zeros((0, 2, 3)),
         "normals": np.zeros((0, 2, 3)), "pose": np.zeros((0, 4, 4)), "center": np.zeros((0, 3)),
         "axis": np.zeros((0, 3)), "width": np.zeros(0)}
    c.update({name: np.zeros(0) for name in METRICS})
    c.update(robust_fc=np.zeros(0), lift_successes=np.zeros(0, np.int64), lift=np.zeros(0),
             lift_outcomes=np.zeros((0, repeats), bool), lift_reasons=np.zeros((0, repeats), "<U24"))
    return c


def _object_columns(spec: ObjectSpec, p: dict):
    """Columns of one object, its convex parts and the CPU seconds of each phase."""
    from .. import sim
    from ..metrics import two_finger_metrics

    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    t = time.process_time()
    obj = sim_object(spec)
    s = object_seed(p["seed"], spec.object_id, 1)
    gripper = sim.Gripper()
    cand = sim.candidate_grasps(obj, p["grasps_per_object"], seed=s % 2**31, gripper=gripper)
    C, N, X = cand["contacts"], cand["normals"], cand["poses"]
    K, R = len(X), p["repeats"]
    cpu["candidates"] = time.process_time() - t
    _kill_point("compute")  # the test hook (KILL_ENV): a shard half computed
    cols = _empty_columns(R)
    if K:
        t = time.process_time()
        noise = sim.TrialNoise(p["noise_position"], p["noise_rotation"], p["noise_friction"])
        gamma = gripper.gamma(p["friction"])  # the fingers' torsional length, as MuJoCo's contacts use
        rows = [two_finger_metrics(C[k], N[k], p["friction"], gamma, obj.mass, obj.com, mesh=obj.mesh,
                                   sigma_position=noise.position, sigma_mu=noise.friction, samples=p["robust_samples"],
                                   seed=object_seed(s, k, 2)) for k in range(K)]
        cpu["metrics"] = time.process_time() - t
        t = time.process_time()
        # one thread per worker: Dask spreads the objects over the cores (the trials are the same). The native
        # stepping, not method="fast": that stores the same columns (success and reason per trial), but on one
        # thread its early stops save about 4% of the steps (benchmarks/results/sim.md) and its stop rule builds a
        # reach table per object; measured 0.95x with the table cached, before the table became 25x cheaper
        trials = sim.run_trials(obj, X, repeats=R, noise=noise, seed=s, workers=1,
                                trial=sim.TrialSettings(friction=p["friction"], grip_force=p["grip_force"], gripper=gripper,
                                                        approach=p["approach"]))  # what the manifest records
        cpu["sims"] = time.process_time() - t
        axis = C[:, 1] - C[:, 0]
        width = np.linalg.norm(axis, axis=1)
        outcomes = np.array([[tr.success for tr in row] for row in trials], bool).reshape(K, R)
        cols.update(object_id=np.full(K, spec.object_id, np.int64), grasp_id=np.arange(K, dtype=np.int64),
                    contacts=C.astype(float), normals=N.astype(float), pose=X.astype(float),
                    center=0.5 * (C[:, 0] + C[:, 1]), axis=axis / width[:, None], width=width,
                    lift_successes=outcomes.sum(axis=1).astype(np.int64), lift=outcomes.mean(axis=1),
                    lift_outcomes=outcomes,
                    lift_reasons=np.array([[tr.reason for tr in row] for row in trials], "<U24").reshape(K, R))
        for name in METRICS:
            cols[name] = np.array([r[name] for r in rows], float)
        cols["robust_fc"] = cols["robust_force_closure"].copy()
    return cols, obj.parts, cpu


def _npz_bytes(arrays: dict) -> bytes:
    """An ``.npz`` archive with fixed zip timestamps: the same arrays give the same bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(value), allow_pickle=False)
    return buf.getvalue()


def _compute_shard(index: int, specs: list, p: dict, fingerprint: str):
    """Worker task: ``(npz bytes, rows, {"cpu": phase seconds, "wall": s})`` of one shard."""
    start = time.perf_counter()
    per_object, arrays = [], {}
    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    for spec in specs:
        cols, parts, seconds = _object_columns(spec, p)
        per_object.append(cols)
        for i, (v, f) in enumerate(parts):
            arrays[f"parts/{spec.object_id}/v{i}"], arrays[f"parts/{spec.object_id}/f{i}"] = v, f
        for k in cpu:
            cpu[k] += seconds[k]
    columns = {name: np.concatenate([c[name] for c in per_object]) for name in COLUMNS}
    meta = {"format": FORMAT, "shard": index, "objects": [s.object_id for s in specs], "fingerprint": fingerprint,
            "rows": int(len(columns["object_id"]))}
    data = _npz_bytes({**columns, **arrays, "meta": np.array(json.dumps(meta, sort_keys=True))})
    return data, meta["rows"], {"cpu": cpu, "wall": time.perf_counter() - start}




KILL_ENV = "GRADELIB_DATASET_KILL_AT"
"""Test hook: ``"point:k"`` makes the process SIGKILL itself the k-th time it reaches ``point``
(``compute``: mid-shard, after an object's candidates; ``shard-write``: half a shard's temporary file
written; ``shard-renamed``: a shard renamed into place, not logged; ``log-append``: half a log line
written; ``logged``: a shard logged, the manifest not updated; ``manifest-write``: half the
manifest's temporary file written; ``log-write``: half of a repaired log's temporary file written).
Unset, it costs one dictionary lookup."""
_KILL_COUNTS: dict = {}


def _kill_point(point: str):
    spec = os.environ.get(KILL_ENV)
    if not spec or spec.partition(":")[0] != point:
        return
    _KILL_COUNTS[point] = _KILL_COUNTS.get(point, 0) + 1
    if _KILL_COUNTS[point] == int(spec.partition(":")[2] or 1):
        import signal

        sys.stdout.flush()
        sys.stderr.flush()
        os.kill(os.getpid(), signal.SIGKILL)
