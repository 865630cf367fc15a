"""Exercise checks of lesson 03: visible cases, hints, catalogued mistakes, forbidden references and the
check functions (hidden cases: ``instructor/hidden/lesson03.py``)."""

from __future__ import annotations


import numpy as np
from scipy.optimize import linprog

from ..geometry import contact_frame
from .grasps import CUBE7, square_grasp
from .framework import Case, CheckResult, Mistake, _recorded, calling, diagnoses, forbids, run_check
from .lesson02 import LINPROG_HINT

_DECIDERS = ("gradelib.closure.is_in_force_closure", "gradelib.closure.is_in_force_closure_batch",
             "gradelib.closure.is_in_form_closure", "gradelib.closure.form_closure_program",
             "gradelib.closure.form_closure_program_batch", "gradelib.closure._phase_one_simplex",
             "gradelib.closure._positive_span_lp", "gradelib.closure.two_contact_force_closure",
             "gradelib.closure._two_contact_verdicts", "gradelib.closure._force_closure_batch",
             "gradelib.closure._decide_compiled", "gradelib.closure._decide_reference", "gradelib.closure._wrench_matrices",
             "gradelib.closure._wrench_columns_compiled", "gradelib.planar.graphical_force_closure",
             "gradelib.planar.graphical_form_closure", "gradelib.planar.feasible_cor_regions",
             "gradelib.metrics.ferrari_canny", "gradelib.metrics.robust_force_closure", "gradelib.metrics.two_contact_soft")
forbids("check_force_closure", *_DECIDERS, "gradelib.closure.grasp_wrench_matrix", "gradelib.closure.grasp_wrench_matrix_batch",
        "gradelib.metrics.edge_wrenches")
forbids("check_two_contact", *_DECIDERS)
forbids("check_min_friction_square", "gradelib.closure.minimum_friction")

STRICT_HINT = "closure is strict: with k >= 1 (not k >= 0) the boundary case is infeasible"


