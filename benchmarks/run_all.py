"""Every benchmark against its peer or the previous version, in one process; writes
``benchmarks/results.json`` and prints the performance table of ``docs/performance.md``.

Run: ``python benchmarks/run_all.py`` (the full run; ``--page`` also writes the table into
``docs/performance.md`` between its ``benchmarks`` markers), ``--quick`` (every benchmark on
a smaller case with one repeat: at most 2 minutes on 2 cores; CI runs it after the tests),
``--only axisym,contact`` for some, ``--markdown`` to print the table from an existing
results.json without running anything. Only a full run of every benchmark writes
results.json and the page, so the table is always the output of one whole run.

The benchmarks are the modules ``benchmarks/bench_*.py``, found by that pattern (a new module
is run and must appear in the table; a test checks the table's benchmarks against the modules).
A benchmark that raises, or returns something outside the contract, is reported with its
traceback after the others have run, and the run exits with status 1.

The contract of a benchmark module ``bench_<key>.py``:

``run(quick: bool = False) -> dict``
    The full case by default; ``quick=True`` a smaller case of the same kind (same solvers,
    same peer, same criterion; a shorter duty, a coarser grid or fewer items) with one timed
    repeat, so that all benchmarks together stay within 2 minutes.

The dict it returns holds

``title``, ``peer``, ``peer_short``, ``criterion`` : str
    What is measured, the peer in full and in a few words (the table's column), and the rule
    by which both sides are held to equal accuracy.
``rows`` : list of dict, at least one
    Each with ``name`` (the case), ``ours_s`` and ``peer_s`` (best wall times [s], in this
    process), ``ratio`` = ``peer_s / ours_s`` (above 1: ours is faster), ``ours_setting`` and
    ``peer_setting`` (the settings each side ran with), the accuracy of both: ``ours_error``
    and ``peer_error`` (with ``unit``, default K) or an ``accuracy`` text, and ``met``: whether
    both sides met the criterion (a row that did not fails the run: a time at another accuracy
    is no comparison).
``extra`` : dict, optional
    Lines that are not comparisons, each ``{"label": str, "time_s": float, ...}``.

The peer is another implementation of the same computation (a library's solver on the same
equations) or the previous version of ours (an older revision of this repository, taken from
git and run in the same benchmark run, alternately with today's; each such module's docstring
says how). BLAS runs on one thread for all (``_threads``).
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import inspect
import json
import math
import os
import platform
import subprocess
import sys
import time
import traceback
from pathlib import Path

import _threads  # before numpy (imported by the benchmarks): one BLAS thread

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results.json"
PAGE = HERE.parent / "docs" / "performance.md"
START, END = "<!-- benchmarks:start -->", "<!-- benchmarks:end -->"
PREFIX = "bench_"
TEXT_KEYS = ("title", "peer", "peer_short", "criterion")
QUICK_BUDGET_S = 120.0   # every benchmark's quick case together, on 2 cores
ROW_KEYS = ("name", "ours_s", "peer_s", "ratio", "ours_setting", "peer_setting", "met")


def discover(folder: Path = HERE) -> list[str]:
    """The benchmarks' keys: ``bench_<key>.py`` in ``folder``, sorted.

    Parameters
    ----------
    folder : pathlib.Path
        Where the modules are.

    Returns
    -------
    list of str
    """
    return sorted(p.stem[len(PREFIX):] for p in folder.glob(f"{PREFIX}*.py"))


def contract_errors(module) -> list[str]:
    """What a benchmark module's ``run`` lacks of the contract (its signature only).

    Parameters
    ----------
    module : module
        The imported ``bench_<key>`` module.

    Returns
    -------
    list of str
        Empty when ``run(quick: bool = False)`` exists and every other parameter has a default.
    """
    run = getattr(module, "run", None)
    if not callable(run):
        return ["no function run(quick: bool = False) -> dict"]
    params = inspect.signature(run).parameters
    errors = []
    if "quick" not in params or params["quick"].default is not False:
        errors.append("run() has no parameter quick with the default False")
    errors += [f"run()'s parameter {name!r} has no default" for name, p in params.items()
               if p.default is inspect.Parameter.empty
               and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    return errors


def result_errors(bench) -> list[str]:
    """What a returned result lacks of the contract.

    Parameters
    ----------
    bench : object
        What ``run`` returned.

    Returns
    -------
    list of str
        Empty when ``bench`` holds the keys of the contract, every row complete and its ratio
        ``peer_s / ours_s``.
    """
    if not isinstance(bench, dict):
        return [f"run() returned {type(bench).__name__}, not dict"]
    errors = [f"no {key!r}" for key in TEXT_KEYS if not isinstance(bench.get(key), str)]
    rows = bench.get("rows")
    if not isinstance(rows, list) or not rows:
        return [*errors, "no rows"]
    for i, row in enumerate(rows):
        missing = [key for key in ROW_KEYS if key not in row]
        if "accuracy" not in row and not {"ours_error", "peer_error"} <= row.keys():
            missing.append("accuracy (or ours_error and peer_error)")
        if missing:
            errors.append(f"row {i} ({row.get('name', '?')}): no {', '.join(missing)}")
        elif not (row["ours_s"] > 0 and row["peer_s"] > 0
                  and math.isclose(row["ratio"], row["peer_s"] / row["ours_s"], rel_tol=1e-9)):
            errors.append(f"row {i} ({row['name']}): ratio is not peer_s / ours_s")
        elif row["met"] is not True:
            errors.append(f"row {i} ({row['name']}): the criterion is not met "
                          f"({_accuracy(row)})")
    errors += [f"extra {key!r}: no label and time_s" for key, value in
               bench.get("extra", {}).items() if not {"label", "time_s"} <= value.keys()]
    return errors


def machine() -> dict:
    """Where and with what the benchmarks ran."""
    import numpy
    import scipy

    versions = {"python": platform.python_version(), "numpy": numpy.__version__,
                "scipy": scipy.__version__}
    for name in ("lmfit", "ContactMechanics"):
        try:
            versions[name] = getattr(importlib.import_module(name), "__version__", "?")
        except ImportError:
            versions[name] = None
    return {"platform": platform.platform(), "processor": platform.processor() or
            platform.machine(), "cores": len(os.sched_getaffinity(0)),
            "blas_threads": _threads.THREADS, **versions}


def revision() -> str:
    """The checkout's commit, ``+dirty`` when its tree differs from it (untracked files too;
    not this script's own outputs, which an earlier run may have written)."""
    def git(*args):
        return subprocess.run(["git", "-C", str(HERE.parent), *args], capture_output=True,
                              text=True, check=True).stdout.strip()
    outputs = [f":(exclude){p.relative_to(HERE.parent)}" for p in (RESULTS, PAGE)]
    return git("rev-parse", "--short", "HEAD") + (
        "+dirty" if git("status", "--porcelain", "--", ".", *outputs) else "")


