"""A grasp dataset built on Dask: objects, candidates, analytic metrics, robust force closure and
simulated lifts, written as verified shards.

Taught in lesson 12 (robust grasp planning at scale); the GQ-CNN of :mod:`gradelib.gqcnn` trains
on it. Conventions as in :mod:`gradelib.sim` and :mod:`gradelib.planning`: metres, kilograms,
seconds; every object has its own frame, standing on the table (``z = 0`` at its lowest point,
``+z`` up); a grasp pose is the grasp frame ``X_OG`` (``y`` the jaw axis from the first contact to
the second, ``z`` the approach direction, here straight down).

Pipeline (one task per shard, a shard being a group of ``shard_size`` objects):

1. **Objects** (:func:`make_objects`): the procedural course objects with randomised dimensions
   (``box``, ``cylinder``, ``bar``, ``pawn``, ``nozzle``, ``gear``) plus the lab report's two
   scanned meshes (``lab_pawn``, ``lab_nozzle``), each an :class:`ObjectSpec`. Collision
   geometry is convex by construction: boxes, bars and cylinders are convex; a pawn or nozzle (a
   solid of revolution whose profile rises monotonically) is the union of the frusta between
   consecutive profile points; a gear is the prism of the polygon through its root vertices plus
   one trapezoidal prism per tooth. The unions are exact (their volumes sum to the mesh's; a test
   checks it). The lab scans use :func:`gradelib.sim.convex_parts` (CoACD, committed for these
   meshes). Every shard stores the convex parts it simulated (:func:`load_parts`).
2. **Candidates** (:func:`gradelib.sim.candidate_grasps`): top-down parallel-jaw grasps whose open
   gripper clears the object and the table.
3. **Analytic metrics** (:func:`gradelib.metrics.two_finger_metrics`, the names of
   :data:`gradelib.metrics.LAB_METRICS`), with the fingers' friction and torsional length and
   robust force closure by Monte Carlo (``robust_samples`` samples, the trials' noise sizes).
4. **Simulated lifts** (:func:`gradelib.sim.run_trials`): ``repeats`` noisy MuJoCo trials each.

Determinism: object ``i`` of a dataset with seed ``s`` draws its dimensions from the seed
``(s, i, 0)`` and its candidates, Monte Carlo samples and trials from ``(s, i, 1)``
(:func:`object_seed`), never from the order in which workers finish; a shard's file is written
with fixed zip timestamps, so the same seed gives byte-identical shards (the same sha256) with 1,
2 or 200 workers, on the same software (MuJoCo, numpy, zlib) and processor family: floating
point can differ in the last bits across CPUs with other vector units, and a simulated trial
near a threshold can then flip.

Layout of ``out_dir``: ``shard-NNNNN.npz`` (the columns of :data:`COLUMNS` for that shard's
objects, their convex parts and a small JSON ``meta``), ``manifest.json`` (the parameters and
their ``fingerprint``, the ``software`` fingerprint, the object specs, the shard plan with each
finished shard's sha256, rows and compute seconds, the gradelib version) and ``log.jsonl`` (one
line per shard written, per run). The client writes every file (workers only compute and return
bytes), so workers need no shared file system. Shards and the manifest are written to a
temporary file in ``out_dir``, fsynced and renamed into place (atomic); a log line is appended
and fsynced after its shard is in place. Two builds of the same dataset, killed and rerun or not,
differ only in what is defined to vary: the compute seconds and run numbers of the manifest and
the log (a shard adopted after a kill has no seconds; the log marks adopted and restored entries);
the shards and everything else are byte-identical.

Kill a build at any moment and rerun it: the rerun removes the killed run's temporaries, verifies
the finished shards (sha256, every member's CRC, the meta) and computes only the missing ones. It
also repairs damage, saying so on stderr, one line per repair: a shard that is missing or
damaged is dropped from the manifest and the log and computed again; a damaged log is rewritten
without its damaged lines; a damaged or lost manifest is rebuilt from the build's parameters, the
log and the shard files (a damaged one is kept as ``manifest.json.damaged``). :func:`load_dataset`
refuses a damaged dataset, naming the files. Run one build per ``out_dir`` at a time (two
concurrent builds of one directory are not locked against each other).

Software fingerprint: the manifest's ``software`` holds the sha256 of the source of every gradelib
module a shard's computation imports (``dataset``, ``sim``, ``metrics``, ``planning``,
``closure``, ``geometry``, ``socp``, ``datasets``, ``validation``: found from the imports, so a
new one counts), of the data files it reads (the lab scans and their convex parts), the versions
of numpy, scipy, MuJoCo, trimesh, CoACD, shapely and mapbox_earcut, Python's, zlib's and the
machine's architecture, and a ``digest`` of all of it. Resuming under another fingerprint raises
:class:`OtherSoftwareError` naming what changed, unless ``allow_other_fingerprint=True``
(``--allow-other-fingerprint``): then ``other_software`` records each other fingerprint, the
runs and the shards it built, and those shards' records carry its digest. Dask workers whose
fingerprint differs from the client's are refused.

Running it::

    python -m gradelib.dataset build data_out --objects 200 --grasps 20 --seed 0 --workers 2

starts a local Dask cluster (2 worker processes, one thread each) and closes it at the end. On
any other cluster start a scheduler and workers (each machine with this repository's environment
and ``gradelib`` installed), then pass the scheduler's address; nothing else changes::

    dask scheduler                                      # prints tcp://<host>:8786
    dask worker tcp://<host>:8786 --nworkers 2 --nthreads 1   # on every worker machine
    python -m gradelib.dataset build data_out --objects 10000 --grasps 20 --seed 0 --scheduler tcp://<host>:8786

In Python: ``build_dataset(out_dir, objects=200, grasps_per_object=20, repeats=5)``, then
``columns, specs = load_dataset(out_dir)``.
"""

from __future__ import annotations

import ast
import hashlib
import io
import json
import logging
import numbers
import os
import platform
import sys
import time
import zipfile
import zlib
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .validation import ArgumentTypeError, as_bool, as_choice, as_count, as_nonnegative, as_positive

__all__ = ["KINDS", "PROCEDURAL_KINDS", "LAB_KINDS", "DENSITY", "LAB_MASS", "ObjectSpec", "make_objects", "object_seed",
           "sim_object", "COLUMNS", "METRIC_COLUMNS", "DEFAULTS", "CorruptShardError", "OtherParametersError",
           "OtherSoftwareError", "build_dataset", "load_dataset", "load_parts", "dataset_costs", "main"]

PROCEDURAL_KINDS = ("box", "cylinder", "pawn", "nozzle", "gear", "bar")
"""Procedural object kinds (randomised dimensions)."""
LAB_KINDS = ("lab_pawn", "lab_nozzle")
"""The lab report's scanned meshes (:func:`gradelib.planning.lab_mesh`), each at most once in a dataset."""
KINDS = ("box", "cylinder", "pawn", "nozzle", "gear", "bar", "lab_pawn", "lab_nozzle")
"""Default object mix of :func:`make_objects`, in the order objects cycle through it."""
DENSITY = 1000.0
"""kg/m^3 of the procedural objects (water, as :func:`gradelib.planning.course_objects`)."""
LAB_MASS = 0.25
"""kg of each lab object (the lab report's value, as :func:`gradelib.sim.lab_trials`)."""
SECTIONS = 48
"""Polygon sections of the solids of revolution (as the course's pawn and nozzle)."""

FORMAT = "gradelib-grasp-dataset"
FORMAT_VERSION = 1
MANIFEST = "manifest.json"
LOG = "log.jsonl"

# course profiles (r, z) in metres, from gradelib.planning.course_objects: the randomised objects scale them
_PAWN = np.array([[0, 0], [0.022, 0], [0.022, 0.006], [0.016, 0.012], [0.009, 0.03], [0.007, 0.045], [0.012, 0.05],
                  [0.008, 0.055], [0.011, 0.065], [0.009, 0.075], [0.0, 0.078]])


def object_seed(seed: int, object_id: int, stream: int) -> int:
    """A 32-bit seed from ``(seed, object_id, stream)`` (0: the object's dimensions, 1: its grasps and trials).

    Examples
    --------
    >>> object_seed(0, 3, 1) == object_seed(0, 3, 1) != object_seed(0, 4, 1)
    True
    """
    seed, object_id = as_count(seed, "seed"), as_count(object_id, "object_id")
    stream = as_count(stream, "stream")
    return int(np.random.SeedSequence([seed, object_id, stream]).generate_state(1)[0])


# ----------------------------------------------------------------------------- objects
def _draw_params(kind: str, rng) -> dict:
    """Randomised dimensions (m) of one procedural object; every range leaves top-down grasps for the
    default gripper (opening 8.5 cm, candidates 0.5-7.5 cm wide, contacts 1 cm above the table)."""
    u = rng.uniform
    if kind == "box":
        p = {"size_x": u(0.02, 0.07), "size_y": u(0.02, 0.07), "size_z": u(0.03, 0.12)}
    elif kind == "bar":  # long along x, grasped across
        p = {"length": u(0.12, 0.25), "width": u(0.02, 0.045), "height": u(0.02, 0.045)}
    elif kind == "cylinder":
        p = {"radius": u(0.01, 0.035), "height": u(0.04, 0.14)}
    elif kind == "pawn":  # the course pawn (base radius 2.2 cm, height 7.8 cm) scaled
        p = {"radius": u(0.015, 0.03), "height": u(0.055, 0.11)}
    elif kind == "nozzle":  # the course nozzle (1.8 cm, 9 cm, tip 0.6 cm) with its own proportions
        r = u(0.012, 0.028)
        p = {"radius": r, "height": u(0.06, 0.13), "tip_radius": r * u(0.25, 0.45), "neck_radius": r * u(0.45, 0.7)}
    elif kind == "gear":  # the course gear: 12 teeth, root radius 2.5 cm, teeth 6 mm, 1.5 cm thick
        p = {"teeth": int(rng.integers(8, 17)), "root_radius": u(0.018, 0.03), "tooth_depth": u(0.003, 0.008),
             "thickness": u(0.015, 0.035)}
    else:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    return {k: (v if isinstance(v, int) else round(float(v), 5)) for k, v in p.items()}


