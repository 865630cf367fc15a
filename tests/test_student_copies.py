"""Student copies ask instead of answer (issue 14, section 1).

Two properties of every lesson's student copy:

* **no written answer leaks**: tokens derived automatically from each written-answer region of
  the instructor copy (its numbers, integer set lists such as ``{1, 2, 3, 4}``, LaTeX formulas,
  runs of seven words of its sentences, long distinctive words) appear nowhere in the executed student copy, sources and
  outputs. ``tests/test_release.py`` executes the student copies once and calls
  :func:`assert_no_written_answer` on them; the helpers are tested here on small notebooks.
* **no student cell calls the function an exercise asks for**: exercise ``checks.check_x(my_f)``
  asks the student to write ``my_f``; its ``gradelib`` counterpart (``f``, found in the
  ``gradelib`` modules) must not be referenced by any code cell of the student copy (such cells
  use the student's function or are tagged ``instructor-only``).

Tokens a student is given anyway are not answers: those in the question (the text of the
region's cell outside the region), in the student copy's code sources (the data of the lesson),
in the lesson's knowledge checks (questions and options, in gradelib and in the lesson's
"Knowledge check" cell) and in what the checks print before an attempt (their case labels).
"""

import ast
import importlib
import pkgutil
import re

import nbformat
import pytest

import gradelib
from gradelib.checks import QUIZZES
from gradelib.course import lessons
from gradelib.release import is_instructor_only, solution_regions, strip_answers, student_notebook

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
    student = student_notebook(instructor, "02_demo.ipynb")
    assert leaks(instructor, student, "02_demo.ipynb") == []
    student.cells[1].outputs = [v4.new_output("stream", text="without finger 2: [1, 3, 4, 5] closure True\n")]
    assert leaks(instructor, student, "02_demo.ipynb") == ["list (1, 3, 4, 5)"]
    student.cells.append(v4.new_markdown_cell("Recall: their labelled regions are empty, so at the homework's numbers mu = 0.5."))
    found = leaks(instructor, student, "02_demo.ipynb")
    assert "number 0.5" in found and any(f.startswith("sentence") for f in found)


def test_given_tokens_are_not_leaks():
    v4 = nbformat.v4
    instructor = _lesson(v4.new_markdown_cell(REGION), v4.new_code_cell("h, c = 0.5, 0.25"))
    student = student_notebook(instructor, "02_demo.ipynb")
    student.cells[1].outputs = [v4.new_output("stream", text="h = 0.5\n")]
    assert leaks(instructor, student, "02_demo.ipynb") == []  # 0.5 is the lesson's data here


def test_a_smoke_run_number_in_an_output_is_not_a_leak_but_in_prose_it_is():
    v4 = nbformat.v4
    instructor = _lesson(v4.new_markdown_cell(REGION), v4.new_code_cell("print(loss)"))
    instructor.cells[1].outputs = [v4.new_output("stream", text="loss 0.41\n")]
    student = student_notebook(instructor, "02_demo.ipynb")
    student.cells[1].outputs = [v4.new_output("stream", text="loss 0.5\n")]  # 2 epochs in SMOKE mode: by chance
    assert leaks(instructor, student, "02_demo.ipynb") == []
    student.cells.append(v4.new_markdown_cell("Hint: mu is 0.5 here."))
    assert leaks(instructor, student, "02_demo.ipynb") == ["number 0.5"]


