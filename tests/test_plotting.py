import numpy as np
import pytest

from gradelib import plotting


def test_save_figure_writes_fixed_size_png(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADELIB_FIGURE_DIR", str(tmp_path))
    fig, ax = plotting.new_figure(width=4.0, height=3.0)
    ax.plot([0, 1], [0, 1])
    path = plotting.save_figure(fig, "demo_plot")
    assert path == tmp_path / "demo_plot.png"
    from PIL import Image

    assert Image.open(path).size == (480, 360)  # 4 x 3 inches at 120 dpi, no tight bbox
    again = plotting.save_figure(fig, "demo_plot")
    assert again.read_bytes() == path.read_bytes()  # no time stamp: reproducible bytes


def test_save_figure_rejects_bad_names():
    fig, _ = plotting.new_figure()
    for bad in ["Has Space", "../escape", "", "UPPER"]:
        with pytest.raises(ValueError, match="name must be a file stem"):
            plotting.save_figure(fig, bad)


def test_default_figure_dir_is_repo_figures(monkeypatch):
    monkeypatch.delenv("GRADELIB_FIGURE_DIR", raising=False)
    assert plotting.figure_dir().name == "figures"
    assert (plotting.figure_dir().parent / "gradelib").is_dir()


# ---------------------------------------------------------------- issue 18: bad input
@pytest.mark.parametrize("kwargs, exc, match", [
    ({"nrows": 0}, ValueError, "nrows must be at least 1"),
    ({"ncols": 2.0}, TypeError, "ncols must be an integer"),
    ({"width": -1.0}, ValueError, "width must be positive"),
    ({"height": np.nan}, ValueError, "height must be finite"),
    ({"width": 1e6}, ValueError, "width must be at most 50"),
])
def test_new_figure_names_the_bad_argument(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        plotting.new_figure(**kwargs)


def test_save_figure_refuses_what_is_not_a_figure(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADELIB_FIGURE_DIR", str(tmp_path))
    with pytest.raises(TypeError, match="fig must be a matplotlib Figure"):
        plotting.save_figure("figure", "demo")
    fig, _ = plotting.new_figure(np.int64(1), 2, width=np.float32(3.0))
    assert tuple(fig.get_size_inches()) == pytest.approx((3.0, plotting.FIGSIZE[1]))
    with pytest.raises(ValueError, match="name must be a file stem"):
        plotting.save_figure(fig, "../escape")


# ---------------------------------------------------------------- issue 28: a kill mid-save leaves no truncated figure
_SAVE_LOOP = """
import numpy as np
from gradelib import plotting
fig, ax = plotting.new_figure(width=8.0, height=6.0)
ax.imshow(np.random.default_rng(0).random((300, 300)))
while True:
    plotting.save_figure(fig, "kill_demo")
    print("saved", flush=True)
"""


def test_a_process_killed_while_saving_figures_leaves_whole_figures_and_a_rerun_succeeds(tmp_path):
    """A real SIGKILL of a process saving one figure in a loop, three times at different moments: the figure on disk
    is always the whole PNG (the bytes of a finished save); what a kill cuts short is only a dot-temporary, which
    gradelib.course's rerun removes."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from PIL import Image

    from gradelib.course import build as course

    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, GRADELIB_FIGURE_DIR=str(tmp_path), MPLBACKEND="Agg")
    path, whole, cut = tmp_path / "kill_demo.png", None, 0
    for delay in (0.0, 0.07, 0.19):
        proc = subprocess.Popen([sys.executable, "-c", _SAVE_LOOP], cwd=root, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            assert proc.stdout.readline() == "saved\n", proc.stderr.read()[-2000:]
            proc.stdout.readline()  # (a figure's first save differs from the next ones: constrained layout settles)
            whole = whole or path.read_bytes()  # a finished second save (the loop renames whole files only)
            time.sleep(delay)
        finally:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        assert path.read_bytes() == whole  # never truncated, never a mix
        with Image.open(path) as im:
            im.verify()
        left = [p.name for p in tmp_path.iterdir() if p != path]
        assert all(n.startswith(".kill_demo.png.tmp-") for n in left), left
        cut += len(left)
        course.remove_stale_temporaries(tmp_path)
        assert [p.name for p in tmp_path.iterdir()] == ["kill_demo.png"]
    assert cut >= 1, "no kill landed inside a save: the test did not test the atomic write"
    # the rerun: a whole figure again, the same bytes
    done = subprocess.run([sys.executable, "-c", _SAVE_LOOP.replace("while True:", "for _ in range(2):")], cwd=root,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and path.read_bytes() == whole, done.stderr[-2000:]
    assert [p.name for p in tmp_path.iterdir()] == ["kill_demo.png"]


def test_save_figure_writes_the_bytes_savefig_writes_and_leaves_no_temporary(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADELIB_FIGURE_DIR", str(tmp_path / "figs"))
    figures = [plotting.new_figure(width=3.0, height=2.0) for _ in range(2)]
    for _, ax in figures:
        ax.plot([0, 1], [1, 0])
    path = plotting.save_figure(figures[0][0], "same_bytes")  # each figure's first save
    figures[1][0].savefig(tmp_path / "direct.png", dpi=120, metadata={"Software": None})
    assert path.read_bytes() == (tmp_path / "direct.png").read_bytes()
    assert [p.name for p in path.parent.iterdir()] == ["same_bytes.png"]


def test_course_colours_survive_colour_vision_deficiencies_and_grey_scale():
    """Issue 30: the default cycle is told apart under protanopia, deuteranopia and tritanopia (CIELAB distance
    >= 15, Machado et al. 2009); grey scale cannot keep six lightnesses apart, so each default line has its own dash."""
    from gradelib import plotting, views3d

    d = plotting.colour_distances(plotting.COURSE_COLOURS)
    assert min(d["normal"], d["protanopia"], d["deuteranopia"], d["tritanopia"]) >= 15
    tab10 = plotting.colour_distances(["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"])
    assert tab10["protanopia"] < 5  # the palette it replaces: red and green merge
    assert len(set(map(str, plotting.COURSE_LINESTYLES))) == len(plotting.COURSE_COLOURS)
    plotting.use_course_style()
    import matplotlib as mpl

    cycle = list(mpl.rcParams["axes.prop_cycle"])
    assert [c["color"] for c in cycle] == list(plotting.COURSE_COLOURS) and len({str(c["linestyle"]) for c in cycle}) == 6
    # the 3-D views: colours drawn together in one view stay apart under every deficiency
    P = views3d.PALETTE
    for group in (("hull", "ball"), ("force", "torque"), ("cone", "inscribed", "circumscribed"), ("cloud", "pair", "chosen", "obstacle")):
        d = plotting.colour_distances([P[g] for g in group])
        assert min(d["protanopia"], d["deuteranopia"], d["tritanopia"]) >= 12, (group, d)
    # identical colours are at distance 0: the check can fail
    assert plotting.colour_distances(["#123456", "#123456"])["normal"] == 0
    import pytest

    with pytest.raises(ValueError, match="colours"):
        plotting.colour_distances(["red", "#000000"])
