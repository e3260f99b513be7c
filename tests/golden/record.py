"""Record the golden results: ``python tests/golden/record.py TAG`` (see ``cases.py``).

With ``--inputs`` it first writes the friction and flow-factor datasets the cases use; with
``--baseline`` it records the extra cases of ``extra.py`` from the first round's code instead,
with ``--extra`` from this version's (``golden_TAG_extra.npz``).
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path[:0] = [str(HERE), str(ROOT / "datasets")]

import cases  # noqa: E402


def write_inputs() -> None:
    from wetclutch import wcdata
    from wetclutch.calibration._friction import fit_surface, flooded_samples, surface_dataset
    from wetclutch.calibration._roughness import level_plane
    from wetclutch.simulate.film._contact import PAPER_E_CONTACT_MODULUS
    from wetclutch.simulate.film._flow_factors import flow_factor_table

    manifest = json.loads((ROOT / "datasets" / "manifest.json").read_text())
    sweeps = [wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"]) for e in manifest
              if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
              and e["fluid"] == "lsc_fluid"]
    surface_dataset(fit_surface(flooded_samples(sweeps)), material="bronze_normal",
                    fluid="lsc_fluid", pressure=None, parents=[]).to_netcdf(HERE / "friction.nc")
    topo = wcdata.read("topography", ROOT / "datasets" / "raw" / "topo_bronze_normal.opd")
    x, y = topo["x"].values[:64], topo["y"].values[:64]
    z = level_plane(topo["height"].values[:64, :64], x, y)
    flow_factor_table(z, float(x[1] - x[0]), float(y[1] - y[0]), PAPER_E_CONTACT_MODULUS
                      ).to_netcdf(HERE / "flow_factors.nc")


def main(tag: str) -> None:
    out, notes = {}, {}
    for key, *spec in cases.cases():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = cases.run_case(*spec)
        for name, values in cases.numeric(ds).items():
            out[f"{key}|{name}"] = values
        notes[key] = json.loads(ds.attrs["warnings"])
        print(key, flush=True)
    np.savez_compressed(HERE / f"golden_{tag}.npz", **out)
    (HERE / f"golden_{tag}.json").write_text(json.dumps(notes, indent=0, sort_keys=True))


def save_extra(results: dict, name: str) -> None:
    np.savez_compressed(HERE / name, **{f"{key}|{var}": values for key, series in results.items()
                                        for var, values in series.items()})


def baseline_extra() -> None:
    """The extra cases (``extra.py``) from the first round's code, taken from git."""
    import tempfile

    sys.path.insert(0, str(ROOT / "benchmarks"))
    import bench_core
    import extra

    with tempfile.TemporaryDirectory() as tmp:
        bench_core.baseline_package(Path(tmp))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            results = extra.run_extra("simulate_baseline")
    save_extra(results, "golden_v1_extra.npz")


def this_extra(tag: str) -> None:
    """The extra cases (``extra.py``) from this version's code."""
    import extra

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        save_extra(extra.run_extra(), f"golden_{tag}_extra.npz")


if __name__ == "__main__":
    if "--inputs" in sys.argv:
        write_inputs()
    tags = [a for a in sys.argv[1:] if not a.startswith("--")]
    if "--baseline" in sys.argv:
        baseline_extra()
    elif "--extra" in sys.argv:
        this_extra(tags[0])
    else:
        main(tags[0])
