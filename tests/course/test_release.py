"""The student copy (nbgrader's, :func:`gradelib.course.assignments.student_notebook`): stubs in place of
solutions and written answers, answer cells dropped, markers checked, and every copy runs cleanly."""

import json

import nbformat
import pytest
from test_student_copies import assert_no_written_answer

from gradelib.course.assignments import student_notebook
from gradelib.course.build import execute, lessons
from gradelib.course.markers import ReleaseError, is_instructor_only, nbgrader_markers, solution_regions, strip_answers


def test_strip_keeps_indentation_and_surroundings():
    src = "x = 1\ndef f():\n    ### BEGIN SOLUTION\n    return 2\n    ### END SOLUTION\ny = 2\n"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(src)])
    assert student_notebook(nb, "07").cells[0].source == "x = 1\ndef f():\n    # YOUR CODE HERE\n    raise NotImplementedError()\ny = 2"


@pytest.mark.parametrize("src, match", [
    ("### BEGIN SOLUTION\nx = 1\n", "without '### END SOLUTION'"),
    ("x = 1\n### END SOLUTION\n", "without '### BEGIN SOLUTION'"),
    ("### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION\n", "inside an open solution region"),
])
def test_unpaired_markers_name_the_cell(src, match):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("a = 1"), nbformat.v4.new_code_cell(src)])
    with pytest.raises(ReleaseError, match=match) as err:
        student_notebook(nb, "07", "07_demo.ipynb")
    assert "07_demo.ipynb, cell 1" in str(err.value)


def test_marker_in_raw_cell_is_an_error():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_raw_cell("### BEGIN SOLUTION\nanswer\n### END SOLUTION")])
    with pytest.raises(ReleaseError, match="demo.ipynb, cell 0: solution marker in a raw cell"):
        student_notebook(nb, "99", "demo.ipynb")


@pytest.mark.parametrize("begin, end", [("### BEGIN SOLUTION", "### END SOLUTION"),
                                        ("<!-- ### BEGIN SOLUTION -->", "<!-- ### END SOLUTION -->"),
                                        ("<!--### BEGIN SOLUTION-->", "  <!--   ### END SOLUTION -->")])
def test_written_answer_in_markdown_becomes_your_answer_here(begin, end):
    src = f"**Q.** Which subsets?\n\n{begin}\nThe subsets {{1, 2, 3, 4}} and $\\mu = c/h$.\n{end}\n\nNext."
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(src)])
    out = student_notebook(nb, "99", "demo.ipynb").cells[0].source
    assert out == "**Q.** Which subsets?\n\nYOUR ANSWER HERE\n\nNext."
    assert nb.cells[0].source == src  # the instructor copy is not modified


@pytest.mark.parametrize("src, match", [
    ("Q\n<!-- ### BEGIN SOLUTION -->\nA\n", "without '### END SOLUTION'"),
    ("Q\n<!-- ### END SOLUTION -->\n", "without '### BEGIN SOLUTION'"),
])
def test_unpaired_markdown_markers_name_the_cell(src, match):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("a"), nbformat.v4.new_markdown_cell(src)])
    with pytest.raises(ReleaseError, match=match) as err:
        student_notebook(nb, "07", "07_demo.ipynb")
    assert "07_demo.ipynb, cell 1" in str(err.value)


def test_instructor_only_cells_are_dropped():
    v4 = nbformat.v4
    nb = v4.new_notebook(cells=[v4.new_code_cell("a = 1"), v4.new_code_cell("print(secret)", metadata={"tags": ["instructor-only"]}),
                                v4.new_markdown_cell("verdicts", metadata={"tags": ["instructor-only", "x"]}), v4.new_code_cell("b = 2")])
    assert [c.source for c in student_notebook(nb, "99").cells] == ["a = 1", "b = 2"]
    assert len(nb.cells) == 4


def test_nbgrader_markers_round_trip():
    src = "Q\n<!-- ### BEGIN SOLUTION -->\nA\n<!-- ### END SOLUTION -->\n"
    assert nbgrader_markers(src) == "Q\n### BEGIN SOLUTION\nA\n### END SOLUTION\n"
    assert strip_answers(nbgrader_markers(src)) == strip_answers(src) == "Q\nYOUR ANSWER HERE\n"
    assert solution_regions(src) == ["A\n"]


@pytest.mark.parametrize("path", lessons(), ids=lambda p: p.stem)
def test_student_copy_of_every_lesson(path):
    ref = nbformat.read(path, as_version=4)
    stu = student_notebook(ref, path.stem[:2], path.name)
    kept = [c for c in ref.cells if not is_instructor_only(c)]
    assert len(stu.cells) >= len(kept)  # nbgrader's copy splits a check cell into the answer and the locked test
    for sc in stu.cells:
        if sc.cell_type == "code":
            assert "### BEGIN SOLUTION" not in sc.source and "### END SOLUTION" not in sc.source
            assert "HIDDEN TESTS" not in sc.source and "HIDDEN_CASES" not in sc.source
            assert sc.outputs == [] and sc.execution_count is None
        else:  # lesson 00 names the markers in prose: only marker lines count
            assert solution_regions(sc.source) == [] and "<!-- ### BEGIN" not in sc.source
    regions = sum(len(solution_regions(c.source)) for c in kept if c.cell_type == "markdown")
    assert sum(c.source.count("YOUR ANSWER HERE") for c in stu.cells if c.cell_type == "markdown") == regions
    solutions = sum(c.source.count("### BEGIN SOLUTION") for c in kept if c.cell_type == "code")
    assert sum(c.source.count("raise NotImplementedError()") for c in stu.cells if c.cell_type == "code") == solutions
    kept_markdown = [c.source for c in kept if c.cell_type == "markdown" and not solution_regions(c.source)]
    stu_markdown = [c.source for c in stu.cells if c.cell_type == "markdown" and "YOUR ANSWER HERE" not in c.source]
    assert [s.replace("\u00a0", " ") for s in stu_markdown] == kept_markdown  # nbgrader's no-break space in marker names


@pytest.mark.parametrize("path", [p for p in lessons() if p.stem != "00_course_map"], ids=lambda p: p.stem)
def test_student_notebook_runs_with_every_check_not_attempted(path, tmp_path, monkeypatch):
    nb = student_notebook(nbformat.read(path, as_version=4), path.stem[:2], path.name)
    monkeypatch.setenv("GRADELIB_FAST", "1")
    monkeypatch.setenv("GRADELIB_SMOKE", "1")  # outputs are not compared here: lesson 05 trains 2 epochs
    # (monkeypatch restores the environment: nbval kernels started later must not inherit SMOKE)
    # the course's client (gradelib.widgets.notebook_client): nbclient's own once slept 600 s through lesson 04's
    # widget cell's reply (issue 28); widget cells fail after 120 s, other cells after 600 s
    nb = execute(path, timeout=600, nb=nb)
    # the same run proves that no written answer leaked (helpers in tests/course/test_student_copies.py)
    assert_no_written_answer(nbformat.read(path, as_version=4), nb, path.name)
    check_outputs = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        assert all(o.get("output_type") != "error" for o in cell.outputs), cell.source[:80]
        if "checks.check_" in cell.source or "checks.quiz(" in cell.source:
            text = "".join(o.get("text", "") + o.get("data", {}).get("text/plain", "") for o in cell.outputs)
            check_outputs.append(text)
    assert check_outputs
    for text in check_outputs:
        assert "not attempted" in text and "score 0/" in text
