"""After autograding: exports with what still waits for a human, a Canvas gradebook CSV, feedback that shows manual scores.

Course tooling (not a lesson module), on the nbgrader course directory that
:mod:`gradelib.course.assignments` writes and grades (``build/nbgrader/``). Everything here reads and writes
nbgrader's own gradebook (``gradebook.db``) through nbgrader's API; nothing is kept elsewhere.

``python -m gradelib.course.gradebook export [--roster ROSTER] [--out FILE]``
    nbgrader's export (``grades.csv``: one row per student and assignment) plus the column
    ``waiting_for_manual_grade`` (:func:`export`).
``python -m gradelib.course.gradebook canvas --roster ROSTER [--canvas-id 02=123456 ...] [--out FILE]``
    a CSV that Canvas's gradebook imports (Grades > Import; :func:`canvas_csv`).
``python -m gradelib.course.gradebook feedback [LESSON ...]``
    after manual grading: late penalties recomputed from the current scores, feedback HTML
    regenerated so it shows the manual scores, and ``grades.csv`` exported again
    (:func:`regenerate_feedback`).
``python -m gradelib.course.gradebook formgrader [--port PORT]``
    JupyterLab with nbgrader's formgrader, started in the course directory (:func:`formgrader_command`).

The roster (``--roster``) is a CSV with a header and one row per student: ``student_id`` (the nbgrader
student id: the submission folder's name, or the first field of a Canvas download's file name),
``name`` and, all optional, ``canvas_id`` (Canvas's numeric user id, the ``ID`` column of a Canvas
gradebook export), ``sis_user_id``, ``sis_login_id`` and ``section``::

    student_id,name,canvas_id,sis_user_id,sis_login_id,section
    ann,"Lee, Ann",4821,S001,alee,Section 1

Hand grading happens in nbgrader's formgrader. ``nbgrader formgrade`` is no longer a command in
nbgrader 0.9 (it only prints "The formgrader is no longer a standalone command"): the formgrader is a
Jupyter server extension (``nbgrader.server_extensions.formgrader``, enabled in this environment by
nbgrader's install, ``jupyter server extension list`` shows it) with a JupyterLab extension
(``@jupyter/nbgrader:formgrader``). Start JupyterLab *in the course directory* (the extension reads
``nbgrader_config.py`` from the working directory, and the course directory must lie inside the
server's root), then open *Nbgrader > Formgrader* in JupyterLab's menu, or ``/formgrader`` on the
server: ``cd build/nbgrader && ../../.venv/bin/jupyter lab`` (what ``python -m gradelib.course.gradebook
formgrader`` runs). Its JSON API, ``/formgrader/api/assignments`` and the rest, is what
``tests/course/test_gradebook.py`` queries.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import sys
import tempfile
from pathlib import Path

from .assignments import COURSE_DIR, _api, _checked, _config, _tools_on_path

__all__ = ["EXPORT_FIELDS", "CANVAS_FIELDS", "read_roster", "waiting_for_manual_grade", "export", "canvas_csv",
           "reassess_late_penalties", "regenerate_feedback", "formgrader_command"]

NBGRADER_FIELDS = ["assignment", "duedate", "timestamp", "student_id", "last_name", "first_name", "email", "raw_score",
                   "late_submission_penalty", "score", "max_score"]
EXPORT_FIELDS = NBGRADER_FIELDS + ["waiting_for_manual_grade"]
"""Columns of :func:`export`: nbgrader 0.9's ``CsvExportPlugin`` columns, then ``waiting_for_manual_grade``."""

CANVAS_FIELDS = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
"""The student columns of a Canvas gradebook CSV, in the order Canvas's importer requires."""

CANVAS_POINTS_ROW = "    Points Possible"
"""First cell of the row Canvas's own gradebook export writes under the header (its importer reads any
first cell containing "Points Possible" as that row)."""

ROSTER_FIELDS = ["student_id", "name", "canvas_id", "sis_user_id", "sis_login_id", "section"]


