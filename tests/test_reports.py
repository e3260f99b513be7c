"""Reports: rendered by papermill for the shipped pairs, sections and figures, sidecars."""

import importlib
import json
import re
import subprocess
import sys
import time

import numpy as np
import pytest

import generate
from wetclutch import wcdata
from wetclutch.wcdata._store import Store

from .conftest import DATASETS, install

SECTIONS = ("Data inventory", "Friction surface (Eq. 7.1)", "Parameters with uncertainties",
            "Load dependence", "Anti-shudder map", "Starved-run endurance", "Permeability",
            "Roughness and bearing ratio", "Young's modulus", "Flow factors of the lining",
            "Reference numbers for comparing pairs", "Simulation against the rig traces",
            "Axisymmetric and sector models on the rig traces",
            "Engagement (squeeze film, contact and drive line)", "Drag of the open clutch",
            "Multi-disc pack: temperature and torque per interface", "What the model misses")


@pytest.fixture(scope="module")
def pair_store(tmp_path_factory, manifest):
    """bronze_high/atf with all its data, calibrated; and pod_only/lsc_fluid with one sweep."""
    from wetclutch.calibration._run import (
        calibrate_flow_factors,
        calibrate_friction,
        calibrate_modulus,
        calibrate_permeability,
        calibrate_roughness,
    )
    from wetclutch.simulate.film._contact import PAPER_E_CONTACT_MODULUS

    root = tmp_path_factory.mktemp("rep")
    store = Store(root / "store")
    for e in manifest:
        if e["material"] == "bronze_high" and e["fluid"] in ("atf", "water", "none"):
            store.ingest(e["kind"], DATASETS / e["path"], material=e["material"],
                         fluid=e["fluid"], attrs=e.get("attrs"))
    one = next(e for e in manifest if e["path"].endswith("bronze_low_lsc_fluid_4MPa.csv"))
    store.ingest("pin_on_disc", DATASETS / one["path"], material="pod_only", fluid="lsc_fluid")
    fits = {"friction": calibrate_friction(store, "bronze_high", "atf")}
    fits["high_speed"] = calibrate_friction(store, "bronze_high", "atf", sweep="high_speed")
    for name, func in (("roughness", calibrate_roughness), ("permeability",
                       calibrate_permeability), ("modulus", calibrate_modulus)):
        fits[name] = func(store, "bronze_high")
    fits["flow_factors"] = calibrate_flow_factors(store, "bronze_high", "atf",
                                                    PAPER_E_CONTACT_MODULUS)
    calibrate_friction(store, "pod_only", "lsc_fluid")
    fits["pack"] = _recorded_pack(store, fits["friction"])
    return store, fits, root


def _recorded_pack(store, friction):
    """A 4-interface pack on Case 1 with the pair's friction, added to the store as
    ``simulate --record`` adds it."""
    from wetclutch.simulate._clutch import preset
    from wetclutch.simulate._duty import case1
    from wetclutch.simulate._run import run

    ds = run(preset("rig").with_interfaces(4).with_pack(True), case1(10300, 80),
             friction.dataset)
    record = store.add(ds.assign_attrs(parents=json.dumps([friction.record.id])))
    return store.open(record.id)


@pytest.fixture(scope="module")
def rendered(pair_store):
    """``report --all`` of the pair store, once: its report folder."""
    from wetclutch.cli import main

    store, _, root = pair_store
    assert main(["report", "--store", str(store.root), "--all", "--rank-by", "friction",
                 "--out", str(root / "out"), "--quiet"]) == 0
    return root / "out"


def test_report_renders_with_every_section_and_figure(rendered):
    out = rendered
    page = (out / "report_bronze_high_atf.html").read_text()
    for section in SECTIONS:
        assert section in page, section
    # friction, correlations, load, shudder, permeability, roughness, modulus, flow factors, the
    # reference duty, rig traces, the two models, engagement, drag, the pack (the atf pair has no
    # starved runs: that section says so instead), each numbered in the order of the page
    images = re.findall(r'<img [^>]*src="data:image/png;base64,[^>]*>\s*<p class=\'figure-number\'>'
                        r"Figure (\d+) \((.*?)\)</p>", page)
    assert [int(n) for n, _ in images] == list(range(1, 15))
    assert len(re.findall(r'<img [^>]*src="data:image/png;base64,', page)) == 14
    assert images[0][1] == "Friction surface (Eq. 7.1)"
    assert "fitted here to the curves below (not stored" in page
    assert "Friction: the high-speed fit" in page
    assert "No starved runs for this pair." in page
    assert "The gap workflow has not been run for this pair" in page
    index = (out / "index.html").read_text()
    assert "bronze_high" in index and "pod_only" in index
    assert "anti-shudder: positive at low speed only" in index


