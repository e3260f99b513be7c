"""A screen's TOML: every key varies the model or is refused.

The tables and their keys (:data:`SCHEMA`): ``preset`` (a preset's name or a clutch TOML, beside
the screen), ``model``; ``[[pairs]]`` (``name``, ``friction``, ``drag_fit``, ``flow_factors``,
``permeability``); ``[geometry]`` levels of ``r_in``, ``r_out`` [m], ``net_fraction``,
``interfaces`` and ``pack``; ``[duty]`` ``cases`` (``case1``, ``case2`` or duty files),
``forces`` [N] and ``start_temperature`` [degC]; ``[engagement]``, ``[drag]``, ``[limits]``,
``[effects]``, ``[pack]`` and, with ``model = "rom"``, ``[rom]``
(:mod:`wetclutch.workflows._screen_rom`). A number may carry its unit (``"60 mm"``,
``"20kN"``); a value outside its plausible range is refused naming the range.
"""

from __future__ import annotations

import copy
import itertools
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wetclutch.simulate import CASES, MODELS, RPM, from_dict, load_clutch
from wetclutch.simulate.drag import ML_MIN
from wetclutch.simulate.thermal.effects import effect_parameters
from wetclutch.wcdata import Field, InputError, open_dataset, unknown_keys, value_of
from wetclutch.wcdata.readers import read_duty_table
from wetclutch.workflows._screen import SCREEN_MODELS, Screen
from wetclutch.workflows._screen_rom import refuse, rom_options

LENGTH = Field("m", (1e-3, 1.0))
SCHEMA = {
    "": ("preset", "model", "pairs", "geometry", "duty", "engagement", "drag", "limits",
         "effects", "pack", "rom"),
    "pairs": ("name", "friction", "drag_fit", "flow_factors", "permeability"),
    "geometry": {"r_in": LENGTH, "r_out": LENGTH, "net_fraction": Field("1", (0.01, 1.5)),
                 "interfaces": Field("1", (1, 100), kind="int"), "pack": None},
    "duty": {"cases": None, "forces": Field("N", (100.0, 1e6)),
             "start_temperature": Field("degC", (-40.0, 400.0))},
    "engagement": {"inertia": Field("kg m2", (1e-5, 1e3)), "speed_rpm": Field("rpm", (0, 3e4)),
                   "pressure": Field("Pa", (1e4, 1e8)), "h0": Field("m", (1e-8, 1e-2)),
                   "thermal": Field(kind="bool")},
    "drag": {"speed_rpm": Field("rpm", (0.0, 3e4)), "clearance": Field("m", (1e-8, 1e-2)),
             "flow_ml_min": Field("mL/min", (1e-3, 1e5)),
             "temperature": Field("degC", (-40.0, 400.0))},
    "rom": {"model": None, "force": Field("N", (100.0, 1e6)),
            "slip_rpm": Field("rpm", (0.0, 3e4)),
            "start_temperature": Field("degC", (-40.0, 400.0)),
            "states": Field("1", (1, 10_000), kind="int"),
            "tolerance": Field("K", (1e-6, 100.0)),
            "sample": Field("1", (1, 1_000_000), kind="int"),
            "seed": Field("1", (0, 2**63 - 1), kind="int"), "cache": None},
    "limits": {"max_interface_temperature": Field("degC", (-40.0, 1000.0)),
               "torque_fade": Field("%", (0.0, 100.0)),
               "rooster_tail_ratio": Field("1", (0.0, 100.0))},
}
DEFAULT_FORCE = 10300.0   # N: Case 1's force of section A.3


def _read(path: str | Path) -> dict:
    try:
        return tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise InputError(f"cannot read the screen ({err})", file=str(path)) from None


def _table(raw: dict, name: str) -> dict:
    table = raw.get(name, {})
    if not isinstance(table, dict):
        raise InputError(f"field {name!r} must be a table")
    unknown_keys(table, SCHEMA[name], name, "screen")
    return table


@dataclass(frozen=True)
class _Values:
    """Reads a screen's values, range-checked unless ``--no-range-check``."""

    range_check: bool = True

    def levels(self, table: dict, name: str, key: str, default: list) -> list:
        """A factor's levels, each converted to its unit and checked."""
        if key not in table:
            return default
        given = table[key]
        if not isinstance(given, list) or not given:
            raise InputError(f"field '{name}.{key}' must be a list of levels, found {given!r}")
        spec = SCHEMA[name][key]
        return [value_of(x, spec, f"{name}.{key}[{k}]", "screen", range_check=self.range_check)
                for k, x in enumerate(given)]

    def one(self, table: dict, name: str, key: str, default=None):
        """One value, converted to its unit and checked."""
        if key not in table:
            return default
        return value_of(table[key], SCHEMA[name][key], f"{name}.{key}", "screen",
                        range_check=self.range_check)