def _gradebook(root: Path):
    from nbgrader.api import Gradebook

    config = _config(root)
    return Gradebook(config.CourseDirectory.db_url, config.CourseDirectory.course_id)


def read_roster(path) -> list[dict]:
    """The rows of a roster CSV (see the module docstring), in file order, each with every column of ``ROSTER_FIELDS``.

    Raises
    ------
    ValueError
        when ``student_id`` or ``name`` is not a column, a row has no ``student_id``, or an id appears twice.

    Examples
    --------
    >>> import io
    >>> read_roster(io.StringIO("student_id,name,section\\nann,\\"Lee, Ann\\",S1\\n"))[0]["section"]
    'S1'
    """
    fh = open(path, newline="", encoding="utf-8-sig") if isinstance(path, (str, Path)) else path
    try:
        reader = csv.DictReader(fh)
        columns = [c.strip() for c in reader.fieldnames or []]
        missing = [c for c in ("student_id", "name") if c not in columns]
        if missing:
            raise ValueError(f"roster: no column {', '.join(missing)} (columns: {', '.join(columns) or 'none'}; "
                             f"expected {', '.join(ROSTER_FIELDS)})")
        rows, seen = [], set()
        for number, raw in enumerate(reader, start=2):
            row = {k.strip(): (v or "").strip() for k, v in raw.items() if k is not None}
            row = {field: row.get(field, "") for field in ROSTER_FIELDS}
            if not row["student_id"]:
                raise ValueError(f"roster: line {number} has no student_id")
            if row["student_id"] in seen:
                raise ValueError(f"roster: student_id {row['student_id']!r} appears twice")
            seen.add(row["student_id"])
            rows.append(row)
    finally:
        if fh is not path:
            fh.close()
    return rows


def waiting_for_manual_grade(root: Path = COURSE_DIR) -> dict:
    """``{(student, assignment): count}``: written answers still waiting for a manual score.

    A written answer (a manually graded markdown cell) waits when nbgrader found an answer in it and
    no one has scored it: ``grade.auto_score is None and grade.manual_score is None``. nbgrader's
    autograde gives an answer cell left exactly as released (the ``YOUR ANSWER HERE`` stub: its
    checksum matches the release) an automatic 0, which needs no grader; any change to the cell,
    even deleting the stub, counts as an answer. nbgrader's own ``needs_manual_grade`` flag cannot be
    used: every re-autograde sets it again on every cell that has a manual score.
    Pairs with nothing waiting are absent.
    """
    counts: dict = {}
    with _gradebook(Path(root)) as gb:
        for assignment in gb.assignments:
            for submission in assignment.submissions:
                waiting = sum(1 for notebook in submission.notebooks for g in notebook.grades
                              if g.cell.cell_type == "markdown" and g.auto_score is None and g.manual_score is None)
                if waiting:
                    counts[(submission.student.id, assignment.name)] = waiting
    return counts


def _split_name(name: str) -> tuple[str, str]:
    """``(last, first)`` of ``"Last, First"`` or ``"First Last"``."""
    if "," in name:
        last, first = name.split(",", 1)
        return last.strip(), first.strip()
    parts = name.rsplit(" ", 1)
    return (parts[1], parts[0]) if len(parts) == 2 else (name, "")


