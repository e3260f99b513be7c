r"""The 3-D sector model of paper E: grooved friction disc in 3-D, separator axisymmetric.

Domain
------
One sector of the friction disc (angle theta_d = 2 pi / sectors, periodic in theta; Eq. E.1 in
lining and core by finite volumes on a polar r-theta-z grid whose faces follow the pad edges of
the groove pattern, ``wetclutch.simulate.film``) and the same sector of the separator, axisymmetric
(section 8.1: one cell per r and z across the sector). Lining and core conduct as one body with
harmonic face conductances (E.4). Outer axial faces: -k dT/dn = alpha_z (T - T_amb) (an
effect's ``axial_faces`` hook, E.3 with the conductivity); rims: E.2 with the conductivity (or
fixed, as the axisymmetric model). z runs as there: separator outer face 0, then separator,
lining, core.

Grooves
-------
The groove-depth layers of the lining are oil where there is no pad. The oil conducts (k of the
fluid, so E.38's axial terms appear as conduction to the lining below and the separator above)
and stores heat; along the radial grooves it flows outwards with the centrifugal mean velocity
of Eq. E.12 (no pressure gradient; vbar = r (omega_lining + omega_separator) / 2, the groove depth
as h): q_r = rho ubar A_cs (E.39), held at its mid-radius value along the groove so that mass is
conserved, upwind from the inlet at r_in (at the start temperature). This is E.38 with its typos
corrected: the advected enthalpy q_r c_p T, and the axial terms at l - 1/2 and l + 1/2.
No flow along theta in the grooves (section E.2.2.2).

Interface on the pads
---------------------
Without a film (no effect with the ``film`` hook) the pad surfaces touch: temperature
continuity, the boundary-friction heat mu p_c v split by the two half-cell conductances, exactly
as the axisymmetric model (so a pattern without grooves reduces to it). With a film (an effect's
``film`` hook: the mean film thickness of the flow factors at the force-balanced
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
E.35, total E.37. BDF2 as the axisymmetric model, friction and viscosity at the linearly
extrapolated temperatures, the groove flow at the groove oil's last temperature (first order in
time there; it changes slowly); the transport along the grooves and of the film along theta is
first-order upwind in space. Energies (J, whole disc): generated (friction + film shear),
absorbed (solids and groove oil), oil (groove outflow), boundary (faces and rims): generated =
absorbed + oil + boundary.

Linear solves
-------------
A step's matrix is the BDF2 matrix K + 1.5 C / dt (with the film's conduction and convection)
plus the groove flow ubar A_g. The BDF2 matrix is factorised once (a minimum-degree order on
A + A^T, half the fill of the column order) and kept: the groove flow, which changes every step
with the speeds and the oil's viscosity, acts on the 96 groove oil cells only (the default grid)
and enters each solve exactly through the Woodbury identity on that factorisation (its small
system I + ubar F S by the product form of its Neumann series). What else differs from the
factorised matrix (the first step's backward Euler, the film's thickness and speed) is
corrected by sweeps x += P^-1 (b - A x) on it until the correction is below ``SOLVE_TOL``; a
contraction slower than ``SLOW`` per sweep factorises the step's matrix anew. Pads touching,
every step after the first is one exact solve.

Two interface temperatures (ours; the thesis has one)
-----------------------------------------------------
A contact conductance h_c between the separator's and the lining's surfaces (an effect's
``interface_contact`` hook) acts on the pads touching exactly as in the axisymmetric model
(``wetclutch.simulate.thermal``: the heat generated midway through the contact's resistance,
each half cell in series with half of it, per pad cell's area), in the factorised matrix; the
groove tops (oil against the separator) keep their conduction. With a film the film's own
conduction (E.23) between its two surfaces is the contact's, so the two are refused together.

Equation, table, figure and paper (A-E) numbers are those of Marklund (2008).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from wetclutch.simulate._clutch import LAYERS, ClutchConfig
from wetclutch.simulate._duty import DutyCycle
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.film._grooves import PadPattern
from wetclutch.simulate.thermal import _core as core
from wetclutch.simulate.thermal._axisym import Grid, thermocouple_node, thermocouple_weights
from wetclutch.simulate.thermal._core import Advance, MuFunc, Result, Step
from wetclutch.simulate.thermal.effects._base import MODEL_HOOKS
from wetclutch.wcdata import InputError


@dataclass
class SectorGrid:
    """Cells of the sector: theta and r shared by all layers; z for all layers (separator
    first); ``pad`` marks the interface cells on a pad; ``oil`` the friction-disc cells that are
    groove oil; ``radial_groove`` the theta columns of the radial grooves.

    Parameters
    ----------
    theta_faces : numpy.ndarray
        Angles of the cell faces in the sector [rad], from 0 to ``sector_angle``.
    r_faces : numpy.ndarray
        Radii of the cell faces [m] (following the pad edges).
    z_faces : numpy.ndarray
        Heights of the cell faces from the separator's outer face [m].
    layer : numpy.ndarray
        Layer of each z cell: 0 separator, 1 lining, 2 core.
    n_sd : int
        Number of separator cells along z.
    pad : numpy.ndarray
        (nr, ntheta) bool: the interface cell is on a pad.
    oil : numpy.ndarray
        (nz_disc, nr, ntheta) bool: the friction-disc cell is groove oil.
    radial_groove : numpy.ndarray
        (ntheta,) bool: the theta column is a radial groove.
    sector_angle : float
        Angle of the sector [rad].
    """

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
        """The r-z grid of the same cells (for the thermocouple and the reduction test).

        Parameters
        ----------
        cfg : wetclutch.simulate.ClutchConfig
            The layers' materials.

        Returns
        -------
        wetclutch.simulate.thermal._axisym.Grid
        """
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
              pad_cells_theta: int = 6, theta_cells: int = 4, refine: int = 1) -> SectorGrid:
    """The sector grid of ``cfg`` with the groove ``pattern`` (None: no grooves, ``theta_cells``
    uniform cells and cfg's ``nr`` uniform rings, the axisymmetric model's r grid); ``refine``
    splits every r and theta cell of it into that many (a geometric refinement, z unchanged).

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Geometry, materials and cell counts (``nz`` per layer; ``nr`` without grooves).
    pattern : wetclutch.simulate.film._grooves.PadPattern or None
        The groove pattern; None: a disc without grooves.
    pad_cells_r, pad_cells_theta : int
        Cells across a pad along r and theta; the grooves get cells of about the same size.
    theta_cells : int
        Cells along theta of a disc without grooves.
    refine : int
        Splits every r and theta cell into that many.

    Returns
    -------
    SectorGrid

    Raises
    ------
    ValueError
        Grooves as deep as the lining or deeper, or a pattern without room for its pads.
    """
    nz = cfg.nz
    if pattern is None:
        angle = 2 * math.pi / cfg.grooves["sectors"]
        theta_cells, nr = theta_cells * refine, cfg.nr * refine
        theta_faces = np.linspace(0.0, angle, theta_cells + 1)
        r_faces = np.linspace(cfg.r_in, cfg.r_out, nr + 1)
        pad = np.ones((nr, theta_cells), bool)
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
        r_faces = _segments(bounds, [c * refine for c in cells])
        n_groove = max(1, round(pattern.groove_angle / (pattern.pad_angle / pad_cells_theta)))
        tb, tc = [0.0], []
        for _ in range(pattern.pads_theta):
            tb += [tb[-1] + pattern.pad_angle, tb[-1] + pattern.pad_angle + pattern.groove_angle]
            tc += [pad_cells_theta * refine, n_groove * refine]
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
    boundary_share: dict        # "faces", "r_in", "r_out" -> share of each cell of its area
    g_half_sd: np.ndarray       # the separator's half-cell conductance alone, (nr, nt)
    contact_share: np.ndarray | None = None   # g_sd / g_half_sd with a contact conductance


def _assemble(cfg: ClutchConfig, g: SectorGrid, with_film: bool, rho_cp_oil: float,
              alpha_z: float, h_c: float | None = None) -> _System:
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
    g_sd = g_half_sd = k_z[nz_sd - 1] * area / (dz[nz_sd - 1] / 2)
    g_fd = k_fd[0] * area / (dz[nz_sd] / 2)
    contact_share = None
    if h_c is not None:   # on the pads each half cell in series with half the contact's 1 / h_c
        H = 2 * h_c * area
        g_sd = np.where(g.pad, g_sd * H / (g_sd + H), g_sd)
        g_fd = np.where(g.pad, g_fd * H / (g_fd + H), g_fd)
        contact_share = g_sd / g_half_sd
    sep = np.broadcast_to(idx_sd[-1][:, None], (nr, nt))
    series = g_sd * g_fd / (g_sd + g_fd)
    # every cell touches the separator through the two half cells, except pads with a film
    # (the film's unknowns join them, ``_film_operators``)
    direct = ~g.pad if with_film else np.ones_like(g.pad)
    b.couple(sep[direct], idx_fd[0][direct], series[direct])
    # boundaries
    bG = np.zeros((4, n))
    share = {name: np.zeros(n) for name in ("faces", "r_in", "r_out")}
    share["faces"][idx_sd[0]] = ring
    share["faces"][idx_fd[-1].ravel()] = area.ravel()
    if alpha_z > 0:
        bG[0, idx_sd[0]] = ring / (1 / alpha_z + dz[0] / (2 * k_z[0]))
        bG[1, idx_fd[-1].ravel()] = (area / (1 / alpha_z + dz[-1] / (2 * k_fd[-1]))).ravel()
    for face, i in ((2, 0), (3, nr - 1)):
        rf = g.r_faces[0] if i == 0 else g.r_faces[-1]
        half = dr[i] / 2
        area_sd = rf * g.sector_angle * dz[:nz_sd]
        area_fd = rf * dth[None, :] * dz[nz_sd:, None]
        rim = share["r_in" if i == 0 else "r_out"]
        rim[idx_sd[:, i]], rim[idx_fd[:, i, :]] = area_sd, area_fd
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
    share = {name: x / x.sum() for name, x in share.items()}
    return _System(C, K.tocsr(), bG, idx_sd, idx_fd, film, cells, q,
                   g_sd / (g_sd + g_fd), g_sd + g_fd, g_sd, g_fd, share, g_half_sd,
                   contact_share)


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


# the step's linear solve on a kept factorisation (SectorModel._solve)
SOLVE_TOL = 1e-11   # K: the largest correction of a converged sweep
SLOW = 0.1          # a sweep contracting the correction less than this much refactorises
# backward Euler on the BDF2 factorisation contracts by 1/5 a sweep: about 15 sweeps
MAX_SWEEPS = 60
# I + u F S of the groove flow's update by the product form of its Neumann series while
# |u F S| < NEUMANN_MAX (then 5 factors reach the round-off EPS), by its LU beyond
NEUMANN_MAX, EPS = 0.25, 1e-17
CONTACT_TOL = 1e-11   # K: the pads' contact temperature of ``SectorModel.heat``


class _StepMatrix:
    """A sum of fixed sparse terms with coefficients, on one CSC pattern: new coefficients
    recombine the terms' values without assembling a matrix.

    Parameters
    ----------
    terms : list of scipy.sparse matrix
        The terms, all (n, n).
    """

    def __init__(self, terms: list):
        n = terms[0].shape[0]
        coo = [t.tocoo() for t in terms]
        rows = np.concatenate([c.row for c in coo])
        cols = np.concatenate([c.col for c in coo])
        pattern = sp.csc_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        pattern.sum_duplicates()
        pattern.sort_indices()
        key = np.repeat(np.arange(n), np.diff(pattern.indptr)) * n + pattern.indices
        self.values = []
        for c in coo:
            c.sum_duplicates()
            v = np.zeros(pattern.nnz)
            v[np.searchsorted(key, c.col * n + c.row)] = c.data
            self.values.append(v)
        self.matrix, self.coef = pattern, None

    def at(self, coef: tuple) -> sp.csc_matrix:
        """The matrix with coefficients ``coef`` (one per term); the returned matrix is
        recombined in place by the next call with other coefficients."""
        if coef != self.coef:
            data = self.matrix.data
            data[:] = 0.0
            for c, v in zip(coef, self.values, strict=True):
                if c:
                    data += c * v
            self.coef = coef
        return self.matrix


@dataclass
class _GrooveFlow:
    """The radial grooves' advection per unit centrifugal velocity ubar.

    ``A`` [W K-1 per m s-1] is nonzero on the groove oil cells ``cells`` only (``F`` is it
    there, dense), ``inflow`` [W per m s-1] the oil entering at the start temperature,
    ``per_line`` [W K-1 per m s-1] the heat-capacity flow of each groove line and ``last`` the
    lines' outlet cells.
    """

    A: sp.csc_matrix
    cells: np.ndarray
    F: np.ndarray
    inflow: np.ndarray
    per_line: np.ndarray
    last: np.ndarray


@dataclass
class _Factor:
    """The factorised step matrix (coefficients ``coef`` of ``_StepMatrix``) and what the
    groove flow's exact update on it needs: ``Z = A^-1 E`` for the unit vectors E of the
    groove cells, ``FS = F E^T Z`` (None without grooves), its infinity norm and its powers
    ``FS^(2^k)`` for the product form of ``(I + u FS)^-1``'s Neumann series."""

    coef: tuple
    lu: spla.SuperLU
    Z: np.ndarray | None
    FS: np.ndarray | None
    FS_norm: float
    FS_powers: list


