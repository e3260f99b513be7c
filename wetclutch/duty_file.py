"""Reading a slip/force history from a CSV for ``wetclutch simulate --duty FILE``.

Columns: ``time`` and ``slip_speed`` (any speed unit: rpm, rad/s), optionally ``axial_force``
(N, kN) and ``temperature`` (its first value is the start temperature), with units in the
header or a units row, as the lab readers accept.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simulate.duty import DutyCycle
from wcdata.errors import InputError
from wcdata.readers.text import normalize_name, parse_table
from wcdata.units import convert

COLUMNS = {"time": ("s", ("time", "t")),
           "slip_speed": ("rad s-1", ("slip_speed", "slip", "speed", "delta_omega")),
           "axial_force": ("N", ("axial_force", "force", "load")),
           "temperature": ("degC", ("temperature", "start_temperature", "temp"))}


def read_duty(path: str | Path, force: float | None,
              start_temperature: float | None) -> DutyCycle:
    """The duty in ``path``; ``force`` and ``start_temperature`` fill or override the file."""
    file = str(path)
    table = parse_table(path)
    by_name = {normalize_name(c.name): c for c in table.columns}
    values = {}
    for key, (unit, aliases) in COLUMNS.items():
        col = next((by_name[a] for a in aliases if a in by_name), None)
        if col is None:
            continue
        if not col.unit:
            raise InputError(f"column {col.name!r} has no unit", file=file)
        if np.any(col.blank):
            raise InputError(f"column {col.name!r} has empty cells", file=file)
        values[key] = convert(col.values, col.unit, unit)
    for key in ("time", "slip_speed"):
        if key not in values:
            raise InputError(f"duty file needs a {key!r} column", file=file)
    if force is None and "axial_force" not in values:
        raise InputError("duty file has no axial_force column: give --force", file=file)
    if start_temperature is None and "temperature" not in values:
        raise InputError("duty file has no temperature column: give --start-temperature",
                         file=file)
    f = np.full(values["time"].size, float(force)) if force is not None else values["axial_force"]
    t0 = start_temperature if start_temperature is not None else float(values["temperature"][0])
    try:
        return DutyCycle(values["time"] - values["time"][0], values["slip_speed"], f, float(t0),
                         Path(path).stem)
    except InputError as err:
        raise err.in_file(file) from None
