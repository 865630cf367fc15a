"""Exercise checks of lesson 11: visible cases, hints, catalogued mistakes and forbidden references
(hidden cases: ``instructor/hidden/lesson11.py``)."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, Mistake, _recorded, diagnoses, forbids, run_check

forbids("check_roc_auc", "gradelib.stats.roc_auc", "gradelib.stats.bootstrap_auc", "gradelib.stats.auc._auc",
        "gradelib.stats.auc._weighted_aucs", "gradelib.stats.auc._resampled_aucs", "gradelib.stats.grasp_separation",
        "gradelib.sim.metric_aucs", "gradelib.sim.per_object_aucs")


def _wins(pos, neg, tie: float = 0.5) -> float:
    """Pairs in which the success ``pos`` scores above the failure ``neg``, a tie counted ``tie``."""
    return float((pos[:, None] > neg[None, :]).sum() + tie * (pos[:, None] == neg[None, :]).sum())


def auc_pairs(scores, labels, tie: float = 0.5) -> float:
    """The Mann-Whitney AUC over (success, failure) pairs, a tie counted ``tie`` (numpy only)."""
    s, y = np.asarray(scores, dtype=float), np.asarray(labels).astype(bool)
    pos, neg = s[y], s[~y]
    return _wins(pos, neg, tie) / (len(pos) * len(neg))


def _ordinal_ranks(scores, labels, descending=False):
    """The rank-sum AUC with ranks from one sort (ties broken by the order of the samples, not averaged)."""
    s, y = np.asarray(scores, dtype=float), np.asarray(labels).astype(bool)
    order = np.argsort(-s if descending else s, kind="stable")
    ranks = np.empty(len(s))
    ranks[order] = np.arange(1, len(s) + 1)
    if descending:
        ranks = len(s) + 1 - ranks
    n1, n0 = y.sum(), (~y).sum()
    return float((ranks[y].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def _labels_as_indices(scores, labels):
    s = np.asarray(scores, dtype=float)
    y = np.asarray(labels)
    pos, neg = s[y], s[~y]  # with 0/1 integers these index the scores instead of selecting them
    return _wins(pos, neg) / (len(pos) * len(neg))


def _sorted_scores_alone(scores, labels):
    return auc_pairs(np.sort(np.asarray(scores, dtype=float)), labels)


def _all_pairs(scores, labels):  # divided by every ordered pair of samples, not by (successes x failures)
    s, y = np.asarray(scores, dtype=float), np.asarray(labels).astype(bool)
    return _wins(s[y], s[~y]) / len(s) ** 2


def _accuracy(scores, labels):  # a threshold at the median instead of a ranking
    s, y = np.asarray(scores, dtype=float), np.asarray(labels).astype(bool)
    return float(np.mean((s > np.median(s)) == y))


def _roc_auc_cases() -> list:
    def case(cid, label, scores, labels, hint):
        return Case(cid, label, (scores, labels), hint, kind="scalar", expected=auc_pairs(scores, labels))

    return [
        case("auc/perfect", "positives score higher", [1.0, 2.0, 3.0, 4.0], [False, False, True, True],
             "AUC = the fraction of (positive, negative) pairs in which the positive scores higher"),
        case("auc/inverted", "positives score lower", [4.0, 3.0, 2.0, 1.0], [False, False, True, True],
             "a metric that ranks failures first has AUC 0, not 1: do not take max(AUC, 1 - AUC), the direction is the point"),
        case("auc/ties", "a tie between a success and a failure", [1.0, 1.0, 0.0], [True, False, False],
             "a tie between a positive and a negative counts 1/2 (a constant metric has AUC 0.5)"),
        case("auc/ties-order", "the same tie, the failure listed first", [1.0, 1.0, 0.0], [False, True, False],
             "the order of the samples must not matter: a tie counts 1/2 whichever comes first (average the ranks of "
             "tied scores, or count pairs)"),
        case("auc/unsorted", "unsorted scores", [0.3, 0.9, 0.1, 0.5, 0.7], [True, True, False, False, True],
             "keep each score with its own label: sort them together (or compare every pair), never the scores alone"),
        case("auc/int-labels", "labels as 0/1 integers", [0.1, 0.4, 0.35, 0.8], np.array([0, 0, 1, 1]),
             "labels may be 0/1 integers: turn them into booleans (np.asarray(labels, dtype=bool)) before selecting "
             "scores with them (an integer array indexes instead of selecting)"),
    ]


MISTAKES = (
    Mistake("ties-zero", "you counted a tie between a success and a failure as 0 (a strict >): a tie counts 1/2, so a "
            "metric that cannot tell them apart gets 0.5", lambda s, y: auc_pairs(s, y, tie=0.0)),
    Mistake("ties-one", "you counted a tie between a success and a failure as 1 (>=): a tie counts 1/2, so a metric "
            "that cannot tell them apart gets 0.5", lambda s, y: auc_pairs(s, y, tie=1.0)),
    Mistake("ordinal-ranks", "your ranks break ties by the order of the samples: tied scores get the average of their "
            "ranks (scipy.stats.rankdata), or count the tied pairs 1/2", _ordinal_ranks),
    Mistake("ordinal-ranks-descending", "your ranks break ties by the order of the samples: tied scores get the "
            "average of their ranks (scipy.stats.rankdata), or count the tied pairs 1/2",
            lambda s, y: _ordinal_ranks(s, y, descending=True)),
    Mistake("labels-swapped", "you computed the AUC of the failures: the positives are the successes (labels true), "
            "and higher scores must mean success", lambda s, y: 1.0 - auc_pairs(s, y)),
    Mistake("folded", "you folded the AUC to max(AUC, 1 - AUC): a metric that ranks failures first must get an AUC "
            "below 0.5, the direction is the information", lambda s, y: max(auc_pairs(s, y), 1.0 - auc_pairs(s, y))),
    Mistake("sorted-alone", "you sorted the scores without their labels: sort the (score, label) pairs together, or "
            "compare every (success, failure) pair", _sorted_scores_alone),
    Mistake("labels-as-indices", "you selected scores with integer labels, which index the array instead of masking "
            "it: convert them first, np.asarray(labels, dtype=bool)", _labels_as_indices),
    Mistake("all-pairs", "you divided by the number of all pairs of samples: the AUC is an average over "
            "(success, failure) pairs, divide by n_success * n_failure", _all_pairs),
    Mistake("accuracy", "you computed an accuracy at a threshold: the AUC ranks, it is the fraction of (success, "
            "failure) pairs in which the success scores higher (ties 1/2)", _accuracy),
)


@_recorded
@diagnoses(*MISTAKES)
def check_roc_auc(fn) -> CheckResult:
    """Check ``fn(scores, labels)`` -> ROC AUC, higher score = predicted success (lesson 11)."""
    return run_check("check_roc_auc", fn, _roc_auc_cases())
