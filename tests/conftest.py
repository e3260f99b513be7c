import json
import sys
from pathlib import Path

import pytest

from wetclutch.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
DATASETS = ROOT / "datasets"
sys.path.insert(0, str(DATASETS))  # the generator, for its truth functions


@pytest.fixture
def data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def manifest() -> list[dict]:
    return json.loads((DATASETS / "manifest.json").read_text())


@pytest.fixture(scope="session")
def pooled_fit_file(tmp_path_factory, manifest) -> Path:
    """The pooled Eq. 7.1 fit of the shipped bronze_normal/lsc_fluid sweeps, as a netCDF."""
    import wcdata
    from calibration.friction import fit_surface, flooded_samples, surface_dataset

    datasets = [wcdata.read("pin_on_disc", DATASETS / e["path"]) for e in manifest
                if e["kind"] == "pin_on_disc" and e["material"] == "bronze_normal"
                and e["fluid"] == "lsc_fluid"]
    path = tmp_path_factory.mktemp("pooled") / "fit.nc"
    surface_dataset(fit_surface(flooded_samples(datasets)), material="bronze_normal",
                    fluid="lsc_fluid", pressure=None, parents=[]).to_netcdf(path)
    return path


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err
    return run


@pytest.fixture(scope="session")
def bronze():
    """Flow factors of the shipped bronze_normal topography, elastic, E* of paper E."""
    import wcdata
    from calibration.roughness import level_plane
    from simulate.contact import PAPER_E_CONTACT_MODULUS
    from simulate.flow_factors import flow_factor_table

    topo = wcdata.read("topography", DATASETS / "raw" / "topo_bronze_normal.opd")
    x, y = topo["x"].values, topo["y"].values
    z = level_plane(topo["height"].values, x, y)
    return flow_factor_table(z, float(x[1] - x[0]), float(y[1] - y[0]),
                             PAPER_E_CONTACT_MODULUS)
