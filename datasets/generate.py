"""Seeded generator of the shipped lab datasets (raw files as the lab instruments write them).

Run ``python datasets/generate.py`` from the repository root to rewrite ``datasets/raw/``,
``datasets/manifest.json`` and ``datasets/truth.json``; the same seed gives the same bytes. The rig
traces are frozen data (their sha256 are in the manifest) and are rewritten only by
``python datasets/generate.py --rig-traces``.
Every true parameter behind every file is in ``truth.json`` and explained in ``README.md``.

Three sintered-bronze friction materials (normal, high and low density; paper C) and two fluids
(``lsc_fluid``, the limited-slip fluid of the thesis, and ``atf``, an ATF-like fluid whose
friction falls with speed at high temperature) are described by:

* pin-on-disc flooded sweeps (paper B): 0 -> 0.5 -> 0 m/s in 30 s, 16 start temperatures
  22..97 degC, 4, 6 and 8 MPa on a 3.0 mm pin, 10 Hz, with frictional heating of the pin;
* high-speed flooded sweeps of the ``atf`` pairs, 0 -> 30 -> 0 m/s at 0.5, 1 and 2 MPa, for
  engagements (a second Eq. 7.1 truth);
* pin-on-disc starved constant-speed runs (paper D): 0.2 m/s for 3 h, per material and edge type;
* permeability balance logs (paper C): bulk and edge balances at 0.1 g resolution, sealed and
  steel counter surfaces, grooved and ungrooved specimens, three pressure steps each;
* one topography per material (Ra about 18.7 um, Rsk about -1.26 for the normal one; section 6.6);
* one compression test per material with its empty-machine run (section 6.1);
* open-clutch drag curves, two sets: the drag model's own form and a smoother breakup;
* frozen rig traces and SAE No. 2-style engagement traces (``--rig-traces``,
  ``--engagement-traces``).
"""

from __future__ import annotations

import io
import json
import struct
import zipfile
import zlib
from datetime import datetime
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SEED = 20080601

# ---------------------------------------------------------------------------------------------
# Truth
# ---------------------------------------------------------------------------------------------
# Eq. 7.1 coefficients (v in m/s, T in degC). lsc_fluid gives mu(0.25 m/s, 70 degC) = 0.091 and
# mu(0.25 m/s, 85 degC) = 0.089 (the 45 Nm at 10.3 kN of paper A, 47.8 mm effective radius) and
# about 0.1 at 0.5 m/s for all temperatures (Fig. B.9).
FRICTION = {
    "lsc_fluid": {"a1": 0.09216, "a2": 0.010, "a3": 12.0, "a4": -2.8e-4, "a5": 1.0e-7,
                  "a6": -1.0e-9, "a7": -4.32e-3, "a8": 5.6e-4, "a9": -2.0e-7},
    "atf": {"a1": 0.1200, "a2": 0.025, "a3": 25.0, "a4": -2.5e-4, "a5": -5.0e-7, "a6": 2.0e-9,
            "a7": -2.0e-2, "a8": -1.0e-4, "a9": 2.0e-7},
}
# High-speed sweeps (engagement speeds, the atf pairs): a second Eq. 7.1 set for 0..30 m/s, since
# the low-speed set's linear terms are a local fit that turns negative beyond a few m/s; close to
# it at 0.25 m/s and 70 degC (0.118 against 0.119) and a gentle fade with speed x temperature.
FRICTION_HIGH_SPEED = {
    "atf": {"a1": 0.130, "a2": 0.012, "a3": 3.0, "a4": -2.5e-4, "a5": -5.0e-7, "a6": 2.0e-9,
            "a7": 6.0e-4, "a8": -5.0e-6, "a9": 0.0},
}
# SAE No. 2-style engagements of the atf pairs (frozen data, like the rig traces): a flywheel at
# 3000 rpm against a standing disc on the rig's clutch, the material's lining (flow factors of a
# crop of its topography, its bulk permeability) and the high-speed friction truth, the thermal
# model on; sampled at 1 kHz with the rig's kind of noise. A consistency check of the engagement
# model, not a validation: the same model made them.
ENGAGEMENT = {"preset": "rig", "inertia": 0.08, "speed_rpm": 3000.0, "pressures": (1.5e6, 2.5e6),
              "h0": 80e-6, "start_temperature": 40.0, "ramp": 0.02, "sample_rate": 1000.0,
              "torque_noise": 0.3, "force_noise": 10.0, "speed_resolution_rpm": 1.0,
              "p_floor": 0.5e6}   # Pa: the load dependence is held below the sweeps' lightest
# Open-clutch drag curves (drag rig: the rig clutch's discs, two oil-filled gaps, speed
# stepped 0..5000 rpm, torque to 1 mN m): at the clearance [m], pack oil flow [mL/min] and oil
# temperature [degC] of each condition. Two sets: ``model_form`` from simulate/drag/_model.py's own
# form at known factors (recovery), ``smooth`` with a smoother breakup than the model's sharp
# edge, wetted share (1 + (Q_demand / q_supply)^k)^(-1/k) (what a real curve's residual looks
# like).
DRAG = {"preset": "rig", "speed_rpm": (0.0, 5000.0, 50.0), "gaps": 2, "torque_noise": 0.01,
        "torque_resolution": 0.001,
        "conditions": ((0.10e-3, 300.0, 40.0), (0.10e-3, 600.0, 40.0), (0.15e-3, 600.0, 40.0),
                       (0.10e-3, 600.0, 80.0)),
        "model_form": {"material": "bronze_normal", "fluid": "atf", "demand_factor": 1.6,
                       "aerated_shear": 0.12},
        "smooth": {"material": "bronze_high", "fluid": "atf", "demand_factor": 1.6,
                   "aerated_shear": 0.12, "sharpness": 3.0}}
HIGH_SPEED = {"v_max": 30.0, "track_radius": 40.0e-3, "pressures": (0.5e6, 1.0e6, 2.0e6),
              "heating_gain": 0.4}   # K/W: the high-speed tribometer's forced oil cooling
LOAD_EXPONENT_N = 0.04          # mu x (p/p_ref)^(-n): 4 vs 8 MPa differ by 2.7 % (paper B: <= 5 %)
LOAD_P_REF = 4.0e6              # Pa
# paper D: higher permeability gives slightly lower flooded friction
MATERIALS = {
    "bronze_normal": {"permeability": 5.0e-13, "friction_factor": 1.00, "porosity": 0.57},
    "bronze_high": {"permeability": 2.5e-13, "friction_factor": 1.02, "porosity": 0.55},
    "bronze_low": {"permeability": 1.0e-12, "friction_factor": 0.98, "porosity": 0.61},
}
PIN_DIAMETER = 3.0e-3            # m (paper B)
TRACK_RADIUS = 15.0e-3           # m: 318 rpm <-> 0.5 m/s (Table B.1)
PRESSURES = (4.0e6, 6.0e6, 8.0e6)
START_TEMPERATURES = tuple(22.0 + 5.0 * k for k in range(16))
SAMPLE_RATE = 10.0               # Hz
SWEEP_DURATION = 30.0            # s
FORCE_NOISE = 0.02               # N, Gaussian, before the 0.015 N resolution (Table B.1)
FORCE_RESOLUTION = 0.015         # N
SPEED_RESOLUTION_RPM = 1.0
TEMPERATURE_RESOLUTION = 0.2     # degC
HEATING_GAIN = 2.5               # K/W: steady pin temperature rise per watt of friction power
HEATING_TAU = 3.0                # s

STARVED = {"speed": 0.2, "duration": 3 * 3600.0, "rate": 1.0, "pressure": 4.0e6,
           "start_temperature": 30.0, "mu_dry": 0.17,
           # time constant of the rise from the plateau, s, per edge type, for K = 5e-13 m2;
           # it scales with K (the pores are the reservoir); sealed edges hold the oil longer
           "tau_porous": 240.0, "tau_sealed": 2.5e4}

PERMEABILITY_SPECIMEN = {"flow_length": 0.100, "specimen_width": 0.030,
                         "lining_thickness": 0.6e-3, "bulk_width_fraction": 0.6}
TOTAL_OVER_BULK = {"bronze_normal": 1.5, "bronze_high": 1.3, "bronze_low": 1.75}  # Fig. C.8
GROOVE_FACTOR = {"bronze_normal": 0.09, "bronze_high": 0.08, "bronze_low": 0.11}  # Fig. C.10
PRESSURE_STEPS = (1.0e5, 2.0e5, 3.0e5)  # Pa gauge
BALANCE_RESOLUTION = 1e-4          # kg (0.1 g)
EDGE_LEAK = 0.05                   # the edge balance sees the edge strips' flow plus 5 % leakage

