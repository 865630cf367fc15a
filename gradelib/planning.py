"""Grasp planning geometry: the parallel-jaw grasp frame (more planning tools follow in lesson 07).

Conventions: contact points in the object (mesh) frame, metres; poses are 4x4 transforms. The
grasp frame ``X_OG`` of a parallel-jaw grasp with contacts ``c1, c2`` has its origin at their
midpoint, ``y`` along the contact line (from ``c1`` to ``c2``), ``z`` the approach direction (from
the gripper toward the object: toward the centre of mass, made orthogonal to ``y``; the most
downward direction orthogonal to ``y`` when that degenerates) and ``x = y cross z``.
"""

from __future__ import annotations

import numpy as np

from .validation import as_vectors

__all__ = ["grasp_frame", "rotation_angle"]


def grasp_frame(c1, c2, com) -> np.ndarray:
    """Grasp frame ``X_OG`` (4x4) of a parallel-jaw grasp (see the module docstring).

    Examples
    --------
    >>> np.round(grasp_frame([0, -0.02, 0.05], [0, 0.02, 0.05], [0, 0, 0]), 6) + 0.0
    array([[-1.  ,  0.  ,  0.  ,  0.  ],
           [ 0.  ,  1.  ,  0.  ,  0.  ],
           [ 0.  ,  0.  , -1.  ,  0.05],
           [ 0.  ,  0.  ,  0.  ,  1.  ]])
    """
    c1 = as_vectors(c1, "c1", dims=(3,), ndim=1)
    c2 = as_vectors(c2, "c2", dims=(3,), ndim=1)
    com = as_vectors(com, "com", dims=(3,), ndim=1)
    y = c2 - c1
    if np.linalg.norm(y) < 1e-12:
        raise ValueError("c1 and c2 must be distinct contact points")
    y /= np.linalg.norm(y)
    mid = 0.5 * (c1 + c2)
    z = com - mid
    z -= (z @ y) * y
    if np.linalg.norm(z) < 1e-9:  # the centre of mass is on the contact line: approach from above
        z = np.array([0.0, 0.0, -1.0]) - (-y[2]) * y
        if np.linalg.norm(z) < 1e-9:  # contact line vertical: any horizontal approach
            z = np.array([1.0, 0.0, 0.0]) - y[0] * y
    z /= np.linalg.norm(z)
    x = np.cross(y, z)
    X = np.eye(4)
    X[:3, :3] = np.stack([x, y, z], axis=1)
    X[:3, 3] = mid
    return X


def rotation_angle(R1, R2) -> float:
    """Angle (radians) of the rotation ``R1^T R2``."""
    c = (np.trace(np.asarray(R1).T @ np.asarray(R2)) - 1) / 2
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
