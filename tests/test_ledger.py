"""The validation ledger and the performance table: made by scripts, not typed."""

import ast
import json
import subprocess
import sys

import pytest

from .conftest import ROOT

sys.path.insert(0, str(ROOT / "docs"))
import ledger  # noqa: E402  (docs/ledger.py)

README = (ROOT / "README.md").read_text()


def _section(text: str, name: str) -> str:
    return text.split(f"<!-- {name}:start -->", 1)[1].split(f"<!-- {name}:end -->", 1)[0]


def test_the_readme_ledger_is_the_scripts_rendering_of_the_recorded_figures():
    figures = json.loads(ledger.FIGURES.read_text())
    assert ledger.readme_section(README) == ledger.render(figures)


def test_every_claim_has_a_recorded_figure_and_an_existing_test():
    figures = json.loads(ledger.FIGURES.read_text())
    assert [c for c, _, _ in ledger.CLAIMS if c not in figures] == []
    for claim, _, evidence in ledger.CLAIMS:
        assert evidence in ledger.EVIDENCE, claim
        path, name = figures[claim]["test"].split("::", 1)
        tree = ast.parse((ROOT / path).read_text())
        assert name in {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}, \
            (claim, figures[claim]["test"])
        assert "ledger(" in (ROOT / path).read_text(), claim


def test_the_readme_performance_table_is_run_alls_markdown():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run_all.py"), "--markdown"],
                         capture_output=True, text=True, check=True).stdout
    assert _section(README, "benchmarks").strip() == out.strip()


@pytest.mark.parametrize("name", ["ledger", "benchmarks"])
def test_each_generated_section_appears_once(name):
    assert README.count(f"<!-- {name}:start -->") == 1 == README.count(f"<!-- {name}:end -->")
