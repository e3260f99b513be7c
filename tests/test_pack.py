"""Multi-disc packs: N interfaces on one r-z grid, spline friction, the pack's energy account."""

import numpy as np
import pytest
import xarray as xr

from tests.conftest import ROOT, roundoff
from tests.test_thermal_axisym import bdf2_stored, truth_mu
from wetclutch.simulate._clutch import load, preset
from wetclutch.simulate._duty import case1, case2
from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate
from wetclutch.simulate.thermal._pack import pitch_radii, spline_forces


def rig_mu(v, T, p):
    """A friction law that falls with temperature, so a hotter interface carries less torque."""
    return 0.12 - 0.0004 * (T - 80.0) + 0.01 * v


def constant_mu(v, T, p):
    return 0.12 + 0 * v


@pytest.mark.parametrize("n", [2, 3, 4])
def test_symmetric_pack_is_n_times_the_single_interface(n, ledger):
    """Half-thickness end members with the single model's outer faces (ends = "symmetry";
    paper_a's are insulated, its separator and core already halves) and no spline friction:
    every interface sees the single model's symmetry planes, so the pack is N copies of it."""
    single = simulate(preset("paper_a"), case1(10300, 77), truth_mu)
    cfg = preset("paper_a").with_interfaces(n).with_pack({"ends": "symmetry"})
    pack = simulate(cfg, case1(10300, 77), truth_mu)
    s, p = single.series, pack.series
    torque = np.max(np.abs(p["torque"] / (n * s["torque"]) - 1))
    assert torque < 1e-9
    for name in ("temperature", "interface_temperature_max"):
        assert np.max(np.abs(p[name] - s[name])) < 1e-9 * np.max(np.abs(s[name]))
    per = pack.per_interface
    assert per["interface_torque"].shape == (s["torque"].size, n)
    spread = np.ptp(per["interface_temperature_max"], axis=1).max()
    assert spread < 1e-9 * s["interface_temperature_max"].max()
    assert np.ptp(per["interface_torque"], axis=1).max() < 1e-9 * s["torque"].max()
    assert p["energy_generated"][-1] == pytest.approx(n * s["energy_generated"][-1], rel=1e-9)
    if n == 4:
        ledger("pack_symmetric", f"torque {roundoff(torque, 1e-11)} relative to 4 x the single "
               f"interface, interfaces equal to {roundoff(spread, 1e-11)} K (limit 1e-9)")


@pytest.fixture(scope="module")
def rig_packs():
    """The rig's discs as a 6-interface pack between a pressure plate and an end plate."""
    cfg = preset("rig").with_interfaces(6).with_pack(True)
    return {name: simulate(cfg, duty, rig_mu)
            for name, duty in (("case1", case1(10300, 80)), ("case2", case2(10300, 80)))}


def test_middle_interfaces_run_hottest(rig_packs, ledger):
    """Heat leaves the pack through the piston's and end plate's faces, so the interfaces next
    to them run coolest; the stack is mirror-symmetric (same plates, same coefficients), so are
    its peaks, and they rise monotonically towards the middle."""
    spread = {}
    for name, result in rig_packs.items():
        peaks = result.per_interface["interface_temperature_max"].max(axis=0)
        assert peaks == pytest.approx(peaks[::-1], abs=1e-6)
        assert np.all(np.diff(peaks[:3]) > 0)
        assert set(np.flatnonzero(peaks >= peaks.max() - 1e-6)) == {2, 3}
        spread[name] = peaks.max() - peaks[[0, -1]].max()
        assert spread[name] > 0
    ledger("pack_middle", f"middle interfaces {spread['case1']:.1f} K (Case 1) and "
           f"{spread['case2']:.1f} K (Case 2) hotter at their peak than those next to the piston "
           "and end plate (6 interfaces, 10.3 kN from 80 degC)",
           case1=spread["case1"], case2=spread["case2"])


