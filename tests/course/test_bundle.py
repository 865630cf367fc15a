"""The student bundle (``python -m gradelib.course.bundle``), installed the way a student installs it.

The bundle is built from a student directory made here for lesson 01 alone (nbgrader's release of
one small lesson), its wheel installed with ``pip install --no-deps --no-index --target`` (no
network; numpy and the rest come from the course environment), and a fresh interpreter started
outside the repository with ``GRADELIB_DATA`` unset and the checkout's editable install switched
off (so nothing can fall back to the repository's ``gradelib/`` or ``data/``) imports every module
of the wheel, reads the data the wheel carries and runs a check on its visible cases.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from gradelib.course import assignments, bundle

ROOT = Path(__file__).resolve().parents[2]
LESSON = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"
TOOLING = sorted(["course"] + [f"course.{p.stem}" for p in (ROOT / "gradelib" / "course").glob("*.py") if p.stem != "__init__"])

PROBE = r"""
import importlib, json, os, sys
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in getattr(f, "__module__", "").lower()]
import numpy as np
import gradelib
from gradelib import checks, shipped_data, geometry, planning, phys101

site = os.path.realpath(sys.argv[1])
modules = sorted(os.path.relpath(os.path.join(d, f), site)[:-3].replace(os.sep, ".").removesuffix(".__init__")
                 for d, _, files in os.walk(os.path.join(site, "gradelib")) for f in files
                 if f.endswith(".py") and f != "__main__.py")  # a package's command line runs when imported
for name in modules:
    importlib.import_module(name)
tooling = []
for name in json.loads(sys.argv[2]):
    try:
        importlib.import_module("gradelib." + name)
        tooling.append(name)
    except ModuleNotFoundError:
        pass

def my_wrench(f, p):
    f, p = np.asarray(f, float), np.asarray(p, float)
    if f.size == 2:
        return np.r_[f, p[0] * f[1] - p[1] * f[0]]
    return np.r_[f, np.cross(p, f)]

