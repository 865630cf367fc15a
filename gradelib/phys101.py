"""Physics 101 ramp data: the real course layout, and the course's own synthetic ramp scenes.

Taught in lesson ``05_learning_intuitive_physics``. No TensorFlow here (numpy and Pillow only).

Three sources of (image, angle, acceleration) examples:

* :func:`load_course_layout` reads the homework's layout: videos keyed as
  ``phys101/scenarios/ramp/<object>/<angle>_<surface>/<trial>/Camera_1.mp4``, their first frames
  as ``frames/<that path with / replaced by - and .mp4 by .jpg>``, and labels in an
  ``accelerations.log`` of ``<path>\\t<acceleration>`` lines (pixels/frame^2).
* :func:`generate_synthetic` renders ramp scenes deterministically from a seed: 15 materials as
  in Physics 101 (the material is the object-name prefix), several objects each, labels from
  ``a = g max(0, sin(theta) - mu cos(theta))`` with known per-material ``mu`` (every material
  slides at 20 degrees) and Gaussian noise of known size on sliding clips. The default dataset
  is committed as ``data/phys101_synthetic.npz`` (``python -m gradelib.phys101``).
* :func:`real_label_dataset` keeps the objects, angles and measured accelerations of a real
  ``accelerations.log`` and renders each clip's image synthetically from its object, so learning
  carries the real label noise without the videos.

Angles are degrees in paths and radians in arrays (``theta``); accelerations are m/s^2 for the
synthetic data and pixels/frame^2 for the real labels.
"""

from __future__ import annotations

import os
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .shipped_data import DATA_ENV, data_dir
from .validation import (ArgumentTypeError, as_bool, as_choice, as_count, as_float_array, as_nonnegative, as_positive,
                         as_real_scalar, check_work)

__all__ = [
    "MATERIALS",
    "RampData",
    "parse_clip_path",
    "read_accelerations_log",
    "frame_path",
    "load_course_layout",
    "generate_synthetic",
    "real_label_dataset",
    "homework_split",
    "render_scene",
    "DEFAULT_DATA",
    "constant_predictions",
    "linear_predictions",
    "constant_floors",
    "noise_floor",
]

MATERIALS = (
    "cardboard", "dough", "foam", "h_rubber", "h_wood", "m_coin", "m_pole", "p_block",
    "p_doll", "p_ring", "p_toy", "porcelain", "rubber", "w_block", "w_pole",
)
"""The 15 Physics 101 materials (object-name prefixes of the ramp scenario)."""

DEFAULT_DATA = data_dir() / "phys101_synthetic.npz"
"""The committed synthetic dataset: in :func:`gradelib.shipped_data.data_dir` (the repository's ``data/``,
or the folder named by ``$GRADELIB_DATA`` for an installed gradelib), resolved at import."""

_PATH = re.compile(r"^phys101/scenarios/ramp/(?P<object>[a-z_]+_\d+)/(?P<angle>\d+)_(?P<surface>\d+)/(?P<trial>\d+)/Camera_1\.mp4$")


@dataclass
class RampData:
    """A set of ramp clips: arrays of equal length N.

    Attributes: ``images`` (N, H, W, 3) uint8; ``theta`` (N,) radians; ``accel`` (N,) labels;
    ``material`` (N,) int index into :data:`MATERIALS`; ``object`` (N,) int object id;
    ``trial`` (N,) int; ``units`` of ``accel``; ``info`` free-form metadata (ground truth).

    The constructor checks the kinds and the common length N (``ValueError``/``TypeError``
    naming the field); the arrays are kept as given (no copy, dtypes unchanged).
    """

    images: np.ndarray
    theta: np.ndarray
    accel: np.ndarray
    material: np.ndarray
    object: np.ndarray
    trial: np.ndarray
    units: str = "m/s^2"
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        images = np.asarray(self.images)
        if images.ndim != 4 or images.shape[-1] != 3 or images.dtype.kind not in "uif":
            raise ValueError(f"images must be an (N, H, W, 3) array of pixel values, got shape {images.shape} of dtype {images.dtype}")
        for name in ("theta", "accel"):
            if as_float_array(getattr(self, name), name).ndim != 1:
                raise ValueError(f"{name} must be a 1-D array, got shape {np.shape(getattr(self, name))}")
        for name in ("material", "object", "trial"):
            arr = np.asarray(getattr(self, name))
            if arr.ndim != 1 or (arr.size and arr.dtype.kind not in "iu"):
                raise ArgumentTypeError(f"{name} must be a 1-D array of integers, got shape {arr.shape} of dtype {arr.dtype}")
        lengths = {name: len(getattr(self, name)) for name in ("images", "theta", "accel", "material", "object", "trial")}
        if len(set(lengths.values())) > 1:
            raise ValueError("images, theta, accel, material, object and trial must have the same length, got "
                             + ", ".join(f"{k} {n}" for k, n in lengths.items()))
        if not isinstance(self.units, str):
            raise ArgumentTypeError(f"units must be a string, got {type(self.units).__name__}")
        if not isinstance(self.info, dict):
            raise ArgumentTypeError(f"info must be a dict, got {type(self.info).__name__}")

    def __len__(self) -> int:
        return len(self.accel)

    def subset(self, index) -> "RampData":
        index = np.asarray(index)
        return RampData(self.images[index], self.theta[index], self.accel[index], self.material[index],
                        self.object[index], self.trial[index], self.units, self.info)

    def angle_deg(self) -> np.ndarray:
        return np.round(np.rad2deg(self.theta)).astype(int)


