"""Exercise checks: run a learner's function on reference cases and report with hints.

Used by the exercise cells of lessons 01-03: ``checks.check_wrench(wrench)`` and so on. Each
check runs visible cases (their expected values may be shown on failure) and hidden cases (their
expected values are stored only as salted hashes or random projections in
:mod:`gradelib._sealed`, never as plain numbers, and are never printed). A failed case prints a
hint that points at the likely mistake. A function that still raises ``NotImplementedError`` is
reported as "not attempted" and the notebook keeps running.

The returned :class:`CheckResult` shows the table as its representation, so the last line of a
notebook cell displays it; ``result.score`` and ``result.total`` hold the marks.

Regenerate the sealed values after changing a hidden case: ``python -m gradelib.checks
--regenerate`` (a test fails when they are stale).

What sealing does and does not do: it keeps hidden answers out of every printed table and out of
plain sight in the source. It is not secrecy: three projections of a 1- to 3-number answer can be
solved for it, a verdict hash has two possible inputs, and the reference implementations are in
gradelib itself. The checks are for learning; graded work should be run by the instructor
(``gradelib.grade``) on submitted notebooks.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import closure, socp
from .geometry import contact_frame, wrench

__all__ = [
    "Case",
    "CheckResult",
    "run_check",
    "check_wrench",
    "check_cone_edges",
    "check_form_closure",
    "check_force_closure",
    "check_two_contact",
    "check_min_friction_square",
    "check_grasp_map",
    "check_canonical_form",
    "check_grasp_optimization",
    "check_precompute",
    "check_acceleration_law",
    "check_loss",
    "check_model",
    "check_impedance_law",
    "check_contact_metrics",
    "check_interaction_matrix",
    "check_ibvs_step",
    "check_ferrari_canny",
    "check_grasp_frame",
    "check_antipodal",
    "check_roc_auc",
    "quiz",
    "TRIANGLE",
    "CUBE7",
]

NOT_ATTEMPTED = "not attempted"

# ----------------------------------------------------------------------------- fixed grasps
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


# ----------------------------------------------------------------------------- framework
@dataclass(frozen=True)
class Case:
    """One reference case of a check.

    ``kind`` says how results are compared and sealed: "array", "edges" (rows in any order),
    "bool", "bools" (one verdict per grasp) or "scalar". Visible cases carry ``expected`` or a
    property ``judge``; hidden cases carry a ``reference`` used only to regenerate the seal.
    """

    id: str
    label: str
    args: tuple
    hint: str
    kind: str = "array"
    expected: Any = None
    judge: Callable[[Any], bool] | None = None
    hidden: bool = False
    reference: Callable[[], Any] | None = None


@dataclass
class CheckResult:
    """Outcome of a check: per-case rows, score and total; its repr is the report table."""

    title: str
    rows: list = field(default_factory=list)  # (label, status, message)

    @property
    def score(self) -> int:
        return sum(status == "passed" for _, status, _ in self.rows)

    @property
    def total(self) -> int:
        return len(self.rows)

    @property
    def attempted(self) -> bool:
        return not any(status == NOT_ATTEMPTED for _, status, _ in self.rows)

    def __repr__(self) -> str:
        width = max([len(label) for label, _, _ in self.rows] + [4])
        lines = [f"{self.title}: score {self.score}/{self.total}"]
        for label, status, message in self.rows:
            line = f"  {label:<{width}}  {status:<13}"
            if message:
                line += f"  {message}"
            lines.append(line.rstrip())
        if not self.attempted:
            lines.append("  (replace the `raise NotImplementedError` line with your code, then run this cell again)")
        return "\n".join(lines)


def _recorded(check):
    """Append the score of every call to the JSON-lines file named by ``GRADELIB_SCORES``.

    The grader (:mod:`gradelib.grade`) sets it for each submission; unset, nothing is written.
    """

    @functools.wraps(check)
    def wrapper(fn):
        result = check(fn)
        target = os.environ.get("GRADELIB_SCORES")
        if target:
            with open(target, "a") as fh:
                fh.write(json.dumps({"check": check.__name__, "score": result.score, "total": result.total}) + "\n")
        return result

    return wrapper


def _canonical(kind: str, value) -> Any:
    if kind == "bool":
        arr = np.asarray(value)
        if arr.size != 1:
            raise TypeError(f"expected a single True/False, got an array of shape {arr.shape}")
        return bool(arr.item())
    if kind == "bools":
        return tuple(bool(v) for v in np.asarray(value, dtype=bool).ravel())
    if kind == "scalar":
        return np.array([float(np.asarray(value, dtype=float).item())])
    arr = np.asarray(value, dtype=float)
    if kind == "edges":
        arr = np.atleast_2d(arr)
        order = np.lexsort(np.round(arr, 9).T[::-1])
        return arr[order]
    return arr


def _seed(case_id: str) -> int:
    return int(hashlib.sha256(case_id.encode()).hexdigest()[:8], 16)


def seal(case: Case, value) -> dict:
    """Sealed form of an expected value: a salted hash (verdicts) or projections (numbers)."""
    canon = _canonical(case.kind, value)
    if case.kind in ("bool", "bools"):
        return {"hash": hashlib.sha256(f"gradelib|{case.id}|{canon}".encode()).hexdigest()[:24]}
    x = np.asarray(canon, float)
    R = np.random.default_rng(_seed(case.id)).normal(size=(3, x.size))
    return {"shape": list(x.shape), "proj": [round(float(v), 10) for v in R @ x.ravel()]}


def _matches_seal(case: Case, value, sealed: dict) -> bool:
    if case.kind in ("bool", "bools"):
        return seal(case, value)["hash"] == sealed["hash"]
    got = seal(case, value)
    if got["shape"] != sealed["shape"]:
        return False
    tol = 1e-6 * (1.0 + np.abs(sealed["proj"]).max())
    return bool(np.allclose(got["proj"], sealed["proj"], atol=tol))


def _matches(case: Case, value) -> bool:
    if case.judge is not None:
        return bool(case.judge(value))
    if case.hidden:
        from ._sealed import SEALED

        return _matches_seal(case, value, SEALED[case.id])
    got, want = _canonical(case.kind, value), _canonical(case.kind, case.expected)
    if case.kind in ("bool", "bools"):
        return got == want
    return got.shape == want.shape and bool(np.allclose(got, want, atol=1e-8, rtol=1e-6))


def _short(value) -> str:
    text = np.array2string(np.asarray(value), precision=4, suppress_small=True, separator=", ")
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


def _is_stub(exc: BaseException) -> bool:
    """True when ``exc`` is, or was raised from, a ``NotImplementedError`` (frameworks may wrap it)."""
    seen = 0
    while exc is not None and seen < 10:
        if isinstance(exc, NotImplementedError):
            return True
        exc, seen = exc.__cause__ or exc.__context__, seen + 1
    return False


def run_check(title: str, fn: Callable, cases: list) -> CheckResult:
    """Run ``fn(*case.args)`` on every case and collect a :class:`CheckResult`."""
    result = CheckResult(title)
    hidden_count = itertools.count(1)
    for case in cases:
        label = f"hidden case {next(hidden_count)}" if case.hidden else case.label
        try:
            value = fn(*[np.copy(a) if isinstance(a, np.ndarray) else a for a in case.args])
        except Exception as exc:  # the learner's code may raise anything; report it, keep going
            if _is_stub(exc):
                result.rows.append((label, NOT_ATTEMPTED, ""))
                continue
            result.rows.append((label, "error", f"{type(exc).__name__}: {exc}. Hint: {case.hint}"))
            continue
        try:
            ok = _matches(case, value)
        except Exception as exc:
            if _is_stub(exc):  # a stub reached while judging (a layer's build or call, a returned function)
                result.rows.append((label, NOT_ATTEMPTED, ""))
                continue
            ok, message = False, f"could not read the result ({type(exc).__name__}: {exc}). Hint: {case.hint}"
        else:
            message = "" if ok else case.hint
            if not ok and not case.hidden and case.judge is None:
                message = f"expected {_short(case.expected)}, got {_short(value)}. Hint: {case.hint}"
        result.rows.append((label, "passed" if ok else "FAILED", message))
    return result


def _run_split(title: str, cases: list, visible_fn: Callable, hidden_fn: Callable) -> CheckResult:
    """Visible cases judged on ``visible_fn``'s result, hidden ones on ``hidden_fn``'s (one table)."""
    result = run_check(title, visible_fn, [c for c in cases if not c.hidden])
    result.rows += run_check("", hidden_fn, [c for c in cases if c.hidden]).rows
    return result


# ----------------------------------------------------------------------------- lesson 01
def _wrench_cases() -> list:
    rng = np.random.default_rng(101)
    f2, p2 = rng.normal(size=2).round(3), rng.normal(size=2).round(3)
    f3, p3 = rng.normal(size=3).round(3), rng.normal(size=3).round(3)
    return [
        Case("wrench/torque-sign", "planar torque sign", (np.array([0.0, -1.0]), np.array([1.0, 0.0])),
             "tau = p x f = p_x f_y - p_y f_x; check the order of the cross product (p x f, not f x p)",
             expected=[0.0, -1.0, -1.0]),
        Case("wrench/spatial-layout", "spatial layout", (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])),
             "a spatial wrench is (f, p x f): force first, then torque, 6 entries",
             expected=[0.0, 0.0, 1.0, 0.0, -1.0, 0.0]),
        Case("wrench/lists", "lists as input", ([1.0, 2.0], [3.0, 4.0]),
             "convert inputs with np.asarray; a planar wrench has 3 entries (fx, fy, tau)",
             expected=[1.0, 2.0, 2.0]),
        Case("wrench/planar-random", "", (f2, p2), "planar case: (fx, fy, p_x f_y - p_y f_x)", hidden=True,
             reference=lambda: closure.wrench(f2, p2)),
        Case("wrench/spatial-random", "", (f3, p3), "spatial case: concatenate f and np.cross(p, f)", hidden=True,
             reference=lambda: closure.wrench(f3, p3)),
    ]


@_recorded
def check_wrench(fn) -> CheckResult:
    """Check ``fn(f, p)`` -> wrench (lesson 01, exercise 1)."""
    return run_check("check_wrench", fn, _wrench_cases())


def _pyramid_judge(f, mu, m):
    f = np.asarray(f, float)

    def judge(edges):
        E = np.asarray(edges, float)
        if E.shape != (m, 3):
            return False
        n = f / np.linalg.norm(f)
        normal = E @ n
        tangential = E - normal[:, None] * n
        if not (np.allclose(normal, np.linalg.norm(f)) and np.allclose(np.linalg.norm(tangential, axis=1), mu * np.linalg.norm(f))):
            return False
        x = contact_frame(n)[:, 0]
        angles = np.sort(np.arctan2(tangential @ np.cross(n, x), tangential @ x))
        gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))
        return bool(np.allclose(gaps, 2 * np.pi / m, atol=1e-6))

    return judge


def _cone_cases() -> list:
    rng = np.random.default_rng(102)
    f2, mu2 = rng.normal(size=2).round(3), 0.7
    return [
        Case("cone/frictionless", "mu = 0", (np.array([0.0, 0.0, 1.0]), 0.0),
             "with mu = 0 the cone is the ray of f alone: return f as a single edge, shape (1, d)",
             kind="edges", expected=[[0.0, 0.0, 1.0]]),
        Case("cone/planar", "planar edges", (np.array([0.0, 2.0]), 0.5),
             "planar edges are f +- mu*|f|*t with t the unit tangent: scale the tangent by |f|",
             kind="edges", expected=[[1.0, 2.0], [-1.0, 2.0]]),
        Case("cone/on-cone", "spatial edges on the cone", (np.array([0.0, 0.0, 2.0]), 0.5),
             "cone edges not on the cone: each edge needs normal part f and tangential part of length mu*|f|",
             judge=_pyramid_judge([0.0, 0.0, 2.0], 0.5, 4)),
        Case("cone/tilted", "tilted force, 4 edges", (np.array([1.0, 1.0, 1.0]), 0.3),
             "use 4 evenly spaced tangent directions (cos a x + sin a y, a = 2 pi j / 4) perpendicular to f",
             judge=_pyramid_judge([1.0, 1.0, 1.0], 0.3, 4)),
        Case("cone/planar-random", "", (f2, mu2), "planar edges f +- mu*|f|*t, t perpendicular to f",
             kind="edges", hidden=True, reference=lambda: closure.cone_edges(f2, mu2)),
    ]


@_recorded
def check_cone_edges(fn) -> CheckResult:
    """Check ``fn(f, mu)`` -> (k, d) cone edges, 4 pyramid edges in 3-D (lesson 01, exercise 2)."""
    return run_check("check_cone_edges", fn, _cone_cases())


# ----------------------------------------------------------------------------- lesson 02
def _form_cases() -> list:
    T = TRIANGLE
    cases = [
        Case("form/triangle-all", "triangle, five fingers", (T["normals"], T["points"]),
             "build F from the columns wrench(n_i, p_i) and solve min 1'k s.t. F k = 0, k >= 1",
             kind="bool", expected=True),
        Case("form/three", "three planar contacts", (T["normals"][:3], T["points"][:3]),
             "three wrenches can never positively span R^3: planar form closure needs at least 4",
             kind="bool", expected=False),
        Case("form/rank", "collinear opposed fingers", (np.array([[1.0, 0], [-1, 0], [1, 0], [-1, 0]]), np.array([[0.0, 0], [1, 0], [2, 0], [3, 0]])),
             "missing rank test: these columns satisfy F k = 0 with k >= 1 but cannot resist a torque; check rank(F) == rows",
             kind="bool", expected=False),
        Case("form/cube7", "cube, seven contacts", (CUBE7["normals"], CUBE7["points"]),
             "spatial case: 6-D wrenches (n, p x n); the same LP and rank test",
             kind="bool", expected=True),
    ]
    for drop in range(5):
        keep = [i for i in range(5) if i != drop]
        cases.append(Case(f"form/triangle-drop{drop + 1}", "", (T["normals"][keep], T["points"][keep]),
                          "triangle with one finger removed: compare with the graphical method of the lesson",
                          kind="bool", hidden=True,
                          reference=lambda keep=keep: closure.is_in_form_closure(T["normals"][keep], T["points"][keep])))
    cases.append(Case("form/cube6", "", (CUBE7["normals"][:6], CUBE7["points"][:6]),
                      "six wrenches never positively span R^6: spatial form closure needs at least 7",
                      kind="bool", hidden=True, reference=lambda: False))
    return cases


@_recorded
def check_form_closure(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> bool, first-order form closure (lesson 02)."""
    return run_check("check_form_closure", fn, _form_cases())


