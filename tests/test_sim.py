"""gradelib.sim: determinism, hand calculations, convex parts, clear errors."""

import dataclasses
import time

import numpy as np
import pytest
import trimesh

from gradelib import sim, stats
from gradelib.planning import course_objects

CENTRE = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])  # the bar's middle, jaws across its width


@pytest.fixture(scope="module")
def bar():
    return sim.bar()


def threshold(obj, pose, settings=sim.TUNED, hi=3.0, tol=0.005, **kwargs):
    return sim.friction_threshold(obj, pose, hi=hi, tol=tol, settings=settings, **kwargs)


STATIC = 0.5 * 9.81 / (2 * 10.0)  # m g / 2F: the bar at rest
LIFTING = 0.5 * (9.81 + np.pi**2 / 2 * 0.1 / 1.2**2) / (2 * 10.0)  # m (g + a) / 2F at the lift's peak acceleration


def test_bar_threshold_lies_between_the_hand_calculations(bar):
    """0.5 kg bar, 10 N per finger: mu >= m g / (2 F) = 0.2453 at rest; the lift's peak acceleration
    (pi^2/2 * 0.1 m / (1.2 s)^2 = 0.34 m/s^2) raises it by the factor 1 + a/g to 0.2538. The two
    closed forms are 0.0086 apart, so the bisection runs to 0.0005 (at 0.005 it could not tell
    them apart). The simulated threshold (success allows 2 cm of slip) must lie in the band
    between them; with at most 1 mm of slip allowed it must be the lifting value."""
    assert STATIC == pytest.approx(0.24525) and LIFTING == pytest.approx(0.25382, abs=1e-5)
    mu = threshold(bar, CENTRE, grip_force=10.0, tol=0.0005)
    assert STATIC < mu - 0.0005 and mu < LIFTING, mu  # strictly inside the band, not at either closed form
    held = threshold(bar, CENTRE, grip_force=10.0, tol=0.0005, slip_limit=0.001)
    assert abs(held - LIFTING) < 0.0005 and held - STATIC > 0.008, held
    slip = [sim.run_trial(bar, CENTRE, friction=m).slip for m in (0.251, 0.253, 0.256)]
    assert slip[0] > 0.005 and slip[0] > slip[1] > slip[2] and slip[2] < 5e-4  # it slips in the band, less toward m(g+a)/2F
    assert not sim.run_trial(bar, CENTRE, friction=0.22).success
    assert sim.run_trial(bar, CENTRE, friction=0.28).success


def test_bar_threshold_scales_with_grip_force(bar):
    """Doubling the grip force halves the friction needed."""
    assert threshold(bar, CENTRE, grip_force=20.0, hi=1.0) == pytest.approx(threshold(bar, CENTRE, grip_force=10.0, hi=1.0) / 2, abs=0.01)


@pytest.mark.parametrize("mu", [0.5, 1.0, 2.0])
def test_off_centre_bar_pivots_at_any_friction(bar, mu):
    """Gripped 8 cm from its middle, gravity twists the bar about the jaw axis with 0.39 N m; the
    fingertips' torsional friction resists at most 2 F gamma = 2 F (2/3) mu (4 mm) = 0.107 N m at
    mu = 2 (it would take mu = 7.4, far beyond any real material)."""
    need = 0.5 * 9.81 * 0.08 / (2 * 10.0 * sim.Gripper().gamma(1.0))
    assert need == pytest.approx(0.5 * 9.81 * 0.08 / (2 * 10.0 * 2 / 3 * 0.004)) and need > 7
    t = sim.run_trial(bar, sim.approach_frame([0.08, -0.015, 0], [0.08, 0.015, 0]), friction=mu)
    assert t.reason == "rotated" and t.rotation > np.radians(20)


def test_fingers_use_the_course_pad_gamma(bar):
    """One torsional length for the whole course: the gripper's patch is metrics.PAD_PATCH_RADIUS,
    MuJoCo's contacts get metrics.pad_gamma(mu, r) = (2/3) mu r, and at the lab's mu = 0.5 that is
    metrics.PAD_GAMMA = 1.33 mm."""
    from gradelib import metrics

    assert sim.Gripper().patch_radius == metrics.PAD_PATCH_RADIUS
    assert sim.Gripper().gamma(0.5) == pytest.approx(metrics.PAD_GAMMA) == pytest.approx(2 / 3 * 0.5 * 0.004)
    for mu, gripper in ((0.5, sim.Gripper()), (0.8, sim.Gripper(tip="pad", patch_radius=0.006))):
        model, _ = sim.engine._placed(bar, CENTRE, gripper, sim.TUNED, 0.5, mu=mu)
        for geom in ("left_tip", "right_tip"):
            assert model.geom_friction[model.geom(geom).id][1] == pytest.approx(metrics.pad_gamma(mu, gripper.patch_radius))


def test_mujoco_defaults_are_mujocos_own():
    import mujoco

    empty = mujoco.MjModel.from_xml_string("<mujoco/>").opt
    ours = sim.build_scene(sim.bar(), settings=sim.MUJOCO_DEFAULTS).opt
    for field in ("cone", "integrator", "impratio", "noslip_iterations", "timestep", "disableflags", "enableflags"):
        assert getattr(ours, field) == getattr(empty, field), field
    tuned = sim.build_scene(sim.bar()).opt
    assert (tuned.cone, tuned.impratio, tuned.noslip_iterations) == (mujoco.mjtCone.mjCONE_ELLIPTIC, 10.0, 10)
    assert tuned.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST and not tuned.disableflags & mujoco.mjtDisableBit.mjDSBL_MULTICCD


