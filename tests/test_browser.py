"""A newcomer's JupyterLab session in a real browser (headless Chromium driven by Playwright).

Starts JupyterLab from the course environment on a loopback port with a token, in a temporary
copy of the lessons (JupyterLab autosaves; the committed notebooks are never touched), opens
lesson 03, runs all cells, waits for the kernel to go idle, asserts that no cell has an error
output (by output type), moves the friction slider of the closure widget and asserts that the
verdict and the figure changed, and takes a screenshot into build/browser/. Then it renders a
lesson to HTML and asserts, in the browser, that every figure in the page loaded.

Needs Debian's ``chromium`` (/usr/bin/chromium). When it is missing the test installs it with
apt-get if it runs as root (as CI does), and otherwise skips with a message saying so.
"""

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
SHOTS = ROOT / "build" / "browser"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


def ensure_chromium():
    if CHROMIUM.exists():
        return
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        pytest.skip("Debian's chromium is not installed and this user cannot apt-get install it")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "update", "-qq"], check=False, capture_output=True, env=env, timeout=300)
    done = subprocess.run(["apt-get", "install", "-y", "-qq", "chromium"], capture_output=True, text=True, env=env, timeout=600)
    if done.returncode != 0 or not CHROMIUM.exists():
        pytest.skip(f"could not install chromium with apt-get: {done.stderr[-300:]}")


@pytest.fixture(scope="module")
def browser():
    ensure_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    work = tmp_path_factory.mktemp("lab")
    for nb in [*(ROOT / "notebooks").glob("0[0-4]_*.ipynb"), *(ROOT / "notebooks").glob("07_*.ipynb")]:
        shutil.copy(nb, work)
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()
    token = secrets.token_hex(16)
    jupyter = Path(sys.executable).with_name("jupyter")
    # user settings for this server only: no news pop-up, and every cell in the DOM (JupyterLab 4
    # otherwise renders only the cells in view, and the widget could not be found)
    settings = work / "lab-settings"
    for ext, name, body in [("@jupyterlab/apputils-extension", "notification", '{"fetchNews": "false", "checkForUpdates": false}'),
                            ("@jupyterlab/notebook-extension", "tracker", '{"windowingMode": "none"}')]:
        (settings / ext).mkdir(parents=True, exist_ok=True)
        (settings / ext / f"{name}.jupyterlab-settings").write_text(body)
    log = open(work / "lab.log", "w")
    proc = subprocess.Popen(
        [str(jupyter), "lab", "--no-browser", "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
         f"--IdentityProvider.token={token}", "--ServerApp.allow_root=True", "--LabApp.expose_app_in_browser=True",
         f"--ServerApp.root_dir={work}", "--LabApp.news_url="],
        stdout=log, stderr=subprocess.STDOUT,
        env=dict(os.environ, GRADELIB_FAST="1", JUPYTERLAB_SETTINGS_DIR=str(settings), JUPYTERLAB_WORKSPACES_DIR=str(work / "ws")))
    url = f"http://127.0.0.1:{port}"
    for _ in range(120):
        try:
            urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=1)
            break
        except OSError:
            time.sleep(0.25)
    else:
        proc.terminate()
        pytest.fail("JupyterLab did not start: " + (work / "lab.log").read_text()[-1000:])
    yield url, token
    proc.terminate()
    proc.wait(timeout=20)


KERNEL_IDLE = ("() => { const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;"
               " const k = w && w.sessionContext && w.sessionContext.session && w.sessionContext.session.kernel;"
               " return !!k && k.status === 'idle'; }")
ERRORS = """() => { const nb = window.jupyterapp.shell.currentWidget.content; let errors = 0, cells = 0, run = 0;
  for (let i = 0; i < nb.model.cells.length; i++) { const c = nb.model.cells.get(i); if (c.type !== 'code') continue; cells++;
    if (c.executionCount) run++;
    for (let j = 0; j < c.outputs.length; j++) { if (c.outputs.get(j).type === 'error') errors++; } }
  return {errors, cells, run}; }"""


def _run_in_lab(browser, lab, notebook: str, timeout: int):
    """Open ``notebook`` in the lab fixture's JupyterLab, run all its cells, assert none errs; returns the page."""
    url, token = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1100})
    page.goto(f"{url}/lab/tree/{notebook}?token={token}")
    page.wait_for_function(KERNEL_IDLE, timeout=90_000)
    ok = page.evaluate("async () => await window.jupyterapp.commands.execute('notebook:run-all-cells')")
    page.wait_for_function(KERNEL_IDLE, timeout=timeout)
    state = page.evaluate(ERRORS)
    assert ok is True and state["errors"] == 0 and state["run"] == state["cells"] > 10, state
    return page


