"""What the commands print: one function per kind of result, text in, text out."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from wetclutch.simulate import describe_extrapolation
from wetclutch.wcdata import KINDS


def summary(ds: xr.Dataset) -> str:
    """One line describing a canonical dataset: sizes and the range of each schema variable.

    Parameters
    ----------
    ds : xarray.Dataset
        A canonical lab dataset (``attrs["kind"]`` one of the schema kinds).
    """
    kind = KINDS[ds.attrs["kind"]]
    sizes = ", ".join(f"{n} {d}" for d, n in ds.sizes.items())
    if "run" in ds.coords:
        sizes += f" in {np.unique(ds['run'].values).size} runs"
    ranges = []
    for spec in kind.variables:
        if spec.name in ds.data_vars and spec.name not in ("x", "y"):
            v = np.asarray(ds[spec.name].values, dtype=float)
            if np.isfinite(v).any():
                ranges.append(f"{spec.name} {np.nanmin(v):.4g}..{np.nanmax(v):.4g} "
                              f"{spec.units}")
    return f"{kind.name} ok: {sizes}; " + "; ".join(ranges)


def ingested(path: str, result) -> str:
    """What ``ingest`` did with one file.

    Parameters
    ----------
    path : str
        The lab file.
    result : wetclutch.wcdata.IngestResult
        What :meth:`wetclutch.wcdata.Store.ingest` returned.
    """
    note = {"unchanged": "already in the store, unchanged",
            "repaired": "already in the store; its rotten copy repaired from these bytes"}.get(
        result.status, "ingested")
    return f"{path}: {note} as {result.record.id}" + (f"; {result.notice}" if result.notice
                                                      else "")


def simulation(ds: xr.Dataset, out: str, duty: str, band: int) -> str:
    """The summary of a simulation result: steps, final torque and temperatures, energy, and
    the sector model's and the band's extras.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`wetclutch.simulate.run`.
    out : str
        Where it was written.
    duty : str
        The duty's name.
    band : int
        Friction parameter sets of the uncertainty band (0: none).
    """
    lines = [f"{out}: {ds.attrs['preset']} {duty}, {ds.attrs['steps']} steps of "
             f"{ds.attrs['time_step']:.3g} s; final torque {float(ds['torque'][-1]):.1f} N m, "
             f"temperature {float(ds['temperature'][-1]):.1f} degC (interface max "
             f"{float(ds['interface_temperature_max'].max()):.1f} degC); energy generated "
             f"{float(ds['energy_generated'][-1]):.0f} J"]
    effects = json.loads(ds.attrs.get("effects", "{}"))
    lines.append(f"effects on: {', '.join(effects) or 'none (effects = [])'}")
    beyond = describe_extrapolation(ds.attrs.get("extrapolation", "[]"))
    if beyond:
        lines.append(f"EXTRAPOLATED beyond the friction's fitted range: {beyond}")
    if "interface" in ds.dims:
        peaks = ds["interface_temperature_max"].max("time").values
        torque = ds["interface_torque"].isel(time=-1).values
        hot = int(np.argmax(peaks))
        lines.append(f"pack of {peaks.size} interfaces (0 at the piston): peak temperatures "
                     f"{', '.join(f'{x:.1f}' for x in peaks)} degC, hottest interface {hot}; "
                     f"final torques {', '.join(f'{x:.1f}' for x in torque)} N m")
    if "pad_temperature_max" in ds:
        lines.append(f"sector model: pads up to {float(ds['pad_temperature_max'].max()):.1f} "
                     f"degC, groove oil {float(ds['groove_temperature_mean'][-1]):.1f} degC and "
                     f"core {float(ds['core_temperature_mean'][-1]):.1f} degC at the end")
    if band:
        width = float((ds["temperature_band_high"] - ds["temperature_band_low"]).max())
        torque = float((ds["torque_band_high"] - ds["torque_band_low"]).max())
        lines.append(f"friction-uncertainty band ({band} samples): temperature up to "
                     f"{width:.2f} K wide, torque up to {torque:.2f} N m wide")
    return "\n".join(lines)


def engagement(ds: xr.Dataset, out: str) -> str:
    """The summary of an engagement: time to lock-up, torques, energy and the hottest interface.

    Parameters
    ----------
    ds : xarray.Dataset
        An ``engagement_result`` (:func:`wetclutch.simulate.engagement.engage`).
    out : str
        Where it was written.
    """
    a = ds.attrs
    head = (f"{out}: {a['clutch']}, {a['initial_speed'] * 30 / np.pi:.0f} rpm,"
            f" {a['inertia']:g} kg m2, {a['final_force']:.0f} N")
    beyond = describe_extrapolation(a.get("extrapolation", "[]"))
    mark = f"\nEXTRAPOLATED beyond the friction's fitted range: {beyond}" if beyond else ""
    if not a["locked"]:
        return (f"{head}: no lock-up within {float(ds['time'][-1]):.3g} s; peak torque "
                f"{a['peak_torque']:.1f} N m, {a['energy_dissipated']:.0f} J dissipated{mark}")
    return (f"{head}: lock-up after {a['engagement_time']:.3f} s; peak torque "
            f"{a['peak_torque']:.1f} N m, lock-up torque {a['lockup_torque']:.1f} N m (rooster "
            f"tail {a['rooster_tail_ratio']:.2f}); {a['energy_dissipated']:.0f} J dissipated "
            f"(kinetic energy lost {a['kinetic_energy_lost']:.0f} J); hottest interface "
            f"{float(ds['interface_temperature_max'].max()):.1f} degC{mark}")


def drag(ds: xr.Dataset, out: str) -> str:
    """The summary of a drag curve: breakup, peak and the drag at the top speed.

    Parameters
    ----------
    ds : xarray.Dataset
        A ``drag_result`` (:func:`wetclutch.simulate.drag.drag`).
    out : str
        Where it was written.
    """
    a = ds.attrs
    rpm = ds["speed_rpm"].values
    peak = int(np.argmax(ds["drag_torque"].values))
    return (f"{out}: {a['preset']}, {a['gaps']} gap{'s' if a['gaps'] > 1 else ''} of "
            f"{a['clearance'] * 1e3:g} mm, {a['oil_flow'] * 6e7:g} mL/min at "
            f"{a['oil_temperature']:g} degC: breakup at {a['breakup_speed_rpm']:.0f} rpm; peak "
            f"drag {a['peak_drag_torque']:.3g} N m at {rpm[peak]:.0f} rpm; "
            f"{float(ds['drag_torque'][-1]):.3g} N m ({float(ds['drag_power'][-1]):.3g} W) at "
            f"{rpm[-1]:.0f} rpm")


def engagement_gap(report: dict, json_path: str) -> str:
    """The summary of the engagement model's gap: one line per trace and the total.

    Parameters
    ----------
    report : dict
        What :func:`wetclutch.workflows.gap.engagement_gap` returned.
    json_path : str
        Where it was written.
    """
    lines = [f"  {r['trace']}: gap {r['gap']:.4f} (torque {r['torque']:.4f}, slip "
             f"{r['slip']:.4f}; noise {r['noise_floor']:.4f}); lock-up {r['lockup_time_model']:.3f}"
             f" s modelled, {r['lockup_time_measured']:.3f} s measured" for r in report["traces"]]
    return "\n".join([f"{json_path}: engagement model on {len(report['traces'])} traces, gap "
                      f"{report['gap']:.4f}, noise floor {report['noise_floor']:.4f}", *lines])


def gap(report: dict, json_path: str) -> str:
    """The verdict of the gap workflow in one line.

    Parameters
    ----------
    report : dict
        What :func:`wetclutch.workflows.gap.close` returned.
    json_path : str
        Where the report was written.
    """
    ambiguous = [f"{' or '.join(a['label'] for a in amb['accounts'])} (took "
                 f"{amb['chosen_label']})" for amb in report.get("ambiguous", [])]
    return (f"gap {report['gap_initial']:.4f} -> {report['gap_final']:.4f} (noise floor "
            f"{report['noise_floor']:.4f}); added: {', '.join(report['added']) or 'nothing'}; "
            + (f"ambiguous: {'; '.join(ambiguous)}; " if ambiguous else "")
            + f"not identifiable: {', '.join(report['not_identifiable']) or 'none'}; "
            f"{'UNEXPLAINED' if report['unexplained'] else 'explained'}; wrote {json_path}")


def screened(ds: xr.Dataset, out: str, total: int) -> str:
    """How many combinations a screen ran and how many failed.

    Parameters
    ----------
    ds : xarray.Dataset
        The results of :func:`wetclutch.workflows.run_screen`.
    out : str
        Where they were written.
    total : int
        Combinations in the screen.
    """
    return f"{out}: {total} combinations ({int((ds['error'] != '').sum())} failed)"


def rom_screened(ds: xr.Dataset) -> str:
    """The reduced model's part of a ``model = "rom"`` screen, in a line: its builds and the
    measured error of the sample against the acceptance limits.

    Parameters
    ----------
    ds : xarray.Dataset
        The results of a ``model = "rom"`` screen.

    Returns
    -------
    str
    """
    rom, e = json.loads(ds.attrs["rom"]), json.loads(ds.attrs["rom_error"])
    cached = sum(1 for b in rom["builds"] if b.get("cached"))
    built = sum(b.get("build_s", 0.0) for b in rom["builds"])
    t, p, lim = e["torque_rms_rel"], e["peak_temperature_abs"], e["limits"]
    verdict = "within the reduced model's limits" if e["within_limits"] else \
        "NOT within the reduced model's limits"
    return (f"reduced model ({rom['model']}): {len(rom['builds'])} geometries, {cached} from "
            f"the cache {rom['cache']}, {len(rom['builds']) - cached} built ({built:.1f} s); "
            f"{e['sampled']} sampled combinations on the full model ({e['failed']} failed): "
            f"torque error largest {100 * t['largest']:.3g} %, rms {100 * t['rms']:.3g} % "
            f"(limit {100 * lim['torque_rms_rel']:g} %); peak temperature error largest "
            f"{p['largest']:.3g} K, rms {p['rms']:.3g} K (limit "
            f"{lim['peak_temperature_abs']:g} K): {verdict}"
            + (f"; failures: {' | '.join(e['failures'])}" if e["failures"] else ""))


def contact(summary: dict, json_path: str, out: str | None) -> str:
    """One line per nominal pressure of a contact solution, and the files written.

    Parameters
    ----------
    summary : dict
        What :func:`wetclutch.simulate.film.contact_summary` returned.
    json_path : str
        Where the summary was written.
    out : str or None
        Where the fields were written, if anywhere.
    """
    lines = [f"{row['nominal_pressure'] / 1e6:.3g} MPa: contact area "
             f"{100 * row['contact_area_fraction']:.2f} %, mean separation "
             f"{row['mean_separation'] * 1e6:.2f} um, max pressure "
             f"{row['max_pressure'] / 1e6:.0f} MPa" for row in summary["by_pressure"]]
    lines.append(f"wrote {json_path}" + (f" and {out}" if out else ""))
    return "\n".join(lines)


def effects(described: list[dict]) -> str:
    """The effects, their models, source and parameters, as text.

    Parameters
    ----------
    described : list of dict
        What :func:`wetclutch.simulate.thermal.effects.describe` returned.
    """
    lines = []
    for e in described:
        if "broken" in e:
            lines.append(f"{e['name']}  BROKEN ({e['target']}, from {e['source']}): "
                         f"{e['broken']}")
            continue
        lines.append(f"{e['name']}  [{', '.join(e['models'])}; {e['source']}]\n"
                     f"    {e['meaning']}")
        for p in e["params"]:
            default = "resolved per run" if p["default"] is None else f"{p['default']:g}"
            lines.append(f"    {p['name']} = {default} {p['units']} "
                         f"({p['lower']:g}..{p['upper']:g})  {p['description']}")
    return "\n".join(lines)
