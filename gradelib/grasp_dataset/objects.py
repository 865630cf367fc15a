"""The grasp dataset's objects: procedural course objects with randomised dimensions and the lab's two scans, each an
:class:`ObjectSpec` whose collision geometry is convex by construction (exact unions of convex parts).

Part of :mod:`gradelib.grasp_dataset` (its docstring describes the pipeline); taught in lesson 12. Metres, kilograms;
every object stands on the table in its own frame (``z = 0`` at its lowest point, ``+z`` up).
"""

from __future__ import annotations

import hashlib
import json
import numbers
from dataclasses import dataclass, field

import numpy as np

from ..validation import ArgumentTypeError, as_choice, as_count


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
    from ..planning import lab_mesh
    from ..sim import convex_parts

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
    from ..sim import SimObject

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


