"""The course's statistics, in one place, on ``scipy.stats``.

Every interval, test and rank statistic a lesson prints comes from here (``metrics``, ``sim``,
``bandits``, ``gqcnn`` and ``control`` call these functions; the names they kept are imports of
these). Each function names the ``scipy.stats`` method it is, or the one it is tested against where
the course keeps a faster path that gives the same numbers (``tests/test_stats.py``):

=============================  ==================================================  ===========
function                       scipy.stats                                         lessons
=============================  ==================================================  ===========
:func:`wilson_interval`        ``binomtest(k, n).proportion_ci(level, "wilson")``  06 08 09 12
:func:`roc_auc`                ``mannwhitneyu``: AUC = U / (n1 n0)                 06 11 12
:func:`stratified_auc`         ``mannwhitneyu`` within each stratum, pooled        06 07 11
:func:`bootstrap_auc`          ``bootstrap`` over group ids (tested within MC)     06 11 12
:func:`paired_auc_difference`  ``bootstrap`` over group ids, both scores at once   06 11
:func:`permutation_auc`        ``permutation_test`` (pairings; samples: strata)    06 11
:func:`grasp_separation`       ``permutation_test``, ``spearmanr`` (tested)        06 07
:func:`rank_agreement`         ``spearmanr``, ``permutation_test`` (tested)        11
:func:`bootstrap_mean`         ``bootstrap`` over group ids (tested within MC)     12
:func:`median_interval`        ``bootstrap(np.median)`` (tested within MC)         12
:func:`paired_ratio`           ``bootstrap(paired=True)`` (tested within MC)       12
:func:`sign_test`              ``binomtest(k, n, 0.5)``                            07 12
:func:`wilcoxon_test`          ``wilcoxon``                                        12
:func:`paired_comparison`      the three above on the same units                   07 12
:func:`censored_total`         (bookkeeping: which totals are lower bounds)        12
=============================  ==================================================  ===========

Why a faster path instead of scipy's own call, where there is one: ``binomtest`` computes its
p-value on construction (about 2 ms; :func:`gradelib.metrics.robust_force_closure` returns a
Wilson interval with every estimate and must take under 0.5 ms), so :func:`wilson_interval`
evaluates scipy's Wilson expressions with scipy's z and equals ``proportion_ci`` bit for bit;
``scipy.stats.bootstrap`` cannot take given resamples or resample whole groups, so the grouped
bootstraps draw their own index matrices (and give the numbers the lessons printed before
``stats`` existed, bit for bit).

The rules the lessons follow, and the function for each:

* **Units.** Resample and permute the unit that was replicated: a grasp with its repeated lifts,
  an object with its grasps, a seed with its whole run (``groups`` arguments), never the lifts.
* **Paired.** Two methods on the same seeds, grasps or objects are compared paired:
  :func:`paired_ratio` (its interval resamples the shared units), :func:`sign_test` and
  :func:`wilcoxon_test` over the shared units, or all three at once (:func:`paired_comparison`).
  Whether two marginal intervals overlap is not a test: "not better beyond the intervals" is not
  a finding.
* **Within objects.** Scores pooled across objects are compared within objects unless the lesson
  argues that raw values are comparable across objects: :func:`stratified_auc`,
  :func:`permutation_auc` with ``strata`` (permutations within each object).
* **Censoring.** A run stopped at a budget did not finish: its recorded value is a lower bound.
  :func:`censored_total` says which totals and medians are lower bounds; :func:`sign_test` with
  ``budget`` compares runs honestly (a censored run loses only to a run that finished, and two
  censored runs are undecided); :func:`paired_ratio` with ``budget`` says which way its ratio is
  bounded; :func:`wilcoxon_test` refuses to rank differences it does not know.
* **Worst cases.** The largest of N sampled values is "the largest of N samples", not the worst
  case; a claim about the true worst needs a bound from an optimiser.

Examples
--------
>>> wilson_interval(5, 10)  # doctest: +ELLIPSIS
(0.2365..., 0.7634...)
>>> roc_auc([0.1, 0.4, 0.35, 0.8], [0, 0, 1, 1])
0.75
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .validation import ArgumentTypeError, as_choice, as_count, as_float_array, as_probability, check_work

__all__ = [
    "wilson_interval",
    "roc_auc",
    "stratified_auc",
    "bootstrap_auc",
    "paired_auc_difference",
    "permutation_auc",
    "grasp_separation",
    "rank_agreement",
    "bootstrap_mean",
    "median_interval",
    "paired_ratio",
    "sign_test",
    "wilcoxon_test",
    "paired_comparison",
    "censored_total",
]

MAX_EXACT_PERMUTATIONS = 1_000_000
"""Largest number of within-strata orderings :func:`permutation_auc` enumerates exactly (more: Monte Carlo)."""


# ============================================================================ argument checks
def _scores(scores) -> np.ndarray:
    s = as_float_array(scores, "scores").ravel()
    if s.size == 0:
        raise ValueError("scores must hold at least one value, got an empty array")
    return s


def _labels(labels, shape, name: str = "labels", ravel: bool = False) -> np.ndarray:
    """Outcomes as bools: bools or the numbers 0 and 1 (NaN, strings, 0.5 refused)."""
    if labels is None or isinstance(labels, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be booleans or 0/1, got {type(labels).__name__}")
    try:
        y = np.asarray(labels)
    except ValueError as exc:
        raise ValueError(f"{name} must be a rectangular array of booleans or 0/1 (got a ragged sequence)") from exc
    y = y.ravel() if ravel else y
    if y.dtype.kind not in "biuf":
        raise ArgumentTypeError(f"{name} must be booleans or 0/1 (1 = success), got an array of dtype {y.dtype}")
    if shape is not None and y.shape != shape:
        raise ValueError(f"{name} must have the shape of scores {shape}, got {y.shape}")
    if y.dtype != bool and not np.isin(y, (0, 1)).all():
        raise ValueError(f"{name} must be booleans or 0/1 (1 = success)")
    return y.astype(bool)


def _ids(ids, name: str, shape) -> np.ndarray:
    """One id (number or string) per sample, for groups and strata."""
    if ids is None or isinstance(ids, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be an array of ids, one per score, got {type(ids).__name__}")
    g = np.asarray(ids)
    if g.dtype == object or g.dtype.kind == "c":
        raise ArgumentTypeError(f"{name} must be numbers or strings (one id per score), got dtype {g.dtype}")
    g = g.ravel()
    if g.shape != shape:
        raise ValueError(f"{name} must have the shape of scores {shape}, got {np.asarray(ids).shape}")
    if g.dtype.kind == "f" and not np.all(np.isfinite(g)):
        raise ValueError(f"{name} must be finite ids (no NaN)")
    return g


def _members(inv: np.ndarray, count: int) -> list:
    """Indices of the samples of each id ``0 .. count - 1`` (``inv`` from ``np.unique``), ascending."""
    order = np.argsort(inv, kind="stable")
    return np.split(order, np.cumsum(np.bincount(inv, minlength=count))[:-1])


def _level(level, name: str = "level") -> float:
    """A confidence level strictly between 0 and 1."""
    v = as_probability(level, name)
    if not 0.0 < v < 1.0:
        raise ValueError(f"{name} must be strictly between 0 and 1, got {v}")
    return v


def _paired(baseline, new, positive: bool = False):
    """Two (n,) arrays of one value per shared unit (seed, grasp, object)."""
    b = as_float_array(baseline, "baseline", allow_empty=False)
    v = as_float_array(new, "new", allow_empty=False)
    if b.ndim != 1 or v.ndim != 1 or b.size != v.size:
        raise ValueError(f"baseline and new must have one value per seed each, got {b.size} and {v.size}")
    if positive and (np.any(v <= 0) or np.any(b <= 0)):
        raise ValueError("baseline and new must be positive pull counts")
    return b, v


def _budget(budget):
    if budget is None:
        return None
    b = as_float_array(budget, "budget")
    if b.ndim != 0 or b < 0:
        raise ValueError(f"budget must be one non-negative number (runs recorded above it are censored), got {budget!r:.40}")
    return float(b)


# ============================================================================ proportions
def wilson_interval(successes: int, n: int, level: float = 0.95):
    """Wilson score interval of a binomial proportion (default 95%).

    Parameters
    ----------
    successes : int, 0 <= successes <= n.
    n : int >= 1, the trials.
    level : confidence level, strictly between 0 and 1.

    Returns
    -------
    ``(low, high)``, two floats within [0, 1]: ``scipy.stats.binomtest(successes, n)
    .proportion_ci(level, method="wilson")``, bit for bit (tested), with the exact normal quantile
    (1.959964 at 95%; the course used 1.96 before ``stats`` existed). ``low`` is 0 at 0 successes
    and ``high`` is 1 at n. Scipy's expressions are evaluated here because ``binomtest`` also
    computes a p-value, which costs milliseconds (the module docstring says why that matters).

    Taught in lesson 06 (how wide it is at 10 samples), used in 08, 09 (slip-detector rates), 12.

    Examples
    --------
    >>> tuple(round(v, 3) for v in wilson_interval(5, 10))
    (0.237, 0.763)
    >>> wilson_interval(0, 10)[0], wilson_interval(10, 10)[1]
    (0.0, 1.0)
    """
    from scipy.special import ndtri

    n = as_count(n, "n", minimum=1)
    successes = as_count(successes, "successes")
    if successes > n:
        raise ValueError(f"successes must be at most n = {n}, got {successes}")
    level = _level(level)
    # scipy.stats._binomtest._binom_wilson_conf_int (two-sided, no correction), operation for operation
    k = successes
    p = k / n
    z = ndtri(0.5 + 0.5 * level)
    denom = 2 * (n + z**2)
    center = (2 * n * p + z**2) / denom
    q = 1 - p
    delta = z / denom * math.sqrt(4 * n * p * q + z**2)
    lo = 0.0 if k == 0 else center - delta
    hi = 1.0 if k == n else center + delta
    return float(lo), float(hi)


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
    :func:`_auc` of the resampled arrays bit for bit (``tests/test_stats.py``).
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


# ============================================================================ rank correlation
def _centred_ranks(A):
    """Average ranks along the last axis less their mean (multiples of 1/2)."""
    from scipy.stats import rankdata

    return rankdata(A, axis=-1) - (np.shape(A)[-1] + 1) / 2


def _pearson_of_centred(rx, ry):
    """Pearson correlation of centred ranks along the last axis (broadcast; nan where either is constant).
    The products of multiples of 1/2 are multiples of 1/4: every sum is exact, in any order or shape."""
    den = np.sqrt(np.sum(rx * rx, axis=-1) * np.sum(ry * ry, axis=-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, np.sum(rx * ry, axis=-1) / np.where(den > 0, den, 1.0), np.nan)


def _spearman_rows(x, Y):
    """Spearman correlation of ``x`` (n,) with each row of ``Y`` (k, n): Pearson of average ranks (nan if constant)."""
    return _pearson_of_centred(_centred_ranks(x), _centred_ranks(Y))


def _bootstrap_spearman(x, y, picks):
    """Spearman correlation of ``x[pick]`` with ``y[pick]`` for each row ``pick`` of ``picks`` (R, n),
    all rows at once: :func:`_spearman_rows`'s formula per resample (the same values bit for bit; a test compares)."""
    return _pearson_of_centred(_centred_ranks(x[picks]), _centred_ranks(y[picks]))


