"""Partial designs calibrate what they identify (issue 38): files of one pair at one temperature
each pool into one fit, the terms a design cannot identify are held and named with the design
that would identify them, the repeatability compares like with like, and fits get a catalog
label. The data come from ``datasets/partial_designs.py`` (seeded; its docstring gives the truth,
the noise and why)."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import generate
import partial_designs
from wetclutch import wcdata
from wetclutch.calibration._errors import CalibrationError
from wetclutch.calibration._friction import (
    A3_HELD,
    SPEED_LEVEL_WIDTH,
    TEMPERATURE_LEVEL_WIDTH,
    Samples,
    count_levels,
    design_of,
    fit_surface,
    flooded_samples,
    load_held,
)
from wetclutch.calibration._matrix import fit_matrix
from wetclutch.calibration._permeability import permeability_dataset
from wetclutch.calibration._run import calibrate_friction, calibrate_matrix
from wetclutch.simulate._friction import SURFACE_PARAMS, friction_surface
from wetclutch.wcdata import _catalog
from wetclutch.wcdata._store import Store

from .conftest import DATASETS

PAIR = (partial_designs.MATERIAL, partial_designs.FLUID)
TRUTH = np.array([partial_designs.TRUTH[k] for k in SURFACE_PARAMS])


def design_store(root, temperatures, repeats=1) -> Store:
    """A store holding the generator's files of ``temperatures``, one pair."""
    store = Store(root / "store")
    for e in partial_designs.write_design(root / "raw", temperatures, repeats=repeats):
        store.ingest(e["kind"], e["path"], material=e["material"], fluid=e["fluid"])
    return store


@pytest.fixture(scope="module")
def three(tmp_path_factory):
    store = design_store(tmp_path_factory.mktemp("three"), partial_designs.TEMPERATURES)
    return store, calibrate_friction(store, *PAIR)


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    store = design_store(tmp_path_factory.mktemp("single"), (40.0,))
    return store, calibrate_friction(store, *PAIR)


def held_of(ds) -> dict[str, dict]:
    return {t: h for h in json.loads(ds.attrs["held_terms"]) for t in h["terms"]}


def test_three_temperatures_recover_the_pooled_truth(three):
    """Acceptance: three files at 40, 70 and 100 degC; every identified term within 3 standard
    errors of the generator's truth (jointly too: the Mahalanobis distance of the eight below
    chi2(8)'s 99.9 % point) and mu within 0.005 of it over the measured (v, T) range."""
    _, done = three
    ds = done.dataset
    assert ds.attrs["n_series"] == 3 and ds.attrs["temperature_levels"] == 3
    free = np.array([k not in held_of(ds) for k in SURFACE_PARAMS])
    assert [k for k, f in zip(SURFACE_PARAMS, free, strict=True) if not f] == ["a6"]
    value, err = ds["value"].values, ds["stderr"].values
    z = (value[free] - TRUTH[free]) / err[free]
    assert np.all(np.abs(z) < 3), dict(zip(np.array(SURFACE_PARAMS)[free], z, strict=True))
    cov = ds["covariance"].values[np.ix_(free, free)]
    d = value[free] - TRUTH[free]
    assert d @ np.linalg.solve(cov, d) < stats.chi2.ppf(0.999, free.sum())
    v = np.linspace(ds.attrs["v_min"], ds.attrs["v_max"], 40)[:, None]
    T = np.linspace(ds.attrs["T_min"], ds.attrs["T_max"], 61)[None, :]
    assert np.abs(friction_surface(v, T, value) - partial_designs.truth(v, T)).max() <= 0.005


