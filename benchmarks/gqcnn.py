"""A GQ-CNN-style network on the course's grasp dataset (issue 19, part 3): held-out AUCs, accuracy
and grasps scored per second, beside the analytic metrics on the same held-out grasps.

Pipeline: a dataset from ``gradelib.grasp_dataset`` (procedural objects with randomised dimensions plus
the lab meshes; candidates, metrics, robust force closure, simulated lifts), one overhead depth
image per object (``gqcnn.render_depth``), one aligned crop per grasp (``gqcnn.dataset_features``),
a split by OBJECT (``gqcnn.split_by_object``), and two networks trained on the same training
objects: one on the robust-force-closure label (``robust_fc >= gqcnn.ROBUST_THRESHOLD``), one on
the simulated-lift label (``lift >= gqcnn.LIFT_THRESHOLD``). On the held-out objects: ROC AUC with
95% bootstrap intervals resampling OBJECTS, against both labels, for both networks and for every
analytic metric column of the dataset; accuracy at 0.5 with the same kind of interval beside the
majority-class rate.

Baselines: for AUCs the constant predictor (0.5) and the analytic metrics; for accuracy the
majority class on the held-out grasps; for speed the robust Monte Carlo
(``metrics.robust_force_closure`` on the mesh, the dataset's noise and sample count), one grasp
after another, as a ratio in the same run.

    python benchmarks/gqcnn.py            # full run, results/gqcnn.{json,md}
    # (measured under heavy load, load average about 20 on 2 cores: the dataset 37 min, renders 82 s,
    # training 2 x 75 s; the dataset is cached in build/benchmarks/, so a rerun is renders + training)
    python benchmarks/gqcnn.py --rebuild  # the same, the cached dataset (build/benchmarks/) built afresh
    python benchmarks/gqcnn.py --smoke    # seconds (a tiny dataset, 1 epoch), results/gqcnn.smoke.*
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import gqcnn, metrics, sim  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ("constant predictor (AUC 0.5) and the dataset's analytic metrics for AUCs; the majority class for "
            "accuracy; robust Monte Carlo (metrics.robust_force_closure, the dataset's noise and samples) for speed")
FULL = {"objects": 80, "grasps": 16, "repeats": 4, "robust_samples": 500, "epochs": 30, "resamples": 2000, "speed_grasps": 40}
# smoke: every code path once, each size the smallest that runs it (robust_samples: the Monte Carlo of the
# dataset's robust label and of the speed baseline; 500 is the dataset's default, the full run's)
SMOKE = {"objects": 4, "grasps": 3, "repeats": 1, "robust_samples": 50, "epochs": 1, "resamples": 50, "speed_grasps": 2}
LOWER_IS_BETTER = ("gravity_resistance_N", "lever_arm_m")
TEST_FRACTION = 0.25
PLAN_CANDIDATES = 100  # candidates a planner scores per object, for the planning-time line
SEED = 0


def build(params, smoke, rebuild=False):
    """Build (or resume) the dataset under build/benchmarks/ and load it (a cache of this script's own:
    a rerun on the same code reuses it; one whose parameters or code version differ is rebuilt)."""
    from gradelib import grasp_dataset

    out = ROOT / "build" / "benchmarks" / (f"gqcnn-dataset-{params['objects']}x{params['grasps']}x{params['repeats']}"
                                           f"-rs{params['robust_samples']}" + ("-smoke" if smoke else ""))
    start = time.perf_counter()
    # the smoke run computes in this process (no cluster start-up); the full run on a local 2-worker cluster
    if rebuild and out.exists():
        shutil.rmtree(out)
    kwargs = dict(objects=params["objects"], grasps_per_object=params["grasps"], repeats=params["repeats"], seed=SEED,
                  robust_samples=params["robust_samples"], workers=2, progress=False,
                  scheduler="synchronous" if smoke else None)
    try:
        grasp_dataset.build_dataset(out, **kwargs)
    except grasp_dataset.OtherParametersError:  # a cache from another version of the dataset code: this script's own, rebuild it
        shutil.rmtree(out)
        grasp_dataset.build_dataset(out, **kwargs)
    seconds = time.perf_counter() - start
    columns, specs = grasp_dataset.load_dataset(out)
    manifest = json.loads((out / "manifest.json").read_text()) if (out / "manifest.json").exists() else {}
    return columns, specs, seconds, manifest


def features(columns, specs):
    """Crops of every grasp (as ``gqcnn.dataset_features``), timing the renders and the crops apart."""
    ids = np.asarray(columns["object_id"])
    by_id = {int(sp.object_id): sp for sp in specs}
    G = len(ids)
    crops = np.zeros((G, gqcnn.CROP_SIZE, gqcnn.CROP_SIZE), np.float32)
    depths = np.zeros(G, np.float32)
    render = crop = 0.0
    for oid in np.unique(ids):
        rows = np.flatnonzero(ids == oid)
        mesh = by_id[int(oid)].mesh()
        cam = gqcnn.default_camera(mesh)
        start = time.perf_counter()
        image = gqcnn.render_depth(mesh, cam)
        mid = time.perf_counter()
        crops[rows], depths[rows] = gqcnn.grasp_crops(image, cam, columns["center"][rows], columns["axis"][rows])
        render, crop = render + mid - start, crop + time.perf_counter() - mid
    return {"crop": crops, "depth": depths}, {"render_s": render, "crop_s": crop, "objects": int(len(np.unique(ids))),
                                              "grasps": int(G)}


def analytic_scores(columns, rows):
    """Every metric column of the dataset on ``rows``, oriented so that higher predicts success.

    ``gravity_resistance_N`` is inf where no force holds the weight: it is set just beyond the
    largest finite value (it ranks last; ROC AUC depends only on the order).
    """
    out = {}
    for name in metrics.METRICS:
        if name not in columns:
            continue
        v = np.asarray(columns[name], float)[rows].copy()
        finite = np.isfinite(v)
        if not finite.all():
            v[~finite] = (np.max(np.abs(v[finite])) + 1.0) if finite.any() else 0.0
        out[name] = -v if name in LOWER_IS_BETTER else v
    return out


def speed(columns, specs, model, feats, timing, manifest, count):
    """Grasps scored per second: the network (crops + one batched forward pass; with the renders)
    against the robust Monte Carlo on the first ``count`` grasps, with the dataset's parameters."""
    rows = np.arange(min(count, len(columns["object_id"])))
    by_id = {int(sp.object_id): sp for sp in specs}
    meshes = {int(i): by_id[int(i)].mesh() for i in np.unique(np.asarray(columns["object_id"])[rows])}
    p = manifest.get("parameters", {})
    samples, sigma_position = int(p.get("robust_samples", 500)), float(p.get("noise_position", 0.002))
    sigma_mu, mu = float(p.get("noise_friction", 0.2)), float(p.get("friction", 0.5))
    gamma = sim.Gripper().gamma(mu)  # the dataset's fingers (metrics.PAD_GAMMA at friction 0.5)
    start = time.perf_counter()
    for r in rows:  # one grasp after another, as a planner without the network evaluates candidates
        metrics.robust_force_closure(columns["contacts"][r], -np.asarray(columns["normals"][r]), mu,
                                     sigma_position=sigma_position, sigma_mu=sigma_mu, samples=samples, gamma=gamma,
                                     mesh=meshes[int(columns["object_id"][r])], seed=int(r))
    mc = (time.perf_counter() - start) / len(rows)
    gqcnn.score_grasps(model, feats["crop"][:2], feats["depth"][:2])  # build the predict function outside the timing
    start = time.perf_counter()
    gqcnn.score_grasps(model, feats["crop"], feats["depth"])
    G = timing["grasps"]
    forward = (time.perf_counter() - start) / G
    net = forward + timing["crop_s"] / G
    with_render = net + timing["render_s"] / G
    return {"mc_grasps": int(len(rows)), "mc_samples": samples, "network_grasps": G, "objects": timing["objects"],
            "robust_mc_grasps_per_s": 1 / mc, "network_grasps_per_s": 1 / net, "forward_pass_grasps_per_s": 1 / forward,
            "render_s_per_object": timing["render_s"] / timing["objects"],
            "network_with_render_grasps_per_s": 1 / with_render, "network_vs_mc": mc / net,
            "network_with_render_vs_mc": mc / with_render}


