"""The golden matrix: both thermal models, presets ``rig``, ``paper_a``, ``paper_e``, Case 1 and
Case 2, every effect on alone and all together, with and without flow factors.

``record.py`` writes the results of every case to ``golden_<tag>.npz``; ``tests/test_golden.py``
runs the cases again and compares every result variable. The friction is the pooled Eq. 7.1 fit
of the shipped bronze_normal/lsc_fluid sweeps and the flow factors those of a 64 x 64 crop of the
shipped bronze_normal topography, both stored here (``friction.nc``, ``flow_factors.nc``) so that
the cases do not depend on the fitting code.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import xarray as xr

HERE = Path(__file__).resolve().parent
EFFECT_NAMES = ("temperature_dependent_friction", "interface_cooling_flow", "sump_heating",
                "axial_heat_loss", "hydrodynamic_torque", "load_dependent_friction",
                "thermocouple_lag")
# non-default values where the default leaves an effect without action
PARAMS = {"load_dependent_friction": {"n": 0.05}, "thermocouple_lag": {"tau": 0.3}}
DUTIES = {"case1": (12000.0, 60.0), "case2": (20000.0, 70.0)}
STEP = {"axisym": 0.1, "sector3d": 0.5}   # s; the sector model's 0.5 s keeps the matrix quick


def effect_sets() -> dict[str, dict]:
    sets = {"preset": None, "none": {}}
    sets.update({name: {name: PARAMS.get(name, {})} for name in EFFECT_NAMES})
    sets["all"] = {name: PARAMS.get(name, {}) for name in EFFECT_NAMES}
    return sets


def cases():
    """(key, model, preset, duty, effects-or-None, with flow factors)."""
    for model in ("axisym", "sector3d"):
        for preset in ("rig", "paper_a", "paper_e"):
            for duty in DUTIES:
                for label, effects in effect_sets().items():
                    yield f"{model}/{preset}/{duty}/{label}", model, preset, duty, effects, False
                    if effects and "hydrodynamic_torque" in effects:
                        yield (f"{model}/{preset}/{duty}/{label}+ff", model, preset, duty,
                               effects, True)


def has_sump(preset_name: str, effects: dict | None) -> bool:
    """Whether a case warms the sump (``sump_heating`` among its effects, or its preset's)."""
    from wetclutch.simulate._clutch import preset

    return "sump_heating" in (preset(preset_name).effects if effects is None else effects)


def advection_acts(model: str, preset_name: str, effects: dict | None) -> bool:
    """Whether the grid's advection scheme can change a case: only the axisymmetric model
    advects the interface oil flow, and only with ``interface_cooling_flow`` on (the sector
    model's grooves have their own upwind scheme, the A.12 flow is the axisymmetric model's)."""
    from wetclutch.simulate._clutch import preset

    on = preset(preset_name).effects if effects is None else effects
    return model == "axisym" and "interface_cooling_flow" in on


@lru_cache(maxsize=2)
def _load(name: str) -> xr.Dataset:
    return xr.load_dataset(HERE / name)


def run_case(model: str, preset_name: str, duty_name: str, effects: dict | None, film: bool,
             advection: str | None = None) -> xr.Dataset:
    """One case; ``advection`` overrides the grid's scheme for the interface oil flow (the
    first round's results were made with ``upwind``)."""
    from wetclutch.simulate._clutch import preset
    from wetclutch.simulate._duty import CASES
    from wetclutch.simulate._run import run

    cfg = preset(preset_name)
    raw = dict(cfg.raw)
    raw["grid"] = {**raw["grid"], "dt": STEP[model]}
    if advection is not None:
        raw["grid"]["advection"] = advection
    cfg = preset(preset_name, grid=raw["grid"])
    if effects is not None:
        cfg = cfg.with_effects(effects)
    friction = _load("friction.nc")
    ff = _load("flow_factors.nc") if film else None
    return run(cfg, CASES[duty_name](*DUTIES[duty_name]), friction, flow_factors=ff,
               model=model, field_times=(5.0,))


def numeric(ds: xr.Dataset) -> dict[str, np.ndarray]:
    return {name: np.asarray(ds[name].values, dtype=float) for name in ds.data_vars
            if np.issubdtype(ds[name].dtype, np.number)}
