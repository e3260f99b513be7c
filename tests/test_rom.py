"""The reduced model: accuracy against the full model, its convergence, the C and FMU forms of
its algorithm, the inverse, and bad input."""

import copy
import json

import numpy as np
import pytest
import xarray as xr

from tests.conftest import roundoff
from wetclutch.simulate._clutch import PRESETS, from_dict, preset
from wetclutch.simulate._duty import RPM, DutyCycle, case2
from wetclutch.simulate._friction import Friction
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.rom._check import check, config_of, held_out, invert
from wetclutch.simulate.rom._check import full_model as full_model_of
from wetclutch.simulate.rom._compiled import CModel
from wetclutch.simulate.rom._reduction import Envelope, build, friction_of
from wetclutch.simulate.rom._step import run as run_python
from wetclutch.simulate.rom._step import simulate as simulate_rom
from wetclutch.simulate.thermal._axisym import simulate_axisym as full_model
from wetclutch.simulate.thermal._core import time_grid
from wetclutch.simulate.thermal._sector import simulate_sector as sector_model

ENVELOPE = Envelope((5e3, 26e3), (1 * RPM, 100 * RPM), (70.0, 90.0))
pytestmark = pytest.mark.filterwarnings("ignore::wetclutch.simulate.FrictionRangeWarning")


@pytest.fixture(scope="module")
def friction(pooled_fit_file):
    return xr.load_dataset(pooled_fit_file)


@pytest.fixture(scope="module")
def roms(friction, tmp_path_factory):
    """The default builds of ``rig`` and ``paper_a``, through a netCDF file and back."""
    out = {}
    for name in ("rig", "paper_a"):
        path = tmp_path_factory.mktemp("rom") / f"{name}.nc"
        build(preset(name), friction, ENVELOPE).to_netcdf(path)
        out[name] = xr.load_dataset(path)
    return out


def _inputs(duty, dt=0.1):
    t, _ = time_grid(duty, dt)
    slip, force = duty.at(t)
    return t, force, slip, np.full(t.size, duty.start_temperature)


def time_step_errors(rom, duty, mu):
    """The full model's own error on a duty: its torque (rms over the mean) and thermocouple
    (largest) at the reduced model's step against half that step (the full model ``check``
    compares with: the axisymmetric or the sector model)."""
    cfg, dt, model = config_of(rom), rom.attrs["time_step"], full_model_of(rom)
    coarse = model(cfg, duty, mu, dt=dt).series
    fine = model(cfg, duty, mu, dt=dt / 2).series
    dM = coarse["torque"] - fine["torque"][::2]
    return (float(np.sqrt(np.mean(dM**2)) / np.mean(np.abs(coarse["torque"]))),
            float(np.max(np.abs(coarse["temperature"] - fine["temperature"][::2]))))


@pytest.fixture(scope="module")
def held_out_checks(roms, friction):
    """Per preset, once: the reduced model's check on its held-out duties and the full
    model's time-step errors on each."""
    done = {}

    def checked(name):
        if name not in done:
            rom = roms[name]
            duties = held_out(rom)
            done[name] = (check(rom, duties),
                          [time_step_errors(rom, d, Friction(friction)) for d in duties])
        return done[name]
    return checked


def _within_the_estimate(rom, report, steps) -> list[bool]:
    """Each duty within the reduction's own estimate: the thermocouple within the
    truncation's a-priori bound (the frozen linear part) plus the full model's time-step error
    (the sump's step differs by order dt), the torque (the bound has no torque output) within
    that time-step error."""
    return [row["torque_rms_rel"] <= torque and row["thermocouple_max_abs"]
            <= rom.attrs["bound"] + thermocouple
            for row, (torque, thermocouple) in zip(report["duties"], steps, strict=True)]