def evaluate(columns, feats, params, seed=SEED):
    """Split by object, train both networks, score the held-out grasps; AUCs and accuracy."""
    ids = np.asarray(columns["object_id"])
    labels = {"robust_fc": gqcnn.robust_label(columns["robust_fc"]), "lift": gqcnn.lift_label(columns["lift"])}
    train, test = gqcnn.split_by_object(ids, TEST_FRACTION, seed=seed)
    models, histories, train_seconds, scores = {}, {}, {}, {}
    for name, y in labels.items():
        start = time.perf_counter()
        f_train = {"crop": feats["crop"][train], "depth": feats["depth"][train]}
        models[name], histories[name] = gqcnn.train_gqcnn(f_train, y[train], epochs=params["epochs"], seed=seed)
        train_seconds[name] = time.perf_counter() - start
        scores[f"gqcnn_{name}"] = gqcnn.score_grasps(models[name], feats["crop"][test], feats["depth"][test])
    scores.update(analytic_scores(columns, test))
    aucs = {label: gqcnn.heldout_scores(scores, y[test], ids[test], resamples=params["resamples"], seed=seed)
            for label, y in labels.items()}
    acc = {name: gqcnn.accuracy(scores[f"gqcnn_{name}"], y[test], ids[test], resamples=params["resamples"], seed=seed)
           for name, y in labels.items()}
    train_acc = {name: float(np.mean((gqcnn.score_grasps(models[name], feats["crop"][train], feats["depth"][train]) >= 0.5) == y[train]))
                 for name, y in labels.items()}
    balance = {name: {"train_positive_rate": float(y[train].mean()), "test_positive_rate": float(y[test].mean()),
                      "all_positive_rate": float(y.mean())} for name, y in labels.items()}
    split = {"train_objects": int(len(np.unique(ids[train]))), "test_objects": int(len(np.unique(ids[test]))),
             "train_grasps": int(len(train)), "test_grasps": int(len(test))}
    return models, {"split": split, "balance": balance, "auc": aucs, "accuracy": acc, "train_accuracy": train_acc,
                    "train_seconds": train_seconds,
                    "final_loss": {k: float(h["loss"][-1]) for k, h in histories.items()}}