def test_pack_energy_account_closes(rig_packs, ledger):
    """Generated = stored + oil + boundary over the whole pack: BDF2's discrete account
    (:func:`tests.test_thermal_axisym.bdf2_stored`) to 1e-9, the raw balance BDF2's
    first-order lag in the stored heat to that 1e-9 (within the 0.5 % docs/pack.md states);
    the interfaces' heat adds up to the total."""
    for name, result in rig_packs.items():
        s = result.series
        gen = s["energy_generated"][-1]
        net = gen - s["energy_oil"][-1] - s["energy_boundary"][-1]
        assert net == pytest.approx(bdf2_stored(s["energy_absorbed"]), rel=1e-9)
        raw = abs(net - s["energy_absorbed"][-1]) / gen
        assert raw < 0.005
        # the raw residual is bdf2_stored's lag term (half the last step's stored heat less
        # half the first's), to the discrete account's 1e-9 of net, as for one interface
        E = s["energy_absorbed"]
        assert raw * gen == pytest.approx(abs(0.5 * (E[-1] - E[-2]) - 0.5 * E[1]),
                                          abs=1e-9 * abs(net))
        per = result.per_interface["interface_energy_generated"]
        assert per[-1].sum() == pytest.approx(gen, rel=1e-9)
        assert np.all(per[-1] > 0)
        if name == "case2":
            ledger("pack_energy", f"{100 * raw:.2f} % of the heat generated (raw, Case 2, "
                   "6 interfaces, dt = 0.1 s; limit 0.5 %, and BDF2's lag in the stored heat, "
                   "(E_N - E_(N-1) - E_1) / 2, to the discrete account's 1e-9)", raw=raw)


def test_spline_friction_lowers_torque_by_the_recursion(ledger):
    """With a friction coefficient that depends on nothing, m_k = T_k / F_k is the same at every
    interface and step, and the force recursion evaluated here by hand gives the torque."""
    cfg0 = preset("rig").with_interfaces(6).with_pack(True)
    duty = case1(10300, 80)
    free = simulate(cfg0, duty, constant_mu)
    m = free.per_interface["interface_torque"][-1, 0] / 10300.0
    mu_s = 0.15
    cfg = preset("rig").with_interfaces(6).with_pack({"spline_friction": mu_s})
    R = pitch_radii(cfg)
    assert R[0] == cfg.r_out and R[1] == cfg.r_in   # separator outside, disc inside
    forces = [10300.0 / (1 + mu_s * m / R[0])]
    for k in range(1, 6):
        forces.append(forces[-1] * (1 - mu_s * m / R[k]) / (1 + mu_s * m / R[k]))
    forces = np.array(forces)
    assert spline_forces(10300.0, np.full(6, m), R, mu_s) == pytest.approx(forces, rel=1e-12)
    loaded = simulate(cfg, duty, constant_mu)
    assert loaded.per_interface["interface_force"][-1] == pytest.approx(forces, rel=1e-9)
    ratio = loaded.series["torque"][1:] / free.series["torque"][1:]
    expected = forces.sum() / (6 * 10300.0)
    assert ratio == pytest.approx(expected, rel=1e-9)
    assert expected < 0.95   # the effect is not negligible here
    miss = np.max(np.abs(ratio / expected - 1))
    ledger("pack_spline", f"spline friction 0.15 on 6 interfaces: total torque x "
           f"{expected:.4f}, the simulated ratio off the hand recursion by "
           f"{roundoff(miss, 1e-11)} (limit 1e-9)", ratio=expected)


