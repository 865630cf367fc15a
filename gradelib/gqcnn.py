"""Depth images, grasp-aligned crops and a small GQ-CNN-style grasp-quality network.

Taught in lesson ``12_robust_grasp_planning_at_scale`` (issue 19, part 3). After Dex-Net 2.0
(Mahler et al., RSS 2017): a depth camera above the table sees the object; each candidate
parallel-jaw grasp becomes a small depth crop centred on the grasp's projected centre and rotated so
the projected jaw axis is horizontal; a convolutional network maps (crop, grasp depth) to the
probability that the grasp is good. Dex-Net 2.0's GQ-CNN takes the crop normalised (the training
set's mean subtracted, divided by its standard deviation) and the gripper depth as a separate input
stream; subtracting the grasp depth from the crop is a later option of Berkeley's ``gqcnn`` package
(``input_depth_mode``: ``pose_stream``, 2.0's; ``im_depth_sub``; ``im_only``). The course does both:
its crops are depths relative to the grasp's own depth and its network also takes the depth.

Frames and units (SI, metres):

* **World / table frame** ``W``: the table is the plane ``z = 0``, ``+z`` up. An object stands on
  it at ``object_pose`` (``X_WO``, 4x4, default identity: the mesh is already in the table frame,
  as ``gradelib.grasp_dataset.ObjectSpec.mesh()`` gives it; :func:`resting_pose` stands a course object
  on its lowest point). Grasp centres and jaw axes are given in the object frame.
* **Camera frame** ``C`` (OpenCV's): ``x`` right, ``y`` down in the image, ``z`` along the optical
  axis (away from the camera). ``Camera.pose`` is ``X_WC``; :meth:`Camera.overhead` looks straight
  down ``-z_W`` (``x_C = x_W``, ``y_C = -y_W``, ``z_C = -z_W``).
* **Pixels**: ``u`` (column, right) and ``v`` (row, down); integer ``(u, v)`` is the centre of
  pixel ``depth[v, u]``; a camera-frame point ``(x, y, z)`` projects to ``u = fx x / z + cx``,
  ``v = fy y / z + cy`` (pinhole, no distortion).
* **Depth** is the camera-frame ``z`` of the surface seen through a pixel (what a depth camera
  reports), not the range along the ray.

TensorFlow is imported only inside :func:`build_gqcnn`, :func:`train_gqcnn` and
:func:`score_grasps`; rendering and crops need only numpy, scipy and trimesh.

Statistics (moved to :mod:`gradelib.stats`): :func:`accuracy` is :func:`gradelib.stats.bootstrap_mean`
of the correct predictions, resampling objects; :func:`heldout_scores` is
:func:`gradelib.stats.bootstrap_auc` per score, resampling objects.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .validation import (ArgumentTypeError, as_bool, as_count, as_float_array, as_integers, as_positive, as_probability, as_real_scalar,
                         as_shape, as_unit_vectors, check_same_length)

__all__ = ["Camera", "resting_pose", "render_depth", "grasp_angle", "grasp_crop", "grasp_crops", "default_camera", "object_features",
           "dataset_features", "ROBUST_THRESHOLD", "LIFT_THRESHOLD", "robust_label", "lift_label",
           "split_by_object", "build_gqcnn", "train_gqcnn", "score_grasps", "accuracy", "heldout_scores",
           "CROP_SIZE", "CROP_SCALE"]

CROP_SIZE = 32
"""Crop side in pixels (Dex-Net 2.0's GQ-CNN input is 32 x 32)."""
CROP_SCALE = 0.003
"""Metres per crop pixel at the grasp depth: 32 pixels span 9.6 cm, the 7.5 cm widest jaw opening
of :func:`gradelib.sim.candidate_grasps` plus a finger's width on each side."""

ROBUST_THRESHOLD = 0.5
"""Robust-force-closure label: ``robust_fc >= 0.5``, the grasp stays in force closure under the
dataset's noise (2 mm on the surface, friction times exp(N(0, 0.2^2))) more often than not. Dex-Net
2.0 thresholds its robust Ferrari-Canny metric the same way (a grasp is positive when its expected
quality under pose and friction noise exceeds a bar). 0.5 is the physical choice: the probability
at which keeping and rejecting the grasp are equally often wrong. A benchmark prints the class
balance it gives."""
LIFT_THRESHOLD = 0.5
"""Simulated-lift label: the grasp lifted the object in at least half of its noisy repeats."""


# ----------------------------------------------------------------------------- camera
def _rigid(X, name):
    X = as_shape(X, name, (4, 4))
    R = X[:3, :3]
    if not np.allclose(X[3], [0, 0, 0, 1], atol=1e-9) or not np.allclose(R.T @ R, np.eye(3), atol=1e-6) \
            or np.linalg.det(R) < 0:
        raise ValueError(f"{name} must be a rigid transform (orthonormal rotation with det +1, last row 0 0 0 1)")
    return X


_DOWN = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])  # R_WC of a camera looking down -z_W


