"""A discovered discrepancy term written out as an effect package a user can read, edit,
``pip install`` and keep (``wetclutch gap --emit-effect DIR``).

The package is one module and a ``pyproject.toml`` whose entry point in the group
``wetclutch.effects`` registers the effect as ``discovered_<channel>``. The module spells the
term out: the drivers it uses, their scales and the fitted coefficients as the parameters'
defaults, and the channel's hook, the same arithmetic as ``wetclutch.simulate.thermal.effects``
(``tests/test_gap_discovery.py`` checks that the installed plugin reproduces the fitted term
to 1e-9).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from wetclutch.simulate.thermal.effects import DRIVERS, SPEC, coefficients
from wetclutch.wcdata import InputError

# the source of each driver, as the module spells it
DRIVER_SOURCE = {
    "slip_speed": "step.slip",
    "interface_temperature": "step.interface_temperature_mean - ctx.start_temperature",
    "temperature_rate": "step.temperature_rate",
    "pressure": "step.pressure",
    "sliding_distance": "step.sliding_distance",
    "dissipated_energy": "step.energy",
    "time": "step.t - ctx.duty.time[0]",
    "constant": "1.0",
}
HOOK_SOURCE = {
    "friction": ('friction', '''def friction(params, ctx, step, mu):
    """The boundary friction times 1 + f."""
    return mu * (1 + term(params, ctx, step))
'''),
    "interface_heat": ('interface_heat', '''def interface_heat(params, ctx, step):
    """Heat [W] at each interface element: a loss f (T - T_start) over its area."""
    return -term(params, ctx, step) * step.area * (
        step.interface_temperature - ctx.start_temperature)
'''),
    "boundary_heat": ('boundary_heat', '''def boundary_heat(params, ctx, step):
    """Heat [W] through the axial faces: f (T_mean - T_start) over the contact area."""
    return {"faces": float(term(params, ctx, step) * step.area.sum()
                           * (step.interface_temperature_mean - ctx.start_temperature))}
'''),
    "heat_split": ('heat_split', '''def heat_split(params, ctx, step):
    """Share [1] of each interface element's heat moved from the separator's side to the
    lining's: f."""
    return np.full(step.area.shape, term(params, ctx, step))
'''),
    "sensor": ('sensor', '''def sensor(params, ctx, previous, value, dt):
    """The thermocouple's reading plus f [K]."""
    return value + term(params, ctx, ctx.step)
'''),
    "pressure_distribution": ('friction', '''def friction(params, ctx, step, mu):
    """The contact pressure redistributed over the radius at the same force: s(r), area mean
    1, eta = (r - r_mean) / (r_out - r_in), multiplies the friction."""
    width = max(float(step.radius.max() - step.radius.min()), 1e-12)
    eta = (step.radius - step.weights @ step.radius) / width
    s = np.maximum(1 + params["radius_1"] * eta
                   + params["radius_2"] * (eta**2 - step.weights @ eta**2), 0.0)
    return mu * s / max(float(step.weights @ s), 1e-12)
