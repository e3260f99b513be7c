"""The timer and the equal-accuracy tuning the benchmarks share, all in this process."""

import time
import warnings
from collections.abc import Callable, Iterable


def best_of(func, repeats: int = 3):
    """Best wall time of repeated calls.

    Parameters
    ----------
    func : callable
        Called without arguments.
    repeats : int
        Number of calls.

    Returns
    -------
    best : float
        The shortest wall time [s].
    out : object
        What the last call returned.
    """
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = func()
        best = min(best, time.perf_counter() - t0)
    return best, out


def first_within(ladder: Iterable, error: Callable[[object], float], target: float):
    """The first (cheapest) setting of ``ladder`` whose error meets ``target``.

    Both solvers of a comparison are tuned by this one rule, on ladders ordered from cheap to
    expensive, so neither is given a setting finer than it needs.

    Parameters
    ----------
    ladder : iterable
        Settings, cheapest first.
    error : callable
        ``error(setting) -> float``, in the unit of ``target``.
    target : float
        The accuracy wanted.

    Returns
    -------
    setting : object
        The first setting with ``error(setting) <= target``.
    err : float
        Its error.
    tried : list of (object, float)
        Every setting tried, with its error.

    Raises
    ------
    RuntimeError
        No setting of the ladder meets the target.
    """
    tried = []
    for setting in ladder:
        err = float(error(setting))
        tried.append((setting, err))
        if err <= target:
            return setting, err, tried
    raise RuntimeError(f"no setting meets {target:g}: tried {tried}")


def without_range_warnings(func: Callable, *args):
    """``func(*args)`` with the friction's range warnings silenced for that call only (a
    benchmark's deliberate extrapolation, not the later benchmarks' warnings)."""
    from wetclutch.simulate import FrictionRangeWarning  # the package after _threads' setup

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        return func(*args)
