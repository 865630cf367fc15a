"""Shared helpers of the benchmark scripts: timing and writing results to benchmarks/results/."""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def per_call_seconds(fn, items) -> float:
    """Mean wall time of ``fn(item)`` over ``items`` (seconds per call)."""
    start = time.perf_counter()
    for item in items:
        fn(item)
    return (time.perf_counter() - start) / max(len(items), 1)


def write_results(name: str, payload: dict, smoke: bool, markdown: str) -> Path:
    """Write ``<name>.json`` and ``<name>.md`` (``<name>.smoke.*`` for smoke runs, not committed)."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    stem = f"{name}.smoke" if smoke else name
    payload = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "processor": platform.machine()}, **payload}
    (RESULTS / f"{stem}.json").write_text(json.dumps(payload, indent=2) + "\n")
    (RESULTS / f"{stem}.md").write_text(markdown)
    return RESULTS / f"{stem}.json"
