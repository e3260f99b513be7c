"""Screening material/fluid x geometry x duty combinations, locally or on a Dask cluster.

A TOML screen names the pairs (fitted friction datasets), the geometry variants (outer radius,
net contact fraction, interfaces), the duties and forces, the preset and the limits. Every
combination is simulated and summarised; results form one dataset with a dimension per varied
factor, and a ranked table. With ``model = "engagement"`` the combinations are engagements
(``wetclutch.simulate.engagement``): each pair also names its ``flow_factors`` and ``permeability``,
and an ``[engagement]`` table gives the inertias, initial speeds [rpm] and apply pressures [Pa] as
the factors instead of duties and forces, with ``h0`` [m] and ``thermal``. A ``[drag]`` table
(``speed_rpm``, ``clearance`` [m], ``flow_ml_min``, optional ``temperature`` [degC]) adds the
drag of the open clutch at that speed to every combination (``wetclutch.simulate.drag``, one gap per
interface; a pair's ``drag_fit`` file gives its factors, else the model's plain form).
``[geometry] pack = [false, true]`` adds the multi-disc pack as a factor
(``wetclutch.simulate.thermal``; the axisymmetric model only): each interface on its own, a
top-level ``[pack]`` table giving the pack's fields (``wetclutch.simulate.Pack``);
``PACK_METRICS`` then name the hottest interface and how much hotter it runs than the coolest.

Execution: local processes (default), a Dask distributed cluster (``scheduler="ADDRESS"``, or
``DASK_SCHEDULER_ADDRESS``), or ``scheduler="local"`` for a ``LocalCluster``; one thread per
worker, BLAS pinned to one thread. Results are identical
whichever runs them. A failing combination is recorded with its error; finished combinations
are kept in a journal (``OUT.journal.jsonl``) so an interrupted screen resumes without redoing
them.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import xarray as xr

from wetclutch.simulate import (
    CASES,
    MODELS,
    PRESETS,
    RPM,
    Friction,
    FrictionRangeWarning,
    choose,
    describe_extrapolation,
    from_dict,
)
from wetclutch.simulate import KINDS as FRICTION_KINDS
from wetclutch.simulate.drag import DragFactors, drag
from wetclutch.simulate.engagement import Apply, DriveLine, engage
from wetclutch.wcdata import open_dataset

FACTORS = ("pair", "r_out", "net_fraction", "interfaces", "duty", "force")
# the candidate's identity (what the ranking ranks); "pack" only where a screen varies it
CANDIDATE = ("pair", "r_in", "r_out", "net_fraction", "interfaces", "pack")
ENGAGEMENT_FACTORS = ("pair", "r_out", "net_fraction", "interfaces", "inertia", "speed",
                      "pressure")
ENGAGEMENT_METRICS = {
    "engagement_time": ("s", "time from the apply start to lock-up"),
    "peak_torque": ("N m", "largest torque of the engagement"),
    "rooster_tail_ratio": ("1", "torque at lock-up over the mean torque"),
    "peak_interface_temperature": ("degC", "peak interface temperature"),
    "energy": ("J", "heat dissipated"),
}
DRAG_METRICS = {
    "drag_torque": ("N m", "drag torque of the open clutch at the screen's open speed"),
    "drag_power": ("W", "drag power of the open clutch at the screen's open speed"),
}
PACK_METRICS = {
    "hottest_interface": ("1", "interface with the highest peak temperature, 0 at the piston "
                          "(NaN without a pack: the interfaces are one)"),
    "interface_peak_spread": ("K", "peak temperature of the hottest interface minus that of "
                              "the coolest (0 without a pack)"),
}
SCREEN_MODELS = (*MODELS, "engagement", "rom")
# every factor's coordinate: units and long name
COORDINATES = {
    "pair": ("1", "pair"), "r_in": ("m", "inner radius"), "r_out": ("m", "outer radius"),
    "net_fraction": ("1", "net contact fraction"), "interfaces": ("1", "sliding interfaces"),
    "pack": ("1", "multi-disc pack model (1) or the interfaces smeared into one (0)"),
    "duty": ("1", "duty cycle: a case of section A.3 or a duty file"),
    "force": ("N", "axial force (NaN: the duty file's own)"),
    "inertia": ("kg m2", "flywheel inertia"), "speed": ("rpm", "initial slip speed"),
    "pressure": ("Pa", "apply pressure on the net area")}
METRICS = {
    "peak_interface_temperature": ("degC", "peak interface temperature"),
    "final_torque": ("N m", "torque at the end of the duty"),
    "min_torque": ("N m", "smallest torque while slipping"),
    "torque_fade": ("%", "largest thermal torque fade: 100 (1 - mu(v, T) / mu(v, T_start))"),
    "energy": ("J", "heat generated"),
    "worst_friction_slope": ("s m-1", "most negative d(mu)/dv met (shudder risk)"),
    "time_above_limit": ("s", "time the interface spends above the temperature limit"),
}


@dataclass(frozen=True)
class Screen:
    """A parsed screening configuration.

    Parameters
    ----------
    preset : str
        The name of the clutch the variants start from (a preset, or a clutch TOML's stem).
    pairs : dict
        Pair name to the path of its fitted friction netCDF.
    factors : dict
        Factor name to its levels: ``pair``, ``r_in`` [m] (where the screen varies it),
        ``r_out`` [m], ``net_fraction`` [-],
        ``interfaces``, ``pack`` (booleans, where the screen varies it), ``duty`` (``case1``,
        ``case2``: Cases 1 and 2 of Marklund (2008), section A.3, or duty files) and ``force``
        [N] (NaN: a duty file's own).
    start_temperature : float
        The start temperature of every duty [degC].
    limits : dict
        ``max_interface_temperature`` [degC] and ``torque_fade`` [%], the limits a candidate
        must stay within.
    model : str, optional
        The thermal model, a key of ``wetclutch.simulate.MODELS`` (default ``axisym``), or
        ``"engagement"``.
    effects : dict, optional
        The effects (name to parameters) to use instead of the preset's (default None: the
        preset's).
    films : dict, optional
        Engagement: pair name to its ``flow_factors`` path and ``permeability`` [m2].
    engagement : dict, optional
        Engagement: ``h0`` [m], the initial film, and ``thermal`` (bool).
    drag : dict, optional
        The open clutch's drag: ``speed_rpm``, ``clearance`` [m], ``oil_flow`` [m3 s-1],
        ``temperature`` [degC] and ``fits`` (pair name to its ``drag_fit`` path).
    pack : dict, optional
        The ``[pack]`` table for the combinations with ``pack = true`` (default: the pack's
        defaults).
    clutch : dict, optional
        The complete clutch configuration the variants start from (a preset's or a clutch
        TOML's; default None: ``PRESETS[preset]``).
    duty_files : dict, optional
        The duty levels that are files, to ``{"path": ..., "own_temperature": bool}`` (a file
        with a temperature column starts at its first value; the others at
        ``start_temperature``); the other levels are Cases 1 and 2.
    rom : dict, optional
        With ``model = "rom"``: the ``[rom]`` table (``model``, the full model reduced;
        ``force`` [N], ``slip`` [rad s-1] and ``start_temperature`` [degC] envelopes;
        ``states``, ``tolerance``, ``sample`` per geometry, ``seed``, ``cache`` folder;
        ``wetclutch.workflows._screen_rom``).
    """

    preset: str
    pairs: dict[str, str]          # name -> fitted friction netCDF
    factors: dict[str, list]       # the varied factors' levels
    start_temperature: float
    limits: dict[str, float]
    model: str = "axisym"          # the thermal model (``wetclutch.simulate.MODELS``)
    effects: dict | None = None    # the effects (with parameters) instead of the preset's
    films: dict | None = None      # engagement: pair -> {"flow_factors", "permeability"}
    engagement: dict | None = None  # engagement: {"h0" [m], "thermal"}
    drag: dict | None = None       # open-clutch drag at one speed (``[drag]``)
    pack: dict | None = None       # the ``[pack]`` table of the pack = true combinations
    clutch: dict | None = None     # the clutch the variants start from (None: the preset's)
    duty_files: dict | None = None  # duty level -> its file and whether it has its own start
    rom: dict | None = None        # model = "rom": the [rom] table

    @property
    def factor_names(self) -> tuple[str, ...]:
        """The dimensions of the results: ``FACTORS``, or ``ENGAGEMENT_FACTORS``; with
        ``pack`` after ``interfaces`` where the screen varies it."""
        names = ENGAGEMENT_FACTORS if self.model == "engagement" else FACTORS
        if "pack" in self.factors:
            names = (*names[:4], "pack", *names[4:])
        if "r_in" in self.factors:
            names = (names[0], "r_in", *names[1:])
        return names

    @property
    def metrics(self) -> dict:
        """The metrics of a combination: ``METRICS``, or ``ENGAGEMENT_METRICS``; and
        ``DRAG_METRICS`` with a ``[drag]`` table, ``PACK_METRICS`` with a ``pack`` factor."""
        base = ENGAGEMENT_METRICS if self.model == "engagement" else METRICS
        return {**base, **(DRAG_METRICS if self.drag else {}),
                **(PACK_METRICS if "pack" in self.factors else {})}

    def combinations(self) -> list[dict]:
        """Every combination of the factors' levels.

        Returns
        -------
        list of dict
            One dict per combination, factor name to level (the last factor varies fastest).
        """
        keys = list(self.factor_names)
        return [dict(zip(keys, values, strict=True))
                for values in itertools.product(*(self.factors[k] for k in keys))]


def _config(screen: Screen, combo: dict):
    raw = copy.deepcopy(screen.clutch if screen.clutch is not None else PRESETS[screen.preset])
    g = raw["geometry"]
    g["r_in"] = combo.get("r_in", g["r_in"])
    g["r_out"] = combo["r_out"]
    tc = raw["thermocouple"]
    if not g["r_in"] <= tc["radius"] <= g["r_out"]:
        # a variant's radii that leave the thermocouple off the disc: it moves to the mean
        # radius (the ranking reads the interface temperatures, not the thermocouple's)
        tc["radius"] = 0.5 * (g["r_in"] + g["r_out"])
    g["net_area"] = combo["net_fraction"] * np.pi * (combo["r_out"] ** 2 - g["r_in"] ** 2)
    g["interfaces"] = combo["interfaces"]
    if combo.get("pack"):
        raw["pack"] = screen.pack or True
    if screen.effects is not None:
        raw["effects"] = screen.effects
    return from_dict(raw, name=screen.preset)


@lru_cache(maxsize=1024)
def _friction_dataset(path: str) -> xr.Dataset:
    """Each worker reads a pair's friction file once (small files: a screen's every pair)."""
    return open_dataset(path, FRICTION_KINDS)


@lru_cache(maxsize=16)
def _flow_dataset(path: str) -> xr.Dataset:
    """Each worker reads a pair's flow-factor file once."""
    return open_dataset(path, "flow_factors")


def run_engagement(screen: Screen, combo: dict) -> dict:
    """One engagement of an engagement screen; its metrics, or the error that stopped it.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        An engagement screen.
    combo : dict
        One combination (pair, geometry, ``inertia`` [kg m2], ``speed`` [rpm], ``pressure``
        [Pa]).

    Returns
    -------
    dict
        Each metric of ``ENGAGEMENT_METRICS`` and an empty ``error``; if the engagement
        failed, every metric NaN and ``error`` the exception's type and message.
    """
    try:
        cfg = _config(screen, combo)
        film = screen.films[combo["pair"]]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FrictionRangeWarning)
            ds = engage(cfg, _friction_dataset(screen.pairs[combo["pair"]]),
                        DriveLine(combo["inertia"], combo["speed"] * RPM),
                        Apply.pressure(combo["pressure"], cfg.net_area),
                        screen.engagement["h0"],
                        flow_factors=_flow_dataset(film["flow_factors"]),
                        permeability=film["permeability"],
                        start_temperature=screen.start_temperature,
                        thermal=screen.engagement["thermal"])
        a = ds.attrs
        return {"engagement_time": a["engagement_time"], "peak_torque": a["peak_torque"],
                "rooster_tail_ratio": a["rooster_tail_ratio"],
                "peak_interface_temperature": float(ds["interface_temperature_max"].max()),
                "energy": a["energy_dissipated"], "error": "",
                "extrapolation": describe_extrapolation(a["extrapolation"])}
    except Exception as err:  # a failing combination is recorded, the screen goes on
        return {**{m: float("nan") for m in ENGAGEMENT_METRICS},
                "error": f"{type(err).__name__}: {err}", "extrapolation": ""}


def drag_metrics(screen: Screen, combo: dict) -> dict:
    """The open clutch's drag of one combination at the screen's open speed.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        A screen with a ``drag`` table.
    combo : dict
        One combination: its geometry, and ``interfaces`` as the number of gaps.

    Returns
    -------
    dict
        ``drag_torque`` [N m] and ``drag_power`` [W]; NaN and ``drag_error`` if it failed.
    """
    d = screen.drag
    try:
        fit = d["fits"].get(combo["pair"])
        factors = DragFactors.from_fit(_drag_fit(fit)) if fit else DragFactors()
        ds = drag(_config(screen, combo), [d["speed_rpm"]], clearance=d["clearance"],
                  oil_flow=d["oil_flow"], temperature=d["temperature"],
                  gaps=combo["interfaces"], factors=factors)
        return {"drag_torque": float(ds["drag_torque"][0]),
                "drag_power": float(ds["drag_power"][0])}
    except Exception as err:  # recorded with the combination, the screen goes on
        return {**{m: float("nan") for m in DRAG_METRICS},
                "drag_error": f"{type(err).__name__}: {err}"}


@lru_cache(maxsize=16)
def _drag_fit(path: str) -> xr.Dataset:
    """Each worker reads a pair's drag fit once."""
    return open_dataset(path, "drag_fit")


def run_combination(screen: Screen, combo: dict) -> dict:
    """Simulate one combination; the metrics (with the drag, given a ``[drag]`` table), or
    the error that stopped it.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen.
    combo : dict
        One combination of :meth:`wetclutch.workflows.Screen.combinations`.

    Returns
    -------
    dict
        The metrics of :func:`run_duty` or :func:`run_engagement`, and of
        :func:`drag_metrics` with a ``[drag]`` table (its error joined to ``error``).
    """
    return with_drag(screen, combo, (run_engagement if screen.model == "engagement"
                                     else run_duty)(screen, combo))


def with_drag(screen: Screen, combo: dict, result: dict) -> dict:
    """``result`` with the combination's :func:`drag_metrics` where the screen has a
    ``[drag]`` table (a drag error joined to ``error``).

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen.
    combo : dict
        The combination.
    result : dict
        Its metrics (or its failure).

    Returns
    -------
    dict
    """
    if not screen.drag:
        return result
    extra = drag_metrics(screen, combo)
    failed = extra.pop("drag_error", "")
    return {**result, **extra,
            "error": "; ".join(e for e in (result["error"], failed and f"drag: {failed}") if e)}


def duty_of(screen: Screen, combo: dict):
    """The duty of one combination: a case of section A.3 at its force, or a duty file.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen (its duty files and start temperature).
    combo : dict
        One combination (``duty``, ``force`` [N], NaN: a duty file's own).

    Returns
    -------
    wetclutch.simulate.DutyCycle
    """
    file = (screen.duty_files or {}).get(combo["duty"])
    force = None if math.isnan(combo["force"]) else combo["force"]
    if file:
        start = None if file["own_temperature"] else screen.start_temperature
        return choose(file["path"], force, start)
    return CASES[combo["duty"]](force, screen.start_temperature)


def friction_of(screen: Screen, combo: dict) -> Friction:
    """The friction of a combination's pair, a new :class:`wetclutch.simulate.Friction` (its
    own record of range excursions) of the dataset each worker reads once.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen (its pairs).
    combo : dict
        One combination (``pair``).

    Returns
    -------
    wetclutch.simulate.Friction
    """
    return Friction(_friction_dataset(screen.pairs[combo["pair"]]))


def duty_metrics(screen: Screen, cfg, mu: Friction, series: dict, dt: float) -> dict:
    """``METRICS`` of one simulated duty (the full model's or the reduced model's series).

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen (its start temperature and limits).
    cfg : wetclutch.simulate.ClutchConfig
        The combination's clutch.
    mu : wetclutch.simulate.Friction
        Its friction (range excursions of the slope and fade evaluations recorded in it).
    series : dict
        ``slip_speed`` [rad s-1], ``axial_force`` [N], ``torque`` [N m],
        ``interface_temperature_mean`` and ``interface_temperature_max`` [degC] and
        ``energy_generated`` [J] on the run's time steps.
    dt : float
        The time step [s].

    Returns
    -------
    dict
        Each metric of ``METRICS``.
    """
    s = series
    slipping = s["slip_speed"] > 0
    r_mid = 0.5 * (cfg.r_in + cfg.r_out)
    v = s["slip_speed"] * r_mid
    p = s["axial_force"] / cfg.net_area
    T_i = s["interface_temperature_mean"]
    h = 1e-4
    slope = (mu(v + h, T_i, p) - mu(np.maximum(v - h, 0), T_i, p)) / (2 * h)
    # heating's share of the torque loss, at the mean radius
    fade = 1 - mu(v, T_i, p) / mu(v, np.full_like(T_i, screen.start_temperature), p)
    torque = s["torque"]
    limit = screen.limits["max_interface_temperature"]
    return {"peak_interface_temperature": float(s["interface_temperature_max"].max()),
            "final_torque": float(torque[-1]),
            "min_torque": float(torque[slipping].min()),
            "torque_fade": float(100 * fade[slipping].max()),
            "energy": float(s["energy_generated"][-1]),
            "worst_friction_slope": float(slope.min()),
            "time_above_limit": float(dt * np.sum(s["interface_temperature_max"] > limit))}


def simulate_duty(screen: Screen, combo: dict, model: str | None = None):
    """The full model's run of one duty combination.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen.
    combo : dict
        One combination of :meth:`wetclutch.workflows.Screen.combinations`.
    model : str, optional
        The thermal model, a key of ``wetclutch.simulate.MODELS`` (default the screen's).

    Returns
    -------
    cfg : wetclutch.simulate.ClutchConfig
        The combination's clutch.
    mu : wetclutch.simulate.Friction
        Its friction.
    result : wetclutch.simulate.thermal.ThermalResult
        The run.
    """
    cfg = _config(screen, combo)
    mu = friction_of(screen, combo)
    result = MODELS[model or screen.model](cfg, duty_of(screen, combo), mu)
    return cfg, mu, result


def run_duty(screen: Screen, combo: dict) -> dict:
    """Simulate one duty combination; the metrics, or the error that stopped it.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen (preset, pairs, start temperature, limits, model and effects).
    combo : dict
        One combination of :meth:`wetclutch.workflows.Screen.combinations`.

    Returns
    -------
    dict
        Each metric of ``METRICS`` (``peak_interface_temperature`` [degC], ``final_torque``
        and ``min_torque`` [N m], ``torque_fade`` [%], ``energy`` [J],
        ``worst_friction_slope`` [s m-1], ``time_above_limit`` [s]) and an empty ``error``;
        if the simulation failed, every metric NaN and ``error`` the exception's type and
        message.
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FrictionRangeWarning)
            cfg, mu, r = simulate_duty(screen, combo)
            beyond = describe_extrapolation(r.extrapolation)
            result = duty_metrics(screen, cfg, mu, r.series, r.dt)
        result.update(error="", extrapolation=beyond)
        if "pack" in combo:
            result.update(_pack_metrics(r.per_interface))
        return result
    except Exception as err:  # a failing combination is recorded, the screen goes on
        return failed_duty(combo, err)


def failed_duty(combo: dict, err: Exception) -> dict:
    """The record of a duty combination that failed: every metric NaN, and the error.

    Parameters
    ----------
    combo : dict
        The combination.
    err : Exception
        What stopped it.

    Returns
    -------
    dict
        Each metric of ``METRICS`` (and ``PACK_METRICS`` with a ``pack`` factor) NaN,
        ``error`` the exception's type and message, an empty ``extrapolation``.
    """
    failed = {**METRICS, **(PACK_METRICS if "pack" in combo else {})}
    return {**{m: float("nan") for m in failed}, "error": f"{type(err).__name__}: {err}",
            "extrapolation": ""}


def _pack_metrics(per_interface: dict) -> dict:
    """``PACK_METRICS`` of a result: from its interfaces, or those of the smeared model."""
    if not per_interface:
        return {"hottest_interface": float("nan"), "interface_peak_spread": 0.0}
    peaks = per_interface["interface_temperature_max"].max(axis=0)
    return {"hottest_interface": float(np.argmax(peaks)),
            "interface_peak_spread": float(peaks.max() - peaks.min())}


def _key(combo: dict) -> str:
    return json.dumps(combo, sort_keys=True)


def results_dataset(screen: Screen, done: dict[str, dict]) -> xr.Dataset:
    """One dataset with a dimension per factor and a variable per metric (and the errors).

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen the results belong to.
    done : dict
        Results of :func:`wetclutch.workflows._screen.run_combination`, keyed by the combination as
        JSON with sorted keys.

    Returns
    -------
    xarray.Dataset
        Dimensions ``pair``, ``r_out`` [m], ``net_fraction``, ``interfaces``, ``pack`` (where
        the screen varies it), ``duty`` and ``force`` [N]; a variable per metric (NaN where not
        run) and ``error``; the preset, model, limits (JSON), start temperature and the
        ``[pack]`` table (JSON) in its attrs.
    """
    names, metrics = screen.factor_names, screen.metrics
    shape = tuple(len(screen.factors[f]) for f in names)
    data = {m: np.full(shape, np.nan) for m in metrics}
    errors = np.full(shape, "", dtype=object)
    beyond = np.full(shape, "", dtype=object)
    for idx in itertools.product(*(range(n) for n in shape)):
        combo = {f: screen.factors[f][i] for f, i in zip(names, idx, strict=True)}
        result = done.get(_key(combo))
        if result is None:
            continue
        for m in metrics:
            data[m][idx] = result[m]
        errors[idx] = result["error"]
        beyond[idx] = result.get("extrapolation", "")
    variables = {m: (names, data[m], {"units": u, "long_name": ln})
                 for m, (u, ln) in metrics.items()}
    variables["error"] = (names, errors.astype(str), {"units": "1",
                                                      "long_name": "error, empty if none"})
    variables["extrapolation"] = (names, beyond.astype(str), {
        "units": "1", "long_name": "how far the friction was evaluated beyond its fitted "
                                   "range, empty if within it"})
    coords = {name: (name, list(screen.factors[name]),
                     {"units": COORDINATES[name][0], "long_name": COORDINATES[name][1]})
              for name in names}
    return xr.Dataset(variables, coords=coords,
                      attrs={"kind": "screen", "preset": screen.preset, "model": screen.model,
                             "limits": json.dumps(screen.limits),
                             "start_temperature": screen.start_temperature,
                             "pack": json.dumps(screen.pack),
                             "Conventions": "CF-1.10"})


def ranking(ds: xr.Dataset) -> list[dict]:
    """Geometry/pair candidates ranked: within the limits first (over all duties and forces),
    then by their worst peak interface temperature, then by their worst torque fade.

    Parameters
    ----------
    ds : xarray.Dataset
        The results of :func:`wetclutch.workflows.run_screen`.

    Returns
    -------
    list of dict
        One row per pair and geometry: ``pair``, ``r_in`` [m] (where the screen varies it),
        ``r_out`` [m], ``net_fraction``, ``interfaces``, ``pack`` (where the screen varies
        it), the worst ``peak_interface_temperature`` [degC] and ``torque_fade`` [%] over
        duties and forces, ``within_limits``, ``failed`` (a combination raised) and
        ``extrapolated`` (how far a combination's friction left its fitted range; ``""``
        within it); failed candidates last.
    """
    limits = json.loads(ds.attrs["limits"])
    # the second criterion: the thermal fade of a duty, the rooster tail of an engagement
    second = "rooster_tail_ratio" if ds.attrs.get("model") == "engagement" else "torque_fade"
    candidate = tuple(d for d in CANDIDATE if d in ds["error"].dims)
    over = tuple(d for d in ds["error"].dims if d not in candidate)
    worst = ds[["peak_interface_temperature", second]].max(dim=over)
    failed = (ds["error"] != "").any(dim=over)
    beyond = ds["extrapolation"] if "extrapolation" in ds else xr.full_like(ds["error"], "")
    rows = []
    for idx in itertools.product(*(range(ds.sizes[f]) for f in candidate)):
        sel = dict(zip(candidate, idx, strict=True))
        peak = float(worst["peak_interface_temperature"].isel(sel))
        other = float(worst[second].isel(sel))
        rows.append({**{f: ds[f].values[i].item() for f, i in sel.items()},
                     "peak_interface_temperature": peak, second: other,
                     "within_limits": bool(peak <= limits["max_interface_temperature"]
                                           and other <= limits[second]),
                     "failed": bool(failed.isel(sel)),
                     "extrapolated": "; ".join(sorted({str(x) for x in np.ravel(
                         beyond.isel(sel).values) if str(x)}))})
    rows.sort(key=lambda r: (r["failed"], not r["within_limits"],
                             np.nan_to_num(r["peak_interface_temperature"], nan=1e9),
                             r[second]))
    return rows


def ranking_table(rows: list[dict]) -> str:
    """The ranking of :func:`ranking` as a fixed-width text table, one row per combination.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`ranking` (pair, r_out [m], net_fraction, interfaces, pack, peak
        interface temperature [degC], torque fade [%], verdict flags).
    """
    pack = bool(rows) and "pack" in rows[0]
    inner = bool(rows) and "r_in" in rows[0]
    second, title = ("torque_fade", "fade [%]")
    if rows and "rooster_tail_ratio" in rows[0]:
        second, title = "rooster_tail_ratio", "rooster"
    head = (f"{'rank':>4}  {'pair':<24} " + (f"{'r_in [mm]':>9} " if inner else "")
            + f"{'r_out [mm]':>10} {'net':>5} {'ifaces':>6} "
            + (f"{'pack':>4} " if pack else "") + f"{'peak T [degC]':>13} {title:>8}  verdict")
    lines = [head]
    for k, r in enumerate(rows, 1):
        verdict = "FAILED" if r["failed"] else ("within limits" if r["within_limits"]
                                                else "outside limits")
        if r.get("extrapolated"):
            verdict += " (extrapolated *)"
        lines.append(f"{k:>4}  {r['pair']:<24} "
                     + (f"{r['r_in'] * 1e3:>9.1f} " if inner else "")
                     + f"{r['r_out'] * 1e3:>10.1f} "
                     f"{r['net_fraction']:>5.2f} {r['interfaces']:>6d} "
                     + (f"{'yes' if r['pack'] else 'no':>4} " if pack else "")
                     + f"{r['peak_interface_temperature']:>13.1f} {r[second]:>8.2f}  "
                     f"{verdict}")
    marked = sorted({r["extrapolated"] for r in rows if r.get("extrapolated")})
    if marked:
        lines.append("* beyond the friction's fitted range, its value an extrapolation of the "
                     "fit: " + " | ".join(marked))
    return "\n".join(lines)
