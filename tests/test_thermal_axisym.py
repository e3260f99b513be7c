"""The axisymmetric solver: energy balance, analytic solutions, convergence, explicit scheme."""

import copy

import numpy as np
import pytest

import generate
from simulate.config import PRESETS, from_dict, preset
from simulate.duty import DutyCycle, case1, case2
from simulate.thermal_axisym import simulate
from wcdata.errors import InputError


def truth_mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


@pytest.mark.parametrize("name, duty", [("paper_a", case1(10300, 77)),
                                        ("paper_a", case2(25300, 77)),
                                        ("paper_e", case1(20000, 40))])
def test_energy_balance_from_separate_fluxes(name, duty):
    r = simulate(preset(name), duty, truth_mu)
    s = r.series
    gen = s["energy_generated"][-1]
    parts = s["energy_absorbed"][-1] + s["energy_oil"][-1] + s["energy_boundary"][-1]
    assert abs(gen - parts) < 0.005 * gen
    # every term is there: the balance is not carried by one of them
    assert s["energy_absorbed"][-1] > 0.02 * gen and s["energy_boundary"][-1] > 0.02 * gen
    # heat generated is the integral of torque x slip speed (the step's values)
    assert gen == pytest.approx(np.sum(s["torque"][1:] * s["slip_speed"][1:]) * r.dt,
                                rel=1e-9)


def test_explicit_scheme_conserves_energy_exactly():
    cfg = preset("paper_a", grid={"nr": 8, "nz": {"separator": 3, "lining": 2, "core": 2},
                                  "dt": 0.1})
    s = simulate(cfg, case1(10300, 77), truth_mu, scheme="explicit").series
    gen = s["energy_generated"][-1]
    parts = s["energy_absorbed"][-1] + s["energy_oil"][-1] + s["energy_boundary"][-1]
    assert gen - parts == pytest.approx(0.0, abs=1e-9 * gen)


def _uniform_slab(radial, refine=1):
    """All layers steel, insulated faces; mu = c / v makes the interface flux uniform."""
    raw = copy.deepcopy(PRESETS["paper_a"])
    steel = raw["materials"]["separator"]
    raw["materials"] = {"separator": steel, "lining": steel, "core": steel}
    raw["boundaries"] = {"radial": radial, "alpha_r": 0.0}
    raw["effects"] = {}
    raw["grid"]["nz"] = {"separator": 6 * refine, "lining": 4 * refine, "core": 4 * refine}
    return from_dict(raw)


def flux_mu(c):
    return lambda v, T, p: c / v


def test_slab_with_constant_interface_flux_matches_fourier_series():
    c, force, slip, t_end = 0.1, 10000.0, 10.0, 2.0
    errors = []
    for refine in (1, 2, 4):
        cfg = _uniform_slab("robin", refine)
        duty = DutyCycle(np.array([0.0, t_end]), np.full(2, slip), np.full(2, force), 20.0)
        r = simulate(cfg, duty, flux_mu(c), dt=0.002)
        m = cfg.materials["separator"]
        q = c * force / cfg.annulus_area       # W/m2, over the whole annulus
        L = sum(cfg.thickness.values())
        zs = cfg.thickness["separator"]
        z = zs - cfg.thermocouple_depth
        alpha = m.k / (m.rho * m.cp)
        t = r.time
        n = np.arange(1, 400)[:, None]
        lam = alpha * (n * np.pi / L) ** 2
        series = (2 * q / (m.rho * m.cp * L) * np.cos(n * np.pi * zs / L)
                  * np.cos(n * np.pi * z / L) * (1 - np.exp(-lam * t)) / lam).sum(axis=0)
        exact = 20.0 + q * t / (m.rho * m.cp * L) + series
        errors.append(np.max(np.abs(r.series["temperature_node"] - exact)))
    rise = exact[-1] - 20.0
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.002 * rise


def test_steady_radial_conduction_matches_the_analytic_profile():
    c, force, slip = 0.05, 10000.0, 10.0
    errors = []
    for refine in (1, 2):
        cfg = _uniform_slab("fixed", refine)
        raw = copy.deepcopy(cfg.raw)
        raw["grid"]["nr"] = 20 * refine
        cfg = from_dict(raw)
        duty = DutyCycle(np.array([0.0, 60.0]), np.full(2, slip), np.full(2, force), 30.0)
        r = simulate(cfg, duty, flux_mu(c), dt=0.5, field_times=(60.0,))
        field = r.fields[60.0]
        g = r.grid
        k_dz = g.k * g.dz
        T_hat = (k_dz[:, None] * field).sum(axis=0) / k_dz.sum()
        q = c * force / cfg.annulus_area
        a, b = cfg.r_in, cfg.r_out
        rr = g.r
        exact = 30.0 + q / (4 * k_dz.sum()) * ((a**2 - rr**2)
                                               + (b**2 - a**2) * np.log(rr / a) / np.log(b / a))
        errors.append(np.max(np.abs(T_hat - exact)) / (exact.max() - 30.0))
    assert errors[1] < errors[0] and errors[1] < 0.01


