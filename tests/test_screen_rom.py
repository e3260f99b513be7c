"""Screening through the reduced model: the friction as a run-time input (Python, C, FMU), the
screen's cached builds, its sampled error against the full model, and what it refuses."""

import json

import numpy as np
import pytest
import xarray as xr

from wetclutch.simulate._clutch import preset
from wetclutch.simulate._duty import RPM, case2
from wetclutch.simulate._friction import Friction
from wetclutch.simulate.rom._compiled import CModel
from wetclutch.simulate.rom._reduction import Envelope, build
from wetclutch.simulate.rom._step import run as run_python
from wetclutch.simulate.thermal._axisym import simulate_axisym
from wetclutch.simulate.thermal._core import time_grid
from wetclutch.wcdata import InputError
from wetclutch.workflows._screen_config import load_screen
from wetclutch.workflows._screen_rom import LIMITS
from wetclutch.workflows._screen_run import run_screen

ENVELOPE = Envelope((5e3, 26e3), (1 * RPM, 100 * RPM), (70.0, 90.0))
MATRICES = ("A", "B", "N", "N_u", "C_y", "D_y", "D_oil", "input_projection")
TORQUE_LIMIT, TEMPERATURE_LIMIT = LIMITS["torque_rms_rel"], LIMITS["peak_temperature_abs"]
pytestmark = pytest.mark.filterwarnings("ignore::wetclutch.simulate.FrictionRangeWarning")


def _scaled(fit: xr.Dataset, factor: float) -> xr.Dataset:
    """Another material on the same fluid: Eq. 7.1 times ``factor`` (every coefficient but
    a3, the one inside tanh)."""
    out = fit.copy(deep=True)
    out["value"].values[:] = [v * (1.0 if p == "a3" else factor)
                              for p, v in zip(out["param"].values, fit["value"].values,
                                              strict=True)]
    return out


@pytest.fixture(scope="module")
def fit(pooled_fit_file):
    return xr.load_dataset(pooled_fit_file)


@pytest.fixture(scope="module")
def baked(fit):
    """The rig's reduced model with the friction it is built on."""
    return build(preset("rig"), fit, ENVELOPE)


@pytest.fixture(scope="module")
def free(baked):
    """The same reduced model built without a friction, its truncation weighted as the baked
    one's (the same friction scale)."""
    return build(preset("rig"), None, ENVELOPE, friction_scale=baked.attrs["friction_scale"])


def _inputs(duty, dt=0.1):
    t, _ = time_grid(duty, dt)
    slip, force = duty.at(t)
    return t, force, slip, np.full(t.size, duty.start_temperature)


def test_a_model_without_friction_runs_any_friction_as_the_baked_one(fit, baked, free):
    """Built without a friction, the reduced model is the baked one's matrices, and given the
    same coefficients at run time its runs are the baked model's exactly, in Python and C."""
    for name in MATRICES:
        assert np.array_equal(free[name].values, baked[name].values), name
    args = _inputs(case2(20000, 80))
    py_free, py_baked = run_python(free, *args, Friction(fit)), run_python(baked, *args)
    c_free = CModel(free).run(*args, friction=Friction(fit))
    c_baked = CModel(baked).run(*args)
    for name in ("torque", "temperature", "interface_temperature_max"):
        assert np.array_equal(py_free[name], py_baked[name]), name
        assert np.array_equal(c_free[name], c_baked[name]), name
    with pytest.raises(InputError, match="built without a friction"):
        run_python(free, *args)
    with pytest.raises(InputError, match="built without a friction"):
        CModel(free).run(*args)


