"""Exercise checks of lesson 04: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .. import socp
from .framework import Case, CheckResult, _recorded, _run_split, calling, forbids, run_check

forbids("check_grasp_map", "gradelib.socp.grasp_map")
forbids("check_canonical_form", "gradelib.socp.socp_canonical_form", "gradelib.socp.grasp_map")
forbids("check_grasp_optimization", "gradelib.socp.grasp_optimization", "gradelib.socp.grasp_optimization_cvxpy",
        "gradelib.socp.socp_canonical_form", "gradelib.socp.grasp_map")
forbids("check_precompute", "gradelib.socp.precompute_force_closure", "gradelib.socp.grasp_optimization",
        "gradelib.socp.grasp_optimization_cvxpy")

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


PUSH_HINT = ("a frictionless contact must push: with mu = 0 the cone ||f_t|| <= mu f_n is only the line f_t = 0, "
             "with either sign of f_n, so add f_n >= 0 at every contact")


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


def _grasp_map_cases() -> list:
    rng = np.random.default_rng(105)
    n3, p3 = rng.normal(size=(3, 3)).round(3), rng.normal(size=(3, 3)).round(3)
    two_n, two_p = np.array([[0.0, 1.0], [0.0, -1.0]]), np.array([[0.5, -1.0], [-0.5, 1.0]])
    return [
        Case("map/planar-one", "planar, one contact", (np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]])),
             "rows (fx, fy, tau): the torque row of contact i is p_i x (T_i f_i), with T_i = [t_i, n_i] (tangent, then normal)",
             kind="grasp_map", expected=[[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
        Case("map/spatial-one", "spatial, one contact", (np.array([[-1.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])),
             "stack T_i over [p_i]x T_i (6 x 3 per contact); use cross_matrix(p_i); T_i is a rotation whose last "
             "column is the normal n_i (any tangent axes)",
             kind="grasp_map", expected=socp.grasp_map([[-1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])),
        Case("map/order", "two contacts side by side", (two_n, two_p),
             "columns contact by contact: Phi = [block_1, block_2, ...], not interleaved",
             kind="grasp_map", expected=socp.grasp_map(two_n, two_p)),
        Case("map/random", "", (n3, p3), "spatial case with three contacts (normalise the normals first)",
             kind="grasp_map", hidden=True, reference=lambda: socp.grasp_map(n3, p3)),
    ]


@_recorded
def check_grasp_map(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> the grasp map Phi (lesson 04, exercise 1).

    Judged up to each contact's choice of tangent axes: any right-handed frame ``T_i`` with the
    normal last gives a right grasp map (:func:`gradelib.checks.framework.grasp_map_invariant`).
    """
    return run_check("check_grasp_map", calling(fn, ("vectors", "vectors")), _grasp_map_cases())


def _is_vector(v) -> bool:
    try:
        return np.asarray(v, dtype=float).ndim == 1
    except (TypeError, ValueError):  # a list of matrices of different shapes
        return False


def _as_socp_data(value) -> "socp.SOCPData":
    """Canonical data from :class:`gradelib.socp.SOCPData`, a dict, ``(h, A, b, c, d, F, g)``, or
    the starter's ``solve_socp`` argument order ``(As, bs, cs, ds, F, g, h)`` (with or without the
    cvxpy variable ``x`` first). Scalar ``b_i`` (the starter's ``b = 0``) are broadcast to ``A_i``'s rows."""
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


