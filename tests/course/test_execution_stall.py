"""Issue 28: a headless client must not sleep through a widget cell's reply, and widget cells are bounded.

nbclient mimics ipywidgets' Output widget: output the kernel captures in ``with out:`` is sent back
to the kernel as the widget's state, on the shell socket, synchronously, while the client waits for
the cell's execute_reply on that socket. That send can swallow the reply's wake-up, and nbclient then
returns only at the cell's timeout (without an error: the reply was there). A client that lags behind
the kernel while it handles the captured output (a loaded machine) makes it happen every time: with
the 50 ms lag below, nbclient's own client stalled in 30 of 30 runs of lesson 04's former widget
code (benchmarks/stall.py). These tests inject that lag and need a few kernels (about 30 s).
"""

import time

import nbformat
import pytest
from nbclient import NotebookClient, output_widget
from nbclient.exceptions import CellTimeoutError

from gradelib import widgets
from gradelib.course.build import NOTEBOOKS

TIMEOUT = 10  # per widget cell: a stalled cell takes all of it, a clean one well under half on a loaded machine
SETUP = "import matplotlib.pyplot as plt\n%matplotlib inline\nfrom gradelib.widgets import closure_widget, grasp_force_view, grasp_force_widget"
CAPTURED = "import ipywidgets as W\nout = W.Output()\nwith out:\n    out.clear_output(wait=True)\n    grasp_force_view(-90.0, 1.0, 0.8)\n    plt.show()\nW.VBox([W.FloatSlider(), out])"


@pytest.fixture
def lagging_front_end(monkeypatch):
    """nbclient's Output-widget mimic lags 50 ms on captured output; counts what it sends to the kernel."""
    sent = []
    orig_output, orig_sync = output_widget.OutputWidget.output, output_widget.OutputWidget.sync_state

    def output(self, *args, **kwargs):
        time.sleep(0.05)
        return orig_output(self, *args, **kwargs)

    monkeypatch.setattr(output_widget.OutputWidget, "output", output)
    monkeypatch.setattr(output_widget.OutputWidget, "sync_state", lambda self: (sent.append(list(self.outputs)), orig_sync(self)))
    return sent


def run_cells(client, nb):
    """Execute every cell; the seconds each took after the first (the setup)."""
    times = []
    with client.setup_kernel():
        for i, cell in enumerate(nb.cells):
            start = time.monotonic()
            client.execute_cell(cell, i)
            times.append(time.monotonic() - start)
        client.set_widgets_metadata()
    return times[1:]


def notebook(*sources):
    return nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in (SETUP, *sources)])


def test_lesson_widgets_give_a_headless_front_end_nothing_to_send(lagging_front_end):
    """The builders set their figure as Output state: nbclient's own client (nbconvert's) is never exposed."""
    nb = notebook("grasp_force_widget(mu=0.8)", "closure_widget(positions=(0.5, 2.25, 1.5), mu=0.0)")
    client = NotebookClient(nb, kernel_name="python3", timeout_func=lambda cell: 120 if cell.source == SETUP else TIMEOUT)
    times = run_cells(client, nb)
    assert max(times) < TIMEOUT / 2, times
    assert lagging_front_end == []  # no comm_msg back to the kernel while the cells ran
    states = nb.metadata.widgets["application/vnd.jupyter.widget-state+json"]["state"].values()
    figures = [o for s in states if s["model_name"] == "OutputModel" for o in s["state"]["outputs"]]
    assert len(figures) == 2 and all(o["data"]["image/png"] for o in figures)  # the static view keeps the figures
    assert all(c.outputs[0]["output_type"] == "execute_result" and len(c.outputs) == 1 for c in nb.cells[1:])


@pytest.mark.parametrize("layer", ["async send", "sliced waits"])
def test_course_client_does_not_sleep_through_a_reply(lagging_front_end, layer, monkeypatch):
    """Captured output (the builders' former pattern) under the course's client: each of its two layers suffices."""
    if layer == "async send":  # waits unsliced: the Output-widget mimic's send alone must not swallow the wake-up
        monkeypatch.setattr(widgets, "_sliced", lambda get_msg, *a, **k: get_msg)
    else:  # nbclient's own mimic (Session.send): the sliced waits alone must pick the reply up within a second
        monkeypatch.setattr(widgets._client_class(), "__init__", lambda self, nb, **kw: NotebookClient.__init__(self, nb, **kw))
    nb = notebook(CAPTURED, CAPTURED, CAPTURED)
    times = run_cells(widgets.notebook_client(nb, NOTEBOOKS / "x.ipynb", timeout=120, widget_timeout=TIMEOUT), nb)
    assert len(lagging_front_end) == 3  # the front end did answer each captured figure with the widget's state
    assert max(times) < TIMEOUT / 2, times


def test_a_widget_cell_that_never_returns_fails_on_its_bound():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import time\nimport ipywidgets\nwhile True:  # a widget cell waiting for a front end that never answers\n    time.sleep(0.1)")])
    client = widgets.notebook_client(nb, NOTEBOOKS / "x.ipynb", timeout=600, widget_timeout=3)
    start = time.monotonic()
    with pytest.raises(CellTimeoutError, match="timed out"):
        client.execute()
    assert time.monotonic() - start < 60


@pytest.mark.parametrize("source, widget", [
    ("grasp_force_widget(mu=0.8)", True), ("from gradelib.widgets import physics_browser\nphysics_browser(model, val)", True),
    ("import ipywidgets as W", True), ("interact(f, x=1)", True), ("x = grasp_force_view(0.0)", False), ("print('widget')", False),
])
def test_widget_cells_are_recognised(source, widget):
    assert widgets.is_widget_cell(source) is widget
