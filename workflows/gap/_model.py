"""The gap workflow's model of a measurement: traces, the model with its effects, the gap
metric with its nuisances and noise floor, and the fits of effects to traces (the orchestrator
is ``wetclutch.workflows.gap``; the method is in its docstring).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np
import xarray as xr

from wetclutch.calibration import CalibrationError
from wetclutch.simulate import (
    ClutchConfig,
    DutyCycle,
    from_trace,
)
from wetclutch.simulate.thermal.effects import get
from wetclutch.wcdata import valid_samples
from wetclutch.workflows.gap._fit import (
    SubspaceFit,
    correlation,
    jacobian,
    joint_covariance,
    subspace_fit,
)
from wetclutch.workflows.gap._runs import TracePool, simulate_trace

METRIC = ("g_k = sqrt(((rms dM/ptp M)^2 + (rms dT/ptp T)^2)/2); gap = sqrt(mean_k g_k^2)")
TORQUE_OFFSET = 0.02     # of the trace's torque range
TEMPERATURE_BIAS = 0.5   # K
TIME_SHIFT = 0.2         # s
AT_BOUND = 1e-6          # of a parameter's bound range: a value this close is at the bound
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
    wetclutch.wcdata.InputError
        ``name`` is not a registered effect.
    """
    return get(name).fitted_params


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
    """The rig traces as ``Trace`` objects, times from zero.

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
    cfg : wetclutch.simulate.ClutchConfig
        The clutch configuration (a preset); each trace adapts it to its duty.
    effects : dict
        The effects switched on, each with its parameters.
    mu : object
        The friction: a ``wetclutch.simulate.Friction`` of a fitted dataset, or a callable
        ``mu(v, T, p)``.
    step : float, optional
        The time step of the simulations [s].
    defaults : dict, optional
        Per-effect parameter defaults replacing the effect's own, e.g. ``p_ref`` [Pa] of
        ``load_dependent_friction``.
    cache : dict, optional
        The simulations already run, keyed by trace and effects (filled by
        :meth:`wetclutch.workflows.gap._model.Model.run`).
    model : str, optional
        The thermal model, a key of ``wetclutch.simulate.MODELS`` (``axisym`` or ``sector3d``).
    pool : wetclutch.workflows.gap._runs.TracePool, optional
        Processes that simulate several traces at once (:meth:`prefetch`); the model's copies
        share it.
    """

    cfg: ClutchConfig
    effects: dict[str, dict]
    mu: object
    step: float = 0.2
    defaults: dict = field(default_factory=dict)   # per-effect parameter defaults (p_ref)
    cache: dict = field(default_factory=dict)
    model: str = "axisym"                          # the thermal model (wetclutch.simulate.MODELS)
    pool: TracePool | None = None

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
        wetclutch.workflows.gap._close.Model
            The new model.
        """
        # a generic term goes first: its sensor term then passes through a thermocouple lag
        # like the node temperature does (the sensor hooks run in the effects' order)
        effects = ({name: params, **self.effects} if name.startswith("discrepancy_")
                   and name not in self.effects else {**self.effects, name: params})
        return replace(self, effects=effects)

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
        wetclutch.workflows.gap._close.Model
            The new model (same effects, the same simulation cache).
        """
        defaults = {**self.defaults, name: {**self.defaults.get(name, {}), **params}}
        return replace(self, effects=dict(self.effects), defaults=defaults)

    def run(self, trace: Trace) -> tuple[np.ndarray, np.ndarray]:
        """Simulated torque and thermocouple temperature for the trace's duty.

        The trace's duty and configuration are simulated (once per trace and set of effects:
        the result is cached); the times are the simulation's, from the start of the duty,
        and are interpolated onto ``trace.time`` by the callers.

        Parameters
        ----------
        trace : wetclutch.workflows.gap._close.Trace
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
        key = self._key(trace)
        if key not in self.cache:
            self.cache[key] = simulate_trace(self.cfg, trace, self.effects, self.mu, self.step,
                                             self.model)
        t, M, T = self.cache[key]
        return t, M, T

    def _key(self, trace: Trace) -> tuple[str, str]:
        return trace.id, repr(sorted((k, sorted(v.items())) for k, v in self.effects.items()))

    def prefetch(self, traces: list[Trace]) -> None:
        """Simulate the traces not yet in the cache together, in the model's ``pool`` where
        it runs (else :meth:`run` simulates each when asked).

        Parameters
        ----------
        traces : list of wetclutch.workflows.gap._close.Trace
            The traces about to be compared.
        """
        missing = [tr for tr in {tr.id: tr for tr in traces}.values()
                   if self._key(tr) not in self.cache]
        pool = self.pool
        if len(missing) < 2 or pool is None or not pool.serves(self.cfg, self.mu, self.step,
                                                                self.model):
            return
        for tr, out in zip(missing, pool.map(missing, self.effects), strict=True):
            self.cache[self._key(tr)] = out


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
    trace : wetclutch.workflows.gap._close.Trace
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
    the gap is ``sqrt(mean g_k^2)`` over the traces
    (:func:`wetclutch.workflows.gap._model.trace_gap`).

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model to simulate.
    traces : list of wetclutch.workflows.gap._close.Trace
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
    model.prefetch(traces)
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
        The per-trace ``(dM, dT, nuisances)`` of :func:`wetclutch.workflows.gap._model.gap_of`.
    traces : list of wetclutch.workflows.gap._close.Trace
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


def fixed_residual(model: Model, traces: list[Trace], parts: list) -> np.ndarray:
    """The residual vector (as :func:`gap_of`'s fits minimise it) with every trace's nuisances
    held at ``parts``' values instead of refitted.

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model to simulate.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.
    parts : list of tuple
        :func:`gap_of` parts whose nuisances are held.

    Returns
    -------
    numpy.ndarray
        The weighted residuals, torque then temperature of each trace.
    """
    k = len(traces)
    model.prefetch(traces)
    out = []
    for tr, (_, _, nuis) in zip(traces, parts, strict=True):
        t, M, T = model.run(tr)
        shifted = tr.time - nuis["time_shift"]
        dM = np.interp(shifted, t, M) - tr.torque + nuis["torque_offset"]
        dT = np.interp(shifted, t, T) - tr.temperature + nuis["temperature_bias"]
        scale = np.sqrt(2 * tr.time.size * k)
        out += [dM / tr.ptp_torque / scale, dT / tr.ptp_temperature / scale]
    return np.concatenate(out)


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
    value in the model when it is inside the bounds by more than ``AT_BOUND`` of their range,
    else the default when it is (or 10 % into the bounds)."""
    out = []
    for name in names:
        chosen = (fitted or {}).get(name) or fitted_params(name)
        for pname in chosen:
            p = get(name).param(pname)
            now = model.effects.get(name, {}).get(pname)
            # off a bound: an effect may be invisible at it (a lag shorter than the step). A
            # fit pushed against a bound ends within round-off of it (1e-10 of the range seen),
            # an interior value farther: the margin keeps round-off from choosing the start
            edge = AT_BOUND * (p.upper - p.lower)
            start = float(now) if now is not None and p.lower + edge < now < p.upper - edge \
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
                noise: float | None = None) -> tuple[Model, SubspaceFit]:
    """Fit the parameters of the effects ``names`` together on ``traces`` (nuisances fitted
    per trace at every evaluation), over the combinations the data identify
    (:func:`wetclutch.workflows.gap._fit.subspace_fit`).

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model; effects of ``names`` it lacks are added.
    names : list of str
        The effects whose parameters are fitted.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces to fit on.
    fitted : dict, optional
        Effect -> the parameters to fit, where not the effect's ``fitted_params``.
    n_eff : float, optional
        The residuals' effective sample size (default: from the model's residuals).
    noise : float, optional
        The noise floor (default: :func:`noise_floor` of the model's residuals), against
        which identifiability is judged.

    Returns
    -------
    model : wetclutch.workflows.gap._close.Model
        The model with the fitted values.
    fit : wetclutch.workflows.gap._fit.SubspaceFit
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
                       n_eff=n_eff, noise=noise)
    return _with_values(model, specs, fit.values), fit


def holdout(trial: Model, names: list[str], folds: list, base: Model, *,
            fitted: dict | None, noise: float) -> dict:
    """Two-fold hold-out over whole traces: the parameters of ``names`` refitted on each fold
    from the full fit's values (``trial``) until converged, the other effects kept, and scored
    on the other fold against ``base``.

    Parameters
    ----------
    trial : wetclutch.workflows.gap._close.Model
        The model with the candidate fitted on every trace.
    names : list of str
        The candidate's effects (their parameters are refitted per fold).
    folds : list
        The two folds of traces.
    base : wetclutch.workflows.gap._close.Model
        The model without the candidate.
    fitted : dict or None
        Effect -> the parameters fitted, where not the effect's ``fitted_params``.
    noise : float
        The noise floor (identifiability of the fold's fit).

    Returns
    -------
    dict
        Per fold held out, in order: ``improvement`` (1 - held-out gap / the base's),
        ``gap`` (the held-out gap), ``noise`` (its standard error, ``gap / sqrt(2 n_eff)``:
        an rms over n_eff independent samples); and ``converged`` (both fits did).
    """
    out: dict = {"improvement": [], "gap": [], "noise": [], "converged": True}
    for train, test in (folds, folds[::-1]):
        held, fit = fit_effects(trial, names, train, fitted=fitted, noise=noise)
        gap, parts = gap_of(held, test)
        out["improvement"].append(float(1 - gap / gap_of(base, test)[0]))
        out["gap"].append(float(gap))
        out["noise"].append(float(gap / np.sqrt(2 * max(_effective_n(parts)[0], 1.0))))
        out["converged"] = out["converged"] and fit.converged
    return out


def fit_candidate(model: Model, name: str, traces: list[Trace]) -> tuple[dict, float]:
    """Fit the candidate's parameters on ``traces``; returns them and the gap reached.

    A bounded least-squares fit (lmfit) of the parameter combinations of the effect's fitted
    parameters that the traces identify (:func:`fit_effects`), from their defaults (or 10 %
    into their bounds); an effect with none is just added.

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model without the candidate.
    name : str
        The candidate effect.
    traces : list of wetclutch.workflows.gap._close.Trace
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
    model : wetclutch.workflows.gap._close.Model
        The model at the fitted values.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.
    parts : list of tuple
        The model's :func:`gap_of` parts (their nuisances).

    Returns
    -------
    names : list of str
        ``nuisance.<trace>.time_shift``, ``.torque_offset`` and ``.temperature_bias``.
    jacobian : numpy.ndarray
        One column per name, rows as :func:`wetclutch.workflows.gap._model.gap_of`'s residual
        vector.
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


NUISANCE_BOUNDS = {"time_shift": TIME_SHIFT, "temperature_bias": TEMPERATURE_BIAS}   # absolute
ABSORBS = 0.9   # |correlation| of a nuisance with a physical parameter that is reported


def joint_refit(model: Model, names: list[str], traces: list[Trace], *,
                fitted: dict | None = None, n_eff: float, noise: float) -> tuple[Model, dict]:
    """Refit every accepted effect's parameters together, and report their standard errors and
    correlations, the nuisances' included.

    The covariance is that of the physical parameters and every trace's nuisances fitted
    together (:func:`wetclutch.workflows.gap._fit.joint_covariance`); a nuisance at its bound, or
    correlated beyond ``ABSORBS`` with a physical parameter, is reported in ``warnings`` (it
    may be standing in for physics).

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model with the accepted effects.
    names : list of str
        The accepted effects (in the order accepted).
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.
    fitted : dict, optional
        Effect -> the parameters to fit, where not the effect's ``fitted_params``.
    n_eff : float
        The residuals' effective sample size.
    noise : float
        The noise floor (identifiability is judged against it).

    Returns
    -------
    model : wetclutch.workflows.gap._close.Model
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
    specs = _specs(model, fitted_names, fitted)
    lower = np.array([sp[2] for sp in specs])
    upper = np.array([sp[3] for sp in specs])
    # the physical columns with the nuisances held: together with the nuisance columns they
    # give the joint covariance (the fit's own Jacobian has the nuisances refitted, profiled)
    J_held = jacobian(lambda theta: fixed_residual(_with_values(model, specs, theta), traces,
                                                   parts), fit.values, lower, upper)
    cov = joint_covariance(J_held, fit.directions, J_nuis, fit.sigma2)
    p = len(fit.names)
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
        bounds = {**NUISANCE_BOUNDS, "torque_offset": TORQUE_OFFSET * tr.ptp_torque}
        for what, bound in bounds.items():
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
    model : wetclutch.workflows.gap._close.Model
        The model without the candidate.
    name : str
        The candidate effect.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces to simulate (their measured ranges scale the differences).

    Returns
    -------
    float
        The candidate's signature [-], compared with the noise floor (step 4 above).
    """
    effect = get(name)
    corners = [dict(zip(effect.fitted_params, c, strict=True)) for c in product(
        *[(effect.param(p).lower, effect.param(p).upper) for p in effect.fitted_params])]
    model.prefetch(traces)
    base = [model.run(tr) for tr in traces]
    best = 0.0
    for values in corners or [{}]:
        trial = model.with_effect(name, _params_for(model, name, values))
        trial.prefetch(traces)
        g = []
        for tr, (t, M, T) in zip(traces, base, strict=True):
            _, M2, T2 = trial.run(tr)
            g.append(trace_gap(np.interp(tr.time, t, M2 - M), np.interp(tr.time, t, T2 - T), tr))
        best = max(best, float(np.sqrt(np.mean(np.square(g)))))
    return best


