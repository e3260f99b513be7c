"""Running a screen (:func:`run_screen`): its journal, and where the combinations run (local
processes or a Dask cluster); a ``model = "rom"`` screen through
:mod:`wetclutch.workflows._screen_rom`.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import os
from pathlib import Path

import xarray as xr

from wetclutch.wcdata import write_netcdf_atomic
from wetclutch.workflows._screen import Screen, _key, results_dataset, run_combination
from wetclutch.workflows._screen_rom import screen_rom


def _pin_threads() -> None:
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"
    try:  # optional dependency: threadpoolctl also caps BLAS pools already started
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # numpy without threadpoolctl: the environment variables suffice
        pass


def _client(scheduler: str):
    # start-up time: dask.distributed loads only when a screen asks for a scheduler
    from dask.distributed import Client, LocalCluster

    if scheduler == "local":
        cluster = LocalCluster(n_workers=min(2, os.cpu_count() or 1), threads_per_worker=1,
                               processes=True, dashboard_address=None)
        return Client(cluster), cluster
    return Client(scheduler), None


def run_screen(screen: Screen, out: str | Path, *, scheduler: str | None = None,
               workers: int | None = None, progress=None) -> xr.Dataset:
    """Run every combination not yet in the journal; write and return the results dataset.

    Parameters
    ----------
    screen : wetclutch.workflows.Screen
        The screen to run.
    out : str or pathlib.Path
        The results netCDF; the journal is beside it (the suffix ``.journal.jsonl``).
    scheduler : str, optional
        A Dask scheduler address, or ``"local"`` for a ``LocalCluster`` of at most two workers
        (default: ``DASK_SCHEDULER_ADDRESS`` if set, otherwise local processes).
    workers : int, optional
        The number of local processes without a scheduler (default: one per core).
    progress : callable, optional
        Called as ``progress(done, total)`` after each finished combination.

    Returns
    -------
    xarray.Dataset
        The results (``results_dataset``), also written to ``out``.
    """
    out = Path(out)
    journal = out.with_suffix(".journal.jsonl")
    done: dict[str, dict] = {}
    if journal.is_file():
        for line in journal.read_text().splitlines():
            if line.strip():
                entry = json.loads(line)
                done[entry["key"]] = entry["result"]
    combos = screen.combinations()
    keys = {_key(c) for c in combos}
    scheduler = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")

    finished = [len(keys & done.keys())]

    def record(key: str, result: dict) -> None:
        if key in keys and key not in done:   # the reduced model's builds and samples are not
            finished[0] += 1                   # combinations
        done[key] = result
        with open(journal, "a") as f:
            f.write(json.dumps({"key": key, "result": result}) + "\n")
        if progress and key in keys:
            progress(finished[0], len(combos))

    if screen.model == "rom":
        ds = screen_rom(screen, out, done, record, lambda: _executor(scheduler, workers))
    else:
        todo = [c for c in combos if _key(c) not in done]
        if todo:
            with _executor(scheduler, workers) as pool:
                futures = {pool.submit(run_combination, screen, c): c for c in todo}
                for fut in concurrent.futures.as_completed(futures):
                    record(_key(futures[fut]), fut.result())
        ds = results_dataset(screen, done)
    write_netcdf_atomic(ds, out)
    return ds


@contextlib.contextmanager
def _executor(scheduler: str | None, workers: int | None):
    """Where the combinations run, as a ``concurrent.futures`` executor: a Dask cluster's
    (``scheduler``), else local processes; one BLAS thread each."""
    if not scheduler:
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers or os.cpu_count(),
                                                    initializer=_pin_threads) as pool:
            yield pool
        return
    client, cluster = _client(scheduler)
    try:
        client.run(_pin_threads)
        with client.get_executor(pure=False) as pool:
            yield pool
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
