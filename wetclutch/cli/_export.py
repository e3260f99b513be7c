"""``wetclutch export ID --store DIR (--csv | --xlsx) --out FILE``: a stored dataset as a
spreadsheet's table."""

from __future__ import annotations

import argparse

from wetclutch.wcdata import Store, export_table


def cmd_export(args: argparse.Namespace) -> int:
    """``wetclutch export``: write a stored dataset as CSV or an Excel workbook
    (:func:`wetclutch.wcdata.export_table`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``id``, ``store``, ``fmt`` (``csv`` or ``xlsx``), ``out`` and
        ``group``.

    Returns
    -------
    int
        The exit code, 0.

    Raises
    ------
    wetclutch.wcdata.InputError
        No such dataset in the store (both named), an ``--out`` whose suffix is not the
        format's, a CSV of a dataset with several groups of variables and no ``--group``, or an
        unknown group.
    """
    ds = Store(args.store).open(args.id)
    written = export_table(ds, args.out, args.fmt, group=args.group)
    print(f"wrote {args.out}: {args.id} as {args.fmt} ({', '.join(written)})")
    return 0


def add_export(sub) -> None:
    """Register ``wetclutch export`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("export", help="write a stored dataset as a table (CSV or Excel)")
    p.add_argument("id", metavar="ID", help="the dataset's id (wetclutch catalog lists them)")
    p.add_argument("--store", required=True, metavar="DIR")
    fmt = p.add_mutually_exclusive_group(required=True)
    fmt.add_argument("--csv", dest="fmt", action="store_const", const="csv",
                     help="one table (one group of variables sharing dimensions), headed "
                          "'name [units]'; UTF-8 with a byte-order mark; no attributes")
    fmt.add_argument("--xlsx", dest="fmt", action="store_const", const="xlsx",
                     help="a sheet per group of variables, and an 'attributes' sheet "
                          "(provenance, units, derivations)")
    p.add_argument("--out", required=True, metavar="FILE", help="the file written (its suffix "
                   "the format's: .csv or .xlsx), through a temporary file beside it")
    p.add_argument("--group", metavar="DIMS", help="only the variables over these dimensions "
                   "(comma-joined, e.g. sample or grid_v,grid_T; 'scalar': those without); "
                   "a CSV of a dataset with several groups needs it")
    p.set_defaults(func=cmd_export)
