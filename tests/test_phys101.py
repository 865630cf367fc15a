"""gradelib.phys101: the real layout loader on fixtures, the synthetic generator, real labels."""

import numpy as np
import pytest
from PIL import Image

from gradelib.shipped_data import data_file
from gradelib import phys101

LOG = data_file("phys101_ramp_accelerations.log")


def make_layout(root, clips, corrupt=None, missing=None):
    lines = []
    (root / "frames").mkdir(parents=True)
    for clip, accel in clips:
        lines.append(f"{clip}\t{accel}")
        target = root / phys101.frame_path(clip)
        if clip == missing:
            continue
        if clip == corrupt:
            target.write_bytes(b"not a jpeg")
        else:
            Image.fromarray(np.full((90, 120, 3), 100, np.uint8)).save(target)
    (root / "accelerations.log").write_text("\n".join(lines) + "\n")


CLIPS = [
    ("phys101/scenarios/ramp/foam_01/10_01/01/Camera_1.mp4", 0.0),
    ("phys101/scenarios/ramp/foam_01/20_01/01/Camera_1.mp4", 4.5),
    ("phys101/scenarios/ramp/m_coin_02/20_01/03/Camera_1.mp4", 7.25),
    ("phys101/scenarios/ramp/m_coin_02/20_02/01/Camera_1.mp4", 6.0),
]


def test_parse_and_frame_path():
    f = phys101.parse_clip_path(CLIPS[2][0])
    assert f == {"object": "m_coin_02", "material": "m_coin", "angle": 20, "surface": 1, "trial": 3}
    assert phys101.frame_path(CLIPS[0][0]) == "frames/phys101-scenarios-ramp-foam_01-10_01-01-Camera_1.jpg"
    with pytest.raises(ValueError, match="path must look like"):
        phys101.parse_clip_path("ramp/foam_01/x.mp4")
    with pytest.raises(ValueError, match="unknown material 'glass'"):
        phys101.parse_clip_path("phys101/scenarios/ramp/glass_01/10_01/01/Camera_1.mp4")


def test_load_course_layout_on_fixture(tmp_path):
    make_layout(tmp_path, CLIPS)
    data = phys101.load_course_layout(tmp_path, surface=1, size=32)
    assert len(data) == 3 and data.images.shape == (3, 32, 32, 3) and data.units == "pixels/frame^2"
    np.testing.assert_allclose(np.rad2deg(data.theta), [10, 20, 20], atol=1e-5)
    np.testing.assert_allclose(data.accel, [0.0, 4.5, 7.25])
    assert [phys101.MATERIALS[m] for m in data.material] == ["foam", "foam", "m_coin"]
    assert len(phys101.load_course_layout(tmp_path, surface=2, size=32)) == 1


def test_loader_errors_name_the_file(tmp_path):
    make_layout(tmp_path / "a", CLIPS, missing=CLIPS[1][0])
    with pytest.raises(FileNotFoundError, match="foam_01-20_01-01-Camera_1.jpg"):
        phys101.load_course_layout(tmp_path / "a")
    make_layout(tmp_path / "b", CLIPS, corrupt=CLIPS[0][0])
    with pytest.raises(ValueError, match="corrupt image file .*foam_01-10_01-01"):
        phys101.load_course_layout(tmp_path / "b")
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "accelerations.log").write_text(CLIPS[0][0] + "\tfast\n")
    with pytest.raises(ValueError, match="accelerations.log, line 1"):
        phys101.load_course_layout(tmp_path / "c")
    with pytest.raises(FileNotFoundError, match="accelerations log not found"):
        phys101.load_course_layout(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="surface must be 1 or 2"):
        phys101.load_course_layout(tmp_path / "a", surface=3)


def test_generator_is_reproducible_and_matches_committed_data():
    a = phys101.generate_synthetic(seed=0, objects_per_material=1, trials=1)
    b = phys101.generate_synthetic(seed=0, objects_per_material=1, trials=1)
    c = phys101.generate_synthetic(seed=5, objects_per_material=1, trials=1)
    np.testing.assert_array_equal(a.images, b.images)
    np.testing.assert_array_equal(a.accel, b.accel)
    assert not np.array_equal(a.images, c.images)
    committed, held = phys101.default_datasets()
    fresh = phys101.generate_synthetic(seed=0)
    np.testing.assert_array_equal(committed.images, fresh.images)
    np.testing.assert_array_equal(committed.accel, fresh.accel)
    assert len(held) == 120 and set(held.angle_deg()) == {30}