# ----------------------------------------------------------------------------- lesson 03
def _force_cases() -> list:
    rng = np.random.default_rng(103)
    fs, ps, ms = rng.normal(size=(3, 2)).round(3), rng.normal(size=(3, 2)).round(3), rng.uniform(0.1, 1.0, 3).round(3)
    sq_f, sq_p = square_grasp(0.5, 0.25)
    angles = 2 * np.pi * np.arange(3) / 3
    ring = np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    antipodal = (np.array([[1.0, 0], [-1, 0]]), np.array([[-1.0, 0], [1, 0]]))
    return [
        Case("force/antipodal", "antipodal pair, mu = 0.5", (*antipodal, 0.5),
             "use the cone edges of every contact as the columns of F, then the form-closure LP",
             kind="bool", expected=True),
        Case("force/frictionless", "antipodal pair, mu = 0", (*antipodal, 0.0),
             "a frictionless contact contributes only its normal; two normals cannot resist a sideways force",
             kind="bool", expected=False),
        Case("force/square-06", "square, mu = 0.6", (sq_f, sq_p, np.array([0.6, 0.0, 0.0])),
             "only f1 has friction here: frictionless contacts keep one column each",
             kind="bool", expected=True),
        Case("force/square-boundary", "square, mu at threshold", (sq_f, sq_p, np.array([0.5, 0.0, 0.0])),
             "closure is strict: with k >= 1 (not k >= 0) the boundary case is infeasible",
             kind="bool", expected=False),
        Case("force/3d-two-hard", "", (np.array([[1.0, 0, 0], [-1, 0, 0]]), np.array([[-1.0, 0, 0], [1, 0, 0]]), 1.0),
             "two hard point contacts are never force closure in 3-D (no torque about their line)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure([[1, 0, 0], [-1, 0, 0]], [[-1, 0, 0], [1, 0, 0]], 1.0)),
        Case("force/3d-ring", "", (-ring, ring, 0.3),
             "spatial case: 4-edge pyramids, 6-D wrenches (f, p x f)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure(-ring, ring, 0.3)),
        Case("force/planar-random", "", (fs, ps, ms), "planar case with friction on every contact",
             kind="bool", hidden=True, reference=lambda: closure.is_in_force_closure(fs, ps, ms)),
    ]


@_recorded
def check_force_closure(fn) -> CheckResult:
    """Check ``fn(forces, points, friction_coeffs)`` -> bool (lesson 03)."""
    return run_check("check_force_closure", fn, _force_cases())


def _two_contact_cases() -> list:
    rng = np.random.default_rng(104)
    P = rng.normal(size=(20, 2, 2)).round(3)
    N = (-P + 0.6 * rng.normal(size=(20, 2, 2))).round(3)
    MU = rng.uniform(0.1, 1.0, (20, 2)).round(3)
    line = np.array([[-1.0, 0.0], [1.0, 0.0]])
    tilt = np.array([[np.cos(0.48), np.sin(0.48)], [-1.0, 0.0]])  # between atan(0.5) and 0.5 rad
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
        Case("two/outside", "line outside one cone", (line, tilt, 0.5),
             "compare the angle between normal and line with atan(mu), not with mu itself",
             kind="bools", expected=False),
        Case("two/frictionless", "mu = 0", (line, np.array([[1.0, 0], [-1, 0]]), 0.0),
             "strict inequality: with mu = 0 the cone is a ray and two frictionless fingers are never force closure",
             kind="bools", expected=False),
        Case("two/batch", "stack of three grasps", (batch_p, batch_n, 0.5),
             "accept stacks of grasps, shape (..., 2, d), and return one verdict per grasp",
             kind="bools", expected=[True, False, True]),
        Case("two/soft-3d", "", (soft_p, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]), 0.3),
             "the same test in 3-D (soft fingers): nothing in it is planar-only",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(soft_p, [[0, 0, 1.0], [0, 0, -1.0]], 0.3)),
        Case("two/random", "", (P, N, MU), "compare with the LP is_in_force_closure on random planar pairs",
             kind="bools", hidden=True, reference=lambda: closure.two_contact_force_closure(P, N, MU)),
    ]


