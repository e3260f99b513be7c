"""The lab loop (``wetclutch update``): an inbox described by wetclutch.toml files, products
redone exactly when their inputs change, content-addressed ids, lineage and supersession.

The default-run cases use pin-on-disc sweeps and compression tests only (fits of a few
seconds, no reports); the reports, a replaced topography and the crash test are slow cases.
"""

import shutil
import sqlite3
import time
from pathlib import Path

import pytest

from wetclutch.calibration import calibrate_friction, calibrate_modulus
from wetclutch.cli import main
from wetclutch.wcdata import InputError, Store, StoreError
from wetclutch.wcdata._inbox import read_config, scan_inbox
from wetclutch.workflows._shipped_inbox import shipped_inbox
from wetclutch.workflows._update import plan, update

from .conftest import ROOT

DATASETS = ROOT / "datasets"
POD = "pin_on_disc"


def _first(e: dict) -> bool:
    """Two pairs' 4 and 6 MPa sweeps and both materials' compression tests."""
    name = Path(e["path"]).name
    return (e["kind"] == POD and e["fluid"] == "lsc_fluid"
            and e["material"] in ("bronze_normal", "bronze_high")
            and ("4MPa" in name or "6MPa" in name)) or \
        (e["kind"] == "compression" and e["material"] in ("bronze_normal", "bronze_high"))


def _mtimes(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*")
            if p.is_file()}


def _made(summary) -> set[str]:
    return {line.split(" (")[0] for line in summary.done}


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    root = tmp_path_factory.mktemp("loop")
    inbox = shipped_inbox(root / "inbox", keep=_first)
    first = update(root / "store", inbox=inbox, quiet=True)
    return root, inbox, first


def test_first_update_ingests_the_inbox_and_makes_every_fit(loop):
    root, _, first = loop
    assert not first.refused and not first.failed
    assert len(first.ingested) == 6
    assert _made(first) == {"modulus bronze_high", "modulus bronze_normal",
                            "friction bronze_normal/lsc_fluid", "matrix bronze_normal/lsc_fluid",
                            "friction bronze_high/lsc_fluid", "matrix bronze_high/lsc_fluid",
                            "simulations bronze_normal/lsc_fluid",
                            "simulations bronze_high/lsc_fluid"}
    store = Store(root / "store")
    assert {r.material for r in store.records(kind="friction_surface")} == \
        {"bronze_normal", "bronze_high"}


def test_nothing_new_touches_nothing_and_is_quick(loop):
    root, inbox, _ = loop
    before, inbox_before = _mtimes(root / "store"), _mtimes(inbox)
    start = time.monotonic()
    again = update(root / "store", inbox=inbox, quiet=True)
    seconds = time.monotonic() - start
    assert not again.ingested and not again.done and not again.planned
    assert again.unchanged_files == 6
    assert seconds < 2.0   # the bound for a no-op update
    assert _mtimes(root / "store") == before and _mtimes(inbox) == inbox_before


def test_a_new_sweep_refits_its_pair_only(loop, tmp_path):
    root, inbox, _ = loop
    store_dir = tmp_path / "store"
    shutil.copytree(root / "store", store_dir)
    box = tmp_path / "inbox"
    shutil.copytree(inbox, box)
    other = {r.id for r in Store(store_dir).records() if r.material == "bronze_high"}
    name = "pod_bronze_normal_lsc_fluid_8MPa.csv"
    shutil.copyfile(DATASETS / "raw" / name, box / "bronze_normal" / "lsc_fluid" / POD / name)
    assert [t.name for t in plan(store_dir)] == []   # the store alone does not know yet
    dry = update(store_dir, inbox=box, dry_run=True, quiet=True)
    assert any("8MPa" in line for line in dry.ingested) and not dry.done
    expected = {"friction bronze_normal/lsc_fluid", "matrix bronze_normal/lsc_fluid",
                "simulations bronze_normal/lsc_fluid"}
    assert {t.name for t in dry.planned} == expected   # the plan names what the update does
    done = update(store_dir, inbox=box, quiet=True)
    assert _made(done) == expected
    store = Store(store_dir)
    assert {r.id for r in store.records() if r.material == "bronze_high"} == other
    pooled = [r for r in store.records(kind="friction_surface", material="bronze_normal")
              if r.conditions["pressure"] == "pooled"]
    assert len(pooled) == 1 and len(pooled[0].parents) == 3   # the new fit is the current one
    older = [r for r in store.records(kind="friction_surface", material="bronze_normal",
                                      superseded=True) if r.superseded_by]
    assert [r.superseded_by for r in older if r.conditions["pressure"] == "pooled"] == \
        [pooled[0].id]


