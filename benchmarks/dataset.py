"""Grasp dataset on Dask (gradelib.grasp_dataset): throughput with 1 and 2 worker processes, and the cost
model of a 10,000-object dataset from the measured rates.

Baseline: the same dataset (same objects, seed and parameters) built by a local Dask cluster of ONE
worker process; the ratio is the two-worker rate over it (goal >= 1.8 on 2 cores). Both builds must
give byte-identical shards (the same sha256 per shard): the script checks it. Each build's clock
starts after the cluster is up and its workers have imported the modules (cluster start-up is
reported separately); throughput = grasps written / that time. The full run alternates the two
builds twice and takes the best rate of each (other jobs on a shared machine come and go).
"Workers busy" is the shards' summed wall time inside the workers over workers x build time: the
share of the cluster's time spent computing rather than waiting for the scheduler or for the last
task (load from other jobs slows the tasks but does not lower it).

Cost model: every shard records its worker's CPU seconds per phase (candidates, with the object's
geometry; analytic metrics incl. robust force closure; simulated lifts). From the mean per object
of each kind and the kind mix of ``make_objects(10000)`` the script writes the core-hours of a
10,000-object dataset with the same parameters, split by phase, and the wall time on 2 cores and
on 64 cores at the measured 2-worker efficiency.

    python benchmarks/dataset.py            # full run (about 15 minutes on an idle 2-core machine)
    python benchmarks/dataset.py --smoke    # under a minute
    python benchmarks/dataset.py --render   # no builds: rewrite the summary and markdown from results/dataset.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, write_results  # noqa: E402

from gradelib import grasp_dataset as ds  # noqa: E402

BASELINE = "the same dataset built by a local Dask cluster of one worker process (same objects, seed, parameters)"
TARGET_OBJECTS = 10_000
PHASES = ("candidates", "metrics", "sims")


def _build(out, objects, workers, params):
    start = time.perf_counter()
    summary = ds.build_dataset(out, objects=objects, workers=workers, progress=False, **params)
    total = time.perf_counter() - start
    manifest = json.loads((Path(out) / "manifest.json").read_text())
    hashes = {k: v["sha256"] for k, v in manifest["done"].items()}
    return {"workers": workers, "grasps": summary["rows"], "shards": summary["shards"], "seconds": summary["seconds"],
            "startup_and_close_seconds": total - summary["seconds"], "grasps_per_s": summary["rows"] / summary["seconds"],
            "cpu": summary["cpu"], "cpu_per_grasp": sum(summary["cpu"].values()) / summary["rows"],
            "utilisation": summary["task_seconds"] / (workers * summary["seconds"])}, hashes


def _cost_model(costs, target):
    """Core-hours for ``target`` objects of make_objects' mix, from the CPU seconds per object of each kind."""
    mix = {}
    for spec in ds.make_objects(target):
        mix[spec.kind] = mix.get(spec.kind, 0) + 1
    per_kind = {}
    for kind, n in mix.items():
        if kind not in costs["cpu"]:
            raise RuntimeError(f"no measured object of kind {kind}: build more objects")
        measured = costs["objects"][kind]
        per_kind[kind] = {ph: costs["cpu"][kind][ph] / measured for ph in PHASES}
    hours = {ph: sum(mix[k] * per_kind[k][ph] for k in mix) / 3600 for ph in PHASES}
    grasps = sum(mix[k] * costs["grasps"][k] / costs["objects"][k] for k in mix)
    return {"objects": target, "mix": mix, "cpu_seconds_per_object": per_kind, "core_hours": hours,
            "core_hours_total": sum(hours.values()), "grasps_expected": grasps}


