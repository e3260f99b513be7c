"""The benchmarks' contract and the performance table's benchmark list (no benchmark is timed).

``benchmarks/run_all.py`` runs every ``benchmarks/bench_*.py``; the table in
``docs/performance.md`` is its output. Here: every module offers ``run(quick: bool = False)``
(read from its source, so no benchmark is imported or run), the table has a group of rows for
each module and none for a module that is gone, and ``run_all`` fails, after running the
others, when one benchmark raises or returns something outside the contract.
"""

import ast
import subprocess
import sys

import pytest

from .conftest import ROOT

BENCHMARKS = ROOT / "benchmarks"
PERFORMANCE = ROOT / "docs" / "performance.md"
sys.path.insert(0, str(BENCHMARKS))
import run_all  # noqa: E402


def _table_keys() -> set[str]:
    section = PERFORMANCE.read_text().split(run_all.START, 1)[1].split(run_all.END, 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")]
    return {row.split("|")[1].strip() for row in rows[1:]}   # the header row apart


def _run_signature(path):
    """``run``'s arguments in the module's source, or None without a ``run``."""
    tree = ast.parse(path.read_text())
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == "run":
            return node.args
    return None


def test_the_table_has_a_group_of_rows_for_each_benchmark_module_and_no_other():
    assert _table_keys() == set(run_all.discover())


@pytest.mark.parametrize("key", run_all.discover())
def test_each_benchmark_module_offers_run_with_quick(key):
    args = _run_signature(BENCHMARKS / f"{run_all.PREFIX}{key}.py")
    assert args is not None, f"bench_{key}.py has no run()"
    names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
    assert "quick" in names, f"bench_{key}.py: run() has no parameter quick"
    # every parameter has a default (run_all calls run(quick=...) only), quick's is False
    defaults = dict(zip([a.arg for a in args.args][::-1], args.defaults[::-1], strict=False))
    defaults.update({a.arg: d for a, d in zip(args.kwonlyargs, args.kw_defaults, strict=True)
                     if d is not None})
    assert set(names) == set(defaults), f"bench_{key}.py: run() needs {set(names) - set(defaults)}"
    assert isinstance(defaults["quick"], ast.Constant) and defaults["quick"].value is False


GOOD = '''
def run(quick: bool = False) -> dict:
    return {"title": "t", "peer": "p", "peer_short": "p", "criterion": "c",
            "rows": [{"name": "case", "ours_s": 1.0, "peer_s": 2.0, "ratio": 2.0,
                      "ours_setting": "a", "peer_setting": "b", "accuracy": "same",
                      "met": True}]}
'''


def _run_all(folder, *args):
    return subprocess.run([sys.executable, str(BENCHMARKS / "run_all.py"), "--folder",
                           str(folder), *args], capture_output=True, text=True)


def test_a_benchmark_that_raises_fails_the_run_after_the_others(tmp_path):
    (tmp_path / "bench_a_raises.py").write_text(
        "def run(quick: bool = False):\n    raise RuntimeError('planted')\n")
    (tmp_path / "bench_b_fine.py").write_text(GOOD)
    done = _run_all(tmp_path, "--quick")
    assert done.returncode == 1
    assert "RuntimeError: planted" in done.stderr and "Traceback" in done.stderr
    assert "| b_fine | case | p | 1 | 2 | 2.00 | same |" in done.stdout   # it still ran
    assert "| a_raises | FAILED: RuntimeError: planted |" in done.stdout


def test_a_module_or_result_outside_the_contract_fails_the_run(tmp_path):
    (tmp_path / "bench_old.py").write_text(GOOD.replace("quick: bool = False", "repeats=3"))
    (tmp_path / "bench_wrong.py").write_text(GOOD.replace('"ratio": 2.0', '"ratio": 0.5'))
    (tmp_path / "bench_inexact.py").write_text(GOOD.replace('"met": True', '"met": False'))
    done = _run_all(tmp_path)
    assert done.returncode == 1
    assert "run() has no parameter quick" in done.stderr
    assert "ratio is not peer_s / ours_s" in done.stderr
    assert "the criterion is not met (same)" in done.stderr
    assert not (tmp_path / "results.json").exists()   # a run from another folder writes none


def test_a_run_within_the_contract_passes(tmp_path):
    (tmp_path / "bench_fine.py").write_text(GOOD)
    assert _run_all(tmp_path, "--quick").returncode == 0


def test_the_result_check_names_what_is_missing():
    row = {"name": "case", "ours_s": 1.0, "peer_s": 1.0, "ratio": 1.0}
    errors = run_all.result_errors({"title": "t", "rows": [row]})
    assert "no 'peer'" in errors and "no 'criterion'" in errors
    assert any("ours_setting, peer_setting, met, accuracy" in e for e in errors)
    assert run_all.result_errors([]) == ["run() returned list, not dict"]


def test_the_table_carries_the_commit_and_date_of_its_run():
    section = PERFORMANCE.read_text().split(run_all.START, 1)[1]
    assert "Commit " in section.split(run_all.END, 1)[0]
