"""Benchmark: rough contact on 512 x 512 against ContactMechanics, same surface and tolerance,
in one process.

Run: ``python benchmarks/bench_contact.py [--quick]`` (or ``benchmarks/run_all.py``). A self-affine
surface (Hurst 0.8, 5 um rms, 1 mm square, periodic), E* of a 5 GPa lining with Poisson 0.3,
4 MPa nominal; elastic and with a 200 MPa plasticity pressure. Ours:
``wetclutch.simulate.film.solve`` (Polonsky-Keer conjugate gradients, exact periodic kernel). Peer:
ContactMechanics' ``constrained_conjugate_gradients`` on a ``PeriodicFFTElasticHalfSpace``. Both
stop at 1e-8 (our relative pressure change; its penetration tolerance 1e-8 x rms). Accuracy: the
contact areas and the pressure fields of the two (relative L1 difference), best of 3 each.
Quick: the same square at 128 x 128, one call each.
"""

import sys

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from timing import best_of

from wetclutch.simulate.film import solve  # noqa: E402

N, N_QUICK, SIZE, RMS, E_STAR, P = 512, 128, 1e-3, 5e-6, 5e9 / (1 - 0.3**2), 4e6
TOL = 1e-8
AGREE = 100 * TOL    # two solvers stopped at TOL: their pressure fields agree far below this
AGREE_AREA = 0.01    # of the contact area (the grid cells at the contact edge)


def surface(n=N, seed=1):
    """Periodic self-affine heights [m] on ``n`` x ``n`` pixels (Hurst 0.8, rolled off above a
    quarter of Nyquist)."""
    rng = np.random.default_rng(seed)
    k = np.fft.fftfreq(n, SIZE / n)
    q = np.hypot(*np.meshgrid(k, k))
    q[0, 0] = 1.0
    amp = q ** -1.8
    amp[0, 0] = 0.0
    amp[q > n / (4 * SIZE)] = 0.0
    z = np.real(np.fft.ifft2(np.fft.fft2(rng.normal(size=(n, n))) * amp))
    return z * RMS / z.std()


def peer(z, hardness):
    """ContactMechanics' solution: (pressure field [Pa] on our grid, contact-area fraction)."""
    from ContactMechanics import PeriodicFFTElasticHalfSpace
    from ContactMechanics.Optimization import constrained_conjugate_gradients
    from SurfaceTopography import Topography

    n = z.shape[0]
    dx = SIZE / n
    sub = PeriodicFFTElasticHalfSpace((n, n), E_STAR, physical_sizes=(SIZE, SIZE))
    res = constrained_conjugate_gradients(
        sub, Topography(z.T.copy(), (SIZE, SIZE)), external_force=P * SIZE**2,
        hardness=None if hardness is None else hardness * dx**2, pentol=TOL * RMS)
    return res.jac.T / dx**2, float((res.jac > 0).mean())


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract): one row per material law.

    Parameters
    ----------
    quick : bool
        128 x 128 pixels and one call of each solver; else 512 x 512 and best of 3.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    n, repeats = (N_QUICK, 1) if quick else (N, 3)
    z = surface(n)
    dx = SIZE / n
    rows = []
    for hardness in (None, 2e8):
        t_ours, ours = best_of(lambda h=hardness: solve(z, dx, dx, P, E_STAR, hardness=h,
                                                        tol=TOL), repeats)
        t_cm, (p_cm, a_cm) = best_of(lambda h=hardness: peer(z, h), repeats)
        a_ours = ours.contact_area_fraction
        l1 = float(np.abs(ours.pressure - p_cm).sum() / np.abs(p_cm).sum())
        law = "elastic" if hardness is None else f"plastic (p_p {hardness / 1e6:.0f} MPa)"
        rows.append({"name": f"contact {n} x {n}, {law}", "ours_s": t_ours, "peer_s": t_cm,
                     "ratio": t_cm / t_ours, "ours_area": a_ours, "peer_area": a_cm,
                     "pressure_l1": l1,
                     "accuracy": f"areas {a_ours:.4f} / {a_cm:.4f}, pressures differ "
                                 f"{l1:.1e} (L1)",
                     "ours_setting": f"tol {TOL:g}, {ours.iterations} iterations",
                     "peer_setting": f"pentol {TOL:g} x rms",
                     "met": bool(l1 <= AGREE and abs(a_ours - a_cm) <= AGREE_AREA * a_cm)})
    return {"peer_short": "ContactMechanics",
            "title": "Rough contact (paper E, E.27-E.30)",
            "peer": "ContactMechanics constrained_conjugate_gradients",
            "criterion": f"both stopped at {TOL:g}; pressure fields within {AGREE:g} (L1, 100x "
                         f"the tolerance), contact areas within {AGREE_AREA:.0%}",
            "rows": rows, "extra": {}}


if __name__ == "__main__":
    from run_all import print_result
    print_result("contact", run(quick="--quick" in sys.argv))
