import contextlib
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROOT, roundoff


def test_help_lists_every_subcommand(cli, capsys):
    with pytest.raises(SystemExit) as info:
        cli("--help")
    out = capsys.readouterr().out
    assert info.value.code == 0
    for sub in ("demo", "validate", "ingest", "catalog"):
        assert sub in out


def test_validate_prints_one_summary_per_file_and_writes_nothing(cli, data, tmp_path):
    before = sorted(p.name for p in data.iterdir())
    code, out, err = cli("validate", "topography", data / "topography.opd",
                         data / "topography_matrix.asc")
    assert code == 0 and err == ""
    lines = out.strip().splitlines()
    assert len(lines) == 2
    assert lines[0].startswith(f"{data / 'topography.opd'}: topography ok: 10 y, 12 x")
    assert sorted(p.name for p in data.iterdir()) == before


def test_ingest_reports_noop(cli, data, tmp_path):
    args = ("ingest", "compression", data / "compression.csv", "--store", tmp_path / "s",
            "--material", "bronze_normal", "--fluid", "none")
    code, out, _ = cli(*args)
    assert code == 0 and "ingested as compression-" in out
    code, out, _ = cli(*args)
    assert code == 0 and "already in the store, unchanged" in out


# What the shipped traces' world has that paper_a lacks (datasets/README.md, "Rig traces"): the
# rig's axial heat path and the load dependence of the pin-on-disc truth (n = 0.04) that the
# pooled surface does not carry, each far above the noise and in the library; the lining's film,
# a few um, near the noise; and a thermocouple junction of finite size behind a contact lag,
# which the library's lag or a generic sensor term (its depth and lag together) describes.
STRONG = {"axial_heat_loss", "load_dependent_friction"}
WORLD_EFFECTS = STRONG | {"hydrodynamic_torque", "thermocouple_lag"}
THERMOCOUPLE_NOISE = (0.1**2 + 0.1**2 / 12) ** 0.5   # K: Gaussian 0.1 K, 0.1 K steps


@pytest.fixture(scope="module")
def demo(tmp_path_factory) -> tuple[str, Path, dict]:
    """``wetclutch demo --quiet`` once: its standard output, its folder's parent (with a copy of
    the store as the demo left it, ``store_after_demo``) and its gap report as the demo wrote
    it (the demo test's lab loop then changes the pair)."""
    from wetclutch.cli import main

    tmp_path = tmp_path_factory.mktemp("demo")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["demo", "--out", str(tmp_path / "demo"), "--quiet"])
    assert code == 0, err.getvalue()
    # the store as the demo left it (the pipeline test's lab loop then adds to the pair)
    shutil.copytree(tmp_path / "demo" / "store", tmp_path / "store_after_demo")
    gap = tmp_path / "demo" / "reports" / "gap_bronze_normal_lsc_fluid.json"
    return out.getvalue(), tmp_path, json.loads(gap.read_text())


@pytest.mark.slow   # about 5 minutes (one gap run, one process)
def test_the_demo_gap_conclusions_do_not_rest_on_round_off_or_threads(demo, ledger):
    """The demo's gap example rerun on its store with every trace variable moved by round-off
    (1e-12 relative, seeded) and the BLAS on one thread (the demo: the machine's default, two
    on CI's two cores; its simulations in a pool of two): the same lists. The whole protocol
    (10 draws, one and two threads) is benchmarks/study_gap_determinism.py."""
    from tests.gap_determinism_run import lists

    _, tmp_path, report = demo
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    run = subprocess.run([sys.executable, str(ROOT / "tests" / "gap_determinism_run.py"),
                          str(tmp_path / "store_after_demo"), "0"], capture_output=True,
                         text=True, env=env, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-3000:]
    got, want = json.loads(run.stdout.splitlines()[-1]), lists(report)
    for key in ("added", "discovered", "ambiguous"):
        assert got[key] == want[key], (key, got[key], want[key])
    # the same path: each fit stops at a relative change of its cost of 1e-8 (least_squares'
    # ftol), which moves the gap, the cost's square root, by ~5e-9 per fit; 1e-6 allows for
    # the path's tens of fits, and a changed path moves it by far more
    apart = abs(got["gap_final"] / want["gap_final"] - 1)
    ledger("demo_gap_round_off", f"the same added, discovered and ambiguous lists; final gaps "
           f"{roundoff(apart, 1e-9)} relative apart (limit 1e-6: least_squares' ftol over the "
           "path's fits)", apart=apart)
    assert apart <= 1e-6


