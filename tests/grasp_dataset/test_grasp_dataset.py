"""gradelib.grasp_dataset: objects and their exact convex parts, the columns against direct calls, determinism
across 1 and 2 Dask workers, resumption after a kill, hash verification, bad arguments, the CLI."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gradelib import grasp_dataset as ds
from gradelib import metrics, planning, sim

ROOT = Path(__file__).resolve().parents[2]
TINY = dict(grasps_per_object=2, repeats=2, robust_samples=40)  # seconds per object


def _tiny_specs(n=6):
    """The CLI's ``--objects 6 --seed 7``: box, cylinder, pawn, nozzle, gear, bar."""
    return ds.make_objects(n, seed=7)


def _hashes(path):
    manifest = json.loads((Path(path) / "manifest.json").read_text())
    return {name: rec["sha256"] for name, rec in manifest["done"].items()}


# ----------------------------------------------------------------------------- objects
def test_make_objects_cycles_kinds_lab_meshes_once_and_is_a_prefix():
    specs = ds.make_objects(20, seed=1)
    kinds = [s.kind for s in specs]
    assert kinds[:8] == list(ds.KINDS)
    assert kinds.count("lab_pawn") == kinds.count("lab_nozzle") == 1
    assert kinds[8:14] == list(ds.PROCEDURAL_KINDS)
    assert [s.object_id for s in specs] == list(range(20))
    assert ds.make_objects(9, seed=1) == specs[:9]
    assert ds.make_objects(9, seed=2) != specs[:9]  # the seed changes the dimensions
    assert len({json.dumps(s.params, sort_keys=True) for s in specs if s.kind == "box"}) == 3
    assert all(ds.ObjectSpec.from_dict(json.loads(json.dumps(s.to_dict()))) == s for s in specs)
    assert len({hash(s) for s in specs}) == 20


@pytest.mark.parametrize("kind", ds.PROCEDURAL_KINDS)
def test_procedural_mesh_stands_on_the_table_and_its_parts_are_exact(kind):
    import trimesh

    spec = next(s for s in ds.make_objects(12, seed=5, kinds=ds.PROCEDURAL_KINDS) if s.kind == kind)
    mesh, parts = spec.mesh(), spec.parts()
    assert mesh.is_watertight and mesh.volume > 0
    assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-12)
    hulls = [trimesh.Trimesh(v, f) for v, f in parts]
    for h in hulls:  # each part convex: it is its own hull
        assert h.volume == pytest.approx(h.convex_hull.volume, rel=1e-9)
    # parts meet only on faces and cover the mesh: their volumes add up to the mesh's ...
    assert sum(h.volume for h in hulls) == pytest.approx(mesh.volume, rel=1e-9)
    # ... and (a second method) every interior point of the mesh lies in some part
    assert sim.parts_cover(mesh, parts, samples=1500, seed=0)["covered"] == 1.0
    assert spec.mass == pytest.approx(mesh.volume * ds.DENSITY)
    assert len(parts) == {"pawn": 9, "nozzle": 3, "gear": spec.params.get("teeth", 0) + 1}.get(kind, 1)


def test_course_dimensions_rebuild_the_course_objects():
    """A pawn and a gear with the course's dimensions are the course's own meshes (planning.course_objects)."""
    course = planning.course_objects()
    pawn = ds.ObjectSpec(0, "pawn", {"radius": 0.022, "height": 0.078})
    gear = ds.ObjectSpec(1, "gear", {"teeth": 12, "root_radius": 0.025, "tooth_depth": 0.006, "thickness": 0.015})
    assert pawn.mesh().volume == pytest.approx(course["pawn"].volume, rel=1e-12)
    assert gear.mesh().volume == pytest.approx(course["gear"].volume, rel=1e-12)
    assert np.allclose(gear.mesh().bounds, course["gear"].bounds)


def test_lab_meshes_stand_on_the_table_with_outward_normals_and_the_committed_parts():
    for spec in ds.make_objects(8)[6:]:
        name = spec.kind[len("lab_"):]
        scan, mesh = planning.lab_mesh(name), spec.mesh()
        dz = -scan.bounds[0][2]
        assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-12)
        assert np.allclose(mesh.bounds[1], scan.bounds[1] + [0, 0, dz])
        assert mesh.volume > 0  # outward winding (the pawn's scan is inside out)
        committed = sim.convex_parts(scan)
        parts = spec.parts()
        assert len(parts) == len(committed) > 1
        assert all(np.allclose(v, cv + [0, 0, dz]) for (v, _), (cv, _) in zip(parts, committed))
        assert spec.mass == ds.LAB_MASS


def test_sim_object_matches_gradelib_sim_on_the_course_box():
    spec = ds.ObjectSpec(0, "box", {"size_x": 0.05, "size_y": 0.03, "size_z": 0.08})
    mine = ds.sim_object(spec)
    theirs = sim.sim_object(planning.course_objects()["box"])  # centred mesh: rest_z 0.04, com at 0
    assert mine.mass == pytest.approx(theirs.mass)
    assert np.allclose(mine.inertia, theirs.inertia)
    assert np.allclose(mine.com, theirs.com + [0, 0, 0.04])
    assert mine.rest_z == 0.0 and theirs.rest_z == pytest.approx(0.04)


