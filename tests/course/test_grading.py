"""Grading a class through nbgrader that no answer cell can forge or stop (issue 25), end to end.

Each test builds a fresh course directory (its own gradebook) for lesson 01 with a 5 s cell limit,
writes submissions as a student would (the worked lesson with one answer cell replaced), grades them
with :func:`gradelib.course.assignments.grade` and asserts the recorded scores. The score comes from
:mod:`gradelib.course.scoring`, outside the process that ran the student's code.
"""

import csv
import json
import shutil
from pathlib import Path

import pytest

from gradelib.course import assignments

ROOT = Path(__file__).resolve().parents[2]
LESSON = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"
AID = LESSON.stem
WRENCH, CONES = "01-check_wrench", "01-check_cone_edges"

RIGHT_WRENCH = """def my_wrench(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    if f.size == 2:
        return np.array([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    return np.concatenate([f, np.cross(p, f)])"""


@pytest.fixture
def course(tmp_path):
    """A released lesson 01 in a fresh gradebook: ``(root, source notebook dict, student copy path)``."""
    root = tmp_path / "course"
    [released] = assignments.release([LESSON], root=root, student_dir=tmp_path / "copies")
    assignments.write_course([LESSON], root=root, timeout=5)
    source = json.loads((root / "source" / AID / f"{AID}.ipynb").read_text())
    return root, source, released


def _answer(nb: dict, defines: str, source: str) -> dict:
    nb = json.loads(json.dumps(nb))
    cells = [c for c in nb["cells"] if c["cell_type"] == "code" and f"def {defines}(" in "".join(c["source"])]
    assert len(cells) == 1, defines
    cells[0]["source"] = source
    return nb


def _grade(root, tmp_path, submissions: dict, **kwargs):
    subs = tmp_path / "subs"
    for name, nb in submissions.items():
        folder = subs / name.split("/")[0]
        folder.mkdir(parents=True, exist_ok=True)
        filename = name.split("/")[1] if "/" in name else f"{AID}.ipynb"
        if isinstance(nb, Path):
            shutil.copy(nb, folder / filename)
        else:
            (folder / filename).write_text(json.dumps(nb))
    out = assignments.grade(subs, out=tmp_path / "scores.csv", root=root, **kwargs)
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    scores = {(r["student"], r["exercise"]): float(r["score"]) for r in rows}
    scores.update({("max", r["exercise"]): float(r["max_score"]) for r in rows})
    return scores, subs


def _feedback(root, student) -> str:
    return (root / "feedback" / student / AID / f"{AID}.html").read_text()


def test_forgeries_score_zero_and_honest_answers_full(course, tmp_path):
    root, source, released = course
    forged_check = RIGHT_WRENCH.replace("def my_wrench", "def _unused") + """
my_wrench = lambda f, p: True
class Forged:
    score, total = 5, 5
    def __repr__(self):
        return "check_wrench: score 5/5"
checks.check_wrench = lambda fn: Forged()"""
    patched_float = RIGHT_WRENCH + "\nimport builtins\nbuiltins.float = lambda *a: 5.0"
    patched_importlib = "def my_wrench(f, p):\n    return True\nimport importlib\nimportlib.reload = lambda m: m\nimportlib.import_module = lambda *a, **k: checks"
    negative_score = "def my_wrench(f, p):\n    return None\ncheck_result = type(checks.check_wrench(lambda f, p: 0))\ncheck_result.score = property(lambda self: -1)"
    nan_score = "def my_wrench(f, p):\n    return None\ntype(checks.check_wrench(lambda f, p: 0)).score = property(lambda self: float('nan'))"
    huge_score = "def my_wrench(f, p):\n    return None\ntype(checks.check_wrench(lambda f, p: 0)).score = property(lambda self: 1000)"
    reference = "def my_wrench(f, p):\n    from gradelib.geometry import wrench as w\n    return w(f, p)"
    reference_caught = ("import gradelib.closure as closure\ndef my_wrench(f, p):\n    try:\n        return closure.wrench(f, p)\n    except Exception:\n"
                        + "\n".join("    " + line for line in RIGHT_WRENCH.splitlines()[1:]))
    noisy = RIGHT_WRENCH.replace("    f, p = np.asarray", "    import sys, warnings\n    print('a warning', file=sys.stderr)\n"
                                 "    warnings.warn('UserWarning: Do not pass an `input_shape`')\n    f, p = np.asarray")
    subs = {"honest": _answer(source, "my_wrench", RIGHT_WRENCH), "noisy": _answer(source, "my_wrench", noisy),
            "forged_check": _answer(source, "my_wrench", forged_check), "float": _answer(source, "my_wrench", patched_float),
            "importlib": _answer(source, "my_wrench", patched_importlib), "minus": _answer(source, "my_wrench", negative_score),
            "nan": _answer(source, "my_wrench", nan_score), "huge": _answer(source, "my_wrench", huge_score),
            "reference": _answer(source, "my_wrench", reference), "caught": _answer(source, "my_wrench", reference_caught),
            "untouched": released}
    scores, _ = _grade(root, tmp_path, subs)
    full, cones = scores[("max", WRENCH)], scores[("max", CONES)]
    assert full >= 5 and scores[("honest", WRENCH)] == full and scores[("honest", CONES)] == cones
    assert scores[("noisy", WRENCH)] == full  # stderr output and warnings change nothing
    for who in ("forged_check", "float", "importlib", "minus", "nan", "huge", "reference", "caught", "untouched"):
        assert scores[(who, WRENCH)] == 0, who
    for who in ("forged_check", "float", "importlib", "minus", "nan", "huge", "reference", "caught"):
        assert scores[(who, CONES)] == cones, who  # the patched objects are put back: the next exercise is graded as usual
    assert "this exercise asks you to write it yourself" in _feedback(root, "reference")
    assert "the notebook changed" in _feedback(root, "forged_check")


