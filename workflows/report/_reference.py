"""The numbers that compare pairs: the ``reference`` section and the comparison page's columns
of the built-in sections.

The section states its conditions once, so that every pair is compared at the same ones: the
friction at 0.2 m/s and the median measured pressure at 40 and 80 degC (its fade between them),
and the reference duty, Case 1 of Marklund (2008), section A.3 (delta-omega rising from 1 to
100 rpm in 10 s) on the ``rig`` preset from 80 degC, at four forces.
"""

from __future__ import annotations

import warnings

import matplotlib.pyplot as plt
import numpy as np

from wetclutch.simulate import Friction, FrictionRangeWarning, describe_extrapolation
from wetclutch.workflows.report._products import (
    REFERENCE_FORCES,
    REFERENCE_START,
    reference_runs,
)
from wetclutch.workflows.report._registry import Context, compare_column, section

SPEED = 0.2                          # m/s: the stated speed of the friction's comparison
TEMPERATURES = (40.0, 80.0)          # degC: its fade from the first to the second
FORCES, START = REFERENCE_FORCES, REFERENCE_START   # the reference duty's (stored products)
FADE_FORCE = 10.3e3                  # N: the force of the torque fade


@section("reference", "Reference numbers for comparing pairs (0.2 m/s; Case 1 on the rig)",
         needs=("friction_surface",), order=105,
         missing="No friction surface: nothing to compare at the reference conditions.")
