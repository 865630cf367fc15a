"""Issue 30: what each interactive 3-D view costs to build, to store and to render.

For each view function of ``gradelib.views3d``, inputs of the size its lesson uses (the pawn scan
and 100 candidates for lesson 07, a 3,000-point cloud for 08, a 61-frame lift for 11, ...):

* build: wall seconds of the view call (median of ``--repeats``), against a named baseline, the
  static figure a lesson would save instead: the same primitives drawn by matplotlib's mplot3d and
  written as PNG by ``gradelib.plotting.save_figure`` (into a temporary folder);
* size: the view's figure JSON and its HTML (what a notebook stores: both, in two mime types);
* render (full run only): seconds from opening each site page to every view on it drawn (WebGL
  canvas present), in headless Chromium with software rendering, pages built by
  ``gradelib.course.build.build_site`` from the committed notebooks into a temporary folder.

    python benchmarks/views3d.py            # about 3 minutes on a loaded 2-core machine
    python benchmarks/views3d.py --smoke    # seconds: one repeat, no site, no browser
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import write_results  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _inputs():
    from gradelib import sim
    from gradelib.checks import square_grasp
    from gradelib.closure import grasp_wrench_matrix
    from gradelib.planning import lab_mesh

    rng = np.random.default_rng(0)
    pawn = lab_mesh("pawn")
    ring = 0.04 * np.stack([np.cos(2 * np.pi * np.arange(3) / 3), np.sin(2 * np.pi * np.arange(3) / 3), np.zeros(3)], 1)
    cloud = rng.normal(size=(3000, 3)) * 0.02
    b = sim.bar()
    _, rec = sim.record_trial(b, sim.approach_frame([0, -0.015, 0], [0, 0.015, 0]), friction=0.5)
    X = np.stack([np.eye(4)] * 300)
    X[:, 2, 3] = np.linspace(1.0, 2.0, 300)
    return {
        "friction_cone_view (01)": dict(mu=0.5, edges=range(3, 13), shown=4),
        "wrench_columns_view (01)": dict(G=grasp_wrench_matrix([[0, 0, 1.0], [0, 0, -1.0]], [[0, 0, -0.05], [0, 0, 0.05]], 0.5, 4)),
        "wrench_space_view, planar (03)": dict(zip(("normals", "points"), square_grasp(0.5, 0.25)), friction_coeffs=[0.6, 0, 0]),
        "wrench_space_view, spatial (06)": dict(normals=-ring / 0.04, points=ring, friction_coeffs=0.5, num_edges=8, torque_scale=0.04),
        "mesh_grasps_view (07)": dict(mesh=pawn, contacts=rng.uniform(-0.03, 0.03, (100, 2, 3)), scores=rng.uniform(size=100),
                                      lab_contacts=rng.uniform(-0.03, 0.03, (5, 2, 3)), lab_lifts=[5, 0, 4, 1, 4]),
        "point_cloud_view (08)": dict(cloud=cloud, normals=-cloud / np.linalg.norm(cloud, axis=1, keepdims=True),
                                      pairs=rng.integers(0, 3000, (300, 2)), chosen=np.array([0, 1]), approach=[0, 0, -1.0],
                                      max_points=1500),
        "servo_view (10)": dict(P_W=np.array([[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0.0]]),
                                runs={"IBVS": {"X_WC": X}, "PBVS": {"X_WC": X[:1].repeat(300, 0)}}),
        "lift_view (11)": dict(recording=rec, parts=b.parts),
    }, pawn, cloud


def _baseline(name, kw, pawn, cloud, folder):
    """The static matplotlib figure of the same primitives, saved as PNG by plotting.save_figure."""
    import matplotlib.pyplot as plt

    from gradelib import plotting

    os.environ["GRADELIB_FIGURE_DIR"] = str(folder)
    fig = plt.figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(projection="3d")
    if name.startswith("mesh_grasps"):
        ax.plot_trisurf(*pawn.vertices.T, triangles=pawn.faces, alpha=0.3)
        for c in kw["contacts"]:
            ax.plot(*c.T)
    elif name.startswith("point_cloud"):
        ax.scatter(*cloud[::2].T, s=1)
    else:
        ax.plot([0, 1], [0, 1], [0, 1])
    plotting.save_figure(fig, "bench_view")
    plt.close(fig)


def _median_seconds(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _render_times(pages):
    from playwright.sync_api import sync_playwright

    from gradelib.course.build import build_site

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        index = build_site(ROOT / "notebooks", Path(tmp) / "html")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox", "--disable-gpu"])
            context = browser.new_context(offline=True)
            for stem in pages:
                page = context.new_page()
                page.set_default_timeout(300_000)
                t = time.perf_counter()
                page.goto((index.parent / f"{stem}.html").as_uri())
                loaded = time.perf_counter() - t
                page.wait_for_function("() => [...document.querySelectorAll('.gradelib-view3d-plot')].every(e => e._fullLayout && "
                                       "e.querySelectorAll('canvas').length > 0)")
                out[stem] = {"views": page.locator(".gradelib-view3d-plot").count(), "load_s": loaded,
                             "drawn_s": time.perf_counter() - t,
                             "page_bytes": (index.parent / f"{stem}.html").stat().st_size}
                page.close()
            browser.close()
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    repeats = 1 if args.smoke else args.repeats
    from gradelib import views3d

    cases, pawn, cloud = _inputs()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, kw in cases.items():
            fn = getattr(views3d, name.split(" ")[0].rstrip(","))
            view = fn(**kw)
            build = _median_seconds(lambda: fn(**kw), repeats)
            base = _median_seconds(lambda: _baseline(name, kw, pawn, cloud, tmp), repeats)
            rows[name] = {"build_s": build, "baseline_png_s": base, "ratio": build / base, "json_bytes": len(view.to_json()),
                          "html_bytes": len(view.html()), "summary": view.summary}
    pages = ["01_wrenches_and_friction_cones", "03_force_closure", "06_grasp_quality_metrics", "07_grasp_planning_on_meshes",
             "08_antipodal_grasps_from_point_clouds", "10_visual_servoing", "11_simulated_grasp_trials"]
    render = {} if args.smoke else _render_times(pages)
    load = os.getloadavg()
    lines = ["# 3-D views: build, size, render (issue 30)", "",
             "Baseline: the static figure of the same primitives, drawn by matplotlib's mplot3d and saved as PNG by "
             "`gradelib.plotting.save_figure` (what a lesson saves to figures/). Build: median of "
             f"{repeats} calls, wall seconds.", "",
             "| view (lesson) | build s | matplotlib PNG s | ratio | JSON kB | HTML kB |", "|---|---|---|---|---|---|"]
    lines += [f"| {n} | {r['build_s']:.3f} | {r['baseline_png_s']:.3f} | {r['ratio']:.3f}x | {r['json_bytes'] / 1e3:.0f} | "
              f"{r['html_bytes'] / 1e3:.0f} |" for n, r in rows.items()]
    if render:
        lines += ["", "Render in headless Chromium (software WebGL), offline, from the site built from the committed notebooks: "
                  "seconds from opening the page to the load event and to every view drawn (plotly.js, 4.7 MB, parsed on "
                  "each page that has a view).", "",
                  "| page | views | load s | all views drawn s | page kB |", "|---|---|---|---|---|"]
        lines += [f"| {s} | {r['views']} | {r['load_s']:.1f} | {r['drawn_s']:.1f} | {r['page_bytes'] / 1e3:.0f} |" for s, r in render.items()]
    lines += ["", f"Machine: {os.cpu_count()} cores; load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) at the end."]
    baseline = "the same primitives drawn by matplotlib mplot3d and saved as PNG by gradelib.plotting.save_figure"
    write_results("views3d", {"baseline": baseline, "views": rows, "render": render, "load": load}, args.smoke, "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
