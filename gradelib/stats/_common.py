"""Argument checks shared by the statistics (scores, labels, group ids, levels, paired samples, budgets).

Part of :mod:`gradelib.stats` (its docstring maps every function to its ``scipy.stats`` method and lists the rules the
lessons follow).
"""

from __future__ import annotations


import numpy as np

from ..validation import ArgumentTypeError, as_float_array, as_probability




# ============================================================================ argument checks
def _scores(scores) -> np.ndarray:
    s = as_float_array(scores, "scores").ravel()
    if s.size == 0:
        raise ValueError("scores must hold at least one value, got an empty array")
    return s


def _labels(labels, shape, name: str = "labels", ravel: bool = False) -> np.ndarray:
    """Outcomes as bools: bools or the numbers 0 and 1 (NaN, strings, 0.5 refused)."""
    if labels is None or isinstance(labels, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be booleans or 0/1, got {type(labels).__name__}")
    try:
        y = np.asarray(labels)
    except ValueError as exc:
        raise ValueError(f"{name} must be a rectangular array of booleans or 0/1 (got a ragged sequence)") from exc
    y = y.ravel() if ravel else y
    if y.dtype.kind not in "biuf":
        raise ArgumentTypeError(f"{name} must be booleans or 0/1 (1 = success), got an array of dtype {y.dtype}")
    if shape is not None and y.shape != shape:
        raise ValueError(f"{name} must have the shape of scores {shape}, got {y.shape}")
    if y.dtype != bool and not np.isin(y, (0, 1)).all():
        raise ValueError(f"{name} must be booleans or 0/1 (1 = success)")
    return y.astype(bool)


def _ids(ids, name: str, shape) -> np.ndarray:
    """One id (number or string) per sample, for groups and strata."""
    if ids is None or isinstance(ids, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be an array of ids, one per score, got {type(ids).__name__}")
    g = np.asarray(ids)
    if g.dtype == object or g.dtype.kind == "c":
        raise ArgumentTypeError(f"{name} must be numbers or strings (one id per score), got dtype {g.dtype}")
    g = g.ravel()
    if g.shape != shape:
        raise ValueError(f"{name} must have the shape of scores {shape}, got {np.asarray(ids).shape}")
    if g.dtype.kind == "f" and not np.all(np.isfinite(g)):
        raise ValueError(f"{name} must be finite ids (no NaN)")
    return g


def _members(inv: np.ndarray, count: int) -> list:
    """Indices of the samples of each id ``0 .. count - 1`` (``inv`` from ``np.unique``), ascending."""
    order = np.argsort(inv, kind="stable")
    return np.split(order, np.cumsum(np.bincount(inv, minlength=count))[:-1])


def _level(level, name: str = "level") -> float:
    """A confidence level strictly between 0 and 1."""
    v = as_probability(level, name)
    if not 0.0 < v < 1.0:
        raise ValueError(f"{name} must be strictly between 0 and 1, got {v}")
    return v


def _paired(baseline, new, positive: bool = False):
    """Two (n,) arrays of one value per shared unit (seed, grasp, object)."""
    b = as_float_array(baseline, "baseline", allow_empty=False)
    v = as_float_array(new, "new", allow_empty=False)
    if b.ndim != 1 or v.ndim != 1 or b.size != v.size:
        raise ValueError(f"baseline and new must have one value per seed each, got {b.size} and {v.size}")
    if positive and (np.any(v <= 0) or np.any(b <= 0)):
        raise ValueError("baseline and new must be positive pull counts")
    return b, v


def _budget(budget):
    if budget is None:
        return None
    b = as_float_array(budget, "budget")
    if b.ndim != 0 or b < 0:
        raise ValueError(f"budget must be one non-negative number (runs recorded above it are censored), got {budget!r:.40}")
    return float(b)


