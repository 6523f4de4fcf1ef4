"""Schedule files: YAML segments and CSV tables of wheel speeds, parsed and checked.

Three kinds of input (docs/design.md, The one path):

- a constant wheel-speed vector ``--omega`` (n,), rad/s, one per driven wheel in file order;
- a constant body twist ``--twist`` (u m/s, v m/s, r rad/s), turned into wheel speeds with
  M and refused (:class:`~wheelsim.errors.KinematicsError`) when the robot cannot make it;
- a schedule file: YAML segments or a CSV table.

YAML schedule: a list of segments (or a mapping with a ``segments:`` list), each::

    - {duration: 2.0, omega: [1.5, -1.5, 1.5, -1.5]}     # wheel speeds, rad/s, held
    - {duration: 1.0, twist: [0.2, 0.0, 0.5]}            # body twist (frame: body, default)
    - {duration: 3.0, twist: [0.3, 0.1, 0.0], frame: world}

A ``frame: world`` twist is (xdot m/s, ydot m/s, r rad/s) in the ground frame: the robot's
centre moves on a straight ground line at constant velocity while it turns at r. With
r = 0 that is a constant body twist (the ground velocity rotated into the heading at the
segment's start). With r != 0 the body twist must turn against the heading; wheel speeds
are still held over each step, chosen so that the *exact* integrator lands on the ground
line at every t_k (per step, (u, v) = R(-psi_mid) (xdot, ydot) / sinc(r dt / 2), with
psi_mid the heading at mid-step). ``euler`` and ``rk4`` integrate the same held speeds,
so they come close to the line, not onto it.

Every segment's duration must be a whole number of steps of dt (to 1e-9 relative): a
speed change between grid points would not be a held step.

CSV schedule: a header ``t,<wheel names>`` (any order; every driven wheel once), rows of
time (s, starting at 0, strictly increasing) and wheel speeds (rad/s). ``hold`` (default):
the speeds of row i apply from t_i until t_{i+1}, and each step takes the speeds in force
at its start t_k. ``linear``: speeds vary linearly between rows; knot values are sampled
at every t_k (exact when the rows lie on the grid). A comment line ``# interpolate: linear``
sets the file's default; ``--interp`` overrides it. Other ``#`` lines and blank lines are
ignored. The schedule ends at its last row's time: a run may be shorter, never longer.

This module only reads and checks files; :mod:`wheelsim.simulation.plan` turns a schedule
into per-step wheel speeds. Errors are :class:`~wheelsim.errors.ScheduleError` naming the
file, the field (``segments[2].duration``, ``t``) and the line.
"""


from __future__ import annotations

import difflib
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Literal, Union

import numpy as np

from ..errors import ScheduleError
from ..model import textfile
from ..model.yamlfile import Path, line_of, parse_yaml, read_text

Frame = Literal["body", "world"]
SEGMENT_KEYS = ("duration", "omega", "twist", "frame", "steer")


@dataclass(frozen=True)
class Segment:
    """One YAML segment: held wheel speeds (n,) rad/s, or a twist (3,) in ``frame``.

    ``field`` and ``line`` say where it came from, for errors found later (wheel counts,
    infeasible twists, durations off the grid).
    """

    duration: float
    omega: tuple[float, ...] | None = None
    twist: tuple[float, float, float] | None = None
    frame: Frame = "body"
    field: str = ""
    line: int | None = None
    steer: tuple[float, ...] | None = None
    """Steering angles of the steered wheels (degrees, file order), with ``omega`` only."""


@dataclass(frozen=True)
class SegmentSchedule:
    """A YAML schedule: segments one after another from t = 0."""

    source: str
    segments: tuple[Segment, ...]

    @property
    def duration(self) -> float:
        """Total length, s."""
        return math.fsum(s.duration for s in self.segments)


@dataclass(frozen=True)
class TableSchedule:
    """A CSV schedule: times (m,) s from 0, strictly increasing; speeds (m, c) rad/s.

    ``columns`` are the wheel names of the header in file order; ``interp`` is ``hold``
    or ``linear``.
    """

    source: str
    times: np.ndarray
    columns: tuple[str, ...]
    values: np.ndarray
    interp: Literal["hold", "linear"] = "hold"
    header_line: int = 1
    last_line: int = 2
    row_lines: tuple[int, ...] = ()
    """The file line of each row, for errors about one row."""

    @property
    def duration(self) -> float:
        """Time of the last row, s."""
        return float(self.times[-1])


Schedule = Union[SegmentSchedule, TableSchedule]
# --------------------------------------------------------------------------------------
# schedule files


MAX_CSV_BYTES = 256 << 20
"""Largest CSV schedule read (a million rows of four wheels is about 40 MB)."""


