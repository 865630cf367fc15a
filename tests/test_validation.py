"""gradelib.validation: every helper, each rule, numpy scalar types accepted, messages name the argument.

The rules (module docstring): numbers are real (complex, strings, None refused; bools refused where a
number is meant), numpy scalars are accepted wherever Python numbers are, arrays are finite, step
sizes and tolerances positive, counts integers, probabilities in [0, 1], friction non-negative, and
long loops are refused up front. Kind errors are ``ArgumentTypeError``: a TypeError and a ValueError.
"""

import numpy as np
import pytest

from gradelib import validation as v
from gradelib.validation import ArgumentTypeError

NUMPY_SCALARS = [np.float16(0.5), np.float32(0.5), np.float64(0.5), np.int8(2), np.int32(2), np.int64(2), np.uint8(2)]
NOT_NUMBERS = [None, "1.0", b"1", True, np.bool_(False), 1 + 0j, np.complex128(1), object(), {"a": 1}]


def test_argument_type_error_is_both_type_and_value_error():
    assert issubclass(ArgumentTypeError, TypeError) and issubclass(ArgumentTypeError, ValueError)


# ----------------------------------------------------------------------------- as_float_array
@pytest.mark.parametrize("x, expected", [
    ([1, 2], [1.0, 2.0]), (np.arange(3, dtype=np.int16), [0.0, 1.0, 2.0]), (np.float32(0.25), 0.25),
    ([[1.0, 2.0], [3.0, 4.0]], [[1.0, 2.0], [3.0, 4.0]]), ([], np.zeros(0)), ((np.int64(1), np.float32(2)), [1.0, 2.0]),
])
def test_as_float_array_accepts_real_numbers(x, expected):
    out = v.as_float_array(x, "p")
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, expected)


def test_as_float_array_does_not_copy_float64_arrays():
    a = np.zeros(3)
    assert v.as_float_array(a, "p") is a or np.shares_memory(v.as_float_array(a, "p"), a)


@pytest.mark.parametrize("x, exc, match", [
    (None, ArgumentTypeError, "points must be numeric, got None"),
    ("12", ArgumentTypeError, "points must be numeric, got a string"),
    (b"12", ArgumentTypeError, "points must be numeric, got a string"),
    ([1 + 2j], ArgumentTypeError, "points must be real numbers, got complex"),
    (np.array([1 + 0j]), ArgumentTypeError, "points must be real numbers, got complex"),  # not truncated to 1.0
    ([True, False], ArgumentTypeError, "points must be numbers, got bools"),
    (np.array(["a"]), ArgumentTypeError, "points must be numeric, got an array of dtype"),
    ([[1.0, 2.0], [3.0]], ValueError, "points must be a rectangular array"),
    ([1.0, np.nan], ValueError, "points must be finite"),
    ([1.0, -np.inf], ValueError, "points must be finite"),
    ([object()], ArgumentTypeError, "points must be numeric"),
])
def test_as_float_array_refuses_and_names_the_argument(x, exc, match):
    with pytest.raises(exc, match=match):
        v.as_float_array(x, "points")


def test_as_float_array_empty_only_when_allowed():
    with pytest.raises(ValueError, match="q must not be empty"):
        v.as_float_array([], "q", allow_empty=False)
    assert v.as_float_array(np.zeros((0, 3)), "q").shape == (0, 3)


# ----------------------------------------------------------------------------- scalars
@pytest.mark.parametrize("x", NUMPY_SCALARS + [0.5, 2, [0.5], np.array(0.5)])
def test_as_real_scalar_accepts_numbers_and_numpy_scalars(x):
    out = v.as_real_scalar(x, "mu")
    assert type(out) is float and out == float(np.ravel(x)[0])


@pytest.mark.parametrize("x", NOT_NUMBERS)
def test_scalar_helpers_refuse_what_is_not_a_number(x):
    for helper in (v.as_real_scalar, v.as_positive, v.as_nonnegative, v.as_probability):
        with pytest.raises(TypeError, match="gain must"):
            helper(x, "gain")


@pytest.mark.parametrize("x", [[1.0, 2.0], np.zeros((1, 1)), []])
def test_as_real_scalar_refuses_arrays(x):
    with pytest.raises(ValueError, match="gain must"):
        v.as_real_scalar(x, "gain")


@pytest.mark.parametrize("helper, good, bad, match", [
    (v.as_positive, [1e-300, 0.01, np.float32(3), np.int64(1), 1e300], [0, 0.0, -1e-300, -5, np.nan, np.inf], "dt must be"),
    (v.as_nonnegative, [0, 0.0, 1e-300, np.float32(0.5), 1e300], [-1e-300, -0.5, np.nan, np.inf, -np.inf], "dt must be"),
    (v.as_probability, [0, 0.0, 0.5, 1, np.float32(1.0)], [-1e-12, 1.0000001, np.nan, 2, np.inf], "dt must be"),
])
def test_range_rules(helper, good, bad, match):
    for x in good:
        assert helper(x, "dt") == pytest.approx(float(x))
    for x in bad:
        with pytest.raises(ValueError, match=match):
            helper(x, "dt")


