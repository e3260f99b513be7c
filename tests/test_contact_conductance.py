"""Two interface temperatures: the contact conductance h_c between the separator's and the
lining's surfaces (``interface_contact_conductance``) and the generic ``heat_split`` channel,
in both thermal models: the closed form of steady conduction through two slabs with a contact
resistance, the O(1 / h_c) approach to the one-temperature model, the energy account and the
command line. (Without the effect the code paths are the one-temperature model's, unchanged:
the golden results of ``tests/test_golden.py`` hold at their tolerances, 1e-10 relative.)"""

import copy
import json

import hidden
import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import generate
from wetclutch.simulate._clutch import PRESETS, from_dict, preset
from wetclutch.simulate._duty import RPM, DutyCycle, case1
from wetclutch.simulate.thermal import _core as core
from wetclutch.simulate.thermal._axisym import AxisymModel, make_grid, simulate_axisym
from wetclutch.simulate.thermal._sector import SectorModel, simulate_sector
from wetclutch.simulate.thermal._sector import make_grid as sector_grid
from wetclutch.simulate.thermal.effects import Effect, Param, discrepancy_effect, register
from wetclutch.wcdata import InputError

from .test_effect_plugins import FRICTION

CONTACT = "interface_contact_conductance"


def truth_mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def sector_mu(v, T, p):
    """A friction rising with temperature, so that the contact temperature feeds back."""
    return 0.1 + 5e-4 * (np.asarray(T) - 30.0) + 0 * np.asarray(v)


@pytest.fixture(scope="module")
def wide_contact():
    """The effect's hook with h_c beyond the built-in's upper bound (1e7), so that the
    approach to the one-temperature model can be followed over two decades where the
    conductances' expansion parameter is small (a plugin, registered in this process)."""
    return register(Effect("wide_contact", "contact conductance up to 1e10",
                           (Param("h_c", 1e8, "W m-2 K-1", 1e3, 1e10, "h_c"),),
                           hooks={"interface_contact": lambda params, ctx: params["h_c"]})).name


def _steady_case(h_c: float, refine: int):
    """paper_a's layers (steel separator, paper lining, steel core), insulated rims, both axial
    faces at alpha = 2e4 W m-2 K-1 to 20 degC, a uniform interface flux q = c F / A (mu = c / v)
    and the contact conductance h_c."""
    raw = copy.deepcopy(PRESETS["paper_a"])
    raw["boundaries"] = {"radial": "robin", "alpha_r": 0.0}
    raw["effects"] = {"axial_heat_loss": {"alpha_z": 2e4, "T_amb": 20.0},
                      CONTACT: {"h_c": h_c}}
    raw["grid"]["nz"] = {k: v * refine for k, v in raw["grid"]["nz"].items()}
    return from_dict(raw)


def _two_slabs(cfg, h_c: float, q: float, alpha: float, T_amb: float) -> tuple[float, ...]:
    """Steady 1-D conduction from the contact's mid-plane through each side to the faces at
    alpha: each side's resistance R_s = 1 / (2 h_c) + L_s / k_s + 1 / alpha and R_l = 1 / (2
    h_c) + L_l / k_l + L_c / k_c + 1 / alpha takes q_i = (T_c - T_amb) / R_i; returns T_c,
    q_s, q_l and the surfaces' T_S = T_c - q_s / (2 h_c), T_L = T_c - q_l / (2 h_c)."""
    k, L = {name: cfg.materials[name].k for name in cfg.thickness}, cfg.thickness
    R_s = 1 / (2 * h_c) + L["separator"] / k["separator"] + 1 / alpha
    R_l = 1 / (2 * h_c) + L["lining"] / k["lining"] + L["core"] / k["core"] + 1 / alpha
    T_c = T_amb + q * R_s * R_l / (R_s + R_l)
    q_s, q_l = (T_c - T_amb) / R_s, (T_c - T_amb) / R_l
    return T_c, q_s, q_l, T_c - q_s / (2 * h_c), T_c - q_l / (2 * h_c)


