"""Progress on stderr while a long command works: a bar per phase on a terminal, nothing when piped.

The library never prints: its long functions take a ``progress(done, total)`` callback
(:func:`wheelsim.output.csvfile.write_csv`, :func:`wheelsim.pictures.animate.write_gif`),
and the commands pass the ones made here. A phase without counts (the simulation, the PNG)
shows its name while it runs. Each line is cleared when its phase ends, so a finished run
leaves only its summary and warnings.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from typing import TextIO

WIDTH = 30
"""Characters of the bar."""
EVERY = 0.1
"""Seconds between redraws: a bar never costs more than a few writes a second."""


def enabled(stream: TextIO | None = None) -> bool:
    """Whether progress is shown: only when stderr is a terminal, and not with --quiet."""
    from .common import QUIET

    if QUIET[0]:
        return False
    stream = sys.stderr if stream is None else stream
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # a closed or unusual stream: stay quiet
        return False


def _clear(stream: TextIO) -> None:
    stream.write("\r\033[K")
    stream.flush()


def bar(label: str, unit: str = "", stream: TextIO | None = None) -> Callable[[int, int], None] | None:
    """A ``progress(done, total)`` callback drawing ``label [####....] done/total unit``, or None
    when stderr is not a terminal (the callers then skip reporting altogether)."""
    out = sys.stderr if stream is None else stream
    if not enabled(out):
        return None
    last = [0.0]

    def show(done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - last[0] < EVERY:
            return
        last[0] = now
        filled = WIDTH * done // max(total, 1)
        out.write(f"\r{label} [{'#' * filled}{'.' * (WIDTH - filled)}] {done:,}/{total:,}{' ' + unit if unit else ''}")
        if done >= total:
            _clear(out)
        out.flush()

    return show


@contextlib.contextmanager
def phase(label: str, stream: TextIO | None = None) -> Iterator[None]:
    """Show ``label ...`` on a terminal while the block runs, then clear the line."""
    out = sys.stderr if stream is None else stream
    if not enabled(out):
        yield
        return
    out.write(f"\r{label} ...")
    out.flush()
    try:
        yield
    finally:
        _clear(out)