def test_three_temperatures_hold_the_cubic_term_and_say_why(three):
    store, done = three
    ds = done.dataset
    held = held_of(ds)
    assert set(held) == {"a6", "n"}
    assert float(ds["value"].sel(param="a6")) == 0.0
    assert float(ds["stderr"].sel(param="a6")) == 0.0
    assert not ds["covariance"].sel(param="a6").values.any()
    assert "3 temperature levels (40, 70, 100 degC)" in held["a6"]["reason"]
    assert "not T^3" in held["a6"]["reason"]
    assert held["a6"]["hint"] == "measure at 4 or more temperatures to identify all of Eq. 7.1"
    assert held["n"]["reason"] == "one pressure, 4 MPa"
    # the valid range is what was measured, and the fit says where it interpolates
    samples = flooded_samples(store.open_all(kind="pin_on_disc"))
    assert (ds.attrs["T_min"], ds.attrs["T_max"]) == (samples.T.min(), samples.T.max())
    assert (ds.attrs["v_min"], ds.attrs["v_max"]) == (samples.v.min(), samples.v.max())
    assert len(json.loads(ds.attrs["temperature_clusters"])) == 3
    assert "held, not fitted: T^3 term (a6) held: 3 temperature levels" in done.summary
    # one series per temperature: nothing measured alike, so no spread is judged
    assert np.isnan(ds.attrs["series_spread_max"]) and "series_spread" not in ds
    assert ds.attrs["series_spread_note"].startswith("not judged: no two of the 3 series")


def test_a_single_temperature_file_holds_the_temperature_terms(single, cli):
    store, done = single
    ds = done.dataset
    held = held_of(ds)
    assert set(held) == {"a4", "a5", "a6", "a8", "n"}
    reason = held["a4"]["reason"]
    assert reason.startswith("one temperature level, 40 degC (")
    assert "vT is collinear with v" in reason
    for name in ("a4", "a5", "a6", "a8"):
        assert float(ds["value"].sel(param=name)) == 0.0
        assert float(ds["stderr"].sel(param=name)) == 0.0
    assert ds.attrs["fitted_terms"] == "a1, a2, a3, a7, a9"
    assert ds.attrs["label"] == "pooled, isothermal 40 degC"
    assert ds.attrs["T_max"] - ds.attrs["T_min"] < TEMPERATURE_LEVEL_WIDTH
    # mu over what was measured: the identified terms carry the truth at that temperature
    v = np.linspace(ds.attrs["v_min"], ds.attrs["v_max"], 40)[:, None]
    T = np.linspace(ds.attrs["T_min"], ds.attrs["T_max"], 9)[None, :]
    assert np.abs(friction_surface(v, T, ds["value"].values)
                  - partial_designs.truth(v, T)).max() <= 0.005
    assert ds.attrs["series_spread_note"].startswith("not judged: one series")
    # the command line prints the held terms, their reason and the design that would fit them
    code, out, err = cli("calibrate", "friction", "--store", store.root, "--material", PAIR[0],
                         "--fluid", PAIR[1])
    assert code == 0, err
    assert ("held, not fitted: temperature terms (a4, a5, a6, a8) held: one temperature level, "
            "40 degC (") in out
    assert "measure at 4 or more temperatures to identify all of Eq. 7.1" in out
    assert "load exponent (n) held: one pressure, 4 MPa" in out


def test_the_single_temperature_report_section_renders(single, tmp_path, capsys):
    """The friction, parameter and load sections on the isothermal fit, without a kernel (the
    cheap path; the whole report is rendered below)."""
    from wetclutch.workflows.report import _registry as registry

    store, _ = single
    ctx = registry.Context(str(store.root), *PAIR, str(tmp_path))
    for name in ("friction", "parameters", "load", "shudder"):
        registry.show(ctx, name)
    text = capsys.readouterr().out
    assert "**Held, not fitted**" in text
    assert "temperature terms (a4, a5, a6, a8) held: one temperature level, 40 degC" in text
    assert "Repeatability not judged: one series" in text
    # the parameter table (parameter, unit, value, standard error, relative error)
    assert re.search(r"\| a4 \| [^|]+ \| 0 \| held \| - \|", text), text
    assert "Fewer than two pressures were measured" in text
    assert ctx.numbers["friction_surface"]["held"] == ["a4", "a5", "a6", "a8", "n"]
    assert ctx.numbers["marks"] == {"load_exponent": "held: one pressure, 4 MPa"}


