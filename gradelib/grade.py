"""Grade a folder of submitted student notebooks: ``python -m gradelib.grade SUBMISSIONS/``.

Every ``*.ipynb`` below the folder is executed in isolation (its own kernel, working directory a
fresh temporary copy, a time limit per cell: a hanging cell is interrupted and the rest runs), up to
``workers`` at a time (``--workers``; while one submission hangs, the others run). Each ``gradelib.checks`` call in it
appends its score to a private file (``GRADELIB_SCORES``, set in that kernel's environment only); after the run the grader writes one CSV
row per (notebook, exercise) with the score and total. The expected exercises come from the
reference lesson with the same number prefix (``02_...``), so an exercise whose cell crashed,
hung or was deleted scores 0 of its total, and the other notebooks are still graded.

Output: ``SUBMISSIONS/grades.csv`` (or ``--out FILE``) with columns
``notebook, exercise, score, total, status``.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import json
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

from .course import NOTEBOOKS, lessons

__all__ = ["expected_exercises", "grade_notebook", "grade_folder"]

CHECK_CALL = re.compile(r"checks\.(check_[a-z0-9_]+)\(|checks\.quiz\(\s*[\"']([0-9.]+)[\"']")


def expected_exercises(lesson_prefix: str) -> dict:
    """``{exercise: total}`` for the reference lesson whose name starts with ``lesson_prefix``."""
    from . import checks

    matches = [p for p in lessons(NOTEBOOKS) if p.name.startswith(lesson_prefix)]
    if not matches:
        return {}
    nb = json.loads(matches[0].read_text())
    found = {}
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        for check, qid in CHECK_CALL.findall("".join(cell["source"])):
            if check:
                found[check] = len(checks.ALL_CASES[check]())
            else:
                found[f"quiz {qid}"] = 1
    return found


def grade_notebook(path: Path, cell_timeout: int = 120) -> list[dict]:
    """Execute one submission and return its rows (see the module docstring)."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    path = Path(path)
    prefix = path.name[:3]
    expected = expected_exercises(prefix) if re.fullmatch(r"\d\d_", prefix) else {}
    status = "ran"
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp) / path.name
        shutil.copy(path, work)
        scores = Path(tmp) / "scores.jsonl"
        # the kernel's own environment (not this process's): submissions graded at the same time
        # each write to their own file
        env = dict(os.environ, GRADELIB_SCORES=str(scores))
        try:
            nb = nbformat.read(work, as_version=4)
            # a cell that errors is recorded and the next cells still run; a cell that hangs past
            # cell_timeout is interrupted (its checks score 0) and the next cells still run
            client = NotebookClient(nb, timeout=cell_timeout, kernel_name="python3", allow_errors=True,
                                    interrupt_on_timeout=True, resources={"metadata": {"path": tmp}})
            try:
                client.execute(env=env)
            except CellTimeoutError:
                status = "timed out"
            except DeadKernelError:
                status = "kernel died"
            except Exception as exc:  # kernel failure: grade what ran
                status = f"failed: {type(exc).__name__}"
        except Exception as exc:
            status = f"unreadable: {type(exc).__name__}"
        got = {}
        if scores.exists():
            for line in scores.read_text().splitlines():
                record = json.loads(line)
                got[record["check"]] = record  # the last run of a check counts
    rows = []
    for exercise in sorted(set(expected) | set(got)):
        record = got.get(exercise)
        total = expected.get(exercise, record["total"] if record else 0)
        rows.append({
            "notebook": path.name,
            "exercise": exercise,
            "score": record["score"] if record else 0,
            "total": total,
            "status": status if record else f"did not run ({status})",
        })
    if not rows:
        rows.append({"notebook": path.name, "exercise": "", "score": 0, "total": 0, "status": status})
    return rows


def grade_folder(folder: Path, out: Path | None = None, cell_timeout: int = 120, workers: int = 1) -> Path:
    """Grade every notebook below ``folder`` and write the CSV; returns its path.

    ``workers`` submissions are executed at the same time (one kernel each; threads wait on the
    kernels). The CSV is the same for any ``workers``: rows in the order of the sorted paths.
    """
    from .validation import as_count

    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"folder must be a directory of submitted notebooks, got {folder}")
    workers = as_count(workers, "workers", minimum=1)
    out = Path(out) if out else folder / "grades.csv"
    paths = [p for p in sorted(folder.rglob("*.ipynb")) if ".ipynb_checkpoints" not in p.parts]
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(grade_notebook, path, cell_timeout) for path in paths]
        rows = []
        for path, future in zip(paths, futures):  # in sorted-path order, whatever finishes first
            rows.extend(future.result())
            print(f"graded {path.relative_to(folder)}", flush=True)
    with open(out, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=["notebook", "exercise", "score", "total", "status"])
        writer.writeheader()
        writer.writerows(rows)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Grade submitted course notebooks into a CSV.")
    parser.add_argument("folder", type=Path)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--cell-timeout", type=int, default=120, help="seconds per cell")
    parser.add_argument("--workers", type=int, default=1, help="submissions executed at the same time")
    args = parser.parse_args(argv)
    try:
        path = grade_folder(args.folder, args.out, args.cell_timeout, args.workers)
    except ValueError as err:
        print(err, file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
