"""Grouped bootstrap of the ROC AUC: resamples scored from copy counts vs one at a time (issue 17).

Baseline: ``stats.bootstrap_auc(method="loop")`` (``gradelib.stats``; ``metrics.bootstrap_auc`` before
issue 27), which builds every resample (the drawn groups' trials concatenated) and scores it with the
rank-sum AUC, as lessons 06 and 11 did before.
``method="counts"`` scores a chunk of resamples at once from how often each trial is drawn;
both must give the same interval and standard error bit for bit. Sizes are the lessons': lesson 11
bootstraps each object's 20 grasps x 5 repeats and all 500 trials within objects (5 strata);
the last row is a Dex-Net-like 2,000 trials.

    python benchmarks/bootstrap.py [--smoke]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import write_results  # noqa: E402

from gradelib.stats import bootstrap_auc  # noqa: E402

BASELINE = "stats.bootstrap_auc(method='loop'): every resample built and scored by its rank sum"


def case(rng, grasps: int, repeats: int, objects: int):
    """Scores shared by a grasp's repeats, outcomes that depend on them, one object id per grasp."""
    score = np.round(rng.normal(size=grasps), 2)  # rounded: ties, as metric values have
    groups = np.repeat(np.arange(grasps), repeats)
    labels = rng.random(grasps * repeats) < 1 / (1 + np.exp(-2 * score[groups]))
    strata = None if objects == 1 else (groups * objects // grasps)
    return score[groups], labels, groups, strata


def timed(fn, repeats: int):
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    resamples, repeats = (50, 1) if args.smoke else (1000, 3)
    sizes = [("lesson 11, one object", 20, 5, 1), ("lesson 11, within objects", 100, 5, 5),
             ("2,000 trials", 400, 5, 1), ("20,000 trials", 4000, 5, 1)]
    if args.smoke:
        sizes = [(name, max(4, g // 10), r, min(o, 2)) for name, g, r, o in sizes]
    rng = np.random.default_rng(0)
    bootstrap_auc([0.1, 0.2, 0.3], [0, 1, 1], resamples=2, method="loop")  # imports scipy's rankdata before timing
    rows = []
    for name, grasps, reps, objects in sizes:
        s, y, g, st = case(rng, grasps, reps, objects)
        t_loop, loop = timed(lambda: bootstrap_auc(s, y, g, resamples, 0, st, method="loop"), repeats)
        t_counts, counts = timed(lambda: bootstrap_auc(s, y, g, resamples, 0, st, method="counts"), repeats)
        rows.append({"case": name, "trials": len(s), "groups": grasps, "strata": objects, "resamples": resamples,
                     "loop_ms": 1000 * t_loop, "counts_ms": 1000 * t_counts, "speedup": t_loop / t_counts,
                     "identical": loop == counts, "auc": counts["auc"], "ci": list(counts["ci"])})
    load = os.getloadavg()[0]
    md = [f"# Grouped bootstrap of the ROC AUC ({resamples} resamples)", "",
          f"Baseline: {BASELINE}. Best of {repeats} runs; 1-minute load average {load:.1f} on {os.cpu_count()} CPUs"
          f"{' (loaded: absolute times are inflated, the ratios hold)' if load > 0.5 * (os.cpu_count() or 1) else ''}.", "",
          "| case | trials | grasps (groups) | strata | loop ms | counts ms | speed-up | identical interval and se |",
          "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['case']} | {r['trials']} | {r['groups']} | {r['strata']} | {r['loop_ms']:.1f} | {r['counts_ms']:.1f} | "
                  f"{r['speedup']:.1f}x | {r['identical']} |")
    md += ["", "Identical means equal floating-point values of the AUC, both interval ends and the standard error."]
    write_results("bootstrap", {"baseline": BASELINE, "load_average_1min": load, "rows": rows}, args.smoke, "\n".join(md) + "\n")
    if not all(r["identical"] for r in rows):
        raise SystemExit("the two methods disagree")


if __name__ == "__main__":
    main()
