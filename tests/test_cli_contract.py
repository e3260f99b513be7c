"""The command line's contract across the 0.2.0 layout: every ``--help`` page is version 0.1.0's
but where this release changes it, every ``--preset`` takes a clutch TOML, and a command and
the face function it calls give the same result for the same arguments."""

import argparse
import os

import numpy as np
import pytest
import xarray as xr

from wetclutch.cli import build_parser
from wetclutch.simulate import _clutch
from wetclutch.wcdata import InputError, Store

from .conftest import DATASETS, ROOT, clutch_toml

GOLDEN = ROOT / "tests" / "golden" / "help-0.1.0"
# what this release changed on purpose: page -> the options whose help text changed (the usage
# line lists the options added), and the options added
# 0.2.x (issue 38): the dimensional options take units and state their plausible range, and
# every command with a clutch gains --no-range-check
RANGED = {"wetclutch_simulate.txt": {"--force", "--start-temperature"},
          "wetclutch_engage.txt": {"--inertia", "--inertia-2", "--drive-torque", "--speed",
                                   "--pressure", "--ramp", "--h0", "--start-temperature",
                                   "--thermal-step", "--duration"},
          "wetclutch_drag.txt": {"--clearance", "--flow", "--temperature", "--contact-angle",
                                 "--surface-tension"},
          "wetclutch_gap.txt": set(), "wetclutch_rom.txt": set(),
          "wetclutch_calibrate.txt": {"--contact-angle"}, "wetclutch_screen.txt": set(),
          "wetclutch_contact.txt": set()}
CHANGED = {"wetclutch_gap.txt": {"--preset"}, "wetclutch_calibrate.txt": {"--preset"},
           "wetclutch_validate.txt": {"usage"}, "wetclutch_ingest.txt": {"usage"},
           "wetclutch.txt": {"usage"},   # the command list gains inspect
           "wetclutch_catalog.txt": {"usage"}}   # and --lineage, --stale (issue 40)
for _page, _options in RANGED.items():
    CHANGED[_page] = CHANGED.get(_page, set()) | _options | {"usage"}
for _page in ("simulate", "engage", "gap", "calibrate"):   # --friction takes a store id
    CHANGED[f"wetclutch_{_page}.txt"].add("--friction")
for _page in ("simulate", "engage", "gap"):                # and --flow-factors
    CHANGED[f"wetclutch_{_page}.txt"].add("--flow-factors")
NEW_COMMANDS = {"wetclutch_inspect.txt", "wetclutch_export.txt", "wetclutch_store.txt",
                "wetclutch_update.txt"}
ADDED = {"wetclutch_validate.txt": {"--confirm-units", "--no-consistency-check"},
         "wetclutch_ingest.txt": {"--confirm-units", "--no-consistency-check", "--supersedes"},
         # the lab loop (issue 40): lineage, what an update would redo, superseded datasets
         "wetclutch_catalog.txt": {"--lineage", "--stale", "--reports", "--superseded"},
         **{page: {"--no-range-check"} for page in RANGED}}
# error-controlled thermal steps by default (issue 41); --thermal-step now fixes the step
ADDED["wetclutch_engage.txt"] = ADDED["wetclutch_engage.txt"] | {"--thermal-tolerance"}
# the reduced model's friction a run-time input (issue 41): rom export --friction sets the FMU's
CHANGED["wetclutch_rom.txt"] = CHANGED.get("wetclutch_rom.txt", set()) | {"usage", "--friction"}


def pages(parser: argparse.ArgumentParser, names: list[str]):
    """``(file name, --help text)`` of the parser and of every subcommand below it."""
    yield "_".join(names) + ".txt", parser.format_help()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from pages(sub, names + [name])


def blocks(text: str) -> dict[str, str]:
    """A help page cut into its parts: the usage and each option's entry, by its flag."""
    out, key = {}, "usage"
    for line in text.splitlines():
        stripped = line.lstrip()
        if line.startswith("  ") and stripped.startswith("-") and len(line) - len(stripped) == 2:
            key = stripped.split()[0].rstrip(",")
        out[key] = out.get(key, "") + line + "\n"
    return out


@pytest.fixture(scope="module")
def help_pages() -> dict[str, str]:
    # the pages were frozen at 100 columns: argparse wraps to $COLUMNS
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        return dict(pages(build_parser(), ["wetclutch"]))
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def test_every_command_of_the_previous_version_is_here(help_pages):
    assert sorted(help_pages) == sorted({p.name for p in GOLDEN.glob("*.txt")} | NEW_COMMANDS)


def test_the_top_level_page_only_gains_the_new_commands(help_pages):
    before = (GOLDEN / "wetclutch.txt").read_text().splitlines()
    after = help_pages["wetclutch.txt"].splitlines()
    added = [line for line in after if line not in before]
    assert [a.split()[0] for a in added] == ["inspect", "update", "export", "store"], added


@pytest.mark.parametrize("page", sorted(p.name for p in GOLDEN.glob("*.txt")))
def test_help_pages_are_unchanged_but_where_this_release_changes_them(help_pages, page):
    before, after = blocks((GOLDEN / page).read_text()), blocks(help_pages[page])
    assert set(before) - set(after) == set(), "options removed"
    assert set(after) - set(before) == ADDED.get(page, set()), "options added"
    changed = {k for k in before if before[k] != after[k]}
    assert changed == CHANGED.get(page, set()), {k: (before[k], after[k]) for k in changed}


