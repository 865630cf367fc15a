"""One grasp-and-lift trial, stepped: the trial's types, its plan, MuJoCo's stepped path and native rollout, the process
pool and the fast path (private to :mod:`gradelib.sim`; the public calls are in :mod:`gradelib.sim.trial`).

Taught in lesson ``11_simulated_grasp_trials``; the phases, the approach and the failure reasons are stated in
:mod:`gradelib.sim`'s docstring.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass

import numpy as np

from ..validation import ArgumentTypeError, as_bool, as_choice, as_count, as_nonnegative, as_positive, as_real_scalar, check_work
from .scene import _check_scene_args, Gripper, Settings, SimObject, TUNED, _check_pose, build_scene, sim_object


# ----------------------------------------------------------------------------- trials
@dataclass(frozen=True)
class TrialNoise:
    """Noise of one trial: grasp-pose position (m, per axis) and rotation (rad, about a random
    axis) errors of the gripper, and friction multiplied by ``exp(N(0, friction^2))``."""

    position: float = 0.0
    rotation: float = 0.0
    friction: float = 0.0

    def __post_init__(self):
        for name, top in (("position", 1.0), ("rotation", np.pi), ("friction", 5.0)):
            object.__setattr__(self, name, as_nonnegative(getattr(self, name), f"noise.{name}", maximum=top))


@dataclass
class Trial:
    """Outcome of one grasp-and-lift trial and its diagnostics.

    ``success``: lifted with the gripper (rise at least ``lift - slip_limit``), in contact with both
    fingers at the end, rotated in the grip by less than ``rotation_limit``. ``reason``: "lifted",
    "collision" (the open gripper overlaps the object or table at the grasp pose), "missed" (a
    fingertip never touched the object while closing), "ejected" (both touched, but the object
    was squeezed out or a tip slid off an edge before the lift), "dropped", "slipped" or "rotated". ``slip`` (m) and
    ``rotation`` (rad): motion of the object relative to the hand from the end of closing to the
    end of the hold; ``contacts``: fingertip-object contact points at the end; ``rise`` (m);
    ``points``: the fingertip-object contact points (object frame) when the squeeze ends, a tuple of
    3-tuples (on a convex-hull model they can lie off the real surface: invented contacts);
    ``seconds``: simulated time; ``penetration`` (m): the deepest fingertip contact when the
    squeeze ends (MuJoCo's contacts are soft; the fingers' stiff settings keep it near 0.1 mm).
    With an approach (``run_trial(..., approach=d)``), ``reason`` can also be
    "approach_collision"; ``push`` (m) and ``turn`` (rad) are then the object's largest
    displacement and rotation from the start of the approach until closing begins, and
    ``approach_force`` (N) the largest total normal force of gripper-object contacts in that
    time (all 0 without an approach).
    """

    success: bool
    reason: str
    slip: float
    rotation: float
    rise: float
    contacts: int
    friction: float
    points: tuple = ()
    seconds: float = 0.0
    penetration: float = 0.0
    push: float = 0.0
    turn: float = 0.0
    approach_force: float = 0.0

    def __post_init__(self):
        for name in ("slip", "rotation", "friction", "seconds", "penetration", "push", "turn", "approach_force"):
            as_nonnegative(getattr(self, name), name)
        as_real_scalar(self.rise, "rise")
        as_count(self.contacts, "contacts")
        as_bool(self.success, "success")
        if not isinstance(self.points, tuple):
            raise ArgumentTypeError(f"points must be a tuple of 3-tuples, got {type(self.points).__name__}")
        if self.reason not in REASONS:
            raise ValueError(f"reason must be one of {', '.join(REASONS)}, got {self.reason!r}")
        if self.success != (self.reason == "lifted"):
            raise ValueError(f"success must be True exactly when reason is 'lifted', got {self.success!r} with {self.reason!r}")


REASONS = ("lifted", "collision", "approach_collision", "missed", "ejected", "dropped", "slipped", "rotated")
"""Every :attr:`Trial.reason`; only ``"lifted"`` is a success."""
COLLISION = "collision"
"""The reason of a trial whose open gripper already overlaps the object or table at the grasp pose: no
lift was tried. :func:`metric_aucs` and :func:`per_object_aucs` count it as a failure or leave it out
(``collisions=``)."""
COLLISION_OPTIONS = ("fail", "exclude")


_PHASES = {"settle": 0.1, "squeeze": 0.2, "lift": 1.2, "hold": 1.0}

APPROACH_SPEED = 0.1
"""Default approach speed (m/s) of :func:`run_trial`: 10 cm/s, a slow final approach (the lab did not record its own)."""
APPROACH_PUSH = 0.005
"""Largest push of the object (m) during the approach that still counts as a clear approach."""
APPROACH_TURN = float(np.radians(5.0))
"""Largest turn of the object (rad) during the approach that still counts as a clear approach."""
APPROACH_FORCE = 2.0
"""Largest total gripper-object normal force during the approach, in multiples of the object's weight."""
MAX_APPROACH_STEPS = 100_000
"""Bound on the approach's simulation steps (``approach / approach_speed / timestep``): 200 s at 2 ms."""
SLIP_LIMIT = 0.02
"""Largest slip (m) of the object in the fingers, and shortfall of its rise, that still counts as lifted: 2 cm."""
ROTATION_LIMIT = float(np.radians(15.0))
"""Largest turn (rad) of the object in the grasp that still counts as lifted: 15 degrees."""
STUDY_NOISE = TrialNoise(0.002, float(np.radians(3.0)), 0.2)
"""The noise of the course's studies (lessons 11 and 12, the grasp dataset): 2 mm and 3 degrees of pose error, 20% of
friction. The default of :func:`gradelib.sim.grasp_study`, :func:`gradelib.sim.rerun` and :func:`gradelib.sim.lab_trials`."""


