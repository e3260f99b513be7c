"""A progress bar on stderr for long work; silent with ``quiet`` or when stderr is no terminal."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator, Sized
from typing import TypeVar

T = TypeVar("T")


def progress(items: Iterable[T], label: str, *, quiet: bool = False,
             total: int | None = None) -> Iterator[T]:
    """Yield ``items``, drawing ``label [#####     ] 5/10 3.2 s`` on a terminal."""
    stream = sys.stderr
    show = not quiet and stream.isatty()
    n = total if total is not None else (len(items) if isinstance(items, Sized) else None)
    start = time.monotonic()
    for i, item in enumerate(items, 1):
        yield item
        if show:
            done = f"{i}/{n}" if n else str(i)
            bar = "#" * int(20 * i / n) if n else ""
            stream.write(f"\r{label} [{bar:<20}] {done} {time.monotonic() - start:.1f} s")
            stream.flush()
    if show:
        stream.write("\n")
