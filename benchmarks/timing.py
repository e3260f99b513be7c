"""The one timer the benchmarks share: best wall time of repeated calls, in this process."""

import time


def best_of(func, repeats: int = 3):
    """(best wall time [s] over ``repeats`` calls, the last result)."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = func()
        best = min(best, time.perf_counter() - t0)
    return best, out