def _file(pair: dict, key: str, k: int, screen: str | Path) -> str:
    """A pair's file field, relative to the screen's folder; it must exist."""
    if key not in pair:
        raise InputError(f"field 'pairs[{k}].{key}' is missing")
    where = _beside(pair[key], screen)
    if not where.is_file():
        raise InputError(f"field 'pairs[{k}].{key}': no file {where}")
    return str(where)


def _beside(path: str, screen: str | Path) -> Path:
    where = Path(path)
    return where if where.is_absolute() else Path(screen).resolve().parent / where


def _pairs(raw: dict, model: str, path: str | Path) -> tuple[dict, dict, dict]:
    pairs, films, drag_fits = {}, {}, {}
    given = raw.get("pairs", [])
    if not isinstance(given, list):
        raise InputError("field 'pairs' must be a list of [[pairs]] tables")
    for k, pair in enumerate(given):
        unknown_keys(pair, SCHEMA["pairs"], f"pairs[{k}]", "screen")
        friction = _file(pair, "friction", k, path)
        name = pair.get("name", Path(friction).stem)
        pairs[name] = friction
        if "drag_fit" in pair:
            drag_fits[name] = _file(pair, "drag_fit", k, path)
        if model == "engagement":
            if "permeability" not in pair:
                raise InputError(f"field 'pairs[{k}].permeability' is missing (the lining's "
                                 "K in m2; 0 for impermeable)")
            films[name] = {"flow_factors": _file(pair, "flow_factors", k, path),
                           "permeability": value_of(pair["permeability"], Field("m2"),
                                                    f"pairs[{k}].permeability", "screen")}
        elif "flow_factors" in pair or "permeability" in pair:
            raise InputError(f"field 'pairs[{k}]': flow_factors and permeability are used by "
                             "an engagement screen only (model = \"engagement\")")
    if not pairs:
        raise InputError("field 'pairs' must list at least one pair")
    return pairs, films, drag_fits


def _duties(duty: dict, path: str | Path, r: _Values) -> tuple[list[str], dict[str, dict],
                                                               list[float]]:
    """The duty levels (case names, or duty files by their path as written), the files (their
    path, and whether they start at their own temperature), and the force levels: every duty
    runs at each force; without ``forces``, the cases at Case 1's 10.3 kN and duty files with
    their own force column at theirs (the level NaN). A file's own force or temperature is
    used, or refused where the screen would replace it."""
    cases = duty.get("cases", ["case1"])
    if not isinstance(cases, list) or not cases or not all(isinstance(c, str) for c in cases):
        raise InputError(f"field 'duty.cases' must be a list of case names or duty files, "
                         f"found {cases!r}")
    files, own = {}, []
    for name in cases:
        if name in CASES:
            continue
        where = _beside(name, path)
        if not where.is_file():
            raise InputError(f"field 'duty.cases': unknown duty {name!r} (duties: "
                             f"{', '.join(CASES)}, or a duty file beside the screen)")
        try:
            columns = read_duty_table(where)
        except InputError as err:
            raise err.in_file(where) from None
        files[name] = {"path": str(where), "own_temperature": "temperature" in columns}
        if "axial_force" in columns:
            own.append(name)
        if "temperature" in columns and "start_temperature" in duty:
            raise InputError(f"field 'duty.start_temperature': duty file {name!r} has its own "
                             "temperature, which the start temperature would replace; leave "
                             "duty.start_temperature out to start it at its own (the cases "
                             "then start at 80 degC), or take the column out of the file")
    forces = r.levels(duty, "duty", "forces", [])
    if own and forces:
        raise InputError(f"field 'duty.forces': duty file {own[0]!r} has its own axial force, "
                         "which the forces would replace; leave duty.forces out to run it at "
                         "its own, or take the force column out of the file")
    if not forces:
        if own and len(own) < len(cases):
            raise InputError("field 'duty.forces' is missing: the cases and the duty files "
                             "without a force column need it (the files with their own force "
                             "go into a screen of their own)")
        forces = [math.nan] if own else [DEFAULT_FORCE]
    return cases, files, forces


def _clutch(raw: dict, path: str | Path, r: _Values) -> tuple[str, dict]:
    """The clutch the variants start from: a preset, or a clutch TOML beside the screen."""
    given = raw.get("preset", "rig")
    if not isinstance(given, str):
        raise InputError(f"field 'preset' must be a preset's name or a clutch TOML, found "
                         f"{given!r}")
    target = given if not given.endswith(".toml") else str(_beside(given, path))
    try:
        cfg = load_clutch(target, range_check=r.range_check)
    except InputError as err:
        raise InputError(f"field 'preset': {err}") from None
    return cfg.name, cfg.raw


