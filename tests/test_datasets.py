"""The shipped datasets: reproducible, documented, ingestible, and true to the thesis."""

import hashlib
import json

import numpy as np
import pytest
import xarray as xr

import generate
from wetclutch import wcdata
from wetclutch.wcdata._store import Store
from wetclutch.workflows._demo import ingest_shipped

from .conftest import DATASETS


def _same(a, b, rtol: float = 1e-12) -> bool:
    """Equal, floats to ``rtol`` (the FFT and the pairwise sums of the topography generator
    round in the last bits differently on other CPUs)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k], rtol) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y, rtol) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float):
        return a == pytest.approx(b, rel=rtol)
    return a == b


def test_generator_reproduces_the_committed_files(tmp_path):
    manifest = generate.generate(tmp_path)
    committed = json.loads((DATASETS / "manifest.json").read_text())
    # byte-equal files have equal sha256; a file that differs must hold the same numbers
    strip = [{k: v for k, v in e.items() if k != "sha256"} for e in committed]
    assert _same(strip, [{k: v for k, v in e.items() if k != "sha256"} for e in manifest])
    assert _same(json.loads((DATASETS / "truth.json").read_text()),
                 json.loads((tmp_path / "truth.json").read_text()))
    for entry in manifest:
        new = hashlib.sha256((tmp_path / entry["path"]).read_bytes()).hexdigest()
        old = hashlib.sha256((DATASETS / entry["path"]).read_bytes()).hexdigest()
        if new != old:
            a = wcdata.read(entry["kind"], tmp_path / entry["path"], attrs=entry.get("attrs"))
            b = wcdata.read(entry["kind"], DATASETS / entry["path"], attrs=entry.get("attrs"))
            for name in b.variables:
                scale = float(np.nanmax(np.abs(b[name].values))) if b[name].size else 0.0
                np.testing.assert_allclose(a[name].values, b[name].values, rtol=1e-12,
                                           atol=1e-12 * scale, err_msg=entry["path"])


def test_shipped_set_is_complete(manifest):
    kinds = {}
    for e in manifest:
        kinds.setdefault(e["kind"], set()).add((e["material"], e["fluid"]))
    materials = {"bronze_normal", "bronze_high", "bronze_low"}
    assert {m for m, _ in kinds["pin_on_disc"]} == materials
    assert {f for _, f in kinds["pin_on_disc"]} == {"lsc_fluid", "atf"}
    for kind, fluid in (("permeability", "water"), ("topography", "none"),
                        ("compression", "none")):
        assert kinds[kind] == {(m, fluid) for m in materials}
    assert kinds["rig_trace"] == {(m, f) for m in materials for f in ("lsc_fluid", "atf")}
    rig = [e for e in manifest if e["kind"] == "rig_trace"]
    assert len(rig) == 6 * 6 + 2  # Case 1 and 2 at three forces per pair, and paper E
    total = sum((DATASETS / e["path"]).stat().st_size for e in manifest)
    assert total < 20e6


@pytest.fixture(scope="module")
def shipped_store(tmp_path_factory):
    store = Store(tmp_path_factory.mktemp("shipped") / "store")
    ingest_shipped(store, quiet=True)
    return store


def test_every_shipped_file_ingests_and_round_trips(shipped_store, manifest):
    records = {r.source_file: r for r in shipped_store.records()}
    assert len(records) == len(manifest)
    for entry in manifest:
        path = DATASETS / entry["path"]
        rec = records[str(path.resolve())]
        direct = wcdata.read(entry["kind"], path, attrs=entry.get("attrs"))
        stored = shipped_store.open(rec.id)
        xr.testing.assert_equal(stored.drop_attrs(), direct.drop_attrs())
        wcdata.validate(stored)


def test_truth_matches_the_thesis_numbers():
    mu = generate.friction_truth
    # 45 Nm at 10.3 kN on one interface, 47.8 mm: mu = 0.0914 at 80-90 degC, 50 rpm (paper A)
    v50 = 50 * 2 * np.pi / 60 * 0.0478
    needed = 45.0 / (10300 * 0.0478)
    for T in (80.0, 90.0):
        assert mu(v50, T, 3.9e6, "lsc_fluid", "bronze_normal") == pytest.approx(needed, abs=0.004)
    # about 0.1 at 0.5 m/s for all loads and temperatures (Fig. B.9)
    for T in (22.0, 60.0, 100.0):
        for p in (4e6, 8e6):
            assert mu(0.5, T, p, "lsc_fluid", "bronze_normal") == pytest.approx(0.1, abs=0.004)
    # the largest difference between loads is at most about 5 % (paper B)
    ratio = mu(0.2, 30.0, 4e6, "lsc_fluid", "bronze_normal") / mu(0.2, 30.0, 8e6, "lsc_fluid",
                                                                   "bronze_normal")
    assert 1.0 < ratio <= 1.05


def test_friction_in_the_files_is_the_truth_plus_documented_noise(manifest):
    """Recorded mu minus the truth at the recorded v, T, p has the documented noise."""
    entry = next(e for e in manifest if e["path"].endswith("bronze_normal_lsc_fluid_8MPa.csv"))
    ds = wcdata.read("pin_on_disc", DATASETS / entry["path"])
    truth = generate.friction_truth(ds["sliding_speed"].values, ds["temperature"].values, 8e6,
                                    "lsc_fluid", "bronze_normal")
    resid = ds["friction_coefficient"].values - truth
    load = ds["normal_load"].values.mean()
    sigma = np.hypot(generate.FORCE_NOISE, generate.FORCE_RESOLUTION / np.sqrt(12)) / load
    assert abs(resid.mean()) < 3 * sigma / np.sqrt(resid.size)
    assert resid.std() == pytest.approx(sigma, rel=0.05)


def test_permeability_logs_carry_darcy_flow(manifest):
    entry = next(e for e in manifest if e["path"].endswith("bronze_normal_sealed_plain.tsv"))
    ds = wcdata.read("permeability", DATASETS / entry["path"])
    spec = generate.PERMEABILITY_SPECIMEN
    area = spec["lining_thickness"] * spec["specimen_width"] * spec["bulk_width_fraction"]
    # last 100 s of the 2 bar step: Eq. C.3 gives back the true K within the balance resolution
    t = ds["time"].values
    sel = (t > 500) & (t < 600)
    mdot = np.polyfit(t[sel], ds["mass_bulk"].values[sel], 1)[0]
    rho, eta = generate.water_properties(float(ds["inlet_temperature"][sel].mean()), 2e5)
    k = mdot * eta * spec["flow_length"] / (area * rho * 2e5)
    assert k == pytest.approx(entry["truth"]["K_apparent"], rel=0.03)
    # sealed and without a surface layer's groove, all the flow is the bulk's (Eq. C.3)
    assert k == pytest.approx(entry["truth"]["K_bulk"], rel=0.03)


def test_topography_roughness_as_documented(manifest):
    entry = next(e for e in manifest if e["path"].endswith("topo_bronze_normal.opd"))
    h = wcdata.read("topography", DATASETS / entry["path"])["height"].values
    ra, rsk = [], []
    for row in h:
        r = row[np.isfinite(row)]
        r = r - r.mean()
        ra.append(np.mean(np.abs(r)))
        rsk.append(np.mean(r**3) / np.mean(r**2) ** 1.5)
    assert np.mean(ra) == pytest.approx(18.7e-6, rel=0.01)
    assert np.mean(rsk) == pytest.approx(-1.26, abs=0.1)
    assert np.isnan(h).mean() == pytest.approx(0.005, abs=1e-3)


def test_compression_lining_deflects_less_than_the_machine_precision(manifest):
    entry = next(e for e in manifest if e["path"].endswith("compression_bronze_normal.csv"))
    ds = wcdata.read("compression", DATASETS / entry["path"])
    c = generate.COMPRESSION
    load, empty = ds["load"].values, ds["load_empty"].values
    # section 6.1: 1 kN <-> 5.7 MPa, to the thesis' last digit
    assert load.max() / ds.attrs["specimen_area"] == pytest.approx(5.7e6, abs=0.05e6)
    # the lining's shortening at the top of the load: the specimen's reading less the empty
    # machine's, each averaged over the readings above 98 % of the load
    top, top_empty = load > 0.98 * load.max(), empty > 0.98 * empty.max()
    shortening = ds["displacement"].values[top].mean() - \
        ds["displacement_empty"].values[top_empty].mean()
    stderr = np.hypot(ds["displacement"].values[top].std(ddof=1) / np.sqrt(top.sum()),
                      ds["displacement_empty"].values[top_empty].std(ddof=1)
                      / np.sqrt(top_empty.sum()))
    lining = generate.lining_strain(c["max_load"] / c["specimen_area"], "bronze_normal") \
        * c["lining_thickness"]
    assert shortening == pytest.approx(lining, abs=3 * stderr)
    assert shortening < 4e-6   # below the Dartec's stated +-4 um (section 6.1)
    assert ds.sizes["sample"] == ds.sizes["sample_empty"] == 2 * c["samples_per_branch"] + 1


def test_shipped_files_match_their_manifest_sha256(manifest):
    """The rig traces are frozen data: a model change must never change them (datasets/
    README.md, "Rig traces"); every other file is pinned the same way."""
    for entry in manifest:
        digest = hashlib.sha256((DATASETS / entry["path"]).read_bytes()).hexdigest()
        assert digest == entry["sha256"], entry["path"]
    rigs = [e for e in manifest if e["kind"] == "rig_trace"]
    assert len(rigs) == 38 and all(e["truth"]["model"] == "sector3d" for e in rigs)


def test_rig_traces_carry_dropouts_flagged_invalid(manifest):
    from wetclutch import wcdata as wcdata

    entry = next(e for e in manifest if e["kind"] == "rig_trace")
    ds = wcdata.read("rig_trace", DATASETS / entry["path"])
    valid = ds["valid"].values
    assert ds["valid"].attrs["flag_meanings"] == "dropout valid"
    assert (valid == 0).sum() == entry["truth"]["dropouts"] > 0
    assert np.isnan(ds["torque"].values[valid == 0]).all()
    assert np.isfinite(ds["torque"].values[valid == 1]).all()
    clean = wcdata.valid_samples(ds)
    assert clean.sizes["time"] == int(valid.sum()) and np.isfinite(clean["temperature"]).all()


def test_the_frozen_traces_are_what_the_generator_writes(tmp_path, manifest):
    """Today's generator still writes the frozen traces byte for byte: the paper E 10 kN trace,
    the first of its own random stream, regenerated (the others follow the same code)."""
    raw = tmp_path / "raw"
    raw.mkdir()
    _, heights = generate.write_material(raw, "bronze_normal")
    force, start = generate.PAPER_E_CASES[0]
    entry = generate.write_world_trace(raw, generate.paper_e_rng(), "bronze_normal", "lsc_fluid",
                                       generate.paper_e_duty(force, start), "paper_e",
                                       generate.lining_flow_factors(heights, "bronze_normal"))
    frozen = next(e for e in manifest if e["path"] == entry["path"])
    assert hashlib.sha256((tmp_path / entry["path"]).read_bytes()).hexdigest() == \
        frozen["sha256"]