def test_sidecar_numbers_equal_the_calibration(pair_store, rendered, ledger):
    store, fits, root = pair_store
    side = json.loads((root / "out" / "report_bronze_high_atf.json").read_text())
    fr = fits["friction"].dataset
    assert side["friction_surface"]["id"] == fits["friction"].record.id
    assert side["friction_surface"]["rmse"] == fr.attrs["rmse"]
    assert side["friction_surface"]["value"]["a3"] == float(fr["value"].sel(param="a3"))
    assert side["load_exponent_n"] == fr.attrs["load_exponent_n"]
    perm = fits["permeability"].dataset
    for name, k in zip(perm["specimen"].values, perm["permeability"].values, strict=True):
        assert side["permeability"][str(name)] == float(k)
    assert side["youngs_modulus"][0] == fits["modulus"].dataset.attrs[
        "youngs_modulus_at_max_load"]
    assert side["roughness"]["Sa"] == float(fits["roughness"].dataset["Sa"])
    from wetclutch.calibration._drag import fit_drag
    from wetclutch.simulate import describe_extrapolation
    from wetclutch.simulate._clutch import preset

    drag = fit_drag(preset("rig"), store.open_all(kind="drag_curve", material="bronze_high",
                                                  fluid="atf"))
    assert side["drag"]["factors"] == drag["value"] and side["drag"]["curves"] == 4
    pack = fits["pack"]
    peaks = pack["interface_temperature_max"].max("time").values
    assert side["pack"] == [{"id": pack.attrs["store_id"], "duty": "case1", "interfaces": 4,
                             "peaks": peaks.tolist(), "hottest_interface": int(peaks.argmax()),
                             "spread": float(peaks.max() - peaks.min()),
                             "extrapolation": describe_extrapolation(
                                 pack.attrs["extrapolation"])}]
    # the rig preset (axisymmetric) against the six sector-made traces: a model-form gap
    # beyond the generator's noise (the gap formula on sigma_M = 0.3 N m, sigma_T = 0.104 K)
    traces = [wcdata.valid_samples(t) for t in store.open_all(kind="rig_trace",
                                                               material="bronze_high",
                                                               fluid="atf")]
    sigma_T = np.hypot(generate.RIG["temperature_noise"], 0.1 / np.sqrt(12))
    floor = np.sqrt(np.mean([((generate.RIG["torque_noise"] / np.ptp(t["torque"].values)) ** 2
                              + (sigma_T / np.ptp(t["temperature"].values)) ** 2) / 2
                             for t in traces]))
    ledger("report_gap", f"gap {side['simulation_gap']:.4f} over the six bronze_high/atf traces, "
           f"{side['simulation_gap'] / floor:.1f}x the generator's noise floor {floor:.4f}",
           gap=side["simulation_gap"], floor=floor)
    assert side["simulation_gap"] > 3 * floor
    ff = fits["flow_factors"]
    assert side["flow_factors"]["id"] == ff.record.id
    assert side["flow_factors"]["h_min"] == ff.dataset.attrs["h_min"]
    assert 0 < side["flow_factors"]["hydrodynamic_torque"] < 1.5
    models = side["models"]
    assert {m["model"] for m in models} == {"axisym", "sector3d"} and len(models) == 6
    assert all(m["temperature_rms"] > 0 for m in models)
    # the sector model made the traces: it is the closer one by construction (not a validation)
    rms = {(m["trace"], m["model"]): m["temperature_rms"] for m in models}
    assert all(rms[t, "sector3d"] < rms[t, "axisym"] for t, _ in rms)


def test_a_pair_with_only_pin_on_disc_data_renders(pair_store, rendered):
    store, fits, root = pair_store
    page = (root / "out" / "report_pod_only_lsc_fluid.html").read_text()
    assert "Friction surface (Eq. 7.1)" in page
    assert "No starved runs for this pair." in page
    assert "No stored simulation for this pair" in page
    assert "No permeability result for this material." in page
    assert "No rig traces (or no friction surface) for this pair" in page
    assert "Fewer than two pressures were measured" in page


