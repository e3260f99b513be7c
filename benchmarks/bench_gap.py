"""Benchmark: the gap workflow's time against the previous version's on the same traces, and (the
study, from the command line) what it identifies, what it claims on null data, how far it closes
the gap and how well its bands cover.

``run(quick)`` (``benchmarks/run_all.py``): ``close`` on four traces with a friction drift
hidden (0.3, seed 0), the whole library as candidates (quick: two traces with
load_dependent_friction hidden, n = 0.15, and two candidates),
today's against the previous version's (``previous.PREVIOUS``, taken from git by ``previous``
and imported beside today's in this process), alternately, on the same traces; equal accuracy:
the same effects added and discovered, the final gaps compared. One call each.

The study: ``python benchmarks/bench_gap.py [--seeds N] [--library-seeds N] [--null N]
[--sector]`` (defaults 2, 1, 20; ``--sector`` adds the out-of-library effects at their middle
size on traces made by the sector model, one seed; about 30 minutes). Writes
``benchmarks/bench_gap.json``.

Traces (datasets/hidden.py): Case 1 and Case 2 at several forces and start temperatures and a
dwell with cool-down, by the axisymmetric rig model (a consistency check: our generator), or
with ``--sector`` by the sector model with grooves (the workflow still simulates with the
axisymmetric model). Hidden in them, at three sizes each and several seeds:

* every library effect (the workflow's baseline lacks it; axisymmetric traces): scored when its
  contribution is at least 3x the floor (must be added first) or below 1x (must not be added);
* the five out-of-library effects of datasets/hidden.py (candidates: the library only; on
  axisymmetric and, with ``--sector``, sector-model traces): scored when at least 5x the
  floor (the first thing added must be a discrepancy term of the right channel, its driver
  the right one or an "A|B" naming it);
* nothing (null data, ``--null`` seeds): nothing may be added or discovered.

The floor is the gap formula on the generator's known noise. Bands: the share of held-out
samples (other duties, other seeds) inside the nominal 95 % band, pooled.
"""

import argparse
import importlib
import json
import re
import sys
import time
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from previous import PREVIOUS, previous
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))
import hidden  # noqa: E402

import generate  # noqa: E402
from wetclutch.simulate import (  # noqa: E402
    case1,
    case2,
    for_trace,
    preset,  # noqa: E402
)
from wetclutch.simulate.thermal import simulate_axisym as simulate  # noqa: E402
from wetclutch.simulate.thermal.effects import BUILTIN  # noqa: E402
from wetclutch.workflows.gap import close, effects_of, predictive_band, prepare  # noqa: E402  # noqa: E402

LIBRARY = [e.name for e in BUILTIN]
QUICK_CANDIDATES = ["load_dependent_friction", "hydrodynamic_torque"]
RIG = preset("rig").effects
LAG = generate.RIG["thermocouple_lag"]
BASELINE = {**RIG, "thermocouple_lag": {"tau": LAG}}
P_REF = 15000.0 / preset("rig").net_area
IN_LIBRARY = {  # effect -> its hidden parameters at three sizes
    "axial_heat_loss": [{"alpha_z": a} for a in (500.0, 1250.0, 2500.0)],
    "interface_cooling_flow": [{"e": e} for e in (0.1, 0.25, 0.5)],
    "sump_heating": [{"V_sump": v} for v in (4e-4, 2e-4, 1e-4)],
    "temperature_dependent_friction": [{}],
    "load_dependent_friction": [{"n": n, "p_ref": P_REF} for n in (0.03, 0.08, 0.15)],
    "hydrodynamic_torque": [{"h_film": h} for h in (1e-5, 3e-6, 1e-6)],
    "thermocouple_lag": [{"tau": t} for t in (0.5, 1.0, 2.0)],
}
OUT_OF_LIBRARY = {  # scenario -> ((size, noise) at three sizes)
    "friction_drift": [(0.15, 1.0), (0.3, 1.0), (0.45, 1.0)],
    "coning": [(0.8, 1.0), (1.6, 1.0), (2.4, 1.0)],
    "oil_cooling": [(2000.0, 1.0), (4000.0, 1.0), (6000.0, 1.0)],
    "windage": [(2500.0, 1.0), (5000.0, 1.0), (7500.0, 1.0)],
    "deep_thermocouple": [(0.8e-3, 0.25), (1.1e-3, 0.25), (1.4e-3, 0.25)],
}
HELD_OUT = (case1(15000, 80), case2(10300, 80))


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def floor_of(traces, noise):
    sT = np.hypot(generate.RIG["temperature_noise"],
                  generate.RIG["temperature_resolution"] / np.sqrt(12))
    return float(np.sqrt(np.mean([((noise * generate.RIG["torque_noise"] / t.ptp_torque) ** 2
                                   + (noise * sT / t.ptp_temperature) ** 2) / 2
                                  for t in prepare(traces)])))