@_recorded
def check_two_contact(fn) -> CheckResult:
    """Check ``fn(points, normals, friction_coeffs)`` -> verdicts of the two-finger test (lesson 03)."""
    return run_check("check_two_contact", fn, _two_contact_cases())


def _min_friction_cases() -> list:
    return [
        Case("mu/example", "h = 1, c = 1/2", (1.0, 0.5),
             "f2 and f3 meet at (c, h); f1's cone must contain the line from f1 to that point",
             kind="scalar", expected=0.5),
        Case("mu/homework", "", (0.5, 0.25), "evaluate your formula at the homework's values",
             kind="scalar", hidden=True, reference=lambda: 0.25 / 0.5),
        Case("mu/ratio", "", (0.8, 0.2), "check which length goes on top of your ratio",
             kind="scalar", hidden=True, reference=lambda: 0.2 / 0.8),
        Case("mu/large", "", (0.25, 0.5), "when c > h the grasp needs mu > 1",
             kind="scalar", hidden=True, reference=lambda: 0.5 / 0.25),
    ]


@_recorded
def check_min_friction_square(fn) -> CheckResult:
    """Check ``fn(h, c)`` -> the minimum friction coefficient of the square grasp (lesson 03)."""
    return run_check("check_min_friction_square", fn, _min_friction_cases())


