"""What an effect is: its parameters, the models it supports and the hooks it acts through.

An effect is an :class:`Effect` whose ``hooks`` map hook names to plain functions. The thermal
models call the hooks at fixed points of each step (the core, ``simulate/thermal/_core.py``); no
model names an effect. The hooks, with the arguments each receives (``params`` the effect's
parameter values, ``ctx`` the :class:`~wetclutch.simulate.thermal.Context` of the simulation,
``step`` the :class:`~wetclutch.simulate.thermal.Step` being taken):

``setup(params, ctx) -> params``
    Once, before the first step: resolve parameters whose default depends on the simulation
    (``load_dependent_friction``'s p_ref from the fitted friction).
``friction_temperature(params, ctx, T) -> T``
    The temperature [degC] the fitted friction is evaluated at, given each interface element's
    (extrapolated) contact temperature ``T``; without such a hook it is the start temperature.
``friction(params, ctx, step, mu) -> mu``
    A modifier of the boundary friction coefficient ``mu`` [-] of every interface element.
``film(params, ctx, step) -> Film``
    A lubricant film on the contact lands: its viscous shear stress (torque and heat), the axial
    load it carries (load sharing with the asperity contact) and its thickness. A model with a
    film energy equation (the sector model) switches it on when an effect has this hook.
``torque(params, ctx, step) -> shear``
    A further shear stress [Pa] on the sliding surface of every interface element (a drag, say):
    its torque adds to the transmitted torque (``torque_effects``) and its power to the
    interface heat.
``interface_heat(params, ctx, step) -> heat``
    Heat [W] added at (positive) or removed from (negative) every interface element, split
    between the solids as the friction heat is; counted in ``energy_generated``.
``heat_split(params, ctx, step) -> share``
    Share [1] of every interface element's heat moved from the separator's side of the contact
    to the lining's (negative: to the separator's), beyond the split the conduction makes; the
    two surfaces then differ (the moved heat over each side's half-cell conductance).
``interface_contact(params, ctx) -> h_c``
    Contact conductance [W m-2 K-1] between the separator's and the lining's surfaces over the
    nominal area of the contact, the heat generated midway through it (in the factorised
    operator, so fixed for the run; the thermal models' docstrings give the network).
``interface_flow(params, ctx, step) -> float``
    Oil flow [m3 s-1] radially through the interface, advected by the model in its implicit
    operator (the model removes exactly rho c_p Q (T_out - T_in)).
``axial_faces(params, ctx) -> (alpha, T_ref)``
    Outer axial faces: -k dT/dn = alpha (T - T_ref), alpha [W m-2 K-1], T_ref [degC] (in the
    factorised operator, so fixed for the run).
``boundary_heat(params, ctx, step) -> dict``
    Heat [W] leaving the discs of one interface through ``"faces"``, ``"r_in"`` or ``"r_out"``
    (explicit in the step; counted in ``energy_boundary``).
``reservoir(params, ctx) -> float``
    Heat capacity [J K-1] of an oil sump: extra state with its own ODE, warmed by the oil flow
    and the outer rim, and the reference temperature of the outer rim.
``sensor(params, ctx, previous, value, dt) -> float``
    The thermocouple's reading [degC] from the node ``value``, the previous reading and the step
    ``dt`` [s].
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

HOOKS = ("setup", "friction_temperature", "friction", "film", "torque", "interface_heat",
         "heat_split", "interface_contact", "interface_flow", "axial_faces", "boundary_heat",
         "reservoir", "sensor")
MODELS = ("axisym", "sector3d")
# the hooks each thermal model calls (the sector model's grooves carry its oil, so it has no
# interface flow)
MODEL_HOOKS = {"axisym": frozenset(HOOKS), "sector3d": frozenset(HOOKS) - {"interface_flow"}}
BOUNDARIES = ("faces", "r_in", "r_out")


@dataclass(frozen=True)
class Param:
    """An effect parameter: ``default`` and the bounds ``lower``..``upper`` in ``units``
    (CF units string); a ``None`` default means "resolved by the effect" (e.g. the start
    temperature).

    Parameters
    ----------
    name : str
        Parameter name, as in ``--effects`` and the clutch TOML files.
    default : float or None
        Default value in ``units``; None: resolved by the effect at run time.
    units : str
        CF units string (``"W m-2 K-1"``, ``"1"`` for a dimensionless parameter).
    lower, upper : float, optional
        Bounds of the value in ``units``; required of a plugin's parameters.
    description : str
        One line: what the parameter is.
    """

    name: str
    default: float | None
    units: str
    lower: float | None = None
    upper: float | None = None
    description: str = ""


@dataclass(frozen=True)
class Film:
    """A film on the contact lands, per interface element: viscous ``shear`` stress [Pa] on the
    sliding surface, the axial ``load`` [N] the film carries, its mean ``thickness`` [m] and the
    force-balanced ``separation`` [m] (None without a load balance).

    Parameters
    ----------
    shear : numpy.ndarray
        Viscous shear stress on the sliding surface of each interface element [Pa].
    load : float
        Axial load the film carries [N] (subtracted from the axial force for the contact
        pressure).
    thickness : float
        Mean film thickness [m].
    separation : float or None
        Force-balanced separation of the surfaces [m]; None without a load balance.
    """

    shear: np.ndarray
    load: float
    thickness: float
    separation: float | None = None


@dataclass(frozen=True)
class Effect:
    """A switchable physical effect (see the module docstring for the hooks).

    Parameters
    ----------
    name : str
        Registry name, used by ``--effects``, clutch TOML files and the gap workflow.
    meaning : str
        One line: the physics and its equation.
    params : tuple of Param
        Parameters with units and bounds (the gap workflow fits within them).
    off_means : str
        What the model does without the effect.
    models : tuple of str
        The thermal models that apply it; others warn that it is not used.
    hooks : mapping
        Hook name -> function.
    fitted : tuple of str, optional
        The parameters the gap workflow fits when it tries the effect (default: all).
    unsupported : mapping
        Model -> why the effect does not apply there (the warning's text).
    """

    name: str
    meaning: str
    params: tuple[Param, ...] = ()
    off_means: str = ""
    models: tuple[str, ...] = MODELS
    hooks: Mapping[str, Callable] = field(default_factory=dict)
    fitted: tuple[str, ...] | None = None
    unsupported: Mapping[str, str] = field(default_factory=dict)

    def param(self, name: str) -> Param:
        """The parameter called ``name``.

        Parameters
        ----------
        name : str
            A parameter name of this effect.

        Returns
        -------
        Param

        Raises
        ------
        KeyError
            The effect has no such parameter.
        """
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def fitted_params(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params) if self.fitted is None else self.fitted

    def problems(self) -> list[str]:
        """What makes this effect unusable (empty when it is sound)."""
        out = []
        if not self.name.isidentifier():
            out.append(f"name {self.name!r} is not an identifier")
        for p in self.params:
            if not isinstance(p, Param):
                out.append(f"parameter {p!r} is not a wetclutch.simulate.thermal.effects.Param")
                continue
            if not p.units:
                out.append(f"parameter {p.name!r} has no units")
            if p.lower is None or p.upper is None or not (
                    math.isfinite(p.lower) and math.isfinite(p.upper) and p.lower <= p.upper):
                out.append(f"parameter {p.name!r} has no finite bounds lower <= upper")
            elif p.default is not None and not p.lower <= p.default <= p.upper:
                out.append(f"parameter {p.name!r}: default {p.default!r} is outside its bounds")
        out += [f"unknown hook {h!r} (hooks: {', '.join(HOOKS)})"
                for h in self.hooks if h not in HOOKS]
        out += [f"hook {h!r} is not callable" for h, f in self.hooks.items() if not callable(f)]
        out += [f"unknown model {m!r} (models: {', '.join(MODELS)})"
                for m in self.models if m not in MODELS]
        out += [f"says it supports the {m} model, which has no hook {h!r}"
                for m in self.models if m in MODEL_HOOKS
                for h in self.hooks if h in HOOKS and h not in MODEL_HOOKS[m]]
        names = {p.name for p in self.params if isinstance(p, Param)}
        out += [f"fitted parameter {f!r} is not declared" for f in self.fitted_params
                if f not in names]
        return out
