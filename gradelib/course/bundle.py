"""The student bundle: the lessons, a gradelib wheel carrying the data, and a README: what a student installs.

``python -m gradelib.course.bundle [--student-dir build/student] [--out build/student-bundle]`` (run by
``make student`` after the student copies) writes:

* ``lessons/``: the student copies of ``build/student/*.ipynb`` (``python -m gradelib.course.assignments
  release`` makes them; without them the bundle is refused, saying so);
* ``gradelib-<version>-py3-none-any.whl``: the package built from a staged copy of ``gradelib/``
  that leaves out the course tooling (:data:`TOOLING`: nbgrader release and grading, the trusted
  scorer and its runner, the site build, this module) and carries ``data/`` as package data in
  ``gradelib/_data/`` (:func:`gradelib.shipped_data.data_dir` finds it, so no ``GRADELIB_DATA``). It
  never holds ``instructor/`` (hidden cases), ``notebooks/`` (worked answers) or ``tests/``
  (``tests/starter_answers.py``); it still holds the teaching modules' source, which a student may
  read (lesson 00's honour code);
* ``README.txt``: how a student installs it and the honour code.

The wheel is built with ``pip wheel --no-deps --no-build-isolation`` (no network: setuptools comes
from the running environment), then checked (:func:`problems`): no tooling module, instructor file,
notebook or answer file, none of the ids of ``instructor/hidden/``'s cases in any file of the wheel
or the lessons, every data file present, and, unless ``verify=False``, every module of the wheel
imported from an unpacked copy outside the repository with ``GRADELIB_DATA`` unset (the
checkout's editable install switched off), reading the lab data. A failed check removes nothing
already built and raises :class:`BundleError` naming what is wrong. The folder is written next to
its final place and renamed into it, so a killed run leaves the previous bundle whole.
"""

from __future__ import annotations

import argparse
import ast
import functools
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
STUDENT_DIR = BUILD / "student"
BUNDLE_DIR = BUILD / "student-bundle"

__all__ = ["TOOLING", "BundleError", "left_out", "lesson_modules", "hidden_case_ids", "problems", "stage_package", "build_wheel",
           "bundle"]

TOOLING = ("course",)
"""Packages of ``gradelib`` left out of the student wheel (``gradelib.course``: building, release, grading, this
module), and with them every module that imports one (:func:`left_out`); no lesson may import any of them."""

EXTRAS_LEFT_OUT = ("course",)
"""Optional dependencies of the repository's ``pyproject.toml`` the student wheel does not offer."""

STUDENT_EXTRAS = {"lab": ["jupyterlab>=4", "ipykernel>=6"]}
"""Extras the student wheel adds: what opening the lessons needs."""

README = """\
Robot grasping and manipulation: the student bundle
===================================================

This folder holds:

  lessons/                            the lessons, with the exercises left for you
  {wheel:<35} gradelib, the course's Python package, with its data

Install (Python {python}, in a virtual environment of your own):

  python -m venv grasping && . grasping/bin/activate
  pip install "./{wheel}[all]"

"[all]" brings everything a lesson imports (MuJoCo, TensorFlow, trimesh, Dask, ipywidgets) and
JupyterLab; "[lab,widgets]" is enough for lessons 01-04 (the extras: {extras}).
The data ships inside the package: no environment variable is needed.

Work:

  jupyter lab lessons/

Open a lesson, work top to bottom, and run the check cell under each exercise: it prints one row per
case (passed, FAILED with a hint, or not attempted) and a score. Those are the visible cases; the
graded score is computed by the instructor's grader, on hidden cases too, outside your kernel.
Self-check quizzes count for no points.

Honour code. The installed gradelib contains the course's own implementations; you may read them
to learn. An exercise answer that calls the course's own implementation of what the exercise asks
scores zero ("this exercise asks you to write it yourself").
"""

_CASE_ID = re.compile(r"""Case\(\s*f?(["'])(.+?)\1""")


class BundleError(RuntimeError):
    """The bundle cannot be built, or what was built holds something a student must not get."""


