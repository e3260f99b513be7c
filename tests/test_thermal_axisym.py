"""The axisymmetric solver: energy balance, analytic solutions, convergence, explicit scheme."""

import copy

import numpy as np
import pytest

import generate
from wetclutch.simulate._clutch import PRESETS, from_dict, preset
from wetclutch.simulate._duty import DutyCycle, case1, case2
from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate
from wetclutch.wcdata._errors import InputError

from .conftest import roundoff


def truth_mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def bdf2_stored(E):
    """The heat BDF2 accounts as stored after N steps, from the stored-heat series E_k = C.T_k
    - C.T_0 (``energy_absorbed``; E_0 = 0).

    BDF2 at a constant step solves (3 C T_k - 4 C T_(k-1) + C T_(k-2)) / (2 dt) = F_k, F_k the net
    heat flow into the solids (generated - oil - boundary) at step k, after one backward-Euler
    step C (T_1 - T_0) / dt = F_1. Write the BDF2 difference as (E_k - E_(k-1)) + ((E_k -
    E_(k-1)) - (E_(k-1) - E_(k-2))) / 2; summed over k = 2..N the first part telescopes to
    E_N - E_1, the second to ((E_N - E_(N-1)) - E_1) / 2; with the first step's E_1 = dt F_1:

        dt sum_k F_k = E_N + (E_N - E_(N-1)) / 2 - E_1 / 2.

    The ledger's fluxes (generated, oil, boundary, each accumulated from its own flux) against
    E, which comes from the temperature field, is a real check: a flux left out of the operator
    or counted twice in the ledger breaks it, to the precision of the linear solves.
    """
    return E[-1] + 0.5 * (E[-1] - E[-2]) - 0.5 * E[1]


@pytest.mark.parametrize("name, duty, extra", [
    ("paper_a", case1(10300, 77), {}), ("paper_a", case2(25300, 77), {}),
    ("paper_e", case1(20000, 40), {}),
    ("rig", case1(10300, 77), {"interface_contact_conductance": {"h_c": 5e3}})])
def test_energy_balance_from_separate_fluxes(name, duty, extra, ledger):
    """BDF2's discrete conservation (:func:`bdf2_stored`) to 1e-9 relative. The raw
    generated - (absorbed + oil + boundary) is BDF2's lag in the stored heat, first order in
    dt: 0.25 % on Case 1 at 0.1 s steps. With two interface temperatures (a contact
    conductance, on the rig preset's flow, sump and faces) the same: the heat enters the cells
    whole and the contact's coupling is symmetric."""
    cfg = preset(name)
    r = simulate(cfg.with_effects({**cfg.effects, **extra}), duty, truth_mu)
    s = r.series
    gen = s["energy_generated"][-1]
    net = gen - s["energy_oil"][-1] - s["energy_boundary"][-1]
    if name == "paper_a" and duty.name == "case1":
        raw = abs(net - s["energy_absorbed"][-1]) / gen
        ledger("energy_bdf2", roundoff(net / bdf2_stored(s["energy_absorbed"]) - 1, 1e-11)
               + " relative (Case 1, paper_a; limit 1e-9)")
        ledger("energy_raw", f"{100 * raw:.2f} % of the heat generated at dt = 0.1 s (BDF2's "
               "lag in the stored heat, first order in dt)", raw=raw)
        # the raw residual is bdf2_stored's lag term, to the discrete balance's 1e-9 of net
        E = s["energy_absorbed"]
        assert raw * gen == pytest.approx(abs(0.5 * (E[-1] - E[-2]) - 0.5 * E[1]),
                                          abs=1e-9 * abs(net))
    assert net == pytest.approx(bdf2_stored(s["energy_absorbed"]), rel=1e-9)
    # every term is there: the balance is not carried by one of them
    assert s["energy_absorbed"][-1] > 0 and s["energy_boundary"][-1] > 0
    # (generated = sum of torque x slip x dt is an identity of the solver loop, not a check:
    # both are summed from the same step values)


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


