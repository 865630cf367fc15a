"""The scene of a simulated trial: solver settings, the gripper, objects and their convex parts, the MJCF.

Part of :mod:`gradelib.sim` (its docstring states the contact model); taught in lesson ``11_simulated_grasp_trials``.
Metres, kilograms, seconds; an object's frame is its mesh frame; a grasp pose is the grasp frame ``X_OG`` of
:func:`gradelib.planning.grasp_frame`.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..shipped_data import data_dir
from ..metrics import PAD_PATCH_RADIUS, pad_gamma
from ..validation import ArgumentTypeError, as_bool, as_choice, as_count, as_float_array, as_nonnegative, as_positive, as_real_scalar, as_shape


DATA = data_dir()
"""The course data folder (:func:`gradelib.shipped_data.data_dir`: ``data/``, or ``$GRADELIB_DATA``)."""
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
        put = object.__setattr__  # frozen: store the checked, converted values (numpy scalars become Python numbers)
        put(self, "cone", as_choice(self.cone, "cone", ("elliptic", "pyramidal")))
        put(self, "impratio", as_positive(self.impratio, "impratio", maximum=1e6))
        put(self, "condim", as_count(self.condim, "condim"))
        if self.condim not in (3, 4, 6):
            raise ValueError(f"condim must be 3, 4 or 6, got {self.condim!r}")
        put(self, "multiccd", as_bool(self.multiccd, "multiccd"))
        put(self, "integrator", as_choice(self.integrator, "integrator", ("Euler", "implicit", "implicitfast", "RK4")))
        put(self, "timestep", as_positive(self.timestep, "timestep", maximum=0.01))
        put(self, "noslip_iterations", as_count(self.noslip_iterations, "noslip_iterations", maximum=1000))


TUNED = Settings()
MUJOCO_DEFAULTS = Settings(cone="pyramidal", impratio=1.0, condim=3, multiccd=True, integrator="Euler",
                           timestep=0.002, noslip_iterations=0)


_GRIPPER_MAX = {"tip_radius": 0.05, "pad_size": 0.2, "max_opening": 0.5, "finger_length": 0.5, "finger_mass": 10.0,
                "close_speed": 10.0, "patch_radius": 0.1}
"""Upper bounds (m, kg, m/s) of :class:`Gripper`'s sizes: a hand, not a crane (a typo in units fails at once)."""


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
        object.__setattr__(self, "tip", as_choice(self.tip, "tip", ("sphere", "pad")))
        for name in ("tip_radius", "pad_size", "max_opening", "finger_length", "finger_mass", "close_speed", "patch_radius"):
            object.__setattr__(self, name, as_positive(getattr(self, name), name, maximum=_GRIPPER_MAX[name]))

    def gamma(self, friction: float) -> float:
        """Torsional friction length (m) of a fingertip contact: ``metrics.pad_gamma(friction, patch_radius)``."""
        return pad_gamma(as_nonnegative(friction, "friction"), self.patch_radius)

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

    def __post_init__(self):
        import trimesh

        if not isinstance(self.name, str):
            raise ArgumentTypeError(f"name must be a string, got {type(self.name).__name__}")
        if not isinstance(self.mesh, trimesh.Trimesh):
            raise ArgumentTypeError(f"mesh must be a trimesh.Trimesh, got {type(self.mesh).__name__}")
        if not isinstance(self.parts, tuple) or not self.parts:
            raise ValueError("parts must be a non-empty tuple of (V (n, 3), F (m, 3)) convex pieces")
        object.__setattr__(self, "mass", as_positive(self.mass, "mass"))
        object.__setattr__(self, "com", as_shape(self.com, "com", (3,)))
        object.__setattr__(self, "inertia", as_shape(self.inertia, "inertia", (3, 3)))
        I = self.inertia
        if not (np.allclose(I, I.T, rtol=1e-9, atol=1e-15 * max(1.0, np.abs(I).max())) and np.linalg.eigvalsh(0.5 * (I + I.T)).min() > 0):
            raise ValueError("inertia must be a symmetric positive definite 3x3 matrix (kg m^2, about the centre of mass)")
        object.__setattr__(self, "rest_z", as_real_scalar(self.rest_z, "rest_z"))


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


