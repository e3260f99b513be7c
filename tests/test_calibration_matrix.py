"""Eq. A.13 matrix: per-cell fits, paper A's interpolation and extrapolation rules."""

import numpy as np
import pytest

import generate
from wetclutch import wcdata
from wetclutch.calibration._friction import flooded_samples
from wetclutch.calibration._matrix import fit_cell, fit_matrix
from wetclutch.simulate._friction import Friction, friction_curve_a13, friction_matrix

from .conftest import DATASETS


@pytest.fixture(scope="module", params=["lsc_fluid", "atf"])
def matrix(request, manifest):
    fluid = request.param
    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == fluid]
    s = flooded_samples(datasets)
    return fluid, fit_matrix(s, material="bronze_normal", fluid=fluid, parents=[])


def a13_fit(v: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, float]:
    """Eq. A.13 (``C1 tanh(C2 v) + C3 v^0.1 + C4``, C2 in its documented 0.05..2000 s/m) fitted
    by an implementation of its own, not ``fit_cell``'s: linear least squares in C1, C3, C4 at
    each C2 of a log grid, refined by a bounded scalar search. Returns C1..C4 and the rmse
    over samples minus 4."""
    from scipy.optimize import minimize_scalar

    def design(c2):
        return np.column_stack([np.tanh(c2 * v), np.abs(v) ** 0.1, np.ones_like(v)])

    def rss(log_c2):
        a = design(np.exp(log_c2))
        r = a @ np.linalg.lstsq(a, mu, rcond=None)[0] - mu
        return float(r @ r)

    grid = np.linspace(np.log(0.05), np.log(2000.0), 200)
    k = int(np.argmin([rss(g) for g in grid]))
    best = minimize_scalar(rss, bounds=(grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]),
                           method="bounded", options={"xatol": 1e-10})
    c2 = float(np.exp(best.x))
    c1, c3, c4 = np.linalg.lstsq(design(c2), mu, rcond=None)[0]
    return np.array([c1, c2, c3, c4]), float(np.sqrt(best.fun / (v.size - 4)))


def noise(p):
    load = p * np.pi * generate.PIN_DIAMETER**2 / 4
    return np.hypot(generate.FORCE_NOISE, generate.FORCE_RESOLUTION / np.sqrt(12)) / load


def test_cells_cover_the_measured_range(matrix):
    _, ds = matrix
    np.testing.assert_allclose(ds["pressure"].values, generate.PRESSURES, rtol=0.01)
    assert ds["temperature"].values[0] < 25 and ds["temperature"].values[-1] > 95
    assert np.isfinite(ds["value"].values).all()


def test_cell_rmse_is_noise_plus_model_form_error(matrix, manifest):
    """Each cell's rmse is the noise plus A.13's own form error, nothing more: the form error is
    what A.13 fitted to the noiseless truth at the cell's samples leaves (``a13_fit``, not the
    fit under test), the noise the generator's (``noise``). The rmse of n
    samples scatters by at most 1 / sqrt(2 n) of itself (the sample variance of Gaussian noise;
    the form error's cross term only lowers it), so each cell is held to 3 / sqrt(2 n). (The
    form error's size is not a claim: comparable to the noise for lsc_fluid, larger for atf.)"""
    fluid, ds = matrix
    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == fluid]
    s = flooded_samples(datasets)
    width = ds.attrs["temperature_bin_width"]
    form = []
    for ip, p in enumerate(ds["pressure"].values):
        at_p = np.abs(s.p - p) < 0.1 * p
        for it, Tc in enumerate(ds["temperature"].values):
            if ds["borrowed"].values[ip, it]:
                continue
            sel = at_p & (s.T >= Tc - width / 2) & (s.T < Tc + width / 2)
            exact = generate.friction_truth(s.v[sel], s.T[sel], p, fluid, "bronze_normal")
            form_rmse = a13_fit(s.v[sel], exact)[1]
            expected = np.sqrt(noise(p) ** 2 + form_rmse**2)
            assert ds["rmse"].values[ip, it] == pytest.approx(
                expected, rel=3 / np.sqrt(2 * sel.sum())), (p, Tc)
            form.append(form_rmse)
    assert len(form) > 0


def test_matrix_reproduces_truth_at_cell_centres(matrix):
    fluid, ds = matrix
    v = np.linspace(0.05, 0.45, 9)
    for p in ds["pressure"].values:
        for T, rmse, borrowed in zip(ds["temperature"].values, ds["rmse"].sel(pressure=p).values,
                                     ds["borrowed"].sel(pressure=p).values, strict=True):
            if borrowed:
                continue
            mu = friction_matrix(v, T, p, ds)
            truth = generate.friction_truth(v, T, p, fluid, "bronze_normal")
            assert np.max(np.abs(mu - truth)) < 3 * rmse, (p, T)


def test_rules_speed_and_pressure_clamps(matrix):
    _, ds = matrix
    T = 60.0
    p_lo, p_hi = ds["pressure"].values[[0, -1]]
    assert friction_matrix(0.001, T, p_lo, ds) == pytest.approx(friction_matrix(0.006, T, p_lo,
                                                                                ds))
    assert friction_matrix(0.9, T, p_lo, ds) == pytest.approx(friction_matrix(0.59, T, p_lo, ds))
    assert friction_matrix(0.2, T, 1e6, ds) == pytest.approx(friction_matrix(0.2, T, p_lo, ds))
    assert friction_matrix(0.2, T, 2e7, ds) == pytest.approx(friction_matrix(0.2, T, p_hi, ds))


