"""gradelib.gqcnn: the camera's projection, depth rendering, grasp-aligned crops, labels, the
object split, and the small network (trains, shapes, determinism). Lean: tiny images and nets."""

import doctest

import numpy as np
import pytest
import trimesh

from gradelib import gqcnn, stats
from gradelib.gqcnn import Camera


def test_docstring_examples():
    result = doctest.testmod(gqcnn, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted >= 5


# ----------------------------------------------------------------------------- camera
def test_projection_against_a_hand_computation():
    # fx != fy, principal point off centre, camera above (0.1, -0.05): camera x = world x, camera y = -world y
    X = np.eye(4)
    X[:3, :3] = np.diag([1.0, -1.0, -1.0])
    X[:3, 3] = [0.1, -0.05, 0.6]
    cam = Camera(400.0, 300.0, 40.0, 30.0, 80, 60, X)
    uv, z = cam.project([[0.12, -0.08, 0.1]])
    # camera frame: (0.02, 0.03, 0.5); u = 400 * 0.02 / 0.5 + 40 = 56, v = 300 * 0.03 / 0.5 + 30 = 48
    np.testing.assert_allclose(uv, [[56.0, 48.0]], atol=1e-12)
    np.testing.assert_allclose(z, [0.5], atol=1e-12)
    np.testing.assert_allclose(cam.to_camera([[0.12, -0.08, 0.1]]), [[0.02, 0.03, 0.5]], atol=1e-12)


def test_camera_refuses_bad_poses_and_sizes():
    on_table = np.diag([1.0, -1.0, -1.0, 1.0])  # looking down, but at z = 0
    with pytest.raises(ValueError, match="above the table"):
        Camera(500, 500, 10, 10, 20, 20, on_table)
    looks_up = np.eye(4)
    looks_up[2, 3] = 0.5
    with pytest.raises(ValueError, match="down"):
        Camera(500, 500, 10, 10, 20, 20, looks_up)
    with pytest.raises(ValueError, match="down"):  # down, tilted 80 degrees with a wide field of view: the top rows look above the horizon
        Camera(5.0, 5.0, 10, 10, 21, 21, _overhead(0.5) @ trimesh.transformations.rotation_matrix(np.radians(80), [1, 0, 0]))
    with pytest.raises(ValueError, match="fx"):
        Camera(-1, 500, 10, 10, 20, 20)
    with pytest.raises(TypeError, match="width"):
        Camera(500, 500, 10, 10, 20.5, 20)
    with pytest.raises(ValueError, match="pose"):
        Camera(500, 500, 10, 10, 20, 20, np.diag([2.0, -1.0, -1.0, 1.0]))


def _overhead(z):
    X = np.diag([1.0, -1.0, -1.0, 1.0])
    X[2, 3] = z
    return X


# ----------------------------------------------------------------------------- rendering
def test_render_depth_of_a_box_against_its_height_and_footprint():
    box = trimesh.creation.box((0.04, 0.02, 0.06))
    cam = Camera.overhead(height=0.5, focal=200.0, size=48)  # 2.5 mm per pixel on the table
    D = render_depth(box, cam, gqcnn.resting_pose(box))
    assert D.shape == (48, 48)
    top = np.isclose(D, 0.44, atol=1e-9)  # the top face, 6 cm high
    table = np.isclose(D, 0.5, atol=1e-9)
    assert np.all(top | table)  # straight down: no side faces seen
    # footprint: |x_c| <= 0.02 and |y_c| <= 0.01 at depth 0.44 -> |u - 23.5| <= 9.09, |v - 23.5| <= 4.55
    u, v = np.meshgrid(np.arange(48), np.arange(48))
    expected = (np.abs(u - 23.5) <= 200 * 0.02 / 0.44) & (np.abs(v - 23.5) <= 200 * 0.01 / 0.44)
    np.testing.assert_array_equal(top, expected)
    # turned 90 degrees about z and moved 1 cm along x: the footprint turns and moves 200 * 0.01 / 0.44 px
    X = gqcnn.resting_pose(box)
    X[:3, :3] = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 0, 1])[:3, :3]
    X[0, 3] = 0.01
    D2 = render_depth(box, cam, X)
    du = 200 * 0.01 / 0.44
    expected2 = (np.abs(u - 23.5 - du) <= 200 * 0.01 / 0.44) & (np.abs(v - 23.5) <= 200 * 0.02 / 0.44)
    np.testing.assert_array_equal(np.isclose(D2, 0.44, atol=1e-9), expected2)


