"""Benchmark: a 10,000-combination screen through the reduced sector model (``model = "rom"``).

Run: ``python benchmarks/bench_screen_rom.py`` (``--quick`` for the small version). The rig
preset on the grooved sector model (paper E), 4 geometries (outer radius 56.4 and 60 mm x net
contact fraction 0.45 and 0.55), each with 2,500 material x fluid x duty combinations: 50 pairs
(25 materials x the generator's two fluids, ``datasets/generate.py``'s Eq. 7.1 truths of
lsc_fluid and atf times a material's friction factor drawn uniformly from 0.9..1.1) x Cases 1
and 2 x 25 forces drawn uniformly from 6..25 kN, from 80 degC; the generator's seed is
``SEED``. One reduced model per geometry is built without a friction into an empty cache folder
(the builds are in the time), every combination runs on it in C, and a seeded sample of 10 per
geometry also runs on the full sector model; 2 local processes.

The peer is the full sector model on the same screen: its mean time per combination on the
sample x 10,000 / 2 processes, an extrapolation (the 10,000 full runs are not made). The
issue's limits: at most 10 minutes, the sample's torque error within 2 % (rms over the duty,
relative) and its peak temperature within 1 K. ``quick``: 2 geometries x 50 combinations on a
coarse grid (2 cells a layer), 1 sampled combination per geometry.
"""

import copy
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "datasets"))
import _threads  # noqa: E402,F401  (one BLAS thread, before numpy)
import numpy as np  # noqa: E402
from bench_rom import friction as pooled_fit  # noqa: E402
from timing import without_range_warnings  # noqa: E402

from generate import FRICTION  # noqa: E402
from wetclutch.simulate import PRESETS  # noqa: E402
from wetclutch.workflows import load_screen, run_screen  # noqa: E402
from wetclutch.workflows._screen import _config  # noqa: E402
from wetclutch.workflows._screen_rom import CHUNK, LIMITS, rom_duty, runner  # noqa: E402

SEED = 41
WORKERS = 2
FULL = {"r_out": [0.0564, 0.060], "net_fraction": [0.45, 0.55], "materials": 25, "forces": 25,
        "sample": 10}
QUICK = {"r_out": [0.0564, 0.060], "net_fraction": [0.45], "materials": 5, "forces": 5,
         "sample": 1}


def _pairs(folder: Path, materials: int, rng) -> list[str]:
    """The pairs' friction surfaces: each fluid's Eq. 7.1 truth times a material's factor (the
    coefficients but a3, the one inside tanh), on the pooled fit's dataset (its ranges)."""
    template = pooled_fit()
    factors = rng.uniform(0.9, 1.1, materials)
    lines = []
    for fluid, truth in FRICTION.items():
        for k, factor in enumerate(factors):
            ds = template.copy(deep=True)
            ds["value"].values[:] = [truth[p] * (1.0 if p == "a3" else factor)
                                     for p in ds["param"].values]
            name = f"m{k:02d}_{fluid}"
            ds.attrs.update(material=f"m{k:02d}", fluid=fluid)
            ds.to_netcdf(folder / f"{name}.nc")
            lines.append(f'[[pairs]]\nname = "{name}"\nfriction = "{name}.nc"\n')
    return lines


def screen_file(folder: Path, size: dict) -> Path:
    """The screen's TOML and its pairs' files in ``folder``."""
    rng = np.random.default_rng(SEED)
    pairs = _pairs(folder, size["materials"], rng)
    forces = np.sort(rng.uniform(6e3, 25e3, size["forces"])).round(1)
    path = folder / "screen.toml"
    path.write_text(
        'preset = "rig"\nmodel = "rom"\n' + "".join(pairs)
        + f"[geometry]\nr_out = {size['r_out']}\nnet_fraction = {size['net_fraction']}\n"
        f'[duty]\ncases = ["case1", "case2"]\nforces = {forces.tolist()}\n'
        "start_temperature = 80\n"
        f'[rom]\nmodel = "sector3d"\nsample = {size["sample"]}\nseed = {SEED}\n'
        'cache = "rom-cache"\n')
    return path


