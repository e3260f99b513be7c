"""The lab loop with its reports: a new sweep re-renders its pair's report and the comparison
page and leaves every other report's bytes and modification time; an update killed at random
points ends, rerun, with the catalog and reports of an uninterrupted run. Slow: each report
renders in a Jupyter kernel."""

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wetclutch.wcdata import Store
from wetclutch.workflows._shipped_inbox import shipped_inbox
from wetclutch.workflows._update import update

from .conftest import ROOT

pytestmark = pytest.mark.slow
DATASETS = ROOT / "datasets"
POD = "pin_on_disc"
# what differs between two renders of the same inputs: the time they took
VOLATILE = ("seconds",)
KILLS = 6   # kill points of the interrupted updates


def _keep(e: dict) -> bool:
    name = Path(e["path"]).name
    return (e["kind"] == POD and e["fluid"] == "lsc_fluid"
            and e["material"] in ("bronze_normal", "bronze_high")
            and ("4MPa" in name or "6MPa" in name)) or \
        (e["kind"] == "compression" and e["material"] == "bronze_normal")


def _stat(folder: Path) -> dict:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.iterdir()
            if p.is_file()}


def test_a_new_sweep_rerenders_its_report_and_the_comparison_only(tmp_path):
    inbox = shipped_inbox(tmp_path / "inbox", keep=_keep)
    reports = tmp_path / "reports"
    first = update(tmp_path / "store", inbox=inbox, reports=reports, quiet=True)
    assert not first.failed, first.failed
    assert {"report bronze_normal/lsc_fluid", "report bronze_high/lsc_fluid"} <= \
        {d.split(" (")[0] for d in first.done}
    before = _stat(reports)
    name = "pod_bronze_normal_lsc_fluid_8MPa.csv"
    shutil.copyfile(DATASETS / "raw" / name, inbox / "bronze_normal" / "lsc_fluid" / POD / name)
    again = update(tmp_path / "store", inbox=inbox, reports=reports, quiet=True)
    made = {d.split(" (")[0] for d in again.done}
    assert made == {"friction bronze_normal/lsc_fluid", "matrix bronze_normal/lsc_fluid",
                    "simulations bronze_normal/lsc_fluid", "report bronze_normal/lsc_fluid",
                    "comparison page"}, again.failed
    after = _stat(reports)
    untouched = [n for n in before if n.startswith("report_bronze_high_lsc_fluid")]
    assert untouched and all(after[n] == before[n] for n in untouched)
    for n in ("report_bronze_normal_lsc_fluid.html", "index.html"):
        assert after[n][1] > before[n][1] and after[n][0] != before[n][0]
    side = json.loads((reports / "report_bronze_normal_lsc_fluid.json").read_text())
    pooled = [r for r in Store(tmp_path / "store").records(kind="friction_surface")
              if r.material == "bronze_normal" and r.conditions["pressure"] == "pooled"]
    assert side["inputs_key"] and len(pooled[0].parents) == 3
    quiet = update(tmp_path / "store", inbox=inbox, reports=reports, quiet=True)
    assert not quiet.done and _stat(reports) == after


def _run(store: Path, inbox: Path, reports: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "wetclutch", "update", "--store", str(store),
                             "--inbox", str(inbox), "--reports", str(reports), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)   # its kernels die with it (killpg)


def _outcome(store: Path, reports: Path) -> tuple:
    db = Store(store)
    ids = sorted((r.id, r.superseded_by) for r in db.records(superseded=True))
    sides = {}
    for side in sorted(reports.glob("report_*.json")):
        numbers = json.loads(side.read_text())
        sides[side.name] = {k: v for k, v in numbers.items() if k not in VOLATILE}
    return ids, sides


def test_killed_updates_rerun_to_the_uninterrupted_result(tmp_path):
    inbox = shipped_inbox(tmp_path / "inbox", keep=lambda e: _keep(e)
                          and e["material"] == "bronze_normal")
    start = time.monotonic()
    ref = _run(tmp_path / "ref", inbox, tmp_path / "ref_reports")
    assert ref.wait(600) == 0, ref.stderr.read()
    total = time.monotonic() - start
    expected = _outcome(tmp_path / "ref", tmp_path / "ref_reports")
    assert expected[0] and expected[1]
    # the kill points, seeded and stratified: one in each sixth of the window from 0.3 s to
    # 0.9 of the run (ten independent draws of this seed left the fifth sixth without one)
    rng = random.Random(40)
    for i in range(KILLS):
        store, reports = tmp_path / f"s{i}", tmp_path / f"r{i}"
        proc = _run(store, inbox, reports)
        time.sleep(0.3 + (0.9 * total - 0.3) * (i + rng.random()) / KILLS)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(60)
        rerun = _run(store, inbox, reports)
        assert rerun.wait(600) == 0, rerun.stderr.read()
        assert _outcome(store, reports) == expected, f"kill {i}"
        found = Store(store).check()
        assert found.consistent, found.lines()
        assert not [p for p in reports.iterdir() if p.name.endswith(".partial")]
