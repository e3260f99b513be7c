"""The SQLite catalog of a store: one row per dataset, with where it came from.

stdlib ``sqlite3`` in WAL mode with a busy timeout, so several processes can ingest at once; every
change is one transaction. The catalog is the only thing a store trusts: a netCDF file without a
row is an orphan, never a dataset.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from wetclutch.wcdata._errors import InputError
from wetclutch.wcdata._schema import KINDS

STORE_SCHEMA_VERSION = 2
# version 2 added lineage and superseded_by (a version 1 catalog is migrated on its first write,
# or by `wetclutch store migrate`; it reads as it is)
MIGRATIONS = {1: ("ALTER TABLE datasets ADD COLUMN lineage TEXT NOT NULL DEFAULT '{}'",
                  "ALTER TABLE datasets ADD COLUMN superseded_by TEXT")}
BUSY_TIMEOUT_S = 60.0
TEMPORARY = ".tmp-"   # the prefix of a file being written (``atomic_target``)
_CHECKED: set[str] = set()   # catalogs whose integrity check passed in this process
# the material-level kinds; fitted kinds derived from them are material-level too
MATERIAL_LEVEL_KINDS = frozenset({k.name for k in KINDS.values() if k.material_level}
                                 | {"permeability_result", "roughness", "modulus",
                                    "flow_factors"})

_TABLE = """
CREATE TABLE IF NOT EXISTS datasets (
    id TEXT PRIMARY KEY,
    kind TEXT NOT NULL,
    material TEXT NOT NULL,
    fluid TEXT NOT NULL,
    specimen TEXT,
    conditions TEXT NOT NULL,
    source_file TEXT,
    source_sha256 TEXT,
    raw_path TEXT,
    path TEXT NOT NULL,
    dataset_sha256 TEXT NOT NULL,
    reader TEXT NOT NULL,
    versions TEXT NOT NULL,
    ingest_metadata TEXT NOT NULL,
    parents TEXT NOT NULL,
    created TEXT NOT NULL,
    lineage TEXT NOT NULL DEFAULT '{}',
    superseded_by TEXT
);
CREATE INDEX IF NOT EXISTS by_source ON datasets (source_sha256);
CREATE INDEX IF NOT EXISTS by_pair ON datasets (material, fluid, kind);
"""


class StoreError(InputError):
    """A store that cannot be used as asked (wrong version, damaged dataset, conflict).

    Parameters
    ----------
    problem : str
        What is wrong with the store.
    file : str, optional
        The store folder, catalog or dataset file the problem is in.
    where : str, optional
        The dataset id or place in the file, when one applies.
    """


@dataclass
class Record:
    """One catalog row. ``path`` and ``raw_path`` are absolute.

    Parameters
    ----------
    id : str
        Dataset id, ``"<kind>-<16 hex digits>"`` (from the source file's sha256 for lab data).
    kind : str
        Dataset kind: a schema kind (``pin_on_disc``...) or a fitted kind
        (``friction_surface``...).
    material, fluid : str
        The material and fluid of the pair the dataset belongs to.
    specimen : str or None
        Specimen id, for kinds that have one.
    conditions : dict
        Test conditions worth filtering on: value ranges of the schema variables, key
        attributes.
    source_file : str or None
        Absolute path of the lab file as ingested; None for a fitted dataset.
    source_sha256 : str or None
        sha256 of the lab file; None for a fitted dataset.
    raw_path : str or None
        Absolute path of the verbatim copy under ``raw/``; None for a fitted dataset.
    path : str
        Absolute path of the netCDF file under ``datasets/``.
    dataset_sha256 : str
        sha256 of the netCDF file, checked whenever it is opened.
    reader : str
        The reader (or ``"calibration"``) that made the dataset.
    versions : dict
        Versions of wetclutch and of the libraries it used.
    ingest_metadata : dict
        The arguments of the ingest (kind, material, fluid, format, attrs, mapping); empty for
        a fitted dataset.
    parents : list, optional
        Ids and hashes of the datasets a fitted dataset came from.
    created : str, optional
        UTC time of creation, ISO 8601 (``"2026-01-31T12:00:00Z"``).
    lineage : dict, optional
        What made a fitted or derived dataset: ``inputs`` (the ids and sha256 of the datasets
        it was computed from), ``settings``, ``algorithm_version`` and ``key`` (the hash of
        them all, the id's digits); for a lab dataset ``supersedes`` when it corrects another.
    superseded_by : str or None, optional
        The id of the dataset that replaced this one (a corrected lab file, a newer fit of
        the same slot); None while it is current.
    """

    id: str
    kind: str
    material: str
    fluid: str
    specimen: str | None
    conditions: dict
    source_file: str | None
    source_sha256: str | None
    raw_path: str | None
    path: str
    dataset_sha256: str
    reader: str
    versions: dict
    ingest_metadata: dict
    parents: list = field(default_factory=list)
    created: str = ""
    lineage: dict = field(default_factory=dict)
    superseded_by: str | None = None

    @property
    def material_level(self) -> bool:
        """True for kinds shared by every fluid of the material (topography, compression...)."""
        return self.kind in MATERIAL_LEVEL_KINDS

    @property
    def content_sha256(self) -> str:
        """What the dataset holds, named independently of when its file was written: a fitted
        dataset's lineage key, a lab dataset's source sha256 with the ingest's choices (the
        netCDF file's own hash changes with its creation time)."""
        if self.lineage.get("key"):
            return self.lineage["key"]
        if self.source_sha256:
            blob = json.dumps([self.source_sha256, self.ingest_metadata], sort_keys=True)
            return hashlib.sha256(blob.encode()).hexdigest()
        return self.dataset_sha256

    def to_json(self) -> dict:
        """The record as a JSON-serialisable dict, with ``material_level`` added.

        Returns
        -------
        dict
            Every field of the record, plus ``material_level`` (bool).
        """
        return {**asdict(self), "material_level": self.material_level}


_JSON_FIELDS = ("conditions", "versions", "ingest_metadata", "parents", "lineage")


class Catalog:
    """The catalog database of the store at ``root``.

    Parameters
    ----------
    root : str or Path
        The store folder; the database is ``root/catalog.sqlite``.
    """

    def __init__(self, root: Path):
        self.root = Path(root)
        self.path = self.root / "catalog.sqlite"

    def data_files(self, temporary: bool = False) -> list[Path]:
        """The dataset and raw files of the store.

        Parameters
        ----------
        temporary : bool
            Include the temporary files a write is making (or a killed one left).

        Returns
        -------
        list of pathlib.Path
            Files under ``datasets/`` and ``raw/`` (without ``.tmp-`` ones unless
            ``temporary``).
        """
        return [f for sub in ("datasets", "raw") if (self.root / sub).is_dir()
                for f in sorted((self.root / sub).iterdir())
                if f.is_file() and (temporary or not f.name.startswith(TEMPORARY))]

    def _lost(self, how: str) -> StoreError:
        held = len(self.data_files())
        return StoreError(f"the catalog is {how} but the store holds {held} dataset and raw "
                          f"files: nothing is trusted until it is repaired; see `wetclutch "
                          f"store check --store {self.root}`, then `wetclutch store rebuild "
                          f"--store {self.root}`", file=str(self.path))

    def connect(self, *, create: bool = False, rebuild: bool = False) -> sqlite3.Connection:
        """A connection with WAL, a busy timeout and the store schema checked (and, with
        ``create``, created in a new store).

        A catalog that is missing, empty or damaged while the store holds files is refused
        (``wetclutch store check`` and ``store rebuild`` repair it); one that only reads
        never writes the schema.

        Parameters
        ----------
        create : bool
            The caller writes: a new store gets its schema.
        rebuild : bool
            A new, empty catalog for a store that holds files (``store rebuild``).

        Raises
        ------
        StoreError
            No store (reading), a lost or damaged catalog, or another schema version.
        """
        size = self.path.stat().st_size if self.path.exists() else None
        if not size and not rebuild:
            if self.data_files():
                raise self._lost("missing" if size is None else "empty")
            if not create:
                raise StoreError("no store here (no catalog.sqlite)", file=str(self.root))
        try:
            conn = self._connected(create)
            key = str(self.path)
            if key not in _CHECKED:   # once a process: open_all connects once per dataset
                if conn.execute("PRAGMA quick_check").fetchone()[0] != "ok":
                    conn.close()
                    raise self._lost("damaged (its integrity check fails)")
                _CHECKED.add(key)
            if not rebuild:   # a rebuild creates the schema with its rows, in one transaction
                self._schema(conn, create)
        except sqlite3.DatabaseError as err:
            raise self._lost(f"damaged ({err})") from None
        return conn

    def _connected(self, create: bool) -> sqlite3.Connection:
        try:
            return self._open(read_only=False)
        except sqlite3.OperationalError:
            if create:
                raise
            return self._open(read_only=True)   # a store on a read-only mount, read as it is

    def _open(self, read_only: bool) -> sqlite3.Connection:
        if read_only:
            conn = sqlite3.connect(f"{self.path.as_uri()}?mode=ro&immutable=1", uri=True,
                                   timeout=BUSY_TIMEOUT_S, isolation_level=None)
            conn.row_factory = sqlite3.Row
            return conn
        conn = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        conn.row_factory = sqlite3.Row
        deadline = time.monotonic() + BUSY_TIMEOUT_S
        while True:
            try:
                conn.execute("PRAGMA journal_mode=WAL")
                break
            except sqlite3.OperationalError:  # another process is switching the mode
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.05)
        conn.execute("PRAGMA synchronous=FULL")
        return conn

    def _schema(self, conn: sqlite3.Connection, create: bool) -> None:
        version = conn.execute("PRAGMA user_version").fetchone()[0]
        if version == 0:
            if not create and not conn.execute(
                    "SELECT name FROM sqlite_master WHERE name = 'datasets'").fetchone():
                conn.close()
                raise StoreError("no store here (the catalog has no table)", file=str(self.path))
            conn.execute("BEGIN IMMEDIATE")
            if conn.execute("PRAGMA user_version").fetchone()[0] == 0:
                self.create(conn)
            conn.execute("COMMIT")
        elif version in MIGRATIONS and version < STORE_SCHEMA_VERSION:
            if create:   # a writer brings the catalog up to date, in one transaction
                self.migrate(conn)
        elif version != STORE_SCHEMA_VERSION:
            conn.close()
            newer = "a newer" if version > STORE_SCHEMA_VERSION else "an older, unsupported"
            raise StoreError(f"store schema version {version} was written by {newer} wetclutch; "
                             f"this version reads version {STORE_SCHEMA_VERSION}",
                             file=str(self.path))

    def create(self, conn: sqlite3.Connection) -> None:
        """The store's tables and schema version, inside the caller's open transaction.

        Parameters
        ----------
        conn : sqlite3.Connection
            A connection with a transaction open.
        """
        for statement in filter(str.strip, _TABLE.split(";")):
            conn.execute(statement)
        conn.execute(f"PRAGMA user_version={STORE_SCHEMA_VERSION}")

    def migrate(self, conn: sqlite3.Connection) -> int:
        """Bring an older catalog's schema to ``STORE_SCHEMA_VERSION`` in one transaction.

        Parameters
        ----------
        conn : sqlite3.Connection
            A connection without an open transaction.

        Returns
        -------
        int
            The version the catalog had.
        """
        conn.execute("BEGIN IMMEDIATE")
        found = version = conn.execute("PRAGMA user_version").fetchone()[0]
        while version in MIGRATIONS and version < STORE_SCHEMA_VERSION:
            for statement in MIGRATIONS[version]:
                conn.execute(statement)
            version += 1
        conn.execute(f"PRAGMA user_version={version}")
        conn.execute("COMMIT")
        return found

    def _record(self, row: sqlite3.Row) -> Record:
        data = {"lineage": "{}", **dict(row)}   # a version 1 catalog read as it is
        for key in _JSON_FIELDS:
            data[key] = json.loads(data[key])
        data["path"] = str(self.root / data["path"])
        if data["raw_path"]:
            data["raw_path"] = str(self.root / data["raw_path"])
        return Record(**data)

    def insert(self, conn: sqlite3.Connection, record: Record) -> None:
        """Insert ``record`` inside the caller's open transaction.

        Parameters
        ----------
        conn : sqlite3.Connection
            A connection from :meth:`Catalog.connect` with a transaction open.
        record : Record
            The row to insert; its ``path`` and ``raw_path`` must lie under the store root
            (they are stored relative to it).
        """
        data = asdict(record)
        for key in _JSON_FIELDS:
            data[key] = json.dumps(data[key], sort_keys=True)
        data["path"] = str(Path(record.path).relative_to(self.root))
        if record.raw_path:
            data["raw_path"] = str(Path(record.raw_path).relative_to(self.root))
        cols = ", ".join(data)
        conn.execute(f"INSERT INTO datasets ({cols}) VALUES ({', '.join('?' * len(data))})",
                     list(data.values()))

    def _has_lineage(self, conn: sqlite3.Connection) -> bool:
        return conn.execute("PRAGMA user_version").fetchone()[0] >= 2

    def by_source(self, conn: sqlite3.Connection, sha256: str) -> list[Record]:
        """The records ingested from the lab file with hash ``sha256``.

        Parameters
        ----------
        conn : sqlite3.Connection
            An open catalog connection.
        sha256 : str
            sha256 (hex digest) of the source file.

        Returns
        -------
        list of Record
            Empty when the file was never ingested.
        """
        rows = conn.execute("SELECT * FROM datasets WHERE source_sha256 = ?", (sha256,))
        return [self._record(r) for r in rows]

    def get(self, conn: sqlite3.Connection, dataset_id: str) -> Record | None:
        """The record of ``dataset_id``, or None when the catalog has no such row.

        Parameters
        ----------
        conn : sqlite3.Connection
            An open catalog connection.
        dataset_id : str
            The dataset id.
        """
        row = conn.execute("SELECT * FROM datasets WHERE id = ?", (dataset_id,)).fetchone()
        return self._record(row) if row else None

    def query(self, conn: sqlite3.Connection, *, kind: str | None = None,
              material: str | None = None, fluid: str | None = None,
              superseded: bool = True) -> list[Record]:
        """Records matching every filter given; a fluid filter keeps material-level datasets
        of the material, since they belong to every pair of it.

        Parameters
        ----------
        conn : sqlite3.Connection
            An open catalog connection.
        kind : str, optional
            Keep only datasets of this kind.
        material : str, optional
            Keep only datasets of this material.
        fluid : str, optional
            Keep only datasets of this fluid, and the material-level ones.
        superseded : bool, optional
            Include the datasets another replaced (default: every row).

        Returns
        -------
        list of Record
            Ordered by kind, material, fluid, creation time and id.
        """
        clauses, args = [], []
        if not superseded and self._has_lineage(conn):
            clauses.append("superseded_by IS NULL")
        for name, value in (("kind", kind), ("material", material)):
            if value is not None:
                clauses.append(f"{name} = ?")
                args.append(value)
        if fluid is not None:
            levels = ", ".join("?" * len(MATERIAL_LEVEL_KINDS))
            clauses.append(f"(fluid = ? OR kind IN ({levels}))")
            args += [fluid, *sorted(MATERIAL_LEVEL_KINDS)]
        where = f"WHERE {' AND '.join(clauses)}" if clauses else ""
        rows = conn.execute(f"SELECT * FROM datasets {where} ORDER BY kind, material, fluid, "
                            "created, id", args)
        return [self._record(r) for r in rows]


# temperatures within this span are one level: the calibration's TEMPERATURE_LEVEL_WIDTH (a
# 40 degC sweep's pin heats itself to about 44 degC)
ISOTHERMAL_SPAN = 5.0   # degC
CONSTANT_SPEED_SPAN = 0.01   # m/s: the calibration's SPEED_LEVEL_WIDTH


def fit_label(record: Record) -> str:
    """What a derived record is, for the catalog: its ``label`` condition when the store kept
    one, else read off its conditions (``"pooled"``, ``"per pressure 4 MPa"``, ``"high-speed"``,
    ``"isothermal 40 degC"``); ``"derived"`` for a kind without a rule.

    Parameters
    ----------
    record : Record
        A record without a source file.

    Returns
    -------
    str
    """
    c = record.conditions
    if c.get("label"):
        return str(c["label"])
    parts = []
    if c.get("sweep", "standard") != "standard":
        parts.append(str(c["sweep"]).replace("_", "-"))
    if record.kind == "friction_surface" and "pressure" in c:
        parts.append("pooled" if c["pressure"] == "pooled"
                     else f"per pressure {float(c['pressure']) / 1e6:.3g} MPa")
    elif record.kind == "friction_matrix" and "p_min" in c:
        # a matrix's levels are its nominal pressures; the samples scatter about 1 % around them
        one = c["p_max"] <= 1.1 * c["p_min"]
        parts.append(f"one pressure {c['p_min'] / 1e6:.2g} MPa" if one else "matrix")
    if record.kind in ("friction_surface", "friction_matrix") and "T_min" in c \
            and c["T_max"] - c["T_min"] < ISOTHERMAL_SPAN:
        parts.append(f"isothermal {c['T_min']:.0f} degC")
    if record.kind == "friction_surface" and "v_min" in c \
            and c["v_max"] - c["v_min"] < CONSTANT_SPEED_SPAN:
        parts.append(f"constant speed {c['v_max']:.3g} m/s")
    return ", ".join(parts) or "derived"


def _printable(text: str) -> str:
    """A file name on one line: its control characters shown escaped (a newline in a name
    would print a false row)."""
    return "".join(c.encode("unicode_escape").decode() if not c.isprintable() else c
                   for c in text)


def catalog_table(records: list[Record]) -> str:
    """The records as a fixed-width text table (id, kind, material, fluid, source) with a
    count per kind; a derived record's source is its label in parentheses (``(pooled)``,
    ``(per pressure 4 MPa, isothermal 40 degC)``, ``fit_label``), a superseded one is marked
    ``[superseded by ID]``.

    Parameters
    ----------
    records : list of Record
        Catalog records, as :meth:`wetclutch.wcdata.Store.records` returns them.
    """
    if not records:
        return "(no datasets)"
    width = max(len(r.id) for r in records)
    lines = [f"{'id':<{width}}  {'kind':<13} {'material':<14} {'fluid':<10} source"]
    for r in records:
        source = _printable(Path(r.source_file).name) if r.source_file else \
            f"({fit_label(r)})"
        if r.superseded_by:
            source += f" [superseded by {r.superseded_by}]"
        lines.append(f"{r.id:<{width}}  {r.kind:<13} {r.material:<14} {r.fluid:<10} {source}")
    counts: dict[str, int] = {}
    for r in records:
        counts[r.kind] = counts.get(r.kind, 0) + 1
    lines.append(f"{len(records)} datasets: "
                 + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))
    return "\n".join(lines)
