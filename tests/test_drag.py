"""The open clutch's drag (wetclutch.simulate.drag, wetclutch.calibration): the closed-form full
film, the centrifugal flow demand against a numerical solution of the radial momentum balance, the
directions the physics fixes (oil flow, clearance, temperature, gaps, surface tension), the
recovery of known factors and the command line's bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

import generate  # datasets/generate.py (conftest puts datasets/ on the path)
from wetclutch.calibration._drag import fit_drag
from wetclutch.calibration._errors import CalibrationError
from wetclutch.simulate._clutch import from_dict, preset
from wetclutch.simulate._duty import RPM
from wetclutch.simulate.drag._model import (
    ML_MIN,
    DragFactors,
    DragGap,
    breakup_speed,
    drag,
    flow_demand,
    parse_speeds,
)
from wetclutch.wcdata import read
from wetclutch.wcdata._store import Store

from .conftest import DATASETS

CFG = preset("rig")
RPMS = np.arange(0.0, 5001.0, 50.0)
PLAIN = DragFactors(1.0, 0.12)


def curve(**kw) -> xr.Dataset:
    args = {"clearance": 0.1e-3, "oil_flow": 600 * ML_MIN, "temperature": 40.0, "gaps": 2,
            "factors": PLAIN, **kw}
    return drag(CFG, RPMS, **args)


def test_full_film_is_the_closed_form_and_linear(ledger):
    """A smooth gap with oil to spare: T = pi eta omega (r_o^4 - r_i^4) / (2 h)."""
    h = 0.2e-3
    ds = drag(CFG, np.linspace(10, 500, 50), clearance=h, oil_flow=5000 * ML_MIN,
              temperature=40.0, gaps=1, grooved=False)
    assert (ds["wetted_fraction"] == 1).all()
    omega = ds["speed"].values
    eta = 0.0296  # Pa s: the rig's fluid at 40 degC (Table 6.1)
    closed = math.pi * eta * omega * (CFG.r_out**4 - CFG.r_in**4) / (2 * h)
    worst = float(np.max(np.abs(ds["drag_torque"].values / closed - 1)))
    # the model evaluates this product in another order: about 10 roundings of eps / 2 each,
    # those of r_o^4 and r_i^4 amplified by their difference's condition number
    ro4, ri4 = CFG.r_out**4, CFG.r_in**4
    bound = 10 * np.finfo(float).eps * (ro4 + ri4) / (ro4 - ri4)
    assert worst < bound   # at each of 50 speeds: linear in speed with the closed form's slope
    ledger("drag_full_film", f"largest relative difference below {bound:.1e} over 10-500 rad/s "
           "(the limit: ten roundings at the r^4 difference's condition)", worst=worst)


def test_the_groove_pattern_homogenized():
    """The shear factor gives the torque of the pattern's local Couette shear (a midpoint sum
    over r of the pads' angular share at each radius); the radial conductance lies between the
    series and parallel means of the local h^3 (Wiener's bounds)."""
    h, pattern = 0.1e-3, CFG.pattern
    d = pattern.groove_depth
    a_g = pattern.sectors * pattern.pads_theta * pattern.groove_angle / (2 * math.pi)
    n = 200_000
    r = CFG.r_in + (np.arange(n) + 0.5) * (CFG.r_out - CFG.r_in) / n
    on_pad = np.zeros(n, bool)
    for r0, r1 in pattern.radial_pads():
        on_pad |= (r >= r0) & (r < r1)
    land = np.where(on_pad, 1 - a_g, 0.0)
    local = land / h + (1 - land) / (h + d)   # the angular mean of 1/h_local at each r
    numeric = float(np.sum(local * r**3) / np.sum(r**3))
    gap = DragGap.of(CFG, h)
    assert gap.shear_factor == pytest.approx(numeric, rel=1e-4)
    phi = CFG.net_fraction
    series = 1 / (phi / h**3 + (1 - phi) / (h + d) ** 3)
    parallel = phi * h**3 + (1 - phi) * (h + d) ** 3
    assert series < gap.conductance < parallel


def test_a_shallow_groove_pattern_tends_to_the_smooth_gap():
    # a nanometre groove is no real design: the limit is outside the schema's plausible range
    shallow = from_dict({**CFG.raw, "grooves": {**CFG.grooves, "depth": 1e-9}},
                        range_check=False)
    grooved, smooth = DragGap.of(shallow, 0.1e-3), DragGap.smooth(CFG.r_in, CFG.r_out, 0.1e-3)
    assert grooved.shear_factor == pytest.approx(smooth.shear_factor, rel=1e-4)
    assert grooved.conductance == pytest.approx(smooth.conductance, rel=1e-4)


def test_the_flow_demand_solves_the_radial_momentum_balance(ledger):
    """eta d2u/dz2 = dp/dr - rho omega^2 r z^2 / h^2 on 2000 cells in z, the flux against the
    0.3 rho omega^2 r of the closed form; and dp/dr of the demanded flux integrated over r
    returns to the edge pressure."""
    rho, eta, omega, h, r, grad = 870.0, 0.03, 300.0, 0.1e-3, 0.05, -2.0e5

    def flux_of(n):
        z = np.linspace(0, h, n + 1)
        dz = h / n
        inner = z[1:-1]
        lap = (np.diag(np.full(n - 1, -2.0)) + np.diag(np.ones(n - 2), 1)
               + np.diag(np.ones(n - 2), -1)) / dz**2
        u = np.linalg.solve(eta * lap, grad - rho * omega**2 * r * inner**2 / h**2)
        return np.trapezoid(np.concatenate([[0], u, [0]]), z)

    flux = flux_of(2000)
    closed = h**3 * (-grad + 0.3 * rho * omega**2 * r) / (12 * eta)
    profile = abs(flux / closed - 1)
    # the profile is a quartic in z, so the difference scheme's and the trapezoid's errors are
    # exactly second order: Richardson's estimate from 1000 cells is the error, to the solve's
    # round-off (relative: eps times the Laplacian's condition number, about n^2)
    richardson = abs(flux_of(1000) - flux) / 3 / abs(closed)
    assert profile == pytest.approx(richardson, abs=2000**2 * np.finfo(float).eps)

    gap = DragGap.smooth(CFG.r_in, CFG.r_out, h)
    factors = DragFactors(1.0, 0.0, contact_angle=30.0)
    q = float(flow_demand(rho, eta, omega, gap, factors))

    def dpdr(rr):  # the momentum balance at the flux q (per radian: q / (2 pi r))
        return 0.3 * rho * omega**2 * rr - 12 * eta * q / (2 * math.pi * rr * h**3)

    edge = quad(dpdr, CFG.r_in, CFG.r_out)[0]
    capillary = factors.capillary_pressure(h)
    assert edge == pytest.approx(capillary, rel=1e-9)
    ledger("drag_demand", f"flux of a 2000-cell profile within {profile:.0e} of the closed form "
           "(Richardson's second-order estimate, to n^2 eps); the edge pressure to 1e-9",
           profile=profile)


def test_breakup_moves_up_with_oil_flow():
    low, high = curve(oil_flow=300 * ML_MIN), curve(oil_flow=600 * ML_MIN)
    assert high.attrs["breakup_speed"] > low.attrs["breakup_speed"]
    # without capillary pressure omega_b^2 is proportional to the supply
    assert high.attrs["breakup_speed"] / low.attrs["breakup_speed"] == pytest.approx(
        math.sqrt(2), rel=1e-12)
    assert high.attrs["peak_drag_speed"] > low.attrs["peak_drag_speed"]


def test_breakup_moves_down_with_clearance():
    narrow, wide = curve(clearance=0.1e-3), curve(clearance=0.15e-3)
    assert wide.attrs["breakup_speed"] < narrow.attrs["breakup_speed"]
    assert wide.attrs["peak_drag_speed"] <= narrow.attrs["peak_drag_speed"]


def test_drag_falls_with_oil_temperature():
    cold, warm = curve(temperature=40.0), curve(temperature=80.0)
    moving = cold["speed"] > 0
    assert (warm["drag_torque"][moving] < cold["drag_torque"][moving]).all()
    # the thinner oil demands more flow (Q ~ 1/eta): omega_b^2 ~ eta / rho
    ratio = warm.attrs["breakup_speed"] / cold.attrs["breakup_speed"]
    expected = math.sqrt(warm.attrs["viscosity"] / cold.attrs["viscosity"]
                         * cold.attrs["density"] / warm.attrs["density"])
    assert ratio == pytest.approx(expected, rel=1e-12) and ratio < 1


def test_drag_falls_with_clearance():
    narrow, wide = curve(clearance=0.1e-3), curve(clearance=0.15e-3)
    moving = narrow["speed"] > 0
    assert (wide["drag_torque"][moving] < narrow["drag_torque"][moving]).all()


def test_drag_rises_with_the_number_of_gaps():
    """N gaps of the same clearance and the same oil each: N times the drag at every speed;
    with the pack's oil shared, the same in full film (above the breakup each gap starves
    sooner, docs/drag.md)."""
    one = curve(gaps=1, oil_flow=300 * ML_MIN)
    for n in (2, 4):
        each = curve(gaps=n, oil_flow=n * 300 * ML_MIN)
        np.testing.assert_allclose(each["drag_torque"], n * one["drag_torque"], rtol=1e-12)
        shared = curve(gaps=n, oil_flow=300 * ML_MIN)
        full = shared["speed"] < shared.attrs["breakup_speed"]
        np.testing.assert_allclose(shared["drag_torque"][full], n * one["drag_torque"][full],
                                   rtol=1e-12)
        assert (shared["drag_torque"][full][1:] > one["drag_torque"][full][1:]).all()
        # sharing the oil, each gap gets 1/n of it: omega_b ~ sqrt(supply per gap)
        assert shared.attrs["breakup_speed"] == pytest.approx(
            one.attrs["breakup_speed"] / math.sqrt(n), rel=1e-12)


def test_a_wetting_oil_holds_the_film_longer():
    plain = curve()
    wetting = curve(factors=DragFactors(1.0, 0.12, contact_angle=30.0))
    assert wetting.attrs["breakup_speed"] > plain.attrs["breakup_speed"]
    assert (wetting["drag_torque"] >= plain["drag_torque"] - 1e-15).all()
    neutral = curve(factors=DragFactors(1.0, 0.12, contact_angle=90.0))
    assert neutral.attrs["breakup_speed"] == pytest.approx(plain.attrs["breakup_speed"],
                                                           rel=1e-12)


def test_the_breakup_speed_is_where_the_film_starts_to_shrink():
    ds = curve()
    omega_b = ds.attrs["breakup_speed"]
    below, above = ds["speed"] < omega_b, ds["speed"] > omega_b
    assert (ds["wetted_fraction"][below] == 1).all()
    assert (ds["wetted_fraction"][above] < 1).all()
    gap = DragGap.of(CFG, 0.1e-3)
    eta, rho = float(CFG.fluid.viscosity(40.0)), float(CFG.fluid.density(40.0))
    demand = flow_demand(rho, eta, omega_b, gap, PLAIN)
    assert float(demand) == pytest.approx(300 * ML_MIN, rel=1e-12)
    assert breakup_speed(rho, eta, 300 * ML_MIN, gap, PLAIN) == omega_b


def shipped(form: str) -> list[xr.Dataset]:
    pair = generate.DRAG[form]
    c = generate.DRAG["conditions"]
    names = [f"drag_{pair['material']}_{pair['fluid']}_{h * 1e6:.0f}um_{q:.0f}mlmin_{t:.0f}C.csv"
             for h, q, t in c]
    return [read("drag_curve", DATASETS / "raw" / n) for n in names]


def test_calibration_recovers_the_model_form_factors(ledger):
    truth = generate.DRAG["model_form"]
    fit = fit_drag(CFG, shipped("model_form"))
    z = {k: (fit["value"][k] - truth[k]) / fit["stderr"][k]
         for k in ("demand_factor", "aerated_shear")}
    assert all(abs(v) < 2 for v in z.values()), z
    # the residual is the generator's noise: its sd, to the sampling error of its 404 points
    noise = generate.DRAG["torque_noise"]
    assert fit["rms"] / noise == pytest.approx(1.0, abs=4 / math.sqrt(2 * fit["points"]))
    ledger("drag_recovery", f"c_q {fit['value']['demand_factor']:.3f} +- "
           f"{fit['stderr']['demand_factor']:.3f}, f_a {fit['value']['aerated_shear']:.4f} +- "
           f"{fit['stderr']['aerated_shear']:.4f}: {z['demand_factor']:+.1f} and "
           f"{z['aerated_shear']:+.1f} standard errors from the truth (tolerance 2); rms "
           f"{fit['rms']:.4f} N m (noise {noise})",
           **{f"z_{k}": v for k, v in z.items()})


def test_calibration_reports_the_residual_of_a_smoother_breakup(ledger):
    """A breakup the model's form cannot follow leaves a residual well above the noise."""
    fit = fit_drag(CFG, shipped("smooth"))
    noise = generate.DRAG["torque_noise"]
    assert fit["rms"] > 2 * noise
    ledger("drag_smooth_residual", f"rms residual {fit['rms']:.3f} N m, "
           f"{100 * fit['rms_relative']:.0f} % of the largest drag ({fit['rms'] / noise:.0f}x "
           f"the noise; c_q {fit['value']['demand_factor']:.2f}, f_a "
           f"{fit['value']['aerated_shear']:.3f})", rms=fit["rms"],
           rms_relative=fit["rms_relative"])


def test_curves_that_never_break_up_do_not_determine_the_factors():
    low = [c.where(c["speed"] < 500 * RPM, drop=True) for c in shipped("model_form")]
    with pytest.raises(CalibrationError, match="speeds on both sides of the breakup"):
        fit_drag(CFG, low)


def test_calibrate_drag_through_the_store(tmp_path, cli):
    store = tmp_path / "store"
    paths = [str(DATASETS / "raw" / c.attrs["source_file"].split("/")[-1])
             for c in shipped("model_form")]
    assert cli("ingest", "drag_curve", *paths, "--store", store, "--material", "bronze_normal",
               "--fluid", "atf")[0] == 0
    code, out, err = cli("calibrate", "drag", "--store", store, "--material", "bronze_normal",
                         "--fluid", "atf", "--out", tmp_path / "fit.nc")
    assert code == 0, err
    fit = xr.load_dataset(tmp_path / "fit.nc")
    value, stderr = float(fit["value"][0]), float(fit["stderr"][0])
    assert f"demand factor {value:.4g} +- {stderr:.2g}" in out and "4 curves, 404 points" in out
    assert fit.attrs["kind"] == "drag_fit" and fit.attrs["curves"] == 4
    code, out, err = cli("drag", "--clearance", "0.1mm", "--flow", "600", "--speed",
                         "0:5000:50", "--gaps", "2", "--factors", tmp_path / "fit.nc",
                         "--out", tmp_path / "d.nc")
    assert code == 0, err
    ds = xr.load_dataset(tmp_path / "d.nc")
    assert "warning" not in err   # within the fit's ranges
    measured = read("drag_curve", paths[1])   # 0.1 mm, 600 mL/min, 40 degC
    noise = generate.DRAG["torque_noise"]
    assert float(np.sqrt(np.mean((ds["drag_torque"] - measured["drag_torque"].values) ** 2))
                 ) < 2 * noise
    code, out, err = cli("drag", "--clearance", "0.3mm", "--flow", "600", "--speed",
                         "0:8000:50", "--gaps", "2", "--factors", tmp_path / "fit.nc",
                         "--ungrooved", "--out", tmp_path / "e.nc")
    assert code == 0 and "clearance 0.0003 m is outside the drag fit's 0.0001..0.00015 m" in err
    assert "speed 0..837.758 rad s-1 is outside" in err and "made on grooved discs" in err
    code, out, err = cli("calibrate", "drag", "--store", store, "--material", "bronze_low",
                         "--fluid", "atf")
    assert code == 2 and "no drag curves for bronze_low/atf" in err


def test_the_drag_command_writes_the_contract(tmp_path, cli):
    code, out, err = cli("drag", "--preset", "rig", "--clearance", "0.1mm", "--flow", "400",
                         "--speed", "0:6000:60", "--temperature", "60", "--gaps", "3",
                         "--aerated-shear", "0.1", "--out", tmp_path / "d.nc",
                         "--plot", tmp_path / "d.png")
    assert code == 0, err
    assert "breakup at" in out and (tmp_path / "d.png").stat().st_size > 0
    ds = xr.load_dataset(tmp_path / "d.nc")
    assert ds["speed"].attrs["units"] == "rad s-1" and ds.sizes["speed"] == 101
    np.testing.assert_allclose(ds["speed"].attrs["rpm"], np.arange(0, 6001, 60.0))
    np.testing.assert_allclose(ds["speed"], ds["speed_rpm"] * RPM)
    for name, units in (("drag_torque", "N m"), ("drag_power", "W"), ("wetted_fraction", "1")):
        assert ds[name].attrs["units"] == units and ds[name].dims == ("speed",)
    np.testing.assert_allclose(ds["drag_power"], ds["drag_torque"] * ds["speed"])
    assert ds.attrs["peak_drag_torque"] == float(ds["drag_torque"].max())
    assert ds.attrs["gaps"] == 3 and ds.attrs["oil_temperature"] == 60.0
    assert ds.attrs["oil_flow"] == pytest.approx(400 * ML_MIN)
    assert 0 < ds.attrs["breakup_speed"] < 6000 * RPM


@pytest.mark.parametrize("args, message", [
    (("--clearance=-0.1mm",), "--clearance -0.0001 is below the plausible 1e-08..0.01 m"),
    (("--clearance", "0"), "--clearance 0 is below the plausible"),
    (("--clearance", "0", "--no-range-check"), "--clearance must be positive"),
    (("--flow", "0"), "--flow must be positive"),
    (("--flow=-5",), "--flow -5 is below the plausible 0..100000 mL/min"),
    (("--gaps", "0"), "--gaps must be a whole number >= 1"),
    (("--speed", "3000:1000:10"), "STOP 1000 rpm is below START 3000 rpm"),
    (("--speed", "0:1000"), "expected START:STOP:STEP"),
    (("--speed", "0:1000:0"), "STEP must be positive"),
    (("--aerated-shear", "1.5"), "aerated shear must be within 0..1"),
    (("--contact-angle", "120"), "--contact-angle 120 is above the plausible 0..90 degree"),
    (("--contact-angle", "120", "--no-range-check"), "--contact-angle must be within 0..90"),
    (("--speed", "0:1000:1e-320"), "more than 100000 speeds"),
    (("--plot", "d.txt"), "expected a .png or .pdf or .svg file"),
    (("--flow", "400kg"), "--flow"),
])
def test_bad_drag_input_exits_2_and_writes_nothing(tmp_path, cli, args, message):
    base = {"--clearance": "0.1mm", "--flow": "400", "--speed": "0:3000:30", "--gaps": "2"}
    given = {a.split("=")[0] for a in args if a.startswith("--")}
    argv = [x for k, v in base.items() if k not in given for x in (k, v)]
    args = [str(tmp_path / a) if a.endswith(".txt") else a for a in args]
    code, out, err = cli("drag", *argv, *args, "--out", tmp_path / "d.nc")
    assert code == 2 and message in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "d.nc").exists() and not (tmp_path / "d.txt").exists()