def test_maximum_is_inclusive():
    assert v.as_positive(2.0, "tol", maximum=2.0) == 2.0
    assert v.as_nonnegative(2.0, "mu", maximum=2.0) == 2.0
    with pytest.raises(ValueError, match="tol must be at most 2"):
        v.as_positive(2.5, "tol", maximum=2.0)
    with pytest.raises(ValueError, match="mu must be at most 2"):
        v.as_nonnegative(2.5, "mu", maximum=2.0)


# ----------------------------------------------------------------------------- counts, bools, choices
@pytest.mark.parametrize("x", [np.int8(3), np.int64(3), np.uint16(3), 3])
def test_as_count_accepts_python_and_numpy_integers(x):
    out = v.as_count(x, "num_edges", minimum=3)
    assert type(out) is int and out == 3


@pytest.mark.parametrize("x", [3.0, 2.5, np.float64(3.0), True, np.bool_(True), "3", None, [3], 3 + 0j])
def test_as_count_refuses_non_integers(x):
    with pytest.raises(ArgumentTypeError, match="num_edges must be an integer"):
        v.as_count(x, "num_edges")


def test_as_count_bounds():
    assert v.as_count(0, "n") == 0
    with pytest.raises(ValueError, match="n must be at least 1, got 0"):
        v.as_count(0, "n", minimum=1)
    assert v.as_count(10, "n", maximum=10) == 10
    with pytest.raises(ValueError, match="n must be at most 10, got 11"):
        v.as_count(11, "n", maximum=10)
    assert v.as_count(10**30, "n") == 10**30  # Python ints are exact


@pytest.mark.parametrize("x", [[0, 2, 5], np.array([0, 2, 5], np.int8), np.array([0.0, 2.0, 5.0]), (0, 2.0, np.uint16(5))])
def test_as_integers_accepts_integer_valued_arrays(x):
    out = v.as_integers(x, "arms", ndim=1, minimum=0, maximum=5)
    assert out.dtype == np.int64 and out.tolist() == [0, 2, 5]


@pytest.mark.parametrize("x, kind, match", [
    (None, ArgumentTypeError, "arms must be integers, got NoneType"),
    ("0", ArgumentTypeError, "arms must be integers, got str"),
    (True, ArgumentTypeError, "arms must be integers, got bool"),
    ([0.5], ArgumentTypeError, "arms must be integers, got values such as 0.5"),
    (np.array([True, False]), ArgumentTypeError, "arms must be numbers, got bools"),
    ([1 + 1j], ArgumentTypeError, "arms must be real"),
    ([np.nan], ValueError, "arms must be finite"),
    ([[0, 1]], ValueError, r"arms must have 1 dimension, got shape \(1, 2\)"),
    ([6], ValueError, "arms must be at least 0 and at most 5, got values from 6 to 6"),
    ([-1], ValueError, "arms must be at least 0 and at most 5, got values from -1 to -1"),
])
def test_as_integers_refuses_with_the_argument_named(x, kind, match):
    with pytest.raises(kind, match=match):
        v.as_integers(x, "arms", ndim=1, minimum=0, maximum=5)


def test_as_integers_bounds_are_optional_and_any_shape_is_kept():
    assert v.as_integers(np.array([[-7, 3]]), "ids").shape == (1, 2)
    assert v.as_integers([], "ids").shape == (0,)
    with pytest.raises(ValueError, match="ids must be at most 2"):
        v.as_integers([3], "ids", maximum=2)


@pytest.mark.parametrize("x, expected", [(True, True), (False, False), (np.bool_(True), True)])
def test_as_bool_accepts_bools(x, expected):
    assert v.as_bool(x, "soft") is expected


@pytest.mark.parametrize("x", [0, 1, 1.0, "True", None, np.int64(1), [True]])
def test_as_bool_refuses_non_bools(x):
    with pytest.raises(ArgumentTypeError, match="soft must be True or False"):
        v.as_bool(x, "soft")


def test_as_choice():
    assert v.as_choice("L1", "norm", ("L1", "Linf")) == "L1"
    with pytest.raises(ValueError, match="norm must be one of 'L1', 'Linf', got 'L2'"):
        v.as_choice("L2", "norm", ["L1", "Linf"])
    with pytest.raises(ArgumentTypeError, match="norm must be one of 'L1', 'Linf', got int"):
        v.as_choice(1, "norm", ("L1", "Linf"))
    with pytest.raises(ValueError, match="norm must be one of"):
        v.as_choice("l1", "norm", ("L1", "Linf"))  # case matters


