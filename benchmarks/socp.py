"""Grasp-force optimisation per solve: cvxpy built per call vs gradelib's fast path and precompute.

Baseline: ``grasp_optimization_cvxpy`` (the lesson's cvxpy model, built and compiled on every
call, Clarabel). Compared in the same run: ``grasp_optimization`` on repeated calls (after one warm-up call; one Clarabel
solver per problem shape, updated in place) and a query of ``precompute_force_closure``'s returned
function. Grasps: M = 2 (antipodal pairs on a line through the origin, so the precomputed unit
wrenches other than the torque about that line exist), M = 3, 4 (random force-closure grasps on
the unit sphere), friction 0.8. External wrenches: minus the wrench of random admissible contact
forces, so every query is resistible. Also reports the heuristic's suboptimality (its largest
force over the SOCP optimum).

    python benchmarks/socp.py            # full run, results/socp.{json,md}
    python benchmarks/socp.py --smoke    # seconds
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import per_call_seconds, write_results  # noqa: E402

from gradelib.closure import is_in_force_closure  # noqa: E402
from gradelib.geometry import contact_frame, wrench  # noqa: E402
from gradelib.socp import grasp_optimization, grasp_optimization_cvxpy, precompute_force_closure  # noqa: E402

BASELINE = "cvxpy problem built per call (grasp_optimization_cvxpy, Clarabel)"
MU = 0.8


def make_grasp(rng, M):
    if M == 2:
        r = rng.uniform(0.02, 0.06, 2)
        points = np.array([[-r[0], 0, 0], [r[1], 0, 0]])
        normals = np.array([[1.0, 0, 0], [-1.0, 0, 0]]) + 0.2 * rng.normal(size=(2, 3))
        return normals, points
    while True:
        points = rng.normal(size=(M, 3))
        points /= np.linalg.norm(points, axis=1, keepdims=True)
        normals = -points + 0.3 * rng.normal(size=(M, 3))
        if is_in_force_closure(normals, points, MU):
            return normals, points


def resistible_wrenches(rng, normals, points, count):
    """-(wrench of random forces inside the friction cones): always resistible."""
    T = contact_frame(normals)
    M = len(points)
    out = []
    for _ in range(count):
        fn = rng.uniform(0.1, 1.0, M)
        angle = rng.uniform(0, 2 * np.pi, M)
        ft = MU * rng.uniform(0, 1, M) * fn
        local = np.stack([ft * np.cos(angle), ft * np.sin(angle), fn], axis=1)
        world = np.einsum("mij,mj->mi", T, local)
        out.append(-wrench(world, points).sum(axis=0))
    return out


def run(M, grasps, queries, seed):
    rng = np.random.default_rng(seed)
    t_base = t_fast = t_query = 0.0
    ratios, answered, total = [], 0, 0
    for _ in range(grasps):
        normals, points = make_grasp(rng, M)
        ws = resistible_wrenches(rng, normals, points, queries)
        grasp_optimization_cvxpy(normals, points, MU, ws[0])  # warm-up: imports, first solver build
        grasp_optimization(normals, points, MU, ws[0])
        t_base += per_call_seconds(lambda w: grasp_optimization_cvxpy(normals, points, MU, w), ws)
        optima = []
        t_fast += per_call_seconds(lambda w: optima.append(np.linalg.norm(grasp_optimization(normals, points, MU, w), axis=1).max()), ws)
        force_closure = precompute_force_closure(normals, points, MU)
        usable = []
        for w, opt in zip(ws, optima):
            total += 1
            try:
                ratios.append(np.linalg.norm(force_closure(w), axis=1).max() / opt)
                usable.append(w)
            except Exception:
                continue
        answered += len(usable)
        t_query += per_call_seconds(force_closure, usable) if usable else 0.0
    t_base, t_fast, t_query = t_base / grasps, t_fast / grasps, t_query / grasps
    ratios = np.array(ratios)
    return {
        "contacts": M,
        "grasps": grasps,
        "queries_per_grasp": queries,
        "us_per_solve": {"baseline": t_base * 1e6, "grasp_optimization": t_fast * 1e6, "precomputed_query": t_query * 1e6},
        "speedup_vs_baseline": {"grasp_optimization": t_base / t_fast, "precomputed_query": t_base / t_query},
        "heuristic": {"answered_fraction": answered / total, "median_suboptimality": float(np.median(ratios)),
                      "worst_suboptimality": float(ratios.max()), "best_ratio": float(ratios.min())},
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    grasps, queries = (1, 5) if args.smoke else (10, 100)
    cases = {str(M): run(M, grasps, queries, seed=M) for M in (2, 3, 4)}
    lines = [f"# Grasp-force optimisation benchmark ({grasps} grasps x {queries} wrenches per contact count)", "",
             f"Baseline: {BASELINE}.", "",
             "| contacts | baseline us | grasp_optimization us | speed-up | precomputed query us | speed-up | heuristic median / worst |",
             "|---|---|---|---|---|---|---|"]
    for M, r in cases.items():
        us, sp, h = r["us_per_solve"], r["speedup_vs_baseline"], r["heuristic"]
        lines.append(f"| {M} | {us['baseline']:.0f} | {us['grasp_optimization']:.0f} | {sp['grasp_optimization']:.0f}x | "
                     f"{us['precomputed_query']:.1f} | {sp['precomputed_query']:.0f}x | {h['median_suboptimality']:.2f}x / {h['worst_suboptimality']:.2f}x |")
    load = os.getloadavg()
    loaded = load[0] > 1.5
    lines += ["", "Problems include the push cones `f_n >= 0` (issue 13) and are solved as posed (inside `socp.SOLVER_RANGE`).",
              "", f"Load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) on {os.cpu_count()} cores at the end of the run"
              + (": **timed under load** (other jobs share the cores): absolute times are inflated; the ratios, measured in one run, hold "
                 "only roughly (the baseline and the fast path are timed in turn)." if loaded else ".")]
    markdown = "\n".join(lines) + "\n"
    path = write_results("socp", {"baseline": BASELINE, "friction": MU, "cases": cases, "load_average": load, "loaded": loaded},
                         args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")
    if any(r["heuristic"]["best_ratio"] < 1 - 1e-5 for r in cases.values()):
        raise SystemExit("the heuristic beat the optimum: a bug")


if __name__ == "__main__":
    main()
