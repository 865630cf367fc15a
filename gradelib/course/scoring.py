"""Trusted scores for nbgrader: each submission runs in a fresh process, the score is computed outside it.

Course tooling (not a lesson module). A student's answer shares its interpreter with whatever
runs in its kernel, so a score computed in that kernel can be forged (replace the check, patch
``float`` or ``importlib``, print a number). Here the submission's code cells run in a separate
process, :mod:`gradelib.course.runner`, and this process (the grader's) only sends it requests and reads
back the values the student's functions returned, encoded as numbers and arrays (never pickles).
It then judges every value case itself: hidden cases against expected values computed here from
the instructor's references (they never reach the student's process), visible ones against the
lesson's expected values. Property-judged cases (``judge=``: a Keras layer's weights, a returned
function) are judged in the runner, trusted only when the runner's integrity check finds gradelib,
numpy and the built-ins untouched. Every recorded score is clamped: NaN, inf, non-numbers and
negative values count as 0, values above the cell's points as the points, each with a message.

:class:`TrustedExecute` is the nbgrader preprocessor that replaces nbgrader's ``Execute`` in
``nbgrader autograde``: code cells get the runner's outputs, each autograder test cell gets the
check's table (stdout) and its clamped score as its value, which nbgrader's ``SaveAutoGrades``
records. With the environment variable ``GRADELIB_PRECOMPUTED`` naming a folder, it copies the
outputs of a notebook already scored there instead (the parallel grader's second pass, see
:func:`gradelib.course.assignments.autograde`).
"""

from __future__ import annotations

import base64
import json
import math
import os
import pickle
import re
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from traitlets import Integer

HIDDEN_BEGIN, HIDDEN_END = "### BEGIN HIDDEN TESTS", "### END HIDDEN TESTS"
TEST_CALL = re.compile(r"^result = checks\.(check_[a-z0-9_]+)\((.*)\)\s*$", re.M)
#: What a submission's process gets: shrunk untested work, no figures written outside its folder, one thread.
RUNNER_ENV = {"GRADELIB_SMOKE": "1", "GRADELIB_FAST": "1", "MPLBACKEND": "module://matplotlib_inline.backend_inline",
              "TF_CPP_MIN_LOG_LEVEL": "3", "OMP_NUM_THREADS": "1", "TF_NUM_INTRAOP_THREADS": "1",
              "TF_NUM_INTEROP_THREADS": "1", "PYTHONHASHSEED": "0", "PYTHONWARNINGS": "ignore"}


class RunnerDied(RuntimeError):
    """The submission's process stopped answering (a hang that ignores interrupts, a crash)."""


def clamp(value, points: float) -> tuple[float, str]:
    """``(score, message)``: ``value`` as a score in ``[0, points]``; anything else 0 with a reason.

    >>> clamp(3, 4), clamp(float("nan"), 4)[0], clamp(-1, 4)[0], clamp(1000, 4)[0], clamp("4", 4)[0]
    ((3.0, ''), 0.0, 0.0, 4.0, 0.0)
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return 0.0, f"score {value!r} is not a number: counted as 0"
    value = float(value)
    if math.isnan(value) or math.isinf(value):
        return 0.0, f"score {value} is not finite: counted as 0"
    if value < 0:
        return 0.0, f"score {value:g} is negative: counted as 0"
    if value > points:
        return float(points), f"score {value:g} is above the cell's {points:g} points: counted as {points:g}"
    return value, ""


def split_test_source(source: str) -> tuple[str, str, str]:
    """``(check title, argument expression, hidden-test source)`` of an autograder test cell's source.

    >>> split_test_source("result = checks.check_wrench(my_wrench)\\nprint(result)\\n### BEGIN HIDDEN TESTS\\nX = 1\\n### END HIDDEN TESTS")
    ('check_wrench', 'my_wrench', 'X = 1')
    """
    m = TEST_CALL.search(source)
    if not m:
        raise ValueError("not an autograder test cell of the course: no line 'result = checks.check_...(...)'")
    hidden = ""
    if HIDDEN_BEGIN in source and HIDDEN_END in source:
        hidden = source.split(HIDDEN_BEGIN, 1)[1].split(HIDDEN_END, 1)[0].strip("\n")
    return m.group(1), m.group(2).strip(), hidden


def hidden_cases(hidden_source: str) -> list:
    """The hidden cases a test cell's hidden-test region defines (``HIDDEN_CASES()``), built here (trusted)."""
    if not hidden_source.strip():
        return []
    namespace: dict = {}
    exec(compile(hidden_source, "<hidden cases>", "exec"), namespace)
    return list(namespace["HIDDEN_CASES"]())


