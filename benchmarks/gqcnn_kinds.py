"""Does the GQ-CNN generalise to object KINDS it never saw, or only to new objects of known kinds?

``benchmarks/gqcnn.py`` holds out whole objects (``gqcnn.split_by_object``); but the dataset's
objects (``grasp_dataset.make_objects``) cycle through six procedural kinds with randomised dimensions,
so every held-out object is a rescaled copy of kinds the network trained on. Here, on one dataset
(smaller than ``gqcnn.py``'s, so that it fits beside the other work on this machine):

* **by kind**: each of the six families (box, cylinder, pawn, nozzle, gear, bar; a lab scan counts
  as the kind it scans, ``gqcnn.kind_family``) held out in turn (``gqcnn.split_by_kind``), a
  network trained on the other five; every grasp is predicted once, by the network that never saw
  its kind;
* **by object**: the same objects in six folds of whole objects (``gqcnn.split_by_object`` style,
  objects shuffled with a seed), a network per fold; every grasp predicted once, by a network that
  never saw its object but saw its kind.

Label: robust force closure >= ``gqcnn.ROBUST_THRESHOLD`` (the label of Dex-Net 2.0's comparison in
lesson 12). Reported: accuracy at 0.5 with 95% bootstrap intervals over objects
(``gqcnn.accuracy``), per held-out kind too, beside the majority class; the two splits compared
PAIRED on the same grasps (``stats.sign_test`` on the per-grasp correctness, lower_is_better=False:
McNemar's exact test) and by the paired difference of held-out AUCs
(``stats.paired_auc_difference``, bootstrap over objects).

    python benchmarks/gqcnn_kinds.py           # full run, results/gqcnn_kinds.{json,md}
    python benchmarks/gqcnn_kinds.py --smoke   # seconds
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib import gqcnn, stats  # noqa: E402

_spec = importlib.util.spec_from_file_location("bench_gqcnn", Path(__file__).resolve().parent / "gqcnn.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)  # the dataset cache and the crops of benchmarks/gqcnn.py

BASELINE = "the same network held out by object (new objects of known kinds), same dataset and grasps; the majority class"
FULL = {"objects": 44, "grasps": 8, "repeats": 1, "robust_samples": 200, "epochs": 15, "resamples": 2000, "folds": 6}
SMOKE = {"objects": 8, "grasps": 2, "repeats": 1, "robust_samples": 20, "epochs": 1, "resamples": 50, "folds": 1}
# smoke: one fold of each split (every code path once); the full run holds out each of the six kinds in turn
SEED = 0


def main(smoke: bool) -> None:
    cfg = SMOKE if smoke else FULL
    start = time.perf_counter()
    columns, specs, build_s, _ = bench.build(cfg, smoke)
    feats, _ = bench.features(columns, specs)
    ids = np.asarray(columns["object_id"])
    y = gqcnn.robust_label(columns["robust_fc"])
    family = {int(s.object_id): gqcnn.kind_family(s.kind) for s in specs}
    families = sorted(set(family.values()))
    objects = np.unique(ids)
    folds_obj = np.array_split(np.random.default_rng(SEED).permutation(objects), len(families))
    score = {"kind": np.full(len(ids), np.nan), "object": np.full(len(ids), np.nan)}
    folds = {"kind": {}, "object": {}}
    t_train = time.perf_counter()
    for split in ("kind", "object"):
        for i, f in enumerate(families[:cfg["folds"]]):
            if split == "kind":
                train, test = gqcnn.split_by_kind(ids, specs, f)
                name = f
            else:
                test_mask = np.isin(ids, folds_obj[i])
                train, test = np.flatnonzero(~test_mask), np.flatnonzero(test_mask)
                name = f"fold {i}"
            model, _ = gqcnn.train_gqcnn({"crop": feats["crop"][train], "depth": feats["depth"][train]}, y[train],
                                         epochs=cfg["epochs"], seed=SEED)
            s = gqcnn.score_grasps(model, feats["crop"][test], feats["depth"][test])
            score[split][test] = s
            acc = float(np.mean((s >= 0.5) == y[test]))
            folds[split][name] = {"test_objects": int(len(np.unique(ids[test]))), "test_grasps": int(len(test)),
                                  "accuracy": acc, "test_positive_rate": float(y[test].mean()),
                                  "majority": float(max(y[test].mean(), 1 - y[test].mean()))}
            print(f"{split} {name}: {len(test)} held-out grasps, accuracy {acc:.3f}", flush=True)
    train_s = time.perf_counter() - t_train
    done = {k: np.flatnonzero(~np.isnan(v)) for k, v in score.items()}  # every grasp, in the full run
    acc = {k: gqcnn.accuracy(score[k][r], y[r], ids[r], resamples=cfg["resamples"], seed=SEED) for k, r in done.items()}
    auc = {k: (stats.bootstrap_auc(score[k][r], y[r], ids[r], resamples=cfg["resamples"], seed=SEED) if 0 < y[r].sum() < r.size
               else {"auc": float("nan"), "ci": (float("nan"), float("nan"))}) for k, r in done.items()}
    both = np.intersect1d(done["kind"], done["object"])
    mcnemar, diff = {"n": 0, "new_better": 0, "baseline_better": 0, "ties": 0, "p": float("nan")}, {}
    if both.size:
        correct = {k: ((score[k][both] >= 0.5) == y[both]).astype(int) for k in score}
        mcnemar = stats.sign_test(correct["object"], correct["kind"], lower_is_better=False)
        if 0 < y[both].sum() < both.size:
            diff = stats.paired_auc_difference(score["kind"][both], score["object"][both], y[both], groups=ids[both],
                                               resamples=cfg["resamples"], seed=SEED)
    load = os.getloadavg()
    payload = {"baseline": BASELINE, "config": cfg, "label": f"robust_fc >= {gqcnn.ROBUST_THRESHOLD}",
               "dataset": {"objects": int(len(objects)), "grasps": int(len(ids)), "families": families,
                           "objects_per_family": {f: int(sum(1 for o in objects if family[int(o)] == f)) for f in families},
                           "positive_rate": float(y.mean()), "build_s": build_s},
               "accuracy": {k: {"accuracy": v["accuracy"], "ci": list(v["ci"]), "majority": v["majority"]} for k, v in acc.items()},
               "auc": {k: {"auc": v["auc"], "ci": list(v["ci"])} for k, v in auc.items()},
               "paired_correct": {kk: mcnemar[kk] for kk in ("n", "new_better", "baseline_better", "ties", "p")},
               "paired_auc_difference": {k: (list(v) if isinstance(v, tuple) else v) for k, v in diff.items()
                                         if isinstance(v, (float, int, tuple, list))},
               "folds": folds, "train_s": train_s, "seconds": time.perf_counter() - start,
               "load_average": load, "loaded": load[0] > 1.5}
    a, o = payload["accuracy"]["kind"], payload["accuracy"]["object"]
    md = [f"# GQ-CNN held out by kind vs by object{' (smoke)' if smoke else ''}", "",
          f"Baseline: {BASELINE}. Dataset: {len(objects)} objects ({', '.join(f'{f} {n}' for f, n in payload['dataset']['objects_per_family'].items())}), "
          f"{len(ids)} grasps, label {payload['label']} (positive rate {y.mean():.2f}); {cfg['epochs']} epochs per network, six networks per split.", "",
          "| split | accuracy [95% CI over objects] | majority class | AUC [95% CI] |", "|---|---|---|---|",
          f"| by kind (six kinds held out in turn) | {a['accuracy']:.3f} [{a['ci'][0]:.3f}, {a['ci'][1]:.3f}] | {a['majority']:.3f} | "
          f"{payload['auc']['kind']['auc']:.3f} [{payload['auc']['kind']['ci'][0]:.3f}, {payload['auc']['kind']['ci'][1]:.3f}] |",
          f"| by object (six folds of objects) | {o['accuracy']:.3f} [{o['ci'][0]:.3f}, {o['ci'][1]:.3f}] | {o['majority']:.3f} | "
          f"{payload['auc']['object']['auc']:.3f} [{payload['auc']['object']['ci'][0]:.3f}, {payload['auc']['object']['ci'][1]:.3f}] |", "",
          f"Paired on the same {mcnemar['n']} grasps (McNemar's exact test): correct only by kind {mcnemar['new_better']}, "
          f"only by object {mcnemar['baseline_better']}, p = {mcnemar['p']:.2g}.", "",
          "| held-out kind | grasps | accuracy | majority |", "|---|---|---|---|"]
    md += [f"| {f} | {d['test_grasps']} | {d['accuracy']:.3f} | {d['majority']:.3f} |" for f, d in folds["kind"].items()]
    md += ["", f"Dataset {build_s:.0f} s, training {train_s:.0f} s, total {payload['seconds']:.0f} s. Load average "
           f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on {os.cpu_count()} cores"
           + (": **measured under load**." if payload["loaded"] else "."), ""]
    write_results("gqcnn_kinds", payload, smoke, "\n".join(md))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a few seconds, tiny sizes")
    main(parser.parse_args().smoke)
