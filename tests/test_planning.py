"""gradelib.planning: the parallel-jaw grasp frame."""

import numpy as np
import pytest

from conftest import SHARED_DATA
from gradelib.planning import grasp_frame, rotation_angle


def test_grasp_frame_properties():
    rng = np.random.default_rng(0)
    for _ in range(50):
        c1, c2, com = rng.normal(size=(3, 3))
        X = grasp_frame(c1, c2, com)
        R = X[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(X[:3, 3], (c1 + c2) / 2)
        np.testing.assert_allclose(R[:, 1], (c2 - c1) / np.linalg.norm(c2 - c1), atol=1e-12)
        assert R[:, 2] @ (com - X[:3, 3]) > 0  # approach toward the centre of mass


def test_grasp_frame_degenerate_cases():
    X = grasp_frame([-1, 0, 0], [1, 0, 0], [0, 0, 0])  # centre of mass on the jaw axis: approach from above
    np.testing.assert_allclose(X[:3, 2], [0, 0, -1])
    X = grasp_frame([0, 0, -1], [0, 0, 1], [0, 0, 0])  # vertical jaw axis: a horizontal approach
    assert abs(X[2, 2]) < 1e-12
    with pytest.raises(ValueError, match="distinct"):
        grasp_frame([0, 0, 0], [0, 0, 0], [1, 0, 0])


def test_rotation_angle():
    Rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    assert rotation_angle(np.eye(3), Rz) == pytest.approx(np.pi / 2)


@pytest.mark.skipif(not (SHARED_DATA / "pawn.npz").is_file(), reason="reference data ../shared/data not present")
def test_lab_poses_share_origin_and_jaw_axis_with_grasp_frame():
    for name in ("pawn", "nozzle"):
        z = np.load(SHARED_DATA / f"{name}.npz")
        for g in range(5):
            c1, c2 = z["grasp_vertices"][g]
            ours, lab = grasp_frame(c1, c2, [0, 0, 0]), z["tip_poses"][g]
            assert np.linalg.norm(ours[:3, 3] - lab[:3, 3]) < 1e-3
            assert abs(ours[:3, 1] @ lab[:3, 1]) > 0.999
