"""The check framework: cases, results, sealing of hidden values, running a learner's function."""

from __future__ import annotations

import contextlib
import copy
import functools
import hashlib
import itertools
import json
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

NOT_ATTEMPTED = "not attempted"
"""Status of a case whose function still raises ``NotImplementedError``."""

@dataclass(frozen=True)
class Case:
    """One reference case of a check.

    ``kind`` says how results are compared and sealed: "array", "edges" (rows in any order),
    "rays" (rows in any order, each up to a positive scale: the cone they span), "grasp_map"
    (column blocks of one contact each, up to a rotation of the contact's tangent axes about its
    normal, see :func:`grasp_map_invariant`), "bool", "bools" (one verdict per grasp) or "scalar". Visible cases carry ``expected`` or a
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
    if kind == "grasp_map":
        return grasp_map_invariant(value)
    arr = np.asarray(value, dtype=float)
    if kind == "rays":
        arr = np.atleast_2d(arr)
        with np.errstate(invalid="ignore", divide="ignore"):  # a zero edge becomes nan: no match, no warning
            arr = arr / np.linalg.norm(arr, axis=1, keepdims=True)
        order = np.lexsort(np.round(arr, 9).T[::-1])
        return arr[order]
    if kind == "edges":
        arr = np.atleast_2d(arr)
        order = np.lexsort(np.round(arr, 9).T[::-1])
        return arr[order]
    return arr


def grasp_map_invariant(Phi) -> np.ndarray:
    """What a grasp map says independently of the tangent axes chosen at each contact.

    ``Phi`` (3 x 2M planar, 6 x 3M spatial) has one column block per contact, ``[T_i; [p_i]x T_i]``
    with ``T_i`` the contact frame (tangent axes first, the inward normal last). Any right-handed
    frame with the normal last is as good as :func:`gradelib.geometry.contact_frame`: rotating the
    tangent axes about the normal by ``R_i`` changes the block to ``Phi_i R_i``. Per block this
    returns ``det(T_i)``, the normal column and ``B_t B_t'`` (``B_t`` the tangent columns), which are
    unchanged by such a rotation and determine the block up to it; stacked, shape (M, 1 + r + r^2).
    """
    Phi = np.asarray(Phi, dtype=float)
    if Phi.ndim != 2 or Phi.shape[0] not in (3, 6):
        raise ValueError(f"a grasp map has 3 (planar) or 6 (spatial) rows, got shape {Phi.shape}")
    d = 2 if Phi.shape[0] == 3 else 3
    if Phi.shape[1] % d:
        raise ValueError(f"a grasp map has {d} columns per contact, got {Phi.shape[1]} columns")
    rows = []
    for i in range(Phi.shape[1] // d):
        block = Phi[:, i * d : (i + 1) * d]
        tangent = block[:, :-1]
        rows.append(np.concatenate([[np.linalg.det(block[:d])], block[:, -1], (tangent @ tangent.T).ravel()]))
    return np.array(rows)


def homework_args(args, spec) -> tuple:
    """Deep copies of ``args`` in the homework's argument types (its starter code's).

    ``spec`` names each argument's role: ``"vectors"`` (an (M, d) array becomes a list of M
    arrays, as the starter's ``normals``, ``points``, ``forces``), ``"coeffs"`` (a friction
    number or array becomes a list of M floats, one per contact: the starter indexes
    ``friction_coeffs[i]``, M from the first ``"vectors"`` argument) or anything else (kept,
    copied).
    """
    M = next((len(a) for a, role in zip(args, spec) if role == "vectors"), None)
    out = []
    for a, role in zip(args, spec):
        if role == "vectors" and np.ndim(a) == 2:
            out.append([np.array(row, dtype=float) for row in np.asarray(a, float)])
        elif role == "coeffs" and M is not None:
            out.append([float(v) for v in np.broadcast_to(np.asarray(a, float), (M,))])
        else:
            out.append(copy.deepcopy(a))
    return tuple(out)


@contextlib.contextmanager
def _any_cvxpy_solver():
    """While active, ``problem.solve(solver=X)`` with a solver X that is not installed uses cvxpy's default.

    The homework's starter names ``cp.ECOS`` (pinned in the course environment); a learner's
    answer may name another (MOSEK, GUROBI, ...). Only patches cvxpy when it is already imported.
    """
    import sys

    cp = sys.modules.get("cvxpy")
    if cp is None:
        yield
        return
    original = cp.Problem.solve
    installed = set(cp.installed_solvers())

    def solve(self, *args, **kwargs):
        if isinstance(kwargs.get("solver"), str) and kwargs["solver"] not in installed:
            kwargs["solver"] = None
        return original(self, *args, **kwargs)

    cp.Problem.solve = solve
    try:
        yield
    finally:
        cp.Problem.solve = original


def calling(fn: Callable, spec, passthrough=()) -> Callable:
    """``fn`` called the homework's way: on :func:`homework_args` (copies), else as the lesson does.

    A learner's function gets the homework's argument types first (lists of arrays, one friction
    coefficient per contact). If it raises on them, it is called again on copies of the lesson's
    types (stacked arrays, the case's own friction argument), so either style of answer is judged
    on what it returns; when both raise, the first error is reported. ``NotImplementedError`` (a
    stub) and the exception types in ``passthrough`` (an answer's typed verdict, e.g.
    :class:`gradelib.socp.InfeasibleGraspError`) are raised at once. Solver warnings raised while
    the learner's code runs are silenced (they would reach a graded cell's stderr), and a cvxpy
    solver the environment lacks is replaced by cvxpy's default (:func:`_any_cvxpy_solver`), so an
    answer is judged whatever solver it names.
    """
    def quiet(*args):
        with warnings.catch_warnings(), _any_cvxpy_solver():
            warnings.simplefilter("ignore")
            return fn(*args)

    def called(*args):
        try:
            return quiet(*homework_args(args, spec))
        except Exception as first:
            if _is_stub(first) or isinstance(first, tuple(passthrough)):
                raise
            try:
                return quiet(*copy.deepcopy(args))
            except Exception:
                raise first from None

    called.__wrapped__ = fn
    return called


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
        from .._sealed import SEALED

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
            value = fn(*copy.deepcopy(case.args))  # copies: a learner's function may modify its inputs
        except Exception as exc:  # the learner's code may raise anything; report it, keep going
            if _is_stub(exc):
                result.rows.append((label, NOT_ATTEMPTED, ""))
                continue
            result.rows.append((label, "error", f"{type(exc).__name__}: {exc}. Hint: {case.hint}"))
            continue
        try:
            with warnings.catch_warnings():  # judging may run the learner's code (a returned function)
                warnings.simplefilter("ignore")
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
