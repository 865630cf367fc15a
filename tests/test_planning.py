"""gradelib.planning: the parallel-jaw grasp frame."""

import numpy as np
import pytest

from gradelib import shipped_data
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


def test_lab_poses_share_origin_and_jaw_axis_with_grasp_frame():
    for name in shipped_data.LAB_OBJECTS:
        z = shipped_data.lab_grasps(name)
        for g in range(5):
            c1, c2 = z["grasp_vertices"][g]
            ours, lab = grasp_frame(c1, c2, [0, 0, 0]), z["tip_poses"][g]
            assert np.linalg.norm(ours[:3, 3] - lab[:3, 3]) < 1e-3
            assert abs(ours[:3, 1] @ lab[:3, 1]) > 0.999


from gradelib.planning import course_objects, load_mesh, rank_grasps, sample_mesh_grasps  # noqa: E402


def test_course_objects_are_watertight_with_mass():
    for name, mesh in course_objects().items():
        assert mesh.is_watertight and mesh.mass > 0, name


def test_box_candidates_are_the_known_antipodal_pairs():
    box = course_objects()["box"]  # 0.05 x 0.03 x 0.08 m
    contacts, normals = sample_mesh_grasps(box, 300, width=(0.0, 0.075), seed=1)
    assert len(contacts) > 150
    widths = np.linalg.norm(contacts[:, 1] - contacts[:, 0], axis=1)
    assert np.all(np.isclose(widths, 0.05, atol=1e-6) | np.isclose(widths, 0.03, atol=1e-6))  # 0.08 is too wide
    np.testing.assert_allclose(normals[:, 1], -normals[:, 0], atol=1e-9)  # opposite faces
    u = (contacts[:, 1] - contacts[:, 0]) / widths[:, None]
    np.testing.assert_allclose(u, -normals[:, 0], atol=1e-9)  # the line runs along the normal


def test_cylinder_side_candidates_pass_through_the_axis():
    cyl = course_objects()["cylinder"]  # radius 0.02, height 0.1
    contacts, normals = sample_mesh_grasps(cyl, 300, width=(0.0, 0.075), seed=2)
    widths = np.linalg.norm(contacts[:, 1] - contacts[:, 0], axis=1)
    assert np.all(widths < 0.0401) and len(contacts) > 100  # caps (0.1 m apart) excluded
    mid = contacts.mean(axis=1)
    assert np.abs(np.linalg.norm(mid[:, :2], axis=1)).max() < 2e-3  # midpoints near the axis (64-gon)


def test_table_clearance_and_ranking():
    box = course_objects()["box"]
    contacts, normals = sample_mesh_grasps(box, 300, width=(0.0, 0.075), table_z=-0.04, clearance=0.01, seed=3)
    assert np.all(contacts[..., 2] >= -0.03 - 1e-9)
    order = rank_grasps(contacts, normals, lambda c, n: -abs(c[:, 2].mean()))  # prefer grasps at mid-height
    assert abs(contacts[order[0], :, 2].mean()) <= abs(contacts[order[-1], :, 2].mean())


def test_bad_input_and_user_meshes(tmp_path):
    box = course_objects()["box"]
    with pytest.raises(ValueError, match="width must be"):
        sample_mesh_grasps(box, 10, width=(0.1, 0.05))
    with pytest.raises(ValueError, match="count must be"):
        sample_mesh_grasps(box, 0)
    path = tmp_path / "box.stl"
    box.export(path)
    assert len(load_mesh(path).faces) == len(box.faces)
    (tmp_path / "bad.stl").write_text("not a mesh")
    with pytest.raises(ValueError, match="bad.stl"):
        load_mesh(tmp_path / "bad.stl")


from gradelib.planning import accessible, antipodal_pairs, estimate_normals  # noqa: E402


def _cloud(mesh, n=2000, noise=0.0005, seed=0):
    import trimesh

    pts, faces = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return pts + noise * np.random.default_rng(seed).normal(size=pts.shape), mesh.face_normals[faces]


def test_pca_normals_on_a_sphere_point_outward():
    import trimesh

    pts, _ = _cloud(trimesh.creation.icosphere(4, radius=0.03))
    n = estimate_normals(pts, k=16)
    radial = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    err = np.degrees(np.arccos(np.clip(np.sum(n * radial, axis=1), -1, 1)))
    assert np.median(err) < 6 and np.all(np.sum(n * radial, axis=1) > 0)
    with pytest.raises(ValueError, match="k must be"):
        estimate_normals(pts, k=2)


