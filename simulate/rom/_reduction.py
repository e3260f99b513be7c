r"""A control-oriented reduced model of the axisymmetric thermal/torque model (paper A).

The full model's semi-discrete system (``wetclutch.simulate.thermal``, before its BDF2 step) is,
with the sump as one more state where ``sump_heating`` is on,

    C dT/dt = -(K + rho c_p q_ref E D W) T + B u + (q - q_ref) (N T + N_u u),

u = (the interface heat of every ring [W], the oil temperature [degC]): the conduction and
boundary conductances K (axial faces, rims), the interface flow's upwind advection (Eqs.
A.9-A.12 in the consistent form) frozen at a reference flow q_ref, and its departure from q_ref
as a bilinear term in the states. The oil temperature is the supply's and the axial faces' and
inner rim's reference (the full model's start temperature); the outer rim sees the sump.

Balanced truncation (square-root method, on the frozen system at q_ref) keeps the states whose
Hankel singular values sigma_k carry the input-output behaviour: the inputs scaled by a ring's
heat at the envelope's hardest corner and 1 K, the outputs the interface temperature of every
ring and the thermocouple node. Its a-priori bound, ``2 sum_(k > r) sigma_k`` (the L2 gain of
the error), covers only that frozen linear part: the bilinear flow term, the friction feedback
and the van Leer face corrections the reduced model leaves out (first-order upwind advection)
are measured against the full model (``check``), not bounded.

The reduced model steps as the full one does, with one difference: the sump is a state within
the BDF2 step, where the full model steps it explicitly after the discs (a difference of order
dt, in what the check measures). BDF2 (backward Euler first) at the full model's step, the
friction of the fitted surface at the linearly extrapolated interface temperature of each ring,
the flow departure at the extrapolated states. Effects carried over:
``temperature_dependent_friction``, ``axial_heat_loss`` (in K; its faces at the oil
temperature), ``interface_cooling_flow``
(the bilinear term), ``sump_heating`` (the sump state), ``thermocouple_lag`` (the same first-order
sensor); any other effect on in the configuration is dropped and named in ``dropped_effects``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import xarray as xr

from wetclutch.simulate._clutch import ClutchConfig, from_dict
from wetclutch.simulate._duty import case1
from wetclutch.simulate._friction import Friction
from wetclutch.simulate.rom._lyapunov import gramians
from wetclutch.simulate.rom._sector import groove_flow, groove_law, sector_system
from wetclutch.simulate.thermal._axisym import AxisymModel
from wetclutch.simulate.thermal._core import ActiveEffects, Context
from wetclutch.simulate.thermal._sector import SectorModel
from wetclutch.simulate.thermal.effects import effect_parameters
from wetclutch.simulate.thermal.effects import get as get_effect
from wetclutch.simulate.thermal.effects._interface_cooling_flow import cooling_flow
from wetclutch.wcdata import InputError

CARRIED = ("temperature_dependent_friction", "axial_heat_loss", "interface_cooling_flow",
           "sump_heating", "thermocouple_lag")
DEFAULT_TOLERANCE = 0.02   # K: the a-priori bound on the frozen linear part, scaled inputs
# The friction coefficient that weighs the ring heats against the oil in the truncation of a
# reduced model built without a friction (its friction a run-time input): about the wet
# clutch's (the shipped fits give 0.10..0.14 at the envelope's hardest corner). The weight
# moves which states are kept, not what the kept ones compute: any friction runs on the model,
# and the screen's sample measures the error.
DEFAULT_FRICTION_SCALE = 0.13
FRICTION_PREFIX = "friction__"
HEAT_MODES = 3   # the ring heats' radial basis: q r A (1, r, r^2), orthonormalised
_RPM = 60 / (2 * math.pi)   # rad/s -> rpm: the command line gives the slip in rpm


@dataclass(frozen=True)
class Envelope:
    """The duty envelope a reduced model is built for and valid in.

    Parameters
    ----------
    force : tuple of float
        Axial force range [N].
    slip : tuple of float
        Slip speed range [rad s-1].
    start_temperature : tuple of float
        Oil (start) temperature range [degC].
    """

    force: tuple[float, float]
    slip: tuple[float, float]
    start_temperature: tuple[float, float]

    def outside(self, force: np.ndarray, slip: np.ndarray, oil: np.ndarray) -> list[str]:
        """What of a duty lies outside the envelope, one line each (empty: inside).

        Parameters
        ----------
        force, slip, oil : numpy.ndarray
            The duty's axial force [N], slip speed [rad s-1] and oil temperature [degC].
        """
        out = []
        for name, x, (lo, hi), unit in (("force", force, self.force, "N"),
                                        ("slip speed", slip, self.slip, "rad/s"),
                                        ("oil temperature", oil, self.start_temperature, "degC")):
            if np.min(x) < lo * (1 - 1e-9) or np.max(x) > hi * (1 + 1e-9):
                out.append(f"{name} {np.min(x):.4g}..{np.max(x):.4g} {unit} outside the reduced "
                           f"model's envelope {lo:.4g}..{hi:.4g} {unit}")
        return out


def dropped_effects(cfg: ClutchConfig, model_name: str = "axisym") -> list[str]:
    """The effects on in ``cfg`` that the full model ``model_name`` runs and its reduced model
    drops (an effect of the other model, the axisymmetric interface flow on the sector, runs
    in neither).

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The clutch.
    model_name : {"axisym", "sector3d"}, optional
        The full model.

    Returns
    -------
    list of str
        The effects' names, sorted; empty: the reduced model carries every one.
    """
    return sorted(name for name in set(cfg.effects) - set(CARRIED)
                  if model_name in get_effect(name).models)


def _operators(cfg: ClutchConfig, start: float, model_name: str):
    """The full model with only the carried effects on, prepared; the effects' parameters
    and what is dropped."""
    params = {name: effect_parameters(name, p) for name, p in cfg.effects.items()}
    dropped = sorted(set(params) - set(CARRIED))
    raw = dict(cfg.raw, effects={k: v for k, v in cfg.raw.get("effects", {}).items()
                                 if k in CARRIED})
    carried = from_dict(raw, name=cfg.name)
    if model_name == "sector3d":
        if "interface_cooling_flow" in params:   # the grooves carry this model's oil
            dropped.append("interface_cooling_flow")
            del params["interface_cooling_flow"]
        model = SectorModel(carried, carried.pattern, dt=None, pad_cells_r=4,
                            pad_cells_theta=6, theta_cells=4)
    else:
        model = AxisymModel(carried)
    eff = ActiveEffects(Context(model.name, carried, case1(1.0, start), None, None,
                                model.contact_area), model.hooks)
    model.prepare(eff)
    return model, eff, params, sorted(dropped)


def _full_system(model, eff, params, q_ref: float):
    """The augmented full system: (A, B, N, N_u, outputs, output feedthrough)."""
    op, n, nr = model.op, model.n, model.nr
    Cinv = 1.0 / op.C
    rc = model.rho_c_oil
    E = op.E.toarray()                       # rings -> cells with the continuity split
    W = op.W.toarray()                       # cells -> film temperature (conduction part)
    # the film's face values y + L y: van Leer's limited slopes replaced by their unlimited
    # (central) form, the one linear scheme with the same faces on smooth profiles; the film
    # leaves at a fixed rim's temperature, as the full model's
    L = np.zeros((nr, nr))
    if model.cfg.advection == "van_leer" and nr > 1:
        L[0, :2] = -0.5, 0.5
        for i in range(1, nr - 1):
            L[i, [i - 1, i + 1]] = -0.25, 0.25
        L[-1, -2:] = -0.5, 0.5
    rim_fixed = model.cfg.advection == "van_leer" and model.cfg.radial_boundary == "fixed"
    if rim_fixed:
        L[-1] = 0.0
        L[-1, -1] = -1.0
    F = np.eye(nr) + L                       # film -> face temperatures
    D = op.D.toarray()
    inlet = np.zeros(nr)
    inlet[0] = 1.0
    rim = np.zeros(nr)
    rim[-1] = 1.0 if rim_fixed else 0.0
    bG = op.boundary_G
    K = (model.K_total).toarray()
    capacity = eff.reservoir()
    sump = capacity is not None
    m = n + 1 if sump else n
    A = np.zeros((m, m))
    B = np.zeros((m, nr + 1))
    N = np.zeros((m, m))
    Nu = np.zeros((m, nr + 1))
    A[:n, :n] = -Cinv[:, None] * K
    B[:n, :nr] = Cinv[:, None] * E
    oil_ref = bG[0] + bG[1] + bG[2]
    # the oil's sink per ring, rho c_p q D (F y + rim T_rim) - inlet T_oil, spread on the cells
    sink = -rc * Cinv[:, None] * E
    N[:n, :n] = sink @ (D @ F @ W)
    Nu[:n, :nr] = sink @ (D @ F / op.g_sum)
    Nu[:n, nr] = -sink @ inlet
    out = nr - 1
    if sump:
        A[:n, n] = Cinv * bG[3]
        # the sump gains the oil's heat and the outer rim's flux (as wetclutch.simulate.thermal
        # counts it)
        A[n, :n] = bG[3] / capacity
        A[n, n] = -bG[3].sum() / capacity
        N[n, :n] = rc * (F @ W)[out] / capacity
        N[n, n] = rc * rim[out] / capacity
        Nu[n, :nr] = rc * (F / op.g_sum)[out] / capacity
        Nu[n, nr] = -rc / capacity
        N[:n, n] = sink @ (D @ rim)
    else:
        oil_ref = oil_ref + bG[3]
        Nu[:n, nr] += sink @ (D @ rim)
    B[:n, nr] = Cinv * oil_ref
    A, B = A + q_ref * N, B + q_ref * Nu
    # outputs: the interface temperature of every ring, the thermocouple node
    Cy = np.zeros((nr + 1, m))
    Dy = np.zeros((nr + 1, nr + 1))
    Cy[:nr, :n] = W
    Dy[:nr, :nr] = np.diag(1.0 / op.g_sum)
    for i in range(n):       # the node is linear in the cells and the interface: probe it
        e = np.zeros(n)
        e[i] = 1.0
        Cy[nr, i] = model.node(e, np.zeros(nr))
    for j in range(nr):
        e = np.zeros(nr)
        e[j] = 1.0
        c = model.node(np.zeros(n), e)
        Cy[nr, :n] += c * W[j]
        Dy[nr, j] = c / op.g_sum[j]
    return A, B, N, Nu, Cy, Dy


def _gramian_factor(M: np.ndarray) -> np.ndarray:
    """A factor L with M = L L^T of a symmetric positive semi-definite Gramian."""
    w, V = la.eigh(0.5 * (M + M.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def balanced_truncation(A, B, Cy, states: int | None, tolerance: float):
    """Square-root balanced truncation of ``dx/dt = A x + B u, y = Cy x``.

    Parameters
    ----------
    A, B, Cy : numpy.ndarray
        The (stable) system, its inputs and outputs (scaled as they are to be weighed).
    states : int or None
        The number of states to keep; None: the fewest whose bound is within ``tolerance``.
    tolerance : float
        The target of the a-priori error bound ``2 sum_(k > r) sigma_k`` (output units per unit
        input, L2 gain).

    Returns
    -------
    V, Wt : numpy.ndarray
        Right (n x r) and left (r x n) projections, ``Wt @ V = I``.
    hsv : numpy.ndarray
        Every Hankel singular value.
    bound : float
        The a-priori bound of the kept states.
    """
    P, Q = gramians(A, B, Cy)
    Lc, Lo = _gramian_factor(P), _gramian_factor(Q)
    U, s, Vh = la.svd(Lo.T @ Lc)
    tail = 2 * np.concatenate((np.cumsum(s[::-1])[::-1][1:], [0.0]))
    if states is None:
        states = int(np.argmax(tail <= tolerance)) + 1
    r = min(states, int(np.sum(s > s[0] * 1e-14)))
    S = 1.0 / np.sqrt(s[:r])
    V = Lc @ Vh[:r].T * S
    Wt = (U[:, :r] * S).T @ Lo.T
    return V, Wt, s, float(tail[r - 1])


def _check_envelope(cfg: ClutchConfig, envelope: Envelope) -> None:
    """Refuse a pack and an envelope that is empty or not positive."""
    if cfg.pack is not None:
        raise InputError(f"clutch configuration {cfg.name!r}: the reduced model is built on "
                         "one interface (N smeared); a multi-disc pack (field 'pack') is not "
                         "reduced")
    for name, (lo, hi), show in (("--force", envelope.force, 1.0),
                                 ("--slip", envelope.slip, _RPM)):
        if not (0 <= lo <= hi and hi > 0 and math.isfinite(hi)):
            raise InputError(f"{name} {lo * show:g}:{hi * show:g}: the range must be "
                             "0 <= MIN <= MAX, MAX > 0")


def _reference_system(model, eff, params: dict, envelope: Envelope, T0: float,
                      model_name: str) -> tuple:
    """The full system frozen at the reference flow, that of the envelope's middle slip.

    Returns the interface flow's law (None in the sector, whose grooves carry its oil), the
    grooves' law (None: no grooves, or the axisymmetric model), the reference flow, the ring
    weights of the interface mean and ``(A, B, N, N_u, C_y, D_y, C_groove)``.
    """
    flow = params.get("interface_cooling_flow")
    groove, c_groove = None, None
    if model_name == "sector3d":
        flow, groove = None, groove_law(model) if model.groove_lines.size else None
        q_ref = groove_flow(groove, float(np.mean(envelope.slip)), T0, T0) if groove else 0.0
        A, B, N, Nu, Cy, Dy, c_groove = sector_system(model, eff.reservoir(), q_ref)
        weight = model.area / model.area.sum()
    else:
        q_ref = cooling_flow(flow, float(np.mean(envelope.slip)), T0 + 20.0) if flow else 0.0
        A, B, N, Nu, Cy, Dy = _full_system(model, eff, params, q_ref)
        weight = model.area_w
    return flow, groove, q_ref, weight, (A, B, N, Nu, Cy, Dy, c_groove)


def _friction_scale(model, friction: xr.Dataset, envelope: Envelope, T0: float) -> float:
    """The largest friction coefficient of ``friction`` on the rings at the envelope's
    hardest corner (the largest slip and force) at the oil temperature ``T0``."""
    nr = model.radius.size
    return float(np.max(Friction(friction, hold_edges=True).value(
        model.radius * envelope.slip[1], np.full(nr, T0),
        np.full(nr, envelope.force[1] / model.contact_area))))


def _heat_modes(model, mu_top: float, envelope: Envelope, basis: int
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ring heats at the envelope's hardest corner with the friction coefficient
    ``mu_top``, the least-squares projection of ring heats on ``basis`` radial heat modes, and
    the lift of (modes, oil) to (ring heats, oil)."""
    ring_heat = mu_top * envelope.force[1] / model.contact_area * model.radius \
        * envelope.slip[1] * model.area
    # the ring heats through a low-order radial basis: q ~ mu p omega r, smooth in r
    Phi = la.qr(ring_heat[:, None] * (model.radius[:, None] / model.radius.max())
                ** np.arange(basis), mode="economic")[0]
    Phi *= np.sign(Phi[:, :1].sum())
    project = la.pinv(Phi)
    lift = la.block_diag(Phi, 1.0)          # (basis, oil) -> (ring heats, oil)
    return ring_heat, project, lift


