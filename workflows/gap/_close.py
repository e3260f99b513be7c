"""Closing the gap: where simulation and measurement disagree, and what is missing.

Method (each step documented on the documentation's "Closing the gap" page):

1. **Gap and noise floor** (``wetclutch.workflows.gap``). Per trace,
   ``g_k = sqrt(((rms dM / ptp M)^2 + (rms dT / ptp T)^2) / 2)`` with ``dM``, ``dT`` simulated
   minus measured torque and thermocouple temperature; the gap is ``sqrt(mean g_k^2)``. The
   noise floor is the same formula with the measurement noise estimated from second
   differences of the residual, ``sigma^2 = mean((diff2 r)^2) / 6``.
2. **Nuisances.** Each trace gets a torque zero offset (``|.| <= 2 %`` of its range), a
   thermocouple bias (``|.| <= 0.5 K``) and a time shift (``|.| <= 0.2 s``), fitted for every
   simulation, so physics is not blamed for them; they are in the joint covariance, and one
   at its bound or correlated beyond 0.9 with a physical parameter is reported.
3. **Detectability.** A candidate's largest signature within its parameter bounds against the
   noise floor; below 3x the floor it is ``not_identifiable`` and not tried.
4. **Which effect.** Each detectable candidate is fitted together with the effects already
   accepted, over the parameter combinations the traces identify (``wetclutch.workflows.gap``),
   and scored by a BIC on an effective sample size (``n_eff = n (1 - rho) / (1 + rho)``,
   ``rho`` the residuals' lag-1 autocorrelation) and a two-fold hold-out over whole traces:
   it passes when its BIC gain exceeds 10 and its held-out gap falls on both folds (each
   fold's fit runs from the full fit's values to the solver's tolerances). When none passes
   and the gap is above twice the floor, pairs are tried (``PAIR_BUDGET``).
5. **What the library does not have.** While the gap is above twice the floor, a generic
   discrepancy term competes with the best candidate (``wetclutch.workflows.gap``).
   Among the accounts that pass, one beats another by a BIC gain larger by 10 with no fold
   where its held-out gap is higher beyond the two gaps' standard errors, or by lower
   held-out gaps beyond those errors on both folds with BIC gains within 10 (a generic term
   beats a library effect only with both). The accounts no other beats are the answer; more
   than one make the round ``ambiguous`` and the simplest is taken (fewer parameters; a
   library effect before a generic term): ``_choose``.
6. **Joint refit.** Every acceptance is followed by a refit of all accepted parameters; the
   report carries their values, standard errors, covariance and correlations.
7. **Verdict and band.** ``unexplained`` is true when the final gap is more than twice the
   noise floor; the predictive band's discrepancy and its coverage across folds come from
   ``wetclutch.workflows.gap``.
"""
from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from wetclutch.calibration import (
    CalibrationError,
    fit_load_exponent,
    fit_surface,
    flooded_samples,
    pressure_levels,
)
from wetclutch.simulate import ClutchConfig, Friction, as_friction, friction_surface, load_clutch
from wetclutch.simulate.thermal.effects import (
    DRIVERS,
    EFFECTS,
    SOURCES,
    SPEC,
    coefficients,
    get,
    parse_effects,
    pressure_shape,
    term,
)
from wetclutch.wcdata import InputError
from wetclutch.workflows.gap._discover import (
    TERMS,
    propose,
    scales,
    separating_duty_of_accounts,
)
from wetclutch.workflows.gap._fit import IDENTIFIED
from wetclutch.workflows.gap._model import (
    BIC_MIN,
    DETECTABLE,
    HOLDOUT_MIN,
    METRIC,
    UNEXPLAINED,
    Model,
    Trace,
    _effective_n,
    _specs,
    _where,
    fit_effects,
    gap_of,
    holdout,
    joint_refit,
    noise_floor,
    prepare,
    signature,
)
from wetclutch.workflows.gap._predict import calibrate_band
from wetclutch.workflows.gap._runs import TracePool