def test_antipodal_pairs_on_a_box_are_opposite_faces():
    box = course_objects()["box"]
    pts, true_normals = _cloud(box, 3000, noise=0.0)
    pairs = antipodal_pairs(pts, true_normals, 0.2, width=(0.0, 0.075), count=400)
    assert len(pairs) > 100
    n1, n2 = true_normals[pairs[:, 0]], true_normals[pairs[:, 1]]
    np.testing.assert_allclose(np.sum(n1 * n2, axis=1), -1.0, atol=1e-9)  # opposite faces only
    u = pts[pairs[:, 1]] - pts[pairs[:, 0]]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    assert np.all(np.abs(np.sum(u * n1, axis=1)) > 1 / np.sqrt(1 + 0.2**2))  # strictly inside the cones


def test_accessibility_blocks_an_approach_through_the_table():
    box = course_objects()["box"]
    pts, _ = _cloud(box, 1000, noise=0.0)
    table = np.stack(np.meshgrid(np.linspace(-0.1, 0.1, 41), np.linspace(-0.1, 0.1, 41)), -1).reshape(-1, 2)
    table = np.c_[table, np.full(len(table), -0.045)]  # a table just under the box (bottom at -0.04)
    cloud = np.vstack([pts, table])
    contacts = np.array([[-0.025, 0.0, -0.035], [0.025, 0.0, -0.035]])  # low on the side faces
    assert accessible(contacts, [0, 0, -1.0], cloud)  # from above: the fingers pass beside the box
    assert not accessible(contacts, [0, 0, 1.0], cloud)  # from below: through the table
    assert not accessible(contacts, [0, 0, -1.0], cloud, workspace=([-1, -1, 0.0], [1, 1, 1]))


# ---------------------------------------------------------------- lesson 07: sizes, noise, large faces
from gradelib.metrics import PAD_GAMMA, robust_force_closure  # noqa: E402
from gradelib.stats import wilson_interval  # noqa: E402
from gradelib.planning import accessible_at_pose, lab_mesh, parallel_face_closure, transform_points  # noqa: E402


def test_object_sizes_against_the_reports_position_noise():
    extent = {name: float(np.ptp(lab_mesh(name).bounds, axis=0).max()) for name in ("pawn", "nozzle")}
    assert extent["pawn"] == pytest.approx(0.150, abs=5e-4) and extent["nozzle"] == pytest.approx(0.171, abs=5e-4)
    assert float(np.ptp(course_objects()["pawn"].bounds, axis=0).max()) == pytest.approx(0.078, abs=1e-9)
    # mean length of a 3-D N(0, sigma^2 I) step, sigma sqrt(8/pi), against a sample mean: at the report's s = 1
    # (sigma = 0.1 m) a contact moves on average more than the pawn's largest extent
    steps = np.linalg.norm(0.1 * np.random.default_rng(0).normal(size=(200000, 3)), axis=1)
    assert steps.mean() == pytest.approx(0.1 * np.sqrt(8 / np.pi), rel=5e-3)
    assert 0.1 * np.sqrt(8 / np.pi) > extent["pawn"]


def test_report_noise_makes_the_lab_grasps_indistinguishable():
    lab, mesh = shipped_data.lab_grasps("nozzle"), lab_mesh("nozzle")

    def intervals(sigma):
        return [robust_force_closure(c, n, float(lab["mu"]), sigma_position=sigma, sigma_mu=0.2, samples=100, gamma=PAD_GAMMA,
                                     mesh=mesh, seed=g)["ci"] for g, (c, n) in enumerate(zip(lab["grasp_vertices"], lab["inward_normals"]))]

    fine, coarse = intervals(0.002), intervals(0.1)
    assert min(h for _, h in fine) < max(lo for lo, _ in fine)  # at 2 mm two grasps' intervals are disjoint
    assert min(h for _, h in coarse) >= max(lo for lo, _ in coarse)  # at 10 cm all intervals share a point
    assert max(h for _, h in coarse) < 0.15


