"""The simulations a pair's report shows, as stored products.

Each is kept in the store under the hash of its inputs (the fit and the trace it runs), its
settings and ``SIMULATION_VERSION`` (``wetclutch.wcdata.Store.product``): a report whose inputs
have not changed reads them instead of running the models, and ``wetclutch update`` makes them
before the reports, in parallel. The report's sections and the update select them the same way,
through the functions here.
"""

from __future__ import annotations

import warnings

import xarray as xr

from wetclutch.simulate import (
    FrictionRangeWarning,
    case1,
    for_trace,
    from_trace,
    preset,
    run,
    trace_duty_name,
)
from wetclutch.simulate.engagement import bulk_permeability
from wetclutch.wcdata import Record, Store, valid_samples
from wetclutch.workflows._versions import SIMULATION_VERSION
from wetclutch.workflows.gap._engagement import simulate_trace

BAND_SAMPLES = 8   # friction parameter sets drawn for the rig traces' 95 % band
REFERENCE_FORCES = (5e3, 10.3e3, 15e3, 20e3)   # N: the reference duty's (10.3 kN: paper A's)
REFERENCE_START = 80.0   # degC: the reference duty's start temperature
SWEEP_DEFAULT = {"sweep": "standard"}   # fits stored before the condition existed


def latest(store: Store, kind: str, material: str, fluid: str, **conditions: str
           ) -> Record | None:
    """The newest current record of ``kind`` for the pair whose conditions match, or None.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    kind : str
        The dataset kind.
    material, fluid : str
        The pair (its material-level datasets included).
    **conditions : str
        Catalog conditions the record must have; a friction surface is the standard sweeps'
        unless ``sweep="high_speed"`` is asked for.

    Returns
    -------
    wetclutch.wcdata.Record or None
    """
    if kind == "friction_surface":
        conditions.setdefault("sweep", "standard")
    recs = [r for r in store.records(kind=kind, material=material, fluid=fluid)
            if all(r.conditions.get(k, SWEEP_DEFAULT.get(k)) == v for k, v in conditions.items())]
    return recs[-1] if recs else None


def _by_id(records: list[Record]) -> list[Record]:
    """In id order: a report does not depend on when its traces were ingested."""
    return sorted(records, key=lambda r: r.id)


def _quiet(compute):
    def wrapped() -> xr.Dataset:
        with warnings.catch_warnings():   # recorded in the result's extrapolation attribute
            warnings.simplefilter("ignore", FrictionRangeWarning)
            return compute()
    return wrapped


def trace_run(store: Store, trace: Record, friction: Record, *, clutch: str = "rig",
              model: str = "axisym", band_samples: int = 0) -> xr.Dataset:
    """A rig trace's duty simulated with a preset clutch, as stored product.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store holding both records; the result is added to it.
    trace, friction : wetclutch.wcdata.Record
        The ``rig_trace`` and the friction fit.
    clutch : str
        The preset (``"rig"``, ``"paper_e"``).
    model : str
        ``"axisym"`` or ``"sector3d"``.
    band_samples : int
        Friction parameter sets for the 95 % band (0: none).

    Returns
    -------
    xarray.Dataset
        The simulation result.
    """
    def compute() -> xr.Dataset:
        tr = valid_samples(store.open(trace.id))
        return run(for_trace(preset(clutch), tr), from_trace(tr), store.open(friction.id),
                   model=model, band_samples=band_samples)
    # the trace in the settings: each trace's run is a slot of its own (not replaced by
    # another trace's)
    return store.product("report_simulation", trace.material, trace.fluid, [friction, trace],
                         {"clutch": clutch, "model": model, "band_samples": band_samples,
                          "trace": trace.id},
                         SIMULATION_VERSION, _quiet(compute),
                         label=f"{model} on {trace.id}, {clutch} preset"
                               + (f", {band_samples}-sample band" if band_samples else ""))


def _pooled_and_traces(store: Store, material: str, fluid: str
                       ) -> tuple[Record | None, list[tuple[Record, xr.Dataset]]]:
    """The pair's pooled fit and its rig traces (valid samples, in id order); no traces
    without a pooled fit."""
    friction = latest(store, "friction_surface", material, fluid, pressure="pooled")
    if friction is None:
        return None, []
    recs = _by_id(store.records(kind="rig_trace", material=material, fluid=fluid))
    return friction, [(rec, valid_samples(store.open(rec.id))) for rec in recs]


def rig_runs(store: Store, material: str, fluid: str) -> list[tuple[xr.Dataset, xr.Dataset]]:
    """The report's ``simulation`` section: every rig trace but paper E's with the rig preset
    and the pooled fit's band.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    list of (xarray.Dataset, xarray.Dataset)
        ``(trace, simulation)``; empty without a pooled fit or traces.
    """
    friction, traces = _pooled_and_traces(store, material, fluid)
    return [(tr, trace_run(store, rec, friction, band_samples=BAND_SAMPLES))
            for rec, tr in traces if trace_duty_name(tr) != "paper_e"]


