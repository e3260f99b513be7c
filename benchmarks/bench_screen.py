"""Benchmark: a screen of the rig preset against the previous version's, in one process.

Run: ``python benchmarks/bench_screen.py`` (``--quick``), or ``benchmarks/run_all.py``. One pair
(an Eq. 7.1 fit of the shipped bronze_normal/lsc_fluid sweeps), 5 outer radii x 5 net fractions
x 2 interface counts x Case 1 and Case 2 x 10 forces = 1,000 combinations on the rig preset
(quick: 2 x 2 x 1 x 2 x 3 = 24), each run in a fresh journal on 2 local processes, today's and
the previous version's (``previous.PREVIOUS``, imported beside today's) alternately. Equal
accuracy: the same full model on the same combinations; the results' largest difference is in
the row. An extra line times today's screen on one process (the processes' scaling).
"""

import sys
import tempfile
from pathlib import Path

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from previous import PREVIOUS, previous
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "datasets"))

import json  # noqa: E402

import wetclutch.wcdata  # noqa: E402
from wetclutch.calibration import fit_surface, flooded_samples, surface_dataset  # noqa: E402
from wetclutch.workflows import load_screen, run_screen  # noqa: E402

FULL = {"r_out": [0.054, 0.0564, 0.058, 0.060, 0.062],
        "net_fraction": [0.40, 0.45, 0.49, 0.55, 0.60], "interfaces": [1, 2],
        "forces": list(range(8000, 26001, 2000))}
QUICK = {"r_out": [0.0564, 0.060], "net_fraction": [0.45, 0.55], "interfaces": [1],
         "forces": [8000, 16000, 24000]}
METRIC = "energy"   # the screen's dissipated energy [J], compared between the versions
SAME = 2.5e-3       # relative: BDF2's energy error at the default step (docs/physics.md, Case 1)


def screen_file(folder: Path, size: dict) -> Path:
    """The screen's TOML in ``folder``, with the pair's fit beside it."""
    manifest = json.loads((ROOT / "datasets" / "manifest.json").read_text())
    datasets = [wetclutch.wcdata.read("pin_on_disc", ROOT / "datasets" / e["path"])
                for e in manifest if e["kind"] == "pin_on_disc"
                and e["material"] == "bronze_normal" and e["fluid"] == "lsc_fluid"]
    surface_dataset(fit_surface(flooded_samples(datasets)), material="bronze_normal",
                    fluid="lsc_fluid", pressure=None, parents=[]).to_netcdf(folder / "fit.nc")
    path = folder / "screen.toml"
    path.write_text(
        'preset = "rig"\n[[pairs]]\nname = "normal_lsc"\nfriction = "fit.nc"\n[geometry]\n'
        f"r_out = {size['r_out']}\nnet_fraction = {size['net_fraction']}\n"
        f"interfaces = {size['interfaces']}\n"
        f'[duty]\ncases = ["case1", "case2"]\nforces = {size["forces"]}\n'
        "start_temperature = 80\n")
    return path


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        24 combinations; else 1,000.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = screen_file(folder, QUICK if quick else FULL)
        screen = load_screen(path)
        n = len(screen.combinations())
        t_ours, ours = best_of(lambda: run_screen(screen, folder / "ours.nc", workers=2), 1)
        with previous(PREVIOUS) as old:
            load, run_old = old.get("wetclutch.workflows.load_screen"), old.get(
                "wetclutch.workflows.run_screen")
            with old.active():
                old_screen = load(path)
                t_peer, theirs = best_of(
                    lambda: run_old(old_screen, folder / "peer.nc", workers=2), 1)
        t_one, _ = best_of(lambda: run_screen(screen, folder / "one.nc", workers=1), 1)
        failed = int((ours["error"] != "").sum())
        diff = float(np.nanmax(np.abs(ours[METRIC].values - theirs[METRIC].values))
                     / np.nanmax(np.abs(theirs[METRIC].values)))
    return {"title": f"Screen of {n:,} combinations (rig, full model)",
            "peer_short": f"previous version ({PREVIOUS})",
            "peer": f"the package at {PREVIOUS}, imported beside today's, the same screen",
            "criterion": f"the same model on the same combinations: the {METRIC} within "
                         f"{SAME:.2%} (the default step's energy error; the previous version "
                         "stepped the sump by explicit Euler)",
            "rows": [{"name": f"screen, {n:,} combinations, 2 processes",
                      "ours_s": t_ours, "peer_s": t_peer, "ratio": t_peer / t_ours,
                      "ours_setting": f"2 local processes, {failed} failed",
                      "peer_setting": "the same",
                      "accuracy": f"{METRIC} differs at most {diff:.2g} (relative)",
                      "met": diff <= SAME}],
            "extra": {"one_process": {"label": "today's screen on one process",
                                      "time_s": t_one, "scaling": t_one / t_ours}}}


if __name__ == "__main__":
    from run_all import print_result
    print_result("screen", run(quick="--quick" in sys.argv))
