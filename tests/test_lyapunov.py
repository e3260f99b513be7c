"""The reduced model's Gramians: the recursive solver against the Lyapunov equations and
against scipy's Bartels-Stewart solver."""
import numpy as np
import pytest
import scipy.linalg as la

from wetclutch.simulate.rom._lyapunov import BLOCK, gramians

EPS = np.finfo(float).eps


def _system(n: int, seed: int):
    """A stable, non-normal system with complex eigenvalue pairs (2 x 2 blocks in its Schur
    form) and decay rates over two decades, as a thermal system with advection has."""
    rng = np.random.default_rng(seed)
    A = -np.diag(rng.uniform(1e2, 1e4, n)) + 10.0 * rng.standard_normal((n, n))
    return A, rng.standard_normal((n, 4)), rng.standard_normal((3, n))


@pytest.mark.parametrize("n", [BLOCK - 1, 5 * BLOCK + 3])
def test_gramians_solve_both_lyapunov_equations(n):
    """Both residuals within a backward-stable solver's ``n eps ||A|| ||X||`` (Higham,
    Accuracy and Stability of Numerical Algorithms, 2nd ed., section 16.1), and scipy's
    Gramians within that residual's forward effect, ``||A|| / (2 min |Re lambda|)`` times it
    for a system this close to normal."""
    A, B, C = _system(n, n)
    lam = la.eigvals(A)
    assert lam.real.max() < 0 and np.sum(np.abs(lam.imag) > 0) >= 4   # stable; 2 x 2 blocks
    P, Q = gramians(A, B, C)
    na = np.linalg.norm(A)
    gain = na / (2 * np.abs(lam.real).min())
    for X, lhs, ref in ((P, A @ P + P @ A.T + B @ B.T,
                         la.solve_continuous_lyapunov(A, -B @ B.T)),
                        (Q, A.T @ Q + Q @ A + C.T @ C,
                         la.solve_continuous_lyapunov(A.T, -C.T @ C))):
        bound = n * EPS * na * np.linalg.norm(X)
        assert np.linalg.norm(lhs) < bound
        assert np.linalg.norm(X - ref) < 2 * gain * bound