def _drag_turns_a_lab_view(page):
    """At least two 3-D views are in the notebook; one drawn (WebGL canvas, real size) turns when dragged."""
    selector = ".jp-OutputArea-output.js-plotly-plot"
    page.wait_for_function(f"() => document.querySelectorAll('{selector}').length >= 2", timeout=120_000)
    # JupyterLab lays an output out when it is in view: keep scrolling a view into the middle until one is drawn
    # (a WebGL canvas, a real size), and mark it
    page.wait_for_function("""(sel) => { const views = [...document.querySelectorAll(sel)];
        for (const e of views) { const r = e.getBoundingClientRect();
          if (r.height > 100 && r.width > 100 && e.querySelector('canvas') && r.top >= 0 && r.bottom <= window.innerHeight) {
            e.setAttribute('data-drawn-view', '1'); return true; } }
        const k = Math.floor(Date.now() / 3000) % views.length; views[k].scrollIntoView({block: 'center'}); return false; }""",
                           arg=selector, timeout=240_000, polling=500)
    drawn = "[data-drawn-view]"
    before = _camera(page, drawn)
    _drag(page, page.locator(drawn).first)
    page.wait_for_function(f"() => JSON.stringify({CAMERA_JS % drawn}) !== {json.dumps(json.dumps(before))}", timeout=30_000)


def test_lesson_runs_and_widget_reacts_in_jupyterlab(browser, lab):
    page = _run_in_lab(browser, lab, "03_force_closure.ipynb", timeout=180_000)
    page.wait_for_function("() => [...document.querySelectorAll('.widget-html-content')].some(e => e.innerText.includes('closure'))",
                           timeout=60_000)
    widget = page.locator(".widget-vbox").filter(has=page.locator(".widget-slider")).first
    widget.scroll_into_view_if_needed()
    verdict = widget.locator(".widget-html-content").filter(has_text="closure").first
    before_text = verdict.inner_text()
    before_img = widget.locator("img").first.get_attribute("src")
    assert "not force closure" in before_text  # three frictionless contacts
    handle = widget.locator(".widget-slider").last.locator(".noUi-handle")
    handle.focus()
    handle.press("End")  # the slider's keyboard: mu from 0.00 to its maximum, one value sent to the kernel
    page.wait_for_function("(t) => { const e = document.querySelectorAll('.widget-html-content'); return [...e].some(x => x.innerText !== t); }",
                           arg=before_text, timeout=30_000)
    page.wait_for_function(KERNEL_IDLE, timeout=60_000)
    after_text = verdict.inner_text()
    after_img = widget.locator("img").first.get_attribute("src")
    assert after_text != before_text and after_text.startswith("force closure")
    assert after_img and after_img != before_img
    # the 3-D wrench-space views (plotly, drawn by the jupyterlab-plotly extension from the plotly wheel): a drag turns one
    _drag_turns_a_lab_view(page)
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "03_force_closure_jupyterlab.png"))
    page.close()


def test_lesson_07_mesh_view_turns_in_jupyterlab(browser, lab):
    """Lesson 07 run in JupyterLab: its 3-D views of the lab's meshes draw (WebGL) and a drag turns the camera."""
    page = _run_in_lab(browser, lab, "07_grasp_planning_on_meshes.ipynb", timeout=600_000)
    _drag_turns_a_lab_view(page)
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "07_mesh_view_jupyterlab.png"))
    page.close()


CAMERA_JS = "(document.querySelector('%s')._fullLayout.scene._scene.getCamera().eye)"


def _camera(page, selector):
    return page.evaluate(f"() => {CAMERA_JS % selector}")


def _drag(page, locator):
    """Drag across the middle of a plotly 3-D view in small steps (plotly's orbit control follows mouse moves)."""
    box = locator.bounding_box()
    x, y = box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.45  # inside the first scene of a two-scene view
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 11):
        page.mouse.move(x + 12 * i, y + 3 * i)
        page.wait_for_timeout(30)
    page.mouse.up()


def test_rendered_html_page_loads_its_figures(browser, tmp_path):
    lesson = ROOT / "notebooks" / "01_wrenches_and_friction_cones.ipynb"
    out = subprocess.run([sys.executable, "-m", "nbconvert", "--to", "html", "--output-dir", str(tmp_path), str(lesson)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-1000:]
    page = browser.new_page()
    page.goto((tmp_path / f"{lesson.stem}.html").as_uri())
    page.wait_for_load_state("load")
    images = page.evaluate("() => [...document.images].map(i => ({ok: i.complete && i.naturalWidth > 0}))")
    assert len(images) >= 3 and all(i["ok"] for i in images), images
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "01_rendered_html.png"), full_page=False)
    page.close()


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The course website rendered from the committed notebooks' stored outputs (nothing executed)."""
    from gradelib.course.build import build_site

    return build_site(ROOT / "notebooks", tmp_path_factory.mktemp("site") / "html")


