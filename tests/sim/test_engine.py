"""gradelib.sim.engine: the native rollout and the fast path against the reference stepping, bit for bit; the approach's
read-back; the reach bounds that stop a trial early."""

import numpy as np
import pytest

from gradelib import sim

CENTRE = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])  # the bar's middle, jaws across its width


# ----------------------------------------------------------------------------- the approach (issue 15)
@pytest.fixture(scope="module")
def bar():
    return sim.bar()


BESIDE = sim.approach_frame([0.17, -0.015, 0], [0.17, 0.015, 0], approach=(1, 0, 0))  # open jaws 7 cm past the bar's end, reaching along +x


def test_pregrasp_is_backed_off_along_the_approach_axis():
    """The pre-grasp origin is `approach` metres from the grasp origin, opposite the fingers' +z."""
    X = sim.approach_frame([0.01, -0.015, 0.02], [0.01, 0.015, 0.02], approach=(0.3, 0.2, -1.0))
    P = sim.engine._pregrasp(X, 0.1)
    assert np.allclose(P[:3, :3], X[:3, :3])
    assert np.allclose(P[:3, 3] - X[:3, 3], -0.1 * X[:3, 2]) and np.isclose(np.linalg.norm(P[:3, 3] - X[:3, 3]), 0.1)
    assert (P[:3, 3] - X[:3, 3]) @ np.array([0.3, 0.2, -1.0]) < 0  # backed off against the approach direction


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

    plan = sim.engine._prepare(bar, CENTRE, sim.TrialSettings(friction=0.4, approach=0.02))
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
        sim.engine._stepped(sim.engine._prepare(bar, CENTRE, sim.TrialSettings(friction=0.4, approach=0.02)))
    finally:
        mujoco.mj_step = real
    assert len(seen) == plan.nstep == len(U) and np.array_equal(np.array(seen), U)
    assert d.time == 0.0  # the plan's own data was not stepped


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


def test_out_of_reach_needs_the_energy_and_the_distance(bar):
    """The stop rule is False while the bar is held (the tips touch it), True once the dropped bar
    lies on the table below the raised hand, and False again for that bar thrown upward fast
    enough to reach the gripper (K / (m g) from the free joint's velocity)."""
    import mujoco

    for friction, held in ((0.4, True), (0.2, False)):
        plan = sim.engine._prepare(bar, CENTRE, sim.TrialSettings(friction=friction))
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