def test_a_changed_setting_reingests_and_refits_what_used_it(loop, tmp_path):
    root, inbox, _ = loop
    store_dir, box = tmp_path / "store", tmp_path / "inbox"
    shutil.copytree(root / "store", store_dir)
    shutil.copytree(inbox, box)
    toml = box / "bronze_high" / "none" / "compression" / "wetclutch.toml"
    old = Store(store_dir).records(kind="compression", material="bronze_high")[0]
    # the same bytes read with another attribute: an operator corrects the lining thickness
    # the file states (0.6 mm)
    assert old.conditions["specimen_thickness"] == pytest.approx(0.6e-3)
    toml.write_text(toml.read_text() + '\n[attrs]\nspecimen_thickness = "0.65 mm"\n')
    done = update(store_dir, inbox=box, quiet=True)
    assert not done.failed, done.failed
    assert len(done.ingested) == 1 and f"supersedes {old.id}" in done.ingested[0]
    assert _made(done) == {"modulus bronze_high", "simulations bronze_high/lsc_fluid"}
    store = Store(store_dir)
    assert store.record(old.id).superseded_by is not None
    assert [r.id for r in store.records(kind="compression", material="bronze_high")] != [old.id]


def test_a_refused_file_is_named_and_does_not_stop_the_others(loop, tmp_path):
    root, inbox, _ = loop
    store_dir, box = tmp_path / "store", tmp_path / "inbox"
    shutil.copytree(root / "store", store_dir)
    shutil.copytree(inbox, box)
    bad = box / "bronze_normal" / "lsc_fluid" / POD / "broken.csv"
    bad.write_text("not,a,sweep\n1,2\n")
    shutil.copyfile(DATASETS / "raw" / "pod_bronze_high_lsc_fluid_8MPa.csv",
                    box / "bronze_high" / "lsc_fluid" / POD / "pod_bronze_high_lsc_fluid_8MPa.csv")
    done = update(store_dir, inbox=box, quiet=True)
    assert len(done.refused) == 1 and done.refused[0].startswith(
        "bronze_normal/lsc_fluid/pin_on_disc/broken.csv: ")
    assert len(done.ingested) == 1 and "8MPa" in done.ingested[0]
    assert "friction bronze_high/lsc_fluid" in _made(done)
    again = update(store_dir, inbox=box, quiet=True)   # still refused, not retried
    assert again.refused == done.refused and not again.done
    assert main(["update", "--store", str(store_dir), "--inbox", str(box), "--quiet"]) == 2


def test_content_addressed_fits_are_stored_once(loop, tmp_path):
    root, _, _ = loop
    store_dir = tmp_path / "store"
    shutil.copytree(root / "store", store_dir)
    store = Store(store_dir)
    n = len(store.records(superseded=True))
    a = calibrate_friction(store, "bronze_normal", "lsc_fluid")
    b = calibrate_modulus(store, "bronze_normal")
    assert len(store.records(superseded=True)) == n   # the same inputs: the stored fits
    assert a.record.id in {r.id for r in store.records(kind="friction_surface")}
    assert b.record.id == store.records(kind="modulus", material="bronze_normal")[0].id


def test_lineage_names_parents_and_children(loop, capsys):
    root, _, _ = loop
    store = Store(root / "store")
    sweep = store.records(kind=POD, material="bronze_normal")[0]
    parents, children = store.lineage(sweep.id)
    assert parents == []
    kinds = {rec.kind for _, rec in children}
    assert {"friction_surface", "friction_matrix"} <= kinds
    fit = next(rec for _, rec in children if rec.kind == "friction_surface")
    up, _ = store.lineage(fit.id)
    assert sweep.id in {rec.id for _, rec in up}
    assert main(["catalog", "--store", str(root / "store"), "--lineage", fit.id]) == 0
    out = capsys.readouterr().out
    assert sweep.id in out and sweep.dataset_sha256[:12] in out and "made from:" in out
    assert main(["catalog", "--store", str(root / "store"), "--stale"]) == 0
    assert capsys.readouterr().out.strip() == "nothing is stale"


