"""Argument checking shared by every gradelib module (the bottom layer).

Every public function of gradelib turns bad input into a ``ValueError`` (a value of the right
kind but out of range or of the wrong shape) or a ``TypeError`` (a value of the wrong kind: a
string, ``None``, a complex number, a bool where a number is meant) that names the caller's
argument and says what was expected, before any numerical work starts. These helpers do that
once, so the messages read the same everywhere.

Rules (taught in lesson 00, "Conventions"):

- numbers are real: complex values are refused (never silently truncated to their real part),
  strings and ``None`` are refused, bools are refused where a number is meant;
- numpy scalar types (``np.float32(0.5)``, ``np.int64(3)``) are accepted wherever Python
  numbers are;
- arrays are finite (no NaN or infinity) unless a function documents otherwise;
- step sizes and tolerances are positive and finite; counts are integers; probabilities lie in
  [0, 1]; friction coefficients are non-negative;
- loops whose length the caller controls check it up front (:func:`check_work`), so no call can
  run away.

Examples
--------
>>> as_positive(0.01, "dt")
0.01
>>> as_count(np.int64(3), "num_edges", minimum=3)
3
>>> as_count(2.5, "num_edges")
Traceback (most recent call last):
...
gradelib.validation.ArgumentTypeError: num_edges must be an integer, got float 2.5
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = [
    "as_float_array",
    "as_vectors",
    "as_coefficients",
    "as_unit_vectors",
    "as_real_scalar",
    "as_positive",
    "as_nonnegative",
    "as_probability",
    "as_count",
    "as_integers",
    "as_bool",
    "as_choice",
    "as_shape",
    "check_same_length",
    "check_work",
    "MAX_STEPS",
    "ArgumentTypeError",
]

#: Largest number of steps (simulation steps, resamples, samples) a public call will start.
#: Chosen so that the largest job any lesson runs fits with room to spare, while a step size
#: typed a thousand times too small fails at once instead of running for hours.
MAX_STEPS = 50_000_000


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong kind (a string, ``None``, complex, a bool for a number).

    It is a ``TypeError`` and also a ``ValueError``, the way numpy's ``AxisError`` is both a
    ``ValueError`` and an ``IndexError``: code written against gradelib's earlier "every bad
    argument is a ValueError" promise keeps working, and new code can catch ``TypeError``.
    """


def _is_bool(x) -> bool:
    return isinstance(x, (bool, np.bool_))


