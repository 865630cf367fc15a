"""gradelib.sim.study: candidate grasps, grasp studies and reruns, the lab's trials, metric AUCs against simulated lifts."""

import numpy as np
import pytest
import trimesh

from gradelib import sim

def test_candidate_grasps_are_clear_and_top_down():
    obj = sim.sim_object("box", mass=0.25)
    cand = sim.candidate_grasps(obj, count=6, seed=1)
    assert cand["poses"].shape == (6, 4, 4) and cand["contacts"].shape == (6, 2, 3)
    for X in cand["poses"]:
        assert not sim.pose_collides(obj, X)
        assert X[:3, 2] @ [0, 0, -1] > 0.3


def test_grasp_study_rows_and_aucs():
    rows = sim.grasp_study(["cylinder"], count=4, repeats=2, samples=50)
    assert len(rows) == 4 and all(len(r["outcomes"]) == 2 and r["successes"] == sum(r["outcomes"]) for r in rows)
    assert all(r["collisions"] == r["reasons"].count("collision") for r in rows)
    assert set(sim.METRICS) <= set(rows[0])
    aucs = sim.metric_aucs(rows, resamples=50)
    assert set(aucs) == set(sim.METRICS)
    from gradelib import metrics

    obj = sim.sim_object("cylinder", mass=0.25)
    again = metrics.two_finger_metrics(rows[0]["contacts"], rows[0]["normals"], 0.5, metrics.PAD_GAMMA, 0.25, obj.com,
                                       mesh=obj.mesh, sigma_position=0.002, sigma_mu=0.2, samples=50, seed=sim.trial._seed(rows[0]["seed"], 0))
    assert all(again[k] == pytest.approx(rows[0][k]) for k in sim.METRICS)  # the study's metrics use the course's gamma


def test_rerun_with_the_same_model_reproduces_the_study():
    rows = sim.grasp_study(["box"], count=3, repeats=2, metrics=False)
    assert list(sim.rerun(rows, repeats=2)) == [r["successes"] for r in rows]


def test_lab_trials_on_a_fixture_folder(tmp_path):
    box = trimesh.creation.box((0.05, 0.03, 0.08))
    box.export(tmp_path / "box.obj")
    poses = np.stack([sim.approach_frame([0, -0.015, 0.02], [0, 0.015, 0.02]),
                      sim.approach_frame([-0.025, 0, 0.02], [0.025, 0, 0.02])])
    poses[:, :3, :3] += 1e-6  # recorded rotations are not exactly orthonormal
    np.savez(tmp_path / "box_grasps.npz", tip_poses=poses, results=np.array([[1, 1, 0], [0, 0, 0]]))
    rows = sim.lab_trials(tmp_path, repeats=1, objects=("box",), noise=sim.TrialNoise())
    assert [(r["grasp"], r["real"], r["real_trials"]) for r in rows] == [(0, 2, 3), (1, 0, 3)]
    assert rows[0]["sim"] == 1 and rows[0]["reasons"] == ["lifted"]  # across the 3 cm width, centred
    assert all(r["collisions"] == r["reasons"].count("collision") for r in rows)
    with pytest.raises(FileNotFoundError, match="pawn.ply"):
        sim.lab_trials(tmp_path, objects=("pawn",))