def test_mujoco_defaults_let_a_held_bar_creep(bar):
    """Above the threshold the defaults still hold the bar, but it slides about a centimetre in the
    grip during lift and hold; each tuned setting alone removes part of that, all together remove it."""
    creep = {label: sim.run_trial(bar, CENTRE, friction=0.5, settings=st).slip for label, st in (
        ("defaults", sim.MUJOCO_DEFAULTS), ("tuned", sim.TUNED),
        ("impratio", dataclasses.replace(sim.MUJOCO_DEFAULTS, impratio=10.0)),
        ("elliptic", dataclasses.replace(sim.MUJOCO_DEFAULTS, cone="elliptic")),
        ("noslip", dataclasses.replace(sim.MUJOCO_DEFAULTS, noslip_iterations=10)))}
    assert creep["defaults"] > 0.005 and creep["tuned"] < 1e-4
    assert all(creep[k] < 0.8 * creep["defaults"] for k in ("impratio", "elliptic", "noslip"))
    assert sim.run_trial(bar, CENTRE, friction=1.0, settings=sim.MUJOCO_DEFAULTS).slip > 0.005
    # no single setting removes the creep (lesson 11 once said "noslip alone: none"): noslip alone
    # leaves a millimetre at mu 0.5 and a centimetre at the lowest friction that lifts
    noslip = dataclasses.replace(sim.MUJOCO_DEFAULTS, noslip_iterations=10)
    near = sim.run_trial(bar, CENTRE, friction=0.27, settings=noslip)
    assert creep["noslip"] > 5e-4 and near.success and near.slip > 0.005
    assert min(creep[k] for k in ("impratio", "elliptic", "noslip")) > 10 * creep["tuned"] + 1e-4


def test_fingertip_contacts_are_stiff_and_use_the_finger_friction(bar):
    """Penetration stays near 0.1 mm at 10 and 30 N (MuJoCo's default softness gives 2 and 7 mm for
    these light fingers); the finger-object contact takes the finger's friction, the object-table
    contact the table's (MuJoCo would take the larger of the two geoms' values)."""
    for force in (10.0, 30.0):
        for tip in ("sphere", "pad"):
            t = sim.run_trial(bar, CENTRE, friction=0.7, grip_force=force, gripper=sim.Gripper(tip=tip))
            assert t.success and 0 < t.penetration < 5e-4, (tip, force, t.penetration)
    import mujoco

    model, d = sim.engine._placed(bar, CENTRE, sim.Gripper(), sim.TUNED, 0.3, mu=0.7)
    for _ in range(600):
        d.ctrl[:] = [0.02, -0.02]
        mujoco.mj_step(model, d)
    mixed = {tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name))): c.friction[0] for c in d.contact[:d.ncon]}
    assert mixed[("left_tip", "obj0")] == pytest.approx(0.7) and mixed[("obj0", "table")] == pytest.approx(0.3)
    torsion = {tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name))): c.friction[2] for c in d.contact[:d.ncon]}
    from gradelib.metrics import pad_gamma

    assert torsion[("left_tip", "obj0")] == pytest.approx(pad_gamma(0.7))  # condim 4: the contact's torsional length


def test_trials_are_deterministic_bit_for_bit(bar):
    noise = sim.TrialNoise(0.002, np.radians(3), 0.2)
    a = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7)
    sim.scene._MODELS.clear()  # a freshly compiled model gives the same numbers
    b = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7)
    assert a == b
    assert sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=8).friction != a.friction


def test_run_trials_seeds_do_not_depend_on_batch_size(bar):
    poses = np.stack([CENTRE, sim.approach_frame([0.02, -0.015, 0], [0.02, 0.015, 0])])
    noise = sim.TrialNoise(0.001, 0.0, 0.3)
    small = sim.run_trials(bar, poses[:1], repeats=2, noise=noise, friction=0.3)
    large = sim.run_trials(bar, poses, repeats=3, noise=noise, friction=0.3)
    assert small[0] == large[0][:2] and len(large[1]) == 3


def test_pose_inside_the_object_is_a_collision(bar):
    along = sim.approach_frame([-0.01, 0, 0], [0.01, 0, 0])  # jaws along the 20 cm bar open only 8.5 cm
    assert sim.run_trial(bar, along).reason == "collision" and sim.pose_collides(bar, along)
    assert not sim.pose_collides(bar, CENTRE)
    low = CENTRE.copy()
    low[2, 3] = -0.02  # fingertips 5 mm into the table
    assert sim.run_trial(bar, low).reason == "collision"


def test_pads_lift_a_cylinder_where_the_normals_say_no():
    """A chord 1 cm off the axis of the standing cylinder: its end points' normals are 30 degrees
    off the jaw axis, outside the cone at mu = 0.3, so no force closure; sphere tips slide off the
    curve, flat pads touch at the tangent points (which are antipodal) and lift."""
    from gradelib.metrics import two_contact_soft

    cyl = sim.sim_object("cylinder", mass=0.25)
    r, z, x = 0.02, 0.03, 0.01
    c1, c2 = np.array([x, -np.sqrt(r * r - x * x), z]), np.array([x, np.sqrt(r * r - x * x), z])
    inward = -np.array([c1 * [1, 1, 0], c2 * [1, 1, 0]]) / r
    assert not two_contact_soft(np.array([c1, c2]), inward, 0.3, 0.001)
    pose = sim.approach_frame(c1, c2)
    assert not sim.run_trial(cyl, pose, friction=0.3).success
    assert sim.run_trial(cyl, pose, friction=0.3, gripper=sim.Gripper(tip="pad")).success


