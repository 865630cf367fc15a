import numpy as np
import pytest

from gradelib.geometry import contact_frame, cross2, cross_matrix, flip_torque, reference_shift, rotation_2d, wrench


def test_cross_matrix_matches_np_cross():
    rng = np.random.default_rng(0)
    p, f = rng.normal(size=(2, 10, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", cross_matrix(p), f), np.cross(p, f), atol=1e-14)
    S = cross_matrix([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(S, -S.T)


def test_wrench_hand_values():
    # planar: force -y at (1, 0) turns clockwise
    np.testing.assert_array_equal(wrench([0, -1], [1, 0]), [0, -1, -1])
    # spatial: force +z at (1, 0, 0): torque p x f = (0, -1, 0)
    np.testing.assert_array_equal(wrench([0, 0, 1], [1, 0, 0]), [0, 0, 1, 0, -1, 0])
    assert wrench([[1.0, 0.0]] * 4, [[0.0, 1.0]] * 4).shape == (4, 3)


def test_wrench_planar_is_spatial_restricted():
    rng = np.random.default_rng(1)
    f, p = rng.normal(size=(2, 2))
    w3 = wrench(np.r_[f, 0.0], np.r_[p, 0.0])
    np.testing.assert_allclose(wrench(f, p), w3[[0, 1, 5]])
    assert np.allclose(w3[[2, 3, 4]], 0.0)
    assert np.isclose(cross2(p, f), w3[5])


@pytest.mark.parametrize("bad, match", [([1.0], "length 2 or 3"), ([np.nan, 1.0], "finite"), ("ab", "numeric")])
def test_wrench_rejects_bad_force(bad, match):
    with pytest.raises(ValueError, match="f "):
        wrench(bad, [0.0, 0.0])
    with pytest.raises(ValueError, match=match):
        wrench(bad, [0.0, 0.0])


def test_wrench_rejects_mixed_dimensions():
    with pytest.raises(ValueError, match="same dimension"):
        wrench([1.0, 0.0], [0.0, 0.0, 1.0])


def test_contact_frame_is_rotation_with_normal_last():
    rng = np.random.default_rng(2)
    for d in (2, 3):
        n = rng.normal(size=(50, d))
        T = contact_frame(n)
        np.testing.assert_allclose(np.einsum("nij,nik->njk", T, T), np.broadcast_to(np.eye(d), (50, d, d)), atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(T), 1.0, atol=1e-12)
        np.testing.assert_allclose(T[..., -1], n / np.linalg.norm(n, axis=1, keepdims=True), atol=1e-12)
    # 2-D: tangent first, (n_y, -n_x)
    np.testing.assert_allclose(contact_frame([0.0, 1.0]), [[1.0, 0.0], [0.0, 1.0]])
    # deterministic: same normal, same frame, any length
    np.testing.assert_allclose(contact_frame([1.0, 2.0, 3.0]), contact_frame([2.0, 4.0, 6.0]))


def test_contact_frame_rejects_zero_normal():
    with pytest.raises(ValueError, match="normal must not contain zero"):
        contact_frame([0.0, 0.0, 0.0])


def test_rotation_2d():
    np.testing.assert_allclose(rotation_2d(np.pi / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-15)


def test_flip_torque_is_what_f_cross_p_builds():
    rng = np.random.default_rng(3)
    f, p = rng.normal(size=(2, 5, 3))
    np.testing.assert_allclose(flip_torque(wrench(f, p)), np.concatenate([f, np.cross(f, p)], axis=1))
    f2, p2 = rng.normal(size=(2, 5, 2))
    np.testing.assert_allclose(flip_torque(wrench(f2, p2)), np.concatenate([f2, cross2(f2, p2)[:, None]], axis=1))
    np.testing.assert_array_equal(flip_torque(flip_torque(wrench(f, p))), wrench(f, p))
    with pytest.raises(ValueError, match="wrenches must have vectors of length 3 or 6"):
        flip_torque([1.0, 2.0])


@pytest.mark.parametrize("d", [2, 3])
def test_reference_shift_moves_the_torque_point(d):
    """Second method: the wrench of f at p - q (torque about q) against the matrix."""
    rng = np.random.default_rng(4 + d)
    f, p = rng.normal(size=(2, 20, d))
    q = rng.normal(size=d)
    T = reference_shift(q)
    np.testing.assert_allclose(wrench(f, p) @ T.T, wrench(f, p - q), atol=1e-12)
    assert np.isclose(np.linalg.det(T), 1.0)  # invertible: rank and positive span are kept
    np.testing.assert_allclose(np.linalg.inv(T), reference_shift(-q), atol=1e-12)
    with pytest.raises(ValueError, match="q must"):
        reference_shift(np.ones((2, d)))


# ---------------------------------------------------------------- issue 18: bad input and extreme scales
@pytest.mark.parametrize("a, b, exc, match", [
    ([1.0], [2.0], ValueError, "a must have vectors of length 2"),
    ([1.0, 0.0], [1.0, 0.0, 0.0], ValueError, "b must have vectors of length 2"),
    ([[1.0, 0.0]] * 3, [[1.0, 0.0]] * 2, ValueError, "a and b must have broadcastable shapes"),
    ([np.nan, 0.0], [1.0, 0.0], ValueError, "a must be finite"),
    (None, [1.0, 0.0], TypeError, "a must be numeric"),
    ([1.0, 0.0], [1j, 0.0], TypeError, "b must be real"),
])
def test_cross2_names_the_bad_argument(a, b, exc, match):
    with pytest.raises(exc, match=match):
        cross2(a, b)


def test_cross2_broadcasts_and_matches_np_cross():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(2, 7, 2))
    np.testing.assert_allclose(cross2(a, b), np.cross(np.c_[a, np.zeros(7)], np.c_[b, np.zeros(7)])[:, 2], atol=1e-15)
    np.testing.assert_allclose(cross2(a, b[0]), cross2(a, np.broadcast_to(b[0], a.shape)))


@pytest.mark.parametrize("scale", [1e-200, 1e-150, 1e150, 1e200, 1e300])
def test_contact_frame_is_a_rotation_at_extreme_scales(scale):
    """The norm of [1e200, 1e200, 0] overflows in float64; the frame must still be the unit-scale one."""
    for n in ([1.0, 1.0, 0.0], [0.3, -2.0, 1.0], [1.0, 2.0]):
        T = contact_frame(np.array(n) * scale)
        d = len(n)
        np.testing.assert_allclose(T.T @ T, np.eye(d), atol=1e-12)
        assert np.linalg.det(T) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(T, contact_frame(n), atol=1e-14)


@pytest.mark.parametrize("theta, exc, match", [
    (np.nan, ValueError, "theta must be finite"), (np.inf, ValueError, "theta must be finite"),
    ("1.0", TypeError, "theta must be numeric"), (1 + 1j, TypeError, "theta must be real"),
    (True, TypeError, "theta must be numbers"), ([0.1, 0.2], ValueError, "theta must be a single number"),
])
def test_rotation_2d_refuses_what_is_not_one_angle(theta, exc, match):
    with pytest.raises(exc, match=match):
        rotation_2d(theta)


def test_rotation_2d_accepts_numpy_scalars_and_composes():
    a, b = np.float32(0.25), np.float64(1.1)
    np.testing.assert_allclose(rotation_2d(a) @ rotation_2d(b), rotation_2d(float(a) + float(b)), atol=1e-7)
    np.testing.assert_array_equal(rotation_2d(np.int64(0)), np.eye(2))


# ----------------------------------------------------------------------------- extreme magnitudes (issue 28)
def _exact_cross2(a, b):
    from fractions import Fraction as F

    return float(F(float(a[0])) * F(float(b[1])) - F(float(a[1])) * F(float(b[0])))


def test_cross2_and_planar_wrench_are_exact_where_the_products_overflow():
    """cross2((1e200, 1e200), (1e200, 1e200)) was NaN (inf - inf); the true value is representable."""
    big, k = 1e200, 2.0**520
    cases = [([big, big], [big, big]), ([3 * k, k], [3 * k, k * (1 + 2**-50)]), ([k, -3 * k], [k, -3 * k * (1 - 2**-40)])]
    for a, b in cases:
        with np.errstate(over="ignore", invalid="ignore"):
            assert not np.isfinite(np.float64(a[0]) * b[1] - np.float64(a[1]) * b[0])  # the formula as written
        assert cross2(a, b) == _exact_cross2(a, b)  # these products are exact once scaled
        assert wrench(b, a)[2] == cross2(a, b)  # torque p x f with p = a, f = b
    assert cross2([big, big], [big, big]) == 0.0 and cross2(*cases[1]) == 3 * 2.0**990
    # rows that are fine keep their ordinary value
    out = cross2([[1.0, 2.0], [big, big]], [[3.0, -4.0], [big, big]])
    assert out[0] == 1.0 * -4.0 - 2.0 * 3.0 and out[1] == 0.0


def test_cross2_rescue_is_the_scaled_down_formula():
    """Scaling by a power of two is exact: the rescued value is the formula on a / 2^600 and b / 2^600, times 2^1200."""
    rng = np.random.default_rng(0)
    b = rng.normal(size=(200, 2)) * 10.0 ** rng.uniform(154, 160, (200, 1))
    a = b * (1 + 1e-10 * rng.normal(size=(200, 2)))  # nearly parallel: a x b is much smaller than the products
    sa, sb = np.ldexp(a, -600), np.ldexp(b, -600)
    down = np.ldexp(sa[:, 0] * sb[:, 1] - sa[:, 1] * sb[:, 0], 1200)
    ok = np.isfinite(down)
    with np.errstate(over="ignore", invalid="ignore"):
        rescued = ok & ~np.isfinite(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    assert rescued.sum() > 20 and not ok.all()
    np.testing.assert_array_equal(cross2(a[ok], b[ok]), down[ok])
    with pytest.raises(ValueError, match="overflows float64"):
        cross2(a, b)


def test_spatial_wrench_torque_is_exact_where_the_products_overflow():
    k = 2.0**520
    p, f = np.array([3 * k, k, 0.0]), np.array([3 * k, k * (1 + 2**-50), 1.0])
    w = wrench(f, p)
    assert w[5] == 3 * 2.0**990
    from fractions import Fraction as F

    P, Fv = [F(float(x)) for x in p], [F(float(x)) for x in f]
    exact = [P[1] * Fv[2] - P[2] * Fv[1], P[2] * Fv[0] - P[0] * Fv[2], P[0] * Fv[1] - P[1] * Fv[0]]
    np.testing.assert_array_equal(w[3:], [float(x) for x in exact])
    np.testing.assert_array_equal(w[:3], f)


@pytest.mark.parametrize("call, names", [
    (lambda: cross2([1e300, 1e300], [1e300, -1e300]), "a and b"),
    (lambda: cross2([[1.0, 0.0], [1e300, 1e-300]], [[0.0, 1.0], [1e-300, 1e300]]), "a and b"),
    (lambda: wrench([1e300, 0.0, 0.0], [0.0, 1e300, 0.0]), "p and f"),
    (lambda: wrench([1e300, 1e300], [-1e300, 1e300]), "p and f"),
])
def test_cross_products_that_overflow_say_so(call, names):
    """These returned inf or -inf silently."""
    with pytest.raises(ValueError, match=rf"overflows float64: {names} are too large"):
        call()
