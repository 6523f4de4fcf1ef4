"""Thin what is drawn to what the pixels can show, so drawing costs the same at any N.

Three reductions, all pure numpy and all returning row indices (increasing, first and last
row always kept) so the caller can take any column of the kept rows:

- :func:`path_rows`: a polyline in pixels (the path, the trail) kept to within ``tol``
  pixels of the full one. First a grid pass (cells of side tol/(2 sqrt 2); of each run of
  consecutive points in one cell only its first and last are kept: every dropped point is in
  the cell of a kept segment's two ends, so within tol/2 of it), linear in N and done in
  chunks so memory stays bounded; then Ramer-Douglas-Peucker at tol/2 on what is left, which
  drops the points of straight and gently curved stretches. Total error <= tol.
- :func:`path_pieces`: what the PNG and the GIF draw of a run's path. The same grid pass,
  then every segment that only goes where the pieces kept before it went is dropped (a
  bitmap of the picture's cells at a tenth of a pixel), then RDP on what is left. A path
  that retraces itself (a circle driven 5,000 times) keeps its first lap and not the others,
  so what is drawn is bounded by the picture, not by N: within 1 px of the full path.
- :func:`column_rows`: time series for panels W pixels wide: in every pixel column the first,
  last, lowest and highest row of each series, so the drawn line covers exactly the range of
  values the full line covers in that column (extremes kept), at most 4 W rows per series.

Both are what :mod:`plot`, :mod:`animate` and :mod:`html` draw; a property test compares
the kept polyline with the full one (tests/test_pictures.py).
"""

from __future__ import annotations

import math

import numpy as np

CHUNK = 1 << 16
"""Rows processed at once by the linear passes: their temporaries are a few arrays of this
many rows (about 2 MB at most), so a picture of a long run holds no copy of a column of it
(at 1 << 20 rows, the PNG of a 600,000-step run held 30 MB of them at once)."""
GRID_TRIAL = 1 << 20
""":func:`path_pieces` skips its grid pass when the first this many rows keep most of theirs
(steps longer than a cell); a number of rows of its own, so the choice does not follow
:data:`CHUNK`."""
RDP_WINDOW = 128
"""Ramer-Douglas-Peucker starts from segments of this many points (see :func:`_rdp`)."""
RETRACE_CELL = 0.1
"""Side (px) of the cells :func:`path_pieces` uses to tell a stretch it has drawn already."""
RETRACE_SPACING = 0.4
"""Samples (px) along each segment for that test."""
MAX_CELLS = 1 << 25
"""Most cells of that test's bitmap (32 MiB); a larger picture gets coarser cells."""
RETRACE_CHUNK = 1 << 16
"""Segments sampled at once (see :func:`_first_visits`)."""
RETRACE_PART = 2048
"""Samples not yet covered that are tested at once: a stretch drawn in one part covers its
retracing in the next (a part is 512 px of path: within one, laps are told apart by exact cells)."""
RETRACE_BOUND = 2 * math.sqrt(2) * RETRACE_CELL + RETRACE_SPACING / 2
"""What dropping retraced segments adds to a stretch's error, px (0.48): see :func:`path_pieces`."""
GAP_FILL = 8
"""Runs of at most this many dropped segments between drawn ones are drawn anyway (no breaks
every few pixels along a stretch drawn for the first time)."""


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