def test_the_table_hides_what_is_below_it():
    box = trimesh.creation.box((0.04, 0.04, 0.06))  # centred on the origin: half below the table
    cam = Camera.overhead(height=0.5, focal=100.0, size=16)
    D = render_depth(box, cam)
    assert D.min() == pytest.approx(0.47) and D.max() == pytest.approx(0.5)
    below = np.eye(4)
    below[2, 3] = -0.1  # entirely under the table: only the table is seen
    np.testing.assert_allclose(render_depth(box, cam, below), 0.5, atol=1e-12)


# ----------------------------------------------------------------------------- crops
def _bar_image(cam, u0, v0, theta, half_width, bar_depth, table_depth):
    """A synthetic depth image: a bar of ``half_width`` px through (u0, v0) at image angle theta."""
    u, v = np.meshgrid(np.arange(cam.width, dtype=float), np.arange(cam.height, dtype=float))
    dist = np.abs(-(u - u0) * np.sin(theta) + (v - v0) * np.cos(theta))  # distance from the bar's centre line
    return np.where(dist <= half_width, bar_depth, table_depth)


@pytest.mark.parametrize("phi_deg", [0.0, 30.0, 73.0, 135.0])
def test_the_crop_turns_a_bar_along_the_jaw_axis_horizontal(phi_deg):
    cam = Camera.overhead(height=0.5, focal=400.0, size=121)
    centre = np.array([0.01, -0.02, 0.03])  # world = object frame; depth 0.47, projects to (68.51..., 77.02...)
    (u0, v0), = cam.project([centre])[0]
    phi = np.radians(phi_deg)
    axis = np.array([np.cos(phi), np.sin(phi), 0.0])
    # world y is image -v: a jaw axis at phi in the table plane is at -phi in the image (hand computation)
    assert gqcnn.grasp_angle(cam, centre, axis) == pytest.approx(-phi)
    image = _bar_image(cam, u0, v0, -phi, half_width=3.0, bar_depth=0.45, table_depth=0.5)
    scale = 0.47 / 400.0  # one image pixel per crop pixel at the grasp depth
    crop = gqcnn.grasp_crop(image, cam, centre, axis, size=21, scale=scale)
    z = 0.47
    np.testing.assert_allclose(crop[10, 10], 0.45 - z, atol=1e-6)  # the centre pixel: bar depth minus grasp depth
    rows = np.abs(np.arange(21) - 10)
    np.testing.assert_allclose(crop[rows <= 1], 0.45 - z, atol=1e-6)  # the bar, horizontal, through the middle
    np.testing.assert_allclose(crop[rows >= 5], 0.5 - z, atol=1e-6)  # the table above and below it
    # the crop of the reversed axis is the crop turned by 180 degrees (the jaws swapped)
    crop_rev = gqcnn.grasp_crop(image, cam, centre, -axis, size=21, scale=scale)
    np.testing.assert_array_equal(crop_rev, crop[::-1, ::-1])


def test_crops_sample_bilinearly_and_batch_like_single_calls():
    cam = Camera.overhead(height=0.5, focal=100.0, size=40)
    u, v = np.meshgrid(np.arange(40.0), np.arange(40.0))
    image = 0.4 + 0.001 * u + 0.002 * v  # a plane: bilinear sampling reproduces it exactly
    centers = np.array([[0.0, 0.0, 0.05], [0.02, 0.01, 0.0]])
    axes = np.array([[1.0, 1.0, 0.0], [0.0, -2.0, 0.3]])
    crops, depths = gqcnn.grasp_crops(image, cam, centers, axes, size=8, scale=0.004)
    assert crops.shape == (2, 8, 8) and crops.dtype == np.float32
    np.testing.assert_allclose(depths, [0.45, 0.5], atol=1e-7)
    (uc, vc), = cam.project(centers[:1])[0]
    # the crop's mean is the plane at the crop centre (symmetric samples about it), minus the grasp depth
    assert crops[0].mean() == pytest.approx(0.4 + 0.001 * uc + 0.002 * vc - 0.45, abs=1e-6)
    for k in range(2):
        np.testing.assert_array_equal(gqcnn.grasp_crop(image, cam, centers[k], axes[k], size=8, scale=0.004), crops[k])