@dataclass(eq=False)
class Camera:
    """A pinhole depth camera above the table.

    Parameters
    ----------
    fx, fy : float
        Focal lengths in pixels. cx, cy : principal point in pixels (integer = pixel centre).
    width, height : int
        Image size in pixels; images are ``(height, width)`` arrays.
    pose : (4, 4) array
        ``X_WC``, the camera frame in the table frame (OpenCV axes: ``z`` the optical axis).
        Every pixel's ray must point down (toward the table), so every pixel sees the table or
        the object; the camera must be above the table.

    Examples
    --------
    >>> cam = Camera.overhead(height=0.5, focal=500.0, size=160)
    >>> uv, z = cam.project([[0.0, 0.0, 0.0], [0.01, 0.02, 0.1]])
    >>> uv.round(2).tolist(), z.round(3).tolist()
    ([[79.5, 79.5], [92.0, 54.5]], [0.5, 0.4])
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    pose: np.ndarray = field(default_factory=lambda: _overhead_pose((0.0, 0.0), 0.5))

    def __post_init__(self):
        self.fx, self.fy = as_positive(self.fx, "fx"), as_positive(self.fy, "fy")
        self.cx, self.cy = as_real_scalar(self.cx, "cx"), as_real_scalar(self.cy, "cy")
        self.width = as_count(self.width, "width", minimum=2, maximum=4096)
        self.height = as_count(self.height, "height", minimum=2, maximum=4096)
        self.pose = _rigid(self.pose, "pose")
        if self.pose[2, 3] <= 0:
            raise ValueError(f"pose must put the camera above the table (z > 0), got z = {self.pose[2, 3]:.4g}")
        corners = np.array([[0, 0], [self.width - 1, 0], [0, self.height - 1], [self.width - 1, self.height - 1]], float)
        if np.any(self._directions(corners)[:, 2] >= 0):
            raise ValueError("pose must point every pixel's ray down at the table (the camera looks down -z)")

    @classmethod
    def overhead(cls, height: float = 0.5, focal: float = 500.0, size: int = 160, xy=(0.0, 0.0)) -> "Camera":
        """A square camera ``height`` m above the table point ``xy``, looking straight down.

        ``focal`` in pixels (500 at 0.5 m: 1 mm per pixel on the table), ``size`` pixels a side,
        principal point at the image centre ``(size - 1) / 2``.
        """
        height = as_positive(height, "height")
        xy = as_shape(xy, "xy", (2,))
        return cls(focal, focal, (size - 1) / 2, (size - 1) / 2, size, size, _overhead_pose(xy, height))

    def _directions(self, uv):
        """World-frame ray directions through pixels ``uv`` (N, 2), scaled to camera-frame z = 1."""
        d = np.column_stack([(uv[:, 0] - self.cx) / self.fx, (uv[:, 1] - self.cy) / self.fy, np.ones(len(uv))])
        return d @ self.pose[:3, :3].T

    def to_camera(self, points) -> np.ndarray:
        """Table-frame points (N, 3) in the camera frame (N, 3)."""
        P = as_shape(points, "points", (None, 3))
        return (P - self.pose[:3, 3]) @ self.pose[:3, :3]

    def project(self, points):
        """Pixel coordinates ``uv`` (N, 2) and depths ``z`` (N,) (m) of table-frame points (N, 3)."""
        Pc = self.to_camera(points)
        if np.any(Pc[:, 2] <= 0):
            raise ValueError("points must lie in front of the camera (positive depth)")
        return np.column_stack([self.fx * Pc[:, 0] / Pc[:, 2] + self.cx, self.fy * Pc[:, 1] / Pc[:, 2] + self.cy]), Pc[:, 2]


def _overhead_pose(xy, height):
    X = np.eye(4)
    X[:3, :3] = _DOWN
    X[:3, 3] = [xy[0], xy[1], height]
    return X


def _mesh(mesh, name="mesh"):
    """``mesh`` if it is a trimesh (anything with ``bounds``, ``faces`` and a ray intersector), else ``TypeError``."""
    if not all(hasattr(mesh, a) for a in ("bounds", "faces", "ray")):
        raise ArgumentTypeError(f"{name} must be a trimesh.Trimesh, got {type(mesh).__name__}")
    return mesh


def _camera(camera, name="camera"):
    if not isinstance(camera, Camera):
        raise ArgumentTypeError(f"{name} must be a gqcnn.Camera, got {type(camera).__name__}")
    return camera


def resting_pose(mesh) -> np.ndarray:
    """``X_WO`` that stands ``mesh`` on the table: a translation putting its lowest vertex on ``z = 0``."""
    X = np.eye(4)
    X[2, 3] = -float(_mesh(mesh).bounds[0][2])
    return X


def _pose(object_pose):
    return np.eye(4) if object_pose is None else _rigid(object_pose, "object_pose")


# ----------------------------------------------------------------------------- rendering
def render_depth(mesh, camera: Camera, object_pose=None) -> np.ndarray:
    """Depth image (``camera.height``, ``camera.width``) in metres, by ray casting with trimesh.

    One ray through every pixel centre; a pixel's depth is the camera-frame ``z`` of the nearest
    hit on the mesh (placed at ``object_pose``, ``X_WO``) or on the table plane ``z_W = 0``,
    whichever is closer (a mesh part below the table is hidden by it). Uses trimesh's pure-numpy
    intersector (with rtree), about 0.25 s for 160 x 160 rays on a course object.

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box((0.04, 0.04, 0.06))
    >>> cam = Camera.overhead(height=0.5, size=64)
    >>> D = render_depth(box, cam, resting_pose(box))
    >>> float(D[32, 32].round(6)), float(D[0, 0].round(6))   # the box top (6 cm high), the table
    (0.44, 0.5)
    """
    _mesh(mesh)
    _camera(camera)
    X = _pose(object_pose)
    u, v = np.meshgrid(np.arange(camera.width, dtype=float), np.arange(camera.height, dtype=float))
    D = camera._directions(np.column_stack([u.ravel(), v.ravel()]))  # world, camera-z component 1
    origin = camera.pose[:3, 3]
    depth = -origin[2] / D[:, 2]  # the table: origin_z + t D_z = 0, and t is the camera-frame depth
    # cast in the object frame (the mesh is not copied); t is unchanged by the rigid change of frame
    R, p = X[:3, :3], X[:3, 3]
    o_obj = (origin - p) @ R
    d_obj = D @ R
    locations, index_ray, _ = mesh.ray.intersects_location(np.broadcast_to(o_obj, d_obj.shape), d_obj, multiple_hits=True)
    if len(index_ray):
        # location = o + t d, and d has camera-frame z component 1: t is the depth
        t = np.einsum("ij,ij->i", locations - o_obj, d_obj[index_ray]) / np.einsum("ij,ij->i", d_obj[index_ray], d_obj[index_ray])
        np.minimum.at(depth, index_ray, t)
    return depth.reshape(camera.height, camera.width)


# ----------------------------------------------------------------------------- crops
def _grasp_geometry(camera, centers, axes, object_pose):
    """Camera-frame centres (K, 3) and unit projected jaw directions (K, 2) in normalised image coordinates."""
    X = _pose(object_pose)
    Cw = centers @ X[:3, :3].T + X[:3, 3]
    Aw = axes @ X[:3, :3].T
    Pc = camera.to_camera(Cw)
    if np.any(Pc[:, 2] <= 0):
        raise ValueError("center must lie in front of the camera (positive depth)")
    Ac = Aw @ camera.pose[:3, :3]
    p0 = Pc[:, :2] / Pc[:, 2:3]
    # d/dt of (x/z, y/z) along centre + t axis, times z: the projected direction of the jaw line
    e = Ac[:, :2] - p0 * Ac[:, 2:3]
    n = np.linalg.norm(e, axis=1)
    if np.any(n < 0.1):
        raise ValueError("axis must not be (nearly) parallel to the camera's line of sight: its projection has no direction")
    return Pc, p0, e / n[:, None]


def grasp_angle(camera: Camera, center, axis, object_pose=None) -> float:
    """Image angle (radians) of the projected jaw axis at the projected centre: ``atan2(dv, du)``.

    ``u`` right, ``v`` down, so a positive angle turns from ``+u`` toward ``+v`` (clockwise on
    screen). :func:`grasp_crop` rotates the image by this angle so the axis becomes horizontal.
    Computed from the derivative of the projection at the centre, so only the centre must be in
    front of the camera: the projections of two points of the jaw line give the same angle only
    while both are in front (a point behind the camera's plane projects to the opposite side, a
    turn of 180 degrees; :meth:`Camera.project` refuses it). Taught in lesson 12, section 6.
    """
    _camera(camera)
    c = as_shape(center, "center", (3,))[None]
    a = as_unit_vectors(axis, "axis", dims=(3,), ndim=1)[None]
    _, _, e = _grasp_geometry(camera, c, a, object_pose)
    return float(np.arctan2(camera.fy * e[0, 1], camera.fx * e[0, 0]))


def grasp_crops(depth, camera: Camera, centers, axes, size: int = CROP_SIZE, scale: float = CROP_SCALE, object_pose=None):
    """Grasp-aligned depth crops of one image, for ``K`` grasps at once.

    Parameters
    ----------
    depth : (H, W) depth image of ``camera`` in metres (:func:`render_depth`).
    centers : (K, 3) grasp centres (midway between the contacts), object frame, metres.
    axes : (K, 3) jaw axes (contact 1 toward contact 2), object frame; normalised here.
    size : int
        Crop side in pixels. The grasp centre is at the crop's centre ``((size - 1) / 2, (size - 1) / 2)``:
        the middle pixel for an odd ``size``, the corner shared by the middle four for an even one.
        So turning a crop by 180 degrees (``crop[::-1, ::-1]``) gives exactly the crop of the
        reversed axis: the same grasp with its jaws swapped.
    scale : float
        Metres per crop pixel in the plane through the grasp centre at the grasp's depth (so a
        crop shows the same extent however far the camera is).
    object_pose : (4, 4) ``X_WO``, default identity.

    Returns
    -------
    crops : (K, size, size) float32, depth minus the grasp depth, metres (negative: nearer the
        camera than the grasp centre). Column ``j`` runs along the projected jaw axis (toward
        contact 2), row ``i`` along that axis turned +90 degrees in the image (Dex-Net 2.0's
        alignment): crop ``[i, j]`` is the image sampled bilinearly at the normalised image point
        ``p0 + (scale / z) ((j - m) e + (i - m) e_perp)``, ``m = (size - 1) / 2``, with ``p0`` the
        projected centre, ``e`` the projected axis direction and ``e_perp = (-e_y, e_x)``;
        points beyond the image take the nearest edge pixel.
    depths : (K,) float32, the grasp depths: each centre's camera-frame ``z``, metres.
    """
    from scipy.ndimage import map_coordinates

    _camera(camera)
    D = as_shape(depth, "depth", (camera.height, camera.width))
    C = as_shape(centers, "centers", (None, 3))
    A = as_unit_vectors(axes, "axes", dims=(3,), ndim=2)
    check_same_length(centers=C, axes=A)
    size = as_count(size, "size", minimum=1, maximum=512)
    scale = as_positive(scale, "scale")
    if len(C) == 0:
        return np.zeros((0, size, size), np.float32), np.zeros(0, np.float32)
    Pc, p0, e = _grasp_geometry(camera, C, A, object_pose)
    z = Pc[:, 2]
    offsets = np.arange(size, dtype=float) - (size - 1) / 2
    b, a = np.meshgrid(offsets, offsets, indexing="ij")  # b: row offset, a: column offset
    s = (scale / z)[:, None, None]
    ex, ey = e[:, 0, None, None], e[:, 1, None, None]
    px = p0[:, 0, None, None] + s * (a * ex - b * ey)
    py = p0[:, 1, None, None] + s * (a * ey + b * ex)
    u, v = camera.fx * px + camera.cx, camera.fy * py + camera.cy
    values = map_coordinates(D, [v.ravel(), u.ravel()], order=1, mode="nearest").reshape(u.shape)
    return (values - z[:, None, None]).astype(np.float32), z.astype(np.float32)


def grasp_crop(depth, camera: Camera, center, axis, size: int = CROP_SIZE, scale: float = CROP_SCALE,
               object_pose=None) -> np.ndarray:
    """One grasp's aligned crop (size, size), depths relative to the grasp depth (see :func:`grasp_crops`).

    Examples
    --------
    A flat table 0.5 m below the camera and a grasp centre 2 cm above it: every crop pixel sees
    the table 2 cm beyond the grasp depth.

    >>> cam = Camera.overhead(height=0.5, size=64)
    >>> D = np.full((64, 64), 0.5)
    >>> crop = grasp_crop(D, cam, [0.0, 0.0, 0.02], [1.0, 0.0, 0.0], size=9)
    >>> crop.shape, round(float(crop[4, 4]), 6)
    ((9, 9), 0.02)
    """
    c = as_shape(center, "center", (3,))[None]
    a = as_unit_vectors(axis, "axis", dims=(3,), ndim=1)[None]
    return grasp_crops(depth, camera, c, a, size, scale, object_pose)[0][0]


def default_camera(mesh, object_pose=None) -> Camera:
    """:meth:`Camera.overhead` (0.5 m up, 1 mm pixels on the table, 160 x 160) above the centre of the
    footprint of ``mesh`` at ``object_pose``: the course's objects (up to 12 cm across) fit in its 16 cm view."""
    X = _pose(object_pose)
    corners = np.array(np.meshgrid(*np.asarray(_mesh(mesh).bounds, float).T)).reshape(3, -1).T @ X[:3, :3].T + X[:3, 3]
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    return Camera.overhead(xy=(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])))


