"""Exercise checks of lesson 11: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 11
def test_roc_auc_check_and_mistakes():
    from gradelib.metrics import roc_auc

    assert checks.check_roc_auc(roc_auc).score == 4

    def strict(scores, labels):  # ties counted as losses
        s, y = np.asarray(scores, float), np.asarray(labels, bool)
        return float(np.mean([a > b for a in s[y] for b in s[~y]]))

    def folded(scores, labels):  # the sklearn habit of flipping a "bad" metric
        a = roc_auc(scores, labels)
        return max(a, 1 - a)

    def accuracy(scores, labels):  # a threshold at the median instead of ranking
        s, y = np.asarray(scores, float), np.asarray(labels, bool)
        return float(np.mean((s > np.median(s)) == y))

    assert failed_with(checks.check_roc_auc(strict), "a tie between a success and a failure", "1/2")
    assert failed_with(checks.check_roc_auc(folded), "positives score lower", "max(AUC, 1 - AUC)")
    assert failed_with(checks.check_roc_auc(accuracy), "a tie between a success and a failure", "1/2")
