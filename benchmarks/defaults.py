"""Do the default settings reach the fast kernels? Force closure of 1,000-grasp batches and 1,000-sample robust force
closure with every argument left at its default, in one fresh process, the compiled kernel's load counted once.

Baseline: ``gradelib.closure.is_in_force_closure``, one HiGHS LP per grasp (what a loop over grasps costs). Measured
in two fresh interpreters sharing an empty numba cache: the first compiles the kernel (a new machine), the second
loads it from the cache (every later process, so that its import and machine code are paid where a lesson pays them):

* ``is_in_force_closure_batch`` with its defaults on ``calls`` batches of 1,000 random spatial 3-contact grasps: the
  first call (it loads the kernel) and the later ones, and the same batches with ``method="simplex"`` (the numpy
  simplex: what the default was before issue 29);
* the break-even: the load divided by the time the kernel saves per grasp over the numpy simplex, the number of
  grasps after which the default has paid for its first call;
* ``metrics.robust_force_closure`` with 1,000 samples of three hard contacts (the LP path), defaults against
  ``closure_method="simplex"``.

    python benchmarks/defaults.py            # results/defaults.{json,md}
    python benchmarks/defaults.py --smoke    # seconds; results/defaults.smoke.*
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "one HiGHS LP per grasp (gradelib.closure.is_in_force_closure in a loop)"

CHILD = r"""
import json, sys, time
start = time.perf_counter()
import numpy as np
from gradelib import closure, metrics
imported = time.perf_counter() - start
calls, single_grasps = int(sys.argv[1]), int(sys.argv[2])


def grasps(n, seed):  # as benchmarks/closure.py: contacts on the unit sphere, inward normals with noise, friction U(0.2, 1)
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 3, 3))
    points /= np.linalg.norm(points, axis=2, keepdims=True)
    return -points + 0.3 * rng.normal(size=points.shape), points, rng.uniform(0.2, 1.0, (n, 3))


batches = [grasps(1000, seed) for seed in range(calls)]
default, simplex = [], []
for F, P, MU in batches:
    t = time.perf_counter(); a = closure.is_in_force_closure_batch(F, P, MU); default.append(time.perf_counter() - t)
    t = time.perf_counter(); b = closure.is_in_force_closure_batch(F, P, MU, method="simplex"); simplex.append(time.perf_counter() - t)
    assert np.array_equal(a, b)
F, P, MU = batches[0]
t = time.perf_counter()
single = [closure.is_in_force_closure(F[g], P[g], MU[g]) for g in range(single_grasps)]
single_s = (time.perf_counter() - t) / single_grasps
assert single == list(closure.is_in_force_closure_batch(F[:single_grasps], P[:single_grasps], MU[:single_grasps]))
pts, nrm = P[0], -P[0]
robust = {}
for method in ("auto", "simplex"):
    metrics.robust_force_closure(pts, nrm, 0.5, sigma_position=0.01, samples=1000, closure_method=method)  # warm
    t = time.perf_counter()
    for seed in range(5):
        r = metrics.robust_force_closure(pts, nrm, 0.5, sigma_position=0.01, samples=1000, seed=seed, closure_method=method)
    robust[method] = (time.perf_counter() - t) / 5
