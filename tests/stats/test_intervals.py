"""gradelib.stats.intervals: Wilson intervals (scipy's proportion_ci bit for bit), bootstrap means and medians against
scipy.stats.bootstrap over group ids."""

import numpy as np
import pytest
from scipy import stats as sps

from gradelib import gqcnn, stats

# ============================================================================ Wilson
def _wilson_1_96(k, n, z=1.96):
    """The course's interval before gradelib.stats (metrics.wilson_interval, z = 1.96), for the record."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def test_wilson_interval_is_scipys_proportion_ci_bit_for_bit():
    rng = np.random.default_rng(0)
    cases = [(k, n) for n in range(1, 26) for k in range(n + 1)]
    cases += [(int(rng.integers(0, n + 1)), n) for n in rng.integers(26, 100_000, 40)] + [(0, 40000), (40000, 40000), (1, 6439)]
    for level in (0.95, 0.9):
        for k, n in cases:
            ci = sps.binomtest(k, n).proportion_ci(level, method="wilson")
            assert stats.wilson_interval(k, n, level) == (float(ci.low), float(ci.high)), (k, n, level)
    for level in (0.5, 0.99, 0.683):
        ci = sps.binomtest(7, 19).proportion_ci(level, method="wilson")
        assert stats.wilson_interval(7, 19, level) == (float(ci.low), float(ci.high))


def test_wilson_exact_z_moves_the_old_interval_by_less_than_3e_5():
    """The exact quantile 1.95996 instead of 1.96: every end moves by less than 3e-5 (n <= 200), never 0 or 1."""
    worst = max(max(abs(a - b) for a, b in zip(stats.wilson_interval(k, n), _wilson_1_96(k, n)))
                for n in range(1, 201) for k in range(n + 1))
    assert 0 < worst < 3e-5
    assert stats.wilson_interval(0, 10)[0] == 0.0 and stats.wilson_interval(10, 10)[1] == 1.0
    lo, hi = stats.wilson_interval(50, 100)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(0.192, abs=0.002)


def test_wilson_interval_width_at_ten_samples():
    """Lesson 06: the typical width at 10 samples is about 0.5, not the 0.28 of a 10/10 draw."""
    p = (2 * sps.norm.cdf(np.arctan(0.4) / 0.3) - 1) ** 2
    k = np.arange(11)
    widths = np.array([np.subtract(*stats.wilson_interval(int(i), 10)[::-1]) for i in k])
    median = widths[np.searchsorted(np.cumsum(sps.binom.pmf(k, 10, p)), 0.5)]
    assert 0.49 < median < 0.53
    lo, hi = stats.wilson_interval(10, 10)
    assert hi - lo == pytest.approx(0.278, abs=0.001) and not lo <= p <= hi


def test_wilson_interval_refuses_what_is_not_a_count_or_a_level():
    with pytest.raises(ValueError, match="successes must be at most n = 3"):
        stats.wilson_interval(5, 3)
    with pytest.raises(ValueError, match="n must be at least 1"):
        stats.wilson_interval(0, 0)
    with pytest.raises(TypeError, match="successes must be an integer"):
        stats.wilson_interval(1.5, 3)
    assert stats.wilson_interval(np.int64(3), np.int64(10)) == stats.wilson_interval(3, 10)
    for bad in (None, "0.5", 1 + 2j, np.nan, np.inf, -1.0, True, 0.0, 1.0):
        with pytest.raises((ValueError, TypeError), match="level"):
            stats.wilson_interval(3, 10, level=bad)


# ============================================================================ means, medians, ratios
def _accuracy_loop(correct, g, resamples, seed):
    """gqcnn.accuracy's interval before gradelib.stats: each resample built from its drawn groups."""
    ids, inv = np.unique(g, return_inverse=True)
    members = stats._common._members(inv, len(ids))
    rng = np.random.default_rng(seed)
    values = [correct[np.concatenate([members[i] for i in rng.integers(0, len(ids), len(ids))])].mean() for _ in range(resamples)]
    return float(np.percentile(values, 2.5)), float(np.percentile(values, 97.5))


