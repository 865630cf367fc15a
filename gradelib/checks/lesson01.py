"""Exercise checks of lesson 01: visible cases, hints, catalogued mistakes, forbidden references and the
check functions (hidden cases: ``instructor/hidden/lesson01.py``)."""

from __future__ import annotations


import numpy as np

from ..geometry import contact_frame
from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check

forbids("check_wrench", "gradelib.geometry.wrench", "gradelib.closure.wrench",
        "gradelib.closure.grasp_wrench_matrix", "gradelib.closure.grasp_wrench_matrix_batch",
        "gradelib.closure._wrench_matrices", "gradelib.closure._wrench_columns_compiled")
forbids("check_cone_edges", "gradelib.closure.cone_edges", "gradelib.closure._edges")


# ---------------------------------------------------------------- exercise 1: the wrench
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
             "(f + [tau] adds tau to every entry of an array); integer inputs must give the same wrench, and f keeps its length",
             expected=[1.0, 2.0, 2.0]),
    ]


def _planar_torque(f, p):
    return p[0] * f[1] - p[1] * f[0]


def _wrench_f_cross_p(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[f, -_planar_torque(f, p)] if f.size == 2 else np.r_[f, np.cross(f, p)]


def _wrench_planar_f_cross_p(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[f, p[1] * f[0] - p[0] * f[1]] if f.size == 2 else np.r_[f, np.cross(p, f)]


def _wrench_torque_first(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[_planar_torque(f, p), f] if f.size == 2 else np.r_[np.cross(p, f), f]


def _wrench_plus_list(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return f + [_planar_torque(f, p)] if f.size == 2 else np.r_[f, np.cross(p, f)]


def _wrench_planar_as_spatial(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    if f.size == 2:
        f, p = np.r_[f, 0.0], np.r_[p, 0.0]
    return np.r_[f, np.cross(p, f)]


def _wrench_unit_force(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    f = f / np.linalg.norm(f)
    return np.r_[f, _planar_torque(f, p)] if f.size == 2 else np.r_[f, np.cross(p, f)]


F_CROSS_P = Mistake("f x p", "your torques have the opposite sign: the torque is p x f, not f x p "
                    "(planar: tau = p_x f_y - p_y f_x)", _wrench_f_cross_p)
PLANAR_F_CROSS_P = Mistake("planar f x p", "your planar torque has the opposite sign: tau = p_x f_y - p_y f_x (the z-component "
                           "of p x f), not p_y f_x - p_x f_y; your spatial wrench is right", _wrench_planar_f_cross_p)
TORQUE_FIRST = Mistake("torque first", "your wrench puts the torque first: the homework's wrench is (f, tau), force first",
                       _wrench_torque_first)
PLUS_LIST = Mistake("f + [tau]", "f + [tau] adds tau to every entry of the array f (2 entries, not 3): join them with "
                    "np.concatenate([f, [tau]]) or np.r_[f, tau]", _wrench_plus_list)
PLANAR_AS_SPATIAL = Mistake("planar as spatial", "a planar force gives the 3-entry wrench (f_x, f_y, tau_z), not the 6-entry "
                            "spatial wrench of (f_x, f_y, 0)", _wrench_planar_as_spatial)
UNIT_FORCE = Mistake("unit force", "you normalised f: the wrench of a force keeps its magnitude, (f, p x f) with f as given",
                     _wrench_unit_force)
WRENCH_MISTAKES = (F_CROSS_P, PLANAR_F_CROSS_P, TORQUE_FIRST, PLUS_LIST, PLANAR_AS_SPATIAL, UNIT_FORCE)


@_recorded
@diagnoses(*WRENCH_MISTAKES)
def check_wrench(fn) -> CheckResult:
    """Check ``fn(f, p)`` -> wrench (lesson 01, exercise 1)."""
    return run_check("check_wrench", calling(fn, ("keep", "keep")), _wrench_cases())


# ---------------------------------------------------------------- exercise 2: cone edges
def cone_view(f, edges):
    """The cone that ``edges`` span, in one form per cone: what :func:`check_cone_edges` compares.

    Each edge is rescaled to the component ``|f|`` along ``f`` (any positive length spans the same
    ray), repeated rays are dropped (copies of ``f`` at ``mu = 0`` span the ray of ``f``), and in
    3-D the pyramid is turned about ``f`` until its edge of smallest angle lies on the first
    tangent axis of :func:`gradelib.geometry.contact_frame` (no tangent axis is preferred), and the
    rows are sorted. A correct answer then equals ``gradelib.closure.cone_edges(f, mu)`` up to the
    order of the rows.
    Edges that are not all finite, or do not all point along ``f`` (positive component), are
    returned as given (they fail the comparison).
    """
    f = np.asarray(f, dtype=float)
    E = np.asarray(edges, dtype=float)
    if E.ndim == 1:
        E = E[None, :]  # a single edge given as a vector
    if E.ndim != 2 or E.shape[0] == 0 or E.shape[1] != f.size or not np.all(np.isfinite(E)):
        return E
    size = np.linalg.norm(f)
    n = f / size
    along = E @ n
    if np.any(along <= 1e-12 * np.linalg.norm(E, axis=1)):
        return E
    E = E * (size / along)[:, None]
    distinct: list = []
    for e in E:
        if not any(np.allclose(e, k, rtol=1e-7, atol=1e-9 * size) for k in distinct):
            distinct.append(e)
    E = np.array(distinct)
    if f.size == 3 and len(E) > 1:
        frame = contact_frame(n)
        x, y = frame[:, 0], frame[:, 1]
        t = E - size * n
        flat = np.linalg.norm(t, axis=1) <= 1e-12 * size
        angles = np.where(flat, 0.0, np.arctan2(t @ y, t @ x) % (2 * np.pi))
        turn = -angles.min()
        t = np.cos(turn) * t + np.sin(turn) * np.cross(n, t)
        E = size * n + t
    E = E + 0.0
    return E[np.lexsort(np.round(E, 9).T[::-1])]  # rows in one order, so equal cones give equal arrays


def _cone_cases() -> list:
    shown = " (your edges are shown rescaled to |f| along f, repeats dropped, turned about f)"
    tilted = np.array([1.0, 1.0, 1.0])
    frame = contact_frame(tilted / np.sqrt(3.0))
    tilted_edges = [tilted + 0.3 * np.sqrt(3.0) * (np.cos(a) * frame[:, 0] + np.sin(a) * frame[:, 1]) for a in np.arange(4) * np.pi / 2]
    return [
        Case("cone/frictionless", "mu = 0", (np.array([0.0, 0.0, 1.0]), 0.0),
             "with mu = 0 the cone is the ray of f alone: return f as an edge (shape (1, d), a list [f], or copies of f)" + shown,
             kind="rays", expected=[[0.0, 0.0, 1.0]]),
        Case("cone/planar", "planar edges", (np.array([0.0, 2.0]), 0.5),
             "planar edges are f +- mu*|f|*t with t the unit tangent (scale the tangent by |f|), or f rotated by "
             "+-atan(mu) (np.arctan returns radians and np.cos/np.sin take radians: no degrees); any positive length is fine" + shown,
             kind="rays", expected=[[1.0, 2.0], [-1.0, 2.0]]),
        Case("cone/on-cone", "spatial edges on the cone", (np.array([0.0, 0.0, 2.0]), 0.5),
             "each edge needs a tangential part mu times its part along f (f + mu*|f|*t for unit tangents t; "
             "angles atan(mu) in radians, not degrees), 4 edges 90 degrees apart about f" + shown,
             kind="rays", expected=[[1.0, 0.0, 2.0], [0.0, 1.0, 2.0], [-1.0, 0.0, 2.0], [0.0, -1.0, 2.0]]),
        Case("cone/tilted", "tilted force, 4 edges", (tilted, 0.3),
             "use 4 evenly spaced tangent directions (cos a x + sin a y, a = 2 pi j / 4) perpendicular to f "
             "(contact_frame(f) gives x and y)" + shown,
             kind="rays", expected=np.array(tilted_edges)),
    ]


def _frame_tangents(f):
    T = contact_frame(f / np.linalg.norm(f))
    return T[:, 0], T[:, 1]


def _pyramid(f, scale, angles, tangents=None):
    x, y = _frame_tangents(f) if tangents is None else tangents
    return np.array([f + scale * (np.cos(a) * x + np.sin(a) * y) for a in angles])


def _planar_edges(f, scale):
    x = _frame_tangents(f)[0]
    return np.array([f + scale * x, f - scale * x])


def _edges_unscaled(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    return _planar_edges(f, mu) if f.size == 2 else _pyramid(f, mu, np.arange(4) * np.pi / 2)


def _edges_degrees(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 3:
        return _pyramid(f, mu * np.linalg.norm(f), np.arange(4) * np.pi / 2)
    a = np.degrees(np.arctan(mu))
    return np.array([[[np.cos(s * a), -np.sin(s * a)], [np.sin(s * a), np.cos(s * a)]] @ f for s in (1, -1)])


def _edges_mu_as_angle(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 2:
        return np.array([[[np.cos(s * mu), -np.sin(s * mu)], [np.sin(s * mu), np.cos(s * mu)]] @ f for s in (1, -1)])
    return _pyramid(f, np.tan(mu) * np.linalg.norm(f), np.arange(4) * np.pi / 2)


def _edges_circumscribed(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 2:
        return _planar_edges(f, mu * np.linalg.norm(f))
    return _pyramid(f, mu * np.linalg.norm(f) / np.cos(np.pi / 4), np.arange(4) * np.pi / 2)


def _edges_linspace(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 2:
        return _planar_edges(f, mu * np.linalg.norm(f))
    return _pyramid(f, mu * np.linalg.norm(f), np.linspace(0, 2 * np.pi, 4))


def _edges_world_axes(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 2:
        return _planar_edges(f, mu * np.linalg.norm(f))
    return _pyramid(f, mu * np.linalg.norm(f), np.arange(4) * np.pi / 2, (np.array([1.0, 0, 0]), np.array([0, 1.0, 0])))


def _edges_two_in_3d(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return f[None]
    if f.size == 2:
        return _planar_edges(f, mu * np.linalg.norm(f))
    return _pyramid(f, mu * np.linalg.norm(f), [0.0, np.pi])


def _edges_inward(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return -f[None]
    if f.size == 2:
        return -_planar_edges(f, mu * np.linalg.norm(f))
    return -_pyramid(f, mu * np.linalg.norm(f), np.arange(4) * np.pi / 2)


def _edges_none_at_zero(f, mu):
    f = np.asarray(f, float)
    if mu == 0:
        return np.zeros((0, f.size))
    if f.size == 2:
        return _planar_edges(f, mu * np.linalg.norm(f))
    return _pyramid(f, mu * np.linalg.norm(f), np.arange(4) * np.pi / 2)


UNSCALED_TANGENT = Mistake("unscaled tangent", "your edges are f +- mu*t with a unit tangent t: the tangential part must be "
                           "mu*|f|*t (mu times the normal part), so scale the tangent by |f|", _edges_unscaled)
DEGREES = Mistake("degrees", "you rotated f by atan(mu) in degrees: np.arctan returns radians and np.cos/np.sin take radians",
                  _edges_degrees)
MU_AS_ANGLE = Mistake("mu as angle", "you used mu itself as the cone's half-angle: the half-angle is atan(mu) "
                      "(mu is the tangent of that angle: tangential part = mu * normal part)", _edges_mu_as_angle)
CIRCUMSCRIBED = Mistake("circumscribed", "your pyramid is circumscribed (edges mu/cos(pi/4) from f, outside the cone): the "
                        "homework's pyramid is inscribed, every edge f + mu*|f|*t lies on the cone", _edges_circumscribed)
LINSPACE = Mistake("linspace", "np.linspace(0, 2*pi, 4) ends at 2*pi, the angle 0 again: 3 distinct edges 120 degrees apart. "
                   "Use the angles 2*pi*j/4, j = 0..3 (np.arange(4) * np.pi / 2, or endpoint=False)", _edges_linspace)
WORLD_AXES = Mistake("world axes", "your tangents are the world x and y axes, perpendicular to f only when f is along z: use "
                     "the tangent axes of contact_frame(f)", _edges_world_axes)
TWO_IN_3D = Mistake("two edges in 3-D", "in 3-D the pyramid has 4 edges (f +- mu|f|x and f +- mu|f|y), not the 2 of a planar cone",
                    _edges_two_in_3d)
INWARD = Mistake("edges reversed", "your edges point against f: cone edges point into the object, along f (f + ..., not -f - ...)",
                 _edges_inward)
NONE_AT_ZERO = Mistake("no edge at mu = 0", "with mu = 0 you returned no edge: the cone is then the ray of f, so return f itself",
                       _edges_none_at_zero)
CONE_MISTAKES = (UNSCALED_TANGENT, DEGREES, MU_AS_ANGLE, CIRCUMSCRIBED, LINSPACE, WORLD_AXES, TWO_IN_3D, INWARD, NONE_AT_ZERO)


@_recorded
@diagnoses(*CONE_MISTAKES)
def check_cone_edges(fn) -> CheckResult:
    """Check ``fn(f, mu)`` -> (k, d) cone edges (an array or a list), 4 pyramid edges in 3-D (lesson 01, exercise 2).

    Edges are judged by the cone they span (:func:`cone_view`): any positive length per edge,
    repeated edges, the pyramid turned about ``f`` by any angle.
    """
    called = calling(fn, ("keep", "keep"))

    def viewed(f, mu):
        return cone_view(f, called(f, mu))

    viewed.__wrapped__ = fn
    return run_check("check_cone_edges", viewed, _cone_cases())
