"""Student copies ask instead of answer (issue 14, section 1).

Two properties of every lesson's student copy:

* **no written answer leaks**: tokens derived automatically from each written-answer region of
  the instructor copy (its numbers, integer set lists such as ``{1, 2, 3, 4}``, LaTeX formulas,
  runs of seven words of its sentences, long distinctive words) appear nowhere in the executed student copy, sources and
  outputs. ``tests/course/test_release.py`` executes the student copies once and calls
  :func:`assert_no_written_answer` on them; the helpers are tested here on small notebooks.
* **a copy removes only what answers an exercise** (issue 26): a removed cell carries the tag
  ``answers:<exercise>`` naming a check or a written answer of the lesson, and no markdown cell of
  the copy names an identifier that only a removed cell defines. Demonstrations that call gradelib
  stay: an exercise's check refuses the course's own implementation while it runs.

Tokens a student is given anyway are not answers: those in the question (the text of the
region's cell outside the region), in the student copy's code sources (the data of the lesson),
in the lesson's knowledge checks (questions and options, in gradelib and in the lesson's
"Knowledge check" cell) and in what the checks print before an attempt (their case labels).
"""

import ast
import re

import nbformat
import pytest

from gradelib.checks import QUIZZES
from gradelib.course.build import lessons
from gradelib.course.assignments import student_notebook
from gradelib.course.markers import is_instructor_only, solution_regions, strip_answers

MATH = re.compile(r"\$\$.+?\$\$|\$[^$\n]+?\$", re.S)
NUMBER = re.compile(r"(?<![\w.])\d+\.\d+(?![\d])|(?<![\w.])\d{2,}(?![\d.])")
INT_LIST = re.compile(r"[{\[(]\s*\d+(?:\s*,\s*\d+)+\s*\\?[}\])]")
BARE_LIST = re.compile(r"(?<![\w.])\d+(?:\s*,\s*\d+)+(?![\w.])")
WORD = re.compile(r"[A-Za-z][A-Za-z-]{11,}")
SENTENCE_WORDS = 7


def _norm(text: str) -> str:
    return re.sub(r"\s+", "", text)


def _int_lists(text: str) -> set:
    """Every list of at least two integers in ``text``, bracketed or bare, as a sorted tuple."""
    found = set()
    for m in INT_LIST.finditer(text):
        found.add(tuple(sorted(int(x) for x in re.findall(r"\d+", m.group()))))
    for m in BARE_LIST.finditer(text):
        found.add(tuple(sorted(int(x) for x in re.findall(r"\d+", m.group()))))
    return found


def answer_tokens(region: str, given: str = "", background: str = "", data: str = "") -> dict:
    """Distinctive tokens of a written answer, by kind.

    ``given`` is text the student sees anyway (tokens in it are dropped). ``background`` is the
    instructor copy's markdown outside every region: numbers, formulas, long words and seven-word
    runs in it are the lesson's data and vocabulary (a lesson may teach a fact before a question
    asks for it). ``data`` is what the kept cells of the instructor copy print: numbers the
    student computes anyway (the answer is their reading). Integer set lists are checked against
    ``given`` only, so prose or output outside the regions that repeats an answer's sets is
    caught. Lesson numbers (``02``) are not answers.
    """
    prose = MATH.sub(" ", region)
    formulas = {_norm(m) for m in MATH.findall(region)} - {_norm(m) for m in MATH.findall(given + background)}
    numbers = {n for n in NUMBER.findall(region) if not n.startswith("0") or "." in n} - set(NUMBER.findall(given + background + data))
    lists = {t for t in _int_lists(region) if len(t) >= 3} - _int_lists(given)
    words = {w.lower() for w in WORD.findall(prose)} - {w.lower() for w in WORD.findall(given + background)}
    given_words = " ".join(w.lower() for w in re.findall(r"[A-Za-z]+", MATH.sub(" ", given + "\n" + background)))
    sentences = set()
    for sentence in re.split(r"(?<=[.:;!?])\s+", prose):
        words_ = [w.lower() for w in re.findall(r"[A-Za-z]+", sentence)]
        for i in range(len(words_) - SENTENCE_WORDS + 1):  # every run of 7 words of a sentence
            run = " ".join(words_[i:i + SENTENCE_WORDS])
            if run not in given_words:
                sentences.add(run)
    return {"numbers": numbers, "lists": lists, "formulas": {f for f in formulas if len(f.strip("$")) >= 10},
            "words": words, "sentences": sentences}


def _cell_text(cell) -> str:
    parts = [cell.source]
    for out in cell.get("outputs", []):
        parts.append(out.get("text", ""))
        for kind, value in out.get("data", {}).items():
            if kind.startswith("text/"):
                parts.append(value if isinstance(value, str) else "".join(value))
    return "\n".join(parts)


