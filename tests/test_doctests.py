"""The examples in gradelib's docstrings are run as tests (ModernRobotics style: input and output)."""

import doctest
import importlib

import pytest

MODULES = ["geometry", "closure", "planar", "socp", "validation", "course.markers", "course.build", "shipped_data", "course.assignments", "course.scoring", "control", "servo", "phys101", "metrics", "widgets", "planning", "sim.engine", "sim.trial", "bandits", "checks.quizzes"]  # grasp_dataset, gqcnn, stats, course.gradebook: their own test files run their doctests


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f"gradelib.{name}")
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
    assert result.attempted > 0


def test_instructor_hidden_examples():
    """The instructor's hidden-case registry (outside the package) documents itself the same way."""
    import instructor.hidden

    result = doctest.testmod(instructor.hidden, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0
