"""Exercise checks of lesson 04: visible cases, hints, catalogued mistakes, forbidden references and the
check functions (hidden cases: ``instructor/hidden/lesson04.py``).

Every catalogued mistake (``*_MISTAKES``) is written here with numpy, :func:`gradelib.geometry.contact_frame`,
:func:`gradelib.geometry.cross_matrix` and :func:`gradelib.socp.solve_socp_canonical` (a solver of canonical
data the learner builds), never with a function an exercise forbids, so that its diagnosis also runs where the
references refuse (a learner's kernel, the grader). ``tests/test_checks_lesson04.py`` checks that each one
fails its check and gets its own diagnosis, and that the valid alternatives pass.
"""

from __future__ import annotations


import numpy as np

from .. import socp
from ..geometry import contact_frame, cross_matrix
from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check

_MAPS = ("gradelib.socp.grasp_map", "gradelib.socp.socp_canonical_form", "gradelib.metrics.soft_grasp_map",
         "gradelib.metrics.soft_finger_basis")
"""The course's grasp maps (the canonical form's F holds one; a soft-finger map holds the hard-contact columns)."""
_OPTIMISERS = ("gradelib.socp.grasp_optimization", "gradelib.socp.grasp_optimization_cvxpy", "gradelib.socp._FastSolver",
               "gradelib.socp.precompute_force_closure")
"""The course's min-max-force solvers (the precomputed heuristic is exact on the axes)."""

forbids("check_grasp_map", *_MAPS)
forbids("check_canonical_form", *_MAPS)
forbids("check_grasp_optimization", *_OPTIMISERS, *_MAPS)
forbids("check_precompute", *_OPTIMISERS, *_MAPS)


def two_finger_hold(mu: float, weight: float = 1.0, r: float = 0.05):
    """Two opposed fingers on the x axis holding ``weight`` (N) against gravity -z (lesson 04).

    Returns ``(normals, points, mu, wrench_ext)``.
    """
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    points = np.array([[-r, 0.0, 0.0], [r, 0.0, 0.0]])
    return normals, points, mu, np.array([0.0, 0.0, -weight, 0.0, 0.0, 0.0])


def ring_grasp(radius: float = 0.04):
    """Three fingers 120 degrees apart on a horizontal ring, inward normals (lesson 04)."""
    a = 2 * np.pi * np.arange(3) / 3
    points = radius * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    return -points, points


def frictionless_pull():
    """One frictionless planar finger, inward normal (1, 0) at (-1, 0), pushed along +x (lesson 04).

    Only the pull ``f = (-1, 0)`` would balance it: with ``f_n >= 0`` no admissible forces exist.
    Returns ``(normals, points, mu, wrench_ext)``.
    """
    return np.array([[1.0, 0.0]]), np.array([[-1.0, 0.0]]), 0.0, np.array([1.0, 0.0, 0.0])


def frictionless_support(push: float = 1.0, r: float = 0.05):
    """:func:`two_finger_hold` fingers (mu = 0.5) and a frictionless support under the object, pushed up (lesson 04).

    The support (normal +z at ``(0, 0, -r)``) can only push up, so against the upward push
    ``push`` (N) it rests and each finger carries ``push / 2`` by friction: the optimum's largest
    force is ``(push / 2) sqrt(1 + 1/mu^2)``. The homework's program (7), without ``f_n >= 0``,
    lets the support pull instead. Returns ``(normals, points, friction_coeffs, wrench_ext)``.
    """
    normals, points, _, _ = two_finger_hold(0.5, r=r)
    normals = np.vstack([normals, [0.0, 0.0, 1.0]])
    points = np.vstack([points, [0.0, 0.0, -r]])
    return normals, points, np.array([0.5, 0.5, 0.0]), np.array([0.0, 0.0, push, 0.0, 0.0, 0.0])


def uneven_ring():
    """:func:`ring_grasp` with three friction coefficients, 0.2, 0.5 and 0.9, and a slanted load (lesson 04).

    A program that gives every finger one friction coefficient (the first, the mean, the largest)
    finds another optimum. Returns ``(normals, points, friction_coeffs, wrench_ext)``.
    """
    n, p = ring_grasp()
    return n, p, np.array([0.2, 0.5, 0.9]), np.array([1.0, 0.5, -2.0, 0.0, 0.0, 0.0])


def tilted_grasp():
    """Three fingers with tilted normals not of unit length, a load with a torque (lesson 04).

    Returns ``(normals, points, mu, wrench_ext)``.
    """
    normals = np.array([[1.0, 0.2, 0.1], [-1.0, 0.1, 0.0], [0.0, -1.0, 0.2]])
    points = np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.01], [0.0, 0.05, 0.0]])
    return normals, points, 0.7, np.array([0.1, -0.2, -1.0, 0.002, 0.0, 0.001])


def scaled_hold():
    """:func:`two_finger_hold` (mu = 0.5, 2 N) with normals of length 3 (lesson 04): only their direction counts."""
    normals, points, mu, w = two_finger_hold(0.5, weight=2.0)
    return 3.0 * normals, points, mu, w


def topped_ring():
    """:func:`ring_grasp` (mu = 0.6) and a frictionless finger on top pushing down (lesson 04).

    Returns ``(normals, points, friction_coeffs)``.
    """
    n, p = ring_grasp()
    return np.vstack([n, [0.0, 0.0, -1.0]]), np.vstack([p, [0.0, 0.0, 0.04]]), np.array([0.6, 0.6, 0.6, 0.0])


def planar_triangle():
    """Three planar fingers 120 degrees apart on a unit circle, inward normals, mu = 0.5 (lesson 04).

    In force closure: it resists every planar unit wrench. Returns ``(normals, points, mu)``.
    """
    a = 2 * np.pi * np.arange(3) / 3 + 0.3
    points = np.stack([np.cos(a), np.sin(a)], axis=1)
    return -points, points, 0.5


PUSH_HINT = ("a frictionless contact must push: with mu = 0 the cone ||f_t|| <= mu f_n is only the line f_t = 0, "
             "with either sign of f_n, so add f_n >= 0 at every contact")
INFEASIBLE_HINT = ("when no pushing forces in the cones balance the wrench, raise InfeasibleGraspError(message, problem.status) "
                   "(from gradelib.socp); returning None, or indexing the None that a solver step returns "
                   "(TypeError: 'NoneType' object is not subscriptable), is not an answer")


class NoAnswerError(TypeError):
    """A learner's function returned ``None`` where the exercise asks for forces (or a function)."""