def measure(smoke: bool) -> dict:
    """Build the dataset with 1 and 2 workers (alternating rounds); the raw measurements."""
    if smoke:
        objects, rounds, params = 8, 1, dict(grasps_per_object=1, repeats=1, robust_samples=20, seed=0)  # every kind once
    else:
        objects, rounds, params = 24, 2, dict(grasps_per_object=10, repeats=5, robust_samples=500, seed=0)
    runs, hashes = [], []
    with tempfile.TemporaryDirectory(prefix="dataset-bench-") as tmp:
        for r in range(rounds):  # alternate 1 and 2 workers; the best of each (load on a shared machine varies)
            for workers in (1, 2):
                run, h = _build(Path(tmp) / f"w{workers}-{r}", objects, workers, params)
                run["round"] = r
                runs.append(run)
                hashes.append(h)
                print(f"round {r}, {workers} worker(s): {run['grasps']} grasps in {run['seconds']:.1f} s = "
                      f"{run['grasps_per_s']:.2f} grasps/s", flush=True)
        costs = ds.dataset_costs(Path(tmp) / "w1-0")
    identical = all(h == hashes[0] for h in hashes)
    if not identical:
        raise SystemExit("the 1- and 2-worker datasets differ: determinism broken")
    return {"smoke": smoke, "objects": objects, "parameters": params, "load_average": list(os.getloadavg()),
            "runs": runs, "identical_shards": identical, "measured_costs": costs}


def summarise(raw: dict) -> dict:
    """The results payload: the raw measurements plus the ratios and the cost model derived from them."""
    runs, load = raw["runs"], raw["load_average"]
    best = {w: max(run["grasps_per_s"] for run in runs if run["workers"] == w) for w in (1, 2)}
    ratio = best[2] / best[1]
    # what the ratio would be without other jobs: 2 x how busy the two workers were x how much CPU a
    # grasp took with one worker over with two (contention for memory or caches shows there, not load)
    cpu1 = min(run["cpu_per_grasp"] for run in runs if run["workers"] == 1)
    cpu2 = min(run["cpu_per_grasp"] for run in runs if run["workers"] == 2)
    busy2 = max(run["utilisation"] for run in runs if run["workers"] == 2)
    projected = 2 * busy2 * cpu1 / cpu2
    loaded = load[0] > 1.5
    efficiency = (projected if loaded else ratio) / 2  # per core, for the wall-time estimates
    model = _cost_model(raw["measured_costs"], TARGET_OBJECTS)
    share = {ph: model["core_hours"][ph] / model["core_hours_total"] for ph in PHASES}
    return {"baseline": BASELINE, **raw, "loaded": loaded, "best_grasps_per_s": {str(k): v for k, v in best.items()},
            "speedup_2_over_1": ratio, "projected_idle_speedup": projected, "cpu_per_grasp": {"1": cpu1, "2": cpu2},
            "busy_2_workers": busy2, "goal_speedup": 1.8, "goal_met": ratio >= 1.8, "cost_model": model,
            "phase_share": share, "efficiency_per_core": efficiency,
            "efficiency_source": "projected (machine loaded)" if loaded else "measured",
            "wall_hours_2_cores": model["core_hours_total"] / (2 * efficiency),
            "wall_hours_64_cores": model["core_hours_total"] / (64 * efficiency)}


