"""The index of all reports as a comparison page: which pair to build discs from.

One table of every pair with the numbers that decide, each read from the pair's sidecar (what
its report computed; nothing is rerun here) and linked to the section of the report it comes
from; the table sorts by any column in the browser. A ranking against stated criteria
(``report --all --rank-by``), and overlay figures of all pairs, interactive (Plotly, its script
inlined so the page is one file that opens without a network) with a static matplotlib PNG of
each for print. The columns are registered with the sections
(:func:`wetclutch.workflows.report.compare_column`), so a section a model or a plugin adds puts
its numbers here too.
"""

from __future__ import annotations

import html
import json
import math
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wetclutch.wcdata import InputError, atomic_target, write_text_atomic, write_workbook
from wetclutch.workflows.report._figures import overlay_figures
from wetclutch.workflows.report._registry import Column, columns
from wetclutch.workflows.report._style import PRINT_CSS


@dataclass(frozen=True)
class Criterion:
    """One ranking criterion: pairs are ordered by ``key`` (smaller first; None last).

    Parameters
    ----------
    name : str
        Its name on the command line (``--rank-by``).
    text : str
        What it asks for, shown on the page.
    key : callable
        ``key(values) -> float or None`` on a pair's column values (by column name).
    """

    name: str
    text: str
    key: Callable[[dict], float | None]


def _neg(x):
    return None if x is None else -x


CRITERIA = {c.name: c for c in (
    Criterion("positive_slope", "d(mu)/dv positive everywhere in the fitted range (damps "
              "shudder, Fig. 3.5)",
              lambda v: None if v.get("slope_min") is None else float(v["slope_min"] <= 0)),
    Criterion("friction", "highest friction (mu at 0.2 m/s and 40 degC)",
              lambda v: _neg(v.get("mu_40"))),
    Criterion("fade", "lowest fade of the friction from 40 to 80 degC at 0.2 m/s",
              lambda v: v.get("fade")),
    Criterion("temperature", "lowest peak interface temperature on the reference duty",
              lambda v: v.get("reference_peak")),
    Criterion("gap", "smallest gap between simulation and the rig traces",
              lambda v: v.get("trace_gap")),
)}
DEFAULT_RANKING = ("positive_slope", "friction", "fade")


def criteria(text: str | None) -> list[Criterion]:
    """The ranking criteria ``text`` names (comma-separated), in order.

    Parameters
    ----------
    text : str or None
        E.g. ``"positive_slope,friction,fade"``; None: ``DEFAULT_RANKING``.

    Returns
    -------
    list of Criterion

    Raises
    ------
    InputError
        An unknown criterion (the known ones named), or none.
    """
    names = DEFAULT_RANKING if text is None else tuple(n.strip() for n in text.split(",")
                                                       if n.strip())
    unknown = [n for n in names if n not in CRITERIA]
    if unknown or not names:
        raise InputError((f"--rank-by {text!r}: unknown criterion {unknown[0]!r}" if unknown
                          else f"--rank-by {text!r}: no criterion")
                         + f" (criteria: {', '.join(CRITERIA)})")
    return [CRITERIA[n] for n in names]


def values(sidecar: dict, cols: list[Column]) -> dict:
    """A pair's value of every column (None where its report has no such number).

    Parameters
    ----------
    sidecar : dict
        The numbers the pair's report wrote.
    cols : list of Column
        The columns.

    Returns
    -------
    dict
        Column name -> value (SI number or text) or None.
    """
    out = {}
    for c in cols:
        try:
            v = c.value(sidecar)
        except (KeyError, IndexError, TypeError):   # the section had no data for the pair
            v = None
        if isinstance(v, (int, float, np.floating)) and not isinstance(v, bool):
            v = float(v) if math.isfinite(v) else None
        out[c.name] = v
    return out


