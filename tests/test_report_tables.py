"""Reports a lab reads: the pair, its data and the verdicts first, how it was made last; the
fitted curves over the measured points; every table (of a report and of the comparison page)
as CSV and an Excel sheet; ``wetclutch export`` of any stored dataset."""

import json
import re

import matplotlib
import nbformat
import numpy as np
import openpyxl
import pandas as pd
import pytest

from wetclutch.wcdata import Store

from .conftest import DATASETS

matplotlib.use("Agg")
MATERIAL, FLUID = "bronze_normal", "lsc_fluid"
STEM = f"report_{MATERIAL}_{FLUID}"
EXCEL = 1e-15   # the relative precision of a number in a workbook (16 significant digits)


@pytest.fixture(scope="module")
def small(tmp_path_factory, manifest):
    """One pair's three standard sweeps and its compression test, the friction and the
    modulus fitted, and its report rendered: (store, the fits, the report folder)."""
    from wetclutch.calibration import calibrate_friction, calibrate_modulus
    from wetclutch.workflows.report import render

    root = tmp_path_factory.mktemp("tables")
    store = Store(root / "store")
    for e in manifest:
        if e["material"] == MATERIAL and (
                (e["kind"] == "pin_on_disc" and e["fluid"] == FLUID
                 and "starved" not in e["path"]) or e["kind"] == "compression"):
            store.ingest(e["kind"], DATASETS / e["path"], material=MATERIAL, fluid=e["fluid"],
                         attrs=e.get("attrs"))
    fits = {"friction": calibrate_friction(store, MATERIAL, FLUID),
            "modulus": calibrate_modulus(store, MATERIAL)}
    render(store.root, MATERIAL, FLUID, root / "out")
    return store, fits, root / "out"


# -- wetclutch export ------------------------------------------------------------------------

def test_export_csv_round_trips_a_lab_dataset_with_units_in_the_headers(small, cli, tmp_path):
    store, _, _ = small
    record = store.records(kind="pin_on_disc", material=MATERIAL, fluid=FLUID)[0]
    out = tmp_path / "run.csv"
    code, stdout, err = cli("export", record.id, "--store", store.root, "--csv", "--out", out)
    assert code == 0, err
    assert str(out) in stdout
    ds = store.open(record.id)
    table = pd.read_csv(out)
    assert table.columns[0] == "sample"
    for name, var in ds.variables.items():
        if name == "sample":
            continue
        header = f"{name} [{var.attrs['units']}]"
        np.testing.assert_array_equal(table[header].to_numpy(), var.values)
    assert out.read_bytes().startswith(b"\xef\xbb\xbf")   # UTF-8 as a spreadsheet reads it


def test_export_xlsx_has_a_sheet_per_dimension_group_and_the_attributes(small, cli, tmp_path):
    store, fits, _ = small
    fit = fits["friction"].record.id
    out = tmp_path / "fit.xlsx"
    code, _, err = cli("export", fit, "--store", store.root, "--xlsx", "--out", out)
    assert code == 0, err
    ds = store.open(fit)
    book = openpyxl.load_workbook(out, read_only=True)
    assert book.sheetnames[-1] == "attributes"
    assert {"param", "param,param_j", "grid_v,grid_T", "sample"} <= set(book.sheetnames)
    param = pd.read_excel(out, sheet_name="param")
    assert list(param.columns) == ["param [1]", "value [1]", "stderr [1]"]
    # a workbook holds 16 significant digits (openpyxl writes them; Excel keeps 15)
    np.testing.assert_allclose(param["value [1]"], ds["value"].values, rtol=EXCEL)
    grid = pd.read_excel(out, sheet_name="grid_v,grid_T")
    np.testing.assert_allclose(grid["mu_fit [1]"], ds["mu_fit"].values.ravel(), rtol=EXCEL)
    np.testing.assert_allclose(grid["grid_T [degC]"],
                               np.tile(ds["grid_T"].values, ds.sizes["grid_v"]), rtol=EXCEL)
    attrs = pd.read_excel(out, sheet_name="attributes", keep_default_na=False)
    own = attrs[attrs["variable"] == "(dataset)"].set_index("attribute")["value"]
    assert json.loads(own["parents"]) == json.loads(ds.attrs["parents"])
    assert own["store_id"] == fit
    units = attrs[(attrs["variable"] == "sample_speed") & (attrs["attribute"] == "units")]
    assert list(units["value"]) == ["m s-1"]