def test_bootstrap_mean_of_0_1_values_is_the_resampled_concatenation_bit_for_bit():
    rng = np.random.default_rng(10)
    for case in range(80):
        n = int(rng.integers(1, 60))
        correct = rng.random(n) < rng.uniform(0.1, 0.9)
        g = rng.integers(0, int(rng.integers(1, n + 1)), n)
        R = int(rng.integers(1, 120))
        assert stats.bootstrap_mean(correct.astype(float), g, R, case)["ci"] == _accuracy_loop(correct, g, R, case), case
    scores, labels, groups = np.array([0.9, 0.2, 0.6, 0.4, 0.7, 0.1]), np.array([1, 0, 0, 0, 1, 1], bool), np.array([0, 0, 1, 1, 2, 2])
    acc = gqcnn.accuracy(scores, labels, groups, resamples=200)
    assert acc["ci"] == _accuracy_loop((scores >= 0.5) == labels, groups, 200, 0) and acc["accuracy"] == pytest.approx(4 / 6)


def test_bootstrap_mean_against_scipy_bootstrap_over_group_ids():
    rng = np.random.default_rng(11)
    g = np.repeat(np.arange(25), 6)
    v = (rng.random(150) < rng.uniform(0.2, 0.9, 25)[g]).astype(float)
    ids, inv = np.unique(g, return_inverse=True)
    members = stats._common._members(inv, len(ids))
    ref = sps.bootstrap((np.arange(25),), lambda d: v[np.concatenate([members[int(i)] for i in d])].mean(), vectorized=False,
                        n_resamples=3000, method="percentile", rng=np.random.default_rng(2))
    ours = stats.bootstrap_mean(v, g, 3000, 0)
    assert ours["mean"] == v.mean()
    assert ours["ci"] == pytest.approx((ref.confidence_interval.low, ref.confidence_interval.high), abs=0.02)
    assert ours["se"] == pytest.approx(ref.standard_error, rel=0.1)


def test_median_interval_and_paired_ratio_against_scipy_bootstrap():
    rng = np.random.default_rng(12)
    b = np.round(rng.lognormal(5, 0.6, 41))
    v = np.round(b / rng.lognormal(0.5, 0.4, 41))
    m = stats.median_interval(b, 4000, 0)
    ref = sps.bootstrap((b,), np.median, n_resamples=4000, method="percentile", rng=np.random.default_rng(1))
    assert m["median"] == np.median(b)
    assert m["ci"] == pytest.approx((ref.confidence_interval.low, ref.confidence_interval.high), rel=0.06)
    stat_of = {"median": lambda x, y: np.median(x) / np.median(y), "total": lambda x, y: np.sum(x) / np.sum(y),
               "geomean": lambda x, y: np.exp(np.mean(np.log(x / y)))}
    for name, fn in stat_of.items():
        r = stats.paired_ratio(b, v, 4000, 0, statistic=name)
        ref = sps.bootstrap((b, v), fn, paired=True, vectorized=False, n_resamples=4000, method="percentile", rng=np.random.default_rng(3))
        assert r["ratio"] == pytest.approx(fn(b, v), rel=1e-12) and r["statistic"] == name and r["bound"] is None
        assert r["ci"] == pytest.approx((ref.confidence_interval.low, ref.confidence_interval.high), rel=0.06), name
    x = np.arange(1, 42, dtype=float)
    assert stats.paired_ratio(2 * x, x, resamples=500)["ci"] == (2.0, 2.0)  # paired: every resample has ratio 2 exactly
    with pytest.raises(ValueError, match="one value per seed"):
        stats.paired_ratio([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="statistic must be one of"):
        stats.paired_ratio([1.0, 2.0], [1.0, 3.0], statistic="mean")