def render(res: dict) -> str:
    """The results as markdown."""
    params, load, runs, model, costs = res["parameters"], res["load_average"], res["runs"], res["cost_model"], res["measured_costs"]
    best, ratio = res["best_grasps_per_s"], res["speedup_2_over_1"]
    lines = [
        "# Grasp dataset on Dask (gradelib.grasp_dataset)", "",
        f"Baseline: {BASELINE}. {res['objects']} objects of `make_objects` (seed {params['seed']}), "
        f"{params['grasps_per_object']} candidates asked per object, {params['repeats']} simulated lifts per grasp, "
        f"{params['robust_samples']} robust-force-closure samples; one object per shard.", "",
        f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end"
        + (": **timed under load** (other jobs share the cores): the rates and their ratio are not the idle "
           "machine's (each build got another share of the cores)." if res["loaded"] else "."), "",
        "| round | workers | grasps | compute s | grasps/s | workers busy | start-up + close s |",
        "|---|---|---|---|---|---|---|"]
    for run in runs:
        lines.append(f"| {run['round']} | {run['workers']} | {run['grasps']} | {run['seconds']:.1f} | "
                     f"{run['grasps_per_s']:.2f} | {100 * run['utilisation']:.0f}% | {run['startup_and_close_seconds']:.1f} |")
    cpu = res["cpu_per_grasp"]
    lines += ["", f"Best rate of each: {best['1']:.2f} grasps/s with one worker, {best['2']:.2f} with two: "
              f"**{ratio:.2f}x** (goal 1.8x: {'met' if res['goal_met'] else 'not met'}). "
              f"Shards byte-identical across all {len(runs)} builds: {res['identical_shards']}.", "",
              f"Load-independent check: the two workers were busy {100 * res['busy_2_workers']:.0f}% of their build, "
              f"and a grasp took {cpu['1']:.3f} CPU s with one worker and {cpu['2']:.3f} with two; 2 x busy x that "
              f"ratio = **{res['projected_idle_speedup']:.2f}x**, the ratio to expect on an idle machine (a model, "
              "not a measurement)." + (" The machine was idle here: the measured ratio above is the one to quote."
                                       if not res["loaded"] else ""), "",
              f"## Cost model: {TARGET_OBJECTS:,} objects", "",
              f"Kind mix of `make_objects({TARGET_OBJECTS})`: " + ", ".join(f"{k} {n}" for k, n in model["mix"].items())
              + f"; about {model['grasps_expected']:,.0f} grasps at the measured candidates per object. Worker CPU "
              "seconds per object, measured on the first one-worker build:", "",
              "| kind | objects measured | candidates s | metrics s | sims s |", "|---|---|---|---|---|"]
    for kind, per in model["cpu_seconds_per_object"].items():
        lines.append(f"| {kind} | {costs['objects'][kind]} | " + " | ".join(f"{per[ph]:.2f}" for ph in PHASES) + " |")
    lines += ["", "| phase | core-hours | share |", "|---|---|---|"]
    for ph in PHASES:
        lines.append(f"| {ph} | {model['core_hours'][ph]:.1f} | {100 * res['phase_share'][ph]:.0f}% |")
    lines += [f"| total | {model['core_hours_total']:.1f} | 100% |", "",
              f"Wall time at the {res['efficiency_source']} two-worker efficiency "
              f"({100 * res['efficiency_per_core']:.0f}% per core): {res['wall_hours_2_cores']:.1f} h on 2 cores, "
              f"{res['wall_hours_64_cores']:.2f} h on 64 cores (if that efficiency holds). CPU seconds are the "
              "workers' own (time.process_time), so other jobs inflate them less than wall times. "
              f"Objects measured: {sum(costs['objects'].values())}"
              + (" (one per kind in a smoke run: the model is rough there)." if res["smoke"] else "."), ""]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a few seconds: tiny dataset")
    parser.add_argument("--render", action="store_true",
                        help="no builds: recompute the summary and markdown from the raw measurements in the results json")
    args = parser.parse_args(argv)
    if args.render:
        stem = "dataset.smoke" if args.smoke else "dataset"
        saved = json.loads((RESULTS / f"{stem}.json").read_text())
        raw = {k: saved[k] for k in ("smoke", "objects", "parameters", "load_average", "runs", "identical_shards",
                                     "measured_costs")}
    else:
        raw = measure(args.smoke)
    res = summarise(raw)
    write_results("dataset", res, args.smoke, render(res))
    print(f"2/1 workers: {res['speedup_2_over_1']:.2f}x (projected idle {res['projected_idle_speedup']:.2f}x); "
          f"10,000 objects: {res['cost_model']['core_hours_total']:.1f} core-hours", flush=True)


if __name__ == "__main__":
    main()
