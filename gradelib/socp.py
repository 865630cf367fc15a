"""Grasp-force optimisation as a second-order cone program (homework problem 2).

Taught in lesson ``04_grasp_force_optimization``. Conventions as in :mod:`gradelib.geometry`:
normals point into the object, wrench = (force, torque) about the object origin, local contact
frames from :func:`gradelib.geometry.contact_frame` (3-D: x, y tangent, z the inward normal;
2-D: tangent first, normal second).

The problem: find contact forces ``f^(i)`` (local frames, stacked in ``f``) that balance the
external wrench, ``Phi f + w_ext = 0``, stay inside their friction cones
``||f_t^(i)|| <= mu_i f_n^(i)``, push (``f_n^(i) >= 0``), and minimise the largest force norm
``max_i ||f^(i)||``. The push constraint is implied by the cone when ``mu_i > 0`` but not when
``mu_i = 0``: then the cone is ``||f_t|| <= 0``, the line ``f_t = 0`` with either sign of
``f_n``, and a frictionless finger would pull (the homework's equations (3) and (7) have this
hole). With the epigraph variable ``s >= ||f^(i)||`` for every ``i`` and ``x = [f; s]`` it is the
SOCP

    min h'x  s.t.  ||A_i x + b_i|| <= c_i'x + d_i  (i = 1..3M),   F x = g,

with ``h = e_s``; cones ``1..M`` the friction cones (``A_i`` picks the tangential components of
contact ``i``, ``c_i = mu_i`` times its normal component), cones ``M+1..2M`` the epigraph cones
(``A_i`` picks all of ``f^(i)``, ``c_i = e_s``), cones ``2M+1..3M`` the push cones
``||0|| <= e_n'x`` (``A_i`` an empty 0 x n matrix, ``c_i`` picks the normal component: the
linear constraint ``f_n >= 0`` written as a cone); all ``b_i = 0``, ``d_i = 0``;
``F = [Phi 0]``, ``g = -w_ext``.

Three solvers of the same problem:

* :func:`grasp_optimization_cvxpy`: the readable cvxpy model of the lesson (built per call);
* :func:`solve_socp_canonical`: Clarabel called directly on the canonical data;
* :func:`grasp_optimization`: the fast path. It keeps one Clarabel solver per problem shape
  (contact count, dimension) and only updates its numbers on later calls, so repeated calls
  neither rebuild nor re-analyse the problem.

An infeasible grasp raises :class:`InfeasibleGraspError`, which carries the solver status.

Scale: the problem is positively homogeneous in the wrench (the forces for ``a w_ext``, ``a > 0``,
are ``a`` times those for ``w_ext``) and does not depend on where the object is or on the unit of
length (moving the contacts and the wrench's reference point together, or measuring lengths in
millimetres, changes no force). :func:`grasp_optimization` and :func:`grasp_optimization_cvxpy`
solve a problem outside the solver's accurate range (``SOLVER_RANGE``: wrenches below 0.1 or
above 1e6 in the units below, contacts' RMS radius outside 1e-3..1e3, or their centroid more than
10 radii from the origin) with the contacts centred on their centroid and scaled to unit RMS
radius and the wrench moved to that centre and divided by its largest component, then scale the
forces back; within the range they solve it as posed (so the lessons' forces, which pick one of
several optima when the optimum is not unique, stay those of the solver on the posed problem).
Clarabel's absolute tolerances then mean the same thing for a 1e-8 N load and a 1e8 N one, 1 mm
from the origin or 1 km (``tests/test_socp.py`` measures that the posed problem is solved to
1e-6 relative from 0.01 N up, for radii 1e-3..1e2). :func:`is_admissible` is relative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .geometry import contact_frame, cross_matrix, wrench
from .validation import (
    ArgumentTypeError,
    as_bool,
    as_choice,
    as_coefficients,
    as_count,
    as_float_array,
    as_positive,
    as_unit_vectors,
    as_vectors,
)

__all__ = [
    "InfeasibleGraspError",
    "SOCPData",
    "grasp_map",
    "socp_canonical_form",
    "solve_socp_canonical",
    "solve_socp",
    "grasp_optimization",
    "grasp_optimization_cvxpy",
    "precompute_force_closure",
    "unit_wrenches",
    "is_admissible",
]


class InfeasibleGraspError(RuntimeError):
    """No contact forces inside the friction cones balance the external wrench.

    Attributes
    ----------
    status : str
        The solver's status (for example ``"PrimalInfeasible"``) or a reason.
    """

    def __init__(self, message: str, status: str):
        super().__init__(f"{message} (solver status: {status})")
        self.status = status


@dataclass(frozen=True)
class SOCPData:
    """Canonical SOCP data ``min h'x s.t. ||A_i x + b_i|| <= c_i'x + d_i, F x = g``.

    ``A``, ``b``, ``c``, ``d`` are lists with one entry per cone: friction cones first (contact
    order), then the epigraph cones, then the push cones ``||0|| <= f_n`` (``A_i`` of shape
    ``(0, n)``). ``x = [f; s]``, ``f`` the local-frame forces stacked contact by contact.
    """

    h: np.ndarray
    A: list
    b: list
    c: list
    d: list
    F: np.ndarray
    g: np.ndarray

    def __post_init__(self):
        h = as_float_array(self.h, "h")
        F = as_float_array(self.F, "F")
        g = as_float_array(self.g, "g")
        if h.ndim != 1 or h.size == 0:
            raise ValueError(f"h must be a non-empty vector (the cost of x), got shape {h.shape}")
        if F.ndim != 2 or F.shape[1] != h.size:
            raise ValueError(f"F must have shape (p, {h.size}) to match h, got {F.shape}")
        if g.shape != (F.shape[0],):
            raise ValueError(f"g must have shape ({F.shape[0]},) to match F, got {g.shape}")
        lists = {}
        for name in ("A", "b", "c", "d"):
            value = getattr(self, name)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
                raise ArgumentTypeError(f"{name} must be a list with one entry per cone, got {type(value).__name__}")
            lists[name] = list(value)
        if len({len(v) for v in lists.values()}) > 1:
            raise ValueError("A, b, c and d must have one entry per cone each, got lengths "
                             + ", ".join(f"{k} {len(v)}" for k, v in lists.items()))
        for i, (Ai, bi, ci, di) in enumerate(zip(lists["A"], lists["b"], lists["c"], lists["d"])):
            Ai = as_float_array(Ai, f"A[{i}]").reshape(-1, h.size) if np.size(Ai) else np.zeros((0, h.size))
            if np.shape(as_float_array(ci, f"c[{i}]")) != (h.size,):
                raise ValueError(f"c[{i}] must have shape ({h.size},), got {np.shape(ci)}")
            if as_float_array(bi, f"b[{i}]").size not in (1, Ai.shape[0]):  # a scalar b_i (the starter's 0) broadcasts
                raise ValueError(f"b[{i}] must be a number or have {Ai.shape[0]} entries (the rows of A[{i}]), got {np.size(bi)}")
            if as_float_array(di, f"d[{i}]").size != 1:
                raise ValueError(f"d[{i}] must be a number, got shape {np.shape(di)}")
        for name, value in (("h", h), ("F", F), ("g", g)):
            object.__setattr__(self, name, value)

    @property
    def num_contacts(self) -> int:
        """Number of contacts M (from the variable count ``M d + 1``)."""
        return (self.F.shape[1] - 1) // self.dim

    @property
    def dim(self) -> int:
        """Force dimension per contact (2 planar, 3 spatial), from the 3 or 6 equilibrium rows."""
        return 2 if self.F.shape[0] == 3 else 3


_NO_FRICTION = object()  # grasp_map's marker: no friction_coeffs argument (None is a caller's bad value)


def _grasp_inputs(grasp_normals, points, friction_coeffs=_NO_FRICTION, normals_name="grasp_normals"):
    """Validated ``(normals, points, mus)``; ``(normals, points)`` when no ``friction_coeffs`` is passed."""
    normals = as_unit_vectors(grasp_normals, normals_name, ndim=2)
    points = as_vectors(points, "points", ndim=2)
    if normals.shape[0] == 0:
        raise ValueError(f"{normals_name} must hold at least one contact, got shape {normals.shape}")
    if points.shape != normals.shape:
        raise ValueError(f"points must have the shape of {normals_name} {normals.shape}, got {points.shape}")
    if friction_coeffs is _NO_FRICTION:
        return normals, points
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (normals.shape[0],))
    return normals, points, mus


def _wrench_input(wrench_ext, dim: int) -> np.ndarray:
    w = as_float_array(wrench_ext, "wrench_ext")
    n = 3 if dim == 2 else 6
    if w.shape != (n,):
        raise ValueError(f"wrench_ext must have shape ({n},) for {'planar' if dim == 2 else 'spatial'} contacts, got {w.shape}")
    return w


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` for vectors of length 2 (the scalar z-component, as a length-1 array) or 3."""
    if a.shape[-1] == 2:
        return np.atleast_1d(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])
    return np.cross(a, b)