def _as_clip_path(path, name: str = "path") -> str:
    if isinstance(path, os.PathLike):
        path = Path(path).as_posix()
    if not isinstance(path, str):
        raise ArgumentTypeError(f"{name} must be a string (a clip path), got {type(path).__name__}")
    return path


def _as_file_path(path, name: str = "path") -> Path:
    if not isinstance(path, (str, os.PathLike)) or (isinstance(path, str) and not path.strip()):
        shown = "an empty string" if isinstance(path, str) else type(path).__name__
        raise ArgumentTypeError(f"{name} must be a file path (str or os.PathLike), got {shown}")
    return Path(path)


def _require_ramp_data(data, name: str) -> "RampData":
    if not isinstance(data, RampData):
        raise ArgumentTypeError(f"{name} must be a RampData (see phys101.load or generate_synthetic), got {type(data).__name__}")
    return data


def _require_nonempty(data, name: str) -> "RampData":
    if len(_require_ramp_data(data, name)) == 0:
        raise ValueError(f"{name} must hold at least one clip, got none")
    return data


def parse_clip_path(path: str) -> dict:
    """Fields of a clip path: object, material, angle (deg), surface, trial.

    ``path`` is a string (or ``os.PathLike``); anything else raises ``TypeError`` naming it.

    Examples
    --------
    >>> parse_clip_path("phys101/scenarios/ramp/p_block_03/20_01/02/Camera_1.mp4")["material"]
    'p_block'
    """
    path = _as_clip_path(path)
    m = _PATH.match(path.strip())
    if not m:
        raise ValueError(f"path must look like phys101/scenarios/ramp/<object>/<angle>_<surface>/<trial>/Camera_1.mp4, got {path!r}")
    obj = m["object"]
    material = obj.rsplit("_", 1)[0]
    if material not in MATERIALS:
        raise ValueError(f"unknown material {material!r} in path {path!r}")
    return {"object": obj, "material": material, "angle": int(m["angle"]), "surface": int(m["surface"]), "trial": int(m["trial"])}


def _read_text_lines(path: Path) -> list[str]:
    """The lines of a UTF-8 text file (a UTF-8 byte-order mark is allowed); a file in another
    encoding (UTF-16, Latin-1) raises ``ValueError`` naming the file and the line of the first
    byte that is not UTF-8."""
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ValueError(f"{path}, line {line}: not UTF-8 text (byte {raw[exc.start]:#04x} at offset {exc.start}); "
                         "save the log as UTF-8 (a UTF-16 or Latin-1 file must be converted)") from None
    return text.splitlines()


def read_accelerations_log(path) -> list[tuple[str, float]]:
    """``(clip path, acceleration)`` pairs of an ``accelerations.log``; errors name the file and line.

    The log is UTF-8 text of ``<clip path>\t<acceleration>`` lines (blank lines skipped).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        Naming the file (and the line): not UTF-8 text, a malformed line, a non-finite
        acceleration, or no clip at all.
    TypeError
        ``path`` is not a path.
    """
    path = _as_file_path(path)
    if not path.is_file():
        raise FileNotFoundError(f"accelerations log not found: {path}")
    pairs = []
    for number, line in enumerate(_read_text_lines(path), start=1):
        if not line.strip():
            continue
        parts = line.split("\t")
        try:
            clip, value = parts[0], float(parts[1])
            parse_clip_path(clip)
        except (IndexError, ValueError) as exc:
            raise ValueError(f"{path}, line {number}: expected '<clip path>\\t<acceleration>' ({exc})") from None
        if not np.isfinite(value):
            raise ValueError(f"{path}, line {number}: acceleration must be finite, got {value}")
        pairs.append((clip, value))
    if not pairs:
        raise ValueError(f"{path}: no '<clip path>\t<acceleration>' line in the accelerations log (empty file?)")
    return pairs


