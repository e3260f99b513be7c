"""The engagement model (wetclutch.simulate.film, wetclutch.simulate.film,
wetclutch.simulate.engagement): closed-form squeeze films, the energy account, the steady state
against the axisymmetric model with the same flow factors, directions that follow from the physics,
convergence with the thermal step and with the error-controlled step's tolerance, and the command
line's bad input."""

from __future__ import annotations

import copy
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

import generate  # datasets/generate.py (conftest puts datasets/ on the path)
from wetclutch.simulate._clutch import from_dict, load, preset
from wetclutch.simulate._duty import RPM, DutyCycle
from wetclutch.simulate._friction import Friction, FrictionRangeWarning
from wetclutch.simulate._run import run as simulate_run
from wetclutch.simulate.engagement._from_fits import engage
from wetclutch.simulate.engagement._model import LOCKUP, Apply, DriveLine, Engagement, run
from wetclutch.simulate.film._asperity import GreenwoodWilliamson, TableContact, contact_separation
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.film._squeeze import Lining, Pad, annulus, annulus_integral, pad_integral
from wetclutch.simulate.thermal import _core as core
from wetclutch.simulate.thermal._axisym import AxisymModel

from .conftest import roundoff

ROOT = Path(__file__).resolve().parents[1]
CFG = preset("rig")
# asperities of 0.1 um: no contact load above a micrometre, so the film alone carries the force
NO_CONTACT = GreenwoodWilliamson(1e-7, 1e9, 1e-4, 1e9)


# The integrator's tolerances (simulate/engagement/_model.py): Radau accepts a step whose error
# estimate is within atol + rtol |y| in the RMS norm over the 7 states, so one state's error
# reaches sqrt(7) of its scale; the squeeze contracts a separation error (d(dh)/dt =
# -3 c h^2 dh), so earlier steps' errors decay and a sample's stays within one step's.
RTOL, ATOL_SEPARATION, STATES = 1e-7, 1e-10, 7


def radau_error(h: np.ndarray) -> np.ndarray:
    """The separation error Radau's tolerance allows [m]."""
    return math.sqrt(STATES) * (ATOL_SEPARATION + RTOL * np.abs(h))


def log_slope(f, x: float, dx: float) -> float:
    """|d ln f / dx| at ``x``, a central difference over ``x +- dx``."""
    return float(np.max(np.abs(np.log(f(x + dx) / f(x - dx))))) / (2 * dx)


def constant(mu: float):
    return lambda v, T, p: np.full(np.shape(v), mu)


def squeeze_only(lining: Lining, force: float, h0: float, duration: float,
                 sample: float = 1e-3) -> np.ndarray:
    """(time, separation) of a rigid annulus squeezed at a constant force."""
    eng = Engagement(CFG, constant(0.1), lining, NO_CONTACT, DriveLine(1e6, 1.0),
                     Apply(np.array([0.0]), np.array([force])), h0,
                     pads=annulus(CFG.r_in, CFG.r_out))
    rows = run(eng, 40.0, thermal=False, duration=duration, sample=sample)["samples"]
    return rows[:, :2]


def test_rigid_smooth_annulus_follows_the_closed_form(ledger):
    # F = 3 pi eta (-dh/dt) K_g / (2 h^3)  =>  1/h^2 = 1/h0^2 + 4 F t / (3 pi eta K_g)
    force, h0 = 2000.0, 50e-6
    eta = CFG.fluid.viscosity(40.0)
    k_g = annulus_integral(CFG.r_in, CFG.r_out) * 8 / math.pi
    t, h = squeeze_only(Lining(None), force, h0, 1.0).T
    exact = (1 / h0**2 + 4 * force * t / (3 * math.pi * eta * k_g)) ** -0.5
    assert h[-1] < 0.2 * h0          # the film really thinned
    error = np.abs(h / exact - 1)
    worst = float(error.max())
    allowed = radau_error(h) / h
    ledger("engagement_squeeze", f"largest relative difference {roundoff(worst, 1e-5)} over a "
           f"5x thinning (limit at each sample Radau's tolerance, {allowed.max():.0e} at the "
           "thinnest)", worst=worst)
    assert np.all(error <= allowed)