#: Where the min-max-force SOCP is solved as posed (else in normalised units): the wrench's
#: largest component in normalised units, the contacts' RMS radius, and their centroid's
#: distance from the origin in radii.
SOLVER_RANGE = {"wrench": (0.1, 1e6), "radius": (1e-3, 1e3), "centroid_radii": 10.0}


def _norm(v: np.ndarray) -> float:
    """Euclidean norm of a vector without overflow or underflow (scaled by its largest entry)."""
    big = float(np.abs(v).max()) if v.size else 0.0
    return big * float(np.sqrt(np.sum((v / big) ** 2))) if big > 0 else 0.0


def _centre_and_radius(points: np.ndarray):
    """Centroid of the contacts and their RMS distance from it (overflow-safe)."""
    centre = points.mean(axis=0)
    return centre, _norm(points - centre) / np.sqrt(len(points))


def _solver_units(points: np.ndarray, w: np.ndarray):
    """``(points, w, 1.0)`` within ``SOLVER_RANGE``, else :func:`_normalised_problem`'s answer."""
    unit_points, unit_w, magnitude = _normalised_problem(points, w)
    centre, radius = _centre_and_radius(points)
    lo, hi = SOLVER_RANGE["wrench"]
    r_lo, r_hi = SOLVER_RANGE["radius"]
    if lo <= magnitude <= hi and r_lo <= radius <= r_hi and _norm(centre) <= SOLVER_RANGE["centroid_radii"] * radius:
        return points, w, 1.0
    return unit_points, unit_w, magnitude


