"""Every effect moves the result the way physics says; the thesis' numbers (paper A)."""

import numpy as np
import pytest

import generate
from wetclutch.simulate._clutch import preset
from wetclutch.simulate._duty import RPM, case1, case2
from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate
from wetclutch.simulate.thermal.effects import EFFECTS, parse_effects
from wetclutch.wcdata._errors import InputError
from wetclutch.workflows import _thesis as thesis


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


def test_eight_effects_with_bounds():
    from wetclutch.simulate.thermal.effects._registry import SOURCES

    # the built-ins (other tests register effects of their own in this process)
    assert {e for e in EFFECTS if SOURCES[e] == "builtin"} == {
                            "temperature_dependent_friction", "interface_cooling_flow",
                            "sump_heating", "axial_heat_loss", "hydrodynamic_torque",
                            "load_dependent_friction", "thermocouple_lag",
                            "interface_contact_conductance"}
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
    # the film's heat (about 0.4 W) hardly moves the boundary torque: the rest is the film's
    assert on["torque"][-1] - off["torque"][-1] == pytest.approx(extra, rel=0.01)


def test_load_dependent_friction():
    base = preset("rig").effects
    duty = case1(25300, 77)  # 9.6 MPa, above p_ref
    plain = run(duty=duty)
    softer = run(duty=duty, effects={**base, "load_dependent_friction":
                                     {"n": 0.1, "p_ref": 4e6}})
    harder = run(duty=duty, effects={**base, "load_dependent_friction":
                                     {"n": -0.1, "p_ref": 4e6}})
    ratio = (9.58e6 / 4e6) ** -0.1
    # at the first step the temperatures differ by one step's heat only
    assert softer["torque"][1] == pytest.approx(plain["torque"][1] * ratio, rel=1e-3)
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

def _within(key, value):
    low, high = thesis.limits(thesis.quoted(key))
    return low <= value <= high, (low, high, value)


def test_rig_case1_at_10_3_kN():
    """Fig. A.8: "about 45 Nm", "about 90 degC in the warmest parts" after 10 s from 77 degC
    (limits: workflows/_thesis.py). Not independent: the shipped lsc_fluid truth was chosen
    for 45 N m and the rig preset for Case 1's temperatures (datasets/README.md); the
    independent torque check is Table A.2's friction (tests/test_thesis_numbers.py)."""
    s = run(duty=case1(10300, 77))
    ok, why = _within("a_case1_torque_10kN", np.mean(s["torque"]))
    assert ok, why
    ok, why = _within("a_case1_tmax_10kN", s["interface_temperature_max"][-1])
    assert ok, why


def test_rig_case1_at_25_3_kN_torque():
    """Fig. A.12: the torque is "over 110 Nm" (lsc_fluid truth: not independent)."""
    ok, why = _within("a_case1_torque_25kN", run(duty=case1(25300, 77))["torque"].max())
    assert ok, why


@pytest.mark.xfail(strict=True, reason="thesis: the temperature rises to 'almost 110 degC' "
                                       "(105..110); ours 112.7 degC at the thermocouple")
def test_rig_case1_at_25_3_kN_temperature(ledger):
    T = run(duty=case1(25300, 77))["temperature"][-1]
    ledger("rig_lsc_temperature_25kN", f"thermocouple {T:.1f} degC (limit 105 to 110: "
           "**misses**, strict xfail)")
    ok, why = _within("a_case1_temperature_25kN", T)
    assert ok, why


@pytest.fixture(scope="module")
def paper_a_friction():
    """Paper A's own friction model: Table A.2's 70 degC row, C4 falling 2.1e-4 per degC above
    90 degC (``wetclutch.workflows._thesis.table_a2_friction``): nothing of our generator in it."""
    from wetclutch.simulate._friction import Friction

    return Friction(thesis.table_a2_friction())