DECOMPOSE_TIMEOUT = 30.0
"""Seconds :func:`convex_parts` (and so :func:`sim_object`) lets CoACD run on a mesh whose parts are
neither committed nor cached before stopping it with a ``ValueError``. Closed meshes of the course's
size take 1-3 s (the pawn's 864 faces 2.4 s); an open mesh is first remeshed into a closed one, and
a box with two faces missing took 66 s (13 parts) on the course machine."""

# CoACD in a child process, so that it can be stopped: its C++ loop does not return to Python.
_COACD_CHILD = """\
import sys
import numpy as np
import coacd
with np.load(sys.argv[1]) as z:
    v, f, threshold, seed = z["v"], z["f"], float(z["threshold"]), int(z["seed"])
coacd.set_log_level("error")
raw = coacd.run_coacd(coacd.Mesh(v, f), threshold=threshold, seed=seed)
out = {}
for i, (pv, pf) in enumerate(raw):
    out[f"v{i}"], out[f"f{i}"] = np.asarray(pv, float), np.asarray(pf, np.int64)
np.savez(sys.argv[2], **out)
"""


def _timeout(timeout) -> float:
    """``timeout`` of :func:`convex_parts`: None (:data:`DECOMPOSE_TIMEOUT`), positive seconds, or ``inf`` (no bound)."""
    if timeout is None:
        return float(DECOMPOSE_TIMEOUT)
    if isinstance(timeout, (float, np.floating)) and timeout == np.inf:
        return float("inf")
    return as_positive(timeout, "timeout")


def convex_parts(mesh, threshold: float = 0.05, seed: int = 0, cache_dir=None, timeout=None):
    """Convex decomposition of a watertight mesh: a list of ``(V, F)`` parts (CoACD).

    A closed mesh whose volume is within 0.1% of its hull's is returned as its hull. Otherwise
    CoACD (Wei et al. 2022) splits it with concavity ``threshold`` (smaller: more, tighter parts)
    and a fixed ``seed``. The parts are cached in ``cache_dir`` (default ``$GRADELIB_CACHE`` or
    ``~/.cache/gradelib``) under the mesh's digest, so a user mesh is decomposed once; the course
    objects' parts are committed in ``data/convex_parts.npz`` (see :func:`sim_object`).

    A decomposition prints one line to stderr (what it decomposes, and its bound). CoACD runs in a
    child process stopped after ``timeout`` seconds (default None: :data:`DECOMPOSE_TIMEOUT`), and a
    stopped run raises ``ValueError`` (nothing is cached); ``timeout=np.inf`` runs it in this
    process without a bound (the same parts).
    """
    _check_mesh(mesh, closed=False)  # CoACD's preprocessing repairs meshes with holes
    threshold, seed = as_positive(threshold, "threshold", maximum=1.0), as_count(seed, "seed")
    if cache_dir is not None and not isinstance(cache_dir, (str, os.PathLike)):
        raise ArgumentTypeError(f"cache_dir must be a folder path or None, got {type(cache_dir).__name__}")
    timeout = _timeout(timeout)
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
    import sys

    bound = "no time limit" if timeout == np.inf else f"stopped after {timeout:g} s"
    print(f"gradelib.sim: decomposing a {len(mesh.faces)}-face mesh into convex parts with CoACD ({bound}; cached "
          "once done); sim_object(..., decompose=False) collides its convex hull instead", file=sys.stderr, flush=True)
    parts = _decompose(mesh, threshold, seed, timeout)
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


