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

Interface cooling flow (Eqs. A.9-A.12, consistent form)
-------------------------------------------------------
Eq. A.9 as printed advects with rho c_p u_oil r dT/dr, u_oil = Q_oil / (h_mean 2 pi r): r / h_mean
(about 4,700) times what a film of thickness h_mean moving at u_oil carries. Here the film
carries rho c_p u_oil h_mean dT/dr per unit area, i.e. rho c_p Q_oil (T_f,i - T_f,i-1) leaves
annulus i (upwind from the inlet at r_in), so the oil removes exactly rho c_p Q_oil (T_out - T_in).
The film temperature is the conduction face temperature (its own cooling is left out of T_f; the
sink is the one applied, so the energy balance is exact). Eq. A.9 also writes k_cd where the
lining's k_fl belongs; the conductances here are the lining's.

Boundaries
----------
Outer axial faces: insulated (Eq. A.2) or -k dT/dn = alpha_z (T - T_amb) (``axial_heat_loss``).
Radial rims: fixed temperatures (paper A: the start temperature at r_in, the sump at r_out) or
-k dT/dn = alpha_r (T - T_ref) (Eq. E.2 with the conductivity).

Time stepping
-------------
Second-order backward differences (BDF2; the first step backward Euler) with the friction and the
cooling flow evaluated at the linearly extrapolated interface temperature, so the scheme is second
order in time for smooth duties. The matrix (with the cooling flow frozen at a reference value)
is factorised once and reused; the change of Q_oil from the reference is handled by defect
correction and the factorisation renewed only when Q_oil moves by half of the reference.
``scheme="explicit"`` is the thesis' first-order explicit method at its stability limit, on the
same grid, for comparison.

Hydrodynamic torque
-------------------
``hydrodynamic_torque`` adds the film shear eta(T_f) v / h on the lands (phi of each annulus) to
the torque and its power to the source: with a uniform film ``h_film``, or with the surface's flow
factors (``simulate.reynolds``), where the separation follows from the force balance
axial force = contact load + film load and the shear is eta v (d + 3 e) at that separation
(E.35); the boundary friction then acts at the contact pressure (E.36).

Energies (J, cumulative), each from its own flux: ``energy_generated`` (the source applied, equal
to the integral of torque x slip), ``energy_absorbed`` (sum of rho c_p V dT), ``energy_oil``
(rho c_p Q_oil (T_out - T_in)), ``energy_boundary`` (all outer faces and rims); ``energy_sump``
is what the sump has gained.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .config import LAYERS, ClutchConfig
from .duty import DutyCycle
from .flow_factors import FlowFactors
from .reynolds import force_balance

RPM = 60 / (2 * np.pi)   # rpm per rad/s
MuFunc = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass
class Grid:
    """Finite-volume grid: cell centres, sizes, properties and conductances."""

    r_faces: np.ndarray
    r: np.ndarray
    z_faces: np.ndarray
    z: np.ndarray
    dz: np.ndarray
    layer: np.ndarray          # layer index of each z cell
    k: np.ndarray              # per z cell
    rho_cp: np.ndarray         # per z cell
    n_sd: int                  # number of separator cells: the interface is below cell n_sd

    @property
    def shape(self) -> tuple[int, int]:
        return self.z.size, self.r.size

    @property
    def ring_area(self) -> np.ndarray:
        return np.pi * (self.r_faces[1:] ** 2 - self.r_faces[:-1] ** 2)


def make_grid(cfg: ClutchConfig, refine: int = 1) -> Grid:
    """The grid of ``cfg`` (``refine`` multiplies every cell count)."""
    r_faces = np.linspace(cfg.r_in, cfg.r_out, cfg.nr * refine + 1)
    z_faces, layer = [0.0], []
    for idx, name in enumerate(LAYERS):
        n = cfg.nz[name] * refine
        z_faces += list(z_faces[-1] + cfg.thickness[name] * np.arange(1, n + 1) / n)
        layer += [idx] * n
    z_faces = np.array(z_faces)
    layer = np.array(layer)
    mats = [cfg.materials[name] for name in LAYERS]
    k = np.array([mats[i].k for i in layer])
    rho_cp = np.array([mats[i].rho * mats[i].cp for i in layer])
    return Grid(r_faces, 0.5 * (r_faces[1:] + r_faces[:-1]), z_faces,
                0.5 * (z_faces[1:] + z_faces[:-1]), np.diff(z_faces), layer, k, rho_cp,
                cfg.nz["separator"] * refine)


