"""Grasp metrics against real lift trials (Baxter, parallel jaw): what they explain, what they miss.

Data: the shipped ``data/lab/{pawn,nozzle}.ply`` and ``data/lab/{pawn,nozzle}_grasps.npz`` (five grasps
per object, five lifts each; see ``data/README.md``). Lab parameters: friction
mu = 0.5, torsional friction gamma = 0.1, mass 0.25 kg. Mesh normals point outward and are
flipped here (gradelib's normals point into the object).

Metrics per grasp: soft-finger two-contact force closure, Ferrari-Canny (L1, soft fingers),
gravity resistance (smallest largest normal force holding the weight, soft fingers; inf when
impossible), robust force closure (Monte Carlo on the mesh: 2 mm position noise, friction
multiplied by exp(N(0, 0.2^2))), the soft grasp map's minimum singular value, and the lever arm of
gravity about the jaw axis (``gradelib.metrics.two_finger_metrics``). Separation: Spearman rank correlation with the success
count, and ROC AUC over the 50 individual trials (a trial is positive when the lift succeeded;
higher metric = predicted success; gravity resistance and lever arm are negated, lower is better).
Baseline: the constant predictor (AUC 0.5). The lab's recorded gripper poses are compared with
``gradelib.planning.grasp_frame`` for the same contacts.

    python benchmarks/real_trials.py [--smoke]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib.datasets import LAB_OBJECTS, lab_grasps  # noqa: E402
from gradelib.metrics import roc_auc, two_finger_metrics  # noqa: E402
from gradelib.planning import grasp_frame, lab_mesh, rotation_angle  # noqa: E402

MU, GAMMA, MASS = 0.5, 0.1, 0.25
BASELINE = "constant predictor (ROC AUC 0.5)"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    args = parser.parse_args(argv)
    samples = 50 if args.smoke else 2000
    rows, frames = [], []
    for name in LAB_OBJECTS:
        mesh = lab_mesh(name)
        com = mesh.center_mass if mesh.is_watertight else mesh.vertices.mean(axis=0)
        z = lab_grasps(name)
        for g in range(len(z["results"])):
            m = two_finger_metrics(z["grasp_vertices"][g], z["normals"][g], MU, GAMMA, MASS, com, mesh=mesh,
                                   sigma_position=0.002, sigma_mu=0.2, samples=samples, seed=g)
            m.update(object=name, grasp=g, successes=int(z["results"][g].sum()), trials=z["results"][g].astype(int).tolist())
            rows.append(m)
            ours = grasp_frame(z["grasp_vertices"][g][0], z["grasp_vertices"][g][1], com)
            lab = z["tip_poses"][g]
            angle = min(rotation_angle(lab[:3, :3], ours[:3, :3] @ np.diag(s)) for s in ([1, 1, 1], [-1, -1, 1]))
            frames.append({"object": name, "grasp": g, "origin_distance_m": float(np.linalg.norm(lab[:3, 3] - ours[:3, 3])),
                           "rotation_difference_deg": float(np.degrees(angle)),
                           "y_axis_angle_deg": float(np.degrees(np.arccos(min(1.0, abs(lab[:3, 1] @ ours[:3, 1])))))})
    from scipy.stats import spearmanr

    names = ["force_closure", "ferrari_canny_L1", "gravity_resistance_N", "robust_force_closure", "min_singular_value", "lever_arm_m"]
    sign = {"gravity_resistance_N": -1.0, "lever_arm_m": -1.0}
    success = np.array([r["successes"] for r in rows])
    trial_labels = np.concatenate([r["trials"] for r in rows]).astype(bool)
    separation = {}
    for n in names:
        values = np.array([r[n] for r in rows], float)
        scored = sign.get(n, 1.0) * np.where(np.isinf(values), 1e6, values)
        rho = spearmanr(scored, success).statistic if np.ptp(scored) > 0 else float("nan")
        separation[n] = {"spearman_vs_successes": float(rho), "roc_auc_trials": roc_auc(np.repeat(scored, 5), trial_labels)}
    lines = ["# Grasp metrics vs real lift trials (10 grasps x 5 lifts, Baxter)", "", f"Baseline: {BASELINE}.", "",
             "| metric | Spearman vs successes | ROC AUC (50 trials) |", "|---|---|---|"]
    for n in names:
        lines.append(f"| {n} | {separation[n]['spearman_vs_successes']:.2f} | {separation[n]['roc_auc_trials']:.2f} |")
    lines += ["", "| object | grasp | successes | FC | eps L1 | gravity N | robust FC | lever arm mm |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['object']} | {r['grasp']} | {r['successes']}/5 | {r['force_closure']:.0f} | {r['ferrari_canny_L1']:.3f} | "
                     f"{r['gravity_resistance_N']:.2f} | {r['robust_force_closure']:.2f} | {1000 * r['lever_arm_m']:.1f} |")
    lines += ["", "Lab gripper poses vs gradelib.planning.grasp_frame for the same contacts: origin distance "
              f"max {max(f['origin_distance_m'] for f in frames) * 1000:.2f} mm; jaw axis angle max {max(f['y_axis_angle_deg'] for f in frames):.2f} deg; "
              f"full rotation difference median {np.median([f['rotation_difference_deg'] for f in frames]):.1f} deg "
              "(the approach direction differs: the lab approached from above, gradelib toward the centre of mass)."]
    markdown = "\n".join(lines) + "\n"
    path = write_results("real_trials", {"baseline": BASELINE, "parameters": {"mu": MU, "gamma": GAMMA, "mass_kg": MASS},
                                         "grasps": rows, "separation": separation, "frames": frames}, args.smoke, markdown)
    print(markdown)
    print(f"written: {path}")


if __name__ == "__main__":
    main()
