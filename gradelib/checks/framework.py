"""The check framework: cases, results, running a learner's function, diagnosis of classic mistakes.

Hidden cases are not part of this package: the instructor's ``instructor/hidden/`` registers them
where grading runs (:func:`register_hidden`). While a check runs, the course functions its exercise
asks the learner to write refuse to run (:func:`forbids`, :func:`forbidding`). A check decorated
with :func:`diagnoses` names the catalogued mistake a failing answer makes.
"""

from __future__ import annotations

import contextlib
import contextvars
import copy
import functools
import importlib
import itertools
import types
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

NOT_ATTEMPTED = "not attempted"
"""Status of a case whose function still raises ``NotImplementedError``."""

@dataclass(frozen=True)
class Case:
    """One reference case of a check.

    ``kind`` says how results are compared: "array", "edges" (rows in any order),
    "rays" (rows in any order, each up to a positive scale: the cone they span), "grasp_map"
    (column blocks of one contact each, up to a rotation of the contact's tangent axes about its
    normal, see :func:`grasp_map_invariant`), "bool", "bools" (one verdict per grasp) or "scalar". Visible cases carry ``expected`` or a
    property ``judge``; hidden cases (registered by the instructor's grader, never shipped) carry a
    ``reference`` computed when the case is judged, outside the learner's code.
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
    diagnosis: str = ""  # the catalogued mistake the answer matches (see :func:`diagnoses`), if any
    observed: list = field(default_factory=list, repr=False)  # per row: (case id, hidden, returned value or None)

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
        if self.diagnosis:
            lines.append(f"  diagnosis: {self.diagnosis}")
        for label, status, message in self.rows:
            line = f"  {label:<{width}}  {status:<13}"
            if message and self.diagnosis and status != "passed" and FORBIDDEN_MESSAGE not in message:
                message = "(see the diagnosis above)"
            if message:
                line += f"  {message}"
            lines.append(line.rstrip())
        if not self.attempted:
            lines.append("  (replace the `raise NotImplementedError` line with your code, then run this cell again)")
        return "\n".join(lines)


def _recorded(check):
    """Kept as a marker on the coded exercises' checks (the graded ones); scores are recorded by the
    grader (:mod:`gradelib.course.scoring`), never by the check itself."""
    return check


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


def _matches(case: Case, value) -> bool:
    if case.judge is not None:
        return bool(case.judge(value))
    expected = case.expected
    if case.reference is not None and expected is None:
        expected = case.reference()
    got, want = _canonical(case.kind, value), _canonical(case.kind, expected)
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


# ------------------------------------------------------------------ hidden cases, registered by the grader
_HIDDEN: dict = {}
"""``{check title: [factory, ...]}``: hidden cases added to a check's own (visible) cases.

