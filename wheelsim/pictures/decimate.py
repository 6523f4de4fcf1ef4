"""Thin what is drawn to what the pixels can show, so drawing costs the same at any N.

Two reductions, both pure numpy and both returning row indices (increasing, first and last
row always kept) so the caller can take any column of the kept rows:

- :func:`path_rows`: a polyline in pixels (the path, the trail) kept to within ``tol``
  pixels of the full one. First a grid pass (cells of side tol/(2 sqrt 2); of each run of
  consecutive points in one cell only its first and last are kept: every dropped point is in
  the cell of a kept segment's two ends, so within tol/2 of it), linear in N and done in
  chunks so memory stays bounded; then Ramer-Douglas-Peucker at tol/2 on what is left, which
  drops the points of straight and gently curved stretches. Total error <= tol.
- :func:`column_rows`: time series for panels W pixels wide: in every pixel column the first,
  last, lowest and highest row of each series, so the drawn line covers exactly the range of
  values the full line covers in that column (extremes kept), at most 4 W rows per series.

Both are what :mod:`plot`, :mod:`animate` and :mod:`html` draw; a property test compares
the kept polyline with the full one (tests/test_pictures.py).
"""

from __future__ import annotations

import math

import numpy as np

CHUNK = 1 << 20
"""Rows processed at once by the linear passes (bounds their temporary memory)."""
RDP_WINDOW = 128
"""Ramer-Douglas-Peucker starts from segments of this many points (see :func:`_rdp`)."""


def _grid_rows(px: np.ndarray, cell: float) -> np.ndarray:
    """Rows where the point's grid cell differs from the previous or next row's (plus the ends)."""
    n = len(px)
    if n <= 2:
        return np.arange(n)
    # a mask, not np.unique of the row lists: linear, and unique's sort or hash costs seconds at 1e6
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    for start in range(0, n, CHUNK):
        stop = min(n, start + CHUNK + 1)  # one row of overlap: the change test needs the next row
        cells = np.floor(px[start:stop] / cell)
        change = np.flatnonzero(np.any(cells[1:] != cells[:-1], axis=1)) + start  # row -> row + 1 changes cell
        keep[change] = True       # the last row of a run
        keep[change + 1] = True   # the first row of the next
    return np.flatnonzero(keep)


def _rdp(px: np.ndarray, tol: float) -> np.ndarray:
    """Ramer-Douglas-Peucker on (M, 2) points: indices kept so every point is within tol of the result.

    Level by level rather than segment by segment: each pass measures every unsettled point
    against the chord of its segment at once, splits every segment whose farthest point is
    beyond tol at that point, and settles the others. A few dozen numpy passes however many
    points are kept (a path of many laps keeps tens of thousands).
    """
    m = len(px)
    if m <= 2:
        return np.arange(m)
    keep = np.zeros(m, bool)
    keep[0] = keep[-1] = True
    # start from windows of RDP_WINDOW points: a few more points kept, and a few passes instead
    # of one per halving of the whole path (a path of many laps splits unevenly)
    keep[::RDP_WINDOW] = True
    todo = np.flatnonzero(~keep)  # points not yet kept nor settled, increasing
    while todo.size:
        k = np.flatnonzero(keep)
        seg = np.searchsorted(k, todo) - 1  # the kept point before each: its segment's start
        a, b = px[k[seg]], px[k[seg + 1]]
        d = b - a
        L2 = d[:, 0] ** 2 + d[:, 1] ** 2
        p = px[todo] - a
        # distance to the segment (not the infinite line): a path that doubles back is kept
        s = np.clip(np.where(L2 > 0, (p[:, 0] * d[:, 0] + p[:, 1] * d[:, 1]) / np.where(L2 > 0, L2, 1.0), 0.0), 0.0, 1.0)
        dist = np.hypot(p[:, 0] - s * d[:, 0], p[:, 1] - s * d[:, 1])
        starts = np.flatnonzero(np.r_[True, seg[1:] != seg[:-1]])
        worst = np.maximum.reduceat(dist, starts)
        group = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(todo)]))
        split = worst[group] > tol
        if not split.any():
            break
        # the first farthest point of each segment that splits is kept; its segment's points stay to do
        far = todo[_first_per_group(split & (dist == worst[group]), group)]
        keep[far] = True
        todo = todo[split & ~keep[todo]]
    return np.flatnonzero(keep)


def path_rows(px: np.ndarray, tol: float = 0.5) -> np.ndarray:
    """Rows of a polyline ``px`` (N, 2) in pixels to draw so the drawn line is within ``tol`` px of it.

    Every point of the full polyline lies within ``tol`` pixels of the polyline through the
    kept rows (distance to its nearest segment). Non-finite points are kept as they are (a
    caller refuses them before drawing). Returns increasing indices; 0 and N-1 included.
    """
    px = np.asarray(px, float)
    n = len(px)
    if n <= 2 or tol <= 0:
        return np.arange(n)
    rows = _grid_rows(px, tol / (2.0 * math.sqrt(2.0)))
    return rows[_rdp(px[rows], tol / 2.0)]


def column_rows(t: np.ndarray, values: np.ndarray, columns: int) -> np.ndarray:
    """Rows of time series to draw in a panel ``columns`` pixels wide, extremes kept.

    Args:
        t: (N,) increasing times.
        values: (N,) or (N, k) series sharing ``t``.
        columns: the panel's width in pixels (>= 1).

    Returns:
        Increasing row indices: in each pixel column (equal slices of [t0, tN]) the first,
        the last, and each series' lowest and highest row. At most 2 + 2k per column.
    """
    t = np.asarray(t, float)
    n = len(t)
    if n <= 4 * max(1, columns):
        return np.arange(n)
    v = np.asarray(values, float).reshape(n, -1)
    span = float(t[-1] - t[0])
    if not span > 0:
        return np.array([0, n - 1])
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    # in chunks, so temporaries stay bounded; a column cut by a chunk boundary keeps the
    # extremes of both pieces (a few rows more, never fewer)
    for start in range(0, n, CHUNK):
        stop = min(n, start + CHUNK)
        col = np.minimum(((t[start:stop] - t[0]) / span * columns).astype(np.int64), columns - 1)
        starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])  # first row of each occupied column
        ends = np.r_[starts[1:] - 1, stop - start - 1]
        keep[starts + start] = True
        keep[ends + start] = True
        colid = np.repeat(np.arange(len(starts)), ends - starts + 1)
        for j in range(v.shape[1]):
            s = v[start:stop, j]
            s = np.where(np.isfinite(s), s, 0.0)
            lo = np.minimum.reduceat(s, starts)
            hi = np.maximum.reduceat(s, starts)
            keep[_first_per_group(s == lo[colid], colid) + start] = True
            keep[_first_per_group(s == hi[colid], colid) + start] = True
    return np.flatnonzero(keep)


def _first_per_group(mask: np.ndarray, group: np.ndarray) -> np.ndarray:
    """The first row where ``mask`` holds in each run of equal ``group`` (every group has one)."""
    rows = np.flatnonzero(mask)
    g = group[rows]
    return rows[np.r_[True, g[1:] != g[:-1]]]
