r"""The time-stepping core shared by the thermal models, and the effects' entry into them.

A thermal model (paper A's axisymmetric one, paper E's sector) supplies its grid,
its operator and its interface: the interface elements (radius, contact area), how one time step
is solved, the surface temperatures and the thermocouple node. This module does the rest, the
same for every model:

* the time grid (steps of about ``cfg.dt`` that end on the duty's end);
* BDF2 (the first step backward Euler), with every nonlinear term (friction, viscosity, the
  effects' inputs) at the linearly extrapolated interface temperatures, so the scheme stays second
  order in time without iteration;
* the effects, through their hooks (``wetclutch.simulate.thermal.effects``): the friction
  temperature and modifiers, the film's load sharing and shear, the interface oil flow, boundary
  conditions and heat, the sump's own ODE and the sensor on the thermocouple;
* the output series, the energy ledger (generated = absorbed + oil + boundary, each from its own
  flux; the sump's stored heat beside it), field capture and progress.

``interfaces = N`` is N identical copies of one interface (each with the sump volume the sump
effect states): the torques and energies are N times one interface's, the temperatures one
interface's. A model that resolves its interfaces (the optional attributes
``model.interfaces`` > 1, default 1, and ``model.stacked``, default False: the pack of
``wetclutch.simulate.thermal``) is not multiplied; its load reports the torque,
force and oil flow of each interface, and the result holds them per interface
(``Result.per_interface``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wetclutch.simulate._clutch import ClutchConfig, Fluid
from wetclutch.simulate._duty import DutyCycle
from wetclutch.simulate._friction import as_friction
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.thermal.effects import HOOKS, Film, effect_parameters, get
from wetclutch.simulate.thermal.effects._registry import SOURCES
from wetclutch.wcdata import InputError

MuFunc = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
SERIES = ("torque", "torque_boundary", "torque_hydrodynamic", "torque_effects", "temperature",
          "temperature_node",
          "interface_temperature_max", "interface_temperature_mean", "sump_temperature",
          "energy_generated", "energy_absorbed", "energy_oil", "energy_boundary", "energy_sump",
          "cooling_flow", "friction_mean", "separation", "film_load", "film_thickness")
# series whose first value is the first step's (a rate, not a state)
RATES = ("torque", "torque_boundary", "torque_hydrodynamic", "torque_effects", "cooling_flow",
         "friction_mean",
         "separation", "film_load", "film_thickness")
# NaN unless a film (or a torque hook) fills them
FILM_SERIES = ("separation", "film_load", "film_thickness", "torque_effects")
# (time, interface) series of a model that resolves its interfaces
PER_INTERFACE = ("interface_temperature_max", "interface_torque", "interface_force",
                 "interface_energy_generated")


@dataclass
class Context:
    """What the effects see of a simulation (fixed for the run).

    Parameters
    ----------
    model : str
        Name of the thermal model: ``"axisym"`` or ``"sector3d"``.
    cfg : wetclutch.simulate.ClutchConfig
        The clutch configuration.
    duty : wetclutch.simulate.DutyCycle
        The duty cycle being simulated.
    friction : callable
        The boundary friction ``mu(v, T, p)`` [1] at sliding speed [m s-1], temperature
        [degC] and contact pressure [Pa] (a :class:`wetclutch.simulate.Friction` or a
        plain function).
    flow_factors : wetclutch.simulate.film.FlowFactors or None
        The lining's flow factors, when given.
    contact_area : float
        Area the axial force presses on [m2] (the net contact area of one interface).
    step : Step or None
        The step being taken, set by the core before each step's hooks run (the ``sensor``
        hook, which has no step argument, reads its drivers here); None before the first.
    """

    model: str
    cfg: ClutchConfig
    duty: DutyCycle
    friction: MuFunc
    flow_factors: FlowFactors | None
    contact_area: float          # area the axial force presses on [m2]
    step: Step | None = None

    @property
    def fluid(self) -> Fluid:
        return self.cfg.fluid

    @property
    def start_temperature(self) -> float:
        return self.duty.start_temperature

    @property
    def oil_density(self) -> float:
        """Oil density at the start temperature [kg m-3]."""
        return self.cfg.fluid.density(self.duty.start_temperature)


@dataclass
class Step:
    """One time step as the effects see it; arrays are per interface element.

    Parameters
    ----------
    index : int
        Number of the step, 1 for the first.
    t : float
        Time at the end of the step [s].
    dt : float
        Length of the step [s].
    slip : float
        Slip speed of the lining against the separator [rad s-1].
    force : float
        Axial force [N].
    separator_speed : float
        Absolute speed of the separator [rad s-1].
    radius : numpy.ndarray
        Radius of each interface element [m].
    area : numpy.ndarray
        Contact area of each interface element [m2].
    weights : numpy.ndarray
        Each element's share of the total contact area [1].
    interface_temperature : numpy.ndarray
        Contact temperature [degC], linearly extrapolated to the end of the step.
    film_temperature : numpy.ndarray
        Film temperature [degC], extrapolated alike (the contact temperature in a model
        without a film energy equation).
    pressure : float
        Contact pressure [Pa]: the axial force less the film's load, over the contact area;
        NaN until the film's load is known (so NaN in the ``film`` hook).
    rim_temperature : float
        Reference temperature of the outer rim [degC]: the sump's, or the start temperature
        without a sump.
    sliding_distance : float
        Distance slid at the area-weighted mean radius from the start to the end of the step
        [m].
    energy : float
        Heat generated on this interface from the start to the start of the step [J].
    temperature_rate : float
        Rate of change of the area-weighted mean contact temperature over the previous step
        [K s-1] (0 in the first step).
    interface_rate : numpy.ndarray or None
        Rate of change of each element's contact temperature over the previous step
        [K s-1].
    dt_prev : float or None
        Length of the previous step [s] where it differs (a load that chooses its own steps,
        ``wetclutch.simulate.engagement``); None: ``dt``.
    """

    index: int                   # 1 for the first step
    t: float
    dt: float
    slip: float                  # rad s-1
    force: float                 # N
    separator_speed: float       # rad s-1, absolute
    radius: np.ndarray           # m
    area: np.ndarray             # contact area [m2]
    weights: np.ndarray          # area / total area
    interface_temperature: np.ndarray   # extrapolated contact temperature [degC]
    film_temperature: np.ndarray        # extrapolated film temperature [degC]
    pressure: float = np.nan     # contact pressure [Pa], once the film's load is known
    rim_temperature: float = np.nan   # reference temperature of the outer rim [degC]
    sliding_distance: float = 0.0      # m, at the mean radius
    energy: float = 0.0                # J generated before this step
    temperature_rate: float = 0.0      # K s-1 of the mean contact temperature
    interface_rate: np.ndarray | None = None   # K s-1 of each element
    dt_prev: float | None = None       # s, the previous step's length; None: dt

    @property
    def ratio(self) -> float:
        """This step's length over the previous one's [1] (1 on the core's equal steps)."""
        return self.dt / self.dt_prev if self.dt_prev else 1.0

    @property
    def v(self) -> np.ndarray:
        """Sliding speed [m s-1]."""
        return self.radius * self.slip

    @property
    def interface_temperature_mean(self) -> float:
        return float(self.weights @ self.interface_temperature)


def _guarded(name: str, source: str, hook: str, func: Callable) -> Callable:
    """A plugin's hook whose failures are input errors naming the plugin (not our bugs)."""
    def call(*args):
        try:
            return func(*args)
        except InputError:
            raise
        except Exception as err:
            raise InputError(f"effect plugin {name!r} (from {source}): its {hook!r} hook "
                             f"failed: {type(err).__name__}: {err}") from err
    return call


def _resolved(name: str, effect, params, *, checked: bool) -> dict:
    """What a ``setup`` hook returned; a plugin's must be its parameters, within their bounds."""
    if not checked:
        return params
    if not isinstance(params, Mapping) or set(params) != {p.name for p in effect.params}:
        raise InputError(f"effect plugin {name!r}: its 'setup' hook must return the effect's "
                         f"parameters ({', '.join(p.name for p in effect.params) or 'none'}), "
                         f"returned {params!r}")
    return effect_parameters(name, params)


class ActiveEffects:
    """The configuration's effects resolved for one simulation, grouped by hook.

    Each effect's ``setup`` hook runs once here; an effect that does not support the model is
    kept with a warning and its parameters, and not called.

    Parameters
    ----------
    ctx : Context
        The simulation the effects act in; its ``cfg.effects`` are the effects.
    model_hooks : frozenset of str
        The hooks the thermal model calls
        (``wetclutch.simulate.thermal.effects._base.MODEL_HOOKS``).

    Raises
    ------
    InputError
        An effect that supports the model but needs a hook the model does not call, two
        effects supplying the ``film``, ``axial_faces``, ``reservoir`` or
        ``interface_contact`` hook, or a plugin's
        ``setup`` hook that fails or returns other parameters.
    """

    def __init__(self, ctx: Context, model_hooks: frozenset[str]):
        self.ctx = ctx
        self.params: dict[str, dict] = {}
        self.warnings: list[str] = []
        self._hooks: dict[str, list] = {h: [] for h in HOOKS}
        for name, params in ctx.cfg.effects.items():
            effect = get(name)
            if ctx.model not in effect.models:
                self.warnings.append(effect.unsupported.get(ctx.model, (
                    f"{name} is not used by the {ctx.model} model (it supports "
                    f"{', '.join(effect.models)})")))
                self.params[name] = dict(params)
                continue
            missing = sorted(set(effect.hooks) - model_hooks)
            if missing:
                raise InputError(f"effect {name!r} says it supports the {ctx.model} model, "
                                 f"which has no hook {', '.join(missing)}")
            hooks = effect.hooks if SOURCES[name] == "builtin" else {
                hook: _guarded(name, SOURCES[name], hook, func)
                for hook, func in effect.hooks.items()}
            if "setup" in hooks:
                params = _resolved(name, effect, hooks["setup"](dict(params), ctx),
                                   checked=SOURCES[name] != "builtin")
            self.params[name] = params
            for hook, func in hooks.items():
                self._hooks[hook].append((name, func, params))
        for hook in ("film", "axial_faces", "reservoir", "interface_contact"):
            if len(self._hooks[hook]) > 1:
                names = " and ".join(n for n, _, _ in self._hooks[hook])
                raise InputError(f"effects {names} both supply the {hook!r} hook; use one")

    def has(self, hook: str) -> bool:
        """Whether any of the effects supplies ``hook``.

        Parameters
        ----------
        hook : str
            A hook name (``wetclutch.simulate.thermal.effects.HOOKS``).

        Returns
        -------
        bool
        """
        return bool(self._hooks[hook])

    def _one(self, hook: str, *args):
        _, func, params = self._hooks[hook][0]
        return func(params, self.ctx, *args)

    def friction_temperature(self, local: np.ndarray) -> np.ndarray:
        """The temperatures [degC] the fitted friction is evaluated at.

        Parameters
        ----------
        local : numpy.ndarray
            The (extrapolated) contact temperature of each interface element [degC].

        Returns
        -------
        numpy.ndarray
            ``local`` passed through every ``friction_temperature`` hook in turn; without
            such a hook the start temperature on every element.
        """
        if not self._hooks["friction_temperature"]:
            return np.full(local.shape, self.ctx.start_temperature)
        T = local
        for _, func, params in self._hooks["friction_temperature"]:
            T = func(params, self.ctx, T)
        return T

    def friction(self, step: Step, mu: np.ndarray) -> np.ndarray:
        """The boundary friction coefficient after every ``friction`` hook in turn.

        Parameters
        ----------
        step : Step
            The step being taken (with its contact pressure).
        mu : numpy.ndarray
            The fitted friction coefficient of each interface element [1].

        Returns
        -------
        numpy.ndarray
            The modified friction coefficient [1] (``mu`` itself without such a hook).
        """
        for _, func, params in self._hooks["friction"]:
            mu = func(params, self.ctx, step, mu)
        return mu

    def film(self, step: Step) -> Film | None:
        """The lubricant film of the ``film`` hook on the contact lands.

        Parameters
        ----------
        step : Step
            The step being taken (its contact pressure is not known yet).

        Returns
        -------
        wetclutch.simulate.thermal.effects.Film or None
            Film shear, load and thickness; None without a ``film`` hook.
        """
        return self._one("film", step) if self.has("film") else None

    def _summed(self, hook: str, step: Step) -> np.ndarray | None:
        if not self._hooks[hook]:
            return None
        total = np.zeros(step.radius.shape)
        for name, func, params in self._hooks[hook]:
            try:
                total = total + np.broadcast_to(np.asarray(func(params, self.ctx, step),
                                                           dtype=float), total.shape)
            except (TypeError, ValueError) as err:
                raise InputError(f"effect {name!r}: its {hook!r} hook must return a value per "
                                 f"interface element ({total.size}): {err}") from None
        return total

    def shear(self, step: Step) -> np.ndarray | None:
        """Shear stress [Pa] of the effects' ``torque`` hooks on every interface element.

        Parameters
        ----------
        step : Step
            The step being taken.

        Returns
        -------
        numpy.ndarray or None
            The hooks' shear stresses summed [Pa]; None without a ``torque`` hook.

        Raises
        ------
        InputError
            A hook whose value does not broadcast to the interface elements.
        """
        return self._summed("torque", step)

    def interface_heat(self, step: Step) -> np.ndarray | None:
        """Heat [W] the ``interface_heat`` hooks add at every interface element.

        Parameters
        ----------
        step : Step
            The step being taken.

        Returns
        -------
        numpy.ndarray or None
            The hooks' heat summed [W] (negative: removed); None without such a hook.

        Raises
        ------
        InputError
            A hook whose value does not broadcast to the interface elements.
        """
        return self._summed("interface_heat", step)

    def heat_split(self, step: Step) -> np.ndarray | None:
        """Share [1] of every interface element's heat the ``heat_split`` hooks move from the
        separator's side to the lining's.

        Parameters
        ----------
        step : Step
            The step being taken.

        Returns
        -------
        numpy.ndarray or None
            The hooks' shares summed [1]; None without such a hook.

        Raises
        ------
        InputError
            A hook whose value does not broadcast to the interface elements.
        """
        return self._summed("heat_split", step)

    def interface_contact(self) -> float | None:
        """Contact conductance [W m-2 K-1] between the separator's and the lining's surfaces,
        of the ``interface_contact`` hook; None: the surfaces touch (one temperature).

        Returns
        -------
        float or None

        Raises
        ------
        InputError
            A hook's value that is not positive and finite.
        """
        if not self.has("interface_contact"):
            return None
        h_c = float(self._one("interface_contact"))
        if not (np.isfinite(h_c) and h_c > 0):   # a plugin's value: 1 / h_c is a resistance
            raise InputError(f"the interface_contact hook gave h_c = {h_c!r} W m-2 K-1: a "
                             "contact conductance must be positive and finite")
        return h_c

    def interface_flow(self, step: Step) -> float | None:
        """Oil flow [m3 s-1] radially through the interface, of the ``interface_flow`` hooks.

        Parameters
        ----------
        step : Step
            The step being taken.

        Returns
        -------
        float or None
            The hooks' flows summed [m3 s-1]; None without such a hook.
        """
        if not self.has("interface_flow"):
            return None
        return float(sum(func(params, self.ctx, step)
                         for _, func, params in self._hooks["interface_flow"]))

    def axial_faces(self) -> tuple[float, float]:
        """(alpha [W m-2 K-1], T_ref [degC]) of the outer axial faces (0: insulated)."""
        if not self.has("axial_faces"):
            return 0.0, self.ctx.start_temperature
        return self._one("axial_faces")

    def boundary_heat(self, step: Step) -> dict[str, float]:
        """Heat [W] leaving the discs of one interface through each boundary.

        Parameters
        ----------
        step : Step
            The step being taken.

        Returns
        -------
        dict of str to float
            ``"faces"``, ``"r_in"``, ``"r_out"`` -> the ``boundary_heat`` hooks' heat summed
            [W]; empty without such a hook.

        Raises
        ------
        InputError
            A hook that names another boundary.
        """
        out: dict[str, float] = {}
        for name, func, params in self._hooks["boundary_heat"]:
            for where, watts in func(params, self.ctx, step).items():
                if where not in ("faces", "r_in", "r_out"):
                    raise InputError(f"effect {name!r}: boundary_heat returned {where!r}; "
                                     "boundaries: faces, r_in, r_out")
                out[where] = out.get(where, 0.0) + float(watts)
        return out

    def reservoir(self) -> float | None:
        """Heat capacity [J K-1] of the oil sump of the ``reservoir`` hook.

        Returns
        -------
        float or None
            The sump's heat capacity per interface [J K-1]; None without a sump (the outer
            rim's reference stays at the start temperature).
        """
        return self._one("reservoir") if self.has("reservoir") else None

    def sensor(self, previous: float, value: float, dt: float) -> float:
        """The thermocouple's reading after every ``sensor`` hook in turn.

        Parameters
        ----------
        previous : float
            The reading at the end of the previous step [degC].
        value : float
            The temperature at the thermocouple node at the end of this step [degC].
        dt : float
            Length of the step [s].

        Returns
        -------
        float
            The new reading [degC] (``value`` itself without a ``sensor`` hook).
        """
        for _, func, params in self._hooks["sensor"]:
            value = func(params, self.ctx, previous, value, dt)
        return value


@dataclass
class Result:
    """Time series of a simulation (arrays over ``time``), optional temperature fields and the
    effects with their resolved parameters.

    Parameters
    ----------
    time : numpy.ndarray
        Step times [s], from the duty's first time.
    series : dict of str to numpy.ndarray
        The output series on ``time``: torques [N m], temperatures [degC], cumulative
        energies [J] (one interface times ``interfaces``), ``cooling_flow`` [m3 s-1],
        ``friction_mean`` [1], ``separation`` and ``film_thickness`` [m], ``film_load`` [N],
        ``slip_speed`` [rad s-1], ``axial_force`` [N] and the model's extra series.
    fields : dict of float to numpy.ndarray
        Temperature fields [degC] on the model's (z, r) grid at the requested field times
        [s].
    grid : wetclutch.simulate.thermal._axisym.Grid
        The r-z grid the fields are on.
    dt : float
        Time step [s].
    steps : int
        Number of steps.
    warnings : list of str
        The effects' and the friction's warnings.
    effects : dict of str to dict
        The effects with their resolved parameters (unsupported ones included).
    per_interface : dict of str to numpy.ndarray
        Of a model that resolves its interfaces (a pack), (time, interface) arrays:
        ``interface_temperature_max`` [degC], ``interface_torque`` [N m],
        ``interface_force`` [N] and ``interface_energy_generated`` [J]; empty otherwise.
    extrapolation : list of dict
        How far the friction was evaluated beyond its fitted ranges
        (:attr:`wetclutch.simulate.Friction.extrapolation`); empty within them.
    """

    time: np.ndarray
    series: dict[str, np.ndarray]
    fields: dict[float, np.ndarray]
    grid: Any
    dt: float
    steps: int
    warnings: list[str]
    effects: dict[str, dict] = field(default_factory=dict)
    per_interface: dict[str, np.ndarray] = field(default_factory=dict)
    extrapolation: list[dict] = field(default_factory=list)


@dataclass
class Advance:
    """What a model's step returns: the new temperatures, the heat the oil carried out of the
    discs [W], the temperatures the boundary fluxes are taken at (None: the new ones) and the
    oil flow [m3 s-1].

    Parameters
    ----------
    T : numpy.ndarray
        Temperatures of every unknown at the end of the step [degC].
    oil_power : float
        Heat the oil carried out of the model's domain during the step [W] (one sector of
        the sector model: the core scales it by the model's ``copies``).
    T_flux : numpy.ndarray or None
        Temperatures the boundary fluxes of the step are taken at [degC]; None: ``T``.
    oil_flow : float
        Oil flow through the model's domain [m3 s-1] (scaled alike).
    """

    T: np.ndarray
    oil_power: float
    T_flux: np.ndarray | None
    oil_flow: float


@dataclass
class StepLoad:
    """What one step puts into the discs: the heat per interface element and the torques of one
    interface (a ``load`` of :func:`wetclutch.simulate.thermal.simulate` returns it).

    Parameters
    ----------
    heat_b : numpy.ndarray
        Heat at the interface of each element [W]: boundary friction, the effects' shear and
        their interface heat.
    heat_f : numpy.ndarray
        Heat of the film's shear in each element [W].
    torque_boundary : float
        Boundary-friction torque of one interface [N m] (Eq. E.36).
    torque_film : float
        Film torque of one interface [N m] (Eq. E.35).
    torque_effects : float or None
        Torque of the effects' ``torque`` hooks [N m]; None without such a hook.
    friction_mean : float
        Area mean of the boundary friction coefficient [1].
    film : wetclutch.simulate.thermal.effects.Film or None
        The film, for the model's step and the film series.
    last : bool
        End the run after this step (an engagement after its lock-up).
    interface_torque : numpy.ndarray or None
        Torque of each interface the model resolves [N m] (a pack); None: one interface.
    interface_force : numpy.ndarray or None
        Axial force on each interface [N] (a pack).
    oil_flow : numpy.ndarray or None
        Oil flow through each interface [m3 s-1] (a pack's interface flow, one per
        interface); None: the ``interface_flow`` hooks at the whole step.
    heat_shift : numpy.ndarray or None
        Heat of each element [W] moved from the separator's side to the lining's (the
        ``heat_split`` hooks' share of ``heat_b + heat_f``); None without such a hook.
    """

    heat_b: np.ndarray
    heat_f: np.ndarray
    torque_boundary: float
    torque_film: float
    torque_effects: float | None
    friction_mean: float
    film: Film | None = None
    last: bool = False
    interface_torque: np.ndarray | None = None
    interface_force: np.ndarray | None = None
    oil_flow: np.ndarray | None = None
    heat_shift: np.ndarray | None = None

    @property
    def torque(self) -> float:
        """Boundary, film and effects' torque [N m]."""
        return self.torque_boundary + self.torque_film + (self.torque_effects or 0.0)


def interface_load(eff: ActiveEffects, mu: MuFunc, st: Step, area: np.ndarray,
                   contact_area: float) -> StepLoad:
    """One interface's load in a step: boundary friction at the step's slip and contact
    pressure after the film's share, the film's shear and the effects' shear and interface heat,
    all at the end of the step, and the heat the ``heat_split`` hooks move across the
    contact. It sets the step's contact ``pressure``.

    Parameters
    ----------
    eff : ActiveEffects
        The simulation's effects.
    mu : callable
        Boundary friction ``mu(v, T, p)`` [1].
    st : Step
        The step, its arrays and force those of the interface.
    area : numpy.ndarray
        Contact area of each element [m2].
    contact_area : float
        Area the step's force presses on [m2].

    Returns
    -------
    StepLoad
    """
    film = eff.film(st)
    st.pressure = (max(st.force - film.load, 0.0) if film else st.force) / contact_area
    v = st.v
    r_area = st.radius * area
    mu_e = np.asarray(mu(v, eff.friction_temperature(st.interface_temperature),
                         np.full(v.size, st.pressure)), dtype=float)
    mu_e = eff.friction(st, mu_e)
    heat_b = mu_e * st.pressure * v * area            # W per element
    shear = eff.shear(st)
    if shear is not None:
        heat_b = heat_b + shear * v * area
    extra_source = eff.interface_heat(st)
    if extra_source is not None:
        heat_b = heat_b + extra_source
    heat_f = film.shear * v * area if film else np.zeros(v.size)
    split = eff.heat_split(st)
    return StepLoad(heat_b, heat_f, float(mu_e @ r_area) * st.pressure,
                    float(film.shear @ r_area) if film else 0.0,
                    None if shear is None else float(shear @ r_area),
                    float(st.weights @ mu_e), film,
                    heat_shift=None if split is None else split * (heat_b + heat_f))


def duty_load(eff: ActiveEffects, mu: MuFunc, model) -> Callable[[Step], StepLoad]:
    """The load of a prescribed duty on one interface
    (:func:`wetclutch.simulate.thermal._core.interface_load`).

    Parameters
    ----------
    eff : ActiveEffects
        The simulation's effects.
    mu : callable
        Boundary friction ``mu(v, T, p)`` [1].
    model : object
        The thermal model (its interface ``radius``, ``area`` and ``contact_area``).

    Returns
    -------
    callable
        ``load(step) -> StepLoad``; it sets the step's contact ``pressure``.
    """
    return lambda st: interface_load(eff, mu, st, model.area, model.contact_area)


# BDF2's coefficient of C / dt on equal steps (bdf2's (1 + 2 w) / (1 + w) at w = 1)
BDF2_COEF = 1.5


def bdf2(C: np.ndarray, T: np.ndarray, T_prev: np.ndarray, dt: float, first: bool,
         ratio: float = 1.0) -> tuple[float, np.ndarray]:
    """BDF2's diagonal coefficient of C/dt and its history term (backward Euler when
    ``first``), on equal steps or, with ``ratio``, variable ones.

    The step solves ``(coef C / dt + K) T_new = hist + sources``.

    Parameters
    ----------
    C : numpy.ndarray
        Heat capacity of each unknown [J K-1].
    T : numpy.ndarray
        Temperatures at the start of the step [degC].
    T_prev : numpy.ndarray
        Temperatures one step earlier [degC] (unused when ``first``).
    dt : float
        Time step [s].
    first : bool
        The first step, taken by backward Euler.
    ratio : float
        This step over the previous one, w = dt / dt_prev [1]; 1: equal steps.

    Returns
    -------
    coef : float
        ``(1 + 2 w) / (1 + w)`` (BDF2, 1.5 on equal steps) or 1 (backward Euler).
    hist : numpy.ndarray
        ``C ((1 + w) T - w^2 / (1 + w) T_prev) / dt`` (``C (2 T - T_prev / 2) / dt`` on
        equal steps) or ``C T / dt`` [W].
    """
    if first:
        return 1.0, C * T / dt
    w = ratio
    return (1 + 2 * w) / (1 + w), C * ((1 + w) * T - w * w / (1 + w) * T_prev) / dt


def time_grid(duty: DutyCycle, step: float) -> tuple[np.ndarray, float]:
    """Times of the steps (the duty's span in equal steps of at most about ``step``).

    Parameters
    ----------
    duty : wetclutch.simulate.DutyCycle
        The duty cycle whose span is divided.
    step : float
        The step wanted [s].

    Returns
    -------
    times : numpy.ndarray
        The step times [s], from the duty's first time to its last.
    step : float
        The equal step [s]: the duration over a whole number of steps.
    """
    nsteps = max(int(np.ceil(duty.duration / step - 1e-9)), 1)
    step = duty.duration / nsteps
    return duty.time[0] + step * np.arange(nsteps + 1), step


@dataclass
class _Run:
    """One run of :func:`simulate`: its time grid and what stays fixed over it, the series and
    fields it fills, and what each step hands the next (the temperatures after the step and
    before it, since BDF2 and the extrapolation need both, the sump, the sensor's reading and
    the energy sums of one modelled interface)."""

    model: Any
    cfg: ClutchConfig
    eff: ActiveEffects
    step_load: Callable[[Step], StepLoad]
    implicit: bool
    times: np.ndarray
    nsteps: int
    dt: float
    slip_t: np.ndarray
    force_t: np.ndarray
    separator_t: np.ndarray
    slid: np.ndarray
    weights: np.ndarray
    T0: float
    t_amb: float
    capacity: float | None
    resolved: int
    scale: float
    C_T0: float
    out: dict[str, np.ndarray]
    per: dict[str, np.ndarray]
    fields: dict[float, np.ndarray]
    extra_fields: dict[float, np.ndarray]
    wanted: list[float]
    T: np.ndarray
    T_prev: np.ndarray
    contact: np.ndarray
    contact_prev: np.ndarray
    film_T: np.ndarray
    film_T_prev: np.ndarray
    T_sump: float
    T_sump_prev: float
    reading: float
    e_gen_k: np.ndarray
    e_gen: float = 0.0
    e_oil: float = 0.0
    e_bnd: float = 0.0


def _series(model, nsteps: int, resolved: int, stacked: bool, T0: float
            ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The series of a run of ``nsteps`` and, of a model that resolves its interfaces, the
    per-interface ones, each state's at the start temperature ``T0``."""
    names = SERIES + tuple(model.extra_series)
    out = {k: np.zeros(nsteps + 1) for k in names}
    for key in FILM_SERIES:
        out[key][:] = np.nan
    per = {key: np.zeros((nsteps + 1, resolved)) for key in PER_INTERFACE} if stacked else {}
    if per:
        per["interface_temperature_max"][0] = T0
    for key in ("temperature", "temperature_node", "interface_temperature_max",
                "interface_temperature_mean", "sump_temperature", *model.extra_series):
        out[key][0] = T0
    out["slip_speed"] = np.zeros(nsteps + 1)
    return out, per


def _start(model, cfg: ClutchConfig, duty: DutyCycle, eff: ActiveEffects, mu: MuFunc,
           load: Callable[..., Callable[[Step], StepLoad]],
           field_times: tuple[float, ...]) -> _Run:
    """The run of ``duty`` on ``model`` at its start: every temperature the duty's start
    temperature, the fields wanted at the first time kept."""
    implicit = model.implicit
    T0 = duty.start_temperature
    times, dt = time_grid(duty, model.time_step())
    nsteps = times.size - 1
    slip_t, force_t = duty.at(times)
    separator_t = duty.separator_at(times)
    alpha_z, t_amb = eff.axial_faces()
    # optional: a model written before packs resolves one interface and has neither
    resolved, stacked = getattr(model, "interfaces", 1), getattr(model, "stacked", False)
    capacity = eff.reservoir()
    if capacity is not None:   # the sump holds one interface's volume per modelled interface
        capacity *= resolved
    scale = model.copies * cfg.interfaces / resolved
    n_el = model.radius.size

    T = np.full(model.n, T0)
    T_prev = T.copy()
    contact = contact_prev = np.full(n_el, T0)
    film_T = film_T_prev = contact.copy()
    out, per = _series(model, nsteps, resolved, stacked, T0)
    e_gen_k = np.zeros(resolved)
    fields: dict[float, np.ndarray] = {}
    extra_fields: dict[float, np.ndarray] = {}
    wanted = sorted(field_times)
    while wanted and wanted[0] <= times[0] + 1e-9:
        wanted.pop(0)
        fields[float(times[0])], extra_fields[float(times[0])] = model.capture(T)
    weights = model.area / model.area.sum()
    step_load = load(eff, mu, model)
    C_T0 = float(model.C.sum()) * T0
    slid = float(weights @ model.radius) * np.concatenate(
        ([0.0], np.cumsum(0.5 * (slip_t[1:] + slip_t[:-1]) * np.diff(times))))
    return _Run(model=model, cfg=cfg, eff=eff, step_load=step_load, implicit=implicit,
                times=times, nsteps=nsteps, dt=dt, slip_t=slip_t, force_t=force_t,
                separator_t=separator_t, slid=slid, weights=weights, T0=T0, t_amb=t_amb,
                capacity=capacity, resolved=resolved, scale=scale, C_T0=C_T0,
                out=out, per=per, fields=fields, extra_fields=extra_fields, wanted=wanted,
                T=T, T_prev=T_prev, contact=contact, contact_prev=contact_prev, film_T=film_T,
                film_T_prev=film_T_prev, T_sump=T0, T_sump_prev=T0, reading=T0,
                e_gen_k=e_gen_k)


def _step(run: _Run, s: int) -> Step:
    """Step ``s`` of the run, its nonlinear terms at the interface temperatures extrapolated
    from the last two steps (the last ones on the first step and in an explicit model)."""
    model, contact, contact_prev = run.model, run.contact, run.contact_prev
    extrapolate = run.implicit and s > 1
    contact_est = 2 * contact - contact_prev if extrapolate else contact
    if run.film_T is not contact:   # a model whose film has temperatures of its own
        film_est = 2 * run.film_T - run.film_T_prev if extrapolate else run.film_T
    else:
        film_est = contact_est
    rim = 2 * run.T_sump - run.T_sump_prev if extrapolate else run.T_sump
    return Step(s, float(run.times[s]), run.dt, float(run.slip_t[s]), float(run.force_t[s]),
                float(run.separator_t[s]), model.radius, model.area, run.weights, contact_est,
                film_est, rim_temperature=rim, sliding_distance=float(run.slid[s]),
                energy=run.e_gen * model.copies,
                temperature_rate=float(run.weights @ (contact - contact_prev)) / run.dt,
                interface_rate=(contact - contact_prev) / run.dt)


def boundary_source(model, eff: ActiveEffects, st: Step, T_ref: np.ndarray
                    ) -> tuple[np.ndarray, dict[str, float]]:
    """The boundaries' source in each unknown of ``model`` in step ``st``.

    Parameters
    ----------
    model : object
        The thermal model (its ``boundary_G``, ``boundary_share`` and ``copies``).
    eff : ActiveEffects
        The simulation's effects (their ``boundary_heat`` hooks).
    st : Step
        The step being taken.
    T_ref : numpy.ndarray
        Reference temperatures [degC] of the four boundaries: separator face, core face,
        inner rim, outer rim.

    Returns
    -------
    source : numpy.ndarray
        ``T_ref @ boundary_G`` less the ``boundary_heat`` hooks' heat spread over each
        boundary's cells [W].
    extra_heat : dict of str to float
        The hooks' heat leaving one interface's discs through each boundary [W]
        (:meth:`ActiveEffects.boundary_heat`).
    """
    extra_heat = eff.boundary_heat(st)
    sinks = 0.0
    for where, watts in extra_heat.items():
        sinks = sinks + watts / model.copies * model.boundary_share[where]
    return T_ref @ model.boundary_G - sinks, extra_heat


def _advance(run: _Run, st: Step, ld: StepLoad) -> tuple[Advance, np.ndarray, float]:
    """Take step ``st`` under its load ``ld``: the temperatures, the energy sums, the sump and
    the sensor's reading move on; returns the model's advance, the surface temperatures and
    the thermocouple node's."""
    model, eff, dt = run.model, run.eff, run.dt
    heat_b, heat_f, film = ld.heat_b, ld.heat_f, ld.film
    T_ref = np.array([run.t_amb, run.t_amb, run.T0, st.rim_temperature])
    source, extra_heat = boundary_source(model, eff, st, T_ref)
    if ld.heat_shift is not None:
        source = source + model.shift_source(ld.heat_shift)
    q_oil = ld.oil_flow if ld.oil_flow is not None else eff.interface_flow(st)
    adv = model.advance(run.T, run.T_prev, st, heat_b, heat_f, film, q_oil, source)
    run.T_prev, run.T = run.T, adv.T
    T = run.T
    surface = model.surface(T, heat_b, heat_f)
    run.contact_prev, run.contact = run.contact, model.contact_temperature(T, surface)
    run.film_T_prev, run.film_T = run.film_T, model.film_temperature(T, surface)
    flux = model.boundary_G @ (T if adv.T_flux is None else adv.T_flux) \
        - model.boundary_G.sum(axis=1) * T_ref          # W through each boundary
    run.e_gen += float(heat_b.sum() + heat_f.sum()) * dt
    run.e_oil += adv.oil_power * dt
    run.e_bnd += (float(flux.sum()) + sum(extra_heat.values()) / model.copies) * dt
    if run.capacity is not None:   # one interface's discs warm the sump (see the docstring)
        to_sump = adv.oil_power + float(flux[3]) + extra_heat.get("r_out", 0.0) \
            / model.copies
        # the sump's ODE by the solids' scheme (BDF2 after a first Euler step), so that its
        # temperature, and the rim's taken from it, stay second order
        coef, hist = bdf2(1.0, run.T_sump, run.T_sump_prev, dt,
                          st.index == 1 or not run.implicit, st.ratio)
        run.T_sump_prev, run.T_sump = run.T_sump, float(
            (hist + to_sump * model.copies / run.capacity) * dt / coef)
    # the thermocouple sits in the separator: its profile ends at the separator's own surface,
    # which differs from the contact's where the two sides have temperatures of their own
    two_sided = ld.heat_shift is not None or eff.has("interface_contact")
    node = model.node(T, model.separator_surface(T, surface, ld.heat_shift) if two_sided
                      else surface)
    run.reading = eff.sensor(run.reading, node, dt)
    return adv, surface, node


def _record(run: _Run, s: int, st: Step, ld: StepLoad, adv: Advance, surface: np.ndarray,
            node: float) -> None:
    """Step ``s``'s values in the series; torques and energies those of the whole clutch,
    ``scale`` times the modelled interfaces'."""
    out, model, scale, film = run.out, run.model, run.scale, ld.film
    out["torque_boundary"][s] = scale * ld.torque_boundary
    out["torque_hydrodynamic"][s] = scale * ld.torque_film
    if ld.torque_effects is not None:
        out["torque_effects"][s] = scale * ld.torque_effects
    out["torque"][s] = scale * (ld.torque_boundary + ld.torque_film
                                + (ld.torque_effects or 0.0))
    out["slip_speed"][s] = st.slip
    out["temperature"][s] = run.reading
    out["temperature_node"][s] = node
    out["sump_temperature"][s] = run.T_sump
    out["energy_generated"][s] = scale * run.e_gen
    out["energy_absorbed"][s] = scale * float(model.C @ run.T - run.C_T0)
    out["energy_oil"][s] = scale * run.e_oil
    out["energy_boundary"][s] = scale * run.e_bnd
    out["energy_sump"][s] = run.cfg.interfaces / run.resolved * (run.T_sump - run.T0) \
        * (run.capacity or 0.0)
    out["cooling_flow"][s] = adv.oil_flow * model.copies
    out["friction_mean"][s] = ld.friction_mean
    out["interface_temperature_max"][s], out["interface_temperature_mean"][s] = \
        model.surface_stats(surface)
    if film is not None:
        out["film_thickness"][s] = film.thickness
        if film.separation is not None:
            out["separation"][s], out["film_load"][s] = film.separation, film.load
    for key, value in model.extra_outputs(run.T, run.contact).items():
        out[key][s] = value
    if run.per:
        per = run.per
        run.e_gen_k += (ld.heat_b + ld.heat_f).reshape(run.resolved, -1).sum(axis=1) * run.dt
        per["interface_temperature_max"][s] = model.interface_maxima(surface)
        per["interface_torque"][s] = ld.interface_torque
        per["interface_force"][s] = ld.interface_force
        per["interface_energy_generated"][s] = run.e_gen_k


def _capture(run: _Run, t: float) -> None:
    """Keep the fields wanted within the step that ends at ``t``."""
    wanted = run.wanted
    while wanted and wanted[0] <= t + 1e-9 and wanted[0] > t - run.dt + 1e-9:
        key = float(wanted.pop(0))
        run.fields[key], run.extra_fields[key] = run.model.capture(run.T)


def _finish(run: _Run, mu: MuFunc) -> Result:
    """The run's result, as its model's ``finish`` makes it."""
    out, per = run.out, run.per
    for key in RATES:
        out[key][0] = out[key][1]
    for key in ("interface_torque", "interface_force"):
        if per:
            per[key][0] = per[key][1]
    out["slip_speed"][0], out["axial_force"] = run.slip_t[0], run.force_t
    warn_list = run.eff.warnings + list(getattr(mu, "warnings", []))
    result = Result(run.times, out, run.fields, run.model.result_grid, run.dt, run.nsteps,
                    warn_list, run.eff.params, per, list(getattr(mu, "extrapolation", [])))
    return run.model.finish(result, run.extra_fields)


def prepare_run(model, cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc,
                flow_factors: FlowFactors | None = None) -> tuple[Context, ActiveEffects]:
    """The context and the resolved effects of a run of ``duty``, with ``model`` prepared for
    it (:func:`simulate` and the models' ``prepare_run``).

    Parameters
    ----------
    model : object
        The thermal model.
    cfg : wetclutch.simulate.ClutchConfig
        The clutch and its effects.
    duty : wetclutch.simulate.DutyCycle
        The duty.
    mu : callable
        Boundary friction ``mu(v, T, p)``.
    flow_factors : wetclutch.simulate.film.FlowFactors, optional
        The lining's flow factors.

    Returns
    -------
    ctx : Context
    eff : ActiveEffects
    """
    ctx = Context(model.name, cfg, duty, mu, flow_factors, model.contact_area)
    eff = ActiveEffects(ctx, model.hooks)
    model.prepare(eff)
    return ctx, eff


class ThermalModel:
    """What the thermal models share: a run's preparation (``prepare_run``); each model's own
    methods are those :func:`simulate` calls (the module docstring)."""

    def prepare_run(self, duty: DutyCycle, mu: MuFunc,
                    flow_factors: FlowFactors | None = None) -> ActiveEffects:
        """Resolve the effects of a run of ``duty`` on this model's clutch and prepare the
        model for it, as a simulation does: what ``rhs`` and ``jacobian`` need.

        Parameters
        ----------
        duty : wetclutch.simulate.DutyCycle
            The duty.
        mu : callable
            Boundary friction ``mu(v, T, p)`` [m/s, degC, Pa].
        flow_factors : wetclutch.simulate.film.FlowFactors, optional
            The lining's flow factors.

        Returns
        -------
        wetclutch.simulate.thermal._core.ActiveEffects
            The run's effects.
        """
        return prepare_run(self, self.cfg, duty, mu, flow_factors)[1]


def simulate(model, cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *,
             field_times: tuple[float, ...] = (), progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None,
             load: Callable[..., Callable[[Step], StepLoad]] | None = None) -> Result:
    """Run ``model`` (a thermal model's discretisation, see the module docstring) over ``duty``
    with boundary friction ``mu(v, T, p)`` [m/s, degC, Pa].

    Parameters
    ----------
    model : object
        The discretisation: a ``wetclutch.simulate.thermal.AxisymModel`` or a
        ``wetclutch.simulate.thermal.SectorModel``.
    cfg : wetclutch.simulate.ClutchConfig
        The clutch, its effects and its grid.
    duty : wetclutch.simulate.DutyCycle
        Slip speed, axial force and separator speed against time, and the start temperature.
    mu : callable, xarray.Dataset or str
        Boundary friction coefficient [1] at sliding speed [m s-1], temperature [degC] and
        contact pressure [Pa]; its ``warnings`` attribute, if any, joins the result's. A fitted
        friction dataset or its file is evaluated (:func:`wetclutch.simulate.as_friction`).
    field_times : tuple of float
        Times [s] at which to keep the whole temperature field.
    progress : callable, optional
        Called with the fraction of the duty done after every step.
    flow_factors : wetclutch.simulate.film.FlowFactors, optional
        The lining's flow factors, for the effects (``Context.flow_factors``).
    load : callable, optional
        ``load(eff, mu, model)`` returns ``step_load(step) -> StepLoad``, what each step puts
        into the discs; called once the effects are resolved. Default ``duty_load`` (the
        duty's slip and force). A load that moves the slip itself
        (``wetclutch.simulate.engagement``) sets the step's ``slip`` to the value to record.

    Returns
    -------
    Result
        The series, fields and warnings, as the model's ``finish`` returns them.

    Raises
    ------
    InputError
        An effect that cannot act in this model or whose hook fails (plugins).
    """
    mu = mu if callable(mu) else as_friction(mu)
    ctx, eff = prepare_run(model, cfg, duty, mu, flow_factors)
    run = _start(model, cfg, duty, eff, mu, load or duty_load, field_times)
    for s in range(1, run.nsteps + 1):
        st = _step(run, s)
        ctx.step = st
        ld = run.step_load(st)
        adv, surface, node = _advance(run, st, ld)
        _record(run, s, st, ld, adv, surface, node)
        t = run.times[s]
        _capture(run, t)
        if progress is not None:
            progress(t / run.times[-1])
        if ld.last:
            run.times, run.nsteps = run.times[:s + 1], s
            run.out = {k: v[:s + 1] for k, v in run.out.items()}
            run.per = {k: v[:s + 1] for k, v in run.per.items()}
            run.slip_t, run.force_t = run.slip_t[:s + 1], run.force_t[:s + 1]
            break
    return _finish(run, mu)
