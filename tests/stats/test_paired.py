"""gradelib.stats.paired: sign and Wilcoxon tests against scipy, censored runs, paired comparisons."""

import numpy as np
import pytest
from scipy import stats as sps

from gradelib import stats

def test_paired_ratio_says_which_way_censoring_bounds_it():
    budget = 100
    b, v = np.array([20.0, 40, 101, 60, 101]), np.array([10.0, 20, 30, 101, 40])
    assert stats.paired_ratio(b, v, 50, statistic="total", budget=budget)["bound"] == "unknown"  # both have censored runs
    assert stats.paired_ratio(b[:3], v[:3], 50, statistic="total", budget=budget)["bound"] == "lower"
    assert stats.paired_ratio(v[:3], b[:3], 50, statistic="total", budget=budget)["bound"] == "upper"
    assert stats.paired_ratio(b[:3], v[:3], 50, statistic="median", budget=budget)["bound"] == "exact"  # 1 of 3 censored: median finished
    assert stats.paired_ratio([101.0, 101, 20], [10.0, 20, 30], 50, statistic="median", budget=budget)["bound"] == "lower"
    assert stats.paired_ratio(b[:4], v[:4], 50, statistic="geomean", budget=budget)["bound"] == "unknown"  # one lower, one upper unit
    assert stats.paired_ratio(b[:3], v[:3], 50, statistic="geomean", budget=budget)["bound"] == "lower"
    assert stats.paired_ratio(b, v, 50, statistic="total")["bound"] is None  # no budget given: nothing claimed
    with pytest.raises(ValueError, match="budget"):
        stats.paired_ratio(b, v, budget=[100, 200])


def test_sign_test_is_binomtest_and_treats_censored_runs_by_the_known_order():
    b = np.array([30, 50, 101, 101, 40, 101, 70, 70.0])
    v = np.array([20, 60, 70, 101, 10, 30, 101, 70.0])
    r = stats.sign_test(b, v, budget=100)
    # new better: 30>20, censored 101 vs 70, 40>10, censored 101 vs 30; baseline better: 50<60, 70 vs censored 101
    assert (r["new_better"], r["baseline_better"], r["ties"], r["undecided"], r["n"]) == (4, 2, 1, 1, 8)
    assert r["p"] == sps.binomtest(4, 6, 0.5).pvalue
    assert stats.sign_test(b, v, budget=100, alternative="new_better")["p"] == sps.binomtest(4, 6, 0.5, alternative="greater").pvalue
    plain = stats.sign_test(b, v)  # without a budget 101 is just a number: the two censored runs tie
    assert (plain["new_better"], plain["baseline_better"], plain["ties"], plain["undecided"]) == (4, 2, 2, 0)
    # a run that finished (at most the budget) beats a censored one, whatever the recorded values
    assert stats.sign_test([101.0], [100.0], budget=100)["new_better"] == 1 and stats.sign_test([100.0], [101.0], budget=100)["baseline_better"] == 1
    # scores (higher is better), e.g. two candidates' verdicts on shared draws: McNemar's exact test
    a, c = np.array([1, 1, 0, 1, 0, 1, 1, 1, 0, 1.0]), np.array([0, 1, 0, 0, 0, 1, 0, 0, 1, 1.0])
    s = stats.sign_test(a, c, lower_is_better=False)
    assert (s["new_better"], s["baseline_better"]) == (1, 4) and s["p"] == sps.binomtest(1, 5).pvalue
    assert np.isnan(stats.sign_test([1.0, 2.0], [1.0, 2.0])["p"])
    with pytest.raises(ValueError, match="budget applies to costs"):
        stats.sign_test(a, c, lower_is_better=False, budget=1)
    with pytest.raises(TypeError, match="lower_is_better"):
        stats.sign_test(a, c, lower_is_better=1)


def test_wilcoxon_test_is_scipys_and_refuses_censored_differences():
    rng = np.random.default_rng(13)
    b = rng.integers(50, 200, 20).astype(float)
    v = b - rng.integers(-20, 60, 20)
    r = stats.wilcoxon_test(b, v)
    ref = sps.wilcoxon(b - v, zero_method="wilcox")
    assert (r["statistic"], r["p"], r["n"], r["censored"]) == (float(ref.statistic), float(ref.pvalue), np.count_nonzero(b - v), 0)
    one = stats.wilcoxon_test(b, v, alternative="new_better")
    assert one["p"] == float(sps.wilcoxon(b - v, alternative="greater").pvalue) and one["p"] < r["p"]
    higher = stats.wilcoxon_test(v, b, lower_is_better=False)
    assert higher["p"] == r["p"]
    censored = stats.wilcoxon_test(np.r_[b, 301.0], np.r_[v, 40.0], budget=300)
    assert censored["censored"] == 1 and np.isnan(censored["p"]) and np.isnan(censored["statistic"])
    assert np.isnan(stats.wilcoxon_test([1.0, 2.0], [1.0, 2.0])["p"])


def test_paired_comparison_is_its_three_parts():
    rng = np.random.default_rng(14)
    b = np.minimum(np.round(rng.lognormal(6, 0.8, 20)), 1001)
    v = np.minimum(np.round(b / rng.lognormal(0.4, 0.5, 20)), 1001)
    c = stats.paired_comparison(b, v, budget=1000, statistic="geomean", resamples=300, seed=2)
    assert {k: c[k] for k in ("ratio", "ci", "statistic", "bound")} == stats.paired_ratio(b, v, 300, 2, 0.95, "geomean", 1000)
    assert c["sign"] == stats.sign_test(b, v, budget=1000)
    w = stats.wilcoxon_test(b, v, budget=1000)
    assert c["wilcoxon"].keys() == w.keys() and all(np.array_equal(c["wilcoxon"][k], w[k], equal_nan=True) for k in w)
    assert c["wilcoxon"]["censored"] > 0 and np.isnan(c["wilcoxon"]["p"])  # censored runs: no Wilcoxon, the sign test decides


def test_censored_total_reports_lower_bounds():
    r = stats.censored_total([100, 250, 10001, 300, 10001, 10001], budget=10000)
    assert r == {"n": 6, "total": 30653.0, "censored": 3, "total_is_lower_bound": True, "median": 5150.5, "median_is_lower_bound": True}
    r = stats.censored_total([100, 250, 300], budget=10000)
    assert not r["total_is_lower_bound"] and not r["median_is_lower_bound"] and r["censored"] == 0
    assert stats.censored_total([100, 10001, 10001], budget=10000)["median_is_lower_bound"]
    with pytest.raises(TypeError, match="budget"):
        stats.censored_total([1.0], None)
    with pytest.raises(ValueError, match="values must be one-dimensional"):
        stats.censored_total([[1.0]], 10)

