"""The grader's runner: a fresh process that executes one submission and runs its checks (course tooling).

Started by :mod:`gradelib.course.scoring` (the trusted side) as ``python -m gradelib.course.runner FD``; never
imported by a lesson. It reads requests (JSON lines) on stdin and writes replies on file
descriptor ``FD``, so nothing the student's code prints can reach the protocol:

``{"op": "cell", "source": ...}``
    run one code cell in an IPython shell (magics, the last expression's value, matplotlib figures
    and widgets as display outputs); reply ``{"outputs": [nbformat outputs]}``.
``{"op": "check", "title": ..., "arg": ..., "hidden": [...], "hidden_source": ...}``
    evaluate the check's argument expression (``my_grasp_map``) in the notebook's namespace and
    run the check function captured when this process started (whatever the notebook did to
    ``checks`` since), with the exercise's forbidden references refused, recording every case
    (:func:`gradelib.checks.framework.observing`). Hidden cases arrive as arguments only (their
    expected values stay with the trusted side, which judges the returned values); a hidden case
    judged by a property (``judge=``) is rebuilt here from ``hidden_source``. Reply
    ``{"log": [...], "tampered": [...]}`` with every value encoded by :func:`encode`.
``{"op": "quit"}``

Nothing this process says is trusted: the scorer judges the values itself and treats the runner's
own verdicts (property-judged cases only) as untrusted unless the integrity check passes: every
function and class of gradelib, numpy and Python's built-ins, and the functions' code, must be the
objects this process saw before the student's first cell. A check that finds them changed (a
notebook that patched ``float``, ``importlib`` or a check) scores zero, and the objects are put
back, so the next check runs on the real ones.
"""

from __future__ import annotations

import base64
import builtins
import io
import json
import os
import pickle
import sys
import traceback

import numpy as np

#: Modules whose callables (and gradelib's classes' methods and functions' code) must not change.
WATCHED = ("builtins", "numpy", "numpy.linalg", "importlib", "copy", "math", "json", "warnings", "contextlib",
           "functools", "itertools", "operator", "pickle", "base64")
#: Built-ins IPython itself rebinds around every cell (its builtin trap).
IPYTHON_BUILTINS = {"display", "get_ipython", "exit", "quit", "__IPYTHON__", "dreload", "help", "_", "__", "___"}


def encode(value, depth: int = 0):
    """A JSON-safe form of ``value``: numbers, bools, None, strings, arrays (``.npy``, no pickles),
    and lists, tuples and dicts of them; anything else becomes ``{"unreadable": type name}``."""
    if depth > 20:
        return {"unreadable": "nesting too deep"}
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {"float": repr(float(value))} if isinstance(value, float) else {"int": str(value)}
    if isinstance(value, (np.generic,)) and np.asarray(value).dtype != object:
        return encode(np.asarray(value), depth + 1)
    if isinstance(value, (tuple, list)):
        return {"tuple" if isinstance(value, tuple) else "list": [encode(v, depth + 1) for v in value]}
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {"dict": {k: encode(v, depth + 1) for k, v in value.items()}}
    array = None
    if isinstance(value, np.ndarray):
        array = value
    elif hasattr(value, "__array__") or hasattr(value, "numpy"):  # tensors
        try:
            array = np.asarray(value.numpy() if hasattr(value, "numpy") else value)
        except Exception:
            array = None
    if array is not None and array.dtype != object:
        buffer = io.BytesIO()
        np.save(buffer, array, allow_pickle=False)
        return {"npy": base64.b64encode(buffer.getvalue()).decode()}
    return {"unreadable": type(value).__name__}


class Unreadable:
    """A value the runner could not encode (a function, a model): no case can match it."""

    def __init__(self, kind: str):
        self.kind = kind

    def __repr__(self) -> str:
        return f"<{self.kind}>"