def _bdf2_decay(z: float) -> float:
    """BDF2's largest amplification per step of a mode with lambda dt = z: the larger root of
    (3/2 + z) rho^2 - 2 rho + 1/2 = 0."""
    return float(np.max(np.abs(np.roots([1.5 + z, -2.0, 0.5]))))


@pytest.mark.parametrize("h_c", [3e3, 3e4])
def test_steady_two_slabs_with_a_contact_resistance_match_the_closed_form(h_c):
    """Steady 1-D conduction: the heat q enters at the plane midway through the contact's
    1 / h_c; each side's path to the ambient, R_s = 1 / (2 h_c) + L_s / k_s + 1 / alpha and
    R_l = 1 / (2 h_c) + L_l / k_l + L_c / k_c + 1 / alpha, takes q_i = (T_c - T_amb) / R_i, so
    T_c = T_amb + q R_s R_l / (R_s + R_l), T_S = T_c - q_s / (2 h_c), T_L = T_c - q_l / (2 h_c)
    and the jump T_S - T_L = (q_l - q_s) / (2 h_c), the heat crossing the contact's middle
    over h_c. The finite volumes are exact for this piecewise-linear profile (the half cells,
    the harmonic conductances between layers and the faces' series resistance are its exact
    discrete form), so on every grid the model's steady state is the closed form to the
    round-off (1e-11 of the temperatures, 1e-9 K) once the slowest mode has decayed: the run
    is long enough that BDF2 leaves less than 1e-12 K of it (from the operator's smallest
    eigenvalue). Refining the grid leaves it there."""
    c, force, slip, T_amb, dt = 0.05, 10000.0, 10.0, 20.0, 0.5

    def mu(v, T, p):
        return c / v

    for refine in (1, 2):
        cfg = _steady_case(h_c, refine)
        q = c * force / cfg.annulus_area
        k, L = {name: cfg.materials[name].k for name in cfg.thickness}, cfg.thickness
        T_c, q_s, q_l, T_S, T_L = _two_slabs(cfg, h_c, q, 2e4, T_amb)
        # the start (T_amb everywhere) is at most T_c - T_amb from the steady state in every
        # mode; the slowest decays by _bdf2_decay per step
        model = AxisymModel(cfg, dt=dt)
        duty = DutyCycle(np.array([0.0, dt]), np.full(2, slip), np.full(2, force), T_amb)
        model.prepare_run(duty, mu)
        lam = la.eigh(model.K_total.toarray(), np.diag(model.C), eigvals_only=True)[0]
        steps = int(np.ceil(np.log(1e-12 / (T_c - T_amb)) / np.log(_bdf2_decay(lam * dt))))
        duty = DutyCycle(np.array([0.0, dt * steps]), np.full(2, slip), np.full(2, force),
                         T_amb)
        t_end = float(duty.time[-1])
        r = core.simulate(model, cfg, duty, mu, field_times=(t_end,))
        field, g = r.fields[t_end], r.grid
        # the closed-form profile at the cell centres: from the separator's outer face at
        # T_amb + q_s / alpha, then the lining and the core from T_L down
        zs, zl = L["separator"], L["separator"] + L["lining"]
        z = g.z
        exact = np.where(z < zs, T_amb + q_s / 2e4 + q_s * z / k["separator"],
                         np.where(z < zl, T_L - q_l * (z - zs) / k["lining"],
                                  T_L - q_l * L["lining"] / k["lining"]
                                  - q_l * (z - zl) / k["core"]))
        np.testing.assert_allclose(field, np.broadcast_to(exact[:, None], field.shape),
                                   rtol=0, atol=1e-9)
        s = r.series
        assert s["interface_temperature_mean"][-1] == pytest.approx(T_c, abs=1e-9)
        T = field.ravel()
        surface = model.surface(T, q * g.ring_area, np.zeros(g.r.size))
        np.testing.assert_allclose(model.separator_surface(T, surface, None), T_S, atol=1e-9)
        # the lining's surface from its own cells (linear within the layer: half a cell out)
        lin = field[g.n_sd:g.n_sd + 2]
        T_L_model = lin[0] + 0.5 * (lin[0] - lin[1])
        jump = model.separator_surface(T, surface, None) - T_L_model
        np.testing.assert_allclose(jump, (q_l - q_s) / (2 * h_c), atol=2e-9)
        assert abs(T_S - T_L) > 0.1     # the contact shows: the check is not of one temperature


