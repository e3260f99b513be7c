"""Keeping a store's promises: check it, rebuild its catalog, collect its garbage, remove and
relabel datasets (``wetclutch store check|rebuild|gc|remove|relabel``).

The catalog is the only thing a store trusts. ``check`` compares every row with its files and
every file with the rows; ``rebuild`` recreates the catalog from the datasets' own
``provenance`` attributes (the row each dataset carries); ``gc`` removes what a killed process
left (temporary files, orphans) once it is older than a grace period, never a catalogued file;
``remove`` takes the catalog row out first and the files after, so an interrupted removal leaves
orphans that ``gc`` finishes, never a row without its file.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import xarray as xr

from wetclutch.wcdata._catalog import TEMPORARY, Record, StoreError
from wetclutch.wcdata.readers._assemble import sha256_of

GRACE_S = 3600.0   # s: a file younger than this may belong to a process still writing it


@dataclass
class StoreCheck:
    """What a store check found (:meth:`wetclutch.wcdata.Store.check`).

    Parameters
    ----------
    damaged : list of str
        Rows whose dataset or raw file is missing or does not match its hash.
    orphans : list of str
        Files under ``datasets/`` and ``raw/`` that no row names.
    temporary : list of str
        Temporary files a killed write left.
    rows : int
        Catalog rows checked.
    """

    damaged: list[str] = field(default_factory=list)
    orphans: list[str] = field(default_factory=list)
    temporary: list[str] = field(default_factory=list)
    rows: int = 0

    @property
    def consistent(self) -> bool:
        """No damaged row and no orphan (temporary files are only garbage)."""
        return not self.damaged and not self.orphans

    def lines(self) -> list[str]:
        """One line per finding, then a summary line.

        Returns
        -------
        list of str
        """
        out = [f"damaged: {x}" for x in self.damaged]
        out += [f"orphan (not trusted): {x}" for x in self.orphans]
        out += [f"temporary (left by a killed write): {x}" for x in self.temporary]
        verdict = "consistent" if self.consistent else "INCONSISTENT"
        return [*out, f"{self.rows} catalogued datasets, {len(self.damaged)} damaged, "
                      f"{len(self.orphans)} orphans, {len(self.temporary)} temporary files: "
                      f"{verdict}"]


def check(store) -> StoreCheck:
    """Every catalog row against its files (existence and sha256), every file against the rows.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store (its catalog must be readable: see ``rebuild`` otherwise).

    Returns
    -------
    StoreCheck
    """
    return _findings(store, store.records(superseded=True))


def _findings(store, records: list[Record]) -> StoreCheck:
    found = StoreCheck()
    found.rows = len(records)
    known = set()
    for rec in records:
        known.add(Path(rec.path).name)
        if not Path(rec.path).is_file() or sha256_of(rec.path) != rec.dataset_sha256:
            found.damaged.append(f"{rec.id}: dataset file missing or damaged ({rec.path})")
        if rec.raw_path:
            known.add(Path(rec.raw_path).name)
            if not Path(rec.raw_path).is_file() or sha256_of(rec.raw_path) != rec.source_sha256:
                found.damaged.append(f"{rec.id}: raw copy missing or damaged ({rec.raw_path})")
    for f in store.catalog.data_files(temporary=True):
        rel = f"{f.parent.name}/{f.name}"
        if f.name.startswith(TEMPORARY):
            found.temporary.append(rel)
        elif f.name not in known:
            found.orphans.append(rel)
    return found


def gc(store, grace: float = GRACE_S) -> list[str]:
    """Remove temporary files and orphans older than ``grace`` seconds; never a file a catalog
    row names.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    grace : float
        Age [s] below which a file is left alone (a process may still be writing it).

    Returns
    -------
    list of str
        The files removed (``datasets/NAME`` or ``raw/NAME``).
    """
    # the store's write lock held throughout: no ingest can catalogue a file while it goes
    with store._transaction() as conn:
        records = store.catalog.query(conn)
        kept = store.catalog.data_files()
        if not records and kept:
            raise StoreError(f"the catalog lists no dataset but the store holds {len(kept)} "
                             "files: gc removes nothing from a store whose catalog may have "
                             "been lost (`wetclutch store rebuild`)", file=str(store.root))
        removed = [f"finished relabelling {rec.id}" for rec in records
                   if _finish_relabel(store, rec)]
        found = _findings(store, records)
        now = time.time()
        for rel in (*found.temporary, *found.orphans):
            f = store.root / rel
            try:
                if now - f.stat().st_mtime >= grace:
                    f.unlink()
                    removed.append(rel)
            except FileNotFoundError:   # another gc got there first
                continue
    return removed


def relabelled(store, rec: Record) -> Path:
    """Where a relabel writes a dataset's new file before its row commits (gc finishes it).

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    rec : Record
        The dataset's record.
    """
    return store.root / "datasets" / f"{TEMPORARY}relabel-{rec.id}.nc"


def _finish_relabel(store, rec: Record) -> bool:
    """A relabel killed after its row committed: the new file is moved into place."""
    new = relabelled(store, rec)
    if not new.is_file() or sha256_of(new) != rec.dataset_sha256:
        return False
    os.replace(new, rec.path)
    return True


def _row_of(path: Path, root: Path) -> Record:
    """A dataset's catalog row from its own ``provenance`` attribute (older datasets: from
    their attributes, the ingest's choices unknown)."""
    with xr.open_dataset(path) as ds:
        attrs = dict(ds.attrs)
    row = json.loads(attrs["provenance"]) if "provenance" in attrs else {
        "id": attrs.get("store_id", path.stem), "kind": attrs["kind"],
        "material": attrs["material"], "fluid": attrs["fluid"],
        "specimen": attrs.get("specimen"), "conditions": {},
        "source_file": attrs.get("source_file"), "source_sha256": attrs.get("source_sha256"),
        "reader": attrs.get("reader", "calibration"), "versions": {},
        "ingest_metadata": {}, "parents": json.loads(attrs.get("parents", "[]")),
        "created": attrs.get("created", "")}
    row.pop("material_level", None)
    sha = row.get("source_sha256")
    raw = next(iter(sorted((root / "raw").glob(f"{sha}*"))), None) if sha else None
    return Record(**row, path=str(path), raw_path=str(raw) if raw else None,
                  dataset_sha256=sha256_of(path))


