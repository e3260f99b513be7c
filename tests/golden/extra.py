"""Golden cases beside the matrix of ``cases.py``: paths the matrix does not take (the explicit
scheme, two interfaces, a given ambient temperature, the sector model without grooves), run
through the thermal models' own ``simulate`` functions. ``package`` is the name the first
round's ``simulate`` package is imported under (``simulate_baseline`` when recording from its
code, see ``record.py --baseline``); None runs this version's models."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "datasets"))
import generate  # noqa: E402

# the cases that warm the sump, whose temperature BDF2 now steps with the solids (the first round
# stepped it by explicit Euler; its sector energy_sump also lacked the interface count):
# compared with ``golden_v3_extra`` of today's code instead (``test_golden.py``)
SUMP = ("axisym/rig/two_interfaces", "sector3d/rig/two_interfaces")


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def _grid(raw: dict, **grid) -> dict:
    return {**raw["grid"], **grid}


def _models(package: str | None):
    """The clutch and duty modules and the two models of ``package`` (None: this version)."""
    if package is None:
        from wetclutch.simulate import _clutch, _duty
        from wetclutch.simulate.thermal import simulate_axisym, simulate_sector

        return _clutch, _duty, simulate_axisym, simulate_sector
    return (importlib.import_module(f"{package}.config"),
            importlib.import_module(f"{package}.duty"),
            importlib.import_module(f"{package}.thermal_axisym").simulate,
            importlib.import_module(f"{package}.thermal_sector3d").simulate)


def run_extra(package: str | None = None) -> dict[str, dict[str, np.ndarray]]:
    config, duty, axisym, sector = _models(package)
    upwind = {} if package is not None else {"advection": "upwind"}
    out = {}

    def keep(key, result):
        out[key] = {k: np.asarray(v, float) for k, v in result.series.items()}

    raw = config.PRESETS["paper_a"]
    coarse = config.preset("paper_a", grid=_grid(raw, nr=8, nz={"separator": 3, "lining": 2,
                                                                "core": 2}, **upwind))
    keep("axisym/paper_a/explicit", axisym(coarse, duty.case1(10300, 77), mu, scheme="explicit"))
    rig = config.PRESETS["rig"]
    two = config.preset("rig", geometry={**rig["geometry"], "interfaces": 2},
                        grid=_grid(rig, **upwind))
    keep("axisym/rig/two_interfaces", axisym(two, duty.case2(20000, 70), mu))
    keep("sector3d/rig/two_interfaces", sector(two, duty.case1(12000, 60), mu, dt=0.5))
    pe = config.preset("paper_e")
    warm = pe.with_effects({**pe.effects, "axial_heat_loss": {"alpha_z": 1800.0,
                                                              "T_amb": 45.0}})
    keep("axisym/paper_e/t_amb", axisym(warm, duty.case1(15000, 60), mu))
    keep("sector3d/paper_e/no_grooves", sector(pe, duty.case1(15000, 60), mu, dt=0.5,
                                               grooves=False))
    return out