def reference(ctx: Context) -> None:
    """Section ``reference``: the pair at the conditions every pair is compared at.

    ``mu`` at 0.2 m/s and the median measured pressure at 40 and 80 degC and its fade between
    them, and on the reference duty (Case 1,
    section A.3, ``rig`` preset, from 80 degC) the peak interface temperature at 5, 10.3, 15
    and 20 kN and the torque's fade at 10.3 kN (1 - final / largest torque). They go to the
    sidecar as ``reference``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    ds = ctx.latest("friction_surface", pressure="pooled")
    if ds is None:
        md("No pooled friction surface of the standard sweeps: nothing to compare at the "
           "reference conditions.")
        return
    mu = Friction(ds)
    p = float(np.median(ds["sample_pressure"].values))
    v = np.linspace(ds.attrs["v_min"], ds.attrs["v_max"], 60)
    level = [float(mu(SPEED, T, p)) for T in TEMPERATURES]   # outside the fit: warned
    fade = 1.0 - level[1] / level[0]
    with warnings.catch_warnings():   # the curves span the fit; the duty's range is its own
        warnings.simplefilter("ignore", FrictionRangeWarning)
        curves = {f"curve_{T:.0f}": mu(v, T, p).tolist() for T in TEMPERATURES}
    runs = reference_runs(ctx.db, ctx.material, ctx.fluid)
    peaks = [float(r["interface_temperature_max"].max()) for r in runs.values()]
    torque = runs[FADE_FORCE]["torque"].values
    fade_torque = 1.0 - float(torque[-1]) / float(torque.max())
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    axes[0].plot(np.array(FORCES) / 1e3, peaks, "o-")
    axes[0].set(xlabel="axial force [kN]", ylabel="peak interface temperature [degC]",
                title=f"Case 1, rig preset, from {START:.0f} degC")
    r = runs[FADE_FORCE]
    axes[1].plot(r["time"], r["torque"])
    axes[1].set(xlabel="time [s]", ylabel="torque [N m]",
                title=f"Case 1 at {FADE_FORCE / 1e3:.1f} kN: torque fade {100 * fade_torque:.1f} %")
    fig.tight_layout()
    plt.show()
    at = f"at {SPEED} m/s, {p / 1e6:.1f} MPa"
    rows = [[f"mu {at}, 40 degC", level[0], "1", None],
            [f"mu {at}, 80 degC", level[1], "1", None],
            ["fade 40 -> 80 degC", 100 * fade, "%", None]]
    rows += [[f"Case 1 at {F / 1e3:.1f} kN: peak interface temperature", t, "degC", None]
             for F, t in zip(FORCES, peaks, strict=True)]
    rows.append([f"Case 1 at {FADE_FORCE / 1e3:.1f} kN: torque fade", 100 * fade_torque, "%",
                 None])
    beyond = describe_extrapolation(runs[FADE_FORCE].attrs["extrapolation"])
    if beyond:
        for row in (rows[3 + FORCES.index(FADE_FORCE)], rows[-1]):   # the 10.3 kN run's
            row[3] = f"extrapolated: {beyond}"
        for column in ("reference_peak", "torque_fade"):
            ctx.mark(column, f"beyond the friction's fitted range: {beyond}")
    outside = [T for T in TEMPERATURES if not ds.attrs["T_min"] <= T <= ds.attrs["T_max"]]
    if outside:
        text = (f"Eq. 7.1 evaluated at {', '.join(f'{T:g}' for T in outside)} degC, outside "
                f"the fitted {ds.attrs['T_min']:.0f}..{ds.attrs['T_max']:.0f} degC")
        for row in rows[:3]:
            row[3] = f"extrapolated: {text}"
        for column in ("mu_40", "fade"):
            ctx.mark(column, text)
    ctx.table(["number", "value", "unit", "note"], rows, formats=[None, ".4g"])
    md("The same conditions for every pair: the comparison page (`report --all`) puts these "
       "numbers side by side. The duty's temperatures are a prediction of the `rig` preset "
       "with this pair's friction, not a measurement.")
    ctx.numbers["reference"] = {
        "speed": SPEED, "pressure": p, "temperatures": list(TEMPERATURES),
        "mu_40": level[0], "mu_80": level[1], "fade": fade, "curve_speed": v.tolist(), **curves,
        "duty": f"case1, rig preset, from {START:g} degC", "forces": list(FORCES),
        "peak_temperature": peaks, "peak_temperature_fade_force": peaks[FORCES.index(
            FADE_FORCE)], "torque_fade": fade_torque, "fade_force": FADE_FORCE}
    ctx.verdict(f"mu(0.2 m/s, 40 degC) = {level[0]:.3f}, fade {100 * fade:.1f} % to 80 degC")


compare_column("mu_40", "mu at 0.2 m/s, 40 degC", section="reference", fmt=".4f", order=20,
               value=lambda n: n["reference"]["mu_40"],
               note="the pooled Eq. 7.1 fit at the median measured pressure")
compare_column("fade", "fade 40 to 80 degC", section="reference", unit="%", scale=100.0,
               fmt=".1f", order=20, value=lambda n: n["reference"]["fade"],
               note="1 - mu(80 degC) / mu(40 degC) at 0.2 m/s")
compare_column("friction_pressure", "at pressure", section="reference", unit="MPa",
               scale=1e-6, fmt=".2g", order=20, value=lambda n: n["reference"]["pressure"],
               note="the median pressure of the pair's pin-on-disc samples")
compare_column("shudder", "anti-shudder class", section="shudder",
               value=lambda n: n["shudder"], note="Fig. 3.5's class of the slope map")
compare_column("slope_min", "most negative d(mu)/dv", section="shudder", unit="s/m",
               fmt=".3g", value=lambda n: n["shudder_slope_min"],
               note="over the fitted speed and temperature range; positive: none negative")
compare_column("load_exponent", "load exponent n", section="load", fmt=".3f",
               value=lambda n: n["load_exponent_n"], note="mu ~ p^-n (section B.3.4)")
compare_column("permeability_bulk", "bulk permeability", section="permeability", unit="m2",
               value=lambda n: n["permeability_summary"]["bulk"],
               note="the sealed, ungrooved specimen (Eq. C.3)")
compare_column("permeability_layer", "surface-layer permeability", section="permeability",
               unit="m2", value=lambda n: n["permeability_summary"]["surface_layer"],
               note="Eq. C.6 from the sealed and the steel specimens")
compare_column("Sa", "Sa", section="roughness", unit="um", scale=1e6, fmt=".3g",
               value=lambda n: n["roughness"]["Sa"])
compare_column("modulus", "Young's modulus", section="modulus", unit="GPa", scale=1e-9,
               fmt=".3g", value=lambda n: n["youngs_modulus"][0],
               note="at the largest load (section 6.1)")
compare_column("reference_peak", "peak interface temperature, Case 1 at 10.3 kN",
               section="reference", unit="degC", fmt=".1f",
               value=lambda n: n["reference"]["peak_temperature_fade_force"],
               note="the reference duty (Case 1, rig preset, from 80 degC): a prediction")
compare_column("torque_fade", "torque fade, Case 1 at 10.3 kN", section="reference", unit="%",
               scale=100.0, fmt=".1f", value=lambda n: n["reference"]["torque_fade"],
               note="1 - final / largest torque on the reference duty")
compare_column("trace_gap", "rig-trace gap", section="simulation", fmt=".3g",
               value=lambda n: n["simulation_gap"],
               note="simulation against the pair's rig traces (the section's combined gap)")
compare_column("gap_added", "what the gap workflow added", section="gap",
               value=lambda n: ", ".join(n["gap"]["added"] + n["gap"]["discovered"])
               or "nothing", note="read from its stored result, not rerun")
