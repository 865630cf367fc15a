"""Exercise checks of lesson 06: full marks for the reference, the intended hint for realistic mistakes."""

import numpy as np
import pytest

from conftest import failed_with, rows  # noqa: F401
from gradelib import checks

# ---------------------------------------------------------------- lesson 06
from gradelib import metrics

pytestmark = pytest.mark.usefixtures("hidden_cases")  # the instructor's hidden cases too


def test_ferrari_canny_check_and_mistakes():
    ref = lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, rho)  # noqa: E731
    assert checks.check_ferrari_canny(ref).score == 4
    no_scale = lambda f, p, mu, rho: metrics.ferrari_canny(f, p, mu, "L1", 8, 1.0)  # noqa: E731
    assert failed_with(checks.check_ferrari_canny(no_scale), "torque scale 0.1 m", "divide every torque")

    def signed(f, p, mu, rho):  # returns the (negative) signed distance outside closure
        W = metrics.edge_wrenches(f, p, mu, 8, rho).reshape(-1, 3 if np.shape(f)[1] == 2 else 6)
        from scipy.spatial import ConvexHull

        try:
            return float((-ConvexHull(W).equations[:, -1]).min())
        except Exception:
            return -1.0

    assert failed_with(checks.check_ferrari_canny(signed), "not force closure", "not negative")
    centroid = lambda f, p, mu, rho: float(np.linalg.norm(metrics.edge_wrenches(f, p, mu, 8, rho).reshape(-1, np.shape(f)[1] + 1 if np.shape(f)[1] == 2 else 6).mean(axis=0)))  # noqa: E731
    assert failed_with(checks.check_ferrari_canny(centroid), "planar antipodal pair", "nearest facet")
