"""Benchmark: the implicit axisymmetric solver against the thesis' explicit scheme.

Run: ``python benchmarks/bench_axisym.py``. Case 2 (30 s) at 25.3 kN, start 77 degC, preset
paper_a, default grid, with the shipped lsc_fluid friction truth (datasets/generate.py). The
implicit run at the default step is compared at the thermocouple with the same grid at a 16x
smaller step, and timed against the explicit first-order scheme at its stability limit, all in
this process (best of 3 for the fast runs).
"""

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
from timing import best_of  # noqa: E402

import generate  # noqa: E402
from simulate.config import preset  # noqa: E402
from simulate.duty import case2  # noqa: E402
from simulate.thermal_axisym import simulate  # noqa: E402


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def main():
    cfg = preset("paper_a")
    duty = case2(25300, 77)
    t_imp, imp = best_of(lambda: simulate(cfg, duty, mu))
    fine = simulate(cfg, duty, mu, dt=cfg.dt / 16)
    t_exp, exp = best_of(lambda: simulate(cfg, duty, mu, scheme="explicit"), 1)
    ref_t = fine.time
    dev_fine = np.max(np.abs(np.interp(ref_t, imp.time, imp.series["temperature"])
                             - fine.series["temperature"]))
    dev_exp = np.max(np.abs(np.interp(ref_t, exp.time, exp.series["temperature"])
                            - fine.series["temperature"]))
    nz, nr = imp.grid.shape
    print(f"Case 2, 25.3 kN, paper_a, grid {nr} x {nz} (r x z) = {nr * nz} cells")
    print(f"  implicit BDF2 : {imp.steps:6d} steps of {imp.dt:.4g} s, {t_imp * 1e3:7.1f} ms wall, "
          f"max |dT_tc| vs 16x smaller step = {dev_fine:.4f} K")
    print(f"  explicit      : {exp.steps:6d} steps of {exp.dt:.3g} s (stability limit), "
          f"{t_exp * 1e3:7.1f} ms wall, max |dT_tc| vs the same reference = {dev_exp:.4f} K")
    print(f"  speed-up explicit / implicit = {t_exp / t_imp:.0f}x; final thermocouple "
          f"{imp.series['temperature'][-1]:.2f} degC")


if __name__ == "__main__":
    main()
