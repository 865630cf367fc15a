"""The grader: a folder of submissions in, per-exercise scores out, crashes and hangs contained."""

import csv

import nbformat
import pytest

from gradelib.course import lessons
from gradelib.grade import expected_exercises, grade_folder
from gradelib.release import student_notebook

LESSON = [p for p in lessons() if p.name.startswith("01_")][0]


def _with_cell_replaced(nb, marker, new_source):
    nb = nbformat.from_dict(nb)
    for cell in nb.cells:
        if cell.cell_type == "code" and marker in cell.source:
            cell.source = new_source
            return nb
    raise AssertionError(marker)


def test_expected_exercises_from_reference():
    expected = expected_exercises("01_")
    assert expected["check_wrench"] == 5 and expected["check_cone_edges"] == 5
    assert expected["quiz 01.1"] == 1


def test_grade_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADELIB_FAST", "1")
    reference = nbformat.read(LESSON, as_version=4)
    sub = tmp_path / "submissions"
    sub.mkdir()
    nbformat.write(reference, sub / "01_alice.ipynb")
    nbformat.write(student_notebook(reference), sub / "01_bob.ipynb")
    broken = _with_cell_replaced(reference, "def my_wrench", "def my_wrench(f, p):\n    return [0.0, 0.0, 0.0]")
    nbformat.write(broken, sub / "01_carol.ipynb")
    crash = _with_cell_replaced(reference, "def my_wrench", "import sys\nraise SystemExit('crash')")
    nbformat.write(crash, sub / "01_dave.ipynb")
    hang = _with_cell_replaced(reference, "def my_cone_edges", "import time\nwhile True:\n    time.sleep(0.1)")
    nbformat.write(hang, sub / "01_abe.ipynb")  # sorted first: the others are graded while it hangs
    (sub / "notes.txt").write_text("not a notebook")
    # two at a time: each kernel writes its scores to its own file (a mix-up would move scores between rows)
    out = grade_folder(sub, cell_timeout=20, workers=2)
    rows = list(csv.DictReader(open(out)))
    by = {(r["notebook"], r["exercise"]): r for r in rows}
    assert by["01_alice.ipynb", "check_wrench"]["score"] == "5" and by["01_alice.ipynb", "check_cone_edges"]["score"] == "5"
    assert by["01_alice.ipynb", "quiz 01.2"]["score"] == "1"
    assert all(by["01_bob.ipynb", e]["score"] == "0" for e in ("check_wrench", "check_cone_edges", "quiz 01.1"))
    assert by["01_carol.ipynb", "check_wrench"]["score"] == "0" and by["01_carol.ipynb", "check_cone_edges"]["score"] == "5"
    # the crash in the exercise cell leaves my_wrench undefined: its check errors, the rest is graded
    assert by["01_dave.ipynb", "check_wrench"]["score"] == "0" and by["01_dave.ipynb", "check_cone_edges"]["score"] == "5"
    # the hanging cell is interrupted; my_cone_edges never defined, the wrench exercise still counts
    assert by["01_abe.ipynb", "check_wrench"]["score"] == "5" and by["01_abe.ipynb", "check_cone_edges"]["score"] == "0"
    assert {r["total"] for r in rows if r["exercise"] == "check_wrench"} == {"5"}
    # rows in the order of the sorted paths, whichever submission finished first
    assert [r["notebook"] for r in rows if r["exercise"] == "check_wrench"] == [
        "01_abe.ipynb", "01_alice.ipynb", "01_bob.ipynb", "01_carol.ipynb", "01_dave.ipynb"]


@pytest.mark.parametrize("workers", [0, 1.5, True, "2"])
def test_grade_folder_refuses_bad_workers(tmp_path, workers):
    with pytest.raises((TypeError, ValueError), match="workers"):
        grade_folder(tmp_path, workers=workers)
