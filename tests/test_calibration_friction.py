"""Eq. 7.1 fits on the shipped pin-on-disc data recover the generator's truth."""

import warnings

import numpy as np
import pytest

import generate
from wetclutch import wcdata
from wetclutch.calibration._errors import CalibrationError
from wetclutch.calibration._friction import (
    Samples,
    fit_surface,
    flooded_samples,
    load_dependence,
    surface_dataset,
)
from wetclutch.calibration._run import pressure_levels
from wetclutch.simulate._friction import SURFACE_PARAMS, Friction, FrictionRangeWarning

from .conftest import DATASETS

PAIRS = [("bronze_normal", "lsc_fluid"), ("bronze_low", "atf")]


def shipped(manifest, material, fluid):
    return [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
            if e["kind"] == "pin_on_disc" and e["material"] == material and e["fluid"] == fluid]


def truth_at(material, fluid, pressure):
    """Eq. 7.1 coefficients of the generator at one pressure: the material and load factors
    scale every coefficient but a3."""
    a = np.array([generate.FRICTION[fluid][k] for k in SURFACE_PARAMS])
    factor = generate.MATERIALS[material]["friction_factor"] * (
        pressure / generate.LOAD_P_REF) ** -generate.LOAD_EXPONENT_N
    a[[0, 1, 3, 4, 5, 6, 7, 8]] *= factor
    return a


def noise_mu(load):
    return np.hypot(generate.FORCE_NOISE, generate.FORCE_RESOLUTION / np.sqrt(12)) / load


@pytest.fixture(scope="module", params=PAIRS, ids=lambda p: "/".join(p))
def pair_fits(request, manifest):
    material, fluid = request.param
    datasets = shipped(manifest, material, fluid)
    fits = {p: fit_surface(flooded_samples(datasets, p)) for p in generate.PRESSURES}
    return material, fluid, datasets, fits


RMSE: dict[str, float] = {}
Z: dict[str, float] = {}


def test_rmse_equals_generator_noise_at_each_pressure(pair_fits, ledger):
    """docs/calibration.md: "the single-pressure RMSE equals the generator's noise to within
    3 %". The rms of n samples of Gaussian noise scatters by 1 / sqrt(2 n) of itself (the
    resolution's uniform part has a lighter tail, so less): with n = 4816 samples per
    pressure three of those are 3.06 %, so 3 % is a three-sigma claim."""
    material, fluid, _, fits = pair_fits
    for p, fit in fits.items():
        load = fit.samples.p.mean() * np.pi * generate.PIN_DIAMETER**2 / 4
        # the docs' 3 %: three sigma of the rms's scatter 1 / sqrt(2 n) is 3.06 % at n = 4816
        assert fit.rmse == pytest.approx(noise_mu(load), rel=0.03)
        RMSE[f"{material}/{fluid}/{p}"] = abs(fit.rmse / noise_mu(load) - 1)
    # the row once every fit has passed (a failed one leaves the claim unmeasured)
    if len(RMSE) == len(PAIRS) * len(generate.PRESSURES):
        ledger("friction_rmse", f"largest deviation {100 * max(RMSE.values()):.2f} % over "
               f"{len(RMSE)} fits (limit 3 %)")


def test_parameters_recover_within_three_standard_errors(pair_fits, ledger):
    """docs/calibration.md: "every coefficient is within 3 standard errors of the truth", so
    none may be set aside as known only in combination."""
    material, fluid, _, fits = pair_fits
    for p, fit in fits.items():
        assert fit.jointly_identifiable() == [], p
        z = (fit.a - truth_at(material, fluid, p)) / fit.stderr
        for name, zk in zip(SURFACE_PARAMS, z, strict=True):
            assert abs(zk) < 3, (p, name, zk)
        Z[f"{material}/{fluid}/{p}"] = float(np.abs(z).max())
    if len(Z) == len(PAIRS) * len(generate.PRESSURES):
        ledger("friction_recovery", f"largest |z| {max(Z.values()):.2f} over {len(Z)} fits x 9 "
               "coefficients (limit 3)")


def test_truth_within_prediction_band_over_valid_range(pair_fits):
    material, fluid, _, fits = pair_fits
    for p, fit in fits.items():
        v = np.linspace(fit.samples.v.min(), fit.samples.v.max(), 30)[:, None]
        T = np.linspace(fit.samples.T.min(), fit.samples.T.max(), 20)[None, :]
        mu, conf, pred = fit.bands(v, T)
        truth = generate.friction_truth(v, T, p, fluid, material)
        assert np.all(np.abs(mu - truth) < pred)


def test_covariance_is_honest(pair_fits):
    """The parameter error's Mahalanobis distance follows chi2(9): below its 99.9 % point."""
    from scipy import stats

    material, fluid, _, fits = pair_fits
    for p, fit in fits.items():
        err = fit.a - truth_at(material, fluid, p)
        d2 = err @ np.linalg.solve(fit.covariance, err)
        assert d2 < stats.chi2.ppf(0.999, 9), (p, d2)


