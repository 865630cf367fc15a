"""Simulated grasp trials (MuJoCo): speed, metric AUCs against simulated outcomes, the reality gap,
and the lab's real lifts beside their simulation.

Baselines: for speed, real time (a real-time factor of 1: one simulated second per wall second)
and MuJoCo's default solver settings on the same trials; for the metrics, the constant predictor
(ROC AUC 0.5). The lab comparison runs only when ``../shared/data`` holds the lab files (the first
run decomposes the scanned meshes with CoACD, about 2.5 minutes, then reads the cache).

    python benchmarks/sim.py            # full run (a few minutes), results/sim.{json,md}
    python benchmarks/sim.py --smoke    # seconds
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import sim  # noqa: E402

BASELINE = "real time (real-time factor 1) and MuJoCo's default settings for speed; constant predictor (AUC 0.5) for metrics"
DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
OBJECTS = ("pawn", "nozzle", "gear", "box", "cylinder")


def speed(objects, count):
    """Wall time per trial (tuned and MuJoCo defaults) and the real-time factor, per object."""
    out = {}
    for name in objects:
        obj = sim.sim_object(name, mass=0.25)
        poses = sim.candidate_grasps(obj, count, seed=0)["poses"]
        row = {}
        for label, settings in (("tuned", sim.TUNED), ("mujoco_defaults", sim.MUJOCO_DEFAULTS)):
            sim.run_trial(obj, poses[0], settings=settings)  # compile the model outside the timing
            start = time.perf_counter()
            trials = [sim.run_trial(obj, X, settings=settings) for X in poses]
            wall = (time.perf_counter() - start) / len(poses)
            simulated = np.mean([t.seconds for t in trials])
            row[label] = {"ms_per_trial": 1000 * wall, "real_time_factor": simulated / wall}
        row["tuned_cost_vs_defaults"] = row["tuned"]["ms_per_trial"] / row["mujoco_defaults"]["ms_per_trial"]
        out[name] = row
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    objects = ("box", "cylinder") if args.smoke else OBJECTS
    count, repeats = (3, 2) if args.smoke else (20, 5)

    bar = sim.bar()
    centre = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])
    thresholds = {"hand_calculation_static": 0.5 * 9.81 / 20, "hand_calculation_lifting": 0.5 * 9.81 / 20 * (1 + np.pi**2 / 2 * 0.1 / 1.44 / 9.81),
                  "tuned": sim.friction_threshold(bar, centre),
                  "mujoco_defaults": sim.friction_threshold(bar, centre, settings=sim.MUJOCO_DEFAULTS)}

    timing = speed(objects, 4 if args.smoke else 10)
    start = time.perf_counter()
    rows = sim.grasp_study(objects, count=count, repeats=repeats, samples=100 if args.smoke else 500)
    study_seconds = time.perf_counter() - start
    trials = sum(len(r["outcomes"]) for r in rows)
    aucs = sim.metric_aucs(rows, resamples=200 if args.smoke else 2000)
    fc = np.array([r["force_closure"] for r in rows]) > 0

    def rate(successes):
        return float(successes.sum() / (repeats * len(successes))) if len(successes) else float("nan")

    gap = {}
    for label, kwargs in (("sphere_tips", {}), ("flat_pads", {"gripper": sim.Gripper(tip="pad")}),
                          ("mujoco_defaults", {"settings": sim.MUJOCO_DEFAULTS})):
        s = sim.rerun(rows, repeats=repeats, **kwargs)
        gap[label] = {"success_rate": rate(s), "success_rate_without_force_closure": rate(s[~fc]),
                      "success_rate_with_force_closure": rate(s[fc])}
    concave = [r for r in rows if r["object"] in ("pawn", "nozzle", "gear")]
    if concave:
        s_parts = sim.rerun(concave, repeats=repeats)
        s_hull = sim.rerun(concave, repeats=repeats, decompose=False)
        gap["hull_vs_parts"] = {"parts_success_rate": float(s_parts.mean() / repeats),
                                "hull_success_rate": float(s_hull.mean() / repeats),
                                "grasps_whose_count_differs": int(np.sum(s_parts != s_hull)), "grasps": len(concave)}

    lab = None
    if not args.smoke and (DATA / "pawn.npz").is_file():
        from scipy.stats import spearmanr

        lab = {}
        for tip in ("sphere", "pad"):
            for force in (10.0, 30.0):
                r = sim.lab_trials(DATA, gripper=sim.Gripper(tip=tip), grip_force=force)
                real, simulated = [x["real"] for x in r], [x["sim"] for x in r]
                lab[f"{tip}_{force:.0f}N"] = {"sim": simulated, "real": real, "spearman": float(spearmanr(real, simulated).statistic)}

    lines = ["# Simulated grasp trials (MuJoCo, 2 cores)", "", f"Baseline: {BASELINE}.", "",
             f"Bar (0.5 kg, 10 N per finger) friction threshold: hand calculation {thresholds['hand_calculation_static']:.3f} at rest, "
             f"{thresholds['hand_calculation_lifting']:.3f} with the lift's peak acceleration; simulated (tuned) {thresholds['tuned']:.3f}; "
             f"MuJoCo defaults: {'none up to 3' if thresholds['mujoco_defaults'] is None else round(thresholds['mujoco_defaults'], 3)}.", "",
             "| object | ms per trial (tuned) | real-time factor | ms per trial (MuJoCo defaults) | tuned / defaults |", "|---|---|---|---|---|"]
    for name, t in timing.items():
        lines.append(f"| {name} | {t['tuned']['ms_per_trial']:.1f} | {t['tuned']['real_time_factor']:.0f} | "
                     f"{t['mujoco_defaults']['ms_per_trial']:.1f} | {t['tuned_cost_vs_defaults']:.2f} |")
    lines += ["", f"Study: {len(rows)} grasps x {repeats} noisy repeats = {trials} trials in {study_seconds:.0f} s "
              f"(with the metrics), success rate {gap['sphere_tips']['success_rate']:.2f}.", "",
              "| metric | ROC AUC | 95% interval (bootstrap over grasps) |", "|---|---|---|"]
    for name, a in aucs.items():
        lines.append(f"| {name} | {a['auc']:.2f} | {a['ci'][0]:.2f} - {a['ci'][1]:.2f} |")
    lines += ["", "| variant | success rate | without force closure | with force closure |", "|---|---|---|---|"]
    for label in ("sphere_tips", "flat_pads", "mujoco_defaults"):
        g = gap[label]
        lines.append(f"| {label} | {g['success_rate']:.2f} | {g['success_rate_without_force_closure']:.2f} | {g['success_rate_with_force_closure']:.2f} |")
    if "hull_vs_parts" in gap:
        h = gap["hull_vs_parts"]
        lines += ["", f"Convex hull instead of CoACD parts (pawn, nozzle, gear): success {h['hull_success_rate']:.2f} vs "
                  f"{h['parts_success_rate']:.2f}; {h['grasps_whose_count_differs']} of {h['grasps']} grasps change their success count."]
    if lab:
        lines += ["", "Lab grasps (10 grasps x 5 real lifts on Baxter) simulated 5 times each:", "",
                  "| model | simulated successes | Spearman vs real successes |", "|---|---|---|"]
        for label, v in lab.items():
            lines.append(f"| {label} | {v['sim']} | {v['spearman']:.2f} |")
        lines.append(f"| real | {next(iter(lab.values()))['real']} | |")
    markdown = "\n".join(lines) + "\n"
    path = write_results("sim", {"baseline": BASELINE, "bar_thresholds": thresholds, "speed": timing,
                                 "study": {"grasps": len(rows), "repeats": repeats, "seconds": study_seconds},
                                 "aucs": aucs, "reality_gap": gap, "lab": lab}, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
