"""Hidden cases of lesson 01's checks (instructor only).

Each case earns its place against the catalogued mistakes of ``gradelib/checks/lesson01.py``
(``tests/test_checks.py`` checks that every hidden case fails at least one of them): random
non-unit forces (the normalised force, both torque-sign slips, the layout), a random tilted
force in 3-D (world axes as tangents, the unscaled tangent), a frictionless planar contact (no
edge at mu = 0, reversed edges).
"""

import numpy as np

from gradelib import closure
from gradelib.checks import Case


def wrench_hidden() -> list:
    rng = np.random.default_rng(101)
    f2, p2 = rng.normal(size=2).round(3), rng.normal(size=2).round(3)
    f3, p3 = rng.normal(size=3).round(3), rng.normal(size=3).round(3)
    return [
        Case("wrench/planar-random", "", (f2, p2), "planar case: (fx, fy, p_x f_y - p_y f_x)", hidden=True,
             reference=lambda: closure.wrench(f2, p2)),
        Case("wrench/spatial-random", "", (f3, p3), "spatial case: concatenate f and np.cross(p, f)", hidden=True,
             reference=lambda: closure.wrench(f3, p3)),
    ]


def cone_hidden() -> list:
    rng = np.random.default_rng(102)
    f2, mu2 = rng.normal(size=2).round(3), 0.7
    f3, mu3 = rng.normal(size=3).round(3), 0.4
    f0 = np.array([0.6, -0.8])
    return [
        Case("cone/planar-random", "", (f2, mu2), "planar edges f +- mu*|f|*t, t perpendicular to f",
             kind="rays", hidden=True, reference=lambda: closure.cone_edges(f2, mu2)),
        Case("cone/spatial-random", "", (f3, mu3), "4 edges f + mu*|f|*(cos a x + sin a y) with x, y perpendicular to f",
             kind="rays", hidden=True, reference=lambda: closure.cone_edges(f3, mu3)),
        Case("cone/planar-frictionless", "", (f0, 0.0), "with mu = 0 the planar cone is the ray of f too",
             kind="rays", hidden=True, reference=lambda: closure.cone_edges(f0, 0.0)),
    ]


HIDDEN = {"check_wrench": wrench_hidden, "check_cone_edges": cone_hidden}
