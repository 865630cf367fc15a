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
