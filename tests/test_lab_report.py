"""gradelib.lab_report: the lab report's QP as written and corrected, its real lifts scored by every metric, and
clear errors for malformed lab data."""

import numpy as np
import pytest

from gradelib.metrics import gravity_resistance

def test_lab_report_qp_as_written_and_corrected():
    from gradelib.metrics import PAD_GAMMA
    from gradelib.lab_report import REPORT_A0, lab_report_qp

    n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[-0.03, 0, 0], [0.03, 0, 0]])
    W = 9.81 * 0.25
    written = lab_report_qp(n, p, 0.5, 0.25, [0, 0, 0])
    np.testing.assert_allclose(written["net_force"], [0, 0, -W], atol=1e-5)  # q = -G'w solves G f = +w: pushes down
    assert not written["holds"] and written["residual_hold"] == pytest.approx(2 * W, rel=1e-4)
    fixed = lab_report_qp(n, p, 0.5, 0.25, [0, 0, 0], q_sign=1)
    np.testing.assert_allclose(fixed["net_force"], [0, 0, W], atol=1e-5)
    assert fixed["holds"]
    off = [0, 0.02, 0]
    assert lab_report_qp(n, p, 0.5, 0.25, off, q_sign=1)["holds"]  # no gamma row: even gamma = 0 would "hold"
    assert not lab_report_qp(n, p, 0.5, 0.25, off, q_sign=1, gamma=0.0)["holds"]
    assert gravity_resistance(n, p, 0.5, 0.25, off, gamma=0.0, soft=True) == np.inf  # agrees with the row
    assert lab_report_qp(n, p, 0.5, 0.25, off, q_sign=1, gamma=PAD_GAMMA)["holds"]
    for com in ([0, 0, 0], off):  # per contact, each finger alone: nothing squeezes, nothing holds
        assert not lab_report_qp(n, p, 0.5, 0.25, com, q_sign=1, per_contact=True)["holds"]
    # rows 1-5 are the pyramid |f_1| + |f_2| <= mu f_3: vertices of the diamond pass, beyond them not
    A = REPORT_A0.copy()
    A[0, 2] = -0.5
    for f, ok in (([0.5, 0, 1, 0], True), ([0.25, -0.25, 1, 0], True), ([0.3, -0.3, 1, 0], False), ([0, 0, -1, 0], False)):
        t = [abs(f[0]), abs(f[1]), abs(f[3]), 0]
        assert bool(np.all(A @ np.array(f + t) <= 1e-12)) == ok


def test_lab_tables_match_two_finger_metrics_and_benchmark_parameters():
    from gradelib.shipped_data import LAB_OBJECTS, lab_grasps
    from gradelib.metrics import PAD_GAMMA, two_finger_metrics
    from gradelib.lab_report import gamma_sensitivity, lab_trial_rows, separation_table
    from gradelib.planning import lab_mesh

    grasps = {"nozzle": lab_grasps("nozzle")}
    meshes = {"nozzle": lab_mesh("nozzle")}
    rows = lab_trial_rows(grasps, meshes, samples=100)
    assert [r["successes"] for r in rows] == [5, 0, 5, 0, 3] and len(LAB_OBJECTS) == 2
    mesh = meshes["nozzle"]
    one = two_finger_metrics(grasps["nozzle"]["grasp_vertices"][1], grasps["nozzle"]["normals"][1], 0.5, PAD_GAMMA, 0.25,
                             mesh.center_mass, mesh=mesh, samples=100, seed=1, torsion="elliptic")
    assert all(rows[1][k] == pytest.approx(v) for k, v in one.items())  # the lab analysis is elliptic (lesson 06)
    box = lab_trial_rows(grasps, meshes, samples=100, torsion="decoupled")
    for r, b in zip(rows, box):  # only the torsion-bounded metrics move, and the one friction budget never helps
        assert r["gravity_resistance_N"] >= b["gravity_resistance_N"] - 1e-6 and r["ferrari_canny_L1"] <= b["ferrari_canny_L1"] + 1e-12
        assert all(r[k] == b[k] for k in ("force_closure", "robust_force_closure", "min_singular_value", "lever_arm_m"))
    assert max(r["gravity_resistance_N"] / b["gravity_resistance_N"] for r, b in zip(rows, box)) == pytest.approx(1.895, abs=0.002)  # nozzle 3
    sens = gamma_sensitivity(grasps, meshes, [PAD_GAMMA], resamples=50, permutations=50)
    np.testing.assert_allclose(sens[PAD_GAMMA]["ferrari_canny_L1"]["values"], [r["ferrari_canny_L1"] for r in rows], rtol=1e-9)
    np.testing.assert_allclose(sens[PAD_GAMMA]["gravity_resistance_N"]["values"], [r["gravity_resistance_N"] for r in rows], rtol=1e-6)
    sens_box = gamma_sensitivity(grasps, meshes, [PAD_GAMMA], resamples=50, permutations=50, torsion="decoupled")
    np.testing.assert_allclose(sens_box[PAD_GAMMA]["gravity_resistance_N"]["values"], [b["gravity_resistance_N"] for b in box], rtol=1e-6)
    table = separation_table(rows, resamples=50, permutations=50)
    assert table["force_closure"]["auc"] == 0.5  # every grasp passes: it separates nothing


