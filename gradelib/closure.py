"""Form and force closure as linear programs (homework problem 1).

Taught in lessons ``01_wrenches_and_friction_cones`` (wrenches, cone edges),
``02_form_closure`` (the LP and the rank test) and ``03_force_closure`` (friction cones, the
two-contact test).

Conventions are those of :mod:`gradelib.geometry`: forces act on the object, normals point into
it, planar wrench ``(fx, fy, tau_z)``, spatial wrench ``(f, p x f)`` about the object origin.

Closure is **strict** everywhere in this module: a grasp on the boundary (a line exactly on a
cone edge, a friction coefficient exactly at its threshold, three concurrent normal lines) can
resist some wrenches only with zero contact force, and is reported as *not* in closure.

Floating point: the verdicts of the different methods here (the LP, the batch simplex, the
graphical method, the two-contact closed form) agree except inside a band of about 1e-9 to 1e-6
relative distance from a closure threshold, where solver tolerances decide. Contact points are
centred and scaled to unit RMS radius before the LPs (closure is invariant under both), so the
band does not depend on the object's size or position.

The linear programs are solved with HiGHS through :func:`scipy.optimize.linprog`.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.optimize import linprog

from .geometry import contact_frame, wrench
from .validation import (
    ArgumentTypeError,
    as_choice,
    as_coefficients,
    as_count,
    as_float_array,
    as_positive,
    as_unit_vectors,
    as_vectors,
)

__all__ = [
    "ClosureSolverError",
    "wrench",
    "cone_edges",
    "pyramid_friction",
    "grasp_wrench_matrix",
    "grasp_wrench_matrix_batch",
    "form_closure_program",
    "form_closure_program_batch",
    "balance_wrench",
    "minimum_friction",
    "is_in_form_closure",
    "is_in_force_closure",
    "is_in_force_closure_batch",
    "two_contact_force_closure",
]


class ClosureSolverError(RuntimeError):
    """The LP solver returned neither "optimal" nor "infeasible" (numerical trouble)."""


#: Largest number of pyramid edges per contact (the LPs grow linearly with it).
MAX_EDGES = 1024

#: Batch methods of :func:`is_in_force_closure_batch` and :func:`form_closure_program_batch`.
BATCH_METHODS = ("auto", "compiled", "simplex")



def _check_num_edges(num_edges) -> int:
    return as_count(num_edges, "num_edges", minimum=3, maximum=MAX_EDGES)


def _normalised_points(points: np.ndarray) -> np.ndarray:
    """Points centred on their centroid and divided by their RMS radius (along the last two axes).

    Closure is invariant under both (each is an invertible linear map of wrench space), and the
    solvers' absolute tolerances then mean the same thing for a 1 mm part and a 10 m beam.
    Offsets beyond 1e150 or below 1e-150 are first divided by their largest component, so the
    squares neither overflow nor underflow (points at 1e300 keep their verdicts).
    """
    if points.shape[-2] == 0:
        return points
    centred = points - points.mean(axis=-2, keepdims=True)
    big = np.abs(centred).max(axis=(-2, -1), keepdims=True)
    extreme = (big > 1e150) | ((big < 1e-150) & (big > 0))
    if np.any(extreme):
        centred = np.where(extreme, centred / np.where(extreme, big, 1.0), centred)
    rms = np.sqrt(np.mean(np.sum(centred**2, axis=-1), axis=-1))[..., None, None]
    return centred / np.where(rms > 0, rms, 1.0)


def _edges(f: np.ndarray, mu: np.ndarray, num_edges: int) -> np.ndarray:
    """Cone edges for stacks: f (..., d) non-zero, mu (...) -> (..., k, d), k = 2 or num_edges.

    A zero friction coefficient gives k copies of f (duplicate columns do not change a cone).
    """
    d = f.shape[-1]
    frame = contact_frame(f)  # (..., d, d): tangents first, normal last
    scale = (mu * np.linalg.norm(f, axis=-1))[..., None, None]
    if d == 2:
        signs = np.array([1.0, -1.0])[:, None]  # (2, 1)
        tangents = signs * frame[..., None, :, 0]  # (..., 2, 2)
    else:
        angles = 2.0 * np.pi * np.arange(num_edges) / num_edges
        tangents = (
            np.cos(angles)[:, None] * frame[..., None, :, 0] + np.sin(angles)[:, None] * frame[..., None, :, 1]
        )  # (..., m, 3)
    return f[..., None, :] + scale * tangents


def cone_edges(f, mu, num_edges: int = 4) -> np.ndarray:
    """Edge forces of the friction cone around the contact force ``f``.

    Parameters
    ----------
    f : array_like, shape (d,)
        Contact force (along the inward normal), d = 2 or 3, non-zero.
    mu : float
        Coulomb friction coefficient, ``mu >= 0``.
    num_edges : int
        Number of edges of the inscribed pyramid in 3-D (ignored in 2-D).

    Returns
    -------
    ndarray, shape (k, d)
        ``mu == 0``: ``f`` alone (k = 1). Planar: the two edges ``f +- mu |f| t`` (k = 2).
        Spatial: ``num_edges`` edges ``f + mu |f| (cos a_j x + sin a_j y)``, ``a_j = 2 pi j / m``,
        with x, y the tangent axes of :func:`gradelib.geometry.contact_frame`: each edge lies on
        the cone surface and has the same normal component as ``f``. The inscribed pyramid keeps
        only ``mu cos(pi / m)`` of the friction in its worst direction.

    Examples
    --------
    >>> cone_edges([0.0, 2.0], 0.5)
    array([[ 1.,  2.],
           [-1.,  2.]])
    >>> cone_edges([0.0, 0.0, 1.0], 0.0)
    array([[0., 0., 1.]])
    """
    f = as_vectors(f, "f", ndim=1)
    as_unit_vectors(f, "f")  # rejects a zero force
    mu = float(as_coefficients(mu, "mu", ()))
    num_edges = _check_num_edges(num_edges)
    if mu == 0.0:
        return f[None, :].copy()
    return _edges(f, np.asarray(mu), num_edges)


def pyramid_friction(angle, mu, num_edges: int = 4, measure: str = "radial") -> np.ndarray:
    """Friction of an inscribed pyramid per unit normal force, in the tangent direction ``angle``.

    Taught in lesson ``01_wrenches_and_friction_cones``. Cut the pyramid of
    :func:`cone_edges` at unit normal force: its cross-section is the regular ``m``-gon with
    vertices ``mu (cos a_j, sin a_j)``, ``a_j = 2 pi j / m``, in the tangent axes ``x, y`` of
    :func:`gradelib.geometry.contact_frame`. Its sides are the lines
    ``u(b_j) . t = mu cos(pi / m)`` with ``b_j = (2 j + 1) pi / m`` their midpoint directions.

    * ``measure="radial"``: the friction available **along** ``u = (cos angle, sin angle)``,
      the largest ``s`` with ``s u`` in the polygon (its radial function)
      ``rho = mu cos(pi/m) / max_j cos(angle - b_j)``. This is what a grasp that needs a
      friction force along ``u`` can get.
    * ``measure="support"``: the support function ``h = mu max_j cos(angle - a_j)``, the largest
      *component* along ``u`` of any friction force of the pyramid (the maximising force has a
      sideways part too, except at the vertices and the side midpoints).

    The two agree at the vertices (``mu``) and at the side midpoints, where both take their
    minimum ``mu cos(pi / m)``; in between ``rho < h`` (m = 4 at 22.5 degrees:
    ``rho = 0.765 mu``, ``h = 0.924 mu``).

    Parameters
    ----------
    angle : float or array_like
        Tangent direction in radians, measured from the contact frame's first tangent axis.
    mu : float
        Friction coefficient, ``>= 0``.
    num_edges : int
        Pyramid edges ``m >= 3``.
    measure : {"radial", "support"}

    Returns
    -------
    ndarray, shape of ``angle``: friction per newton of normal force (dimensionless).

    Examples
    --------
    >>> float(pyramid_friction(np.pi / 4, 1.0).round(6)), float(pyramid_friction(np.pi / 4, 1.0, measure="support").round(6))
    (0.707107, 0.707107)
    """
    angle = as_float_array(angle, "angle")
    mu = float(as_coefficients(mu, "mu", ()))
    m = _check_num_edges(num_edges)
    measure = as_choice(measure, "measure", ("radial", "support"))
    j = np.arange(m)
    if measure == "radial":
        mids = (2 * j + 1) * np.pi / m
        return mu * np.cos(np.pi / m) / np.cos(angle[..., None] - mids).max(axis=-1)
    if measure == "support":
        return mu * np.cos(angle[..., None] - 2 * np.pi * j / m).max(axis=-1)
    raise ValueError(f'measure must be "radial" or "support", got {measure!r}')


def grasp_wrench_matrix(forces, points, friction_coeffs=0.0, num_edges: int = 4, names=("forces", "points")) -> np.ndarray:
    """Matrix F whose columns are the wrenches of every contact's cone edges.

    Parameters
    ----------
    forces : array_like, shape (M, d)
        Contact forces (inward normals, any positive length), d = 2 or 3.
    points : array_like, shape (M, d)
        Contact points in the object frame.
    friction_coeffs : float or array_like, shape (M,)
        Friction coefficient per contact; a frictionless contact contributes one column.
    num_edges : int
        Pyramid edges per frictional contact in 3-D.
    names : (str, str)
        Argument names used in error messages (callers pass ``("normals", "points")``).

    Returns
    -------
    ndarray, shape (3, j) planar or (6, j) spatial.
    """
    if not isinstance(names, (tuple, list)) or len(names) != 2 or not all(isinstance(x, str) for x in names):
        raise ArgumentTypeError(f"names must be a pair of argument names (str, str), got {names!r:.60}")
    fname, pname = names
    forces = as_unit_vectors(forces, fname, ndim=2)
    points = as_vectors(points, pname, ndim=2)
    if forces.shape[0] == 0:
        raise ValueError(f"{fname} must hold at least one contact, got shape {forces.shape}")
    if points.shape != forces.shape:
        raise ValueError(f"{pname} must have the shape of {fname} {forces.shape}, got {points.shape}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", (forces.shape[0],))
    columns = [wrench(cone_edges(f, mu, num_edges), p) for f, p, mu in zip(forces, points, mus)]
    return np.concatenate(columns, axis=0).T


def _batch_contacts(forces, points, friction_coeffs, num_edges):
    """Validated ``(forces (N, M, d) unit, points (N, M, d), mus (N, M), num_edges)`` of a batch of grasps."""
    forces = as_unit_vectors(forces, "forces", ndim=3)
    points = as_vectors(points, "points", ndim=3)
    if points.shape != forces.shape:
        raise ValueError(f"points must have the shape of forces {forces.shape}, got {points.shape}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", forces.shape[:2])
    return forces, points, mus, _check_num_edges(num_edges)


def grasp_wrench_matrix_batch(forces, points, friction_coeffs=0.0, num_edges: int = 4) -> np.ndarray:
    """The wrench matrices of a stack of grasps with the same number of contacts, in one pass.

    Parameters
    ----------
    forces, points : array_like, shape (N, M, d)
        Inward contact forces (any positive length) and contact points of N grasps, d = 2 or 3.
    friction_coeffs : float or array_like, shape (N, M)
    num_edges : int
        Pyramid edges per contact in 3-D.

    Returns
    -------
    ndarray, shape (N, n, M k)
        ``k = 2`` (planar) or ``num_edges`` columns per contact. Unlike
        :func:`grasp_wrench_matrix`, a frictionless contact contributes ``k`` copies of its
        normal wrench, so every grasp has the same number of columns; duplicate columns do not
        change the cone they span, nor any closure verdict.
    """
    return _wrench_matrices(*_batch_contacts(forces, points, friction_coeffs, num_edges))


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows of checked, finite, non-zero vectors normalised with :func:`gradelib.validation.as_unit_vectors`'s
    arithmetic (the plain norm: no row of a unit or checked array over- or underflows it)."""
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _wrench_matrices(forces, points, mus, num_edges: int) -> np.ndarray:
    """:func:`grasp_wrench_matrix_batch` of checked arguments (unit ``forces``)."""
    N, M, d = forces.shape
    n = 3 if d == 2 else 6
    edges = _edges(forces, mus, num_edges)  # (N, M, k, d)
    W = wrench(edges, points[:, :, None, :]).reshape(N, -1, n)  # (N, M k, n)
    return np.swapaxes(W, 1, 2)


