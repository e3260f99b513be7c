r"""The time-stepping core shared by the thermal models, and the effects' entry into them.

A thermal model (``simulate.thermal_axisym``, ``simulate.thermal_sector3d``) supplies its grid,
its operator and its interface: the interface elements (radius, contact area), how one time step
is solved, the surface temperatures and the thermocouple node. This module does the rest, the
same for every model:

* the time grid (steps of about ``cfg.dt`` that end on the duty's end);
* BDF2 (the first step backward Euler), with every nonlinear term (friction, viscosity, the
  effects' inputs) at the linearly extrapolated interface temperatures, so the scheme stays second
  order in time without iteration;
* the effects, through their hooks (``simulate.effects.base``): the friction temperature and
  modifiers, the film's load sharing and shear, the interface oil flow, boundary conditions and
  heat, the sump's own ODE and the sensor on the thermocouple;
* the output series, the energy ledger (generated = absorbed + oil + boundary, each from its own
  flux; the sump's stored heat beside it), field capture and progress.

``interfaces = N`` is N identical copies of one interface (each with the sump volume the sump
effect states): the torques and energies are N times one interface's, the temperatures one
interface's. A pack with a temperature per interface is a model of its own.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wcdata.errors import InputError

from .config import ClutchConfig, Fluid
from .duty import DutyCycle
from .effects import HOOKS, Film, effect_parameters, get
from .effects.registry import SOURCES
from .flow_factors import FlowFactors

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


@dataclass
class Context:
    """What the effects see of a simulation (fixed for the run)."""

    model: str
    cfg: ClutchConfig
    duty: DutyCycle
    friction: MuFunc
    flow_factors: FlowFactors | None
    contact_area: float          # area the axial force presses on [m2]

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
    """One time step as the effects see it; arrays are per interface element."""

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
    """The configuration's effects resolved for one simulation, grouped by hook."""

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
        for hook in ("film", "axial_faces", "reservoir"):
            if len(self._hooks[hook]) > 1:
                names = " and ".join(n for n, _, _ in self._hooks[hook])
                raise InputError(f"effects {names} both supply the {hook!r} hook; use one")

    def has(self, hook: str) -> bool:
        return bool(self._hooks[hook])

    def _one(self, hook: str, *args):
        _, func, params = self._hooks[hook][0]
        return func(params, self.ctx, *args)

    def friction_temperature(self, local: np.ndarray) -> np.ndarray:
        if not self._hooks["friction_temperature"]:
            return np.full(local.shape, self.ctx.start_temperature)
        T = local
        for _, func, params in self._hooks["friction_temperature"]:
            T = func(params, self.ctx, T)
        return T

    def friction(self, step: Step, mu: np.ndarray) -> np.ndarray:
        for _, func, params in self._hooks["friction"]:
            mu = func(params, self.ctx, step, mu)
        return mu

    def film(self, step: Step) -> Film | None:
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
        """Shear stress [Pa] of the effects' ``torque`` hooks on every interface element."""
        return self._summed("torque", step)

    def interface_heat(self, step: Step) -> np.ndarray | None:
        return self._summed("interface_heat", step)

    def interface_flow(self, step: Step) -> float | None:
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
        out: dict[str, float] = {}
        for name, func, params in self._hooks["boundary_heat"]:
            for where, watts in func(params, self.ctx, step).items():
                if where not in ("faces", "r_in", "r_out"):
                    raise InputError(f"effect {name!r}: boundary_heat returned {where!r}; "
                                     "boundaries: faces, r_in, r_out")
                out[where] = out.get(where, 0.0) + float(watts)
        return out

    def reservoir(self) -> float | None:
        return self._one("reservoir") if self.has("reservoir") else None

    def sensor(self, previous: float, value: float, dt: float) -> float:
        for _, func, params in self._hooks["sensor"]:
            value = func(params, self.ctx, previous, value, dt)
        return value