def test_object_pose_moves_the_grasp_with_the_object():
    box = trimesh.creation.box((0.03, 0.05, 0.04))
    X = gqcnn.resting_pose(box)
    X[:3, :3] = trimesh.transformations.rotation_matrix(0.4, [0, 0, 1])[:3, :3]
    centers, axes = np.array([[0.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    cam = Camera.overhead(size=96)
    a = gqcnn.object_features(box, centers, axes, camera=cam, object_pose=X)
    # the same, with the mesh and the grasp moved into the table frame by hand
    moved = box.copy()
    moved.apply_transform(X)
    b = gqcnn.object_features(moved, centers @ X[:3, :3].T + X[:3, 3], axes @ X[:3, :3].T, camera=cam)
    np.testing.assert_allclose(a["image"], b["image"], atol=1e-9)
    np.testing.assert_allclose(a["crop"], b["crop"], atol=1e-6)
    np.testing.assert_allclose(a["depth"], [0.48], atol=1e-7)  # the box centre, 2 cm above the table


def test_crop_arguments_are_checked():
    cam = Camera.overhead(size=16)
    D = np.full((16, 16), 0.5)
    with pytest.raises(ValueError, match="line of sight"):
        gqcnn.grasp_crop(D, cam, [0, 0, 0.02], [0, 0, 1.0])
    with pytest.raises(ValueError, match="depth"):
        gqcnn.grasp_crop(np.ones((8, 8)), cam, [0, 0, 0.02], [1.0, 0, 0])
    with pytest.raises(ValueError, match="axes"):
        gqcnn.grasp_crops(D, cam, [[0, 0, 0.02]], [[0, 0, 0]])
    with pytest.raises(ValueError, match="scale"):
        gqcnn.grasp_crop(D, cam, [0, 0, 0.02], [1.0, 0, 0], scale=0.0)
    with pytest.raises(TypeError, match="camera"):
        gqcnn.grasp_crop(D, "camera", [0, 0, 0.02], [1.0, 0, 0])
    with pytest.raises(ValueError, match="in front"):
        gqcnn.grasp_crop(D, cam, [0, 0, 0.7], [1.0, 0, 0])


class _Spec:
    """Stands in for gradelib.grasp_dataset.ObjectSpec: an id and a mesh standing on the table."""

    def __init__(self, object_id, size):
        self.object_id, self.size = object_id, size

    def mesh(self):
        box = trimesh.creation.box(self.size)
        return box.apply_transform(gqcnn.resting_pose(box))


def test_dataset_features_render_each_object_once_and_keep_row_order():
    specs = [_Spec(7, (0.03, 0.04, 0.05)), _Spec(2, (0.05, 0.02, 0.03))]
    columns = {"object_id": np.array([2, 7, 2, 7]),
               "center": np.array([[0.0, 0.0, 0.015], [0.0, 0.0, 0.025], [0.01, 0.0, 0.01], [0.0, 0.005, 0.02]]),
               "axis": np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 0, 0], [1.0, 0, 0]])}
    out = gqcnn.dataset_features(columns, specs)
    assert out["crop"].shape == (4, gqcnn.CROP_SIZE, gqcnn.CROP_SIZE)
    for oid, spec in ((2, specs[1]), (7, specs[0])):
        rows = np.flatnonzero(columns["object_id"] == oid)
        f = gqcnn.object_features(spec.mesh(), columns["center"][rows], columns["axis"][rows])
        np.testing.assert_array_equal(out["crop"][rows], f["crop"])
        np.testing.assert_array_equal(out["depth"][rows], f["depth"])
    np.testing.assert_allclose(out["depth"], 0.5 - columns["center"][:, 2], atol=1e-7)  # the camera 0.5 m above the table
    with pytest.raises(ValueError, match="object_id"):
        gqcnn.dataset_features({**columns, "object_id": np.array([2, 7, 2, 9])}, specs)