def form_closure_program(F) -> bool:
    """First-order closure test of the wrench columns of ``F`` (the homework's LP (1)).

    True when ``rank(F)`` equals its number of rows and the LP
    ``min 1'k  s.t.  F k = 0,  k >= 1`` is feasible, i.e. the columns positively span the wrench
    space. Strict: columns that span only with some zero coefficient give False.

    Parameters
    ----------
    F : array_like, shape (n, j)
        Columns are wrenches (n = 3 planar, 6 spatial).

    Examples
    --------
    >>> form_closure_program([[1.0, -1.0, 0.0], [0.0, 1.0, -1.0]])
    True
    >>> form_closure_program([[1.0, -1.0]])
    True
    >>> form_closure_program([[1.0, 0.0], [0.0, 1.0]])
    False
    """
    F = as_float_array(F, "F")
    if F.ndim != 2 or F.shape[0] == 0 or F.shape[1] == 0:
        raise ValueError(f"F must be a 2-D array with one wrench per column, got shape {F.shape}")
    n, j = F.shape
    if np.linalg.matrix_rank(F) < n:
        return False
    res = linprog(np.ones(j), A_eq=F, b_eq=np.zeros(n), bounds=(1, None), method="highs")
    if res.status == 0:
        return True
    if res.status == 2:
        return False
    # Numerical trouble (HiGHS status 4 within ~1e-5 of a closure threshold): the same LP by the
    # phase-1 simplex below, then the bounded LP (always feasible) decide instead.
    feasible, finished = _phase_one_simplex(F[None], max_pivots=500)
    if finished[0]:
        return bool(feasible[0])
    return bool(_positive_span_lp(F[None])[0])