# ----------------------------------------------------------------------------- columns
@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The tiny dataset built in this process without Dask (the reference for the Dask builds)."""
    out = tmp_path_factory.mktemp("sync")
    summary = ds.build_dataset(out, objects=_tiny_specs(), seed=7, scheduler="synchronous", progress=False, **TINY)
    return out, summary


def test_columns_match_direct_calls(reference):
    out, summary = reference
    cols, specs = ds.load_dataset(out)
    assert set(cols) == set(ds.COLUMNS) and specs == _tiny_specs()
    G = len(cols["object_id"])
    assert G == summary["rows"] > 0 and summary["computed"] == [f"shard-{i:05d}.npz" for i in range(6)]
    for name, doc in ds.COLUMNS.items():
        assert len(cols[name]) == G, name
    C = cols["contacts"]
    assert np.allclose(cols["center"], C.mean(axis=1))
    assert np.allclose(cols["center"], cols["pose"][:, :3, 3])
    assert np.allclose(cols["axis"], cols["pose"][:, :3, 1])  # the jaw axis is the pose's y
    assert np.allclose(cols["width"][:, None] * cols["axis"], C[:, 1] - C[:, 0])
    assert np.array_equal(cols["robust_fc"], cols["robust_force_closure"])
    assert np.array_equal(cols["lift_successes"], cols["lift_outcomes"].sum(axis=1))
    assert np.allclose(cols["lift"], cols["lift_successes"] / TINY["repeats"])
    assert set(np.unique(cols["lift_reasons"])) <= {"lifted", "collision", "missed", "ejected", "dropped", "slipped", "rotated"}
    assert set(metrics.METRICS) <= set(ds.COLUMNS) and not hasattr(ds, "METRIC_COLUMNS")  # one list of metric names
    # object 2 recomputed from its documented seeds with the public sim and metrics calls
    spec = specs[2]
    obj, s = ds.sim_object(spec), ds.object_seed(7, spec.object_id, 1)
    cand = sim.candidate_grasps(obj, TINY["grasps_per_object"], seed=s % 2**31)
    rows = cols["object_id"] == spec.object_id
    assert np.array_equal(cols["contacts"][rows], cand["contacts"])
    assert np.array_equal(cols["normals"][rows], cand["normals"])  # outward, as sim returns them
    assert np.all(np.einsum("ij,ij->i", cols["normals"][rows][:, 0], cols["axis"][rows]) < 0)  # first contact's normal faces away from the second
    noise = sim.TrialNoise(ds.DEFAULTS["noise_position"], ds.DEFAULTS["noise_rotation"], ds.DEFAULTS["noise_friction"])
    trials = sim.run_trials(obj, cand["poses"], repeats=TINY["repeats"], noise=noise, seed=s)
    assert np.array_equal(cols["lift_outcomes"][rows], [[t.success for t in row] for row in trials])
    m = metrics.two_finger_metrics(cand["contacts"][1], cand["normals"][1], 0.5, sim.Gripper().gamma(0.5), obj.mass,
                                   obj.com, mesh=obj.mesh, samples=TINY["robust_samples"], seed=ds.object_seed(s, 1, 2))
    for name in metrics.METRICS:
        assert cols[name][rows][1] == m[name], name
    parts = ds.load_parts(out, spec.object_id)
    assert all(np.array_equal(v, pv) and np.array_equal(f, pf) for (v, f), (pv, pf) in zip(parts, spec.parts()))


def test_an_object_without_candidates_gives_an_empty_shard(tmp_path):
    wide = ds.ObjectSpec(0, "box", {"size_x": 0.09, "size_y": 0.09, "size_z": 0.05})  # wider than the gripper opens
    summary = ds.build_dataset(tmp_path, objects=[wide], scheduler="synchronous", progress=False, **TINY)
    cols, specs = ds.load_dataset(tmp_path)
    assert summary["rows"] == 0 and specs == [wide]
    assert cols["contacts"].shape == (0, 2, 3) and cols["lift_outcomes"].shape == (0, TINY["repeats"])
    assert len(ds.load_parts(tmp_path, 0)) == 1


def test_dataset_costs_add_up_per_kind(reference):
    out, summary = reference
    costs = ds.dataset_costs(out)
    cols, specs = ds.load_dataset(out)
    assert costs["objects"] == {s.kind: 1 for s in specs}
    assert sum(costs["grasps"].values()) == len(cols["object_id"])
    for phase in ("candidates", "metrics", "sims"):
        assert costs["total"][phase] == pytest.approx(summary["cpu"][phase])
        assert costs["total"][phase] == pytest.approx(sum(c[phase] for c in costs["cpu"].values()))
    assert costs["total"]["sims"] > 0


def test_progress_bar_only_on_stderr_and_only_when_asked(tmp_path, capfd):
    specs = _tiny_specs(1)
    ds.build_dataset(tmp_path / "quiet", objects=specs, scheduler="synchronous", progress=False, **TINY)
    quiet = capfd.readouterr()
    ds.build_dataset(tmp_path / "bar", objects=specs, scheduler="synchronous", progress=True, **TINY)
    loud = capfd.readouterr()
    assert quiet.out == quiet.err == "" and loud.out == ""
    assert "grasp dataset" in loud.err and "1/1" in loud.err


# ----------------------------------------------------------------------------- Dask, determinism, resumption
def _cli(out, *extra):
    return [sys.executable, "-m", "gradelib.grasp_dataset", "build", str(out), "--objects", "6", "--grasps", "2",
            "--repeats", "2", "--seed", "7", "--robust-samples", "40", *extra]


@pytest.fixture(scope="module")
def cluster():
    """A running 2-worker Dask cluster, reached by its address as a remote one would be."""
    import logging

    from dask.distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                     silence_logs=logging.ERROR, scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
    yield c.scheduler_address
    c.close()


def test_one_worker_two_workers_and_a_killed_run_give_identical_shards(reference, cluster, tmp_path, capfd):
    ref_out, _ = reference
    one = tmp_path / "one"
    ds.build_dataset(one, objects=6, seed=7, workers=1, progress=False, **TINY)  # its own local cluster
    assert capfd.readouterr().err == ""  # no Dask log lines, no port warnings, no bar
    # the CLI on the 2-worker cluster (--scheduler), killed once the first shard is written
    two = tmp_path / "two"
    proc = subprocess.Popen(_cli(two, "--scheduler", cluster, "--no-progress"), cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while not list(two.glob("shard-*.npz")) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in two.glob("shard-*.npz")}
    assert 1 <= len(before) < 6, f"the kill came too late: {sorted(before)}"
    rerun = subprocess.run(_cli(two, "--scheduler", cluster), cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    computed, kept = map(int, re.search(r"computed (\d+), kept (\d+)", rerun.stdout).groups())
    assert (computed, kept) == (6 - len(before), len(before))
    assert "grasp dataset" in rerun.stderr and "grasp dataset" not in rerun.stdout  # the bar is on stderr
    log = [json.loads(line) for line in (two / "log.jsonl").read_text().splitlines()]
    second = {e["shard"] for e in log if e["run"] == 2 and not e.get("adopted")}
    assert second == {f"shard-{i:05d}.npz" for i in range(6)} - set(before)  # only the missing shards computed
    after = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in two.glob("shard-*.npz")}
    assert all(after[name] == before[name] for name in before)  # finished shards untouched
    assert _hashes(two) == _hashes(one)  # byte-identical with 1 and 2 workers, killed or not
    a, _ = ds.load_dataset(one)
    b, _ = ds.load_dataset(two)
    assert all(np.array_equal(a[k], b[k]) for k in ds.COLUMNS)
    assert _hashes(one) == _hashes(ref_out)  # and with no Dask at all


def test_a_dask_client_can_be_passed_and_stays_open(cluster, tmp_path):
    from dask.distributed import Client

    with Client(cluster) as client:
        summary = ds.build_dataset(tmp_path / "c", objects=_tiny_specs(1), seed=7, scheduler=client, progress=False, **TINY)
        assert summary["computed"] == ["shard-00000.npz"] and client.status == "running"


# ----------------------------------------------------------------------------- verification
def test_a_corrupted_or_missing_shard_is_named_by_load_and_recomputed_by_the_next_build(reference, tmp_path, capfd):
    """Issue 28's report: overwrite a shard, rerun; delete it, rerun. Each rerun drops it from the manifest and the log
    and computes it again, saying so in one line; load_dataset refuses the damaged dataset, naming the file."""
    import shutil

    ref_out, _ = reference
    out = tmp_path / "copy"
    shutil.copytree(ref_out, out)
    build = dict(objects=_tiny_specs(), seed=7, scheduler="synchronous", progress=False, **TINY)
    path = out / "shard-00003.npz"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ds.CorruptShardError, match="shard-00003.npz.*corrupted.*rerun build_dataset"):
        ds.load_dataset(out)
    capfd.readouterr()
    summary = ds.build_dataset(out, **build)
    err = capfd.readouterr().err
    assert summary["computed"] == ["shard-00003.npz"] and len(summary["repaired"]) == 1
    assert err.splitlines() == summary["repaired"] and re.search(r"shard-00003.npz is corrupted.*dropped from the "
                                                                 r"manifest and the log, computed again", err)
    assert _hashes(out) == _hashes(ref_out) and path.read_bytes() == (ref_out / path.name).read_bytes()
    path.unlink()
    with pytest.raises(ds.CorruptShardError, match="shard-00003.npz.*missing.*rerun build_dataset"):
        ds.load_dataset(out)
    summary = ds.build_dataset(out, **build)
    assert summary["computed"] == ["shard-00003.npz"] and "shard-00003.npz is missing" in summary["repaired"][0]
    again = ds.build_dataset(out, **build)  # repaired for good: the next rerun has nothing to do
    assert again["computed"] == [] and again["repaired"] == [] and capfd.readouterr().err.count("\n") == 1
    assert _hashes(out) == _hashes(ref_out)
    log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    assert [e["sha256"] for e in log if e["shard"] == path.name] == [_hashes(ref_out)[path.name]]  # the bad ones dropped
    # two shards at once: load names both, the rebuild recomputes both, one line each
    (out / "shard-00001.npz").write_bytes(b"not a shard")
    (out / "shard-00004.npz").unlink()
    with pytest.raises(ds.CorruptShardError, match="2 damaged shards.*shard-00001.npz is corrupted.*shard-00004.npz is "
                                                   "missing.*rerun build_dataset"):
        ds.load_dataset(out)
    summary = ds.build_dataset(out, **build)
    assert summary["computed"] == ["shard-00001.npz", "shard-00004.npz"] and len(summary["repaired"]) == 2
    cols, _ = ds.load_dataset(out)
    assert _hashes(out) == _hashes(ref_out)


def test_resume_adopts_a_renamed_but_unlogged_shard_and_refuses_other_parameters(reference, tmp_path):
    import shutil

    ref_out, _ = reference
    out = tmp_path / "partial"
    out.mkdir()
    specs = _tiny_specs()
    ds.build_dataset(out, objects=specs[:1], seed=7, scheduler="synchronous", progress=False, **TINY)
    with pytest.raises(ds.OtherParametersError, match="other parameters.*repeats"):
        ds.build_dataset(out, objects=specs[:1], seed=7, scheduler="synchronous", progress=False,
                         **dict(TINY, repeats=3))
    manifest = json.loads((out / "manifest.json").read_text())  # the same parameters, shards of another format
    (out / "manifest.json").write_text(json.dumps(dict(manifest, format_version=manifest["format_version"] + 1,
                                                       fingerprint="0" * 64)))
    with pytest.raises(ds.OtherParametersError, match=r"\(format_version differ\)"):
        ds.build_dataset(out, objects=specs[:1], seed=7, scheduler="synchronous", progress=False, **TINY)
    (out / "manifest.json").write_text(json.dumps(manifest))
    # a build killed between renaming shard 1 into place and logging it: the file is adopted, not recomputed
    out2 = tmp_path / "killed"
    shutil.copytree(ref_out, out2)
    (out2 / "log.jsonl").write_text("".join(line + "\n" for line in (out2 / "log.jsonl").read_text().splitlines()
                                            if "shard-00001" not in line) + '{"shard": "shard-0000')  # cut short
    manifest = json.loads((out2 / "manifest.json").read_text())
    del manifest["done"]["shard-00001.npz"]
    (out2 / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match="unfinished.*shard-00001"):
        ds.load_dataset(out2)
    partial, _ = ds.load_dataset(out2, allow_partial=True)
    assert 1 not in partial["object_id"]
    summary = ds.build_dataset(out2, objects=specs, seed=7, scheduler="synchronous", progress=False, **TINY)
    assert summary["computed"] == [] and "shard-00001.npz" in summary["kept"]
    assert _hashes(out2) == _hashes(ref_out)


# ----------------------------------------------------------------------------- bad arguments
@pytest.mark.parametrize("kwargs, name", [
    (dict(objects=0), "objects"), (dict(objects="box"), "objects"), (dict(objects=True), "objects"),
    (dict(objects=[1, 2]), "objects"), (dict(grasps_per_object=0), "grasps_per_object"),
    (dict(grasps_per_object=2.5), "grasps_per_object"), (dict(repeats=True), "repeats"), (dict(seed=-1), "seed"),
    (dict(workers=0), "workers"), (dict(scheduler="localhost:8786"), "scheduler"), (dict(scheduler=8786), "scheduler"),
    (dict(progress="yes"), "progress"), (dict(friction=-0.5), "friction"), (dict(noise_position=np.nan), "noise_position"),
    (dict(robust_samples=0), "robust_samples"), (dict(approach=-0.1), "approach"), (dict(shard_size=0), "shard_size"),
])
def test_bad_build_arguments_name_themselves(tmp_path, kwargs, name):
    with pytest.raises((ValueError, TypeError), match=name):
        ds.build_dataset(tmp_path / "x", **{"objects": 1, "scheduler": "synchronous", **kwargs})
    assert not (tmp_path / "x" / "manifest.json").exists()


def test_other_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="kinds"):
        ds.make_objects(3, kinds=("sphere",))
    with pytest.raises(ValueError, match="kinds"):
        ds.make_objects(3, kinds=("lab_pawn",))
    with pytest.raises(TypeError, match="count"):
        ds.make_objects(2.0)
    with pytest.raises(TypeError, match="out_dir"):
        ds.build_dataset(None, objects=1, scheduler="synchronous")
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="out_dir"):
        ds.build_dataset(tmp_path / "file", objects=1, scheduler="synchronous")
    with pytest.raises(ValueError, match="no manifest.json"):
        ds.load_dataset(tmp_path)
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(ValueError, match="manifest.json"):
        ds.load_dataset(tmp_path)
    with pytest.raises(TypeError, match="spec"):
        ds.sim_object("box")


def test_load_parts_names_unknown_objects(reference):
    out, _ = reference
    with pytest.raises(ValueError, match="object_id 99"):
        ds.load_parts(out, 99)
    with pytest.raises(TypeError, match="object_id"):
        ds.load_parts(out, 1.0)


def test_docstring_examples():
    import doctest

    results = [doctest.testmod(m, optionflags=doctest.NORMALIZE_WHITESPACE) for m in (ds, ds.objects, ds.shard, ds.store, ds.build)]
    assert sum(r.failed for r in results) == 0 and sum(r.attempted for r in results) >= 4


def test_cli_reports_bad_arguments(tmp_path):
    run = subprocess.run([sys.executable, "-m", "gradelib.grasp_dataset", "build", str(tmp_path / "o"), "--objects", "0"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "objects" in run.stderr and run.stdout == ""


# ----------------------------------------------------------------------------- bad input (issue 18)
def test_specs_seeds_and_flags_are_checked_naming_the_argument(reference):
    for kwargs, name in [(dict(object_id=-1), "object_id"), (dict(object_id=1.0), "object_id"), (dict(kind="teapot"), "kind"),
                         (dict(kind=None), "kind"), (dict(params="p"), "params"), (dict(params={"size_x": np.nan}), "params"),
                         (dict(params={"size_x": True}), "params"), (dict(seed=-1), "seed"), (dict(seed=None), "seed")]:
        with pytest.raises(ValueError, match=name):  # the TypeErrors here are ValueErrors too (ArgumentTypeError)
            ds.ObjectSpec(**{"object_id": 0, "kind": "box", **kwargs})
    spec = ds.ObjectSpec(np.int64(3), "box", {"size_x": np.float64(0.05)}, np.uint32(9))  # numpy integers are counts
    assert type(spec.object_id) is int and type(spec.seed) is int and json.dumps(spec.to_dict())
    for args, name in [((-1, 0, 0), "seed"), ((0, True, 0), "object_id"), ((0, 0, 1.0), "stream"), ((b"1", 0, 0), "seed")]:
        with pytest.raises(ValueError, match=name):
            ds.object_seed(*args)
    assert ds.object_seed(np.int64(7), 2, 1) == ds.object_seed(7, 2, 1)
    out, _ = reference
    for bad in (None, 1, 0, "True", 1.0):
        with pytest.raises(TypeError, match="allow_partial"):
            ds.load_dataset(out, allow_partial=bad)


def _damage(out, kind):
    manifest_path, shard, log = out / "manifest.json", out / "shard-00000.npz", out / "log.jsonl"
    manifest = json.loads(manifest_path.read_text())
    if kind.startswith("shard"):
        if kind == "shard_truncated":
            shard.write_bytes(shard.read_bytes()[:200])
        elif kind == "shard_not_npz":
            shard.write_text("clip 1 2.5\n", encoding="utf-16")
        else:  # a shard without its lift column
            with np.load(shard) as z:
                arrays = {k: z[k] for k in z.files if k != "lift"}
            with open(shard, "wb") as fh:
                np.savez(fh, **arrays)
        import hashlib

        manifest["done"][shard.name]["sha256"] = hashlib.sha256(shard.read_bytes()).hexdigest()  # only the contents are wrong
        log.write_text("")
        manifest_path.write_text(json.dumps(manifest))
        return shard.name
    if kind.startswith("manifest_without_"):
        del manifest[kind[len("manifest_without_"):]]
        manifest_path.write_text(json.dumps(manifest))
        return "manifest.json"
    if kind == "manifest_bad_repeats":
        manifest["parameters"]["repeats"] = 0
        manifest_path.write_text(json.dumps(manifest))
        return "manifest.json.*parameters.repeats"
    if kind == "manifest_wrong_types":
        manifest.update(done=[])
        manifest_path.write_text(json.dumps(manifest))
        return "manifest.json"
    if kind == "log_utf16":
        log.write_text(log.read_text(), encoding="utf-16")
        return r"log.jsonl line 1\b"
    if kind == "log_not_an_object":
        log.write_text('[1, 2]\n' + log.read_text())
        return r"log.jsonl line 1\b"
    if kind == "log_entry_without_sha256":  # a shard the manifest has not recorded yet, known only from the log
        del manifest["done"][shard.name]
        manifest_path.write_text(json.dumps(manifest))
        entries = [json.loads(line) for line in log.read_text().splitlines()]
        for e in entries:
            e.pop("sha256", None)
        log.write_text("".join(json.dumps(e) + "\n" for e in entries))
        return r"log.jsonl: the entry of shard 'shard-00000.npz'"
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["shard_truncated", "shard_not_npz", "shard_missing_key", "manifest_without_shards",
                                  "manifest_without_objects", "manifest_without_parameters", "manifest_without_fingerprint",
                                  "manifest_wrong_types", "manifest_bad_repeats", "log_utf16", "log_not_an_object",
                                  "log_entry_without_sha256"])
def test_damaged_files_raise_value_errors_naming_the_file(reference, tmp_path, kind):
    import shutil

    out = tmp_path / "damaged"
    shutil.copytree(reference[0], out)
    name = _damage(out, kind)
    with pytest.raises(ValueError, match=name):
        ds.load_dataset(out)
    if kind != "shard_missing_key":  # load_parts reads only the parts of a shard
        with pytest.raises(ValueError, match=name):
            ds.load_parts(out, 0)


def _unlogged(src, out, name):
    """A copy of dataset ``src`` whose shard ``name`` was renamed into place but never logged (a kill between the two)."""
    import shutil

    shutil.copytree(src, out)
    (out / "log.jsonl").write_text("".join(line + "\n" for line in (out / "log.jsonl").read_text().splitlines()
                                           if name not in line))
    manifest = json.loads((out / "manifest.json").read_text())
    del manifest["done"][name]
    (out / "manifest.json").write_text(json.dumps(manifest))
    return out / name


@pytest.mark.parametrize("damage, message", [
    ("truncated", "not a readable shard"), ("crc", "not a readable shard.*CRC"),
    ("other_shard", "not a shard of this dataset.*names other"), ("meta_not_json", "not a shard of this dataset.*not a JSON")])
def test_an_unlogged_shard_that_is_damaged_is_recomputed_and_a_foreign_one_refused(reference, tmp_path, damage, message):
    """Resuming adopts an unlogged shard only when every member passes its CRC and its meta is this shard's; a damaged
    one (it was renamed into place whole) is deleted and computed again; a whole shard of something else is never
    deleted: the build refuses, naming it."""
    shard = _unlogged(reference[0], tmp_path / "killed", "shard-00001.npz")
    data = shard.read_bytes()
    if damage == "truncated":
        shard.write_bytes(data[:300])
    elif damage == "crc":  # one byte of the first member's data changed, the zip's directory intact
        import zipfile

        with zipfile.ZipFile(shard) as zf:
            info = zf.infolist()[0]
        start = info.header_offset + 30 + len(info.filename) + len(info.extra) + info.compress_size // 2
        shard.write_bytes(data[:start] + bytes([data[start] ^ 0xFF]) + data[start + 1:])
    elif damage == "other_shard":
        shard.write_bytes((shard.parent / "shard-00000.npz").read_bytes())
    else:
        with np.load(shard) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["meta"] = np.array("{not json")
        with open(shard, "wb") as fh:
            np.savez(fh, **arrays)
    build = dict(objects=_tiny_specs(), seed=7, scheduler="synchronous", progress=False, **TINY)
    if damage in ("truncated", "crc"):
        summary = ds.build_dataset(shard.parent, **build)
        assert summary["computed"] == ["shard-00001.npz"] and re.search(f"shard-00001.npz .*{message}.*deleted, computed again",
                                                                                     summary["repaired"][0])
        assert _hashes(shard.parent) == _hashes(reference[0])
        return
    before = shard.read_bytes()
    with pytest.raises(ds.CorruptShardError, match=f"shard-00001.npz.*{message}"):
        ds.build_dataset(shard.parent, **build)
    assert shard.read_bytes() == before


# ----------------------------------------------------------------------------- kills, damage and repair (issue 28)
SMALL = ["--objects", "3", "--grasps", "2", "--repeats", "2", "--robust-samples", "40", "--seed", "7"]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The build of ``SMALL`` (3 objects), uninterrupted, in this process: the reference of the kill tests."""
    out = tmp_path_factory.mktemp("small")
    ds.build_dataset(out, objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    return out


def _small_cli(out, *extra, scheduler="synchronous"):
    return [sys.executable, "-m", "gradelib.grasp_dataset", "build", str(out), *SMALL, "--scheduler", scheduler,
            "--no-progress", *extra]


def _run(cmd, kill_at=None, timeout=120):
    """Run ``cmd`` in its own session, with the kill hook at ``kill_at``; (returncode, stdout, stderr)."""
    env = {k: v for k, v in os.environ.items() if k != ds.KILL_ENV}
    if kill_at:
        env[ds.KILL_ENV] = kill_at
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        try:  # anything the killed process left in its session
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return proc.returncode, out, err


def _normal(out):
    """What a build wrote, minus what is defined to vary between runs (the compute seconds and run numbers of the
    manifest and the log, which entries are marked adopted or restored): the file names, every shard's bytes, the
    manifest, and the log as {shard: sha256} (asserting one complete line per shard)."""
    out = Path(out)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest.pop("runs")
    manifest["done"] = {n: {k: v for k, v in r.items() if k not in ("seconds", "run")} for n, r in manifest["done"].items()}
    raw = (out / "log.jsonl").read_bytes()
    assert raw.endswith(b"\n"), "the log ends with a cut line"
    entries = [json.loads(line) for line in raw.decode().splitlines()]
    log = {e["shard"]: e["sha256"] for e in entries}
    assert len(log) == len(entries), f"a shard logged twice: {sorted(e['shard'] for e in entries)}"
    return (sorted(p.name for p in out.iterdir()), {p.name: p.read_bytes() for p in out.glob("shard-*.npz")}, manifest,
            log)


# where each kill lands: (shard files left, complete log lines, a manifest, temporaries left)
KILLS = {
    "compute:2": ({"shard-00000.npz"}, 1, True, 0),  # the second shard half computed (its candidates drawn)
    "shard-write:2": ({"shard-00000.npz"}, 1, True, 1),  # half the second shard's temporary file written
    "shard-renamed:2": ({"shard-00000.npz", "shard-00001.npz"}, 1, True, 0),  # renamed into place, not logged
    "log-append:2": ({"shard-00000.npz", "shard-00001.npz"}, 1, True, 0),  # half its log line written
    "logged:2": ({"shard-00000.npz", "shard-00001.npz"}, 2, True, 0),  # logged, the manifest not updated
    "manifest-write:1": (set(), 0, False, 1),  # the first manifest half written
    "manifest-write:2": ({"shard-00000.npz", "shard-00001.npz", "shard-00002.npz"}, 3, True, 1),  # the last one
}


@pytest.mark.parametrize("kill_at", list(KILLS) + ["logged:2-dask", "log-write:1-repair"])
def test_a_build_killed_anywhere_then_rerun_is_byte_identical_to_an_uninterrupted_one(small, cluster, tmp_path, kill_at):
    """A real SIGKILL (the process sends it to itself at a deterministic point, ds.KILL_ENV) of
    ``python -m gradelib.grasp_dataset build``, then a rerun: the same bytes as the uninterrupted build."""
    import shutil

    out = tmp_path / "killed"
    scheduler = cluster if kill_at.endswith("-dask") else "synchronous"
    point = kill_at.split("-dask")[0].split("-repair")[0]
    if kill_at.endswith("-repair"):  # killed while rewriting the log to drop a damaged shard
        shutil.copytree(small, out)
        (out / "shard-00001.npz").write_bytes(b"overwritten")
    rc, _, err = _run(_small_cli(out, scheduler=scheduler), kill_at=point)
    assert rc == -signal.SIGKILL, f"not killed at {point} (rc {rc}): {err[-1500:]}"
    shards = {p.name for p in out.glob("shard-*.npz")}
    log = (out / "log.jsonl").read_bytes() if (out / "log.jsonl").exists() else b""
    temporaries = [p.name for p in out.iterdir() if p.name.startswith(".")]
    if kill_at.endswith("-repair"):
        assert shards == {"shard-00000.npz", "shard-00002.npz"} and log == (small / "log.jsonl").read_bytes()
        assert len(temporaries) == 1
    else:
        files, lines, manifest, temps = KILLS[point]
        assert shards == files and log.count(b"\n") == lines and len(temporaries) == temps, (shards, log, temporaries)
        assert (out / "manifest.json").exists() == manifest
        if point == "log-append:2":
            assert not log.endswith(b"\n")  # a line cut short
        if point in ("logged:2", "manifest-write:2"):
            assert json.loads((out / "manifest.json").read_text())["done"] == {}  # only the log knows the shards
    rc, stdout, err = _run(_small_cli(out, scheduler=scheduler))
    assert rc == 0, err[-2000:]
    kept = 0 if kill_at.endswith("-repair") else len(shards)
    computed = 1 if kill_at.endswith("-repair") else 3 - len(shards)
    assert re.search(rf"computed {computed}, kept {3 - computed}\b", stdout), stdout
    assert kept <= 3
    assert _normal(out) == _normal(small)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]
    a, _ = ds.load_dataset(out)
    b, _ = ds.load_dataset(small)
    assert all(np.array_equal(a[k], b[k]) for k in ds.COLUMNS)


