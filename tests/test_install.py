"""gradelib installed outside the repository (a wheel, not editable), as on a JupyterHub image.

The wheel is built from this checkout with no network (``pip wheel --no-deps --no-build-isolation``)
and unpacked into a temporary folder that comes first on ``sys.path``; the course environment
provides the dependencies. A fresh interpreter, started in another folder, imports that copy and
must find the data through ``GRADELIB_DATA``, or fail saying how to set it. (This wheel carries no
data; the student wheel of ``python -m gradelib.course.bundle``, which does, is tested in ``tests/course/test_bundle.py``.)
"""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import sys
sys.path.insert(0, {site!r})
import gradelib, gradelib.checks, gradelib.shipped_data as d, gradelib.planning as pl, gradelib.phys101 as ph, gradelib.sim as sim
assert gradelib.__file__.startswith({site!r}), gradelib.__file__
if {with_data}:
    print(len(pl.lab_mesh("pawn").faces), int(d.lab_grasps("nozzle")["results"].sum()), len(ph.load(ph.DEFAULT_DATA)))
    print(sim.scene._committed_parts(pl.lab_mesh("nozzle")) is not None)
else:
    try:
        d.data_file("lab/pawn.ply")
    except FileNotFoundError as exc:
        print("missing:", "GRADELIB_DATA" in str(exc))
"""


@pytest.fixture(scope="module")
def wheel_site(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(out), str(ROOT)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    wheel = next(out.glob("gradelib-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "gradelib/checks/lesson04.py" in names and "gradelib/shipped_data.py" in names
    assert not [n for n in names if n.split("/")[0] in ("instructor", "notebooks", "tests") or "_data/" in n]  # hidden cases, answers
    site = out / "site"
    zipfile.ZipFile(wheel).extractall(site)
    return site


def _probe(site, tmp_path, data):
    env = {k: v for k, v in os.environ.items() if k != "GRADELIB_DATA"}
    if data:
        env["GRADELIB_DATA"] = str(ROOT / "data")
    code = PROBE.format(site=str(site), with_data=bool(data))
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.split()


def test_installed_wheel_reads_the_data_named_by_gradelib_data(wheel_site, tmp_path):
    assert _probe(wheel_site, tmp_path, data=True) == ["12240", "13", "720", "True"]


def test_installed_wheel_without_data_says_how_to_set_it(wheel_site, tmp_path):
    assert _probe(wheel_site, tmp_path, data=False) == ["missing:", "True"]