# ----------------------------------------------------------------------------- lesson 04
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


# ----------------------------------------------------------------------------- lesson 05
def _law_cases() -> list:
    from . import physics

    th20 = np.deg2rad(20.0)
    mus = np.array([[0.0], [0.2], [0.35]], dtype="float32")
    ths = np.full((3, 1), th20, dtype="float32")

    def law_value(expected, mu, th, g=9.81):
        def judge(layer_cls):
            out = physics.evaluate_layer(layer_cls(g_init=g), mu, th)
            return bool(np.allclose(np.ravel(out), expected, atol=1e-4))

        return judge

    def g_trainable(layer_cls):
        layer = layer_cls(g_init=9.81)
        physics.evaluate_layer(layer, mus, ths)
        return "g" in physics.trainable_weight_names(layer)

    def g_learned_scale(layer_cls):
        out = physics.evaluate_layer(layer_cls(g_init=2.0), [[0.1]], [[th20]])
        return bool(np.allclose(np.ravel(out), 2.0 * (np.sin(th20) - 0.1 * np.cos(th20)), atol=1e-5))

    return [
        Case("law/20deg", "theta = 20 deg, mu = 0.2", (), "a = g (sin theta - mu cos theta) with theta in radians: 1.5115 m/s^2",
             judge=law_value([1.5115405], [[0.2]], [[th20]])),
        Case("law/batch", "a batch of three", (), "the layer must work on (batch, 1) tensors: use keras.ops.sin / keras.ops.cos",
             judge=law_value(9.81 * np.maximum(0, np.sin(th20) - mus.ravel() * np.cos(th20)), mus, ths)),
        Case("law/g-weight", "g is a trainable weight", (), "create g in build() with self.add_weight(name='g', trainable=True)",
             judge=g_trainable),
        Case("law/g-init", "g starts at g_init", (), "initialise g from the g_init argument (the real labels are in pixels/frame^2)",
             judge=g_learned_scale),
    ]


def check_acceleration_law(layer_class) -> CheckResult:
    """Check a Keras layer class ``layer_class(g_init=...)`` computing the ramp law (lesson 05).

    The layer takes ``[mu, theta]`` and returns ``g (sin theta - mu cos theta)``; every case has
    ``mu < tan theta``, so the homework's law and the static-friction clip both pass.
    """
    cases = _law_cases()
    return run_check("check_acceleration_law", lambda: layer_class, cases)


def _loss_cases() -> list:
    from . import physics

    rng = np.random.default_rng(107)
    y, y_hat = rng.normal(size=32).round(3), rng.normal(size=32).round(3)

    def value(yy, yh, expected):
        return lambda fn: bool(np.isclose(physics.evaluate_loss(fn, yy, yh), expected, rtol=1e-4))

    return [
        Case("loss/simple", "errors (0, 0, 2)", (), "the L2 norm: sqrt(sum (y - y_hat)^2), here 2",
             judge=value([1.0, 2.0, 3.0], [1.0, 2.0, 5.0], 2.0)),
        Case("loss/not-mean", "errors (3, 4)", (), "mean instead of norm? the handout sums over the batch, then takes the square root: 5",
             judge=value([3.0, 4.0], [0.0, 0.0], 5.0)),
        Case("loss/not-half", "a batch of 32", (), "tf.nn.l2_loss is sum(t^2) / 2, not the norm: take sqrt of the plain sum",
             judge=value(y, y_hat, float(np.sqrt(np.sum((y - y_hat) ** 2))))),
        Case("loss/columns", "(batch, 1) shapes", (), "flatten or reduce over all entries: Keras passes (batch, 1) tensors",
             judge=value(np.array([[1.0], [2.0]]), np.array([[0.0], [0.0]]), float(np.sqrt(5.0)))),
    ]


def check_loss(fn) -> CheckResult:
    """Check ``fn(y, y_hat)`` -> the batch L2 error norm (lesson 05)."""
    return run_check("check_loss", lambda: fn, _loss_cases())


def _model_cases() -> list:
    def has_layers(model):
        names = {layer.name for layer in model.layers}
        return {"p_class", "mu", "a"} <= names and {"img", "th"} <= set(model.input_names if hasattr(model, "input_names") else names)

    def softmax_classes(model):  # any layer named p_class whose 32 outputs are probabilities
        from . import physics

        rng = np.random.default_rng(1)
        x = {"img": rng.integers(0, 255, (3, 64, 64, 3)).astype("uint8"), "th": np.deg2rad([[10.0], [20.0], [20.0]]).astype("float32")}
        keras, _ = physics._keras()
        probe = keras.Model(model.inputs, model.get_layer("p_class").output)
        p = np.asarray(probe.predict(x, verbose=0))
        return p.shape == (3, 32) and bool(np.all(p >= 0)) and bool(np.allclose(p.sum(axis=1), 1.0, atol=1e-5))

    def mu_is_weighted_sum(model):
        layer = model.get_layer("mu")
        cfg = layer.get_config()
        return cfg.get("units") == 1 and not cfg.get("use_bias", True) and layer.get_weights()[0].shape == (32, 1)

    def output_shape(model):
        from . import physics

        rng = np.random.default_rng(0)
        x = {"img": rng.integers(0, 255, (2, 64, 64, 3)).astype("uint8"), "th": np.deg2rad([[10.0], [20.0]]).astype("float32")}
        keras, _ = physics._keras()
        out = model.predict(x, verbose=0)
        return np.shape(out) == (2, 1)

    return [
        Case("model/layers", "layers img, th, p_class, mu, a", (), "name the layers exactly: inputs 'img' and 'th'; 'p_class', 'mu', 'a'",
             judge=has_layers),
        Case("model/p_class", "p_class is a softmax over 32", (), "p_class: Dense(32, activation='softmax'), the material probabilities",
             judge=softmax_classes),
        Case("model/mu", "mu = sum_i p_i mu_i", (), "mu: Dense(1, use_bias=False) on p_class, so its 32 weights are the mu_i",
             judge=mu_is_weighted_sum),
        Case("model/output", "one acceleration per image", (), "the output is the law layer 'a' applied to [mu, th]: shape (batch, 1)",
             judge=output_shape),
    ]


def check_model(build_fn) -> CheckResult:
    """Check ``build_fn()`` -> the physics net's structure (lesson 05)."""
    built = {}

    def model():
        if "m" not in built:
            built["m"] = build_fn()
        return built["m"]

    return run_check("check_model", model, _model_cases())


