"""Benchmark: rough contact on 512 x 512 against ContactMechanics, same surface and tolerance.

Run: ``python benchmarks/bench_contact.py``. A self-affine surface (Hurst 0.8, 5 um rms,
1 mm square), E* of a 5 GPa lining with Poisson 0.3, 4 MPa nominal; elastic and with a 200 MPa
plasticity pressure. Both solvers stop at the same relative pressure change / penetration scale
(1e-8); the contact areas are compared and the wall times taken in this process (best of 3).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from timing import best_of  # noqa: E402

from simulate.contact import solve  # noqa: E402

N, SIZE, RMS, E_STAR, P = 512, 1e-3, 5e-6, 5e9 / (1 - 0.3**2), 4e6


def surface(seed=1):
    rng = np.random.default_rng(seed)
    k = np.fft.fftfreq(N, SIZE / N)
    q = np.hypot(*np.meshgrid(k, k))
    q[0, 0] = 1.0
    amp = q ** -1.8
    amp[0, 0] = 0.0
    amp[q > N / (4 * SIZE)] = 0.0
    z = np.real(np.fft.ifft2(np.fft.fft2(rng.normal(size=(N, N))) * amp))
    return z * RMS / z.std()


def main():
    from ContactMechanics import PeriodicFFTElasticHalfSpace
    from ContactMechanics.Optimization import constrained_conjugate_gradients
    from SurfaceTopography import Topography

    z = surface()
    dx = SIZE / N
    for hardness in (None, 2e8):
        t_ours, ours = best_of(lambda h=hardness: solve(z, dx, dx, P, E_STAR, hardness=h,
                                                      tol=1e-8))

        def peer(h=hardness):
            sub = PeriodicFFTElasticHalfSpace((N, N), E_STAR, physical_sizes=(SIZE, SIZE))
            return constrained_conjugate_gradients(
                sub, Topography(z.T.copy(), (SIZE, SIZE)), external_force=P * SIZE**2,
                hardness=None if h is None else h * dx**2, pentol=1e-8 * RMS)

        t_cm, res = best_of(peer)
        a_cm = float((res.jac > 0).mean())
        label = "elastic" if hardness is None else f"plastic (p_p {hardness / 1e6:.0f} MPa)"
        print(f"{label:24s} ours {t_ours:6.2f} s, area {ours.contact_area_fraction:.5f}, "
              f"{ours.iterations} iterations | ContactMechanics {t_cm:6.2f} s, area {a_cm:.5f} | "
              f"area difference {100 * (ours.contact_area_fraction / a_cm - 1):+.2f} %, "
              f"time ratio ContactMechanics / ours = {t_cm / t_ours:.1f}")


if __name__ == "__main__":
    main()