def test_a_failing_cell_fails_the_command_clearly(pair_store, tmp_path, monkeypatch, cli):
    import nbformat

    from wetclutch.workflows.report import _render as reports

    store, _, _ = pair_store
    nb = nbformat.read(reports.TEMPLATE, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell("raise RuntimeError('deliberate failure')"))
    broken = tmp_path / "broken.ipynb"
    nbformat.write(nb, broken)
    monkeypatch.setattr(reports, "TEMPLATE", broken)
    code, _, err = cli("report", "--store", store.root, "--material", "pod_only", "--fluid",
                       "lsc_fluid", "--out", tmp_path / "o")
    assert code == 1
    assert "report pod_only/lsc_fluid failed in cell" in err
    assert "RuntimeError: deliberate failure" in err
    # the failed run's executed notebook is kept, for the post-mortem the message points at,
    # beside the report of the last good run (none here)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [
        "report_pod_only_lsc_fluid.failed.ipynb"]


@pytest.mark.parametrize("which", (["--material", "a", "--fluid", "b"], ["--all"]))
def test_a_missing_store_is_bad_input_and_writes_nothing(tmp_path, cli, which):
    code, _, err = cli("report", "--store", tmp_path / "nowhere", *which, "--out", tmp_path / "o")
    assert code == 2 and "no store here" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_report_in_a_real_headless_browser(pair_store, rendered, tmp_path):
    from tests.browser import chromium_or_skip
    from wetclutch.workflows.report._pdf import FLAGS

    chromium = chromium_or_skip()
    _, _, root = pair_store
    shot = tmp_path / "report.png"
    subprocess.run([chromium, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                    "--window-size=1200,3000", f"--screenshot={shot}",
                    (root / "out" / "report_bronze_high_atf.html").as_uri()],
                   capture_output=True, timeout=120, check=False)
    from PIL import Image

    image = Image.open(shot).convert("L")
    assert image.size == (1200, 3000)
    # a rendered report is mostly white page with dark text and coloured figures in it
    histogram = image.histogram()
    white = sum(histogram[250:]) / sum(histogram)
    assert 0.4 < white < 0.98


PLUGIN_SECTION = '''
from wetclutch.workflows.report import compare_column, section

compare_column("lab_sweep_count", "pin-on-disc datasets (lab)", section="lab_sweep_count",
               value=lambda sidecar: sidecar["lab_sweep_count"], fmt=".0f")


@section("lab_sweep_count", "Lab plugin: pin-on-disc datasets of the pair",
         needs=("pin_on_disc",), order=15)
def lab_sweep_count(ctx):
    n = len(ctx.records("pin_on_disc"))
    ctx.markdown(f"The store holds {n} pin-on-disc datasets for this pair.")
    ctx.numbers["lab_sweep_count"] = n
    ctx.verdict(f"{n} pin-on-disc datasets (lab plugin)")
'''


@pytest.fixture
def section_plugin(tmp_path, monkeypatch):
    """A lab's report section installed as a package would be, on sys.path and PYTHONPATH
    (the report's kernel is another process)."""
    from wetclutch.workflows.report import _registry as registry

    site = tmp_path / "site"
    site.mkdir()
    install(site, "lab-sections", {"lab_sweep_count": "lab_sections:lab_sweep_count"},
            {"lab_sections": PLUGIN_SECTION}, group="wetclutch.report_sections")
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setenv("PYTHONPATH", str(site))
    importlib.invalidate_caches()
    registry.reload()
    yield registry
    sys.modules.pop("lab_sections", None)
    monkeypatch.undo()
    importlib.invalidate_caches()
    registry.reload()


def test_a_registered_section_appears_in_the_report_and_the_index(pair_store, section_plugin,
                                                                    tmp_path):
    from wetclutch.workflows.report._render import render_all

    registry = section_plugin
    names = [s.name for s in registry.registered()]
    assert names.index("inventory") < names.index("lab_sweep_count") < names.index("friction")
    assert registry.get("lab_sweep_count").source == "lab-sections"
    store, _, _ = pair_store
    out = tmp_path / "out"
    done = render_all(store.root, out, pairs=[("pod_only", "lsc_fluid")], progress=lambda _: 0)
    page = (out / "report_pod_only_lsc_fluid.html").read_text()
    assert "Lab plugin: pin-on-disc datasets of the pair" in page
    assert "The store holds 1 pin-on-disc datasets for this pair." in page
    assert done[0]["sidecar"]["lab_sweep_count"] == 1
    index = (out / "index.html").read_text()
    assert "1 pin-on-disc datasets (lab plugin)" in index
    assert "Lab plugin: pin-on-disc datasets of the pair" in index   # sections with data
    assert "pin-on-disc datasets (lab)" in index   # its comparison column
    compared = json.loads((out / "comparison.json").read_text())
    assert [r["lab_sweep_count"] for r in compared] == [1]