def test_course_parts_are_committed_and_current():
    objects = course_objects()
    z = np.load(sim.PARTS_FILE)
    for name, mesh in objects.items():
        assert str(z[f"{name}/digest"]) == sim.scene._mesh_digest(mesh), f"{name}: rerun python -m gradelib.sim"
    regenerated = sim.scene._decompose(objects["pawn"], 0.05, 0)
    stored = sim.scene._unpack(z, "pawn/")
    assert len(regenerated) == len(stored)
    assert all(np.allclose(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(regenerated, stored))


@pytest.mark.parametrize("name", ["pawn", "nozzle", "gear"])
def test_decomposed_parts_cover_the_volume(name):
    mesh = course_objects()[name]
    parts = sim.sim_object(name).parts
    cover = sim.parts_cover(mesh, parts, samples=8000)
    hull = sim.parts_cover(mesh, [sim.scene._hull(mesh)], samples=8000)
    assert len(parts) > 1
    assert cover["covered"] > 0.99 and 0.98 < cover["volume_ratio"] < 1.1
    assert hull["covered"] == 1.0 and hull["volume_ratio"] > cover["volume_ratio"] + 0.05  # the hull invents volume


def test_convex_parts_are_cached(tmp_path, monkeypatch):
    mesh = course_objects()["nozzle"].copy()
    mesh.apply_scale(1.1)  # not one of the meshes whose parts are committed
    first = sim.convex_parts(mesh, cache_dir=tmp_path)
    monkeypatch.setattr(sim.scene, "_decompose", lambda *a: pytest.fail("decomposed again instead of reading the cache"))
    second = sim.convex_parts(mesh, cache_dir=tmp_path)
    assert len(list((tmp_path / "convex_parts").glob("*.npz"))) == 1
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(first, second))
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    assert len(sim.convex_parts(box, cache_dir=tmp_path)) == 1  # convex: its hull, nothing cached


def _open_box():
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    return trimesh.Trimesh(box.vertices, box.faces[2:], process=False)  # two faces missing: CoACD remeshes it first


def test_decomposing_an_open_mesh_is_bounded_and_says_what_it_does(tmp_path, monkeypatch, capsys):
    """sim_object on an open mesh ran CoACD for 40-70 s (a 10-face box: 66 s) without a word or a bound."""
    monkeypatch.setenv("GRADELIB_CACHE", str(tmp_path))
    monkeypatch.setattr(sim.scene, "DECOMPOSE_TIMEOUT", 0.5)
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"within 0.5 s .* stopped: pass decompose=False to sim_object"):
        sim.sim_object(_open_box(), mass=0.5)
    assert time.perf_counter() - start < 10
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "decomposing a 10-face mesh" in err[0] and "stopped after 0.5 s" in err[0] and "decompose=False" in err[0]
    assert not list(tmp_path.rglob("*.npz"))  # nothing cached
    assert len(sim.sim_object(_open_box(), mass=0.5, decompose=False).parts) == 1  # the way out: its hull, at once
    with pytest.raises(ValueError, match="within 0.5 s"):
        sim.convex_parts(_open_box(), cache_dir=tmp_path, timeout=0.5)
    for bad, kind in ((0.0, ValueError), (-1.0, ValueError), (np.nan, ValueError), ("10", TypeError)):
        with pytest.raises(kind, match="timeout"):
            sim.convex_parts(_open_box(), cache_dir=tmp_path, timeout=bad)


def test_bounded_decomposition_gives_the_parts_of_the_unbounded_one():
    """CoACD in the child process (stoppable) and in this process: the same parts, bit for bit."""
    mesh = course_objects()["nozzle"]
    inside, child = sim.scene._decompose(mesh, 0.05, 0), sim.scene._decompose(mesh, 0.05, 0, 60.0)
    assert len(inside) == len(child) > 1
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(inside, child))


def test_object_mass_properties():
    box = trimesh.creation.box((0.1, 0.2, 0.3))
    obj = sim.sim_object(box, mass=2.0)
    assert obj.mass == 2.0 and obj.rest_z == pytest.approx(0.15)
    assert np.allclose(np.diag(obj.inertia), 2.0 / 12 * np.array([0.2**2 + 0.3**2, 0.1**2 + 0.3**2, 0.1**2 + 0.2**2]))
    assert sim.sim_object("pawn").mass == pytest.approx(course_objects()["pawn"].volume * 1000)


def test_invalid_meshes_and_poses_give_clear_errors(bar):
    open_box = trimesh.creation.box((0.1, 0.1, 0.1))
    open_box.faces = open_box.faces[:-2]
    with pytest.raises(ValueError, match="obj must be watertight"):
        sim.sim_object(open_box)
    with pytest.raises(ValueError, match="mesh must be a trimesh"):
        sim.convex_parts("pawn.obj")
    with pytest.raises(ValueError, match="course object name"):
        sim.sim_object("teapot")
    with pytest.raises(ValueError, match="obj must be a trimesh"):
        sim.sim_object(42)
    with pytest.raises(ValueError, match="mass must be positive"):
        sim.sim_object("pawn", mass=-1)
    with pytest.raises(ValueError, match="grasp_pose must be a 4x4"):
        sim.run_trial(bar, np.eye(3))
    skew = CENTRE.copy()
    skew[:3, :3] *= 2
    with pytest.raises(ValueError, match="grasp_pose must be a rigid transform"):
        sim.run_trial(bar, skew)
    with pytest.raises(ValueError, match="grasp_pose must be finite"):
        sim.run_trial(bar, np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="friction must be non-negative"):
        sim.run_trial(bar, CENTRE, friction=-0.1)
    with pytest.raises(ValueError, match="grip_force must be positive"):
        sim.run_trial(bar, CENTRE, grip_force=0.0)
    with pytest.raises(ValueError, match="noise.position"):
        sim.TrialNoise(position=-1)
    with pytest.raises(ValueError, match="tip must be"):
        sim.Gripper(tip="suction")
    with pytest.raises(ValueError, match="patch_radius must be positive"):
        sim.Gripper(patch_radius=-1.0)
    with pytest.raises(ValueError, match="impratio must be positive"):
        sim.Settings(impratio=-1.0)
    with pytest.raises(TypeError, match="noslip_iterations must be an integer"):
        sim.Settings(noslip_iterations=2.5)
    with pytest.raises(TypeError, match="friction must be numeric"):
        sim.run_trial(bar, CENTRE, friction="0.5")
    with pytest.raises(ValueError, match="noise must be a TrialNoise"):
        sim.run_trial(bar, CENTRE, noise=0.1)
    with pytest.raises(ValueError, match="cone must be"):
        sim.Settings(cone="round")
    with pytest.raises(ValueError, match="approach must not be parallel"):
        sim.approach_frame([0, 0, 0], [0, 0, 0.01])
    with pytest.raises(ValueError, match="tol must be positive"):
        sim.friction_threshold(bar, CENTRE, tol=0.0)
    with pytest.raises(ValueError, match=r"grasp_poses must have shape \(K, 4, 4\)"):
        sim.run_trials(bar, CENTRE)


