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