class RunnerProcess:
    """One submission's :mod:`gradelib.course.runner` process, with per-request time limits."""

    def __init__(self, cwd: Path, cell_timeout: float = 60.0, env: dict | None = None):
        self.cell_timeout = float(cell_timeout)
        read_fd, write_fd = os.pipe()
        environment = {**os.environ, **RUNNER_ENV, "GRADELIB_FIGURE_DIR": str(Path(cwd) / ".figures"), **(env or {})}
        self.proc = subprocess.Popen([sys.executable, "-m", "gradelib.course.runner", str(write_fd)], cwd=str(cwd), env=environment,
                                     stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     pass_fds=(write_fd,), start_new_session=True, text=True)
        os.close(write_fd)
        self.replies = os.fdopen(read_fd, "r")
        self.buffer = ""
        self.dead = ""
        ready = self._read(max(self.cell_timeout, 60.0))
        if not ready.get("ready"):
            self.dead = f"the grader's runner did not start: {ready.get('error', 'no reply')}"

    def _read(self, timeout: float) -> dict:
        deadline = time.monotonic() + timeout
        while "\n" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            ready, _, _ = select.select([self.replies], [], [], left)
            if ready:
                chunk = os.read(self.replies.fileno(), 1 << 20).decode("utf-8", "replace")
                if not chunk:
                    raise RunnerDied("the submission's process exited")
                self.buffer += chunk
        line, self.buffer = self.buffer.split("\n", 1)
        return json.loads(line)

    def request(self, message: dict, timeout: float | None = None) -> dict:
        """Send ``message``; the reply, or ``{"timeout": True}`` after an interrupt that the code obeyed.

        A request still running after ``timeout`` seconds gets an interrupt (KeyboardInterrupt in the
        student's code); a process that does not answer within 5 s more is killed (:class:`RunnerDied`).
        """
        if self.dead:
            raise RunnerDied(self.dead)
        timeout = self.cell_timeout if timeout is None else timeout
        try:
            self.proc.stdin.write(json.dumps(message) + "\n")
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError) as exc:
            self.dead = f"the submission's process exited ({exc})"
            raise RunnerDied(self.dead) from None
        try:
            return self._read(timeout)
        except TimeoutError:
            pass
        except RunnerDied as exc:
            self.dead = str(exc)
            raise
        self.proc.send_signal(signal.SIGINT)
        try:
            reply = self._read(5.0)
        except (TimeoutError, RunnerDied):
            self.kill()
            self.dead = f"the code did not stop within {timeout:g} s and ignored the interrupt"
            raise RunnerDied(self.dead) from None
        reply["timeout"] = True
        return reply

    def kill(self) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.proc.wait()

    def close(self) -> None:
        if self.proc.poll() is None and not self.dead:
            try:
                self.proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
                self.proc.stdin.flush()
                self.proc.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()
        self.replies.close()


def judge_check(title: str, reply: dict, hidden: list):
    """A :class:`gradelib.checks.CheckResult` judged here from the runner's ``reply`` to a check request."""
    from ..checks import framework
    from ..checks.framework import FORBIDDEN_MESSAGE, CheckResult
    from .runner import Unreadable, decode

    from .. import checks

    expected_cases = list(checks.ALL_CASES[title]()) + list(hidden)
    result = CheckResult(title, diagnosis=str(reply.get("diagnosis", ""))[:500])
    tampered = reply.get("tampered") or []
    if tampered:
        reason = ("the notebook changed " + ", ".join(tampered[:3]) + (" ..." if len(tampered) > 3 else "")
                  + " (gradelib, numpy or Python built-ins) before or while this check ran: scored 0")
        result.diagnosis = reason
    seen = {}
    for entry in reply.get("log", []):
        _, case_id, is_hidden, status, message, value = entry
        seen[case_id] = (bool(is_hidden), status, message, value)
    counter = 0
    for case in expected_cases:
        label = case.label
        if case.hidden:
            counter += 1
            label = f"hidden case {counter}"
        if tampered:
            result.rows.append((label, "FAILED", "not scored: see above"))
            continue
        if case.id not in seen:
            why = reply.get("error") or "the check did not reach this case"
            result.rows.append((label, "error", f"not run ({why})"))
            continue
        _, status, message, value = seen[case.id]
        if FORBIDDEN_MESSAGE in message or status in ("error", framework.NOT_ATTEMPTED):
            result.rows.append((label, "FAILED" if status == "passed" else status, message if not case.hidden else message.split(" Hint:")[0]))
            continue
        if case.judge is not None:  # judged in the runner (its integrity check passed)
            result.rows.append((label, "passed" if status == "passed" else "FAILED", "" if status == "passed" else case.hint))
            continue
        try:
            value = decode(value)
        except Exception:
            value = Unreadable("value")
        if isinstance(value, Unreadable):
            result.rows.append((label, "FAILED", f"returned a {value.kind}, which is not an answer the grader can read. Hint: {case.hint}"))
            continue
        want = case.expected if case.expected is not None or case.reference is None else case.reference()
        ok, why = framework._judge(case, value, want)
        result.rows.append((label, "passed" if ok else "FAILED", why))
    return result


