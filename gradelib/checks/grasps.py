"""Fixed grasps of the homework used by lessons 02-03 and their checks."""

from __future__ import annotations


import numpy as np

TRIANGLE = {
    "vertices": np.array([[-2.0, -2.0], [-2.0, 4.0], [4.0, -2.0]]),
    "points": np.array([[-2.0, 1.0], [-1.0, -2.0], [-1.0, 3.0], [3.0, -1.0], [4.0, -2.0]]),
    "normals": np.array(
        [
            [1.0, 0.0],
            [0.0, 1.0],
            [-1.0 / np.sqrt(2.0), -1.0 / np.sqrt(2.0)],
            [-1.0 / np.sqrt(2.0), -1.0 / np.sqrt(2.0)],
            [-np.sin(np.pi / 8), np.cos(np.pi / 8)],
        ]
    ),
}
"""The homework's right triangle with five fingers (centre of mass at the origin), lesson 02."""

CUBE7 = {
    "points": np.array(
        [[-1, 0.5, 0], [1, 0, 0.5], [0.5, -0.5, -1], [-0.5, 1, 0.5], [0.5, 0, 1], [-0.5, 0, -1], [0, -1, -0.5]], float
    ),
    "normals": np.array([[1, 0, 0], [-1, 0, 0], [0, 0, 1], [0, -1, 0], [0, 0, -1], [0, 0, 1], [0, 1, 0]], float),
}
"""Seven frictionless contacts holding the cube [-1, 1]^3 in form closure, lesson 02."""


def square_grasp(h: float, c: float, a: float = 0.0):
    """The unit square of the homework's figure 2 (origin at the midpoint of the bottom face), lesson 03.

    Returns ``(forces, points)``: f1 at (a, 0) pushing up (the homework has ``a = 0``, f1 at the
    origin; lesson 03's exercise 3 moves it), f2 at (c, 1) pushing down, f3 at (1/2, h)
    pushing left. The square is ``[-1/2, 1/2] x [0, 1]``.
    """
    forces = np.array([[0.0, 1.0], [0.0, -1.0], [-1.0, 0.0]])
    points = np.array([[float(a), 0.0], [c, 1.0], [0.5, h]])
    return forces, points
