"""Paths to follow: a CSV ``x,y[,psi]`` or a YAML list of waypoints, as a polyline with arclength.

Ground frame I, metres. In a CSV psi is in radians (the unit of a run's CSV, which is a
valid path: its t and other columns are ignored). In YAML, waypoints are ``[x, y]``,
``[x, y, psi]`` or ``{x: .., y: .., psi: ..}`` with psi in DEGREES (like ``--initial``).
Errors are :class:`~wheelsim.errors.PathFileError` naming the file, line and field.
"""

from __future__ import annotations

import bisect
import functools
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import PathFileError
from ..model import textfile
from ..model.yamlfile import line_of, parse_yaml, read_text

MAX_POINTS = 1_000_000
"""Most points a path may have."""


@dataclass(frozen=True, eq=False)
class Path:
    """A polyline in the ground frame.

    Attributes:
        source: the file it came from.
        xy: (P, 2) points, m, consecutive duplicates removed.
        psi: (P,) headings at the points, rad (unwrapped), or None when the path gives none.
        s: (P,) arclength at each point, m (s[0] = 0).
    """

    source: str
    xy: np.ndarray
    psi: np.ndarray | None
    s: np.ndarray

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @property
    def closed(self) -> bool:
        return bool(np.hypot(*(self.xy[-1] - self.xy[0])) < 1e-9 * max(1.0, self.length))

    def segment(self, s: float) -> int:
        """Index i of the segment [s_i, s_i+1] holding arclength s (clamped to the path)."""
        # bisect on a list: a control step calls this a few times, and numpy's per-call
        # overhead would be most of its cost
        i = bisect.bisect_right(self._s_list, s) - 1
        return min(max(i, 0), len(self._s_list) - 2)

    @functools.cached_property
    def _s_list(self) -> list[float]:
        return [float(x) for x in self.s]

    def at(self, s: float) -> tuple[tuple[float, float], float | None]:
        """The point (x, y) at arclength s (clamped to the path) and the heading there, rad (or None)."""
        s = min(max(s, 0.0), self.length)
        i = self.segment(s)
        s0, s1 = self._s_list[i], self._s_list[i + 1]
        f = (s - s0) / (s1 - s0) if s1 > s0 else 0.0
        (x0, y0), (x1, y1) = self._xy_list[i], self._xy_list[i + 1]
        psi = None if self.psi is None else float(self.psi[i] + f * (self.psi[i + 1] - self.psi[i]))
        return (x0 + f * (x1 - x0), y0 + f * (y1 - y0)), psi

    @functools.cached_property
    def _xy_list(self) -> list[tuple[float, float]]:
        return [(float(x), float(y)) for x, y in self.xy]

    def tangent(self, s: float) -> tuple[float, float]:
        """Unit direction (2,) of the segment at arclength s."""
        i = self.segment(min(max(s, 0.0), self.length))
        (x0, y0), (x1, y1) = self._xy_list[i], self._xy_list[i + 1]
        n = math.hypot(x1 - x0, y1 - y0)
        return (x1 - x0) / n, (y1 - y0) / n

    def tightest_turn(self, lookahead: float) -> tuple[float, np.ndarray]:
        """The smallest radius (m) of the circle through path points at s - L, s, s + L, and where.

        Pure pursuit with lookahead L asks for about this curvature where the path turns
        (at a sharp corner exactly: the circle through the points a lookahead before and after).
        inf for a straight path.
        """
        if self.length <= 2 * lookahead:
            return math.inf, self.xy[0]
        s = np.arange(lookahead, self.length - lookahead, lookahead / 10.0)
        a = np.array([self.at(float(x) - lookahead)[0] for x in s])
        b = np.array([self.at(float(x))[0] for x in s])
        c = np.array([self.at(float(x) + lookahead)[0] for x in s])
        ab, bc, ca = (np.linalg.norm(p - q, axis=1) for p, q in ((a, b), (b, c), (c, a)))
        cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            radius = np.where(cross > 1e-12 * lookahead**2, ab * bc * ca / (2 * cross), np.inf)
        k = int(np.argmin(radius))
        return float(radius[k]), b[k]