# ----------------------------------------------------------------------------- labels, splits, evaluation
def test_labels_threshold_and_refuse_non_probabilities():
    np.testing.assert_array_equal(gqcnn.robust_label([0.0, 0.49, 0.5, 1.0]), [False, False, True, True])
    np.testing.assert_array_equal(gqcnn.lift_label([0.2, 0.6], threshold=0.6), [False, True])
    with pytest.raises(ValueError, match="robust_fc"):
        gqcnn.robust_label([1.5])
    with pytest.raises(ValueError, match="threshold"):
        gqcnn.lift_label([0.5], threshold=2)


def test_split_by_object_keeps_every_object_on_one_side():
    ids = np.repeat(np.arange(10), np.arange(1, 11))  # 55 grasps on 10 objects
    train, test = gqcnn.split_by_object(ids, 0.3, seed=4)
    assert len(set(ids[train]) & set(ids[test])) == 0
    assert len(set(ids[test])) == 3
    np.testing.assert_array_equal(np.sort(np.concatenate([train, test])), np.arange(55))
    again = gqcnn.split_by_object(ids, 0.3, seed=4)
    np.testing.assert_array_equal(again[1], test)
    assert len(gqcnn.split_by_object(ids, 0.0)[1]) > 0 and len(gqcnn.split_by_object(ids, 1.0)[0]) > 0
    with pytest.raises(ValueError, match="at least two"):
        gqcnn.split_by_object([3, 3, 3])
    with pytest.raises(ValueError, match="fraction"):
        gqcnn.split_by_object(ids, 1.5)


def test_accuracy_and_heldout_aucs():
    scores = np.array([0.9, 0.2, 0.6, 0.4, 0.7, 0.1])
    labels = np.array([1, 0, 0, 0, 1, 1], bool)
    groups = np.array([0, 0, 1, 1, 2, 2])
    acc = gqcnn.accuracy(scores, labels, groups, resamples=200)
    assert acc["accuracy"] == pytest.approx(4 / 6) and acc["majority"] == 0.5  # wrong: 0.6 (label 0) and 0.1 (label 1)
    assert acc["ci"][0] <= acc["accuracy"] <= acc["ci"][1]
    out = gqcnn.heldout_scores({"s": scores, "minus": -scores}, labels, groups, resamples=200)
    assert out["s"]["auc"] == pytest.approx(stats.roc_auc(scores, labels)) == pytest.approx(1 - out["minus"]["auc"])