@dataclass
class Result:
    """Time series of a simulation (arrays over ``time``), optional temperature fields and the
    effects with their resolved parameters."""

    time: np.ndarray
    series: dict[str, np.ndarray]
    fields: dict[float, np.ndarray]
    grid: Any
    dt: float
    steps: int
    warnings: list[str]
    effects: dict[str, dict] = field(default_factory=dict)


@dataclass
class Advance:
    """What a model's step returns: the new temperatures, the heat the oil carried out of the
    discs [W], the temperatures the boundary fluxes are taken at (None: the new ones) and the
    oil flow [m3 s-1]."""

    T: np.ndarray
    oil_power: float
    T_flux: np.ndarray | None
    oil_flow: float


def bdf2(C: np.ndarray, T: np.ndarray, T_prev: np.ndarray, dt: float, first: bool
         ) -> tuple[float, np.ndarray]:
    """BDF2's diagonal coefficient of C/dt and its history term (backward Euler when
    ``first``)."""
    if first:
        return 1.0, C * T / dt
    return 1.5, C * (2 * T - 0.5 * T_prev) / dt


def time_grid(duty: DutyCycle, step: float) -> tuple[np.ndarray, float]:
    """Times of the steps (the duty's span in equal steps of at most about ``step``)."""
    nsteps = max(int(np.ceil(duty.duration / step - 1e-9)), 1)
    step = duty.duration / nsteps
    return duty.time[0] + step * np.arange(nsteps + 1), step


