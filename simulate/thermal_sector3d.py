r"""The 3-D sector model of paper E: grooved friction disc in 3-D, separator axisymmetric.

Domain
------
One sector of the friction disc (angle theta_d = 2 pi / sectors, periodic in theta; Eq. E.1 in
lining and core by finite volumes on a polar r-theta-z grid whose faces follow the pad edges of
the groove pattern, ``simulate.grooves``) and the same sector of the separator, axisymmetric
(section 8.1: one cell per r and z across the sector). Lining and core conduct as one body with
harmonic face conductances (E.4). Outer axial faces: -k dT/dn = alpha_z (T - T_amb)
(``axial_heat_loss``, E.3 with the conductivity); rims: E.2 with the conductivity (or fixed, as
the axisymmetric model). z runs as there: separator outer face 0, then separator, lining, core.

Grooves
-------
The groove-depth layers of the lining are oil where there is no pad. The oil conducts (k of the
fluid, so E.38's axial terms appear as conduction to the lining below and the separator above)
and stores heat; along the radial grooves it flows outwards with the centrifugal mean velocity
of Eq. E.12 (no pressure gradient; vbar = r (omega_lining + omega_separator) / 2, the groove depth
as h): q_r = rho ubar A_cs (E.39), held at its mid-radius value along the groove so that mass is
conserved, upwind from the inlet at r_in (at the start temperature). This is E.38 with its typos
corrected (DESIGN.md): the advected enthalpy q_r c_p T, and the axial terms at l - 1/2 and l + 1/2.
No flow along theta in the grooves (section E.2.2.2).

Interface on the pads
---------------------
Without a film (``hydrodynamic_torque`` off) the pad surfaces touch: temperature continuity, the
boundary-friction heat mu p_c v split by the two half-cell conductances, exactly as the
axisymmetric model (so a pattern without grooves reduces to it). With a film
(``hydrodynamic_torque`` on: the mean film thickness of the flow factors at the force-balanced
separation, or ``h_film``), each pad cell carries the quadratic film profile E.17 with the surface
temperatures T_fl, T_sd and the mean T_m as unknowns: the wall fluxes E.19/E.20 with the boundary-
friction heat split by conductivity (E.15, E.16), and the film energy E.14 averaged across the
film: conduction E.23, shear heating tau U (E.24's Couette term; tau from the flow factors, E.35)
and convection along theta. The grid turns with the friction disc, in which the film is steady: the
lining is at rest and the separator slides at U = r (omega_separator - omega_lining); the theta-
convection of the quadratic profile carries the enthalpy rho c_p h U (T_m / 2 + (T_sd - T_fl) / 12)
per unit r (E.22's Couette term, whose printed factor 1/120 is 1/12: a uniform temperature must be
carried at the mean velocity), upwind, entering each pad from the groove before it at the groove's
temperature and leaving into the groove after it (the film's mass crosses the groove through its
top oil cells, so no cell gains or loses oil). E.22's pressure and centrifugal terms and the
compression term E.25 vanish with the homogenized pressure of parallel pads (about 1 Pa; the
centrifugal film velocity is about 5 um/s) and are left out.

Torque and time stepping
------------------------
Boundary torque E.36 over the pads at the contact pressure (axial force - film load over the pad
area) with mu at each pad cell's contact temperature (the surfaces' mean with a film), film torque
E.35, total E.37. BDF2 as the axisymmetric model, friction, viscosity and groove flow at the
linearly extrapolated temperatures; the matrix changes with the speeds and is factorised each
step. Energies (J, whole disc): generated (friction + film shear), absorbed (solids and groove
oil), oil (groove outflow), boundary (faces and rims): generated = absorbed + oil + boundary.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .config import LAYERS, ClutchConfig
from .duty import DutyCycle
from .flow_factors import FlowFactors
from .grooves import PadPattern
from .reynolds import force_balance
from .thermal_axisym import Grid, MuFunc, Result, thermocouple_node, thermocouple_weights


@dataclass
class SectorGrid:
    """Cells of the sector: theta and r shared by all layers; z for all layers (separator
    first); ``pad`` marks the interface cells on a pad; ``oil`` the friction-disc cells that are
    groove oil; ``radial_groove`` the theta columns of the radial grooves."""

    theta_faces: np.ndarray
    r_faces: np.ndarray
    z_faces: np.ndarray
    layer: np.ndarray          # per z cell: 0 separator, 1 lining, 2 core
    n_sd: int
    pad: np.ndarray            # (nr, ntheta) bool
    oil: np.ndarray            # (nz_disc, nr, ntheta) bool
    radial_groove: np.ndarray  # (ntheta,) bool
    sector_angle: float

    @property
    def theta(self):
        return 0.5 * (self.theta_faces[1:] + self.theta_faces[:-1])

    @property
    def r(self):
        return 0.5 * (self.r_faces[1:] + self.r_faces[:-1])

    @property
    def z(self):
        return 0.5 * (self.z_faces[1:] + self.z_faces[:-1])

    @property
    def area(self) -> np.ndarray:
        """(nr, ntheta) face areas in the r-theta plane [m2]."""
        return np.outer(np.diff(self.r_faces**2) / 2, np.diff(self.theta_faces))

    def axisym(self, cfg: ClutchConfig) -> Grid:
        """The r-z grid of the same cells (for the thermocouple and the reduction test)."""
        mats = [cfg.materials[name] for name in LAYERS]
        k = np.array([mats[i].k for i in self.layer])
        rho_cp = np.array([mats[i].rho * mats[i].cp for i in self.layer])
        return Grid(self.r_faces, self.r, self.z_faces, self.z, np.diff(self.z_faces),
                    self.layer, k, rho_cp, self.n_sd)


def _segments(bounds: list[float], cells: list[int]) -> np.ndarray:
    faces = [bounds[0]]
    for a, b, n in zip(bounds[:-1], bounds[1:], cells, strict=True):
        faces += list(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(faces)


def make_grid(cfg: ClutchConfig, pattern: PadPattern | None, *, pad_cells_r: int = 4,
              pad_cells_theta: int = 6, theta_cells: int = 4) -> SectorGrid:
    """The sector grid of ``cfg`` with the groove ``pattern`` (None: no grooves, ``theta_cells``
    uniform cells and cfg's ``nr`` uniform rings, the axisymmetric model's r grid)."""
    nz = cfg.nz
    if pattern is None:
        angle = 2 * math.pi / cfg.grooves["sectors"]
        theta_faces = np.linspace(0.0, angle, theta_cells + 1)
        r_faces = np.linspace(cfg.r_in, cfg.r_out, cfg.nr + 1)
        pad = np.ones((cfg.nr, theta_cells), bool)
        radial = np.zeros(theta_cells, bool)
        groove_depth = 0.0
    else:
        angle = pattern.sector_angle
        pads = pattern.radial_pads()
        size = (pads[0][1] - pads[0][0]) / pad_cells_r
        bounds = [cfg.r_in] + [r for p in pads for r in p] + [cfg.r_out]
        cells = [max(1, round((b - a) / size))
                 for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        for k in range(1, len(cells), 2):
            cells[k] = pad_cells_r
        r_faces = _segments(bounds, cells)
        n_groove = max(1, round(pattern.groove_angle / (pattern.pad_angle / pad_cells_theta)))
        tb, tc = [0.0], []
        for _ in range(pattern.pads_theta):
            tb += [tb[-1] + pattern.pad_angle, tb[-1] + pattern.pad_angle + pattern.groove_angle]
            tc += [pad_cells_theta, n_groove]
        theta_faces = _segments(tb, tc)
        rc = 0.5 * (r_faces[1:] + r_faces[:-1])
        tcen = 0.5 * (theta_faces[1:] + theta_faces[:-1])
        in_r = np.zeros(rc.size, bool)
        for r0, r1 in pads:
            in_r |= (rc > r0) & (rc < r1)
        radial = np.zeros(tcen.size, bool)
        for k in range(pattern.pads_theta):
            start = k * angle / pattern.pads_theta
            radial |= (tcen > start + pattern.pad_angle) & (tcen < start + pattern.pad_angle
                                                            + pattern.groove_angle)
        pad = in_r[:, None] & ~radial[None, :]
        groove_depth = pattern.groove_depth
        if groove_depth >= cfg.thickness["lining"]:
            raise ValueError("groove pattern: the grooves are deeper than the lining")
    z_faces, layer = [0.0], []
    for idx, name in enumerate(LAYERS):
        t, n = cfg.thickness[name], nz[name]
        if name == "lining" and groove_depth > 0:
            n_g = max(1, min(n - 1, round(n * groove_depth / t)))
            bounds = [0.0, groove_depth, t]
            local = _segments(bounds, [n_g, max(1, n - n_g)])[1:]
            n = local.size
        else:
            local = t * np.arange(1, n + 1) / n
        z_faces += list(z_faces[-1] + local)
        layer += [idx] * n
    z_faces, layer = np.array(z_faces), np.array(layer)
    n_sd = int(np.sum(layer == 0))
    zc = 0.5 * (z_faces[1:] + z_faces[:-1])[n_sd:]
    in_groove = zc < z_faces[n_sd] + groove_depth - 1e-12
    oil = in_groove[:, None, None] & ~pad[None, :, :]
    return SectorGrid(theta_faces, r_faces, z_faces, layer, n_sd, pad, oil, radial, angle)


class _Builder:
    """Sparse matrix entries collected as COO triplets."""

    def __init__(self, n: int):
        self.n, self.rows, self.cols, self.vals = n, [], [], []

    def add(self, rows, cols, vals):
        rows, cols = np.broadcast_arrays(np.asarray(rows).ravel(), np.asarray(cols).ravel())
        self.rows.append(rows)
        self.cols.append(cols)
        self.vals.append(np.broadcast_to(np.asarray(vals, float).ravel(), rows.shape))

    def couple(self, a, b, G):
        """Conductance G between unknowns a and b (symmetric, conservative)."""
        self.add(a, a, G)
        self.add(b, b, G)
        self.add(a, b, -np.asarray(G))
        self.add(b, a, -np.asarray(G))

    def matrix(self) -> sp.csr_matrix:
        if not self.rows:
            return sp.csr_matrix((self.n, self.n))
        return sp.csr_matrix((np.concatenate(self.vals), (np.concatenate(self.rows),
                                                         np.concatenate(self.cols))),
                             shape=(self.n, self.n))


@dataclass
class _System:
    """The assembled model: capacities, the fixed conduction operator and the pieces that the
    speeds, the film and the groove flow scale."""

    C: np.ndarray
    K: sp.csr_matrix            # conduction, boundaries, the interface without film
    boundary_G: np.ndarray      # (4, n): separator face, core face, r_in, r_out
    idx_sd: np.ndarray          # (n_sd, nr)
    idx_fd: np.ndarray          # (nz_fd, nr, ntheta)
    film: dict | None           # film unknowns and operators
    groove_cells: np.ndarray    # flat indices of the radial-groove oil cells, (layers, nr, cols)
    groove_q: np.ndarray        # their flow per unit ubar [m3 s-1 per m s-1], per (layer, col)
    w_sd: np.ndarray            # contact mode: share of the pad heat to the separator, (nr, nth)
    g_sum: np.ndarray           # contact mode: G_sd + G_fl per pad cell
    g_sd: np.ndarray            # separator half-cell conductance of each interface cell
    g_fd: np.ndarray            # friction-disc half-cell conductance of each interface cell


def _assemble(cfg: ClutchConfig, g: SectorGrid, with_film: bool, rho_cp_oil: float) -> _System:
    nz_sd, nr, nt = g.n_sd, g.r.size, g.theta.size
    nz_fd = g.z.size - nz_sd
    idx_sd = np.arange(nz_sd * nr).reshape(nz_sd, nr)
    idx_fd = nz_sd * nr + np.arange(nz_fd * nr * nt).reshape(nz_fd, nr, nt)
    n_solid = nz_sd * nr + nz_fd * nr * nt
    n_pad = int(g.pad.sum())
    n = n_solid + (3 * n_pad if with_film else 0)
    dz = np.diff(g.z_faces)
    dr, dth = np.diff(g.r_faces), np.diff(g.theta_faces)
    r = g.r
    fl = cfg.fluid
    mats = [cfg.materials[name] for name in LAYERS]
    k_z = np.array([mats[i].k for i in g.layer])
    rc_z = np.array([mats[i].rho * mats[i].cp for i in g.layer])
    # friction-disc properties per cell (oil in the grooves)
    k_fd = np.broadcast_to(k_z[nz_sd:, None, None], g.oil.shape).copy()
    rc_fd = np.broadcast_to(rc_z[nz_sd:, None, None], g.oil.shape).copy()
    k_fd[g.oil], rc_fd[g.oil] = fl.k, rho_cp_oil
    ring = np.diff(g.r_faces**2) / 2 * g.sector_angle    # separator ring areas of the sector
    area = g.area
    C = np.zeros(n)
    C[idx_sd] = rc_z[:nz_sd, None] * dz[:nz_sd, None] * ring[None, :]
    C[idx_fd] = rc_fd * dz[nz_sd:, None, None] * area[None]
    b = _Builder(n)
    # separator: r and z conduction
    for j in range(nz_sd):
        G = k_z[j] * g.r_faces[1:-1] * g.sector_angle * dz[j] / np.diff(r)
        b.couple(idx_sd[j, :-1], idx_sd[j, 1:], G)
    for j in range(nz_sd - 1):
        G = ring / (dz[j] / (2 * k_z[j]) + dz[j + 1] / (2 * k_z[j + 1]))
        b.couple(idx_sd[j], idx_sd[j + 1], G)
    # friction disc: theta (periodic), r and z, harmonic across materials
    dz_fd = dz[nz_sd:, None, None]
    arc = r[None, :, None] * dth[None, None, :]
    half_t = arc / (2 * k_fd)
    G = dr[None, :, None] * dz_fd / (half_t + np.roll(half_t, -1, axis=2))
    b.couple(idx_fd, np.roll(idx_fd, -1, axis=2), G)
    half_r = dr[None, :, None] / (2 * k_fd)
    G = g.r_faces[None, 1:-1, None] * dth[None, None, :] * dz_fd / (half_r[:, :-1] + half_r[:, 1:])
    b.couple(idx_fd[:, :-1], idx_fd[:, 1:], G)
    half_z = dz_fd / (2 * k_fd)
    b.couple(idx_fd[:-1], idx_fd[1:], area[None] / (half_z[:-1] + half_z[1:]))
    # interface: separator's last cell against the disc's first
    g_sd = k_z[nz_sd - 1] * area / (dz[nz_sd - 1] / 2)
    g_fd = k_fd[0] * area / (dz[nz_sd] / 2)
    sep = np.broadcast_to(idx_sd[-1][:, None], (nr, nt))
    series = g_sd * g_fd / (g_sd + g_fd)
    # every cell touches the separator through the two half cells, except pads with a film
    # (the film's unknowns join them, ``_film_operators``)
    direct = ~g.pad if with_film else np.ones_like(g.pad)
    b.couple(sep[direct], idx_fd[0][direct], series[direct])
    # boundaries
    bG = np.zeros((4, n))
    alpha_z = cfg.effects.get("axial_heat_loss", {}).get("alpha_z", 0.0)
    if alpha_z > 0:
        bG[0, idx_sd[0]] = ring / (1 / alpha_z + dz[0] / (2 * k_z[0]))
        bG[1, idx_fd[-1].ravel()] = (area / (1 / alpha_z + dz[-1] / (2 * k_fd[-1]))).ravel()
    for face, i in ((2, 0), (3, nr - 1)):
        rf = g.r_faces[0] if i == 0 else g.r_faces[-1]
        half = dr[i] / 2
        area_sd = rf * g.sector_angle * dz[:nz_sd]
        area_fd = rf * dth[None, :] * dz[nz_sd:, None]
        if cfg.radial_boundary == "fixed":
            bG[face, idx_sd[:, i]] = k_z[:nz_sd] * area_sd / half
            bG[face, idx_fd[:, i, :]] = k_fd[:, i, :] * area_fd / half
        elif cfg.alpha_r > 0:
            bG[face, idx_sd[:, i]] = area_sd / (1 / cfg.alpha_r + half / k_z[:nz_sd])
            bG[face, idx_fd[:, i, :]] = area_fd / (1 / cfg.alpha_r + half / k_fd[:, i, :])
    K = b.matrix() + sp.diags(bG.sum(axis=0))
    film = _film_operators(g, idx_sd, idx_fd, n_solid, g_sd, g_fd, cfg) if with_film else None
    # radial-groove oil cells: a column per (oil layer, groove theta cell), along r
    layers = np.flatnonzero(g.oil[:, :, g.radial_groove].any(axis=(1, 2))) \
        if g.radial_groove.any() else np.array([], int)
    cols = np.flatnonzero(g.radial_groove)
    cells = idx_fd[np.ix_(layers, np.arange(nr), cols)]            # (layers, nr, cols)
    r_mid = 0.5 * (g.r_faces[0] + g.r_faces[-1])
    q = dz[nz_sd + layers][:, None] * r_mid * dth[cols][None, :]   # A_cs per unit ubar
    return _System(C, K.tocsr(), bG, idx_sd, idx_fd, film, cells, q,
                   g_sd / (g_sd + g_fd), g_sd + g_fd, g_sd, g_fd)


def _film_operators(g: SectorGrid, idx_sd, idx_fd, n_solid, g_sd, g_fd, cfg) -> dict:
    """Film unknowns (T_fl, T_sd, T_m per pad cell) and the operators: wall conduction through
    the solids' half cells (fixed), film conduction per unit k/h, theta convection per unit
    rho c_p h U for either sign of U."""
    nr, nt = g.pad.shape
    n_pad = int(g.pad.sum())
    ia = np.full((nr, nt), -1)
    ia[g.pad] = n_solid + np.arange(n_pad)
    ib = np.where(g.pad, ia + n_pad, -1)
    im = np.where(g.pad, ia + 2 * n_pad, -1)
    n = n_solid + 3 * n_pad
    sep = np.broadcast_to(idx_sd[-1][:, None], (nr, nt))
    top = idx_fd[0]
    p = g.pad
    walls = _Builder(n)
    walls.couple(ia[p], top[p], g_fd[p])
    walls.couple(ib[p], sep[p], g_sd[p])
    area = g.area
    cond = _Builder(n)     # times k / h: -(k A / h) (6 T_m - 4 T_a - 2 T_b) etc. as K rows
    A = area[p]
    cond.add(ia[p], ia[p], 4 * A)
    cond.add(ia[p], ib[p], 2 * A)
    cond.add(ia[p], im[p], -6 * A)
    cond.add(ib[p], ib[p], 4 * A)
    cond.add(ib[p], ia[p], 2 * A)
    cond.add(ib[p], im[p], -6 * A)
    cond.add(im[p], im[p], 12 * A)
    cond.add(im[p], ia[p], -6 * A)
    cond.add(im[p], ib[p], -6 * A)
    # theta convection: enthalpy flux through the face after cell k, per unit rho c_p h U / r,
    # F = r dr U (T_m / 2 + (T_b - T_a) / 12) of the upstream cell (the film's mean velocity
    # is U / 2); across a groove the film's mass flows on through the groove's top oil cells
    # (at their temperature), so every cell keeps its mass
    dr = np.diff(g.r_faces)
    weight = (g.r * dr)[:, None] * np.ones((1, nt))
    adv = {}
    for sign in (1, -1):
        m = _Builder(n)
        for k in range(nt):
            up, down = (k, (k + 1) % nt) if sign > 0 else ((k + 1) % nt, k)
            for i in np.flatnonzero(g.pad.any(axis=1)):
                w = weight[i, k]           # times rho c_p h |U| / r; sign: U along +theta
                if g.pad[i, up]:
                    terms = [(im[i, up], 0.5 * w), (ib[i, up], w / 12), (ia[i, up], -w / 12)]
                else:
                    terms = [(top[i, up], 0.5 * w)]
                src = im[i, up] if g.pad[i, up] else top[i, up]
                dst = im[i, down] if g.pad[i, down] else top[i, down]
                for col, c in terms:
                    m.add(src, col, c)    # leaves the upstream cell
                    m.add(dst, col, -c)   # enters the downstream one
        adv[sign] = m.matrix()
    return {"ia": ia, "ib": ib, "im": im, "walls": walls.matrix(), "cond": cond.matrix(),
            "adv": adv}


@dataclass
class SectorResult(Result):
    """A ``Result`` with the sector grid and 3-D fields: ``disc_fields`` (z, r, theta) of the
    friction disc; ``fields`` (z, r) are the separator and the disc's theta-mean, as the
    axisymmetric model's."""

    sector: SectorGrid | None = None
    disc_fields: dict | None = None


