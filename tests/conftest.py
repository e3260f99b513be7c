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


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err
    return run