@dataclass
class Operator:
    """Assembled conduction operator and the pieces that act on the interface and boundaries."""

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


def assemble(cfg: ClutchConfig, g: Grid) -> Operator:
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
    for j in range(nz - 1):
        G = ring / (g.dz[j] / (2 * g.k[j]) + g.dz[j + 1] / (2 * g.k[j + 1]))
        for i in range(nr):
            couple(idx[j, i], idx[j + 1, i], G[i])
    K = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))

    # boundary conductances: 0 bottom face (separator), 1 top face (core), 2 r_in, 3 r_out
    bG = np.zeros((4, n))
    alpha_z = cfg.effects.get("axial_heat_loss", {}).get("alpha_z", 0.0)
    if alpha_z > 0:
        for face, j in ((0, 0), (1, nz - 1)):
            bG[face, idx[j]] = ring / (1 / alpha_z + g.dz[j] / (2 * g.k[j]))
    half = 0.5 * (g.r_faces[1] - g.r_faces[0]), 0.5 * (g.r_faces[-1] - g.r_faces[-2])
    for face, i, rf, h in ((2, 0, g.r_faces[0], half[0]), (3, nr - 1, g.r_faces[-1], half[1])):
        area = 2 * np.pi * rf * g.dz
        if cfg.radial_boundary == "fixed":
            bG[face, idx[:, i]] = g.k * area / h
        elif cfg.alpha_r > 0:
            bG[face, idx[:, i]] = area / (1 / cfg.alpha_r + h / g.k)

    j1, j2 = g.n_sd - 1, g.n_sd
    G1 = g.k[j1] * ring / (g.dz[j1] / 2)
    G2 = g.k[j2] * ring / (g.dz[j2] / 2)
    w_sd = G1 / (G1 + G2)
    i_sd, i_fl = idx[j1], idx[j2]
    ar = np.arange(nr)
    E = sp.csr_matrix((np.r_[w_sd, 1 - w_sd], (np.r_[i_sd, i_fl], np.r_[ar, ar])), shape=(n, nr))
    W = sp.csr_matrix((np.r_[w_sd, 1 - w_sd], (np.r_[ar, ar], np.r_[i_sd, i_fl])), shape=(nr, n))
    D = sp.csr_matrix(sp.eye(nr) - sp.eye(nr, k=-1))
    return Operator(C, K, bG, w_sd, G1 + G2, i_sd, i_fl, E, W, D)


def cooling_flow(params: dict, slip: float, t_mean: float) -> float:
    """Q_oil [m3/s] of Eq. A.12 with delta-omega in rpm and T_mean in degC, clipped to
    [0, Q_tot]: Q_oil = Q_tot (a (dw + 1)^b + c T_mean^d + e)."""
    p = params
    share = p["a"] * (slip * RPM + 1) ** p["b"] + p["c"] * max(t_mean, 0.0) ** p["d"] + p["e"]
    return float(np.clip(p["Q_tot"] * share, 0.0, p["Q_tot"]))


@dataclass
class Result:
    """Time series of a simulation (arrays over ``time``) and optional temperature fields."""

    time: np.ndarray
    series: dict[str, np.ndarray]
    fields: dict[float, np.ndarray]
    grid: Grid
    dt: float
    steps: int
    warnings: list[str]


