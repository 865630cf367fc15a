"""Issue 28: widget cells whose execute_reply a headless nbclient client sleeps through.

Baseline: nbclient's own ``NotebookClient`` (what ``jupyter nbconvert --execute`` uses, and what the
course build and ``tests/course/test_release.py`` used before issue 28). Compared with the course's client,
``gradelib.widgets.notebook_client`` (what ``gradelib.course.build.execute`` uses now).

Micro loops (one kernel each, many cells, a short per-cell timeout ``T``; a cell "stalls" when it
returns only at its timeout, which nbclient does without an error when the reply was there all along):

* ``captured``: the widget builders' former pattern (``with out: out.clear_output(wait=True);
  grasp_force_view(...); plt.show()``), with the client made to lag 50 ms behind the kernel while it
  handles the captured figure (``OutputWidget.output`` delayed: what a loaded machine does now and then).
* ``builders``: today's ``grasp_force_widget`` and ``closure_widget`` (figures set as Output state)
  under the same lag, with the baseline client.
* ``displays``: 100 ``display()`` calls captured by an Output widget per cell, no injected lag.

Then the experiment of the issue: student copies (``gradelib.course.assignments.student_notebook``, nbgrader's copy in memory) of lessons
04 and 03 (100 runs each) and 05 (20 runs) executed end to end with the course's client under
``GRADELIB_SMOKE=1 GRADELIB_FAST=1`` (as ``tests/course/test_release.py``), one fresh kernel per run: wall
time per run (with the 1-minute load average after it), each cell's time against that cell's median over
the runs, the widget cell's time, and the runs over twice the median. The lessons' runs are
interleaved, so that they share the machine's load drift.

    python benchmarks/stall.py            # full run (about an hour on a loaded 2-core machine)
    python benchmarks/stall.py --smoke    # under a minute: 2 cells per micro loop, one lesson-04 copy
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

import nbformat  # noqa: E402
from nbclient import NotebookClient  # noqa: E402
from nbclient import output_widget  # noqa: E402

from gradelib import widgets  # noqa: E402
from gradelib.course.build import NOTEBOOKS  # noqa: E402
from gradelib.course.assignments import student_notebook  # noqa: E402

BASELINE = "nbclient.NotebookClient (nbclient 0.11, as jupyter nbconvert --execute)"
LAG = 0.05
SETUP = "import matplotlib.pyplot as plt\n%matplotlib inline\nimport ipywidgets as W\nfrom IPython.display import display\n" \
        "from gradelib.widgets import closure_widget, grasp_force_view, grasp_force_widget"
CAPTURED = """out = W.Output()
with out:
    out.clear_output(wait=True)
    grasp_force_view(-90.0, 1.0, 0.8)
    plt.show()
W.VBox([W.FloatSlider(), out])"""
DISPLAYS = "out = W.Output()\ndisplay(out)\nwith out:\n    for i in range(100):\n        display(i)"
LESSONS = {"04": "04_grasp_force_optimization.ipynb", "03": "03_force_closure.ipynb", "05": "05_learning_intuitive_physics.ipynb"}


def _make_client(kind, nb, timeout, **hooks):
    if kind == "baseline":
        return NotebookClient(nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}, **hooks)
    return widgets.notebook_client(nb, NOTEBOOKS / "x.ipynb", timeout=timeout, **hooks)


def micro_loop(kind, sources, timeout, runs=1):
    """Cell times (s) of ``sources`` after SETUP in one kernel per run."""
    times = []
    for _ in range(runs):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(SETUP)] + [nbformat.v4.new_code_cell(s) for s in sources])
        client = _make_client(kind, nb, timeout)
        with client.setup_kernel():
            for i, cell in enumerate(nb.cells):
                start = time.monotonic()
                client.execute_cell(cell, i)
                if i:
                    times.append(time.monotonic() - start)
    stalls = sum(t >= 0.95 * timeout for t in times)
    return {"client": kind, "cells": len(times), "timeout_s": timeout, "stalls": stalls, "median_s": statistics.median(times),
            "max_s": max(times)}


class lagging_client:
    """Delay nbclient's Output-widget mimic by ``LAG`` s each time it receives captured output."""

    def __enter__(self):
        self.orig = output_widget.OutputWidget.output

        def output(mimic, *args, **kwargs):
            time.sleep(LAG)
            return self.orig(mimic, *args, **kwargs)

        output_widget.OutputWidget.output = output

    def __exit__(self, *exc):
        output_widget.OutputWidget.output = self.orig


