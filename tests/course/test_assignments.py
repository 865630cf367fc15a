"""nbgrader round trip on a fresh gradebook (gradelib.course.assignments): release, four submissions,
autograde, export, feedback; scores asserted per exercise.

Lesson 01 is the assignment (two knowledge checks and two coded exercises; it runs in seconds, so
the round trip stays within about a minute of the suite). The submissions: the reference answers,
answers in the homework starter's style (`tests/starter_answers.py`), the untouched student copy, a broken copy that crashes in one exercise and hangs in another, and a
mutant (`f x p` for `p x f` in 3-D only) whose mark must equal what the in-notebook check itself scores.
"""

import copy
import csv
import json
import shutil
from pathlib import Path

import pytest

from gradelib.course import assignments

from gradelib import checks

ROOT = Path(__file__).resolve().parents[2]
LESSON = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"
AID = LESSON.stem
WRENCH = "01-check_wrench"
CONES = "01-check_cone_edges"
QUIZZES = ["01-selfcheck-01_1", "01-selfcheck-01_2"]  # self-checks: locked, counted for no points


def _with_answer(nb: dict, defines: str, source: str) -> dict:
    nb = copy.deepcopy(nb)
    cells = [c for c in nb["cells"] if c["cell_type"] == "code" and "".join(c["source"]).startswith(f"def {defines}(")]
    assert len(cells) == 1, defines
    cells[0]["source"] = source
    return nb


