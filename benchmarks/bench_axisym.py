"""Benchmark: the axisymmetric model against ``scipy.integrate.solve_ivp(method="BDF")`` with a
sparse Jacobian on the same semi-discretisation, at equal accuracy, in one process.

Run: ``python benchmarks/bench_axisym.py [--quick]`` (or ``benchmarks/run_all.py``). Case 2 (30
s) at 25.3 kN from 77 degC on preset paper_a (its effects: temperature-dependent friction, the
A.12 interface cooling flow with van Leer faces, the sump), default 20 x 14 grid, the shipped
lsc_fluid friction truth (datasets/generate.py); a second row with the sump switched off.

The peer's right-hand side is the model's own semi-discretisation (``AxisymModel.rhs`` and
``AxisymModel.jacobian`` after ``prepare``: capacities C, conduction and boundary operator K,
the interface's split and advection operators), C dT/dt = -K T + G_b T_ref + E (Q(T_f) - A(q,
T_f)) with the interface temperature T_f = W T + Q(T_f) / g solved to 1e-11 K, and the sump's
own ODE. Our BDF2 with extrapolated nonlinear terms, the sump's ODE stepped by it too,
converges to it at second order. Errors and tuning: ``ode_compare``. Extra line (not a
peer): the thesis' explicit scheme at its stability limit, the old benchmark's baseline.
"""

import sys
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
import scipy.sparse as sp
from ode_compare import compare, prepared
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
import generate  # noqa: E402
from wetclutch.simulate import (  # noqa: E402
    case2,  # noqa: E402
    preset,  # noqa: E402
)
from wetclutch.simulate.thermal import AxisymModel  # noqa: E402
from wetclutch.simulate.thermal import simulate_axisym as simulate  # noqa: E402
from wetclutch.simulate.thermal.effects import cooling_flow  # noqa: E402

# the effects whose terms the ODE below writes out; any other is refused
SUPPORTED = {"temperature_dependent_friction", "interface_cooling_flow", "sump_heating",
             "axial_heat_loss"}
TARGET = 0.01   # K at the thermocouple


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


class AxisymODE:
    """The axisymmetric model's semi-discretisation as an ODE in (T, T_sump).

    The cells' rate and Newton matrix are the prepared model's own (``AxisymModel.rhs`` and
    ``AxisymModel.jacobian``); this class adds what the model core does around them: the
    duty, the friction at the interface temperature (solved to 1e-11 K) and the sump.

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
        self.m = m = AxisymModel(cfg)
        self.eff = eff = prepared(m, cfg, duty, friction, SUPPORTED)
        self.duty, self.mu, self.T0 = duty, friction, duty.start_temperature
        self.flow = eff.params.get("interface_cooling_flow")
        self.capacity = eff.reservoir()
        _, t_amb = eff.axial_faces()
        bG = m.boundary_G
        self.fixed = t_amb * (bG[0] + bG[1]) + self.T0 * bG[2]   # W, the sump's rim apart
        self.g3 = bG[3]
        self.weights = m.area / m.area.sum()
        self.span = (float(duty.time[0]), float(duty.time[-1]))
        self.y0 = np.full(m.n + 1, self.T0)
        cap = self.capacity or np.inf
        self.col = sp.csr_matrix((self.g3 / m.C)[:, None])
        self.row = sp.csr_matrix(self.g3[None, :] / cap)
        self.corner = sp.csr_matrix([[-self.g3.sum() / cap]])

    def interface(self, t, T):
        """Interface temperature T_f [degC] and heat Q [W] of each ring, and the cooling flow
        [m3/s] at time ``t``."""
        m = self.m
        slip, force = (float(x) for x in self.duty.at(t))
        p = force / m.contact_area
        v = m.radius * slip
        Tf = m.surface(T, 0.0, 0.0)
        for _ in range(50):   # T_f = W T + Q(T_f) / g: a contraction (Q / g is a few K)
            Q = self.mu(v, self.eff.friction_temperature(Tf), p) * p * v * m.area
            new = m.surface(T, Q, 0.0)
            done = np.max(np.abs(new - Tf)) < 1e-11
            Tf = new
            if done:
                break
        q = cooling_flow(self.flow, slip, float(self.weights @ Tf)) if self.flow else 0.0
        return Tf, Q, q

    def rhs(self, t, y):
        """dy/dt of (T, T_sump) [K/s]."""
        T, Ts = y[:-1], y[-1]
        _, Q, q = self.interface(t, T)
        dT, oil = self.m.rhs(T, Q, q, self.fixed + self.g3 * Ts, Ts)
        dTs = 0.0
        if self.capacity is not None:
            dTs = (oil + self.g3 @ T - self.g3.sum() * Ts) / self.capacity
        return np.r_[dT, dTs]

    def jac(self, t, y):
        """The sparse Newton matrix at (t, y)."""
        q = self.interface(t, y[:-1])[2]
        return sp.bmat([[self.m.jacobian(q), self.col], [self.row, self.corner]],
                       format="csc")

    def thermocouple(self, t, Y):
        """Thermocouple temperature [degC] at each time of ``t`` (columns of ``Y``)."""
        return np.array([self.m.node(Y[:-1, k], self.interface(tk, Y[:-1, k])[0])
                         for k, tk in enumerate(t)])


def case(cfg, label: str, repeats: int) -> dict:
    """One equal-accuracy row for ``cfg`` on Case 2 at 25.3 kN from 77 degC."""
    duty = case2(25300, 77)
    row = compare(lambda dt: simulate(cfg, duty, mu, dt=dt), lambda: AxisymODE(cfg, duty, mu),
                  (float(duty.time[0]), float(duty.time[-1])), TARGET, repeats)
    g = AxisymModel(cfg).grid
    return {"name": f"axisymmetric, {label}", **row,
            "case": f"Case 2, 25.3 kN, 77 degC, {g.r.size} x {g.z.size} cells (r x z)"}


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        paper_a as shipped only, one timed call each, no explicit run; else also without
        the sump, best of 3, and the explicit scheme once (the extra line).

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    cfg = preset("paper_a")
    repeats = 1 if quick else 3
    rows = [case(cfg, "paper_a", repeats)]
    extra = {}
    if not quick:
        no_sump = cfg.with_effects({k: v for k, v in cfg.effects.items()
                                    if k != "sump_heating"})
        rows.append(case(no_sump, "paper_a without the sump", repeats))
        duty = case2(25300, 77)
        t_exp, res = best_of(lambda: simulate(cfg, duty, mu, scheme="explicit"), 1)
        extra["explicit_scheme"] = {
            "label": "strawman, not a peer: the thesis' explicit scheme at its stability limit",
            "time_s": t_exp, "steps": res.steps, "ratio_to_ours": t_exp / rows[0]["ours_s"]}
    return {"peer_short": "solve_ivp BDF, sparse Jacobian",
            "title": "Axisymmetric model (paper A)",
            "peer": "scipy.integrate.solve_ivp(method='BDF'), sparse Newton matrix from the "
                    "model's own operators",
            "criterion": f"max |T_tc - T_ref| at every 0.5 s <= {TARGET} K; T_ref: Radau at "
                         "rtol = atol = 1e-10 on the same ODE",
            "rows": rows, "extra": extra}


if __name__ == "__main__":
    from run_all import print_result
    print_result("axisym", run(quick="--quick" in sys.argv))
