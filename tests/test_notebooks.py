"""The committed lessons: stored as clean runs, with the figures they claim in figures/."""

import json
import re
from pathlib import Path

import pytest

from gradelib.course.build import lessons, notebook_problems

ROOT = Path(__file__).resolve().parents[1]
LESSONS = lessons(ROOT / "notebooks")
EXPECTED = [
    "00_course_map",
    "01_wrenches_and_friction_cones",
    "02_form_closure",
    "03_force_closure",
    "04_grasp_force_optimization",
    "05_learning_intuitive_physics",
    "06_grasp_quality_metrics",
    "07_grasp_planning_on_meshes",
    "08_antipodal_grasps_from_point_clouds",
    "09_force_and_impedance_control",
    "10_visual_servoing",
    "11_simulated_grasp_trials",
    "12_robust_grasp_planning_at_scale",
]


def test_lessons_present_in_order():
    stems = [p.stem for p in LESSONS]
    assert stems[: len(EXPECTED)] == EXPECTED


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_notebook_is_a_clean_top_to_bottom_run(path):
    assert notebook_problems(path) == []


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_lesson_has_objectives_time_and_checked_cells(path):
    nb = json.loads(path.read_text())
    text = "\n".join("".join(c["source"]) for c in nb["cells"])
    assert "Learning objectives" in text and "Expected time" in text
    assert "# NBVAL_CHECK_OUTPUT" in text
    if path.stem != "00_course_map":
        assert text.count("### BEGIN SOLUTION") == text.count("### END SOLUTION") >= 1
        assert "checks.check_" in text


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.stem)
def test_claimed_figures_are_committed(path):
    text = path.read_text()
    names = re.findall(r'save_figure\(fig, \\"([a-z0-9_\-]+)\\"\)', text)
    if path.stem != "00_course_map":
        assert names, "every lesson after 00 saves at least one figure"
    for name in names:
        assert (ROOT / "figures" / f"{name}.png").is_file(), f"{name}.png missing: run make course"


def test_checked_cells_free_of_noise():
    for path in LESSONS:
        nb = json.loads(path.read_text())
        for cell in nb["cells"]:
            if cell["cell_type"] == "code" and "NBVAL_CHECK_OUTPUT" in "".join(cell["source"]):
                for out in cell.get("outputs", []):
                    assert out.get("name") != "stderr", f"{path.stem}: stderr in a checked cell"
                    assert "image/png" not in out.get("data", {}), f"{path.stem}: figure in a checked cell"


def test_no_lesson_reads_outside_the_repository():
    """Lessons use the shipped data/ (gradelib.shipped_data); no cell names a folder beside the repository."""
    for path in LESSONS:
        for cell in json.loads(path.read_text())["cells"]:
            source = "".join(cell["source"])
            assert "shared/data" not in source and "REFERENCE_DATA" not in source, f"{path.stem}: {source[:60]}"
            assert "local-only" not in cell.get("metadata", {}).get("tags", []), path.stem


# ---------------------------------------------------------------- mathematics typeset (issue 16)
import ast  # noqa: E402

CODE_SPAN = re.compile(r"(?<!`)(`+)(?!`)(.+?)(?<!`)\1(?!`)", re.S)
MATH = re.compile(r"\$\$.+?\$\$|\$[^$\n]+?\$", re.S)
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
ASCII_FORMULA = re.compile(r"<=|>=|(?<![\w\\])sqrt\(|\+-|\w\^[\w({-]|\)\^")
TOP_DIRS = {"notebooks", "gradelib", "data", "figures", "tests", "benchmarks", "build", "site-packages", "phys101", "source", "release"}
COMMANDS = ("make ", "python ", "pip ", "pytest ", "git ", "jupyter ", "nbgrader ", "npm ", ".venv/", "bash ", "apt-get ", "export ", "cd ")
PATH = re.compile(r"^[\w.~-]*(/[\w.*<>{}-]+)*/?$|^[\w*<>{}-]+\.(py|ipynb|npz|md|json|png|ply|obj|log|txt|csv|toml|cfg|html|sqlite|whl)$")


def is_code_name(span: str) -> bool:
    """A Python identifier, attribute chain, call, subscript, keyword argument, literal, path or command."""
    s = span.strip()
    if not s or s.startswith(COMMANDS + ("#",)) or re.fullmatch(r"[A-Z_][A-Z0-9_]*=\S*|\w+\.", s):
        return True
    looks_like_path = s.endswith("/") or s.startswith((".", "~")) or "." in s.rsplit("/", 1)[-1] or s.split("/")[0] in TOP_DIRS
    if ("/" in s or s.startswith(".")) and " " not in s and looks_like_path and PATH.match(s):
        return True
    if "^" in s:
        return False
    try:
        node = ast.parse(s, mode="eval").body
    except SyntaxError:
        try:  # a keyword argument or a small statement (``norm="Linf"``, ``import x``, ``raise E()``)
            stmt = ast.parse(s).body
        except SyntaxError:
            return False
        return len(stmt) == 1 and isinstance(stmt[0], (ast.Assign, ast.Import, ast.ImportFrom, ast.Raise, ast.Expr, ast.FunctionDef, ast.Return))
    try:
        ast.literal_eval(node)
        return True
    except (ValueError, SyntaxError, TypeError):
        pass
    if isinstance(node, (ast.Tuple, ast.List)) and node.elts:  # (w, x, y, z): a tuple of names
        return all(is_code_name(ast.unparse(e)) for e in node.elts)
    while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call, ast.Starred)):
        if isinstance(node, ast.Call):
            node = node.func
        else:
            node = node.value
    return isinstance(node, ast.Name)


def typeset_problems(path: Path) -> list[str]:
    """Inline code that is mathematics, and ASCII formulas in prose, in a lesson's markdown."""
    problems = []
    for cell in json.loads(path.read_text())["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        text = FENCE.sub("", "".join(cell["source"]))
        text = MATH.sub("", text)
        for _, span in CODE_SPAN.findall(text):
            if not is_code_name(span):
                problems.append(f"code span that is mathematics: `{span}`")
        prose = CODE_SPAN.sub("", text)
        prose = re.sub(r"<[^>]+>", "", prose)  # HTML tags
        for m in ASCII_FORMULA.finditer(prose):
            problems.append(f"ASCII formula in prose: ...{prose[max(0, m.start() - 30):m.end() + 30]!r}...")
    return problems


def test_code_name_classifier():
    names = ["gradelib.socp", "is_in_force_closure", "checks.check_wrench(my_wrench)", "z['tip_poses']", "norm=\"Linf\"",
             "(0, None)", "0.5", "True", "make test", "data/lab/pawn.ply", "GRADELIB_FAST=1", "lesson_summary.py", "raise NotImplementedError()",
             ".venv", "build/", "### BEGIN SOLUTION", "self.", "(w, x, y, z)"]
    maths = ["||f_t|| <= mu f_n", "(W/2) sqrt(1 + 1/mu^2)", "f x p", "c/h", "mu cos(pi/m)", "G f = -w", "x^2", "1 - cos(pi/m)", "m/s^2", "a/b"]
    assert all(is_code_name(s) for s in names), [s for s in names if not is_code_name(s)]
    assert not any(is_code_name(s) for s in maths), [s for s in maths if is_code_name(s)]


@pytest.mark.parametrize("path", LESSONS, ids=[p.stem for p in LESSONS])
def test_lesson_mathematics_is_typeset(path):
    problems = typeset_problems(path)
    assert not problems, f"{len(problems)} problems:\n" + "\n".join(problems[:40])
