"""Screening: combinations, physics of the ranking, local vs Dask, failures, resume."""

import json

import numpy as np
import pytest
import xarray as xr

from wetclutch.workflows._screen import ranking
from wetclutch.workflows._screen_config import load_screen
from wetclutch.workflows._screen_run import run_screen


@pytest.fixture(scope="module")
def screen_file(tmp_path_factory, pooled_fit_file):
    import shutil

    root = tmp_path_factory.mktemp("screen")
    shutil.copy(pooled_fit_file, root / "fit.nc")
    (root / "screen.toml").write_text(
        'preset = "rig"\n[[pairs]]\nname = "normal_lsc"\nfriction = "fit.nc"\n'
        "[geometry]\nr_out = [0.0564, 0.062]\nnet_fraction = [0.49, 1.5]\ninterfaces = [1, 2]\n"
        '[duty]\ncases = ["case1"]\nforces = [10300, 25300]\nstart_temperature = 77\n'
        "[limits]\nmax_interface_temperature = 110\ntorque_fade = 5\n")
    return root / "screen.toml"


def test_screen_results_and_ranking(screen_file, tmp_path):
    ds = run_screen(load_screen(screen_file), tmp_path / "r.nc", workers=2)
    assert dict(ds.sizes) == {"pair": 1, "r_out": 2, "net_fraction": 2, "interfaces": 2,
                              "duty": 1, "force": 2}
    ok = ds.sel(net_fraction=0.49)
    # a larger disc spreads the same heat over more area; a larger force makes more heat
    peak = ok["peak_interface_temperature"]
    assert np.all(peak.sel(r_out=0.062) < peak.sel(r_out=0.0564))
    assert np.all(peak.sel(force=25300) > peak.sel(force=10300))
    # two interfaces carry the same force each: twice the torque, the same heating
    np.testing.assert_allclose(ok["final_torque"].sel(interfaces=2),
                               2 * ok["final_torque"].sel(interfaces=1), rtol=1e-9)
    assert np.all(ok["torque_fade"] > 0) and np.all(ok["worst_friction_slope"] > 0)
    # the impossible net fraction is recorded as a failure, the rest ran
    bad = ds["error"].sel(net_fraction=1.5).values
    assert all("net_area" in str(e) for e in bad.ravel())
    assert np.all(ds["error"].sel(net_fraction=0.49).values == "")
    rows = ranking(ds)
    assert rows[0]["r_out"] == 0.062 and not rows[0]["failed"]
    assert rows[-1]["failed"]
    back = xr.load_dataset(tmp_path / "r.nc")
    assert back["peak_interface_temperature"].attrs["units"] == "degC"


def test_local_processes_and_a_dask_cluster_agree(screen_file, tmp_path):
    screen = load_screen(screen_file)
    local = run_screen(screen, tmp_path / "a.nc", workers=1)
    dask = run_screen(screen, tmp_path / "b.nc", scheduler="local")
    for name in local.data_vars:
        same_nan = name not in ("error", "extrapolation")  # strings compare as they are
        assert np.array_equal(local[name].values, dask[name].values, equal_nan=same_nan), name


def test_an_interrupted_screen_resumes(screen_file, tmp_path):
    screen = load_screen(screen_file)
    out = tmp_path / "r.nc"
    run_screen(screen, out, workers=2)
    journal = out.with_suffix(".journal.jsonl")
    lines = journal.read_text().splitlines()
    assert len(lines) == 16
    journal.write_text("\n".join(lines[:5]) + "\n")  # as if stopped after five
    calls = []
    ds = run_screen(screen, out, workers=2, progress=lambda done, total: calls.append(done))
    after = journal.read_text().splitlines()
    assert len(after) == 16 and after[:5] == lines[:5]
    assert calls == list(range(6, 17))  # only the eleven missing ones ran
    assert int((ds["error"] == "").sum()) == 8