def thermocouple_weights(cfg: ClutchConfig, g: Grid):
    """Interpolation of the thermocouple value from the separator's cells and the interface."""
    z_tc = g.z_faces[g.n_sd] - cfg.thermocouple_depth
    zs = np.r_[0.0, g.z[: g.n_sd], g.z_faces[g.n_sd]]  # outer face, cells, interface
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
    ``thermocouple_weights``."""
    jz, wz, ir, wr = weights

    def value(m: int, i: int) -> float:
        if m == 0:
            return T[idx_sd[0, i]]
        if m <= idx_sd.shape[0]:
            return T[idx_sd[m - 1, i]]
        return interface[i]

    return ((value(jz, ir) * (1 - wr) + value(jz, ir + 1) * wr) * (1 - wz)
            + (value(jz + 1, ir) * (1 - wr) + value(jz + 1, ir + 1) * wr) * wz)


def simulate(cfg: ClutchConfig, duty: DutyCycle, mu: MuFunc, *, scheme: str = "implicit",
             dt: float | None = None, refine: int = 1, field_times: tuple[float, ...] = (),
             progress: Callable[[float], None] | None = None,
             flow_factors: FlowFactors | None = None) -> Result:
    """Simulate ``duty`` on the clutch ``cfg`` with boundary friction ``mu(v, T, p)``.

    Parameters
    ----------
    cfg : ClutchConfig
        Clutch, preset effects and grid.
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
    flow_factors : FlowFactors, optional
        With ``hydrodynamic_torque``: the film from the surface's flow factors (E.31-E.37) at
        the separation where contact and film carry the axial force, instead of ``h_film``.
    """
    g = make_grid(cfg, refine)
    op = assemble(cfg, g)
    nz, nr = g.shape
    n = nz * nr
    eff = cfg.effects
    T0 = duty.start_temperature
    phi = cfg.net_fraction
    fl = cfg.fluid
    ring = g.ring_area
    cool = eff.get("interface_cooling_flow")
    sump = eff.get("sump_heating")
    hydro = eff.get("hydrodynamic_torque")
    load = eff.get("load_dependent_friction")
    lag = eff.get("thermocouple_lag", {}).get("tau", 0.0)
    t_amb = eff.get("axial_heat_loss", {}).get("T_amb") or T0
    rho_oil = fl.rho_40 * (1 - fl.expansion * (T0 - 40.0))
    oil_capacity = rho_oil * fl.cp * sump["V_sump"] if sump else np.inf
    p_ref = load.get("p_ref") if load else None
    if load and p_ref is None:  # no friction dataset to take it from: the duty's first pressure
        p_ref = float(duty.axial_force[0]) / cfg.net_area
    K_total = op.K + sp.diags(op.boundary_G.sum(axis=0))
    M_adv = (rho_oil * fl.cp) * (op.E @ op.D @ op.W)  # sink per unit Q_oil [W/(K m3/s)]
    inlet = np.zeros(nr)
    inlet[0] = 1.0  # the oil enters the film at r_in at the start temperature

    if scheme == "explicit":
        step = 0.99 * float(np.min(op.C / K_total.diagonal()))
    elif scheme == "implicit":
        step = float(dt or cfg.dt)
    else:
        raise ValueError(f"unknown scheme {scheme!r}")
    nsteps = max(int(np.ceil(duty.duration / step - 1e-9)), 1)
    step = duty.duration / nsteps
    times = duty.time[0] + step * np.arange(nsteps + 1)
    slip_t, force_t = duty.at(times)
    separator_t = duty.separator_at(times)
    pattern = cfg.pattern if (hydro and flow_factors is not None) else None

    weights = thermocouple_weights(cfg, g)
    idx_sd = np.arange(g.n_sd * nr).reshape(g.n_sd, nr)
    T = np.full(n, T0)
    T_prev = T.copy()
    Tf_prev = Tf = np.full(nr, T0)
    T_sump = T0
    reading = T0
    out = {k: np.zeros(nsteps + 1) for k in (
        "torque", "torque_boundary", "torque_hydrodynamic", "temperature", "temperature_node",
        "interface_temperature_max", "interface_temperature_mean", "sump_temperature",
        "energy_generated", "energy_absorbed", "energy_oil", "energy_boundary", "energy_sump",
        "cooling_flow", "friction_mean", "separation", "film_load", "film_thickness")}
    for key in ("separation", "film_load", "film_thickness"):  # only with a film model
        out[key][:] = np.nan
    out["temperature"][0] = out["temperature_node"][0] = T0
    for key in ("interface_temperature_max", "interface_temperature_mean", "sump_temperature"):
        out[key][0] = T0
    fields: dict[float, np.ndarray] = {}
    wanted = sorted(field_times)
    if wanted and wanted[0] <= times[0]:
        fields[float(times[0])] = T.reshape(nz, nr).copy()
    factor_cache: dict = {}
    warn_list: list[str] = []
    area_w = ring / ring.sum()

    def factor(kind: str, q_ref: float):
        key = (kind, round(q_ref, 15))
        if key not in factor_cache:
            coef = 1.5 if kind == "bdf2" else 1.0
            A = sp.diags(coef * op.C / step) + K_total + q_ref * M_adv
            factor_cache.clear()
            factor_cache[key] = spla.splu(A.tocsc())
        return factor_cache[key]

    q_ref = None
    e_gen = e_oil = e_bnd = 0.0
    rho_c_oil = rho_oil * fl.cp

    def spread(x):
        """Ring values onto the two interface cells with the continuity split."""
        vec = np.zeros(n)
        vec[op.i_sd] = op.w_sd * x
        vec[op.i_fl] = (1 - op.w_sd) * x
        return vec

    def film(T_cells):
        """Conduction part of the interface temperature (without the source term)."""
        return op.w_sd * T_cells[op.i_sd] + (1 - op.w_sd) * T_cells[op.i_fl]

    def upwind(y):
        """y_i - y_(i-1) along r, the inlet value excluded."""
        d = y.copy()
        d[1:] -= y[:-1]
        return d

    for s in range(1, nsteps + 1):
        t = times[s]
        slip, force = float(slip_t[s]), float(force_t[s])
        p_net = force / cfg.net_area
        extrapolate = scheme == "implicit" and s > 1
        Tf_est = 2 * Tf - Tf_prev if extrapolate else Tf
        T_mu = Tf_est if "temperature_dependent_friction" in eff else np.full(nr, T0)
        v = g.r * slip
        if hydro:
            eta = fl.eta_40 * np.exp(-fl.viscosity_beta * (Tf_est - 40.0))
        if pattern is not None:
            # E.31-E.37: contact + film carry the force; for a uniform separation the film
            # shear is eta v (d + 3 e) exactly (the pressure term integrates to zero per pad)
            lands = force_balance(pattern, flow_factors, force, float(area_w @ eta),
                                  float(separator_t[s]) + slip, float(separator_t[s]), rho_oil,
                                  net_area=cfg.net_area)
            p_net = max(force - lands.load, 0.0) / cfg.net_area
            tau_h = eta * v * float(flow_factors.shear_factor(lands.separation))
            out["separation"][s], out["film_load"][s] = lands.separation, lands.load
            out["film_thickness"][s] = lands.mean_gap
        elif hydro:
            tau_h = eta * v / hydro["h_film"]         # shear stress on the lands
            out["film_thickness"][s] = hydro["h_film"]
        mu_r = np.asarray(mu(v, T_mu, np.full(nr, p_net)), dtype=float)
        if load and load["n"] != 0.0:
            mu_r = mu_r * (p_net / p_ref) ** (-load["n"])
        Q_b = phi * mu_r * p_net * v * ring           # W per ring
        torque_b = float(np.sum(phi * mu_r * p_net * g.r * ring))
        if hydro:
            torque_h = float(np.sum(phi * tau_h * g.r * ring))
            Q = Q_b + phi * tau_h * v * ring
        else:
            torque_h = 0.0
            Q = Q_b
        q_oil = cooling_flow(cool, slip, float(area_w @ Tf_est)) if cool else 0.0
        # (friction and cooling at the extrapolated interface temperature: second order)
        src = spread(Q)
        q_source = Q / op.g_sum
        T_ref = np.array([t_amb, t_amb, T0, T_sump])
        b_bnd = T_ref @ op.boundary_G
        if scheme == "explicit":
            sink = q_oil * rho_c_oil * spread(upwind(film(T) + q_source) - inlet * T0)
            T_new = T + step * (-(K_total @ T) + b_bnd + src - sink) / op.C
            p_oil = q_oil * rho_c_oil * (film(T)[-1] + q_source[-1] - T0)
        else:
            kind = "be" if s == 1 else "bdf2"
            if q_ref is None or abs(q_oil - q_ref) > 0.2 * max(q_ref, 1e-12):
                q_ref = q_oil
            lu = factor(kind, q_ref)
            hist = op.C * T / step if kind == "be" else op.C * (2 * T - 0.5 * T_prev) / step
            # the cooling flow's departure from the factorised q_ref acts on the extrapolated
            # field (second order, no iteration)
            T_ext = 2 * T - T_prev if extrapolate else T
            dq = q_oil - q_ref
            fixed = q_oil * rho_c_oil * spread(upwind(q_source) - inlet * T0)
            correction = dq * rho_c_oil * spread(upwind(film(T_ext)))
            T_new = lu.solve(hist + b_bnd + src - fixed - correction)
            p_oil = rho_c_oil * (q_ref * film(T_new)[-1] + dq * film(T_ext)[-1]
                                 + q_oil * (q_source[-1] - T0))
        T_prev, T = T, T_new
        Tf_prev = Tf
        Tf = op.w_sd * T[op.i_sd] + (1 - op.w_sd) * T[op.i_fl] + Q / op.g_sum
        # fluxes at the level the step used
        T_flux = T_prev if scheme == "explicit" else T
        bnd_flux = op.boundary_G * (T_flux[None, :] - T_ref[:, None])
        e_gen += float(Q.sum()) * step
        e_oil += p_oil * step
        e_bnd += float(bnd_flux.sum()) * step
        if sump:
            T_sump += (p_oil + float(bnd_flux[3].sum())) * step / oil_capacity
        node = thermocouple_node(T, idx_sd, Tf, weights)
        reading = node if lag == 0 else reading + (1 - np.exp(-step / lag)) * (node - reading)
        scale = cfg.interfaces
        out["torque_boundary"][s] = scale * torque_b
        out["torque_hydrodynamic"][s] = scale * torque_h
        out["torque"][s] = scale * (torque_b + torque_h)
        out["temperature"][s] = reading
        out["temperature_node"][s] = node
        out["interface_temperature_max"][s] = float(Tf.max())
        out["interface_temperature_mean"][s] = float(area_w @ Tf)
        out["sump_temperature"][s] = T_sump
        out["energy_generated"][s] = scale * e_gen
        out["energy_absorbed"][s] = scale * float(op.C @ (T - T0))
        out["energy_oil"][s] = scale * e_oil
        out["energy_boundary"][s] = scale * e_bnd
        out["energy_sump"][s] = scale * (T_sump - T0) * (oil_capacity if sump else 0.0)
        out["cooling_flow"][s] = q_oil
        out["friction_mean"][s] = float(area_w @ mu_r)
        while wanted and wanted[0] <= t + 1e-9 and wanted[0] > t - step + 1e-9:
            fields[float(wanted.pop(0))] = T.reshape(nz, nr).copy()
        if progress is not None:
            progress(t / times[-1])
    out["friction_mean"][0] = out["friction_mean"][1]
    for key in ("torque", "torque_boundary", "torque_hydrodynamic", "cooling_flow",
                "separation", "film_load", "film_thickness"):
        out[key][0] = out[key][1]
    out["slip_speed"] = slip_t
    out["axial_force"] = force_t
    if hasattr(mu, "warnings"):
        warn_list = list(mu.warnings)
    return Result(times, out, fields, g, step, nsteps, warn_list)