@dataclass(frozen=True)
class TrialSettings:
    """The settings of a grasp-and-lift trial, with the course's defaults, checked once when made.

    ``friction`` (finger-object coefficient) and ``grip_force`` (N per finger), the ``gripper`` and the solver
    ``settings``, ``table_friction``, ``lift`` (m), the lifted test's ``slip_limit`` (m, :data:`SLIP_LIMIT`) and
    ``rotation_limit`` (rad, :data:`ROTATION_LIMIT`), and the approach: ``approach`` (m back along the grasp frame's
    ``-z``, 0: none) at ``approach_speed`` (m/s). Every trial function takes these as keyword arguments and makes one
    of these (:func:`gradelib.sim.run_trial` documents what each does); studies make one for all their trials, and
    the engine trusts it. :meth:`record` is what the grasp dataset's manifest stores. Taught in lesson 11.

    >>> TrialSettings(friction=0.4).grip_force, TrialSettings().slip_limit
    (10.0, 0.02)
    """

    friction: float = 0.5
    grip_force: float = 10.0
    gripper: Gripper = Gripper()
    settings: Settings = TUNED
    table_friction: float = 0.5
    lift: float = 0.10
    slip_limit: float = SLIP_LIMIT
    rotation_limit: float = ROTATION_LIMIT
    approach: float = 0.0
    approach_speed: float = APPROACH_SPEED

    def __post_init__(self):
        put = object.__setattr__  # frozen: store the checked floats
        put(self, "table_friction", _check_scene_args(self.gripper, self.settings, self.table_friction))
        put(self, "friction", as_nonnegative(self.friction, "friction"))
        put(self, "grip_force", as_positive(self.grip_force, "grip_force"))
        put(self, "lift", as_positive(self.lift, "lift", maximum=1.0))
        put(self, "slip_limit", as_nonnegative(self.slip_limit, "slip_limit"))
        put(self, "rotation_limit", as_nonnegative(self.rotation_limit, "rotation_limit", maximum=np.pi))
        approach, speed, _ = _check_approach(self.approach, self.approach_speed, self.settings.timestep)
        put(self, "approach", approach)
        put(self, "approach_speed", speed)

    @property
    def approach_steps(self) -> int:
        """Simulation steps of the approach (0 without one)."""
        return _approach_steps(self.approach, self.approach_speed, self.settings.timestep)  # checked when made

    def record(self) -> dict:
        """Every setting as JSON-ready values (the gripper's and the solver's as dicts)."""
        from dataclasses import asdict

        return asdict(self)


def _trial_settings(trial, settings: dict) -> TrialSettings:
    """The one :class:`TrialSettings` of a call: ``trial`` (or the defaults) with the keyword ``settings`` applied."""
    from dataclasses import replace

    if trial is None:
        return TrialSettings(**settings)
    if not isinstance(trial, TrialSettings):
        raise ArgumentTypeError(f"trial must be a sim.TrialSettings or None, got {type(trial).__name__}")
    return replace(trial, **settings) if settings else trial


def _check_noise(noise) -> None:
    """``noise`` must be a :class:`TrialNoise` or None (no noise)."""
    if noise is not None and not isinstance(noise, TrialNoise):
        raise ArgumentTypeError(f"noise must be a TrialNoise (position m, rotation rad, friction) or None, got {noise!r:.60}")


def _pose_of(d, body):
    X = np.eye(4)
    X[:3, :3] = d.xmat[body].reshape(3, 3)
    X[:3, 3] = d.xpos[body]
    return X


def _approach_steps(approach, approach_speed, timestep) -> int:
    return int(np.ceil(float(approach) / float(approach_speed) / timestep)) if approach > 0 else 0


def _check_approach(approach, approach_speed, timestep):
    """Checked approach distance (m, 0 = none) and speed (m/s); the step count must stay bounded."""
    approach = as_nonnegative(approach, "approach")
    approach_speed = as_positive(approach_speed, "approach_speed")
    steps = _approach_steps(approach, approach_speed, timestep)
    if steps > MAX_APPROACH_STEPS:
        raise ValueError(f"approach / approach_speed must take at most {MAX_APPROACH_STEPS} steps of {timestep} s, "
                         f"got {steps} ({approach!r} m at {approach_speed!r} m/s)")
    return float(approach), float(approach_speed), steps


def _pregrasp(X_OG, approach):
    """The pre-grasp pose: ``X_OG`` moved ``approach`` metres back along its own ``-z`` (the fingers reach along ``+z``)."""
    X = X_OG.copy()
    X[:3, 3] -= approach * X_OG[:3, 2]
    return X


