"""Benchmark: the reduced model on Case 2 against the full model it stands for, in one process.

Run: ``python benchmarks/bench_rom.py`` (``--quick``), or ``benchmarks/run_all.py``. For ``rig``
and ``paper_a`` on the axisymmetric model and ``paper_e`` on the grooved sector: the default
build (``rom build`` without options: forces 5-26 kN, 1-100 rpm, oil 70-90 degC) from the pooled
Eq. 7.1 fit of the shipped bronze_normal/lsc_fluid sweeps; Case 2 (Marklund 2008, section A.3)
at 20 kN from 80 degC. The peer is the full model on its default grid on the same duty; ours is
the reduced model in C (the FMU's code). Equal accuracy: the
reduced model's acceptance limits against that full model (2 % torque, 1 K), the measured
errors in the row. Best of 3 (quick: ``rig`` only); the build's time is an extra.
"""

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from timing import without_range_warnings  # noqa: E402

import wetclutch.wcdata  # noqa: E402
from wetclutch.calibration import fit_surface, flooded_samples, surface_dataset  # noqa: E402
from wetclutch.simulate import (  # noqa: E402  # noqa: E402
    RPM,
    case2,
    preset,  # noqa: E402
)
from wetclutch.simulate.rom import Envelope, build, check  # noqa: E402

DUTY = case2(20000.0, 80.0)


def friction():
    manifest = json.loads((ROOT / "datasets" / "manifest.json").read_text())
    entries = manifest["entries"] if isinstance(manifest, dict) else manifest
    sweeps = [wetclutch.wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"]) for e in entries
              if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
              and e["fluid"] == "lsc_fluid"]
    return surface_dataset(fit_surface(flooded_samples(sweeps)), material="bronze_normal",
                           fluid="lsc_fluid", pressure=None, parents=[])


def _run(quick: bool) -> dict:
    """The benchmark's result (``run_all.py``'s contract), through the reduced model's own
    acceptance check (``wetclutch.simulate.rom.check``: both timed best of 3, the errors on
    the same duty).

    Parameters
    ----------
    quick : bool
        ``rig`` only.

    Returns
    -------
    dict
    """
    fit = friction()
    cases = (("rig", "axisym"),) if quick else (
        ("rig", "axisym"), ("paper_a", "axisym"), ("paper_e", "sector3d"))
    rows, extra = [], {}
    for name, model_name in cases:
        t0 = time.perf_counter()
        rom = build(preset(name), fit, Envelope((5e3, 26e3), (1 * RPM, 100 * RPM), (70.0, 90.0)),
                    model_name=model_name)
        t_build = time.perf_counter() - t0
        res = check(rom, [DUTY])
        duty = res["duties"][0]
        rows.append({"name": f"reduced model, {name} ({model_name}), Case 2",
                     "ours_s": duty["rom_s"], "peer_s": duty["full_s"],
                     "ratio": duty["full_s"] / duty["rom_s"],
                     "ours_setting": f"{res['engine']}, {res['states']} of "
                                     f"{rom.attrs['full_states']} states, dt = "
                                     f"{rom.attrs['time_step']:g} s",
                     "peer_setting": f"full {model_name} model, default grid and step",
                     "accuracy": f"torque {100 * res['torque_rms_rel']:.2g} % rms, "
                                 f"thermocouple {res['thermocouple_max_abs']:.2g} K (limits 2 %, "
                                 "1 K)",
                     "met": bool(res["torque_rms_rel"] <= 0.02
                                 and res["thermocouple_max_abs"] <= 1.0)})
        extra[f"{name}_build"] = {"label": f"{name}: the reduced model's build",
                                  "time_s": t_build, "states": res["states"]}
    return {"title": "Reduced model (FMU code) against the full model",
            "peer": "the full thermal model the reduced model was built from, same duty",
            "peer_short": "full model", "rows": rows, "extra": extra,
            "criterion": "the reduced model within its acceptance limits of the full model "
                         "(2 % torque rms, 1 K thermocouple)"}


def run(quick: bool = False) -> dict:
    """The benchmark's result (``run_all.py``'s contract; quick: the small case)."""
    return without_range_warnings(_run, quick)


if __name__ == "__main__":
    from run_all import print_result
    print_result("rom", run(quick="--quick" in sys.argv))
