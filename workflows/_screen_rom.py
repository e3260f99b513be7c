"""Screening through the reduced model (``model = "rom"``).

One reduced model per geometry (:func:`wetclutch.simulate.rom.build` without a friction, so
that the friction is a run-time input), built once and kept in a cache folder; every pair x
duty x force combination of that geometry then runs on it (in C where a compiler is and the
pair's friction is an Eq. 7.1 surface, else in Python). A seeded sample of the combinations,
``sample`` per geometry, also runs on the full model, and the results state the measured error.

The ``[rom]`` table: ``model``, the full model reduced (``axisym`` or ``sector3d``; default
``axisym``); the envelope ``force`` [N], ``slip_rpm`` [rpm] and ``start_temperature`` [degC],
each ``[MIN, MAX]`` (defaults those of ``wetclutch rom build``: 5-26 kN, 1-100 rpm,
70-90 degC), which the screen's forces, start temperature and the duties' largest slip must lie
in; ``states`` and ``tolerance`` as ``rom build``'s; ``sample``, the combinations per geometry
also run on the full model (default 10); ``seed``, the sample's (default 0); ``cache``, the
folder of the reduced models (relative to the screen's folder; default ``rom-cache`` beside the
results), which screens may share.

The cache: a reduced model is the file ``rom-KEY.nc``, KEY the sha256 of everything the
reduction reads (the geometry variant's whole clutch configuration with its effects, the full
model, the envelope, the states, the tolerance, the friction scale) and of the algorithm's
version (the reduction's source files and the package version), written atomically; the pairs,
duties and forces are not in it, so a screen of other pairs or duties reuses it. A file that
is not a whole reduced model is rebuilt.

The error of a sampled combination: the torque's rms over the duty over the full model's mean
torque (as ``rom check``'s), and the peak interface temperature's difference [K]; the results
state the largest and the rms over the sample against the reduced model's acceptance limits
(2 % torque, 1 K). Effects and pack options the reduced model drops are refused.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import json
import math
import time as clock
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

import wetclutch.simulate.rom as rom_face  # its folder holds the reduction's sources
from wetclutch.simulate import RPM, FrictionRangeWarning, describe_extrapolation
from wetclutch.simulate.rom import CModel, Envelope, build, dropped_effects, problems
from wetclutch.simulate.rom import run as run_python
from wetclutch.simulate.thermal import time_grid
from wetclutch.wcdata import InputError, __version__, write_netcdf_atomic
from wetclutch.workflows._screen import (
    Screen,
    _config,
    _key,
    duty_metrics,
    duty_of,
    failed_duty,
    friction_of,
    results_dataset,
    simulate_duty,
    with_drag,
)

GEOMETRY = ("r_in", "r_out", "net_fraction", "interfaces")
DEFAULTS = {"model": "axisym", "force": (5e3, 26e3), "slip": (1 * RPM, 100 * RPM),
            "start_temperature": (70.0, 90.0), "states": None, "tolerance": None,
            "sample": 10, "seed": 0, "cache": None}
# the reduced model's acceptance against the full model (issue 41, as tests/test_rom.py holds
# its held-out duties to): the torque's rms error over its mean, the temperature's [K]
LIMITS = {"torque_rms_rel": 0.02, "peak_temperature_abs": 1.0}
CHUNK = 250   # combinations a task runs on one reduced model (about a second in C)
# the journal's other entries, beside the combinations': a geometry's build, a sampled full run
BUILD, FULL = "rom-build:", "rom-full:"
# the code a reduced model is made from: the reduction's and the full models' (their operators)
SOURCES = ("rom", "thermal")
ERRORS = {
    "rom_torque_error": ("1", "reduced model's torque error against the full model on the "
                         "sampled combinations: rms over the duty over the full model's mean "
                         "torque (NaN: not sampled)"),
    "rom_peak_temperature_error": ("K", "reduced model's peak interface temperature minus the "
                                   "full model's on the sampled combinations (NaN: not "
                                   "sampled)"),
}


def algorithm_version() -> str:
    """The reduction's version in the cache key: the package version and the source of the
    reduction and of the thermal models it reduces (their operators and effects).

    Returns
    -------
    str
        A sha256 hex digest.
    """
    digest = hashlib.sha256(__version__.encode())
    simulate = Path(rom_face.__file__).parents[1]
    for name in SOURCES:
        for path in sorted((simulate / name).rglob("*")):
            if path.suffix in (".py", ".c"):
                digest.update(path.relative_to(simulate).as_posix().encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_folder(screen: Screen, out: Path) -> Path:
    """Where a screen keeps its reduced models: ``[rom] cache``, else ``rom-cache`` beside its
    results.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        A screen with ``model = "rom"``.
    out : pathlib.Path
        The results netCDF.

    Returns
    -------
    pathlib.Path
    """
    given = (screen.rom or {}).get("cache")
    return Path(given) if given else out.parent / "rom-cache"


def rom_key(cfg, options: dict) -> str:
    """The cache key of one geometry's reduced model: a hash of what the reduction reads.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The geometry variant's clutch.
    options : dict
        The screen's ``[rom]`` table (:data:`DEFAULTS`' keys).

    Returns
    -------
    str
        A sha256 hex digest.
    """
    inputs = {"clutch": cfg.raw, "name": cfg.name, "model": options["model"],
              "envelope": [list(options[k]) for k in ("force", "slip", "start_temperature")],
              "states": options["states"], "tolerance": options["tolerance"],
              "algorithm": algorithm_version()}   # the friction scale: in the sources
    return hashlib.sha256(json.dumps(inputs, sort_keys=True, default=float).encode()
                          ).hexdigest()


def envelope(options: dict) -> Envelope:
    """The envelope of a ``[rom]`` table.

    Parameters
    ----------
    options : dict
        The screen's ``[rom]`` table.

    Returns
    -------
    wetclutch.simulate.rom.Envelope
    """
    return Envelope(tuple(options["force"]), tuple(options["slip"]),
                    tuple(options["start_temperature"]))


def _geometries(screen: Screen) -> dict[str, list[dict]]:
    """The combinations by geometry (its levels as JSON), in the screen's order."""
    groups: dict[str, list[dict]] = {}
    for combo in screen.combinations():
        groups.setdefault(json.dumps({k: combo[k] for k in GEOMETRY if k in combo},
                                     sort_keys=True), []).append(combo)
    return groups