@pytest.mark.slow   # about 6 minutes: CI runs it in its second pass (-m slow)
def test_demo_runs_the_whole_pipeline(demo, cli, manifest, ledger):
    out, tmp_path, report = demo
    assert f"ingested {len(manifest)} shipped files" in out
    assert re.search(r"103 datasets: 3 compression, 8 drag_curve, 6 engagement_trace, "
                     r"12 permeability, 33 pin_on_disc, 38 rig_trace, 3 topography", out)
    # per pair: 3 pressures and pooled; the atf pairs' high-speed sweeps pooled as well
    assert out.count("friction_surface ") == 27 and out.count("friction_matrix ") == 6
    assert "lock-up after" in out and out.count("shipped trace ") == 2
    # the two drag sets: fitted, and the fitted model printed against a curve of each
    assert out.count("drag_fit ") == 2 and out.count("\ndrag bronze_") == 2
    assert "validation, rig preset vs" in out
    assert "screen (" in out and "within limits" in out
    # the worked example: paper A's model names the axial heat loss first
    # the ledger's text holds the conclusions (round-off does not move them: the test above)
    # and the gap against the test's bound; the path and the values are in the report and the
    # ledger's numbers
    added, sensor = set(report["added"]), [d["channel"] for d in report["discovered"]]
    sensor_accounts = ("thermocouple_lag" in added) + len(sensor)
    foreign = ", ".join(sorted(added - WORLD_EFFECTS)) or "nothing"
    ledger("demo_gap", f"names {' and '.join(sorted(STRONG & added))}, the thermocouple's "
           f"dynamics {'once' if sensor_accounts == 1 else f'{sensor_accounts} times'} (the "
           f"library's lag, a sensor term), the film "
           f"{'too' if 'hydrodynamic_torque' in added else 'not'}, and {foreign}"
           f" the world lacks; gap {report['gap_initial']:.3f} -> "
           + ("at most" if report["gap_final"] <= 2 * report["noise_floor"] else "over")
           + f" twice the noise floor {report['noise_floor']:.4f}",
           gap_initial=report["gap_initial"], gap_final=report["gap_final"],
           noise_floor=report["noise_floor"])
    # the strong ones named, nothing the world does not have; the sensor's physics named (the
    # library's lag for the contact, the generic sensor term for the junction's depth and lag:
    # either, or both)
    assert STRONG <= set(report["added"]) <= WORLD_EFFECTS
    assert sensor in ([], ["sensor"]) and sensor_accounts >= 1
    # every hold-out fit ran to the solver's tolerances, not to its cap of evaluations
    assert all(s["holdout_converged"] for s in report["steps"] + report["discovered"])
    assert report["gap_final"] <= 2 * report["noise_floor"] and not report["unexplained"]
    summary = json.loads((tmp_path / "demo" / "reports" / "demo_summary.json").read_text())
    v, sec = summary["validation"], summary["sector"]
    ledger("demo_validation", f"torque rms {v['torque_rms']:.2f} N m, thermocouple rms "
           f"{v['temperature_rms']:.2f} K", **{k: v[k] for k in ("torque_rms",
                                                                 "temperature_rms")})
    ledger("demo_sector", f"thermocouple rms {sec['rms_sector3d']:.2f} K (axisymmetric "
           f"{sec['rms_axisym']:.2f} K)", rms_sector3d=sec["rms_sector3d"],
           rms_axisym=sec["rms_axisym"])
    # the traces hold a model-form gap the axisymmetric model cannot close: beyond the noise
    assert v["temperature_rms"] > 3 * THERMOCOUPLE_NOISE
    # the torque's rms holds at least the torque sensor's noise, less three sigma of an rms of
    # n Gaussian samples (1 / sqrt(2 n)); n: Case 1's 10 s at the rig's rate, less the most
    # samples its dropouts take
    import generate

    n = 10 * generate.RIG["rate"] + 1 - generate.RIG_WORLD["dropouts"] * max(
        generate.RIG_WORLD["dropout_samples"])
    assert v["torque_rms"] > generate.RIG["torque_noise"] * (1 - 3 / (2 * n) ** 0.5)
    # they were made by the sector model: it is the closer of the two
    assert sec["rms_sector3d"] < sec["rms_axisym"]
    assert (tmp_path / "demo" / "figures" / "gap.png").exists()
    # it ends with a report per shipped pair and the index
    reports = tmp_path / "demo" / "reports"
    assert len(list(reports.glob("report_*.html"))) == 6
    index = (reports / "index.html").read_text()
    assert "the paper_a model misses axial_heat_loss" in index
    assert index.count("drag: 4 curves, rms residual") == 2
    # the comparison page of the shipped pairs: every number its pair report's sidecar value,
    # what the gap workflow added among them
    from tests.test_reports import check_comparison

    assert check_comparison(reports, pairs=6) > 60
    compared = json.loads((reports / "comparison.json").read_text())
    assert any("axial_heat_loss" in (r["gap_added"] or "") for r in compared)
    # the pack: a middle interface hottest, and hotter than the smeared model's interface (it
    # has no cooled axial faces of its own); the pair's report shows it
    pack = summary["pack"]
    assert pack["hottest_interface"] in (2, 3) and "\npack bronze_normal/lsc_fluid" in out
    assert max(pack["peaks"]) > pack["smeared_peak"]
    assert index.count("pack: interface ") == 1
    # the lab loop on the demo's store: a new sweep for one pair re-fits that pair only and
    # re-renders its report and the comparison page; every other report keeps its bytes and
    # modification time (the new file: the 8 MPa sweep's readings again, a repeat run)
    store = tmp_path / "demo" / "store"
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in reports.iterdir()
              if p.is_file()}
    repeat = tmp_path / "pod_bronze_normal_lsc_fluid_8MPa_repeat.csv"
    source = (ROOT / "datasets" / "raw" / "pod_bronze_normal_lsc_fluid_8MPa.csv").read_text()
    repeat.write_text(source.replace("flooded friction sweep series",
                                     "flooded friction sweep series, repeat run", 1))
    code, _, err = cli("ingest", "pin_on_disc", repeat, "--store", store, "--material",
                       "bronze_normal", "--fluid", "lsc_fluid")
    assert code == 0, err
    code, out, err = cli("update", "--store", store, "--reports", reports, "--quiet")
    assert code == 0, err
    made = {line.split("made: ")[1].split(" (")[0] for line in out.splitlines()
            if line.startswith("  made: ")}
    assert made == {"friction bronze_normal/lsc_fluid", "matrix bronze_normal/lsc_fluid",
                    "simulations bronze_normal/lsc_fluid", "report bronze_normal/lsc_fluid",
                    "comparison page"}, out
    after = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in reports.iterdir()
             if p.is_file()}
    mine = ("report_bronze_normal_lsc_fluid.", "index.", "comparison.json")
    kept = [n for n in before if not n.startswith(mine)]
    assert len(kept) > 15 and all(after[n] == before[n] for n in kept)
    assert after["report_bronze_normal_lsc_fluid.html"] != \
        before["report_bronze_normal_lsc_fluid.html"]
    code, out, _ = cli("update", "--store", store, "--reports", reports, "--quiet")
    assert code == 0 and "everything is up to date" in out