def _offline_page(browser):
    """A page whose every non-file request is refused and recorded, and whose console errors are kept."""
    context = browser.new_context(offline=True)
    page = context.new_page()
    page.set_default_timeout(240_000)  # a page with 3-D views parses 4.7 MB of plotly.js and draws WebGL in software
    page.blocked, page.console_errors = [], []
    page.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file:")
               else (page.blocked.append(route.request.url), route.abort()))
    page.on("console", lambda m: page.console_errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: page.console_errors.append(str(e)))
    return context, page


MATH_DONE = "() => typeof MathJax === 'undefined' || !!(MathJax.startup && MathJax.startup.promise && window.__mathDone)"
WAIT_MATH = "() => { if (typeof MathJax !== 'undefined' && MathJax.startup && MathJax.startup.promise) MathJax.startup.promise.then(() => { window.__mathDone = true; }); }"


AXE = Path(sys.prefix) / "share" / "axe-core-4.14.1" / "axe.min.js"
# preload: false, or axe fetches every stylesheet by XMLHttpRequest, which file:// pages refuse (console errors)
AXE_RUN = ("async () => (await axe.run(document, {preload: false, runOnly: {type: 'tag', values: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa']}}))"
           ".violations.map(v => ({id: v.id, impact: v.impact, nodes: v.nodes.length, html: v.nodes[0].html.slice(0, 200)}))")
VIEW_PAGES = ("01_wrenches_and_friction_cones", "03_force_closure", "06_grasp_quality_metrics", "07_grasp_planning_on_meshes",
              "08_antipodal_grasps_from_point_clouds", "10_visual_servoing", "11_simulated_grasp_trials")
VIEWS_DRAWN = ("() => [...document.querySelectorAll('.gradelib-view3d-plot')].every(e => e._fullLayout && "
               "e.querySelectorAll('canvas').length > 0)")


def test_site_accessibility_axe_alt_text_and_math(browser, site):
    """axe-core (pinned, npm) at WCAG 2.1 A/AA on every page: no violation; figures say what they show; math has MathML."""
    if not AXE.is_file():
        pytest.fail(f"axe-core not found at {AXE}: run `make env` (it unpacks npm's axe-core there)")
    context, page = _offline_page(browser)
    report = {}
    for html_page in sorted(site.parent.glob("*.html")):
        page.goto(html_page.as_uri())
        page.wait_for_load_state("load")
        page.evaluate(WAIT_MATH)
        page.wait_for_function(MATH_DONE, timeout=60_000)
        if page.locator(".gradelib-view3d-plot").count():
            page.wait_for_function(VIEWS_DRAWN, timeout=120_000)
        page.add_script_tag(path=str(AXE))
        violations = page.evaluate(AXE_RUN)
        if violations:
            report[html_page.name] = violations
        alts = page.evaluate("() => [...document.querySelectorAll('article img')].map(i => i.getAttribute('alt') || '')")
        assert all(len(a.split()) >= 8 and "_images/" not in a for a in alts), f"{html_page.name}: figure without alt text: {alts}"
        math = page.evaluate("() => [document.querySelectorAll('mjx-container').length, document.querySelectorAll('mjx-container mjx-assistive-mml math').length]")
        assert math[0] == math[1], f"{html_page.name}: {math[0] - math[1]} formulas without assistive MathML"
    assert report == {}, report
    assert page.blocked == [], f"the site asked the network for {page.blocked[:5]}"
    assert page.console_errors == [], page.console_errors[:5]
    context.close()