def _fmt_ci(d, key="auc"):
    lo, hi = d["ci"]
    return f"{d[key]:.3f} [{lo:.3f}, {hi:.3f}]"


def _fmt_auc(d):
    """An AUC and its interval, in bold when the interval excludes chance (0.5)."""
    text = _fmt_ci(d)
    return f"**{text}**" if d["ci"][0] > 0.5 or d["ci"][1] < 0.5 else text


def standing(payload) -> str:
    """The comparison with Dex-Net 2.0's reported numbers, each claim decided by this run's numbers."""
    r, s = payload["results"], payload["speed"]
    parts = [f"Dex-Net 2.0 (Mahler et al., RSS 2017) reports about 85% classification accuracy on held-out data, from a "
             f"network trained on 6.7 million synthetic grasps, and plans in under a second. Here each network trains on "
             f"{r['split']['train_grasps']} grasps of {r['split']['train_objects']} objects and is tested on "
             f"{r['split']['test_grasps']} grasps of {r['split']['test_objects']} objects it never saw."]
    for name, label in (("robust_fc", "robust-force-closure label"), ("lift", "simulated-lift label")):
        a, tr = r["accuracy"][name], r["train_accuracy"][name]
        lo, hi = a["ci"]
        verdict = ("above the majority class" if lo > a["majority"] else
                   "below the majority class" if hi < a["majority"] else "not distinguishable from the majority class")
        parts.append(f"On the {label}: held-out accuracy {a['accuracy']:.2f} [{lo:.2f}, {hi:.2f}], {verdict} "
                     f"({a['majority']:.2f}), against {tr:.2f} on the training grasps"
                     + (" (it fits its training objects better than it generalises)." if tr - a["accuracy"] > 0.05 else "."))
    a = r["accuracy"]["robust_fc"]
    if a["accuracy"] >= 0.85:
        kinds = payload["dataset"].get("kinds", {})
        lab = sum(v for k, v in kinds.items() if k.startswith("lab_"))
        shapes = (f"{sum(kinds.values()) - lab} procedural shapes of {len(kinds) - sum(k.startswith('lab_') for k in kinds)} "
                  f"kinds and {lab} lab scans, ") if kinds else ""
        parts.append(f"The robust-label accuracy is at Dex-Net 2.0's reported level, on a different problem ({shapes}our "
                     f"Monte Carlo force-closure label rather than their robust Ferrari-Canny one), and with "
                     f"{r['split']['test_objects']} held-out objects the interval runs from {a['ci'][0]:.2f} to {a['ci'][1]:.2f}.")
    else:
        parts.append("The gap to 85% is mostly data: thousands of grasps on a few dozen shapes instead of millions, so the "
                     "network sees few shapes, and the held-out intervals are wide (few objects to resample).")
    lift = r["auc"]["lift"]
    analytic = {k: v for k, v in lift.items() if not k.startswith("gqcnn_")}
    top = max(analytic, key=lambda k: analytic[k]["auc"])
    parts.append(f"Against simulated lifts the lift network's AUC is {lift['gqcnn_lift']['auc']:.2f}, the best analytic "
                 f"metric's (`{top}`) {analytic[top]['auc']:.2f}"
                 + (": a formula that sees the centre of mass does better than a network that sees only the depth crop."
                    if analytic[top]["ci"][0] > lift["gqcnn_lift"]["auc"] else "."))
    plan = PLAN_CANDIDATES / s["network_grasps_per_s"]
    if s["network_vs_mc"] > 1:
        parts.append(f"Scoring is where the network already wins: {s['network_vs_mc']:.0f}x the robust Monte Carlo's "
                     f"grasps per second, {plan:.2f} s for {PLAN_CANDIDATES} candidates"
                     + (" (under a second)." if plan < 1 else "."))
    else:
        parts.append(f"In this run the network did not score faster than the Monte Carlo ({s['network_vs_mc']:.1f}x).")
    return " ".join(parts)