def _normalised_problem(points: np.ndarray, w: np.ndarray):
    """The grasp in scale-free units: ``(points', w', magnitude)``.

    ``points' = (points - c) / L`` with ``c`` the centroid and ``L`` the RMS radius (1 when all
    contacts coincide); ``w'`` is ``w_ext`` with its torque taken about ``c`` (``tau - c x f``),
    divided by ``L``, then the whole wrench divided by ``magnitude``, its largest component (1 for
    a zero wrench). Forces balancing ``w'`` at ``points'``, times ``magnitude``, balance ``w_ext``
    at ``points``: ``sum (p_i - c) x f_i / L + (tau - c x f) / L = (sum p_i x f_i + tau) / L``
    when ``sum f_i = -f``.
    """
    d = points.shape[1]
    centre, length = _centre_and_radius(points)
    if length == 0.0:
        length = 1.0
    f, tau = w[:d], w[d:]
    with np.errstate(over="ignore", invalid="ignore"):
        moment = _cross(centre / length, f)  # (c x f) / L, without forming c x f when |c| is huge
        w_c = np.concatenate([f, tau / length - moment])
    magnitude = float(np.abs(w_c).max())
    if not np.isfinite(magnitude):
        raise ValueError("wrench_ext is too large: its torque about the contacts' centroid overflows")
    if magnitude == 0.0:
        magnitude = 1.0
    return (points - centre) / length, w_c / magnitude, magnitude


def grasp_map(normals, points) -> np.ndarray:
    """The grasp map Phi: ``Phi f`` is the wrench of the local-frame contact forces ``f``.

    ``Phi = [T_1 ... T_M; [p_1]x T_1 ... [p_M]x T_M]`` in 3-D (6 x 3M), and in the plane the
    torque row of contact ``i`` is ``p_i x (T_i f_i)`` (3 x 2M). ``T_i`` is the contact frame of
    normal ``i``. Equilibrium with an external wrench is ``Phi f + w_ext = 0``.

    Parameters
    ----------
    normals : array_like, shape (M, d)
        Inward contact normals.
    points : array_like, shape (M, d)
        Contact points in the object frame.

    Examples
    --------
    >>> grasp_map([[0.0, 1.0]], [[1.0, 0.0]])
    array([[ 1.,  0.],
           [-0.,  1.],
           [-0.,  1.]])
    """
    normals, points = _grasp_inputs(normals, points, normals_name="normals")
    T = contact_frame(normals)  # (M, d, d)
    if normals.shape[1] == 2:
        torque = points[:, 0, None] * T[:, 1, :] - points[:, 1, None] * T[:, 0, :]  # (M, 2): p x (column of T)
        blocks = np.concatenate([T, torque[:, None, :]], axis=1)  # (M, 3, 2)
    else:
        blocks = np.concatenate([T, cross_matrix(points) @ T], axis=1)  # (M, 6, 3)
    return np.concatenate(list(blocks), axis=1)


def socp_canonical_form(grasp_normals, points, friction_coeffs, wrench_ext) -> SOCPData:
    """Canonical SOCP data of the min-max-force problem (see the module docstring).

    Parameters
    ----------
    grasp_normals : array_like, shape (M, d)
        Inward contact normals, d = 2 or 3.
    points : array_like, shape (M, d)
    friction_coeffs : float or array_like, shape (M,)
    wrench_ext : array_like, shape (3,) or (6,)
        External wrench acting on the object (force, torque).

    Returns
    -------
    SOCPData
        With ``n = M d + 1`` variables, ``3M`` cones (friction, epigraph, push) and ``3`` or ``6``
        equality rows.

    Examples
    --------
    One frictionless finger: the friction cone is ``||f_t|| <= 0 f_n``, the push cone
    ``||0|| <= f_n`` (an empty ``A``).

    >>> data = socp_canonical_form([[1.0, 0.0]], [[-1.0, 0.0]], 0.0, [1.0, 0.0, 0.0])
    >>> [A.shape for A in data.A], [c.tolist() for c in data.c]
    ([(1, 3), (2, 3), (0, 3)], [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    """
    normals, points, mus = _grasp_inputs(grasp_normals, points, friction_coeffs)
    M, d = normals.shape
    w = _wrench_input(wrench_ext, d)
    n = M * d + 1
    eye = np.eye(n)
    A, b, c, dd = [], [], [], []
    for i in range(M):  # friction cones: ||f_t|| <= mu f_n
        A.append(eye[i * d : i * d + d - 1])
        b.append(np.zeros(d - 1))
        c.append(mus[i] * eye[i * d + d - 1])
        dd.append(0.0)
    for i in range(M):  # epigraph cones: ||f^(i)|| <= s
        A.append(eye[i * d : (i + 1) * d])
        b.append(np.zeros(d))
        c.append(eye[-1])
        dd.append(0.0)
    for i in range(M):  # push cones: ||0|| <= f_n (the cone above does not imply it when mu = 0)
        A.append(np.zeros((0, n)))
        b.append(np.zeros(0))
        c.append(eye[i * d + d - 1].copy())
        dd.append(0.0)
    Phi = grasp_map(normals, points)
    F = np.hstack([Phi, np.zeros((Phi.shape[0], 1))])
    return SOCPData(h=eye[-1].copy(), A=A, b=b, c=c, d=dd, F=F, g=-w)