def test_permeable_lining_follows_the_quadrature_and_its_limit(ledger):
    # F = 3 pi eta (-dh/dt) K_g / (2 (h^3 + 12 K d)): t(h) = int_h^h0 of its inverse rate
    force, h0, K, d = 2000.0, 50e-6, 4e-12, 1e-3
    eta = CFG.fluid.viscosity(40.0)
    k_g = annulus_integral(CFG.r_in, CFG.r_out) * 8 / math.pi
    t, h = squeeze_only(Lining(None, K, d), force, h0, 0.03, sample=1e-5).T
    film = h > 2e-6    # thinner, the asperities begin to carry
    t, h = t[film], h[film]
    expected = [quad(lambda x: 3 * math.pi * eta * k_g / (2 * force * (x**3 + 12 * K * d)),
                     hk, h0)[0] for hk in h[1:]]
    error = np.abs(t[1:] - expected) / t[1:]
    worst = float(error.max())
    # a separation error dh is a time error dh / |dh/dt| (the rate of the closed form), plus
    # quad's relative tolerance (1.49e-8)
    rate = 2 * force * (h[1:]**3 + 12 * K * d) / (3 * math.pi * eta * k_g)
    allowed = radau_error(h[1:]) / (rate * t[1:]) + 1.49e-8
    ledger("engagement_darcy", f"largest relative difference in time {roundoff(worst, 1e-3)} "
           "(limit at each sample Radau's separation tolerance over the closing rate)",
           worst=worst)
    assert np.all(error <= allowed)
    # below h^3 = 12 K d the lining's flow dominates: the rate varies by at most the factor
    # (1 + h^3 / 12 K d) between the film and zero thickness
    rate = -np.gradient(h, t)
    deep = h**3 < 0.1 * 12 * K * d
    assert deep.sum() > 10
    assert rate[deep].max() / rate[deep].min() < 1.1 + 0.01


def test_beavers_joseph_slip_speeds_the_squeeze():
    force, h0 = 2000.0, 50e-6
    plain = squeeze_only(Lining(None, 4e-13, 1e-3), force, h0, 0.05)[:, 1]
    slip = squeeze_only(Lining(None, 4e-13, 1e-3, slip_coefficient=0.1), force, h0, 0.05)[:, 1]
    film = plain > 2e-6
    assert film.sum() > 5
    assert np.all(slip[film][1:] < plain[film][1:])


def test_greenwood_williamson_and_table_contact_invert():
    gw = GreenwoodWilliamson(8.4e-6, 4.8e7, 1e-4, 3e8)
    s = contact_separation(gw, 1e6)
    assert gw.pressure(s) == pytest.approx(1e6, rel=1e-9)
    assert gw.pressure(s + 1e-6) < gw.pressure(s)


@pytest.fixture(scope="module")
def flow(bronze):
    return FlowFactors(bronze)


def test_table_contact_is_the_inverse_of_separation_for(flow):
    table = TableContact(flow)
    for p in np.geomspace(2 * flow.contact_points()[1].min(), 0.5 * flow.max_contact_pressure, 5):
        assert table.pressure(flow.separation_for(p)) == pytest.approx(p, rel=1e-9)


@pytest.fixture(scope="module")
def friction(pooled_fit_file):
    return xr.load_dataset(pooled_fit_file)


