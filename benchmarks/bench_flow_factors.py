"""Benchmark: the flow-factor cell problems (E.34) on the shipped 256 x 256 lining patch,
ours against scipy's default sparse LU, both factorising once per gap, in one process.

Run: ``python benchmarks/bench_flow_factors.py [--quick]`` (or ``benchmarks/run_all.py``). The
bronze_normal topography (Wyko OPD, 4 um pixels), plane-levelled, E* of paper E's 5.0 GPa
lining with Poisson 0.3. Eight gap fields of the table's range: the elastic contact gaps at
four of its 22 nominal pressures (1e-5 and 0.02 E* and two between) and four of its eight
full-film separations; three cell problems (chi_1, chi_2, psi) each.

Both sides run ``wetclutch.simulate.film._flow_factors.cell_factors`` unchanged but for the
factorisation: ours is SuperLU with the minimum-degree ordering of A^T + A in symmetric mode (the
operator is symmetric), the peer ``scipy.sparse.linalg.splu`` at its defaults (COLAMD, partial
pivoting, what ``factorized`` and ``spsolve`` use without UMFPACK); each factorises once per gap and
solves the three right-hand sides with it. Equal accuracy: direct solves, so the factors (A, C,
D, e) of both agree to rounding; the largest relative difference is reported. Extra line: the
whole 30-separation table (22 contact solutions and 8 film gaps), ours only. Quick: one contact
and one film gap, one pass each side, no table.
"""

import functools
import sys
from pathlib import Path
from unittest import mock

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
import scipy.sparse.linalg as spla
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
import wetclutch.wcdata  # noqa: E402
from wetclutch.calibration import level_plane  # noqa: E402
from wetclutch.simulate.film import PAPER_E_CONTACT_MODULUS  # noqa: E402
from wetclutch.simulate.film import _contact as contact  # noqa: E402
from wetclutch.simulate.film import _flow_factors as ffm  # noqa: E402

PRESSURE_INDEX = (0, 7, 14, 21)   # of the table's 22 log-spaced nominal pressures
FILM_INDEX = (0, 3, 5, 7)         # of its 8 full-film separations


class _ScipyDefaults:
    """``scipy.sparse.linalg`` as ``cell_factors`` sees it, with ``splu`` at scipy's defaults
    (our ordering and symmetric-mode options ignored)."""

    @staticmethod
    def splu(matrix, **_ours):
        return spla.splu(matrix)


def peer_cell_factors(h, dx, dy, h_min):
    """``cell_factors`` with scipy's default LU in place of ours."""
    with mock.patch.object(ffm, "spla", _ScipyDefaults):
        return ffm.cell_factors(h, dx, dy, h_min)


@functools.cache
def patch():
    """(levelled heights [m], pixel [m]) of the shipped bronze_normal topography."""
    topo = wetclutch.wcdata.read("topography", ROOT / "datasets" / "raw" / "topo_bronze_normal.opd")
    x, y = topo["x"].values, topo["y"].values
    return level_plane(topo["height"].values, x, y), float(x[1] - x[0])


@functools.cache
def lining_table():
    """(wall time [s], the ``flow_factor_table`` of the patch), computed once per process."""
    z, dx = patch()
    return best_of(lambda: ffm.flow_factor_table(z, dx, dx, PAPER_E_CONTACT_MODULUS), 1)


def gaps(pressure_index=PRESSURE_INDEX, film_index=FILM_INDEX):
    """The gap fields [m] at the table's pressures and separations of these indices, h_min [m]
    and the pixel [m], as ``flow_factor_table`` makes them."""
    z, dx = patch()
    zf = contact.fill_missing(z)
    zf = zf - zf.mean()
    E = PAPER_E_CONTACT_MODULUS
    pressures = np.geomspace(1e-5 * E, 0.02 * E, 22)[list(pressure_index)]
    film = (zf.max() + zf.std() * np.geomspace(0.02, 3.0, 8))[list(film_index)]
    fields = [contact.solve(zf, dx, dx, float(p), E).gap for p in pressures]
    fields += [float(s) - zf for s in film]
    return fields, ffm.slope_resolution(zf, dx, dx), dx


def _vector(f):
    return np.r_[f.A.ravel(), f.C, f.D, f.e]


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        Two gaps (the lightest contact, the thinnest film), one pass each side, no table;
        else the eight gaps, best of 2 passes, and the whole table once (ours, the extra).

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    repeats = 1 if quick else 2
    fields, h_min, dx = gaps(PRESSURE_INDEX[:1], FILM_INDEX[:1]) if quick else gaps()
    t_ours, ours = best_of(lambda: [ffm.cell_factors(h, dx, dx, h_min) for h in fields],
                           repeats)
    t_peer, peer = best_of(lambda: [peer_cell_factors(h, dx, dx, h_min) for h in fields],
                           repeats)
    diff = max(float(np.max(np.abs(_vector(a) - _vector(b))) / np.max(np.abs(_vector(a))))
               for a, b in zip(ours, peer, strict=True))
    n = fields[0].size
    pairs = len(fields) // 2
    row = {"name": f"flow factors, {len(fields)} gaps x 3 cell problems", "ours_s": t_ours,
           "peer_s": t_peer, "ratio": t_peer / t_ours,
           "ours_setting": "SuperLU, MMD on A^T + A, symmetric mode, one LU per gap",
           "peer_setting": "SuperLU at scipy's defaults (COLAMD), one LU per gap",
           "accuracy": f"factors agree to {diff:.1g} (relative)", "max_relative_difference": diff,
           "met": diff <= 1e-10,   # direct solves of one system: rounding, far below this
           "case": f"256 x 256 patch ({n} unknowns), {pairs} contact + {pairs} film gaps"}
    extra = {}
    if not quick:
        t_table, ds = lining_table()
        extra["table_ours"] = {"label": "ours only: the whole table, 22 contact solutions and "
                                        "8 film gaps", "time_s": t_table,
                               "separations": int(ds["separation"].size)}
    return {"peer_short": "scipy splu (defaults), reused",
            "title": "Flow factors (paper E, E.31-E.35)",
            "peer": "scipy.sparse.linalg.splu (defaults), factorised once per gap",
            "criterion": "direct solves of the same cell problems: factors equal to rounding "
                         "(within 1e-10, relative)",
            "rows": [row], "extra": extra}


if __name__ == "__main__":
    from run_all import print_result
    print_result("flow_factors", run(quick="--quick" in sys.argv))
