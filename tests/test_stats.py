"""gradelib.stats against scipy.stats, the course's second methods and exact enumerations (issue 27).

Where the course keeps its own faster path (the grouped bootstraps, the Wilson expressions, the
rank-sum AUC, the exact-sum Spearman), it is tested here against scipy: bit for bit where both are
exact, within Monte Carlo error where scipy resamples differently (scipy.stats.bootstrap cannot
take given resamples or resample by group: it is run over group ids).
"""

import doctest
import itertools

import numpy as np
import pytest
from scipy import stats as sps

from gradelib import bandits, gqcnn, metrics, sim, stats


def test_docstring_examples():
    """The package's and every submodule's examples: at least one per public function."""
    results = [doctest.testmod(m, optionflags=doctest.NORMALIZE_WHITESPACE)
               for m in (stats, stats.intervals, stats.auc, stats.ranks, stats.paired)]
    assert sum(r.failed for r in results) == 0 and sum(r.attempted for r in results) >= len(stats.__all__)


def test_statistics_live_only_in_stats():
    """The statistics moved out of metrics, sim and bandits leave no alias behind: one home, gradelib.stats."""
    for module, names in ((metrics, ("wilson_interval", "roc_auc", "bootstrap_auc", "grasp_separation", "_auc", "_weighted_aucs")),
                          (sim, ("rank_agreement", "bootstrap_auc", "permutation_auc", "paired_auc_difference")),
                          (bandits, ("median_interval", "ratio_interval"))):
        assert not [n for n in names if hasattr(module, n)], module.__name__
        assert all(hasattr(stats, n) or hasattr(stats.auc, n) for n in names if n != "ratio_interval")  # helpers: stats.auc


@pytest.mark.guarded
def test_the_lesson_11_guard_reaches_the_stats_functions():
    """check_roc_auc forbids gradelib.stats.roc_auc and its helpers: an answer calling them is refused."""
    from gradelib import checks  # noqa: F401 -- registers the forbidden names
    from gradelib.checks import framework

    names = framework.FORBIDDEN["check_roc_auc"]
    with framework.forbidding(names):
        for call in (lambda: stats.roc_auc([0.1, 0.9], [0, 1]), lambda: stats.auc._auc(np.array([0.1, 0.9]), np.array([False, True]), None),
                     lambda: stats.bootstrap_auc([0.1, 0.9], [0, 1], resamples=2)):
            with pytest.raises(framework.ReferenceUsedError):
                call()
    assert stats.roc_auc([0.1, 0.9], [0, 1]) == 1.0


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


# ============================================================================ ROC AUC
def test_roc_auc_is_mann_whitney_u_and_the_rank_sum_bit_for_bit():
    rng = np.random.default_rng(3)
    for case in range(200):
        n = int(rng.integers(2, 40))
        s = rng.integers(0, 5, n).astype(float) if case % 2 else rng.normal(size=n)
        y = rng.random(n) < rng.uniform(0.1, 0.9)
        a = stats.roc_auc(s, y)
        assert a == stats.auc._auc(s, y, None) or np.isnan(a) and np.isnan(stats.auc._auc(s, y, None))
        if 0 < y.sum() < n:
            assert a == sps.mannwhitneyu(s[y], s[~y]).statistic / (y.sum() * (~y).sum())
            pairs = [(p > q) + 0.5 * (p == q) for p in s[y] for q in s[~y]]
            assert a == pytest.approx(np.mean(pairs), abs=1e-12)
        st = rng.integers(0, 3, n)
        assert stats.roc_auc(s, y, st) == stats.auc._auc(s, y, st) or np.isnan(stats.auc._auc(s, y, st))
    assert stats.roc_auc([1, 2, 3], [False, False, True]) == 1.0 and stats.roc_auc([3, 2, 1], [False, False, True]) == 0.0
    assert np.isnan(stats.roc_auc([1, 2], [True, True]))


