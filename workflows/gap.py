"""Closing the gap: where simulation and measurement disagree, which effect is missing.

Method (each step documented on the documentation's "Closing the gap" page):

1. **Gap and noise floor.** Per trace,
   ``g_k = sqrt(((rms dM / ptp M)^2 + (rms dT / ptp T)^2) / 2)`` with ``dM``, ``dT`` simulated
   minus measured torque and thermocouple temperature; the gap is ``sqrt(mean g_k^2)``. The
   noise floor is the same formula with the measurement noise estimated from second
   differences of the residual: ``sigma^2 = mean((diff2 r)^2) / 6`` (a residual that is smooth
   model error plus white noise leaves only the noise in its differences).
2. **Nuisances first.** Each trace gets a torque zero offset (``|.| <= 2 %`` of its range), a
   thermocouple bias (``|.| <= 0.5 K``) and a time shift (``|.| <= 0.2 s``), fitted in closed
   form or by a small search for every simulation, so physics is not blamed for them.
3. **Where.** Time windows where the smoothed residual exceeds three noise sigmas, and the
   correlation of the residuals with slip speed, temperature, rate of temperature change and
   time since start.
4. **Detectability.** A candidate's largest signature within its parameter bounds (the gap
   between the model with it at each corner of its bounds and the model without it) against the
   noise floor; below 3x the floor it is ``not_identifiable`` and not tried.
5. **Which effect.** Each detectable candidate is added and its parameters fitted (lmfit,
   bounded). It is scored by a BIC on an effective sample size (10 Hz residuals are
   autocorrelated: ``n_eff = n (1 - rho) / (1 + rho)``, ``rho`` their lag-1 autocorrelation)
   and by a grouped hold-out (two folds of whole traces: fit on one, score the gap on the
   other). The best candidate is added only if its BIC improves by more than 10 and its
   hold-out gap is at least 10 % below the baseline's on the same traces; then the search
   repeats.
6. **Verdict.** ``unexplained`` is true when the final gap is more than twice the noise floor.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from itertools import combinations, product
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from calibration.errors import CalibrationError
from calibration.friction import fit_load_exponent, fit_surface, flooded_samples
from calibration.run import pressure_levels
from simulate.config import ClutchConfig
from simulate.duty import DutyCycle, for_trace, from_trace
from simulate.effects import EFFECTS, get
from simulate.friction_eval import FrictionRangeWarning, friction_surface
from simulate.run import MODELS
from wcdata.errors import InputError
from wcdata.schema import valid_samples

from .gap_fit import IDENTIFIED, SubspaceFit, correlation, joint_covariance, subspace_fit

METRIC = ("g_k = sqrt(((rms dM/ptp M)^2 + (rms dT/ptp T)^2)/2); gap = sqrt(mean_k g_k^2)")
TORQUE_OFFSET = 0.02     # of the trace's torque range
TEMPERATURE_BIAS = 0.5   # K
TIME_SHIFT = 0.2         # s
DETECTABLE = 3.0         # x noise floor
BIC_MIN = 10.0
HOLDOUT_MIN = 0.0        # each fold's held-out gap must fall below the baseline's
UNEXPLAINED = 2.0        # x noise floor
START_SAMPLES = 5        # readings whose median starts the simulations (0.4 s at 10 Hz)


def fitted_params(name: str) -> tuple[str, ...]:
    """The parameters the workflow fits for a candidate (each effect declares them; the others
    stay at their defaults).

    Parameters
    ----------
    name : str
        The candidate effect's name.

    Returns
    -------
    tuple of str
        The names of the fitted parameters (empty: the effect has none to fit).

    Raises
    ------
    wcdata.errors.InputError
        ``name`` is not a registered effect.
    """
    return get(name).fitted_params


def __getattr__(name: str):
    """``FITTED`` of the first round: now each effect's ``fitted_params``."""
    if name == "FITTED":
        warnings.warn("FITTED is deprecated: use fitted_params(name) or "
                      "simulate.effects.get(name).fitted_params", DeprecationWarning,
                      stacklevel=2)
        return {e: fitted_params(e) for e in EFFECTS}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class Trace:
    """A measured trace prepared for comparison.

    Parameters
    ----------
    id : str
        The trace's identifier (its store id, or ``traceK`` by position).
    time : numpy.ndarray
        Sample times from zero [s].
    torque : numpy.ndarray
        Measured torque [N m].
    temperature : numpy.ndarray
        Measured thermocouple temperature [degC].
    slip : numpy.ndarray
        Slip speed between the discs [rad/s].
    dataset : xarray.Dataset
        The ``rig_trace`` dataset it was prepared from (the duty and the configuration of
        its simulations come from it).
    """

    id: str
    time: np.ndarray
    torque: np.ndarray
    temperature: np.ndarray
    slip: np.ndarray
    dataset: xr.Dataset

    @property
    def start_temperature(self) -> float:
        """The temperature the simulations start from [degC]: the median of the first
        ``START_SAMPLES`` readings (one reading carries its noise into the whole trace)."""
        return float(np.median(self.temperature[:START_SAMPLES]))

    @property
    def duty(self) -> DutyCycle:
        """The trace's duty, started at :attr:`start_temperature`."""
        return from_trace(self.dataset, start_temperature=self.start_temperature)

    @property
    def ptp_torque(self) -> float:
        return max(float(np.ptp(self.torque)), 1e-9)

    @property
    def ptp_temperature(self) -> float:
        return max(float(np.ptp(self.temperature)), 1e-9)


def prepare(traces: list[xr.Dataset]) -> list[Trace]:
    """The rig traces as :class:`Trace` objects, times from zero.

    Parameters
    ----------
    traces : list of xarray.Dataset
        ``rig_trace`` datasets (torque, temperature, slip speed and axial force on ``time``).

    Raises
    ------
    CalibrationError
        Naming the trace: a variable missing, or fewer than 10 samples to compare over.
    """
    out = []
    for k, ds in enumerate(traces):
        ds = valid_samples(ds)
        name = ds.attrs.get("source_file") or ds.attrs.get("store_id")
        missing = [v for v in ("torque", "temperature", "slip_speed", "axial_force")
                   if v not in ds]
        if missing:
            raise CalibrationError(f"trace lacks {', '.join(missing)}", file=name)
        t = ds["time"].values - ds["time"].values[0]
        if t.size < 10 or t[-1] <= 0:
            raise CalibrationError("no time overlap to compare over (fewer than 10 samples)",
                                   file=name)
        out.append(Trace(ds.attrs.get("store_id", f"trace{k}"), t, ds["torque"].values,
                         ds["temperature"].values, ds["slip_speed"].values, ds))
    return out


