"""``wetclutch rom build|check|invert|export``: the control-oriented reduced model
(``wetclutch.simulate.rom``) from the command line.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

from wetclutch.cli._options import (
    FORCE,
    SPEED,
    TEMPERATURE,
    Quantity,
    Unparsed,
    add_range_flag,
    clutch,
    flow_factors_file,
    friction_file,
    in_range,
    writable,
)
from wetclutch.simulate import RPM, Friction, FrictionRangeWarning
from wetclutch.wcdata import InputError, open_dataset, write_netcdf_atomic, write_text_atomic
from wetclutch.wcdata.readers import TARGET_COLUMNS, read_target_table

MODEL_NAMES = {"axisym": "axisymmetric", "sector3d": "grooved sector"}


def _range(text: str, option: str, unit: str, plausible: tuple[float, float],
           args: argparse.Namespace, scale: float = 1.0) -> tuple[float, float]:
    """``MIN:MAX`` in ``unit`` (each may carry its own unit) as two numbers times ``scale``,
    MIN <= MAX, each within ``plausible`` unless ``--no-range-check``."""
    parts = [Quantity(unit)(x) for x in text.split(":")]
    if len(parts) != 2 or any(isinstance(x, Unparsed) for x in parts):
        problem = next((x.problem for x in parts if isinstance(x, Unparsed)), "")
        raise InputError(f"{option} {text!r}: expected MIN:MAX in {unit}"
                         + (f" ({problem})" if problem else ""))
    lo, hi = in_range(parts, option, unit, plausible, args)
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
        raise InputError(f"{option} {text!r}: MIN and MAX must be finite, MAX >= MIN")
    return lo * scale, hi * scale


def open_rom(path: str):
    """A reduced model file, checked: exit 2 for anything that is not a whole one.

    Parameters
    ----------
    path : str
        The ``ROM.nc`` of ``rom build``.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    InputError
        Unreadable, not of kind ``rom``, or a variable or attribute missing or malformed (the
        first named).
    """
    from wetclutch.simulate.rom import problems  # start-up time

    rom = open_dataset(path, "rom", option="ROM.nc")
    found = problems(rom)
    if found:
        raise InputError(f"ROM.nc: not a whole reduced model: {found[0]}", file=path)
    return rom


def cmd_rom(args: argparse.Namespace) -> int:
    """``wetclutch rom``: build a reduced model, check it, invert it or export it as an FMU.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``action`` (``build``, ``check``, ``invert``, ``export``)
        and that action's options (see ``wetclutch rom --help``).

    Returns
    -------
    int
        The exit code, 0.

    Raises
    ------
    wetclutch.wcdata.InputError
        Bad ranges, a pack, a corrupt ROM file, a target torque file with
        a missing column or a torque above the clutch's capacity.
    """
    if args.action != "build" and not args.rom:
        raise InputError(f"rom {args.action} needs the reduced model: wetclutch rom "
                         f"{args.action} ROM.nc ...")
    with warnings.catch_warnings():   # friction range warnings: in the results, once each
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return {"build": _build, "check": _check, "invert": _invert,
                "export": _export}[args.action](args)


def _build(args: argparse.Namespace) -> int:
    # start-up time: the models and the reduction load only for this command
    from wetclutch.simulate.rom import Envelope, build_checked

    if not args.friction or not args.out:
        raise InputError("rom build needs --friction FIT.nc and --out ROM.nc")
    if args.states is not None and args.states < 1:
        raise InputError(f"--states {args.states}: keep at least 1 state")
    if not (args.tolerance > 0 and math.isfinite(args.tolerance)):
        raise InputError(f"--tolerance {args.tolerance:g}: must be a positive number of K")
    writable(args.out, "--out", (".nc",))
    flow_factors = flow_factors_file(args.flow_factors)   # named before the reduction's minutes
    envelope = Envelope(_range(args.force, "--force", "N", FORCE, args),
                        _range(args.slip, "--slip", "rpm", SPEED, args, RPM),
                        _range(args.start_temperature, "--start-temperature", "degC",
                               TEMPERATURE, args))
    rom, measured = build_checked(
        clutch(args), friction_file(args.friction), envelope, states=args.states,
        tolerance=args.tolerance, model=args.model, flow_factors=flow_factors,
        flow_factors_source=args.flow_factors or "",
        say=lambda line: print(line, file=sys.stderr, flush=True))
    write_netcdf_atomic(rom, args.out)
    dropped = json.loads(rom.attrs["dropped_effects"])
    print(f"{args.out}: {rom.attrs['states']} states of {rom.attrs['full_states']} "
          f"({rom.attrs['preset']}, {MODEL_NAMES[args.model]}); a-priori bound of the frozen "
          f"linear part {rom.attrs['bound']:.3g} K (per unit scaled input); on "
          f"{len(measured['duties'])} held-out duties: torque rms "
          f"{100 * measured['torque_rms_rel']:.3f} %, thermocouple within "
          f"{measured['thermocouple_max_abs']:.3f} K, {measured['speedup_vs_full']:.0f}x "
          f"faster than the full model ({measured['engine']})"
          + (f"; dropped: {', '.join(dropped)}" if dropped else ""))
    return 0


def _check(args: argparse.Namespace) -> int:
    from wetclutch.simulate.rom import check, held_out  # start-up time

    if not args.json:
        raise InputError("rom check needs --json OUT.json")
    writable(args.json, "--json", (".json",))
    rom = open_rom(args.rom)
    report = check(rom, held_out(rom, tuple(d for d in args.duties.split(",") if d)),
                   flow_factors_file(args.flow_factors))
    write_text_atomic(json.dumps(report, indent=1) + "\n", args.json)
    for w in report["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print(f"{args.json}: torque rms {100 * report['torque_rms_rel']:.3f} % of the mean, "
          f"thermocouple within {report['thermocouple_max_abs']:.3f} K of the full model on "
          f"{len(report['duties'])} duties; {report['speedup_vs_full']:.0f}x faster than it, "
          f"{report['realtime_factor']:.0f}x faster than real time ({report['states']} states, "
          f"{report['engine']})")
    return 0


def _invert(args: argparse.Namespace) -> int:
    from wetclutch.simulate.rom import invert  # start-up time

    if not args.torque or not args.out:
        raise InputError("rom invert needs --torque TARGET.csv and --out FORCE.csv")
    writable(args.out, "--out", (".csv",))
    rom = open_rom(args.rom)
    try:
        time, torque, slip, oil = read_target_table(args.torque, rom.attrs["time_step"])
    except InputError as err:
        raise InputError(f"--torque: {err.problem}", file=err.file) from None
    result = invert(rom, time, torque, slip, oil)
    rows = ["time [s],axial_force [N],torque_rom [N m],torque_full [N m]"]
    rows += [f"{t:.6g},{f:.10g},{a:.10g},{b:.10g}" for t, f, a, b in
             zip(time, result["force"], result["torque_rom"], result["torque_full"],
                 strict=True)]
    write_text_atomic("\n".join(rows) + "\n", args.out)
    summary = Path(args.out).with_suffix(".json")
    write_text_atomic(json.dumps({"torque_rms_rel": result["torque_rms_rel"],
                                  "warnings": result["warnings"]}, indent=1) + "\n", summary)
    for w in result["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print(f"{args.out}: the force for {args.torque}, {time.size} steps, up to "
          f"{result['force'].max():.0f} N; the full model on it follows the target within "
          f"{100 * result['torque_rms_rel']:.2f} % rms ({summary})")
    return 0


def _export(args: argparse.Namespace) -> int:
    from wetclutch.simulate.rom import export  # start-up time

    if not args.fmu:
        raise InputError("rom export needs --fmu OUT.fmu")
    if not args.fmu.endswith(".fmu"):
        raise InputError(f"--fmu {args.fmu}: expected a .fmu file")
    rom = open_rom(args.rom)
    # the friction's Eq. 7.1 coefficients start the FMU's mu_a1..mu_a9 (default the ROM's fit)
    friction = Friction(friction_file(args.friction)) if args.friction else None
    path = export(rom, args.fmu, friction)
    print(f"{path}: FMI 2.0 co-simulation FMU, {rom.attrs['states']} states, C source and a "
          "binary for this platform (no Python needed to run it)")
    return 0


def add_rom(sub) -> None:
    """Register ``rom`` with its four actions on the command line's subparsers.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``wetclutch`` subparsers.
    """
    p = sub.add_parser("rom", help="a control-oriented reduced model: build, check, invert, "
                       "export as an FMU")
    p.add_argument("action", choices=["build", "check", "invert", "export"])
    p.add_argument("rom", nargs="?", metavar="ROM.nc", help="the reduced model (check, "
                   "invert, export)")
    p.add_argument("--friction", metavar="FIT.nc", help="build: the fitted friction; export: "
                   "the friction surface whose coefficients start the FMU's mu_a1..mu_a9 "
                   "parameters (default the reduced model's)")
    p.add_argument("--preset", default="rig", help="build: clutch preset or CLUTCH.toml "
                   "(default %(default)s)")
    add_range_flag(p)
    p.add_argument("--flow-factors", metavar="FLOW.nc", help="build, check: the lining's "
                   "flow factors (hydrodynamic_torque on in the full model; the reduced model "
                   "drops it, says so, and the check measures it against the full model with "
                   "it)")
    p.add_argument("--model", default="axisym", choices=["axisym", "sector3d"],
                   help="build: the full model to reduce: paper A's axisymmetric one "
                   "(default) or paper E's grooved sector")
    p.add_argument("--force", default="5000:26000", metavar="MIN:MAX",
                   help="build: axial force envelope [N] (default %(default)s)")
    p.add_argument("--slip", default="1:100", metavar="MIN:MAX",
                   help="build: slip speed envelope [rpm] (default %(default)s)")
    p.add_argument("--start-temperature", default="70:90", metavar="MIN:MAX",
                   help="build: oil temperature envelope [degC] (default %(default)s)")
    p.add_argument("--states", type=int, metavar="N", help="build: states to keep (default: "
                   "the fewest within --tolerance)")
    p.add_argument("--tolerance", type=float, default=0.02, metavar="K", help="build: target "
                   "of the a-priori bound of the frozen linear part (default %(default)s)")
    p.add_argument("--out", metavar="FILE", help="build: ROM.nc; invert: FORCE.csv")
    p.add_argument("--duties", default="case1,case2", help="check: held-out duties "
                   "(default %(default)s)")
    p.add_argument("--json", metavar="OUT.json", help="check: the errors and speeds")
    p.add_argument("--torque", metavar="TARGET.csv", help="invert: columns "
                   + ", ".join(TARGET_COLUMNS))
    p.add_argument("--fmu", metavar="OUT.fmu", help="export: the FMU to write")
    p.set_defaults(func=cmd_rom)
