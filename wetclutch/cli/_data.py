"""``wetclutch validate``, ``ingest`` and ``catalog``: lab files in, the store listed."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from wetclutch.cli import _output as output
from wetclutch.cli._options import EXIT_BAD_INPUT, pairs
from wetclutch.wcdata import (
    KINDS,
    InputError,
    Store,
    StoreError,
    ValidationError,
    catalog_table,
    read,
    regular_file,
)
from wetclutch.wcdata.readers import (
    formats,
    guess_format,
    load_profile,
    profiles,
    register_profile,
)
from wetclutch.workflows import progress


def add_read_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("kind", choices=sorted(KINDS), help="dataset kind")
    p.add_argument("paths", nargs="+", metavar="PATH", help="lab file(s)")
    p.add_argument("--format", dest="fmt", help=f"reader format (default: from the suffix; "
                   f"one of {', '.join(formats())})")
    p.add_argument("--attr", action="append", metavar="KEY=VALUE",
                   help="attribute the file lacks, e.g. pin_diameter=3mm (repeatable)")
    p.add_argument("--map", action="append", metavar="CANONICAL=COLUMN",
                   help="use COLUMN of the file as the canonical variable (repeatable)")
    p.add_argument("--unit", action="append", metavar="COLUMN=UNIT",
                   help="the unit of COLUMN (as the file spells it), where the file gives none "
                        "or a wrong one, e.g. 'Fx=gf' (repeatable)")
    p.add_argument("--const", action="append", metavar="NAME=VALUE",
                   help="a channel the rig does not log, constant, with its unit: "
                        "temperature=23degC or 'normal_load=5 N' (repeatable; stored as given, "
                        "not measured)")
    p.add_argument("--profile", metavar="RIG.toml",
                   help="read the files as this TOML profile describes them (an in-house "
                        "rig's layout: columns, units, constants, attributes, blocks)")
    p.add_argument("--no-range-check", dest="range_check", action="store_false",
                   help="accept values outside the schema's plausible ranges (an unusual rig; "
                        "recorded in the dataset's provenance)")
    p.add_argument("--no-consistency-check", dest="consistency_check", action="store_false",
                   help="accept channels that disagree with those they follow from (mu with "
                        "the forces, pressure with load and area, speed with rpm and radius, "
                        "energy with power; recorded in the dataset's provenance)")
    p.add_argument("--confirm-units", action="store_true",
                   help="accept every unit a vendor profile assumes without its source stating "
                        "it (refused otherwise, naming the value and the flag that gives it; "
                        "recorded in the dataset's provenance)")


def each_file(args: argparse.Namespace, action) -> int:
    """``action(path, attrs=, mapping=, units=, constants=)`` on every path; problems printed,
    exit 2 if any."""
    options = {"attrs": pairs(args.attr, "--attr"), "mapping": pairs(args.map, "--map"),
               "units": pairs(args.unit, "--unit"), "constants": pairs(args.const, "--const"),
               "range_check": args.range_check, "confirm_units": args.confirm_units,
               "consistency_check": args.consistency_check}
    if args.profile:
        args.fmt = register_profile(load_profile(args.profile)).name
    failed = False
    for path in progress(args.paths, args.command, quiet=getattr(args, "quiet", False)):
        try:
            regular_file(path)
            print(action(path, **options))
        except ValidationError as err:
            failed = True
            print("\n".join(err.lines()), file=sys.stderr)
        except InputError as err:
            failed = True
            print(f"{err.in_file(path)}{_inspect_hint(args, path, err)}", file=sys.stderr)
    return EXIT_BAD_INPUT if failed else 0


def _inspect_hint(args: argparse.Namespace, path: str, err: InputError) -> str:
    """The pointer a refused delimited text file's message ends with (the same line)."""
    if not Path(path).is_file() or isinstance(err, StoreError):   # the store's, not the file's
        return ""
    try:   # a delimited table: the generic reader's or a vendor profile's
        fmt = args.fmt or guess_format(args.kind, path)
        text = Path(path).is_file() and \
            (fmt == "csv" or fmt in {p.name for p in profiles()}) and \
            Path(path).stat().st_size > 0 and \
            "binary" not in err.problem
    except InputError:
        return ""
    return f" (what was found in it: wetclutch inspect {path} --kind {args.kind})" if text \
        else ""


def cmd_validate(args: argparse.Namespace) -> int:
    """``wetclutch validate``: read, convert and validate lab files; writes nothing.

    Prints a one-line summary of each valid file, and the problems of the others on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``kind``, ``paths``, ``fmt`` (``--format``), ``attr`` and
        ``map``.

    Returns
    -------
    int
        The exit code: 0, or 2 if any file is invalid.
    """
    def check(path, **options):
        ds = read(args.kind, path, fmt=args.fmt, **options)
        return f"{path}: {output.summary(ds)}"
    return each_file(args, check)


def cmd_ingest(args: argparse.Namespace) -> int:
    """``wetclutch ingest``: store lab files (the raw files kept) and catalog them.

    Prints what was stored for each file, and the problems of the others on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``kind``, ``paths``, ``fmt``, ``attr``, ``map``, ``store``,
        ``material``, ``fluid``, ``supersedes`` and ``quiet``.

    Returns
    -------
    int
        The exit code: 0, or 2 if any file was not ingested.
    """
    store = Store(args.store)

    if args.supersedes and len(args.paths) != 1:
        raise InputError(f"--supersedes {args.supersedes}: one corrected file replaces one "
                         f"dataset, not {len(args.paths)} files")

    def ingest(path, **options):
        result = store.ingest(args.kind, path, material=args.material, fluid=args.fluid,
                              fmt=args.fmt, supersedes=args.supersedes, **options)
        return output.ingested(path, result)
    return each_file(args, ingest)


