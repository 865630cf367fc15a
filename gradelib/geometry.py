"""Wrench geometry: cross-product matrices, wrenches and contact frames.

Taught in lesson ``01_wrenches_and_friction_cones``. This is the bottom layer: every other
gradelib module builds its wrenches and contact frames here.

Conventions (the course's conventions page, lesson 00)
-----------------------------------------------------
* A contact force acts **on the object**.
* A contact normal points **into the object**. Code that starts from outward mesh normals flips
  them at its boundary.
* A planar wrench is ``(fx, fy, tau_z)``; a spatial wrench is ``(f, p x f)``, the torque taken
  about the origin of the object frame.
* Local contact frame of a normal ``n``: in 3-D the columns are ``x, y`` (tangent) and ``z = n``;
  in 2-D the columns are the tangent ``t`` first and the normal ``n`` second, as in the homework.
  Both are right-handed rotations and depend only on ``n`` (deterministic).
* SI units. Vectors are numpy arrays; lists are accepted.
* Finite vectors give finite cross products and torques, or a ``ValueError`` that says the result
  overflows float64 (issue 28). The products are computed as written; only an entry that comes
  out inf or NaN is recomputed from the vectors scaled by powers of two (exact), which is finite
  whenever the true value is representable (``(1e200, 1e200) x (1e200, 1e200)`` is 0, not NaN).
"""

from __future__ import annotations

import numpy as np

from .validation import as_real_scalar, as_unit_vectors, as_vectors

__all__ = ["cross_matrix", "cross2", "wrench", "flip_torque", "reference_shift", "contact_frame", "rotation_2d"]