def test_the_comparison_sees_a_changed_page(help_pages):
    # the check above must be able to fail: a changed word in an option's help is seen
    page = help_pages["wetclutch_simulate.txt"].replace("axial force", "axial load")
    before = blocks(help_pages["wetclutch_simulate.txt"])
    assert {k for k, v in blocks(page).items() if before[k] != v} == {"--force"}


def commands_with_a_preset() -> list[str]:
    found = []
    for name, text in pages(build_parser(), ["wetclutch"]):
        if "--preset" in blocks(text):
            found.append(name[len("wetclutch_"):-len(".txt")])
    return sorted(found)


@pytest.fixture
def toml_spy(monkeypatch):
    """The TOML loader replaced by a spy: a command that reaches it with the file exits 2
    naming it, before any long computation."""
    seen = []

    def spy(path, **options):
        seen.append(str(path))
        raise InputError(f"the clutch TOML reached the loader: {path}")
    monkeypatch.setattr(_clutch, "load", spy)
    return seen


@pytest.fixture(scope="module")
def small_store(tmp_path_factory, manifest) -> Store:
    """A store with one rig trace and one drag curve of a pair each (what cooling-flow and
    drag calibrate from)."""
    store = Store(tmp_path_factory.mktemp("store") / "s")
    for kind in ("rig_trace", "drag_curve"):
        e = next(e for e in manifest if e["kind"] == kind)
        store.ingest(kind, DATASETS / e["path"], material=e["material"], fluid=e["fluid"])
    return store


def test_every_preset_option_takes_a_clutch_toml(cli, toml_spy, tmp_path, pooled_fit_file,
                                                 manifest, small_store):
    trace = next(e for e in manifest if e["kind"] == "rig_trace")
    drag = next(e for e in manifest if e["kind"] == "drag_curve")
    lab = tmp_path / "lab.toml"
    friction = ["--friction", pooled_fit_file]
    lines = {
        "simulate": ["--duty", "case2", "--force", "1e4", "--start-temperature", "80",
                     *friction, "--out", tmp_path / "r.nc"],
        "engage": [*friction, "--gw", "1e-6:1e10:1e-5:1e9", "--permeability", "0",
                   "--inertia", "0.1", "--speed", "1000", "--pressure", "1MPa", "--h0", "50um",
                   "--out", tmp_path / "e.nc"],
        "drag": ["--clearance", "0.1mm", "--flow", "300", "--speed", "0:1000:100", "--out",
                 tmp_path / "d.nc"],
        "gap": [DATASETS / trace["path"], DATASETS / trace["path"], *friction, "--json",
                tmp_path / "g.json", "--quiet"],
        "rom": ["build", *friction, "--out", tmp_path / "rom.nc"],
        "calibrate": ["cooling-flow", "--store", small_store.root, "--material",
                      trace["material"], "--fluid", trace["fluid"], *friction],
    }
    assert sorted(lines) == commands_with_a_preset()   # a new command with --preset joins here
    for command, rest in lines.items():
        code, _, err = cli(command, *rest, "--preset", lab)
        assert code == 2 and f"the clutch TOML reached the loader: {lab}" in err, (command, err)
    code, _, err = cli("calibrate", "drag", "--store", small_store.root, "--material",
                       drag["material"], "--fluid", drag["fluid"], "--preset", lab)
    assert code == 2 and "reached the loader" in err, err
    assert len(toml_spy) == len(lines) + 1


def test_simulate_a_toml_is_the_preset_and_the_face_gives_the_same(cli, tmp_path,
                                                                   pooled_fit_file):
    from wetclutch.simulate import run

    toml = clutch_toml("rig", tmp_path / "rig_copy.toml")
    args = ["--duty", "case2", "--force", "1.2e4", "--start-temperature", "80", "--friction",
            pooled_fit_file, "--quiet"]
    for preset, out in (("rig", "named.nc"), (toml, "file.nc")):
        code, _, err = cli("simulate", "--preset", preset, *args, "--out", tmp_path / out)
        assert code == 0, err
    named, file = (xr.load_dataset(tmp_path / n) for n in ("named.nc", "file.nc"))
    assert file.attrs["preset"] == "rig_copy"
    for v in ("torque", "temperature", "interface_temperature_max"):
        np.testing.assert_array_equal(named[v].values, file[v].values)
    script = run(str(toml), "case2", str(pooled_fit_file), force=1.2e4, start_temperature=80.0)
    for v in ("torque", "temperature"):
        np.testing.assert_array_equal(script[v].values, file[v].values)


def test_drag_the_command_and_the_face_give_the_same(cli, tmp_path):
    from wetclutch.simulate.drag import ML_MIN, DragFactors, drag, parse_speeds

    code, _, err = cli("drag", "--preset", "rig", "--clearance", "0.1mm", "--flow", "300",
                       "--speed", "0:3000:300", "--aerated-shear", "0.2", "--out",
                       tmp_path / "d.nc")
    assert code == 0, err
    command = xr.load_dataset(tmp_path / "d.nc")
    script = drag("rig", parse_speeds("0:3000:300"), clearance=1e-4, oil_flow=300 * ML_MIN,
                  factors=DragFactors(aerated_shear=0.2))
    # the command converts 0.1mm with pint: equal to round-off of that conversion
    np.testing.assert_allclose(script["drag_torque"].values, command["drag_torque"].values,
                               rtol=1e-12)
    assert command.attrs["gaps"] == script.attrs["gaps"] == 1