def leaks(instructor, student, name: str = "notebook") -> list[str]:
    """The tokens of ``instructor``'s written answers found in ``student`` (an executed copy)."""
    kept = [c for c in instructor.cells if not is_instructor_only(c)]
    given_code = "\n".join(c.source for c in student.cells if c.cell_type == "code")
    lesson = name[:2]
    given_quiz = "\n".join(q + " " + " ".join(o.values()) for qid, (q, o, _) in QUIZZES.items() if qid.startswith(lesson + "."))
    given_quiz += "\n".join(_cell_text(c) for c in student.cells if c.cell_type == "code" and ("checks.check_" in c.source or "checks.quiz(" in c.source))
    given_quiz += "\n".join(c.source for c in student.cells if c.cell_type == "markdown" and c.source.startswith("## Knowledge check"))
    background = "\n".join(strip_answers(c.source) for c in instructor.cells if c.cell_type == "markdown")
    data = "\n".join(_cell_text(c) for c in kept if c.cell_type == "code")
    text = "\n".join(_cell_text(c) for c in student.cells)
    flat_text, words_text = _norm(text), " ".join(w.lower() for w in re.findall(r"[A-Za-z]+", MATH.sub(" ", text)))
    lists_text = _int_lists(text)
    # A number counts where the student copy shows it: in any source, or in an output that the same cell
    # of the instructor copy prints too (a cell that prints an answer does so in both copies; the tests run
    # the student copy in SMOKE mode, whose trained numbers differ, and a coincidence there is no leak).
    by_id = {c.get("id"): _cell_text(c)[len(c.source):] for c in instructor.cells if c.cell_type == "code"}
    numbers_text = set(NUMBER.findall("\n".join(c.source for c in student.cells)))
    for c in student.cells:
        if c.cell_type == "code":
            printed = set(NUMBER.findall(_cell_text(c)[len(c.source):]))
            numbers_text |= printed & set(NUMBER.findall(by_id.get(c.get("id"), "")))
    found = []
    for index, cell in enumerate(kept):
        if cell.cell_type != "markdown":
            continue
        for region in solution_regions(cell.source, f"{name}, cell {index}"):
            tokens = answer_tokens(region, strip_answers(cell.source) + given_code + given_quiz, background, data)
            found += [f"number {t}" for t in tokens["numbers"] if t in numbers_text]
            found += [f"list {t}" for t in tokens["lists"] if t in lists_text]
            found += [f"formula {t}" for t in tokens["formulas"] if t in flat_text]
            found += [f"word {t}" for t in tokens["words"] if re.search(rf"\b{re.escape(t)}\b", text.lower())]
            found += [f"sentence {t!r}" for t in tokens["sentences"] if t in words_text]
    return found


def assert_no_written_answer(instructor, student, name: str = "notebook") -> None:
    found = leaks(instructor, student, name)
    assert not found, f"{name}: written answers in the student copy: {found[:20]}"


# ------------------------------------------------------------------------ the helpers themselves
def _lesson(*cells):
    return nbformat.v4.new_notebook(cells=list(cells))


REGION = ("**(iii)** Which subsets of four fingers are in form closure?\n<!-- ### BEGIN SOLUTION -->\n"
          "The subsets **{1, 3, 4, 5}** and $\\{1, 2, 3, 4\\}$ are in form closure: their labelled regions are empty, "
          "so $\\mu_{\\min} = c / h = 0.5$ at the homework's numbers.\n<!-- ### END SOLUTION -->")


def test_tokens_of_a_region():
    tokens = answer_tokens(solution_regions(REGION)[0])
    assert tokens["numbers"] == {"0.5"}
    assert tokens["lists"] == {(1, 3, 4, 5), (1, 2, 3, 4)}
    assert "\\mu_{\\min}=c/h=0.5" in {f.strip("$") for f in tokens["formulas"]}
    assert "labelled" not in tokens["words"] and "their labelled regions are empty so at" in tokens["sentences"]


def test_a_leak_is_found_in_markdown_and_in_outputs():
    v4 = nbformat.v4
    instructor = _lesson(v4.new_markdown_cell(REGION), v4.new_code_cell("x = 1"))
    student = student_notebook(instructor, "02", "02_demo.ipynb")
    assert leaks(instructor, student, "02_demo.ipynb") == []
    student.cells[1].outputs = [v4.new_output("stream", text="without finger 2: [1, 3, 4, 5] closure True\n")]
    assert leaks(instructor, student, "02_demo.ipynb") == ["list (1, 3, 4, 5)"]
    student.cells.append(v4.new_markdown_cell("Recall: their labelled regions are empty, so at the homework's numbers mu = 0.5."))
    found = leaks(instructor, student, "02_demo.ipynb")
    assert "number 0.5" in found and any(f.startswith("sentence") for f in found)