@dataclass
class Model:
    """A clutch configuration with a set of effects and the friction to simulate with.

    Parameters
    ----------
    cfg : simulate.config.ClutchConfig
        The clutch configuration (a preset); each trace adapts it to its duty.
    effects : dict
        The effects switched on, each with its parameters.
    mu : object
        The friction: a ``simulate.friction_eval.Friction`` of a fitted dataset, or a callable
        ``mu(v, T, p)``.
    step : float, optional
        The time step of the simulations [s].
    defaults : dict, optional
        Per-effect parameter defaults replacing the effect's own, e.g. ``p_ref`` [Pa] of
        ``load_dependent_friction``.
    cache : dict, optional
        The simulations already run, keyed by trace and effects (filled by
        :meth:`workflows.gap.Model.run`).
    model : str, optional
        The thermal model, a key of ``simulate.run.MODELS`` (``axisym`` or ``sector3d``).
    """

    cfg: ClutchConfig
    effects: dict[str, dict]
    mu: object
    step: float = 0.2
    defaults: dict = field(default_factory=dict)   # per-effect parameter defaults (p_ref)
    cache: dict = field(default_factory=dict)
    model: str = "axisym"                          # the thermal model (simulate.run.MODELS)

    def with_effect(self, name: str, params: dict) -> Model:
        """A copy with the effect ``name`` added, or its parameters replaced.

        The copy shares the simulation cache (keyed by the effects and their parameters);
        this model is unchanged.

        Parameters
        ----------
        name : str
            The effect's name.
        params : dict
            All its parameters, name to value.

        Returns
        -------
        workflows.gap.Model
            The new model.
        """
        return Model(self.cfg, {**self.effects, name: params}, self.mu, self.step,
                     self.defaults, self.cache, model=self.model)

    def with_defaults(self, name: str, params: dict) -> Model:
        """A copy whose parameter defaults of effect ``name`` include ``params`` (a
        discrepancy term's driver scale, say).

        Parameters
        ----------
        name : str
            The effect's name.
        params : dict
            Parameter name -> default value.

        Returns
        -------
        workflows.gap.Model
            The new model (same effects, the same simulation cache).
        """
        defaults = {**self.defaults, name: {**self.defaults.get(name, {}), **params}}
        return Model(self.cfg, dict(self.effects), self.mu, self.step, defaults, self.cache,
                     model=self.model)

    def run(self, trace: Trace) -> tuple[np.ndarray, np.ndarray]:
        """Simulated torque and thermocouple temperature for the trace's duty.

        The trace's duty and configuration are simulated (once per trace and set of effects:
        the result is cached); the times are the simulation's, from the start of the duty,
        and are interpolated onto ``trace.time`` by the callers.

        Parameters
        ----------
        trace : workflows.gap.Trace
            The measured trace to simulate.

        Returns
        -------
        t : numpy.ndarray
            The simulation's times [s].
        M : numpy.ndarray
            Simulated torque [N m].
        T : numpy.ndarray
            Simulated thermocouple temperature [degC].
        """
        key = (trace.id, repr(sorted((k, sorted(v.items())) for k, v in self.effects.items())))
        if key not in self.cache:
            cfg = for_trace(self.cfg, trace.dataset).with_effects(self.effects)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FrictionRangeWarning)
                r = MODELS[self.model](cfg, trace.duty, self.mu, dt=self.step)
            self.cache[key] = (r.time, r.series["torque"], r.series["temperature"])
        t, M, T = self.cache[key]
        return t, M, T


def _aligned(model: Model, trace: Trace) -> tuple[np.ndarray, np.ndarray, dict]:
    """Simulated minus measured torque and temperature after the nuisances are fitted."""
    t, M, T = model.run(trace)
    best = None
    for shift in np.linspace(-TIME_SHIFT, TIME_SHIFT, 9):
        dM = np.interp(trace.time - shift, t, M) - trace.torque
        dT = np.interp(trace.time - shift, t, T) - trace.temperature
        offM = float(np.clip(-dM.mean(), -TORQUE_OFFSET * trace.ptp_torque,
                             TORQUE_OFFSET * trace.ptp_torque))
        offT = float(np.clip(-dT.mean(), -TEMPERATURE_BIAS, TEMPERATURE_BIAS))
        dM, dT = dM + offM, dT + offT
        score = (np.mean(dM**2) / trace.ptp_torque**2 + np.mean(dT**2) / trace.ptp_temperature**2)
        if best is None or score < best[0]:
            best = (score, dM, dT, {"time_shift": float(shift), "torque_offset": offM,
                                    "temperature_bias": offT})
    return best[1], best[2], best[3]


def trace_gap(dM: np.ndarray, dT: np.ndarray, trace: Trace) -> float:
    """The gap ``g_k`` of one trace: its rms residuals relative to the measured ranges.

    ``g_k = sqrt(((rms dM / ptp M)^2 + (rms dT / ptp T)^2) / 2)``, step 1 of the method above
    (ranges below 1e-9 count as 1e-9).

    Parameters
    ----------
    dM : numpy.ndarray
        Simulated minus measured torque on the trace's times [N m].
    dT : numpy.ndarray
        Simulated minus measured thermocouple temperature [K].
    trace : workflows.gap.Trace
        The trace, for its measured torque and temperature ranges.

    Returns
    -------
    float
        The gap ``g_k`` [-].
    """
    rm = np.sqrt(np.mean(dM**2)) / trace.ptp_torque
    rt = np.sqrt(np.mean(dT**2)) / trace.ptp_temperature
    return float(np.sqrt((rm**2 + rt**2) / 2))


