"""Intervals of proportions (Wilson), means and medians (bootstraps over groups).

Part of :mod:`gradelib.stats` (its docstring maps every function to its ``scipy.stats`` method and lists the rules the
lessons follow).
"""

from __future__ import annotations

import math

import numpy as np

from ..validation import as_count, as_float_array, as_probability, check_work
from ._common import _ids, _level
from .auc import _draw_counts, _group_draws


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