def _export_rows(root: Path, roster: list | None) -> list[dict]:
    """nbgrader's export rows (its ``CsvExportPlugin``, read back) with ``waiting_for_manual_grade``;
    with a roster, names filled in from it and a zero row for every roster student nbgrader never saw."""
    from nbgrader.plugins.export import CsvExportPlugin

    root = Path(root)
    config = _config(root)
    with tempfile.TemporaryDirectory(prefix="gradelib-export-") as tmp:
        plugin = CsvExportPlugin(config=config)
        plugin.to = str(Path(tmp) / "grades.csv")
        with _tools_on_path(), _gradebook(root) as gb:
            plugin.export(gb)
            max_scores = {a.name: a.max_score for a in gb.assignments}
            duedates = {a.name: a.duedate for a in gb.assignments}
        with open(plugin.to, newline="") as fh:
            rows = list(csv.DictReader(fh))
    waiting = waiting_for_manual_grade(root)
    for row in rows:
        row["waiting_for_manual_grade"] = str(waiting.get((row["student_id"], row["assignment"]), 0))
    if roster:
        by_id = {r["student_id"]: r for r in roster}
        known = {row["student_id"] for row in rows}
        for row in rows:
            entry = by_id.get(row["student_id"])
            if entry and entry["name"] and not (row["last_name"] or row["first_name"]):
                row["last_name"], row["first_name"] = _split_name(entry["name"])
        for entry in roster:
            if entry["student_id"] in known:
                continue
            last, first = _split_name(entry["name"]) if entry["name"] else ("", "")
            for aid in sorted(max_scores):
                rows.append({"assignment": aid, "duedate": "" if duedates[aid] is None else str(duedates[aid]), "timestamp": "",
                             "student_id": entry["student_id"], "last_name": last, "first_name": first, "email": "",
                             "raw_score": "0.0", "late_submission_penalty": "0.0", "score": "0.0",
                             "max_score": str(max_scores[aid]), "waiting_for_manual_grade": "0"})
    order = {aid: i for i, aid in enumerate(sorted(max_scores))}
    return sorted(rows, key=lambda r: (order.get(r["assignment"], len(order)), r["student_id"]))