def gap_of(model: Model, traces: list[Trace]) -> tuple[float, list]:
    """The gap of ``model`` on ``traces`` and the per-trace residuals and nuisances.

    The nuisances (torque offset, thermocouple bias, time shift) are fitted per trace first;
    the gap is ``sqrt(mean g_k^2)`` over the traces (:func:`workflows.gap.trace_gap`).

    Parameters
    ----------
    model : workflows.gap.Model
        The model to simulate.
    traces : list of workflows.gap.Trace
        The measured traces.

    Returns
    -------
    gap : float
        The gap [-].
    parts : list of tuple
        Per trace ``(dM, dT, nuisances)``: the torque [N m] and temperature [K] residuals
        after alignment, and the fitted ``time_shift`` [s], ``torque_offset`` [N m] and
        ``temperature_bias`` [K].
    """
    parts = [_aligned(model, tr) for tr in traces]
    g = [trace_gap(dM, dT, tr) for (dM, dT, _), tr in zip(parts, traces, strict=True)]
    return float(np.sqrt(np.mean(np.square(g)))), parts


def noise_floor(parts: list, traces: list[Trace]) -> tuple[float, list[dict]]:
    """The gap formula applied to the noise estimated from second differences.

    Per trace and quantity, ``sigma^2 = mean((r[i+1] - 2 r[i] + r[i-1])^2) / 6`` of the
    residual ``r`` (white noise of variance sigma^2 gives second differences of variance
    6 sigma^2; a smooth model error, which leaks into first differences as ``dt r'``, leaks
    into second ones only as ``dt^2 r''``).

    Parameters
    ----------
    parts : list of tuple
        The per-trace ``(dM, dT, nuisances)`` of :func:`workflows.gap.gap_of`.
    traces : list of workflows.gap.Trace
        The traces, in the same order.

    Returns
    -------
    floor : float
        The noise floor [-], comparable with the gap.
    sigmas : list of dict
        Per trace, the noise sigmas of ``torque`` [N m] and ``temperature`` [K].
    """
    g, sigmas = [], []
    for (dM, dT, _), tr in zip(parts, traces, strict=True):
        sM = float(np.sqrt(np.mean(np.diff(dM, 2) ** 2) / 6))
        sT = float(np.sqrt(np.mean(np.diff(dT, 2) ** 2) / 6))
        sigmas.append({"torque": sM, "temperature": sT})
        g.append(np.sqrt(((sM / tr.ptp_torque) ** 2 + (sT / tr.ptp_temperature) ** 2) / 2))
    return float(np.sqrt(np.mean(np.square(g)))), sigmas


def _where(parts: list, traces: list[Trace], sigmas: list[dict]) -> list[dict]:
    """Windows of large residual and the correlations of the residual with its drivers."""
    out = []
    for (dM, dT, _), tr, sig in zip(parts, traces, sigmas, strict=True):
        for name, resid, s in (("temperature", dT, sig["temperature"]),
                               ("torque", dM, sig["torque"])):
            smooth = np.convolve(resid, np.ones(9) / 9, mode="same")
            big = np.abs(smooth) > 3 * max(s, 1e-12)
            if big.any():
                idx = np.flatnonzero(big)
                out.append({"trace": tr.id, "quantity": name,
                            "t_start": float(tr.time[idx[0]]), "t_end": float(tr.time[idx[-1]]),
                            "mean_residual": float(np.mean(resid[idx])),
                            "fraction_of_time": float(big.mean())})
            drivers = {"slip_speed": tr.slip, "temperature": tr.temperature,
                       "temperature_rate": np.gradient(tr.temperature, tr.time),
                       "time_since_start": tr.time}
            corr = {}
            for dname, x in drivers.items():
                if np.std(x) > 0 and np.std(resid) > 0:
                    corr[dname] = float(np.corrcoef(x, resid)[0, 1])
            if corr:
                top = max(corr, key=lambda k: abs(corr[k]))
                out.append({"trace": tr.id, "quantity": name, "correlates_with": top,
                            "correlation": corr[top]})
    return out


def _residual_vector(parts: list, traces: list[Trace]) -> np.ndarray:
    k = len(traces)
    chunks = []
    for (dM, dT, _), tr in zip(parts, traces, strict=True):
        scale = np.sqrt(2 * dM.size * k)
        chunks += [dM / tr.ptp_torque / scale, dT / tr.ptp_temperature / scale]
    return np.concatenate(chunks)


def _effective_n(parts: list) -> tuple[float, float]:
    rhos, n = [], 0
    for dM, dT, _ in parts:
        for r in (dM, dT):
            n += r.size
            if np.std(r) > 0 and r.size > 2:
                rhos.append(float(np.corrcoef(r[:-1], r[1:])[0, 1]))
    rho = float(np.clip(np.mean(rhos) if rhos else 0.0, 0.0, 0.999))
    return n * (1 - rho) / (1 + rho), rho


def _start_value(p) -> float:
    if p.default is not None and p.lower < p.default < p.upper:
        return float(p.default)
    return float(p.lower + 0.1 * (p.upper - p.lower))


def _params_for(model: Model, name: str, values: dict) -> dict:
    defaults = {p.name: p.default for p in get(name).params}
    return {**defaults, **model.defaults.get(name, {}), **values}


def _specs(model: Model, names: list[str], fitted: dict | None = None) -> list[tuple]:
    """(effect, parameter, lower, upper, start) of every parameter fitted, in order: the
    value in the model when it is inside the bounds, else the default when it is (or 10 % into
    the bounds)."""
    out = []
    for name in names:
        chosen = (fitted or {}).get(name) or fitted_params(name)
        for pname in chosen:
            p = get(name).param(pname)
            now = model.effects.get(name, {}).get(pname)
            # off a bound: an effect may be invisible at it (a lag shorter than the step)
            start = float(now) if now is not None and p.lower < now < p.upper \
                else _start_value(p)
            out.append((name, pname, float(p.lower), float(p.upper), start))
    return out


def _with_values(model: Model, specs: list[tuple], theta) -> Model:
    values: dict[str, dict] = {}
    for (name, pname, *_), v in zip(specs, theta, strict=True):
        values.setdefault(name, {})[pname] = float(v)
    for name, vals in values.items():
        model = model.with_effect(name, _params_for(model, name, {
            **model.effects.get(name, {}), **vals}))
    return model


