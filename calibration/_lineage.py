"""What each fit is computed from, and the algorithm version of each fitted kind.

A fit's content-addressed id (``wetclutch.wcdata.content_key``) hashes the datasets it reads
(every current dataset of its input kinds for the pair, whether the fit then uses it or not),
its settings and the algorithm version of its kind. ``wetclutch update`` predicts the id from
the catalog alone and redoes the fit when the store does not hold it.

Bump a kind's number when a change makes its results differ; an upgrade then redoes only the
fits of that kind and what was made from them.
"""

from __future__ import annotations

import json

import xarray as xr

from wetclutch.wcdata import Record, Store, content_key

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


def fit_inputs(store: Store, what: str, material: str, fluid: str) -> list[Record]:
    """The current datasets a fit reads: every one of its input kinds for the pair (with the
    material-level ones of the material).

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    what : str
        The fit (``"friction"``, ``"roughness"``..., as ``wetclutch calibrate``).
    material, fluid : str
        The pair (any fluid for a material-level fit).

    Returns
    -------
    list of wetclutch.wcdata.Record
    """
    return [r for kind in FIT_INPUTS[what]
            for r in store.records(kind=kind, material=material, fluid=fluid)]


def fit_id(what: str, material: str, fluid: str, inputs: list[Record], settings: dict) -> str:
    """The id a fit of these inputs and settings is stored under.

    Parameters
    ----------
    what : str
        The fit.
    material, fluid : str
        The pair the fit is stored under.
    inputs : list of wetclutch.wcdata.Record
        What it reads (:func:`fit_inputs`, and the fits it starts from).
    settings : dict
        Its options.

    Returns
    -------
    str
        ``KIND-`` and 16 hex digits.
    """
    kind = FIT_KIND[what]
    key = content_key(kind, material, fluid, _refs(inputs), settings, ALGORITHM_VERSIONS[kind])
    return f"{kind}-{key[:16]}"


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