def test_stratified_auc_compares_within_strata_only():
    # object A: all low scores, half succeed; object B: all high scores, all but one succeed
    s = np.array([1.0, 2.0, 3.0, 4.0, 10.0, 11.0, 12.0, 13.0])
    y = np.array([0, 1, 0, 1, 1, 1, 0, 1], bool)
    strata = np.array(list("AAAABBBB"))
    r = stats.stratified_auc(s, y, strata)
    pairs_a = [(p > q) + 0.5 * (p == q) for p in s[:4][y[:4]] for q in s[:4][~y[:4]]]
    pairs_b = [(p > q) + 0.5 * (p == q) for p in s[4:][y[4:]] for q in s[4:][~y[4:]]]
    assert r["auc"] == pytest.approx(np.mean(pairs_a + pairs_b)) == stats.roc_auc(s, y, strata)
    assert r["strata"]["A"] == {"auc": stats.roc_auc(s[:4], y[:4]), "pairs": 4.0, "samples": 4}
    assert r["strata"]["B"]["auc"] == stats.roc_auc(s[4:], y[4:]) and r["strata"]["B"]["pairs"] == 3.0
    assert stats.roc_auc(s, y) > r["auc"]  # ranking B above A earns pooled credit
    assert stats.bootstrap_auc(s, y, strata=strata, resamples=50)["auc"] == r["auc"]
    one = stats.stratified_auc([1, 2, 3, 4], [1, 1, 0, 1], [0, 0, 1, 1])
    assert np.isnan(one["strata"][0]["auc"]) and one["strata"][0]["pairs"] == 0.0 and one["auc"] == 1.0  # only object 1 counts


def test_roc_auc_and_bootstrap_refuse_malformed_input():
    with pytest.raises(ValueError, match="labels must be booleans or 0/1"):
        stats.roc_auc([0.1, 0.2], [0.3, 0.9])
    with pytest.raises(ValueError, match="labels must have the shape"):
        stats.roc_auc([1, 2], [True])
    with pytest.raises(ValueError, match="resamples must be at least 1"):
        stats.bootstrap_auc([0.1, 0.2], [0, 1], resamples=0)
    with pytest.raises(ValueError, match="strata must have the shape"):
        stats.roc_auc([0.1, 0.2], [0, 1], strata=[0])
    for fn in (lambda: stats.roc_auc([], []), lambda: stats.bootstrap_auc([], [], resamples=5),
               lambda: stats.grasp_separation([], np.zeros((0, 5)), resamples=5, permutations=5)):
        with pytest.raises(ValueError, match="scores must hold at least one value"):
            fn()
    with pytest.raises(ValueError, match="labels must be booleans or 0/1"):
        stats.roc_auc([0.1, 0.2], [np.nan, 1])
    with pytest.raises(TypeError, match="labels must be booleans or 0/1"):
        stats.roc_auc([0.1, 0.2], ["yes", "no"])
    with pytest.raises(TypeError, match="groups must be an array of ids"):
        stats.bootstrap_auc([0.1, 0.2], [0, 1], groups="ab")
    with pytest.raises(ValueError, match="method must be one of"):
        stats.bootstrap_auc([0.1, 0.2], [0, 1], method="fast")


# ============================================================================ grouped bootstrap
def test_bootstrap_auc_resamples_whole_groups():
    rng = np.random.default_rng(0)
    score = rng.normal(size=40)
    groups = np.repeat(np.arange(40), 5)  # 5 repeats per grasp
    latent = 3 * score + 2 * rng.normal(size=40)  # what the metric misses is shared by a grasp's repeats
    labels = rng.random(200) < 1 / (1 + np.exp(-latent[groups]))
    grouped = stats.bootstrap_auc(score[groups], labels, groups, resamples=400)
    naive = stats.bootstrap_auc(score[groups], labels, resamples=400)
    assert grouped["ci"][0] < grouped["auc"] < grouped["ci"][1] and 0.55 < grouped["auc"] < 0.95
    assert grouped["se"] > 1.3 * naive["se"]  # repeats are not independent: the honest interval is wider


def test_counts_and_loop_are_equal_on_identical_index_matrices():
    """The two methods given the same matrix of drawn groups (duplicates, missing groups, strata, ties)."""
    rng = np.random.default_rng(1)
    for case in range(150):
        n = int(rng.integers(2, 50))
        s = rng.integers(0, 5, n).astype(float) if case % 2 else rng.normal(size=n)
        y = rng.random(n) < rng.uniform(0.05, 0.95)
        g = rng.integers(0, int(rng.integers(1, n + 1)), n)
        st = rng.integers(0, 3, n) if case % 3 == 0 else None
        ids, inv = np.unique(g, return_inverse=True)
        draws = rng.integers(0, len(ids), (int(rng.integers(1, 40)), len(ids)))
        counts = stats.auc._aucs_of_draws(s, y, st, inv, len(ids), draws, vectorised=True)
        loop = stats.auc._aucs_of_draws(s, y, st, inv, len(ids), draws, vectorised=False)
        assert np.array_equal(counts, loop, equal_nan=True), case
    # the loop itself, rebuilt from the draws: resample 0 of seed 0 concatenates the drawn groups
    s, y, g = np.array([0.3, 0.1, 0.1, 0.7, 0.2]), np.array([1, 0, 1, 1, 0], bool), np.array([0, 0, 1, 2, 2])
    draw = np.random.default_rng(0).integers(0, 3, 3)
    pick = np.concatenate([np.flatnonzero(g == i) for i in draw])
    assert stats.auc._bootstrap_values(s, y, None, g, 1, 0)[0] == pytest.approx(stats.roc_auc(s[pick], y[pick]), abs=0, nan_ok=True)


