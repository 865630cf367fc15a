"""Fixtures shared by the tests of gradelib.sim."""

import pytest

from gradelib import sim


@pytest.fixture(scope="module")
def bar():
    """The course's 0.5 kg bar (:func:`gradelib.sim.bar`), made once per test module."""
    return sim.bar()
