"""Grading a class with nbgrader: seconds per submission on 1 and 2 workers, the speed-up, projections, Dask.

Baseline: one worker (``gradelib.course.assignments.grade(..., workers=1)``: every submission autograded in turn
in this process). Compared in the same run: two workers (``workers=2``: submissions scored two at a
time in a process pool, then the gradebook written from this process) and a Dask ``LocalCluster`` of
two one-thread workers (``scheduler="local"``, a demonstration of scale-out, not a speed target). The
grades must be identical whatever the number of workers (asserted: the script exits non-zero
otherwise, after writing its results).

The class: for each of lessons 02, 04 and 05, ``--per-lesson`` submissions (default 6): the worked
lesson (the nbgrader source notebook, every answer in it) for all but the last student, whose copy
has its first and last answer cells as released (``raise NotImplementedError()``): a wrong
submission. One gradebook for the whole run, in a temporary folder (nothing under ``build/`` or
tracked is written). Each lesson is graded four times: its first half of the class and the whole
class, on one worker and on two. The mean over the class includes start-up costs a class of 200
pays once (the process pool, each worker's imports); the difference of the two runs over the
students added is the marginal cost of a submission, and a run is modelled as fixed seconds plus
that cost per submission, which is what the projection for 200 students uses. Unless
``--no-all-lessons``, one worked submission of every other lesson is graded too, each lesson on its
own on one worker, so that the projections for lessons 02-05 and for all 13 lessons use measured
costs (their two-worker time: their one-worker time over the speed-up measured on 02, 04 and 05).

Where each lesson's time goes is timed inside the one-worker run (wrappers around the grader's own
functions, in this process): the grader's runner start (a fresh ``gradelib.course.runner`` process), the
first code cell (the lesson's imports), the other cells, the checks (run in the runner, judged here),
nbgrader's own autograde steps (copying, restoring locked cells, the gradebook writes: autograde
minus the scoring), feedback HTML and the rest of ``grade`` (collect, export, per-exercise CSV).
Importing TensorFlow is timed apart, in a fresh process with the runner's environment.

CPU seconds (this process and its children, which include the runners and the pool's workers)
are recorded beside wall time: on a machine shared with other jobs, wall times are inflated and the
CPU time is the steadier measure of cost.

    python benchmarks/grading.py             # full run (tens of minutes), results/grading.{json,md}
    python benchmarks/grading.py --smoke     # one lesson 02 submission on one worker
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import functools
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

from gradelib.course import assignments, scoring  # noqa: E402
from gradelib.course.build import lessons  # noqa: E402

BASELINE = "one worker (gradelib.course.assignments.grade, workers=1: each submission autograded in turn)"
MAIN = ("02", "04", "05")
CLASS_SIZE = 200
GOAL_SPEEDUP, GOAL_MINUTES = 1.8, 90.0


def _cpu() -> float:
    """CPU seconds of this process and its waited-for children (user + system)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


