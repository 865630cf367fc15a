"""Hidden cases of lesson 01's checks (instructor only)."""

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
    return [
        Case("cone/planar-random", "", (f2, mu2), "planar edges f +- mu*|f|*t, t perpendicular to f",
             kind="rays", hidden=True, reference=lambda: closure.cone_edges(f2, mu2)),
    ]


HIDDEN = {"check_wrench": wrench_hidden, "check_cone_edges": cone_hidden}
