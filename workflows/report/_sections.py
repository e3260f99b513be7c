"""The built-in sections of a material/fluid report (see :mod:`wetclutch.workflows.report`).

Each section reads what the store holds for the pair (the fitted datasets the calibration
stored, the lab datasets, the rig traces), shows it as figures and tables, and says so where the
data does not exist. The key numbers go to the JSON sidecar beside the report, a one-line
verdict to the index.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wetclutch.calibration import draw_slope_map, lining_displacement, slope_map, starved_summary
from wetclutch.simulate import (
    RPM,
    SURFACE_PARAMS,
    Friction,
    FrictionRangeWarning,
    preset,
    trace_duty_name,
)
from wetclutch.simulate.film import FlowFactors, force_balance
from wetclutch.workflows.gap._close import Trace
from wetclutch.workflows.gap._model import trace_gap
from wetclutch.workflows.report._escape import md_code, md_text, mpl_text
from wetclutch.workflows.report._products import model_runs, rig_runs
from wetclutch.workflows.report._registry import Context, section

NO_FRICTION = ("No friction surface has been fitted for this pair "
               "(`wetclutch calibrate friction`).")
NO_TRACES = "No rig traces (or no friction surface) for this pair: nothing to compare."
NO_FLOW_FACTORS = "No flow factors for this material (`wetclutch calibrate flow-factors`)."


def _held_line(h: dict, verb: bool = True) -> str:
    """One held term of a fit (what, terms, verb, reason; ``hint`` follows) as Markdown text."""
    return (f"{md_text(h['what'])} ({md_text(', '.join(h['terms']))}) "
            + (f"{md_text(h.get('verb', 'held'))}: " if verb else "held: ")
            + md_text(h["reason"]))


@section("inventory", "Data inventory", order=10)
def inventory(ctx: Context) -> None:
    """Section ``inventory``: a table of the pair's lab datasets in the store.

    One row per dataset ingested from a lab file (kind, fluid, source file, when ingested,
    id, and the channels the reader derived rather than read: a sliding speed from a
    distance or a rotational speed, a friction force from mu); their number goes to the
    sidecar as ``datasets``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    rows = []
    for r in ctx.db.records(material=ctx.material, fluid=ctx.fluid):
        if r.source_file:
            rows.append([r.kind, r.fluid, Path(r.source_file).name, r.created, r.id,
                         _derived(ctx, r) or None])
    if not rows:
        md("No lab data for this pair in the store.")
        return
    ctx.table(["kind", "fluid", "source file", "ingested", "id", "derived channels"], rows)
    md("The nominal pressure, and the friction coefficient where the file logs the friction "
       "force, are derived in every pin-on-disc dataset; each derived variable says from what "
       "and how in its `derived_from` and `derivation` attributes.")
    ctx.numbers["datasets"] = len(rows)


ALWAYS_DERIVED = ("friction_coefficient", "nominal_pressure")


def _derived(ctx: Context, record) -> str:
    """The channels of a lab dataset its reader derived (beyond those every dataset derives)."""
    if record.kind != "pin_on_disc":
        return ""
    ds = ctx.db.open(record.id)
    return "; ".join(f"{n} from {v.attrs['derived_from']}" for n, v in ds.data_vars.items()
                     if "derived_from" in v.attrs and n not in ALWAYS_DERIVED)


@section("friction", "Friction surface (Eq. 7.1)",
         needs=("friction_surface",), missing=NO_FRICTION, order=20)
def friction(ctx: Context) -> None:
    """Section ``friction``: the pair's pooled friction surface (Eq. 7.1).

    ``mu`` against sliding speed at four temperatures with the prediction band (as in
    Fig. 7.7; at the measured temperatures when fewer than five were measured), ``mu`` against
    temperature at four speeds (the measured temperatures shaded), and the rms residual by
    speed and temperature region; then the samples and series fitted, the rmse, the ranges of
    validity (what was measured), the terms the design could not identify and held, with why
    and what would identify them, and the repeatability between series measured alike
    (paper B: below 0.004), or why it is not judged. The coefficients, their standard errors
    and the held terms go to the sidecar as ``friction_surface``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("friction_surface", pressure="pooled")
    if ds is None:
        md("No friction surface has been fitted for this pair "
            "(`wetclutch calibrate friction`).")
        return
    _friction_figure(ds)
    md(_friction_text(ds))
    held = _held(ds)
    ctx.numbers["friction_surface"] = {
        "id": ds.attrs["store_id"], "rmse": ds.attrs["rmse"],
        "value": dict(zip(SURFACE_PARAMS, map(float, ds["value"].values), strict=True)),
        "stderr": dict(zip(SURFACE_PARAMS, map(float, ds["stderr"].values), strict=True)),
        "held": [t for h in held for t in h["terms"]]}


def _held(ds) -> list[dict]:
    """The held terms a fit recorded (``held_terms``, JSON); none for a fit stored before."""
    return json.loads(ds.attrs.get("held_terms", "[]"))


def _clusters(ds) -> list[tuple[float, float]]:
    """The measured temperature clusters [degC]; the whole range for a fit stored before."""
    found = json.loads(ds.attrs.get("temperature_clusters", "[]"))
    return [tuple(c) for c in found] or [(ds.attrs["T_min"], ds.attrs["T_max"])]


def _plot_temperatures(ds) -> np.ndarray:
    """Four temperatures across the range, or each measured level when fewer than five."""
    clusters = _clusters(ds)
    if len(clusters) == ds.attrs.get("temperature_levels", 0) <= 4:   # discrete setpoints
        return np.array([0.5 * (lo + hi) for lo, hi in clusters])
    lo, hi = ds.attrs["T_min"], ds.attrs["T_max"]
    inset = min(5.0, (hi - lo) / 4)
    return np.linspace(lo + inset, hi - inset, 4)


def _plot_speeds(ds) -> np.ndarray:
    """Paper B's four speeds, or four across the measured ones where it measured fewer."""
    lo, hi = ds.attrs["v_min"], ds.attrs["v_max"]
    speeds = [x for x in (0.05, 0.15, 0.3, 0.45) if lo <= x <= hi]
    return np.array(speeds) if len(speeds) == 4 else np.linspace(lo, hi, 6)[1:-1]