def test_pooled_fit_reports_load_dependence(pair_fits):
    material, fluid, datasets, fits = pair_fits
    pooled = fit_surface(flooded_samples(datasets))
    load = load_dependence(fits, pooled, p_ref=6e6)
    n, n_err = load["load_exponent_n"], load["load_exponent_n_stderr"]
    assert abs(n - generate.LOAD_EXPONENT_N) < 3 * n_err
    expected = (2 ** generate.LOAD_EXPONENT_N - 1) / ((2 ** generate.LOAD_EXPONENT_N + 1) / 2)
    assert load["load_difference_max"] == pytest.approx(expected, abs=0.005)
    assert load["pooled_adequate"] == 1  # below paper B's 5 %


def test_fitted_dataset_schema(pair_fits):
    material, fluid, datasets, fits = pair_fits
    fit = fits[4e6]
    ds = surface_dataset(fit, material=material, fluid=fluid, pressure=4e6,
                         parents=[{"id": "x", "source_sha256": "y"}])
    assert list(ds["param"].values) == list(SURFACE_PARAMS)
    for name in ("value", "stderr", "covariance", "residual", "prediction_band"):
        assert name in ds
    for key in ("v_min", "v_max", "T_min", "T_max", "p_min", "p_max", "rmse", "pressure"):
        assert key in ds.attrs
    for name, var in ds.variables.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert ds.attrs["jointly_identifiable"] == "none"
    np.testing.assert_allclose(np.sqrt(np.diag(ds["covariance"].values)), ds["stderr"].values)


def test_series_spread_like_fig_b10(manifest):
    datasets = shipped(manifest, "bronze_normal", "lsc_fluid")
    pooled = fit_surface(flooded_samples(datasets))
    ds = surface_dataset(pooled, material="m", fluid="f", pressure=None, parents=[])
    # the three pressures differ by the documented load factor: at most 2.8 % of mu ~ 0.09
    assert 0.0 < ds.attrs["series_spread_max"] < 0.004


def test_friction_interface_and_range_warning(pair_fits):
    material, fluid, _, fits = pair_fits
    ds = surface_dataset(fits[8e6], material=material, fluid=fluid, pressure=8e6, parents=[])
    mu = Friction(ds)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inside = mu(0.25, 60.0, 8e6)
    assert inside == pytest.approx(float(ds["mu_fit"].interp(grid_v=0.25, grid_T=60.0)),
                                   abs=1e-5)
    with pytest.warns(FrictionRangeWarning, match="temperature 150..150 degC, outside"):
        mu(0.25, 150.0, 8e6)
    assert len(mu.warnings) == 1
    mu(0.25, 160.0, 8e6)  # the same excursion is recorded once
    assert len(mu.warnings) == 1


def _synthetic(n=3000, a3=12.0, v_span=0.5, T_span=(22.0, 100.0), seed=3):
    rng = np.random.default_rng(seed)
    v = rng.uniform(0, v_span, n)
    T = rng.uniform(*T_span, n)
    a = truth_at("bronze_normal", "lsc_fluid", 4e6)
    a[2] = a3
    from wetclutch.simulate._friction import friction_surface

    mu = friction_surface(v, T, a) + rng.normal(0, 5e-4, n)
    return Samples(v, T, np.full(n, 4e6), mu, np.zeros(n, int)), a


def test_jointly_identifiable_parameters_are_reported():
    # a3 = 0.3 s/m: tanh(a3 v) is linear over 0..0.5 m/s, so a2, a3 and a7 act only together
    # the seeded draw's covariance is far from singular (a2 within 2 stderr of 0, not at
    # round-off): the fit returns and names the pair; a singular covariance would be refused
    s, _ = _synthetic(a3=0.3)
    names = {n for pair in fit_surface(s).jointly_identifiable() for n in pair[:2]}
    assert {"a2", "a3"} <= names


@pytest.mark.parametrize("case, kwargs, message", [
    ("too_few", {"n": 30}, "too few for the 9 parameters"),
    ("narrow_speed", {"v_span": 0.05}, "sliding speed spans only"),
    ("narrow_temperature", {"T_span": (60.0, 65.0)}, "temperature spans only"),
])
def test_bad_fits_are_clear_errors(case, kwargs, message):
    s, _ = _synthetic(**kwargs)
    with pytest.raises(CalibrationError, match=message):
        fit_surface(s)


def test_stuck_parameter_is_named():
    # a knee far sharper than the bound: a3 ends at its upper bound
    s, _ = _synthetic(a3=5000.0)
    with pytest.raises(CalibrationError, match="stuck at a bound: a3"):
        fit_surface(s)


def test_non_converging_fit_is_an_error():
    s, _ = _synthetic()
    s.mu = s.mu + 0.01 * np.sin(40 * s.v)  # pushes the finish away from the projected start
    with pytest.raises(CalibrationError, match="did not converge"):
        fit_surface(s, max_nfev=1)


def test_all_nan_data_is_an_error(manifest):
    ds = shipped(manifest, "bronze_normal", "lsc_fluid")[0].copy(deep=True)
    ds["friction_coefficient"].values[:] = np.nan
    with pytest.raises(CalibrationError, match="no finite samples"):
        flooded_samples([ds])


def test_pressure_levels(manifest):
    datasets = shipped(manifest, "bronze_normal", "lsc_fluid")
    levels = pressure_levels(datasets)
    np.testing.assert_allclose(levels, generate.PRESSURES, rtol=0.01)