def test_chunked_draws_are_the_per_resample_draws():
    """One rng.integers call for a chunk of resamples draws what one call per resample draws, so both methods
    (chunks of about 1e6 copy counts, or one resample at a time) score the same resamples of a seed."""
    for groups, resamples, chunk in ((7, 23, 5), (240, 1700, 833), (1, 4, 3)):
        a = np.concatenate(list(stats.auc._group_draws(np.random.default_rng(9), groups, resamples, chunk)))
        rng = np.random.default_rng(9)
        b = np.stack([rng.integers(0, groups, groups) for _ in range(resamples)])
        assert np.array_equal(a, b)
    rng = np.random.default_rng(2)
    for case in range(60):
        n = int(rng.integers(2, 50))
        s, y = rng.integers(0, 5, n).astype(float), rng.random(n) < 0.5
        g, st = rng.integers(0, int(rng.integers(1, n + 1)), n), (rng.integers(0, 3, n) if case % 3 == 0 else None)
        assert np.array_equal(stats.auc._bootstrap_values(s, y, st, g, 41, case, True), stats.auc._bootstrap_values(s, y, st, g, 41, case, False),
                              equal_nan=True)
    # 1,200 samples: 833 resamples per chunk, so 1,700 resamples take three chunks; scored as one resample per draw
    s, y, g = rng.normal(size=1200), rng.random(1200) < 0.4, np.repeat(np.arange(240), 5)
    one_at_a_time = np.random.default_rng(3)
    draws = np.stack([one_at_a_time.integers(0, 240, 240) for _ in range(1700)])
    assert np.array_equal(stats.auc._bootstrap_values(s, y, None, g, 1700, 3, True),
                          stats.auc._aucs_of_draws(s, y, None, np.unique(g, return_inverse=True)[1], 240, draws))
    ids, st = np.array(list("aabbccddee")), np.array(list("xxxxxyyyyy"))
    sc, lab = np.array([0.1, 0.5, 0.2, 0.2, 0.9, 0.4, 0.3, 0.3, 0.8, 0.6]), np.array([0, 1, 0, 1, 1, 0, 0, 1, 1, 0])
    assert stats.bootstrap_auc(sc, lab, ids, 300, 5, st, method="counts") == stats.bootstrap_auc(sc, lab, ids, 300, 5, st, method="loop")


def _grouped_case(rng, grasps=30, repeats=4, objects=1):
    score = np.round(rng.normal(size=grasps), 1)
    g = np.repeat(np.arange(grasps), repeats)
    y = rng.random(grasps * repeats) < 1 / (1 + np.exp(-1.5 * score[g] - rng.normal(size=grasps)[g]))
    st = None if objects == 1 else g * objects // grasps
    return score[g], y, g, st


@pytest.mark.parametrize("objects", [1, 3])
def test_bootstrap_auc_against_scipy_bootstrap_over_group_ids(objects):
    """scipy.stats.bootstrap cannot resample by group; over the group ids, with a statistic that concatenates
    the drawn groups, it estimates the same interval: equal within Monte Carlo error (2000 resamples each)."""
    s, y, g, st = _grouped_case(np.random.default_rng(objects), objects=objects)
    ids, inv = np.unique(g, return_inverse=True)
    members = stats._common._members(inv, len(ids))

    def auc_of(drawn):
        pick = np.concatenate([members[int(i)] for i in drawn])
        return stats.auc._auc(s[pick], y[pick], None if st is None else st[pick])

    ref = sps.bootstrap((np.arange(len(ids)),), auc_of, vectorized=False, n_resamples=2000, method="percentile",
                        rng=np.random.default_rng(5))
    ours = stats.bootstrap_auc(s, y, g, 2000, 0, st)
    assert ours["ci"] == pytest.approx((ref.confidence_interval.low, ref.confidence_interval.high), abs=0.03)
    assert ours["se"] == pytest.approx(ref.standard_error, rel=0.1)