print(json.dumps({"import_s": imported, "default_s": default, "simplex_s": simplex, "single_s": single_s,
                  "robust_default_s": robust["auto"], "robust_simplex_s": robust["simplex"],
                  "compiled_loaded": bool(closure._KERNELS)}))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="2 batches, 50 single LPs")
    args = parser.parse_args(argv)
    calls, singles = (2, 50) if args.smoke else (10, 500)
    import tempfile

    with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
        env = {k: v for k, v in os.environ.items() if k != "GRADELIB_FAST"}
        env["NUMBA_CACHE_DIR"] = cache  # empty: the first process compiles the kernel, as on a new machine
        runs = [json.loads(subprocess.run([sys.executable, "-c", CHILD, str(calls), str(singles)], cwd=ROOT, env=env,
                                          capture_output=True, text=True, timeout=1200, check=True).stdout.strip().splitlines()[-1])
                for _ in range(2)]
    compiling, r = runs  # the second process loads the kernel from the cache the first wrote (what every later process does)
    compile_first = compiling["default_s"][0] - sum(compiling["default_s"][1:]) / (calls - 1)
    first, later = r["default_s"][0], r["default_s"][1:]
    later_s = sum(later) / len(later)
    simplex_s = sum(r["simplex_s"]) / len(r["simplex_s"])
    load = first - later_s
    saved = simplex_s - later_s
    breakeven = load / (saved / 1000) if saved > 0 else float("inf")
    lesson_s = sum(r["default_s"])  # the kernel's load counted once, over the calls
    out = {
        "baseline": BASELINE,
        "calls": calls, "grasps_per_call": 1000, "compiled_loaded": r["compiled_loaded"],
        "single_lp_us_per_grasp": 1e6 * r["single_s"],
        "default_first_call_s": first, "default_later_us_per_grasp": 1e3 * later_s,
        "simplex_us_per_grasp": 1e3 * simplex_s,
        "default_speedup_after_load": r["single_s"] / (later_s / 1000),
        "default_speedup_load_counted_once": r["single_s"] * 1000 * calls / lesson_s,
        "simplex_speedup": r["single_s"] / (simplex_s / 1000),
        "load_s": load, "break_even_grasps": breakeven,
        "load_compiling_s": compile_first, "break_even_grasps_compiling": compile_first / (saved / 1000) if saved > 0 else float("inf"),
        "robust_1000_default_ms": 1e3 * r["robust_default_s"], "robust_1000_simplex_ms": 1e3 * r["robust_simplex_s"],
        "load_average": os.getloadavg(),
    }
    md = [f"# Default settings and the fast kernels ({calls} calls of 1,000 spatial 3-contact grasps, one fresh process)", "",
          f"Baseline: {BASELINE}: {out['single_lp_us_per_grasp']:.0f} us per grasp.", "",
          "| what | time | speed-up over the baseline |", "|---|---|---|",
          f"| `is_in_force_closure_batch` defaults, first call (loads the compiled kernel) | {first:.3f} s | "
          f"{r['single_s'] * 1000 / first:.0f}x |",
          f"| defaults, later calls | {out['default_later_us_per_grasp']:.2f} us per grasp | {out['default_speedup_after_load']:.0f}x |",
          f"| defaults over all {calls} calls, the load counted once | {lesson_s:.3f} s | {out['default_speedup_load_counted_once']:.0f}x |",
          f"| `method=\"simplex\"` (the numpy simplex, the old default below 50,000 grasps) | {out['simplex_us_per_grasp']:.2f} us per grasp | "
          f"{out['simplex_speedup']:.0f}x |",
          f"| `robust_force_closure`, 1,000 samples, 3 hard contacts, defaults | {out['robust_1000_default_ms']:.2f} ms | |",
          f"| the same with `closure_method=\"simplex\"` | {out['robust_1000_simplex_ms']:.2f} ms | |", "",
          f"Break-even: the first call's load, {load:.3f} s, is repaid after {breakeven:,.0f} grasps (the kernel saves "
          f"{saved / 1000 * 1e6:.2f} us per grasp over the numpy simplex); a process that decides fewer grasps in all would "
          f"have been faster with `method=\"simplex\"`. Importing gradelib.closure and metrics took {r['import_s']:.2f} s. "
          f"These are the second of two fresh processes; the first, with an empty numba cache (a new machine, or "
          f"`gradelib/closure.py` just edited), compiled the kernel: its first call's load was {compile_first:.2f} s, "
          f"repaid after {out['break_even_grasps_compiling']:,.0f} grasps.", "",
          f"Load average {out['load_average'][0]:.1f} / {out['load_average'][1]:.1f} / {out['load_average'][2]:.1f} (1/5/15 min) "
          f"on {os.cpu_count()} cores at the end of the run.", ""]
    path = write_results("defaults", out, args.smoke, "\n".join(md))
    print("\n".join(md))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
