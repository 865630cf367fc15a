"""Every lesson figure has alt text (issue 30, WCAG 2.1 AA, success criterion 1.1.1).

A code cell whose outputs hold an ``image/png`` carries ``metadata.mystnb.image.alt``: myst-nb's
cell-level ``render_image_options`` (key ``image``) puts it on every ``<img>`` the cell renders in
the site (without it the alt is the image's hash file name). The text says what the figure shows
(axes, what is plotted) and what the lesson draws from it, in 1-3 sentences, with numbers only as
the lesson prints them. Checked here: every figure cell has one, it is a description (at least 8
words, not a file name, not a generic "figure"), its decimal numbers appear in the lesson's text
(markdown, code or printed output) or are read off the figure itself (``FROM_FIGURE``), and the alt
text survives into the nbgrader student copy and a re-execution (``gradelib.course refresh``).
"""

import json
import re

import nbformat
import pytest

from gradelib.course.build import lessons

#: Lessons whose figures do not carry alt text yet (their texts wait in /work/briefs/alt_pending.json,
#: keyed by cell id, for when other edits of those lessons are committed). Remove a lesson when done.
PENDING = set()

#: Decimal numbers an alt text quotes from the figure itself (a title or legend), not from printed text.
FROM_FIGURE = {"07": {"0.94", "0.00"}}  # the best and worst pawn grasps' P(closure), in their panel titles

MIN_WORDS = 8
MAX_SENTENCES = 3
GENERIC = re.compile(r"^\s*(?:an?\s+|the\s+)?(?:figure|plot|image|graph|chart|picture|output)s?(?:\s+\d+)?\s*\.?\s*$", re.I)
FILE_NAME = re.compile(r"\.(?:png|jpe?g|svg|gif|pdf)\b|_images/|\b[0-9a-f]{16,}\b", re.I)
DECIMAL = re.compile(r"(?<![\w.])\d+\.\d+(?![\d])")
SENTENCE_END = re.compile(r"[.!?](?=\s+[A-Z(]|\s*$)")


def figure_cells(nb) -> list:
    """The code cells of notebook ``nb`` (a dict or node) with at least one ``image/png`` output."""
    return [c for c in nb["cells"] if c["cell_type"] == "code"
            and any("image/png" in o.get("data", {}) for o in c.get("outputs", []))]


def alt_of(cell) -> str | None:
    return cell.get("metadata", {}).get("mystnb", {}).get("image", {}).get("alt")


def lesson_text(nb) -> str:
    """What a lesson prints or says: markdown and code sources, text outputs (not images)."""
    parts = []
    for c in nb["cells"]:
        parts.append("".join(c["source"]) if isinstance(c["source"], list) else c["source"])
        for o in c.get("outputs", []):
            text = o.get("text", "")
            parts.append("".join(text) if isinstance(text, list) else text)
            for kind, value in o.get("data", {}).items():
                if kind.startswith("text/"):
                    parts.append("".join(value) if isinstance(value, list) else value)
    return "\n".join(parts)


def alt_problems(nb, from_figure=frozenset()) -> list[str]:
    """Why the figures of notebook ``nb`` lack usable alt text (empty when every one has it)."""
    known = set(DECIMAL.findall(lesson_text(nb))) | set(from_figure)
    problems, seen = [], {}
    for cell in figure_cells(nb):
        where = f"cell {cell.get('id')}"
        alt = alt_of(cell)
        if not isinstance(alt, str) or not alt.strip():
            problems.append(f"{where}: no metadata.mystnb.image.alt")
            continue
        words = re.findall(r"[A-Za-z]+", alt)
        if len(words) < MIN_WORDS:
            problems.append(f"{where}: alt text has {len(words)} words, fewer than {MIN_WORDS}: {alt!r}")
        if GENERIC.match(alt):
            problems.append(f"{where}: alt text is generic: {alt!r}")
        if FILE_NAME.search(alt):
            problems.append(f"{where}: alt text names a file: {alt!r}")
        sentences = len(SENTENCE_END.findall(alt.strip()))
        if not 1 <= sentences <= MAX_SENTENCES:
            problems.append(f"{where}: alt text has {sentences} sentences, not 1-{MAX_SENTENCES}")
        unknown = sorted(set(DECIMAL.findall(alt)) - known)
        if unknown:
            problems.append(f"{where}: alt text quotes {unknown}, which the lesson does not print")
        if alt in seen:
            problems.append(f"{where}: same alt text as cell {seen[alt]}")
        seen[alt] = cell.get("id")
    return problems


def _lesson_params():
    for path in lessons():
        marks = [pytest.mark.xfail(strict=False, reason="alt text pending (PENDING)")] if path.stem[:2] in PENDING else []
        yield pytest.param(path, marks=marks, id=path.stem[:2])


