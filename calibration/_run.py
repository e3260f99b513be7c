"""Calibration from a store: select the datasets, fit, store the fitted dataset with its lineage.

A thin orchestrator over the pure fitting modules, used by the command line and the demo.
"""

from __future__ import annotations

import inspect
import json
from dataclasses import dataclass

import numpy as np
import xarray as xr

from wetclutch.calibration._cooling_flow import cooling_flow_dataset, fit_cooling_flow
from wetclutch.calibration._drag import drag_fit_dataset, fit_drag
from wetclutch.calibration._errors import CalibrationError
from wetclutch.calibration._fitted import fitted_attrs, parents_of
from wetclutch.calibration._friction import (
    Held,
    Samples,
    SurfaceFit,
    design_of,
    fit_label,
    fit_surface,
    flooded_samples,
    load_dependence,
    load_held,
    surface_dataset,
)
from wetclutch.calibration._lineage import store_fit
from wetclutch.calibration._matrix import fit_matrix
from wetclutch.calibration._modulus import modulus_dataset
from wetclutch.calibration._permeability import Skipped, permeability_dataset
from wetclutch.calibration._roughness import layer_thickness, level_plane, roughness_dataset
from wetclutch.simulate import as_friction, load_clutch, trace_duty_name
from wetclutch.simulate.film import flow_factor_table
from wetclutch.wcdata import Record, Store, data_digest


@dataclass
class Calibrated:
    """A stored fitted dataset with a one-line summary of the fit.

    Parameters
    ----------
    dataset : xarray.Dataset
        The fitted dataset, with its ``store_id``.
    record : Record
        Its catalog record.
    summary : str
        One line for people: the main results and the id it was stored as.
    """

    dataset: xr.Dataset
    record: Record
    summary: str


def _opened(store: Store, **query) -> list[xr.Dataset]:
    """The datasets of the query in id order: a fit's result does not depend on when its
    inputs were ingested (the catalog lists them by time)."""
    return sorted(store.open_all(**query), key=lambda ds: ds.attrs["store_id"])


def flooded_sweeps(store: Store, material: str, fluid: str, sweep: str = "standard"
             ) -> list[xr.Dataset]:
    """The pair's flooded ``pin_on_disc`` sweeps of one kind.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.
    sweep : str
        ``"standard"`` (to about 0.5 m/s, paper B) or ``"high_speed"`` (to the sliding speeds
        of an engagement).

    Returns
    -------
    list of xarray.Dataset

    Raises
    ------
    CalibrationError
        None in the store.
    """
    datasets = [ds for ds in _opened(store, kind="pin_on_disc", material=material, fluid=fluid)
                if ds.attrs.get("lubrication") == "flooded"
                and ds.attrs.get("sweep", "standard") == sweep]
    if not datasets:
        what = "flooded" if sweep == "standard" else "flooded high-speed"
        raise CalibrationError(f"no {what} pin-on-disc data for {material}/{fluid} in the store",
                               file=str(store.root))
    return datasets


def pressure_levels(datasets: list[xr.Dataset], tolerance: float = 0.1) -> list[float]:
    """The distinct nominal pressures [Pa] of the datasets (medians, merged within 10 %).

    Parameters
    ----------
    datasets : list of xarray.Dataset
        ``pin_on_disc`` datasets.
    tolerance : float, optional
        Relative step above the previous level that starts a new level. Default 0.1.

    Returns
    -------
    list of float
        The levels [Pa], increasing; each the lowest median of its group.
    """
    levels: list[float] = []
    for p in sorted(float(np.median(ds["nominal_pressure"].values)) for ds in datasets):
        if not levels or p > levels[-1] * (1 + tolerance):
            levels.append(p)
    return levels


def _summary(fit: SurfaceFit, ds: xr.Dataset, where: str) -> str:
    a3, a3_err = fit.a[2], fit.stderr[2]
    a3_text = f"{a3:.3g} +- {a3_err:.2g} s/m" if fit.free[2] else f"{a3:.3g} s/m (held)"
    text = (f"friction_surface {ds.attrs['material']}/{ds.attrs['fluid']} {where}: "
            f"{fit.samples.v.size} samples, rmse {fit.rmse:.2e}, a3 = {a3_text}")
    if ds.attrs["held"] != "none":
        text += f"; held, not fitted: {ds.attrs['held']}"
    if ds.attrs["jointly_identifiable"] != "none":
        text += f"; jointly identifiable only: {ds.attrs['jointly_identifiable']}"
    if "load_exponent_n" in ds.attrs:
        text += (f"; load exponent n = {ds.attrs['load_exponent_n']:.4f} +- "
                 f"{ds.attrs['load_exponent_n_stderr']:.1g}, largest load difference "
                 f"{100 * ds.attrs['load_difference_max']:.1f} % "
                 f"(pooled {'adequate' if ds.attrs['pooled_adequate'] else 'NOT adequate'})")
    return text


