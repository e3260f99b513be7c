"""The gap workflow on traces in which an effect is hidden.

Traces come from the model (rig preset, the shipped friction truth) with the generator's sensor
noise and thermocouple lag (datasets/generate.py ``rig_readings``); the set has Case 1 and
Case 2 at several forces and start temperatures. The baseline is the truth minus what is hidden,
and carries the generator's lag unless the lag is what is hidden.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import generate
from wetclutch.simulate._clutch import preset
from wetclutch.simulate._duty import case1, case2
from wetclutch.workflows.gap._close import Model, close, friction_gap, prepare
from wetclutch.workflows.gap._model import trace_gap

DUTIES = (case1(10300, 77), case2(15000, 85), case1(25300, 77), case2(25300, 75))
LAG = generate.RIG["thermocouple_lag"]


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def traces_with(truth_effects, lag=LAG, friction=mu, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for duty in DUTIES:
        if friction is mu:
            r = generate.rig_readings(rng, duty, "bronze_normal", "lsc_fluid",
                                      effects=truth_effects, lag=lag)
        else:
            r = _readings_with(rng, duty, truth_effects, lag, friction)
        out.append(generate.rig_dataset(r))
    return out


def _readings_with(rng, duty, effects, lag, friction):
    """Like generate.rig_readings, with a friction of its own (for an effect outside the
    library)."""
    from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate

    cfg = preset("rig").with_effects({**effects, "thermocouple_lag": {"tau": lag}})
    r = simulate(cfg, duty, friction(), dt=0.1)
    s, n = r.series, r.time.size
    return {"time": r.time, "slip_speed": s["slip_speed"],
            "axial_force": s["axial_force"] + rng.normal(0, 20.0, n),
            "torque": s["torque"] + rng.normal(0, generate.RIG["torque_noise"], n),
            "temperature": np.round((s["temperature"] + rng.normal(
                0, generate.RIG["temperature_noise"], n)) / 0.1) * 0.1,
            "thermocouple_radius": cfg.thermocouple_radius,
            "thermocouple_depth": cfg.thermocouple_depth, "interfaces": cfg.interfaces}


RIG = preset("rig").effects
P_REF = float(np.median([d.axial_force[0] for d in DUTIES])) / preset("rig").net_area
HIDDEN = {
    "axial_heat_loss": RIG["axial_heat_loss"],
    "interface_cooling_flow": {"e": 0.5},
    "sump_heating": {"V_sump": 1e-4},
    "temperature_dependent_friction": {},
    "load_dependent_friction": {"n": 0.15, "p_ref": P_REF},
    "hydrodynamic_torque": {"h_film": 1e-5},
    "thermocouple_lag": {"tau": 1.0},
    # a poor contact (an oil-filled metal contact is 2e4-4e4 W/m2K) sized to about 5x the
    # floor on these traces (3e3 gives 2x: the contribution goes as 1/h_c)
    "interface_contact_conductance": {"h_c": 1.2e3},
}


def true_contribution(truth, baseline, traces):
    """The gap between the truth and the baseline, noise-free, on the measured ranges."""
    prepared = prepare(traces)
    g = []
    for tr in prepared:
        t, M1, T1 = Model(preset("rig"), truth, mu).run(tr)
        _, M0, T0 = Model(preset("rig"), baseline, mu).run(tr)
        g.append(trace_gap(np.interp(tr.time, t, M1 - M0), np.interp(tr.time, t, T1 - T0), tr))
    return float(np.sqrt(np.mean(np.square(g))))


# Fixed before the run, from each effect's size on these traces (docs/gap.md): the first six
# are named first and closed to the noise, the 10 um film and the 0.1 l sump stay undetected.
NAMED = ("axial_heat_loss", "interface_contact_conductance", "interface_cooling_flow",
         "load_dependent_friction", "temperature_dependent_friction", "thermocouple_lag")
NOT_ADDED = ("hydrodynamic_torque", "sump_heating")
# the hidden parameter each named effect must recover (within 3 standard errors)
RECOVERED = {"axial_heat_loss": ("alpha_z", 2500.0), "interface_cooling_flow": ("e", 0.5),
             "interface_contact_conductance": ("h_c", 1.2e3),
             "load_dependent_friction": ("n", 0.15), "thermocouple_lag": ("tau", 1.0)}
TORQUE_NOISE = generate.RIG["torque_noise"]
TEMPERATURE_NOISE = np.hypot(generate.RIG["temperature_noise"],
                             generate.RIG["temperature_resolution"] / np.sqrt(12))
FOUND: dict[str, str] = {}


def generator_floor(traces) -> float:
    """The gap formula applied to the generator's own noise (not the workflow's estimate)."""
    g2 = [((TORQUE_NOISE / tr.ptp_torque) ** 2 + (TEMPERATURE_NOISE / tr.ptp_temperature) ** 2)
          / 2 for tr in prepare(traces)]
    return float(np.sqrt(np.mean(g2)))


def test_every_library_effect_is_in_one_fixed_list():
    """Every built-in effect of the library is hidden once, and fixed as named or not added."""
    from wetclutch.simulate.thermal.effects._registry import BUILTIN

    library = sorted(effect.name for effect in BUILTIN)
    assert sorted(HIDDEN) == library
    assert sorted(NAMED + NOT_ADDED) == library


@pytest.mark.slow   # one gap workflow per library effect: CI's second pass (-m slow)
@pytest.mark.parametrize("hidden", sorted(HIDDEN))
def test_a_hidden_effect_is_named_and_closed_to_the_noise(hidden, ledger):
    base_effects = {k: v for k, v in RIG.items() if k != hidden}
    truth = {**base_effects, hidden: HIDDEN[hidden]}
    lag = 1.0 if hidden == "thermocouple_lag" else LAG
    if hidden != "thermocouple_lag":
        truth = {**truth, "thermocouple_lag": {"tau": LAG}}
        base_effects = {**base_effects, "thermocouple_lag": {"tau": LAG}}
    traces = traces_with({k: v for k, v in truth.items() if k != "thermocouple_lag"}, lag=lag)
    report = close(preset("rig"), traces, mu, baseline=base_effects,
                           progress=lambda _: None)
    floor = generator_floor(traces)
    size = true_contribution(truth, base_effects, traces) / floor
    steps = {st["effect"]: st["parameters"] for st in report["steps"]}
    # the workflow's own estimate (second differences of the residual) must not call noise a
    # gap; it can only be higher (a model-form residual leaks into the differences). Lower
    # only by the scatter of a noise estimate from n white samples: mean((diff2 e)^2) / 6 has
    # a relative variance of 3.89 / n (squares of Gaussians, lag-1 and lag-2 correlations
    # -2/3 and 1/6 of the second differences), so sigma's is 3.89 / (4 n); 3 sigma below.
    n = sum(tr["time"].size for tr in traces)
    assert report["noise_floor"] >= (1 - 3 * np.sqrt(3.89 / 4 / n)) * floor
    if hidden in NAMED:   # the fixed list: each at 3x the floor or more (the contact sized
        # to 5x, the size issue 42 asks it to be found at)
        assert size >= (5 if hidden == "interface_contact_conductance" else 3), size
        assert report["added"][:1] == [hidden], report["added"]
        assert report["gap_final"] <= 2 * floor and not report["unexplained"]
        if hidden in RECOVERED:   # after the joint refit, within 3 of its standard errors
            name, value = RECOVERED[hidden]
            fitted = report["parameters"][f"{hidden}.{name}"]
            assert abs(fitted["value"] - value) <= 3 * fitted["stderr"], fitted
            assert steps[hidden][name] == fitted["value"]
    else:
        assert hidden not in report["added"]
        assert hidden in report["not_identifiable"] + report["rejected"]
    # the report is the gap workflow's JSON contract
    for key in ("metric", "gap_initial", "gap_final", "noise_floor", "added",
                "not_identifiable", "steps", "unexplained"):
        assert key in report
    # the row is recorded by the last case to pass, once every case has: a failed case leaves
    # the claim unmeasured (docs/ledger.py --check names it), not a row that carries its figure
    FOUND[hidden] = f"{hidden} {size:.1f}x the floor: " + (
        f"added first, gap {report['gap_initial']:.3f} -> {report['gap_final']:.4f}"
        if report["added"][:1] == [hidden] else f"added {report['added'] or 'nothing'}")
    if set(FOUND) == set(HIDDEN):
        ledger("gap_hidden", "; ".join(FOUND[k] for k in sorted(FOUND)) +
               f" (floor from the generator's noise {floor:.4f})")


def test_hydrodynamic_torque_of_a_10_um_film_is_below_the_noise():
    base_effects = {**RIG, "thermocouple_lag": {"tau": LAG}}
    truth = {**base_effects, "hydrodynamic_torque": {"h_film": 1e-5}}
    traces = traces_with(truth, lag=LAG)
    assert true_contribution(truth, base_effects, traces) < close(
        preset("rig"), traces, mu, baseline=base_effects, candidates=["hydrodynamic_torque"],
        progress=lambda _: None)["noise_floor"]


@pytest.mark.slow   # about 90 s: CI runs it in its second pass (-m slow)
def test_axial_heat_loss_and_thermocouple_lag_hidden_together_are_both_found():
    truth = dict(RIG)
    baseline = {k: v for k, v in RIG.items() if k != "axial_heat_loss"}
    traces = traces_with(truth, lag=1.0)
    report = close(preset("rig"), traces, mu, baseline=baseline,
                           progress=lambda _: None)
    assert set(report["added"][:2]) == {"axial_heat_loss", "thermocouple_lag"}
    step = {s["effect"]: s["parameters"] for s in report["steps"]}
    assert step["axial_heat_loss"]["alpha_z"] == pytest.approx(2500, rel=0.1)
    assert step["thermocouple_lag"]["tau"] == pytest.approx(1.0, rel=0.2)
    assert not report["unexplained"]


def test_nothing_hidden_nothing_added():
    baseline = {**RIG, "thermocouple_lag": {"tau": LAG}}
    report = close(preset("rig"), traces_with(RIG), mu, baseline=baseline,
                           progress=lambda _: None)
    assert report["added"] == [] and report["unexplained"] is False
    assert report["gap_final"] < 2 * report["noise_floor"]


def test_pin_on_disc_sweeps_reveal_load_dependent_friction(manifest):
    from wetclutch import wcdata

    from .conftest import DATASETS

    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == "lsc_fluid"]
    report = friction_gap(datasets, progress=lambda _: None)
    assert report["added"] == ["load_dependent_friction"]
    n = report["steps"][0]["parameters"]
    assert abs(n["n"] - generate.LOAD_EXPONENT_N) < 3 * n["n_stderr"]
    assert report["gap_final"] == pytest.approx(report["noise_floor"], rel=0.1)


@pytest.fixture(scope="module")
def gap_inputs(tmp_path_factory, manifest, pooled_fit_file):
    import shutil

    from wetclutch import wcdata

    from .conftest import DATASETS

    root = tmp_path_factory.mktemp("gapcli")
    shutil.copy(pooled_fit_file, root / "fit.nc")
    paths = []
    for e in manifest:
        if e["kind"] == "rig_trace" and e["material"] == "bronze_normal" and \
                e["fluid"] == "lsc_fluid" and "case1" in e["path"] and "25.3" not in e["path"]:
            ds = wcdata.read("rig_trace", DATASETS / e["path"])
            paths.append(root / (e["path"].split("/")[-1] + ".nc"))
            ds.to_netcdf(paths[-1])
    return root, paths


@pytest.fixture(scope="module")
def gap_run(gap_inputs):
    """``wetclutch gap`` once on two shipped Case 1 traces, with its plot and --emit-effect."""
    from wetclutch.cli import main

    root, paths = gap_inputs
    code = main([str(a) for a in ("gap", *paths, "--friction", root / "fit.nc", "--preset",
                                  "rig", "--candidates", "hydrodynamic_torque", "--json",
                                  root / "gap.json", "--plot", root / "gap.png",
                                  "--emit-effect", root / "discovered", "--quiet")])
    return code, root


def test_gap_cli_on_netcdf_files(gap_run):
    code, root = gap_run
    assert code == 0
    report = json.loads((root / "gap.json").read_text())
    assert report["metric"].startswith("g_k") and report["preset"] == "rig"
    # the shipped traces' world has the lining's film (datasets/README.md): the candidate is
    # the one physics the two traces' gap names
    assert report["added"] == ["hydrodynamic_torque"]
    assert (root / "gap.png").stat().st_size > 10_000
    import hashlib
    assert report["friction_sha256"] == hashlib.sha256((root / "fit.nc").read_bytes()).hexdigest()
    # the world is richer than paper A's model with the film (the grooves' oil, the rig's
    # sensors): a term is discovered past the film, and left as an installable package (its
    # channel, interface or boundary heat, is a near-tie: not asserted)
    assert report["discovered"]
    assert any((root / "discovered").rglob("pyproject.toml"))


def test_simulate_band_from_a_gap_result(gap_run, cli, tmp_path):
    import xarray as xr

    _, root = gap_run
    out = tmp_path / "r.nc"
    code, stdout, err = cli("simulate", "--preset", "rig", "--friction", root / "fit.nc",
                            "--duty", "case1", "--force", 10300, "--start-temperature", 77,
                            "--band", 6, "--gap", root / "gap.json", "--out", out, "--quiet")
    assert code == 0, err
    ds = xr.load_dataset(out)
    assert "predictive band" in ds["temperature_band_low"].attrs["long_name"]
    for q in ("torque", "temperature"):
        assert np.all(ds[f"{q}_band_low"] <= ds[q]) and np.all(ds[q] <= ds[f"{q}_band_high"])
    # wider than the friction covariance's band alone: the noise and the discrepancy are in it
    only = tmp_path / "friction_only.nc"
    code, _, err = cli("simulate", "--preset", "rig", "--friction", root / "fit.nc",
                       "--duty", "case1", "--force", 10300, "--start-temperature", 77,
                       "--band", 6, "--out", only, "--quiet")
    assert code == 0, err
    friction = xr.load_dataset(only)
    for q in ("torque", "temperature"):
        wide = ds[f"{q}_band_high"] - ds[f"{q}_band_low"]
        narrow = friction[f"{q}_band_high"] - friction[f"{q}_band_low"]
        assert float((wide - narrow).min()) > 0


def test_band_and_emit_bad_input_exit_2_one_line(gap_run, gap_inputs, cli, tmp_path):
    from .conftest import snapshot

    _, root = gap_run
    _, paths = gap_inputs
    out = tmp_path / "r.nc"
    base = ("simulate", "--friction", root / "fit.nc", "--duty", "case1", "--force", 10300,
            "--start-temperature", 77, "--out", out)
    trimmed = tmp_path / "old.json"
    trimmed.write_text(json.dumps({k: v for k, v in json.loads(
        (root / "gap.json").read_text()).items() if k != "band"}))
    golden = Path(__file__).parent / "golden" / "friction.nc"
    cases = [
        (("--band", 4, "--gap", root / "gap.json", "--model", "sector3d"), "another model"),
        (("--band", 4, "--gap", root / "gap.json", "--preset", "paper_a"), "another preset"),
        (("--band", 4, "--gap", root / "gap.json"), None),   # the friction swapped below
        (("--gap", root / "gap.json"), "use it with --band N"),
        (("--band", 1, "--gap", root / "gap.json"), "at least 2"),
        (("--band", 4, "--gap", root / "gap.json", "--effects", "axial_heat_loss"),
         "--effects and --gap"),
        (("--band", 4, "--gap", trimmed), "lacks band"),
    ]
    for extra, words in cases:
        args = list(base) + list(extra)
        if words is None:
            args[2], words = golden, "another friction dataset"
        code, _, err = cli(*args)
        assert code == 2 and words in err, (extra, err)
        assert len(err.strip().splitlines()) == 1, err
        assert not out.exists()
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("mine")
    before = snapshot(full)
    a_file = tmp_path / "a_file"
    a_file.write_text("mine")
    for target, words in ((full, "not empty"), ("/proc/wetclutch-emit", "cannot create"),
                          (a_file, "is a file")):
        code, _, err = cli("gap", *paths, "--friction", root / "fit.nc", "--json",
                           tmp_path / "g.json", "--emit-effect", target)
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err
        assert not (tmp_path / "g.json").exists()
    assert snapshot(full) == before


def test_gap_cli_on_store_traces(gap_inputs, cli, tmp_path):
    root, paths = gap_inputs
    store = tmp_path / "s"
    ids = []
    for p in paths:
        code, out, err = cli("ingest", "rig_trace", p, "--store", store, "--material", "m",
                             "--fluid", "f")
        assert code == 0, err
        ids += ["--trace", out.split(" as ")[-1].strip()]
    code, stdout, err = cli("gap", "--store", store, *ids, "--friction", root / "fit.nc",
                            "--candidates", "hydrodynamic_torque", "--json",
                            tmp_path / "g.json", "--quiet")
    assert code == 0, err
    report = json.loads((tmp_path / "g.json").read_text())
    assert len(report["nuisances"]) == 2 and report["noise_floor"] > 0


def test_gap_cli_bad_input_exits_2(gap_inputs, cli, tmp_path):
    root, paths = gap_inputs
    code, _, err = cli("gap", *paths, "--friction", root / "fit.nc", "--candidates", "magic",
                       "--json", tmp_path / "g.json")
    assert code == 2 and "unknown effect 'magic'" in err
    short = xr.load_dataset(paths[0]).isel(time=slice(0, 5))
    short.to_netcdf(tmp_path / "short.nc")
    code, _, err = cli("gap", tmp_path / "short.nc", paths[1], "--friction", root / "fit.nc",
                       "--json", tmp_path / "g.json")
    assert code == 2 and "no time overlap" in err
    torn = xr.load_dataset(paths[0]).drop_vars("torque")
    torn.to_netcdf(tmp_path / "torn.nc")
    code, _, err = cli("gap", tmp_path / "torn.nc", paths[1], "--friction", root / "fit.nc",
                       "--json", tmp_path / "g.json")
    assert code == 2 and "variable 'torque' is missing" in err
    assert not (tmp_path / "g.json").exists()


def test_traces_simulated_by_the_pool_are_those_of_one_process():
    """The workflow's parallel simulations (``TracePool``) give the serial arrays bit for bit,
    an effect registered after the children started included (they start anew)."""
    import dataclasses
    import uuid

    from wetclutch.simulate.thermal.effects import register
    from wetclutch.simulate.thermal.effects._discrepancy import discrepancy_effect
    from wetclutch.workflows.gap._runs import TracePool

    cfg, traces = preset("rig"), prepare(traces_with({}))[:3]
    with TracePool(cfg, mu, 0.2, "axisym", traces, workers=2) as pool:
        for k in range(2):
            if k == 0:
                fx = {"axial_heat_loss": {"alpha_z": 2000.0}}
            else:   # a term proposed while the workflow runs: unknown to the children
                late = register(dataclasses.replace(discrepancy_effect("boundary_heat"),
                                                    name=f"pool_check_{uuid.uuid4().hex[:8]}"))
                fx = {late.name: {"constant_1": 500.0, "constant_scale": 1.0}}
            pooled = Model(cfg, fx, mu, pool=pool)
            assert pool.serves(cfg, mu, 0.2, "axisym")
            pooled.prefetch(traces)
            assert len(pooled.cache) == len(traces)   # the pool ran them all
            for tr in traces:
                serial = Model(cfg, fx, mu).run(tr)
                for a, b in zip(pooled.run(tr), serial, strict=True):
                    np.testing.assert_array_equal(a, b)
    assert not pool.serves(cfg, mu, 0.2, "axisym")   # closed: the model simulates itself