@pytest.mark.parametrize("name", ["rig", "paper_a"])
def test_held_out_duties_within_the_acceptance(roms, held_out_checks, name, ledger):
    """The issue's acceptance: torque rms under 2 % of the mean torque and the thermocouple
    within 1 K of the full model, on Cases 1 and 2 at forces and a temperature the reduction
    did not see (the reduction's own estimate is the next test's)."""
    rom = roms[name]
    report, steps = held_out_checks(name)
    assert report["torque_rms_rel"] < 0.02
    assert report["thermocouple_max_abs"] < 1.0
    assert len(report["duties"]) == 4 and report["states"] == rom.attrs["states"]
    within = all(_within_the_estimate(rom, report, steps))
    ledger(f"rom_{name}", f"{report['states']} states: torque rms "
           f"{100 * report['torque_rms_rel']:.1g} %, thermocouple within "
           f"{report['thermocouple_max_abs']:.1g} K of the full model on 4 held-out duties "
           "(limits 2 %, 1 K; each duty within the truncation's a-priori bound "
           f"{rom.attrs['bound']:.3f} K and the full model's time-step error"
           + ("" if within else ": **misses**, strict xfail") + ")",
           torque=report["torque_rms_rel"], thermocouple=report["thermocouple_max_abs"])


@pytest.mark.parametrize("name", ["rig", pytest.param("paper_a", marks=pytest.mark.xfail(
    strict=True, reason="paper_a's Case 2 at 85 degC: torque rms 3.6e-5 above the full model's "
    "time-step error 2.2e-5, thermocouple 0.094 K above the a-priori bound 0.016 K plus the "
    "time-step error 0.008 K; what the bound leaves out (the bilinear flow term, the friction "
    "feedback, van Leer's corrections) dominates there"))])
def test_held_out_duties_within_the_reductions_own_estimate(roms, held_out_checks, name):
    report, steps = held_out_checks(name)
    assert all(_within_the_estimate(roms[name], report, steps)), report["duties"]


def test_untruncated_system_is_the_full_model_within_its_time_error(friction):
    """Keeping every state that carries input-output behaviour (Hankel singular values above
    1e-14 of the first), the reduced system is the full model's semi-discrete system: on the
    first-order advection (the one the two share exactly) the reduced model and the full model
    differ by less than the full model's own time-step error (dt against dt / 2)."""
    raw = copy.deepcopy(PRESETS["rig"])
    raw["grid"]["advection"] = "upwind"
    cfg = from_dict(raw, name="rig")
    rom = build(cfg, friction, ENVELOPE, states=10_000)
    duty = case2(20000, 80)
    mu = Friction(friction)
    coarse = full_model(cfg, duty, mu).series["temperature"]
    fine = full_model(cfg, duty, mu, dt=0.05).series["temperature"][::2]
    reduced = run_python(rom, *_inputs(duty), mu)["temperature"]
    assert np.max(np.abs(reduced - coarse)) < np.max(np.abs(fine - coarse))


def test_more_states_bring_the_reduced_model_closer(friction):
    """The error against the full model falls as states are added (and the a-priori bound of
    the frozen part with it)."""
    cfg, duty = preset("rig"), case2(20000, 80)
    mu = Friction(friction)
    full = full_model(cfg, duty, mu).series["temperature"]
    errors, bounds = [], []
    for states in (6, 12, 24):
        rom = build(cfg, friction, ENVELOPE, states=states)
        red = run_python(rom, *_inputs(duty), mu)["temperature"]
        errors.append(np.max(np.abs(red - full)))
        bounds.append(rom.attrs["bound"])
    assert errors[0] > errors[1] > errors[2]
    assert bounds[0] > bounds[1] > bounds[2]


@pytest.mark.parametrize("states", [None, 2])
def test_c_runs_the_python_algorithm(roms, friction, states):
    """The C model (the FMU's code) and the Python model are one algorithm: equal to
    round-off, also with fewer states than rings (the C work arrays' sizes)."""
    rom = roms["rig"] if states is None else build(preset("rig"), friction, ENVELOPE,
                                                   states=states)
    args = _inputs(case2(20000, 80))
    py, c = run_python(rom, *args), CModel(rom).run(*args)
    for name in ("torque", "temperature", "interface_temperature_max"):
        assert c[name] == pytest.approx(py[name], rel=1e-12)


