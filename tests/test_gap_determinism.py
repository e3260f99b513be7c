"""One answer on every machine: the gap workflow's conclusions on the demo's six traces do not
change when the traces move by round-off (1e-12 relative, seeded draws) or when the BLAS runs
on one thread or two (``tests/gap_determinism_run.py``, each run its own process).

CI's slow pass runs ``DRAWS_CI`` draws (each run takes minutes); ``WETCLUTCH_DRAWS=10`` runs
the whole protocol, 10 draws each with one and with two threads.
"""

import json
import os
import subprocess
import sys

import pytest

from .conftest import ROOT

pytestmark = pytest.mark.slow

DRAWS_CI = 1
DRAWS = int(os.environ.get("WETCLUTCH_DRAWS", DRAWS_CI))


def _run(friction, seed: int, threads: int) -> dict:
    env = {**os.environ, **{k: str(threads) for k in ("OPENBLAS_NUM_THREADS",
                                                       "OMP_NUM_THREADS", "MKL_NUM_THREADS")}}
    out = subprocess.run([sys.executable, str(ROOT / "tests" / "gap_determinism_run.py"),
                          str(friction), str(seed)], capture_output=True, text=True, env=env,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def unperturbed(pooled_fit_file):
    return _run(pooled_fit_file, -1, 1)


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("seed", range(DRAWS))
def test_round_off_and_threads_leave_the_conclusions(unperturbed, pooled_fit_file, seed,
                                                     threads):
    got = _run(pooled_fit_file, seed, threads)
    for key in ("added", "discovered", "ambiguous"):
        assert got[key] == unperturbed[key], (key, got[key], unperturbed[key])
    # the same path: each fit stops at a relative change of its cost of 1e-8 (least_squares'
    # ftol), which moves the gap, the cost's square root, by ~5e-9 per fit; 1e-6 allows for
    # the path's tens of fits, and a changed path moves it by far more
    assert got["gap_final"] == pytest.approx(unperturbed["gap_final"], rel=1e-6)