def test_approach_frame_is_a_grasp_frame_from_above():
    X = sim.approach_frame([0.01, -0.02, 0.03], [0.01, 0.02, 0.05])
    R = X[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1)
    assert np.allclose(R[:, 1], np.array([0, 0.04, 0.02]) / np.linalg.norm([0, 0.04, 0.02]))
    assert R[:, 2] @ [0, 0, -1] == pytest.approx(np.sqrt(1 - R[:, 1][2] ** 2))  # as downward as the jaw axis allows
    assert np.allclose(X[:3, 3], [0.01, 0.0, 0.04])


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
    bootstraps themselves are tested in tests/test_stats.py.)"""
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


def test_convex_hull_invents_contacts_that_the_parts_do_not():
    parts, hull = sim.sim_object("pawn", mass=0.25), sim.sim_object("pawn", mass=0.25, decompose=False)
    poses = sim.candidate_grasps(parts, count=6, seed=0)["poses"]

    on_parts, on_hull = sim.contact_offsets(parts, poses), sim.contact_offsets(hull, poses)
    assert np.all(on_parts[np.isfinite(on_parts)] < 5e-4) and np.isfinite(on_parts).sum() >= 4
    assert np.mean(on_hull[np.isfinite(on_hull)] > 1e-3) >= 0.5



# ----------------------------------------------------------------------------- the approach (issue 15)
BESIDE = sim.approach_frame([0.17, -0.015, 0], [0.17, 0.015, 0], approach=(1, 0, 0))  # open jaws 7 cm past the bar's end, reaching along +x


def test_approach_that_sweeps_through_the_object_is_an_approach_collision(bar):
    """The open gripper beside the bar's end is clear of bar and table (no approach: it closes on
    nothing). Coming from 30 cm back along -x its palm sweeps along the bar, whose 3 cm width
    lies between the open fingers: the bar is shoved or the palm jams on it. Backed off 17 cm,
    the pre-grasp pose itself is inside the bar; 3 cm higher and backed off 30 cm along an
    approach tilted 11 degrees upward, the pre-grasp fingertips are below the table top."""
    assert not sim.pose_collides(bar, BESIDE)
    assert sim.run_trial(bar, BESIDE).reason == "missed"
    t = sim.run_trial(bar, BESIDE, approach=0.3)
    assert t.reason == "approach_collision" and not t.success
    weight = bar.mass * 9.81
    assert t.push > sim.APPROACH_PUSH or t.turn > sim.APPROACH_TURN or t.approach_force > sim.APPROACH_FORCE * weight, t
    assert sim.pose_collides(bar, sim.engine._pregrasp(BESIDE, 0.17))
    assert sim.run_trial(bar, BESIDE, approach=0.17).reason == "approach_collision"
    up = sim.approach_frame([0.17, -0.015, 0.03], [0.17, 0.015, 0.03], approach=(1, 0, 0.2))
    assert not sim.pose_collides(bar, up) and sim.engine._pregrasp(up, 0.3)[2, 3] + bar.rest_z < -0.01
    assert sim.run_trial(bar, up, approach=0.3).reason == "approach_collision"


def test_pregrasp_is_backed_off_along_the_approach_axis():
    """The pre-grasp origin is `approach` metres from the grasp origin, opposite the fingers' +z."""
    X = sim.approach_frame([0.01, -0.015, 0.02], [0.01, 0.015, 0.02], approach=(0.3, 0.2, -1.0))
    P = sim.engine._pregrasp(X, 0.1)
    assert np.allclose(P[:3, :3], X[:3, :3])
    assert np.allclose(P[:3, 3] - X[:3, 3], -0.1 * X[:3, 2]) and np.isclose(np.linalg.norm(P[:3, 3] - X[:3, 3]), 0.1)
    assert (P[:3, 3] - X[:3, 3]) @ np.array([0.3, 0.2, -1.0]) < 0  # backed off against the approach direction


@pytest.mark.parametrize("pose, friction", [(CENTRE, 0.5), (CENTRE, 0.3), (sim.approach_frame([0.08, -0.015, 0], [0.08, 0.015, 0]), 0.5)])
def test_a_clear_approach_keeps_every_seeded_outcome(bar, pose, friction):
    """From 10 cm above, the open jaws come down on either side of the bar without touching it:
    each noisy trial ends as it does without the approach (lifted at the centre, turned in the
    grip 8 cm off it), the bar nudged by less than a millimetre (it settles on the table) and
    never pressed."""
    noise = sim.TrialNoise(0.002, np.radians(3), 0.2)
    for seed in range(3):
        a = sim.run_trial(bar, pose, friction=friction, noise=noise, seed=seed)
        b = sim.run_trial(bar, pose, friction=friction, noise=noise, seed=seed, approach=0.1)
        assert (b.success, b.reason) == (a.success, a.reason), (seed, a.reason, b.reason)
        assert b.push < 0.001 and b.turn < np.radians(0.5) and b.approach_force == 0.0
        assert b.seconds > a.seconds + 1.0  # 10 cm at 10 cm/s plus the 0.1 s dwell


def test_clear_approaches_keep_the_study_outcomes():
    """The study's top-down box candidates are clear of the box along their whole approach."""
    rows = sim.grasp_study(["box"], count=3, repeats=2, metrics=False)
    counts, reasons = sim.rerun(rows, repeats=2, approach=0.1, reasons=True)
    assert reasons == [r["reasons"] for r in rows] and list(counts) == [r["successes"] for r in rows]


