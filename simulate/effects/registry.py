"""The effect registry: the built-in effects and the plugins of the entry-point group
``wetclutch.effects`` (``name = "module:object"``, the object an :class:`Effect`).

A plugin that fails to import, is not an ``Effect`` or declares something unusable (a parameter
without units or bounds, an unknown hook) is kept in ``BROKEN`` with its reason: it is listed by
``wetclutch effects`` and using it is an input error naming the plugin; the other effects work.
The plugins are loaded on the registry's first use, not when ``simulate.effects`` is imported,
so that a plugin may import any part of ``simulate`` itself.
"""

from __future__ import annotations

from importlib import metadata

from wcdata.errors import InputError

from . import (
    axial_heat_loss,
    hydrodynamic_torque,
    interface_cooling_flow,
    load_dependent_friction,
    sump_heating,
    temperature_dependent_friction,
    thermocouple_lag,
)
from .base import Effect

GROUP = "wetclutch.effects"
BUILTIN = tuple(m.EFFECT for m in (
    temperature_dependent_friction, interface_cooling_flow, sump_heating, axial_heat_loss,
    hydrodynamic_torque, load_dependent_friction, thermocouple_lag))



class _Lazy(dict):
    """A dict that scans the installed plugins the first time it is read."""

    def _ready(self):
        if not _loaded:
            reload()
        return self

    def __getitem__(self, key):
        return dict.__getitem__(self._ready(), key)

    def __contains__(self, key):
        return dict.__contains__(self._ready(), key)

    def __iter__(self):
        return dict.__iter__(self._ready())

    def __len__(self):
        return dict.__len__(self._ready())

    def get(self, key, default=None):
        return dict.get(self._ready(), key, default)

    def keys(self):
        return dict.keys(self._ready())

    def values(self):
        return dict.values(self._ready())

    def items(self):
        return dict.items(self._ready())


EFFECTS: dict[str, Effect] = _Lazy()
SOURCES: dict[str, str] = _Lazy()      # name -> "builtin" or the plugin's distribution
BROKEN: dict[str, dict] = _Lazy()      # name -> {"source", "target", "reason"}
_loaded = False


def _plugin(ep) -> Effect:
    obj = ep.load()
    effect = obj() if isinstance(obj, type) and issubclass(obj, Effect) else obj
    if not isinstance(effect, Effect):
        raise TypeError(f"{ep.value} is a {type(obj).__name__}, not a simulate.effects.Effect")
    if effect.name != ep.name:
        raise ValueError(f"entry point {ep.name!r} loads an effect named {effect.name!r}")
    return effect


def reload() -> None:
    """(Re)build the registry from the built-ins and the installed plugins."""
    global _loaded
    _loaded = True
    for d in (EFFECTS, SOURCES, BROKEN):
        dict.clear(d)
    for effect in BUILTIN:
        EFFECTS[effect.name] = effect
        SOURCES[effect.name] = "builtin"
    for ep in metadata.entry_points(group=GROUP):
        source = ep.dist.name if ep.dist is not None else "unknown distribution"
        taken = SOURCES.get(ep.name) or (BROKEN[ep.name]["source"] if ep.name in BROKEN
                                          else None)
        if taken is not None:   # the first registration of a name stands
            BROKEN[f"{ep.name} ({source})"] = {
                "source": source, "target": ep.value,
                "reason": f"the name {ep.name!r} is taken by {taken}"}
            continue
        try:
            effect = _plugin(ep)
            problems = effect.problems()
        except Exception as err:  # any failure of third-party code marks the plugin broken
            problems = [f"{type(err).__name__}: {err}"]
        if problems:
            BROKEN[ep.name] = {"source": source, "target": ep.value,
                               "reason": "; ".join(problems)}
        else:
            EFFECTS[ep.name] = effect
            SOURCES[ep.name] = source


def get(name: str) -> Effect:
    """The effect called ``name``; an ``InputError`` names a broken plugin and its problem."""
    if name in EFFECTS:
        return EFFECTS[name]
    if name in BROKEN:
        b = BROKEN[name]
        raise InputError(f"effect plugin {name!r} ({b['target']}, from {b['source']}) is "
                         f"broken: {b['reason']}")
    raise InputError(f"unknown effect {name!r}; effects: {', '.join(EFFECTS)}")


def effect_parameters(name: str, given: dict[str, float] | None = None) -> dict[str, float]:
    """Defaults of effect ``name`` overridden by ``given``, each checked against its bounds."""
    effect = get(name)
    out = {p.name: p.default for p in effect.params}
    for key, value in (given or {}).items():
        if value is None:  # "use the default" (e.g. T_amb = the start temperature)
            continue
        try:
            spec = effect.param(key)
        except KeyError:
            known = ", ".join(p.name for p in effect.params) or "none"
            raise InputError(f"effect {name!r} has no parameter {key!r} (parameters: {known})"
                             ) from None
        value = float(value)
        if not spec.lower <= value <= spec.upper:
            raise InputError(f"effect {name!r}: {key} = {value:g} {spec.units} is outside its "
                             f"bounds {spec.lower:g}..{spec.upper:g}")
        out[key] = value
    return out


def parse_effects(text: str) -> dict[str, dict[str, float]]:
    """``"a,b:x=1:y=2"`` -> ``{"a": {...defaults}, "b": {..., "x": 1, "y": 2}}``."""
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

