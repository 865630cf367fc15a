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

Solver settings (:class:`Settings`). :data:`MUJOCO_DEFAULTS` are MuJoCo 4.0's own (a test
compiles both and compares them with an empty model). What each tuned value does, measured on the
0.5 kg bar held at its centre (``benchmarks/sim.py``, ablation table; slip = how far the bar moves
in the grip during the 2.2 s of lift and hold):

* With all tuned settings the threshold (:func:`friction_threshold`, bisection to 0.0005) is 0.2505,
  strictly between ``m g / 2F`` = 0.2453 at rest and ``m (g + a) / 2F`` = 0.2538 at the lift's peak
  acceleration: in that band the bar slips in the grip during the lift, and a trial tolerates
  2 cm of slip. With ``slip_limit=0.001`` the threshold is 0.2538, the lifting value (lesson 11,
  ``tests/test_sim.py``).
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
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .datasets import data_dir
from .metrics import PAD_PATCH_RADIUS, pad_gamma
from .validation import as_float_array

__all__ = ["Settings", "TUNED", "MUJOCO_DEFAULTS", "Gripper", "SimObject", "TrialNoise", "Trial",
           "convex_parts", "parts_cover", "sim_object", "bar", "approach_frame", "build_scene", "pose_collides",
           "run_trial", "APPROACH_SPEED", "APPROACH_PUSH", "APPROACH_TURN", "APPROACH_FORCE", "contact_offsets", "friction_threshold", "run_trials", "candidate_grasps", "grasp_study", "rerun", "lab_trials", "metric_aucs",
           "per_object_aucs", "rank_agreement", "METRICS", "OBJECT_BASELINE"]

DATA = data_dir()
"""The course data folder (:func:`gradelib.datasets.data_dir`: ``data/``, or ``$GRADELIB_DATA``)."""
PARTS_FILE = DATA / "convex_parts.npz"


# ----------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class Settings:
    """MuJoCo solver settings (see the module docstring for why each default was chosen)."""

    cone: str = "elliptic"
    impratio: float = 10.0
    condim: int = 4
    multiccd: bool = True
    integrator: str = "implicitfast"
    timestep: float = 0.002
    noslip_iterations: int = 10

    def __post_init__(self):
        if self.cone not in ("elliptic", "pyramidal"):
            raise ValueError(f"cone must be 'elliptic' or 'pyramidal', got {self.cone!r}")
        if self.condim not in (3, 4, 6):
            raise ValueError(f"condim must be 3, 4 or 6, got {self.condim!r}")
        if self.integrator not in ("Euler", "implicit", "implicitfast", "RK4"):
            raise ValueError(f"integrator must be a MuJoCo integrator name, got {self.integrator!r}")
        if not (np.isfinite(self.timestep) and 0 < self.timestep <= 0.01):
            raise ValueError(f"timestep must be in (0, 0.01] seconds, got {self.timestep!r}")
        if not (np.isfinite(self.impratio) and self.impratio > 0):
            raise ValueError(f"impratio must be a positive number, got {self.impratio!r}")
        if not isinstance(self.noslip_iterations, int) or self.noslip_iterations < 0:
            raise ValueError(f"noslip_iterations must be a non-negative integer, got {self.noslip_iterations!r}")
        if not isinstance(self.multiccd, bool):
            raise ValueError(f"multiccd must be True or False, got {self.multiccd!r}")


TUNED = Settings()
MUJOCO_DEFAULTS = Settings(cone="pyramidal", impratio=1.0, condim=3, multiccd=True, integrator="Euler",
                           timestep=0.002, noslip_iterations=0)


@dataclass(frozen=True)
class Gripper:
    """A parallel-jaw gripper.

    ``tip="sphere"``: spherical fingertips of ``tip_radius`` (the point contacts the metrics assume);
    ``tip="pad"``: flat square pads ``pad_size`` wide (the jaw axis is their normal).
    ``max_opening``: distance between the fingertip surfaces when open (metres).
    ``patch_radius``: contact patch radius (m) that sets torsional friction, default the course's
    :data:`gradelib.metrics.PAD_PATCH_RADIUS`; :meth:`gamma` gives the torsional length for a
    friction coefficient (see the module docstring).
    """

    tip: str = "sphere"
    tip_radius: float = 0.005
    pad_size: float = 0.02
    max_opening: float = 0.085
    finger_length: float = 0.05
    finger_mass: float = 0.05
    patch_radius: float = PAD_PATCH_RADIUS
    close_speed: float = 0.1  # m/s of each finger's commanded position while closing

    def __post_init__(self):
        if self.tip not in ("sphere", "pad"):
            raise ValueError(f"tip must be 'sphere' or 'pad', got {self.tip!r}")
        for name in ("tip_radius", "pad_size", "max_opening", "finger_length", "finger_mass", "close_speed", "patch_radius"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")

    def gamma(self, friction: float) -> float:
        """Torsional friction length (m) of a fingertip contact: ``metrics.pad_gamma(friction, patch_radius)``."""
        return pad_gamma(friction, self.patch_radius)

    @property
    def half_thickness(self) -> float:
        """Distance from a finger's joint origin to its contact surface along the jaw axis."""
        return self.tip_radius if self.tip == "sphere" else 0.002


# ----------------------------------------------------------------------------- objects
@dataclass(frozen=True, eq=False)
class SimObject:
    """An object for simulation: collision parts, mass properties, resting height.

    ``parts``: list of ``(V (n, 3), F (m, 3))`` convex pieces in the object frame; ``mass`` kg;
    ``com`` (3,) and ``inertia`` (3, 3) about the centre of mass, object frame; ``rest_z`` the
    height of the object frame above the table when it stands on its lowest point (unrotated).
    """

    name: str
    mesh: object
    parts: tuple
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    rest_z: float
    key: str = ""


def _mesh_digest(mesh) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.round(mesh.vertices, 9), dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def _check_mesh(mesh, name="mesh", closed: bool = True):
    import trimesh

    if not isinstance(mesh, trimesh.Trimesh):
        raise ValueError(f"{name} must be a trimesh.Trimesh, got {type(mesh).__name__}")
    if len(mesh.faces) < 4 or not np.all(np.isfinite(mesh.vertices)):
        raise ValueError(f"{name} must have at least 4 faces and finite vertices")
    if not closed:
        return
    if not mesh.is_watertight:
        raise ValueError(f"{name} must be watertight (a closed surface) to have a volume and a mass; "
                         "for a scanned mesh with holes give its mass (its inertia then comes from the convex hull)")
    if mesh.volume <= 1e-12:
        raise ValueError(f"{name} must enclose a positive volume (check the face orientation), got {mesh.volume:g} m^3")


def convex_parts(mesh, threshold: float = 0.05, seed: int = 0, cache_dir=None):
    """Convex decomposition of a watertight mesh: a list of ``(V, F)`` parts (CoACD).

    A closed mesh whose volume is within 0.1% of its hull's is returned as its hull. Otherwise
    CoACD (Wei et al. 2022) splits it with concavity ``threshold`` (smaller: more, tighter parts)
    and a fixed ``seed``. The parts are cached in ``cache_dir`` (default ``$GRADELIB_CACHE`` or
    ``~/.cache/gradelib``) under the mesh's digest, so a user mesh is decomposed once; the course
    objects' parts are committed in ``data/convex_parts.npz`` (see :func:`sim_object`).
    """
    _check_mesh(mesh, closed=False)  # CoACD's preprocessing repairs meshes with holes
    if _is_convex(mesh):
        return [_hull(mesh)]
    committed = _committed_parts(mesh) if (threshold, seed) == (0.05, 0) else None
    if committed is not None:
        return committed
    key = f"{_mesh_digest(mesh)}-{threshold:g}-{seed}"
    cache = Path(cache_dir or os.environ.get("GRADELIB_CACHE", Path.home() / ".cache" / "gradelib")) / "convex_parts"
    path = cache / f"{key}.npz"
    if path.is_file():
        with np.load(path) as z:
            return _unpack(z, "")
    parts = _decompose(mesh, threshold, seed)
    cache.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=cache)
    with os.fdopen(fd, "wb") as fh:
        np.savez_compressed(fh, **_pack(parts, ""))
    os.replace(tmp, path)  # atomic: a half-written cache file is never read
    return parts