def as_float_array(x, name: str, allow_empty: bool = True) -> np.ndarray:
    """Return ``x`` as a finite real float array, or raise naming ``name``.

    Parameters
    ----------
    x : array_like
        Numbers (Python or numpy, any real dtype; ints are converted).
    name : str
        The caller's argument name, used in messages.
    allow_empty : bool
        If False, an array with no elements is refused.

    Raises
    ------
    TypeError
        For ``None``, strings, bools, complex values, or values that are not numbers.
    ValueError
        For ragged sequences, NaN or infinity, or (``allow_empty=False``) an empty array.

    Examples
    --------
    >>> as_float_array([1, 2], "p")
    array([1., 2.])
    >>> as_float_array([1 + 2j], "p")
    Traceback (most recent call last):
    ...
    gradelib.validation.ArgumentTypeError: p must be real numbers, got complex values
    """
    if x is None:
        raise ArgumentTypeError(f"{name} must be numeric, got None")
    if isinstance(x, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be numeric, got a string {x!r:.40}")
    try:
        raw = np.asarray(x)
    except ValueError as exc:  # ragged nested sequences
        raise ValueError(f"{name} must be a rectangular array of numbers (got a ragged sequence)") from exc
    if raw.dtype == object:
        try:
            raw = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as exc:
            if any(isinstance(v, complex) for v in np.ravel(np.asarray(x, dtype=object))):
                raise ArgumentTypeError(f"{name} must be real numbers, got complex values") from exc
            raise ArgumentTypeError(f"{name} must be numeric, got {type(x).__name__}") from exc
    kind = raw.dtype.kind
    if kind == "c":
        raise ArgumentTypeError(f"{name} must be real numbers, got complex values")
    if kind == "b":
        raise ArgumentTypeError(f"{name} must be numbers, got bools")
    if kind in "USaVMm":
        raise ArgumentTypeError(f"{name} must be numeric, got an array of dtype {raw.dtype}")
    arr = raw.astype(float, copy=False)
    if not allow_empty and arr.size == 0:
        raise ValueError(f"{name} must not be empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or infinity)")
    return arr


def as_real_scalar(x, name: str) -> float:
    """Return ``x`` as a finite Python float (numpy scalars accepted, bools refused).

    >>> as_real_scalar(np.float32(0.5), "mu")
    0.5
    """
    arr = as_float_array(x, name)
    if arr.ndim != 0:
        if arr.size == 1 and arr.ndim <= 1:
            return float(arr.reshape(()))
        raise ValueError(f"{name} must be a single number, got shape {arr.shape}")
    return float(arr)


def as_positive(x, name: str, maximum: float | None = None) -> float:
    """Return a positive finite float (a step size, tolerance, length or mass).

    >>> as_positive(0, "tol")
    Traceback (most recent call last):
    ...
    ValueError: tol must be positive and finite, got 0
    """
    v = as_real_scalar(x, name)
    if not v > 0:
        raise ValueError(f"{name} must be positive and finite, got {v:g}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be at most {maximum:g}, got {v:g}")
    return v


def as_nonnegative(x, name: str, maximum: float | None = None) -> float:
    """Return a non-negative finite float (a friction coefficient, a noise level, a gain).

    >>> as_nonnegative(-0.5, "mu")
    Traceback (most recent call last):
    ...
    ValueError: mu must be non-negative and finite, got -0.5
    """
    v = as_real_scalar(x, name)
    if not v >= 0:
        raise ValueError(f"{name} must be non-negative and finite, got {v:g}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be at most {maximum:g}, got {v:g}")
    return v


def as_probability(x, name: str) -> float:
    """Return a probability in [0, 1].

    >>> as_probability(1.5, "level")
    Traceback (most recent call last):
    ...
    ValueError: level must be a probability in [0, 1], got 1.5
    """
    v = as_real_scalar(x, name)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {v:g}")
    return v


def as_count(x, name: str, minimum: int = 0, maximum: int | None = None) -> int:
    """Return ``x`` as a Python int (numpy integers accepted; bools, floats, strings refused).

    A float with an integral value (``3.0``) is refused too: a count is typed as an integer.
    """
    if _is_bool(x) or not isinstance(x, numbers.Integral):
        kind = type(x).__name__
        shown = f" {x!r:.40}" if isinstance(x, (numbers.Number, str)) else ""
        raise ArgumentTypeError(f"{name} must be an integer, got {kind}{shown}")
    v = int(x)
    if v < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be at most {maximum}, got {v}")
    return v


def as_integers(x, name: str, ndim: int | None = None, minimum: int | None = None, maximum: int | None = None) -> np.ndarray:
    """Return ``x`` as an int64 array of ids or indices (integer arrays, or floats with integral values).

    ``ndim`` (None: any) is the required number of dimensions; ``minimum``/``maximum`` (None: no
    bound) are inclusive bounds. ``None``, strings, bools, complex numbers, NaN and non-integral
    floats are refused, naming ``name``. Used for candidate indices (``gradelib.bandits``, lesson 12)
    and object ids (``gradelib.gqcnn``).

    >>> as_integers([0, 2.0, 5], "arms", ndim=1, minimum=0, maximum=5)
    array([0, 2, 5])
    """
    if x is None or isinstance(x, (str, bytes)) or _is_bool(x):
        raise ArgumentTypeError(f"{name} must be integers, got {type(x).__name__}")
    raw = np.asarray(x) if isinstance(x, (list, tuple, np.ndarray)) else x
    if isinstance(raw, np.ndarray) and raw.dtype.kind in "iu":
        v = raw.astype(np.int64)
    else:
        f = as_float_array(raw, name)
        if np.any(f != np.round(f)):
            raise ArgumentTypeError(f"{name} must be integers, got values such as {f[f != np.round(f)].ravel()[0]:g}")
        v = f.astype(np.int64)
    if ndim is not None and v.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension{'s' if ndim != 1 else ''}, got shape {v.shape}")
    low = v.size and minimum is not None and v.min() < minimum
    high = v.size and maximum is not None and v.max() > maximum
    if low or high:
        lo = "" if minimum is None else f" at least {minimum}"
        hi = "" if maximum is None else f" at most {maximum}"
        both = " and" if lo and hi else ""
        raise ValueError(f"{name} must be{lo}{both}{hi}, got values from {v.min()} to {v.max()}")
    return v


def as_bool(x, name: str) -> bool:
    """Return ``x`` as a bool (Python or numpy bools only; 0/1 and strings refused)."""
    if not _is_bool(x):
        raise ArgumentTypeError(f"{name} must be True or False, got {type(x).__name__}")
    return bool(x)


def as_choice(x, name: str, choices) -> str:
    """Return ``x`` if it is one of ``choices`` (strings), else raise naming the options."""
    choices = tuple(choices)
    if not isinstance(x, str):
        raise ArgumentTypeError(f"{name} must be one of {', '.join(map(repr, choices))}, got {type(x).__name__}")
    if x not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}, got {x!r}")
    return x