PAIR_BUDGET = 6   # candidate pairs tried when no single candidate is accepted


def _effect_values(info: dict, name: str, what: str = "value") -> dict:
    prefix = f"{name}."
    return {k[len(prefix):]: v[what] for k, v in info.get("parameters", {}).items()
            if k.startswith(prefix)}


def _score(model: Model, names: list[str], traces: list[Trace], folds: list, n_eff: float,
           gap_now: float, noise: float, fitted: dict | None = None,
           refit: tuple[str, ...] = ()) -> dict | None:
    """Fit ``names`` together with the accepted effects ``refit`` and score them: BIC gain on
    n_eff for the new parameters, and the hold-out of each fold (None when none of the new
    parameter combinations is identified)."""
    every = [*refit, *names]
    old = len(_specs(model, list(refit), fitted))
    trial, fit = fit_effects(model, every, traces, fitted=fitted, n_eff=n_eff, noise=noise)
    k = fit.identified - old
    if len(fit.names) > old and k <= 0:
        return None
    gap_c = fit.gap if fit.names else gap_of(trial, traces)[0]
    d_bic = n_eff * np.log(gap_now**2 / max(gap_c**2, 1e-300)) - max(k, 1) * np.log(n_eff)
    # the held-out fits refit the new parameters only (from the full fit's values), the
    # accepted ones kept: the fold scores the candidate, not a refit of the others on fewer
    # traces
    held = holdout(trial, names, folds, model, fitted=fitted, noise=noise)
    return {"names": list(names), "model": trial, "fit": fit, "gap": gap_c,
            "delta_bic": float(d_bic), "holdout": held["improvement"], "held_out": held,
            "k": max(k, 1),
            "values": {n: round(float(v), 6) for n, v in zip(fit.names, fit.values,
                                                             strict=True)}}


def _passes(trial: dict) -> bool:
    return trial["delta_bic"] > BIC_MIN and min(trial["holdout"]) > HOLDOUT_MIN


def _account(trial: dict) -> dict:
    """An account of an ambiguous round: its own parameters (not those of the effects refitted
    with it) with their standard errors, its identified parameters, BIC gain and held-out
    gaps with their errors."""
    entry, fit = trial.get("entry"), trial["fit"]
    own = {n: (float(v), float(e)) for n, v, e in zip(fit.names, fit.values, fit.stderr,
                                                      strict=True)
           if n.split(".", 1)[0] in trial["names"]}
    return {"kind": "term" if entry else "effect", "label": _label(trial),
            "effects": list(trial["names"]),
            **({"channel": entry["channel"], "driver": entry["driver"]} if entry else {}),
            "parameters": entry["parameters"] if entry else {n: v for n, (v, _) in own.items()},
            "stderr": {n: e for n, (_, e) in own.items()},
            "n_parameters": trial["k"], "delta_bic": trial["delta_bic"],
            "holdout_gap": trial["held_out"]["gap"],
            "holdout_noise": trial["held_out"]["noise"]}


def _label(trial: dict) -> str:
    """An account as the report and the CLI name it: its effects, or a term's channel and
    driver(s)."""
    entry = trial.get("entry")
    return (f"{entry['channel']} term ~ {entry['driver']}" if entry
            else " + ".join(trial["names"]))


def _beats(x: dict, y: dict) -> bool:
    """Whether the traces prefer account ``x`` to ``y``, every comparison with a margin: a
    BIC gain larger by ``BIC_MIN`` with no fold where ``x``'s held-out gap is higher beyond
    the larger of the two gaps' standard errors, or BIC gains within ``BIC_MIN`` and ``x``'s
    held-out gap lower beyond that error on both folds. A generic term beats a library
    effect only with both: the larger gain and the lower held-out gaps."""
    errors = [max(ex, ey) for ex, ey in zip(x["held_out"]["noise"], y["held_out"]["noise"],
                                            strict=True)]
    lower = [gy - gx for gx, gy in zip(x["held_out"]["gap"], y["held_out"]["gap"],
                                       strict=True)]
    better = all(d > e for d, e in zip(lower, errors, strict=True))
    worse = any(-d > e for d, e in zip(lower, errors, strict=True))
    gain = x["delta_bic"] - y["delta_bic"]
    if "entry" in x and "entry" not in y:
        return gain >= BIC_MIN and better
    return (gain >= BIC_MIN and not worse) or (abs(gain) < BIC_MIN and better)