def test_paired_auc_difference_is_the_difference_of_the_same_resamples():
    rng = np.random.default_rng(6)
    s, y, g, st = _grouped_case(rng, objects=2)
    other = s + rng.normal(scale=0.8, size=len(s))[g]  # a noisier metric on the same grasps
    d = stats.paired_auc_difference(s, other, y, g, st, resamples=500, seed=4)
    diff = stats.auc._bootstrap_values(s, y, st, g, 500, 4) - stats.auc._bootstrap_values(other, y, st, g, 500, 4)
    diff = diff[np.isfinite(diff)]
    assert d["ci"] == (np.percentile(diff, 2.5), np.percentile(diff, 97.5)) and d["se"] == np.std(diff)
    assert d["auc"] == stats.roc_auc(s, y, st) and d["difference"] == d["auc"] - d["other_auc"]
    a, b = stats.bootstrap_auc(s, y, g, 500, 4, st), stats.bootstrap_auc(other, y, g, 500, 4, st)
    assert d["se"] < np.hypot(a["se"], b["se"])  # pairing removes what the grasps share
    with pytest.raises(ValueError, match="other must have the shape of scores"):
        stats.paired_auc_difference(s, other[:-1], y)


# ============================================================================ permutation tests
def _brute_force_p(unit_scores, unit_of_sample, y, strata_of_unit):
    """Every ordering of the units' scores within strata, by itertools; two-sided |AUC - 1/2|."""
    units = np.unique(strata_of_unit)
    blocks = [np.flatnonzero(strata_of_unit == k) for k in units]
    st = strata_of_unit[unit_of_sample] if len(units) > 1 else None
    observed = abs(stats.auc._auc(unit_scores[unit_of_sample], y, st) - 0.5)
    hits = total = 0
    for perms in itertools.product(*(itertools.permutations(b) for b in blocks)):
        u = unit_scores.copy()
        for b, p in zip(blocks, perms):
            u[b] = unit_scores[list(p)]
        total += 1
        hits += abs(stats.auc._auc(u[unit_of_sample], y, st) - 0.5) >= observed - 1e-12
    return hits / total, total


def test_permutation_auc_is_exact_against_brute_force_and_scipy():
    rng = np.random.default_rng(7)
    # no strata: scipy.stats.permutation_test over all 6! orderings of six grasps' scores
    unit = np.array([0.3, 0.1, 0.9, 0.5, 0.5, 0.2])
    g = np.repeat(np.arange(6), 3)
    y = rng.random(18) < 0.5
    r = stats.permutation_auc(unit[g], y, g, permutations=1000)
    p, total = _brute_force_p(unit, g, y, np.zeros(6, int))
    assert r["exact"] and r["permutations"] == total == 720 and r["p"] == pytest.approx(p, abs=1e-12)
    assert r["auc"] == stats.roc_auc(unit[g], y)
    assert stats.permutation_auc(unit[g], y, g, strata=np.zeros(18), permutations=1000) == r  # one stratum: the same test
    # unequal strata (3 and 4 grasps): 3! x 4! orderings, combined per stratum
    unit = np.array([0.2, 0.4, 0.3, 1.0, 1.2, 1.1, 1.1])
    strata_of_unit = np.array([0, 0, 0, 1, 1, 1, 1])
    g = np.repeat(np.arange(7), 2)
    y = np.array([0, 1, 1, 1, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0], bool)
    r = stats.permutation_auc(unit[g], y, g, strata_of_unit[g], permutations=1000)
    p, total = _brute_force_p(unit, g, y, strata_of_unit)
    assert r["exact"] and r["permutations"] == total == 144 and r["p"] == pytest.approx(p, abs=1e-12)


def test_within_strata_permutations_against_scipy_samples():
    """permutation_type="samples" exchanges the values at each index across the samples: with one sample per
    grasp slot and one index per object it permutes grasps within objects (equal numbers of grasps)."""
    rng = np.random.default_rng(8)
    objects, grasps, lifts = 2, 4, 3
    unit = rng.normal(size=(objects, grasps)).round(1)  # unit[k, j]: grasp j of object k
    y = rng.random((objects, grasps, lifts)) < 1 / (1 + np.exp(-2 * unit[..., None]))
    strata = np.repeat(np.arange(objects), grasps * lifts)

    def trials(u):
        return np.repeat(u.ravel(), lifts)

    def statistic(*slots):  # slots[j][k]: the score of grasp slot j on object k
        u = np.array(slots).T
        return abs(stats.auc._auc(trials(u), y.ravel(), strata) - 0.5)

    ref = sps.permutation_test([unit[:, j] for j in range(grasps)], statistic, permutation_type="samples", vectorized=False,
                               n_resamples=10_000, alternative="greater")
    g = np.repeat(np.arange(objects * grasps), lifts)
    r = stats.permutation_auc(trials(unit), y.ravel(), g, strata, permutations=10_000)
    assert r["exact"] and r["permutations"] == len(ref.null_distribution) == 576
    assert r["p"] == pytest.approx(ref.pvalue, abs=1e-12)


