"""``wetclutch engage``: one engagement from fitted datasets."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from wetclutch.cli import _output as output
from wetclutch.cli._options import (
    DURATION,
    FILM,
    INERTIA,
    PRESSURE,
    SPEED,
    STEP,
    TEMPERATURE,
    TORQUE,
    add_quantity,
    clutch,
    flow_factors_file,
    friction_file,
    quantity,
    write_result,
)
from wetclutch.simulate import FrictionRangeWarning
from wetclutch.wcdata import InputError, Store, open_dataset
from wetclutch.workflows import ticker


def permeability_of(args: argparse.Namespace, flow_factors) -> tuple[float, str]:
    """K [m2] and where it came from: ``--permeability`` (a value or a fit), else the bulk K of
    the flow factors' material's latest permeability fit in ``--store``."""
    # start-up time: the solvers load only for an engagement
    from wetclutch.simulate.engagement import bulk_permeability

    given = args.permeability
    if given is not None and not Path(given).exists():
        value = quantity(given, "--permeability", "m2", "a permeability (e.g. 4e-12) or a "
                          "permeability_result file")
        return value, "--permeability"
    if given is not None:
        return bulk_permeability(open_dataset(given, "permeability_result",
                                              option="--permeability")), given
    material = flow_factors.attrs.get("material") if flow_factors is not None else None
    if args.store and material:
        records = Store(args.store).records(kind="permeability_result", material=material)
        if records:
            return bulk_permeability(Store(args.store).open(records[-1].id)), records[-1].id
    raise InputError("the lining's permeability is needed: --permeability PERM.nc (a "
                     "permeability_result), a value in m2 (0: impermeable), or --store DIR with "
                     "a permeability fit of the flow factors' material")


def _greenwood_williamson(args: argparse.Namespace, flow_factors) -> tuple | None:
    """``--gw`` as its four numbers; without it the flow factors' contact is needed."""
    if not args.gw:
        if flow_factors is None:
            raise InputError("--flow-factors FLOW.nc is needed (calibrate flow-factors), or "
                             "--gw for Greenwood-Williamson contact on a smooth film")
        return None
    try:
        return tuple(float(x) for x in args.gw.split(":"))
    except ValueError:
        raise InputError(f"--gw {args.gw!r}: four numbers SIGMA:DENSITY:RADIUS:MODULUS "
                         "(m, m-2, m, Pa)") from None


def _apply(args: argparse.Namespace, cfg):
    # start-up time: the solvers load only for an engagement
    from wetclutch.simulate.engagement import Apply
    from wetclutch.wcdata.readers import read_apply_table

    if (args.pressure is None) == (args.apply is None):
        raise InputError("give one of --pressure PA or --apply FILE.csv")
    if args.pressure is not None:
        return Apply.pressure(args.pressure, cfg.net_area, args.ramp)
    values = read_apply_table(args.apply)
    force = values.get("axial_force")
    if force is None:
        force = values["pressure"] * cfg.net_area
    try:
        return Apply(values["time"] - values["time"][0], force)
    except InputError as err:
        raise err.in_file(args.apply) from None


def cmd_engage(args: argparse.Namespace) -> int:
    """``wetclutch engage``: one engagement (squeeze film, contact, drive line, heat).

    Runs :func:`wetclutch.simulate.engagement.engage` and writes the ``engagement_result``
    to ``--out``; prints the friction range warnings on stderr and a summary; plots it if
    ``--plot`` is given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``friction``, ``flow_factors``, ``gw``, ``permeability``,
        ``store``, ``slip_coefficient``, ``inertia``, ``inertia_2``, ``drive_torque``,
        ``speed`` [rpm], ``pressure`` or ``apply``, ``ramp``, ``h0``, ``preset``,
        ``start_temperature``, ``thermal``, ``thermal_step``, ``thermal_tolerance``,
        ``static_friction``,
        ``duration``, ``out``, ``plot`` and ``quiet``.

    Returns
    -------
    int
        The exit code, 0.

    Raises
    ------
    wetclutch.wcdata.InputError
        Missing flow factors or permeability, no apply pressure or profile (or both), a
        profile that never loads the discs, ``--h0`` below the contact separation, a
        non-positive inertia or speed.
    """
    # start-up time: the solvers load only for this command
    from wetclutch.simulate import RPM, plot_engagement
    from wetclutch.simulate.engagement import DriveLine, engage

    cfg = clutch(args)
    friction = friction_file(args.friction, store=args.store)
    flow_factors = flow_factors_file(args.flow_factors, store=args.store)
    gw = _greenwood_williamson(args, flow_factors)
    permeability, source = permeability_of(args, flow_factors)
    drive = DriveLine(args.inertia, args.speed * RPM, args.inertia_2, args.drive_torque)
    apply = _apply(args, cfg)
    h0 = args.h0
    sources = {"friction_source": args.friction, "flow_factors_source": args.flow_factors or "",
               "permeability_source": source}
    advance = ticker("engage", args.quiet)
    with warnings.catch_warnings():  # range warnings are summarised below, once each
        warnings.simplefilter("ignore", FrictionRangeWarning)
        ds = engage(cfg, friction, drive, apply, h0, flow_factors=flow_factors,
                    permeability=permeability, slip_coefficient=args.slip_coefficient,
                    greenwood_williamson=gw, start_temperature=args.start_temperature,
                    thermal=args.thermal, thermal_step=args.thermal_step,
                    thermal_tolerance=args.thermal_tolerance,
                    static_friction=args.static_friction, duration=args.duration,
                    sources=sources, progress=advance)
    advance.finish()
    write_result(ds, args.out, output.engagement(ds, args.out))
    if args.plot:
        print(f"wrote {plot_engagement(ds, args.plot)}")
    return 0