@dataclass
class SectorResult(Result):
    """A ``Result`` with the sector grid and 3-D fields: ``disc_fields`` (z, r, theta) of the
    friction disc; ``fields`` (z, r) are the separator and the disc's theta-mean, as the
    axisymmetric model's.

    Parameters
    ----------
    time : numpy.ndarray
        Step times [s].
    series : dict of str to numpy.ndarray
        The output series on ``time`` (those of :class:`wetclutch.simulate.thermal.Result` and the
        pad, groove and core temperatures [degC]).
    fields : dict of float to numpy.ndarray
        (z, r) temperature fields [degC] by field time [s]: the separator and the friction
        disc's theta-mean.
    grid : wetclutch.simulate.thermal._axisym.Grid
        The r-z grid of ``fields``.
    dt : float
        Time step [s].
    steps : int
        Number of steps.
    warnings : list of str
        The effects' and the friction's warnings.
    effects : dict of str to dict
        The effects with their resolved parameters.
    per_interface : dict of str to numpy.ndarray
        Always empty: the sector model has no pack.
    extrapolation : list of dict
        How far the friction was evaluated beyond its fitted ranges (as
        :class:`wetclutch.simulate.thermal.Result`).
    sector : SectorGrid or None
        The sector grid.
    disc_fields : dict of float to numpy.ndarray or None
        (z, r, theta) temperature fields of the friction disc [degC] by field time [s].
    """

    sector: SectorGrid | None = None
    disc_fields: dict | None = None