def test_the_single_temperature_report_renders(single, tmp_path):
    from wetclutch.workflows.report._render import render

    store, _ = single
    done = render(store.root, *PAIR, tmp_path / "out")
    page = Path(done["html"]).read_text()
    assert "Friction surface (Eq. 7.1)" in page
    assert "temperature terms (a4, a5, a6, a8) held: one temperature level, 40 degC" in page
    assert done["sidecar"]["friction_surface"]["held"] == ["a4", "a5", "a6", "a8", "n"]
    # the comparison page marks what the design left out: the load exponent held, and the
    # reference numbers at 80 degC, outside the one temperature measured
    marks = done["sidecar"]["marks"]
    assert marks["load_exponent"] == "held: one pressure, 4 MPa"
    assert "outside the fitted 40..43 degC" in marks["fade"]


def test_repeats_at_one_temperature_are_compared_like_with_like(tmp_path):
    """Two files at each of 40 and 70 degC: each pair is compared at its own temperature, never
    a 40 degC file with a 70 degC one; the spread is the fits' noise (the generator has no
    run-to-run offset), well inside paper B's 0.004."""
    store = design_store(tmp_path, (40.0, 70.0), repeats=2)
    ds = calibrate_friction(store, *PAIR).dataset
    note = ds.attrs["series_spread_note"]
    assert note.count("2 series at") == 2, note
    assert "compared at 42 degC" in note and "compared at 72 degC" in note
    assert 0.0 < ds.attrs["series_spread_max"] < 0.002
    assert set(held_of(ds)) == {"a5", "a6", "n"}


def shipped(manifest, material, fluid):
    return [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
            if e["kind"] == "pin_on_disc" and e["material"] == material and e["fluid"] == fluid]


def test_the_full_shipped_design_holds_nothing(manifest):
    """Paper B's design (16 start temperatures, three loads) identifies all nine terms: the
    design holds none and the fit is the full one, to the last bit."""
    s = flooded_samples(shipped(manifest, "bronze_normal", "lsc_fluid"))
    design = design_of(s)
    assert design.held == [] and design.temperature_levels >= 4
    full, by_design = fit_surface(s), fit_surface(s, design=design)
    np.testing.assert_array_equal(full.a, by_design.a)
    np.testing.assert_array_equal(full.covariance, by_design.covariance)
    assert load_held(s, [4e6, 6e6, 8e6]) is None


def synthetic(v, T, p=4e6, seed=5) -> Samples:
    rng = np.random.default_rng(seed)
    v, T = np.broadcast_arrays(np.asarray(v, float), np.asarray(T, float))
    mu = partial_designs.truth(v, T) + rng.normal(0, 5e-4, v.size)
    return Samples(v.ravel(), T.ravel(), np.broadcast_to(p, v.size).astype(float), mu.ravel(),
                   np.zeros(v.size, int))


def test_levels_count_setpoints_and_ramps():
    drift = np.r_[np.linspace(40, 43.8, 300), np.linspace(70, 73.5, 300)]
    assert count_levels(drift, TEMPERATURE_LEVEL_WIDTH)[0] == 2
    assert count_levels(np.linspace(22, 101, 1000), TEMPERATURE_LEVEL_WIDTH)[0] == 16
    stray = np.r_[np.full(300, 40.0), [80.0, 81.0]]   # two stray readings are no level
    assert count_levels(stray, TEMPERATURE_LEVEL_WIDTH) == (1, [(40.0, 40.0)])