def object_features(mesh, centers, axes, camera: Camera | None = None, object_pose=None, size: int = CROP_SIZE,
                    scale: float = CROP_SCALE) -> dict:
    """Render ``mesh`` once and crop every grasp: ``{"crop": (K, size, size), "depth": (K,), "image": (H, W)}``.

    ``camera`` defaults to :func:`default_camera`. Centres and axes in the object frame (metres), as the dataset's
    ``center`` and ``axis`` columns.
    """
    X = _pose(object_pose)
    camera = default_camera(mesh, X) if camera is None else _camera(camera)
    image = render_depth(mesh, camera, X)
    crops, depths = grasp_crops(image, camera, centers, axes, size, scale, X)
    return {"crop": crops, "depth": depths, "image": image}


def dataset_features(columns: dict, specs, camera: Camera | None = None, size: int = CROP_SIZE,
                     scale: float = CROP_SCALE) -> dict:
    """Crops and grasp depths for every row of a grasp dataset (``gradelib.grasp_dataset.load_dataset``).

    ``columns`` needs ``object_id`` (G,), ``center`` (G, 3) and ``axis`` (G, 3) (object frame);
    ``specs`` are the dataset's ``ObjectSpec`` objects, whose ``mesh()`` stands on the table.
    Each object is rendered once. Returns ``{"crop": (G, size, size), "depth": (G,)}`` in row order.
    """
    if not isinstance(columns, dict) or not {"object_id", "center", "axis"} <= set(columns):
        raise ArgumentTypeError("columns must be a dict with 'object_id' (G,), 'center' (G, 3) and 'axis' (G, 3), as "
                                f"gradelib.grasp_dataset.load_dataset returns it; got {type(columns).__name__}"
                                + (f" with keys {sorted(map(str, columns))[:8]}" if isinstance(columns, dict) else ""))
    ids = _ids(columns["object_id"], "columns['object_id']")
    C = as_shape(columns["center"], "columns['center']", (len(ids), 3))
    A = as_shape(columns["axis"], "columns['axis']", (len(ids), 3))
    if isinstance(specs, (str, bytes, dict)) or not hasattr(specs, "__iter__"):
        raise ArgumentTypeError(f"specs must be a list of ObjectSpec (gradelib.grasp_dataset.load_dataset), got {type(specs).__name__}")
    specs = list(specs)
    if not all(hasattr(s, "object_id") and callable(getattr(s, "mesh", None)) for s in specs):
        raise ArgumentTypeError("specs must be a list of ObjectSpec (each with object_id and mesh()), got "
                                f"{sorted({type(s).__name__ for s in specs})}")
    if camera is not None:
        _camera(camera)
    size, scale = as_count(size, "size", minimum=1, maximum=512), as_positive(scale, "scale")
    by_id = {int(s.object_id): s for s in specs}
    missing = sorted(set(int(i) for i in np.unique(ids)) - set(by_id))
    if missing:
        raise ValueError(f"specs has no object with object_id {missing[:5]} (columns['object_id'])")
    crops = np.zeros((len(ids), size, size), np.float32)
    depths = np.zeros(len(ids), np.float32)
    for oid in np.unique(ids):
        rows = np.flatnonzero(ids == oid)
        f = object_features(by_id[int(oid)].mesh(), C[rows], A[rows], camera, None, size, scale)
        crops[rows], depths[rows] = f["crop"], f["depth"]
    return {"crop": crops, "depth": depths}