def refuse(screen: Screen) -> None:
    """Refuse what the reduced model cannot screen, naming it: dropped effects, pack options,
    and forces, start temperatures or slips outside the envelope.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        A screen with ``model = "rom"``.

    Raises
    ------
    InputError
        Naming the effects the reduced model drops, the pack options, or the level outside
        the envelope.
    """
    options = screen.rom
    if "pack" in screen.factors or screen.pack is not None:
        raise InputError("model = \"rom\": the reduced model is built on one interface (N "
                         "smeared); the pack options geometry.pack and [pack] are not reduced "
                         "(screen the pack on model = \"axisym\")")
    for combo in (cs[0] for cs in _geometries(screen).values()):
        try:
            cfg = _config(screen, combo)
        except InputError:   # a geometry that cannot be: its combinations fail, the rest run
            continue
        if cfg.pack is not None:
            raise InputError("model = \"rom\": the clutch has a multi-disc pack (field "
                             "'pack'), which the reduced model does not reduce")
        dropped = dropped_effects(cfg, options["model"])
        if (cfg.effects.get("axial_heat_loss") or {}).get("T_amb") is not None:
            dropped.append("axial_heat_loss with its own T_amb")
        if dropped:
            raise InputError(f"model = \"rom\": the reduced model drops the effects "
                             f"{', '.join(dropped)}; take them out of [effects] (or the "
                             f"preset's) or screen on the full model (model = "
                             f"\"{options['model']}\")")
    env = envelope(options)
    forces = [f for f in screen.factors["force"] if not math.isnan(f)]
    outside = env.outside(np.array(forces or env.force[:1]), np.array(env.slip),
                          np.array([screen.start_temperature]))
    top = max(float(np.max(duty_of(screen, {"duty": d, "force": f}).slip_speed))
              for d in screen.factors["duty"] for f in screen.factors["force"][:1])
    if top > env.slip[1] * (1 + 1e-9):
        outside.append(f"slip speed up to {top:.4g} rad/s above the reduced model's "
                       f"envelope's {env.slip[1]:.4g} rad/s")
    if outside:
        raise InputError(f"model = \"rom\": {outside[0]}; widen [rom] (force, slip_rpm, "
                         "start_temperature)")


def _build(screen: Screen, combo: dict) -> tuple[xr.Dataset, float]:
    """The reduced model of a combination's geometry, without a friction; and its time [s]."""
    options = screen.rom
    t0 = clock.perf_counter()
    given = {"tolerance": options["tolerance"]} if options["tolerance"] else {}
    rom = build(_config(screen, combo), None, envelope(options), states=options["states"],
                model_name=options["model"], **given)
    return rom, clock.perf_counter() - t0


