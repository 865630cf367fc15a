"""Hidden cases of lesson 07's check (instructor only)."""

import numpy as np

from gradelib import planning
from gradelib.checks import Case
from gradelib.checks.lesson07 import frame_part


def grasp_frame_hidden() -> list:
    rng = np.random.default_rng(1071)
    general = tuple(rng.normal(size=(3, 3)).round(3))
    c1 = rng.normal(size=3).round(3) * 0.05
    c2 = c1 + np.r_[rng.normal(size=2), 0.3].round(3) * 0.03  # a tilted contact line
    on_line = (c1, c2, c1 + 0.3 * (c2 - c1))  # centre of mass on the line, off the midpoint
    return [
        Case("frame/hidden-general", "", ("full", *general), "x = y cross z, y from c1 to c2, z toward the centre of mass "
             "orthogonal to y", hidden=True, reference=lambda: frame_part(planning.grasp_frame(*general), "full")),
        Case("frame/hidden-on-line", "", ("full", *on_line), "centre of mass on a tilted contact line: (0, 0, -1) with its "
             "y component removed", hidden=True, reference=lambda: frame_part(planning.grasp_frame(*on_line), "full")),
    ]


HIDDEN = {"check_grasp_frame": grasp_frame_hidden}
