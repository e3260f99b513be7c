r"""Multi-disc packs: N sliding interfaces stacked along z, each with its own temperatures,
friction, axial force and torque.

``geometry.interfaces = N`` alone smears the interfaces into one: N times one interface's torque
and heat (``wetclutch.simulate.thermal``). With ``pack = true`` (or a ``[pack]`` table, see
:class:`wetclutch.simulate.Pack`) the axisymmetric model of paper A
(``wetclutch.simulate.thermal``) solves the whole stack on one r-z grid instead, and this module
supplies the stack and the load of each step.

Stack
-----
Plates and friction discs alternate from the piston: the pressure plate, a friction disc
(lining, core, lining), a separator, a friction disc, ..., the end plate. Interface k (0 at the
piston) lies between body k and body k + 1; bodies 0, 2, 4, ... are steel plates (the separator's
material), bodies 1, 3, ... friction discs. With an odd N the last friction disc is single-sided:
its core is the end member. ``ends = "plates"`` takes ``geometry.thickness`` as whole discs and
gives the pressure and end plates thicknesses of their own; ``ends = "symmetry"`` mirrors the
single-interface model N times: the thicknesses are halves, so interior separators and cores are
twice them and the end members once (paper A's symmetry planes, Marklund 2008, Fig. A.2). Every
layer keeps the cell size of its configuration (``grid.nz``). The outer faces of the end members
lose heat with ``piston_alpha`` and ``end_plate_alpha`` (default: the axial faces' coefficient of
the effects, ``axial_faces``); the radial rims of every layer take the configuration's
``boundaries``.

Spline friction
---------------
Each moving plate carries the torque of its sliding faces through its spline at pitch radius
R_k, the separators' outer spline (``separator_pitch_radius``) or the friction discs' inner one
(``disc_pitch_radius``). While the piston presses, friction in the spline (coefficient
``spline_friction`` = mu_s) acts against the plate's axial motion with the tangential spline
force T / R_k times mu_s. The axial force balance of the pressure plate (body 0) and of body k,
which carries the torques T_(k-1) and T_k of its two faces, gives the force on each interface:

    F_0 + mu_s T_0 / R_0 = F,
    F_k + mu_s (T_(k-1) + T_k) / R_k = F_(k-1),       k = 1 .. N - 1,

so with T_k = m_k F_k (m_k the torque per unit force of interface k [m]),

    F_0 = F / (1 + mu_s m_0 / R_0),
    F_k = F_(k-1) (1 - mu_s m_(k-1) / R_k) / (1 + mu_s m_k / R_k).

This is the plate-by-plate load variation of "The consequences of spline friction in multiple
disk systems" (J. Lubr. Technol. 90(1), 65, 1968); Chen et al. (2021), "Numerical and
experimental studies of the attenuation characteristics of friction torque in a wet multidisc
clutch", Appl. Sci. 11(2), 814, measure the torque falling along the pack this way. The end
plate rests on the housing: its own spline friction does not enter. m_k depends on the
interface's friction, hence on F_k through its pressure and film; each step iterates the
recursion on m_k = T_k / F_k until the forces change by less than 1e-10 of the piston's force.

The effects act on each interface separately: every hook sees a step whose arrays, force,
energy and temperature rate are that interface's, and the interface flow is one per interface.
The sump receives the heat of all interfaces and holds N times the sump volume of one.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from wetclutch.simulate._clutch import ClutchConfig
from wetclutch.simulate.thermal._core import ActiveEffects, MuFunc, Step, StepLoad, interface_load
from wetclutch.simulate.thermal.effects._base import Film

# the recursion's fixed point on m_k = T_k / F_k: relative change of the forces, and a cap
FORCE_TOLERANCE = 1e-10
MAX_ITERATIONS = 50


def stack(cfg: ClutchConfig) -> tuple[list[tuple[str, float, int]], tuple[int, ...]]:
    """The layers of ``cfg``'s pack along z from the piston, and where the interfaces are.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        A configuration with a ``pack`` (see the module docstring for the layout).

    Returns
    -------
    layers : list of (str, float, int)
        Material (``"separator"``, ``"lining"`` or ``"core"``), thickness [m] and cells of
        each layer, the pressure plate first.
    after : tuple of int
        Number of the layer each interface lies after, piston side first.
    """
    pack, n, t, nz = cfg.pack, cfg.interfaces, cfg.thickness, cfg.nz
    mirrored = pack.ends == "symmetry"

    def plate(thickness: float) -> tuple[str, float, int]:
        return "separator", thickness, max(1, round(nz["separator"] * thickness
                                                    / t["separator"]))

    def inner(name: str, last: bool) -> tuple[str, float, int]:
        twice = 1 if last else 2
        return name, twice * t[name], twice * nz[name]

    layers = [plate(t["separator"]) if mirrored else plate(pack.pressure_plate)]
    after = []
    for k in range(n):
        after.append(len(layers) - 1)
        last = k == n - 1
        if k % 2 == 0:
            layers.append(("lining", t["lining"], nz["lining"]))
            if mirrored:
                layers.append(inner("core", last))
            else:
                layers.append(("core", t["core"], nz["core"]))
            if not last:
                layers.append(("lining", t["lining"], nz["lining"]))
        elif mirrored:
            layers.append(inner("separator", last))
        else:
            layers.append(plate(pack.end_plate) if last else
                          ("separator", t["separator"], nz["separator"]))
    return layers, tuple(after)


def pitch_radii(cfg: ClutchConfig) -> np.ndarray:
    """Spline pitch radius [m] of the body on the piston side of each interface.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        A configuration with a ``pack``.

    Returns
    -------
    numpy.ndarray
        R_k of body k, k = 0 .. N - 1 (steel plates at even k, friction discs at odd k).
    """
    k = np.arange(cfg.interfaces)
    return np.where(k % 2 == 0, cfg.pack.separator_pitch_radius, cfg.pack.disc_pitch_radius)


def spline_forces(force: float, torque_per_force: np.ndarray, pitch: np.ndarray,
                  spline_friction: float) -> np.ndarray:
    """Axial force on each interface of a pack with spline friction (the module docstring's
    recursion).

    Parameters
    ----------
    force : float
        Force of the piston [N].
    torque_per_force : numpy.ndarray
        m_k = T_k / F_k of each interface [m] (friction coefficient times effective radius).
    pitch : numpy.ndarray
        Spline pitch radius of the body on the piston side of each interface [m]
        (:func:`wetclutch.simulate.thermal._pack.pitch_radii`).
    spline_friction : float
        Coefficient of friction in the splines [1].

    Returns
    -------
    numpy.ndarray
        F_k [N], piston side first (never negative).
    """
    ratio = spline_friction * np.asarray(torque_per_force, dtype=float) / pitch
    forces = np.empty(ratio.size)
    forces[0] = force / (1 + ratio[0])
    for k in range(1, ratio.size):
        forces[k] = forces[k - 1] * max(1 - spline_friction * torque_per_force[k - 1]
                                        / pitch[k], 0.0) / (1 + ratio[k])
    return forces


def _combined_film(films: list[Film | None]) -> Film | None:
    """One film for the series: the shear of every interface, the other values their means."""
    if films[0] is None:
        return None
    separation = [f.separation for f in films]
    return Film(np.concatenate([f.shear for f in films]),
                float(np.mean([f.load for f in films])),
                float(np.mean([f.thickness for f in films])),
                None if separation[0] is None else float(np.mean(separation)))


def pack_load(eff: ActiveEffects, mu: MuFunc, model):
    """The load of a prescribed duty on a pack: each interface's load
    (:func:`wetclutch.simulate.thermal._core.interface_load`) at its force after the spline
    friction.

    Parameters
    ----------
    eff : wetclutch.simulate.thermal._core.ActiveEffects
        The simulation's effects.
    mu : callable
        Boundary friction ``mu(v, T, p)`` [1].
    model : wetclutch.simulate.thermal.AxisymModel
        The pack's model (its ``interfaces`` and per-element ``radius`` and ``area``).

    Returns
    -------
    callable
        ``load(step) -> StepLoad`` with the per-interface torque, force and oil flow.
    """
    n, cfg = model.interfaces, eff.ctx.cfg
    nr = model.radius.size // n
    pitch = pitch_radii(cfg)
    mu_s = cfg.pack.spline_friction
    energy = np.zeros(n)
    slices = [slice(k * nr, (k + 1) * nr) for k in range(n)]
    area = model.area[slices[0]]
    weights = area / area.sum()
    flows = eff.has("interface_flow")

    def substep(st: Step, k: int, force: float) -> Step:
        part = slices[k]
        rate = st.interface_rate[part]
        return replace(st, force=float(force), radius=st.radius[part], area=area,
                       weights=weights, interface_temperature=st.interface_temperature[part],
                       film_temperature=st.film_temperature[part], energy=float(energy[k]),
                       temperature_rate=float(weights @ rate), interface_rate=rate)

    def loads(st: Step, forces: np.ndarray) -> tuple[list[Step], list[StepLoad]]:
        subs = [substep(st, k, forces[k]) for k in range(n)]
        return subs, [interface_load(eff, mu, sub, area, model.contact_area) for sub in subs]

    def load(st: Step) -> StepLoad:
        forces = np.full(n, st.force)
        subs, parts = loads(st, forces)
        for _ in range(MAX_ITERATIONS if mu_s > 0 and st.force > 0 else 0):
            torque = np.array([p.torque for p in parts])
            new = spline_forces(st.force, np.divide(torque, forces, out=np.zeros(n),
                                                    where=forces > 0), pitch, mu_s)
            done = np.max(np.abs(new - forces)) <= FORCE_TOLERANCE * st.force
            forces = new
            subs, parts = loads(st, forces)
            if done:
                break
        st.pressure = float(np.mean([sub.pressure for sub in subs]))
        heat_b = np.concatenate([p.heat_b for p in parts])
        heat_f = np.concatenate([p.heat_f for p in parts])
        energy[:] += np.array([p.heat_b.sum() + p.heat_f.sum() for p in parts]) * st.dt
        effects = [p.torque_effects for p in parts]
        return StepLoad(
            heat_b, heat_f, sum(p.torque_boundary for p in parts),
            sum(p.torque_film for p in parts),
            None if effects[0] is None else float(sum(effects)),
            float(np.mean([p.friction_mean for p in parts])),
            _combined_film([p.film for p in parts]),
            interface_torque=np.array([p.torque for p in parts]), interface_force=forces,
            oil_flow=np.array([eff.interface_flow(sub) for sub in subs]) if flows else None,
            heat_shift=None if parts[0].heat_shift is None else np.concatenate(
                [p.heat_shift for p in parts]))

    return load
