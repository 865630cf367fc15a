"""Exercise checks of lesson 01: visible cases, hints, forbidden references and the check functions (hidden cases: ``instructor/hidden/lesson01.py``)."""

from __future__ import annotations


import numpy as np

from ..geometry import contact_frame
from .framework import Case, CheckResult, _recorded, calling, forbids, run_check

forbids("check_wrench", "gradelib.closure.wrench", "gradelib.geometry.wrench")
forbids("check_cone_edges", "gradelib.closure.cone_edges")

def _wrench_cases() -> list:
    return [
        Case("wrench/torque-sign", "planar torque sign", (np.array([0.0, -1.0]), np.array([1.0, 0.0])),
             "tau = p x f = p_x f_y - p_y f_x; check the order of the cross product (p x f, not f x p)",
             expected=[0.0, -1.0, -1.0]),
        Case("wrench/spatial-layout", "spatial layout", (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])),
             "a spatial wrench is (f, p x f): force first, then torque, 6 entries",
             expected=[0.0, 0.0, 1.0, 0.0, -1.0, 0.0]),
        Case("wrench/integers", "integer arrays", (np.array([1, 2]), np.array([3, 4])),
             "a planar wrench has 3 entries (fx, fy, tau): join f and the scalar torque with np.concatenate or np.r_ "
             "(f + [tau] adds tau to every entry of an array); integer inputs must give the same wrench",
             expected=[1.0, 2.0, 2.0]),
    ]


@_recorded
def check_wrench(fn) -> CheckResult:
    """Check ``fn(f, p)`` -> wrench (lesson 01, exercise 1)."""
    return run_check("check_wrench", calling(fn, ("keep", "keep")), _wrench_cases())


def _pyramid_judge(f, mu, m):
    """Edges spanning the right pyramid: ``m`` rays on the cone of half-angle atan(mu) about ``f``, evenly spaced.

    Each edge may have any positive length (the cone they span is what the homework asks); the
    pyramid may be turned about ``f`` by any angle (no tangent axis is preferred).
    """
    f = np.asarray(f, float)

    def judge(edges):
        E = np.asarray(edges, float)
        if E.shape != (m, 3):
            return False
        n = f / np.linalg.norm(f)
        normal = E @ n
        tangential = E - normal[:, None] * n
        if not (np.all(normal > 1e-9) and np.allclose(np.linalg.norm(tangential, axis=1) / normal, mu, rtol=1e-6, atol=1e-9)):
            return False
        x = contact_frame(n)[:, 0]
        angles = np.sort(np.arctan2(tangential @ np.cross(n, x), tangential @ x))
        gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))
        return bool(np.allclose(gaps, 2 * np.pi / m, atol=1e-6))

    return judge


def _cone_cases() -> list:
    return [
        Case("cone/frictionless", "mu = 0", (np.array([0.0, 0.0, 1.0]), 0.0),
             "with mu = 0 the cone is the ray of f alone: return f as a single edge, shape (1, d) (or a list [f])",
             kind="rays", expected=[[0.0, 0.0, 1.0]]),
        Case("cone/planar", "planar edges", (np.array([0.0, 2.0]), 0.5),
             "planar edges are f +- mu*|f|*t with t the unit tangent (scale the tangent by |f|), or f rotated by "
             "+-atan(mu) (np.arctan returns radians and np.cos/np.sin take radians: no degrees); any positive length is fine",
             kind="rays", expected=[[1.0, 2.0], [-1.0, 2.0]]),
        Case("cone/on-cone", "spatial edges on the cone", (np.array([0.0, 0.0, 2.0]), 0.5),
             "cone edges not on the cone: each edge needs a tangential part mu times its part along f "
             "(f + mu*|f|*t for unit tangents t; angles atan(mu) in radians, not degrees)",
             judge=_pyramid_judge([0.0, 0.0, 2.0], 0.5, 4)),
        Case("cone/tilted", "tilted force, 4 edges", (np.array([1.0, 1.0, 1.0]), 0.3),
             "use 4 evenly spaced tangent directions (cos a x + sin a y, a = 2 pi j / 4) perpendicular to f",
             judge=_pyramid_judge([1.0, 1.0, 1.0], 0.3, 4)),
    ]


@_recorded
def check_cone_edges(fn) -> CheckResult:
    """Check ``fn(f, mu)`` -> (k, d) cone edges (an array or a list), 4 pyramid edges in 3-D (lesson 01, exercise 2).

    Edges are judged by the cone they span: any positive length per edge, the pyramid turned
    about ``f`` by any angle.
    """
    return run_check("check_cone_edges", calling(fn, ("keep", "keep")), _cone_cases())
