"""The determinism study of the gap workflow (not a timing): the demo's gap example on its
store, unperturbed and with 10 seeded 1e-12 perturbations of the traces, each with the BLAS on
one and on two threads; every run must conclude the same ``added``, ``discovered`` and
``ambiguous`` lists.

``python benchmarks/study_gap_determinism.py [--store DIR] [--draws N] [--jobs J]`` runs each
case in its own process (``tests/gap_determinism_run.py``), ``J`` at a time (default 2), on the
demo's store ``DIR`` (default: a fresh ``wetclutch demo`` in a temporary folder), and writes
``benchmarks/study_gap_determinism.json``: per run the seed, the threads, the lists, the final
gap and the wall time, and whether all agree. CI runs one perturbed case against the demo's own
run (``tests/test_cli.py``); this is the whole protocol, 22 runs of about 5 minutes each.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNNER = ROOT / "tests" / "gap_determinism_run.py"
KEYS = ("added", "discovered", "ambiguous")


def one(store: Path, seed: int, threads: int) -> dict:
    env = {**os.environ, **{k: str(threads) for k in ("OPENBLAS_NUM_THREADS",
                                                       "OMP_NUM_THREADS", "MKL_NUM_THREADS")}}
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, str(RUNNER), str(store), str(seed)],
                         capture_output=True, text=True, env=env, cwd=ROOT)
    if out.returncode != 0:
        raise RuntimeError(f"seed {seed}, {threads} thread(s): {out.stderr[-2000:]}")
    got = json.loads(out.stdout.splitlines()[-1])
    return {"seed": seed, "threads": threads, **got,
            "seconds": round(time.perf_counter() - t0, 1)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--store", type=Path, help="the store of a `wetclutch demo` run")
    parser.add_argument("--draws", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        store = args.store
        if store is None:
            subprocess.run([sys.executable, "-m", "wetclutch", "demo", "--out",
                            str(Path(tmp) / "demo"), "--quiet"], check=True, cwd=ROOT,
                           stdout=subprocess.DEVNULL)
            store = Path(tmp) / "demo" / "store"
        cases = [(seed, threads) for seed in range(-1, args.draws) for threads in (1, 2)]
        with ThreadPoolExecutor(args.jobs) as pool:
            runs = []
            for run in pool.map(lambda c: one(store, *c), cases):
                runs.append(run)
                print(f"seed {run['seed']:3d}, {run['threads']} thread(s): added "
                      f"{run['added']}, discovered {run['discovered']}, ambiguous "
                      f"{run['ambiguous']}, gap {run['gap_final']:.10f} ({run['seconds']} s)",
                      flush=True)
                same = summary(runs)   # after every run: a study cut short keeps what it ran
    return 0 if same else 1


def summary(runs: list[dict]) -> bool:
    """Whether every run concluded the same lists; written with the runs to the study's JSON
    and printed."""
    same = all(all(r[k] == runs[0][k] for k in KEYS) for r in runs)
    spread = max(r["gap_final"] for r in runs) / min(r["gap_final"] for r in runs) - 1
    print(f"{len(runs)} runs: {'the same lists in every run' if same else 'LISTS DIFFER'}; "
          f"final gaps within {spread:.1e} relative", flush=True)
    (Path(__file__).with_suffix(".json")).write_text(json.dumps(
        {"same": same, "gap_relative_spread": spread, "runs": runs}, indent=1) + "\n")
    return same


if __name__ == "__main__":
    sys.exit(main())