def frame_path(clip: str) -> str:
    """The homework's first-frame file name of a clip path.

    Examples
    --------
    >>> frame_path("phys101/scenarios/ramp/foam_01/10_01/01/Camera_1.mp4")
    'frames/phys101-scenarios-ramp-foam_01-10_01-01-Camera_1.jpg'
    """
    clip = _as_clip_path(clip, "clip")
    return "frames/" + clip.replace("/", "-").replace(".mp4", ".jpg")


def _object_ids(objects) -> dict:
    return {name: i for i, name in enumerate(sorted(set(objects)))}


def load_course_layout(root, surface: int = 1, size: int = 64, log_name: str = "accelerations.log") -> RampData:
    """Load the homework's folder layout (``root/accelerations.log`` and ``root/frames/``).

    Parameters
    ----------
    root : path
        Folder holding the log and the ``frames`` folder.
    surface : int
        Ramp surface to keep (1 or 2).
    size : int
        Images are resized to ``size x size`` RGB.

    Raises
    ------
    FileNotFoundError, ValueError
        Naming the missing or unreadable file.
    """
    from PIL import Image, UnidentifiedImageError

    root = _as_file_path(root, "root")
    if as_count(surface, "surface") not in (1, 2):
        raise ValueError(f"surface must be 1 or 2, got {surface!r}")
    size = as_count(size, "size", minimum=1, maximum=4096)
    if not isinstance(log_name, str) or not log_name:
        raise ArgumentTypeError(f"log_name must be a file name (a non-empty string), got {log_name!r:.40}")
    pairs = [(c, a) for c, a in read_accelerations_log(root / log_name) if parse_clip_path(c)["surface"] == surface]
    if not pairs:
        raise ValueError(f"{root / log_name} has no clips on surface {surface}")
    ids = _object_ids(parse_clip_path(c)["object"] for c, _ in pairs)
    images, rows = [], []
    for clip, accel in pairs:
        f = root / frame_path(clip)
        if not f.is_file():
            raise FileNotFoundError(f"first frame missing for {clip}: {f}")
        try:
            with Image.open(f) as im:
                images.append(np.asarray(im.convert("RGB").resize((size, size)), dtype=np.uint8))
        except (UnidentifiedImageError, OSError) as exc:
            raise ValueError(f"corrupt image file {f}: {exc}") from None
        fields = parse_clip_path(clip)
        rows.append((np.deg2rad(fields["angle"]), accel, MATERIALS.index(fields["material"]), ids[fields["object"]], fields["trial"]))
    theta, accel, material, obj, trial = (np.array(col) for col in zip(*rows))
    return RampData(np.stack(images), theta.astype(np.float32), accel.astype(np.float32), material, obj, trial,
                    units="pixels/frame^2", info={"objects": sorted(ids, key=ids.get), "surface": surface})


