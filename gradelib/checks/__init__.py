"""Exercise checks: run a learner's function on reference cases and report with hints.

Used by the exercise cells of every lesson: ``checks.check_wrench(wrench)`` and so on. One module
per lesson (``lesson01`` ... ``lesson12``) holds that lesson's visible cases, hints, catalogued
mistakes and forbidden references; ``framework`` holds the machinery, ``quizzes`` the knowledge
checks, ``grasps`` the homework's fixed grasps. Each check runs visible cases (their expected values
may be shown on failure); hidden cases are not in this package: the instructor's grader registers
them (``instructor/hidden/``, injected into nbgrader's hidden-test regions) and judges them outside
the student's kernel (:mod:`gradelib.course.scoring`). A failed case prints a hint; when the answer
matches a catalogued classic mistake (:class:`~gradelib.checks.framework.Mistake`), the check names
it first. A function that still raises ``NotImplementedError`` is
reported as "not attempted" and the notebook keeps running.

The returned :class:`CheckResult` shows the table as its representation, so the last line of a
notebook cell displays it; ``result.score`` and ``result.total`` hold the marks.

While a check runs, the course functions its exercise asks the learner to write refuse to run
(:data:`FORBIDDEN`): an answer that calls ``gradelib.socp.grasp_map`` in the grasp-map exercise,
by any name, fails with "this exercise asks you to write it yourself". gradelib's source is
readable (lesson 00's honour code); calling it for an exercise scores zero.
"""


from __future__ import annotations

from .framework import FORBIDDEN, NOT_ATTEMPTED, Case, CheckResult, Mistake, clear_hidden, register_hidden, run_check
from .grasps import CUBE7, TRIANGLE, square_grasp
from .lesson01 import _cone_cases, _wrench_cases, check_cone_edges, check_wrench
from .lesson02 import _form_cases, check_form_closure
from .lesson03 import _force_cases, _min_friction_cases, _two_contact_cases, check_force_closure, check_min_friction_square, check_two_contact
from .lesson04 import (_canonical_cases, _grasp_map_cases, _optimization_cases, _precompute_cases, check_canonical_form, check_grasp_map,
                       check_grasp_optimization, check_precompute, ring_grasp, two_finger_hold)
from .lesson05 import _law_cases, _loss_cases, _model_cases, check_acceleration_law, check_loss, check_model
from .lesson06 import _ferrari_cases, check_ferrari_canny
from .lesson07 import _grasp_frame_cases, check_grasp_frame
from .lesson08 import _antipodal_cases, check_antipodal
from .lesson09 import _contact_metric_cases, _impedance_cases, check_contact_metrics, check_impedance_law
from .lesson10 import _ibvs_cases, _interaction_cases, check_ibvs_step, check_interaction_matrix
from .lesson11 import _roc_auc_cases, check_roc_auc
from .lesson12 import _beta_update_cases, _crop_angle_cases, _thompson_cases, check_beta_update, check_crop_angle, check_thompson_choice
from .quizzes import QUIZ_ANSWERS, QUIZZES, quiz

__all__ = [
    "Case",
    "CheckResult",
    "run_check",
    "check_wrench",
    "check_cone_edges",
    "check_form_closure",
    "check_force_closure",
    "check_two_contact",
    "check_min_friction_square",
    "check_grasp_map",
    "check_canonical_form",
    "check_grasp_optimization",
    "check_precompute",
    "check_acceleration_law",
    "check_loss",
    "check_model",
    "check_impedance_law",
    "check_contact_metrics",
    "check_interaction_matrix",
    "check_ibvs_step",
    "check_ferrari_canny",
    "check_grasp_frame",
    "check_antipodal",
    "check_roc_auc",
    "check_beta_update",
    "check_thompson_choice",
    "check_crop_angle",
    "quiz",
    "TRIANGLE",
    "square_grasp",
    "ring_grasp",
    "two_finger_hold",
    "CUBE7",
]

ALL_CASES = {
    "check_wrench": _wrench_cases,
    "check_cone_edges": _cone_cases,
    "check_form_closure": _form_cases,
    "check_force_closure": _force_cases,
    "check_two_contact": _two_contact_cases,
    "check_min_friction_square": _min_friction_cases,
    "check_grasp_map": _grasp_map_cases,
    "check_canonical_form": _canonical_cases,
    "check_grasp_optimization": _optimization_cases,
    "check_precompute": _precompute_cases,
    "check_acceleration_law": _law_cases,
    "check_loss": _loss_cases,
    "check_model": _model_cases,
    "check_impedance_law": _impedance_cases,
    "check_contact_metrics": _contact_metric_cases,
    "check_interaction_matrix": _interaction_cases,
    "check_ibvs_step": _ibvs_cases,
    "check_ferrari_canny": _ferrari_cases,
    "check_grasp_frame": _grasp_frame_cases,
    "check_antipodal": _antipodal_cases,
    "check_roc_auc": _roc_auc_cases,
    "check_beta_update": _beta_update_cases,
    "check_thompson_choice": _thompson_cases,
    "check_crop_angle": _crop_angle_cases,
}
