"""The validation ledger and the performance table: made by scripts, not typed.

Both are pages of the documentation (``docs/evidence.md``, ``docs/performance.md``) with the
scripts' output between markers; the README points to them and repeats none of their figures.
"""

import ast
import json
import os
import re
import subprocess
import sys

import pytest

from .conftest import ROOT, docs_module

ledger = docs_module("ledger")

EVIDENCE = ROOT / "docs" / "evidence.md"
PERFORMANCE = ROOT / "docs" / "performance.md"
PAGES = {"ledger": EVIDENCE, "benchmarks": PERFORMANCE}


def _section(text: str, name: str) -> str:
    return text.split(f"<!-- {name}:start -->", 1)[1].split(f"<!-- {name}:end -->", 1)[0]


def test_the_ledger_page_is_the_scripts_rendering_of_the_recorded_figures():
    figures = json.loads(ledger.FIGURES.read_text())
    assert ledger.PAGE == EVIDENCE
    assert ledger.page_section(EVIDENCE.read_text()) == ledger.render(figures)


def test_every_recorded_figure_is_on_the_page():
    """The strength of the old README check, figure by figure: each measured text appears in
    the page as recorded (a hand edit of the page, or a figure re-measured without rewriting
    the page, fails here as well as in the comparison above)."""
    figures = json.loads(ledger.FIGURES.read_text())
    table = ledger.page_section(EVIDENCE.read_text())
    for claim, figure in figures.items():
        assert figure["text"].replace("|", "\\|") in table, claim


def test_a_drifted_figure_fails_the_check():
    figures = json.loads(ledger.FIGURES.read_text())
    drifted = {**figures, "energy_raw": {**figures["energy_raw"],
                                         "text": figures["energy_raw"]["text"] + " (drifted)"}}
    assert ledger.page_section(EVIDENCE.read_text()) != ledger.render(drifted)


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


def test_the_performance_table_is_run_alls_markdown():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run_all.py"), "--markdown"],
                         capture_output=True, text=True, check=True).stdout
    assert _section(PERFORMANCE.read_text(), "benchmarks").strip() == out.strip()


@pytest.mark.parametrize("name", sorted(PAGES))
def test_each_generated_section_appears_once_on_its_page_and_not_in_the_readme(name):
    page = PAGES[name].read_text()
    assert page.count(f"<!-- {name}:start -->") == 1 == page.count(f"<!-- {name}:end -->")
    assert f"<!-- {name}:" not in (ROOT / "README.md").read_text()


def test_the_readme_repeats_no_ledger_figure():
    """The figures live on one page: a README copy would drift unchecked."""
    readme = (ROOT / "README.md").read_text()
    figures = json.loads(ledger.FIGURES.read_text())
    long_figures = [f["text"] for f in figures.values() if len(f["text"]) > 30]
    assert [t for t in long_figures if t in readme] == []
    assert not re.search(r"\| claim \| evidence \| measured \| test \|", readme)


PLANT = '''
import pytest


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.originalname == {skip!r}:
            item.add_marker(pytest.mark.skip(reason="planted skip"))
        if item.originalname == {fail!r}:
            test = item.obj

            def failing(**kwargs):
                test(**kwargs)   # records its figure, then fails
                raise AssertionError("planted failure")

            item.obj = failing
'''
HERTZ = "test_hertz_sphere_with_dc_fft"
WESTERGAARD = "test_wavy_surface_partial_contact_as_westergaard"


def _planted_run(tmp_path, skip: str = "", fail: str = "") -> tuple[subprocess.CompletedProcess,
                                                                      object]:
    """The two contact claims' tests run as the ledger runs them, one planted to skip or to
    fail after recording its figure; returns the run and its figures' file."""
    (tmp_path / "plant.py").write_text(PLANT.format(skip=skip, fail=fail))
    figures = tmp_path / "figures.json"
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-n", "0", "-p", "no:cacheprovider", "-p", "plant",
         "--ledger", str(figures), f"tests/test_contact.py::{HERTZ}",
         f"tests/test_contact.py::{WESTERGAARD}"],
        cwd=ROOT, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(tmp_path)})
    return run, figures


def test_a_skipped_ledger_test_fails_the_check_naming_its_claim(tmp_path):
    run, figures = _planted_run(tmp_path, skip=WESTERGAARD)
    assert run.returncode == 0 and " skipped" in run.stdout, run.stdout + run.stderr
    claims = ["contact_hertz", "contact_westergaard"]
    problems = ledger.check([figures], claims)
    assert len(problems) == 1 and problems[0].startswith("contact_westergaard: not measured")
    assert WESTERGAARD in problems[0]
    assert ledger.check([figures], ["contact_hertz"]) == []
    cli = subprocess.run([sys.executable, str(ROOT / "docs" / "ledger.py"), "--check",
                          str(figures)], capture_output=True, text=True)
    assert cli.returncode == 1 and "contact_westergaard: not measured" in cli.stderr


def test_a_failing_ledger_test_writes_no_figure(tmp_path):
    run, figures = _planted_run(tmp_path, fail=HERTZ)
    assert run.returncode == 1 and "planted failure" in run.stdout, run.stdout + run.stderr
    assert "not written" in run.stdout and not figures.exists()
