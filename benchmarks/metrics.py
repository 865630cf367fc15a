"""Robust force closure and Ferrari-Canny per grasp: the fast methods against their references, in one run.

Robust force closure (issue 17: at most 5 ms per 3-contact grasp with 1000 samples, at most 0.5 ms
for the lab's two soft fingers, identical success counts): ``robust_force_closure(method="batch")``
against ``method="loop"`` (the reference: one test per noisy sample, the homework's LP
``is_in_force_closure`` or the closed form, on the same draws). Grasps: three contacts on the unit
sphere with inward normals perturbed (sigma 0.3), friction 0.8, in force closure; noise 1 cm
positions, 0.1 rad normal tilt, friction x exp(N(0, 0.1^2)). The lab's fingers: two opposed soft
contacts 6 cm apart, mu 0.5, ``PAD_GAMMA``, 2 mm position noise, friction x exp(N(0, 0.2^2)); timed
without a mesh (the closed form vectorised over the samples) and, for the record, projected onto
the lab's nozzle scan (trimesh's closest-point query then dominates).

Ferrari-Canny L-infinity (issue 17: at most 20 ms per 3-contact grasp with 8 edges, equal to the
hull to 1e-9 relative on at least 1,000 random grasps): ``method="facets"`` (the support function
over candidate facet normals) against ``method="hull"`` (qhull on the 729-point Minkowski sum) on
1,000 grasps from the generator above (in and out of closure); L1 timed beside. Five contacts
(issue 18: 88 s inside qhull): the facet method timed, the hull refused by its size limit.

    python benchmarks/metrics.py [--smoke]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib.closure import is_in_force_closure  # noqa: E402
from gradelib.metrics import PAD_GAMMA, ferrari_canny, robust_force_closure  # noqa: E402

BASELINE = "robust_force_closure(method='loop'): one force-closure test per noisy sample, the same draws"
BASELINE_LINF = "ferrari_canny(norm='Linf', method='hull'): qhull on every point of the Minkowski sum"
MU, SP, SN, SM = 0.8, 0.01, 0.1, 0.1
TARGETS_MS = {"robust_3_contacts": 5.0, "robust_soft_pair": 0.5, "linf_3_contacts_8_edges": 20.0}


def grasp(rng, closed=True):
    """Three contacts on the unit sphere, inward normals perturbed by 0.3 (in force closure if ``closed``)."""
    while True:
        P = rng.normal(size=(3, 3))
        P /= np.linalg.norm(P, axis=1, keepdims=True)
        N = -P + 0.3 * rng.normal(size=(3, 3))
        if not closed or is_in_force_closure(N, P, MU):
            return P, N


def timed(fn, repeats):
    """Median wall time of ``fn()`` over ``repeats`` calls (s), and its last result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def robust_rows(grasps, samples, repeats):
    rng = np.random.default_rng(0)
    rows = []
    P, N = grasp(np.random.default_rng(99))  # load the compiled kernel once per process, outside the timings
    robust_force_closure(P, N, MU, sigma_position=SP, samples=10, closure_method="compiled")
    for g in range(grasps):
        P, N = grasp(rng)
        kw = dict(sigma_position=SP, sigma_normal=SN, sigma_mu=SM, samples=samples, seed=g)
        t_loop, loop = timed(lambda: robust_force_closure(P, N, MU, method="loop", **kw), 1)
        # the numpy batch named explicitly: once the kernel is loaded, "auto" runs compiled too
        t_batch, batch = timed(lambda: robust_force_closure(P, N, MU, closure_method="simplex", **kw), repeats)
        t_comp, comp = timed(lambda: robust_force_closure(P, N, MU, closure_method="compiled", **kw), repeats)
        rows.append({"grasp": g, "successes_loop": round(loop["p"] * samples), "successes_batch": round(batch["p"] * samples),
                     "successes_compiled": round(comp["p"] * samples),
                     "p": batch["p"], "ci": batch["ci"], "ms_loop": 1e3 * t_loop, "ms_batch": 1e3 * t_batch,
                     "ms_compiled": 1e3 * t_comp, "speedup": t_loop / t_batch, "speedup_compiled": t_loop / t_comp})
    return rows


