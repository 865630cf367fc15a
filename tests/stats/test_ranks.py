"""gradelib.stats.ranks: rank agreement against scipy's spearmanr and exact enumeration."""

import itertools
import numpy as np
import pytest
from scipy import stats as sps

from gradelib import stats

# ============================================================================ rank correlation
def test_rank_agreement_against_scipy_and_exact_enumeration():
    """Spearman against scipy.stats.spearmanr; the permutation p-value against all 7! orderings."""
    real = np.array([5, 0, 4, 1, 4, 5, 0])
    simulated = np.array([3, 1, 5, 0, 2, 4, 0])
    a = stats.rank_agreement(real, simulated, resamples=500, permutations=20000)
    rho = sps.spearmanr(real, simulated).statistic
    assert a["spearman"] == pytest.approx(rho, abs=1e-14)
    orderings = np.array(list(itertools.permutations(range(7))))
    exact = np.mean(np.abs(stats.ranks._spearman_rows(real, simulated[orderings])) >= abs(rho) - 1e-12)  # the formula: spearmanr above
    assert a["p"] == pytest.approx(exact, abs=0.01) and a["p_family"] == a["p"]  # one variant: no correction
    assert a["ci"][0] < rho < a["ci"][1] <= 1.0 and a["resamples"] > 400
    both = stats.rank_agreement(real, np.stack([simulated, real[::-1]]), resamples=100, permutations=5000)
    assert both[0]["spearman"] == pytest.approx(rho) and both[0]["p_family"] > both[0]["p"]  # two tries: a larger p
    perfect = stats.rank_agreement(np.arange(8), np.arange(8) * 2, resamples=200, permutations=5000)
    assert perfect["spearman"] == pytest.approx(1) and perfect["ci"] == pytest.approx((1, 1)) and perfect["p"] < 0.002
    with pytest.raises(ValueError, match="simulated must have shape"):
        stats.rank_agreement([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="permutations must be at least 1"):
        stats.rank_agreement([1, 2, 3], [1, 2, 3], permutations=0)


def test_bootstrap_spearman_is_the_per_resample_loop():
    """The vectorised bootstrap of rank_agreement gives, bit for bit, what one _spearman_rows call per
    resample gives (ties, constant resamples as nan), and matches scipy's spearmanr."""
    rng = np.random.default_rng(4)
    x, y = np.array([0, 0, 0, 0, 0, 0, 0, 1, 2, 3.0]), rng.integers(0, 6, 10).astype(float)  # x often constant in a resample
    picks = rng.integers(0, 10, (500, 10))
    loop = np.array([stats.ranks._spearman_rows(x[p], y[p][None])[0] for p in picks])
    fast = stats.ranks._bootstrap_spearman(x, y, picks)
    assert np.array_equal(fast, loop, equal_nan=True) and np.isnan(loop).any() and np.isfinite(loop).sum() > 400
    ok = np.flatnonzero(np.isfinite(loop))[:20]
    assert all(fast[i] == pytest.approx(sps.spearmanr(x[picks[i]], y[picks[i]]).statistic, abs=1e-14) for i in ok)