def model_runs(store: Store, material: str, fluid: str
               ) -> list[tuple[xr.Dataset, str, dict[str, xr.Dataset]]]:
    """The report's ``models`` section: the Case 1 and paper E traces with both models.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    list of (xarray.Dataset, str, dict)
        ``(trace, preset name, {model: simulation})``.
    """
    friction, traces = _pooled_and_traces(store, material, fluid)
    out = []
    for rec, tr in traces:
        duty = trace_duty_name(tr)
        if duty not in ("case1", "paper_e"):
            continue
        name = "paper_e" if duty == "paper_e" else "rig"
        out.append((tr, name, {m: trace_run(store, rec, friction, clutch=name, model=m)
                               for m in ("axisym", "sector3d")}))
    return out


def engagement_friction(store: Store, material: str, fluid: str) -> tuple[Record | None, str]:
    """The fit the engagement model runs on: the high-speed one, else the pooled one.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    (wetclutch.wcdata.Record or None, str)
        The record and which fit it is, for the report's text.
    """
    fast = latest(store, "friction_surface", material, fluid, sweep="high_speed")
    if fast is not None:
        return fast, "the high-speed fit"
    return (latest(store, "friction_surface", material, fluid, pressure="pooled"),
            "the pooled fit (no high-speed fit: held beyond its fastest speed)")


def engagement_runs(store: Store, material: str, fluid: str
                    ) -> tuple[list[tuple[xr.Dataset, xr.Dataset | None]], list[str], str]:
    """The report's ``engagement`` section: each engagement trace with the engagement model.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    runs : list of (xarray.Dataset, xarray.Dataset or None)
        ``(trace, result)``; the results are None when the model lacks an input.
    missing : list of str
        The inputs the model lacks (a friction fit, flow factors, a permeability fit).
    which : str
        Which friction fit it ran on.
    """
    friction, which = engagement_friction(store, material, fluid)
    flow = latest(store, "flow_factors", material, fluid)
    perm = latest(store, "permeability_result", material, fluid)
    missing = [what for what, rec in (("a friction fit", friction), ("flow factors", flow),
                                      ("a permeability fit", perm)) if rec is None]
    runs = []
    for rec in _by_id(store.records(kind="engagement_trace", material=material,
                                     fluid=fluid)):
        tr = store.open(rec.id)
        if missing:
            runs.append((tr, None))
            continue

        def compute(tr=tr) -> xr.Dataset:
            return simulate_trace(preset("rig"), tr, store.open(friction.id),
                                  flow_factors=store.open(flow.id),
                                  permeability=bulk_permeability(store.open(perm.id)))
        runs.append((tr, store.product("engagement_simulation", material, fluid,
                                       [friction, flow, perm, rec],
                                       {"clutch": "rig", "trace": rec.id},
                                       SIMULATION_VERSION, _quiet(compute),
                                       label=f"engagement on {rec.id}, rig preset")))
    return runs, missing, which


def reference_runs(store: Store, material: str, fluid: str) -> dict[float, xr.Dataset]:
    """The report's ``reference`` section: the reference duty (Case 1 of Marklund (2008),
    section A.3, on the ``rig`` preset from ``REFERENCE_START``) at each of
    ``REFERENCE_FORCES``, with the pooled fit.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    dict
        Force [N] -> simulation result; empty without a pooled fit.
    """
    friction = latest(store, "friction_surface", material, fluid, pressure="pooled")
    if friction is None:
        return {}

    def compute(force: float) -> xr.Dataset:
        return run(preset("rig"), case1(force, REFERENCE_START), store.open(friction.id))
    return {f: store.product("report_simulation", material, fluid, [friction],
                             {"clutch": "rig", "duty": "case1", "force": f,
                              "start_temperature": REFERENCE_START},
                             SIMULATION_VERSION, _quiet(lambda f=f: compute(f)),
                             label=f"reference duty: Case 1 at {f / 1e3:g} kN from "
                                   f"{REFERENCE_START:g} degC, rig preset")
            for f in REFERENCE_FORCES}


def pair_products(store: Store, material: str, fluid: str) -> list[str]:
    """Make (or find) every simulation the pair's report shows.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store.
    material, fluid : str
        The pair.

    Returns
    -------
    list of str
        Their store ids.
    """
    made = [sim for _, sim in rig_runs(store, material, fluid)]
    made += [sim for _, _, sims in model_runs(store, material, fluid) for sim in sims.values()]
    made += [sim for _, sim in engagement_runs(store, material, fluid)[0] if sim is not None]
    made += list(reference_runs(store, material, fluid).values())
    return [sim.attrs["store_id"] for sim in made]
