"""Shared test settings: a headless matplotlib backend for the test process (not for nbval kernels)."""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
os.environ.setdefault("GRADELIB_FIGURE_DIR", str(ROOT / "build" / "test-figures"))