def _truncation(A: np.ndarray, B: np.ndarray, Cy: np.ndarray, ring_heat: np.ndarray,
                envelope: Envelope, basis: int, states: int | None, tolerance: float):
    """:func:`balanced_truncation` of the system on ``basis`` heat modes, its inputs and
    outputs weighed at their size."""
    nr = ring_heat.size
    # the inputs at their size: the ring heats at the hardest corner, the oil at its largest
    # absolute temperature (the system is in degC: the oil's channel carries the whole level)
    oil_scale = max(abs(t) for t in envelope.start_temperature) or 1.0
    scale = np.r_[np.full(basis, float(np.linalg.norm(ring_heat))), oil_scale]
    weigh = np.r_[np.full(nr, 1 / math.sqrt(nr)), 1.0]
    return balanced_truncation(A, B * scale, Cy * weigh[:, None], states, tolerance)


def _check_stable(A_r: np.ndarray, N_r: np.ndarray, dt: float, q_ref: float, q_top: float,
                  envelope: Envelope, flow: dict | None) -> None:
    """Refuse a reduced system whose step is unstable at a flow up to ``q_top``."""
    unstable = unstable_flows(A_r, N_r, dt, q_ref, np.linspace(0.0, q_top, 9))
    if unstable:
        unit = "m3/s" if flow else "m/s"
        raise InputError(
            f"--slip {envelope.slip[0] * _RPM:g}:{envelope.slip[1] * _RPM:g}: the reduced model "
            f"steps the flow's departure from its reference explicitly, and at a flow of "
            f"{unstable[0]:.3g} {unit} "
            f"(the envelope reaches {q_top:.3g}, the reference is {q_ref:.3g}) its step of "
            f"{dt:g} s is unstable; narrow the slip envelope")