def rank_agreement(real, simulated, resamples: int = 2000, permutations: int = 20000, seed: int = 0):
    """Spearman rank correlation of simulated with real success counts, with its uncertainty.

    Parameters
    ----------
    real : (K,) real success counts of K grasps, K >= 3.
    simulated : (K,) simulated success counts of the same grasps, or (V, K): V model variants.
    resamples : bootstrap resamples of the **grasps** (a grasp's real and simulated counts stay
        together); resamples in which either side is constant have no correlation and are skipped.
    permutations : random permutations of the grasps' simulated counts against their real ones.
    seed : int >= 0.

    Returns
    -------
    Per variant (a dict for a 1-D ``simulated``, a list of V dicts for 2-D): ``spearman`` (equal
    to ``scipy.stats.spearmanr`` to rounding; computed from exact rank sums); ``ci`` (low, high),
    the 95% percentile bootstrap interval; ``p``, the two-sided permutation p-value
    ``(1 + #{|rho_perm| >= |rho|}) / (1 + permutations)``: how often counts that carry no
    information about which grasp is which correlate this strongly (tested against the exact
    enumeration); ``p_family``, the same against the largest ``|rho_perm|`` over all V variants
    under one shared permutation (max-statistic correction: trying V variants and reporting the
    best is accounted for); ``resamples``, how many bootstrap resamples had a correlation.
    Taught in lesson 11.

    Examples
    --------
    >>> a = rank_agreement([0, 1, 2, 3, 4], [0, 2, 1, 3, 4], resamples=200, permutations=200)
    >>> a["spearman"], a["p"] < 0.2
    (0.9, True)
    """
    x = as_float_array(real, "real").ravel()
    Y = as_float_array(simulated, "simulated")
    single = Y.ndim == 1
    Y = Y[None] if single else Y
    if Y.ndim != 2 or Y.shape[1] != x.size or x.size < 3:
        raise ValueError(f"simulated must have shape (K,) or (V, K) with K = len(real) >= 3, got {Y.shape} and K = {x.size}")
    resamples = as_count(resamples, "resamples", 1, 1_000_000)
    permutations = as_count(permutations, "permutations", 1, 10_000_000)
    seed = as_count(seed, "seed")
    rng = np.random.default_rng(seed)
    rho = _spearman_rows(x, Y)
    perm = np.argsort(rng.random((int(permutations), x.size)), axis=1)
    null = np.abs(np.stack([_spearman_rows(x, y[perm]) for y in Y]))  # (V, permutations); one permutation shared
    top = np.nanmax(np.where(np.isfinite(null), null, -1.0), axis=0)
    picks = rng.integers(0, x.size, (int(resamples), x.size))
    out = []
    for v, y in enumerate(Y):
        boot = _bootstrap_spearman(x, y, picks)
        boot = boot[np.isfinite(boot)]
        finite = np.isfinite(rho[v])
        out.append({"spearman": float(rho[v]),
                    "ci": (float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))) if boot.size else (float("nan"),) * 2,
                    "p": float((1 + np.sum(null[v] >= abs(rho[v]) - 1e-12)) / (1 + int(permutations))) if finite else float("nan"),
                    "p_family": float((1 + np.sum(top >= abs(rho[v]) - 1e-12)) / (1 + int(permutations))) if finite else float("nan"),
                    "resamples": int(boot.size)})
    return out[0] if single else out


