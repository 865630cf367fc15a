"""Student release: lessons with the exercise solutions replaced by stubs.

``python -m gradelib.release`` (or ``make student``) writes ``build/student/<lesson>.ipynb`` for
every lesson: each region from ``### BEGIN SOLUTION`` to ``### END SOLUTION`` (the markers
nbgrader uses) becomes ``# YOUR CODE HERE`` and ``raise NotImplementedError()`` at the region's
indentation, all outputs and execution counts are cleared, and everything else is unchanged. A
marker without its partner, or a marker outside a code cell, is a :class:`ReleaseError` naming
the notebook and the cell.

Lesson 00 describes the student workflow; ``gradelib.grade`` grades submitted copies.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .course import BUILD, lessons

__all__ = ["ReleaseError", "strip_solutions", "student_notebook", "release"]

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"


class ReleaseError(ValueError):
    """A solution marker is unpaired or outside a code cell."""


def strip_solutions(source: str, where: str = "cell") -> str:
    """Replace every solution region of a code cell's source with a stub.

    Examples
    --------
    >>> print(strip_solutions("def f(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION\\n"))
    def f(x):
        # YOUR CODE HERE
        raise NotImplementedError()
    <BLANKLINE>
    """
    out, inside = [], False
    for number, line in enumerate(source.splitlines(keepends=True), start=1):
        stripped = line.strip()
        if stripped == BEGIN:
            if inside:
                raise ReleaseError(f"{where}, line {number}: '{BEGIN}' inside an open solution region")
            inside = True
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}# YOUR CODE HERE\n{indent}raise NotImplementedError()\n")
        elif stripped == END:
            if not inside:
                raise ReleaseError(f"{where}, line {number}: '{END}' without '{BEGIN}'")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ReleaseError(f"{where}: '{BEGIN}' without '{END}'")
    return "".join(out)


def student_notebook(nb, name: str = "notebook"):
    """Student version of a notebook node (a copy): stubs in place of solutions, no outputs."""
    import copy

    nb = copy.deepcopy(nb)
    for index, cell in enumerate(nb.cells):
        where = f"{name}, cell {index}"
        if cell.cell_type != "code":
            if any(line.strip() in (BEGIN, END) for line in cell.source.splitlines()):
                raise ReleaseError(f"{where}: solution marker in a {cell.cell_type} cell (only code cells may hold solutions)")
            continue
        cell.source = strip_solutions(cell.source, where).rstrip("\n")
        cell.outputs = []
        cell.execution_count = None
        cell.metadata.pop("execution", None)
    return nb


def release(notebooks=None, out_dir: Path | None = None) -> list[Path]:
    """Write the student versions of ``notebooks`` (default: every lesson) into ``out_dir``."""
    import nbformat

    out_dir = Path(out_dir) if out_dir else BUILD / "student"
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in [Path(p) for p in notebooks] if notebooks else lessons():
        nb = student_notebook(nbformat.read(path, as_version=4), path.name)
        target = out_dir / path.name
        nbformat.write(nb, target)
        written.append(target)
    return written


if __name__ == "__main__":
    try:
        paths = release(sys.argv[1:] or None)
    except ReleaseError as err:
        print(f"release failed: {err}", file=sys.stderr)
        sys.exit(1)
    for p in paths:
        print(f"wrote {p}")