def test_export_a_csv_of_several_groups_names_them_and_a_group_writes_one(small, cli, tmp_path):
    store, fits, _ = small
    fit = fits["friction"].record.id
    out = tmp_path / "fit.csv"
    code, _, err = cli("export", fit, "--store", store.root, "--csv", "--out", out)
    assert code == 2 and not out.exists()
    assert "grid_v,grid_T" in err and "--group" in err and "--xlsx" in err, err
    code, _, err = cli("export", fit, "--store", store.root, "--csv", "--group", "param",
                       "--out", out)
    assert code == 0, err
    np.testing.assert_array_equal(pd.read_csv(out)["stderr [1]"],
                                  store.open(fit)["stderr"].values)


@pytest.mark.parametrize("args, message", [
    (["pin_on_disc-0000000000000000", "--csv", "--out", "x.csv"],
     "no dataset with id 'pin_on_disc-0000000000000000'"),
    ([None, "--csv", "--out", "x.xlsx"], "is not the format's: name it *.csv"),
    ([None, "--xlsx", "--out", "x.csv"], "is not the format's: name it *.xlsx"),
    ([None, "--csv", "--group", "nope", "--out", "x.csv"], "no group 'nope'"),
])
def test_export_bad_input_exits_2_naming_it(small, cli, tmp_path, args, message):
    store, _, _ = small
    args = [a if a is not None else store.records(kind="pin_on_disc")[0].id for a in args]
    args[args.index("--out") + 1] = tmp_path / args[args.index("--out") + 1]
    code, _, err = cli("export", args[0], "--store", store.root, *args[1:])
    assert code == 2 and message in err, err
    if "no dataset" in message:
        assert str(store.root) in err
    assert list(tmp_path.iterdir()) == []


# -- the report ------------------------------------------------------------------------------

def _markdown(cell) -> str:
    return "\n".join(o.get("data", {}).get("text/markdown", "") for o in cell.get("outputs", []))


def test_the_report_opens_with_the_pair_data_and_verdicts_and_ends_with_its_making(small):
    _, _, out = small
    nb = nbformat.read(out / f"{STEM}.ipynb", as_version=4)
    texts = [_markdown(c) for c in nb.cells]
    headings = [(i, h) for i, t in enumerate(texts) for h in re.findall(r"^#+ .*$", t, re.M)]
    assert headings[0][1] == f"# {MATERIAL} with {FLUID}"
    first_section = headings[1][0]
    top = "\n".join(texts[:first_section])
    assert "**Data**: lab datasets 1 `compression`, 3 `pin_on_disc`" in top
    # the verdicts the sections gave later, written into the opening's output
    side = json.loads((out / f"{STEM}.json").read_text())
    assert side["verdicts"]
    for text in side["verdicts"].values():
        assert text.replace("_", "\\_") in top or text in top, text
    assert "(#section-load)" in top
    assert headings[-1][1] == "## How this report was made"
    assert str(small[0].root) in texts[headings[-1][0]]
    assert "renderer" not in top and str(small[0].root) not in top
    page = (out / f"{STEM}.html").read_text()
    assert page.index("Verdicts") < page.index("section-inventory") < \
        page.index("How this report was made")


def _tables(nb) -> dict[str, list[list[str]]]:
    """Each table of the executed notebook by name: its Markdown rows (header first)."""
    found = {}
    for cell in nb.cells:
        text = _markdown(cell)
        for block, name in re.findall(r"((?:^\|.*\|\n)+)\nTable `([^`]+)`", text, re.M):
            lines = [r for r in block.strip().splitlines() if not r.startswith("|---")]
            found[name] = [[c.strip() for c in r.strip("|").split("|")] for r in lines]
    return found