def make_path(xy: Any, psi: Any = None, source: str = "path") -> Path:
    """A Path from points (P, 2) in m and optional headings (P,) in rad (API use)."""
    pts = np.asarray(xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
        raise PathFileError(f"expected finite (P, 2) points, got shape {pts.shape}", source=source)
    heading = None if psi is None else np.asarray(psi, dtype=float)
    if heading is not None and (heading.shape != (len(pts),) or not np.all(np.isfinite(heading))):
        raise PathFileError("psi needs one finite heading per point", source=source)
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    pts = pts[keep]
    heading = None if heading is None else np.unwrap(heading[keep])
    if len(pts) < 2:
        raise PathFileError("a path needs at least two distinct points", source=source,
                            hint="a run whose robot did not move is no path")
    if len(pts) > MAX_POINTS:
        raise PathFileError(f"{len(pts):,} points; at most {MAX_POINTS:,}", source=source)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    return Path(source, pts, heading, s)


def load_path(path: str | os.PathLike[str]) -> Path:
    """Read a path file: ``.csv`` (header with x, y and optionally psi) or ``.yaml``/``.yml``."""
    source = textfile.file_path(path, PathFileError, "path file")
    if source.lower().endswith((".yaml", ".yml")):
        return _yaml_path(source)
    return _csv_path(source)


MAX_CSV_BYTES = 256 << 20
"""Largest path CSV read (a run's CSV of a million rows is ~200 MB)."""


def _csv_path(source: str) -> Path:
    text = textfile.read_text(source, PathFileError, "path file", MAX_CSV_BYTES)
    lines = text.splitlines()
    if not lines:
        raise PathFileError("file is empty", source=source, hint="a header x,y[,psi] and one row per point")
    header = [h.strip() for h in lines[0].split(",")]
    if "x" not in header or "y" not in header:
        raise PathFileError(f"the header {lines[0].strip()!r} has no x and y columns", source=source, line=1,
                            hint="a path CSV starts with x,y or x,y,psi (a run's CSV works too)")
    for name in ("x", "y", "psi"):
        if header.count(name) > 1:
            raise PathFileError(f"column {name!r} appears {header.count(name)} times", source=source, line=1,
                                hint="one x, one y and at most one psi column")
    names = ["x", "y"] + (["psi"] if "psi" in header else [])
    cols = [header.index(name) for name in names]
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(header):
            raise PathFileError(f"row has {len(cells)} values, the header has {len(header)}", source=source, line=i)
        try:
            values = [textfile.number(cells[c]) for c in cols]
        except ValueError:
            bad = next(cells[c] for c in cols if not textfile.is_number(cells[c]))
            raise PathFileError(f"{bad.strip()!r} is not a number", source=source, line=i) from None
        if not all(math.isfinite(v) for v in values):
            name = next(n for n, v in zip(names, values) if not math.isfinite(v))
            raise PathFileError(f"{name} = {cells[cols[names.index(name)]].strip()} is not finite", source=source,
                                line=i)
        rows.append(values)
    if not rows:
        raise PathFileError("no points after the header", source=source, line=2)
    data = np.array(rows)
    return make_path(data[:, :2], data[:, 2] if data.shape[1] == 3 else None, source)


def _yaml_path(source: str) -> Path:
    data, lines = parse_yaml(read_text(source, PathFileError, "path"), source, PathFileError)
    if not isinstance(data, list):
        raise PathFileError("a YAML path is a list of waypoints", source=source, line=line_of(lines, ()),
                            hint="e.g. - [0, 0]  or  - {x: 1, y: 0, psi: 90}   (psi in degrees)")
    points: list[list[float]] = []
    headings: list[float | None] = []
    for i, item in enumerate(data):
        line = line_of(lines, (i,))

        def fail(message: str, hint: str | None = None, i: int = i, line: int | None = line) -> PathFileError:
            return PathFileError(message, source=source, field=f"[{i}]", line=line, hint=hint)

        if isinstance(item, dict):
            unknown = set(item) - {"x", "y", "psi"}
            if unknown:
                raise fail(f"unknown key {sorted(unknown)[0]!r}", hint="waypoint keys are x, y, psi")
            values: list[Any] = [item.get("x"), item.get("y")] + ([item["psi"]] if "psi" in item else [])
        elif isinstance(item, list):
            values = list(item)
        else:
            raise fail("a waypoint is [x, y], [x, y, psi] or {x: .., y: .., psi: ..}")
        if len(values) not in (2, 3) or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in values):
            raise fail(f"a waypoint needs numbers x, y (and psi in degrees), got {item!r}")
        numbers = [float(v) for v in values]
        if not all(math.isfinite(v) for v in numbers):
            raise fail("a waypoint value is not finite")
        points.append(numbers[:2])
        headings.append(math.radians(numbers[2]) if len(numbers) == 3 else None)
    if not points:
        raise PathFileError("the path has no waypoints", source=source)
    given = [h is not None for h in headings]
    if any(given) and not all(given):
        i = given.index(False)
        raise PathFileError("psi is given for some waypoints but not this one", source=source, field=f"[{i}]",
                            line=line_of(lines, (i,)), hint="give psi for every waypoint or for none")
    return make_path(points, headings if all(given) else None, source)