def _load(samples: Samples, pooled: SurfaceFit, sweep: str) -> tuple[dict | None, list[Held]]:
    """The load dependence of a pooled fit (section B.3.4), or the load exponent held with its
    reason when the pressures cannot identify it (one pressure, or none sharing a temperature).
    Each per-pressure fit holds what its own samples cannot identify."""
    levels = pressure_levels(samples.sources)
    held = load_held(samples, levels)
    if held is not None:
        return None, [held]
    per = {}
    for p in levels:
        sub = flooded_samples(samples.sources, p, sweep=sweep)
        per[p] = fit_surface(sub, design=design_of(sub))
    return load_dependence(per, pooled, p_ref=float(np.median(levels))), []


def friction_settings(pressure: float | None, sweep: str = "standard") -> dict:
    """The settings that name a friction fit: its pressure level (three significant digits:
    a new sweep a little off the level is the same fit, redone) or ``"pooled"``, and its
    sweeps.

    Parameters
    ----------
    pressure : float or None
        Nominal pressure [Pa]; None pools the pressures.
    sweep : str
        ``"standard"`` or ``"high_speed"``.

    Returns
    -------
    dict
    """
    level = "pooled" if pressure is None else float(f"{pressure:.3g}")
    return {"pressure": level, "sweep": sweep}


def calibrate_friction(store: Store, material: str, fluid: str,
                       pressure: float | None = None, sweep: str = "standard") -> Calibrated:
    """Fit Eq. 7.1 at one ``pressure`` [Pa], or pooled over all pressures (with the load
    dependence of section B.3.4 attached), and store the ``friction_surface`` dataset.

    Parameters
    ----------
    store : Store
        The store with the flooded ``pin_on_disc`` data; the fit is added to it.
    material, fluid : str
        The pair to calibrate.
    pressure : float, optional
        Nominal pressure [Pa] to fit at (within 10 %); None pools all pressures.
    sweep : str
        ``"standard"`` sweeps (the default) or the ``"high_speed"`` ones, for engagements; the
        fit's ``sweep`` attribute says which.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No flooded data for the pair (at that pressure), or a fit that cannot be trusted.
    """
    datasets = flooded_sweeps(store, material, fluid, sweep)
    samples = flooded_samples(datasets, pressure, sweep=sweep)
    # a partial design (one temperature, one load, a narrow speed range) fits what it
    # identifies and holds the rest, each with its reason
    fit = fit_surface(samples, design=design_of(samples))
    load, held = _load(samples, fit, sweep) if pressure is None else (None, [])
    ds = surface_dataset(fit, material=material, fluid=fluid, pressure=pressure,
                         parents=parents_of(samples.sources), load=load, held=held)
    ds.attrs["sweep"] = sweep
    ds.attrs["label"] = fit_label(pressure, sweep, fit.design)
    record = store_fit(store, ds, "friction", friction_settings(pressure, sweep))
    where = "pooled" if pressure is None else f"at {pressure / 1e6:.3g} MPa"
    if sweep != "standard":
        where += f", {sweep.replace('_', '-')} sweeps"
    return Calibrated(ds, record, _summary(fit, ds, where) + f"; stored as {record.id}")


def friction_fits(store: Store, material: str, fluid: str) -> list[Calibrated]:
    """Every friction fit of a pair: Eq. 7.1 at each pressure level and pooled over them (the
    pooled fit last), and the high-speed sweeps' pooled fit where the pair has them.

    Parameters
    ----------
    store : Store
        The store with the pair's ``pin_on_disc`` data; the fits are added to it.
    material, fluid : str
        The pair.

    Returns
    -------
    list of Calibrated
        In the order fitted.

    Raises
    ------
    CalibrationError
        No flooded data for the pair, or a fit that cannot be trusted.
    """
    flooded = flooded_sweeps(store, material, fluid)
    done = [calibrate_friction(store, material, fluid, p)
            for p in [*pressure_levels(flooded), None]]
    if any(r.conditions.get("sweep") == "high_speed" and
           r.conditions.get("lubrication") == "flooded"
           for r in store.records(kind="pin_on_disc", material=material, fluid=fluid)):
        done.append(calibrate_friction(store, material, fluid, sweep="high_speed"))
    return done


