"""``wetclutch store check|rebuild|gc|migrate|remove|relabel``: keep a store's promises."""

from __future__ import annotations

import argparse
import json

from wetclutch.cli._options import EXIT_BAD_INPUT
from wetclutch.wcdata import InputError, Store


def cmd_store(args: argparse.Namespace) -> int:
    """``wetclutch store ACTION``: check a store, rebuild its catalog, collect its garbage,
    remove or relabel a dataset (:meth:`wetclutch.wcdata.Store.check` and its siblings).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``action``, ``store``, ``id``, ``with_children``, ``label``,
        ``grace`` [s] and ``json``.

    Returns
    -------
    int
        The exit code: 0, or 2 when ``check`` finds the store inconsistent.

    Raises
    ------
    wetclutch.wcdata.InputError
        A missing dataset id or label, or what the store refuses (children without
        ``--with-children``, a readable catalog to rebuild).
    """
    store = Store(args.store)
    if args.action == "check":
        found = store.check()
        print(json.dumps({"damaged": found.damaged, "orphans": found.orphans,
                          "temporary": found.temporary, "rows": found.rows}, indent=2)
              if args.json else "\n".join(found.lines()))
        return 0 if found.consistent else EXIT_BAD_INPUT
    if args.action in ("remove", "relabel") and not args.id:
        raise InputError(f"store {args.action} needs the dataset's ID")
    if args.action == "rebuild":
        lines = store.rebuild()
    elif args.action == "migrate":
        before, after = store.migrate()
        lines = [f"catalog schema {before} -> {after}" if before != after
                 else f"catalog schema {after}: up to date"]
    elif args.action == "gc":
        grace = {} if args.grace is None else {"grace": args.grace}
        lines = [f"removed {f}" for f in store.gc(**grace)] or ["nothing to collect"]
    elif args.action == "remove":
        lines = [f"removed {i}" for i in store.remove(args.id, with_children=args.with_children)]
    else:
        if not args.label:
            raise InputError("store relabel needs --label TEXT")
        lines = [f"{store.relabel(args.id, args.label).id}: label {args.label!r}"]
    print("\n".join(lines))
    return 0


def add_store(sub) -> None:
    """Register ``wetclutch store`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("store", help="check a store, rebuild its catalog, collect its garbage, "
                       "remove or relabel a dataset")
    p.add_argument("action", choices=["check", "rebuild", "gc", "migrate", "remove",
                                          "relabel"],
                   help="check: every row against its files and every file against the rows "
                        "(exit 2 if inconsistent); rebuild: a lost or damaged catalog from "
                        "the datasets' own provenance; gc: temporary files and orphans older "
                        "than --grace, never a catalogued file; migrate: the catalog's schema "
                        "to this version's (a write does it too); remove ID: the dataset (rows "
                        "first, files after); relabel ID --label TEXT: a fitted dataset's label")
    p.add_argument("id", nargs="?", metavar="ID", help="remove, relabel: the dataset")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--with-children", action="store_true", help="remove: the datasets made "
                   "from it too (refused without)")
    p.add_argument("--label", metavar="TEXT", help="relabel: the new label")
    p.add_argument("--grace", type=float, metavar="S", help="gc: leave files younger than this "
                   "alone (default an hour: a writer may still hold them)")
    p.add_argument("--json", action="store_true", help="check: the findings as JSON")
    p.set_defaults(func=cmd_store)