def as_shape(x, name: str, shape: tuple) -> np.ndarray:
    """Return a finite float array of exactly ``shape`` (``None`` entries match any length).

    >>> as_shape(np.eye(3), "K", (3, 3)).shape
    (3, 3)
    >>> as_shape(np.eye(2), "K", (3, 3))
    Traceback (most recent call last):
    ...
    ValueError: K must have shape (3, 3), got shape (2, 2)
    """
    arr = as_float_array(x, name)
    want = tuple(shape)
    ok = arr.ndim == len(want) and all(w is None or w == s for w, s in zip(want, arr.shape))
    if not ok:
        shown = "(" + ", ".join("n" if w is None else str(w) for w in want) + ("," if len(want) == 1 else "") + ")"
        raise ValueError(f"{name} must have shape {shown}, got shape {arr.shape}")
    return arr


def check_same_length(**arrays) -> int:
    """Raise ``ValueError`` unless every keyword array has the same first-axis length.

    >>> check_same_length(y_true=np.zeros(3), y_pred=np.zeros(3))
    3
    """
    lengths = {k: (len(v) if np.ndim(v) else 1) for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        shown = ", ".join(f"{k} has {n}" for k, n in lengths.items())
        raise ValueError(f"{' and '.join(lengths)} must have the same length ({shown})")
    return next(iter(lengths.values())) if lengths else 0


def check_work(steps, name: str, limit: int = MAX_STEPS) -> int:
    """Refuse a job of ``steps`` iterations beyond ``limit`` before it starts.

    ``name`` says what set the size (for example ``"duration / dt"``), so the message points at
    the argument to change.

    >>> check_work(1e12, "duration / dt")
    Traceback (most recent call last):
    ...
    ValueError: duration / dt asks for 1e+12 steps, more than the limit 5e+07; use a larger step or a shorter run
    """
    if _is_bool(steps) or not isinstance(steps, numbers.Real):
        raise ArgumentTypeError(f"{name} must be a number of steps, got {type(steps).__name__}")
    s = float(steps)
    if s < 0:
        raise ValueError(f"{name} must not be negative, got {s:g}")
    if not np.isfinite(s) or s > limit:
        raise ValueError(f"{name} asks for {s:.3g} steps, more than the limit {limit:.3g}; use a larger step or a shorter run")
    return int(np.ceil(s))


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
    """Like :func:`as_vectors`, but also rejects zero vectors and returns them normalised.

    The norm is taken after scaling by the largest component, so vectors near the float range's
    ends (``[1e200, 1e200, 0]``, ``[1e-200, 0, 0]``) normalise correctly.
    """
    arr = as_vectors(x, name, dims=dims, ndim=ndim)
    big = np.max(np.abs(arr), axis=-1, keepdims=True) if arr.size else np.ones(arr.shape[:-1] + (1,))
    if np.any(big == 0):
        raise ValueError(f"{name} must not contain zero vectors")
    with np.errstate(over="ignore", under="ignore"):
        norms = np.linalg.norm(arr, axis=-1, keepdims=True)
    extreme = ~np.isfinite(norms) | (norms < 1e-150)
    if np.any(extreme):  # rescale only where the plain norm over- or underflows
        scaled = np.where(extreme, arr / big, arr)
        norms = np.linalg.norm(scaled, axis=-1, keepdims=True)
        return scaled / norms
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
