"""Rig traces with physics hidden in them that the toolkit's effect library does not have.

The gap workflow's tests and benchmark (``benchmarks/bench_gap.py``) hide one of these in
traces made by the axisymmetric rig model (``generate.rig_readings``: the friction truth, the
preset's effects, a 0.3 s thermocouple lag, the rig's sensor noise), and check that the workflow
names the right *channel* (and driver) with its generic discrepancy terms. None has the form of
those terms or of a library effect:

``friction_drift``
    Friction falls with sliding distance s at the mean radius, saturating:
    ``mu x (1 - size (1 - exp(-s / 10 m)))`` (a run-in / glazing of the lining); channel
    ``friction``, driver ``sliding_distance``.
``coning``
    A coned disc: contact pressure ``p(r) ~ exp(size eta)``, ``eta = (r - r_mean) / (r_out -
    r_in)``, at the same force, hotter at the outer radius; channel ``pressure_distribution``.
``oil_cooling``
    Oil through the contact cooling it as ``h = size sqrt(slip / 10 rad/s) W m-2 K-1`` on the
    contact's rise above the start temperature (not A.12's flow form); channel
    ``interface_heat``, driver ``slip_speed``.
``windage``
    The discs' outer faces cooled by the oil the rotation throws at them:
    ``h = size (slip / 10 rad/s)^1.5 W m-2 K-1`` on the mean contact's rise (axial_heat_loss has
    a constant alpha_z); channel ``boundary_heat``, driver ``slip_speed``.
``deep_thermocouple``
    The thermocouple sits ``size`` m below the interface while the trace states the preset's
    depth; channel ``sensor``, driver ``temperature_rate`` (a deeper junction lags).
``contact_conductance``
    A contact conductance h_c = ``size`` W m-2 K-1 between the separator's and the lining's
    surfaces, the heat generated midway through 1 / h_c. Made by the generator's own
    two-temperature model (:class:`ContactLayerModel`: two thin layers of conductance 2 h_c
    each either side of the interface in the grid), not by the library's
    ``interface_contact_conductance``, which it matches to the thin layers' heat capacity;
    channel ``heat_split`` (the library effect names it too), driver ``constant``.

The effects are registered in the calling process only (``hidden_<name>``); the workflow is
given the built-in library as its candidates, so it cannot pick them.
"""

from __future__ import annotations

import numpy as np

import generate

SCENARIOS = ("friction_drift", "coning", "oil_cooling", "windage", "deep_thermocouple",
             "contact_conductance")
CHANNEL = {"friction_drift": "friction", "coning": "pressure_distribution",
           "oil_cooling": "interface_heat", "windage": "boundary_heat",
           "deep_thermocouple": "sensor", "contact_conductance": "heat_split"}
DRIVER = {"friction_drift": "sliding_distance", "coning": "radius",
          "oil_cooling": "slip_speed", "windage": "slip_speed",
          "deep_thermocouple": "temperature_rate", "contact_conductance": "constant"}
S_DRIFT = 10.0       # m
SLIP_REF = 10.0      # rad/s
CONTACT_LAYER = 1e-6  # m, each thin layer of ContactLayerModel: 1e-3 of the separator's capacity


def contact_grid(cfg, h_c: float, delta: float = CONTACT_LAYER):
    """The axisymmetric grid of ``cfg`` with a layer ``delta`` thick on either side of the
    interface, of conductivity 2 h_c delta: from the interface face to each side's first cell
    of its own material the resistance is delta / (2 h_c delta) = 1 / (2 h_c) more, half the
    contact's on each side of the plane the heat enters (the layers take the heat capacity of
    their side's material)."""
    from wetclutch.simulate.thermal._axisym import Grid, make_grid

    g = make_grid(cfg)
    n, k_t = g.n_sd, 2 * h_c * delta
    dz = np.r_[g.dz[:n], delta, delta, g.dz[n:]]
    z_faces = np.r_[0.0, np.cumsum(dz)]
    return Grid(g.r_faces, g.r, z_faces, 0.5 * (z_faces[1:] + z_faces[:-1]), dz,
                np.r_[g.layer[:n], 0, 1, g.layer[n:]], np.r_[g.k[:n], k_t, k_t, g.k[n:]],
                np.r_[g.rho_cp[:n], g.rho_cp[n - 1], g.rho_cp[n], g.rho_cp[n:]], n + 1)


def contact_model(cfg, h_c: float, dt: float, delta: float = CONTACT_LAYER):
    """The generator's two-temperature model: the axisymmetric model on :func:`contact_grid`
    (one interface, no pack), its thermocouple placed in the separator of that grid."""
    from wetclutch.simulate.thermal._axisym import AxisymModel, thermocouple_weights

    if cfg.pack is not None:
        raise ValueError("the generator's two-temperature model has no pack")
    model = AxisymModel(cfg, dt=dt)
    model.grid = model.result_grid = g = contact_grid(cfg, h_c, delta)
    model.weights = thermocouple_weights(cfg, g)
    model.idx_sd = np.arange(g.n_sd * g.r.size).reshape(g.n_sd, g.r.size)
    return model