@pytest.mark.parametrize("which", ["rig", "sector"])
def test_fmu_validates_and_matches_the_rom(roms, request, tmp_path, ledger, which):
    """FMPy validates the FMU and runs Case 2 in it; the FMU holds each input over its step
    (the value set before fmi2DoStep is the step's end value), so its input table is the
    duty one step ahead. It matches the reduced model in Python to 1e-6 (the issue's limit)
    from the first step on (at the start the FMU's torque is that of no step yet, 0), and to
    round-off: the FMU is rom_c.c, the Python model's algorithm line by line."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    from wetclutch.simulate.rom._fmu import export

    rom = roms["rig"] if which == "rig" else request.getfixturevalue("sector_rom")
    path = export(rom, tmp_path / "rom.fmu")
    assert validate_fmu(str(path)) == []
    t, force, slip, oil = _inputs(case2(20000, 80))
    ref = run_python(rom, t, force, slip, oil)
    table = np.zeros(t.size - 1, dtype=[("time", float), ("axial_force", float),
                                        ("slip_speed", float), ("oil_temperature", float)])
    table["time"], table["axial_force"] = t[:-1], force[1:]
    table["slip_speed"], table["oil_temperature"] = slip[1:], oil[1:]
    res = simulate_fmu(str(path), start_time=0.0, stop_time=float(t[-1]), step_size=0.1,
                       output_interval=0.1, input=table,
                       output=["torque", "thermocouple_temperature",
                               "interface_temperature_max", "envelope_exceeded"])
    assert np.all(res["envelope_exceeded"] == 0)
    assert res["time"] == pytest.approx(t)
    torque = np.max(np.abs(res["torque"][1:] / ref["torque"][1:] - 1))
    temperature = max(np.max(np.abs(res["thermocouple_temperature"] - ref["temperature"])),
                      np.max(np.abs(res["interface_temperature_max"]
                                    - ref["interface_temperature_max"])))
    assert torque < 1e-6 and temperature < 1e-6
    # The two differ only in round-off: Gauss-Jordan's inverse against LAPACK's and other
    # summation orders. A step's solve amplifies it by at most the step matrix's condition
    # number, and BDF2's step is stable (an earlier step's error does not grow), so after n
    # steps it is within n x cond x eps of the outputs' scale: relative on the torque, times
    # the hottest temperature on the temperatures.
    A, dt = rom["A"].values, float(t[1] - t[0])
    cond = max(np.linalg.cond(c / dt * np.eye(A.shape[0]) - A) for c in (1.0, 1.5))
    relative = t.size * cond * np.finfo(float).eps
    kelvin = relative * float(np.max(ref["interface_temperature_max"]))
    assert torque < relative and temperature < kelvin
    with pytest.raises(Exception, match="could not be set: r"):   # the sizes: constants
        simulate_fmu(str(path), stop_time=1.0, step_size=0.1, start_values={"r": 2000})
    # above the envelope's force from 10 s on: flagged from that step, and kept
    table["axial_force"][t[:-1] >= 10.0 - 1e-9] = 1.2 * ENVELOPE.force[1]
    messages = []
    res = simulate_fmu(str(path), stop_time=float(t[-1]), step_size=0.1, output_interval=0.1,
                       input=table, output=["envelope_exceeded"],
                       logger=lambda *args: messages.append(args[-1].decode()))
    assert np.all(res["envelope_exceeded"][res["time"] > 10.05] == 1)
    assert np.all(res["envelope_exceeded"][res["time"] < 9.95] == 0)
    assert any("axial_force [N] = 31200 at t = 10.1 s is outside" in m for m in messages)
    if which == "sector":
        return
    ledger("rom_fmu", f"FMPy's run of the FMU on Case 2 against the reduced model: torque "
           f"{roundoff(torque, 1e-13)} relative, temperatures {roundoff(temperature, 1e-10)} K "
           f"(limits the issue's 1e-6; round-off, {t.size} steps x the step matrices' condition "
           f"{cond:.0f} x eps: {relative:.0e} relative, {kelvin:.0e} K)")


def test_inverse_force_gives_the_target_torque(roms, friction, cli, tmp_path, ledger):
    """A target torque profile (Case 2's slip, a torque rising and falling), its force from
    the reduced model, and the full model driven by that force: within 3 % rms of the
    target (the issue's limit)."""
    target = tmp_path / "target.csv"
    rows = ["time [s],torque [N m],slip_speed [rpm],oil_temperature [degC]"]
    for t in np.arange(0, 30.01, 0.5):
        slip = np.interp(t, [0, 5, 15, 17, 27, 30], [1, 1, 100, 100, 1, 1])
        rows.append(f"{t:g},{40 + 40 * np.sin(np.pi * t / 30):.6g},{slip:.6g},80")
    target.write_text("\n".join(rows) + "\n")
    rom_file = tmp_path / "rom.nc"
    roms["rig"].to_netcdf(rom_file)
    code, out, err = cli("rom", "invert", rom_file, "--torque", target, "--out",
                         tmp_path / "force.csv")
    assert code == 0, err
    result = json.loads((tmp_path / "force.json").read_text())
    assert result["torque_rms_rel"] < 0.03
    force = np.loadtxt(tmp_path / "force.csv", delimiter=",", skiprows=1)
    assert force.shape == (301, 4) and np.all(force[:, 1] > 0)
    # The reduced model meets the target at every step; the first sample is the first step's
    # (a rate: 0.1 s's target, not 0 s's), and the full model on the same force departs from
    # the reduced one by the reduction's torque error, within the full model's time-step error
    # (previous test). The rms of the sum is within the sum of the rms (Minkowski).
    time, wanted, rpm = np.loadtxt(target, delimiter=",", skiprows=1, usecols=(0, 1, 2)).T
    t, reduced, full = force[:, 0], force[:, 2], force[:, 3]
    torque = np.interp(t, time, wanted)
    # a friction surface is inverted in closed form: each step's torque is its target to
    # round-off (1e-12 relative: the pressure solve's few operations)
    assert np.all(np.abs(reduced[1:] / torque[1:] - 1) < 1e-12)
    first = abs(reduced[0] - torque[0]) / np.sqrt(t.size) / np.mean(torque)
    duty = DutyCycle(t, np.interp(t, time, rpm) * RPM, force[:, 1], 80.0)
    steps, _ = time_step_errors(roms["rig"], duty, Friction(friction))
    assert np.sqrt(np.mean((full - reduced) ** 2)) / np.mean(torque) <= steps
    ledger("rom_inverse", f"the full model on the inverted force follows the target within "
           f"{100 * result['torque_rms_rel']:.2f} % rms (limit 3 %; and the first sample's "
           f"{100 * first:.2f} % plus the full model's time-step error)",
           rms=result["torque_rms_rel"])
    assert result["torque_rms_rel"] <= first + steps


def test_inverse_above_capacity_names_the_first_time(roms, cli, tmp_path):
    """50 N m (well within the clutch) until 2 s, then 900 N m (far beyond 26 kN at any
    friction the fit gives): the first time the inverse cannot reach is 2.1 s."""
    target = tmp_path / "target.csv"
    target.write_text("time [s],torque [N m],slip_speed [rpm],oil_temperature [degC]\n"
                      "0,50,10,80\n2,50,10,80\n2.1,900,10,80\n4,900,10,80\n")
    rom_file = tmp_path / "rom.nc"
    roms["rig"].to_netcdf(rom_file)
    code, _, err = cli("rom", "invert", rom_file, "--torque", target, "--out",
                       tmp_path / "force.csv")
    assert code == 2 and "above the clutch's capacity" in err and "at t = 2.1 s" in err
    assert not (tmp_path / "force.csv").exists()


def test_outside_the_envelope_is_recorded(roms):
    rom = roms["rig"]
    t, force, slip, oil = _inputs(case2(30000, 95))
    warnings = CModel(rom).run(t, force, slip, oil)["warnings"]
    assert any("force" in w and "outside the reduced model's envelope" in w for w in warnings)
    assert any("oil temperature" in w for w in warnings)
    recorded = check(rom, [case2(30000, 95)])["warnings"]   # what rom check's JSON holds
    assert any("force" in w and "outside the reduced model's envelope" in w for w in recorded)


def test_inverse_with_a_slip_outside_records_it(roms, tmp_path):
    rom = roms["rig"]
    t = np.arange(0, 5.01, 0.1)
    result = invert(rom, t, np.full(t.size, 60.0), np.full(t.size, 150 * RPM),
                    np.full(t.size, 80.0))
    assert any("slip speed" in w and "envelope" in w for w in result["warnings"])


def test_rom_cli_builds_and_checks(friction, pooled_fit_file, cli, tmp_path):
    out = tmp_path / "rom.nc"
    code, stdout, err = cli("rom", "build", "--friction", pooled_fit_file, "--preset", "rig",
                            "--states", "12", "--out", out)
    assert code == 0, err
    assert "12 states of" in stdout
    stored = json.loads(xr.load_dataset(out).attrs["build_check"])
    assert stored["states"] == 12 and stored["torque_rms_rel"] < 0.02
    assert stored["speedup_vs_full"] > 1 and stored["realtime_factor"] > 1
    code, stdout, err = cli("rom", "check", out, "--duties", "case2", "--json",
                            tmp_path / "c.json")
    assert code == 0, err
    report = json.loads((tmp_path / "c.json").read_text())
    assert {"torque_rms_rel", "thermocouple_max_abs", "speedup_vs_full", "realtime_factor",
            "states"} <= set(report)
    assert [d["duty"] for d in report["duties"]] == ["case2", "case2"]


@pytest.mark.parametrize("args, message", [
    (["build", "--preset", "examples/pack/six_disc_pack.toml"], "multi-disc pack"),
    (["build", "--force", "900:100"], "--force '900:100'"),
    (["build", "--force", "9:100"], "--force 9 is below the plausible 100..1e+06 N"),
    (["build", "--states", "0"], "--states 0"),
    (["build", "--slip=-5:100", "--no-range-check"], "--slip -5:100: the range"),
])
def test_bad_builds_exit_2(pooled_fit_file, cli, tmp_path, args, message):
    from tests.conftest import ROOT

    args = [str(ROOT / a) if a.endswith(".toml") else a for a in args]
    code, _, err = cli("rom", *args, "--friction", pooled_fit_file, "--out", tmp_path / "r.nc")
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "r.nc").exists()


@pytest.mark.parametrize("damage, message", [
    (lambda r: r.assign(A=r["A"] * np.nan), "variable 'A' is not finite"),
    (lambda r: r.isel(state=slice(0, 5)), "variable 'A' has the shape"),
    (lambda r: r.drop_vars("D_oil"), "variable 'D_oil' is missing"),
    (lambda r: r.drop_attrs(deep=False), "attribute 'envelope' is missing"),
])
def test_malformed_rom_files_exit_2(roms, cli, tmp_path, damage, message):
    path = tmp_path / "bad.nc"
    bad = damage(roms["rig"].copy())
    if "kind" not in bad.attrs:
        bad.attrs["kind"] = "rom"
    bad.to_netcdf(path)
    code, _, err = cli("rom", "check", path, "--json", tmp_path / "c.json")
    assert code == 2 and message in err, err
    assert not (tmp_path / "c.json").exists()


def test_axial_faces_with_their_own_ambient_are_refused(friction):
    from wetclutch.wcdata._errors import InputError

    cfg = preset("rig").with_effects({**preset("rig").effects,
                                      "axial_heat_loss": {"alpha_z": 2500.0, "T_amb": 20.0}})
    with pytest.raises(InputError, match="T_amb"):
        build(cfg, friction, ENVELOPE)


def test_corrupt_or_foreign_rom_files_exit_2(pooled_fit_file, cli, tmp_path):
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"not a netCDF file")
    for path, message in ((bad, "cannot read the dataset"), (pooled_fit_file, "not a rom")):
        for action in (("check", "--json", tmp_path / "c.json"),
                       ("export", "--fmu", tmp_path / "r.fmu")):
            code, _, err = cli("rom", action[0], path, *action[1:])
            assert code == 2 and message in err, err
    assert not (tmp_path / "c.json").exists() and not (tmp_path / "r.fmu").exists()