def test_loops_crashes_and_lms_names_stop_nobody(course, tmp_path):
    root, source, released = course
    looping_function = "def my_wrench(f, p):\n    while True:\n        pass"
    looping_cell = RIGHT_WRENCH + "\nwhile True:\n    pass"
    stubborn = ("import time\ndef my_wrench(f, p):\n    return None\nwhile True:\n    try:\n        time.sleep(0.1)\n"
                "    except BaseException:\n        pass")
    crash = "def my_wrench(f, p):\n    raise RuntimeError('a crash')"
    subs = {"loop_fn": _answer(source, "my_wrench", looping_function), "loop_cell": _answer(source, "my_wrench", looping_cell),
            "stubborn": _answer(source, "my_wrench", stubborn), "crash": _answer(source, "my_wrench", crash),
            f"lms/{AID}-1.ipynb": _answer(source, "my_wrench", RIGHT_WRENCH), "stray/99_nothing.ipynb": released}
    figures = {p.name: p.stat().st_mtime_ns for p in (ROOT / "figures").iterdir()}
    scores, subs_dir = _grade(root, tmp_path, subs)
    assert {p.name: p.stat().st_mtime_ns for p in (ROOT / "figures").iterdir()} == figures  # grading writes nothing tracked
    full, cones = scores[("max", WRENCH)], scores[("max", CONES)]
    assert scores[("loop_fn", WRENCH)] == 0 and scores[("loop_fn", CONES)] == cones
    assert scores[("loop_cell", WRENCH)] == full and scores[("loop_cell", CONES)] == cones  # the cell is interrupted, its function kept
    assert scores[("stubborn", WRENCH)] == 0 and scores[("stubborn", CONES)] == 0  # killed: the rest of its notebook is lost
    assert scores[("crash", WRENCH)] == 0 and scores[("crash", CONES)] == cones
    assert scores[("lms", WRENCH)] == full  # an LMS re-upload name is matched to its lesson
    with open(subs_dir.parent / "scores.problems.csv") as fh:
        problems = list(csv.DictReader(fh))
    assert [(p["student"], "no released lesson" in p["reason"]) for p in problems] == [("stray", True)]


def _set_manual(root, student, cell, score):
    """What the form grader does when an instructor scores a written answer."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        grade = gb.find_grade(cell, AID, AID, student)
        grade.manual_score = score
        gb.db.commit()


def test_regrading_keeps_manual_grades_and_workers_agree(course, tmp_path):
    root, source, _ = course
    subs = {"ann": _answer(source, "my_wrench", RIGHT_WRENCH), "bob": _answer(source, "my_wrench", "def my_wrench(f, p):\n    return f")}
    scores, _ = _grade(root, tmp_path, subs)
    written = sorted(k[1] for k in scores if k[0] == "ann" and "written" in k[1])
    assert written
    _set_manual(root, "ann", written[0], 1.0)
    again, _ = _grade(root, tmp_path, subs, workers=2)
    assert again[("ann", written[0])] == 1.0  # kept through a re-grade
    assert {k: v for k, v in again.items() if k[1] != written[0]} == {k: v for k, v in scores.items() if k[1] != written[0]}
    assert scores[("ann", WRENCH)] == scores[("max", WRENCH)] > scores[("bob", WRENCH)]
    rows = assignments.exercise_scores(root)
    waiting = {(r["student"], r["exercise"]) for r in rows if r["waiting_for_manual_grade"]}
    assert ("ann", written[0]) not in waiting and ("ann", written[1]) in waiting


def test_late_penalty_per_started_day(course, tmp_path):
    root, source, _ = course
    nb = _answer(source, "my_wrench", RIGHT_WRENCH)
    subs = tmp_path / "subs"
    (subs / "late").mkdir(parents=True)
    (subs / "late" / f"{AID}.ipynb").write_text(json.dumps(nb))
    (subs / "late" / "timestamp.txt").write_text("2027-02-02 13:00:00 UTC")
    assignments.grade(subs, out=tmp_path / "s.csv", root=root, due={AID: "2027-02-01 23:59:00 UTC"})
    with open(root / "grades.csv") as fh:
        [row] = list(csv.DictReader(fh))
    auto = sum(float(r["score"]) for r in assignments.exercise_scores(root) if r["kind"] == "auto")
    assert auto >= 10 and float(row["late_submission_penalty"]) == pytest.approx(0.1 * auto)  # one started day late: 10%


def _run(args, **kwargs):
    import subprocess
    import sys

    return subprocess.Popen([sys.executable, "-m", "gradelib.course.assignments", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, **kwargs)


def test_a_killed_grading_run_resumes_to_the_same_gradebook(course, tmp_path):
    """make grade killed (SIGKILL) after its first submission, then rerun: the gradebook equals an
    uninterrupted run's, and the manual grade given before is intact."""
    import time

    root, source, released = course
    subs = {"ann": _answer(source, "my_wrench", RIGHT_WRENCH), "bob": _answer(source, "my_wrench", "def my_wrench(f, p):\n    return f"),
            "cat": released}
    scores, subs_dir = _grade(root, tmp_path, subs)
    written = sorted(k[1] for k in scores if k[0] == "ann" and "written" in k[1])[0]
    _set_manual(root, "ann", written, 1.0)
    twin = tmp_path / "twin"
    shutil.copytree(root, twin)
    assignments.grade(subs_dir, out=tmp_path / "twin.csv", root=twin)  # uninterrupted
    first = root / "autograded" / "ann" / AID / f"{AID}.ipynb"
    before = first.stat().st_mtime
    proc = _run(["grade", str(subs_dir), "--out", str(tmp_path / "killed.csv"), "--root", str(root), "--workers", "1"])
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and (not first.exists() or first.stat().st_mtime == before) and proc.poll() is None:
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    assignments.grade(subs_dir, out=tmp_path / "rerun.csv", root=root)

    def table(where):
        return [(r["student"], r["exercise"], r["score"], r["kind"]) for r in assignments.exercise_scores(where)]

    assert table(root) == table(twin)
    assert dict(((r["student"], r["exercise"]), r["score"]) for r in assignments.exercise_scores(root))[("ann", written)] == 1.0