def _measured(ds) -> np.ndarray:
    """The measured mu of the samples a friction fit was fitted to: its model at each sample
    less the sample's residual (model - measured), which the fit stores with the sample's
    speed, temperature and pressure (the parents' own values, in their order)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        model = Friction(ds)(ds["sample_speed"].values, ds["sample_temperature"].values,
                             ds["sample_pressure"].values)
    return model - ds["residual"].values


def _friction_figure(ds) -> plt.Figure:
    """mu(v) at the plotted temperatures with the band, mu(T) at four speeds with the measured
    temperatures shaded, each over the measured samples (black dots), and the rms residual by
    region; the figure is returned after it is shown."""
    mu = Friction(ds)
    v = np.linspace(ds.attrs["v_min"], ds.attrs["v_max"], 100)
    T = np.linspace(ds.attrs["T_min"], ds.attrs["T_max"], 100)
    p = float(np.median(ds["sample_pressure"].values))
    band = float(ds["prediction_band"].mean())
    held = {t for h in _held(ds) for t in h["terms"]}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    measured = _measured(ds)
    for ax, x, others in ((axes[0], ds["sample_speed"].values, "all temperatures"),
                          (axes[1], ds["sample_temperature"].values, "all speeds")):
        ax.plot(x, measured, ".", ms=1, color="k", alpha=0.3, rasterized=True, zorder=1,
                label=f"measured ({measured.size} samples, {others})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        for temp in _plot_temperatures(ds):
            curve = mu(v, temp, p)
            axes[0].plot(v, curve, label=f"fit at {temp:.0f} degC")
            axes[0].fill_between(v, curve - band, curve + band, alpha=0.15)
        for speed in _plot_speeds(ds):
            axes[1].plot(T, mu(speed, T, p), label=f"fit at {speed:.2g} m/s")
    for lo, hi in _clusters(ds):
        axes[1].axvspan(lo, hi, color="0.85", zorder=0)
    flat = " (T terms held: flat)" if "a4" in held else ""
    axes[0].set(xlabel="sliding speed [m/s]", ylabel="mu [-]",
                title=f"mu against v (Fig. 7.7), fit at {p / 1e6:.1f} MPa")
    axes[1].set(xlabel="temperature [degC] (measured: shaded)", ylabel="mu [-]",
                title=f"mu against T{flat}")
    for ax in axes[:2]:
        ax.legend(fontsize=8)
    rms = ds["residual_rms_region"].values
    mesh = axes[2].imshow(rms.T * 1e3, origin="lower", aspect="auto", cmap="viridis")
    axes[2].set(xticks=range(rms.shape[0]), yticks=range(rms.shape[1]),
                xticklabels=[f"{x:g}" for x in ds["speed_region_lower"].values],
                yticklabels=[f"{x:g}" if np.isfinite(x) else "below"
                             for x in ds["temperature_region_lower"].values],
                xlabel="speed region from [m/s]", ylabel="temperature region from [degC]",
                title="rms residual by region [1e-3]")
    fig.colorbar(mesh, ax=axes[2])
    fig.tight_layout()
    plt.show()
    return fig


def _friction_text(ds) -> str:
    """The friction section's text (Markdown) of a ``friction_surface`` dataset: the fit, its
    valid range, what it held and why, and the repeatability (or why it is not judged)."""
    a = ds.attrs
    clusters = _clusters(ds)
    between = "" if len(clusters) < 2 else \
        " (measured at " + ", ".join(f"{lo:.0f}-{hi:.0f}" for lo, hi in clusters) + \
        " degC; between them the fit interpolates)"
    text = (f"Pooled fit of {a['n_samples']} samples from {a['n_series']} series: "
            f"rmse {a['rmse']:.2e}; valid for {a['v_min']:.3g}-{a['v_max']:.3g} m/s, "
            f"{a['T_min']:.0f}-{a['T_max']:.0f} degC{between}, {a['p_min'] / 1e6:.1f}-"
            f"{a['p_max'] / 1e6:.1f} MPa.")
    held = _held(ds)
    if held:
        text += "\n\n**Held, not fitted** (the design does not identify them):\n\n" + \
            "\n".join(f"- {_held_line(h)}; {md_text(h['hint'])}." for h in held)
    spread = a.get("series_spread_max", float("nan"))
    note = a.get("series_spread_note", "at 60 degC, 0.05-0.4 m/s")
    if np.isfinite(spread):
        text += (f"\n\nRepeatability: the largest deviation of one series' fit from the mean "
                 f"of the series measured alike is {spread:.4f} (paper B: below 0.004; "
                 f"{md_text(note)}).")
    else:
        text += f"\n\nRepeatability {md_text(note)}."
    return text


@section("parameters", "Parameters with uncertainties and correlations",
         needs=("friction_surface",), missing=NO_FRICTION, order=30)
def parameters(ctx: Context) -> None:
    """Section ``parameters``: the coefficients ``a1`` to ``a9`` of Eq. 7.1 and their
    correlations.

    A table of each coefficient's value, standard error and relative error (a held one marked
    as held, with its value), the correlation matrix of the fitted ones, and the coefficients
    known only in combination.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("friction_surface", pressure="pooled")
    if ds is None:
        md("No friction surface: no parameters.")
        return
    cov = ds["covariance"].values
    held = {t for h in _held(ds) for t in h["terms"]}
    s = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(s, s)   # NaN (blank) in the rows of a held coefficient
    units = dict(u.split(" ", 1) for u in ds.attrs.get("units_by_param", "").split("; ") if u)
    rows = [[k, units.get(k), v, "held" if k in held else e,
             None if k in held or not v else abs(e / v) * 100]
            for k, v, e in zip(SURFACE_PARAMS, ds["value"].values, ds["stderr"].values,
                               strict=True)]
    ctx.table(["parameter", "unit", "value", "standard error", "relative [%]"], rows,
              formats=[None, None, ".5g", ".2g", ".2g"])
    fig, ax = plt.subplots(figsize=(5, 4))
    im = ax.imshow(corr, vmin=-1, vmax=1, cmap="RdBu")
    ax.set(xticks=range(9), yticks=range(9), xticklabels=SURFACE_PARAMS,
           yticklabels=SURFACE_PARAMS, title="correlation of the coefficients" +
           (" (held: blank)" if held else ""))
    fig.colorbar(im, ax=ax)
    plt.show()
    md(f"Known only in combination: {md_text(ds.attrs['jointly_identifiable'])}.")