def _clarabel_matrices(data: SOCPData):
    """Clarabel's ``A x + s = b, s in K`` form of the canonical data, with its cone list.

    A cone with an empty ``A_i`` (``||0|| <= c_i'x + d_i``) is the half-line ``c_i'x + d_i >= 0``:
    it goes to Clarabel as a one-row non-negative cone.
    """
    import clarabel

    rows, rhs, cones = [data.F], [data.g], [clarabel.ZeroConeT(data.F.shape[0])]
    n = data.F.shape[1]
    for Ai, bi, ci, di in zip(data.A, data.b, data.c, data.d):
        Ai = np.asarray(Ai, dtype=float).reshape(-1, n)
        rows.append(-np.vstack([ci, Ai]))  # s = (c'x + d, A x + b) in the second-order cone
        bi = np.asarray(bi, dtype=float).ravel()
        bi = np.broadcast_to(bi, (Ai.shape[0],)) if bi.size == 1 else bi  # a scalar b_i broadcasts
        rhs.append(np.concatenate([[float(np.asarray(di, dtype=float).ravel()[0])], bi]))
        cones.append(clarabel.SecondOrderConeT(Ai.shape[0] + 1) if Ai.shape[0] else clarabel.NonnegativeConeT(1))
    return np.vstack(rows), np.concatenate(rhs), cones


def _settings():
    import clarabel

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False  # keeps the data updatable (fast repeated solves)
    settings.chordal_decomposition_enable = False
    return settings


def _status_name(solution) -> str:
    return str(solution.status).split(".")[-1]


def _check_solution(solution, x: np.ndarray) -> np.ndarray:
    status = _status_name(solution)
    if status in ("Solved", "AlmostSolved"):
        return x
    if "Infeasible" in status:
        raise InfeasibleGraspError("no pushing contact forces in the friction cones balance wrench_ext", status)
    raise InfeasibleGraspError("the SOCP solver did not converge", status)


def solve_socp_canonical(data: SOCPData) -> np.ndarray:
    """Solve canonical SOCP data with Clarabel (a new solver each call) and return ``x``.

    Raises :class:`InfeasibleGraspError` when the program is infeasible or does not converge.

    Parameters
    ----------
    data : SOCPData
        For example from :func:`socp_canonical_form`.
    """
    import clarabel

    if not isinstance(data, SOCPData):
        raise ArgumentTypeError(f"data must be an SOCPData (from socp_canonical_form), got {type(data).__name__}")
    A, b, cones = _clarabel_matrices(data)
    n = A.shape[1]
    solver = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), data.h, sparse.csc_matrix(A), b, cones, _settings())
    solution = solver.solve()
    return _check_solution(solution, np.asarray(solution.x))



def solve_socp(x, As, bs, cs, ds, F, g, h, verbose: bool = False, solver=None) -> np.ndarray:
    """The homework starter's helper: build and solve ``min h'x s.t. ||A_i x + b_i|| <= c_i'x + d_i, F x = g`` with cvxpy.

    Same arguments, in the same order, as the starter code of the homework's problem 2 (taught
    in lesson 04): a cvxpy variable and the canonical data of :class:`SOCPData` as lists over
    the cones. Unlike the starter, which returns ``None`` for an infeasible or unbounded program
    (so that the caller's ``x[:-1]`` fails with a ``TypeError``), this raises gradelib's typed
    answer, :class:`InfeasibleGraspError` with cvxpy's status.

    Parameters
    ----------
    x : cvxpy.Variable, shape (n,)
        The optimisation variable (its ``value`` is set by the solve).
    As : list of array_like, shapes (n_i, n)
        Cone matrices; ``n_i = 0`` (an empty matrix) gives the half-line ``c_i'x + d_i >= 0``.
    bs : list of array_like, shapes (n_i,), or scalars
        Cone offsets (a scalar, as the starter's ``b = 0``, is broadcast).
    cs : list of array_like, shapes (n,)
    ds : list of float
    F : array_like, shape (p, n)
    g : array_like, shape (p,)
    h : array_like, shape (n,)
    verbose : bool
        Print cvxpy's solver output.
    solver : str, optional
        A cvxpy solver name (``cp.ECOS``, ``cp.CLARABEL``, ...); cvxpy's default when None.

    Returns
    -------
    ndarray, shape (n,)
        The optimal ``x`` (also left in ``x.value``).

    Raises
    ------
    InfeasibleGraspError
        When cvxpy reports the program infeasible, unbounded or unsolved (``status`` attribute).

    Examples
    --------
    Minimise ``s`` subject to ``||(f1, f2)|| <= s`` and ``f1 + f2 = 2``: ``f = (1, 1)``, ``s = sqrt(2)``.

    >>> import cvxpy as cp
    >>> x = cp.Variable(3)
    >>> A, c = np.array([[1.0, 0, 0], [0, 1.0, 0]]), np.array([0, 0, 1.0])
    >>> np.round(solve_socp(x, [A], [0], [c], [0], np.array([[1.0, 1.0, 0]]), np.array([2.0]), c), 4)
    array([1.    , 1.    , 1.4142])

    With ``f1 >= 0`` (an empty ``A``) and ``f1 = -1`` there is no solution: a typed answer, not ``None``.

    >>> solve_socp(x, [np.zeros((0, 3))], [0], [np.array([1.0, 0, 0])], [0], np.array([[1.0, 0, 0]]), np.array([-1.0]), c)
    Traceback (most recent call last):
    ...
    gradelib.socp.InfeasibleGraspError: the SOCP has no solution (solver status: infeasible)
    """
    import cvxpy as cp

    if not isinstance(x, cp.Variable) or x.ndim != 1:
        raise ArgumentTypeError(f"x must be a one-dimensional cvxpy.Variable, got {type(x).__name__}")
    n = x.size
    h = as_float_array(h, "h").ravel()
    if h.size != n:
        raise ValueError(f"h must have {n} entries (the size of x), got {h.size}")
    data = _solve_socp_lists(As, bs, cs, ds, n)
    F = as_float_array(F, "F")
    if F.ndim != 2 or F.shape[1] != n:
        raise ValueError(f"F must have shape (p, {n}) to match x, got {F.shape}")
    g = as_float_array(g, "g").ravel()
    if g.size != F.shape[0]:
        raise ValueError(f"g must have {F.shape[0]} entries (the rows of F), got {g.size}")
    verbose = as_bool(verbose, "verbose")
    if solver is not None:
        solver = as_choice(solver, "solver", cp.installed_solvers())
    constraints = []
    for A, b, c, d in data:
        t = c @ x + d
        if A.shape[0] == 0:
            constraints.append(t >= 0)
        else:
            constraints.append(cp.SOC(t, A @ x + b))
    constraints.append(F @ x == g)
    problem = cp.Problem(cp.Minimize(h @ x), constraints)
    problem.solve(solver=solver, verbose=verbose)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
        raise InfeasibleGraspError("the SOCP has no solution", problem.status)
    return np.asarray(x.value, dtype=float)

