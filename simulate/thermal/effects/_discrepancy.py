"""Generic discrepancy terms: a smooth function of the drivers in one physical channel.

The gap workflow fits these when no library effect closes a gap (``wetclutch.workflows.gap``). The
term of a channel is ``f = sum_d (c_d1 xi_d + c_d2 xi_d^2)`` over the drivers ``d``, each
normalised ``xi_d = x_d / scale_d`` (``scale_d`` fixed by the workflow: the driver's largest
magnitude on the traces it was found on); the workflow fits a sparse few of the coefficients and
leaves the others zero. It acts in one channel:

``friction``
    The boundary friction times ``1 + f`` [1].
``interface_heat``
    A loss ``f (T - T_start)`` [W m-2 K-1 x K] at every interface element, ``T`` its contact
    temperature (oil through the contact, say; split between the solids as the friction heat
    is). An interface heat *source* without torque would break the energy balance of the
    friction work: extra heat comes through the ``friction`` channel.
``boundary_heat``
    A loss ``f (T_mean - T_start)`` [W m-2 K-1 x K] over the contact area, leaving through the
    axial faces; ``T_mean`` the mean contact temperature.
``heat_split``
    A share ``f`` [1] of every interface element's heat moved from the separator's side of the
    contact to the lining's (negative: to the separator's), on top of the split the conduction
    makes: the two sides of the interface at temperatures of their own, as a contact
    conductance makes them (``interface_contact_conductance``), in generic form.
``pressure_distribution``
    The contact pressure redistributed over the radius at the same axial force:
    ``s(r) = 1 + c1 eta + c2 (eta^2 - <eta^2>)``, ``eta = (r - r_mean) / (r_out - r_in)``
    (``radius_1``, ``radius_2``), clipped at zero and normalised to the area mean 1; it
    multiplies the friction (the fitted friction is evaluated at the mean pressure: its load
    dependence is second order here).
``sensor``
    ``f`` [K] added to the thermocouple's reading.

The drivers, all scalars per step: ``slip_speed`` [rad s-1], ``interface_temperature`` (the mean
contact temperature's rise above the start [K]), ``temperature_rate`` [K s-1], ``pressure``
[Pa], ``sliding_distance`` [m, at the mean radius], ``dissipated_energy`` [J, generated on the
interface], ``time`` [s from the start] and ``constant`` (``xi = 1``, one coefficient).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np

from wetclutch.simulate.thermal.effects._base import Effect, Param
from wetclutch.simulate.thermal.effects._registry import register

CHANNELS = ("friction", "interface_heat", "boundary_heat", "heat_split", "pressure_distribution",
            "sensor")
# driver -> (units, words, value at a step)
DRIVERS: dict[str, tuple[str, str, Callable]] = {
    "slip_speed": ("rad s-1", "slip speed", lambda st, ctx: st.slip),
    "interface_temperature": ("K", "interface temperature rise",
                              lambda st, ctx: st.interface_temperature_mean
                              - ctx.start_temperature),
    "temperature_rate": ("K s-1", "rate of interface temperature",
                         lambda st, ctx: st.temperature_rate),
    "pressure": ("Pa", "contact pressure", lambda st, ctx: st.pressure),
    "sliding_distance": ("m", "sliding distance", lambda st, ctx: st.sliding_distance),
    "dissipated_energy": ("J", "dissipated energy", lambda st, ctx: st.energy),
    "time": ("s", "time", lambda st, ctx: st.t - ctx.duty.time[0]),
    "constant": ("1", "constant", lambda st, ctx: 1.0),
}
# channel -> (units of f, bound of |c1|, |c2|, the drivers it takes)
SPEC = {
    "friction": ("1", 0.5, tuple(DRIVERS)),
    "interface_heat": ("W m-2 K-1", 2e4, tuple(DRIVERS)),
    "boundary_heat": ("W m-2 K-1", 2e4, tuple(DRIVERS)),
    # half the heat moved either way: far beyond what a plausible contact conductance moves
    "heat_split": ("1", 0.5, tuple(DRIVERS)),
    "pressure_distribution": ("1", 3.0, ("radius",)),
    # a constant reading offset is the thermocouple-bias nuisance, not physics
    "sensor": ("K", 20.0, ("interface_temperature", "temperature_rate", "time")),
}


def term(xi: np.ndarray | float, c1: float, c2: float) -> np.ndarray | float:
    """``f(xi) = c1 xi + c2 xi^2``, the discrepancy term of a normalised driver.

    Parameters
    ----------
    xi : float or numpy.ndarray
        The driver over its scale [1].
    c1, c2 : float
        The linear and quadratic coefficients, in the channel's units.

    Returns
    -------
    float or numpy.ndarray
        The term, in the channel's units.
    """
    return c1 * xi + c2 * xi * xi


def pressure_shape(radius: np.ndarray, weights: np.ndarray, c1: float, c2: float
                   ) -> np.ndarray:
    """The contact pressure's radial shape at the same force (area-weighted mean 1).

    Parameters
    ----------
    radius : numpy.ndarray
        Radius of each interface element [m].
    weights : numpy.ndarray
        Each element's share of the contact area [1].
    c1, c2 : float
        Linear and quadratic coefficients of ``eta = (r - r_mean) / (r_out - r_in)`` [1].

    Returns
    -------
    numpy.ndarray
        The pressure over the mean pressure at each element [1], >= 0.
    """
    width = max(float(radius.max() - radius.min()), 1e-12)
    eta = (radius - weights @ radius) / width
    s = np.maximum(1 + c1 * eta + c2 * (eta**2 - weights @ eta**2), 0.0)
    return s / max(float(weights @ s), 1e-12)


def coefficients(channel: str) -> list[tuple[str, str, int]]:
    """Every coefficient of a channel's term: (parameter name, driver, power).

    Parameters
    ----------
    channel : str
        One of ``CHANNELS``.

    Returns
    -------
    list of tuple
        ``("<driver>_<power>", driver, power)``, power 1 or 2 (``constant``: 1 only).
    """
    return [(f"{d}_{k}", d, k) for d in SPEC[channel][2] for k in ((1,) if d == "constant"
                                                                  else (1, 2))]


def name_of(channel: str) -> str:
    """The registry name of a channel's discrepancy term: ``discrepancy_<channel>``.

    Parameters
    ----------
    channel : str
        One of ``CHANNELS``.

    Returns
    -------
    str
    """
    return f"discrepancy_{channel}"


def evaluate(params: dict, ctx, step, channel: str) -> float:
    """The term ``f`` of a channel at a step (the coefficients that are not zero).

    Parameters
    ----------
    params : dict
        The effect's parameter values (coefficients and scales).
    ctx : wetclutch.simulate.thermal.Context
        The simulation.
    step : wetclutch.simulate.thermal.Step
        The step being taken.
    channel : str
        One of ``CHANNELS`` but ``pressure_distribution``.

    Returns
    -------
    float
        The term, in the channel's units.
    """
    total = 0.0
    for pname, driver, power in coefficients(channel):
        c = params[pname]
        if c:
            total += c * (DRIVERS[driver][2](step, ctx) / params[f"{driver}_scale"]) ** power
    return total


def _hooks(channel: str) -> dict[str, Callable]:
    if channel == "pressure_distribution":
        def friction(params, ctx, step, mu):
            return mu * pressure_shape(step.radius, step.weights, params["radius_1"],
                                       params["radius_2"])
        return {"friction": friction}

    def f(params, ctx, step):
        return evaluate(params, ctx, step, channel)

    if channel == "friction":
        return {"friction": lambda params, ctx, step, mu: mu * (1 + f(params, ctx, step))}
    if channel == "interface_heat":
        return {"interface_heat": lambda params, ctx, step: -f(params, ctx, step) * step.area
                * (step.interface_temperature - ctx.start_temperature)}
    if channel == "heat_split":
        return {"heat_split": lambda params, ctx, step: np.full(step.area.shape,
                                                                 f(params, ctx, step))}
    if channel == "boundary_heat":
        return {"boundary_heat": lambda params, ctx, step: {"faces": float(
            f(params, ctx, step) * step.area.sum()
            * (step.interface_temperature_mean - ctx.start_temperature))}}
    return {"sensor": lambda params, ctx, previous, reading, dt:
            reading + f(params, ctx, ctx.step)}


@cache
def discrepancy_effect(channel: str) -> Effect:
    """The discrepancy term of ``channel`` as an effect (registered in this process on first
    use, so that simulations and the gap workflow can switch it on by name).

    Parameters
    ----------
    channel : str
        One of ``CHANNELS``.

    Returns
    -------
    wetclutch.simulate.thermal.effects.Effect
        Parameters ``<driver>_1``, ``<driver>_2`` (the coefficients, default 0, fitted) and
        ``<driver>_scale`` (the drivers' scales, in their units, fixed).

    Raises
    ------
    ValueError
        An unknown channel.
    """
    if channel not in SPEC:
        raise ValueError(f"no discrepancy channel {channel!r}; channels: {', '.join(SPEC)}")
    units, bound, drivers = SPEC[channel]
    params = [Param(pname, 0.0, units, -bound, bound, f"power {power} of the {driver} term")
              for pname, driver, power in coefficients(channel)]
    params += [Param(f"{d}_scale", 1.0, "m" if d == "radius" else DRIVERS[d][0], 1e-12, 1e15,
                     f"scale of the {d} driver") for d in drivers]
    return register(Effect(name_of(channel), f"discrepancy term in the {channel} channel",
                           tuple(params), "no term", hooks=_hooks(channel),
                           fitted=tuple(p for p, _, _ in coefficients(channel))))
