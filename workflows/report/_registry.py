"""The report's sections: each is one function, registered here with its title and the data
kinds it needs.

A section renders one part of a material/fluid report from what the store holds. The renderer
(:func:`wetclutch.workflows.report.render`) builds the notebook from this registry, one cell per
section, and the index shows every section's verdict, so a new model adds its section with one
decorated function and touches neither the notebook nor the index code::

    from wetclutch.workflows.report._registry import section

    @section("wear", "Wear of the lining", needs=("pin_on_disc",), order=95)
    def wear(ctx):
        ctx.markdown("...")
        ctx.verdict("wear 2.1e-15 m3/(N m)")

Third-party sections are found through the entry-point group ``wetclutch.report_sections``
(value ``module:function`` of a decorated function, or a module that registers on import).
"""

from __future__ import annotations

import json
import math
import re
import sys
import urllib.parse
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path

import pandas as pd
import xarray as xr
from IPython import get_ipython
from IPython.display import Markdown, display

from wetclutch.wcdata import Store, __version__, atomic_target, write_workbook
from wetclutch.workflows.report._escape import md_code, md_text
from wetclutch.workflows.report._products import latest

GROUP = "wetclutch.report_sections"
# a section's name is an anchor id, a URL fragment and a notebook cell tag: kept to those
# characters, it needs no escaping in any of them
NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")
SHEET = 31                # Excel's longest sheet name: a table's name is its sheet's and CSV's
NUMBER = ".4g"            # a table's numbers as shown, unless the section says otherwise
APPENDIX = "how-this-report-was-made"   # the appendix's anchor