def test_metric_aucs_pooled_within_and_per_object_on_known_rows():
    """Rows built by hand: the metric ranks grasps perfectly inside each object, but object B
    (mostly successes) has lower values than object A, so pooling penalises it. (rank_agreement and the
    bootstraps themselves are tested in tests/stats/.)"""
    from gradelib.stats import bootstrap_auc, roc_auc

    rows = []
    for obj, values, outcomes in (("A", [5.0, 6.0, 7.0], [[0, 0], [0, 1], [1, 1]]), ("B", [1.0, 2.0, 3.0], [[0, 1], [1, 1], [1, 1]])):
        for k, (v, o) in enumerate(zip(values, outcomes)):
            rows.append({"object": obj, "grasp": k, "outcomes": [bool(x) for x in o], "force_closure": v, "lever_arm_m": -v})
    per = sim.per_object_aucs(rows, ["force_closure"], resamples=200)
    within = sim.metric_aucs(rows, ["force_closure"], resamples=20, within_object=True)["force_closure"]["auc"]
    pooled = sim.metric_aucs(rows, ["force_closure", "lever_arm_m", sim.OBJECT_BASELINE], resamples=20)
    labels = np.concatenate([r["outcomes"] for r in rows])
    scores = np.repeat([r["force_closure"] for r in rows], 2)
    assert per["force_closure"]["A"]["auc"] == pytest.approx(roc_auc(scores[:6], labels[:6]))
    assert per["force_closure"]["B"] == bootstrap_auc(scores[6:], labels[6:], np.repeat([0, 1, 2], 2), resamples=200)
    lo, hi = per["force_closure"]["A"]["ci"]
    assert lo <= per["force_closure"]["A"]["auc"] <= hi and hi == 1.0 and lo < 1.0  # grasps resampled: not a point
    assert within == pytest.approx(roc_auc(scores, labels, np.repeat(["A", "B"], 6)))
    assert pooled["force_closure"]["auc"] == pytest.approx(roc_auc(scores, labels))
    assert pooled["force_closure"]["auc"] < within
    assert pooled["lever_arm_m"]["auc"] == pytest.approx(pooled["force_closure"]["auc"])  # lower is better: negated
    oracle = np.repeat([np.mean(labels[:6])] * 3 + [np.mean(labels[6:])] * 3, 2)
    assert pooled[sim.OBJECT_BASELINE]["auc"] == pytest.approx(roc_auc(oracle, labels))


def test_metric_aucs_score_collisions_as_failures_or_leave_them_out():
    """Lesson 11: a collision (no lift tried) is a failure by default; ``collisions="exclude"`` is the AUC
    of the same bootstrap over the trials that were tried, computed here by hand; a grasp left without
    trials drops out, and the oracle's object rates are the tried trials' rates."""
    from gradelib.stats import bootstrap_auc, roc_auc

    spec = (("A", 1.0, ["lifted", "collision"]), ("A", 2.0, ["dropped", "lifted"]), ("A", 3.0, ["collision", "collision"]),
            ("A", 4.0, ["lifted", "lifted"]), ("B", 0.5, ["rotated", "collision"]), ("B", 0.7, ["lifted", "dropped"]),
            ("B", 0.9, ["lifted", "lifted"]))
    rows = [{"object": o, "grasp": k, "force_closure": v, "reasons": why, "outcomes": [x == "lifted" for x in why],
             "collisions": why.count("collision")} for k, (o, v, why) in enumerate(spec)]
    kept = [(k, v, x == "lifted", o) for k, (o, v, why) in enumerate(spec) for x in why if x != "collision"]
    g, s, y, st = (np.array(c) for c in zip(*[(k, v, lab, o) for k, v, lab, o in kept]))
    for within in (False, True):
        got = sim.metric_aucs(rows, ["force_closure"], resamples=300, within_object=within, collisions="exclude")["force_closure"]
        assert got == bootstrap_auc(s, y, g, resamples=300, strata=st if within else None)
        fail = sim.metric_aucs(rows, ["force_closure"], resamples=300, within_object=within)["force_closure"]
        assert fail == sim.metric_aucs(rows, ["force_closure"], resamples=300, within_object=within, collisions="fail")["force_closure"]
    labels = np.concatenate([r["outcomes"] for r in rows])
    assert fail["auc"] == pytest.approx(roc_auc(np.repeat([r["force_closure"] for r in rows], 2), labels, np.repeat(list("AAAABBB"), 2)))
    assert got["auc"] != pytest.approx(fail["auc"])  # grasp 2 (two collisions, high score) no longer counts against it
    oracle = sim.metric_aucs(rows, [sim.OBJECT_BASELINE], resamples=50, collisions="exclude")[sim.OBJECT_BASELINE]["auc"]
    assert oracle == pytest.approx(roc_auc(np.where(st == "A", 4 / 5, 3 / 5), y))
    per = sim.per_object_aucs(rows, ["force_closure"], resamples=200, collisions="exclude", permutations=999)["force_closure"]
    assert {k: v for k, v in per["B"].items() if k != "p"} == bootstrap_auc(s[st == "B"], y[st == "B"], g[st == "B"], resamples=200)
    from gradelib.stats import permutation_auc

    assert per["A"]["p"] == permutation_auc(s[st == "A"], y[st == "A"], g[st == "A"], permutations=999)["p"]
    # object A left out its grasp 2: three grasps, 3! = 6 orderings, exact; B's three grasps likewise
    assert per["A"]["p"] == pytest.approx(sum(1 for q in __import__("itertools").permutations([1.0, 2.0, 4.0])
                                              if abs(roc_auc(np.repeat(q, [1, 2, 2]), y[st == "A"]) - 0.5)
                                              >= abs(per["A"]["auc"] - 0.5) - 1e-12) / 6)
    assert "p" not in sim.per_object_aucs(rows, ["force_closure"], resamples=20)["force_closure"]["A"]
    for r, v in zip(rows, (3.0, 1.0, 2.0, 4.0, 0.9, 0.5, 0.7)):
        r["lever_arm_m"] = v  # lower is better: negated
    vs = sim.per_object_aucs(rows, ["force_closure"], resamples=300, collisions="exclude", reference="lever_arm_m")
    from gradelib.stats import paired_auc_difference

    lever = {"A": -np.array([3.0, 1.0, 1.0, 4.0, 4.0]), "B": -np.array([0.9, 0.5, 0.5, 0.7, 0.7])}
    for o in "AB":
        expect = paired_auc_difference(s[st == o], lever[o], y[st == o], g[st == o], resamples=300)
        assert vs["force_closure"][o]["vs_reference"] == expect
    with pytest.raises(ValueError, match="reference"):
        sim.per_object_aucs(rows, ["force_closure"], reference="teapot")
    with pytest.raises(ValueError, match="collisions"):
        sim.metric_aucs(rows, ["force_closure"], collisions="drop")
    with pytest.raises(ValueError, match="reasons"):
        sim.metric_aucs([{k: v for k, v in r.items() if k != "reasons"} for r in rows], ["force_closure"], collisions="exclude")
    with pytest.raises(ValueError, match="nothing to score"):
        sim.per_object_aucs([rows[2]], ["force_closure"], collisions="exclude")