def _check_batch_options(max_pivots, chunk, method):
    max_pivots = as_count(max_pivots, "max_pivots", minimum=0, maximum=100_000)
    chunk = as_count(chunk, "chunk", minimum=1)
    method = as_choice(method, "method", BATCH_METHODS)
    return max_pivots, chunk, method


def form_closure_program_batch(F, max_pivots: int = 60, chunk: int = 1000, method: str = "auto") -> np.ndarray:
    """:func:`form_closure_program` for a stack of wrench matrices, decided together.

    Parameters
    ----------
    F : array_like, shape (B, n, c)
        ``B`` matrices whose columns are wrenches (n = 3 planar, 6 spatial).
    max_pivots, chunk, method
        As in :func:`is_in_force_closure_batch`, which calls this function.

    Returns
    -------
    ndarray of bool, shape (B,)
        Full rank and ``F_b k = 0, k >= 1`` feasible. ``method="simplex"`` (the reference): a
        batched SVD for the rank, the phase-1 simplex vectorised over the stack, block-diagonal
        HiGHS LPs for grasps still pivoting. ``method="compiled"``: the same simplex grasp by
        grasp in compiled code (see :func:`is_in_force_closure_batch`).
    """
    F = as_float_array(F, "F")
    if F.ndim != 3 or F.shape[1] == 0:
        raise ValueError(f"F must have shape (B, n, c), one wrench matrix per grasp, got {F.shape}")
    max_pivots, chunk, method = _check_batch_options(max_pivots, chunk, method)
    B, n, c = F.shape
    if B == 0 or c <= n:  # n or fewer columns never positively span R^n
        return np.zeros(B, dtype=bool)
    if _use_compiled(method):
        return _decide_compiled(np.ascontiguousarray(F), max_pivots, chunk)
    return _decide_reference(F, max_pivots, chunk)


def _decide_reference(F: np.ndarray, max_pivots: int, chunk: int) -> np.ndarray:
    """The reference batch decision (``method="simplex"``): SVD rank, numpy simplex, HiGHS."""
    B, n, c = F.shape
    verdict = np.zeros(B, dtype=bool)
    candidates = np.flatnonzero(np.linalg.matrix_rank(F) == n)
    feasible, finished = _phase_one_simplex(F[candidates], max_pivots=max_pivots)
    verdict[candidates] = feasible
    rest = candidates[~finished]
    for start in range(0, rest.size, chunk):
        idx = rest[start : start + chunk]
        try:
            verdict[idx] = _positive_span_lp(F[idx])
        except ClosureSolverError:  # decide this chunk grasp by grasp, so one cannot spoil the rest
            verdict[idx] = [form_closure_program(F[i]) for i in idx]
    return verdict


