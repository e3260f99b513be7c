"""Effects the library does not have: generic discrepancy terms, found by sparse selection.

When the gap is above twice the noise floor, :func:`propose` fits the
generic terms of ``wetclutch.simulate.thermal.effects`` (a friction multiplier, an interface heat
loss, a face heat loss, a share of the interface heat moved between the two sides of the contact,
a radial redistribution of the contact pressure, a sensor term), each
a sum of ``xi_d`` and ``xi_d^2`` over normalised drivers ``d``:

1. **Dictionary.** For every channel, the residual's sensitivity to each coefficient (one
   simulation per coefficient and trace, at a small probe value), with every trace's nuisances
   (torque offset, thermocouple bias, time shift) projected out, so that a nuisance cannot
   stand in for a term nor a term for a nuisance.
2. **Sparse selection.** Per channel, the subset of at most ``SPARSITY`` coefficients with the
   highest BIC gain on the effective sample size (linearised, exhaustive); the channels ranked
   by it.
3. **Ambiguity.** The best subset of the same channel on other drivers within ``BIC_MIN`` of
   the best is not told apart by these traces: the driver is reported as ``"A|B"``, with the
   duty (of a small menu) that decorrelates the two drivers most. Another channel within
   ``BIC_MIN`` is reported as ``ambiguous_channel``.
4. **Refit and test.** The terms are fitted (lmfit, bounded,
   :func:`wetclutch.workflows.gap._model.fit_effects`) in the order of their linearised BIC
   gain, up to ``TRIES``, and tested as the library's effects are: BIC gain above ``BIC_MIN``
   and a lower held-out gap on both folds of whole traces. The search ends at a term that
   outgains the best library candidate by ``BIC_MIN``; the passing terms then compete with
   the library candidates in the workflow's choice (``wetclutch.workflows.gap.close``), while
   the gap is above twice the floor and for at most ``TERMS`` terms.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import combinations

import numpy as np

from wetclutch.simulate import MODELS, ClutchConfig, DutyCycle, for_trace
from wetclutch.simulate.thermal.effects import (
    CHANNELS,
    DRIVERS,
    coefficients,
    discrepancy_effect,
    name_of,
    pressure_shape,
    term,
)
from wetclutch.workflows.gap import _model as g

PROBE = {"friction": 0.01, "interface_heat": 100.0, "boundary_heat": 100.0, "heat_split": 0.01,
         "pressure_distribution": 0.05, "sensor": 0.1}
TERMS = 2
TRIES = 3
SPARSITY = 2
# how a driver is quoted: (unit, per how many of the driver's units)
QUOTE = {"slip_speed": ("rad/s", 1.0), "interface_temperature": ("K", 1.0),
         "temperature_rate": ("K/s", 1.0), "pressure": ("MPa", 1e6),
         "sliding_distance": ("m", 1.0), "dissipated_energy": ("kJ", 1e3),
         "time": ("s", 1.0), "constant": ("", 1.0)}


def mean_radius(cfg: ClutchConfig) -> float:
    """The area-weighted mean radius of the annulus [m]: ``2/3 (ro^3 - ri^3) / (ro^2 - ri^2)``.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The clutch.

    Returns
    -------
    float
    """
    return 2 / 3 * (cfg.r_out**3 - cfg.r_in**3) / (cfg.r_out**2 - cfg.r_in**2)


def driver_series(result, cfg: ClutchConfig) -> dict[str, np.ndarray]:
    """Every driver of the discrepancy terms over a simulation's times (as the steps see them).

    Parameters
    ----------
    result : wetclutch.simulate.thermal.Result
        A simulation.
    cfg : wetclutch.simulate.ClutchConfig
        Its clutch (for the mean radius and the net area).

    Returns
    -------
    dict of str to numpy.ndarray
        Driver -> values on ``result.time``, in the driver's units.
    """
    s, t = result.series, result.time
    slip = s["slip_speed"]
    T = s["interface_temperature_mean"]
    return {"slip_speed": slip, "interface_temperature": T - T[0],
            "temperature_rate": np.gradient(T, t),
            "pressure": s["axial_force"] / cfg.net_area,
            "sliding_distance": mean_radius(cfg) * np.concatenate(
                ([0.0], np.cumsum(0.5 * (slip[1:] + slip[:-1]) * np.diff(t)))),
            "dissipated_energy": s["energy_generated"] / cfg.interfaces,
            "time": t - t[0], "constant": np.ones(t.size)}


def _simulate(model: g.Model, cfg: ClutchConfig, duty: DutyCycle):
    return MODELS[model.model](cfg.with_effects(model.effects), duty, model.mu, dt=model.step)


def scales(model: g.Model, traces: list) -> dict[str, float]:
    """Each driver's largest magnitude on the traces' baseline simulations (its ``scale``).

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The baseline model.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.

    Returns
    -------
    dict of str to float
        Driver -> scale, in its units (the radius: 1).
    """
    peak: dict[str, float] = {}
    for tr in traces:
        cfg = for_trace(model.cfg, tr.dataset)
        for k, x in driver_series(_simulate(model, cfg, tr.duty), cfg).items():
            peak[k] = max(peak.get(k, 0.0), float(np.max(np.abs(x))))
    return {k: v if v > 0 else 1.0 for k, v in peak.items()} | {"radius": 1.0}


def rank_terms(model: g.Model, traces: list, parts: list, n_eff: float,
               scale: dict[str, float]) -> list[dict]:
    """Every channel's sparse term, ranked by its linearised BIC gain (module docstring,
    steps 1-2), and the other subsets each was chosen over.

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model the terms would join.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.
    parts : list of tuple
        The model's :func:`wetclutch.workflows.gap._model.gap_of` parts (their nuisances).
    n_eff : float
        The residuals' effective sample size.
    scale : dict of str to float
        The drivers' scales (:func:`scales`).

    Returns
    -------
    list of dict
        Per channel, best first: ``channel``, ``fitted`` (the coefficients chosen),
        ``drivers`` (theirs, in order), ``start`` (their linearised values), ``delta_bic``
        (positive: better than without) and ``subsets`` (every subset tried, best first:
        ``fitted``, ``drivers``, ``delta_bic``).
    """
    r0 = g.fixed_residual(model, traces, parts)
    _, N = g.nuisance_jacobian(model, traces, parts)
    Q, _ = np.linalg.qr(N)

    def project(x):
        return x - Q @ (Q.T @ x)

    b = project(r0)
    rss0 = float(b @ b)
    ranked = []
    for channel in CHANNELS:
        name = name_of(channel)
        effect = discrepancy_effect(channel)
        base = model.with_defaults(name, {p.name: scale[p.name[:-len("_scale")]]
                                          for p in effect.params if p.name.endswith("_scale")})
        coefs = coefficients(channel)
        cols = []
        for pname, _, _ in coefs:
            probe = base.with_effect(name, g._params_for(base, name, {pname: PROBE[channel]}))
            cols.append(project(g.fixed_residual(probe, traces, parts) - r0) / PROBE[channel])
        J = np.column_stack(cols)
        subsets = []
        for size in range(1, SPARSITY + 1):
            for subset in combinations(range(len(coefs)), size):
                A = J[:, subset]
                x, *_ = np.linalg.lstsq(A, -b, rcond=None)
                rss = float(np.sum((b + A @ x) ** 2))
                subsets.append({
                    "fitted": tuple(coefs[i][0] for i in subset),
                    "drivers": tuple(dict.fromkeys(coefs[i][1] for i in subset)),
                    "start": {coefs[i][0]: float(v) for i, v in zip(subset, x, strict=True)},
                    "delta_bic": float(n_eff * np.log(rss0 / max(rss, 1e-300))
                                       - size * np.log(n_eff))})
        subsets.sort(key=lambda t: -t["delta_bic"])
        ranked.append({"channel": channel, **subsets[0], "subsets": subsets})
    return sorted(ranked, key=lambda r: -r["delta_bic"])


def _menu(duty: DutyCycle) -> dict[str, DutyCycle]:
    """Variations of ``duty`` that pull drivers apart: a cool-down dwell after it (no slip, a
    holding load of 2 % of the force: time runs on, sliding distance and energy stand
    still), twice the slip at half the force (the same power over twice the distance), and
    twice the force (twice the energy over the same distance)."""
    t, slip, force = duty.time, duty.slip_speed, duty.axial_force
    dwell_t = np.concatenate([t, t[-1] + 1e-3 + np.linspace(0, 2 * t[-1], 20)])
    return {
        f"{duty.name} followed by a {2 * t[-1]:.0f} s cool-down dwell (no slip, 2 % force)":
            DutyCycle(dwell_t, np.concatenate([slip, np.zeros(20)]),
                      np.concatenate([force, np.full(20, 0.02 * force[-1])]),
                      duty.start_temperature, "dwell"),
        f"{duty.name} at twice the slip and half the force":
            DutyCycle(t, 2 * slip, 0.5 * force, duty.start_temperature, "slip x2"),
        f"{duty.name} at twice the force":
            DutyCycle(t, slip, 2 * force, duty.start_temperature, "force x2"),
    }


def separating_duty(model: g.Model, traces: list, a: str, b: str) -> dict:
    """The duty of a small menu (``_menu`` of the first trace's duty) that, added to the
    traces, decorrelates drivers ``a`` and ``b`` most.

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The baseline model (it simulates each duty).
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces the two drivers were found collinear on.
    a, b : str
        The two drivers.

    Returns
    -------
    dict
        ``duty`` (its description), ``correlation`` (of the two drivers, the traces and that
        duty pooled) and ``correlation_now`` (on the traces alone).
    """
    cfg = for_trace(model.cfg, traces[0].dataset)

    def pooled(extra):
        xa, xb = [], []
        for tr in traces:
            c = for_trace(model.cfg, tr.dataset)
            d = driver_series(_simulate(model, c, tr.duty), c)
            xa.append(d[a])
            xb.append(d[b])
        if extra is not None:
            d = driver_series(_simulate(model, cfg, extra), cfg)
            xa.append(d[a])
            xb.append(d[b])
        return abs(float(np.corrcoef(np.concatenate(xa), np.concatenate(xb))[0, 1]))

    scores = {k: pooled(v) for k, v in _menu(traces[0].duty).items()}
    best = min(scores, key=scores.get)
    return {"duty": best, "correlation": scores[best], "correlation_now": pooled(None)}


def separating_duty_of_accounts(a: g.Model, b: g.Model, traces: list) -> dict:
    """The duty of the same menu on which two accounts of the traces (two fitted models)
    predict most differently: the gap formula between their torques and thermocouple
    temperatures.

    Parameters
    ----------
    a, b : wetclutch.workflows.gap._close.Model
        The two accounts.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces (the menu varies the first one's duty).

    Returns
    -------
    dict
        ``duty`` (its description) and ``difference`` (the gap between the two predictions
        on it, [-]; compare with the noise floor).
    """
    cfg = for_trace(a.cfg, traces[0].dataset)

    def difference(duty: DutyCycle) -> float:
        ra, rb = (_simulate(m, cfg, duty).series for m in (a, b))
        parts = [(np.sqrt(np.mean((ra[k] - rb[k]) ** 2)) / max(np.ptp(ra[k]), 1e-300)) ** 2
                 for k in ("torque", "temperature")]
        return float(np.sqrt(np.mean(parts)))

    scores = {k: difference(v) for k, v in _menu(traces[0].duty).items()}
    best = max(scores, key=scores.get)
    return {"duty": best, "difference": scores[best]}


def describe(channel: str, values: dict, cfg: ClutchConfig) -> str:
    """The discovered term in words and numbers.

    Parameters
    ----------
    channel : str
        The term's channel.
    values : dict
        Its parameters: the coefficients (``<driver>_<power>``) and scales
        (``<driver>_scale``); zero coefficients are left out.
    cfg : wetclutch.simulate.ClutchConfig
        The clutch (radii of a pressure distribution).

    Returns
    -------
    str
        E.g. ``"a friction term falling 2.1 % per m of sliding distance"``.
    """
    if channel == "pressure_distribution":
        r = np.linspace(cfg.r_in, cfg.r_out, 41)
        s = pressure_shape(r, r / r.sum(), values.get("radius_1", 0.0),
                           values.get("radius_2", 0.0))
        return (f"the contact pressure redistributed over the radius at the same force: "
                f"p/p_mean {s[0]:.2f} at the inner and {s[-1]:.2f} at the outer radius")
    parts = []
    for driver in dict.fromkeys(d for p, d, _ in coefficients(channel) if values.get(p)):
        c1, c2 = values.get(f"{driver}_1", 0.0), values.get(f"{driver}_2", 0.0)
        x_max = values.get(f"{driver}_scale", 1.0)
        end = float(term(1.0, c1, c2))
        unit, per = QUOTE[driver]
        words = DRIVERS[driver][1]
        where = f"at {x_max / per:.3g} {unit} of {words}"
        slope = c1 / x_max * per
        if driver == "constant":
            parts.append({"friction": f"a friction factor {100 * end:+.2g} %",
                          "interface_heat": f"an interface heat loss of {end:.3g} W/m2K",
                          "boundary_heat": f"a face heat loss of {end:.3g} W/m2K",
                          "heat_split": f"{100 * end:+.2g} % of the interface heat moved from "
                                        "the separator's side to the lining's",
                          "sensor": f"a reading offset of {end:+.3g} K"}[channel])
        elif channel == "friction" and c2 == 0.0:
            parts.append(f"a friction term {'rising' if slope > 0 else 'falling'} "
                         f"{abs(100 * slope):.2g} % per {unit} of {words}")
        elif channel == "friction":
            parts.append(f"a friction term of {100 * end:+.2g} % {where}"
                         + (" (quadratic)" if c1 == 0.0 else " (curved)"))
        elif channel == "interface_heat":
            parts.append(f"an interface heat loss of {end:.3g} W/m2K x (T - T_start) {where}")
        elif channel == "boundary_heat":
            parts.append(f"a face heat loss of {end:.3g} W/m2K x (T - T_start) {where}")
        elif channel == "heat_split":
            parts.append(f"{100 * end:+.2g} % of the interface heat moved from the separator's "
                         f"side to the lining's {where}")
        else:
            parts.append(f"a thermocouple reading {end:+.3g} K off {where}")
    return " plus ".join(parts) or "no term"


def _scales(channel: str, scale: dict[str, float]) -> dict[str, float]:
    return {p.name: scale[p.name[:-len("_scale")]] for p in discrepancy_effect(channel).params
            if p.name.endswith("_scale")}


def propose(model: g.Model, traces: list, floor: float, scale: dict[str, float], *,
            beat: float = -np.inf, refit: tuple[str, ...] = (), fitted: dict | None = None,
            progress: Callable = print) -> dict | None:
    """The discrepancy terms that pass the workflow's tests (module docstring, steps 1-4).

    Parameters
    ----------
    model : wetclutch.workflows.gap._close.Model
        The model the term would join.
    traces : list of wetclutch.workflows.gap._close.Trace
        The traces.
    floor : float
        The noise floor [-].
    scale : dict of str to float
        The drivers' scales (:func:`scales`).
    beat : float, optional
        The BIC gain of the best library candidate: a term more than ``BIC_MIN`` below it is
        not fitted (the workflow's choice between the two, ``wetclutch.workflows.gap``, takes
        the library effect then); one within ``BIC_MIN`` is, so that a tie can be seen.
    refit : tuple of str, optional
        The effects already accepted, refitted together with the term.
    fitted : dict, optional
        Effect -> the parameters fitted, where not the effect's ``fitted_params``.
    progress : callable, optional
        Called with a line per term fitted.

    Returns
    -------
    list of dict
        The terms that passed, in the order fitted (the terms are fitted in the order of their
        linearised BIC gain, up to ``TRIES``, until one outgains ``beat`` by ``BIC_MIN``),
        each with ``names`` (the term's effect), ``model`` (with the term fitted), ``fit``,
        ``delta_bic``, ``holdout``, ``held_out``
        (:func:`wetclutch.workflows.gap._model.holdout`), ``k`` (its identified
        coefficients), ``fitted`` (effect -> coefficients) and ``entry`` (the ``discovered``
        record: ``channel``, ``driver`` (``"A|B"`` when ambiguous, ``"A+B"`` for a term of
        two drivers), ``effect``, ``description``, ``gap_before``, ``gap_after``,
        ``parameters``, ``stderr``, ``delta_bic``, ``holdout_improvement``,
        ``holdout_converged``, ``alternatives`` and, when ambiguous, ``separating_duty`` or
        ``ambiguous_channel``).
    """
    folds = [traces[0::2], traces[1::2]]
    gap_now, parts = g.gap_of(model, traces)
    n_eff, _ = g._effective_n(parts)
    need = max(g.BIC_MIN, beat - g.BIC_MIN)
    # no term fits below the noise: if even that would not gain enough, fit none
    if n_eff * np.log(gap_now**2 / floor**2) - np.log(n_eff) <= need:
        return []
    ranked = [r for r in rank_terms(model, traces, parts, n_eff, scale)
              if name_of(r["channel"]) not in model.effects]
    found = []
    for cand in ranked[:TRIES]:
        if cand["delta_bic"] <= need:
            break
        name = name_of(cand["channel"])
        base = model.with_defaults(name, _scales(cand["channel"], scale))
        start = base.with_effect(name, g._params_for(base, name, cand["start"]))
        sub = {**(fitted or {}), name: cand["fitted"]}
        old = len(g._specs(model, list(refit), fitted))
        trial, fit = g.fit_effects(start, [*refit, name], traces, fitted=sub, n_eff=n_eff,
                                   noise=floor)
        k = fit.identified - old
        if k <= 0:   # none of the term's coefficients is identified
            continue
        d_bic = n_eff * np.log(gap_now**2 / max(fit.gap**2, 1e-300)) - k * np.log(n_eff)
        held = g.holdout(trial, [name], folds, model, fitted=sub, noise=floor)
        holds = held["improvement"]
        progress(f"  discrepancy {cand['channel']} ~ {' + '.join(cand['fitted'])}: gap "
                 f"{gap_now:.4f} -> {fit.gap:.4f}, dBIC {d_bic:.1f}, hold-out improvement "
                 f"{100 * min(holds):.0f} / {100 * max(holds):.0f} %")
        if d_bic > need and min(holds) > g.HOLDOUT_MIN:
            entry = _entry(model, traces, ranked, cand, trial, fit, gap_now)
            entry.update({"delta_bic": float(d_bic),
                          "holdout_improvement": float(np.mean(holds)),
                          "holdout_converged": held["converged"]})
            found.append({"names": [name], "model": trial, "fit": fit,
                          "delta_bic": float(d_bic), "holdout": holds, "held_out": held,
                          "k": k, "fitted": {name: cand["fitted"]}, "entry": entry})
            # one that outgains the library's best by the margin ends the search: a term
            # within the margin does not, so that a better one behind it is still fitted
            if d_bic >= beat + g.BIC_MIN:
                break
    return found


def _entry(model, traces, ranked, cand, trial, fit, gap_now) -> dict:
    drivers = cand["drivers"]
    entry = {"channel": cand["channel"], "driver": "+".join(drivers),
             "effect": name_of(cand["channel"])}
    # a rival explains it with other drivers, not with more or fewer of the same
    rival = next((t for t in cand["subsets"][1:] if not set(t["drivers"]) <= set(drivers)
                  and not set(drivers) <= set(t["drivers"])), None)
    if rival is not None and cand["delta_bic"] - rival["delta_bic"] < g.BIC_MIN:
        entry["driver"] = f"{entry['driver']}|{'+'.join(rival['drivers'])}"
        one = sorted(set(drivers) - set(rival["drivers"]) - {"constant"})
        other = sorted(set(rival["drivers"]) - set(drivers) - {"constant"})
        if one and other:
            entry["separating_duty"] = separating_duty(model, traces, one[0], other[0])
    others = [r for r in ranked if r is not cand and cand["delta_bic"] - r["delta_bic"]
              < g.BIC_MIN]
    if others:
        entry["ambiguous_channel"] = others[0]["channel"]
    values = {**trial.effects[name_of(cand["channel"])]}
    values = {k: float(v) for k, v in values.items()
              if k.endswith("_scale") or k in cand["fitted"]}
    gap_after = g.gap_of(trial, traces)[0]
    entry.update({
        "description": describe(cand["channel"], values, model.cfg)
        + f"; gap {gap_now:.3g} -> {gap_after:.3g}",
        "gap_before": gap_now, "gap_after": gap_after, "parameters": values,
        "stderr": {n.split(".", 1)[1]: float(e) for n, e in zip(fit.names, fit.stderr,
                                                                strict=True)
                   if n.startswith(f"{entry['effect']}.")},
        "alternatives": [{"channel": r["channel"], "fitted": list(r["fitted"]),
                          "delta_bic": r["delta_bic"]} for r in ranked if r is not cand]
        + [{"channel": cand["channel"], "fitted": list(t["fitted"]),
            "delta_bic": t["delta_bic"]} for t in cand["subsets"][1:4]]})
    return entry
