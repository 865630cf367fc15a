"""Shared test settings: a headless matplotlib backend for the test process (not for nbval kernels)."""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
os.environ.setdefault("GRADELIB_FIGURE_DIR", str(ROOT / "build" / "test-figures"))


def rows(result):
    """A check result's rows as ``{label: (status, message)}``."""
    return {label: (status, message) for label, status, message in result.rows}


def failed_with(result, case_label, hint_fragment):
    """True when case ``case_label`` failed (or raised) and its message contains ``hint_fragment``."""
    status, message = rows(result)[case_label]
    return status in ("FAILED", "error") and hint_fragment in message
