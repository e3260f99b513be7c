"""Benchmark: ``wetclutch update`` on a lab of 60 material/fluid pairs, against today's
``wetclutch report --all`` on the same pairs, in one run.

``run(quick)`` (``benchmarks/run_all.py``): 2 materials x 3 fluids (quick: one pair, without
(b)); the row is (a) against (d), seconds per pair. The study of 60 pairs: ``python
benchmarks/bench_update.py [--baseline-pairs N] [--workers 2]``, writes
``benchmarks/bench_update.json``; about 25 minutes on 2 cores, most of it the baseline.

Prepared first, not counted: the inbox of ``datasets/generate.py --benchmark-pairs`` (10
materials x 6 fluids: flooded sweeps at 4, 6 and 8 MPa per pair, a compression test per
material) in a temporary folder, and ``update(store, inbox=...)`` without reports (ingest and
fits). Then, timed:

(a) ``update(store, reports=R, workers=2)``: every report rendered from the up-to-date store;
(b) one more pin-on-disc file (5 MPa) dropped into one pair's folder, then
    ``update(store, inbox=..., reports=R)``: the update's time and that pair's report's seconds
    as ``render`` returns them; every other report must keep its bytes and mtime;
(c) the same update once more (nothing new): its time, and no file in R or the store touched;
(d) the baseline: the code before the update existed (``--before``, default ``3ae2cbc``, in a
    detached ``git worktree``) ingests and calibrates the same files into a store of its own
    (its catalog is schema 1) and runs ``python -m wetclutch report --store S --all --out D``.
    ``--baseline-pairs N`` takes the first N pairs only (the ratio is then per pair).

The previous version runs in processes of its own (the command and the report's kernel), in
the same benchmark run, from a folder laid out as the installed package (``previous.layout``)
put first on ``PYTHONPATH``. Not part of the test run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from previous import layout

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "3ae2cbc"   # the last commit before issue 40 (the update, schema 2)
TARGETS = {"a_all_reports_s_per_pair": 5.0,   # 300 s for the 60 pairs
           "b_one_report_s": 5.0, "c_noop_s": 2.0}
EXTRA_PRESSURE = 5.0e6   # Pa: the file dropped in for (b)

sys.path.insert(0, str(ROOT / "datasets"))

# run with the old code first on PYTHONPATH: ingest the files, fit what the update fits
OLD_PREPARE = r"""
import json, sys, time, warnings
from wetclutch.calibration import (calibrate_friction, calibrate_matrix, calibrate_modulus,
                                   flooded_sweeps, pressure_levels)
from wetclutch.wcdata import Store
warnings.simplefilter("ignore")
store, files = Store(sys.argv[1]), json.loads(open(sys.argv[2]).read())
start = time.perf_counter()
for kind, path, material, fluid in files:
    store.ingest(kind, path, material=material, fluid=fluid)
ingested = time.perf_counter() - start
for material in sorted({m for k, _, m, _ in files if k == "compression"}):
    calibrate_modulus(store, material)
for material, fluid in sorted({(m, f) for k, _, m, f in files if k == "pin_on_disc"}):
    for p in [*pressure_levels(flooded_sweeps(store, material, fluid)), None]:
        calibrate_friction(store, material, fluid, p)
    calibrate_matrix(store, material, fluid)
