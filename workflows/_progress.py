"""A progress bar on stderr for long work (tqdm); silent with ``quiet`` or when stderr is no
terminal."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm import tqdm

T = TypeVar("T")


def progress(items: Iterable[T], label: str, *, quiet: bool = False,
             total: int | None = None) -> Iterator[T]:
    """Yield ``items``, drawing ``label: 50%|#####     | 5/10 [00:03<00:03]`` on a terminal.

    Parameters
    ----------
    items : iterable
        What to iterate over.
    label : str
        What the bar shows before it.
    quiet : bool, optional
        No bar at all.
    total : int, optional
        How many items there are (default: ``len(items)`` if it has a length; otherwise the
        bar shows only the count).

    Yields
    ------
    object
        Each item of ``items``, unchanged.
    """
    # tqdm (MPL-2.0/MIT, well kept) draws it: rate, time left, terminal width
    yield from tqdm(items, desc=label, total=total, file=sys.stderr, leave=True,
                    disable=quiet or not sys.stderr.isatty(), dynamic_ncols=True)


class Ticker:
    """A ``total``-step progress bar driven by a fraction: ``tick(0.4)`` draws up to 40 %, and
    :meth:`finish` completes it.

    Parameters
    ----------
    label : str
        What the bar shows before it.
    quiet : bool
        No bar at all.
    total : int, optional
        Steps of the bar (default 100).
    """

    def __init__(self, label: str, quiet: bool = False, total: int = 100) -> None:
        self._ticks = iter(progress(range(total), label, quiet=quiet, total=total))
        self._total = total
        self._done = 0

    def __call__(self, fraction: float) -> None:
        while self._done < int(self._total * fraction):
            next(self._ticks, None)
            self._done += 1

    def finish(self) -> None:
        """Draw the bar to its end."""
        for _ in self._ticks:
            pass


def ticker(label: str, quiet: bool = False, total: int = 100) -> Ticker:
    """A ``Ticker`` (``callback(fraction)`` for long library calls).

    Parameters
    ----------
    label : str
        What the bar shows before it.
    quiet : bool, optional
        No bar at all.
    total : int, optional
        Steps of the bar (default 100).
    """
    return Ticker(label, quiet, total)
