"""The check framework's guards (issue 25): forbidden references refused by any name, hidden cases only where
registered, and the diagnosis of catalogued mistakes (issue 26)."""

import numpy as np
import pytest

from gradelib import checks, closure, socp
from gradelib.checks import framework
from gradelib.checks.framework import Case, Mistake, diagnoses, forbidding, run_check


def right_wrench(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    if f.size == 2:
        return np.array([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    return np.concatenate([f, np.cross(p, f)])


@pytest.mark.guarded
@pytest.mark.parametrize("answer", [
    closure.wrench,                                   # the reference itself
    lambda f, p: closure.wrench(f, p),                # called by its module path
    lambda f, p: __import__("gradelib.geometry", fromlist=["wrench"]).wrench(f, p),  # another module, imported late
])
def test_a_reference_scores_zero_by_any_name(answer):
    result = checks.check_wrench(answer)
    assert result.score == 0 and result.total == 3
    assert all("this exercise asks you to write it yourself" in message for _, _, message in result.rows)


@pytest.mark.guarded
def test_an_answer_that_catches_the_refusal_still_fails():
    def sly(f, p):
        try:
            return closure.wrench(f, p)
        except Exception:
            return right_wrench(f, p)

    result = checks.check_wrench(sly)
    assert result.score == 0 and "course's own reference" in result.rows[0][2]


@pytest.mark.guarded
def test_the_guard_is_lifted_after_the_check():
    checks.check_wrench(closure.wrench)
    assert np.allclose(closure.wrench([1.0, 0.0], [0.0, 1.0]), [1.0, 0.0, -1.0])
    assert checks.check_wrench(right_wrench).score == 3


@pytest.mark.guarded
def test_a_guarded_class_refuses_its_own_methods():
    class Base:
        def __init__(self, x):
            self.x = x

        def value(self):
            return self.x

    import types
    module = types.ModuleType("gradelib_fake_module")
    module.Base = Base
    import sys
    sys.modules["gradelib_fake_module"] = module
    try:
        with forbidding(["gradelib_fake_module.Base"]):
            with pytest.raises(framework.ReferenceUsedError, match="write it yourself"):
                type("Sub", (Base,), {})(1)
        assert Base(2).value() == 2
    finally:
        del sys.modules["gradelib_fake_module"]


@pytest.mark.guarded
def test_closures_and_defaults_are_restored():
    before = socp.grasp_map.__code__
    with forbidding(["gradelib.socp.grasp_map", "gradelib.socp.grasp_map"]):  # nested names: guarded once
        assert socp.grasp_map.__code__ is not before
    assert socp.grasp_map.__code__ is before


def test_every_forbidden_name_resolves():
    import gradelib.physics  # noqa: F401  (its layer class is built on first access)

    assert {"check_wrench", "check_grasp_map", "check_form_closure", "check_loss"} <= set(framework.FORBIDDEN)
    for title, names in framework.FORBIDDEN.items():
        assert hasattr(checks, title), title
        for dotted in names:
            assert framework._functions_of(framework._resolve(dotted)), (title, dotted)


def test_hidden_cases_run_only_where_registered():
    framework.clear_hidden()
    visible = checks.check_wrench(right_wrench)
    assert visible.total == 3 and not any(label.startswith("hidden") for label, _, _ in visible.rows)
    import instructor.hidden

    instructor.hidden.register_all()
    try:
        graded = checks.check_wrench(right_wrench)
        assert graded.total == 5 and graded.score == 5
        assert [label for label, _, _ in graded.rows][-2:] == ["hidden case 1", "hidden case 2"]
    finally:
        framework.clear_hidden()


def test_observing_records_values_and_leaves_hidden_cases_unjudged():
    hidden = Case("t/h", "", (2.0,), "double it", kind="scalar", hidden=True)  # no reference: the runner's form
    framework.register_hidden("t_check", lambda: [hidden])
    try:
        with framework.observing() as log:
            result = run_check("t_check", lambda x: 2 * x, [Case("t/v", "visible", (1.0,), "double it", kind="scalar", expected=2.0)])
    finally:
        framework.clear_hidden()
    assert [row[1] for row in result.rows] == ["passed", "observed"]
    assert [(entry[1], entry[3], entry[5]) for entry in log] == [("t/v", "passed", 2.0), ("t/h", "observed", 4.0)]


def _double_cases():
    return [Case("d/one", "one", (1.0,), "double it", kind="scalar", expected=2.0),
            Case("d/neg", "negative", (-3.0,), "double it, keep the sign", kind="scalar", expected=-6.0),
            Case("d/zero", "zero", (0.0,), "zero stays zero", kind="scalar", expected=0.0)]


ABS = Mistake("abs", "you doubled |x|: keep the sign", lambda x: 2 * abs(x))
SQUARE = Mistake("square", "you squared x instead of doubling it", lambda x: x * x)


@diagnoses(SQUARE, ABS)
def check_double(fn):
    return run_check("check_double", fn, _double_cases())


def test_a_catalogued_mistake_is_named_once():
    result = check_double(lambda x: 2 * abs(x))
    text = repr(result)
    assert result.diagnosis == ABS.message and text.count("keep the sign") == 1
    assert "(see the diagnosis above)" in text
    assert check_double(lambda x: x * x).diagnosis == SQUARE.message


def test_an_unknown_mistake_gets_the_case_hints():
    result = check_double(lambda x: 3 * x)
    assert result.diagnosis == "" and "double it, keep the sign" in repr(result)
    assert check_double(lambda x: 2 * x).diagnosis == ""