def _coarse_sector(name: str = "rig"):
    """``name`` on a coarse z grid (3 cells a layer), so that the sector's dense Gramians take
    seconds; the groove pattern, the pads and the effects are the preset's."""
    raw = copy.deepcopy(PRESETS[name])
    raw["grid"]["nz"] = {"separator": 3, "lining": 3, "core": 3}
    return from_dict(raw, name=name)


@pytest.fixture(scope="module")
def sector_rom(friction):
    """The sector model (grooves, the sump, the axial faces) of the rig, coarse grid."""
    return build(_coarse_sector(), friction, ENVELOPE, model_name="sector3d")


def test_sector_rom_within_the_acceptance(sector_rom):
    """The grooved sector reduced: the issue's limits on the held-out duties, its A.12
    interface flow named as dropped (the grooves carry this model's oil)."""
    report = check(sector_rom, held_out(sector_rom))
    assert report["torque_rms_rel"] < 0.02 and report["thermocouple_max_abs"] < 1.0
    assert sector_rom.attrs["model"] == "sector3d" and sector_rom.attrs["sump"] == 1
    assert "interface_cooling_flow" in json.loads(sector_rom.attrs["dropped_effects"])


@pytest.mark.slow   # about 70 s: CI runs it in its second pass (-m slow)
def test_untruncated_sector_system_is_the_full_model_within_its_time_error(friction):
    """Every state that carries input-output behaviour kept, the sector's reduced system is its
    semi-discrete system: the reduced and the full model differ by less than the full model's
    own time-step error (dt against dt / 2), the pads' heat, the grooves' flow and the sump
    included."""
    cfg = _coarse_sector()
    rom = build(cfg, friction, ENVELOPE, states=10_000, model_name="sector3d")
    duty = case2(20000, 80)
    mu = Friction(friction)
    coarse = sector_model(cfg, duty, mu).series["temperature"]
    fine = sector_model(cfg, duty, mu, dt=0.05).series["temperature"][::2]
    reduced = run_python(rom, *_inputs(duty), mu)["temperature"]
    assert np.max(np.abs(reduced - coarse)) < np.max(np.abs(fine - coarse))


