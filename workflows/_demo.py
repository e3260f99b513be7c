"""``wetclutch demo``: the whole pipeline on the shipped datasets (``datasets/manifest.json``).

Ingest and catalog, calibration of every pair and material, a validation simulation against a
rig trace, the worked example of the gap workflow, the sector model, a screen, an engagement and
the drag of the open clutch.
"""

from __future__ import annotations

import json
import os
import shutil
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch.calibration import (
    calibrate_drag,
    calibrate_flow_factors,
    calibrate_matrix,
    calibrate_modulus,
    calibrate_permeability,
    calibrate_roughness,
    curve_drag,
    flooded_sweeps,
    friction_fits,
    plot_friction_surface,
    pressure_levels,
    slope_map,
    starved_summary,
)
from wetclutch.simulate import (
    CASES,
    RPM,
    Friction,
    FrictionRangeWarning,
    for_trace,
    from_trace,
    plot_drag,
    plot_engagement,
    plot_result,
    preset,
    run,
    trace_duty_name,
)
from wetclutch.simulate.drag import ML_MIN, DragFactors
from wetclutch.simulate.engagement import Apply, DriveLine, bulk_permeability, engage
from wetclutch.simulate.film import PAPER_E_CONTACT_MODULUS
from wetclutch.wcdata import InputError, Store, catalog_table, valid_samples
from wetclutch.wcdata.readers import sha256_of
from wetclutch.workflows._progress import progress
from wetclutch.workflows._screen import ranking, ranking_table
from wetclutch.workflows._screen_config import load_screen
from wetclutch.workflows._screen_run import run_screen
from wetclutch.workflows._update import adopt_fits, update
from wetclutch.workflows.gap._close import close, friction_gap, plot_gap, report_json
from wetclutch.workflows.gap._engagement import engagement_gap

DATASETS = Path(__file__).resolve().parents[1] / "datasets"


def load_manifest(datasets: Path = DATASETS) -> list[dict]:
    """The shipped files with the kind, material, fluid and attrs to ingest them with.

    Parameters
    ----------
    datasets : pathlib.Path, optional
        The folder holding ``manifest.json`` and the files it lists (default: the
        repository's ``datasets/``).

    Returns
    -------
    list of dict
        One entry per file: ``kind``, ``path`` (relative to ``datasets``), ``material``,
        ``fluid`` and, where needed, ``format`` and ``attrs``.

    Raises
    ------
    wetclutch.wcdata.InputError
        ``datasets`` holds no ``manifest.json``.
    """
    manifest = datasets / "manifest.json"
    if not manifest.is_file():
        raise InputError("shipped datasets not found (run from a clone of the repository, "
                         "installed with 'pip install -e .', or give --datasets DIR)",
                         file=str(manifest))
    return json.loads(manifest.read_text())


def fresh_store(out: Path) -> Store:
    """An empty store at ``out/store``; a store left by an earlier demo is replaced.

    Parameters
    ----------
    out : pathlib.Path
        The demo's output folder.

    Returns
    -------
    wetclutch.wcdata.Store
        The new, empty store.

    Raises
    ------
    wetclutch.wcdata.InputError
        ``out/store`` exists and is not a wetclutch store (it has no ``catalog.sqlite``).
    """
    folder = out / "store"
    if folder.exists():
        if not (folder / "catalog.sqlite").exists():
            raise InputError("exists and is not a wetclutch store; choose another --out",
                             file=str(folder))
        shutil.rmtree(folder)
    return Store(folder)


def ingest_shipped(store: Store, datasets: Path = DATASETS, *, quiet: bool = False) -> int:
    """Ingest every shipped file; returns how many.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The store to ingest into.
    datasets : pathlib.Path, optional
        The folder with ``manifest.json`` (default: the repository's ``datasets/``).
    quiet : bool, optional
        No progress bar.

    Returns
    -------
    int
        The number of files ingested.
    """
    manifest = load_manifest(datasets)
    for entry in progress(manifest, "ingest", quiet=quiet):
        store.ingest(entry["kind"], datasets / entry["path"], material=entry["material"],
                     fluid=entry["fluid"], fmt=entry.get("format"), attrs=entry.get("attrs"))
    return len(manifest)