def fit_effects(model: Model, names: list[str], traces: list[Trace], *,
                fitted: dict | None = None, n_eff: float | None = None,
                noise: float | None = None, max_nfev: int = 40) -> tuple[Model, SubspaceFit]:
    """Fit the parameters of the effects ``names`` together on ``traces`` (nuisances fitted
    per trace at every evaluation), over the combinations the data identify
    (:func:`workflows.gap_fit.subspace_fit`).

    Parameters
    ----------
    model : workflows.gap.Model
        The model; effects of ``names`` it lacks are added.
    names : list of str
        The effects whose parameters are fitted.
    traces : list of workflows.gap.Trace
        The traces to fit on.
    fitted : dict, optional
        Effect -> the parameters to fit, where not the effect's ``fitted_params``.
    n_eff : float, optional
        The residuals' effective sample size (default: from the model's residuals).
    noise : float, optional
        The noise floor (default: :func:`noise_floor` of the model's residuals), against
        which identifiability is judged.
    max_nfev : int, optional
        Largest number of evaluations of the fit.

    Returns
    -------
    model : workflows.gap.Model
        The model with the fitted values.
    fit : workflows.gap_fit.SubspaceFit
        Values, covariance, residual and the directions not identified; parameters are named
        ``effect.parameter``.
    """
    for name in names:
        if name not in model.effects:
            model = model.with_effect(name, _params_for(model, name, {}))
    specs = _specs(model, names, fitted)
    if n_eff is None or noise is None:
        parts = gap_of(model, traces)[1]
        n_eff = _effective_n(parts)[0] if n_eff is None else n_eff
        noise = noise_floor(parts, traces)[0] if noise is None else noise

    def residual(theta):
        return _residual_vector(gap_of(_with_values(model, specs, theta), traces)[1], traces)

    fit = subspace_fit(residual, [f"{s[0]}.{s[1]}" for s in specs], np.array([s[4] for s in specs]),
                       np.array([s[2] for s in specs]), np.array([s[3] for s in specs]),
                       n_eff=n_eff, noise=noise, max_nfev=max_nfev)
    return _with_values(model, specs, fit.values), fit


def fit_candidate(model: Model, name: str, traces: list[Trace]) -> tuple[dict, float]:
    """Fit the candidate's parameters on ``traces``; returns them and the gap reached.

    A bounded least-squares fit (lmfit) of the parameter combinations of the effect's fitted
    parameters that the traces identify (:func:`fit_effects`), from their defaults (or 10 %
    into their bounds); an effect with none is just added.

    Parameters
    ----------
    model : workflows.gap.Model
        The model without the candidate.
    name : str
        The candidate effect.
    traces : list of workflows.gap.Trace
        The traces to fit on.

    Returns
    -------
    values : dict
        The fitted parameters, name to value (empty if the effect fits none).
    gap : float
        The gap of the model with the candidate at those values [-].
    """
    if not fitted_params(name):
        return {}, gap_of(model.with_effect(name, _params_for(model, name, {})), traces)[0]
    _, fit = fit_effects(model, [name], traces)
    return ({k.split(".", 1)[1]: float(v) for k, v in zip(fit.names, fit.values, strict=True)},
            fit.gap)


def nuisance_jacobian(model: Model, traces: list[Trace], parts: list) -> tuple[list, np.ndarray]:
    """The residual vector's derivatives with respect to every trace's nuisances.

    Parameters
    ----------
    model : workflows.gap.Model
        The model at the fitted values.
    traces : list of workflows.gap.Trace
        The traces.
    parts : list of tuple
        The model's :func:`gap_of` parts (their nuisances).

    Returns
    -------
    names : list of str
        ``nuisance.<trace>.time_shift``, ``.torque_offset`` and ``.temperature_bias``.
    jacobian : numpy.ndarray
        One column per name, rows as :func:`workflows.gap.gap_of`'s residual vector.
    """
    k = len(traces)
    sizes = [2 * tr.time.size for tr in traces]
    rows = int(np.sum(sizes))
    names, cols = [], []
    at = 0
    for tr, (_, _, nuis) in zip(traces, parts, strict=True):
        n = tr.time.size
        scale = np.sqrt(2 * n * k)
        t, M, T = model.run(tr)
        shifted = tr.time - nuis["time_shift"]
        dMdt = np.interp(shifted, t, np.gradient(M, t))
        dTdt = np.interp(shifted, t, np.gradient(T, t))
        for what, chunk in (("time_shift", np.concatenate([-dMdt / tr.ptp_torque,
                                                           -dTdt / tr.ptp_temperature])),
                            ("torque_offset", np.concatenate([np.full(n, 1 / tr.ptp_torque),
                                                              np.zeros(n)])),
                            ("temperature_bias", np.concatenate([
                                np.zeros(n), np.full(n, 1 / tr.ptp_temperature)]))):
            col = np.zeros(rows)
            col[at:at + 2 * n] = chunk / scale
            names.append(f"nuisance.{tr.id}.{what}")
            cols.append(col)
        at += 2 * n
    return names, np.column_stack(cols)


NUISANCE_BOUNDS = {"time_shift": TIME_SHIFT, "temperature_bias": TEMPERATURE_BIAS}
ABSORBS = 0.9   # |correlation| of a nuisance with a physical parameter that is reported