TOPOGRAPHY = {"n": 256, "spacing": 4.0e-6, "correlation_length": 24e-6,
              "Ra": {"bronze_normal": 18.7e-6, "bronze_high": 15.0e-6, "bronze_low": 23.0e-6},
              "lognormal_sigma": 0.48, "missing_fraction": 0.005}

COMPRESSION = {"specimen_area": 1.754e-4, "lining_thickness": 0.6e-3, "max_load": 1000.0,
               "E_at_max": {"bronze_normal": 6.1e9, "bronze_high": 6.8e9, "bronze_low": 5.2e9},
               "E_exponent": 0.3, "machine_stiffness": 2.0e7, "machine_hysteresis": 3.0e-6,
               "displacement_noise": 1.5e-6, "load_noise": 0.25, "samples_per_branch": 3000}


# Rig traces: simulated with the ``rig`` preset (simulate/_clutch.py) and this friction truth,
# read through a first-order thermocouple and with sensor noise, logged at 10 Hz.
RIG = {"preset": "rig", "thermocouple_lag": 0.3, "torque_noise": 0.3, "temperature_noise": 0.1,
       "temperature_resolution": 0.1, "force_noise": 20.0, "rate": 10.0}
# (duty, axial force [N], start temperature [degC]); the thesis gives 77 degC for Case 1 at
# 10.3 kN and "between about 75 and 110 degC" for the rest
RIG_CASES = (("case1", 10300.0, 77.0), ("case1", 15000.0, 80.0), ("case1", 25300.0, 77.0),
             ("case2", 10300.0, 80.0), ("case2", 15000.0, 85.0), ("case2", 25300.0, 75.0))
# paper E: 0 -> 100 rpm in 10 s at 10 and 20 kN, paper_e preset, its thermocouple on the
# separator face opposite the interface; start temperature not stated, 60 degC used
PAPER_E_CASES = ((10000.0, 60.0), (20000.0, 60.0))

# The shipped rig traces come from a richer world than the models under test (README.md, "Rig
# traces"): the sector model with grooves and the lining's film, read by a thermocouple of finite
# size behind a contact resistance, a drive with speed ripple, a drifting torque zero, ADC steps
# and a few dropouts. They are frozen: ``python datasets/generate.py --rig-traces`` rewrites them.
RIG_WORLD = {
    "model": "sector3d", "film_crop": 64,
    # the junction fills the bottom of a 1.0 mm hole: 1.0 mm across in r, 0.2 mm deep, away
    # from the interface (toward it where the hole's bottom is the separator's outer face)
    "junction_diameter": 1.0e-3, "junction_depth": 0.2e-3,
    # tau = rho c V / (k_oil A / gap): a 1 mm x 1 mm sheath tip (rho c 3.5e6 J/m3K) behind a
    # 10 um oil film (k 0.131 W/mK) on its end face
    "contact_tau": 3.5e6 * 7.854e-10 * 10e-6 / (0.131 * 7.854e-7),
    "ripple": 0.015,                                # of the slip, once per revolution
    "torque_drift_rate": 0.01, "torque_drift_walk": 0.005,   # N m/s, N m/sqrt(s)
    "torque_adc": 400.0 / 2**16, "force_adc": 50e3 / 2**16,  # 16 bit over +-200 N m, 0-50 kN
    "speed_resolution": 0.1,                        # rpm
    "dropouts": 3, "dropout_samples": (1, 4),
}


def eq71(v, T, a: dict) -> np.ndarray:
    """Eq. 7.1 with the coefficients ``a`` (``a1`` .. ``a9``), v in m/s, T in degC: the
    generator's own, independent of the toolkit's."""
    v, T = np.asarray(v, float), np.asarray(T, float)
    vt = v * T
    return (a["a1"] + a["a2"] * np.tanh(a["a3"] * v) + a["a4"] * T + a["a5"] * T**2
            + a["a6"] * T**3 + a["a7"] * v + a["a8"] * vt + a["a9"] * vt**2)


def friction_truth(v, T, p, fluid: str, material: str, sweep: str = "standard") -> np.ndarray:
    """True friction coefficient: Eq. 7.1 x material factor x (p / p_ref)^(-n); ``sweep``
    ``"high_speed"`` takes the high-speed set (``FRICTION_HIGH_SPEED``)."""
    mu = eq71(v, T, (FRICTION if sweep == "standard" else FRICTION_HIGH_SPEED)[fluid])
    return mu * MATERIALS[material]["friction_factor"] * (p / LOAD_P_REF) ** (-LOAD_EXPONENT_N)


def water_properties(T: float, gauge_pressure: float) -> tuple[float, float]:
    """Density [kg/m3] and viscosity [Pa s] of water, IAPWS-95 / IAPWS 2008."""
    from iapws import IAPWS95

    w = IAPWS95(T=T + 273.15, P=(101325.0 + gauge_pressure) / 1e6)
    return float(w.rho), float(w.mu)


# ---------------------------------------------------------------------------------------------
# Pin-on-disc
# ---------------------------------------------------------------------------------------------
def _sweep_speed(t: np.ndarray, v_max: float = 0.5) -> np.ndarray:
    """0 -> v_max -> 0 m/s, not linear (Fig. B.4a): 1 s at rest, 28 s sweep, 1 s at rest."""
    s = np.clip((t - 1.0) / (SWEEP_DURATION - 2.0), 0.0, 1.0)
    return v_max * np.sin(np.pi * s) ** 1.5


def _quantize(x, step):
    return np.round(np.asarray(x) / step) * step


def _pin_run(rng, fluid, material, pressure, t, speed, t_start, sweep="standard", mu_of=None):
    """Record one run: friction at the recorded (quantized) speed and temperature; ``mu_of(v,
    T, p)`` is the truth where given (the benchmark pairs), else ``friction_truth``."""
    if mu_of is None:
        def mu_of(v, T, p):
            return friction_truth(v, T, p, fluid, material, sweep)
    load = pressure * np.pi * PIN_DIAMETER**2 / 4
    radius = TRACK_RADIUS if sweep == "standard" else HIGH_SPEED["track_radius"]
    gain = HEATING_GAIN if sweep == "standard" else HIGH_SPEED["heating_gain"]
    rpm = _quantize(speed / radius * 60 / (2 * np.pi), SPEED_RESOLUTION_RPM)
    v_rec = rpm * 2 * np.pi / 60 * radius
    dt = np.diff(t, prepend=t[0])
    rise = np.zeros_like(t)
    temp = np.empty_like(t)
    for k in range(t.size):
        if k:
            mu_prev = mu_of(v_rec[k - 1], temp[k - 1], pressure)
            power = mu_prev * load * v_rec[k - 1]
            rise[k] = rise[k - 1] + dt[k] * (gain * power - rise[k - 1]) / HEATING_TAU
        temp[k] = _quantize(t_start + rise[k], TEMPERATURE_RESOLUTION)
    mu = mu_of(v_rec, temp, pressure)
    loads = _quantize(load + rng.normal(0.0, 0.05, t.size), 0.01)
    force = _quantize(mu * loads + rng.normal(0.0, FORCE_NOISE, t.size), FORCE_RESOLUTION)
    return rpm, v_rec, loads, force, temp


def write_pin_on_disc(raw: Path, rng, fluid: str, material: str, pressure: float) -> dict:
    """One file of 16 sweeps. lsc_fluid: comma CSV, run column, rpm. atf: semicolon, decimal
    comma, m/s, a units row, no run column (runs found from the speed returning to zero)."""
    t = np.arange(0.0, SWEEP_DURATION + 1e-9, 1.0 / SAMPLE_RATE)
    speed = _sweep_speed(t)
    mpa = int(round(pressure / 1e6))
    name = f"pod_{material}_{fluid}_{mpa}MPa." + ("csv" if fluid == "lsc_fluid" else "txt")
    lines = []
    if fluid == "lsc_fluid":
        lines += ["# Phoenix Tribology TE67 pin-on-disc, flooded friction sweep series",
                  f"material: {material}", f"fluid: {fluid}", "pin_diameter: 3.0 mm",
                  "track_radius: 15.0 mm", "lubrication: flooded", "edge: porous",
                  f"nominal_pressure_setpoint: {mpa} MPa",
                  "run,time [s],speed [rpm],load [N],friction force [N],temperature [degC]"]
    else:
        lines += ["TE67 data export", f"Material: {material}", f"Fluid: {fluid}",
                  "Pin diameter [mm]: 3,0", "Lubrication: flooded", "Edge: porous",
                  f"Pressure setpoint [MPa]: {mpa}",
                  "Time;Sliding speed;Normal load;Friction force;Temperature",
                  "s;m/s;N;N;°C"]
    clock = 0.0
    for run, t0 in enumerate(START_TEMPERATURES, 1):
        t_start = t0 + rng.normal(0.0, 0.3)
        rpm, v, loads, force, temp = _pin_run(rng, fluid, material, pressure, t, speed, t_start)
        for k in range(t.size):
            if fluid == "lsc_fluid":
                lines.append(f"{run},{t[k]:.1f},{rpm[k]:.0f},{loads[k]:.2f},{force[k]:.3f},"
                             f"{temp[k]:.1f}")
            else:
                row = f"{clock + t[k]:.1f};{v[k]:.4f};{loads[k]:.2f};{force[k]:.3f};{temp[k]:.1f}"
                lines.append(row.replace(".", ","))
        clock += SWEEP_DURATION + 240.0  # the heater's time between runs is not logged
    encoding = "utf-8" if fluid == "lsc_fluid" else "cp1252"
    (raw / name).write_text("\n".join(lines) + "\n", encoding=encoding)
    return {"path": f"raw/{name}", "kind": "pin_on_disc", "material": material, "fluid": fluid}


