"""Shared test settings: a headless matplotlib backend for the test process (not for nbval kernels)."""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
os.environ.setdefault("GRADELIB_FIGURE_DIR", str(ROOT / "build" / "test-figures"))


def rows(result):
    """A check result's rows as ``{label: (status, message)}``."""
    return {label: (status, message) for label, status, message in result.rows}


def failed_with(result, case_label, hint_fragment):
    """True when case ``case_label`` failed (or raised) and its message contains ``hint_fragment``."""
    status, message = rows(result)[case_label]
    return status in ("FAILED", "error") and hint_fragment in message


# The slowest files first, so that `pytest -n 2 --dist loadfile` (make test) starts them early and
# the two workers finish together (measured: lesson 05 trains for minutes, the student copies run
# every lesson, the browser test starts JupyterLab and Chromium).
SLOW_FIRST = ["05_learning_intuitive_physics.ipynb", "test_release.py", "11_simulated_grasp_trials.ipynb", "test_browser.py",
              "test_sim.py", "test_grade.py", "test_benchmarks.py", "07_grasp_planning_on_meshes.ipynb", "06_grasp_quality_metrics.ipynb"]


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(Path(str(item.fspath)).name, len(rank)))  # stable: file order kept otherwise
