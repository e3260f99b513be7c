"""The 3-D sector model (paper E): reduction to the axisymmetric model, energy account, the
paper E checks (Table E.1, 10 and 20 kN, 0 -> 100 rpm in 10 s), the comparison with the
axisymmetric model, grid refinement, and the command line."""

import copy

import numpy as np
import pytest
import xarray as xr

from wetclutch.simulate._clutch import from_dict, preset
from wetclutch.simulate._duty import RPM, DutyCycle
from wetclutch.simulate._friction import Friction
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.thermal import _axisym as thermal_axisym
from wetclutch.simulate.thermal import _sector as thermal_sector3d
from wetclutch.workflows import _thesis as thesis

from .conftest import roundoff

# Paper E states no start temperature (Table E.1 gives the oil's properties at 40 degC, a
# reference, not a start): a chosen constant (docs/ledger.py CHOSEN), below Fig. E.6's core of
# about 35 degC after 4 s. Fig. E.6's absolute temperatures are therefore compared at a start
# of their own (``start_for_41``), not at this one.
PAPER_E_START = 30.0


def paper_e_duty(force, start=PAPER_E_START, seconds=10.0):
    """Table E.1's test: 0 -> 100 rpm in 10 s at constant force, from ``start`` [degC]."""
    return DutyCycle(np.array([0.0, seconds]), np.array([0.0, 100.0 * seconds / 10]) * RPM,
                     np.full(2, force), start, "paper_e")


@pytest.fixture(scope="module")
def mu(pooled_fit_file):
    return Friction(xr.load_dataset(pooled_fit_file))


@pytest.fixture(scope="module")
def runs(mu, bronze):
    """The paper E cases with and without the film, with a contact conductance between the
    surfaces (two interface temperatures), and the axisymmetric model beside them."""
    ff = FlowFactors(bronze)
    out = {}
    for force in (10e3, 20e3):
        cfg = preset("paper_e")
        film = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
        two = cfg.with_effects({**cfg.effects, "interface_contact_conductance": {"h_c": 5e3}})
        duty = paper_e_duty(force)
        out[force] = {
            "contact": thermal_sector3d.simulate_sector(cfg, duty, mu, field_times=(4.0,)),
            "film": thermal_sector3d.simulate_sector(film, duty, mu, flow_factors=ff),
            "two_temperatures": thermal_sector3d.simulate_sector(two, duty, mu),
            "axisym": thermal_axisym.simulate_axisym(cfg, duty, mu)}
    return out


def ungrooved(name="paper_e"):
    """The preset with pads over the whole annulus (net area = annulus)."""
    cfg = preset(name)
    raw = copy.deepcopy(cfg.raw)
    raw["geometry"]["net_area"] = cfg.annulus_area
    return from_dict(raw, name=f"{name}_ungrooved")


@pytest.mark.parametrize("force", [10e3, 20e3])
def test_without_grooves_it_is_the_axisymmetric_model(mu, force, ledger):
    cfg = ungrooved()
    duty = paper_e_duty(force)
    r3 = thermal_sector3d.simulate_sector(cfg, duty, mu, grooves=False, field_times=(5.0,))
    r2 = thermal_axisym.simulate_axisym(cfg, duty, mu, field_times=(5.0,))
    for key in ("torque", "temperature", "interface_temperature_mean", "energy_generated",
                "energy_absorbed", "energy_boundary"):
        np.testing.assert_allclose(r3.series[key], r2.series[key], rtol=1e-9, atol=1e-9,
                                   err_msg=key)
    # theta-uniform input stays theta-uniform
    disc = r3.disc_fields[5.0]
    assert np.ptp(disc, axis=2).max() < 1e-9
    np.testing.assert_allclose(r3.fields[5.0], r2.fields[5.0], rtol=1e-10)
    diff = np.max(np.abs(r3.series["temperature"] - r2.series["temperature"]))
    ledger("sector_is_axisym", f"thermocouple difference {roundoff(diff, 1e-10)} K (limit 1e-9 "
           "relative), theta-uniform to 1e-9 K")