def test_bad_screens_exit_2(tmp_path, cli, screen_file):
    bad = tmp_path / "bad.toml"
    bad.write_text('preset = "rig"\n[[pairs]]\nname = "x"\nfriction = "missing.nc"\n')
    code, _, err = cli("screen", "--config", bad, "--out", tmp_path / "r.nc")
    assert code == 2 and "pairs[0].friction': no file" in err
    assert not (tmp_path / "r.nc").exists() and not (tmp_path / "r.journal.jsonl").exists()
    bad.write_text(screen_file.read_text().replace('"case1"', '"case9"').replace(
        'friction = "fit.nc"', f'friction = "{screen_file.parent / "fit.nc"}"'))
    code, _, err = cli("screen", "--config", bad, "--out", tmp_path / "r.nc")
    assert code == 2 and "unknown duty 'case9'" in err
    # refused before anything ran: neither the results nor their journal was written
    assert not (tmp_path / "r.nc").exists() and not (tmp_path / "r.journal.jsonl").exists()


def test_screen_cli_prints_the_ranking(screen_file, tmp_path, cli):
    code, out, err = cli("screen", "--config", screen_file, "--out", tmp_path / "r.nc",
                         "--quiet", "--workers", "2")
    assert code == 0, err
    assert "16 combinations (8 failed)" in out
    assert out.splitlines()[2].split()[0] == "1"
    json.loads((tmp_path / "r.journal.jsonl").read_text().splitlines()[0])


def test_the_sector_model_resolves_the_pads_the_axisymmetric_one_smears(tmp_path,
                                                                         pooled_fit_file):
    """Net contact fraction at a given force: the axisymmetric model spreads the same heat per
    annulus whatever the fraction (issue 10's note); on the sector model smaller pads run
    hotter."""
    import shutil

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    text = ('preset = "paper_e"\n[[pairs]]\nname = "p"\nfriction = "fit.nc"\n'
            "[geometry]\nnet_fraction = [0.4, 0.55]\n"
            '[duty]\ncases = ["case1"]\nforces = [20000]\nstart_temperature = 40\n')
    peaks = {}
    for model in ("axisym", "sector3d"):
        (tmp_path / f"{model}.toml").write_text(f'model = "{model}"\n' + text)
        ds = run_screen(load_screen(tmp_path / f"{model}.toml"), tmp_path / f"{model}.nc")
        assert ds.attrs["model"] == model and np.all(ds["error"].values == "")
        peaks[model] = ds["peak_interface_temperature"].squeeze().values
    axi, sec = peaks["axisym"], peaks["sector3d"]
    # the axisymmetric model puts the same heat on each annulus whatever the fraction (the
    # fraction scales the pressure and the area it acts on inversely): the same peak, to
    # round-off
    np.testing.assert_allclose(axi[0], axi[1], rtol=1e-12)
    assert sec[0] - sec[1] > 1.0
    (tmp_path / "bad.toml").write_text('model = "sector2d"\n' + text)
    with pytest.raises(Exception, match="unknown model 'sector2d'"):
        load_screen(tmp_path / "bad.toml")


def test_a_drag_table_adds_the_open_clutchs_drag(tmp_path, pooled_fit_file):
    """The drag at the stated open speed (full film there): twice the interfaces, twice the
    drag; a larger disc drags more; the value is the drag model's at that combination."""
    import shutil

    from wetclutch.simulate._clutch import preset
    from wetclutch.simulate.drag._model import ML_MIN, drag

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    (tmp_path / "s.toml").write_text(
        'preset = "rig"\n[[pairs]]\nname = "normal_lsc"\nfriction = "fit.nc"\n'
        "[geometry]\nr_out = [0.0564, 0.062]\ninterfaces = [1, 2]\n"
        '[duty]\ncases = ["case1"]\nforces = [10300]\nstart_temperature = 77\n'
        "[drag]\nspeed_rpm = 300\nclearance = 0.1e-3\nflow_ml_min = 2000\n")
    ds = run_screen(load_screen(tmp_path / "s.toml"), tmp_path / "r.nc", workers=1)
    assert np.all(ds["error"].values == "")
    torque = ds["drag_torque"].squeeze()
    np.testing.assert_allclose(torque.sel(interfaces=2), 2 * torque.sel(interfaces=1),
                               rtol=1e-12)
    assert np.all(torque.sel(r_out=0.062) > torque.sel(r_out=0.0564))
    direct = drag(preset("rig"), [300.0], clearance=0.1e-3, oil_flow=2000 * ML_MIN, gaps=1)
    assert float(torque.sel(r_out=0.0564, interfaces=1)) == pytest.approx(
        float(direct["drag_torque"][0]), rel=1e-9)
    assert ds["drag_power"].attrs["units"] == "W"


