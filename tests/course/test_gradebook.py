"""After autograding (gradelib.course.gradebook): the export's waiting column, the Canvas CSV, feedback after manual
grading, and nbgrader's formgrader served by JupyterLab, end to end through nbgrader on fresh gradebooks."""

import csv
import doctest
import json
import os
import re
import shutil
import socket
import subprocess
import time
import urllib.error
import urllib.request
from pathlib import Path

import nbformat
import pytest

from gradelib.course import assignments, gradebook

ROOT = Path(__file__).resolve().parents[2]
LESSON = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"
AID = LESSON.stem


def _read(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def _set_manual(root, student, cell, score):
    """What the formgrader does when an instructor scores a written answer (its PUT /formgrader/api/grade/<id>)."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        grade = gb.find_grade(cell, AID, AID, student)
        grade.manual_score = score
        grade.needs_manual_grade = False
        gb.db.commit()


def _written_score(html: str, cell: str) -> str:
    [score] = re.findall(rf'href="#{cell}">Written response</a> \(Score: ([0-9.]+) / 1\.0\)', html)
    return score


def test_export_canvas_and_feedback_after_manual_grading(tmp_path):
    root = tmp_path / "course"
    assignments.release([LESSON], root=root)
    # the default 60 s per cell: under load, a 5 s limit can interrupt the first (import) cell
    worked = root / "source" / AID / f"{AID}.ipynb"  # the lesson's worked answers: every check passes
    subs = tmp_path / "subs"
    for student in ("ann", "bob"):
        (subs / student).mkdir(parents=True)
        shutil.copy(worked, subs / student / f"{AID}.ipynb")
    (subs / "bob" / "timestamp.txt").write_text("2027-02-02 13:00:00 UTC")  # 13 h late: one started day, 10%
    assignments.grade(subs, out=tmp_path / "scores.csv", root=root, due={AID: "2027-02-01 23:59:00 UTC"})
    rows = assignments.exercise_scores(root)
    auto = sum(r["score"] for r in rows if r["student"] == "ann" and r["kind"] == "auto")
    written = sorted(r["exercise"] for r in rows if r["student"] == "ann" and r["kind"] == "manual")
    assert auto >= 10 and len(written) >= 2
    roster = tmp_path / "roster.csv"
    roster.write_text("student_id,name,canvas_id,sis_user_id,sis_login_id,section\n"
                      'ann,"Lee, Ann",4821,S001,alee,Section 1\nbob,Bob Roy,4822,S002,broy,Section 2\ncat,Cat Ng,4823,S003,cng,Section 1\n')

    def exported():
        path = gradebook.export(root, tmp_path / "export.csv", roster=roster)
        with open(path, newline="") as fh:
            return {r["student_id"]: r for r in csv.DictReader(fh) if r["assignment"] == AID}

    before = exported()
    assert list(before["ann"]) == gradebook.EXPORT_FIELDS
    # every written answer of the worked lesson has an answer and no manual score yet
    assert int(before["ann"]["waiting_for_manual_grade"]) == int(before["bob"]["waiting_for_manual_grade"]) == len(written)
    assert before["cat"]["score"] == "0.0" and before["cat"]["waiting_for_manual_grade"] == "0"  # on the roster, no submission
    assert (before["ann"]["last_name"], before["ann"]["first_name"]) == ("Lee", "Ann")
    assert float(before["bob"]["late_submission_penalty"]) == pytest.approx(0.1 * auto)

    canvas = _read(gradebook.canvas_csv(root, tmp_path / "canvas.csv", roster, canvas_ids={"01": 777}))
    assert canvas[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", f"{AID} (777)"]
    assert canvas[1][0].strip() == "Points Possible" and float(canvas[1][5]) == float(before["ann"]["max_score"])
    by_id = {r[1]: r for r in canvas[2:]}
    assert by_id["4822"][:5] == ["Bob Roy", "4822", "S002", "broy", "Section 2"]
    assert float(by_id["4822"][5]) == pytest.approx(round(0.9 * auto, 2))  # the total after the late penalty
    assert float(by_id["4821"][5]) == pytest.approx(auto) and by_id["4823"][5] == ""  # no submission: blank, Canvas keeps its grade
    waiting_blank = _read(gradebook.canvas_csv(root, tmp_path / "c2.csv", roster, blank_if_waiting=True, points_row=False))
    assert waiting_blank[0][5] == AID and [r[5] for r in waiting_blank[1:]] == ["", "", ""]

    feedback = root / "feedback" / "bob" / AID / f"{AID}.html"
    assert _written_score(feedback.read_text(), written[0]) == "0.0"
    _set_manual(root, "ann", written[0], 1.0)
    _set_manual(root, "bob", written[0], 1.0)
    after = exported()
    assert int(after["ann"]["waiting_for_manual_grade"]) == int(after["bob"]["waiting_for_manual_grade"]) == len(written) - 1
    assert _written_score(feedback.read_text(), written[0]) == "0.0"  # nbgrader's feedback keeps the autograde-time score

    files = gradebook.regenerate_feedback(root)
    assert feedback in files and len(files) == 2
    html = feedback.read_text()
    assert _written_score(html, written[0]) == "1.0" and _written_score(html, written[1]) == "0.0"
    with open(root / "grades.csv", newline="") as fh:
        regraded = {r["student_id"]: r for r in csv.DictReader(fh)}
    assert float(regraded["ann"]["score"]) == pytest.approx(auto + 1)
    assert float(regraded["bob"]["late_submission_penalty"]) == pytest.approx(0.1 * (auto + 1))  # recomputed with the manual point
    assert regraded["bob"]["waiting_for_manual_grade"] == str(len(written) - 1)
    canvas = {r[1]: r for r in _read(gradebook.canvas_csv(root, tmp_path / "canvas.csv", roster))[2:]}
    assert float(canvas["4822"][5]) == pytest.approx(round(0.9 * (auto + 1), 2))


def test_roster_and_canvas_arguments_are_checked(tmp_path):
    bad = tmp_path / "roster.csv"
    bad.write_text("id,name\nann,Ann\n")
    with pytest.raises(ValueError, match="student_id"):
        gradebook.read_roster(bad)
    bad.write_text("student_id,name\nann,Ann\nann,Ann again\n")
    with pytest.raises(ValueError, match="twice"):
        gradebook.read_roster(bad)
    with pytest.raises(ValueError, match="roster"):
        gradebook.canvas_csv(tmp_path, roster=None)


def test_docstring_examples():
    result = doctest.testmod(gradebook, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, token: str, method: str = "GET"):
    request = urllib.request.Request(url, method=method, headers={"Authorization": f"token {token}"})
    with urllib.request.urlopen(request, timeout=10) as response:
        return response.status, response.read().decode()


def test_formgrader_serves_the_released_lesson(tmp_path):
    """JupyterLab started in the course directory serves nbgrader's formgrader; its API lists the released lesson."""
    lesson = tmp_path / "99_tiny_lesson.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("# A tiny lesson"),
        nbformat.v4.new_code_cell("def double(x):\n    ### BEGIN SOLUTION\n    return 2 * x\n    ### END SOLUTION"),
        nbformat.v4.new_markdown_cell("Why double?\n\n### BEGIN SOLUTION\nBecause.\n### END SOLUTION")]), lesson)
    root = tmp_path / "course"
    assignments.write_course([lesson], root=root)  # nbgrader_config.py first: the server reads it when it starts
    port, token = _free_port(), "gradelib-test-token"
    env = {**os.environ, "JUPYTER_CONFIG_DIR": str(tmp_path / "jupyter-config"), "JUPYTER_RUNTIME_DIR": str(tmp_path / "jupyter-runtime"),
           "JUPYTER_DATA_DIR": str(tmp_path / "jupyter-data")}
    env.pop("JUPYTER_TOKEN", None)
    command = gradebook.formgrader_command(root, port=port, token=token) + ["--ip=127.0.0.1", "--allow-root"]
    log = open(tmp_path / "server.log", "w")
    server = subprocess.Popen(command, cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        assignments.release([lesson], root=root)  # nbgrader generate_assignment while the server starts
        base = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 60
        while True:
            assert server.poll() is None, (tmp_path / "server.log").read_text()[-3000:]
            try:
                if _get(f"{base}/api/status", token)[0] == 200:
                    break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            assert time.monotonic() < deadline, "the server did not answer within 60 s:\n" + (tmp_path / "server.log").read_text()[-3000:]
            time.sleep(0.3)
        status, body = _get(f"{base}/formgrader/api/assignments", token)
        assert status == 200
        listed = {a["name"]: a for a in json.loads(body)}
        assert "99_tiny_lesson" in listed, body[:500]
        assert listed["99_tiny_lesson"]["release_path"] == "release/99_tiny_lesson"
        assert listed["99_tiny_lesson"]["max_score"] == 1.0  # the written answer's point, from the gradebook
        status, page = _get(f"{base}/formgrader", token)
        assert status == 200 and "formgrader" in page.lower()
        try:  # without the token: sent to the login page (or refused), never the gradebook
            with urllib.request.urlopen(f"{base}/formgrader/api/assignments", timeout=10) as anonymous:
                assert "/login" in anonymous.geturl()
        except urllib.error.HTTPError as exc:
            assert exc.code in (401, 403)
        _get(f"{base}/api/shutdown", token, method="POST")
        server.wait(timeout=20)
    finally:
        if server.poll() is None:
            server.terminate()
            try:
                server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait()
        log.close()
    assert server.returncode == 0
