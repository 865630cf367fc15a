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
"""

from __future__ import annotations

import numpy as np

from .validation import as_unit_vectors, as_vectors

__all__ = ["cross_matrix", "cross2", "wrench", "contact_frame", "rotation_2d"]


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

    Examples
    --------
    >>> float(cross2([0.0, 1.0], [1.0, 0.0]))
    -1.0
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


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
    ndarray, shape (..., 3) planar ``(fx, fy, tau_z)`` or (..., 6) spatial ``(f, p x f)``.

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
        return np.concatenate([f, cross2(p, f)[..., None]], axis=-1)
    return np.concatenate([f, np.cross(p, f)], axis=-1)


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

    Examples
    --------
    >>> np.round(rotation_2d(np.pi / 2), 12)
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])
