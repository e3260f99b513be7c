"""Benchmark: the Eq. 7.1 fit (variable projection, then lmfit with the analytic Jacobian) against
plain lmfit on all nine coefficients started from the linear least-squares solution, on 60,000
points, same data, in one process.

Run: ``python benchmarks/bench_friction_fit.py [--quick]`` (or ``benchmarks/run_all.py``). The
data are Eq. 7.1 with the shipped truths (datasets/generate.py) at 60,000 uniformly random (v,
T) with the generator's 8 MPa noise; four cases: the lsc_fluid and atf truths, and lsc_fluid
with a sharp (a3 = 80 s/m) and a very sharp (300 s/m) knee.

Ours: ``wetclutch.calibration.fit_surface`` (a3 by a log-grid and Brent search on the projected
residual, the other eight by linear least squares, then all nine by lmfit ``leastsq`` with the
analytic Jacobian in scaled variables). Peer: ``lmfit.Model(eq_7_1).fit`` (``leastsq``, lmfit's
finite-difference Jacobian, unbounded) from a1, a2, a4..a9 of the linear least-squares fit at a3
= 10 s/m (Eq. 7.1 is linear in all but a3; 10 s/m is a round knee near the shipped ones), the
start included in its time. Equal accuracy: both final residual sums of squares within 1e-8
(relative) of the smaller; a peer that stops above is reported as not converged. Best of 5 calls
each; quick: 10,000 points, one call each.
"""

import sys
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import lmfit
import numpy as np
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
import generate  # noqa: E402
from wetclutch.calibration import Samples, fit_surface  # noqa: E402
from wetclutch.simulate import SURFACE_PARAMS, friction_surface  # noqa: E402

N, N_QUICK = 60_000, 10_000
A3_START = 10.0     # s/m, the peer's knee for its linear start
RSS_TOLERANCE = 1e-8
CASES = (("lsc_fluid truth", "lsc_fluid", None), ("atf truth", "atf", None),
         ("lsc_fluid, a3 = 80 s/m", "lsc_fluid", 80.0),
         ("lsc_fluid, a3 = 300 s/m", "lsc_fluid", 300.0))


def eq_7_1(v, T, a1, a2, a3, a4, a5, a6, a7, a8, a9):
    return friction_surface(v, T, [a1, a2, a3, a4, a5, a6, a7, a8, a9])


MODEL = lmfit.Model(eq_7_1, independent_vars=["v", "T"])


def data(fluid, seed=1, a3=None, n=N):
    """``n`` (v, T, mu) samples of Eq. 7.1 with the generator's noise."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.0, 0.5, n)
    T = rng.uniform(22.0, 105.0, n)
    coef = dict(generate.FRICTION[fluid])
    if a3 is not None:
        coef["a3"] = a3
    truth = np.array([coef[k] for k in SURFACE_PARAMS])
    sigma = np.hypot(generate.FORCE_NOISE, generate.FORCE_RESOLUTION / np.sqrt(12)) / 56.5
    return v, T, friction_surface(v, T, truth) + rng.normal(0, sigma, n)


def peer_fit(v, T, mu):
    """Plain lmfit from the linear least-squares solution at a3 = ``A3_START``."""
    X = np.column_stack([np.ones_like(v), np.tanh(A3_START * v), T, T**2, T**3, v, v * T,
                         (v * T) ** 2])
    c, *_ = np.linalg.lstsq(X, mu, rcond=None)
    start = dict(zip(SURFACE_PARAMS, [c[0], c[1], A3_START, *c[2:]], strict=True))
    return MODEL.fit(mu, MODEL.make_params(**start), v=v, T=T)


def _small(x):
    return "0" if x == 0 else f"{x:.0e}"


def rss(v, T, mu, a):
    r = friction_surface(v, T, a) - mu
    return float(r @ r)


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract): one row per case.

    Parameters
    ----------
    quick : bool
        10,000 points and one call of each fit; else 60,000 and best of 5.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    n, repeats = (N_QUICK, 1) if quick else (N, 5)
    rows = []
    for title, fluid, a3 in CASES:
        v, T, mu = data(fluid, a3=a3, n=n)
        s = Samples(v, T, np.full(n, 8e6), mu, np.zeros(n, int))
        t_ours, ours = best_of(lambda s=s: fit_surface(s), repeats)
        t_peer, peer = best_of(lambda v=v, T=T, mu=mu: peer_fit(v, T, mu), repeats)
        a_peer = np.array([peer.params[k].value for k in SURFACE_PARAMS])
        r_ours, r_peer = rss(v, T, mu, ours.a), rss(v, T, mu, a_peer)
        best = min(r_ours, r_peer)
        ok = [r / best - 1 <= RSS_TOLERANCE for r in (r_ours, r_peer)]
        rows.append({
            "name": f"friction fit, {title}", "ours_s": t_ours, "peer_s": t_peer,
            "ratio": t_peer / t_ours, "ours_rss": r_ours, "peer_rss": r_peer,
            "accuracy": f"RSS +{_small(r_ours / best - 1)} / +{_small(r_peer / best - 1)} "
                        f"(relative){'' if all(ok) else ', NOT converged'}",
            "converged": ok, "met": all(ok),
            "ours_setting": f"1-D search, then lmfit {ours.result.nfev} f",
            "peer_setting": f"lmfit {peer.nfev} f (finite differences), a3 {a_peer[2]:.4g} s/m",
            "case": f"{n} points"})
    return {"peer_short": "plain lmfit from the linear LS start",
            "title": "Friction fit (Eq. 7.1, paper B)",
            "peer": "plain lmfit.Model.fit (leastsq) from the linear least-squares start",
            "criterion": f"final residual sum of squares within {RSS_TOLERANCE:g} (relative) "
                         "of the smaller of the two",
            "rows": rows, "extra": {}}


if __name__ == "__main__":
    from run_all import print_result
    print_result("friction_fit", run(quick="--quick" in sys.argv))