def _damage_file(out, damage):
    """Damage a copy of a finished dataset; returns the file load_dataset must name (None: load reads it right)."""
    manifest, log = out / "manifest.json", out / "log.jsonl"
    if damage == "manifest_garbage":
        manifest.write_bytes(b"\x00\xffgarbage")
    elif damage == "manifest_truncated":
        manifest.write_bytes(manifest.read_bytes()[:500])
    elif damage == "manifest_without_shards":
        m = json.loads(manifest.read_text())
        del m["shards"]
        manifest.write_text(json.dumps(m))
    elif damage == "manifest_deleted":
        manifest.unlink()
        return "manifest.json"
    elif damage == "log_utf16":
        log.write_text(log.read_text(), encoding="utf-16")
        return "log.jsonl"
    elif damage == "log_garbage_line":
        lines = log.read_text().splitlines(keepends=True)
        log.write_text(lines[0] + "{not json\n" + "".join(lines[1:]))
        return None
    elif damage == "log_cut_short":
        log.write_bytes(log.read_bytes()[:-40])
        return None
    elif damage == "log_deleted":
        log.unlink()
        return None
    elif damage == "log_entry_without_sha256":  # the manifest not yet updated: the log's entry is the only record
        m = json.loads(manifest.read_text())
        del m["done"]["shard-00002.npz"]
        manifest.write_text(json.dumps(m))
        entries = [json.loads(line) for line in log.read_text().splitlines()]
        entries[-1].pop("sha256")
        log.write_text("".join(json.dumps(e) + "\n" for e in entries))
        return "log.jsonl"
    else:
        raise AssertionError(damage)
    return "manifest.json"


