"""Build the course: execute the lessons, render the website, refresh stored outputs.

``python -m gradelib.course build``  executes every lesson of ``notebooks/`` into
``build/notebooks/`` (one kernel per core, in parallel; through the lessons' own ``save_figure``
calls this regenerates ``figures/``), then renders the website into ``build/html/``.
``python -m gradelib.course site [FOLDER]`` renders the website from already executed notebooks
(default: the committed ``notebooks/``, whose outputs are stored) without executing anything.
``python -m gradelib.course refresh [NOTEBOOK ...]`` re-executes committed notebooks in place.

The website is a Sphinx project generated in ``build/site-src/`` (``myst-nb`` reads the notebooks
with their stored outputs, ``sphinx-book-theme`` gives the sidebar in course order, previous/next
links and full-text search). Mathematics is rendered by MathJax 3 (npm's ``mathjax`` at the version
and checksum pinned in the Makefile, unpacked into ``.venv/share/`` by ``make env``) copied into the
site, so pages need no network. The site is the
instructor's edition: worked answers are shown (students get ``make student`` copies).

All of it runs in the current Python environment (``make course`` / ``make refresh`` use ``.venv``).

Killed and rerun, a build leaves nothing half-written: every notebook is written to a temporary
file in its folder, fsynced and renamed into place (:func:`write_notebook`), as
:func:`gradelib.plotting.save_figure` writes every figure; the rerun removes the temporaries a
killed run left (:func:`remove_stale_temporaries`), executes every lesson again and renders the
site afresh (its folders are rebuilt from scratch).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
BUILD = ROOT / "build"

__all__ = ["lessons", "notebook_problems", "execute", "write_notebook", "remove_stale_temporaries", "lesson_summary",
           "write_site_source", "build_site", "build", "refresh"]


def lessons(folder: Path = NOTEBOOKS) -> list[Path]:
    """Lesson notebooks ``NN_name.ipynb`` of ``folder`` in course order."""
    return sorted(p for p in Path(folder).glob("[0-9][0-9]_*.ipynb"))


def notebook_problems(path: Path) -> list[str]:
    """Why the stored notebook is not one clean top-to-bottom run (empty list when it is).

    Checks: every non-empty code cell has an execution count, counts run 1, 2, 3, ... in cell
    order, no error outputs (except cells tagged ``raises-exception``), and at least one output.
    """
    nb = json.loads(Path(path).read_text())
    problems = []
    cells = [c for c in nb["cells"] if c["cell_type"] == "code" and "".join(c["source"]).strip()]
    counts = [c.get("execution_count") for c in cells]
    if counts != list(range(1, len(cells) + 1)):
        problems.append(f"execution counts are {counts}, expected 1..{len(cells)} in order")
    for c in cells:
        tags = c.get("metadata", {}).get("tags", [])
        if "raises-exception" not in tags and any(o.get("output_type") == "error" for o in c.get("outputs", [])):
            problems.append("a cell has an error output: " + "".join(c["source"])[:60])
    if not any(c.get("outputs") for c in cells):
        problems.append("no outputs stored")
    return problems


def execute(path: Path, timeout: int = 1800, nb=None):
    """Execute a notebook top to bottom in its own folder and return the executed node.

    ``nb``: a notebook node to run in ``path``'s folder instead of the file (a student copy). The
    client is :func:`gradelib.widgets.notebook_client` (issue 28: nbclient's own can sleep through a
    widget cell's reply until ``timeout``): a widget cell fails after ``WIDGET_CELL_TIMEOUT`` (120)
    seconds, any other cell after ``timeout``.
    """
    import nbformat
    from nbclient.exceptions import CellTimeoutError

    from ..widgets import WIDGET_CELL_TIMEOUT, notebook_client

    nb = nbformat.read(path, as_version=4) if nb is None else nb
    client = notebook_client(nb, path, timeout=timeout)
    # the kernel process's own log (not cell output, which arrives over its channels) holds only the
    # "running over TCP without encryption" warning of every local kernel: keep it off the console
    try:
        client.execute(stderr=subprocess.DEVNULL)
    except CellTimeoutError as err:
        err.add_note(f"while executing {path} (a widget cell may take {min(timeout, WIDGET_CELL_TIMEOUT)} s, any other {timeout} s)")
        raise
    for cell in nb.cells:  # keep stored notebooks free of per-run noise
        cell.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)
    return nb


def write_notebook(nb, path) -> Path:
    """Write notebook ``nb`` to ``path`` atomically (the bytes of ``nbformat.write``): to a temporary
    file ``.<name>.tmp-<pid>-<thread>`` in the same folder, fsynced, then renamed over ``path``, so a
    reader or a killed and rerun build sees the old file or the whole new one, never a part."""
    import nbformat

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{threading.get_ident()}")
    try:
        with open(tmp, "w", encoding="utf8") as fh:
            nbformat.write(nb, fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete the temporaries ``.<name>.tmp-<pid>[-<thread>]`` of :func:`write_notebook` and
    :func:`gradelib.plotting.save_figure` in ``folder`` whose process is gone (a killed build's);
    a live process's are left alone. Returns the deleted paths."""
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for tmp in folder.glob(".*.tmp-*"):
        found = re.fullmatch(r"\..+\.tmp-(\d+)(-\d+)?", tmp.name)
        if not found:
            continue
        pid = int(found.group(1))
        try:
            os.kill(pid, 0)
            alive = pid != os.getpid() or found.group(2) is None or \
                int(found.group(2)[1:]) in {t.ident for t in threading.enumerate()}
        except ProcessLookupError:
            alive = False
        except PermissionError:  # another user's live process
            alive = True
        if not alive:
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


def lesson_summary(nb) -> dict:
    r"""Title, learning objectives and expected time of a lesson, read from its first markdown cell.

    The first cell of every lesson starts with ``# NN · Title``, then ``**Learning objectives.**``
    (a sentence or a bulleted list) and ``**Expected time:** N minutes``.

    Examples
    --------
    >>> import nbformat
    >>> nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
    ...     "# 01 · Wrenches\n\n**Learning objectives.**\n* write a wrench;\n* build cones.\n\n**Expected time:** 45 minutes."
    ... )])
    >>> lesson_summary(nb)
    {'title': '01 · Wrenches', 'objectives': ['write a wrench;', 'build cones.'], 'minutes': 45}
    """
    cells = [c for c in nb["cells"] if c["cell_type"] == "markdown"]
    text = "".join(cells[0]["source"]) if cells else ""
    title = next((line[2:].strip() for line in text.splitlines() if line.startswith("# ")), "untitled")
    objectives, minutes = [], None
    block = re.search(r"\*\*Learning objectives\.\*\*(.*?)(\*\*Expected time|\Z)", text, re.S)
    if block:
        body = block.group(1).strip()
        items = re.split(r"\n\s*[*-]\s+", "\n" + body)
        objectives = [" ".join(i.split()) for i in items if i.strip()]
    found = re.search(r"\*\*Expected time:\*\*\s*(\d+)\s*minutes", text)
    if found:
        minutes = int(found.group(1))
    return {"title": title, "objectives": objectives, "minutes": minutes}


MATHJAX_VERSION = "3.2.2"
"""The MathJax release the site bundles (the Makefile pins the same version and its checksum)."""

_CONF = """# Generated by gradelib.course.build.write_site_source: edit gradelib/course/build.py, not this file.
project = "Robot grasping and manipulation"
author = "the course authors"
copyright = "CC BY 4.0 (text and figures), MIT (code)"
extensions = ["myst_nb"]
nb_execution_mode = "off"            # the notebooks are already executed: render stored outputs
nb_ipywidgets_js = {}                # no widget scripts from a CDN: widgets show their static view
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_dmath_double_inline = True
html_theme = "sphinx_book_theme"
html_title = "Robot grasping and manipulation"
html_static_path = ["_static"]
templates_path = ["_templates"]      # the search button without an aria-label that hides its visible text (WCAG 2.5.3)
html_theme_options = {"show_navbar_depth": 1, "show_toc_level": 2, "use_download_button": False,
                      "use_fullscreen_button": False, "navigation_with_keys": True}
html_show_sourcelink = False
html_show_search_summary = False   # summaries are fetched per result, which file:// pages may not do
html_context = {"default_mode": "light"}
mathjax_path = "mathjax/tex-chtml.js"   # MathJax 3, copied into _static: no CDN
exclude_patterns = ["_build"]
suppress_warnings = ["mystnb.unknown_mime_type", "misc.highlighting_failure"]


def _plotly_on_view_pages(app, pagename, templatename, context, doctree):
    # plotly.js (4.7 MB, copied into _static once) only on the pages that hold a gradelib 3-D view
    if "gradelib-view3d" in context.get("body", ""):
        app.add_js_file("plotly/plotly.min.js", priority=100)


def setup(app):
    app.connect("html-page-context", _plotly_on_view_pages)
"""


_SEARCH_BUTTON = """{# gradelib.course: the theme's search button, named by its visible text ("Search Ctrl+K"). The theme's
   aria-label="Search" hid the shortcut from the accessible name: axe-core's label-content-name-mismatch. #}
<button class="btn search-button-field search-button__button pst-js-only" title="{{ _('Search') }}" data-bs-placement="bottom" data-bs-toggle="tooltip">
 <i class="fa-solid fa-magnifying-glass" aria-hidden="true"></i>
 <span class="search-button__default-text">{{ _('Search') }}</span>
 <span class="search-button__kbd-shortcut"><kbd class="kbd-shortcut__modifier">Ctrl</kbd>+<kbd class="kbd-shortcut__modifier">K</kbd></span>
</button>
"""


def _mathjax_source() -> Path:
    """MathJax's ``es5`` folder: ``$GRADELIB_MATHJAX`` or ``<environment>/share/mathjax-<version>/es5``."""
    folder = Path(os.environ.get("GRADELIB_MATHJAX") or Path(sys.prefix) / "share" / f"mathjax-{MATHJAX_VERSION}" / "es5")
    if not (folder / "tex-chtml.js").is_file():
        raise FileNotFoundError(f"MathJax {MATHJAX_VERSION} not found in {folder}: run `make env` (it unpacks npm's mathjax "
                                "there), or set GRADELIB_MATHJAX to a folder holding tex-chtml.js")
    return folder


def _landing_page(entries) -> str:
    lines = ["# Robot grasping and manipulation", "",
             "A course companion: Jupyter lessons that teach and compute, backed by the tested package `gradelib`.",
             "", "```{note}", "This is the **instructor's edition**: worked answers and solutions are shown. Students work",
             "in copies made by `make student`, where every solution is replaced by a stub.", "```", "",
             "| lesson | learning objectives | time |", "|---|---|---|"]
    for stem, s in entries:
        goals = "<br>".join(f"&bull; {o}" for o in s["objectives"]) or "&mdash;"
        minutes = f"{s['minutes']} min" if s["minutes"] else "&mdash;"
        lines.append(f"| [{s['title']}]({stem}.ipynb) | {goals.replace('|', '&#124;')} | {minutes} |")
    total = sum(s["minutes"] or 0 for _, s in entries)
    lines += ["", f"Total expected time: {total} minutes.", "", "```{toctree}", ":hidden:", ":maxdepth: 1", ""]
    lines += [stem for stem, _ in entries] + ["```", ""]
    return "\n".join(lines)


def write_site_source(notebook_dir: Path = NOTEBOOKS, dest: Path = BUILD / "site-src") -> Path:
    """Write the Sphinx project of the site: ``conf.py``, the landing page, the lessons, MathJax, figures."""
    notebook_dir, dest = Path(notebook_dir), Path(dest)
    paths = lessons(notebook_dir)
    if not paths:
        raise FileNotFoundError(f"no lessons NN_name.ipynb in {notebook_dir}")
    if dest.exists():
        shutil.rmtree(dest)
    (dest / "_static").mkdir(parents=True)
    entries = []
    for path in paths:
        shutil.copy(path, dest / path.name)
        entries.append((path.stem, lesson_summary(json.loads(path.read_text()))))
    (dest / "conf.py").write_text(_CONF)
    (dest / "_templates").mkdir()
    (dest / "_templates" / "search-button-field.html").write_text(_SEARCH_BUTTON)  # before the theme's components/
    (dest / "index.md").write_text(_landing_page(entries))
    shutil.copytree(_mathjax_source(), dest / "_static" / "mathjax")
    _copy_plotly(dest / "_static" / "plotly")
    return dest


def _copy_plotly(folder: Path) -> Path:
    """Copy the pinned wheel's ``plotly.min.js`` into ``folder`` after checking its SHA-256."""
    import hashlib

    from ..views3d import PLOTLY_JS_SHA256, plotly_js_path

    source = plotly_js_path()
    digest = hashlib.sha256(source.read_bytes()).hexdigest()
    if digest != PLOTLY_JS_SHA256:
        raise RuntimeError(f"{source} has SHA-256 {digest}, expected {PLOTLY_JS_SHA256} (the plotly pinned in "
                           "environment.txt): reinstall with `make env`")
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(source, folder / "plotly.min.js")
    return folder / "plotly.min.js"


def build_site(notebook_dir: Path = NOTEBOOKS, out: Path = BUILD / "html") -> Path:
    """Render the site from executed notebooks (nothing is executed) into ``out``; returns its index."""
    src = write_site_source(notebook_dir)
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-j", "auto", str(src), str(out)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"sphinx-build failed:\n{done.stderr[-3000:]}")
    return out / "index.html"


def _execute_into(path: Path, folder: Path):
    start = time.perf_counter()
    write_notebook(execute(path), folder / path.name)
    return path.name, time.perf_counter() - start


#: Lesson numbers in decreasing execution time (make course on the 2-core machine: 181, 96, 51, 19, 14 s).
SLOWEST_FIRST = ("05", "11", "12", "07", "06")


def build(workers: int | None = None) -> None:
    """Execute every lesson into build/notebooks (one kernel per core), then render the site."""
    from ..plotting import figure_dir

    folder = BUILD / "notebooks"
    folder.mkdir(parents=True, exist_ok=True)
    for stale in remove_stale_temporaries(folder) + remove_stale_temporaries(figure_dir()):  # a killed build's
        print(f"removed {stale.name}, left half-written by a killed build", flush=True)
    paths = lessons()
    workers = workers or max(1, os.cpu_count() or 1)
    start = time.perf_counter()
    times = {}
    # longest first (measured: training, simulation, the Dask dataset, the mesh planner), so that no long
    # lesson starts last while the other kernel idles; the rest in course order
    order = sorted(paths, key=lambda p: SLOWEST_FIRST.index(p.stem[:2]) if p.stem[:2] in SLOWEST_FIRST else len(SLOWEST_FIRST))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for future in as_completed([pool.submit(_execute_into, p, folder) for p in order]):  # a line as each one finishes
            name, seconds = future.result()
            times[name] = seconds
            print(f"{name}: executed in {seconds:.1f} s", flush=True)
    executed = time.perf_counter() - start
    index = build_site(folder)
    print(f"lessons executed in {executed:.0f} s on {workers} kernels (sum of lesson times {sum(times.values()):.0f} s); "
          f"site rendered in {time.perf_counter() - start - executed:.0f} s: {index}")


def refresh(paths=None) -> None:
    """Re-execute committed notebooks in place (all lessons, or the given paths), each written atomically."""
    for path in [Path(p) for p in paths] if paths else lessons():
        start = time.perf_counter()
        write_notebook(execute(path), path)
        print(f"{path.name}: refreshed in {time.perf_counter() - start:.1f} s", flush=True)


def main(argv=None) -> int:
    """``python -m gradelib.course build | site [FOLDER] | refresh [NOTEBOOK ...]``."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv == ["build"]:
        build()
    elif argv[:1] == ["site"] and len(argv) <= 2:
        print(f"site: {build_site(Path(argv[1]) if len(argv) == 2 else NOTEBOOKS)}")
    elif argv[:1] == ["refresh"]:
        refresh(argv[1:])
    else:
        print("usage: python -m gradelib.course build | site [FOLDER] | refresh [NOTEBOOK ...]")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