def simulate(cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *, dt: float | None = None,
             field_times: tuple[float, ...] = (), progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None, grooves: bool = True,
             pad_cells_r: int = 4, pad_cells_theta: int = 6, theta_cells: int = 4
             ) -> SectorResult:
    """Simulate ``duty`` on the sector model of ``cfg`` with boundary friction ``mu(v, T, p)``.

    Parameters
    ----------
    cfg : ClutchConfig
        Clutch, effects, grid (nz per layer; nr for a disc without grooves) and groove pattern.
    duty : DutyCycle
        Slip [rad/s], axial force [N], separator speed [rad/s], start temperature [degC].
    mu : callable
        Friction coefficient at sliding speed [m/s], temperature [degC], contact pressure [Pa].
    dt : float, optional
        Time step [s] (default ``cfg.dt``).
    field_times : tuple of float
        Times [s] at which to keep the 3-D temperature field.
    flow_factors : FlowFactors, optional
        With ``hydrodynamic_torque``: the film from the lining's flow factors.
    grooves : bool
        False: pads cover the whole disc (``theta_cells`` uniform cells), the reduction to the
        axisymmetric model.
    pad_cells_r, pad_cells_theta : int
        Cells across a pad; grooves get cells of about the same size.
    """
    eff = cfg.effects
    pattern = cfg.pattern if grooves else None
    if flow_factors is not None and pattern is None:
        raise ValueError("the film from flow factors is solved on the pads of the groove "
                         "pattern: use grooves=True")
    g = make_grid(cfg, pattern, pad_cells_r=pad_cells_r, pad_cells_theta=pad_cells_theta,
                  theta_cells=theta_cells)
    hydro = eff.get("hydrodynamic_torque")
    fl = cfg.fluid
    T0 = duty.start_temperature
    rho_oil = fl.rho_40 * (1 - fl.expansion * (T0 - 40.0))
    sysm = _assemble(cfg, g, hydro is not None, rho_oil * fl.cp)
    nz_sd, nr, nt = g.n_sd, g.r.size, g.theta.size
    n = sysm.C.size
    pad = g.pad
    area = g.area
    copies = 2 * math.pi / g.sector_angle            # sectors in the disc
    pad_area = float(area[pad].sum()) * copies
    rr = np.broadcast_to(g.r[:, None], (nr, nt))
    load = eff.get("load_dependent_friction")
    p_ref = load.get("p_ref") if load else None
    if load and p_ref is None:
        p_ref = float(duty.axial_force[0]) / pad_area
    lag = eff.get("thermocouple_lag", {}).get("tau", 0.0)
    t_amb = eff.get("axial_heat_loss", {}).get("T_amb") or T0
    sump = eff.get("sump_heating")
    oil_capacity = rho_oil * fl.cp * sump["V_sump"] if sump else np.inf
    warn_list = []
    if "interface_cooling_flow" in eff:
        warn_list.append("interface_cooling_flow (Eq. A.12) is not used by the sector model: "
                         "the grooves carry the oil (Eq. E.39)")
    k_fl, k_sd = cfg.materials["lining"].k, cfg.materials["separator"].k
    share_fl = k_fl / (k_fl + k_sd)                  # E.15/E.16
    depth = pattern.groove_depth if pattern is not None else 0.0

    step = float(dt or cfg.dt)
    nsteps = max(int(np.ceil(duty.duration / step - 1e-9)), 1)
    step = duty.duration / nsteps
    times = duty.time[0] + step * np.arange(nsteps + 1)
    slip_t, force_t = duty.at(times)
    separator_t = duty.separator_at(times)
    weights = thermocouple_weights(cfg, g.axisym(cfg))

    T = np.full(n, T0)
    T_prev = T.copy()
    Tc = Tc_prev = np.full(int(pad.sum()), T0)       # contact temperature of the pad cells
    Tm = Tm_prev = Tc.copy()
    T_sump, reading = T0, T0
    names = ("torque", "torque_boundary", "torque_hydrodynamic", "temperature",
             "temperature_node", "interface_temperature_max", "interface_temperature_mean",
             "sump_temperature", "energy_generated", "energy_absorbed", "energy_oil",
             "energy_boundary", "energy_sump", "cooling_flow", "friction_mean", "separation",
             "film_load", "film_thickness", "pad_temperature_mean", "pad_temperature_max",
             "groove_temperature_mean", "core_temperature_mean")
    out = {k: np.zeros(nsteps + 1) for k in names}
    for key in ("separation", "film_load", "film_thickness"):
        out[key][:] = np.nan
    for key in ("temperature", "temperature_node", "interface_temperature_max",
                "interface_temperature_mean", "sump_temperature", "pad_temperature_mean",
                "pad_temperature_max", "groove_temperature_mean", "core_temperature_mean"):
        out[key][0] = T0
    fields, disc_fields = {}, {}
    dth = np.diff(g.theta_faces)
    wanted = sorted(field_times)
    oil_cells = sysm.idx_fd[g.oil]
    core = sysm.idx_fd[g.layer[nz_sd:] == 2]
    sep_ring = sysm.idx_sd[-1]
    top = sysm.idx_fd[0]
    film = sysm.film
    e_gen = e_oil = e_bnd = 0.0
    cell_T_ref = sysm.boundary_G.T
    groove = sysm.groove_cells

    def surface(Tv, Q):
        """Interface temperatures (nr, nt): pads (contact or film mean) and groove tops."""
        Ts = (sysm.g_sd * Tv[np.broadcast_to(sep_ring[:, None], (nr, nt))]
              + sysm.g_fd * Tv[top]) / sysm.g_sum
        if film is None:
            Ts[pad] += Q / sysm.g_sum[pad]
        else:
            Ts[pad] = 0.5 * (Tv[film["ia"][pad]] + Tv[film["ib"][pad]])
        return Ts

    Ts = np.full((nr, nt), T0)
    for s in range(1, nsteps + 1):
        t = times[s]
        slip, force = float(slip_t[s]), float(force_t[s])
        w_sep = float(separator_t[s])
        w_lin = w_sep + slip
        extrapolate = s > 1
        Tc_est = 2 * Tc - Tc_prev if extrapolate else Tc
        T_mu = Tc_est if "temperature_dependent_friction" in eff else np.full(Tc.size, T0)
        v = rr[pad] * slip
        film_load = 0.0
        h = None
        if hydro:
            Tm_est = 2 * Tm - Tm_prev if extrapolate else Tm
            eta = fl.eta_40 * np.exp(-fl.viscosity_beta * (Tm_est - 40.0))
            if flow_factors is not None:
                lands = force_balance(cfg.pattern, flow_factors, force,
                                      float(np.average(eta, weights=area[pad])), w_lin, w_sep,
                                      rho_oil, net_area=pad_area)
                film_load, h = lands.load, lands.mean_gap
                shear_factor = float(flow_factors.shear_factor(lands.separation))
                out["separation"][s], out["film_load"][s] = lands.separation, lands.load
            else:
                h = hydro["h_film"]
                shear_factor = 1 / h
            out["film_thickness"][s] = h
            tau = eta * v * shear_factor
        p_c = max(force - film_load, 0.0) / pad_area
        mu_c = np.asarray(mu(v, T_mu, np.full(v.size, p_c)), dtype=float)
        if load and load["n"] != 0.0:
            mu_c = mu_c * (p_c / p_ref) ** (-load["n"])
        Q = mu_c * p_c * v * area[pad]                # W per pad cell
        b = np.zeros(n)
        A = sysm.K.copy()
        if film is None:
            np.add.at(b, np.broadcast_to(sep_ring[:, None], (nr, nt))[pad],
                      sysm.w_sd[pad] * Q)
            np.add.at(b, top[pad], (1 - sysm.w_sd[pad]) * Q)
            S = np.zeros(Q.size)
        else:
            S = tau * v * area[pad]                   # film shear heat per pad cell
            b[film["ia"][pad]] += share_fl * Q
            b[film["ib"][pad]] += (1 - share_fl) * Q
            b[film["im"][pad]] += S
            A = A + film["walls"] + (fl.k / h) * film["cond"]
            dw = w_sep - w_lin
            if dw != 0:
                A = A + (rho_oil * fl.cp * h * abs(dw)) * film["adv"][1 if dw > 0 else -1]
        q_oil = 0.0
        if groove.size:
            T_g = float(T[groove].mean()) if s > 1 else T0
            eta_g = fl.eta_40 * np.exp(-fl.viscosity_beta * (T_g - 40.0))
            r_mid = 0.5 * (g.r_faces[0] + g.r_faces[-1])
            vbar = r_mid * 0.5 * (w_lin + w_sep)
            ubar = depth**2 / (12 * eta_g) * rho_oil * vbar**2 / r_mid       # E.12
            flow = ubar * sysm.groove_q * rho_oil * fl.cp                    # W/K, (layer, col)
            q_oil = float(ubar * sysm.groove_q.sum())
            cells = groove.transpose(0, 2, 1).reshape(-1, nr)                # lines along r
            f = np.repeat(flow.ravel(), nr)
            up = np.c_[np.full((cells.shape[0], 1), -1), cells[:, :-1]].ravel()
            here = cells.ravel()
            adv = sp.csr_matrix((f, (here, here)), shape=(n, n))
            inner = up >= 0
            adv = adv + sp.csr_matrix((-f[inner], (here[inner], up[inner])), shape=(n, n))
            A = A + adv
            b[cells[:, 0]] += flow.ravel() * T0
        T_ref = np.array([t_amb, t_amb, T0, T_sump])
        b += cell_T_ref @ T_ref
        coef, hist = (1.0, sysm.C * T / step) if s == 1 else \
            (1.5, sysm.C * (2 * T - 0.5 * T_prev) / step)
        A = (A + sp.diags(coef * sysm.C / step)).tocsc()
        T_new = spla.splu(A).solve(b + hist)
        T_prev, T = T, T_new
        Ts = surface(T, Q)
        Tc_prev, Tc = Tc, Ts[pad].copy()
        if film is not None:
            Tm_prev, Tm = Tm, T[film["im"][pad]].copy()
        bnd_flux = sysm.boundary_G * (T[None, :] - T_ref[:, None])
        e_gen += float(Q.sum() + S.sum()) * step
        if groove.size:
            last = groove.transpose(0, 2, 1).reshape(-1, nr)[:, -1]
            p_oil = float(np.sum(flow.ravel() * (T[last] - T0)))
        else:
            p_oil = 0.0
        e_oil += p_oil * step
        e_bnd += float(bnd_flux.sum()) * step
        if sump:
            T_sump += (p_oil + float(bnd_flux[3].sum())) * copies * step / oil_capacity
        ring_T = np.sum(Ts * area, axis=1) / area.sum(axis=1)   # separator surface per ring
        node = thermocouple_node(T, sysm.idx_sd, ring_T, weights)
        reading = node if lag == 0 else reading + (1 - np.exp(-step / lag)) * (node - reading)
        scale = cfg.interfaces * copies
        torque_b = float(np.sum(mu_c * p_c * rr[pad] * area[pad]))
        torque_h = float(np.sum(tau * rr[pad] * area[pad])) if hydro else 0.0
        out["torque_boundary"][s] = scale * torque_b
        out["torque_hydrodynamic"][s] = scale * torque_h
        out["torque"][s] = scale * (torque_b + torque_h)
        out["temperature"][s] = reading
        out["temperature_node"][s] = node
        out["interface_temperature_max"][s] = float(Ts.max())
        out["interface_temperature_mean"][s] = float(np.sum(Ts * area) / area.sum())
        out["pad_temperature_mean"][s] = float(np.average(Tc, weights=area[pad]))
        out["pad_temperature_max"][s] = float(Tc.max())
        out["groove_temperature_mean"][s] = float(np.average(T[oil_cells], weights=sysm.C[
            oil_cells])) if oil_cells.size else np.nan
        out["core_temperature_mean"][s] = float(np.average(T[core], weights=sysm.C[core]))
        out["sump_temperature"][s] = T_sump
        out["energy_generated"][s] = scale * e_gen
        out["energy_absorbed"][s] = scale * float(sysm.C @ (T - T0))
        out["energy_oil"][s] = scale * e_oil
        out["energy_boundary"][s] = scale * e_bnd
        out["energy_sump"][s] = (T_sump - T0) * (oil_capacity if sump else 0.0)
        out["cooling_flow"][s] = q_oil * copies
        out["friction_mean"][s] = float(np.average(mu_c, weights=area[pad]))
        while wanted and wanted[0] <= t + 1e-9 and wanted[0] > t - step + 1e-9:
            key = float(wanted.pop(0))
            disc = T[sysm.idx_fd]
            fields[key] = np.vstack([T[sysm.idx_sd], np.average(disc, axis=2, weights=dth)])
            disc_fields[key] = disc.copy()
        if progress is not None:
            progress(t / times[-1])
    for key in ("torque", "torque_boundary", "torque_hydrodynamic", "cooling_flow",
                "friction_mean", "separation", "film_load", "film_thickness"):
        out[key][0] = out[key][1]
    out["slip_speed"], out["axial_force"] = slip_t, force_t
    if hasattr(mu, "warnings"):
        warn_list += list(mu.warnings)
    return SectorResult(times, out, fields, g.axisym(cfg), step, nsteps, warn_list, g,
                        disc_fields)