def _rom_per_combination(screen, ds) -> float:
    """The reduced model's time per combination in one process (one geometry's first
    ``CHUNK`` combinations, on its cached model)."""
    import xarray as xr

    build = json.loads(ds.attrs["rom"])["builds"][0]
    combos = [c for c in screen.combinations()
              if all(c[k] == v for k, v in build["geometry"].items())][:CHUNK]
    rom = xr.load_dataset(Path(json.loads(ds.attrs["rom"])["cache"])
                          / f"rom-{build['key'][:32]}.nc")
    run = runner(rom)
    cfg = _config(screen, combos[0])
    t0 = time.perf_counter()
    for combo in combos:
        rom_duty(screen, combo, cfg, rom, run)
    return (time.perf_counter() - t0) / len(combos)


def _run(quick: bool) -> dict:
    """The benchmark's result (``run_all.py``'s contract)."""
    size = QUICK if quick else FULL
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        screen = load_screen(screen_file(folder, size))
        if quick:   # the sector on 2 cells a layer: its dense Gramians take seconds
            raw = copy.deepcopy(PRESETS["rig"])
            raw["grid"]["nz"] = {"separator": 2, "lining": 2, "core": 2}
            screen = dataclasses.replace(screen, clutch=raw)
        n = len(screen.combinations())
        t0 = time.perf_counter()
        ds = run_screen(screen, folder / "results.nc", workers=WORKERS)
        total = time.perf_counter() - t0
        failed = int((ds["error"] != "").sum())
        per_rom = _rom_per_combination(screen, ds)
    rom, err = json.loads(ds.attrs["rom"]), json.loads(ds.attrs["rom_error"])
    builds = [b["build_s"] for b in rom["builds"]]
    peer = err["full_s_mean"] * n / WORKERS
    t, p = err["torque_rms_rel"], err["peak_temperature_abs"]
    limit_t, limit_p = LIMITS["torque_rms_rel"], LIMITS["peak_temperature_abs"]
    accuracy = (f"sample of {err['sampled']} on the full model: torque error largest "
                f"{100 * t['largest']:.3g} %, rms {100 * t['rms']:.3g} % (limit "
                f"{100 * limit_t:g} %); peak temperature largest {p['largest']:.3g} K, rms "
                f"{p['rms']:.3g} K (limit {limit_p:g} K)")
    grid = "coarse grid (2 cells a layer)" if quick else "default grid"
    return {
        "title": f"Screen of {n:,} combinations through the reduced sector model",
        "peer": ("the full sector model (paper E) on the same screen: its mean time per "
                 "combination on the sample x the combinations / 2 processes (extrapolated, "
                 "not run)"),
        "peer_short": "full sector model (extrapolated)",
        "criterion": ("at most 600 s for 10,000 combinations on 2 cores, builds and sample "
                      "included; sampled error within 2 % torque and 1 K"),
        "rows": [{
            "name": f"rom screen, {len(builds)} sector geometries x {n // len(builds):,}",
            "ours_s": total, "peer_s": peer, "ratio": peer / total,
            "ours_setting": (f"model = \"rom\", rig on the sector's {grid}, {WORKERS} "
                             f"processes, {len(builds)} builds into an empty cache, "
                             f"{err['sampled']} sampled full runs, seed {SEED}"),
            "peer_setting": (f"full sector model, {err['full_s_mean']:.3g} s per combination "
                             f"(sample mean) x {n:,} / {WORKERS}"),
            "accuracy": accuracy,
            "within_limits": err["within_limits"] and (quick or total <= 600.0),
            "met": bool(err["within_limits"]),   # the sample's error within 2 % and 1 K
            "failed": failed}],
        "extra": {
            "builds": {"label": "reduced model builds (in the workers, summed)",
                       "time_s": float(sum(builds)), "each_s": [round(b, 1) for b in builds],
                       "states": [b["states"] for b in rom["builds"]]},
            "per_combination": {"label": "one combination on the reduced model (C, one "
                                "process, metrics included)", "time_s": per_rom},
            "sample": {"label": "one sampled combination on the full model (mean)",
                       "time_s": err["full_s_mean"], "sampled": err["sampled"]}},
    }


def run(quick: bool = False) -> dict:
    """The benchmark's result (``run_all.py``'s contract; quick: the small case)."""
    return without_range_warnings(_run, quick)


if __name__ == "__main__":
    result = run(quick="--quick" in sys.argv)
    print(json.dumps(result, indent=1))
