"""Benchmark: a 10 s engagement on the sector model's default grid, against the axisymmetric
model on the same inputs, in this process.

Run: ``python benchmarks/bench_sector3d.py``. Table E.1 (``paper_e`` preset), 20 kN, 0 -> 100 rpm
in 10 s from 30 degC, the pooled Eq. 7.1 fit of the shipped bronze_normal/lsc_fluid sweeps; the
sector model with and without the film (the flow factors of the shipped lining), 0.1 s steps
(target: under 30 s).
"""

import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from timing import best_of  # noqa: E402

import wcdata  # noqa: E402
from calibration.friction import fit_surface, flooded_samples, surface_dataset  # noqa: E402
from calibration.roughness import level_plane  # noqa: E402
from simulate import thermal_axisym, thermal_sector3d  # noqa: E402
from simulate.config import preset  # noqa: E402
from simulate.contact import PAPER_E_CONTACT_MODULUS  # noqa: E402
from simulate.duty import RPM, DutyCycle  # noqa: E402
from simulate.flow_factors import FlowFactors, flow_factor_table  # noqa: E402
from simulate.friction_eval import Friction, FrictionRangeWarning  # noqa: E402


def main():
    import json

    manifest = json.loads((ROOT / "datasets" / "manifest.json").read_text())
    sweeps = [wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"]) for e in manifest
              if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
              and e["fluid"] == "lsc_fluid"]
    mu = Friction(surface_dataset(fit_surface(flooded_samples(sweeps)), material="bronze_normal",
                                  fluid="lsc_fluid", pressure=None, parents=[]))
    topo = wcdata.read("topography", ROOT / "datasets" / "raw" / "topo_bronze_normal.opd")
    x, y = topo["x"].values, topo["y"].values
    ff = FlowFactors(flow_factor_table(level_plane(topo["height"].values, x, y),
                                       float(x[1] - x[0]), float(y[1] - y[0]),
                                       PAPER_E_CONTACT_MODULUS))
    cfg = preset("paper_e")
    film = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
    duty = DutyCycle(np.array([0.0, 10.0]), np.array([0.0, 100.0]) * RPM, np.full(2, 20e3),
                     30.0, "paper_e")
    warnings.simplefilter("ignore", FrictionRangeWarning)
    t2, r2 = best_of(lambda: thermal_axisym.simulate(cfg, duty, mu))
    t3, r3 = best_of(lambda: thermal_sector3d.simulate(cfg, duty, mu))
    t3f, r3f = best_of(lambda: thermal_sector3d.simulate(film, duty, mu, flow_factors=ff))
    g = r3.sector
    cells = r3.series["torque"].size
    n_cells = g.n_sd * g.r.size + (g.z.size - g.n_sd) * g.r.size * g.theta.size
    print(f"sector grid: {g.r.size} r x {g.theta.size} theta cells, {g.z.size} z layers "
          f"({g.n_sd} separator, axisymmetric), {n_cells} cells, {int(g.pad.sum())} pad cells; "
          f"{r3.steps} steps of {r3.dt:g} s ({cells} samples)")
    print(f"axisymmetric ({r2.grid.r.size} x {r2.grid.z.size}): {t2:.3f} s")
    print(f"sector, pads touching: {t3:.2f} s ({t3 / t2:.0f}x the axisymmetric model)")
    print(f"sector, with the film: {t3f:.2f} s ({t3f / t2:.0f}x) (target 30 s)")


if __name__ == "__main__":
    main()