def test_every_plate_balances_its_axial_forces():
    """With a friction that falls with temperature, m_k differs between interfaces and steps:
    the forces the model applies satisfy each plate's axial balance with the torques it
    reports, F_0 + mu_s T_0 / R_0 = F and F_k + mu_s (T_(k-1) + T_k) / R_k = F_(k-1), at every
    step (the fixed point of the recursion, not its closed form)."""
    mu_s = 0.3
    cfg = preset("rig").with_interfaces(6).with_pack({"spline_friction": mu_s})
    per = simulate(cfg, case2(10300, 80), rig_mu).per_interface
    F, T = per["interface_force"][1:], per["interface_torque"][1:]
    R = pitch_radii(cfg)
    assert np.ptp(T / F, axis=1).max() > 1e-4    # the interfaces' m_k differ
    assert F[:, 0] + mu_s * T[:, 0] / R[0] == pytest.approx(np.full(len(F), 10300.0),
                                                             rel=1e-9)
    left = F[:, 1:] + mu_s * (T[:, :-1] + T[:, 1:]) / R[1:]
    assert left == pytest.approx(F[:, :-1], rel=1e-9)
    assert np.all(np.diff(F, axis=1) < 0)


def test_each_end_loses_heat_through_its_own_face():
    """An insulated piston side and a well-cooled end plate: the interface at the piston runs
    hotter than the one at the end plate, and swapping the two coefficients mirrors the peaks
    (the stack is otherwise symmetric)."""
    duty = case1(10300, 80)
    peaks = []
    for piston, end in ((0.0, 5000.0), (5000.0, 0.0)):
        cfg = preset("rig").with_interfaces(4).with_pack({"piston_alpha": piston,
                                                          "end_plate_alpha": end})
        result = simulate(cfg, duty, rig_mu)
        peaks.append(result.per_interface["interface_temperature_max"].max(axis=0))
    assert peaks[0][0] > peaks[0][-1]
    assert peaks[0] == pytest.approx(peaks[1][::-1], abs=1e-6)


def test_a_thicker_pressure_plate_cools_the_first_interface():
    """More steel behind interface 0 stores more heat: its peak falls, the others' less so."""
    duty = case1(10300, 80)
    thin, thick = (simulate(preset("rig").with_interfaces(4).with_pack(
        {"pressure_plate": t, "piston_alpha": 0.0}), duty, rig_mu)
        .per_interface["interface_temperature_max"].max(axis=0) for t in (1.5e-3, 6e-3))
    assert thick[0] < thin[0]
    assert thin[0] - thick[0] > thin[-1] - thick[-1]


def test_engagement_refuses_a_pack():
    from wetclutch.simulate.engagement._from_fits import engage
    from wetclutch.wcdata._errors import InputError

    with pytest.raises(InputError, match="field 'pack'"):
        engage(preset("rig").with_interfaces(2).with_pack(True), None, None, None, 1e-4)


def test_no_spline_friction_shares_the_force_equally(rig_packs):
    forces = rig_packs["case1"].per_interface["interface_force"]
    assert forces == pytest.approx(np.full_like(forces, 10300.0), rel=1e-12)


def test_without_pack_interfaces_stay_smeared():
    """``interfaces = N`` alone is today's behaviour: N times one interface's torque."""
    one = simulate(preset("rig"), case1(10300, 80), rig_mu)
    three = simulate(preset("rig").with_interfaces(3), case1(10300, 80), rig_mu)
    assert three.series["torque"] == pytest.approx(3 * one.series["torque"], rel=1e-12)
    assert not three.per_interface