def test_a_folder_as_the_output_is_refused(tmp_path, cli):
    code, out, err = cli("drag", "--clearance", "0.1mm", "--flow", "400", "--speed",
                         "0:3000:30", "--out", tmp_path)
    assert code == 2 and "is a folder" in err


def test_a_drag_curve_without_its_conditions_is_refused(tmp_path, cli):
    source = (DATASETS / "raw" / "drag_bronze_normal_atf_100um_600mlmin_40C.csv").read_text()
    store = tmp_path / "store"
    for key in ("clearance", "oil_flow", "oil_temperature", "gaps", "r_inner", "r_outer"):
        bad = tmp_path / f"no_{key}.csv"
        bad.write_text("".join(line + "\n" for line in source.splitlines()
                               if not line.startswith(f"{key}:")))
        code, out, err = cli("ingest", "drag_curve", bad, "--store", store, "--material",
                             "bronze_normal", "--fluid", "atf")
        assert code == 2 and f"attribute {key!r} is missing" in err
        assert len(err.strip().splitlines()) == 1
    for line, fix in (("gaps: 2", "gaps: 2.5"), ("r_inner: 38.1 mm", "r_inner: 60 mm")):
        bad = tmp_path / "bad.csv"
        bad.write_text(source.replace(line, fix))
        code, out, err = cli("ingest", "drag_curve", bad, "--store", store, "--material",
                             "bronze_normal", "--fluid", "atf")
        assert code == 2 and ("not a whole number" in err or "must be below" in err)
    assert not (store / "datasets").exists() or not any((store / "datasets").iterdir())


def test_parse_speeds_includes_stop():
    np.testing.assert_allclose(parse_speeds("0:100:25"), [0, 25, 50, 75, 100])
    np.testing.assert_allclose(parse_speeds("500:500:1"), [500])


def test_store_keeps_raw_and_fit_lineage(tmp_path):
    store = Store(tmp_path / "s")
    for c in shipped("smooth"):
        store.ingest("drag_curve", DATASETS / "raw" / c.attrs["source_file"].split("/")[-1],
                     material="bronze_high", fluid="atf")
    from wetclutch.calibration._run import calibrate_drag

    done = calibrate_drag(store, "bronze_high", "atf")
    assert len(done.record.parents) == 4
    assert done.dataset.attrs["rms_residual"] == pytest.approx(float(np.sqrt(np.mean(
        (done.dataset["drag_torque_fitted"] - done.dataset["drag_torque_measured"]) ** 2))))
    assert f"stored as {done.record.id}" in done.summary