def balance_wrench(F, w):
    """Non-negative column weights that balance the external wrench ``w``: ``F k = -w``, ``k >= 0``.

    The smallest such ``k`` in the 1-norm (an LP, HiGHS). Lesson ``01_wrenches_and_friction_cones``
    uses it to show what a wrong torque sign breaks: weights found with the wrong columns
    balance a different wrench. (Lesson 04 optimises real contact forces with :mod:`gradelib.socp`.)

    Parameters
    ----------
    F : array_like, shape (n, j)
        Wrench columns (normals or cone edges), n = 3 planar, 6 spatial.
    w : array_like, shape (n,)
        External wrench on the object, same frame and reference point as ``F``.

    Returns
    -------
    ndarray, shape (j,), or None when no non-negative combination balances ``w``.

    Examples
    --------
    >>> balance_wrench([[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]], [0.5, 0.0, 0.0])
    array([0. , 0.5])
    >>> balance_wrench([[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]], [0.0, 0.0, 1.0]) is None
    True
    """
    F = as_float_array(F, "F")
    if F.ndim != 2 or F.shape[0] == 0 or F.shape[1] == 0:
        raise ValueError(f"F must be a 2-D array with one wrench per column, got shape {F.shape}")
    w = as_float_array(w, "w")
    if w.shape != (F.shape[0],):
        raise ValueError(f"w must have shape ({F.shape[0]},) to match F, got {w.shape}")
    res = linprog(np.ones(F.shape[1]), A_eq=F, b_eq=-w, bounds=(0, None), method="highs")
    if res.status == 2:
        return None
    if res.status != 0:
        raise ClosureSolverError(f"LP solver status {res.status}: {res.message}")
    return res.x


def minimum_friction(closure_at, mu_max: float = 100.0, rtol: float = 1e-12) -> float:
    """Smallest friction coefficient at which a grasp is in closure, by bisection.

    Taught in lesson ``03_force_closure`` (the square of the homework's figure 2). Force
    closure is monotone in the friction coefficient (a wider cone contains the narrower one),
    so the verdicts are False below a threshold and True above it; this returns the threshold.

    Parameters
    ----------
    closure_at : callable
        ``closure_at(mu) -> bool``, the closure verdict at friction ``mu`` (monotone in ``mu``).
    mu_max : float
        Largest friction tried.
    rtol : float
        Stop when the bracket is shorter than ``rtol * max(1, mu)``.

    Returns
    -------
    float
        ``0.0`` when already in closure without friction, ``inf`` when not in closure even at
        ``mu_max``, otherwise the threshold (the upper end of the final bracket; closure is
        strict, so at the threshold itself the verdict is False).

    Examples
    --------
    >>> round(minimum_friction(lambda mu: mu > 0.3), 9)
    0.3
    """
    if not callable(closure_at):
        raise TypeError(f"closure_at must be callable mu -> bool, got {type(closure_at).__name__}")
    mu_max = as_positive(mu_max, "mu_max")
    rtol = as_positive(rtol, "rtol", maximum=0.5)
    if closure_at(0.0):
        return 0.0
    if not closure_at(mu_max):
        return float("inf")
    lo, hi = 0.0, mu_max
    for _ in range(200):
        if hi - lo <= rtol * max(1.0, hi):
            break
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if closure_at(mid) else (mid, hi)
    return hi


def is_in_form_closure(normals, points) -> bool:
    """First-order form closure of frictionless contacts.

    Parameters
    ----------
    normals : array_like, shape (M, d)
        Inward contact normals (non-zero; normalised here), d = 2 or 3.
    points : array_like, shape (M, d)
        Contact points in the object frame.

    Examples
    --------
    >>> is_in_form_closure([[1, 0], [-1, 0], [0, 1], [0, -1]], [[-1, 0], [1, 0], [0, -1], [0, 1]])
    False
    >>> is_in_form_closure([[1, 0], [-1, 0], [0, 1], [0, -1]], [[-1, -0.5], [1, 0.5], [-0.5, -1], [0.5, 1]])
    True
    """
    as_vectors(normals, "normals", ndim=2)
    points = as_vectors(points, "points", ndim=2)
    return form_closure_program(grasp_wrench_matrix(normals, _normalised_points(points), 0.0, names=("normals", "points")))


def is_in_force_closure(forces, points, friction_coeffs, num_edges: int = 4) -> bool:
    """Force closure of point contacts with Coulomb friction (cones, or pyramids in 3-D).

    Parameters
    ----------
    forces : array_like, shape (M, d)
        Contact forces along the inward normals (any positive length), d = 2 or 3.
    points : array_like, shape (M, d)
        Contact points in the object frame.
    friction_coeffs : float or array_like, shape (M,)
        Friction coefficients, ``>= 0``; frictionless contacts contribute one column.
    num_edges : int
        In 3-D the cones are replaced by inscribed pyramids with this many edges, so the test is
        conservative: True implies closure with the true cones. The pyramid's orientation about
        each normal is fixed by :func:`gradelib.geometry.contact_frame` (the world axes), so
        rotating a whole grasp can change a verdict that only the pyramid's corners decide.

    Examples
    --------
    >>> is_in_force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.5)
    True
    >>> is_in_force_closure([[1, 0], [-1, 0]], [[-1, 0], [1, 0]], 0.0)
    False
    """
    as_vectors(forces, "forces", ndim=2)
    points = as_vectors(points, "points", ndim=2)
    return form_closure_program(grasp_wrench_matrix(forces, _normalised_points(points), friction_coeffs, num_edges))


