"""Hostile names in the reports, and reports published whole (issue 39).

A material, a fluid, a lab file, effect and parameter names (the gap workflow's JSON, where
plugins' names land) carrying markup: the pair's report and the comparison page show each as
text and run none of it (checked in the HTML, and in headless Chromium where it is installed).
A render that is stopped midway leaves the previous report byte for byte, no partial notebook,
no staging folder and no kernel behind.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

from wetclutch.wcdata._store import Store

from .conftest import DATASETS, snapshot

# Every payload calls alert(document.domain) or alert(39NN): no script may contain the call.
CALL = re.compile(r"alert\((document\.domain|39\d\d)\)")
STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')   # a JSON (or JavaScript) string literal
MATERIAL = "<img src=x onerror=alert(document.domain)>"   # the finding's
FLUID = "[click](javascript:alert(3901))"                   # a Markdown link
FILE = "\"'><svg onload=alert(3902)>.csv"                   # a lab file's name
EFFECTS = ["</script><script>alert(3903)</script>",        # effect names (plugins')
           "$\\href{javascript:alert(3904)}{x}$",           # MathJax
           "`x` **y** <b onmouseover=alert(3905)>z</b>"]
PARAMETER = "<iframe src=javascript:alert(3906)>"
PRESET = "x` <a href=javascript:alert(3907)>p</a>"
WARNING = "<math><mtext><table><mglyph><style><img src=x onerror=alert(3908)>"
DISCOVERED = {"channel": "![i](javascript:alert(3909))", "driver": "<javascript:alert(3910)>",
              "description": "```mermaid\ngraph TD; A-->B\n```", "ambiguous_channel": "| a |",
              "separating_duty": {"duty": "<script>alert(3911)</script>"}}
# what a page may load or link to: its figures, anchors, relative pages, the CDN nbconvert names
URL_ATTRS = {"href", "src", "action", "formaction", "xlink:href", "data", "poster", "srcdoc"}
SAFE_URL = re.compile(r"(data:image/png;base64,|#|https://cdnjs\.cloudflare\.com/|report_|"
                      r"index\.(csv|xlsx)$)")
FOREIGN_TAGS = {"iframe", "frame", "svg", "math", "object", "embed", "form", "base"}


class Markup(HTMLParser):
    """The start tags with their attributes, each script's text and the text shown."""

    def __init__(self, page: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, list]] = []
        self.scripts: list[str] = []
        self.text: list[str] = []
        self._script: list[str] | None = None
        self.feed(page)
        self.close()
        self.shown = " ".join("".join(self.text).split())

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, attrs))
        if tag == "script":
            self._script = []

    def handle_endtag(self, tag):
        if tag == "script" and self._script is not None:
            self.scripts.append("".join(self._script))
            self._script = None

    def handle_data(self, data):
        (self.text if self._script is None else self._script).append(data)


def assert_inert(page: str, names: list[str]) -> Markup:
    """No markup of ``names`` in ``page``: no event-handler attribute, no script, frame or SVG
    of theirs, no URL but the page's own, each name absent as raw markup and shown as text."""
    doc = Markup(page)
    for tag, attrs in doc.tags:
        assert tag not in FOREIGN_TAGS, (tag, attrs)
        for name, value in attrs:
            assert not name.startswith("on"), (tag, name, value)
            if name in URL_ATTRS and value:
                assert SAFE_URL.match(value.strip()), (tag, name, value)
        if tag == "img":
            assert dict(attrs).get("src", "").startswith("data:image/png;base64,"), attrs
    # a name may be data in a script (a Plotly label, a JSON string), never its code
    assert not [s[:200] for s in doc.scripts if CALL.search(STRING.sub('""', s))]
    for name in names:
        if "<" in name:
            assert name not in page, name
        assert " ".join(name.split()) in doc.shown, name   # readable: escaped once, not twice
    return doc