def write_high_speed_pin_on_disc(raw: Path, rng, fluid: str, material: str,
                                 pressure: float) -> dict:
    """One file of 16 high-speed sweeps (0 -> 30 -> 0 m/s on a 40 mm track, the atf export
    format with ``Sweep: high_speed`` in its header)."""
    t = np.arange(0.0, SWEEP_DURATION + 1e-9, 1.0 / SAMPLE_RATE)
    speed = _sweep_speed(t, HIGH_SPEED["v_max"])
    kpa = int(round(pressure / 1e3))
    name = f"pod_hs_{material}_{fluid}_{kpa}kPa.txt"
    lines = ["TE67 data export", f"Material: {material}", f"Fluid: {fluid}",
             "Pin diameter [mm]: 3,0", "Track radius [mm]: 40,0", "Lubrication: flooded",
             "Edge: porous", "Sweep: high_speed", f"Pressure setpoint [kPa]: {kpa}",
             "Time;Sliding speed;Normal load;Friction force;Temperature", "s;m/s;N;N;°C"]
    clock = 0.0
    for t0 in START_TEMPERATURES:
        t_start = t0 + rng.normal(0.0, 0.3)
        _, v, loads, force, temp = _pin_run(rng, fluid, material, pressure, t, speed, t_start,
                                            "high_speed")
        for k in range(t.size):
            row = f"{clock + t[k]:.1f};{v[k]:.4f};{loads[k]:.2f};{force[k]:.3f};{temp[k]:.1f}"
            lines.append(row.replace(".", ","))
        clock += SWEEP_DURATION + 240.0
    (raw / name).write_text("\n".join(lines) + "\n", encoding="cp1252")
    return {"path": f"raw/{name}", "kind": "pin_on_disc", "material": material, "fluid": fluid}


def starved_mu(t, material: str, edge: str) -> np.ndarray:
    """Starved friction: the flooded value at the start, rising towards the dry level as the
    pores empty, with a time constant proportional to the permeability (paper D)."""
    s = STARVED
    mu0 = friction_truth(s["speed"], s["start_temperature"], s["pressure"], "lsc_fluid",
                         material)
    k_rel = MATERIALS[material]["permeability"] / 5.0e-13
    tau = s[f"tau_{edge}"] * k_rel
    return mu0 + (s["mu_dry"] - mu0) * (1.0 - np.exp(-np.asarray(t) / tau))


def write_starved(raw: Path, rng, material: str, edge: str) -> dict:
    s = STARVED
    t = np.arange(0.0, s["duration"] + 1e-9, 1.0 / s["rate"])
    load = s["pressure"] * np.pi * PIN_DIAMETER**2 / 4
    mu = starved_mu(t, material, edge)
    loads = _quantize(load + rng.normal(0.0, 0.05, t.size), 0.01)
    force = _quantize(mu * loads + rng.normal(0.0, FORCE_NOISE, t.size), FORCE_RESOLUTION)
    temp = _quantize(s["start_temperature"] + 40.0 * (mu - mu[0]) + rng.normal(0, 0.05, t.size),
                     TEMPERATURE_RESOLUTION)
    name = f"pod_starved_{material}_{edge}.tsv"
    lines = ["# TE67 starved run: specimen impregnated under vacuum, no oil added (paper D)",
             f"material: {material}", "fluid: lsc_fluid", "pin_diameter: 3.0 mm",
             "lubrication: starved", f"edge: {edge}",
             "time\tsliding speed\tnormal load\tfriction force\ttemperature",
             "min\tm/s\tN\tN\tdegC"]
    lines += [f"{t[k] / 60:.4f}\t{s['speed']:.3f}\t{loads[k]:.2f}\t{force[k]:.3f}\t{temp[k]:.1f}"
              for k in range(t.size)]
    (raw / name).write_text("\n".join(lines) + "\n")
    return {"path": f"raw/{name}", "kind": "pin_on_disc", "material": material,
            "fluid": "lsc_fluid"}


# ---------------------------------------------------------------------------------------------
# Permeability
# ---------------------------------------------------------------------------------------------
def layer_thickness(heights: np.ndarray) -> float:
    """Surface-layer thickness [m]: from the highest summit to the 50 % material-ratio level
    (the median height) of the bearing-ratio curve (paper C)."""
    return float(np.nanmax(heights) - np.nanmedian(heights))


def permeability_truth(material: str, counter_surface: str, grooved: bool,
                       layer: float) -> dict:
    """Bulk K1 (sealed), surface-layer K2 (layer thickness ``layer`` [m]) and the apparent K of
    Eq. C.3 on the lining area alone."""
    k1 = MATERIALS[material]["permeability"] * (GROOVE_FACTOR[material] if grooved else 1.0)
    a1 = PERMEABILITY_SPECIMEN["lining_thickness"]
    k_bulk_ungrooved = MATERIALS[material]["permeability"]
    k2 = (TOTAL_OVER_BULK[material] - 1.0) * k_bulk_ungrooved * a1 / layer
    apparent = k1 if counter_surface == "sealed" else k1 + k2 * layer / a1
    return {"K_bulk": k1, "K_surface_layer": k2, "K_apparent": apparent,
            "layer_thickness": layer}


