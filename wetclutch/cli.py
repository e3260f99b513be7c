"""The ``wetclutch`` command line: a thin layer over wcdata, calibration and simulate.

Exit codes: 0 success, 2 bad input (one line per problem on stderr, naming the file), 1 a bug.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
import warnings
from pathlib import Path

import numpy as np

from wcdata import InputError, ValidationError, __version__, read
from wcdata.readers import formats
from wcdata.schema import KINDS
from wcdata.store import Store, write_netcdf_atomic
from wcdata.units import convert, split_quantity

from .progress import progress

EXIT_BAD_INPUT = 2
EXIT_BUG = 1


def _pairs(items: list[str] | None, flag: str) -> dict[str, str]:
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise InputError(f"{flag} expects key=value, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def _add_read_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("kind", choices=sorted(KINDS), help="dataset kind")
    p.add_argument("paths", nargs="+", metavar="PATH", help="lab file(s)")
    p.add_argument("--format", dest="fmt", help=f"reader format (default: from the suffix; "
                   f"one of {', '.join(formats())})")
    p.add_argument("--attr", action="append", metavar="KEY=VALUE",
                   help="attribute the file lacks, e.g. pin_diameter=3mm (repeatable)")
    p.add_argument("--map", action="append", metavar="CANONICAL=COLUMN",
                   help="use COLUMN of the file as the canonical variable (repeatable)")


def summary(ds) -> str:
    """One line describing a canonical dataset: sizes and the range of each schema variable."""
    kind = KINDS[ds.attrs["kind"]]
    sizes = ", ".join(f"{n} {d}" for d, n in ds.sizes.items())
    if "run" in ds.coords:
        sizes += f" in {np.unique(ds['run'].values).size} runs"
    ranges = []
    for spec in kind.variables:
        if spec.name in ds.data_vars and spec.name not in ("x", "y"):
            v = np.asarray(ds[spec.name].values, dtype=float)
            if np.isfinite(v).any():
                ranges.append(f"{spec.name} {np.nanmin(v):.4g}..{np.nanmax(v):.4g} "
                              f"{spec.units}")
    return f"{kind.name} ok: {sizes}; " + "; ".join(ranges)


def cmd_validate(args) -> int:
    attrs, mapping = _pairs(args.attr, "--attr"), _pairs(args.map, "--map")
    failed = False
    for path in args.paths:
        try:
            ds = read(args.kind, path, fmt=args.fmt, attrs=attrs, mapping=mapping)
        except ValidationError as err:
            failed = True
            for line in err.lines():
                print(line, file=sys.stderr)
            continue
        except InputError as err:
            failed = True
            print(err.in_file(path), file=sys.stderr)
            continue
        print(f"{path}: {summary(ds)}")
    return EXIT_BAD_INPUT if failed else 0


def cmd_ingest(args) -> int:
    attrs, mapping = _pairs(args.attr, "--attr"), _pairs(args.map, "--map")
    store = Store(args.store)
    failed = False
    for path in progress(args.paths, "ingest", quiet=args.quiet):
        try:
            result = store.ingest(args.kind, path, material=args.material, fluid=args.fluid,
                                  fmt=args.fmt, attrs=attrs, mapping=mapping)
        except ValidationError as err:
            failed = True
            for line in err.lines():
                print(line, file=sys.stderr)
            continue
        except InputError as err:
            failed = True
            print(err.in_file(path), file=sys.stderr)
            continue
        note = "already in the store, unchanged" if result.status == "unchanged" else "ingested"
        print(f"{path}: {note} as {result.record.id}")
    return EXIT_BAD_INPUT if failed else 0


def _print_catalog(records, as_json: bool) -> None:
    if as_json:
        print(json.dumps([r.to_json() for r in records], indent=2))
        return
    if not records:
        print("(no datasets)")
        return
    width = max(len(r.id) for r in records)
    print(f"{'id':<{width}}  {'kind':<13} {'material':<14} {'fluid':<10} source")
    for r in records:
        source = Path(r.source_file).name if r.source_file else "(derived)"
        print(f"{r.id:<{width}}  {r.kind:<13} {r.material:<14} {r.fluid:<10} {source}")
    counts: dict[str, int] = {}
    for r in records:
        counts[r.kind] = counts.get(r.kind, 0) + 1
    print(f"{len(records)} datasets: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))


def cmd_catalog(args) -> int:
    records = Store(args.store).records(kind=args.kind, material=args.material, fluid=args.fluid)
    _print_catalog(records, args.json)
    return 0


def _quantity(text: str | None, option: str, unit: str, what: str) -> float | None:
    """A number in ``unit``, or with its own unit converted (``4MPa``, ``2um``)."""
    if text is None:
        return None
    parsed = split_quantity(text)
    if parsed is None:
        raise InputError(f"{option}: {text!r} is not {what}")
    value, given = parsed
    try:
        return float(convert(value, given, unit)) if given else value
    except InputError as err:
        raise InputError(f"{option}: {err}") from None


def _pressure(text: str | None, option: str = "--pressure") -> float | None:
    return _quantity(text, option, "Pa", "a pressure (e.g. 4e6 or 4MPa)")


def _length(text: str | None, option: str) -> float | None:
    return _quantity(text, option, "m", "a length (e.g. 2e-6 or 2um)")


def _ticker(label: str, quiet: bool, total: int = 100):
    """A ``callback(fraction)`` drawing a ``total``-step progress bar; ``callback.finish()``
    completes it."""
    ticks = iter(progress(range(total), label, quiet=quiet, total=total))
    done = 0

    def advance(fraction: float) -> None:
        nonlocal done
        while done < int(total * fraction):
            next(ticks, None)
            done += 1

    def finish() -> None:
        for _ in ticks:
            pass
    advance.finish = finish
    return advance


def _write_out(ds, out: str | None) -> None:
    if out:
        write_netcdf_atomic(ds, out)
        print(f"wrote {out}")


def cmd_calibrate(args) -> int:
    from calibration import run

    store = Store(args.store)
    if args.what == "friction":
        done = run.calibrate_friction(store, args.material, args.fluid,
                                      None if args.pooled else _pressure(args.pressure))
    elif args.what == "cooling-flow":
        if not args.friction:
            raise InputError("calibrate cooling-flow needs --friction FITTED.nc")
        import xarray as xr

        friction = xr.load_dataset(args.friction)
        done = run.calibrate_cooling_flow(store, args.material, args.fluid, friction,
                                          args.preset)
    elif args.what == "flow-factors":
        if not args.modulus:
            raise InputError("calibrate flow-factors needs --modulus PA (the contact modulus "
                             "E*, or with --poisson the lining's Young's modulus)")
        modulus, hardness = _contact_moduli(args)
        h_min = _length(args.h_min, "--h-min") if args.h_min else None
        tick = _ticker("flow factors", args.quiet)
        done = run.calibrate_flow_factors(store, args.material, args.fluid, modulus,
                                          hardness=hardness, h_min=h_min, progress=tick)
        tick.finish()
    elif args.what == "matrix":
        done = run.calibrate_matrix(store, args.material, args.fluid,
                                    c4_slope_high=args.c4_slope_high,
                                    c4_slope_low=args.c4_slope_low)
    else:  # material-level: the fluid names the pair the user works on, not the data
        done = getattr(run, f"calibrate_{args.what}")(store, args.material)
    print(done.summary)
    _write_out(done.dataset, args.out)
    return 0


def _fitted(path: str, kind: str, option: str):
    """The fitted dataset of ``kind`` at ``path`` (exit 2 naming the file otherwise)."""
    import xarray as xr

    try:
        ds = xr.load_dataset(path)
    except (OSError, ValueError) as err:
        raise InputError(f"{option}: cannot read the dataset ({err})", file=path) from None
    if ds.attrs.get("kind") != kind:
        raise InputError(f"{option}: not a {kind} dataset (kind {ds.attrs.get('kind')!r})",
                         file=path)
    return ds


def cmd_simulate(args) -> int:
    import xarray as xr

    from simulate import config as clutch
    from simulate.duty import CASES, for_trace, from_trace
    from simulate.effects import parse_effects
    from simulate.friction_eval import FrictionRangeWarning
    from simulate.run import run
    from wcdata.readers.assemble import sha256_of

    from .duty_file import read_duty

    cfg = clutch.load(args.preset) if args.preset.endswith(".toml") else clutch.preset(args.preset)
    if args.effects is not None:
        cfg = cfg.with_effects(parse_effects(args.effects))
    try:
        friction = xr.load_dataset(args.friction)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read the friction dataset ({err})", file=args.friction
                         ) from None
    if friction.attrs.get("kind") not in ("friction_surface", "friction_matrix"):
        raise InputError(f"not a fitted friction dataset (kind "
                         f"{friction.attrs.get('kind')!r})", file=args.friction)
    friction.attrs["sha256"] = sha256_of(args.friction)
    measured = None
    if args.trace:
        if not args.store:
            raise InputError("--trace needs --store")
        measured = Store(args.store).open(args.trace)
        duty = from_trace(measured, args.force, args.start_temperature)
        cfg = for_trace(cfg, measured)
    elif args.duty in CASES:
        if args.force is None or args.start_temperature is None:
            raise InputError(f"--duty {args.duty} needs --force and --start-temperature")
        duty = CASES[args.duty](args.force, args.start_temperature)
    elif args.duty:
        duty = read_duty(args.duty, args.force, args.start_temperature)
    else:
        raise InputError("give --duty case1|case2|FILE or --store DIR --trace ID")
    flow_factors = None
    if args.flow_factors:
        flow_factors = _fitted(args.flow_factors, "flow_factors", "--flow-factors")
        if "hydrodynamic_torque" not in cfg.effects:
            cfg = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
    fields = tuple(float(x) for x in args.fields.split(",")) if args.fields else ()
    advance = _ticker("simulate", args.quiet)
    with warnings.catch_warnings():  # range warnings are summarised below, once each
        warnings.simplefilter("ignore", FrictionRangeWarning)
        ds = run(cfg, duty, friction, field_times=fields, progress=advance,
                 band_samples=args.band, flow_factors=flow_factors, model=args.model)
    advance.finish()
    write_netcdf_atomic(ds, args.out)
    for w in json.loads(ds.attrs["warnings"]):
        print(f"warning: {w}", file=sys.stderr)
    print(f"{args.out}: {ds.attrs['preset']} {duty.name}, {ds.attrs['steps']} steps of "
          f"{ds.attrs['time_step']:.3g} s; final torque {float(ds['torque'][-1]):.1f} N m, "
          f"temperature {float(ds['temperature'][-1]):.1f} degC (interface max "
          f"{float(ds['interface_temperature_max'].max()):.1f} degC); energy generated "
          f"{float(ds['energy_generated'][-1]):.0f} J")
    if "pad_temperature_max" in ds:
        print(f"sector model: pads up to {float(ds['pad_temperature_max'].max()):.1f} degC, "
              f"groove oil {float(ds['groove_temperature_mean'][-1]):.1f} degC and core "
              f"{float(ds['core_temperature_mean'][-1]):.1f} degC at the end")
    if args.band:
        width = float((ds["temperature_band_high"] - ds["temperature_band_low"]).max())
        print(f"friction-uncertainty band ({args.band} samples): temperature up to "
              f"{width:.2f} K wide, torque up to "
              f"{float((ds['torque_band_high'] - ds['torque_band_low']).max()):.2f} N m wide")
    if args.plot:
        from simulate.plots import plot_result

        print(f"wrote {plot_result(ds, args.plot, measured)}")
    return 0


def cmd_gap(args) -> int:
    import xarray as xr

    from calibration.gap import close_the_gap, plot_gap, report_json
    from simulate import config as clutch
    from simulate.effects import get, parse_effects
    from simulate.friction_eval import Friction

    if args.trace and not args.store:
        raise InputError("--trace needs --store")
    if args.store and not args.trace:
        raise InputError("--store needs one or more --trace ID")
    traces = ([Store(args.store).open(t) for t in args.trace] if args.trace
              else [read("rig_trace", path) for path in args.measured])
    if not traces:
        raise InputError("give MEASURED.nc files or --store DIR --trace ID ...")
    for ds, name in zip(traces, args.trace or args.measured, strict=True):
        t = ds["time"].values
        if t.size < 10 or t[-1] - t[0] <= 0:
            raise InputError("no time overlap to compare over (fewer than 10 samples)",
                             file=str(name))
    cfg = clutch.preset(args.preset)
    baseline = parse_effects(args.effects) if args.effects is not None else None
    candidates = None
    if args.candidates:
        candidates = [c.strip() for c in args.candidates.split(",") if c.strip()]
        for c in candidates:
            get(c)
    try:
        friction = xr.load_dataset(args.friction)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read the friction dataset ({err})", file=args.friction
                         ) from None
    report = close_the_gap(cfg, traces, Friction(friction), baseline=baseline,
                           candidates=candidates, model=args.model,
                           progress=(lambda _: None) if args.quiet else print)
    Path(args.json).write_text(json.dumps(report_json(report), indent=2))
    print(f"gap {report['gap_initial']:.4f} -> {report['gap_final']:.4f} (noise floor "
          f"{report['noise_floor']:.4f}); added: {', '.join(report['added']) or 'nothing'}; "
          f"not identifiable: {', '.join(report['not_identifiable']) or 'none'}; "
          f"{'UNEXPLAINED' if report['unexplained'] else 'explained'}; wrote {args.json}")
    if args.plot:
        plot_gap(report, args.plot)
        print(f"wrote {args.plot}")
    return 0


def cmd_report(args) -> int:
    from .reports import ReportError, render, render_all

    try:
        if args.all:
            render_all(args.store, args.out, progress=(lambda _: None) if args.quiet else print)
        else:
            if not (args.material and args.fluid):
                raise InputError("give --material and --fluid, or --all")
            r = render(args.store, args.material, args.fluid, args.out)
            print(f"report {args.material}/{args.fluid}: {r['html']} ({r['seconds']:.1f} s)")
    except ReportError as err:
        print(f"wetclutch report: {err}", file=sys.stderr)
        return EXIT_BUG
    return 0


def cmd_screen(args) -> int:
    from simulate.screen import load_screen, ranking, run_screen

    screen = load_screen(args.config)
    total = len(screen.combinations())
    tick = _ticker("screen", args.quiet, total)
    ds = run_screen(screen, args.out, scheduler=args.scheduler, workers=args.workers,
                    progress=lambda done, n: tick(done / n))
    tick.finish()
    failed = int((ds["error"] != "").sum())
    print(f"{args.out}: {total} combinations ({failed} failed)")
    print(ranking_table(ranking(ds)[: args.top]))
    return 0


def ranking_table(rows: list[dict]) -> str:
    head = (f"{'rank':>4}  {'pair':<24} {'r_out [mm]':>10} {'net':>5} {'ifaces':>6} "
            f"{'peak T [degC]':>13} {'fade [%]':>8}  verdict")
    lines = [head]
    for k, r in enumerate(rows, 1):
        verdict = "FAILED" if r["failed"] else ("within limits" if r["within_limits"]
                                                else "outside limits")
        lines.append(f"{k:>4}  {r['pair']:<24} {r['r_out'] * 1e3:>10.1f} "
                     f"{r['net_fraction']:>5.2f} {r['interfaces']:>6d} "
                     f"{r['peak_interface_temperature']:>13.1f} {r['torque_fade']:>8.1f}  "
                     f"{verdict}")
    return "\n".join(lines)


def _contact_moduli(args) -> tuple[float, float | None]:
    """E* from --modulus (with --poisson: the lining's E against a rigid flat) and the
    plasticity pressure from --hardness."""
    modulus = _pressure(args.modulus, "--modulus")
    if not modulus > 0:
        raise InputError(f"--modulus {modulus:g} Pa must be positive")
    if args.poisson is not None:
        if not 0 <= args.poisson < 0.5:
            raise InputError(f"--poisson {args.poisson} is outside 0..0.5")
        modulus = modulus / (1 - args.poisson**2)
    hardness = _pressure(args.hardness, "--hardness") if args.hardness else None
    if hardness is not None and not hardness > 0:
        raise InputError(f"--hardness {hardness:g} Pa must be positive")
    return modulus, hardness


def cmd_contact(args) -> int:
    import xarray as xr

    from simulate.contact import contact_dataset

    try:
        topo = xr.load_dataset(args.topography)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read the topography ({err})", file=args.topography) from None
    if topo.attrs.get("kind") != "topography" or "height" not in topo:
        raise InputError("not a topography dataset (ingest the instrument file first)",
                         file=args.topography)
    pressures = [_pressure(p) for p in args.pressure.split(",")]
    modulus, hardness = _contact_moduli(args)
    for p in pressures:
        if not p > 0 or (hardness and p >= hardness):
            raise InputError(f"--pressure {p:g} Pa must be positive and below --hardness")
    ds = contact_dataset(topo, pressures, modulus, hardness=hardness)
    out = {"contact_area_fraction": float(ds["contact_area_fraction"][0]),
           "mean_separation": float(ds["mean_separation"][0]),
           "max_pressure": float(ds["max_pressure"][0]),
           "iterations": int(ds["iterations"][0]),
           "contact_modulus": modulus,
           "by_pressure": [{"nominal_pressure": float(p), "contact_area_fraction": float(a),
                            "mean_separation": float(h), "max_pressure": float(m)}
                           for p, a, h, m in zip(pressures, ds["contact_area_fraction"].values,
                                                 ds["mean_separation"].values,
                                                 ds["max_pressure"].values, strict=True)]}
    Path(args.json).write_text(json.dumps(out, indent=2))
    if args.out:
        write_netcdf_atomic(ds, args.out)
    for row in out["by_pressure"]:
        print(f"{row['nominal_pressure'] / 1e6:.3g} MPa: contact area "
              f"{100 * row['contact_area_fraction']:.2f} %, mean separation "
              f"{row['mean_separation'] * 1e6:.2f} um, max pressure "
              f"{row['max_pressure'] / 1e6:.0f} MPa")
    print(f"wrote {args.json}" + (f" and {args.out}" if args.out else ""))
    return 0


def cmd_effects(args) -> int:
    from simulate.effects import describe

    effects = describe()
    if args.json:
        print(json.dumps(effects, indent=2))
        return 0
    for e in effects:
        if "broken" in e:
            print(f"{e['name']}  BROKEN ({e['target']}, from {e['source']}): {e['broken']}")
            continue
        print(f"{e['name']}  [{', '.join(e['models'])}; {e['source']}]\n    {e['meaning']}")
        for p in e["params"]:
            default = "resolved per run" if p["default"] is None else f"{p['default']:g}"
            print(f"    {p['name']} = {default} {p['units']} ({p['lower']:g}..{p['upper']:g})"
                  f"  {p['description']}")
    return 0


def cmd_demo(args) -> int:
    from .demo import DATASETS, run_demo

    return run_demo(Path(args.out), datasets=Path(args.datasets or DATASETS), quiet=args.quiet)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wetclutch",
        description="Wet-clutch tribology toolkit: ingest lab data, calibrate, simulate.")
    parser.add_argument("--version", action="version", version=f"wetclutch {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="whole pipeline on the shipped datasets")
    p.add_argument("--out", default="wetclutch-demo", help="output folder (default: %(default)s)")
    p.add_argument("--datasets", metavar="DIR",
                   help="folder with manifest.json (default: the repository's datasets/)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("validate", help="read, convert and validate lab files; writes nothing")
    _add_read_options(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("ingest", help="store lab files (raw kept) and catalog them")
    _add_read_options(p)
    p.add_argument("--store", required=True, metavar="DIR", help="store folder")
    p.add_argument("--material", required=True, help="friction material, e.g. bronze_normal")
    p.add_argument("--fluid", required=True,
                   help="fluid (use 'none' for topography/compression, the test fluid otherwise)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_ingest)

    p = sub.add_parser("calibrate", help="fit models to the datasets of a store")
    p.add_argument("what", choices=["friction", "matrix", "permeability", "roughness",
                                    "modulus", "cooling-flow", "flow-factors"],
                   help="friction: Eq. 7.1 surface; matrix: Eq. A.13 load x temperature matrix; "
                        "permeability: Eq. C.3 per specimen; roughness: ISO 25178/4287; "
                        "modulus: the lining's Young's modulus; cooling-flow: Eq. A.12 a..e "
                        "from the pair's rig traces; flow-factors: homogenized Reynolds flow "
                        "factors of the material's topography (E.31-E.35)")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--material", required=True)
    p.add_argument("--fluid", required=True)
    group = p.add_mutually_exclusive_group()
    group.add_argument("--pressure", metavar="PA",
                       help="fit the runs at this nominal pressure (Pa, or with a unit: 4MPa)")
    group.add_argument("--pooled", action="store_true",
                       help="fit all pressures together (the default), with the load dependence")
    p.add_argument("--c4-slope-high", type=float, metavar="PER_DEGC",
                   help="matrix: d(mu)/dT above the measured temperatures (default: fitted; "
                        "paper A used --c4-slope-high=-2.1e-4)")
    p.add_argument("--c4-slope-low", type=float, metavar="PER_DEGC",
                   help="matrix: d(mu)/dT below the measured temperatures (default: fitted)")
    p.add_argument("--friction", metavar="FITTED.nc", help="cooling-flow: the friction to use")
    p.add_argument("--preset", default="rig", help="cooling-flow: the clutch model "
                   "(default: %(default)s)")
    p.add_argument("--modulus", metavar="PA", help="flow-factors: contact modulus E* (with "
                   "--poisson, the lining's Young's modulus against a rigid flat)")
    p.add_argument("--poisson", type=float, metavar="NU", help="flow-factors: the lining's "
                   "Poisson ratio")
    p.add_argument("--hardness", metavar="PA", help="flow-factors: plasticity pressure p_p "
                   "(default: elastic)")
    p.add_argument("--h-min", metavar="M", help="flow-factors: gap cutoff of the torque "
                   "factors (default: rms slope x half a pixel)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--out", metavar="FILE.nc", help="also write the fitted dataset here")
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("simulate", help="simulate a duty cycle with a fitted friction dataset")
    p.add_argument("--model", default="axisym", choices=["axisym", "sector3d"])
    p.add_argument("--preset", default="rig", help="clutch preset (default: %(default)s; "
                   "rig, paper_a, paper_e) or a CLUTCH.toml with the presets' keys")
    p.add_argument("--friction", required=True, metavar="FITTED.nc",
                   help="a friction_surface or friction_matrix dataset")
    p.add_argument("--duty", metavar="FILE|case1|case2",
                   help="the thesis' Case 1 or 2, or a CSV of time, slip_speed[, axial_force, "
                        "temperature]")
    p.add_argument("--store", metavar="DIR")
    p.add_argument("--trace", metavar="ID", help="a rig_trace in the store as the duty")
    p.add_argument("--force", type=float, metavar="N", help="axial force [N]")
    p.add_argument("--start-temperature", type=float, metavar="C", help="[degC]")
    p.add_argument("--effects", metavar="a,b:param=value,...",
                   help="the effects switched on (default: the preset's)")
    p.add_argument("--fields", metavar="T1,T2,...", help="keep the r-z field at these times [s]")
    p.add_argument("--band", type=int, nargs="?", const=30, default=0, metavar="N",
                   help="95 %% band of torque and temperature from N friction parameter sets "
                        "drawn from the fit's covariance (default N: 30)")
    p.add_argument("--flow-factors", metavar="FLOW.nc", help="the lining's flow factors "
                   "(calibrate flow-factors): hydrodynamic_torque from the homogenized "
                   "Reynolds film and the force balance instead of a fixed h_film (switches the "
                   "effect on)")
    p.add_argument("--plot", metavar="OUT.png", help="torque/temperature (and field) figure")
    p.add_argument("--out", required=True, metavar="RESULT.nc")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("gap", help="find the physical effect the model misses on rig traces")
    p.add_argument("measured", nargs="*", metavar="MEASURED.nc", help="rig traces (netCDF)")
    p.add_argument("--store", metavar="DIR")
    p.add_argument("--trace", action="append", metavar="ID", help="a stored rig trace "
                   "(repeatable)")
    p.add_argument("--friction", required=True, metavar="FITTED.nc")
    p.add_argument("--preset", default="rig")
    p.add_argument("--model", default="axisym", choices=["axisym", "sector3d"],
                   help="the thermal model (default: %(default)s)")
    p.add_argument("--effects", metavar="a,b,...", help="the baseline's effects (default: the "
                   "preset's)")
    p.add_argument("--candidates", metavar="a,b,...", help="effects the workflow may add "
                   "(default: every library effect not in the baseline)")
    p.add_argument("--json", required=True, metavar="OUT.json")
    p.add_argument("--plot", metavar="OUT.png")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_gap)

    p = sub.add_parser("report", help="render the report of a material/fluid pair (papermill)")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--material")
    p.add_argument("--fluid")
    p.add_argument("--all", action="store_true", help="every pair in the store, and index.html")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("screen", help="screen material/fluid x geometry x duty combinations")
    p.add_argument("--config", required=True, metavar="SCREEN.toml")
    p.add_argument("--scheduler", metavar="ADDRESS|local", help="a Dask scheduler address, or "
                   "'local' for a LocalCluster (default: local processes; "
                   "DASK_SCHEDULER_ADDRESS is honoured)")
    p.add_argument("--workers", type=int, help="local processes (default: all cores)")
    p.add_argument("--top", type=int, default=10, help="rows of the ranking to print")
    p.add_argument("--out", required=True, metavar="RESULTS.nc")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_screen)

    p = sub.add_parser("contact", help="rough-surface contact of a topography against a flat")
    p.add_argument("topography", metavar="TOPOGRAPHY.nc",
                   help="a topography dataset (a store's datasets/<id>.nc, see catalog --json)")
    p.add_argument("--pressure", required=True, metavar="PA[,PA...]", help="nominal pressure(s)")
    p.add_argument("--modulus", required=True, metavar="PA",
                   help="contact modulus E*; with --poisson, the lining's Young's modulus")
    p.add_argument("--poisson", type=float, metavar="NU")
    p.add_argument("--hardness", metavar="PA", help="plasticity pressure p_p (default: elastic)")
    p.add_argument("--json", required=True, metavar="OUT.json")
    p.add_argument("--out", metavar="FIELDS.nc")
    p.set_defaults(func=cmd_contact)

    p = sub.add_parser("effects", help="list every effect: meaning, parameters, models, source")
    p.add_argument("--json", action="store_true", help="JSON list (name, meaning, models, "
                   "params, source)")
    p.set_defaults(func=cmd_effects)

    p = sub.add_parser("catalog", help="list the datasets of a store")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--kind")
    p.add_argument("--material")
    p.add_argument("--fluid", help="pair-level datasets of this fluid plus the material-level "
                   "ones (topography, compression, permeability)")
    p.add_argument("--json", action="store_true", help="JSON list of records")
    p.set_defaults(func=cmd_catalog)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValidationError as err:
        for line in err.lines():
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except InputError as err:
        print(f"wetclutch {args.command}: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # output piped into head & co.: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception:
        traceback.print_exc()
        print(f"wetclutch {args.command}: internal error (a bug; please report it with the "
              "traceback above)", file=sys.stderr)
        return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