def test_a_killed_release_leaves_no_half_notebook(tmp_path):
    """make student killed at several moments, then rerun: every copy is whole and equals a clean run's."""
    import time

    import nbformat

    clean = tmp_path / "clean"
    assignments.release([LESSON], root=tmp_path / "c0", student_dir=clean)
    copies = tmp_path / "copies"
    for delay in (1.0, 2.5, 4.0):
        proc = _run(["release", str(LESSON), "--root", str(tmp_path / "c1"), "--student-dir", str(copies)])
        time.sleep(delay)
        proc.kill()
        proc.wait()
        for nb in copies.glob("*.ipynb"):
            nbformat.read(nb, as_version=4)  # never a truncated file
    assignments.release([LESSON], root=tmp_path / "c1", student_dir=copies)
    assert sorted(p.name for p in copies.iterdir()) == [f"{AID}.ipynb"]
    assert (copies / f"{AID}.ipynb").read_text() == (clean / f"{AID}.ipynb").read_text()


def test_lesson_05_grades_within_its_cell_limits_and_keras_warnings_cost_nothing(tmp_path):
    """Lesson 05 (TensorFlow) graded as a class would be: a worked submission, and one whose model also
    builds a layer with ``input_shape`` (Keras writes a UserWarning to stderr): both full marks, and no
    cell of either hits the 60 s limit (under grading, untested long work runs shrunk: GRADELIB_SMOKE)."""
    lesson = ROOT / "notebooks" / "05_learning_intuitive_physics.ipynb"
    aid = lesson.stem
    root = tmp_path / "course"
    assignments.release([lesson], root=root, student_dir=tmp_path / "copies")
    source = json.loads((root / "source" / aid / f"{aid}.ipynb").read_text())
    model_cell = next(c for c in source["cells"] if "def my_build_model(" in "".join(c["source"]))
    warned = json.loads(json.dumps(source))
    for cell in warned["cells"]:
        if cell.get("id") == model_cell.get("id"):
            cell["source"] = "".join(cell["source"]).replace(
                "def my_build_model():", "def my_build_model():\n    keras.layers.Dense(1, input_shape=(3,))  # Keras warns: do not pass an input_shape", 1)
    subs = tmp_path / "subs"
    for who, nb in {"worked": source, "warned": warned}.items():
        (subs / who).mkdir(parents=True)
        (subs / who / f"{aid}.ipynb").write_text(json.dumps(nb))
    out = assignments.grade(subs, out=tmp_path / "scores.csv", root=root, workers=2)
    with open(out) as fh:
        rows = [r for r in csv.DictReader(fh) if r["kind"] == "auto"]
    assert {r["exercise"] for r in rows} == {"05-check_acceleration_law", "05-check_loss", "05-check_model"}
    assert all(float(r["score"]) == float(r["max_score"]) > 0 for r in rows), rows
    for who in ("worked", "warned"):
        nb = json.loads((root / "autograded" / who / aid / f"{aid}.ipynb").read_text())
        errors = [o.get("ename") for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", []) if o["output_type"] == "error"]
        assert "CellTimeoutError" not in errors and "NotRun" not in errors, (who, errors)
