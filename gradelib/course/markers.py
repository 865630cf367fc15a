"""Solution and answer markers of the lessons, and the cell tags a student copy leaves out.

The committed lesson is the instructor copy. :mod:`gradelib.course.assignments` turns it into an nbgrader
source notebook and lets nbgrader make the student copy (the course's one release path); this module
holds the rules both read:

* **code solutions**: in a code cell, each region from ``### BEGIN SOLUTION`` to ``### END SOLUTION``
  (nbgrader's ``ClearSolutions`` makes it ``# YOUR CODE HERE`` / ``raise NotImplementedError()``);
* **written answers**: in a markdown cell, each region between two marker lines becomes the line
  ``YOUR ANSWER HERE``; the text around it (the question) stays. A marker line is either nbgrader's
  plain ``### BEGIN SOLUTION`` / ``### END SOLUTION`` or the same inside an HTML comment,
  ``<!-- ### BEGIN SOLUTION -->``; the lessons use the comment form, which renders as nothing in the
  instructor copy. nbgrader 0.9 takes any line containing ``BEGIN SOLUTION`` as a marker, so it reads
  both; :func:`solution_regions` tells a marker line from prose that merely names the markers (lesson
  00 does, in code spans);
* **cells that answer an exercise**: tagged ``answers:<exercise>`` (or ``instructor-only``), dropped.

A marker without its partner, or a marker in a raw cell, is a :class:`ReleaseError` naming the notebook
and the cell. Taught in lesson 00 (the student workflow).
"""

from __future__ import annotations

import re


__all__ = ["ReleaseError", "strip_answers", "solution_regions", "nbgrader_markers", "is_instructor_only", "check_code_markers",
           "check_raw_cell", "INSTRUCTOR_ONLY", "CODE_STUB", "ANSWER_STUB"]

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"
INSTRUCTOR_ONLY = "instructor-only"
"""Cell tag of cells dropped from the student copy."""
CODE_STUB = "# YOUR CODE HERE\nraise NotImplementedError()"
"""What a code solution region becomes in the student copy (nbgrader's stub, at the region's indentation)."""
ANSWER_STUB = "YOUR ANSWER HERE"
"""What a written-answer region of a markdown cell becomes in the student copy (nbgrader's text)."""

_COMMENT = re.compile(r"^<!--\s*(### (?:BEGIN|END) SOLUTION)\s*-->$")


class ReleaseError(ValueError):
    """A solution marker is unpaired or in a raw cell."""


def _marker(line: str) -> str | None:
    """``BEGIN``, ``END`` or ``None`` for one line of a markdown cell (plain or HTML-comment form)."""
    stripped = line.strip()
    match = _COMMENT.match(stripped)
    return _plain_marker(match.group(1) if match else stripped)


def _plain_marker(line: str) -> str | None:
    """``BEGIN``, ``END`` or ``None`` for one line of a code cell (nbgrader's plain form only)."""
    stripped = line.strip()
    return stripped if stripped in (BEGIN, END) else None


def _regions(source: str, where: str, marker_of) -> list[str]:
    """The regions between paired marker lines (``marker_of(line)``: BEGIN, END or None); :class:`ReleaseError`
    naming ``where`` and the line for a nested or unpaired marker."""
    regions, current = [], None
    for number, line in enumerate(source.splitlines(keepends=True), start=1):
        marker = marker_of(line)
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


def solution_regions(source: str, where: str = "cell") -> list[str]:
    r"""The texts of the written-answer regions of a markdown cell's source (markers excluded).

    Examples
    --------
    >>> solution_regions("Why?\n<!-- ### BEGIN SOLUTION -->\nBecause.\n<!-- ### END SOLUTION -->\n")
    ['Because.\n']
    """
    return _regions(source, where, _marker)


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


def check_code_markers(source: str, where: str = "cell") -> bool:
    r"""Whether a code cell's source holds a solution region; :class:`ReleaseError` naming ``where`` and the
    line when a marker is unpaired or nested (nbgrader's ``ClearSolutions`` would fail without saying where).

    Examples
    --------
    >>> check_code_markers("def f(x):\n    ### BEGIN SOLUTION\n    return 2 * x\n    ### END SOLUTION\n")
    True
    >>> check_code_markers("x = 1")
    False
    """
    return bool(_regions(source, where, _plain_marker))  # in code only nbgrader's plain form is a marker


def check_raw_cell(source: str, where: str = "cell") -> None:
    """:class:`ReleaseError` when a raw cell holds a solution marker (only code and markdown cells may)."""
    if any(_marker(line) for line in source.splitlines()):
        raise ReleaseError(f"{where}: solution marker in a raw cell (only code and markdown cells may hold solutions)")