def test_synthetic_labels_follow_the_law():
    d = phys101.generate_synthetic(seed=3, objects_per_material=1, trials=3, noise=0.0)
    mu = d.info["mu"][d.material]
    expected = 9.81 * np.maximum(0, np.sin(d.theta) - mu * np.cos(d.theta))
    np.testing.assert_allclose(d.accel, expected, atol=1e-5)
    assert np.all(d.info["mu"] < np.tan(np.deg2rad(20)))  # every material slides at 20 degrees
    assert 0 < np.mean(d.accel[d.angle_deg() == 10] > 0) < 1
    noisy = phys101.generate_synthetic(seed=3, objects_per_material=1, trials=3, noise=0.1)
    assert np.all(noisy.accel[expected == 0] == 0)  # zero exactly when the object does not slide
    resid = (noisy.accel - expected)[expected > 0]
    assert 0.05 < resid.std() < 0.15


def test_floors_and_split():
    data, _ = phys101.default_datasets()
    train, val = phys101.homework_split(data)
    assert len(val) == 128 and len(train) + len(val) == len(data)
    assert phys101.noise_floor(val, 0.1) == pytest.approx(0.1 * np.sqrt(32 * np.mean(val.accel != 0)))
    with pytest.raises(ValueError, match="by must be one of"):
        phys101.constant_predictions(train, val, "colour")


def test_linear_predictions_match_polyfit_and_the_two_angle_closed_form():
    data, held = phys101.default_datasets()
    train, _ = phys101.homework_split(data)
    lin = phys101.linear_predictions(train, held, "material")
    assert lin.shape == (len(held),) and np.all(held.angle_deg() == 30)
    for m in range(15):
        sel, on = train.material == m, held.material == m
        beta, alpha = np.polyfit(train.theta[sel], train.accel[sel], 1)  # numpy's least-squares line
        np.testing.assert_allclose(lin[on], alpha + beta * held.theta[on], rtol=1e-9, atol=1e-9)
        # two angles: the line through the per-angle means, at 30 = 20 + (20 - 10): 2 mean_20 - mean_10
        m10, m20 = (train.accel[sel & (train.angle_deg() == a)].mean() for a in (10, 20))
        np.testing.assert_allclose(lin[on], 2 * m20 - m10, rtol=1e-4)
    # a line per material misses the law's curvature and kink: far from the truth at 30 degrees, and the same
    # line fitted in degrees instead of radians predicts the same
    assert 3.5 < phys101.expected_batch_l2(held.accel, lin) < 4.5
    by_angle = phys101.linear_predictions(train, held, "angle")
    beta, alpha = np.polyfit(train.angle_deg(), train.accel, 1)
    np.testing.assert_allclose(by_angle, alpha + beta * 30.0, rtol=1e-6)  # theta is stored in float32
    # a group seen at one angle only falls back to the line over all clips
    one = train.subset(np.flatnonzero(~((train.material == 0) & (train.angle_deg() == 10))))
    np.testing.assert_allclose(phys101.linear_predictions(one, held, "material")[held.material == 0],
                               phys101.linear_predictions(one, held, "angle")[held.material == 0])


def test_real_labels_reproduce_the_documented_floors():
    d = phys101.real_label_dataset(LOG, surface=1)
    assert len(d) == 895 and d.units == "pixels/frame^2"
    floors = phys101.constant_floors(d, d)
    assert floors["angle"] == pytest.approx(3.73, abs=0.01)
    assert floors["material"] == pytest.approx(1.67, abs=0.01)
    assert floors["object"] == pytest.approx(1.08, abs=0.01)
    # a second computation, from the raw log: sqrt(32 x pooled within-group variance), groups by angle
    pairs = [(phys101.parse_clip_path(c), a) for c, a in phys101.read_accelerations_log(LOG)]
    pairs = [(f, a) for f, a in pairs if f["surface"] == 1]
    for key, by in ((lambda f: f["angle"], "angle"), (lambda f: (f["angle"], f["object"]), "object")):
        groups = {}
        for f, a in pairs:
            groups.setdefault(key(f), []).append(a)
        within = sum(np.sum((np.array(v) - np.mean(v)) ** 2) for v in groups.values()) / len(pairs)
        assert floors[by] == pytest.approx(np.sqrt(32 * within), rel=1e-5)
    assert floors["angle"] < 5  # the homework's target, met by a constant per angle (pixels/frame^2)
    train, val = phys101.homework_split(d)
    held_out = phys101.constant_floors(train, val)
    assert held_out["angle"] < 5 and held_out["object"] > floors["object"]
    with pytest.raises(ValueError, match="batch_size"):
        phys101.constant_floors(d, d, batch_size=0)