def _case2(friction, start, name, cooling=True):
    cfg = preset(name)
    if not cooling:
        cfg = cfg.with_effects(without(name, "interface_cooling_flow"))
    import warnings

    with warnings.catch_warnings():  # 160 degC is beyond the fitted temperatures, by design
        warnings.simplefilter("ignore")
        return simulate(cfg, case2(15000, start), friction).series


@pytest.fixture(scope="module")
def uncooled(paper_a_friction):
    """Section A.4's case: Case 2 at 5.7 MPa (15 kN) without the cooling flow, from the lowest
    start in the "about 75 to 110 degC" of normal operation at which ours passes 160 degC (the
    thesis states no start temperature), beside the rig preset from the same start."""
    def peak(start):
        return _case2(paper_a_friction, start, "paper_a", cooling=False)[
            "interface_temperature_max"].max()

    lo, hi = 75.0, 110.0
    for _ in range(10):   # bisection: finds the start, asserts nothing
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if peak(mid) > 160 else (mid, hi)
    return (hi, _case2(paper_a_friction, hi, "paper_a", cooling=False),
            _case2(paper_a_friction, hi, "rig"), peak(110.0))


def test_paper_a_case2_without_cooling_flow_passes_160_degC(uncooled, ledger):
    """Section A.4: without the cooling flow Case 2 climbs "over 160 degC": from the top of
    normal operation (110 degC) ours must pass it."""
    start, _, _, peak_110 = uncooled
    ledger("paper_a_uncooled_160", f"interface {peak_110:.1f} degC from 110 degC; passes 160 "
           f"from a start of {start:.1f} degC", peak=peak_110, start=start)
    ok, why = _within("a_case2_uncooled_temperature", peak_110)
    assert ok, why


@pytest.mark.xfail(strict=True, reason="thesis: a torque 'about 10 % lower' than the measured "
                                       "(9..11 %); ours 5.1 % (paper A's C4 slope of -2.1e-4 "
                                       "per degC, averaged over the radius)")
def test_paper_a_uncooled_torque_is_about_10_percent_lower(uncooled, ledger):
    _, hot, measured, _ = uncooled
    k = int(np.argmax(hot["interface_temperature_max"]))
    drop = 100 * (hot["torque"][k] / measured["torque"][k] - 1)
    ledger("paper_a_uncooled_torque", f"{drop:.1f} % at the peak (limit -11 to -9 %: **misses**,"
           " strict xfail)", drop=drop)
    ok, why = _within("a_case2_uncooled_torque", drop)
    assert ok, why


def test_the_rig_stays_in_normal_operation_from_85_degC(paper_a_friction):
    """Figs. A.8-A.13: "temperatures during the tests between about 75°C to 110°C", i.e.
    70..115 degC with the ledger's reading of "about" (workflows/_thesis.py)."""
    T = _case2(paper_a_friction, 85.0, "rig")["temperature"]
    low, high = thesis.limits({"value": 75.0, "relation": "about", "unit": "degC"})[0], \
        thesis.limits({"value": 110.0, "relation": "about", "unit": "degC"})[1]
    assert low <= T.min() and T.max() <= high


def test_fig_a14_constant_versus_simulated_temperature():
    """With friction at the start temperature the torque does not fall behind as the clutch
    heats; the gap is widest mid-run, where the shipped friction depends on temperature most."""
    constant = run(duty=case1(25300, 77),
                   effects=without("rig", "temperature_dependent_friction"))
    simulated = run(duty=case1(25300, 77))
    gap = constant["torque"] - simulated["torque"]
    assert np.all(gap[1:] >= -1e-9)
    # docs/physics.md: "gap up to 2-3 N m mid-run; small at 100 rpm"
    t = np.linspace(0, 10, gap.size)   # Case 1: 10 s at the preset's uniform step
    assert 2.0 <= gap.max() <= 3.0 and 3.0 < t[np.argmax(gap)] < 8.0
    assert gap[-1] < 0.5 * gap.max()