def score_notebook(nb, cell_timeout: float = 60.0, workdir: Path | None = None):
    """Run every code cell of ``nb`` (an nbformat notebook, locked cells already restored) in a fresh
    runner and score every autograder test cell here; returns ``nb`` with outputs filled in."""
    import nbformat

    owned = workdir is None
    workdir = Path(tempfile.mkdtemp(prefix="gradelib-grade-")) if owned else Path(workdir)
    runner = RunnerProcess(workdir, cell_timeout)
    count = 0
    try:
        for cell in nb.cells:
            if cell.cell_type != "code":
                continue
            meta = cell.metadata.get("nbgrader", {})
            count += 1
            cell.execution_count = count
            if meta.get("grade") and not meta.get("solution"):
                cell.outputs = _test_outputs(runner, cell, cell_timeout)
                continue
            if not cell.source.strip():
                cell.outputs = []
                continue
            try:
                reply = runner.request({"op": "cell", "source": cell.source})
            except RunnerDied as exc:
                cell.outputs = [nbformat.v4.new_output("error", ename="NotRun", evalue=str(exc), traceback=[f"not run: {exc}"])]
                continue
            outputs = [nbformat.from_dict(o) for o in reply.get("outputs", [])]
            if reply.get("timeout"):
                outputs.append(nbformat.v4.new_output("error", ename="CellTimeoutError", evalue=f"interrupted after {cell_timeout:g} s",
                                                      traceback=[f"CellTimeoutError: interrupted after {cell_timeout:g} s"]))
            cell.outputs = outputs
    finally:
        runner.close()
        if owned:
            import shutil

            shutil.rmtree(workdir, ignore_errors=True)
    return nb


def _test_outputs(runner: RunnerProcess, cell, cell_timeout: float) -> list:
    import nbformat

    points = float(cell.metadata["nbgrader"].get("points", 0))
    title, arg, hidden_source = split_test_source(cell.source)
    hidden = hidden_cases(hidden_source)
    by_value = [c for c in hidden if c.judge is None]
    by_property = [c for c in hidden if c.judge is not None]
    message = {"op": "check", "title": title, "arg": arg,
               "hidden": [{"id": c.id, "hint": c.hint, "kind": c.kind, "args": base64.b64encode(pickle.dumps(c.args)).decode()} for c in by_value],
               "hidden_source": hidden_source if by_property else "", "judged_ids": [c.id for c in by_property]}
    try:
        reply = runner.request(message, timeout=3 * cell_timeout)
    except RunnerDied as exc:
        reply = {"log": [], "error": str(exc)}
    if reply.get("timeout"):
        reply["error"] = f"the check was interrupted after {3 * cell_timeout:g} s"
    result = judge_check(title, reply, hidden)
    score, why = clamp(result.score, points)
    text = repr(result) + (f"\n  ({why})" if why else "") + "\n"
    if reply.get("error") and not result.score:
        text += f"  ({reply['error']})\n"
    return [nbformat.v4.new_output("stream", name="stdout", text=text),
            nbformat.v4.new_output("execute_result", data={"text/plain": repr(score)}, execution_count=cell.execution_count)]


def _precomputed_path(resources: dict) -> Path | None:
    folder = os.environ.get("GRADELIB_PRECOMPUTED")
    if not folder:
        return None
    student = resources.get("nbgrader", {}).get("student", "")
    notebook = resources.get("nbgrader", {}).get("notebook", "")
    return Path(folder) / student / f"{notebook}.ipynb"


try:
    from nbgrader.preprocessors import NbGraderPreprocessor
except ImportError:  # nbgrader is the course extra; the runner does not need it
    NbGraderPreprocessor = object


class TrustedExecute(NbGraderPreprocessor):
    """nbgrader autograde step replacing ``Execute``: outputs from a fresh runner, scores judged here."""

    timeout = Integer(60, help="seconds per cell (a check gets three times as long)").tag(config=True)

    def preprocess(self, nb, resources):
        path = _precomputed_path(resources)
        if path is not None:
            return _inject(nb, path), resources
        return score_notebook(nb, cell_timeout=self.timeout, workdir=resources.get("metadata", {}).get("path")), resources


def _inject(nb, path: Path):
    """Copy the outputs of the notebook scored at ``path`` into ``nb`` (the same cells in the same order).

    A missing or mismatched file scores every test cell 0 with the reason (a failure of the
    parallel pass is that student's, never the whole run's)."""
    import nbformat

    reason = ""
    try:
        done = nbformat.read(path, as_version=4)
        if [c.cell_type for c in done.cells] != [c.cell_type for c in nb.cells]:
            reason = "the scored copy has other cells"
    except (OSError, ValueError) as exc:
        done, reason = None, f"no scored copy ({type(exc).__name__}: {exc})"
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        if not reason:
            cell.outputs = done.cells[i].get("outputs", [])
            cell.execution_count = done.cells[i].get("execution_count")
            continue
        meta = cell.metadata.get("nbgrader", {})
        cell.outputs = []
        if meta.get("grade") and not meta.get("solution"):
            cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=f"not graded: {reason}\n"),
                            nbformat.v4.new_output("execute_result", data={"text/plain": "0.0"}, execution_count=None)]
    return nb