def _cached(path: Path) -> xr.Dataset | None:
    """The reduced model in the cache, or None (missing, or not a whole one)."""
    if not path.is_file():
        return None
    try:
        rom = xr.load_dataset(path)
    except (OSError, ValueError):   # a damaged file is rebuilt
        return None
    return None if problems(rom) else rom


def rom_duty(screen: Screen, combo: dict, cfg, rom: xr.Dataset, run: Callable
             ) -> tuple[dict, dict]:
    """One duty combination on a reduced model: its metrics and the series.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen.
    combo : dict
        One combination of the reduced model's geometry.
    cfg : wetclutch.simulate.ClutchConfig
        That geometry's clutch.
    rom : xarray.Dataset
        Its reduced model.
    run : callable
        The reduced model's runner (:func:`runner`).

    Returns
    -------
    result : dict
        ``METRICS``, an empty ``error`` and ``extrapolation``.
    series : dict
        The series :func:`wetclutch.workflows._screen.duty_metrics` reads.
    """
    duty = duty_of(screen, combo)
    mu = friction_of(screen, combo)
    times, _ = time_grid(duty, rom.attrs["time_step"])
    slip, force = duty.at(times)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        out = run(times, force, slip, np.full(times.size, duty.start_temperature), mu)
        beyond = describe_extrapolation(mu.extrapolation)
        dt = float(times[1] - times[0])
        # the heat of each step at its end, as the full model sums it
        heat = np.r_[0.0, out["torque"][1:] * slip[1:]]
        series = {**out, "slip_speed": slip, "axial_force": force,
                  "energy_generated": np.cumsum(heat) * dt}
        result = duty_metrics(screen, cfg, mu, series, dt)
    return {**result, "error": "", "extrapolation": beyond}, series


def runner(rom: xr.Dataset) -> Callable:
    """A reduced model's runner for any friction: in C where a compiler is and the friction is
    an Eq. 7.1 surface, else in Python (the same algorithm).

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model (built with or without a friction).

    Returns
    -------
    callable
        ``run(time, force, slip, oil, mu) -> dict``, :func:`wetclutch.simulate.rom.run`'s
        outputs on the friction ``mu``.
    """
    try:
        model = CModel(rom)
    except RuntimeError:   # CompilerError: no C compiler
        model = None

    def run(time, force, slip, oil, mu):
        if model is not None and mu.kind == "friction_surface":
            return model.run(time, force, slip, oil, friction=mu)
        return run_python(rom, time, force, slip, oil, mu)

    return run


def _chunk(screen: Screen, rom: xr.Dataset, combos: list[dict]) -> list[tuple[dict, dict]]:
    """Combinations of one geometry on its reduced model: each with its metrics or error."""
    run = runner(rom)
    try:
        cfg = _config(screen, combos[0])
    except Exception as err:  # the geometry fails: every combination of it
        return [(c, with_drag(screen, c, failed_duty(c, err))) for c in combos]
    out = []
    for combo in combos:
        try:
            result = rom_duty(screen, combo, cfg, rom, run)[0]
        except Exception as err:  # a failing combination is recorded, the screen goes on
            result = failed_duty(combo, err)
        out.append((combo, with_drag(screen, combo, result)))   # as on the full model
    return out


def _full(screen: Screen, combo: dict) -> dict:
    """A sampled combination on the full model: its torque series, peak temperature and
    time [s]."""
    try:
        t0 = clock.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FrictionRangeWarning)
            _, _, result = simulate_duty(screen, combo, screen.rom["model"])
        s = result.series
        return {"torque": s["torque"], "peak": float(s["interface_temperature_max"].max()),
                "seconds": clock.perf_counter() - t0, "error": ""}
    except Exception as err:  # recorded with the sample, the screen goes on
        return {"error": f"{type(err).__name__}: {err}"}


