import fcntl
import hashlib
import json
import os
import sys
import textwrap
import tomllib
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import settings

from wetclutch.cli import main

# The fuzz tests draw the same examples on every run, so that a CI run is reproducible; a bug
# found by exploring (``pytest --hypothesis-profile explore``) becomes a fixed test.
settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("ci")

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


def _source_hash() -> str:
    """The package's source and the numerical libraries' versions: what a cached fixture's
    value depends on besides its own input files."""
    import numpy
    import scipy

    h = hashlib.sha256(f"{numpy.__version__} {scipy.__version__}".encode())
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    for folder in sorted(set(setuptools["package-dir"].values())):   # the root and its parts
        for path in sorted((ROOT / folder).rglob("*.py")):
            h.update(path.relative_to(ROOT).as_posix().encode() + path.read_bytes())
    return h.hexdigest()


def cached_netcdf(config: pytest.Config, tmp_path_factory: pytest.TempPathFactory, name: str,
                  inputs: list[Path], build: Callable[[Path], None]) -> Path:
    """The netCDF file ``build(path)`` writes, made once for every process of a test run and
    kept between runs (in pytest's cache folder when it has one), keyed by the sha256 of the
    input files and of the package's source: the test workers and the slow pass share what
    one of them computed. Written to a temporary name and renamed, under a lock, so a worker
    never reads half a file."""
    h = hashlib.sha256(_source_hash().encode())
    for path in inputs:
        h.update(path.read_bytes())
    cache = getattr(config, "cache", None)
    folder = (cache.mkdir("wetclutch-fixtures") if cache is not None
              else tmp_path_factory.getbasetemp().parent)
    path = Path(folder) / f"{name}-{h.hexdigest()[:20]}.nc"
    with open(Path(folder) / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not path.exists():
            part = path.with_suffix(f".part{os.getpid()}")
            build(part)
            os.replace(part, path)
            for stale in Path(folder).glob(f"{name}-*.nc"):   # made from other inputs
                if stale != path:
                    stale.unlink()
    return path


def _pin_on_disc(manifest: list[dict]) -> list[Path]:
    return [DATASETS / e["path"] for e in manifest if e["kind"] == "pin_on_disc"
            and e["material"] == "bronze_normal" and e["fluid"] == "lsc_fluid"]


@pytest.fixture(scope="session")
def pooled_fit_file(request, tmp_path_factory, manifest) -> Path:
    """The pooled Eq. 7.1 fit of the shipped bronze_normal/lsc_fluid sweeps, as a netCDF."""
    from wetclutch import wcdata
    from wetclutch.calibration._friction import fit_surface, flooded_samples, surface_dataset

    def build(path: Path) -> None:
        datasets = [wcdata.read("pin_on_disc", f) for f in _pin_on_disc(manifest)]
        surface_dataset(fit_surface(flooded_samples(datasets)), material="bronze_normal",
                        fluid="lsc_fluid", pressure=None, parents=[]).to_netcdf(path)

    return cached_netcdf(request.config, tmp_path_factory, "pooled_fit", _pin_on_disc(manifest),
                         build)


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    def run(*args):
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err
    return run


TOPOGRAPHY = DATASETS / "raw" / "topo_bronze_normal.opd"


@pytest.fixture(scope="session")
def bronze(request, tmp_path_factory):
    """Flow factors of the shipped bronze_normal topography, elastic, E* of paper E."""
    import xarray as xr

    from wetclutch import wcdata
    from wetclutch.calibration._roughness import level_plane
    from wetclutch.simulate.film._contact import PAPER_E_CONTACT_MODULUS
    from wetclutch.simulate.film._flow_factors import flow_factor_table

    def build(path: Path) -> None:
        topo = wcdata.read("topography", TOPOGRAPHY)
        x, y = topo["x"].values, topo["y"].values
        z = level_plane(topo["height"].values, x, y)
        flow_factor_table(z, float(x[1] - x[0]), float(y[1] - y[0]),
                          PAPER_E_CONTACT_MODULUS).to_netcdf(path)

    return xr.load_dataset(cached_netcdf(request.config, tmp_path_factory, "bronze_flow",
                                         [TOPOGRAPHY], build))


def install(where: Path, dist: str, entries: dict[str, str], modules: dict[str, str],
            group: str = "wetclutch.effects") -> None:
    """What ``pip install`` leaves for a plugin: its modules and a dist-info with the entry
    points of ``group``."""
    for name, source in modules.items():
        (where / f"{name}.py").write_text(textwrap.dedent(source))
    info = where / f"{dist.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in entries.items()))


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A site directory on sys.path (and PYTHONPATH, for worker processes); the effect registry
    is rebuilt after the test installs into it, and again once it is gone."""
    import importlib

    from wetclutch.simulate.thermal import effects as registry

    sys.path.insert(0, str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))

    def rescan():
        importlib.invalidate_caches()
        registry.reload()

    yield tmp_path, rescan
    sys.path.remove(str(tmp_path))
    for name in [m for m, mod in sys.modules.items()
                 if str(getattr(mod, "__file__", None) or "").startswith(str(tmp_path))]:
        del sys.modules[name]
    rescan()


def snapshot(folder: Path) -> dict:
    """Every file below ``folder`` with its sha256 (a refused input must leave it as it was)."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


# The validation ledger (docs/ledger.py): the tests that check a claim record the figure they
# measured; ``pytest --ledger docs/ledger_figures.json`` writes them, nothing is typed.
FIGURES: dict[str, dict] = {}


# The modules whose tests take longest, longest first (a worker's seconds on 2026-12-25: the
# golden results 86, the reports 84, the reduced model 77, the engagement 49, the gap 44, then
# 20-32 each). xdist hands out whole modules (loadscope, its reordering by test count off): these
# start first, so that no worker is left alone with one of them at the end of the run.
LONGEST_FIRST = ("test_golden", "test_reports", "test_rom", "test_engagement", "test_gap",
                 "test_datasets", "test_second_order", "test_hostile_names",
                 "test_thermal_sector3d", "test_store_integrity", "test_howto", "test_layout")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    # a stable sort: the other modules keep their order
    items.sort(key=lambda item: rank.get(item.path.stem, len(rank)))


def pytest_addoption(parser):
    parser.addoption("--ledger", metavar="FIGURES.json",
                     help="write the figures the ledger's tests measured (docs/ledger.py)")


# what a test recorded, kept aside until the test has passed (or failed an assertion as its
# strict xfail expects: a miss of a thesis number is a measured figure; a crash is not): a
# failing test's figure is never written, and its claim counts as not measured
PENDING = pytest.StashKey[dict]()


@pytest.fixture
def ledger(request):
    """``ledger(claim, text, **numbers)``: the figure a test measured for a ledger claim."""
    pending = request.node.stash.setdefault(PENDING, {})

    def record(claim: str, text: str, **numbers: float) -> None:
        pending[claim] = {"text": text, "test": request.node.nodeid.split("[")[0],
                          "numbers": {k: float(v) for k, v in numbers.items()}}
    return record


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    xfail = item.get_closest_marker("xfail")
    expected_miss = (hasattr(report, "wasxfail") and report.skipped and xfail is not None
                     and xfail.kwargs.get("strict", False) and call.excinfo is not None
                     and call.excinfo.errisinstance(AssertionError))
    if report.when == "call" and (report.passed or expected_miss):
        FIGURES.update(item.stash.get(PENDING, {}))


def roundoff(x: float, below: float) -> str:
    """A round-off-level figure as the ledger shows it: ``below 1e-11`` when it is (the digits
    of round-off differ between machines), else the figure."""
    return f"below {below:g}" if abs(x) < below else f"{x:.1e}"


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """The figures a pytest-xdist worker's tests measured join the controller's."""
    # a worker that crashed has no output: its crash is xdist's report, not a KeyError here
    FIGURES.update(json.loads(getattr(node, "workeroutput", {}).get("ledger_figures", "{}")))


def _write(path: Path, figures: dict) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(dict(sorted(figures.items())), indent=1) + "\n")
    tmp.replace(path)


