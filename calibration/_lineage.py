"""What each fit is computed from, and the algorithm version of each fitted kind.

A fit's content-addressed id (``Store.add``) hashes the datasets it reads (every current
dataset of its input kinds for the pair, whether the fit then uses it or not), its settings and
the algorithm version of its kind; ``wetclutch update`` redoes a fit when the hash of its
inputs (``fit_key``) is not the one it last made it from.

Bump a kind's number when a change makes its results differ; an upgrade then redoes only the
fits of that kind and what was made from them.
"""

from __future__ import annotations

import hashlib
import json

import xarray as xr

from wetclutch.wcdata import Record, Store

ALGORITHM_VERSIONS = {
    "friction_surface": 1,
    "friction_matrix": 1,
    "roughness": 1,
    "permeability_result": 1,
    "modulus": 1,
    "flow_factors": 1,
    "drag_fit": 1,
    "cooling_flow": 1,
}

# the lab kinds each fit reads (``wetclutch calibrate WHAT``) and the kind it stores
FIT_INPUTS = {
    "friction": ("pin_on_disc",),
    "matrix": ("pin_on_disc",),
    "roughness": ("topography",),
    "permeability": ("permeability", "topography"),
    "modulus": ("compression",),
    "flow-factors": ("topography",),
    "drag": ("drag_curve",),
    "cooling-flow": ("rig_trace",),
}
FIT_KIND = {"friction": "friction_surface", "matrix": "friction_matrix",
            "roughness": "roughness", "permeability": "permeability_result",
            "modulus": "modulus", "flow-factors": "flow_factors", "drag": "drag_fit",
            "cooling-flow": "cooling_flow"}


def _reads(records: list[Record], what: str, material: str, fluid: str | None
           ) -> list[Record]:
    """Of ``records``, those a fit reads: its input kinds for the pair, with the material's
    material-level ones."""
    return [r for r in records if r.kind in FIT_INPUTS[what] and r.material == material
            and (r.material_level or r.fluid == fluid)]


def fit_inputs(store: Store, what: str, material: str, fluid: str) -> list[Record]:
    """The current datasets a fit reads (``_reads`` of the material's records)."""
    return _reads(store.records(material=material), what, material, fluid)


def fit_key(records: list[Record], what: str, material: str, fluid: str | None) -> str | None:
    """The hash a fit is made from: its inputs among ``records`` (their content sha256) and
    its kind's algorithm version; None when there is nothing to fit.

    Parameters
    ----------
    records : list of wetclutch.wcdata.Record
        The store's current records.
    what : str
        The fit (``"friction"``, ``"roughness"``..., as ``wetclutch calibrate``).
    material : str
        The material.
    fluid : str or None
        The pair's fluid; None for a material-level fit.

    Returns
    -------
    str or None
        64 hex digits.
    """
    inputs = _reads(records, what, material, fluid)
    if not any(r.kind == FIT_INPUTS[what][0] for r in inputs):
        return None
    blob = json.dumps([what, material, fluid, sorted([r.id, r.content_sha256] for r in inputs),
                       ALGORITHM_VERSIONS[FIT_KIND[what]]])
    return hashlib.sha256(blob.encode()).hexdigest()


def _refs(inputs: list[Record]) -> list[dict]:
    return [{"id": r.id, "sha256": r.content_sha256} for r in inputs]


def store_fit(store: Store, ds: xr.Dataset, what: str, settings: dict,
              extra: tuple[Record, ...] = ()) -> Record:
    """Store a fit under its content-addressed id (the same inputs and settings give the
    same id, and the store keeps one copy).

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    ds : xarray.Dataset
        The fitted dataset (``kind``, ``material``, ``fluid``, ``parents`` attributes).
    what : str
        The fit.
    settings : dict
        Its options.
    extra : tuple of wetclutch.wcdata.Record
        Stored fits it starts from (a friction surface for the cooling flow).

    Returns
    -------
    wetclutch.wcdata.Record
    """
    material, fluid = ds.attrs["material"], ds.attrs["fluid"]
    inputs = [*fit_inputs(store, what, material, fluid), *extra]
    ds.attrs["inputs"] = json.dumps(_refs(inputs), sort_keys=True)
    ds.attrs["settings"] = json.dumps(settings, sort_keys=True)
    ds.attrs["algorithm_version"] = ALGORITHM_VERSIONS[ds.attrs["kind"]]
    return store.add(ds)