# ============================================================================ bootstrap of means and medians
def bootstrap_mean(values, groups=None, resamples: int = 2000, seed: int = 0) -> dict:
    """Mean of ``values`` with a 95% percentile bootstrap interval, resampling whole ``groups``.

    Parameters
    ----------
    values : (N,) finite numbers (for an accuracy: 1.0 where a prediction is right, else 0.0).
    groups : optional (N,) ids, the resampled unit (objects: grasps on one object are not independent).
    resamples : int >= 1. seed : int >= 0.

    Returns
    -------
    ``{"mean", "ci": (low, high), "se"}``. Each resample draws ``len(groups)`` groups with
    replacement, as :func:`bootstrap_auc` does (the same draws for the same seed); its mean is
    ``sum(copies * values) / sum(copies)`` from the copy counts, which for 0/1 (or integer) values
    equals the mean of the concatenated resample bit for bit. ``scipy.stats.bootstrap`` over group
    ids gives the same interval within Monte Carlo error (tested).

    Taught in lesson 12 (the GQ-CNN's accuracy, bootstrapped over held-out objects).

    Examples
    --------
    >>> r = bootstrap_mean([1, 1, 0, 1, 0, 0], groups=[0, 0, 1, 1, 2, 2], resamples=500)
    >>> r["mean"], r["ci"][0] <= 0.5 <= r["ci"][1]
    (0.5, True)
    """
    v = as_float_array(values, "values").ravel()
    if v.size == 0:
        raise ValueError("values must hold at least one value, got an empty array")
    g = np.arange(len(v)) if groups is None else _ids(groups, "groups", v.shape)
    resamples = as_count(resamples, "resamples", minimum=1)
    check_work(resamples * v.size, "resamples * len(values)")
    seed = as_count(seed, "seed")
    ids, inv = np.unique(g, return_inverse=True)
    rng = np.random.default_rng(seed)
    chunk = max(1, 1_000_000 // max(len(v), 1))
    out = []
    for draws in _group_draws(rng, len(ids), resamples, chunk):
        c = _draw_counts(draws, len(ids))[:, inv]
        out.append((c * v).sum(axis=1) / c.sum(axis=1))
    boot = np.concatenate(out)
    return {"mean": float(v.mean()), "ci": (float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))),
            "se": float(np.std(boot))}