def _write_csv(path: Path, fields: list, rows: list, extra_rows: list = ()) -> Path:
    """Write ``rows`` (dicts) after the header and ``extra_rows`` (lists); atomically (a temporary file renamed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(fields)
        for extra in extra_rows:
            writer.writerow(extra)
        for row in rows:
            writer.writerow([row.get(f, "") for f in fields] if isinstance(row, dict) else row)
    os.replace(tmp, path)
    return path


def export(root: Path = COURSE_DIR, out: Path | None = None, roster=None) -> Path:
    """nbgrader's export with a column ``waiting_for_manual_grade``; returns the CSV's path.

    Parameters
    ----------
    root : path
        the nbgrader course directory (default ``build/nbgrader``).
    out : path, optional
        the CSV to write (default ``root/grades.csv``, where nbgrader's own export writes).
    roster : path or list of dict, optional
        a roster CSV (:func:`read_roster`) or its rows: empty ``last_name``/``first_name`` are filled in
        from its ``name`` (``"Last, First"`` or ``"First Last"``), and every roster student that nbgrader
        has never seen gets a row per assignment with score 0, as nbgrader's export gives a student
        with no submission.

    Returns
    -------
    Path
        the CSV: one row per student and assignment, columns :data:`EXPORT_FIELDS`, i.e. nbgrader 0.9's
        (``score`` is ``raw_score`` minus ``late_submission_penalty``, at least 0; unscored written
        answers count 0 in it), then ``waiting_for_manual_grade``: how many written answers of that
        submission have an answer and no manual score yet (:func:`waiting_for_manual_grade`).
    """
    root = Path(root)
    roster_rows = read_roster(roster) if isinstance(roster, (str, Path)) else roster
    return _write_csv(Path(out) if out else root / "grades.csv", EXPORT_FIELDS, _export_rows(root, roster_rows))


def _assignment_ids(names, known) -> list[str]:
    """Assignment ids from ids or two-digit lesson numbers (``02``), checked against ``known``."""
    out = []
    for name in names:
        name = str(name)
        if name in known:
            out.append(name)
            continue
        matches = [aid for aid in known if re.fullmatch(r"\d{1,2}", name) and aid.startswith(name.zfill(2) + "_")]
        if len(matches) != 1:
            raise ValueError(f"assignments: no assignment {name!r} in the gradebook (assignments: {', '.join(sorted(known)) or 'none'})")
        out.append(matches[0])
    return out


def _graded_assignments(root: Path) -> list[str]:
    """Assignments of the gradebook with at least one submission, in course order."""
    with _gradebook(root) as gb:
        return sorted(a.name for a in gb.assignments if a.num_submissions)


def _canvas_number(value: str) -> str:
    """A score as Canvas shows it (at most two decimals, as its importer compares them)."""
    number = round(float(value), 2)
    return f"{number:.2f}".rstrip("0").rstrip(".") if number % 1 else str(int(number))


def canvas_csv(root: Path = COURSE_DIR, out: Path | None = None, roster=None, canvas_ids: dict | None = None,
               assignments=None, missing: str = "", points_row: bool = True, blank_if_waiting: bool = False) -> Path:
    """A gradebook CSV for Canvas's import: one row per roster student, one column per assignment.

    The format is the one Canvas's gradebook export writes and its importer reads (Canvas LMS,
    ``app/models/gradebook_importer.rb``): a header ``Student, ID, SIS User ID, SIS Login ID, Section``
    then one column per assignment, named ``<title> (<Canvas assignment id>)``; an optional second row
    whose first cell is ``Points Possible``; then one row per student. Canvas finds the student by
    ``ID`` (its numeric user id), failing that by ``SIS User ID`` or ``SIS Login ID``, failing that by
    name (``Student``: the full or the "Last, First" name), and the assignment by the id in
    parentheses, failing that by the exact title; a column whose assignment Canvas does not find
    becomes a new assignment (whose points the ``Points Possible`` row sets). A blank cell changes
    nothing; scores are compared to two decimals.

    How to upload it: in the Canvas course, open *Grades*, press *Import* (top right of the
    Gradebook; *Actions > Import* in older versions), choose the file and press *Upload Data*.
    Canvas then lists any student or assignment it could not match (map each to an existing one,
    or ignore it, or create a new assignment) and previews every score it would change; *Save
    Changes* applies them. Scores imported this way overwrite what Canvas has for those students.

    Parameters
    ----------
    root : path
        the nbgrader course directory (default ``build/nbgrader``).
    out : path, optional
        the CSV to write (default ``root/canvas_grades.csv``).
    roster : path or list of dict
        a roster CSV (:func:`read_roster`) or its rows: the students, in the roster's order. Graded
        students missing from it are not written and are printed to stderr.
    canvas_ids : dict, optional
        ``{assignment id or two-digit lesson number: Canvas assignment id}``; columns of assignments
        without one are named by the assignment id alone (Canvas then matches the assignment by title).
    assignments : list, optional
        the assignments to write (ids or lesson numbers); default every assignment with at least one
        submission (columns for ungraded lessons would create empty assignments in Canvas).
    missing : str
        the cell of a student with no submission: blank (default: Canvas leaves its grade alone) or
        ``"0"``.
    points_row : bool
        write the ``Points Possible`` row (nbgrader's maximum score of each assignment).
    blank_if_waiting : bool
        leave blank the cells of submissions whose written answers still wait for a manual grade
        (otherwise their total counts those answers as 0).

    Returns
    -------
    Path
        the CSV; each score is nbgrader's total after the late penalty (``score`` of :func:`export`).
    """
    if roster is None:
        raise ValueError("roster: canvas_csv needs a roster (student_id, name, canvas_id, sis_user_id, sis_login_id, section)")
    root = Path(root)
    roster_rows = read_roster(roster) if isinstance(roster, (str, Path)) else list(roster)
    rows = _export_rows(root, None)
    known = sorted({r["assignment"] for r in rows})
    chosen = _assignment_ids(assignments, known) if assignments else _graded_assignments(root)
    ids = {}
    for key, value in (canvas_ids or {}).items():
        [aid] = _assignment_ids([key], known)
        if not re.fullmatch(r"\d+", str(value).strip()):
            raise ValueError(f"canvas_ids: the Canvas id of {aid} must be a number, not {value!r}")
        ids[aid] = str(value).strip()
    header = CANVAS_FIELDS + [f"{aid} ({ids[aid]})" if aid in ids else aid for aid in chosen]
    table = {(r["student_id"], r["assignment"]): r for r in rows}
    extra = []
    if points_row:
        max_scores = {r["assignment"]: r["max_score"] for r in rows}
        extra.append([CANVAS_POINTS_ROW, "", "", "", ""] + [_canvas_number(max_scores[aid]) for aid in chosen])
    submitted = _submitted(root)
    out_rows = []
    for entry in roster_rows:
        cells = [entry["name"] or entry["student_id"], entry["canvas_id"], entry["sis_user_id"], entry["sis_login_id"], entry["section"]]
        for aid in chosen:
            row = table.get((entry["student_id"], aid))
            if row is None or (entry["student_id"], aid) not in submitted:
                cells.append(missing)
            elif blank_if_waiting and int(row["waiting_for_manual_grade"]):
                cells.append("")
            else:
                cells.append(_canvas_number(row["score"]))
        out_rows.append(cells)
    listed = {e["student_id"] for e in roster_rows}
    unlisted = sorted({student for student, aid in submitted if aid in chosen and student not in listed})
    if unlisted:
        print(f"canvas_csv: not in the roster, not written: {', '.join(unlisted)}", file=sys.stderr)
    return _write_csv(Path(out) if out else root / "canvas_grades.csv", header, out_rows, extra)


def _submitted(root: Path) -> set:
    """``{(student, assignment)}`` of every submission in the gradebook."""
    with _gradebook(root) as gb:
        return {(s.student.id, a.name) for a in gb.assignments for s in a.submissions}


def reassess_late_penalties(root: Path = COURSE_DIR, assignments=None) -> dict:
    """Recompute the late penalty of every late submission from its current score (manual grades included).

    nbgrader computes a notebook's late penalty once, at autograde time, from the score it had
    then: a written answer graded by hand later raises the score but not the penalty. This applies
    the course's late-submission plugin (``AssignLatePenalties.plugin_class`` of
    ``nbgrader_config.py``: :class:`gradelib.course.assignments.PercentPerDayLate`) again, exactly as
    nbgrader's ``AssignLatePenalties`` does (the penalty clamped to ``[0, score]``). Returns
    ``{(student, assignment): penalty}`` for the late submissions.
    """
    from nbgrader.preprocessors import AssignLatePenalties

    root = Path(root)
    step = AssignLatePenalties(config=_config(root))
    step.init_plugin()
    penalties = {}
    with _gradebook(root) as gb:
        names = set(_assignment_ids(assignments, [a.name for a in gb.assignments])) if assignments else None
        for assignment in gb.assignments:
            if names is not None and assignment.name not in names:
                continue
            for submission in assignment.submissions:
                seconds = submission.total_seconds_late
                total = 0.0
                for notebook in submission.notebooks:
                    penalty = None
                    if seconds > 0:
                        penalty = step.plugin_inst.late_submission_penalty(submission.student.id, notebook.score, seconds)
                        if penalty is not None:
                            penalty = min(max(float(penalty), 0.0), float(notebook.score))
                    notebook.late_submission_penalty = penalty
                    total += penalty or 0.0
                if seconds > 0:
                    penalties[(submission.student.id, assignment.name)] = total
        gb.db.commit()
    return penalties


def regenerate_feedback(root: Path = COURSE_DIR, assignments=None) -> list[Path]:
    """After manual grading: feedback HTML that shows the manual scores, and the export again.

    nbgrader writes feedback when asked (:func:`gradelib.course.assignments.grade` asks right after
    autograding, when every written answer still shows 0) and never updates it. This recomputes the
    late penalties from the current scores (:func:`reassess_late_penalties`), runs nbgrader's
    ``generate_feedback --force`` for each assignment (its feedback reads the scores, manual ones
    included, from the gradebook), and writes ``root/grades.csv`` again with :func:`export`.

    Parameters
    ----------
    root : path
        the nbgrader course directory (default ``build/nbgrader``).
    assignments : list, optional
        assignment ids or two-digit lesson numbers; default every assignment with a submission.

    Returns
    -------
    list of Path
        the feedback files (``root/feedback/<student>/<assignment>/<assignment>.html``).
    """
    root = Path(root)
    chosen = _assignment_ids(assignments, _graded_assignments(root)) if assignments else _graded_assignments(root)
    reassess_late_penalties(root, chosen)
    with _tools_on_path():
        api = _api(root)
        for aid in chosen:
            _checked(api.generate_feedback(aid, force=True), f"generate_feedback {aid}")
    export(root)
    return sorted(p for aid in chosen for p in (root / "feedback").glob(f"*/{aid}/*.html"))


def formgrader_command(root: Path = COURSE_DIR, port: int | None = None, token: str | None = None, lab: bool = True) -> list[str]:
    """The command that serves nbgrader's formgrader on the course ``root``: run it with ``cwd=root``.

    ``jupyter lab`` (or ``jupyter server`` with ``lab=False``: the same server and extensions without
    the JupyterLab interface) from this environment, its root the course directory. The formgrader is
    then at ``http://localhost:<port>/formgrader`` and in JupyterLab's *Nbgrader > Formgrader* menu.

    >>> formgrader_command("build/nbgrader", port=8890)[-4:]
    ['--no-browser', '--ServerApp.root_dir=.', '--port=8890', '--ServerApp.port_retries=0']
    """
    jupyter = Path(sys.executable).parent / "jupyter"
    command = [str(jupyter)] if jupyter.exists() else [sys.executable, "-m", "jupyter"]
    command += ["lab" if lab else "server", "--no-browser", "--ServerApp.root_dir=."]
    if port is not None:
        command += [f"--port={int(port)}", "--ServerApp.port_retries=0"]
    if token is not None:
        command += [f"--IdentityProvider.token={token}"]
    return command


def _canvas_ids(values) -> dict:
    out = {}
    for value in values:
        if "=" not in value:
            raise SystemExit(f"--canvas-id {value!r}: expected LESSON=ID, e.g. 02=123456")
        key, number = value.split("=", 1)
        out[key.strip()] = number.strip()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gradelib.course.gradebook", description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=str(COURSE_DIR), help="the nbgrader course directory (default: build/nbgrader)")
    sub = parser.add_subparsers(dest="command", required=True)
    ex = sub.add_parser("export", help="nbgrader's export plus waiting_for_manual_grade")
    ex.add_argument("--out", default=None)
    ex.add_argument("--roster", default=None)
    ca = sub.add_parser("canvas", help="a Canvas gradebook CSV (Grades > Import)")
    ca.add_argument("--roster", required=True)
    ca.add_argument("--out", default=None)
    ca.add_argument("--canvas-id", action="append", default=[], metavar="LESSON=ID", help="Canvas assignment id, e.g. 02=123456")
    ca.add_argument("--assignment", action="append", default=[], help="an assignment to write (default: every graded one)")
    ca.add_argument("--missing-zero", action="store_true", help="0, not blank, for a student with no submission")
    ca.add_argument("--blank-if-waiting", action="store_true", help="blank for submissions with written answers not yet graded")
    fb = sub.add_parser("feedback", help="after manual grading: feedback with the manual scores, export again")
    fb.add_argument("lessons", nargs="*")
    fg = sub.add_parser("formgrader", help="JupyterLab with nbgrader's formgrader in the course directory")
    fg.add_argument("--port", type=int, default=None)
    args = parser.parse_args(argv)
    root = Path(args.root)
    if args.command == "export":
        print(f"wrote {export(root, args.out, args.roster)}")
    elif args.command == "canvas":
        path = canvas_csv(root, args.out, args.roster, canvas_ids=_canvas_ids(args.canvas_id), assignments=args.assignment or None,
                          missing="0" if args.missing_zero else "", blank_if_waiting=args.blank_if_waiting)
        print(f"wrote {path}: upload it in Canvas with Grades > Import")
    elif args.command == "feedback":
        files = regenerate_feedback(root, args.lessons or None)
        print(f"wrote {len(files)} feedback files in {root / 'feedback'} and {root / 'grades.csv'}")
    else:
        if not (root / "nbgrader_config.py").is_file():
            raise SystemExit(f"{root} is not a course directory (no nbgrader_config.py): run make student first")
        command = formgrader_command(root, port=args.port)
        print(f"in {root}: {' '.join(command)}  (then Nbgrader > Formgrader)", flush=True)
        os.chdir(root)
        os.execv(command[0], command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