def _answer(value, what: str):
    if value is None:
        raise NoAnswerError(f"your function returned None instead of {what}")
    return value


# ================================================================ contact frames and programs (for the catalogued mistakes)
def _frames(normals, variant: str = "right") -> np.ndarray:
    """(M, d, d) contact frames of ``normals`` (columns: tangents, normal) as a catalogued mistake builds them."""
    n = np.asarray(normals, dtype=float)
    T = contact_frame(n)
    planar = n.shape[1] == 2
    if variant in ("left", "left planar") and planar:
        T = T * np.array([-1.0, 1.0])  # t = (-n_y, n_x)
    if variant in ("left", "left spatial") and not planar:
        T = T[:, :, [1, 0, 2]]  # tangents swapped
    if variant == "normal first":
        T = np.roll(T, 1, axis=2)
    if variant == "unnormalised":
        T = T.copy()
        T[:, :, -1] = n  # the normal as given
    if variant == "transposed":
        T = np.swapaxes(T, 1, 2)
    if variant == "identity":
        T = np.broadcast_to(np.eye(n.shape[1]), T.shape).copy()
    return T


def _map_of(normals, points, frames="right", torque_sign: float = 1.0, torque_of_frame: bool = True) -> np.ndarray:
    """A grasp map ``[T_i; sign [p_i]x T_i]`` block by block (``torque_of_frame=False``: ``[p_i]x`` alone)."""
    n, p = np.asarray(normals, dtype=float), np.asarray(points, dtype=float)
    T = _frames(n, frames) if isinstance(frames, str) else frames
    blocks = []
    for pi, Ti in zip(p, T):
        if len(pi) == 2:
            cols = Ti if torque_of_frame else np.eye(2)
            torque = pi[0] * cols[1] - pi[1] * cols[0]
        else:
            torque = cross_matrix(pi) @ (Ti if torque_of_frame else np.eye(3))
        blocks.append(np.vstack([Ti, torque_sign * torque]))
    return np.hstack(blocks)


def _program(normals, points, friction_coeffs, wrench_ext, *, frames="right", torque_sign: float = 1.0, push: bool = True,
             objective: str = "max", mu: str = "each", friction: str = "tangential", g_sign: float = -1.0,
             s_column: bool = True) -> tuple:
    """Canonical data ``(h, A, b, c, d, F, g)`` of the min-max-force program, or of a catalogued mistake's variant.

    ``x = [f; s]`` (one epigraph variable; ``objective="sum norms"``: one per contact, ``"sum normals"``: no
    epigraph cones, ``h`` sums the normal components); ``mu="first"`` gives every contact the first friction
    coefficient, ``"one"`` drops it (``||f_t|| <= f_n``); ``friction="whole"`` bounds the whole force.
    """
    n = np.asarray(normals, dtype=float)
    M, d = n.shape
    mus = np.broadcast_to(np.asarray(friction_coeffs, dtype=float), (M,)).copy()
    if mu == "first":
        mus[:] = mus[0]
    elif mu == "one":
        mus[:] = 1.0
    extra = {"max": 1, "sum norms": M, "sum normals": 1}[objective]
    size = M * d + extra
    E = np.eye(size)
    A, b, c, dd = [], [], [], []
    for i in range(M):
        A.append(E[i * d : (i + 1) * d] if friction == "whole" else E[i * d : i * d + d - 1])
        c.append(mus[i] * E[i * d + d - 1])
    if objective != "sum normals":
        for i in range(M):
            A.append(E[i * d : (i + 1) * d])
            c.append(E[M * d + (i if objective == "sum norms" else 0)])
    if push:
        for i in range(M):
            A.append(np.zeros((0, size)))
            c.append(E[i * d + d - 1])
    b = [np.zeros(a.shape[0]) for a in A]
    dd = [0.0] * len(A)
    h = {"max": E[M * d], "sum norms": E[M * d :].sum(axis=0),
         "sum normals": sum(E[i * d + d - 1] for i in range(M))}[objective]
    Phi = _map_of(n, points, frames, torque_sign)
    F = np.hstack([Phi, np.zeros((Phi.shape[0], extra))]) if s_column else Phi
    return h, A, b, c, dd, F, g_sign * np.asarray(wrench_ext, dtype=float)


_SOLVED: dict = {}


def _solve(normals, points, friction_coeffs, wrench_ext, **variant) -> np.ndarray:
    """The optimal ``x`` of :func:`_program`'s data (Clarabel); raises :class:`gradelib.socp.InfeasibleGraspError`.

    Remembered, so the catalogued mistakes that share unit-wrench solutions solve each once."""
    key = (np.asarray(normals, float).tobytes(), np.asarray(points, float).tobytes(),
           np.broadcast_to(np.asarray(friction_coeffs, float), (len(normals),)).tobytes(),
           np.asarray(wrench_ext, float).tobytes(), tuple(sorted(variant.items())))
    if key not in _SOLVED:
        if len(_SOLVED) > 4096:
            _SOLVED.clear()
        h, A, b, c, d, F, g = _program(normals, points, friction_coeffs, wrench_ext, **variant)
        try:
            _SOLVED[key] = socp.solve_socp_canonical(socp.SOCPData(h=h, A=A, b=b, c=c, d=d, F=F, g=g))
        except socp.InfeasibleGraspError as err:
            _SOLVED[key] = err
    x = _SOLVED[key]
    if isinstance(x, Exception):
        raise socp.InfeasibleGraspError("no admissible forces", x.status)
    return x.copy()


def _forces(normals, points, friction_coeffs, wrench_ext, rotate="right", local: bool = False, **variant) -> np.ndarray:
    """World-frame forces (``local=True``: the local ones) of :func:`_solve`, rotated back with ``rotate``'s frames."""
    n = np.asarray(normals, dtype=float)
    M, d = n.shape
    x = _solve(n, points, friction_coeffs, wrench_ext, **variant)
    f = x[: M * d].reshape(M, d)
    if local:
        return f
    frames = variant.get("frames", "right") if rotate == "right" else rotate
    return np.einsum("mij,mj->mi", _frames(n, frames), f)


def _optimal(normals, points, friction_coeffs, wrench_ext) -> np.ndarray:
    """The min-max forces (world frame) without the forbidden references."""
    return _forces(normals, points, friction_coeffs, wrench_ext)


def _largest(forces) -> float:
    return float(np.linalg.norm(np.asarray(forces, dtype=float), axis=1).max())