def test_given_tokens_are_not_leaks():
    v4 = nbformat.v4
    instructor = _lesson(v4.new_markdown_cell(REGION), v4.new_code_cell("h, c = 0.5, 0.25"))
    student = student_notebook(instructor, "02", "02_demo.ipynb")
    student.cells[1].outputs = [v4.new_output("stream", text="h = 0.5\n")]
    assert leaks(instructor, student, "02_demo.ipynb") == []  # 0.5 is the lesson's data here


def test_a_smoke_run_number_in_an_output_is_not_a_leak_but_in_prose_it_is():
    v4 = nbformat.v4
    instructor = _lesson(v4.new_markdown_cell(REGION), v4.new_code_cell("print(loss)"))
    instructor.cells[1].outputs = [v4.new_output("stream", text="loss 0.41\n")]
    student = student_notebook(instructor, "02", "02_demo.ipynb")
    student.cells[1].outputs = [v4.new_output("stream", text="loss 0.5\n")]  # 2 epochs in SMOKE mode: by chance
    assert leaks(instructor, student, "02_demo.ipynb") == []
    student.cells.append(v4.new_markdown_cell("Hint: mu is 0.5 here."))
    assert leaks(instructor, student, "02_demo.ipynb") == ["number 0.5"]


# ------------------------------------------------------------------ what a copy removes (issue 26)
def _defined_names(source: str) -> set:
    """Names a code cell binds at top level (``def``, ``class``, assignments, imports)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # IPython magics
        tree = ast.parse("\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                names |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
    return names


def exercises_of(nb, lesson: str) -> set:
    """The exercises of a lesson, as ``answers:`` tags name them: its checks and its written answers' grade ids."""
    from gradelib.course.assignments import nbgrader_notebook

    checks_called = set(re.findall(r"checks\.(check_\w+)\(", "\n".join(c.source for c in nb.cells if c.cell_type == "code")))
    written = {c.metadata["nbgrader"]["grade_id"] for c in nbgrader_notebook(nb, lesson).cells
               if c.metadata.get("nbgrader", {}).get("grade") and c.cell_type == "markdown"}
    return checks_called | written


LESSONS = [p for p in lessons() if p.stem != "00_course_map"]


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_a_copy_removes_only_cells_that_answer_a_named_exercise(path):
    from gradelib.course.assignments import ANSWERS_TAG, answers_of

    nb = nbformat.read(path, as_version=4)
    legacy = [i for i, c in enumerate(nb.cells) if "instructor-only" in c.metadata.get("tags", [])]
    assert not legacy, f"cells {legacy} still carry the old 'instructor-only' tag: tag a cell that answers an exercise answers:<exercise>, keep the rest"
    known = exercises_of(nb, path.stem[:2])
    for i, cell in enumerate(nb.cells):
        for exercise in answers_of(cell):
            assert exercise in known, f"cell {i}: {ANSWERS_TAG}{exercise} names no exercise of the lesson (known: {sorted(known)})"


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_no_kept_markdown_names_what_only_a_removed_cell_defines(path):
    from gradelib.course.assignments import answers_of

    nb = nbformat.read(path, as_version=4)
    removed = set().union(*[_defined_names(c.source) for c in nb.cells if c.cell_type == "code" and answers_of(c)] or [set()])
    kept = set().union(*[_defined_names(c.source) for c in nb.cells if c.cell_type == "code" and not answers_of(c)] or [set()])
    only_removed = {n for n in removed - kept if len(n) > 2}
    student = student_notebook(nb, path.stem[:2], path.name)
    named = [(i, n) for i, c in enumerate(student.cells) if c.cell_type == "markdown"
             for n in re.findall(r"`([A-Za-z_][A-Za-z0-9_]*)(?:\(\))?`", c.source) if n in only_removed]
    assert not named, f"markdown of the student copy names what only removed cells define: {named}"


MARKED = {"01_wrenches_and_friction_cones", "02_form_closure", "03_force_closure", "04_grasp_force_optimization",
          "05_learning_intuitive_physics", "06_grasp_quality_metrics", "07_grasp_planning_on_meshes",
          "08_antipodal_grasps_from_point_clouds", "09_force_and_impedance_control", "10_visual_servoing",
          "11_simulated_grasp_trials", "12_robust_grasp_planning_at_scale"}
"""Lessons whose written answers are marked (issue 14, section 1); the others are expected to fail until marked."""

@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_marked_lessons_have_written_answer_regions(path):
    nb = nbformat.read(path, as_version=4)
    regions = [r for c in nb.cells if c.cell_type == "markdown" for r in solution_regions(c.source)]
    if path.stem in MARKED:
        assert regions and all(r.strip() for r in regions)
        assert len(leaks(nb, nb, path.name)) >= 10 * len(regions) // 2  # the tokens are not vacuous: the instructor copy is full of them