def _revolve(profile):
    import trimesh

    mesh = trimesh.creation.revolve(np.asarray(profile, float), sections=SECTIONS)
    mesh.fix_normals()
    return mesh


def _profile(kind: str, p: dict) -> np.ndarray:
    if kind == "pawn":
        return _PAWN * [p["radius"] / 0.022, p["height"] / 0.078]
    r, h = p["radius"], p["height"]
    return np.array([[0, 0], [r, 0], [r, h / 3], [p["neck_radius"], 2 * h / 3], [p["tip_radius"], h], [0, h]], float)


def _frusta(mesh, profile) -> list:
    """Exact convex parts of a solid of revolution: the hull of the two vertex rings of each profile segment."""
    z = mesh.vertices[:, 2]
    parts = []
    for (_, z0), (_, z1) in zip(profile[:-1], profile[1:]):
        if z1 <= z0:  # a flat segment (the base) bounds a frustum, it is not one
            continue
        ring = mesh.vertices[(np.abs(z - z0) < 1e-12) | (np.abs(z - z1) < 1e-12)]
        parts.append(_hull_of(ring))
    return parts


def _gear_outline(p: dict) -> np.ndarray:
    """(4 T, 2) gear outline: per tooth two root vertices then two tip vertices (the course's gear)."""
    n = 4 * p["teeth"]
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r_in, r_out = p["root_radius"], p["root_radius"] + p["tooth_depth"]
    radii = np.where((np.arange(n) // 2) % 2 == 0, r_in, r_out)
    return np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)


def _gear_parts(p: dict) -> list:
    """The root polygon (all root vertices, convex: they lie on one circle) as a prism, and per tooth
    the isosceles trapezoid (root, tip, tip, root) as a prism: their union is the gear."""
    xy = _gear_outline(p)
    n, h = len(xy), p["thickness"]
    prisms = [xy[(np.arange(n) // 2) % 2 == 0]]
    prisms += [xy[[(4 * t + j) % n for j in (1, 2, 3, 4)]] for t in range(p["teeth"])]
    return [_hull_of(np.concatenate([np.c_[q, np.zeros(len(q))], np.c_[q, np.full(len(q), h)]])) for q in prisms]


def _hull_of(points):
    import trimesh

    hull = trimesh.convex.convex_hull(np.asarray(points, float))
    return np.asarray(hull.vertices, float), np.asarray(hull.faces, np.int64)


def _stand(mesh):
    """Translate a mesh so its lowest point is at z = 0; returns the z shift."""
    dz = -float(mesh.bounds[0][2])
    mesh.apply_translation([0.0, 0.0, dz])
    return dz


def _build(kind: str, p: dict):
    """(mesh standing on z = 0, convex parts) of one object."""
    import trimesh

    if kind in ("box", "bar"):
        size = (p["size_x"], p["size_y"], p["size_z"]) if kind == "box" else (p["length"], p["width"], p["height"])
        mesh = trimesh.creation.box(size)
        _stand(mesh)
        return mesh, [_hull_of(mesh.vertices)]
    if kind == "cylinder":
        mesh = trimesh.creation.cylinder(p["radius"], p["height"], sections=64)
        _stand(mesh)
        return mesh, [_hull_of(mesh.vertices)]
    if kind in ("pawn", "nozzle"):
        profile = _profile(kind, p)
        mesh = _revolve(profile)
        return mesh, _frusta(mesh, profile)
    if kind == "gear":
        from shapely.geometry import Polygon

        mesh = trimesh.creation.extrude_polygon(Polygon(_gear_outline(p)), p["thickness"])
        return mesh, _gear_parts(p)
    from .planning import lab_mesh
    from .sim import convex_parts

    scan = lab_mesh(kind[len("lab_"):])
    parts = convex_parts(scan)  # committed CoACD parts of the shipped scan (found by its digest)
    mesh = scan.copy()
    if mesh.is_winding_consistent and mesh.volume < 0:  # the pawn's scan is wound inside out
        mesh.invert()
    dz = _stand(mesh)
    return mesh, [(v + [0.0, 0.0, dz], f) for v, f in parts]


_BUILT: dict = {}


@dataclass(frozen=True)
class ObjectSpec:
    """One object of a dataset.

    Attributes
    ----------
    object_id : int
        Its index in the dataset (the ``object_id`` column).
    kind : str
        One of :data:`KINDS`.
    params : dict
        Dimensions in metres (``teeth`` of a gear is a count); empty for the lab meshes. Box:
        ``size_x, size_y, size_z``; bar (along x): ``length, width, height``; cylinder: ``radius,
        height``; pawn: base ``radius, height`` (the course pawn's profile scaled); nozzle: base
        ``radius, height, neck_radius`` (at 2/3 of the height), ``tip_radius``; gear: ``teeth,
        root_radius, tooth_depth, thickness``.
    seed : int
        The seed its dimensions were drawn with (:func:`object_seed` stream 0).

    Examples
    --------
    >>> spec = make_objects(1, seed=0)[0]
    >>> spec.kind, sorted(spec.params), float(spec.mesh().bounds[0][2])
    ('box', ['size_x', 'size_y', 'size_z'], 0.0)
    """

    object_id: int
    kind: str
    params: dict = field(default_factory=dict)
    seed: int = 0

    def __post_init__(self):
        object.__setattr__(self, "object_id", as_count(self.object_id, "object_id"))
        object.__setattr__(self, "kind", as_choice(self.kind, "kind", KINDS))
        if not isinstance(self.params, dict):
            raise ArgumentTypeError(f"params must be a dict of dimensions (name -> metres), got {type(self.params).__name__}")
        for k, v in self.params.items():
            if not isinstance(k, str) or isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) \
                    or not np.isfinite(v):
                raise ValueError(f"params must map names to finite numbers, got {k!r}: {v!r:.40}")
        object.__setattr__(self, "seed", as_count(self.seed, "seed"))

    def __hash__(self):
        return hash((self.object_id, self.kind, json.dumps(self.params, sort_keys=True), self.seed))

    def _built(self):
        key = (self.kind, json.dumps(self.params, sort_keys=True))
        if key not in _BUILT:
            if len(_BUILT) >= 64:
                _BUILT.pop(next(iter(_BUILT)))
            _BUILT[key] = _build(self.kind, self.params)
        return _BUILT[key]

    def mesh(self):
        """A trimesh of the object in its frame, standing on the table (z = 0 at its bottom), outward
        normals (the lab pawn's inside-out scan is re-wound; its holes stay). A fresh copy per call."""
        return self._built()[0].copy()

    def parts(self) -> list:
        """Convex collision parts, a list of ``(V (n, 3), F (m, 3))`` in the object frame."""
        return [(v.copy(), f.copy()) for v, f in self._built()[1]]

    @property
    def mass(self) -> float:
        """kg: the volume at :data:`DENSITY` for a procedural object, :data:`LAB_MASS` for a lab scan."""
        if self.kind in LAB_KINDS:
            return LAB_MASS
        return float(self._built()[0].volume * DENSITY)

    def to_dict(self) -> dict:
        """JSON-ready form (the manifest's)."""
        return {"object_id": self.object_id, "kind": self.kind, "params": dict(self.params), "seed": self.seed}

    @classmethod
    def from_dict(cls, d: dict) -> "ObjectSpec":
        return cls(int(d["object_id"]), str(d["kind"]), dict(d["params"]), int(d["seed"]))


def make_objects(count: int, seed: int = 0, kinds=KINDS) -> list:
    """``count`` objects: :class:`ObjectSpec` with ids ``0..count-1`` cycling through ``kinds``.

    Procedural kinds get dimensions drawn from :func:`object_seed` ``(seed, object_id, 0)``; a lab
    kind appears once (in the first cycle) and is skipped afterwards, so with the default
    :data:`KINDS` objects 6 and 7 are the lab's pawn and nozzle and the rest are procedural. The
    list for ``count`` is a prefix of the list for ``count + 1``.

    Examples
    --------
    >>> [s.kind for s in make_objects(10)]
    ['box', 'cylinder', 'pawn', 'nozzle', 'gear', 'bar', 'lab_pawn', 'lab_nozzle', 'box', 'cylinder']
    """
    count = as_count(count, "count", minimum=1)
    seed = as_count(seed, "seed")
    if isinstance(kinds, str) or not hasattr(kinds, "__iter__"):
        raise ArgumentTypeError(f"kinds must be a sequence of kind names from {KINDS}, got {type(kinds).__name__}")
    kinds = tuple(as_choice(k, "kinds", KINDS) for k in kinds)
    if not kinds or len(set(kinds)) != len(kinds):
        raise ValueError(f"kinds must be a non-empty sequence of distinct names from {KINDS}, got {kinds!r}")
    if not any(k in PROCEDURAL_KINDS for k in kinds) and count > len(kinds):
        raise ValueError(f"kinds {kinds!r} has only lab meshes (each used once): count must be at most {len(kinds)}")
    specs, cycle = [], 0
    while len(specs) < count:
        for kind in kinds:
            if len(specs) == count:
                break
            if kind in LAB_KINDS and cycle > 0:
                continue
            i = len(specs)
            s = object_seed(seed, i, 0)
            params = {} if kind in LAB_KINDS else _draw_params(kind, np.random.default_rng(s))
            specs.append(ObjectSpec(i, kind, params, s))
        cycle += 1
    return specs


def sim_object(spec: ObjectSpec):
    """The :class:`gradelib.sim.SimObject` of a spec: its convex parts, mass (:attr:`ObjectSpec.mass`),
    centre of mass and inertia (the mesh's at uniform density; a scan with holes: its convex hull's,
    as :func:`gradelib.sim.sim_object` does), standing on the table (``rest_z`` 0)."""
    from .sim import SimObject

    if not isinstance(spec, ObjectSpec):
        raise ArgumentTypeError(f"spec must be an ObjectSpec, got {type(spec).__name__}")
    mesh, parts = spec.mesh(), spec.parts()
    solid = mesh if mesh.is_watertight and mesh.volume > 1e-12 else mesh.convex_hull
    props = solid.mass_properties
    m = spec.mass
    h = hashlib.sha256()
    for v, f in parts:
        h.update(np.ascontiguousarray(v, np.float64).tobytes())
        h.update(np.ascontiguousarray(f, np.int64).tobytes())
    key = f"dataset-{spec.kind}-{h.hexdigest()[:16]}-{m:.9g}"
    return SimObject(f"{spec.kind}-{spec.object_id}", mesh, tuple(parts), m, np.asarray(props["center_mass"], float),
                     np.asarray(props["inertia"], float) * (m / props["mass"]), float(-mesh.bounds[0][2]), key)


# ----------------------------------------------------------------------------- columns
METRIC_COLUMNS = ("force_closure", "ferrari_canny_L1", "gravity_resistance_N", "robust_force_closure",
                  "min_singular_value", "lever_arm_m")
"""The metric columns: :data:`gradelib.metrics.LAB_METRICS`, the values of
:func:`gradelib.metrics.two_finger_metrics` (``gravity_resistance_N`` is ``inf`` where the weight
cannot be held)."""

COLUMNS = {
    "object_id": "(G,) int64: the grasp's object (ObjectSpec.object_id)",
    "grasp_id": "(G,) int64: the candidate's index on its object (sim.candidate_grasps order)",
    "contacts": "(G, 2, 3) float64: the two contact points, object frame, m",
    "normals": "(G, 2, 3) float64: unit surface normals at the contacts pointing OUT of the object, as "
               "sim.candidate_grasps returns them (negate them for gradelib.closure and gradelib.metrics)",
    "pose": "(G, 4, 4) float64: gripper pose X_OG in the object frame (sim.approach_frame: y the jaw axis, z straight down)",
    "center": "(G, 3) float64: grasp centre, the contacts' midpoint (the pose's origin), m",
    "axis": "(G, 3) float64: unit jaw-closing direction, contacts[:, 0] -> contacts[:, 1] (the pose's y axis)",
    "width": "(G,) float64: distance between the contacts, m",
    **{name: "(G,) float64: gradelib.metrics.two_finger_metrics" for name in METRIC_COLUMNS},
    "robust_fc": "(G,) float64: robust force closure probability (the robust_force_closure column)",
    "lift_successes": "(G,) int64: simulated lifts that succeeded, of `repeats`",
    "lift": "(G,) float64: simulated lift rate, lift_successes / repeats",
    "lift_outcomes": "(G, repeats) bool: each simulated trial's success",
    "lift_reasons": "(G, repeats) str: each trial's sim.Trial.reason",
}
"""Column name -> shape, dtype and meaning (G grasps in all)."""

DEFAULTS = {"grasps_per_object": 20, "repeats": 5, "friction": 0.5, "grip_force": 10.0, "noise_position": 0.002,
            "noise_rotation": float(np.radians(3.0)), "noise_friction": 0.2, "robust_samples": 500, "approach": 0.0,
            "shard_size": 1}
"""Default build parameters: lesson 11's study (friction 0.5, 10 N, noise 2 mm / 3 degrees / 20%, 500
Monte Carlo samples; no approach phase) and one object per shard."""


def _empty_columns(repeats: int) -> dict:
    c = {"object_id": np.zeros(0, np.int64), "grasp_id": np.zeros(0, np.int64), "contacts": np.zeros((0, 2, 3)),
         "normals": np.zeros((0, 2, 3)), "pose": np.zeros((0, 4, 4)), "center": np.zeros((0, 3)),
         "axis": np.zeros((0, 3)), "width": np.zeros(0)}
    c.update({name: np.zeros(0) for name in METRIC_COLUMNS})
    c.update(robust_fc=np.zeros(0), lift_successes=np.zeros(0, np.int64), lift=np.zeros(0),
             lift_outcomes=np.zeros((0, repeats), bool), lift_reasons=np.zeros((0, repeats), "<U24"))
    return c


def _object_columns(spec: ObjectSpec, p: dict):
    """Columns of one object, its convex parts and the CPU seconds of each phase."""
    from . import sim
    from .metrics import two_finger_metrics

    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    t = time.process_time()
    obj = sim_object(spec)
    s = object_seed(p["seed"], spec.object_id, 1)
    gripper = sim.Gripper()
    cand = sim.candidate_grasps(obj, p["grasps_per_object"], seed=s % 2**31, gripper=gripper)
    C, N, X = cand["contacts"], cand["normals"], cand["poses"]
    K, R = len(X), p["repeats"]
    cpu["candidates"] = time.process_time() - t
    _kill_point("compute")  # the test hook (KILL_ENV): a shard half computed
    cols = _empty_columns(R)
    if K:
        t = time.process_time()
        noise = sim.TrialNoise(p["noise_position"], p["noise_rotation"], p["noise_friction"])
        gamma = gripper.gamma(p["friction"])  # the fingers' torsional length, as MuJoCo's contacts use
        rows = [two_finger_metrics(C[k], N[k], p["friction"], gamma, obj.mass, obj.com, mesh=obj.mesh,
                                   sigma_position=noise.position, sigma_mu=noise.friction, samples=p["robust_samples"],
                                   seed=object_seed(s, k, 2)) for k in range(K)]
        cpu["metrics"] = time.process_time() - t
        t = time.process_time()
        # one thread per worker: Dask spreads the objects over the cores (the trials are the same). The native
        # stepping, not method="fast": that stores the same columns (success and reason per trial), but on one
        # thread its early stops save about 4% of the steps (benchmarks/results/sim.md) and its stop rule builds a
        # reach table per object; measured 0.95x with the table cached, before the table became 25x cheaper
        trials = sim.run_trials(obj, X, repeats=R, noise=noise, seed=s, friction=p["friction"],
                                grip_force=p["grip_force"], gripper=gripper, approach=p["approach"], workers=1)
        cpu["sims"] = time.process_time() - t
        axis = C[:, 1] - C[:, 0]
        width = np.linalg.norm(axis, axis=1)
        outcomes = np.array([[tr.success for tr in row] for row in trials], bool).reshape(K, R)
        cols.update(object_id=np.full(K, spec.object_id, np.int64), grasp_id=np.arange(K, dtype=np.int64),
                    contacts=C.astype(float), normals=N.astype(float), pose=X.astype(float),
                    center=0.5 * (C[:, 0] + C[:, 1]), axis=axis / width[:, None], width=width,
                    lift_successes=outcomes.sum(axis=1).astype(np.int64), lift=outcomes.mean(axis=1),
                    lift_outcomes=outcomes,
                    lift_reasons=np.array([[tr.reason for tr in row] for row in trials], "<U24").reshape(K, R))
        for name in METRIC_COLUMNS:
            cols[name] = np.array([r[name] for r in rows], float)
        cols["robust_fc"] = cols["robust_force_closure"].copy()
    return cols, obj.parts, cpu


def _npz_bytes(arrays: dict) -> bytes:
    """An ``.npz`` archive with fixed zip timestamps: the same arrays give the same bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(value), allow_pickle=False)
    return buf.getvalue()


def _compute_shard(index: int, specs: list, p: dict, fingerprint: str):
    """Worker task: ``(npz bytes, rows, {"cpu": phase seconds, "wall": s})`` of one shard."""
    start = time.perf_counter()
    per_object, arrays = [], {}
    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    for spec in specs:
        cols, parts, seconds = _object_columns(spec, p)
        per_object.append(cols)
        for i, (v, f) in enumerate(parts):
            arrays[f"parts/{spec.object_id}/v{i}"], arrays[f"parts/{spec.object_id}/f{i}"] = v, f
        for k in cpu:
            cpu[k] += seconds[k]
    columns = {name: np.concatenate([c[name] for c in per_object]) for name in COLUMNS}
    meta = {"format": FORMAT, "shard": index, "objects": [s.object_id for s in specs], "fingerprint": fingerprint,
            "rows": int(len(columns["object_id"]))}
    data = _npz_bytes({**columns, **arrays, "meta": np.array(json.dumps(meta, sort_keys=True))})
    return data, meta["rows"], {"cpu": cpu, "wall": time.perf_counter() - start}


# ----------------------------------------------------------------------------- files
class CorruptShardError(ValueError):
    """A shard is missing, cannot be read, or its bytes do not match the sha256 its manifest records.

    :func:`load_dataset` refuses such a dataset; a rerun of :func:`build_dataset` repairs it (the
    shard is dropped from the manifest and the log and computed again)."""


class OtherParametersError(ValueError):
    """:func:`build_dataset` was asked to resume a dataset that was built with other parameters or objects."""


class OtherSoftwareError(OtherParametersError):
    """:func:`build_dataset` was asked to resume a dataset built under another software fingerprint (the
    gradelib modules that compute shards, the data files they read, the numerical libraries' versions;
    the manifest's ``software``), or one whose manifest predates the fingerprint.

    ``changes`` lists what differs, e.g. ``["module gradelib/sim.py changed", "numpy 2.1.0 -> 2.2.0"]``.
    ``allow_other_fingerprint=True`` resumes anyway and records the mix in the manifest."""

    def __init__(self, message: str, changes=()):
        super().__init__(message)
        self.changes = list(changes)


class _DamagedFileError(ValueError):
    """A manifest or log that cannot be read as one (``what``: the problem, without advice)."""

    def __init__(self, what: str, advice: str):
        super().__init__(f"{what}; {advice}")
        self.what = what


_REPAIR = "rerun build_dataset with the same parameters: it repairs the dataset"
KILL_ENV = "GRADELIB_DATASET_KILL_AT"
"""Test hook: ``"point:k"`` makes the process SIGKILL itself the k-th time it reaches ``point``
(``compute``: mid-shard, after an object's candidates; ``shard-write``: half a shard's temporary file
written; ``shard-renamed``: a shard renamed into place, not logged; ``log-append``: half a log line
written; ``logged``: a shard logged, the manifest not updated; ``manifest-write``: half the
manifest's temporary file written; ``log-write``: half of a repaired log's temporary file written).
Unset, it costs one dictionary lookup."""
_KILL_COUNTS: dict = {}


def _kill_point(point: str):
    spec = os.environ.get(KILL_ENV)
    if not spec or spec.partition(":")[0] != point:
        return
    _KILL_COUNTS[point] = _KILL_COUNTS.get(point, 0) + 1
    if _KILL_COUNTS[point] == int(spec.partition(":")[2] or 1):
        import signal

        sys.stdout.flush()
        sys.stderr.flush()
        os.kill(os.getpid(), signal.SIGKILL)


def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _shard_name(index: int) -> str:
    return f"shard-{index:05d}.npz"


def _fsync_dir(folder: Path):
    """Make a rename or a new file in ``folder`` durable (a no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_TEMPORARIES = (".shard-*.npz.tmp-*", f".{MANIFEST}.tmp-*", f".{LOG}.tmp-*")


def _write_atomic(path: Path, data: bytes, point: str | None = None):
    """Write ``data`` to a temporary file in the same folder, fsync it, rename it over ``path`` and fsync
    the folder: a reader (or a rerun after a kill) sees the old file or the whole new one, never a part."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as fh:
        if point:
            fh.write(data[:len(data) // 2])
            fh.flush()
            _kill_point(point)
            fh.write(data[len(data) // 2:])
        else:
            fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _log_problem(entry) -> str | None:
    """Why a parsed log line is not a log entry the readers accept (None: it is one)."""
    if not isinstance(entry, dict):
        return f"holds a JSON {type(entry).__name__}, not a log entry (an object)"
    if "shard" in entry and (not isinstance(entry["shard"], str) or not _is_done_record(entry)):
        return f"the entry of shard {entry['shard']!r} must have a sha256 string and a rows count, got {entry!r:.60}"
    return None


def _read_log(out: Path) -> list:
    """Complete lines of ``log.jsonl`` (a line cut short by a kill is ignored).

    The writer writes ASCII JSON objects, one a line: bytes that are not UTF-8 (another encoding,
    garbage) or a line holding JSON that is not an object raise ``ValueError`` naming the file and
    line (:func:`build_dataset` repairs such a log: :func:`_repair_log`).
    """
    path = out / LOG
    if not path.is_file():
        return []
    entries = []
    for number, raw in enumerate(path.read_bytes().splitlines(), start=1):
        try:
            line = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise _DamagedFileError(f"{path} line {number} is not UTF-8 text ({exc.reason} at byte {exc.start}): "
                                    "not a dataset log", _REPAIR + " (it rewrites the log without the damaged lines)") from None
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(entry, dict):
            raise _DamagedFileError(f"{path} line {number} holds a JSON {type(entry).__name__}, not a log entry (an object)",
                                    _REPAIR + " (it rewrites the log without the damaged lines)")
        entries.append(entry)
    return entries


def _repair_log(out: Path) -> list:
    """Rewrite a damaged ``log.jsonl`` (atomically) without its damaged lines: a last line cut short by a
    kill, lines that are not UTF-8 JSON objects, shard entries without a sha256 and a rows count.
    Returns the console lines saying what was dropped (none for an intact log). The shards only a
    dropped line recorded are then unlogged files: :func:`build_dataset` verifies and adopts them,
    or computes them again."""
    path = out / LOG
    if not path.is_file():
        return []
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    cut = lines.pop()  # b"" when the log ends with a newline (always, unless a kill cut the last line)
    keep, problems = [], []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            problem = _log_problem(json.loads(line.decode("utf-8")))
        except UnicodeDecodeError:
            problem = "is not UTF-8 text"
        except json.JSONDecodeError:
            problem = "is not JSON"
        if problem:
            problems.append(f"line {number} {problem}")
        else:
            keep.append(line + b"\n")
    if cut:
        problems.append(f"line {len(lines) + 1} is incomplete (cut short by a kill)")
    if not problems and not cut and len(keep) == len(lines):
        return []
    _write_atomic(path, b"".join(keep), point="log-write")
    shown = "; ".join(problems[:3]) + (f"; and {len(problems) - 3} more" if len(problems) > 3 else "")
    return [f"{path}: dropped {len(problems)} damaged line(s) ({shown}); the shards they recorded are checked "
            "against their files"] if problems else []


def _drop_from_log(out: Path, names):
    """Rewrite ``log.jsonl`` (atomically) without the entries of the shards ``names``."""
    path = out / LOG
    if not path.is_file():
        return
    names = set(names)
    lines = path.read_bytes().splitlines(keepends=True)

    def shard(line):
        try:
            return json.loads(line).get("shard")
        except (ValueError, AttributeError):  # _repair_log ran first: every line is an entry
            return None

    keep = [line for line in lines if shard(line) not in names]
    if len(keep) != len(lines):
        _write_atomic(path, b"".join(keep), point="log-write")


def _append_log(out: Path, entry: dict):
    line = (json.dumps(entry, sort_keys=True) + "\n").encode()
    new = not (out / LOG).exists()
    with open(out / LOG, "ab") as fh:
        fh.write(line[:len(line) // 2])
        fh.flush()
        _kill_point("log-append")
        fh.write(line[len(line) // 2:])
        fh.flush()
        os.fsync(fh.fileno())
    if new:
        _fsync_dir(out)


def _read_manifest(out: Path) -> dict:
    path = out / MANIFEST
    advice = _REPAIR + " (it sets the damaged manifest aside and rebuilds it from the log and the shards)"
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _DamagedFileError(f"{path} is not a readable dataset manifest: {exc}", advice) from None
    if isinstance(manifest, dict) and isinstance(manifest.get("format"), str) and manifest["format"] != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT} manifest (its format is {manifest['format']!r:.40}): "
                         "not a grasp dataset; use another folder")
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise _DamagedFileError(f"{path} is not a {FORMAT} manifest (no format entry)", advice)
    _check_manifest(path, manifest, advice)
    manifest.setdefault("done", {})
    _catch_up(out, manifest)
    return manifest


def _catch_up(out: Path, manifest: dict):
    """Add to ``manifest["done"]`` the shards the log records and the manifest does not (the shards
    written after the manifest was last saved); only entries of the manifest's parameter fingerprint."""
    done = manifest["done"]
    base = (manifest.get("software") or {}).get("digest")
    for entry in _read_log(out):
        if entry.get("fingerprint") == manifest["fingerprint"] and entry.get("shard") not in (None, *done):
            problem = _log_problem(entry)
            if problem:  # the manifest's records are checked by _check_manifest, the log's here
                raise _DamagedFileError(f"{out / LOG}: {problem}; not a dataset log",
                                        _REPAIR + " (it rewrites the log without the damaged lines)")
            record = {k: entry[k] for k in ("sha256", "rows", "seconds", "run") if k in entry}
            if "software" in entry and entry["software"] != base:
                record["software"] = entry["software"]
            done[entry["shard"]] = record


def _is_done_record(r) -> bool:
    """A shard's record in the manifest's ``done`` (or its log entry): a sha256 string and a rows count."""
    return isinstance(r, dict) and isinstance(r.get("sha256"), str) and isinstance(r.get("rows"), int) \
        and not isinstance(r.get("rows"), bool)


_MANIFEST_TYPES = {"fingerprint": str, "parameters": dict, "objects": list, "shards": list}


def _check_manifest(path: Path, manifest: dict, advice: str = _REPAIR):
    """Raise ``ValueError`` naming ``path`` when a key the readers use is missing or of the wrong type."""
    def bad(what):
        raise _DamagedFileError(f"{path} is a damaged dataset manifest: {what}", advice)

    for key, kind in _MANIFEST_TYPES.items():
        if key not in manifest:
            bad(f"the key {key!r} is missing")
        if not isinstance(manifest[key], kind):
            bad(f"{key!r} must be a {kind.__name__}, got {type(manifest[key]).__name__}")
    if not isinstance(manifest.get("done", {}), dict):
        bad(f"'done' must be a dict, got {type(manifest['done']).__name__}")
    for s in manifest["shards"]:
        if not isinstance(s, dict) or not isinstance(s.get("file"), str) or not isinstance(s.get("objects"), list):
            bad(f"every entry of 'shards' must be {{'file': name, 'objects': [ids]}}, got {s!r:.60}")
    for d in manifest["objects"]:
        if not isinstance(d, dict) or not {"object_id", "kind", "params", "seed"} <= set(d):
            bad(f"every entry of 'objects' must have object_id, kind, params and seed, got {d!r:.60}")
    for name, r in manifest.get("done", {}).items():
        if not _is_done_record(r):
            bad(f"the record of {name} in 'done' must have a sha256 string and a rows count, got {r!r:.60}")
    R = manifest["parameters"].get("repeats")
    if isinstance(R, bool) or not isinstance(R, int) or R < 1:
        bad(f"parameters.repeats must be a positive count, got {R!r:.60}")
    software = manifest.get("software", {})
    if not isinstance(software, dict) or not isinstance(software.get("digest", ""), (str, type(None))):
        bad(f"'software' must be a dict with a digest, got {software!r:.60}")
    other = manifest.get("other_software", [])
    if not isinstance(other, list) or not all(isinstance(e, dict) and isinstance(e.get("digest"), (str, type(None)))
                                              and isinstance(e.get("runs", []), list) for e in other):
        bad(f"'other_software' must be a list of records with a digest, got {other!r:.60}")


_SHARD_ADVICE = "rerun build_dataset with the same parameters: it drops the shard and computes it again"


def _corrupt(path: Path, reason: str) -> CorruptShardError:
    """A :class:`CorruptShardError` naming the shard, with ``reason`` (what is wrong, no advice) as an attribute."""
    exc = CorruptShardError(f"{path.name} in {path.parent} {reason}; {_SHARD_ADVICE}")
    exc.reason = reason
    return exc


def _shard_arrays(path: Path, keys=None, prefix: str = "") -> dict:
    """Arrays ``keys`` (default: every member starting with ``prefix``) of a shard; any reading problem
    (not a zip, truncated, a member missing or unreadable) raises :class:`CorruptShardError` naming the shard."""
    try:
        with np.load(path, allow_pickle=False) as z:
            files = z.files
            wanted = [k for k in files if k.startswith(prefix)] if keys is None else list(keys)
            missing = [k for k in wanted if k not in files]
            if missing:
                raise _corrupt(path, f"lacks the array(s) {missing[:5]}")
            return {k: z[k] for k in wanted}
    except CorruptShardError:
        raise
    except Exception as exc:  # BadZipFile, zlib.error, EOFError, numpy's format errors, an .npy instead of an .npz
        raise _corrupt(path, f"is not a readable shard ({type(exc).__name__}: {exc})") from None


def _shard_problem(path: Path, record: dict) -> str | None:
    """Why the shard at ``path`` is not the one ``record`` describes (None: it is), by its sha256."""
    if not path.is_file():
        return "is missing (the manifest records it as written)"
    digest = _sha256(path)
    if digest != record["sha256"]:
        return f"is corrupted: sha256 {digest[:12]}... does not match the manifest's {record['sha256'][:12]}..."
    return None


def _check_shard(path: Path, record: dict):
    """Raise :class:`CorruptShardError` naming the shard when its bytes do not match ``record``."""
    problem = _shard_problem(path, record)
    if problem:
        raise _corrupt(path, problem)


class _ForeignShardError(CorruptShardError):
    """A readable shard file that is not shard ``index`` of this dataset (a build never deletes one it did
    not record); ``other_parameters``: it is that shard of a dataset with other parameters."""

    other_parameters = False


def _verify_shard(path: Path, index: int, fingerprint: str) -> dict:
    """The meta of the shard file at ``path`` after checking all of it: a zip whose every member passes its
    CRC, every column and both arrays of every convex part present, and a meta naming shard ``index``
    of the dataset with parameter fingerprint ``fingerprint`` (else :class:`_ForeignShardError`).
    Anything else raises :class:`CorruptShardError` with the ``reason``."""
    try:
        with zipfile.ZipFile(path) as zf:
            bad = zf.testzip()  # reads and CRC-checks every member
            names = set(zf.namelist())
    except Exception as exc:  # BadZipFile, zlib.error, EOFError, OSError
        raise _corrupt(path, f"is not a readable shard ({type(exc).__name__}: {exc})") from None
    if bad is not None:
        raise _corrupt(path, f"is not a readable shard (member {bad} fails its CRC)")
    missing = [c for c in (*COLUMNS, "meta") if f"{c}.npy" not in names]
    if missing:
        raise _corrupt(path, f"lacks the array(s) {missing[:5]}")
    meta = _shard_arrays(path, ["meta"])["meta"]
    try:
        meta = json.loads(str(meta))
    except ValueError:
        meta = None
    if not isinstance(meta, dict):
        raise _ForeignShardError(f"{path.name} in {path.parent} is not a shard of this dataset (its meta is not a JSON "
                                 "record); use another out_dir or delete it")
    if meta.get("fingerprint") != fingerprint or meta.get("shard") != index \
            or isinstance(meta.get("rows"), bool) or not isinstance(meta.get("rows"), int):
        exc = _ForeignShardError(f"{path.name} in {path.parent} is not a shard of this dataset (its meta names other "
                                 "parameters or another shard); use another out_dir or delete it")
        exc.other_parameters = meta.get("shard") == index and meta.get("fingerprint") != fingerprint
        raise exc
    objects = meta.get("objects") if isinstance(meta.get("objects"), list) else []
    for oid in objects:
        v = {n for n in names if n.startswith(f"parts/{oid}/v")}
        f = {n for n in names if n.startswith(f"parts/{oid}/f")}
        if not v or {n.replace("/v", "/f", 1) for n in v} != f:
            raise _corrupt(path, f"lacks convex parts of object {oid}")
    return meta


def _adopt(path: Path, index: int, fingerprint: str, rebuilt: bool = False):
    """Record of a shard file that was renamed into place but never logged (the build was killed
    between the two): accepted when it is a whole shard of this dataset (:func:`_verify_shard`).
    A damaged file raises :class:`CorruptShardError` (the build computes it again); a readable file
    of another dataset or shard is refused (``OtherParametersError`` when the manifest was rebuilt,
    so the parameters the shards were built with are known from nowhere else)."""
    try:
        meta = _verify_shard(path, index, fingerprint)
    except _ForeignShardError as exc:
        if rebuilt and exc.other_parameters:
            raise OtherParametersError(f"{path.name} in {path.parent} was built with other parameters than this build's, "
                                       f"and the dataset's {MANIFEST} is damaged: rerun with the parameters the shards "
                                       "were built with, or use another out_dir") from None
        raise
    return {"sha256": _sha256(path), "rows": meta["rows"], "seconds": None, "run": None}


def _save_manifest(out: Path, manifest: dict):
    manifest = dict(manifest, complete=len(manifest["done"]) == len(manifest["shards"]))
    if manifest.get("other_software"):  # which shards each other fingerprint built (the rest: 'software')
        manifest["other_software"] = [dict(e, shards=sorted(n for n, r in manifest["done"].items()
                                                            if r.get("software") == e["digest"]))
                                      for e in manifest["other_software"]]
    _write_atomic(out / MANIFEST, (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode(), point="manifest-write")


# ----------------------------------------------------------------------------- software fingerprint
SOFTWARE_DISTRIBUTIONS = ("numpy", "scipy", "mujoco", "trimesh", "coacd", "shapely", "mapbox_earcut")
"""The installed distributions whose versions enter the software fingerprint: the numerical code a shard
runs (arrays and linear algebra, Qhull and the LPs, the simulator, meshes and their triangulation, the
convex decomposition)."""
SOFTWARE_DATA = ("convex_parts.npz", "lab/nozzle.ply", "lab/pawn.ply")
"""The data files (:func:`gradelib.datasets.data_dir`) a shard reads: the lab scans and their committed parts."""


def _shard_modules() -> list:
    """Names of the gradelib modules a shard's computation can import: the closure of this module's
    imports (module level and inside functions) over gradelib's source files. ``gradelib/__init__.py``
    (the docstring and a version string) is not one."""
    package = Path(__file__).resolve().parent
    seen, todo = set(), [Path(__file__).stem]
    while todo:
        name = todo.pop()
        path = package / f"{name}.py"
        if name in seen or not path.is_file():
            continue
        seen.add(name)
        for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                todo += [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("gradelib."):
                todo.append(node.module.split(".")[1])
            elif isinstance(node, ast.Import):
                todo += [a.name.split(".")[1] for a in node.names if a.name.startswith("gradelib.")]
    return sorted(seen)


def _software() -> dict:
    """The software fingerprint of a build: ``{"digest", "modules", "data", "versions"}``: the sha256 of
    each gradelib module a shard's computation imports (:func:`_shard_modules`, their source files'
    bytes, as ``"gradelib/sim.py"``), of each data file it reads (:data:`SOFTWARE_DATA`, None when
    absent), the versions of :data:`SOFTWARE_DISTRIBUTIONS` (None when not installed), Python's, the
    zlib that compresses the shards and the machine's architecture; ``digest`` hashes all of it."""
    from importlib import metadata

    from .datasets import data_dir

    package = Path(__file__).resolve().parent
    modules = {f"gradelib/{m}.py": hashlib.sha256((package / f"{m}.py").read_bytes()).hexdigest() for m in _shard_modules()}
    data = {}
    for name in SOFTWARE_DATA:
        path = data_dir() / name
        data[name] = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    versions = {}
    for dist in SOFTWARE_DISTRIBUTIONS:
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    versions.update(python=platform.python_version(), zlib=zlib.ZLIB_RUNTIME_VERSION, machine=platform.machine())
    body = {"modules": modules, "data": data, "versions": versions}
    return {"digest": hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest(), **body}


def _software_changes(old: dict, new: dict) -> list:
    """What differs from fingerprint ``old`` to ``new``, one phrase per entry (``"module gradelib/sim.py
    changed"``, ``"numpy 2.1.0 -> 2.2.0"``)."""
    if not old.get("digest"):
        return ["the software of the shards already written is unknown (a manifest written before gradelib "
                "recorded a build's software fingerprint)"]
    if not all(isinstance(old.get(k), dict) for k in ("modules", "data", "versions")):
        return [f"software fingerprint {old['digest'][:12]}... (its details are not recorded) -> {new['digest'][:12]}..."]
    changes = []
    for section, label in (("modules", "module"), ("data", "data file")):
        a, b = old[section], new[section]
        for k in sorted(set(a) | set(b)):
            if k not in a:
                changes.append(f"{label} {k} added")
            elif k not in b:
                changes.append(f"{label} {k} no longer used")
            elif a[k] != b[k]:
                changes.append(f"{label} {k} " + ("changed" if a[k] and b[k] else "missing" if a[k] else "now present"))
    a, b = old["versions"], new["versions"]
    changes += [f"{k} {a.get(k) or 'absent'} -> {b.get(k) or 'absent'}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    return changes or [f"software fingerprint {old['digest'][:12]}... -> {new['digest'][:12]}..."]


# ----------------------------------------------------------------------------- build
def _parameters(objects, grasps_per_object, repeats, seed, friction, grip_force, noise_position, noise_rotation,
                noise_friction, robust_samples, approach, shard_size):
    p = {"grasps_per_object": as_count(grasps_per_object, "grasps_per_object", minimum=1, maximum=1000),
         "repeats": as_count(repeats, "repeats", minimum=1, maximum=1000),
         "seed": as_count(seed, "seed"),
         "friction": as_positive(friction, "friction", maximum=10.0),
         "grip_force": as_positive(grip_force, "grip_force", maximum=1000.0),
         "noise_position": as_nonnegative(noise_position, "noise_position", maximum=0.05),
         "noise_rotation": as_nonnegative(noise_rotation, "noise_rotation", maximum=np.pi),
         "noise_friction": as_nonnegative(noise_friction, "noise_friction", maximum=2.0),
         "robust_samples": as_count(robust_samples, "robust_samples", minimum=1, maximum=1_000_000),
         "approach": as_nonnegative(approach, "approach", maximum=0.5),
         "shard_size": as_count(shard_size, "shard_size", minimum=1)}
    if isinstance(objects, bool):
        raise ArgumentTypeError("objects must be a count or a list of ObjectSpec, got bool")
    if isinstance(objects, (int, np.integer)):
        specs = make_objects(as_count(objects, "objects", minimum=1), seed=p["seed"])
    else:
        specs = list(objects) if hasattr(objects, "__iter__") and not isinstance(objects, (str, bytes, dict)) else None
        if not specs or not all(isinstance(s, ObjectSpec) for s in specs):
            raise ArgumentTypeError("objects must be a positive count or a non-empty list of ObjectSpec "
                                    f"(make_objects), got {type(objects).__name__}")
        ids = [s.object_id for s in specs]
        if len(set(ids)) != len(ids):
            raise ValueError("objects must have distinct object_id values")
    return p, specs


def _fingerprint(p: dict, specs: list) -> str:
    text = json.dumps({"parameters": p, "objects": [s.to_dict() for s in specs], "format": FORMAT_VERSION},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


@contextmanager
def _quiet_dask():
    """Dask's loggers at ERROR while a build runs (their INFO/WARNING lines go to stderr otherwise)."""
    loggers = [logging.getLogger(n) for n in ("distributed", "distributed.scheduler", "distributed.worker",
                                              "distributed.nanny", "distributed.core", "distributed.comm", "tornado")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


@contextmanager
def _client(scheduler, workers):
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        yield scheduler
        return
    if scheduler is None:
        from dask.distributed import LocalCluster

        # no dashboard; the scheduler's small HTTP server (health, metrics) on a free local port, so a
        # second cluster on the machine never warns that port 8787 is taken
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR,
                               scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
        return
    client = Client(scheduler, timeout="30s")
    try:
        yield client
    finally:
        client.close()


def _check_scheduler(scheduler):
    if scheduler is None or scheduler == "synchronous":
        return scheduler
    if isinstance(scheduler, str):
        if "://" not in scheduler:
            raise ValueError(f"scheduler must be None (a local cluster), 'synchronous' or an address such as "
                             f"'tcp://host:8786', got {scheduler!r}")
        return scheduler
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        return scheduler
    raise ArgumentTypeError(f"scheduler must be None, 'synchronous', an address string or a dask Client, "
                            f"got {type(scheduler).__name__}")


def build_dataset(out_dir, objects=8, grasps_per_object: int = DEFAULTS["grasps_per_object"],
                  repeats: int = DEFAULTS["repeats"], seed: int = 0, scheduler=None, workers: int = 2,
                  progress: bool = True, friction: float = DEFAULTS["friction"], grip_force: float = DEFAULTS["grip_force"],
                  noise_position: float = DEFAULTS["noise_position"], noise_rotation: float = DEFAULTS["noise_rotation"],
                  noise_friction: float = DEFAULTS["noise_friction"], robust_samples: int = DEFAULTS["robust_samples"],
                  approach: float = DEFAULTS["approach"], shard_size: int = DEFAULTS["shard_size"],
                  allow_other_fingerprint: bool = False) -> dict:
    """Build (or finish, or repair) a grasp dataset in ``out_dir`` (see the module docstring for the layout).

    Parameters
    ----------
    out_dir : path
        Created if missing. A rerun with the same parameters computes only the shards not yet
        written and never rewrites a finished one; other parameters (or objects, or a dataset of
        another format version) raise :class:`OtherParametersError`, a ``ValueError``. A rerun
        repairs what a kill or damage left: a shard that is missing or whose bytes do not match
        its record is dropped from the manifest and the log and computed again, a damaged log is
        rewritten without its damaged lines, a damaged manifest is set aside
        (``manifest.json.damaged``) and rebuilt from the log and the shard files; each repair is
        one line on stderr (and in the summary's ``repaired``).
    objects : int or list of ObjectSpec
        A count (:func:`make_objects` with ``seed``) or the specs themselves (distinct ids).
    grasps_per_object, repeats : int
        Candidates asked of :func:`gradelib.sim.candidate_grasps` per object (fewer when fewer
        clear the gripper checks) and simulated trials per candidate.
    seed : int
        Object ``i`` uses :func:`object_seed` ``(seed, i, 0)`` for its dimensions (a count of
        objects) and ``(seed, i, 1)`` for its candidates, robust Monte Carlo and trials.
    scheduler : None, str or dask.distributed.Client
        None: a ``LocalCluster`` of ``workers`` processes with one thread each (no dashboard),
        closed at the end. ``"tcp://host:8786"``: connect to that cluster's scheduler. A ``Client``:
        use it (not closed). ``"synchronous"``: compute in this process, no Dask (a reference).
    workers : int
        Worker processes of the local cluster (ignored with a scheduler).
    progress : bool
        A tqdm bar of finished shards on stderr (nothing else is printed, but repairs; Dask's logs
        are silenced at ERROR in any case).
    friction, grip_force, noise_position, noise_rotation, noise_friction, robust_samples, approach
        Trial and metric settings (defaults :data:`DEFAULTS`, lesson 11's study): finger friction,
        N per finger, pose noise (m per axis, rad), friction noise (log-normal sigma), Monte Carlo
        samples of robust force closure, approach distance (m, 0: none; :func:`gradelib.sim.run_trial`).
    shard_size : int
        Objects per shard (one Dask task each).
    allow_other_fingerprint : bool
        Resume a dataset recorded under another software fingerprint (the manifest's ``software``:
        the gradelib modules that compute shards, the data files they read, the libraries'
        versions), or one whose manifest predates the fingerprint. Without it that raises
        :class:`OtherSoftwareError` naming what changed. With it the manifest lists each other
        fingerprint in ``other_software`` (its details, what changed, the runs and the shards it
        built) and marks those shards' records with its digest; the flag is needed on every
        resume of a dataset that mixes fingerprints. Dask workers whose software differs from
        this process's are refused in any case.

    Returns
    -------
    dict: ``path``, ``shards`` (planned), ``computed`` and ``kept`` (shard file names of this run),
    ``rows`` (grasps in the dataset), ``run`` (this run's number), ``seconds`` (wall time of the
    computation, cluster start excluded), ``cpu`` (summed worker CPU seconds per phase of the
    shards computed in this run), ``task_seconds`` (their summed wall time inside the workers:
    ``task_seconds / (workers * seconds)`` is how busy the workers were), ``software`` (this
    build's fingerprint digest) and ``repaired`` (the repair lines printed, empty for an intact dataset).
    """
    p, specs = _parameters(objects, grasps_per_object, repeats, seed, friction, grip_force, noise_position,
                           noise_rotation, noise_friction, robust_samples, approach, shard_size)
    workers = as_count(workers, "workers", minimum=1, maximum=1024)
    progress = as_bool(progress, "progress")
    allow_other_fingerprint = as_bool(allow_other_fingerprint, "allow_other_fingerprint")
    scheduler = _check_scheduler(scheduler)
    if isinstance(out_dir, bool) or not isinstance(out_dir, (str, os.PathLike)):
        raise ArgumentTypeError(f"out_dir must be a path, got {type(out_dir).__name__}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    fingerprint = _fingerprint(p, specs)
    software = _software()
    S = p["shard_size"]
    plan = [[s.object_id for s in specs[i:i + S]] for i in range(0, len(specs), S)]
    repaired = []

    def say(line):
        repaired.append(line)
        print(line, file=sys.stderr, flush=True)

    for pattern in _TEMPORARIES:  # half-written temporaries of a killed run
        for stale in out.glob(pattern):
            stale.unlink()
    for line in _repair_log(out):
        say(line)
    damaged = None
    if (out / MANIFEST).is_file():
        try:
            manifest = _read_manifest(out)
        except _DamagedFileError as exc:
            damaged = exc.what
    if (out / MANIFEST).is_file() and damaged is None:
        if manifest["fingerprint"] != fingerprint:
            old = manifest.get("parameters", {})
            diff = sorted(k for k in set(old) | set(p) if old.get(k) != p.get(k))
            if not diff:  # the same parameters: the objects, or the shards' format
                diff = ["format_version"] if manifest.get("format_version") != FORMAT_VERSION else ["objects"]
            raise OtherParametersError(f"out_dir {out} holds a dataset built with other parameters ({', '.join(diff)} "
                                       "differ); use another out_dir, or the same parameters to resume")
    else:
        from . import __version__
        from .sim import TUNED, Gripper

        manifest = {"format": FORMAT, "format_version": FORMAT_VERSION, "gradelib_version": __version__,
                    "fingerprint": fingerprint, "software": software, "parameters": p, "columns": COLUMNS,
                    "gripper": asdict(Gripper()), "settings": asdict(TUNED),
                    "objects": [s.to_dict() for s in specs],
                    "shards": [{"file": _shard_name(i), "objects": ids} for i, ids in enumerate(plan)], "done": {},
                    "runs": 0}
        _catch_up(out, manifest)  # a manifest lost or damaged: the log still has every shard written
        if damaged is None and (out / LOG).is_file():  # the log is written after the first manifest: this one was lost
            say(f"{out / MANIFEST} is missing: rebuilt from this build's parameters, the log and the shard files")
        manifest["runs"] = max([int(r["run"]) for r in manifest["done"].values() if isinstance(r.get("run"), int)],
                               default=0)
    other = _check_software(out, manifest, software, allow_other_fingerprint, damaged is not None)
    run = int(manifest.get("runs", 0)) + 1
    previous = next((e["digest"] for e in manifest.get("other_software", []) if run - 1 in e.get("runs", [])),
                    manifest["software"].get("digest"))  # the software of the run that wrote unlogged shards
    manifest["runs"] = run
    if other is not None:
        other["runs"] = sorted(set(other.get("runs", [])) | {run})
    todo, kept, drops = [], [], []
    for i in range(len(plan)):
        name, path = _shard_name(i), out / _shard_name(i)
        if name in manifest["done"]:
            record = manifest["done"][name]
            problem = _shard_problem(path, record)
            if problem is None:  # its bytes are the recorded ones: check the record names a whole shard of this dataset
                try:
                    if _verify_shard(path, i, fingerprint)["rows"] != record["rows"]:
                        problem = f"has other rows than the manifest's {record['rows']}"
                except CorruptShardError as exc:
                    problem = getattr(exc, "reason", None) or "is not a shard of this dataset (its meta names other " \
                                                               "parameters or another shard)"
            if problem:
                drops.append((name, problem))
                todo.append(i)
            else:
                kept.append(name)
        elif path.is_file():
            try:
                record = _adopt(path, i, fingerprint, rebuilt=damaged is not None)
            except _ForeignShardError:
                raise
            except CorruptShardError as exc:  # renamed into place whole, so damaged since: computed again
                drops.append((name, exc.reason + " (an unlogged file)"))
                todo.append(i)
                continue
            if previous != manifest["software"].get("digest"):
                record["software"] = previous
            manifest["done"][name] = record
            _append_log(out, {"shard": name, "fingerprint": fingerprint, "run": run, "adopted": True,
                              "software": previous, **{k: record[k] for k in ("sha256", "rows")}})
            kept.append(name)
        else:
            todo.append(i)
    if drops:
        for name, _ in drops:
            if (out / name).is_file():
                (out / name).unlink()
        _drop_from_log(out, [name for name, _ in drops])
        for name, problem in drops:
            manifest["done"].pop(name, None)
            say(f"{out / name} {problem}: " + ("deleted" if problem.endswith("(an unlogged file)") else
                                               "dropped from the manifest and the log") + ", computed again in this run")
    logged = {e.get("shard") for e in _read_log(out) if e.get("fingerprint") == fingerprint}
    lost = sorted(n for n in manifest["done"] if n not in logged)
    if lost:  # the log lost lines (damaged, deleted): restore them from the manifest
        base = manifest["software"].get("digest")
        lines = [json.dumps({"shard": n, "fingerprint": fingerprint, "software": r.get("software", base), "restored": True,
                             **{k: r[k] for k in ("sha256", "rows", "seconds", "run") if k in r}}, sort_keys=True) + "\n"
                 for n, r in sorted(manifest["done"].items()) if n in lost]
        old = (out / LOG).read_bytes() if (out / LOG).is_file() else b""
        _write_atomic(out / LOG, old + "".join(lines).encode(), point="log-write")
        say(f"{out / LOG}: restored the entries of {len(lost)} shard(s) from the manifest ({', '.join(lost[:3])}"
            f"{' ...' if len(lost) > 3 else ''})")
    if damaged is not None and (out / MANIFEST).is_file():
        os.replace(out / MANIFEST, out / f"{MANIFEST}.damaged")
        say(f"{damaged}: set aside as {MANIFEST}.damaged, rebuilt from this build's parameters, the log and the shard files")
    _save_manifest(out, manifest)
    by_id = {s.object_id: s for s in specs}
    cpu = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    computed, task_seconds = [], []

    def finish(i, result):
        data, rows, seconds = result
        name = _shard_name(i)
        _write_atomic(out / name, data, point="shard-write")
        _kill_point("shard-renamed")
        record = {"sha256": hashlib.sha256(data).hexdigest(), "rows": rows, "seconds": seconds, "run": run}
        _append_log(out, {"shard": name, "fingerprint": fingerprint, "software": software["digest"], **record})
        _kill_point("logged")
        if other is not None:
            record["software"] = software["digest"]
        manifest["done"][name] = record
        computed.append(name)
        task_seconds.append(seconds["wall"])
        for k in cpu:
            cpu[k] += seconds["cpu"][k]

    start = time.perf_counter()
    seconds = 0.0
    if todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc="grasp dataset", unit="shard", file=sys.stderr, disable=not progress)
        try:
            if scheduler == "synchronous":
                for i in todo:
                    finish(i, _compute_shard(i, [by_id[j] for j in plan[i]], p, fingerprint))
                    bar.update()
                seconds = time.perf_counter() - start
            else:
                seconds = _run_on_dask(scheduler, workers, todo, plan, by_id, p, fingerprint, finish, bar, out, manifest,
                                       software)
        finally:
            bar.close()
            _save_manifest(out, manifest)
    return {"path": str(out), "shards": len(plan), "computed": sorted(computed), "kept": kept,
            "rows": int(sum(r["rows"] for r in manifest["done"].values())), "run": run, "seconds": seconds, "cpu": cpu,
            "task_seconds": float(sum(task_seconds)), "software": software["digest"], "repaired": repaired}


def _check_software(out: Path, manifest: dict, software: dict, allow: bool, rebuilt: bool):
    """Refuse (:class:`OtherSoftwareError`) to resume a dataset recorded under another software fingerprint
    than ``software``, unless ``allow``; then record the mix and return the ``other_software`` entry of
    ``software`` (None when ``software`` is the dataset's own fingerprint and nothing is mixed)."""
    if "software" not in manifest:  # written before the fingerprint was recorded
        if not allow:
            raise OtherSoftwareError(
                f"out_dir {out} holds a dataset whose {MANIFEST} was written before gradelib recorded a build's software "
                "fingerprint: the software its shards were built with is unknown, so resuming could mix shards of two "
                "versions. Use another out_dir, or pass allow_other_fingerprint=True (--allow-other-fingerprint) to "
                "resume it anyway (the manifest records the mix)", _software_changes({}, software))
        manifest["software"] = {"digest": None, "note": "unknown: this dataset was started before gradelib recorded "
                                                        "a build's software fingerprint"}
    base = manifest["software"]
    entries = manifest.setdefault("other_software", [])
    known = {e["digest"] for e in entries}
    for name, record in manifest["done"].items():  # digests known only from the log (a rebuilt manifest)
        d = record.get("software")
        if "software" in record and d not in known and d != base.get("digest"):
            entries.append({"digest": d, "changes": ["its details were recorded only in a damaged manifest" if rebuilt
                                                     else "its details are not recorded"], "runs": []})
            known.add(d)
    recorded = {base.get("digest")} | known
    if not entries:
        manifest.pop("other_software")
    if recorded == {software["digest"]}:
        return None
    changes = _software_changes(base, software)
    if not allow:
        extra = f" (and {len(recorded) - 2} other fingerprints)" if len(recorded) > 2 else ""
        mixed = " It already mixes fingerprints: see 'other_software' in its manifest." if entries else ""
        raise OtherSoftwareError(
            f"out_dir {out} holds a dataset built under another software fingerprint{extra}: {'; '.join(changes)}. "
            f"Its shards may not be byte-identical to the ones this software computes.{mixed} Use another out_dir, or "
            "pass allow_other_fingerprint=True (--allow-other-fingerprint) to resume it anyway (the manifest records "
            "which shards each fingerprint built)", changes)
    if software["digest"] == base.get("digest"):
        return None  # the dataset's own fingerprint: its shards are the unmarked ones
    entry = next((e for e in entries if e["digest"] == software["digest"]), None)
    if entry is None:
        entry = {**software, "changes": changes, "runs": []}
        manifest.setdefault("other_software", entries).append(entry)
    return entry


def _warm():
    """Import and first-call what a shard needs (MuJoCo, trimesh, the metrics) in a worker process,
    so a build's clock measures the work, not the imports."""
    from . import metrics, sim

    metrics.two_finger_metrics([[0, -0.01, 0.02], [0, 0.01, 0.02]], [[0, -1, 0], [0, 1, 0]], 0.5, 0.001, 0.1,
                               [0, 0, 0.02], samples=10)
    bar = sim.bar()
    sim.candidate_grasps(bar, 1)
    sim.run_trial(bar, sim.approach_frame([0, -0.015, 0], [0, 0.015, 0]))


def _run_on_dask(scheduler, workers, todo, plan, by_id, p, fingerprint, finish, bar, out, manifest, software) -> float:
    from dask.distributed import as_completed

    with _quiet_dask(), _client(scheduler, workers) as client:
        for address, theirs in sorted(client.run(_software).items()):  # a worker of another environment: refused
            if theirs["digest"] != software["digest"]:
                changes = _software_changes(software, theirs)
                raise OtherSoftwareError(f"Dask worker {address} runs other software than this process "
                                         f"({'; '.join(changes)}): its shards would differ from this build's; give every "
                                         "worker this environment and this checkout", changes)
        client.run(_warm)  # imports on every worker before the clock starts
        start = time.perf_counter()
        # the lab scans (thousands of faces, dozens of parts) are the longest tasks: first, so no worker idles at the end
        futures = {client.submit(_compute_shard, i, [by_id[j] for j in plan[i]], p, fingerprint,
                                 key=f"grasp-shard-{fingerprint[:12]}-{i}", pure=False,
                                 priority=int(any(by_id[j].kind in LAB_KINDS for j in plan[i]))): i for i in todo}
        saved = time.perf_counter()
        try:
            for future in as_completed(list(futures)):
                i = futures[future]
                try:
                    result = future.result()
                except Exception as exc:
                    raise RuntimeError(f"{_shard_name(i)} (objects {plan[i]}) failed on a worker: "
                                       f"{type(exc).__name__}: {exc}") from exc
                finish(i, result)
                bar.update()
                if time.perf_counter() - saved > 30:  # the log has every shard; the manifest catches up
                    _save_manifest(out, manifest)
                    saved = time.perf_counter()
        finally:
            for future in futures:
                future.cancel()
        return time.perf_counter() - start


# ----------------------------------------------------------------------------- load
def _dataset_dir(path) -> Path:
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ArgumentTypeError(f"path must be a dataset directory, got {type(path).__name__}")
    out = Path(path)
    if not (out / MANIFEST).is_file():
        if (out / LOG).is_file():
            raise ValueError(f"path {out} holds a dataset log but no {MANIFEST} (lost): rerun build_dataset with the same "
                             "parameters: it rebuilds the manifest from the log and the shard files")
        raise ValueError(f"path {out} holds no {MANIFEST}: not a grasp dataset (build_dataset writes one)")
    return out


def load_dataset(path, allow_partial: bool = False):
    """Columns and object specs of a dataset: ``(dict name -> array, list[ObjectSpec])``.

    Every shard's sha256 is checked against the manifest first: missing or corrupted shards raise
    :class:`CorruptShardError` naming them all (a rerun of :func:`build_dataset` with the same
    parameters repairs them); a damaged manifest or log raises ``ValueError`` naming the file. The
    columns (:data:`COLUMNS`) are concatenated in shard order (object ids ascending within the
    plan). An unfinished dataset raises ``ValueError`` naming the missing shards, unless
    ``allow_partial`` (then only the finished shards are read).
    """
    out = _dataset_dir(path)
    allow_partial = as_bool(allow_partial, "allow_partial")
    manifest = _read_manifest(out)
    names = [s["file"] for s in manifest["shards"]]
    missing = [n for n in names if n not in manifest["done"]]
    if missing and not allow_partial:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise ValueError(f"dataset {out} is unfinished: {len(missing)} of {len(names)} shards not written ({shown}); "
                         "rerun build_dataset with the same parameters to finish it, or pass allow_partial=True")
    damaged = [(n, _shard_problem(out / n, manifest["done"][n])) for n in names if n in manifest["done"]]
    damaged = [(n, problem) for n, problem in damaged if problem]
    if len(damaged) == 1:
        raise _corrupt(out / damaged[0][0], damaged[0][1])
    if damaged:
        shown = "; ".join(f"{n} {problem}" for n, problem in damaged[:5]) + (" ..." if len(damaged) > 5 else "")
        raise CorruptShardError(f"dataset {out} has {len(damaged)} damaged shards ({shown}); rerun build_dataset with "
                                "the same parameters: it drops them and computes them again")
    parts = {name: [] for name in COLUMNS}
    for name in names:
        if name not in manifest["done"]:
            continue
        record = manifest["done"][name]
        z = _shard_arrays(out / name, COLUMNS)
        for col in COLUMNS:
            parts[col].append(z[col])
        if len(z["object_id"]) != record["rows"]:
            raise _corrupt(out / name, f"has {len(z['object_id'])} rows, the manifest {record['rows']}")
    empty = _empty_columns(manifest["parameters"]["repeats"])  # a positive count (_check_manifest)
    columns = {c: (np.concatenate(v) if v else empty[c]) for c, v in parts.items()}
    try:
        specs = [ObjectSpec.from_dict(d) for d in manifest["objects"]]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{out / MANIFEST} is a damaged dataset manifest: an object spec is invalid ({exc})") from None
    return columns, specs


def load_parts(path, object_id: int) -> list:
    """The convex parts ``[(V, F), ...]`` (object frame) the dataset simulated object ``object_id`` with."""
    out = _dataset_dir(path)
    manifest = _read_manifest(out)
    object_id = as_count(object_id, "object_id")
    shard = next((s["file"] for s in manifest["shards"] if object_id in s["objects"]), None)
    if shard is None:
        raise ValueError(f"object_id {object_id} is not in dataset {out}")
    if shard not in manifest["done"]:
        raise ValueError(f"object_id {object_id}'s shard {shard} in {out} is not written yet")
    _check_shard(out / shard, manifest["done"][shard])
    z = _shard_arrays(out / shard, prefix=f"parts/{object_id}/")
    n = sum(1 for k in z if k.startswith(f"parts/{object_id}/v"))
    missing = [k for i in range(n) for k in (f"parts/{object_id}/v{i}", f"parts/{object_id}/f{i}") if k not in z]
    if missing:
        raise _corrupt(out / shard, f"lacks the array(s) {missing[:5]}")
    return [(z[f"parts/{object_id}/v{i}"], z[f"parts/{object_id}/f{i}"]) for i in range(n)]


def dataset_costs(path) -> dict:
    """Measured compute cost of a finished dataset, from its manifest: per phase (``candidates``,
    ``metrics``, ``sims``) the worker CPU seconds summed over the shards computed by a build (adopted
    shards have none), per kind of object and in all, with the object and grasp counts.
    ``{"objects": {kind: n}, "grasps": {kind: n}, "cpu": {kind: {phase: s}}, "total": {phase: s}}``."""
    out = _dataset_dir(path)
    manifest = _read_manifest(out)
    kinds = {d["object_id"]: d["kind"] for d in manifest["objects"]}
    objects, grasps, cpu = {}, {}, {}
    total = {"candidates": 0.0, "metrics": 0.0, "sims": 0.0}
    for shard in manifest["shards"]:
        record = manifest["done"].get(shard["file"])
        if not record or not record.get("seconds"):
            continue
        ks = {kinds[i] for i in shard["objects"]}
        if len(ks) != 1:
            raise ValueError(f"dataset_costs needs one kind per shard (shard_size=1), {shard['file']} mixes {sorted(ks)}")
        kind = ks.pop()
        objects[kind] = objects.get(kind, 0) + len(shard["objects"])
        grasps[kind] = grasps.get(kind, 0) + record["rows"]
        per = cpu.setdefault(kind, {"candidates": 0.0, "metrics": 0.0, "sims": 0.0})
        for phase, s in record["seconds"]["cpu"].items():
            per[phase] += s
            total[phase] += s
    return {"objects": objects, "grasps": grasps, "cpu": cpu, "total": total}


# ----------------------------------------------------------------------------- command line
def main(argv=None) -> int:
    """``python -m gradelib.dataset build OUT --objects N --grasps K --seed S [--workers W] [--scheduler ADDR]``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m gradelib.dataset", description="Build a grasp dataset (gradelib.dataset).")
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build or resume a dataset in OUT")
    b.add_argument("out", help="output directory (shards, manifest.json, log.jsonl)")
    b.add_argument("--objects", type=int, default=8, help="number of objects (make_objects)")
    b.add_argument("--grasps", type=int, default=DEFAULTS["grasps_per_object"], help="candidates per object")
    b.add_argument("--repeats", type=int, default=DEFAULTS["repeats"], help="simulated trials per candidate")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--workers", type=int, default=2, help="local cluster worker processes (without --scheduler)")
    b.add_argument("--scheduler", default=None, help="address of a running Dask scheduler, e.g. tcp://host:8786")
    b.add_argument("--robust-samples", type=int, default=DEFAULTS["robust_samples"])
    b.add_argument("--approach", type=float, default=DEFAULTS["approach"], help="approach distance (m), 0: none")
    b.add_argument("--shard-size", type=int, default=DEFAULTS["shard_size"], help="objects per shard")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.add_argument("--allow-other-fingerprint", action="store_true",
                   help="resume a dataset built under another software fingerprint (the manifest records the mix)")
    args = parser.parse_args(argv)
    try:
        summary = build_dataset(args.out, objects=args.objects, grasps_per_object=args.grasps, repeats=args.repeats,
                                seed=args.seed, scheduler=args.scheduler, workers=args.workers,
                                progress=not args.no_progress, robust_samples=args.robust_samples,
                                approach=args.approach, shard_size=args.shard_size,
                                allow_other_fingerprint=args.allow_other_fingerprint)
    except ValueError as exc:
        parser.exit(2, f"error: {exc}\n")
    print(f"{summary['path']}: {summary['rows']} grasps in {summary['shards']} shards; computed "
          f"{len(summary['computed'])}, kept {len(summary['kept'])} (run {summary['run']}, {summary['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