def calibrate_matrix(store: Store, material: str, fluid: str, *,
                     c4_slope_high: float | None = None,
                     c4_slope_low: float | None = None) -> Calibrated:
    """Fit the Eq. A.13 matrix over every pressure and temperature and store it.

    Parameters
    ----------
    store : Store
        The store with the flooded ``pin_on_disc`` data; the fit is added to it.
    material, fluid : str
        The pair to calibrate.
    c4_slope_high, c4_slope_low : float, optional
        d(mu)/dT [1/degC] applied to C4 above / below the measured temperatures; fitted when
        not given (the slope of the outermost temperature cells at 0.3 m/s).

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No flooded data for the pair, or no cell that can be fitted.
    """
    datasets = flooded_sweeps(store, material, fluid)
    samples = flooded_samples(datasets)
    ds = fit_matrix(samples, material=material, fluid=fluid, parents=parents_of(samples.sources),
                    c4_slope_high=c4_slope_high, c4_slope_low=c4_slope_low)
    record = store_fit(store, ds, "matrix", {"c4_slope_high": c4_slope_high,
                                             "c4_slope_low": c4_slope_low})
    t = ds["temperature"].values
    summary = (f"friction_matrix {material}/{fluid}: {ds.attrs['label']} ({t[0]:g}..{t[-1]:g} "
               f"degC), largest cell rmse {np.nanmax(ds['rmse'].values):.2e}, C4 slope above "
               f"{ds.attrs['C4_slope_high']:.2e} /degC ({ds.attrs['C4_slope_source']}), "
               f"{ds.attrs['jointly_identifiable_cells']} cells with C1, C2 only jointly "
               "identifiable")
    if ds.attrs["held"] != "none":
        summary += f"; held, not fitted: {ds.attrs['held']}"
    return Calibrated(ds, record, summary + f"; stored as {record.id}")


def _material_level(store: Store, kind: str, material: str) -> list[xr.Dataset]:
    datasets = _opened(store, kind=kind, material=material)
    if not datasets:
        raise CalibrationError(f"no {kind} data for {material} in the store",
                               file=str(store.root))
    return datasets


def calibrate_roughness(store: Store, material: str) -> Calibrated:
    """Roughness of the material's first topography (by id), stored as ``roughness``.

    Parameters
    ----------
    store : Store
        The store with the ``topography`` data; the result is added to it.
    material : str
        The material.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No topography of the material, or one that is empty or flat.
    """

    ds = roughness_dataset(_material_level(store, "topography", material)[0])
    record = store_fit(store, ds, "roughness", {})
    v = {k: float(ds[k]) for k in ("Sa", "Sq", "Ssk", "Sku", "Sz", "Ra", "Rt", "Rsk")}
    summary = (f"roughness {material}: Sa {v['Sa'] * 1e6:.1f} um, Sq {v['Sq'] * 1e6:.1f} um, "
               f"Ssk {v['Ssk']:.2f}, Sku {v['Sku']:.1f}, Sz {v['Sz'] * 1e6:.0f} um; profiles Ra "
               f"{v['Ra'] * 1e6:.1f} um, Rt {v['Rt'] * 1e6:.0f} um, Rsk {v['Rsk']:.2f}; surface "
               f"layer {ds.attrs['layer_thickness'] * 1e6:.1f} um; stored as {record.id}")
    return Calibrated(ds, record, summary)


def _skipped_note(segments: list[dict]) -> str:
    """`` (skipped: pump off 0-58 s, tare at 812 s)`` for a log with skipped segments."""
    if not segments:
        return ""
    return " (skipped: " + ", ".join(str(Skipped(**s)) for s in segments) + ")"