def test_trials_with_an_approach_are_deterministic(bar):
    noise = sim.TrialNoise(0.002, np.radians(3), 0.2)
    a = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7, approach=0.05, approach_speed=0.2)
    sim.scene._MODELS.clear()
    b = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7, approach=0.05, approach_speed=0.2)
    assert a == b and a.push > 0  # every field, the approach's push included, bit for bit
    c, d = sim.run_trial(bar, BESIDE, approach=0.3), sim.run_trial(bar, BESIDE, approach=0.3)
    assert c == d and c.reason == "approach_collision"
    assert sim.run_trial(bar, CENTRE, noise=noise, seed=3, approach=0.0) == sim.run_trial(bar, CENTRE, noise=noise, seed=3)


def test_bad_approach_arguments_give_clear_errors(bar):
    for value in (-0.1, np.nan, np.inf, "0.1", True, None):
        with pytest.raises(ValueError, match="^approach must be"):
            sim.run_trial(bar, CENTRE, approach=value)
    for value in (0.0, -0.1, np.inf, np.nan, "fast", False):
        with pytest.raises(ValueError, match="^approach_speed must be"):
            sim.run_trial(bar, CENTRE, approach=0.1, approach_speed=value)
    with pytest.raises(ValueError, match="at most 100000 steps"):
        sim.run_trial(bar, CENTRE, approach=1.0, approach_speed=0.001)  # 500,000 steps of 2 ms
    with pytest.raises(ValueError, match="approach must be"):
        sim.lab_trials(repeats=1, approach=-1.0)


def test_a_sliding_push_is_not_a_jam_but_a_press_limit_catches_it(bar, monkeypatch):
    """With the push and turn rules switched off, the palm shoves the bar along the table: to
    slide it the contacts must push with at least the table's friction, 0.5 m g, and the 10 ms
    average stays below the jam limit of 2 m g (so the force rule alone lets a push through and
    the trial goes on). With a press limit of 0.3 m g the same approach fails at first touch."""
    monkeypatch.setattr(sim.engine, "APPROACH_PUSH", 1.0)
    monkeypatch.setattr(sim.engine, "APPROACH_TURN", np.pi)
    weight = bar.mass * 9.81
    t = sim.run_trial(bar, BESIDE, approach=0.3)
    assert t.reason != "approach_collision" and t.push > 0.1  # shoved 10+ cm
    assert 0.5 * weight < t.approach_force < sim.APPROACH_FORCE * weight, t.approach_force / weight
    monkeypatch.setattr(sim.engine, "APPROACH_FORCE", 0.3)
    t = sim.run_trial(bar, BESIDE, approach=0.3)
    assert t.reason == "approach_collision" and t.push < 0.001 and t.approach_force > 0.3 * weight


# ----------------------------------------------------------------------------- native stepping (issue 17)
NOISE = sim.TrialNoise(0.002, np.radians(3), 0.2)
GEAR_POSE = np.array([[-0.41936096258050815, 0.9078195762724826, 0.0, -0.013433968107274818],
                      [0.9078195762724826, 0.41936096258050815, 0.0, 0.020584446077085636],
                      [0.0, 0.0, -1.0, 0.012027754295797005], [0.0, 0.0, 0.0, 1.0]])  # a gear candidate whose tips slide off
# What the implementation before the native path (commit 46a35af, Python stepping with per-step checks)
# returned for these seeded trials: reason, slip (m), seconds, push (m). Together they cover every
# outcome kind but "slipped", both approach collisions (the pre-grasp overlaps; the palm shoves the
# bar, which the reference decides), a clear approach, pads, MuJoCo's defaults and a course object.
PINNED = [
    ("bar", CENTRE, dict(friction=0.248), "dropped", 0.099999999647624, 3.0239999999998886, 0.0),
    ("bar", CENTRE, dict(friction=0.251), "lifted", 0.009778457462579679, 3.0239999999998886, 0.0),
    ("bar", sim.approach_frame([0.08, -0.015, 0], [0.08, 0.015, 0]), dict(friction=1.0), "rotated", 0.047545288865896804,
     3.0239999999998886, 0.0),
    ("bar", BESIDE, {}, "missed", 0.0, 0.8240000000000006, 0.0),
    ("bar", BESIDE, dict(approach=0.3), "approach_collision", 0.0, 0.9800000000000008, 0.00598800656006721),
    ("bar", BESIDE, dict(approach=0.17), "approach_collision", 0.0, 0.0, 0.0),
    ("bar", sim.approach_frame([-0.1, 0, 0], [0.1, 0, 0]), {}, "collision", 0.0, 0.0, 0.0),
    ("bar", CENTRE, dict(friction=0.3, noise=NOISE, seed=7, approach=0.05, approach_speed=0.2), "lifted",
     6.823874920114645e-05, 3.37399999999985, 9.035461892143576e-06),
    ("bar", CENTRE, dict(friction=1.0, settings=sim.MUJOCO_DEFAULTS), "lifted", 0.012144866794824535, 3.0239999999998886, 0.0),
    ("bar", CENTRE, dict(friction=0.7, grip_force=30.0, gripper=sim.Gripper(tip="pad")), "lifted", 1.3450534574973444e-07,
     2.9959999999998916, 0.0),
    ("gear", GEAR_POSE, dict(noise=NOISE, seed=0), "ejected", 0.0, 0.8240000000000006, 0.0),
]


CPU_SENSITIVE = {"gear": ("ejected", "dropped")}
"""Pinned trials whose outcome is chaotic at its margin: the noisy gear grasp was ejected on the machine
that pinned it and is dropped on an AMD EPYC (MuJoCo rounds its last digits by the CPU's instructions,
and this trial amplifies them). Native and reference stepping still agree bit for bit on each CPU."""


@pytest.fixture(scope="module")
def pinned_objects(bar):
    return {"bar": bar, "gear": sim.sim_object("gear", mass=0.25)}