class Profile:
    """Wall times of the grader's steps in this process, recorded by wrappers while ``active()``."""

    def __init__(self):
        self.events = []  # (kind, assignment, student, seconds, detail)
        self.current = (None, None)
        self.cell_index = 0

    def _record(self, kind, seconds, detail=""):
        self.events.append((kind, self.current[0], self.current[1], seconds, detail))

    @contextlib.contextmanager
    def active(self):
        from nbgrader.apps import NbGraderAPI

        saved = []

        def patch(owner, name, make):
            original = getattr(owner, name)
            saved.append((owner, name, original))
            setattr(owner, name, make(original))

        def timed(kind, detail=None):
            def make(original):
                @functools.wraps(original)
                def wrapper(*args, **kwargs):
                    start = time.perf_counter()
                    try:
                        return original(*args, **kwargs)
                    finally:
                        self._record(kind, time.perf_counter() - start, detail(*args, **kwargs) if detail else "")
                return wrapper
            return make

        def autograde(original):
            @functools.wraps(original)
            def wrapper(api, assignment_id, student_id, *args, **kwargs):
                self.current, self.cell_index = (assignment_id, student_id), 0
                start = time.perf_counter()
                try:
                    return original(api, assignment_id, student_id, *args, **kwargs)
                finally:
                    self._record("autograde", time.perf_counter() - start)
                    self.current = (None, None)
            return wrapper

        def feedback(original):
            @functools.wraps(original)
            def wrapper(api, assignment_id, *args, **kwargs):
                self.current = (assignment_id, None)
                start = time.perf_counter()
                try:
                    return original(api, assignment_id, *args, **kwargs)
                finally:
                    self._record("feedback", time.perf_counter() - start)
                    self.current = (None, None)
            return wrapper

        def request(original):
            @functools.wraps(original)
            def wrapper(runner, message, *args, **kwargs):
                start = time.perf_counter()
                try:
                    return original(runner, message, *args, **kwargs)
                finally:
                    seconds = time.perf_counter() - start
                    if message.get("op") == "cell":
                        self.cell_index += 1
                        first = next((ln for ln in message.get("source", "").splitlines() if ln.strip() and not ln.startswith("#")), "")
                        self._record("imports" if self.cell_index == 1 else "cell", seconds, first[:60])
                    elif message.get("op") == "check":
                        self._record("check_run", seconds, message.get("title", ""))
            return wrapper

        patch(NbGraderAPI, "autograde", autograde)
        patch(NbGraderAPI, "generate_feedback", feedback)
        patch(scoring.RunnerProcess, "__init__", timed("runner_start"))
        patch(scoring.RunnerProcess, "request", request)
        patch(scoring.RunnerProcess, "close", timed("runner_close"))
        patch(scoring, "judge_check", timed("check_judge"))
        patch(scoring, "score_notebook", timed("scoring"))
        patch(assignments, "collect", timed("collect"))
        patch(assignments, "_export", timed("export"))
        patch(assignments, "exercise_scores", timed("exercise_scores"))
        try:
            yield self
        finally:
            for owner, name, original in reversed(saved):
                setattr(owner, name, original)

    def total(self, kind, aid=None) -> float:
        return sum(e[3] for e in self.events if e[0] == kind and (aid is None or e[1] == aid))


def grade_run(subs: Path, root: Path, workers: int, scheduler=None, profile: Profile | None = None) -> dict:
    """Grade ``subs`` once; wall and CPU seconds, the load before and after, and the grades."""
    found = {}
    for folder in sorted(p for p in subs.iterdir() if p.is_dir()):
        for nb in folder.glob("*.ipynb"):
            found.setdefault(nb.stem, set()).add(folder.name)
    pairs = {(s, aid) for aid, ss in found.items() for s in ss}
    load_before = os.getloadavg()[0]
    cpu, start = _cpu(), time.perf_counter()
    with profile.active() if profile else contextlib.nullcontext():
        assignments.grade(subs, out=subs.parent / f"{subs.name}.scores.csv", root=root, workers=workers, scheduler=scheduler)
    wall, cpu = time.perf_counter() - start, _cpu() - cpu
    problems = (subs.parent / f"{subs.name}.scores.problems.csv").read_text().strip().splitlines()[1:]
    grades = sorted((r["student"], r["assignment"], r["exercise"], r["score"], r["max_score"])
                    for r in assignments.exercise_scores(root, students=pairs))
    return {"workers": workers, "scheduler": scheduler, "submissions": len(pairs), "wall_s": wall, "cpu_s": cpu,
            "load_before": load_before, "load_after": os.getloadavg()[0], "problems": problems, "grades": grades}


