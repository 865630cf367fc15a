"""Every benchmark script runs headless in smoke mode and writes its results file."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(p for p in (ROOT / "benchmarks").glob("*.py") if p.name != "common.py")


def test_there_are_benchmarks():
    assert SCRIPTS


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_benchmark_smoke_run(script):
    run = subprocess.run([sys.executable, str(script), "--smoke"], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-2000:]
    result = json.loads((ROOT / "benchmarks" / "results" / f"{script.stem}.smoke.json").read_text())
    assert result["baseline"] and result["machine"]["cpus"] >= 1