def homework_split(data: RampData, batch_size: int = 32, val_batches: int = 4, seed: int = 0):
    """The homework's split: shuffle with a fixed seed, the first batches are validation.

    Returns ``(train, val)``.
    """
    _require_ramp_data(data, "data")
    batch_size, val_batches = as_count(batch_size, "batch_size", minimum=1), as_count(val_batches, "val_batches")
    seed = as_count(seed, "seed")
    if len(data) < 2:
        raise ValueError(f"data must hold at least 2 clips to split, got {len(data)}")
    order = np.random.default_rng(seed).permutation(len(data))
    n_val = min(batch_size * val_batches, len(data) // 2)
    return data.subset(order[n_val:]), data.subset(order[:n_val])


# ----------------------------------------------------------------------------- rendering
_SHAPES = ("box", "disc", "ring", "pole", "blob")


def _material_style(material: int):
    """Shape, base colour (RGB 0-1) and texture frequency of a material: fixed by its index."""
    hue = (material * 0.618034) % 1.0
    import colorsys

    colour = np.array(colorsys.hsv_to_rgb(hue, 0.55 + 0.3 * (material % 3) / 2, 0.75 + 0.2 * (material % 2)))
    return _SHAPES[material % len(_SHAPES)], colour, 0.4 + 0.25 * (material % 4)


def render_scene(theta: float, material: int, object_id: int, rng: np.random.Generator, size: int = 64) -> np.ndarray:
    """One ramp scene as a (size, size, 3) uint8 image.

    The incline is drawn at ``theta`` (radians); the object's shape, colour and texture come from
    its material, its size, tint and texture phase from ``object_id``; pose along the ramp,
    lighting, background and pixel noise are nuisances drawn from ``rng``.
    """
    theta = as_real_scalar(theta, "theta")
    if not 0 <= theta < np.pi / 2:
        raise ValueError(f"theta must be an incline angle in radians, in [0, pi/2), got {theta:g}")
    material = as_count(material, "material", maximum=len(MATERIALS) - 1)
    object_id = as_count(object_id, "object_id")
    if not isinstance(rng, np.random.Generator):
        raise ArgumentTypeError(f"rng must be a numpy Generator (np.random.default_rng(seed)), got {type(rng).__name__}")
    size = as_count(size, "size", minimum=1, maximum=4096)
    shape, colour, freq = _material_style(material)
    obj_rng = np.random.default_rng(1000 + 37 * object_id + material)  # fixed per object
    scale = obj_rng.uniform(0.8, 1.2)
    tint = obj_rng.uniform(-0.05, 0.05, 3)
    phase = obj_rng.uniform(0, 2 * np.pi)
    yy, xx = np.mgrid[0:size, 0:size].astype(float) / size
    y = 1.0 - yy  # y up
    top, bottom = rng.uniform(0.5, 1.0, 3), rng.uniform(0.3, 0.8, 3)
    img = bottom * (1 - y[..., None]) + top * y[..., None]
    x0, y0 = rng.uniform(0.02, 0.12), rng.uniform(0.08, 0.18)  # foot of the ramp
    c, s = np.cos(theta), np.sin(theta)
    u = (xx - x0) * c + (y - y0) * s  # along the slope
    v = -(xx - x0) * s + (y - y0) * c  # normal to the slope, positive above it
    ramp_colour = np.array([0.45, 0.38, 0.3]) + rng.uniform(-0.05, 0.05, 3)
    img = np.where((v < 0)[..., None], ramp_colour, img)
    u0 = rng.uniform(0.3, 0.65)
    half = 0.15 * scale
    if shape == "box":
        mask = (np.abs(u - u0) < half) & (v >= 0) & (v < 1.4 * half)
    elif shape == "disc":
        mask = (u - u0) ** 2 + (v - half) ** 2 < half**2
    elif shape == "ring":
        d2 = (u - u0) ** 2 + (v - half) ** 2
        mask = (d2 < half**2) & (d2 > (0.55 * half) ** 2)
    elif shape == "pole":
        mask = (np.abs(u - u0) < 2.2 * half) & (v >= 0) & (v < 0.6 * half)
    else:
        mask = ((u - u0) / (1.5 * half)) ** 2 + ((v - 0.7 * half) / (0.7 * half)) ** 2 < 1
    texture = 1.0 + 0.18 * np.sin(2 * np.pi * (u * 18 * freq + v * 9 * freq) + phase)
    obj_colour = np.clip(colour + tint, 0, 1)
    img = np.where(mask[..., None], obj_colour * texture[..., None], img)
    img = img * rng.uniform(0.85, 1.15) + rng.normal(0, 0.015, img.shape)
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


def _law(theta, mu, g):
    return g * np.maximum(0.0, np.sin(theta) - mu * np.cos(theta))


def generate_synthetic(seed: int = 0, objects_per_material: int = 4, trials: int = 6, angles=(10, 20),
                       size: int = 64, g: float = 9.81, noise: float = 0.1) -> RampData:
    """Deterministic synthetic ramp clips (see the module docstring).

    Per-material ground-truth friction ``mu`` lies in [0.08, 0.33], below tan(20 deg) = 0.364, so
    every material slides at 20 degrees; those above tan(10 deg) = 0.176 do not slide at 10
    degrees (label exactly 0). Sliding labels get Gaussian noise of standard deviation ``noise``,
    unclipped (a slow slider's measured acceleration can come out slightly negative), so the noise
    is exactly of the stated size.
    ``info`` records ``mu`` per material, ``g`` and ``noise``.
    """
    seed = as_count(seed, "seed")
    objects_per_material = as_count(objects_per_material, "objects_per_material", minimum=1)
    trials = as_count(trials, "trials", minimum=1)
    angles = as_float_array(angles, "angles", allow_empty=False).reshape(-1)
    if np.any((angles <= 0) | (angles >= 90)):
        raise ValueError(f"angles must be incline angles in degrees, in (0, 90), got {angles.tolist()}")
    size = as_count(size, "size", minimum=1, maximum=4096)
    g, noise = as_positive(g, "g"), as_nonnegative(noise, "noise")
    clips = len(MATERIALS) * objects_per_material * len(angles) * trials
    check_work(clips * size * size, "objects_per_material x angles x trials x size^2 (pixels rendered)")
    rng = np.random.default_rng(seed)
    mu_true = np.linspace(0.08, 0.33, len(MATERIALS))[np.random.default_rng(7).permutation(len(MATERIALS))]
    rows, images = [], []
    for m in range(len(MATERIALS)):
        for k in range(objects_per_material):
            obj = m * objects_per_material + k
            for angle in angles:
                th = np.deg2rad(angle)
                for t in range(trials):
                    clean = _law(th, mu_true[m], g)
                    label = clean + (rng.normal(0, noise) if clean > 0 else 0.0)
                    images.append(render_scene(th, m, obj, rng, size))
                    rows.append((th, label, m, obj, t + 1))  # noisy labels of sliding clips may dip below 0
    theta, accel, material, obj, trial = (np.array(col) for col in zip(*rows))
    return RampData(np.stack(images), theta.astype(np.float32), accel.astype(np.float32), material, obj, trial,
                    units="m/s^2", info={"mu": mu_true, "g": g, "noise": noise, "seed": seed})


def real_label_dataset(log_path, surface: int = 1, size: int = 64, seed: int = 0) -> RampData:
    """Real objects, angles and accelerations from ``log_path``, images rendered synthetically.

    Errors of the log name the file and line (:func:`read_accelerations_log`).
    """
    log_path = _as_file_path(log_path, "log_path")
    if as_count(surface, "surface") not in (1, 2):
        raise ValueError(f"surface must be 1 or 2, got {surface!r}")
    size, seed = as_count(size, "size", minimum=1, maximum=4096), as_count(seed, "seed")
    pairs = [(c, a) for c, a in read_accelerations_log(log_path) if parse_clip_path(c)["surface"] == surface]
    if not pairs:
        raise ValueError(f"{log_path} has no clips on surface {surface}")
    ids = _object_ids(parse_clip_path(c)["object"] for c, _ in pairs)
    rng = np.random.default_rng(seed)
    rows, images = [], []
    for clip, accel in pairs:
        f = parse_clip_path(clip)
        th = np.deg2rad(f["angle"])
        m = MATERIALS.index(f["material"])
        images.append(render_scene(th, m, ids[f["object"]], rng, size))
        rows.append((th, accel, m, ids[f["object"]], f["trial"]))
    theta, accel, material, obj, trial = (np.array(col) for col in zip(*rows))
    return RampData(np.stack(images), theta.astype(np.float32), accel.astype(np.float32), material, obj, trial,
                    units="pixels/frame^2", info={"objects": sorted(ids, key=ids.get), "surface": surface, "source": str(log_path)})


def save(data: RampData, path) -> None:
    """Write a dataset (images, labels, ground truth) to a compressed ``.npz``."""
    _require_ramp_data(data, "data")
    path = _as_file_path(path)
    np.savez_compressed(path, images=data.images, theta=data.theta, accel=data.accel, material=data.material,
                        object=data.object, trial=data.trial, units=data.units,
                        mu=np.asarray(data.info.get("mu", [])), g=data.info.get("g", np.nan), noise=data.info.get("noise", np.nan),
                        seed=data.info.get("seed", -1))


_SAVED_KEYS = ("images", "theta", "accel", "material", "object", "trial", "units", "mu", "g", "noise", "seed")


def load(path=None) -> RampData:
    """Read a dataset written by :func:`save` (default: the committed synthetic data).

    ``path=None`` reads ``phys101_synthetic.npz`` from :func:`gradelib.shipped_data.data_dir`, looked up
    at call time (so ``$GRADELIB_DATA`` set after import is honoured).

    Raises
    ------
    FileNotFoundError
        Naming the file, and how to point an installed gradelib at the data (``GRADELIB_DATA``).
    ValueError
        Naming the file: not a readable ``.npz`` (truncated, garbage), or a key of :func:`save`
        missing (the keys it lacks are listed).
    """
    path = data_dir() / DEFAULT_DATA.name if path is None else _as_file_path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"dataset not found: {path}. The course ships it in the repository's data/ folder "
            f"(regenerate it with: python -m gradelib.phys101); an installed gradelib reads the folder "
            f"named by the environment variable {DATA_ENV} (e.g. export {DATA_ENV}=/path/to/course/data)."
        )
    try:
        with np.load(path, allow_pickle=False) as z:
            if not hasattr(z, "files"):
                raise ValueError("a single array (.npy), not an .npz archive")
            missing = [k for k in _SAVED_KEYS if k not in z.files]
            if missing:
                raise KeyError(missing)
            arrays = {k: z[k] for k in _SAVED_KEYS}
    except KeyError as exc:
        raise ValueError(f"{path}: missing key(s) {', '.join(exc.args[0])} (a dataset written by phys101.save has "
                         f"{', '.join(_SAVED_KEYS)})") from None
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable .npz dataset ({type(exc).__name__}: {exc})") from None
    info = {"mu": arrays["mu"], "g": float(arrays["g"]), "noise": float(arrays["noise"]), "seed": int(arrays["seed"])}
    try:
        return RampData(arrays["images"], arrays["theta"], arrays["accel"], arrays["material"], arrays["object"], arrays["trial"],
                        str(arrays["units"]), info)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: not a dataset written by phys101.save ({exc})") from None