def test_two_temperatures_hold_the_square_and_cube():
    rng = np.random.default_rng(1)
    s = synthetic(rng.uniform(0, 0.5, 2000), np.repeat([40.0, 80.0], 1000))
    fit = fit_surface(s, design=design_of(s))
    assert [h.terms for h in fit.held] == [("a5", "a6")]
    assert "2 temperature levels (40, 80 degC) identify a straight line in T" in \
        fit.held[0].reason
    assert fit.dof == s.v.size - 7


def test_a_narrow_speed_range_holds_the_knee():
    rng = np.random.default_rng(2)
    s = synthetic(rng.uniform(0.0, 0.05, 3000), rng.uniform(22, 100, 3000))
    with pytest.raises(CalibrationError, match="sliding speed spans only"):
        fit_surface(s)            # the full Eq. 7.1 is refused, as before
    fit = fit_surface(s, design=design_of(s))
    (held,) = fit.held
    assert held.terms == ("a2", "a3", "a9")
    assert held.reason.startswith("speeds span only 0-0.05 m/s")
    assert "sweep the speed over 0.1 m/s or more" in held.hint
    assert fit.a[1] == 0.0 and fit.a[2] == A3_HELD and fit.a[8] == 0.0
    assert fit.jointly_identifiable() == []   # the held knee is not reported as unknown
    v, T = s.v[:, None], np.array([30.0, 60.0, 90.0])[None, :]
    assert np.abs(friction_surface(v, T, fit.a) - partial_designs.truth(v, T)).max() < 0.005


def test_one_speed_holds_every_speed_term_and_points_count_fitted_terms():
    s = synthetic(np.full(30, 0.2), np.linspace(30, 90, 30))
    design = design_of(s)
    assert {t for h in design.held for t in h.terms} == {"a2", "a3", "a7", "a8", "a9"}
    assert "one speed level, 0.2-0.2 m/s" in design.held[0].reason
    fit = fit_surface(s, design=design)   # 30 points: enough for the 4 terms fitted
    assert fit.free.sum() == 4
    with pytest.raises(CalibrationError, match="too few for the 9 parameters"):
        fit_surface(s)
    few = synthetic(np.full(15, 0.2), np.linspace(30, 90, 15))
    with pytest.raises(CalibrationError, match="15 points are too few for the 4 parameters of "
                                               "Eq. 7.1 this design identifies"):
        fit_surface(few, design=design_of(few))


def test_pressures_at_different_temperatures_hold_the_load_exponent():
    rng = np.random.default_rng(3)
    a = synthetic(rng.uniform(0, 0.5, 500), np.full(500, 40.0), p=4e6)
    b = synthetic(rng.uniform(0, 0.5, 500), np.full(500, 70.0), p=8e6)
    s = Samples(*(np.r_[getattr(a, k), getattr(b, k)] for k in ("v", "T", "p", "mu", "series")))
    held = load_held(s, [4e6, 8e6])
    assert held.terms == ("n",) and "measured at different temperatures" in held.reason
    both = Samples(*(np.r_[getattr(s, k), getattr(a, k)] for k in ("v", "T", "p", "mu",
                                                                    "series")))
    both.p[-500:] = 8e6                                   # 8 MPa at 40 degC too
    assert load_held(both, [4e6, 8e6]) is None


def test_a_one_pressure_one_temperature_matrix_says_what_it_holds(single):
    store, _ = single
    done = calibrate_matrix(store, *PAIR)
    ds = done.dataset
    held = held_of(ds)
    assert set(held) == {"pressure", "C4_slope_high", "C4_slope_low"}
    assert held["pressure"]["reason"].startswith("one pressure, 4 MPa")
    assert "one temperature cell" in held["C4_slope_high"]["reason"]
    assert ds.attrs["C4_slope_source"] == "held at 0: one temperature cell"
    assert ds.attrs["label"].startswith("one pressure 4 MPa x isothermal")
    assert "held, not fitted: load dependence (pressure) held: one pressure" in done.summary
    given = calibrate_matrix(store, *PAIR, c4_slope_high=-2.1e-4, c4_slope_low=0.0).dataset
    assert set(held_of(given)) == {"pressure"}


