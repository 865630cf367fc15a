"""Exercise checks of lesson 11: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .framework import Case, CheckResult, _recorded, run_check

def _roc_auc_cases() -> list:
    from .. import metrics

    rng = np.random.default_rng(111)
    scores = rng.integers(0, 6, 40).astype(float)  # many ties, as with repeated trials of one grasp
    labels = rng.random(40) < 0.2 + 0.12 * scores
    return [
        Case("auc/perfect", "positives score higher", ([1.0, 2.0, 3.0, 4.0], [False, False, True, True]),
             "AUC = the fraction of (positive, negative) pairs in which the positive scores higher", kind="scalar", expected=1.0),
        Case("auc/inverted", "positives score lower", ([4.0, 3.0, 2.0, 1.0], [False, False, True, True]),
             "a metric that ranks failures first has AUC 0, not 1: do not take max(AUC, 1 - AUC), the direction is the point",
             kind="scalar", expected=0.0),
        Case("auc/ties", "a tie between a success and a failure", ([1.0, 1.0, 0.0], [True, False, False]),
             "a tie between a positive and a negative counts 1/2 (a constant metric has AUC 0.5)", kind="scalar", expected=0.75),
        Case("auc/hidden", "", (scores, labels), "many ties here: count each tied pair as 1/2",
             kind="scalar", hidden=True, reference=lambda: metrics.roc_auc(scores, labels)),
    ]


@_recorded
def check_roc_auc(fn) -> CheckResult:
    """Check ``fn(scores, labels)`` -> ROC AUC, higher score = predicted success (lesson 11)."""
    return run_check("check_roc_auc", fn, _roc_auc_cases())