@dataclass
class Context:
    """What one report is about, and the numbers collected for its sidecar.

    Its ``db`` is the store opened (a ``wetclutch.wcdata.Store``).

    Parameters
    ----------
    store : str
        The store's folder.
    material, fluid : str
        The pair the report is about.
    out : str
        The report folder (the sidecar and the gap workflow's JSON live there).
    numbers : dict, optional
        The key numbers for the sidecar, filled by the sections (and ``sections`` and
        ``verdicts`` by the registry).
    current : str, optional
        The name of the section being rendered (set by
        :func:`wetclutch.workflows.report.show`).
    tables : dict, optional
        The tables shown so far (:meth:`table`), by name: each its ``section``, ``header``
        and ``rows`` (the values as they are, numbers in the header's units), for the report's
        workbook and CSV files.
    """

    store: str
    material: str
    fluid: str
    out: str
    numbers: dict = field(default_factory=dict)
    current: str = ""
    tables: dict = field(default_factory=dict)
    # the verdict list at the top of the report (title): updated by each verdict
    _verdicts: object = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.db = Store(self.store)

    @property
    def stem(self) -> str:
        """The report's file name without suffix, ``report_MATERIAL_FLUID``."""
        return f"report_{self.material}_{self.fluid}"

    def records(self, kind: str, pair_only: bool = False) -> list:
        """The catalog records of ``kind`` for the pair (and its material-level ones unless
        ``pair_only``).

        Parameters
        ----------
        kind : str
            The dataset kind, e.g. ``friction_surface``.
        pair_only : bool, optional
            Only the records of the pair's fluid, without the material-level ones.

        Returns
        -------
        list of wetclutch.wcdata.Record
            The records in catalog order (by fluid, then creation time).
        """
        recs = self.db.records(kind=kind, material=self.material, fluid=self.fluid)
        return [r for r in recs if not pair_only or r.fluid == self.fluid]

    def latest(self, kind: str, **conditions: str) -> xr.Dataset | None:
        """The most recent dataset of ``kind`` whose conditions match, or None.

        Parameters
        ----------
        kind : str
            The dataset kind, e.g. ``friction_surface``.
        **conditions : str
            Catalog conditions the record must have, e.g. ``pressure="pooled"``; a friction
            surface is the standard sweeps' (``sweep="standard"``, as every fit stored before
            the high-speed sweeps) unless ``sweep="high_speed"`` is asked for.

        Returns
        -------
        xarray.Dataset or None
            The dataset, or None if the pair has no such record.
        """
        rec = latest(self.db, kind, self.material, self.fluid, **conditions)
        return self.db.open(rec.id) if rec else None

    def markdown(self, text: str) -> None:
        """Show ``text`` (Markdown) in the report (printed as it is outside a kernel).

        Parameters
        ----------
        text : str
            Markdown.
        """
        if get_ipython() is None:
            print(text)
        else:
            display(Markdown(text))

    def verdict(self, text: str) -> None:
        """The current section's one-line verdict for the index of all reports.

        Parameters
        ----------
        text : str
            The verdict, stored under the current section's name in ``numbers["verdicts"]``.
        """
        self.numbers.setdefault("verdicts", {})[self.current] = text
        if self._verdicts is not None:
            self._verdicts.update(Markdown(_verdict_list(self)))

    def mark(self, column: str, text: str) -> None:
        """Mark a comparison column's value of this pair (e.g. beyond the friction's fitted
        range); the comparison page shows the value with a dagger and ``text``.

        Parameters
        ----------
        column : str
            The column's name (:func:`compare_column`).
        text : str
            Why the value is marked, one line.
        """
        self.numbers.setdefault("marks", {})[column] = text

    def table(self, header: list[str], rows: list[list], *, name: str = "",
              formats: list[str | None] | None = None) -> str:
        """Show a table in the report and keep it for the report's workbook (a sheet) and
        its CSV file.

        The report shows each number formatted; the workbook and the CSV hold it as it is,
        in the unit its column's header states (``"torque rms [N m]"``).

        Parameters
        ----------
        header : list of str
            The columns' headers, units in brackets.
        rows : list of list
            The rows: numbers, text, or None (no value: a dash in the report, an empty cell).
        name : str, optional
            The table's name within its section, when the section has several (letters,
            digits, ``_``, ``.`` and ``-``); the table is ``SECTION-NAME`` (or ``SECTION``),
            at most 31 characters, with ``-2``, ``-3`` for a repeated one.
        formats : list of str or None, optional
            Each column's format of its numbers as shown (default ``.4g``; a whole number
            shows as it is).

        Returns
        -------
        str
            The table's name: its sheet in ``report_MATERIAL_FLUID.xlsx`` and its file
            ``report_MATERIAL_FLUID.tables/NAME.csv``.

        Raises
        ------
        ValueError
            ``name`` has other characters, or a row has more cells than ``header``.
        """
        if name and not NAME.fullmatch(name):
            raise ValueError(f"table name {name!r}: use letters, digits, '_', '.' and '-'")
        if any(len(r) > len(header) for r in rows):
            raise ValueError(f"a row of table {name or self.current!r} has more cells than "
                             f"its {len(header)} headers")
        key = _unique("-".join(p for p in (self.current, name) if p) or "table", self.tables)
        self.tables[key] = {"section": self.current, "header": list(header),
                            "rows": [[_raw(v) for v in r] for r in rows]}
        formats = list(formats or []) + [None] * (len(header) - len(formats or []))

        def cells(values: list) -> str:
            return "| " + " | ".join(_shown(v, f) for v, f in zip(values, formats,
                                                                  strict=False)) + " |"

        heads = "| " + " | ".join(md_text(h, line_start=False) for h in header) + " |"
        link = urllib.parse.quote(self.stem)
        self.markdown("\n".join([heads, "|" + "---|" * len(header), *map(cells, rows)])
                      + f"\n\nTable {md_code(key)}: [CSV]({link}.tables/"
                      f"{urllib.parse.quote(key)}.csv), [Excel]({link}.xlsx) (sheet "
                      f"{md_code(key)})")
        return key


def _unique(base: str, taken: dict) -> str:
    """``base`` cut to a sheet name's length, and numbered where it is taken (ignoring case,
    as Excel compares sheet names)."""
    lower = {k.lower() for k in taken}
    key, n = base[:SHEET], 1
    while key.lower() in lower:
        n += 1
        key = f"{base[:SHEET - len(str(n)) - 1]}-{n}"
    return key


def _raw(value):
    """A table's value for the workbook: a number as a float (NaN: none), text as it is."""
    if value is None or isinstance(value, str | bool | int):
        return value
    value = float(value)
    return value if math.isfinite(value) else None