def test_supersedes_keeps_the_old_dataset_and_fits_use_the_new(tmp_path):
    store = Store(tmp_path / "store")
    raw = DATASETS / "raw"
    first = store.ingest(POD, raw / "pod_bronze_low_lsc_fluid_4MPa.csv",
                         material="bronze_low", fluid="lsc_fluid").record
    with pytest.raises(StoreError, match="supersede"):
        store.ingest(POD, raw / "pod_bronze_low_lsc_fluid_4MPa.csv", material="bronze_low",
                     fluid="lsc_fluid", attrs={"pin_diameter": "3 mm"})
    second = store.ingest(POD, raw / "pod_bronze_low_lsc_fluid_6MPa.csv", material="bronze_low",
                          fluid="lsc_fluid", supersedes=first.id).record
    assert store.record(first.id).superseded_by == second.id
    assert [r.id for r in store.records(kind=POD)] == [second.id]
    assert {r.id for r in store.records(kind=POD, superseded=True)} == {first.id, second.id}
    with pytest.raises(StoreError, match="superseded by"):
        store.ingest(POD, raw / "pod_bronze_low_lsc_fluid_8MPa.csv", material="bronze_low",
                     fluid="lsc_fluid", supersedes=first.id)
    fit = calibrate_friction(store, "bronze_low", "lsc_fluid")
    assert [p["id"] for p in fit.record.parents] == [second.id]
    # a rebuilt catalog knows the supersession again, from the datasets alone
    store.catalog.path.unlink()
    for extra in ("-wal", "-shm"):
        Path(f"{store.catalog.path}{extra}").unlink(missing_ok=True)
    store.rebuild()
    assert store.record(first.id).superseded_by == second.id


def test_a_version_1_catalog_reads_and_migrates(tmp_path):
    store = Store(tmp_path / "store")
    store.ingest(POD, DATASETS / "raw" / "pod_bronze_low_lsc_fluid_4MPa.csv",
                 material="bronze_low", fluid="lsc_fluid")
    conn = sqlite3.connect(store.catalog.path)
    conn.execute("ALTER TABLE datasets DROP COLUMN lineage")
    conn.execute("ALTER TABLE datasets DROP COLUMN superseded_by")
    conn.execute("PRAGMA user_version=1")
    conn.commit()
    conn.close()
    assert len(store.records()) == 1   # read as it is
    assert store.migrate() == (1, 2)
    assert store.migrate() == (2, 2)
    assert store.records()[0].superseded_by is None


def test_inbox_configuration_is_inherited_overridden_and_strict(tmp_path):
    box = tmp_path / "inbox"
    (box / "a" / "b").mkdir(parents=True)
    (box / "wetclutch.toml").write_text('material = "m1"\nfluid = "f1"\n[attrs]\nx = "1"\n')
    (box / "a" / "wetclutch.toml").write_text(
        'kind = "pin_on_disc"\nignore = ["*.md"]\n[attrs]\ny = "2"\n'
        '[[files]]\npattern = "b/*_hs.csv"\n[files.attrs]\nsweep = "high_speed"\n')
    (box / "a" / "b" / "wetclutch.toml").write_text('fluid = "f2"\n')
    for name in ("a/one.csv", "a/notes.md", "a/b/two_hs.csv", "a/b/three.csv", "loose.csv"):
        (box / name).write_text("x")
    files = {f.rel: f for f in scan_inbox(box)}
    assert set(files) == {"a/one.csv", "a/b/two_hs.csv", "a/b/three.csv", "loose.csv"}
    assert files["a/one.csv"].options["attrs"] == {"x": "1", "y": "2"}
    assert files["a/b/three.csv"].options["fluid"] == "f2"
    assert files["a/b/two_hs.csv"].options["attrs"]["sweep"] == "high_speed"
    assert "sweep" not in files["a/b/three.csv"].options["attrs"]
    assert "kind not given" in files["loose.csv"].problem
    (box / "a" / "b" / "wetclutch.toml").write_text('fluids = "f2"\n')
    with pytest.raises(InputError, match=r"unknown key 'fluids' \(did you mean 'fluid'\?\)"):
        read_config(box / "a" / "b" / "wetclutch.toml")
    refused = {f.rel: f.problem for f in scan_inbox(box)}
    assert "unknown key 'fluids'" in refused["a/b/three.csv"] and not refused["a/one.csv"]
    (box / "a" / "wetclutch.toml").write_text('kind = "pin_on_dsic"\n')
    with pytest.raises(InputError, match="did you mean 'pin_on_disc'"):
        read_config(box / "a" / "wetclutch.toml")