def test_parallel_face_closure_closed_form_and_monte_carlo():
    assert parallel_face_closure(0.03, 0.5, 0.005) == pytest.approx(1 - np.exp(-2.25), abs=1e-12)
    # second method: sample the Rayleigh offset and the two friction multipliers directly
    rng = np.random.default_rng(1)
    n = 400000
    offset = np.linalg.norm(0.005 * (rng.normal(size=(n, 2)) - rng.normal(size=(n, 2))), axis=1)
    mus = 0.5 * np.exp(0.2 * rng.normal(size=(n, 2)))
    assert parallel_face_closure(0.03, 0.5, 0.005, 0.2) == pytest.approx(np.mean(offset / 0.03 < mus.min(axis=1)), abs=4e-3)
    with pytest.raises(ValueError, match="width"):
        parallel_face_closure(0.0, 0.5, 0.005)
    with pytest.raises(ValueError, match="sigma_mu"):
        parallel_face_closure(0.03, 0.5, 0.005, -0.1)


def test_large_faces_tolerate_positioning_error_better():
    import trimesh

    def p(side, seed=0):
        box = trimesh.creation.box((side, 0.03, side))
        return robust_force_closure([[0, -0.015, 0], [0, 0.015, 0]], [[0, 1.0, 0], [0, -1.0, 0]], 0.5, sigma_position=0.005,
                                    sigma_mu=0.2, samples=2000, gamma=PAD_GAMMA, mesh=box, seed=seed)

    small, medium, large = p(0.01), p(0.02), p(0.3)
    assert small["ci"][1] < medium["ci"][0] and medium["ci"][1] < large["ci"][0]  # easier on larger faces, not harder
    assert large["ci"][0] <= parallel_face_closure(0.03, 0.5, 0.005, 0.2) <= large["ci"][1]


# ---------------------------------------------------------------- lesson 08: the textbook's test, accessibility at a pose
def test_textbook_antipodal_test_recall_is_a_quarter_with_unoriented_normals():
    import trimesh

    sphere = trimesh.creation.icosphere(4, radius=0.03)
    pts, _ = _cloud(sphere, 3000, noise=0.0)
    outward = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    rng = np.random.default_rng(5)
    accepted = []
    for _ in range(20):
        perm = rng.permutation(len(pts))
        a, b = perm[:1500], perm[1500:]
        u = pts[b] - pts[a]
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        limit = 1 / np.sqrt(1 + 0.8**2)
        truly = (np.sum(-outward[a] * u, axis=1) > limit) & (np.sum(-outward[b] * -u, axis=1) > limit)
        s = rng.choice([-1.0, 1.0], size=len(pts))[:, None]
        n = s * outward
        textbook = (np.sum(n[a] * u, axis=1) > 0.5) & (np.sum(n[b] * -u, axis=1) > 0.5)  # the chapter's test, raw normals
        accepted.append(textbook[truly])
    accepted = np.concatenate(accepted)
    lo, hi = wilson_interval(int(accepted.sum()), len(accepted))
    assert len(accepted) > 300 and lo <= 0.25 <= hi and hi < 0.5  # one in four (both signs inward), not one in two


def test_grasp_frame_is_finite_for_exactly_antipodal_pairs():
    for axis in np.eye(3):
        X = grasp_frame(-0.02 * axis, 0.02 * axis, [0, 0, 0])
        assert np.all(np.isfinite(X))
        np.testing.assert_allclose(X[:3, :3].T @ X[:3, :3], np.eye(3), atol=1e-12)
        assert abs(X[:3, 2] @ axis) < 1e-12  # the approach is never the grasp axis


def _lying_on_x():
    X = np.eye(4)
    X[:3, :3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]  # 90 degrees about x
    return X


def test_transform_points_and_bad_poses():
    X = _lying_on_x()
    X[:3, 3] = [0.1, 0.2, 0.3]
    np.testing.assert_allclose(transform_points(X, [0.0, 1.0, 0.0]), [0.1, 0.2, 1.3])
    np.testing.assert_allclose(transform_points(X, [[0, 0, 1.0], [1.0, 0, 0]]), [[0.1, -0.8, 0.3], [1.1, 0.2, 0.3]])
    with pytest.raises(ValueError, match="rigid"):
        transform_points(2 * np.eye(4), [0, 0, 0])