def decode(data):
    """The inverse of :func:`encode`, building only numbers, strings, arrays and containers."""
    if data is None or isinstance(data, (bool, str)):
        return data
    if not isinstance(data, dict) or len(data) != 1:
        raise ValueError("not an encoded value")
    (kind, body), = data.items()
    if kind == "float":
        return float(body)
    if kind == "int":
        return int(body)
    if kind in ("tuple", "list"):
        items = [decode(v) for v in body]
        return tuple(items) if kind == "tuple" else items
    if kind == "dict":
        return {str(k): decode(v) for k, v in body.items()}
    if kind == "npy":
        return np.load(io.BytesIO(base64.b64decode(body)), allow_pickle=False)
    if kind == "unreadable":
        return Unreadable(str(body))
    raise ValueError(f"unknown encoded kind {kind!r}")


def _snapshot() -> dict:
    """``{(module, name): object}`` of what the integrity check watches (see the module docstring)."""
    seen = {}
    names = [m for m in sys.modules if m == "gradelib" or m.startswith("gradelib.")] + list(WATCHED)
    for modname in names:
        module = sys.modules.get(modname)
        if module is None:
            continue
        for name, value in list(vars(module).items()):
            if modname == "builtins" and name in IPYTHON_BUILTINS:
                continue
            if callable(value):
                seen[(modname, name)] = value
                if modname.startswith("gradelib") and getattr(value, "__module__", "") == modname:
                    if hasattr(value, "__code__"):
                        seen[(modname, name + ".__code__")] = value.__code__
                    if isinstance(value, type):
                        for attr, member in list(vars(value).items()):
                            seen[(modname, f"{name}.{attr}")] = member
    from gradelib.checks import framework

    seen[("gradelib.checks.framework", "_GUARD")] = framework._GUARD
    return seen


def _changed(before: dict) -> list:
    from gradelib.checks import framework

    changed = []
    for (modname, name), value in before.items():
        module = sys.modules.get(modname)
        if name.endswith(".__code__"):
            owner = getattr(module, name[: -len(".__code__")], None)
            now = getattr(owner, "__code__", None)
        elif "." in name:
            cls_name, attr = name.split(".", 1)
            now = vars(getattr(module, cls_name, object)).get(attr, None)
        else:
            now = vars(module).get(name, None) if module is not None else None
        if now is not value:
            changed.append(f"{modname}.{name}")
    if not framework._GUARD["enabled"]:
        changed.append("gradelib.checks.framework._GUARD (references allowed)")
    return changed


def _restore(before: dict, changed: list) -> None:
    """Put back what :func:`_changed` found changed, so that the later checks run on the real objects."""
    from gradelib.checks import framework

    names = set(changed)
    for (modname, name), value in before.items():
        if f"{modname}.{name}" not in names:
            continue
        module = sys.modules.get(modname)
        try:
            if name.endswith(".__code__"):
                getattr(module, name[: -len(".__code__")]).__code__ = value
            elif "." in name:
                cls_name, attr = name.split(".", 1)
                setattr(getattr(module, cls_name), attr, value)
            else:
                setattr(module, name, value)
        except (AttributeError, TypeError, ValueError):
            pass
    framework._GUARD["enabled"] = True