def _decompose(mesh, threshold, seed, timeout=float("inf")):
    """CoACD's parts of ``mesh``: in this process when ``timeout`` is inf, else in a child stopped after ``timeout`` s."""
    if _is_convex(mesh):
        return [_hull(mesh)]
    if timeout != np.inf:
        return _decompose_bounded(mesh, threshold, seed, timeout)
    import coacd

    coacd.set_log_level("error")
    raw = coacd.run_coacd(coacd.Mesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)),
                          threshold=threshold, seed=seed)
    return [(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in raw]


def _decompose_bounded(mesh, threshold, seed, timeout):
    import subprocess
    import sys

    way_out = ("pass decompose=False to sim_object to collide the object as its convex hull, or decompose it once "
               "without a bound, convex_parts(mesh, timeout=np.inf) (the parts are cached)")
    with tempfile.TemporaryDirectory(prefix="gradelib-coacd-") as tmp:
        src, dst = Path(tmp) / "mesh.npz", Path(tmp) / "parts.npz"
        np.savez(src, v=np.asarray(mesh.vertices, float), f=np.asarray(mesh.faces, np.int64), threshold=threshold, seed=seed)
        try:
            done = subprocess.run([sys.executable, "-c", _COACD_CHILD, str(src), str(dst)], capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise ValueError(f"CoACD did not decompose the {len(mesh.faces)}-face mesh within {timeout:g} s "
                             f"(timeout; default sim.DECOMPOSE_TIMEOUT) and was stopped: {way_out}") from None
        if done.returncode != 0 or not dst.is_file():
            lines = done.stderr.strip().splitlines() or [f"exit status {done.returncode}"]
            raise ValueError(f"CoACD failed on the {len(mesh.faces)}-face mesh ({lines[-1]}): {way_out}")
        with np.load(dst) as z:
            return _unpack(z, "")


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
    ``samples=0`` computes the volume ratio only (``covered`` is nan): the inside test of the
    sampled points is most of the cost.
    """
    import trimesh

    _check_mesh(mesh)
    parts = _check_parts(parts)
    samples, seed = as_count(samples, "samples", maximum=10_000_000), as_count(seed, "seed")
    if not samples:
        volume = sum(trimesh.Trimesh(v, f).convex_hull.volume for v, f in parts)
        return {"covered": float("nan"), "volume_ratio": float(volume / mesh.volume)}
    P = _interior_points(mesh, samples, seed)
    inside = np.zeros(len(P), bool)
    volume = 0.0
    for v, f in parts:
        hull = trimesh.Trimesh(v, f).convex_hull
        volume += hull.volume
        n = hull.face_normals
        offset = np.sum(n * hull.vertices[hull.faces[:, 0]], axis=1)
        inside |= np.all(P @ n.T - offset <= 1e-9, axis=1)
    return {"covered": float(inside.mean()), "volume_ratio": float(volume / mesh.volume)}


_INTERIOR: dict = {}


def _interior_points(mesh, samples, seed):
    """The sampled points inside ``mesh`` (uniform in its box, kept if inside), cached per mesh digest:
    comparing several decompositions of one mesh tests the same points once (the inside test is the cost)."""
    key = (_mesh_digest(mesh), np.asarray(mesh.bounds, float).tobytes(), samples, seed)
    if key not in _INTERIOR:
        if len(_INTERIOR) >= 8:
            _INTERIOR.pop(next(iter(_INTERIOR)))
        rng = np.random.default_rng(seed)
        lo, hi = mesh.bounds
        P = lo + (hi - lo) * rng.random((samples, 3))
        _INTERIOR[key] = P[mesh.contains(P)]
    return _INTERIOR[key]


def _check_parts(parts, name="parts"):
    """``parts`` as a list of ``(V (n, 3), F (m, 3))`` pairs (float vertices, integer faces)."""
    if isinstance(parts, (str, bytes)) or not hasattr(parts, "__len__") or not len(parts):
        raise ValueError(f"{name} must be a non-empty list of (V (n, 3), F (m, 3)) convex pieces")
    out = []
    for i, part in enumerate(parts):
        if len(part) != 2:
            raise ValueError(f"{name}[{i}] must be a pair (V (n, 3), F (m, 3)), got {len(part)} items")
        v, f = as_shape(part[0], f"{name}[{i}] vertices", (None, 3)), np.asarray(part[1])
        if f.ndim != 2 or f.shape[1] != 3 or f.dtype.kind not in "iu" or f.size == 0 or f.min() < 0 or f.max() >= len(v):
            raise ValueError(f"{name}[{i}] faces must be (m, 3) integer indices into its {len(v)} vertices")
        out.append((v, f))
    return out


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
    from ..shipped_data import LAB_OBJECTS
    from ..planning import course_objects, lab_mesh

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
        True decomposes a user mesh whose parts are not cached, printing a line to stderr; CoACD is
        stopped after :data:`DECOMPOSE_TIMEOUT` seconds with a ``ValueError`` that names this way
        out (an open mesh, which CoACD remeshes first, can take over a minute).
    """
    from ..planning import course_objects

    mass = None if mass is None else as_positive(mass, "mass")
    decompose = as_bool(decompose, "decompose")
    if name is not None and not isinstance(name, str):
        raise ArgumentTypeError(f"name must be a string or None, got {type(name).__name__}")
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
    """A rectangular bar along x (default 0.5 kg, 20 x 3 x 3 cm), for the hand-calculation checks.

    ``size`` (3,): its extents (m) along x, y, z, each positive and at most 1 m; ``mass`` kg.
    """
    import trimesh

    mass = as_positive(mass, "mass")
    size = as_shape(size, "size", (3,))
    if not np.all((size > 0) & (size <= 1.0)):
        raise ValueError(f"size must be three lengths in (0, 1] m, got {size.tolist()}")
    mesh = trimesh.creation.box(size)
    return sim_object(mesh, mass=mass, name="bar")


# ----------------------------------------------------------------------------- poses
def approach_frame(c1, c2, approach=(0.0, 0.0, -1.0)) -> np.ndarray:
    """Grasp frame ``X_OG`` with jaw axis ``c1 -> c2`` and approach as close as possible to ``approach``.

    :func:`gradelib.planning.grasp_frame` approaches toward the centre of mass; a gripper on a
    table usually comes from above, which is the default here (``approach`` is in the object frame).
    It is that frame with a centre of mass one unit along ``approach`` from the midpoint.
    """
    from ..planning import grasp_frame

    c1, c2 = as_float_array(c1, "c1"), as_float_array(c2, "c2")
    if c1.shape != (3,) or c2.shape != (3,):
        raise ValueError(f"c1 and c2 must be 3-vectors, got shapes {c1.shape} and {c2.shape}")
    z = as_shape(approach, "approach", (3,))
    if not np.linalg.norm(z) > 0:
        raise ValueError("approach must be a nonzero 3-vector")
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
  <sensor>
    <!-- how many contacts a gripper geom has (with the object, the table or anything): read by
         run_trial's native path to find approaches that touch nothing (sensors change no dynamics) -->
    <contact name="gripper_contacts" subtree1="hand" data="found" num="1"/>
    <!-- how many of them are with the object: method="fast" tests its stop rule only when none is -->
    <contact name="object_contacts" subtree1="hand" subtree2="object" data="found" num="1"/>
  </sensor>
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


def _check_scene_args(gripper, settings, table_friction) -> float:
    """The checked table friction, after checking ``gripper`` and ``settings`` are the scene's types."""
    if not isinstance(gripper, Gripper):
        raise ArgumentTypeError(f"gripper must be a sim.Gripper, got {type(gripper).__name__}")
    if not isinstance(settings, Settings):
        raise ArgumentTypeError(f"settings must be a sim.Settings, got {type(settings).__name__}")
    return as_nonnegative(table_friction, "table_friction")


def build_scene(obj, gripper: Gripper = Gripper(), settings: Settings = TUNED, table_friction: float = 0.5):
    """A compiled ``mujoco.MjModel`` of table, object and gripper (a fresh copy of a cached model).

    Each trial works on its own copy, so the per-trial values it sets (friction, force limits)
    never change a model the caller holds."""
    import copy

    _check_scene_args(gripper, settings, table_friction)
    if not isinstance(obj, SimObject):
        obj = sim_object(obj)
    return copy.copy(_model(obj, gripper, settings, float(table_friction)))