def write_permeability(raw: Path, rng, material: str, counter_surface: str, grooved: bool,
                       layer: float) -> dict:
    spec = PERMEABILITY_SPECIMEN
    truth = permeability_truth(material, counter_surface, grooved, layer)
    area = spec["lining_thickness"] * spec["specimen_width"] * spec["bulk_width_fraction"]
    step_time = 1800.0 if grooved else 600.0
    dt = 2.0
    t = np.arange(0.0, step_time * len(PRESSURE_STEPS), dt)
    step = np.minimum((t // step_time).astype(int), len(PRESSURE_STEPS) - 1)
    since = t - step * step_time
    gauge = np.array(PRESSURE_STEPS)[step]
    tau = np.where(step == 0, 40.0, 15.0)  # air leaves the pores on the first step
    temp = 21.0 + 0.3 * np.sin(2 * np.pi * t / 3000.0)
    rho, eta = zip(*(water_properties(tt, pp) for tt, pp in zip(temp[::50], gauge[::50],
                                                                strict=True)), strict=True)
    rho = np.interp(t, t[::50], rho)
    eta = np.interp(t, t[::50], eta)
    mdot_ss = rho * truth["K_apparent"] * area * gauge / (eta * spec["flow_length"])
    mdot = mdot_ss * (1.0 - np.exp(-since / tau)) * rng.normal(1.0, 0.01, t.size)
    m_bulk = np.concatenate([[0.0], np.cumsum(0.5 * (mdot[1:] + mdot[:-1]) * dt)])
    edge_share = (1 - spec["bulk_width_fraction"]) / spec["bulk_width_fraction"]
    m_edge = m_bulk * edge_share * (1 + EDGE_LEAK)
    p_rec = gauge * (1 + rng.normal(0, 0.002, t.size))
    name = (f"perm_{material}_{counter_surface}_{'grooved' if grooved else 'plain'}.tsv")
    lines = ["Permeability cell log (in-plane parallel flow, Lundstrom et al.)",
             f"specimen: {material[7:].upper()}-{counter_surface}-{'G' if grooved else 'P'}",
             f"material: {material}", "fluid: water",
             f"flow_length: {spec['flow_length'] * 1000:.0f} mm",
             f"specimen_width: {spec['specimen_width'] * 1000:.0f} mm",
             f"lining_thickness: {spec['lining_thickness'] * 1000:.1f} mm",
             f"bulk_width_fraction: {spec['bulk_width_fraction']}",
             f"counter_surface: {counter_surface}", f"grooved: {'yes' if grooved else 'no'}",
             "time\tbulk balance\tedge balance\tinlet pressure\tinlet temperature",
             "s\tg\tg\tbar\tdegC"]
    mb = _quantize(m_bulk, BALANCE_RESOLUTION) * 1000
    me = _quantize(m_edge, BALANCE_RESOLUTION) * 1000
    lines += [f"{t[k]:.0f}\t{mb[k]:.1f}\t{me[k]:.1f}\t{p_rec[k] / 1e5:.4f}\t{temp[k]:.2f}"
              for k in range(t.size)]
    (raw / name).write_text("\n".join(lines) + "\n")
    return {"path": f"raw/{name}", "kind": "permeability", "material": material,
            "fluid": "water", "truth": truth}


# ---------------------------------------------------------------------------------------------
# Topography
# ---------------------------------------------------------------------------------------------
def surface_heights(rng, material: str) -> np.ndarray:
    """Periodic Gaussian-correlated field made negatively skewed (deep pores, flat plateaus).

    h = -(exp(s g) - mean) with s = 0.48, which gives a mean profile Rsk of about -1.26 along x
    (the areal Ssk is about -1.45: 1 mm profiles miss some deep pores); scaled so that the
    profile Ra averaged over all rows is the material's Ra. 0.5 % of the points are dropouts
    (NaN), where the profiler got no signal."""
    n, dx = TOPOGRAPHY["n"], TOPOGRAPHY["spacing"]
    k = np.fft.fftfreq(n, d=dx)
    kx, ky = np.meshgrid(k, k)
    spectrum = np.exp(-((kx**2 + ky**2) * (np.pi * TOPOGRAPHY["correlation_length"]) ** 2))
    g = np.real(np.fft.ifft2(np.fft.fft2(rng.normal(size=(n, n))) * np.sqrt(spectrum)))
    g = (g - g.mean()) / g.std()
    h = -np.exp(TOPOGRAPHY["lognormal_sigma"] * g)
    dropouts = rng.choice(h.size, int(TOPOGRAPHY["missing_fraction"] * h.size), replace=False)
    h.ravel()[dropouts] = np.nan  # points where the profiler got no fringe signal
    h -= np.nanmean(h)
    rows = h - np.nanmean(h, axis=1, keepdims=True)
    return h * TOPOGRAPHY["Ra"][material] / np.mean(np.nanmean(np.abs(rows), axis=1))


def write_opd(path: Path, heights_m: np.ndarray, pixel_m: float, title: str) -> None:
    """Wyko/Vision OPD: a directory of 24-byte block headers, then payloads; heights are
    ``raw * Wavelength / Mult`` nm, pixel size in mm, 1e38 marks a missing point."""
    wavelength_nm, mult = 632.8, 1
    ny, nx = heights_m.shape
    raw = heights_m * 1e9 / wavelength_nm * mult
    raw = np.where(np.isnan(raw), 1e38, raw).astype("<f4")
    array = np.flip(raw, axis=0).T.copy()  # stored x first, y flipped
    blocks = [
        ("RAW_DATA", 3, struct.pack("<HHH", nx, ny, 4) + array.tobytes()),
        ("Wavelength", 7, struct.pack("<f", wavelength_nm)),
        ("Mult", 6, struct.pack("<h", mult)),
        ("Aspect", 7, struct.pack("<f", 1.0)),
        ("Pixel_size", 7, struct.pack("<f", pixel_m * 1e3)),
        ("Title", 5, title.encode()[:40] + b"\x00"),
    ]
    directory = struct.pack("<16shlH", b"Directory", 1, 24 * (len(blocks) + 1), 0)
    for name, type_, payload in blocks:
        directory += struct.pack("<16shlH", name.encode(), type_, len(payload), 0)
    path.write_bytes(b"\x01\x00" + directory + b"".join(p for _, _, p in blocks))


def write_x3p(path: Path, heights_m: np.ndarray, pixel_m: float) -> None:
    """ISO 5436-2 X3P through SurfaceTopography, re-packed with fixed zip timestamps so that the
    same seed gives the same bytes."""
    from SurfaceTopography import Topography

    ny, nx = heights_m.shape
    measured = datetime(2007, 5, 14, 10, 0, 0)
    topo = Topography(np.ma.masked_invalid(heights_m.T * 1e6),
                      (nx * pixel_m * 1e6, ny * pixel_m * 1e6), unit="µm",
                      info={"acquisition_time": measured})
    buffer = io.BytesIO()
    topo.to_x3p(buffer)
    with zipfile.ZipFile(buffer) as src, zipfile.ZipFile(path, "w") as dst:
        for item in src.infolist():
            fixed = zipfile.ZipInfo(item.filename, date_time=measured.timetuple()[:6])
            fixed.compress_type = item.compress_type
            dst.writestr(fixed, src.read(item.filename))


def write_topography(raw: Path, h: np.ndarray, material: str) -> dict:
    dx = TOPOGRAPHY["spacing"]
    if material == "bronze_normal":
        name = "topo_bronze_normal.opd"
        write_opd(raw / name, h, dx, "WYKO NT1100 bronze_normal")
        entry = {"attrs": {"instrument": "WYKO NT1100 (Vision OPD)"}}
    elif material == "bronze_high":
        name = "topo_bronze_high.x3p"
        write_x3p(raw / name, h, dx)
        entry = {"attrs": {"instrument": "WYKO NT1100 (exported as X3P)"}}
    else:
        name = "topo_bronze_low.asc"
        lines = ["instrument: WYKO NT1100 (ASCII matrix export)", f"material: {material}",
                 f"spacing_x: {dx * 1e6:.1f} um", f"spacing_y: {dx * 1e6:.1f} um",
                 "height_unit: um", "missing: NaN"]
        lines += [" ".join("NaN" if np.isnan(z) else f"{z * 1e6:.3f}" for z in row) for row in h]
        (raw / name).write_text("\n".join(lines) + "\n")
        entry = {"attrs": {}}
    return {"path": f"raw/{name}", "kind": "topography", "material": material, "fluid": "none",
            **entry}


# ---------------------------------------------------------------------------------------------
# Compression
# ---------------------------------------------------------------------------------------------
def lining_strain(p, material: str, e_at_max: float | None = None) -> np.ndarray:
    """Strain of the lining under nominal pressure p for the tangent modulus
    E(p) = E_max (p / p_max)^m, i.e. eps = p^(1-m) p_max^m / ((1-m) E_max); E_max is the
    material's (``COMPRESSION``) unless ``e_at_max`` [Pa] is given."""
    c = COMPRESSION
    p_max = c["max_load"] / c["specimen_area"]
    m = c["E_exponent"]
    e_max = c["E_at_max"][material] if e_at_max is None else e_at_max
    return np.asarray(p) ** (1 - m) * p_max**m / ((1 - m) * e_max)


def compression_readings(rng, material: str, e_at_max: float | None = None
                         ) -> dict[str, np.ndarray]:
    """One load-unload cycle of the specimen and of the empty machine, with the machine's
    noise: load [N] and displacement [m] of each."""
    c = COMPRESSION
    n = c["samples_per_branch"]
    up = np.linspace(0.0, c["max_load"], n + 1)
    load = np.concatenate([up, up[-2::-1]])
    direction = np.concatenate([np.ones(n + 1), -np.ones(n)])
    shape = np.sin(np.pi * load / c["max_load"])  # hysteresis opens mid-range, closes at ends
    machine = load / c["machine_stiffness"] - direction * c["machine_hysteresis"] * shape
    lining = lining_strain(load / c["specimen_area"], material, e_at_max) * c["lining_thickness"]
    return {
        "load": np.maximum(load + rng.normal(0, c["load_noise"], load.size), 0.0),
        "displacement": machine + lining + rng.normal(0, c["displacement_noise"], load.size),
        "load_empty": np.maximum(load + rng.normal(0, c["load_noise"], load.size), 0.0),
        "displacement_empty": machine + rng.normal(0, c["displacement_noise"], load.size),
    }


def write_compression(raw: Path, rng, material: str, e_at_max: float | None = None) -> dict:
    c = COMPRESSION
    r = compression_readings(rng, material, e_at_max)
    name = f"compression_{material}.csv"
    lines = ["# Dartec 100 compression test (section 6.1); specimen compressed twice before",
             f"specimen: {material[7:].upper()}-E1", f"material: {material}",
             f"specimen_area: {c['specimen_area'] * 1e6:.1f} mm2",
             f"specimen_thickness: {c['lining_thickness'] * 1e3:.2f} mm",
             "machine: Dartec 100 (precision +-0.5 N, +-4 um)",
             "load [kN],displacement [mm],load_empty [kN],displacement_empty [mm]"]
    lines += [f"{r['load'][k] / 1e3:.5f},{r['displacement'][k] * 1e3:.5f},"
              f"{r['load_empty'][k] / 1e3:.5f},{r['displacement_empty'][k] * 1e3:.5f}"
              for k in range(r["load"].size)]
    (raw / name).write_text("\n".join(lines) + "\n")
    return {"path": f"raw/{name}", "kind": "compression", "material": material, "fluid": "none"}


# ---------------------------------------------------------------------------------------------
# Rig traces
# ---------------------------------------------------------------------------------------------
def paper_e_duty(force: float, start_temperature: float):
    from wetclutch.simulate import RPM, DutyCycle

    return DutyCycle(np.array([0.0, 10.0]), np.array([0.0, 100.0]) * RPM, np.full(2, force),
                     start_temperature, "paper_e")


def rig_readings(rng, duty, material: str, fluid: str, preset: str = "rig",
                 effects: dict | None = None, lag: float | None = None,
                 true_depth: float | None = None, noise: float = 1.0,
                 model: str = "axisym", simulate=None) -> dict:
    """A rig trace from the model: ``preset`` (with ``effects`` instead of its own when
    given) and the friction truth, through the thermocouple lag and with sensor noise (the
    rig's, times ``noise``, the temperature's resolution included). With ``true_depth`` [m]
    the thermocouple sits that deep while the trace states the preset's depth; ``model`` is
    the thermal model that makes it (``axisym`` or ``sector3d``), ``simulate(cfg, duty, mu,
    dt=...)`` a simulation of the generator's own in its place."""
    from wetclutch.simulate import MODELS
    from wetclutch.simulate import preset as clutch

    simulate = simulate or MODELS[model]

    cfg = clutch(preset)
    chosen = dict(cfg.effects if effects is None else effects)
    tau = RIG["thermocouple_lag"] if lag is None else lag
    if tau > 0:
        chosen["thermocouple_lag"] = {"tau": tau}
    cfg = cfg.with_effects(chosen)
    stated = cfg
    if true_depth is not None:
        cfg = cfg.with_thermocouple(cfg.thermocouple_radius, true_depth)
    result = simulate(cfg, duty, lambda v, T, p: friction_truth(v, T, p, fluid, material),
                      dt=1.0 / RIG["rate"])
    n = result.time.size
    s = result.series
    temp = s["temperature"] + rng.normal(0, noise * RIG["temperature_noise"], n)
    return {"time": result.time, "slip_speed": s["slip_speed"],
            "axial_force": s["axial_force"] + rng.normal(0, noise * RIG["force_noise"], n),
            "torque": s["torque"] + rng.normal(0, noise * RIG["torque_noise"], n),
            "temperature": _quantize(temp, noise * RIG["temperature_resolution"]),
            "thermocouple_radius": stated.thermocouple_radius,
            "thermocouple_depth": stated.thermocouple_depth, "interfaces": cfg.interfaces,
            "effects": sorted(chosen)}


def rig_dataset(readings: dict):
    """``rig_readings`` as a minimal in-memory rig-trace dataset (for tests and benchmarks)."""
    import xarray as xr

    var = {"units": "1", "long_name": "x"}
    return xr.Dataset({k: ("time", readings[k], var) for k in ("slip_speed", "axial_force",
                                                                "torque", "temperature")},
                      coords={"time": ("time", readings["time"], var)},
                      attrs={"thermocouple_radius": readings["thermocouple_radius"],
                             "thermocouple_depth": readings["thermocouple_depth"],
                             "interfaces": readings["interfaces"]})


def write_rig_trace(raw: Path, rng, material: str, fluid: str, duty, preset: str,
                    effects: dict | None = None) -> dict:
    """A rig-trace CSV of the model-made kind (``rig_readings``: the axisymmetric model, a
    first-order thermocouple and noise; a consistency check, not the shipped traces); returns
    its manifest entry."""
    r = rig_readings(rng, duty, material, fluid, preset, effects)
    return _write_trace(raw, r, material, fluid, duty, preset,
                        {"preset": preset, "effects": r["effects"], "model": "axisym"})


def _write_trace(raw: Path, r: dict, material: str, fluid: str, duty, preset: str,
                 truth: dict) -> dict:
    """The rig's CSV export of readings ``r`` (NaN where ``r["valid"]`` is 0)."""
    kn = np.nanmean(r["axial_force"]) / 1e3
    name = f"rig_{material}_{fluid}_{duty.name}_{kn:.1f}kN.csv"
    valid = r.get("valid")
    lines = ["# single-pair wet clutch test rig (simulated with wetclutch's "
             f"{preset} preset; see datasets/README.md)",
             f"material: {material}", f"fluid: {fluid}",
             f"thermocouple_radius: {r['thermocouple_radius'] * 1e3:.1f} mm",
             f"thermocouple_depth: {r['thermocouple_depth'] * 1e3:.2f} mm",
             f"interfaces: {r['interfaces']}", f"duty: {duty.name}",
             "time [s],slip [rpm],axial force [kN],torque [Nm],temperature [degC]"
             + (",valid" if valid is not None else "")]
    rpm = r["slip_speed"] * 60 / (2 * np.pi)
    for k in range(r["time"].size):
        row = (f"{r['time'][k]:.2f},{rpm[k]:.3f},{r['axial_force'][k] / 1e3:.4f},"
               f"{r['torque'][k]:.3f},{r['temperature'][k]:.1f}")
        if valid is not None:
            row = (row.replace("nan", "") + f",{valid[k]:d}") if valid[k] else \
                f"{r['time'][k]:.2f},,,,,0"
        lines.append(row)
    (raw / name).write_text("\n".join(lines) + "\n")
    return {"path": f"raw/{name}", "kind": "rig_trace", "material": material, "fluid": fluid,
            "truth": {**truth, "duty": duty.name, "force": float(duty.axial_force[0]),
                      "start_temperature": duty.start_temperature}}


def lining_flow_factors(heights: np.ndarray, material: str):
    """The lining's flow factors from a crop of its topography (the film of the rig traces)."""
    from wetclutch.simulate.film import PAPER_E_CONTACT_MODULUS, FlowFactors, flow_factor_table

    n = RIG_WORLD["film_crop"]
    z = heights[:n, :n]
    z = np.where(np.isnan(z), np.nanmean(z), z)
    z = z - z.mean()
    pixel = TOPOGRAPHY["spacing"]
    return FlowFactors(flow_factor_table(z, pixel, pixel, PAPER_E_CONTACT_MODULUS))


def _junction(cfg) -> list[tuple[float, float, float]]:
    """(radius [m], depth [m], weight) points averaging the junction's volume: two points
    across it in r at +-a/2 (a disc of radius a) and two in depth at +-h/sqrt(12) about its
    middle (a slab of height h); each integrates a quadratic field exactly."""
    w = RIG_WORLD
    a, h = w["junction_diameter"] / 2, w["junction_depth"]
    separator = cfg.thickness["separator"]
    top = cfg.thermocouple_depth if cfg.thermocouple_depth + h <= separator else \
        cfg.thermocouple_depth - h
    mid = top + h / 2
    return [(cfg.thermocouple_radius + sr * a / 2, mid + sz * h / np.sqrt(12), 0.25)
            for sr in (-1, 1) for sz in (-1, 1)]


def _sector_with_junction(cfg, duty, mu, flow_factors):
    """The sector model (grooves, the film on the pads) read at the junction's volume mean."""
    from dataclasses import replace

    from wetclutch.simulate.thermal import SectorModel, thermocouple_weights
    from wetclutch.simulate.thermal import _core as core

    class JunctionModel(SectorModel):
        def node(self, T, surface):
            return sum(wt * self._node_at(T, surface, w) for w, wt in self.junction)

        def _node_at(self, T, surface, weights):
            self.weights = weights
            return SectorModel.node(self, T, surface)

    model = JunctionModel(cfg, cfg.pattern, dt=1.0 / RIG["rate"], pad_cells_r=4,
                          pad_cells_theta=6, theta_cells=4)
    model.junction = [(thermocouple_weights(replace(cfg, thermocouple_radius=r,
                                                    thermocouple_depth=d), model.result_grid),
                       wt) for r, d, wt in _junction(cfg)]
    return core.simulate(model, cfg, duty, mu, flow_factors=flow_factors)


def _rippled(duty):
    """The duty as the drive delivers it: the slip with a once-per-revolution ripple, on the
    logging clock."""
    from wetclutch.simulate import DutyCycle

    t = np.arange(0.0, duty.time[-1] + 0.5 / RIG["rate"], 1.0 / RIG["rate"])
    slip = np.interp(t, duty.time, duty.slip_speed)
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (slip[1:] + slip[:-1]) * np.diff(t))])
    slip = slip * (1 + RIG_WORLD["ripple"] * np.sin(angle))
    return DutyCycle(t, slip, np.interp(t, duty.time, duty.axial_force), duty.start_temperature,
                     duty.name)