def test_sector_c_runs_the_python_algorithm(sector_rom):
    """The sector's groove flow (Eq. E.12 at the groove oil's temperature) and its sectors'
    torque in C as in Python."""
    args = _inputs(case2(20000, 80))
    py, c = run_python(sector_rom, *args), CModel(sector_rom).run(*args)
    for name in ("torque", "temperature", "interface_temperature_max"):
        assert c[name] == pytest.approx(py[name], rel=1e-12)


def test_a_turning_separator_is_warned_of_where_the_reduced_model_takes_it_at_rest(
        sector_rom, roms):
    """The sector's reduced model has no separator speed among its inputs (its grooves pump as
    with the separator at rest): a duty whose separator turns is warned of, by simulate and
    check; the axisymmetric one carries nothing that speed changes."""
    base = case2(20000, 80)
    spun = DutyCycle(base.time, base.slip_speed, base.axial_force, base.start_temperature,
                     name="spun", separator_speed=np.full(base.time.size, 100 * RPM))

    def said(rom, duty):
        return [w for w in simulate_rom(rom, duty)["warnings"] if "separator" in w]

    assert said(sector_rom, base) == [] and said(roms["rig"], spun) == []
    (warning,) = said(sector_rom, spun)
    assert "'spun'" in warning and "turns (up to 100 rpm)" in warning and "at rest" in warning
    assert said(sector_rom, spun)[0] in check(sector_rom, [spun])["warnings"]


