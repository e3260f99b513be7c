"""The physical effects a simulation can switch on, with their parameters, units and bounds.

The names and parameters are a contract (DESIGN.md "Effects and their parameters"): scripts and
the ``--effects`` option use them, and the gap workflow fits parameters within the bounds.
``parse_effects("axial_heat_loss:alpha_z=1800,thermocouple_lag:tau=0.3")`` gives the selection.
"""

from __future__ import annotations

from dataclasses import dataclass

from wcdata.errors import InputError


@dataclass(frozen=True)
class Param:
    """An effect parameter: default and bounds in ``units``; ``None`` bounds are open."""

    name: str
    default: float | None
    units: str
    lower: float | None = None
    upper: float | None = None
    description: str = ""


@dataclass(frozen=True)
class Effect:
    name: str
    meaning: str
    params: tuple[Param, ...] = ()
    off_means: str = ""

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)


# Eq. A.12 with delta-omega in rpm and T_mean in degC. The thesis gives neither values nor
# units; these give Q_oil / Q_tot from 7 % (1 rpm, 20 degC) to 28 % (100 rpm, 150 degC).
A12_DEFAULTS = {"a": 0.05, "b": 0.3, "c": 5.0e-4, "d": 1.0, "e": 0.0}

EFFECTS: dict[str, Effect] = {e.name: e for e in (
    Effect("temperature_dependent_friction", "mu at the local interface temperature",
           off_means="mu at the trace's start temperature"),
    Effect("interface_cooling_flow",
           "oil convection through the interface, Eqs. A.9-A.12 in the consistent form "
           "rho c_p Q_oil dT (DESIGN.md physics notes)",
           (Param("a", A12_DEFAULTS["a"], "1", -1.0, 1.0, "Eq. A.12 a"),
            Param("b", A12_DEFAULTS["b"], "1", -2.0, 2.0, "Eq. A.12 b (delta-omega in rpm)"),
            Param("c", A12_DEFAULTS["c"], "1", -0.1, 0.1, "Eq. A.12 c"),
            Param("d", A12_DEFAULTS["d"], "1", -2.0, 2.0, "Eq. A.12 d (T_mean in degC)"),
            Param("e", A12_DEFAULTS["e"], "1", -1.0, 1.0, "Eq. A.12 e"),
            Param("Q_tot", 200e-6 / 60, "m3 s-1", 0.0, 1e-4, "total oil flow (200 ml/min)"),
            Param("h_mean", 1e-5, "m", 1e-7, 1e-3, "mean film thickness (Eq. A.11)")),
           "no interface flow"),
    Effect("sump_heating", "the sump warms with the heat the oil and the outer rim carry to it "
           "(Eq. A.7)",
           (Param("V_sump", 5e-4, "m3", 1e-4, 5e-3, "sump volume"),),
           "sump at start temperature"),
    Effect("axial_heat_loss", "outer axial faces lose heat: -k dT/dn = alpha_z (T - T_amb) "
           "(Eq. E.3 with the conductivity)",
           (Param("alpha_z", 2500.0, "W m-2 K-1", 0.0, 2e4, "heat transfer coefficient"),
            Param("T_amb", None, "degC", -60.0, 400.0, "ambient (default: start temperature)")),
           "insulated faces"),
    Effect("hydrodynamic_torque", "viscous film torque adds to the boundary torque "
           "(E.35/E.37 with a uniform film)",
           (Param("h_film", 1e-5, "m", 1e-7, 1e-4, "film thickness on the contact lands"),),
           "no film torque"),
    Effect("load_dependent_friction", "mu x (p / p_ref)^(-n) on top of the fitted friction",
           (Param("n", 0.0, "1", -0.3, 0.3, "load exponent"),
            Param("p_ref", None, "Pa", 1e5, 1e8, "reference pressure (default: the surface's "
                  "pressure, or the middle of a pooled/matrix fit's range)")),
           "no extra factor"),
    Effect("thermocouple_lag", "first-order sensor",
           (Param("tau", 0.0, "s", 0.0, 5.0, "time constant"),),
           "reading equals the node value"),
)}


def effect_parameters(name: str, given: dict[str, float] | None = None) -> dict[str, float]:
    """Defaults of effect ``name`` overridden by ``given``, each checked against its bounds."""
    effect = EFFECTS[name]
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
        if (spec.lower is not None and value < spec.lower) or \
                (spec.upper is not None and value > spec.upper):
            raise InputError(f"effect {name!r}: {key} = {value:g} {spec.units} is outside its "
                             f"bounds {spec.lower:g}..{spec.upper:g}")
        out[key] = value
    return out


def parse_effects(text: str) -> dict[str, dict[str, float]]:
    """``"a,b:x=1:y=2"`` -> ``{"a": {...defaults}, "b": {..., "x": 1, "y": 2}}``."""
    out: dict[str, dict[str, float]] = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        name, *assignments = item.split(":")
        if name not in EFFECTS:
            raise InputError(f"unknown effect {name!r}; effects: {', '.join(EFFECTS)}")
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