def _solve_socp_lists(As, bs, cs, ds, n: int) -> list:
    """Validated ``(A_i (n_i, n), b_i (n_i,), c_i (n,), d_i float)`` of :func:`solve_socp`'s lists."""
    for name, value in (("As", As), ("bs", bs), ("cs", cs), ("ds", ds)):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
            raise ArgumentTypeError(f"{name} must be a list with one entry per cone, got {type(value).__name__}")
    if not len(As) == len(bs) == len(cs) == len(ds):
        raise ValueError(f"As, bs, cs and ds must have one entry per cone each, got lengths {len(As)}, {len(bs)}, {len(cs)}, {len(ds)}")
    out = []
    for i, (A, b, c, d) in enumerate(zip(As, bs, cs, ds)):
        A = as_float_array(A, f"As[{i}]")
        if A.size % n or (A.ndim == 2 and A.shape[1] != n and A.size):
            raise ValueError(f"As[{i}] must have shape (n_i, {n}), got {A.shape}")
        A = A.reshape(-1, n)
        b = as_float_array(b, f"bs[{i}]").ravel()
        if b.size == 1:
            b = np.full(A.shape[0], b[0])
        if b.size != A.shape[0]:
            raise ValueError(f"bs[{i}] must be a number or have {A.shape[0]} entries, got {b.size}")
        c = as_float_array(c, f"cs[{i}]").ravel()
        if c.size != n:
            raise ValueError(f"cs[{i}] must have {n} entries, got {c.size}")
        d = as_float_array(d, f"ds[{i}]")
        if d.size != 1:
            raise ValueError(f"ds[{i}] must be a number, got shape {d.shape}")
        out.append((A, b, c, float(d.ravel()[0])))
    return out


def _fixed_pattern(M: int, d: int):
    """(rows, cols) of every entry the Clarabel matrix of an (M, d) problem may hold.

    The grasp-map block is stored dense and each cone row keeps its entry even when it is zero
    (mu = 0), so new normals, points or friction change values, never the sparsity pattern.
    """
    m_eq = 3 if d == 2 else 6
    mask = np.zeros((m_eq + M * d + M * (d + 1) + M, M * d + 1), dtype=bool)
    mask[:m_eq, :-1] = True
    row = m_eq
    for i in range(M):  # friction cone rows: (mu f_n, f_t)
        mask[row, i * d + d - 1] = True
        for k in range(d - 1):
            mask[row + 1 + k, i * d + k] = True
        row += d
    for i in range(M):  # epigraph rows: (s, f)
        mask[row, -1] = True
        for k in range(d):
            mask[row + 1 + k, i * d + k] = True
        row += d + 1
    for i in range(M):  # push rows: f_n >= 0
        mask[row, i * d + d - 1] = True
        row += 1
    return np.nonzero(mask)


class _FastSolver:
    """One Clarabel solver per problem shape (M, d), updated in place on later calls.

    A call with the grasp of the previous call (same normals, points and friction) only changes
    the external wrench, i.e. the right-hand side ``b``; a new grasp of the same shape changes the
    values of ``A`` within its fixed pattern. Neither rebuilds nor re-analyses the solver.
    """

    def __init__(self):
        self._entries = {}  # (M, d) -> dict(solver, pattern, grasp)

    def solve(self, normals, points, mus, w) -> np.ndarray:
        import clarabel

        key = normals.shape
        grasp = (normals.tobytes(), points.tobytes(), mus.tobytes())
        entry = self._entries.get(key)
        if entry is not None and entry["grasp"] == grasp:
            b = np.zeros(entry["rows"])
            b[: w.size] = -w
            entry["solver"].update(b=b)
        else:
            data = socp_canonical_form(normals, points, mus, w)
            A, b, cones = _clarabel_matrices(data)
            pattern = _fixed_pattern(*key)
            A_fixed = sparse.csc_matrix((A[pattern], pattern), shape=A.shape)
            if entry is None:
                n = A.shape[1]
                solver = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), data.h, A_fixed, b, cones, _settings())
                entry = self._entries[key] = {"solver": solver, "rows": A.shape[0]}
            else:
                entry["solver"].update(A=A_fixed, b=b)
            entry["grasp"] = grasp
        solution = entry["solver"].solve()
        return _check_solution(solution, np.asarray(solution.x))