def markdown(payload):
    r, s, p = payload["results"], payload["speed"], payload["params"]
    lines = [f"# GQ-CNN-style network on the grasp dataset ({'smoke' if payload['smoke'] else 'full'} run)", "",
             f"Baseline: {BASELINE}.", "",
             f"Dataset: {payload['dataset']['objects']} objects, {payload['dataset']['grasps']} grasps "
             f"({p['grasps']} candidates asked per object, {p['repeats']} simulated lifts each), built or resumed in "
             f"{payload['dataset']['build_seconds']:.0f} s; one depth image per object "
             f"({payload['dataset']['features']['render_s']:.1f} s in all) and one crop ({gqcnn.CROP_SIZE} x {gqcnn.CROP_SIZE}, "
             f"{gqcnn.CROP_SCALE * 1000:.0f} mm per pixel) per grasp ({payload['dataset']['features']['crop_s']:.2f} s).",
             f"Split by object: {r['split']['train_objects']} training objects ({r['split']['train_grasps']} grasps), "
             f"{r['split']['test_objects']} held-out objects ({r['split']['test_grasps']} grasps). "
             f"Labels: robust force closure >= {gqcnn.ROBUST_THRESHOLD} (positive rate "
             f"{r['balance']['robust_fc']['all_positive_rate']:.2f}), simulated lift rate >= {gqcnn.LIFT_THRESHOLD} "
             f"(positive rate {r['balance']['lift']['all_positive_rate']:.2f}). {p['epochs']} epochs each "
             f"({r['train_seconds']['robust_fc']:.0f} s and {r['train_seconds']['lift']:.0f} s).", "",
             "## Held-out ROC AUC, 95% bootstrap intervals over objects", "",
             "| score | vs robust force closure label | vs simulated lift label |", "|---|---|---|"]
    for name in r["auc"]["robust_fc"]:
        lines.append(f"| `{name}` | {_fmt_auc(r['auc']['robust_fc'][name])} | {_fmt_auc(r['auc']['lift'][name])} |")
    lines += ["", "`robust_force_closure` defines the robust label, so its AUC against that label is 1 by construction; "
              "lower-is-better metrics are negated. In bold: intervals that exclude chance (0.5); the others do not.", "",
              "## Held-out accuracy at 0.5, 95% bootstrap intervals over objects", "",
              "| network | accuracy | majority class | training accuracy |", "|---|---|---|---|"]
    for name, a in r["accuracy"].items():
        lines.append(f"| `gqcnn_{name}` | {_fmt_ci(a, 'accuracy')} | {a['majority']:.3f} | {r['train_accuracy'][name]:.3f} |")
    lines += ["", "## Grasps scored per second", "",
              f"In one process: robust Monte Carlo ({s['mc_samples']} samples per grasp on the mesh, the dataset's noise; "
              f"{s['mc_grasps']} grasps one after another) **{s['robust_mc_grasps_per_s']:.1f} grasps/s**; the network "
              f"(crop + one batched forward pass over all {s['network_grasps']} grasps) **{s['network_grasps_per_s']:.0f} grasps/s**, "
              f"**{s['network_vs_mc']:.0f}x** the Monte Carlo (forward pass alone {s['forward_pass_grasps_per_s']:.0f} grasps/s). "
              f"Counting the depth render of each object ({s['render_s_per_object']:.2f} s per object, ray casting in numpy; "
              f"a real camera gives the image for free): {s['network_with_render_grasps_per_s']:.1f} grasps/s "
              f"({s['network_with_render_vs_mc']:.1f}x).", "",
              f"Scoring {PLAN_CANDIDATES} candidates on one object: robust Monte Carlo {PLAN_CANDIDATES / s['robust_mc_grasps_per_s']:.1f} s, "
              f"the network {PLAN_CANDIDATES / s['network_grasps_per_s']:.2f} s "
              f"({PLAN_CANDIDATES / s['network_grasps_per_s'] + s['render_s_per_object']:.2f} s with the render).", "",
              "## Where we stand against Dex-Net 2.0", "", standing(payload), "",
              payload["load_note"], ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a tiny dataset and 1 epoch (seconds)")
    ap.add_argument("--rebuild", action="store_true", help="delete the cached dataset under build/benchmarks/ first "
                    "(so its build time is measured)")
    args = ap.parse_args(argv)
    params = SMOKE if args.smoke else FULL
    columns, specs, build_seconds, manifest = build(params, args.smoke, args.rebuild)
    feats, timing = features(columns, specs)
    models, results = evaluate(columns, feats, params)
    sp = speed(columns, specs, models["robust_fc"], feats, timing, manifest, params["speed_grasps"])
    load = os.getloadavg()
    loaded = load[0] > 1.5
    note = (f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end "
            "of the run" + (": **timed under load** (other jobs share the cores); absolute rates are lower than on an idle "
                            "machine, the ratios measured in this one run hold." if loaded else "."))
    payload = {"baseline": BASELINE, "smoke": args.smoke, "params": params, "seed": SEED,
               "thresholds": {"robust_fc": gqcnn.ROBUST_THRESHOLD, "lift": gqcnn.LIFT_THRESHOLD},
               "crop": {"size": gqcnn.CROP_SIZE, "scale_m_per_px": gqcnn.CROP_SCALE},
               "dataset": {"objects": int(len(np.unique(columns["object_id"]))), "grasps": int(len(columns["object_id"])),
                           "kinds": dict(collections.Counter(sp.kind for sp in specs)),
                           "build_seconds": build_seconds, "features": timing},
               "results": results, "speed": sp, "load_average": load, "loaded": loaded, "load_note": note}
    path = write_results("gqcnn", json.loads(json.dumps(payload, default=_json)), args.smoke, markdown(payload))
    print(f"wrote {path}")


def _json(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, tuple):
        return list(x)
    raise TypeError(type(x))


if __name__ == "__main__":
    main()
