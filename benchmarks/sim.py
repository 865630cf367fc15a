"""Simulated grasp trials (MuJoCo): speed, metric AUCs against simulated outcomes, the reality gap,
and the lab's real lifts beside their simulation.

Baselines: for speed, real time (a real-time factor of 1: one simulated second per wall second)
and MuJoCo's default solver settings on the same trials; for the metrics, the constant predictor
(ROC AUC 0.5). The lab comparison uses the shipped lab data (``data/lab/``) and the convex parts of
its meshes committed in ``data/convex_parts.npz``.

The approach (issue 15): the lab's straight approach from a pre-grasp waypoint
(``run_trial(..., approach=APPROACH)``) is compared with the open gripper placed at the grasp
pose, trial by trial (outcome kinds and successes changed) and by the Spearman correlation of the
lab's simulated and real counts before and after; the throughput is measured with it too.

    python benchmarks/sim.py            # full run (about 8 minutes), results/sim.{json,md}
    python benchmarks/sim.py --smoke    # a minute or two
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import sim  # noqa: E402

BASELINE = ("real time (real-time factor 1), one process, and MuJoCo's default settings for speed; "
            "constant predictor (AUC 0.5) and the object oracle for metrics")
OBJECTS = ("pawn", "nozzle", "gear", "box", "cylinder")
APPROACH = 0.10  # m back from the grasp pose (the lab's waypoint distance is not recorded), at sim.APPROACH_SPEED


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
            row[label] = {"ms_per_trial": 1000 * wall, "real_time_factor": np.mean([t.seconds for t in trials]) / wall}
        row["tuned_cost_vs_defaults"] = row["tuned"]["ms_per_trial"] / row["mujoco_defaults"]["ms_per_trial"]
        out[name] = row
    return out


_OBJECTS = {}


def _trial(job):
    name, pose, approach = job
    if name not in _OBJECTS:
        _OBJECTS[name] = sim.sim_object(name, mass=0.25)
    return sim.run_trial(_OBJECTS[name], pose, approach=approach).reason


def throughput(rows, workers, approach=0.0):
    """Trials per second over the study's grasps with 1 process and with ``workers`` processes."""
    from concurrent.futures import ProcessPoolExecutor

    jobs = [(r["object"], r["pose"], approach) for r in rows]
    for job in jobs[:: max(1, len(jobs) // 5)]:
        _trial(job)  # warm the object and model caches of this process
    start = time.perf_counter()
    serial = [_trial(j) for j in jobs]
    one = len(jobs) / (time.perf_counter() - start)
    with ProcessPoolExecutor(workers) as pool:
        list(pool.map(_trial, jobs[: 2 * workers]))  # start the workers and warm their caches
        start = time.perf_counter()
        parallel = list(pool.map(_trial, jobs, chunksize=4))
        many = len(jobs) / (time.perf_counter() - start)
    assert parallel == serial, "trials must not depend on the process that runs them"
    return {"trials_per_second_1_process": one, f"trials_per_second_{workers}_processes": many, "speedup": many / one}


ABLATION_MUS = (0.22, 0.25, 0.27, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)


def ablation():
    """The centred bar under MuJoCo's defaults, the tuned settings, and each one setting changed."""
    bar = sim.bar()
    centre = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])
    T, D = sim.TUNED, sim.MUJOCO_DEFAULTS
    variants = {"tuned": T, "mujoco_defaults": D}
    for field in ("cone", "impratio", "condim", "multiccd", "integrator", "noslip_iterations"):
        variants[f"defaults + tuned {field}"] = dataclasses.replace(D, **{field: getattr(T, field)})
        variants[f"tuned + default {field}"] = dataclasses.replace(T, **{field: getattr(D, field)})
    out = {}
    for label, settings in variants.items():
        trials = [sim.run_trial(bar, centre, friction=mu, settings=settings) for mu in ABLATION_MUS]
        lifted = [t.success for t in trials]
        out[label] = {"lowest_lifting_mu": next((mu for mu, ok in zip(ABLATION_MUS, lifted) if ok), None),
                      "drops_above_it": sum(1 for i, ok in enumerate(lifted) if not ok and any(lifted[:i])),
                      "slip_mm_mu_0.5": 1000 * trials[ABLATION_MUS.index(0.5)].slip,
                      "slip_mm_mu_1": 1000 * trials[ABLATION_MUS.index(1.0)].slip,
                      "max_slip_mm_when_lifted": 1000 * max((t.slip for t in trials if t.success), default=float("nan"))}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    objects = ("box", "cylinder") if args.smoke else OBJECTS
    count, repeats = (3, 2) if args.smoke else (20, 5)

    bar = sim.bar()
    centre = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])
    # bisection to 0.0005: the two hand calculations are 0.0086 apart (it assumes monotone success: not so for the defaults)
    thresholds = {"hand_calculation_static": 0.5 * 9.81 / 20, "hand_calculation_lifting": 0.5 * 9.81 / 20 * (1 + np.pi**2 / 2 * 0.1 / 1.44 / 9.81),
                  "tuned": sim.friction_threshold(bar, centre, tol=0.0005),
                  "tuned_slip_at_most_1mm": sim.friction_threshold(bar, centre, tol=0.0005, slip_limit=0.001)}

    timing = speed(objects, 4 if args.smoke else 10)
    settings_table = ablation()
    start = time.perf_counter()
    rows = sim.grasp_study(objects, count=count, repeats=repeats, samples=100 if args.smoke else 500)
    study_seconds = time.perf_counter() - start
    trials = sum(len(r["outcomes"]) for r in rows)
    parallel = throughput(rows, 2)
    parallel_approach = throughput(rows, 2, approach=APPROACH)
    load = os.getloadavg()
    _, approach_reasons = sim.rerun(rows, repeats=repeats, approach=APPROACH, reasons=True)
    pairs = [(a, b) for r, w in zip(rows, approach_reasons) for a, b in zip(r["reasons"], w)]
    study_approach = {"trials": len(pairs), "outcome_kind_changed": sum(a != b for a, b in pairs),
                      "success_changed": sum((a == "lifted") != (b == "lifted") for a, b in pairs),
                      "approach_collisions": sum(b == "approach_collision" for _, b in pairs)}
    resamples = 200 if args.smoke else 2000
    aucs = sim.metric_aucs(rows, list(sim.METRICS) + [sim.OBJECT_BASELINE], resamples=resamples)
    within = sim.metric_aucs(rows, resamples=resamples, within_object=True)
    per_object = sim.per_object_aucs(rows, resamples=resamples)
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
        s_parts = np.array([r["successes"] for r in concave])  # the study itself
        s_hull = sim.rerun(concave, repeats=repeats, decompose=False)
        gap["hull_vs_parts"] = {"parts_success_rate": float(s_parts.mean() / repeats),
                                "hull_success_rate": float(s_hull.mean() / repeats),
                                "grasps_whose_count_differs": int(np.sum(s_parts != s_hull)), "grasps": len(concave)}

    lab = None
    lab_repeats = 1 if args.smoke else 5  # the smoke run exercises the lab comparison with one trial per grasp
    if lab_repeats:  # always: 5 trials per grasp in a full run, 1 in a smoke run
        variants = [(tip, force) for tip in ("sphere", "pad") for force in (10.0, 30.0)]
        runs = {v: sim.lab_trials(gripper=sim.Gripper(tip=v[0]), grip_force=v[1], repeats=lab_repeats) for v in variants}
        real = [x["real"] for x in runs[variants[0]]]
        counts = [[x["sim"] for x in runs[v]] for v in variants]
        agree = sim.rank_agreement(real, counts, resamples=2000, permutations=20000)
        lab = {"real": real, "grasps": [f"{x['object']} {x['grasp']}" for x in runs[variants[0]]]}
        for (tip, force), c, a in zip(variants, counts, agree):
            lab[f"{tip}_{force:.0f}N"] = {"sim": c, **a}
        start = time.perf_counter()
        with_approach = {v: sim.lab_trials(gripper=sim.Gripper(tip=v[0]), grip_force=v[1], approach=APPROACH, repeats=lab_repeats)
                         for v in variants}
        lab_approach_seconds = time.perf_counter() - start
        counts_after = [[x["sim"] for x in with_approach[v]] for v in variants]
        both = sim.rank_agreement(real, counts + counts_after, resamples=2000, permutations=20000)  # family: all eight
        lab_approach = {}
        for i, (tip, force) in enumerate(variants):
            before = [x for r in runs[(tip, force)] for x in r["reasons"]]
            after = [x for r in with_approach[(tip, force)] for x in r["reasons"]]
            lab_approach[f"{tip}_{force:.0f}N"] = {
                "sim_before": counts[i], "sim_after": counts_after[i], "before": both[i], "after": both[len(variants) + i],
                "outcome_kind_changed": sum(a != b for a, b in zip(before, after)),
                "success_changed": sum((a == "lifted") != (b == "lifted") for a, b in zip(before, after)),
                "approach_collisions": after.count("approach_collision"),
                "largest_push_mm": 1000 * max(p for r in with_approach[(tip, force)] for p in r["push"]),
                "largest_turn_deg": float(np.degrees(max(t for r in with_approach[(tip, force)] for t in r["turn"])))}
        lab["approach"] = lab_approach
        lab["approach_seconds"] = lab_approach_seconds
        lab["repeats"] = lab_repeats

    lines = [f"# Simulated grasp trials (MuJoCo, {os.cpu_count()} cores)", "", f"Baseline: {BASELINE}.", "",
             "Bar (0.5 kg, 10 N per finger) friction threshold: hand calculation "
             f"{thresholds['hand_calculation_lifting']:.4f} with the lift's peak acceleration (static {thresholds['hand_calculation_static']:.4f}); "
             f"simulated (tuned, bisection to 0.0005) {thresholds['tuned']:.4f} when success allows 2 cm of slip (strictly between the two: "
             f"{thresholds['hand_calculation_static'] < thresholds['tuned'] < thresholds['hand_calculation_lifting']}), "
             f"{thresholds['tuned_slip_at_most_1mm']:.4f} when it allows 1 mm ({abs(thresholds['tuned_slip_at_most_1mm'] - thresholds['hand_calculation_lifting']):.4f} "
             "from the lifting value). "
             "MuJoCo's defaults: see the table (success is not monotone in friction there, so no bisection).", "",
             "Settings, one at a time (the bar at its centre, friction " + ", ".join(str(m) for m in ABLATION_MUS) + "):", "",
             "| settings | lowest friction that lifts | drops above it | slip at mu 0.5 (mm) | slip at mu 1 (mm) | worst slip when lifted (mm) |",
             "|---|---|---|---|---|---|"]
    for label, a in settings_table.items():
        lines.append(f"| {label} | {a['lowest_lifting_mu']} | {a['drops_above_it']} | {a['slip_mm_mu_0.5']:.2f} | "
                     f"{a['slip_mm_mu_1']:.2f} | {a['max_slip_mm_when_lifted']:.2f} |")
    lines += ["", "| object | ms per trial (tuned) | real-time factor | ms per trial (MuJoCo defaults) | tuned / defaults |", "|---|---|---|---|---|"]
    for name, t in timing.items():
        lines.append(f"| {name} | {t['tuned']['ms_per_trial']:.1f} | {t['tuned']['real_time_factor']:.0f} | "
                     f"{t['mujoco_defaults']['ms_per_trial']:.1f} | {t['tuned_cost_vs_defaults']:.2f} |")
    loaded = load[0] > 1.5
    lines += ["", f"Throughput on the study's grasps: {parallel['trials_per_second_1_process']:.1f} trials/s in one process, "
              f"{parallel['trials_per_second_2_processes']:.1f} trials/s in 2 processes ({parallel['speedup']:.2f}x; same outcomes). "
              f"With the approach ({100 * APPROACH:.0f} cm at {100 * sim.APPROACH_SPEED:.0f} cm/s): "
              f"{parallel_approach['trials_per_second_1_process']:.1f} trials/s in one process, "
              f"{parallel_approach['trials_per_second_2_processes']:.1f} in 2 ({parallel_approach['speedup']:.2f}x; same outcomes). "
              f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end of the "
              "throughput runs" + (": **timed under load** (other jobs share the cores), the rates are lower than on an idle machine."
                                   if loaded else "."),
              "", f"Approach on the study's trials: outcome kind changed in {study_approach['outcome_kind_changed']} of "
              f"{study_approach['trials']}, success in {study_approach['success_changed']}; approach collisions "
              f"{study_approach['approach_collisions']} (rule: sim.run_trial; table touched, object pushed > "
              f"{1000 * sim.APPROACH_PUSH:.0f} mm or turned > {np.degrees(sim.APPROACH_TURN):.0f} deg, or pressed with > "
              f"{sim.APPROACH_FORCE:.0f} x its weight over 10 ms).",
              "", f"Study: {len(rows)} grasps x {repeats} noisy repeats = {trials} trials in {study_seconds:.0f} s "
              f"(with the metrics), success rate {gap['sphere_tips']['success_rate']:.2f}.", "",
              "| metric | ROC AUC pooled (95% interval, bootstrap over grasps) | within objects | " + " | ".join(objects) + " |",
              "|---|---|---|" + "---|" * len(objects)]

    def cell(a):
        return f"{a['auc']:.2f} ({a['ci'][0]:.2f} - {a['ci'][1]:.2f})" if np.isfinite(a["auc"]) else "nan"

    for name, a in aucs.items():
        w = within.get(name)
        cells = " | ".join(cell(per_object[name][o]) for o in objects) if name in per_object else " | ".join("" for _ in objects)
        lines.append(f"| {name} | {a['auc']:.2f} ({a['ci'][0]:.2f} - {a['ci'][1]:.2f}) | "
                     + (f"{w['auc']:.2f} ({w['ci'][0]:.2f} - {w['ci'][1]:.2f})" if w else "--") + f" | {cells} |")
    lines += ["", f"`{sim.OBJECT_BASELINE}` is an oracle (it knows each object's success rate): pooled AUCs near it "
              "measure which object is grasped more than which grasp. Per-object intervals resample that object's grasps; "
              "the soft-finger metrics and the simulated fingertips share the torsional length metrics.PAD_GAMMA "
              f"({1000 * sim.Gripper().gamma(0.5):.2f} mm at friction 0.5)."]
    lines += ["", "| variant | success rate | without force closure | with force closure |", "|---|---|---|---|"]
    for label in ("sphere_tips", "flat_pads", "mujoco_defaults"):
        g = gap[label]
        lines.append(f"| {label} | {g['success_rate']:.2f} | {g['success_rate_without_force_closure']:.2f} | {g['success_rate_with_force_closure']:.2f} |")
    if "hull_vs_parts" in gap:
        h = gap["hull_vs_parts"]
        lines += ["", f"Convex hull instead of CoACD parts (pawn, nozzle, gear): success {h['hull_success_rate']:.2f} vs "
                  f"{h['parts_success_rate']:.2f}; {h['grasps_whose_count_differs']} of {h['grasps']} grasps change their success count."]
    if lab:
        lines += ["", "Lab grasps (data/lab/: 10 grasps x 5 real lifts on Baxter) "
                  f"simulated {lab_repeats} time(s) each at their recorded poses; "
                  "Spearman with a 95% bootstrap interval over grasps and permutation p-values (p_family: against the largest "
                  "of the four variants' correlations under each shuffle):", "",
                  "| model | successes (" + ", ".join(lab["grasps"]) + ") | total | Spearman vs real (95% interval) | p | p_family |",
                  "|---|---|---|---|---|---|", f"| real | {lab['real']} | {sum(lab['real'])} | | | |"]
        for label, v in lab.items():
            if label in ("real", "grasps"):
                continue
            if label in ("approach", "approach_seconds", "repeats"):
                continue
            lines.append(f"| {label} | {v['sim']} | {sum(v['sim'])} | {v['spearman']:.2f} ({v['ci'][0]:.2f} - {v['ci'][1]:.2f}) | "
                         f"{v['p']:.3f} | {v['p_family']:.3f} |")
        lines += ["", f"The same lab grasps with the approach ({100 * APPROACH:.0f} cm at {100 * sim.APPROACH_SPEED:.0f} cm/s, same seeds; "
                  f"{lab['approach_seconds']:.0f} s for the four variants). Spearman before and after with 95% bootstrap "
                  "intervals over grasps, p and p_family (family: the eight rows, four variants without and four with the approach):", "",
                  "| model | successes with approach | outcome kinds changed | successes changed | approach collisions | "
                  "largest push (mm) / turn (deg) | Spearman before (95%), p, p_family | Spearman after (95%), p, p_family |",
                  "|---|---|---|---|---|---|---|---|"]

        def rho(a):
            return f"{a['spearman']:.2f} ({a['ci'][0]:.2f} - {a['ci'][1]:.2f}), {a['p']:.3f}, {a['p_family']:.3f}"

        for label, v in lab["approach"].items():
            lines.append(f"| {label} | {v['sim_after']} | {v['outcome_kind_changed']} of {lab_repeats * len(lab['real'])} | {v['success_changed']} | "
                         f"{v['approach_collisions']} | {v['largest_push_mm']:.1f} / {v['largest_turn_deg']:.1f} | "
                         f"{rho(v['before'])} | {rho(v['after'])} |")
    markdown = "\n".join(lines) + "\n"
    path = write_results("sim", {"baseline": BASELINE, "bar_thresholds": thresholds, "speed": timing,
                                 "study": {"grasps": len(rows), "repeats": repeats, "seconds": study_seconds},
                                 "throughput": parallel, "throughput_with_approach": parallel_approach,
                                 "load_average": load, "approach": {"distance_m": APPROACH, "speed_m_per_s": sim.APPROACH_SPEED,
                                                                    "study": study_approach}, "settings_ablation": settings_table, "aucs": aucs,
                                 "aucs_within_object": within, "aucs_per_object": per_object, "reality_gap": gap, "lab": lab},
                         args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