mine, reference = checks.check_wrench(my_wrench), checks.check_wrench(geometry.wrench)
print(json.dumps({
    "file": os.path.realpath(gradelib.__file__), "data": str(shipped_data.data_dir()), "modules": len(modules), "tooling": tooling,
    "nozzle": int(shipped_data.lab_grasps("nozzle")["results"].sum()), "pawn": len(planning.lab_mesh("pawn").faces),
    "phys101": len(phys101.load(phys101.DEFAULT_DATA)),
    "mine": [mine.score, mine.total], "labels": [label for label, _, _ in mine.rows],
    "reference": [reference.score, reference.total], "reference_report": repr(reference),
}))
"""


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bundle")
    assignments.release([LESSON], root=tmp / "nbgrader", student_dir=tmp / "student")
    out = bundle.bundle(tmp / "student", tmp / "student-bundle", verify=False)  # the test below imports it itself
    return out


@pytest.fixture(scope="module")
def installed(built, tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    wheel = next(built.glob("gradelib-*-py3-none-any.whl"))
    done = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "--disable-pip-version-check", "-q",
                           "--target", str(site), str(wheel)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return site


def test_bundle_holds_the_lessons_the_wheel_and_a_readme(built):
    assert sorted(p.name for p in built.iterdir()) == ["README.txt", "gradelib-0.1.0-py3-none-any.whl", "lessons"]
    assert [p.name for p in (built / "lessons").iterdir()] == [LESSON.name]
    readme = (built / "README.txt").read_text()
    assert 'pip install "./gradelib-0.1.0-py3-none-any.whl[all]"' in readme and "jupyter lab lessons/" in readme
    assert "this exercise asks you to write it yourself" in readme and "GRADELIB_DATA" not in readme.replace("no environment variable", "")


def test_wheel_holds_no_tooling_answers_or_hidden_cases(built):
    wheel = next(built.glob("gradelib-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "gradelib/checks/lesson01.py" in names and "gradelib/shipped_data.py" in names
    assert len(TOOLING) >= 8 and set(TOOLING) <= set(bundle.left_out())  # the whole course package, and whatever imports it
    assert not [n for n in names if n.startswith("gradelib/course/")]
    assert not [n for n in names if n.split("/")[0] in ("instructor", "notebooks", "tests") or n.endswith(".ipynb")
                or "starter_answers" in n or "_sealed" in n]
    shipped = sorted(p.relative_to(ROOT / "data").as_posix() for p in (ROOT / "data").rglob("*") if p.is_file())
    assert shipped and all(f"gradelib/_data/{name}" in names for name in shipped)
    # hidden cases: the instructor's tables and every case id they define, in no file of the wheel or the lessons
    ids = {m.split("{")[0] for p in (ROOT / "instructor" / "hidden").glob("lesson*.py")
           for m in re.findall(r'Case\(\s*f?"([^"]+)"', p.read_text())}
    assert len(ids) > 20 and "wrench/planar-random" in ids
    z = zipfile.ZipFile(wheel)
    texts = [z.read(n).decode("utf-8", "replace") for n in names if not n.startswith("gradelib/_data/")]
    texts += [p.read_text() for p in (built / "lessons").iterdir()]
    assert not [i for i in ids if any(i in t for t in texts)]
    assert not any(re.search(r"^HIDDEN\s*=", t, re.M) or "BEGIN HIDDEN TESTS" in t for t in texts)
    assert bundle.problems(wheel, list((built / "lessons").iterdir()), verify=False) == []


def test_installed_wheel_works_outside_the_repository_without_gradelib_data(installed, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("GRADELIB_DATA", "PYTHONPATH")}
    env["PYTHONPATH"] = str(installed)
    tooling = sorted(set(TOOLING) | set(bundle.left_out()))
    done = subprocess.run([sys.executable, "-c", PROBE, str(installed), json.dumps(tooling)], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    found = json.loads(done.stdout.strip().splitlines()[-1])
    site = os.path.realpath(installed)
    assert found["file"] == os.path.join(site, "gradelib", "__init__.py")
    assert found["data"] == os.path.join(site, "gradelib", "_data")
    assert found["modules"] >= 30 and found["tooling"] == []
    assert (found["nozzle"], found["pawn"], found["phys101"]) == (13, 12240, 720)
    assert found["mine"] == [3, 3] and not any("hidden" in label for label in found["labels"])
    assert found["reference"] == [0, 3] and "this exercise asks you to write it yourself" in found["reference_report"]


def test_problems_names_what_a_student_must_not_get(built, tmp_path):
    """A wheel doctored to hold a tooling module, an answer file and a hidden case id is refused, each named."""
    wheel = next(built.glob("gradelib-*.whl"))
    doctored = tmp_path / wheel.name
    with zipfile.ZipFile(wheel) as src, zipfile.ZipFile(doctored, "w") as dst:
        for item in src.infolist():
            if item.filename != "gradelib/_data/lab/pawn.ply":
                dst.writestr(item, src.read(item))
        dst.writestr("gradelib/course/build.py", "")
        dst.writestr("tests/starter_answers.py", "")
        dst.writestr("gradelib/checks/extra.py", 'Case("wrench/planar-random", "", (), "")')
    found = bundle.problems(doctored, verify=False)
    assert any("gradelib/course/build.py" in p for p in found) and any("starter_answers" in p for p in found)
    assert any("wrench/planar-random" in p for p in found) and any("data/lab/pawn.ply" in p for p in found)


def test_bundle_without_student_copies_says_how_to_make_them(tmp_path):
    with pytest.raises(bundle.BundleError, match="make student"):
        bundle.bundle(tmp_path / "nothing", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_lesson_importing_course_tooling_stops_the_bundle(tmp_path, monkeypatch):
    """What a lesson imports must be in the wheel: a lesson naming a left-out module is refused, naming both."""
    assert not set(bundle.lesson_modules()) & set(bundle.left_out())
    monkeypatch.setattr(bundle, "lesson_modules", lambda: {"course.markers": ["00_course_map"], "geometry": ["01_wrenches"]})
    with pytest.raises(bundle.BundleError, match=r"course.markers.*00_course_map"):
        bundle.stage_package(tmp_path / "stage", "")
