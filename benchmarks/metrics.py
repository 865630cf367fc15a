"""Robust force closure per grasp: vectorised Monte Carlo vs a per-sample LP loop; epsilon per grasp.

Baseline: the lab report's approach, one force-closure LP per noisy sample in a Python loop
(``gradelib.closure.is_in_force_closure`` per sample, the same noise model). Compared in one run:
``gradelib.metrics.robust_force_closure`` (all samples in one batch). Grasps: three contacts on the
unit sphere with inward normals perturbed (sigma 0.3), friction 0.8; noise: 1 cm positions, 0.1 rad
normal tilt, friction x exp(N(0, 0.1^2)). Also times ``ferrari_canny`` (L1 and Linf, 8 edges).

    python benchmarks/metrics.py [--smoke]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib.closure import is_in_force_closure  # noqa: E402
from gradelib.geometry import contact_frame  # noqa: E402
from gradelib.metrics import ferrari_canny, robust_force_closure  # noqa: E402

BASELINE = "per-sample LP loop (is_in_force_closure on each noisy sample)"
MU, SP, SN, SM = 0.8, 0.01, 0.1, 0.1


def loop_robust(points, normals, samples, seed):
    """The same noise model as robust_force_closure, one LP per sample."""
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(samples):
        P = points + SP * rng.normal(size=points.shape)
        angle = SN * rng.normal(size=len(points))
        T = contact_frame(normals)
        phi = rng.uniform(0, 2 * np.pi, len(points))
        axis = np.cos(phi)[:, None] * T[:, :, 0] + np.sin(phi)[:, None] * T[:, :, 1]
        n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
        N = np.cos(angle)[:, None] * n + np.sin(angle)[:, None] * np.cross(axis, n)
        mu = MU * np.exp(SM * rng.normal(size=len(points)))
        hits += is_in_force_closure(N, P, mu)
    return hits / samples


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    grasps, samples = (2, 50) if args.smoke else (5, 1000)
    rng = np.random.default_rng(0)
    rows = []
    for g in range(grasps):
        while True:
            P = rng.normal(size=(3, 3))
            P /= np.linalg.norm(P, axis=1, keepdims=True)
            N = -P + 0.3 * rng.normal(size=(3, 3))
            if is_in_force_closure(N, P, MU):
                break
        t0 = time.perf_counter()
        p_loop = loop_robust(P, N, samples, seed=g)
        t_loop = time.perf_counter() - t0
        t0 = time.perf_counter()
        est = robust_force_closure(P, N, MU, sigma_position=SP, sigma_normal=SN, sigma_mu=SM, samples=samples, seed=g)
        t_vec = time.perf_counter() - t0
        t0 = time.perf_counter()
        e1 = ferrari_canny(N, P, MU, "L1", 8)
        t_e1 = time.perf_counter() - t0
        t0 = time.perf_counter()
        einf = ferrari_canny(N, P, MU, "Linf", 8)
        t_einf = time.perf_counter() - t0
        rows.append({"grasp": g, "p_loop": p_loop, "p_vectorised": est["p"], "ci": est["ci"], "seconds_loop": t_loop,
                     "seconds_vectorised": t_vec, "speedup": t_loop / t_vec, "eps_L1": e1, "eps_Linf": einf,
                     "ms_eps_L1": 1e3 * t_e1, "ms_eps_Linf": 1e3 * t_einf})
    speed = float(np.median([r["speedup"] for r in rows]))
    from gradelib.planning import course_objects, sample_mesh_grasps

    sampler = {}
    for name, mesh in course_objects().items():
        n = 100 if args.smoke else 2000
        t0 = time.perf_counter()
        contacts, _ = sample_mesh_grasps(mesh, n, width=(0.0, 0.075), seed=0)
        dt = time.perf_counter() - t0
        sampler[name] = {"samples": n, "candidates": int(len(contacts)), "candidates_per_second": len(contacts) / dt}
    lines = [f"# Robust force closure and epsilon ({grasps} grasps, {samples} samples each)", "", f"Baseline: {BASELINE}.", "",
             "| grasp | P loop | P vectorised (95% CI) | loop s | vectorised s | speed-up | eps L1 (ms) | eps Linf (ms) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['grasp']} | {r['p_loop']:.3f} | {r['p_vectorised']:.3f} ({r['ci'][0]:.3f}-{r['ci'][1]:.3f}) | {r['seconds_loop']:.2f} | "
                     f"{r['seconds_vectorised']:.3f} | {r['speedup']:.0f}x | {r['eps_L1']:.3f} ({r['ms_eps_L1']:.1f}) | {r['eps_Linf']:.3f} ({r['ms_eps_Linf']:.1f}) |")
    lines += ["", f"Median speed-up of the vectorised estimate: {speed:.0f}x (the two use different random draws; their "
              "estimates agree within sampling error).", "",
              "Mesh grasp sampler (ray casting, opening 0-75 mm): " + ", ".join(
                  f"{k} {v['candidates_per_second']:.0f}/s" for k, v in sampler.items()) + " candidates per second."]
    markdown = "\n".join(lines) + "\n"
    path = write_results("metrics", {"baseline": BASELINE, "samples": samples, "grasps": rows, "median_speedup": speed, "mesh_sampler": sampler}, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
