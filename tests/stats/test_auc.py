"""gradelib.stats.auc: ROC AUC as Mann-Whitney U, strata, grouped bootstraps against scipy, exact and Monte Carlo
permutation tests, grasp separation."""

import itertools
import numpy as np
import pytest
from scipy import stats as sps

from gradelib import stats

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

