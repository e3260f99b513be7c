"""Fitting effects to rig traces where the data identify them, with honest standard errors.

Every fit of the gap workflow goes through :func:`subspace_fit`:

1. **Sensitivity.** The residual vector's Jacobian with respect to the parameters, each scaled to
   its bound range ``u = (theta - lower) / (upper - lower)``, by forward differences.
2. **Identifiability (SVD).** ``J = U S V^T``; the standard error along the direction ``v_i`` is
   ``sigma / s_i`` with ``sigma^2`` the measurement noise's variance per sample inflated by
   ``n / n_eff`` (10 Hz residuals are autocorrelated, ``wetclutch.workflows.gap``): what the data
   could tell once the model is right, not what today's misfit allows. A direction whose standard
   error exceeds a quarter of the bound range (a 2-sigma interval wider than half the prior
   range) is not identified: it is held at its start and reported as a combination of the
   parameters.
3. **Fit** (lmfit, bounded least squares on scipy's trust-region reflective solver) of the
   parameters in their bounds, the directions not identified tied to their start by stiff rows
   (a standard error of ``HELD`` x ``IDENTIFIED``). A direction that the start identified but
   the fit's end does not (a valley the fit moved into, along which the solver would stop
   wherever its path led) is held at its start too and the fit repeated: the fitted point is
   then a function of the data and the start, not of round-off.
4. **Covariance** ``sigma^2 (J_z^T J_z)^-1`` over the identified directions, with ``sigma^2``
   now the residual's variance per sample (inflated alike: a misfit widens it), mapped back
   to the parameters, and, in :func:`joint_covariance`, together with the per-trace nuisances.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import lmfit
import numpy as np

IDENTIFIED = 0.25     # largest standard error of an identified direction, in bound ranges
STEP = 1e-3           # forward-difference step, in bound ranges
HELD = 1e-4           # a held direction's standard error, in units of IDENTIFIED
# a cap only: every fit runs to least_squares' tolerances (a small count of evaluations would
# stop it wherever round-off had led it, and the workflow's path with it)
MAX_NFEV = 200


@dataclass
class SubspaceFit:
    """What :func:`subspace_fit` found.

    Parameters
    ----------
    names : list of str
        The parameters, in order.
    values : numpy.ndarray
        Fitted values, in the parameters' units.
    covariance : numpy.ndarray
        Their covariance (zero along directions the data do not identify).
    residual : numpy.ndarray
        The residual vector at ``values``.
    jacobian : numpy.ndarray
        The residual's Jacobian at ``values`` with respect to the parameters (natural units).
    not_identifiable : list of dict
        Each direction held at its start: ``combination`` (parameter -> coefficient of the
        unit direction in bound ranges), ``stderr`` (in bound ranges) and ``where`` (``start``:
        the data do not identify it; ``end``: they did at the start, but not where the fit
        ended).
    sigma2 : float
        The residual variance per sample, inflated by ``n / n_eff``.
    directions : numpy.ndarray
        The identified directions in the parameters' units, one column each (``covariance``
        lies in their span).
    converged : bool
        Whether the fit stopped at least_squares' tolerances (1e-8 on the cost, the step and
        the gradient), not at its largest number of evaluations.
    """

    names: list[str]
    values: np.ndarray
    covariance: np.ndarray
    residual: np.ndarray
    jacobian: np.ndarray
    not_identifiable: list[dict] = field(default_factory=list)
    sigma2: float = 0.0
    directions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    converged: bool = True

    @property
    def identified(self) -> int:
        """The directions the data identified at the start (those fitted, and any held for
        being flat where the fit ended)."""
        return len(self.names) - sum(d["where"] == "start" for d in self.not_identifiable)

    @property
    def stderr(self) -> np.ndarray:
        return np.sqrt(np.clip(np.diag(self.covariance), 0, None))

    @property
    def gap(self) -> float:
        return float(np.sqrt(np.sum(self.residual**2)))


def jacobian(residual: Callable[[np.ndarray], np.ndarray], theta: np.ndarray,
             lower: np.ndarray, upper: np.ndarray, r0: np.ndarray | None = None
             ) -> np.ndarray:
    """Forward-difference Jacobian of ``residual`` at ``theta`` (steps of ``STEP`` bound
    ranges, taken inwards at an upper bound).

    Parameters
    ----------
    residual : callable
        ``residual(theta) -> numpy.ndarray``.
    theta : numpy.ndarray
        The parameters, in their units.
    lower, upper : numpy.ndarray
        Their bounds.
    r0 : numpy.ndarray, optional
        ``residual(theta)``, if known.

    Returns
    -------
    numpy.ndarray
        ``d residual / d theta``, one column per parameter.
    """
    r0 = residual(theta) if r0 is None else r0
    cols = []
    for i in range(theta.size):
        h = STEP * (upper[i] - lower[i])
        if theta[i] + h > upper[i]:
            h = -h
        t = theta.copy()
        t[i] += h
        cols.append((residual(t) - r0) / h)
    return np.column_stack(cols) if cols else np.zeros((r0.size, 0))


def _variance(r: np.ndarray, n_eff: float, p: int) -> float:
    n = r.size
    return float(np.sum(r**2) / max(n - p, 1) * n / max(n_eff, 1.0))


def _directions(J: np.ndarray, held: np.ndarray, sigma2: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The directions (bound-range units) orthogonal to the ``held`` ones, split by the SVD of
    ``J`` over them into those identified (columns) and those not (rows), with the latter's
    standard errors."""
    p = J.shape[1]
    N = np.linalg.svd(held, full_matrices=True)[2][held.shape[0]:].T if held.size else np.eye(p)
    _, s, Vt = np.linalg.svd(J @ N, full_matrices=False)
    se = np.sqrt(sigma2) / np.maximum(s, 1e-300)
    keep = se < IDENTIFIED
    return N @ Vt[keep].T, (N @ Vt[~keep].T).T, se[~keep]


