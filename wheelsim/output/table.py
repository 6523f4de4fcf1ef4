"""Plain numeric tables as CSV (a header and rows of floats), written atomically and
byte-reproducibly (each number in its shortest round-trip form, like a run's CSV)."""

from __future__ import annotations

import os

import numpy as np

from .atomic import atomic_file
from .csvfile import CSV_BLOCK, format_rows


def write_table(path: str | os.PathLike[str], columns: list[str], rows: np.ndarray) -> str:
    """Write ``rows`` (m, len(columns)) under the header ``columns``; returns the path."""
    target = os.fspath(path)
    data = np.asarray(rows, float) + 0.0  # no "-0.0" cells
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(f"rows of shape {data.shape} do not match {len(columns)} columns")
    with atomic_file(target, "wb") as f:
        f.write((",".join(columns) + "\n").encode("ascii"))
        for r0 in range(0, len(data), CSV_BLOCK):
            f.write(format_rows(data[r0:r0 + CSV_BLOCK]))
    return target


def write_text(path: str | os.PathLike[str], text: str) -> str:
    """Write ``text`` (e.g. JSON) atomically; returns the path."""
    target = os.fspath(path)
    with atomic_file(target, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    return target
