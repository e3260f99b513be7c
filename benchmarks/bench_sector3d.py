"""Benchmark: the sector model against ``scipy.integrate.solve_ivp(method="BDF")`` with a sparse
Jacobian on the same semi-discretisation, at equal accuracy, in one process.

Run: ``python benchmarks/bench_sector3d.py`` (or ``benchmarks/run_all.py``). Table E.1 (preset
paper_e: temperature-dependent friction, axial heat loss, Robin rims), 20 kN, 0 -> 100 rpm in
10 s from 30 degC, pads touching, default grid (16 r x 9 theta cells, 20 z layers, 1,856
unknowns), the shipped lsc_fluid friction truth.

The peer's right-hand side is the model's own assembly (``SectorModel`` after ``prepare``:
capacities, the conduction and boundary operator, the pad heat split, the radial-groove
advection per unit centrifugal velocity): C dT/dt = -K T + G_b T_ref + S Q(T_c) -
ubar(T_g, slip) (A_g T - b_g), with the pad contact temperature T_c = W T + Q(T_c) / g solved
to 1e-11 K and the groove viscosity at the groove oil's mean temperature. Our BDF2 converges to
it at second order. Errors and tuning: ``ode_compare``.

Not compared: the film variant (hydrodynamic_torque with the lining's flow factors), whose
force balance on the flow factors and film unknowns would have to be written into the ODE as
well; it is timed for ours only (extra line).
"""

import json
import sys
import warnings
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
import scipy.sparse as sp
from bench_flow_factors import lining_table
from ode_compare import compare, prepared
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
import generate  # noqa: E402
import wetclutch.wcdata  # noqa: E402
from wetclutch.simulate import (  # noqa: E402
    RPM,
    DutyCycle,
    FrictionRangeWarning,  # noqa: E402
    preset,  # noqa: E402
)
from wetclutch.simulate.film import FlowFactors  # noqa: E402
from wetclutch.simulate.thermal import SectorModel  # noqa: E402
from wetclutch.simulate.thermal import simulate_sector as simulate  # noqa: E402

SUPPORTED = {"temperature_dependent_friction", "axial_heat_loss"}
TARGET = 0.01   # K at the thermocouple


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def duty_20kn():
    return DutyCycle(np.array([0.0, 10.0]), np.array([0.0, 100.0]) * RPM, np.full(2, 20e3),
                     30.0, "paper_e")


class SectorODE:
    """The sector model's semi-discretisation (pads touching) as an ODE in T.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        Clutch, grid and effects (a subset of ``SUPPORTED``).
    duty : wetclutch.simulate.DutyCycle
        The duty.
    friction : callable
        ``mu(v, T, p)``.
    """

    def __init__(self, cfg, duty, friction):
        self.m = m = SectorModel(cfg, cfg.pattern, dt=None, pad_cells_r=4, pad_cells_theta=6,
                                 theta_cells=4)
        self.eff = eff = prepared(m, cfg, duty, friction, SUPPORTED)
        s, pad, n = m.sys, m.g.pad, m.n
        self.duty, self.mu, self.T0, self.fluid = duty, friction, duty.start_temperature, cfg.fluid
        _, t_amb = eff.axial_faces()
        bG = m.boundary_G
        self.fixed = t_amb * (bG[0] + bG[1]) + self.T0 * (bG[2] + bG[3])   # no sump
        self.inv_c = 1 / m.C
        k = np.arange(int(pad.sum()))
        cells = np.r_[m.sep[pad], m.top[pad]]
        # pad heat onto the separator and disc cells (S), cells to contact temperature (W)
        self.S = sp.csr_matrix((np.r_[s.w_sd[pad], 1 - s.w_sd[pad]], (cells, np.r_[k, k])),
                               shape=(n, k.size))
        self.W = sp.csr_matrix((np.r_[s.g_sd[pad], s.g_fd[pad]] / np.r_[s.g_sum[pad],
                                                                     s.g_sum[pad]],
                                (np.r_[k, k], cells)), shape=(k.size, n))
        self.g_sum = s.g_sum[pad]
        # groove advection per unit ubar, as SectorModel.advance builds it
        lines = m.groove_lines
        per_line = (s.groove_q * m.rho_oil * cfg.fluid.cp).ravel()       # W/K per m/s
        f = np.repeat(per_line, lines.shape[1])
        up = np.c_[np.full((lines.shape[0], 1), -1), lines[:, :-1]].ravel()
        here, inner = lines.ravel(), up >= 0
        self.A_g = (sp.csr_matrix((f, (here, here)), shape=(n, n))
                    + sp.csr_matrix((-f[inner], (here[inner], up[inner])), shape=(n, n))).tocsr()
        self.b_g = np.zeros(n)
        self.b_g[lines[:, 0]] = per_line * self.T0
        self.groove_cells = s.groove_cells.ravel()
        self.r_mid = 0.5 * (m.g.r_faces[0] + m.g.r_faces[-1])
        self.span = (float(duty.time[0]), float(duty.time[-1]))
        self.y0 = np.full(n, self.T0)
        # Newton matrix: conduction, boundaries, groove advection exactly; the friction's and
        # the viscosity's derivatives are left out
        self.J_cond = (sp.diags(-self.inv_c) @ s.K).tocsr()
        self.J_adv = (sp.diags(-self.inv_c) @ self.A_g).tocsr()

    def ubar(self, t, T):
        """Centrifugal mean groove velocity [m/s] (E.12 at mid radius), at the groove oil's
        mean temperature."""
        m = self.m
        slip, sep = float(self.duty.at(t)[0]), float(self.duty.separator_at(t))
        vbar = self.r_mid * 0.5 * (2 * sep + slip)
        eta = self.fluid.viscosity(float(T[self.groove_cells].mean()))
        return m.depth**2 / (12 * eta) * m.rho_oil * vbar**2 / self.r_mid

    def heat(self, t, T):
        """Friction heat Q [W] of each pad cell at its contact temperature."""
        m = self.m
        slip, force = (float(x) for x in self.duty.at(t))
        p = force / m.contact_area
        v = m.radius * slip
        base = self.W @ T
        Tc = base
        Q = np.zeros_like(base)
        for _ in range(50):   # T_c = W T + Q(T_c) / g: a contraction
            Q = self.mu(v, self.eff.friction_temperature(Tc), p) * p * v * m.area
            new = base + Q / self.g_sum
            done = np.max(np.abs(new - Tc)) < 1e-11
            Tc = new
            if done:
                break
        return Q

    def rhs(self, t, T):
        """dT/dt [K/s]."""
        u = self.ubar(t, T)
        return (-(self.m.sys.K @ T) + self.fixed + self.S @ self.heat(t, T)
                - u * (self.A_g @ T - self.b_g)) * self.inv_c

    def jac(self, t, T):
        """The sparse Newton matrix at (t, T)."""
        return (self.J_cond + self.ubar(t, T) * self.J_adv).tocsc()

    def thermocouple(self, t, Y):
        """Thermocouple temperature [degC] at each time of ``t`` (columns of ``Y``)."""
        m = self.m
        return np.array([m.node(Y[:, k], m.surface(Y[:, k], self.heat(tk, Y[:, k]), None))
                         for k, tk in enumerate(t)])