def add_engage(sub) -> None:
    """Register ``wetclutch engage`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("engage", help="one engagement: squeeze film, contact, drive line, heat")
    p.add_argument("--friction", required=True, metavar="FIT.nc",
                   help="a friction_surface or friction_matrix dataset, or its id in --store "
                        "(held at its edges beyond its fitted range)")
    p.add_argument("--flow-factors", metavar="FLOW.nc", help="the lining's flow factors and "
                   "contact load (calibrate flow-factors; a file, or its id in --store)")
    p.add_argument("--gw", metavar="SIGMA:DENSITY:RADIUS:MODULUS", help="Greenwood-Williamson "
                   "contact (m, m-2, m, Pa) on a smooth film, where no topography exists")
    p.add_argument("--permeability", metavar="PERM.nc|K", help="a permeability_result (its bulk "
                   "K) or a value in m2 (0: impermeable); default the bulk K of the flow "
                   "factors' material's fit in --store")
    p.add_argument("--store", metavar="DIR", help="where to find the permeability fit")
    p.add_argument("--slip-coefficient", type=float, metavar="ALPHA",
                   help="Beavers-Joseph slip at the porous surface (default: no slip)")
    add_quantity(p, "--inertia", "kg m2", INERTIA, "inertia of the flywheel (driven side)",
                 required=True, metavar="KG_M2")
    add_quantity(p, "--inertia-2", "kg m2", INERTIA, "inertia of the other side (default: it "
                 "stands, as in SAE No. 2)", metavar="KG_M2")
    add_quantity(p, "--drive-torque", "N m", TORQUE, "torque driving the flywheel (default 0)",
                 default=0.0, metavar="NM")
    add_quantity(p, "--speed", "rpm", SPEED, "initial slip speed", required=True, metavar="RPM")
    add_quantity(p, "--pressure", "Pa", PRESSURE, "apply pressure on the pads' net area "
                 "(e.g. 0.6MPa), reached over --ramp", metavar="PA")
    p.add_argument("--apply", metavar="FILE.csv", help="applied force against time: columns "
                   "time and axial_force (or pressure on the net area), with units")
    add_quantity(p, "--ramp", "s", DURATION, "rise time of --pressure (default %(default)s s)",
                 default=0.02, metavar="S")
    add_quantity(p, "--h0", "m", FILM, "initial film thickness (e.g. 88um)", required=True,
                 metavar="M")
    p.add_argument("--preset", default="rig", help="clutch preset (default: %(default)s) or a "
                   "CLUTCH.toml")
    add_quantity(p, "--start-temperature", "degC", TEMPERATURE, "discs and oil at the start "
                 "(default %(default)s degC)", default=40.0, metavar="C")
    p.add_argument("--thermal", action=argparse.BooleanOptionalAction, default=True,
                   help="couple the axisymmetric thermal model (default on)")
    add_quantity(p, "--thermal-step", "s", STEP, "a fixed step of the thermal model (default: "
                 "error-controlled steps, --thermal-tolerance)", metavar="S")
    # plausible: a thousandth of a kelvin (a reference run) to tens of kelvin
    add_quantity(p, "--thermal-tolerance", "K", (1e-3, 50.0), "local error of the "
                 "interface temperature allowed per thermal step (default 0.1 K; not with "
                 "--thermal-step)", metavar="K")
    p.add_argument("--static-friction", type=float, metavar="MU",
                   help="static friction coefficient (default: the friction at zero speed)")
    add_quantity(p, "--duration", "s", DURATION, "time to simulate (default: to lock-up and a "
                 "tenth beyond)", metavar="S")
    p.add_argument("--plot", metavar="OUT.png", help="torque, film and temperature figure")
    p.add_argument("--out", required=True, metavar="RESULT.nc")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_engage)