def make_class(root: Path, aids: list, per_lesson: dict, tmp: Path) -> dict:
    """``{aid: folder}``: ``folder/<student>/<aid>.ipynb`` for each lesson, the last student's copy wrong."""
    import nbformat

    folders = {}
    for aid in aids:
        source = nbformat.read(root / "source" / aid / f"{aid}.ipynb", as_version=4)
        released = nbformat.read(root / "release" / aid / f"{aid}.ipynb", as_version=4)
        stubs = {c.metadata.nbgrader["grade_id"]: c.source for c in released.cells
                 if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("solution")}
        answers = [i for i, c in enumerate(source.cells) if c.cell_type == "code" and c.metadata.get("nbgrader", {}).get("solution")]
        wrong = copy.deepcopy(source)
        for i in {answers[0], answers[-1]} if answers else ():
            wrong.cells[i].source = stubs[wrong.cells[i].metadata.nbgrader["grade_id"]]
        folder = tmp / f"subs_{aid[:2]}"
        count = per_lesson[aid]
        for k in range(count):
            student = folder / f"s{k + 1:03d}"
            student.mkdir(parents=True)
            nbformat.write(wrong if (k == count - 1 and count > 1) else source, student / f"{aid}.ipynb")
        folders[aid] = folder
    return folders


def tensorflow_import() -> dict:
    """Wall and CPU seconds of ``import tensorflow`` in a fresh process with the runner's environment."""
    env = {**os.environ, **scoring.RUNNER_ENV}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import tensorflow"], env=env, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    base_start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], env=env, check=True, capture_output=True)
    base = time.perf_counter() - base_start
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return {"wall_s": wall - base, "cpu_s": cpu}


def breakdown(profile: Profile, aid: str, n: int, run: dict) -> dict:
    """Seconds per submission of ``aid`` by step, from a one-worker run's profile."""
    t = lambda kind: profile.total(kind, aid) / n  # noqa: E731
    autograde, scoring_s = t("autograde"), t("scoring")
    parts = {"runner start (Python, IPython, numpy, gradelib)": t("runner_start"), "imports (first cell)": t("imports"), "other cells": t("cell"),
             "checks (run in the runner)": t("check_run"), "checks (judged by the grader)": t("check_judge"),
             "runner shutdown": t("runner_close")}
    parts["scoring, other"] = max(scoring_s - sum(parts.values()), 0.0)
    parts["nbgrader autograde steps"] = max(autograde - scoring_s, 0.0)
    parts["feedback HTML (nbgrader)"] = t("feedback")
    parts["collect, export, set-up"] = max(run["wall_s"] / n - autograde - t("feedback"), 0.0)
    return {"seconds_per_submission": parts, "total": sum(parts.values()), "slowest_cells": _slowest_cells(profile, aid, n)}


def _slowest_cells(profile: Profile, aid: str, n: int) -> list:
    by_line: dict = {}
    for kind, a, _, seconds, line in profile.events:
        if a == aid and kind in ("imports", "cell"):
            by_line[line] = by_line.get(line, 0.0) + seconds
    return [{"first_line": line, "seconds_per_submission": s / n} for line, s in sorted(by_line.items(), key=lambda kv: -kv[1])[:3]]


