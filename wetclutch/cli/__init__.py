"""The ``wetclutch`` command line: it parses and prints; the library does the work.

Every command calls one function of a face (``wetclutch.simulate.run``,
``wetclutch.workflows.gap.close``, ``wetclutch.calibration.calibrate``, ...) that a script can
call with the same arguments and get the same result; a command group's parser and command
live in one module (``_data``, ``_calibrate``, ``_simulate``, ...), what it prints in
``_output``.

Exit codes: 0 success, 2 bad input (one line per problem on stderr, naming the file), 1 a bug.
The commands import the library they drive when they run: ``wetclutch --help`` and
``validate`` then start without loading lmfit, the sparse solvers, papermill or
dask.distributed.
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import sys
import traceback

from wetclutch import __version__
from wetclutch.cli import (
    _calibrate,
    _contact,
    _data,
    _drag,
    _engage,
    _export,
    _gap,
    _info,
    _inspect,
    _report,
    _rom,
    _store,
    _update,
)
from wetclutch.cli import _simulate as _simulate_command
from wetclutch.cli._options import EXIT_BAD_INPUT, EXIT_BUG, check_ranges
from wetclutch.wcdata import InputError, ValidationError

__all__ = ["EXIT_BAD_INPUT", "EXIT_BUG", "build_parser", "main"]

# the order of ``wetclutch --help``
COMMANDS = (_info.add_demo, _inspect.add_inspect, _data.add_validate, _data.add_ingest,
            _update.add_update,
            _calibrate.add_calibrate,
            _simulate_command.add_simulate, _engage.add_engage, _drag.add_drag, _rom.add_rom,
            _gap.add_gap, _report.add_report, _report.add_screen, _contact.add_contact,
            _info.add_effects, _data.add_catalog, _export.add_export, _store.add_store)


def build_parser() -> argparse.ArgumentParser:
    """The ``wetclutch`` argument parser, each command group adding its own.

    Returns
    -------
    argparse.ArgumentParser
        The parser; each subcommand sets ``func`` to its command function.
    """
    parser = argparse.ArgumentParser(
        prog="wetclutch",
        description="Wet-clutch tribology toolkit: ingest lab data, calibrate, simulate.")
    parser.add_argument("--version", action="version", version=f"wetclutch {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in COMMANDS:
        add(sub)
    return parser


def _command_parser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[command]


def main(argv: list[str] | None = None) -> int:
    """Run the ``wetclutch`` command line: parse, dispatch, and turn errors into exit codes.

    Parameters
    ----------
    argv : list of str, optional
        The arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 on success (also when the output pipe closes early), 2 for bad input
        (each problem on stderr, naming the file), 1 for a bug (with the traceback), 130 when
        interrupted.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        check_ranges(_command_parser(parser, args.command), args)
        return args.func(args)
    except ValidationError as err:
        for line in err.lines():
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except InputError as err:
        print(f"wetclutch {args.command}: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except sqlite3.DatabaseError as err:   # the catalog's own fault, named in one line
        print(f"wetclutch {args.command}: the store's catalog cannot be used ({err}); see "
              "`wetclutch store check`", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # output piped into head & co.: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except OSError as err:   # read-only, permission, disk full, name too long: the path named
        where = f"{err.filename}: " if err.filename else ""
        print(f"wetclutch {args.command}: {where}{err.strerror or err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception:
        traceback.print_exc()
        print(f"wetclutch {args.command}: internal error (a bug; please report it with the "
              "traceback above)", file=sys.stderr)
        return EXIT_BUG