def _variables(model, A, B, N, Nu, Cy, Dy, V, Wt, project, weight, hsv) -> dict:
    """The reduced model's data variables: the full system (input-lifted ``B``, ``Nu``)
    projected on ``V`` and ``Wt``, the feedthroughs, the heat modes and the rings."""
    nr = model.radius.size
    return {
        "A": (("state", "state_in"), Wt @ A @ V, {"units": "s-1", "long_name":
              "reduced system matrix at the reference flow"}),
        "B": (("state", "input"), Wt @ B, {"units": "K s-1 per input unit", "long_name":
              "reduced input matrix at the reference flow (ring heat in W, oil in degC)"}),
        "N": (("state", "state_in"), Wt @ N @ V, {"units": "m-3", "long_name": "bilinear flow "
              "term on the states per unit departure of the flow from the reference"}),
        "N_u": (("state", "input"), Wt @ Nu, {"units": "K m-3 per input unit", "long_name":
                "bilinear flow term on the inputs per unit flow departure"}),
        "C_y": (("output", "state"), Cy @ V, {"units": "1", "long_name": "reduced output "
                "matrix (degC per state)"}),
        "D_y": (("output", "ring"), Dy[:, :nr], {"units": "K W-1", "long_name": "output "
                "feedthrough of the ring heats"}),
        "D_oil": (("output",), Dy[:, nr], {"units": "1", "long_name": "output feedthrough of "
                  "the oil temperature"}),
        "input_projection": (("mode", "ring"), project, {"units": "1", "long_name": "ring "
                             "heats -> radial heat modes (least squares)"}),
        "radius": (("ring",), model.radius, {"units": "m", "long_name": "radius of each "
                   "interface element (a ring; a pad cell of the sector)"}),
        "area": (("ring",), model.area, {"units": "m2", "long_name": "contact area of each "
                 "ring"}),
        "ring_weight": (("ring",), weight, {"units": "1", "long_name": "ring area "
                        "weights of the interface mean"}),
        "hankel_singular_values": (("hsv",), hsv, {"units": "1", "long_name": "Hankel "
                                   "singular values of the frozen full system (scaled)"}),
    }