def contact_simulation(h_c: float):
    """``simulate(cfg, duty, mu, dt=...)`` on :func:`contact_model` (for
    ``generate.rig_readings``)."""
    from wetclutch.simulate.thermal import _core as core

    def simulate(cfg, duty, mu, dt):
        return core.simulate(contact_model(cfg, h_c, dt), cfg, duty, mu)
    return simulate


def _mean_radius(step) -> float:
    return float(step.weights @ step.radius)


def _drift(params, ctx, step, mu):
    return mu * (1 - params["size"] * (1 - np.exp(-step.sliding_distance / S_DRIFT)))


def _coning(params, ctx, step, mu):
    eta = (step.radius - _mean_radius(step)) / (step.radius.max() - step.radius.min())
    shape = np.exp(params["size"] * eta)
    return mu * shape / float(step.weights @ shape)


def _oil(params, ctx, step):
    h = params["size"] * np.sqrt(step.slip / SLIP_REF)
    return -h * (step.interface_temperature - ctx.start_temperature) * step.area


def _windage(params, ctx, step):
    h = params["size"] * (step.slip / SLIP_REF) ** 1.5
    return {"faces": float(h * step.area.sum()
                           * (step.interface_temperature_mean - ctx.start_temperature))}


_HOOKS = {"friction_drift": {"friction": _drift}, "coning": {"friction": _coning},
          "oil_cooling": {"interface_heat": _oil}, "windage": {"boundary_heat": _windage}}
_BOUNDS = {"friction_drift": 0.5, "coning": 5.0, "oil_cooling": 1e5, "windage": 1e5}


def hidden_effect(scenario: str) -> str:
    """Register the scenario's effect in this process; returns its name (``hidden_...``)."""
    from wetclutch.simulate.thermal.effects import EFFECTS, Effect, Param, register

    name = f"hidden_{scenario}"
    if name not in EFFECTS:
        register(Effect(name, f"hidden: {scenario}", (Param(
            "size", 0.0, "1", -_BOUNDS[scenario], _BOUNDS[scenario], "size"),),
            hooks=_HOOKS[scenario]))
    return name


def dwell(force: float, start_temperature: float):
    """Case 1 (1 -> 100 rpm in 10 s), the slip and the force ramped down in 1 s (resolved by
    the workflow's 0.2 s steps), then 19 s at rest under a 500 N holding load: the discs cool
    while time runs on and sliding distance and energy stand still."""
    from wetclutch.simulate import RPM, DutyCycle

    t = np.array([0.0, 10.0, 11.0, 30.0])
    return DutyCycle(t, np.array([1.0, 100.0, 0.0, 0.0]) * RPM,
                     np.array([force, force, 500.0, 500.0]), start_temperature, "dwell")


def duties():
    """The varied trace set: Case 1 and Case 2 at several forces and start temperatures, and
    a dwell with cool-down."""
    from wetclutch.simulate import case1, case2

    return (case1(10300, 77), case2(15000, 85), case1(25300, 77), case2(25300, 75),
            dwell(15000, 80))


def traces(scenario: str | None, size: float, seed: int, baseline: dict,
           duty_set=None, noise: float = 1.0, model: str = "axisym") -> list:
    """Rig traces of ``baseline`` (effects) with ``scenario`` hidden at ``size`` (None: the
    baseline alone, noise only), seeded.

    Parameters
    ----------
    scenario : str or None
        One of ``SCENARIOS``.
    size : float
        The scenario's size (see the module docstring; the depth [m] for
        ``deep_thermocouple``, h_c [W m-2 K-1] for ``contact_conductance``).
    seed : int
        Seed of the sensor noise.
    baseline : dict
        The effects the traces are made with besides the hidden one (a ``thermocouple_lag``
        among them sets the lag; else the generator's 0.3 s).
    duty_set : sequence of DutyCycle, optional
        Default :func:`duties`.
    noise : float, optional
        The rig's sensor noise times this (``generate.rig_readings``).
    model : str, optional
        The thermal model that makes the traces: ``axisym`` or ``sector3d``.

    Returns
    -------
    list of xarray.Dataset
        In-memory rig traces (``generate.rig_dataset``).
    """
    rng = np.random.default_rng(seed)
    effects, depth, simulate = dict(baseline), None, None
    lag = effects.pop("thermocouple_lag", {}).get("tau")
    if scenario == "deep_thermocouple":
        depth = size
    elif scenario == "contact_conductance":
        if model != "axisym":
            raise ValueError("the generator's two-temperature model is axisymmetric")
        simulate = contact_simulation(size)
    elif scenario is not None:
        effects[hidden_effect(scenario)] = {"size": size}
    return [generate.rig_dataset(generate.rig_readings(
        rng, d, "bronze_normal", "lsc_fluid", effects=effects, lag=lag, true_depth=depth,
        noise=noise, model=model, simulate=simulate))
        for d in (duty_set or duties())]