def _sector_steady_case(h_c: float, refine: int):
    """paper_e's layers (steel separator, paper lining, steel core), insulated rims, both
    axial faces at alpha = 2e4 W m-2 K-1 to 20 degC and the contact conductance h_c, for a
    disc without grooves (pattern None, ``simulate_sector``'s ``grooves=False``: pads over
    the whole annulus); ``refine`` multiplies the cells along z."""
    raw = copy.deepcopy(PRESETS["paper_e"])
    raw["boundaries"] = {"radial": "robin", "alpha_r": 0.0}
    raw["effects"] = {"axial_heat_loss": {"alpha_z": 2e4, "T_amb": 20.0},
                      CONTACT: {"h_c": h_c}}
    raw["grid"]["nz"] = {k: v * refine for k, v in raw["grid"]["nz"].items()}
    return from_dict(raw)


@pytest.mark.parametrize("h_c", [3e3, 3e4])
def test_steady_two_slabs_in_the_sector_model_match_the_closed_form(h_c):
    """The sector model without grooves against the closed form of the axisymmetric test
    above, in every cell of the separator and of the 3-D friction disc: the heat q = c F / A
    enters midway through the contact's 1 / h_c, each side's path to the ambient (R_s, R_l:
    half the contact, the slabs' L / k, 1 / alpha) takes q_i = (T_c - T_amb) / R_i, so
    T_c = T_amb + q R_s R_l / (R_s + R_l) on the pads and the jump T_S - T_L is
    (q_l - q_s) / (2 h_c). Uniform in r and theta (insulated rims, theta periodic, a uniform
    q) the model is 1-D along z, where its finite volumes are exact for the piecewise-linear
    profile (half cells, harmonic face conductances, the faces' and the contact's series
    resistances), so the steady state is the closed form to the round-off (1e-9 K, as the
    axisymmetric test) once the slowest mode has decayed below 1e-12 K (the run's length from
    the operator's smallest eigenvalue and BDF2's amplification). Refining r, theta and z by
    two leaves it there."""
    c, force, slip, T_amb, dt, alpha = 0.05, 10000.0, 10.0, 20.0, 0.5, 2e4

    def mu(v, T, p):
        return c / v

    for refine in (1, 2):
        cfg = _sector_steady_case(h_c, refine)
        q = c * force / cfg.annulus_area
        k, L = {name: cfg.materials[name].k for name in cfg.thickness}, cfg.thickness
        T_c, q_s, q_l, T_S, T_L = _two_slabs(cfg, h_c, q, alpha, T_amb)
        # refine splits the r and theta cells as _sector_steady_case's splits the z cells
        model = SectorModel(cfg, None, dt=dt, pad_cells_r=4, pad_cells_theta=6,
                            theta_cells=4, refine=refine)
        duty = DutyCycle(np.array([0.0, dt]), np.full(2, slip), np.full(2, force), T_amb)
        model.prepare_run(duty, mu)
        # the start (T_amb everywhere) is at most T_c - T_amb from the steady state in every
        # mode; the slowest decays by _bdf2_decay per step (K symmetric, C diagonal)
        lam = spla.eigsh(model.sys.K, k=1, M=sp.diags(model.C), sigma=0.0,
                         return_eigenvectors=False)[0]
        steps = int(np.ceil(np.log(1e-12 / (T_c - T_amb)) / np.log(_bdf2_decay(lam * dt))))
        duty = DutyCycle(np.array([0.0, dt * steps]), np.full(2, slip), np.full(2, force),
                         T_amb)
        t_end = float(duty.time[-1])
        r = core.simulate(model, cfg, duty, mu, field_times=(t_end,))
        g, sysm = r.grid, model.sys
        sep, disc = r.fields[t_end][:g.n_sd], r.disc_fields[t_end]
        zs, zl = L["separator"], L["separator"] + L["lining"]
        z = g.z
        exact = np.where(z < zs, T_amb + q_s / alpha + q_s * z / k["separator"],
                         np.where(z < zl, T_L - q_l * (z - zs) / k["lining"],
                                  T_L - q_l * L["lining"] / k["lining"]
                                  - q_l * (z - zl) / k["core"]))
        np.testing.assert_allclose(sep, np.broadcast_to(exact[:g.n_sd, None], sep.shape),
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(disc, np.broadcast_to(exact[g.n_sd:, None, None],
                                                         disc.shape), rtol=0, atol=1e-9)
        s = r.series
        for key in ("interface_temperature_mean", "interface_temperature_max",
                    "pad_temperature_mean", "pad_temperature_max"):
            assert s[key][-1] == pytest.approx(T_c, abs=1e-9), key
        T = np.empty(model.n)
        T[sysm.idx_sd], T[sysm.idx_fd] = sep, disc
        surface = model.surface(T, q * model.area, np.zeros(model.area.size))
        T_S_model = model.separator_surface(T, surface, None)
        # the lining's surface from its own cells (linear within the layer: half a cell out)
        T_L_model = disc[0] + 0.5 * (disc[0] - disc[1])
        np.testing.assert_allclose(surface, T_c, rtol=0, atol=1e-9)
        np.testing.assert_allclose(T_S_model, T_S, rtol=0, atol=1e-9)
        np.testing.assert_allclose(T_S_model - T_L_model, (q_l - q_s) / (2 * h_c), rtol=0,
                                   atol=2e-9)
        assert abs(T_S - T_L) > 0.1     # the contact shows: the check is not of one temperature


def _slopes(run, values: tuple[float, ...], key: str = "temperature") -> np.ndarray:
    """The log-log slopes of |result(h_c) - result(off)| at the end between successive h_c."""
    off = run(None).series[key][-1]
    d = np.array([abs(run(h).series[key][-1] - off) for h in values])
    return np.diff(np.log(d)) / np.diff(np.log(values))


def _epsilon(grid, h_c: float) -> float:
    """The expansion parameter of the network at h_c: the larger half-cell conductance at the
    interface over the contact's 2 h_c (per unit area, k / dz / h_c): each G' = G / (1 + eps),
    so the results are rational in 1 / h_c with successive terms eps times the last."""
    n = grid.n_sd
    return max(grid.k[n - 1] / grid.dz[n - 1], grid.k[n] / grid.dz[n]) / h_c


@pytest.mark.parametrize("model", ["axisym", "sector3d"])
def test_results_approach_the_one_temperature_model_as_one_over_h_c(model, wide_contact):
    """Differences from the model without the effect are O(1 / h_c): the log-log slope of the
    thermocouple's end difference is -1 within eps / ln 10 over each decade (the next term of
    the expansion in 1 / h_c, relative size eps at the decade's lower end, ``_epsilon``), and
    its departure from -1 falls from one decade to the next as an O(1 / h_c) term does.
    Smooth duties only: the rig preset's interface flow is left out (its reference flow is
    renewed at discrete steps, and its limiter switches), which would make the differences
    non-smooth at the 1e-6 level."""
    values = (1e6, 1e7, 1e8)
    if model == "axisym":
        cfg = preset("rig")
        base = {k: v for k, v in cfg.effects.items() if k != "interface_cooling_flow"}
        duty = case1(10300, 77)

        def run(h):
            effects = base if h is None else {**base, wide_contact: {"h_c": h}}
            return simulate_axisym(cfg.with_effects(effects), duty, truth_mu)

        grid = make_grid(cfg)
    else:
        cfg = preset("paper_e")
        base = dict(cfg.effects)
        duty = DutyCycle(np.array([0.0, 10.0]), np.array([0.0, 100.0]) * RPM,
                         np.full(2, 20e3), 30.0, "paper_e")

        def run(h):
            effects = base if h is None else {**base, wide_contact: {"h_c": h}}
            return simulate_sector(cfg.with_effects(effects), duty, sector_mu, dt=0.5)

        grid = sector_grid(cfg, cfg.pattern).axisym(cfg)   # its lining cells: the grooves
    slopes = _slopes(run, values)
    for slope, h in zip(slopes, values, strict=False):
        assert abs(slope + 1) <= _epsilon(grid, h) / np.log(10), (slopes, h)
    assert abs(slopes[1] + 1) < abs(slopes[0] + 1), slopes


def _balance(s) -> float:
    """generated - oil - boundary over BDF2's stored heat, less 1 (``bdf2_stored`` of
    ``tests/test_thermal_axisym.py``)."""
    E = s["energy_absorbed"]
    net = s["energy_generated"][-1] - s["energy_oil"][-1] - s["energy_boundary"][-1]
    return net / (E[-1] + 0.5 * (E[-1] - E[-2]) - 0.5 * E[1]) - 1


HEAT_SPLIT = {"constant_1": 0.05, "constant_scale": 1.0}


@pytest.mark.parametrize("extra", [{"discrepancy_heat_split": HEAT_SPLIT},
                                   {CONTACT: {"h_c": 5e3}, "discrepancy_heat_split": HEAT_SPLIT}])
def test_energy_account_closes_with_heat_moved_across_the_contact(extra):
    """BDF2's discrete conservation to 1e-9 relative (as without the channel; the contact
    conductance alone: the models' energy tests): the moved heat leaves one cell for the
    other; on the rig preset (interface flow, sump, faces) in the axisymmetric model and on
    paper E's grooves in the sector model."""
    discrepancy_effect("heat_split")
    cfg = preset("rig")
    duty = case1(10300, 77)
    off = simulate_axisym(cfg, duty, truth_mu).series
    s = simulate_axisym(cfg.with_effects({**cfg.effects, **extra}), duty, truth_mu).series
    assert abs(_balance(s)) < 1e-9
    # the effects act: far above the round-off (1e-12 K) of the same run without them
    assert np.max(np.abs(s["temperature"] - off["temperature"])) > 1e-3
    cfg = preset("paper_e")
    duty = DutyCycle(np.array([0.0, 5.0]), np.array([0.0, 50.0]) * RPM, np.full(2, 20e3), 30.0)
    s = simulate_sector(cfg.with_effects({**cfg.effects, **extra}), duty, sector_mu,
                        dt=0.25).series
    assert abs(_balance(s)) < 1e-9


def test_heat_moved_to_the_lining_cools_the_separator():
    """A positive share moves heat away from the separator: its thermocouple reads lower,
    and more so for a larger share; a contact conductance does the same."""
    discrepancy_effect("heat_split")
    cfg, duty = preset("rig"), case1(10300, 77)
    ends = [simulate_axisym(cfg.with_effects({**cfg.effects, "discrepancy_heat_split": {
        "constant_1": f, "constant_scale": 1.0}}), duty, truth_mu).series["temperature"][-1]
        for f in (0.0, 0.02, 0.04)]
    assert ends[0] > ends[1] > ends[2]
    contact = simulate_axisym(cfg.with_effects({**cfg.effects, CONTACT: {"h_c": 5e3}}), duty,
                              truth_mu).series["temperature"][-1]
    assert contact < ends[0]


def test_a_film_and_a_contact_conductance_are_refused_in_the_sector_model():
    cfg = preset("paper_e")
    cfg = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}, CONTACT: {}})
    duty = DutyCycle(np.array([0.0, 1.0]), np.array([0.0, 10.0]) * RPM, np.full(2, 20e3), 30.0)
    with pytest.raises(InputError, match="a contact conductance and a film"):
        simulate_sector(cfg, duty, sector_mu)