def _write_topography(path: Path, seed: int) -> None:
    """A 16 x 16 height map (2 um pitch, about 1 um rms) as a profiler xyz export; seeded."""
    import numpy as np

    z = np.random.default_rng(seed).normal(0.0, 1.0, (16, 16))
    rows = [f"{2.0 * i:.1f};{2.0 * j:.1f};{z[j, i]:.4f}" for j in range(16) for i in range(16)]
    path.write_text("x [um];y [um];z [um]\n" + "\n".join(rows) + "\n")


def test_a_replaced_topography_redoes_its_materials_surface_products_only(loop, tmp_path):
    root, inbox, _ = loop
    store_dir, box = tmp_path / "store", tmp_path / "inbox"
    shutil.copytree(root / "store", store_dir)
    shutil.copytree(inbox, box)
    folder = box / "bronze_normal" / "none" / "topography"
    folder.mkdir()
    (folder / "wetclutch.toml").write_text('kind = "topography"\n')
    _write_topography(folder / "topo.xyz", seed=1)
    first = update(store_dir, inbox=box, quiet=True)
    assert _made(first) == {"roughness bronze_normal", "flow-factors bronze_normal",
                            "simulations bronze_normal/lsc_fluid"}, first.failed
    store = Store(store_dir)
    old = store.records(kind="topography")[0]
    kept = {r.id for r in store.records() if r.kind in ("modulus", "friction_surface")}
    _write_topography(folder / "topo.xyz", seed=2)
    again = update(store_dir, inbox=box, quiet=True)
    assert f"supersedes {old.id}" in again.ingested[0]
    assert _made(again) == {"roughness bronze_normal", "flow-factors bronze_normal",
                            "simulations bronze_normal/lsc_fluid"}, again.failed
    assert {r.id for r in store.records() if r.kind in ("modulus", "friction_surface")} == kept
    rough = store.records(kind="roughness", material="bronze_normal")
    assert len(rough) == 1 and rough[0].lineage["inputs"][0]["id"] != old.id


def test_the_catalog_marks_what_was_superseded(tmp_path, capsys):
    store = Store(tmp_path / "store")
    raw = DATASETS / "raw"
    first = store.ingest(POD, raw / "pod_bronze_low_lsc_fluid_4MPa.csv", material="bronze_low",
                         fluid="lsc_fluid").record
    assert main(["ingest", POD, str(raw / "pod_bronze_low_lsc_fluid_6MPa.csv"), "--store",
                 str(store.root), "--material", "bronze_low", "--fluid", "lsc_fluid",
                 "--supersedes", first.id]) == 0
    second = store.records(kind=POD)[0]
    assert main(["catalog", "--store", str(store.root)]) == 0
    listed = capsys.readouterr().out
    assert second.id in listed and first.id not in listed
    assert main(["catalog", "--store", str(store.root), "--superseded"]) == 0
    assert f"[superseded by {second.id}]" in capsys.readouterr().out
    assert main(["ingest", POD, str(raw / "pod_bronze_low_lsc_fluid_8MPa.csv"), "--store",
                 str(store.root), "--material", "bronze_low", "--fluid", "lsc_fluid",
                 "--supersedes", "pin_on_disc-0000000000000000"]) == 2
    assert "no dataset with id 'pin_on_disc-0000000000000000'" in capsys.readouterr().err


def test_a_fit_removed_from_the_store_is_made_again(loop, tmp_path):
    root, inbox, _ = loop
    store_dir = tmp_path / "store"
    shutil.copytree(root / "store", store_dir)
    store = Store(store_dir)
    modulus = store.records(kind="modulus", material="bronze_high")[0]
    store.remove(modulus.id)
    assert [t.name for t in plan(store_dir)] == ["modulus bronze_high",
                                                 "simulations bronze_high/lsc_fluid"]
    done = update(store_dir, quiet=True)
    # made again under the same id (the same inputs): what depends on it is current
    assert _made(done) == {"modulus bronze_high"}
    assert store.records(kind="modulus", material="bronze_high")[0].id == modulus.id


