"""``wetclutch update``: the lab loop, from the inbox to the reports."""

from __future__ import annotations

import argparse

from wetclutch.wcdata import InputError


def cmd_update(args: argparse.Namespace) -> int:
    """``wetclutch update``: ingest what is new in the inbox and redo what was made from
    changed inputs (:func:`wetclutch.workflows.update`); a one-screen summary.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``store``, ``inbox``, ``reports``, ``workers``,
        ``dry_run``, ``rank_by`` and ``quiet``.

    Returns
    -------
    int
        The exit code: 0, or 2 when a file was refused or a product failed (both listed).
    """
    # start-up time: the fits and the report stack load only for an update
    from wetclutch.workflows import update

    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, not {args.workers}")
    summary = update(args.store, inbox=args.inbox, reports=args.reports, workers=args.workers,
                     dry_run=args.dry_run, quiet=args.quiet, rank_by=args.rank_by)
    print("\n".join(summary.lines()))
    return 2 if (summary.refused or summary.failed) and not args.dry_run else 0


def add_update(sub) -> None:
    """Register ``wetclutch update`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("update", help="ingest new inbox files; redo only what they change")
    p.add_argument("--store", required=True, metavar="DIR", help="store folder")
    p.add_argument("--inbox", metavar="DIR", help="the lab's inbox: a folder tree whose "
                   "wetclutch.toml files say what its files are")
    p.add_argument("--reports", metavar="DIR", help="keep the pairs' reports and the "
                   "comparison page current in this folder")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="local processes for independent products (default 1)")
    p.add_argument("--dry-run", action="store_true", help="print the plan; change nothing")
    p.add_argument("--rank-by", metavar="CRITERIA", help="the comparison page's ranking "
                   "(as report --rank-by)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_update)
