"""The documentation's how-to examples run, and what they show holds: a reader converts at the
edge, an effect acts through its hook, a model closes its energy account, a section renders."""

import re
import runpy
import subprocess
import sys

import numpy as np
import pytest

from wetclutch.simulate import DutyCycle, case1, preset
from wetclutch.simulate.thermal import effects
from wetclutch.simulate.thermal import simulate as core_simulate
from wetclutch.simulate.thermal.effects import _registry as effect_registry  # its tables

from .conftest import ROOT

HOWTO = ROOT / "docs" / "howto"


@pytest.mark.parametrize("example", sorted(p.name for p in HOWTO.glob("*.py")))
def test_howto_runs_as_the_docs_build_runs_it(example):
    run = subprocess.run([sys.executable, str(HOWTO / example)], capture_output=True, text=True,
                         timeout=300, env={"MPLBACKEND": "agg", **__import__("os").environ})
    assert run.returncode == 0, run.stderr


def test_reader_converts_the_files_units(monkeypatch):
    from wetclutch.wcdata.readers import _registry as registry

    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    ns = runpy.run_path(str(HOWTO / "add_reader.py"))
    ds = ns["ds"]
    assert float(ds["slip_speed"][-1]) == pytest.approx(100 * 2 * np.pi / 60, rel=1e-12)
    assert float(ds["axial_force"][0]) == pytest.approx(10.3e3, rel=1e-12)
    assert ds.attrs["thermocouple_radius"] == pytest.approx(0.048, rel=1e-12)
    assert ds.attrs["kind"] == "rig_trace" and ds.attrs["reader"] == "acme_json"


def test_effect_removes_exactly_its_hooks_heat(monkeypatch):
    monkeypatch.setattr(effect_registry, "_in_process", [])
    try:
        ns = runpy.run_path(str(HOWTO / "add_effect.py"))
        plain, churned = ns["plain"], ns["churned"]
        # the hook's heat, -c omega A per step, summed over the steps the core takes
        c, area = 400.0, ns["cfg"].net_area
        removed = c * area * np.sum(churned.series["slip_speed"][1:]) * churned.dt
        difference = plain.series["energy_generated"][-1] - churned.series["energy_generated"][-1]
        assert difference == pytest.approx(removed, rel=1e-9)
        assert churned.series["temperature"][-1] < plain.series["temperature"][-1]
        assert effects.SOURCES["groove_churning"] == "in-process"
    finally:
        monkeypatch.undo()
        effects.reload()
    assert "groove_churning" not in effects.EFFECTS


def _lumped(ns, duty):
    cfg = preset("paper_a").with_effects({})
    model = ns["LumpedModel"](cfg)
    return model, core_simulate(model, cfg, duty, lambda v, T, p: np.full(np.shape(v), 0.09))


def test_lumped_model_stores_all_the_heat():
    ns = runpy.run_path(str(HOWTO / "add_model.py"))
    # constant slip and force: constant heat, a linear rise that BDF2 reproduces exactly
    t = np.array([0.0, 10.0])
    model, r = _lumped(ns, DutyCycle(t, np.full(2, 5.0), np.full(2, 10.3e3), 77.0, "const"))
    s = r.series
    C = model.C[0]
    assert s["energy_generated"][-1] == pytest.approx(C * (s["temperature"][-1] - 77.0),
                                                      rel=1e-12)
    power = 0.09 * 10.3e3 * model.radius[0] * 5.0
    assert s["energy_generated"][-1] == pytest.approx(power * 10.0, rel=1e-12)
    # a ramp (Case 1): BDF2's discrete identity holds to round-off
    model, r = _lumped(ns, case1(10.3e3, 77.0))
    T = r.series["temperature"]
    stored = C * (T[-1] - T[0]) + C / 2 * ((T[-1] - T[-2]) - (T[1] - T[0]))
    assert r.series["energy_generated"][-1] == pytest.approx(stored, rel=1e-12)


def test_report_section_example_registers_and_renders(monkeypatch, capsys):
    from wetclutch.workflows.report import _registry as registry
    from wetclutch.workflows.report import registered

    monkeypatch.setattr(registry, "_SECTIONS", dict(registry._SECTIONS))
    ns = runpy.run_path(str(HOWTO / "add_report_section.py"))
    names = [s.name for s in registered()]
    assert names.index("simulation") < names.index("trace_energy") < names.index("models")
    energies = ns["ctx"].numbers["trace_energy"]
    assert len(energies) == 8 and all(e > 0 for e in energies.values())
    assert re.search(r"most energetic trace [\d.]+ kJ", ns["ctx"].numbers["verdicts"][
        "trace_energy"])


def test_lab_loop_redoes_only_what_its_changes_reach():
    from wetclutch.wcdata import Store

    ns = runpy.run_path(str(HOWTO / "run_lab.py"))
    first, idle, second, third = ns["first"], ns["idle"], ns["second"], ns["third"]

    def made(summary):
        return [line.split(" (")[0] for line in summary.done]

    assert len(first.ingested) == 5 and not first.refused and not first.failed
    assert "modulus bronze_normal" in made(first)
    # nothing new: nothing planned, nothing made
    assert not (idle.ingested or idle.planned or idle.done or idle.refused)
    assert idle.unchanged_files == 5
    # a new file: its pair's products only
    assert len(second.ingested) == 1 and ns["NEW"] in second.ingested[0]
    assert made(second) == ["friction bronze_normal/lsc_fluid", "matrix bronze_normal/lsc_fluid",
                            "simulations bronze_normal/lsc_fluid"]
    assert second.unchanged_files == 5
    # the [[files]] entry reached the 8 MPa file, and only it
    db = Store(ns["store"])
    pods = {r.source_file.rsplit("/", 1)[-1]: r for r in db.records(
        kind="pin_on_disc", material="bronze_normal", fluid="lsc_fluid")}
    assert "normal_load_setpoint" in db.open(pods[ns["NEW"]].id)
    assert "normal_load_setpoint" not in db.open(pods["pod_bronze_normal_lsc_fluid_4MPa.csv"].id)
    # the new pooled fit was made from the new file
    parents, _ = db.lineage(ns["pooled"].id)
    assert pods[ns["NEW"]].id in {getattr(r, "id", r) for _, r in parents}
    # a changed setting: the compression test again (superseding), what reads it redone
    assert len(third.ingested) == 1 and "supersedes" in third.ingested[0]
    assert made(third) == ["modulus bronze_normal", "simulations bronze_normal/atf",
                           "simulations bronze_normal/lsc_fluid"]
