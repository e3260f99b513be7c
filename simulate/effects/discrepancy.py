"""Generic discrepancy terms: a smooth function of one driver in one physical channel.

The gap workflow fits these when no library effect closes a gap (``workflows.discover``). A term
is ``f(xi) = c1 xi + c2 xi^2`` of the normalised driver ``xi = x / scale`` (``scale`` fixed by the
workflow: the driver's largest magnitude on the traces it was found on), acting in one channel:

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
``pressure_distribution``
    The contact pressure redistributed over the radius at the same axial force:
    ``s(r) = 1 + c1 eta + c2 (eta^2 - <eta^2>)``, ``eta = (r - r_mean) / (r_out - r_in)``,
    clipped at zero and normalised to the area mean 1; it multiplies the friction (the fitted
    friction is evaluated at the mean pressure: its load dependence is second order here).
``sensor``
    ``f`` [K] added to the thermocouple's reading.

The drivers, all scalars per step: ``slip_speed`` [rad s-1], ``interface_temperature`` (the mean
contact temperature's rise above the start [K]), ``temperature_rate`` [K s-1], ``pressure``
[Pa], ``sliding_distance`` [m, at the mean radius], ``dissipated_energy`` [J, generated on the
interface], ``time`` [s from the start] and ``constant`` (``xi = 1``).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np

from .base import Effect, Param

CHANNELS = ("friction", "interface_heat", "boundary_heat", "pressure_distribution", "sensor")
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


def name_of(channel: str, driver: str) -> str:
    """The registry name of a discrepancy term: ``discrepancy_<channel>_<driver>``.

    Parameters
    ----------
    channel : str
        One of ``CHANNELS``.
    driver : str
        One of the channel's drivers (``radius`` for the pressure distribution).

    Returns
    -------
    str
    """
    return f"discrepancy_{channel}_{driver}"


def _hooks(channel: str, driver: str) -> dict[str, Callable]:
    if channel == "pressure_distribution":
        def friction(params, ctx, step, mu):
            return mu * pressure_shape(step.radius, step.weights, params["c1"], params["c2"])
        return {"friction": friction}
    value = DRIVERS[driver][2]

    def f(params, ctx, step):
        return term(value(step, ctx) / params["scale"], params["c1"], params["c2"])

    if channel == "friction":
        return {"friction": lambda params, ctx, step, mu: mu * (1 + f(params, ctx, step))}
    if channel == "interface_heat":
        return {"interface_heat": lambda params, ctx, step: -f(params, ctx, step) * step.area
                * (step.interface_temperature - ctx.start_temperature)}
    if channel == "boundary_heat":
        return {"boundary_heat": lambda params, ctx, step: {"faces": float(
            f(params, ctx, step) * step.area.sum()
            * (step.interface_temperature_mean - ctx.start_temperature))}}
    return {"sensor": lambda params, ctx, previous, reading, dt:
            reading + f(params, ctx, ctx.step)}


@cache
def discrepancy_effect(channel: str, driver: str) -> Effect:
    """The discrepancy term of ``channel`` and ``driver`` as an effect (registered in this
    process on first use, so that simulations and the gap workflow can switch it on by name).

    Parameters
    ----------
    channel : str
        One of ``CHANNELS``.
    driver : str
        One of the channel's drivers in ``SPEC``.

    Returns
    -------
    simulate.effects.base.Effect
        Parameters ``c1``, ``c2`` (fitted) and ``scale`` (the driver's scale, in its units).

    Raises
    ------
    ValueError
        An unknown channel, or a driver the channel does not take.
    """
    from .registry import register  # the registry imports the effect modules

    if channel not in SPEC or driver not in SPEC[channel][2]:
        raise ValueError(f"no discrepancy term of channel {channel!r} and driver {driver!r}")
    units, bound, _ = SPEC[channel]
    x_units = "m" if driver == "radius" else DRIVERS[driver][0]
    params = (Param("c1", 0.0, units, -bound, bound, "linear coefficient"),
              Param("c2", 0.0, units, -bound, bound, "quadratic coefficient"),
              Param("scale", 1.0, x_units, 1e-12, 1e15, "the driver's scale"))
    words = "radius" if driver == "radius" else DRIVERS[driver][1]
    return register(Effect(name_of(channel, driver), f"discrepancy term: {channel} against "
                           f"{words}", params, "no term", hooks=_hooks(channel, driver),
                           fitted=("c1", "c2")))
