"""Wheel-speed inputs -> wheel speeds and body twists per step.

Three kinds of input (DESIGN.md section 5):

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

Pure numpy apart from reading the file; errors are :class:`~wheelsim.errors.ScheduleError`
naming the file, the field (``segments[2].duration``, ``t``) and the line.
"""

from __future__ import annotations

import difflib
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Literal, Union

import numpy as np

from ..errors import KinematicsError, ScheduleError
from ..kinematics.drive import Drive
from ..kinematics.jacobian import Kinematics
from ..model.yamlfile import Path, line_of, parse_yaml, read_text
from .timegrid import GRID_TOL, MAX_STEPS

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


@dataclass(frozen=True)
class Inputs:
    """Wheel speeds and body twists ready to integrate.

    ``constant``: omega (n,) and twist (3,), the same at every step.
    ``hold``: omega (N, n) and twist (N, 3), row k held over [t_k, t_k+1).
    ``linear``: omega (N+1, n) and twist (N+1, 3), row k the value at t_k, linear between.
    twist = W omega for wheel-speed inputs; for twist inputs it is the given twist and
    omega = M twist.
    """

    omega: np.ndarray
    twist: np.ndarray
    steps: int
    mode: Literal["constant", "hold", "linear"]
    steer: np.ndarray | None = None
    """Steering angles (rad) of the steered wheels, rows like omega's; None: at rest."""


# --------------------------------------------------------------------------------------
# constant inputs


def constant_omega(kin: Kinematics, omega: Any, source: str = "--omega") -> Inputs:
    """Constant wheel speeds (n,) rad/s -> Inputs (steps left 0 for the caller to set)."""
    w = _vector(omega, len(kin.wheels), source, "wheel speeds (rad/s), one per driven wheel: "
                + ", ".join(kin.wheels))
    return Inputs(w, w @ kin.W.T, 0, "constant")


def constant_twist(kin: Kinematics, twist: Any, source: str = "--twist") -> Inputs:
    """A constant body twist (u, v, r) -> Inputs; KinematicsError if the robot cannot make it."""
    z = _vector(twist, 3, source, "u,v,r (m/s, m/s, rad/s)")
    try:
        omega = kin.inverse(z)
    except KinematicsError as exc:
        raise exc.where(source) from None
    return Inputs(omega, z, 0, "constant")


def per_step_omega(kin: Kinematics, omega: Any, source: str = "omega") -> Inputs:
    """Wheel speeds per step (N, n), held over each step -> Inputs."""
    w = _matrix(omega, len(kin.wheels), source)
    return Inputs(w, w @ kin.W.T, len(w), "hold")


def per_step_twist(kin: Kinematics, twist: Any, source: str = "twist", drive: Drive | None = None) -> Inputs:
    """Body twists per step (N, 3), held -> Inputs; refuses any step the robot cannot make.

    With a ``drive`` of a robot with steered wheels, the wheels steer along the twists.
    """
    z = _matrix(twist, 3, source)
    try:
        if drive is not None and drive.steered:
            omega, steer = drive.omega_of(z)
            return Inputs(omega, z, len(z), "hold", steer)
        omega = kin.inverse(z)
    except KinematicsError as exc:
        raise exc.where(source) from None
    return Inputs(omega, z, len(z), "hold")


def _vector(values: Any, count: int, source: str, what: str) -> np.ndarray:
    try:
        v = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ScheduleError(f"expected {count} numbers, got {values!r}", source=source, hint=what) from None
    if v.shape != (count,):
        raise ScheduleError(f"expected {count} values, got {v.size if v.ndim == 1 else v.shape}",
                            source=source, hint=what)
    if not np.all(np.isfinite(v)):
        raise ScheduleError("values must be finite", source=source)
    return v


def _matrix(values: Any, count: int, source: str) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] != count or len(v) < 1:
        raise ScheduleError(f"expected an (N, {count}) array (one row per step), got shape {v.shape}",
                            source=source)
    if len(v) > MAX_STEPS:
        raise ScheduleError(f"{len(v):,} steps; at most {MAX_STEPS:,} are allowed", source=source)
    if not np.all(np.isfinite(v)):
        row = int(np.argmax(~np.all(np.isfinite(v), axis=1)))
        raise ScheduleError(f"row {row} is not finite", source=source)
    return v


# --------------------------------------------------------------------------------------
# schedule files


def load_schedule(path: str | os.PathLike[str], interp: str | None = None) -> Schedule:
    """Read a schedule file: ``.csv`` is a table, anything else YAML segments.

    ``interp`` (``hold`` / ``linear``) overrides a CSV file's own setting; YAML segments
    are always held, so asking them for ``linear`` is refused.
    """
    source = os.fspath(path)
    text = read_text(source, ScheduleError, "schedule")
    if source.lower().endswith(".csv"):
        return parse_csv_schedule(text, source, interp)
    if interp not in (None, "hold"):
        raise ScheduleError("YAML segments hold their speeds; --interp linear applies to CSV schedules",
                            source=source, hint="write the schedule as a CSV table or drop --interp")
    return parse_yaml_schedule(text, source)