# ---------------------------------------------------------------- exercise 1: force closure
def _force_cases() -> list:
    sq_f, sq_p = square_grasp(0.5, 0.25)
    order = [1, 2, 0]  # f2, f3, f1: the frictional finger last
    never_f, never_p = square_grasp(0.5, -0.1)
    angles = 2 * np.pi * np.arange(3) / 3
    ring = np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    antipodal = (np.array([[1.0, 0], [-1, 0]]), np.array([[-1.0, 0], [1, 0]]))
    return [
        Case("force/antipodal", "antipodal pair, mu = 0.5", (*antipodal, 0.5),
             "use the cone edges of every contact as the columns of F, then the form-closure LP",
             kind="bool", expected=True),
        Case("force/frictionless", "antipodal pair, mu = 0", (*antipodal, 0.0),
             "a frictionless contact contributes only its normal; two normals cannot resist a sideways force "
             "(and if your LP finds k anyway: " + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("force/square-long", "square, mu = 0.6, forces of length 3", (3 * sq_f, sq_p, np.array([0.6, 0.0, 0.0])),
             "the contact forces may have any positive length: the cone's edges are f +- mu*|f|*t (or use unit normals); "
             "only f1 has friction here, frictionless contacts keep one column each",
             kind="bool", expected=True),
        Case("force/square-boundary", "square, mu at threshold", (sq_f, sq_p, np.array([0.5, 0.0, 0.0])),
             STRICT_HINT + " (" + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("force/square-below", "square, mu just below", (sq_f, sq_p, np.array([0.48, 0.0, 0.0])),
             "mu = 0.48 is below the threshold c/h = 0.5: the cone's half-angle is atan(mu), its edges f +- mu*|f|*t",
             kind="bool", expected=False),
        Case("force/square-reordered", "square, friction on the last contact", (sq_f[order], sq_p[order], np.array([0.0, 0.0, 0.6])),
             "the same square with f1 listed last: friction_coeffs[i] belongs to contact i",
             kind="bool", expected=True),
        Case("force/square-never", "square, f2 left of the centre", (never_f, never_p, np.array([0.6, 0.0, 0.0])),
             "with c < 0 no friction at f1 gives closure, though rank F = 3: the LP must be infeasible (" + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("force/3d-ring", "three fingers in 3-D, mu = 0.5", (-ring, ring, 0.5),
             "spatial case: 4-edge pyramids (f + mu*|f|*(cos a x + sin a y), a = 0, 90, 180, 270 degrees), 6-D wrenches (f, p x f)",
             kind="bool", expected=True),
        Case("force/3d-cube", "cube, seven frictionless fingers", (CUBE7["normals"], CUBE7["points"], 0.0),
             "spatial case without friction: one column (n, p x n) per contact, lesson 02's form closure",
             kind="bool", expected=True),
    ]


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _edges(f, mu, kind="right"):
    """Cone edges of a numpy answer: ``kind`` names a catalogued slip ("right" for none)."""
    f = np.asarray(f, dtype=float)
    if mu == 0:
        return [f]
    size = np.linalg.norm(f)
    scale = {"right": mu * size, "unscaled": mu, "angle": np.tan(mu) * size}.get(kind, mu * size)
    T = contact_frame(f / size)
    if f.size == 2:
        return [f + scale * T[:, 0], f - scale * T[:, 0]]
    angles = [0.0, np.pi] if kind == "two" else np.arange(4) * np.pi / 2
    return [f + scale * (np.cos(a) * T[:, 0] + np.sin(a) * T[:, 1]) for a in angles]


def _wrench(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    return np.r_[f, p[0] * f[1] - p[1] * f[0]] if f.size == 2 else np.r_[f, np.cross(p, f)]


def _lp(F, rank=True, bounds=(1, None), normalised=False):
    F = np.asarray(F, dtype=float)
    if rank and np.linalg.matrix_rank(F) < F.shape[0]:
        return False
    j = F.shape[1]
    A, b = F, np.zeros(F.shape[0])
    if normalised:
        A, b = np.vstack([F, np.ones((1, j))]), np.r_[b, 1.0]
    return bool(linprog(np.ones(j), A_eq=A, b_eq=b, bounds=bounds, method="highs").status == 0)


def _force(forces, points, mus, kind="right", skip_frictionless=False, **lp):
    mus = np.broadcast_to(np.asarray(mus, dtype=float), (len(forces),))
    columns = [_wrench(e, p) for f, p, mu in zip(forces, points, mus) if not (skip_frictionless and mu == 0)
               for e in _edges(f, mu, kind)]
    return _lp(np.array(columns).T, **lp) if columns else False


def _force_ignores_friction(forces, points, mus):
    return _force(forces, points, 0.0)


def _force_default_bounds(forces, points, mus):
    return _force(forces, points, mus, bounds=(0, None))


def _force_non_strict(forces, points, mus):
    return _force(forces, points, mus, bounds=(0, None), normalised=True)


def _force_no_rank(forces, points, mus):
    return _force(forces, points, mus, rank=False)


def _force_frictionless_dropped(forces, points, mus):
    return _force(forces, points, mus, skip_frictionless=True)


def _force_first_coefficient(forces, points, mus):
    return _force(forces, points, np.broadcast_to(np.asarray(mus, dtype=float), (len(forces),))[0])


def _force_mu_as_angle(forces, points, mus):
    return _force(forces, points, mus, kind="angle")


def _force_unscaled(forces, points, mus):
    return _force(forces, points, mus, kind="unscaled")


def _force_planar_only(forces, points, mus):
    if np.shape(forces)[1] != 2:
        raise ValueError("planar only: 3 rows (fx, fy, tau)")
    return _force(forces, points, mus)


def _force_two_edges_3d(forces, points, mus):
    return _force(forces, points, mus, kind="two")


IGNORES_FRICTION = Mistake("ignores friction", "your test ignores friction (the normals alone, form closure): a contact with "
                           "mu > 0 contributes the wrenches of its cone edges, f +- mu*|f|*t", _force_ignores_friction)
FORCE_DEFAULT_BOUNDS = Mistake("k >= 0", "your LP allows k = 0, which solves F k = 0 for every F, so you test only the rank: "
                               + LINPROG_HINT + " (in cvxpy: k >= 1, not k >= 0)", _force_default_bounds)
FORCE_NON_STRICT = Mistake("non-strict LP", "your LP is not strict: k >= 0 with sum k = 1 accepts the boundary, where the balance "
                           "needs a zero weight on an edge (mu exactly c/h). " + STRICT_HINT, _force_non_strict)
FORCE_NO_RANK = Mistake("no rank test", "the rank test is missing: two frictionless opposed fingers balance (F k = 0, k >= 1) "
                        "but resist no sideways force; return False unless rank(F) equals the number of rows", _force_no_rank)
FRICTIONLESS_DROPPED = Mistake("frictionless dropped", "you left out the frictionless contacts: a contact with mu = 0 still "
                               "pushes along its normal and contributes that one column", _force_frictionless_dropped)
FIRST_COEFFICIENT = Mistake("one coefficient", "you used one friction coefficient for every contact: friction_coeffs[i] is "
                            "contact i's own (here only one contact has friction)", _force_first_coefficient)
FORCE_MU_AS_ANGLE = Mistake("mu as angle", "your cones have the half-angle mu: the half-angle is atan(mu), the edges "
                            "f +- mu*|f|*t (their tangential part is mu times the normal part)", _force_mu_as_angle)
FORCE_UNSCALED = Mistake("unscaled tangent", "your edges are f +- mu*t with a unit tangent t, so a force longer than 1 gets a "
                         "narrower cone: scale the tangent by |f| (or normalise f first)", _force_unscaled)
FORCE_PLANAR_ONLY = Mistake("planar only", "your function handles planar grasps only: in 3-D each contact gives the 6-D wrenches "
                            "(e, p x e) of its 4 pyramid edges", _force_planar_only)
FORCE_TWO_EDGES_3D = Mistake("two edges in 3-D", "your spatial cones have 2 edges: the homework's pyramid has 4 "
                             "(f +- mu|f|x, f +- mu|f|y, x and y the tangent axes)", _force_two_edges_3d)
FORCE_MISTAKES = (IGNORES_FRICTION, FORCE_DEFAULT_BOUNDS, FORCE_NON_STRICT, FORCE_NO_RANK, FRICTIONLESS_DROPPED,
                  FIRST_COEFFICIENT, FORCE_MU_AS_ANGLE, FORCE_UNSCALED, FORCE_PLANAR_ONLY, FORCE_TWO_EDGES_3D)


@_recorded
@diagnoses(*FORCE_MISTAKES)
def check_force_closure(fn) -> CheckResult:
    """Check ``fn(forces, points, friction_coeffs)`` -> bool (lesson 03).

    ``fn`` gets the homework's argument types (lists of arrays, one friction coefficient per
    contact), or the lesson's (arrays, a number for all) if it fails on those.
    """
    return run_check("check_force_closure", calling(fn, ("vectors", "vectors", "coeffs")), _force_cases())


# ---------------------------------------------------------------- exercise 2: the two-finger test
def _tilted(angle):
    return np.array([np.cos(angle), np.sin(angle)])


def _two_contact_cases() -> list:
    line = np.array([[-1.0, 0.0], [1.0, 0.0]])
    short = 0.1 * line
    tilt = np.array([_tilted(0.48), [-1.0, 0.0]])  # between atan(0.5) and 0.5 rad
    tilt_second = np.array([[1.0, 0.0], -_tilted(-0.48)])
    batch_p = np.stack([line, line, line])
    batch_n = np.stack([[[1.0, 0], [-1, 0]], tilt, [[-1.0, 0], [1, 0]]])
    soft_p = np.array([[0.0, 0.0, -1.0], [0.0, 0.1, 1.0]])
    return [
        Case("two/squeeze", "squeezing pair", (line, np.array([[1.0, 0], [-1, 0]]), 0.2),
             "squeezing: the unit vector from contact 0 to 1 must lie inside cone 0, its opposite inside cone 1",
             kind="bools", expected=True),
        Case("two/expand", "expanding pair", (line, np.array([[-1.0, 0], [1, 0]]), 0.2),
             "expanding grasp (fingers push apart, as inside a ring): test the opposite directions too",
             kind="bools", expected=True),
        Case("two/outside", "line outside cone 0", (line, tilt, 0.5),
             "compare the angle between normal and line with atan(mu), not with mu itself",
             kind="bools", expected=False),
        Case("two/outside-second", "line outside cone 1", (line, tilt_second, 0.5),
             "both contacts must hold: the line inside cone 0 and inside cone 1",
             kind="bools", expected=False),
        Case("two/same-way", "both pushing the same way", (line, np.array([[1.0, 0], [1, 0]]), 0.5),
             "squeezing means n0 along u and n1 along -u (opposite normals); two fingers pushing the same way hold nothing",
             kind="bools", expected=False),
        Case("two/frictionless", "mu = 0", (line, np.array([[1.0, 0], [-1, 0]]), 0.0),
             "strict inequality: with mu = 0 the cone is a ray and two frictionless fingers are never force closure",
             kind="bools", expected=False),
        Case("two/inside-short", "short pair, normals of length 0.5, inside", (short, 0.5 * np.array([_tilted(0.3), -_tilted(-0.2)]), 0.5),
             "normalise both the line and the normals (n . u / (|n| |u|) > cos(atan(mu))); the cone angle is atan(mu), "
             "here 0.46 rad, never a fixed 0.2",
             kind="bools", expected=True),
        Case("two/own-friction", "each contact its own mu", (line, np.array([[1.0, 0.0], -_tilted(-0.3)]), np.array([0.5, 0.1])),
             "friction_coeffs[..., i] is contact i's own: contact 1 has mu = 0.1, half-angle 0.0997 rad < 0.3",
             kind="bools", expected=False),
        Case("two/batch", "stack of three grasps", (batch_p, batch_n, 0.5),
             "accept stacks of grasps, shape (..., 2, d), and return one verdict per grasp",
             kind="bools", expected=[True, False, True]),
        Case("two/soft-3d", "soft fingers in 3-D", (soft_p, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]), 0.3),
             "the same test in 3-D (soft fingers): nothing in it is planar-only",
             kind="bools", expected=True),
    ]


def _two(points, normals, mus, normalise_u=True, normalise_n=True, strict=True, expand=True, both=True, which_mu=None,
         limit=None, second_sign=-1.0):
    points, normals = np.asarray(points, dtype=float), np.asarray(normals, dtype=float)
    u = points[..., 1, :] - points[..., 0, :]
    if normalise_u:
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True) if normalise_n else normals
    mus = np.broadcast_to(np.asarray(mus, dtype=float), points.shape[:-1])
    if which_mu is not None:
        mus = np.broadcast_to(mus[..., which_mu, None], mus.shape)
    lim = 1.0 / np.sqrt(1.0 + mus**2) if limit is None else limit(mus)
    c0, c1 = np.sum(n[..., 0, :] * u, -1), np.sum(n[..., 1, :] * u, -1)
    inside = (lambda c, m: c > m) if strict else (lambda c, m: c >= m)
    ok1 = (lambda c: inside(second_sign * c, lim[..., 1])) if both else (lambda c: np.ones(np.shape(c), bool))
    squeeze = inside(c0, lim[..., 0]) & ok1(c1)
    out = squeeze
    if expand:
        out = out | (inside(-c0, lim[..., 0]) & ok1(-c1))
    return out


def _two_mu_as_angle(points, normals, mus):
    return _two(points, normals, mus, limit=lambda m: np.cos(m))


def _two_non_strict(points, normals, mus):
    return _two(points, normals, mus, strict=False)


def _two_not_vectorised(points, normals, mus):
    if np.ndim(points) > 2:
        raise ValueError("one grasp only")
    return _two(points, normals, mus)


def _two_squeeze_only(points, normals, mus):
    return _two(points, normals, mus, expand=False)


def _two_first_only(points, normals, mus):
    return _two(points, normals, mus, both=False)


def _two_unnormalised_line(points, normals, mus):
    return _two(points, normals, mus, normalise_u=False)


def _two_unnormalised_normals(points, normals, mus):
    return _two(points, normals, mus, normalise_n=False)


def _two_first_mu(points, normals, mus):
    return _two(points, normals, mus, which_mu=0)


def _two_planar_only(points, normals, mus):
    if np.shape(points)[-1] != 2:
        raise ValueError("planar only")
    return _two(points, normals, mus)


def _two_lab_report(points, normals, mus):
    """The lab report's formula: a stray factor 2 and the cone angle fixed at 0.2, squeezing only."""
    points, normals = np.asarray(points, dtype=float), np.asarray(normals, dtype=float)
    ab = points[..., 1, :] - points[..., 0, :]
    cos1 = np.sum(ab * normals[..., 0, :], -1) / (2 * np.linalg.norm(ab, axis=-1) * np.linalg.norm(normals[..., 0, :], axis=-1))
    cos2 = np.sum(-ab * normals[..., 1, :], -1) / (2 * np.linalg.norm(ab, axis=-1) * np.linalg.norm(normals[..., 1, :], axis=-1))
    return (cos1 >= np.cos(0.2)) & (cos2 >= np.cos(0.2))


def _two_fixed_angle(points, normals, mus):
    return _two(points, normals, mus, limit=lambda m: np.full(np.shape(m), np.cos(0.2)))


def _two_same_sign(points, normals, mus):
    return _two(points, normals, mus, second_sign=1.0)


TWO_MU_AS_ANGLE = Mistake("mu as angle", "you compared the angle between normal and line with mu: the cone's half-angle is "
                          "atan(mu) (test n . u > cos(atan(mu)) = 1/sqrt(1 + mu^2))", _two_mu_as_angle)
TWO_NON_STRICT = Mistake("non-strict", "your test is not strict (>= instead of >): with mu = 0 the cone is the normal's ray "
                         "and a line exactly on a cone's edge is not inside it", _two_non_strict)
TWO_NOT_VECTORISED = Mistake("one grasp only", "your function handles one grasp only: accept stacks of shape (..., 2, d) "
                             "(index with [..., 0, :], sum over axis=-1) and return one verdict per grasp", _two_not_vectorised)
TWO_SQUEEZE_ONLY = Mistake("squeeze only", "you test only squeezing: fingers may also push apart (expanding, the line "
                           "reversed at both contacts)", _two_squeeze_only)
TWO_FIRST_ONLY = Mistake("first contact only", "you test only contact 0: the line must lie inside both cones, "
                         "u inside cone 0 and -u inside cone 1 (or the reverse)", _two_first_only)
TWO_UNNORMALISED_LINE = Mistake("unnormalised line", "your line vector p1 - p0 is not normalised: n . u compares with "
                                "cos(atan(mu)) only for a unit u", _two_unnormalised_line)
TWO_UNNORMALISED_NORMALS = Mistake("unnormalised normals", "your normals are not normalised: n . u compares with cos(atan(mu)) "
                                   "only for unit normals", _two_unnormalised_normals)
TWO_FIRST_MU = Mistake("one coefficient", "you used contact 0's friction for both contacts: friction_coeffs[..., i] is "
                       "contact i's own", _two_first_mu)
TWO_PLANAR_ONLY = Mistake("planar only", "your function handles planar grasps only: the test (dot products with the unit "
                          "line) is the same in 3-D", _two_planar_only)
TWO_LAB_REPORT = Mistake("lab report's formula", "this is the lab report's formula: its stray factor 2 caps the cosine at 1/2, "
                         "so it rejects every grasp; the half-angle is atan(mu), not a fixed 0.2; and it tests only squeezing",
                         _two_lab_report)
TWO_FIXED_ANGLE = Mistake("fixed angle 0.2", "your cone half-angle is the lab report's fixed 0.2 rad: it is atan(mu), "
                          "different for every mu", _two_fixed_angle)
TWO_SAME_SIGN = Mistake("second normal's sign", "your squeeze test wants n1 along u: squeezing means n0 along u (0 -> 1) "
                        "and n1 along -u, the opposite direction", _two_same_sign)
TWO_MISTAKES = (TWO_MU_AS_ANGLE, TWO_NON_STRICT, TWO_NOT_VECTORISED, TWO_SQUEEZE_ONLY, TWO_FIRST_ONLY, TWO_UNNORMALISED_LINE,
                TWO_UNNORMALISED_NORMALS, TWO_FIRST_MU, TWO_PLANAR_ONLY, TWO_LAB_REPORT, TWO_FIXED_ANGLE, TWO_SAME_SIGN)


@_recorded
@diagnoses(*TWO_MISTAKES)
def check_two_contact(fn) -> CheckResult:
    """Check ``fn(points, normals, friction_coeffs)`` -> verdicts of the two-finger test (lesson 03)."""
    return run_check("check_two_contact", fn, _two_contact_cases())


# ---------------------------------------------------------------- exercise 3: the square's minimum friction
DECIMALS = 4
"""The check compares the minimum friction rounded to this many decimals: within 5e-5 (a bisection to 1e-5 is enough)."""


def _rounded(value):
    """``value`` rounded to :data:`DECIMALS` decimals (``inf`` and ``nan`` unchanged); other types as given."""
    try:
        v = float(np.asarray(value, dtype=float).item())
    except (TypeError, ValueError):
        return value
    return round(v, DECIMALS) if np.isfinite(v) else v


def _min_friction_cases() -> list:
    """``fn(h, c, a)``: f1 moved to (a, 0) on the bottom face."""
    offset = "f1 is at (a, 0) now: the line from f1 to (c, h), where f2 and f3 meet, has horizontal run c - a, not c"
    never = ("with c <= a the balance needs k_3 = mu (a_+ - a_-) <= 0 (f1's friction would have to push left, "
             "like f3): not closure for any mu, return np.inf (not abs(c - a) / h, 0 or nan)")
    return [
        Case("mu/homework", "the homework: a = 0", (0.5, 0.25, 0.0),
             "with a = 0 this is the derivation of section 2: f2 and f3 meet at (c, h); f1's cone must contain the line from f1 to that point",
             kind="scalar", expected=0.5),
        Case("mu/moved", "f1 moved right, a = 0.1", (0.5, 0.4, 0.1), offset + " (the sign of a matters)",
             kind="scalar", expected=0.6),
        Case("mu/never", "c < a: no friction suffices", (0.5, 0.1, 0.3), never, kind="scalar", expected=np.inf),
        Case("mu/boundary", "c = a: the line is vertical", (0.5, 0.3, 0.3),
             "with c = a, f1 must push straight up and k_3 = 0: not closure for any mu (strict), so np.inf, not 0",
             kind="scalar", expected=np.inf),
    ]


def _mf_ignores_a(h, c, a):
    return c / h if c > 0 else np.inf


def _mf_plus_a(h, c, a):
    return (c + a) / h if c > a else np.inf


def _mf_inverted(h, c, a):
    return h / (c - a) if c > a else np.inf


def _mf_abs(h, c, a):
    return abs(c - a) / h


def _mf_angle(h, c, a):
    return np.arctan((c - a) / h) if c > a else np.inf


def _mf_nan(h, c, a):
    return (c - a) / h if c > a else np.nan


def _mf_zero(h, c, a):
    return (c - a) / h if c > a else 0.0


def _mf_inclusive(h, c, a):
    return (c - a) / h if c >= a else np.inf


IGNORES_A = Mistake("ignores a", "your answer ignores a (the homework's c / h): with f1 at (a, 0) the line from f1 to (c, h) "
                    "has horizontal run c - a", _mf_ignores_a)
PLUS_A = Mistake("c + a", "your run has the wrong sign of a: f1 at (a, 0), the meeting point at (c, h), so the run is "
                 "c - a, not c + a", _mf_plus_a)
INVERTED = Mistake("h / (c - a)", "your ratio is upside down: mu is the tangent of the angle from f1's vertical normal, "
                   "run over rise, (c - a) / h", _mf_inverted)
ABS_NEVER = Mistake("abs", "abs(c - a) / h gives a finite friction when c < a, where no friction suffices: return np.inf "
                    "for c <= a", _mf_abs)
ANGLE = Mistake("angle", "you returned the angle atan((c - a) / h): mu is its tangent, (c - a) / h itself", _mf_angle)
NAN_NEVER = Mistake("nan", "you return nan when no friction suffices: return np.inf (the minimum of an empty set of mu)", _mf_nan)
ZERO_NEVER = Mistake("zero", "you return 0 when no friction suffices: 0 would mean closure without friction; return np.inf",
                     _mf_zero)
INCLUSIVE = Mistake("c >= a", "at c = a you return 0, but the line is then along f1's normal and k_3 = 0: not closure for any "
                    "mu (closure is strict), so np.inf; test c > a", _mf_inclusive)
MIN_FRICTION_MISTAKES = (IGNORES_A, PLUS_A, INVERTED, ABS_NEVER, ANGLE, NAN_NEVER, ZERO_NEVER, INCLUSIVE)


@_recorded
@diagnoses(*MIN_FRICTION_MISTAKES)
def check_min_friction_square(fn) -> CheckResult:
    """Check ``fn(h, c, a)`` -> the minimum friction of the square grasp with f1 at (a, 0) (lesson 03, exercise 3).

    Values are compared rounded to :data:`DECIMALS` decimals (within 5e-5 of the exact value), so a
    bisection to 1e-5 scores as the closed form does; ``np.inf`` when no friction suffices.
    """
    def rounded(h, c, a):
        return _rounded(fn(h, c, a))

    rounded.__wrapped__ = fn
    return run_check("check_min_friction_square", rounded, _min_friction_cases())