# ------------------------------------------------------------------ the function an exercise asks for
def _gradelib_names() -> set:
    names = set()
    for info in pkgutil.walk_packages(gradelib.__path__, "gradelib."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        names |= {n for n, v in vars(module).items() if callable(v) and getattr(v, "__module__", "").startswith("gradelib")}
    return names


def exercise_functions(nb, names=None) -> dict:
    """``{check: gradelib function name}`` for every ``checks.check_x(my_f)`` cell of a lesson.

    The counterpart of ``my_f`` is the ``gradelib`` function ``f``, or the only one whose name
    starts with ``f_`` (``my_two_contact`` -> ``two_contact_force_closure``); an exercise without
    one (``my_min_friction``: the lesson has only a bisection helper) is left out.
    """
    names = _gradelib_names() if names is None else names
    found = {}
    for cell in nb.cells:
        if cell.cell_type == "code":
            for check, student_fn in re.findall(r"checks\.(check_\w+)\(\s*my_(\w+)", cell.source):
                candidates = [student_fn] if student_fn in names else [n for n in names if n.startswith(student_fn + "_")]
                if len(candidates) == 1:
                    found[check] = candidates[0]
    return found


def references(source: str, name: str) -> bool:
    """Whether Python ``source`` refers to ``name`` other than by importing it (a call, an argument)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # IPython magics
        tree = ast.parse("\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))))
    return any((isinstance(node, ast.Name) and node.id == name) or (isinstance(node, ast.Attribute) and node.attr == name)
               for node in ast.walk(tree))


MARKED = {"01_wrenches_and_friction_cones", "02_form_closure", "03_force_closure", "04_grasp_force_optimization",
          "05_learning_intuitive_physics", "06_grasp_quality_metrics", "07_grasp_planning_on_meshes",
          "08_antipodal_grasps_from_point_clouds", "09_force_and_impedance_control", "10_visual_servoing",
          "11_simulated_grasp_trials", "12_robust_grasp_planning_at_scale"}
"""Lessons whose written answers are marked (issue 14, section 1); the others are expected to fail until marked."""

STILL_CALLED = {"05_learning_intuitive_physics": {"build_model": "sections 4-9 train and study the course's network before exercise 3 "
                                                                 "asks for my_build_model (defined at the end, a stub in the copy); "
                                                                 "the cells that print physics.loss and the non-negative variant are "
                                                                 "instructor-only"}}
"""Exercise counterparts a marked lesson's student copy still calls, with the reason (an open point of issue 14:
the release has no student-only cells, so these cells cannot use the student's function and still run)."""

LESSONS = [p for p in lessons() if p.stem != "00_course_map"]


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_no_student_cell_uses_the_function_an_exercise_asks_for(path, request):
    if path.stem not in MARKED:
        request.applymarker(pytest.mark.xfail(reason="lesson not yet marked (issue 14, section 1)", strict=False))
    nb = nbformat.read(path, as_version=4)
    asked = exercise_functions(nb)
    still = STILL_CALLED.get(path.stem, {})
    assert set(still) <= set(asked.values()), f"STILL_CALLED names no exercise of {path.stem}: {set(still) - set(asked.values())}"
    asked = {check: f for check, f in asked.items() if f not in still}
    student = student_notebook(nb, path.name)
    offending = [(index, f) for index, cell in enumerate(student.cells) if cell.cell_type == "code"
                 for f in asked.values() if references(cell.source, f)]
    assert not offending, f"student cells calling the gradelib answer: {offending}"


def test_exercise_functions_are_derived():
    nb = nbformat.read(next(p for p in lessons() if p.stem.startswith("02_")), as_version=4)
    assert exercise_functions(nb) == {"check_form_closure": "is_in_form_closure"}
    nb3 = nbformat.read(next(p for p in lessons() if p.stem.startswith("03_")), as_version=4)
    assert exercise_functions(nb3) == {"check_force_closure": "is_in_force_closure"}  # two_contact_*: two candidates
    assert references("print(is_in_form_closure(n, p))", "is_in_form_closure")
    assert references("list(map(closure.is_in_form_closure, grasps))", "is_in_form_closure")
    assert not references("from gradelib.closure import is_in_form_closure\nmy_is_in_form_closure(n, p)", "is_in_form_closure")


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_marked_lessons_have_written_answer_regions(path):
    nb = nbformat.read(path, as_version=4)
    regions = [r for c in nb.cells if c.cell_type == "markdown" for r in solution_regions(c.source)]
    if path.stem in MARKED:
        assert regions and all(r.strip() for r in regions)
        assert len(leaks(nb, nb, path.name)) >= 10 * len(regions) // 2  # the tokens are not vacuous: the instructor copy is full of them