def parse_yaml_schedule(text: str, source: str = "<schedule>") -> SegmentSchedule:
    """YAML text -> SegmentSchedule, checking every key, type and sign with its line."""
    data, lines = parse_yaml(text, source, ScheduleError)
    prefix: Path = ()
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
        raise ScheduleError(f"unknown interpolation {interp!r}", source="--interp", hint="choose hold or linear")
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
                value = float(cell)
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


# --------------------------------------------------------------------------------------
# schedule -> per-step inputs


def resolve(schedule: Schedule, kin: Kinematics, dt: float, steps: int | None = None,
            psi0: float = 0.0, drive: Drive | None = None) -> Inputs:
    """Wheel speeds and twists at every step of dt for a schedule.

    ``steps`` (N) runs the first N steps; None runs the whole schedule. ``psi0`` (rad) is
    the initial heading, needed by world-frame twist segments. ``drive`` is needed for
    robots with steered wheels: their steering angles come from ``steer`` (segments of
    wheel speeds), ``steer_<name>`` columns (tables, degrees) or the twist being made.
    """
    if drive is not None and not drive.steered:
        drive = None
    if isinstance(schedule, SegmentSchedule):
        return _resolve_segments(schedule, kin, dt, steps, psi0, drive)
    return _resolve_table(schedule, kin, dt, steps, drive)


def _whole_steps(duration: float, dt: float, source: str, field: str, line: int | None, what: str) -> int:
    ratio = duration / dt
    n = round(ratio)
    if n > MAX_STEPS:
        raise ScheduleError(f"{what} {duration:g} s at dt {dt:g} s asks for {n:,} steps; at most "
                            f"{MAX_STEPS:,} are allowed", source=source, field=field, line=line)
    if n < 1 or abs(ratio - n) > GRID_TOL * ratio:
        raise ScheduleError(f"{what} {duration:g} s is not a whole number of steps of dt {dt:g} s "
                            f"({ratio:.6g} steps)", source=source, field=field, line=line,
                            hint="make every segment a multiple of --dt, or choose a --dt that divides them")
    return n


def _too_long(schedule: Schedule, steps: int, available: int, dt: float) -> ScheduleError:
    return ScheduleError(
        f"--duration {steps * dt:g} s runs past the end of the schedule at {available * dt:g} s",
        source=schedule.source, hint="omit --duration to run the whole schedule, or extend the schedule")


def _resolve_segments(schedule: SegmentSchedule, kin: Kinematics, dt: float, steps: int | None,
                      psi0: float, drive: Drive | None = None) -> Inputs:
    src = schedule.source
    counts = [_whole_steps(s.duration, dt, src, s.field + ".duration", s.line, "duration")
              for s in schedule.segments]
    total = sum(counts)
    if total > MAX_STEPS:
        raise ScheduleError(f"the schedule has {total:,} steps of dt {dt:g} s; at most {MAX_STEPS:,} are allowed",
                            source=src)
    n_steps = total if steps is None else steps
    if n_steps > total:
        raise _too_long(schedule, n_steps, total, dt)
    n = len(kin.wheels)
    omega = np.empty((n_steps, n))
    twist = np.empty((n_steps, 3))
    steer = None if drive is None else np.empty((n_steps, len(drive.steered)))
    current = None if drive is None else drive.rest
    k0 = 0
    heading = float(psi0)
    for seg, count in zip(schedule.segments, counts):
        if k0 >= n_steps:
            break
        k1 = min(k0 + count, n_steps)
        m = k1 - k0
        try:
            if seg.steer is not None:
                wanted = 0 if drive is None else len(drive.steered)
                if len(seg.steer) != wanted:
                    raise ScheduleError(
                        f"{len(seg.steer)} steering angles for {wanted} steered wheels"
                        + (f" ({', '.join(drive.steered)})" if drive else f" (robot {kin.robot!r} has none)"),
                        source=src, field=seg.field + ".steer", line=seg.line)
                current = np.radians(seg.steer)
            if seg.omega is not None:
                if len(seg.omega) != n:
                    raise ScheduleError(
                        f"{len(seg.omega)} wheel speeds for {n} driven wheels ({', '.join(kin.wheels)})",
                        source=src, field=seg.field + ".omega", line=seg.line)
                w = np.array(seg.omega)
                omega[k0:k1] = w
                if drive is None:
                    twist[k0:k1] = w @ kin.W.T
                else:
                    twist[k0:k1] = drive.twist_of(w[None, :], current[None, :])[0]
                    steer[k0:k1] = current
            elif drive is not None:
                z = np.array(seg.twist)[None, :] if seg.frame == "body" else \
                    _world_twists(np.array(seg.twist), heading, m, dt)
                om, st = drive.omega_of(z, current)
                omega[k0:k1], twist[k0:k1], steer[k0:k1] = om, z, st
                current = st[-1]
            elif seg.frame == "body":
                z = np.array(seg.twist)
                omega[k0:k1] = kin.inverse(z)
                twist[k0:k1] = z
            else:
                z = _world_twists(np.array(seg.twist), heading, m, dt)
                omega[k0:k1] = kin.inverse(z)
                twist[k0:k1] = z
        except KinematicsError as exc:
            exc.line = exc.line or seg.line
            raise exc.where(src, seg.field + (".omega" if seg.omega is not None else ".twist")) from None
        # heading at the next segment's start: r is constant over a segment's steps
        heading += count * (float(twist[k0, 2]) * dt)
        k0 = k1
    return Inputs(omega, twist, n_steps, "hold", steer)