def test_contact_conductance_from_the_command_line(cli, tmp_path):
    out = tmp_path / "contact.nc"
    args = ("simulate", "--preset", "rig", "--friction", FRICTION, "--duty", "case1", "--force",
            "10300", "--start-temperature", "77", "--out", out, "--effects")
    code, _, err = cli(*args, f"{CONTACT}:h_c=5e4")
    assert code == 0, err
    import xarray as xr

    assert json.loads(xr.load_dataset(out).attrs["effects"])[CONTACT] == {"h_c": 5e4}
    code, _, err = cli(*args, f"{CONTACT}:h_c=10")
    assert code == 2 and CONTACT in err and "outside its bounds" in err


def test_the_generators_contact_layers_are_the_library_effect_as_they_thin():
    """The hidden scenario's separate implementation (``datasets/hidden.py``: two thin layers
    of conductance 2 h_c either side of the interface in the grid) against the library's
    effect: they differ by the layers' heat capacity and the thermocouple's shift by a layer,
    both first order in the layer's thickness delta, so a ten times thinner layer leaves a
    tenth of the difference (within 5 %: the next order is delta / dz ~ 0.5 %, ten times
    less), on a duty whose results are smooth in the grid (no interface flow: its reference
    flow is renewed at discrete steps)."""
    cfg = preset("rig")
    cfg = cfg.with_effects({k: v for k, v in cfg.effects.items()
                            if k in ("axial_heat_loss", "temperature_dependent_friction")})
    duty, h_c = case1(10300, 77), 3e3
    lib = simulate_axisym(cfg.with_effects({**cfg.effects, CONTACT: {"h_c": h_c}}), duty,
                          truth_mu).series["temperature"]
    off = simulate_axisym(cfg, duty, truth_mu).series["temperature"]
    diffs = [np.max(np.abs(core.simulate(hidden.contact_model(cfg, h_c, 0.1, delta), cfg, duty,
                                         truth_mu).series["temperature"] - lib))
             for delta in (1e-6, 1e-7)]
    assert diffs[0] / diffs[1] == pytest.approx(10, rel=0.05), diffs
    assert diffs[0] < 0.05 * np.max(np.abs(lib - off))   # the effect itself is far larger