def _simpler(trial: dict, order: list[str]) -> tuple:
    """The fixed rule's key: fewer parameters, a library effect before a generic term, then
    the candidates' order."""
    first = trial["names"][0]
    return (trial["k"], "entry" in trial, order.index(first) if first in order else len(order),
            trial["names"])


def _choose(passing: list[dict], terms: list[dict], order: list[str], traces: list[Trace],
            report: dict, progress) -> dict | None:
    """The account this round takes among the library candidates ``passing`` and the generic
    ``terms`` (each passed its own tests); ``order`` is the candidates' order.

    The accounts no other beats (``_beats``) are the round's answer: one is taken; several
    (the traces do not tell them apart, or their BIC gains and held-out gaps disagree) make
    the round ``ambiguous``: all are reported, with the duty that would separate the first
    two, and the simplest is taken by a fixed rule (``_simpler``: fewer parameters, a library
    effect before a generic term). Each comparison between two accounts has its margins, so
    that round-off can decide the round only where a difference sits on a margin's edge.
    """
    accounts = passing + terms
    if not accounts:
        return None
    unbeaten = [t for t in accounts if not any(_beats(o, t) for o in accounts if o is not t)]
    # a cycle of preferences leaves none unbeaten: then none is told apart from the others
    tied = sorted(unbeaten or accounts, key=lambda t: _simpler(t, order))
    chosen = tied[0]
    if len(tied) > 1:
        report["ambiguous"].append({
            "accounts": [_account(t) for t in tied],
            "chosen": chosen["names"], "chosen_label": _label(chosen),
            "rule": "fewer parameters; a library effect before a generic term",
            "separating_duty": separating_duty_of_accounts(tied[0]["model"], tied[1]["model"],
                                                           traces)})
        gains = " / ".join(f"{t['delta_bic']:.1f}" for t in tied)
        progress(f"ambiguous: {'; '.join(_label(t) for t in tied)} not told apart (dBIC "
                 f"{gains}); took {_label(chosen)}")
    return chosen


def _pairs(model: Model, scored: list[dict], traces: list[Trace], folds: list, n_eff: float,
           gap_now: float, noise: float, report: dict, progress, fitted: dict,
           refit: tuple[str, ...]) -> list[dict]:
    """Pairs of the scored candidates, the largest single gains first, within
    ``PAIR_BUDGET``; those that pass."""
    gain = {t["names"][0]: gap_now - t["gap"] for t in scored}
    pairs = sorted(combinations(gain, 2), key=lambda ab: -(gain[ab[0]] + gain[ab[1]]))
    passing = []
    for a, b in pairs[:PAIR_BUDGET]:
        trial = _score(model, [a, b], traces, folds, n_eff, gap_now, noise, fitted, refit)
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


def _defaults(cfg: ClutchConfig, mu, traces: list[Trace]) -> dict:
    """The effects' parameters the model takes where the effects leave them out."""
    # a fitted friction dataset fixes load_dependent_friction's p_ref (the effect resolves it);
    # for a bare mu(v, T, p) one p_ref serves every trace: the middle of their pressures
    return {} if hasattr(mu, "reference_pressure") else {"load_dependent_friction": {
        "p_ref": float(np.median([np.median(tr.dataset["axial_force"].values) / cfg.net_area
                                  for tr in traces]))}}