def _world_twists(world: np.ndarray, heading: float, steps: int, dt: float) -> np.ndarray:
    """Held body twists (steps, 3) that move a ground-frame twist's straight line exactly.

    world = (xdot, ydot, r) in the ground frame; heading (rad) at the segment's start.
    """
    xd, yd, r = (float(c) for c in world)
    half = 0.5 * r * dt
    scale = 1.0 if half == 0 else math.sin(half) / half
    mid = np.arange(steps, dtype=float)
    mid *= r * dt
    mid += heading + half           # heading at mid-step
    c, s = np.cos(mid), np.sin(mid)
    out = np.empty((steps, 3))
    # (u, v) = R(-psi_mid) (xdot, ydot) / sinc(r dt / 2)
    np.multiply(c, xd / scale, out=out[:, 0])
    out[:, 0] += s * (yd / scale)
    np.multiply(c, yd / scale, out=out[:, 1])
    out[:, 1] -= s * (xd / scale)
    out[:, 2] = r
    return out


def _resolve_table(schedule: TableSchedule, kin: Kinematics, dt: float, steps: int | None,
                   drive: Drive | None = None) -> Inputs:
    src = schedule.source
    wheels = [str(w) for w in kin.wheels]
    steered = list(drive.steered) if drive is not None else []
    index = {name: i for i, name in enumerate(schedule.columns)}
    for name in schedule.columns:
        if name.startswith("steer_") and name[6:] in steered:
            continue
        if name not in wheels:
            close = [w for w in wheels if w.lower() == name.lower()]
            hint = f"did you mean {close[0]!r}?" if close else "wheels: " + ", ".join(wheels)
            if name.startswith("steer_"):
                hint = ("steered wheels: " + ", ".join(steered)) if steered else f"robot {kin.robot!r} has no steered wheels"
            raise ScheduleError(f"column {name!r} is not a driven wheel of robot {kin.robot!r}", source=src,
                                field=name, line=schedule.header_line, hint=hint)
    missing = [w for w in wheels if w not in index]
    if missing:
        raise ScheduleError(f"no column for wheel{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))}",
                            source=src, line=schedule.header_line,
                            hint="header: t," + ",".join(wheels))
    values = schedule.values[:, [index[w] for w in wheels]]
    if drive is not None:
        # steering columns in degrees; a steered wheel without one stays at rest
        angles = np.broadcast_to(drive.rest, (len(values), len(steered))).copy()
        for j, name in enumerate(steered):
            if f"steer_{name}" in index:
                angles[:, j] = np.radians(schedule.values[:, index[f"steer_{name}"]])
        values = np.hstack([values, angles])
    if steps is None:
        steps = _whole_steps(schedule.duration, dt, src, "t", schedule.last_line, "the schedule's end at t =")
    elif steps * dt > schedule.duration * (1 + GRID_TOL):
        raise _too_long(schedule, steps, round(schedule.duration / dt), dt)
    times = schedule.times
    if schedule.interp == "hold":
        # A held row must start on the grid: between grid points its speeds could not be held
        # for whole steps (YAML segments are refused the same way).
        ratio = times / dt
        off = np.abs(ratio - np.round(ratio)) > GRID_TOL * np.maximum(1.0, ratio)
        off &= times < steps * dt
        if off.any():
            i = int(np.argmax(off))
            raise ScheduleError(
                f"row at t = {cell_text(times[i])} s is not on the grid of dt {dt:g} s, so its speeds cannot "
                "start at a step", source=src, field="t",
                line=schedule.row_lines[i] if schedule.row_lines else None,
                hint="put rows on multiples of --dt, choose a --dt that divides them, or use --interp linear")
        # the speeds in force at each step's start; the tolerance keeps a row at t = 0.3 from
        # being missed by the grid's 0.30000000000000004
        t = np.arange(steps, dtype=float)
        t *= dt
        t += GRID_TOL * dt
        rows = np.searchsorted(times, t, side="right")
        rows -= 1
        sampled = values[rows]
        mode = "hold"
    else:
        t = np.arange(steps + 1, dtype=float)
        t *= dt
        np.minimum(t, times[-1], out=t)
        sampled = np.empty((steps + 1, values.shape[1]))
        for j in range(values.shape[1]):
            sampled[:, j] = np.interp(t, times, values[:, j])
        mode = "linear"
    omega = sampled[:, : len(wheels)]
    if drive is None:
        return Inputs(omega, omega @ kin.W.T, steps, mode)  # type: ignore[arg-type]
    steer = sampled[:, len(wheels):]
    return Inputs(omega, drive.twist_of(omega, steer), steps, mode, steer)  # type: ignore[arg-type]
