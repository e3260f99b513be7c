"""``wetclutch demo``: the whole pipeline on the shipped datasets (``datasets/manifest.json``).

Today the pipeline is ingest, catalog and friction calibration; later steps join as they land.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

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
    calibrate_shipped(store, quiet=quiet)
    return 0


def calibrate_shipped(store: Store, *, quiet: bool = False) -> None:
    """Calibrate every shipped material/fluid pair: Eq. 7.1 per pressure and pooled, and the
    Eq. A.13 matrix; one line per fit."""
    from calibration.run import calibrate_friction, calibrate_matrix, pressure_levels

    pairs = sorted({(r.material, r.fluid) for r in store.records(kind="pin_on_disc")})
    start = time.monotonic()
    fits = 0
    for material, fluid in progress(pairs, "calibrate", quiet=quiet):
        flooded = [ds for ds in store.open_all(kind="pin_on_disc", material=material,
                                               fluid=fluid)
                   if ds.attrs.get("lubrication") == "flooded"]
        for pressure in [*pressure_levels(flooded), None]:
            print(calibrate_friction(store, material, fluid, pressure).summary)
            fits += 1
        print(calibrate_matrix(store, material, fluid).summary)
        fits += 1
    print(f"\n{fits} fits for {len(pairs)} material/fluid pairs in "
          f"{time.monotonic() - start:.1f} s")
