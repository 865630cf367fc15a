"""The committed lessons: stored as clean runs, with the figures they claim in figures/."""

import json
import re
from pathlib import Path

import pytest

from gradelib.course import lessons, notebook_problems

ROOT = Path(__file__).resolve().parents[1]
LESSONS = lessons(ROOT / "notebooks")
EXPECTED = [
    "00_course_map",
    "01_wrenches_and_friction_cones",
    "02_form_closure",
    "03_force_closure",
    "04_grasp_force_optimization",
    "05_learning_intuitive_physics",
    "06_grasp_quality_metrics",
    "07_grasp_planning_on_meshes",
    "08_antipodal_grasps_from_point_clouds",
    "09_force_and_impedance_control",
    "10_visual_servoing",
    "11_simulated_grasp_trials",
]


def test_lessons_present_in_order():
    stems = [p.stem for p in LESSONS]
    assert stems[: len(EXPECTED)] == EXPECTED


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_notebook_is_a_clean_top_to_bottom_run(path):
    assert notebook_problems(path) == []


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_lesson_has_objectives_time_and_checked_cells(path):
    nb = json.loads(path.read_text())
    text = "\n".join("".join(c["source"]) for c in nb["cells"])
    assert "Learning objectives" in text and "Expected time" in text
    assert "# NBVAL_CHECK_OUTPUT" in text
    if path.stem != "00_course_map":
        assert text.count("### BEGIN SOLUTION") == text.count("### END SOLUTION") >= 1
        assert "checks.check_" in text


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_claimed_figures_are_committed(path):
    text = path.read_text()
    names = re.findall(r'save_figure\(fig, \\"([a-z0-9_\-]+)\\"\)', text)
    if path.stem != "00_course_map":
        assert names, "every lesson after 00 saves at least one figure"
    for name in names:
        assert (ROOT / "figures" / f"{name}.png").is_file(), f"{name}.png missing: run make course"


def test_checked_cells_free_of_noise():
    for path in LESSONS:
        nb = json.loads(path.read_text())
        for cell in nb["cells"]:
            if cell["cell_type"] == "code" and "NBVAL_CHECK_OUTPUT" in "".join(cell["source"]):
                for out in cell.get("outputs", []):
                    assert out.get("name") != "stderr", f"{path.stem}: stderr in a checked cell"
                    assert "image/png" not in out.get("data", {}), f"{path.stem}: figure in a checked cell"


def test_no_lesson_reads_outside_the_repository():
    """Lessons use the shipped data/ (gradelib.datasets); no cell names a folder beside the repository."""
    for path in LESSONS:
        for cell in json.loads(path.read_text())["cells"]:
            source = "".join(cell["source"])
            assert "shared/data" not in source and "REFERENCE_DATA" not in source, f"{path.stem}: {source[:60]}"
            assert "local-only" not in cell.get("metadata", {}).get("tags", []), path.stem