def test_rules_linear_interpolation_between_cells(matrix):
    _, ds = matrix
    t0, t1 = ds["temperature"].values[3:5]
    p0, p1 = ds["pressure"].values[:2]
    v = np.array([0.05, 0.2, 0.4])
    corners = [friction_matrix(v, t, p, ds) for p in (p0, p1) for t in (t0, t1)]
    mid = friction_matrix(v, 0.5 * (t0 + t1), 0.5 * (p0 + p1), ds)
    np.testing.assert_allclose(mid, np.mean(corners, axis=0), rtol=1e-12)


def test_rules_shape_frozen_and_c4_shifted_outside(matrix):
    _, ds = matrix
    t_hi, t_lo = ds["temperature"].values[-1], ds["temperature"].values[0]
    p = ds["pressure"].values[1]
    v = np.linspace(0.01, 0.5, 7)
    above = friction_matrix(v, t_hi + 30.0, p, ds) - friction_matrix(v, t_hi, p, ds)
    np.testing.assert_allclose(above, 30.0 * ds.attrs["C4_slope_high"], rtol=1e-9)
    below = friction_matrix(v, t_lo - 20.0, p, ds) - friction_matrix(v, t_lo, p, ds)
    np.testing.assert_allclose(below, -20.0 * ds.attrs["C4_slope_low"], rtol=1e-9)
    # constant beyond the outer limits (-40, 200 degC)
    assert friction_matrix(0.2, 250.0, p, ds) == pytest.approx(friction_matrix(0.2, 200.0, p, ds))
    assert friction_matrix(0.2, -80.0, p, ds) == pytest.approx(friction_matrix(0.2, -40.0, p, ds))


def test_fitted_c4_slope_matches_the_truth_temperature_slope(manifest):
    """lsc_fluid only: atf's cells are model-form limited (see the rmse test). The slope is a
    line through the outermost SLOPE_CELLS cells' curves at SLOPE_SPEED, averaged over the
    pressures. Two parts of its error, each derived: A.13's form error, what A.13 fitted to
    the noiseless truth at the same samples makes of it (``a13_fit``, not the fit under test,
    through the same rule: coefficients averaged over the pressures, the curve read at
    SLOPE_SPEED, a line over the cells); and the noise, each cell's prediction
    scattering by about sigma sqrt(4 / n) (four parameters; the mean leverage, an upper bound
    at mid-range speeds), through the mean over the pressures and the line's fit. The fitted
    slope is within 3 sigma of the noiseless one, and so within |form| + 3 sigma of the
    truth's."""
    from wetclutch.calibration._matrix import SLOPE_CELLS, SLOPE_SPEED

    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == "lsc_fluid"]
    s = flooded_samples(datasets)
    ds = fit_matrix(s, material="m", fluid="f", parents=[])
    exact = generate.friction_truth(s.v, s.T, s.p, "lsc_fluid", "bronze_normal")
    T = ds["temperature"].values[-SLOPE_CELLS:]
    P = ds["pressure"].values
    width = ds.attrs["temperature_bin_width"]
    C = np.array([[a13_fit(s.v[sel], exact[sel])[0] for sel in
                   ((np.abs(s.p - p) < 0.1 * p) & (s.T >= Tc - width / 2) & (s.T < Tc + width / 2)
                    for Tc in T)] for p in P])
    noiseless = np.polyfit(T, friction_curve_a13(SLOPE_SPEED, np.moveaxis(C.mean(axis=0), -1, 0)),
                           1)[0]
    true_slope = np.polyfit(T, generate.friction_truth(SLOPE_SPEED, T, 6e6, "lsc_fluid",
                                                       "bronze_normal"), 1)[0]
    cell = noise(P)[:, None] * np.sqrt(4 / ds["count"].values[:, -SLOPE_CELLS:])
    mean_over_p = np.sqrt((cell**2).sum(axis=0)) / P.size
    dT = T - T.mean()
    sigma = np.sqrt(np.sum((mean_over_p * dT) ** 2)) / np.sum(dT**2)
    fitted = ds.attrs["C4_slope_high"]
    assert abs(fitted - noiseless) < 3 * sigma
    assert abs(fitted - true_slope) < abs(noiseless - true_slope) + 3 * sigma


def test_given_slope_is_used(manifest):
    e = next(e for e in manifest if e["path"].endswith("bronze_normal_lsc_fluid_4MPa.csv"))
    s = flooded_samples([wcdata.read("pin_on_disc", DATASETS / e["path"])])
    ds = fit_matrix(s, material="m", fluid="f", parents=[], c4_slope_high=-2.1e-4)
    assert ds.attrs["C4_slope_high"] == -2.1e-4
    t_hi = ds["temperature"].values[-1]
    diff = friction_matrix(0.1, t_hi + 10, 4e6, ds) - friction_matrix(0.1, t_hi, 4e6, ds)
    assert diff == pytest.approx(-2.1e-3)


def test_small_c2_is_reported_jointly_identifiable():
    rng = np.random.default_rng(5)
    v = rng.uniform(0.006, 0.59, 400)
    mu = friction_curve_a13(v, [0.5, 0.1, 0.01, 0.08]) + rng.normal(0, 2e-4, v.size)
    _, _, joint, _ = fit_cell(v, mu)
    assert joint


def test_friction_interface_accepts_matrix(matrix):
    _, ds = matrix
    mu = Friction(ds)
    assert mu(0.25, 60.0, 6e6) == pytest.approx(friction_matrix(0.25, 60.0, 6e6, ds))