def _perturbed(X_OG, friction, noise, seed):
    """The noisy grasp pose and friction of one trial (rotation about a random axis, Rodrigues)."""
    rng = np.random.default_rng(seed)
    mu = float(friction) * float(np.exp(noise.friction * rng.normal())) if noise.friction else float(friction)
    if noise.position or noise.rotation:
        X_OG = X_OG.copy()
        X_OG[:3, 3] += noise.position * rng.normal(size=3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = noise.rotation * rng.normal()
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        X_OG[:3, :3] = (np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K) @ X_OG[:3, :3]
    return X_OG, mu


def _trial_values(model, gripper, mu, grip_force):
    """``model`` (a copy of a cached model) with one trial's finger friction and force limits."""
    gamma = gripper.gamma(mu)
    for name in ("left_tip", "right_tip", "left_link", "right_link", "palm"):  # per-trial values in the cached model
        model.geom_friction[model.geom(name).id] = [mu, gamma, 0.0]
    for act in ("left", "right"):
        model.actuator_forcerange[model.actuator(act).id] = [-grip_force, grip_force]
    return model


def _placed(obj, X_OG, gripper, settings, table_friction, mu=0.5, grip_force=10.0):
    """Model and data with the object on the table and the open gripper at ``X_OG`` (forward run)."""
    import mujoco

    model = _trial_values(build_scene(obj, gripper, settings, table_friction), gripper, mu, grip_force)
    d = mujoco.MjData(model)
    X_WG = X_OG.copy()
    X_WG[2, 3] += obj.rest_z  # the object frame stands rest_z above the table (world z = 0)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, X_WG[:3, :3].ravel())
    mocap = model.body_mocapid[model.body("target").id]
    d.mocap_pos[mocap], d.mocap_quat[mocap] = X_WG[:3, 3], quat
    a = model.joint("hand").qposadr[0]
    d.qpos[a:a + 3], d.qpos[a + 3:a + 7] = X_WG[:3, 3], quat
    open_q = gripper.max_opening / 2 + gripper.half_thickness
    d.qpos[model.joint("left").qposadr[0]], d.qpos[model.joint("right").qposadr[0]] = -open_q, open_q
    d.ctrl[:] = [-open_q, open_q]
    mujoco.mj_forward(model, d)
    return model, d


def _contact_arrays(d):
    """``(geom (n, 2), dist (n,), pos (n, 3))`` of the data's contacts, in MuJoCo's order."""
    n = d.ncon
    if not n:
        return np.zeros((0, 2), int), np.zeros(0), np.zeros((0, 3))
    c = d.contact
    return np.asarray(c.geom)[:n], np.asarray(c.dist)[:n], np.asarray(c.pos)[:n]


def _gripper_overlaps(model, d) -> bool:
    """Does the gripper penetrate the object or the table?"""
    geoms, dist, _ = _contact_arrays(d)
    bodies = model.geom_bodyid[geoms]
    gripper = np.isin(bodies, [model.body(n).id for n in ("hand", "left", "right")])
    others = np.isin(bodies, [model.body("object").id, model.body("world").id])
    return bool(np.any((dist < 0) & gripper.any(axis=1) & others.any(axis=1)))


def _tip_contacts(model, d):
    """Fingertip-object contacts: ({"left_tip": count, "right_tip": count}, [world points], depth).

    Only the tips count: a finger link or the palm touching the object is not the grasp the
    metrics describe. ``depth`` (m) is the deepest penetration among them (0 without any)."""
    geoms, dist, pos = _contact_arrays(d)
    bodies = model.geom_bodyid[geoms]
    on_object = bodies == model.body("object").id
    per_tip, hits = {}, np.zeros(len(geoms), bool)
    for name in ("left_tip", "right_tip"):
        g = model.geom(name).id
        mine = ((geoms[:, 0] == g) & on_object[:, 1]) | ((geoms[:, 1] == g) & on_object[:, 0])
        per_tip[name] = int(mine.sum())
        hits |= mine
    points = [p.copy() for p in pos[hits]]
    depth = max([0.0] + [-float(x) for x in dist[hits]])
    return per_tip, points, depth


def _approach_contacts(model, d, gripper_bodies, obj_body, table_geom):
    """(gripper touches the table, total normal force (N) of gripper-object contacts) at this step."""
    import mujoco

    if not d.ncon:
        return False, 0.0
    geoms = np.asarray(d.contact.geom)[: d.ncon]  # (ncon, 2)
    bodies = model.geom_bodyid[geoms]
    mine = np.isin(bodies, gripper_bodies)
    cross = mine[:, 0] != mine[:, 1]
    if not cross.any():
        return False, 0.0
    if np.any(cross & np.any(geoms == table_geom, axis=1)):
        return True, 0.0
    force, f6 = 0.0, np.zeros(6)
    for i in np.flatnonzero(cross & np.any(bodies == obj_body, axis=1)):
        mujoco.mj_contactForce(model, d, int(i), f6)
        force += abs(float(f6[0]))
    return False, force


APPROACH_WINDOW = 5
"""Steps (10 ms; 1 mm of travel at 10 cm/s) over which the approach's contact force is averaged;
the push and turn are checked at the end of each window and at the approach's last step."""


def _approach(model, d, X_OG, obj, approach, speed, steps, settle):
    """Settle at the pre-grasp pose, move the hand straight to ``X_OG`` and dwell ``settle`` steps.

    Returns ``(clear, push, turn, force)``: ``clear`` False as soon as the gripper touches the
    table, pushes the object more than :data:`APPROACH_PUSH`, turns it more than
    :data:`APPROACH_TURN`, or presses on it with more than :data:`APPROACH_FORCE` times its weight
    on average over :data:`APPROACH_WINDOW` steps (a sustained press, not a 2 ms impact peak).
    ``force`` is the largest such window average.
    """
    import mujoco

    mocap = model.body_mocapid[model.body("target").id]
    body = model.body("object").id
    gripper_bodies = np.array([model.body(n).id for n in ("hand", "left", "right")])
    table = int(model.geom("table").id)
    for _ in range(settle):
        mujoco.mj_step(model, d)
    start, goal = d.mocap_pos[mocap].copy(), X_OG[:3, 3] + np.array([0.0, 0.0, obj.rest_z])
    p0, R0 = d.xpos[body].copy(), d.xmat[body].reshape(3, 3).copy()
    limit = APPROACH_FORCE * obj.mass * 9.81
    push = turn = force = window = 0.0
    total = steps + settle
    for i in range(total):
        s = min(1.0, (i + 1) / steps)
        d.mocap_pos[mocap] = start + s * (goal - start)
        mujoco.mj_step(model, d)
        table_hit, f = _approach_contacts(model, d, gripper_bodies, body, table)
        window += f
        if table_hit:
            return False, push, turn, force
        if (i + 1) % APPROACH_WINDOW and i != total - 1:
            continue
        force, window = max(force, window / APPROACH_WINDOW), 0.0
        push = max(push, float(np.linalg.norm(d.xpos[body] - p0)))
        turn = max(turn, float(np.arccos(np.clip((np.sum(R0 * d.xmat[body].reshape(3, 3)) - 1) / 2, -1, 1))))
        if push > APPROACH_PUSH or turn > APPROACH_TURN or force > limit:
            return False, push, turn, force
    return True, push, turn, force


def pose_collides(obj, grasp_pose, gripper: Gripper = Gripper(), settings: Settings = TUNED,
                  table_friction: float = 0.5) -> bool:
    """Would the open gripper at ``grasp_pose`` (``X_OG``) overlap the standing object or the table?"""
    table_friction = _check_scene_args(gripper, settings, table_friction)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    return _gripper_overlaps(*_placed(obj, _check_pose(grasp_pose), gripper, settings, float(table_friction)))


METHODS = ("rollout", "step", "fast")
"""How :func:`run_trial` steps MuJoCo: ``"rollout"`` (default) computes the whole trial's
controls up front and steps it natively with ``mujoco.rollout`` (many trials on several threads);
``"step"`` is the reference, one ``mj_step`` call per step from Python with the checks in the loop.
Both give the same :class:`Trial`, bit for bit (``tests/sim/``). ``"fast"`` (the default of
the study functions :func:`grasp_study`, :func:`rerun` and :func:`lab_trials`) steps natively too,
each trial in the calling worker thread, and stops it once its outcome is fixed: after the squeeze
when it is "missed" or "ejected" (as the reference does), and during the lift or hold when the
dropped object is out of the gripper's reach for good (:func:`_out_of_reach`, an energy bound).
Every state it computes is the reference's, bit for bit, so every trial has the reference's
success and outcome kind, and every trial but those stopped as "dropped" is the reference's
:class:`Trial` field for field (``tests/sim/``; all 500 of the study's trials, with and
without the approach, in ``benchmarks/sim.py``)."""


@dataclass
class _Plan:
    """One trial placed and ready to step: the model and data, its phase lengths and arguments."""

    obj: SimObject
    X_OG: np.ndarray
    mu: float
    model: object
    data: object
    gripper: Gripper
    trial: TrialSettings
    steps: dict
    approach_steps: int
    open_q: float
    overshoot: float
    job: tuple  # (grasp_pose, TrialSettings, noise, seed) to run the trial again with method="step"

    @property
    def gripper_geoms(self) -> list:
        """Every geom of the hand and the fingers."""
        bodies = {self.model.body(n).id for n in ("hand", "left", "right")}
        return [g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] in bodies]

    @property
    def pre(self) -> int:
        """Steps before the jaws start to close: the settle, or the approach with its two dwells."""
        s = self.steps["settle"]
        return s + (self.approach_steps + s if self.approach_steps else 0)

    @property
    def closed(self) -> int:
        """Steps until the squeeze ends."""
        return self.pre + self.steps["close"] + self.steps["squeeze"]

    @property
    def nstep(self) -> int:
        return self.closed + self.steps["lift"] + self.steps["hold"]