# ----------------------------------------------------------------------------- labels and splits
def _ids(x, name) -> np.ndarray:
    """Integer ids (G,) (object ids): integer arrays, or floats with integral values, any shape, flattened."""
    return as_integers(x, name).ravel()


def robust_label(robust_fc, threshold: float = ROBUST_THRESHOLD) -> np.ndarray:
    """Boolean labels ``robust_fc >= threshold`` (see :data:`ROBUST_THRESHOLD` for the choice)."""
    p = as_float_array(robust_fc, "robust_fc").ravel()
    if np.any((p < 0) | (p > 1)):
        raise ValueError("robust_fc must hold probabilities in [0, 1]")
    return p >= as_probability(threshold, "threshold")


def lift_label(lift, threshold: float = LIFT_THRESHOLD) -> np.ndarray:
    """Boolean labels ``lift >= threshold`` from the simulated lift rate (successes / repeats)."""
    r = as_float_array(lift, "lift").ravel()
    if np.any((r < 0) | (r > 1)):
        raise ValueError("lift must hold rates in [0, 1]")
    return r >= as_probability(threshold, "threshold")


def split_by_object(object_id, fraction: float = 0.25, seed: int = 0):
    """Row indices ``(train, test)`` with ``fraction`` of the OBJECTS (not grasps) held out.

    Grasps on one object share its shape, so a split by grasp would test on shapes the network
    has seen. The held-out objects are ``round(fraction * n)`` of the ``n`` distinct ids, at least
    one and at most ``n - 1``, drawn with ``numpy.random.default_rng(seed)``; indices are sorted.

    Examples
    --------
    >>> train, test = split_by_object([0, 0, 1, 1, 2, 2, 3, 3], 0.25, seed=0)
    >>> len(train), len(test), sorted(set([0, 0, 1, 1, 2, 2, 3, 3][i] for i in test))
    (6, 2, [3])
    """
    ids = _ids(object_id, "object_id")
    if ids.size == 0:
        raise ValueError("object_id must not be empty")
    fraction = as_probability(fraction, "fraction")
    seed = as_count(seed, "seed")
    objects = np.unique(ids)
    if len(objects) < 2:
        raise ValueError(f"object_id must hold at least two objects to split by object, got {len(objects)}")
    k = int(np.clip(round(fraction * len(objects)), 1, len(objects) - 1))
    held = np.random.default_rng(seed).choice(objects, size=k, replace=False)
    test = np.isin(ids, held)
    return np.flatnonzero(~test), np.flatnonzero(test)


