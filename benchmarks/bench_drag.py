"""Benchmark: the film edges of a drag curve of 100 speeds, our vectorized bisection against
SciPy's ``brentq`` one speed at a time, in one process (the issue's limit for the whole curve:
under 1 s).

Run: ``python benchmarks/bench_drag.py [--quick]`` (or ``benchmarks/run_all.py``). The curve: the
rig clutch's grooved discs (Marklund 2008, Table A.1 radii), 2 gaps of 0.1 mm, 600 mL/min at
40 degC, 0..5000 rpm, the plain model with an aerated shear of 0.12. Equal accuracy: both solve
each speed's flow balance for its wetted radius to the bracket's rounding; the largest
difference is reported. Extra lines, ours only: the whole curve (edges, torque and the labelled
dataset) and the calibration of both factors to the four shipped model-form curves (404 points).
Best of 5 calls each; quick: one call each.
"""

import sys
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from scipy.optimize import brentq
from timing import best_of

import wetclutch.wcdata
from wetclutch.calibration import fit_drag
from wetclutch.simulate import RPM, preset
from wetclutch.simulate.drag import ML_MIN, DragFactors, DragGap, drag, flow_demand, wetted_radius

ROOT = Path(__file__).resolve().parents[1]
CFG = preset("rig")
SPEEDS = np.linspace(0.0, 5000.0, 100)
FACTORS = DragFactors(1.0, 0.12)
FLOW, GAPS, CLEARANCE, T = 600 * ML_MIN, 2, 0.1e-3, 40.0
LIMIT_S = 1.0


def curve():
    return drag(CFG, SPEEDS, clearance=CLEARANCE, oil_flow=FLOW, temperature=T, gaps=GAPS,
                factors=FACTORS)


def edges_by_brentq() -> np.ndarray:
    """Each speed's wetted radius [m] by ``brentq`` on its flow balance."""
    gap = DragGap.of(CFG, CLEARANCE)
    eta, rho, q = float(CFG.fluid.viscosity(T)), float(CFG.fluid.density(T)), FLOW / GAPS
    out = []
    for w in SPEEDS * RPM:
        def excess(r, w=w):
            return float(flow_demand(rho, eta, w, gap, FACTORS, r)) - q
        lo = gap.r_in * (1 + 1e-9)
        if excess(gap.r_out) <= 0:
            out.append(gap.r_out)
        elif excess(lo) > 0:
            out.append(gap.r_in)
        else:
            out.append(brentq(excess, lo, gap.r_out, xtol=1e-15))
    return np.array(out)


def edges_ours() -> np.ndarray:
    """Every speed's wetted radius [m] by the vectorized bisection."""
    return wetted_radius(float(CFG.fluid.density(T)), float(CFG.fluid.viscosity(T)),
                         SPEEDS * RPM, FLOW / GAPS, DragGap.of(CFG, CLEARANCE), FACTORS)


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        One call of each; else best of 5.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    repeats = 1 if quick else 5
    t_ours, ours = best_of(edges_ours, repeats)
    t_peer, peer = best_of(edges_by_brentq, repeats)
    diff = float(np.max(np.abs(ours - peer)))
    t_curve, ds = best_of(curve, repeats)
    curves = [wetclutch.wcdata.read("drag_curve", p)
              for p in sorted((ROOT / "datasets" / "raw").glob("drag_bronze_normal_atf_*"))]
    t_fit, fit = best_of(lambda: fit_drag(CFG, curves), repeats)
    return {"title": "Drag curve (wetted radius per speed)", "peer_short": "scipy brentq per speed",
            "peer": "scipy.optimize.brentq on each speed's flow balance, one speed at a time",
            "criterion": "both bracket each speed's root to rounding: edges within 1e-12 m",
            "rows": [{"name": "film edges, 100 speeds, rig discs", "ours_s": t_ours,
                      "peer_s": t_peer, "ratio": t_peer / t_ours,
                      "ours_setting": "vectorized bisection, all speeds at once",
                      "peer_setting": "brentq, xtol 1e-15 m",
                      "accuracy": f"edges agree to {diff:.1g} m", "edge_difference_m": diff,
                      "met": diff <= 1e-12}],
            "extra": {"curve": {"label": "ours only: the whole curve of 100 speeds (limit "
                                         f"{LIMIT_S:g} s)", "time_s": t_curve,
                                "breakup_speed_rpm": ds.attrs["breakup_speed_rpm"]},
                      "calibration": {"label": "ours only: both factors fitted to 4 curves",
                                      "time_s": t_fit,
                                      "evaluations": int(fit["result"].nfev)}}}


if __name__ == "__main__":
    from run_all import print_result
    print_result("drag", run(quick="--quick" in sys.argv))
