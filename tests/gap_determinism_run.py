"""One run of the demo's gap example on its store, the traces perturbed: the lists it concludes.

``python tests/gap_determinism_run.py STORE SEED`` reads the worked example's inputs from the
demo's store ``STORE`` (``wetclutch.workflows._demo.gap_example_inputs``: the pooled friction
surface and the six single-pair bronze_normal/lsc_fluid rig traces, in the store's order),
multiplies every numeric variable of the traces by ``1 + 1e-12 z``, ``z`` standard normal draws
of ``numpy.random.default_rng(SEED)`` (``SEED`` -1: unperturbed; names and units kept), runs
paper A's model against them as the demo does but in this process alone, and prints the
``added``, ``discovered`` and ``ambiguous`` lists and the final gap as JSON (with
``WETCLUTCH_GAP_LOG`` set, the workflow's lines first). The BLAS threads are the caller's
(``OPENBLAS_NUM_THREADS``).
"""

import json
import os
import sys
import warnings

import numpy as np
import xarray as xr

from wetclutch.simulate import Friction
from wetclutch.simulate._clutch import preset
from wetclutch.wcdata import Store
from wetclutch.workflows._demo import gap_example_inputs
from wetclutch.workflows.gap import close

RELATIVE = 1e-12


def perturbed(traces: list[xr.Dataset], seed: int) -> list[xr.Dataset]:
    if seed < 0:
        return traces
    rng = np.random.default_rng(seed)
    out = []
    for ds in traces:
        ds = ds.copy()
        for name, var in ds.data_vars.items():
            if np.issubdtype(var.dtype, np.floating):
                ds[name] = var.copy(data=var.values * (1 + RELATIVE * rng.standard_normal(
                    var.shape)))
        out.append(ds)
    return out


def conclusions(store: str, seed: int) -> dict:
    friction, traces = gap_example_inputs(Store(store))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = close(preset("paper_a"), perturbed(traces, seed), Friction(friction),
                       progress=print if os.environ.get("WETCLUTCH_GAP_LOG") else
                       (lambda _: None), workers=1)
    return lists(report)


def lists(report: dict) -> dict:
    """What must not depend on round-off, and the final gap."""
    return {"added": report["added"],
            "discovered": [f"{d['channel']} ~ {d['driver']}" for d in report["discovered"]],
            "ambiguous": [[a["label"] for a in amb["accounts"]] for amb in report["ambiguous"]],
            "gap_final": report["gap_final"]}


if __name__ == "__main__":
    print(json.dumps(conclusions(sys.argv[1], int(sys.argv[2]))))