_FAST = _FastSolver()


def _world_forces(x: np.ndarray, normals: np.ndarray) -> np.ndarray:
    M, d = normals.shape
    local = x[: M * d].reshape(M, d)
    return np.einsum("mij,mj->mi", contact_frame(normals), local)


def grasp_optimization(grasp_normals, points, friction_coeffs, wrench_ext) -> np.ndarray:
    """Contact forces that resist ``wrench_ext`` with the smallest largest force norm.

    Parameters
    ----------
    grasp_normals : array_like, shape (M, d)
        Inward contact normals, d = 2 or 3.
    points : array_like, shape (M, d)
        Contact points in the object frame (metres).
    friction_coeffs : float or array_like, shape (M,)
    wrench_ext : array_like, shape (3,) or (6,)
        External wrench on the object (N, N m).

    Returns
    -------
    ndarray, shape (M, d)
        Contact forces in the object (world) frame, acting on the object (N).

    Every returned force pushes: ``f_i . n_i >= 0`` (up to the solver's tolerance), also at
    frictionless contacts (``mu_i = 0``), where the friction cone alone would allow a pull.

    Raises
    ------
    InfeasibleGraspError
        When no admissible forces balance the wrench (for example when only pulling would).

    Examples
    --------
    Two opposed fingers, mu = 1, a unit downward force: each finger carries 1/2 by friction.

    >>> f = grasp_optimization([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 1.0, [0.0, -1.0, 0.0])
    >>> np.round(f, 4) + 0.0
    array([[ 0.5,  0.5],
           [-0.5,  0.5]])

    One frictionless finger pushing along +x cannot resist a push along +x (only a pull could):

    >>> grasp_optimization([[1.0, 0.0]], [[-1.0, 0.0]], 0.0, [1.0, 0.0, 0.0])
    Traceback (most recent call last):
    ...
    gradelib.socp.InfeasibleGraspError: no pushing contact forces in the friction cones balance wrench_ext (solver status: PrimalInfeasible)
    """
    normals, points, mus = _grasp_inputs(grasp_normals, points, friction_coeffs)
    w = _wrench_input(wrench_ext, normals.shape[1])
    unit_points, unit_w, magnitude = _solver_units(points, w)
    return magnitude * _world_forces(_FAST.solve(normals, unit_points, mus, unit_w), normals)


def grasp_optimization_cvxpy(grasp_normals, points, friction_coeffs, wrench_ext) -> np.ndarray:
    """The same problem written in cvxpy as in the lesson (built per call, Clarabel).

    Written independently of :func:`socp_canonical_form` (cvxpy compiles it), so tests compare the
    two. Includes ``f_n >= 0`` at every contact (needed when ``mu_i = 0``). Outside
    ``SOLVER_RANGE`` solved in the normalised units of :func:`grasp_optimization` (module
    docstring), forces scaled back.
    """
    import cvxpy as cp

    normals, points, mus = _grasp_inputs(grasp_normals, points, friction_coeffs)
    M, d = normals.shape
    points, w, magnitude = _solver_units(points, _wrench_input(wrench_ext, d))
    Phi = grasp_map(normals, points)
    f = cp.Variable(M * d)
    s = cp.Variable()
    constraints = [Phi @ f + w == 0]
    for i in range(M):
        fi = f[i * d : (i + 1) * d]
        constraints += [cp.norm(fi[: d - 1]) <= mus[i] * fi[d - 1], fi[d - 1] >= 0, cp.norm(fi) <= s]
    problem = cp.Problem(cp.Minimize(s), constraints)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise InfeasibleGraspError("no pushing contact forces in the friction cones balance wrench_ext", problem.status)
    x = np.concatenate([f.value, [s.value]])
    return magnitude * _world_forces(x, normals)


def is_admissible(forces, normals, points, friction_coeffs, wrench_ext, tol: float = 1e-6) -> bool:
    """Do world-frame contact forces balance ``wrench_ext`` inside their friction cones, pushing?

    Checked from first principles (no grasp map), **relative** to the problem's force scale
    ``S = max(max_i |f_i|, max |w'|)``, with ``w'`` the external wrench in the scale-free units
    of :func:`grasp_optimization` (torque about the contacts' centroid, divided by their RMS
    radius): ``max |sum_i wrench(f_i, p_i') + w'| <= tol S``, ``||f_t|| <= mu f_n + tol S`` and
    ``f_n >= -tol S`` at every contact, with ``f_n = f . n`` along the inward normal (the last is
    not implied by the cone when ``mu = 0``: a frictionless contact that pulls is rejected). So
    the verdict is the same for a 1e-8 N load and a 1e8 N one, anywhere; zero forces never
    balance a non-zero wrench. Used by the lesson-04 cells and the exercise checks.

    Parameters
    ----------
    forces : array_like, shape (M, d)
        Contact forces on the object, world frame (N).
    normals, points : array_like, shape (M, d)
        Inward normals and contact points (m).
    friction_coeffs : float or array_like, shape (M,)
    wrench_ext : array_like, shape (3,) or (6,)
    tol : float
        Relative tolerance, positive.

    Examples
    --------
    >>> is_admissible([[-1.0, 0.0]], [[1.0, 0.0]], [[-1.0, 0.0]], 0.0, [1.0, 0.0, 0.0])  # a pull
    False
    >>> is_admissible([[0.0, 0.0]], [[1.0, 0.0]], [[-1.0, 0.0]], 0.0, [-1e-6, 0.0, 0.0])  # no force
    False
    """
    n, points, mus = _grasp_inputs(normals, points, friction_coeffs, normals_name="normals")
    f = as_float_array(forces, "forces")
    if f.shape != n.shape:
        raise ValueError(f"forces must have the shape of normals {n.shape}, got {f.shape}")
    tol = as_positive(tol, "tol")
    w = _wrench_input(wrench_ext, n.shape[1])
    unit_points, unit_w, magnitude = _normalised_problem(points, w)
    w_c = unit_w * magnitude
    scale = max(float(np.abs(f).max()) if f.size else 0.0, float(np.abs(w_c).max()))
    if scale == 0.0:
        return True  # no load and no force
    f = f / scale  # the check in units of S (no overflow for forces near the float range's end)
    residual = wrench(f, unit_points).sum(axis=0) + w_c / scale
    fn = np.sum(f * n, axis=1)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    return bool(np.abs(residual).max() <= tol and np.all(ft <= mus * fn + tol) and np.all(fn >= -tol))