def test_time_step_convergence_is_second_order():
    cfg = preset("paper_a")
    duty = case2(25300, 77)
    ref = simulate(cfg, duty, truth_mu, dt=0.1 / 16).series["temperature"]
    errs = []
    for dt in (0.4, 0.2, 0.1):
        r = simulate(cfg, duty, truth_mu, dt=dt)
        t_ref = np.linspace(0, 30, ref.size)
        errs.append(np.max(np.abs(np.interp(t_ref, r.time, r.series["temperature"]) - ref)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.4), orders
    assert errs[-1] < 0.05   # the default step is within 0.05 K of a 16x smaller one


def test_grid_convergence_of_the_thermocouple():
    """Refining every cell count by 2 and 4: the thermocouple converges monotonically."""
    duty = case1(10300, 77)
    values = [simulate(preset("paper_a"), duty, truth_mu, refine=k, dt=0.05)
              .series["temperature"][-1] for k in (1, 2, 4)]
    d1, d2 = abs(values[1] - values[0]), abs(values[2] - values[1])
    order = np.log2(d1 / d2)
    # observed order about 1 (0.33 K, then 0.16 K); the default grid is within 0.5 K of the
    # grid limit on a 39 K rise
    assert d2 < d1 and order > 0.8
    assert d2 < 0.01 * (values[2] - 77.0)


def test_implicit_agrees_with_the_thesis_explicit_scheme():
    cfg = preset("paper_a", grid={"nr": 10, "nz": {"separator": 3, "lining": 2, "core": 2},
                                  "dt": 0.1})
    duty = case1(15000, 80)
    imp = simulate(cfg, duty, truth_mu, dt=0.02)
    exp = simulate(cfg, duty, truth_mu, scheme="explicit")
    t = exp.time
    diff = np.interp(t, imp.time, imp.series["temperature"]) - exp.series["temperature"]
    assert np.max(np.abs(diff)) < 0.05


def test_invalid_configurations_name_the_field():
    raw = copy.deepcopy(PRESETS["paper_a"])
    raw["geometry"]["thickness"]["lining"] = -1e-3
    with pytest.raises(InputError, match="'geometry.thickness.lining' must be positive"):
        from_dict(raw)
    raw = copy.deepcopy(PRESETS["paper_a"])
    raw["geometry"]["r_in"] = 0.06
    with pytest.raises(InputError, match="'geometry.r_in' .* must be smaller than"):
        from_dict(raw)
    raw = copy.deepcopy(PRESETS["paper_a"])
    raw["effects"] = {"warp_drive": {}}
    with pytest.raises(InputError, match="unknown effect 'warp_drive'"):
        from_dict(raw)
    with pytest.raises(InputError, match="unknown preset 'paper_z'; presets: rig, paper_a"):
        preset("paper_z")


def test_net_area_gives_the_thesis_pressure():
    cfg = preset("paper_a")
    assert 10300 / cfg.net_area == pytest.approx(3.9e6, rel=0.001)
    assert 0.4 < cfg.net_fraction < 0.55


def test_duty_cycles():
    d = case2(15000, 80)
    rpm = 2 * np.pi / 60
    assert d.duration == 30.0
    slip, force = d.at(np.array([2.0, 10.0, 16.0, 22.0, 29.0]))
    np.testing.assert_allclose(slip / rpm, [1.0, 50.5, 100.0, 100 - 99 * 5 / 10, 1.0])
    assert np.all(force == 15000)
    with pytest.raises(InputError, match="time must be strictly increasing"):
        DutyCycle(np.array([0.0, 0.0]), np.zeros(2), np.zeros(2), 20.0)


def test_fields_at_the_start_and_later_are_all_kept():
    r = simulate(preset("paper_a"), case1(10300, 77), truth_mu, field_times=(0.0, 3.0, 6.0))
    assert sorted(r.fields) == pytest.approx([0.0, 3.0, 6.0])
    assert np.all(r.fields[0.0] == 77.0) and r.fields[6.0].max() > r.fields[3.0].max()


def test_an_ambient_of_zero_degrees_is_honoured():
    """T_amb = 0 degC is a temperature, not "unset" (the first round took it for the start
    temperature): faces losing heat to 0 degC leave the discs cooler than to the start
    temperature."""
    cfg = preset("paper_e")
    duty = case1(15000, 60)
    to_start = simulate(cfg, duty, truth_mu).series["temperature"][-1]
    cold = cfg.with_effects({**cfg.effects, "axial_heat_loss": {"alpha_z": 2500.0, "T_amb": 0.0}})
    assert simulate(cold, duty, truth_mu).series["temperature"][-1] < to_start - 1.0
