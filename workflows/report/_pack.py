"""The report's pack section: per-interface temperatures of the pair's multi-disc pack runs.

Registered through the report-section mechanism (:mod:`wetclutch.workflows.report`); rendered
when the store holds simulation results of the pair (``wetclutch simulate ... --store DIR
--record``). It reads the stored results and never reruns them; those without a pack (the
interfaces smeared into one) are listed as such.
"""

from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np

from wetclutch.simulate import describe_extrapolation
from wetclutch.workflows.report._escape import md_text, mpl_text
from wetclutch.workflows.report._registry import Context, compare_column, section


@section("pack", "Multi-disc pack: temperature and torque per interface", needs=("simulation",),
         missing="No stored simulation for this pair (`wetclutch simulate ... --record`).",
         order=128)
def pack(ctx: Context) -> None:
    """Section ``pack``: each stored pack result of the pair, interface by interface.

    The hottest temperature of every interface against time, and a table per result of each
    interface's peak temperature, final torque, axial force and heat generated; the hottest
    interface and its lead over the coolest go to the sidecar as ``pack`` and to the verdict.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    results = ctx.db.open_all(kind="simulation", material=ctx.material, fluid=ctx.fluid)
    packs = [r for r in results if "interface" in r.dims]
    if not packs:
        md(f"The {len(results)} stored simulation(s) of this pair smear their interfaces into "
           "one (no pack): run `wetclutch simulate ... --pack --store DIR --record`.")
        return
    fig, axes = plt.subplots(1, len(packs), figsize=(6 * len(packs), 3.6), squeeze=False)
    numbers = []
    for ax, ds in zip(axes[0], packs, strict=True):
        t = ds["time"].values
        hottest = ds["interface_temperature_max"]
        peaks = hottest.max("time").values
        for k in ds["interface"].values:
            ax.plot(t, hottest.sel(interface=k), lw=1, label=f"interface {k}")
        ax.plot(t, ds["temperature"], "k--", lw=1, label="thermocouple")
        spline = (json.loads(ds.attrs["pack"]) or {}).get("spline_friction", 0.0)
        ax.set(xlabel="time [s]", ylabel="hottest interface temperature [degC]",
               title=mpl_text(f"{ds.attrs['preset']}, {ds.attrs['duty']}, "
                              f"{float(ds['axial_force'].max()) / 1e3:.1f} kN, "
                              f"spline mu {spline:g}"))
        ax.legend(fontsize=7, ncol=2)
        hot = int(np.argmax(peaks))
        rows = [[k, peaks[k], float(ds["interface_torque"][-1, k]),
                 float(ds["interface_force"][-1, k]) / 1e3,
                 float(ds["interface_energy_generated"][-1, k]) / 1e3]
                for k in range(peaks.size)]
        beyond = describe_extrapolation(ds.attrs.get("extrapolation", "[]"))
        if beyond:
            md(f"**Extrapolated** ({md_text(ds.attrs['store_id'])}): the friction was "
               f"evaluated beyond its fitted range: {md_text(beyond)}. Its numbers below lean "
               "on Eq. 7.1 outside the measurements; measure the pair there to trust them.")
        md(f"**{md_text(ds.attrs['store_id'])}**{' (extrapolated)' if beyond else ''} "
           f"({peaks.size} interfaces, 0 at the piston; ends: "
           f"{md_text(json.loads(ds.attrs['pack'])['ends'])}):")
        ctx.table(["interface", "peak temperature [degC]", "final torque [N m]",
                   "axial force [kN]", "heat generated [kJ]"], rows, name="result",
                  formats=[None, ".1f", ".1f", ".2f", ".2f"])
        numbers.append({"id": ds.attrs["store_id"], "duty": ds.attrs["duty"],
                        "interfaces": int(peaks.size), "peaks": peaks.tolist(),
                        "hottest_interface": hot,
                        "spread": float(peaks.max() - peaks.min()),
                        "extrapolation": beyond})
    fig.tight_layout()
    plt.show()
    worst = max(numbers, key=lambda n: max(n["peaks"]))
    md(f"Hottest: interface {worst['hottest_interface']} of {md_text(worst['id'])} at "
       f"**{max(worst['peaks']):.1f} degC**, {worst['spread']:.1f} K above the coolest of its "
       "pack. The model is the multi-disc pack of `wetclutch.simulate.thermal` (docs/pack.md): "
       "the stack on one axisymmetric grid, the spline friction by the plate-by-plate force "
       "recursion.")
    ctx.numbers["pack"] = numbers
    marked = "; ".join(f"{n['id']}: {n['extrapolation']}" for n in numbers if n["extrapolation"])
    if marked:
        ctx.mark("pack_peak", f"beyond the friction's fitted range ({marked})")
    ctx.verdict(f"pack: interface {worst['hottest_interface']} hottest at "
                f"{max(worst['peaks']):.1f} degC, +{worst['spread']:.1f} K"
                + (" (extrapolated)" if worst["extrapolation"] else ""))


compare_column("pack_peak", "pack: hottest interface's peak", section="pack", unit="degC",
               fmt=".1f", value=lambda n: max(max(p["peaks"]) for p in n["pack"]),
               note="of the pair's stored pack results (simulate --pack --record)")