@pytest.mark.parametrize("force", [10e3, 20e3])
def test_energy_account_closes(runs, force):
    """BDF2's discrete conservation (E_k the stored heat after step k, the first step backward
    Euler): generated - oil - boundary = E_N + (E_N - E_(N-1)) / 2 - E_1 / 2 to the linear
    solves' precision (derived in ``tests/test_thermal_axisym.py``, ``bdf2_stored``); the raw
    account's 0.3 % is BDF2's lag in the stored heat (next test). A contact conductance
    between the surfaces keeps it: the pad heat enters the cells whole and the contact's
    coupling is symmetric."""
    for name in ("contact", "film", "two_temperatures"):
        s = runs[force][name].series
        E = s["energy_absorbed"]
        net = s["energy_generated"][-1] - s["energy_oil"][-1] - s["energy_boundary"][-1]
        assert net == pytest.approx(E[-1] + 0.5 * (E[-1] - E[-2]) - 0.5 * E[1], rel=1e-9), name
        # (generated = sum of torque x slip x dt is an identity of the solver loop, not a
        # check: both are summed from the same step values)


def test_energy_error_is_the_time_step_s(mu):
    """The 0.3 % left in the account is BDF2's lag in the stored energy: halving the step
    halves it."""
    cfg = preset("paper_e")
    errors = []
    for dt in (0.2, 0.1, 0.05):
        s = thermal_sector3d.simulate_sector(cfg, paper_e_duty(20e3), mu, dt=dt).series
        errors.append(abs(s["energy_absorbed"][-1] + s["energy_oil"][-1]
                          + s["energy_boundary"][-1] - s["energy_generated"][-1])
                      / s["energy_generated"][-1])
    assert errors[0] / errors[1] == pytest.approx(2, rel=0.15)
    assert errors[1] / errors[2] == pytest.approx(2, rel=0.15)


def test_hydrodynamic_torque_below_three_percent(runs, ledger):
    """Section E.3: under 3 % of the total at 100 rpm and 10 kN, and "less significant for
    simulations with higher axial loads": the 20 kN share below the 10 kN share."""
    shares = {}
    for force in (10e3, 20e3):
        s = runs[force]["film"].series
        shares[force] = s["torque_hydrodynamic"][-1] / s["torque"][-1]
        assert 0 < shares[force] < 0.03, force
        assert np.allclose(s["torque"], s["torque_boundary"] + s["torque_hydrodynamic"])
        assert np.all(s["separation"] > 0)
    ledger("paper_e_hydrodynamic_share", f"{100 * shares[10e3]:.2f} % at 10 kN, "
           f"{100 * shares[20e3]:.2f} % at 20 kN (limit 3 %, and less at 20 kN)")
    assert shares[20e3] < shares[10e3]


def at_four_seconds(run):
    return int(np.searchsorted(run.time, 4.0))


@pytest.mark.parametrize("name", ["contact", "film"])
def test_pads_run_hotter_than_the_core_after_four_seconds(runs, name):
    """Fig. E.6 / Fig. 8.7 (20 kN, 4 s): the pads hotter than the core, the grooves cooler
    than the pads (true from any start; the absolute 35 and 41 degC are the next tests')."""
    r = runs[20e3][name]
    s, i = r.series, at_four_seconds(r)
    assert s["pad_temperature_mean"][i] > s["core_temperature_mean"][i]
    if name == "contact":
        surface = r.disc_fields[4.0][0]
        pads = r.sector.pad
        assert surface[pads].mean() > surface[~pads].mean()   # grooves cooler than the pads


# the start's root is wanted far below the 5 K of the thesis' "about" (workflows/_thesis.py)
START_TOLERANCE = 0.01   # K


@pytest.fixture(scope="module")
def start_for_41(mu, bronze):
    """The start [degC] from which the hottest pad (the film's full paper E model) passes
    41 degC after 4 s at 20 kN, and that run's series. The hottest pad rises with the start
    at a slope near 1 (a warmer start lowers the friction a little), so the secant converges
    in a few 4-s runs."""
    cfg = preset("paper_e")
    film = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
    ff = FlowFactors(bronze)

    def run(start):
        return thermal_sector3d.simulate_sector(film, paper_e_duty(20e3, start, 4.0), mu,
                                                flow_factors=ff).series

    def excess(s):
        return s["pad_temperature_max"][-1] - 41.0

    a, b = PAPER_E_START, PAPER_E_START + 5.0
    fa, sb = excess(run(a)), run(b)
    for _ in range(8):   # the secant: finds the start, asserts nothing
        fb = excess(sb)
        if abs(fb) < START_TOLERANCE:
            break
        a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
        sb = run(b)
    return b, sb