@section("load", "Load dependence (section B.3.4)",
         needs=("friction_surface",), missing=NO_FRICTION, order=40)
def load(ctx: Context) -> None:
    """Section ``load``: the load dependence of the friction (section B.3.4).

    The largest difference of ``mu`` between the measured loads at each temperature (paper B:
    about 5 % at 30 degC), the load exponent ``n`` of ``mu ~ p^-n`` and whether one pooled
    surface is adequate; ``n`` goes to the sidecar as ``load_exponent_n`` and to the verdict.
    Where the pressures cannot identify it, why, and what would (marked on the comparison
    page).

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("friction_surface", pressure="pooled")
    if ds is None or "load_difference" not in ds:
        why = next((h for h in _held(ds) if h["terms"] == ["n"]), None) if ds else None
        if why is not None:   # the comparison page's dash says why in its legend
            ctx.mark("load_exponent", f"held: {why['reason']}")
        if why is None or why["reason"].startswith("one pressure"):
            md("Fewer than two pressures were measured: no load dependence can be shown." +
               (f" Load exponent n held: {md_text(why['reason'])}; {md_text(why['hint'])}."
                if why else ""))
        else:
            md(f"No load dependence can be shown: {md_text(why['reason'])}; "
               f"{md_text(why['hint'])}.")
        return
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.bar(ds["load_temperature"].values, 100 * ds["load_difference"].values, width=8)
    ax.axhline(5, color="r", ls="--", label="paper B: about 5 % at 30 degC")
    ax.set(xlabel="temperature [degC]", ylabel="largest difference between loads [%]")
    ax.legend(fontsize=8)
    plt.show()
    verdict = "adequate" if ds.attrs["pooled_adequate"] else "NOT adequate"
    md(f"Load exponent n of mu ~ p^-n: {ds.attrs['load_exponent_n']:.4f} +- "
        f"{ds.attrs['load_exponent_n_stderr']:.1g}; a pooled surface is {verdict} "
        f"({md_text(ds.attrs['pooled_adequate_rule'])}).")
    ctx.numbers["load_exponent_n"] = ds.attrs["load_exponent_n"]
    ctx.verdict(f"load exponent n = {ds.attrs['load_exponent_n']:.3f}")


@section("shudder", "Anti-shudder map",
         needs=("friction_surface",), missing=NO_FRICTION, order=50)
def shudder(ctx: Context) -> None:
    """Section ``shudder``: the anti-shudder map of the pooled friction surface.

    The friction-velocity slope ``d(mu)/dv`` over speed and temperature at the median sample
    pressure, and the pair's class after Fig. 3.5 (a positive slope damps shudder); the class
    goes to the sidecar as ``shudder`` and to the verdict, marked on the comparison page where
    the design held speed terms.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("friction_surface", pressure="pooled")
    if ds is None:
        md("No friction surface: no anti-shudder map.")
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        sm = slope_map(Friction(ds), float(np.median(ds["sample_pressure"].values)))
    fig, ax = plt.subplots(figsize=(6, 4))
    draw_slope_map(fig, ax, sm)
    plt.show()
    md(f"Class (Fig. 3.5): **{md_text(sm.attrs['classification'])}**.")
    speed = [h for h in _held(ds) if {"a2", "a7"} & set(h["terms"])]
    for h in speed:   # the slope is that of the speed terms fitted, not of Eq. 7.1's own
        md(f"The speed terms were not all fitted: {_held_line(h, verb=False)}.")
        for column in ("shudder", "slope_min"):
            ctx.mark(column, f"{h['what']} held: {h['reason']}")
    ctx.numbers["shudder"] = sm.attrs["classification"]
    ctx.numbers["shudder_slope_min"] = float(sm["friction_slope"].min())
    ctx.verdict(f"anti-shudder: {sm.attrs['classification']}")