def test_accessible_at_pose_matches_accessible_and_sees_the_target_table():
    box = course_objects()["box"]  # 0.05 x 0.03 x 0.08 m, centred at the origin
    pts, _ = _cloud(box, 1500, noise=0.0)
    table = np.stack(np.meshgrid(np.linspace(-0.15, 0.15, 61), np.linspace(-0.15, 0.15, 61)), -1).reshape(-1, 2)
    table = np.c_[table, np.full(len(table), -0.041)]
    along_y = np.array([[0.0, -0.015, 0.0], [0.0, 0.015, 0.0]])  # across the 3 cm faces, jaw axis y
    along_x = np.array([[-0.025, 0.0, 0.0], [0.025, 0.0, 0.0]])  # across the 5 cm faces, jaw axis x
    for contacts in (along_y, along_x):  # identity pose: the same verdict as accessible on the object plus obstacles
        assert accessible_at_pose(contacts, [0, 0, -1.0], pts, np.eye(4), obstacles=table) == accessible(contacts, [0, 0, -1.0],
                                                                                                         np.vstack([pts, table]))
    # a rigid motion of object and obstacles together changes nothing (second method: move the table too)
    R = np.linalg.qr(np.random.default_rng(4).normal(size=(3, 3)))[0]
    R *= np.sign(np.linalg.det(R))
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, [0.2, -0.1, 0.05]
    for contacts in (along_y, along_x):
        assert accessible_at_pose(contacts, [0, 0, -1.0], pts, M, obstacles=transform_points(M, table)) == \
            accessible_at_pose(contacts, [0, 0, -1.0], pts, np.eye(4), obstacles=table)
    # laid on its side (90 degrees about x, resting on the table): the y jaw axis turns vertical, one finger under the box
    X = _lying_on_x()
    X[2, 3] = -0.041 + 0.002 - transform_points(X, pts)[:, 2].min()
    assert accessible_at_pose(along_y, [0, 0, -1.0], pts, np.eye(4), obstacles=table)
    assert not accessible_at_pose(along_y, [0, 0, -1.0], pts, X, obstacles=table)
    assert accessible_at_pose(along_x, [0, 0, -1.0], pts, X, obstacles=table)  # the x jaw axis stays horizontal


# ----------------------------------------------------------------------------- the lab's meshes (lesson 07)
def _box_lab(grasps):
    """A lab-like dict of contact pairs on the course box (0.05 x 0.03 x 0.08 m, centred): outward normals from the faces."""
    import trimesh

    box = trimesh.creation.box((0.05, 0.03, 0.08))
    pairs = np.asarray(grasps, float)
    _, _, faces = box.nearest.on_surface(pairs.reshape(-1, 3))
    normals = box.face_normals[faces].reshape(pairs.shape)
    return box, {"grasp_vertices": pairs, "normals": normals, "mu": 0.5, "mass": 0.1, "min_opening": 0.0, "max_opening": 0.075}


def test_percentile_among_closed_forms_and_input():
    from gradelib.planning import percentile_among

    c = np.array([3.0, 1.0, 4.0, 1.5, 9.0])
    np.testing.assert_allclose(percentile_among(c, c), 100 * (np.argsort(np.argsort(c)) + 0.5) / 5)  # each its own mid-rank
    np.testing.assert_allclose(percentile_among([7.0], [7.0]), [50.0])  # a candidate against itself alone
    np.testing.assert_allclose(percentile_among([np.inf, 0.5, 10.0], c, lower_is_better=True), [0.0, 100.0, 0.0])
    np.testing.assert_allclose(percentile_among([1.0], [1.0, 1.0, 0.0, 2.0]), [50.0])  # ties count half
    np.testing.assert_allclose(percentile_among([1.0], [1.0 + 1e-12, 0.0]), [75.0])  # solver noise ties
    np.testing.assert_allclose(percentile_among([1.0], [1.0 + 1e-12, 0.0], rtol=0.0), [50.0])
    with pytest.raises(ValueError, match="candidates"):
        percentile_among([1.0], [])
    with pytest.raises(ValueError, match="values must not contain NaN"):
        percentile_among([np.nan], [1.0])