@pytest.mark.parametrize("path", list(_lesson_params()))
def test_every_figure_has_alt_text(path):
    nb = json.loads(path.read_text(encoding="utf8"))
    assert alt_problems(nb, FROM_FIGURE.get(path.stem[:2], ())) == []


def test_the_figures_counted_are_the_site_images():
    """The lessons hold figures, and the finished lessons' figures all carry alt text (the count guards
    against a check that passes because it finds no figures)."""
    counts = {p.stem[:2]: len(figure_cells(json.loads(p.read_text(encoding="utf8")))) for p in lessons()}
    assert sum(counts.values()) >= 30
    done = {k: n for k, n in counts.items() if k not in PENDING}
    assert {k for k, n in done.items() if n} >= {"02", "04", "06", "07"}


def _figure_notebook(alt=None, extra=None):
    md = {} if alt is None else {"mystnb": {"image": {"alt": alt}}}
    cell = nbformat.v4.new_code_cell("plot()", metadata=md,
                                     outputs=[nbformat.v4.new_output("display_data", data={"image/png": "iVBORw0KGgo=", "text/plain": "<Figure>"})])
    cells = [nbformat.v4.new_markdown_cell("The mean is 0.25 here."), cell] + (extra or [])
    return nbformat.v4.new_notebook(cells=cells)


@pytest.mark.parametrize("alt, fragment", [
    (None, "no metadata"),
    ("", "no metadata"),
    ("Figure.", "generic"),
    ("plot", "fewer than"),
    ("A figure of the loss curves of the two models over the epochs, 9c4ded91aa0b3e11cc.png.", "names a file"),
    ("The estimate 0.31 of the probability of force closure against the number of samples.", "does not print"),
    ("One. Two words here. Three more words here. Four: the loss curves of both models.", "sentences"),
])
def test_the_check_finds_missing_and_poor_alt_text(alt, fragment):
    problems = alt_problems(_figure_notebook(alt))
    assert any(fragment in p for p in problems), problems


def test_the_check_passes_a_described_figure_and_refuses_a_copied_one():
    alt = "The estimate of the probability of force closure against the number of samples, converging to 0.25."
    assert alt_problems(_figure_notebook(alt)) == []
    twice = _figure_notebook(alt, extra=[_figure_notebook(alt).cells[1]])
    assert any("same alt text" in p for p in alt_problems(twice))


LESSON = "02"  # a kept figure cell and one tagged answers:02-written-3 (removed from the copy)


def _lesson(stem):
    [path] = [p for p in lessons() if p.stem.startswith(stem)]
    return path


def test_alt_text_survives_the_nbgrader_student_copy(tmp_path):
    pytest.importorskip("nbgrader")
    from gradelib.course import assignments

    path = _lesson(LESSON)
    source = {c["id"]: alt_of(c) for c in figure_cells(json.loads(path.read_text(encoding="utf8")))}
    assert len(source) == 2 and all(source.values())
    [released] = assignments.release([path], root=tmp_path / "course")
    copy = {c["id"]: alt_of(c) for c in json.loads(released.read_text(encoding="utf8"))["cells"] if alt_of(c)}
    # the copy has no outputs (the student runs the cells); the kept figure cell keeps its alt text
    assert copy == {"a02cord0": source["a02cord0"]}


def test_alt_text_survives_the_in_memory_student_copy():
    from gradelib.course.assignments import student_notebook

    path = _lesson(LESSON)
    nb = nbformat.read(path, as_version=4)
    kept = {c.id: alt_of(c) for c in student_notebook(nb, path.stem[:2], path.name).cells if alt_of(c)}
    assert kept == {"a02cord0": alt_of(next(c for c in nb.cells if c.id == "a02cord0"))}


def test_alt_text_survives_a_refresh(tmp_path):
    """``gradelib.course refresh`` is ``execute`` then ``write_notebook``: a figure cell run there keeps its alt text."""
    from gradelib.course.build import execute, write_notebook

    alt = "A straight line from the origin to the point (1, 2), to check that a refresh keeps the alt text."
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "%matplotlib inline\nimport matplotlib.pyplot as plt\n\nfig, ax = plt.subplots(figsize=(2, 2))\nax.plot([0, 1], [0, 2]);",
        metadata={"mystnb": {"image": {"alt": alt}}})])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    path = tmp_path / "00_demo.ipynb"
    nbformat.write(nb, path)
    write_notebook(execute(path, timeout=120), path)
    [cell] = figure_cells(json.loads(path.read_text(encoding="utf8")))
    assert alt_of(cell) == alt