def default_datasets():
    """The committed course data: ``(train_val, held_out_30deg)``."""
    folder = data_dir()
    train_val = load(folder / DEFAULT_DATA.name)
    held = load(folder / "phys101_synthetic_30deg.npz")
    return train_val, held


if __name__ == "__main__":
    DEFAULT_DATA.parent.mkdir(exist_ok=True)
    save(generate_synthetic(seed=0), DEFAULT_DATA)
    save(generate_synthetic(seed=1, trials=2, angles=(30,)), DEFAULT_DATA.with_name("phys101_synthetic_30deg.npz"))
    print(f"wrote {DEFAULT_DATA} and {DEFAULT_DATA.with_name('phys101_synthetic_30deg.npz')}")


def constant_predictions(train: RampData, target: RampData, by: str = "material") -> np.ndarray:
    """Predictions for ``target`` of the best constant per group, fitted on ``train``.

    ``by`` is ``"angle"`` (mean label per angle), ``"material"`` (per material and angle) or
    ``"object"`` (per object and angle). The mean minimises the squared error of a constant, so
    these are the floors an image model reaches if it recognises angle, material or object and
    nothing more. Groups unseen in ``train`` fall back to the mean per angle.
    """
    _require_nonempty(train, "train"), _require_ramp_data(target, "target")
    by = as_choice(by, "by", ("angle", "material", "object"))
    keys = {"angle": lambda d: d.angle_deg(),
            "material": lambda d: d.angle_deg() * 1000 + d.material,
            "object": lambda d: d.angle_deg() * 100000 + d.object}
    fallback = constant_predictions(train, target, "angle") if by != "angle" else None
    k_train, k_target = keys[by](train), keys[by](target)
    means = {k: train.accel[k_train == k].mean() for k in np.unique(k_train)}
    out = np.array([means.get(k, np.nan) for k in k_target], dtype=float)
    if fallback is not None:
        out = np.where(np.isnan(out), fallback, out)
    return np.nan_to_num(out, nan=float(train.accel.mean()))