def test_the_groove_flow_term_carries_the_speed_dependence(friction, ledger):
    """Up to 300 rpm the grooves' flow (Eq. E.12, as slip squared) departs far from its
    reference; its bilinear term keeps the reduced model on the full one, and without it (the
    flow frozen at the reference) the thermocouple errs several times more."""
    cfg = _coarse_sector("paper_e")
    rom = build(cfg, friction, Envelope((1e3, 26e3), (1 * RPM, 300 * RPM), (70.0, 90.0)),
                model_name="sector3d")
    t = np.arange(0, 20.0001, 0.1)
    slip = np.interp(t, [0, 5, 15, 20], [1, 300, 300, 1]) * RPM
    force, oil = np.full(t.size, 2000.0), np.full(t.size, 80.0)
    full = sector_model(cfg, DutyCycle(t, slip, force, 80.0), Friction(friction)).series
    frozen = rom.assign(N=rom["N"] * 0, N_u=rom["N_u"] * 0)
    err = [np.max(np.abs(run_python(r, t, force, slip, oil)["temperature"]
                         - full["temperature"])) for r in (rom, frozen)]
    assert err[0] < 0.5 * err[1] and err[0] < 1.0
    ledger("rom_sector_groove_flow", f"300 rpm for 10 s (coarse grid): thermocouple within "
           f"{err[0]:.2g} K of the full model, {err[1]:.2g} K with the flow frozen at its "
           "reference", bilinear=err[0], frozen=err[1])