class SectorModel(core.ThermalModel):
    """The sector discretisation as the model core (``wetclutch.simulate.thermal``) drives it: the
    pad cells are the interface elements; a film (an effect with the ``film`` hook) adds the film's
    unknowns to every pad cell.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Clutch and grid.
    pattern : wetclutch.simulate.film._grooves.PadPattern or None
        The groove pattern; None: a disc without grooves.
    dt : float or None
        Time step [s]; None: ``cfg.dt``.
    pad_cells_r, pad_cells_theta : int
        Cells across a pad along r and theta.
    theta_cells : int
        Cells along theta of a disc without grooves.
    refine : int
        Splits every r and theta cell into that many.
    """

    name = "sector3d"
    hooks = MODEL_HOOKS[name]
    implicit = True
    interfaces, stacked = 1, False
    extra_series = ("pad_temperature_mean", "pad_temperature_max", "groove_temperature_mean",
                    "core_temperature_mean")

    def __init__(self, cfg: ClutchConfig, pattern: PadPattern | None, *, dt: float | None,
                 pad_cells_r: int, pad_cells_theta: int, theta_cells: int, refine: int = 1):
        if cfg.pack is not None:
            raise InputError(f"clutch configuration {cfg.name!r}: the pack model is "
                             "axisymmetric; run a pack with the axisym model")
        self.cfg, self.pattern, self.dt = cfg, pattern, dt
        self.g = g = make_grid(cfg, pattern, pad_cells_r=pad_cells_r,
                               pad_cells_theta=pad_cells_theta, theta_cells=theta_cells,
                               refine=refine)
        self.copies = 2 * math.pi / g.sector_angle            # sectors in the disc
        nr, nt = g.pad.shape
        self.rr = np.broadcast_to(g.r[:, None], (nr, nt))
        self.radius = self.rr[g.pad]
        self.area = g.area[g.pad]
        self.contact_area = float(self.area.sum()) * self.copies
        cell_area = g.area
        # the area weights of the interface's mean and of each ring's mean (kept: every step
        # takes them)
        self._mean_w = cell_area / cell_area.sum()
        self._ring_w = cell_area / cell_area.sum(axis=1, keepdims=True)
        self.result_grid = g.axisym(cfg)
        self.weights = thermocouple_weights(cfg, self.result_grid)
        self.depth = pattern.groove_depth if pattern is not None else 0.0
        k_fl, k_sd = cfg.materials["lining"].k, cfg.materials["separator"].k
        self.share_fl = k_fl / (k_fl + k_sd)                  # E.15/E.16

    def prepare(self, eff) -> None:
        """Assemble the system for the run: the film's unknowns when an effect has the
        ``film`` hook, the axial faces' coefficient and the groove oil's properties.

        Parameters
        ----------
        eff : wetclutch.simulate.thermal._core.ActiveEffects
            The simulation's effects (their hooks and the context).

        Raises
        ------
        ValueError
            Flow factors given for a disc without grooves.
        InputError
            A contact conductance (``interface_contact``) with a film.
        """
        if eff.ctx.flow_factors is not None and self.pattern is None:
            raise ValueError("the film from flow factors is solved on the pads of the groove "
                             "pattern: use grooves=True")
        g, ctx = self.g, eff.ctx
        h_c = eff.interface_contact()
        if h_c is not None and eff.has("film"):
            raise InputError("a contact conductance and a film on the pads of the sector model: "
                             "the film's conduction (Eq. E.23) between its two surfaces is "
                             "the contact's; use one of them")
        self.T0 = ctx.start_temperature
        self.rho_oil = ctx.oil_density
        self.sys = sysm = _assemble(self.cfg, g, eff.has("film"), self.rho_oil * ctx.fluid.cp,
                                    eff.axial_faces()[0], h_c)
        self.C, self.boundary_G, self.boundary_share = sysm.C, sysm.boundary_G, \
            sysm.boundary_share
        self.n = sysm.C.size
        nr, nt = g.pad.shape
        self.sep = np.broadcast_to(sysm.idx_sd[-1][:, None], (nr, nt))
        self.top = sysm.idx_fd[0]
        self.oil_cells = sysm.idx_fd[g.oil]
        self.core_cells = sysm.idx_fd[g.layer[g.n_sd:] == 2].ravel()
        # surface's weights: the two half cells', the pad cells and their 1 / (G_sd + G_fd)
        self._surface_w = (sysm.g_sd / sysm.g_sum, sysm.g_fd / sysm.g_sum,
                           np.flatnonzero(g.pad), 1 / sysm.g_sum[g.pad])
        C_oil, C_core = self.C[self.oil_cells], self.C[self.core_cells]
        # the weights of extra_outputs' means: pad area, groove oil and core heat capacity
        self._output_w = (self.area / self.area.sum(),
                          C_oil / C_oil.sum() if C_oil.size else C_oil, C_core / C_core.sum())
        self.groove_lines = sysm.groove_cells.transpose(0, 2, 1).reshape(-1, nr)   # along r
        self._eff, self._t_amb = eff, eff.axial_faces()[1]
        pad, n = g.pad, self.n
        k = np.arange(int(pad.sum()))
        # the pad heat onto the separator and disc cells, pads touching (split by the
        # half-cell conductances)
        self._heat_split = sp.csr_matrix(
            (np.r_[sysm.w_sd[pad], 1 - sysm.w_sd[pad]], (np.r_[self.sep[pad], self.top[pad]],
                                                        np.r_[k, k])), shape=(n, k.size))
        # heat moved across the contact (``heat_split``): from the separator's side of each pad
        # (its cell, or the film's separator surface) to the lining's
        f = sysm.film
        sides = (self.sep[pad], self.top[pad]) if f is None else (f["ib"][pad], f["ia"][pad])
        self._shift = sp.csr_matrix((np.r_[-np.ones(k.size), np.ones(k.size)],
                                     (np.r_[sides], np.r_[k, k])), shape=(n, k.size))
        C = sp.diags(self.C)
        # the terms of the step matrix, as _solve's coefficients take them
        self._matrix = _StepMatrix([sysm.K, C] if f is None else
                                   [sysm.K + f["walls"], C, f["cond"], f["adv"][1],
                                    f["adv"][-1]])
        self._groove = self._groove_flow() if self.groove_lines.size else None
        self._factor: _Factor | None = None

    def _groove_flow(self) -> _GrooveFlow:
        """The radial grooves' upwind advection per unit ubar (E.38, E.39): along each groove
        line outwards from the inlet at the start temperature."""
        n, lines = self.n, self.groove_lines
        per_line = (self.sys.groove_q * self.rho_oil * self.cfg.fluid.cp).ravel()  # W/K per m/s
        f = np.repeat(per_line, lines.shape[1])
        up = np.c_[np.full((lines.shape[0], 1), -1), lines[:, :-1]].ravel()
        here, inner = lines.ravel(), up >= 0
        A = (sp.csc_matrix((f, (here, here)), shape=(n, n))
             + sp.csc_matrix((-f[inner], (here[inner], up[inner])), shape=(n, n))).tocsc()
        inflow = np.zeros(n)
        inflow[lines[:, 0]] = per_line * self.T0
        cells = lines.ravel()
        return _GrooveFlow(A, cells, A[cells][:, cells].toarray(), inflow, per_line,
                           lines[:, -1])

    def _groove_temperature(self, T: np.ndarray) -> float:
        """Mean temperature of the radial-groove oil cells [degC] (the viscosity's)."""
        cells = self._groove.cells
        return float(T[cells].sum()) / cells.size

    def _groove_velocity(self, slip: float, separator_speed: float, T_g: float) -> float:
        """Centrifugal mean velocity of the groove oil [m s-1] (E.12 at the mid radius, the
        groove depth as h) at slip and separator speed [rad s-1], the oil at T_g [degC]."""
        g = self.g
        r_mid = 0.5 * (g.r_faces[0] + g.r_faces[-1])
        vbar = r_mid * 0.5 * (2 * separator_speed + slip)
        return self.depth**2 / (12 * self.cfg.fluid.viscosity(T_g)) * self.rho_oil \
            * vbar**2 / r_mid

    def _factorise(self, coef: tuple) -> _Factor:
        """The step matrix at ``coef`` factorised (a minimum-degree order on A + A^T: half
        the fill of the column order), with the groove flow's update terms."""
        lu = spla.splu(self._matrix.at(coef), permc_spec="MMD_AT_PLUS_A")
        gr = self._groove
        if gr is None:
            return _Factor(coef, lu, None, None, 0.0, [])
        E = np.zeros((self.n, gr.cells.size))
        E[gr.cells, np.arange(gr.cells.size)] = 1.0
        Z = lu.solve(E)
        FS = gr.F @ Z[gr.cells]
        powers = [FS]
        while NEUMANN_MAX ** (2 ** len(powers)) > EPS:
            powers.append(powers[-1] @ powers[-1])
        return _Factor(coef, lu, Z, FS, float(np.abs(FS).sum(axis=1).max()), powers)

    def _apply(self, fac: _Factor, small: int | tuple | None, u: float, r: np.ndarray
               ) -> np.ndarray:
        """``P^-1 r``, P the factorised matrix plus ``u`` A_g, by the Woodbury identity
        (``_solve``); ``small`` says how ``I + u F S`` is solved (``_small``; None without
        groove flow)."""
        y = fac.lu.solve(r)
        if small is None:
            return y
        gr = self._groove
        w = u * (gr.F @ y[gr.cells])
        if isinstance(small, int):
            # (I + X)^-1 = (I - X)(I + X^2)(I + X^4)... for X = u F S, |X| < 1: ``small``
            # factors reach round-off
            w = w - u * (fac.FS @ w)
            for k in range(1, small):
                w = w + u ** (2 ** k) * (fac.FS_powers[k] @ w)
        else:
            w = la.lu_solve(small, w, check_finite=False)
        y -= fac.Z @ w
        return y

    @staticmethod
    def _small(fac: _Factor, u: float) -> int | tuple:
        """How ``_apply`` solves ``I + u F S``: the number of factors of its Neumann series'
        product form that reach round-off (``EPS``) while ``|u F S|`` is below
        ``NEUMANN_MAX`` (the speeds of paper E: about 0.02 at dt = 0.1 s), else its LU."""
        norm = u * fac.FS_norm
        if norm >= NEUMANN_MAX:
            return la.lu_factor(np.eye(fac.FS.shape[0]) + u * fac.FS, check_finite=False)
        return max(1, math.ceil(math.log2(math.log(EPS) / math.log(norm))))

    def _solve(self, coef: tuple, shared: tuple, u: float, b: np.ndarray, x: np.ndarray
               ) -> np.ndarray:
        """Solve ``(M(coef) + u A_g) x = b`` (M the step matrix, A_g the groove flow per unit
        ubar) on the kept factorisation, from the guess ``x``.

        P is the factorised matrix with this step's groove flow: by the Woodbury identity,
        with ``w = (I + u F S)^-1 u F y_g``, ``P^-1 r = y - Z w`` for ``y = LU^-1 r`` (S the
        groove cells' rows of Z), exact whatever u. When the factorisation is of ``coef``,
        ``x = P^-1 b``; otherwise sweeps ``x += P^-1 (b - A x)`` run until the correction is
        below ``SOLVE_TOL``. A sweep that contracts the correction by less than
        ``SLOW`` factorises ``coef`` (the sweeps contract at the largest relative change of the
        operator), except when the C / dt coefficient is not the factorised one: the first,
        backward-Euler step differs from the BDF2 matrix ``shared`` by C / (2 dt) and
        converges on it at 1/5 a sweep (relaxed, see below).
        """
        fac = self._factor
        if fac is None:
            fac = self._factor = self._factorise(shared)
        gr = self._groove
        small = None if gr is None or u == 0 else self._small(fac, u)
        if fac.coef == coef:
            return self._apply(fac, small, u, b)
        A, prev = self._matrix.at(coef), np.inf
        # P^-1 A's eigenvalues lie between c / c_P and 1 when the step's C / dt coefficient c
        # is not the factorised c_P (P - A = (c_P - c) C, and P >= c_P C): relaxing the sweeps
        # by 2 / (1 + c / c_P) contracts them by |c_P - c| / (c_P + c), 1/5 for backward Euler
        # on the BDF2 matrix (1/3 without)
        omega = 2 / (1 + coef[1] / fac.coef[1])
        for _ in range(MAX_SWEEPS):
            r = b - A @ x
            if gr is not None:
                r -= u * (gr.A @ x)
            dx = omega * self._apply(fac, small, u, r)
            x = x + dx
            err = float(np.abs(dx).max())
            if err <= SOLVE_TOL:
                return x
            if err > SLOW * prev and fac.coef[1] == coef[1]:
                self._factor = None      # the operator moved too far: factorise this step's
                return self._solve(coef, coef, u, b, x)
            prev = err
        raise RuntimeError(f"sector model: the step's linear solve did not converge in "
                           f"{MAX_SWEEPS} sweeps (last correction {err:.3g} K)")

    def _ode_duty(self, t: float) -> tuple[float, float, float]:
        """The duty's slip [rad s-1], force [N] and separator speed [rad s-1] at ``t``, on a
        model whose steps integrate an ODE in its temperatures."""
        eff = self._eff
        if self.sys.film is not None or eff.has("reservoir"):
            raise InputError("the sector model's right-hand side is that of the pads touching "
                             "without a sump: the film's temperatures have no heat capacity "
                             "and the sump is a state of its own")
        slip, force = (float(x) for x in eff.ctx.duty.at(t))
        return slip, force, float(eff.ctx.duty.separator_at(t))

    def _ode_load(self, t: float, T: np.ndarray) -> tuple[Step, core.StepLoad]:
        """The step the effects see at time ``t`` with temperatures ``T`` and its load, the
        pads' contact temperature solved with the heat it sets (pads touching)."""
        slip, force, separator = self._ode_duty(t)
        eff, pad, inv_g = self._eff, self.g.pad, self._surface_w[3]
        base = self.contact_temperature(T, self.surface(T, np.zeros(int(pad.sum())), None))
        contact = base
        for _ in range(50):   # contact = base + heat(contact) / g_sum: a contraction
            # the history the stepping carries (sliding distance, energy, rates) is no
            # function of (t, T): NaN for hooks that would read it
            st = Step(1, float(t), np.nan, slip, force, separator, self.radius, self.area,
                      self._output_w[0], contact, contact, rim_temperature=self.T0,
                      sliding_distance=np.nan, energy=np.nan, temperature_rate=np.nan)
            ld = core.interface_load(eff, eff.ctx.friction, st, self.area, self.contact_area)
            new = base + ld.heat_b * inv_g
            change, contact = float(np.abs(new - contact).max()), new
            if change < CONTACT_TOL:
                return st, ld
        raise RuntimeError(f"sector model: the contact temperature did not converge (last "
                           f"change {change:.3g} K)")

    def heat(self, t: float, T: np.ndarray) -> np.ndarray:
        """Interface heat of each pad cell at time ``t`` of the duty [W], pads touching.

        The boundary friction (with the effects' friction, shear and interface heat) at the
        pads' contact temperature, which the heat itself raises (``surface``): solved to
        ``CONTACT_TOL``.

        Parameters
        ----------
        t : float
            Time [s] (the duty's slip, force and separator speed at it).
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc).

        Returns
        -------
        numpy.ndarray
            Heat of each pad cell [W] (``heat_b`` of :meth:`advance`).

        Raises
        ------
        InputError
            The model was prepared with a film or a sump (see :meth:`rhs`).
        """
        return self._ode_load(t, T)[1].heat_b

    def rhs(self, t: float, T: np.ndarray) -> np.ndarray:
        """Right-hand side of the semi-discretisation the steps integrate, ``dT/dt``.

        ``C dT/dt = -K T + s_b + S Q - ubar (A_g T - q_in)``: conduction and the boundaries
        (``K``, their source ``s_b`` at the references of :meth:`advance`'s ``rhs``, the sump
        at the start temperature), the pad heat ``Q`` (:meth:`heat`) split onto the separator
        and the disc, and the grooves' oil flow at the centrifugal velocity ubar (E.12) of
        the groove oil's mean temperature in ``T``, entering at the start temperature. The
        steps take the same terms, the friction at the extrapolated and ubar at the last
        temperatures. Defined on a prepared model (:meth:`prepare`), pads touching.

        Parameters
        ----------
        t : float
            Time [s].
        T : numpy.ndarray
            Temperatures of every unknown [degC].

        Returns
        -------
        numpy.ndarray
            ``dT/dt`` of every unknown [K s-1].

        Raises
        ------
        InputError
            The model was prepared with a film (its temperatures have no heat capacity: the
            model is then algebraic in them) or with a sump (a state outside ``T``).
        """
        st, ld = self._ode_load(t, T)
        source, _ = core.boundary_source(self, self._eff, st, np.array(
            [self._t_amb, self._t_amb, self.T0, self.T0]))
        net = source + self._heat_split @ ld.heat_b - self.sys.K @ T
        if ld.heat_shift is not None:
            net += self.shift_source(ld.heat_shift)
        gr = self._groove
        if gr is not None:
            u = self._groove_velocity(st.slip, st.separator_speed, self._groove_temperature(T))
            net -= u * (gr.A @ T - gr.inflow)
        return net / self.C

    def jacobian(self, t: float, T: np.ndarray) -> sp.csc_matrix:
        """Jacobian of :meth:`rhs` in ``T`` without the friction's and the groove oil
        viscosity's dependence on the temperatures: ``-C^-1 (K + ubar A_g)``.

        Exact where the friction does not depend on temperature and ``T`` leaves the groove
        oil's mean temperature; the Newton matrix of an implicit integrator otherwise.

        Parameters
        ----------
        t : float
            Time [s].
        T : numpy.ndarray
            Temperatures of every unknown [degC] (ubar at the groove oil's mean).

        Returns
        -------
        scipy.sparse.csc_matrix
            (n, n) [s-1].

        Raises
        ------
        InputError
            The model was prepared with a film or a sump (see :meth:`rhs`).
        """
        slip, _, separator = self._ode_duty(t)
        M = self.sys.K
        if self._groove is not None:
            M = M + self._groove_velocity(slip, separator, self._groove_temperature(T)) \
                * self._groove.A
        return (sp.diags(-1.0 / self.C) @ M).tocsc()

    def time_step(self) -> float:
        """The step wanted [s]: ``dt``, or ``cfg.dt``.

        Returns
        -------
        float
        """
        return float(self.dt or self.cfg.dt)

    def advance(self, T, T_prev, st, heat_b, heat_f, film, q_oil, rhs) -> Advance:
        """One BDF2 step (backward Euler first) of the sector, solved on the kept
        factorisation (the module docstring's linear solves).

        Without a film the pad heat is split by the two half-cell conductances; with one it
        goes to the film's surfaces by conductivity (Eqs. E.15, E.16) and the shear heat to
        its mean temperature, with the film's conduction (E.23) and theta convection (the
        Couette term of E.22). The radial grooves carry oil outwards at the centrifugal mean
        velocity of E.12 (E.38, E.39), the viscosity at the groove oil's last mean
        temperature.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown at the start of the step [degC].
        T_prev : numpy.ndarray
            Temperatures one step earlier [degC].
        st : wetclutch.simulate.thermal.Step
            The step.
        heat_b : numpy.ndarray
            Heat at the interface of each pad cell [W]: the boundary friction's mu p_c v over
            the cell (the source of Eqs. E.15, E.16), the power of the effects' shear and
            their interface heat.
        heat_f : numpy.ndarray
            Heat of the film's shear in each pad cell [W].
        film : wetclutch.simulate.thermal.effects.Film or None
            The film (its thickness sets the film's conduction and convection).
        q_oil : float or None
            Not used: the grooves carry this model's oil.
        rhs : numpy.ndarray
            Source of each unknown from the boundaries [W].

        Returns
        -------
        wetclutch.simulate.thermal.Advance
            New temperatures (the boundary fluxes taken at them), the heat the groove oil
            carried out of the sector [W] and the sector's groove flow [m3 s-1].
        """
        sysm, fl = self.sys, self.cfg.fluid
        coef, hist = core.bdf2(self.C, T, T_prev, st.dt, st.index == 1)
        b = rhs + hist
        if sysm.film is None:
            b += self._heat_split @ heat_b
            terms: tuple = ()
        else:
            f, pad = sysm.film, self.g.pad
            b[f["ia"][pad]] += self.share_fl * heat_b
            b[f["ib"][pad]] += (1 - self.share_fl) * heat_b
            b[f["im"][pad]] += heat_f
            dw = -st.slip      # the separator against the lining, in the lining's frame
            a = self.rho_oil * fl.cp * film.thickness * abs(dw)
            terms = (fl.k / film.thickness, a if dw > 0 else 0.0, a if dw < 0 else 0.0)
        gr, u = self._groove, 0.0
        if gr is not None:
            T_g = self._groove_temperature(T) if st.index > 1 else self.T0
            u = self._groove_velocity(st.slip, st.separator_speed, T_g)
            b += u * gr.inflow
        T_new = self._solve((1.0, coef / st.dt, *terms), (1.0, core.BDF2_COEF / st.dt, *terms),
                            u, b, T)
        q_oil, p_oil = 0.0, 0.0
        if gr is not None:
            q_oil = float(u * sysm.groove_q.sum())
            p_oil = float(u * (gr.per_line @ (T_new[gr.last] - self.T0)))
        return Advance(T_new, p_oil, T_new, q_oil)

    def surface(self, T, heat_b, heat_f) -> np.ndarray:
        """Interface temperatures (nr, nt): pads (contact or film mean) and groove tops.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        heat_b : numpy.ndarray
            Interface heat of each pad cell [W] (raises the contact temperature without a
            film).
        heat_f : numpy.ndarray
            Film heat of each pad cell [W] (not used: it is in the film's unknowns).

        Returns
        -------
        numpy.ndarray
            (nr, ntheta) temperatures [degC]: on the pads the contact temperature, or the
            mean of the film's two surface temperatures; elsewhere the conduction face
            temperature.
        """
        sysm, pad = self.sys, self.g.pad
        w_sd, w_fd, pad_cells, inv_g = self._surface_w
        Ts = w_sd * T[self.sep] + w_fd * T[self.top]
        if sysm.film is None:
            Ts.ravel()[pad_cells] += heat_b * inv_g
        else:
            Ts[pad] = 0.5 * (T[sysm.film["ia"][pad]] + T[sysm.film["ib"][pad]])
        return Ts

    def shift_source(self, moved: np.ndarray) -> np.ndarray:
        """The source [W] of every unknown of heat moved across the contact.

        Parameters
        ----------
        moved : numpy.ndarray
            Heat of each pad cell [W] moved from the separator's side to the lining's
            (``StepLoad.heat_shift``).

        Returns
        -------
        numpy.ndarray
            ``-moved`` at the separator's side of each pad (its cell, or the film's separator
            surface), ``+moved`` at the lining's.
        """
        return self._shift @ moved

    def separator_surface(self, T, surface, moved) -> np.ndarray:
        """The separator's own surface temperatures (nr, nt), where the two sides of the
        contact differ: on the pads touching, ``T_sep + q / G``, q the heat the contact passes
        into the separator's cell and G its half-cell conductance; elsewhere, and with a film
        (whose unknowns take the moved heat), ``surface``.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        surface : numpy.ndarray
            (nr, ntheta) interface temperatures [degC] (:meth:`surface`).
        moved : numpy.ndarray or None
            Heat of each pad cell moved to the lining's side [W] (``StepLoad.heat_shift``).

        Returns
        -------
        numpy.ndarray
            (nr, ntheta) temperatures [degC].
        """
        sysm, pad = self.sys, self.g.pad
        if sysm.film is not None:
            return surface
        cell = T[self.sep[pad]]
        rise = surface[pad] - cell
        if sysm.contact_share is not None:
            rise = sysm.contact_share[pad] * rise
        out = surface.copy()
        out[pad] = cell + rise if moved is None else cell + rise - moved / sysm.g_half_sd[pad]
        return out

    def contact_temperature(self, T, surface) -> np.ndarray:
        """Contact temperature of each pad cell.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        surface : numpy.ndarray
            (nr, ntheta) interface temperatures [degC]
            (:meth:`wetclutch.simulate.thermal.SectorModel.surface`).

        Returns
        -------
        numpy.ndarray
            The pad cells' interface temperatures [degC].
        """
        return surface[self.g.pad].copy()

    def film_temperature(self, T, surface) -> np.ndarray:
        """Film temperature of each pad cell: the film's mean T_m (Eq. E.17).

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        surface : numpy.ndarray
            (nr, ntheta) interface temperatures [degC]
            (:meth:`wetclutch.simulate.thermal.SectorModel.surface`).

        Returns
        -------
        numpy.ndarray
            T_m of each pad cell [degC]; the contact temperature without a film.
        """
        if self.sys.film is None:
            return self.contact_temperature(T, surface)
        return T[self.sys.film["im"][self.g.pad]].copy()

    def surface_stats(self, surface) -> tuple[float, float]:
        """Hottest and area-mean interface temperature, pads and grooves.

        Parameters
        ----------
        surface : numpy.ndarray
            (nr, ntheta) interface temperatures [degC]
            (:meth:`wetclutch.simulate.thermal.SectorModel.surface`).

        Returns
        -------
        tuple of float
            Maximum and area-weighted mean [degC].
        """
        return float(surface.max()), float(np.sum(surface * self._mean_w))

    def node(self, T, surface) -> float:
        """Temperature at the thermocouple position, in the axisymmetric separator.

        The separator's interface temperature of each ring is the theta-mean of ``surface``.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        surface : numpy.ndarray
            (nr, ntheta) interface temperatures [degC]
            (:meth:`wetclutch.simulate.thermal.SectorModel.surface`).

        Returns
        -------
        float
            The node temperature [degC].
        """
        ring_T = np.sum(surface * self._ring_w, axis=1)   # separator surface per ring
        return thermocouple_node(T, self.sys.idx_sd, ring_T, self.weights)

    def extra_outputs(self, T, contact) -> dict:
        """The sector's own series.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).
        contact : numpy.ndarray
            Contact temperature of each pad cell [degC].

        Returns
        -------
        dict of str to float
            ``pad_temperature_mean`` (area mean), ``pad_temperature_max``,
            ``groove_temperature_mean`` (heat-capacity mean of the groove oil; NaN without
            grooves) and ``core_temperature_mean`` [degC].
        """
        w_pad, w_oil, w_core = self._output_w
        oil = self.oil_cells
        return {"pad_temperature_mean": float(w_pad @ contact),
                "pad_temperature_max": float(contact.max()),
                "groove_temperature_mean": float(w_oil @ T[oil]) if oil.size else np.nan,
                "core_temperature_mean": float(w_core @ T[self.core_cells])}

    def capture(self, T):
        """The temperature fields to keep at a field time.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every unknown [degC] (separator, friction disc, film).

        Returns
        -------
        field : numpy.ndarray
            (nz, nr) temperatures [degC]: the separator, then the friction disc's theta-mean.
        disc : numpy.ndarray
            (nz_disc, nr, ntheta) temperatures of the friction disc [degC].
        """
        disc = T[self.sys.idx_fd]
        mean = np.average(disc, axis=2, weights=np.diff(self.g.theta_faces))
        return np.vstack([T[self.sys.idx_sd], mean]), disc.copy()

    def finish(self, result: Result, extra_fields: dict) -> SectorResult:
        """The core's result with the sector grid and the friction disc's fields.

        Parameters
        ----------
        result : wetclutch.simulate.thermal.Result
            The core's result.
        extra_fields : dict of float to numpy.ndarray
            The disc fields of :meth:`wetclutch.simulate.thermal.SectorModel.capture` by field
            time [s].

        Returns
        -------
        SectorResult
        """
        return SectorResult(**vars(result), sector=self.g, disc_fields={
            t: f for t, f in extra_fields.items() if f is not None})