def _held_fit(residual: Callable, u0: np.ndarray, u: np.ndarray, held: np.ndarray,
              stiff: float, max_nfev: int):
    """Bounded least squares over ``u`` in [0, 1] (lmfit on scipy's trust-region reflective
    solver) with the ``held`` directions tied to ``u0`` by rows of weight ``stiff``."""
    params = lmfit.Parameters()
    for i, value in enumerate(np.clip(u, 0.0, 1.0)):
        params.add(f"u{i}", value=float(value), min=0.0, max=1.0)

    def rows(pars: lmfit.Parameters) -> np.ndarray:
        x = np.array([pars[f"u{i}"].value for i in range(u.size)])
        return np.concatenate([residual(x), stiff * (held @ (x - u0))])

    fit = lmfit.minimize(rows, params, method="least_squares", x_scale="jac",
                         max_nfev=max(max_nfev, 1))
    return np.array([fit.params[f"u{i}"].value for i in range(u.size)]), fit


def subspace_fit(residual: Callable[[np.ndarray], np.ndarray], names: list[str],
                 start: np.ndarray, lower: np.ndarray, upper: np.ndarray, *, n_eff: float,
                 noise: float) -> SubspaceFit:
    """Fit the parameter combinations the data identify (module docstring).

    Parameters
    ----------
    residual : callable
        ``residual(theta) -> numpy.ndarray``: the weighted residuals whose sum of squares is
        minimised.
    names : list of str
        The parameters' names.
    start, lower, upper : numpy.ndarray
        Start values and bounds, in the parameters' units.
    n_eff : float
        The residuals' effective sample size.
    noise : float
        The residual vector's norm that the measurement noise alone would give (the noise
        floor, for the gap's residual vector).

    Returns
    -------
    SubspaceFit
    """
    start, lower, upper = (np.asarray(a, float) for a in (start, lower, upper))
    width = upper - lower
    r0 = residual(start)
    if not start.size:
        return SubspaceFit([], start, np.zeros((0, 0)), r0, np.zeros((r0.size, 0)),
                           sigma2=_variance(r0, n_eff, 0))

    def scaled(u: np.ndarray) -> np.ndarray:
        return residual(lower + width * u)

    sigma2 = noise**2 / max(n_eff, 1.0)
    u0 = (start - lower) / width
    V, held, se = _directions(jacobian(residual, start, lower, upper, r0) * width,
                              np.zeros((0, start.size)), sigma2)
    stiff = np.sqrt(sigma2) / (HELD * IDENTIFIED)
    at_start = held.shape[0]
    u, evaluations, converged = u0, 0, True
    theta, r, J = start, r0, None
    # a direction that the start identifies may be flat where the fit ends (the fit moved
    # into a valley): the solver would stop anywhere along it, so it is held at the start too
    # and the rest refitted, until the directions fitted are those identified at the end
    while V.shape[1]:
        if evaluations >= MAX_NFEV:
            converged = False
            break
        u, fit = _held_fit(scaled, u0, u - held.T @ (held @ (u - u0)), held, stiff,
                           MAX_NFEV - evaluations)
        evaluations += int(fit.nfev)
        converged = bool(fit.success)
        theta = lower + width * u
        r = residual(theta)
        J = jacobian(residual, theta, lower, upper, r)
        V, flat, se_flat = _directions(J * width, held, sigma2)
        if not flat.size:
            break
        held, se = np.vstack([held, flat]), np.concatenate([se, se_flat])
    lost = [{"combination": dict(zip(names, map(float, v), strict=True)), "stderr": float(e),
             "where": "start" if i < at_start else "end"}
            for i, (v, e) in enumerate(zip(held, se, strict=True))]
    if J is None:
        J = jacobian(residual, theta, lower, upper, r)
    sigma2 = _variance(r, n_eff, V.shape[1])
    cov = np.zeros((theta.size, theta.size))
    if V.shape[1]:
        Jz = (J * width) @ V
        cov_z = sigma2 * np.linalg.pinv(Jz.T @ Jz)
        cov = (width[:, None] * V) @ cov_z @ (width[:, None] * V).T
    return SubspaceFit(list(names), theta, cov, r, J, lost, sigma2, width[:, None] * V,
                       converged)