def _coordinates(states: int, nr: int, basis: int, n_hsv: int) -> dict:
    """The reduced model's coordinates: ``states`` reduced states, ``nr`` rings, ``basis`` heat
    modes and ``n_hsv`` Hankel singular values."""
    labels = [f"radial heat mode {i}" for i in range(basis)] + ["oil temperature"]
    outputs = [f"interface temperature {i}" for i in range(nr)] + ["thermocouple node"]
    return {"state": ("state", np.arange(states), {"units": "1", "long_name": "reduced state"}),
            "state_in": ("state_in", np.arange(states), {"units": "1", "long_name":
                         "reduced state (column)"}),
            "input": ("input", labels, {"units": "1", "long_name": "input"}),
            "output": ("output", outputs, {"units": "1", "long_name": "output"}),
            "ring": ("ring", np.arange(nr), {"units": "1", "long_name": "interface ring"}),
            "mode": ("mode", np.arange(basis), {"units": "1", "long_name": "radial heat "
                     "mode"}),
            "hsv": ("hsv", np.arange(n_hsv), {"units": "1", "long_name": "index"})}


def build(cfg: ClutchConfig, friction: xr.Dataset | None, envelope: Envelope, *,
          states: int | None = None, tolerance: float = DEFAULT_TOLERANCE,
          basis: int = HEAT_MODES, model_name: str = "axisym",
          friction_scale: float | None = None) -> xr.Dataset:
    """The reduced model of ``cfg``'s thermal model over ``envelope`` (kind ``rom``).

    The reduced system does not depend on the friction: it enters each step as the ring
    heats' input, and only the truncation's input weights take a friction coefficient
    (``friction_scale``). A model built with ``friction`` carries that fit as its default;
    one built without takes the friction at run time (``mu`` of
    :func:`wetclutch.simulate.rom.run`, ``friction`` of :class:`wetclutch.simulate.rom.CModel`
    and of :func:`wetclutch.simulate.rom.export`), so one model serves every material and
    fluid.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The clutch (one interface, or N smeared; not a pack).
    friction : xarray.Dataset or None
        The fitted friction surface or matrix the reduced model carries as its default; None:
        none, the friction a run-time input.
    envelope : Envelope
        Force, slip and oil temperature ranges.
    states : int, optional
        States to keep (default: from ``tolerance``).
    tolerance : float, optional
        Target of the a-priori bound of the frozen linear part [K], the inputs scaled to the
        ring heats at the envelope's hardest corner and the oil to its largest temperature.
    basis : int, optional
        Radial heat modes the ring heats are projected on (the reduced model's heat inputs).
    model_name : {"axisym", "sector3d"}, optional
        The full model reduced: paper A's axisymmetric one, or paper E's grooved sector
        (its interface elements are the pad cells).
    friction_scale : float, optional
        The friction coefficient that weighs the ring heats in the truncation (default: the
        largest of ``friction`` at the envelope's hardest corner; without a friction
        ``DEFAULT_FRICTION_SCALE``). Recorded in the attribute ``friction_scale``.

    Returns
    -------
    xarray.Dataset
        The matrices on (``state``, ``input``, ``output``, ``ring``), the Hankel singular values,
        the envelope, the effects carried and dropped, and the bound in its attributes.

    Raises
    ------
    InputError
        A pack, an envelope that is empty or not positive, or axial faces with an ambient
        temperature of their own.
    """
    _check_envelope(cfg, envelope)
    T0 = float(np.mean(envelope.start_temperature))
    model, eff, params, dropped = _operators(cfg, T0, model_name)
    if params.get("axial_heat_loss", {}).get("T_amb") is not None:
        raise InputError(f"clutch configuration {cfg.name!r}: the reduced model's axial faces "
                         "see the oil temperature; an axial_heat_loss with its own T_amb is "
                         "not reduced (leave T_amb out: the start temperature)")
    flow, groove, q_ref, weight, system = _reference_system(model, eff, params, envelope, T0,
                                                            model_name)
    A, B, N, Nu, Cy, Dy, c_groove = system
    nr = model.radius.size
    if friction_scale is None:
        friction_scale = DEFAULT_FRICTION_SCALE if friction is None else \
            _friction_scale(model, friction, envelope, T0)
    if not (friction_scale > 0 and math.isfinite(friction_scale)):
        raise InputError(f"friction_scale {friction_scale:g}: must be a positive friction "
                         "coefficient")
    ring_heat, project, lift = _heat_modes(model, friction_scale, envelope, basis)
    B, Nu = B @ lift, Nu @ lift
    V, Wt, hsv, bound = _truncation(A, B, Cy, ring_heat, envelope, basis, states, tolerance)
    r = V.shape[1]
    q_top = _largest_flow(flow, groove, envelope)
    _check_stable(Wt @ A @ V, Wt @ N @ V, float(cfg.dt), q_ref, q_top, envelope, flow)
    sensor = params.get("thermocouple_lag", {}).get("tau", 0.0)
    data = _variables(model, A, B, N, Nu, Cy, Dy, V, Wt, project, weight, hsv)
    attrs = {"kind": "rom", "preset": cfg.name, "model": model_name, "states": r,
             "full_states": int(A.shape[0]), "bound": bound, "tolerance": tolerance,
             "envelope": json.dumps({"force": list(envelope.force), "slip": list(envelope.slip),
                                     "start_temperature": list(envelope.start_temperature)}),
             "q_ref": q_ref, "flow_checked": q_top, "contact_area": model.contact_area,
             "interfaces": cfg.interfaces, "time_step": float(cfg.dt),
             "cooling_flow": json.dumps(flow or None), "groove_flow": json.dumps(groove),
             "copies": float(getattr(model, "copies", 1.0)), "sensor_tau": float(sensor),
             "sump": int(eff.reservoir() is not None),
             "temperature_dependent_friction": int("temperature_dependent_friction" in params),
             "carried_effects": json.dumps([e for e in CARRIED if e in params]),
             "dropped_effects": json.dumps(dropped),
             "friction_scale": float(friction_scale),
             # "null": the friction is a run-time input (no fit carried)
             "friction_attrs": json.dumps(None if friction is None else _plain(friction.attrs)),
             "clutch": json.dumps(cfg.raw),
             "Conventions": "CF-1.10"}
    if groove:
        data["C_groove"] = (("state",), c_groove @ V, {"units": "1", "long_name": "the radial "
                            "grooves' mean oil temperature on the states (degC per state)"})
    ds = xr.Dataset(data, coords=_coordinates(r, nr, basis, hsv.size), attrs=attrs)
    return ds if friction is None else ds.merge(_prefixed(friction))