def simulate(model, cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *,
             field_times: tuple[float, ...] = (), progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None) -> Result:
    """Run ``model`` (a thermal model's discretisation, see the module docstring) over ``duty``
    with boundary friction ``mu(v, T, p)`` [m/s, degC, Pa]."""
    ctx = Context(model.name, cfg, duty, mu, flow_factors, model.contact_area)
    eff = ActiveEffects(ctx, model.hooks)
    model.prepare(eff)
    implicit = model.implicit
    T0 = duty.start_temperature
    times, dt = time_grid(duty, model.time_step())
    nsteps = times.size - 1
    slip_t, force_t = duty.at(times)
    separator_t = duty.separator_at(times)
    alpha_z, t_amb = eff.axial_faces()
    capacity = eff.reservoir()
    scale = cfg.interfaces * model.copies
    n_el = model.radius.size

    T = np.full(model.n, T0)
    T_prev = T.copy()
    contact = contact_prev = np.full(n_el, T0)
    film_T = film_T_prev = contact.copy()
    T_sump, reading = T0, T0
    names = SERIES + tuple(model.extra_series)
    out = {k: np.zeros(nsteps + 1) for k in names}
    for key in FILM_SERIES:
        out[key][:] = np.nan
    for key in ("temperature", "temperature_node", "interface_temperature_max",
                "interface_temperature_mean", "sump_temperature", *model.extra_series):
        out[key][0] = T0
    fields: dict[float, np.ndarray] = {}
    extra_fields: dict[float, np.ndarray] = {}
    wanted = sorted(field_times)
    while wanted and wanted[0] <= times[0] + 1e-9:
        wanted.pop(0)
        fields[float(times[0])], extra_fields[float(times[0])] = model.capture(T)
    e_gen = e_oil = e_bnd = 0.0
    zero = np.zeros(n_el)
    weights = model.area / model.area.sum()
    r_area = model.radius * model.area
    no_sink = np.zeros(model.n)
    C_T0 = float(model.C.sum()) * T0

    for s in range(1, nsteps + 1):
        t = times[s]
        extrapolate = implicit and s > 1
        contact_est = 2 * contact - contact_prev if extrapolate else contact
        if film_T is not contact:   # a model whose film has temperatures of its own
            film_est = 2 * film_T - film_T_prev if extrapolate else film_T
        else:
            film_est = contact_est
        st = Step(s, float(t), dt, float(slip_t[s]), float(force_t[s]), float(separator_t[s]),
                  model.radius, model.area, weights, contact_est, film_est,
                  rim_temperature=T_sump)
        film = eff.film(st)
        st.pressure = (max(st.force - film.load, 0.0) if film else st.force) / model.contact_area
        v = st.v
        mu_e = np.asarray(mu(v, eff.friction_temperature(st.interface_temperature),
                             np.full(n_el, st.pressure)), dtype=float)
        mu_e = eff.friction(st, mu_e)
        heat_b = mu_e * st.pressure * v * model.area            # W per element
        shear = eff.shear(st)
        if shear is not None:
            heat_b = heat_b + shear * v * model.area
        extra_source = eff.interface_heat(st)
        if extra_source is not None:
            heat_b = heat_b + extra_source
        heat_f = film.shear * v * model.area if film else zero
        T_ref = np.array([t_amb, t_amb, T0, T_sump])
        extra_heat = eff.boundary_heat(st)
        sinks = no_sink
        for where, watts in extra_heat.items():
            sinks = sinks + watts / model.copies * model.boundary_share[where]
        adv = model.advance(T, T_prev, st, heat_b, heat_f, film, eff.interface_flow(st),
                            T_ref @ model.boundary_G - sinks)
        T_prev, T = T, adv.T
        surface = model.surface(T, heat_b, heat_f)
        contact_prev, contact = contact, model.contact_temperature(T, surface)
        film_T_prev, film_T = film_T, model.film_temperature(T, surface)
        flux = model.boundary_G @ (T if adv.T_flux is None else adv.T_flux) \
            - model.boundary_G.sum(axis=1) * T_ref          # W through each boundary
        e_gen += float(heat_b.sum() + heat_f.sum()) * dt
        e_oil += adv.oil_power * dt
        e_bnd += (float(flux.sum()) + sum(extra_heat.values()) / model.copies) * dt
        if capacity is not None:   # one interface's discs warm the sump (see the docstring)
            to_sump = adv.oil_power + float(flux[3]) + extra_heat.get("r_out", 0.0) \
                / model.copies
            T_sump += to_sump * model.copies * dt / capacity
        node = model.node(T, surface)
        reading = eff.sensor(reading, node, dt)
        torque_b = float(mu_e @ r_area) * st.pressure
        torque_h = float(film.shear @ r_area) if film else 0.0
        out["torque_boundary"][s] = scale * torque_b
        out["torque_hydrodynamic"][s] = scale * torque_h
        torque_e = 0.0
        if shear is not None:
            torque_e = float(shear @ r_area)
            out["torque_effects"][s] = scale * torque_e
        out["torque"][s] = scale * (torque_b + torque_h + torque_e)
        out["temperature"][s] = reading
        out["temperature_node"][s] = node
        out["sump_temperature"][s] = T_sump
        out["energy_generated"][s] = scale * e_gen
        out["energy_absorbed"][s] = scale * float(model.C @ T - C_T0)
        out["energy_oil"][s] = scale * e_oil
        out["energy_boundary"][s] = scale * e_bnd
        out["energy_sump"][s] = cfg.interfaces * (T_sump - T0) * (capacity or 0.0)
        out["cooling_flow"][s] = adv.oil_flow * model.copies
        out["friction_mean"][s] = float(weights @ mu_e)
        out["interface_temperature_max"][s], out["interface_temperature_mean"][s] = \
            model.surface_stats(surface)
        if film is not None:
            out["film_thickness"][s] = film.thickness
            if film.separation is not None:
                out["separation"][s], out["film_load"][s] = film.separation, film.load
        for key, value in model.extra_outputs(T, contact).items():
            out[key][s] = value
        while wanted and wanted[0] <= t + 1e-9 and wanted[0] > t - dt + 1e-9:
            key = float(wanted.pop(0))
            fields[key], extra_fields[key] = model.capture(T)
        if progress is not None:
            progress(t / times[-1])
    for key in RATES:
        out[key][0] = out[key][1]
    out["slip_speed"], out["axial_force"] = slip_t, force_t
    warn_list = eff.warnings + list(getattr(mu, "warnings", []))
    result = Result(times, out, fields, model.result_grid, dt, nsteps, warn_list, eff.params)
    return model.finish(result, extra_fields)