def test_an_envelope_the_explicit_flow_step_cannot_carry_is_refused(friction):
    """At 1000 rpm the grooves' flow departs from its reference (at the mean slip) by more than
    the explicit step carries: the step is unstable there, and the build says so rather than
    diverge."""
    from wetclutch.wcdata._errors import InputError

    with pytest.raises(InputError, match="--slip 1:1000: .* is unstable"):
        build(_coarse_sector("paper_e"), friction,
              Envelope((1e3, 26e3), (1 * RPM, 1000 * RPM), (70.0, 90.0)), model_name="sector3d")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper_e", "rig"])
def test_sector_rom_on_the_default_grid(friction, name, ledger):
    """The grooved sector on its default grid (about 1,600-1,900 unknowns), the issue's limits
    on the held-out duties, and each duty within the reduction's own estimate (as the
    axisymmetric models': the truncation's a-priori bound and the full sector model's
    time-step error)."""
    rom = build(preset(name), friction, ENVELOPE, model_name="sector3d")
    duties = held_out(rom)
    report = check(rom, duties)
    steps = [time_step_errors(rom, d, Friction(friction)) for d in duties]
    assert report["torque_rms_rel"] < 0.02 and report["thermocouple_max_abs"] < 1.0
    ledger(f"rom_sector_{name}", f"{report['states']} states of {rom.attrs['full_states']}: "
           f"torque rms {100 * report['torque_rms_rel']:.1g} %, thermocouple within "
           f"{report['thermocouple_max_abs']:.1g} K of the full sector model on 4 held-out "
           "duties (limits 2 %, 1 K; each duty within the truncation's a-priori bound "
           f"{rom.attrs['bound']:.3f} K and the full sector model's time-step error)",
           torque=report["torque_rms_rel"], thermocouple=report["thermocouple_max_abs"])
    assert all(_within_the_estimate(rom, report, steps)), (report["duties"], steps)