def test_another_friction_moves_the_reduced_model_as_the_full_model(fit, free):
    """One reduced model, two materials: each within the reduced model's acceptance limits of
    the full model on that material, and the two apart by more than those limits."""
    duty = case2(20000, 80)
    args = _inputs(duty)
    model = CModel(free)
    torques = []
    for friction in (fit, _scaled(fit, 1.15)):
        full = simulate_axisym(preset("rig"), duty, Friction(friction)).series
        red = model.run(*args, friction=Friction(friction))
        rel = np.sqrt(np.mean((red["torque"] - full["torque"]) ** 2)) \
            / np.mean(np.abs(full["torque"]))
        peak = abs(red["interface_temperature_max"].max()
                   - full["interface_temperature_max"].max())
        assert rel < TORQUE_LIMIT and peak < TEMPERATURE_LIMIT
        torques.append(red["torque"])
    assert np.mean(torques[1]) / np.mean(torques[0]) - 1 > TORQUE_LIMIT


def test_the_fmu_takes_the_friction_as_parameters(fit, free, tmp_path):
    """The FMU of a model built without a friction: refused without one, its mu_a1..mu_a9
    parameters started at the given friction's coefficients, and set to another material's
    it runs as the C model on that material (to the FMU's 1e-6)."""
    from fmpy import read_model_description, simulate_fmu

    from wetclutch.simulate.rom._fmu import export

    with pytest.raises(InputError, match="built without a friction"):
        export(free, tmp_path / "none.fmu")
    path = export(free, tmp_path / "rom.fmu", Friction(fit))
    starts = {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables
              if v.name.startswith("mu_a")}
    assert [starts[f"mu_a{i}"] for i in range(1, 10)] == Friction(fit)._a
    other = Friction(_scaled(fit, 1.15))
    t, force, slip, oil = _inputs(case2(20000, 80))
    table = np.zeros(t.size - 1, dtype=[("time", float), ("axial_force", float),
                                        ("slip_speed", float), ("oil_temperature", float)])
    table["time"], table["axial_force"] = t[:-1], force[1:]
    table["slip_speed"], table["oil_temperature"] = slip[1:], oil[1:]
    res = simulate_fmu(str(path), stop_time=float(t[-1]), step_size=0.1, output_interval=0.1,
                       input=table, output=["torque"],
                       start_values={f"mu_a{i}": a for i, a in enumerate(other._a, 1)})
    ref = CModel(free).run(t, force, slip, oil, friction=other)
    assert np.max(np.abs(res["torque"][1:] / ref["torque"][1:] - 1)) < 1e-6


def _screen(root, fit, extra: str = "", r_out: str = "[0.0564, 0.062]") -> str:
    for name, factor in (("normal", 1.0), ("rough", 1.15)):
        _scaled(fit, factor).to_netcdf(root / f"{name}.nc")
    path = root / "screen.toml"
    path.write_text(
        'preset = "rig"\nmodel = "rom"\n[[pairs]]\nname = "normal"\nfriction = "normal.nc"\n'
        '[[pairs]]\nname = "rough"\nfriction = "rough.nc"\n'
        f'[geometry]\nr_out = {r_out}\n[duty]\ncases = ["case1", "case2"]\n'
        "forces = [10300, 20000]\nstart_temperature = 80\n"
        '[rom]\nsample = 3\nseed = 7\ncache = "cache"\n' + extra)
    return path


