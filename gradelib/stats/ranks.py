"""Rank agreement: Spearman's correlation between real and simulated outcomes, with a bootstrap interval and a
permutation p-value.

Part of :mod:`gradelib.stats` (its docstring maps every function to its ``scipy.stats`` method and lists the rules the
lessons follow).
"""

from __future__ import annotations


import numpy as np

from ..validation import as_count, as_float_array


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


