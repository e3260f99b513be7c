"""Write the small instrument topography examples (Wyko OPD, X3P) used by the reader tests.

Run from the repository root: ``python tests/data/make_instrument_examples.py``. The writers are
the shipped-data generator's (``datasets/generate.py``). Both files hold the same 12 x 10 surface
on a 2.5 um grid: height in um is ``2 sin(2 pi i / 12) + 0.1 j`` at column i, row j, with the
point (i=3, j=4) missing.
"""

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "datasets"))
from generate import write_opd, write_x3p  # noqa: E402

NX, NY, PIXEL = 12, 10, 2.5e-6


def surface_m() -> np.ndarray:
    i, j = np.meshgrid(np.arange(NX), np.arange(NY))
    h = (2 * np.sin(2 * np.pi * i / NX) + 0.1 * j) * 1e-6
    h[4, 3] = np.nan
    return h  # rows along y, columns along x


if __name__ == "__main__":
    write_opd(HERE / "topography.opd", surface_m(), PIXEL, "example surface")
    write_x3p(HERE / "topography.x3p", surface_m(), PIXEL)