def _pool(candidates: list[str] | None, effects: dict) -> list[str]:
    """The candidates the workflow may add: those given or the default, less the baseline's
    ``effects``; an unknown one is refused."""
    # the default: the built-in and installed effects (not those registered in this process
    # only: the generic terms, which discovery fits, or a script's own)
    pool = [c for c in (candidates or [e for e in EFFECTS if e not in effects
                                       and SOURCES[e] != "in-process"])
            if c not in effects]
    for c in pool:
        if c not in EFFECTS:
            try:
                get(c)
            except InputError as err:
                raise CalibrationError(f"candidate: {err}") from None
    return pool


def _baseline_report(cfg: ClutchConfig, model: Model, effects: dict, traces: list[Trace]
                     ) -> tuple[dict, list, float, list]:
    """The report on the baseline ``model``, before any effect is added, with the residual
    parts of its gap, the noise floor and each trace's noise."""
    gap0, parts = gap_of(model, traces)
    floor, sigmas = noise_floor(parts, traces)
    report = {"metric": METRIC, "gap_initial": gap0, "gap_final": gap0, "noise_floor": floor,
              "added": [], "not_identifiable": [], "rejected": [], "steps": [],
              "discovered": [], "ambiguous": [], "parameters": {},
              "covariance": {"names": [], "matrix": []},
              "correlations": [], "nuisance_warnings": [], "not_identifiable_combinations": [],
              "pairs_tried": [],
              "preset": cfg.name, "model": model.model, "baseline_effects": sorted(effects),
              "where": _where(parts, traces, sigmas),
              "nuisances": {tr.id: p[2] for tr, p in zip(traces, parts, strict=True)},
              "noise_sigma": {tr.id: s for tr, s in zip(traces, sigmas, strict=True)},
              "thresholds": {"detectable": DETECTABLE, "bic": BIC_MIN,
                             "holdout": HOLDOUT_MIN, "unexplained": UNEXPLAINED,
                             "pair_budget": PAIR_BUDGET, "identified": IDENTIFIED}}
    return report, parts, floor, sigmas


def _score_pool(model: Model, pool: list[str], traces: list[Trace], folds: list,
                n_eff: float, rho: float, gap_now: float, noise: float, fitted: dict,
                refit: tuple[str, ...], report: dict, progress) -> list[dict]:
    """Each candidate of ``pool`` fitted and scored on its own (with the accepted effects
    ``refit``); one too small to detect or with no identified parameter combination leaves
    the pool as not identifiable."""
    scored = []
    for name in list(pool):
        sig = signature(model, name, traces)
        if sig < DETECTABLE * noise:
            progress(f"  {name}: largest signature {sig:.4f} < {DETECTABLE:g} x noise "
                     f"floor {noise:.4f}: not identifiable")
            report["not_identifiable"].append(name)
            pool.remove(name)
            continue
        trial = _score(model, [name], traces, folds, n_eff, gap_now, noise, fitted, refit)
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
    return scored