@pytest.mark.parametrize("damage", ["manifest_garbage", "manifest_truncated", "manifest_without_shards", "manifest_deleted",
                                    "log_utf16", "log_garbage_line", "log_cut_short", "log_deleted",
                                    "log_entry_without_sha256"])
def test_a_damaged_manifest_or_log_is_named_by_load_and_repaired_by_the_next_build(small, tmp_path, damage):
    import shutil

    out = tmp_path / "damaged"
    shutil.copytree(small, out)
    name = _damage_file(out, damage)
    if name:
        with pytest.raises(ValueError, match=rf"{name}.*rerun build_dataset"):
            ds.load_dataset(out)
    else:  # the manifest has every record: the damaged log is not needed to read the dataset
        assert ds.load_dataset(out)[0]["object_id"].tolist() == ds.load_dataset(small)[0]["object_id"].tolist()
    summary = ds.build_dataset(out, objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    target = "log.jsonl" if damage.startswith("log") else "manifest.json"
    assert summary["computed"] == [] and summary["repaired"] and any(target in line for line in summary["repaired"])
    names, shards, manifest, log = _normal(out)
    ref = _normal(small)
    if damage in ("manifest_garbage", "manifest_truncated", "manifest_without_shards"):  # kept for inspection
        assert "manifest.json.damaged" in names and "set aside as manifest.json.damaged" in summary["repaired"][-1]
        names.remove("manifest.json.damaged")
    assert (names, shards, manifest, log) == ref
    again = ds.build_dataset(out, objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    assert again["computed"] == [] and again["repaired"] == []
    ds.load_dataset(out)


def test_a_lost_manifest_with_shards_of_other_parameters_is_refused_without_deleting_anything(small, tmp_path):
    import shutil

    out = tmp_path / "lost"
    shutil.copytree(small, out)
    (out / "manifest.json").write_text("{")
    (out / "log.jsonl").unlink()
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(ds.OtherParametersError, match="shard-00000.npz.*other parameters.*manifest.json is damaged"):
        ds.build_dataset(out, objects=3, seed=7, scheduler="synchronous", progress=False, **dict(TINY, repeats=3))
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    summary = ds.build_dataset(out, objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    assert summary["computed"] == [] and sorted(summary["kept"]) == [f"shard-{i:05d}.npz" for i in range(3)]


# ----------------------------------------------------------------------------- software fingerprint (issue 28)
def _other_software(out, drop=False):
    """Pretend the dataset in ``out`` was built by other software: gradelib/sim/engine.py and numpy differ."""
    m = json.loads((out / "manifest.json").read_text())
    if drop:
        del m["software"]
    else:
        m["software"]["modules"]["gradelib/sim/engine.py"] = "0" * 64
        m["software"]["versions"]["numpy"] = "2.1.0"
        m["software"]["digest"] = "f" * 64
    (out / "manifest.json").write_text(json.dumps(m, indent=1, sort_keys=True) + "\n")


def test_the_manifest_records_the_software_fingerprint(small):
    m = json.loads((small / "manifest.json").read_text())
    software = m["software"]
    assert set(software) == {"digest", "modules", "data", "versions"}
    assert set(software["modules"]) == {f"gradelib/{n}.py" for n in (
        "closure", "geometry", "metrics", "planning", "shipped_data", "socp", "validation",
        *(f"grasp_dataset/{m}" for m in ("__init__", "build", "objects", "shard", "store")),
        *(f"sim/{m}" for m in ("__init__", "engine", "scene", "study", "trial")),  # a submodule brings its package's __init__
        *(f"stats/{m}" for m in ("__init__", "_common", "auc", "intervals", "paired", "ranks")))}  # sim computes its statistics there
    assert software["modules"]["gradelib/sim/engine.py"] == ds.store._sha256(ROOT / "gradelib" / "sim" / "engine.py")
    assert software["data"]["lab/pawn.ply"] == ds.store._sha256(ROOT / "data" / "lab" / "pawn.ply")
    assert software["versions"]["numpy"] == np.__version__ and software["versions"]["mujoco"]
    assert {"scipy", "trimesh", "coacd", "python", "zlib"} <= set(software["versions"])
    assert software == ds.store._software() and "other_software" not in m
    assert all("software" not in r for r in m["done"].values())


def test_the_fingerprint_covers_every_gradelib_module_a_shard_imports(tmp_path):
    """Compute shards in a fresh process (a gear: the procedural meshing; the lab nozzle: the scans, their committed
    parts, the lazily imported modules): each gradelib module it imported is fingerprinted."""
    code = ("import sys, json; from gradelib import grasp_dataset as ds\n"
            "p, _ = ds.build._parameters(1, 1, 1, 0, 0.5, 10.0, 0.002, 0.05, 0.2, 5, 0.0, 1)\n"
            "specs = ds.make_objects(2, kinds=('gear', 'lab_nozzle'))\n"
            "[ds.shard._compute_shard(i, [s], p, 'x') for i, s in enumerate(specs)]\n"
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('gradelib.'))))")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    imported = {m.split(".", 1)[1] for m in json.loads(run.stdout)}
    assert imported and imported <= set(ds.store._shard_modules()), imported - set(ds.store._shard_modules())


def test_resuming_under_another_fingerprint_is_refused_naming_the_changes_or_allowed_and_recorded(small, tmp_path):
    import shutil

    out = tmp_path / "other"
    shutil.copytree(small, out)
    _other_software(out)
    (out / "shard-00001.npz").unlink()  # to be computed again: under this software
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    build = dict(objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    with pytest.raises(ds.OtherSoftwareError, match="another software fingerprint") as info:
        ds.build_dataset(out, **build)
    assert isinstance(info.value, ds.OtherParametersError)  # benchmarks/gqcnn.py rebuilds its cache on it
    assert info.value.changes == ["module gradelib/sim/engine.py changed", f"numpy 2.1.0 -> {np.__version__}"]
    assert "module gradelib/sim/engine.py changed; numpy 2.1.0 -> " in str(info.value) and "allow_other_fingerprint" in str(info.value)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # nothing written
    summary = ds.build_dataset(out, allow_other_fingerprint=True, **build)
    assert summary["computed"] == ["shard-00001.npz"]
    m = json.loads((out / "manifest.json").read_text())
    (entry,) = m["other_software"]
    assert entry["digest"] == ds.store._software()["digest"] == summary["software"] and entry["runs"] == [2]
    assert entry["shards"] == ["shard-00001.npz"] and entry["changes"] == info.value.changes
    assert entry["modules"] == ds.store._software()["modules"] and m["software"]["digest"] == "f" * 64
    assert m["done"]["shard-00001.npz"]["software"] == entry["digest"] and "software" not in m["done"]["shard-00000.npz"]
    log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    assert [e["software"] for e in log if e["shard"] == "shard-00001.npz"] == [entry["digest"]]
    with pytest.raises(ds.OtherSoftwareError, match="already mixes fingerprints"):  # the flag on every resume of a mix
        ds.build_dataset(out, **build)
    again = ds.build_dataset(out, allow_other_fingerprint=True, **build)
    assert again["computed"] == [] and json.loads((out / "manifest.json").read_text())["other_software"][0]["runs"] == [2, 3]
    ds.load_dataset(out)


def test_a_manifest_written_before_the_fingerprint_gets_a_clear_message(small, tmp_path):
    import shutil

    out = tmp_path / "old"
    shutil.copytree(small, out)
    _other_software(out, drop=True)
    build = dict(objects=3, seed=7, scheduler="synchronous", progress=False, **TINY)
    with pytest.raises(ds.OtherSoftwareError, match="written before gradelib recorded a build's software fingerprint.*"
                                                    "allow_other_fingerprint=True"):
        ds.build_dataset(out, **build)
    ds.load_dataset(out)  # reading needs no fingerprint
    assert ds.build_dataset(out, allow_other_fingerprint=True, **build)["computed"] == []
    m = json.loads((out / "manifest.json").read_text())
    assert m["software"]["digest"] is None and m["other_software"][0]["digest"] == ds.store._software()["digest"]


def test_the_cli_refuses_another_fingerprint_and_allows_it_with_the_flag(small, tmp_path):
    import shutil

    out = tmp_path / "cli"
    shutil.copytree(small, out)
    _other_software(out)
    rc, stdout, err = _run(_small_cli(out))
    assert rc == 2 and stdout == "" and "error: " in err and "module gradelib/sim/engine.py changed" in err
    assert "--allow-other-fingerprint" in err
    rc, stdout, err = _run(_small_cli(out, "--allow-other-fingerprint"))
    assert rc == 0 and "computed 0, kept 3" in stdout, err[-2000:]


def test_dask_workers_of_other_software_are_refused(cluster, tmp_path, monkeypatch):
    """This process fingerprints one more distribution than the workers do: they run 'other software'."""
    monkeypatch.setattr(ds.store, "SOFTWARE_DISTRIBUTIONS", ds.SOFTWARE_DISTRIBUTIONS + ("pytest",))
    with pytest.raises(ds.OtherSoftwareError, match=r"Dask worker tcp://\S+ runs other software than this process "
                                                    r"\(pytest [\d.]+ -> absent\)"):
        ds.build_dataset(tmp_path / "w", objects=1, seed=7, scheduler=cluster, progress=False, **TINY)
    assert not list((tmp_path / "w").glob("shard-*"))