def load_screen(path: str | Path, *, range_check: bool = True) -> Screen:
    """Parse and check a screening TOML; errors name the file and the field.

    Parameters
    ----------
    path : str or pathlib.Path
        The screen's TOML file (relative friction, clutch and duty paths are taken from its
        folder).
    range_check : bool
        Refuse values outside their plausible ranges (False: ``--no-range-check``).

    Returns
    -------
    wetclutch.workflows.Screen
        The screen, with the clutch's geometry for the factors it does not vary.

    Raises
    ------
    wetclutch.wcdata.InputError
        The file cannot be read; an unknown table or key (with the nearest valid one), preset,
        model or duty; a value outside its plausible range; a pair without its friction file;
        no pair; or malformed effects.
    """
    raw = _read(path)
    try:
        return _screen(raw, path, _Values(range_check))
    except InputError as err:
        raise err.in_file(path) from None


def _screen(raw: dict, path: str | Path, r: _Values) -> Screen:
    unknown_keys(raw, SCHEMA[""], "", "screen")
    name, clutch = _clutch(raw, path, r)
    model = raw.get("model", "axisym")
    if model not in SCREEN_MODELS:
        raise InputError(f"field 'model': unknown model {model!r} (models: "
                         f"{', '.join(SCREEN_MODELS)})")
    pairs, films, drag_fits = _pairs(raw, model, path)
    geometry, duty = _table(raw, "geometry"), _table(raw, "duty")
    g = clutch["geometry"]
    factors = {"pair": list(pairs)}
    if "r_in" in geometry:
        factors["r_in"] = r.levels(geometry, "geometry", "r_in", [])
    factors.update(
        r_out=r.levels(geometry, "geometry", "r_out", [g["r_out"]]),
        net_fraction=r.levels(geometry, "geometry", "net_fraction", [
            g["net_area"] / (np.pi * (g["r_out"] ** 2 - g["r_in"] ** 2))]),
        interfaces=r.levels(geometry, "geometry", "interfaces", [g["interfaces"]]))
    for r_in, r_out in itertools.product(factors.get("r_in", [g["r_in"]]), factors["r_out"]):
        if r_in >= r_out:
            raise InputError(f"field 'geometry': r_in {r_in:g} m is not inside r_out "
                             f"{r_out:g} m; every inner radius must be below every outer one")
    duty_files = {}
    if model == "engagement":
        if duty:
            raise InputError("field 'duty': an engagement screen has no duties; its factors "
                             "are in [engagement]")
        engagement = _engagement(raw, factors, r)
    else:
        if "engagement" in raw:
            raise InputError("field 'engagement': used by an engagement screen only "
                             "(model = \"engagement\")")
        cases, duty_files, forces = _duties(duty, path, r)
        factors.update(duty=cases, force=forces)
        engagement = None
    open_clutch = _drag_table(raw, drag_fits, r)
    pack = _pack_factor(raw, factors, geometry, model, clutch)
    if pack is not None:
        factors["pack"], pack = pack
    limits = _table(raw, "limits")
    limits = {"max_interface_temperature": 150.0, "torque_fade": 20.0,
              "rooster_tail_ratio": 1.2,
              **{k: r.one(limits, "limits", k) for k in limits}}
    screen = Screen(name, pairs, factors, r.one(duty, "duty", "start_temperature", 80.0),
                    limits, model, _effects(raw), films or None, engagement, open_clutch, pack,
                    clutch, duty_files, _rom_table(raw, model, path, r))
    if model == "rom":
        refuse(screen)
    return screen


def _rom_table(raw: dict, model: str, path: str | Path, r: _Values) -> dict | None:
    """The ``[rom]`` table with its defaults (None unless ``model = "rom"``)."""
    if model != "rom":
        if "rom" in raw:
            raise InputError("field 'rom': used by a reduced-model screen only (model = "
                             "\"rom\")")
        return None
    table = _table(raw, "rom")
    given = {}
    if "model" in table:
        if table["model"] not in MODELS:
            raise InputError(f"field 'rom.model': unknown model {table['model']!r} (the full "
                             f"models reduced: {', '.join(MODELS)})")
        given["model"] = table["model"]
    for key, name, scale in (("force", "force", 1.0), ("slip_rpm", "slip", RPM),
                             ("start_temperature", "start_temperature", 1.0)):
        levels = r.levels(table, "rom", key, [])
        if not levels:
            continue
        if len(levels) != 2 or levels[0] > levels[1]:
            raise InputError(f"field 'rom.{key}' must be [MIN, MAX] with MIN <= MAX, found "
                             f"{table[key]!r}")
        given[name] = (levels[0] * scale, levels[1] * scale)
    for key in ("states", "tolerance", "sample", "seed"):
        if key in table:
            given[key] = r.one(table, "rom", key)
    if "cache" in table:
        if not isinstance(table["cache"], str) or not table["cache"]:
            raise InputError(f"field 'rom.cache' must be a folder, found {table['cache']!r}")
        given["cache"] = str(_beside(table["cache"], path))
    return rom_options(given)


