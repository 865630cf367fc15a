"""Force-closure verdicts per grasp: the homework's cvxpy-per-call LP vs gradelib.

Baseline: ``homework_force_closure`` builds the wrench matrix with Python loops and a new cvxpy
problem (Clarabel) for every grasp, as the homework's starter code does. Compared in the same run:
``gradelib.closure.is_in_force_closure`` (one HiGHS LP per grasp) and
``is_in_force_closure_batch`` (all grasps at once) with ``method="simplex"`` (the numpy simplex
vectorised over the batch, the reference) and ``method="compiled"`` (the same simplex grasp by
grasp in numba-compiled code). Grasps: contacts on the unit sphere (3-D) or circle (2-D), inward
normals perturbed by Gaussian noise (sigma 0.3), friction U(0.2, 1), 4-edge pyramids.

Also: the compiled batch's speed-up as a function of batch size (spatial 3 contacts) and of the
contact count (3, 4, 6), the first call's cost in a fresh process (numba's import plus loading the
cached machine code, or compiling it when no cache exists), and the phase-1 simplex's profile
(pivots per grasp, share of grasps handed to HiGHS or to the reference path).

    python benchmarks/closure.py            # 10,000 grasps per case, results/closure.{json,md}
    python benchmarks/closure.py --smoke    # seconds; results/closure.smoke.*
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import per_call_seconds, write_results  # noqa: E402

from gradelib import closure  # noqa: E402
from gradelib.closure import is_in_force_closure, is_in_force_closure_batch  # noqa: E402
from gradelib.geometry import contact_frame  # noqa: E402

BASELINE = "cvxpy LP built per call (homework approach, Clarabel)"
FIRST_CALL = """
import time
start = time.perf_counter()
import numpy as np
from gradelib.closure import is_in_force_closure_batch
imported = time.perf_counter()
is_in_force_closure_batch(np.array([[[1.0, 0, 0], [-1, 0, 0], [0, 1, 0]]]), np.array([[[-1.0, 0, 0], [1, 0, 0], [0, -1, 0]]]), 0.5, method="compiled")
print(imported - start, time.perf_counter() - imported)
"""


def homework_force_closure(forces, points, mus, num_edges=4):
    """The homework's approach: cone edges and wrenches in loops, a cvxpy problem per call."""
    columns = []
    for f, p, mu in zip(forces, points, mus):
        f = f / np.linalg.norm(f)
        if len(f) == 2:
            t = np.array([f[1], -f[0]])
            edges = [f] if mu == 0 else [f + mu * t, f - mu * t]
        else:
            T = contact_frame(f)  # same pyramid orientation as gradelib, so the same LP is posed
            x, y = T[:, 0], T[:, 1]
            edges = [f] if mu == 0 else [f + mu * (np.cos(q) * x + np.sin(q) * y) for q in 2 * np.pi * np.arange(num_edges) / num_edges]
        for e in edges:
            tau = p[0] * e[1] - p[1] * e[0] if len(p) == 2 else np.cross(p, e)
            columns.append(np.hstack([e, tau]))
    F = np.array(columns).T
    if np.linalg.matrix_rank(F) < F.shape[0]:
        return False
    k = cp.Variable(F.shape[1])
    problem = cp.Problem(cp.Minimize(cp.sum(k)), [F @ k == 0, k >= 1])
    problem.solve(solver=cp.CLARABEL)
    return problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


def random_grasps(n, contacts, dim, seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, contacts, dim))
    points /= np.linalg.norm(points, axis=2, keepdims=True)
    forces = -points + 0.3 * rng.normal(size=points.shape)
    mus = rng.uniform(0.2, 1.0, (n, contacts))
    return forces, points, mus