def _canonical_cases() -> list:
    hold = two_finger_hold(0.5, weight=2.0)
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.4, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]))
    pull = frictionless_pull()
    support = frictionless_support()
    planar_support = (np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]]), np.array([[-1.0, 0.0], [1.0, 0.0], [0.3, -1.0]]),
                      np.array([0.5, 0.5, 0.0]), np.array([0.2, 1.0, -0.3]))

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

    # the equality constraints' sign, judged by the optimum on a grasp where balancing w_ext and -w_ext differ
    # (frame and variable order free; on the symmetric hold both signs give the same optimum)
    sign_n, sign_p = ring_grasp()
    signed = (sign_n, sign_p, 0.5, np.array([1.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
    signed_best = float(np.linalg.norm(socp.grasp_optimization(*signed), axis=1).max())

    def rhs_sign(value):  # F x = g must say Phi f + w_ext = 0, for either overall sign of (F, g)
        got = _solved_objective(_as_socp_data(value))
        return got is not None and bool(np.isclose(got, signed_best, rtol=1e-5))

    def optimum(args, expected):
        def judge(value):
            value = _solved_objective(_as_socp_data(value))
            return value is not None and bool(np.isclose(value, expected, rtol=1e-5))

        return judge

    hold_best = 1.0 * np.sqrt(1 + 1 / 0.25)
    push_cones = PUSH_HINT + " (one more cone per contact, ||0|| <= e_n'x: A_i with no rows, c_i picking f_n)"
    return [
        Case("canon/shapes", "sizes for two contacts", hold,
             "x = [f; s] has M*d + 1 = 7 entries; F = [Phi, 0] is 6 x 7; 2M = 4 cones (friction and epigraph), "
             "plus M = 2 push cones ||0|| <= f_n if you add them", judge=shapes),
        Case("canon/objective", "objective picks s", hold, "h = e_s: minimise only the epigraph variable s", judge=objective),
        Case("canon/sign", "equality constraints", signed,
             "Phi f + w_ext = 0 means F x = g with F = [Phi 0] and g = -w_ext (three fingers on a ring, where balancing "
             "-w_ext costs less than w_ext; if 'solves the two-finger hold' passed, where both signs cost the same, "
             "the sign of g is the suspect)", judge=rhs_sign),
        Case("canon/optimum", "solves the two-finger hold", hold,
             "both cone families are needed: M friction cones ||f_t|| <= mu f_n and M epigraph cones ||f_i|| <= s",
             judge=optimum(hold, hold_best)),
        Case("canon/pull", "frictionless finger, only a pull balances", pull,
             push_cones + "; here your program must be infeasible", judge=infeasible),
        Case("canon/support", "frictionless support under an upward push", support, push_cones,
             judge=optimum(support, 0.5 * np.sqrt(1 + 1 / 0.25))),
        Case("canon/ring", "", ring, "three contacts: one friction cone and one epigraph cone per contact",
             kind="scalar", hidden=True, reference=lambda: _solved_objective(socp.socp_canonical_form(*ring))),
        Case("canon/planar-support", "", planar_support, push_cones, kind="scalar", hidden=True,
             reference=lambda: _solved_objective(socp.socp_canonical_form(*planar_support))),
    ]


@_recorded
def check_canonical_form(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> canonical SOCP data.

    The result may be a :class:`gradelib.socp.SOCPData`, a dict, a tuple ``(h, A, b, c, d, F, g)``
    with lists ``A, b, c, d`` over the cones, or the starter's ``solve_socp`` order
    ``(As, bs, cs, ds, F, g, h)`` (lesson 04, exercise 2). Judged by what the data solve to, so the
    order of ``x``, the contact frames and the overall sign of ``F x = g`` are free.
    """
    fn = calling(fn, ("vectors", "vectors", "coeffs", "keep"))

    def solved(*args):
        value = _solved_objective(_as_socp_data(fn(*args)))
        return np.nan if value is None else value

    return _run_split("check_canonical_form", _canonical_cases(), fn, solved)


def _optimization_cases() -> list:
    hold = two_finger_hold(0.5, weight=2.0)
    pull = frictionless_pull()
    support = frictionless_support()
    top_n, top_p = ring_grasp()
    topped = (np.vstack([top_n, [0.0, 0.0, -1.0]]), np.vstack([top_p, [0.0, 0.0, 0.04]]), np.array([0.6, 0.6, 0.6, 0.0]),
              np.array([0.5, 0.0, -3.0, 0.0, 0.02, 0.0]))
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.6, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]))
    planar = (np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-1.0, 0.0], [1.0, 0.0]]), 1.0, np.array([0.0, -1.0, 0.0]))
    tilted = (np.array([[1.0, 0.2, 0.1], [-1.0, 0.1, 0.0], [0.0, -1.0, 0.2]]), np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.01], [0.0, 0.05, 0.0]]),
              0.7, np.array([0.1, -0.2, -1.0, 0.002, 0.0, 0.001]))

    def admissible(args):
        return lambda value: _admissible(value, args[0], args[1], args[2], args[3])

    def best(args, value):
        return lambda f: _admissible(f, *args) and bool(np.isclose(np.linalg.norm(np.asarray(f, float), axis=1).max(), value, rtol=1e-4))

    def raised_infeasible(value):
        return isinstance(value, socp.InfeasibleGraspError)

    hold_best = 1.0 * np.sqrt(1 + 1 / 0.25)
    return [
        Case("opt/planar", "homework planar case", planar,
             "return world-frame forces, shape (M, d) or a list of M forces: rotate each local force with T_i "
             "(returning the local-frame forces x[:-1].reshape(M, d) is the common bug)", expected=[[0.5, 0.5], [-0.5, 0.5]]),
        Case("opt/admissible", "equilibrium and cones (3-D)", tilted,
             "check Phi f + w_ext = 0 and ||f_t|| <= mu f_n for your solution", judge=admissible(tilted)),
        Case("opt/hold", "two-finger hold optimum", hold,
             f"each finger carries W/2 = 1 N by friction with f_n = W/(2 mu) = 2 N, so the largest force is "
             f"(W/2) sqrt(1 + 1/mu^2) = {hold_best:.3f} N: check that your forces balance the weight "
             "(Phi f + w_ext = 0, world frame) inside the cones", judge=best(hold, hold_best)),
        Case("opt/tilted-best", "three fingers, min-max optimum", tilted,
             "if 'equilibrium and cones (3-D)' passed, your forces are admissible but their largest norm is above the "
             "optimum: minimise max_i ||f_i|| (epigraph variable s), not a sum of norms or normal forces (minimising a "
             "sum gives the same forces on the two-finger hold, not here); if it failed, fix that first",
             judge=best(tilted, float(np.linalg.norm(socp.grasp_optimization(*tilted), axis=1).max()))),
        Case("opt/pull", "frictionless finger, only a pull balances", pull,
             PUSH_HINT + "; then cvxpy reports the problem infeasible: raise InfeasibleGraspError(message, problem.status)",
             judge=raised_infeasible),
        Case("opt/support", "frictionless support under an upward push", support, PUSH_HINT,
             judge=best(support, 0.5 * np.sqrt(1 + 1 / 0.25))),
        Case("opt/ring", "", ring, "three contacts on a ring: each carries a third of the weight",
             kind="scalar", hidden=True, reference=lambda: float(np.linalg.norm(socp.grasp_optimization(*ring), axis=1).max())),
        Case("opt/topped-ring", "", topped, PUSH_HINT + " (here a frictionless finger on top)",
             kind="scalar", hidden=True, reference=lambda: float(np.linalg.norm(socp.grasp_optimization(*topped), axis=1).max())),
    ]


_EXPECT_INFEASIBLE = {"opt/pull"}


def _catching_infeasible(fn):
    """``fn`` whose :class:`gradelib.socp.InfeasibleGraspError` is returned (for the cases that expect it)."""
    def wrapped(*args):
        try:
            return fn(*args)
        except socp.InfeasibleGraspError as err:
            return err

    return wrapped


def _run_in_order(title: str, cases: list, visible_fn_for, hidden_fn) -> CheckResult:
    """Visible cases in order, each judged on ``visible_fn_for(case)``'s result, then the hidden ones on ``hidden_fn``'s."""
    result = CheckResult(title)
    for case in cases:
        if not case.hidden:
            result.rows += run_check(title, visible_fn_for(case), [case]).rows
    result.rows += run_check(title, hidden_fn, [c for c in cases if c.hidden]).rows
    return result


@_recorded
def check_grasp_optimization(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> (M, d) forces (lesson 04).

    ``fn`` raises :class:`gradelib.socp.InfeasibleGraspError` when no pushing forces inside the
    cones balance the wrench (the visible case "frictionless finger, only a pull balances").
    It gets the homework's argument types (lists of arrays, ``friction_coeffs[i]`` per contact)
    or the lesson's, may return an (M, d) array or a list of M world-frame forces, and is judged
    by feasibility (equilibrium, cones, ``f_n >= 0``) and optimality (the largest force norm), so
    any contact frames, formulation and solver will do.
    """
    fn = calling(fn, ("vectors", "vectors", "coeffs", "keep"), passthrough=(socp.InfeasibleGraspError,))
    largest = lambda *args: float(np.linalg.norm(np.asarray(fn(*args), float), axis=1).max())  # noqa: E731
    catching = _catching_infeasible(fn)

    return _run_in_order("check_grasp_optimization", _optimization_cases(),
                         lambda case: catching if case.id in _EXPECT_INFEASIBLE else fn, largest)


def _precompute_cases() -> list:
    ring_n, ring_p = ring_grasp()
    rng = np.random.default_rng(106)
    queries = rng.normal(size=(4, 6)) * np.array([1, 1, 1, 0.02, 0.02, 0.02])
    topped = (np.vstack([ring_n, [0.0, 0.0, -1.0]]), np.vstack([ring_p, [0.0, 0.0, 0.04]]), np.array([0.6, 0.6, 0.6, 0.0]))
    topped_queries = np.vstack([[0.0, 0.0, -1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.02, 0.0], queries])

    def admissible_topped(fc):
        return all(_admissible(fc(w), *topped, w) for w in topped_queries)

    def admissible_all(fc):
        return all(_admissible(fc(w), ring_n, ring_p, 0.6, w) for w in queries)

    def uses_negative_parts(fc):
        w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        return _admissible(fc(w), ring_n, ring_p, 0.6, w) and _admissible(fc(-w), ring_n, ring_p, 0.6, -w)

    def scales(fc):
        w = queries[0]
        return bool(np.allclose(np.asarray(fc(3.0 * w), float), 3.0 * np.asarray(fc(w), float), rtol=1e-6, atol=1e-9))

    def no_better_than_optimum(fc):
        w = queries[1]
        opt = np.linalg.norm(socp.grasp_optimization(ring_n, ring_p, 0.6, w), axis=1).max()
        return np.linalg.norm(np.asarray(fc(w), float), axis=1).max() >= opt * (1 - 1e-5)

    args = (ring_n, ring_p, 0.6)
    return [
        Case("pre/admissible", "balances random wrenches", args,
             "f = sum_j (w_j)+ f_j^+ + (w_j)- f_j^-: combine the 12 precomputed solutions with the positive and negative parts",
             judge=admissible_all),
        Case("pre/negative", "negative components", args,
             "(x)- = max(0, -x) is the size of the negative part: use the solution for -e_j with it", judge=uses_negative_parts),
        Case("pre/scaling", "positive scaling", args, "the heuristic is positively homogeneous: f(3 w) = 3 f(w)", judge=scales),
        Case("pre/bound", "never below the optimum", args,
             "a combination of feasible solutions can not beat the SOCP optimum; check your signs", judge=no_better_than_optimum),
        Case("pre/frictionless", "a frictionless finger on top", topped,
             PUSH_HINT + ": every precomputed f_j^+ and f_j^- must push, so solve the 12 unit-wrench problems with it",
             judge=admissible_topped),
    ]


@_recorded
def check_precompute(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs)`` -> ``force_closure(wrench_ext)`` (lesson 04).

    ``force_closure(w)`` may return an (M, d) array or a list of M forces (the starter's).
    """
    cases = _precompute_cases()
    fn = calling(fn, ("vectors", "vectors", "coeffs"))
    built = {}

    def run(*args):  # one precomputation per grasp, shared by the cases on that grasp
        key = tuple(np.asarray(a, float).tobytes() for a in args)
        if key not in built:
            built[key] = fn(*args)
        return built[key]

    return run_check("check_precompute", run, cases)
