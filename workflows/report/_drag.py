"""The report's drag section: the pair's drag curves against the drag model.

Registered through the report-section mechanism (:mod:`wetclutch.workflows.report`); rendered
when the pair has ``drag_curve`` datasets. The model's factors are the pair's latest ``drag_fit``
(``wetclutch calibrate drag``); without one the section fits them to the curves on the spot
(with the ``rig`` preset's groove pattern and fluid laws) and says it did not store the fit.
"""

from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np

from wetclutch.calibration import curve_drag, fit_drag
from wetclutch.simulate import PRESETS, RPM, from_dict, preset
from wetclutch.simulate.drag import ML_MIN, DragFactors
from wetclutch.workflows.report._escape import md_code, md_text
from wetclutch.workflows.report._registry import Context, compare_column, section


def _clutch_of(fit):
    """The clutch a stored fit was made with (its configuration, so a TOML clutch too; a fit of
    0.1 names only its preset), else the ``rig`` preset."""
    if fit is None:
        return preset("rig")
    if "clutch" in fit.attrs:
        return from_dict(json.loads(fit.attrs["clutch"]), name=fit.attrs.get("preset", "custom"))
    name = fit.attrs.get("preset", "rig")
    return preset(name if name in PRESETS else "rig")


def _factors(fit, cfg, curves) -> tuple[DragFactors, dict, str]:
    if fit is not None:
        value = dict(zip(fit["param"].values.tolist(), fit["value"].values.tolist(),
                         strict=True))
        stderr = dict(zip(fit["param"].values.tolist(), fit["stderr"].values.tolist(),
                          strict=True))
        return DragFactors.from_fit(fit), {"value": value, "stderr": stderr}, \
            f"the stored fit {md_text(fit.attrs['store_id'])}"
    done = fit_drag(cfg, curves)
    return (DragFactors(done["value"]["demand_factor"], done["value"]["aerated_shear"]),
            done, "fitted here to the curves below (not stored: run `wetclutch calibrate drag`)")


@section("drag", "Drag of the open clutch", needs=("drag_curve",),
         missing="No drag curves for this pair.", order=127)
def drag(ctx: Context) -> None:
    """Section ``drag``: each drag curve of the pair with the fitted drag model.

    Measured and modelled drag torque against speed per curve, a table of the conditions, the
    breakup speeds, the measured and modelled peaks and the rms residual per curve; the factors
    with their standard errors. The numbers go to the sidecar as ``drag``.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    md = ctx.markdown
    curves = ctx.db.open_all(kind="drag_curve", material=ctx.material, fluid=ctx.fluid)
    if not curves:
        md("No drag curves for this pair.")
        return
    stored = ctx.latest("drag_fit")
    cfg = _clutch_of(stored)
    factors, fit, which = _factors(stored, cfg, curves)
    fig, ax = plt.subplots(figsize=(7, 4))
    rows, per_curve = [], []
    for k, c in enumerate(curves):
        a = c.attrs
        rpm = c["speed"].values / RPM
        sim = curve_drag(cfg, c, factors)
        model = sim["drag_torque"].values
        measured = c["drag_torque"].values
        label = (f"{a['clearance'] * 1e3:g} mm, {a['oil_flow'] / ML_MIN:g} mL/min, "
                 f"{a['oil_temperature']:g} degC")
        ax.plot(rpm, measured, ".", ms=2.5, color=f"C{k}")
        ax.plot(rpm, model, "-", color=f"C{k}", label=label)
        omega_b = sim.attrs["breakup_speed"]
        rms = float(np.sqrt(np.mean((model - measured) ** 2)))
        per_curve.append(rms)
        rows.append([label, int(a["gaps"]), omega_b / RPM, measured.max(), model.max(), rms,
                     a["store_id"]])
    ax.set(xlabel="relative speed [rpm]", ylabel="drag torque [N m]",
           title="drag curves (dots) and the drag model (lines)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    plt.show()
    ctx.table(["clearance, flow, oil", "gaps", "breakup (model) [rpm]", "peak measured [N m]",
               "peak model [N m]", "rms residual [N m]", "curve"], rows,
              formats=[None, None, ".0f", ".3f", ".3f", ".4f"])
    v, e = fit["value"], fit["stderr"]
    total = float(np.sqrt(np.mean(np.square(per_curve))))
    simulated = sum("simulated" in str(c.attrs.get("source_metadata", "")) for c in curves)
    evidence = (f" {simulated} of the curves say they were simulated (the shipped ones come "
                "from the documented generator, datasets/README.md): their agreement is a "
                "consistency check." if simulated else "")
    md(f"Factors ({which}; clutch {md_code(cfg.name)}): demand factor "
       f"**{v['demand_factor']:.4g} +- {e['demand_factor']:.2g}**, aerated shear "
       f"**{v['aerated_shear']:.4g} +- {e['aerated_shear']:.2g}**; rms residual "
       f"{total:.4f} N m. The model is `wetclutch.simulate.drag` (docs/drag.md).{evidence}")
    ctx.numbers["drag"] = {"factors": v, "stderr": e, "rms_residual": total,
                           "curves": len(curves)}
    ctx.verdict(f"drag: {len(curves)} curves, rms residual {total:.3f} N m")


compare_column("drag_residual", "drag: rms residual of the fit", section="drag", unit="N m",
               fmt=".3g", value=lambda n: n["drag"]["rms_residual"],
               note="calibrate drag's fit to the pair's drag curves")