def simulate_sector(cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *, dt: float | None = None,
             field_times: tuple[float, ...] = (), progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None, grooves: bool = True,
             pad_cells_r: int = 4, pad_cells_theta: int = 6, theta_cells: int = 4,
             refine: int = 1) -> SectorResult:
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
    progress : callable, optional
        Called with the fraction done after every step.
    flow_factors : FlowFactors, optional
        The lining's flow factors, for a film effect's force balance.
    grooves : bool
        False: pads cover the whole disc (``theta_cells`` uniform cells), the reduction to the
        axisymmetric model.
    pad_cells_r, pad_cells_theta : int
        Cells across a pad; grooves get cells of about the same size.
    theta_cells : int
        Cells of a disc without grooves.
    refine : int
        Splits every r and theta cell into that many (refinement studies).

    Returns
    -------
    SectorResult
        The axisymmetric model's series plus the pad, groove and core temperatures, and the
        3-D fields.
    """
    model = SectorModel(cfg, cfg.pattern if grooves else None, dt=dt, pad_cells_r=pad_cells_r,
                        pad_cells_theta=pad_cells_theta, theta_cells=theta_cells, refine=refine)
    return core.simulate(model, cfg, duty, mu, field_times=field_times, progress=progress,
                         flow_factors=flow_factors)