@section("starved", "Starved-run endurance (paper D)", needs=("pin_on_disc",), order=60)
def starved(ctx: Context) -> None:
    """Section ``starved``: the starved pin-on-disc runs (paper D).

    ``mu`` against time for each run, and a table of each run's edge geometry, plateau level,
    time until ``mu`` has risen by 0.02, and final level.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    runs = [d for d in ctx.db.open_all(kind="pin_on_disc", material=ctx.material,
                                       fluid=ctx.fluid)
            if d.attrs.get("lubrication") == "starved"]
    if not runs:
        md("No starved runs for this pair.")
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    rows = []
    for d in runs:
        s = starved_summary(d)
        ax.plot(d["time"].values / 60, d["friction_coefficient"].values, lw=0.5,
                label=mpl_text(f"{s['edge']} edges"))
        rows.append([s["edge"], s["plateau"],
                     s["time_to_rise"] / 60 if np.isfinite(s["time_to_rise"]) else "never",
                     s["final_level"]])
    ax.set(xlabel="time [min]", ylabel="mu [-]", xlim=(0, 30))
    ax.legend(fontsize=8)
    plt.show()
    ctx.table(["edge", "plateau [-]", "rise by 0.02 after [min]", "final level [-]"], rows,
              formats=[None, ".3f", ".1f", ".3f"])


@section("permeability", "Permeability (paper C)", needs=("permeability_result",),
         missing="No permeability result for this material.", order=70)
def permeability(ctx: Context) -> None:
    """Section ``permeability``: the lining's permeability per specimen (paper C, Eq. C.3).

    The permeability ``K`` [m2] of each specimen with its standard error (bulk from the sealed
    specimens, total from those on steel; grooved ones in black) and, where fitted, the
    surface layer's, then what the specimens do not identify (a surface layer without a sealed
    or a steel specimen, Darcy's linearity from one pressure step) and what would; the values
    go to the sidecar as ``permeability``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("permeability_result")
    if ds is None:
        md("No permeability result for this material.")
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    names = [str(n) for n in ds["specimen"].values]
    ax.bar([mpl_text(n) for n in names], ds["permeability"].values,
           yerr=ds["permeability_stderr"].values,
           color=["k" if g else "C0" for g in ds["grooved"].values])
    ax.set(ylabel="K [m2]", yscale="log", title="bulk (sealed) and total (steel); grooved black")
    plt.setp(ax.get_xticklabels(), rotation=20, fontsize=8)
    plt.show()
    layer = ds.attrs.get("surface_layer_permeability")
    text = ", ".join(f"{md_text(n)} {k:.3g} m2" for n, k in zip(names, ds["permeability"].values,
                                                        strict=True))
    if layer:
        text += (f". Surface layer ({ds.attrs['surface_layer_thickness'] * 1e6:.0f} um): "
                 f"{layer:.3g} m2")
    md(text + ".")
    for h in _held(ds):
        md(f"{_held_line(h)}; {md_text(h['hint'])}.")
    ctx.numbers["permeability"] = dict(zip(names, map(float, ds["permeability"].values),
                                           strict=True))
    sealed = [float(k) for k, g, steel in zip(ds["permeability"].values, ds["grooved"].values,
                                              ds["counter_surface_steel"].values, strict=True)
              if not g and not steel]
    ctx.numbers["permeability_summary"] = {"bulk": sealed[0] if sealed else None,
                                           "surface_layer": layer}


@section("roughness", "Roughness and bearing ratio", needs=("roughness",),
         missing="No roughness result for this material.", order=80)