def _prepare(obj, grasp_pose, trial: TrialSettings, noise=None, seed=0):
    """Draw the trial's noise and place the open gripper: a :class:`Trial` if it ends there ("collision", or
    "approach_collision" at the pre-grasp pose), else a :class:`_Plan`. ``trial`` is checked (a :class:`TrialSettings`)."""
    job = (grasp_pose, trial, noise, seed)
    _check_noise(noise)
    seed = as_count(seed, "seed")
    gripper, settings, approach = trial.gripper, trial.settings, trial.approach
    approach_steps = trial.approach_steps
    X_OG, mu = _perturbed(_check_pose(grasp_pose), trial.friction, noise or TrialNoise(), seed)
    dt = settings.timestep
    steps = {k: int(round(v / dt)) for k, v in _PHASES.items()}
    open_q = gripper.max_opening / 2 + gripper.half_thickness
    steps["close"] = int(round((open_q / gripper.close_speed + 0.05) / dt))
    check_work(sum(steps.values()) + (approach_steps + steps["settle"] if approach_steps else 0),
               "the trial's duration / settings.timestep")
    model, d = _placed(obj, X_OG, gripper, settings, trial.table_friction, mu, trial.grip_force)
    if _gripper_overlaps(model, d):
        return Trial(False, "collision", 0.0, 0.0, 0.0, 0, mu)
    if approach_steps:
        model, d = _placed(obj, _pregrasp(X_OG, approach), gripper, settings, trial.table_friction, mu, trial.grip_force)
        if _gripper_overlaps(model, d):
            return Trial(False, "approach_collision", 0.0, 0.0, 0.0, 0, mu, seconds=float(d.time))
    overshoot = 0.03 + 2 * gripper.half_thickness  # commanded past the centre: the servo saturates at grip_force
    return _Plan(obj, X_OG, mu, model, d, gripper, trial, steps, approach_steps, open_q, overshoot, job)


def _stepped(plan: _Plan, mark=None, on_step=None) -> Trial:
    """The reference stepping: one ``mj_step`` per step from Python, the checks inside the loops.

    ``mark``, if given, is called with each phase's name as it ends ("settle" or "approach",
    "close", "squeeze", "lift", "hold"): ``benchmarks/sim.py`` times the phases with it.
    ``on_step(d)``, if given, is called after every step outside the approach (it must only read
    ``d``: :func:`record_trial` records poses with it)."""
    import mujoco

    mark = mark or (lambda phase: None)
    if on_step is not None:
        def mj_step(model, d, _step=mujoco.mj_step):
            _step(model, d)
            on_step(d)
    else:
        mj_step = mujoco.mj_step

    model, d, gripper, steps, mu = plan.model, plan.data, plan.gripper, plan.steps, plan.mu
    lift, obj, open_q, overshoot = plan.trial.lift, plan.obj, plan.open_q, plan.overshoot
    dt = model.opt.timestep
    push = turn = approach_force = 0.0
    if plan.approach_steps:
        clear, push, turn, approach_force = _approach(model, d, plan.X_OG, obj, plan.trial.approach, plan.trial.approach_speed,
                                                      plan.approach_steps, steps["settle"])
        if not clear:
            return Trial(False, "approach_collision", 0.0, 0.0, 0.0, 0, mu, seconds=float(d.time), push=push, turn=turn,
                         approach_force=approach_force)
        mark("approach")
    else:
        for _ in range(steps["settle"]):
            mj_step(model, d)
        mark("settle")
    touched = {"left_tip": False, "right_tip": False}
    for i in range(steps["close"] + steps["squeeze"]):
        q = max(open_q - gripper.close_speed * (i + 1) * dt, -overshoot)
        d.ctrl[:] = [-q, q]
        mj_step(model, d)
        if i % 5 == 0:
            for tip, n in _tip_contacts(model, d)[0].items():
                touched[tip] |= n > 0
        if i == steps["close"] - 1:
            mark("close")
    mark("squeeze")
    per_tip, points, depth = _tip_contacts(model, d)
    grip = _gripped(plan, d, per_tip, points, depth, push, turn, approach_force, touched)
    if isinstance(grip, Trial):
        return grip
    mocap = model.body_mocapid[model.body("target").id]
    start = d.mocap_pos[mocap].copy()
    for i in range(steps["lift"] + steps["hold"]):
        s = min(1.0, (i + 1) / steps["lift"])
        d.mocap_pos[mocap] = start + [0.0, 0.0, lift * 0.5 * (1 - np.cos(np.pi * s))]
        mj_step(model, d)
        if i == steps["lift"] - 1:
            mark("lift")
    mark("hold")
    return _held(plan, d, grip, float(d.time))


