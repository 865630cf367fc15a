"""The shipped data: equal to the reference copies where they exist, found inside the repository,
and clear errors for missing or malformed files (gradelib.shipped_data)."""

import numpy as np
import pytest

from conftest import ROOT, SHARED_DATA
from gradelib import shipped_data, phys101, planning, sim

needs_source = pytest.mark.skipif(not (SHARED_DATA / "pawn.npz").is_file(), reason="reference copies ../shared/data not present")


@needs_source
@pytest.mark.parametrize("name", shipped_data.LAB_OBJECTS)
def test_shipped_meshes_have_the_source_triangles(name):
    """Same triangles in the same order, each vertex within float32 rounding of the source .obj."""
    import trimesh

    source = trimesh.load(SHARED_DATA / f"{name}.obj", process=False, force="mesh")
    shipped = planning.lab_mesh(name)
    assert shipped.faces.shape == source.faces.shape
    a, b = shipped.vertices[shipped.faces], source.vertices[source.faces]
    assert np.abs(a - b).max() <= 1e-7 * max(1.0, np.abs(b).max())


@needs_source
@pytest.mark.parametrize("name", shipped_data.LAB_OBJECTS)
def test_shipped_grasps_equal_the_source(name):
    shipped = shipped_data.lab_grasps(name)
    with np.load(SHARED_DATA / f"{name}.npz") as z:
        for key in z.files:
            assert np.array_equal(shipped[key], z[key]), key
    assert (shipped["mu"], shipped["gamma"], shipped["mass"]) == (0.5, 0.1, 0.25)  # the source README's lab parameters
    assert (shipped["min_opening"], shipped["max_opening"]) == (0.03, 0.075)


@needs_source
def test_shipped_log_equals_the_source():
    assert (ROOT / "data" / "phys101_ramp_accelerations.log").read_bytes() == (SHARED_DATA / "phys101_ramp_accelerations.log").read_bytes()


def test_shipped_data_is_complete_without_the_source():
    """A fresh clone alone: 10 grasps x 5 lifts, 1,801 ramp lines, both meshes."""
    results = np.concatenate([shipped_data.lab_grasps(n)["results"] for n in shipped_data.LAB_OBJECTS])
    assert results.shape == (10, 5) and int(results.sum()) == 27  # counted from the source arrays
    assert np.allclose(np.linalg.norm(shipped_data.lab_grasps("pawn")["normals"], axis=-1), 1, atol=1e-6)
    assert len(phys101.read_accelerations_log(shipped_data.data_file("phys101_ramp_accelerations.log"))) == 1801
    assert len(planning.lab_mesh("pawn").faces) == 12240


def test_every_default_data_path_resolves_inside_the_repository():
    root = ROOT.resolve()
    paths = [phys101.DEFAULT_DATA, sim.PARTS_FILE, shipped_data.data_dir()]
    paths += [shipped_data.data_file(f"lab/{n}{ext}") for n in shipped_data.LAB_OBJECTS for ext in (".ply", "_grasps.npz")]
    paths.append(shipped_data.data_file("phys101_ramp_accelerations.log"))
    for p in paths:
        assert p.resolve().is_relative_to(root / "data"), p


def test_missing_and_malformed_files_are_named(tmp_path, monkeypatch):
    with pytest.raises(FileNotFoundError, match="nothing.npz"):
        shipped_data.data_file("nothing.npz")
    with pytest.raises(ValueError, match="name must be one of"):
        shipped_data.lab_grasps("teapot")
    bad = tmp_path / "pawn_grasps.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="pawn_grasps.npz"):
        shipped_data.lab_grasps("pawn", bad)
    np.savez(bad, results=np.zeros((5, 5)))
    with pytest.raises(ValueError, match="grasp_vertices"):
        shipped_data.lab_grasps("pawn", bad)
    monkeypatch.setenv(shipped_data.DATA_ENV, str(tmp_path))
    assert shipped_data.data_dir() == tmp_path.resolve()
    with pytest.raises(FileNotFoundError, match=shipped_data.DATA_ENV):
        shipped_data.data_file("lab/pawn.ply")


def test_lab_meshes_use_committed_convex_parts():
    """No CoACD run at lesson time: both scans' parts are in data/convex_parts.npz."""
    for name in shipped_data.LAB_OBJECTS:
        parts = sim.scene._committed_parts(planning.lab_mesh(name))
        assert parts is not None and len(parts) >= 2, name


# ---------------------------------------------------------------- issue 18: malformed files name the file and key
def _good_arrays():
    g = shipped_data.lab_grasps("pawn")
    return {k: g[k] for k in ("grasp_vertices", "normals", "tip_poses", "results", "mu", "mass")}


@pytest.mark.parametrize("damage, match", [
    ("truncate", "pawn_grasps.npz is not a readable .npz"),
    ("empty", "pawn_grasps.npz is not a readable .npz"),
    ("drop normals", "has no array 'normals'"),
    ("nan vertices", "grasp_vertices must be finite"),
    ("results 2", "results must hold 0"),
    ("mu array", "mu must be one finite number"),
    ("mu string", "mu must be one finite number"),
    ("object array", "not a readable .npz"),
])
def test_malformed_grasp_files_raise_value_error_naming_file_and_key(tmp_path, damage, match):
    """A truncated .npz raised BadZipFile and a key-less one KeyError; now ValueError naming both."""
    arrays = _good_arrays()
    path = tmp_path / "pawn_grasps.npz"
    if damage == "drop normals":
        del arrays["normals"]
    elif damage == "nan vertices":
        arrays["grasp_vertices"] = arrays["grasp_vertices"].copy()
        arrays["grasp_vertices"][0, 0, 0] = np.nan
    elif damage == "results 2":
        arrays["results"] = np.full((5, 5), 2)
    elif damage == "mu array":
        arrays["mu"] = np.array([0.5, 0.5])
    elif damage == "mu string":
        arrays["mu"] = np.array("0.5")
    elif damage == "object array":
        arrays["results"] = np.array([None] * 25, dtype=object).reshape(5, 5)
    np.savez(path, **arrays)
    if damage == "truncate":
        path.write_bytes(path.read_bytes()[:200])
    elif damage == "empty":
        path.write_bytes(b"")
    with pytest.raises(ValueError, match=match):
        shipped_data.lab_grasps("pawn", path)


def test_grasp_file_round_trip_and_bad_arguments(tmp_path):
    path = tmp_path / "pawn_grasps.npz"
    np.savez(path, **_good_arrays())
    g = shipped_data.lab_grasps("pawn", str(path))
    np.testing.assert_array_equal(g["results"], shipped_data.lab_grasps("pawn")["results"])
    assert g["mu"] == 0.5 and isinstance(g["mu"], float)
    with pytest.raises(TypeError, match="path must be a path"):
        shipped_data.lab_grasps("pawn", 123)
    with pytest.raises(ValueError, match="name must be one of"):
        shipped_data.lab_grasps(None)
    with pytest.raises(TypeError, match="name must be a file name"):
        shipped_data.data_file(None)
