"""Grasp metrics against real lift trials (Baxter, parallel jaw): what they explain, what they miss.

Data: the shipped ``data/lab/{pawn,nozzle}.ply`` and ``data/lab/{pawn,nozzle}_grasps.npz`` (five grasps
per object, five lifts each; see ``data/README.md``). Parameters: the lab's friction mu = 0.5 and
mass 0.25 kg; the torsional friction length is the course's pad value ``gradelib.metrics.PAD_GAMMA``
(1.33 mm, argued in lesson 06), not the lab's 0.1 (which, read as a length, is a 30 cm patch); the
table over gamma shows what moves with it. Mesh normals point outward and are flipped by
``gradelib.metrics.two_finger_metrics`` (gradelib's normals point into the object).

Metrics per grasp (``gradelib.lab_report.lab_trial_rows``, the same computation as lesson 06):
soft-finger two-contact force closure, Ferrari-Canny (L1, soft fingers), gravity resistance
(smallest largest normal force holding the weight, soft fingers; inf when impossible), robust force
closure (Monte Carlo on the mesh: 2 mm position noise, friction multiplied by exp(N(0, 0.2^2))), the
soft grasp map's minimum singular value (torques over the object's radius), and the lever arm of
gravity about the jaw axis. Separation (``gradelib.lab_report.separation_table``): ROC AUC over the 50
lifts and Spearman rank correlation with the success counts, each with a 95% bootstrap interval over
GRASPS (the five lifts of a grasp share its metric value: they are not independent) and a
permutation p-value (scores permuted over the ten grasps); gravity resistance and lever arm are
negated (lower is better). Baseline: the constant predictor (AUC 0.5). The lab's recorded gripper
poses are compared with ``gradelib.planning.grasp_frame`` for the same contacts.

    python benchmarks/real_trials.py [--smoke]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib.shipped_data import LAB_OBJECTS, lab_grasps  # noqa: E402
from gradelib.metrics import METRICS, PAD_GAMMA
from gradelib.lab_report import gamma_sensitivity, lab_trial_rows, separation_table  # noqa: E402
from gradelib.planning import grasp_frame, lab_mesh, rotation_angle  # noqa: E402

MU, GAMMA, MASS = 0.5, PAD_GAMMA, 0.25
LAB_GAMMA = 0.1  # the lab's value, read as a length
GAMMAS = (0.0005, PAD_GAMMA, 0.002, 0.003, 0.005, LAB_GAMMA)
BASELINE = "constant predictor (ROC AUC 0.5)"


def _fmt(v: dict, key: str) -> str:
    lo, hi = v[f"{key}_ci"]
    return f"{v[key]:.2f} ({lo:.2f} to {hi:.2f}), p {v[f'{key}_p']:.2f}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    samples, resamples, permutations = (50, 100, 100) if args.smoke else (2000, 2000, 5000)
    grasps = {name: lab_grasps(name) for name in LAB_OBJECTS}
    meshes = {name: lab_mesh(name) for name in LAB_OBJECTS}
    rows = lab_trial_rows(grasps, meshes, MU, GAMMA, MASS, sigma_position=0.002, sigma_mu=0.2, samples=samples)
    separation = separation_table(rows, METRICS, resamples, permutations)
    sensitivity = gamma_sensitivity(grasps, meshes, GAMMAS, MU, MASS, resamples, permutations)
    frames = []
    for name in LAB_OBJECTS:
        z, mesh = grasps[name], meshes[name]
        com = mesh.center_mass if mesh.is_watertight else mesh.vertices.mean(axis=0)
        for g in range(len(z["results"])):
            ours = grasp_frame(z["grasp_vertices"][g][0], z["grasp_vertices"][g][1], com)
            lab = z["tip_poses"][g]
            angle = min(rotation_angle(lab[:3, :3], ours[:3, :3] @ np.diag(s)) for s in ([1, 1, 1], [-1, -1, 1]))
            frames.append({"object": name, "grasp": g, "origin_distance_m": float(np.linalg.norm(lab[:3, 3] - ours[:3, 3])),
                           "rotation_difference_deg": float(np.degrees(angle)),
                           "y_axis_angle_deg": float(np.degrees(np.arccos(min(1.0, abs(lab[:3, 1] @ ours[:3, 1])))))})
    lines = ["# Grasp metrics vs real lift trials (10 grasps x 5 lifts, Baxter)", "", f"Baseline: {BASELINE}. "
             f"mu {MU}, gamma {1000 * GAMMA:.2f} mm (metrics.PAD_GAMMA), mass {MASS} kg; intervals: 95% bootstrap over the "
             f"10 grasps ({resamples} resamples), p: permutation over grasps ({permutations}).", "",
             "| metric | ROC AUC (50 lifts), 95% CI, p | Spearman vs successes, 95% CI, p | excludes chance |", "|---|---|---|---|"]
    for n in METRICS:
        v = separation[n]
        lines.append(f"| {n} | {_fmt(v, 'auc')} | {_fmt(v, 'spearman')} | {'yes' if v['excludes_chance'] else 'no'} |")
    lines += ["", "| object | grasp | successes | FC | eps L1 | gravity N | robust FC | sigma_min | lever arm mm |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['object']} | {r['grasp']} | {r['successes']}/5 | {r['force_closure']:.0f} | {r['ferrari_canny_L1']:.4f} | "
                     f"{r['gravity_resistance_N']:.2f} | {r['robust_force_closure']:.2f} | {r['min_singular_value']:.3f} | "
                     f"{1000 * r['lever_arm_m']:.1f} |")
    lines += ["", "What moves with gamma (robust FC, FC, sigma_min and lever arm do not depend on it):", "",
              "| gamma mm | Ferrari-Canny AUC, 95% CI, p | gravity resistance AUC, 95% CI, p |", "|---|---|---|"]
    for g, v in sensitivity.items():
        lines.append(f"| {1000 * g:.2f}{' (PAD_GAMMA)' if g == PAD_GAMMA else ' (the lab 0.1)' if g == LAB_GAMMA else ''} | "
                     f"{_fmt(v['ferrari_canny_L1'], 'auc')} | {_fmt(v['gravity_resistance_N'], 'auc')} |")
    lines += ["", "Lab gripper poses vs gradelib.planning.grasp_frame for the same contacts: origin distance "
              f"max {max(f['origin_distance_m'] for f in frames) * 1000:.2f} mm; jaw axis angle max {max(f['y_axis_angle_deg'] for f in frames):.2f} deg; "
              f"full rotation difference median {np.median([f['rotation_difference_deg'] for f in frames]):.1f} deg "
              "(the approach direction differs: the lab approached from above, gradelib toward the centre of mass)."]
    markdown = "\n".join(lines) + "\n"
    sens_json = {str(g): {k: {kk: vv for kk, vv in v.items()} for k, v in d.items()} for g, d in sensitivity.items()}
    path = write_results("real_trials", {"baseline": BASELINE, "parameters": {"mu": MU, "gamma": GAMMA, "mass_kg": MASS,
                                                                              "samples": samples, "resamples": resamples,
                                                                              "permutations": permutations},
                                         "grasps": rows, "separation": separation, "gamma_sensitivity": sens_json,
                                         "frames": frames}, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