def _compare(screen: Screen, combo: dict, full: dict, rom: xr.Dataset, run: Callable
             ) -> dict:
    """A sampled combination's error: the reduced model against the full model's run."""
    if full["error"]:
        return {"error": f"full model: {full['error']}"}
    try:
        _, series = rom_duty(screen, combo, _config(screen, combo), rom, run)
    except Exception as err:  # the reduced model's own failure is its combination's error
        return {"error": f"reduced model: {type(err).__name__}: {err}"}
    torque = np.asarray(full["torque"])
    if torque.size != series["torque"].size:
        return {"error": f"the full model's {torque.size} steps are not the reduced model's "
                         f"{series['torque'].size}"}
    rms = float(np.sqrt(np.mean((series["torque"] - torque) ** 2)) / np.mean(np.abs(torque)))
    peak = float(series["interface_temperature_max"].max())
    return {"torque_rms_rel": rms, "peak_temperature": peak - full["peak"],
            "peak_full": full["peak"], "peak_rom": peak, "full_s": full["seconds"], "error": ""}


def _sample(screen: Screen, groups: dict[str, list[dict]]) -> dict[str, list[dict]]:
    """The seeded sample: ``sample`` combinations of each geometry (all, if it has fewer)."""
    rng = np.random.default_rng(screen.rom["seed"])
    return {g: [combos[i] for i in sorted(rng.choice(len(combos), min(screen.rom["sample"],
                                                                      len(combos)),
                                                     replace=False))]
            for g, combos in groups.items()}


def screen_rom(screen: Screen, out: Path, done: dict, record: Callable[[str, dict], None],
               executor: Callable) -> xr.Dataset:
    """Run a ``model = "rom"`` screen: the builds (or the cache), the combinations on the
    reduced models, the sample on the full model; the results with the measured error.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        A screen with ``model = "rom"``.
    out : pathlib.Path
        The results netCDF (the default cache is beside it).
    done : dict
        The journal's entries so far (combinations, builds and sampled runs by key).
    record : callable
        ``record(key, result)`` journals an entry.
    executor : callable
        Returns the context manager of a ``concurrent.futures`` executor to run on.

    Returns
    -------
    xarray.Dataset
        :func:`wetclutch.workflows._screen.results_dataset` with the sampled errors
        (``ERRORS``) and the attributes ``rom`` (the model, envelope, cache and builds) and
        ``rom_error`` (the largest and rms errors of the sample and the limits), as JSON.

    Raises
    ------
    InputError
        What :func:`refuse` refuses.
    """
    refuse(screen)
    groups = _geometries(screen)
    sample = _sample(screen, groups)
    folder = cache_folder(screen, out)
    todo = {g: [c for c in cs if _key(c) not in done] for g, cs in groups.items()}
    unsampled = {g: [c for c in sample[g] if FULL + _key(c) not in done] for g in groups}
    need = [g for g in groups if todo[g] or unsampled[g]]
    if need:
        with executor() as pool:
            _run(screen, pool, {g: groups[g] for g in need}, todo, unsampled, folder, record)
    return _results(screen, done, groups, sample, folder)


def _run(screen: Screen, pool, groups: dict, todo: dict, unsampled: dict, folder: Path,
         record: Callable) -> None:
    """The builds, the chunks and the sampled full runs of ``groups``, as each can start."""
    jobs: dict = {}
    roms: dict[str, tuple] = {}
    waiting: dict[str, list] = {g: [] for g in groups}   # full runs awaiting their model

    def ready(g: str, rom: xr.Dataset) -> None:
        roms[g] = (rom, runner(rom))
        for k in range(0, len(todo[g]), CHUNK):
            jobs[pool.submit(_chunk, screen, rom, todo[g][k:k + CHUNK])] = ("chunk", g)
        for combo, full in waiting.pop(g):
            record(FULL + _key(combo), _compare(screen, combo, full, *roms[g]))

    for g, combos in groups.items():
        try:
            key = rom_key(_config(screen, combos[0]), screen.rom)
        except InputError as err:   # a geometry that cannot be: its combinations fail
            for c in todo[g]:
                record(_key(c), failed_duty(c, err))
            for c in unsampled[g]:
                record(FULL + _key(c), {"error": f"{type(err).__name__}: {err}"})
            unsampled[g] = []
            waiting.pop(g)
            continue
        rom = _cached(folder / f"rom-{key[:32]}.nc")
        if rom is not None:
            record(BUILD + g, {"key": key, "cached": True, "build_s": 0.0,
                               "states": int(rom.attrs["states"])})
            ready(g, rom)
        else:
            jobs[pool.submit(_build, screen, combos[0])] = ("build", g, key)
    for g in groups:   # the full runs queue behind the builds
        for c in unsampled[g]:
            jobs[pool.submit(_full, screen, c)] = ("full", g, c)
    while jobs:
        finished, _ = concurrent.futures.wait(jobs, return_when="FIRST_COMPLETED")
        for fut in finished:
            job = jobs.pop(fut)
            if job[0] == "chunk":
                for combo, result in fut.result():
                    record(_key(combo), result)
            elif job[0] == "full":
                g, combo = job[1], job[2]
                if g in roms:
                    record(FULL + _key(combo), _compare(screen, combo, fut.result(), *roms[g]))
                elif g in waiting:
                    waiting[g].append((combo, fut.result()))
                else:   # its build failed
                    record(FULL + _key(combo), {"error": "the reduced model's build failed"})
            else:
                _built(screen, fut, job, todo, waiting, folder, record, ready)