def _whole_run(config: pytest.Config) -> bool:
    """A run of the whole suite (the default pass or ``-m slow``), not of chosen files or
    keywords (work in progress)."""
    return not (config.option.file_or_dir or config.option.keyword
                or config.option.deselect)


def pytest_sessionfinish(session):
    if hasattr(session.config, "workeroutput"):   # an xdist worker: the controller checks
        session.config.workeroutput["ledger_figures"] = json.dumps(FIGURES)
        return
    config = session.config
    committed = ROOT / "docs" / "ledger_figures.json"
    path = config.getoption("--ledger")
    if path:
        if session.testsfailed:   # the page is never written from a failing run
            config.pluginmanager.get_plugin("terminalreporter").write_line(
                f"ledger: {session.testsfailed} test(s) failed: {path} not written", red=True)
            return
        path = Path(path)
        _write(path, {**(json.loads(path.read_text()) if path.is_file() else {}), **FIGURES})
        return
    if not _whole_run(config):
        return
    # each whole run leaves what it measured for ``docs/ledger.py --check`` (after both passes)
    measured = docs_module("ledger").MEASURED
    measured.mkdir(parents=True, exist_ok=True)
    _write(measured / f"{(config.option.markexpr or 'all').replace(' ', '_')}.json", FIGURES)
    if not committed.is_file():
        return
    # a whole run re-measures its ledger figures: the page's must still hold
    old = json.loads(committed.read_text())
    drift = [f"{c}: docs/evidence.md {old[c]['text']!r}, now {f['text']!r}"
             for c, f in FIGURES.items() if c in old and old[c]["text"] != f["text"]]
    if drift:
        reporter = config.pluginmanager.get_plugin("terminalreporter")
        reporter.write_line("ledger figures drifted (run python docs/ledger.py --run):",
                            red=True)
        for line in drift:
            reporter.write_line("  " + line, red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def clutch_toml(preset: str, path: Path) -> Path:
    """A preset written out as a clutch TOML with the presets' keys (the file's stem names it)."""
    from wetclutch.simulate._clutch import PRESETS

    lines = []
    for section, body in PRESETS[preset].items():
        flat = {k: v for k, v in body.items() if not isinstance(v, dict)}
        lines.append(f"[{section}]")
        lines += [f"{k} = {v!r}".replace("'", '"') for k, v in flat.items()]
        for sub, inner in ((k, v) for k, v in body.items() if isinstance(v, dict)):
            lines.append(f"[{section}.{sub}]")
            lines += [f"{k} = {v!r}".replace("'", '"') for k, v in inner.items()
                      if not isinstance(v, dict)]
    path.write_text("\n".join(lines) + "\n")
    return path


def docs_module(name: str):
    """A script of ``docs/`` (``public_api``, ``ledger``) loaded from its file, not from sys.path:
    ``docs/generate.py`` and the generator ``datasets/generate.py`` share a module name."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"docs_{name}", ROOT / "docs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