def _gripped(plan, d, per_tip, points, depth, push, turn, approach_force, touched):
    """After the squeeze: the failed :class:`Trial` ("missed", "ejected") or what the lift compares with.

    ``touched`` is a dict of the tips' contact flags while closing, or a function returning it
    (called only when a tip has lost the object)."""
    model = plan.model
    obj_body, hand = model.body("object").id, model.body("hand").id
    X_WO0 = _pose_of(d, obj_body)
    local = tuple(tuple(float(v) for v in X_WO0[:3, :3].T @ (p - X_WO0[:3, 3])) for p in points)
    if min(per_tip.values()) == 0:
        seconds = float(d.time)
        touched = touched if isinstance(touched, dict) else touched()
        reason = "ejected" if all(touched.values()) else "missed"
        return Trial(False, reason, 0.0, 0.0, 0.0, len(points), plan.mu, local, seconds, depth, push, turn, approach_force)
    X_GO0 = np.linalg.inv(_pose_of(d, hand)) @ X_WO0
    return {"X_GO0": X_GO0, "z0": float(d.xpos[obj_body][2]), "local": local, "depth": depth, "push": push, "turn": turn,
            "approach_force": approach_force}


def _held(plan, d, grip, seconds) -> Trial:
    """The outcome at the end of the hold, from the data ``d`` after the last step."""
    model, trial = plan.model, plan.trial
    obj_body, hand = model.body("object").id, model.body("hand").id
    lift = trial.lift
    X_GO1 = np.linalg.inv(_pose_of(d, hand)) @ _pose_of(d, obj_body)
    X_GO0 = grip["X_GO0"]
    slip = float(np.linalg.norm(X_GO1[:3, 3] - X_GO0[:3, 3]))
    rotation = float(np.arccos(np.clip((np.trace(X_GO0[:3, :3].T @ X_GO1[:3, :3]) - 1) / 2, -1, 1)))
    rise = float(d.xpos[obj_body][2]) - grip["z0"]
    per_tip, end_points, _ = _tip_contacts(model, d)
    if min(per_tip.values()) == 0 or rise < lift / 2:
        reason = "dropped"
    elif rotation > trial.rotation_limit:
        reason = "rotated"
    elif slip > trial.slip_limit or rise < lift - trial.slip_limit:
        reason = "slipped"
    else:
        reason = "lifted"
    return Trial(reason == "lifted", reason, slip, rotation, rise, len(end_points), plan.mu, grip["local"], seconds,
                 grip["depth"], grip["push"], grip["turn"], grip["approach_force"])


# ----------------------------------------------------------------------------- the native path
def _state_specs():
    import mujoco

    S = mujoco.mjtState
    return int(S.mjSTATE_FULLPHYSICS), int(S.mjSTATE_CTRL | S.mjSTATE_MOCAP_POS | S.mjSTATE_MOCAP_QUAT)


def _controls(plan: _Plan) -> np.ndarray:
    """Every step's ``(ctrl (2), mocap_pos (3), mocap_quat (4))``, (nstep, 9): what :func:`_stepped`
    sets before each ``mj_step``, computed with the same floating-point operations."""
    m, d, steps = plan.model, plan.data, plan.steps
    mocap = m.body_mocapid[m.body("target").id]
    U = np.empty((plan.nstep, 9))
    U[:, 5:9] = d.mocap_quat[mocap]
    pos = d.mocap_pos[mocap].copy()
    k = steps["settle"]
    U[:k, 0:2], U[:k, 2:5] = d.ctrl, pos
    if plan.approach_steps:
        start, goal = pos, plan.X_OG[:3, 3] + np.array([0.0, 0.0, plan.obj.rest_z])
        total = plan.approach_steps + steps["settle"]
        s = np.minimum(1.0, np.arange(1, total + 1) / plan.approach_steps)[:, None]
        U[k:k + total, 0:2], U[k:k + total, 2:5] = d.ctrl, start + s * (goal - start)
        k += total
        pos = U[k - 1, 2:5].copy()
    n = steps["close"] + steps["squeeze"]
    q = np.maximum(plan.open_q - plan.gripper.close_speed * np.arange(1, n + 1) * m.opt.timestep, -plan.overshoot)
    U[k:k + n, 0], U[k:k + n, 1], U[k:k + n, 2:5] = -q, q, pos
    k += n
    s = np.minimum(1.0, np.arange(1, steps["lift"] + steps["hold"] + 1) / steps["lift"])
    U[k:, 0:2] = U[k - 1, 0:2]
    U[k:, 2:5] = pos + np.stack([np.zeros_like(s), np.zeros_like(s), plan.trial.lift * 0.5 * (1 - np.cos(np.pi * s))], axis=1)
    return U


_POOLS: dict = {}


