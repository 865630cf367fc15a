"""Build the course: execute the lessons, render HTML with an index, refresh stored outputs.

``python -m gradelib.course build``  executes every lesson of ``notebooks/`` into
``build/notebooks/``, renders ``build/html/<lesson>.html`` and ``build/html/index.html`` (lessons in
order), and, through the lessons' own ``save_figure`` calls, regenerates ``figures/``.
``python -m gradelib.course refresh`` re-executes the committed notebooks in place (maintainers).

Both run in the current Python environment (``make course`` / ``make refresh`` use ``.venv``).
"""

from __future__ import annotations

import html
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
BUILD = ROOT / "build"

__all__ = ["lessons", "notebook_problems", "execute", "build", "refresh"]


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


def execute(path: Path, timeout: int = 1800):
    """Execute a notebook top to bottom in its own folder and return the executed node."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(Path(path).parent)}})
    client.execute()
    for cell in nb.cells:  # keep stored notebooks free of per-run noise
        cell.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)
    return nb


def _title(nb) -> str:
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return "untitled"


def build() -> None:
    """Execute every lesson into build/notebooks and render build/html with an index."""
    import nbformat
    from nbconvert import HTMLExporter

    (BUILD / "notebooks").mkdir(parents=True, exist_ok=True)
    (BUILD / "html").mkdir(parents=True, exist_ok=True)
    exporter = HTMLExporter()
    entries = []
    for path in lessons():
        start = time.perf_counter()
        nb = execute(path)
        nbformat.write(nb, BUILD / "notebooks" / path.name)
        body, _ = exporter.from_notebook_node(nb)
        (BUILD / "html" / f"{path.stem}.html").write_text(body)
        entries.append((path.stem, _title(nb)))
        print(f"{path.name}: executed and rendered in {time.perf_counter() - start:.1f} s", flush=True)
    items = "\n".join(f'<li><a href="{stem}.html">{html.escape(title)}</a></li>' for stem, title in entries)
    (BUILD / "html" / "index.html").write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>Robot grasping and manipulation</title></head>"
        f"<body><h1>Robot grasping and manipulation: the course</h1><ol start='0'>\n{items}\n</ol></body></html>\n"
    )
    print(f"course built: {BUILD / 'html' / 'index.html'}")


def refresh(paths=None) -> None:
    """Re-execute committed notebooks in place (all lessons, or the given paths)."""
    import nbformat

    for path in [Path(p) for p in paths] if paths else lessons():
        start = time.perf_counter()
        nbformat.write(execute(path), path)
        print(f"{path.name}: refreshed in {time.perf_counter() - start:.1f} s", flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["build"] and len(sys.argv) == 2:
        build()
    elif sys.argv[1:2] == ["refresh"]:
        refresh(sys.argv[2:])
    else:
        print("usage: python -m gradelib.course build | refresh [NOTEBOOK ...]")
        sys.exit(2)