def test_native_and_reference_stepping_give_the_same_trials(pinned_objects):
    """method="rollout" (controls computed up front, stepped natively, states read afterwards) and
    method="step" (the reference) agree on every field of every trial, bit for bit; both agree
    with what the implementation before the native path returned (to 1e-9: other CPUs may round
    MuJoCo's last digits differently)."""
    for name, pose, kwargs, reason, slip, seconds, push in PINNED:
        fast = sim.run_trial(pinned_objects[name], pose, **kwargs)
        ref = sim.run_trial(pinned_objects[name], pose, method="step", **kwargs)
        assert fast == ref, (name, kwargs, fast, ref)
        if name in CPU_SENSITIVE:  # only the two paths' agreement is portable
            assert fast.reason in CPU_SENSITIVE[name], (name, fast.reason)
            continue
        assert fast.reason == reason and fast.success == (reason == "lifted"), (name, kwargs, fast.reason)
        assert fast.slip == pytest.approx(slip, rel=1e-9, abs=1e-15) and fast.seconds == pytest.approx(seconds, rel=1e-12)
        assert fast.push == pytest.approx(push, rel=1e-9, abs=1e-15)


def test_batches_on_threads_are_the_trials_one_at_a_time(bar):
    """run_trials steps its trials together on native threads, in chunks of sim.engine._CHUNK per worker
    (18 trials: two chunks with two workers): every trial is the one run_trial returns alone, with
    one worker or two, with and without an approach."""
    poses = np.stack([CENTRE, sim.approach_frame([0.05, -0.015, 0], [0.05, 0.015, 0]), BESIDE])
    for approach, repeats in ((0.0, 6), (0.05, 2)):
        one = sim.run_trials(bar, poses, repeats=repeats, noise=NOISE, friction=0.6, workers=1, approach=approach)
        two = sim.run_trials(bar, poses, repeats=repeats, noise=NOISE, friction=0.6, workers=2, approach=approach)
        alone = [[sim.run_trial(bar, X, noise=NOISE, friction=0.6, seed=sim.trial._seed(0, k, r), approach=approach, method="step")
                  for r in range(repeats)] for k, X in enumerate(poses)]
        assert one == two == alone
        assert len({t.reason for row in one for t in row}) >= 2 and any(t.success for row in one for t in row)


def test_controls_are_the_reference_commands(bar):
    """The precomputed controls are what the reference loop writes before each mj_step (recorded
    by stepping a copy with a wrapped mj_step), for a trial with an approach."""
    import mujoco

    plan = sim.engine._prepare(bar, CENTRE, friction=0.4, approach=0.02)
    U = sim.engine._controls(plan)
    m, d = plan.model, plan.data
    mocap = m.body_mocapid[m.body("target").id]
    seen = []
    real = mujoco.mj_step

    def record(model, data, nstep=1):
        seen.append(np.concatenate([data.ctrl, data.mocap_pos[mocap], data.mocap_quat[mocap]]))
        real(model, data, nstep)

    try:
        mujoco.mj_step = record
        sim.engine._stepped(sim.engine._prepare(bar, CENTRE, friction=0.4, approach=0.02))
    finally:
        mujoco.mj_step = real
    assert len(seen) == plan.nstep == len(U) and np.array_equal(np.array(seen), U)
    assert d.time == 0.0  # the plan's own data was not stepped


# ----------------------------------------------------------------------------- bad input (issue 18)
def test_issue_18_examples_give_clear_errors(bar):
    import time

    start = time.perf_counter()
    with pytest.raises(ValueError, match="timestep"):
        sim.run_trial(bar, CENTRE, settings=sim.Settings(timestep=1e-9))  # 3e9 steps: refused before it starts
    for tol in (0, 1e-30, -1.0, np.nan, True):
        with pytest.raises(ValueError, match="tol"):
            sim.friction_threshold(bar, CENTRE, tol=tol)
    assert time.perf_counter() - start < 5
    with pytest.raises(ValueError, match="size"):
        sim.bar(size=(0.2, 0, 0.03))
    with pytest.raises(ValueError, match="table_friction"):
        sim.run_trial(bar, CENTRE, table_friction=-1)
    with pytest.raises(TypeError, match="tip_radius"):
        sim.Gripper(tip_radius=True)
    g = sim.Gripper(max_opening=np.float32(0.085), tip_radius=np.float64(0.005))
    assert type(g.max_opening) is float and g.max_opening == pytest.approx(0.085)
    assert sim.build_scene(bar, gripper=g).nbody == 6


