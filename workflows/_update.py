"""``wetclutch update``: the lab loop. New or changed inbox files are ingested, then every
product made from them is brought up to date, and nothing else.

The products and what each is made from:

==========================  ==========================================================
product                     inputs (current datasets of the store)
==========================  ==========================================================
roughness, flow factors     the material's topographies
permeability                the material's permeability logs and topographies
modulus                     the material's compression tests
friction (Eq. 7.1 fits)     the pair's pin-on-disc sweeps
matrix (Eq. A.13)           the pair's pin-on-disc sweeps
drag                        the pair's drag curves
simulations                 every dataset of the pair and its material (fits included)
report                      the same, and the report's version and plugins
comparison page             every report
==========================  ==========================================================

A product's *key* is the hash of its inputs' ids and content sha256 and the algorithm version
of its kind (the update runs each fit with its default settings, so they are part of the
version); the update keeps the key each product was last made from, and what it made
(``STORE/update.json``), and redoes a product when its key is not the one it would have now or
what it made is no longer in the store. The fits and simulations themselves are stored under
content-addressed ids (inputs, settings, version), so a product redone after a crash finds
what the killed run stored instead of adding a copy. A report is published whole, then its key
recorded (its sidecar keeps it too, as ``inputs_key``). A product that failed is not tried
again until its key changes, and is listed as failing in every summary until then; a file
refused at ingest stays refused until it or its settings change. One inbox per store: a file
is known by its path in the inbox.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import multiprocessing
import time
import traceback
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path

from wetclutch.calibration import FIT_INPUTS, fit_key
from wetclutch.wcdata import (
    InboxFile,
    InputError,
    Record,
    Store,
    StoreError,
    scan_inbox,
    write_text_atomic,
)
from wetclutch.wcdata.readers import sha256_of
from wetclutch.workflows._progress import progress
from wetclutch.workflows._versions import REPORT_VERSION, SIMULATION_VERSION

STATE = "update.json"
LOCK = ".update.lock"
# the report's own products (made from the pair's datasets, so not among its inputs)
PRODUCT_KINDS = frozenset({"report_simulation", "engagement_simulation"})
MATERIAL_FITS = ("roughness", "permeability", "modulus", "flow-factors")
PAIR_FITS = ("friction", "matrix", "drag")
SECTIONS_GROUP = "wetclutch.report_sections"


@dataclass
class Task:
    """One product to (re)make.

    Parameters
    ----------
    name : str
        ``"friction bronze_normal/atf"``, ``"report bronze_normal/atf"``...
    stage : str
        ``"materials"``, ``"pairs"``, ``"simulations"``, ``"reports"`` or ``"comparison"``.
    args : tuple
        What it is made for: ``(what, material, fluid)``.
    key : str
        The key it is made from (empty where it is known only once the stage before is done).
    why : str
        Why it is redone.
    """

    name: str
    stage: str
    args: tuple
    key: str = ""
    why: str = ""


@dataclass
class UpdateSummary:
    """What an update did (or, with ``dry_run``, would do).

    Parameters
    ----------
    ingested : list of str
        Inbox files ingested (with the id, and what each superseded).
    refused : list of str
        Inbox files not ingested, each with its one-line reason.
    done : list of str
        Products made, with the time each took.
    failed : list of str
        Products that failed, with the reason.
    planned : list of Task
        The products an update would redo (``dry_run``), or redid.
    unchanged_files : int
        Inbox files already in the store as they are.
    seconds : float
        Wall time.
    dry_run : bool
        Nothing was written.
    arriving : list of tuple
        A dry run's new or changed inbox files: ``(material, fluid, kind, path)``.
    """

    ingested: list[str] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)
    done: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    planned: list[Task] = field(default_factory=list)
    unchanged_files: int = 0
    seconds: float = 0.0
    dry_run: bool = False
    arriving: list[tuple[str, str, str, str]] = field(default_factory=list)

    def lines(self) -> list[str]:
        """The one-screen summary, as lines.

        Returns
        -------
        list of str
        """
        head = "would" if self.dry_run else "did"
        out = [f"update {'plan' if self.dry_run else 'done'} in {self.seconds:.1f} s: "
               f"{len(self.ingested)} new files, {self.unchanged_files} unchanged, "
               f"{len(self.refused)} refused; {len(self.planned)} products to redo"
               + ("" if self.dry_run else f", {len(self.done)} made, {len(self.failed)} failed")]
        out += [f"  new: {x}" for x in self.ingested]
        out += [f"  refused: {x}" for x in self.refused]
        if self.dry_run:
            out += [f"  {head} redo: {t.name} ({t.why})" for t in self.planned]
        out += [f"  made: {x}" for x in self.done]
        out += [f"  FAILED: {x}" for x in self.failed]
        if not (self.ingested or self.planned or self.refused):
            out.append("  everything is up to date")
        return out


def _digest(value: object) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=str).encode()).hexdigest()


def _refs(records: list[Record]) -> list[list[str]]:
    return sorted([r.id, r.content_sha256] for r in records)


# -- the state ------------------------------------------------------------------------------
def _load_state(store: Store) -> dict:
    path = store.root / STATE
    if not path.is_file():
        return {"files": {}, "products": {}, "failed": {}}
    try:
        state = json.loads(path.read_text())
    except (OSError, ValueError):   # a damaged state redoes what it cannot vouch for
        return {"files": {}, "products": {}, "failed": {}}
    for key in ("files", "products", "failed"):
        state.setdefault(key, {})
    for name, made in state["products"].items():   # as the first updates wrote it
        if isinstance(made, str):
            state["products"][name] = {"key": made, "ids": []}
    return state


def _save_state(store: Store, state: dict) -> None:
    text = json.dumps(state, indent=1, sort_keys=True) + "\n"
    try:
        if (store.root / STATE).read_text() == text:
            return   # as it is: an update that did nothing touches no file
    except (OSError, UnicodeDecodeError):
        pass
    write_text_atomic(text, store.root / STATE)


@contextmanager
def _locked(store: Store):
    """One update of a store at a time."""
    store.root.mkdir(parents=True, exist_ok=True)
    with open(store.root / LOCK, "a+") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise StoreError("another `wetclutch update` of this store is running",
                             file=str(store.root)) from None
        yield


# -- the inbox ------------------------------------------------------------------------------
def _inbox(store: Store, inbox: Path, state: dict, summary: UpdateSummary, dry_run: bool,
           quiet: bool) -> None:
    """Ingest what is new or changed in ``inbox``; a file that fails is refused with its
    reason and stays refused until it (or its settings) change."""
    files = state["files"]
    for item in progress(scan_inbox(inbox), "inbox", quiet=quiet):
        key = item.rel   # a file's name in the inbox: the same if the inbox moves
        try:
            st = item.path.stat()
        except FileNotFoundError:   # taken away since the scan: seen again if it returns
            continue
        seen = files.get(key, {})
        stamp = {"size": st.st_size, "mtime_ns": st.st_mtime_ns,
                 "settings": item.settings_sha256}
        if all(seen.get(k) == v for k, v in stamp.items()):
            if seen.get("refused"):
                summary.refused.append(f"{item.rel}: {seen['refused']}")
            else:
                summary.unchanged_files += 1
            continue
        sha = sha256_of(item.path)
        if seen.get("sha256") == sha and seen.get("settings") == item.settings_sha256 and \
                not seen.get("refused"):
            summary.unchanged_files += 1
            if not dry_run:
                files[key] = {**seen, **stamp}
            continue
        if dry_run and item.problem:
            summary.refused.append(f"{item.rel}: {item.problem} (would be refused)")
            continue
        if dry_run:
            what = "changed" if seen else "new"
            summary.ingested.append(f"{item.rel} ({what}; would be ingested)")
            if item.options:
                summary.arriving.append((item.options["material"], item.options["fluid"],
                                         item.options["kind"], item.rel))
            continue
        entry = {**stamp, "sha256": sha}
        try:
            # a path supersedes only the dataset it brought (not one an identical file
            # elsewhere brought first)
            record, status, superseded = _ingest(store, item,
                                                 seen.get("id") if seen.get("owner") else None)
        except InputError as err:
            reason = item.problem if item.problem else str(err).splitlines()[0]
            entry["refused"] = reason
            entry["id"] = seen.get("id")
            summary.refused.append(f"{item.rel}: {reason}")
        else:
            entry["id"] = record.id
            entry["owner"] = status != "unchanged" or bool(superseded) or (
                bool(seen.get("owner")) and seen.get("id") == record.id)
            line = f"{item.rel} -> {record.id}"
            if superseded:
                line += f" (supersedes {superseded})"
            if status == "unchanged" and not superseded:
                summary.unchanged_files += 1
            else:
                summary.ingested.append(line)
        files[key] = entry
        _save_state(store, state)


def _ingest(store: Store, item: InboxFile, previous: str | None
            ) -> tuple[Record, str, str | None]:
    if item.problem:
        raise InputError(item.problem, file=str(item.path))
    options = dict(item.options)
    profile = options.pop("profile")
    if profile:
        # start-up time: the profile machinery loads only for an inbox that names one
        from wetclutch.wcdata.readers import load_profile, register_profile
        options["fmt"] = register_profile(load_profile(profile)).name
    kind = options.pop("kind")
    supersedes = None
    if previous:
        try:
            old = store.record(previous)
        except StoreError:   # removed from the store since
            old = None
        if old is not None and old.superseded_by is None:
            supersedes = previous
    result = store.ingest(kind, item.path, supersedes=supersedes, **options)
    return result.record, result.status, supersedes if result.record.id != previous else None


# -- the plan -------------------------------------------------------------------------------
def _pair_records(records: list[Record], material: str, fluid: str) -> list[Record]:
    return [r for r in records if r.material == material and r.kind not in PRODUCT_KINDS
            and (r.fluid == fluid or r.material_level)]


def _plugins() -> list[str]:
    """The report plugins installed, with their versions (a new version may draw its
    section differently)."""
    return sorted(f"{ep.value}=={ep.dist.version if ep.dist else ''}"
                  for ep in entry_points(group=SECTIONS_GROUP))


def _report_key(records: list[Record], material: str, fluid: str, plugins: list[str]) -> str:
    return _digest(["report", material, fluid, _refs(_pair_records(records, material, fluid)),
                    SIMULATION_VERSION, REPORT_VERSION, plugins])


def _sim_key(records: list[Record], material: str, fluid: str) -> str:
    return _digest(["simulations", material, fluid,
                    _refs(_pair_records(records, material, fluid)), SIMULATION_VERSION])


def report_pairs(records: list[Record]) -> list[tuple[str, str]]:
    """The pairs that get a report: those with pin-on-disc or rig data.

    Parameters
    ----------
    records : list of wetclutch.wcdata.Record
        The store's current records.

    Returns
    -------
    list of (str, str)
    """
    return sorted({(r.material, r.fluid) for r in records
                   if r.kind in ("pin_on_disc", "rig_trace")})


def _fit_tasks(records: list[Record], state: dict, summary: UpdateSummary | None = None
               ) -> list[Task]:
    ids = {r.id for r in records}
    return [t for t in _every_fit(records) if _stale(t, state, ids, summary)]


def _every_fit(records: list[Record]) -> list[Task]:
    tasks = []
    materials = sorted({r.material for r in records if r.material_level})
    for material in materials:
        for what in MATERIAL_FITS:
            key = fit_key(records, what, material, None)
            name = f"{what} {material}"
            if key is not None:
                tasks.append(Task(name, "materials", (what, material, None), key))
    pairs = sorted({(r.material, r.fluid) for r in records
                    if r.kind in ("pin_on_disc", "drag_curve")})
    for material, fluid in pairs:
        for what in PAIR_FITS:
            key = fit_key(records, what, material, fluid)
            if key is not None:
                tasks.append(Task(f"{what} {material}/{fluid}", "pairs",
                                  (what, material, fluid), key))
    return tasks


def adopt_fits(store: str | Path | Store) -> int:
    """Record every fit of the store as made from its current inputs: for a store whose fits
    were all just made by other means (the demo's ``calibrate_shipped``), so that an update
    redoes only what changes after.

    Parameters
    ----------
    store : str, Path or wetclutch.wcdata.Store
        The store.

    Returns
    -------
    int
        How many fits were recorded.
    """
    db = store if isinstance(store, Store) else Store(store)
    with _locked(db):
        state = _load_state(db)
        fits = _every_fit(db.records())
        for task in fits:   # what they made is not known here: not checked against the store
            state["products"][task.name] = {"key": task.key, "ids": []}
        _save_state(db, state)
    return len(fits)


def _fed(every: list[Task], planned: list[Task], arriving: list[tuple]) -> list[Task]:
    """The fits a dry run's arriving files would redo: those reading their kind, for their
    pair (or material)."""
    names, out = {t.name for t in planned}, []
    for task in every:
        what, material, fluid = task.args
        why = next((rel for m, f, kind, rel in arriving if m == material
                    and (fluid is None or f == fluid) and kind in FIT_INPUTS[what]), None)
        if why and task.name not in names:
            task.why = f"{why} is new"
            out.append(task)
    return out


def _stale(task: Task, state: dict, ids: set, summary: UpdateSummary | None) -> bool:
    """Whether ``task`` is to be redone: its key is not the one it was made from, or what it
    made is no longer in the store; a product that failed on these very inputs is not tried
    again (it is listed as failing until they change)."""
    made = state["products"].get(task.name, {})
    failed = state["failed"].get(task.name, {})
    if failed.get("key") == task.key:
        if summary is not None:
            summary.failed.append(f"{task.name}: {failed['reason']} (earlier; inputs "
                                  "unchanged since)")
        return False
    if made.get("key") != task.key:
        task.why = "never made" if not made else "its inputs changed"
        return True
    gone = [i for i in made.get("ids", []) if i not in ids]
    if gone:
        task.why = f"{', '.join(gone)} is no longer in the store"
        return True
    return False


def _pair_tasks(records: list[Record], state: dict, reports: Path | None, touched: set,
                summary: UpdateSummary | None = None, rank_by: str | None = None
                ) -> list[Task]:
    """Simulations and reports whose key differs now (or whose material or pair has a fit
    planned, in a dry run), and the comparison page after any report or a new ranking."""
    tasks, ids, plugins = [], {r.id for r in records}, _plugins()
    pairs = report_pairs(records)
    for material, fluid in pairs:
        planned = (material, fluid) in touched or (material, None) in touched
        sim = Task(f"simulations {material}/{fluid}", "simulations", ("sims", material, fluid),
                   _sim_key(records, material, fluid))
        if _stale(sim, state, ids, summary) or planned:
            sim.why = sim.why or "its fits are redone"
            tasks.append(sim)
        if reports is None:
            continue
        rep = Task(f"report {material}/{fluid}", "reports", ("report", material, fluid),
                   _report_key(records, material, fluid, plugins))
        if _stale(rep, state, ids, summary) or planned:
            rep.why = rep.why or "its inputs are redone"
            tasks.append(rep)
        elif not (reports / f"report_{material}_{fluid}.html").is_file():
            rep.why = "its page is missing"
            tasks.append(rep)
    if reports is not None and pairs:
        index = reports / "index.html"
        why = ("never written" if not index.is_file() else
               "a report changed" if any(t.stage == "reports" for t in tasks) else
               "the ranking changed" if rank_by is not None and rank_by != state.get("rank_by")
               else "")
        if why:
            tasks.append(Task("comparison page", "comparison", ("comparison", "", ""), why=why))
    return tasks


def plan(store: str | Path | Store, *, reports: str | Path | None = None) -> list[Task]:
    """What an update would redo now, from the catalog, the update's record of what it made
    and the reports' sidecars (``wetclutch catalog --stale``).

    Parameters
    ----------
    store : str, Path or wetclutch.wcdata.Store
        The store.
    reports : str or Path, optional
        The report folder (reports and the comparison page are products then).

    Returns
    -------
    list of Task
        In the order an update runs them.
    """
    store = store if isinstance(store, Store) else Store(store)
    state = _load_state(store)
    records = store.records()
    fits = _fit_tasks(records, state)
    touched = {(t.args[1], t.args[2]) for t in fits}
    return fits + _pair_tasks(records, state, Path(reports).resolve() if reports
                              else None, touched)


# -- making the products --------------------------------------------------------------------
def _make(args: tuple) -> tuple[str, str, list[str]]:
    """Make one product in this process: ``(what, material, fluid)`` of a fit or
    ``("sims", material, fluid)``; returns ``("ok" | "failed", message, ids made)``."""
    root, (what, material, fluid) = args
    # start-up time: a no-op update loads neither the fits nor the models
    from wetclutch.calibration import CalibrationError, calibrate, friction_fits
    from wetclutch.simulate.film import PAPER_E_CONTACT_MODULUS
    from wetclutch.workflows.report._products import pair_products

    store = Store(root)
    start = time.monotonic()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # a fit's warnings are in its dataset
            if what == "sims":
                ids = pair_products(store, material, fluid)
                made = f"{len(ids)} simulations"
            elif what == "friction":
                ids = [c.record.id for c in friction_fits(store, material, fluid)]
                made = f"{len(ids)} fits"
            else:
                options = {"modulus": PAPER_E_CONTACT_MODULUS} if what == "flow-factors" else {}
                ids = [calibrate(store, what, material, fluid or "none", **options).record.id]
                made = "1 fit"
    except (InputError, CalibrationError, ValueError) as err:
        return "failed", f"{type(err).__name__}: {str(err).splitlines()[0]}", []
    except Exception as err:   # a bug: reported with where it happened, the others go on
        where = traceback.extract_tb(err.__traceback__)[-1]
        return "failed", (f"{type(err).__name__}: {err} (at {Path(where.filename).name}:"
                          f"{where.lineno}; a bug, please report it)"), []
    return "ok", f"{made}, {time.monotonic() - start:.1f} s", ids


def _render_chunk(args: tuple) -> list[tuple[str, str, str]]:
    """Render several reports with one kernel; ``(name, status, message)`` each."""
    root, out, pairs = args
    # start-up time: the report stack (papermill, nbconvert) loads only to render
    from wetclutch.workflows.report._render import shared_kernel

    with shared_kernel(out) as kernel:
        return _render_pairs(root, out, pairs, kernel)


def _render_pairs(root: str, out: str, pairs: list, kernel) -> list[tuple[str, str, str]]:
    # start-up time: the report stack (papermill, nbconvert) loads only to render
    from wetclutch.workflows.report._render import render

    results = []
    for material, fluid, key in pairs:
        name = f"report {material}/{fluid}"
        try:
            r = render(root, material, fluid, out, kernel=kernel, inputs_key=key)
        except Exception as err:   # the report names the pair, cell and error
            results.append((name, "failed", str(err).splitlines()[0]))
            continue
        results.append((name, "ok", f"{r['seconds']:.1f} s"))
    return results


def _run_stage(jobs: list, work: Callable, workers: int, label: str, quiet: bool) -> list:
    if workers <= 1 or len(jobs) <= 1:
        return [work(j) for j in progress(jobs, label, quiet=quiet)]
    # forkserver: the workers are not forked from a process with threads (a report kernel's)
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)),
                             mp_context=multiprocessing.get_context("forkserver")) as pool:
        return list(progress(pool.map(work, jobs), label, quiet=quiet, total=len(jobs)))


def update(store: str | Path, *, inbox: str | Path | None = None,
           reports: str | Path | None = None, workers: int = 1, dry_run: bool = False,
           quiet: bool = False, rank_by: str | None = None) -> UpdateSummary:
    """Bring a store and its reports up to date: ingest what is new in the inbox, redo every
    fit, simulation and report whose inputs changed, and nothing else (``wetclutch update``).

    Parameters
    ----------
    store : str or Path
        The store (created if it does not exist and there is an inbox).
    inbox : str or Path, optional
        The inbox folder (``wetclutch.toml`` files say what its files are).
    reports : str or Path, optional
        The report folder: the pairs' reports and the comparison page are kept current there.
    workers : int, optional
        Local processes for the independent products (default 1: this process).
    dry_run : bool, optional
        Only say what would be done.
    quiet : bool, optional
        No progress bars.
    rank_by : str, optional
        The comparison page's ranking criteria (as ``wetclutch report --rank-by``).

    Returns
    -------
    UpdateSummary

    Raises
    ------
    wetclutch.wcdata.InputError
        No inbox folder, no store and no inbox, or another update of the store running.
    """
    start = time.monotonic()
    db = Store(store)
    summary = UpdateSummary(dry_run=dry_run)
    if inbox is None:
        db.records()   # no store: bad input
    elif not Path(inbox).is_dir():   # before the store is made
        raise InputError("the inbox is not a folder", file=str(inbox))
    out = Path(reports).resolve() if reports else None
    if dry_run:
        state = _load_state(db)
        if inbox is not None:
            _inbox(db, Path(inbox), state, summary, True, quiet)
        records = db.records() if db.catalog.path.exists() else []
        fits = _fit_tasks(records, state, summary)
        fits += _fed(_every_fit(records), fits, summary.arriving)
        touched = {(t.args[1], t.args[2]) for t in fits}
        touched |= {(m, f) for m, f, _, _ in summary.arriving}
        pairs = {(r.material, r.fluid) for r in records}
        for m, f, kind, rel in summary.arriving:   # a pair the store does not have yet
            if (m, f) not in pairs and kind in ("pin_on_disc", "rig_trace"):
                pairs.add((m, f))
                summary.planned.append(Task(f"fits, simulations and report of {m}/{f}",
                                            "pairs", ("new", m, f), why=f"new pair ({rel})"))
        summary.planned += fits + _pair_tasks(records, state, out, touched, summary, rank_by)
        summary.seconds = time.monotonic() - start
        return summary
    with _locked(db), ExitStack() as stack:
        state = _load_state(db)
        if inbox is not None:
            _inbox(db, Path(inbox), state, summary, False, quiet)
        if not db.catalog.path.exists():
            summary.seconds = time.monotonic() - start
            return summary
        fits = _fit_tasks(db.records(), state, summary)
        kernel = None
        if out is not None and (fits or _pair_tasks(db.records(), state, out, set())):
            # the report kernel starts and imports while the fits and simulations run
            # start-up time: the report stack loads only when a report will be rendered
            from wetclutch.workflows.report._render import shared_kernel

            kernel = stack.enter_context(shared_kernel(out))
            kernel.warm_up()
        summary.planned += fits
        for stage in ("materials", "pairs"):
            todo = [t for t in fits if t.stage == stage]
            done = _run_stage([(str(db.root), t.args) for t in todo], _make, workers, stage,
                              quiet)
            for task, result in zip(todo, done, strict=True):
                _record(state, task, *result, summary)
            _save_state(db, state)
        touched = {(t.args[1], t.args[2]) for t in fits}
        # a fit redone changes the keys: the rest is planned once the fits are in the store
        later = _pair_tasks(db.records(), state, out, set(), summary, rank_by)
        for t in later:
            if (t.args[1], t.args[2]) in touched or (t.args[1], None) in touched:
                t.why = "its fits were redone"
        summary.planned += later
        sims = [t for t in later if t.stage == "simulations"]
        done = _run_stage([(str(db.root), t.args) for t in sims], _make, workers,
                          "simulations", quiet)
        for task, result in zip(sims, done, strict=True):
            _record(state, task, *result, summary)
        _save_state(db, state)
        if out is not None:
            _reports(db, out, state, later, workers, quiet, rank_by, summary, kernel)
    summary.seconds = time.monotonic() - start
    return summary


def _record(state: dict, task: Task, status: str, message: str, ids: list[str],
            summary: UpdateSummary) -> None:
    if status == "ok":
        state["products"][task.name] = {"key": task.key, "ids": ids}
        state["failed"].pop(task.name, None)
        summary.done.append(f"{task.name} ({message})")
    else:
        state["failed"][task.name] = {"key": task.key, "reason": message}
        summary.failed.append(f"{task.name}: {message}")


def _reports(db: Store, out: Path, state: dict, later: list[Task], workers: int, quiet: bool,
             rank_by: str | None, summary: UpdateSummary, kernel=None) -> None:
    """Render the stale reports (each kept in its sidecar with its key, and recorded in the
    state once published), then the comparison page."""
    todo = [t for t in later if t.stage == "reports"]
    if todo:
        n = max(1, min(workers, len(todo)))
        chunks = [[(t.args[1], t.args[2], t.key) for t in todo[i::n]] for i in range(n)]
        if n == 1 and kernel is not None:   # here, in the kernel warmed up meanwhile
            results = [_render_pairs(str(db.root), str(out), chunks[0], kernel)]
        else:
            results = _run_stage([(str(db.root), str(out), c) for c in chunks], _render_chunk,
                                 n, "reports", quiet)
        by_name = {t.name: t for t in todo}
        for name, status, message in (r for chunk in results for r in chunk):
            _record(state, by_name[name], status, message, [], summary)
        _save_state(db, state)
    if any(t.stage == "comparison" for t in later):
        # start-up time: the report stack loads only to render
        from wetclutch.workflows.report._compare import write

        rendered, ranking = [], rank_by if rank_by is not None else state.get("rank_by")
        for material, fluid in report_pairs(db.records()):
            side = out / f"report_{material}_{fluid}.json"
            if side.is_file():
                rendered.append({"material": material, "fluid": fluid,
                                 "html": str(side.with_suffix(".html")),
                                 "sidecar": json.loads(side.read_text())})
        if rendered:
            write(out, rendered, ranking)
            state["rank_by"] = ranking   # the next page ranks as this one
            _save_state(db, state)
            summary.done.append(f"comparison page ({len(rendered)} reports)")
