"""Hidden check cases, one module per lesson: ``HIDDEN = {check title: factory}``.

Each factory returns a list of :class:`gradelib.checks.Case` with ``hidden=True`` and a
``reference`` (a callable computing the expected value with the course's own implementation: it
runs in the trusted grader, never in a student's kernel). Hidden cases are what a student cannot
see or compute from the installed package; a case earns its place when a catalogued mistake fails
it differently from the visible cases (tests/test_checks_*).

>>> from instructor import hidden
>>> sorted(hidden.all_hidden())[:2]
['check_acceleration_law', 'check_antipodal']
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path


def all_hidden() -> dict:
    """``{check title: factory}`` over every ``lessonNN`` module of this folder."""
    found: dict = {}
    for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda m: m.name):
        if info.name.startswith("lesson"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            for title, factory in getattr(module, "HIDDEN", {}).items():
                if title in found:
                    raise ValueError(f"hidden cases of {title} defined twice ({info.name})")
                found[title] = factory
    return found


def register_all() -> dict:
    """Register every hidden case with the check framework (where grading or the tests run); returns :func:`all_hidden`."""
    from gradelib.checks import framework

    found = all_hidden()
    for title, factory in found.items():
        framework.register_hidden(title, factory)
    return found


def source_of(title: str) -> str:
    """The source code of ``title``'s hidden-case factory (what the nbgrader source's hidden-test region holds)."""
    import inspect

    factory = all_hidden()[title]
    return inspect.getsource(factory)
