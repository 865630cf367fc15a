"""Paired comparisons of two methods on shared units: ratios with intervals, sign and Wilcoxon tests, and censored
runs (totals and medians that are lower bounds).

Part of :mod:`gradelib.stats` (its docstring maps every function to its ``scipy.stats`` method and lists the rules the
lessons follow).
"""

from __future__ import annotations


import numpy as np

from ..validation import ArgumentTypeError, as_choice, as_count, as_float_array, as_probability, check_work
from ._common import _budget, _paired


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