def roughness(ctx: Context) -> None:
    """Section ``roughness``: the material's roughness parameters and bearing-ratio curve.

    The Abbott-Firestone curve and a table of the areal (ISO 25178: ``Sa``, ``Sq``, ``Ssk``,
    ``Sku``, ``Sz``) and profile (ISO 4287: ``Ra``, ``Rq``, ``Rt``, ``Rsk``) parameters,
    heights in um; the values go to the sidecar as ``roughness`` as stored (heights in m).

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("roughness")
    if ds is None:
        md("No roughness result for this material.")
        return
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(100 * ds["bearing_ratio"].values, ds["height_level"].values * 1e6)
    ax.set(xlabel="material ratio [%]", ylabel="height [um]", title="Abbott-Firestone curve")
    plt.show()
    keys = ("Sa", "Sq", "Ssk", "Sku", "Sz", "Ra", "Rq", "Rt", "Rsk")
    ctx.table(["parameter", "value", "unit"],
              [[k, float(ds[k]) * (1 if ds[k].attrs["units"] == "1" else 1e6),
                "1" if ds[k].attrs["units"] == "1" else "um"] for k in keys],
              formats=[None, ".3g"])
    ctx.numbers["roughness"] = {k: float(ds[k]) for k in keys}


@section("modulus", "Young's modulus of the lining (section 6.1)", needs=("modulus",),
         missing="No modulus result for this material.", order=90)
def modulus(ctx: Context) -> None:
    """Section ``modulus``: the lining's Young's modulus against pressure (section 6.1).

    ``E`` [GPa] against nominal pressure with its standard-error band, the value at the
    largest load, and the lining's shortening against the machine precision; the value and
    its standard error go to the sidecar as ``youngs_modulus`` [Pa].

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("modulus")
    if ds is None:
        md("No modulus result for this material.")
        return
    fig, (measured, ax) = plt.subplots(1, 2, figsize=(10, 3.5))
    for test in _parents(ctx, ds, "compression"):
        _shortening(measured, test, ds.attrs)
    measured.set(xlabel="nominal pressure [MPa]", ylabel="lining shortening [um]",
                 title="compression test (machine subtracted) and the fitted law")
    measured.legend(fontsize=8)
    p = ds["pressure"].values / 1e6
    E = ds["youngs_modulus"].values / 1e9
    err = ds["youngs_modulus_stderr"].values / 1e9
    ax.plot(p, E, label="tangent modulus of the fit")
    ax.fill_between(p, E - err, E + err, alpha=0.3, label="+- 1 standard error")
    ax.set(xlabel="nominal pressure [MPa]", ylabel="E [GPa]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    plt.show()
    a = ds.attrs
    md(f"E = {a['youngs_modulus_at_max_load'] / 1e9:.1f} +- "
        f"{a['youngs_modulus_at_max_load_stderr'] / 1e9:.1f} GPa at "
        f"{a['pressure_at_max_load'] / 1e6:.2f} MPa; the lining shortens "
        f"{a['lining_shortening_max'] * 1e6:.2f} um against a machine precision of +-4 um.")
    ctx.numbers["youngs_modulus"] = [a["youngs_modulus_at_max_load"],
                                     a["youngs_modulus_at_max_load_stderr"]]


def _parents(ctx: Context, ds, kind: str) -> list:
    """The datasets of ``kind`` a fitted dataset was made from (its ``parents``), from the
    store; one the store no longer holds is left out."""
    ids = [p["id"] for p in json.loads(ds.attrs.get("parents", "[]"))]
    held = {r.id for r in ctx.db.records(kind=kind)}
    return [ctx.db.open(i) for i in ids if i in held]


def _shortening(ax, test, fit: dict) -> None:
    """A compression test's lining shortening against pressure (the points the modulus was
    fitted to: machine subtracted, load bins) and the fitted law
    ``delta0 + delta_max (p / p_max)^b``, its offset ``delta0`` the points' mean
    difference from the rest of the law (as the fit's own least-squares offset is)."""
    F, delta = lining_displacement(test)
    p = F / test.attrs["specimen_area"]
    law = fit["lining_shortening_max"] * (p / fit["pressure_at_max_load"]) ** \
        fit["strain_exponent"]
    offset = float(np.mean(delta - law))
    ax.plot(p / 1e6, delta * 1e6, ".", color="k",
            label=mpl_text(f"measured, {test.attrs.get('specimen', '')}"))
    ax.plot(p / 1e6, (offset + law) * 1e6, "-", label="fit: delta0 + delta_max (p/p_max)^b")


@section("flow_factors", "Flow factors of the lining (homogenized Reynolds equation, paper E)",
         needs=("flow_factors",), missing=NO_FLOW_FACTORS, order=100)
def flow_factors(ctx: Context, force: float = 10e3, rpm: float = 100.0,
                 temperature: float = 40.0) -> None:
    """Flow factors against separation and the film of the paper E clutch they give.

    Section ``flow_factors``: the flow factors of the homogenized Reynolds equation
    (Eqs. E.31 to E.35) against the separation, with the contact area and pressure; then the
    force balance of the paper E clutch (Table E.1, waffle pattern of Fig. E.3) at one
    operating point: separation, mean film, contact pressure, film load and hydrodynamic
    torque (section E.3: at most 1.5 N m). These go to the sidecar as ``flow_factors``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    force : float, optional
        The axial force of the operating point [N].
    rpm : float, optional
        The slip speed of the operating point [rpm].
    temperature : float, optional
        The oil temperature for its viscosity and density [degC].
    """
    md = ctx.markdown
    ds = ctx.latest("flow_factors")
    if ds is None:
        md("No flow factors for this material (`wetclutch calibrate flow-factors`).")
        return
    s = ds["separation"].values * 1e6
    h = ds["mean_gap"].values
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    ax = axes[0]
    ax.plot(s, ds["B11"] / h**3, label="B11 / h^3 (sliding)")
    ax.plot(s, ds["B22"] / h**3, label="B22 / h^3 (radial)")
    ax.plot(s, ds["C1"] / h, label="C1 / h (Couette)")
    ax.plot(s, 1 / (h * (ds["d"] + 3 * ds["e"])), label="1 / (h (d + 3e)) (shear)")
    ax.set(xlabel="separation [um]", ylabel="flow factor [1]", ylim=(0, None))
    ax.legend(fontsize=8, loc="center right")
    twin = ax.twinx()
    twin.plot(s, 100 * ds["contact_area_fraction"], "k--", label="contact area")
    twin.set_ylabel("contact area [%] (dashed)")
    loaded = ds["contact_pressure"].values > 0
    axes[1].semilogy(s[loaded], ds["contact_pressure"].values[loaded] / 1e6, "o-")
    axes[1].set(xlabel="separation [um]", ylabel="contact pressure [MPa]")
    fig.tight_layout()
    plt.show()
    cfg = preset("paper_e")
    fl = cfg.fluid
    eta = float(fl.viscosity(temperature))
    rho = fl.density(temperature)
    film = force_balance(cfg.pattern, FlowFactors(ds), force, eta, rpm * RPM, 0.0, rho,
                         net_area=cfg.net_area)
    a = ds.attrs
    md(f"Contact modulus E* {a['contact_modulus'] / 1e9:.2f} GPa, plasticity pressure "
        f"{'none (elastic)' if np.isnan(a['plasticity_pressure']) else a['plasticity_pressure']}"
        f", h_min {a['h_min'] * 1e6:.2g} um ({md_text(a['h_min_rule'])}); "
        f"{md_text(a['cell_axes'])}.\n\n"
        f"Paper E clutch (Table E.1, waffle of Fig. E.3) at {force / 1e3:g} kN, {rpm:g} rpm, "
        f"{temperature:g} degC (eta {eta * 1e3:.1f} mPa s): separation "
        f"{film.separation * 1e6:.1f} um, mean film {film.mean_gap * 1e6:.1f} um, contact "
        f"{film.contact_pressure / 1e6:.2f} MPa on the pads, film load {film.load:.3g} N, "
        f"hydrodynamic torque **{film.torque:.3f} N m** (section E.3: at most 1.5 N m).")
    ctx.numbers["flow_factors"] = {"id": a.get("store_id"), "h_min": a["h_min"],
                                   "separation": film.separation,
                                   "hydrodynamic_torque": film.torque}


@section("simulation", "Simulation against the rig traces (rig preset)",
         needs=("rig_trace",), missing=NO_TRACES, order=110)
def simulation(ctx: Context) -> None:
    """Section ``simulation``: the rig preset simulated against each of the pair's rig traces.

    For every trace but paper E's: measured and simulated torque and thermocouple temperature
    with the 95 % band of the friction fit (as Figs. A.8, A.12 and A.13 compare them), a table
    of the rms differences and the gap ``g_k`` of each trace (as the gap workflow computes it,
    without the nuisance fit), and the gap over all traces, which goes to the sidecar as
    ``simulation_gap`` and to the verdict. The simulations are stored products
    (``rig_runs``): made once for their inputs.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    runs = rig_runs(ctx.db, ctx.material, ctx.fluid)
    if not runs:
        md("No rig traces (or no friction surface) for this pair: nothing to compare.")
        return
    fig, axes = plt.subplots(len(runs), 2, figsize=(12, 2.6 * len(runs)), squeeze=False)
    rows, gaps = [], {}
    for row, (tr, sim) in enumerate(runs):
        t = tr["time"].values - tr["time"].values[0]
        for col, name in enumerate(("torque", "temperature")):
            ax = axes[row, col]
            ax.plot(t, tr[name].values, ".", ms=2, color="k", label="measured")
            ax.plot(sim["time"], sim[name], label="simulated")
            ax.fill_between(sim["time"], sim[f"{name}_band_low"], sim[f"{name}_band_high"],
                            alpha=0.3, label="95 % friction band")
            ax.set(ylabel=mpl_text(f"{name} [{sim[name].attrs['units']}]"), xlabel="time [s]")
        axes[row, 0].set_title(mpl_text(f"{trace_duty_name(tr)}, "
                                        f"{float(tr['axial_force'].mean()) / 1e3:.1f} kN"),
                               fontsize=9)
        axes[0, 0].legend(fontsize=7)
        dM = np.interp(t, sim["time"].values, sim["torque"].values) - tr["torque"].values
        dT = np.interp(t, sim["time"].values, sim["temperature"].values) - \
            tr["temperature"].values
        g = trace_gap(dM, dT, Trace(tr.attrs["store_id"], t, tr["torque"].values,
                                    tr["temperature"].values, tr["slip_speed"].values, tr))
        gaps[tr.attrs["store_id"]] = g
        rows.append([trace_duty_name(tr), float(tr["axial_force"].mean()) / 1e3,
                     np.sqrt(np.mean(dM**2)), np.sqrt(np.mean(dT**2)), g, tr.attrs["store_id"]])
    fig.tight_layout()
    plt.show()
    ctx.table(["duty", "force [kN]", "torque rms [N m]", "temperature rms [K]", "gap g_k",
               "trace"], rows, formats=[None, ".1f", ".2f", ".2f", ".4f"])
    total = float(np.sqrt(np.mean(np.square(list(gaps.values())))))
    md(f"Gap over the {len(runs)} traces (the gap metric): **{total:.4f}**.")
    ctx.numbers["simulation_gap"] = total
    ctx.verdict(f"rig-trace gap {total:.3f}")


@section("models", "Axisymmetric and sector models on the rig traces",
         needs=("rig_trace",), missing=NO_TRACES, order=120)
def models(ctx: Context) -> None:
    """The axisymmetric (paper A) and sector (paper E) models on the same rig traces.

    Section ``models``: for the Case 1 and paper E traces (with the ``rig`` and ``paper_e``
    presets), measured torque and thermocouple temperature against both models and the
    sector model's hottest pad, and a table of the rms differences and the hottest interface
    temperature [degC] of each model; the rms go to the sidecar as ``models``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    runs = model_runs(ctx.db, ctx.material, ctx.fluid)
    if not runs:
        md("No Case 1 or paper E rig traces (or no friction surface) for this pair.")
        return
    fig, axes = plt.subplots(len(runs), 2, figsize=(12, 2.6 * len(runs)), squeeze=False)
    rows, numbers = [], []
    for row, (tr, name, sims) in enumerate(runs):
        t = tr["time"].values - tr["time"].values[0]
        for col, var in enumerate(("torque", "temperature")):
            ax = axes[row, col]
            ax.plot(t, tr[var].values, ".", ms=2, color="k", label="measured")
            for model, sim in sims.items():
                ax.plot(sim["time"], sim[var], label=model)
            ax.set(ylabel=mpl_text(f"{var} [{tr[var].attrs.get('units', '')}]"),
                   xlabel="time [s]")
        axes[row, 1].plot(sims["sector3d"]["time"], sims["sector3d"]["pad_temperature_max"],
                          ":", label="sector3d, hottest pad")
        axes[row, 0].set_title(mpl_text(f"{trace_duty_name(tr)}, "
                                        f"{float(tr['axial_force'].mean()) / 1e3:.1f} kN "
                                        f"({name} preset)"), fontsize=9)
        for model, sim in sims.items():
            dT = np.interp(t, sim["time"].values, sim["temperature"].values) - \
                tr["temperature"].values
            dM = np.interp(t, sim["time"].values, sim["torque"].values) - tr["torque"].values
            peak = sim["pad_temperature_max"] if "pad_temperature_max" in sim else \
                sim["interface_temperature_max"]
            rows.append([trace_duty_name(tr), float(tr["axial_force"].mean()) / 1e3, model,
                         np.sqrt(np.mean(dM**2)), np.sqrt(np.mean(dT**2)), float(peak.max())])
            numbers.append({"trace": tr.attrs["store_id"], "model": model,
                            "temperature_rms": float(np.sqrt(np.mean(dT**2))),
                            "torque_rms": float(np.sqrt(np.mean(dM**2)))})
    axes[0, 0].legend(fontsize=7)
    axes[0, 1].legend(fontsize=7)
    fig.tight_layout()
    plt.show()
    ctx.table(["duty", "force [kN]", "model", "torque rms [N m]", "temperature rms [K]",
               "hottest interface [degC]"], rows, formats=[None, ".1f", None, ".2f", ".2f", ".1f"])
    md("Same inputs for both models. The sector model puts the friction heat on the pads only "
        "(about half the area), so the pads run hotter than the axisymmetric model's smeared "
        "interface; the oil in the grooves insulates the lining there, so more of the heat "
        "stays in the separator where the thermocouple is; the grooves' centrifugal oil flow "
        "(Eq. E.39) replaces the interface flow of Eq. A.12. The shipped rig traces were made by "
        "the sector model with the rig's sensors (datasets/README.md), so its smaller rms there "
        "is by construction, not a validation.")
    ctx.numbers["models"] = numbers


@section("gap", "What the model misses (gap workflow)", order=130)
def gap(ctx: Context) -> None:
    """Section ``gap``: what the gap workflow found the model misses for the pair.

    Reads ``gap_MATERIAL_FLUID.json`` in the report folder (written by ``wetclutch gap --json``
    or the demo; a note says how to run it otherwise) and shows the baseline, the effects
    added with their gaps and jointly refitted parameters, the discrepancy terms discovered,
    the noise floor, whether the gap is unexplained and the band's coverage
    (:func:`wetclutch.workflows.gap.close`); the key numbers go to the sidecar as ``gap`` and
    the verdict names what was added.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    path = Path(ctx.out) / f"gap_{ctx.material}_{ctx.fluid}.json"
    if not path.is_file():
        md("The gap workflow has not been run for this pair "
           f"({md_code(f'wetclutch gap --store ... --json {path.name}')}).")
        return
    rep = json.loads(path.read_text())
    md(f"Baseline: the {md_code(rep.get('preset', '?'))} preset with "
       f"{md_text(', '.join(rep['baseline_effects']) or 'no effects')}.")
    joint = rep.get("parameters", {})

    def value(effect, name, v):
        err = joint.get(f"{effect}.{name}", {}).get("stderr")
        return f"{name} = {v:.3g}" + (f" +- {err:.2g}" if err else "")

    rows = [[s["effect"], s["gap_before"], s["gap_after"],
             ", ".join(value(s["effect"], k, v) for k, v in s["parameters"].items())]
            for s in rep["steps"]]
    if rows:
        ctx.table(["added", "gap before", "gap after", "parameters (joint refit)"], rows,
                  name="added", formats=[None, ".4f", ".4f"])
    else:
        md("No library effect was added.")
    found = rep.get("discovered", [])
    if found:
        md("Physics outside the library (generic discrepancy terms):")
        ctx.table(["channel", "driver", "term", "also fits", "duty that would separate"],
                  [[d["channel"], d["driver"], d["description"], d.get("ambiguous_channel"),
                    (d.get("separating_duty") or {}).get("duty")] for d in found],
                  name="discovered")
    for amb in rep.get("ambiguous", []):
        md(f"These traces do not tell these accounts apart (BIC gains within "
           f"{rep['thresholds']['bic']:g} or held-out gaps within their errors, or the two "
           f"disagree); the simplest was taken ({amb['rule']}):")
        ctx.table(["account", "parameters", "BIC gain", "held-out gaps (error)", "taken"],
                  [[a["label"],
                    ", ".join(f"{k} = {v:.4g}" for k, v in a["parameters"].items()),
                    a["delta_bic"], " / ".join(f"{g:.4f} ({e:.4f})" for g, e in zip(
                        a["holdout_gap"], a["holdout_noise"], strict=True)),
                    "yes" if a["effects"] == amb["chosen"] else ""] for a in amb["accounts"]],
                  name="ambiguous", formats=[None, None, ".1f"])
        md(f"The duty that would separate them: {md_text(amb['separating_duty']['duty'])}.")
    md(f"Gap {rep['gap_initial']:.4f} -> {rep['gap_final']:.4f} against a noise floor of "
        f"{rep['noise_floor']:.4f}; not identifiable: "
        f"{md_text(', '.join(rep['not_identifiable']) or 'none')}; "
        f"{'**unexplained**' if rep['unexplained'] else 'explained to the noise'}.")
    if rep.get("band_coverage") is not None:
        md(f"Its nominal {100 * rep['band']['level']:.0f} % predictive band (parameters, noise "
           f"and model discrepancy, `simulate --band N --gap`) held "
           f"{100 * rep['band_coverage']:.1f} % of one fold's samples when its discrepancy was "
           "fitted on the other.")
    calibration = (rep.get("band") or {}).get("calibration")
    if calibration:
        fig, ax = plt.subplots(figsize=(4.5, 4))
        nominal = [100 * c["nominal"] for c in calibration]
        ax.plot(nominal, [100 * c["observed"] for c in calibration], "o-",
                label="observed on the held-out fold")
        ax.plot([40, 100], [40, 100], "k--", lw=1, label="nominal")
        ax.set(xlabel="nominal band level [%]", ylabel="samples inside [%]",
               title="band coverage (pooled over both folds)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        plt.show()
    for w in rep.get("nuisance_warnings", []):
        md(f"Warning: {md_text(w)}.")
    ctx.numbers["gap"] = {k: rep.get(k) for k in ("preset", "gap_initial", "gap_final",
                                                  "noise_floor", "added", "unexplained",
                                                  "band_coverage")}
    ctx.numbers["gap"]["ambiguous"] = [[a["label"] for a in amb["accounts"]]
                                       for amb in rep.get("ambiguous", [])]
    ctx.numbers["gap"]["discovered"] = [f"{d['channel']} ~ {d['driver']}" for d in found]
    ctx.verdict(f"the {rep.get('preset', '')} model misses ".replace("  ", " ")
                + (", ".join(rep["added"] + [f"a {d['channel']} term" for d in found])
                   or "nothing")
                + ("; unexplained" if rep["unexplained"] else ""))