def mutant_wrench(f, p):
    import numpy as np

    f, p = np.asarray(f, float), np.asarray(p, float)
    if f.size == 2:  # planar: right
        return np.array([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    return np.concatenate([f, np.cross(f, p)])  # spatial: f x p, the torque's sign flipped


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("course")
    student_dir = root / "student-copies"
    [released] = assignments.release([LESSON], root=root, student_dir=student_dir)
    source = json.loads((root / "source" / AID / f"{AID}.ipynb").read_text())
    assignments.write_course([LESSON], root=root, timeout=10)  # a hanging cell is interrupted after 10 s (the slowest lesson-01 cell: 4 s at load 9 on 2 cores)
    student = json.loads(released.read_text())
    subs = root / "submissions"
    reference = source
    broken = _with_answer(source, "my_wrench", "raise RuntimeError('a crash in the wrench exercise')")
    broken = _with_answer(broken, "my_cone_edges", "while True:\n    pass")
    import inspect
    mutant = _with_answer(source, "my_wrench", inspect.getsource(mutant_wrench).replace("mutant_wrench", "my_wrench"))
    import starter_answers as sa
    starter = _with_answer(source, "my_wrench", inspect.getsource(sa.wrench_loop).replace("def wrench_loop(", "def my_wrench("))
    starter = _with_answer(starter, "my_cone_edges", inspect.getsource(sa.cone_edges_rotated).replace("def cone_edges_rotated(", "def my_cone_edges("))
    for name, nb in {"reference": reference, "starter": starter, "untouched": student, "broken": broken, "mutant": mutant}.items():
        (subs / name).mkdir(parents=True)
        (subs / name / f"{AID}.ipynb").write_text(json.dumps(nb))
    out = assignments.grade(subs, out=root / "scores.csv", root=root)
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    return root, {(r["student"], r["exercise"]): (float(r["score"]), float(r["max_score"])) for r in rows}


def test_student_copy_has_stubs_and_locked_tests(graded):
    root, _ = graded
    nb = json.loads((root / "release" / AID / f"{AID}.ipynb").read_text())
    sources = ["".join(c["source"]) for c in nb["cells"]]
    assert sum("raise NotImplementedError()" in s for s in sources) == 4
    assert not any("### BEGIN SOLUTION" in s for s in sources)
    tests = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade") and c["cell_type"] == "code"]
    assert {c["metadata"]["nbgrader"]["grade_id"] for c in tests} == {WRENCH, CONES}
    selfchecks = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade_id") in QUIZZES]
    assert len(selfchecks) == 2 and not any(c["metadata"]["nbgrader"]["grade"] for c in selfchecks)
    assert not any("HIDDEN TESTS" in "".join(c["source"]) for c in nb["cells"])  # removed from the release
    assert all(c["metadata"]["nbgrader"]["locked"] and "checksum" in c["metadata"]["nbgrader"] for c in tests)
    written = [c for c in nb["cells"] if c["cell_type"] == "markdown" and c["metadata"].get("nbgrader", {}).get("grade")]
    assert written and all(c["metadata"]["nbgrader"]["solution"] and "YOUR ANSWER HERE" in "".join(c["source"]) for c in written)


def test_the_in_memory_copy_is_nbgraders_release_byte_for_byte(graded):
    """``student_notebook`` (what the execution tests run) is ``generate_assignment``'s copy, not a second release."""
    import nbformat

    root, _ = graded
    released = nbformat.read(root / "release" / AID / f"{AID}.ipynb", as_version=4)
    mine = assignments.student_notebook(nbformat.read(LESSON, as_version=4), AID[:2], LESSON.name)
    assert nbformat.writes(mine) == nbformat.writes(released)


def test_scores_per_exercise(graded):
    _, scores = graded
    full_wrench, full_cones = scores[("reference", WRENCH)][1], scores[("reference", CONES)][1]
    assert full_wrench > len(checks.ALL_CASES["check_wrench"]()) and full_cones > len(checks.ALL_CASES["check_cone_edges"]())  # hidden cases count
    assert not any(q in key for key in scores for q in QUIZZES)
    for who in ("reference", "starter"):
        assert scores[(who, WRENCH)] == (full_wrench, full_wrench) and scores[(who, CONES)] == (full_cones, full_cones), who
    assert scores[("untouched", WRENCH)] == (0, full_wrench) and scores[("untouched", CONES)] == (0, full_cones)
    assert scores[("broken", WRENCH)] == (0, full_wrench)  # crashed
    assert scores[("broken", CONES)] == (0, full_cones)  # hung, interrupted
    import instructor.hidden
    from gradelib.checks import framework

    instructor.hidden.register_all()
    try:
        own = checks.check_wrench(mutant_wrench).score  # the check with the hidden cases, in this process: an independent count
    finally:
        framework.clear_hidden()
    assert 0 < own < full_wrench and scores[("mutant", WRENCH)] == (own, full_wrench)
    assert scores[("mutant", CONES)] == (full_cones, full_cones)


def test_export_and_feedback_written(graded):
    root, _ = graded
    with open(root / "grades.csv") as fh:
        exported = {r["student_id"]: float(r["score"]) for r in csv.DictReader(fh)}
    assert exported["reference"] > exported["mutant"] > exported["broken"] == exported["untouched"] == 0  # self-checks count for nothing
    assert exported["starter"] == exported["reference"]
    for name in ("reference", "starter", "untouched", "broken", "mutant"):
        assert (root / "feedback" / name / AID / f"{AID}.html").is_file()


def test_unknown_assignment_is_reported_not_fatal(tmp_path, graded):
    root, _ = graded
    (tmp_path / "alice").mkdir()
    (tmp_path / "bob").mkdir()
    shutil.copy(LESSON, tmp_path / "alice" / "99_nothing.ipynb")
    shutil.copy(LESSON, tmp_path / "bob" / "01_wrenches_and_friction_cones (2).ipynb")
    found, problems = assignments.collect(tmp_path, root)
    assert found == {AID: ["bob"]}
    assert [(who, "no released lesson" in why) for who, _, why in problems] == [("alice", True)]
    (tmp_path / "bob" / "01_wrenches_and_friction_cones (2).ipynb").unlink()
    with pytest.raises(ValueError, match="no submissions"):
        assignments.collect(tmp_path, root)


def test_prose_naming_the_markers_is_not_read_as_a_region():
    """Lesson 00 names `### BEGIN SOLUTION` in its prose; nbgrader reads any line holding the words
    as a marker, so the source notebook must not hold them outside real regions."""
    import nbformat

    nb = assignments.nbgrader_notebook(nbformat.read(ROOT / "notebooks" / "00_course_map.ipynb", as_version=4), "00")
    for cell in nb.cells:
        if not cell.metadata.get("nbgrader", {}).get("solution"):
            assert "BEGIN SOLUTION" not in cell.source and "END SOLUTION" not in cell.source
    assert any("BEGIN\u00a0SOLUTION" in c.source for c in nb.cells)  # still shown to the reader


def test_nbgrader_failure_raises_with_its_log(tmp_path):
    """nbgrader runs in this process (its Python API): a failed command raises, naming it and quoting nbgrader's log."""
    assignments.write_course([LESSON], root=tmp_path)
    with assignments._tools_on_path(), pytest.raises(RuntimeError, match="nbgrader generate_assignment 99_missing failed") as err:
        assignments._checked(assignments._api(tmp_path).generate_assignment("99_missing"), "generate_assignment 99_missing")
    assert "No notebooks were matched" in str(err.value)
