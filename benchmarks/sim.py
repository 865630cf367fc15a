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

Speed (issue 17): the study's grasps stepped by the reference (``method="step"``, Python per step),
natively (``mujoco.rollout``) and by ``method="fast"`` (native, stopped once the outcome is fixed) on
one and on two threads, with and without the approach: every trial identical field for field on the
reference and native paths, the same success and outcome kind on the fast path; the same identity on
all of the study's trials (with and without the approach) against the native path; a per-phase table
of where a trial spends its time (placement, settle or approach, close, squeeze, lift, hold,
read-back; MuJoCo's own step timer against Python); and the levers that change the physics (the
object meeting the table through its convex hull, MuJoCo's sleeping islands), measured by how many
of the study's outcome kinds they change.

    python benchmarks/sim.py            # full run (several minutes), results/sim.{json,md}
    python benchmarks/sim.py --smoke    # a minute or two
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import sim, stats  # noqa: E402

WORKERS = 2  # native threads (the machine's cores)
TARGET = 50.0  # trials/s on two cores (issue 17)
BASELINE = ("real time (real-time factor 1), one process, and MuJoCo's default settings for speed; "
            "constant predictor (AUC 0.5) and the object oracle for metrics")
OBJECTS = ("pawn", "nozzle", "gear", "box", "cylinder")
APPROACH = 0.10  # m back from the grasp pose (the lab's waypoint distance is not recorded), at sim.APPROACH_SPEED


def speed(objects, count):
    """Wall time per trial, native stepping on one thread (tuned and MuJoCo defaults), and the real-time factor."""
    out = {}
    for name in objects:
        obj = sim.sim_object(name, mass=0.25)
        poses = sim.candidate_grasps(obj, count, seed=0)["poses"]
        row = {}
        for label, settings in (("tuned", sim.TUNED), ("mujoco_defaults", sim.MUJOCO_DEFAULTS)):
            sim.run_trial(obj, poses[0], settings=settings)  # compile the model outside the timing
            start = time.perf_counter()
            trials = [t for row_ in sim.run_trials(obj, poses, repeats=1, settings=settings, workers=1) for t in row_]
            wall = (time.perf_counter() - start) / len(poses)
            row[label] = {"ms_per_trial": 1000 * wall, "real_time_factor": np.mean([t.seconds for t in trials]) / wall}
        row["tuned_cost_vs_defaults"] = row["tuned"]["ms_per_trial"] / row["mujoco_defaults"]["ms_per_trial"]
        out[name] = row
    return out


PHASES = ("placement", "settle", "approach", "close", "squeeze", "lift", "hold", "read back")


def phase_times(rows, approach):
    """Where a trial's time goes, on one thread. The reference (``method="step"``) timed phase by
    phase: wall time and MuJoCo's own step timer (``mjTIMER_STEP``; the rest is Python). The native
    path: placement, the controls computed up front, ``mujoco.rollout`` and the read-back."""
    import mujoco

    step_timer = int(mujoco.mjtTimer.mjTIMER_STEP)
    objects, compile_s, copies = {}, [], []
    ref = {p: {"steps": 0, "wall": 0.0, "mujoco": 0.0} for p in PHASES}
    native = {"placement": 0.0, "controls": 0.0, "rollout": 0.0, "read back": 0.0}
    n = 0
    for r in rows:
        if r["object"] not in objects:
            objects[r["object"]] = sim.sim_object(r["object"], mass=0.25)
            sim.scene._MODELS.clear()
            start = time.perf_counter()
            model = sim.build_scene(objects[r["object"]])  # compiles the XML (then cached per object and settings)
            compile_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            for _ in range(20):
                copy.copy(model)
            copies.append((time.perf_counter() - start) / 20)
        obj = objects[r["object"]]
        start = time.perf_counter()
        plan = sim.engine._prepare(obj, r["pose"], sim.TrialSettings(approach=approach))
        placed = time.perf_counter() - start
        if isinstance(plan, sim.Trial):
            continue
        n += 1
        ref["placement"]["wall"] += placed
        clock = {"t": time.perf_counter(), "mj": 0.0}

        def mark(phase, plan=plan, clock=clock):
            now, mj = time.perf_counter(), plan.data.timer[step_timer].duration
            k = plan.pre if phase == "approach" else plan.steps[phase]
            ref[phase]["steps"] += k
            ref[phase]["wall"] += now - clock["t"]
            ref[phase]["mujoco"] += mj - clock["mj"]
            clock["t"], clock["mj"] = now, mj

        trial = sim.engine._stepped(plan, mark)
        ref["read back"]["wall"] += time.perf_counter() - clock["t"]
        start = time.perf_counter()
        plan = sim.engine._prepare(obj, r["pose"], sim.TrialSettings(approach=approach))
        native["placement"] += time.perf_counter() - start
        start = time.perf_counter()
        sim.engine._controls(plan)
        native["controls"] += time.perf_counter() - start
        start = time.perf_counter()
        init, states, sensors = sim.engine._native([plan], 1)  # computes the controls again, then steps
        native["rollout"] += time.perf_counter() - start
        start = time.perf_counter()
        again = sim.engine._finish(plan, init[0], states[0], sensors[0])
        native["read back"] += time.perf_counter() - start
        assert again is None or again == trial, "the native path must return the reference's trial"
    native["rollout"] -= native["controls"]

    def ms(s):
        return 1000 * s / max(n, 1)

    return {"trials": n,
            "reference": {p: {"steps_per_trial": v["steps"] / max(n, 1), "ms_per_trial": ms(v["wall"]),
                              "mujoco_ms_per_trial": ms(v["mujoco"]), "python_ms_per_trial": ms(v["wall"] - v["mujoco"])}
                          for p, v in ref.items()},
            "native": {p: ms(v) for p, v in native.items()},
            "compile_ms_per_object": 1000 * float(np.mean(compile_s)), "model_copy_ms": 1000 * float(np.mean(copies))}


def throughput(rows, workers, approach=0.0):
    """Trials per second over the study's grasps (one noise-free trial per grasp, each object's trials in
    one batch): the reference stepping (``method="step"``) on one thread, the native path and the fast
    path on one thread and on ``workers`` threads. Every trial must be the same on the reference and
    native paths, and have the same success and outcome kind on the fast path."""
    objects = {name: sim.sim_object(name, mass=0.25) for name in dict.fromkeys(r["object"] for r in rows)}
    groups = {name: np.array([r["pose"] for r in rows if r["object"] == name]) for name in objects}
    for name, obj in objects.items():
        sim.run_trial(obj, groups[name][0], approach=approach)  # compile and cache the models outside the timing
    out, trials = {}, {}
    for label, kwargs in (("reference_1_thread", dict(method="step", workers=1)), ("native_1_thread", dict(workers=1)),
                          (f"native_{workers}_threads", dict(workers=workers)), ("fast_1_thread", dict(workers=1, method="fast")),
                          (f"fast_{workers}_threads", dict(workers=workers, method="fast"))):
        start = time.perf_counter()
        trials[label] = [t for name, obj in objects.items()
                         for row in sim.run_trials(obj, groups[name], repeats=1, approach=approach, **kwargs) for t in row]
        out[label] = len(rows) / (time.perf_counter() - start)
    ref = trials["reference_1_thread"]
    assert trials["native_1_thread"] == ref and trials[f"native_{workers}_threads"] == ref, "native trials must be the reference's"
    for label in ("fast_1_thread", f"fast_{workers}_threads"):
        assert [(t.success, t.reason) for t in trials[label]] == [(t.success, t.reason) for t in ref], "fast: same outcomes"
    fast = trials[f"fast_{workers}_threads"]
    dt = sim.TUNED.timestep
    # every trial has the reference's outcome (asserted above); the others were stopped early
    out.update(trials=len(ref), fast_same_trial=sum(a == b for a, b in zip(fast, ref)),
               steps_per_trial_reference=float(np.mean([t.seconds for t in ref])) / dt,
               steps_per_trial_fast=float(np.mean([t.seconds for t in fast])) / dt)
    out["native_vs_reference"] = out["native_1_thread"] / out["reference_1_thread"]
    out["threads_speedup"] = out[f"native_{workers}_threads"] / out["native_1_thread"]
    out["fast_vs_native"] = out[f"fast_{workers}_threads"] / out[f"native_{workers}_threads"]
    out["fast_threads_speedup"] = out[f"fast_{workers}_threads"] / out["fast_1_thread"]
    out["total_vs_reference"] = out[f"fast_{workers}_threads"] / out["reference_1_thread"]
    return out


HULL_BITS = {"table": 'contype="2" conaffinity="0"', "finger": 'contype="1" conaffinity="3"', "hull": 'contype="0" conaffinity="2"'}


def _hull_table(xml, obj):
    """The scene with an object of several parts meeting the table through the convex hull of its parts
    (one geom, colliding with the table only; the parts collide with the gripper only)."""
    import trimesh

    if len(obj.parts) < 2:
        return xml
    hull = trimesh.convex.convex_hull(np.concatenate([v for v, _ in obj.parts]))
    fmt = sim.scene._fmt
    xml = xml.replace("</asset>", f'<mesh name="support" vertex="{fmt(hull.vertices)}" face="{fmt(hull.faces)}"/></asset>')
    xml = xml.replace('group="1" mass="0"/>', 'group="1" mass="0" contype="1" conaffinity="1"/>')
    first = '<geom name="obj0"'
    xml = xml.replace(first, f'<geom name="support" type="mesh" mesh="support" mass="0" group="3" {HULL_BITS["hull"]}/>{first}', 1)
    xml = xml.replace('solimp="0.95 0.99 0.001"/>', f'solimp="0.95 0.99 0.001" {HULL_BITS["finger"]}/>')
    return xml.replace('rgba="0.7 0.7 0.7 1"/>', f'rgba="0.7 0.7 0.7 1" {HULL_BITS["table"]}/>')


LEVERS = {"object meets the table through the convex hull of its parts": lambda xml, obj: _hull_table(xml, obj),
          "MuJoCo's sleeping islands (mjENBL_SLEEP)": lambda xml, obj: xml.replace("<flag multiccd", '<flag sleep="enable" multiccd')}


def physics_levers(rows, repeats, base):
    """Each lever that changes the model, on all of the study's trials (no approach, native stepping):
    how many outcome kinds it changes against the study's, and its speed against the tuned model
    (``base``: seconds of the same trials natively stepped on the tuned model, measured by the caller)."""
    original = sim.scene._scene_xml
    out = {}
    reference = [x for r in rows for x in r["reasons"]]
    for label, change in LEVERS.items():
        sim.scene._MODELS.clear()
        sim.scene._scene_xml = lambda obj, gripper, settings, tf, change=change: change(original(obj, gripper, settings, tf), obj)
        try:
            start = time.perf_counter()
            _, why = sim.rerun(rows, repeats=repeats, method="rollout", reasons=True)
            seconds = time.perf_counter() - start
        finally:
            sim.scene._scene_xml = original
            sim.scene._MODELS.clear()
        after = [x for w in why for x in w]
        out[label] = {"trials": len(after), "outcome_kind_changed": sum(a != b for a, b in zip(reference, after)),
                      "success_changed": sum((a == "lifted") != (b == "lifted") for a, b in zip(reference, after)),
                      "speed_vs_tuned": base / seconds}
    return out


ABLATION_MUS = (0.22, 0.25, 0.27, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)


def ablation(mus=ABLATION_MUS, fields=("cone", "impratio", "condim", "multiccd", "integrator", "noslip_iterations")):
    """The centred bar under MuJoCo's defaults, the tuned settings, and each one setting changed
    (each variant's frictions stepped together, natively: the reference's trials, slips included)."""
    bar = sim.bar()
    centre = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])
    T, D = sim.TUNED, sim.MUJOCO_DEFAULTS
    variants = {"tuned": T, "mujoco_defaults": D}
    for field in fields:
        variants[f"defaults + tuned {field}"] = dataclasses.replace(D, **{field: getattr(T, field)})
        variants[f"tuned + default {field}"] = dataclasses.replace(T, **{field: getattr(D, field)})
    out = {}
    for label, settings in variants.items():
        trials = sim.engine._run_jobs(bar, [(centre, sim.TrialSettings(friction=mu, settings=settings), None, 0) for mu in mus], WORKERS,
                                      "rollout")
        lifted = [t.success for t in trials]
        out[label] = {"lowest_lifting_mu": next((mu for mu, ok in zip(mus, lifted) if ok), None),
                      "drops_above_it": sum(1 for i, ok in enumerate(lifted) if not ok and any(lifted[:i])),
                      "slip_mm_mu_0.5": 1000 * trials[mus.index(0.5)].slip,
                      "slip_mm_mu_1": 1000 * trials[mus.index(1.0)].slip,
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
    mus = (0.25, 0.5, 1.0) if args.smoke else ABLATION_MUS  # the smoke run: two variants and three frictions
    settings_table = ablation(mus, ("cone",)) if args.smoke else ablation()
    start = time.perf_counter()
    rows = sim.grasp_study(objects, count=count, repeats=repeats, samples=100 if args.smoke else 500)
    study_seconds = time.perf_counter() - start
    trials = sum(len(r["outcomes"]) for r in rows)
    parallel = throughput(rows, WORKERS)
    parallel_approach = throughput(rows, WORKERS, approach=APPROACH)
    sample = rows[:2] if args.smoke else rows[::5]  # 4 grasps per object (2 grasps in a smoke run)
    phases = {"no approach": phase_times(sample, 0.0), f"approach {100 * APPROACH:.0f} cm": phase_times(sample, APPROACH)}
    load = os.getloadavg()
    _, approach_reasons = sim.rerun(rows, repeats=repeats, approach=APPROACH, reasons=True)
    # the fast path (the study and the rerun above) against the native one, bit for bit the reference's, on every trial
    start = time.perf_counter()  # also the tuned model's time for the levers below (the same trials, the same stepping)
    _, native_reasons = sim.rerun(rows, repeats=repeats, reasons=True, method="rollout")
    native_seconds = time.perf_counter() - start
    _, native_approach = sim.rerun(rows, repeats=repeats, approach=APPROACH, reasons=True, method="rollout")
    identity = {"trials": trials,
                "no_approach_same_kind": sum(a == b for r, w in zip(rows, native_reasons) for a, b in zip(r["reasons"], w)),
                "approach_same_kind": sum(a == b for u, w in zip(approach_reasons, native_approach) for a, b in zip(u, w))}
    levers = physics_levers(rows, repeats, native_seconds)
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
    study = np.array([r["successes"] for r in rows])  # the sphere tips: the study's own trials (rerun's seeds and model)
    for label, kwargs in (("sphere_tips", None), ("flat_pads", {"gripper": sim.Gripper(tip="pad")}),
                          ("mujoco_defaults", {"settings": sim.MUJOCO_DEFAULTS})):
        s = study if kwargs is None else sim.rerun(rows, repeats=repeats, **kwargs)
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
        # the smoke run: one variant (the pads step in the reality-gap rows above), with and without the approach
        variants = [("sphere", 10.0)] if args.smoke else [(tip, force) for tip in ("sphere", "pad") for force in (10.0, 30.0)]
        permutations = 2000 if args.smoke else 20000
        runs = {v: sim.lab_trials(gripper=sim.Gripper(tip=v[0]), grip_force=v[1], repeats=lab_repeats) for v in variants}
        real = [x["real"] for x in runs[variants[0]]]
        counts = [[x["sim"] for x in runs[v]] for v in variants]
        agree = stats.rank_agreement(real, counts, resamples=resamples, permutations=permutations)
        lab = {"real": real, "grasps": [f"{x['object']} {x['grasp']}" for x in runs[variants[0]]]}
        for (tip, force), c, a in zip(variants, counts, agree):
            lab[f"{tip}_{force:.0f}N"] = {"sim": c, **a}
        start = time.perf_counter()
        with_approach = {v: sim.lab_trials(gripper=sim.Gripper(tip=v[0]), grip_force=v[1], approach=APPROACH, repeats=lab_repeats)
                         for v in variants}
        lab_approach_seconds = time.perf_counter() - start
        counts_after = [[x["sim"] for x in with_approach[v]] for v in variants]
        both = stats.rank_agreement(real, counts + counts_after, resamples=resamples, permutations=permutations)  # family: all eight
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
             "Settings, one at a time (the bar at its centre, friction " + ", ".join(str(m) for m in mus) + "):", "",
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
    many = f"native_{WORKERS}_threads"
    lines += ["", f"Throughput on the study's grasps ({len(rows)} grasps, one noise-free trial each; target {TARGET:.0f} trials/s on "
              f"{os.cpu_count()} cores, issue 17). Baseline: the reference stepping (`method=\"step\"`, one `mj_step` per step "
              "from Python, the checks in the loop) on one thread; native: the controls computed up front and the trial stepped by "
              "`mujoco.rollout`, on one thread and on several (pipelined with the Python placement and read-back), every trial "
              "the reference's field for field; fast (`method=\"fast\"`, the study's default): the same states, stepped in chunks "
              "and stopped once the outcome is fixed (missed or ejected after the squeeze, dropped objects out of the gripper's "
              "reach for good), every trial with the reference's success and outcome kind. Rates in trials/s.", "",
              "| | reference, 1 thread | native, 1 thread | native, " + f"{WORKERS} threads | fast, 1 thread | fast, {WORKERS} threads | "
              "native / reference | fast / native | fast threads speed-up | total | same outcome / same trial / stopped early | "
              "steps per trial (reference / fast) | target met |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fastmany = f"fast_{WORKERS}_threads"
    for label, t in (("no approach", parallel), (f"approach {100 * APPROACH:.0f} cm at {100 * sim.APPROACH_SPEED:.0f} cm/s", parallel_approach)):
        lines.append(f"| {label} | {t['reference_1_thread']:.1f} | {t['native_1_thread']:.1f} | {t[many]:.1f} | "
                     f"{t['fast_1_thread']:.1f} | {t[fastmany]:.1f} | "
                     f"{t['native_vs_reference']:.2f}x | {t['fast_vs_native']:.2f}x | {t['fast_threads_speedup']:.2f}x | "
                     f"{t['total_vs_reference']:.2f}x | {t['trials']} / {t['fast_same_trial']} / {t['trials'] - t['fast_same_trial']} of {t['trials']} | "
                     f"{t['steps_per_trial_reference']:.0f} / {t['steps_per_trial_fast']:.0f} | "
                     f"{'yes' if t[fastmany] >= TARGET else f'no ({TARGET / t[fastmany]:.2f}x short)'} |")
    lines += ["", f"The fast path on all {identity['trials']} of the study's trials against the native path (the reference's trials): "
              f"the same outcome kind on {identity['no_approach_same_kind']} without the approach and on "
              f"{identity['approach_same_kind']} with it.", "",
              "Levers that change the physics, on the same trials (no approach, native stepping; outcome kinds against the "
              "tuned model's): near their margins the trials are chaotic, so a change of the model changes outcomes.", "",
              "| lever | outcome kinds changed | successes changed | speed vs the tuned model |", "|---|---|---|---|"]
    for label, v in levers.items():
        lines.append(f"| {label} | {v['outcome_kind_changed']} of {v['trials']} | {v['success_changed']} | {v['speed_vs_tuned']:.2f}x |")
    lines += ["", f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end of "
              "the throughput runs" + (": **timed under load** (other jobs share the cores): the rates are lower than on an idle "
                                      "machine and the threads' speed-up is not measurable; the ratios on one thread hold."
                                      if loaded else "."), ""]
    for label, ph in phases.items():
        ref, nat = ph["reference"], ph["native"]
        total_ref, total_nat = sum(v["ms_per_trial"] for v in ref.values()), sum(nat.values())
        mujoco_ms = sum(v["mujoco_ms_per_trial"] for v in ref.values())
        lines += [f"Where a trial spends its time, {label} ({ph['trials']} study grasps, one thread, ms per trial; model compiled "
                  f"once per object and settings, {ph['compile_ms_per_object']:.1f} ms, then copied per trial, "
                  f"{ph['model_copy_ms']:.2f} ms):", "",
                  "| phase | steps per trial (mean: a trial that ends after the squeeze takes no lift or hold steps) | reference: wall | of it MuJoCo's step | of it Python | native path |", "|---|---|---|---|---|---|"]
        for p in PHASES:
            v = ref[p]
            if p in ("placement", "read back"):
                lines.append(f"| {p} | | {v['ms_per_trial']:.2f} | | {v['ms_per_trial']:.2f} | {nat[p]:.2f} |")
            elif v["steps_per_trial"]:
                lines.append(f"| {p} | {v['steps_per_trial']:.0f} | {v['ms_per_trial']:.2f} | {v['mujoco_ms_per_trial']:.2f} | "
                             f"{v['python_ms_per_trial']:.2f} | |")
        lines += [f"| controls computed up front | | | | | {nat['controls']:.2f} |",
                  f"| all steps (`mujoco.rollout`) | | | | | {nat['rollout']:.2f} |",
                  f"| total | | {total_ref:.2f} | {mujoco_ms:.2f} | {total_ref - mujoco_ms:.2f} | {total_nat:.2f} |", "",
                  f"MuJoCo's own stepping is {100 * mujoco_ms / total_ref:.0f}% of the reference's time and "
                  f"{100 * nat['rollout'] / total_nat:.0f}% of the native path's: on one thread at most "
                  f"{1000 / mujoco_ms:.1f} trials/s with no Python at all, {os.cpu_count() * 1000 / mujoco_ms:.1f} on "
                  f"{os.cpu_count()} cores; the rest of the distance to {TARGET:.0f} trials/s is the physics itself "
                  "(the tuned solver, the contacts, the 2 ms step), which identical outcomes do not let us change: the fast "
                  "path only leaves out the steps after an outcome is fixed (steps per trial in the throughput table).", ""]
    lines += [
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
                  f"of the {len(variants)} variants' correlations under each shuffle):", "",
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
                  f"{lab['approach_seconds']:.0f} s for the {len(variants)} variants). Spearman before and after with 95% bootstrap "
                  f"intervals over grasps, p and p_family (family: the {2 * len(variants)} rows, {len(variants)} variants without and "
                  f"{len(variants)} with the approach):", "",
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
                                 "throughput": parallel, "throughput_with_approach": parallel_approach, "phases": phases,
                                 "fast_identity": identity, "physics_levers": levers,
                                 "load_average": load, "approach": {"distance_m": APPROACH, "speed_m_per_s": sim.APPROACH_SPEED,
                                                                    "study": study_approach}, "settings_ablation": settings_table, "aucs": aucs,
                                 "aucs_within_object": within, "aucs_per_object": per_object, "reality_gap": gap, "lab": lab},
                         args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