@pytest.mark.parametrize("table, message", [
    ("speed_rpm = 300\nclearance = 0.1e-3\n", "field 'drag.flow_ml_min' is missing"),
    ('speed_rpm = 300\nclearance = 0.1e-3\nflow_ml_min = 600\ntemperature = "hot"\n',
     "field 'drag.temperature' must be a number in degC or a quantity with its unit"),
    ("speed_rpm = 300\nclearance = true\nflow_ml_min = 600\n",
     "field 'drag.clearance' must be a number in m, found True"),
    ("speed_rpm = 300\nclearance = -0.1e-3\nflow_ml_min = 600\n",
     "field 'drag.clearance' = -0.0001 is outside the plausible 1e-08..0.01 m"),
    ("speed_rpm = 300\nclearance = 0.1e-3\nflow_ml_min = 600\nspeed = 3\n",
     "unknown field 'drag.speed'"),
])
def test_bad_drag_tables_exit_2(tmp_path, cli, pooled_fit_file, table, message):
    import shutil

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    (tmp_path / "s.toml").write_text('[[pairs]]\nname = "p"\nfriction = "fit.nc"\n[drag]\n'
                                     + table)
    code, _, err = cli("screen", "--config", tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert code == 2 and message in err
    assert not (tmp_path / "r.nc").exists()


def test_a_drag_fit_of_the_wrong_kind_is_refused_before_the_screen_runs(tmp_path, cli,
                                                                       pooled_fit_file):
    import shutil

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    (tmp_path / "s.toml").write_text(
        '[[pairs]]\nname = "p"\nfriction = "fit.nc"\ndrag_fit = "fit.nc"\n'
        "[drag]\nspeed_rpm = 300\nclearance = 0.1e-3\nflow_ml_min = 600\n")
    code, _, err = cli("screen", "--config", tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert code == 2 and "not a drag_fit dataset" in err
    assert not (tmp_path / "r.journal.jsonl").exists()


def test_a_pairs_drag_fit_gives_its_factors(tmp_path, pooled_fit_file, manifest):
    import shutil

    from wetclutch import wcdata
    from wetclutch.calibration._drag import drag_fit_dataset, fit_drag
    from wetclutch.simulate._clutch import preset
    from wetclutch.simulate.drag._model import ML_MIN, DragFactors, drag

    from .conftest import DATASETS

    curves = [wcdata.read("drag_curve", DATASETS / e["path"]) for e in manifest
              if e["kind"] == "drag_curve" and e["material"] == "bronze_normal"]
    fit = drag_fit_dataset(fit_drag(preset("rig"), curves), curves, material="bronze_normal",
                           fluid="atf", preset="rig")
    fit.to_netcdf(tmp_path / "drag_fit.nc")
    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    (tmp_path / "s.toml").write_text(
        '[[pairs]]\nname = "p"\nfriction = "fit.nc"\ndrag_fit = "drag_fit.nc"\n'
        '[duty]\ncases = ["case1"]\nforces = [10300]\n'
        "[drag]\nspeed_rpm = 3000\nclearance = 0.1e-3\nflow_ml_min = 600\n")
    ds = run_screen(load_screen(tmp_path / "s.toml"), tmp_path / "r.nc", workers=1)
    direct = drag(preset("rig"), [3000.0], clearance=0.1e-3, oil_flow=600 * ML_MIN, gaps=1,
                  factors=DragFactors.from_fit(fit))
    assert float(ds["drag_torque"].squeeze()) == pytest.approx(
        float(direct["drag_torque"][0]), rel=1e-9)
    # past the breakup the fitted aerated shear keeps a drag the plain model has not
    plain = drag(preset("rig"), [3000.0], clearance=0.1e-3, oil_flow=600 * ML_MIN, gaps=1)
    assert float(plain["drag_torque"][0]) == 0 < float(ds["drag_torque"].squeeze())


def test_the_pack_as_a_factor_finds_the_hottest_interface(tmp_path, pooled_fit_file):
    """A 4-interface pack runs its middle interfaces hotter than the smeared model's interface
    (in the pack, heat leaves the axial faces only at the pressure and end plates); the pack's
    combination is the pack model's own result."""
    import shutil

    from wetclutch.simulate._clutch import preset
    from wetclutch.simulate._duty import case1
    from wetclutch.simulate._friction import Friction
    from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate
    from wetclutch.wcdata._store import open_dataset

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    (tmp_path / "s.toml").write_text(
        'preset = "rig"\n[[pairs]]\nname = "normal_lsc"\nfriction = "fit.nc"\n'
        "[geometry]\ninterfaces = [4]\npack = [false, true]\n"
        '[duty]\ncases = ["case1"]\nforces = [10300]\nstart_temperature = 80\n'
        "[pack]\nspline_friction = 0.1\n")
    screen = load_screen(tmp_path / "s.toml")
    ds = run_screen(screen, tmp_path / "r.nc", workers=2)
    assert ds["peak_interface_temperature"].dims[4] == "pack"
    assert np.all(ds["error"].values == "")
    smeared, pack = (ds.sel(pack=k).squeeze() for k in (False, True))
    assert np.isnan(float(smeared["hottest_interface"]))
    assert float(smeared["interface_peak_spread"]) == 0.0
    assert float(pack["hottest_interface"]) in (1.0, 2.0)
    assert float(pack["interface_peak_spread"]) > 0
    assert float(pack["peak_interface_temperature"]) > float(
        smeared["peak_interface_temperature"])
    mu = Friction(open_dataset(tmp_path / "fit.nc", "friction_surface"))
    direct = simulate(preset("rig").with_interfaces(4).with_pack({"spline_friction": 0.1}),
                      case1(10300, 80), mu)
    assert float(pack["peak_interface_temperature"]) == pytest.approx(
        direct.series["interface_temperature_max"].max(), rel=1e-12)
    assert float(pack["final_torque"]) < float(smeared["final_torque"])  # spline friction
    back = xr.load_dataset(tmp_path / "r.nc")
    assert back["pack"].values.tolist() == [False, True]
    assert json.loads(back.attrs["pack"]) == {"spline_friction": 0.1}
    rows = ranking(back)
    assert {r["pack"] for r in rows} == {False, True}


@pytest.mark.parametrize("geometry, extra, message", [
    ("pack = [true, true]", "", "lists a level twice"),
    ("pack = ['yes']", "", "must be a list of true/false"),
    ("", "[pack]\nspline_friction = 0.1\n", "needs geometry.pack"),
    ("pack = [true]", "[pack]\nspline_friction = 0.7\n", "pack.spline_friction"),
    ("pack = [true]\ninterfaces = [2]", 'model = "sector3d"\n', "the pack model is axisymmetric"),
    ("pack = [true]\nr_out = [0.0564, 0.07]", "[pack]\nseparator_pitch_radius = 0.06\n",
     "pack.separator_pitch_radius"),
    ("pack = [true]\ninterfaces = [2, 6]", "[pack]\nthermocouple_interface = 4\n",
     "with interfaces = 2"),
])
def test_bad_pack_factors_exit_2(tmp_path, cli, pooled_fit_file, geometry, extra, message):
    import shutil

    shutil.copy(pooled_fit_file, tmp_path / "fit.nc")
    head, table = (extra, "") if extra.startswith("model") else ("", extra)
    (tmp_path / "s.toml").write_text(head + '[[pairs]]\nname = "p"\nfriction = "fit.nc"\n'
                                     f"[geometry]\n{geometry}\n{table}")
    code, _, err = cli("screen", "--config", tmp_path / "s.toml", "--out", tmp_path / "r.nc")
    assert code == 2 and message in err, err
    assert not (tmp_path / "r.nc").exists()