def test_fresh_store_replaces_an_earlier_demo_store(tmp_path, data):
    from wetclutch.workflows._demo import fresh_store

    store = fresh_store(tmp_path)
    store.ingest("rig_trace", data / "rig_trace.csv", material="m", fluid="f")
    assert (tmp_path / "store" / "catalog.sqlite").exists()
    fresh_store(tmp_path)
    assert not (tmp_path / "store").exists()  # replaced: the next ingest starts empty


def test_demo_refuses_to_delete_a_foreign_folder(cli, tmp_path):
    (tmp_path / "demo" / "store").mkdir(parents=True)
    (tmp_path / "demo" / "store" / "precious.txt").write_text("keep")
    code, _, err = cli("demo", "--out", tmp_path / "demo", "--quiet")
    assert code == 2 and "not a wetclutch store" in err
    assert (tmp_path / "demo" / "store" / "precious.txt").exists()


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)\n```", readme, re.S)
    test_command = next(b for b in blocks if "pytest" in b)
    demo_command = next(b for b in blocks if "wetclutch demo" in b)
    ci = Path(ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci
    assert len(blocks) == 2 and demo_command != test_command
    docs_command = re.search(r"```sh\n(.*?)\n```", readme, re.S).group(1)
    assert "sphinx-build -W -n" in docs_command and docs_command in ci


def test_the_readme_is_a_two_minute_read():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 150


@pytest.mark.slow
def test_the_readme_tour_runs_as_written(cli, tmp_path, monkeypatch):
    """Both tours of the README, verbatim, in a fresh folder beside the shipped datasets: the
    command lines (the shell's globs expanded) and the Python block."""
    import glob
    import shlex

    readme = (ROOT / "README.md").read_text()
    tour = readme.split("## A tour", 1)[1]
    commands = re.search(r"```console\n(.*?)\n```", tour, re.S).group(1).splitlines()
    python = re.search(r"```python\n(.*?)\n```", tour, re.S).group(1)
    for where in ("cli", "python"):
        (tmp_path / where).mkdir()
        (tmp_path / where / "datasets").symlink_to(ROOT / "datasets")
    monkeypatch.chdir(tmp_path / "cli")
    for line in commands:
        words = shlex.split(line)
        assert words[0] == "wetclutch"
        args = [m for w in words[1:] for m in (sorted(glob.glob(w)) if "*" in w else [w])]
        code, _, err = cli(*args)
        assert code == 0, (line, err)
    assert (tmp_path / "cli" / "case1.png").is_file()
    assert (tmp_path / "cli" / "reports" / "report_bronze_normal_lsc_fluid.html").is_file()
    monkeypatch.chdir(tmp_path / "python")
    exec(compile(python, "README.md", "exec"), {})
    assert (tmp_path / "python" / "case1.png").is_file()
    assert (tmp_path / "python" / "reports" / "report_bronze_normal_lsc_fluid.html").is_file()
