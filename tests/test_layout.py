"""The layout of gradelib (issue 29): its rooms, bottom to top, as README.md's layout paragraph and lesson 00 list them.

Every import (module level or inside a function, relative or absolute) goes to the module's own room or a room below it;
no import circle among the modules; every module is under 1,000 lines; the course tooling is a package no other room
imports. The graph is read from the source (``ast``), so a lazy import counts like any other.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "gradelib"

ROOMS = [
    {"validation"},
    {"geometry", "shipped_data"},
    {"closure", "planar", "socp", "phys101", "physics", "stats", "metrics", "lab_report", "planning", "control", "slip",
     "servo", "bandits", "gqcnn"},  # the teaching modules, one concept each
    {"sim"},
    {"grasp_dataset"},
    {"plotting", "widgets", "views3d"},
    {"checks"},
    {"course"},
]
"""The rooms, bottom to top; a module is in the room of its top-level name (``sim.engine``: ``sim``)."""


def _modules() -> dict:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__main__":
            continue  # a command line: it imports its own package only
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def import_graph() -> dict:
    """``{module: {module it imports}}`` over gradelib's modules (dotted below ``gradelib``; the package itself is "")."""
    modules = _modules()

    def known(name):
        while name and name not in modules:
            name = name.rsplit(".", 1)[0] if "." in name else ""
        return name

    graph = {m: set() for m in modules}
    for module, path in modules.items():
        package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
        package = [p for p in package if p]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package[:len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("gradelib"):
                base = node.module.split(".")[1:]
            elif isinstance(node, ast.Import):
                graph[module] |= {known(a.name[len("gradelib."):]) for a in node.names if a.name.startswith("gradelib.")} - {""}
                continue
            else:
                continue
            for alias in node.names:  # a submodule if ``base.name`` is one, else the module ``base`` (a name in it)
                found = known(".".join(base + [alias.name]))
                if found and found != module:
                    graph[module].add(found)
    return graph


def _room(module: str) -> int:
    top = module.split(".")[0]
    return next(i for i, room in enumerate(ROOMS) if top in room)


def test_every_module_is_in_a_room():
    assert not [m for m in _modules() if m and not any(m.split(".")[0] in room for room in ROOMS)]


def test_nothing_imports_upward():
    graph = import_graph()
    upward = sorted((m, t) for m, targets in graph.items() if m for t in targets if _room(t) > _room(m))
    assert not upward, f"imports from a lower room into a higher one: {upward}"


def test_no_import_circles():
    graph, state, cycles = import_graph(), {}, []

    def visit(m, path):
        state[m] = "open"
        for t in sorted(graph[m]):
            if state.get(t) == "open":
                cycles.append(path[path.index(t):] + [t] if t in path else [m, t])
            elif t not in state:
                visit(t, path + [t])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, f"import circles: {cycles}"


def test_the_graph_sees_lazy_and_relative_imports():
    """The reader is tested: sim.study imports planning inside a function, slip imports control at the top."""
    graph = import_graph()
    assert "planning" in graph["sim.study"] and "control" in graph["slip"] and "sim.engine" in graph["sim.trial"]
    assert "stats.auc" in graph["stats"] and "course.build" in graph["course.assignments"]


@pytest.mark.parametrize("module", sorted(_modules()), ids=lambda m: m or "gradelib")
def test_every_module_is_under_1000_lines(module):
    lines = len(_modules()[module].read_text().splitlines())
    assert lines < 1000, f"gradelib/{_modules()[module].relative_to(PACKAGE)} has {lines} lines: split it by concept"


def test_nothing_outside_the_course_tooling_imports_it():
    graph = import_graph()
    assert not sorted((m, t) for m, targets in graph.items() if not m.startswith("course") for t in targets
                      if t.startswith("course"))