def _shown(value, fmt: str | None) -> str:
    """A table's value as the report shows it (Markdown)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, str):
        return md_text(value, line_start=False)
    if isinstance(value, bool) or (isinstance(value, int) and fmt is None):
        return str(value)
    return format(float(value), fmt or NUMBER)


def _verdict_list(ctx: Context) -> str:
    """The verdicts given so far, each linked to its section (Markdown)."""
    given = ctx.numbers.get("verdicts", {})
    if not given:
        return "**Verdicts**: no section of this report gave one."
    titles = ctx.numbers.get("sections", {})
    return "**Verdicts**\n\n" + "\n".join(
        f"- [{md_text(titles.get(name, name))}](#section-{name}): {md_text(text)}"
        for name, text in given.items())


@dataclass(frozen=True)
class Section:
    """One registered report section.

    Parameters
    ----------
    name : str
        Its identifier (a cell of the executed notebook is tagged with it).
    title : str
        The heading in the report, with the thesis' equation or figure numbers.
    needs : tuple of str
        Dataset kinds; the section renders when the store holds at least one of them for the
        pair (none: always), and otherwise says which are missing.
    render : callable
        ``render(ctx)``: shows the section through ``ctx`` and IPython's display.
    order : float
        Position in the report (ascending).
    source : str
        ``"wetclutch"`` or the distribution of the plugin that registered it.
    missing : str
        The note shown instead when the pair has none of ``needs`` (default: names them).
    """

    name: str
    title: str
    needs: tuple[str, ...]
    render: Callable[[Context], None]
    order: float
    source: str = "wetclutch"
    missing: str = ""


@dataclass(frozen=True)
class Column:
    """One column of the comparison page: a number (or a word) a section writes to its
    pair's sidecar.

    Parameters
    ----------
    name : str
        Its identifier (``data-column`` on the page, the key of ``comparison.json``).
    label : str
        The column's header.
    section : str
        The section whose number it is (the page links each value to it).
    value : callable
        ``value(sidecar) -> float, str or None``: the number, in SI units, from the sidecar
        (a missing key means the pair has none).
    unit : str, optional
        The unit shown (after ``scale``).
    scale : float, optional
        Factor from the SI value to the shown one (1e6 for um, 100 for %).
    fmt : str, optional
        Format of the shown number.
    note : str, optional
        What the number is, under the table.
    order : float or None, optional
        Its place among the columns; None: its section's order.
    """

    name: str
    label: str
    section: str
    value: Callable[[dict], object]
    unit: str = ""
    scale: float = 1.0
    fmt: str = ".3g"
    note: str = ""
    order: float | None = None


_SECTIONS: dict[str, Section] = {}
_COLUMNS: dict[str, Column] = {}
_plugins_loaded = False
# What each plugin entry point registered when it loaded: the module it imported, its
# sections and its columns. reload() forgets them, and restores them where the module is
# still the one imported (its decorators do not run again).
_Registered = tuple[object, list[Section], list[Column]]
_registered_by: dict[str, _Registered] = {}
_forgotten: dict[str, _Registered] = {}


def compare_column(name: str, label: str, *, section: str, value: Callable[[dict], object],
                   unit: str = "", scale: float = 1.0, fmt: str = ".3g", note: str = "",
                   order: float | None = None) -> None:
    """Register a column of the comparison page (beside the section that writes its number).

    Registering a name again replaces the earlier column.

    Parameters
    ----------
    name : str
        The column's identifier (``data-column`` on the page, the key of ``comparison.json``).
    label : str
        The column's header.
    section : str
        The section whose number it is (the page links each value to it).
    value : callable
        ``value(sidecar) -> float, str or None``: the number, in SI units, from the pair's
        sidecar (a missing key means the pair has none).
    unit : str, optional
        The unit shown (after ``scale``).
    scale : float, optional
        Factor from the SI value to the shown one (1e6 for um, 100 for %).
    fmt : str, optional
        Format of the shown number (a float format: ``".3g"``, ``".0f"``).
    note : str, optional
        What the number is, under the table.
    order : float or None, optional
        Its place among the columns; None: its section's order.

    Raises
    ------
    ValueError
        ``fmt`` does not format a float (the page formats every number as one).
    """
    try:
        format(1.0, fmt)
    except ValueError as err:
        raise ValueError(f"comparison column {name!r}: fmt {fmt!r} does not format a float "
                         f"({err}); numbers are floats: use e.g. '.0f' or '.3g'") from None
    _COLUMNS[name] = Column(name, label, section, value, unit, scale, fmt, note, order)


def columns() -> list[Column]:
    """Every registered column, in the report order of their sections.

    Returns
    -------
    list of Column
    """
    order = {s.name: s.order for s in registered()}
    names = list(_COLUMNS)
    return sorted(_COLUMNS.values(), key=lambda c: (
        c.order if c.order is not None else order.get(c.section, float("inf")),
        names.index(c.name)))


def section(name: str, title: str, *, needs: tuple[str, ...] = (), order: float = 100.0,
            source: str = "wetclutch", missing: str = "") -> Callable[[Callable], Callable]:
    """Decorator registering ``func(ctx)`` as the report section ``name``.

    Parameters
    ----------
    name : str
        Identifier (letters, digits, ``_``, ``.`` and ``-``); registering a name again
        replaces the earlier section.
    title : str
        The heading shown in the report and the index.
    needs : tuple of str, optional
        Dataset kinds of which the pair needs at least one (default: none, always rendered).
    order : float, optional
        Position in the report; the built-in sections use 10..130.
    source : str, optional
        Who provides it (plugins: their distribution, filled in when loaded).
    missing : str, optional
        The note shown when the pair has none of ``needs`` (Markdown).

    Raises
    ------
    ValueError
        ``name`` has other characters than letters, digits, ``_``, ``.`` and ``-``.
    """
    if not NAME.fullmatch(name):
        raise ValueError(f"report section name {name!r}: use letters, digits, '_', '.' and "
                         "'-' (it is the section's anchor on the page)")

    def decorator(func: Callable[[Context], None]) -> Callable[[Context], None]:
        _SECTIONS[name] = Section(name, title, tuple(needs), func, float(order), source, missing)
        return func
    return decorator


def _load() -> None:
    """Load the plugins' sections once (the built-in ones register when
    :mod:`wetclutch.workflows.report` is imported)."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    try:
        for ep in entry_points(group=GROUP):
            before, before_columns = set(_SECTIONS), set(_COLUMNS)
            obj = ep.load()
            module = sys.modules.get(ep.module)
            old = _forgotten.get(ep.value)
            if set(_SECTIONS) == before and old is not None and old[0] is module:
                _SECTIONS.update({sec.name: sec for sec in old[1]})
                _COLUMNS.update({col.name: col for col in old[2]})
            source = ep.dist.name if ep.dist else ep.value
            for name in set(_SECTIONS) - before:
                s = _SECTIONS[name]
                _SECTIONS[name] = Section(s.name, s.title, s.needs, s.render, s.order, source,
                                          s.missing)
            _registered_by[ep.value] = (
                module, [_SECTIONS[n] for n in set(_SECTIONS) - before],
                [_COLUMNS[n] for n in set(_COLUMNS) - before_columns])
            if callable(obj) and not any(s.render is obj for s in _SECTIONS.values()):
                raise TypeError(f"report section plugin {ep.name} = {ep.value} ({source}) is "
                                "not registered: decorate it with "
                                "wetclutch.workflows.report.section")
    finally:
        _forgotten.clear()


