"""Benchmark: a 6-interface pack on Case 2 against the previous version of the package on the
same pack, in one process (the issue's limit: under 2 s on the default grid).

Run: ``python benchmarks/bench_pack.py [--quick]`` (or ``benchmarks/run_all.py``). The pack: the
``rig`` preset's discs (Marklund 2008, Table A.1 at full thickness) as six interfaces between a
pressure plate and an end plate, spline friction 0.1, Case 2 (section A.3) at 10.3 kN from
80 degC, with a friction law falling with temperature (mu = 0.12 - 0.0004 (T - 80) + 0.01 v).

The peer is the previous version (``previous.PREVIOUS``, taken from git by ``previous`` and
imported beside today's in this process), on the same pack and duty, the two timed alternately;
equal accuracy: the same scheme on the same grid, the thermocouple traces compared. Extra lines,
today's only: the single interface and the six smeared into one on the same duty (the cost of
resolving six interfaces and their force recursion on one grid). Best of 5 calls each; quick:
one call each.
"""

import sys

import _threads  # noqa: F401  (before numpy: one BLAS thread)
import numpy as np
from previous import PREVIOUS, SAME_K, previous
from timing import best_of

from wetclutch.simulate import case2, preset
from wetclutch.simulate.thermal import simulate_axisym

LIMIT_S = 2.0


def mu(v, T, p):
    return 0.12 - 0.0004 * (T - 80.0) + 0.01 * v


def pack_run(simulate, preset_of, case2_of):
    """A callable running the pack on Case 2 with one version's functions."""
    pack = preset_of("rig").with_interfaces(6).with_pack({"spline_friction": 0.1})
    duty = case2_of(10300.0, 80.0)
    return lambda: simulate(pack, duty, mu)


def run(quick: bool = False) -> dict:
    """The benchmark (``benchmarks/run_all.py`` states the contract).

    Parameters
    ----------
    quick : bool
        One call of each; else best of 5.

    Returns
    -------
    dict
        ``title``, ``peer``, ``peer_short``, ``criterion``, ``rows`` and ``extra``.
    """
    repeats = 1 if quick else 5
    ours = pack_run(simulate_axisym, preset, case2)
    with previous(PREVIOUS) as old:
        functions = [old.get(f"wetclutch.simulate.{name}")
                     for name in ("thermal.simulate_axisym", "preset", "case2")]
        with old.active():
            peer = pack_run(*functions)
        t_ours = t_peer = np.inf
        for _ in range(repeats):   # alternately, so that both see the same machine
            t, r = best_of(ours, 1)
            t_ours = min(t_ours, t)
            with old.active():
                t, r_old = best_of(peer, 1)
            t_peer = min(t_peer, t)
    diff = float(np.max(np.abs(r.series["temperature"] - r_old.series["temperature"])))
    single = preset("rig")
    duty = case2(10300.0, 80.0)
    t_single, _ = best_of(lambda: simulate_axisym(single, duty, mu), repeats)
    t_smeared, _ = best_of(lambda: simulate_axisym(single.with_interfaces(6), duty, mu), repeats)
    cells = int(r.grid.shape[0] * r.grid.shape[1])
    peaks = r.per_interface["interface_temperature_max"].max(axis=0).tolist()
    return {"title": "Six-interface pack (Case 2)", "peer_short": f"previous version ({PREVIOUS})",
            "peer": f"the package at {PREVIOUS}, imported beside today's, the same pack and duty",
            "criterion": f"the same grid and step: thermocouple traces within {SAME_K} K (the "
                         "default step's time error; the previous version stepped the sump by "
                         "explicit Euler)",
            "rows": [{"name": "pack of 6 interfaces, rig discs, Case 2 10.3 kN",
                      "ours_s": t_ours, "peer_s": t_peer, "ratio": t_peer / t_ours,
                      "ours_setting": f"default grid ({cells} cells), {r.steps} steps",
                      "peer_setting": "the same", "accuracy": f"traces differ {diff:.1g} K",
                      "limit_s": LIMIT_S, "peaks_degC": peaks, "met": diff <= SAME_K}],
            "extra": {"single": {"label": "today's single interface, same duty",
                                 "time_s": t_single, "pack_over_single": t_ours / t_single},
                      "smeared": {"label": "today's six interfaces smeared into one",
                                  "time_s": t_smeared}}}


if __name__ == "__main__":
    from run_all import print_result
    print_result("pack", run(quick="--quick" in sys.argv))
