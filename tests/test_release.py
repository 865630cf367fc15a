"""The student release: stubs in place of solutions, and the student notebooks run cleanly."""

import json

import nbformat
import pytest
from nbclient import NotebookClient

from gradelib.course import lessons
from gradelib.release import ReleaseError, release, strip_solutions, student_notebook


def test_strip_keeps_indentation_and_surroundings():
    src = "x = 1\ndef f():\n    ### BEGIN SOLUTION\n    return 2\n    ### END SOLUTION\ny = 2\n"
    assert strip_solutions(src) == "x = 1\ndef f():\n    # YOUR CODE HERE\n    raise NotImplementedError()\ny = 2\n"


@pytest.mark.parametrize("src, match", [
    ("### BEGIN SOLUTION\nx = 1\n", "without '### END SOLUTION'"),
    ("x = 1\n### END SOLUTION\n", "without '### BEGIN SOLUTION'"),
    ("### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION\n", "inside an open solution region"),
])
def test_unpaired_markers_name_the_cell(src, match):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("a = 1"), nbformat.v4.new_code_cell(src)])
    with pytest.raises(ReleaseError, match=match) as err:
        student_notebook(nb, "07_demo.ipynb")
    assert "07_demo.ipynb, cell 1" in str(err.value)


def test_marker_in_markdown_cell_is_an_error():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("### BEGIN SOLUTION\nanswer\n### END SOLUTION")])
    with pytest.raises(ReleaseError, match="demo.ipynb, cell 0: solution marker in a markdown cell"):
        student_notebook(nb, "demo.ipynb")


def test_release_of_every_lesson(tmp_path):
    written = release(out_dir=tmp_path)
    assert [p.name for p in written] == [p.name for p in lessons()]
    for ref_path, stu_path in zip(lessons(), written):
        ref, stu = json.loads(ref_path.read_text()), json.loads(stu_path.read_text())
        assert len(ref["cells"]) == len(stu["cells"])
        for rc, sc in zip(ref["cells"], stu["cells"]):
            rsrc, ssrc = "".join(rc["source"]), "".join(sc["source"])
            if sc["cell_type"] == "code":
                assert "### BEGIN SOLUTION" not in ssrc and "### END SOLUTION" not in ssrc
                assert sc["outputs"] == [] and sc["execution_count"] is None
            if "### BEGIN SOLUTION" in rsrc:
                assert "raise NotImplementedError()" in ssrc
            else:
                assert rsrc.rstrip("\n") == ssrc.rstrip("\n")


@pytest.mark.parametrize("path", [p for p in lessons() if p.stem != "00_course_map"], ids=lambda p: p.stem)
def test_student_notebook_runs_with_every_check_not_attempted(path, tmp_path, monkeypatch):
    nb = student_notebook(nbformat.read(path, as_version=4), path.name)
    monkeypatch.setenv("GRADELIB_FAST", "1")
    monkeypatch.setenv("GRADELIB_SMOKE", "1")  # outputs are not compared here: lesson 05 trains 2 epochs
    # (monkeypatch restores the environment: nbval kernels started later must not inherit SMOKE)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    check_outputs = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        assert all(o.get("output_type") != "error" for o in cell.outputs), cell.source[:80]
        if "checks.check_" in cell.source or "checks.quiz(" in cell.source:
            text = "".join(o.get("data", {}).get("text/plain", "") for o in cell.outputs)
            check_outputs.append(text)
    assert check_outputs
    for text in check_outputs:
        assert "not attempted" in text and "score 0/" in text
