"""One BLAS thread for every benchmark, set before numpy loads its BLAS.

Import this module before numpy. On this 2-core machine with another job running, OpenBLAS's
second thread can make a 60,000 x 7 matrix-vector product 60x slower (spin-waiting for a busy
core), which would time the scheduler rather than the methods. Ours and the peers therefore all
run on one core; an explicit setting in the environment wins.
"""

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

THREADS = os.environ["OPENBLAS_NUM_THREADS"]