def calibrate_permeability(store: Store, material: str) -> Calibrated:
    """K of every permeability log of the material; the surface layer uses the thickness of
    the material's topography (bearing ratio) when one is stored.

    Parameters
    ----------
    store : Store
        The store with the ``permeability`` logs; the result is added to it.
    material : str
        The material.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No permeability log of the material, or one that cannot be analysed.
    """

    logs = _material_level(store, "permeability", material)
    topo = _opened(store, kind="topography", material=material)
    layer = None
    if topo:
        t = topo[0]
        layer = layer_thickness(level_plane(t["height"].values, t["x"].values, t["y"].values))
    ds = permeability_dataset(logs, material=material, layer_thickness=layer)
    record = store_fit(store, ds, "permeability", {})
    skipped = json.loads(ds.attrs["skipped_segments"])
    parts = [f"{s} {k:.3g} +- {e:.1g} m2" + _skipped_note(segments) for s, k, e, segments in
             zip(ds["specimen"].values, ds["permeability"].values,
                 ds["permeability_stderr"].values, skipped, strict=True)]
    summary = f"permeability {material}: " + "; ".join(parts)
    if "surface_layer_permeability" in ds.attrs:
        summary += (f"; surface layer ({ds.attrs['surface_layer_thickness'] * 1e6:.0f} um) "
                    f"{ds.attrs['surface_layer_permeability']:.3g} m2")
    if "groove_factor" in ds.attrs:
        summary += f"; grooved/plain {ds.attrs['groove_factor']:.3f}"
    if ds.attrs["held"] != "none":
        summary += f"; not identified: {ds.attrs['held']}"
    return Calibrated(ds, record, summary + f"; stored as {record.id}")


def calibrate_modulus(store: Store, material: str) -> Calibrated:
    """Young's modulus of the lining from the material's first compression test (by id).

    Parameters
    ----------
    store : Store
        The store with the ``compression`` data; the result is added to it.
    material : str
        The material.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No compression test of the material, or one the modulus cannot be fitted to.
    """

    ds = modulus_dataset(_material_level(store, "compression", material)[0])
    record = store_fit(store, ds, "modulus", {})
    a = ds.attrs
    e, e_err = a["youngs_modulus_at_max_load"], a["youngs_modulus_at_max_load_stderr"]
    summary = (f"modulus {material}: E = {e / 1e9:.1f} +- {e_err / 1e9:.1f} GPa at "
               f"{a['pressure_at_max_load'] / 1e6:.2f} MPa (lining shortening "
               f"{a['lining_shortening_max'] * 1e6:.2f} um against the machine's +-4 um: "
               f"{100 * e_err / e:.0f} % standard error); stored as {record.id}")
    return Calibrated(ds, record, summary)


def calibrate_cooling_flow(store: Store, material: str, fluid: str, friction: xr.Dataset,
                           preset: str = "rig", trace_ids: list[str] | None = None
                           ) -> Calibrated:
    """Fit Eq. A.12's a..e to the pair's rig traces (all of them unless ``trace_ids``) with the
    preset's model, and store the ``cooling_flow`` dataset.

    Traces of the ``paper_e`` duty are left out unless named in ``trace_ids``.

    Parameters
    ----------
    store : Store
        The store with the ``rig_trace`` data; the result is added to it.
    material, fluid : str
        The pair to calibrate.
    friction : xarray.Dataset
        A fitted ``friction_surface`` or ``friction_matrix`` dataset of the pair.
    preset : str, optional
        The model preset (``"rig"``, ``"paper_a"``, ``"paper_e"``); the
        ``interface_cooling_flow`` effect is switched on if it is off. Default ``"rig"``.
    trace_ids : list of str, optional
        Store ids of the traces to fit; all the pair's traces when None.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No rig traces.
    """
    if trace_ids:
        traces = [store.open(t) for t in trace_ids]
    else:
        traces = [ds for ds in _opened(store, kind="rig_trace", material=material, fluid=fluid)
                  if trace_duty_name(ds) != "paper_e"]
    if not traces:
        raise CalibrationError(f"no rig traces for {material}/{fluid} in the store",
                               file=str(store.root))
    cfg = load_clutch(preset)
    if "interface_cooling_flow" not in cfg.effects:
        cfg = cfg.with_effects({**cfg.effects, "interface_cooling_flow": {}})
    fit = fit_cooling_flow(cfg, traces, as_friction(friction))
    ds = cooling_flow_dataset(fit, traces, material=material, fluid=fluid, preset=cfg.name)
    ds.attrs["clutch"] = json.dumps(cfg.raw)
    source = store.record(friction.attrs["store_id"]) if "store_id" in friction.attrs else None
    record = store_fit(store, ds, "cooling-flow",
                       {"preset": cfg.name, "clutch": cfg.raw, "traces": trace_ids,
                        "friction": None if source else data_digest(friction)},
                       extra=(source,) if source else ())
    values = ", ".join(f"{n} = {fit['value'][n]:.3g}" for n in fit["value"])
    summary = (f"cooling_flow {material}/{fluid} ({cfg.name}, {len(traces)} traces): {values}; "
               f"thermocouple lag {fit['tau']:.2f} s; thermocouple rmse {fit['rmse_before']:.2f} "
               f"-> {fit['rmse_after']:.2f} K; "
               f"identifiable: {ds.attrs['identifiable']}; not identifiable: "
               f"{ds.attrs['not_identifiable']}; stored as {record.id}")
    return Calibrated(ds, record, summary)