def test_default_data_comes_from_the_data_folder_and_missing_data_says_how_to_set_it(tmp_path, monkeypatch):
    from gradelib import shipped_data

    assert phys101.DEFAULT_DATA == shipped_data.data_dir() / "phys101_synthetic.npz"
    assert phys101.DEFAULT_DATA.is_file()
    with pytest.raises(FileNotFoundError, match="GRADELIB_DATA") as err:
        phys101.load(tmp_path / "none.npz")
    assert "none.npz" in str(err.value)
    monkeypatch.setenv("GRADELIB_DATA", str(tmp_path))  # looked up at call time
    with pytest.raises(FileNotFoundError, match=str(tmp_path)):
        phys101.load()
    small = phys101.generate_synthetic(seed=2, objects_per_material=1, trials=1, angles=(20,), size=16)
    phys101.save(small, tmp_path / "phys101_synthetic.npz")
    assert np.array_equal(phys101.load().accel, small.accel)


def test_fit_law_recovers_g_and_mu_of_noise_free_data():
    d = phys101.generate_synthetic(seed=3, objects_per_material=1, trials=2, noise=0.0, size=8)
    fit = phys101.fit_law(d, "material")
    assert fit["g"] == pytest.approx(9.81, abs=2e-4)
    assert np.all(fit["identified"]) and np.allclose(fit["mu"], d.info["mu"], atol=1e-4)
    assert fit["sse"] < 1e-6
    # an object that never slides: mu only bounded below, by the largest tan(theta)
    held = d.subset(np.flatnonzero(d.material == int(np.argmax(d.info["mu"]))))
    held.accel = np.zeros_like(held.accel)
    one = phys101.fit_law(held, "object", g_range=(5, 15))
    assert not one["identified"][0] and one["mu"][0] == pytest.approx(np.tan(np.deg2rad(20)), abs=1e-6)
    with pytest.raises(ValueError, match="by"):
        phys101.fit_law(d, "angle")
    with pytest.raises(ValueError, match="g_range"):
        phys101.fit_law(d, "object", g_range=(3, 1))


def test_best_mu_matches_a_brute_force_search():
    rng = np.random.default_rng(4)
    th = np.deg2rad(rng.choice([10.0, 20.0, 30.0], 9))
    y = np.maximum(0, 7.0 * (np.sin(th) - 0.2 * np.cos(th)) + rng.normal(0, 0.3, 9))
    g = np.array([4.0, 7.0, 11.0])
    mu, cost = phys101._best_mu(g, np.sin(th), np.cos(th), y)
    grid = np.linspace(-1, 1.5, 250001)
    for k, gk in enumerate(g):
        brute = ((y[None] - gk * np.maximum(0, np.sin(th)[None] - grid[:, None] * np.cos(th)[None])) ** 2).sum(axis=1)
        assert cost[k] == pytest.approx(brute.min(), abs=1e-6)
        assert mu[k] == pytest.approx(grid[np.argmin(brute)], abs=1e-4)


def test_expected_batch_l2_is_the_floors_measure():
    d = phys101.real_label_dataset(LOG, surface=1, size=8)
    train, val = phys101.homework_split(d)
    for by in ("angle", "material", "object"):
        pred = phys101.constant_predictions(train, val, by)
        assert phys101.expected_batch_l2(val.accel, pred) == pytest.approx(phys101.constant_floors(train, val)[by])
    assert phys101.expected_batch_l2([3.0, 0.0], [0.0, 4.0], batch_size=2) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="same"):
        phys101.expected_batch_l2([1.0], [1.0, 2.0])


# ---------------------------------------------------------------- bad input (issue 18)
def test_parse_clip_path_refuses_what_is_not_a_string():
    for bad in (123, None, 2.5, b"phys101/scenarios/ramp/foam_01/10_01/01/Camera_1.mp4"):
        with pytest.raises(TypeError, match="path must be a string"):
            phys101.parse_clip_path(bad)
    with pytest.raises(TypeError, match="clip must be a string"):
        phys101.frame_path(None)


