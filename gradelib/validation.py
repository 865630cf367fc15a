"""Argument checking shared by every gradelib module (the bottom layer).

Every public function of gradelib turns bad input into a ``ValueError`` that names the
argument and says what was expected, before any numerical work starts. These helpers do that
once, so the messages read the same everywhere.
"""

from __future__ import annotations

import numpy as np

__all__ = ["as_float_array", "as_vectors", "as_coefficients", "as_unit_vectors"]


def as_float_array(x, name: str) -> np.ndarray:
    """Return ``x`` as a float array, or raise ``ValueError`` naming ``name``.

    Rejects values that cannot be converted to numbers and any NaN or infinity.
    """
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(x).__name__}") from exc
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or infinity)")
    return arr


def as_vectors(x, name: str, dims=(2, 3), ndim: int | None = None) -> np.ndarray:
    """Return ``x`` as a float array whose last axis is a vector of length in ``dims``.

    Parameters
    ----------
    x : array_like, shape (..., d)
    name : str
        Argument name used in error messages.
    dims : tuple of int
        Allowed vector lengths (2 planar, 3 spatial by default).
    ndim : int, optional
        Exact number of array dimensions required (for example 2 for a (M, d) stack).
    """
    arr = as_float_array(x, name)
    if arr.ndim == 0 or arr.shape[-1] not in dims:
        want = " or ".join(str(d) for d in dims)
        raise ValueError(f"{name} must have vectors of length {want} on its last axis, got shape {arr.shape}")
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}-D array of vectors, got shape {arr.shape}")
    return arr


def as_unit_vectors(x, name: str, dims=(2, 3), ndim: int | None = None) -> np.ndarray:
    """Like :func:`as_vectors`, but also rejects zero vectors and returns them normalised."""
    arr = as_vectors(x, name, dims=dims, ndim=ndim)
    norms = np.linalg.norm(arr, axis=-1, keepdims=True)
    if np.any(norms <= 1e-12):
        raise ValueError(f"{name} must not contain zero vectors")
    return arr / norms


def as_coefficients(x, name: str, shape: tuple) -> np.ndarray:
    """Return non-negative finite coefficients (friction) broadcast to ``shape``.

    A scalar is broadcast to every contact; otherwise the shape must match exactly.
    """
    arr = as_float_array(x, name)
    if arr.ndim != 0 and arr.shape != tuple(shape):
        raise ValueError(f"{name} must be a scalar or have shape {tuple(shape)}, got shape {arr.shape}")
    if np.any(arr < 0):
        raise ValueError(f"{name} must be non-negative (friction coefficients), got min {arr.min():g}")
    return np.broadcast_to(arr, shape).astype(float)
