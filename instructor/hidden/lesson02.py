"""Hidden cases of lesson 02's check (instructor only).

Against the catalogued mistakes of ``gradelib/checks/lesson02.py`` (``tests/test_checks.py``
checks that every hidden case fails at least one): the triangle's five four-finger subsets (the
homework's part (iii): the missing rank test and the normals without torques fail some), six
cube fingers (k >= 0), a spatial grasp of rank 6 that balances only with zero weights (the
non-strict LP), and opposed fingers on one spatial line (the missing rank test).
"""

import numpy as np

from gradelib import closure
from gradelib.checks import CUBE7, TRIANGLE, Case

SLIDES_3D = {
    "normals": np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 1, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1]]),
    "points": np.array([[-1.0, 0, 0], [1, 0, 0], [0.5, -1, 0.5], [-0.5, -1, 0], [0.3, -1, -0.6], [0.5, 0.4, -1], [-0.6, 0.2, -1],
                        [0.1, -0.7, -1]]),
}
"""Eight fingers on the cube, rank 6: an opposed pair along x balances, but nothing pushes in -y or -z."""

COAXIAL = {
    "normals": np.array([[1.0, 0, 0], [-1, 0, 0], [1, 0, 0], [-1, 0, 0], [1, 0, 0], [-1, 0, 0], [1, 0, 0]]),
    "points": np.array([[-1.0, 0, 0], [1, 0, 0], [-2, 0, 0], [2, 0, 0], [-3, 0, 0], [3, 0, 0], [-4, 0, 0]]),
}
"""Seven fingers on the x axis: F k = 0 with k >= 1, but rank 1."""


def form_hidden() -> list:
    T = TRIANGLE
    cases = []
    for drop in range(5):
        keep = [i for i in range(5) if i != drop]
        cases.append(Case(f"form/triangle-drop{drop + 1}", "", (T["normals"][keep], T["points"][keep]),
                          "triangle with one finger removed: compare with the graphical method of the lesson",
                          kind="bool", hidden=True,
                          reference=lambda keep=keep: closure.is_in_form_closure(T["normals"][keep], T["points"][keep])))
    cases += [
        Case("form/cube6", "", (CUBE7["normals"][:6], CUBE7["points"][:6]),
             "six wrenches never positively span R^6: spatial form closure needs at least 7",
             kind="bool", hidden=True, reference=lambda: closure.is_in_form_closure(CUBE7["normals"][:6], CUBE7["points"][:6])),
        Case("form/slides-3d", "", (SLIDES_3D["normals"], SLIDES_3D["points"]),
             "spatial strictness: rank 6, but the balance needs zero weights (k >= 1, not k >= 0 with sum k = 1)",
             kind="bool", hidden=True, reference=lambda: closure.is_in_form_closure(SLIDES_3D["normals"], SLIDES_3D["points"])),
        Case("form/coaxial-3d", "", (COAXIAL["normals"], COAXIAL["points"]),
             "spatial rank test: fingers on one line balance but resist no torque and no sideways force",
             kind="bool", hidden=True, reference=lambda: closure.is_in_form_closure(COAXIAL["normals"], COAXIAL["points"])),
    ]
    return cases


HIDDEN = {"check_form_closure": form_hidden}
