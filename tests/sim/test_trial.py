"""gradelib.sim.trial: hand calculations, determinism, approaches, outcomes, and recorded trials."""

import dataclasses
import numpy as np
import pytest

from gradelib import sim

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


def test_trials_with_an_approach_are_deterministic(bar):
    noise = sim.TrialNoise(0.002, np.radians(3), 0.2)
    a = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7, approach=0.05, approach_speed=0.2)
    sim.scene._MODELS.clear()
    b = sim.run_trial(bar, CENTRE, friction=0.3, noise=noise, seed=7, approach=0.05, approach_speed=0.2)
    assert a == b and a.push > 0  # every field, the approach's push included, bit for bit
    c, d = sim.run_trial(bar, BESIDE, approach=0.3), sim.run_trial(bar, BESIDE, approach=0.3)
    assert c == d and c.reason == "approach_collision"
    assert sim.run_trial(bar, CENTRE, noise=noise, seed=3, approach=0.0) == sim.run_trial(bar, CENTRE, noise=noise, seed=3)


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