def cross_matrix(p) -> np.ndarray:
    """Skew-symmetric matrix ``[p]x`` with ``[p]x @ f == np.cross(p, f)``.

    Parameters
    ----------
    p : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> cross_matrix([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    p = as_vectors(p, "p", dims=(3,))
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2
    )


def cross2(a, b) -> np.ndarray:
    """Planar cross product ``a_x b_y - a_y b_x`` (the z component of the 3-D cross product).

    Parameters
    ----------
    a, b : array_like, shape (..., 2)
        Planar vectors; their leading axes broadcast.

    Returns
    -------
    ndarray, shape (...)

    Raises ``ValueError`` when an entry overflows float64 (the module docstring).

    Examples
    --------
    >>> float(cross2([0.0, 1.0], [1.0, 0.0]))
    -1.0
    """
    a = as_vectors(a, "a", dims=(2,))
    b = as_vectors(b, "b", dims=(2,))
    try:
        np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ValueError(f"a and b must have broadcastable shapes, got {a.shape} and {b.shape}") from None
    out = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    if np.isfinite(out).all():
        return out
    return _rescued(out, lambda a, b: a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], a, b, "a x b", "a and b")


def _rescued(out, product, a, b, what, names):
    """``out = product(a, b)`` (bilinear) with its inf and NaN entries recomputed from ``a`` and ``b`` scaled
    by powers of two (so exactly) to a largest component in [0.5, 1); a ``ValueError`` if one still overflows."""
    a, b = np.broadcast_arrays(a, b)
    ea = np.frexp(np.max(np.abs(a), axis=-1, keepdims=True))[1]
    eb = np.frexp(np.max(np.abs(b), axis=-1, keepdims=True))[1]
    with np.errstate(over="ignore", invalid="ignore"):
        scaled = product(np.ldexp(a, -ea), np.ldexp(b, -eb))
        exponent = (ea + eb)[..., 0] if np.ndim(out) == a.ndim - 1 else ea + eb
        again = np.ldexp(scaled, exponent)
    out = np.where(np.isfinite(out), out, again)
    if not np.isfinite(out).all():
        raise ValueError(f"{what} overflows float64: {names} are too large (largest components "
                         f"{np.max(np.abs(a)):g} and {np.max(np.abs(b)):g})")
    return out


def wrench(f, p) -> np.ndarray:
    """Wrench of the force ``f`` applied at the point ``p``, about the object-frame origin.

    Parameters
    ----------
    f : array_like, shape (..., d)
        Force acting on the object, d = 2 (planar) or 3 (spatial), newtons.
    p : array_like, shape (..., d)
        Point of application in the object frame, metres. Broadcasts against ``f``.

    Returns
    -------
    ndarray, shape (..., 3) planar ``(fx, fy, tau_z)`` or (..., 6) spatial ``(f, p x f)``; a torque
    that overflows float64 raises ``ValueError`` (the module docstring).

    Examples
    --------
    >>> wrench([0.0, -1.0], [1.0, 0.0])
    array([ 0., -1., -1.])
    >>> wrench([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    array([ 0.,  0.,  1.,  0., -1.,  0.])
    """
    f = as_vectors(f, "f")
    p = as_vectors(p, "p")
    if f.shape[-1] != p.shape[-1]:
        raise ValueError(f"f and p must have the same dimension, got {f.shape[-1]} and {p.shape[-1]}")
    try:
        f, p = np.broadcast_arrays(f, p)
    except ValueError:
        raise ValueError(f"f and p must have broadcastable shapes, got {f.shape} and {p.shape}") from None
    if f.shape[-1] == 2:
        torque = p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]
    else:
        torque = np.cross(p, f)
    if not np.isfinite(torque).all():
        torque = _rescued(torque, (lambda p, f: p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]) if f.shape[-1] == 2 else np.cross,
                          p, f, "the torque p x f", "p and f")
    return np.concatenate([f, torque[..., None] if f.shape[-1] == 2 else torque], axis=-1)


def flip_torque(wrenches) -> np.ndarray:
    """The wrenches with their torque negated: what code that writes ``f x p`` for ``p x f`` builds.

    Taught in lesson ``01_wrenches_and_friction_cones``: negating the torque is the invertible
    linear map ``D = diag(1, 1, -1)`` (planar) or ``diag(1, 1, 1, -1, -1, -1)`` (spatial) of
    wrench space, so it keeps every closure verdict (rank and positive span are unchanged) but
    breaks the balance of a given wrench and the signs of centres of rotation.

    Parameters
    ----------
    wrenches : array_like, shape (..., 3) or (..., 6)
        Planar ``(fx, fy, tau)`` or spatial ``(f, tau)`` wrenches along the last axis.

    Returns
    -------
    ndarray, same shape: ``(fx, fy, -tau)`` or ``(f, -tau)``.

    Examples
    --------
    >>> flip_torque(wrench([0.0, -1.0], [1.0, 0.0]))
    array([ 0., -1.,  1.])
    """
    w = as_vectors(wrenches, "wrenches", dims=(3, 6))
    d = 2 if w.shape[-1] == 3 else 3
    return np.concatenate([w[..., :d], -w[..., d:]], axis=-1)


def reference_shift(q) -> np.ndarray:
    """Matrix that re-expresses wrenches about the point ``q`` instead of the origin.

    The torque of ``f`` at ``p`` about ``q`` is ``(p - q) x f = tau - q x f``, so
    ``reference_shift(q) @ wrench(f, p) == wrench(f, p - q)``. The matrix is unit lower
    triangular (determinant 1), hence invertible: moving the reference point keeps the rank and
    the positive span of any set of wrenches, so closure verdicts and friction thresholds do not
    depend on where the origin is (lesson ``03_force_closure``).

    Parameters
    ----------
    q : array_like, shape (d,)
        New reference point in the object frame, metres; d = 2 or 3.

    Returns
    -------
    ndarray, shape (3, 3) planar or (6, 6) spatial.

    Examples
    --------
    >>> reference_shift([0.0, 0.5])
    array([[1. , 0. , 0. ],
           [0. , 1. , 0. ],
           [0.5, 0. , 1. ]])
    """
    q = as_vectors(q, "q", ndim=1)
    if q.shape == (2,):
        T = np.eye(3)
        T[2, :2] = [q[1], -q[0]]  # -(q_x f_y - q_y f_x)
        return T + 0.0  # no negative zeros
    T = np.eye(6)
    T[3:, :3] = -cross_matrix(q)
    return T + 0.0


def contact_frame(normal) -> np.ndarray:
    """Rotation from the local contact frame to the object frame (the homework's ``T``).

    Parameters
    ----------
    normal : array_like, shape (..., d)
        Contact normal pointing into the object (any positive length), d = 2 or 3.

    Returns
    -------
    ndarray, shape (..., d, d)
        Columns are the local axes in the object frame. 3-D: ``[x, y, n]`` with x, y tangent;
        2-D: ``[t, n]`` with ``t = (n_y, -n_x)``. Always a rotation (determinant +1).
        In 3-D, x is the world axis least aligned with ``n`` (lowest index on ties) made
        orthogonal to it, so the frame is a deterministic function of ``n``.

    Examples
    --------
    >>> contact_frame([0.0, 1.0])
    array([[ 1.,  0.],
           [-0.,  1.]])
    >>> contact_frame([0.0, 0.0, 2.0])
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    n = as_unit_vectors(normal, "normal")
    if n.shape[-1] == 2:
        t = np.stack([n[..., 1], -n[..., 0]], axis=-1)
        return np.stack([t, n], axis=-1)
    k = np.argmin(np.abs(n), axis=-1)
    helper = np.eye(3)[k]
    x = helper - np.sum(helper * n, axis=-1, keepdims=True) * n
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(n, x)
    return np.stack([x, y, n], axis=-1)


def rotation_2d(theta) -> np.ndarray:
    """Planar rotation matrix by ``theta`` radians (counter-clockwise), shape (2, 2).

    ``theta`` is one finite real number (NaN, infinity, complex, bools and strings are refused).

    Examples
    --------
    >>> np.round(rotation_2d(np.pi / 2), 12)
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    theta = as_real_scalar(theta, "theta")
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])
