"""The gap workflow's fit (``wetclutch.workflows.gap._fit.subspace_fit``) on residuals whose
optimum is known in closed form: bounds taken by the solver (no clipping), and a direction that
the start identifies but the fit's end does not held at its start."""

import numpy as np
import pytest

from wetclutch.workflows.gap._fit import HELD, IDENTIFIED, subspace_fit

LOWER, UPPER = np.zeros(2), np.ones(2)
NOISE, N_EFF = 0.01, 100.0   # sqrt(sigma^2) = noise / sqrt(n_eff) = 1e-3 per sample
C = 0.01                     # b's sensitivity per unit of a


def valley(theta: np.ndarray) -> np.ndarray:
    """``a`` pinned at 0.2; ``b`` seen through ``a``: its sensitivity ``C a`` is 8e-3 at the
    start (a = 0.8, standard error 0.125 of its range: identified) and 2e-3 at the end (0.5:
    not identified)."""
    a, b = theta
    return np.array([a - 0.2, C * a * (b - 0.7)])


def test_a_direction_flat_where_the_fit_ends_is_held_at_its_start():
    start = np.array([0.8, 0.3])
    fit = subspace_fit(valley, ["a", "b"], start, LOWER, UPPER, n_eff=N_EFF, noise=NOISE)
    assert [d["where"] for d in fit.not_identifiable] == ["end"]
    assert abs(fit.not_identifiable[0]["combination"]["b"]) == pytest.approx(1.0, abs=1e-6)
    assert fit.not_identifiable[0]["stderr"] > IDENTIFIED
    assert fit.identified == 2
    # b held: the stiff rows allow HELD x IDENTIFIED of the range per noise sigma, and the data's
    # pull on b is below one sigma
    assert fit.values[1] == pytest.approx(start[1], abs=HELD * IDENTIFIED)
    # a at the optimum with b held: d/da [(a - 0.2)^2 + (C a (b - 0.7))^2] = 0
    assert fit.values[0] == pytest.approx(0.2 / (1 + (C * (start[1] - 0.7)) ** 2), rel=1e-6)


def test_an_optimum_past_a_bound_ends_on_it_with_the_rest_fitted_there():
    def residual(theta):
        a, b = theta
        return np.array([a - 1.5, b - 0.3 + 0.1 * (a - 1.0)])

    fit = subspace_fit(residual, ["a", "b"], np.array([0.5, 0.5]), LOWER, UPPER,
                       n_eff=N_EFF, noise=NOISE)
    assert fit.converged and not fit.not_identifiable
    # a on its upper bound; b's residual then vanishes at b = 0.3
    assert fit.values == pytest.approx([1.0, 0.3], abs=1e-6)
