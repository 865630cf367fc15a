"""ROC AUCs: pooled and within strata, bootstrap intervals over the replicated unit, paired differences, permutation
tests, and the separation of grasp scores by outcome.

Part of :mod:`gradelib.stats` (its docstring maps every function to its ``scipy.stats`` method and lists the rules the
lessons follow).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..validation import as_choice, as_count, as_float_array, check_work
from ._common import _ids, _labels, _members, _scores

MAX_EXACT_PERMUTATIONS = 1_000_000
"""Largest number of within-strata orderings :func:`permutation_auc` enumerates exactly (more: Monte Carlo)."""


# ============================================================================ ROC AUC
def _auc(s: np.ndarray, y: np.ndarray, strata) -> float:
    """:func:`roc_auc` on checked arrays by the rank sum (no validation: the loop bootstrap calls it
    thousands of times); equal to :func:`roc_auc` bit for bit (tested)."""
    from scipy.stats import rankdata

    if strata is None:
        npos = int(y.sum())
        nneg = len(y) - npos
        if npos == 0 or nneg == 0:
            return float("nan")
        r = rankdata(s)
        return float((r[y].sum() - npos * (npos + 1) / 2) / (npos * nneg))
    wins = pairs = 0.0
    for k in np.unique(strata):
        m = strata == k
        n = float(y[m].sum() * (~y[m]).sum())
        if n:
            wins += _auc(s[m], y[m], None) * n
            pairs += n
    return float(wins / pairs) if pairs else float("nan")


def _mann_whitney_auc(s: np.ndarray, y: np.ndarray) -> float:
    """``U / (n1 n0)`` of the positives' scores against the negatives' (``scipy.stats.mannwhitneyu``)."""
    from scipy.stats import mannwhitneyu

    npos = int(y.sum())
    nneg = len(y) - npos
    if npos == 0 or nneg == 0:
        return float("nan")
    u = mannwhitneyu(s[y], s[~y], method="asymptotic").statistic  # U1 = R1 - n1 (n1 + 1) / 2
    return float(u / (npos * nneg))


def _pooled_auc(s: np.ndarray, y: np.ndarray, strata):
    """(AUC pooled over strata, {stratum: (auc, pairs, samples)}); the pooling of :func:`_auc`, operation for operation."""
    wins = pairs = 0.0
    per = {}
    for k in np.unique(strata):
        m = strata == k
        n = float(y[m].sum() * (~y[m]).sum())
        a = _mann_whitney_auc(s[m], y[m])
        per[k.item() if hasattr(k, "item") else k] = (a, n, int(m.sum()))
        if n:
            wins += a * n
            pairs += n
    return (float(wins / pairs) if pairs else float("nan")), per


def roc_auc(scores, labels, strata=None) -> float:
    """ROC AUC of ``scores`` (higher = predicted success) against boolean ``labels``.

    The Mann-Whitney statistic: the probability that a random positive scores above a random
    negative, ties counted 1/2, ``U / (n1 n0)`` with ``U`` from ``scipy.stats.mannwhitneyu``; nan
    when one class is empty. With ``strata`` (one id per sample, for example the object), only
    pairs within a stratum are compared (:func:`stratified_auc`): a metric then gets no credit for
    ranking whole objects (easy ones above hard ones), only for ranking grasps on the same object.

    Parameters
    ----------
    scores : (N,) finite numbers, N >= 1.
    labels : (N,) bools or 0/1 (1 = success).
    strata : optional (N,) ids (numbers or strings).

    Returns
    -------
    float in [0, 1], or nan.

    Taught in lessons 06 and 11; used in 12.

    Examples
    --------
    >>> roc_auc([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1])
    0.75
    >>> roc_auc([1, 2, 10, 11], [0, 1, 0, 1], strata=["a", "a", "b", "b"])  # pooled it would be 0.75
    1.0
    """
    s = _scores(scores)
    y = _labels(labels, s.shape, ravel=True)
    if strata is None:
        return _mann_whitney_auc(s, y)
    return _pooled_auc(s, y, _ids(strata, "strata", s.shape))[0]


def stratified_auc(scores, labels, strata) -> dict:
    """The within-stratum (for example within-object) ROC AUC, and each stratum's own.

    Only a positive and a negative of the same stratum are compared; the pooled value weights each
    stratum by its number of such pairs, ``sum_k U_k / sum_k n1_k n0_k`` (van Elteren's stratified
    Mann-Whitney statistic, as an AUC). Scores pooled across objects are compared this way unless
    raw values are argued comparable across objects.

    Parameters
    ----------
    scores : (N,) finite numbers. labels : (N,) bools or 0/1. strata : (N,) ids.

    Returns
    -------
    ``{"auc": float, "strata": {id: {"auc", "pairs", "samples"}}}``; a stratum with one class only
    has ``auc`` nan and ``pairs`` 0 and does not count. ``auc`` equals ``roc_auc(scores, labels, strata)``.

    Taught in lesson 06 (the real lifts of two objects), 07 and 11.

    Examples
    --------
    >>> r = stratified_auc([1, 2, 3, 10, 11, 12], [0, 1, 1, 1, 0, 1], ["pawn"] * 3 + ["nozzle"] * 3)
    >>> r["auc"], r["strata"]["pawn"]["auc"], r["strata"]["nozzle"]["pairs"]
    (0.75, 1.0, 2.0)
    """
    s = _scores(scores)
    y = _labels(labels, s.shape, ravel=True)
    auc, per = _pooled_auc(s, y, _ids(strata, "strata", s.shape))
    return {"auc": auc, "strata": {k: {"auc": a, "pairs": n, "samples": m} for k, (a, n, m) in per.items()}}


def _weighted_aucs(s: np.ndarray, y: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """:func:`_auc` (no strata) of R resamples at once: ``counts`` (R, N) copies of each sample.

    With the samples sorted by score and the copies summed per distinct score (positives ``P``,
    negatives ``Q``), the Mann-Whitney count is ``U = sum_v P_v (Q_{<v} + Q_v / 2)``: every pair
    of a positive above a negative counts 1, a tie 1/2. Every term is a multiple of 1/2, so the sums
    are exact in floating point in any order (as the rank sum is), and each value equals
    :func:`_auc` of the resampled arrays bit for bit (``tests/stats/``).
    """
    order = np.argsort(s, kind="stable")
    ss, ys = s[order], y[order]
    starts = np.flatnonzero(np.r_[True, ss[1:] != ss[:-1]])  # first sample of each distinct score
    c = counts[:, order].astype(float)
    P = np.add.reduceat(np.where(ys, c, 0.0), starts, axis=1)
    Q = np.add.reduceat(np.where(ys, 0.0, c), starts, axis=1)
    u = np.sum(P * (np.cumsum(Q, axis=1) - Q + 0.5 * Q), axis=1)
    npairs = P.sum(axis=1) * Q.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(npairs > 0, u / np.where(npairs > 0, npairs, 1.0), np.nan)


def _resampled_aucs(s: np.ndarray, y: np.ndarray, strata, counts: np.ndarray) -> np.ndarray:
    """:func:`_auc` of R resamples at once (``counts`` as in :func:`_weighted_aucs`); ``strata`` is
    None or the sample indices of each stratum (:func:`_members`, in ``np.unique`` order), pooled
    with the same operations in the same order as :func:`_auc`: bit-identical values."""
    if strata is None:
        return _weighted_aucs(s, y, counts)
    wins = np.zeros(len(counts))
    pairs = np.zeros(len(counts))
    for m in strata:
        c, ym = counts[:, m], y[m]
        n = c[:, ym].sum(axis=1).astype(float) * c[:, ~ym].sum(axis=1)
        a = _weighted_aucs(s[m], ym, c)
        wins = np.where(n > 0, wins + a * n, wins)  # a is nan where n == 0 (a class missing)
        pairs = pairs + n
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(pairs > 0, wins / np.where(pairs > 0, pairs, 1.0), np.nan)


def _group_draws(rng, groups: int, resamples: int, chunk: int):
    """The drawn groups of every resample, ``chunk`` resamples at a time: (rows, groups) index matrices.

    One call per chunk draws what one ``rng.integers(0, groups, groups)`` call per resample draws,
    in the same order (numpy's generator fills row by row; tested)."""
    for start in range(0, resamples, chunk):
        rows = min(chunk, resamples - start)
        yield rng.integers(0, groups, (rows, groups))


def _draw_counts(draws: np.ndarray, groups: int) -> np.ndarray:
    """(rows, groups) copies of each group in each resample, from an index matrix of drawn groups."""
    rows = len(draws)
    flat = draws + groups * np.arange(rows)[:, None]
    return np.bincount(flat.ravel(), minlength=rows * groups).reshape(rows, groups)


def _aucs_of_draws(s, y, st, inv, groups: int, draws: np.ndarray, vectorised: bool = True) -> np.ndarray:
    """The AUC of each resample given its drawn groups (``draws`` (R, G) indices into the ids of ``inv``).

    ``vectorised``: from the copy counts (:func:`_resampled_aucs`, the "counts" method); otherwise
    each resample is built by concatenating its drawn groups' samples and scored by :func:`_auc`
    (the "loop" method, the reference). The two are equal bit for bit on any index matrix while
    every resample holds fewer than about 9e7 samples (every sum of halves they form is then below
    2^53 and exact; tested on identical index matrices)."""
    if not vectorised:
        members = _members(inv, groups)
        out = []
        for row in draws:
            pick = np.concatenate([members[i] for i in row])
            out.append(_auc(s[pick], y[pick], None if st is None else st[pick]))
        return np.array(out, dtype=float)
    strata = None
    if st is not None:
        labels, sinv = np.unique(st, return_inverse=True)
        strata = _members(sinv, len(labels))
    return _resampled_aucs(s, y, strata, _draw_counts(draws, groups)[:, inv])  # copies of each sample: its group's draws


def _bootstrap_values(s, y, st, g, resamples: int, seed: int, vectorised: bool = True) -> np.ndarray:
    """The AUC of every resample (nan where one class is missing), in the order they are drawn.

    Resample r draws ``len(groups)`` groups with replacement (``rng.integers``, as one call per
    resample) and holds every sample of each drawn group once per draw. Both methods score the
    same draws (:func:`_aucs_of_draws`); the loop draws one resample at a time, as the reference
    always did, the counts method a chunk of about 1e6 copy counts at once. (Groups of equal size
    keep a resample at the input's size, which ``check_work`` bounds by 5e7; very unequal groups
    can draw larger resamples.)
    """
    ids, inv = np.unique(g, return_inverse=True)
    rng = np.random.default_rng(seed)
    chunk = max(1, 1_000_000 // max(len(s), 1)) if vectorised else 1  # resamples per chunk
    return np.concatenate([_aucs_of_draws(s, y, st, inv, len(ids), d, vectorised)
                           for d in _group_draws(rng, len(ids), resamples, chunk)])


def bootstrap_auc(scores, labels, groups=None, resamples: int = 2000, seed: int = 0, strata=None,
                  method: str = "counts") -> dict:
    """ROC AUC with a 95% percentile bootstrap interval, resampling whole ``groups``.

    Repeats of one grasp share its metric value and are not independent; resampling grasps
    (``groups``: one id per trial) rather than trials keeps the interval honest.

    Parameters
    ----------
    scores : (N,) finite numbers. labels : (N,) bools or 0/1.
    groups : optional (N,) ids, the resampled unit (default: every sample its own group).
    resamples : int >= 1 (times N at most :data:`gradelib.validation.MAX_STEPS`). seed : int >= 0.
    strata : optional (N,) ids, as in :func:`roc_auc` (the AUC within strata; groups are drawn
        from all groups, as before).
    method : ``"counts"`` (default) scores chunks of resamples at once from how often each trial
        is drawn; ``"loop"`` builds each resample and scores it, the reference. Both give the same
        values bit for bit (``benchmarks/results/bootstrap.md`` for the speed). ``scipy.stats.bootstrap``
        cannot resample by group; over group ids with a statistic that concatenates the drawn
        groups it gives the same interval within Monte Carlo error (tested).

    Returns
    -------
    ``{"auc", "ci": (low, high), "se"}`` (nan interval when no resample has both classes).

    Taught in lessons 06 and 11; used in 12 (bootstrap over objects).

    Examples
    --------
    >>> r = bootstrap_auc([0.1, 0.4, 0.35, 0.8, 0.7, 0.2], [0, 0, 1, 1, 1, 0], resamples=200)
    >>> r["auc"], r["ci"][0] < r["auc"] <= r["ci"][1]
    (0.8888888888888888, True)
    """
    s = _scores(scores)
    y = _labels(labels, s.shape, ravel=True)
    g = np.arange(len(s)) if groups is None else _ids(groups, "groups", s.shape)
    st = None if strata is None else _ids(strata, "strata", s.shape)
    resamples = as_count(resamples, "resamples", minimum=1)
    check_work(resamples * s.size, "resamples * len(scores)")
    seed = as_count(seed, "seed")
    method = as_choice(method, "method", ("counts", "loop"))
    aucs = _bootstrap_values(s, y, st, g, resamples, seed, method == "counts")
    values = aucs[np.isfinite(aucs)]
    auc = _auc(s, y, st)
    if values.size == 0:
        return {"auc": auc, "ci": (float("nan"), float("nan")), "se": float("nan")}
    return {"auc": auc, "ci": (float(np.percentile(values, 2.5)), float(np.percentile(values, 97.5))),
            "se": float(np.std(values))}


def paired_auc_difference(scores, other, labels, groups=None, strata=None, resamples: int = 2000, seed: int = 0) -> dict:
    """Difference of two scores' ROC AUCs on the same trials, with a paired bootstrap over ``groups``.

    Two metrics scored on the same grasps are compared paired: every resample draws the groups
    once and scores both metrics on it (:func:`bootstrap_auc`'s draws and counts method), so what
    the grasps share (their outcomes) cancels in the difference. Whether the two marginal
    intervals overlap is not this test and says much less.

    Parameters
    ----------
    scores, other : (N,) finite numbers, two metrics on the same trials (higher = predicted success).
    labels : (N,) bools or 0/1. groups, strata, resamples, seed : as in :func:`bootstrap_auc`.

    Returns
    -------
    ``{"difference": AUC(scores) - AUC(other), "ci": (low, high), "se", "auc", "other_auc"}``
    (95% percentile interval over the resamples where both AUCs exist; nan when none).

    Taught in lesson 11 (which metric ranks an object's grasps best), used in 06.

    Examples
    --------
    >>> y = [0, 0, 1, 1, 0, 1, 1, 0]
    >>> d = paired_auc_difference([1, 2, 3, 4, 2, 5, 6, 1], [4, 1, 2, 3, 3, 1, 2, 4], y, resamples=300)
    >>> round(d["difference"], 4), d["ci"][0] > 0
    (0.75, True)
    """
    s = _scores(scores)
    o = as_float_array(other, "other").ravel()
    if o.shape != s.shape:
        raise ValueError(f"other must have the shape of scores {s.shape}, got {np.shape(other)}")
    y = _labels(labels, s.shape, ravel=True)
    g = np.arange(len(s)) if groups is None else _ids(groups, "groups", s.shape)
    st = None if strata is None else _ids(strata, "strata", s.shape)
    resamples = as_count(resamples, "resamples", minimum=1)
    check_work(2 * resamples * s.size, "2 * resamples * len(scores)")
    seed = as_count(seed, "seed")
    ids, inv = np.unique(g, return_inverse=True)
    rng = np.random.default_rng(seed)
    chunk = max(1, 1_000_000 // max(len(s), 1))
    diff = np.concatenate([_aucs_of_draws(s, y, st, inv, len(ids), d) - _aucs_of_draws(o, y, st, inv, len(ids), d)
                           for d in _group_draws(rng, len(ids), resamples, chunk)])
    diff = diff[np.isfinite(diff)]
    a, b = _auc(s, y, st), _auc(o, y, st)
    ci = (float(np.percentile(diff, 2.5)), float(np.percentile(diff, 97.5))) if diff.size else (float("nan"),) * 2
    return {"difference": a - b, "ci": ci, "se": float(np.std(diff)) if diff.size else float("nan"), "auc": a, "other_auc": b}


# ============================================================================ permutation tests of the AUC
def _units(s, y, g, st):
    """Per-unit scores and, per stratum, (unit indices, sample->local unit, labels, pairs)."""
    ids, first, inv = np.unique(g, return_index=True, return_inverse=True)  # first: each group's first sample
    unit_score = s[first]
    if not np.array_equal(unit_score[inv], s):
        raise ValueError("scores must be one value per group (a grasp's repeats share its score): permutations move whole groups")
    if st is None:
        unit_stratum = np.zeros(len(ids), int)
    else:
        _, sinv = np.unique(st, return_inverse=True)
        unit_stratum = sinv[first]
        if not np.array_equal(unit_stratum[inv], sinv):
            raise ValueError("groups must each lie in one stratum (a grasp belongs to one object): permutations stay within strata")
    blocks = []
    for k in np.unique(unit_stratum):
        units = np.flatnonzero(unit_stratum == k)
        local = np.full(len(ids), -1)
        local[units] = np.arange(len(units))
        m = unit_stratum[inv] == k
        blocks.append((units, local[inv[m]], y[m], float(y[m].sum() * (~y[m]).sum())))
    return unit_score, blocks


def _block_u(S: np.ndarray, local: np.ndarray, yb: np.ndarray) -> np.ndarray:
    """Mann-Whitney U of one stratum for each row of unit scores ``S`` (B, units): exact (sums of halves)."""
    from scipy.stats import rankdata

    npos = int(yb.sum())
    if npos == 0 or npos == len(yb):
        return np.zeros(len(S))
    r = rankdata(S[:, local], axis=1)
    return r[:, yb].sum(axis=1) - npos * (npos + 1) / 2


def permutation_auc(scores, labels, groups=None, strata=None, permutations: int = 9999, seed: int = 0) -> dict:
    """Two-sided permutation test of ``|AUC - 1/2|``, permuting whole groups' scores (within strata).

    The null: the score says nothing about the outcome, so the groups' scores (a grasp's, shared by
    its repeated lifts) are exchangeable, within each stratum (object) when ``strata`` is given.
    The statistic is the (stratified) AUC of :func:`stratified_auc`.

    Parameters
    ----------
    scores : (N,) finite numbers, one value per group. labels : (N,) bools or 0/1.
    groups : optional (N,) ids (default: every sample its own group).
    strata : optional (N,) ids; every group must lie in one stratum.
    permutations : int >= 1. When every ordering of the groups within strata (``prod_k G_k!``) is
        at most ``permutations`` (and :data:`MAX_EXACT_PERMUTATIONS`), the test is exact: the
        p-value is the fraction of all orderings whose ``|AUC - 1/2|`` reaches the observed one.
        Otherwise ``permutations`` random orderings give ``(1 + #{>=}) / (1 + permutations)``.
    seed : int >= 0, for the random orderings.

    Returns
    -------
    ``{"auc", "p", "exact": bool, "permutations": int}`` (orderings used); ``p`` is nan when no
    stratum has both classes. Without strata (or with one) this is
    ``scipy.stats.permutation_test(..., permutation_type="pairings")`` on the groups' scores; with
    strata the orderings are enumerated or drawn per stratum and combined (tested against
    ``permutation_type="samples"``, which permutes within strata of equal size, and by brute force).

    Taught in lesson 06 (exact within-object p-values of the real lifts) and 11.

    Examples
    --------
    >>> s, y = [1, 2, 3, 4, 11, 12, 13, 14], [0, 0, 1, 1, 0, 0, 1, 1]
    >>> r = permutation_auc(s, y, strata=[0, 0, 0, 0, 1, 1, 1, 1])
    >>> r["auc"], round(r["p"], 4), r["exact"], r["permutations"]  # 32 of the 576 orderings are as far from 1/2
    (1.0, 0.0556, True, 576)
    """
    s = _scores(scores)
    y = _labels(labels, s.shape, ravel=True)
    g = np.arange(len(s)) if groups is None else _ids(groups, "groups", s.shape)
    st = None if strata is None else _ids(strata, "strata", s.shape)
    permutations = as_count(permutations, "permutations", 1, 10_000_000)
    check_work(permutations * s.size, "permutations * len(scores)")
    seed = as_count(seed, "seed")
    unit_score, blocks = _units(s, y, g, st)
    auc = _auc(s, y, st)
    pairs = sum(b[3] for b in blocks)
    orderings = math.prod(math.factorial(len(b[0])) for b in blocks)
    # one stratum: scipy's rule (exact when every ordering fits in `permutations`); several: also at most
    # MAX_EXACT_PERMUTATIONS, since the strata's orderings are listed and combined in memory
    exact = orderings <= permutations and (len(blocks) == 1 or orderings <= MAX_EXACT_PERMUTATIONS)
    if pairs == 0:
        return {"auc": auc, "p": float("nan"), "exact": exact, "permutations": orderings if exact else permutations}

    def statistic(unit_rows):  # (B, units) -> |AUC - 1/2| (B,)
        u = sum(_block_u(unit_rows[:, units], local, yb) for units, local, yb, _ in blocks)
        return np.abs(u / pairs - 0.5)

    chunk = max(1, 1_000_000 // max(len(s), 1))
    if len(blocks) == 1:
        from scipy.stats import permutation_test

        def stat(x, axis=-1):
            x = np.moveaxis(np.asarray(x), axis, -1)
            return statistic(x.reshape(-1, x.shape[-1])).reshape(x.shape[:-1])

        res = permutation_test((unit_score,), stat, permutation_type="pairings", vectorized=True, n_resamples=permutations,
                               alternative="greater", batch=chunk, rng=np.random.default_rng(seed))
        return {"auc": auc, "p": float(res.pvalue), "exact": exact, "permutations": orderings if exact else permutations}
    observed = float(statistic(unit_score[None])[0])
    tol = abs(observed) * 100 * np.finfo(float).eps  # scipy.stats.permutation_test's tolerance
    if exact:
        total = np.zeros(1)
        for units, local, yb, _ in blocks:
            perms = np.array(list(itertools.permutations(range(len(units)))), dtype=int).reshape(-1, len(units))
            u = _block_u(unit_score[units][perms], local, yb)
            total = (total[:, None] + u[None, :]).ravel()  # every combination of the strata's orderings
        null = np.abs(total / pairs - 0.5)
        return {"auc": auc, "p": float(np.mean(null >= observed - tol)), "exact": True, "permutations": orderings}
    rng = np.random.default_rng(seed)
    hits = 0
    for start in range(0, permutations, chunk):
        rows = min(chunk, permutations - start)
        S = np.empty((rows, len(unit_score)))
        for units, *_ in blocks:
            S[:, units] = unit_score[units][np.argsort(rng.random((rows, len(units))), axis=1)]
        hits += int(np.sum(statistic(S) >= observed - tol))
    return {"auc": auc, "p": float((1 + hits) / (1 + permutations)), "exact": False, "permutations": permutations}


def _batch_auc_spearman(S: np.ndarray, C: np.ndarray, R: int):
    """Row-wise ROC AUC over lifts and Spearman of scores vs success counts: S, C (B, K) -> (B,), (B,).

    Each of the K grasps contributes ``C`` positive and ``R - C`` negative lifts sharing its score, so
    the AUC is ``sum_ij C_i (R - C_j) [S_i > S_j] + 1/2 [S_i = S_j]`` over the positive-negative pairs
    (equal to :func:`roc_auc` on the repeated scores, and the correlation to ``spearmanr``; tested).
    """
    from scipy.stats import rankdata

    F = R - C
    cmp = (S[:, :, None] > S[:, None, :]) + 0.5 * (S[:, :, None] == S[:, None, :])
    wins = np.einsum("bi,bij,bj->b", C, cmp, F)
    pairs = C.sum(axis=1) * F.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        auc = np.where(pairs > 0, wins / np.where(pairs > 0, pairs, 1), np.nan)
        rs, rc = rankdata(S, axis=1), rankdata(C, axis=1)
        rs, rc = rs - rs.mean(axis=1, keepdims=True), rc - rc.mean(axis=1, keepdims=True)
        den = np.sqrt((rs * rs).sum(axis=1) * (rc * rc).sum(axis=1))
        rho = np.where(den > 0, (rs * rc).sum(axis=1) / np.where(den > 0, den, 1), np.nan)
    return auc, rho


def grasp_separation(scores, outcomes, resamples: int = 2000, permutations: int = 5000, seed: int = 0) -> dict:
    """How well per-grasp ``scores`` separate real outcomes, with intervals over GRASPS.

    Parameters
    ----------
    scores : (K,) one value per grasp, higher = predicted success.
    outcomes : (K, R) 0/1, the R repeated lifts of each grasp (1 = success).
    resamples : bootstrap size: each resample draws K grasps with replacement, each with all its
        lifts (repeats of one grasp share its score and are not independent samples).
    permutations : random permutations of the scores over the grasps (the null "the metric says
        nothing about the outcome"), for two-sided p-values (for an exact or within-object p-value
        of the AUC: :func:`permutation_auc`).
    seed : int >= 0.

    Returns
    -------
    dict with ``auc`` (ROC AUC over the K R lifts, :func:`roc_auc`), ``auc_ci`` (95% percentile
    bootstrap), ``auc_p`` (permutation p-value of ``|AUC - 1/2|``), ``spearman`` (rank correlation
    of the scores with the success counts), ``spearman_ci``, ``spearman_p``, and ``excludes_chance``
    (both intervals exclude chance and both p-values are below 0.05). A constant score gives AUC
    1/2, nan correlations and p = 1. Pooled over objects: pass one object's grasps, or use
    :func:`stratified_auc` and :func:`permutation_auc` with strata. Taught in lessons 06 and 07.

    Examples
    --------
    >>> r = grasp_separation([0.1, 0.2, 0.3, 0.4], [[0, 0], [0, 1], [1, 1], [1, 1]], resamples=100, permutations=100)
    >>> round(r["auc"], 3), r["spearman"] > 0.9
    (0.967, True)
    """
    if np.ndim(as_float_array(scores, "scores")) != 1:
        raise ValueError(f"scores must have shape (K,), one value per grasp, got shape {np.shape(scores)}")
    s = _scores(scores)
    y = as_float_array(outcomes, "outcomes")
    if y.ndim != 2 or y.shape[0] != s.shape[0] or y.shape[1] == 0:
        raise ValueError(f"outcomes must have shape (K, R) with K = {s.shape[0]} grasps and R >= 1 lifts, got {y.shape}")
    y = _labels(y, y.shape, "outcomes")
    resamples = as_count(resamples, "resamples", minimum=1)
    permutations = as_count(permutations, "permutations", minimum=1)
    check_work((resamples + permutations) * s.size ** 2, "(resamples + permutations) * len(scores)^2")
    seed = as_count(seed, "seed")
    K, R = y.shape
    counts = y.sum(axis=1).astype(float)
    rng = np.random.default_rng(seed)
    boot_idx = rng.integers(0, K, (int(resamples), K))
    perm_idx = np.array([rng.permutation(K) for _ in range(int(permutations))])
    auc_b, rho_b = _batch_auc_spearman(s[boot_idx], counts[boot_idx], R)
    auc_q, rho_q = _batch_auc_spearman(s[perm_idx], np.broadcast_to(counts, perm_idx.shape), R)
    auc_0, rho_0 = _batch_auc_spearman(s[None], counts[None], R)
    auc, rho = float(auc_0[0]), float(rho_0[0])
    boot = np.stack([auc_b, rho_b], axis=1)
    perm = np.stack([auc_q, rho_q], axis=1)

    def interval(v):
        v = v[np.isfinite(v)]
        return (float(np.percentile(v, 2.5)), float(np.percentile(v, 97.5))) if len(v) else (float("nan"), float("nan"))

    def p_value(observed, null, values):
        if not np.isfinite(observed):
            return 1.0
        d = np.abs(np.nan_to_num(values, nan=null) - null)
        return float((1 + np.sum(d >= abs(observed - null) - 1e-12)) / (1 + len(values)))

    auc_ci, rho_ci = interval(boot[:, 0]), interval(boot[:, 1])
    auc_p, rho_p = p_value(auc, 0.5, perm[:, 0]), p_value(rho, 0.0, perm[:, 1])
    excludes = bool((auc_ci[0] > 0.5 or auc_ci[1] < 0.5) and (rho_ci[0] > 0 or rho_ci[1] < 0) and auc_p < 0.05 and rho_p < 0.05)
    return {"auc": auc, "auc_ci": auc_ci, "auc_p": auc_p, "spearman": rho, "spearman_ci": rho_ci, "spearman_p": rho_p,
            "excludes_chance": excludes}