def _lagged(t: np.ndarray, x: np.ndarray, tau: float) -> np.ndarray:
    """First-order sensor ``tau dy/dt = x - y`` exact for ``x`` linear between samples."""
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(1, x.size):
        h = t[k] - t[k - 1]
        e = np.exp(-h / tau)
        slope = (x[k] - x[k - 1]) / h
        y[k] = x[k] - slope * tau + (y[k - 1] - x[k - 1] + slope * tau) * e
    return y


def rig_world_readings(rng, duty, material: str, fluid: str, preset: str,
                       flow_factors) -> dict:
    """A shipped rig trace: the sector model with the preset's effects and the lining's film,
    read by the rig's sensors (``RIG_WORLD``, README.md "Rig traces")."""
    from wetclutch.simulate import preset as clutch

    w = RIG_WORLD
    cfg = clutch(preset)
    effects = {**cfg.effects, "hydrodynamic_torque": {}}
    cfg = cfg.with_effects(effects)
    drive = _rippled(duty)
    result = _sector_with_junction(cfg, drive,
                                   lambda v, T, p: friction_truth(v, T, p, fluid, material),
                                   flow_factors)
    t, s = result.time, result.series
    n = t.size
    drift = w["torque_drift_rate"] * t + np.concatenate(
        [[0.0], np.cumsum(rng.normal(0, w["torque_drift_walk"] * np.sqrt(np.diff(t))))])
    temp = _lagged(t, s["temperature"], w["contact_tau"]) + rng.normal(
        0, RIG["temperature_noise"], n)
    speed_step = w["speed_resolution"] * 2 * np.pi / 60
    out = {"time": t, "slip_speed": _quantize(s["slip_speed"], speed_step),
           "axial_force": _quantize(s["axial_force"] + rng.normal(0, RIG["force_noise"], n),
                                    w["force_adc"]),
           "torque": _quantize(s["torque"] + drift + rng.normal(0, RIG["torque_noise"], n),
                               w["torque_adc"]),
           "temperature": _quantize(temp, RIG["temperature_resolution"]),
           "thermocouple_radius": cfg.thermocouple_radius,
           "thermocouple_depth": cfg.thermocouple_depth, "interfaces": cfg.interfaces}
    valid = np.ones(n, dtype=int)
    lo, hi = w["dropout_samples"]
    for start in rng.choice(np.arange(int(RIG["rate"]), n - hi), w["dropouts"], replace=False):
        valid[start:start + rng.integers(lo, hi + 1)] = 0
    for key in ("slip_speed", "axial_force", "torque", "temperature"):
        out[key] = np.where(valid == 1, out[key], np.nan)
    out["valid"] = valid
    out["truth"] = {"preset": preset, "effects": sorted(effects), "model": w["model"],
                    "torque_drift_end": float(drift[-1]),
                    "dropouts": int(n - valid.sum())}
    return out