def rank(rows: list[dict], chosen: list[Criterion]) -> list[dict]:
    """``rows`` (each with ``values``) in the order of the criteria, lexicographically.

    Parameters
    ----------
    rows : list of dict
        One per pair, with its column ``values``.
    chosen : list of Criterion
        The criteria, the first deciding first.

    Returns
    -------
    list of dict
        The rows, best first; a pair without a criterion's number comes after those with it.
    """
    def key(row):
        out = []
        for c in chosen:
            k = c.key(row["values"])
            out += [k is None, 0.0 if k is None else k]
        return out
    return sorted(rows, key=key)


def _attr(text: str) -> str:
    return html.escape(text, quote=True)


def _href(page: str, section: str = "") -> str:
    return _attr(urllib.parse.quote(page) + (f"#section-{urllib.parse.quote(section)}"
                                             if section else ""))


def _cell(c: Column, value, page: str, mark: str | None = None) -> str:
    dagger = (f" <span class='mark' title='{_attr(mark)}'>&dagger;</span>" if mark else "")
    if value is None:   # a marked missing value says why (a term the design held)
        return f"<td data-column='{_attr(c.name)}' data-value=''>-{dagger}</td>"
    if isinstance(value, str):
        shown, raw = value, value
    else:
        shown, raw = format(value * c.scale, c.fmt), repr(float(value))
    return (f"<td data-column='{_attr(c.name)}' data-value='{_attr(raw)}'>"
            f"<a href='{_href(page, c.section)}'>{html.escape(shown)}</a>{dagger}</td>")


def _marks(rows: list[dict], cols: list[Column]) -> str:
    """The legend of the marked values: pair, column and why."""
    labels = {c.name: c.label for c in cols}
    items = [f"<li>{html.escape(r['sidecar']['material'])}/{html.escape(r['sidecar']['fluid'])}"
             f", {html.escape(labels.get(name, name))}: {html.escape(text)}</li>"
             for r in rows for name, text in r["sidecar"].get("marks", {}).items()]
    if not items:
        return ""
    return ("<p class='note'>&dagger; marked values (their reports say more):</p>"
            f"<ul class='marks'>{''.join(items)}</ul>")


SORT_JS = """
for (const table of document.querySelectorAll('table.sortable')) {
  table.querySelectorAll('th').forEach((th, col) => th.addEventListener('click', () => {
    const body = table.tBodies[0], rows = Array.from(body.rows);
    const up = th.getAttribute('aria-sort') !== 'ascending';
    table.querySelectorAll('th').forEach(h => h.removeAttribute('aria-sort'));
    th.setAttribute('aria-sort', up ? 'ascending' : 'descending');
    const value = r => r.cells[col].dataset.value;
    rows.sort((a, b) => {
      const x = value(a), y = value(b);
      if (x === '' || y === '') return (x === '') - (y === '');   // no number: last
      const nx = Number(x), ny = Number(y);
      const d = isNaN(nx) || isNaN(ny) ? x.localeCompare(y) : nx - ny;
      return up ? d : -d;
    });
    rows.forEach(r => body.appendChild(r));
  }));
}
"""


