"""gradelib.stats as a whole: its examples, one home for the statistics (no aliases elsewhere), the lesson-11 guard."""

import doctest
import numpy as np
import pytest

from gradelib import bandits, metrics, sim, stats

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