def test_a_log_in_another_encoding_names_the_file_and_line(tmp_path):
    good = f"{CLIPS[0][0]}\t0.0\n{CLIPS[1][0]}\t4.5\n"
    utf16 = tmp_path / "utf16.log"
    utf16.write_bytes(good.encode("utf-16"))  # a byte-order mark, then two bytes per character
    with pytest.raises(ValueError, match=r"utf16\.log, line 1: not UTF-8 text"):
        phys101.read_accelerations_log(utf16)
    latin1 = tmp_path / "latin1.log"
    latin1.write_bytes((good + "phys101/scenarios/ramp/foam_01/10_01/02/Camera_1.mp4\t1.0 caf\xe9\n").encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin1\.log, line 3: not UTF-8 text"):  # the third line holds the byte 0xe9
        phys101.read_accelerations_log(latin1)
    bom = tmp_path / "bom.log"
    bom.write_bytes(good.encode("utf-8-sig"))  # UTF-8 with a byte-order mark is UTF-8: read as such
    assert phys101.read_accelerations_log(bom) == [(CLIPS[0][0], 0.0), (CLIPS[1][0], 4.5)]
    empty = tmp_path / "empty.log"
    empty.write_bytes(b"\n\n")
    with pytest.raises(ValueError, match=r"empty\.log: no '<clip path>"):
        phys101.read_accelerations_log(empty)
    with pytest.raises(TypeError, match="path must be a file path"):
        phys101.read_accelerations_log(None)
    with pytest.raises(ValueError, match=r"utf16\.log, line 1"):  # the loaders built on it say the same
        phys101.real_label_dataset(utf16)


def test_truncated_or_keyless_npz_names_the_file_and_the_key(tmp_path):
    small = phys101.generate_synthetic(seed=2, objects_per_material=1, trials=1, angles=(20,), size=8)
    good = tmp_path / "good.npz"
    phys101.save(small, good)
    np.testing.assert_array_equal(phys101.load(good).accel, small.accel)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ValueError, match=r"truncated\.npz: not a readable \.npz dataset"):
        phys101.load(truncated)
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"\x00\xff not a real file \x80")
    with pytest.raises(ValueError, match=r"garbage\.npz: not a readable"):
        phys101.load(garbage)
    keyless = tmp_path / "keyless.npz"
    with np.load(good) as z:
        np.savez(keyless, **{k: z[k] for k in z.files if k not in ("accel", "units")})
    with pytest.raises(ValueError, match=r"keyless\.npz: missing key\(s\) accel, units"):
        phys101.load(keyless)
    ragged = tmp_path / "ragged.npz"
    with np.load(good) as z:
        np.savez(ragged, **{k: (z[k][:-1] if k == "accel" else z[k]) for k in z.files})
    with pytest.raises(ValueError, match=r"ragged\.npz: not a dataset written by phys101.save .*same length"):
        phys101.load(ragged)


def test_public_functions_name_their_bad_arguments():
    data, _ = phys101.default_datasets()
    small = data.subset(np.arange(40))
    cases = [
        (lambda: phys101.generate_synthetic(seed=-1), ValueError, "seed"),
        (lambda: phys101.generate_synthetic(trials=2.5), TypeError, "trials"),
        (lambda: phys101.generate_synthetic(angles=(10, 95)), ValueError, "angles"),
        (lambda: phys101.generate_synthetic(noise=-0.1), ValueError, "noise"),
        (lambda: phys101.generate_synthetic(g=np.nan), ValueError, "g"),
        (lambda: phys101.generate_synthetic(objects_per_material=10**6), ValueError, "objects_per_material"),
        (lambda: phys101.homework_split("data"), TypeError, "data"),
        (lambda: phys101.homework_split(small, batch_size=0), ValueError, "batch_size"),
        (lambda: phys101.constant_predictions(small, None), TypeError, "target"),
        (lambda: phys101.constant_predictions(small, small, by=3), TypeError, "by"),
        (lambda: phys101.linear_predictions(small, None), TypeError, "target"),
        (lambda: phys101.linear_predictions(small, small, by="colour"), ValueError, "by"),
        (lambda: phys101.linear_predictions(small.subset(np.flatnonzero(small.angle_deg() == 20)), small), ValueError, "train"),
        (lambda: phys101.noise_floor(small, -1.0), ValueError, "sigma"),
        (lambda: phys101.noise_floor(small, 0.1, batch_size=True), TypeError, "batch_size"),
        (lambda: phys101.constant_floors(small, small.subset(np.arange(0))), ValueError, "target"),
        (lambda: phys101.render_scene(np.pi, 0, 0, np.random.default_rng(0)), ValueError, "theta"),
        (lambda: phys101.render_scene(0.3, 15, 0, np.random.default_rng(0)), ValueError, "material"),
        (lambda: phys101.render_scene(0.3, 0, 0, 7), TypeError, "rng"),
        (lambda: phys101.load_course_layout(None), TypeError, "root"),
        (lambda: phys101.real_label_dataset(LOG, surface=3), ValueError, "surface"),
        (lambda: phys101.expected_batch_l2([1.0, np.inf], [1.0, 2.0]), ValueError, "y"),
        (lambda: phys101.fit_law(small, "object", g_range=(1.0,)), ValueError, "g_range"),
        (lambda: phys101.RampData(small.images, small.theta, small.accel[:-1], small.material, small.object, small.trial),
         ValueError, "same length"),
        (lambda: phys101.RampData(small.images, small.theta, small.accel, small.material.astype(float), small.object, small.trial),
         TypeError, "material"),
    ]
    for call, kind, name in cases:
        with pytest.raises(kind, match=rf"\b{name}\b"):
            call()