def median_interval(samples, resamples: int = 2000, seed: int = 0, level: float = 0.95) -> dict:
    """Median of per-seed ``samples`` (pulls needed) with a percentile-bootstrap interval over seeds.

    Parameters
    ----------
    samples : (n,) finite numbers, one per independent replication (seed: its own pulls and
        random choices). resamples : int >= 1. seed : int >= 0. level : in [0, 1].

    Returns
    -------
    ``{"median", "ci": (low, high)}``; ``scipy.stats.bootstrap((samples,), np.median,
    method="percentile")`` gives the same interval within Monte Carlo error (tested). Runs stopped
    at a budget: :func:`censored_total` says whether the median is a lower bound.

    Taught in lesson 12.

    Examples
    --------
    >>> median_interval([10, 20, 30, 40, 50])["median"]
    30.0
    """
    x = as_float_array(samples, "samples", allow_empty=False)
    if x.ndim != 1:
        raise ValueError(f"samples must be one-dimensional (one value per seed), got shape {x.shape}")
    resamples = as_count(resamples, "resamples", minimum=1)
    check_work(resamples * x.size, "resamples * len(samples)")
    level = as_probability(level, "level")
    idx = np.random.default_rng(as_count(seed, "seed")).integers(0, x.size, size=(resamples, x.size))
    boot = np.median(x[idx], axis=1)
    q = 100 * (1 - level) / 2
    return {"median": float(np.median(x)), "ci": (float(np.percentile(boot, q)), float(np.percentile(boot, 100 - q)))}