# ----------------------------------------------------------------------------- lesson 09
def _impedance_cases() -> list:
    from . import control

    def law_value(args, expected):
        return lambda fn: bool(np.isclose(float(fn(*args)), expected, rtol=1e-9, atol=1e-9))

    def steady(fn):
        ctrl = lambda t, x, v, f, x_d, dt: fn(x, v, f, x_d, 1.0, 60.0, 500.0, 3.0)  # noqa: E731
        run = control.simulate_1d(ctrl, control.Wall(0.0, 5000.0), 0.01, T=1.0, m=3.0)
        return bool(abs(run["f"][-1] - 500 * 5000 / 5500 * 0.01) < 1e-3)

    ref = lambda x, v, f, x_d, M, B, K, m: m * ((-f - B * v - K * (x - x_d)) / M) + f  # noqa: E731
    return [
        Case("imp/free", "free space, behind x_d", (), "the stiffness pulls x toward x_d: -K_d (x - x_d), not -K_d (x_d - x)",
             judge=law_value((0.0, 0.0, 0.0, 0.01, 1.0, 20.0, 500.0, 1.0), ref(0.0, 0.0, 0.0, 0.01, 1.0, 20.0, 500.0, 1.0))),
        Case("imp/damping", "moving, free space", (), "the damper opposes the measured velocity: -B_d xdot",
             judge=law_value((0.0, 0.3, 0.0, 0.0, 1.0, 20.0, 500.0, 1.0), ref(0.0, 0.3, 0.0, 0.0, 1.0, 20.0, 500.0, 1.0))),
        Case("imp/contact", "in contact", (), "F_ext = -f_meas: the sensor reports the force on the wall; cancel F_ext with -F_ext",
             judge=law_value((0.002, 0.0, 10.0, 0.01, 1.0, 20.0, 500.0, 3.0), ref(0.002, 0.0, 10.0, 0.01, 1.0, 20.0, 500.0, 3.0))),
        Case("imp/mass", "a heavier robot", (), "u = m a_ref - F_ext: scale the reference acceleration by the robot's mass m",
             judge=law_value((0.0, 0.1, 0.0, 0.01, 1.0, 20.0, 500.0, 4.0), ref(0.0, 0.1, 0.0, 0.01, 1.0, 20.0, 500.0, 4.0))),
        Case("imp/steady", "steady force in simulation", (), "in contact the steady force must be K_d k_e / (K_d + k_e) (x_d - x_e)",
             judge=steady),
    ]


def check_impedance_law(fn) -> CheckResult:
    """Check ``fn(x, v, f_meas, x_d, M_d, B_d, K_d, m)`` -> control force (lesson 09)."""
    return run_check("check_impedance_law", lambda: fn, _impedance_cases())


def _contact_metric_cases() -> list:
    def metric(index, args, expected, rtol=1e-9):
        return lambda fn: bool(np.isclose(float(fn(*args)[index]), expected, rtol=rtol))

    a = (1.0, 60.0, 500.0, 5000.0, 0.01, 0.0)
    b = (2.0, 40.0, 300.0, 500.0, 0.004, 0.001)
    return [
        Case("cm/zeta", "damping ratio", (), "zeta = B_d / (2 sqrt(M_d (K_d + k_e))): the wall's stiffness adds to K_d",
             judge=metric(0, a, 60.0 / (2 * np.sqrt(5500.0)))),
        Case("cm/wn", "natural frequency", (), "w_n = sqrt((K_d + k_e) / M_d)", judge=metric(1, a, np.sqrt(5500.0))),
        Case("cm/force", "steady contact force", (), "springs in series: f = K_d k_e / (K_d + k_e) (x_d - x_e)",
             judge=metric(2, a, 500 * 5000 / 5500 * 0.01)),
        Case("cm/offset", "", b, "use x_d - x_e, not x_d alone", kind="scalar", hidden=True,
             reference=lambda: 300 * 500 / 800 * 0.003),
    ]


def check_contact_metrics(fn) -> CheckResult:
    """Check ``fn(M_d, B_d, K_d, k_e, x_d, x_e)`` -> ``(zeta, w_n, f_ss)`` (lesson 09)."""
    return _run_split("check_contact_metrics", _contact_metric_cases(), lambda: fn, lambda *args: fn(*args)[2])


# ----------------------------------------------------------------------------- lesson 10
def _interaction_cases() -> list:
    from . import servo

    def matrix(args, expected):
        return lambda fn: bool(np.allclose(np.asarray(fn(*args), float), expected, atol=1e-9))

    rng = np.random.default_rng(110)
    x, y, Z = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0.5, 3.0)
    return [
        Case("L/centre", "feature at the image centre", (), "translation rows: -1/Z on v_x (v_y), x/Z and y/Z on v_z",
             judge=matrix((0.0, 0.0, 2.0), servo.interaction_matrix(0.0, 0.0, 2.0))),
        Case("L/published", "the published case (normalised)", (),
             "rotation columns carry no 1/Z: x y, -(1 + x^2), y and 1 + y^2, -x y, -x (the textbook divides them by Z)",
             judge=matrix((-0.375, -0.25, 2.0), servo.interaction_matrix(-0.375, -0.25, 2.0))),
        Case("L/shape", "shape (2, 6)", (), "return a 2 x 6 array: rows (xdot, ydot), columns (v_x, v_y, v_z, w_x, w_y, w_z)",
             judge=lambda fn: np.shape(fn(0.1, 0.2, 1.0)) == (2, 6)),
        Case("L/random", "", (x, y, Z), "check your matrix against finite differences of the projection", hidden=True,
             reference=lambda: servo.interaction_matrix(x, y, Z)),
    ]


def check_interaction_matrix(fn) -> CheckResult:
    """Check ``fn(x, y, Z)`` -> the (2, 6) interaction matrix in normalised coordinates (lesson 10)."""
    return _run_split("check_interaction_matrix", _interaction_cases(), lambda: fn, fn)