def test_the_contact_region_passes_41_degrees_from_a_start_the_thesis_does_not_state(
        runs, start_for_41, ledger):
    """Fig. 8.7 (E.6), 20 kN after 4 s: "the highest temperature in the contact region is
    above 41 degC". Paper E states no start, so this is no check of ours: the ledger states the
    start from which ours passes it, and what it gives from the chosen start."""
    start, s = start_for_41
    chosen = runs[20e3]["film"].series["pad_temperature_max"][at_four_seconds(runs[20e3]["film"])]
    ledger("paper_e_contact_41", f"unsupported (no start stated): hottest pad {chosen:.1f} degC "
           f"from the chosen {PAPER_E_START:.0f} degC; passes 41 from a start of {start:.1f} "
           "degC", start=start, chosen=chosen)
    assert s["pad_temperature_max"][-1] == pytest.approx(41.0, abs=START_TOLERANCE)
    # the text says ours misses 41 from the chosen start
    assert chosen < 41.0


def test_the_core_is_about_35_degrees_where_the_contact_passes_41(start_for_41, ledger):
    """Fig. 8.7 (E.6), 20 kN after 4 s: the core "around 35 degC" with the contact "above
    41 degC". With no start stated, the two hold together from some start if and only if, at
    the lowest start from which the contact passes 41, the core is not above 'about 35' (at
    most 40 degC, the thesis' words as ``workflows/_thesis.py`` reads them): a higher start
    warms both. Equivalently the hottest pad exceeds the core by more than 1 K, a figure no
    start decides."""
    start, s = start_for_41
    core = s["core_temperature_mean"][-1]
    high = thesis.limits(thesis.quoted("ch8_fig8_7_core_temperature"))[1]
    ledger("paper_e_core_35", f"core {core:.1f} degC where the hottest pad passes 41 (from "
           f"{start:.1f} degC; limit at most {high:.0f}), pads {s['pad_temperature_mean'][-1]:.1f}"
           " degC", core=core, start=start)
    assert core <= high


def test_against_the_axisymmetric_model(runs):
    """Same inputs: the torque agrees (friction hardly depends on temperature here), the heat
    generated agrees, the pads run hotter than the smeared interface (the same heat on half
    the area), and the separator is warmer (the oil grooves insulate the lining, so more of
    the heat stays in the separator where the thermocouple is)."""
    for force in (10e3, 20e3):
        s3, s2 = runs[force]["contact"].series, runs[force]["axisym"].series
        assert s3["torque"][-1] == pytest.approx(s2["torque"][-1], rel=0.01)
        assert s3["energy_generated"][-1] == pytest.approx(s2["energy_generated"][-1], rel=0.01)
        assert s3["pad_temperature_mean"][-1] > s2["interface_temperature_mean"][-1]
        assert s3["temperature"][-1] > s2["temperature"][-1]
        share3 = s3["energy_absorbed"][-1] / s3["energy_generated"][-1]
        assert 0.2 < share3 < 0.6
        # the oil film between pad and separator insulates: with E.15/E.16 sending 75 % of
        # the friction heat to the separator, the separator warms and the core stays cooler
        sf = runs[force]["film"].series
        assert sf["temperature"][-1] > s3["temperature"][-1]
        assert sf["core_temperature_mean"][-1] < s3["core_temperature_mean"][-1]


def test_grid_refinement_changes_little(mu):
    """2, 4 (the default) and 8 cells across a pad: pad and thermocouple temperatures after
    4 s at 20 kN (an 8 K rise) move by less than 0.15 K."""
    cfg = preset("paper_e")
    duty = paper_e_duty(20e3, seconds=4.0)
    ends = np.array([[r.series[k][-1] for k in ("pad_temperature_mean", "temperature")]
                     for r in (thermal_sector3d.simulate_sector(cfg, duty, mu, pad_cells_r=n,
                                                         pad_cells_theta=n + 2)
                               for n in (2, 4, 8))])
    assert np.abs(np.diff(ends, axis=0)).max() < 0.15


def test_sector_model_from_the_command_line(tmp_path, cli, pooled_fit_file):
    code, out, err = cli("simulate", "--model", "sector3d", "--preset", "paper_e",
                         "--friction", pooled_fit_file, "--duty", "case1", "--force", "10e3",
                         "--start-temperature", "40", "--fields", "5", "--plot",
                         tmp_path / "s.png", "--out", tmp_path / "s.nc")
    assert code == 0, err
    assert "sector model: pads up to" in out
    ds = xr.load_dataset(tmp_path / "s.nc")
    assert ds.attrs["model"] == "sector3d"
    for name in ("torque", "temperature", "pad_temperature_mean", "groove_temperature_mean",
                 "core_temperature_mean", "disc_temperature_field", "temperature_field"):
        assert name in ds and ds[name].attrs["units"], name
    assert (tmp_path / "s.png").stat().st_size > 20_000
    with pytest.raises(SystemExit) as exc:  # argparse: not one of the models
        cli("simulate", "--model", "sector2d", "--friction", pooled_fit_file, "--duty", "case1",
            "--force", "10e3", "--start-temperature", "40", "--out", tmp_path / "x.nc")
    assert exc.value.code == 2
    assert not (tmp_path / "x.nc").exists()