def reload() -> None:
    """Forget what the plugins registered (their sections, and the comparison columns they
    added) and find the installed plugins again, after installing or removing one. Sections
    registered in this process (by a script or a test) stay."""
    global _plugins_loaded
    _forgotten.update(_registered_by)
    _registered_by.clear()
    for _, sections, cols in _forgotten.values():
        for sec in sections:
            _SECTIONS.pop(sec.name, None)
        for col in cols:
            _COLUMNS.pop(col.name, None)
    _plugins_loaded = False


def registered() -> list[Section]:
    """Every registered section, built-in and plugin, in report order."""
    _load()
    return sorted(_SECTIONS.values(), key=lambda s: (s.order, s.name))


def get(name: str) -> Section:
    """The section ``name`` (``KeyError`` naming the registered ones otherwise).

    Parameters
    ----------
    name : str
        The section's name, e.g. ``friction``.

    Returns
    -------
    wetclutch.workflows.report.Section
        The registered section.

    Raises
    ------
    KeyError
        No section of that name; the message lists the registered ones.
    """
    _load()
    try:
        return _SECTIONS[name]
    except KeyError:
        raise KeyError(f"no report section {name!r} (registered: "
                       f"{', '.join(s.name for s in registered())})") from None


def show(ctx: Context, name: str) -> None:
    """Render the section ``name`` for ``ctx``: its heading, then its function, or a note
    naming the data kinds the pair lacks.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered; its ``current`` becomes ``name``.
    name : str
        The section's name.
    """
    s = get(name)
    ctx.current = name
    ctx.markdown(f"<a id='section-{name}'></a>\n\n## {md_text(s.title)}")
    if s.needs and not any(ctx.records(kind) for kind in s.needs):
        ctx.markdown(s.missing or f"No {' or '.join(s.needs)} data for this pair in the store.")
        return
    ctx.numbers.setdefault("sections", {})[name] = s.title
    s.render(ctx)