class Runner:
    """The shell, the check functions captured at start, and the integrity snapshot."""

    def __init__(self):
        from IPython.core.interactiveshell import InteractiveShell

        import gradelib.checks as checks
        from gradelib.checks import framework

        self.shell = InteractiveShell.instance()
        self.shell.enable_gui = lambda gui=None: None  # no event loop here: %matplotlib inline needs none
        self.shell.displayhook.write_output_prompt = lambda: None
        self.shell.displayhook.write_format_data = lambda format_dict, md_dict=None: None
        try:
            self.shell.enable_matplotlib("inline")
        except Exception:  # matplotlib missing: figures are not shown, nothing else changes
            pass
        self.framework = framework
        self.checks = {name: getattr(checks, name) for name in checks.__all__ if name.startswith("check_") or name == "quiz"}
        self.allowed_uses = framework._GUARD["allowed_uses"]
        self.snapshot = _snapshot()

    def cell(self, source: str) -> dict:
        from IPython.utils.capture import capture_output

        with capture_output() as cap:
            result = self.shell.run_cell(source, store_history=True)
        outputs = []
        if cap.stdout:
            outputs.append({"output_type": "stream", "name": "stdout", "text": cap.stdout})
        if cap.stderr:
            outputs.append({"output_type": "stream", "name": "stderr", "text": cap.stderr})
        for rich in cap.outputs:
            outputs.append({"output_type": "display_data", "data": _jsonable(rich.data), "metadata": _jsonable(rich.metadata or {})})
        error = result.error_in_exec or result.error_before_exec
        if error is not None:
            outputs.append({"output_type": "error", "ename": type(error).__name__, "evalue": str(error),
                            "traceback": traceback.format_exception(type(error), error, error.__traceback__)[-12:]})
        elif result.result is not None:
            data, metadata = self.shell.display_formatter.format(result.result)
            outputs.append({"output_type": "execute_result", "execution_count": result.execution_count,
                            "data": _jsonable(data), "metadata": _jsonable(metadata)})
        return {"outputs": outputs, "execution_count": result.execution_count}

    def check(self, request: dict) -> dict:
        framework = self.framework
        title = request["title"]
        tampered = self._tampered()
        if tampered:
            return {"log": [], "tampered": tampered}
        try:
            value = eval(compile(request["arg"], "<check argument>", "eval"), self.shell.user_ns)
        except BaseException as exc:  # noqa: BLE001 (the notebook's names may raise anything)
            return {"log": [], "tampered": [], "error": f"{type(exc).__name__}: {exc}"}
        hidden = [framework.Case(h["id"], "", pickle.loads(base64.b64decode(h["args"])), h["hint"], kind=h["kind"], hidden=True)
                  for h in request.get("hidden", [])]
        judged = []
        if request.get("hidden_source"):
            namespace: dict = {}
            exec(compile(request["hidden_source"], "<hidden cases>", "exec"), namespace)
            wanted = set(request.get("judged_ids", []))
            judged = [case for case in namespace["HIDDEN_CASES"]() if case.id in wanted]
        cases = hidden + judged
        framework.clear_hidden()
        if cases:
            framework.register_hidden(title, lambda: cases)
        framework._GUARD["enabled"] = True
        check = self.checks[title]
        diagnosis = ""
        try:
            with framework.observing() as log:
                diagnosis = getattr(check(value), "diagnosis", "")
        except BaseException as exc:  # noqa: BLE001 (an interrupt, a crash inside the student's code)
            return {"log": [_entry(e) for e in log], "tampered": self._tampered(), "error": f"{type(exc).__name__}: {exc}"}
        finally:
            framework.clear_hidden()
        return {"log": [_entry(e) for e in log], "tampered": self._tampered(), "diagnosis": str(diagnosis)}

    def _tampered(self) -> list:
        """What the notebook changed since this process started (then put back: one check pays for it)."""
        changed = _changed(self.snapshot)
        _restore(self.snapshot, changed)
        framework = self.framework
        if framework._GUARD["allowed_uses"] != self.allowed_uses:
            changed.append("gradelib.checks.framework.references_allowed (used by the notebook)")
            self.allowed_uses = framework._GUARD["allowed_uses"]
        return changed


def _entry(entry) -> list:
    title, case_id, hidden, status, message, value = entry
    return [title, case_id, bool(hidden), str(status), str(message)[:2000], encode(value)]


def _jsonable(data):
    try:
        json.dumps(data)
        return data
    except (TypeError, ValueError):
        return {k: str(v) for k, v in dict(data).items()}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    reply = os.fdopen(int(argv[0]), "w", buffering=1)
    requests = sys.stdin
    sys.stdin = open(os.devnull)  # the student's code reads nothing from the protocol
    try:
        runner = Runner()
    except BaseException as exc:  # noqa: BLE001
        reply.write(json.dumps({"ready": False, "error": f"{type(exc).__name__}: {exc}"}) + "\n")
        return 1
    reply.write(json.dumps({"ready": True}) + "\n")
    for line in requests:
        request = json.loads(line)
        op = request.get("op")
        if op == "quit":
            break
        try:
            answer = runner.cell(request["source"]) if op == "cell" else runner.check(request)
        except BaseException as exc:  # noqa: BLE001 (an interrupt outside the shell)
            answer = {"error": f"{type(exc).__name__}: {exc}", "outputs": [], "log": [], "tampered": []}
        reply.write(json.dumps(answer) + "\n")
    return 0


if __name__ == "__main__":
    builtins_keep = builtins  # noqa: F841 (imported before any student code)
    sys.exit(main())