Empty in a student's installation: the hidden cases live in the instructor's ``instructor/hidden/``
(outside the package) and are registered only where grading runs (:func:`register_hidden`)."""


def register_hidden(title: str, factory: Callable[[], list]) -> None:
    """Add the hidden cases ``factory()`` (a list of :class:`Case` with ``hidden=True``) to check ``title``."""
    _HIDDEN.setdefault(title, [])
    if factory not in _HIDDEN[title]:
        _HIDDEN[title].append(factory)


def clear_hidden() -> None:
    """Forget every registered hidden case."""
    _HIDDEN.clear()


_VISIBLE_ONLY = contextvars.ContextVar("gradelib_visible_only", default=False)


def _registered(title: str) -> list:
    if not title or _VISIBLE_ONLY.get():
        return []
    return [case for factory in _HIDDEN.get(title, []) for case in factory()]


# ------------------------------------------------------------------ the course's own references, refused while a check runs
FORBIDDEN_MESSAGE = "this exercise asks you to write it yourself"


class ReferenceUsedError(PermissionError):
    """Raised when an answer calls a course function its exercise forbids (see :func:`forbidding`)."""


_GUARD = {"hits": [], "enabled": True, "allowed_uses": 0}


@contextlib.contextmanager
def references_allowed():
    """While active, :func:`forbidding` guards nothing: for the course's own tests, which pass the
    reference implementations (and mistakes built on them) to the checks. The grader's runner
    counts its uses (``_GUARD["allowed_uses"]``), so an answer that enters it scores zero."""
    _GUARD["allowed_uses"] += 1
    before = _GUARD["enabled"]
    _GUARD["enabled"] = False
    try:
        yield
    finally:
        _GUARD["enabled"] = before


def _forbidden_call(qualname: str):
    """Called by a guarded function (its code replaced by :func:`_stub_code`): record and refuse."""
    _GUARD["hits"].append(qualname)
    raise ReferenceUsedError(f"{qualname} is the course's own reference: {FORBIDDEN_MESSAGE}")


def _parameters(fn) -> str:
    """``fn``'s parameter list as source, defaults as ``None`` (the code object carries no defaults; the
    function keeps its own): frameworks that read a method's signature (Keras reads ``call``'s) still see
    the original's, so the refusal is what the learner reads."""
    import inspect

    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return "*args, **kwargs"
    parts, star = [], False
    for p in sig.parameters.values():
        if p.kind is p.VAR_POSITIONAL:
            parts.append(f"*{p.name}")
            star = True
        elif p.kind is p.VAR_KEYWORD:
            parts.append(f"**{p.name}")
        else:
            if p.kind is p.KEYWORD_ONLY and not star:
                parts.append("*")
                star = True
            parts.append(p.name if p.default is p.empty else f"{p.name}=None")
            if p.kind is p.POSITIONAL_ONLY and not any(q.kind is q.POSITIONAL_ONLY for q in list(sig.parameters.values())[len(parts):]):
                parts.append("/")
    return ", ".join(parts)


def _stub_code(fn, qualname: str):
    """A code object for ``fn`` (same parameters and free variables, so it can be assigned) that refuses the call."""
    free = fn.__code__.co_freevars
    body = "".join(f"    {name} = None\n" for name in free)
    touch = ("        " + ", ".join(free) + "\n") if free else ""
    for params in (_parameters(fn), "*args, **kwargs"):
        src = (f"def _outer():\n{body}    def {fn.__name__}({params}):\n{touch}"
               f"        __import__('gradelib.checks.framework', fromlist=['_forbidden_call'])._forbidden_call({qualname!r})\n"
               f"    return {fn.__name__}\n")
        namespace: dict = {}
        try:
            exec(compile(src, f"<forbidden {qualname}>", "exec"), namespace)
        except SyntaxError:  # an unusual signature: the plain one
            continue
        code = namespace["_outer"]().__code__
        if code.co_freevars != free:  # the compiler ordered them otherwise: rebuild with the same names in order
            code = code.replace(co_freevars=free)
        return code
    raise RuntimeError(f"cannot guard {qualname}")


def _functions_of(obj) -> list:
    """The plain Python functions whose code makes up ``obj``: itself, or a class's own methods."""
    if isinstance(obj, types.FunctionType):
        return [obj]
    if isinstance(obj, type):
        found = []
        for value in vars(obj).values():
            value = getattr(value, "__func__", value)  # staticmethod / classmethod
            if isinstance(value, property):
                value = value.fget
            if isinstance(value, types.FunctionType):
                found.append(value)
        return found
    return []


def _resolve(dotted: str):
    module_name, _, attr = dotted.rpartition(".")
    module = importlib.import_module(module_name)
    return getattr(module, attr)


@contextlib.contextmanager
def forbidding(names):
    """While active, the course functions (and classes) named in ``names`` refuse to run.

    ``names`` are dotted paths such as ``"gradelib.socp.grasp_map"``. Each function's code is
    swapped for one that raises :class:`ReferenceUsedError`, so the refusal holds whatever name,
    alias or module path an answer used to reach it (a class: its own methods). Calls the check
    itself needs are made before or after. Nested use is allowed (the outermost restores).
    """
    names = tuple(names)
    if not names or not _GUARD["enabled"]:
        yield
        return
    swapped = []
    try:
        for dotted in names:
            for fn in _functions_of(_resolve(dotted)):
                if fn.__code__.co_filename.startswith("<forbidden "):
                    continue  # already guarded by an enclosing block
                swapped.append((fn, fn.__code__))
                fn.__code__ = _stub_code(fn, dotted)
        yield
    finally:
        for fn, code in reversed(swapped):
            fn.__code__ = code