def test_reload_finds_a_plugin_again_and_forgets_a_removed_one(section_plugin, monkeypatch):
    registry = section_plugin

    def names():
        return ({s.name for s in registry.registered()}, {c.name for c in registry.columns()})

    assert "lab_sweep_count" in names()[0] and "lab_sweep_count" in names()[1]
    registry.reload()   # its module stays imported: its decorators do not run again
    assert "lab_sweep_count" in names()[0] and "lab_sweep_count" in names()[1]
    assert registry.get("lab_sweep_count").source == "lab-sections"
    monkeypatch.setattr(registry, "entry_points", lambda group: [])   # uninstalled
    registry.reload()
    sections, cols = names()
    assert "lab_sweep_count" not in sections | cols and "friction" in sections
    assert {"mu_40", "drag_residual", "pack_peak"} <= cols   # the built-in columns stay


def test_a_column_whose_format_cannot_show_a_number_is_refused():
    from wetclutch.workflows.report import compare_column

    with pytest.raises(ValueError, match="'lab_count': fmt 'd' does not format a float"):
        compare_column("lab_count", "count", section="inventory", value=len, fmt="d")


def test_a_section_without_its_data_shows_its_note(pair_store, tmp_path, monkeypatch, capsys):
    from wetclutch.workflows.report import _registry as registry

    calls = []
    monkeypatch.setattr(registry, "_SECTIONS", dict(registry._SECTIONS))
    registry.section("needs_traces", "Needs traces", needs=("rig_trace",),
                     missing="No traces here.")(calls.append)
    store, _, _ = pair_store
    ctx = registry.Context(str(store.root), "pod_only", "lsc_fluid", str(tmp_path))
    registry.show(ctx, "needs_traces")
    assert calls == [] and "No traces here." in capsys.readouterr().out
    assert "needs_traces" not in ctx.numbers.get("sections", {})


def test_a_section_defined_in_a_script_is_refused_before_rendering(pair_store, tmp_path,
                                                                   monkeypatch):
    from wetclutch.workflows.report import _registry as registry
    from wetclutch.workflows.report._render import ReportError, render

    def in_a_script(ctx):
        ctx.markdown("never")

    in_a_script.__module__ = "__main__"
    monkeypatch.setattr(registry, "_SECTIONS", dict(registry._SECTIONS))
    registry.section("scripted", "Scripted")(in_a_script)
    store, _, _ = pair_store
    with pytest.raises(ReportError, match="'scripted' is defined in a script"):
        render(store.root, "pod_only", "lsc_fluid", tmp_path / "o")
    assert not (tmp_path / "o" / "report_pod_only_lsc_fluid.ipynb").exists()


# Each comparison column, where its pair report's sidecar holds the number and the factor to the
# unit the page shows (written out here, not taken from the columns' own definitions, so that the
# page is checked against the sidecar).
SIDECAR_PATHS = {"mu_40": (("reference", "mu_40"), 1), "fade": (("reference", "fade"), 100),
                 "friction_pressure": (("reference", "pressure"), 1e-6),
                 "load_exponent": (("load_exponent_n",), 1), "shudder": (("shudder",), 1),
                 "slope_min": (("shudder_slope_min",), 1),
                 "permeability_bulk": (("permeability_summary", "bulk"), 1),
                 "permeability_layer": (("permeability_summary", "surface_layer"), 1),
                 "Sa": (("roughness", "Sa"), 1e6), "modulus": (("youngs_modulus", 0), 1e-9),
                 "reference_peak": (("reference", "peak_temperature_fade_force"), 1),
                 "torque_fade": (("reference", "torque_fade"), 100),
                 "trace_gap": (("simulation_gap",), 1),
                 "engagement_gap": (("engagement", "gap"), 1),
                 "drag_residual": (("drag", "rms_residual"), 1)}