def gap_json() -> dict:
    """What ``wetclutch gap --json`` writes, with hostile effect, parameter and preset names."""
    steps = [{"effect": e, "gap_before": 0.2, "gap_after": 0.1, "parameters": {PARAMETER: 1.5}}
             for e in EFFECTS]
    return {"preset": PRESET, "baseline_effects": EFFECTS[:2], "steps": steps,
            "parameters": {f"{EFFECTS[0]}.{PARAMETER}": {"stderr": 0.1}},
            "discovered": [DISCOVERED], "gap_initial": 0.2, "gap_final": 0.1,
            "noise_floor": 0.05, "not_identifiable": [EFFECTS[2]], "unexplained": True,
            "band_coverage": None, "band": None, "nuisance_warnings": [WARNING],
            "added": EFFECTS}


@pytest.fixture(scope="module")
def hostile(tmp_path_factory, manifest):
    """One shipped pin-on-disc file under a hostile file name, ingested for a hostile pair and
    its friction calibrated; the gap workflow's result beside the report; ``report --all``."""
    from wetclutch.calibration._run import calibrate_friction
    from wetclutch.workflows.report._render import render_all

    root = tmp_path_factory.mktemp("hostile")
    one = next(e for e in manifest if e["path"].endswith("bronze_low_lsc_fluid_4MPa.csv"))
    lab = root / FILE
    shutil.copy(DATASETS / one["path"], lab)
    store = Store(root / "store")
    store.ingest("pin_on_disc", lab, material=MATERIAL, fluid=FLUID)
    calibrate_friction(store, MATERIAL, FLUID)
    out = root / "out"
    out.mkdir()
    (out / f"gap_{MATERIAL}_{FLUID}.json").write_text(json.dumps(gap_json()))
    render_all(store.root, out, progress=lambda _: None)
    return store, out


def report_page(out: Path) -> str:
    return (out / f"report_{MATERIAL}_{FLUID}.html").read_text()


def test_a_report_shows_hostile_names_as_text(hostile):
    """The pair's report: the heading, the inventory's file name, the gap section's effects,
    parameters, preset, discovered terms and warnings all read as written, none as markup;
    the only figures are the report's own (a name's <img> is not numbered as one)."""
    _, out = hostile
    page = report_page(out)
    names = [MATERIAL, FLUID, f"{MATERIAL} with {FLUID}", FILE, *EFFECTS, PARAMETER, PRESET,
             WARNING, *(DISCOVERED[k] for k in ("channel", "driver", "description"))]
    doc = assert_inert(page, names)
    assert "Figure 1 (Friction surface (Eq. 7.1))" in doc.shown
    # MathJax typesets $...$ in the text: a name's dollars sit in a span it skips
    for m in re.finditer(re.escape("$\\href{javascript:alert(3904)}{x}$"), page):
        before = page[:m.start()]
        assert before.rfind("<span class=\"tex2jax_ignore\">") > before.rfind("</span>")
    assert 'class="jp-Mermaid' not in page   # the name's Mermaid fence is text


def test_the_comparison_page_of_a_hostile_pair_is_inert(hostile):
    _, out = hostile
    page = (out / "index.html").read_text()
    assert_inert(page, [MATERIAL, FLUID, *EFFECTS])
    pair = f"{MATERIAL}/{FLUID}"   # the friction's curves and the reference duty's peaks
    assert {f"{pair}, 40 degC", pair} <= set(map(html.unescape, plotly_labels(page)))


def plotly_labels(page: str) -> list[str]:
    """The trace names and bar categories in the page's Plotly figures (JSON decoded)."""
    found, decode = [], json.JSONDecoder().raw_decode
    for m in re.finditer(r'Plotly\.newPlot\(\s*"[^"]+",\s*', page):
        for trace in decode(page, m.end())[0]:
            found.append(trace["name"])
            if trace.get("type") == "bar":
                found += trace["x"]
    return found