def test_clear_approaches_keep_the_study_outcomes():
    """The study's top-down box candidates are clear of the box along their whole approach."""
    rows = sim.grasp_study(["box"], count=3, repeats=2, metrics=False)
    counts, reasons = sim.rerun(rows, repeats=2, approach=0.1, reasons=True)
    assert reasons == [r["reasons"] for r in rows] and list(counts) == [r["successes"] for r in rows]


# ----------------------------------------------------------------------------- native stepping (issue 17)
NOISE = sim.TrialNoise(0.002, np.radians(3), 0.2)


def test_fast_study_trials_on_the_gear_match_the_reference():
    """Noisy trials of gear candidates (17 convex parts on the table: the costly object), with and
    without the approach: method="fast" gives the reference's success and outcome kind on every one,
    the reference's trial field for field on every one it does not stop early, and stops the
    dropped ones early."""
    gear = sim.sim_object("gear", mass=0.25)
    poses = sim.candidate_grasps(gear, count=3, seed=5)["poses"]
    for approach in (0.0, 0.1):
        fast = [t for row in sim.run_trials(gear, poses, repeats=2, noise=NOISE, approach=approach, method="fast") for t in row]
        ref = [t for row in sim.run_trials(gear, poses, repeats=2, noise=NOISE, approach=approach, method="rollout") for t in row]
        assert [(t.success, t.reason) for t in fast] == [(t.success, t.reason) for t in ref]
        stopped = [(a, b) for a, b in zip(fast, ref) if a != b]
        assert all(a.reason == "dropped" and a.seconds < b.seconds for a, b in stopped)
        assert stopped and len(stopped) < len(fast), [t.reason for t in ref]  # some stop early, some run to the end