def check_comparison(out, pairs: int) -> int:
    """The comparison page in ``out`` against the pairs' sidecars: every number of its table
    is its sidecar's (to the last digit in the cell's data; shown in the page's unit), a pair
    without it shows a dash, the pack's hottest peak and what the gap workflow added are those
    of their sections' numbers, each value links to the section of its report that shows it,
    and ``comparison.json`` holds the same values. Returns how many values were checked."""
    import html as html_lib

    from wetclutch.workflows.report._registry import columns

    cols = {c.name: c for c in columns()}
    assert set(SIDECAR_PATHS) | {"pack_peak", "gap_added"} == set(cols)
    rows = _cells((out / "index.html").read_text())
    marked = _marked((out / "index.html").read_text())
    stored = {(r["material"], r["fluid"]): r
              for r in json.loads((out / "comparison.json").read_text())}
    assert len(rows) == pairs and set(rows) == set(stored)
    checked = 0
    for (material, fluid), cells in rows.items():
        side = json.loads((out / f"report_{material}_{fluid}.json").read_text())
        # a value is marked exactly where its report marked it (beyond the fit, held terms)
        assert marked[material, fluid] == set(side.get("marks", {})), (material, fluid)
        expected = {}
        for name, (path, _) in SIDECAR_PATHS.items():
            value = side
            try:
                for key in path:
                    value = value[key]
            except (KeyError, IndexError):
                value = None
            expected[name] = value
        packs = side.get("pack")
        expected["pack_peak"] = max(v for p in packs for v in p["peaks"]) if packs else None
        gap = side.get("gap")
        expected["gap_added"] = (", ".join([*gap["added"], *gap["discovered"]]) or "nothing") \
            if gap else None
        for name, want in expected.items():
            value, shown, href = cells[name]
            assert stored[material, fluid][name] == want, (material, name)
            if want is None:
                assert (value, shown, href) == ("", "-", None), (material, name)
                continue
            if isinstance(want, str):
                assert html_lib.unescape(value) == want == html_lib.unescape(shown)
            else:
                scale = SIDECAR_PATHS.get(name, (None, 1))[1]
                assert float(value) == want
                assert float(shown) == pytest.approx(want * scale, rel=5e-3, abs=0.051), name
            page, anchor = href.split("#")
            assert page == f"report_{material}_{fluid}.html"
            assert f'<a id="{anchor}">' in (out / page).read_text()
            checked += 1
    return checked


MARK = re.compile(r" <span class='mark' title='[^']*'>&dagger;</span>")


def _marked(index: str) -> dict:
    """(material, fluid) -> the columns whose value the comparison table marks."""
    table = index[index.index("<table class='sortable' id='pairs'>"):]
    table = table[:table.index("</table>")]
    out = {}
    for row in re.findall(r"<tr>(.*?)</tr>", table.split("<tbody>")[1], flags=re.S):
        material, fluid = re.findall(r"<td data-value='([^']*)'>", row)[:2]
        out[material, fluid] = {c for c, shown in re.findall(
            r"<td data-column='([^']*)' data-value='[^']*'>(.*?)</td>", row) if MARK.search(shown)}
    return out


def _cells(index: str) -> dict:
    """(material, fluid) -> {column: (data-value, shown text, href)} of the comparison table
    (a value's mark left out: :func:`_marked`)."""
    index = MARK.sub("", index)
    table = index[index.index("<table class='sortable' id='pairs'>"):]
    table = table[:table.index("</table>")]
    rows = {}
    for row in re.findall(r"<tr>(.*?)</tr>", table.split("<tbody>")[1], flags=re.S):
        material, fluid = re.findall(r"<td data-value='([^']*)'>", row)[:2]
        rows[material, fluid] = {
            c: (v, re.sub(r"<[^>]+>", "", shown), (re.findall(r"href='([^']*)'", shown)
                                                    or [None])[0])
            for c, v, shown in re.findall(
                r"<td data-column='([^']*)' data-value='([^']*)'>(.*?)</td>", row)}
    return rows


def test_comparison_numbers_equal_the_sidecars(rendered):
    """bronze_high/atf has every number but what the gap workflow added (no gap run here);
    pod_only/lsc_fluid only its friction's."""
    assert check_comparison(rendered, pairs=2) >= 20