def _built(screen: Screen, fut, job: tuple, todo: dict, waiting: dict, folder: Path,
           record: Callable, ready: Callable) -> None:
    """A finished build: cached and its combinations started, or its failure recorded on
    every combination of the geometry."""
    _, g, key = job
    try:
        rom, seconds = fut.result()
    except Exception as err:  # e.g. an envelope the flow step cannot carry
        for c in todo[g]:
            record(_key(c), failed_duty(c, err))
        for combo, _ in waiting.pop(g):
            record(FULL + _key(combo), {"error": f"the reduced model's build failed: {err}"})
        record(BUILD + g, {"key": key, "cached": False, "error": f"{type(err).__name__}: "
                           f"{err}"})
        return
    folder.mkdir(parents=True, exist_ok=True)
    write_netcdf_atomic(rom, folder / f"rom-{key[:32]}.nc")
    record(BUILD + g, {"key": key, "cached": False, "build_s": seconds,
                       "states": int(rom.attrs["states"])})
    ready(g, rom)


def _results(screen: Screen, done: dict, groups: dict, sample: dict, folder: Path
             ) -> xr.Dataset:
    """The results dataset with the sampled errors and the reduced model's attributes."""
    ds = results_dataset(screen, done)
    names = screen.factor_names
    errors = {name: np.full(ds["error"].shape, np.nan) for name in ERRORS}
    where = {_key({f: screen.factors[f][i] for f, i in zip(names, idx, strict=True)}): idx
             for idx in np.ndindex(ds["error"].shape)}   # by key: a NaN force is a level too
    rows = []
    for combos in sample.values():
        for combo in combos:
            entry = done.get(FULL + _key(combo), {"error": "not run"})
            rows.append(entry)
            if entry["error"]:
                continue
            idx = where[_key(combo)]
            errors["rom_torque_error"][idx] = entry["torque_rms_rel"]
            errors["rom_peak_temperature_error"][idx] = entry["peak_temperature"]
    for name, (units, long_name) in ERRORS.items():
        ds[name] = (names, errors[name], {"units": units, "long_name": long_name})
    ran = [r for r in rows if not r["error"]]
    torque = np.array([r["torque_rms_rel"] for r in ran])
    peak = np.abs([r["peak_temperature"] for r in ran])

    def spread(x: np.ndarray) -> dict:
        return {"largest": float(x.max()) if x.size else math.nan,
                "rms": float(np.sqrt(np.mean(x ** 2))) if x.size else math.nan}

    measured = {"sampled": len(rows), "failed": len(rows) - len(ran),
                "failures": sorted({r["error"] for r in rows if r["error"]})[:3],
                "torque_rms_rel": spread(torque), "peak_temperature_abs": spread(peak),
                # the full model's time per combination, for what the screen would cost on it
                "full_s_mean": float(np.mean([r["full_s"] for r in ran])) if ran else math.nan,
                "limits": LIMITS}
    measured["within_limits"] = bool(ran) and len(ran) == len(rows) and all(
        measured[k]["largest"] <= limit for k, limit in LIMITS.items())
    options = screen.rom
    builds = [{"geometry": json.loads(g), **done.get(BUILD + g, {})} for g in groups]
    ds.attrs["rom"] = json.dumps({
        "model": options["model"], "envelope": {k: list(options[k]) for k in
                                                ("force", "slip", "start_temperature")},
        "states": options["states"], "tolerance": options["tolerance"],
        "sample": options["sample"], "seed": options["seed"], "cache": str(folder),
        "builds": builds})
    ds.attrs["rom_error"] = json.dumps(measured)
    return ds


def rom_options(given: dict) -> dict:
    """A ``[rom]`` table with its defaults (:data:`DEFAULTS`) filled in.

    Parameters
    ----------
    given : dict
        The table's keys, converted to their units (``slip`` in rad s-1).

    Returns
    -------
    dict
    """
    return {**DEFAULTS, **given}