def joint_covariance(J_phys: np.ndarray, directions: np.ndarray, J_nuis: np.ndarray,
                     sigma2: float) -> np.ndarray:
    """The covariance of the physical parameters and the nuisances fitted together, the
    physical ones over their identified directions (so the matrix is positive semi-definite).

    Parameters
    ----------
    J_phys : numpy.ndarray
        Residual Jacobian with respect to the physical parameters, the nuisances held.
    directions : numpy.ndarray
        The identified directions (``directions`` of a :class:`SubspaceFit`).
    J_nuis : numpy.ndarray
        Residual Jacobian with respect to the nuisances.
    sigma2 : float
        Residual variance per sample (inflated by ``n / n_eff``).

    Returns
    -------
    numpy.ndarray
        ``T sigma2 (J^T J)^+ T^T`` of ``J = [J_phys D, J_nuis]``, ``T = diag(D, I)``: the
        physical parameters first, then the nuisances.
    """
    J = np.hstack([J_phys @ directions, J_nuis])
    inner = sigma2 * np.linalg.pinv(J.T @ J)
    p, k, m = directions.shape[0], directions.shape[1], J_nuis.shape[1]
    T = np.zeros((p + m, k + m))
    T[:p, :k] = directions
    T[p:, k:] = np.eye(m)
    return T @ inner @ T.T


def correlation(cov: np.ndarray) -> np.ndarray:
    """The correlation matrix of a covariance (zero rows where a variance is zero).

    Parameters
    ----------
    cov : numpy.ndarray
        A covariance matrix.

    Returns
    -------
    numpy.ndarray
        ``cov_ij / sqrt(cov_ii cov_jj)``.
    """
    sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        out = cov / np.outer(sd, sd)
    return np.nan_to_num(out)
