"""gradelib.sim.scene: solver settings, convex parts (committed, cached, bounded), mass properties, the grasp frame."""

import time
import numpy as np
import pytest
import trimesh

from gradelib import sim
from gradelib.planning import course_objects

CENTRE = sim.approach_frame([0, -0.015, 0], [0, 0.015, 0])  # the bar's middle, jaws across its width


@pytest.fixture(scope="module")
def bar():
    return sim.bar()


def test_mujoco_defaults_are_mujocos_own():
    import mujoco

    empty = mujoco.MjModel.from_xml_string("<mujoco/>").opt
    ours = sim.build_scene(sim.bar(), settings=sim.MUJOCO_DEFAULTS).opt
    for field in ("cone", "integrator", "impratio", "noslip_iterations", "timestep", "disableflags", "enableflags"):
        assert getattr(ours, field) == getattr(empty, field), field
    tuned = sim.build_scene(sim.bar()).opt
    assert (tuned.cone, tuned.impratio, tuned.noslip_iterations) == (mujoco.mjtCone.mjCONE_ELLIPTIC, 10.0, 10)
    assert tuned.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST and not tuned.disableflags & mujoco.mjtDisableBit.mjDSBL_MULTICCD


def test_fingertip_contacts_are_stiff_and_use_the_finger_friction(bar):
    """Penetration stays near 0.1 mm at 10 and 30 N (MuJoCo's default softness gives 2 and 7 mm for
    these light fingers); the finger-object contact takes the finger's friction, the object-table
    contact the table's (MuJoCo would take the larger of the two geoms' values)."""
    for force in (10.0, 30.0):
        for tip in ("sphere", "pad"):
            t = sim.run_trial(bar, CENTRE, friction=0.7, grip_force=force, gripper=sim.Gripper(tip=tip))
            assert t.success and 0 < t.penetration < 5e-4, (tip, force, t.penetration)
    import mujoco

    model, d = sim.engine._placed(bar, CENTRE, sim.Gripper(), sim.TUNED, 0.3, mu=0.7)
    for _ in range(600):
        d.ctrl[:] = [0.02, -0.02]
        mujoco.mj_step(model, d)
    mixed = {tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name))): c.friction[0] for c in d.contact[:d.ncon]}
    assert mixed[("left_tip", "obj0")] == pytest.approx(0.7) and mixed[("obj0", "table")] == pytest.approx(0.3)
    torsion = {tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name))): c.friction[2] for c in d.contact[:d.ncon]}
    from gradelib.metrics import pad_gamma

    assert torsion[("left_tip", "obj0")] == pytest.approx(pad_gamma(0.7))  # condim 4: the contact's torsional length


def test_course_parts_are_committed_and_current():
    objects = course_objects()
    z = np.load(sim.PARTS_FILE)
    for name, mesh in objects.items():
        assert str(z[f"{name}/digest"]) == sim.scene._mesh_digest(mesh), f"{name}: rerun python -m gradelib.sim"
    regenerated = sim.scene._decompose(objects["pawn"], 0.05, 0)
    stored = sim.scene._unpack(z, "pawn/")
    assert len(regenerated) == len(stored)
    assert all(np.allclose(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(regenerated, stored))


@pytest.mark.parametrize("name", ["pawn", "nozzle", "gear"])
def test_decomposed_parts_cover_the_volume(name):
    mesh = course_objects()[name]
    parts = sim.sim_object(name).parts
    cover = sim.parts_cover(mesh, parts, samples=8000)
    hull = sim.parts_cover(mesh, [sim.scene._hull(mesh)], samples=8000)
    assert len(parts) > 1
    assert cover["covered"] > 0.99 and 0.98 < cover["volume_ratio"] < 1.1
    assert hull["covered"] == 1.0 and hull["volume_ratio"] > cover["volume_ratio"] + 0.05  # the hull invents volume


def test_convex_parts_are_cached(tmp_path, monkeypatch):
    mesh = course_objects()["nozzle"].copy()
    mesh.apply_scale(1.1)  # not one of the meshes whose parts are committed
    first = sim.convex_parts(mesh, cache_dir=tmp_path)
    monkeypatch.setattr(sim.scene, "_decompose", lambda *a: pytest.fail("decomposed again instead of reading the cache"))
    second = sim.convex_parts(mesh, cache_dir=tmp_path)
    assert len(list((tmp_path / "convex_parts").glob("*.npz"))) == 1
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(first, second))
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    assert len(sim.convex_parts(box, cache_dir=tmp_path)) == 1  # convex: its hull, nothing cached