def test_permutation_auc_monte_carlo_agrees_with_the_exact_p():
    rng = np.random.default_rng(9)
    unit = rng.normal(size=12)
    strata_of_unit = np.repeat([0, 1], 6)
    g = np.repeat(np.arange(12), 3)
    y = rng.random(36) < 1 / (1 + np.exp(-1.2 * unit[g]))
    exact = stats.permutation_auc(unit[g], y, g, strata_of_unit[g], permutations=600_000)
    assert exact["exact"] and exact["permutations"] == 720 ** 2
    mc = stats.permutation_auc(unit[g], y, g, strata_of_unit[g], permutations=4000, seed=1)
    assert not mc["exact"] and mc["permutations"] == 4000
    assert abs(mc["p"] - exact["p"]) < 4 * np.sqrt(exact["p"] * (1 - exact["p"]) / 4000) + 1 / 4000
    pooled = stats.permutation_auc(unit[g], y, g, permutations=4000, seed=1)  # scipy's Monte Carlo (12! orderings)
    assert not pooled["exact"] and 0 < pooled["p"] <= 1


def test_permutation_auc_refuses_units_it_cannot_permute():
    with pytest.raises(ValueError, match="one value per group"):
        stats.permutation_auc([0.1, 0.2, 0.3, 0.4], [0, 1, 0, 1], groups=[0, 0, 1, 1])
    with pytest.raises(ValueError, match="groups must each lie in one stratum"):
        stats.permutation_auc([0.1, 0.1, 0.3, 0.3], [0, 1, 0, 1], groups=[0, 0, 1, 1], strata=[0, 1, 1, 1])
    r = stats.permutation_auc([0.1, 0.2], [1, 1])
    assert np.isnan(r["p"]) and np.isnan(r["auc"])


def test_grasp_separation_batches_against_roc_auc_spearmanr_and_the_exact_permutation_p():
    rng = np.random.default_rng(4)
    S = rng.integers(0, 4, (30, 10)).astype(float)
    C = rng.integers(0, 6, (30, 10)).astype(float)
    auc, rho = stats.auc._batch_auc_spearman(S, C, 5)
    for b in range(30):
        labels = np.concatenate([[1] * int(c) + [0] * (5 - int(c)) for c in C[b]])
        assert auc[b] == pytest.approx(stats.roc_auc(np.repeat(S[b], 5), labels), abs=1e-12)
        assert rho[b] == pytest.approx(sps.spearmanr(S[b], C[b]).statistic, abs=1e-12)
    outcomes = np.array([[1] * k + [0] * (5 - k) for k in (0, 0, 1, 2, 3, 3, 4, 5, 5, 5)])
    perfect = stats.grasp_separation(np.arange(10.0), outcomes, resamples=500, permutations=2000)
    assert perfect["auc"] > 0.9 and perfect["auc_p"] < 0.01 and perfect["excludes_chance"]
    const = stats.grasp_separation(np.ones(10), outcomes, resamples=100, permutations=100)
    assert const["auc"] == 0.5 and const["auc_p"] == 1.0 and not const["excludes_chance"]
    # its random-permutation p against the exact one over all 7! orderings of seven grasps
    score, out7 = np.array([0.5, 0.1, 0.3, 0.9, 0.2, 0.7, 0.4]), outcomes[[0, 2, 3, 9, 1, 6, 4]]
    sep = stats.grasp_separation(score, out7, resamples=10, permutations=20000, seed=3)
    g = np.repeat(np.arange(7), 5)
    exact = stats.permutation_auc(score[g], out7.ravel(), g, permutations=5040)
    assert exact["exact"] and sep["auc"] == exact["auc"]
    assert abs(sep["auc_p"] - exact["p"]) < 4 * np.sqrt(exact["p"] * (1 - exact["p"]) / 20000) + 1e-3
    with pytest.raises(ValueError, match="outcomes must have shape"):
        stats.grasp_separation(np.ones(10), outcomes[:5])
    with pytest.raises(ValueError, match=r"scores must have shape \(K,\).*\(4, 2\)"):
        stats.grasp_separation(np.zeros((4, 2)), outcomes[:4, :2], resamples=5, permutations=5)
    with pytest.raises(TypeError, match="permutations must be an integer"):
        stats.grasp_separation([0.1, 0.2], [[1], [0]], permutations=10.0)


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
