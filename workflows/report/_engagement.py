"""The report's engagement section: the pair's engagement traces against the engagement model.

Registered through the report-section mechanism (:mod:`wetclutch.workflows.report`); rendered
when the pair has ``engagement_trace`` datasets. The model needs the pair's high-speed friction
fit (``calibrate friction --high-speed``, else the pooled one with the range warning), the
material's flow factors and its bulk permeability; where one is missing the traces are shown
alone with a line naming what is missing.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from wetclutch.simulate import RPM
from wetclutch.workflows.gap._engagement import trace_gap
from wetclutch.workflows.report._products import engagement_runs
from wetclutch.workflows.report._registry import Context, compare_column, section


@section("engagement", "Engagement (squeeze film, contact and drive line)",
         needs=("engagement_trace",), missing="No engagement traces for this pair.", order=125)
def engagement(ctx: Context) -> None:
    """Section ``engagement``: each engagement trace of the pair with the engagement model.

    Measured and simulated torque and slip speed against time (the rig preset's clutch, the
    trace's inertia, initial slip, logged force and initial film), a table of the lock-up times,
    peak torques and rooster-tail ratios, and the gap over torque and slip (as the gap
    workflow's engagement check computes it); the numbers go to the sidecar as ``engagement``. A
    consistency check where the traces come from the shipped generator. The runs are stored
    products (``engagement_runs``).

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    runs, missing, which = engagement_runs(ctx.db, ctx.material, ctx.fluid)
    if not runs:
        md("No engagement traces for this pair.")
        return
    fig, axes = plt.subplots(len(runs), 1, figsize=(7, 2.8 * len(runs)), squeeze=False)
    rows, numbers = [], {}
    for ax, (tr, sim) in zip(axes[:, 0], runs, strict=True):
        t = tr["time"].values - tr["time"].values[0]
        ax.plot(t, tr["torque"], ".", ms=1.5, color="k", label="measured torque")
        speed = ax.twinx()
        speed.plot(t, tr["slip_speed"] / RPM, ".", ms=1, color="0.6")
        speed.set_ylabel("slip [rpm]")
        ax.set(xlabel="time [s]", ylabel="torque [N m]",
               title=f"{float(tr['axial_force'].max()) / 1e3:.2f} kN, inertia "
                     f"{tr.attrs['inertia']:g} kg m2")
        if missing:
            continue
        ax.plot(sim["time"], sim["torque"], "C0", label="model torque")
        speed.plot(sim["time"], sim["slip_speed"] / RPM, "C0--")
        g = trace_gap(tr, sim)
        numbers[tr.attrs["store_id"]] = {**g, "peak_torque": sim.attrs["peak_torque"],
                                         "rooster_tail_ratio": sim.attrs["rooster_tail_ratio"]}
        rows.append([float(tr["axial_force"].max()) / 1e3, g["lockup_time_measured"],
                     g["lockup_time_model"], float(tr["torque"].max()),
                     sim.attrs["peak_torque"], sim.attrs["rooster_tail_ratio"], g["gap"],
                     g["noise_floor"], tr.attrs["store_id"]])
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    plt.show()
    if missing:
        md(f"The engagement model needs {', '.join(missing)} of this pair: traces shown alone.")
        ctx.verdict(f"{len(runs)} engagement traces, not simulated")
        return
    ctx.table(["force [kN]", "lock-up measured [s]", "lock-up model [s]",
               "peak measured [N m]", "peak model [N m]", "rooster tail", "gap", "noise floor",
               "trace"], rows, formats=[".2f", ".3f", ".3f", ".1f", ".1f", ".2f", ".4f", ".4f"])
    total = float(np.sqrt(np.mean([v["gap"] ** 2 for v in numbers.values()])))
    md(f"Friction: {which}. Gap over torque and slip: **{total:.4f}** (a consistency check on "
       "the shipped traces, which the same model generated).")
    ctx.numbers["engagement"] = {"traces": numbers, "gap": total}
    ctx.verdict(f"engagement gap {total:.3f}")


compare_column("engagement_gap", "engagement gap", section="engagement", fmt=".3g",
               value=lambda n: n["engagement"]["gap"],
               note="the engagement model against the pair's engagement traces")