def test_ranking_follows_the_stated_criteria(rendered):
    """pod_only/lsc_fluid's slope is positive everywhere, bronze_high/atf's is not, but the
    latter has the higher friction: the default ranking puts the first first, ranking by
    friction the second; the page states the criteria it ranked by."""
    from wetclutch.workflows.report._compare import page

    sidecars = [json.loads((rendered / f"report_{p}.json").read_text())
                for p in ("bronze_high_atf", "pod_only_lsc_fluid")]
    pages = ["report_bronze_high_atf.html", "report_pod_only_lsc_fluid.html"]
    assert sidecars[0]["shudder_slope_min"] < 0 < sidecars[1]["shudder_slope_min"]
    assert sidecars[0]["reference"]["mu_40"] > sidecars[1]["reference"]["mu_40"]
    assert sidecars[0]["reference"]["fade"] > sidecars[1]["reference"]["fade"]

    def first(rank_by):
        text = page(sidecars, pages, rank_by)
        ranked = text[text.index("<ol id='ranked'>"):]
        return re.findall(r"<li><a href='report_([a-z_]+?)_(?:atf|lsc_fluid)\.html'>", ranked)
    assert first(None) == ["pod_only", "bronze_high"]
    assert first("friction") == ["bronze_high", "pod_only"]
    assert first("fade,friction") == ["pod_only", "bronze_high"]
    # the command's own page: report --all --rank-by friction (the fixture's)
    index = (rendered / "index.html").read_text()
    ranked = index[index.index("<ol id='ranked'>"):]
    assert ranked.index("bronze_high with atf") < ranked.index("pod_only with lsc_fluid")
    assert "highest friction (mu at 0.2 m/s and 40 degC)" in index
    assert "<code>wetclutch report --all --rank-by friction</code>" in index


@pytest.mark.parametrize("args, message", [
    (["--all", "--rank-by", "cheapest"], "--rank-by 'cheapest': unknown criterion 'cheapest'"),
    (["--material", "pod_only", "--fluid", "lsc_fluid", "--rank-by", "friction"],
     "--rank-by ranks the pairs of --all"),
])
def test_bad_ranking_is_bad_input_before_rendering(pair_store, cli, tmp_path, args, message):
    store, _, _ = pair_store
    code, _, err = cli("report", "--store", store.root, *args, "--out", tmp_path / "o")
    assert code == 2 and message in err
    assert not (tmp_path / "o").exists()