def _ibvs_cases() -> list:
    from . import servo

    P_W = np.array([[0.1, 0.1, 0], [-0.1, 0.05, 0], [0.0, -0.12, 0], [0.1, -0.1, 0]])
    X_star = servo.pose((np.pi, 0, 0), (0, 0, 1.0))
    X0 = X_star @ servo.pose((0.05, -0.05, 0.3), (0.03, 0.02, -0.05))

    def camera(X):
        Xi = np.linalg.inv(X)
        return P_W @ Xi[:3, :3].T + Xi[:3, 3]

    P0, Ps = camera(X0), camera(X_star)
    s, s_star = servo.project(P0), servo.project(Ps)

    def decreases(fn):
        twist = np.asarray(fn(s, s_star, P0[:, 2], 1.0), float)
        L = np.vstack([servo.interaction_matrix(x, y, z) for (x, y), z in zip(s, P0[:, 2])])
        return twist.shape == (6,) and float((s - s_star).ravel() @ (L @ twist)) < 0

    def gain(fn):
        a = np.asarray(fn(s, s_star, P0[:, 2], 1.0), float)
        b = np.asarray(fn(s, s_star, P0[:, 2], 2.0), float)
        return bool(np.allclose(b, 2 * a))

    def converges(fn):
        X = X0.copy()
        for _ in range(400):
            P = camera(X)
            X = X @ servo.twist_exp(np.asarray(fn(servo.project(P), s_star, P[:, 2], 1.0), float), 0.02)
        return float(np.abs(servo.project(camera(X)) - s_star).max()) < 1e-4

    return [
        Case("ibvs/sign", "the error shrinks", (), "e = s - s*, v = -gain L^+ e (the textbook's e = s* - s with this sign drives the error up)",
             judge=decreases),
        Case("ibvs/gain", "proportional to the gain", (), "the twist is linear in the gain lambda", judge=gain),
        Case("ibvs/converges", "four points converge", (), "stack one 2 x 6 matrix per point and use the pseudo-inverse np.linalg.pinv",
             judge=converges),
    ]


def check_ibvs_step(fn) -> CheckResult:
    """Check ``fn(s, s_star, Z, gain)`` -> camera twist (6,) of IBVS (lesson 10)."""
    return run_check("check_ibvs_step", lambda: fn, _ibvs_cases())


# ----------------------------------------------------------------------------- lesson 06
def _ferrari_cases() -> list:
    from . import metrics

    rng = np.random.default_rng(106)
    P = rng.normal(size=(3, 3)).round(3)
    N = (-P + 0.3 * rng.normal(size=(3, 3))).round(3)

    def value(args, expected):
        return lambda fn: bool(np.isclose(float(fn(*args)), expected, rtol=1e-6, atol=1e-9))

    pair = (np.array([[1.0, 0], [-1.0, 0]]), np.array([[-0.05, 0], [0.05, 0]]))
    return [
        Case("fc/closed-form", "planar antipodal pair", (), "epsilon is the distance from the origin to the nearest facet of the hull of the edge wrenches",
             judge=value((*pair, 1.0, 0.05), 1 / np.sqrt(3.0))),
        Case("fc/torque-scale", "torque scale 0.1 m", (), "divide every torque by torque_scale before taking the hull",
             judge=value((*pair, 1.0, 0.1), 1 / np.sqrt(1 + 1 + 4.0))),
        Case("fc/outside", "not force closure", (), "outside force closure the origin is not inside the hull: epsilon is 0, not negative",
             judge=value((*pair, 0.0, 0.05), 0.0)),
        Case("fc/spatial", "", (N, P, 0.8, 1.0), "spatial case: 8 pyramid edges of unit normal force per contact, 6-D hull",
             kind="scalar", hidden=True, reference=lambda: metrics.ferrari_canny(N, P, 0.8, "L1", 8, 1.0)),
    ]


def check_ferrari_canny(fn) -> CheckResult:
    """Check ``fn(forces, points, mu, torque_scale)`` -> L1 Ferrari-Canny epsilon, 8 edges in 3-D (lesson 06)."""
    return _run_split("check_ferrari_canny", _ferrari_cases(), lambda: fn, fn)


# ----------------------------------------------------------------------------- lesson 07
def _grasp_frame_cases() -> list:
    from . import planning

    rng = np.random.default_rng(107)
    c1, c2, com = rng.normal(size=(3, 3)).round(3)

    def frame(args, part, hint_value):
        def judge(fn):
            X = np.asarray(fn(*args), float)
            ref = planning.grasp_frame(*args)
            if X.shape != (4, 4):
                return False
            if part == "origin":
                return bool(np.allclose(X[:3, 3], ref[:3, 3]))
            if part == "y":
                return bool(np.allclose(X[:3, 1], ref[:3, 1]))
            if part == "z":
                return bool(np.allclose(X[:3, 2], ref[:3, 2]))
            return bool(np.allclose(X, ref) and np.isclose(np.linalg.det(X[:3, :3]), 1.0))

        return judge

    simple = (np.array([0.0, -0.02, 0.05]), np.array([0.0, 0.02, 0.05]), np.zeros(3))
    return [
        Case("frame/origin", "origin at the midpoint", (), "the frame's origin is the midpoint of the two contacts", judge=frame(simple, "origin", None)),
        Case("frame/y", "y along the contact line", (), "y = (c2 - c1) / |c2 - c1|, from the first contact to the second", judge=frame(simple, "y", None)),
        Case("frame/z", "z toward the centre of mass", (), "z points from the midpoint toward the centre of mass, with its y component removed",
             judge=frame((c1, c2, com), "z", None)),
        Case("frame/full", "a right-handed rotation", (), "x = y cross z (not z cross y): the rotation must have determinant +1",
             judge=frame((c1, c2, com), "full", None)),
    ]


@_recorded
def check_grasp_frame(fn) -> CheckResult:
    """Check ``fn(c1, c2, com)`` -> the 4x4 parallel-jaw grasp frame (lesson 07)."""
    return run_check("check_grasp_frame", lambda: fn, _grasp_frame_cases())


# ----------------------------------------------------------------------------- lesson 08
def _antipodal_cases() -> list:
    def verdict(args, expected):
        return lambda fn: bool(fn(*args)) == expected

    a = np.deg2rad(20.0)
    side = ([-0.02, 0, 0], [0.02, 0, 0])
    return [
        Case("anti/box", "opposite box faces", (), "use inward normals: -n_out . u > cos(atan mu) at the first contact",
             judge=verdict((*side, [-1, 0, 0], [1, 0, 0], 0.3), True)),
        Case("anti/outward", "normals pointing at each other", (), "outward normals that point toward each other mean the line leaves the object: not antipodal",
             judge=verdict((*side, [1, 0, 0], [-1, 0, 0], 0.3), False)),
        Case("anti/cone", "20 degrees off, mu = 0.3", (), "the cone half-angle is atan(mu) = 16.7 deg here, not a fixed 60 deg",
             judge=verdict((*side, [-np.cos(a), np.sin(a), 0], [1, 0, 0], 0.3), False)),
        Case("anti/inside", "20 degrees off, mu = 0.5", (), "atan(0.5) = 26.6 deg: 20 deg is inside the cone",
             judge=verdict((*side, [-np.cos(a), np.sin(a), 0], [1, 0, 0], 0.5), True)),
    ]