def _engagement(raw: dict, factors: dict, r: _Values) -> dict:
    eng = _table(raw, "engagement")
    for key in ("inertia", "speed_rpm", "pressure", "h0"):
        if key not in eng:
            raise InputError(f"field 'engagement.{key}' is missing")
    factors.update(inertia=r.levels(eng, "engagement", "inertia", []),
                   speed=r.levels(eng, "engagement", "speed_rpm", []),
                   pressure=r.levels(eng, "engagement", "pressure", []))
    return {"h0": r.one(eng, "engagement", "h0"),
            "thermal": r.one(eng, "engagement", "thermal", True)}


def _effects(raw: dict) -> dict | None:
    if "effects" not in raw:
        return None
    if raw["effects"] == []:   # as in a clutch file: every effect off
        return {}
    if not isinstance(raw["effects"], dict):
        raise InputError("field 'effects' must be a table of effect names, or [] for none")
    bad = [name for name, params in raw["effects"].items() if not isinstance(params, dict)]
    if bad:
        raise InputError(f"field 'effects.{bad[0]}' must be a table of parameters "
                         "(e.g. {alpha_z = 2500.0}, or {} for the defaults)")
    try:
        return {name: effect_parameters(name, params) for name, params in raw["effects"].items()}
    except InputError as err:
        raise InputError(f"field 'effects': {err}") from None


def _pack_factor(raw: dict, factors: dict, geometry: dict, model: str,
                 clutch: dict) -> tuple | None:
    """``geometry.pack``'s levels and the ``[pack]`` table, checked on every interface count
    and outer radius of the screen: None without them."""
    table = raw.get("pack")
    if table is not None and not isinstance(table, dict):
        raise InputError("field 'pack' must be a table of the pack's fields; the levels go "
                         "under [geometry] (pack = [false, true])")
    if "pack" not in geometry:
        if table is not None:
            raise InputError("field 'pack': a [pack] table needs geometry.pack = [false, true] "
                             "(or [true])")
        return None
    levels = geometry["pack"]
    if not isinstance(levels, list) or not levels or not all(isinstance(x, bool)
                                                             for x in levels):
        raise InputError(f"field 'geometry.pack' must be a list of true/false, found "
                         f"{levels!r}")
    if len(set(levels)) != len(levels):
        raise InputError(f"field 'geometry.pack' lists a level twice: {levels!r}")
    if True in levels and model != "axisym":
        raise InputError(f"field 'geometry.pack': the pack model is axisymmetric; model "
                         f"{model!r} cannot run it")
    if True in levels:
        fraction = min(1.0, *factors["net_fraction"])   # a bad fraction fails its own runs
        inner = factors.get("r_in", [clutch["geometry"]["r_in"]])
        for n, r_in, r_out in itertools.product(factors["interfaces"], inner, factors["r_out"]):
            cfg = copy.deepcopy(clutch)
            g = cfg["geometry"]
            g.update(r_in=r_in, r_out=r_out, interfaces=n,
                     net_area=fraction * np.pi * (r_out ** 2 - r_in ** 2))
            tc = cfg["thermocouple"]
            if not r_in <= tc["radius"] <= r_out:   # as the screen's runs place it
                tc["radius"] = 0.5 * (r_in + r_out)
            try:
                from_dict({**cfg, "pack": table or True}, name="screen")
            except InputError as err:
                raise InputError(f"{err} (with interfaces = {n}, r_in = {r_in:g} m, r_out = "
                                 f"{r_out:g} m)") from None
    return levels, table


def _drag_table(raw: dict, fits: dict, r: _Values) -> dict | None:
    """The ``[drag]`` table, checked: None without one."""
    if "drag" not in raw:
        return None
    table = _table(raw, "drag")
    for key in ("speed_rpm", "clearance", "flow_ml_min"):
        if key not in table:
            raise InputError(f"field 'drag.{key}' is missing")
    for name, fit in fits.items():
        open_dataset(fit, "drag_fit", option=f"pairs {name!r} drag_fit")
    return {"speed_rpm": r.one(table, "drag", "speed_rpm"),
            "clearance": r.one(table, "drag", "clearance"),
            "oil_flow": r.one(table, "drag", "flow_ml_min") * ML_MIN,
            "temperature": r.one(table, "drag", "temperature", 40.0), "fits": fits}

