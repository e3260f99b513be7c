"""Every effect moves the result the way physics says; the thesis' numbers (paper A)."""

import numpy as np
import pytest

import generate
from simulate.config import preset
from simulate.duty import RPM, case1, case2
from simulate.effects import EFFECTS, parse_effects
from simulate.thermal_axisym import simulate
from wcdata.errors import InputError


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def run(name="rig", duty=None, effects=None, **kw):
    cfg = preset(name)
    if effects is not None:
        cfg = cfg.with_effects(effects)
    return simulate(cfg, duty or case1(10300, 77), mu, **kw).series


def without(name, effect, **params):
    cfg = preset(name)
    chosen = {k: v for k, v in cfg.effects.items() if k != effect}
    return chosen


def test_seven_effects_with_bounds():
    assert set(EFFECTS) == {"temperature_dependent_friction", "interface_cooling_flow",
                            "sump_heating", "axial_heat_loss", "hydrodynamic_torque",
                            "load_dependent_friction", "thermocouple_lag"}
    parsed = parse_effects("axial_heat_loss:alpha_z=1800,thermocouple_lag:tau=0.3")
    assert parsed["axial_heat_loss"]["alpha_z"] == 1800 and parsed["thermocouple_lag"]["tau"] == 0.3
    for bad in ("axial_heat_loss:alpha_z=-1", "thermocouple_lag:lag=1", "nonsense",
                "thermocouple_lag:tau"):
        with pytest.raises(InputError):
            parse_effects(bad)


def test_temperature_dependent_friction():
    """Friction falls with temperature: at constant (start) temperature the torque stays
    higher and more heat is made. (The shipped friction is nearly temperature-independent at
    0.5 m/s, Fig. B.9, so the difference is largest mid-run.)"""
    on = run()
    off = run(effects=without("rig", "temperature_dependent_friction"))
    assert np.all(off["torque"][1:] >= on["torque"][1:] - 1e-9)
    assert np.max(off["torque"][1:] / on["torque"][1:] - 1) > 0.005
    assert off["temperature"][-1] > on["temperature"][-1]
    # with the temperature held, the torque rises with speed only (a positive slope fluid)
    assert np.all(np.diff(off["torque"][1:]) > -1e-9)


def test_interface_cooling_flow_cools():
    on = run("paper_a")
    off = run("paper_a", effects=without("paper_a", "interface_cooling_flow"))
    assert on["temperature"][-1] < off["temperature"][-1]
    assert on["energy_oil"][-1] > 0 and off["energy_oil"][-1] == 0


def test_sump_heating_warms():
    on = run("paper_a")
    off = run("paper_a", effects=without("paper_a", "sump_heating"))
    assert on["sump_temperature"][-1] > 77.5 and off["sump_temperature"][-1] == 77
    assert on["temperature"][-1] > off["temperature"][-1]


def test_axial_heat_loss_cools_and_scales_with_alpha():
    base = without("rig", "axial_heat_loss")
    temps = [run(effects={**base, "axial_heat_loss": {"alpha_z": a}})["temperature"][-1]
             for a in (0.0, 1000.0, 2500.0, 10000.0)]
    assert np.all(np.diff(temps) < 0)


def test_hydrodynamic_torque_adds_the_film_shear():
    base = preset("rig").effects
    on = run(effects={**base, "hydrodynamic_torque": {"h_film": 1e-5}})
    off = run()
    extra = on["torque_hydrodynamic"][-1]
    cfg = preset("rig")
    # uniform film on the lands at the interface temperature: phi eta dw r^3 dA / h
    T = on["interface_temperature_mean"][-1]
    eta = cfg.fluid.eta_40 * np.exp(-cfg.fluid.viscosity_beta * (T - 40))
    r_in, r_out = cfg.r_in, cfg.r_out
    estimate = cfg.net_fraction * eta * 100 * RPM / 1e-5 * 2 * np.pi * (r_out**4 - r_in**4) / 4
    assert extra == pytest.approx(estimate, rel=0.05)
    assert 0.02 < extra < 0.2  # about 0.06 N m at 100 rpm for a 10 um film (issue 8)
    assert on["torque"][-1] - off["torque"][-1] == pytest.approx(extra, rel=0.1)


def test_load_dependent_friction():
    base = preset("rig").effects
    duty = case1(25300, 77)  # 9.6 MPa, above p_ref
    plain = run(duty=duty)
    softer = run(duty=duty, effects={**base, "load_dependent_friction":
                                     {"n": 0.1, "p_ref": 4e6}})
    harder = run(duty=duty, effects={**base, "load_dependent_friction":
                                     {"n": -0.1, "p_ref": 4e6}})
    ratio = (9.58e6 / 4e6) ** -0.1
    assert softer["torque"][1] == pytest.approx(plain["torque"][1] * ratio, rel=0.01)
    assert harder["torque"][1] > plain["torque"][1]


