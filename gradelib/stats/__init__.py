"""The course's statistics, in one place, on ``scipy.stats``.

Every interval, test and rank statistic a lesson prints comes from here (``metrics``, ``lab_report``, ``sim``,
``bandits``, ``gqcnn`` and ``slip`` call these functions). The package: ``intervals`` (Wilson, bootstrap
means and medians), ``auc`` (ROC AUCs, their bootstraps and permutation tests, grasp separation), ``ranks``
(rank agreement) and ``paired`` (paired comparisons, censoring); every name below is ``gradelib.stats.<name>``. Each function names the ``scipy.stats`` method it is, or the one it is tested against where
the course keeps a faster path that gives the same numbers (``tests/stats/``):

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

from . import _common  # noqa: F401
from . import auc  # noqa: F401
from . import ranks  # noqa: F401
from . import intervals  # noqa: F401
from . import paired  # noqa: F401
from .auc import MAX_EXACT_PERMUTATIONS, bootstrap_auc, grasp_separation, paired_auc_difference, permutation_auc, roc_auc, stratified_auc  # noqa: F401
from .ranks import rank_agreement  # noqa: F401
from .intervals import bootstrap_mean, median_interval, wilson_interval  # noqa: F401
from .paired import RATIO_STATISTICS, SIGN_ALTERNATIVES, censored_total, paired_comparison, paired_ratio, sign_test, wilcoxon_test  # noqa: F401

__all__ = ["wilson_interval", "roc_auc", "stratified_auc", "bootstrap_auc", "paired_auc_difference", "permutation_auc", "grasp_separation", "rank_agreement", "bootstrap_mean", "median_interval", "paired_ratio", "sign_test", "wilcoxon_test", "paired_comparison", "censored_total"]
