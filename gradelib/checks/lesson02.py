"""Exercise checks of lesson 02: cases (visible and hidden), hints and the check functions."""

from __future__ import annotations


import numpy as np

from .. import closure
from .grasps import CUBE7, TRIANGLE
from .framework import Case, CheckResult, _recorded, calling, forbids, run_check

forbids("check_form_closure", "gradelib.closure.is_in_form_closure", "gradelib.closure.is_in_force_closure",
        "gradelib.closure.is_in_force_closure_batch", "gradelib.closure.form_closure_program",
        "gradelib.closure.form_closure_program_batch")

LINPROG_HINT = ("scipy's linprog has default bounds (0, None), which make k = 0 feasible for every F: "
                "pass bounds=(1, None) so that k >= 1")
"""The hint for the commonest LP bug (lessons 02-03): ``linprog(c, A_eq=F, b_eq=0)`` without ``bounds``."""


def _form_cases() -> list:
    T = TRIANGLE
    cases = [
        Case("form/triangle-all", "triangle, five fingers", (T["normals"], T["points"]),
             "build F from the columns wrench(n_i, p_i) and solve min 1'k s.t. F k = 0, k >= 1",
             kind="bool", expected=True),
        Case("form/three", "three planar contacts", (T["normals"][:3], T["points"][:3]),
             "three wrenches can never positively span R^3: planar form closure needs at least 4 contacts (if your "
             "LP found k here, check its bounds: " + LINPROG_HINT + ")",
             kind="bool", expected=False),
        Case("form/rank", "collinear opposed fingers", (np.array([[1.0, 0], [-1, 0], [1, 0], [-1, 0]]), np.array([[0.0, 0], [1, 0], [2, 0], [3, 0]])),
             "missing rank test: these columns satisfy F k = 0 with k >= 1 but cannot resist a torque; check rank(F) == rows",
             kind="bool", expected=False),
        Case("form/cube7", "cube, seven contacts", (CUBE7["normals"], CUBE7["points"]),
             "spatial case: 6-D wrenches (n, p x n); the same LP and rank test",
             kind="bool", expected=True),
    ]
    for drop in range(5):
        keep = [i for i in range(5) if i != drop]
        cases.append(Case(f"form/triangle-drop{drop + 1}", "", (T["normals"][keep], T["points"][keep]),
                          "triangle with one finger removed: compare with the graphical method of the lesson; "
                          "if every subset is in closure, " + LINPROG_HINT,
                          kind="bool", hidden=True,
                          reference=lambda keep=keep: closure.is_in_form_closure(T["normals"][keep], T["points"][keep])))
    cases.append(Case("form/cube6", "", (CUBE7["normals"][:6], CUBE7["points"][:6]),
                      "six wrenches never positively span R^6: spatial form closure needs at least 7 (" + LINPROG_HINT + ")",
                      kind="bool", hidden=True, reference=lambda: False))
    return cases


@_recorded
def check_form_closure(fn) -> CheckResult:
    """Check ``fn(normals, points)`` -> bool, first-order form closure (lesson 02).

    ``fn`` gets the homework's argument types (lists of arrays), or stacked arrays if it fails
    on those (:func:`gradelib.checks.framework.calling`); any LP solver may decide.
    """
    return run_check("check_form_closure", calling(fn, ("vectors", "vectors")), _form_cases())