@_recorded
def check_antipodal(fn) -> CheckResult:
    """Check ``fn(p1, p2, n1_out, n2_out, mu)`` -> bool, the antipodal test with outward normals (lesson 08)."""
    return run_check("check_antipodal", lambda: fn, _antipodal_cases())


# ----------------------------------------------------------------------------- lesson 11
def _roc_auc_cases() -> list:
    from . import metrics

    rng = np.random.default_rng(111)
    scores = rng.integers(0, 6, 40).astype(float)  # many ties, as with repeated trials of one grasp
    labels = rng.random(40) < 0.2 + 0.12 * scores
    return [
        Case("auc/perfect", "positives score higher", ([1.0, 2.0, 3.0, 4.0], [False, False, True, True]),
             "AUC = the fraction of (positive, negative) pairs in which the positive scores higher", kind="scalar", expected=1.0),
        Case("auc/inverted", "positives score lower", ([4.0, 3.0, 2.0, 1.0], [False, False, True, True]),
             "a metric that ranks failures first has AUC 0, not 1: do not take max(AUC, 1 - AUC), the direction is the point",
             kind="scalar", expected=0.0),
        Case("auc/ties", "a tie between a success and a failure", ([1.0, 1.0, 0.0], [True, False, False]),
             "a tie between a positive and a negative counts 1/2 (a constant metric has AUC 0.5)", kind="scalar", expected=0.75),
        Case("auc/hidden", "", (scores, labels), "many ties here: count each tied pair as 1/2",
             kind="scalar", hidden=True, reference=lambda: metrics.roc_auc(scores, labels)),
    ]


@_recorded
def check_roc_auc(fn) -> CheckResult:
    """Check ``fn(scores, labels)`` -> ROC AUC, higher score = predicted success (lesson 11)."""
    return run_check("check_roc_auc", fn, _roc_auc_cases())


# ----------------------------------------------------------------------------- knowledge checks
QUIZZES = {
    "01.1": ("What is tau_z of the force f = (0, -1) applied at p = (1, 0)?",
             {"a": "+1", "b": "-1", "c": "0"},
             "tau = p x f = p_x f_y - p_y f_x = 1 * (-1) - 0 * 0 = -1: a downward push right of the origin turns the object clockwise."),
    "01.2": ("An inscribed 4-edge pyramid with mu = 1 guarantees how much friction in every tangential direction?",
             {"a": "1", "b": "cos(pi/4), about 0.71", "c": "1 / cos(pi/4), about 1.41"},
             "The pyramid's cross-section is the square inscribed in the unit disc; midway between two edges its side is at distance cos(pi/4): a 29% loss."),
    "02.1": ("A grasp is in force closure. Is it in form closure?",
             {"a": "always", "b": "not necessarily", "c": "never"},
             "Form closure implies force closure, not the converse: two fingers with friction can be force closure, while planar form closure needs at least 4 contacts."),
    "02.2": ("Why does the form-closure LP ask for k >= 1 rather than k > 0?",
             {"a": "LP solvers need closed constraints, and scaling k makes k >= 1 equivalent to k > 0",
              "b": "k >= 1 is a stricter notion of closure than k > 0",
              "c": "it replaces the rank test"},
             "If F k = 0 with k > 0 then F (t k) = 0 for every t > 0, so some multiple has k >= 1; the rank test is still needed."),
    "03.1": ("Can two hard point contacts with large friction hold a 3-D object in force closure?",
             {"a": "yes, if they are antipodal", "b": "never", "c": "only if mu > 1"},
             "Every contact force meets the line through the two contacts, so no torque about that line can be resisted. Soft fingers (torsional friction) fix this."),
    "03.2": ("The square of figure 2 needs mu > c / h. What is the verdict at mu = c / h exactly?",
             {"a": "force closure", "b": "not force closure", "c": "it depends on the solver"},
             "At the threshold the only balancing combination has a zero coefficient on one cone edge: a boundary case, not closure (closure is strict)."),
    "04.1": ("Why introduce the epigraph variable s with ||f_i|| <= s?",
             {"a": "to turn the max-norm objective into a linear objective with second-order cone constraints",
              "b": "to make the problem a linear program",
              "c": "to enforce the friction cones"},
             "min max_i ||f_i|| equals min s subject to ||f_i|| <= s: a linear objective and M more second-order cones."),
    "04.2": ("The precomputed unit-wrench combination f(w) = sum (w_j)+ f_j^+ + (w_j)- f_j^- is...",
             {"a": "optimal", "b": "admissible (balances w inside the cones) but generally suboptimal", "c": "generally infeasible"},
             "A non-negative combination of admissible solutions is admissible (linear equilibrium, convex cones), but the largest force of a sum is usually above the optimum."),
    "05.1": ("A clip at 10 degrees has acceleration label 0. What do we learn about that object's mu?",
             {"a": "mu = 0", "b": "mu >= tan(10 deg), only a lower bound", "c": "mu = tan(10 deg) exactly"},
             "Static friction holds the object whenever mu >= tan(theta): a zero label bounds mu from below and says nothing more."),
    "05.2": ("Why does the physics net extrapolate to an unseen incline angle better than the baseline?",
             {"a": "it has more parameters", "b": "the law a = g (sin theta - mu cos theta) is built in, so only mu must be recognised",
              "c": "it was trained on that angle"},
             "The baseline must learn how a depends on theta from two angles and extrapolates a guess; the physics net knows the dependence."),
    "09.1": ("Why use impedance control rather than pure position control for contact tasks?",
             {"a": "it is faster",
              "b": "it sets how force responds to position error, so contact forces stay bounded when the environment is not where the model says",
              "c": "it needs no force sensor ever"},
             "A stiff position loop turns a 1 mm error against a stiff wall into a huge force; impedance control chooses the stiffness K_d."),
    "09.2": ("Impedance control with K_d = 500 N/m presses 10 mm into a wall of stiffness 5000 N/m. The steady force is about",
             {"a": "5 N", "b": "4.5 N", "c": "50 N"},
             "Springs in series: 500 * 5000 / 5500 * 0.01 = 4.55 N."),
    "10.1": ("What does the image Jacobian (interaction matrix) relate?",
             {"a": "joint velocities to end-effector velocities", "b": "the camera twist to the velocity of image features",
              "c": "pixel coordinates to normalised coordinates"},
             "sdot = L (v, omega): feature velocities from the camera's linear and angular velocity (and the point depth)."),
    "10.2": ("Asked to rotate 180 degrees about its optical axis, IBVS with the current interaction matrix...",
             {"a": "rotates in place", "b": "retreats along the optical axis instead of rotating", "c": "rotates the wrong way and stops"},
             "The features move on straight lines through the image centre, which a pure backward translation produces: the camera runs away (Chaumette 1998)."),
    "06.1": ("A grasp has a large minimum singular value of its grasp map. Is it in force closure?",
             {"a": "yes, always", "b": "not necessarily: the grasp map ignores that contacts can only push and friction is bounded",
              "c": "never"},
             "sigma_min measures how well contact forces map to wrenches if any force were allowed; closure needs the cones."),
    "06.2": ("Why can Ferrari-Canny epsilon change when the object is described in millimetres instead of metres?",
             {"a": "it cannot", "b": "torques scale with length, so without a torque scale the force-torque balance changes",
              "c": "qhull is not scale invariant"},
             "Forces and torques have different units; dividing torques by a length (torque_scale) makes epsilon unit-consistent."),
    "07.1": ("Why flip mesh normals before computing closure or metrics?",
             {"a": "meshes store inward normals", "b": "mesh normals point outward; the course's contact normals point into the object",
              "c": "it does not matter"},
             "Forces act on the object along the inward normal; a mesh's face normals point out of the solid."),
    "08.1": ("PCA gives a point cloud's normals up to sign. How does this lesson fix the sign?",
             {"a": "it doesn't need to", "b": "it flips each normal to point away from an interior point (the centroid)",
              "c": "it takes the sign from the friction coefficient"},
             "An eigenvector has no preferred sign; orienting away from an interior point (or toward the sensor) makes normals outward."),
    "11.1": ("Each grasp was tried several times. Why does the AUC's bootstrap resample grasps, not trials?",
             {"a": "it is faster", "b": "a grasp's repeats share its metric value and much of its outcome, so they are not independent samples",
              "c": "resampling trials would bias the AUC itself"},
             "Treating correlated repeats as independent shrinks the interval: the honest unit of evidence is the grasp."),
    "11.2": ("A top-down grasp on a cylinder fails the two-contact force-closure test at the sampled points, yet lifts with flat pads. Why?",
             {"a": "the simulator ignores friction", "b": "a flat pad touches where the surface is parallel to the pad, and on a cylinder those tangent points are antipodal",
              "c": "pads add suction"},
             "The metric scores the sampled points; a pad makes its own contacts, wherever the sampled points were."),
}
"""Knowledge checks: question, options and explanation (the answers are stored hashed below)."""