print(json.dumps({"ingest_s": ingested, "total_s": time.perf_counter() - start}))
"""


def snapshot(*folders: Path, digest: bool = False) -> dict[str, tuple]:
    """Every file below ``folders``: ``(size, mtime_ns[, sha256])`` by path."""
    import hashlib

    out = {}
    for folder in folders:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                st = path.stat()
                entry = (st.st_size, st.st_mtime_ns)
                if digest:
                    entry += (hashlib.sha256(path.read_bytes()).hexdigest(),)
                out[str(path)] = entry
    return out


def changed(before: dict, after: dict) -> list[str]:
    """Paths added, removed or changed between two snapshots."""
    return sorted(p for p in before.keys() | after.keys() if before.get(p) != after.get(p))


def report_seconds(done: list[str]) -> dict[str, float]:
    """``{"MATERIAL/FLUID": seconds}`` from an update summary's ``done`` lines."""
    out = {}
    for line in done:
        m = re.fullmatch(r"report (\S+) \(([\d.]+) s\)", line)
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def notebook_times(path: Path) -> dict[str, float]:
    """Where a report's seconds went, from papermill's cell durations in its notebook: the
    notebook's run, its set-up cell (the imports in a new kernel) and its sections."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    cells = [(c.metadata.get("papermill", {}).get("duration") or 0.0, c) for c in nb.cells]
    return {"notebook_s": float(nb.metadata.get("papermill", {}).get("duration") or 0.0),
            "setup_cell_s": sum(d for d, c in cells if "%matplotlib" in c.source),
            "sections_s": sum(d for d, c in cells
                              if any(t.startswith("section:") for t in c.metadata.get("tags", [])))}


def baseline(tmp: Path, files: list[list[str]], before: str) -> dict:
    """(d): the old code ingests, calibrates and renders ``report --all`` of ``files``."""
    worktree = tmp / "before"
    subprocess.run(["git", "worktree", "add", "--detach", str(worktree), before], cwd=ROOT,
                   check=True, capture_output=True)
    try:
        env = {**os.environ, "PYTHONPATH": str(layout(worktree, tmp / "oldpkg"))}
        check = subprocess.run([sys.executable, "-c", "import wetclutch.wcdata as w; "
                                "print(w.__file__)"], env=env, cwd=tmp, check=True,
                               capture_output=True, text=True).stdout.strip()
        assert check.startswith(str(tmp / "oldpkg")), check
        (tmp / "old_files.json").write_text(json.dumps(files))
        store = tmp / "old_store"
        prepared = subprocess.run([sys.executable, "-c", OLD_PREPARE, str(store),
                                   str(tmp / "old_files.json")], env=env, cwd=tmp, check=True,
                                  capture_output=True, text=True)
        prep = json.loads(prepared.stdout.strip().splitlines()[-1])
        print(f"  baseline store prepared (old code) in {prep['total_s']:.1f} s", flush=True)
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "wetclutch", "report", "--store", str(store),
                        "--all", "--out", str(tmp / "old_reports"), "--quiet"], env=env,
                       cwd=tmp, check=True, stdout=subprocess.DEVNULL)
        seconds = time.perf_counter() - start
        rendered = len(list((tmp / "old_reports").glob("report_*.html")))
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(worktree)], cwd=ROOT,
                       check=False, capture_output=True)
    return {"rev": before, "prepare_s": prep["total_s"], "report_all_s": seconds,
            "pairs": rendered, "s_per_pair": seconds / max(rendered, 1)}


def measure(materials: int, fluids: int, *, workers: int = 2, baseline_pairs: int | None = None,
            before: str = BEFORE, one_file: bool = True) -> dict:
    """(a) to (d) of the module's text on a lab of ``materials`` x ``fluids`` pairs.

    Parameters
    ----------
    materials, fluids : int
        The lab's size.
    workers : int
        The update's workers.
    baseline_pairs : int, optional
        The baseline renders the first so many pairs (default: all).
    before : str
        The baseline's revision.
    one_file : bool
        Also (b), one more file in one pair's folder.

    Returns
    -------
    dict
        Every measurement, the targets and which are met.
    """
    import generate
    from wetclutch.workflows._update import update

    names_m, names_f = generate.benchmark_names(materials, fluids)
    pairs = [f"{m}/{f}" for m in names_m for f in names_f]
    result: dict = {"machine": {"platform": platform.platform(),
                                "processor": platform.processor() or platform.machine(),
                                "cores": len(os.sched_getaffinity(0))},
                    "python": platform.python_version(),
                    "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                             capture_output=True, text=True).stdout.strip(),
                    "materials": materials, "fluids": fluids,
                    "pairs": len(pairs), "workers": workers,
                    "load_average": {"start": os.getloadavg()}}
    with tempfile.TemporaryDirectory(prefix="bench_update.") as tmp:
        tmp = Path(tmp)
        inbox, store, reports = tmp / "inbox", tmp / "store", tmp / "reports"
        generate.benchmark_pairs(inbox, materials, fluids)
        from wetclutch.wcdata._inbox import scan_inbox

        files = [[i.options["kind"], str(i.path), i.options["material"], i.options["fluid"]]
                 for i in scan_inbox(inbox)]
        start = time.perf_counter()
        prep = update(store, inbox=inbox, quiet=True)
        assert not prep.failed and not prep.refused, prep.lines()
        result["prepare"] = {"files": len(files), "update_s": time.perf_counter() - start,
                             "products": len(prep.done)}
        print(f"prepared: {len(files)} files ingested and fitted in "
              f"{result['prepare']['update_s']:.1f} s", flush=True)

        # (a) every report from an up-to-date store
        start = time.perf_counter()
        a = update(store, reports=reports, workers=workers, quiet=True)
        seconds = time.perf_counter() - start
        each = report_seconds(a.done)
        assert not a.failed and len(each) == len(pairs), a.lines()
        result["a_all_reports"] = {
            "seconds": seconds, "s_per_pair": seconds / len(pairs),
            "report_s_median": sorted(each.values())[len(each) // 2],
            "report_s_max": max(each.values()), "target_s": TARGETS[
                "a_all_reports_s_per_pair"] * len(pairs)}
        print(f"(a) {len(pairs)} reports: {seconds:.1f} s ({seconds / len(pairs):.2f} s a pair)",
              flush=True)

        result["load_average"]["after_a"] = os.getloadavg()
        # (d) the baseline, on the same files (before (b) adds one)
        n = baseline_pairs or len(pairs)
        chosen = set(pairs[:n])
        subset = [f for f in files if f"{f[2]}/{f[3]}" in chosen or
                  (f[0] == "compression" and any(p.startswith(f[2] + "/") for p in chosen))]
        print(f"(d) baseline: {n} pairs with the code of {before}...", flush=True)
        old = baseline(tmp, subset, before)
        old["subset"] = n < len(pairs)
        result["d_baseline"] = old
        result["ratio_new_over_old"] = result["a_all_reports"]["s_per_pair"] / old["s_per_pair"]
        print(f"(d) old report --all, {old['pairs']} pairs: {old['report_all_s']:.1f} s "
              f"({old['s_per_pair']:.2f} s a pair); new/old {result['ratio_new_over_old']:.2f}",
              flush=True)

        result["load_average"]["after_d"] = os.getloadavg()
        if one_file:
            # (b) one new file in one pair's folder
            material, fluid = names_m[0], names_f[1 % len(names_f)]
            pair = f"{material}/{fluid}"
            stem = f"report_{material}_{fluid}."
            # the pair's own files (its page, notebook, sidecar, workbook and tables folder) and
            # the comparison page's (index.html, .csv, .xlsx, comparison.json) are redone
            def redone(path: str) -> bool:
                rel = Path(path).relative_to(reports)
                return rel.parts[0].startswith((stem, "index.", "comparison.json", "."))
            before = {p: v for p, v in snapshot(reports, digest=True).items() if not redone(p)}
            generate.write_benchmark_sweep(inbox / material / fluid / "pin_on_disc", material,
                                           fluid, EXTRA_PRESSURE)
            start = time.perf_counter()
            b = update(store, inbox=inbox, reports=reports, workers=workers, quiet=True)
            seconds = time.perf_counter() - start
            after = {p: v for p, v in snapshot(reports, digest=True).items() if p in before}
            made = [line.split(" (")[0] for line in b.done]
            expected = [f"friction {pair}", f"matrix {pair}", f"simulations {pair}",
                        f"report {pair}", "comparison page"]
            result["b_one_pair"] = {
                "pair": pair, "update_s": seconds, "report_s": report_seconds(b.done).get(pair),
                "made": made, "only_that_pair": made == expected and len(b.ingested) == 1,
                "other_reports_kept": changed(before, after) == [] and len(after) == len(before),
                "other_report_files": len(before), "target_report_s": TARGETS["b_one_report_s"],
                "report_breakdown": notebook_times(reports / f"{stem}ipynb")}
            print(f"(b) one new file: update {seconds:.1f} s, report {pair} "
                  f"{result['b_one_pair']['report_s']} s; made {made}", flush=True)

        result["load_average"]["after_b"] = os.getloadavg()
        # (c) nothing new
        before = snapshot(reports, store)
        start = time.perf_counter()
        c = update(store, inbox=inbox, reports=reports, workers=workers, quiet=True)
        seconds = time.perf_counter() - start
        touched = changed(before, snapshot(reports, store))
        result["c_noop"] = {"seconds": seconds, "planned": len(c.planned), "made": len(c.done),
                            "files_touched": [str(Path(p).relative_to(tmp)) for p in touched],
                            "target_s": TARGETS["c_noop_s"]}
        print(f"(c) no-op update: {seconds:.2f} s, {len(touched)} files touched", flush=True)

    a, c = result["a_all_reports"], result["c_noop"]
    result["pass"] = {
        "a_all_reports": a["seconds"] <= a["target_s"],
        "c_noop": c["seconds"] < c["target_s"] and not c["files_touched"] and not c["made"]}
    if one_file:
        b = result["b_one_pair"]
        result["pass"]["b_one_report"] = (b["report_s"] is not None and b["report_s"]
                                          <= b["target_report_s"] and b["only_that_pair"]
                                          and b["other_reports_kept"])
    result["targets"] = {"a_all_reports_s": a["target_s"], "b_one_report_s": TARGETS[
        "b_one_report_s"], "c_noop_s": TARGETS["c_noop_s"]}
    print(json.dumps(result["pass"]))
    return result


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract): (a) against (d), per pair.

    Parameters
    ----------
    quick : bool
        One pair, without (b); else 2 materials x 3 fluids with (b).

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    r = measure(1, 1, one_file=False) if quick else measure(2, 3)
    a, d = r["a_all_reports"], r["d_baseline"]
    extra = {"c_noop": {"label": "ours only: the update with nothing new (target 2 s)",
                        "time_s": r["c_noop"]["seconds"],
                        "files_touched": len(r["c_noop"]["files_touched"])}}
    if "b_one_pair" in r:
        extra["b_one_pair"] = {"label": "ours only: one more file in one pair's folder",
                               "time_s": r["b_one_pair"]["update_s"],
                               "report_s": r["b_one_pair"]["report_s"],
                               "only_that_pair": r["b_one_pair"]["only_that_pair"]}
    return {"title": "Update of a lab's reports", "peer_short": f"previous version ({BEFORE})",
            "peer": f"report --all of the code at {BEFORE} (before the update), on a store it "
                    "ingested and fitted itself, in a process of its own",
            "criterion": "every pair's report rendered by both; seconds per pair compared",
            "rows": [{"name": f"every report of a lab of {r['pairs']}, per pair",
                      "ours_s": a["s_per_pair"], "peer_s": d["s_per_pair"],
                      "ratio": d["s_per_pair"] / a["s_per_pair"],
                      "ours_setting": f"update(store, reports=R, workers={r['workers']})",
                      "peer_setting": "report --all",
                      "accuracy": f"reports {r['pairs']} / {d['pairs']}", "pass": r["pass"],
                      "met": d["pairs"] == r["pairs"]}],   # ours asserts all of its own
            "extra": extra}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--materials", type=int)
    parser.add_argument("--fluids", type=int)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--baseline-pairs", type=int, metavar="N",
                        help="the baseline renders the first N pairs only (default: all)")
    parser.add_argument("--before", default=BEFORE, help="the baseline's revision")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "bench_update.json")
    args = parser.parse_args()
    import generate

    result = measure(args.materials or generate.BENCHMARK["materials"],
                     args.fluids or generate.BENCHMARK["fluids"], workers=args.workers,
                     baseline_pairs=args.baseline_pairs, before=args.before)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