def _accuracy(row: dict) -> str:
    if "ours_error" in row:
        return f"{row['ours_error']:.2g} / {row['peer_error']:.2g} {row.get('unit', 'K')}"
    return row["accuracy"]


def table(results: dict) -> str:
    """The performance table (Markdown) from a results dict: one group of rows per benchmark.

    Parameters
    ----------
    results : dict
        As ``run_all`` writes it (``benchmarks/results.json``).

    Returns
    -------
    str
    """
    lines = ["| benchmark | case | peer | ours [s] | peer [s] | peer / ours | accuracy "
             "(ours / peer) |", "|---|---|---|---:|---:|---:|---|"]
    for key, bench in results["benchmarks"].items():
        if "error" in bench:
            lines.append(f"| {key} | FAILED: {bench['error'].splitlines()[0]} | | | | | |")
            continue
        for row in bench["rows"]:
            lines.append(f"| {key} | {row['name']} | {bench['peer_short']} | "
                         f"{row['ours_s']:.3g} | {row['peer_s']:.3g} | {row['ratio']:.2f} | "
                         f"{_accuracy(row)} |")
    m = results["machine"]
    lines += ["", f"Commit {results['commit']}, {results['date'][:10]}, {m['cores']} cores, "
              f"one BLAS thread, Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}; "
              f"each time the best of the benchmark's repeats in one process, set-up included; "
              f"peer / ours above 1: ours is faster. `benchmarks/run_all.py` ran "
              f"{results['total_s']:.0f} s."]
    return "\n".join(lines)


def print_result(name: str, bench: dict) -> None:
    """Print one benchmark's rows with their settings, criterion and extra lines.

    Parameters
    ----------
    name : str
        The benchmark's key.
    bench : dict
        What its ``run`` returned.
    """
    print(f"## {bench['title']} ({name})\npeer: {bench['peer']}\ncriterion: {bench['criterion']}")
    for row in bench["rows"]:
        print(f"- {row['name']}: ours {row['ours_s']:.4g} s [{row['ours_setting']}], "
              f"peer {row['peer_s']:.4g} s [{row['peer_setting']}], peer / ours "
              f"{row['ratio']:.2f}, accuracy {_accuracy(row)}")
        for key in ("case", "note", "ours_observed_order"):
            if row.get(key) is not None:
                print(f"    {key}: {row[key]}")
    for value in bench.get("extra", {}).values():
        more = ", ".join(f"{k} {v}" for k, v in value.items() if k not in ("label", "time_s"))
        print(f"  extra, {value['label']}: {value['time_s']:.3g} s ({more})")
    sys.stdout.flush()