def page(sidecars: list[dict], pages: list[str], rank_by: str | None = None) -> str:
    """The comparison page (one self-contained HTML document).

    Parameters
    ----------
    sidecars : list of dict
        Every pair's sidecar numbers (``report_MATERIAL_FLUID.json``).
    pages : list of str
        Each pair's report file name, beside the page.
    rank_by : str, optional
        The ranking criteria (:func:`criteria`).

    Returns
    -------
    str
        The HTML.
    """
    chosen = criteria(rank_by)
    cols = columns()
    rows = [{"sidecar": s, "page": p, "values": values(s, cols)}
            for s, p in zip(sidecars, pages, strict=True)]
    head = "".join(f"<th title='{_attr(c.section)}'>{html.escape(c.label)}"
                   + (f" [{html.escape(c.unit)}]" if c.unit else "") + "</th>" for c in cols)
    body = "\n".join(
        f"<tr><td data-value='{_attr(r['sidecar']['material'])}'>"
        f"<a href='{_href(r['page'])}'>{html.escape(r['sidecar']['material'])}</a></td>"
        f"<td data-value='{_attr(r['sidecar']['fluid'])}'>"
        f"{html.escape(r['sidecar']['fluid'])}</td>"
        + "".join(_cell(c, r["values"][c.name], r["page"],
                        r["sidecar"].get("marks", {}).get(c.name)) for c in cols) + "</tr>"
        for r in rows)
    ranked = rank(rows, chosen)
    ranking = "\n".join(
        f"<li><a href='{_href(r['page'])}'>{html.escape(r['sidecar']['material'])} with "
        f"{html.escape(r['sidecar']['fluid'])}</a>: "
        + "; ".join(_reason(c, r["values"]) for c in chosen) + "</li>" for r in ranked)
    figures, script = overlay_figures(sidecars)
    lines = "".join(
        f"<tr><td><a href='{_href(r['page'])}'>{html.escape(r['sidecar']['material'])}/"
        f"{html.escape(r['sidecar']['fluid'])}</a></td>"
        f"<td>{html.escape(verdict(r['sidecar']))}</td>"
        f"<td>{html.escape(', '.join(r['sidecar'].get('sections', {}).values()))}</td></tr>"
        for r in rows)
    stated = "".join(f"<li>{html.escape(c.text)} (<code>{c.name}</code>)</li>" for c in chosen)
    return f"""<!doctype html>
<html><head><meta charset='utf-8'><title>wetclutch: comparison of the pairs</title>
<style>{PRINT_CSS}</style><script>{script}</script></head><body>
<h1>Which pair to build discs from</h1>
<p>{len(rows)} material/fluid pairs. Every number is the one its pair's report computed
(its sidecar <code>report_MATERIAL_FLUID.json</code>), linked to the section it comes from;
nothing on this page is rerun. Click a column's header to sort by it.</p>
<section id='table'><h2>The numbers that decide</h2>
<div class='wide'><table class='sortable' id='pairs'><thead><tr><th>material</th><th>fluid</th>
{head}</tr></thead><tbody>
{body}
</tbody></table></div>
<p class='note'>{_notes(cols)}</p>{_marks(rows, cols)}
<p class='note'>The table for a spreadsheet: <a href='index.csv'>index.csv</a>, and
<a href='index.xlsx'>index.xlsx</a> with the ranking, the marks and the verdicts (numbers
unrounded, in the units of the headers).</p></section>
<section id='ranking'><h2>Ranking</h2>
<p>Ranked by, in this order
(<code>wetclutch report --all --rank-by {','.join(c.name for c in chosen)}</code>;
criteria: {', '.join(CRITERIA)}):</p>
<ol class='criteria'>{stated}</ol>
<ol id='ranked'>{ranking}</ol></section>
{figures}
<section id='verdicts'><h2>Each pair in one line</h2>
<table><thead><tr><th>pair</th><th>verdicts</th><th>sections with data</th></tr></thead>
<tbody>{lines}</tbody></table></section>
<script>{SORT_JS}</script>
</body></html>
"""


def verdict(sidecar: dict) -> str:
    """One line on a pair: every section's verdict, in report order.

    Parameters
    ----------
    sidecar : dict
        The numbers a report wrote (``report_MATERIAL_FLUID.json``).

    Returns
    -------
    str
        The verdicts joined by "; ", or "no fitted friction yet".
    """
    return "; ".join(sidecar.get("verdicts", {}).values()) or "no fitted friction yet"


