"""The reduced model against the full one: errors on held-out duties, and the inverse (the axial
force for a wanted torque) checked by running the full model on it.

Held-out duties: Cases 1 and 2 of Marklund (2008), section A.3, at a third of the envelope's
force range with the oil at a quarter of its temperature range, and at two thirds with the oil
at three quarters; the build itself runs no duty (it reduces the system at the envelope's mean
oil temperature, its input scaling at the hardest corner).
Speeds are timed in the same process, best of three.
"""

from __future__ import annotations

import json
import time as clock

import numpy as np
import xarray as xr

from wetclutch.simulate._clutch import ClutchConfig, from_dict
from wetclutch.simulate._duty import CASES, DutyCycle
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.rom._compiled import CModel, CompilerError
from wetclutch.simulate.rom._reduction import envelope_of, friction_of
from wetclutch.simulate.rom._step import run as run_python
from wetclutch.simulate.rom._step import separator_warnings
from wetclutch.simulate.thermal._axisym import simulate_axisym as axisym_model
from wetclutch.simulate.thermal._core import time_grid
from wetclutch.simulate.thermal._sector import simulate_sector as sector_model
from wetclutch.wcdata import InputError

# (share of the force range, share of the oil temperature range) of the held-out duties
DUTY_SHARES = ((1 / 3, 1 / 4), (2 / 3, 3 / 4))


def config_of(rom: xr.Dataset) -> ClutchConfig:
    """The clutch configuration a reduced model was built from.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.

    Returns
    -------
    wetclutch.simulate.ClutchConfig
    """
    return from_dict(json.loads(rom.attrs["clutch"]), name=rom.attrs["preset"])


def full_model(rom: xr.Dataset):
    """The full model a reduced model was built from, as ``simulate(cfg, duty, mu)``.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.

    Returns
    -------
    callable
        ``wetclutch.simulate.thermal.simulate_axisym`` or
        ``wetclutch.simulate.thermal.simulate_sector`` (its default grid, as the reduction's).
    """
    return sector_model if rom.attrs.get("model") == "sector3d" else axisym_model


def engine(rom: xr.Dataset):
    """The reduced model's fastest runner: the C model where a compiler is, else Python.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.

    Returns
    -------
    run : callable
        ``run(time, force, slip, oil) -> dict`` (:func:`wetclutch.simulate.rom.run`'s outputs).
    name : str
        ``"c"`` or ``"python"``.
    """
    try:
        return CModel(rom).run, "c"
    except (CompilerError, InputError):   # no compiler, or a friction matrix: the same in Python
        mu = friction_of(rom)
        return (lambda time, force, slip, oil: run_python(rom, time, force, slip, oil, mu),
                "python")


def held_out(rom: xr.Dataset, names: tuple[str, ...] = ("case1", "case2")) -> list[DutyCycle]:
    """The held-out duties of a check: each case at a third of the force range with the oil at
    a quarter of its range, and at two thirds with the oil at three quarters.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model.
    names : tuple of str
        Duties of ``wetclutch.simulate.CASES``.

    Returns
    -------
    list of wetclutch.simulate.DutyCycle

    Raises
    ------
    InputError
        An unknown duty.
    """
    env = envelope_of(rom)
    unknown = [n for n in names if n not in CASES]
    if not names:
        raise InputError(f"--duties: no duty given (duties: {', '.join(CASES)})")
    if unknown:
        raise InputError(f"--duties: unknown duty {unknown[0]!r} (duties: {', '.join(CASES)})")
    (f0, f1), (t0, t1) = env.force, env.start_temperature
    return [CASES[n](f0 + a * (f1 - f0), t0 + b * (t1 - t0)) for n in names
            for a, b in DUTY_SHARES]


def _best(func, repeats: int = 3):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = clock.perf_counter()
        out = func()
        best = min(best, clock.perf_counter() - t0)
    return best, out


