"""Where the course's shipped data lives, and loaders for the lab's real grasps (bottom layer).

Every file the course reads is inside the repository's ``data/`` folder (see ``data/README.md``
for provenance), or in the folder named by the environment variable ``GRADELIB_DATA`` when it is
set (an installed ``gradelib``, e.g. on a JupyterHub image, points it at a copy of ``data/``), or,
when neither is there, in the installed package's own ``gradelib/_data/`` (the student wheel of
``python -m gradelib.course.bundle`` carries a copy of ``data/`` there, so it needs no variable).
Nothing here reads outside that folder, and nothing downloads.

The lab data (Berkeley EECS 206B grasping lab, redistributed for teaching with attribution):

* ``data/lab/<name>.ply``: the triangle meshes of the lab's ``pawn`` (a scan with holes) and ``nozzle``
  (closed), metres, mesh frame, binary PLY with float32 vertices (read with :func:`gradelib.planning.lab_mesh`);
* ``data/lab/<name>_grasps.npz``: five two-finger grasps per object, each executed five times on a
  real Baxter robot (:func:`lab_grasps`).

Conventions: the lab stores *outward* mesh normals; the course's normals point into the object,
so :func:`lab_grasps` returns both (``normals`` as stored, ``inward_normals`` negated).

Examples
--------
>>> g = lab_grasps("nozzle")
>>> g["results"].shape, g["mu"], g["mass"]
((5, 5), 0.5, 0.25)
>>> [int(s) for s in g["results"].sum(axis=1)]
[5, 0, 5, 0, 3]
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .validation import as_float_array

__all__ = ["DATA_ENV", "data_dir", "data_file", "LAB_OBJECTS", "lab_grasps"]

DATA_ENV = "GRADELIB_DATA"
"""Environment variable naming the data folder (default: the repository's ``data/``)."""

_REPO_DATA = Path(__file__).resolve().parents[1] / "data"
_PACKAGE_DATA = Path(__file__).resolve().parent / "_data"
"""The copy of ``data/`` an installed student wheel carries (absent in the repository)."""

LAB_OBJECTS = ("pawn", "nozzle")
"""The two objects of the lab report, in the order lessons and benchmarks list them."""

_LAB_KEYS = {"grasp_vertices": (5, 2, 3), "normals": (5, 2, 3), "tip_poses": (5, 4, 4), "results": (5, 5)}
_LAB_PARAMETERS = ("mu", "gamma", "mass", "min_opening", "max_opening")


def data_dir() -> Path:
    """The folder the course reads its data from: ``$GRADELIB_DATA`` if set, else the repository's
    ``data/``, else the installed package's ``_data/`` when it has one (the student wheel); when
    none exists, ``data/`` (so a missing file's message names it and the variable)."""
    env = os.environ.get(DATA_ENV)
    if env:
        return Path(env).expanduser().resolve()
    if not _REPO_DATA.is_dir() and _PACKAGE_DATA.is_dir():
        return _PACKAGE_DATA
    return _REPO_DATA


def data_file(name: str) -> Path:
    """Path of the shipped file ``name`` (relative to :func:`data_dir`); a clear error when missing.

    Examples
    --------
    >>> data_file("lab/pawn.ply").name
    'pawn.ply'
    """
    if not isinstance(name, (str, os.PathLike)) or not str(name):
        raise TypeError(f"name must be a file name relative to the data folder, got {name!r}")
    path = data_dir() / name
    if not path.is_file():
        raise FileNotFoundError(
            f"data file not found: {path}. The course ships it in the repository's data/ folder; "
            f"an installed gradelib reads the folder named by the environment variable {DATA_ENV}."
        )
    return path


def lab_grasps(name: str, path=None) -> dict:
    """The lab's five recorded grasps of object ``name`` and their five real lifts each.

    Parameters
    ----------
    name : str
        ``"pawn"`` or ``"nozzle"``.
    path : path-like, optional
        An ``.npz`` with the same keys (default: the shipped ``data/lab/<name>_grasps.npz``).

    Returns
    -------
    dict
        ``grasp_vertices`` (5, 2, 3) contact points, m, mesh frame; ``normals`` (5, 2, 3) the lab's
        outward unit normals; ``inward_normals`` (5, 2, 3) the course's convention (negated);
        ``tip_poses`` (5, 4, 4) gripper poses in the mesh frame; ``results`` (5, 5) int, 1 = the
        lift succeeded (grasp k, trial r); the lab's parameters ``mu`` (0.5), ``gamma`` (0.1, the
        lab's torsional coefficient: read as a length it is 10 cm, see lesson 06), ``mass`` (kg),
        ``min_opening`` and ``max_opening`` (m).

    Raises
    ------
    FileNotFoundError
        When the file does not exist.
    ValueError
        When it is not a readable ``.npz`` (truncated, not a zip, pickled objects), lacks one of
        the arrays, or holds one of the wrong shape, non-finite values, lift results other than
        0 and 1, or a parameter that is not one finite number; the message names the file and key.
    """
    if not isinstance(name, str) or name not in LAB_OBJECTS:
        raise ValueError(f"name must be one of {LAB_OBJECTS}, got {name!r}")
    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a path to an .npz file, got {type(path).__name__}")
    path = data_file(f"lab/{name}_grasps.npz") if path is None else Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"lab grasp file not found: {path}")
    try:
        with np.load(path) as z:
            out = {k: np.array(z[k]) for k in z.files}
    except Exception as exc:  # BadZipFile, pickle refusals, truncated files
        raise ValueError(f"{path} is not a readable .npz of lab grasps ({type(exc).__name__}: {exc})") from None
    for key, shape in _LAB_KEYS.items():
        if key not in out:
            raise ValueError(f"{path} has no array {key!r} (keys: {sorted(out)})")
        if out[key].shape != shape:
            raise ValueError(f"{path}: {key} has shape {out[key].shape}, expected {shape}")
        try:
            as_float_array(out[key], key)
        except ValueError as exc:  # ArgumentTypeError included: strings, complex, NaN
            raise ValueError(f"{path}: {exc}") from None
    if not np.isin(out["results"], (0, 1)).all():
        raise ValueError(f"{path}: results must hold 0 (failed lift) or 1 (lifted) only")
    out["results"] = out["results"].astype(int)
    out["inward_normals"] = -out["normals"]
    for key in _LAB_PARAMETERS:
        if key in out:
            value = out[key]
            if value.size != 1 or value.dtype.kind not in "iuf" or not np.isfinite(value).all():
                raise ValueError(f"{path}: {key} must be one finite number, got {value!r:.60}")
            out[key] = float(value.reshape(()))
    return out