def load_schedule(path: str | os.PathLike[str], interp: str | None = None) -> Schedule:
    """Read a schedule file: ``.csv`` is a table, anything else YAML segments.

    ``interp`` (``hold`` / ``linear``) overrides a CSV file's own setting; YAML segments
    are always held, so asking them for ``linear`` is refused.
    """
    source = textfile.file_path(path, ScheduleError, "schedule", "schedule")
    if source.lower().endswith(".csv"):
        # a recorded command table: ten minutes at 100 Hz is already over a YAML file's 1 MiB
        text = textfile.read_text(source, ScheduleError, "schedule", MAX_CSV_BYTES)
        return parse_csv_schedule(text, source, interp)
    text = read_text(source, ScheduleError, "schedule")
    if interp not in (None, "hold"):
        raise ScheduleError("YAML segments hold their speeds; linear interpolation applies to CSV schedules",
                            source=source, hint="write the schedule as a CSV table or drop --interp")
    return parse_yaml_schedule(text, source)


def parse_yaml_schedule(text: str, source: str = "<schedule>") -> SegmentSchedule:
    """YAML text -> SegmentSchedule, checking every key, type and sign with its line."""
    data, lines = parse_yaml(text, source, ScheduleError)
    prefix: Path = ()
    if isinstance(data, dict) and "wheels" in data and "segments" not in data:
        raise ScheduleError("this looks like a robot file (it has wheels:), not a schedule", source=source, line=1,
                            hint="give the robot file as the robot, and a schedule (segments with durations) "
                                 "with --schedule")
    if isinstance(data, dict):
        extra = sorted(set(data) - {"segments", "description"})
        if extra:
            raise ScheduleError(f"unknown key {extra[0]!r}", source=source, field=extra[0],
                                line=line_of(lines, (extra[0],)), hint="a schedule has 'segments' (and 'description')")
        if "segments" not in data:
            raise ScheduleError("required key 'segments' is missing", source=source, line=1,
                                hint="segments: [{duration: 2, omega: [1, 1]}, ...]")
        prefix, data = ("segments",), data["segments"]
    if not isinstance(data, list) or not data:
        raise ScheduleError("a schedule is a non-empty list of segments", source=source, field="segments",
                            line=line_of(lines, prefix) or 1,
                            hint="- {duration: 2.0, omega: [1.5, -1.5]}  or  - {duration: 1, twist: [0.2, 0, 0]}")
    segments = [_segment(item, prefix + (i,), i, lines, source) for i, item in enumerate(data)]
    return SegmentSchedule(source, tuple(segments))


def _segment(item: Any, path: Path, index: int, lines: dict[Path, int], source: str) -> Segment:
    name = f"segments[{index}]"

    def fail(message: str, key: str | None = None, hint: str | None = None) -> ScheduleError:
        where = path + ((key,) if key else ())
        return ScheduleError(message, source=source, field=name + (f".{key}" if key else ""),
                             line=line_of(lines, where), hint=hint)

    if not isinstance(item, dict):
        raise fail("a segment is a mapping like {duration: 2.0, omega: [...]}")
    for key in item:
        if key not in SEGMENT_KEYS:
            close = {"t": "duration", "time": "duration", "dt": "duration", "speeds": "omega", "w": "omega",
                     "wheels": "omega", "velocity": "twist", "zeta": "twist"}.get(key)
            close = close or next(iter(difflib.get_close_matches(str(key), SEGMENT_KEYS, n=1)), None)
            raise fail(f"unknown key {key!r}", key,
                       f"did you mean {close!r}?" if close else "known keys: " + ", ".join(SEGMENT_KEYS))
    if "duration" not in item:
        raise fail("required key 'duration' is missing", hint="the segment's length in seconds")
    duration = item["duration"]
    if not _is_number(duration):
        raise fail(f"expected a number of seconds, got {duration!r}", "duration")
    if not math.isfinite(duration) or duration <= 0:
        raise fail(f"must be a positive number of seconds, got {duration!r}", "duration")
    has_omega, has_twist = "omega" in item, "twist" in item
    if has_omega == has_twist:
        raise fail("a segment needs exactly one of 'omega' (wheel speeds) or 'twist' (u, v, r)"
                   if not has_omega else "give either 'omega' or 'twist', not both")
    frame = item.get("frame", "body")
    if "frame" in item and not has_twist:
        raise fail("'frame' applies to a twist; wheel speeds have no frame", "frame")
    if frame not in ("body", "world"):
        raise fail(f"{frame!r} is not 'body' or 'world'", "frame")
    key = "omega" if has_omega else "twist"
    values = item[key]
    if not isinstance(values, list) or not values:
        raise fail(f"expected a list of numbers, got {values!r}", key,
                   "e.g. [1.5, -1.5, 1.5, -1.5]" if has_omega else "e.g. [0.2, 0.0, 0.5] (u m/s, v m/s, r rad/s)")
    for j, value in enumerate(values):
        if not _is_number(value) or not math.isfinite(value):
            raise ScheduleError(f"expected a finite number, got {value!r}", source=source,
                                field=f"{name}.{key}[{j}]", line=line_of(lines, path + (key, j)))
    if has_twist and len(values) != 3:
        raise fail(f"a twist has 3 values (u, v, r), got {len(values)}", key)
    steer = item.get("steer")
    if "steer" in item:
        if not has_omega:
            raise fail("'steer' goes with 'omega'; a twist segment steers its wheels itself", "steer")
        if not isinstance(steer, list) or not steer:
            raise fail(f"expected a list of steering angles in degrees, got {steer!r}", "steer")
        for j, value in enumerate(steer):
            if not _is_number(value) or not math.isfinite(value):
                raise ScheduleError(f"expected a finite angle in degrees, got {value!r}", source=source,
                                    field=f"{name}.steer[{j}]", line=line_of(lines, path + ("steer", j)))
    numbers = tuple(float(v) for v in values)
    return Segment(float(duration), numbers if has_omega else None, numbers if has_twist else None,  # type: ignore[arg-type]
                   frame, name, line_of(lines, path), None if steer is None else tuple(float(v) for v in steer))


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