def _imports(path: Path, package: str) -> set:
    """The ``gradelib`` modules ``path`` (a module of ``package``) imports, anywhere in it, as ``"checks.lesson01"``."""
    found = set()
    here = package.split(".")[1:]  # gradelib.checks -> ["checks"]
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0 and (node.module or "").split(".")[0] != "gradelib":
                continue
            if node.level == 0:
                base = node.module.split(".")[1:]
            else:  # "from ..x import y" in gradelib.checks: x; "from . import y": the package itself
                base = here[:len(here) - node.level + 1] + (node.module.split(".") if node.module else [])
            found |= {".".join(base + [a.name]) for a in node.names} | ({".".join(base)} if base else set())
        elif isinstance(node, ast.Import):
            found |= {".".join(a.name.split(".")[1:]) for a in node.names if a.name.startswith("gradelib.")}
    return found


def _modules() -> dict:
    """``{"sim": path, "checks.lesson01": path, ...}``: the modules of the packages ``pyproject.toml`` lists."""
    packages = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    out = {}
    for package in packages:
        for path in sorted(ROOT.joinpath(*package.split(".")).glob("*.py")):
            name = ".".join(package.split(".")[1:] + ([] if path.stem == "__init__" else [path.stem]))
            out[name] = (package, path)
    return out


def left_out() -> list[str]:
    """The modules the student wheel leaves out: :data:`TOOLING` and, until nothing changes, every module
    importing one of those (static imports, module level or inside functions)."""
    modules = _modules()
    return list(_left_out(tuple((name, package, str(path), path.stat().st_mtime_ns) for name, (package, path) in modules.items())))


@functools.lru_cache(maxsize=8)
def _left_out(modules: tuple) -> tuple:
    imports = {name: _imports(Path(path), package) for name, package, path, _ in modules}
    out = {name for name in imports if name.split(".")[0] in TOOLING}
    while True:
        more = {name for name, used in imports.items() if name not in out and used & out}
        if not more:
            return tuple(sorted(out))
        out |= more


_LESSON_IMPORT = re.compile(r"\bgradelib\.([a-z_][a-z0-9_.]*)|\bfrom gradelib import ([\w ,()]+)")


