r"""The axisymmetric thermal and torque model of paper A (Eqs. A.3-A.12), solved implicitly.

Domain and equation
-------------------
The r-z cross-section of separator, lining and core between r_in and r_out; in each layer
Eq. A.3, rho c_p dT/dt = k [(1/r) d/dr (r dT/dr) + d2T/dz2], by finite volumes on a structured
grid (cells uniform within a layer).

Interface
---------
The sliding interface is the face between separator and lining. Its heat source (Eq. A.4) is
applied on the net fraction phi = A_net / A_annulus of each annulus: q = phi mu(v, T_f, p) p r dw,
with p = F / A_net the net pressure the friction was measured at and v = r dw. The face
temperature follows from continuity of temperature and flux (the heat split between the solids):
T_f = (G1 T1 + G2 T2 + Q) / (G1 + G2), G = k A / (dz / 2) of each neighbour, so the separator cell
receives G1 / (G1 + G2) of Q and the lining cell the rest.

Two interface temperatures (ours; the thesis has one)
-----------------------------------------------------
An effect's ``interface_contact`` hook (the built-in contact conductance) puts a contact
conductance h_c [W m-2 K-1] between the separator's surface T_S and the lining's T_L, over the
annulus (the nominal area: conduction crosses the whole annulus here, and contact conductances
are tabulated per apparent area). The heat is generated in the contact itself, between the
asperities of both surfaces, so it enters at a plane midway through the contact's resistance
(nothing places it nearer either side): per ring, plate cell --G1-- T_S --2 h_c A-- T_c (Q)
--2 h_c A-- T_L --G2-- lining cell. Eliminating the surfaces leaves today's formulas with
G_i' = (1 / G_i + 1 / (2 h_c A))^-1 in place of G_i: T_c = (G1' T1 + G2' T2 + Q) / (G1' + G2'),
and Q is split by the resistances each side presents at that plane (its half cell's and half the
contact's), G1' / (G1' + G2') to the separator, the cells coupled through G1' G2' / (G1' + G2')
(in the factorised matrix: h_c is fixed for the run). The surfaces are T_S = T1 + (G1' / G1)
(T_c - T1) and T_L alike; the jump T_S - T_L is the heat crossing the contact over h_c A. As
h_c grows, G_i' = G_i (1 - G_i / (2 h_c A)) + O(h_c^-2): the results tend to the one-temperature
model's as O(1 / h_c), and without the effect the code path is the one-temperature model's. A
fixed split by the sides' whole-thickness resistances would hold at steady state only, would not
tend to that model however large h_c, and would ignore that early in an engagement the heat
reaches only a thin skin of either side. The friction sees T_c: the temperature where the heat
is generated, in the boundary film whose chemistry sets mu (the one interface temperature of
the model without the effect); the thermocouple's profile in the separator ends at the
separator's own surface T_S. The heat still enters the cells whole and the coupling is
symmetric, so the energy account is unchanged. An effect's ``heat_split`` hook moves a share of
Q from the separator's cell to the lining's on top of that split (a generic discrepancy
channel); the separator's surface is then its cell's temperature plus the heat it receives over
G1.

Interface cooling flow (Eqs. A.9-A.12, consistent form)
-------------------------------------------------------
Eq. A.9 as printed advects with rho c_p u_oil r dT/dr, u_oil = Q_oil / (h_mean 2 pi r): r / h_mean
(about 4,700) times what a film of thickness h_mean moving at u_oil carries. Here the film
carries rho c_p u_oil h_mean dT/dr per unit area, i.e. rho c_p Q_oil (T_i+1/2 - T_i-1/2) leaves
annulus i in flux form, so the oil removes exactly rho c_p Q_oil (T_out - T_in) with T_in the
supply (start) temperature at r_in. The face values are second order (``grid.advection =
"van_leer"``): the ring's film temperature plus half its van Leer-limited slope, the first ring
with its downstream difference (the jump from the supply temperature is no slope of the film),
the last face extrapolated from upstream, or at the rim's temperature where the rims are fixed
(the film leaves where it touches the rim). ``"upwind"`` is the first round's first-order scheme
(face value = the ring's own). The upwind part sits in the factorised matrix; the second-order
part acts at the extrapolated temperatures. The film temperature is the conduction face
temperature (its own cooling is left out of T_f; the sink is the one applied, so the energy
balance is exact). Eq. A.9 also writes k_cd where the lining's k_fl belongs; the conductances
here are the lining's.

Boundaries
----------
Outer axial faces: insulated (Eq. A.2) or -k dT/dn = alpha_z (T - T_amb) (an effect's
``axial_faces`` hook).
Radial rims: fixed temperatures (paper A: the start temperature at r_in, the sump at r_out) or
-k dT/dn = alpha_r (T - T_ref) (Eq. E.2 with the conductivity).

Time stepping
-------------
Second-order backward differences (BDF2; the first step backward Euler) with the friction and the
cooling flow evaluated at the linearly extrapolated interface temperature, so the scheme is second
order in time for smooth duties. The matrix (with the cooling flow frozen at a reference value)
is factorised once and reused; the change of Q_oil from the reference is handled by defect
correction and the factorisation renewed only when Q_oil moves by a fifth of the reference.
``scheme="explicit"`` is the thesis' first-order explicit method at its stability limit, on the
same grid, for comparison.

Film
----
An effect's ``film`` hook (the viscous film of E.35 among the built-in effects)
adds its shear on the lands (phi of each annulus) to the torque and its power to the interface
source; the boundary friction then acts at the contact pressure (E.36). The model has no film
energy equation: the film's heat enters the interface with the friction's.

Effects act through the hooks of ``wetclutch.simulate.thermal.effects``, called by
``wetclutch.simulate.thermal``, which also does the time stepping, the outputs and the energy
ledger; this module is the grid, the operator and the interface's transport.

Energies (J, cumulative), each from its own flux: ``energy_generated`` (the source applied, equal
to the integral of torque x slip), ``energy_absorbed`` (sum of rho c_p V dT), ``energy_oil``
(rho c_p Q_oil (T_out - T_in)), ``energy_boundary`` (all outer faces and rims); ``energy_sump``
is what the sump has gained.

Equation, table, figure and paper (A-E) numbers are those of Marklund (2008).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from wetclutch.simulate._clutch import LAYERS, ClutchConfig
from wetclutch.simulate._duty import DutyCycle
from wetclutch.simulate.film._flow_factors import FlowFactors
from wetclutch.simulate.thermal import _core as core
from wetclutch.simulate.thermal._core import Advance, MuFunc, Result
from wetclutch.simulate.thermal._pack import pack_load, stack
from wetclutch.simulate.thermal.effects._base import MODEL_HOOKS
from wetclutch.wcdata import InputError


@dataclass
class Grid:
    """Finite-volume grid: cell centres, sizes, properties and conductances.

    z runs from the separator's outer face (0) through separator, lining and core.

    Parameters
    ----------
    r_faces : numpy.ndarray
        Radii of the cell faces [m], ``r_in`` to ``r_out``.
    r : numpy.ndarray
        Radii of the cell centres [m].
    z_faces : numpy.ndarray
        Heights of the cell faces [m].
    z : numpy.ndarray
        Heights of the cell centres [m].
    dz : numpy.ndarray
        Height of each z cell [m].
    layer : numpy.ndarray
        Layer of each z cell: 0 separator, 1 lining, 2 core.
    k : numpy.ndarray
        Thermal conductivity of each z cell [W m-1 K-1].
    rho_cp : numpy.ndarray
        Volumetric heat capacity of each z cell [J m-3 K-1].
    n_sd : int
        Number of separator cells along z: the interface is the face ``z_faces[n_sd]``.
    faces : tuple of int
        Index in ``z_faces`` of each sliding interface, piston side first; empty: the one
        interface ``(n_sd,)``. A pack (``wetclutch.simulate.thermal``) has one per interface.
    """

    r_faces: np.ndarray
    r: np.ndarray
    z_faces: np.ndarray
    z: np.ndarray
    dz: np.ndarray
    layer: np.ndarray          # layer index of each z cell
    k: np.ndarray              # per z cell
    rho_cp: np.ndarray         # per z cell
    n_sd: int                  # number of separator cells: the interface is below cell n_sd
    faces: tuple[int, ...] = ()

    @property
    def interface_faces(self) -> tuple[int, ...]:
        """Index in ``z_faces`` of each sliding interface."""
        return self.faces or (self.n_sd,)

    @property
    def shape(self) -> tuple[int, int]:
        return self.z.size, self.r.size

    @property
    def ring_area(self) -> np.ndarray:
        return np.pi * (self.r_faces[1:] ** 2 - self.r_faces[:-1] ** 2)


def make_grid(cfg: ClutchConfig, refine: int = 1) -> Grid:
    """The grid of ``cfg`` (``refine`` multiplies every cell count): separator, lining and
    core, or with ``cfg.pack`` the pack's stack (:func:`wetclutch.simulate.thermal._pack.stack`).

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Geometry, materials and cell counts (``nr``, ``nz``; cells uniform within a layer).
    refine : int
        Factor on every cell count.

    Returns
    -------
    Grid
    """
    r_faces = np.linspace(cfg.r_in, cfg.r_out, cfg.nr * refine + 1)
    if cfg.pack is not None:
        layers, after = stack(cfg)
    else:
        layers, after = [(name, cfg.thickness[name], cfg.nz[name]) for name in LAYERS], (0,)
    z_faces, layer, faces = [0.0], [], []
    for number, (name, thickness, cells) in enumerate(layers):
        n = cells * refine
        z_faces += list(z_faces[-1] + thickness * np.arange(1, n + 1) / n)
        layer += [LAYERS.index(name)] * n
        if number in after:
            faces.append(len(layer))
    z_faces = np.array(z_faces)
    layer = np.array(layer)
    mats = [cfg.materials[name] for name in LAYERS]
    k = np.array([mats[i].k for i in layer])
    rho_cp = np.array([mats[i].rho * mats[i].cp for i in layer])
    return Grid(r_faces, 0.5 * (r_faces[1:] + r_faces[:-1]), z_faces,
                0.5 * (z_faces[1:] + z_faces[:-1]), np.diff(z_faces), layer, k, rho_cp,
                faces[0], tuple(faces) if cfg.pack is not None else ())


@dataclass
class Operator:
    """Assembled conduction operator and the pieces that act on the interface and boundaries.

    Cells are numbered z-major (``n = nz nr`` unknowns); G1, G2 are the half-cell
    conductances of the cells either side of the interface: below it (the separator's in the
    single-interface model) and above it. A pack's interface arrays hold one block of ``nr``
    rings per interface, the piston side first.

    Parameters
    ----------
    C : numpy.ndarray
        Heat capacity of each cell [J K-1].
    K : scipy.sparse.csr_matrix
        Conduction between cells [W K-1] (Eq. A.3 by finite volumes), n x n.
    boundary_G : numpy.ndarray
        (4, n) conductance of each cell to the outer references [W K-1]: the separator's
        outer face, the core's outer face, ``r_in`` and ``r_out``.
    w_sd : numpy.ndarray
        Share ``G1 / (G1 + G2)`` of the interface heat that goes to the cell below the
        interface, per ring [1].
    g_sum : numpy.ndarray
        ``G1 + G2`` at the interface, per ring [W K-1].
    i_sd : numpy.ndarray
        Flat indices of the cells below the interface.
    i_fl : numpy.ndarray
        Flat indices of the cells above the interface.
    E : scipy.sparse.csr_matrix
        Ring values onto the two interface cells with the split weights (n x nr).
    W : scipy.sparse.csr_matrix
        Cell temperatures to the film temperature without the source term (nr x n).
    D : scipy.sparse.csr_matrix
        First-order upwind difference along r within each interface (rings x rings).
    boundary_share : dict of str to numpy.ndarray
        ``"faces"``, ``"r_in"``, ``"r_out"`` -> each cell's share of that boundary's area
        [1].
    i_sep, i_lin : numpy.ndarray
        Flat indices of the steel plate's and of the lining's cell at each ring of the
        interfaces (``i_sd`` and ``i_fl``, swapped where the plate lies above, a pack's odd
        interfaces).
    g_sep : numpy.ndarray
        The steel plate's half-cell conductance at each ring [W K-1].
    contact_share : numpy.ndarray or None
        With a contact conductance, ``G_sep' / G_sep`` per ring: the share of the contact
        temperature's rise above the plate's cell that the plate's own surface sees [1];
        None: the surfaces touch.
    """

    C: np.ndarray               # heat capacity per cell [J/K], flattened (z-major)
    K: sp.csr_matrix            # conduction between cells [W/K]
    boundary_G: np.ndarray      # conductance to each outer reference per cell [W/K], (4, n)
    w_sd: np.ndarray            # share of interface heat going to the separator cell, per ring
    g_sum: np.ndarray           # G1 + G2 at the interface, per ring [W/K]
    i_sd: np.ndarray            # flat indices of the separator cells at the interface
    i_fl: np.ndarray            # flat indices of the lining cells at the interface
    E: sp.csr_matrix            # ring -> cells with the split weights (n x nr)
    W: sp.csr_matrix            # cells -> film temperature without the source term (nr x n)
    D: sp.csr_matrix            # upwind difference along r (nr x nr)
    boundary_share: dict        # "faces", "r_in", "r_out" -> share of each cell of its area
    i_sep: np.ndarray           # the steel plate's interface cells (i_sd or i_fl per ring)
    i_lin: np.ndarray           # the lining's
    g_sep: np.ndarray           # the plate's half-cell conductance per ring [W/K]
    contact_share: np.ndarray | None = None   # G_sep' / G_sep with a contact conductance


def assemble(cfg: ClutchConfig, g: Grid, alpha_z: float = 0.0,
             alpha_top: float | None = None, h_c: float | None = None) -> Operator:
    """The operator of grid ``g`` with outer axial faces at heat transfer coefficient
    ``alpha_z`` [W m-2 K-1] (0: insulated), the top face at ``alpha_top`` where given, and a
    contact conductance ``h_c`` [W m-2 K-1] at the interfaces where given (the module
    docstring's two interface temperatures).

    Eq. A.3 by finite volumes, harmonic conductances between layers (Eq. A.8); axial faces
    insulated (Eq. A.2) or ``-k dT/dn = alpha_z (T - T_amb)`` (Eq. E.3 with the
    conductivity); rims fixed (paper A) or ``-k dT/dn = alpha_r (T - T_ref)`` (Eq. E.2 with
    the conductivity), as ``cfg.radial_boundary`` says.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Radial boundary condition and ``alpha_r``.
    g : Grid
        The grid.
    alpha_z : float
        Heat transfer coefficient of the outer axial faces [W m-2 K-1].
    alpha_top : float, optional
        Heat transfer coefficient of the top face (a pack's end member) [W m-2 K-1];
        default ``alpha_z``.
    h_c : float, optional
        Contact conductance between the two surfaces of every interface [W m-2 K-1] over the
        annulus; None: the surfaces touch.

    Returns
    -------
    Operator
    """
    nz, nr = g.shape
    n = nz * nr
    idx = np.arange(n).reshape(nz, nr)
    ring = g.ring_area
    vol = g.dz[:, None] * ring[None, :]
    C = (g.rho_cp[:, None] * vol).ravel()
    rows, cols, vals = [], [], []

    def couple(a, b, G):
        rows.extend([a, b, a, b])
        cols.extend([a, b, b, a])
        vals.extend([G, G, -G, -G])

    dr = np.diff(g.r)
    for j in range(nz):
        G = g.k[j] * 2 * np.pi * g.r_faces[1:-1] * g.dz[j] / dr
        for i in range(nr - 1):
            couple(idx[j, i], idx[j, i + 1], G[i])
    below = np.array(g.interface_faces) - 1
    for j in range(nz - 1):
        if h_c is not None and j in below:   # the contact's 1 / h_c between the half cells
            G = ring / (g.dz[j] / (2 * g.k[j]) + 1 / h_c + g.dz[j + 1] / (2 * g.k[j + 1]))
        else:
            G = ring / (g.dz[j] / (2 * g.k[j]) + g.dz[j + 1] / (2 * g.k[j + 1]))
        for i in range(nr):
            couple(idx[j, i], idx[j + 1, i], G[i])
    K = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))

    # boundary conductances: 0 bottom face (separator), 1 top face (core), 2 r_in, 3 r_out
    bG = np.zeros((4, n))
    for face, j, alpha in ((0, 0, alpha_z), (1, nz - 1, alpha_z if alpha_top is None
                                              else alpha_top)):
        if alpha > 0:
            bG[face, idx[j]] = ring / (1 / alpha + g.dz[j] / (2 * g.k[j]))
    half = 0.5 * (g.r_faces[1] - g.r_faces[0]), 0.5 * (g.r_faces[-1] - g.r_faces[-2])
    for face, i, rf, h in ((2, 0, g.r_faces[0], half[0]), (3, nr - 1, g.r_faces[-1], half[1])):
        area = 2 * np.pi * rf * g.dz
        if cfg.radial_boundary == "fixed":
            bG[face, idx[:, i]] = g.k * area / h
        elif cfg.alpha_r > 0:
            bG[face, idx[:, i]] = area / (1 / cfg.alpha_r + h / g.k)

    G1 = (g.k[below] / (g.dz[below] / 2))[:, None] * ring
    G2 = (g.k[below + 1] / (g.dz[below + 1] / 2))[:, None] * ring
    plate_below = np.repeat(g.layer[below] == 0, nr)
    g_sep = np.where(plate_below, G1.ravel(), G2.ravel())
    share = None
    if h_c is not None:   # each half cell in series with half the contact's resistance
        H = 2 * h_c * ring
        G1, G2 = G1 * H / (G1 + H), G2 * H / (G2 + H)
        share = np.where(plate_below, G1.ravel(), G2.ravel()) / g_sep
    w_sd = (G1 / (G1 + G2)).ravel()
    i_sd, i_fl = idx[below].ravel(), idx[below + 1].ravel()
    m = w_sd.size
    ar = np.arange(m)
    E = sp.csr_matrix((np.r_[w_sd, 1 - w_sd], (np.r_[i_sd, i_fl], np.r_[ar, ar])), shape=(n, m))
    W = sp.csr_matrix((np.r_[w_sd, 1 - w_sd], (np.r_[ar, ar], np.r_[i_sd, i_fl])), shape=(m, n))
    D = sp.csr_matrix(sp.block_diag([sp.eye(nr) - sp.eye(nr, k=-1)] * below.size))
    areas = {name: np.zeros(n) for name in ("faces", "r_in", "r_out")}
    areas["faces"][idx[[0, -1]]] = ring
    areas["r_in"][idx[:, 0]] = g.dz
    areas["r_out"][idx[:, -1]] = g.dz
    areas = {name: x / x.sum() for name, x in areas.items()}
    return Operator(C, K, bG, w_sd, (G1 + G2).ravel(), i_sd, i_fl, E, W, D, areas,
                    np.where(plate_below, i_sd, i_fl), np.where(plate_below, i_fl, i_sd),
                    g_sep, share)


def thermocouple_weights(cfg: ClutchConfig, g: Grid):
    """Interpolation of the thermocouple value from the separator's cells and the interface.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Thermocouple radius [m] and depth below the interface [m].
    g : Grid
        The grid.

    Returns
    -------
    tuple of (int, float, int, float)
        ``(jz, wz, ir, wr)``: the point below the thermocouple in the separator's profile
        (0 the outer face, then the cells, last the interface) and the linear weight [1] of
        the next point; the ring below the thermocouple's radius and the weight [1] of the
        next ring.
    """
    zs = np.r_[0.0, g.z[: g.n_sd], g.z_faces[g.n_sd]]  # outer face, cells, interface
    return _profile_weights(zs, cfg, g)


def _profile_weights(zs: np.ndarray, cfg: ClutchConfig, g: Grid) -> tuple:
    """:func:`thermocouple_weights` on a plate's profile ``zs`` (its outer face, its cells,
    the interface, as distances from the outer face)."""
    z_tc = zs[-1] - cfg.thermocouple_depth
    jz = int(np.clip(np.searchsorted(zs, z_tc) - 1, 0, zs.size - 2))
    wz = (z_tc - zs[jz]) / (zs[jz + 1] - zs[jz])
    ir = int(np.clip(np.searchsorted(g.r, cfg.thermocouple_radius) - 1, 0, g.r.size - 2))
    wr = float(np.clip((cfg.thermocouple_radius - g.r[ir]) / (g.r[ir + 1] - g.r[ir]), 0, 1))
    return jz, wz, ir, wr


def thermocouple_node(T: np.ndarray, idx_sd: np.ndarray, interface: np.ndarray,
                      weights: tuple) -> float:
    """The separator's temperature at the thermocouple: bilinear in its profile (the outer face
    taken as its cell, the cells, then the interface temperature ``interface`` per ring);
    ``idx_sd`` are the separator cells' indices in ``T`` (z, r), ``weights`` from
    ``thermocouple_weights``.

    Parameters
    ----------
    T : numpy.ndarray
        Temperatures [degC] of every unknown, flattened.
    idx_sd : numpy.ndarray
        (n_sd, nr) indices in ``T`` of the separator cells, the outer face's row first.
    interface : numpy.ndarray
        Interface temperature of each ring [degC].
    weights : tuple
        ``(jz, wz, ir, wr)`` of :func:`wetclutch.simulate.thermal.thermocouple_weights`.

    Returns
    -------
    float
        The temperature at the thermocouple [degC].
    """
    jz, wz, ir, wr = weights

    def value(m: int, i: int) -> float:
        if m == 0:
            return T[idx_sd[0, i]]
        if m <= idx_sd.shape[0]:
            return T[idx_sd[m - 1, i]]
        return interface[i]

    return ((value(jz, ir) * (1 - wr) + value(jz, ir + 1) * wr) * (1 - wz)
            + (value(jz + 1, ir) * (1 - wr) + value(jz + 1, ir + 1) * wr) * wz)




def face_correction(y: np.ndarray) -> np.ndarray:
    """Second-order part of the film temperature at the outer face of each ring (oil flowing
    towards r_out): half the van Leer-limited slope, y_(i+1/2) = y_i + c_i. The first ring takes
    its downstream difference (the inlet's jump from the oil's supply temperature is not a slope
    of the film) and the last its upstream one.

    Parameters
    ----------
    y : numpy.ndarray
        Film temperature of each ring [degC], ``r_in`` first; a 2-D array: one film per row.

    Returns
    -------
    numpy.ndarray
        The correction ``c`` of each ring's outer face [K], shaped as ``y``.
    """
    if y.shape[-1] < 2:
        return np.zeros_like(y)
    a = np.diff(y, axis=-1)
    back, fwd = a[..., :-1], a[..., 1:]
    prod = back * fwd
    # the harmonic mean of same-signed slopes (half of van Leer's 2ab/(a+b)); 0 at extrema
    inner = np.divide(prod, back + fwd, out=np.zeros_like(prod), where=prod > 0)
    return np.concatenate((0.5 * a[..., :1], inner, 0.5 * a[..., -1:]), axis=-1)


class AxisymModel(core.ThermalModel):
    """The axisymmetric discretisation as the model core (``wetclutch.simulate.thermal``) drives it.

    The interface elements are the rings, each with the net fraction of its annulus as
    contact area; :func:`wetclutch.simulate.thermal.simulate` calls the methods below. With
    ``cfg.pack`` the grid is the pack's stack (``wetclutch.simulate.thermal``) and the elements are
    the rings of every interface, one block of ``nr`` per interface, the piston side first.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Clutch and grid.
    scheme : str
        ``"implicit"`` (BDF2 with a reused factorisation) or ``"explicit"`` (the thesis'
        first-order explicit method at its stability limit).
    dt : float, optional
        Time step of the implicit scheme [s]; default ``cfg.dt``.
    refine : int
        Factor on every cell count.

    Raises
    ------
    ValueError
        An unknown scheme.
    InputError
        A pack's thermocouple deeper than the plate that holds it.
    """

    name = "axisym"
    hooks = MODEL_HOOKS[name]
    copies = 1
    extra_series = ()

    def __init__(self, cfg: ClutchConfig, *, scheme: str = "implicit", dt: float | None = None,
                 refine: int = 1):
        if scheme not in ("implicit", "explicit"):
            raise ValueError(f"unknown scheme {scheme!r}")
        self.cfg, self.implicit, self.dt = cfg, scheme == "implicit", dt
        self.grid = self.result_grid = g = make_grid(cfg, refine)
        self.interfaces = n = len(g.interface_faces)
        self.stacked = cfg.pack is not None
        self.nr = g.r.size
        self.radius = np.tile(g.r, n)
        self.area = np.tile(cfg.net_fraction * g.ring_area, n)
        self.contact_area = cfg.net_area
        self.area_w = np.tile(g.ring_area / g.ring_area.sum(), n) / n
        if self.stacked:
            self.tc_ring, self.idx_sd, zs = self._thermocouple_plate(cfg.pack
                                                                     .thermocouple_interface)
            if cfg.thermocouple_depth > zs[-1]:
                raise InputError(f"clutch configuration {cfg.name!r}: field "
                                 f"'thermocouple.depth' ({cfg.thermocouple_depth:g} m) is "
                                 f"deeper than the plate at interface "
                                 f"{cfg.pack.thermocouple_interface} ({zs[-1]:g} m)")
            self.weights = _profile_weights(zs, cfg, g)
        else:
            self.tc_ring = slice(None)
            self.weights = thermocouple_weights(cfg, g)
            self.idx_sd = np.arange(g.n_sd * g.r.size).reshape(g.n_sd, g.r.size)

    def _thermocouple_plate(self, k: int) -> tuple[slice, np.ndarray, np.ndarray]:
        """Interface ``k``'s rings, the cells of its steel plate (outer face first) and their
        profile (distances from the plate's outer face: the face, the cells, the interface)."""
        g, nr = self.grid, self.grid.r.size
        f = g.interface_faces[k]
        steel = g.layer == 0
        if k % 2 == 0:           # the plate on the piston side, below the interface
            start = f - 1
            while start > 0 and steel[start - 1]:
                start -= 1
            rows = np.arange(start, f)
            zs = np.r_[g.z[rows], g.z_faces[f]] - g.z_faces[start]
        else:                    # the plate above
            end = f
            while end + 1 < steel.size and steel[end + 1]:
                end += 1
            rows = np.arange(end, f - 1, -1)
            zs = g.z_faces[end + 1] - np.r_[g.z[rows], g.z_faces[f]]
        idx = np.arange(g.z.size * nr).reshape(g.z.size, nr)[rows]
        return slice(k * nr, (k + 1) * nr), idx, np.r_[0.0, zs]

    def prepare(self, eff) -> None:
        """Assemble the operator for the run: the axial faces' coefficient, the contact
        conductance, the oil's heat capacity and the advection operator of the interface flow.

        Parameters
        ----------
        eff : wetclutch.simulate.thermal._core.ActiveEffects
            The simulation's effects (their ``axial_faces``, ``interface_contact`` and the
            context).
        """
        g, pack = self.grid, self.cfg.pack
        alpha_z, h_c = eff.axial_faces()[0], eff.interface_contact()
        if pack is None:
            self.op = op = assemble(self.cfg, g, alpha_z, h_c=h_c)
        else:
            alphas = [alpha_z if a is None else a for a in (pack.piston_alpha,
                                                            pack.end_plate_alpha)]
            self.op = op = assemble(self.cfg, g, *alphas, h_c=h_c)
        self.C, self.boundary_G, self.boundary_share = op.C, op.boundary_G, op.boundary_share
        self.n = op.C.size
        self.T0 = eff.ctx.start_temperature
        self.rho_c_oil = eff.ctx.oil_density * self.cfg.fluid.cp
        self.K_total = op.K + sp.diags(op.boundary_G.sum(axis=0))
        self._w_fl = 1 - op.w_sd
        # the upwind sink of each interface per unit flow, so that a new reference flow
        # assembles only their weighted sum (a pack's interfaces carry flows of their own)
        DW, nr = op.D @ op.W, self.nr
        self._sink = [self.rho_c_oil * (op.E[:, k * nr:(k + 1) * nr] @ DW[k * nr:(k + 1) * nr])
                      for k in range(self.interfaces)]
        self.inlet = np.zeros(self.radius.size)
        self.inlet[::self.nr] = 1.0  # the oil enters each film at r_in at the start temperature
        self.q_ref: tuple[float, ...] | None = None
        self._q_ref_ring = np.zeros(self.radius.size)
        self._lu: dict = {}
        self._faces = self._van_leer if self.cfg.advection == "van_leer" else self._upwind_faces

    @staticmethod
    def _upwind_faces(y: np.ndarray, rim: float) -> np.ndarray:
        return np.zeros_like(y)

    def _van_leer(self, y: np.ndarray, rim: float) -> np.ndarray:
        rows = y.reshape(self.interfaces, self.nr)
        c = face_correction(rows)
        if self.cfg.radial_boundary == "fixed":   # the film leaves at the rim's temperature
            c[:, -1] = rim - rows[:, -1]
        return c.ravel()

    def time_step(self) -> float:
        """The step wanted [s]: ``dt`` (or ``cfg.dt``) when implicit, else 0.99 times the
        explicit scheme's stability limit ``min(C / diag K)``.

        Returns
        -------
        float
        """
        if self.implicit:
            return float(self.dt or self.cfg.dt)
        return 0.99 * float(np.min(self.C / self.K_total.diagonal()))

    def _factor(self, coef: float, q_ref: tuple[float, ...], dt: float):
        key = (coef, dt, q_ref)
        if key not in self._lu:
            A = sp.diags(coef * self.C / dt) + self.K_total + self._advection(q_ref)
            self._lu.clear()
            self._lu[key] = spla.splu(A.tocsc())
        return self._lu[key]

    def _spread(self, x: np.ndarray) -> np.ndarray:
        """Ring values onto the two interface cells with the continuity split."""
        op = self.op
        vec = np.zeros(self.n)
        vec[op.i_sd] = op.w_sd * x
        vec[op.i_fl] = self._w_fl * x
        return vec

    def _film(self, T: np.ndarray) -> np.ndarray:
        """Conduction part of the interface temperature (without the source term)."""
        return self.op.w_sd * T[self.op.i_sd] + self._w_fl * T[self.op.i_fl]

    def _advection(self, flows: tuple[float, ...]) -> sp.csr_matrix:
        """The upwind advection sink [W K-1] at the flow of each interface [m3 s-1]."""
        return sum((f * sink for f, sink in zip(flows, self._sink, strict=True)),
                   sp.csr_matrix((self.n, self.n)))

    def _upwind(self, y: np.ndarray) -> np.ndarray:
        """y_i - y_(i-1) along r within each interface, the inlet values excluded."""
        d = y.copy()
        d[1:] -= y[:-1]
        d[::self.nr] = y[::self.nr]
        return d

    def _flows(self, q_oil) -> tuple[float, ...]:
        """The interface flow [m3 s-1] of each interface: of one value, or one per interface
        (as plain floats: the step compares and keys them, cheaper than arrays)."""
        if q_oil is None or np.ndim(q_oil) == 0:   # one flow for every interface (or none)
            return (0.0 if q_oil is None else float(q_oil),) * self.interfaces
        return tuple(float(f) for f in q_oil)

    def _per_ring(self, flows: tuple[float, ...]) -> np.ndarray:
        """Each interface's flow [m3 s-1] on each of its rings."""
        return np.repeat(flows, self.nr)

    def rhs(self, T: np.ndarray, heat: np.ndarray, q_oil, source: np.ndarray,
            rim_temperature: float) -> tuple[np.ndarray, float]:
        """The semi-discretisation's time derivative at given interface heat and flow.

        ``C dT/dt = -K T + source + E (Q - rho c_p q D (T_f + c - T_in))``: conduction and the
        boundaries, the interface heat split by continuity, and the interface flow advected
        at the interface temperature ``T_f`` with its face corrections ``c``
        (Eqs. A.3, A.9-A.11). The explicit scheme steps it; a peer ODE solver integrates it.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        heat : numpy.ndarray
            Interface heat of each ring [W] (friction, film and effects: ``heat_b + heat_f``
            of :meth:`advance`).
        q_oil : float, numpy.ndarray or None
            Oil flow radially through the interface [m3 s-1], or through each interface of a
            pack; None: none.
        source : numpy.ndarray
            Source of each cell from the boundaries [W] (``rhs`` of :meth:`advance`).
        rim_temperature : float
            Temperature of the outer rim [degC] (the sump's, where there is one).

        Returns
        -------
        rate : numpy.ndarray
            dT/dt of every cell [K s-1].
        oil_power : float
            Heat the oil carries out at the outer rings [W].
        """
        rc, T0 = self.rho_c_oil, self.T0
        q = self._per_ring(self._flows(q_oil))
        y = self.surface(T, heat, 0.0)
        c = self._faces(y, rim_temperature)
        sink = q * rc * (self._upwind(y + c) - self.inlet * T0)
        out = slice(self.nr - 1, None, self.nr)        # each interface's outer ring
        rate = (-(self.K_total @ T) + source + self._spread(heat - sink)) / self.C
        return rate, rc * float(q[out] @ (y[out] + c[out] - T0))

    def jacobian(self, q_oil) -> sp.csr_matrix:
        """The derivative of :meth:`rhs`'s rate by ``T`` at fixed heat: conduction, the
        boundaries and the first-order (upwind) advection of the flow ``q_oil``.

        The heat's dependence on the temperature (through the friction) and the face
        corrections' (the limiter) are left out, as in the implicit scheme's matrix: a Newton
        matrix, exact for upwind advection and temperature-independent heat.

        Parameters
        ----------
        q_oil : float, numpy.ndarray or None
            Oil flow radially through the interface [m3 s-1], or through each interface of a
            pack; None: none.

        Returns
        -------
        scipy.sparse.csr_matrix
            n x n [s-1].
        """
        M = self.K_total + self._advection(self._flows(q_oil))
        return sp.csr_matrix(sp.diags(-1 / self.C) @ M)

    def advance(self, T, T_prev, st, heat_b, heat_f, film, q_oil, rhs) -> Advance:
        """One time step: conduction (Eq. A.3) with the interface source split by continuity
        and the interface oil flow advected in the consistent form of Eqs. A.9-A.11.

        Implicit: BDF2 (backward Euler first) with the upwind advection at a reference flow in
        the factorised matrix and the rest by defect correction at the extrapolated film
        temperature; explicit: forward Euler.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures at the start of the step [degC], flattened z-major.
        T_prev : numpy.ndarray
            Temperatures one step earlier [degC].
        st : wetclutch.simulate.thermal.Step
            The step.
        heat_b : numpy.ndarray
            Heat at the interface of each ring [W]: the boundary friction (Eq. A.4 over the
            ring's contact area), the power of the effects' shear and their interface heat.
        heat_f : numpy.ndarray
            Heat of the film's shear in each ring [W] (zeros without a film).
        film : wetclutch.simulate.thermal.effects.Film or None
            The film (not used here: its heat is in ``heat_f``).
        q_oil : float, numpy.ndarray or None
            Oil flow radially through the interface [m3 s-1], or through each interface of a
            pack; None: none.
        rhs : numpy.ndarray
            Source of each cell from the boundaries [W]: the conductances to the outer
            references times their temperatures, less the effects' boundary heat.

        Returns
        -------
        wetclutch.simulate.thermal.Advance
            New temperatures, the heat the oil carried out [W] and the flow per interface
            [m3 s-1].
        """
        Q = heat_b + heat_f
        flows = self._flows(q_oil)
        q_flow = sum(flows) / len(flows)
        if not self.implicit:
            rate, p_oil = self.rhs(T, Q, q_oil, rhs, st.rim_temperature)
            return Advance(T + st.dt * rate, p_oil, T, q_flow)
        first = st.index == 1
        ref = self.q_ref
        if ref is None or any(abs(f - r) > 0.2 * max(r, 1e-12)
                              for f, r in zip(flows, ref, strict=True)):
            self.q_ref = ref = flows
            self._q_ref_ring = self._per_ring(ref)
        coef, hist = core.bdf2(self.C, T, T_prev, st.dt, first, st.ratio)
        lu = self._factor(coef, ref, st.dt)
        if not any(flows) and not any(ref):
            return Advance(lu.solve(hist + rhs + self._spread(Q)), 0.0, None, 0.0)
        # the matrix holds the first-order (upwind) advection at q_ref; the departure of the
        # flow from q_ref and the second-order face corrections act on the extrapolated film
        # temperature (second order, no iteration)
        rc, T0, out = self.rho_c_oil, self.T0, slice(self.nr - 1, None, self.nr)
        q = self._per_ring(flows)
        q_source = Q / self.op.g_sum
        y_ext = self._film(T if first else (1 + st.ratio) * T - st.ratio * T_prev)
        dq = q - self._q_ref_ring
        c = self._faces(y_ext + q_source, st.rim_temperature)
        explicit = self._upwind(q * (q_source + c) + dq * y_ext) - self.inlet * q * T0
        T_new = lu.solve(hist + rhs + self._spread(Q - rc * explicit))
        out_ring = self._film(T_new)[out]
        p_oil = rc * float(self._q_ref_ring[out] @ out_ring + dq[out] @ y_ext[out]
                           + q[out] @ (q_source[out] + c[out] - T0))
        return Advance(T_new, p_oil, None, q_flow)

    def surface(self, T, heat_b, heat_f) -> np.ndarray:
        """Interface temperature of each ring, ``T_f = (G1 T1 + G2 T2 + Q) / (G1 + G2)``.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        heat_b, heat_f : numpy.ndarray
            Interface and film heat of each ring [W] (their sum is Q).

        Returns
        -------
        numpy.ndarray
            Interface temperature of each ring [degC].
        """
        return self._film(T) + (heat_b + heat_f) / self.op.g_sum

    def shift_source(self, moved: np.ndarray) -> np.ndarray:
        """The source [W] of every cell of heat moved across the contact.

        Parameters
        ----------
        moved : numpy.ndarray
            Heat of each ring [W] moved from the steel plate's side to the lining's
            (``StepLoad.heat_shift``).

        Returns
        -------
        numpy.ndarray
            ``-moved`` at the plate's interface cells, ``+moved`` at the lining's.
        """
        vec = np.zeros(self.n)
        vec[self.op.i_sep] = -moved
        vec[self.op.i_lin] = moved
        return vec

    def separator_surface(self, T, surface, moved) -> np.ndarray:
        """The steel plate's own surface temperature at each ring, where the two sides of the
        contact differ: ``T_cell + q / G``, q the heat the contact passes into the plate's
        interface cell and G that cell's half-cell conductance.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        surface : numpy.ndarray
            Contact temperature of each ring [degC] (:meth:`surface`).
        moved : numpy.ndarray or None
            Heat of each ring moved to the lining's side [W] (``StepLoad.heat_shift``).

        Returns
        -------
        numpy.ndarray
            The plate's surface temperature of each ring [degC].
        """
        op = self.op
        cell = T[op.i_sep]
        rise = surface - cell if op.contact_share is None else \
            op.contact_share * (surface - cell)
        return cell + rise if moved is None else cell + rise - moved / op.g_sep

    def contact_temperature(self, T, surface) -> np.ndarray:
        """Contact (and film) temperature of each ring: the interface temperature itself.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        surface : numpy.ndarray
            Interface temperature of each ring [degC]
            (:meth:`wetclutch.simulate.thermal.AxisymModel.surface`).

        Returns
        -------
        numpy.ndarray
            ``surface`` [degC].
        """
        return surface

    film_temperature = contact_temperature

    def surface_stats(self, surface) -> tuple[float, float]:
        """Hottest and area-mean interface temperature.

        Parameters
        ----------
        surface : numpy.ndarray
            Interface temperature of each ring [degC]
            (:meth:`wetclutch.simulate.thermal.AxisymModel.surface`).

        Returns
        -------
        tuple of float
            Maximum and ring-area-weighted mean [degC].
        """
        return float(surface.max()), float(self.area_w @ surface)

    def node(self, T, surface) -> float:
        """Temperature at the thermocouple position.

        Bilinear in the separator's profile
        (``thermocouple_node``).

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        surface : numpy.ndarray
            Interface temperature of each ring [degC]
            (:meth:`wetclutch.simulate.thermal.AxisymModel.surface`).

        Returns
        -------
        float
            The node temperature [degC].
        """
        return thermocouple_node(T, self.idx_sd, surface[self.tc_ring], self.weights)

    def interface_maxima(self, surface) -> np.ndarray:
        """Hottest temperature of each interface.

        Parameters
        ----------
        surface : numpy.ndarray
            Interface temperature of each ring [degC], one block of ``nr`` per interface.

        Returns
        -------
        numpy.ndarray
            The maximum of each interface [degC], piston side first.
        """
        return surface.reshape(self.interfaces, self.nr).max(axis=1)

    def extra_outputs(self, T, contact) -> dict:
        """Series of this model beyond the core's: none.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.
        contact : numpy.ndarray
            Contact temperature of each ring [degC].

        Returns
        -------
        dict
            Empty.
        """
        return {}

    def capture(self, T):
        """The temperature field to keep at a field time.

        Parameters
        ----------
        T : numpy.ndarray
            Temperatures of every cell [degC], flattened z-major.

        Returns
        -------
        field : numpy.ndarray
            (nz, nr) temperatures [degC].
        extra : None
            No further field.
        """
        return T.reshape(self.grid.shape).copy(), None

    def finish(self, result: Result, extra_fields: dict) -> Result:
        """The core's result as this model returns it: unchanged.

        Parameters
        ----------
        result : wetclutch.simulate.thermal.Result
            The core's result.
        extra_fields : dict
            The second values of :meth:`wetclutch.simulate.thermal.AxisymModel.capture` by
            field time (None here).

        Returns
        -------
        wetclutch.simulate.thermal.Result
            ``result``.
        """
        return result


def simulate_axisym(cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *, scheme: str = "implicit",
             dt: float | None = None, refine: int = 1, field_times: tuple[float, ...] = (),
             progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None) -> Result:
    """Simulate ``duty`` on the clutch ``cfg`` with boundary friction ``mu(v, T, p)``.

    Parameters
    ----------
    cfg : ClutchConfig
        Clutch, effects and grid.
    duty : DutyCycle
        Slip speed [rad/s] and axial force [N] against time, and the start temperature [degC].
    mu : callable
        Friction coefficient at sliding speed [m/s], temperature [degC] and net pressure [Pa].
    scheme : {"implicit", "explicit"}
        BDF2 with a reused factorisation, or the explicit first-order scheme at its stability
        limit.
    dt : float, optional
        Time step [s] (implicit; default ``cfg.dt``).
    refine : int
        Multiplies every cell count of the grid.
    field_times : tuple of float
        Times [s] at which to keep the whole temperature field.
    progress : callable, optional
        Called with the fraction done after every step.
    flow_factors : FlowFactors, optional
        The lining's flow factors: a film effect then solves the force balance on them
        (E.31-E.37) instead of using a uniform film.

    Returns
    -------
    Result
        Series on the step times, fields, grid, warnings and the resolved effects.
    """
    model = AxisymModel(cfg, scheme=scheme, dt=dt, refine=refine)
    return core.simulate(model, cfg, duty, mu, field_times=field_times, progress=progress,
                         flow_factors=flow_factors,
                         load=pack_load if model.stacked else None)
