"""``wetclutch demo``: the whole pipeline on the shipped datasets (``datasets/manifest.json``).

Today the pipeline is ingest, catalog and friction calibration; later steps join as they land.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np

from wcdata import InputError
from wcdata.store import Store

from .progress import progress

DATASETS = Path(__file__).resolve().parents[1] / "datasets"


def load_manifest(datasets: Path = DATASETS) -> list[dict]:
    """The shipped files with the kind, material, fluid and attrs to ingest them with."""
    manifest = datasets / "manifest.json"
    if not manifest.is_file():
        raise InputError("shipped datasets not found (run from a clone of the repository, "
                         "installed with 'pip install -e .', or give --datasets DIR)",
                         file=str(manifest))
    return json.loads(manifest.read_text())


def fresh_store(out: Path) -> Store:
    """An empty store at ``out/store``; a store left by an earlier demo is replaced."""
    folder = out / "store"
    if folder.exists():
        if not (folder / "catalog.sqlite").exists():
            raise InputError("exists and is not a wetclutch store; choose another --out",
                             file=str(folder))
        shutil.rmtree(folder)
    return Store(folder)


def ingest_shipped(store: Store, datasets: Path = DATASETS, *, quiet: bool = False) -> int:
    """Ingest every shipped file; returns how many."""
    manifest = load_manifest(datasets)
    for entry in progress(manifest, "ingest", quiet=quiet):
        store.ingest(entry["kind"], datasets / entry["path"], material=entry["material"],
                     fluid=entry["fluid"], fmt=entry.get("format"), attrs=entry.get("attrs"))
    return len(manifest)


def run_demo(out: Path, *, datasets: Path = DATASETS, quiet: bool = False) -> int:
    from .cli import _print_catalog

    out.mkdir(parents=True, exist_ok=True)
    store = fresh_store(out)
    start = time.monotonic()
    n = ingest_shipped(store, datasets, quiet=quiet)
    elapsed = time.monotonic() - start
    size = sum(f.stat().st_size for f in store.root.rglob("*") if f.is_file())
    print(f"ingested {n} shipped files into {store.root} in {elapsed:.1f} s "
          f"(store {size / 1e6:.1f} MB)\n")
    _print_catalog(store.records(), as_json=False)
    print()
    calibrate_shipped(store, out, quiet=quiet)
    return 0


def calibrate_shipped(store: Store, out: Path, *, quiet: bool = False) -> None:
    """Calibrate every shipped material/fluid pair: Eq. 7.1 per pressure and pooled, and the
    Eq. A.13 matrix (one line per fit); the anti-shudder class, a figure per pair, and the
    starved runs."""
    from calibration.plots import plot_friction_surface
    from calibration.run import calibrate_friction, calibrate_matrix, pressure_levels
    from calibration.shudder import slope_map
    from calibration.starved import starved_summary
    from simulate.friction_eval import Friction

    pairs = sorted({(r.material, r.fluid) for r in store.records(kind="pin_on_disc")})
    start = time.monotonic()
    fits = 0
    for material, fluid in progress(pairs, "calibrate", quiet=quiet):
        runs = store.open_all(kind="pin_on_disc", material=material, fluid=fluid)
        flooded = [ds for ds in runs if ds.attrs.get("lubrication") == "flooded"]
        for pressure in [*pressure_levels(flooded), None]:
            done = calibrate_friction(store, material, fluid, pressure)
            print(done.summary)
            fits += 1
        print(calibrate_matrix(store, material, fluid).summary)
        fits += 1
        pooled = done.dataset
        slope = slope_map(Friction(pooled), float(np.median(pressure_levels(flooded))))
        figure = plot_friction_surface(pooled, out / "figures" / f"friction_{material}_{fluid}.png",
                                       slope)
        print(f"  anti-shudder: {slope.attrs['classification']}; figure {figure}")
        for ds in runs:
            if ds.attrs.get("lubrication") == "starved":
                s = starved_summary(ds)
                when = (f"after {s['time_to_rise'] / 60:.1f} min" if np.isfinite(s["time_to_rise"])
                        else "never")
                print(f"  starved run, {s['edge']} edges: plateau {s['plateau']:.3f}, rises by "
                      f"{s['rise']} {when}, final {s['final_level']:.3f} after "
                      f"{s['duration'] / 3600:.0f} h")
    print(f"\n{fits} fits for {len(pairs)} material/fluid pairs in "
          f"{time.monotonic() - start:.1f} s\n")
    calibrate_materials(store, quiet=quiet)


def calibrate_materials(store: Store, *, quiet: bool = False) -> None:
    """Roughness, permeability and Young's modulus of every shipped material."""
    from calibration.run import calibrate_modulus, calibrate_permeability, calibrate_roughness

    materials = sorted({r.material for r in store.records(kind="topography")})
    for material in progress(materials, "materials", quiet=quiet):
        for calibrate in (calibrate_roughness, calibrate_permeability, calibrate_modulus):
            print(calibrate(store, material).summary)