def _pool(workers: int):
    """A ``mujoco.rollout.Rollout`` thread pool of this process (a forked child makes its own)."""
    from mujoco import rollout

    key = (os.getpid(), workers)
    if key not in _POOLS:
        _POOLS[key] = rollout.Rollout(nthread=workers if workers > 1 else 0)
    return _POOLS[key]


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _native(plans, workers: int):
    """Every step of plans of one model size, stepped by ``mujoco.rollout`` on ``workers`` threads.

    Returns ``(init (B, nstate), states (B, nstep, nstate), sensors (B, nstep, nsensordata))``:
    the initial states and the state and sensors after each step. Releases the GIL while it steps."""
    import mujoco

    full, spec = _state_specs()
    m0 = plans[0].model
    nstate = mujoco.mj_stateSize(m0, full)
    init = np.empty((len(plans), nstate))
    for i, p in enumerate(plans):
        mujoco.mj_getState(p.model, p.data, init[i], full)
    U = np.stack([_controls(p) for p in plans])
    warm = np.stack([p.data.qacc_warmstart for p in plans])
    n = min(workers, len(plans))
    datas = [mujoco.MjData(m0) for _ in range(max(n, 1))]
    states = np.empty((len(plans), plans[0].nstep, nstate))
    sensors = np.empty((len(plans), plans[0].nstep, m0.nsensordata))
    _pool(n).rollout([p.model for p in plans], datas if n > 1 else datas[0], init, U, control_spec=spec,
                     initial_warmstart=warm, state=states, sensordata=sensors)
    return init, states, sensors


def _push(p, p0) -> float:
    return float(np.linalg.norm(p - p0))  # as _approach computes it


def _turn(R, R0) -> float:
    return float(np.arccos(np.clip((np.sum(R0 * R) - 1) / 2, -1, 1)))  # as _approach computes it


def _approach_motion(P, R, p0, R0):
    """``(push, turn, failed)`` of a contact-free approach from the object's poses at the window ends.

    The same numbers as :func:`_approach`'s running maxima, bit for bit, with its expressions
    evaluated only where they can matter: vectorised estimates (a few ulp from the exact values:
    another summation order) pick the windows that can hold the maxima, and the exact expressions
    decide among them. ``failed`` is the first window whose push or turn exceeds its limit (then
    the maxima so far), found window by window whenever an estimate comes near a limit."""
    near = 1e-9  # relative margin, far above the estimates' few-ulp error
    pushes = np.sqrt(np.sum((P - p0) ** 2, axis=1))
    cosines = np.clip((np.sum(R0 * R, axis=(1, 2)) - 1) / 2, -1, 1)
    if pushes.max(initial=0.0) >= APPROACH_PUSH * (1 - near) or cosines.min(initial=1.0) <= np.cos(APPROACH_TURN) + near:
        push = turn = 0.0
        for j in range(len(P)):
            push, turn = max(push, _push(P[j], p0)), max(turn, _turn(R[j], R0))
            if push > APPROACH_PUSH or turn > APPROACH_TURN:
                return push, turn, j
        return push, turn, None
    top = pushes.max(initial=0.0) * (1 - near)
    push = max([0.0] + [_push(P[j], p0) for j in np.flatnonzero(pushes >= top)])
    low = cosines.min(initial=1.0) + 1e-14  # arccos is decreasing: the largest turn has the smallest cosine
    turn = max([0.0] + [_turn(R[j], R0) for j in np.flatnonzero(cosines <= low)])
    return push, turn, None


def _finish(plan: _Plan, init, S, sensors):
    """The :class:`Trial` of a natively stepped plan, read from its states as :func:`_stepped` reads its data.

    After ``mj_step`` number ``k`` (0-based) MuJoCo's data holds positions, contacts and sensors
    computed from the state *before* that step (the integration comes last), so what the
    reference reads after step ``k`` is recomputed here from state ``k - 1`` (``init`` for k = 0).
    ``None``: an approach that touched something, for the reference to decide.
    """
    grip = _grip(plan, init, S, sensors)
    if grip is None or isinstance(grip, Trial):
        return grip
    return _held(plan, _read(plan, S[plan.nstep - 2]), grip, float(S[plan.nstep - 1][0]))


def _read(plan: _Plan, state, position: bool = True):
    """The plan's data at ``state`` with positions (and contacts) recomputed: what ``mj_step`` leaves
    in the data after the step that starts from ``state``."""
    import mujoco

    mujoco.mj_setState(plan.model, plan.data, state, _state_specs()[0])
    (mujoco.mj_fwdPosition if position else mujoco.mj_kinematics)(plan.model, plan.data)
    return plan.data


def _grip(plan: _Plan, init, S, sensors):
    """The approach and grip read-back of :func:`_finish` from states ``S`` of steps ``0..closed-1``
    (at least): a finished :class:`Trial` ("approach_collision", "missed", "ejected"), ``None`` for
    the reference, or the grip that :func:`_held` compares the end of the hold with."""
    m, d, steps = plan.model, plan.data, plan.steps

    def after(k, position=True):
        return _read(plan, init if k == 0 else S[k - 1], position)

    push = turn = force = 0.0
    if plan.approach_steps:
        settle, total = steps["settle"], plan.approach_steps + steps["settle"]
        if np.any(sensors[settle:settle + total, 0] > 0):
            return None  # the gripper touched something on the way: the reference's force and table rules decide
        body = m.body("object").id
        after(settle - 1, position=False)
        p0, R0 = d.xpos[body].copy(), d.xmat[body].reshape(3, 3).copy()
        ends = [i for i in range(total) if not ((i + 1) % APPROACH_WINDOW and i != total - 1)]
        P, R = np.empty((len(ends), 3)), np.empty((len(ends), 3, 3))
        for j, i in enumerate(ends):
            after(settle + i, position=False)
            P[j], R[j] = d.xpos[body], d.xmat[body].reshape(3, 3)
        push, turn, failed = _approach_motion(P, R, p0, R0)
        if failed is not None:
            return Trial(False, "approach_collision", 0.0, 0.0, 0.0, 0, plan.mu, seconds=float(S[settle + ends[failed]][0]),
                         push=push, turn=turn, approach_force=force)

    def touched():
        flags = {"left_tip": False, "right_tip": False}
        for i in range(0, steps["close"] + steps["squeeze"], 5):
            for tip, n in _tip_contacts(m, after(plan.pre + i))[0].items():
                flags[tip] |= n > 0
        return flags

    end = plan.closed - 1
    per_tip, points, depth = _tip_contacts(m, after(end))
    d.time = S[end][0]
    return _gripped(plan, d, per_tip, points, depth, push, turn, force, touched)