'''),
}


def check_target(folder: str | Path) -> Path:
    """The folder a package may be written to: new, or empty, and writable.

    Parameters
    ----------
    folder : str or Path
        The ``--emit-effect`` folder.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        The folder is a file, is not empty, or cannot be written (or created): a probe
        folder is made and removed there.
    """
    path = Path(folder)
    if path.exists():
        if not path.is_dir():
            raise InputError(f"--emit-effect {path}: is a file, not a folder")
        if any(path.iterdir()):
            raise InputError(f"--emit-effect {path}: the folder is not empty (nothing is "
                             "overwritten)")
    where = path if path.exists() else next(
        (p for p in path.absolute().parents if p.exists()), Path("/"))
    # a real probe: permission bits do not bind root, a read-only or virtual file system does
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".wetclutch-probe-", dir=where))
    except OSError as err:
        raise InputError(f"--emit-effect {path}: the folder is not writable ({err.strerror})"
                         if path.exists() else f"--emit-effect {path}: cannot create it "
                         f"({where}: {err.strerror})") from None
    return path


def module_source(entry: dict, provenance: dict) -> str:
    """The effect module of a discovered term.

    Parameters
    ----------
    entry : dict
        A ``discovered`` record of the gap result (``channel``, ``parameters``,
        ``description``, ...).
    provenance : dict
        What it was found on: ``model``, ``preset``, ``friction_sha256``, ``traces``.

    Returns
    -------
    str
        Python source.
    """
    channel = entry["channel"]
    units, bound, _ = SPEC[channel]
    values = entry["parameters"]
    pressure = channel == "pressure_distribution"
    used = [(p, d, k) for p, d, k in coefficients(channel) if values.get(p) or pressure]
    drivers = [] if pressure else list(dict.fromkeys(d for _, d, _ in used))
    hook, hook_src = HOOK_SOURCE[channel]
    name = f"discovered_{channel}"
    lines = [f'"""{name}: {entry["description"]}.', "",
             "Written by ``wetclutch gap --emit-effect`` from a discrepancy term it discovered",
             f"(channel {channel}, driver {entry['driver']}; delta BIC "
             f"{entry['delta_bic']:.1f}, hold-out improvement "
             f"{100 * entry['holdout_improvement']:.0f} %).",
             f"Found with the {provenance.get('model')} model, preset "
             f"{provenance.get('preset')}, friction sha256 "
             f"{provenance.get('friction_sha256') or 'unknown'}, on traces "
             f"{', '.join(provenance.get('traces', []))}.", "",
             "The term: f = sum over the drivers d of c_d1 (x_d / scale_d) + c_d2 "
             "(x_d / scale_d)^2;", "the fitted coefficients are the parameters' defaults. "
             "Edit them, or the hook, and", "reinstall (pip install .).",
             *(["", "A sensor term acts on the temperature the thermocouple sees: list it "
                "before", "thermocouple_lag in --effects, as the gap workflow did."]
               if channel == "sensor" else []), '"""', "",
             "import numpy as np", "",
             "from wetclutch.simulate.thermal.effects import Effect, Param", "",
             "# driver -> its value at a step (wetclutch.simulate.thermal.Step and Context)",
             "DRIVERS = {"]
    lines += [f'    "{d}": lambda step, ctx: {DRIVER_SOURCE[d]},' for d in drivers]
    lines += ["}", "TERMS = (   # (coefficient, driver, power)"]
    lines += [f'    ("{p}", "{d}", {k}),' for p, d, k in used]
    lines += [")", "", "", '''def term(params, ctx, step):
    """f at the step, in the channel's units."""
    total = 0.0
    for name, driver, power in TERMS:
        total += params[name] * (DRIVERS[driver](step, ctx) / params[driver + "_scale"]) ** power
    return total''' if channel != "pressure_distribution" else "", "", "", hook_src, ""]
    params = [f'    Param("{p}", {float(values.get(p, 0.0))!r}, "{units}", {-bound!r}, '
              f'{bound!r}, "power {k} of the {d} term"),' for p, d, k in used]
    params += [f'    Param("{d}_scale", {float(values[d + "_scale"])!r}, "{DRIVERS[d][0]}", '
               f'1e-12, 1e15, "scale of the {d} driver"),' for d in drivers]
    fitted = ", ".join(f'"{p}"' for p, _, _ in used)
    lines += ["EFFECT = Effect(", f'    "{name}", {entry["description"]!r},', "    (",
              *["    " + p for p in params], "    ),",
              '    off_means="no term",', f'    hooks={{"{hook}": {hook}}},',
              f"    fitted=({fitted},),", ")", ""]
    return "\n".join(lines).replace("\n\n\n\n\n", "\n\n\n")


def emit_all(entries: list[dict], folder: str | Path, provenance: dict) -> list[Path]:
    """Write the packages of the discovered terms: one term's into ``folder`` itself, several
    into ``folder/discovered_<channel>`` each.

    Parameters
    ----------
    entries : list of dict
        The ``discovered`` records of a gap result.
    folder : str or Path
        The folder (new or empty).
    provenance : dict
        ``model``, ``preset``, ``friction_sha256`` and ``traces`` of the gap run.

    Returns
    -------
    list of Path
        The package folders written.
    """
    path = check_target(folder).absolute()
    if len(entries) == 1:
        emit(entries[0], path, provenance)
        return [path]

    def fill(tmp: Path) -> None:
        for entry in entries:
            sub = tmp / f"discovered_{entry['channel']}"
            sub.mkdir()
            _write_package(sub, entry, provenance)

    _into_place(path, fill)
    return [path / f"discovered_{e['channel']}" for e in entries]


def _into_place(path: Path, fill) -> None:
    """``fill`` a folder beside ``path``, then rename it into place: a failure leaves nothing
    behind."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        fill(tmp)
        if path.exists():
            path.rmdir()
        tmp.rename(path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def emit(entry: dict, folder: str | Path, provenance: dict) -> list[Path]:
    """Write the package of a discovered term into ``folder`` (new or empty).

    Parameters
    ----------
    entry : dict
        A ``discovered`` record of the gap result.
    folder : str or Path
        The package's folder (:func:`check_target`).
    provenance : dict
        ``model``, ``preset``, ``friction_sha256`` and ``traces`` of the gap run.

    Returns
    -------
    list of Path
        The files written.
    """
    path = check_target(folder).absolute()
    _into_place(path, lambda tmp: _write_package(tmp, entry, provenance))
    return sorted(path.iterdir())


def _write_package(tmp: Path, entry: dict, provenance: dict) -> None:
    channel = entry["channel"]
    module = f"wetclutch_discovered_{channel}"
    (tmp / f"{module}.py").write_text(module_source(entry, provenance))
    (tmp / "pyproject.toml").write_text(f'''[build-system]
requires = ["setuptools>=77"]
build-backend = "setuptools.build_meta"

[project]
name = "wetclutch-discovered-{channel.replace("_", "-")}"
version = "0.1.0"
description = {json.dumps(entry["description"])}
requires-python = ">=3.11"
dependencies = ["wetclutch>=0.2"]

[project.entry-points."wetclutch.effects"]
discovered_{channel} = "{module}:EFFECT"

[tool.setuptools]
py-modules = ["{module}"]
''')
    (tmp / "README.md").write_text(
        f"# discovered_{channel}\n\n{entry['description']}.\n\nInstall with `pip install "
        f".` in this folder; then `wetclutch effects` lists `discovered_{channel}` and "
        f"`--effects discovered_{channel}` switches it on. The fitted values are the "
        f"parameters' defaults in `{module}.py`.\n")
