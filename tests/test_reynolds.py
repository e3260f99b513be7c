"""The homogenized Reynolds equation on the pads, the force balance, the hydrodynamic torque of
the paper E clutch, and the flow-factor command."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from simulate.config import preset
from simulate.contact import PAPER_E_CONTACT_MODULUS as E_STAR
from simulate.duty import RPM, DutyCycle
from simulate.flow_factors import FlowFactors, _dataset, cell_factors
from simulate.grooves import PadPattern, paper_e_pattern
from simulate.reynolds import clutch_film, force_balance, solve_pad


@pytest.fixture(scope="module")
def smooth() -> FlowFactors:
    """A table of smooth films (with a made-up contact law so that it has contact points)."""
    rows = [(s, cell_factors(np.full((4, 4), s), 1e-6, 1e-6, 1e-9), 0.0, 0.0,
             1e6 * np.exp(-s / 1e-5)) for s in np.geomspace(1e-7, 1e-3, 60)]
    return FlowFactors(_dataset(rows, 1e-9, 0.0, E_STAR, None))


def slider_pressure(x, h, eta, U):
    """1-D slider, p = 0 at both ends: p' = 6 eta U (h - h*) / h^3, h* = <h^-2> / <h^-3>."""
    from scipy.integrate import cumulative_trapezoid

    h_star = np.trapezoid(h**-2, x) / np.trapezoid(h**-3, x)
    return cumulative_trapezoid(6 * eta * U * (h - h_star) / h**3, x, initial=0)


def test_wide_pad_wedge_converges_to_the_slider_solution(smooth):
    """A pad much longer in r than in theta, at large radius, with the gap closing along the
    separator's motion: the mid-radius pressure tends to the 1-D slider at second order."""
    r0, r1, angle, h1, h2, eta = 1.0, 1.5, 0.01, 20e-6, 10e-6, 0.03
    errors = []
    for n in (10, 20, 40):
        th = angle * (np.arange(n) + 0.5) / n
        gap = np.broadcast_to(h1 + (h2 - h1) * th / angle, (n, n))
        pad = solve_pad(smooth, r0, r1, angle, gap, eta, 0.0, 1.0, 0.0, n_r=n, n_theta=n)
        mid = n // 2
        r = pad.r[mid]
        x = np.linspace(0, r * angle, 20001)
        exact = np.interp(th * r, x, slider_pressure(x, h1 + (h2 - h1) * x / x[-1], eta, r))
        errors.append(np.abs(pad.pressure[mid] - exact).max() / exact.max())
        assert pad.load > 0
    assert errors[-1] < 0.005
    assert errors[0] / errors[-1] > 8  # second order: about 16


def test_centrifugal_suction_matches_the_radial_solution(smooth):
    """A pad long in theta with a uniform film, both discs turning: the body force rho vbar^2/r
    gives p = rho w^2 r^2 / 2 + c ln r + k with p = 0 at both rims."""
    r0, r1, w, rho = 0.040, 0.045, 100.0, 850.0
    a = rho * w**2
    c, k = np.linalg.solve([[math.log(r0), 1], [math.log(r1), 1]],
                           -a * np.array([r0**2, r1**2]) / 2)
    errors = []
    for n in (10, 20, 40):
        pad = solve_pad(smooth, r0, r1, 2.0, 20e-6, 0.03, w, w, rho, n_r=n, n_theta=4 * n)
        exact = a * pad.r**2 / 2 + c * np.log(pad.r) + k
        errors.append(np.abs(pad.pressure[:, 2 * n] - exact).max() / np.abs(exact).max())
        assert pad.load < 0 and abs(pad.torque) < 1e-12  # no slip, no shear
    assert errors[-1] < 1e-3 and errors[0] / errors[-1] > 12


def test_uniform_film_carries_no_load_and_shears_as_e35(smooth):
    """Parallel pads, uniform viscosity, no centrifugal term: the Couette flux is
    divergence-free, so p = 0 exactly, and the torque is eta dw / h (r^4 / 4) dtheta per pad
    (to the midpoint rule's (dr / r)^2 / 8 on 8 cells)."""
    h, eta, dw = 8e-6, 0.03, 10.0
    pattern = paper_e_pattern(0.038, 0.0565)
    load, torque, gap, pads = clutch_film(pattern, smooth, h, eta, dw, 0.0, rho=0.0)
    assert abs(load) < 1e-9 and gap == pytest.approx(h, rel=1e-12)
    exact = pattern.sectors * pattern.pad_angle * eta * dw / h * sum(
        (r1**4 - r0**4) / 4 for r0, r1 in pattern.radial_pads())
    assert torque == pytest.approx(exact, rel=1e-4)
    reverse = clutch_film(pattern, smooth, h, eta, 0.0, dw, rho=0.0)[1]
    assert reverse == pytest.approx(-torque, rel=1e-12)  # the torque follows the faster disc


def test_groove_pattern_is_sized_for_the_net_area():
    pattern = paper_e_pattern(0.038, 0.0565)
    area = pattern.sectors * pattern.pad_angle * sum(
        (r1**2 - r0**2) / 2 for r0, r1 in pattern.radial_pads())
    assert area / (math.pi * (0.0565**2 - 0.038**2)) == pytest.approx(0.49, rel=1e-9)
    pads = pattern.radial_pads()
    assert pads[1][0] - pads[0][1] == pytest.approx(1.5e-3)  # grooves between the pads
    assert pattern.groove_angle * 0.5 * (0.038 + 0.0565) == pytest.approx(1.5e-3)
    with pytest.raises(ValueError, match="net contact fraction"):
        PadPattern(0.038, 0.0565, net_fraction=0.8).radial_pads()
    np.testing.assert_allclose(
        preset("paper_e").pattern.radial_pads(),
        PadPattern(0.038, 0.0565, net_fraction=preset("paper_e").net_fraction).radial_pads())