BAD_CALLS = [
    (lambda b: sim.Settings(timestep=0.0), "timestep"), (lambda b: sim.Settings(condim=5), "condim"),
    (lambda b: sim.Settings(multiccd=1), "multiccd"), (lambda b: sim.Settings(integrator="rk4"), "integrator"),
    (lambda b: sim.Gripper(max_opening=5.0), "max_opening"), (lambda b: sim.Gripper(tip=None), "tip"),
    (lambda b: sim.TrialNoise(rotation=np.nan), "rotation"), (lambda b: sim.TrialNoise(friction="big"), "friction"),
    (lambda b: sim.SimObject("x", b.mesh, (), 1.0, np.zeros(3), np.eye(3), 0.0), "parts"),
    (lambda b: sim.SimObject("x", "bar", b.parts, 1.0, np.zeros(3), np.eye(3), 0.0), "mesh"),
    (lambda b: sim.SimObject("x", b.mesh, b.parts, 1.0, np.zeros(3), -np.eye(3), 0.0), "inertia"),
    (lambda b: sim.Gripper().gamma(np.nan), "friction"), (lambda b: sim.Trial(False, "missed", np.nan, 0, 0, 0, 0.5), "slip"),
    (lambda b: sim.Trial(False, "missed", 0, 0, 0, 2.5, 0.5), "contacts"), (lambda b: sim.grasp_study([3]), "objects"),
    (lambda b: sim.lab_trials(objects=("teapot",)), "objects"), (lambda b: sim.convex_parts(b.mesh, cache_dir=3), "cache_dir"),
    (lambda b: sim.Trial(True, "dropped", 0, 0, 0, 0, 0.5), "success"), (lambda b: sim.Trial(False, "oops", 0, 0, 0, 0, 0.5), "reason"),
    (lambda b: sim.convex_parts(b.mesh, threshold=0), "threshold"), (lambda b: sim.parts_cover(b.mesh, []), "parts"),
    (lambda b: sim.parts_cover(b.mesh, b.parts, samples=-1), "samples"), (lambda b: sim.sim_object("pawn", decompose="no"), "decompose"),
    (lambda b: sim.sim_object("pawn", mass=np.inf), "mass"), (lambda b: sim.bar(mass=0), "mass"),
    (lambda b: sim.approach_frame([0, 0, 0], [0, 0.01, 0], approach=(0, 0, 0)), "approach"),
    (lambda b: sim.build_scene(b, table_friction=-0.5), "table_friction"), (lambda b: sim.build_scene(b, gripper="pad"), "gripper"),
    (lambda b: sim.pose_collides(b, CENTRE, settings=None), "settings"), (lambda b: sim.run_trial(b, CENTRE, seed=-1), "seed"),
    (lambda b: sim.run_trial(b, CENTRE, lift=5.0), "lift"), (lambda b: sim.run_trial(b, CENTRE, method="turbo"), "method"),
    (lambda b: sim.run_trial(b, CENTRE, slip_limit=np.nan), "slip_limit"), (lambda b: sim.run_trials(b, [CENTRE], repeats=0), "repeats"),
    (lambda b: sim.run_trials(b, [CENTRE], workers=0), "workers"), (lambda b: sim.contact_offsets(b, CENTRE), "grasp_poses"),
    (lambda b: sim.friction_threshold(b, CENTRE, hi=-1.0), "hi"), (lambda b: sim.candidate_grasps(b, count=0), "count"),
    (lambda b: sim.candidate_grasps(b, width=(0.05, 0.01)), "width"), (lambda b: sim.grasp_study("pawn"), "objects"),
    (lambda b: sim.grasp_study(["box"], noise=None), "noise"), (lambda b: sim.rerun([{"object": "box"}]), "rows"),
    (lambda b: sim.lab_trials(repeats=1.5), "repeats"), (lambda b: sim.lab_trials(objects="pawn"), "objects"),
    (lambda b: sim.metric_aucs([], ["force_closure"]), "rows"),
    (lambda b: sim.metric_aucs([{"object": "a", "outcomes": [True]}], ["teapot"]), "names"),
    (lambda b: sim.per_object_aucs([{"object": "a", "outcomes": [True], "force_closure": 1.0}], ["force_closure"], resamples=0), "resamples"),
    (lambda b: stats.rank_agreement([1, 2, 3], [1, 2, 3], seed=-2), "seed"),
    (lambda b: sim.rerun([{"object": "box", "grasp": 0, "seed": 0, "pose": CENTRE}], method="quick"), "method"),
    (lambda b: sim.grasp_study(["box"], method=None), "method"), (lambda b: sim.lab_trials(method=1), "method"),
]


@pytest.mark.parametrize("call, name", BAD_CALLS, ids=[f"{i}-{n}" for i, (_, n) in enumerate(BAD_CALLS)])
def test_every_public_callable_names_the_bad_argument(bar, call, name):
    """Each class and function in sim.__all__ checks its arguments at the boundary: a ValueError or
    TypeError whose message names the argument the caller passed, before any simulation runs."""
    with pytest.raises((ValueError, TypeError)) as info:
        call(bar)
    assert name in str(info.value), str(info.value)


def test_parts_cover_volume_ratio_alone_is_the_sampled_calls(bar):
    """samples=0 gives the same volume ratio without the inside test (lesson 11 prints only the ratio)."""
    hull = sim.sim_object("nozzle", mass=0.25, decompose=False)
    mesh = sim.sim_object("nozzle", mass=0.25).mesh
    full, quick = sim.parts_cover(mesh, hull.parts, samples=2000), sim.parts_cover(mesh, hull.parts, samples=0)
    assert quick["volume_ratio"] == full["volume_ratio"] > 1.0 and np.isnan(quick["covered"]) and full["covered"] > 0.99