def test_slab_with_constant_interface_flux_matches_fourier_series(ledger):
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
        errors.append(abs(r.series["temperature_node"][-1] - exact[-1]))
    # finite volumes are second order in z: the error at the end halves twice per halving of
    # dz (an observed order within 10 % of 2). (The largest error over the run is at the first
    # steps, where the suddenly applied flux is not resolved by any of the grids.)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    ledger("slab_fourier", f"end error {errors[-1]:.1e} K on the finest grid; observed orders "
           + ", ".join(f"{o:.2f}" for o in orders) + " (limit 1.8)")
    assert np.all(orders > 1.8), (errors, orders)


def test_steady_radial_conduction_matches_the_analytic_profile(ledger):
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
    # second order in r (an observed order within 10 % of 2)
    ledger("radial_conduction", f"error {100 * errors[-1]:.3f} % of the rise; observed order "
           f"{np.log2(errors[0] / errors[1]):.2f} (limit 1.8)")
    assert np.log2(errors[0] / errors[1]) > 1.8, errors


@pytest.fixture(scope="module")
def time_step_errors():
    """Case 2 at 25.3 kN on paper_a's grid: the thermocouple's largest error at steps 0.4, 0.2
    and 0.1 s against a 16x smaller step, and the observed orders."""
    cfg = preset("paper_a")
    duty = case2(25300, 77)
    ref = simulate(cfg, duty, truth_mu, dt=0.1 / 16).series["temperature"]
    t_ref = np.linspace(0, 30, ref.size)
    errs = []
    for dt in (0.4, 0.2, 0.1):
        r = simulate(cfg, duty, truth_mu, dt=dt)
        errs.append(np.max(np.abs(np.interp(t_ref, r.time, r.series["temperature"]) - ref)))
    return np.array(errs), np.log2(np.array(errs[:-1]) / np.array(errs[1:]))


def test_time_step_convergence_beats_first_order(time_step_errors):
    """docs/physics.md and docs/departures.md: the default 0.1 s step is within 0.035 K of a 16x
    smaller one; the error falls faster than first order's (an observed order more than 10 %
    above 1) on each halving."""
    errs, orders = time_step_errors
    assert np.all(orders > 1.1), orders
    assert errs[-1] < 0.035


def test_time_step_convergence_is_second_order(time_step_errors, ledger):
    """Second order: an observed order within 10 % of 2 on each halving (the sump stepped by
    BDF2 with the solids, the rim at its extrapolated temperature)."""
    errs, orders = time_step_errors
    ledger("time_order", f"orders {orders[0]:.2f}, {orders[1]:.2f} (limit 1.8); "
           f"{errs[-1]:.4f} K at 0.1 s")
    assert np.all(orders > 1.8), orders
    assert errs[-1] < 0.035   # the docs' figure for the default step (previous test)


def test_grid_convergence_of_the_thermocouple():
    """Case 1 at 10.3 kN, every cell count refined 2x, 4x and 8x at one step: the error against
    the 8x grid falls with each refinement, and the default grid is within the 0.13 % of the
    temperature rise docs/physics.md states for it on Case 2."""
    duty = case1(10300, 77)
    values = np.array([simulate(preset("paper_a"), duty, truth_mu, refine=k, dt=0.05)
                       .series["temperature"][-1] for k in (1, 2, 4, 8)])
    errors = np.abs(values[:-1] - values[-1])
    assert errors[0] > errors[1] > errors[2], errors
    assert errors[0] < 0.0013 * (values[-1] - 77.0)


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
    with pytest.raises(InputError, match=r"'geometry.thickness.lining' = -0.001 is outside the "
                       r"plausible 1e-05..0.05 m \(a bare number is in m\)"):
        from_dict(raw)
    with pytest.raises(InputError, match="'geometry.thickness.lining' must be positive"):
        from_dict(raw, range_check=False)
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