# ----------------------------------------------------------------------------- the network
def _toy(n=96, size=12, seed=0):
    """Crops with a raised bar through the middle (label 1) or a flat table (label 0), plus noise."""
    rng = np.random.default_rng(seed)
    y = np.arange(n) % 2
    crops = 0.02 + 0.002 * rng.normal(size=(n, size, size))
    crops[y == 1, size // 2 - 2:size // 2 + 2, :] -= 0.02
    return {"crop": crops.astype(np.float32), "depth": rng.uniform(0.4, 0.5, n).astype(np.float32)}, y


def test_the_network_learns_a_tiny_problem_with_the_right_shapes():
    features, y = _toy()
    model = gqcnn.build_gqcnn(size=12, filters=(4, 4), hidden=8)
    assert [tuple(t.shape) for t in model.inputs] in ([(None, 12, 12, 1), (None, 1)], [(None, 1), (None, 12, 12, 1)])
    assert tuple(model.output.shape) == (None, 1)
    model, history = gqcnn.train_gqcnn(features, y, epochs=8, batch_size=16, filters=(4, 4), hidden=8, learning_rate=5e-3)
    assert len(history["loss"]) == 8 and history["loss"][-1] < 0.5 * history["loss"][0]
    s = gqcnn.score_grasps(model, features["crop"], features["depth"])
    assert s.shape == (96,) and np.all((s >= 0) & (s <= 1))
    assert stats.roc_auc(s, y) == 1.0
    # deterministic for a seed: the same weights and scores twice; another seed differs
    again, _ = gqcnn.train_gqcnn(features, y, epochs=8, batch_size=16, filters=(4, 4), hidden=8, learning_rate=5e-3)
    np.testing.assert_array_equal(gqcnn.score_grasps(again, features["crop"], features["depth"]), s)
    w0, w1 = (gqcnn.build_gqcnn(size=12, filters=(4, 4), hidden=8, seed=k).get_layer("conv1").get_weights()[0] for k in (0, 1))
    assert not np.array_equal(w0, w1)  # another seed, other initial weights
    assert gqcnn.score_grasps(model, np.zeros((0, 12, 12)), np.zeros(0)).shape == (0,)


def test_training_arguments_are_checked():
    features, y = _toy(n=8, size=8)
    with pytest.raises(ValueError, match="labels"):
        gqcnn.train_gqcnn(features, np.full(8, 0.5), epochs=1)
    with pytest.raises(ValueError, match="depths"):
        gqcnn.train_gqcnn({"crop": features["crop"], "depth": features["depth"][:4]}, y, epochs=1)
    with pytest.raises(ValueError, match="crops"):
        gqcnn.score_grasps(None, np.zeros((3, 4, 5)), np.zeros(3))
    with pytest.raises(ValueError, match="features"):
        gqcnn.train_gqcnn({"crops": features["crop"]}, y, epochs=1)
    with pytest.raises(ValueError, match="labels"):
        gqcnn.accuracy([0.2, 0.8], [0, 2])


render_depth = gqcnn.render_depth


# ----------------------------------------------------------------------------- bad input (issue 18)
def test_objects_of_the_wrong_kind_raise_type_errors_naming_the_argument():
    cam = Camera.overhead(height=0.5, size=16)
    for bad in (None, "box", 3):
        with pytest.raises(TypeError, match="mesh"):
            gqcnn.resting_pose(bad)
        with pytest.raises(TypeError, match="mesh"):
            gqcnn.default_camera(bad)
    with pytest.raises(TypeError, match="camera"):
        gqcnn.grasp_angle(np.eye(4), [0, 0, 0.02], [1.0, 0, 0])
    columns = {"object_id": np.array([7]), "center": np.array([[0.0, 0.0, 0.02]]), "axis": np.array([[1.0, 0, 0]])}
    for bad in (None, "columns", {}, {"object_id": np.zeros(2)}):
        with pytest.raises(TypeError, match="columns"):
            gqcnn.dataset_features(bad, [_Spec(7, (0.03, 0.04, 0.05))], cam)
    for bad in (None, "specs", [3]):
        with pytest.raises(TypeError, match="specs"):
            gqcnn.dataset_features(columns, bad, cam)
    for bad in (None, "model", 3):
        with pytest.raises(TypeError, match="model"):
            gqcnn.score_grasps(bad, np.zeros((2, 8, 8)), np.full(2, 0.45))
    for bad in (None, "s", [np.zeros(2)]):
        with pytest.raises(TypeError, match="scores"):
            gqcnn.heldout_scores(bad, [0, 1], [0, 1])
    with pytest.raises(TypeError, match="validation"):
        gqcnn.train_gqcnn(*_toy(n=8, size=8), epochs=1, validation=3)


def test_bad_values_are_refused_before_any_work():
    features, y = _toy(n=8, size=8)
    for bad in (np.nan, np.inf, True, "1.0", None, [1.0, 2.0]):
        with pytest.raises(ValueError, match="depth_mean"):  # a TypeError here is also a ValueError
            gqcnn.build_gqcnn(size=8, depth_mean=bad)
    for bad in (None, 3, (), (0, 2), (2.5, 2), "16"):
        with pytest.raises(ValueError, match="filters"):
            gqcnn.build_gqcnn(size=8, filters=bad)
    for name in ("augment", "balance"):
        with pytest.raises(TypeError, match=name):
            gqcnn.train_gqcnn(features, y, epochs=1, **{name: "yes"})
    with pytest.raises(ValueError, match="groups"):
        gqcnn.accuracy([0.2, 0.8], [0, 1], groups=[np.nan, 0.0])
    for bad in (None, True, [0], 2.5, -1):
        with pytest.raises(ValueError, match="seed"):
            gqcnn.accuracy([0.2, 0.8], [0, 1], seed=bad)
    with pytest.raises(ValueError, match="object_id"):
        gqcnn.split_by_object([0.5, 1.5, 0.5])
    with pytest.raises(TypeError, match="object_id"):  # None would resample rows, not objects
        gqcnn.heldout_scores({"a": [0.2, 0.8]}, [0, 1], None)
    with pytest.raises(ValueError, match="size"):
        gqcnn.dataset_features({"object_id": np.array([7]), "center": np.zeros((1, 3)), "axis": np.array([[1.0, 0, 0]])},
                               [_Spec(7, (0.03, 0.04, 0.05))], size=-1)
    # integral float ids are ids (as a float column of a file would hold them): the split is the integer one
    np.testing.assert_array_equal(gqcnn.split_by_object([0.0, 0.0, 1.0, 2.0], 0.34, seed=1)[1],
                                  gqcnn.split_by_object([0, 0, 1, 2], 0.34, seed=1)[1])


def test_messages_name_the_argument_the_caller_passed():
    with pytest.raises(ValueError, match="cx"):
        Camera(500, 500, [1.0, 2.0], 10, 20, 20)
    with pytest.raises(ValueError, match="cy"):
        Camera(500, 500, 10, [1.0, 2.0], 20, 20)
    features, y = _toy(n=8, size=8)
    with pytest.raises(ValueError, match="^features"):  # 8 crops, 7 depths: the caller passed features
        gqcnn.train_gqcnn({"crop": features["crop"], "depth": features["depth"][:7]}, y, epochs=1)
    with pytest.raises(ValueError, match="^scores and labels"):  # 9 scores for 8 labels: scores is as likely wrong
        gqcnn.accuracy(np.full(9, 0.5), y)
    with pytest.raises(ValueError, match="object_id"):
        gqcnn.heldout_scores({"a": np.linspace(0, 1, 8)}, y, np.zeros(7))
    model = gqcnn.build_gqcnn(size=8, filters=(2, 2), hidden=4)
    with pytest.raises(ValueError, match="crops must be 8 x 8"):
        gqcnn.score_grasps(model, np.zeros((2, 9, 9)), np.full(2, 0.45))


def test_split_by_kind_holds_out_whole_families():
    from types import SimpleNamespace as S

    specs = [S(object_id=i, kind=k) for i, k in enumerate(["box", "pawn", "gear", "lab_pawn", "box", "pawn"])]
    ids = np.repeat(np.arange(6), 3)
    train, test = gqcnn.split_by_kind(ids, specs, "pawn")
    assert sorted(set(ids[test])) == [1, 3, 5]  # the lab's pawn scan is a pawn
    np.testing.assert_array_equal(np.sort(np.r_[train, test]), np.arange(18))
    train, test = gqcnn.split_by_kind(ids, specs, ("box", "gear"))
    assert sorted(set(ids[test])) == [0, 2, 4] and sorted(set(ids[train])) == [1, 3, 5]
    assert gqcnn.kind_family("lab_nozzle") == "nozzle" and gqcnn.kind_family("bar") == "bar"
    with pytest.raises(ValueError, match="held_out"):
        gqcnn.split_by_kind(ids, specs, "cylinder")
    with pytest.raises(ValueError, match="every kind"):
        gqcnn.split_by_kind(ids, specs, ["box", "pawn", "gear"])
    with pytest.raises(TypeError, match="held_out"):
        gqcnn.split_by_kind(ids, specs, 3)
    with pytest.raises(TypeError, match="specs"):
        gqcnn.split_by_kind(ids, "box", "box")
    with pytest.raises(ValueError, match="object_id"):
        gqcnn.split_by_kind([0, 9], specs, "box")
