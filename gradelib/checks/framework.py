"""The check framework: cases, results, sealing of hidden values, running a learner's function."""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

NOT_ATTEMPTED = "not attempted"
"""Status of a case whose function still raises ``NotImplementedError``."""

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
