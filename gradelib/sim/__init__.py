"""Simulated grasp-and-lift trials in MuJoCo: a parallel-jaw gripper, a table and one object.

Taught in lesson ``11_simulated_grasp_trials``. Conventions as in :mod:`gradelib.geometry` and
:mod:`gradelib.planning`: metres, kilograms, seconds; an object's frame is its mesh frame; a grasp
pose is the grasp frame ``X_OG`` of :func:`gradelib.planning.grasp_frame` (origin midway between
the fingertips, ``y`` the jaw axis, ``z`` the approach direction, fingers reaching along ``+z``).
Quaternions are MuJoCo's ``(w, x, y, z)`` (scalar first), converted with ``mujoco.mju_mat2Quat``
rather than by hand (the textbook's ``(x, y, z, w)`` mix-up is lesson 10's).

The contact model, stated because the trials are only as honest as it is:

* MuJoCo collides every mesh as its **convex hull**. A non-convex object is therefore split into
  convex parts (CoACD, :func:`convex_parts`) and each part is one collision geom; with the hull
  alone, fingers touch faces that span the object's concavities ("invented contacts").
* Contacts are **soft**: a constraint with a small penetration and a spring-damper reference
  (MuJoCo's ``solref``/``solimp``). MuJoCo scales that softness by the mass the contact moves,
  so the light fingers get stiff settings of their own (0.1 mm penetration at 10 N; MuJoCo's
  defaults gave 2.2 mm at 10 N and 7 mm at 30 N, deeper than the 5 mm tip). Friction is Coulomb,
  plus torsional friction (condim 4) whose coefficient is a length,
  ``gamma = metrics.pad_gamma(mu, patch_radius) = (2/3) mu patch_radius``: the friction torque of a
  uniform circular patch of that radius per newton of normal force. The patch radius is the
  course's single pad value :data:`gradelib.metrics.PAD_PATCH_RADIUS` (4 mm), so at the lab's
  friction 0.5 the simulated fingers and the study's metrics both use
  :data:`gradelib.metrics.PAD_GAMMA` (1.33 mm), the value of lessons 06-08.
  Gripper geoms take precedence in contacts (MuJoCo otherwise uses the larger friction of the two
  geoms), so finger-object contacts have the trial's ``friction`` and object-table contacts
  ``table_friction``.
* The gripper's hand is a free body welded (a stiff equality constraint) to a mocap body that
  follows the commanded pose: a mocap body moved by hand has no velocity, so friction would not
  drag a held object along with it; the welded hand does move, with a velocity. Each
  finger is a slide joint driven by a position actuator whose force is clipped to ``grip_force``,
  so once the fingers close on the object each presses with exactly ``grip_force`` newtons. The
  fingers are coupled (an equality constraint keeps them symmetric about the hand, as in the
  usual single-motor gripper); independent fingers let a gripped object slide along a tilted
  jaw axis until a finger hits its stop.
* By default the approach is **not** simulated: the gripper appears at the grasp pose, open. A
  pose whose fingers or palm would already overlap the object or the table is reported as
  ``"collision"``. With ``run_trial(..., approach=d)`` the open hand starts at the pre-grasp pose
  ``d`` metres back along the grasp frame's ``-z`` (the lab's waypoint "away from the object in
  the inverse direction of the approach direction") and moves straight to the grasp pose at
  ``approach_speed`` (default :data:`APPROACH_SPEED`), the object free on the table. The trial
  fails as ``"approach_collision"`` when, from the start of the approach until the jaws start
  to close, the hand or a finger touches the table, the object is pushed by more than
  :data:`APPROACH_PUSH` (5 mm) or turned by more than :data:`APPROACH_TURN` (5 degrees), or the
  gripper presses on the object with more than :data:`APPROACH_FORCE` times the object's weight
  on average over 10 ms; see :func:`run_trial` for why.

Stepping. A trial's controls depend on time only (the jaws' closing ramp, the straight approach,
the lift's cosine profile), so :func:`run_trial` computes them all up front and steps the whole
trial natively with ``mujoco.rollout`` (no Python between steps; :func:`run_trials` steps many
trials on several threads, the GIL released), then reads the stored states at the moments the
checks need: after MuJoCo step ``k`` the reference reads positions, contacts and sensors computed
from the state before that step, which the read-back recomputes from the stored state ``k - 1``.
``method="step"`` keeps the reference: one ``mj_step`` per step from Python with the checks in the
loops. Both give the same :class:`Trial` bit for bit (``tests/sim/test_engine.py``, which also pins the
implementation before the native path); an approach on which the gripper touches anything (a
contact sensor counts them) is handed to the reference, whose force rule needs every step's
contact forces. The physics is the same either way, and it is most of a trial's time
(``benchmarks/results/sim.md``, per-phase table). ``method="fast"``, the study functions' default,
steps the same states in chunks (a chunk starts from the stored state and the previous step's warm
start, so the states stay the reference's bit for bit) and stops a trial once its outcome is fixed:
after the squeeze for "missed" and "ejected" (where the reference stops too), and during the lift
and hold once a dropped object is out of the gripper's reach for good (:func:`gradelib.sim.engine._out_of_reach`).
Changing the physics instead (the object meeting the table through the convex hull of its parts,
MuJoCo's sleeping islands) changes some of the study's outcome kinds (``benchmarks/results/sim.md``,
the levers table): near their margins the trials are chaotic, so only shortcuts that keep every
state exact keep every outcome.

Solver settings (:class:`Settings`). :data:`MUJOCO_DEFAULTS` are MuJoCo 4.0's own (a test
compiles both and compares them with an empty model). What each tuned value does, measured on the
0.5 kg bar held at its centre (``benchmarks/sim.py``, ablation table; slip = how far the bar moves
in the grip during the 2.2 s of lift and hold):

* With all tuned settings the threshold (:func:`friction_threshold`, bisection to 0.0005) is 0.2505,
  strictly between ``m g / 2F`` = 0.2453 at rest and ``m (g + a) / 2F`` = 0.2538 at the lift's peak
  acceleration: in that band the bar slips in the grip during the lift, and a trial tolerates
  2 cm of slip. With ``slip_limit=0.001`` the threshold is 0.2538, the lifting value (lesson 11,
  ``tests/sim/``).
* With MuJoCo's defaults the bar is held at the right friction (0.27 against 0.254 by hand) but
  **creeps** 8-12 mm in the grip, and at friction 1.5-2 it is even dropped: success is not
  monotone in friction. With all tuned settings it moves less than 0.01 mm.
* ``cone="elliptic"``: the Coulomb cone itself rather than a 4-edge pyramid; alone it cuts the
  creep to 6 mm.
* ``impratio=10``: friction constraints ten times stiffer than normal ones (MuJoCo's documentation
  recommends it with elliptic cones); alone it cuts the creep to about 1 mm at friction 0.5-1
  (5 mm at 3).
* ``noslip_iterations=10``: a post-pass that removes the residual tangential slip of soft
  contacts; alone it removes the creep at friction 1 but leaves 1.5 mm at 0.5 and more than a
  centimetre at the lowest friction that lifts. No one setting alone does what the three do.
* ``condim=4``: torsional friction about the contact normal, so a grasp resists a little twisting
  about the jaw axis, as a real soft fingertip does (``condim=3`` resists none). No effect on the
  centred bar.
* ``multiccd=True``: several contact points between two convex geoms (a flat pad on a flat face
  touches along an area). On in MuJoCo 4.0 already (it is a disable flag there; it was off by
  default in older versions), stated explicitly so the model does not depend on the version.
* ``integrator="implicitfast"``, ``timestep=0.002``: damping integrated implicitly (MuJoCo's
  recommendation for stiff servos); no difference measured on the bar at this step.

Statistics: :func:`metric_aucs` and :func:`per_object_aucs` turn the study's rows into scores and
call :func:`gradelib.stats.bootstrap_auc` (``collisions="exclude"`` leaves out the :data:`COLLISION`
trials, in which no lift was tried; ``per_object_aucs`` adds within-object permutation p-values and
paired differences against a ``reference`` metric); rank agreement with real lifts is
:func:`gradelib.stats.rank_agreement`.
"""

