"""Benchmark: the Eq. 7.1 fit (variable projection + lmfit with the analytic Jacobian) against
plain ``lmfit.Model.fit``, on 60,000 points (paper B's six measurements), in the same process.

Run: ``python benchmarks/bench_friction_fit.py``. The data are Eq. 7.1 with the shipped truths
(datasets/generate.py) at 60,000 uniformly random (v, T) with the generator's 8 MPa noise.
Two plain baselines: from lmfit's default starting values (every coefficient 1.0, the model
function's defaults), and from a hand-picked start (a1 = 0.1, a3 = 10, the rest 0).
"""

import sys
from pathlib import Path

import lmfit
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
from timing import best_of  # noqa: E402

import generate  # noqa: E402
from calibration.friction import Samples, fit_surface  # noqa: E402
from simulate.friction_eval import SURFACE_PARAMS, friction_surface  # noqa: E402

N = 60_000
REPEATS = 5


def plain_model(v, T, a1=1.0, a2=1.0, a3=1.0, a4=1.0, a5=1.0, a6=1.0, a7=1.0, a8=1.0, a9=1.0):
    return friction_surface(v, T, [a1, a2, a3, a4, a5, a6, a7, a8, a9])


def data(fluid, seed=1, a3=None):
    rng = np.random.default_rng(seed)
    v = rng.uniform(0.0, 0.5, N)
    T = rng.uniform(22.0, 105.0, N)
    coef = dict(generate.FRICTION[fluid])
    if a3 is not None:
        coef["a3"] = a3
    truth = np.array([coef[k] for k in SURFACE_PARAMS])
    mu = friction_surface(v, T, truth)
    sigma = np.hypot(generate.FORCE_NOISE, generate.FORCE_RESOLUTION / np.sqrt(12)) / 56.5
    return v, T, mu + rng.normal(0, sigma, N), sigma, truth


CASES = (("lsc_fluid truth", "lsc_fluid", None), ("atf truth", "atf", None),
         ("lsc_fluid, sharp knee a3 = 80 s/m", "lsc_fluid", 80.0),
         ("lsc_fluid, very sharp knee a3 = 300 s/m", "lsc_fluid", 300.0))


def main():
    model = lmfit.Model(plain_model, independent_vars=["v", "T"])
    starts = (("default start (all 1)", {}),
              ("hand-picked start", {"a1": 0.1, "a3": 10.0, **{k: 0.0 for k in
               ("a2", "a4", "a5", "a6", "a7", "a8", "a9")}}))
    print(f"{N} points per case, best of {REPEATS} runs each")
    for title, fluid, a3 in CASES:
        v, T, mu, sigma, truth = data(fluid, a3=a3)
        s = Samples(v, T, np.full(N, 8e6), mu, np.zeros(N, int))
        ours_t, ours = best_of(lambda s=s: fit_surface(s), REPEATS)
        print(f"{title}:")
        print(f"  wetclutch fit_surface               : {ours_t * 1e3:7.1f} ms, rmse "
              f"{ours.rmse:.3e} (noise {sigma:.3e}), max |a - truth| / stderr = "
              f"{np.max(np.abs(ours.a - truth) / ours.stderr):.2f}")
        for label, start in starts:
            params = model.make_params(**start)
            plain_t, res = best_of(lambda p=params, mu=mu, v=v, T=T: model.fit(mu, p, v=v, T=T),
                                   REPEATS)
            a = np.array([res.params[k].value for k in SURFACE_PARAMS])
            rmse = float(np.sqrt(np.mean((friction_surface(v, T, a) - mu) ** 2)))
            verdict = "converged" if rmse < 1.1 * sigma else "did NOT converge"
            print(f"  plain Model.fit, {label:20s}: {plain_t * 1e3:7.1f} ms, rmse {rmse:.3e}, "
                  f"{verdict} (nfev {res.nfev}); time plain / ours = {plain_t / ours_t:.1f}")


if __name__ == "__main__":
    main()
