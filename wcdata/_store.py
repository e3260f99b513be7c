"""The store: raw files kept verbatim, canonical netCDF written atomically, and the catalog.

Layout of a store folder::

    catalog.sqlite          the catalog (catalog.py); the only source of trust
    raw/<sha256><suffix>    every ingested lab file, byte for byte, read-only
    datasets/<id>.nc        canonical (or fitted) datasets

Nothing is overwritten: a raw file is named by its hash, a lab dataset's id by the hash of its
source, a fitted dataset's by the hash of its inputs, settings and algorithm version
(``_lineage``), and files reach their final names by ``os.replace`` from a temporary file in
the same folder. A corrected lab file supersedes its predecessor, which stays in the store.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sqlite3
import stat
import tempfile
import unicodedata
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib.metadata import version
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch.wcdata import _maintenance as maintenance
from wetclutch.wcdata._catalog import (
    STORE_SCHEMA_VERSION,
    TEMPORARY,
    Catalog,
    Record,
    StoreError,
)
from wetclutch.wcdata._errors import InputError, ValidationError
from wetclutch.wcdata._lineage import content_key, data_digest, slot_key
from wetclutch.wcdata._paths import regular_file
from wetclutch.wcdata._schema import KINDS, PROTECTED_ATTRS
from wetclutch.wcdata._units import split_quantity
from wetclutch.wcdata._version import __version__
from wetclutch.wcdata.readers import guess_format, read
from wetclutch.wcdata.readers._assemble import sha256_of


@dataclass
class IngestResult:
    """What :meth:`wetclutch.wcdata.Store.ingest` did.

    Parameters
    ----------
    record : Record
        The catalog record of the dataset (the earlier one when unchanged).
    status : str
        ``"ingested"``; ``"unchanged"`` when the file was already in the store with the same
        metadata; ``"repaired"`` when it was, and its bytes mended a rotten raw copy or
        dataset file.
    notice : str
        What the reading says besides (a flag that overrode the file's own value), or ``""``.
    """

    record: Record
    status: str
    notice: str = ""


def _versions() -> dict:
    libs = ("numpy", "xarray", "netCDF4", "pandas", "pint", "SurfaceTopography")
    out = {"wetclutch": __version__}
    for lib in libs:
        try:
            out[lib] = version(lib)
        except Exception:  # a library that is not installed is simply not recorded
            continue
    return out


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_target(dst: str | Path, suffix: str = "") -> Iterator[Path]:
    """A temporary file beside ``dst`` to write to; it replaces ``dst`` (synced to disk) when
    the block ends, and is removed if the block raises, leaving ``dst`` as it was.

    Parameters
    ----------
    dst : str or Path
        The target file; its folder must exist.
    suffix : str, optional
        The temporary file's suffix (for tools that go by it).

    Yields
    ------
    pathlib.Path
        The temporary file (created empty).
    """
    dst = Path(dst)
    fd, tmp = tempfile.mkstemp(prefix=TEMPORARY, suffix=suffix, dir=dst.parent)
    os.close(fd)
    # mkstemp makes the file 0600 whatever the umask: a store shared by a group honours it
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, dst)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_dir(dst.parent)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


READ_ONLY = stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH
JOINERS = "\u200c\u200d"   # ZWNJ, ZWJ: format characters Persian and Indic names are written with


def write_netcdf_atomic(ds: xr.Dataset, dst: str | Path) -> str:
    """Write ``ds`` to ``dst`` through a temporary file in the same folder; return its sha256.

    A failed write leaves ``dst`` as it was (``to_netcdf`` can truncate its target).

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset; numeric arrays are written zlib-compressed (level 4) with netCDF4.
    dst : str or Path
        The target file; its folder is created when missing.

    Returns
    -------
    str
        The sha256 hex digest of the written file.
    """
    dst = Path(dst)
    dst.parent.mkdir(parents=True, exist_ok=True)
    encoding = {name: {"zlib": True, "complevel": 4} for name, var in ds.variables.items()
                if var.dtype.kind in "fiu" and var.ndim}
    with atomic_target(dst, ".nc") as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        digest = sha256_of(tmp)
    return digest


def write_text_atomic(text: str, dst: str | Path) -> None:
    """Write ``text`` to ``dst`` through a temporary file in the same folder (a failed write
    leaves ``dst`` as it was).

    Parameters
    ----------
    text : str
        The contents (UTF-8).
    dst : str or Path
        The target file; its folder must exist.
    """
    with atomic_target(dst) as tmp:
        tmp.write_text(text, encoding="utf-8")


def open_dataset(path: str | Path, kind: str | tuple[str, ...], *,
                 option: str | None = None) -> xr.Dataset:
    """A stored or fitted dataset file, checked to be of ``kind``; its sha256 in
    ``attrs["sha256"]`` (a simulation records which file it used).

    Parameters
    ----------
    path : str or Path
        A netCDF file written by wetclutch (a store's ``datasets/<id>.nc``, a ``--out`` file).
    kind : str or tuple of str
        The dataset kind(s) accepted (``"friction_surface"``, ``"topography"``, ...).
    option : str, optional
        The command-line option that named the file, for the message.

    Raises
    ------
    InputError
        Naming the file (and the option): unreadable, or of another kind.
    """
    kinds = (kind,) if isinstance(kind, str) else tuple(kind)
    prefix = f"{option}: " if option else ""
    try:
        ds = xr.load_dataset(path)
    except (OSError, ValueError) as err:
        raise InputError(f"{prefix}cannot read the dataset ({err})", file=str(path)) from None
    if ds.attrs.get("kind") not in kinds:
        raise InputError(f"{prefix}not a {' or '.join(kinds)} dataset (kind "
                         f"{ds.attrs.get('kind')!r})", file=str(path))
    ds.attrs["sha256"] = sha256_of(path)
    return ds


def conditions_of(ds: xr.Dataset) -> dict:
    """Test conditions worth filtering on: value ranges of the schema variables, key attrs.

    Parameters
    ----------
    ds : xarray.Dataset
        A canonical lab dataset (its ``kind`` a schema kind).

    Returns
    -------
    dict
        ``[min, max, units]`` per schema variable with finite values (except ``x``, ``y``,
        ``run``), the schema attributes present, ``runs`` (number of runs) when the dataset has
        runs, and the size of every dimension.
    """
    kind = KINDS[ds.attrs["kind"]]
    out: dict = {}
    for spec in kind.variables:
        if spec.name in ds.variables and spec.name not in ("x", "y", "run"):
            values = np.asarray(ds[spec.name].values, dtype=float)
            if np.isfinite(values).any():
                out[spec.name] = [float(np.nanmin(values)), float(np.nanmax(values)),
                                  ds[spec.name].attrs["units"]]
    for spec in kind.attrs:
        if spec.name in ds.attrs:
            value = ds.attrs[spec.name]
            out[spec.name] = value.item() if isinstance(value, np.generic) else value
    if "run" in ds.coords:
        out["runs"] = int(np.unique(ds["run"].values).size)
    out.update({d: int(n) for d, n in ds.sizes.items()})
    return out


def _check_request(path: Path, attrs: dict, material: str, fluid: str) -> None:
    """Refuse, before anything is read: provenance given as an attribute, a name with control
    characters, a path that is not a regular file (a FIFO would block the read forever)."""
    forged = sorted(set(attrs) & set(PROTECTED_ATTRS))
    if forged:
        raise InputError(f"--attr {forged[0]}: provenance is the store's (from the file's bytes "
                         "and the reading), not an attribute to give", file=str(path))
    for what, name in (("material", material), ("fluid", fluid)):
        check_name(name, what)
    regular_file(path)


def check_name(name: str, what: str) -> str:
    """A material, fluid or label as a store keeps it: printable, one line.

    Parameters
    ----------
    name : str
        The name given.
    what : str
        What it names (``"material"``), for the message.

    Returns
    -------
    str
        ``name``, unchanged.

    Raises
    ------
    InputError
        An empty name, one with a control character (newline, tab, NUL...) that would
        print false rows in the catalog, or one with a path separator.
    """
    bad = [c for c in name if unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp")
           and c not in JOINERS]
    if not name.strip() or bad:
        shown = f"holds {bad[0]!r}" if bad else "is empty"
        raise InputError(f"{what} {name!r} {shown}: names are one printable line")
    if what != "label" and ("/" in name or "\\" in name):   # a pair's report is named after it
        raise InputError(f"{what} {name!r} holds a path separator: names become file names")
    return name


def _renamed(err: InputError, copy: Path, path: Path) -> InputError:
    """A reader's error about the staged copy, naming the user's file instead."""
    err.problem = err.problem.replace(str(copy), str(path)).replace(copy.name, path.name)
    if err.file and Path(err.file).name == copy.name:
        err.file = str(path)
    err.args = (err._format(),)
    if isinstance(err, ValidationError):
        err.problems = [p.replace(copy.name, path.name) for p in err.problems]
    return err


def _keep(copy: Path, raw: Path) -> None:
    """The staged copy kept as the raw file, read-only, through a temporary of its own."""
    with atomic_target(raw) as tmp:
        shutil.copyfile(copy, tmp)
        os.chmod(tmp, READ_ONLY & ~_umask())


def _ingest_metadata(ds: xr.Dataset, kind: str, material: str, fluid: str, fmt: str,
                     attrs: dict, mapping: dict, units: dict, constants: dict,
                     range_check: bool) -> dict:
    """What an ingest chose (the catalog's ``ingest_metadata``): equal choices on the same
    bytes are the same ingest."""
    metadata = {"kind": kind, "material": material, "fluid": fluid, "format": fmt,
                "attrs": attrs, "mapping": mapping}
    # constants as quantities ("23degC" and "23 degC" are the same), the profile by content
    constants = {k: " ".join(map(str, split_quantity(v) or (v,))).strip()
                 for k, v in constants.items()}
    metadata.update({k: v for k, v in (("units", units), ("constants", constants)) if v})
    if not range_check:
        metadata["range_check"] = "off"
    for key in ("units_assumed", "profile_sha256"):
        if key in ds.attrs:
            metadata[key] = ds.attrs[key]
    return metadata


def _notice(ds: xr.Dataset) -> str:
    changed = json.loads(ds.attrs.get("overridden", "{}"))
    return "; ".join(f"the file's own {k} {v['file']!r} overridden by {v['given']!r}"
                     for k, v in sorted(changed.items()))


def provenance_of(record: Record) -> str:
    """The catalog row a dataset carries (its ``provenance`` attribute, JSON), without its path
    and hash: the catalog can be rebuilt from the datasets alone (``store rebuild``).

    Parameters
    ----------
    record : Record
        The dataset's catalog record.
    """
    row = record.to_json()
    # superseded_by changes after the file is written: a rebuild derives it again
    for key in ("path", "raw_path", "dataset_sha256", "material_level", "superseded_by"):
        row.pop(key, None)
    return json.dumps(row, sort_keys=True)


class Store:
    """A folder of lab and fitted datasets with its catalog.

    Parameters
    ----------
    root : str or Path
        The store folder; created on first write.

    Examples
    --------
    >>> store = Store("lab-store")                                          # doctest: +SKIP
    >>> store.ingest("pin_on_disc", "sweep.csv", material="bronze_normal",
    ...              fluid="lsc_fluid").status                              # doctest: +SKIP
    'ingested'
    >>> [r.id for r in store.records(kind="pin_on_disc")]                    # doctest: +SKIP
    """

    def __init__(self, root: str | Path):
        self.root = Path(root).resolve()
        self.catalog = Catalog(self.root)

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One catalog write transaction, holding the store's write lock (BEGIN IMMEDIATE)."""
        conn = self._connect(create=True)
        try:
            conn.execute("BEGIN IMMEDIATE")
            try:
                yield conn
            except BaseException:
                conn.execute("ROLLBACK")
                raise
            conn.execute("COMMIT")
        finally:
            conn.close()

    def _connect(self, create: bool):
        if create:
            for sub in ("raw", "datasets"):
                (self.root / sub).mkdir(parents=True, exist_ok=True)
        return self.catalog.connect(create=create)

    # -- reading --------------------------------------------------------------------------
    def records(self, *, kind: str | None = None, material: str | None = None,
                fluid: str | None = None, superseded: bool = False) -> list[Record]:
        """Catalog records matching the filters; with ``fluid``, the material-level datasets
        (topography, compression, permeability and their fits) of the material are included.
        A dataset another replaced (``superseded_by``) is left out unless ``superseded``.

        Parameters
        ----------
        kind : str, optional
            Keep only datasets of this kind.
        material : str, optional
            Keep only datasets of this material.
        fluid : str, optional
            Keep only datasets of this fluid, and the material-level ones.
        superseded : bool, optional
            Include the superseded datasets (a corrected file's predecessor, an older fit).

        Returns
        -------
        list of Record
            Ordered by kind, material, fluid, creation time and id.

        Raises
        ------
        StoreError
            There is no store (no catalog) at the root.
        """
        conn = self._connect(create=False)
        try:
            return self.catalog.query(conn, kind=kind, material=material, fluid=fluid,
                                      superseded=superseded)
        finally:
            conn.close()

    def record(self, dataset_id: str) -> Record:
        """The catalog record of ``dataset_id``.

        Parameters
        ----------
        dataset_id : str
            The dataset id (``"pin_on_disc-0123456789abcdef"``).

        Raises
        ------
        StoreError
            There is no store here, or no dataset with that id.
        """
        conn = self._connect(create=False)
        try:
            rec = self.catalog.get(conn, dataset_id)
        finally:
            conn.close()
        if rec is None:
            raise StoreError(f"no dataset with id {dataset_id!r}", file=str(self.root))
        return rec

    def open(self, dataset_id: str) -> xr.Dataset:
        """The dataset ``dataset_id``, loaded into memory after checking its hash.

        Parameters
        ----------
        dataset_id : str
            The dataset id.

        Returns
        -------
        xarray.Dataset
            The dataset, fully loaded (the file is closed).

        Raises
        ------
        StoreError
            No such dataset, or its file is missing or does not match the catalog's hash.
        """
        rec = self.record(dataset_id)
        path = Path(rec.path)
        if not path.is_file() or sha256_of(path) != rec.dataset_sha256:
            raise StoreError(f"dataset {dataset_id!r} is missing or damaged (hash mismatch)",
                             file=str(path))
        with xr.open_dataset(path) as ds:
            return ds.load()

    def open_all(self, **query) -> list[xr.Dataset]:
        """Every dataset matching ``records(**query)``, opened.

        Parameters
        ----------
        **query
            The filters of :meth:`wetclutch.wcdata.Store.records` (``kind``, ``material``,
            ``fluid``).

        Returns
        -------
        list of xarray.Dataset
            In the order of the records.
        """
        return [self.open(r.id) for r in self.records(**query)]

    def verify(self) -> list[str]:
        """Problems found: damaged or missing datasets and raw files, orphans (files with no
        catalog row, e.g. left by a crash between writing and committing) and temporary files
        a killed write left (:meth:`check`).

        Returns
        -------
        list of str
            One line per problem; empty for a consistent store without garbage.
        """
        return self.check().lines()[:-1]

    def check(self):
        """Every catalog row against its files, every file against the rows
        (``wetclutch store check``; ``wetclutch.wcdata._maintenance.check``).

        Returns
        -------
        StoreCheck
            The damaged rows, orphans and temporary files.
        """
        return maintenance.check(self)

    def gc(self, grace: float = maintenance.GRACE_S) -> list[str]:
        """Remove temporary files and orphans older than ``grace`` [s], never a catalogued
        file (``wetclutch store gc``).

        Parameters
        ----------
        grace : float
            Age [s] below which a file is left alone.

        Returns
        -------
        list of str
            The files removed.
        """
        return maintenance.gc(self, grace)

    def rebuild(self) -> list[str]:
        """Recreate a missing, empty or damaged catalog from the datasets' own provenance
        (``wetclutch store rebuild``).

        Returns
        -------
        list of str
            What was catalogued, and what could not be.
        """
        return maintenance.rebuild(self)

    def migrate(self) -> tuple[int, int]:
        """Bring the catalog's schema up to date (``wetclutch store migrate``; a write does it
        too): version 2 added lineage and ``superseded_by``.

        Returns
        -------
        (int, int)
            The schema version before and after.

        Raises
        ------
        StoreError
            No store here, or a catalog newer than this wetclutch.
        """
        conn = self._connect(create=False)   # checks the store and its version
        try:
            before = conn.execute("PRAGMA user_version").fetchone()[0]
            if before < STORE_SCHEMA_VERSION:
                self.catalog.migrate(conn)
            return before, conn.execute("PRAGMA user_version").fetchone()[0]
        finally:
            conn.close()

    def remove(self, dataset_id: str, *, with_children: bool = False) -> list[str]:
        """Remove a dataset (catalog row first, files after; ``wetclutch store remove``).

        Parameters
        ----------
        dataset_id : str
            The dataset to remove.
        with_children : bool
            Remove the datasets made from it too; without it they refuse the removal.

        Returns
        -------
        list of str
            The ids removed.
        """
        return maintenance.remove(self, dataset_id, with_children=with_children)

    def relabel(self, dataset_id: str, label: str) -> Record:
        """Give a fitted dataset a label (``wetclutch store relabel``): its ``label``
        attribute and catalog condition; the file is rewritten atomically and its row updated
        in one transaction.

        Parameters
        ----------
        dataset_id : str
            A fitted dataset's id.
        label : str
            The label.

        Returns
        -------
        Record
            The updated record.

        Raises
        ------
        StoreError
            No such dataset, or a lab dataset (its name is its source file).
        """
        check_name(label, "label")
        rec = self.record(dataset_id)
        if rec.source_file:
            raise StoreError(f"{dataset_id} is lab data, named by its source file; labels are "
                             "for fitted datasets", file=str(self.root))
        ds = self.open(dataset_id)
        rec.conditions = {**rec.conditions, "label": label}
        ds.attrs["label"] = label
        ds.attrs["provenance"] = provenance_of(rec)
        # the new file beside the old, the row next, the file last: killed in between, gc
        # moves the new file in (its hash is the row's)
        new = maintenance.relabelled(self, rec)
        rec.dataset_sha256 = write_netcdf_atomic(ds, new)
        with self._transaction() as conn:
            conn.execute("UPDATE datasets SET conditions = ?, dataset_sha256 = ? WHERE id = ?",
                         (json.dumps(rec.conditions, sort_keys=True), rec.dataset_sha256,
                          rec.id))
        os.replace(new, rec.path)
        return rec

    # -- writing --------------------------------------------------------------------------
    def ingest(self, kind: str, path: str | Path, *, material: str, fluid: str,
               fmt: str | None = None, attrs: dict[str, str] | None = None,
               mapping: dict[str, str] | None = None, units: dict[str, str] | None = None,
               constants: dict[str, str] | None = None, range_check: bool = True,
               confirm_units: bool = False, consistency_check: bool = True,
               supersedes: str | None = None) -> IngestResult:
        """Read, validate and store a lab file; a no-op when it is already in the store.

        The raw file is copied verbatim under its sha256, the canonical dataset written
        atomically and recorded in one catalog transaction.

        Parameters
        ----------
        kind : str
            The schema kind of the file (``"pin_on_disc"``...).
        path : str or Path
            The lab file.
        material, fluid : str
            The pair the data belongs to (``fluid`` ``"none"`` for dry material tests).
        fmt : str, optional
            Reader format; guessed from the suffix when omitted.
        attrs : dict, optional
            Attributes the file lacks or gets wrong (``{"pin_diameter": "3 mm"}``), as for
            :func:`wetclutch.wcdata.readers.read`.
        mapping : dict, optional
            ``{canonical_name: column_header}`` for headers the readers do not recognise.
        units : dict, optional
            ``{column: unit}`` for columns without a unit or with a wrong one (``--unit``).
        constants : dict, optional
            ``{canonical_name: "23 degC"}``: constant channels the rig does not log
            (``--const``).
        range_check : bool, optional
            Refuse values outside the plausible ranges (default; ``--no-range-check``).
        confirm_units : bool, optional
            Accept the units a vendor profile assumes (:func:`wetclutch.wcdata.read`).
        consistency_check : bool, optional
            Refuse channels that disagree with those they follow from (mu with the forces,
            pressure with load and area, speed with rpm and radius, energy with power); False:
            ``--no-consistency-check``, recorded in the provenance.
        supersedes : str, optional
            The id of the lab dataset this file corrects (``--supersedes``): it stays in the
            store marked ``superseded_by`` the new one, and fits use the new one. The same
            bytes may then come with other metadata (a corrected setting).

        Returns
        -------
        IngestResult
            The record and whether the file was ingested or was already there.

        Raises
        ------
        InputError
            The file is bad (nothing in the store changes).
        StoreError
            The same file was ingested before with different metadata (and does not
            supersede that dataset), or ``supersedes`` names no current lab dataset.
        """
        path = Path(path)
        attrs = dict(attrs or {})
        _check_request(path, attrs, material, fluid)
        mapping = dict(mapping or {})
        units, constants = dict(units or {}), dict(constants or {})
        fmt = fmt or guess_format(kind, path)
        if self.catalog.path.exists() or self.catalog.data_files():
            self._connect(create=False).close()   # checked before anything is written
        if supersedes is not None:
            self._check_supersedes(supersedes)
        with self._staged(path) as (copy, sha):
            try:
                ds = read(kind, copy, fmt=fmt, attrs={**attrs, "material": material,
                                                      "fluid": fluid},
                          mapping=mapping, units=units, constants=constants,
                          range_check=range_check, confirm_units=confirm_units,
                          consistency_check=consistency_check)
            except InputError as err:
                raise _renamed(err, copy, path) from None
            ds.attrs["source_file"] = str(path.resolve())
            ds.attrs["history"] = str(ds.attrs["history"]).replace(copy.name, path.name)
            metadata = _ingest_metadata(ds, kind, material, fluid, fmt, attrs, mapping, units,
                                        constants, range_check)
            if not consistency_check:
                metadata["consistency_check"] = "off"
            with self._transaction() as conn:
                return self._ingest_locked(conn, ds, path, copy, f"{kind}-{sha[:16]}",
                                           metadata, supersedes)

    def _check_supersedes(self, old_id: str) -> Record:
        old = self.record(old_id)
        if old.source_sha256 is None:
            raise StoreError(f"--supersedes {old_id}: a fitted dataset; a lab file supersedes "
                             "lab data (fits are redone by `wetclutch update`)",
                             file=str(self.root))
        if old.superseded_by:
            raise StoreError(f"--supersedes {old_id}: it was superseded by "
                             f"{old.superseded_by} already; supersede that one",
                             file=str(self.root))
        return old

    def _supersede(self, conn, old_id: str, new_id: str) -> None:
        """Mark ``old_id`` replaced by ``new_id`` and ``new_id`` current (it may be an
        earlier version coming back)."""
        if old_id == new_id:
            return
        conn.execute("UPDATE datasets SET superseded_by = ? WHERE id = ?", (new_id, old_id))
        conn.execute("UPDATE datasets SET superseded_by = NULL WHERE id = ?", (new_id,))

    @contextmanager
    def _staged(self, path: Path) -> Iterator[tuple[Path, str]]:
        """The source read once, into a temporary copy in ``raw/`` hashed as it is written:
        the copy is what is parsed and kept, so a file rewritten during the ingest cannot
        give a dataset that differs from its raw copy."""
        digest = hashlib.sha256()
        # in the store (the same disk as the raw copy it becomes), or where a refused file
        # leaves no store behind
        raw = self.root / "raw"
        fd, name = tempfile.mkstemp(prefix=TEMPORARY, suffix=path.suffix,
                                    dir=raw if raw.is_dir() else None)
        copy = Path(name)
        try:
            with open(fd, "wb") as out, open(path, "rb") as src:
                while chunk := src.read(1 << 20):
                    digest.update(chunk)
                    out.write(chunk)
                out.flush()
                os.fsync(out.fileno())
            yield copy, digest.hexdigest()
        finally:
            copy.unlink(missing_ok=True)

    def _ingest_locked(self, conn, ds: xr.Dataset, path: Path, copy: Path, dataset_id: str,
                       metadata: dict, supersedes: str | None = None) -> IngestResult:
        sha = ds.attrs["source_sha256"]
        raw = self.root / "raw" / f"{sha}{path.suffix.lower()}"
        if supersedes is not None:   # again under the write lock: another may have won
            old = self.catalog.get(conn, supersedes)
            if old is None or old.superseded_by:
                raise StoreError(f"--supersedes {supersedes}: "
                                 + ("no such dataset" if old is None else
                                    f"it was superseded by {old.superseded_by} meanwhile"),
                                 file=str(path))
        same = self.catalog.by_source(conn, sha)
        for old in same:
            if old.ingest_metadata == json.loads(json.dumps(metadata, sort_keys=True)):
                status = self._repaired(conn, old, ds, copy, raw)
                if supersedes is not None and supersedes != old.id:
                    self._supersede(conn, supersedes, old.id)
                    old = self.catalog.get(conn, old.id)
                return IngestResult(old, status, _notice(ds))
        if same and supersedes is None:
            old = same[-1]
            diff = sorted(k for k in metadata if old.ingest_metadata.get(k) != metadata[k])
            details = "; ".join(f"{k}: stored {old.ingest_metadata.get(k)!r}, now "
                                f"{metadata[k]!r}" for k in diff)
            raise StoreError(f"already ingested as {old.id} with different metadata ({details}); "
                             f"a correction: --supersedes {old.id}", file=str(path))
        if same:   # the same bytes read with other metadata: named by both
            key = content_key(ds.attrs["kind"], metadata["material"], metadata["fluid"],
                              [{"id": sha, "sha256": sha}], metadata, 0)
            dataset_id = f"{ds.attrs['kind']}-{key[:16]}"
        # an existing raw copy is reused only with the right bytes (an orphan may be anything)
        written = [] if raw.is_file() and sha256_of(raw) == sha else [raw]
        target = self.root / "datasets" / f"{dataset_id}.nc"
        try:
            if written:
                _keep(copy, raw)
            record = Record(
                id=dataset_id, kind=ds.attrs["kind"], material=metadata["material"],
                fluid=metadata["fluid"], specimen=ds.attrs.get("specimen"),
                conditions=conditions_of(ds), source_file=str(path.resolve()),
                source_sha256=sha, raw_path=str(raw), path=str(target), dataset_sha256="",
                reader=ds.attrs["reader"], versions=_versions(), ingest_metadata=metadata,
                parents=[], created=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
                lineage={"supersedes": supersedes} if supersedes else {})
            ds.attrs["store_id"] = dataset_id
            ds.attrs["provenance"] = provenance_of(record)
            written.append(target)
            record.dataset_sha256 = write_netcdf_atomic(ds, target)
            self.catalog.insert(conn, record)
            if supersedes is not None:
                self._supersede(conn, supersedes, dataset_id)
        except BaseException:
            for f in written:   # a failed ingest removes what it wrote
                f.unlink(missing_ok=True)
            raise
        return IngestResult(record, "ingested", _notice(ds))

    def _repaired(self, conn, old: Record, ds: xr.Dataset, copy: Path, raw: Path) -> str:
        """``"unchanged"``, or ``"repaired"`` when the same bytes mended a rotten raw copy or
        dataset file of the earlier ingest (the reading is the same: its row is kept)."""
        mended = False
        if not raw.is_file() or sha256_of(raw) != old.source_sha256:
            _keep(copy, raw)
            mended = True
        if not Path(old.path).is_file() or sha256_of(old.path) != old.dataset_sha256:
            ds.attrs["store_id"] = old.id
            ds.attrs["provenance"] = provenance_of(old)
            digest = write_netcdf_atomic(ds, old.path)
            conn.execute("UPDATE datasets SET dataset_sha256 = ? WHERE id = ?", (digest, old.id))
            mended = True
        return "repaired" if mended else "unchanged"

    def add(self, ds: xr.Dataset) -> Record:
        """Store a fitted (derived) dataset under its content-addressed id, and make it the
        current one of its slot; the dataset gets ``store_id``.

        The id is the kind and the hash of the inputs (the ``inputs`` attribute, JSON
        ``[{"id", ...}]``, else the ``parents``; each input named by its ``content_sha256``), the
        ``settings`` attribute (JSON; without it, the dataset's own values) and the
        ``algorithm_version`` attribute (0 without it). A dataset with that id already in the
        store is not written again: its record is returned (made current again if a newer
        one of the slot had replaced it). Another current dataset of the same kind, pair and
        settings is marked ``superseded_by`` this one.

        Parameters
        ----------
        ds : xarray.Dataset
            The fitted dataset, with attributes ``kind``, ``material``, ``fluid`` and
            ``parents`` (JSON), and ``units`` and ``long_name`` on every variable.

        Returns
        -------
        Record
            Its catalog record (the existing one when the same inputs made it before).

        Raises
        ------
        ValidationError
            An attribute or a variable's ``units`` or ``long_name`` is missing.
        """
        problems = [f"attribute {a!r} is missing" for a in ("kind", "material", "fluid",
                                                            "parents") if a not in ds.attrs]
        problems += [f"variable {name!r} has no units or long_name"
                     for name, var in ds.variables.items()
                     if "units" not in var.attrs or "long_name" not in var.attrs]
        if problems:
            raise ValidationError(problems)
        kind, material, fluid = (ds.attrs[k] for k in ("kind", "material", "fluid"))
        parents = json.loads(ds.attrs["parents"])
        declared = json.loads(ds.attrs["inputs"]) if "inputs" in ds.attrs else parents
        settings = (json.loads(ds.attrs["settings"]) if "settings" in ds.attrs
                    else {"content": data_digest(ds)})
        version = int(ds.attrs.get("algorithm_version", 0))
        with self._transaction() as conn:
            inputs = [self._input(conn, p) for p in declared]
            key = content_key(kind, material, fluid, inputs, settings, version)
            dataset_id = f"{kind}-{key[:16]}"
            ds.attrs["store_id"] = dataset_id
            lineage = {"inputs": inputs, "settings": settings, "algorithm_version": version,
                       "key": key, "slot": slot_key(kind, material, fluid, settings)}
            existing = self.catalog.get(conn, dataset_id)
            if existing is not None and Path(existing.path).is_file() and \
                    sha256_of(existing.path) == existing.dataset_sha256:
                self._current(conn, existing)
                return self.catalog.get(conn, dataset_id)
            target = self.root / "datasets" / f"{dataset_id}.nc"
            record = Record(
                id=dataset_id, kind=kind, material=material, fluid=fluid,
                specimen=ds.attrs.get("specimen"),
                conditions={k: ds.attrs[k] for k in ("pressure", "v_min", "v_max", "T_min",
                                                     "T_max", "p_min", "p_max", "sweep",
                                                     "label")
                            if k in ds.attrs},
                source_file=None, source_sha256=None, raw_path=None, path=str(target),
                dataset_sha256="", reader=ds.attrs.get("reader", "calibration"),
                versions=_versions(), ingest_metadata={}, parents=parents,
                created=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"), lineage=lineage)
            ds.attrs["provenance"] = provenance_of(record)
            try:
                record.dataset_sha256 = write_netcdf_atomic(ds, target)
                if existing is not None:   # its file was damaged: written again, same row
                    conn.execute("UPDATE datasets SET dataset_sha256 = ? WHERE id = ?",
                                 (record.dataset_sha256, dataset_id))
                else:
                    self.catalog.insert(conn, record)
                self._current(conn, record)
            except BaseException:
                if existing is None:
                    target.unlink(missing_ok=True)
                raise
        return record

    def product(self, kind: str, material: str, fluid: str, inputs: list[Record],
                settings: dict, version: int, compute: Callable[[], xr.Dataset], *,
                label: str = "") -> xr.Dataset:
        """The stored product of these inputs and settings; computed and stored when the store
        does not hold it (a simulation a report shows, made once for its inputs).

        Parameters
        ----------
        kind : str
            The product's kind (``"simulation"``...).
        material, fluid : str
            Its pair.
        inputs : list of Record
            The stored datasets it is computed from.
        settings : dict
            The options that make it (JSON-serialisable).
        version : int
            The algorithm version of the kind.
        compute : callable
            Makes the dataset (``units`` and ``long_name`` on every variable) when it is
            missing.
        label : str, optional
            What it is, for the catalog (``"axisym on rig_trace-..., rig preset"``).

        Returns
        -------
        xarray.Dataset
            The stored dataset, with its ``store_id``.
        """
        refs = [{"id": r.id, "sha256": r.content_sha256} for r in inputs]
        product_id = f"{kind}-{content_key(kind, material, fluid, refs, settings, version)[:16]}"
        try:
            return self.open(product_id)
        except StoreError:   # not made yet (or damaged: made again)
            pass
        ds = compute()
        ds.attrs.update(kind=kind, material=material, fluid=fluid, parents=json.dumps(refs),
                        settings=json.dumps(settings, sort_keys=True),
                        algorithm_version=int(version))
        ds.attrs.pop("inputs", None)
        if label:
            ds.attrs["label"] = label
        self.add(ds)
        return ds

    def _input(self, conn, parent: dict | str) -> dict:
        """``{"id", "sha256"}`` of an input: its catalog hash when it is in the store."""
        pid = parent.get("id") if isinstance(parent, dict) else parent
        rec = self.catalog.get(conn, str(pid))
        if rec is not None:
            return {"id": rec.id, "sha256": rec.content_sha256}
        given = parent if isinstance(parent, dict) else {}
        return {"id": pid, "sha256": given.get("sha256", given.get("source_sha256"))}

    def _current(self, conn, record: Record) -> None:
        """``record`` becomes the current dataset of its slot; the slot's others are marked
        superseded by it."""
        conn.execute("UPDATE datasets SET superseded_by = ? WHERE kind = ? AND material = ? "
                     "AND fluid = ? AND json_extract(lineage, '$.slot') = ? AND id != ? AND "
                     "superseded_by IS NULL",
                     (record.id, record.kind, record.material, record.fluid,
                      record.lineage["slot"], record.id))
        conn.execute("UPDATE datasets SET superseded_by = NULL WHERE id = ?", (record.id,))

    def lineage(self, dataset_id: str) -> tuple[list[tuple[int, Record | str]],
                                                list[tuple[int, Record]]]:
        """The ancestry and the descendants of a dataset.

        Parameters
        ----------
        dataset_id : str
            The dataset id.

        Returns
        -------
        parents : list of (int, Record or str)
            Depth-first, with the depth (1: a direct input); an input not in the store is
            its id.
        children : list of (int, Record)
            The datasets made from it, depth-first with the depth.

        Raises
        ------
        StoreError
            No dataset with that id.
        """
        root = self.record(dataset_id)
        every = {r.id: r for r in self.records(superseded=True)}
        made_from: dict[str, list[str]] = {}
        for rec in every.values():
            for p in _inputs_of(rec):
                made_from.setdefault(p, []).append(rec.id)

        def up(rec: Record, depth: int, seen: frozenset) -> list:
            out = []
            for pid in _inputs_of(rec):
                parent = every.get(pid)
                out.append((depth, parent or pid))
                if parent is not None and pid not in seen:
                    out += up(parent, depth + 1, seen | {pid})
            return out

        def down(rid: str, depth: int, seen: frozenset) -> list:
            out = []
            for cid in sorted(set(made_from.get(rid, []))):
                out.append((depth, every[cid]))
                if cid not in seen:
                    out += down(cid, depth + 1, seen | {cid})
            return out

        return up(root, 1, frozenset({root.id})), down(root.id, 1, frozenset({root.id}))


def _inputs_of(rec: Record) -> list[str]:
    """The ids a dataset was made from: its lineage inputs, else its parents."""
    given = rec.lineage.get("inputs") or rec.parents
    return list(dict.fromkeys(str(p.get("id") if isinstance(p, dict) else p) for p in given))
