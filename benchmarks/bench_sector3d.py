"""Benchmark: the sector model against ``scipy.integrate.solve_ivp(method="BDF")`` with a sparse
Jacobian on the same semi-discretisation, at equal accuracy, in one process.

Run: ``python benchmarks/bench_sector3d.py`` (or ``benchmarks/run_all.py``). Table E.1 (preset
paper_e: temperature-dependent friction, axial heat loss, Robin rims), 20 kN, 0 -> 100 rpm in
10 s from 30 degC, pads touching, default grid (16 r x 9 theta cells, 20 z layers, 1,856
unknowns), the shipped lsc_fluid friction truth.

The peer's right-hand side and Newton matrix are the model's own (``SectorModel.rhs`` and
``SectorModel.jacobian`` after ``prepare``): C dT/dt = -K T + G_b T_ref + S Q(T_c) -
ubar(T_g, slip) (A_g T - b_g), with the pad contact temperature T_c = W T + Q(T_c) / g solved
to 1e-11 K and the groove viscosity at the groove oil's mean temperature; the Newton matrix
leaves the friction's and the viscosity's temperature dependence out. Our BDF2 converges to it
at second order. Errors and tuning: ``ode_compare``.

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
    """The sector model's semi-discretisation (pads touching) as an ODE in T: the prepared
    model's own ``rhs`` and ``jacobian``.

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
        prepared(m, cfg, duty, friction, SUPPORTED)
        self.rhs, self.jac = m.rhs, m.jacobian
        self.span = (float(duty.time[0]), float(duty.time[-1]))
        self.y0 = np.full(m.n, duty.start_temperature)

    def thermocouple(self, t, Y):
        """Thermocouple temperature [degC] at each time of ``t`` (columns of ``Y``)."""
        m = self.m
        return np.array([m.node(Y[:, k], m.surface(Y[:, k], m.heat(tk, Y[:, k]), None))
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