FORBIDDEN: dict = {}
"""``{check title: (dotted names, ...)}``: the course functions each exercise asks the learner to write
(filled by the lesson modules with :func:`forbids`)."""


def forbids(title: str, *names: str) -> None:
    """Declare that check ``title``'s exercise may not call the course functions ``names``."""
    FORBIDDEN[title] = tuple(dict.fromkeys(FORBIDDEN.get(title, ()) + names))


# ------------------------------------------------------------------ observation (the grader's runner)
_OBSERVE = contextvars.ContextVar("gradelib_observe", default=None)


@contextlib.contextmanager
def observing():
    """Record every case a check runs: ``[(title, case id, hidden, status, message, value), ...]``.

    Used by the grader's runner process, which sends the returned values to the trusted process
    that judges them (:mod:`gradelib.course.scoring`); hidden cases given without a reference are
    recorded with status ``"observed"``.
    """
    log: list = []
    token = _OBSERVE.set(log)
    try:
        yield log
    finally:
        _OBSERVE.reset(token)


def _judge(case: Case, value, want) -> tuple[bool, str]:
    """``(ok, message)`` for ``value`` on ``case``; ``want`` is the expected value (None for judges)."""
    try:
        with warnings.catch_warnings():  # judging may run the learner's code (a returned function)
            warnings.simplefilter("ignore")
            if case.judge is not None:
                ok = bool(case.judge(value))
            else:
                got, exp = _canonical(case.kind, value), _canonical(case.kind, want)
                if case.kind in ("bool", "bools"):
                    ok = got == exp
                else:
                    ok = got.shape == exp.shape and bool(np.allclose(got, exp, atol=1e-8, rtol=1e-6))
    except ReferenceUsedError:
        raise
    except Exception as exc:
        if _is_stub(exc):
            raise
        return False, f"could not read the result ({type(exc).__name__}: {exc}). Hint: {case.hint}"
    if ok:
        return True, ""
    if not case.hidden and case.judge is None:
        return False, f"expected {_short(want)}, got {_short(value)}. Hint: {case.hint}"
    return False, case.hint


def run_check(title: str, fn: Callable, cases: list, hidden_of: str | None = None) -> CheckResult:
    """Run ``fn(*case.args)`` on every case and collect a :class:`CheckResult`.

    The hidden cases registered for ``title`` (or for ``hidden_of``, when the visible ones are run
    apart) are added; the course functions the exercise forbids (:data:`FORBIDDEN`) refuse to run
    while the learner's code does, and a case that reached one fails.
    """
    result = CheckResult(title)
    cases = list(cases) + _registered(hidden_of if hidden_of is not None else title)
    guarded = FORBIDDEN.get(hidden_of or title, ())
    log = _OBSERVE.get()
    hidden_count = itertools.count(1)
    for case in cases:
        label = f"hidden case {next(hidden_count)}" if case.hidden else case.label
        observe_only = log is not None and case.hidden and case.reference is None and case.expected is None and case.judge is None
        want = None
        if case.judge is None and not observe_only:
            want = case.expected if case.expected is not None or case.reference is None else case.reference()
        hits_before = len(_GUARD["hits"])
        value, status, message = None, "passed", ""
        try:
            with forbidding(guarded):
                value = fn(*copy.deepcopy(case.args))  # copies: a learner's function may modify its inputs
                if observe_only:
                    status = "observed"
                else:
                    ok, message = _judge(case, value, want)
                    status = "passed" if ok else "FAILED"
        except ReferenceUsedError as exc:
            status, message = "FAILED", f"{exc}"
        except Exception as exc:  # the learner's code may raise anything; report it, keep going
            if _is_stub(exc):
                status, message = NOT_ATTEMPTED, ""
            else:
                status, message = "error", f"{type(exc).__name__}: {exc}. Hint: {case.hint}"
        if len(_GUARD["hits"]) > hits_before and status in ("passed", "observed"):
            # an answer that caught the refusal and fell back still used the reference
            status, message = "FAILED", f"{_GUARD['hits'][-1]} is the course's own reference: {FORBIDDEN_MESSAGE}"
        result.rows.append((label, status, message))
        result.observed.append((case.id, case.hidden, value if case.judge is None and status in ("passed", "FAILED", "observed") else None))
        if log is not None:
            log.append((hidden_of or title, case.id, case.hidden, status, message, value if case.judge is None else None))
    return result