def calibrate_flow_factors(store: Store, material: str, fluid: str, modulus: float, *,
                           hardness: float | None = None, h_min: float | None = None,
                           progress=None) -> Calibrated:
    """Flow factors (E.31-E.35) of the material's first topography (by id), plane-levelled,
    against a smooth separator with contact modulus ``modulus`` E* [Pa]; stored as
    ``flow_factors`` under the pair (the fluid's viscosity enters only when the factors are used).

    Parameters
    ----------
    store : Store
        The store with the ``topography`` data; the result is added to it.
    material, fluid : str
        The pair the factors are stored under.
    modulus : float
        Contact modulus E* of lining and separator [Pa].
    hardness : float, optional
        Plasticity pressure p_p [Pa] (Eq. E.30c); None is purely elastic.
    h_min : float, optional
        Gap cutoff [m] for the torque factors; the flow-factor solver's default when None.
    progress : callable, optional
        Called with the fraction of the separations done after each one.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No topography of the material, or flow factors that cannot be computed (e.g. a
        plasticity pressure below the lightest load of the table).
    """


    topo = _material_level(store, "topography", material)[0]
    x, y = topo["x"].values, topo["y"].values
    z = level_plane(topo["height"].values, x, y)
    try:
        ds = flow_factor_table(z, float(x[1] - x[0]), float(y[1] - y[0]), modulus,
                               hardness=hardness, h_min=h_min, progress=progress)
    except ValueError as err:  # e.g. a plasticity pressure below the table's lightest load
        raise CalibrationError(f"flow factors of {material}: {err}",
                               file=topo.attrs.get("source_file")) from None
    ds.attrs.update(fitted_attrs("flow_factors", material, fluid, parents_of([topo])))
    record = store_fit(store, ds, "flow-factors", {"modulus": modulus, "hardness": hardness,
                                                   "h_min": h_min})
    s, a = ds["separation"].values, ds["contact_area_fraction"].values
    full = ds.isel(separation=-1)
    summary = (f"flow_factors {material}/{fluid}: {s.size} separations {s[0] * 1e6:.1f}.."
               f"{s[-1] * 1e6:.1f} um, contact area {100 * a.min():.1f}..{100 * a.max():.1f} %, "
               f"up to {ds['contact_pressure'].values.max() / 1e6:.3g} MPa; full film "
               f"B11/h^3 {float(full['B11'] / full['mean_gap'] ** 3):.2f}, B22/h^3 "
               f"{float(full['B22'] / full['mean_gap'] ** 3):.2f}; h_min "
               f"{ds.attrs['h_min'] * 1e6:.2g} um; stored as {record.id}")
    return Calibrated(ds, record, summary)


