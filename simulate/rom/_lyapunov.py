"""The two Gramians of a stable system from one Schur decomposition, by a recursive solver.

``scipy.linalg.solve_continuous_lyapunov`` (Bartels and Stewart) computes a Schur form of its
matrix and then solves the triangular equation with LAPACK's ``trsyl``, which works one
element row at a time: on the sector model's 1,600-1,900 states that triangular solve is
nearly all of a reduced model's build. Here the triangular equation is split recursively in
halves (Jonsson and Kagstrom's recursive blocked algorithm, ACM TOMS 28, 2002) so that nearly
all of the work is matrix products, ``trsyl`` solving only the small blocks at the bottom; and
the observability Gramian reuses the controllability one's Schur form (``A^T`` has the
transposed one).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as la
from scipy.linalg.lapack import dtrsyl

BLOCK = 64   # the size below which trsyl solves a block directly


def _split(T: np.ndarray) -> int:
    """A split near the middle of the quasi-triangular ``T`` that cuts no 2 x 2 block."""
    k = T.shape[0] // 2
    return k + 1 if T[k, k - 1] != 0.0 else k


def _sylvester(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``X`` with ``A X + X B^T = C``, ``A`` and ``B`` upper quasi-triangular."""
    p, q = A.shape[0], B.shape[0]
    if max(p, q) <= BLOCK:
        X, scale, info = dtrsyl(A, B, C, trana="N", tranb="T", isgn=1)
        if info < 0:
            raise ValueError(f"trsyl: argument {-info} is invalid")
        # info 1: A and -B have close eigenvalues, the solution perturbed (as in scipy's)
        return X / scale
    if p >= q:
        k = _split(A)
        X2 = _sylvester(A[k:, k:], B, C[k:])
        X1 = _sylvester(A[:k, :k], B, C[:k] - A[:k, k:] @ X2)
        return np.vstack([X1, X2])
    k = _split(B)
    X2 = _sylvester(A, B[k:, k:], C[:, k:])
    X1 = _sylvester(A, B[:k, :k], C[:, :k] - X2 @ B[:k, k:].T)
    return np.hstack([X1, X2])


def gramians(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The controllability and observability Gramians of ``dx/dt = A x + B u, y = C x``.

    Parameters
    ----------
    A : numpy.ndarray
        The stable system matrix (n x n).
    B : numpy.ndarray
        Its inputs (n x m).
    C : numpy.ndarray
        Its outputs (k x n).

    Returns
    -------
    P, Q : numpy.ndarray
        ``A P + P A^T + B B^T = 0`` and ``A^T Q + Q A + C^T C = 0``.
    """
    T, U = la.schur(np.asarray(A, dtype=float), output="real")
    P = U @ _sylvester(T, T, -(U.T @ B) @ (U.T @ B).T) @ U.T
    # A^T = U T^T U^T, and reversing the order of the states makes T^T upper quasi-triangular
    S = T[::-1, ::-1].T
    CU = (C @ U)[:, ::-1]
    Q = U[:, ::-1] @ _sylvester(S, S, -CU.T @ CU) @ U[:, ::-1].T
    return P, Q