def _phase_one_simplex(F: np.ndarray, max_pivots: int = 60, tol: float = 1e-9):
    """Is ``{k >= 1 : F_b k = 0}`` non-empty, for every grasp b of the stack F (B, n, c)?

    The homework's LP, decided by phase 1 of the simplex method run on all grasps at once: with
    ``k = 1 + s`` the question is whether ``F s = -F 1`` has a solution ``s >= 0``; artificial
    variables start as the basis, Dantzig's rule picks the entering column, the ratio test the
    leaving row, and every pivot is one numpy operation over the whole batch. A grasp is feasible
    when the phase-1 optimum (the sum of the artificials) is zero.

    Returns
    -------
    feasible, finished : ndarray of bool, shape (B,)
        ``finished`` is False for grasps still pivoting after ``max_pivots`` (degenerate cycling
        is possible with Dantzig's rule); the caller decides those with HiGHS.
    """
    B, m, c = F.shape
    rhs = -F.sum(axis=2)
    sign = np.where(rhs < 0, -1.0, 1.0)  # rows flipped so that the right-hand side is >= 0
    stuck = np.zeros(B, dtype=bool)
    eye = np.broadcast_to(np.eye(m), (B, m, m))
    T = np.concatenate([F * sign[:, :, None], eye, (rhs * sign)[:, :, None]], axis=2)
    obj = -T.sum(axis=1)  # reduced costs of phase 1 and, last, minus the objective
    obj[:, c : c + m] = 0.0
    feasible = np.zeros(B, dtype=bool)
    finished = np.zeros(B, dtype=bool)
    active = np.arange(B)
    for pivot in range(max_pivots + 1):
        j = obj[:, :-1].argmin(axis=1)
        rows = np.arange(active.size)
        optimal = obj[rows, j] >= -tol
        if optimal.any():
            done = active[optimal]
            finished[done] = True
            scale = 1.0 + np.abs(T[optimal][:, :, -1]).sum(axis=1)
            feasible[done] = -obj[optimal, -1] <= tol * scale
            keep = ~optimal
            active, T, obj, j = active[keep], T[keep], obj[keep], j[keep]
            rows = np.arange(active.size)
        if active.size == 0 or pivot == max_pivots:
            break
        col = T[rows, :, j]  # entering column, (b, m)
        usable = col > tol
        none = ~usable.any(axis=1)  # cannot happen in exact arithmetic (phase 1 is bounded)
        if none.any():
            stuck[active[none]] = True
            keep = ~none
            active, T, obj, j, col, usable = active[keep], T[keep], obj[keep], j[keep], col[keep], usable[keep]
            rows = np.arange(active.size)
            if active.size == 0:
                break
        ratio = np.where(usable, np.maximum(T[:, :, -1], 0.0) / np.where(usable, col, 1.0), np.inf)
        i = ratio.argmin(axis=1)  # leaving row
        prow = T[rows, i, :] / col[rows, i][:, None]
        T = T - col[:, :, None] * prow[:, None, :]
        T[rows, i, :] = prow
        obj = obj - obj[rows, j][:, None] * prow
    finished[stuck] = False
    return feasible, finished


def _positive_span_lp(F: np.ndarray) -> np.ndarray:
    """Positive-span test of a stack F (B, n, c) of full-rank matrices with one sparse LP.

    Grasp b gets variables (s_b, t_b) with k_b = t_b 1 + s_b: maximise sum t_b subject to
    F_b s_b + t_b F_b 1 = 0, s_b >= 0, 0 <= t_b <= 1. The blocks are independent, so the optimum
    has t_b = 1 exactly when grasp b positively spans, and t_b = 0 otherwise.
    """
    B, n, c = F.shape
    G = np.concatenate([F, F.sum(axis=2, keepdims=True)], axis=2)  # (B, n, c + 1)
    rows = (np.arange(B)[:, None, None] * n + np.arange(n)[None, :, None]) + np.zeros((1, 1, c + 1), int)
    cols = (np.arange(B)[:, None, None] * (c + 1) + np.arange(c + 1)[None, None, :]) + np.zeros((1, n, 1), int)
    A = sparse.csr_array((G.ravel(), (rows.ravel(), cols.ravel())), shape=(B * n, B * (c + 1)))
    cost = np.zeros((B, c + 1))
    cost[:, -1] = -1.0
    upper = np.full((B, c + 1), np.inf)
    upper[:, -1] = 1.0
    bounds = np.stack([np.zeros(B * (c + 1)), upper.ravel()], axis=1)
    res = linprog(cost.ravel(), A_eq=A, b_eq=np.zeros(B * n), bounds=bounds, method="highs")
    if res.status != 0:
        raise ClosureSolverError(f"batch LP solver status {res.status}: {res.message}")
    return res.x.reshape(B, c + 1)[:, -1] > 0.5


