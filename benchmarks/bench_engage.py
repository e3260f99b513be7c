"""Benchmark: one SAE No. 2-type engagement, and a screen of 100 engagements on 2 workers.

Run: ``python benchmarks/bench_engage.py [--skip-screen]``; writes
``benchmarks/bench_engage.json`` (``--skip-screen`` keeps the screens of the file's last run),
with ``run()``'s comparison under ``error_controlled``.
The engagement: the rig clutch (Marklund 2008, Table A.1
discs) with the shipped bronze_normal lining (flow factors of its topography, bulk
permeability 5e-13 m2), the high-speed Eq. 7.1 fit of its atf sweeps, a 0.08 kg m2 flywheel at
3,600 rpm against a standing disc, 2 MPa on the net area, 80 um initial film; and the
literature-sized set of docs/engagement.md. Times are best of 3 in this process, beside the
axisymmetric model's Case 2 (30 s) as the baseline run (ratio = engagement / Case 2). The screen:
5 inertias x 5 speeds x 4 pressures on 2 local workers, without and with the thermal model.

``run(quick=False)`` (``benchmarks/run_all.py``): the literature engagement with heat at the
default error-controlled thermal step against the previous version's fixed step, at equal
accuracy: the peak torque within 1 % of the converged value (a run at a 50 times tighter
tolerance, 10 times when quick). The fixed step is the first of 5, 2.5, 1.25, 0.625 ms that
gets there, each timed once (the finest takes a minute); ours best of 3. ``quick=True``: the
first 0.1 s (the peak and the fastest heating), one call each. There the error-controlled
steps are at their smallest and no faster than the fixed one (about 0.6-0.7 times its speed);
their gain is the long steps of the slip that follows.
"""

import argparse
import json
import platform
import sys
import tempfile
import time
import warnings
from functools import partial
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from timing import best_of, first_within  # noqa: E402

import wetclutch.wcdata  # noqa: E402
from wetclutch.calibration import (  # noqa: E402
    fit_surface,
    flooded_samples,
    level_plane,  # noqa: E402
    surface_dataset,
)
from wetclutch.simulate import (  # noqa: E402  # noqa: E402
    RPM,
    Friction,
    FrictionRangeWarning,
    case2,
    load_clutch,  # noqa: E402
    preset,
)
from wetclutch.simulate.engagement import (  # noqa: E402
    Apply,
    DriveLine,
    engage,  # noqa: E402
)
from wetclutch.simulate.film import (  # noqa: E402
    PAPER_E_CONTACT_MODULUS,  # noqa: E402
    flow_factor_table,  # noqa: E402
)
from wetclutch.simulate.thermal import simulate_axisym as simulate  # noqa: E402
from wetclutch.workflows import load_screen, run_screen  # noqa: E402

RAW = ROOT / "datasets" / "raw"


def friction_fit() -> xr.Dataset:
    """The high-speed Eq. 7.1 fit of the bronze_normal/atf sweeps."""
    sweeps = [wetclutch.wcdata.read("pin_on_disc", p)
              for p in sorted(RAW.glob("pod_hs_bronze_normal_*"))]
    samples = flooded_samples(sweeps, sweep="high_speed")
    return surface_dataset(fit_surface(samples), material="bronze_normal", fluid="atf",
                           pressure=None, parents=[])


def inputs(folder: Path) -> tuple[Path, Path]:
    """The high-speed friction fit and the lining's flow factors, as files in ``folder``."""
    fit = friction_fit()
    topo = wetclutch.wcdata.read("topography", RAW / "topo_bronze_normal.opd")
    x, y = topo["x"].values, topo["y"].values
    z = level_plane(topo["height"].values, x, y)
    flow = flow_factor_table(z, float(x[1] - x[0]), float(y[1] - y[0]), PAPER_E_CONTACT_MODULUS)
    flow.attrs.update(kind="flow_factors", material="bronze_normal")
    fit.to_netcdf(folder / "fit.nc")
    flow.to_netcdf(folder / "flow.nc")
    return folder / "fit.nc", folder / "flow.nc"


def one(fit: xr.Dataset, flow: xr.Dataset, thermal: bool) -> xr.Dataset:
    cfg = preset("rig")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return engage(cfg, fit, DriveLine(0.08, 3600 * RPM), Apply.pressure(2e6, cfg.net_area),
                      80e-6, flow_factors=flow, permeability=5e-13, thermal=thermal)


def literature(fit: xr.Dataset, thermal: bool, **kw) -> xr.Dataset:
    cfg = load_clutch(ROOT / "examples" / "engagement" / "literature.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return engage(cfg, fit, DriveLine(0.56, 3600 * RPM), Apply.pressure(0.6e6, cfg.net_area),
                      88e-6, greenwood_williamson=(8.4e-6, 4.8e7, 1e-4, 3e8),
                      permeability=4e-12, thermal=thermal, **kw)


TARGET = 0.01            # peak torque within 1 % of the converged value (issue 41)
LADDER = (5e-3, 2.5e-3, 1.25e-3, 6.25e-4)   # s, the fixed steps tried, the old default first