def soft_pair(samples, repeats, smoke):
    from gradelib.shipped_data import lab_grasps
    from gradelib.planning import lab_mesh

    c = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0]])
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    kw = dict(sigma_position=0.002, sigma_mu=0.2, samples=samples, gamma=PAD_GAMMA, seed=0)
    t_batch, batch = timed(lambda: robust_force_closure(c, n, 0.5, **kw), repeats)
    t_loop, loop = timed(lambda: robust_force_closure(c, n, 0.5, method="loop", **kw), 1)
    mesh = lab_mesh("nozzle")
    z = lab_grasps("nozzle")
    cm, nm = np.asarray(z["grasp_vertices"][0], float), -np.asarray(z["normals"][0], float)
    t_mesh, on_mesh = timed(lambda: robust_force_closure(cm, nm, 0.5, mesh=mesh, **kw), 1 if smoke else 3)
    t_mesh_loop, on_mesh_loop = timed(lambda: robust_force_closure(cm, nm, 0.5, mesh=mesh, method="loop", **kw), 1)
    return {"samples": samples, "ms_batch": 1e3 * t_batch, "ms_loop": 1e3 * t_loop, "speedup": t_loop / t_batch,
            "successes_batch": round(batch["p"] * samples), "successes_loop": round(loop["p"] * samples),
            "mesh": {"object": "nozzle", "grasp": 0, "faces": int(len(mesh.faces)), "ms_batch": 1e3 * t_mesh,
                     "ms_loop": 1e3 * t_mesh_loop, "successes_batch": round(on_mesh["p"] * samples),
                     "successes_loop": round(on_mesh_loop["p"] * samples)}}


def linf_rows(count):
    rng = np.random.default_rng(1)
    rows = []
    for g in range(count):
        P, N = grasp(rng, closed=False)
        t0 = time.perf_counter()
        fast = ferrari_canny(N, P, MU, "Linf", 8)
        t1 = time.perf_counter()
        hull = ferrari_canny(N, P, MU, "Linf", 8, method="hull")
        t2 = time.perf_counter()
        l1 = ferrari_canny(N, P, MU, "L1", 8)
        t3 = time.perf_counter()
        rows.append({"grasp": g, "eps_facets": fast, "eps_hull": hull, "eps_L1": l1,
                     "ms_facets": 1e3 * (t1 - t0), "ms_hull": 1e3 * (t2 - t1), "ms_L1": 1e3 * (t3 - t2)})
    return rows


def agreement(rows):
    """Largest relative difference where the hull's epsilon is positive; zeros matched outside closure."""
    closed = [r for r in rows if r["eps_hull"] > 1e-12]
    rel = max((abs(r["eps_facets"] - r["eps_hull"]) / r["eps_hull"] for r in closed), default=0.0)
    zeros_matched = all(r["eps_facets"] == 0.0 for r in rows if r["eps_hull"] <= 1e-12)
    return {"grasps": len(rows), "in_closure": len(closed), "max_relative_difference": rel, "zeros_matched": zeros_matched}


