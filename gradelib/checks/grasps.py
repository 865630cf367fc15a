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


def square_grasp(h: float, c: float):
    """The unit square of the homework's figure 2 (origin at f1), lesson 03.

    Returns ``(forces, points)``: f1 at (0, 0) pushing up, f2 at (c, 1) pushing down,
    f3 at (1/2, h) pushing left.
    """
    forces = np.array([[0.0, 1.0], [0.0, -1.0], [-1.0, 0.0]])
    points = np.array([[0.0, 0.0], [c, 1.0], [0.5, h]])
    return forces, points
