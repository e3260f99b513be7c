import json
import sys
from pathlib import Path

import pytest

from wetclutch.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
DATASETS = ROOT / "datasets"
sys.path.insert(0, str(DATASETS))  # the generator, for its truth functions


def trace_dataset(readings: dict):
    """A minimal rig-trace dataset from ``generate.rig_readings``-style arrays."""
    import xarray as xr

    var = {"units": "1", "long_name": "x"}
    return xr.Dataset({k: ("time", readings[k], var) for k in ("slip_speed", "axial_force",
                                                                "torque", "temperature")},
                      coords={"time": ("time", readings["time"], var)},
                      attrs={"thermocouple_radius": readings["thermocouple_radius"],
                             "thermocouple_depth": readings["thermocouple_depth"],
                             "interfaces": 1})


@pytest.fixture
def data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def manifest() -> list[dict]:
    return json.loads((DATASETS / "manifest.json").read_text())


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err
    return run