def is_in_force_closure_batch(
    forces, points, friction_coeffs, num_edges: int = 4, max_pivots: int = 60, chunk: int = 1000, method: str = "auto"
) -> np.ndarray:
    """Force closure of many grasps at once, with the verdicts of :func:`is_in_force_closure`.

    Taught in lesson ``03_force_closure`` (many grasps at once); used by the robust metrics of
    :mod:`gradelib.metrics`.

    Parameters
    ----------
    forces : array_like, shape (N, M, d)
        Contact forces of N grasps with M contacts each (inward normals), d = 2 or 3.
    points : array_like, shape (N, M, d)
        Contact points in the object frame (any unit: the verdicts are scale-free).
    friction_coeffs : float or array_like, shape (N, M)
    num_edges : int
        Pyramid edges in 3-D.
    max_pivots : int
        Simplex pivots before a grasp is handed to HiGHS (0 sends every grasp to HiGHS).
    chunk : int
        Grasps per sparse HiGHS LP (memory and solver-time trade-off).
    method : {"auto", "compiled", "simplex"}
        ``"simplex"``: the numpy simplex vectorised over the batch (the reference).
        ``"compiled"``: the same simplex grasp by grasp in machine code (needs numba, the
        ``scale`` extra); loading it costs about a second per process (numba's import and its
        cached code; 2-3 s more the first time on a machine, when it compiles).
        ``"auto"`` (default): compiled when numba is installed, else the numpy simplex. The first
        compiled call in a process loads the kernel; ``benchmarks/results/defaults.md`` measures the
        load and the number of grasps after which it is repaid (the break-even), and the later calls'
        speed. All three give the same verdicts (``tests/test_closure.py``).

    Returns
    -------
    ndarray of bool, shape (N,)

    Notes
    -----
    Exact, in three stages: rank-deficient grasps are rejected (as in
    :func:`form_closure_program`); planar two-contact grasps use the closed form of
    :func:`two_contact_force_closure`; every other grasp is decided by the homework's LP, solved
    by phase 1 of the simplex method (``_phase_one_simplex``, Dantzig's rule). Grasps still
    pivoting after ``max_pivots`` go into block-diagonal HiGHS LPs in which each grasp has its
    own slack ``t_b`` (``_positive_span_lp``), so one grasp's infeasibility cannot spoil another's
    answer.

    The compiled kernel builds each grasp's wrench columns with the same floating-point
    operations as :func:`grasp_wrench_matrix_batch` (identical matrices), runs the same pivots
    as the numpy simplex, and needs a rank test only for the grasps that phase 1 finds feasible
    (an infeasible one is not in closure whatever its rank). That test is a QR factorisation with
    pivoting: a ratio ``|R_nn| / |R_11| > 1e-9`` proves full rank (it bounds
    ``sigma_min / sigma_max`` from below by about 1e-11, far above the SVD's threshold
    ``max(n, c) eps``); a grasp below it, or one still pivoting, is decided by the reference path
    (SVD rank, numpy simplex, HiGHS). So every verdict is the reference's.

    Examples
    --------
    >>> forces = [[[1, 0], [-1, 0], [0, 1]], [[1, 0], [1, 0], [0, 1]]]
    >>> points = [[[-1, 0], [1, 0], [0, -1]], [[-1, 0], [-1, 1], [0, -1]]]
    >>> is_in_force_closure_batch(forces, points, 0.5)
    array([ True, False])
    """
    forces, points, mus, num_edges = _batch_contacts(forces, points, friction_coeffs, num_edges)
    max_pivots, chunk, method = _check_batch_options(max_pivots, chunk, method)
    if forces.shape[0] and forces.shape[1] == 0:
        raise ValueError(f"forces must hold at least one contact per grasp, got shape {forces.shape}")
    return _force_closure_batch(forces, points, mus, num_edges, max_pivots, chunk, method)


def _force_closure_batch(forces, points, mus, num_edges: int, max_pivots: int = 60, chunk: int = 1000,
                         method: str = "auto") -> np.ndarray:
    """:func:`is_in_force_closure_batch` of checked arguments (unit ``forces`` and ``points`` (N, M, d) float64,
    ``mus`` (N, M), M >= 1): what the public function and :func:`gradelib.metrics.robust_force_closure` call once
    their arguments are validated, so the arrays are checked once on the way."""
    N, M, d = forces.shape
    if N == 0:
        return np.zeros(0, dtype=bool)
    if d == 2 and M == 2:
        return _two_contact_verdicts(points, _unit(forces), mus)
    points = _normalised_points(points)
    k = 2 if d == 2 else num_edges
    if M * k <= (3 if d == 2 else 6):  # too few columns to positively span the wrench space
        return np.zeros(N, dtype=bool)
    if _use_compiled(method):
        F = _wrench_columns_compiled(forces, points, mus, num_edges)
        return _decide_compiled(F, max_pivots, chunk)
    F = _wrench_matrices(_unit(forces), points, mus, num_edges)  # (N, n, c); normalised again, as the public
    # grasp_wrench_matrix_batch did on this path before issue 29: the reference's matrices to the last bit
    return _decide_reference(F, max_pivots, chunk)


# ------------------------------------------------------------------ compiled kernel (numba)
# Plain Python loops that numba compiles (``_kernels``); each grasp is a few hundred flops, so
# the per-grasp overhead of numpy (temporary arrays, copies of the whole tableau per pivot) is
# what the compiled version removes. The same functions run (slowly) without numba in tests.

_KERNELS = {}


def _kernels() -> dict:
    """The compiled kernels, compiled or loaded from numba's cache on first use."""
    if not _KERNELS:
        import numba

        jit = numba.njit(cache=True, nogil=True)
        _KERNELS.update(columns=jit(_wrench_columns_loops), simplex=jit(_phase_one_loops), rank=jit(_rank_ratio_loops))
    return _KERNELS


def _numba_installed() -> bool:
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def _use_compiled(method: str) -> bool:
    """Whether a batch runs on the compiled kernel: ``"auto"`` whenever numba is installed (issue 29; the first
    call in a process pays the kernel's load, repaid after some 10^4 grasps: ``benchmarks/results/defaults.md``)."""
    if method == "simplex":
        return False
    if method == "compiled":
        if not _numba_installed():
            raise ValueError('method="compiled" needs numba (pip install "gradelib[scale]"); use method="simplex"')
        return True
    return bool(_KERNELS) or _numba_installed()


def _wrench_columns_compiled(forces, points, mus, num_edges) -> np.ndarray:
    """:func:`grasp_wrench_matrix_batch` of validated contacts by the compiled kernel (same values)."""
    N, M, d = forces.shape
    k = 2 if d == 2 else num_edges
    if d == 2:
        cosines, sines = np.array([1.0, -1.0]), np.zeros(2)
    else:
        angles = 2.0 * np.pi * np.arange(num_edges) / num_edges
        cosines, sines = np.cos(angles), np.sin(angles)
    F = np.empty((N, 3 if d == 2 else 6, M * k))
    _kernels()["columns"](
        np.ascontiguousarray(forces), np.ascontiguousarray(points), np.ascontiguousarray(mus), cosines, sines, F
    )
    return F