def test_site_3d_views_render_offline_and_turn(browser, site):
    """Every 3-D view draws (WebGL canvas) from the site's own plotly.js; a drag and the arrow keys turn it."""
    context, page = _offline_page(browser)
    for stem in VIEW_PAGES:
        page.goto((site.parent / f"{stem}.html").as_uri())
        page.wait_for_load_state("load")
        assert page.locator(".gradelib-view3d-plot").count() >= 1, f"{stem}: no 3-D view"
        page.wait_for_function(VIEWS_DRAWN, timeout=120_000)
        view = page.locator(".gradelib-view3d-plot").first
        view.scroll_into_view_if_needed()
        before = _camera(page, ".gradelib-view3d-plot")
        _drag(page, view)
        page.wait_for_timeout(300)
        dragged = _camera(page, ".gradelib-view3d-plot")
        assert dragged != before, f"{stem}: a drag did not turn the view"
        view.focus()
        page.keyboard.press("ArrowLeft")  # turns the view; the site's arrow-key page navigation must not see it
        page.wait_for_timeout(500)
        assert Path(page.url).stem == stem, "an arrow key in the view left the page"
        assert _camera(page, ".gradelib-view3d-plot") != dragged, f"{stem}: the arrow key did not turn the view"
        SHOTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(SHOTS / f"site_{stem}_view.png"))
    # lesson 11 (the page open now): the holding lift's time slider moves the drawn bar up by the recorded rise
    held = page.locator(".gradelib-view3d-plot").filter(has=page.locator(".slider-container")).first
    held.scroll_into_view_if_needed()
    mean_z = "(el) => { const z = el.data[0].z; return z.reduce((a, b) => a + b, 0) / z.length; }"
    z0 = held.evaluate(mean_z)
    held.evaluate("(el) => { const s = el.layout.sliders[0].steps; return window.Plotly.animate(el, [s[s.length - 1].args[0][0]], "
                  "{mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}}); }")
    page.wait_for_timeout(500)
    z1 = held.evaluate(mean_z)
    assert 0.09 < z1 - z0 < 0.11, f"the held bar's drawn height changed by {z1 - z0:.4f} m, not the 10 cm lift"
    # and by the slider itself, dragged back to its first step from the keyboard-free mouse: the bar goes down again
    rail = held.locator(".slider-rail-rect").first
    box = rail.bounding_box()
    page.mouse.click(box["x"] + 2, box["y"] + box["height"] / 2)
    page.wait_for_timeout(800)
    assert held.evaluate(mean_z) < z0 + 0.01, "the slider did not bring the bar back to the first frame"
    scripts = [s for s in page.evaluate("() => [...document.scripts].map(s => s.src)") if "plotly" in s]
    assert len(scripts) == 1 and scripts[0].split("?")[0].endswith("_static/plotly/plotly.min.js"), scripts
    assert page.blocked == [], f"the site asked the network for {page.blocked[:5]}"
    assert page.console_errors == [], page.console_errors[:5]
    context.close()


def test_site_offline_navigation_math_search_and_images(browser, site):
    from gradelib.course.build import lessons

    stems = [p.stem for p in lessons(ROOT / "notebooks")]
    context, page = _offline_page(browser)
    page.goto(site.as_uri())
    page.wait_for_load_state("load")
    landing = page.inner_text("article").replace("\u2019", "'")
    assert "instructor's edition" in landing and "learning objectives" in landing.lower()
    assert all(page.locator(f"nav a[href='{s}.html']").count() >= 1 for s in stems), "sidebar lists every lesson"
    page.goto((site.parent / f"{stems[0]}.html").as_uri())
    visited, rendered_math = [], 0
    while True:
        page.wait_for_load_state("load")
        page.wait_for_function("() => document.readyState === 'complete'")  # deferred scripts (MathJax) have run
        page.evaluate(WAIT_MATH)
        page.wait_for_function(MATH_DONE, timeout=30_000)
        stem = Path(page.url).stem
        visited.append(stem)
        text = page.inner_text("article")
        assert "$$" not in text and "\\frac" not in text and "\\(" not in text, f"{stem}: raw LaTeX in the visible text"
        rendered_math += page.locator("mjx-container").count()
        images = page.evaluate("() => [...document.querySelectorAll('article img')].map(i => i.complete && i.naturalWidth > 0)")
        assert all(images), f"{stem}: an image did not load"
        following = page.locator("a.right-next")
        if following.count() == 0:
            break
        following.first.click()
    assert visited == stems, visited
    assert rendered_math > 0
    page.goto((site.parent / "search.html").as_uri() + "?q=force+closure")
    page.wait_for_function("() => document.querySelectorAll('#search-results li').length > 0", timeout=30_000)
    hits = page.evaluate("() => [...document.querySelectorAll('#search-results li a')].map(a => a.getAttribute('href'))")
    assert any("03_force_closure" in h for h in hits), hits
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.goto((site.parent / "04_grasp_force_optimization.html").as_uri())
    page.wait_for_load_state("load")
    page.evaluate(WAIT_MATH)
    page.wait_for_function(MATH_DONE, timeout=30_000)
    page.screenshot(path=str(SHOTS / "site_04.png"))
    assert page.blocked == [], f"the site asked the network for {page.blocked[:5]}"
    assert page.console_errors == [], page.console_errors[:5]
    context.close()