def linear_predictions(train: RampData, target: RampData, by: str = "material") -> np.ndarray:
    """Predictions for ``target`` of the least-squares line in ``theta`` per group, fitted on ``train``.

    For each group (``by`` is ``"material"``, ``"object"`` or ``"angle"``, the last one line for all
    clips) the line ``a = alpha + beta theta`` (``theta`` in radians, as in :class:`RampData`; the line
    is the same in degrees) minimises the squared error over the group's training clips, and is
    evaluated at each target clip's ``theta``: a per-material *linear extrapolation* to an angle no
    training clip has (lesson 05, section 9: the reference for a baseline network that extrapolates
    linearly). Closed form: ``beta = cov(theta, a) / var(theta)``, ``alpha = mean(a) - beta mean(theta)``;
    with clips at two angles the line passes through the two per-angle means, so at 30 degrees from
    10 and 20 it predicts ``2 mean_20 - mean_10`` (``tests/test_phys101.py`` checks both, and
    ``numpy.polyfit``). Not clamped: a line has no kink where objects start to slide.

    Returns (N_target,) predictions in the labels' units. A group whose training clips lie at a
    single angle (or that ``train`` lacks) gets the line fitted on all training clips.
    Raises ``ValueError`` if ``train``'s clips lie at fewer than two angles.
    """
    _require_nonempty(train, "train"), _require_ramp_data(target, "target")
    by = as_choice(by, "by", ("angle", "material", "object"))
    th, y = np.asarray(train.theta, float), np.asarray(train.accel, float)
    if np.unique(train.angle_deg()).size < 2:
        raise ValueError(f"train must hold clips at two or more angles to fit a line in theta, got only "
                         f"{np.unique(train.angle_deg()).tolist()} degrees")

    def line(sel):
        t, a = th[sel], y[sel]
        beta = np.sum((t - t.mean()) * (a - a.mean())) / np.sum((t - t.mean()) ** 2)
        return a.mean() - beta * t.mean(), beta

    pooled = line(np.ones(len(train), bool))
    if by == "angle":
        keys_train, keys_target = np.zeros(len(train), int), np.zeros(len(target), int)
    else:
        keys_train = np.asarray(train.material if by == "material" else train.object)
        keys_target = np.asarray(target.material if by == "material" else target.object)
    out = np.empty(len(target), dtype=float)
    for k in np.unique(keys_target):
        sel = keys_train == k
        alpha, beta = line(sel) if np.unique(train.angle_deg()[sel]).size >= 2 else pooled
        out[keys_target == k] = alpha + beta * np.asarray(target.theta, float)[keys_target == k]
    return out