def test_separation_table_refuses_empty_rows():
    """The statistics' own refusals are tested in tests/stats/ (they moved to gradelib.stats)."""
    from gradelib.lab_report import separation_table

    with pytest.raises(ValueError, match="rows must be the non-empty list"):
        separation_table([])


def test_lab_helpers_name_the_malformed_entry_of_grasps_or_meshes():
    """Issue 18: {'pawn': None} in grasps or meshes, or an empty grasps for gamma_sensitivity, names the argument."""
    from gradelib.shipped_data import lab_grasps
    from gradelib.lab_report import gamma_sensitivity, lab_trial_rows
    from gradelib.planning import lab_mesh

    grasps, meshes = {"pawn": lab_grasps("pawn")}, {"pawn": lab_mesh("pawn")}
    for fn in (lambda g, m: lab_trial_rows(g, m, samples=1),
               lambda g, m: gamma_sensitivity(g, m, [0.001], resamples=1, permutations=1)):
        with pytest.raises(TypeError, match=r"grasps\['pawn'\] must be the dict"):
            fn({"pawn": None}, meshes)
        with pytest.raises(TypeError, match=r"meshes\['pawn'\] must be a trimesh"):
            fn(grasps, {"pawn": None})
        with pytest.raises(ValueError, match=r"grasps\['pawn'\]\['normals'\] must have shape \(5, 2, 3\)"):
            fn({"pawn": {**grasps["pawn"], "normals": grasps["pawn"]["normals"][:3]}}, meshes)
    with pytest.raises(ValueError, match="grasps must hold at least one recorded grasp"):
        gamma_sensitivity({}, meshes, [0.001], resamples=1, permutations=1)
    assert lab_trial_rows({}, meshes) == []  # no objects: no rows (documented: one row per grasp)


def test_separation_table_names_its_names_argument():
    from gradelib.lab_report import separation_table

    rows = [{"trials": [g % 2, 1, int(g > 2)], "lever_arm_m": 0.01 * g, "force_closure": float(g % 2)} for g in range(6)]
    for bad, kind in ((None, TypeError), (3, TypeError), ("force_closure", TypeError), (("no_such_metric",), ValueError), ((), ValueError)):
        with pytest.raises(kind, match="names"):
            separation_table(rows, bad, resamples=5, permutations=5)
    with pytest.raises(ValueError, match="rows' 'lever_arm_m' must be one number per row"):
        separation_table([{**r, "lever_arm_m": None} for r in rows], ["lever_arm_m"], resamples=5, permutations=5)
    one = separation_table(rows, ("force_closure",), resamples=5, permutations=5)
    assert set(one) == {"force_closure"} and one["force_closure"]["auc"] == separation_table(
        rows, ["force_closure", "lever_arm_m"], resamples=5, permutations=5)["force_closure"]["auc"]