def _run_split(title: str, cases: list, visible_fn: Callable, hidden_fn: Callable) -> CheckResult:
    """Visible cases judged on ``visible_fn``'s result, hidden ones on ``hidden_fn``'s (one table)."""
    result = run_check(title, visible_fn, [c for c in cases if not c.hidden], hidden_of="")
    hidden = run_check("", hidden_fn, [c for c in cases if c.hidden], hidden_of=title)
    result.rows += hidden.rows
    result.observed += hidden.observed
    return result


# ------------------------------------------------------------------ diagnosis: which catalogued mistake an answer makes
@dataclass(frozen=True)
class Mistake:
    """A classic wrong answer of an exercise: ``impl`` has the learner's function's signature.

    ``message`` names the mistake for the learner ("your torques have the opposite sign: p x f,
    not f x p"). See :func:`diagnoses`.
    """

    name: str
    message: str
    impl: Callable


def _same_value(a, b) -> bool:
    try:
        if isinstance(a, (bool, np.bool_)) or isinstance(b, (bool, np.bool_)):
            return bool(a) == bool(b)
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return x.shape == y.shape and bool(np.allclose(x, y, atol=1e-8, rtol=1e-6, equal_nan=True))
    except (TypeError, ValueError):
        return False


def _visible(result: CheckResult) -> list:
    return [(row[1], obs[2]) for row, obs in zip(result.rows, result.observed) if not obs[1]]


def _explains(mistake_result: CheckResult, result: CheckResult) -> bool:
    """Whether the answer behaves like the mistake on every visible case (pass/fail, and the value returned)."""
    mine, theirs = _visible(result), _visible(mistake_result)
    if len(mine) != len(theirs) or all(status == "passed" for status, _ in theirs):
        return False
    for (s1, v1), (s2, v2) in zip(mine, theirs):
        if (s1 == "passed") != (s2 == "passed"):
            return False
        if (s1 == "error" and not (s2 == "error" or v2 is None)) or (s2 == "error" and not (s1 == "error" or v1 is None)):
            return False  # an answer that raises matches only a mistake that raises (or returns nothing) there
        if s1 != "passed" and v1 is not None and v2 is not None and not _same_value(v1, v2):
            return False
    return True


def diagnoses(*mistakes: Mistake):
    """Decorator of a check function ``check(fn)``: when an answer fails, name the catalogued mistake it makes.

    The check is run on each mistake's ``impl`` (visible cases only, which is what a learner's
    installed package holds); the first mistake whose per-case outcome and returned values equal
    the answer's becomes ``result.diagnosis``, printed before the table instead of the case hints.
    """

    def decorate(check):
        @functools.wraps(check)
        def wrapper(fn, *args, **kwargs):
            result = check(fn, *args, **kwargs)
            failed = any(status not in ("passed", "observed") for _, status, _ in result.rows)
            if failed and result.attempted and not _VISIBLE_ONLY.get():
                token = _VISIBLE_ONLY.set(True)
                unobserved = _OBSERVE.set(None)  # the mistakes' runs are not the answer's
                try:
                    for mistake in mistakes:
                        try:
                            with warnings.catch_warnings():
                                warnings.simplefilter("ignore")
                                theirs = check(mistake.impl, *args, **kwargs)
                        except Exception:
                            continue
                        if _explains(theirs, result):
                            result.diagnosis = mistake.message
                            break
                finally:
                    _OBSERVE.reset(unobserved)
                    _VISIBLE_ONLY.reset(token)
            return result

        wrapper.mistakes = mistakes
        return wrapper

    return decorate
