"""Force-closure verdicts per grasp: the homework's cvxpy-per-call LP vs gradelib.

Baseline: ``homework_force_closure`` builds the wrench matrix with Python loops and a new cvxpy
problem (Clarabel) for every grasp, as the homework's starter code does. Compared in the same run:
``gradelib.closure.is_in_force_closure`` (one HiGHS LP per grasp) and
``is_in_force_closure_batch`` (all grasps at once). Grasps: contacts on the unit sphere (3-D) or
circle (2-D), inward normals perturbed by Gaussian noise (sigma 0.3), friction U(0.2, 1).

    python benchmarks/closure.py            # 10,000 grasps per case, results/closure.{json,md}
    python benchmarks/closure.py --smoke    # seconds; results/closure.smoke.*
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cvxpy as cp
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import per_call_seconds, write_results  # noqa: E402

from gradelib.closure import is_in_force_closure, is_in_force_closure_batch  # noqa: E402
from gradelib.geometry import contact_frame  # noqa: E402

BASELINE = "cvxpy LP built per call (homework approach, Clarabel)"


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


def run_case(n, contacts, dim, seed):
    forces, points, mus = random_grasps(n, contacts, dim, seed)
    idx = range(n)
    verdicts = {}
    t_base = per_call_seconds(lambda i: verdicts.setdefault("baseline", []).append(homework_force_closure(forces[i], points[i], mus[i])), idx)
    t_single = per_call_seconds(lambda i: verdicts.setdefault("single", []).append(is_in_force_closure(forces[i], points[i], mus[i])), idx)
    t_batch = per_call_seconds(lambda _: verdicts.__setitem__("batch", is_in_force_closure_batch(forces, points, mus)), [0]) / n
    base, single, batch = (np.asarray(verdicts[k]) for k in ("baseline", "single", "batch"))
    return {
        "grasps": n,
        "contacts": contacts,
        "dimension": dim,
        "closure_fraction": float(batch.mean()),
        "us_per_grasp": {"baseline": t_base * 1e6, "is_in_force_closure": t_single * 1e6, "is_in_force_closure_batch": t_batch * 1e6},
        "speedup_vs_baseline": {"is_in_force_closure": t_base / t_single, "is_in_force_closure_batch": t_base / t_batch},
        "identical_verdicts": {"batch_vs_single": float(np.mean(batch == single)), "single_vs_baseline": float(np.mean(single == base))},
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a few grasps, seconds")
    args = parser.parse_args(argv)
    n = 40 if args.smoke else 10_000
    cases = {"spatial 3-contact": run_case(n, 3, 3, seed=1), "planar 2-contact": run_case(n, 2, 2, seed=2)}
    lines = [f"# Force-closure benchmark ({n} grasps per case)", "", f"Baseline: {BASELINE}.", "",
             "| case | closure | baseline us | single us | batch us | batch speed-up | batch == single | single == baseline |",
             "|---|---|---|---|---|---|---|---|"]
    for name, r in cases.items():
        us, sp, same = r["us_per_grasp"], r["speedup_vs_baseline"], r["identical_verdicts"]
        lines.append(f"| {name} | {r['closure_fraction']:.1%} | {us['baseline']:.0f} | {us['is_in_force_closure']:.0f} | "
                     f"{us['is_in_force_closure_batch']:.2f} | {sp['is_in_force_closure_batch']:.0f}x | {same['batch_vs_single']:.2%} | {same['single_vs_baseline']:.2%} |")
    markdown = "\n".join(lines) + "\n"
    path = write_results("closure", {"baseline": BASELINE, "cases": cases}, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")
    for name, r in cases.items():
        if r["identical_verdicts"]["batch_vs_single"] != 1.0:
            raise SystemExit(f"{name}: batch and single verdicts differ")


if __name__ == "__main__":
    main()