def test_jaw_grasps_are_the_ends_of_the_line_whatever_the_winding():
    import trimesh

    from gradelib.planning import sample_jaw_grasps, sample_mesh_grasps

    box = trimesh.creation.box((0.05, 0.03, 0.08))
    c, n = sample_jaw_grasps(box, 200, width=(0.0, 0.075), seed=3)
    assert len(c) > 100
    widths = np.linalg.norm(c[:, 1] - c[:, 0], axis=1)
    assert np.all(np.isclose(widths, 0.05, atol=1e-9) | np.isclose(widths, 0.03, atol=1e-9))  # 0.08 exceeds the opening
    np.testing.assert_allclose(n[:, 0], -n[:, 1], atol=1e-12)
    assert np.all(np.einsum("ki,ki->k", n[:, 0], c[:, 0] - c[:, 1]) > 0)  # outward: away from the other contact
    flipped = box.copy()
    flipped.invert()  # inward-wound faces, as the lab's pawn scan
    c2, n2 = sample_jaw_grasps(flipped, 200, width=(0.0, 0.075), seed=3)
    assert len(c2) == len(c)  # the same points are kept (each face is one triangle pair either way) ...
    _, _, faces = box.nearest.on_surface(c2.reshape(-1, 3))
    np.testing.assert_allclose(n2.reshape(-1, 3), box.face_normals[faces], atol=1e-12)  # ... with the true outward normals
    tube = trimesh.creation.annulus(r_min=0.01, r_max=0.02, height=0.1)  # hollow: first exits are the 1 cm wall
    first, _ = sample_mesh_grasps(tube, 300, width=(0.03, 0.075), seed=0)
    jaws, _ = sample_jaw_grasps(tube, 300, width=(0.03, 0.075), seed=0)
    assert len(first) == 0 and len(jaws) > 30
    np.testing.assert_allclose(np.linalg.norm(jaws[..., :2], axis=-1), 0.02, atol=1e-3)  # both on the outer wall


def test_lab_grasp_ranks_known_ordering_on_a_box():
    from gradelib.metrics import METRICS
    from gradelib.planning import lab_grasp_ranks

    centred = [[0, -0.015, 0], [0, 0.015, 0]]  # across the 3 cm faces through the centre of mass
    corner = [[0.02, -0.015, 0.035], [0.02, 0.015, 0.035]]  # the same squeeze 5 mm from two edges
    slanted = [[-0.02, -0.015, 0], [0.02, 0.015, 0]]  # line 53 degrees off the normals: outside the cones (mu 0.5)
    box, lab = _box_lab([centred, corner, slanted])
    r = lab_grasp_ranks(box, lab, count=120, samples=200, table=False)
    p, v = r["percentile"], r["lab_metrics"]
    np.testing.assert_allclose(v["force_closure"], [1, 1, 0])
    np.testing.assert_allclose(v["lever_arm_m"][0], 0.0, atol=1e-12)
    assert r["rank"]["lever_arm_m"][0] == 1 and r["rank"]["gravity_resistance_N"][0] == 1
    for m in ("force_closure", "gravity_resistance_N", "robust_force_closure", "lever_arm_m", "ferrari_canny_L1"):
        assert p[m][0] >= p[m][1], m
    assert p["robust_force_closure"][0] > p["robust_force_closure"][1]
    assert p["force_closure"][2] < p["force_closure"][1]
    assert all(p[m][2] <= p[m][1] for m in ("force_closure", "robust_force_closure"))
    assert r["lab_line_ends"].tolist() == [True, True, True]
    assert set(p) == set(METRICS)


