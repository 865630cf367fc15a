"""Exercise checks of lesson 02: visible cases, hints, catalogued mistakes, forbidden references and the
check function (hidden cases: ``instructor/hidden/lesson02.py``)."""

from __future__ import annotations


import numpy as np
from scipy.optimize import linprog

from .grasps import CUBE7, TRIANGLE
from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check

forbids("check_form_closure", "gradelib.closure.is_in_form_closure", "gradelib.closure.is_in_force_closure",
        "gradelib.closure.is_in_force_closure_batch", "gradelib.closure.form_closure_program",
        "gradelib.closure.form_closure_program_batch", "gradelib.closure.grasp_wrench_matrix",
        "gradelib.closure.grasp_wrench_matrix_batch", "gradelib.closure._phase_one_simplex", "gradelib.closure._force_closure_batch",
        "gradelib.closure._decide_compiled", "gradelib.closure._decide_reference", "gradelib.closure._wrench_matrices",
        "gradelib.closure._wrench_columns_compiled",
        "gradelib.closure._positive_span_lp", "gradelib.planar.graphical_form_closure",
        "gradelib.planar.graphical_force_closure", "gradelib.planar.feasible_cor_regions",
        "gradelib.metrics.ferrari_canny")

LINPROG_HINT = ("scipy's linprog has default bounds (0, None), which make k = 0 feasible for every F: "
                "pass bounds=(1, None) so that k >= 1")
"""The hint for the commonest LP bug (lessons 02-03): ``linprog(c, A_eq=F, b_eq=0)`` without ``bounds``."""

TRANSLATES = {
    "normals": np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
    "points": np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.5, -1.0]]),
}
"""Four fingers with rank 3 whose wrenches balance with a zero weight on fingers 3 and 4: nothing
pushes down, so the body translates freely in +y; only the strict LP (k >= 1) says no."""


def _form_cases() -> list:
    T = TRIANGLE
    return [
        Case("form/triangle-all", "triangle, five fingers", (T["normals"], T["points"]),
             "build F from the columns wrench(n_i, p_i) and solve min 1'k s.t. F k = 0, k >= 1",
             kind="bool", expected=True),
        Case("form/three", "three planar contacts", (T["normals"][:3], T["points"][:3]),
             "three wrenches can never positively span R^3: planar form closure needs at least 4 contacts (if your "
             "LP found k here, check its bounds: " + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("form/rank", "collinear opposed fingers", (np.array([[1.0, 0], [-1, 0], [1, 0], [-1, 0]]), np.array([[0.0, 0], [1, 0], [2, 0], [3, 0]])),
             "missing rank test: these columns satisfy F k = 0 with k >= 1 but cannot resist a torque; check rank(F) == rows",
             kind="bool", expected=False),
        Case("form/cube7", "cube, seven contacts", (CUBE7["normals"], CUBE7["points"]),
             "spatial case: 6-D wrenches (n, p x n); the same LP and rank test",
             kind="bool", expected=True),
        Case("form/translates", "rank 3, free to slide up", (TRANSLATES["normals"], TRANSLATES["points"]),
             "nothing pushes down here (fingers 3 and 4 both push up), so the body slides freely in +y; yet rank F = 3 "
             "and F k = 0 has solutions with k_3 = k_4 = 0. Closure is strict: every k_i >= 1 (not k >= 0 with sum k = 1)",
             kind="bool", expected=False),
    ]


# ---------------------------------------------------------------- catalogued mistakes (numpy and scipy only)
def _columns(normals, points, torques=True):
    N = np.asarray(normals, dtype=float)
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    P = np.asarray(points, dtype=float)
    if not torques:
        return N.T
    tau = (P[:, 0] * N[:, 1] - P[:, 1] * N[:, 0])[:, None] if N.shape[1] == 2 else np.cross(P, N)
    return np.hstack([N, tau]).T


def _full_rank(F):
    return np.linalg.matrix_rank(F) == F.shape[0]


def _feasible(F, bounds=(1, None), normalised=False):
    j = F.shape[1]
    A, b = F, np.zeros(F.shape[0])
    if normalised:  # sum k = 1
        A, b = np.vstack([F, np.ones((1, j))]), np.r_[b, 1.0]
    res = linprog(np.ones(j), A_eq=A, b_eq=b, bounds=bounds, method="highs")
    return res.status == 0


def _form_non_strict(normals, points):
    F = _columns(normals, points)
    return bool(_full_rank(F) and _feasible(F, (0, None), normalised=True))


def _form_default_bounds(normals, points):
    F = _columns(normals, points)
    return bool(_full_rank(F) and _feasible(F, (0, None)))


def _form_no_rank(normals, points):
    return bool(_feasible(_columns(normals, points)))


def _form_planar_only(normals, points):
    if np.shape(normals)[1] != 2:
        raise ValueError("planar only: 3 rows (fx, fy, tau)")
    F = _columns(normals, points)
    return bool(_full_rank(F) and _feasible(F))


def _form_no_torques(normals, points):
    F = _columns(normals, points, torques=False)
    return bool(_full_rank(F) and _feasible(F))


def _form_rank_of_columns(normals, points):
    F = _columns(normals, points)
    return bool(np.linalg.matrix_rank(F) == F.shape[1] and _feasible(F))


NON_STRICT = Mistake("non-strict LP", "your LP is not strict: k >= 0 with sum k = 1 accepts grasps whose balance needs a zero "
                     "force at some finger (here the body slides up freely). Form closure needs every k_i > 0, i.e. k >= 1 "
                     "after scaling: solve min 1'k s.t. F k = 0, k >= 1", _form_non_strict)
DEFAULT_BOUNDS = Mistake("k >= 0", "your LP allows k = 0, which solves F k = 0 for every F, so you test only the rank: "
                         + LINPROG_HINT + " (in cvxpy: the constraint k >= 1, not k >= 0)", _form_default_bounds)
NO_RANK = Mistake("no rank test", "the rank test is missing: columns can balance (F k = 0, k >= 1) without spanning the "
                  "wrench space (opposed fingers on one line resist no torque); return False unless rank(F) equals the "
                  "number of rows", _form_no_rank)
PLANAR_ONLY = Mistake("planar only", "your function handles planar grasps only: a spatial contact has the 6-D wrench "
                      "(n, p x n) (np.cross), and the same rank test and LP decide", _form_planar_only)
NO_TORQUES = Mistake("no torques", "your columns are the normals alone: each column is the contact's whole wrench "
                     "(n, p x n), torque included, or no rotation is ever resisted", _form_no_torques)
RANK_OF_COLUMNS = Mistake("rank vs columns", "your rank test compares rank(F) with the number of columns (contacts): "
                          "full rank means rank(F) equals the number of rows, 3 planar or 6 spatial", _form_rank_of_columns)
FORM_MISTAKES = (NON_STRICT, DEFAULT_BOUNDS, NO_RANK, PLANAR_ONLY, NO_TORQUES, RANK_OF_COLUMNS)


@_recorded
@diagnoses(*FORM_MISTAKES)
def check_form_closure(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> bool, first-order form closure (lesson 02).

    ``fn`` gets the homework's argument types (lists of arrays), or stacked arrays if it fails
    on those (:func:`gradelib.checks.framework.calling`); any LP solver may decide.
    """
    return run_check("check_form_closure", calling(fn, ("vectors", "vectors")), _form_cases())
