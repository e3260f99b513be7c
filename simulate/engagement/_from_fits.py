"""One engagement from fitted datasets: the orchestrator behind ``wetclutch engage``.

Builds :class:`wetclutch.simulate.engagement.Engagement` from a fitted friction dataset, the
lining's flow factors (or Greenwood-Williamson contact where no topography exists) and a
permeability, runs it and returns a labelled ``engagement_result`` dataset on ``time``.

Defaults (docs/engagement.md): the permeability is the bulk K of the material's permeability
fit (the sealed, ungrooved specimen, Eq. C.3), the lining thickness the configuration's; friction
beyond its fitted speeds and temperatures is held at the edge (paper A's rule) with the range
warning recorded.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch.simulate._clutch import ClutchConfig, load_clutch
from wetclutch.simulate._friction import Friction, as_friction
from wetclutch.simulate.engagement._model import (
    Apply,
    DriveLine,
    Engagement,
    run,
)
from wetclutch.simulate.film._asperity import GreenwoodWilliamson, TableContact
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.film._squeeze import Lining
from wetclutch.wcdata import InputError, open_dataset

VARIABLES = {
    "film_thickness": ("m", "mean film thickness on the pads"),
    "separation": ("m", "separator above the lining's mean plane"),
    "contact_load_fraction": ("1", "share of the applied force the asperities carry"),
    "contact_pressure": ("Pa", "nominal asperity pressure on the pads"),
    "slip_speed": ("rad s-1", "slip speed of the discs"),
    "torque": ("N m", "clutch torque (all interfaces)"),
    "torque_boundary": ("N m", "boundary-friction torque at the contact pressure (Eq. E.36)"),
    "torque_viscous": ("N m", "viscous shear torque of the film (Eq. E.35)"),
    "interface_temperature_max": ("degC", "hottest interface temperature"),
    "energy": ("J", "heat dissipated since the start (friction + viscous)"),
    "axial_force": ("N", "applied axial force"),
}


def bulk_permeability(ds: xr.Dataset) -> float:
    """The bulk permeability [m2] of a ``permeability_result``: its sealed, ungrooved specimen.

    Parameters
    ----------
    ds : xarray.Dataset
        A ``permeability_result`` dataset (``calibrate permeability``).

    Returns
    -------
    float
        K [m2] (Eq. C.3).

    Raises
    ------
    InputError
        Another kind, or no sealed ungrooved specimen.
    """
    if ds.attrs.get("kind") != "permeability_result":
        raise InputError(f"--permeability: not a permeability_result dataset (kind "
                         f"{ds.attrs.get('kind')!r})")
    bulk = (ds["grooved"].values == 0) & (ds["counter_surface_steel"].values == 0)
    if not bulk.any():
        raise InputError("--permeability: the fit has no sealed, ungrooved specimen (the bulk K)")
    return float(ds["permeability"].values[bulk][0])


def contact_of(flow_factors: FlowFactors | None, greenwood_williamson: tuple | None):
    """The asperity load: the flow factors' table, else Greenwood-Williamson.

    Parameters
    ----------
    flow_factors : wetclutch.simulate.film.FlowFactors or None
        The lining's flow factors.
    greenwood_williamson : tuple of 4 floats or None
        (sigma [m], summit density [m-2], summit radius [m], contact modulus [Pa]).

    Returns
    -------
    wetclutch.simulate.film.TableContact or wetclutch.simulate.film.GreenwoodWilliamson

    Raises
    ------
    InputError
        Neither given, or a non-positive Greenwood-Williamson parameter.
    """
    if greenwood_williamson is not None:
        if len(greenwood_williamson) != 4 or not all(
                math.isfinite(x) and x > 0 for x in greenwood_williamson):
            raise InputError("--gw needs four positive numbers SIGMA:DENSITY:RADIUS:MODULUS "
                             "(m, m-2, m, Pa)")
        return GreenwoodWilliamson(*greenwood_williamson)
    if flow_factors is None:
        raise InputError("--flow-factors is needed (the lining's contact load and flow factors; "
                         "or --gw for Greenwood-Williamson contact on a smooth film)")
    return TableContact(flow_factors)


def engage(cfg: ClutchConfig | str, friction, drive: DriveLine, apply: Apply, h0: float,
           *, flow_factors: xr.Dataset | str | None = None, permeability: float = 0.0,
           slip_coefficient: float | None = None, greenwood_williamson: tuple | None = None,
           start_temperature: float = 40.0, thermal: bool = True,
           thermal_step: float | None = None, thermal_tolerance: float | None = None,
           static_friction: float | None = None,
           duration: float | None = None, sources: dict | None = None,
           progress: Callable[[float], None] | None = None) -> xr.Dataset:
    """Simulate one engagement and return its ``engagement_result`` dataset.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig or str
        The clutch: a preset name, a clutch TOML or a configuration
        (:func:`wetclutch.simulate.load_clutch`).
    friction : wetclutch.simulate.Friction, xarray.Dataset or str
        A fitted ``friction_surface`` or ``friction_matrix``, its file or its ``Friction``
        (:func:`wetclutch.simulate.as_friction`), held at its edges beyond its fitted range.
    drive : wetclutch.simulate.engagement.DriveLine
        The inertias and the initial speed.
    apply : wetclutch.simulate.engagement.Apply
        The applied force.
    h0 : float
        Initial mean film thickness [m].
    flow_factors : xarray.Dataset or str, optional
        The lining's ``flow_factors`` (film factors and contact table), or its file.
    permeability : float
        Permeability of the lining [m2] (0: impermeable).
    slip_coefficient : float, optional
        Beavers-Joseph slip coefficient [1].
    greenwood_williamson : tuple, optional
        Greenwood-Williamson contact instead of the table (``contact_of``).
    start_temperature : float
        Temperature of discs and oil at the start [degC].
    thermal : bool
        Couple the axisymmetric thermal model.
    thermal_step : float, optional
        A fixed step of the thermal model [s] (the temperatures held at their extrapolated
        end values over each step); default: error-controlled steps.
    thermal_tolerance : float, optional
        The local error of the interface temperature allowed per thermal step [K] (default
        0.1 K; :func:`wetclutch.simulate.engagement.run`); refused with ``thermal_step``.
    static_friction : float, optional
        Static friction coefficient [1]; default the friction at zero speed.
    duration : float, optional
        Time to simulate [s]; default to lock-up and a little beyond.
    sources : dict, optional
        Where the inputs came from (written to the attributes).
    progress : callable, optional
        Called with the fraction done.

    Returns
    -------
    xarray.Dataset
        The variables of ``VARIABLES`` on ``time`` [s]; attributes ``engagement_time``,
        ``peak_torque``, ``lockup_torque``, ``rooster_tail_ratio``, ``energy_dissipated`` and
        the inputs.

    Raises
    ------
    InputError
        Missing flow factors, a negative permeability, ``h0`` below the contact separation,
        or a multi-disc pack (the engagement model resolves one interface).
    """
    cfg = load_clutch(cfg)
    if isinstance(flow_factors, str | Path):
        flow_factors = open_dataset(flow_factors, "flow_factors", option="flow_factors")
    if cfg.pack is not None:
        raise InputError(f"clutch configuration {cfg.name!r}: the engagement model resolves one "
                         "interface and smears the others; a multi-disc pack (field 'pack') runs "
                         "on wetclutch simulate only")
    if not (permeability >= 0 and math.isfinite(permeability)):
        raise InputError(f"--permeability must be >= 0, found {permeability:g} m2")
    if slip_coefficient is not None and not (slip_coefficient >= 0
                                             and math.isfinite(slip_coefficient)):
        raise InputError(f"--slip-coefficient must be >= 0, found {slip_coefficient:g}")
    if thermal_step is not None and not (thermal_step > 0 and math.isfinite(thermal_step)):
        raise InputError(f"--thermal-step must be positive, found {thermal_step:g} s")
    if thermal_tolerance is not None and not (thermal_tolerance > 0
                                              and math.isfinite(thermal_tolerance)):
        raise InputError(f"--thermal-tolerance must be positive, found {thermal_tolerance:g} K")
    if duration is not None and not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"--duration must be positive, found {duration:g} s")
    ff = FlowFactors(flow_factors) if flow_factors is not None else None
    contact = contact_of(ff, greenwood_williamson)
    gw = greenwood_williamson
    lining = Lining(ff if gw is None else None, permeability, cfg.thickness["lining"],
                    slip_coefficient, sigma=gw[0] if gw is not None else None)
    mu = Friction(as_friction(friction, fitted=True).ds, hold_edges=True)
    eng = Engagement(cfg, mu, lining, contact, drive, apply, h0,
                     static_friction=static_friction)
    out = run(eng, start_temperature, thermal=thermal, thermal_step=thermal_step,
              thermal_tolerance=thermal_tolerance,
              duration=duration, progress=progress)
    return result_dataset(eng, out, start_temperature, thermal, sources or {})


def result_dataset(eng: Engagement, out: dict, start_temperature: float, thermal: bool,
                   sources: dict) -> xr.Dataset:
    """The labelled result of :func:`wetclutch.simulate.engagement.run` (see :func:`engage`).

    Parameters
    ----------
    eng : wetclutch.simulate.engagement.Engagement
        The engagement after its run.
    out : dict
        What :func:`wetclutch.simulate.engagement.run` returned.
    start_temperature : float
        [degC].
    thermal : bool
        Whether the thermal model was coupled.
    sources : dict
        Attribute name -> where an input came from.

    Returns
    -------
    xarray.Dataset
    """
    rows = out["samples"]
    t, s, w1, w2, energy_b, energy_v, force, p_c, tb, tv = rows.T
    t, keep = np.unique(t, return_index=True)
    s, w1, w2, energy_b, energy_v, force, p_c, tb, tv = (
        x[keep] for x in (s, w1, w2, energy_b, energy_v, force, p_c, tb, tv))
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = np.where(force > 0, p_c * eng.area / force, np.nan)
    result = out["result"]
    if result is None:
        hottest = np.full(t.size, start_temperature)
    else:
        hottest = np.interp(t, result.time, result.series["interface_temperature_max"])
    values = {"film_thickness": eng.lining.mean_gap(s), "separation": s,
              "contact_load_fraction": fraction, "contact_pressure": p_c,
              "slip_speed": w1 - w2, "torque": tb + tv, "torque_boundary": tb,
              "torque_viscous": tv, "interface_temperature_max": hottest,
              "energy": energy_b + energy_v, "axial_force": force}
    data = {k: ("time", np.asarray(v, float), {"units": VARIABLES[k][0],
                                               "long_name": VARIABLES[k][1]})
            for k, v in values.items()}
    coords = {"time": ("time", t, {"units": "s", "long_name": "time from the apply start"})}
    drive = eng.drive
    kinetic = 0.5 * drive.inertia * (drive.speed**2 - w1[-1] ** 2)
    if drive.inertia_2:
        kinetic -= 0.5 * drive.inertia_2 * w2[-1] ** 2
    heat = {} if result is None else {
        "energy_to_thermal_model": float(result.series["energy_generated"][-1])}
    attrs = {"kind": "engagement_result", "clutch": eng.cfg.name,
             "inertia": drive.inertia, "inertia_2": drive.inertia_2 or 0.0,
             "drive_torque": drive.drive_torque, "initial_speed": drive.speed,
             "initial_film": eng.h0, "contact_separation": eng.s_contact,
             "final_force": eng.apply.final, "apply_start": eng.apply.start,
             "permeability": eng.lining.permeability,
             "lining_thickness": eng.cfg.thickness["lining"],
             "contact_model": type(eng.contact).__name__,
             "thermal": int(thermal), **thermal_steps(out["steps"]),
             "start_temperature": start_temperature,
             "energy_dissipated": float(energy_b[-1] + energy_v[-1]),
             "kinetic_energy_lost": float(kinetic),
             "drive_work": float(drive.drive_torque * eng.y[5]), **heat,
             "warnings": json.dumps(out["warnings"]),
             "extrapolation": json.dumps(out["extrapolation"]), **sources}
    attrs.update(metrics(t, tb + tv, out["lockup"], eng.apply.start))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def thermal_steps(steps: dict | None) -> dict:
    """The thermal model's steps as attributes of the result.

    Parameters
    ----------
    steps : dict or None
        ``run``'s ``steps``: ``taken``, ``rejected``, ``smallest`` and ``largest`` [s], or
        ``tolerance`` [K] (0: a fixed step); None without the thermal model.

    Returns
    -------
    dict
        ``thermal_step`` [s] (the fixed step; 0 when error-controlled or without the
        thermal model), ``thermal_tolerance`` [K] (0 with a fixed step), ``thermal_steps``,
        ``thermal_steps_rejected``, ``thermal_step_min`` and ``thermal_step_max`` [s].
    """
    if steps is None:
        return {"thermal_step": 0.0, "thermal_tolerance": 0.0, "thermal_steps": 0,
                "thermal_steps_rejected": 0, "thermal_step_min": 0.0, "thermal_step_max": 0.0}
    fixed = steps["tolerance"] == 0
    return {"thermal_step": steps["largest"] if fixed else 0.0,
            "thermal_tolerance": steps["tolerance"], "thermal_steps": steps["taken"],
            "thermal_steps_rejected": steps["rejected"], "thermal_step_min": steps["smallest"],
            "thermal_step_max": steps["largest"]}


def metrics(t: np.ndarray, torque: np.ndarray, lockup: dict | None, start: float) -> dict:
    """Engagement time, peak and lock-up torque and the rooster-tail ratio.

    Parameters
    ----------
    t : numpy.ndarray
        Times [s].
    torque : numpy.ndarray
        Clutch torque [N m] at ``t``.
    lockup : dict or None
        ``{"time", "torque"}`` of the lock-up, None when the discs never locked.
    start : float
        When the applied force first exceeded 5 % of its last value [s].

    Returns
    -------
    dict
        ``engagement_time`` [s] (lock-up time less ``start``; NaN without lock-up),
        ``lockup_time`` [s], ``peak_torque`` [N m], ``lockup_torque`` [N m] and
        ``rooster_tail_ratio`` [1] (lock-up torque over the mean torque from ``start`` to
        lock-up), ``locked`` (1 or 0).
    """
    if lockup is None:
        return {"engagement_time": np.nan, "lockup_time": np.nan,
                "peak_torque": float(np.max(torque)), "lockup_torque": np.nan,
                "rooster_tail_ratio": np.nan, "locked": 0}
    t_lock = lockup["time"]
    inside = (t >= start) & (t <= t_lock)
    span = t[inside]
    mean = float(np.trapezoid(torque[inside], span) / (span[-1] - span[0])) \
        if span.size > 1 else float(lockup["torque"])
    return {"engagement_time": float(t_lock - start), "lockup_time": float(t_lock),
            "peak_torque": float(np.max(torque)), "lockup_torque": float(lockup["torque"]),
            "rooster_tail_ratio": float(lockup["torque"] / mean), "locked": 1}