def _decide_compiled(F: np.ndarray, max_pivots: int, chunk: int) -> np.ndarray:
    """Verdicts of the stack F (B, n, c) by the compiled simplex; the doubtful ones by the reference."""
    kernels = _kernels()
    B = F.shape[0]
    feasible = np.zeros(B, dtype=bool)
    finished = np.zeros(B, dtype=bool)
    kernels["simplex"](F, max_pivots, 1e-9, feasible, finished, np.zeros(B, dtype=np.int64))
    verdict = feasible & finished
    check = np.flatnonzero(verdict)
    ratios = np.zeros(check.size)
    kernels["rank"](F, check, ratios)
    doubtful = np.concatenate([np.flatnonzero(~finished), check[ratios <= 1e-9]])
    if doubtful.size:
        verdict[doubtful] = _decide_reference(F[doubtful], max_pivots, chunk)
    return verdict


def _wrench_columns_loops(forces, points, mus, cosines, sines, F):
    """Fill F[b, :, i k + j] with the wrench of edge j of contact i of grasp b.

    The arithmetic of :func:`grasp_wrench_matrix_batch` operation by operation (the force is
    normalised twice, as there; the frame is :func:`gradelib.geometry.contact_frame`'s), so the
    matrices are identical. ``cosines, sines`` (k,): the edge angles (planar: ``(1, -1), (0, 0)``
    with the tangent ``(n_y, -n_x)`` as the first axis).
    """
    N, M, d = forces.shape
    k = cosines.shape[0]
    for b in range(N):
        for i in range(M):
            f0 = forces[b, i, 0]
            f1 = forces[b, i, 1]
            f2 = forces[b, i, 2] if d == 3 else 0.0
            length = np.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
            f0, f1, f2 = f0 / length, f1 / length, f2 / length
            length = np.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
            scale = mus[b, i] * length
            n0, n1, n2 = f0 / length, f1 / length, f2 / length
            x0, x1, x2 = n1, -n0, 0.0  # planar tangent
            y0, y1, y2 = 0.0, 0.0, 0.0
            if d == 3:  # x: the world axis least aligned with n, made orthogonal to it
                a0, a1, a2 = abs(n0), abs(n1), abs(n2)
                if a0 <= a1 and a0 <= a2:
                    x0, x1, x2 = 1.0 - n0 * n0, -n0 * n1, -n0 * n2
                elif a1 <= a2:
                    x0, x1, x2 = -n1 * n0, 1.0 - n1 * n1, -n1 * n2
                else:
                    x0, x1, x2 = -n2 * n0, -n2 * n1, 1.0 - n2 * n2
                xl = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
                x0, x1, x2 = x0 / xl, x1 / xl, x2 / xl
                y0, y1, y2 = n1 * x2 - n2 * x1, n2 * x0 - n0 * x2, n0 * x1 - n1 * x0
            p0 = points[b, i, 0]
            p1 = points[b, i, 1]
            p2 = points[b, i, 2] if d == 3 else 0.0
            for j in range(k):
                col = i * k + j
                e0 = f0 + scale * (cosines[j] * x0 + sines[j] * y0)
                e1 = f1 + scale * (cosines[j] * x1 + sines[j] * y1)
                F[b, 0, col] = e0
                F[b, 1, col] = e1
                if d == 2:
                    F[b, 2, col] = p0 * e1 - p1 * e0
                else:
                    e2 = f2 + scale * (cosines[j] * x2 + sines[j] * y2)
                    F[b, 2, col] = e2
                    F[b, 3, col] = p1 * e2 - p2 * e1
                    F[b, 4, col] = p2 * e0 - p0 * e2
                    F[b, 5, col] = p0 * e1 - p1 * e0


def _phase_one_loops(F, max_pivots, tol, feasible, finished, pivots):
    """``_phase_one_simplex`` grasp by grasp: the same tableau, pricing, ratio test and tolerances.

    Writes ``feasible[b]``, ``finished[b]`` (False when still pivoting after ``max_pivots`` or
    stuck) and ``pivots[b]`` (pivots made) for every grasp of F (B, m, c).
    """
    B, m, c = F.shape
    width = c + m + 1
    T = np.empty((m, width))
    obj = np.empty(width)
    col = np.empty(m)
    for b in range(B):
        for r in range(m):  # [F | I | -F 1], rows flipped so that the right-hand side is >= 0
            rhs = 0.0
            for q in range(c):
                rhs += F[b, r, q]
            rhs = -rhs
            sign = -1.0 if rhs < 0.0 else 1.0
            for q in range(c):
                T[r, q] = F[b, r, q] * sign
            for q in range(m):
                T[r, c + q] = 1.0 if q == r else 0.0
            T[r, width - 1] = rhs * sign
        for q in range(width):  # reduced costs of phase 1 and, last, minus the objective
            s = 0.0
            for r in range(m):
                s += T[r, q]
            obj[q] = 0.0 if c <= q < c + m else -s
        feasible[b] = False
        finished[b] = False
        pivots[b] = 0
        for pivot in range(max_pivots + 1):
            j = 0
            for q in range(1, width - 1):  # Dantzig: the most negative reduced cost (first on ties)
                if obj[q] < obj[j]:
                    j = q
            if obj[j] >= -tol:  # optimal: feasible when the artificials sum to zero
                scale = 0.0
                for r in range(m):
                    scale += abs(T[r, width - 1])
                feasible[b] = -obj[width - 1] <= tol * (1.0 + scale)
                finished[b] = True
                break
            if pivot == max_pivots:
                break
            i = -1
            best = np.inf
            for r in range(m):  # ratio test: the leaving row (first on ties)
                col[r] = T[r, j]
                if col[r] > tol:
                    ratio = max(T[r, width - 1], 0.0) / col[r]
                    if ratio < best:
                        best, i = ratio, r
            if i < 0:  # no usable row (cannot happen in exact arithmetic): left to the reference
                break
            for q in range(width):
                T[i, q] = T[i, q] / col[i]
            for r in range(m):
                if r != i:
                    for q in range(width):
                        T[r, q] = T[r, q] - col[r] * T[i, q]
            factor = obj[j]
            for q in range(width):
                obj[q] = obj[q] - factor * T[i, q]
            pivots[b] += 1