def run(quick: bool = False) -> dict:
    """The literature engagement with heat: error-controlled steps against fixed ones.

    Parameters
    ----------
    quick : bool
        Only the first 0.1 s (the peak torque), one call each.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    duration, tight = (0.1, 0.01) if quick else (None, 0.002)
    fit = friction_fit()

    def peak(**kw) -> tuple[float, xr.Dataset]:
        return best_of(partial(literature, fit, True, duration=duration, **kw), 1)

    _, ref = peak(thermal_tolerance=tight)
    converged = ref.attrs["peak_torque"]

    def error(ds: xr.Dataset) -> float:
        return abs(ds.attrs["peak_torque"] / converged - 1)

    runs: dict[float, tuple[float, xr.Dataset]] = {}

    def fixed_error(step: float) -> float:
        runs[step] = peak(thermal_step=step)
        return error(runs[step][1])

    step, peer_err, tried = first_within(LADDER, fixed_error, TARGET)
    peer_s = runs[step][0]
    ours_s, ours = best_of(partial(literature, fit, True, duration=duration), 1 if quick else 3)
    name = "literature engagement, first 0.1 s" if quick else "literature engagement"
    row = {"name": name, "ours_s": ours_s, "peer_s": peer_s, "ratio": peer_s / ours_s,
           "ours_setting": f"thermal_tolerance 0.1 K ({ours.attrs['thermal_steps']} steps, "
                           f"{ours.attrs['thermal_steps_rejected']} rejected)",
           "peer_setting": f"thermal_step {step * 1e3:g} ms ({runs[step][1].attrs['thermal_steps']}"
                           " steps)",
           "ours_error": error(ours), "peer_error": peer_err, "unit": "(relative peak torque)",
           "met": bool(error(ours) <= TARGET and peer_err <= TARGET),
           "note": "fixed steps tried (s: error): " + ", ".join(
               f"{s_:g}: {e:.2%}" for s_, e in tried)}
    default_s, default = runs[LADDER[0]]
    return {"title": "Engagement with heat (error-controlled thermal step)",
            "peer": "the previous version's scheme (today's code with thermal_step given): a "
                    "fixed thermal step, the temperatures held at their extrapolated end "
                    "values, at the first step of 5, 2.5, 1.25, 0.625 ms that meets the "
                    "criterion",
            "peer_short": "fixed thermal step (previous scheme)",
            "criterion": f"peak torque within {TARGET:.0%} of the converged "
                         f"{converged:.2f} N m (thermal_tolerance {tight:g} K)",
            "rows": [row],
            "extra": {"previous_default_5ms": {
                "label": "the previous default (5 ms), not at the criterion",
                "time_s": default_s, "peak_torque": default.attrs["peak_torque"],
                "error": error(default)}}}


def screen(folder: Path, fit: Path, flow: Path, thermal: bool) -> tuple[float, int, int]:
    path = folder / f"screen_{thermal}.toml"
    path.write_text(
        f'model = "engagement"\npreset = "rig"\n[[pairs]]\nname = "bronze_normal/atf"\n'
        f'friction = "{fit}"\nflow_factors = "{flow}"\npermeability = 5e-13\n'
        "[engagement]\ninertia = [0.04, 0.06, 0.08, 0.10, 0.12]\n"
        "speed_rpm = [1500.0, 2000.0, 2500.0, 3000.0, 3600.0]\n"
        "pressure = [1.0e6, 1.5e6, 2.0e6, 2.5e6]\nh0 = 80e-6\n"
        f"thermal = {'true' if thermal else 'false'}\n[duty]\nstart_temperature = 40.0\n")
    s = load_screen(path)
    t0 = time.perf_counter()
    ds = run_screen(s, folder / f"screen_{thermal}.nc", workers=2)
    return time.perf_counter() - t0, len(s.combinations()), int((ds["error"] != "").sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-screen", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        fit_path, flow_path = inputs(Path(tmp))
        fit, flow = xr.load_dataset(fit_path), xr.load_dataset(flow_path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FrictionRangeWarning)
            base, _ = best_of(lambda: simulate(preset("rig"), case2(10300.0, 80.0),
                                               Friction(fit)))
        out = {"machine": f"{platform.python_version()}, numpy {np.__version__}",
               "baseline_case2_axisym_s": base}
        for name, func in (("rig", lambda th: one(fit, flow, th)),
                           ("literature", lambda th: literature(fit, th))):
            for thermal in (False, True):
                seconds, ds = best_of(partial(func, thermal))
                key = f"{name}_{'thermal' if thermal else 'no_thermal'}"
                out[key] = {"seconds": seconds, "ratio_to_case2": seconds / base,
                            "engagement_time": ds.attrs["engagement_time"],
                            "peak_torque": ds.attrs["peak_torque"],
                            "rooster_tail_ratio": ds.attrs["rooster_tail_ratio"],
                            "peak_temperature": float(ds["interface_temperature_max"].max())}
                print(key, json.dumps(out[key]), flush=True)
        out["error_controlled"] = run()
        print("error_controlled", json.dumps(out["error_controlled"]["rows"]), flush=True)
        if not args.skip_screen:
            for thermal in (False, True):
                seconds, n, failed = screen(Path(tmp), fit_path, flow_path, thermal)
                key = f"screen_{'thermal' if thermal else 'no_thermal'}"
                out[key] = {"seconds": seconds, "combinations": n, "failed": failed,
                            "workers": 2}
                print(key, json.dumps(out[key]), flush=True)
    path = ROOT / "benchmarks" / "bench_engage.json"
    if args.skip_screen and path.is_file():   # keep the screens of an earlier run
        out = {**{k: v for k, v in json.loads(path.read_text()).items()
                  if k.startswith("screen")}, **out}
    path.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