def kind_family(kind: str) -> str:
    """The shape family of an object kind: a lab scan belongs to the family it scans (``"lab_pawn"`` -> ``"pawn"``)."""
    if not isinstance(kind, str) or not kind:
        raise ArgumentTypeError(f"kind must be an object kind name (str), got {type(kind).__name__}")
    return kind[len("lab_"):] if kind.startswith("lab_") else kind


def split_by_kind(object_id, specs, held_out):
    """Row indices ``(train, test)`` with whole object KINDS held out: a stricter test than :func:`split_by_object`.

    The course's datasets (:func:`gradelib.grasp_dataset.make_objects`) cycle through six procedural kinds
    with randomised dimensions, so a held-out object of :func:`split_by_object` is a rescaled copy
    of kinds the network trained on. Here every object whose family (:func:`kind_family`: a lab scan
    counts as the kind it scans) is in ``held_out`` is tested, every other one trains.

    Parameters
    ----------
    object_id : (G,) integer object id per grasp (the dataset's ``object_id`` column).
    specs : the dataset's ``ObjectSpec`` list (each with ``object_id`` and ``kind``).
    held_out : a kind name or a sequence of them (families: ``"pawn"`` holds out ``"lab_pawn"`` too).

    Returns sorted ``(train, test)`` row indices; both must be non-empty (``ValueError`` otherwise).
    Taught in lesson 12 (section 8, and ``benchmarks/gqcnn_kinds.py``: each kind held out in turn).

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> specs = [S(object_id=0, kind="box"), S(object_id=1, kind="pawn"), S(object_id=2, kind="lab_pawn")]
    >>> train, test = split_by_kind([0, 0, 1, 2, 2], specs, "pawn")
    >>> train.tolist(), test.tolist()
    ([0, 1], [2, 3, 4])
    """
    ids = _ids(object_id, "object_id")
    if ids.size == 0:
        raise ValueError("object_id must not be empty")
    if isinstance(specs, (str, bytes, dict)) or not hasattr(specs, "__iter__"):
        raise ArgumentTypeError(f"specs must be a list of ObjectSpec (gradelib.grasp_dataset.load_dataset), got {type(specs).__name__}")
    specs = list(specs)
    if not all(hasattr(s, "object_id") and isinstance(getattr(s, "kind", None), str) for s in specs):
        raise ArgumentTypeError("specs must be a list of ObjectSpec (each with object_id and kind)")
    held = (held_out,) if isinstance(held_out, str) else held_out
    if not isinstance(held, (list, tuple)) or not held or not all(isinstance(k, str) for k in held):
        raise ArgumentTypeError(f"held_out must be a kind name or a non-empty sequence of them, got {held_out!r:.40}")
    family = {int(s.object_id): kind_family(s.kind) for s in specs}
    missing = sorted(set(int(i) for i in np.unique(ids)) - set(family))
    if missing:
        raise ValueError(f"specs has no object with object_id {missing[:5]} (object_id)")
    known = set(family.values())
    unknown = sorted({kind_family(k) for k in held} - known)
    if unknown:
        raise ValueError(f"held_out names kinds that are not in the dataset: {unknown} (kinds: {sorted(known)})")
    test = np.isin(np.array([family[int(i)] for i in ids]), [kind_family(k) for k in held])
    if test.all():
        raise ValueError("held_out holds out every kind: nothing is left to train on")
    return np.flatnonzero(~test), np.flatnonzero(test)


