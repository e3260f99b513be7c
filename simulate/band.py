"""Uncertainty bands: the friction fit's covariance propagated into torque and temperature.

Parameter sets are drawn from the fit's normal approximation (Eq. 7.1: the full covariance;
Eq. A.13 matrices: each cell's standard errors, independently, as the matrix stores no cell
covariance), each is simulated, and the band is the central interval of the results.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import xarray as xr

from .config import ClutchConfig
from .duty import DutyCycle
from .friction_eval import Friction
from .thermal_axisym import simulate


def sample_friction(ds: xr.Dataset, rng: np.random.Generator) -> xr.Dataset:
    """One fitted-friction dataset with its coefficients drawn from their uncertainty."""
    out = ds.copy(deep=True)
    value = ds["value"].values
    if ds.attrs["kind"] == "friction_surface":
        cov = ds["covariance"].values
        out["value"].values[:] = rng.multivariate_normal(value, cov, method="cholesky")
    else:
        err = np.nan_to_num(ds["stderr"].values)
        out["value"].values[:] = value + rng.normal(size=value.shape) * err
    return out


def band(cfg: ClutchConfig, duty: DutyCycle, friction: xr.Dataset, *, samples: int = 30,
         level: float = 0.95, seed: int = 0, solver: Callable = simulate
         ) -> dict[str, np.ndarray]:
    """Lower and upper edges of the ``level`` band of torque and thermocouple temperature
    (``solver(cfg, duty, mu)``: the thermal model, by default the axisymmetric one)."""
    rng = np.random.default_rng(seed)
    torque, temperature = [], []
    for _ in range(samples):
        result = solver(cfg, duty, Friction(sample_friction(friction, rng)))
        torque.append(result.series["torque"])
        temperature.append(result.series["temperature"])
    q = [50 * (1 - level), 50 * (1 + level)]
    t_lo, t_hi = np.percentile(torque, q, axis=0)
    T_lo, T_hi = np.percentile(temperature, q, axis=0)
    return {"torque_band_low": t_lo, "torque_band_high": t_hi,
            "temperature_band_low": T_lo, "temperature_band_high": T_hi}