def test_simulate_pack_writes_the_interface_dimension(cli, pooled_fit_file, tmp_path):
    out = tmp_path / "P.nc"
    code, stdout, err = cli("simulate", "--preset", "rig", "--duty", "case1", "--force", "10300",
                            "--start-temperature", "80", "--friction", pooled_fit_file,
                            "--pack", "--interfaces", "4", "--out", out, "--quiet")
    assert code == 0, err
    assert "pack of 4 interfaces" in stdout
    ds = xr.load_dataset(out)
    assert ds["interface_temperature_max"].dims == ("time", "interface")
    assert ds["interface_torque"].sizes["interface"] == 4
    for name in ("interface_temperature_max", "interface_torque", "interface_force",
                 "interface_energy_generated"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    assert ds["interface_torque"].sum("interface").values == pytest.approx(ds["torque"].values,
                                                                          rel=1e-9)


@pytest.mark.parametrize("args, message", [
    (["--pack", "--interfaces", "0"], "geometry.interfaces"),
    (["--pack", "--model", "sector3d"], "the pack model is axisymmetric"),
])
def test_bad_pack_options_exit_2(cli, pooled_fit_file, tmp_path, args, message):
    out = tmp_path / "P.nc"
    code, _, err = cli("simulate", "--preset", "rig", "--duty", "case1", "--force", "10300",
                       "--start-temperature", "80", "--friction", pooled_fit_file, "--out", out,
                       *args)
    assert code == 2 and message in err and err.count("\n") == 1
    assert not out.exists()


EXAMPLE = ROOT / "examples" / "pack" / "six_disc_pack.toml"


def test_example_pack_is_the_rig_as_six_interfaces():
    example = load(EXAMPLE)
    assert example.interfaces == 6 and example.pack.spline_friction == 0.1
    rig = preset("rig").with_interfaces(6)
    assert example.with_pack(False).raw["effects"] == rig.raw["effects"]
    assert {k: example.raw[k] for k in rig.raw if k != "pack"} == rig.raw


@pytest.mark.parametrize("line, field", [
    ("spline_friction = 0.6", "pack.spline_friction"),
    ("spline_friction = -0.1", "pack.spline_friction"),
    ("disc_pitch_radius = 0.2", "pack.disc_pitch_radius"),
    ("separator_pitch_radius = 0.01", "pack.separator_pitch_radius"),
    ("ends = 'walls'", "pack.ends"),
    ("thermocouple_interface = 9", "pack.thermocouple_interface"),
    ("interfaces = 5", "pack.end_plate"),
])
def test_bad_pack_table_exits_2_naming_the_field(cli, pooled_fit_file, tmp_path, line, field):
    key = line.split(" =")[0]
    text = "\n".join(line if row.startswith(key + " ") else row
                     for row in EXAMPLE.read_text().splitlines())
    toml = tmp_path / "pack.toml"
    toml.write_text(text)
    out = tmp_path / "P.nc"
    code, _, err = cli("simulate", "--preset", toml, "--duty", "case1", "--force", "10300",
                       "--start-temperature", "80", "--friction", pooled_fit_file, "--out", out)
    assert code == 2 and field in err and err.count("\n") == 1, err
    assert not out.exists()


def test_record_adds_the_result_to_the_store(cli, pooled_fit_file, tmp_path):
    from wetclutch.wcdata._store import Store

    store = tmp_path / "store"
    code, stdout, err = cli("simulate", "--preset", "rig", "--duty", "case1", "--force", "10300",
                            "--start-temperature", "80", "--friction", pooled_fit_file, "--pack",
                            "--interfaces", "2", "--store", store, "--record", "--out",
                            tmp_path / "P.nc", "--quiet")
    assert code == 0, err
    (record,) = Store(store).records(kind="simulation")
    assert f"recorded {record.id}" in stdout
    assert (record.material, record.fluid) == ("bronze_normal", "lsc_fluid")
    kept = Store(store).open(record.id)
    written = xr.load_dataset(tmp_path / "P.nc")
    assert np.array_equal(kept["interface_torque"].values, written["interface_torque"].values)


def test_record_needs_a_store_and_a_pair(cli, pooled_fit_file, tmp_path):
    base = ("simulate", "--preset", "rig", "--duty", "case1", "--force", "10300",
            "--start-temperature", "80", "--out", tmp_path / "P.nc", "--record")
    code, _, err = cli(*base, "--friction", pooled_fit_file)
    assert code == 2 and "--record needs --store" in err
    anonymous = tmp_path / "anon.nc"
    ds = xr.load_dataset(pooled_fit_file)
    del ds.attrs["material"]
    ds.to_netcdf(anonymous)
    code, _, err = cli(*base, "--friction", anonymous, "--store", tmp_path / "store")
    assert code == 2 and "names no material" in err and str(anonymous) in err
    assert not (tmp_path / "P.nc").exists() and not (tmp_path / "store").exists()