# The package, bottom to top (nothing imports upward): ``scene`` (settings, gripper, objects and their
# convex parts, the MJCF) <- ``engine`` (one trial stepped: its plan, MuJoCo's stepped and native paths, the
# process pool, the fast path) <- ``trial`` (run_trial, run_trials, record_trial, friction_threshold,
# contact_offsets) <- ``study`` (candidate grasps, studies, reruns, the lab's grasps, metric AUCs).

from . import scene  # noqa: F401
from . import engine  # noqa: F401
from . import trial  # noqa: F401
from . import study  # noqa: F401
from .scene import DATA, DECOMPOSE_TIMEOUT, Gripper, MUJOCO_DEFAULTS, PARTS_FILE, Settings, SimObject, TUNED, approach_frame, bar, build_scene, convex_parts, parts_cover, sim_object, write_course_parts  # noqa: F401
from .engine import APPROACH_FORCE, APPROACH_PUSH, APPROACH_SPEED, APPROACH_TURN, APPROACH_WINDOW, COLLISION, COLLISION_OPTIONS, DROP_CHECK, DROP_MARGIN, MAX_APPROACH_STEPS, METHODS, REASONS, ROTATION_LIMIT, SLIP_LIMIT, STUDY_NOISE, Trial, TrialNoise, TrialSettings, pose_collides  # noqa: F401
from .trial import MAX_BISECTIONS, Recording, contact_offsets, friction_threshold, record_trial, run_trial, run_trials  # noqa: F401
from .study import METRICS, OBJECT_BASELINE, candidate_grasps, grasp_study, lab_trials, metric_aucs, per_object_aucs, rerun  # noqa: F401

__all__ = ["Settings", "TUNED", "MUJOCO_DEFAULTS", "Gripper", "SimObject", "TrialNoise", "TrialSettings", "Trial", "convex_parts", "parts_cover", "sim_object", "bar", "approach_frame", "build_scene", "pose_collides", "run_trial", "APPROACH_SPEED", "APPROACH_PUSH", "APPROACH_TURN", "APPROACH_FORCE", "contact_offsets", "friction_threshold", "run_trials", "candidate_grasps", "grasp_study", "rerun", "lab_trials", "metric_aucs", "per_object_aucs", "METRICS", "OBJECT_BASELINE", "COLLISION", "COLLISION_OPTIONS", "Recording", "record_trial",
           "SLIP_LIMIT", "ROTATION_LIMIT", "STUDY_NOISE"]
