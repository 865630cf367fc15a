"""Building and loading a grasp dataset: the columns of a shard, the Dask build (one task per shard, resumable,
repaired on rerun), loading shards and their convex parts, the build's costs, and the command line.

Part of :mod:`gradelib.grasp_dataset`; taught in lesson 12.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..validation import ArgumentTypeError, as_bool, as_count, as_nonnegative, as_positive
from .objects import FORMAT, FORMAT_VERSION, LAB_KINDS, LOG, MANIFEST, ObjectSpec, make_objects
from .shard import COLUMNS, DEFAULTS, _compute_shard, _empty_columns, _kill_point
from .store import CorruptShardError, OtherParametersError, OtherSoftwareError, _DamagedFileError, _ForeignShardError, _TEMPORARIES, _adopt, _append_log, _catch_up, _check_shard, _corrupt, _drop_from_log, _read_log, _read_manifest, _repair_log, _save_manifest, _shard_arrays, _shard_name, _shard_problem, _software, _software_changes, _verify_shard, _write_atomic


# ----------------------------------------------------------------------------- build
def _parameters(objects, grasps_per_object, repeats, seed, friction, grip_force, noise_position, noise_rotation,
                noise_friction, robust_samples, approach, shard_size):
    p = {"grasps_per_object": as_count(grasps_per_object, "grasps_per_object", minimum=1, maximum=1000),
         "repeats": as_count(repeats, "repeats", minimum=1, maximum=1000),
         "seed": as_count(seed, "seed"),
         "friction": as_positive(friction, "friction", maximum=10.0),
         "grip_force": as_positive(grip_force, "grip_force", maximum=1000.0),
         "noise_position": as_nonnegative(noise_position, "noise_position", maximum=0.05),
         "noise_rotation": as_nonnegative(noise_rotation, "noise_rotation", maximum=np.pi),
         "noise_friction": as_nonnegative(noise_friction, "noise_friction", maximum=2.0),
         "robust_samples": as_count(robust_samples, "robust_samples", minimum=1, maximum=1_000_000),
         "approach": as_nonnegative(approach, "approach", maximum=0.5),
         "shard_size": as_count(shard_size, "shard_size", minimum=1)}
    if isinstance(objects, bool):
        raise ArgumentTypeError("objects must be a count or a list of ObjectSpec, got bool")
    if isinstance(objects, (int, np.integer)):
        specs = make_objects(as_count(objects, "objects", minimum=1), seed=p["seed"])
    else:
        specs = list(objects) if hasattr(objects, "__iter__") and not isinstance(objects, (str, bytes, dict)) else None
        if not specs or not all(isinstance(s, ObjectSpec) for s in specs):
            raise ArgumentTypeError("objects must be a positive count or a non-empty list of ObjectSpec "
                                    f"(make_objects), got {type(objects).__name__}")
        ids = [s.object_id for s in specs]
        if len(set(ids)) != len(ids):
            raise ValueError("objects must have distinct object_id values")
    return p, specs


def _fingerprint(p: dict, specs: list) -> str:
    text = json.dumps({"parameters": p, "objects": [s.to_dict() for s in specs], "format": FORMAT_VERSION},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


@contextmanager
def _quiet_dask():
    """Dask's loggers at ERROR while a build runs (their INFO/WARNING lines go to stderr otherwise)."""
    loggers = [logging.getLogger(n) for n in ("distributed", "distributed.scheduler", "distributed.worker",
                                              "distributed.nanny", "distributed.core", "distributed.comm", "tornado")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


@contextmanager
def _client(scheduler, workers):
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        yield scheduler
        return
    if scheduler is None:
        from dask.distributed import LocalCluster

        # no dashboard; the scheduler's small HTTP server (health, metrics) on a free local port, so a
        # second cluster on the machine never warns that port 8787 is taken
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR,
                               scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
        return
    client = Client(scheduler, timeout="30s")
    try:
        yield client
    finally:
        client.close()


def _check_scheduler(scheduler):
    if scheduler is None or scheduler == "synchronous":
        return scheduler
    if isinstance(scheduler, str):
        if "://" not in scheduler:
            raise ValueError(f"scheduler must be None (a local cluster), 'synchronous' or an address such as "
                             f"'tcp://host:8786', got {scheduler!r}")
        return scheduler
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        return scheduler
    raise ArgumentTypeError(f"scheduler must be None, 'synchronous', an address string or a dask Client, "
                            f"got {type(scheduler).__name__}")


def build_dataset(out_dir, objects=8, grasps_per_object: int = DEFAULTS["grasps_per_object"],
                  repeats: int = DEFAULTS["repeats"], seed: int = 0, scheduler=None, workers: int = 2,
                  progress: bool = True, friction: float = DEFAULTS["friction"], grip_force: float = DEFAULTS["grip_force"],
                  noise_position: float = DEFAULTS["noise_position"], noise_rotation: float = DEFAULTS["noise_rotation"],
                  noise_friction: float = DEFAULTS["noise_friction"], robust_samples: int = DEFAULTS["robust_samples"],
                  approach: float = DEFAULTS["approach"], shard_size: int = DEFAULTS["shard_size"],
                  allow_other_fingerprint: bool = False) -> dict:
    """Build (or finish, or repair) a grasp dataset in ``out_dir`` (see the module docstring for the layout).

    Parameters
    ----------
    out_dir : path
        Created if missing. A rerun with the same parameters computes only the shards not yet
        written and never rewrites a finished one; other parameters (or objects, or a dataset of
        another format version) raise :class:`OtherParametersError`, a ``ValueError``. A rerun
        repairs what a kill or damage left: a shard that is missing or whose bytes do not match
        its record is dropped from the manifest and the log and computed again, a damaged log is
        rewritten without its damaged lines, a damaged manifest is set aside
        (``manifest.json.damaged``) and rebuilt from the log and the shard files; each repair is
        one line on stderr (and in the summary's ``repaired``).
    objects : int or list of ObjectSpec
        A count (:func:`make_objects` with ``seed``) or the specs themselves (distinct ids).
    grasps_per_object, repeats : int
        Candidates asked of :func:`gradelib.sim.candidate_grasps` per object (fewer when fewer
        clear the gripper checks) and simulated trials per candidate.
    seed : int
        Object ``i`` uses :func:`object_seed` ``(seed, i, 0)`` for its dimensions (a count of
        objects) and ``(seed, i, 1)`` for its candidates, robust Monte Carlo and trials.
    scheduler : None, str or dask.distributed.Client
        None: a ``LocalCluster`` of ``workers`` processes with one thread each (no dashboard),
        closed at the end. ``"tcp://host:8786"``: connect to that cluster's scheduler. A ``Client``:
        use it (not closed). ``"synchronous"``: compute in this process, no Dask (a reference).
    workers : int
        Worker processes of the local cluster (ignored with a scheduler).
    progress : bool
        A tqdm bar of finished shards on stderr (nothing else is printed, but repairs; Dask's logs
        are silenced at ERROR in any case).
    friction, grip_force, noise_position, noise_rotation, noise_friction, robust_samples, approach
        Trial and metric settings (defaults :data:`DEFAULTS`, lesson 11's study): finger friction,
        N per finger, pose noise (m per axis, rad), friction noise (log-normal sigma), Monte Carlo
        samples of robust force closure, approach distance (m, 0: none; :func:`gradelib.sim.run_trial`).
    shard_size : int
        Objects per shard (one Dask task each).
    allow_other_fingerprint : bool
        Resume a dataset recorded under another software fingerprint (the manifest's ``software``:
        the gradelib modules that compute shards, the data files they read, the libraries'
        versions), or one whose manifest predates the fingerprint. Without it that raises
        :class:`OtherSoftwareError` naming what changed. With it the manifest lists each other
        fingerprint in ``other_software`` (its details, what changed, the runs and the shards it
        built) and marks those shards' records with its digest; the flag is needed on every
        resume of a dataset that mixes fingerprints. Dask workers whose software differs from
        this process's are refused in any case.

    Returns
    -------
    dict: ``path``, ``shards`` (planned), ``computed`` and ``kept`` (shard file names of this run),
    ``rows`` (grasps in the dataset), ``run`` (this run's number), ``seconds`` (wall time of the
    computation, cluster start excluded), ``cpu`` (summed worker CPU seconds per phase of the
    shards computed in this run), ``task_seconds`` (their summed wall time inside the workers:
    ``task_seconds / (workers * seconds)`` is how busy the workers were), ``software`` (this
    build's fingerprint digest) and ``repaired`` (the repair lines printed, empty for an intact dataset).
    """
    p, specs = _parameters(objects, grasps_per_object, repeats, seed, friction, grip_force, noise_position,
                           noise_rotation, noise_friction, robust_samples, approach, shard_size)
    workers = as_count(workers, "workers", minimum=1, maximum=1024)
    progress = as_bool(progress, "progress")
    allow_other_fingerprint = as_bool(allow_other_fingerprint, "allow_other_fingerprint")
    scheduler = _check_scheduler(scheduler)
    if isinstance(out_dir, bool) or not isinstance(out_dir, (str, os.PathLike)):
        raise ArgumentTypeError(f"out_dir must be a path, got {type(out_dir).__name__}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    fingerprint = _fingerprint(p, specs)
    software = _software()
    S = p["shard_size"]
    plan = [[s.object_id for s in specs[i:i + S]] for i in range(0, len(specs), S)]
    repaired = []

    def say(line):
        repaired.append(line)
        print(line, file=sys.stderr, flush=True)

    for pattern in _TEMPORARIES:  # half-written temporaries of a killed run
        for stale in out.glob(pattern):
            stale.unlink()
    for line in _repair_log(out):
        say(line)
    damaged = None
    if (out / MANIFEST).is_file():
        try:
            manifest = _read_manifest(out)
        except _DamagedFileError as exc:
            damaged = exc.what
    if (out / MANIFEST).is_file() and damaged is None:
        if manifest["fingerprint"] != fingerprint:
            old = manifest.get("parameters", {})
            diff = sorted(k for k in set(old) | set(p) if old.get(k) != p.get(k))
            if not diff:  # the same parameters: the objects, or the shards' format
                diff = ["format_version"] if manifest.get("format_version") != FORMAT_VERSION else ["objects"]
            raise OtherParametersError(f"out_dir {out} holds a dataset built with other parameters ({', '.join(diff)} "
                                       "differ); use another out_dir, or the same parameters to resume")
    else:
        from .. import __version__
        from ..sim import TrialSettings

        manifest = {"format": FORMAT, "format_version": FORMAT_VERSION, "gradelib_version": __version__,
                    "fingerprint": fingerprint, "software": software, "parameters": p, "columns": COLUMNS,
                    "trial": TrialSettings(friction=p["friction"], grip_force=p["grip_force"], approach=p["approach"]).record(),
                    "objects": [s.to_dict() for s in specs],
                    "shards": [{"file": _shard_name(i), "objects": ids} for i, ids in enumerate(plan)], "done": {},
                    "runs": 0}
        _catch_up(out, manifest)  # a manifest lost or damaged: the log still has every shard written
        if damaged is None and (out / LOG).is_file():  # the log is written after the first manifest: this one was lost
            say(f"{out / MANIFEST} is missing: rebuilt from this build's parameters, the log and the shard files")
        manifest["runs"] = max([int(r["run"]) for r in manifest["done"].values() if isinstance(r.get("run"), int)],
                               default=0)
    other = _check_software(out, manifest, software, allow_other_fingerprint, damaged is not None)
    run = int(manifest.get("runs", 0)) + 1
    previous = next((e["digest"] for e in manifest.get("other_software", []) if run - 1 in e.get("runs", [])),
                    manifest["software"].get("digest"))  # the software of the run that wrote unlogged shards
    manifest["runs"] = run
    if other is not None:
        other["runs"] = sorted(set(other.get("runs", [])) | {run})
    todo, kept, drops = [], [], []
    for i in range(len(plan)):
        name, path = _shard_name(i), out / _shard_name(i)
        if name in manifest["done"]:
            record = manifest["done"][name]
            problem = _shard_problem(path, record)
            if problem is None:  # its bytes are the recorded ones: check the record names a whole shard of this dataset
                try:
                    if _verify_shard(path, i, fingerprint)["rows"] != record["rows"]:
                        problem = f"has other rows than the manifest's {record['rows']}"
                except CorruptShardError as exc:
                    problem = getattr(exc, "reason", None) or "is not a shard of this dataset (its meta names other " \
                                                               "parameters or another shard)"
            if problem:
                drops.append((name, problem))
                todo.append(i)
            else:
                kept.append(name)
        elif path.is_file():
            try:
                record = _adopt(path, i, fingerprint, rebuilt=damaged is not None)
            except _ForeignShardError:
                raise
            except CorruptShardError as exc:  # renamed into place whole, so damaged since: computed again
                drops.append((name, exc.reason + " (an unlogged file)"))
                todo.append(i)
                continue
            if previous != manifest["software"].get("digest"):
                record["software"] = previous
            manifest["done"][name] = record
            _append_log(out, {"shard": name, "fingerprint": fingerprint, "run": run, "adopted": True,
                              "software": previous, **{k: record[k] for k in ("sha256", "rows")}})
            kept.append(name)
        else:
            todo.append(i)
    if drops:
        for name, _ in drops:
            if (out / name).is_file():
                (out / name).unlink()
        _drop_from_log(out, [name for name, _ in drops])
        for name, problem in drops:
            manifest["done"].pop(name, None)
            say(f"{out / name} {problem}: " + ("deleted" if problem.endswith("(an unlogged file)") else
                                               "dropped from the manifest and the log") + ", computed again in this run")
    logged = {e.get("shard") for e in _read_log(out) if e.get("fingerprint") == fingerprint}
    lost = sorted(n for n in manifest["done"] if n not in logged)
    if lost:  # the log lost lines (damaged, deleted): restore them from the manifest
        base = manifest["software"].get("digest")
        lines = [json.dumps({"shard": n, "fingerprint": fingerprint, "software": r.get("software", base), "restored": True,
                             **{k: r[k] for k in ("sha256", "rows", "seconds", "run") if k in r}}, sort_keys=True) + "\n"
                 for n, r in sorted(manifest["done"].items()) if n in lost]
        old = (out / LOG).read_bytes() if (out / LOG).is_file() else b""
        _write_atomic(out / LOG, old + "".join(lines).encode(), point="log-write")
        say(f"{out / LOG}: restored the entries of {len(lost)} shard(s) from the manifest ({', '.join(lost[:3])}"
            f"{' ...' if len(lost) > 3 else ''})")
    if damaged is not None and (out / MANIFEST).is_file():
        os.replace(out / MANIFEST, out / f"{MANIFEST}.damaged")
        say(f"{damaged}: set aside as {MANIFEST}.damaged, rebuilt from this build's parameters, the log and the shard files")
    _save_manifest(out, manifest)
    by_id = {s.object_id: s for s in specs}
    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    computed, task_seconds = [], []

    def finish(i, result):
        data, rows, seconds = result
        name = _shard_name(i)
        _write_atomic(out / name, data, point="shard-write")
        _kill_point("shard-renamed")
        record = {"sha256": hashlib.sha256(data).hexdigest(), "rows": rows, "seconds": seconds, "run": run}
        _append_log(out, {"shard": name, "fingerprint": fingerprint, "software": software["digest"], **record})
        _kill_point("logged")
        if other is not None:
            record["software"] = software["digest"]
        manifest["done"][name] = record
        computed.append(name)
        task_seconds.append(seconds["wall"])
        for k in cpu:
            cpu[k] += seconds["cpu"][k]

    start = time.perf_counter()
    seconds = 0.0
    if todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc="grasp dataset", unit="shard", file=sys.stderr, disable=not progress)
        try:
            if scheduler == "synchronous":
                for i in todo:
                    finish(i, _compute_shard(i, [by_id[j] for j in plan[i]], p, fingerprint))
                    bar.update()
                seconds = time.perf_counter() - start
            else:
                seconds = _run_on_dask(scheduler, workers, todo, plan, by_id, p, fingerprint, finish, bar, out, manifest,
                                       software)
        finally:
            bar.close()
            _save_manifest(out, manifest)
    return {"path": str(out), "shards": len(plan), "computed": sorted(computed), "kept": kept,
            "rows": int(sum(r["rows"] for r in manifest["done"].values())), "run": run, "seconds": seconds, "cpu": cpu,
            "task_seconds": float(sum(task_seconds)), "software": software["digest"], "repaired": repaired}


def _check_software(out: Path, manifest: dict, software: dict, allow: bool, rebuilt: bool):
    """Refuse (:class:`OtherSoftwareError`) to resume a dataset recorded under another software fingerprint
    than ``software``, unless ``allow``; then record the mix and return the ``other_software`` entry of
    ``software`` (None when ``software`` is the dataset's own fingerprint and nothing is mixed)."""
    if "software" not in manifest:  # written before the fingerprint was recorded
        if not allow:
            raise OtherSoftwareError(
                f"out_dir {out} holds a dataset whose {MANIFEST} was written before gradelib recorded a build's software "
                "fingerprint: the software its shards were built with is unknown, so resuming could mix shards of two "
                "versions. Use another out_dir, or pass allow_other_fingerprint=True (--allow-other-fingerprint) to "
                "resume it anyway (the manifest records the mix)", _software_changes({}, software))
        manifest["software"] = {"digest": None, "note": "unknown: this dataset was started before gradelib recorded "
                                                        "a build's software fingerprint"}
    base = manifest["software"]
    entries = manifest.setdefault("other_software", [])
    known = {e["digest"] for e in entries}
    for name, record in manifest["done"].items():  # digests known only from the log (a rebuilt manifest)
        d = record.get("software")
        if "software" in record and d not in known and d != base.get("digest"):
            entries.append({"digest": d, "changes": ["its details were recorded only in a damaged manifest" if rebuilt
                                                     else "its details are not recorded"], "runs": []})
            known.add(d)
    recorded = {base.get("digest")} | known
    if not entries:
        manifest.pop("other_software")
    if recorded == {software["digest"]}:
        return None
    changes = _software_changes(base, software)
    if not allow:
        extra = f" (and {len(recorded) - 2} other fingerprints)" if len(recorded) > 2 else ""
        mixed = " It already mixes fingerprints: see 'other_software' in its manifest." if entries else ""
        raise OtherSoftwareError(
            f"out_dir {out} holds a dataset built under another software fingerprint{extra}: {'; '.join(changes)}. "
            f"Its shards may not be byte-identical to the ones this software computes.{mixed} Use another out_dir, or "
            "pass allow_other_fingerprint=True (--allow-other-fingerprint) to resume it anyway (the manifest records "
            "which shards each fingerprint built)", changes)
    if software["digest"] == base.get("digest"):
        return None  # the dataset's own fingerprint: its shards are the unmarked ones
    entry = next((e for e in entries if e["digest"] == software["digest"]), None)
    if entry is None:
        entry = {**software, "changes": changes, "runs": []}
        manifest.setdefault("other_software", entries).append(entry)
    return entry


def _warm():
    """Import and first-call what a shard needs (MuJoCo, trimesh, the metrics) in a worker process,
    so a build's clock measures the work, not the imports."""
    from .. import metrics, sim

    metrics.two_finger_metrics([[0, -0.01, 0.02], [0, 0.01, 0.02]], [[0, -1, 0], [0, 1, 0]], 0.5, 0.001, 0.1,
                               [0, 0, 0.02], samples=10)
    bar = sim.bar()
    sim.candidate_grasps(bar, 1)
    sim.run_trial(bar, sim.approach_frame([0, -0.015, 0], [0, 0.015, 0]))


def _run_on_dask(scheduler, workers, todo, plan, by_id, p, fingerprint, finish, bar, out, manifest, software) -> float:
    from dask.distributed import as_completed

    with _quiet_dask(), _client(scheduler, workers) as client:
        for address, theirs in sorted(client.run(_software).items()):  # a worker of another environment: refused
            if theirs["digest"] != software["digest"]:
                changes = _software_changes(software, theirs)
                raise OtherSoftwareError(f"Dask worker {address} runs other software than this process "
                                         f"({'; '.join(changes)}): its shards would differ from this build's; give every "
                                         "worker this environment and this checkout", changes)
        client.run(_warm)  # imports on every worker before the clock starts
        start = time.perf_counter()
        # the lab scans (thousands of faces, dozens of parts) are the longest tasks: first, so no worker idles at the end
        futures = {client.submit(_compute_shard, i, [by_id[j] for j in plan[i]], p, fingerprint,
                                 key=f"grasp-shard-{fingerprint[:12]}-{i}", pure=False,
                                 priority=int(any(by_id[j].kind in LAB_KINDS for j in plan[i]))): i for i in todo}
        saved = time.perf_counter()
        try:
            for future in as_completed(list(futures)):
                i = futures[future]
                try:
                    result = future.result()
                except Exception as exc:
                    raise RuntimeError(f"{_shard_name(i)} (objects {plan[i]}) failed on a worker: "
                                       f"{type(exc).__name__}: {exc}") from exc
                finish(i, result)
                bar.update()
                if time.perf_counter() - saved > 30:  # the log has every shard; the manifest catches up
                    _save_manifest(out, manifest)
                    saved = time.perf_counter()
        finally:
            for future in futures:
                future.cancel()
        return time.perf_counter() - start


# ----------------------------------------------------------------------------- load
def _dataset_dir(path) -> Path:
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path must be a dataset directory, got {type(path).__name__}")
    out = Path(path)
    if not (out / MANIFEST).is_file():
        if (out / LOG).is_file():
            raise ValueError(f"path {out} holds a dataset log but no {MANIFEST} (lost): rerun build_dataset with the same "
                             "parameters: it rebuilds the manifest from the log and the shard files")
        raise ValueError(f"path {out} holds no {MANIFEST}: not a grasp dataset (build_dataset writes one)")
    return out


def load_dataset(path, allow_partial: bool = False):
    """Columns and object specs of a dataset: ``(dict name -> array, list[ObjectSpec])``.

    Every shard's sha256 is checked against the manifest first: missing or corrupted shards raise
    :class:`CorruptShardError` naming them all (a rerun of :func:`build_dataset` with the same
    parameters repairs them); a damaged manifest or log raises ``ValueError`` naming the file. The
    columns (:data:`COLUMNS`) are concatenated in shard order (object ids ascending within the
    plan). An unfinished dataset raises ``ValueError`` naming the missing shards, unless
    ``allow_partial`` (then only the finished shards are read).
    """
    out = _dataset_dir(path)
    allow_partial = as_bool(allow_partial, "allow_partial")
    manifest = _read_manifest(out)
    names = [s["file"] for s in manifest["shards"]]
    missing = [n for n in names if n not in manifest["done"]]
    if missing and not allow_partial:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise ValueError(f"dataset {out} is unfinished: {len(missing)} of {len(names)} shards not written ({shown}); "
                         "rerun build_dataset with the same parameters to finish it, or pass allow_partial=True")
    damaged = [(n, _shard_problem(out / n, manifest["done"][n])) for n in names if n in manifest["done"]]
    damaged = [(n, problem) for n, problem in damaged if problem]
    if len(damaged) == 1:
        raise _corrupt(out / damaged[0][0], damaged[0][1])
    if damaged:
        shown = "; ".join(f"{n} {problem}" for n, problem in damaged[:5]) + (" ..." if len(damaged) > 5 else "")
        raise CorruptShardError(f"dataset {out} has {len(damaged)} damaged shards ({shown}); rerun build_dataset with "
                                "the same parameters: it drops them and computes them again")
    parts = {name: [] for name in COLUMNS}
    for name in names:
        if name not in manifest["done"]:
            continue
        record = manifest["done"][name]
        z = _shard_arrays(out / name, COLUMNS)
        for col in COLUMNS:
            parts[col].append(z[col])
        if len(z["object_id"]) != record["rows"]:
            raise _corrupt(out / name, f"has {len(z['object_id'])} rows, the manifest {record['rows']}")
    empty = _empty_columns(manifest["parameters"]["repeats"])  # a positive count (_check_manifest)
    columns = {c: (np.concatenate(v) if v else empty[c]) for c, v in parts.items()}
    try:
        specs = [ObjectSpec.from_dict(d) for d in manifest["objects"]]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{out / MANIFEST} is a damaged dataset manifest: an object spec is invalid ({exc})") from None
    return columns, specs


def load_parts(path, object_id: int) -> list:
    """The convex parts ``[(V, F), ...]`` (object frame) the dataset simulated object ``object_id`` with."""
    out = _dataset_dir(path)
    manifest = _read_manifest(out)
    object_id = as_count(object_id, "object_id")
    shard = next((s["file"] for s in manifest["shards"] if object_id in s["objects"]), None)
    if shard is None:
        raise ValueError(f"object_id {object_id} is not in dataset {out}")
    if shard not in manifest["done"]:
        raise ValueError(f"object_id {object_id}'s shard {shard} in {out} is not written yet")
    _check_shard(out / shard, manifest["done"][shard])
    z = _shard_arrays(out / shard, prefix=f"parts/{object_id}/")
    n = sum(1 for k in z if k.startswith(f"parts/{object_id}/v"))
    missing = [k for i in range(n) for k in (f"parts/{object_id}/v{i}", f"parts/{object_id}/f{i}") if k not in z]
    if missing:
        raise _corrupt(out / shard, f"lacks the array(s) {missing[:5]}")
    return [(z[f"parts/{object_id}/v{i}"], z[f"parts/{object_id}/f{i}"]) for i in range(n)]


def dataset_costs(path) -> dict:
    """Measured compute cost of a finished dataset, from its manifest: per phase (``candidates``,
    ``metrics``, ``sims``) the worker CPU seconds summed over the shards computed by a build (adopted
    shards have none), per kind of object and in all, with the object and grasp counts.
    ``{"objects": {kind: n}, "grasps": {kind: n}, "cpu": {kind: {phase: s}}, "total": {phase: s}}``."""
    out = _dataset_dir(path)
    manifest = _read_manifest(out)
    kinds = {d["object_id"]: d["kind"] for d in manifest["objects"]}
    objects, grasps, cpu = {}, {}, {}
    total = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    for shard in manifest["shards"]:
        record = manifest["done"].get(shard["file"])
        if not record or not record.get("seconds"):
            continue
        ks = {kinds[i] for i in shard["objects"]}
        if len(ks) != 1:
            raise ValueError(f"dataset_costs needs one kind per shard (shard_size=1), {shard['file']} mixes {sorted(ks)}")
        kind = ks.pop()
        objects[kind] = objects.get(kind, 0) + len(shard["objects"])
        grasps[kind] = grasps.get(kind, 0) + record["rows"]
        per = cpu.setdefault(kind, {"candidates": 0.0, "metrics": 0.0, "sims": 0.0})
        for phase, s in record["seconds"]["cpu"].items():
            per[phase] += s
            total[phase] += s
    return {"objects": objects, "grasps": grasps, "cpu": cpu, "total": total}


# ----------------------------------------------------------------------------- command line
def main(argv=None) -> int:
    """``python -m gradelib.grasp_dataset build OUT --objects N --grasps K --seed S [--workers W] [--scheduler ADDR]``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m gradelib.grasp_dataset", description="Build a grasp dataset (gradelib.grasp_dataset).")
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build or resume a dataset in OUT")
    b.add_argument("out", help="output directory (shards, manifest.json, log.jsonl)")
    b.add_argument("--objects", type=int, default=8, help="number of objects (make_objects)")
    b.add_argument("--grasps", type=int, default=DEFAULTS["grasps_per_object"], help="candidates per object")
    b.add_argument("--repeats", type=int, default=DEFAULTS["repeats"], help="simulated trials per candidate")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--workers", type=int, default=2, help="local cluster worker processes (without --scheduler)")
    b.add_argument("--scheduler", default=None, help="address of a running Dask scheduler, e.g. tcp://host:8786")
    b.add_argument("--robust-samples", type=int, default=DEFAULTS["robust_samples"])
    b.add_argument("--approach", type=float, default=DEFAULTS["approach"], help="approach distance (m), 0: none")
    b.add_argument("--shard-size", type=int, default=DEFAULTS["shard_size"], help="objects per shard")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.add_argument("--allow-other-fingerprint", action="store_true",
                   help="resume a dataset built under another software fingerprint (the manifest records the mix)")
    args = parser.parse_args(argv)
    try:
        summary = build_dataset(args.out, objects=args.objects, grasps_per_object=args.grasps, repeats=args.repeats,
                                seed=args.seed, scheduler=args.scheduler, workers=args.workers,
                                progress=not args.no_progress, robust_samples=args.robust_samples,
                                approach=args.approach, shard_size=args.shard_size,
                                allow_other_fingerprint=args.allow_other_fingerprint)
    except ValueError as exc:
        parser.exit(2, f"error: {exc}\n")
    print(f"{summary['path']}: {summary['rows']} grasps in {summary['shards']} shards; computed "
          f"{len(summary['computed'])}, kept {len(summary['kept'])} (run {summary['run']}, {summary['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