def best_of(fn, repeats):
    """Smallest wall time of ``fn()`` over ``repeats`` calls (seconds) and its last result."""
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def run_case(n, contacts, dim, seed, baseline_n):
    """Baseline and single LP on the first ``baseline_n`` grasps, the batch methods on all ``n``."""
    forces, points, mus = random_grasps(n, contacts, dim, seed)
    idx = range(baseline_n)
    verdicts = {}
    t_base = per_call_seconds(lambda i: verdicts.setdefault("baseline", []).append(homework_force_closure(forces[i], points[i], mus[i])), idx)
    t_single = per_call_seconds(lambda i: verdicts.setdefault("single", []).append(is_in_force_closure(forces[i], points[i], mus[i])), idx)
    t_simplex, simplex = best_of(lambda: is_in_force_closure_batch(forces, points, mus, method="simplex"), 2)
    t_compiled, compiled = best_of(lambda: is_in_force_closure_batch(forces, points, mus, method="compiled"), 3)
    t_simplex, t_compiled = t_simplex / n, t_compiled / n
    base, single = (np.asarray(verdicts[k]) for k in ("baseline", "single"))
    return {
        "grasps": n,
        "baseline_grasps": baseline_n,
        "contacts": contacts,
        "dimension": dim,
        "closure_fraction": float(compiled.mean()),
        "us_per_grasp": {"baseline": t_base * 1e6, "is_in_force_closure": t_single * 1e6,
                         "batch_simplex": t_simplex * 1e6, "batch_compiled": t_compiled * 1e6},
        "speedup_vs_baseline": {"is_in_force_closure": t_base / t_single, "batch_simplex": t_base / t_simplex,
                                "batch_compiled": t_base / t_compiled},
        "identical_verdicts": {"compiled_vs_simplex": float(np.mean(compiled == simplex)),
                               "compiled_vs_single": float(np.mean(compiled[:baseline_n] == single)),
                               "single_vs_baseline": float(np.mean(single == base))},
    }