def _add_effects(model: Model, pool: list[str], traces: list[Trace], folds: list, parts: list,
                 floor: float, sigmas: list, report: dict, progress
                 ) -> tuple[Model, list, dict, float]:
    """Add effects to ``model`` while one passes (module docstring, steps 3 to 6), recording
    each in ``report``; returns the final model, the residual parts of its gap, the last joint
    refit's results (empty when nothing was added) and the final gap."""
    gap_now = report["gap_initial"]
    accepted: list[str] = []
    fitted: dict[str, tuple] = {}
    info: dict = {}
    scale = None
    order = list(pool)
    while True:
        n_eff, rho = _effective_n(parts)
        scored = _score_pool(model, pool, traces, folds, n_eff, rho, gap_now, floor, fitted,
                             tuple(accepted), report, progress)
        passing = [t for t in scored if _passes(t)]
        if not passing and gap_now > UNEXPLAINED * floor and len(scored) >= 2:
            passing = _pairs(model, scored, traces, folds, n_eff, gap_now, floor, report,
                             progress, fitted, tuple(accepted))
        best = max(passing, key=lambda t: t["delta_bic"]) if passing else None
        terms = []
        if gap_now > UNEXPLAINED * floor and len(report["discovered"]) < TERMS:
            if scale is None:
                scale = scales(model, traces)
            terms = propose(model, traces, floor, scale, progress=progress,
                            refit=tuple(accepted), fitted=fitted,
                            beat=best["delta_bic"] if best else -np.inf)
        best = _choose(passing, terms, order, traces, report, progress)
        term = best if best is not None and "entry" in best else None
        for t in scored:
            if t is not best and t["names"][0] not in report["rejected"]:
                report["rejected"].append(t["names"][0])
        if term is not None:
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
                "holdout_converged": best["held_out"]["converged"],
                "signature": best.get("signature"),
                **({"pair": best["names"]} if len(best["names"]) > 1 else {})})
            report["added"].append(name)
            pool.remove(name)
        progress(f"added {' + '.join(best['names'])} "
                 f"{ {k: v['value'] for k, v in info['parameters'].items()} }: gap "
                 f"{gap_now:.4f} -> {gap_after:.4f} (joint refit)")
        gap_now = gap_after
    return model, parts, info, gap_now


def _finish(report: dict, model: Model, traces: list[Trace], folds: list, parts: list,
            info: dict, gap_now: float, floor: float, friction_sha256: str | None) -> dict:
    """The report completed with the final model: the last joint refit, the verdict, the
    predictive band, and the model and traces for the plot."""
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
    report["band"], report["band_coverage"] = calibrate_band(
        model, traces, noise_floor(parts, traces)[1], folds, report)
    report["_model"] = model
    report["_traces"] = traces
    return report


