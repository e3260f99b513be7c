"""Benchmark: the model core against the first round's thermal models, and the second-order
interface advection against the first-order one.

Run: ``python benchmarks/bench_core.py [--quick]`` (or ``benchmarks/run_all.py``) from a git
checkout. The peer is the previous version: the first round's ``simulate`` package, taken from
git (commit ``BASELINE``, the last one before the model core; its modules import each other
relatively, so it imports under another name) into a temporary folder and imported beside
today's as ``simulate_baseline``, so both run in this process, interleaved, 30 times each (the
sector 3; quick: once); the medians are compared.

Rows, the same scheme on the same grid: the axisymmetric model (paper A, Case 2 at 25.3 kN from
77 degC, the first round's upwind advection) and the sector model (paper E, 0 -> 100 rpm in 10 s
at 20 kN, pads touching; quick: 0 -> 20 rpm in 2 s). Extra lines (full run only): the default
grid with today's van Leer faces and with the first round's upwind ones, their thermocouple
error against a converged solution (8x the cells, a 4x smaller step).
"""

import importlib
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from previous import SAME_K

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
import generate  # noqa: E402
from wetclutch.simulate import (  # noqa: E402
    RPM,
    DutyCycle,
    case2,
    preset,  # noqa: E402
)
from wetclutch.simulate.thermal import simulate_axisym as axisym  # noqa: E402
from wetclutch.simulate.thermal import simulate_sector as sector  # noqa: E402

BASELINE = "9676dfc"


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def baseline_package(where: Path):
    """The first round's ``simulate`` as the package ``simulate_baseline``, beside that
    round's ``wcdata`` (its top-level name then, which the baseline imports)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", BASELINE, "simulate",
                              "wcdata"], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(where, filter="data")
    (where / "simulate").rename(where / "simulate_baseline")
    sys.path.insert(0, str(where))
    return importlib.import_module("simulate_baseline")


def interleaved(runs: dict, n: int) -> dict[str, float]:
    times = {name: [] for name in runs}
    for _ in range(n):
        for name, func in runs.items():
            t0 = time.perf_counter()
            func()
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) for name, t in times.items()}


def with_grid(name: str, **grid):
    raw = preset(name).raw
    return preset(name, grid={**raw["grid"], **grid})


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        One run of each; else the medians of 30 interleaved runs and, as extra lines, the
        default grid's thermocouple error of the first round's scheme and of today's.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    n, n_sector, ramp = (1, 1, 2.0) if quick else (30, 3, 10.0)
    duty = case2(25300, 77)
    e20 = DutyCycle(np.array([0.0, ramp]), np.array([0.0, 10 * ramp]) * RPM, np.full(2, 20e3),
                    30.0, "paper_e")
    upwind, default = with_grid("paper_a", advection="upwind"), preset("paper_a")
    rows, out = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        baseline_package(Path(tmp))
        old_axisym = importlib.import_module("simulate_baseline.thermal_axisym").simulate
        old_sector = importlib.import_module("simulate_baseline.thermal_sector3d").simulate
        old_preset = importlib.import_module("simulate_baseline.config").preset
        cases = (("axisymmetric, paper_a, Case 2 25.3 kN, first round's upwind scheme",
                  lambda: old_axisym(old_preset("paper_a"), duty, mu),
                  lambda: axisym(upwind, duty, mu)),
                 (f"sector, paper_e 20 kN, 0 -> {10 * ramp:g} rpm in {ramp:g} s, pads touching",
                  lambda: old_sector(old_preset("paper_e"), e20, mu),
                  lambda: sector(preset("paper_e"), e20, mu)))
        for (name, old, new), runs in zip(cases, (n, n_sector), strict=True):
            med = interleaved({"old": lambda old=old: out.__setitem__("old", old()),
                               "new": lambda new=new: out.__setitem__("new", new())}, runs)
            diff = float(np.max(np.abs(out["old"].series["temperature"]
                                       - out["new"].series["temperature"])))
            rows.append({"name": name, "ours_s": med["new"], "peer_s": med["old"],
                         "ratio": med["old"] / med["new"],
                         "ours_setting": f"default grid and step, median of {runs}",
                         "peer_setting": "the same", "accuracy": f"traces differ {diff:.1g} K",
                         "met": diff <= SAME_K})
    extra = {}
    if not quick:
        t_vl = interleaved({"new_van_leer": lambda: axisym(default, duty, mu)}, n)
        ref = axisym(default, duty, mu, refine=8, dt=0.025)
        rise = ref.series["temperature"].max() - duty.start_temperature
        for key, label, cfg in (("upwind", "first round's upwind faces", upwind),
                                ("van_leer", "today's van Leer faces", default)):
            r = axisym(cfg, duty, mu)
            err = float(np.abs(np.interp(ref.time, r.time, r.series["temperature"])
                               - ref.series["temperature"]).max())
            extra[key] = {"label": f"ours, {label}, default grid: thermocouple error against "
                                   "8x the cells and a 4x smaller step",
                          "time_s": t_vl["new_van_leer"] if key == "van_leer" else
                          rows[0]["ours_s"], "error_K": err, "rise_K": float(rise)}
    return {"title": "Model core against the first round's models",
            "peer_short": f"first round ({BASELINE})",
            "peer": f"the first round's simulate package at {BASELINE}, imported beside today's",
            "criterion": f"the same grid and step: thermocouple traces within {SAME_K} K (the "
                         "default step's time error; the first round stepped the sump by "
                         "explicit Euler)",
            "rows": rows, "extra": extra}


if __name__ == "__main__":
    from run_all import print_result
    print_result("core", run(quick="--quick" in sys.argv))