def run_one(key: str, quick: bool) -> dict:
    """Import ``bench_<key>``, check its contract, run it and check what it returned.

    Parameters
    ----------
    key : str
        The benchmark's key.
    quick : bool
        Passed to its ``run``.

    Returns
    -------
    dict
        Its result with ``wall_s``.

    Raises
    ------
    TypeError
        The module or its result is outside the contract.
    """
    module = importlib.import_module(PREFIX + key)
    if errors := contract_errors(module):
        raise TypeError(f"{module.__file__}: " + "; ".join(errors))
    start = time.perf_counter()
    bench = module.run(quick=quick)
    if errors := result_errors(bench):
        raise TypeError(f"{module.__file__}: run() returned " + "; ".join(errors))
    return {**bench, "wall_s": time.perf_counter() - start}


def _plain(value):
    """numpy scalars as their Python values, for ``json.dumps``."""
    return value.item()


def write_page(markdown: str, page: Path = PAGE) -> None:
    """Put ``markdown`` between the page's ``benchmarks`` markers (through a temporary file)."""
    head, rest = page.read_text().split(START, 1)
    tmp = page.with_suffix(".tmp")
    tmp.write_text(head + START + "\n" + markdown + "\n" + END + rest.split(END, 1)[1])
    tmp.replace(page)


def main(argv=None) -> int:
    """Run the benchmarks (see the module's text).

    Parameters
    ----------
    argv : list of str, optional
        The command line; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 1 when a benchmark failed, else 0.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="a smaller case of each benchmark, one repeat (at most 2 minutes)")
    parser.add_argument("--markdown", action="store_true",
                        help="print the table from results.json and stop")
    parser.add_argument("--page", action="store_true",
                        help="also write the table into docs/performance.md")
    parser.add_argument("--only", help="comma-separated keys of the benchmarks to run")
    parser.add_argument("--folder", type=Path, default=HERE,
                        help="where the bench_*.py modules are (default: this folder)")
    parser.add_argument("--output", type=Path, help="the results (default: "
                        "benchmarks/results.json for a full run of all, none otherwise)")
    args = parser.parse_args(argv)
    if args.markdown:
        markdown = table(json.loads((args.output or RESULTS).read_text()))
        print(markdown)
        if args.page:
            write_page(markdown)
        return 0
    keys = discover(args.folder)
    if args.only:
        unknown = set(args.only.split(",")) - set(keys)
        if unknown:
            parser.error(f"no benchmark {', '.join(sorted(unknown))}; there are "
                         f"{', '.join(keys)}")
        keys = [k for k in keys if k in args.only.split(",")]
    whole = not args.quick and not args.only
    if args.page and not whole:
        parser.error("--page needs the full run of every benchmark")
    output = args.output or (RESULTS if whole and args.folder == HERE else None)
    sys.path.insert(0, str(args.folder))
    t0 = time.perf_counter()
    out = {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
           "commit": revision(), "quick": args.quick, "machine": machine(), "benchmarks": {}}
    failed = {}
    for key in keys:
        try:
            bench = run_one(key, args.quick)
        except Exception as exc:  # every benchmark runs; the failures are reported at the end
            failed[key] = traceback.format_exc()
            out["benchmarks"][key] = {"error": f"{type(exc).__name__}: {exc}"}
            print(f"## {key}: FAILED ({type(exc).__name__}: {exc})\n", flush=True)
            continue
        out["benchmarks"][key] = bench
        print_result(key, bench)
        print(f"  ({bench['wall_s']:.0f} s)\n", flush=True)
    out["total_s"] = time.perf_counter() - t0
    if output is not None:
        output.write_text(json.dumps(out, indent=1, default=_plain) + "\n")
    print(table(out))
    if args.page and not failed:   # the page shows a whole run's table, none with failures
        write_page(table(out))
    if args.quick:
        print(f"quick run: {out['total_s']:.0f} s of its {QUICK_BUDGET_S:.0f} s budget"
              + ("" if out["total_s"] <= QUICK_BUDGET_S else " (over)"))
    for key, text in failed.items():
        print(f"\nbenchmark {key} failed:\n{text}", file=sys.stderr)
    if failed:
        print(f"\n{len(failed)} of {len(keys)} benchmarks failed: {', '.join(failed)}",
              file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