def write_world_trace(raw: Path, rng, material: str, fluid: str, duty, preset: str,
                      flow_factors) -> dict:
    """A shipped rig-trace CSV (``rig_world_readings``); returns its manifest entry."""
    r = rig_world_readings(rng, duty, material, fluid, preset, flow_factors)
    return _write_trace(raw, r, material, fluid, duty, preset, r["truth"])


def truth() -> dict:
    """Every true parameter, machine-readable (tests compare recovered values with these)."""
    return {
        "seed": SEED,
        "friction_eq_7_1": FRICTION, "load_exponent_n": LOAD_EXPONENT_N,
        "load_p_ref_Pa": LOAD_P_REF, "materials": MATERIALS,
        "pin_diameter_m": PIN_DIAMETER, "track_radius_m": TRACK_RADIUS,
        "pressures_Pa": PRESSURES, "start_temperatures_degC": START_TEMPERATURES,
        "friction_force_noise_N": FORCE_NOISE, "friction_force_resolution_N": FORCE_RESOLUTION,
        "heating_gain_K_per_W": HEATING_GAIN, "heating_tau_s": HEATING_TAU,
        "starved": STARVED, "permeability_specimen": PERMEABILITY_SPECIMEN,
        "total_over_bulk": TOTAL_OVER_BULK,
        "groove_factor": GROOVE_FACTOR, "pressure_steps_Pa": PRESSURE_STEPS,
        "balance_resolution_kg": BALANCE_RESOLUTION, "topography": TOPOGRAPHY,
        "compression": COMPRESSION, "rig": RIG, "rig_world": RIG_WORLD, "rig_cases": RIG_CASES,
        "paper_e_cases": PAPER_E_CASES,
        "friction_eq_7_1_high_speed": FRICTION_HIGH_SPEED, "high_speed_sweeps": HIGH_SPEED,
        "engagement": ENGAGEMENT, "drag": DRAG,
    }


def _sha256(path: Path) -> str:
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def is_rig_trace(name: str) -> bool:
    """Whether a raw file is one of the frozen rig traces."""
    return name.startswith("rig_")


def is_engagement_trace(name: str) -> bool:
    """Whether a raw file is one of the frozen engagement traces."""
    return name.startswith("engage_")


def write_engagement_trace(raw: Path, rng, material: str, fluid: str, pressure: float,
                           film) -> dict:
    """One SAE No. 2-style engagement (``ENGAGEMENT``) as the inertia rig's CSV export."""
    from wetclutch.simulate import RPM, preset
    from wetclutch.simulate.engagement import Apply, DriveLine, Engagement, run
    from wetclutch.simulate.film import Lining, TableContact

    e = ENGAGEMENT
    cfg = preset(e["preset"])

    def mu(v, T, p):
        return friction_truth(v, T, np.maximum(p, e["p_floor"]), fluid, material, "high_speed")

    lining = Lining(film, MATERIALS[material]["permeability"], cfg.thickness["lining"])
    eng = Engagement(cfg, mu, lining, TableContact(film), DriveLine(e["inertia"],
                     e["speed_rpm"] * RPM), Apply.pressure(pressure, cfg.net_area, e["ramp"]),
                     e["h0"])
    # the 5 ms thermal step the traces were frozen with (today's default controls its error)
    rows = run(eng, e["start_temperature"], thermal=True, thermal_step=0.005,
               sample=1 / e["sample_rate"])["samples"]
    t_model, _, w1, w2, _, _, force, _, tb, tv = rows.T
    t_model, keep = np.unique(t_model, return_index=True)
    t = np.arange(0.0, t_model[-1] + 1e-9, 1 / e["sample_rate"])  # the DAQ's clock

    def sampled(x):
        return np.interp(t, t_model, x[keep])

    rpm = _quantize(sampled(w1 - w2) / RPM, e["speed_resolution_rpm"])
    torque = sampled(tb + tv) + rng.normal(0.0, e["torque_noise"], t.size)
    force = sampled(force) + rng.normal(0.0, e["force_noise"], t.size)
    name = f"engage_{material}_{fluid}_{pressure / 1e6:.1f}MPa.csv"
    lines = ["# SAE No. 2-style inertia test (simulated with wetclutch's engagement model on the "
             f"{e['preset']} clutch; see datasets/README.md)",
             f"material: {material}", f"fluid: {fluid}", f"inertia: {e['inertia']} kg m2",
             f"initial_film: {e['h0'] * 1e6:g} um",
             "time [s],slip [rpm],torque [Nm],axial force [N]"]
    lines += [f"{t[k]:.3f},{rpm[k]:.0f},{torque[k]:.3f},{max(force[k], 0.0):.1f}"
              for k in range(t.size)]
    (raw / name).write_text("\n".join(lines) + "\n")
    return {"path": f"raw/{name}", "kind": "engagement_trace", "material": material,
            "fluid": fluid, "truth": {"pressure": pressure, "permeability":
                                      MATERIALS[material]["permeability"],
                                      "lockup_time": eng.lockup["time"] if eng.lockup else None}}


def write_engagement_traces(raw: Path, films: dict) -> list[dict]:
    """Regenerate the shipped engagement traces (one random stream per material)."""
    entries = []
    for material, film in films.items():
        rng = np.random.default_rng([SEED, zlib.crc32(f"engagement {material}".encode())])
        for fluid in FRICTION_HIGH_SPEED:
            for pressure in ENGAGEMENT["pressures"]:
                print(f"  engagement {material} {fluid} {pressure / 1e6:.1f} MPa", flush=True)
                entries.append(write_engagement_trace(raw, rng, material, fluid, pressure, film))
    return entries