# ============================================================================ paired comparisons, censoring
RATIO_STATISTICS = ("median", "total", "geomean")
"""What :func:`paired_ratio` compares: ratio of medians, ratio of totals, or geometric mean of per-unit ratios."""


def _censored(x: np.ndarray, budget) -> np.ndarray:
    return np.zeros(x.shape, bool) if budget is None else x > budget


def _median_censored(x: np.ndarray, censored: np.ndarray) -> bool:
    """Is the median of ``x`` a lower bound (an order statistic it uses is censored)?"""
    order = np.argsort(x, kind="stable")
    n = len(x)
    middle = [n // 2] if n % 2 else [n // 2 - 1, n // 2]
    return bool(censored[order[middle]].any())


def _bound(numerator: bool, denominator: bool):
    return {(False, False): "exact", (True, False): "lower", (False, True): "upper", (True, True): "unknown"}[(numerator, denominator)]


def paired_ratio(baseline, new, resamples: int = 2000, seed: int = 0, level: float = 0.95, statistic: str = "median",
                 budget=None) -> dict:
    """How many times what ``new`` needs ``baseline`` needs, with a paired bootstrap over the shared units.

    Parameters
    ----------
    baseline, new : (n,) positive numbers (pulls needed, seconds), one per shared unit: seed ``s``
        (or grasp, or object) of both methods is one unit and is resampled for both at once.
    resamples : int >= 1. seed : int >= 0. level : in [0, 1].
    statistic : ``"median"`` (default): ``median(baseline) / median(new)``; ``"total"``: the ratio
        of the totals (dominated by the largest units: report which); ``"geomean"``: the geometric
        mean of the per-unit ratios ``baseline_i / new_i`` (every unit counts alike).
    budget : optional: runs recorded above it did not finish (the course records ``budget + 1``,
        :func:`gradelib.bandits.samples_to_within`), so their values are lower bounds.

    Returns
    -------
    ``{"ratio", "ci": (low, high), "statistic", "bound"}``. ``bound`` is None without ``budget``;
    with it, ``"exact"`` (no censored value enters the statistic), ``"lower"`` (only the
    baseline's: the true ratio is at least this), ``"upper"`` (only the new method's) or
    ``"unknown"`` (both). The interval is computed on the recorded values and is bounded the same
    way. ``scipy.stats.bootstrap(..., paired=True, method="percentile")`` gives the same interval
    within Monte Carlo error (tested); the resamples are the course's own so that the lessons'
    printed ratios stay put.

    Taught in lesson 12 (pruning, Thompson and correlated Thompson on the same seeds).

    Examples
    --------
    >>> paired_ratio([20, 40, 60], [10, 20, 30])["ratio"]
    2.0
    >>> r = paired_ratio([20, 40, 101], [10, 20, 30], statistic="total", budget=100)
    >>> round(r["ratio"], 3), r["bound"]  # the baseline's third run never finished: at least 2.68
    (2.683, 'lower')
    """
    b, v = _paired(baseline, new, positive=True)
    resamples = as_count(resamples, "resamples", minimum=1)
    check_work(resamples * b.size, "resamples * len(baseline)")
    level = as_probability(level, "level")
    statistic = as_choice(statistic, "statistic", RATIO_STATISTICS)
    budget = _budget(budget)
    idx = np.random.default_rng(as_count(seed, "seed")).integers(0, b.size, size=(resamples, b.size))
    if statistic == "median":
        ratio = np.median(b) / np.median(v)
        boot = np.median(b[idx], axis=1) / np.median(v[idx], axis=1)
    elif statistic == "total":
        ratio = np.sum(b) / np.sum(v)
        boot = np.sum(b[idx], axis=1) / np.sum(v[idx], axis=1)
    else:
        logr = np.log(b) - np.log(v)
        ratio = np.exp(np.mean(logr))
        boot = np.exp(np.mean(logr[idx], axis=1))
    q = 100 * (1 - level) / 2
    bound = None
    if budget is not None:
        cb, cv = _censored(b, budget), _censored(v, budget)
        if statistic == "median":
            bound = _bound(_median_censored(b, cb), _median_censored(v, cv))
        elif statistic == "total":
            bound = _bound(bool(cb.any()), bool(cv.any()))
        else:
            bound = _bound(bool((cb & ~cv).any()), bool((cv & ~cb).any())) if not (cb & cv).any() else "unknown"
    return {"ratio": float(ratio), "ci": (float(np.percentile(boot, q)), float(np.percentile(boot, 100 - q))),
            "statistic": statistic, "bound": bound}


SIGN_ALTERNATIVES = ("two-sided", "new_better", "baseline_better")
"""Alternatives of :func:`sign_test` and :func:`wilcoxon_test`."""


def _decided(b, v, lower_is_better: bool, budget):
    """Per unit: +1 new better, -1 baseline better, 0 tie, and the mask of undecided units (both censored)."""
    cb, cv = _censored(b, budget), _censored(v, budget)
    d = np.sign(b - v) if lower_is_better else np.sign(v - b)
    d = np.where(cb & ~cv, 1.0, d)  # the baseline never finished, the new method did: new is better
    d = np.where(cv & ~cb, -1.0, d)
    both = cb & cv
    return np.where(both, 0.0, d), both


def sign_test(baseline, new, lower_is_better: bool = True, budget=None, alternative: str = "two-sided") -> dict:
    """Sign test over shared units: on how many did ``new`` beat ``baseline``, and is it chance?

    Parameters
    ----------
    baseline, new : (n,) finite numbers, one per shared unit (seed, grasp, object, draw).
    lower_is_better : True for costs (pulls needed), False for scores (successes: on 0/1 outcomes
        of shared draws this is McNemar's exact test).
    budget : optional (costs only): values above it are censored runs, stopped unfinished. A
        censored run loses to a run that finished (its true value exceeds the budget, the other's
        does not); two censored runs are undecided and dropped, like ties. Only orders that are
        known are counted: Gehan's rule for censored pairs, applied to a sign test.
    alternative : ``"two-sided"``, ``"new_better"`` or ``"baseline_better"`` (one-sided).

    Returns
    -------
    ``{"n", "new_better", "baseline_better", "ties", "undecided", "p"}``: ``p`` is
    ``scipy.stats.binomtest(new_better, new_better + baseline_better, 0.5, alternative).pvalue``,
    nan when no unit is decided.

    Taught in lesson 12 (correlated vs independent Thompson sampling over 20 seeds) and 07 (two
    candidates' verdicts on shared draws).

    Examples
    --------
    >>> r = sign_test([30, 50, 101, 101, 40], [20, 60, 70, 101, 10], budget=100)
    >>> r["new_better"], r["baseline_better"], r["undecided"], round(r["p"], 3)
    (3, 1, 1, 0.625)
    """
    b, v = _paired(baseline, new)
    if not isinstance(lower_is_better, (bool, np.bool_)):
        raise ArgumentTypeError(f"lower_is_better must be True or False, got {type(lower_is_better).__name__}")
    budget = _budget(budget)
    if budget is not None and not lower_is_better:
        raise ValueError("budget applies to costs (lower_is_better=True): a run stopped at a budget has a lower bound, not a score")
    alternative = as_choice(alternative, "alternative", SIGN_ALTERNATIVES)
    d, both = _decided(b, v, bool(lower_is_better), budget)
    wins, losses = int(np.sum(d > 0)), int(np.sum(d < 0))
    out = {"n": int(b.size), "new_better": wins, "baseline_better": losses, "ties": int(np.sum((d == 0) & ~both)),
           "undecided": int(both.sum()), "p": float("nan")}
    if wins + losses:
        from scipy.stats import binomtest

        alt = {"two-sided": "two-sided", "new_better": "greater", "baseline_better": "less"}[alternative]
        out["p"] = float(binomtest(wins, wins + losses, 0.5, alternative=alt).pvalue)
    return out


def wilcoxon_test(baseline, new, lower_is_better: bool = True, budget=None, alternative: str = "two-sided") -> dict:
    """Wilcoxon signed-rank test of the paired differences over shared units (``scipy.stats.wilcoxon``).

    Parameters
    ----------
    baseline, new, lower_is_better, alternative : as in :func:`sign_test`.
    budget : optional: when any run is censored (above it), the differences' sizes are unknown and
        the test is not made (``p`` nan, ``censored`` says how many): use :func:`sign_test`.

    Returns
    -------
    ``{"n", "statistic", "p", "censored"}``: ``n`` units with a nonzero difference (zero
    differences are dropped, ``zero_method="wilcox"``); nan when none is left.

    Taught in lesson 12.

    Examples
    --------
    >>> r = wilcoxon_test([12, 15, 30, 22, 41, 18], [10, 11, 20, 15, 30, 12])
    >>> r["n"], r["statistic"], round(r["p"], 4)
    (6, 0.0, 0.0312)
    """
    b, v = _paired(baseline, new)
    if not isinstance(lower_is_better, (bool, np.bool_)):
        raise ArgumentTypeError(f"lower_is_better must be True or False, got {type(lower_is_better).__name__}")
    budget = _budget(budget)
    alternative = as_choice(alternative, "alternative", SIGN_ALTERNATIVES)
    censored = int((_censored(b, budget) | _censored(v, budget)).sum())
    d = (b - v) if lower_is_better else (v - b)  # positive: new is better
    n = int(np.count_nonzero(d))
    out = {"n": n, "statistic": float("nan"), "p": float("nan"), "censored": censored}
    if censored or n == 0:
        return out
    from scipy.stats import wilcoxon

    alt = {"two-sided": "two-sided", "new_better": "greater", "baseline_better": "less"}[alternative]
    r = wilcoxon(d, zero_method="wilcox", alternative=alt)
    out.update(statistic=float(r.statistic), p=float(r.pvalue))
    return out


def paired_comparison(baseline, new, budget=None, statistic: str = "median", resamples: int = 2000, seed: int = 0,
                      level: float = 0.95) -> dict:
    """Two methods' costs on the same units, compared paired: ratio with interval, sign test, Wilcoxon.

    Parameters
    ----------
    baseline, new : (n,) positive costs (pulls needed), one per shared unit. budget : optional,
        as in :func:`sign_test` (censored runs). statistic, resamples, seed, level : as in
        :func:`paired_ratio`.

    Returns
    -------
    ``{"ratio", "ci", "statistic", "bound", "sign", "wilcoxon"}``: :func:`paired_ratio`'s keys,
    ``sign`` = :func:`sign_test` and ``wilcoxon`` = :func:`wilcoxon_test` (two-sided, lower is
    better). This is the comparison the lessons report: not whether two marginal intervals overlap.

    Taught in lesson 12.

    Examples
    --------
    >>> c = paired_comparison([30, 50, 80, 101, 90, 70], [20, 40, 30, 60, 95, 35], budget=100)
    >>> c["ratio"], c["bound"], c["sign"]["new_better"], c["wilcoxon"]["censored"]
    (2.0, 'exact', 5, 1)
    """
    out = paired_ratio(baseline, new, resamples, seed, level, statistic, budget)
    out["sign"] = sign_test(baseline, new, True, budget)
    out["wilcoxon"] = wilcoxon_test(baseline, new, True, budget)
    return out


def censored_total(values, budget) -> dict:
    """Totals and medians of runs stopped at a budget, with which of them are lower bounds.

    Parameters
    ----------
    values : (n,) finite numbers, one per run; a value above ``budget`` is a run stopped
        unfinished (the course records ``budget + 1``): its true value is larger still.
    budget : a non-negative number.

    Returns
    -------
    ``{"n", "total", "censored", "total_is_lower_bound", "median", "median_is_lower_bound"}``:
    ``total`` sums the recorded values and is a lower bound when any run is censored; the median
    is a lower bound when an order statistic it uses is censored. Print a lower bound as one
    (">= 1,234"), and a ratio of such totals with :func:`paired_ratio`'s ``bound``.

    Taught in lesson 12 (24 pruning and 8 Thompson runs stopped at 10,000 pulls).

    Examples
    --------
    >>> r = censored_total([100, 250, 10001, 300], budget=10000)
    >>> r["total"], r["censored"], r["total_is_lower_bound"], r["median"], r["median_is_lower_bound"]
    (10651.0, 1, True, 275.0, False)
    """
    x = as_float_array(values, "values", allow_empty=False)
    if x.ndim != 1:
        raise ValueError(f"values must be one-dimensional (one value per run), got shape {x.shape}")
    budget = _budget(budget)
    if budget is None:
        raise ArgumentTypeError("budget must be a number (the pulls a run was allowed), got None")
    c = _censored(x, budget)
    return {"n": int(x.size), "total": float(np.sum(x)), "censored": int(c.sum()), "total_is_lower_bound": bool(c.any()),
            "median": float(np.median(x)), "median_is_lower_bound": _median_censored(x, c)}