def test_a_rom_screen_caches_its_builds_and_states_its_error(fit, tmp_path, cli):
    """The first screen builds one reduced model per geometry into the cache, the second
    (the same inputs) reads them, and one with a changed geometry builds only the new one; the
    sampled combinations' errors are within the reduced model's limits and the CLI says so."""
    path = _screen(tmp_path, fit)
    first = run_screen(load_screen(path), tmp_path / "a.nc", workers=2)
    builds = json.loads(first.attrs["rom"])["builds"]
    assert [b["cached"] for b in builds] == [False, False]
    assert len(list((tmp_path / "cache").glob("rom-*.nc"))) == 2
    assert np.all(first["error"].values == "")
    measured = json.loads(first.attrs["rom_error"])
    assert measured["sampled"] == 6 and measured["failed"] == 0 and measured["within_limits"]
    assert measured["torque_rms_rel"]["largest"] < TORQUE_LIMIT
    assert measured["peak_temperature_abs"]["largest"] < TEMPERATURE_LIMIT
    assert int(np.isfinite(first["rom_torque_error"]).sum()) == 6
    assert first["rom_peak_temperature_error"].attrs["units"] == "K"
    code, out, err = cli("screen", "--config", path, "--out", tmp_path / "b.nc", "--quiet")
    assert code == 0, err
    assert "2 from the cache" in out and "within the reduced model's limits" in out
    second = xr.load_dataset(tmp_path / "b.nc")
    again = json.loads(second.attrs["rom"])["builds"]
    assert [b["cached"] for b in again] == [True, True]
    assert [b["key"] for b in again] == [b["key"] for b in builds]
    np.testing.assert_array_equal(second["final_torque"], first["final_torque"])
    changed = run_screen(load_screen(_screen(tmp_path, fit, r_out="[0.0564, 0.060]")),
                         tmp_path / "c.nc", workers=2)
    third = json.loads(changed.attrs["rom"])["builds"]
    assert [b["cached"] for b in third] == [True, False]
    assert third[1]["key"] not in {b["key"] for b in builds}


@pytest.mark.parametrize(("extra", "toml", "named"), [
    ("[effects]\nhydrodynamic_torque = {}\ntemperature_dependent_friction = {}\n", "",
     "drops the effects hydrodynamic_torque"),
    ("[effects]\nload_dependent_friction = {}\n", "", "drops the effects "
     "load_dependent_friction"),
    ("", "pack = [false]\n", "pack options geometry.pack and [pack]"),
    ("", "", "force 3000..2e+04 N outside the reduced model's envelope"),
])
def test_what_the_reduced_model_drops_is_refused_by_name(fit, tmp_path, cli, extra, toml,
                                                        named):
    """Effects and pack options the reduced model drops, and forces outside its envelope,
    exit 2 naming them before anything runs."""
    path = _screen(tmp_path, fit, extra)
    text = path.read_text()
    if toml:
        text = text.replace("[duty]", toml + "[duty]")
    if "envelope" in named:
        text = text.replace("forces = [10300, 20000]", "forces = [3000, 20000]")
    path.write_text(text)
    code, _, err = cli("screen", "--config", path, "--out", tmp_path / "r.nc", "--quiet")
    assert code == 2 and named in err, err
    assert not (tmp_path / "r.nc").exists() and not (tmp_path / "cache").exists()


def test_a_damaged_cached_model_is_rebuilt(fit, tmp_path):
    """A cache file that is not a whole reduced model is not used: the geometry is rebuilt."""
    path = _screen(tmp_path, fit, r_out="[0.0564]")
    run_screen(load_screen(path), tmp_path / "a.nc", workers=1)
    (cached,) = (tmp_path / "cache").glob("rom-*.nc")
    cached.write_bytes(b"not netCDF")
    ds = run_screen(load_screen(path), tmp_path / "b.nc", workers=1)
    assert [b["cached"] for b in json.loads(ds.attrs["rom"])["builds"]] == [False]
    assert xr.load_dataset(cached).attrs["kind"] == "rom"


def test_a_drag_table_adds_the_open_clutchs_drag_on_the_reduced_model(fit, tmp_path):
    """The open clutch's drag does not depend on the thermal model: a rom screen with a
    ``[drag]`` table carries the drag model's value at each combination, as the full model's
    screen does."""
    from wetclutch.simulate.drag._model import ML_MIN, drag

    path = _screen(tmp_path, fit, "[drag]\nspeed_rpm = 300\nclearance = 0.1e-3\n"
                   "flow_ml_min = 2000\n", r_out="[0.0564]")
    ds = run_screen(load_screen(path), tmp_path / "r.nc", workers=1)
    assert np.all(ds["error"].values == "")
    direct = drag(preset("rig"), [300.0], clearance=0.1e-3, oil_flow=2000 * ML_MIN, gaps=1)
    np.testing.assert_allclose(ds["drag_torque"].values, float(direct["drag_torque"][0]),
                               rtol=1e-9)