def coverage(report, traces):
    """Per level of the band's calibration: held-out samples inside and in all."""
    levels = [c["nominal"] for c in report["band"]["calibration"]]
    counts = {lv: np.zeros(2, int) for lv in levels}
    for ds in traces:
        tr = prepare([ds])[0]
        cfg = for_trace(preset("rig"), ds).with_effects(effects_of(report))
        edges = predictive_band(cfg, tr.duty, mu, report, samples=8, levels=tuple(levels))
        t = simulate(cfg, tr.duty, mu).time
        for lv in levels:
            for q, measured in (("torque", tr.torque), ("temperature", tr.temperature)):
                lo = np.interp(tr.time, t, edges[lv][f"{q}_band_low"])
                hi = np.interp(tr.time, t, edges[lv][f"{q}_band_high"])
                counts[lv] += (int(np.sum((measured >= lo) & (measured <= hi))), measured.size)
    return counts


def one(truth, baseline, scenario, size, noise, seed, model, candidates=None):
    """Run the workflow on one trace set; returns the report, the floor and the time."""
    if scenario is None and truth is not None:   # an in-library effect hidden
        traces = hidden.traces(None, 0.0, seed, truth, model=model)
    else:
        traces = hidden.traces(scenario, size, seed, RIG, noise=noise, model=model)
    t0 = time.perf_counter()
    report = close(preset("rig"), traces, mu, baseline=baseline,
                           candidates=candidates, progress=lambda _: None)
    return report, floor_of(traces, noise), time.perf_counter() - t0


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract; the module's text).

    Parameters
    ----------
    quick : bool
        Two traces with load_dependent_friction hidden, two candidates; else four with
        a friction drift hidden and the library's effects that the previous version has
        too.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    n = 2 if quick else 4   # the workflow holds one trace out: two at least
    candidates = QUICK_CANDIDATES if quick else LIBRARY
    if quick:   # an effect of the library hidden: found without a discrepancy term's search
        hid = "load_dependent_friction (n = 0.15)"
        traces = hidden.traces(None, 0.0, 0, {**BASELINE, "load_dependent_friction": {
            "n": 0.15, "p_ref": P_REF}}, duty_set=hidden.duties()[:n])
    else:
        hid = "friction drift (0.3)"
        traces = hidden.traces("friction_drift", 0.3, 0, RIG, duty_set=hidden.duties()[:n])

    def ours():
        return close(preset("rig"), traces, mu, baseline=BASELINE, candidates=candidates,
                     progress=lambda _: None)
    with previous(PREVIOUS) as old:
        old_close = old.get("wetclutch.workflows.gap.close")
        old_preset = old.get("wetclutch.simulate.preset")
        # equal work: the candidates both versions have (an effect added since is not tried)
        with old.active():
            known = importlib.import_module("wetclutch.simulate.thermal.effects").EFFECTS
            candidates = [c for c in candidates if c in known]

        def peer():
            with old.active():
                return old_close(old_preset("rig"), traces, mu, baseline=BASELINE,
                                 candidates=candidates, progress=lambda _: None)
        t_ours, mine = best_of(ours, 1)
        t_peer, theirs = best_of(peer, 1)
    same = (mine["added"] == theirs["added"]
            and [(d["channel"], d["driver"]) for d in mine["discovered"]]
            == [(d["channel"], d["driver"]) for d in theirs["discovered"]])
    return {"title": "Gap workflow (close)", "peer_short": f"previous version ({PREVIOUS})",
            "peer": f"the package at {PREVIOUS}, imported beside today's, the same traces",
            "criterion": "the same effects added and discovered; final gaps compared",
            "rows": [{"name": f"close on {n} traces, {hid} hidden, "
                              f"{len(candidates)} candidates", "ours_s": t_ours, "peer_s": t_peer,
                      "ratio": t_peer / t_ours,
                      "ours_setting": "the workflow's defaults (each evaluation's traces on "
                                      "the cores available)",
                      "peer_setting": "its defaults (one process)",
                      "accuracy": f"{'same' if same else 'DIFFERENT'} effects; final gap "
                                  f"{mine['gap_final']:.4g} / {theirs['gap_final']:.4g}",
                      "same_effects": same, "met": same}],
            "extra": {}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2, help="seeds of the out-of-library runs")
    ap.add_argument("--library-seeds", type=int, default=1, help="seeds of the library runs")
    ap.add_argument("--null", type=int, default=20)
    ap.add_argument("--sector", action="store_true", help="also sector-model traces")
    args = ap.parse_args()
    rows, band = [], {}

    def pool(counts):
        for lv, c in counts.items():
            band[lv] = band.get(lv, np.zeros(2, int)) + c
    models = ["axisym"] + (["sector3d"] if args.sector else [])

    def record(kind, name, size, seed, model, report, floor, dt):
        first = report["discovered"][0] if report["discovered"] else None
        row = {"kind": kind, "hidden": name, "size": size, "seed": seed, "model": model,
               "contribution": float(np.sqrt(max(report["gap_initial"] ** 2 - floor**2, 0))
                                     / floor),
               "added": report["added"], "discovered": [(d["channel"], d["driver"])
                                                        for d in report["discovered"]],
               "ambiguous_channel": first.get("ambiguous_channel") if first else None,
               "gap_final_over_floor": report["gap_final"] / floor, "seconds": dt,
               "band_coverage_folds": report["band_coverage"]}
        if kind == "in_library":
            row["scored"] = row["contribution"] >= 3 or row["contribution"] < 1
            row["right"] = (report["added"][:1] == [name] and not (
                report["discovered"] and not report["added"])) if row["contribution"] >= 3 \
                else name not in report["added"]
        elif kind == "out_of_library":
            row["scored"] = row["contribution"] >= 5
            named = bool(not report["added"] and first
                         and hidden.DRIVER[name] in re.split(r"[|+]", first["driver"]))
            row["right"] = named and first["channel"] == hidden.CHANNEL[name]
            # an honest ambiguity: the right channel named as the one it cannot be told from
            row["honest"] = row["right"] or (named and first.get("ambiguous_channel")
                                             == hidden.CHANNEL[name])
        else:
            row["scored"] = True
            row["right"] = not report["added"] and not report["discovered"]
        rows.append(row)
        print(f"{kind:15s} {name:30s} size {size!s:>10} seed {seed} {model}: "
              f"{row['contribution']:5.1f}x, added {row['added']}, discovered "
              f"{row['discovered']}, gap {row['gap_final_over_floor']:.2f}x floor, "
              f"{('ok' if row['right'] else 'WRONG') if row['scored'] else 'not scored'}"
              f", {dt:.0f} s", flush=True)

    for model in models:
        # on sector-model traces the axisymmetric baseline already misses the grooves: only
        # the out-of-library effects are scored there, the library's need the model that made
        # the traces
        for name, sizes in IN_LIBRARY.items() if model == "axisym" else ():
            for params in sizes:
                for seed in range(args.library_seeds):
                    base = {k: v for k, v in BASELINE.items() if k != name}
                    truth = {**{k: v for k, v in RIG.items() if k != name}, name: params}
                    if name == "thermocouple_lag":   # the lag hidden: the traces carry it
                        truth = {**truth, "thermocouple_lag": params}
                    report, floor, dt = one(truth, base, None, 0, 1.0, seed, model)
                    record("in_library", name, params, seed, model, report, floor, dt)
        for name, sizes in OUT_OF_LIBRARY.items():
            for size, noise in sizes if model == "axisym" else sizes[1:2]:
                for seed in range(args.seeds if model == "axisym" else 1):
                    report, floor, dt = one(None, BASELINE, name, size, noise, seed, model,
                                            LIBRARY)
                    record("out_of_library", name, size, seed, model, report, floor, dt)
                    if model == "axisym":
                        pool(coverage(report, hidden.traces(
                            name, size, 100 + seed, RIG, duty_set=HELD_OUT, noise=noise)))
    for seed in range(args.null):
        report, floor, dt = one(None, BASELINE, None, 0.0, 1.0, seed, "axisym", LIBRARY)
        record("null", "nothing", 0, seed, "axisym", report, floor, dt)
        pool(coverage(report, hidden.traces(None, 0.0, 200 + seed, RIG, duty_set=HELD_OUT)))
    summary = {}
    for kind in ("in_library", "out_of_library", "null"):
        for model in models:
            scored = [r for r in rows if r["kind"] == kind and r["model"] == model
                      and r["scored"]]
            if scored:
                summary[f"{kind}/{model}"] = {
                    "right": sum(r["right"] for r in scored), "scored": len(scored),
                    **({"honest": sum(r["honest"] for r in scored)}
                       if kind == "out_of_library" else {}),
                    "gap_final_over_floor_median": float(np.median(
                        [r["gap_final_over_floor"] for r in scored]))}
    summary["band_coverage_held_out"] = {str(lv): c[0] / c[1] for lv, c in sorted(band.items())}
    summary["band_samples_held_out"] = int(band[0.95][1])
    for key, value in summary.items():
        print(f"{key}: {value}")
    (ROOT / "benchmarks" / "bench_gap.json").write_text(json.dumps(
        {"summary": summary, "rows": rows}, indent=1, default=str))


if __name__ == "__main__":
    main()