def check(rom: xr.Dataset, duties: list[DutyCycle], flow_factors: xr.Dataset | None = None
          ) -> dict:
    """Torque and thermocouple errors of the reduced model against the full model.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.
    duties : list of wetclutch.simulate.DutyCycle
        The duties (:func:`held_out`).
    flow_factors : xarray.Dataset, optional
        The lining's flow factors: the full model then runs with ``hydrodynamic_torque`` on
        them (the film the reduced model drops), so that the errors include what it drops.

    Returns
    -------
    dict
        ``torque_rms_rel`` (the worst duty's rms torque error over its mean torque),
        ``thermocouple_max_abs`` [K], ``interface_max_abs`` [K] (the hottest ring),
        ``speedup_vs_full`` and ``realtime_factor`` (the slowest duty's), ``states``,
        ``engine``, ``duties`` (each duty's figures) and ``warnings`` (a duty outside the
        envelope, the friction outside its fit).
    """
    cfg, mu, model = config_of(rom), friction_of(rom), full_model(rom)
    film = None
    if flow_factors is not None:
        film = FlowFactors(flow_factors)
        cfg = cfg.with_effects({**cfg.effects, "hydrodynamic_torque":
                                cfg.effects.get("hydrodynamic_torque", {})})
    run, name = engine(rom)
    rows, warnings = [], []
    for duty in duties:
        times, _ = time_grid(duty, rom.attrs["time_step"])
        slip, force = duty.at(times)
        oil = np.full(times.size, duty.start_temperature)
        t_full, full = _best(lambda d=duty: model(cfg, d, mu, flow_factors=film).series)
        t_rom, red = _best(lambda a=(times, force, slip, oil): run(*a))
        dM = red["torque"] - full["torque"]
        rows.append({
            "duty": duty.name, "force": float(force.max()), "oil": duty.start_temperature,
            "torque_rms_rel": float(np.sqrt(np.mean(dM ** 2)) / np.mean(np.abs(full["torque"]))),
            "thermocouple_max_abs": float(np.max(np.abs(red["temperature"]
                                                        - full["temperature"]))),
            "interface_max_abs": float(np.max(np.abs(red["interface_temperature_max"]
                                                     - full["interface_temperature_max"]))),
            "full_s": t_full, "rom_s": t_rom, "duration_s": float(times[-1] - times[0])})
        warnings += red["warnings"] + separator_warnings(rom, duty)
    return {"torque_rms_rel": max(r["torque_rms_rel"] for r in rows),
            "thermocouple_max_abs": max(r["thermocouple_max_abs"] for r in rows),
            "interface_max_abs": max(r["interface_max_abs"] for r in rows),
            "speedup_vs_full": min(r["full_s"] / r["rom_s"] for r in rows),
            "realtime_factor": min(r["duration_s"] / r["rom_s"] for r in rows),
            "states": int(rom.attrs["states"]), "engine": name, "duties": rows,
            "warnings": _latest(warnings)}


def _latest(warnings: list[str]) -> list[str]:
    """Each warning once; of the friction's, the last (its range grows over the runs)."""
    kept: dict[str, str] = {}
    for w in warnings:
        kept[" ".join(w.split()[:4]) if w.startswith("friction evaluated") else w] = w
    return list(kept.values())


def invert(rom: xr.Dataset, time: np.ndarray, torque: np.ndarray, slip: np.ndarray,
           oil: np.ndarray) -> dict:
    """The axial force that gives the wanted torque, step by step on the reduced model.

    Each step's force makes the torque at the step's extrapolated interface temperatures the
    target (the friction surface does not depend on the pressure; a friction matrix's is
    iterated to 1e-9). The force is then the input of the full model, whose torque is compared
    with the target.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model.
    time : numpy.ndarray
        Times [s], equally spaced at the reduced model's step.
    torque, slip, oil : numpy.ndarray
        Target torque [N m], slip speed [rad s-1] and oil temperature [degC] at each time.

    Returns
    -------
    dict
        ``force`` [N] on ``time``, ``torque_rom`` [N m], ``torque_full`` [N m] (the full model
        on that force, the oil at its first value), ``torque_rms_rel`` of the full model against
        the target (where the target is not zero), ``warnings``.

    Raises
    ------
    InputError
        A target above the clutch's capacity (the envelope's largest force) at the slip and
        temperature of a time, naming the first.
    """
    env, mu = envelope_of(rom), friction_of(rom)
    red = run_python(rom, time, None, slip, oil, mu, target=torque, force_max=env.force[1])
    force = red["force"]
    warnings = list(red["warnings"])
    if np.ptp(oil) > 0:
        warnings.append(f"the oil temperature varies ({oil.min():.4g}..{oil.max():.4g} degC): "
                        f"the full model's check holds it at {oil[0]:.4g} degC")
    cfg = config_of(rom)
    duty = DutyCycle(time, slip, force, float(oil[0]), name="inverted")
    full = full_model(rom)(cfg, duty, mu).series
    wanted = np.abs(torque) > 0
    err = (full["torque"] - torque)[wanted]
    rms = float(np.sqrt(np.mean(err ** 2)) / np.mean(np.abs(torque[wanted]))) if wanted.any() \
        else 0.0
    return {"force": force, "torque_rom": red["torque"], "torque_full": full["torque"],
            "torque_rms_rel": rms, "warnings": warnings}
