"""The effect registry: the built-in effects and the plugins of the entry-point group
``wetclutch.effects`` (``name = "module:object"``, the object an
:class:`wetclutch.simulate.thermal.effects.Effect`).

A plugin that fails to import, is not an ``Effect`` or declares something unusable (a parameter
without units or bounds, an unknown hook) is kept in ``BROKEN`` with its reason: it is listed by
``wetclutch effects`` and using it is an input error naming the plugin; the other effects work.
The plugins are loaded on the registry's first use, not when the face is imported, so that a
plugin may import any part of ``simulate`` itself.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import metadata

from wetclutch.simulate.thermal.effects import _axial_heat_loss as axial_heat_loss
from wetclutch.simulate.thermal.effects import _hydrodynamic_torque as hydrodynamic_torque
from wetclutch.simulate.thermal.effects import (
    _interface_contact_conductance as interface_contact_conductance,
)
from wetclutch.simulate.thermal.effects import _interface_cooling_flow as interface_cooling_flow
from wetclutch.simulate.thermal.effects import _load_dependent_friction as load_dependent_friction
from wetclutch.simulate.thermal.effects import _sump_heating as sump_heating
from wetclutch.simulate.thermal.effects import (
    _temperature_dependent_friction as temperature_dependent_friction,
)
from wetclutch.simulate.thermal.effects import _thermocouple_lag as thermocouple_lag
from wetclutch.simulate.thermal.effects._base import Effect
from wetclutch.wcdata import Field, InputError, nearest, value_of

GROUP = "wetclutch.effects"
BUILTIN = tuple(m.EFFECT for m in (
    temperature_dependent_friction, interface_cooling_flow, sump_heating, axial_heat_loss,
    hydrodynamic_torque, load_dependent_friction, thermocouple_lag, interface_contact_conductance))



class _View(Mapping):
    """A read-only view of one of the registry's tables that loads the plugins on first use."""

    def __init__(self, table: dict):
        self._table = table

    def _ready(self) -> dict:
        if not _loaded:
            reload()
        return self._table

    def __getitem__(self, key):
        return self._ready()[key]

    def __iter__(self):
        return iter(self._ready())

    def __len__(self):
        return len(self._ready())

    def __repr__(self):
        return repr(self._ready())


_effects: dict[str, Effect] = {}
_sources: dict[str, str] = {}
_broken: dict[str, dict] = {}
EFFECTS: Mapping[str, Effect] = _View(_effects)
SOURCES: Mapping[str, str] = _View(_sources)     # name -> "builtin" or the distribution
BROKEN: Mapping[str, dict] = _View(_broken)      # name -> {"source", "target", "reason"}
_loaded = False
_in_process: list[Effect] = []


def _plugin(ep) -> Effect:
    obj = ep.load()
    effect = obj() if isinstance(obj, type) and issubclass(obj, Effect) else obj
    if not isinstance(effect, Effect):
        raise TypeError(f"{ep.value} is a {type(obj).__name__}, not a "
                        "wetclutch.simulate.thermal.effects.Effect")
    if effect.name != ep.name:
        raise ValueError(f"entry point {ep.name!r} loads an effect named {effect.name!r}")
    return effect


def reload() -> None:
    """(Re)build the registry from the built-ins and the installed plugins."""
    global _loaded
    _loaded = True
    for table in (_effects, _sources, _broken):
        table.clear()
    for effect in BUILTIN:
        _effects[effect.name] = effect
        _sources[effect.name] = "builtin"
    for ep in metadata.entry_points(group=GROUP):
        source = ep.dist.name if ep.dist is not None else "unknown distribution"
        taken = _sources.get(ep.name) or (_broken[ep.name]["source"] if ep.name in _broken
                                           else None)
        if taken is not None:   # the first registration of a name stands
            _broken[f"{ep.name} ({source})"] = {
                "source": source, "target": ep.value,
                "reason": f"the name {ep.name!r} is taken by {taken}"}
            continue
        try:
            effect = _plugin(ep)
            problems = effect.problems()
        except Exception as err:  # any failure of third-party code marks the plugin broken
            problems = [f"{type(err).__name__}: {err}"]
        if problems:
            _broken[ep.name] = {"source": source, "target": ep.value,
                                "reason": "; ".join(problems)}
        else:
            _effects[ep.name] = effect
            _sources[ep.name] = source
    for effect in _in_process:
        _effects[effect.name] = effect
        _sources[effect.name] = "in-process"