def cmd_catalog(args: argparse.Namespace) -> int:
    """``wetclutch catalog``: list the datasets of a store, as a table or as JSON.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``store``, the filters ``kind``, ``material`` and ``fluid``,
        and ``json``.

    Returns
    -------
    int
        The exit code, 0.
    """
    store = Store(args.store)
    filters = [f"--{k}" for k in ("kind", "material", "fluid") if getattr(args, k)]
    if args.superseded:
        filters.append("--superseded")
    if (args.lineage or args.stale) and filters:
        raise InputError(f"{' '.join(filters)} filter the listing: not with "
                         f"{'--lineage' if args.lineage else '--stale'}")
    if args.reports and not args.stale:
        raise InputError("--reports goes with --stale (the reports count as products then)")
    if args.lineage:
        print(lineage_text(store, args.lineage, as_json=args.json))
        return 0
    if args.stale:
        # start-up time: the planner loads only for --stale
        from wetclutch.workflows import update

        tasks = update(store.root, reports=args.reports, dry_run=True, quiet=True).planned
        if args.json:
            print(json.dumps([{"product": t.name, "why": t.why} for t in tasks], indent=2))
        else:
            print("\n".join(f"{t.name}: {t.why}" for t in tasks) or "nothing is stale")
        return 0
    records = store.records(kind=args.kind, material=args.material, fluid=args.fluid,
                            superseded=args.superseded)
    print(json.dumps([r.to_json() for r in records], indent=2) if args.json
          else catalog_table(records))
    return 0


def lineage_text(store: Store, dataset_id: str, *, as_json: bool = False) -> str:
    """The tree of a dataset's parents and children (``catalog --lineage``).

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    dataset_id : str
        The dataset.
    as_json : bool
        JSON (``{"dataset", "parents", "children"}``, each entry with its depth) instead of
        an indented tree.

    Returns
    -------
    str
    """
    parents, children = store.lineage(dataset_id)
    root = store.record(dataset_id)

    def entry(depth: int, rec) -> dict:
        if isinstance(rec, str):
            return {"depth": depth, "id": rec, "in_store": False}
        return {"depth": depth, "id": rec.id, "kind": rec.kind,
                "label": rec.conditions.get("label") or Path(rec.source_file or "").name,
                "created": rec.created, "sha256": rec.dataset_sha256,
                "superseded_by": rec.superseded_by}

    if as_json:
        return json.dumps({"dataset": entry(0, root), "parents": [entry(*p) for p in parents],
                           "children": [entry(*c) for c in children]}, indent=2)

    def line(depth: int, rec) -> str:
        e = entry(depth, rec)
        if not e.get("kind"):
            return f"{'  ' * depth}{e['id']} (not in the store)"
        gone = f", superseded by {e['superseded_by']}" if e["superseded_by"] else ""
        return (f"{'  ' * depth}{e['id']}  {e['kind']}  {e['label'] or '-'}  {e['created']}  "
                f"sha256 {e['sha256'][:12]}{gone}")
    out = [line(0, root), "made from:"]
    out += [line(d, r) for d, r in parents] or ["  (lab data: made from no dataset)"]
    out += ["made into:"]
    out += [line(d, r) for d, r in children] or ["  (nothing made from it yet)"]
    return "\n".join(out)


def add_validate(sub) -> None:
    """Register ``wetclutch validate`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("validate", help="read, convert and validate lab files; writes nothing")
    add_read_options(p)
    p.set_defaults(func=cmd_validate)



def add_ingest(sub) -> None:
    """Register ``wetclutch ingest`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("ingest", help="store lab files (raw kept) and catalog them")
    add_read_options(p)
    p.add_argument("--store", required=True, metavar="DIR", help="store folder")
    p.add_argument("--material", required=True, help="friction material, e.g. bronze_normal")
    p.add_argument("--fluid", required=True,
                   help="fluid (use 'none' for topography/compression, the test fluid otherwise)")
    p.add_argument("--supersedes", metavar="ID", help="the file corrects the lab dataset ID: "
                   "that one stays in the store marked superseded, fits use the new one")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_ingest)



def add_catalog(sub) -> None:
    """Register ``wetclutch catalog`` on the command line's subparsers ``sub``."""
    p = sub.add_parser("catalog", help="list the datasets of a store")
    p.add_argument("--store", required=True, metavar="DIR")
    p.add_argument("--kind")
    p.add_argument("--material")
    p.add_argument("--fluid", help="pair-level datasets of this fluid plus the material-level "
                   "ones (topography, compression, permeability)")
    p.add_argument("--json", action="store_true", help="JSON list of records")
    p.add_argument("--superseded", action="store_true", help="also the datasets another "
                   "replaced (a corrected file's predecessor, an older fit)")
    shown = p.add_mutually_exclusive_group()
    shown.add_argument("--lineage", metavar="ID", help="the tree of what ID was made from and "
                       "what was made from it (kind, label, date, sha256)")
    shown.add_argument("--stale", action="store_true",
                       help="the products `wetclutch update` would redo, and why")
    p.add_argument("--reports", metavar="DIR", help="--stale: count the reports in DIR and "
                   "the comparison page as products")
    p.set_defaults(func=cmd_catalog)