def lesson_modules(folder: Path = ROOT / "notebooks") -> dict:
    """``{module: [lesson, ...]}``: the ``gradelib`` modules each lesson's code cells name."""
    out: dict = {}
    for path in sorted(Path(folder).glob("[0-9][0-9]_*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] != "code":
                continue
            source = "".join(cell["source"])
            names = set()
            for dotted, listed in _LESSON_IMPORT.findall(source):
                names |= {dotted} if dotted else {n.strip() for n in listed.strip("()").split(",") if n.strip()}
            names |= {m for m in re.findall(r'"([a-z_]+)"', source) if "import_module" in source}  # lesson 00's loop
            for name in names:
                out.setdefault(name, []).append(path.stem)
    return out


def hidden_case_ids(folder: Path = ROOT / "instructor" / "hidden") -> list[str]:
    """The ids of the hidden cases in ``folder``'s ``lesson*.py`` (an f-string id: its text before ``{``)."""
    ids = set()
    for path in sorted(Path(folder).glob("lesson*.py")):
        for _, text in _CASE_ID.findall(path.read_text()):
            text = text.split("{", 1)[0]
            if len(text) >= 4:
                ids.add(text)
    return sorted(ids)


def _toml(value) -> str:
    """A TOML value for strings, lists of strings and tables of those (JSON's string syntax is TOML's)."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in value.items()) + "}"
    return json.dumps(value)


def _extras(project: dict) -> dict:
    """The student wheel's extras: the repository's, less :data:`EXTRAS_LEFT_OUT`, plus :data:`STUDENT_EXTRAS`;
    ``all`` is every other one."""
    extras = {k: v for k, v in project.get("optional-dependencies", {}).items() if k not in EXTRAS_LEFT_OUT and k != "all"}
    extras.update(STUDENT_EXTRAS)
    extras["all"] = [f"gradelib[{','.join(extras)}]"]
    return extras


def _pyproject(project: dict, packages: list, data_patterns: list) -> str:
    extras = _extras(project)
    lines = ["[build-system]", 'requires = ["setuptools>=64"]', 'build-backend = "setuptools.build_meta"', "", "[project]"]
    for key in ("name", "version", "description", "requires-python", "license", "dependencies"):
        if key in project:
            lines.append(f"{key} = {_toml(project[key])}")
    lines.append('readme = {file = "README.txt", content-type = "text/plain"}')
    lines += ["", "[project.optional-dependencies]"] + [f"{json.dumps(k)} = {_toml(v)}" for k, v in extras.items()]
    lines += ["", "[tool.setuptools]", f"packages = {_toml(packages)}", "include-package-data = false", "",
              "[tool.setuptools.package-data]", f"gradelib = {_toml(data_patterns)}", ""]
    return "\n".join(lines)


def _student_init(text: str, skipped) -> str:
    """``gradelib/__init__.py`` without the module table's rows of the modules left out."""
    return "".join(line for line in text.splitlines(keepends=True)
                   if not re.match(rf"^``({'|'.join(map(re.escape, skipped))})``\s", line))


def _skipped(path: Path) -> bool:
    return path.name.startswith(".") or path.suffix in (".pyc", ".tmp") or "__pycache__" in path.parts


def stage_package(stage: Path, readme: str) -> Path:
    """Write the student package's source tree into ``stage`` (a new folder) and return it."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    skipped = left_out()
    packages = [p for p in config["tool"]["setuptools"]["packages"] if ".".join(p.split(".")[1:]) not in skipped]
    used = lesson_modules()
    needed = {name: used[name] for name in skipped if name in used}
    if needed:
        raise BundleError(f"lessons import course tooling the student wheel leaves out: {needed}")
    stage.mkdir(parents=True)
    for name, (package, path) in _modules().items():
        if name in skipped:
            continue
        target = stage.joinpath(*package.split("."))
        target.mkdir(parents=True, exist_ok=True)
        text = path.read_text()
        (target / path.name).write_text(_student_init(text, skipped) if name == "" else text)
    data = stage / "gradelib" / "_data"
    folders = set()
    for path in sorted((ROOT / "data").rglob("*")):
        if path.is_file() and not _skipped(path.relative_to(ROOT / "data")):
            relative = path.relative_to(ROOT / "data")
            (data / relative).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, data / relative)
            folders.add(relative.parent.as_posix())
    patterns = sorted(("_data/*" if folder == "." else f"_data/{folder}/*") for folder in folders)
    (stage / "README.txt").write_text(readme)
    (stage / "pyproject.toml").write_text(_pyproject(config["project"], packages, patterns))
    return stage


def build_wheel(stage: Path, out: Path) -> Path:
    """``pip wheel`` the staged tree into ``out``; the wheel's path."""
    out.mkdir(parents=True, exist_ok=True)
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--disable-pip-version-check",
                           "-q", "-w", str(out), str(stage)], capture_output=True, text=True, cwd=stage)
    if done.returncode != 0:
        raise BundleError(f"pip wheel failed on the staged package {stage}:\n{done.stderr[-3000:]}")
    wheels = sorted(out.glob("gradelib-*-py3-none-any.whl"))
    if len(wheels) != 1:
        raise BundleError(f"pip wheel wrote {[p.name for p in out.iterdir()]} into {out}, expected one gradelib-*-py3-none-any.whl")
    return wheels[0]


_IMPORT_PROBE = """
import importlib, json, os, sys
sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in getattr(f, "__module__", "").lower()]
sys.path.insert(0, {site!r})
import gradelib
assert os.path.realpath(gradelib.__file__).startswith(os.path.realpath({site!r})), gradelib.__file__
for name in {modules!r}:
    importlib.import_module(name)
from gradelib import shipped_data
left_out = []
for name in {tooling!r}:
    try:
        importlib.import_module("gradelib." + name)
        left_out.append(name)
    except ModuleNotFoundError:
        pass
print(json.dumps({{"data": str(shipped_data.data_dir()), "nozzle": int(shipped_data.lab_grasps("nozzle")["results"].sum()),
                   "importable_tooling": left_out}}))
"""


def _verify_imports(wheel: Path, names: list) -> list[str]:
    """Import every module of the unpacked wheel outside the repository; what went wrong (empty when nothing)."""
    modules = sorted(n[:-3].replace("/", ".").removesuffix(".__init__") for n in names
                     if n.endswith(".py") and not n.endswith("/__main__.py"))  # a command line runs when imported
    with tempfile.TemporaryDirectory(prefix="gradelib-bundle-") as tmp:
        site = Path(tmp) / "site"
        with zipfile.ZipFile(wheel) as z:
            z.extractall(site)
        env = {k: v for k, v in os.environ.items() if k not in ("GRADELIB_DATA", "PYTHONPATH")}
        code = _IMPORT_PROBE.format(site=str(site), modules=modules, tooling=left_out())
        done = subprocess.run([sys.executable, "-c", code], cwd=tmp, env=env, capture_output=True, text=True, timeout=600)
        if done.returncode != 0:
            return [f"importing the wheel's modules outside the repository failed:\n{done.stderr[-3000:]}"]
        found = json.loads(done.stdout.strip().splitlines()[-1])
        out = []
        if Path(found["data"]).resolve() != (site / "gradelib" / "_data").resolve():
            out.append(f"the installed wheel reads its data from {found['data']}, not its own gradelib/_data")
        if found["importable_tooling"]:
            out.append(f"course tooling importable from the installed wheel: {found['importable_tooling']}")
        return out