def unit_wrenches(dim: int) -> np.ndarray:
    """The signed unit wrenches ``+e_1, -e_1, ..., +e_n, -e_n`` (6 planar, 12 spatial), rows.

    ``dim`` is the force dimension, 2 (planar) or 3 (spatial).
    """
    dim = as_count(dim, "dim", minimum=2, maximum=3)
    n = 3 if dim == 2 else 6
    return np.repeat(np.eye(n), 2, axis=0) * np.tile([1.0, -1.0], n)[:, None]


def precompute_force_closure(grasp_normals, points, friction_coeffs):
    """Precompute optimal forces for the signed unit wrenches; return ``force_closure(wrench_ext)``.

    ``force_closure(w)`` returns ``sum_j (w_j)_+ f_j^+ + (w_j)_- f_j^-`` (world frame, (M, d)): a
    positive combination of admissible solutions, so it satisfies equilibrium, the friction cones
    and ``f_n >= 0`` (cones are convex and closed under positive scaling), but is in general not
    optimal. It is exact on the axes (``w = a e_j``, ``a > 0``, gives ``a f_j^+``, the optimum, since
    the optimum is positively homogeneous), never below the optimum, and its largest force is at
    most the weighted l1 norm ``sum_j (w_j)_+ m_j^+ + (w_j)_- m_j^-`` with ``m_j^+-`` the optimal
    largest forces for ``+-e_j`` (triangle inequality).
    Unit wrenches the grasp cannot resist are recorded in ``force_closure.unresisted`` (indices
    into :func:`unit_wrenches`); a query that needs one of them raises
    :class:`InfeasibleGraspError`, and any other query is still answered.
    """
    normals, points, mus = _grasp_inputs(grasp_normals, points, friction_coeffs)
    d = normals.shape[1]
    units = unit_wrenches(d)
    solutions, unresisted = [], []
    for j, u in enumerate(units):
        try:
            solutions.append(grasp_optimization(normals, points, mus, u))
        except InfeasibleGraspError:
            solutions.append(np.full(normals.shape, np.nan))
            unresisted.append(j)
    stack = np.array(solutions)  # (2n, M, d)
    flat = np.nan_to_num(stack).reshape(len(units), -1)
    plus, minus = flat[0::2], flat[1::2]  # solutions for +e_j and -e_j, (n, M d) each
    n_w = len(units) // 2
    shape = normals.shape

    def force_closure(wrench_ext) -> np.ndarray:
        w = np.asarray(wrench_ext, dtype=float)
        if w.shape != (n_w,) or not np.isfinite(w).all():
            _wrench_input(wrench_ext, d)  # raises the ValueError naming the problem
        if unresisted:
            needed = [j for j in unresisted if (w[j // 2] > 0 if j % 2 == 0 else w[j // 2] < 0)]
            if needed:
                names = ", ".join(("+" if j % 2 == 0 else "-") + f"e{j // 2 + 1}" for j in needed)
                raise InfeasibleGraspError(f"wrench_ext needs unit wrenches the grasp cannot resist: {names}", "unresisted unit wrench")
        return (np.maximum(w, 0.0) @ plus + np.maximum(-w, 0.0) @ minus).reshape(shape)

    force_closure.unresisted = tuple(unresisted)
    force_closure.solutions = stack
    return force_closure


@dataclass(frozen=True)
class WorstRatio:
    """The worst ratio of the precomputed heuristic to the optimum, bracketed (:func:`heuristic_worst_ratio`)."""

    attained: float  # heuristic / optimum at ``direction`` (a lower bound on the worst)
    bound: float  # no wrench direction has a larger ratio (an upper bound on the worst)
    direction: np.ndarray  # the unit wrench where ``attained`` is reached


def heuristic_worst_ratio(grasp_normals, points, friction_coeffs, iterations: int = 50) -> WorstRatio:
    """Bracket ``max_w H(w) / opt(w)``: the precomputed heuristic's largest force over the optimum's.

    ``H(w)`` is the largest force of :func:`precompute_force_closure`'s answer, ``opt(w)`` the
    optimum of :func:`grasp_optimization`; both are positively homogeneous, so the worst ratio is
    the largest ``H`` on the set ``K = {w : opt(w) <= 1}`` (convex: ``-Phi f`` over admissible
    ``f`` with every ``||f_i|| <= 1``). In the orthant of sign pattern ``s`` the answer at contact
    ``i`` is linear, ``f_i(w) = sum_j |w_j| g_j`` (``g_j`` contact ``i``'s force for ``s_j e_j``), so:

    * **bound**: ``||f_i(w)|| <= sum_j |w_j| ||g_j||``, a linear function on the orthant, whose
      maximum over ``K`` is one SOCP; the largest over orthants and contacts bounds the worst ratio;
    * **attained**: ``||f_i(w)||`` is convex, and the ascent ``v = f_i(w) / ||f_i(w)||``, then
      ``w = argmax v . f_i(w)`` over ``K`` in the orthant (one SOCP) never decreases it. Started at
      each orthant's and contact's bound maximiser, the best end point's ratio, evaluated with
      :func:`grasp_optimization`, is a ratio that some direction reaches.

    The worst ratio lies in ``[attained, bound]``. Cost: ``2^n M`` bound SOCPs (n = 3 or 6 wrench
    components) and a few ascent steps each, solved with Clarabel.

    Parameters
    ----------
    grasp_normals, points : array_like, shape (M, d)
        Inward normals and contact points (d = 2 or 3).
    friction_coeffs : float or array_like, shape (M,)
    iterations : int
        Largest number of ascent steps per orthant and contact.

    Returns
    -------
    WorstRatio
        ``attained <= max_w H(w) / opt(w) <= bound``, and the unit wrench ``direction`` of
        ``attained``.

    Raises
    ------
    InfeasibleGraspError
        When the grasp cannot resist some unit wrench (the heuristic is then undefined there).

    Examples
    --------
    Two opposed fingers in the plane: the heuristic is exact along the axes and at most twice
    the optimum anywhere.

    >>> r = heuristic_worst_ratio([[1.0, 0.0], [-1.0, 0.0]], [[-1.0, 0.0], [1.0, 0.0]], 1.0)
    >>> 1.0 <= round(r.attained, 4) <= round(r.bound, 4) <= 2.0
    True
    """
    import clarabel
    import itertools

    normals, points, mus = _grasp_inputs(grasp_normals, points, friction_coeffs)
    iterations = as_count(iterations, "iterations", minimum=1)
    M, d = normals.shape
    force_closure = precompute_force_closure(normals, points, mus)
    if force_closure.unresisted:
        raise InfeasibleGraspError("the grasp cannot resist every unit wrench", "unresisted unit wrench")
    n = len(unit_wrenches(d)) // 2
    Phi = grasp_map(normals, points)  # local-frame forces x (M d) -> wrench; w = -Phi x
    eye = np.eye(M * d)
    rows, rhs = [], []
    for i in range(M):  # f_n >= 0, friction cone (mu f_n, f_t), ball (1, f)
        rows += [-eye[i * d + d - 1], -mus[i] * eye[i * d + d - 1], *(-eye[i * d:i * d + d - 1])]
        rows += [np.zeros(M * d), *(-eye[i * d:(i + 1) * d])]
        rhs += [0.0] * (1 + d) + [1.0] + [0.0] * d
    cones = [clarabel.NonnegativeConeT(n)] + [c for _ in range(M) for c in
             (clarabel.NonnegativeConeT(1), clarabel.SecondOrderConeT(d), clarabel.SecondOrderConeT(d + 1))]
    b = np.concatenate([np.zeros(n), rhs])
    zero = sparse.csc_matrix((M * d, M * d))
    best, best_w, bound = 0.0, None, 0.0
    for signs in itertools.product([1.0, -1.0], repeat=n):
        s = np.array(signs)
        A = sparse.csc_matrix(np.vstack([s[:, None] * Phi, np.array(rows)]))  # s * w >= 0: w in the orthant
        solver = clarabel.DefaultSolver(zero, np.zeros(M * d), A, b, cones, _settings())

        def argmax(a):  # the w in K and the orthant with the largest a . w
            solver.update(q=Phi.T @ a)
            solution = solver.solve()
            if _status_name(solution) not in ("Solved", "AlmostSolved"):
                raise InfeasibleGraspError("the bound's SOCP did not converge", _status_name(solution))
            return -Phi @ np.asarray(solution.x)

        G = np.where(s[:, None, None] > 0, force_closure.solutions[0::2], force_closure.solutions[1::2])  # (n, M, d)
        for i in range(M):
            g = G[:, i, :] * s[:, None]  # f_i(w) = g' w on the orthant
            w = argmax(s * np.linalg.norm(G[:, i, :], axis=1))
            bound = max(bound, float(s * np.linalg.norm(G[:, i, :], axis=1) @ w))
            value = float(np.linalg.norm(g.T @ w))
            for _ in range(iterations):
                if value == 0.0:
                    break
                w_next = argmax(g @ (g.T @ w) / value)
                value_next = float(np.linalg.norm(g.T @ w_next))
                if value_next <= value * (1 + 1e-12):
                    break
                w, value = w_next, value_next
            if value > 0.0:
                u = w / np.linalg.norm(w)
                ratio = np.linalg.norm(force_closure(u), axis=1).max() / np.linalg.norm(grasp_optimization(normals, points, mus, u), axis=1).max()
                if ratio > best:
                    best, best_w = float(ratio), u
    return WorstRatio(attained=best, bound=max(bound, best), direction=best_w)