# ----------------------------------------------------------------------------- the network
@lru_cache(maxsize=None)
def _keras():
    from .physics import quiet_tensorflow

    quiet_tensorflow()
    import absl.logging

    absl.logging.set_verbosity(absl.logging.ERROR)
    import keras
    import tensorflow as tf

    tf.get_logger().setLevel("ERROR")
    return keras, tf


def build_gqcnn(size: int = CROP_SIZE, crop_scale: float = 0.01, depth_mean: float = 0.45, depth_scale: float = 0.05,
                filters=(16, 32), hidden: int = 64, seed: int = 0):
    """A small GQ-CNN: inputs ``crop`` (size, size, 1) and ``depth`` (1,), output ``quality`` (sigmoid).

    The crop (metres relative to the grasp depth) is divided by ``crop_scale`` and the grasp depth
    standardised as ``(depth - depth_mean) / depth_scale`` inside the model, so it takes raw
    features. Image stream: two 'same' convolutions (5x5 and 3x3, ReLU) each followed by 2x2 max
    pooling, then a dense layer; depth stream: one dense layer; the two concatenated, a dense
    layer and one sigmoid unit (Dex-Net 2.0's GQ-CNN, much smaller: ours trains on thousands of
    grasps, theirs on 6.7 million). Weights are initialised from ``seed``.

    Examples
    --------
    >>> model = build_gqcnn(size=16, filters=(4, 4), hidden=8)
    >>> sorted((t.name, tuple(t.shape)) for t in model.inputs), tuple(model.output.shape)
    ([('crop', (None, 16, 16, 1)), ('depth', (None, 1))], (None, 1))
    """
    size = as_count(size, "size", minimum=4, maximum=512)
    crop_scale, depth_scale = as_positive(crop_scale, "crop_scale"), as_positive(depth_scale, "depth_scale")
    depth_mean = as_real_scalar(depth_mean, "depth_mean")
    if isinstance(filters, (str, bytes)) or not isinstance(filters, (tuple, list, np.ndarray)) \
            or np.ndim(filters) != 1 or not 1 <= len(filters) <= 2:
        raise ArgumentTypeError(f"filters must be a tuple of one or two channel counts (one per convolution), got {filters!r:.40}")
    filters = tuple(as_count(f, "filters", minimum=1, maximum=4096) for f in filters)
    hidden, seed = as_count(hidden, "hidden", minimum=1), as_count(seed, "seed")
    keras, _ = _keras()
    keras.utils.set_random_seed(seed)
    crop = keras.Input((size, size, 1), name="crop")
    depth = keras.Input((1,), name="depth")
    x = keras.layers.Rescaling(1.0 / crop_scale)(crop)
    for k, (f, kernel) in enumerate(zip(filters, (5, 3))):
        x = keras.layers.Conv2D(f, kernel, padding="same", activation="relu", name=f"conv{k + 1}")(x)
        x = keras.layers.MaxPooling2D(2)(x)
    x = keras.layers.Dense(hidden, activation="relu", name="image_fc")(keras.layers.Flatten()(x))
    z = keras.layers.Rescaling(1.0 / depth_scale, offset=-depth_mean / depth_scale)(depth)
    z = keras.layers.Dense(16, activation="relu", name="depth_fc")(z)
    h = keras.layers.Dense(hidden, activation="relu", name="joint_fc")(keras.layers.Concatenate()([x, z]))
    out = keras.layers.Dense(1, activation="sigmoid", name="quality")(h)
    return keras.Model({"crop": crop, "depth": depth}, out, name="gqcnn")