def _first_students(folder: Path, count: int, tmp: Path) -> Path:
    """A copy of ``folder`` with its first ``count`` students (the class of the smaller run)."""
    out = tmp / f"{folder.name}_first{count}"
    for student in sorted(p for p in folder.iterdir() if p.is_dir())[:count]:
        shutil.copytree(student, out / student.name)
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="one lesson 02 submission on one worker")
    parser.add_argument("--per-lesson", type=int, default=6, help="submissions per lesson of 02, 04, 05 (the last one wrong)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-all-lessons", action="store_true", help="skip one submission of each other lesson")
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args(argv)
    smoke = args.smoke
    by_number = {p.stem[:2]: p for p in lessons()}
    main_aids = [by_number[n].stem for n in (("02",) if smoke else MAIN)]
    other_aids = [] if smoke or args.no_all_lessons else [p.stem for n, p in sorted(by_number.items()) if n not in MAIN]
    per_lesson = {aid: (1 if smoke else max(args.per_lesson, 2)) for aid in main_aids} | {aid: 1 for aid in other_aids}
    tmp = Path(tempfile.mkdtemp(prefix="gradelib-bench-grading-"))
    root = tmp / "course"
    try:
        t0 = time.perf_counter()
        assignments.release([by_number[a[:2]] for a in main_aids + other_aids], root=root)
        release_s = time.perf_counter() - t0
        folders = make_class(root, main_aids + other_aids, per_lesson, tmp)
        tf = tensorflow_import() if not smoke else None
        runs, mismatches, profile = {}, [], Profile()
        for aid in main_aids:
            n = per_lesson[aid]
            entry = {"submissions": n}
            if not smoke:  # the same lesson with half the class: the difference is the cost of one more submission
                half = _first_students(folders[aid], n // 2, tmp)
                entry["half"] = n // 2
                entry["one_worker_half"] = grade_run(half, root, 1)
            one = grade_run(folders[aid], root, 1, profile=profile)
            entry["one_worker"] = one
            entry["breakdown"] = breakdown(profile, aid, n, one)
            if not smoke:
                entry["workers_half"] = grade_run(half, root, args.workers)
                serial = Profile()
                many = grade_run(folders[aid], root, args.workers, profile=serial)
                entry["workers"] = many
                # this process's part of the parallel run: collect, the second autograde pass writing the
                # gradebook from the scored copies, feedback, export (the pool scores in between)
                entry["serial_part_s"] = sum(serial.total(k) for k in ("collect", "autograde", "feedback", "export", "exercise_scores"))
                if many["grades"] != one["grades"]:
                    mismatches.append(f"{aid}: {args.workers} workers gave other grades than 1 worker")
            runs[aid] = entry
        dask = None
        if not smoke and not args.no_dask:
            combined = tmp / "subs_dask"
            for aid in main_aids:
                shutil.copytree(folders[aid], combined, dirs_exist_ok=True)
            dask = grade_run(combined, root, args.workers, scheduler="local")
            expected = sorted(g for aid in main_aids for g in runs[aid]["one_worker"]["grades"])
            dask["identical_to_one_worker"] = dask["grades"] == expected
            if not dask["identical_to_one_worker"]:
                mismatches.append("the Dask LocalCluster gave other grades than 1 worker")
        others = {}
        for aid in other_aids:  # each lesson graded on its own: its wall and CPU seconds, fixed costs included
            run = grade_run(folders[aid], root, 1)
            others[aid] = {"one_worker_s": run["wall_s"], "cpu_s": run["cpu_s"], "load": [run["load_before"], run["load_after"]],
                           "problems": run["problems"], "scores": _score_summary(run["grades"])}
        try:
            payload, markdown = summarise(runs, dask, others, tf, release_s, args, smoke, mismatches)
        except Exception:  # keep the measurements of a long run
            raw = Path(tempfile.gettempdir()) / "gradelib-bench-grading-raw.json"
            raw.write_text(json.dumps({"runs": runs, "dask": dask, "others": others, "tf": tf, "release_s": release_s}, default=str))
            print(f"summary failed; measurements in {raw}", file=sys.stderr)
            raise
        path = write_results("grading", payload, smoke, markdown)
        print(markdown)
        print(f"written: {path}")
        if mismatches:
            raise SystemExit("grades differ with the number of workers: " + "; ".join(mismatches))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _score_summary(grades: list) -> dict:
    """Per student: autograded points and their maximum (written answers, manual, left out)."""
    out: dict = {}
    for student, _, exercise, score, max_score in grades:
        if "written" in exercise:
            continue
        got, top = out.get(student, (0.0, 0.0))
        out[student] = (got + float(score), top + float(max_score))
    return {s: f"{g:g}/{m:g}" for s, (g, m) in sorted(out.items())}


def _linear(full: dict, half: dict, n: int, k: int, key: str = "wall_s") -> tuple:
    """``(fixed, per submission)`` of a run's ``key`` (wall or CPU seconds) as ``fixed + count * per``, from runs of ``n``
    and ``k`` submissions (None when the difference is not positive: the load changed more than a submission costs)."""
    per = (full[key] - half[key]) / (n - k)
    return (max(full[key] - n * per, 0.0), per) if per > 0 else (None, None)


def _idle_model(row: dict, count: int) -> tuple:
    """``(one-worker s, two-worker s)`` for ``count`` submissions on an idle 2-core machine, from CPU seconds: one worker
    keeps one core busy (its time is its CPU seconds); two workers spread all but the serial part (this process's
    collect, second autograde pass, feedback, export: its wall seconds per submission) over the 2 cores."""
    one = row["one_worker_cpu_fixed_s"] + count * row["one_worker_cpu_marginal_s"]
    serial = count * row["serial_part_s"] / row["submissions"]
    total = row["workers_cpu_fixed_s"] + count * row["workers_cpu_marginal_s"]
    return one, serial + max(total - serial, 0.0) / 2


def summarise(runs, dask, others, tf, release_s, args, smoke, mismatches):
    load = os.getloadavg()
    W = args.workers
    lessons_out = {}
    for aid, e in runs.items():
        n, one = e["submissions"], e["one_worker"]
        row = {"submissions": n, "one_worker_s_per_submission": one["wall_s"] / n, "cpu_s_per_submission": one["cpu_s"] / n,
               "one_worker_load": [one["load_before"], one["load_after"]], "scores": _score_summary(one["grades"]),
               "problems": one["problems"], "breakdown": e["breakdown"]}
        if "workers" in e:
            many, k = e["workers"], e["half"]
            f1, m1 = _linear(one, e["one_worker_half"], n, k)
            f2, m2 = _linear(many, e["workers_half"], n, k)
            row.update({"workers": W, "workers_s_per_submission": many["wall_s"] / n, "speedup": one["wall_s"] / many["wall_s"],
                        "workers_cpu_s_per_submission": many["cpu_s"] / n, "workers_load": [many["load_before"], many["load_after"]],
                        "identical_grades": many["grades"] == one["grades"], "serial_part_s": e["serial_part_s"],
                        "half_class": k, "one_worker_half_s": e["one_worker_half"]["wall_s"], "workers_half_s": e["workers_half"]["wall_s"],
                        "one_worker_fixed_s": f1, "one_worker_marginal_s": m1, "workers_fixed_s": f2, "workers_marginal_s": m2,
                        "marginal_speedup": m1 / m2 if m1 and m2 else None})
            c1 = _linear(one, e["one_worker_half"], n, k, "cpu_s")
            c2 = _linear(many, e["workers_half"], n, k, "cpu_s")
            if c1[1] is None or c2[1] is None:  # CPU seconds hardly depend on the load; if they do not grow, use the means
                c1, c2 = (0.0, one["cpu_s"] / n), (0.0, many["cpu_s"] / n)
            row.update({"one_worker_cpu_fixed_s": c1[0], "one_worker_cpu_marginal_s": c1[1], "workers_cpu_fixed_s": c2[0],
                        "workers_cpu_marginal_s": c2[1], "one_worker_half_cpu_s": e["one_worker_half"]["cpu_s"],
                        "workers_half_cpu_s": e["workers_half"]["cpu_s"]})
            t1, t2 = _idle_model(row, CLASS_SIZE)
            row.update({"idle_one_worker_s_200": t1, "idle_workers_s_200": t2, "idle_speedup_200": t1 / t2})
        lessons_out[aid] = row
    rows = list(lessons_out.values())
    loads = [v for r in rows for v in r["one_worker_load"] + r.get("workers_load", [])]
    speedup = marginal = None
    projected = {}
    if rows and "speedup" in rows[0]:
        speedup = sum(r["one_worker_s_per_submission"] * r["submissions"] for r in rows) / sum(r["workers_s_per_submission"] * r["submissions"] for r in rows)
        if all(r["marginal_speedup"] for r in rows):
            marginal = sum(r["one_worker_marginal_s"] for r in rows) / sum(r["workers_marginal_s"] for r in rows)
        ratio = marginal or speedup
        minutes = {}  # minutes for CLASS_SIZE students on W workers, per lesson
        for aid, r in lessons_out.items():
            if r["marginal_speedup"]:
                minutes[aid] = (r["workers_fixed_s"] + CLASS_SIZE * r["workers_marginal_s"]) / 60
            else:  # no usable marginal cost: the mean over this run's submissions, fixed costs included
                minutes[aid] = CLASS_SIZE * r["workers_s_per_submission"] / 60
        for aid, o in others.items():  # one submission on one worker (its fixed costs included), over the measured speed-up
            minutes[aid] = CLASS_SIZE * o["one_worker_s"] / ratio / 60
        # an idle machine, modelled from CPU seconds (_idle_model); the other lessons: their one-submission CPU seconds
        # over the idle speed-up of 02, 04, 05 together
        idle = {aid: _idle_model(r, CLASS_SIZE)[1] / 60 for aid, r in lessons_out.items()}
        idle_speedup = sum(r["idle_one_worker_s_200"] for r in rows) / sum(r["idle_workers_s_200"] for r in rows)
        for aid, o in others.items():
            idle[aid] = CLASS_SIZE * o["cpu_s"] / idle_speedup / 60
        first_four = [a for a in minutes if a[:2] in ("02", "03", "04", "05")]
        if len(first_four) == 4:
            projected["lessons_02_05_min"] = sum(minutes[a] for a in first_four)
            projected["lessons_02_05_idle_min"] = sum(idle[a] for a in first_four)
        if len(minutes) == 13:
            projected["all_13_lessons_min"] = sum(minutes.values())
            projected["all_13_lessons_idle_min"] = sum(idle.values())
        projected["minutes_per_lesson"] = minutes
        projected["idle_minutes_per_lesson"] = idle
        projected["idle_speedup_200"] = idle_speedup
        projected["speedup_used_for_other_lessons"] = ratio
    payload = {"baseline": BASELINE, "smoke": smoke, "class_size_projected": CLASS_SIZE, "release_s": release_s,
               "tensorflow_import": tf, "lessons": lessons_out, "speedup": speedup, "marginal_speedup": marginal,
               "goal_speedup": GOAL_SPEEDUP, "goal_minutes_lessons_02_05": GOAL_MINUTES, "projected": projected,
               "dask_local_cluster": None if dask is None else {k: v for k, v in dask.items() if k != "grades"},
               "other_lessons_one_submission": others, "mismatches": mismatches, "load_average_end": load,
               "load_during_runs": [min(loads), max(loads)], "loaded": max(loads) > (os.cpu_count() or 1) + 0.5}
    return payload, _markdown(payload, runs, W, smoke)


def _f(value, digits=1) -> str:
    return "--" if value is None else f"{value:.{digits}f}"


def _markdown(payload, runs, W, smoke) -> str:
    lessons_out, projected = payload["lessons"], payload["projected"]
    counts = ", ".join(f"{r['submissions']} x {aid[:2]}" for aid, r in lessons_out.items())
    others = payload["other_lessons_one_submission"]
    lines = [f"# Grading benchmark ({'smoke: ' if smoke else ''}{counts}{' + 1 x each other lesson' if others else ''})", "",
             f"Baseline: {BASELINE}.", ""]
    if smoke:
        lines += ["| lesson | submissions | 1 worker s/sub | CPU s/sub |", "|---|---|---|---|"]
        lines += [f"| {aid[:2]} | {r['submissions']} | {r['one_worker_s_per_submission']:.1f} | {r['cpu_s_per_submission']:.1f} |"
                  for aid, r in lessons_out.items()]
    else:
        lines += ["Wall seconds: a run of the whole class (n) and of its first half (n/2); per submission = the mean over the class, "
                  "and the marginal cost (the difference of the two runs over n/2: one more submission, start-up excluded).", "",
                  f"| lesson | n | 1 worker s/sub | {W} workers s/sub | speed-up | 1 worker marginal s | {W} workers marginal s | "
                  f"marginal speed-up | {W} workers fixed s | CPU s/sub 1 / {W} workers | marginal CPU s 1 / {W} workers | serial part s | identical grades |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for aid, r in lessons_out.items():
            lines.append(f"| {aid[:2]} | {r['submissions']} | {r['one_worker_s_per_submission']:.1f} | {r['workers_s_per_submission']:.1f} | "
                         f"{r['speedup']:.2f}x | {_f(r['one_worker_marginal_s'])} | {_f(r['workers_marginal_s'])} | "
                         f"{_f(r['marginal_speedup'], 2)}x | {_f(r['workers_fixed_s'], 0)} | {r['cpu_s_per_submission']:.1f} / "
                         f"{r['workers_cpu_s_per_submission']:.1f} | {r['one_worker_cpu_marginal_s']:.1f} / {r['workers_cpu_marginal_s']:.1f} | {r['serial_part_s']:.0f} of {r['workers_s_per_submission'] * r['submissions']:.0f} | "
                         f"{'yes' if r['identical_grades'] else 'NO'} |")
        speedup, marginal = payload["speedup"], payload["marginal_speedup"]
        best = marginal or speedup
        lines += ["", f"Speed-up over lessons 02, 04, 05: **{speedup:.2f}x** over this class, **{_f(marginal, 2)}x** per additional submission, "
                  f"on {W} workers (goal >= {GOAL_SPEEDUP}x: {'met' if best >= GOAL_SPEEDUP else 'not met'}). The {W}-worker runs pay start-up "
                  "costs one worker does not (each pool worker starts a Python process and imports nbgrader, gradelib and, for 05, "
                  "TensorFlow; each submission is autograded in a private copy of the course, then again from the scored copy by this "
                  "process) and a serial part in this process (collect, that second autograde pass which writes the gradebook, feedback "
                  "HTML, export: the column above)."]
    if projected:
        lines += ["", f"Projected for {CLASS_SIZE} students on {W} workers, at this run's load (each measured lesson: its fixed seconds plus "
                  f"{CLASS_SIZE} marginal costs; the other lessons: one submission on one worker, over the speed-up "
                  f"{projected['speedup_used_for_other_lessons']:.2f}x):", ""]
        if "lessons_02_05_min" in projected:
            met = projected["lessons_02_05_min"] <= GOAL_MINUTES
            lines.append(f"- lessons 02-05: **{projected['lessons_02_05_min']:.0f} min** (goal {GOAL_MINUTES:.0f} min: {'met' if met else 'not met'} at this load)")
        if "all_13_lessons_min" in projected:
            lines.append(f"- all 13 lessons: **{projected['all_13_lessons_min']:.0f} min** ({projected['all_13_lessons_min'] / 60:.1f} h)")
        lines.append("- per lesson (min): " + ", ".join(f"{aid[:2]} {m:.0f}" for aid, m in sorted(projected["minutes_per_lesson"].items())))
        lines += ["", f"The same on an idle machine, modelled from CPU seconds (which hardly depend on other jobs' load): one worker keeps one "
                  f"core busy, so its time is its CPU seconds; {W} workers spread all but the serial part over the 2 cores (CPU seconds "
                  "of each run as fixed + per submission, from the two class sizes; the serial part at its measured wall seconds per "
                  f"submission). Speed-up for {CLASS_SIZE} students: "
                  + ", ".join(f"{aid[:2]} {r['idle_speedup_200']:.2f}x" for aid, r in lessons_out.items())
                  + f" ({projected['idle_speedup_200']:.2f}x together).", ""]
        if "lessons_02_05_idle_min" in projected:
            met = projected["lessons_02_05_idle_min"] <= GOAL_MINUTES
            lines.append(f"- lessons 02-05, idle: **{projected['lessons_02_05_idle_min']:.0f} min** (goal {GOAL_MINUTES:.0f} min: {'met' if met else 'not met'})")
        if "all_13_lessons_idle_min" in projected:
            lines.append(f"- all 13 lessons, idle: **{projected['all_13_lessons_idle_min']:.0f} min** ({projected['all_13_lessons_idle_min'] / 60:.1f} h)")
        lines.append("- per lesson, idle (min): " + ", ".join(f"{aid[:2]} {m:.0f}" for aid, m in sorted(projected["idle_minutes_per_lesson"].items())))
    dask = payload["dask_local_cluster"]
    if dask is not None:
        lines += ["", f"Dask LocalCluster ({W} one-thread workers, `scheduler=\"local\"`), the {dask['submissions']} submissions of 02, 04, 05 in one "
                  f"run: {dask['wall_s']:.0f} s ({dask['wall_s'] / dask['submissions']:.1f} s/sub), grades "
                  f"{'identical to one worker' if dask['identical_to_one_worker'] else 'DIFFERENT from one worker'}."]
    parts = next(iter(lessons_out.values()))["breakdown"]["seconds_per_submission"]
    lines += ["", "Where a submission's time goes (one worker, wall seconds per submission):", "",
              "| lesson | " + " | ".join(parts) + " | total |", "|---|" + "---|" * (len(parts) + 1)]
    for aid, r in lessons_out.items():
        lines.append(f"| {aid[:2]} | " + " | ".join(f"{v:.1f}" for v in r["breakdown"]["seconds_per_submission"].values())
                     + f" | {r['breakdown']['total']:.1f} |")
    for aid, r in lessons_out.items():
        cells = "; ".join(f"`{c['first_line']}` {c['seconds_per_submission']:.1f} s" for c in r["breakdown"]["slowest_cells"])
        lines.append(f"\nSlowest cells of {aid[:2]}: {cells}. Autograded scores: {', '.join(f'{s} {v}' for s, v in r['scores'].items())}.")
    tf = payload["tensorflow_import"]
    if tf:
        lines += ["", f"`import tensorflow` in a fresh process with the runner's environment: {tf['cpu_s']:.1f} CPU-s, {tf['wall_s']:.1f} s wall "
                  "(paid once per lesson 05 submission, in the first cell that builds a layer, `th = np.deg2rad(20.0)`; the runner "
                  "imports numpy and gradelib when it starts, so the lessons' first cells cost little)."]
    if others:
        lines += ["", "Other lessons, one worked submission each, graded alone on one worker (wall s / CPU s, autograded score): "
                  + ", ".join(f"{aid[:2]} {o['one_worker_s']:.0f} / {o['cpu_s']:.0f} ({', '.join(o['scores'].values()) or 'no checks'})"
                              for aid, o in others.items()) + "."]
    lines += ["", f"Release of the lessons (nbgrader generate_assignment, not grading): {payload['release_s']:.0f} s."]
    if payload["mismatches"]:
        lines += ["", "**Grades differed**: " + "; ".join(payload["mismatches"])]
    load = payload["load_average_end"]
    loads = payload["load_during_runs"]
    lines += ["", f"Machine: {os.cpu_count()} cores; load average {min(loads):.1f}-{max(loads):.1f} (1 min) during the runs, "
              f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) at the end"
              + (": **timed under load** (other jobs share the cores): wall times are inflated and the speed-ups are rough (the runs "
                 "compared ran at different moments of other jobs' load); CPU seconds are the steadier cost." if payload["loaded"] else ".")]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