def test_force_balance_on_the_bronze_lining(bronze):
    ff = FlowFactors(bronze)
    pattern = paper_e_pattern(0.038, 0.0565)
    film = force_balance(pattern, ff, 10e3, 0.03, 100 * RPM, 0.0, 855.0)
    net = 0.49 * math.pi * (0.0565**2 - 0.038**2)
    assert film.contact_pressure * net + film.load == pytest.approx(10e3, rel=1e-3)
    heavier = force_balance(pattern, ff, 20e3, 0.03, 100 * RPM, 0.0, 855.0)
    assert heavier.separation < film.separation and heavier.torque > film.torque > 0
    # the film is within the table (nothing clamped) and the asperities carry the load
    assert bronze["separation"].values[0] < heavier.separation
    assert abs(film.load) < 1e-3 * 10e3


@pytest.mark.parametrize("force", [10e3, 20e3])
def test_paper_e_hydrodynamic_torque_is_a_few_percent_at_most(bronze, pooled_fit_file, force):
    """Table E.1 clutch, 0 -> 100 rpm in 10 s, the shipped lining's flow factors, h_min from the
    surface's resolution, the viscosity law of the preset (eta_40 = 0.0296 Pa s, beta 0.0295/K)
    and a 30 degC start (Fig. E.6: core about 35 degC after 4 s at 20 kN): section E.3 found at
    most 1.5 N m, under 3 % of the total."""
    from simulate.run import run

    cfg = preset("paper_e")
    cfg = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
    duty = DutyCycle(np.array([0.0, 10.0]), np.array([0.0, 100.0]) * RPM, np.full(2, force),
                     30.0, "paper_e")
    ds = run(cfg, duty, xr.load_dataset(pooled_fit_file), flow_factors=bronze)
    end = ds.isel(time=-1)
    share = float(end["torque_hydrodynamic"] / end["torque"])
    assert 0 < share < 0.035
    hydro = ds["torque_hydrodynamic"].values
    assert np.all(np.diff(hydro[1:]) > -1e-3 * hydro.max())  # grows with the speed
    # E.37 and the energy account with the film's heat
    assert np.allclose(ds["torque"], ds["torque_boundary"] + ds["torque_hydrodynamic"])
    e = ds.isel(time=-1)
    balance = float(e["energy_absorbed"] + e["energy_oil"] + e["energy_boundary"])
    assert balance == pytest.approx(float(e["energy_generated"]), rel=5e-3)  # BDF2, 0.1 s
    power = ds["torque"].values * ds["slip_speed"].values
    assert float(e["energy_generated"]) == pytest.approx(
        float(np.sum(power[1:]) * ds.attrs["time_step"]), rel=1e-9)
    assert np.all(ds["separation"].values > 0) and np.all(np.isfinite(ds["film_thickness"]))
    print(f"{force / 1e3:g} kN: hydrodynamic {float(end['torque_hydrodynamic']):.3f} N m of "
          f"{float(end['torque']):.1f} N m ({100 * share:.2f} %)")


def test_calibrate_flow_factors_command(tmp_path, cli, data, pooled_fit_file):
    store = tmp_path / "s"
    code, _, err = cli("ingest", "topography", data / "topography.opd", "--store", store,
                       "--material", "m", "--fluid", "none")
    assert code == 0, err
    code, out, err = cli("calibrate", "flow-factors", "--store", store, "--material", "m",
                         "--fluid", "oil", "--modulus", "5GPa", "--poisson", "0.3",
                         "--out", tmp_path / "ff.nc", "--quiet")
    assert code == 0, err
    assert "flow_factors m/oil" in out and "h_min" in out
    code, out, _ = cli("catalog", "--store", store, "--kind", "flow_factors", "--json")
    (record,) = json.loads(out)
    ds = xr.load_dataset(record["path"])
    assert ds.attrs["contact_modulus"] == pytest.approx(5e9 / 0.91)
    assert json.loads(ds.attrs["parents"])[0]["id"]
    for args, message in (((), "needs --modulus"), (("--modulus", "soft"), "--modulus"),
                          (("--modulus=-5GPa",), "positive"),
                          (("--modulus", "5GPa", "--h-min", "1 kg"), "--h-min"),
                          (("--modulus", "5GPa", "--hardness", "10kPa"), "plasticity")):
        code, _, err = cli("calibrate", "flow-factors", "--store", store, "--material", "m",
                           "--fluid", "oil", *args)
        assert code == 2 and message in err, err
    code, _, err = cli("simulate", "--friction", pooled_fit_file, "--duty", "case1", "--force",
                       "10e3", "--start-temperature", "40", "--flow-factors", pooled_fit_file,
                       "--out", tmp_path / "r.nc")
    assert code == 2 and "not a flow_factors dataset" in err
    code, _, err = cli("simulate", "--preset", "paper_e", "--friction", pooled_fit_file,
                       "--duty", "case1", "--force", "10e3", "--start-temperature", "40",
                       "--flow-factors", tmp_path / "ff.nc", "--out", tmp_path / "r.nc")
    assert code == 0, err
    result = xr.load_dataset(tmp_path / "r.nc")
    assert float(result["torque_hydrodynamic"][-1]) > 0
    assert result["separation"].attrs["units"] == "m"
