"""Shared test settings: a headless matplotlib backend for the test process (not for nbval kernels)."""

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
os.environ.setdefault("GRADELIB_FIGURE_DIR", str(ROOT / "build" / "test-figures"))


def pytest_configure(config):
    config.addinivalue_line("markers", "guarded: run with the checks' forbidden references refused (as students and the grader run)")


@pytest.fixture(autouse=True)
def _references_allowed(request):
    """Tests pass gradelib's own references (and mistakes built on them) to the checks: allow them,
    except in tests marked ``guarded``, which test the refusal itself."""
    if request.node.get_closest_marker("guarded"):
        yield
        return
    from gradelib.checks import framework

    with framework.references_allowed():
        yield


@pytest.fixture
def hidden_cases():
    """The instructor's hidden cases registered with the checks for one test (then forgotten)."""
    from gradelib.checks import framework
    import instructor.hidden

    framework.clear_hidden()
    found = instructor.hidden.register_all()
    yield found
    framework.clear_hidden()


def rows(result):
    """A check result's rows as ``{label: (status, message)}``."""
    return {label: (status, message) for label, status, message in result.rows}


def failed_with(result, case_label, hint_fragment):
    """True when case ``case_label`` failed (or raised) and its message contains ``hint_fragment``."""
    status, message = rows(result)[case_label]
    return status in ("FAILED", "error") and hint_fragment in message


# The slowest work first, so that `pytest -n auto --dist loadgroup --no-loadscope-reorder` (make test)
# starts it early and the workers finish together (measured: lesson 05 trains, the student copies run
# every lesson, the browser test starts JupyterLab and Chromium). Without --no-loadscope-reorder xdist
# would reorder the work by the number of tests in each file and start the long notebooks last.
SLOW_FIRST = ["05_learning_intuitive_physics.ipynb", "11_simulated_grasp_trials.ipynb", "test_release.py", "test_benchmarks.py",
              "test_browser.py", "12_robust_grasp_planning_at_scale.ipynb", "test_physics.py", "test_fuzz.py", "test_engine.py", "test_trial.py",
              "test_assignments.py", "test_grading.py", "test_grasp_dataset.py", "test_student_copies.py", "test_closure.py", "test_planar.py", "test_gqcnn.py",
              "07_grasp_planning_on_meshes.ipynb", "06_grasp_quality_metrics.ipynb"]

# Tests that are each as long as a whole file (one student copy executed per lesson, one benchmark script's smoke run): each is its own
# unit of work, so the workers can share them. Everything else runs file by file (a notebook's cells
# share one kernel; a test file's module fixtures are built once).
SPLIT = {"test_release.py::test_student_notebook_runs_with_every_check_not_attempted",
         "test_benchmarks.py::test_benchmark_smoke_run"}  # each smoke run is its own subprocess


def _group(item) -> str:
    path = Path(str(item.fspath)).name
    base = item.nodeid.split("[", 1)[0].rsplit("/", 1)[-1]
    if base in SPLIT:
        return path + "::" + item.nodeid.split("[", 1)[-1].rstrip("]").replace("[", "_").replace("@", "_")
    return path


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(Path(str(item.fspath)).name, len(rank)))  # stable: file order kept otherwise
    for item in items:
        item.add_marker(pytest.mark.xdist_group(_group(item)))