def batch_size_sweep(sizes, t_base_us, seed=3):
    """Compiled and numpy-simplex batches of each size (spatial, 3 contacts): us per grasp, speed-up."""
    forces, points, mus = random_grasps(max(sizes), 3, 3, seed)
    rows = []
    for size in sizes:
        repeats = max(3, min(200, 20_000 // size))
        f, p, m = forces[:size], points[:size], mus[:size]
        t_c, _ = best_of(lambda: is_in_force_closure_batch(f, p, m, method="compiled"), repeats)
        t_s, _ = best_of(lambda: is_in_force_closure_batch(f, p, m, method="simplex"), max(2, repeats // 4))
        rows.append({"grasps": size, "us_per_grasp_compiled": t_c / size * 1e6, "us_per_grasp_simplex": t_s / size * 1e6,
                     "speedup_compiled": t_base_us / (t_c / size * 1e6), "speedup_simplex": t_base_us / (t_s / size * 1e6)})
    return rows


def simplex_profile(n, contacts, seed):
    """Pivot counts of the phase-1 simplex and where grasps are decided (compiled kernel's counters)."""
    forces, points, mus = random_grasps(n, contacts, 3, seed)
    f, p, m, k = closure._batch_contacts(forces, points, mus, 4)
    F = closure._wrench_columns_compiled(f, closure._normalised_points(p), m, k)
    feasible, finished, pivots = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, np.int64)
    closure._kernels()["simplex"](F, 60, 1e-9, feasible, finished, pivots)
    check = np.flatnonzero(feasible & finished)
    ratios = np.zeros(check.size)
    closure._kernels()["rank"](F, check, ratios)
    width = F.shape[2] + F.shape[1] + 1
    return {"contacts": contacts, "grasps": n, "pivots_mean": float(pivots.mean()), "pivots_p99": float(np.percentile(pivots, 99)),
            "pivots_max": int(pivots.max()), "share_unfinished_after_60_pivots": float(1 - finished.mean()),
            "share_rank_doubtful": float(np.sum(ratios <= 1e-9)) / n,
            "tableau": f"{F.shape[1]} x {width}",
            "numpy_simplex_arrays_per_pivot": "about 12 batch-sized temporaries (T - col prow, fancy-indexed rows, ratio test)"}


def first_call_seconds():
    """(import s, first compiled call s) in a fresh interpreter: numba import + cache load (or compile)."""
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1])
    imported, first = (float(x) for x in out.stdout.split())
    return imported, first


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a few grasps, seconds")
    args = parser.parse_args(argv)
    n = 200 if args.smoke else 10_000
    few = 20 if args.smoke else 2000  # baseline and single LP on the first `few` grasps of the 4- and 6-contact cases
    is_in_force_closure_batch(*random_grasps(4, 3, 3, 0), method="compiled")  # load the kernel before timing
    cases = {"spatial 3-contact": run_case(n, 3, 3, 1, few if args.smoke else n), "spatial 4-contact": run_case(n, 4, 3, 4, few),
             "spatial 6-contact": run_case(n, 6, 3, 6, few), "planar 2-contact": run_case(n, 2, 2, 2, few if args.smoke else n)}
    t_base_us = cases["spatial 3-contact"]["us_per_grasp"]["baseline"]
    sizes = [1, 10, 100, 1000] if args.smoke else [1, 10, 100, 1000, 10_000, 100_000]
    sweep = batch_size_sweep(sizes, t_base_us)
    profile = [simplex_profile(n, M, seed=M) for M in (3, 4, 6)]
    imported, first = first_call_seconds()
    load = os.getloadavg()
    loaded = load[0] > 1.5
    lines = [f"# Force-closure benchmark ({n} grasps per case; baseline and single LP on all of them for spatial 3-contact "
             f"and planar 2-contact, on the first {few} for 4 and 6 contacts)", "",
             f"Baseline: {BASELINE}. Batch `simplex`: the numpy simplex vectorised over the batch (the reference); "
             "batch `compiled`: the same simplex grasp by grasp, numba-compiled (`method=\"compiled\"`).", "",
             "| case | closure | baseline us | single us | batch simplex us | batch compiled us | compiled speed-up | simplex speed-up | compiled == simplex | compiled == single | single == baseline |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in cases.items():
        us, sp, same = r["us_per_grasp"], r["speedup_vs_baseline"], r["identical_verdicts"]
        lines.append(f"| {name} | {r['closure_fraction']:.1%} | {us['baseline']:.0f} | {us['is_in_force_closure']:.0f} | "
                     f"{us['batch_simplex']:.2f} | {us['batch_compiled']:.2f} | {sp['batch_compiled']:.0f}x | {sp['batch_simplex']:.0f}x | "
                     f"{same['compiled_vs_simplex']:.2%} | {same['compiled_vs_single']:.2%} | {same['single_vs_baseline']:.2%} |")
    lines += ["", f"Batch size (spatial 3-contact grasps; speed-up against this run's baseline, {t_base_us:.0f} us per grasp):", "",
              "| grasps per call | compiled us per grasp | speed-up | simplex us per grasp | speed-up |", "|---|---|---|---|---|"]
    for r in sweep:
        lines.append(f"| {r['grasps']} | {r['us_per_grasp_compiled']:.2f} | {r['speedup_compiled']:.0f}x | "
                     f"{r['us_per_grasp_simplex']:.2f} | {r['speedup_simplex']:.0f}x |")
    lines += ["", "Phase-1 simplex profile (compiled kernel's counters, max_pivots 60):", "",
              "| contacts | tableau | pivots mean | p99 | max | unfinished (to HiGHS) | rank doubtful (to the reference) |", "|---|---|---|---|---|---|---|"]
    for r in profile:
        lines.append(f"| {r['contacts']} | {r['tableau']} | {r['pivots_mean']:.1f} | {r['pivots_p99']:.0f} | {r['pivots_max']} | "
                     f"{r['share_unfinished_after_60_pivots']:.2%} | {r['share_rank_doubtful']:.2%} |")
    lines += ["", f"First call in a fresh process: importing gradelib.closure {imported:.2f} s, then the first compiled call "
              f"{first:.2f} s (numba's import and its cached machine code; without a cache it compiles, a few seconds more). "
              "`method=\"auto\"` (the default) loads the kernel whenever numba is installed; `benchmarks/defaults.py` "
              "measures where its load is repaid.", "",
              f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end of the run"
              + (": **timed under load** (other jobs share the cores): absolute times are inflated"
                 + ("; at this load even the ratios are noisy (the baseline and the batches are timed minutes apart): "
                    "rerun on an idle machine for the reference numbers." if load[0] > 4 else "; the ratios, measured in one run, hold.")
                 if loaded else ".")]
    markdown = "\n".join(lines) + "\n"
    payload = {"baseline": BASELINE, "cases": cases, "batch_size": sweep, "simplex_profile": profile,
               "first_call_s": {"import": imported, "first_compiled_call": first}, "load_average": load, "loaded": loaded}
    path = write_results("closure", payload, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")
    for name, r in cases.items():
        if r["identical_verdicts"]["compiled_vs_simplex"] != 1.0 or r["identical_verdicts"]["compiled_vs_single"] != 1.0:
            raise SystemExit(f"{name}: batch and single verdicts differ")


if __name__ == "__main__":
    main()