def test_the_hidden_contact_conductance_scenario_moves_the_traces_as_the_effect_does():
    """Rig traces with ``contact_conductance`` hidden against the same seed's null traces:
    the temperature moves as the library effect moves the model's reading, to the two traces'
    0.1 K resolution (each within half of it) and the generator's thin-layer difference (1e-2
    K on the rig preset, previous test); the move itself is several resolutions."""
    duty, h_c = case1(10300, 77), 3e3
    rig = preset("rig").effects
    seen = [hidden.traces(s, h_c, 0, rig, duty_set=(duty,))[0]["temperature"].values
            for s in ("contact_conductance", None)]
    cfg = preset("rig").with_effects({**rig, "thermocouple_lag": {
        "tau": generate.RIG["thermocouple_lag"]}})
    model = [simulate_axisym(c, duty, truth_mu, dt=1.0 / generate.RIG["rate"]).series[
        "temperature"] for c in (cfg.with_effects({**cfg.effects, CONTACT: {"h_c": h_c}}), cfg)]
    moved, expected = seen[0] - seen[1], model[0] - model[1]
    resolution = generate.RIG["temperature_resolution"]
    assert np.max(np.abs(moved - expected)) <= resolution + 0.02
    assert np.max(np.abs(expected)) > 3 * resolution