# ----------------------------------------------------------------------------- shapes and lengths
def test_as_shape():
    assert v.as_shape(np.eye(3), "K", (3, 3)).shape == (3, 3)
    assert v.as_shape(np.zeros((7, 3)), "points", (None, 3)).shape == (7, 3)
    assert v.as_shape(np.zeros((0, 3)), "points", (None, 3)).shape == (0, 3)
    with pytest.raises(ValueError, match=r"K must have shape \(3, 3\), got shape \(2, 2\)"):
        v.as_shape(np.eye(2), "K", (3, 3))
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\), got shape \(3,\)"):
        v.as_shape(np.zeros(3), "points", (None, 3))
    with pytest.raises(ValueError, match=r"t must have shape \(n,\), got shape \(\)"):
        v.as_shape(1.0, "t", (None,))
    with pytest.raises(ValueError, match="K must be finite"):
        v.as_shape(np.full((3, 3), np.nan), "K", (3, 3))
    with pytest.raises(TypeError, match="K must be real"):
        v.as_shape(np.eye(3) * 1j, "K", (3, 3))


def test_check_same_length():
    assert v.check_same_length(y_true=np.zeros(3), y_pred=[1, 2, 3]) == 3
    assert v.check_same_length() == 0
    assert v.check_same_length(a=1.0, b=[2.0]) == 1  # a scalar counts as one
    with pytest.raises(ValueError, match=r"y_true and y_pred must have the same length \(y_true has 3, y_pred has 2\)"):
        v.check_same_length(y_true=np.zeros(3), y_pred=np.zeros(2))


def test_check_work():
    assert v.check_work(10, "samples") == 10
    assert v.check_work(2.2, "duration / dt") == 3  # a partial step is a step
    assert v.check_work(v.MAX_STEPS, "duration / dt") == v.MAX_STEPS
    for steps in (v.MAX_STEPS + 1, 1e12, np.inf, np.nan):
        with pytest.raises(ValueError, match="duration / dt asks for .* steps, more than the limit"):
            v.check_work(steps, "duration / dt")
    assert v.check_work(50, "n", limit=50) == 50
    with pytest.raises(ValueError, match="limit 10"):
        v.check_work(11, "n", limit=10)


# ----------------------------------------------------------------------------- vectors, unit vectors, coefficients
def test_as_vectors():
    assert v.as_vectors([1.0, 2.0], "f").shape == (2,)
    assert v.as_vectors(np.zeros((4, 3)), "f", ndim=2).shape == (4, 3)
    assert v.as_vectors(np.zeros((2, 6)), "w", dims=(3, 6)).shape == (2, 6)
    with pytest.raises(ValueError, match=r"f must have vectors of length 2 or 3 on its last axis, got shape \(4,\)"):
        v.as_vectors(np.zeros(4), "f")
    with pytest.raises(ValueError, match="f must have vectors of length 2 or 3 on its last axis, got shape"):
        v.as_vectors(1.0, "f")
    with pytest.raises(ValueError, match=r"f must be a 2-D array of vectors, got shape \(3,\)"):
        v.as_vectors(np.zeros(3), "f", ndim=2)
    with pytest.raises(TypeError, match="f must be numeric"):
        v.as_vectors("xyz", "f")


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-160, 1.0, 1e160, 1e200, 1e300])
def test_as_unit_vectors_is_scale_free(scale):
    """The norm of [1e200, 1e200, 0] overflows and of [1e-200, 0, 0] underflows; the unit vector must not."""
    raw = np.array([[1.0, 1.0, 0.0], [3.0, -4.0, 0.0], [1.0, 2.0, 2.0]])
    expected = raw / np.linalg.norm(raw, axis=1, keepdims=True)
    np.testing.assert_allclose(v.as_unit_vectors(raw * scale, "normal"), expected, rtol=1e-14, atol=1e-15)


def test_as_unit_vectors_refuses_zero_vectors():
    with pytest.raises(ValueError, match="normal must not contain zero vectors"):
        v.as_unit_vectors([[1.0, 0.0], [0.0, 0.0]], "normal")
    assert v.as_unit_vectors(np.zeros((0, 3)), "normal").shape == (0, 3)


def test_as_coefficients():
    np.testing.assert_array_equal(v.as_coefficients(0.5, "mu", (3,)), [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(v.as_coefficients(np.float32(0.5), "mu", (2,)), [0.5, 0.5])
    np.testing.assert_array_equal(v.as_coefficients([0.1, 0.0], "mu", (2,)), [0.1, 0.0])
    with pytest.raises(ValueError, match=r"mu must be a scalar or have shape \(3,\), got shape \(2,\)"):
        v.as_coefficients([0.1, 0.2], "mu", (3,))
    with pytest.raises(ValueError, match="mu must be non-negative"):
        v.as_coefficients(-0.5, "mu", (3,))
    with pytest.raises(ValueError, match="mu must be finite"):
        v.as_coefficients(np.inf, "mu", (3,))
    with pytest.raises(TypeError, match="mu must be real"):
        v.as_coefficients(0.5 + 0j, "mu", (3,))


def test_every_public_helper_is_tested_here():
    """A new helper in validation.__all__ must get a test in this file (by name)."""
    import inspect

    source = inspect.getsource(inspect.getmodule(test_every_public_helper_is_tested_here))
    untested = [name for name in v.__all__ if source.count(name) < 2]
    assert not untested, untested