def test_approach_motion_is_the_running_maxima_bit_for_bit():
    """The read-back's push and turn (vectorised estimates, exact expressions where they can matter)
    equal _approach's window-by-window running maxima, and fail at the same window, on objects at
    rest, drifting, and pushed or turned past the limits."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(0)
    R0 = Rotation.random(random_state=1).as_matrix()
    p0 = rng.normal(size=3) * 0.1
    for scale in (0.0, 1e-9, 1e-5, 2e-3, 2e-2):
        P = p0 + scale * np.cumsum(rng.normal(size=(120, 3)), axis=0) / 10
        R = np.stack([Rotation.from_rotvec(scale * 3 * rng.normal(size=3)).as_matrix() @ R0 for _ in range(120)])
        push = turn = 0.0
        failed = None
        for j in range(len(P)):
            push = max(push, float(np.linalg.norm(P[j] - p0)))
            turn = max(turn, float(np.arccos(np.clip((np.sum(R0 * R[j]) - 1) / 2, -1, 1))))
            if push > sim.APPROACH_PUSH or turn > sim.APPROACH_TURN:
                failed = j
                break
        assert sim.engine._approach_motion(P, R, p0, R0) == (push, turn, failed), scale


# ----------------------------------------------------------------------------- stopping when the outcome is fixed (issue 17)
def test_fast_trials_have_the_reference_outcomes(pinned_objects):
    """method="fast" steps the same states in chunks and stops once the outcome is fixed: on every
    pinned trial (every outcome kind but "slipped", both approach collisions, pads, MuJoCo's
    defaults) it returns the reference's trial field for field, except the dropped bar, which it
    stops early with the same outcome."""
    early = 0
    for name, pose, kwargs, reason, slip, seconds, push in PINNED:
        fast = sim.run_trial(pinned_objects[name], pose, method="fast", **kwargs)
        ref = sim.run_trial(pinned_objects[name], pose, method="step", **kwargs)
        assert (fast.success, fast.reason) == (ref.success, ref.reason), (name, kwargs)
        if name not in CPU_SENSITIVE:
            assert (fast.success, fast.reason) == (reason == "lifted", reason), (name, kwargs)
        if fast != ref:
            assert fast.reason == "dropped" and fast.seconds < ref.seconds - 0.5, (fast, ref)
            assert (fast.points, fast.penetration, fast.push, fast.turn) == (ref.points, ref.penetration, ref.push, ref.turn)
            early += name not in CPU_SENSITIVE
    assert early == 1  # the bar at friction 0.248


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


def test_out_of_reach_needs_the_energy_and_the_distance(bar):
    """The stop rule is False while the bar is held (the tips touch it), True once the dropped bar
    lies on the table below the raised hand, and False again for that bar thrown upward fast
    enough to reach the gripper (K / (m g) from the free joint's velocity)."""
    import mujoco

    for friction, held in ((0.4, True), (0.2, False)):
        plan = sim.engine._prepare(bar, CENTRE, friction=friction)
        init, S, _ = sim.engine._native([plan], 1)
        end_of_lift = S[0][plan.closed + plan.steps["lift"] - 1].copy()
        assert sim.engine._out_of_reach(plan, end_of_lift) == (not held), friction
        trail = S[0][plan.closed:, 1 + plan.model.joint("hand").qposadr[0] + 2] - sim.engine._controls(plan)[plan.closed:, 4]
        assert np.abs(trail).max() < sim.DROP_MARGIN / 2  # the welded hand follows its target to well within the margin
    gap = plan.data.xpos[plan.model.body("hand").id][2] - plan.data.xipos[plan.model.body("object").id][2]
    thrown = end_of_lift.copy()
    v = 1 + plan.model.nq + plan.model.joint("object").dofadr[0]
    thrown[v + 2] = np.sqrt(2 * 9.81 * (gap + 0.1))  # enough to rise 10 cm above where the hand now is
    assert not sim.engine._out_of_reach(plan, thrown)
    reach, up, down, slack = sim.engine._object_reach(bar)
    assert reach == pytest.approx(np.linalg.norm([0.1, 0.015, 0.015])) and slack < 0.004
    assert up.max() == pytest.approx(reach, abs=slack) and np.all(up >= 0.015 - 1e-12)  # the bar's half sizes
    mujoco.mj_resetData(plan.model, plan.data)


def test_object_reach_grid_bounds_every_orientation(bar):
    """The grid bound of _object_reach against random orientations of the bar: for each, the
    highest point above the centre of mass is within slack of some grid direction's support whose
    depth is within slack of the orientation's own depth (what _out_of_reach relies on)."""
    from scipy.spatial.transform import Rotation

    reach, up, down, slack = sim.engine._object_reach(bar)
    P = np.concatenate([v for v, _ in bar.parts]) - bar.com
    for R in Rotation.random(300, random_state=3).as_matrix():
        u = R.T[:, 2]  # the world's vertical in the object frame
        height, depth = float((P @ u).max()), float((-P @ u).max())
        near = down <= depth + slack
        assert height <= up[near].max() + slack + 1e-12



def test_object_reach_over_the_hull_vertices_is_over_every_vertex():
    """_object_reach's maxima over the convex hull's vertices (the default) against every collision vertex
    (hull=False): the same reach, supports and depths, to the last bits of the products, on the lab nozzle's
    parts (3,058 vertices, 536 of them on the hull) and on the course gear (one prism per tooth)."""
    from gradelib import grasp_dataset

    for obj in (grasp_dataset.sim_object(grasp_dataset.make_objects(8)[7]), sim.sim_object("gear", mass=0.25)):
        (r1, up1, down1, s1), (r0, up0, down0, s0) = sim.engine._object_reach(obj), sim.engine._object_reach(obj, hull=False)
        assert r1 == r0 and s1 == s0 and up1.shape == up0.shape == (6 * (sim.engine._GRID + 1) ** 2,)
        assert np.abs(up1 - up0).max() <= 1e-15 and np.abs(down1 - down0).max() <= 1e-15


def test_record_trial_changes_no_outcome_bit_for_bit():
    """Issue 30: recording poses for the playback leaves every trial identical to run_trial's, with both methods."""
    b = sim.bar()
    centre = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])
    off = sim.approach_frame([0.08, -0.015, 0], [0.08, 0.015, 0])
    noise = sim.TrialNoise(0.002, np.radians(3), 0.2)
    for pose, mu, kw in ((centre, 0.5, {}), (centre, 0.24, {}), (off, 1.0, {}), (centre, 0.5, {"noise": noise, "seed": 3})):
        trial, rec = sim.record_trial(b, pose, every=7, friction=mu, **kw)
        assert trial == sim.run_trial(b, pose, friction=mu, **kw) == sim.run_trial(b, pose, friction=mu, method="step", **kw)
        n = int(round(trial.seconds / sim.TUNED.timestep))
        assert rec.t.shape == (-(-n // 7),) and rec.object.shape == (len(rec.t), 4, 4)
        assert np.allclose(rec.t, (np.arange(len(rec.t)) * 7 + 1) * sim.TUNED.timestep)
    # held at mu 0.5: the bar rises with the hand (10 cm lift, less the slip); dropped at 0.24: it stays on the table
    _, held = sim.record_trial(b, centre, friction=0.5)
    _, dropped = sim.record_trial(b, centre, friction=0.24)
    assert held.object[-1, 2, 3] - held.object[0, 2, 3] == pytest.approx(0.1, abs=0.002)
    assert abs(dropped.object[-1, 2, 3] - dropped.object[0, 2, 3]) < 0.002
    assert dropped.palm[-1, 2, 3] - dropped.palm[0, 2, 3] == pytest.approx(0.1, abs=0.002)  # the hand rose without it
    assert list(held.phases) == ["settle", "close", "squeeze", "lift", "hold"]
    with pytest.raises(ValueError, match="approach"):
        sim.record_trial(b, centre, approach=0.05)
    with pytest.raises((ValueError, TypeError), match="every"):
        sim.record_trial(b, centre, every=0)