def joint_refit(model: Model, names: list[str], traces: list[Trace], *,
                fitted: dict | None = None, n_eff: float, noise: float) -> tuple[Model, dict]:
    """Refit every accepted effect's parameters together, and report their standard errors and
    correlations, the nuisances' included.

    The covariance is that of the physical parameters and every trace's nuisances fitted
    together (:func:`workflows.gap_fit.joint_covariance`); a nuisance at its bound, or
    correlated beyond ``ABSORBS`` with a physical parameter, is reported in ``warnings`` (it
    may be standing in for physics).

    Parameters
    ----------
    model : workflows.gap.Model
        The model with the accepted effects.
    names : list of str
        The accepted effects (in the order accepted).
    traces : list of workflows.gap.Trace
        The traces.
    fitted : dict, optional
        Effect -> the parameters to fit, where not the effect's ``fitted_params``.
    n_eff : float
        The residuals' effective sample size.
    noise : float
        The noise floor (identifiability is judged against it).

    Returns
    -------
    model : workflows.gap.Model
        The refitted model.
    info : dict
        ``parameters`` (``effect.parameter`` -> ``{"value", "stderr"}``), ``covariance``
        (``names`` and ``matrix``: physical parameters then nuisances), ``correlations``
        (pairs beyond 0.5), ``not_identifiable`` (directions, as combinations) and
        ``warnings``.
    """
    fitted_names = [n for n in names if (fitted or {}).get(n) or fitted_params(n)]
    if not fitted_names:
        return model, {"parameters": {}, "covariance": {"names": [], "matrix": []},
                       "correlations": [], "not_identifiable": [], "warnings": []}
    model, fit = fit_effects(model, fitted_names, traces, fitted=fitted, n_eff=n_eff,
                             noise=noise)
    parts = gap_of(model, traces)[1]
    nuis_names, J_nuis = nuisance_jacobian(model, traces, parts)
    cov = joint_covariance(fit.jacobian, J_nuis, fit.sigma2)
    p = len(fit.names)
    # the physical block: from the identified subspace (zero along what is not identified)
    cov[:p, :p] = fit.covariance
    all_names = fit.names + nuis_names
    corr = correlation(cov)
    pairs, warnings_ = [], []
    for i in range(len(all_names)):
        for j in range(i + 1, len(all_names)):
            if i < p and abs(corr[i, j]) > 0.5:
                pairs.append({"a": all_names[i], "b": all_names[j],
                              "correlation": float(corr[i, j])})
                if j >= p and abs(corr[i, j]) > ABSORBS:
                    warnings_.append(f"{all_names[j]} correlates with {all_names[i]} "
                                     f"(r = {corr[i, j]:+.2f}): the nuisance may absorb it")
    for tr, (_, _, nuis) in zip(traces, parts, strict=True):
        for what, bound in NUISANCE_BOUNDS.items():
            if abs(nuis[what]) >= 0.99 * bound:
                warnings_.append(f"nuisance.{tr.id}.{what} is at its bound ({nuis[what]:+g}): "
                                 "it may be standing in for an effect")
    info = {"parameters": {n: {"value": float(v), "stderr": float(e)} for n, v, e in zip(
                fit.names, fit.values, np.sqrt(np.clip(np.diag(cov)[:p], 0, None)),
                strict=True)},
            "covariance": {"names": all_names, "matrix": cov.tolist()},
            "correlations": pairs, "not_identifiable": fit.not_identifiable,
            "warnings": warnings_}
    return model, info


def signature(model: Model, name: str, traces: list[Trace]) -> float:
    """The largest gap between the model with the candidate (at its parameter-bound corners)
    and without it, on the measured ranges.

    Parameters
    ----------
    model : workflows.gap.Model
        The model without the candidate.
    name : str
        The candidate effect.
    traces : list of workflows.gap.Trace
        The traces to simulate (their measured ranges scale the differences).

    Returns
    -------
    float
        The candidate's signature [-], compared with the noise floor (step 4 above).
    """
    effect = get(name)
    corners = [dict(zip(effect.fitted_params, c, strict=True)) for c in product(
        *[(effect.param(p).lower, effect.param(p).upper) for p in effect.fitted_params])]
    base = [model.run(tr) for tr in traces]
    best = 0.0
    for values in corners or [{}]:
        trial = model.with_effect(name, _params_for(model, name, values))
        g = []
        for tr, (t, M, T) in zip(traces, base, strict=True):
            _, M2, T2 = trial.run(tr)
            g.append(trace_gap(np.interp(tr.time, t, M2 - M), np.interp(tr.time, t, T2 - T), tr))
        best = max(best, float(np.sqrt(np.mean(np.square(g)))))
    return best


PAIR_BUDGET = 6   # candidate pairs tried when no single candidate is accepted
TERM_PREFIX = "discrepancy_"


def _effect_values(info: dict, name: str, what: str = "value") -> dict:
    prefix = f"{name}."
    return {k[len(prefix):]: v[what] for k, v in info.get("parameters", {}).items()
            if k.startswith(prefix)}


def _score(model: Model, names: list[str], traces: list[Trace], folds: list, n_eff: float,
           gap_now: float, noise: float, fitted: dict | None = None) -> dict | None:
    """Fit ``names`` together and score them: BIC gain on n_eff and the hold-out of each fold
    (None when none of their parameter combinations is identified)."""
    trial, fit = fit_effects(model, names, traces, fitted=fitted, n_eff=n_eff, noise=noise)
    k = len(fit.names) - len(fit.not_identifiable)
    if fit.names and k == 0:
        return None
    gap_c = fit.gap if fit.names else gap_of(trial, traces)[0]
    d_bic = n_eff * np.log(gap_now**2 / max(gap_c**2, 1e-300)) - max(k, 1) * np.log(n_eff)
    holds = []
    for train, test in (folds, folds[::-1]):
        held, _ = fit_effects(model, names, train, fitted=fitted, noise=noise)
        holds.append(float(1 - gap_of(held, test)[0] / gap_of(model, test)[0]))
    return {"names": list(names), "model": trial, "fit": fit, "gap": gap_c,
            "delta_bic": float(d_bic), "holdout": holds,
            "values": {n: round(float(v), 6) for n, v in zip(fit.names, fit.values,
                                                             strict=True)}}


def _passes(trial: dict) -> bool:
    return trial["delta_bic"] > BIC_MIN and min(trial["holdout"]) > HOLDOUT_MIN


def _pairs(model: Model, scored: list[dict], traces: list[Trace], folds: list, n_eff: float,
           gap_now: float, noise: float, report: dict, progress) -> list[dict]:
    """Pairs of the scored candidates, the largest single gains first, within
    ``PAIR_BUDGET``; those that pass."""
    gain = {t["names"][0]: gap_now - t["gap"] for t in scored}
    pairs = sorted(combinations(gain, 2), key=lambda ab: -(gain[ab[0]] + gain[ab[1]]))
    passing = []
    for a, b in pairs[:PAIR_BUDGET]:
        trial = _score(model, [a, b], traces, folds, n_eff, gap_now, noise)
        if trial is None:
            continue
        report["pairs_tried"].append({"effects": [a, b], "gap": trial["gap"],
                                      "delta_bic": trial["delta_bic"],
                                      "holdout_improvement": trial["holdout"]})
        progress(f"  pair {a} + {b}: gap {gap_now:.4f} -> {trial['gap']:.4f}, dBIC "
                 f"{trial['delta_bic']:.1f}, hold-out improvement "
                 f"{100 * min(trial['holdout']):.0f} / {100 * max(trial['holdout']):.0f} %")
        if _passes(trial):
            passing.append(trial)
    return passing