def _hull(mesh):
    hull = mesh.convex_hull
    return np.asarray(hull.vertices, float), np.asarray(hull.faces, np.int64)


def _is_convex(mesh) -> bool:
    return bool(mesh.is_watertight and mesh.volume >= 0.999 * mesh.convex_hull.volume)


def _decompose(mesh, threshold, seed):
    if _is_convex(mesh):
        return [_hull(mesh)]
    import coacd

    coacd.set_log_level("error")
    raw = coacd.run_coacd(coacd.Mesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)),
                          threshold=threshold, seed=seed)
    return [(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in raw]


def _pack(parts, prefix):
    out = {}
    for i, (v, f) in enumerate(parts):
        out[f"{prefix}v{i}"], out[f"{prefix}f{i}"] = v, f
    return out


def _unpack(z, prefix):
    n = sum(1 for k in z.files if k.startswith(prefix + "v") and k[len(prefix) + 1:].isdigit())
    return [(np.asarray(z[f"{prefix}v{i}"], float), np.asarray(z[f"{prefix}f{i}"], np.int64)) for i in range(n)]


def parts_cover(mesh, parts, samples: int = 20000, seed: int = 0) -> dict:
    """How well convex parts cover a mesh's volume, by sampling points inside the mesh.

    Returns ``{"covered": fraction of interior points inside some part, "volume_ratio": total part
    volume / mesh volume}`` (1 and 1 for an exact decomposition; hulls overlap a little).
    """
    import trimesh

    rng = np.random.default_rng(seed)
    lo, hi = mesh.bounds
    P = lo + (hi - lo) * rng.random((samples, 3))
    P = P[mesh.contains(P)]
    inside = np.zeros(len(P), bool)
    volume = 0.0
    for v, f in parts:
        hull = trimesh.Trimesh(v, f).convex_hull
        volume += hull.volume
        n = hull.face_normals
        offset = np.sum(n * hull.vertices[hull.faces[:, 0]], axis=1)
        inside |= np.all(P @ n.T - offset <= 1e-9, axis=1)
    return {"covered": float(inside.mean()), "volume_ratio": float(volume / mesh.volume)}


def _committed_parts(mesh):
    """The parts committed in ``data/convex_parts.npz`` for this exact mesh (by digest), or None."""
    if not PARTS_FILE.is_file():
        return None
    digest = _mesh_digest(mesh)
    with np.load(PARTS_FILE) as z:
        for key in z.files:
            if key.endswith("/digest") and str(z[key]) == digest:
                return _unpack(z, key[: -len("digest")])
    return None


def _course_parts(name, mesh):
    """Committed CoACD parts of a course object, checked against the mesh they were made from."""
    parts = _committed_parts(mesh)
    return parts if parts is not None else convex_parts(mesh)


def _committed_meshes() -> dict:
    """The meshes whose parts ``data/convex_parts.npz`` holds: the course objects and the lab's scans."""
    from .datasets import LAB_OBJECTS
    from .planning import course_objects, lab_mesh

    meshes = dict(course_objects())
    meshes.update({f"lab_{name}": lab_mesh(name) for name in LAB_OBJECTS})
    return meshes


def write_course_parts(path=PARTS_FILE):
    """Regenerate ``data/convex_parts.npz`` (``python -m gradelib.sim``): the course objects' parts
    and the lab meshes' (``lab_pawn``, ``lab_nozzle``), CoACD with ``threshold=0.05, seed=0``."""
    out = {}
    for name, mesh in _committed_meshes().items():
        out[f"{name}/digest"] = np.array(_mesh_digest(mesh))
        out.update(_pack(_decompose(mesh, 0.05, 0), f"{name}/"))
    np.savez_compressed(path, **out)
    return path


def sim_object(obj, mass=None, decompose: bool = True, name=None) -> SimObject:
    """A :class:`SimObject` from a course-object name or a watertight trimesh mesh.

    Parameters
    ----------
    obj : str or trimesh.Trimesh
        A name from :func:`gradelib.planning.course_objects` (its committed convex parts are used)
        or a user mesh (decomposed with :func:`convex_parts`, cached).
    mass : float, optional
        kg; default the volume at 1000 kg/m^3 (water; the course objects' density). The inertia is
        the mesh's, scaled to this mass (uniform density). A mesh with holes (a scan) needs
        ``mass``; its centre of mass and inertia then come from its convex hull, an approximation.
    decompose : bool
        False collides the object as one convex hull, which is what MuJoCo does with a raw mesh.
    """
    from .planning import course_objects

    if mass is not None and not (np.isfinite(float(mass)) and float(mass) > 0):
        raise ValueError(f"mass must be a positive finite number of kg, got {mass!r}")
    if isinstance(obj, str):
        objects = course_objects()
        if obj not in objects:
            raise ValueError(f"obj must be a course object name {sorted(objects)} or a mesh, got {obj!r}")
        name, mesh = name or obj, objects[obj]
        _check_mesh(mesh, "obj")
        parts = _course_parts(obj, mesh) if decompose else None
    else:
        mesh = obj
        _check_mesh(mesh, "obj", closed=mass is None)
        name = name or "object"
        parts = convex_parts(mesh) if decompose else None
    if parts is None:
        parts = [_hull(mesh)]
    solid = mesh if mesh.is_watertight and mesh.volume > 1e-12 else mesh.convex_hull  # holes: the hull's inertia
    m = float(solid.volume * 1000.0) if mass is None else float(mass)
    props = solid.mass_properties
    inertia = np.asarray(props["inertia"], float) * (m / props["mass"])
    h = hashlib.sha256()
    for v, f in parts:
        h.update(np.ascontiguousarray(v, np.float64).tobytes()), h.update(np.ascontiguousarray(f, np.int64).tobytes())
    key = f"{name}-{_mesh_digest(mesh)}-{h.hexdigest()[:16]}-{m:.9g}"
    return SimObject(name, mesh, tuple(parts), m, np.asarray(props["center_mass"], float), inertia,
                     float(-mesh.bounds[0][2]), key)


def bar(mass: float = 0.5, size=(0.2, 0.03, 0.03)) -> SimObject:
    """A rectangular bar along x (default 0.5 kg, 20 x 3 x 3 cm), for the hand-calculation checks."""
    import trimesh

    mesh = trimesh.creation.box(size)
    return sim_object(mesh, mass=mass, name="bar")


# ----------------------------------------------------------------------------- poses
def approach_frame(c1, c2, approach=(0.0, 0.0, -1.0)) -> np.ndarray:
    """Grasp frame ``X_OG`` with jaw axis ``c1 -> c2`` and approach as close as possible to ``approach``.

    :func:`gradelib.planning.grasp_frame` approaches toward the centre of mass; a gripper on a
    table usually comes from above, which is the default here (``approach`` is in the object frame).
    It is that frame with a centre of mass one unit along ``approach`` from the midpoint.
    """
    from .planning import grasp_frame

    c1, c2 = as_float_array(c1, "c1"), as_float_array(c2, "c2")
    if c1.shape != (3,) or c2.shape != (3,):
        raise ValueError(f"c1 and c2 must be 3-vectors, got shapes {c1.shape} and {c2.shape}")
    z = as_float_array(approach, "approach").reshape(3)
    y = c2 - c1
    if np.linalg.norm(y) > 1e-12 and np.linalg.norm(np.cross(y / np.linalg.norm(y), z)) < 1e-9 * np.linalg.norm(z):
        raise ValueError("approach must not be parallel to the jaw axis c1 -> c2")
    return grasp_frame(c1, c2, 0.5 * (c1 + c2) + z / np.linalg.norm(z))


def _check_pose(X, name="grasp_pose"):
    X = as_float_array(X, name)
    if X.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 homogeneous transform, got shape {X.shape}")
    R = X[:3, :3]
    if not np.allclose(X[3], [0, 0, 0, 1], atol=1e-9) or not np.allclose(R.T @ R, np.eye(3), atol=1e-6) \
            or np.linalg.det(R) < 0:
        raise ValueError(f"{name} must be a rigid transform (orthonormal rotation with det +1, last row 0 0 0 1)")
    return X


# ----------------------------------------------------------------------------- scene
def _fmt(a):
    return " ".join(f"{x:.9g}" for x in np.ravel(a))


def _scene_xml(obj: SimObject, gripper: Gripper, settings: Settings, table_friction: float) -> str:
    flags = f'multiccd="{"enable" if settings.multiccd else "disable"}"'
    assets, geoms = [], []
    for i, (v, f) in enumerate(obj.parts):
        assets.append(f'<mesh name="part{i}" vertex="{_fmt(v)}" face="{_fmt(f)}"/>')
        geoms.append(f'<geom name="obj{i}" type="mesh" mesh="part{i}" friction="{table_friction} 0.001 0" '
                     f'rgba="0.8 0.6 0.3 1" group="1" mass="0"/>')
    I = obj.inertia
    fullinertia = _fmt([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    h, L = gripper.half_thickness, gripper.finger_length
    if gripper.tip == "sphere":
        tip = f'type="sphere" size="{gripper.tip_radius}"'
    else:
        s = gripper.pad_size / 2
        tip = f'type="box" size="{s} {h} {s}"'
    reach = gripper.max_opening / 2 + h + 0.01
    fingers = []
    for side, sign in (("left", -1), ("right", 1)):
        fingers.append(f"""
      <body name="{side}" pos="0 0 0" gravcomp="1">
        <joint name="{side}" type="slide" axis="0 1 0" range="{-reach if sign < 0 else 0} {0 if sign < 0 else reach}"
               damping="2" armature="0.01"/>
        <geom name="{side}_tip" class="finger" {tip} mass="{gripper.finger_mass / 2}" rgba="0.2 0.3 0.8 1"/>
        <geom name="{side}_link" class="finger" type="capsule" fromto="0 {sign * (h + 0.004)} {-0.012} 0 {sign * (h + 0.004)} {-L}"
              size="0.004" mass="{gripper.finger_mass / 2}" rgba="0.3 0.3 0.3 1"/>
      </body>""")
    span = gripper.max_opening / 2 + 2 * h + 0.01
    return f"""
<mujoco model="grasp_trial">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{settings.timestep}" integrator="{settings.integrator}" cone="{settings.cone}"
          impratio="{settings.impratio}" noslip_iterations="{settings.noslip_iterations}" gravity="0 0 -9.81">
    <flag {flags}/>
  </option>
  <default>
    <!-- Every gripper geom: priority 1 so its friction, condim and stiffness decide its contacts
         (MuJoCo otherwise takes the larger friction of the two geoms); solref 0.004 s (twice the
         step, the stiffest stable value) and solimp 0.95-0.99 keep a light finger's contact
         stiff: 0.1 mm penetration at 10 N instead of 2.2 mm with the defaults. -->
    <default class="finger">
      <geom priority="1" condim="{settings.condim}" friction="0.5 0.001 0" solref="0.004 1" solimp="0.95 0.99 0.001"/>
    </default>
  </default>
  <asset>{''.join(assets)}</asset>
  <worldbody>
    <geom name="table" type="box" size="0.5 0.5 0.02" pos="0 0 -0.02" friction="{table_friction} 0.001 0" rgba="0.7 0.7 0.7 1"/>
    <body name="object" pos="0 0 {obj.rest_z}">
      <freejoint name="object"/>
      <inertial pos="{_fmt(obj.com)}" mass="{obj.mass}" fullinertia="{fullinertia}"/>
      {''.join(geoms)}
    </body>
    <body name="target" mocap="true" pos="0 0 0.5"/>
    <body name="hand" pos="0 0 0.5" gravcomp="1">
      <freejoint name="hand"/>
      <geom name="palm" class="finger" type="box" size="0.01 {span} 0.006" pos="0 0 {-L - 0.006}" mass="0.3" rgba="0.3 0.3 0.3 1"/>
      {''.join(fingers)}
    </body>
  </worldbody>
  <equality>
    <weld name="drive" body1="target" body2="hand" solref="0.01 1"/>
    <joint name="coupling" joint1="right" joint2="left" polycoef="0 -1 0 0 0"/>
  </equality>
  <actuator>
    <position name="left" joint="left" kp="3000" kv="25" forcelimited="true" forcerange="-10 10" ctrlrange="{-reach} {reach}"/>
    <position name="right" joint="right" kp="3000" kv="25" forcelimited="true" forcerange="-10 10" ctrlrange="{-reach} {reach}"/>
  </actuator>
</mujoco>"""


_MODELS: dict = {}


def _model(obj: SimObject, gripper: Gripper, settings: Settings, table_friction: float):
    """Compiled model, cached by the object's content key (not its identity) and the other arguments."""
    import mujoco

    key = (obj.key, gripper, settings, table_friction)
    if key not in _MODELS:
        if len(_MODELS) >= 32:
            _MODELS.pop(next(iter(_MODELS)))
        _MODELS[key] = mujoco.MjModel.from_xml_string(_scene_xml(obj, gripper, settings, table_friction))
    return _MODELS[key]


def build_scene(obj, gripper: Gripper = Gripper(), settings: Settings = TUNED, table_friction: float = 0.5):
    """A compiled ``mujoco.MjModel`` of table, object and gripper (a fresh copy of a cached model).

    Each trial works on its own copy, so the per-trial values it sets (friction, force limits)
    never change a model the caller holds."""
    import copy

    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    return copy.copy(_model(obj, gripper, settings, float(table_friction)))


# ----------------------------------------------------------------------------- trials
@dataclass(frozen=True)
class TrialNoise:
    """Noise of one trial: grasp-pose position (m, per axis) and rotation (rad, about a random
    axis) errors of the gripper, and friction multiplied by ``exp(N(0, friction^2))``."""

    position: float = 0.0
    rotation: float = 0.0
    friction: float = 0.0

    def __post_init__(self):
        for name in ("position", "rotation", "friction"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"noise.{name} must be a non-negative finite number, got {value!r}")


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


def _pose_of(d, body):
    X = np.eye(4)
    X[:3, :3] = d.xmat[body].reshape(3, 3)
    X[:3, 3] = d.xpos[body]
    return X


def _check_trial_args(friction, grip_force, lift, noise):
    for name, value, lo in (("friction", friction, 0.0), ("grip_force", grip_force, 1e-9), ("lift", lift, 1e-9)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not (np.isfinite(value) and value >= lo):
            raise ValueError(f"{name} must be a {'positive' if lo else 'non-negative'} finite number, got {value!r}")
    if noise is not None and not isinstance(noise, TrialNoise):
        raise ValueError(f"noise must be a TrialNoise (position m, rotation rad, friction) or None, got {noise!r}")


def _check_approach(approach, approach_speed, timestep):
    """Checked approach distance (m, 0 = none) and speed (m/s); the step count must stay bounded."""
    for name, value, lo in (("approach", approach, 0.0), ("approach_speed", approach_speed, None)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not np.isfinite(value) \
                or (value < 0 if lo is not None else value <= 0):
            kind = "non-negative" if lo is not None else "positive"
            raise ValueError(f"{name} must be a {kind} finite number ({'m' if lo is not None else 'm/s'}), got {value!r}")
    steps = int(np.ceil(float(approach) / float(approach_speed) / timestep)) if approach > 0 else 0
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


def _placed(obj, X_OG, gripper, settings, table_friction, mu=0.5, grip_force=10.0):
    """Model and data with the object on the table and the open gripper at ``X_OG`` (forward run)."""
    import mujoco

    model = build_scene(obj, gripper, settings, table_friction)
    for name in ("left_tip", "right_tip", "left_link", "right_link", "palm"):  # per-trial values in the cached model
        model.geom_friction[model.geom(name).id] = [mu, gripper.gamma(mu), 0.0]
    for act in ("left", "right"):
        model.actuator_forcerange[model.actuator(act).id] = [-grip_force, grip_force]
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


def _gripper_overlaps(model, d) -> bool:
    """Does the gripper penetrate the object or the table?"""
    gripper = {model.body(n).id for n in ("hand", "left", "right")}
    others = {model.body("object").id, model.body("world").id}
    for c in d.contact[:d.ncon]:
        bodies = {model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]}
        if c.dist < 0 and bodies & gripper and bodies & others:
            return True
    return False


def _tip_contacts(model, d):
    """Fingertip-object contacts: ({"left_tip": count, "right_tip": count}, [world points]).

    Only the tips count: a finger link or the palm touching the object is not the grasp the
    metrics describe."""
    obj = model.body("object").id
    tips = {model.geom("left_tip").id: "left_tip", model.geom("right_tip").id: "right_tip"}
    per_tip = {"left_tip": 0, "right_tip": 0}
    points, depth = [], 0.0
    for c in d.contact[:d.ncon]:
        for tip, other in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
            if tip in tips and model.geom_bodyid[other] == obj:
                per_tip[tips[tip]] += 1
                points.append(c.pos.copy())
                depth = max(depth, -float(c.dist))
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
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    return _gripper_overlaps(*_placed(obj, _check_pose(grasp_pose), gripper, settings, float(table_friction)))


def run_trial(obj, grasp_pose, friction: float = 0.5, grip_force: float = 10.0, noise: TrialNoise | None = None,
              seed: int = 0, gripper: Gripper = Gripper(), settings: Settings = TUNED, table_friction: float = 0.5,
              lift: float = 0.10, slip_limit: float = 0.02, rotation_limit: float = np.radians(15.0),
              approach: float = 0.0, approach_speed: float = APPROACH_SPEED) -> Trial:
    """Grasp ``obj`` at ``grasp_pose`` (``X_OG``, object frame), lift it by ``lift`` and hold it 1 s.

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

    Examples
    --------
    >>> b = bar()
    >>> run_trial(b, approach_frame([0, -0.015, 0], [0, 0.015, 0]), friction=0.4).reason
    'lifted'
    """
    import mujoco

    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    _check_trial_args(friction, grip_force, lift, noise)
    approach, approach_speed, approach_steps = _check_approach(approach, approach_speed, settings.timestep)
    X_OG, mu = _perturbed(_check_pose(grasp_pose), friction, noise or TrialNoise(), seed)
    model, d = _placed(obj, X_OG, gripper, settings, float(table_friction), mu, grip_force)
    if _gripper_overlaps(model, d):
        return Trial(False, "collision", 0.0, 0.0, 0.0, 0, mu)

    dt = model.opt.timestep
    steps = {k: int(round(v / dt)) for k, v in _PHASES.items()}
    open_q = gripper.max_opening / 2 + gripper.half_thickness
    overshoot = 0.03 + 2 * gripper.half_thickness  # commanded past the centre: the servo saturates at grip_force
    steps["close"] = int(round((open_q / gripper.close_speed + 0.05) / dt))
    push = turn = approach_force = 0.0
    if approach_steps:
        model, d = _placed(obj, _pregrasp(X_OG, approach), gripper, settings, float(table_friction), mu, grip_force)
        if _gripper_overlaps(model, d):
            return Trial(False, "approach_collision", 0.0, 0.0, 0.0, 0, mu, seconds=float(d.time))
        clear, push, turn, approach_force = _approach(model, d, X_OG, obj, approach, approach_speed, approach_steps, steps["settle"])
        if not clear:
            return Trial(False, "approach_collision", 0.0, 0.0, 0.0, 0, mu, seconds=float(d.time), push=push, turn=turn,
                         approach_force=approach_force)
    else:
        for _ in range(steps["settle"]):
            mujoco.mj_step(model, d)
    touched = {"left_tip": False, "right_tip": False}
    for i in range(steps["close"] + steps["squeeze"]):
        q = max(open_q - gripper.close_speed * (i + 1) * dt, -overshoot)
        d.ctrl[:] = [-q, q]
        mujoco.mj_step(model, d)
        if i % 5 == 0:
            for tip, n in _tip_contacts(model, d)[0].items():
                touched[tip] |= n > 0

    obj_body, hand = model.body("object").id, model.body("hand").id
    per_tip, points, depth = _tip_contacts(model, d)
    X_WO0 = _pose_of(d, obj_body)
    local = tuple(tuple(float(v) for v in X_WO0[:3, :3].T @ (p - X_WO0[:3, 3])) for p in points)
    if min(per_tip.values()) == 0:
        reason = "ejected" if all(touched.values()) else "missed"
        return Trial(False, reason, 0.0, 0.0, 0.0, len(points), mu, local, float(d.time), depth, push, turn, approach_force)
    X_GO0 = np.linalg.inv(_pose_of(d, hand)) @ X_WO0
    z0 = float(d.xpos[obj_body][2])
    mocap = model.body_mocapid[model.body("target").id]
    start = d.mocap_pos[mocap].copy()
    for i in range(steps["lift"] + steps["hold"]):
        s = min(1.0, (i + 1) / steps["lift"])
        d.mocap_pos[mocap] = start + [0.0, 0.0, lift * 0.5 * (1 - np.cos(np.pi * s))]
        mujoco.mj_step(model, d)

    X_GO1 = np.linalg.inv(_pose_of(d, hand)) @ _pose_of(d, obj_body)
    slip = float(np.linalg.norm(X_GO1[:3, 3] - X_GO0[:3, 3]))
    rotation = float(np.arccos(np.clip((np.trace(X_GO0[:3, :3].T @ X_GO1[:3, :3]) - 1) / 2, -1, 1)))
    rise = float(d.xpos[obj_body][2]) - z0
    per_tip, end_points, _ = _tip_contacts(model, d)
    if min(per_tip.values()) == 0 or rise < lift / 2:
        reason = "dropped"
    elif rotation > rotation_limit:
        reason = "rotated"
    elif slip > slip_limit or rise < lift - slip_limit:
        reason = "slipped"
    else:
        reason = "lifted"
    return Trial(reason == "lifted", reason, slip, rotation, rise, len(end_points), mu, local, float(d.time), depth,
                 push, turn, approach_force)


def contact_offsets(obj, grasp_poses, **kwargs) -> np.ndarray:
    """Deepest distance (m) of each trial's fingertip contacts from the object's real surface.

    One noise-free trial per pose (keyword arguments go to :func:`run_trial`); nan where no tip
    touched. With the convex parts the contacts sit on the surface (to the 0.1 mm of contact
    penetration); with the hull alone they can lie millimetres off it: invented contacts.
    """
    import trimesh

    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    out = []
    for X in grasp_poses:
        t = run_trial(obj, X, **kwargs)
        out.append(trimesh.proximity.closest_point(obj.mesh, np.array(t.points))[1].max() if t.points else np.nan)
    return np.array(out)


def friction_threshold(obj, grasp_pose, hi: float = 3.0, tol: float = 0.0005, **kwargs):
    """Smallest finger friction coefficient that lifts ``obj``, by bisection on ``[0, hi]`` to ``tol``.

    Returns the upper end of the final bracket (within ``tol`` above the threshold), or ``None``
    when even ``hi`` fails (the grasp cannot be held by friction, or the settings let it creep).
    Assumes success is monotone in friction. The default ``tol`` is finer than the 0.0086 between the
    bar's static and lifting hand calculations, so a check can tell them apart. Keyword arguments
    go to :func:`run_trial` (``slip_limit`` sets how much slip still counts as a lift).
    """
    for name, value in (("hi", hi), ("tol", tol)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    if not _lifts(obj, grasp_pose, hi, kwargs):
        return None
    lo = 0.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _lifts(obj, grasp_pose, mid, kwargs) else (mid, hi)
    return hi


def _lifts(obj, grasp_pose, friction, kwargs) -> bool:
    return run_trial(obj, grasp_pose, friction=friction, **kwargs).success


def _seed(*keys: int) -> int:
    """A 32-bit seed derived from ``keys`` (one object, one grasp, one repeat: independent streams)."""
    return int(np.random.SeedSequence(list(keys)).generate_state(1)[0])


def run_trials(obj, grasp_poses, repeats: int = 5, noise: TrialNoise | None = None, seed: int = 0, **kwargs) -> list:
    """``repeats`` noisy trials of each grasp pose (K, 4, 4): a list of K lists of :class:`Trial`.

    Trial ``(k, r)`` uses the seed ``(seed, k, r)``, so adding grasps or repeats leaves the others
    unchanged. Keyword arguments go to :func:`run_trial`.
    """
    poses = as_float_array(grasp_poses, "grasp_poses")
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"grasp_poses must have shape (K, 4, 4), got {poses.shape}")
    if int(repeats) != repeats or repeats < 1:
        raise ValueError(f"repeats must be a positive integer, got {repeats!r}")
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    out = []
    for k, X in enumerate(poses):
        row = []
        for r in range(int(repeats)):
            row.append(run_trial(obj, X, noise=noise, seed=_seed(seed, k, r), **kwargs))
        out.append(row)
    return out


# ----------------------------------------------------------------------------- studies
METRICS = ("force_closure", "ferrari_canny_L1", "robust_force_closure", "gravity_resistance_N", "lever_arm_m")
LOWER_IS_BETTER = ("gravity_resistance_N", "lever_arm_m")


def candidate_grasps(obj, count: int = 20, seed: int = 0, width=(0.005, 0.075), approach=(0.0, 0.0, -1.0),
                     gripper: Gripper = Gripper(), settings: Settings = TUNED) -> dict:
    """Up to ``count`` collision-free top-down parallel-jaw candidates on a standing object.

    Candidates come from :func:`gradelib.planning.sample_mesh_grasps` (contacts at least 1 cm above
    the table); each gets the :func:`approach_frame` from ``approach``, and poses whose open
    gripper would overlap the object or table are dropped (a planner would not try them).
    Returns ``{"contacts" (K, 2, 3), "normals" (K, 2, 3) outward, "poses" (K, 4, 4), "sampled": n}``.
    """
    from .planning import sample_mesh_grasps

    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    mesh = obj.mesh
    C, N = sample_mesh_grasps(mesh, count=20 * int(count), width=width, table_z=float(mesh.bounds[0][2]),
                              clearance=0.01, seed=seed)
    keep_c, keep_n, poses = [], [], []
    for c, n in zip(C, N):
        y = (c[1] - c[0]) / np.linalg.norm(c[1] - c[0])
        if abs(y @ np.asarray(approach, float)) > 0.95:  # jaw axis along the approach: not a top-down grasp
            continue
        X = approach_frame(c[0], c[1], approach)
        if pose_collides(obj, X, gripper, settings):
            continue
        keep_c.append(c), keep_n.append(n), poses.append(X)
        if len(poses) == count:
            break
    return {"contacts": np.array(keep_c).reshape(-1, 2, 3), "normals": np.array(keep_n).reshape(-1, 2, 3),
            "poses": np.array(poses).reshape(-1, 4, 4), "sampled": len(C)}


def grasp_study(objects, count: int = 20, repeats: int = 5, noise: TrialNoise = TrialNoise(0.002, np.radians(3), 0.2),
                friction: float = 0.5, grip_force: float = 10.0, mass: float = 0.25, seed: int = 0,
                gripper: Gripper = Gripper(), settings: Settings = TUNED, decompose: bool = True,
                metrics: bool = True, samples: int = 500) -> list:
    """Candidates on each object, noisy repeated trials, and every course metric per grasp.

    Each object gets its own seed, derived from ``seed`` and its position in ``objects``, for its
    candidates, its trials and its Monte Carlo metric. Returns one dict per grasp: ``object``,
    ``grasp``, ``seed`` (the object's), ``contacts``, ``normals`` (outward), ``pose``,
    ``successes`` (of ``repeats``), ``outcomes`` (bool list), ``reasons``, and (with ``metrics``)
    the values of :func:`gradelib.metrics.two_finger_metrics` with the trials' friction, the
    fingers' torsional friction length (:meth:`Gripper.gamma`, the same value MuJoCo's contacts
    use; :data:`gradelib.metrics.PAD_GAMMA` at friction 0.5 with the default patch), the mass and the noise sizes (robust force closure moves
    each contact by ``noise.position`` on the mesh and draws friction per contact; the trials move
    the whole gripper and also turn it). Taught in lesson 11.
    """
    from .metrics import two_finger_metrics

    gamma = gripper.gamma(friction)  # the fingers' own torsional length: metrics.PAD_GAMMA at friction 0.5
    rows = []
    for i, name in enumerate(objects):
        s = _seed(seed, i)
        obj = sim_object(name, mass=mass, decompose=decompose)
        cand = candidate_grasps(obj, count, seed=s % 2**31, gripper=gripper, settings=settings)
        trials = run_trials(obj, cand["poses"], repeats=repeats, noise=noise, seed=s, friction=friction,
                            grip_force=grip_force, gripper=gripper, settings=settings)
        for k, row in enumerate(trials):
            r = {"object": obj.name, "grasp": k, "seed": s, "contacts": cand["contacts"][k], "normals": cand["normals"][k],
                 "pose": cand["poses"][k], "successes": sum(t.success for t in row),
                 "outcomes": [t.success for t in row], "reasons": [t.reason for t in row]}
            if metrics:
                r.update(two_finger_metrics(cand["contacts"][k], cand["normals"][k], friction, gamma, obj.mass, obj.com,
                                            mesh=obj.mesh, sigma_position=noise.position, sigma_mu=noise.friction,
                                            samples=samples, seed=_seed(s, k)))
            rows.append(r)
    return rows


def rerun(rows, repeats: int = 5, noise: TrialNoise = TrialNoise(0.002, np.radians(3), 0.2), friction: float = 0.5,
          grip_force: float = 10.0, mass: float = 0.25, decompose: bool = True,
          gripper: Gripper = Gripper(), settings: Settings = TUNED, approach: float = 0.0,
          approach_speed: float = APPROACH_SPEED, reasons: bool = False):
    """Success counts (K,) of the poses of :func:`grasp_study` rows under another model variant.

    The same grasps, seeds (stored in the rows) and noise as the study, but another gripper
    (pads), collision model (``decompose=False``: the convex hull), solver settings or an
    approach (``approach`` m at ``approach_speed`` m/s, :func:`run_trial`): the reality-gap
    experiments of lesson 11. ``reasons=True`` returns ``(counts, reasons)``, ``reasons`` a list
    of K lists of the trials' :attr:`Trial.reason`, in the order of the rows' own ``reasons``.
    """
    out = np.zeros(len(rows), int)
    why = [None] * len(rows)
    for name in dict.fromkeys(r["object"] for r in rows):
        obj = sim_object(name, mass=mass, decompose=decompose)
        idx = [i for i, r in enumerate(rows) if r["object"] == name]
        for i in idx:  # run_trials seeds trial (k, r) from (seed, k, r): keep each grasp's own k
            trials = [run_trial(obj, rows[i]["pose"], friction=friction, grip_force=grip_force, noise=noise,
                                seed=_seed(rows[i]["seed"], rows[i]["grasp"], r), gripper=gripper, settings=settings,
                                approach=approach, approach_speed=approach_speed)
                      for r in range(int(repeats))]
            out[i] = sum(t.success for t in trials)
            why[i] = [t.reason for t in trials]
    return (out, why) if reasons else out


def _recorded_trials(path) -> dict:
    """``tip_poses`` (K, 4, 4) and ``results`` (K, R) of a recorded-trials ``.npz``; errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"recorded trials not found: {path}")
    try:
        with np.load(path) as z:
            data = {k: np.array(z[k]) for k in ("tip_poses", "results") if k in z.files}
    except Exception as exc:
        raise ValueError(f"{path} is not a readable .npz ({type(exc).__name__}: {exc})") from None
    if set(data) != {"tip_poses", "results"}:
        raise ValueError(f"{path} must hold arrays 'tip_poses' (K, 4, 4) and 'results' (K, R)")
    K = len(data["tip_poses"])
    if data["tip_poses"].shape != (K, 4, 4) or data["results"].ndim != 2 or len(data["results"]) != K:
        raise ValueError(f"{path}: tip_poses must be (K, 4, 4) and results (K, R), got {data['tip_poses'].shape} and {data['results'].shape}")
    return data


def lab_trials(folder=None, repeats: int = 5, noise: TrialNoise = TrialNoise(0.002, np.radians(3), 0.2), friction: float = 0.5,
               grip_force: float = 10.0, mass: float = 0.25, seed: int = 0, objects=("pawn", "nozzle"),
               gripper: Gripper = Gripper(), approach: float = 0.0, approach_speed: float = APPROACH_SPEED) -> list:
    """Simulate the lab report's recorded grasps and set them beside its real lift outcomes.

    By default the shipped lab data (:func:`gradelib.planning.lab_mesh`, :func:`gradelib.datasets.lab_grasps`;
    convex parts committed in ``data/convex_parts.npz``). ``folder``, when given, holds ``<name>.ply``
    or ``<name>.obj`` (mesh, metres) and ``<name>_grasps.npz`` (``tip_poses`` (K, 4, 4) in the mesh frame,
    ``results`` (K, R) real lifts, 1 = success). Lab values: friction 0.5 and mass 0.25 kg; the grip
    force is not recorded (10 N assumed). The meshes are scans with holes: the hull's inertia.
    ``approach`` (m) and ``approach_speed`` (m/s): the lab's straight approach from its pre-grasp
    waypoint (:func:`run_trial`; default none, the open gripper placed at the recorded pose).
    Returns one dict per grasp: ``object``, ``grasp``, ``real`` (successes), ``real_trials``, ``sim`` (successes of
    ``repeats``), ``reasons``, and per trial the approach's ``push`` (m) and ``turn`` (rad) (:class:`Trial`; 0 without one).
    """
    from .datasets import lab_grasps
    from .planning import lab_mesh, load_mesh

    rows = []
    for name in objects:
        if folder is None:
            mesh, data = lab_mesh(name), lab_grasps(name)
        else:
            folder = Path(folder)
            mesh_path = next((folder / f"{name}{ext}" for ext in (".ply", ".obj") if (folder / f"{name}{ext}").is_file()), None)
            if mesh_path is None:
                raise FileNotFoundError(f"lab mesh not found: {folder / name}.ply (or .obj)")
            mesh, data = load_mesh(mesh_path), _recorded_trials(folder / f"{name}_grasps.npz")
        obj = sim_object(mesh, mass=mass, name=name)
        recorded, results = np.asarray(data["tip_poses"], float), np.asarray(data["results"])
        poses = []
        for X in recorded:
            U, _, Vt = np.linalg.svd(X[:3, :3])  # recorded rotations are orthonormal to ~1e-5 only
            X = X.copy()
            X[:3, :3] = U @ Vt
            poses.append(X)
        trials = run_trials(obj, np.array(poses), repeats=repeats, noise=noise, seed=seed, friction=friction,
                            grip_force=grip_force, gripper=gripper, approach=approach, approach_speed=approach_speed)
        for k, row in enumerate(trials):
            real = results[k].astype(bool)
            rows.append({"object": name, "grasp": k, "real": int(real.sum()), "real_trials": int(real.size),
                         "sim": sum(t.success for t in row), "reasons": [t.reason for t in row],
                         "push": [t.push for t in row], "turn": [t.turn for t in row]})
    return rows


OBJECT_BASELINE = "object_success_rate"
"""Name of the oracle score "the success rate of the grasp's object" (it knows the outcomes)."""


def _scores(rows, name):
    if name == OBJECT_BASELINE:
        rate = {o: np.mean([x for r in rows if r["object"] == o for x in r["outcomes"]]) for o in {r["object"] for r in rows}}
        return np.array([rate[r["object"]] for r in rows])
    v = np.array([r[name] for r in rows], float)
    v = np.where(np.isinf(v), np.sign(v) * 1e9, v)  # infinities rank last (or first when negated)
    return -v if name in LOWER_IS_BETTER else v


def metric_aucs(rows, names=METRICS, resamples: int = 1000, seed: int = 0, within_object: bool = False) -> dict:
    """ROC AUC of each metric against the trials of :func:`grasp_study`, bootstrapped over grasps.

    Every trial is one sample with its grasp's metric value (lower-is-better metrics negated,
    infinities ranked last). ``within_object=True`` compares only trials on the same object
    (:func:`gradelib.metrics.roc_auc` with strata): pooled over objects, a metric also gets credit
    for ranking easy objects above hard ones, which :data:`OBJECT_BASELINE` (the object's own
    success rate, an oracle) measures. Returns ``{name: {"auc", "ci", "se"}}``.
    """
    from .metrics import bootstrap_auc

    labels = np.concatenate([r["outcomes"] for r in rows]).astype(bool)
    groups = np.concatenate([[i] * len(r["outcomes"]) for i, r in enumerate(rows)])
    strata = np.array([rows[i]["object"] for i in groups]) if within_object else None
    return {name: bootstrap_auc(_scores(rows, name)[groups], labels, groups, resamples=resamples, seed=seed, strata=strata)
            for name in names}


def per_object_aucs(rows, names=METRICS, resamples: int = 1000, seed: int = 0) -> dict:
    """``{name: {object: {"auc", "ci", "se"}}}``: each metric's ROC AUC over one object's trials.

    The interval is :func:`gradelib.metrics.bootstrap_auc`'s, resampling that object's grasps (its
    repeats share one metric value); ``auc`` and ``ci`` are nan where an object has one outcome
    only. With 16-20 grasps per object the intervals are wide: claim a metric ranks an object's
    grasps better than a coin only where ``ci[0] > 0.5``, and one metric better than another only
    where their intervals are apart (lesson 11).
    """
    from .metrics import bootstrap_auc

    out = {}
    for name in names:
        out[name] = {}
        for o in dict.fromkeys(r["object"] for r in rows):
            mine = [r for r in rows if r["object"] == o]
            groups = np.repeat(np.arange(len(mine)), [len(r["outcomes"]) for r in mine])
            out[name][o] = bootstrap_auc(_scores(mine, name)[groups], np.concatenate([r["outcomes"] for r in mine]).astype(bool),
                                         groups, resamples=resamples, seed=seed)
    return out


def _spearman_rows(x, Y):
    """Spearman correlation of ``x`` (n,) with each row of ``Y`` (k, n): Pearson of average ranks (nan if constant)."""
    from scipy.stats import rankdata

    rx = rankdata(x) - (len(x) + 1) / 2
    RY = rankdata(Y, axis=1) - (Y.shape[1] + 1) / 2
    den = np.sqrt((rx @ rx) * np.sum(RY * RY, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, RY @ rx / np.where(den > 0, den, 1.0), np.nan)


def rank_agreement(real, simulated, resamples: int = 2000, permutations: int = 20000, seed: int = 0):
    """Spearman rank correlation of simulated with real success counts, with its uncertainty.

    Parameters
    ----------
    real : (K,) real success counts of K grasps.
    simulated : (K,) simulated success counts of the same grasps, or (V, K): V model variants.
    resamples : bootstrap resamples of the **grasps** (a grasp's real and simulated counts stay
        together); resamples in which either side is constant have no correlation and are skipped.
    permutations : random permutations of the grasps' simulated counts against their real ones.

    Returns, per variant (a dict for a 1-D ``simulated``, a list of V dicts for 2-D):
    ``spearman``; ``ci`` (low, high), the 95% percentile bootstrap interval; ``p``, the two-sided
    permutation p-value ``(1 + #{|rho_perm| >= |rho|}) / (1 + permutations)``: how often counts
    that carry no information about which grasp is which correlate this strongly; ``p_family``,
    the same against the largest ``|rho_perm|`` over all V variants under one shared permutation
    (max-statistic correction: trying V variants and reporting the best is accounted for);
    ``resamples``, how many bootstrap resamples had a correlation. Taught in lesson 11.
    """
    x = as_float_array(real, "real").ravel()
    Y = as_float_array(simulated, "simulated")
    single = Y.ndim == 1
    Y = Y[None] if single else Y
    if Y.ndim != 2 or Y.shape[1] != x.size or x.size < 3:
        raise ValueError(f"simulated must have shape (K,) or (V, K) with K = len(real) >= 3, got {Y.shape} and K = {x.size}")
    for name, n in (("resamples", resamples), ("permutations", permutations)):
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"{name} must be a positive integer, got {n!r}")
    rng = np.random.default_rng(seed)
    rho = _spearman_rows(x, Y)
    perm = np.argsort(rng.random((int(permutations), x.size)), axis=1)
    null = np.abs(np.stack([_spearman_rows(x, y[perm]) for y in Y]))  # (V, permutations); one permutation shared
    top = np.nanmax(np.where(np.isfinite(null), null, -1.0), axis=0)
    picks = rng.integers(0, x.size, (int(resamples), x.size))
    out = []
    for v, y in enumerate(Y):
        boot = np.array([_spearman_rows(x[pick], y[pick][None])[0] for pick in picks])
        boot = boot[np.isfinite(boot)]
        finite = np.isfinite(rho[v])
        out.append({"spearman": float(rho[v]),
                    "ci": (float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))) if boot.size else (float("nan"),) * 2,
                    "p": float((1 + np.sum(null[v] >= abs(rho[v]) - 1e-12)) / (1 + int(permutations))) if finite else float("nan"),
                    "p_family": float((1 + np.sum(top >= abs(rho[v]) - 1e-12)) / (1 + int(permutations))) if finite else float("nan"),
                    "resamples": int(boot.size)})
    return out[0] if single else out


if __name__ == "__main__":
    print(f"written: {write_course_parts()}")