def test_pdf_without_chromium_is_bad_input(pair_store, cli, tmp_path, monkeypatch):
    store, _, _ = pair_store
    monkeypatch.delenv("CHROMIUM", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    code, _, err = cli("report", "--store", store.root, "--all", "--pdf", "--out", tmp_path / "o")
    assert code == 2 and "--pdf needs Chromium" in err
    assert not (tmp_path / "o").exists()


def test_comparison_page_sorts_and_links_in_chromium(rendered, tmp_path):
    """In headless Chromium: a click on the friction column's header sorts the pairs by it
    (lowest first, a second click highest first), and a click on a number opens its pair's
    report at the section it comes from."""
    from tests.browser import Browser, chromium_or_skip

    browser = Browser(chromium_or_skip())
    try:
        browser.open((rendered / "index.html").as_uri())
        header = ("Array.from(document.querySelectorAll('#pairs th'))"
                  ".find(h => h.textContent.startsWith('mu at 0.2 m/s'))")
        first = "document.querySelector('#pairs tbody tr td').dataset.value"
        browser.eval(f"{header}.click()")
        assert browser.eval(first) == "pod_only"      # mu 0.093 < 0.130
        browser.eval(f"{header}.click()")
        assert browser.eval(first) == "bronze_high"
        assert browser.eval(f"{header}.getAttribute('aria-sort')") == "descending"
        browser.screenshot(tmp_path / "comparison.png")
        browser.eval("document.querySelector(\"td[data-column='mu_40'] a\").click()")
        for _ in range(300):   # the report (1 MB) loads: wait for its document
            if browser.eval("location.hash === '#section-reference' && "
                            "document.readyState === 'complete'"):
                break
            time.sleep(0.1)
        assert browser.eval("location.pathname").endswith("report_bronze_high_atf.html")
        assert browser.eval("location.hash") == "#section-reference"
        assert browser.eval("!!document.getElementById('section-reference')")
    finally:
        browser.close()


def test_comparison_page_opens_offline_with_its_interactive_figures(rendered):
    """With every host name unresolvable and the network offline, the page loads nothing but
    itself and its inline data, and its three Plotly figures draw (their SVG is there)."""
    from tests.browser import Browser, chromium_or_skip

    browser = Browser(chromium_or_skip(), offline=True)
    try:
        browser.open((rendered / "index.html").as_uri())
        drawn = browser.eval("Array.from(document.querySelectorAll('.js-plotly-plot'))"
                             ".map(p => p.querySelectorAll('svg.main-svg').length)")
        assert len(drawn) == 3 and all(n > 0 for n in drawn)
        assert browser.eval("document.querySelectorAll('.js-plotly-plot .trace').length") >= 4
        assert browser.requests and all(u.split(":")[0] in ("file", "data")
                                        for u in browser.requests)
    finally:
        browser.close()


A4_CONTENT_PX = {"landscape": (297 - 20) / 25.4 * 96, "portrait": (210 - 24) / 25.4 * 96}
FIGURES_IN = {"index.html": 3, "report_bronze_high_atf.html": 14}


def test_printed_pages_hold_every_section_and_figure(rendered, tmp_path):
    """The comparison page and a pair's report as headless Chromium prints them (the path of
    report --pdf). In the print layout at the A4 page's content width no table is wider than
    the page and no cell's content spills out of it. In the PDF: every section and every figure
    (its number in the text, its image on a page), each of the report's sections on a page of
    its own, every number of the comparison table in the text, and every character within its
    page; every page renders to a PNG with something on it."""
    import pypdfium2
    from pypdf import PdfReader

    from tests.browser import Browser, chromium_or_skip
    from wetclutch.workflows.report._pdf import to_pdf

    exe = chromium_or_skip()
    pages = {"index.html": ("landscape", ["The numbers that decide", "Ranking", "Figure 1:",
                                          "Figure 2:", "Figure 3:", "Each pair in one line"]),
             "report_bronze_high_atf.html": ("portrait", [*SECTIONS, *(
                 f"Figure {n} (" for n in range(1, 15))])}
    for name, (orientation, wanted) in pages.items():
        browser = Browser(exe, width=round(A4_CONTENT_PX[orientation]), height=1100)
        try:
            browser.open((rendered / name).as_uri())
            browser.send("Emulation.setEmulatedMedia", media="print")
            width = browser.eval("document.documentElement.clientWidth")
            widest = browser.eval("Math.max(...Array.from(document.querySelectorAll('table'))"
                                  ".map(t => t.getBoundingClientRect().right))")
            spilling = browser.eval("Array.from(document.querySelectorAll('td, th'))"
                                    ".filter(c => c.scrollWidth > c.clientWidth + 1)"
                                    ".map(c => c.textContent.slice(0, 40))")
            assert widest <= width + 1 and spilling == [], (name, widest, width, spilling)
        finally:
            browser.close()
        pdf = to_pdf(rendered / name, tmp_path / name.replace(".html", ".pdf"))
        reader = PdfReader(pdf)
        texts = [" ".join(p.extract_text().split()) for p in reader.pages]
        text = " ".join(texts)
        for w in wanted:
            assert w in text, (name, w)
        assert sum(len(p.images) for p in reader.pages) >= FIGURES_IN[name]
        if name == "index.html":
            for cells in _cells((rendered / name).read_text()).values():
                for _, shown, _ in cells.values():
                    assert " ".join(shown.split()) in text, shown
        else:   # a section a page: no two section headings on one page (after the opening
            # page, whose verdicts name their sections)
            where = [next(i for i, t in enumerate(texts) if i > 0 and title in t)
                     for title in SECTIONS]
            assert len(set(where)) == len(SECTIONS), where
        doc = pypdfium2.PdfDocument(str(pdf))
        try:
            for page in doc:
                width, height = page.get_size()
                chars = page.get_textpage()
                for i in range(chars.count_chars()):
                    left, bottom, right, top = chars.get_charbox(i)
                    assert -1 <= left and right <= width + 1 and -1 <= bottom and \
                        top <= height + 1, (name, chars.get_text_range(i, 1))
                image = page.render(scale=0.5).to_pil().convert("L")
                dark = sum(image.histogram()[:200]) / (image.width * image.height)
                assert dark > 0, name
        finally:
            doc.close()