def calibrate_drag(store: Store, material: str, fluid: str, preset: str = "rig",
                   contact_angle: float | None = None) -> Calibrated:
    """Fit the drag model's factors to the pair's ``drag_curve`` data and store the
    ``drag_fit``.

    Parameters
    ----------
    store : Store
        The store with the drag curves; the result is added to it.
    material, fluid : str
        The pair.
    preset : str, optional
        The clutch preset (or CLUTCH.toml) whose groove pattern and fluid laws the curves'
        discs have; the curves' own radii replace its. Default ``"rig"``.
    contact_angle : float, optional
        The oil's contact angle [deg], held fixed; None: no capillary pressure.

    Returns
    -------
    Calibrated

    Raises
    ------
    CalibrationError
        No drag curves, or a fit that does not determine its factors.
    """
    curves = _opened(store, kind="drag_curve", material=material, fluid=fluid)
    if not curves:
        raise CalibrationError(f"no drag curves for {material}/{fluid} in the store",
                               file=str(store.root))
    cfg = load_clutch(preset)
    fit = fit_drag(cfg, curves, contact_angle=contact_angle)
    ds = drag_fit_dataset(fit, curves, material=material, fluid=fluid, preset=cfg.name)
    ds.attrs["clutch"] = json.dumps(cfg.raw)   # a TOML clutch is rebuilt from it (the report)
    record = store_fit(store, ds, "drag", {"clutch": cfg.raw, "contact_angle": contact_angle})
    v, e = fit["value"], fit["stderr"]
    summary = (f"drag_fit {material}/{fluid} ({cfg.name}, {len(curves)} curves, {fit['points']} "
               f"points): demand factor {v['demand_factor']:.4g} +- {e['demand_factor']:.2g}, "
               f"aerated shear {v['aerated_shear']:.4g} +- {e['aerated_shear']:.2g}; rms "
               f"residual {fit['rms']:.3g} N m ({100 * fit['rms_relative']:.1f} % of the largest "
               f"drag); stored as {record.id}")
    if fit["at_bound"]:
        summary += (f"\n  warning: {', '.join(fit['at_bound'])} ended on its bound, where the "
                    "standard error does not hold (the curves may not determine it)")
    return Calibrated(ds, record, summary)



MATERIAL_LEVEL = ("roughness", "permeability", "modulus")
WHAT = ("friction", "matrix", *MATERIAL_LEVEL, "cooling-flow", "flow-factors", "drag")


def calibrate(store: Store | str, what: str, material: str, fluid: str | None = None,
              **options) -> Calibrated:
    """Fit one model to the datasets of a store and store the fit: ``wetclutch calibrate WHAT``.

    Parameters
    ----------
    store : Store or str
        The store, or its folder.
    what : str
        ``friction`` (Eq. 7.1; ``pressure`` [Pa] or, without it, pooled over the pressures;
        ``sweep="high_speed"`` for the engagement sweeps), ``matrix`` (Eq. A.13;
        ``c4_slope_high``, ``c4_slope_low``), ``roughness``, ``permeability``, ``modulus`` (of
        the material; ``fluid`` is not needed), ``cooling-flow`` (Eq. A.12; ``friction`` and
        ``preset``), ``flow-factors`` (Eqs. E.31-E.35; ``modulus`` [Pa], ``hardness``,
        ``h_min``, ``progress``) or ``drag`` (``preset``, ``contact_angle``).
    material : str
        The friction material.
    fluid : str, optional
        The fluid of the pair (needed by every fit but the material-level ones).
    **options
        The fit's options, as listed under ``what``.

    Returns
    -------
    Calibrated
        The fitted dataset, its catalog record and a one-line summary.

    Raises
    ------
    CalibrationError
        An unknown ``what``, a pair fit without ``fluid``, or a fit that cannot be trusted.
    """
    if what not in WHAT:
        raise CalibrationError(f"unknown fit {what!r}; fits: {', '.join(WHAT)}")
    store = store if isinstance(store, Store) else Store(store)
    if what in MATERIAL_LEVEL:
        fit = {"roughness": calibrate_roughness, "permeability": calibrate_permeability,
               "modulus": calibrate_modulus}[what]
        _check_options(fit, what, options, ("store", "material"))
        return fit(store, material, **options)
    if not fluid:
        raise CalibrationError(f"calibrate {what} fits a material/fluid pair: give the fluid")
    fit = {"friction": calibrate_friction, "matrix": calibrate_matrix,
           "cooling-flow": calibrate_cooling_flow, "flow-factors": calibrate_flow_factors,
           "drag": calibrate_drag}[what]
    _check_options(fit, what, options, ("store", "material", "fluid"))
    return fit(store, material, fluid, **options)


def _check_options(fit, what: str, options: dict, positional: tuple[str, ...]) -> None:
    """An option the fit does not take is refused, naming the ones it does."""
    taken = [p for p in inspect.signature(fit).parameters if p not in positional]
    unknown = sorted(set(options) - set(taken))
    if unknown:
        raise CalibrationError(f"calibrate {what} takes no {', '.join(unknown)}; its options: "
                               f"{', '.join(taken) or 'none'}")