def _inputs(crops, depths):
    X = as_float_array(crops, "crops")
    if X.ndim == 4 and X.shape[-1] == 1:
        X = X[..., 0]
    if X.ndim != 3 or X.shape[1] != X.shape[2]:
        raise ValueError(f"crops must have shape (N, size, size), got {X.shape}")
    z = as_float_array(depths, "depths").ravel()
    check_same_length(crops=X, depths=z)
    return {"crop": X[..., None].astype(np.float32), "depth": z[:, None].astype(np.float32)}


def _features(features, name):
    if not isinstance(features, dict) or not {"crop", "depth"} <= set(features):
        raise ValueError(f"{name} must be a dict with 'crop' (N, size, size) and 'depth' (N,), as grasp_crops and "
                         "dataset_features return them")
    try:
        return _inputs(features["crop"], features["depth"])
    except ArgumentTypeError as exc:
        raise ArgumentTypeError(f"{name}: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _binary(labels, name, n):
    y = np.asarray(labels).ravel()
    if y.shape != (n,) or not np.isin(y, (0, 1)).all():
        raise ValueError(f"{name} must be {n} booleans or 0/1, one per score")
    return y.astype(bool)


def train_gqcnn(features: dict, labels, epochs: int = 20, batch_size: int = 64, learning_rate: float = 2e-3,
                seed: int = 0, augment: bool = True, balance: bool = True, validation=None, **build_kwargs):
    """Train a :func:`build_gqcnn` network on ``features`` (``{"crop": (N, s, s), "depth": (N,)}``).

    Deterministic for a ``seed`` (Keras' seeds and TensorFlow's op determinism), quiet (no
    progress bar, TensorFlow's logs silenced). The depth standardisation is taken from the
    training depths. ``augment`` adds every crop turned by 180 degrees with the same label: the
    same grasp with its jaws swapped (a parallel-jaw gripper is symmetric), so the label is exact.
    ``balance`` weights each class by ``N / (2 N_class)`` so a rare class is not ignored.
    ``validation``: optional ``(features, labels)``. Adam, binary cross-entropy.

    Returns ``(model, history)``; ``history`` is Keras' dict of per-epoch lists (``loss``, ...).

    Examples
    --------
    Crops with a ridge across the middle are good grasps, flat ones are not:

    >>> crops = np.zeros((16, 8, 8), np.float32)
    >>> crops[::2, 3:5, :] = -0.02
    >>> labels = np.arange(16) % 2 == 0
    >>> model, history = train_gqcnn({"crop": crops, "depth": np.full(16, 0.45)}, labels, epochs=10, batch_size=8,
    ...                              filters=(4, 4), hidden=8, learning_rate=1e-2)
    >>> s = score_grasps(model, crops, np.full(16, 0.45))
    >>> bool(s[labels].min() > s[~labels].max()), len(history["loss"])
    (True, 10)
    """
    x = _features(features, "features")
    y = _binary(labels, "labels", len(x["depth"])).astype(np.float32)
    epochs, batch_size = as_count(epochs, "epochs", minimum=1), as_count(batch_size, "batch_size", minimum=1)
    augment, balance = as_bool(augment, "augment"), as_bool(balance, "balance")
    learning_rate = as_positive(learning_rate, "learning_rate")
    val = None
    if validation is not None:
        if not isinstance(validation, (tuple, list)) or len(validation) != 2:
            raise ArgumentTypeError(f"validation must be None or a pair (features, labels), got {type(validation).__name__}")
        vx = _features(validation[0], "validation[0]")
        val = (vx, _binary(validation[1], "validation[1]", len(vx["depth"])).astype(np.float32).reshape(-1, 1))
    keras, tf = _keras()
    z = x["depth"].ravel()
    build = {"size": x["crop"].shape[1], "depth_mean": float(z.mean()), "depth_scale": max(float(z.std()), 1e-3),
             "seed": seed, **build_kwargs}
    model = build_gqcnn(**build)
    if augment:
        x = {"crop": np.concatenate([x["crop"], x["crop"][:, ::-1, ::-1]]), "depth": np.concatenate([x["depth"], x["depth"]])}
        y = np.concatenate([y, y])
    weights = None
    if balance and 0 < y.sum() < len(y):
        w = {1.0: len(y) / (2 * y.sum()), 0.0: len(y) / (2 * (len(y) - y.sum()))}
        weights = np.where(y == 1, w[1.0], w[0.0]).astype(np.float32)
    keras.utils.set_random_seed(seed)
    try:
        tf.config.experimental.enable_op_determinism()
    except Exception:  # already enabled
        pass
    model.compile(optimizer=keras.optimizers.Adam(learning_rate), loss="binary_crossentropy", metrics=["accuracy"])
    history = model.fit(x, y[:, None], sample_weight=weights, validation_data=val, epochs=epochs,
                        batch_size=batch_size, shuffle=True, verbose=0)
    return model, history.history


def _model_size(model) -> int:
    """Crop side the model takes (its input named ``crop``), or ``TypeError`` naming ``model``."""
    shapes = {getattr(t, "name", None): tuple(getattr(t, "shape", ())) for t in getattr(model, "inputs", None) or ()}
    if not callable(model) or "crop" not in shapes or len(shapes["crop"]) != 4:
        raise ArgumentTypeError(f"model must be a Keras model from build_gqcnn or train_gqcnn, got {type(model).__name__}")
    return int(shapes["crop"][1])


def score_grasps(model, crops, depths) -> np.ndarray:
    """Predicted grasp quality in [0, 1] (K,) for crops (K, size, size) and grasp depths (K,) in metres."""
    x = _inputs(crops, depths)
    size = _model_size(model)
    if x["crop"].shape[1] != size:
        raise ValueError(f"crops must be {size} x {size} pixels for this model, got {x['crop'].shape[1]} x {x['crop'].shape[2]}")
    if len(x["depth"]) == 0:
        return np.zeros(0)
    # the model called directly, in batches: Keras' predict() builds a data pipeline per call (about
    # 0.1-0.3 s), which would dominate when a planner scores a few dozen candidates
    out = [np.asarray(model({k: v[i:i + 1024] for k, v in x.items()}, training=False), float).ravel()
           for i in range(0, len(x["depth"]), 1024)]
    return np.concatenate(out)


# ----------------------------------------------------------------------------- evaluation
def accuracy(scores, labels, groups=None, threshold: float = 0.5, resamples: int = 2000, seed: int = 0) -> dict:
    """Classification accuracy of ``scores >= threshold`` with a 95% bootstrap interval over ``groups``.

    Resample whole groups (objects: grasps on one object are not independent):
    :func:`gradelib.stats.bootstrap_mean` of the correct predictions. Also returns the
    majority-class accuracy on the same rows (what a constant guess scores). Returns
    ``{"accuracy", "ci": (low, high), "majority"}``.
    """
    from . import stats

    s = as_float_array(scores, "scores").ravel()
    check_same_length(scores=s, labels=np.asarray(labels).ravel())
    y = _binary(labels, "labels", len(s))
    g = np.arange(len(s)) if groups is None else stats._common._ids(groups, "groups", s.shape)
    seed, resamples = as_count(seed, "seed"), as_count(resamples, "resamples", minimum=1)
    correct = (s >= as_probability(threshold, "threshold")) == y
    boot = stats.bootstrap_mean(correct.astype(float), g, resamples, seed)
    return {"accuracy": float(correct.mean()), "ci": boot["ci"], "majority": float(max(y.mean(), 1 - y.mean()))}


def heldout_scores(scores: dict, labels, object_id, resamples: int = 2000, seed: int = 0) -> dict:
    """ROC AUC with a 95% bootstrap interval over OBJECTS for each named score on the same rows.

    ``scores``: ``{name: (G,) values, higher = better}`` (negate lower-is-better metrics first);
    returns ``{name: stats.bootstrap_auc(...)}`` (:func:`gradelib.stats.bootstrap_auc`), each resampling whole objects.
    """
    from . import stats

    if not isinstance(scores, dict) or not scores:
        raise ArgumentTypeError(f"scores must be a non-empty dict {{name: (G,) values}}, got {type(scores).__name__}")
    values = {name: as_float_array(v, f"scores[{name!r}]").ravel() for name, v in scores.items()}
    out = {}
    for name, v in values.items():
        ids = stats._common._ids(object_id, "object_id", v.shape)  # checked here so that the error names object_id, not groups
        out[name] = stats.bootstrap_auc(v, labels, groups=ids, resamples=resamples, seed=seed)
    return out