_LOCAL = threading.local()


def _rollout_here():
    """A ``mujoco.rollout.Rollout`` that steps in the calling thread (``nthread=0``), one per thread."""
    from mujoco import rollout

    if getattr(_LOCAL, "pid", None) != os.getpid():
        _LOCAL.pid, _LOCAL.rollout = os.getpid(), rollout.Rollout(nthread=0)
    return _LOCAL.rollout


DROP_CHECK = 100
"""Steps (0.2 s) between the checks of ``method="fast"``'s stop rule during the lift and hold."""
DROP_MARGIN = 0.01
"""Clearance (m) the stop rule of ``method="fast"`` keeps between the highest point the dropped
object can reach and the lowest point the gripper can reach (see :func:`_out_of_reach`)."""


_REACH: dict = {}
_GRID = 40
"""Directions per cube-face edge of :func:`_object_reach`'s grid (6 x 40 x 40 = 9,600 directions)."""


def _object_reach(obj: SimObject, hull: bool = True):
    """``(reach, up, down, slack)``: bounds on how high the object's points can stand above its centre of mass.

    ``reach`` (m): the largest distance of a collision vertex from the centre of mass. For the
    unit directions ``u`` of a grid on the cube's faces, normalised (:data:`_GRID`), ``up[i]`` is
    the support ``max_p u_i . p`` and ``down[i]`` is ``max_p -u_i . p`` (vertices ``p`` relative to
    the centre of mass, object frame). Any unit direction lies within ``slack / reach`` radians of
    a grid direction (the grid's spacing ``2 / _GRID`` on the cube, at most ``sqrt(2) / _GRID``
    from a node, and normalising the cube's surface, at least 1 from the centre, does not lengthen
    arcs), and a support function changes by at most ``reach`` times the angle: so for every
    orientation of the object, with ``u`` the world's vertical in the object frame, the height of
    its highest point above the centre of mass is within ``slack`` of ``up`` at some grid
    direction whose ``down`` is within ``slack`` of the true depth of its lowest point. Cached per object.

    ``hull`` (default): the maxima are taken over the vertices of the points' convex hull only, a
    subset of the points: a linear function (a support) and a convex one (the distance) are largest
    over a polytope at one of its vertices, so the values are the same (up to the last bit of the
    products; ``tests/sim/`` compares with ``hull=False``, every vertex). The lab pawn's parts
    have 10,842 vertices, 3,138 of them on the hull."""
    if (obj.key, hull) not in _REACH:
        P = np.concatenate([v for v, _ in obj.parts]) - obj.com
        if hull:
            from scipy.spatial import ConvexHull, QhullError

            try:
                P = P[ConvexHull(P).vertices]
            except QhullError:  # flat or degenerate points (qhull refuses them): every point, the reference
                pass
        reach = float(np.linalg.norm(P, axis=1).max())
        t = (np.arange(_GRID + 1) / _GRID) * 2 - 1
        a, b = [x.ravel() for x in np.meshgrid(t, t)]
        one = np.ones_like(a)
        U = np.concatenate([np.stack(c, axis=1) for s in (1.0, -1.0)
                            for c in ((s * one, a, b), (a, s * one, b), (a, b, s * one))])
        U /= np.linalg.norm(U, axis=1, keepdims=True)
        heights = P @ U.T  # (vertices, directions)
        _REACH[(obj.key, hull)] = (reach, heights.max(axis=0), (-heights).max(axis=0), reach * np.sqrt(2) / _GRID)
    return _REACH[(obj.key, hull)]


def _out_of_reach(plan: _Plan, state) -> bool:
    """Can the gripper never touch the object again? The stop rule of ``method="fast"``, exact:

    Tested at ``state`` during the lift and hold, when the hand only rises (the lift's cosine
    profile is non-decreasing, the hold constant) and the jaws are commanded shut (each finger
    moves along the jaw axis between where it is and the hand's centre, its joint limit). Until
    the gripper next touches the object only gravity and the table (passive contacts) act on it,
    so its centre of mass stays below ``H = z + K / (m g)`` (``K`` its kinetic energy, from the
    free joint's velocities) and no point of it sinks more than 1 mm into the table (the table
    top is ``z = 0``): an orientation whose lowest point lies more than ``H + 1 mm`` below the
    centre of mass cannot be reached. Over the reachable orientations :func:`_object_reach`
    bounds the highest point above the centre of mass (and by ``reach`` in any case). The
    gripper's lowest point is at most each gripper geom's bounding sphere (``geom_rbound``) below
    the geom, lowered by the fingers' whole travel along the jaw axis times the axis' vertical
    component. If the object's highest reachable point stays :data:`DROP_MARGIN` below that
    (1 cm: the welded hand trails its rising target by a few millimetres at most, so it never
    sinks more than that below where it is, ``tests/sim/`` checks the trail stays under half
    the margin; the contacts' elastic energy is far smaller), the first future gripper contact could not happen, so there is
    none: at the end of the hold neither tip touches the object and :func:`_held` reports
    "dropped" whatever happens in between, the outcome the whole trial gives.
    """
    m, d, obj = plan.model, _read(plan, state, position=False), plan.obj
    body = m.body("object").id
    a, v = m.joint("object").qposadr[0], m.joint("object").dofadr[0]
    R = d.xmat[body].reshape(3, 3)
    omega = d.qvel[v + 3:v + 6]  # body frame
    v_com = d.qvel[v:v + 3] + np.cross(R @ omega, d.xipos[body] - d.qpos[a:a + 3])
    K = 0.5 * obj.mass * float(v_com @ v_com) + 0.5 * float(omega @ obj.inertia @ omega)
    H = float(d.xipos[body][2]) + K / (obj.mass * 9.81)
    reach, up, down, slack = _object_reach(obj)
    possible = down <= H + 0.001 + slack
    top = H + min(reach, float(up[possible].max()) + slack if possible.any() else reach)
    hand = m.body("hand").id
    travel = abs(float(d.xmat[hand].reshape(3, 3)[2, 1])) * (plan.gripper.max_opening / 2 + plan.gripper.half_thickness + 0.01)
    low = min(float(d.geom_xpos[g][2] - m.geom_rbound[g]) - (travel if m.geom_bodyid[g] != hand else 0.0)
              for g in plan.gripper_geoms)
    return top + DROP_MARGIN < low