def drag_truth(speed_rpm: np.ndarray, clearance: float, flow_ml_min: float, temperature: float,
               form: str) -> np.ndarray:
    """The true drag torque [N m] of the drag rig (``DRAG``) for one set's ``form``."""
    from wetclutch.simulate import preset
    from wetclutch.simulate.drag import _model as drag

    truth_ = DRAG[form]
    cfg = preset(DRAG["preset"])
    factors = drag.DragFactors(truth_["demand_factor"], truth_["aerated_shear"])
    flow = flow_ml_min * drag.ML_MIN
    if form == "model_form":
        return drag.drag(cfg, speed_rpm, clearance=clearance, oil_flow=flow,
                         temperature=temperature, gaps=DRAG["gaps"],
                         factors=factors)["drag_torque"].values
    gap = drag.DragGap.of(cfg, clearance)
    eta, rho = float(cfg.fluid.viscosity(temperature)), float(cfg.fluid.density(temperature))
    omega = speed_rpm * drag.RPM
    k = truth_["sharpness"]
    demand = drag.flow_demand(rho, eta, omega, gap, factors)
    wetted = (1 + (demand / (flow / DRAG["gaps"])) ** k) ** (-1 / k)
    r_e4 = (gap.r_in**2 + wetted * (gap.r_out**2 - gap.r_in**2)) ** 2
    share = (r_e4 - gap.r_in**4 + factors.aerated_shear * (gap.r_out**4 - r_e4)) / (
        gap.r_out**4 - gap.r_in**4)
    return DRAG["gaps"] * drag.full_film_torque(eta, omega, gap) * share


def write_drag_curves(raw: Path) -> list[dict]:
    """The drag rig's exports: one CSV per condition of each set (own random stream)."""
    from wetclutch.simulate import preset

    cfg = preset(DRAG["preset"])
    start, stop, step = DRAG["speed_rpm"]
    rpm = np.arange(start, stop + step / 2, step)
    entries = []
    for form in ("model_form", "smooth"):
        material, fluid = DRAG[form]["material"], DRAG[form]["fluid"]
        rng = np.random.default_rng([SEED, zlib.crc32(f"drag {form}".encode())])
        for clearance, flow, temperature in DRAG["conditions"]:
            torque = drag_truth(rpm, clearance, flow, temperature, form)
            measured = _quantize(torque + rng.normal(0.0, DRAG["torque_noise"], rpm.size),
                                 DRAG["torque_resolution"])
            name = (f"drag_{material}_{fluid}_{clearance * 1e6:.0f}um_{flow:.0f}mlmin_"
                    f"{temperature:.0f}C.csv")
            lines = [f"# open-clutch drag test ({form.replace('_', ' ')} set; simulated, see "
                     "datasets/README.md)", f"material: {material}", f"fluid: {fluid}",
                     f"clearance: {clearance * 1e3:g} mm", f"oil_flow: {flow:g} mL/min",
                     f"oil_temperature: {temperature:g} degC", f"gaps: {DRAG['gaps']}",
                     f"r_inner: {cfg.r_in * 1e3:g} mm", f"r_outer: {cfg.r_out * 1e3:g} mm",
                     "speed [rpm],drag torque [N m]"]
            lines += [f"{r:.0f},{m:.3f}" for r, m in zip(rpm, measured, strict=True)]
            (raw / name).write_text("\n".join(lines) + "\n")
            entries.append({"path": f"raw/{name}", "kind": "drag_curve", "material": material,
                            "fluid": fluid, "truth": {"set": form, "clearance": clearance,
                                                      "oil_flow_ml_min": flow,
                                                      "oil_temperature": temperature}})
    return entries


def write_material(raw: Path, material: str) -> tuple[list[dict], np.ndarray]:
    """Every file of one material but its rig traces; returns their manifest entries and the
    material's surface heights [m] (the rig traces' film comes from them)."""
    # one stream per material, so adding a file type elsewhere leaves these bytes alone
    rng = np.random.default_rng([SEED, zlib.crc32(material.encode())])
    entries = [write_pin_on_disc(raw, rng, fluid, material, pressure)
               for fluid in FRICTION for pressure in PRESSURES]
    entries += [write_starved(raw, rng, material, edge) for edge in ("porous", "sealed")]
    heights = surface_heights(rng, material)
    entries += [write_permeability(raw, rng, material, counter, grooved, layer_thickness(heights))
                for counter in ("sealed", "steel") for grooved in (False, True)]
    entries.append(write_topography(raw, heights, material))
    entries.append(write_compression(raw, rng, material))
    # its own stream: the files above keep their bytes
    fast = np.random.default_rng([SEED, zlib.crc32(f"high speed {material}".encode())])
    entries += [write_high_speed_pin_on_disc(raw, fast, fluid, material, pressure)
                for fluid in FRICTION_HIGH_SPEED for pressure in HIGH_SPEED["pressures"]]
    return entries, heights


def paper_e_rng():
    """The paper E traces' random stream."""
    return np.random.default_rng([SEED, zlib.crc32(b"paper_e")])


def write_rig_traces(raw: Path, films: dict) -> list[dict]:
    """Regenerate the shipped rig traces (one random stream per material, and one for paper E);
    ``films`` holds each material's flow factors."""
    from wetclutch.simulate import CASES

    entries = []
    for material, film in films.items():
        rng = np.random.default_rng([SEED, zlib.crc32(f"rig {material}".encode())])
        for fluid in FRICTION:
            for case, force, start in RIG_CASES:
                print(f"  rig trace {material} {fluid} {case} {force / 1e3:.1f} kN", flush=True)
                entries.append(write_world_trace(raw, rng, material, fluid,
                                                 CASES[case](force, start), "rig", film))
    rng = paper_e_rng()
    for force, start in PAPER_E_CASES:
        entries.append(write_world_trace(raw, rng, "bronze_normal", "lsc_fluid",
                                         paper_e_duty(force, start), "paper_e",
                                         films["bronze_normal"]))
    return entries


def _frozen(root: Path, which) -> list[dict]:
    """The shipped frozen files' manifest entries (``which(name)``), copied to ``root`` if
    elsewhere."""
    frozen = [e for e in json.loads((HERE / "manifest.json").read_text())
              if which(Path(e["path"]).name)]
    if root.resolve() != HERE:
        for entry in frozen:
            (root / entry["path"]).write_bytes((HERE / entry["path"]).read_bytes())
    return frozen


