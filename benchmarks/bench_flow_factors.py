"""Benchmark: a flow-factor table of 30 separations on the shipped 256 x 256 lining patch.

Run: ``python benchmarks/bench_flow_factors.py``. The bronze_normal topography (Wyko OPD, 4 um
pixels), plane-levelled, E* of paper E's 5.0 GPa lining with Poisson 0.3, elastic: 22 contact
solutions (1e-5..0.02 E*) and 8 full-film separations, three cell problems each (target: under
60 s). Baseline in the same process: the cell problems of the 8 full-film gaps solved one right-
hand side at a time with scipy's default sparse solver (``spsolve``, COLAMD ordering, no reuse of
the factorisation), against ours (one symmetric-mode LU per gap, reused for all three).
"""

import sys
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from timing import best_of  # noqa: E402

import wcdata  # noqa: E402
from calibration.roughness import level_plane  # noqa: E402
from simulate import flow_factors as ffm  # noqa: E402
from simulate.contact import PAPER_E_CONTACT_MODULUS, fill_missing  # noqa: E402


def naive_cell_solves(h, dx):
    """The baseline: the same matrix and right-hand sides, three separate spsolve calls."""
    hs = h / h.max()
    gx, gy, cx = ffm._faces(hs)
    matrix, pinned = ffm._operator(gx, gy, dx, dx)
    rhs = [((gx - np.roll(gx, 1, axis=1)) / dx).ravel(),
           ((gy - np.roll(gy, 1, axis=0)) / dx).ravel(),
           (-(cx - np.roll(cx, 1, axis=1)) / dx).ravel()]
    out = []
    for b in rhs:
        b[pinned] = 0.0
        out.append(spla.spsolve(matrix, b))
    return out


def main():
    topo = wcdata.read("topography", ROOT / "datasets" / "raw" / "topo_bronze_normal.opd")
    x, y = topo["x"].values, topo["y"].values
    z = level_plane(topo["height"].values, x, y)
    dx = float(x[1] - x[0])
    t_table, table = best_of(lambda: ffm.flow_factor_table(z, dx, dx, PAPER_E_CONTACT_MODULUS),
                             repeats=2)
    s = table["separation"].values
    print(f"table: {s.size} separations ({s[0] * 1e6:.1f}..{s[-1] * 1e6:.1f} um) on "
          f"{z.shape[0]} x {z.shape[1]} in {t_table:.1f} s (target 60 s); contact area up to "
          f"{100 * table['contact_area_fraction'].values.max():.1f} %")
    zf = fill_missing(z)
    gaps = [float(sep) - (zf - zf.mean()) for sep in s[-8:]]
    h_min = table.attrs["h_min"]
    t_ours, _ = best_of(lambda: [ffm.cell_factors(h, dx, dx, h_min) for h in gaps])
    t_naive, _ = best_of(lambda: [naive_cell_solves(h, dx) for h in gaps], repeats=1)
    print(f"8 full-film gaps, three cell problems each: ours {t_ours:.2f} s, one spsolve per "
          f"problem {t_naive:.2f} s: ratio {t_naive / t_ours:.1f}")


if __name__ == "__main__":
    main()
