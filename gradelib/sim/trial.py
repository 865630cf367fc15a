"""Running trials: one trial, repeated noisy trials, the friction threshold, contact offsets, a recorded trial.

Taught in lesson ``11_simulated_grasp_trials``. Each call validates its arguments once and hands the work to
:mod:`gradelib.sim.engine`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..validation import as_count, as_float_array, as_positive
from .scene import SimObject, sim_object
from .engine import Trial, TrialNoise, TrialSettings, _prepare, _run_jobs, _stepped, _trial_settings


def run_trial(obj, grasp_pose, noise: TrialNoise | None = None, seed: int = 0, method: str = "rollout",
              trial: TrialSettings | None = None, **settings) -> Trial:
    """Grasp ``obj`` at ``grasp_pose`` (``X_OG``, object frame), lift it by ``lift`` and hold it 1 s.

    The trial's settings are one :class:`TrialSettings`: ``trial`` (default: the course's defaults) with any of its
    fields given as keyword arguments (``friction=0.4``, ``grip_force``, ``gripper``, ``settings``,
    ``table_friction``, ``lift``, ``slip_limit``, ``rotation_limit``, ``approach``, ``approach_speed``), checked
    once. ``noise`` (a :class:`TrialNoise`, default none) is drawn from ``seed``.

    The object stands on the table (its frame ``rest_z`` above it). The open gripper is placed at
    the (noisy) grasp pose, closes at ``gripper.close_speed`` until each finger presses with
    ``grip_force`` newtons, squeezes 0.2 s, lifts along world ``+z`` in 1.2 s (a cosine profile,
    peak acceleration 0.34 m/s^2 for 10 cm) and holds 1 s. ``friction`` is the finger-object
    coefficient (the fingers take precedence in MuJoCo's contact mixing). Deterministic: the same
    arguments give the same :class:`Trial` bit for bit.

    ``approach`` (m, default 0: none) simulates the approach (lesson 11, section 7): after the
    check that the open gripper at the grasp pose is clear ("collision" otherwise, as without an
    approach), the open hand is placed ``approach`` metres back along the grasp frame's ``-z``
    (overlapping the object or table there: "approach_collision"), waits 0.1 s, moves straight to
    the grasp pose at ``approach_speed`` m/s (constant speed) and waits 0.1 s before closing;
    the object is free to be pushed. The approach fails ("approach_collision") at the first step
    at which

    * a gripper geom touches the table (the table does not give way: a real arm would stop or
      break something), or
    * the object has moved more than :data:`APPROACH_PUSH` (5 mm) or turned more than
      :data:`APPROACH_TURN` (5 degrees) since the approach started: more than twice the
      position noise of the course's trials (2 mm, 3 degrees), so the jaws would close on
      another grasp than the one scored (a touch that nudges it less is tolerated and the
      trial goes on with the object where it now is), or
    * the gripper-object contacts press with more than :data:`APPROACH_FORCE` times the
      object's weight on average over :data:`APPROACH_WINDOW` steps: more than sliding or
      tipping the object takes at the lab's table friction (0.5), so the hand is jammed against
      an object the table holds in place (a finger landing on it from above pushes it into the
      table and hardly moves it). The average ignores the 2 ms force peak of a mere graze.

    ``method`` (:data:`METHODS`): ``"rollout"`` (default) computes every step's controls up front
    (they depend on time only: the closing ramp, the approach and the lift profile) and steps the
    whole trial natively with ``mujoco.rollout``, then reads the states at the moments the checks
    need; ``"step"`` is the reference that steps from Python and checks inside the loops. The two
    give the same :class:`Trial`, bit for bit (``tests/sim/``); an approach on which the
    gripper touches anything is decided by the reference. ``"fast"`` steps the same states but
    stops a trial as soon as its outcome is fixed (:data:`METHODS`): the same success and reason.
    :func:`run_trials` runs many trials on several threads.

    Examples
    --------
    >>> from gradelib.sim import approach_frame, bar
    >>> b = bar()
    >>> run_trial(b, approach_frame([0, -0.015, 0], [0, 0.015, 0]), friction=0.4).reason
    'lifted'
    """
    return _run_jobs(obj, [(grasp_pose, _trial_settings(trial, settings), noise, seed)], workers=1, method=method)[0]


def contact_offsets(obj, grasp_poses, workers=None, **kwargs) -> np.ndarray:
    """Deepest distance (m) of each trial's fingertip contacts from the object's real surface.

    One noise-free trial per pose (K, 4, 4) (keyword arguments go to :func:`run_trial`; ``workers``
    threads as in :func:`run_trials`); nan where no tip touched. With the convex parts the contacts
    sit on the surface (to the 0.1 mm of contact penetration); with the hull alone they can lie
    millimetres off it: invented contacts.
    """
    import trimesh

    poses = _check_poses(grasp_poses)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    method, noise, seed = kwargs.pop("method", "rollout"), kwargs.pop("noise", None), kwargs.pop("seed", 0)
    trial = _trial_settings(kwargs.pop("trial", None), kwargs)
    trials = _run_jobs(obj, [(X, trial, noise, seed) for X in poses], workers, method)
    return np.array([trimesh.proximity.closest_point(obj.mesh, np.array(t.points))[1].max() if t.points else np.nan
                     for t in trials])


MAX_BISECTIONS = 40
"""Most trials :func:`friction_threshold` runs after its first (``log2(hi / tol)``): ``tol`` of ``hi / 2**40``."""


def friction_threshold(obj, grasp_pose, hi: float = 3.0, tol: float = 0.0005, **kwargs):
    """Smallest finger friction coefficient that lifts ``obj``, by bisection on ``[0, hi]`` to ``tol``.

    Returns the upper end of the final bracket (within ``tol`` above the threshold), or ``None``
    when even ``hi`` fails (the grasp cannot be held by friction, or the settings let it creep).
    Assumes success is monotone in friction. The default ``tol`` is finer than the 0.0086 between the
    bar's static and lifting hand calculations, so a check can tell them apart. Keyword arguments
    go to :func:`run_trial` (``slip_limit`` sets how much slip still counts as a lift). ``tol``
    must be positive and at least ``hi / 2**MAX_BISECTIONS`` (:data:`MAX_BISECTIONS` trials), so
    the bisection always ends.
    """
    hi, tol = as_positive(hi, "hi"), as_positive(tol, "tol")
    if np.log2(hi / tol) > MAX_BISECTIONS:
        raise ValueError(f"tol must be at least hi / 2**{MAX_BISECTIONS} = {hi / 2**MAX_BISECTIONS:.3g} "
                         f"(at most {MAX_BISECTIONS} bisection trials), got {tol:g}")
    if "friction" in kwargs:
        raise TypeError("friction_threshold chooses the friction itself: do not pass friction")
    method, noise, seed = kwargs.pop("method", "rollout"), kwargs.pop("noise", None), kwargs.pop("seed", 0)
    trial = _trial_settings(kwargs.pop("trial", None), kwargs)  # checked once for every bisection trial

    def lifts(friction) -> bool:
        job = (grasp_pose, replace(trial, friction=friction), noise, seed)
        return _run_jobs(obj, [job], workers=1, method=method)[0].success

    if not lifts(hi):
        return None
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if lifts(mid) else (mid, hi)
    return hi


def _seed(*keys: int) -> int:
    """A 32-bit seed derived from ``keys`` (one object, one grasp, one repeat: independent streams)."""
    return int(np.random.SeedSequence(list(keys)).generate_state(1)[0])


def _check_poses(grasp_poses, name="grasp_poses") -> np.ndarray:
    poses = as_float_array(grasp_poses, name)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"{name} must have shape (K, 4, 4), got {poses.shape}")
    return poses


@dataclass(frozen=True)
class Recording:
    """Poses recorded during a trial by :func:`record_trial` (world frame, metres; lesson 11's playback).

    ``t`` (T,) seconds; ``object`` (T, 4, 4) the object's frame; ``left``, ``right`` (T, 4, 4) the
    fingertip geoms' frames and ``palm`` (T, 4, 4) the palm's; ``tip_size`` and ``palm_size`` (3,)
    their half sizes (a sphere tip: its radius three times); ``phases``: the time (s) at which
    each phase ("settle", "close", "squeeze", "lift", "hold") ends.
    """

    t: np.ndarray
    object: np.ndarray
    left: np.ndarray
    right: np.ndarray
    palm: np.ndarray
    tip_size: np.ndarray
    palm_size: np.ndarray
    phases: dict


def record_trial(obj, grasp_pose, every: int = 25, **kwargs):
    """:func:`run_trial` with ``method="step"``, recording the poses every ``every`` steps.

    Recording only reads MuJoCo's data after each step, so the :class:`Trial` is the one
    :func:`run_trial` returns for the same arguments, bit for bit, with either method
    (``tests/sim/``). ``kwargs`` are :func:`run_trial`'s (``approach`` refused: the playback
    starts at the grasp pose). Returns ``(trial, recording)``; ``recording`` is None when the trial
    ends before any step (a "collision": the open gripper overlaps at the grasp pose).

    >>> from gradelib.sim import approach_frame, bar
    >>> trial, rec = record_trial(bar(), approach_frame([0, -0.015, 0], [0, 0.015, 0]), every=100, friction=0.4)
    >>> trial.reason, rec.t.shape, round(float(rec.object[-1, 2, 3] - rec.object[0, 2, 3]), 3)
    ('lifted', (16,), 0.1)
    """
    every = as_count(every, "every", minimum=1, maximum=100_000)
    if kwargs.pop("method", "step") not in ("step", "rollout"):
        raise ValueError("record_trial steps the reference path: method must be 'step' or 'rollout' (same trial)")
    if kwargs.get("approach", 0.0):
        raise ValueError(f"record_trial records trials without an approach (approach=0), got approach={kwargs['approach']!r}")
    noise, seed = kwargs.pop("noise", None), kwargs.pop("seed", 0)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    plan = _prepare(obj, grasp_pose, _trial_settings(kwargs.pop("trial", None), kwargs), noise, seed)
    if isinstance(plan, Trial):
        return plan, None
    model = plan.model
    ids = {"object": model.body("object").id}
    geoms = {k: model.geom(f"{k}_tip").id for k in ("left", "right")}
    geoms["palm"] = model.geom("palm").id
    frames = {k: [] for k in ("t", "object", "left", "right", "palm")}
    count = [0]

    def pose(pos, mat):
        X = np.eye(4)
        X[:3, :3] = np.asarray(mat).reshape(3, 3)
        X[:3, 3] = pos
        return X

    def record(d):
        if count[0] % every == 0:
            frames["t"].append(float(d.time))
            frames["object"].append(pose(d.xpos[ids["object"]], d.xmat[ids["object"]]))
            for k, g in geoms.items():
                frames[k].append(pose(d.geom_xpos[g], d.geom_xmat[g]))
        count[0] += 1

    phase_end = {}
    trial = _stepped(plan, mark=lambda phase: phase_end.__setitem__(phase, float(plan.data.time)), on_step=record)
    tip = model.geom_size[geoms["left"]].copy()
    if plan.gripper.tip == "sphere":
        tip = np.full(3, tip[0])
    recording = Recording(np.array(frames["t"]), *(np.array(frames[k]) for k in ("object", "left", "right", "palm")),
                          tip, model.geom_size[geoms["palm"]].copy(), phase_end)
    return trial, recording


def run_trials(obj, grasp_poses, repeats: int = 5, noise: TrialNoise | None = None, seed: int = 0, workers=None,
               method: str = "rollout", **kwargs) -> list:
    """``repeats`` noisy trials of each grasp pose (K, 4, 4): a list of K lists of :class:`Trial`.

    Trial ``(k, r)`` uses the seed ``(seed, k, r)``, so adding grasps or repeats leaves the others
    unchanged. Keyword arguments (``trial`` and :class:`TrialSettings`'s fields) are :func:`run_trial`'s. ``workers`` (default: the CPUs this
    process may use) native threads step the trials together (``mujoco.rollout``); every trial is
    the same, bit for bit, with any number of workers and with ``method="step"``, the reference.
    ``method="fast"`` (:data:`METHODS`) gives the same success and outcome kind per trial and stops
    dropped objects early (those trials' slip, rotation, rise and seconds are at the stop).

    >>> from gradelib.sim import approach_frame, bar
    >>> b = bar()
    >>> [t.reason for t in run_trials(b, [approach_frame([0, -0.015, 0], [0, 0.015, 0])], repeats=2, friction=0.4)[0]]
    ['lifted', 'lifted']
    """
    poses = _check_poses(grasp_poses)
    repeats = as_count(repeats, "repeats", minimum=1)
    seed = as_count(seed, "seed")
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    trial = _trial_settings(kwargs.pop("trial", None), kwargs)  # one TrialSettings, checked once, for every trial
    jobs = [(X, trial, noise, _seed(seed, k, r)) for k, X in enumerate(poses) for r in range(repeats)]
    trials = _run_jobs(obj, jobs, workers, method)
    return [trials[k * repeats:(k + 1) * repeats] for k in range(len(poses))]