def sae2(friction, bronze, **kw):
    args = {"drive": DriveLine(0.05, 1500 * RPM), "apply": Apply.pressure(2e6, CFG.net_area),
            "h0": 60e-6, "flow_factors": bronze, "permeability": 5e-13, "thermal": False}
    args.update(kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return engage(CFG, friction, args.pop("drive"), args.pop("apply"), args.pop("h0"),
                      **args)


def test_energy_kinetic_lost_equals_friction_and_viscous_heat(friction, bronze, ledger):
    ds = sae2(friction, bronze, thermal=True)
    assert ds.attrs["locked"] == 1
    lost = ds.attrs["kinetic_energy_lost"]
    assert lost == pytest.approx(0.5 * 0.05 * (1500 * RPM) ** 2, rel=1e-6)  # all of it: stopped
    error = abs(ds.attrs["energy_dissipated"] / lost - 1)
    # lock-up takes the last 0.1 % of the slip off without heat, LOCKUP^2 of the kinetic
    # energy; around it the energy states' tolerance (RMS norm: sqrt(7) of rtol + atol 1e-8 e0)
    ledger("engagement_energy", f"relative difference {roundoff(error, 1e-5)} with the "
           "thermal model on (limit LOCKUP^2 = 1e-6 + Radau's energy tolerance 3e-7)",
           error=error)
    assert error == pytest.approx(LOCKUP**2, abs=math.sqrt(STATES) * (RTOL + 1e-8))
    # the heat the thermal core received (its own ledger) is the heat dissipated
    assert ds.attrs["energy_to_thermal_model"] == pytest.approx(ds.attrs["energy_dissipated"],
                                                                rel=1e-6)


def test_steady_state_equals_the_axisymmetric_model_with_the_same_flow_factors(friction,
                                                                               bronze, flow,
                                                                               ledger):
    # constant slip (an inertia too large to slow) and force; v <= 0.3 m/s stays in the fit
    slip, force, duration = 50 * RPM, 2e6 * CFG.net_area, 1.0
    ds = sae2(friction, bronze, drive=DriveLine(1e9, slip),
              apply=Apply(np.array([0.0]), np.array([force])), thermal=True,
              thermal_step=CFG.dt, duration=duration)
    duty = DutyCycle(np.array([0.0, duration]), np.full(2, slip), np.full(2, force), 40.0)
    axisym = simulate_run(CFG, duty, friction, flow_factors=bronze)
    errors = {name: abs(float(ds[ours][-1]) / float(axisym[theirs][-1]) - 1)
              for name, ours, theirs in (("boundary", "torque_boundary", "torque_boundary"),
                                         ("viscous", "torque_viscous", "torque_hydrodynamic"),
                                         ("separation", "separation", "separation"))}
    # What may part the two at the end: the engagement's separation, within Radau's
    # tolerance; the axisymmetric model's film load (the sliding film's: the engagement's film
    # carries load only while it is squeezed) and its force balance's tolerance (1e-6 of the
    # force, film._reynolds.force_balance), which move its contact pressure; and the
    # temperatures, which the squeeze's first milliseconds part (the film carries the force
    # there, and the contact makes less heat), the hottest interface's difference standing
    # for every ring's. Each acts through a slope: the contact table's d ln p_c / d ln s, the
    # shear factor's, the friction's and the viscosity's in the temperature.
    s = float(ds["separation"][-1])
    radau = float(radau_error(s)) / s
    contact = s * log_slope(TableContact(flow).pressure, s, 1e-6 * s)
    shear = s * log_slope(flow.shear_factor, s, 1e-6 * s)
    load = abs(float(axisym["film_load"][-1])) / force + 1e-6
    hot = float(axisym["interface_temperature_max"][-1])
    dT = abs(float(ds["interface_temperature_max"][-1]) - hot)
    speed = AxisymModel(CFG).radius * slip   # the rings' (the engagement's are the model's)
    mu = Friction(friction).value
    friction_slope = log_slope(lambda T: mu(speed, np.full(speed.size, T),
                                            np.full(speed.size, 2e6)), hot, 0.01)
    allowed = {"boundary": contact * radau + load + friction_slope * dT,
               "viscous": shear * (radau + load / contact)
               + log_slope(CFG.fluid.viscosity, hot, 0.01) * dT,
               "separation": radau + load / contact}
    shown = {k: roundoff(v, 1e-6) for k, v in errors.items()}
    limits = ", ".join(f"{allowed[k]:.0e}" for k in errors)
    ledger("engagement_steady", "relative differences: boundary torque {boundary}, viscous "
           "torque {viscous}, separation {separation} ".format(**shown)
           + f"(limits {limits}: Radau's separation tolerance, the axisymmetric model's "
           "sliding-film load and its force balance's 1e-6, and the runs' "
           f"{dT:.0e} K temperature difference, through the contact's, the shear factor's, "
           "the friction's and the viscosity's slopes)", **errors)
    assert all(errors[k] <= allowed[k] for k in errors), (errors, allowed)


LITERATURE = load(ROOT / "examples" / "engagement" / "literature.toml")
# Greenwood-Williamson on the literature set's 8.4 um roughness (summit density and radius with
# sigma eta R = 0.04, a paper lining's 300 MPa): docs/engagement.md
GW = (8.4e-6, 4.8e7, 1e-4, 3e8)


def literature(friction, **kw):
    args = {"drive": DriveLine(0.56, 3600 * RPM),
            "apply": Apply.pressure(0.6e6, LITERATURE.net_area), "h0": 88e-6,
            "greenwood_williamson": GW, "permeability": 4e-12, "thermal": False}
    args.update(kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return engage(LITERATURE, friction, args.pop("drive"), args.pop("apply"), args.pop("h0"),
                      **args)


def squeeze_time(ds):
    """Until the asperities carry 90 % of the applied force [s] (interpolated)."""
    share = ds["contact_load_fraction"].values
    k = int(np.argmax(share > 0.9))
    t = ds["time"].values
    return float(np.interp(0.9, share[k - 1:k + 1], t[k - 1:k + 1]))


def test_directions_that_follow_from_the_physics(friction):
    base = literature(friction)
    harder = literature(friction, apply=Apply.pressure(0.9e6, LITERATURE.net_area))
    thicker = literature(friction, h0=150e-6)
    porous = literature(friction, permeability=4e-11)
    tight = literature(friction, permeability=0.0)
    assert harder.attrs["engagement_time"] < base.attrs["engagement_time"]
    assert thicker.attrs["engagement_time"] > base.attrs["engagement_time"]
    assert squeeze_time(porous) < squeeze_time(base) < squeeze_time(tight)
    assert squeeze_time(base) < base.attrs["engagement_time"]


def test_lockup_and_metrics_are_consistent(friction, bronze):
    ds = sae2(friction, bronze)
    a = ds.attrs
    torque = ds["torque"].values
    # the flywheel cannot stop sooner than its momentum over the peak torque allows
    assert a["engagement_time"] >= 0.05 * 1500 * RPM / a["peak_torque"]
    assert a["peak_torque"] == pytest.approx(torque.max())
    after = ds["time"].values > a["lockup_time"] + 1e-9
    assert np.all(ds["slip_speed"].values[after] == 0) and np.all(torque[after] == 0)
    slip_at_lock = np.interp(a["lockup_time"], ds["time"], ds["slip_speed"])
    assert slip_at_lock == pytest.approx(1e-3 * 1500 * RPM, rel=1e-3)


def test_two_inertias_stick_while_the_capacity_holds(friction, bronze):
    # a drive torque far below the static capacity: after lock-up both turn together
    ds = sae2(friction, bronze, drive=DriveLine(0.05, 1500 * RPM, inertia_2=0.05,
                                                 drive_torque=5.0))
    after = ds["time"].values > ds.attrs["lockup_time"] + 1e-9
    assert ds.attrs["locked"] == 1 and after.any()
    assert np.all(ds["slip_speed"].values[after] == 0)
    # the clutch carries the second inertia's share of the drive torque
    np.testing.assert_allclose(ds["torque"].values[after], 2.5, rtol=1e-9)
    # energy: the drive's work and the kinetic energy lost are the heat
    a = ds.attrs
    assert a["drive_work"] > 0
    assert a["kinetic_energy_lost"] + a["drive_work"] == pytest.approx(a["energy_dissipated"],
                                                                       rel=0.005)


def test_a_drive_torque_above_the_capacity_keeps_the_clutch_slipping(friction, bronze):
    # 200 N m on the flywheel against a clutch that holds about 50 N m: no stick after lock-up
    ds = sae2(friction, bronze, drive=DriveLine(0.05, 1500 * RPM, inertia_2=0.05,
                                                 drive_torque=200.0), duration=0.6)
    # sticking, both inertias would turn at 200 / 0.1 rad/s2: the clutch would carry the second
    # one's 0.05 x 200 / 0.1 = 100 N m; what it carried stays below that, so it slips on
    assert ds["torque"].values.max() < 0.05 * 200.0 / 0.1
    assert ds["slip_speed"].values[-1] > 0


def test_n_interfaces_decelerate_n_times_the_inertia_alike(friction, bronze):
    # each interface carries the full force: N interfaces on N I follow one on I
    raw = copy.deepcopy(CFG.raw)
    raw["geometry"]["interfaces"] = 2
    two = from_dict(raw, "rig")
    one = sae2(friction, bronze, duration=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        both = engage(two, friction, DriveLine(0.1, 1500 * RPM),
                      Apply.pressure(2e6, two.net_area), 60e-6, flow_factors=bronze,
                      permeability=5e-13, thermal=False, duration=0.3)
    np.testing.assert_allclose(both["slip_speed"], one["slip_speed"], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(both["torque"], 2 * one["torque"], rtol=1e-5, atol=1e-6)


def test_beavers_joseph_flux_is_the_slip_flow_of_a_stokes_film():
    # eta u'' = dp/dx on 0 < z < h, u(h) = 0, u'(0) = beta (u(0) - u_Darcy), u_Darcy = -K p'/eta,
    # by finite differences; the flux is -(Phi / 12 eta) dp/dx, Phi the conductance (no Darcy)
    K, alpha, h, eta, dpdx = 4e-12, 0.5, 20e-6, 0.05, -1e6
    beta = alpha / math.sqrt(K)
    n = 4000
    z = np.linspace(0.0, h, n + 1)
    dz = z[1] - z[0]
    A = np.zeros((n + 1, n + 1))
    b = np.full(n + 1, dpdx / eta * dz**2)
    for i in range(1, n):
        A[i, i - 1:i + 2] = (1, -2, 1)
    # the slip condition by a second-order one-sided difference
    A[0, :3] = (-1.5 / dz - beta, 2 / dz, -0.5 / dz)
    b[0] = -beta * (-K * dpdx / eta)
    A[n, n], b[n] = 1.0, 0.0
    u = np.linalg.solve(A, b)
    flux = float(np.sum(0.5 * (u[1:] + u[:-1])) * dz)
    lining = Lining(None, K, 0.0, slip_coefficient=alpha)
    phi = lining.conductance(h)[0]
    assert -phi / (12 * eta) * dpdx == pytest.approx(flux, rel=1e-4)


def test_a_narrow_pad_is_the_rectangular_duct():
    # far from the axis a pad is an a x b rectangle: int psi = (a^3 b / 12) (1 - 192 a /
    # (pi^5 b) sum_odd tanh(n pi b / 2a) / n^5) for lap(psi) = -1, psi = 0 on the edges
    r0, b, a = 10.0, 5e-3, 3e-3
    pad = Pad(r0, r0 + b, a / (r0 + b / 2), 1)
    series = sum(math.tanh(n * math.pi * b / (2 * a)) / n**5 for n in range(1, 60, 2))
    exact = a**3 * b / 12 * (1 - 192 * a / (math.pi**5 * b) * series)
    ours = (4 * pad_integral(pad, 1.0, 32) - pad_integral(pad, 1.0, 16)) / 3
    assert ours == pytest.approx(exact, rel=1e-3)


def test_thermal_step_converges(friction, bronze):
    hottest, times = [], []
    for step in (0.02, 0.01, 0.005):
        ds = sae2(friction, bronze, thermal=True, thermal_step=step)
        hottest.append(float(ds["interface_temperature_max"].max()))
        times.append(ds.attrs["engagement_time"])
    for series in (hottest, times):
        d1, d2 = abs(series[1] - series[0]), abs(series[2] - series[1])
        # first order halves the difference with the step; 10 % slack before the asymptote
        assert d2 < d1 / 1.8


def test_variable_step_bdf2_is_exact_on_a_quadratic():
    # BDF2 is exact on polynomials of degree 2: (coef y1 - hist dt) / dt = y'(t1) on any steps
    y, dy = (lambda t: 3 * t**2 - t + 2), (lambda t: 6 * t - 1)
    for h_prev, h in ((1.0, 1.0), (0.5, 1.0), (1.0, 0.25)):
        t1 = 1.0 + h
        coef, hist = core.bdf2(1.0, y(1.0), y(1.0 - h_prev), h, False, h / h_prev)
        assert (coef * y(t1) - hist * h) / h == pytest.approx(dy(t1), rel=1e-12)


def literature_peak(friction, **kw) -> xr.Dataset:
    """The literature engagement with heat over its first 30 ms: the peak torque, where the
    interface heats by tens of kelvin within milliseconds (docs/engagement.md)."""
    return literature(friction, thermal=True, duration=0.03, **kw)


def test_the_thermal_tolerance_bounds_the_peak_torque(friction):
    reference = literature_peak(friction, thermal_tolerance=0.003).attrs["peak_torque"]
    default = literature_peak(friction)
    looser = literature_peak(friction, thermal_tolerance=1.0).attrs["peak_torque"]
    error = abs(default.attrs["peak_torque"] / reference - 1)
    assert error < 0.01   # the criterion
    # the estimate is honoured: the tighter tolerance comes closer to the tight run
    assert error < abs(looser / reference - 1)
    # the criterion can fail: the previous default, a fixed 5 ms step, misses it
    fixed = literature_peak(friction, thermal_step=5e-3).attrs["peak_torque"]
    assert abs(fixed / reference - 1) > 0.01
    # steps were rejected and undone, and the heat the core received is still the heat made
    assert default.attrs["thermal_steps_rejected"] > 0
    assert default.attrs["thermal_tolerance"] == 0.1 and default.attrs["thermal_step"] == 0
    assert default.attrs["energy_to_thermal_model"] == pytest.approx(
        default.attrs["energy_dissipated"], rel=1e-6)


@pytest.mark.slow
def test_the_whole_literature_engagement_converges_with_the_tolerance(friction):
    # engagement time and hottest interface at the default against a 30 times tighter run
    runs = [literature(friction, thermal=True, thermal_tolerance=tol) for tol in (0.1, 0.003)]
    (default, tight) = runs
    assert default.attrs["engagement_time"] == pytest.approx(tight.attrs["engagement_time"],
                                                             rel=1e-3)
    assert float(default["interface_temperature_max"].max()) == pytest.approx(
        float(tight["interface_temperature_max"].max()), abs=0.5)
    assert default.attrs["peak_torque"] == pytest.approx(tight.attrs["peak_torque"], rel=0.01)


def test_friction_is_held_beyond_its_fitted_speed(friction):
    mu = Friction(friction, hold_edges=True)
    v_max = friction.attrs["v_max"]
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        held = mu(np.array([v_max, 10 * v_max]), np.full(2, 60.0), np.full(2, 4e6))
    assert held[1] == held[0]
    assert any("speed" in w for w in mu.warnings)


@pytest.fixture(scope="module")
def flow_file(bronze, tmp_path_factory):
    path = tmp_path_factory.mktemp("flow") / "flow.nc"
    ds = bronze.copy()
    ds.attrs.update(kind="flow_factors", material="bronze_normal")
    ds.to_netcdf(path)
    return path


@pytest.mark.parametrize("change, message", [
    ({"--flow-factors": None}, "--flow-factors"),
    ({"--permeability": None}, "permeability"),
    ({"--inertia": "0"}, "--inertia"),
    ({"--h0": "1um"}, "--h0"),
    ({"--pressure": None, "--apply": "zero.csv"}, "never reaches a contact load"),
    ({"--pressure": None, "--apply": "release.csv"}, "must end loaded"),
    ({"--slip-coefficient": "-1"}, "--slip-coefficient"),
    ({"--thermal-step": "0"}, "--thermal-step"),
    ({"--thermal-tolerance": "0"}, "--thermal-tolerance"),
    # a setting that would go unused is refused (these runs are --no-thermal)
    ({"--thermal-step": "5ms", "--thermal-tolerance": "0.1"}, "exclude each other"),
    ({"--thermal-step": "5ms"}, "they need thermal=True"),
    ({"--flow-factors": None, "--gw": "nan:4.8e7:1e-4:3e8"}, "--gw"),
])
def test_bad_input_exits_2_and_writes_nothing(cli, tmp_path, pooled_fit_file, flow_file, change,
                                              message):
    (tmp_path / "zero.csv").write_text("time [s],axial_force [N]\n0,0\n1,0\n")
    (tmp_path / "release.csv").write_text("time [s],axial_force [N]\n0,0\n0.5,5000\n1,0\n")
    opts = {"--friction": pooled_fit_file, "--flow-factors": flow_file, "--permeability": "5e-13",
            "--inertia": "0.05", "--speed": "1500", "--pressure": "2MPa", "--h0": "60um"}
    opts.update(change)
    if opts.get("--apply"):
        opts["--apply"] = tmp_path / opts["--apply"]
    args = [x for k, v in opts.items() if v is not None for x in (k, v)]
    out = tmp_path / "e.nc"
    code, _, err = cli("engage", *args, "--no-thermal", "--out", out)
    assert code == 2, err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_writes_the_result_and_plot(cli, tmp_path, pooled_fit_file, flow_file):
    out, png = tmp_path / "e.nc", tmp_path / "e.png"
    code, text, err = cli("engage", "--friction", pooled_fit_file, "--flow-factors", flow_file,
                          "--permeability", "5e-13", "--inertia", "0.05", "--speed", "1500",
                          "--pressure", "2MPa", "--h0", "60um", "--out", out, "--plot", png,
                          "--quiet")
    assert code == 0, err
    ds = xr.load_dataset(out)
    for name in ("film_thickness", "separation", "contact_load_fraction", "slip_speed", "torque",
                 "torque_boundary", "torque_viscous", "interface_temperature_max", "energy"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    for name in ("engagement_time", "peak_torque", "lockup_torque", "rooster_tail_ratio",
                 "energy_dissipated"):
        assert np.isfinite(ds.attrs[name])
    assert float(ds["interface_temperature_max"].max()) > 40.0
    assert "lock-up after" in text and png.stat().st_size > 10_000


def synthetic_trace(result: xr.Dataset, rng, torque_noise: float, inertia: float,
                    h0: float) -> xr.Dataset:
    """An engagement_trace of a simulated engagement on a uniform 1 kHz clock, with white
    torque noise (a consistency check: the model made it)."""
    t = np.arange(0.0, float(result["time"][-1]), 1e-3)
    torque = np.interp(t, result["time"], result["torque"]) + rng.normal(0, torque_noise, t.size)
    return xr.Dataset(
        {"slip_speed": ("time", np.interp(t, result["time"], result["slip_speed"])),
         "torque": ("time", torque),
         "axial_force": ("time", np.interp(t, result["time"], result["axial_force"]))},
        coords={"time": t}, attrs={"kind": "engagement_trace", "inertia": inertia,
                                   "initial_film": h0})


def test_engagement_gap_sits_at_the_noise_floor_and_sees_a_friction_error(friction, bronze):
    from wetclutch.workflows.gap._engagement import engagement_gap

    base = sae2(friction, bronze)
    trace = synthetic_trace(base, np.random.default_rng(7), 0.3, 0.05, 60e-6)
    options = {"flow_factors": bronze, "permeability": 5e-13, "thermal": False}
    same = engagement_gap(CFG, [trace], friction, **options)
    # the residual is the noise itself: its rms equals the second-difference estimate within
    # their sampling errors (about 2 % and 3 % for 500 samples)
    assert same["gap"] < 1.2 * same["noise_floor"]
    worse = friction.copy(deep=True)
    worse["value"].loc[{"param": "a1"}] = worse["value"].sel(param="a1") * 1.1
    off = engagement_gap(CFG, [trace], worse, **options)
    assert off["gap"] > 3 * off["noise_floor"]
    assert off["traces"][0]["lockup_time_model"] < same["traces"][0]["lockup_time_model"]


def test_gap_cli_compares_the_shipped_engagement_traces(cli, tmp_path, flow_file,
                                                         pooled_fit_file):
    trace = ROOT / "datasets" / "raw" / "engage_bronze_normal_atf_2.5MPa.csv"
    out = tmp_path / "gap.json"
    code, text, err = cli("gap", "--engagement", trace, "--friction", pooled_fit_file,
                          "--flow-factors", flow_file, "--permeability", "5e-13",
                          "--no-thermal", "--json", out)
    assert code == 0, err
    import json

    report = json.loads(out.read_text())
    assert report["model"] == "engagement" and len(report["traces"]) == 1
    assert report["gap"] > report["noise_floor"] > 0


def test_engagement_screen(cli, tmp_path, pooled_fit_file, flow_file):
    (tmp_path / "screen.toml").write_text(f"""
model = "engagement"
preset = "rig"
[[pairs]]
name = "bronze_normal/lsc"
friction = "{pooled_fit_file}"
flow_factors = "{flow_file}"
permeability = 5e-13
[engagement]
inertia = [0.05]
speed_rpm = [1000.0, 1500.0]
pressure = [1.5e6, 2.5e6]
h0 = 60e-6
thermal = false
""")
    out = tmp_path / "screen.nc"
    code, text, err = cli("screen", "--config", tmp_path / "screen.toml", "--out", out,
                          "--workers", "1", "--quiet")
    assert code == 0, err
    ds = xr.load_dataset(out)
    assert ds["engagement_time"].dims == ("pair", "r_out", "net_fraction", "interfaces",
                                          "inertia", "speed", "pressure")
    assert (ds["error"] == "").all()
    t = ds["engagement_time"].squeeze()
    assert float(t.sel(speed=1500, pressure=1.5e6)) > float(t.sel(speed=1000, pressure=1.5e6))
    assert float(t.sel(speed=1500, pressure=2.5e6)) < float(t.sel(speed=1500, pressure=1.5e6))
    assert "rooster" in text


def test_high_speed_sweeps_give_a_fit_over_engagement_speeds(manifest):
    from wetclutch import wcdata
    from wetclutch.calibration._friction import fit_surface, flooded_samples

    sweeps = [wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"]) for e in manifest
              if e["path"].startswith("raw/pod_hs_bronze_normal_")]
    assert all(d.attrs["sweep"] == "high_speed" for d in sweeps)
    fit = fit_surface(flooded_samples(sweeps, sweep="high_speed"))
    truth = generate.FRICTION_HIGH_SPEED["atf"]
    assert abs(fit.a[2] - truth["a3"]) < 2 * fit.stderr[2]
    v, T = np.meshgrid(np.linspace(0.05, 30, 20), np.linspace(30, 100, 8))
    from wetclutch.simulate._friction import friction_surface

    ours = friction_surface(v, T, fit.a)
    # the pooled fit averages the load dependence (p / p_ref)^-n over 0.5..2 MPa: within its
    # spread (2 MPa / 0.5 MPa)^n - 1 of the truth at 1 MPa
    at_1mpa = generate.friction_truth(v, T, 1e6, "atf", "bronze_normal", "high_speed")
    spread = 4.0 ** generate.LOAD_EXPONENT_N - 1
    assert np.max(np.abs(ours / at_1mpa - 1)) < spread
    # the standard sweeps are not taken
    with pytest.raises(Exception, match="high-speed"):
        flooded_samples([wcdata.read("pin_on_disc", ROOT / "datasets" / manifest[0]["path"])],
                        sweep="high_speed")