def _grid_rows_scaled(xy: np.ndarray, scale: float, cell: float) -> np.ndarray | None:
    """:func:`_grid_rows` of ``xy * scale``, computed chunk by chunk (no scaled copy of the
    path); None when the first :data:`GRID_TRIAL` rows keep most of theirs (steps longer
    than a cell: the pass would only cost time), meaning every row."""
    n = len(xy)
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    trial = n > GRID_TRIAL  # then count the changes between rows 0 .. GRID_TRIAL before going on
    changes = 0
    for start in range(0, n, CHUNK):
        stop = min(n, start + CHUNK + 1)
        cx = np.floor(np.asarray(xy[start:stop, 0], float) * (scale / cell))
        cy = np.floor(np.asarray(xy[start:stop, 1], float) * (scale / cell))
        change = np.flatnonzero((cx[1:] != cx[:-1]) | (cy[1:] != cy[:-1])) + start
        if trial:
            changes += int(np.searchsorted(change, GRID_TRIAL))  # row -> row + 1 changes, row < GRID_TRIAL
            if stop > GRID_TRIAL:
                if changes > 0.4 * (GRID_TRIAL + 1):
                    return None
                trial = False
        keep[change] = True
        keep[change + 1] = True
    return np.flatnonzero(keep)


def _bounds(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest x and y of points (N, 2), in chunks: ((2,), (2,))."""
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for start in range(0, len(xy), CHUNK):
        for j in (0, 1):
            column = np.ascontiguousarray(xy[start: start + CHUNK, j], dtype=float)
            lo[j], hi[j] = min(lo[j], float(column.min())), max(hi[j], float(column.max()))
    return lo, hi


def _rdp(px: np.ndarray, tol: float, fixed: np.ndarray | None = None) -> np.ndarray:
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
    if fixed is not None:
        keep |= fixed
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


def _first_visits(xy: np.ndarray, rows: np.ndarray | None, scale: float, origin: np.ndarray, shape: tuple[int, int],
                  cell: float, spacing: float) -> np.ndarray:
    """Which segments rows[i] -> rows[i+1] of the path (xy in m, ``scale`` px per m; rows
    None: every row) reach somewhere no segment kept before them has: (len(rows) - 1,) bool.

    Each segment is tested at samples ``spacing`` px apart or closer. A sample is new when
    its cell (of side ``cell`` px, in a bitmap of ``shape`` cells whose first cell starts at
    ``origin`` m) is not marked; a segment with a new sample is kept, and marks the cells
    along it (every 2 cells) with their 8 neighbours. Only kept segments mark, so no chain
    of dropped samples can drift: every dropped sample is within 2 sqrt(2) ``cell`` px of a
    kept segment. Samples are tested in order a part at a time (:data:`RETRACE_PART`), so a
    stretch kept in one part covers its retracing in the next; within a part only the first
    sample in each cell keeps its segment. Linear in the samples, chunked.
    """
    nseg = (len(xy) if rows is None else len(rows)) - 1
    keep = np.zeros(max(nseg, 0), bool)
    ny = shape[1]
    seen = np.zeros(shape[0] * ny, bool)
    step = spacing / cell  # sample spacing in cells
    x, y = xy[:, 0], xy[:, 1]
    f = scale / cell
    for a in range(0, nseg, RETRACE_CHUNK):
        b = min(nseg, a + RETRACE_CHUNK)
        r = slice(a, b + 1) if rows is None else rows[a: b + 1]
        px, py = (x[r] - origin[0]) * f, (y[r] - origin[1]) * f  # in cells, from the bitmap's origin
        dx, dy = px[1:] - px[:-1], py[1:] - py[:-1]
        m = b - a
        k = max(1, math.ceil(math.sqrt(float(np.max(dx * dx + dy * dy))) / step))
        if k <= 8:
            # every segment sampled at the same k fractions, straight into int32 cell indices
            # (what the bitmap needs; 2^25 cells fit), sample j of the chunk in segment j // k
            ix = np.empty((m + 1, k), np.int32)
            iy = np.empty((m + 1, k), np.int32)
            for j in range(k):
                ix[:m, j] = px[:-1] + (j / k) * dx if j else px[:-1]
                iy[:m, j] = py[:-1] + (j / k) * dy if j else py[:-1]
            ix[m], iy[m] = px[-1], py[-1]  # the segment's last end (a sample only at the path's end)
            tail = k if b == nseg else 0
            ix, iy = ix.ravel()[: m * k + (1 if tail else 0)], iy.ravel()[: m * k + (1 if tail else 0)]
            seg = None
        else:  # long jumps: each segment its own number of samples
            c = np.maximum(1, np.ceil(np.hypot(dx, dy) / step)).astype(np.int64)
            seg = np.repeat(np.arange(m), c)
            frac = (np.arange(seg.size) - np.repeat(np.cumsum(c) - c, c)) / c[seg]
            qx, qy = px[:-1][seg] + frac * dx[seg], py[:-1][seg] + frac * dy[seg]
            if b == nseg:  # the path's last point is a sample of its last segment
                qx, qy, seg = np.r_[qx, px[-1]], np.r_[qy, py[-1]], np.r_[seg, m - 1]
            ix, iy = qx.astype(np.int32), qy.astype(np.int32)
        # within [1, shape - 2] (the bitmap's margin of one cell), also for a point beyond ``limits``
        np.clip(ix, 1, shape[0] - 2, out=ix)
        np.clip(iy, 1, ny - 2, out=iy)
        ids = ix * np.int32(ny) + iy
        new = np.flatnonzero(~seen[ids])
        while new.size:
            part = new[:RETRACE_PART]
            new = new[RETRACE_PART:]
            part = part[~seen[ids[part]]]
            if part.size == 0:
                continue
            _, first = np.unique(ids[part], return_index=True)  # the first sample in each new cell
            where = part[first]
            kept = np.unique(np.minimum(where // k, m - 1) if seg is None else seg[where])
            keep[kept + a] = True
            _mark(seen, ny, px[kept], py[kept], dx[kept], dy[kept])
    return keep


def _mark(seen: np.ndarray, ny: int, x: np.ndarray, y: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> None:
    """Mark in ``seen`` the cells along segments (x, y) -> (x + dx, y + dy) (in cells) and their 8 neighbours."""
    c = np.maximum(1, np.ceil(np.hypot(dx, dy) / 2.0)).astype(np.int64)  # a point every 2 cells, ends included
    seg = np.repeat(np.arange(len(c)), c + 1)
    frac = (np.arange(seg.size) - np.repeat(np.cumsum(c + 1) - (c + 1), c + 1)) / c[seg]
    ix = np.clip((x[seg] + frac * dx[seg]).astype(np.int64), 1, len(seen) // ny - 2)
    ids = ix * ny + np.clip((y[seg] + frac * dy[seg]).astype(np.int64), 1, ny - 2)
    for offset in (-ny - 1, -ny, -ny + 1, -1, 0, 1, ny - 1, ny, ny + 1):
        seen[ids + offset] = True


def _fill_gaps(keep: np.ndarray, longest: int) -> np.ndarray:
    """``keep`` with every run of at most ``longest`` False values between True ones set True."""
    if keep.size == 0:
        return keep
    edges = np.flatnonzero(np.diff(np.r_[1, keep.astype(np.int8), 1]))
    starts, ends = edges[0::2], edges[1::2]  # runs of False: [start, end)
    short = ((ends - starts) <= longest) & (ends < keep.size)
    length = (ends - starts)[short]
    out = keep.copy()
    out[np.repeat(starts[short] - np.cumsum(length) + length, length) + np.arange(int(length.sum()))] = True
    return out


def path_pieces(xy: np.ndarray, scale: float, tol: float = 0.5,
                limits: tuple[float, float, float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Rows of a path to draw, and where the drawn line breaks, so that drawing costs what the pixels can show.

    Args:
        xy: (N, 2) points in m (read in chunks; not copied).
        scale: pixels per metre of the picture.
        tol: the error of the reduction of each stretch, in px (as :func:`path_rows`).
        limits: (xmin, xmax, ymin, ymax) in m that hold every point (the picture's axes),
            if the caller knows them; else they are found.

    Returns:
        rows: (M,) increasing indices, 0 and N-1 included.
        breaks: (M-1,) bool, True where the segment rows[i] -> rows[i+1] is not drawn: the
        path there goes over ground it has drawn already (a lap retraced).

    Every point of the full path lies within ``tol`` + 2 sqrt(2) c + s/2 px of the drawn
    pieces (c = :data:`RETRACE_CELL`, s = :data:`RETRACE_SPACING`: 0.98 px at tol 0.5),
    and of the pieces drawn up to its own time, so a trail drawn row by row (the GIF) is
    right at every frame. Three passes: the grid pass of :func:`path_rows` (linear, chunked);
    segments that only go where a kept segment went are dropped (:func:`_first_visits`:
    linear, a bitmap of the picture's cells); then Ramer-Douglas-Peucker at tol/2 on the
    kept pieces, whose size is bounded by the picture's cells, not by N.
    """
    n = len(xy)
    if n <= 2 or tol <= 0 or not scale > 0:
        return np.arange(n), np.zeros(max(n - 1, 0), bool)
    grid = _grid_rows_scaled(xy, scale, tol / (2.0 * math.sqrt(2.0)))
    lo, hi = _bounds(xy) if limits is None else (np.array(limits[0::2], float), np.array(limits[1::2], float))
    span = (hi - lo) * scale  # px
    cell = max(RETRACE_CELL, math.sqrt(float(span[0] + 3) * float(span[1] + 3) / MAX_CELLS))
    shape = (int(span[0] / cell) + 3, int(span[1] / cell) + 3)  # a margin of one cell all round
    origin = lo - cell / scale  # m
    count = n if grid is None else len(grid)
    keep = _fill_gaps(_first_visits(xy, grid, scale, origin, shape, cell, RETRACE_SPACING), GAP_FILL)
    vertex = np.zeros(count, bool)
    vertex[:-1] |= keep
    vertex[1:] |= keep
    vertex[0] = vertex[-1] = True
    idx = np.flatnonzero(vertex)
    # a segment between two kept vertices is drawn when they are neighbours and it was kept
    drawn = (np.diff(idx) == 1) & keep[idx[:-1]]
    # the ends of every piece stay: RDP may only drop points inside a piece
    ends = np.zeros(len(idx), bool)
    ends[0] = ends[-1] = True
    ends[:-1] |= ~drawn
    ends[1:] |= ~drawn
    rows = idx if grid is None else grid[idx]
    sub = _rdp(np.asarray(xy[rows], float) * scale, tol / 2.0, ends)
    out = rows[sub]
    # after RDP, a segment is drawn when no break lies between its ends
    broken = np.r_[0, np.cumsum(~drawn)]
    return out, broken[sub[1:]] != broken[sub[:-1]]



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
    # t increases, so each pixel column is a run of rows: its bounds by one search per column
    # (floor((t - t0) / span * columns), the last column taking t = tN), not a column per row;
    # the rows before each bound counted a chunk at a time (no (N,) array of positions)
    marks = np.arange(1, columns)
    inner = np.zeros(len(marks), np.int64)
    for start in range(0, n, CHUNK):
        inner += np.searchsorted((t[start: start + CHUNK] - t[0]) / span * columns, marks, side="left")
    bounds = np.r_[0, inner, n]
    picks = [bounds[:-1], bounds[1:] - 1]
    for start, stop in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True):
        if stop <= start:
            continue  # no row in this column
        block = v[start:stop]
        if not np.isfinite(block).all():
            block = np.where(np.isfinite(block), block, 0.0)
        picks.append(block.argmin(axis=0) + start)  # the first lowest and highest row of each series
        picks.append(block.argmax(axis=0) + start)
    keep = np.concatenate(picks)
    keep = keep[(keep >= 0) & (keep < n)]
    return np.unique(keep)


def _first_per_group(mask: np.ndarray, group: np.ndarray) -> np.ndarray:
    """The first row where ``mask`` holds in each run of equal ``group`` (every group has one)."""
    rows = np.flatnonzero(mask)
    g = group[rows]
    return rows[np.r_[True, g[1:] != g[:-1]]]