def test_a_groove_table_that_cannot_fit_is_refused():
    from wetclutch.wcdata._errors import InputError

    raw = copy.deepcopy(preset("paper_e").raw)
    raw["grooves"] = {"width": 2.5e-3}
    with pytest.raises(InputError, match="net contact fraction"):
        from_dict(raw)
    raw["grooves"] = {"pads": 3}
    with pytest.raises(InputError, match="grooves.pads"):
        from_dict(raw)


def test_the_gap_workflow_compares_the_models(manifest, mu):
    """The shipped paper E traces were made by the sector model (with the rig's sensors,
    datasets/README.md): the sector model must leave the smaller gap on them."""
    import wetclutch.wcdata
    from wetclutch.workflows.gap._close import Model, gap_of, prepare

    from .conftest import DATASETS

    traces = prepare([wetclutch.wcdata.read("rig_trace", DATASETS / e["path"]) for e in manifest
                      if e["kind"] == "rig_trace" and "paper_e" in e["path"]])
    cfg = preset("paper_e")
    gaps = {name: gap_of(Model(cfg, dict(cfg.effects), mu, model=name), traces)[0]
            for name in ("axisym", "sector3d")}
    assert 0 < gaps["sector3d"] < gaps["axisym"]


def test_the_steps_solve_the_models_own_semi_discretisation():
    """``SectorModel.rhs`` and ``jacobian`` are the ODE the steps integrate: with a friction
    that does not depend on temperature, rhs is affine in T but for the groove oil's viscosity,
    which the steps and the Jacobian both take at the temperatures the step starts from, so
    each step satisfies its BDF2 equation exactly,

        (coef T_s - hist) / dt = rhs(t_s, T_s-1) + J(t_s, T_s-1) (T_s - T_s-1),

    backward Euler first (coef 1, hist T_0). The first step is solved by relaxed sweeps on the
    BDF2 factorisation, the later ones by one solve on it with the groove flow's Woodbury
    update: both must meet it to their tolerance, ``SOLVE_TOL`` [K] times the largest rate of
    the equation (|J| + coef / dt, s-1). The Jacobian itself is the central difference of rhs
    in a direction that leaves the groove oil's mean temperature where it is."""

    def mu(v, T, p):
        return np.full(np.shape(v), 0.1)

    cfg, duty, dt = preset("paper_e"), paper_e_duty(20e3), 0.1
    times = (dt, 2 * dt, 3 * dt)
    r = thermal_sector3d.simulate_sector(cfg, duty, mu, dt=dt, field_times=times)
    model = thermal_sector3d.SectorModel(cfg, cfg.pattern, dt=dt, pad_cells_r=4,
                                         pad_cells_theta=6, theta_cells=4)
    model.prepare_run(duty, mu)
    idx_sd, idx_fd = model.sys.idx_sd, model.sys.idx_fd
    T = [np.full(model.n, duty.start_temperature)]
    for t in times:
        Ts = np.empty(model.n)
        Ts[idx_sd], Ts[idx_fd] = r.fields[t][:idx_sd.shape[0]], r.disc_fields[t]
        T.append(Ts)
    for s, t in enumerate(times, start=1):
        coef, hist = (1.0, T[0]) if s == 1 else (1.5, 2 * T[s - 1] - 0.5 * T[s - 2])
        J = model.jacobian(t, T[s - 1])
        lhs = (coef * T[s] - hist) / dt
        rhs = model.rhs(t, T[s - 1]) + J @ (T[s] - T[s - 1])
        tol = thermal_sector3d.SOLVE_TOL * (abs(J).sum(axis=1).max() + coef / dt)
        assert np.abs(lhs - rhs).max() < tol, s
        assert np.abs(lhs).max() > 1e3 * tol, s    # the steps heat the discs
    dv = np.sin(np.arange(model.n))
    dv[model.sys.groove_cells.ravel()] = 0.0
    h, T1 = 1e-3, T[1]
    central = (model.rhs(0.2, T1 + h * dv) - model.rhs(0.2, T1 - h * dv)) / (2 * h)
    exact = model.jacobian(0.2, T1) @ dv
    np.testing.assert_allclose(central, exact, rtol=0, atol=1e-9 * np.abs(exact).max())
