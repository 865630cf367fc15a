"""Figure style and saving: every course figure goes through here.

Used by every lesson. ``use_course_style()`` fixes fonts, sizes and colours; ``save_figure``
writes ``figures/<name>.png`` at a fixed size and resolution with no time stamp in the file, so a
rebuilt figure is byte-identical when nothing changed. Nobody edits a figure by hand: change the
code that draws it and rebuild (``make course``).

The output folder is ``figures/`` at the top of the repository, or the folder named by the
environment variable ``GRADELIB_FIGURE_DIR`` (the test suite points it at ``build/``, so tests
never rewrite the committed figures).
"""

from __future__ import annotations

import os
import re
import threading
from pathlib import Path

from .validation import as_count, as_positive

__all__ = ["COURSE_STYLE", "FIGSIZE", "use_course_style", "figure_dir", "save_figure", "new_figure"]

FIGSIZE = (6.4, 4.8)
"""Default figure size in inches (width, height)."""

COURSE_STYLE = {
    "figure.figsize": FIGSIZE,
    "figure.dpi": 100,
    "savefig.dpi": 120,
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 9,
    "lines.linewidth": 1.6,
    "axes.prop_cycle": None,  # filled in by use_course_style (matplotlib's cycler)
}


def use_course_style() -> None:
    """Apply the course style to matplotlib's global settings (idempotent)."""
    import matplotlib as mpl
    from cycler import cycler

    style = dict(COURSE_STYLE)
    style["axes.prop_cycle"] = cycler(color=["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"])
    mpl.rcParams.update(style)


def figure_dir() -> Path:
    """Folder that :func:`save_figure` writes to (created when missing)."""
    env = os.environ.get("GRADELIB_FIGURE_DIR")
    path = Path(env) if env else Path(__file__).resolve().parents[1] / "figures"
    path.mkdir(parents=True, exist_ok=True)
    return path


def new_figure(nrows: int = 1, ncols: int = 1, width: float | None = None, height: float | None = None, **kwargs):
    """``plt.subplots`` in the course style; width and height in inches default to FIGSIZE.

    ``nrows``, ``ncols`` are counts from 1 to 20; ``width``, ``height`` positive (inches, at most 50).
    """
    import matplotlib.pyplot as plt

    nrows, ncols = as_count(nrows, "nrows", minimum=1, maximum=20), as_count(ncols, "ncols", minimum=1, maximum=20)
    width = FIGSIZE[0] if width is None else as_positive(width, "width", maximum=50.0)
    height = FIGSIZE[1] if height is None else as_positive(height, "height", maximum=50.0)
    use_course_style()
    size = (width, height)
    kwargs.setdefault("layout", "constrained")
    return plt.subplots(nrows, ncols, figsize=size, **kwargs)


def save_figure(fig, name: str) -> Path:
    """Save ``fig`` as ``<figure_dir>/<name>.png`` and return the path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        File stem: lower-case letters, digits, ``_`` and ``-`` only (for example
        ``"02_triangle_subsets"``; lessons prefix their number).
    """
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise TypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    if not isinstance(name, str) or not re.fullmatch(r"[a-z0-9_\-]+", name):
        raise ValueError(f"name must be a file stem of lower-case letters, digits, '_' or '-', got {name!r}")
    path = figure_dir() / f"{name}.png"
    # atomic: a temporary file in the same folder, fsynced, renamed over the figure, so a killed lesson or build
    # leaves the old figure or the whole new one, never a truncated PNG (gradelib.course removes stale temporaries)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{threading.get_ident()}")
    try:
        with open(tmp, "wb") as fh:
            fig.savefig(fh, format="png", dpi=120, metadata={"Software": None})  # fixed size: no tight bbox
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
