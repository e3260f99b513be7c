"""A dataset as the tables a spreadsheet opens: CSV, or an Excel workbook (openpyxl).

A dataset's variables share dimensions in groups (a pin-on-disc run's channels over its
samples; a friction surface's fitted grid over speed and temperature, its coefficients over
``param``): each group is one table, a row per point of its dimensions, a column per dimension
and variable, headed ``name [units]``. A workbook holds every group (a sheet each) and an
``attributes`` sheet of the dataset's and its variables' attributes (provenance, derivations,
units); a CSV holds one group and no attributes (comment lines break a spreadsheet's import).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from wetclutch.wcdata._errors import InputError
from wetclutch.wcdata._store import atomic_target

FORMATS = {".csv": "csv", ".xlsx": "xlsx"}
SCALAR = "scalar"                 # the group of the variables without dimensions
ATTRIBUTES = "attributes"         # the workbook's sheet of the attributes
DATASET = "(dataset)"             # its rows of the dataset's own attributes
SHEET_NAME = 31                   # Excel's longest sheet name
SHEET_FORBIDDEN = str.maketrans({c: "_" for c in "[]:*?/\\"})
EXCEL_ROWS = 1_048_576            # a sheet's rows, its header row among them
EXCEL_CELL = 32_767               # the characters a cell holds
# CSV in UTF-8 with a byte-order mark: a spreadsheet opens it as UTF-8 (without one, Excel
# reads a non-ASCII material or unit in the local code page); pandas and csv ("utf-8-sig")
# read it back
CSV_ENCODING = "utf-8-sig"


def _header(name: str, var: xr.Variable | xr.DataArray) -> str:
    units = var.attrs.get("units", "")
    return f"{name} [{units}]" if units else name


def _groups(ds: xr.Dataset) -> dict[str, tuple[tuple[str, ...], list[str]]]:
    """Group name (its dimensions, comma-joined) -> (dimensions, variables), data variables
    and coordinates that are not a dimension's own, in the dataset's order; a dimension that
    only has its coordinate is a group of its own."""
    found: dict[tuple[str, ...], list[str]] = {}
    for name in [*ds.data_vars, *(c for c in ds.coords if c not in ds.dims)]:
        found.setdefault(ds[name].dims, []).append(name)
    for dim in ds.dims:
        if dim in ds.coords and not any(dim in dims for dims in found):
            found[(dim,)] = []
    return {",".join(dims) or SCALAR: (dims, names) for dims, names in found.items()}


def tables(ds: xr.Dataset) -> dict[str, pd.DataFrame]:
    """The dataset's tables, one per group of variables sharing dimensions.

    Parameters
    ----------
    ds : xarray.Dataset
        Any dataset.

    Returns
    -------
    dict of str to pandas.DataFrame
        Group name (its dimensions, comma-joined: ``sample``, ``grid_v,grid_T``; ``scalar``
        for the variables without dimensions) -> its table: a column per dimension (its
        coordinate, or the row number where it has none) and per variable, headed
        ``name [units]``.
    """
    out = {}
    for group, (dims, names) in _groups(ds).items():
        part = xr.Dataset({n: ds[n].variable for n in names},
                          coords={d: ds[d] for d in dims if d in ds.coords})
        frame = part.to_dataframe().reset_index() if dims else \
            pd.DataFrame({n: [ds[n].values.item()] for n in names})
        headers = {n: _header(n, ds[n]) for n in [*dims, *names] if n in ds.variables}
        out[group] = frame[[*dims, *names]].rename(columns=headers)
    return out


def sheet_names(names: list[str]) -> list[str]:
    """Excel sheet names for ``names``: at most 31 characters, none of ``[]:*?/\\``, and
    unique as Excel compares them (ignoring case); a clash gets ``~2``, ``~3``.

    Parameters
    ----------
    names : list of str
        The tables' names.

    Returns
    -------
    list of str
        The sheet names, in the same order (a valid unique name is kept).
    """
    out: list[str] = []
    for name in names:
        base = name.translate(SHEET_FORBIDDEN).strip("'")[:SHEET_NAME] or "sheet"
        sheet, n = base, 1
        while sheet.lower() in {s.lower() for s in out}:
            n += 1
            sheet = f"{base[:SHEET_NAME - len(str(n)) - 1]}~{n}"
        out.append(sheet)
    return out


def write_workbook(sheets: Mapping[str, pd.DataFrame], path: str | Path) -> list[str]:
    """Write ``sheets`` as an Excel workbook (openpyxl), a sheet per table, atomically.

    Parameters
    ----------
    sheets : mapping of str to pandas.DataFrame
        Table name -> table (its columns' names are the header row; missing numbers are
        empty cells).
    path : str or Path
        The ``.xlsx`` file; its folder must exist. A failed write leaves it as it was.

    Returns
    -------
    list of str
        The sheet names, in order (the tables' names, shortened and made unique where Excel
        needs it).

    Raises
    ------
    InputError
        A table has more rows than a sheet holds (1048575 below the header).
    """
    names = sheet_names(list(sheets)) if sheets else ["no tables"]
    frames = list(sheets.values()) or [pd.DataFrame({"": ["no table in this report"]})]
    for name, frame in zip(names, frames, strict=True):
        if len(frame) >= EXCEL_ROWS:
            raise InputError(f"table {name!r} has {len(frame)} rows, more than an Excel sheet "
                             f"holds ({EXCEL_ROWS - 1}): write it as CSV", file=str(path))
    with atomic_target(path, suffix=".xlsx") as tmp, \
            pd.ExcelWriter(tmp, engine="openpyxl") as writer:
        for name, frame in zip(names, frames, strict=True):
            frame.to_excel(writer, sheet_name=name, index=False)
    return names


def _text(value) -> str:
    if isinstance(value, np.ndarray):
        return json.dumps(value.tolist())
    return str(value)


def attribute_table(ds: xr.Dataset) -> pd.DataFrame:
    """The dataset's attributes and each variable's, one per row (``variable``, ``attribute``,
    ``value``); a value longer than a cell holds continues on the next rows
    (``provenance (2/3)``).

    Parameters
    ----------
    ds : xarray.Dataset
        Any dataset.

    Returns
    -------
    pandas.DataFrame
        The dataset's own attributes first (``variable`` is ``(dataset)``), then each
        variable's.
    """
    rows = []
    for owner, attrs in [(DATASET, ds.attrs), *((n, ds[n].attrs) for n in ds.variables)]:
        for key, value in attrs.items():
            text = _text(value)
            parts = [text[i:i + EXCEL_CELL] for i in range(0, len(text), EXCEL_CELL)] or [""]
            rows += [(owner, key if len(parts) == 1 else f"{key} ({k}/{len(parts)})", part)
                     for k, part in enumerate(parts, start=1)]
    return pd.DataFrame(rows, columns=["variable", "attribute", "value"])


def export_table(ds: xr.Dataset, path: str | Path, fmt: str | None = None,
                 group: str | None = None) -> list[str]:
    """Write a dataset as a table: CSV (one group of variables) or an Excel workbook (every
    group, and the attributes), atomically.

    Each group of variables sharing dimensions is a table, headed
    ``name [units]``. A workbook has a sheet per group and an ``attributes`` sheet
    (the dataset's and each variable's: provenance, derivations, units; a value longer than
    a cell holds continues on the next rows); a CSV (UTF-8 with a byte-order
    mark, so that a spreadsheet reads it as UTF-8) has no room for the attributes.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset (a store's ``Store.open(id)``, a fitted ``--out`` file).
    path : str or Path
        The file written; its folder must exist. A failed write leaves it as it was.
    fmt : {"csv", "xlsx"}, optional
        The format (default: from the suffix, ``.csv`` or ``.xlsx``).
    group : str, optional
        The group to write (its dimensions, comma-joined: ``sample``, ``grid_v,grid_T``);
        CSV needs it when the dataset has more than one group; a workbook then holds that
        group and the attributes.

    Returns
    -------
    list of str
        The groups written (a workbook: its sheets, in order, the attributes last).

    Raises
    ------
    InputError
        An unknown format or group, a suffix that is not the format's, a CSV of a dataset with
        several groups and no ``group`` (the groups named), or a group too long for a sheet.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    fmt = fmt or FORMATS.get(suffix)
    if fmt not in FORMATS.values():
        raise InputError(f"unknown table format {fmt!r} (formats: csv, xlsx; or a file "
                         "ending .csv or .xlsx)", file=str(path))
    if suffix != f".{fmt}":
        raise InputError(f"the file's suffix {path.suffix or '(none)'!r} is not the format's: "
                         f"name it *.{fmt}", file=str(path))
    found = tables(ds)
    if group is not None:
        if group not in found:
            raise InputError(f"no group {group!r} of variables in the dataset (groups: "
                             f"{', '.join(found)})", file=str(path))
        found = {group: found[group]}
    if fmt == "xlsx":
        return write_workbook({**found, ATTRIBUTES: attribute_table(ds)}, path)
    if len(found) > 1:
        listing = "; ".join(f"{g}: {', '.join(f.columns)}" for g, f in found.items())
        raise InputError(f"the dataset has {len(found)} groups of variables sharing dimensions "
                         f"({listing}) and a CSV holds one: choose one with --group, or write "
                         "them all with --xlsx (a sheet each, and the attributes)",
                         file=str(path))
    with atomic_target(path, suffix=".csv") as tmp:
        next(iter(found.values())).to_csv(tmp, index=False, encoding=CSV_ENCODING)
    return list(found)