def register(effect: Effect) -> Effect:
    """Register ``effect`` in this process (a plugin's entry point does so in every process).

    Parameters
    ----------
    effect : Effect
        The effect; its name must not be taken by a built-in or installed effect.

    Returns
    -------
    Effect
        ``effect``, so that ``register`` can wrap its construction.

    Raises
    ------
    InputError
        The name is taken, or the effect declares something unusable (its problems listed).
    """
    if not _loaded:
        reload()
    if effect.name in _effects and _sources[effect.name] != "in-process":
        raise InputError(f"effect name {effect.name!r} is taken by {_sources[effect.name]}")
    problems = effect.problems()
    if problems:
        raise InputError(f"effect {effect.name!r}: " + "; ".join(problems))
    _in_process[:] = [e for e in _in_process if e.name != effect.name] + [effect]
    _effects[effect.name] = effect
    _sources[effect.name] = "in-process"
    return effect


def get(name: str) -> Effect:
    """The effect called ``name``; an ``InputError`` names a broken plugin and its problem.

    Parameters
    ----------
    name : str
        Registry name of a built-in effect or a plugin.

    Returns
    -------
    wetclutch.simulate.thermal.effects.Effect

    Raises
    ------
    InputError
        An unknown name (the message lists the effects) or a broken plugin.
    """
    if name in EFFECTS:
        return EFFECTS[name]
    if name in BROKEN:
        b = BROKEN[name]
        raise InputError(f"effect plugin {name!r} ({b['target']}, from {b['source']}) is "
                         f"broken: {b['reason']}")
    raise InputError(f"unknown effect {name!r}{nearest(name, EFFECTS)}; effects: "
                     f"{', '.join(EFFECTS)}")


def effect_parameters(name: str, given: dict[str, float] | None = None) -> dict[str, float]:
    """Defaults of effect ``name`` overridden by ``given``, each checked against its bounds.

    Parameters
    ----------
    name : str
        Registry name of the effect.
    given : dict of str to float, optional
        Parameter values in the parameters' units, or strings with their own unit
        (``"2500 W m-2 K-1"``); a None value keeps the default.

    Returns
    -------
    dict of str to float
        Every parameter of the effect -> its value (None for a default resolved at run time).

    Raises
    ------
    InputError
        An unknown effect or parameter, or a value outside its bounds.
    """
    effect = get(name)
    out = {p.name: p.default for p in effect.params}
    for key, value in (given or {}).items():
        if value is None:  # "use the default" (e.g. T_amb = the start temperature)
            continue
        try:
            spec = effect.param(key)
        except KeyError:
            names = [p.name for p in effect.params]
            raise InputError(f"effect {name!r} has no parameter {key!r}{nearest(key, names)} "
                             f"(parameters: {', '.join(names) or 'none'})") from None
        value = value_of(value, Field(spec.units), f"effects.{name}.{key}", f"effect {name!r}")
        if not spec.lower <= value <= spec.upper:
            raise InputError(f"effect {name!r}: {key} = {value:g} {spec.units} is outside its "
                             f"bounds {spec.lower:g}..{spec.upper:g}")
        out[key] = value
    return out


def parse_effects(text: str) -> dict[str, dict[str, float]]:
    """``"a,b:x=1:y=2"`` -> ``{"a": {...defaults}, "b": {..., "x": 1, "y": 2}}``.

    Parameters
    ----------
    text : str
        Comma-separated effects, each ``name`` followed by ``:param=value`` assignments (the
        syntax of ``--effects``).

    Returns
    -------
    dict of str to dict
        Effect name -> its parameters (:func:`effect_parameters`).

    Raises
    ------
    InputError
        An unknown effect or parameter, an assignment without ``=``, a value that is not a
        number or one outside its bounds.
    """
    out: dict[str, dict[str, float]] = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        name, *assignments = item.split(":")
        get(name)
        given = {}
        for a in assignments:
            key, sep, value = a.partition("=")
            if not sep:
                raise InputError(f"effect {name!r}: expected param=value, got {a!r}")
            try:
                given[key.strip()] = float(value)
            except ValueError:
                raise InputError(f"effect {name!r}: {key.strip()} = {value!r} is not a number"
                                 ) from None
        out[name] = effect_parameters(name, given)
    return out


def describe() -> list[dict]:
    """Every effect as ``wetclutch effects --json`` prints it, broken plugins last."""
    out = [{"name": e.name, "meaning": e.meaning, "models": list(e.models),
            "params": [{"name": p.name, "default": p.default, "units": p.units,
                        "lower": p.lower, "upper": p.upper, "description": p.description}
                       for p in e.params],
            "source": SOURCES[e.name]} for e in EFFECTS.values()]
    out += [{"name": name, "meaning": "", "models": [], "params": [], "source": b["source"],
             "broken": b["reason"], "target": b["target"]} for name, b in BROKEN.items()]
    return out