def problems(wheel: Path, lessons: list = (), verify: bool = True) -> list[str]:
    """What in ``wheel`` (and the ``lessons`` notebooks) a student must not get, or is missing (empty: none)."""
    out, skipped = [], left_out()
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        texts = {n: z.read(n).decode("utf-8", "replace") for n in names if not n.startswith("gradelib/_data/")}
    for name in names:
        parts = name.split("/")
        if parts[0] in ("instructor", "notebooks", "tests") or name.endswith(".ipynb") or "starter_answers" in name:
            out.append(f"the wheel holds {name}")
        if parts[0] == "gradelib" and name.endswith(".py") and ".".join(parts[1:])[:-3].removesuffix(".__init__") in skipped:
            out.append(f"the wheel holds the course tooling module {name}")
    for path in (ROOT / "data").rglob("*"):
        if path.is_file() and not _skipped(path.relative_to(ROOT / "data")):
            if f"gradelib/_data/{path.relative_to(ROOT / 'data').as_posix()}" not in names:
                out.append(f"the wheel lacks the data file data/{path.relative_to(ROOT / 'data').as_posix()}")
    for path in lessons:
        texts[f"lessons/{Path(path).name}"] = Path(path).read_text()
    for case_id in hidden_case_ids():
        for name, text in texts.items():
            if case_id in text:
                out.append(f"{name} names the hidden case {case_id!r}")
    if verify and not out:
        out += _verify_imports(wheel, names)
    return out


def bundle(student_dir: Path = STUDENT_DIR, out: Path = BUNDLE_DIR, verify: bool = True) -> Path:
    """Write the student bundle ``out`` from the student copies in ``student_dir``; ``out``."""
    student_dir, out = Path(student_dir), Path(out)
    copies = sorted(student_dir.glob("[0-9][0-9]_*.ipynb")) if student_dir.is_dir() else []
    if not copies:
        raise BundleError(f"no student copies in {student_dir}: make them first with `make student` "
                          f"(python -m gradelib.course.assignments release [LESSONS])")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wheel_name = f"gradelib-{project['version']}-py3-none-any.whl"
    readme = README.format(wheel=wheel_name, python=project.get("requires-python", "3"), extras=", ".join(_extras(project)))
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    try:
        wheel = build_wheel(stage_package(work / "stage", readme), work / "wheel")
        if wheel.name != wheel_name:
            raise BundleError(f"built {wheel.name}, expected {wheel_name}")
        new = work / out.name
        (new / "lessons").mkdir(parents=True)
        for path in copies:
            shutil.copy2(path, new / "lessons" / path.name)
        shutil.copy2(wheel, new / wheel.name)
        (new / "README.txt").write_text(readme)
        found = problems(new / wheel.name, sorted((new / "lessons").glob("*.ipynb")), verify=verify)
        if found:
            raise BundleError("the student bundle is not fit to give students:\n  " + "\n  ".join(found))
        old = work / "previous"
        if out.exists():
            os.replace(out, old)
        os.replace(new, out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gradelib.course.bundle", description=__doc__.splitlines()[0])
    parser.add_argument("--student-dir", default=str(STUDENT_DIR), help="the student copies (default: build/student)")
    parser.add_argument("--out", default=str(BUNDLE_DIR), help="the bundle folder (default: build/student-bundle)")
    parser.add_argument("--no-verify", action="store_true", help="skip importing the wheel's modules outside the repository")
    args = parser.parse_args(argv)
    try:
        out = bundle(Path(args.student_dir), Path(args.out), verify=not args.no_verify)
    except BundleError as exc:
        print(f"gradelib.course.bundle: {exc}", file=sys.stderr)
        return 1
    wheel = next(out.glob("gradelib-*.whl"))
    lessons = len(list((out / "lessons").glob("*.ipynb")))
    print(f"wrote {out}: {lessons} lessons, {wheel.name} ({wheel.stat().st_size / 1e6:.1f} MB), README.txt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