def test_lab_grasp_ranks_self_and_order_invariance():
    from gradelib.metrics import METRICS
    from gradelib.lab_report import lab_trial_rows
    from gradelib.planning import lab_grasp_ranks, lab_mesh

    z = shipped_data.lab_grasps("nozzle")
    mesh = lab_mesh("nozzle")
    one = {**z, "grasp_vertices": z["grasp_vertices"][:1], "normals": z["normals"][:1]}
    r = lab_grasp_ranks(mesh, one, samples=100, candidates=(z["grasp_vertices"][:1], z["normals"][:1]), seed=0)
    for m in METRICS:  # a grasp against itself: tied, the 50th percentile, rank 1
        assert r["percentile"][m][0] == 50.0 and r["rank"][m][0] == 1, m
    r = lab_grasp_ranks(mesh, z, count=200, samples=50, seed=0)
    perm = np.random.default_rng(1).permutation(len(r["contacts"]))
    q = lab_grasp_ranks(mesh, z, samples=50, candidates=(r["contacts"][perm], r["normals"][perm]), seed=0)
    for m in METRICS:
        np.testing.assert_array_equal(q["percentile"][m], r["percentile"][m])
        np.testing.assert_array_equal(q["rank"][m], r["rank"][m])
        np.testing.assert_array_equal(q["candidate_metrics"][m], r["candidate_metrics"][m][perm])
    rows = lab_trial_rows({"nozzle": z}, {"nozzle": mesh}, samples=50)  # the lesson-06 numbers
    for m in METRICS:
        np.testing.assert_allclose(r["lab_metrics"][m], [row[m] for row in rows])
    assert r["table_z"] == pytest.approx(mesh.bounds[0, 2])
    assert np.all(r["contacts"][..., 2] >= r["table_z"] + 0.01)
    widths = np.linalg.norm(r["contacts"][:, 1] - r["contacts"][:, 0], axis=1)
    assert np.all((widths >= 0.03) & (widths <= 0.075))
    pawn, zp = lab_mesh("pawn"), shipped_data.lab_grasps("pawn")  # two zero-area faces, left out of the projection
    rp = lab_grasp_ranks(pawn, zp, samples=50, candidates=(zp["grasp_vertices"], zp["normals"]))
    assert rp["degenerate_faces"] == 2 and r["degenerate_faces"] == 0
    rows = lab_trial_rows({"pawn": zp}, {"pawn": pawn}, samples=50)
    for m in METRICS:
        np.testing.assert_allclose(rp["lab_metrics"][m], [row[m] for row in rows])
    with pytest.raises(ValueError, match="mu"):
        lab_grasp_ranks(mesh, {k: v for k, v in z.items() if k != "mu"})
    with pytest.raises(ValueError, match="no candidate"):
        lab_grasp_ranks(mesh, {**z, "min_opening": 0.5, "max_opening": 0.6}, count=20)


# ---------------------------------------------------------------- issue 18: bad input
from gradelib import planning  # noqa: E402

_BOX = None


def _box():
    global _BOX
    if _BOX is None:
        _BOX = course_objects()["box"]
    return _BOX


@pytest.mark.parametrize("call, exc, match", [
    (lambda: planning.sample_mesh_grasps("box"), ValueError, "mesh: could not read a mesh from 'box'"),  # was an AttributeError
    (lambda: planning.sample_mesh_grasps(42), TypeError, "mesh must be a trimesh.Trimesh or a path"),
    (lambda: planning.sample_jaw_grasps(None), TypeError, "mesh must be a trimesh.Trimesh or a path"),
    (lambda: planning.sample_mesh_grasps(_box(), 2.5), TypeError, "count must be an integer"),
    (lambda: planning.sample_mesh_grasps(_box(), 10, width=(0.0, np.nan)), ValueError, "width must be finite"),
    (lambda: planning.sample_mesh_grasps(_box(), 10, clearance=-1.0), ValueError, "clearance must be non-negative"),
    (lambda: planning.sample_jaw_grasps(_box(), 10, table_z="0"), TypeError, "table_z must be numeric"),
    (lambda: planning.antipodal_pairs(np.zeros((4, 3)), np.ones((4, 3)), mu=-0.5), ValueError, "mu must be non-negative"),  # was accepted
    (lambda: planning.antipodal_pairs(np.zeros((4, 3)), np.ones((3, 3)), mu=0.5), ValueError, "points and outward_normals must have the same length"),
    (lambda: planning.antipodal_pairs(np.zeros((4, 3)), np.zeros((4, 3)), mu=0.5), ValueError, "outward_normals must not contain zero"),
    (lambda: planning.antipodal_pairs(np.zeros((4, 3)), np.ones((4, 3)), mu=0.5, count=True), TypeError, "count must be an integer"),
    (lambda: planning.rotation_angle(np.eye(2), np.eye(3)), ValueError, r"R1 must have shape \(3, 3\)"),
    (lambda: planning.rank_grasps(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)), "ferrari"), TypeError, "metric must be callable"),
    (lambda: planning.rank_grasps(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)), lambda c, n: np.nan), ValueError, "metric's scores must not contain NaN"),
    (lambda: planning.percentile_among(["a"], [1.0]), TypeError, "values must be numeric"),
    (lambda: planning.percentile_among([1.0], [1j]), TypeError, "candidates must be real"),
    (lambda: planning.parallel_face_closure("0.03", 0.5, 0.005), TypeError, "width must be numeric"),
    (lambda: planning.parallel_face_closure(0.03, 0.5, 0.005, sigma_mu=np.inf), ValueError, "sigma_mu must be finite"),
    (lambda: planning.estimate_normals(np.zeros((10, 3)), k=2), ValueError, "k must be at least 3"),
    (lambda: planning.estimate_normals(np.zeros((2, 3))), ValueError, "points must hold at least 3"),
    (lambda: planning.accessible(np.zeros((3, 3)), [0, 0, 1], np.zeros((4, 3))), ValueError, r"contacts must have shape \(2, 3\)"),
    (lambda: planning.accessible(np.zeros((2, 3)), [0, 0, 1], np.zeros((4, 3))), ValueError, "contacts must be two distinct points"),
    (lambda: planning.accessible(np.eye(3)[:2], [0, 0, 0], np.zeros((4, 3))), ValueError, "approach must not contain zero"),
    (lambda: planning.accessible(np.eye(3)[:2], [0, 0, 1], np.zeros((4, 3)), finger_radius=0.0), ValueError, "finger_radius must be positive"),
    (lambda: planning.accessible(np.eye(3)[:2], [0, 0, 1], np.zeros((4, 3)), workspace=(0, 1)), ValueError, r"workspace must have shape \(2, 3\)"),
    (lambda: planning.transform_points(np.eye(4), np.zeros((2, 2))), ValueError, "points must have vectors of length 3"),
    (lambda: planning.accessible_at_pose(np.eye(3)[:2], [0, 0, 1], np.zeros((4, 3)), 2 * np.eye(4)), ValueError, "X_WO must be a 4x4 rigid"),
    (lambda: planning.lab_grasp_ranks(_box(), "lab"), TypeError, "lab must be the dict"),
    (lambda: planning.lab_mesh(["pawn"]), ValueError, "name must be one of"),
    (lambda: planning.load_mesh(3), TypeError, "path must be a path to a mesh file"),
])
def test_bad_input_names_the_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_meshes_are_accepted_as_paths(tmp_path):
    path = tmp_path / "box.stl"
    _box().export(path)
    from_path = planning.sample_mesh_grasps(str(path), 30, seed=np.int64(1))
    from_mesh = planning.sample_mesh_grasps(_box(), 30, seed=1)
    np.testing.assert_allclose(from_path[0], from_mesh[0], atol=1e-6)  # STL stores float32 vertices


