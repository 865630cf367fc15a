"""Exercise checks of lesson 04: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .. import socp
from .framework import Case, CheckResult, _recorded, _run_split, run_check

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


def _admissible(forces, normals, points, mu, w, tol=1e-5) -> bool:
    """:func:`gradelib.socp.is_admissible` with a tolerance relative to the force and wrench sizes."""
    f = np.asarray(forces, float)
    if f.shape != np.shape(points):
        return False
    scale = 1.0 + np.abs(f).max() + np.abs(w).max()
    return socp.is_admissible(f, normals, points, mu, w, tol * scale)


def _grasp_map_cases() -> list:
    rng = np.random.default_rng(105)
    n3, p3 = rng.normal(size=(3, 3)).round(3), rng.normal(size=(3, 3)).round(3)
    two_n, two_p = np.array([[0.0, 1.0], [0.0, -1.0]]), np.array([[0.5, -1.0], [-0.5, 1.0]])
    return [
        Case("map/planar-one", "planar, one contact", (np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]])),
             "rows (fx, fy, tau): the torque row of contact i is p_i x (T_i f_i), with T_i = contact_frame(n_i)",
             expected=[[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
        Case("map/spatial-one", "spatial, one contact", (np.array([[-1.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])),
             "stack T_i over [p_i]x T_i (6 x 3 per contact); use cross_matrix(p_i)",
             expected=socp.grasp_map([[-1.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]])),
        Case("map/order", "two contacts side by side", (two_n, two_p),
             "columns contact by contact: Phi = [block_1, block_2, ...], not interleaved",
             expected=socp.grasp_map(two_n, two_p)),
        Case("map/random", "", (n3, p3), "spatial case with three contacts (normalise the normals first)",
             hidden=True, reference=lambda: socp.grasp_map(n3, p3)),
    ]


@_recorded
def check_grasp_map(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> the grasp map Phi (lesson 04, exercise 1)."""
    return run_check("check_grasp_map", fn, _grasp_map_cases())