def _quiz_hash(qid: str, answer: str) -> str:
    return hashlib.sha256(f"gradelib|quiz|{qid}|{answer}".encode()).hexdigest()[:24]


def quiz(qid: str, answer_fn) -> CheckResult:
    """Knowledge check ``qid``: ``answer_fn()`` returns an option letter; prints the explanation.

    Examples
    --------
    >>> quiz("01.1", lambda: "b").score
    1
    """
    question, options, explanation = QUIZZES[qid]
    result = CheckResult(f"quiz {qid}: {question}")
    try:
        answer = str(answer_fn()).strip().lower()
    except NotImplementedError:
        result.rows.append(("answer", NOT_ATTEMPTED, "options: " + "; ".join(f"{k}) {v}" for k, v in options.items())))
        return result
    if answer not in options:
        result.rows.append(("answer", "FAILED", f"answer with one of {sorted(options)}"))
    elif _quiz_hash(qid, answer) == QUIZ_ANSWERS[qid]:
        result.rows.append(("answer", "passed", f"right: {explanation}"))
    else:
        result.rows.append(("answer", "FAILED", f"not quite ({answer}) {options[answer]}. {explanation}"))
    target = os.environ.get("GRADELIB_SCORES")
    if target:
        with open(target, "a") as fh:
            fh.write(json.dumps({"check": f"quiz {qid}", "score": result.score, "total": 1}) + "\n")
    return result


QUIZ_ANSWERS = {
    '01.1': '6c2672d7d4f01beca7da8357',
    '01.2': '4913b3bd482c1c11d88f8731',
    '02.1': 'df63a7843574bc5bd25b0906',
    '02.2': '6c080e43cfbf9bb893b7bcf8',
    '03.1': '588a477f2fd7deb1c854ee78',
    '03.2': '959ab073b1009c10d2538464',
    '04.1': '6615a6005a60fb0b752552da',
    '04.2': '659e45a6c59045fdf2a46aeb',
    '05.1': '777b6cc2c2f4a5f483aa7db4',
    '05.2': 'ced99794658ee3f212b7a483',
    '09.1': '59ce601fcbe778b8fafbb777',
    '09.2': '935f84b9e3848ef297f4151a',
    '10.1': '0053bb3b9aae0fc8a5345314',
    '10.2': '2987c49b0cac6912d23fb0af',
    '06.1': '16179b129aeaa244953c62fe',
    '06.2': '98d39850d4edce5cd324daba',
    '07.1': '89c2345c5f26c3490be3056a',
    '08.1': '7b747521d2ebfe232c8b8d8b',
    '11.1': '64f867ef1e04a0a8a093fa7f',
    '11.2': '6b1c643e3812c5ab0c7263e3',
}
"""Salted hashes of the right option of each quiz (tests check that exactly one option matches)."""



# ----------------------------------------------------------------------------- sealing
ALL_CASES = {
    "check_wrench": _wrench_cases,
    "check_cone_edges": _cone_cases,
    "check_form_closure": _form_cases,
    "check_force_closure": _force_cases,
    "check_two_contact": _two_contact_cases,
    "check_min_friction_square": _min_friction_cases,
    "check_grasp_map": _grasp_map_cases,
    "check_canonical_form": _canonical_cases,
    "check_grasp_optimization": _optimization_cases,
    "check_precompute": _precompute_cases,
    "check_acceleration_law": _law_cases,
    "check_loss": _loss_cases,
    "check_model": _model_cases,
    "check_impedance_law": _impedance_cases,
    "check_contact_metrics": _contact_metric_cases,
    "check_interaction_matrix": _interaction_cases,
    "check_ibvs_step": _ibvs_cases,
    "check_ferrari_canny": _ferrari_cases,
    "check_grasp_frame": _grasp_frame_cases,
    "check_antipodal": _antipodal_cases,
    "check_roc_auc": _roc_auc_cases,
}


def sealed_source() -> str:
    """Source of :mod:`gradelib._sealed`, recomputed from the reference implementations."""
    lines = ['"""Sealed expected values of hidden check cases. Generated by', "", "    python -m gradelib.checks --regenerate", "", 'Do not edit by hand."""', "", "SEALED = {"]
    for make in ALL_CASES.values():
        for case in make():
            if case.hidden:
                lines.append(f"    {case.id!r}: {seal(case, case.reference())!r},")
    lines.append("}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--regenerate"]:
        path = Path(__file__).with_name("_sealed.py")
        path.write_text(sealed_source())
        print(f"wrote {path}")
    else:
        print("usage: python -m gradelib.checks --regenerate")