def hostile_sidecars() -> list[dict]:
    """Two pairs' sidecars with markup in every string the comparison page shows."""
    ref = {"temperatures": [40.0, 80.0], "curve_speed": [0.1, 0.2], "curve_40": [0.12, 0.13],
           "curve_80": [0.11, 0.12], "forces": [5e3, 1e4], "peak_temperature": [90.0, 120.0],
           "mu_40": 0.12, "fade": 0.05, "pressure": 4e6, "peak_temperature_fade_force": 120.0,
           "torque_fade": 0.1}
    pairs = [(MATERIAL, FLUID), ("</script><script>alert(3912)</script>", EFFECTS[2])]
    return [{"material": m, "fluid": f, "reference": ref, "shudder": WARNING,
             "shudder_slope_min": -0.1, "permeability_summary": {"bulk": 1e-14,
                                                                 "surface_layer": 1e-15},
             "verdicts": {"friction": EFFECTS[0], "gap": PARAMETER},
             "sections": {"friction": PRESET}, "marks": {"mu_40": EFFECTS[1]},
             "gap": {"added": EFFECTS, "discovered": [DISCOVERED["channel"]]}}
            for m, f in pairs]


def test_comparison_page_escapes_the_plotly_labels_and_its_json():
    """Pairs whose names close the page's <script> or carry tags: the table, the ranking, the
    marks and the verdicts show them as text, the Plotly JSON cannot end its script, and the
    labels Plotly draws are escaped for its tag subset (it shows &lt; as <), once."""
    from wetclutch.workflows.report._compare import page

    sidecars = hostile_sidecars()
    text = page(sidecars, [f"report_{s['material']}_{s['fluid']}.html" for s in sidecars])
    assert_inert(text, [s["material"] for s in sidecars] + [FLUID, *EFFECTS, PARAMETER, WARNING])
    labels = plotly_labels(text)
    pairs = [f"{s['material']}/{s['fluid']}" for s in sidecars]
    assert labels and all("<" not in label and ">" not in label for label in labels), labels
    shown = {html.unescape(label) for label in labels}
    assert {f"{p}, 40 degC" for p in pairs} <= shown and {s["material"] for s in sidecars} <= shown


def test_matplotlib_labels_take_names_with_dollars():
    """A name with mathtext in it is drawn as written, not parsed (``$\\foo$`` would fail)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wetclutch.workflows.report._escape import mpl_text

    fig, ax = plt.subplots()
    try:
        title = ax.set_title(mpl_text("a $\\foo$ b"))
        fig.canvas.draw()
        assert title._preprocess_math(title.get_text()) == ("a $\\foo$ b", False)
    finally:
        plt.close(fig)


# -- publishing: whole or not at all ------------------------------------------------------

def kernels() -> set[int]:
    """The live ipykernel processes this test process started."""
    psutil = pytest.importorskip("psutil")
    found = set()
    for child in psutil.Process().children(recursive=True):
        try:
            if child.status() != psutil.STATUS_ZOMBIE and "ipykernel" in " ".join(
                    child.cmdline()):
                found.add(child.pid)
        except psutil.NoSuchProcess:
            continue
    return found


def leftovers(out: Path) -> list[str]:
    """Staging folders, partial or failed notebooks and connection files in ``out``."""
    return sorted(p.name for p in out.rglob("*") if p.name.endswith(
        (".partial", ".failed.ipynb", ".template.ipynb")) or p.name.startswith("kernel"))


def test_a_render_stopped_midway_leaves_the_previous_report(hostile, monkeypatch):
    """Ctrl-C (a SIGINT to the process) after the kernel ran a few cells, papermill's partial
    notebook saved: the render stops, the previous report, notebook and sidecar are byte for
    byte as they were, and there is no partial notebook, staging folder, connection file or
    kernel left."""
    from papermill.engines import NotebookExecutionManager

    from wetclutch.workflows.report import _render

    store, out = hostile
    before, cwd = snapshot(out), Path.cwd()
    seen = {}
    complete = NotebookExecutionManager.cell_complete

    def interrupt(self, cell, cell_index=None, **kwargs):
        complete(self, cell, cell_index=cell_index, **kwargs)
        if cell_index == 5:   # the title and two sections shown, the notebook saved
            now = snapshot(out)
            seen["notebooks"] = [k for k in now if k.endswith(".ipynb") and now[k] != before.get(k)]
            seen["connection"] = list(out.glob(".*.partial/kernel.json"))
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(NotebookExecutionManager, "cell_complete", interrupt)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        _render.render(store.root, MATERIAL, FLUID, out)
    assert time.monotonic() - start < 30   # stopped, not run to its end
    assert snapshot(out) == before
    assert leftovers(out) == []
    # it came midway: papermill had saved the partial notebook, the kernel was connected
    assert seen["notebooks"] and seen["connection"], seen
    assert not seen["connection"][0].exists()
    assert Path.cwd() == cwd   # papermill's chdir into the staging folder undone
    assert "wetclutch-report" not in {t.name for t in threading.enumerate()}
    for _ in range(100):   # nbclient shuts the kernel down on the way out
        if not kernels():
            break
        time.sleep(0.1)
    assert kernels() == set()


HELD = """
import sys, time
from papermill.engines import NotebookExecutionManager
from wetclutch.workflows.report._render import render