def film_friction():
    """The pooled Eq. 7.1 fit of the shipped bronze_normal / lsc_fluid sweeps."""
    from wetclutch.calibration import fit_surface, flooded_samples, surface_dataset
    from wetclutch.simulate import Friction

    manifest = json.loads((ROOT / "datasets" / "manifest.json").read_text())
    sweeps = [wetclutch.wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"]) for e in manifest
              if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
              and e["fluid"] == "lsc_fluid"]
    return Friction(surface_dataset(fit_surface(flooded_samples(sweeps)),
                                    material="bronze_normal", fluid="lsc_fluid", pressure=None,
                                    parents=[]))


def run(quick: bool = False, repeats=3, film=True):
    """The benchmark's row (pads touching) and, as an extra, ours with the film.

    Parameters
    ----------
    quick : bool
        One timed call each and no film run (``benchmarks/run_all.py``'s quick run).
    repeats : int
        Timed calls of each solver.
    film : bool
        Also time ours once with the film of the lining's flow factors (no peer).

    Returns
    -------
    dict
        ``rows`` and ``extra``.
    """
    if quick:
        repeats, film = 1, False
    cfg, duty = preset("paper_e"), duty_20kn()
    row = compare(lambda dt: simulate(cfg, duty, mu, dt=dt), lambda: SectorODE(cfg, duty, mu),
                  (0.0, 10.0), TARGET, repeats)
    g = SectorModel(cfg, cfg.pattern, dt=None, pad_cells_r=4, pad_cells_theta=6,
                    theta_cells=4).g
    rows = [{"name": "sector model, paper_e, pads touching", **row,
             "case": f"20 kN, 0 -> 100 rpm in 10 s, {g.r.size} r x {g.theta.size} theta, "
                     f"{g.z.size} z layers"}]
    extra = {}
    if film:
        ff, fit = FlowFactors(lining_table()[1]), film_friction()
        with_film = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FrictionRangeWarning)
            t_film, res = best_of(lambda: simulate(with_film, duty, fit, flow_factors=ff), 1)
        extra["film_ours"] = {"label": "ours only: the same duty with the film of the lining's "
                                       "flow factors (hydrodynamic_torque), dt = 0.1 s",
                              "time_s": t_film, "steps": res.steps}
    return {"peer_short": "solve_ivp BDF, sparse Jacobian",
            "title": "Sector model (paper E)",
            "peer": "scipy.integrate.solve_ivp(method='BDF'), sparse Newton matrix from the "
                    "model's own operators",
            "criterion": f"max |T_tc - T_ref| at every 0.5 s <= {TARGET} K; T_ref: Radau at "
                         "rtol = atol = 1e-10 on the same ODE",
            "rows": rows, "extra": extra}


if __name__ == "__main__":
    from run_all import print_result
    print_result("sector3d", run())