def run_demo(out: Path, *, datasets: Path = DATASETS, quiet: bool = False) -> int:
    """Run ``wetclutch demo``: the whole pipeline on the shipped datasets.

    Ingests every shipped file into a fresh store and prints its catalog, calibrates every
    pair and material (:func:`wetclutch.workflows.calibrate_shipped`), runs a validation simulation
    and the gap workflow (``close_the_gap_example``), the sector model
    (``sector_example``), a small screen
    (``screen_example``), an engagement
    (``engagement_example``), the open clutch's drag
    (``drag_example``) and a multi-disc pack
    (``pack_example``), and renders the report of every pair through the lab loop
    (:func:`wetclutch.workflows.update`, the fits recorded as current). The
    validation's and the sector model's figures go to ``out/reports/demo_summary.json``.

    Parameters
    ----------
    out : pathlib.Path
        The output folder (created): ``store/``, ``figures/``, ``reports/`` and ``screen/``
        go there.
    datasets : pathlib.Path, optional
        The folder with ``manifest.json`` (default: the repository's ``datasets/``).
    quiet : bool, optional
        No progress bars and no per-candidate lines of the gap workflow.

    Returns
    -------
    int
        The exit code, 0.
    """
    out.mkdir(parents=True, exist_ok=True)
    store = fresh_store(out)
    start = time.monotonic()
    n = ingest_shipped(store, datasets, quiet=quiet)
    elapsed = time.monotonic() - start
    size = sum(f.stat().st_size for f in store.root.rglob("*") if f.is_file())
    print(f"ingested {n} shipped files into {store.root} in {elapsed:.1f} s "
          f"(store {size / 1e6:.1f} MB)\n")
    print(catalog_table(store.records()))
    print()
    calibrate_shipped(store, out, quiet=quiet)
    print()
    summary = close_the_gap_example(store, out, quiet=quiet)
    print()
    summary["sector"] = sector_example(store, out)
    print()
    screen_example(store, out)
    print()
    summary["engagement"] = engagement_example(store, out)
    print()
    summary["drag"] = drag_example(store, out)
    print()
    summary["pack"] = pack_example(store, out)
    print()
    # the reports through the lab loop: the store and its reports are then kept current by
    # `wetclutch update`, which redoes only what a new file changes
    adopt_fits(store)
    done = update(store.root, reports=out / "reports", workers=min(2, os.cpu_count() or 1),
                  quiet=quiet)
    print("\n".join(done.lines()))
    (out / "reports" / "demo_summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return 0


def engagement_example(store: Store, out: Path, material: str = "bronze_normal",
                       fluid: str = "atf") -> dict:
    """An SAE No. 2-style engagement of the pair and the model against its engagement traces.

    The high-speed friction fit, the material's flow factors and bulk permeability; a
    0.08 kg m2 flywheel at 3,600 rpm, 2 MPa on the net area, 80 um initial film, 40 degC, the
    thermal model on. Prints the engagement's summary and the gap on each shipped trace (a
    consistency check: the same model made them); the figure goes to
    ``out/figures/engagement.png``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the pair's high-speed friction fit, the material's flow factors and
        permeability fit, and the pair's engagement traces.
    out : pathlib.Path
        The demo's output folder.
    material, fluid : str, optional
        The pair (default: ``bronze_normal`` with ``atf``).

    Returns
    -------
    dict
        ``engagement_time`` [s], ``peak_torque`` [N m], ``rooster_tail_ratio`` and the
        engagement ``gap`` over the pair's traces.
    """
    fit = store.open([r for r in store.records(kind="friction_surface", material=material,
                                               fluid=fluid)
                      if r.conditions.get("sweep") == "high_speed"][-1].id)
    flow = store.open(store.records(kind="flow_factors", material=material)[-1].id)
    perm = bulk_permeability(store.open(
        store.records(kind="permeability_result", material=material)[-1].id))
    cfg = preset("rig")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        ds = engage(cfg, fit, DriveLine(0.08, 3600 * RPM), Apply.pressure(2e6, cfg.net_area),
                    80e-6, flow_factors=flow, permeability=perm)
    figure = plot_engagement(ds, out / "figures" / "engagement.png")
    a = ds.attrs
    print(f"engagement {material}/{fluid} (rig clutch, 0.08 kg m2 at 3600 rpm, 2 MPa): lock-up "
          f"after {a['engagement_time']:.3f} s, peak torque {a['peak_torque']:.1f} N m, "
          f"rooster tail {a['rooster_tail_ratio']:.2f}, hottest interface "
          f"{float(ds['interface_temperature_max'].max()):.0f} degC; {figure}")
    traces = store.open_all(kind="engagement_trace", material=material, fluid=fluid)
    report = engagement_gap(cfg, traces, fit, flow_factors=flow, permeability=perm)
    for row in report["traces"]:
        print(f"  shipped trace {row['trace']}: gap {row['gap']:.4f} (noise floor "
              f"{row['noise_floor']:.4f}), lock-up {row['lockup_time_model']:.3f} s modelled, "
              f"{row['lockup_time_measured']:.3f} s in the trace")
    return {"engagement_time": a["engagement_time"], "peak_torque": a["peak_torque"],
            "rooster_tail_ratio": a["rooster_tail_ratio"], "gap": report["gap"]}


def drag_example(store: Store, out: Path) -> dict:
    """The open clutch's drag with each pair's fitted factors, against the pair's drag curves.

    For every pair with drag curves: its latest ``drag_fit`` on the rig clutch at the
    condition of its coldest, narrowest, best-fed curve, printed with the rms residual against
    that curve (the ``bronze_normal/atf`` curves have the model's own form: a consistency check; the
    ``bronze_high/atf`` ones a smoother breakup). The figures go to
    ``out/figures/drag_MATERIAL_FLUID.png``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the drag curves and their fits.
    out : pathlib.Path
        The demo's output folder.

    Returns
    -------
    dict
        Per pair: ``breakup_speed_rpm``, ``peak_drag_torque`` [N m] and ``rms_residual``
        [N m] of the fit over all its curves.
    """
    cfg, summary = preset("rig"), {}
    for material, fluid in sorted({(r.material, r.fluid)
                                   for r in store.records(kind="drag_curve")}):
        fit = store.open(store.records(kind="drag_fit", material=material, fluid=fluid)[-1].id)
        curve = min(store.open_all(kind="drag_curve", material=material, fluid=fluid),
                    key=lambda c: (c.attrs["oil_temperature"], c.attrs["clearance"],
                                   -c.attrs["oil_flow"]))
        a = curve.attrs
        ds = curve_drag(cfg, curve, DragFactors.from_fit(fit))
        figure = plot_drag(ds, out / "figures" / f"drag_{material}_{fluid}.png", [curve])
        rms = float(np.sqrt(np.mean((ds["drag_torque"].values - curve["drag_torque"].values)
                                    ** 2)))
        print(f"drag {material}/{fluid} (rig discs, {a['gaps']} gaps of "
              f"{a['clearance'] * 1e3:g} mm, {a['oil_flow'] / ML_MIN:g} mL/min, "
              f"{a['oil_temperature']:g} degC): breakup at {ds.attrs['breakup_speed_rpm']:.0f} "
              f"rpm, peak {ds.attrs['peak_drag_torque']:.3f} N m; rms {rms:.4f} N m against "
              f"this curve, {fit.attrs['rms_residual']:.4f} N m over the pair's "
              f"{fit.attrs['curves']}; {figure}")
        summary[f"{material}/{fluid}"] = {"breakup_speed_rpm": ds.attrs["breakup_speed_rpm"],
                                          "peak_drag_torque": ds.attrs["peak_drag_torque"],
                                          "rms_residual": float(fit.attrs["rms_residual"])}
    return summary


def pack_example(store: Store, out: Path, material: str = "bronze_normal",
                 fluid: str = "lsc_fluid") -> dict:
    """The rig's discs as a pack of six interfaces on Case 2, beside the smeared model.

    The pair's pooled friction surface; a pressure plate, three friction discs, two separators
    and an end plate (``wetclutch.simulate.thermal``), spline friction 0.1; Case 2 of Marklund
    (2008), section A.3, at 10.3 kN from 80 degC. The pack's result is added to the store, where the
    pair's report shows it interface by interface; the figure goes to ``out/figures/pack.png``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the pair's pooled friction surface.
    out : pathlib.Path
        The demo's output folder.
    material, fluid : str, optional
        The pair (default: ``bronze_normal`` with ``lsc_fluid``).

    Returns
    -------
    dict
        ``peaks`` (each interface's peak temperature [degC], 0 at the piston),
        ``hottest_interface``, ``smeared_peak`` [degC] (the same six interfaces smeared into
        one) and the pack's and the smeared model's final torque [N m].
    """
    friction = _pooled_surface(store, material, fluid)
    smeared = preset("rig").with_interfaces(6)
    duty = CASES["case2"](10300.0, 80.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        ds = run(smeared.with_pack({"spline_friction": 0.1}), duty, friction)
        flat = run(smeared, duty, friction)
    record = store.add(ds.assign_attrs(parents=json.dumps([friction.attrs["store_id"]])))
    figure = plot_result(ds, out / "figures" / "pack.png")
    peaks = ds["interface_temperature_max"].max("time").values
    hot = int(np.argmax(peaks))
    smeared_peak = float(flat["interface_temperature_max"].max())
    print(f"pack {material}/{fluid} (rig discs, 6 interfaces between a pressure plate and an "
          f"end plate, spline friction 0.1, Case 2 at 10.3 kN from 80 degC): peak "
          f"temperatures {', '.join(f'{x:.1f}' for x in peaks)} degC from the piston, "
          f"interface {hot} hottest, {peaks[hot] - smeared_peak:+.1f} K against the smeared "
          f"model's {smeared_peak:.1f} degC; final torque {float(ds['torque'][-1]):.1f} N m "
          f"(smeared {float(flat['torque'][-1]):.1f}); recorded as {record.id}; {figure}")
    return {"peaks": peaks.tolist(), "hottest_interface": hot, "smeared_peak": smeared_peak,
            "final_torque": float(ds["torque"][-1]),
            "smeared_final_torque": float(flat["torque"][-1])}


def screen_example(store: Store, out: Path) -> None:
    """A small screen: the two fluids on normal bronze, two disc sizes, Case 2 at two forces.

    Case 2 is the duty of Marklund (2008), section A.3. The pooled friction surfaces and
    ``screen.toml`` are written to ``out/screen``, earlier results there are removed, the
    screen runs (``results.nc``) and its ranking is printed.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the pooled friction surfaces of ``bronze_normal`` with ``lsc_fluid`` and
        with ``atf``.
    out : pathlib.Path
        The demo's output folder.
    """


    folder = out / "screen"
    folder.mkdir(parents=True, exist_ok=True)
    pairs = []
    for fluid in ("lsc_fluid", "atf"):
        ds = _pooled_surface(store, "bronze_normal", fluid)
        path = folder / f"bronze_normal_{fluid}.nc"
        ds.to_netcdf(path)
        pairs.append(f'[[pairs]]\nname = "bronze_normal/{fluid}"\nfriction = "{path.name}"\n')
    config = folder / "screen.toml"
    config.write_text('preset = "rig"\n' + "".join(pairs) +
                      "[geometry]\nr_out = [0.0564, 0.062]\n"
                      '[duty]\ncases = ["case2"]\nforces = [15000, 25300]\n'
                      "start_temperature = 85\n"
                      "[limits]\nmax_interface_temperature = 130\ntorque_fade = 5\n")
    for stale in folder.glob("results*"):
        stale.unlink()
    ds = run_screen(load_screen(config), folder / "results.nc")
    print(f"screen ({config}): {ds['error'].size} combinations, ranked by worst peak "
          "interface temperature and torque fade over Case 2 at 15 and 25.3 kN")
    print(ranking_table(ranking(ds)))


def sector_example(store: Store, out: Path, material: str = "bronze_normal",
                   fluid: str = "lsc_fluid") -> dict:
    """Paper E's 20 kN trace on the sector model with the lining's film, beside the
    axisymmetric model: torque split, pads against core after 4 s, and a Fig. E.6-style
    figure.

    Prints the torque and its hydrodynamic part at the end, the pad and core temperatures
    after 4 s, and the thermocouple rms of both models against the trace; the figure goes to
    ``out/figures/sector_paper_e_20kN.png``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the pair's pooled friction surface, the material's flow factors and the
        paper E rig traces.
    out : pathlib.Path
        The demo's output folder.
    material, fluid : str, optional
        The pair (default: ``bronze_normal`` with ``lsc_fluid``).

    Returns
    -------
    dict
        The printed figures: ``torque`` and ``torque_hydrodynamic`` [N m] at the end,
        ``pad_temperature_mean``, ``pad_temperature_max`` and ``core_temperature_mean``
        [degC] after 4 s, and the thermocouple rms [K] of each model (``rms_sector3d``,
        ``rms_axisym``).
    """
    friction = _pooled_surface(store, material, fluid)
    flow = store.open(store.records(kind="flow_factors", material=material)[-1].id)
    trace = next(valid_samples(t) for t in store.open_all(kind="rig_trace", material=material,
                                                          fluid=fluid)
                 if trace_duty_name(t) == "paper_e" and float(t["axial_force"].mean()) > 15e3)
    cfg = for_trace(preset("paper_e"), trace)
    cfg = cfg.with_effects({**cfg.effects, "hydrodynamic_torque": {}})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        sims = {model: run(cfg, from_trace(trace), friction, flow_factors=flow, model=model,
                           field_times=(4.0, 10.0)) for model in ("axisym", "sector3d")}
    s3 = sims["sector3d"]
    at4 = s3.sel(time=4.0, method="nearest")
    end = s3.isel(time=-1)
    rms = {m: float(np.sqrt(np.mean((np.interp(trace["time"].values - trace["time"].values[0],
                                               d["time"].values, d["temperature"].values)
                                     - trace["temperature"].values) ** 2)))
           for m, d in sims.items()}
    figure = plot_result(s3, out / "figures" / "sector_paper_e_20kN.png", trace)
    print(f"sector model (paper E, 20 kN, 0 -> 100 rpm, {material} film): torque "
          f"{float(end['torque']):.1f} N m of which hydrodynamic "
          f"{float(end['torque_hydrodynamic']):.3f} N m "
          f"({100 * float(end['torque_hydrodynamic'] / end['torque']):.2f} %); after 4 s the pads "
          f"at {float(at4['pad_temperature_mean']):.1f} degC (hottest "
          f"{float(at4['pad_temperature_max']):.1f}), the core at "
          f"{float(at4['core_temperature_mean']):.1f} degC; thermocouple rms against the trace "
          f"{rms['sector3d']:.2f} K (axisymmetric {rms['axisym']:.2f} K); figure {figure}")
    return {"torque": float(end["torque"]),
            "torque_hydrodynamic": float(end["torque_hydrodynamic"]),
            **{k: float(at4[k]) for k in ("pad_temperature_mean", "pad_temperature_max",
                                          "core_temperature_mean")},
            **{f"rms_{m}": v for m, v in rms.items()}}


def _pooled_surface(store: Store, material: str, fluid: str):
    rec = next(r for r in store.records(kind="friction_surface", material=material, fluid=fluid)
               if r.conditions.get("pressure") == "pooled")
    return store.open(rec.id)


def gap_example_inputs(store: Store, material: str = "bronze_normal",
                       fluid: str = "lsc_fluid") -> tuple[xr.Dataset, list[xr.Dataset]]:
    """The gap workflow's worked example's inputs, as :func:`close_the_gap_example` takes them:
    the pair's pooled friction surface and its single-pair rig traces but paper E's, in the
    store's order (which decides the hold-out's folds).

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        The demo's store.
    material, fluid : str, optional
        The pair (default: ``bronze_normal`` with ``lsc_fluid``).

    Returns
    -------
    friction : xarray.Dataset
        The ``friction_surface`` dataset.
    traces : list of xarray.Dataset
        The ``rig_trace`` datasets, their valid samples only.
    """
    return _pooled_surface(store, material, fluid), [
        valid_samples(ds) for ds in store.open_all(kind="rig_trace", material=material,
                                                   fluid=fluid)
        if trace_duty_name(ds) != "paper_e"]


def close_the_gap_example(store: Store, out: Path, *, quiet: bool = False,
                          material: str = "bronze_normal", fluid: str = "lsc_fluid") -> dict:
    """One validation simulation against a rig trace, and the worked example of the gap
    workflow: paper A's model against the single-pair rig traces.

    The rig preset is simulated against the Case 1 trace at 10.3 kN (torque and thermocouple
    rms, figure ``out/figures/validation_case1_10.3kN.png``); then
    :func:`wetclutch.workflows.gap.close` runs with the ``paper_a`` preset on every trace but
    paper E's (report ``out/reports/gap_MATERIAL_FLUID.json``, figure ``out/figures/gap.png``),
    and :func:`wetclutch.workflows.gap._close.friction_gap` on the flooded pin-on-disc sweeps.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the pair's pooled friction surface, rig traces and pin-on-disc runs.
    out : pathlib.Path
        The demo's output folder.
    quiet : bool, optional
        No per-candidate lines of the gap workflow.
    material, fluid : str, optional
        The pair (default: ``bronze_normal`` with ``lsc_fluid``).

    Returns
    -------
    dict
        ``{"validation": {"trace", "torque_rms" [N m], "temperature_rms" [K]}}``.
    """
    friction, traces = gap_example_inputs(store, material, fluid)
    trace = next(t for t in traces if trace_duty_name(t) == "case1"
                 and abs(float(t["axial_force"].mean()) - 10300) < 200)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        ds = run(for_trace(preset("rig"), trace), from_trace(trace), friction)
    dM = np.interp(trace["time"].values, ds["time"].values, ds["torque"].values) - \
        trace["torque"].values
    dT = np.interp(trace["time"].values, ds["time"].values, ds["temperature"].values) - \
        trace["temperature"].values
    figure = plot_result(ds, out / "figures" / "validation_case1_10.3kN.png", trace)
    validation = {"trace": trace.attrs["store_id"], "torque_rms": float(np.sqrt(np.mean(dM**2))),
                  "temperature_rms": float(np.sqrt(np.mean(dT**2)))}
    print(f"validation, rig preset vs {trace.attrs['store_id']} (Case 1, 10.3 kN): torque rms "
          f"{validation['torque_rms']:.2f} N m, thermocouple rms "
          f"{validation['temperature_rms']:.2f} K; figure {figure}")
    print(f"\nclosing the gap: paper A's model (paper_a) against the {len(traces)} single-pair "
          f"rig traces of {material}/{fluid}")
    report = close(preset("paper_a"), traces, Friction(friction),
                           progress=(lambda _: None) if quiet else print,
                           friction_sha256=friction.attrs.get("sha256") or (
                               sha256_of(friction.encoding["source"])
                               if "source" in friction.encoding else None))
    gap_json = out / "reports" / f"gap_{material}_{fluid}.json"
    gap_json.parent.mkdir(parents=True, exist_ok=True)
    gap_json.write_text(json.dumps(report_json(report), indent=2))
    plot_gap(report, out / "figures" / "gap.png")
    for step in report["steps"]:
        print(f"  added {step['effect']} {step['parameters']}: gap {step['gap_before']:.4f} -> "
              f"{step['gap_after']:.4f}")
    for term in report["discovered"]:
        print(f"  missing ({term['channel']} ~ {term['driver']}): {term['description']}")
    print(f"  gap {report['gap_initial']:.4f} -> {report['gap_final']:.4f}, noise floor "
          f"{report['noise_floor']:.4f}; {'unexplained' if report['unexplained'] else 'explained'}"
          f"; {gap_json}, {out / 'figures' / 'gap.png'}")
    pod = flooded_sweeps(store, material, fluid)
    fr = friction_gap(pod, progress=(lambda _: None) if quiet else print)
    print(f"  pin-on-disc sweeps at {len(pod)} pressures: added "
          f"{', '.join(fr['added']) or 'nothing'} (rms {fr['gap_initial']:.2e} -> "
          f"{fr['gap_final']:.2e}, noise {fr['noise_floor']:.2e})")
    return {"validation": validation}


def calibrate_shipped(store: Store, out: Path, *, quiet: bool = False) -> None:
    """Calibrate every shipped material/fluid pair: Eq. 7.1 per pressure and pooled, the
    Eq. A.13 matrix and, where the pair has drag curves, the drag model's factors (one line per
    fit); the anti-shudder class, a figure per pair, and the starved runs.

    Then ``calibrate_materials``. The friction figures go to
    ``out/figures/friction_MATERIAL_FLUID.png``.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the shipped datasets.
    out : pathlib.Path
        The demo's output folder.
    quiet : bool, optional
        No progress bars.
    """

    pairs = sorted({(r.material, r.fluid) for r in store.records(kind="pin_on_disc")})
    start = time.monotonic()
    fits = 0
    for material, fluid in progress(pairs, "calibrate", quiet=quiet):
        runs = store.open_all(kind="pin_on_disc", material=material, fluid=fluid)
        flooded = flooded_sweeps(store, material, fluid)
        friction = friction_fits(store, material, fluid)
        for done in friction:
            print(done.summary)
        fits += len(friction)
        pooled = next(d for d in reversed(friction) if d.dataset.attrs["sweep"] == "standard")
        print(calibrate_matrix(store, material, fluid).summary)
        fits += 1
        if store.records(kind="drag_curve", material=material, fluid=fluid):
            print(calibrate_drag(store, material, fluid).summary)
            fits += 1
        pooled = pooled.dataset
        slope = slope_map(Friction(pooled), float(np.median(pressure_levels(flooded))))
        figure = plot_friction_surface(pooled, out / "figures" / f"friction_{material}_{fluid}.png",
                                       slope)
        print(f"  anti-shudder: {slope.attrs['classification']}; figure {figure}")
        for ds in runs:
            if ds.attrs.get("lubrication") == "starved":
                s = starved_summary(ds)
                when = (f"after {s['time_to_rise'] / 60:.1f} min" if np.isfinite(s["time_to_rise"])
                        else "never")
                print(f"  starved run, {s['edge']} edges: plateau {s['plateau']:.3f}, rises by "
                      f"{s['rise']} {when}, final {s['final_level']:.3f} after "
                      f"{s['duration'] / 3600:.0f} h")
    print(f"\n{fits} fits for {len(pairs)} material/fluid pairs in "
          f"{time.monotonic() - start:.1f} s\n")
    calibrate_materials(store, quiet=quiet)


def calibrate_materials(store: Store, *, quiet: bool = False) -> None:
    """Roughness, permeability, Young's modulus and flow factors of every shipped material.

    The permeability is Eq. C.3, the flow factors those of the homogenized Reynolds equation
    (Eqs. E.31 to E.35) at paper E's contact modulus.

    Parameters
    ----------
    store : wetclutch.wcdata.Store
        A store with the materials' topography, compression and permeability datasets.
    quiet : bool, optional
        No progress bar.
    """

    materials = sorted({r.material for r in store.records(kind="topography")})
    for material in progress(materials, "materials", quiet=quiet):
        for calibrate in (calibrate_roughness, calibrate_permeability, calibrate_modulus):
            print(calibrate(store, material).summary)
        print(calibrate_flow_factors(store, material, "none", PAPER_E_CONTACT_MODULUS).summary)