def test_a_failed_product_is_listed_until_its_inputs_change(loop, tmp_path, monkeypatch):
    from wetclutch.calibration import CalibrationError, _run

    root, inbox, _ = loop
    store_dir, box = tmp_path / "store", tmp_path / "inbox"
    shutil.copytree(root / "store", store_dir)
    shutil.copytree(inbox, box)

    def refused(store, material):
        raise CalibrationError(f"modulus of {material}: cannot be trusted")
    monkeypatch.setattr(_run, "calibrate_modulus", refused)   # the bookkeeping, not the fit
    toml = box / "bronze_high" / "none" / "compression" / "wetclutch.toml"
    toml.write_text(toml.read_text() + '\n[attrs]\nspecimen_thickness = "0.65 mm"\n')
    first = update(store_dir, inbox=box, quiet=True)
    assert [f.split(":")[0] for f in first.failed] == ["modulus bronze_high"]
    assert "cannot be trusted" in first.failed[0]
    again = update(store_dir, inbox=box, quiet=True)   # not retried, still listed
    assert not again.done and not again.planned
    assert again.failed == [f"{first.failed[0]} (earlier; inputs unchanged since)"]
    assert main(["update", "--store", str(store_dir), "--inbox", str(box), "--quiet"]) == 2
    monkeypatch.undo()
    toml.write_text(toml.read_text().replace("0.65 mm", "0.6 mm"))   # its input changes
    fixed = update(store_dir, inbox=box, quiet=True)
    assert "modulus bronze_high" in _made(fixed) and not fixed.failed


def test_simulations_of_different_traces_are_all_current(tmp_path):
    import numpy as np
    import xarray as xr

    store = Store(tmp_path / "store")
    rec = store.ingest(POD, DATASETS / "raw" / "pod_bronze_low_lsc_fluid_4MPa.csv",
                       material="bronze_low", fluid="lsc_fluid").record

    def result(value: float):
        return lambda: xr.Dataset({"torque": ("time", np.full(3, value),
                                              {"units": "N m", "long_name": "torque"})},
                                  coords={"time": ("time", np.arange(3.0),
                                                   {"units": "s", "long_name": "time"})})
    a = store.product("simulation", "bronze_low", "lsc_fluid", [rec], {"trace": "a"}, 1,
                      result(1.0))
    b = store.product("simulation", "bronze_low", "lsc_fluid", [rec], {"trace": "b"}, 1,
                      result(2.0))
    assert {r.id for r in store.records(kind="simulation")} == \
        {a.attrs["store_id"], b.attrs["store_id"]}
    again = store.product("simulation", "bronze_low", "lsc_fluid", [rec], {"trace": "a"}, 1,
                          result(99.0))   # stored: not computed again
    assert float(again["torque"][0]) == 1.0


def test_inbox_entries_folders_and_profiles(tmp_path):
    box = tmp_path / "inbox"
    (box / "sub").mkdir(parents=True)
    (box / "wetclutch.toml").write_text(
        'kind = "pin_on_disc"\nmaterial = "m"\nfluid = "f"\n'
        '[[files]]\npattern = "sub/*.csv"\nfluid = "from_entry"\n')
    (box / "sub" / "wetclutch.toml").write_text('fluid = "own"\n')
    (box / "sub" / "a.csv").write_text("x")
    (box / "rig.toml").write_text("[profile]\n")      # configuration, never data
    (box / "b.csv").write_text("x")
    (box / "sub2").mkdir()
    (box / "sub2" / "wetclutch.toml").write_text('format = "csv"\nprofile = "../rig.toml"\n')
    (box / "sub2" / "c.csv").write_text("x")
    files = {f.rel: f for f in scan_inbox(box)}
    assert set(files) == {"b.csv", "sub/a.csv", "sub2/c.csv"}
    assert files["sub/a.csv"].options["fluid"] == "own"   # the folder's own key wins
    assert "both 'format' and 'profile'" in files["sub2/c.csv"].problem
    before = files["b.csv"].settings_sha256
    (box / "sub2" / "wetclutch.toml").write_text('profile = "../rig.toml"\n')
    profiled = {f.rel: f for f in scan_inbox(box)}["sub2/c.csv"]
    digest = profiled.settings_sha256
    (box / "rig.toml").write_text("[profile]\n# corrected\n")   # a corrected profile
    assert {f.rel: f for f in scan_inbox(box)}["sub2/c.csv"].settings_sha256 != digest
    assert {f.rel: f for f in scan_inbox(box)}["b.csv"].settings_sha256 == before