def rebuild(store) -> list[str]:
    """Recreate the catalog from the datasets' own provenance; the old catalog, if any, is
    kept beside it as ``catalog.sqlite.damaged-TIME``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store whose catalog is missing, empty or damaged.

    Returns
    -------
    list of str
        One line per dataset catalogued again, and per file that could not be.

    Raises
    ------
    StoreError
        The catalog is readable (nothing to rebuild: ``store check`` says what is wrong).
    """
    try:
        store.records()
    except StoreError:
        pass
    else:
        raise StoreError("the catalog is readable: nothing to rebuild (`wetclutch store check` "
                         "lists what is wrong with it)", file=str(store.catalog.path))
    path = store.catalog.path
    lines, rows = [], {}
    for f in sorted((store.root / "datasets").glob("*.nc")):
        try:
            rec = _row_of(f, store.root)
        except (OSError, ValueError, KeyError, TypeError) as err:
            lines.append(f"not catalogued: datasets/{f.name} ({type(err).__name__}: {err})")
            continue
        if rec.id in rows:   # a copy of a dataset file: the one named by its id is it
            other = Path(rows[rec.id].path)
            extra = other if f.stem == rec.id else f
            lines.append(f"not catalogued: datasets/{extra.name} (another file of {rec.id}; "
                         "an orphan for gc)")
            if extra == f:
                continue
        rows[rec.id] = rec
    _mark_superseded(rows)
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    for extra in ("", "-wal", "-shm"):   # kept, not deleted: a rebuild never loses a byte
        old = Path(f"{path}{extra}")
        if old.exists():
            old.rename(old.with_name(f"{old.name}.damaged-{stamp}"))
    conn = store.catalog.connect(rebuild=True)   # schema and rows in one transaction
    try:
        conn.execute("BEGIN IMMEDIATE")
        store.catalog.create(conn)
        for rec in rows.values():
            store.catalog.insert(conn, rec)
            lines.append(f"catalogued: {rec.id}")
        conn.execute("COMMIT")
    finally:
        conn.close()
    return lines


def _mark_superseded(rows: dict[str, Record]) -> None:
    """``superseded_by`` again, from what the datasets say: a corrected lab file names the
    one it supersedes; of the fits of one slot, the newest is current."""
    for rec in sorted(rows.values(), key=lambda r: r.created):
        old = rows.get(rec.lineage.get("supersedes", ""))
        if old is not None:
            old.superseded_by = rec.id
    slots: dict[tuple, list[Record]] = {}
    for rec in rows.values():
        if "slot" in rec.lineage:
            slots.setdefault((rec.kind, rec.material, rec.fluid, rec.lineage["slot"]),
                             []).append(rec)
    for same in slots.values():
        *older, newest = sorted(same, key=lambda r: (r.created, r.id))
        for rec in older:
            rec.superseded_by = newest.id


def children(store, dataset_id: str) -> list[Record]:
    """The records whose ``parents`` (or lineage ``inputs``) name ``dataset_id``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    dataset_id : str
        The dataset id.
    """
    def named(parents) -> bool:
        return any((p.get("id") if isinstance(p, dict) else p) == dataset_id for p in parents)
    return [r for r in store.records(superseded=True)
            if named(r.parents + r.lineage.get("inputs", []))]


def remove(store, dataset_id: str, *, with_children: bool = False) -> list[str]:
    """Take ``dataset_id`` (and, with ``with_children``, what was made from it) out of the
    store: the catalog rows first, in one transaction, then the files; a raw copy stays while
    another dataset was ingested from it.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    dataset_id : str
        The dataset to remove.
    with_children : bool
        Remove the datasets made from it too (otherwise they refuse the removal).

    Returns
    -------
    list of str
        The ids removed.

    Raises
    ------
    StoreError
        No such dataset, or datasets made from it without ``with_children``.
    """
    target = store.record(dataset_id)
    direct = children(store, dataset_id)
    if direct and not with_children:
        raise StoreError(f"{dataset_id} has datasets made from it: "
                         f"{', '.join(c.id for c in direct)}; pass --with-children to remove "
                         "them too", file=str(store.root))
    doomed, queue = {target.id: target}, [target.id]
    while queue:
        for child in children(store, queue.pop()):
            if child.id not in doomed:
                doomed[child.id] = child
                queue.append(child.id)
    with store._transaction() as conn:
        for rid in doomed:
            conn.execute("DELETE FROM datasets WHERE id = ?", (rid,))
        still = {r.raw_path for r in store.catalog.query(conn) if r.raw_path}
    for rec in doomed.values():   # after the commit: an interruption leaves orphans for gc
        Path(rec.path).unlink(missing_ok=True)
        if rec.raw_path and rec.raw_path not in still:
            Path(rec.raw_path).unlink(missing_ok=True)
    return list(doomed)