def _fast(plan: _Plan):
    """``method="fast"``: the trial stepped natively in the calling thread, stopped when its outcome is fixed.

    Steps to the end of the squeeze; a trial that ends there ("missed", "ejected", or an
    approach collision) is returned as :func:`_finish` reads it, without the lift and hold the
    reference never steps either. A gripped trial goes on in chunks of :data:`DROP_CHECK` steps,
    each started from the stored state and the data's warm start (``qacc_warmstart``, the only
    other thing a step carries over), so every state is the one :func:`_native` computes, bit for
    bit; it stops as "dropped" when :func:`_out_of_reach` shows the gripper can never touch the
    object again. Such a trial's ``slip``, ``rotation``, ``rise`` and ``seconds`` are those at the
    stop; every other trial is the reference's, field for field. ``None``: the reference decides.
    """
    import mujoco

    full, spec = _state_specs()
    m = plan.model
    data = mujoco.MjData(m)
    U = _controls(plan)
    init = np.empty(mujoco.mj_stateSize(m, full))
    mujoco.mj_getState(m, plan.data, init, full)
    step = _rollout_here()
    S, sensors = step.rollout(m, data, init, U[:plan.closed], control_spec=spec,
                              initial_warmstart=plan.data.qacc_warmstart.copy())
    warm = data.qacc_warmstart.copy()
    S, sensors = S[0], sensors[0]
    grip = _grip(plan, init, S, sensors)
    if not isinstance(grip, dict):
        return grip
    k, state = plan.closed, S[-1]
    while True:
        stop = plan.nstep if plan.nstep - k < 2 * DROP_CHECK else k + DROP_CHECK
        S, sensors = step.rollout(m, data, state, U[k:stop], control_spec=spec, initial_warmstart=warm)
        warm = data.qacc_warmstart.copy()
        if stop == plan.nstep:
            return _held(plan, _read(plan, S[0][-2]), grip, float(S[0][-1][0]))
        k, state = stop, S[0][-1]
        if sensors[0][-1, 1] == 0 and _out_of_reach(plan, state):  # the sensor: no gripper-object contact at the last step
            return _held(plan, _read(plan, state), grip, float(state[0]))




def _redo(obj, job) -> Trial:
    """A trial run again with the reference stepping (the native path left it to the reference)."""
    plan = _prepare(obj, *job)
    return plan if isinstance(plan, Trial) else _stepped(plan)


_CHUNK = 8
"""Trials per native rollout call and worker thread: 16 trials of 2,100 steps store about 9 MB of states."""


def _run_jobs(obj, jobs, workers=None, method: str = "rollout") -> list:
    """:class:`Trial` of each ``(grasp_pose, TrialSettings, noise, seed)`` job on one object, in order.

    The native path is a pipeline: while one chunk of trials steps in native threads (no GIL),
    this thread places the next chunk's trials and reads back the previous chunk's outcomes, so
    Python's share of the work runs beside MuJoCo's instead of after it (with ``workers > 1``)."""
    from concurrent.futures import ThreadPoolExecutor

    as_choice(method, "method", METHODS)
    workers = _default_workers() if workers is None else as_count(workers, "workers", minimum=1, maximum=256)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    if method == "step":
        return [t if isinstance(t, Trial) else _stepped(t) for t in (_prepare(obj, *job) for job in jobs)]
    if method == "fast":
        return _run_fast(obj, jobs, workers)
    out, buffers, pending = [None] * len(jobs), {}, []
    size = _CHUNK * workers

    def finish_oldest():
        idx, result = pending.pop(0)
        init, states, sensors = result.result() if hasattr(result, "result") else result
        for j, i in enumerate(idx):
            t = _finish(out[i], init[j], states[j], sensors[j])
            out[i] = t if t is not None else _redo(obj, out[i].job)

    with ThreadPoolExecutor(1) as native:
        def submit(idx):
            plans = [out[i] for i in idx]
            pending.append((idx, native.submit(_native, plans, workers) if workers > 1 else _native(plans, workers)))
            while len(pending) > 1:  # one chunk in flight while this thread finishes the one before
                finish_oldest()

        for i, job in enumerate(jobs):
            out[i] = plan = _prepare(obj, *job)
            if isinstance(plan, _Plan):
                key = (plan.gripper, plan.model.opt.timestep, plan.nstep)
                buffers.setdefault(key, []).append(i)
                if len(buffers[key]) == size:
                    submit(buffers.pop(key))
        for idx in list(buffers.values()):
            submit(idx)
        while pending:
            finish_oldest()
    return out


def _run_fast(obj, jobs, workers) -> list:
    """``method="fast"`` for :func:`_run_jobs`: each trial one task (:func:`_fast`) on ``workers``
    threads (MuJoCo releases the GIL while it steps), placed here while the others step."""
    from concurrent.futures import ThreadPoolExecutor

    out, running = [None] * len(jobs), []

    def collect():
        i, future = running.pop(0)
        t = future.result()
        out[i] = t if t is not None else _redo(obj, out[i].job)

    with ThreadPoolExecutor(workers) as pool:
        for i, job in enumerate(jobs):
            out[i] = plan = _prepare(obj, *job)
            if isinstance(plan, _Plan):
                running.append((i, pool.submit(_fast, plan)))
                if len(running) > 4 * workers:  # a bounded queue: placed trials hold a model and data each
                    collect()
        while running:
            collect()
    return out