def test_a_matrix_of_narrow_sweeps_is_refused_naming_the_design(single):
    store, _ = single
    s = flooded_samples(store.open_all(kind="pin_on_disc"))
    keep = s.v < 0.2
    narrow = Samples(s.v[keep], s.T[keep], s.p[keep], s.mu[keep], s.series[keep])
    with pytest.raises(CalibrationError, match="sweep each pressure and temperature from rest "
                                               "to above 0.4 m/s"):
        fit_matrix(narrow, material="m", fluid="f", parents=[])


def test_one_pressure_step_assumes_darcy_and_no_pair_leaves_k2_unidentified(tmp_path):
    path = DATASETS / "raw" / "perm_bronze_normal_sealed_plain.tsv"
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("time\t")) + 2
    pressure = [float(line.split("\t")[3]) for line in lines[head:]]
    first = head + int(np.flatnonzero(np.abs(np.diff(pressure)) > 0.3)[0]) + 1
    one = tmp_path / "one_step.tsv"
    one.write_text("\n".join(lines[:first]) + "\n")
    ds = permeability_dataset([wcdata.read("permeability", one)], material="bronze_normal")
    held = json.loads(ds.attrs["held_terms"])
    assert [h["verb"] for h in held] == ["assumed", "not identified"]
    assert held[0]["reason"].startswith("one pressure step (100 kPa)")
    assert "no ungrooved specimen against steel" in held[1]["reason"]
    assert "no layer thickness" in held[1]["reason"]
    assert ds.attrs["method"] == "single step, Eq. C.3"


def test_fits_are_labelled_in_the_catalog(single):
    store, done = single
    calibrate_friction(store, *PAIR, pressure=4e6)
    table = _catalog.catalog_table(store.records())
    assert "(pooled, isothermal 40 degC)" in table
    assert "(per pressure 4 MPa, isothermal 40 degC)" in table
    assert "(derived)" not in table
    assert _catalog.ISOTHERMAL_SPAN == TEMPERATURE_LEVEL_WIDTH
    assert _catalog.CONSTANT_SPEED_SPAN == SPEED_LEVEL_WIDTH
    record = store.record(done.record.id)
    # the label the calibration gives is the one the catalog reads off the conditions
    assert _catalog.fit_label(record) == done.dataset.attrs["label"]
    record.conditions["label"] = "high-speed, pooled"     # a label the store kept wins
    assert _catalog.fit_label(record) == "high-speed, pooled"


def test_the_shipped_fits_keep_their_labels(manifest, tmp_path):
    store = Store(tmp_path / "store")
    for e in manifest:
        if e["kind"] == "pin_on_disc" and e["material"] == "bronze_low" and e["fluid"] == "atf":
            store.ingest(e["kind"], DATASETS / e["path"], material=e["material"],
                         fluid=e["fluid"], attrs=e.get("attrs"))
    calibrate_friction(store, "bronze_low", "atf", sweep="high_speed")
    (record,) = store.records(kind="friction_surface")
    assert _catalog.fit_label(record) == "high-speed, pooled"


def test_the_generator_is_seeded_and_its_truth_documented(tmp_path):
    a = partial_designs.write_design(tmp_path / "a", (40.0,))
    b = partial_designs.write_design(tmp_path / "b", (40.0,))
    assert open(a[0]["path"]).read() == open(b[0]["path"]).read()
    assert partial_designs.TRUTH["a6"] == 0.0
    assert {k: v for k, v in partial_designs.TRUTH.items() if k != "a6"} == \
        {k: v for k, v in generate.FRICTION["lsc_fluid"].items() if k != "a6"}
    doc = partial_designs.__doc__
    for fact in ("a6 = 0", "0.002", "0.004", str(partial_designs.SEED)):
        assert fact in doc, fact