def noise_floor(data: RampData, sigma: float, batch_size: int = 32) -> float:
    """Expected batch L2 error of a perfect model: ``sigma sqrt(batch_size * fraction sliding)``.

    Sliding clips are those with a non-zero label (non-sliding labels are exactly 0).
    """
    _require_nonempty(data, "data")
    sigma, batch_size = as_nonnegative(sigma, "sigma"), as_count(batch_size, "batch_size", minimum=1)
    return float(sigma * np.sqrt(batch_size * np.mean(data.accel != 0)))


def constant_floors(train: RampData, target: RampData, batch_size: int = 32) -> dict:
    """Expected batch L2 error of the best constant per angle, material and object (lesson 05).

    ``sqrt(batch_size * mean((y - c)^2))`` over ``target``, the constants ``c`` fitted on ``train``
    (:func:`constant_predictions`); it does not depend on how ``target`` is cut into batches.
    ``train is target`` gives the in-sample floors (the constant is then the group mean, and the
    floor is ``sqrt(batch_size)`` times the RMS within-group spread). Units of the labels: on the
    real Physics 101 labels these are pixels/frame^2, not comparable with m/s^2.
    Returns ``{"angle": ..., "material": ..., "object": ...}``.
    """
    batch_size = as_count(batch_size, "batch_size", minimum=1)
    _require_nonempty(train, "train"), _require_nonempty(target, "target")
    return {by: float(np.sqrt(batch_size * np.mean((target.accel - constant_predictions(train, target, by)) ** 2)))
            for by in ("angle", "material", "object")}


def expected_batch_l2(y, y_hat, batch_size: int = 32) -> float:
    """``sqrt(batch_size * mean((y - y_hat)^2))``: the expected batch L2 error, in the labels' units.

    The measure of :func:`constant_floors`, for any predictions (lesson 05 sets a network beside
    the floors with it). It does not depend on how the clips are cut into batches.
    """
    y, y_hat = as_float_array(y, "y").ravel(), as_float_array(y_hat, "y_hat").ravel()
    if y.shape != y_hat.shape or y.size == 0:
        raise ValueError(f"y and y_hat must hold the same positive number of entries, got {y.size} and {y_hat.size}")
    batch_size = as_count(batch_size, "batch_size", minimum=1)
    return float(np.sqrt(batch_size * np.mean((y - y_hat) ** 2)))


def _group_keys(data: RampData, by: str) -> np.ndarray:
    if not isinstance(by, str) or by not in ("object", "material"):
        raise ValueError(f"by must be 'object' or 'material', got {by!r}")
    return np.asarray(data.object if by == "object" else data.material)