def close_the_gap(cfg: ClutchConfig, traces_ds: list[xr.Dataset], mu, *,
                  baseline: dict[str, dict] | None = None,
                  candidates: list[str] | None = None, step: float = 0.2,
                  progress=print, model: str = "axisym",
                  friction_sha256: str | None = None) -> dict:
    """Run the workflow with the thermal ``model`` (``axisym`` or ``sector3d``); returns the
    JSON-ready report (the gap contract, plus details).

    Parameters
    ----------
    cfg : simulate.config.ClutchConfig
        The clutch configuration of the baseline model (a preset).
    traces_ds : list of xarray.Dataset
        At least two ``rig_trace`` datasets (the hold-out needs two folds of whole traces).
    mu : object
        The friction: a ``simulate.friction_eval.Friction`` of a fitted dataset (whose
        reference pressure is ``p_ref`` of ``load_dependent_friction``), or a callable
        ``mu(v, T, p)`` (``p_ref`` is then the median nominal pressure of the traces [Pa]).
    baseline : dict, optional
        The baseline's effects with their parameters (default: those of ``cfg``).
    candidates : list of str, optional
        The effects the workflow may add (default: every registered effect not in the
        baseline).
    step : float, optional
        The time step of the simulations [s].
    progress : callable, optional
        Called with a line of text per candidate scored and per effect added (default:
        ``print``).
    model : str, optional
        The thermal model: ``axisym`` (paper A) or ``sector3d`` (paper E).
    friction_sha256 : str, optional
        The sha256 of the friction dataset's file, recorded so that a later step (``simulate
        --band N --gap GAP.json``) can check it uses the same friction.

    Returns
    -------
    dict
        ``metric``, ``gap_initial``, ``gap_final``, ``noise_floor``, ``added``,
        ``not_identifiable``, ``rejected``, ``steps`` (per effect added: the gaps before and
        after, the jointly refitted parameters and their standard errors, BIC gain, hold-out
        improvement and signature), ``discovered`` (the discrepancy terms,
        :func:`workflows.discover.propose`) and ``unexplained``; the joint refit's
        ``parameters`` (``effect.parameter`` -> ``{"value", "stderr"}``), ``covariance``
        (``names``, ``matrix``, nuisances included), ``correlations``,
        ``nuisance_warnings`` and ``not_identifiable_combinations``; ``band`` and
        ``band_coverage`` (:func:`workflows.predict.calibrate_band`); ``effects`` (the
        final model's), ``friction_sha256`` and ``traces``; the details ``preset``,
        ``model``, ``baseline_effects``, ``where``, ``nuisances``, ``noise_sigma``,
        ``pairs_tried`` and ``thresholds``; and, for :func:`workflows.gap.plot_gap`, the
        final model and the traces in ``_model`` and ``_traces``
        (:func:`workflows.gap.report_json` drops them).

    Raises
    ------
    calibration.errors.CalibrationError
        Fewer than two traces, a trace that cannot be compared
        (:func:`workflows.gap.prepare`), or an unknown candidate.
    """
    traces = prepare(traces_ds)
    if len(traces) < 2:
        raise CalibrationError("the gap workflow needs at least two traces (for the hold-out)")
    effects = dict(cfg.effects if baseline is None else baseline)
    # a fitted friction dataset fixes load_dependent_friction's p_ref (the effect resolves it);
    # for a bare mu(v, T, p) one p_ref serves every trace: the middle of their pressures
    defaults = {} if hasattr(mu, "reference_pressure") else {"load_dependent_friction": {
        "p_ref": float(np.median([np.median(tr.dataset["axial_force"].values) / cfg.net_area
                                  for tr in traces]))}}
    # the default: every registered effect but the generic terms, which discovery fits
    pool = [c for c in (candidates or [e for e in EFFECTS if e not in effects
                                       and not e.startswith(TERM_PREFIX)])
            if c not in effects]
    for c in pool:
        if c not in EFFECTS:
            try:
                get(c)
            except InputError as err:
                raise CalibrationError(f"candidate: {err}") from None
    # discover builds on this module's Model and fits (imported here: it imports this module)
    from .discover import TERMS, propose, scales

    model = Model(cfg, effects, mu, step, defaults=defaults, model=model)
    gap0, parts = gap_of(model, traces)
    floor, sigmas = noise_floor(parts, traces)
    report = {"metric": METRIC, "gap_initial": gap0, "gap_final": gap0, "noise_floor": floor,
              "added": [], "not_identifiable": [], "rejected": [], "steps": [],
              "discovered": [], "parameters": {}, "covariance": {"names": [], "matrix": []},
              "correlations": [], "nuisance_warnings": [], "not_identifiable_combinations": [],
              "pairs_tried": [],
              "preset": cfg.name, "model": model.model, "baseline_effects": sorted(effects),
              "where": _where(parts, traces, sigmas),
              "nuisances": {tr.id: p[2] for tr, p in zip(traces, parts, strict=True)},
              "noise_sigma": {tr.id: s for tr, s in zip(traces, sigmas, strict=True)},
              "thresholds": {"detectable": DETECTABLE, "bic": BIC_MIN,
                             "holdout": HOLDOUT_MIN, "unexplained": UNEXPLAINED,
                             "pair_budget": PAIR_BUDGET, "identified": IDENTIFIED}}
    folds = [traces[0::2], traces[1::2]]
    gap_now = gap0
    accepted: list[str] = []
    fitted: dict[str, tuple] = {}
    info: dict = {}
    scale = None
    while True:
        n_eff, rho = _effective_n(parts)
        scored = []
        for name in list(pool):
            sig = signature(model, name, traces)
            if sig < DETECTABLE * floor:
                progress(f"  {name}: largest signature {sig:.4f} < {DETECTABLE:g} x noise "
                         f"floor {floor:.4f}: not identifiable")
                report["not_identifiable"].append(name)
                pool.remove(name)
                continue
            trial = _score(model, [name], traces, folds, n_eff, gap_now, floor)
            if trial is None:
                progress(f"  {name}: no combination of its parameters is identified")
                report["not_identifiable"].append(name)
                pool.remove(name)
                continue
            trial["signature"] = sig
            progress(f"  {name}: signature {sig:.4f}, fitted {trial['values']}, gap "
                     f"{gap_now:.4f} -> {trial['gap']:.4f}, dBIC {trial['delta_bic']:.1f} "
                     f"(n_eff {n_eff:.0f}, rho {rho:.2f}), hold-out improvement "
                     f"{100 * min(trial['holdout']):.0f} / {100 * max(trial['holdout']):.0f} %")
            scored.append(trial)
        passing = [t for t in scored if _passes(t)]
        if not passing and gap_now > UNEXPLAINED * floor and len(scored) >= 2:
            passing = _pairs(model, scored, traces, folds, n_eff, gap_now, floor, report,
                             progress)
        best = max(passing, key=lambda t: t["delta_bic"]) if passing else None
        term = None
        if gap_now > UNEXPLAINED * floor and len(report["discovered"]) < TERMS:
            if scale is None:
                scale = scales(model, traces)
            term = propose(model, traces, floor, scale, progress=progress,
                           beat=best["delta_bic"] if best else -np.inf)
        for t in scored:
            if t is not best and t["names"][0] not in report["rejected"]:
                report["rejected"].append(t["names"][0])
        if term is not None:
            best = term
            fitted.update(term["fitted"])
            report["discovered"].append(term["entry"])
            progress(f"discovered: {term['entry']['description']}")
        if best is None:
            break
        report["rejected"] = [r for r in report["rejected"] if r not in best["names"]]
        before_parts = parts
        accepted += best["names"]
        model, info = joint_refit(best["model"], accepted, traces, fitted=fitted, n_eff=n_eff,
                                  noise=floor)
        gap_after, parts = gap_of(model, traces)
        if term is not None:
            term["entry"]["gap_after_refit"] = gap_after
        for name in best["names"] if term is None else []:
            report["steps"].append({
                "effect": name, "gap_before": gap_now, "gap_after": gap_after,
                "where": _where(before_parts, traces, sigmas),
                "parameters": _effect_values(info, name), "stderr": _effect_values(
                    info, name, "stderr"), "delta_bic": best["delta_bic"],
                "holdout_improvement": float(np.mean(best["holdout"])),
                "signature": best.get("signature"),
                **({"pair": best["names"]} if len(best["names"]) > 1 else {})})
            report["added"].append(name)
            pool.remove(name)
        progress(f"added {' + '.join(best['names'])} "
                 f"{ {k: v['value'] for k, v in info['parameters'].items()} }: gap "
                 f"{gap_now:.4f} -> {gap_after:.4f} (joint refit)")
        gap_now = gap_after
    if info:
        report.update({"parameters": info["parameters"], "covariance": info["covariance"],
                       "correlations": info["correlations"],
                       "nuisance_warnings": info["warnings"],
                       "not_identifiable_combinations": info["not_identifiable"]})
    report["gap_final"] = gap_now
    report["unexplained"] = bool(gap_now > UNEXPLAINED * floor)
    report["effects"] = {k: dict(v) for k, v in model.effects.items()}
    report["friction_sha256"] = friction_sha256
    report["traces"] = [tr.id for tr in traces]
    report["nuisances"] = {tr.id: p[2] for tr, p in zip(traces, parts, strict=True)}
    # the band's discrepancy is estimated on one fold and scored on the other (predict
    # imports this module's Model)
    from .predict import calibrate_band

    report["band"], report["band_coverage"] = calibrate_band(
        model, traces, noise_floor(parts, traces)[1], folds, report)
    report["_model"] = model
    report["_traces"] = traces
    return report