def title(ctx: Context) -> None:
    """The report's opening: the pair, its data in the store, where its tables are, and the
    verdicts of its sections (filled in as they run).

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    records = ctx.db.records(material=ctx.material, fluid=ctx.fluid)

    def counts(found: Counter) -> str:
        return ", ".join(f"{n} {md_code(kind)}" for kind, n in sorted(found.items())) or "none"

    link = urllib.parse.quote(ctx.stem)
    ctx.markdown(
        f"# {md_text(ctx.material)} with {md_text(ctx.fluid)}\n\n"
        f"**Data**: lab datasets {counts(Counter(r.kind for r in records if r.source_file))}; "
        f"made from them {counts(Counter(r.kind for r in records if not r.source_file))}. "
        f"**Tables**: every table of this report in [{md_text(ctx.stem)}.xlsx]({link}.xlsx) "
        f"(a sheet each) and as CSV in [{md_text(ctx.stem)}.tables]({link}.tables/). How the "
        f"report was made: [the appendix](#{APPENDIX}).")
    # the sections give their verdicts later: nbclient writes each update into this output
    if get_ipython() is not None:
        ctx._verdicts = display(Markdown(_verdict_list(ctx)), display_id=True)


def appendix(ctx: Context) -> None:
    """The report's last part, how it was made: the store, the wetclutch version, the
    parameters, the sections the registry gave and the files beside the report.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report being rendered.
    """
    sections = "\n".join(f"- {md_code(s.name)}: {md_text(s.title)} ({md_text(s.source)})"
                          for s in registered())
    stem = md_text(ctx.stem)
    ctx.markdown(
        f"<a id='{APPENDIX}'></a>\n\n## How this report was made\n\n"
        f"From the store {md_code(Path(ctx.store).resolve())} by wetclutch {__version__}: "
        "papermill executed the report template (`wetclutch report`) with the parameters "
        f"material {md_code(ctx.material)}, fluid {md_code(ctx.fluid)} and out "
        f"{md_code(ctx.out)}. The renderer appended one cell per registered section "
        "(`wetclutch.workflows.report.registered`: the built-in ones and those of plugins, "
        "entry-point group `wetclutch.report_sections`) and a last cell that writes the files "
        "below; each section reads the store and says so where its data is missing. Equation "
        "and figure numbers refer to Marklund (2008).\n\n"
        f"The sections, in order (name: title, from):\n\n{sections}\n\n"
        f"Beside this page: {stem}.ipynb (the executed notebook), {stem}.json (the key "
        "numbers, which the comparison page reads), "
        f"{stem}.xlsx (every table, a sheet each) and {stem}.tables/NAME.csv (each table).")


def write_tables(ctx: Context, folder: str | Path | None = None) -> Path:
    """Write every table of the report as a sheet of ``report_MATERIAL_FLUID.xlsx`` and as
    ``report_MATERIAL_FLUID.tables/NAME.csv``, and return the workbook's path.

    The CSV files are UTF-8 with a byte-order mark (a spreadsheet then reads them as UTF-8);
    a CSV file of a table the report no longer has is removed.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report: its ``tables``.
    folder : str or Path, optional
        Where (default: the report's ``out`` folder; the renderer gives the folder it renders
        in, and publishes the tables with the page).

    Returns
    -------
    pathlib.Path
        The workbook's path.
    """
    folder = Path(ctx.out if folder is None else folder)
    frames = {key: pd.DataFrame(t["rows"], columns=t["header"]) for key, t in ctx.tables.items()}
    csv = folder / f"{ctx.stem}.tables"
    csv.mkdir(exist_ok=True)
    for stale in set(csv.glob("*.csv")) - {csv / f"{key}.csv" for key in frames}:
        stale.unlink()
    for key, frame in frames.items():
        with atomic_target(csv / f"{key}.csv", suffix=".csv") as tmp:
            frame.to_csv(tmp, index=False, encoding="utf-8-sig")   # as wetclutch export
    write_workbook(frames, folder / f"{ctx.stem}.xlsx")
    return folder / f"{ctx.stem}.xlsx"


def write_sidecar(ctx: Context, folder: str | Path | None = None) -> Path:
    """Write the key numbers beside the report and return the path.

    Parameters
    ----------
    ctx : wetclutch.workflows.report.Context
        The report: its pair and ``numbers`` are written to
        ``report_MATERIAL_FLUID.json``.
    folder : str or Path, optional
        Where (default: the report's ``out`` folder; the renderer gives the folder it renders
        in, and publishes the sidecar with the page).

    Returns
    -------
    pathlib.Path
        The sidecar's path.
    """
    path = Path(ctx.out if folder is None else folder) / f"{ctx.stem}.json"
    path.write_text(json.dumps({"material": ctx.material, "fluid": ctx.fluid, **ctx.numbers},
                               indent=2, default=float))
    return path