def generate(root: Path = HERE, rig_traces: bool = False,
             engagement_traces: bool = False) -> list[dict]:
    """Write raw/, manifest.json and truth.json under ``root``; returns the manifest.

    The rig and engagement traces are frozen data: without ``rig_traces`` (``engagement_traces``)
    they are not regenerated, their manifest entries (with their sha256) are taken from the
    shipped manifest, and the files are copied to ``root`` when it is not this folder.
    """
    raw = root / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    for old in raw.iterdir():
        if not ((is_rig_trace(old.name) and not rig_traces)
                or (is_engagement_trace(old.name) and not engagement_traces)):
            old.unlink()
    manifest, films = [], {}
    for material in MATERIALS:
        entries, heights = write_material(raw, material)
        manifest += entries
        if rig_traces or engagement_traces:
            films[material] = lining_flow_factors(heights, material)
    manifest += write_rig_traces(raw, films) if rig_traces else _frozen(root, is_rig_trace)
    manifest += (write_engagement_traces(raw, films)
                 if engagement_traces else _frozen(root, is_engagement_trace))
    manifest += write_drag_curves(raw)
    for entry in manifest:
        entry["sha256"] = _sha256(root / entry["path"])
    (root / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    (root / "truth.json").write_text(json.dumps(truth(), indent=1) + "\n")
    return manifest


# ---------------------------------------------------------------------------------------------
# Benchmark pairs (``--benchmark-pairs OUT_DIR``): a lab's inbox of many pairs, not shipped
# ---------------------------------------------------------------------------------------------
# Fluid k takes the lsc_fluid shape (odd k) or the atf shape (even k) of Eq. 7.1 with its tanh
# rate a3 times a factor in BENCHMARK["a3_factor"]; each pair scales every other coefficient so
# that its friction over the sweeps (v 0..0.5 m/s, T 20..110 degC, the shipped pressures) lies
# within BENCHMARK["mu_range"], where in that room is set by the fluid's and the material's
# draws. Every number comes from the seed: one random stream per fluid, per material and per
# file, so a file's bytes do not depend on which others are written.
BENCHMARK = {"seed": SEED, "materials": 10, "fluids": 6, "pressures": PRESSURES,
             "mu_range": (0.08, 0.16), "a3_factor": (0.8, 1.25), "E_at_max": (5.2e9, 6.8e9),
             "domain": {"speed_m_s": (0.0, 0.5), "temperature_degC": (20.0, 110.0)}}


def _benchmark_rng(*what: str) -> np.random.Generator:
    return np.random.default_rng([SEED, zlib.crc32(" ".join(("benchmark", *what)).encode())])


def benchmark_names(materials: int = 10, fluids: int = 6) -> tuple[list[str], list[str]]:
    """The benchmark's material names (``bronze_m01``, ...) and fluid names (``fluid_f1``, ...).

    Parameters
    ----------
    materials, fluids : int
        How many of each.

    Returns
    -------
    (list of str, list of str)
    """
    return ([f"bronze_m{i:02d}" for i in range(1, materials + 1)],
            [f"fluid_f{k}" for k in range(1, fluids + 1)])


def _extremes(a: dict) -> tuple[float, float]:
    """Smallest and largest Eq. 7.1 x load factor over the benchmark's sweep domain."""
    d = BENCHMARK["domain"]
    v, T = np.meshgrid(np.linspace(*d["speed_m_s"], 201), np.linspace(*d["temperature_degC"], 91))
    mu = eq71(v, T, a)
    loads = [(p / LOAD_P_REF) ** (-LOAD_EXPONENT_N) for p in BENCHMARK["pressures"]]
    return float(mu.min() * min(loads)), float(mu.max() * max(loads))


def benchmark_truth(materials: int = 10, fluids: int = 6) -> dict:
    """Every true parameter of the benchmark pairs (written as ``truth.json`` beside them).

    Parameters
    ----------
    materials, fluids : int
        How many materials and fluids (every material with every fluid).

    Returns
    -------
    dict
        ``seed``, ``settings`` (``BENCHMARK``), ``materials`` (each with ``E_at_max`` [Pa] and
        its draw ``u``), ``fluids`` (the shape, ``a3_factor`` and draw ``u``) and ``pairs``
        (``"MATERIAL/FLUID"``: the Eq. 7.1 coefficients, ``scale`` and the friction's
        ``mu_min`` and ``mu_max`` over the domain).
    """
    names_m, names_f = benchmark_names(materials, fluids)
    lo, hi = BENCHMARK["mu_range"]
    out: dict = {"seed": SEED, "settings": BENCHMARK, "materials": {}, "fluids": {},
                 "pairs": {}}
    for material in names_m:
        rng = _benchmark_rng("material", material)
        out["materials"][material] = {"u": float(rng.uniform()),
                                      "E_at_max": float(rng.uniform(*BENCHMARK["E_at_max"]))}
    for k, fluid in enumerate(names_f, 1):
        rng = _benchmark_rng("fluid", fluid)
        shape = "lsc_fluid" if k % 2 else "atf"
        out["fluids"][fluid] = {"shape": shape, "u": float(rng.uniform()),
                                "a3_factor": float(rng.uniform(*BENCHMARK["a3_factor"]))}
    for fluid, f in out["fluids"].items():
        base = {**FRICTION[f["shape"]]}
        base["a3"] *= f["a3_factor"]
        m0, m1 = _extremes(base)
        smin, smax = lo / m0, hi / m1
        for material, m in out["materials"].items():
            w = 0.5 * (f["u"] + m["u"])
            scale = smin + w * (smax - smin)
            a = {key: (val if key == "a3" else val * scale) for key, val in base.items()}
            out["pairs"][f"{material}/{fluid}"] = {"eq_7_1": a, "scale": scale,
                                                   "mu_min": m0 * scale, "mu_max": m1 * scale}
    return out


def write_benchmark_sweep(folder: Path, material: str, fluid: str, pressure: float,
                          truth: dict | None = None) -> Path:
    """One flooded pin-on-disc file of 16 sweeps of a benchmark pair (the ``lsc_fluid`` file's
    CSV layout), with its own random stream.

    Parameters
    ----------
    folder : pathlib.Path
        Where it goes (created).
    material, fluid : str
        The pair (names from ``benchmark_names``).
    pressure : float
        Nominal pressure [Pa]; a whole number of MPa.
    truth : dict, optional
        ``benchmark_truth()`` (made if not given; large enough for the pair).

    Returns
    -------
    pathlib.Path
        The file.
    """
    if truth is None:
        truth = benchmark_truth(int(material[-2:]), int(fluid.removeprefix("fluid_f")))
    a = truth["pairs"][f"{material}/{fluid}"]["eq_7_1"]
    mpa = int(round(pressure / 1e6))
    rng = _benchmark_rng(material, fluid, f"{mpa}MPa")
    t = np.arange(0.0, SWEEP_DURATION + 1e-9, 1.0 / SAMPLE_RATE)
    speed = _sweep_speed(t)

    def mu_of(v, T, p):
        return eq71(v, T, a) * (p / LOAD_P_REF) ** (-LOAD_EXPONENT_N)

    lines = ["# Phoenix Tribology TE67 pin-on-disc, flooded friction sweep series",
             f"material: {material}", f"fluid: {fluid}", "pin_diameter: 3.0 mm",
             "track_radius: 15.0 mm", "lubrication: flooded", "edge: porous",
             f"nominal_pressure_setpoint: {mpa} MPa",
             "run,time [s],speed [rpm],load [N],friction force [N],temperature [degC]"]
    for run, t0 in enumerate(START_TEMPERATURES, 1):
        t_start = t0 + rng.normal(0.0, 0.3)
        rpm, _, loads, force, temp = _pin_run(rng, fluid, material, pressure, t, speed, t_start,
                                              mu_of=mu_of)
        lines += [f"{run},{t[k]:.1f},{rpm[k]:.0f},{loads[k]:.2f},{force[k]:.3f},{temp[k]:.1f}"
                  for k in range(t.size)]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"pod_{material}_{fluid}_{mpa}MPa.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def benchmark_pairs(out: Path, materials: int = 10, fluids: int = 6) -> dict:
    """Write the benchmark's inbox at ``out``: ``MATERIAL/FLUID/pin_on_disc/`` with the flooded
    sweeps at the shipped pressures for every pair and ``MATERIAL/none/compression/`` with one
    compression test per material, a ``wetclutch.toml`` at each level (as the shipped
    datasets' inbox, ``wetclutch.workflows._shipped_inbox``), and ``truth.json`` (ignored by
    the inbox's top ``wetclutch.toml``). No topography: flow factors take about 45 s each.

    Parameters
    ----------
    out : pathlib.Path
        The inbox (created; files already there are replaced).
    materials, fluids : int
        How many materials and fluids (every material with every fluid).

    Returns
    -------
    dict
        ``benchmark_truth()``.
    """
    out = Path(out)
    truth = benchmark_truth(materials, fluids)
    out.mkdir(parents=True, exist_ok=True)
    (out / "wetclutch.toml").write_text('# benchmark pairs (datasets/generate.py)\n'
                                        'ignore = ["truth.json"]\n')
    (out / "truth.json").write_text(json.dumps(truth, indent=1) + "\n")
    names_m, names_f = benchmark_names(materials, fluids)
    for material in names_m:
        (out / material).mkdir(exist_ok=True)
        (out / material / "wetclutch.toml").write_text(f'material = "{material}"\n')
        leaf = out / material / "none" / "compression"
        leaf.mkdir(parents=True, exist_ok=True)
        (out / material / "none" / "wetclutch.toml").write_text('fluid = "none"\n')
        (leaf / "wetclutch.toml").write_text('kind = "compression"\n')
        write_compression(leaf, _benchmark_rng("compression", material), material,
                          truth["materials"][material]["E_at_max"])
        for fluid in names_f:
            leaf = out / material / fluid / "pin_on_disc"
            leaf.mkdir(parents=True, exist_ok=True)
            (out / material / fluid / "wetclutch.toml").write_text(f'fluid = "{fluid}"\n')
            (leaf / "wetclutch.toml").write_text('kind = "pin_on_disc"\n')
            for pressure in BENCHMARK["pressures"]:
                write_benchmark_sweep(leaf, material, fluid, pressure, truth)
    return truth


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rig-traces", action="store_true",
                        help="also regenerate the frozen rig traces (an explicit act: see "
                             "README.md, 'Rig traces')")
    parser.add_argument("--engagement-traces", action="store_true",
                        help="also regenerate the frozen engagement traces")
    parser.add_argument("--benchmark-pairs", metavar="OUT_DIR",
                        help="write the update benchmark's inbox (every material with every "
                             "fluid: flooded sweeps, a compression test per material) into "
                             "OUT_DIR instead; the shipped files are not touched")
    parser.add_argument("--materials", type=int, default=BENCHMARK["materials"],
                        help="benchmark materials (default %(default)s)")
    parser.add_argument("--fluids", type=int, default=BENCHMARK["fluids"],
                        help="benchmark fluids (default %(default)s)")
    args = parser.parse_args()
    if args.benchmark_pairs:
        made = benchmark_pairs(Path(args.benchmark_pairs), args.materials, args.fluids)
        print(f"wrote {len(made['pairs'])} pairs ({len(made['materials'])} materials x "
              f"{len(made['fluids'])} fluids) to {args.benchmark_pairs}")
        raise SystemExit(0)
    files = generate(rig_traces=args.rig_traces, engagement_traces=args.engagement_traces)
    total = sum((HERE / f["path"]).stat().st_size for f in files)
    print(f"wrote {len(files)} files, {total / 1e6:.1f} MB, to {HERE / 'raw'}")