def _as_socp_data(value) -> "socp.SOCPData":
    if isinstance(value, dict):
        value = socp.SOCPData(**{k: value[k] for k in ("h", "A", "b", "c", "d", "F", "g")})
    if not isinstance(value, socp.SOCPData):
        value = socp.SOCPData(*value)
    return socp.SOCPData(
        h=np.asarray(value.h, float), A=[np.asarray(a, float) for a in value.A], b=[np.asarray(v, float) for v in value.b],
        c=[np.asarray(v, float) for v in value.c], d=[float(v) for v in value.d], F=np.asarray(value.F, float),
        g=np.asarray(value.g, float),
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

    def shapes(value):
        data = _as_socp_data(value)
        return data.h.shape == (7,) and data.F.shape == (6, 7) and len(data.A) == 4

    def objective(value):  # h picks one variable (s), in whatever position the learner put it
        h = _as_socp_data(value).h
        return bool(np.count_nonzero(h) == 1 and np.isclose(h.max(), 1.0))

    def rhs_sign(value):  # F x = g must say Phi f + w_ext = 0, for either overall sign of (F, g)
        data = _as_socp_data(value)
        w = hold[3]
        sigma = -float(data.g @ w) / float(w @ w)  # F = sigma [Phi 0] (columns in any order), g = -sigma w
        if not (np.isclose(abs(sigma), 1.0) and np.allclose(data.g, -sigma * w)):
            return False
        F_f = np.delete(data.F, int(np.argmax(data.h)), axis=1) / sigma
        Phi = socp.grasp_map(hold[0], hold[1])
        canon = lambda A: A[:, np.lexsort(np.round(A, 9)[::-1])]  # noqa: E731  columns in a fixed order
        return F_f.shape == Phi.shape and bool(np.allclose(canon(F_f), canon(Phi), atol=1e-9))

    def optimum(args, expected):
        def judge(value):
            value = _solved_objective(_as_socp_data(value))
            return value is not None and bool(np.isclose(value, expected, rtol=1e-5))

        return judge

    hold_best = 1.0 * np.sqrt(1 + 1 / 0.25)
    return [
        Case("canon/shapes", "sizes for two contacts", hold,
             "x = [f; s] has M*d + 1 = 7 entries; F = [Phi, 0] is 6 x 7; 2M = 4 cones", judge=shapes),
        Case("canon/objective", "objective picks s", hold, "h = e_s: minimise only the epigraph variable s", judge=objective),
        Case("canon/sign", "equality constraints", hold, "Phi f + w_ext = 0 means F x = g with F = [Phi 0] and g = -w_ext", judge=rhs_sign),
        Case("canon/optimum", "solves the two-finger hold", hold,
             "both cone families are needed: M friction cones ||f_t|| <= mu f_n and M epigraph cones ||f_i|| <= s",
             judge=optimum(hold, hold_best)),
        Case("canon/ring", "", ring, "three contacts: one friction cone and one epigraph cone per contact",
             kind="scalar", hidden=True, reference=lambda: _solved_objective(socp.socp_canonical_form(*ring))),
    ]


@_recorded
def check_canonical_form(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> canonical SOCP data.

    The result may be a :class:`gradelib.socp.SOCPData`, a dict or a tuple
    ``(h, A, b, c, d, F, g)`` with lists ``A, b, c, d`` over the cones (lesson 04, exercise 2).
    """
    def solved(*args):
        value = _solved_objective(_as_socp_data(fn(*args)))
        return np.nan if value is None else value

    return _run_split("check_canonical_form", _canonical_cases(), fn, solved)


def _optimization_cases() -> list:
    hold = two_finger_hold(0.5, weight=2.0)
    ring_n, ring_p = ring_grasp()
    ring = (ring_n, ring_p, 0.6, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]))
    planar = (np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([[-1.0, 0.0], [1.0, 0.0]]), 1.0, np.array([0.0, -1.0, 0.0]))
    tilted = (np.array([[1.0, 0.2, 0.1], [-1.0, 0.1, 0.0], [0.0, -1.0, 0.2]]), np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.01], [0.0, 0.05, 0.0]]),
              0.7, np.array([0.1, -0.2, -1.0, 0.002, 0.0, 0.001]))

    def admissible(args):
        return lambda value: _admissible(value, args[0], args[1], args[2], args[3])

    def best(args, value):
        return lambda f: _admissible(f, *args) and bool(np.isclose(np.linalg.norm(f, axis=1).max(), value, rtol=1e-4))

    return [
        Case("opt/planar", "homework planar case", planar,
             "return world-frame forces, shape (M, d): rotate each local force with T_i", expected=[[0.5, 0.5], [-0.5, 0.5]]),
        Case("opt/admissible", "equilibrium and cones (3-D)", tilted,
             "check Phi f + w_ext = 0 and ||f_t|| <= mu f_n for your solution", judge=admissible(tilted)),
        Case("opt/hold", "two-finger hold optimum", hold,
             "minimise the largest force norm (epigraph variable s), not the sum of forces", judge=best(hold, 1.0 * np.sqrt(1 + 1 / 0.25))),
        Case("opt/tilted-best", "three fingers, min-max optimum", tilted,
             "the objective is max_i ||f_i||; minimising a sum (of norms or normal forces) gives another answer here",
             judge=best(tilted, float(np.linalg.norm(socp.grasp_optimization(*tilted), axis=1).max()))),
        Case("opt/ring", "", ring, "three contacts on a ring: each carries a third of the weight",
             kind="scalar", hidden=True, reference=lambda: float(np.linalg.norm(socp.grasp_optimization(*ring), axis=1).max())),
    ]


@_recorded
def check_grasp_optimization(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs, wrench_ext)`` -> (M, d) forces (lesson 04)."""
    largest = lambda *args: float(np.linalg.norm(np.asarray(fn(*args), float), axis=1).max())  # noqa: E731
    return _run_split("check_grasp_optimization", _optimization_cases(), fn, largest)


def _precompute_cases() -> list:
    ring_n, ring_p = ring_grasp()
    rng = np.random.default_rng(106)
    queries = rng.normal(size=(4, 6)) * np.array([1, 1, 1, 0.02, 0.02, 0.02])

    def admissible_all(fc):
        return all(_admissible(fc(w), ring_n, ring_p, 0.6, w) for w in queries)

    def uses_negative_parts(fc):
        w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        return _admissible(fc(w), ring_n, ring_p, 0.6, w) and _admissible(fc(-w), ring_n, ring_p, 0.6, -w)

    def scales(fc):
        w = queries[0]
        return bool(np.allclose(fc(3.0 * w), 3.0 * fc(w), rtol=1e-6, atol=1e-9))

    def no_better_than_optimum(fc):
        w = queries[1]
        opt = np.linalg.norm(socp.grasp_optimization(ring_n, ring_p, 0.6, w), axis=1).max()
        return np.linalg.norm(fc(w), axis=1).max() >= opt * (1 - 1e-5)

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
    ]


@_recorded
def check_precompute(fn) -> CheckResult:
    """Check ``fn(grasp_normals, points, friction_coeffs)`` -> ``force_closure(wrench_ext)`` (lesson 04)."""
    cases = _precompute_cases()
    built = {}

    def run(*args):
        if "fc" not in built:
            built["fc"] = fn(*args)
        return built["fc"]

    return run_check("check_precompute", run, cases)