def test_every_table_is_a_sheet_and_a_csv_with_the_numbers_shown(small):
    _, _, out = small
    shown = _tables(nbformat.read(out / f"{STEM}.ipynb", as_version=4))
    assert {"inventory", "parameters", "reference"} <= set(shown)
    book = openpyxl.load_workbook(out / f"{STEM}.xlsx", read_only=True)
    assert book.sheetnames == list(shown)
    assert sorted(p.stem for p in (out / f"{STEM}.tables").glob("*.csv")) == sorted(shown)
    sheet = pd.read_excel(out / f"{STEM}.xlsx", sheet_name="parameters")
    assert list(sheet.columns) == ["parameter", "unit", "value", "standard error",
                                   "relative [%]"]
    rows = shown["parameters"][1:]
    assert [format(v, ".5g") for v in sheet["value"]] == [r[2] for r in rows]
    assert [format(v, ".2g") for v in sheet["standard error"]] == [r[3] for r in rows]
    fit = small[1]["friction"].dataset
    np.testing.assert_allclose(sheet["value"], fit["value"].values, rtol=EXCEL)   # unrounded
    csv = pd.read_csv(out / f"{STEM}.tables" / "parameters.csv")
    pd.testing.assert_frame_equal(csv, sheet)
    page = (out / f"{STEM}.html").read_text()
    assert f'href="{STEM}.tables/parameters.csv"' in page and f'href="{STEM}.xlsx"' in page


def test_the_friction_figure_draws_the_measured_samples_under_the_fit(small):
    from wetclutch.workflows.report._sections import _friction_figure

    store, fits, _ = small
    ds = fits["friction"].dataset
    measured = np.concatenate([store.open(p["id"])["friction_coefficient"].values
                               for p in json.loads(ds.attrs["parents"])])
    fig = _friction_figure(ds)
    for ax, x in zip(fig.axes[:2], ("sample_speed", "sample_temperature"), strict=True):
        dots = [line for line in ax.get_lines() if line.get_linestyle() == "None"]
        assert len(dots) == 1 and dots[0].get_color() == "k"
        assert len(dots[0].get_xdata()) == ds.attrs["n_samples"] == measured.size
        np.testing.assert_array_equal(dots[0].get_xdata(), ds[x].values)
        np.testing.assert_allclose(dots[0].get_ydata(), measured, atol=1e-12)
        assert "measured" in dots[0].get_label()
        assert ax.get_legend() is not None
        assert sum(line.get_label().startswith("fit at") for line in ax.get_lines()) == 4
    matplotlib.pyplot.close(fig)


def test_the_comparison_page_writes_its_tables_beside_it(small):
    from wetclutch.workflows.report._compare import write

    _, _, out = small
    result = {"sidecar": json.loads((out / f"{STEM}.json").read_text()),
              "html": out / f"{STEM}.html"}
    page = write(out, [result])
    book = openpyxl.load_workbook(out / "index.xlsx", read_only=True)
    assert book.sheetnames == ["comparison", "ranking", "marks", "verdicts"]
    table = pd.read_csv(out / "index.csv")
    assert list(table["material"]) == [MATERIAL]
    numbers = json.loads((out / "comparison.json").read_text())[0]
    # the page's unit: percent, from the sidecar's fraction
    assert table["fade 40 to 80 degC [%]"][0] == pytest.approx(100 * numbers["fade"])
    assert table["mu at 0.2 m/s, 40 degC"][0] == numbers["mu_40"]
    pd.testing.assert_frame_equal(table, pd.read_excel(out / "index.xlsx", sheet_name="comparison"),
                                  check_dtype=False)   # a 0.0 reads back as an integer
    assert "href='index.csv'" in page.read_text() and "href='index.xlsx'" in page.read_text()


def test_publishing_replaces_the_tables_folder_whole(tmp_path):
    from wetclutch.workflows.report import _render

    staging, out = tmp_path / "staging", tmp_path / "out"
    for folder, which in ((staging, "new"), (out, "old")):
        (folder / "report_a_b.tables").mkdir(parents=True)
        for suffix in _render.PUBLISHED:
            if suffix != ".tables":
                (folder / f"report_a_b{suffix}").write_text(which)
        (folder / "report_a_b.tables" / f"{which}.csv").write_text(which)
    _render._publish(staging, out, "report_a_b")
    assert [p.name for p in (out / "report_a_b.tables").iterdir()] == ["new.csv"]
    assert (out / "report_a_b.html").read_text() == "new"