def _largest_flow(flow: dict | None, groove: dict | None, envelope: Envelope) -> float:
    """The largest flow the envelope gives: Eq. A.12's total, or the grooves' at the largest
    slip with the groove oil 20 K above the hottest oil (its viscosity) at the coldest oil's
    density."""
    if flow:
        return float(flow["Q_tot"])
    if groove:
        lo, hi = envelope.start_temperature
        return groove_flow(groove, envelope.slip[1], hi + 20.0, lo)
    return 0.0


def unstable_flows(A: np.ndarray, N: np.ndarray, dt: float, q_ref: float,
                   flows: np.ndarray) -> list[float]:
    """The flows at which the reduced model's step is unstable (empty: none).

    BDF2 with the frozen system implicit and the flow's departure ``(q - q_ref) N`` at the
    extrapolated states is stable where its companion matrix has no eigenvalue outside the
    unit circle.

    Parameters
    ----------
    A, N : numpy.ndarray
        The reduced system at the reference flow and its bilinear flow term.
    dt : float
        Time step [s].
    q_ref : float
        The reference flow (the unit of ``N``'s departure).
    flows : numpy.ndarray
        The flows to check.

    Returns
    -------
    list of float
        The unstable flows among ``flows``.
    """
    r = A.shape[0]
    M = la.inv(1.5 / dt * np.eye(r) - A)
    out = []
    for q in flows:
        dN = (q - q_ref) * N
        step = np.block([[M @ (2 / dt * np.eye(r) + 2 * dN), -M @ (0.5 / dt * np.eye(r) + dN)],
                         [np.eye(r), np.zeros((r, r))]])
        if np.max(np.abs(la.eigvals(step))) > 1 + 1e-9:
            out.append(float(q))
    return out