def five_contacts(smoke):
    rng = np.random.default_rng(2)
    out = []
    for edges in ((4,) if smoke else (4, 8)):
        P = rng.normal(size=(5, 3))
        N = -P + 0.3 * rng.normal(size=(5, 3))
        t0 = time.perf_counter()
        eps = ferrari_canny(N, P, MU, "Linf", edges)
        seconds = time.perf_counter() - t0
        try:
            ferrari_canny(N, P, MU, "Linf", edges, method="hull")
            refused = False
        except ValueError:
            refused = True
        out.append({"num_edges": edges, "eps": eps, "seconds_facets": seconds, "hull_refused": refused})
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    grasps, samples, repeats, linf_count = (2, 100, 3, 2) if args.smoke else (5, 1000, 7, 1000)  # smoke: each path once or twice
    load_start = os.getloadavg()
    robust = robust_rows(grasps, samples, repeats)
    soft = soft_pair(samples, 10 if args.smoke else 50, args.smoke)
    linf = linf_rows(linf_count)
    agree = agreement(linf)
    many = five_contacts(args.smoke)
    load_end = os.getloadavg()
    loaded = max(load_start[0], load_end[0]) > 1.5
    med = {k: float(np.median([r[k] for r in linf])) for k in ("ms_facets", "ms_hull", "ms_L1")}
    med_robust = float(np.median([r["ms_compiled"] for r in robust]))
    med_robust_numpy = float(np.median([r["ms_batch"] for r in robust]))
    identical = all(r["successes_loop"] == r["successes_batch"] == r["successes_compiled"] for r in robust) and \
        soft["successes_loop"] == soft["successes_batch"] and soft["mesh"]["successes_loop"] == soft["mesh"]["successes_batch"]
    measured = {"robust_3_contacts": med_robust, "robust_soft_pair": soft["ms_batch"], "linf_3_contacts_8_edges": med["ms_facets"]}

    from gradelib.planning import course_objects, sample_mesh_grasps

    sampler = {}
    for name, mesh in course_objects().items():
        n = 100 if args.smoke else 2000
        t0 = time.perf_counter()
        contacts, _ = sample_mesh_grasps(mesh, n, width=(0.0, 0.075), seed=0)
        dt = time.perf_counter() - t0
        sampler[name] = {"samples": n, "candidates": int(len(contacts)), "candidates_per_second": len(contacts) / dt}

    lines = [f"# Robust force closure and Ferrari-Canny per grasp ({grasps} grasps x {samples} samples; {linf_count} grasps for L-infinity)", "",
             f"Load average {load_start[0]:.1f} at the start, {load_end[0]:.1f} at the end (1 min) on {os.cpu_count()} cores"
             + (": **timed under load** (other jobs share the cores): absolute times are inflated, the ratios of one run hold."
                if loaded else "."), "",
             "| target (issue 17) | measured (median) | budget | met |", "|---|---|---|---|"]
    labels = {"robust_3_contacts": f"robust force closure, 3 contacts, {samples} samples (closure_method='compiled')",
              "robust_soft_pair": f"robust force closure, the lab's two soft fingers, {samples} samples (no mesh)",
              "linf_3_contacts_8_edges": "Ferrari-Canny L-infinity, 3 contacts, 8 edges"}
    for k, label in labels.items():
        lines.append(f"| {label} | {measured[k]:.2f} ms | {TARGETS_MS[k]:.1f} ms | {'yes' if measured[k] <= TARGETS_MS[k] else 'no'} |")
    lines += ["", f"Baseline (robust): {BASELINE}. Identical success counts in every case (loop, numpy batch, compiled "
              f"batch): {identical}. The numpy batch (closure_method='simplex', the default "
              f"before issue 29; 'auto' is now the compiled kernel) takes {med_robust_numpy:.1f} ms (median).", "",
              "| grasp | successes loop / batch / compiled | P (95% CI) | loop ms | batch ms | compiled ms | speed-up batch, compiled |",
              "|---|---|---|---|---|---|---|"]
    for r in robust:
        lines.append(f"| {r['grasp']} | {r['successes_loop']} / {r['successes_batch']} / {r['successes_compiled']} | "
                     f"{r['p']:.3f} ({r['ci'][0]:.3f}-{r['ci'][1]:.3f}) | "
                     f"{r['ms_loop']:.0f} | {r['ms_batch']:.2f} | {r['ms_compiled']:.2f} | {r['speedup']:.0f}x, {r['speedup_compiled']:.0f}x |")
    m = soft["mesh"]
    lines += ["", f"The lab's two soft fingers ({samples} samples): batch {soft['ms_batch']:.3f} ms, loop {soft['ms_loop']:.1f} ms "
              f"({soft['speedup']:.0f}x), successes {soft['successes_batch']} / {soft['successes_loop']}. Projected onto the "
              f"nozzle scan ({m['faces']} faces, recorded grasp 0): {m['ms_batch']:.0f} ms batch, {m['ms_loop']:.0f} ms loop "
              f"(successes {m['successes_batch']} / {m['successes_loop']}): trimesh's closest-point query, not the test, is the cost.",
              "", f"Ferrari-Canny L-infinity, 8 edges, {agree['grasps']} random 3-contact grasps ({agree['in_closure']} in force closure): "
              f"facet normals {med['ms_facets']:.2f} ms, hull {med['ms_hull']:.0f} ms per grasp (median; "
              f"{med['ms_hull'] / med['ms_facets']:.0f}x); L1 {med['ms_L1']:.2f} ms. Baseline: {BASELINE_LINF}. "
              f"Largest relative difference where epsilon > 0: {agree['max_relative_difference']:.1e} (tolerance 1e-9); "
              f"exact zeros wherever the hull's epsilon is round-off (< 1e-12): {agree['zeros_matched']}.", "",
              "Five contacts (issue 18: the hull ran 88 s): " + "; ".join(
                  f"{r['num_edges']} edges {r['seconds_facets']:.2f} s by facet normals (epsilon {r['eps']:.4f}), hull "
                  + ("refused before qhull" if r["hull_refused"] else "ran") for r in many) + ".", "",
              "Mesh grasp sampler (ray casting, opening 0-75 mm): " + ", ".join(
                  f"{k} {v['candidates_per_second']:.0f}/s" for k, v in sampler.items()) + " candidates per second."]
    markdown = "\n".join(lines) + "\n"
    payload = {"baseline": BASELINE, "baseline_linf": BASELINE_LINF, "samples": samples, "load_average_start": load_start,
               "load_average_end": load_end, "timed_under_load": loaded, "targets_ms": TARGETS_MS, "measured_ms": measured,
               "identical_counts": identical, "robust": robust, "soft_pair": soft, "linf_agreement": agree,
               "linf_median_ms": med, "robust_numpy_batch_median_ms": med_robust_numpy, "linf_grasps": linf, "five_contacts": many, "mesh_sampler": sampler}
    path = write_results("metrics", payload, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