def test_antipodal_pairs_friction_zero_is_exactly_antipodal_only():
    """mu = 0 is a valid (frictionless) coefficient: the strict cone test then keeps no pair."""
    pts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.02]])
    out = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    assert planning.antipodal_pairs(pts, out, mu=0.0).shape == (0, 2)
    np.testing.assert_array_equal(planning.antipodal_pairs(pts, out, mu=np.float32(0.1)), [[0, 1]])


def test_lab_grasp_ranks_torsion_model_matches_lab_trial_rows():
    """Issue 27: lab_grasp_ranks scores with lab_trial_rows' soft-finger model (elliptic by default, the box on request)."""
    from gradelib.lab_report import lab_trial_rows
    from gradelib.planning import lab_grasp_ranks, lab_mesh

    mesh, z = lab_mesh("nozzle"), shipped_data.lab_grasps("nozzle")
    for torsion in ("elliptic", "decoupled"):
        r = lab_grasp_ranks(mesh, z, samples=20, candidates=(z["grasp_vertices"], z["normals"]), torsion=torsion)
        rows = lab_trial_rows({"nozzle": z}, {"nozzle": mesh}, samples=20, torsion=torsion)
        np.testing.assert_allclose(r["lab_metrics"]["gravity_resistance_N"], [row["gravity_resistance_N"] for row in rows], rtol=1e-6)
        np.testing.assert_allclose(r["lab_metrics"]["ferrari_canny_L1"], [row["ferrari_canny_L1"] for row in rows], rtol=1e-9)
    ell = lab_grasp_ranks(mesh, z, samples=20, candidates=(z["grasp_vertices"], z["normals"]))["lab_metrics"]
    box = r["lab_metrics"]  # the last run of the loop: the box
    assert np.all(ell["gravity_resistance_N"] > box["gravity_resistance_N"])  # one friction budget: every hold needs more force
    assert np.all(ell["ferrari_canny_L1"] < box["ferrari_canny_L1"])
    with pytest.raises(ValueError, match="torsion"):
        lab_grasp_ranks(mesh, z, samples=5, candidates=(z["grasp_vertices"], z["normals"]), torsion="box")
