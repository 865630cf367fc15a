"""gradelib.course: killed and rerun, a build leaves no half-written notebook (issue 28). The lessons themselves are
executed by the nbval run and `make course`, not here."""

import io
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import nbformat
import pytest

from gradelib.course import build as course

ROOT = Path(__file__).resolve().parents[2]
BIG = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"  # a large lesson (figures): a long write
SMALL = ROOT / "notebooks" / "00_course_map.ipynb"

_WRITE_LOOP = f"""
import sys
import nbformat
from gradelib.course.build import write_notebook
notebooks = [nbformat.read({str(BIG)!r}, as_version=4), nbformat.read({str(SMALL)!r}, as_version=4)]
i = 0
while True:
    write_notebook(notebooks[i % 2], sys.argv[1])
    print("written", flush=True)
    i += 1
"""


def test_a_process_killed_while_writing_notebooks_leaves_a_whole_one_and_a_rerun_succeeds(tmp_path):
    """A real SIGKILL of a process writing two notebooks in turn to one path, three times at different moments: the
    file is always one of the two whole notebooks (the bytes nbformat.write gives), never a part."""
    target = tmp_path / "01_wrenches_and_friction_cones.ipynb"
    whole = set()
    for name in (BIG, SMALL):
        fh = io.StringIO()
        nbformat.write(nbformat.read(name, as_version=4), fh)
        whole.add(fh.getvalue().encode())
    cut = 0
    for delay in (0.0, 0.05, 0.17):
        proc = subprocess.Popen([sys.executable, "-c", _WRITE_LOOP, str(target)], cwd=ROOT, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            assert proc.stdout.readline() == "written\n", proc.stderr.read()[-2000:]
            proc.stdout.readline()
            time.sleep(delay)
        finally:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        assert target.read_bytes() in whole
        nbformat.validate(nbformat.read(target, as_version=4))
        left = [p for p in tmp_path.iterdir() if p != target]
        assert all(p.name.startswith(f".{target.name}.tmp-") for p in left), left
        cut += len(left)
        assert sorted(course.remove_stale_temporaries(tmp_path)) == sorted(left)  # what a rerun of the build does
        assert list(tmp_path.iterdir()) == [target]
    assert cut >= 1, "no kill landed inside a write: the test did not test the atomic write"
    course.write_notebook(nbformat.read(SMALL, as_version=4), target)  # the rerun
    assert json.loads(target.read_text())["cells"] and list(tmp_path.iterdir()) == [target]


def test_write_notebook_writes_nbformats_bytes_and_cleans_up_after_an_error(tmp_path):
    nb = nbformat.read(SMALL, as_version=4)
    course.write_notebook(nb, tmp_path / "a.ipynb")
    nbformat.write(nb, tmp_path / "b.ipynb")
    assert (tmp_path / "a.ipynb").read_bytes() == (tmp_path / "b.ipynb").read_bytes()
    nb.metadata["unwritable"] = object()  # json cannot write it: the write fails half way
    with pytest.raises(TypeError):
        course.write_notebook(nb, tmp_path / "a.ipynb")
    assert (tmp_path / "a.ipynb").read_bytes() == (tmp_path / "b.ipynb").read_bytes()  # the old file, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.ipynb", "b.ipynb"]


def test_only_the_temporaries_of_processes_that_are_gone_are_removed(tmp_path):
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    dead = [tmp_path / f".05_x.ipynb.tmp-{gone.pid}-1", tmp_path / f".fig.png.tmp-{gone.pid}"]
    live = [tmp_path / f".06_y.ipynb.tmp-{os.getpid()}-{threading.get_ident()}", tmp_path / "05_x.ipynb",
            tmp_path / ".hidden", tmp_path / f".fig.png.tmp-{os.getpid()}-x"]
    for p in dead + live:
        p.write_text("")
    assert sorted(course.remove_stale_temporaries(tmp_path)) == sorted(dead)
    assert sorted(tmp_path.iterdir()) == sorted(live)
    assert course.remove_stale_temporaries(tmp_path / "missing") == []


def test_build_removes_a_killed_builds_temporaries_first(tmp_path, monkeypatch, capsys):
    """course.build's first step (the lessons and the site stubbed out: nothing is executed here)."""
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    figures = tmp_path / "figures"
    (tmp_path / "build" / "notebooks").mkdir(parents=True)
    figures.mkdir()
    stale = [tmp_path / "build" / "notebooks" / f".05_x.ipynb.tmp-{gone.pid}-7", figures / f".01_f.png.tmp-{gone.pid}-7"]
    for p in stale:
        p.write_text("{")
    monkeypatch.setenv("GRADELIB_FIGURE_DIR", str(figures))
    monkeypatch.setattr(course, "BUILD", tmp_path / "build")
    monkeypatch.setattr(course, "lessons", lambda folder=None: [])
    monkeypatch.setattr(course, "build_site", lambda folder: Path(folder) / "index.html")
    course.build(workers=1)
    assert not any(p.exists() for p in stale)
    out = capsys.readouterr().out
    assert out.count("left half-written by a killed build") == 2