def student_run(lesson):
    """One end-to-end run of a lesson's student copy: wall time and each code cell's time (s)."""
    path = NOTEBOOKS / LESSONS[lesson]
    nb = student_notebook(nbformat.read(path, as_version=4), path.stem[:2], path.name)
    starts, cell_times = {}, {}
    hooks = {"on_cell_execute": lambda cell, cell_index: starts.__setitem__(cell_index, time.monotonic()),
             "on_cell_executed": lambda cell, cell_index, execute_reply: cell_times.__setitem__(
                 cell_index, time.monotonic() - starts[cell_index])}
    start = time.monotonic()
    widgets.notebook_client(nb, path, timeout=600, **hooks).execute()  # as gradelib.course.build.execute, plus timing hooks
    total = time.monotonic() - start
    assert not any(o.get("output_type") == "error" for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    widget = [i for i in cell_times if widgets.is_widget_cell(nb.cells[i].source)]
    return {"s": total, "load": os.getloadavg()[0], "cells": cell_times, "widget_cells": widget}


def summarise(lesson, runs):
    """Totals against their median; each cell's time against that cell's median over the runs (a stall is
    one cell waiting many times its usual time, whatever the load did to the whole run)."""
    totals = [r["s"] for r in runs]
    med = statistics.median(totals)
    cell_median = {i: statistics.median(r["cells"][i] for r in runs) for i in runs[0]["cells"]}
    worst = max(((r["cells"][i] - cell_median[i], i, r["cells"][i], cell_median[i]) for r in runs for i in r["cells"]))
    slowest = max(runs, key=lambda r: r["s"])
    widget = [r["cells"][i] for r in runs for i in r["widget_cells"]]
    return {"lesson": lesson, "runs": len(runs), "median_s": med, "max_s": max(totals), "min_s": min(totals),
            "over_twice_median": sum(t > 2 * med for t in totals),
            "slowest_run": {"s": slowest["s"], "load": slowest["load"], "its_slowest_cell_s": max(slowest["cells"].values())},
            "largest_cell_excess": {"cell": worst[1], "s": worst[2], "cell_median_s": worst[3]},
            "widget_cell_median_s": statistics.median(widget), "widget_cell_max_s": max(widget),
            "run_s": [round(t, 2) for t in totals], "run_load": [round(r["load"], 1) for r in runs]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--runs", type=int, nargs=3, default=None, metavar=("L04", "L03", "L05"),
                        help="student-copy runs of lessons 04, 03 and 05 (default 100 100 20; smoke 1 0 0)")
    args = parser.parse_args()
    runs = args.runs or ([1, 0, 0] if args.smoke else [100, 100, 20])
    cells, timeout = (2, 3) if args.smoke else (30, 5)
    os.environ.update(GRADELIB_SMOKE="1", GRADELIB_FAST="1")
    load = [os.getloadavg()[0]]
    micro = []
    with lagging_client():
        for kind in ("baseline", "course"):
            micro.append({"loop": "captured", "lag_s": LAG, **micro_loop(kind, [CAPTURED] * cells, timeout)})
        builders = ["grasp_force_widget(mu=0.8)", "closure_widget(positions=(0.5, 2.25, 1.5), mu=0.0)"] * (cells // 2)
        micro.append({"loop": "builders", "lag_s": LAG, **micro_loop("baseline", builders, timeout)})
    for kind in ("baseline", "course"):
        micro.append({"loop": "displays", "lag_s": 0.0, **micro_loop(kind, [DISPLAYS] * 3, 10, runs=1 if args.smoke else 5)})
    load.append(os.getloadavg()[0])
    # interleaved (04, 03, then 05 on every fifth round) so that the lessons share the machine's load drift
    done = {lesson: [] for lesson in LESSONS}
    wanted = dict(zip(LESSONS, runs))
    for k in range(max(runs)):
        for lesson in LESSONS:
            if len(done[lesson]) < wanted[lesson] and (k * wanted[lesson]) // max(runs) >= len(done[lesson]):
                done[lesson].append(student_run(lesson))
                print(f"lesson {lesson} run {len(done[lesson])}: {done[lesson][-1]['s']:.1f} s", file=sys.stderr, flush=True)
    load.append(os.getloadavg()[0])
    copies = [summarise(lesson, done[lesson]) for lesson in LESSONS if done[lesson]]
    lines = ["# Widget cells and headless execution (issue 28)", "",
             f"Baseline: {BASELINE}; course: `gradelib.widgets.notebook_client`. Load average (1 min) during the run: "
             f"{min(load):.1f}-{max(load):.1f} on {os.cpu_count()} cores.", "",
             "Micro loops: a cell stalls when it returns only at its timeout (the reply was there all along).", "",
             "| loop | client | injected lag s | cells | timeout s | stalls | median s | max s |", "|---|---|---|---|---|---|---|---|"]
    for m in micro:
        lines.append(f"| {m['loop']} | {m['client']} | {m['lag_s']} | {m['cells']} | {m['timeout_s']} | {m['stalls']} | "
                     f"{m['median_s']:.2f} | {m['max_s']:.2f} |")
    lines += ["", "Student copies, course client, `GRADELIB_SMOKE=1 GRADELIB_FAST=1`, one kernel per run:", "",
              "| lesson | runs | median s | max s | runs over 2x median | slowest run: load, its slowest cell s | "
              "largest excess of a cell over its median: s vs median s | widget cell median s | widget cell max s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for c in copies:
        sr, ex = c["slowest_run"], c["largest_cell_excess"]
        lines.append(f"| {c['lesson']} | {c['runs']} | {c['median_s']:.1f} | {c['max_s']:.1f} | {c['over_twice_median']} | "
                     f"{sr['load']:.1f}, {sr['its_slowest_cell_s']:.1f} | cell {ex['cell']}: {ex['s']:.1f} vs {ex['cell_median_s']:.1f} | "
                     f"{c['widget_cell_median_s']:.2f} | {c['widget_cell_max_s']:.2f} |")
    path = write_results("stall", {"baseline": BASELINE, "micro": micro, "student_copies": copies,
                                   "load_average": load}, args.smoke, "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(path)


if __name__ == "__main__":
    main()