def report_json(report: dict) -> dict:
    """The report without the in-memory model and traces (for ``--json``).

    Parameters
    ----------
    report : dict
        A report of :func:`workflows.gap.close_the_gap`.

    Returns
    -------
    dict
        The report without its keys that start with an underscore, ready for ``json.dumps``.
    """
    return {k: v for k, v in report.items() if not k.startswith("_")}


def plot_gap(report: dict, path: str | Path) -> None:
    """Save :func:`gap_figure` of ``report`` to ``path`` (PNG).

    Parameters
    ----------
    report : dict
        What :func:`close_the_gap` returned.
    path : str or Path
        The image file.
    """
    gap_figure(report).savefig(path, dpi=100)


def gap_figure(report: dict, fig: Figure | None = None) -> Figure:
    """Measured against simulated before and after each step (first three traces, a row each),
    and the gap per step against the noise floor.

    Parameters
    ----------
    report : dict
        What :func:`close_the_gap` returned (with its in-memory model and traces).
    fig : matplotlib.figure.Figure, optional
        The figure to draw on (default: a new one, outside pyplot).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    traces = report["_traces"]
    final = report["_model"]
    base = Model(final.cfg, {k: v for k, v in final.effects.items()
                             if k not in report["added"]}, final.mu, final.step,
                 final.defaults, model=final.model)
    n = min(len(traces), 3)
    fig = fig if fig is not None else Figure()
    fig.set_size_inches(11, 3 * (n + 1))
    axes = fig.subplots(n + 1, 2, squeeze=False)
    for row, tr in enumerate(traces[:n]):
        for col, (name, measured, unit) in enumerate((("torque", tr.torque, "N m"),
                                                      ("temperature", tr.temperature, "degC"))):
            ax = axes[row, col]
            ax.plot(tr.time, measured, ".", ms=2, color="k", label="measured")
            for label, model, style in (("before", base, "--"), ("after", final, "-")):
                t, M, T = model.run(tr)
                ax.plot(t, M if col == 0 else T, style, label=f"simulated, {label}")
            ax.set(xlabel="time [s]", ylabel=f"{name} [{unit}]", title=tr.id)
            ax.legend(fontsize=7)
    ax = axes[n, 0]
    gaps = [report["gap_initial"]] + [s["gap_after"] for s in report["steps"]]
    labels = ["baseline"] + [f"+ {s['effect']}" for s in report["steps"]]
    ax.plot(range(len(gaps)), gaps, "o-", label="gap")
    ax.axhline(report["noise_floor"], color="r", ls="--", label="noise floor")
    ax.set_xticks(range(len(gaps)), labels, rotation=15, fontsize=8)
    ax.set(ylabel="gap [-]", yscale="log",
           title="unexplained" if report["unexplained"] else "explained to the noise")
    ax.legend(fontsize=8)
    _plot_terms(axes[n, 1], report, final.cfg)
    fig.tight_layout()
    return fig


def _plot_terms(ax, report: dict, cfg: ClutchConfig) -> None:
    """Each discovered term against its driver(s) over the traces' range (or the pressure's
    radial shape); the panel is left empty when nothing was discovered."""
    from simulate.effects.discrepancy import DRIVERS, SPEC, coefficients, pressure_shape, term

    if not report.get("discovered"):
        ax.axis("off")
        return
    for d in report["discovered"]:
        values = d["parameters"]
        if d["channel"] == "pressure_distribution":
            r = np.linspace(cfg.r_in, cfg.r_out, 41)
            ax.plot(1e3 * r, pressure_shape(r, r / r.sum(), values.get("radius_1", 0.0),
                                            values.get("radius_2", 0.0)),
                    label="p / p_mean against radius [mm]")
            continue
        for driver in dict.fromkeys(k for p, k, _ in coefficients(d["channel"])
                                    if values.get(p)):
            xi = np.linspace(0, 1, 50)
            y = term(xi, values.get(f"{driver}_1", 0.0), values.get(f"{driver}_2", 0.0))
            ax.plot(xi, y, label=f"{d['channel']} [{SPEC[d['channel']][0]}] against "
                                 f"{DRIVERS[driver][1]} / {values[f'{driver}_scale']:.3g} "
                                 f"{DRIVERS[driver][0]}")
    ax.set(xlabel="driver over its range on the traces (or radius [mm])", ylabel="term",
           title="discovered (outside the library)")
    ax.legend(fontsize=7)


def friction_gap(datasets: list[xr.Dataset], progress=print) -> dict:
    """The same mechanism on a pooled Eq. 7.1 fit: do the residuals against sweeps at several
    pressures call for ``load_dependent_friction``? BIC on the effective sample size and a
    hold-out by pressure (fit on all but one pressure, score on it).

    The candidate is the load exponent ``n`` of ``mu ~ (p / p_ref)^-n`` (section B.3.4),
    ``p_ref`` the median of the pressures.

    Parameters
    ----------
    datasets : list of xarray.Dataset
        The pair's flooded ``pin_on_disc`` sweeps, at two or more nominal pressures.
    progress : callable, optional
        Called with the one-line result (default: ``print``).

    Returns
    -------
    dict
        A report with the keys of the gap contract (``metric``, ``gap_initial``,
        ``gap_final``, ``noise_floor``, ``added``, ``not_identifiable``, ``rejected``,
        ``steps``, ``unexplained``); the gaps are rms residuals of ``mu`` [-], and a step's
        ``parameters`` are ``n``, its standard error ``n_stderr`` and ``p_ref`` [Pa].

    Raises
    ------
    calibration.errors.CalibrationError
        The sweeps cover fewer than two pressures.
    """
    s = flooded_samples(datasets)
    levels = pressure_levels(s.sources)
    if len(levels) < 2:
        raise CalibrationError("friction gap needs sweeps at two or more pressures")
    p_ref = float(np.median(levels))
    pooled = fit_surface(s)
    r0 = pooled.residual
    rho = float(np.clip(np.corrcoef(r0[:-1], r0[1:])[0, 1], 0, 0.999))
    n_eff = r0.size * (1 - rho) / (1 + rho)
    n, n_err = fit_load_exponent(s, pooled, p_ref)

    def rms_with(a, exponent, sel):
        model = friction_surface(s.v[sel], s.T[sel], a) * (s.p[sel] / p_ref) ** -exponent
        return float(np.sqrt(np.mean((model - s.mu[sel]) ** 2)))

    everything = np.ones(s.v.size, bool)
    rms0 = rms_with(pooled.a, 0.0, everything)
    # the joint fit's surface: refit with the exponent fixed at n
    scaled = flooded_samples(datasets)
    scaled.mu = s.mu * (s.p / p_ref) ** n
    rms1 = rms_with(fit_surface(scaled).a, n, everything)
    d_bic = n_eff * np.log(rms0**2 / rms1**2) - np.log(n_eff)
    hold_base, hold_cand = [], []
    for level in levels:
        test = np.abs(s.p - level) < 0.1 * level
        sub = flooded_samples([d for d in s.sources
                               if abs(np.median(d["nominal_pressure"].values) - level)
                               > 0.1 * level])
        base = fit_surface(sub)
        n_sub, _ = fit_load_exponent(sub, base, p_ref)
        sub_scaled = flooded_samples(sub.sources)
        sub_scaled.mu = sub.mu * (sub.p / p_ref) ** n_sub
        hold_base.append(rms_with(base.a, 0.0, test))
        hold_cand.append(rms_with(fit_surface(sub_scaled).a, n_sub, test))
    hold = 1 - np.mean(hold_cand) / np.mean(hold_base)
    floor = float(np.std(np.diff(r0)) / np.sqrt(2))
    added = d_bic > BIC_MIN and hold >= HOLDOUT_MIN
    progress(f"  load_dependent_friction: n = {n:.4f} +- {n_err:.1g}, rms {rms0:.2e} -> "
             f"{rms1:.2e}, dBIC {d_bic:.0f} (rho {rho:.2f}), hold-out improvement "
             f"{100 * hold:.0f} %")
    return {"metric": "rms of mu residual (pooled Eq. 7.1 fit)", "gap_initial": rms0,
            "gap_final": rms1 if added else rms0, "noise_floor": floor,
            "added": ["load_dependent_friction"] if added else [],
            "not_identifiable": [], "rejected": [] if added else ["load_dependent_friction"],
            "steps": [{"effect": "load_dependent_friction", "gap_before": rms0,
                       "gap_after": rms1, "where": [{"pressures": levels}],
                       "parameters": {"n": n, "n_stderr": n_err, "p_ref": p_ref},
                       "delta_bic": float(d_bic), "holdout_improvement": float(hold)}]
            if added else [],
            "unexplained": bool((rms1 if added else rms0) > UNEXPLAINED * floor)}
