"""Content-addressed ids and the lineage of stored datasets.

A fitted or derived dataset is named by what made it: the ids and sha256 of its inputs, its
settings and the algorithm version of its kind (a number bumped when that kind's results
change, not the package's commit, so that an upgrade redoes only what it changed). The same
inputs give the same id, so a rerun finds its earlier result instead of adding a copy, and a
product is stale exactly when the id it would get now is not in the store.

Datasets of one *slot* (kind, pair and settings: "the pooled friction surface of
bronze/ATF") replace each other: the newest is current, the others stay in the store marked
``superseded_by``.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np
import xarray as xr


def _digest(value: object) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=str).encode()).hexdigest()


def content_key(kind: str, material: str, fluid: str, inputs: list[dict], settings: dict,
                version: int) -> str:
    """The sha256 (hex) that names a product: its kind, pair, inputs, settings and version.

    Parameters
    ----------
    kind : str
        The product's kind (``"friction_surface"``...).
    material, fluid : str
        Its pair (``fluid`` ``"none"`` for material-level products).
    inputs : list of dict
        ``{"id", "sha256"}`` of every dataset it is computed from (order does not matter).
    settings : dict
        The options that made it (JSON-serialisable).
    version : int
        The algorithm version of the kind.

    Returns
    -------
    str
        64 hex digits; a product's id is ``KIND-`` and the first 16.
    """
    pairs = sorted((str(i["id"]), str(i.get("sha256"))) for i in inputs)
    return _digest([kind, material, fluid, pairs, settings, int(version)])


def slot_key(kind: str, material: str, fluid: str, settings: dict) -> str:
    """The sha256 (hex) of a product's slot: what it is, without the inputs it came from.

    Parameters
    ----------
    kind : str
        The product's kind.
    material, fluid : str
        Its pair.
    settings : dict
        The options that made it.

    Returns
    -------
    str
        64 hex digits.
    """
    return _digest([kind, material, fluid, settings])


def data_digest(ds: xr.Dataset) -> str:
    """The sha256 (hex) of a dataset's variables and their values: the settings of a dataset
    added without any (its content names it).

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset.

    Returns
    -------
    str
        64 hex digits.
    """
    h = hashlib.sha256()
    for name in sorted(map(str, ds.variables)):
        var = ds[name]
        h.update(name.encode())
        h.update(repr(var.dims).encode())
        values = np.asarray(var.values)
        h.update(values.tobytes() if values.dtype != object else repr(values.tolist()).encode())
    return h.hexdigest()