def close(cfg: ClutchConfig | str | Path, traces_ds: list[xr.Dataset], mu, *,
          baseline: dict[str, dict] | str | None = None,
          candidates: list[str] | None = None, step: float = 0.2,
          progress=print, model: str = "axisym",
          friction_sha256: str | None = None, workers: int | None = None) -> dict:
    """Run the workflow with the thermal ``model`` (``axisym`` or ``sector3d``); returns the
    JSON-ready report (the gap contract, plus details).

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig, str or pathlib.Path
        The clutch of the baseline model: a preset name, a clutch TOML or a configuration
        (:func:`wetclutch.simulate.load_clutch`).
    traces_ds : list of xarray.Dataset
        At least two ``rig_trace`` datasets (the hold-out needs two folds of whole traces).
    mu : wetclutch.simulate.Friction, xarray.Dataset, str or callable
        The friction (:func:`wetclutch.simulate.as_friction`): a fitted dataset, its file or
        its ``Friction`` (whose reference pressure is ``p_ref`` of
        ``load_dependent_friction``), or a callable ``mu(v, T, p)`` (``p_ref`` is then the
        median nominal pressure of the traces [Pa]).
    baseline : dict or str, optional
        The baseline's effects with their parameters, as a dict or in the ``--effects``
        syntax (``"axial_heat_loss:alpha_z=1800,thermocouple_lag"``); default: those of
        ``cfg``.
    candidates : list of str, optional
        The effects the workflow may add (default: every built-in or installed effect not in
        the baseline; effects registered in this process only join when named here).
    step : float, optional
        The time step of the simulations [s].
    progress : callable, optional
        Called with a line of text per candidate scored and per effect added (default:
        ``print``).
    model : str, optional
        The thermal model: ``axisym`` (paper A) or ``sector3d`` (paper E).
    friction_sha256 : str, optional
        The sha256 of the friction dataset's file, recorded so that a later step (``simulate
        --band N --gap GAP.json``) can check it uses the same friction (default: that of the
        fitted dataset, where it was read from a file).
    workers : int, optional
        Processes that simulate the traces of each evaluation at once (default: the cores
        available; 1: all in this process). The numbers do not depend on it.

    Returns
    -------
    dict
        ``metric``, ``gap_initial``, ``gap_final``, ``noise_floor``, ``added``,
        ``not_identifiable``, ``rejected``, ``steps`` (per effect added: the gaps before and
        after, the jointly refitted parameters and their standard errors, BIC gain, hold-out
        improvement, whether both hold-out fits converged and signature), ``discovered`` (the
        discrepancy terms, ``propose``), ``ambiguous`` (per round where accounts fit alike:
        the ``accounts`` with their parameters, identified parameters, BIC gains and held-out
        gaps with their errors, the effects ``chosen`` by the fixed ``rule`` and the
        ``separating_duty`` of the first two) and ``unexplained``;
        the joint refit's
        ``parameters`` (``effect.parameter`` -> ``{"value", "stderr"}``), ``covariance``
        (``names``, ``matrix``, nuisances included), ``correlations``,
        ``nuisance_warnings`` and ``not_identifiable_combinations``; ``band`` and
        ``band_coverage`` (``calibrate_band``); ``effects``
        (the final model's), ``friction_sha256`` and ``traces``; the details ``preset``,
        ``model``, ``baseline_effects``, ``where``, ``nuisances``, ``noise_sigma``,
        ``pairs_tried`` and ``thresholds``; and, for :func:`wetclutch.workflows.gap.plot_gap`, the
        final model and the traces in ``_model`` and ``_traces``
        (:func:`wetclutch.workflows.gap.report_json` drops them).

    Raises
    ------
    wetclutch.calibration.CalibrationError
        Fewer than two traces, a trace that cannot be compared
        (:func:`wetclutch.workflows.gap.prepare`), or an unknown candidate.
    """
    cfg, mu = load_clutch(cfg), as_friction(mu)
    if isinstance(baseline, str):
        baseline = parse_effects(baseline)
    if friction_sha256 is None and isinstance(mu, Friction):
        friction_sha256 = mu.ds.attrs.get("sha256")
    traces = prepare(traces_ds)
    if len(traces) < 2:
        raise CalibrationError("the gap workflow needs at least two traces (for the hold-out)")
    effects = dict(cfg.effects if baseline is None else baseline)
    defaults = _defaults(cfg, mu, traces)
    pool = _pool(candidates, effects)
    with TracePool(cfg, mu, step, model, traces, workers) as runs:
        model = Model(cfg, effects, mu, step, defaults=defaults, model=model, pool=runs)
        report, parts, floor, sigmas = _baseline_report(cfg, model, effects, traces)
        folds = [traces[0::2], traces[1::2]]
        model, parts, info, gap_now = _add_effects(model, pool, traces, folds, parts, floor,
                                                   sigmas, report, progress)
        return _finish(report, model, traces, folds, parts, info, gap_now, floor,
                       friction_sha256)


def report_json(report: dict) -> dict:
    """The report without the in-memory model and traces (for ``--json``).

    Parameters
    ----------
    report : dict
        A report of :func:`wetclutch.workflows.gap.close`.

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
        What :func:`close` returned.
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
        What :func:`close` returned (with its in-memory model and traces).
    fig : matplotlib.figure.Figure, optional
        The figure to draw on (default: a new one, outside pyplot).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    traces = report["_traces"]
    final = report["_model"]
    new = set(report["added"]) | {d["effect"] for d in report.get("discovered", [])}
    base = Model(final.cfg, {k: v for k, v in final.effects.items() if k not in new},
                 final.mu, final.step, final.defaults, model=final.model)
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
    steps = sorted([(s["gap_before"], s["gap_after"], f"+ {s['effect']}")
                    for s in report["steps"]]
                   + [(d["gap_before"], d.get("gap_after_refit", d["gap_after"]),
                       f"+ {d['channel']} term") for d in report.get("discovered", [])],
                   key=lambda x: -x[0])
    gaps = [report["gap_initial"]] + [after for _, after, _ in steps]
    labels = ["baseline"] + [label for _, _, label in steps]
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
    wetclutch.calibration.CalibrationError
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
