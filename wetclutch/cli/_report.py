"""``wetclutch report`` and ``screen``: the pages of the pairs, and combinations ranked."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wetclutch.cli import _output as output
from wetclutch.cli._options import EXIT_BUG, add_range_flag
from wetclutch.wcdata import InputError
from wetclutch.workflows import ticker


def cmd_report(args: argparse.Namespace) -> int:
    """``wetclutch report``: render the report of one material/fluid pair, or of all and the index.

    A failing report cell is printed on stderr, naming the pair and the cell.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``store``, ``material``, ``fluid``, ``all``, ``rank_by``,
        ``pdf``, ``out`` and ``quiet``.

    Returns
    -------
    int
        The exit code: 0, or 1 if a report cell failed.

    Raises
    ------
    wetclutch.wcdata.InputError
        Neither ``--material`` and ``--fluid`` nor ``--all``, an unknown ranking criterion,
        ``--rank-by`` without ``--all``, or ``--pdf`` without Chromium.
    """
    # start-up time: papermill and the report's plotting load only for this command
    from wetclutch.workflows.report import ReportError, chromium, render, render_all, to_pdf

    say = (lambda _: None) if args.quiet else print
    if args.pdf:
        chromium()   # bad input before minutes of rendering
    if args.rank_by and not args.all:
        raise InputError("--rank-by ranks the pairs of --all")
    try:
        if args.all:
            done = render_all(args.store, args.out, progress=say, rank_by=args.rank_by)
            pages = [Path(args.out) / "index.html"] + [Path(r["html"]) for r in done]
        else:
            if not (args.material and args.fluid):
                raise InputError("give --material and --fluid, or --all")
            r = render(args.store, args.material, args.fluid, args.out)
            print(f"report {args.material}/{args.fluid}: {r['html']} ({r['seconds']:.1f} s)")
            pages = [Path(r["html"])]
    except ReportError as err:
        print(f"wetclutch report: {err}", file=sys.stderr)
        return EXIT_BUG
    for page in pages if args.pdf else []:
        say(f"pdf: {to_pdf(page, page.with_suffix('.pdf'))}")
    return 0


def cmd_screen(args: argparse.Namespace) -> int:
    """``wetclutch screen``: screen material/fluid x geometry x duty combinations.

    Runs :func:`wetclutch.workflows.run_screen` (resuming from its journal), writes the results
    to ``--out`` and prints the ``--top`` rows of the ranking.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``config``, ``scheduler``, ``workers``, ``top``, ``out`` and
        ``quiet``.

    Returns
    -------
    int
        The exit code, 0.
    """
    # start-up time: the solvers (and dask, when asked for) load only for this command
    from wetclutch.workflows import load_screen, ranking, ranking_table, run_screen

    screen = load_screen(args.config, range_check=args.range_check)
    total = len(screen.combinations())
    tick = ticker("screen", args.quiet, total)
    ds = run_screen(screen, args.out, scheduler=args.scheduler, workers=args.workers,
                    progress=lambda done, n: tick(done / n))
    tick.finish()
    print(output.screened(ds, args.out, total))
    if screen.model == "rom":   # the reduced model's builds and its measured error
        print(output.rom_screened(ds))
    print(ranking_table(ranking(ds)[: args.top]))
    return 0


def add_report(sub) -> None:
    """Register ``wetclutch report`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("report", help="render the report of a material/fluid pair (papermill)")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--material")
    p.add_argument("--fluid")
    p.add_argument("--all", action="store_true", help="every pair in the store, and index.html "
                   "(the page that compares them)")
    p.add_argument("--rank-by", metavar="CRITERIA", help="--all: the comparison page's ranking, "
                   "comma-separated, the first deciding first (default "
                   "positive_slope,friction,fade; also temperature, gap)")
    p.add_argument("--pdf", action="store_true", help="also print each page to PDF (A4) with "
                   "headless Chromium")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_report)



def add_screen(sub) -> None:
    """Register ``wetclutch screen`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("screen", help="screen material/fluid x geometry x duty combinations")
    p.add_argument("--config", required=True, metavar="SCREEN.toml")
    add_range_flag(p)
    p.add_argument("--scheduler", metavar="ADDRESS|local", help="a Dask scheduler address, or "
                   "'local' for a LocalCluster (default: local processes; "
                   "DASK_SCHEDULER_ADDRESS is honoured)")
    p.add_argument("--workers", type=int, help="local processes (default: all cores)")
    p.add_argument("--top", type=int, default=10, help="rows of the ranking to print")
    p.add_argument("--out", required=True, metavar="RESULTS.nc")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_screen)