# ================================================================ exercise 1: the grasp map
def _tangents_turned(Phi):
    """``Phi`` with each spatial contact's tangent axes turned about its normal onto :func:`contact_frame`'s.

    The turn is a rotation of the block's tangent columns (``block[:, :2] @ X``, ``X`` in SO(2)), so
    :func:`gradelib.checks.framework.grasp_map_invariant`, which judges the block, is unchanged: the
    verdict is the same and the returned value (what a failing row shows, and what the diagnosis
    compares) no longer depends on the tangent axes the answer chose. A left-handed frame becomes
    ``[x, -y, n]`` of contact_frame's ``[x, y, n]`` (it still fails: the exercise asks for rotations).
    A block that is no frame's (tangents not orthonormal, not orthogonal to the normal) is left as it is.
    """
    try:
        P = np.array(Phi, dtype=float)
    except (TypeError, ValueError):
        return Phi
    if P.ndim != 2 or P.shape[0] != 6 or P.shape[1] % 3 or not np.isfinite(P).all():
        return Phi
    for i in range(P.shape[1] // 3):
        block = P[:, 3 * i : 3 * i + 3]
        normal = block[:3, 2]
        if np.linalg.norm(normal) < 1e-9:
            continue
        R = contact_frame(normal)
        Q = R[:, :2].T @ block[:3, :2]
        det = np.linalg.det(Q)
        if abs(abs(det) - 1.0) > 1e-9:
            continue
        X = Q.T @ np.diag([1.0, np.sign(det)])
        if not np.allclose(X.T @ X, np.eye(2), atol=1e-9) or np.linalg.det(X) < 0:
            continue
        P[:, 3 * i : 3 * i + 2] = block[:, :2] @ X
    return P


def _grasp_map_cases() -> list:
    two_n, two_p = np.array([[0.0, 1.0], [0.0, -1.0]]), np.array([[0.5, -1.0], [-0.5, 1.0]])
    long_n, long_p = np.array([[0.0, 0.0, 2.0]]), np.array([[0.1, 0.2, 0.0]])
    frame = ("T_i is a rotation (right-handed, det T_i = +1) whose columns are the tangent axes and then the inward "
             "normal n_i / ||n_i||: contact_frame(n_i)")
    return [
        Case("map/planar-one", "planar, one contact", (np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]])),
             "rows (fx, fy, tau): the torque row of contact i is p_i x (T_i f_i), with T_i = [t_i, n_i], t_i = (n_y, -n_x) "
             "(tangent, then normal: a rotation)",
             kind="grasp_map", expected=[[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
        Case("map/spatial-one", "spatial, one contact", (np.array([[-1.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])),
             "stack T_i over [p_i]x T_i (6 x 3 per contact); use cross_matrix(p_i); " + frame
             + " (any tangent axes: 'got' shows yours turned to contact_frame's)",
             kind="grasp_map", expected=_map_of([[-1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])),
        Case("map/order", "two contacts side by side", (two_n, two_p),
             "columns contact by contact: Phi = [block_1, block_2, ...], each block d columns (3 rows in the plane)",
             kind="grasp_map", expected=_map_of(two_n, two_p)),
        Case("map/long-normal", "a normal of length 2", (long_n, long_p),
             "normalise the normal first: the frame's columns have unit length (" + frame + ")",
             kind="grasp_map", expected=_map_of(long_n, long_p)),
    ]


def _map_mistake(**kwargs):
    return lambda normals, points: _map_of(normals, points, **kwargs)


def _map_interleaved(normals, points):
    Phi = _map_of(normals, points)
    M, d = np.shape(points)
    return Phi[:, np.arange(M * d).reshape(M, d).T.ravel()]


MAP_F_CROSS_P = Mistake("f x p", "your torques have the opposite sign: the torque of contact i is p_i x (T_i f_i), "
                        "[p_i]x T_i (planar: p_x f_y - p_y f_x), not f x p", _map_mistake(torque_sign=-1.0))
MAP_INTERLEAVED = Mistake("interleaved", "your columns are interleaved by component: Phi = [block_1, block_2, ...] holds "
                          "the d columns of contact 1, then those of contact 2", _map_interleaved)
MAP_NO_FRAME = Mistake("no frame", "your blocks leave out the contact frame: f_i is in contact i's local frame, so the "
                       "block is [T_i; [p_i]x T_i] with T_i = contact_frame(n_i), not [I; [p_i]x]", _map_mistake(frames="identity"))
MAP_P_ALONE = Mistake("[p]x alone", "your torque rows are [p_i]x alone: the torque of the local force is p_i x (T_i f_i), "
                      "so the block's lower part is [p_i]x T_i", _map_mistake(torque_of_frame=False))
MAP_LEFT_PLANAR = Mistake("left-handed planar", "your planar frame is left-handed: with t = (-n_y, n_x), [t, n] is a "
                          "reflection (det -1); T_i must be a rotation: t = (n_y, -n_x), as contact_frame(n)",
                          _map_mistake(frames="left planar"))
MAP_LEFT_SPATIAL = Mistake("left-handed spatial", "your spatial frame is left-handed (x cross y = -n, det T_i = -1); T_i "
                           "must be a rotation: swap the two tangent axes or reverse one (contact_frame(n) is one)",
                           _map_mistake(frames="left spatial"))
MAP_LEFT = Mistake("left-handed", "your contact frames are left-handed (det T_i = -1): T_i must be a rotation, planar "
                   "t = (n_y, -n_x), spatial x cross y = n (contact_frame(n))", _map_mistake(frames="left"))
MAP_NORMAL_FIRST = Mistake("normal first", "your frames put the normal first: T_i's columns are the tangent axes, then the "
                           "inward normal last (f_n is the last component of f_i)", _map_mistake(frames="normal first"))
MAP_UNNORMALISED = Mistake("unnormalised", "your frames use the normal as given: normalise it first (n_i / ||n_i||), a "
                           "rotation's columns have unit length", _map_mistake(frames="unnormalised"))
MAP_TRANSPOSED_FRAME = Mistake("T transposed", "your blocks use T_i' (object to local) instead of T_i (local to object): "
                               "T_i's columns are the local axes in the object frame", _map_mistake(frames="transposed"))
MAP_TRANSPOSED = Mistake("Phi transposed", "your Phi is transposed: it has one row per wrench component (3 planar, 6 spatial) "
                         "and d columns per contact", lambda normals, points: _map_of(normals, points).T)
MAP_MISTAKES = (MAP_F_CROSS_P, MAP_INTERLEAVED, MAP_NO_FRAME, MAP_P_ALONE, MAP_LEFT_PLANAR, MAP_LEFT_SPATIAL, MAP_LEFT,
                MAP_NORMAL_FIRST, MAP_UNNORMALISED, MAP_TRANSPOSED_FRAME, MAP_TRANSPOSED)


@_recorded
@diagnoses(*MAP_MISTAKES)
def check_grasp_map(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> the grasp map Phi (lesson 04, exercise 1).

    Judged up to each contact's choice of tangent axes: any right-handed frame ``T_i`` (a rotation, as the
    homework's T^(i) and the exercise ask) with the normal last gives a right grasp map
    (:func:`gradelib.checks.framework.grasp_map_invariant`); the values a failing row shows have the tangent
    axes turned to :func:`gradelib.geometry.contact_frame`'s (:func:`_tangents_turned`).
    """
    called = calling(fn, ("vectors", "vectors"))
    return run_check("check_grasp_map", lambda *args: _tangents_turned(_answer(called(*args), "the grasp map")),
                     _grasp_map_cases())


# ================================================================ exercise 2: the canonical form
def _is_vector(v) -> bool:
    try:
        return np.asarray(v, dtype=float).ndim == 1
    except (TypeError, ValueError):  # a list of matrices of different shapes
        return False


def _as_socp_data(value) -> "socp.SOCPData":
    """Canonical data from :class:`gradelib.socp.SOCPData`, a dict, ``(h, A, b, c, d, F, g)``, or
    the starter's ``solve_socp`` argument order ``(As, bs, cs, ds, F, g, h)`` (with or without the
    cvxpy variable ``x`` first). Scalar ``b_i`` (the starter's ``b = 0``) are broadcast to ``A_i``'s rows."""
    if value is None:
        raise NoAnswerError("your function returned None instead of (h, A, b, c, d, F, g)")
    if isinstance(value, dict):
        value = socp.SOCPData(**{k: value[k] for k in ("h", "A", "b", "c", "d", "F", "g")})
    if not isinstance(value, socp.SOCPData):
        value = list(value)
        if len(value) == 8:  # (x, As, bs, cs, ds, F, g, h): solve_socp's arguments
            value = value[1:]
        if len(value) == 7 and _is_vector(value[6]) and not _is_vector(value[0]):  # (As, bs, cs, ds, F, g, h)
            value = [value[6]] + value[:6]
        value = socp.SOCPData(*value)
    h = np.asarray(value.h, float).ravel()
    A = [np.asarray(a, float).reshape(-1, h.size) for a in value.A]
    return socp.SOCPData(
        h=h, A=A, b=[np.broadcast_to(np.asarray(v, float).ravel(), (a.shape[0],)).copy() for a, v in zip(A, value.b)],
        c=[np.asarray(v, float).ravel() for v in value.c], d=[float(np.asarray(v, float).item()) for v in value.d],
        F=np.asarray(value.F, float), g=np.asarray(value.g, float).ravel(),
    )


def _solved_objective(data):
    """Optimal value h'x of canonical data (any order of x), or None when it cannot be solved."""
    try:
        return float(data.h @ socp.solve_socp_canonical(data))
    except socp.InfeasibleGraspError:
        return None


def _optimum(args) -> float:
    """The min-max optimum (largest force) of a grasp problem ``(normals, points, mu, w_ext)``."""
    return _largest(_optimal(*args))


def _canonical_cases() -> list:
    hold = two_finger_hold(0.5, weight=2.0)
    pull = frictionless_pull()
    support = frictionless_support()
    uneven = uneven_ring()
    tilted = tilted_grasp()
    sign_n, sign_p = ring_grasp()
    signed = (sign_n, sign_p, 0.5, np.array([1.0, 0.0, -1.0, 0.0, 0.0, 0.0]))

    def shapes(value):  # 2M cones suffice here (mu > 0 implies f_n >= 0); the M push cones may be there too
        data = _as_socp_data(value)
        cones = len(data.A)
        return (data.h.shape == (7,) and data.F.shape == (6, 7) and 4 <= cones <= 6
                and len(data.b) == len(data.c) == len(data.d) == cones)

    def infeasible(value):  # only a pull balances: pushing forces cannot, the program must be infeasible
        return _solved_objective(_as_socp_data(value)) is None

    def objective(value):  # h picks one variable (s), in whatever position the learner put it
        h = _as_socp_data(value).h
        return bool(np.count_nonzero(h) == 1 and np.isclose(h.max(), 1.0))

    solves = " (the value is your program's optimum h'x, solved by the check; nan: infeasible)"
    push_cones = PUSH_HINT + " (one more cone per contact, ||0|| <= e_n'x: A_i with no rows, c_i picking f_n)"
    return [
        Case("canon/shapes", "sizes for two contacts", hold,
             "x = [f; s] has M*d + 1 = 7 entries; F = [Phi, 0] is 6 x 7 (a zero column for s); 2M = 4 cones (friction and "
             "epigraph), plus M = 2 push cones ||0|| <= f_n if you add them", judge=shapes),
        Case("canon/objective", "objective picks s", hold, "h = e_s: minimise only the epigraph variable s", judge=objective),
        Case("canon/optimum", "solves the two-finger hold", hold,
             "both cone families are needed: M friction cones ||f_t|| <= mu f_n (A_i picks the d - 1 tangential components, "
             "c_i = mu_i e_n) and M epigraph cones ||f_i|| <= s" + solves, kind="scalar", expected=_optimum(hold)),
        Case("canon/sign", "equality constraints", signed,
             "Phi f + w_ext = 0 means F x = g with F = [Phi 0] and g = -w_ext (three fingers on a ring, where balancing "
             "-w_ext costs less than w_ext; if 'solves the two-finger hold' passed, where both signs cost the same, "
             "the sign of g is the suspect)" + solves, kind="scalar", expected=_optimum(signed)),
        Case("canon/torque", "a load with a torque", tilted,
             "the torque rows of F are [p_i]x T_i (p x f, not f x p); the normals are not of unit length here: normalise "
             "them" + solves, kind="scalar", expected=_optimum(tilted)),
        Case("canon/uneven", "fingers of different friction", uneven,
             "the friction cone of contact i has its own mu_i = friction_coeffs[i] (here 0.2, 0.5 and 0.9)" + solves,
             kind="scalar", expected=_optimum(uneven)),
        Case("canon/pull", "frictionless finger, only a pull balances", pull,
             push_cones + "; here your program must be infeasible", judge=infeasible),
        Case("canon/support", "frictionless support under an upward push", support, push_cones + solves,
             kind="scalar", expected=_optimum(support)),
    ]


def _canonical_mistake(**variant):
    return lambda n, p, mu, w: _program(n, p, mu, w, **variant)


CANON_SIGN = Mistake("g = +w", "your equality constraints have the wrong sign: Phi f + w_ext = 0 is F x = g with "
                     "F = [Phi 0] and g = -w_ext (you balance -w_ext)", _canonical_mistake(g_sign=1.0))
CANON_SUM_NORMALS = Mistake("sum of normal forces", "your program minimises the sum of the normal forces: minimise the "
                            "largest force, the epigraph variable s (h = e_s) with the M cones ||f_i|| <= s",
                            _canonical_mistake(objective="sum normals"))
CANON_SUM_NORMS = Mistake("sum of norms", "your program minimises the sum of the force norms (one epigraph variable per "
                          "contact): minimise the largest force, one variable s with ||f_i|| <= s for every i",
                          _canonical_mistake(objective="sum norms"))
CANON_NO_MU = Mistake("mu left out", "your friction cones leave out mu: ||f_t|| <= mu_i f_n, so c_i = mu_i e_n",
                      _canonical_mistake(mu="one"))
CANON_ONE_MU = Mistake("one mu", "you give every contact the first friction coefficient: the cone of contact i has "
                       "mu_i = friction_coeffs[i]", _canonical_mistake(mu="first"))
CANON_WHOLE_FORCE = Mistake("whole force in the friction cone", "your friction cones bound the whole force, ||f_i|| <= "
                            "mu f_n: A_i picks the d - 1 tangential components only", _canonical_mistake(friction="whole"))
CANON_NO_PUSH = Mistake("no push cones", "frictionless contacts pull in your program, as in the homework's (7): add "
                        "f_n >= 0 at every contact, the M push cones ||0|| <= e_n'x (A_i with no rows, c_i picking f_n)",
                        _canonical_mistake(push=False))
CANON_TORQUE_SIGN = Mistake("f x p in F", "the torque rows of your F have the opposite sign: [p_i]x T_i (p x f), "
                            "not f x p", _canonical_mistake(torque_sign=-1.0))
CANON_NO_FRAMES = Mistake("no frames in F", "your F leaves out the contact frames: f is local, so F = [Phi 0] with Phi's "
                          "blocks [T_i; [p_i]x T_i], T_i = contact_frame(n_i)", _canonical_mistake(frames="identity"))
CANON_UNNORMALISED = Mistake("unnormalised normals", "your F uses the normals as given: normalise them (n_i / ||n_i||) "
                             "before building the frames", _canonical_mistake(frames="unnormalised"))
CANON_NO_S_COLUMN = Mistake("F without s", "your F has no column for s: x = [f; s], so F = [Phi 0] has M d + 1 columns",
                            _canonical_mistake(s_column=False))
CANON_MISTAKES = (CANON_SIGN, CANON_SUM_NORMALS, CANON_SUM_NORMS, CANON_NO_MU, CANON_ONE_MU, CANON_WHOLE_FORCE,
                  CANON_NO_PUSH, CANON_TORQUE_SIGN, CANON_NO_FRAMES, CANON_UNNORMALISED, CANON_NO_S_COLUMN)


def _run_cases(title: str, cases: list, fn_for, hidden_fn) -> CheckResult:
    """Each visible case judged on ``fn_for(case)``'s result, in order, then the registered hidden cases on ``hidden_fn``'s."""
    result = CheckResult(title)
    for case in cases:
        part = run_check(title, fn_for(case), [case], hidden_of="")
        result.rows += part.rows
        result.observed += part.observed
    part = run_check(title, hidden_fn, [], hidden_of=title)
    result.rows += part.rows
    result.observed += part.observed
    return result


@_recorded
@diagnoses(*CANON_MISTAKES)
def check_canonical_form(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> canonical SOCP data.

    The result may be a :class:`gradelib.socp.SOCPData`, a dict, a tuple ``(h, A, b, c, d, F, g)``
    with lists ``A, b, c, d`` over the cones, or the starter's ``solve_socp`` order
    ``(As, bs, cs, ds, F, g, h)`` (lesson 04, exercise 2). Judged by what the data solve to (the
    scalar cases show the optimum ``h'x``), so the order of ``x``, the contact frames and the overall
    sign of ``F x = g`` are free.
    """
    fn = calling(fn, ("vectors", "vectors", "coeffs", "keep"))

    def solved(*args):
        value = _solved_objective(_as_socp_data(fn(*args)))
        return np.nan if value is None else value

    return _run_cases("check_canonical_form", _canonical_cases(), lambda case: fn if case.judge is not None else solved, solved)


# ================================================================ exercise 3: the optimisation
def _optimization_cases() -> list:
    hold = two_finger_hold(0.5, weight=2.0)
    pull = frictionless_pull()
    support = frictionless_support()
    tilted = tilted_grasp()
    uneven = uneven_ring()
    scaled = scaled_hold()
    planar = (np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-1.0, 0.0], [1.0, 0.0]]), 1.0, np.array([0.0, -1.0, 0.0]))

    def admissible(args):
        return lambda value: _admissible(value, *args)

    def raised_infeasible(value):
        return isinstance(value, socp.InfeasibleGraspError)

    largest = (" (the value is your forces' largest norm, nan when they are not admissible: equilibrium "
               "Phi f + w_ext = 0, cones and f_n >= 0, world frame)")
    return [
        Case("opt/planar", "homework planar case", planar,
             "return world-frame forces, shape (M, d) or a list of M forces: rotate each local force with T_i "
             "(returning the local-frame forces x[:-1].reshape(M, d) is the common bug)", expected=[[0.5, 0.5], [-0.5, 0.5]]),
        Case("opt/admissible", "equilibrium and cones (3-D)", tilted,
             "check Phi f + w_ext = 0 (torques p x f) and ||f_t|| <= mu f_n for your solution (the normals are not of "
             "unit length here: normalise them)", judge=admissible(tilted)),
        Case("opt/hold", "two-finger hold optimum", hold,
             f"each finger carries W/2 = 1 N by friction with f_n = W/(2 mu) = 2 N, so the largest force is "
             f"(W/2) sqrt(1 + 1/mu^2) = {_optimum(hold):.3f} N: check that your forces balance the weight "
             "(Phi f + w_ext = 0, world frame) inside the cones" + largest, kind="scalar", expected=_optimum(hold)),
        Case("opt/tilted-best", "three fingers, min-max optimum", tilted,
             "a value above the optimum: your forces are admissible but not the min-max ones: minimise max_i ||f_i|| "
             "(epigraph variable s), not a sum of norms or normal forces (minimising a sum gives the same forces on the "
             "two-finger hold, not here); nan: fix 'equilibrium and cones (3-D)' first" + largest,
             kind="scalar", expected=_optimum(tilted)),
        Case("opt/uneven", "fingers of different friction", uneven,
             "each contact has its own friction coefficient, friction_coeffs[i] (here 0.2, 0.5 and 0.9): the grippier "
             "fingers carry more" + largest, kind="scalar", expected=_optimum(uneven)),
        Case("opt/long-normals", "normals of length 3", scaled,
             "only the normals' directions count: normalise them (n_i / ||n_i||) before building the frames; the answer "
             "is the two-finger hold's" + largest, kind="scalar", expected=_optimum(scaled)),
        Case("opt/pull", "frictionless finger, only a pull balances", pull,
             PUSH_HINT + "; then cvxpy reports the problem infeasible: " + INFEASIBLE_HINT, judge=raised_infeasible),
        Case("opt/support", "frictionless support under an upward push", support, PUSH_HINT + largest,
             kind="scalar", expected=_optimum(support)),
    ]


def _admissible(forces, normals, points, mu, w, tol=1e-5) -> bool:
    """:func:`gradelib.socp.is_admissible` (relative to the problem's force scale) at a solver's tolerance.

    False for a missing answer, an exception, or forces of the wrong shape or kind.
    """
    if forces is None or isinstance(forces, BaseException):
        return False
    try:
        f = np.asarray(forces, float)
    except (TypeError, ValueError):
        return False
    if f.shape != np.shape(points):
        return False
    try:
        return socp.is_admissible(f, normals, points, mu, w, tol)
    except ValueError:  # NaN or infinite forces
        return False


def _largest_if_admissible(fn):
    """``fn``'s largest force norm where its forces are admissible, else nan (a clear error for None)."""
    def value(*args):
        forces = _answer(fn(*args), "the forces (an (M, d) array or a list of M forces)")
        return _largest(forces) if _admissible(forces, *args) else np.nan

    return value


def _catching_infeasible(fn):
    """``fn`` whose :class:`gradelib.socp.InfeasibleGraspError` is returned (for the cases that expect it)."""
    def wrapped(*args):
        try:
            return fn(*args)
        except socp.InfeasibleGraspError as err:
            return err

    return wrapped


def _opt_mistake(**variant):
    return lambda n, p, mu, w: _forces(n, p, mu, w, **variant)


def _opt_none(n, p, mu, w):
    try:
        return _optimal(n, p, mu, w)
    except socp.InfeasibleGraspError:
        return None  # the starter's solve_socp returns None


def _opt_with_s(n, p, mu, w):
    return _solve(n, p, mu, w)  # x = [f; s], local forces and the epigraph variable


OPT_LOCAL = Mistake("local-frame forces", "your forces are in the contacts' local frames (x[:-1].reshape(M, d)): "
                    "return world-frame forces, T_i f_i for every contact", _opt_mistake(local=True))
OPT_SIGN = Mistake("Phi f = w_ext", "your forces balance -w_ext: the equilibrium is Phi f + w_ext = 0", _opt_mistake(g_sign=1.0))
OPT_SUM_NORMS = Mistake("sum of norms", "you minimise the sum of the force norms: minimise the largest, max_i ||f_i|| "
                        "(one epigraph variable s with ||f_i|| <= s)", _opt_mistake(objective="sum norms"))
OPT_SUM_NORMALS = Mistake("sum of normal forces", "you minimise the sum of the normal forces: minimise the largest force "
                          "norm, max_i ||f_i|| (epigraph variable s)", _opt_mistake(objective="sum normals"))
OPT_NO_PUSH = Mistake("no f_n >= 0", "frictionless contacts pull in your program, as in the homework's (7): add f_n >= 0 "
                      "at every contact (the cone alone allows either sign when mu_i = 0)", _opt_mistake(push=False))
OPT_NONE = Mistake("None for infeasible", "your function returns None (or fails on the solver's None) where no forces "
                   "exist: " + INFEASIBLE_HINT, _opt_none)
OPT_ONE_MU = Mistake("one mu", "you give every contact the first friction coefficient: contact i's cone has "
                     "mu_i = friction_coeffs[i]", _opt_mistake(mu="first"))
OPT_T_TRANSPOSED = Mistake("T_i' f_i", "you rotate the local forces with T_i' (object to local): the world-frame "
                           "force is T_i f_i", _opt_mistake(rotate="transposed"))
OPT_WITH_S = Mistake("x returned", "you return x itself: the forces are x[:-1] (drop s), reshaped to (M, d) and rotated "
                     "to the world frame with T_i", _opt_with_s)
OPT_UNNORMALISED = Mistake("unnormalised normals", "your frames use the normals as given: normalise them (n_i / ||n_i||) "
                           "before building T_i", _opt_mistake(frames="unnormalised"))
OPT_TORQUE_SIGN = Mistake("f x p", "the torque rows of your grasp map have the opposite sign: [p_i]x T_i (p x f), "
                          "not f x p", _opt_mistake(torque_sign=-1.0))
OPT_NO_FRAMES = Mistake("no frames", "your program leaves out the contact frames: the cones hold in each contact's local "
                        "frame (normal last), so Phi's blocks are [T_i; [p_i]x T_i] and the forces T_i f_i",
                        _opt_mistake(frames="identity"))
OPT_MISTAKES = (OPT_LOCAL, OPT_SIGN, OPT_SUM_NORMS, OPT_SUM_NORMALS, OPT_NO_PUSH, OPT_NONE, OPT_ONE_MU, OPT_T_TRANSPOSED,
                OPT_WITH_S, OPT_UNNORMALISED, OPT_TORQUE_SIGN, OPT_NO_FRAMES)


@_recorded
@diagnoses(*OPT_MISTAKES)
def check_grasp_optimization(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> (M, d) forces (lesson 04).

    ``fn`` raises :class:`gradelib.socp.InfeasibleGraspError` when no pushing forces inside the
    cones balance the wrench (the visible case "frictionless finger, only a pull balances"); an
    answer that returns ``None`` there fails that case, and elsewhere is told so (no crash).
    It gets the homework's argument types (lists of arrays, ``friction_coeffs[i]`` per contact)
    or the lesson's, may return an (M, d) array or a list of M world-frame forces, and is judged
    by feasibility (equilibrium, cones, ``f_n >= 0``) and optimality (the largest force norm), so
    any contact frames, formulation and solver will do.
    """
    fn = calling(fn, ("vectors", "vectors", "coeffs", "keep"), passthrough=(socp.InfeasibleGraspError,))
    catching = _catching_infeasible(fn)
    forces = lambda *args: _answer(fn(*args), "the forces (an (M, d) array or a list of M forces)")  # noqa: E731
    largest = _largest_if_admissible(fn)

    def fn_for(case):
        if case.id == "opt/pull":
            return catching
        return largest if case.kind == "scalar" else forces

    return _run_cases("check_grasp_optimization", _optimization_cases(), fn_for, largest)


# ================================================================ exercise 4: precomputation
def _unit_answers(fc, d: int) -> np.ndarray:
    """``fc(u)`` for every signed unit wrench ``u`` (:func:`gradelib.socp.unit_wrenches`), stacked."""
    return np.array([np.asarray(_answer(fc(u), "forces"), float) for u in socp.unit_wrenches(d)])


def _combined(units: np.ndarray, w) -> np.ndarray:
    """``sum_j (w_j)+ units[2j] + (w_j)- units[2j+1]``: the heuristic of the homework's (9) on given unit solutions."""
    w = np.asarray(w, float)
    return np.einsum("j,jmd->md", np.maximum(w, 0.0), units[0::2]) + np.einsum("j,jmd->md", np.maximum(-w, 0.0), units[1::2])


def _precompute_cases() -> list:
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.6)
    rng = np.random.default_rng(106)
    queries = rng.normal(size=(4, 6)) * np.array([1, 1, 1, 0.02, 0.02, 0.02])
    topped = topped_ring()
    topped_queries = np.vstack([[0.0, 0.0, -1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.02, 0.0], queries])
    tri = planar_triangle()
    tri_queries = np.random.default_rng(107).normal(size=(4, 3))
    bound_w = queries[1]
    bound = _largest(_optimal(*ring, bound_w))  # computed here, outside the check's guard
    spread = np.array([0.6, -0.5, -1.0, 0.01, 0.015, -0.01])  # off the axes: the optimum is well below the combination

    def admissible_on(grasp, ws):
        return lambda fc: all(_admissible(fc(w), *grasp, w) for w in ws)

    def uses_negative_parts(fc):
        w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        return _admissible(fc(w), *ring, w) and _admissible(fc(-w), *ring, -w)

    def scales(fc):
        w = queries[0]
        return bool(np.allclose(np.asarray(fc(3.0 * w), float), 3.0 * np.asarray(fc(w), float), rtol=1e-6, atol=1e-9))

    def no_better_than_optimum(fc):
        return _largest(fc(bound_w)) >= bound * (1 - 1e-5)

    def combines(fc):  # fc(w) is the combination of fc's own answers on the unit wrenches
        units = _unit_answers(fc, 3)
        for w in (spread, queries[2], queries[3]):
            got = np.asarray(fc(w), float)
            if got.shape != units.shape[1:] or not np.allclose(got, _combined(units, w), rtol=1e-6, atol=1e-9 * max(1.0, np.abs(got).max())):
                return False
        return True

    return [
        Case("pre/admissible", "balances random wrenches", ring,
             "f = sum_j (w_j)+ f_j^+ + (w_j)- f_j^-: combine the 12 precomputed solutions with the positive and negative "
             "parts (+e_j gives f_j^+ and -e_j gives f_j^-, in that order for each j)", judge=admissible_on(ring, queries)),
        Case("pre/negative", "negative components", ring,
             "(x)- = max(0, -x) is the size of the negative part: use the solution solved for -e_j with it (-f_j^+ pulls: "
             "it is not the solution for -e_j)", judge=uses_negative_parts),
        Case("pre/scaling", "positive scaling", ring, "the heuristic is positively homogeneous: f(3 w) = 3 f(w)", judge=scales),
        Case("pre/bound", "never below the optimum", ring,
             "a combination of feasible solutions can not beat the SOCP optimum; check your signs", judge=no_better_than_optimum),
        Case("pre/combination", "answers from the 12 solutions", ring,
             "force_closure(w) must be the combination sum_j (w_j)+ f_j^+ + (w_j)- f_j^- of the solutions precomputed "
             "once for the unit wrenches (force_closure(e_j) is f_j^+): solving a new SOCP for every w is what the "
             "exercise avoids (its optimum is below the combination off the axes)", judge=combines),
        Case("pre/frictionless", "a frictionless finger on top", topped,
             PUSH_HINT + ": every precomputed f_j^+ and f_j^- must push, so solve the 12 unit-wrench problems with it",
             judge=admissible_on(topped, topped_queries)),
        Case("pre/axes", "exact on the axes (frictionless finger on top)", topped,
             "on an axis, w = a e_j (here a = 2), the heuristic returns a f_j^+, the optimum: the unit-wrench solutions "
             "must be the min-max optima, each friction_coeffs[i] at its contact, f_n >= 0 (the value is your largest "
             "force over the optimum's for +2 e_1, -2 e_1, ..., -2 e_6: 1 on every axis)", kind="array", expected=np.ones(12)),
        Case("pre/planar", "a planar grasp", tri,
             "planar grasps have 3 wrench components, so 6 unit wrenches +-e_1, +-e_2, +-e_3 (from the shape of the "
             "normals, not a fixed 6)", judge=admissible_on(tri, tri_queries)),
    ]


def _axis_optima(grasp) -> np.ndarray:
    """The optimum's largest force for ``2 u``, every signed spatial unit wrench ``u`` (case "exact on the axes")."""
    return np.array([_optimum((*grasp, 2.0 * u)) for u in socp.unit_wrenches(3)])


def _on_axes(fc, optima) -> np.ndarray:
    """The largest force of ``fc(2 u)`` over the optimum's, for every signed spatial unit wrench ``u``."""
    return np.array([_largest(_answer(fc(2.0 * u), "forces")) for u in socp.unit_wrenches(3)]) / optima


def _pre_mistake(units_of, combine=None):
    """A precomputation from ``units_of(n, p, mu)`` (its 2n unit-wrench solutions) and a combination rule."""
    combine = combine or _combined

    def precompute(n, p, mu):
        units = units_of(np.asarray(n, float), np.asarray(p, float), mu)
        return lambda w: combine(units, np.asarray(w, float))

    return precompute


def _units(**variant):
    return lambda n, p, mu: np.array([_forces(n, p, mu, u, **variant) for u in socp.unit_wrenches(n.shape[1])])


def _pre_resolve(n, p, mu):
    return lambda w: _optimal(n, p, mu, w)


def _combine_positive_only(units, w):
    return np.einsum("j,jmd->md", np.maximum(w, 0.0), units[0::2])


def _combine_abs(units, w):
    return np.einsum("j,jmd->md", np.abs(w), units[0::2])


def _combine_signed(units, w):
    return np.einsum("j,jmd->md", w, units[0::2])


def _combine_swapped(units, w):
    return np.einsum("j,jmd->md", np.maximum(w, 0.0), units[1::2]) + np.einsum("j,jmd->md", np.maximum(-w, 0.0), units[0::2])


def _combine_blocks(units, w):  # solutions taken as [+e_1 .. +e_n, -e_1 .. -e_n] from the interleaved unit_wrenches order
    n = len(w)
    return np.einsum("j,jmd->md", np.maximum(w, 0.0), units[:n]) + np.einsum("j,jmd->md", np.maximum(-w, 0.0), units[n:])


def _combine_unweighted(units, w):
    return np.einsum("j,jmd->md", (w > 0).astype(float), units[0::2]) + np.einsum("j,jmd->md", (w < 0).astype(float), units[1::2])


def _pre_spatial_only(n, p, mu):
    n = np.asarray(n, float)
    units = np.array([_optimal(n, p, mu, u) for u in socp.unit_wrenches(3)])  # 12 unit wrenches whatever the dimension
    return lambda w: _combined(units, w)


PRE_RESOLVE = Mistake("re-solved per query", "your force_closure solves a new SOCP for every wrench: precompute the 12 "
                      "unit-wrench solutions once and return sum_j (w_j)+ f_j^+ + (w_j)- f_j^- (the exercise's point is "
                      "to avoid a solve per query)", _pre_resolve)
PRE_POSITIVE_ONLY = Mistake("positive parts only", "you use only the positive parts (w_j)+: a negative component needs "
                            "(w_j)- f_j^-, with (x)- = max(0, -x)", _pre_mistake(_units(), _combine_positive_only))
PRE_ABS = Mistake("|w_j| f_j^+", "you weight f_j^+ by |w_j| for either sign: a negative component uses the solution for "
                  "-e_j, (w_j)- f_j^-", _pre_mistake(_units(), _combine_abs))
PRE_SIGNED = Mistake("w_j f_j^+", "you use w_j f_j^+ (or -f_j^+ for -e_j) for a negative w_j: -f_j^+ pulls; the solution "
                     "for -e_j must be solved for, f_j^-", _pre_mistake(_units(), _combine_signed))
PRE_SWAPPED = Mistake("parts swapped", "you pair (w_j)+ with f_j^- and (w_j)- with f_j^+: +e_j's solution goes with the "
                      "positive part", _pre_mistake(_units(), _combine_swapped))
PRE_BLOCKS = Mistake("unit order", "your unit-wrench solutions are read in another order than they were solved: "
                     "gradelib.socp.unit_wrenches gives +e_1, -e_1, +e_2, -e_2, ... (interleaved)",
                     _pre_mistake(_units(), _combine_blocks))
PRE_UNWEIGHTED = Mistake("unweighted", "you add the unit solutions without their weights: f_j^+ is multiplied by "
                         "(w_j)+ and f_j^- by (w_j)-", _pre_mistake(_units(), _combine_unweighted))
PRE_NO_PUSH = Mistake("no f_n >= 0", "your unit-wrench solutions let a frictionless contact pull (the homework's (7)): "
                      "solve them with f_n >= 0 at every contact", _pre_mistake(_units(push=False)))
PRE_ONE_MU = Mistake("one mu", "your unit-wrench problems give every contact the first friction coefficient: contact i "
                     "has friction_coeffs[i]", _pre_mistake(_units(mu="first")))
PRE_SUM_OBJECTIVE = Mistake("not min-max", "your unit-wrench solutions are not the min-max optima (they minimise a sum): "
                            "solve min max_i ||f_i|| for each +-e_j", _pre_mistake(_units(objective="sum normals")))
PRE_SPATIAL_ONLY = Mistake("spatial only", "your precomputation always uses 12 unit wrenches: a planar grasp has 3 wrench "
                           "components and 6 unit wrenches (take n from the grasp's dimension)", _pre_spatial_only)
PRE_MISTAKES = (PRE_RESOLVE, PRE_POSITIVE_ONLY, PRE_ABS, PRE_SIGNED, PRE_SWAPPED, PRE_BLOCKS, PRE_UNWEIGHTED, PRE_NO_PUSH,
                PRE_ONE_MU, PRE_SUM_OBJECTIVE, PRE_SPATIAL_ONLY)


@_recorded
@diagnoses(*PRE_MISTAKES)
def check_precompute(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs)`` -> ``force_closure(wrench_ext)`` (lesson 04).

    ``force_closure(w)`` may return an (M, d) array or a list of M forces (the starter's). It must be the
    homework's (9), ``sum_j (w_j)+ f_j^+ + (w_j)- f_j^-`` on solutions precomputed once (case "answers from
    the 12 solutions": ``force_closure(w)`` equals that combination of ``force_closure(+-e_j)``; an answer that
    solves a new SOCP per query does not), admissible, and exact on the axes.
    """
    cases = _precompute_cases()
    fn = calling(fn, ("vectors", "vectors", "coeffs"))
    built = {}

    def run(*args):  # one precomputation per grasp, shared by the cases on that grasp
        key = tuple(np.asarray(a, float).tobytes() for a in args)
        if key not in built:
            fc = _answer(fn(*args), "a function force_closure(wrench_ext)")
            if not callable(fc):
                raise TypeError(f"your function returned a {type(fc).__name__}, not a function force_closure(wrench_ext)")
            built[key] = fc
        return built[key]

    optima = _axis_optima(topped_ring())  # computed here, outside the check's guard

    def fn_for(case):
        return (lambda *args: _on_axes(run(*args), optima)) if case.id == "pre/axes" else run

    return _run_cases("check_precompute", cases, fn_for, run)