def _best_mu(g: np.ndarray, s: np.ndarray, c: np.ndarray, y: np.ndarray):
    """Per ``g`` (G,), the ``mu`` minimising ``sum_j (y_j - g max(0, s_j - mu c_j))^2`` and that minimum.

    The cost is piecewise quadratic in ``mu`` with breaks at the clips' ``tan theta_j``: in each
    piece the set of clips predicted to slide is fixed, and the piece's minimiser is the
    stationary point of that quadratic clipped to the piece. Above every break nothing slides and
    the cost is ``sum y^2`` for any ``mu``: the lowest such ``mu`` (the largest ``tan theta_j``) is
    returned, a lower bound, not an estimate.
    """
    tans = np.unique(s / c)
    edges = np.concatenate([[-np.inf], tans, [np.inf]])
    best_cost = np.full(g.shape, np.inf)
    best_mu = np.zeros(g.shape)
    for lo, hi in zip(edges[:-1], edges[1:]):
        active = s / c > lo if np.isfinite(lo) else np.ones_like(s, bool)  # slide for every mu in (lo, hi)
        fixed = np.sum(y[~active] ** 2)
        if np.any(active):
            sa, ca, ya = s[active], c[active], y[active]
            mu = np.sum(ca * (g[:, None] * sa - ya), axis=1) / (g * np.sum(ca**2))
            mu = np.clip(mu, lo if np.isfinite(lo) else -np.inf, hi)
            pred = g[:, None] * np.maximum(0.0, sa - mu[:, None] * ca)
            cost = np.sum((ya - pred) ** 2, axis=1) + fixed
        else:
            mu, cost = np.full(g.shape, lo), np.full(g.shape, fixed)
        better = cost < best_cost - 1e-12
        best_cost, best_mu = np.where(better, cost, best_cost), np.where(better, mu, best_mu)
    return best_mu, best_cost


def fit_law(data: RampData, by: str = "object", g_range=(0.5, 60.0)) -> dict:
    """Least-squares fit of the clamped law ``a = g max(0, sin theta - mu_k cos theta)`` (lesson 05).

    One ``mu_k`` per group (``by="object"`` or ``"material"``) and one shared ``g``, minimising the
    squared error over all clips: for each ``g`` every group's best ``mu_k`` is exact (piecewise
    quadratic, see :func:`_best_mu`), and ``g`` is found on a grid over ``g_range`` (step 0.01),
    refined to 1e-4 around the best point. No network and no images: the reference the physics
    net's learned ``g`` and ``mu`` are compared with, in the labels' units (pixels/frame^2 on the
    real labels). A group that never slides gets ``mu_k = max tan theta``, only a lower bound
    (``identified`` False).

    Returns ``{"g", "mu" (K,), "groups" (K,), "identified" (K,) bool, "sse"}``.
    """
    _require_nonempty(data, "data")
    keys = _group_keys(data, by)
    groups = np.unique(keys)
    th = np.asarray(data.theta, float)
    s_all, c_all, y_all = np.sin(th), np.cos(th), np.asarray(data.accel, float)
    g_range = as_float_array(g_range, "g_range").reshape(-1)
    if g_range.size != 2:
        raise ValueError(f"g_range must be (low, high), got {g_range.size} numbers")
    lo, hi = float(g_range[0]), float(g_range[1])
    if not 0 < lo < hi or hi - lo > 1000:
        raise ValueError(f"g_range must be (low, high) with 0 < low < high and at most 1000 wide (a grid of step 0.01), got {g_range.tolist()}")

    def total(g):
        return sum(_best_mu(g, s_all[keys == k], c_all[keys == k], y_all[keys == k])[1] for k in groups)

    grid = np.arange(lo, hi + 1e-9, 0.01)
    g0 = grid[int(np.argmin(total(grid)))]
    fine = np.arange(max(lo, g0 - 0.02), min(hi, g0 + 0.02) + 1e-12, 1e-4)
    g = float(fine[int(np.argmin(total(fine)))])
    mu = np.array([_best_mu(np.array([g]), s_all[keys == k], c_all[keys == k], y_all[keys == k])[0][0] for k in groups])
    identified = np.array([bool(np.any(y_all[keys == k] != 0)) for k in groups])
    return {"g": g, "mu": mu, "groups": groups, "identified": identified, "sse": float(total(np.array([g]))[0])}