_INTERP_DIRECTIVE = re.compile(r"^#\s*interp(?:olate|olation)?\s*[:=]\s*(\S+)\s*$", re.IGNORECASE)


def parse_csv_schedule(text: str, source: str = "<schedule>", interp: str | None = None) -> TableSchedule:
    """CSV text -> TableSchedule (header ``t,<wheel names>``, times from 0, increasing)."""
    if interp not in (None, "hold", "linear"):
        raise ScheduleError(f"unknown interpolation {interp!r}", source="interp", hint="choose hold or linear")
    file_interp = None
    header: list[str] | None = None
    header_line = 0
    times: list[float] = []
    rows: list[list[float]] = []
    row_lines: list[int] = []
    last_line = 0
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            m = _INTERP_DIRECTIVE.match(line)
            if m:
                file_interp = m.group(1).lower()
                if file_interp not in ("hold", "linear"):
                    raise ScheduleError(f"interpolation {m.group(1)!r} is not hold or linear", source=source,
                                        field="interpolate", line=number)
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header, header_line = cells, number
            _check_header(header, source, number)
            continue
        if len(cells) != len(header):
            raise ScheduleError(f"row has {len(cells)} values, the header has {len(header)} columns",
                                source=source, line=number, hint="header: " + ",".join(header))
        values = []
        for name, cell in zip(header, cells):
            try:
                value = textfile.number(cell)
            except ValueError:
                raise ScheduleError(f"{cell!r} is not a number", source=source, field=name, line=number) from None
            if not math.isfinite(value):
                raise ScheduleError(f"{cell!r} is not finite", source=source, field=name, line=number)
            values.append(value)
        t = values[0]
        if not times and t != 0.0:
            raise ScheduleError(f"the first row must be at t = 0, not {cell_text(t)}", source=source,
                                field="t", line=number, hint="times are seconds from the start of the run")
        if times and t <= times[-1]:
            raise ScheduleError(f"time {cell_text(t)} s does not increase (previous row: {cell_text(times[-1])} s)",
                                source=source, field="t", line=number,
                                hint="rows must be in strictly increasing time")
        times.append(t)
        rows.append(values[1:])
        row_lines.append(number)
        last_line = number
    if header is None:
        raise ScheduleError("no header line", source=source, line=1, hint="start with t,<wheel names>")
    if len(times) < 2:
        raise ScheduleError(f"needs at least two rows (a start and an end time), found {len(times)}",
                            source=source, line=last_line or header_line,
                            hint="the last row's time is the end of the schedule")
    mode = interp or file_interp or "hold"
    return TableSchedule(source, np.array(times), tuple(header[1:]), np.array(rows, dtype=float),
                         mode, header_line, last_line, tuple(row_lines))  # type: ignore[arg-type]


def cell_text(value: float) -> str:
    return f"{value:g}"


def _check_header(header: list[str], source: str, line: int) -> None:
    if header[0] != "t":
        raise ScheduleError(f"the first column must be 't' (time, s), not {header[0]!r}", source=source,
                            field="t", line=line, hint="header: t,<wheel names>")
    if len(header) < 2:
        raise ScheduleError("no wheel columns after 't'", source=source, line=line,
                            hint="header: t,<wheel names>")
    seen = set()
    for name in header[1:]:
        if not name:
            raise ScheduleError("empty column name", source=source, line=line)
        if name in seen:
            raise ScheduleError(f"column {name!r} appears twice", source=source, field=name, line=line)
        seen.add(name)