complete = NotebookExecutionManager.cell_complete

def hold(self, cell, cell_index=None, **kwargs):
    complete(self, cell, cell_index=cell_index, **kwargs)
    if cell_index == 5:
        print("running", flush=True)
        time.sleep(600)

NotebookExecutionManager.cell_complete = hold
render(*sys.argv[1:])
"""


def test_a_killed_render_leaves_the_previous_report_and_is_swept(hostile):
    """A render killed (SIGKILL) midway, its kernel connected and its partial notebook saved:
    the previous report is byte for byte as it was; what the killed render left is its hidden
    staging folder (its notebook and connection file), its kernel ends with it, and the next
    render's sweep removes the folder."""
    psutil = pytest.importorskip("psutil")
    from wetclutch.workflows.report._render import _sweep

    store, out = hostile
    before = snapshot(out)
    proc = subprocess.Popen([sys.executable, "-c", HELD, str(store.root), MATERIAL, FLUID,
                             str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "running"
    finally:
        proc.kill()
        proc.wait(30)
    staging = [p for p in out.iterdir() if p.name.endswith(".partial")]
    assert len(staging) == 1 and {p.name for p in staging[0].iterdir()} >= {
        "kernel.json", f"report_{MATERIAL}_{FLUID}.ipynb"}
    assert {k: v for k, v in snapshot(out).items() if not k.startswith(staging[0].name)} \
        == before
    orphans = [p for p in psutil.process_iter(["cmdline"])
               if staging[0].name in " ".join(p.info["cmdline"] or [])]
    _, alive = psutil.wait_procs(orphans, timeout=20)   # ipykernel ends when its parent does
    for p in alive:
        p.kill()
    assert alive == []
    _sweep(out)
    assert snapshot(out) == before and leftovers(out) == []


def test_a_failed_cell_keeps_its_notebook_beside_the_previous_report(hostile, tmp_path,
                                                                     monkeypatch):
    import nbformat

    from wetclutch.workflows.report import _render

    store, out = hostile
    before = snapshot(out)
    nb = nbformat.read(_render.TEMPLATE, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell("raise RuntimeError('deliberate failure')"))
    broken = tmp_path / "broken.ipynb"
    nbformat.write(nb, broken)
    monkeypatch.setattr(_render, "registered", lambda: [])   # the failing cell comes first
    with pytest.raises(_render.ReportError, match="deliberate failure.*previous report is "
                                                  "unchanged"):
        _render.render(store.root, MATERIAL, FLUID, out, template=broken)
    failed = out / f"report_{MATERIAL}_{FLUID}.failed.ipynb"
    after = snapshot(out)
    assert after.pop(failed.name) and after == before
    assert "deliberate failure" in failed.read_text()
    failed.unlink()


def test_publishing_holds_ctrl_c_until_every_file_is_in_place(tmp_path, monkeypatch):
    """A Ctrl-C between the moves is delivered after the last: the old report or the new."""
    from wetclutch.workflows.report import _render

    staging, out = tmp_path / "staging", tmp_path / "out"
    staging.mkdir()
    out.mkdir()
    for suffix in _render.PUBLISHED:
        (staging / f"report_a_b{suffix}").write_text(f"new {suffix}")
        (out / f"report_a_b{suffix}").write_text(f"old {suffix}")
    (out / "report_a_b.failed.ipynb").write_text("a failed render's")
    replace, handler = os.replace, signal.getsignal(signal.SIGINT)

    def interrupted(src, dst):
        replace(src, dst)
        signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(_render.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        _render._publish(staging, out, "report_a_b")
    assert {p.name: p.read_text() for p in out.iterdir()} == {
        f"report_a_b{s}": f"new {s}" for s in _render.PUBLISHED}
    assert signal.getsignal(signal.SIGINT) is handler


@pytest.mark.skipif(os.name != "posix", reason="tests a process id with os.kill")
def test_a_killed_renders_staging_folder_is_swept(tmp_path):
    from wetclutch.workflows.report._render import _sweep

    dead = tmp_path / ".report_<a>_b.4194305.abc_12.partial"   # beyond Linux's pid_max
    live = tmp_path / f".report_<a>_b.{os.getpid()}.xyz.partial"
    other = tmp_path / ".notes.4194305.abc.partial"
    for folder in (dead, live, other):
        folder.mkdir()
        (folder / "report_<a>_b.ipynb").write_text("{}")
    _sweep(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, other.name])


class Watched:
    """A headless Chromium page whose dialogs are caught (never shown) and whose script errors
    and console errors are kept."""

    def __init__(self, exe: str):
        from tests.browser import Browser

        errors = self.errors = []

        class Recording(Browser):
            def _event(self, msg):
                if msg.get("method") == "Runtime.exceptionThrown" or (
                        msg.get("method") == "Runtime.consoleAPICalled"
                        and msg["params"]["type"] == "error"):
                    errors.append(msg["params"])
                super()._event(msg)

        self.browser = Recording(exe, offline=True)
        self.browser.send("Runtime.enable")
        self.browser.send("Page.addScriptToEvaluateOnNewDocument", source=(
            "window.__dialogs = [];"
            "for (const f of ['alert', 'confirm', 'prompt', 'print'])"
            "  window[f] = (m) => { window.__dialogs.push(f + ': ' + m); };"))


def test_hostile_pages_run_nothing_in_chromium(hostile):
    """Where Chromium is installed: both pages load with no dialog, no script error and no
    console error; no element carries an event handler or a javascript: URL; the names read as
    written in the heading, the table and the Plotly legend."""
    from tests.browser import chromium_or_skip

    _, out = hostile
    watched = Watched(chromium_or_skip())
    browser = watched.browser
    try:
        for name in (f"report_{MATERIAL}_{FLUID}.html", "index.html"):
            browser.open((out / name).as_uri())
            time.sleep(1.0)   # an onerror fires after the load event
            assert browser.eval("window.__dialogs") == [], name
            assert watched.errors == [], (name, watched.errors)
            assert browser.eval(
                "Array.from(document.querySelectorAll('*')).filter(e => Array.from("
                "e.attributes).some(a => a.name.startsWith('on') || /^\\s*javascript:/i"
                ".test(a.value))).map(e => e.outerHTML.slice(0, 120))") == [], name
        legend = browser.eval("Array.from(document.querySelectorAll('.js-plotly-plot "
                              ".legendtext')).map(t => t.textContent)")
        assert f"{MATERIAL}/{FLUID}, 40 degC" in legend
        assert MATERIAL in browser.eval("document.querySelector('#pairs tbody td').textContent")
        browser.open((out / f"report_{MATERIAL}_{FLUID}.html").as_uri())
        headings = browser.eval("Array.from(document.querySelectorAll('h1'))"
                                ".map(h => h.textContent)")
        assert any(h.startswith(f"{MATERIAL} with {FLUID}") for h in headings), headings
    finally:
        browser.close()