def _plain(attrs: dict) -> dict:
    return {k: v.item() if isinstance(v, np.generic) else
            v.tolist() if isinstance(v, np.ndarray) else v for k, v in attrs.items()}


def _prefixed(friction: xr.Dataset) -> xr.Dataset:
    """The friction fit's variables and coordinates under ``friction__`` names, so the reduced
    model carries the fit it evaluates."""
    inner = friction.copy()
    inner.attrs = {}
    inner = inner.rename({n: FRICTION_PREFIX + n for n in [*inner.variables]})
    return inner.rename_dims({d: FRICTION_PREFIX + d for d in inner.dims
                              if not d.startswith(FRICTION_PREFIX)})


ATTRIBUTES = ("envelope", "clutch", "friction_attrs", "time_step", "states", "q_ref",
              "contact_area", "interfaces", "sensor_tau", "cooling_flow",
              "temperature_dependent_friction")


def problems(rom: xr.Dataset) -> list[str]:
    """What keeps ``rom`` from being a whole reduced model (empty: nothing).

    Parameters
    ----------
    rom : xarray.Dataset
        A dataset of kind ``rom``.

    Returns
    -------
    list of str
        One line per missing or malformed variable or attribute.
    """
    names = ("A", "B", "N", "N_u", "C_y", "D_y", "D_oil", "input_projection", "radius", "area",
             "ring_weight")
    out = [f"variable {n!r} is missing" for n in names if n not in rom]
    out += [f"attribute {a!r} is missing" for a in ATTRIBUTES if a not in rom.attrs]
    if out:
        return out
    r, nr = rom["A"].shape[0], rom["radius"].size
    k = rom["input_projection"].shape[0]
    shapes = {"A": (r, r), "N": (r, r), "B": (r, k + 1), "N_u": (r, k + 1),
              "C_y": (nr + 1, r), "D_y": (nr + 1, nr), "D_oil": (nr + 1,),
              "input_projection": (k, nr), "area": (nr,), "ring_weight": (nr,)}
    out += [f"variable {n!r} has the shape {rom[n].shape}, expected {s}"
            for n, s in shapes.items() if rom[n].shape != s]
    out += [f"variable {n!r} is not finite everywhere" for n in names
            if not np.all(np.isfinite(rom[n].values))]
    if int(rom.attrs["states"]) != r:
        out.append(f"attribute 'states' is {rom.attrs['states']}, the matrices have {r}")
    for a in ("envelope", "clutch", "friction_attrs", "cooling_flow", "groove_flow"):
        try:
            json.loads(rom.attrs.get(a, "null"))
        except (TypeError, ValueError):
            out.append(f"attribute {a!r} is not JSON")
    if rom.attrs.get("model", "axisym") not in ("axisym", "sector3d"):
        out.append(f"attribute 'model' is {rom.attrs['model']!r}, not axisym or sector3d")
    elif rom.attrs.get("model") == "sector3d":   # written by every sector build
        out += [f"attribute {a!r} is missing" for a in ("copies", "groove_flow")
                if a not in rom.attrs]
        if "groove_flow" in rom.attrs and rom.attrs["groove_flow"] != "null":
            if "C_groove" not in rom:
                out.append("variable 'C_groove' is missing")
            elif rom["C_groove"].shape != (r,) or not np.all(np.isfinite(rom["C_groove"])):
                out.append(f"variable 'C_groove' has the shape {rom['C_groove'].shape} or is "
                           f"not finite, expected ({r},) finite")
    if not float(rom.attrs.get("copies", 1.0)) > 0:
        out.append("attribute 'copies' must be positive")
    if not float(rom.attrs["time_step"]) > 0:
        out.append("attribute 'time_step' must be positive")
    if not out and carries_friction(rom):
        try:
            friction_of(rom)
        except Exception as err:  # any damage to the stored fit
            out.append(f"its friction fit cannot be read ({type(err).__name__}: {err})")
    return out