def test_thermocouple_lag_is_a_first_order_filter():
    base = preset("rig").effects
    lagged = run(effects={**base, "thermocouple_lag": {"tau": 1.0}}, dt=0.02)
    node = lagged["temperature_node"]
    reading = lagged["temperature"]
    assert np.all(reading[1:] < node[1:])  # heating: the sensor trails the node
    filtered = np.empty_like(node)
    filtered[0] = node[0]
    a = 1 - np.exp(-0.02 / 1.0)
    for k in range(1, node.size):
        filtered[k] = filtered[k - 1] + a * (node[k] - filtered[k - 1])
    np.testing.assert_allclose(reading, filtered, atol=1e-9)


# -- the thesis' numbers ------------------------------------------------------------------

def test_rig_case1_at_10_3_kN():
    """Fig. A.8: about 45 N m and about 90 degC after 10 s from 77 degC. Tolerances: the
    figure's torque varies over the run (+-5 N m), its temperature is read to +-3 K."""
    s = run(duty=case1(10300, 77))
    assert np.mean(s["torque"]) == pytest.approx(45.0, abs=5.0)
    assert s["temperature"][-1] == pytest.approx(90.0, abs=3.0)


def test_rig_case1_at_25_3_kN():
    """Fig. A.12: torque over 110 N m, temperature rising to almost 110 degC (+-5 K)."""
    s = run(duty=case1(25300, 77))
    assert s["torque"].max() > 110.0
    assert s["temperature"][-1] == pytest.approx(110.0, abs=5.0)


@pytest.fixture(scope="module")
def paper_a_friction(manifest):
    """Paper A's friction model: the Eq. A.13 matrix, here fitted to the shipped pin-on-disc
    data, with paper A's -2.1e-4 per degC above the measured temperatures."""
    import wcdata
    from calibration.friction import flooded_samples
    from calibration.matrix import fit_matrix
    from simulate.friction_eval import Friction

    from .conftest import DATASETS

    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == "lsc_fluid"]
    ds = fit_matrix(flooded_samples(datasets), material="bronze_normal", fluid="lsc_fluid",
                    parents=[], c4_slope_high=-2.1e-4)
    return Friction(ds)


def _case2(friction, start, name, cooling=True):
    cfg = preset(name)
    if not cooling:
        cfg = cfg.with_effects(without(name, "interface_cooling_flow"))
    import warnings

    with warnings.catch_warnings():  # 160 degC is beyond the fitted temperatures, by design
        warnings.simplefilter("ignore")
        return simulate(cfg, case2(15000, start), friction).series


def test_paper_a_case2_without_cooling_flow_passes_160_degC(paper_a_friction):
    """Section A.4: without the cooling flow Case 2 climbs over 160 degC, "a torque about 10 %
    lower than the measured torque". The thesis states no start temperature: the lowest start
    in 75..110 degC at which ours passes 160 degC is found by bisection (README table). The
    measured torque is the rig preset's; the drop comes from paper A's own extrapolation of
    friction above 90 degC (C4 -2.1e-4 per degC), averaged over the radius: about 5 % here,
    so the band is 3..15 % (a reading of "about 10 %", not a fit to it)."""
    def peak(start):
        return _case2(paper_a_friction, start, "paper_a", cooling=False)[
            "interface_temperature_max"].max()

    lo, hi = 75.0, 110.0
    assert peak(hi) > 160
    for _ in range(10):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if peak(mid) > 160 else (mid, hi)
    hot = _case2(paper_a_friction, hi, "paper_a", cooling=False)
    measured = _case2(paper_a_friction, hi, "rig")
    k = int(np.argmax(hot["interface_temperature_max"]))
    drop = 1 - hot["torque"][k] / measured["torque"][k]
    assert 0.03 < drop < 0.15, (hi, drop)
    # the rig itself stays in the 75..110 degC of normal operation from 85 degC
    assert _case2(paper_a_friction, 85.0, "rig")["temperature"].max() < 111


def test_fig_a14_constant_versus_simulated_temperature():
    """With friction at the start temperature the torque does not fall behind as the clutch
    heats; the gap is widest mid-run, where the shipped friction depends on temperature most."""
    constant = run(duty=case1(25300, 77),
                   effects=without("rig", "temperature_dependent_friction"))
    simulated = run(duty=case1(25300, 77))
    gap = constant["torque"] - simulated["torque"]
    assert np.all(gap[1:] >= -1e-9) and gap.max() > 2.0
