"""Student release: lessons with the exercise solutions and written answers removed.

``python -m gradelib.release`` (or ``make student``) writes ``build/student/<lesson>.ipynb`` for
every lesson. The committed lesson is the instructor copy; the student copy differs in three ways
(nbgrader's conventions):

* **code solutions**: in a code cell, each region from ``### BEGIN SOLUTION`` to
  ``### END SOLUTION`` becomes ``# YOUR CODE HERE`` and ``raise NotImplementedError()`` at the
  region's indentation;
* **written answers**: in a markdown cell, each region between two marker lines becomes the line
  ``YOUR ANSWER HERE``; the text around it (the question) stays. A marker line is either
  nbgrader's plain ``### BEGIN SOLUTION`` / ``### END SOLUTION`` or the same inside an HTML
  comment, ``<!-- ### BEGIN SOLUTION -->`` / ``<!-- ### END SOLUTION -->``. The lessons use the
  comment form, which renders as nothing in the instructor copy (the plain form would render as
  a heading). nbgrader 0.9's ``ClearSolutions`` takes any line containing ``BEGIN SOLUTION`` as
  a marker, so it reads both forms; :func:`nbgrader_markers` writes the plain form for tools
  that want it, and :func:`solution_regions` tells a marker line from prose that merely names
  the markers (lesson 00 does, in code spans);
* **instructor-only cells**: a cell tagged ``instructor-only`` (for instance one that prints an
  exercise's answer by calling the ``gradelib`` function the exercise asks the student to write)
  is dropped.

All outputs and execution counts are cleared, and everything else is unchanged. A marker
without its partner, or a marker in a raw cell, is a :class:`ReleaseError` naming the notebook
and the cell.

Lesson 00 describes the student workflow; ``gradelib.assignments`` grades submitted copies with nbgrader.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from .course import BUILD, lessons

__all__ = ["ReleaseError", "strip_solutions", "strip_answers", "solution_regions", "nbgrader_markers", "is_instructor_only",
           "student_notebook", "release", "INSTRUCTOR_ONLY", "ANSWER_STUB"]

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"
INSTRUCTOR_ONLY = "instructor-only"
"""Cell tag of cells dropped from the student copy."""
ANSWER_STUB = "YOUR ANSWER HERE"
"""What a written-answer region of a markdown cell becomes in the student copy (nbgrader's text)."""

_COMMENT = re.compile(r"^<!--\s*(### (?:BEGIN|END) SOLUTION)\s*-->$")


class ReleaseError(ValueError):
    """A solution marker is unpaired or in a raw cell."""


def _marker(line: str) -> str | None:
    """``BEGIN``, ``END`` or ``None`` for one line of a markdown cell (plain or HTML-comment form)."""
    stripped = line.strip()
    match = _COMMENT.match(stripped)
    stripped = match.group(1) if match else stripped
    return stripped if stripped in (BEGIN, END) else None


def solution_regions(source: str, where: str = "cell") -> list[str]:
    r"""The texts of the written-answer regions of a markdown cell's source (markers excluded).

    Examples
    --------
    >>> solution_regions("Why?\n<!-- ### BEGIN SOLUTION -->\nBecause.\n<!-- ### END SOLUTION -->\n")
    ['Because.\n']
    """
    regions, current = [], None
    for number, line in enumerate(source.splitlines(keepends=True), start=1):
        marker = _marker(line)
        if marker == BEGIN:
            if current is not None:
                raise ReleaseError(f"{where}, line {number}: '{BEGIN}' inside an open solution region")
            current = []
        elif marker == END:
            if current is None:
                raise ReleaseError(f"{where}, line {number}: '{END}' without '{BEGIN}'")
            regions.append("".join(current))
            current = None
        elif current is not None:
            current.append(line)
    if current is not None:
        raise ReleaseError(f"{where}: '{BEGIN}' without '{END}'")
    return regions


def strip_answers(source: str, where: str = "cell") -> str:
    r"""Replace every written-answer region of a markdown cell's source with ``YOUR ANSWER HERE``.

    Examples
    --------
    >>> print(strip_answers("**Q.** Why?\n\n<!-- ### BEGIN SOLUTION -->\nBecause $k > 0$.\n<!-- ### END SOLUTION -->"))
    **Q.** Why?
    <BLANKLINE>
    YOUR ANSWER HERE
    <BLANKLINE>
    >>> strip_answers("### BEGIN SOLUTION\nx\n### END SOLUTION\n")
    'YOUR ANSWER HERE\n'
    """
    solution_regions(source, where)  # raises on unpaired markers
    out, inside = [], False
    for line in source.splitlines(keepends=True):
        marker = _marker(line)
        if marker == BEGIN:
            inside = True
            out.append(ANSWER_STUB + "\n")
        elif marker == END:
            inside = False
        elif not inside:
            out.append(line)
    return "".join(out)


def nbgrader_markers(source: str) -> str:
    r"""A markdown cell's source with the HTML-comment markers in nbgrader's plain form.

    Examples
    --------
    >>> nbgrader_markers("Q\n<!-- ### BEGIN SOLUTION -->\nA\n<!--### END SOLUTION-->")
    'Q\n### BEGIN SOLUTION\nA\n### END SOLUTION'
    """
    return "".join(_marker(line) + line[len(line.rstrip("\r\n")):] if _marker(line) else line
                   for line in source.splitlines(keepends=True))


def is_instructor_only(cell) -> bool:
    """Whether a cell (a notebook node or dict) answers an exercise: tagged ``answers:<exercise>`` (or the
    older ``instructor-only``). Only such cells are left out of a student copy."""
    tags = cell.get("metadata", {}).get("tags", [])
    return INSTRUCTOR_ONLY in tags or any(str(t).startswith("answers:") for t in tags)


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
    r"""Student version of a notebook node (a copy): stubs in place of solutions and written
    answers, instructor-only cells dropped, no outputs.

    Examples
    --------
    >>> import nbformat
    >>> v4 = nbformat.v4
    >>> nb = v4.new_notebook(cells=[v4.new_markdown_cell("Why?\n<!-- ### BEGIN SOLUTION -->\nBecause.\n<!-- ### END SOLUTION -->"),
    ...                             v4.new_code_cell("print(answer())", metadata={"tags": ["instructor-only"]}),
    ...                             v4.new_code_cell("x = 1")])
    >>> [c.source for c in student_notebook(nb).cells]
    ['Why?\nYOUR ANSWER HERE', 'x = 1']
    """
    import copy

    nb = copy.deepcopy(nb)
    kept = []
    for index, cell in enumerate(nb.cells):
        where = f"{name}, cell {index}"
        if cell.cell_type == "markdown":
            cell.source = strip_answers(cell.source, where).rstrip("\n")
        elif cell.cell_type != "code":
            if any(_marker(line) for line in cell.source.splitlines()):
                raise ReleaseError(f"{where}: solution marker in a {cell.cell_type} cell (only code and markdown cells may hold solutions)")
        if is_instructor_only(cell):
            continue
        kept.append(cell)
        if cell.cell_type != "code":
            continue
        cell.source = strip_solutions(cell.source, where).rstrip("\n")
        cell.outputs = []
        cell.execution_count = None
        cell.metadata.pop("execution", None)
    nb.cells = kept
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