def _reason(c: Criterion, v: dict) -> str:
    k = c.key(v)
    if k is None:
        return f"{c.name}: no number"
    if c.name == "positive_slope":
        return "d(mu)/dv positive everywhere" if k == 0 else \
            f"d(mu)/dv down to {v['slope_min']:.3g} s/m"
    shown = {"friction": lambda: f"mu {v['mu_40']:.3f}",
             "fade": lambda: f"fade {100 * v['fade']:.1f} %",
             "temperature": lambda: f"peak {v['reference_peak']:.1f} degC",
             "gap": lambda: f"rig-trace gap {v['trace_gap']:.3g}"}
    return shown[c.name]()


def _notes(cols: list[Column]) -> str:
    return " ".join(f"<b>{html.escape(c.label)}</b>: {html.escape(c.note)}." for c in cols
                    if c.note)


def tables(sidecars: list[dict], rank_by: str | None = None) -> dict[str, pd.DataFrame]:
    """The comparison page's tables for a spreadsheet: the numbers that decide (a row per
    pair, each column's number unrounded in the unit of its header), the ranking, the marked
    values and each pair's verdicts.

    Parameters
    ----------
    sidecars : list of dict
        Every pair's sidecar numbers.
    rank_by : str, optional
        The ranking criteria (:func:`criteria`).

    Returns
    -------
    dict of str to pandas.DataFrame
        ``comparison``, ``ranking``, ``marks`` and ``verdicts``.
    """
    cols = columns()
    rows = [{"sidecar": s, "values": values(s, cols)} for s in sidecars]
    heads = {c.name: c.label + (f" [{c.unit}]" if c.unit else "") for c in cols}

    def shown(c: Column, v):
        return v * c.scale if isinstance(v, float) else v

    chosen = criteria(rank_by)
    pair = ("material", "fluid")
    return {
        "comparison": pd.DataFrame(
            [[r["sidecar"][k] for k in pair] + [shown(c, r["values"][c.name]) for c in cols]
             for r in rows], columns=[*pair, *heads.values()]),
        "ranking": pd.DataFrame(
            [[n, *(r["sidecar"][k] for k in pair), "; ".join(_reason(c, r["values"])
                                                            for c in chosen)]
             for n, r in enumerate(rank(rows, chosen), start=1)],
            columns=["rank", *pair, "by " + ", ".join(c.name for c in chosen)]),
        "marks": pd.DataFrame(
            [[*(r["sidecar"][k] for k in pair), heads.get(name, name), text]
             for r in rows for name, text in r["sidecar"].get("marks", {}).items()],
            columns=[*pair, "column", "why marked"]),
        "verdicts": pd.DataFrame([[*(s[k] for k in pair), verdict(s)] for s in sidecars],
                                 columns=[*pair, "verdicts"]),
    }


def write(out: str | Path, results: list[dict], rank_by: str | None = None) -> Path:
    """Write ``index.html`` in ``out`` for the rendered ``results``, with ``index.csv`` (its
    table of the numbers that decide) and ``index.xlsx`` (that table, the ranking, the marks
    and the verdicts, a sheet each) beside it, each atomically.

    Parameters
    ----------
    out : str or Path
        The report folder.
    results : list of dict
        :func:`wetclutch.workflows.report.render`'s results (their ``sidecar`` and ``html``).
    rank_by : str, optional
        The ranking criteria.

    Returns
    -------
    pathlib.Path
        The page.
    """
    sidecars = [r["sidecar"] for r in results]
    path = Path(out) / "index.html"
    # the spreadsheet's files before the page that links them
    found = tables(sidecars, rank_by)
    with atomic_target(Path(out) / "index.csv", suffix=".csv") as tmp:
        found["comparison"].to_csv(tmp, index=False, encoding="utf-8-sig")   # as export
    write_workbook(found, Path(out) / "index.xlsx")
    write_text_atomic(page(sidecars, [Path(r["html"]).name for r in results], rank_by), path)
    cols = columns()
    write_text_atomic(json.dumps([{"material": s["material"], "fluid": s["fluid"],
                                   **values(s, cols)} for s in sidecars], indent=1) + "\n",
                      Path(out) / "comparison.json")
    return path