def envelope_of(rom: xr.Dataset) -> Envelope:
    """The envelope a reduced model was built for.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`build`.

    Returns
    -------
    Envelope
    """
    return Envelope(**{k: tuple(v) for k, v in json.loads(rom.attrs["envelope"]).items()})


def carries_friction(rom: xr.Dataset) -> bool:
    """Whether a reduced model carries a friction fit (False: built without one, its friction
    a run-time input).

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`build`.

    Returns
    -------
    bool
    """
    return json.loads(rom.attrs.get("friction_attrs", "null")) is not None


def friction_of(rom: xr.Dataset) -> Friction:
    """The fitted friction a reduced model carries, as ``mu(v, T, p)``.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`build`.

    Returns
    -------
    wetclutch.simulate.Friction
        The fit, holding its edges outside the fitted range (warned, as the full model's).

    Raises
    ------
    InputError
        A reduced model built without a friction (its friction a run-time input).
    """
    if not carries_friction(rom):
        raise InputError("the reduced model was built without a friction (it serves every "
                         "material and fluid): give the friction to run it on (--friction "
                         "FIT.nc)")
    inner = [n for n in rom.variables if n.startswith(FRICTION_PREFIX)]
    ds = rom[inner].rename({n: n[len(FRICTION_PREFIX):] for n in inner})
    ds = ds.rename_dims({d: d[len(FRICTION_PREFIX):] for d in ds.dims
                         if d.startswith(FRICTION_PREFIX)})
    ds.attrs = json.loads(rom.attrs["friction_attrs"])
    return Friction(ds)