def _open_box():
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    return trimesh.Trimesh(box.vertices, box.faces[2:], process=False)  # two faces missing: CoACD remeshes it first


def test_decomposing_an_open_mesh_is_bounded_and_says_what_it_does(tmp_path, monkeypatch, capsys):
    """sim_object on an open mesh ran CoACD for 40-70 s (a 10-face box: 66 s) without a word or a bound."""
    monkeypatch.setenv("GRADELIB_CACHE", str(tmp_path))
    monkeypatch.setattr(sim.scene, "DECOMPOSE_TIMEOUT", 0.5)
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"within 0.5 s .* stopped: pass decompose=False to sim_object"):
        sim.sim_object(_open_box(), mass=0.5)
    assert time.perf_counter() - start < 10
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "decomposing a 10-face mesh" in err[0] and "stopped after 0.5 s" in err[0] and "decompose=False" in err[0]
    assert not list(tmp_path.rglob("*.npz"))  # nothing cached
    assert len(sim.sim_object(_open_box(), mass=0.5, decompose=False).parts) == 1  # the way out: its hull, at once
    with pytest.raises(ValueError, match="within 0.5 s"):
        sim.convex_parts(_open_box(), cache_dir=tmp_path, timeout=0.5)
    for bad, kind in ((0.0, ValueError), (-1.0, ValueError), (np.nan, ValueError), ("10", TypeError)):
        with pytest.raises(kind, match="timeout"):
            sim.convex_parts(_open_box(), cache_dir=tmp_path, timeout=bad)


def test_bounded_decomposition_gives_the_parts_of_the_unbounded_one():
    """CoACD in the child process (stoppable) and in this process: the same parts, bit for bit."""
    mesh = course_objects()["nozzle"]
    inside, child = sim.scene._decompose(mesh, 0.05, 0), sim.scene._decompose(mesh, 0.05, 0, 60.0)
    assert len(inside) == len(child) > 1
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(inside, child))


def test_object_mass_properties():
    box = trimesh.creation.box((0.1, 0.2, 0.3))
    obj = sim.sim_object(box, mass=2.0)
    assert obj.mass == 2.0 and obj.rest_z == pytest.approx(0.15)
    assert np.allclose(np.diag(obj.inertia), 2.0 / 12 * np.array([0.2**2 + 0.3**2, 0.1**2 + 0.3**2, 0.1**2 + 0.2**2]))
    assert sim.sim_object("pawn").mass == pytest.approx(course_objects()["pawn"].volume * 1000)


def test_approach_frame_is_a_grasp_frame_from_above():
    X = sim.approach_frame([0.01, -0.02, 0.03], [0.01, 0.02, 0.05])
    R = X[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1)
    assert np.allclose(R[:, 1], np.array([0, 0.04, 0.02]) / np.linalg.norm([0, 0.04, 0.02]))
    assert R[:, 2] @ [0, 0, -1] == pytest.approx(np.sqrt(1 - R[:, 1][2] ** 2))  # as downward as the jaw axis allows
    assert np.allclose(X[:3, 3], [0.01, 0.0, 0.04])


def test_convex_hull_invents_contacts_that_the_parts_do_not():
    parts, hull = sim.sim_object("pawn", mass=0.25), sim.sim_object("pawn", mass=0.25, decompose=False)
    poses = sim.candidate_grasps(parts, count=6, seed=0)["poses"]

    on_parts, on_hull = sim.contact_offsets(parts, poses), sim.contact_offsets(hull, poses)
    assert np.all(on_parts[np.isfinite(on_parts)] < 5e-4) and np.isfinite(on_parts).sum() >= 4
    assert np.mean(on_hull[np.isfinite(on_hull)] > 1e-3) >= 0.5


def test_parts_cover_volume_ratio_alone_is_the_sampled_calls(bar):
    """samples=0 gives the same volume ratio without the inside test (lesson 11 prints only the ratio)."""
    hull = sim.sim_object("nozzle", mass=0.25, decompose=False)
    mesh = sim.sim_object("nozzle", mass=0.25).mesh
    full, quick = sim.parts_cover(mesh, hull.parts, samples=2000), sim.parts_cover(mesh, hull.parts, samples=0)
    assert quick["volume_ratio"] == full["volume_ratio"] > 1.0 and np.isnan(quick["covered"]) and full["covered"] > 0.99

