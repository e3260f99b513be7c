"""One run of the gap workflow on the demo's six traces, perturbed: the lists it concludes.

``python tests/gap_determinism_run.py FRICTION.nc SEED`` perturbs every numeric variable of the
six single-pair bronze_normal/lsc_fluid rig traces (all but paper E's) by a relative 1e-12
times a standard normal draw of ``numpy.random.default_rng(SEED)`` (``SEED`` -1:
unperturbed; the units and names kept), runs paper A's model against them as the demo does,
in this process alone, and prints the ``added``, ``discovered`` and ``ambiguous`` lists as
JSON. The BLAS threads are the caller's (``OPENBLAS_NUM_THREADS``):
``tests/test_gap_determinism.py`` runs it with one and with two.
"""

import json
import os
import sys
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch import wcdata
from wetclutch.simulate import Friction
from wetclutch.simulate._clutch import preset
from wetclutch.simulate._duty import trace_duty_name
from wetclutch.workflows.gap import close

DATASETS = Path(__file__).resolve().parents[1] / "datasets"
RELATIVE = 1e-12


def traces(seed: int) -> list[xr.Dataset]:
    manifest = json.loads((DATASETS / "manifest.json").read_text())
    rng = np.random.default_rng(seed) if seed >= 0 else None
    out = []
    for e in manifest:
        if (e["kind"], e["material"], e["fluid"]) != ("rig_trace", "bronze_normal", "lsc_fluid"):
            continue
        ds = wcdata.valid_samples(wcdata.read("rig_trace", DATASETS / e["path"]))
        if trace_duty_name(ds) == "paper_e":
            continue
        if rng is not None:
            for name, var in ds.data_vars.items():
                if np.issubdtype(var.dtype, np.floating):
                    ds[name] = var.copy(data=var.values * (1 + RELATIVE * rng.standard_normal(
                        var.shape)))
        out.append(ds)
    return out


def conclusions(friction: Path, seed: int) -> dict:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = close(preset("paper_a"), traces(seed), Friction(xr.load_dataset(friction)),
                       progress=print if os.environ.get("WETCLUTCH_GAP_LOG") else
                       (lambda _: None), workers=1)
    return {"added": report["added"],
            "discovered": [f"{d['channel']} ~ {d['driver']}" for d in report["discovered"]],
            "ambiguous": [[" + ".join(a["effects"]) for a in amb["accounts"]]
                          for amb in report["ambiguous"]],
            "gap_final": report["gap_final"], "noise_floor": report["noise_floor"]}


if __name__ == "__main__":
    print(json.dumps(conclusions(Path(sys.argv[1]), int(sys.argv[2]))))