def _rank_ratio_loops(F, grasps, ratios):
    """``ratios[g] = |R_nn| / |R_11|`` of a QR with row pivoting of ``F[grasps[g]]`` (n x c).

    Modified Gram-Schmidt, each step taking the remaining row of largest norm. ``R_11`` is the
    largest row norm (at most ``sigma_max``) and ``|R_nn|`` at most ``21 sigma_min`` for n <= 6
    (the pivoted-QR bound ``sqrt(4^n + 6n - 1) / 3``), so a ratio above 1e-9 proves
    ``sigma_min / sigma_max > 1e-11 / sqrt(n)``: full rank.
    """
    n, c = F.shape[1], F.shape[2]
    R = np.empty((n, c))
    for g in range(grasps.shape[0]):
        b = grasps[g]
        for r in range(n):
            for q in range(c):
                R[r, q] = F[b, r, q]
        first = 0.0
        ratios[g] = 0.0
        for step in range(n):
            best, best_norm = step, -1.0
            for r in range(step, n):
                s = 0.0
                for q in range(c):
                    s += R[r, q] * R[r, q]
                if s > best_norm:
                    best, best_norm = r, s
            for q in range(c):
                R[step, q], R[best, q] = R[best, q], R[step, q]
            norm = np.sqrt(best_norm)
            if step == 0:
                first = norm
            if norm == 0.0 or first == 0.0:
                break
            if step == n - 1:
                ratios[g] = norm / first
            for q in range(c):
                R[step, q] = R[step, q] / norm
            for r in range(step + 1, n):
                dot = 0.0
                for q in range(c):
                    dot += R[r, q] * R[step, q]
                for q in range(c):
                    R[r, q] = R[r, q] - dot * R[step, q]


def two_contact_force_closure(points, normals, friction_coeffs) -> np.ndarray:
    """Two-finger force-closure test: the contact line lies strictly inside both friction cones.

    With ``u`` the unit vector from contact 0 to contact 1 and ``alpha = atan(mu)`` the cone
    half-angle, the grasp is force closure when either
    ``angle(n0, u) < alpha0 and angle(n1, -u) < alpha1`` (squeezing) or
    ``angle(n0, -u) < alpha0 and angle(n1, u) < alpha1`` (expanding, fingers pushing outward),
    tested as ``n . u > cos(alpha) = 1 / sqrt(1 + mu^2)``.

    In the plane this equals the LP of :func:`is_in_force_closure` (Nguyen 1988). In 3-D it is the
    right test only for **soft fingers** (torsional friction): two hard point contacts can never
    be force closure in 3-D, since every contact force meets the line through both contacts and so
    no torque about that line can be resisted.

    Parameters
    ----------
    points : array_like, shape (..., 2, d)
    normals : array_like, shape (..., 2, d)
        Inward contact normals, d = 2 or 3.
    friction_coeffs : float or array_like, shape (..., 2)

    Returns
    -------
    bool or ndarray of bool, shape (...)
        Coincident contacts give False.

    Examples
    --------
    >>> bool(two_contact_force_closure([[-1, 0], [1, 0]], [[1, 0], [-1, 0]], 0.1))
    True
    >>> bool(two_contact_force_closure([[-1, 0], [1, 0]], [[1, 1], [-1, 0]], 0.5))
    False
    """
    points = as_vectors(points, "points")
    normals = as_unit_vectors(normals, "normals")
    if points.ndim < 2 or points.shape[-2] != 2:
        raise ValueError(f"points must have shape (..., 2, d), got {points.shape}")
    if normals.shape != points.shape:
        raise ValueError(f"normals must have the shape of points {points.shape}, got {normals.shape}")
    mus = as_coefficients(friction_coeffs, "friction_coeffs", points.shape[:-1])
    return _two_contact_verdicts(points, normals, mus)


def _two_contact_verdicts(points: np.ndarray, normals: np.ndarray, mus: np.ndarray) -> np.ndarray:
    """The arithmetic of :func:`two_contact_force_closure` on checked (..., 2, d) arrays with unit
    ``normals`` and (..., 2) ``mus``: the connecting line inside both friction cones, pointing
    inward at both contacts (a squeeze) or outward at both (an expansion)."""
    line = points[..., 1, :] - points[..., 0, :]
    length = np.linalg.norm(line, axis=-1)
    u = line / np.where(length > 0, length, 1.0)[..., None]
    cos0 = np.sum(normals[..., 0, :] * u, axis=-1)
    cos1 = np.sum(normals[..., 1, :] * u, axis=-1)
    limit = 1.0 / np.sqrt(1.0 + mus**2)  # cos(atan(mu))
    squeeze = (cos0 > limit[..., 0]) & (-cos1 > limit[..., 1])
    expand = (-cos0 > limit[..., 0]) & (cos1 > limit[..., 1])
    return (length > 1e-12) & (squeeze | expand)