def test_the_dropped_film_is_measured(roms, bronze, cli, tmp_path, ledger):
    """With the lining's flow factors ``rom check`` runs the full model with its film
    (``hydrodynamic_torque``), which the reduced model drops: the torque error grows by what
    the film changes in the full model, within the reduction's own error of it (the triangle
    inequality, both ways), and stays within the issue's 2 % (so within paper E's bound on the
    film's torque, less than 3 % of the total)."""
    rom_file, flow = tmp_path / "rom.nc", tmp_path / "flow.nc"
    roms["rig"].to_netcdf(rom_file)
    bronze.assign_attrs(kind="flow_factors").to_netcdf(flow)   # the table as a store holds it
    reports = []
    for extra in ((), ("--flow-factors", flow)):
        out = tmp_path / f"check{len(extra)}.json"
        code, _, err = cli("rom", "check", rom_file, "--duties", "case2", "--json", out, *extra)
        assert code == 0, err
        reports.append(json.loads(out.read_text()))
    alone, film = reports
    assert alone["torque_rms_rel"] < film["torque_rms_rel"] < 0.02
    assert film["thermocouple_max_abs"] < 1.0   # the acceptance's 1 K, as the text states
    # What the film changes in the full model (its torque, its load on the contact, its heat),
    # duty by duty: the error against the full model with the film is that change to within
    # the reduction's error against the full model without it (the rms and the largest
    # difference are norms: |a - c| - |b - c| is within |a - b|), to round-off (1e-9).
    rom = roms["rig"]
    cfg, mu, model = config_of(rom), friction_of(rom), full_model_of(rom)
    with_film = cfg.with_effects({**cfg.effects, "hydrodynamic_torque":
                                  cfg.effects.get("hydrodynamic_torque", {})})   # as check's
    for duty, a, f in zip(held_out(rom, ("case2",)), alone["duties"], film["duties"],
                          strict=True):
        plain = model(cfg, duty, mu).series
        filmed = model(with_film, duty, mu, flow_factors=FlowFactors(bronze)).series
        mean_plain, mean_film = (np.mean(np.abs(x["torque"])) for x in (plain, filmed))
        change = np.sqrt(np.mean((filmed["torque"] - plain["torque"]) ** 2))
        assert abs(f["torque_rms_rel"] * mean_film - change) <= \
            a["torque_rms_rel"] * mean_plain * (1 + 1e-9)
        change = np.max(np.abs(filmed["temperature"] - plain["temperature"]))
        assert abs(f["thermocouple_max_abs"] - change) <= a["thermocouple_max_abs"] * (1 + 1e-9)
    ledger("rom_film_dropped", f"with the film on the bronze_normal flow factors in the full "
           f"model: torque rms {100 * film['torque_rms_rel']:.2g} % (the reduction alone "
           f"{100 * alone['torque_rms_rel']:.1g} %), thermocouple within "
           f"{film['thermocouple_max_abs']:.1g} K (limits 2 %, 1 K; each duty the film's own "
           "change of the full model to within the reduction's error without it)",
           torque=film["torque_rms_rel"])


def _toml(table: dict, prefix: str = "") -> str:
    """A configuration dict as TOML (scalars, and tables of them, nested)."""
    scalars = [f"{k} = {json.dumps(v)}" for k, v in table.items() if not isinstance(v, dict)]
    text = (f"[{prefix}]\n" if prefix else "") + "".join(f"{line}\n" for line in scalars)
    for k, v in table.items():
        if isinstance(v, dict):
            text += _toml(v, f"{prefix}.{k}" if prefix else k)
    return text


def test_rom_cli_builds_the_sector(pooled_fit_file, cli, tmp_path):
    clutch = tmp_path / "coarse.toml"
    clutch.write_text(_toml(_coarse_sector().raw))
    out = tmp_path / "rom.nc"
    code, stdout, err = cli("rom", "build", "--friction", pooled_fit_file, "--preset", clutch,
                            "--model", "sector3d", "--states", "12", "--out", out)
    assert code == 0, err
    assert "12 states of" in stdout and "grooved sector" in stdout
    assert "dropped: interface_cooling_flow" in stdout
    assert xr.load_dataset(out).attrs["model"] == "sector3d"


@pytest.mark.parametrize("damage, message", [
    (lambda r: r.drop_vars("C_groove"), "variable 'C_groove' is missing"),
    (lambda r: r.drop_attrs(deep=False).assign_attrs(
        {k: v for k, v in r.attrs.items() if k != "copies"}), "attribute 'copies' is missing"),
    (lambda r: r.assign_attrs(groove_flow="{broken"), "attribute 'groove_flow' is not JSON"),
])
def test_malformed_sector_roms_exit_2(sector_rom, cli, tmp_path, damage, message):
    path = tmp_path / "bad.nc"
    damage(sector_rom.copy()).to_netcdf(path)
    code, _, err = cli("rom", "check", path, "--json", tmp_path / "c.json")
    assert code == 2 and message in err, err


def test_no_duties_exit_2(roms, cli, tmp_path):
    rom_file = tmp_path / "rom.nc"
    roms["rig"].to_netcdf(rom_file)
    code, _, err = cli("rom", "check", rom_file, "--duties", ",", "--json", tmp_path / "c.json")
    assert code == 2 and "--duties: no duty given" in err
