"""Encoder logs: a CSV of time and, per driven wheel, its angle, ticks or speed.

    t,angle_left,angle_right              # rad, cumulative
    t,ticks_left,ticks_right              # counter values (with ticks_per_rev)
    t,omega_left,omega_right              # rad/s, row k held over [t_k, t_k+1) as in a run CSV

Steered wheels add ``steer_<name>`` (rad, held like omega); a log with ground truth (mocap)
adds ``x,y,psi`` (m, m, rad). Other columns (a run CSV's u, v, r, slip_...) are ignored, so a
``wheelsim run`` CSV is a valid log. Reading is pure parsing; errors are
:class:`~wheelsim.errors.LogFileError` naming file, line and column.

Counters wrap: a 16-bit counter steps from 65535 to 0 (or 32767 to -32768). With
``counter_bits`` the ticks are unwrapped modulo 2^bits; without it a jump of half a counter's
range or more between two rows is refused (it is a wrap, or a wheel turning thousands of
revolutions in one row, and either way integrating it would be silently wrong).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

import numpy as np

from ..errors import LogFileError
from ..model.robot import MAX_SIZE, Robot, WheelKind
from ..model.robotfile import did_you_mean
from ..model.textfile import file_path, is_number, number, plain, read_text

KINDS = ("angle", "ticks", "omega")
_UNITS = {"angle": "rad", "ticks": "counts", "omega": "rad/s"}
MAX_LOG_BYTES = 1 << 30
"""Largest log read (1 GiB)."""
COUNTER_BITS = (16, 32)
MAX_HEADING = 1e6
"""Largest ground-truth |psi|, rad (160,000 turns unwrapped): more is not a heading in radians,
and keeps the fit's squared residuals far from overflow, as :data:`MAX_SIZE` does positions."""


@dataclass(frozen=True)
class EncoderLog:
    """An encoder log matched to a robot.

    Attributes:
        source: the file.
        kind: ``angle``, ``ticks`` or ``omega``: what ``values`` hold.
        wheels: the driven wheels, in file order: the columns of ``values``.
        t: (N+1,) s, strictly increasing.
        values: (N+1, n) angles (rad), ticks (unwrapped) or speeds (rad/s).
        steer_wheels: the steered wheels, the columns of ``steer``.
        steer: (N+1, m) steering angles, rad (row k held over step k), or None.
        truth: (N+1, 3) ground-truth x, y (m), psi (rad), or None.
    """

    source: str
    kind: str
    wheels: tuple[str, ...]
    t: np.ndarray
    values: np.ndarray
    steer_wheels: tuple[str, ...] = ()
    steer: np.ndarray | None = None
    truth: np.ndarray | None = None

    def increments(self, ticks_per_rev: int | None = None) -> np.ndarray:
        """(N, n) wheel angle turned over each step, rad; LogFileError where one overflows.

        ``ticks_per_rev`` is for a log of ticks only: given with angles or speeds it would be
        ignored, so it is refused (the columns may hold ticks under another name)."""
        if ticks_per_rev is not None and self.kind != "ticks":
            raise LogFileError(f"{self.source} has {self.kind}_ columns ({_UNITS[self.kind]}), not ticks_: the "
                               "encoder resolution would be ignored", source="ticks_per_rev",
                               hint="leave it out, or name the columns ticks_<wheel> if they hold counts")
        if self.kind == "ticks" and ticks_per_rev is None:
            raise LogFileError("the log has ticks_ columns: give the encoder's ticks per revolution",
                               source="ticks_per_rev", hint="--ticks-per-rev N")
        with np.errstate(over="ignore", invalid="ignore"):
            if self.kind == "omega":
                step = self.values[:-1] * np.diff(self.t)[:, None]
            else:
                step = np.diff(self.values, axis=0)
                if self.kind == "ticks" and ticks_per_rev is not None:
                    step *= 2 * math.pi / ticks_per_rev
        if not np.all(np.isfinite(step)):
            r, c = np.argwhere(~np.isfinite(step))[0]
            raise LogFileError(f"the wheel turns by more than a float can hold between lines {r + 2} and {r + 3}",
                               source=self.source, field=f"{self.kind}_{self.wheels[c]}", line=int(r) + 3,
                               hint="angles in radians, ticks as counted, speeds in rad/s")
        return step


def read_log(path: str | os.PathLike[str], robot: Robot, counter_bits: int | None = None,
             need_truth: bool = False) -> EncoderLog:
    """Read an encoder log for ``robot``; ``counter_bits`` (16 or 32) unwraps tick counters."""
    source = file_path(path, LogFileError, "encoder log")
    if counter_bits is not None and counter_bits not in COUNTER_BITS:
        raise LogFileError(f"counter width must be 16 or 32 bits, got {counter_bits}", source="counter_bits")
    header, data, rows = _read_table(source)
    col = {name: i for i, name in enumerate(header)}
    if "t" not in col:
        raise LogFileError("no 't' column (time, s)", source=source, line=1, hint="header: t,angle_<wheel>,...")
    driven = tuple(w.name for w in robot.wheels if w.driven and w.type.can_drive)
    steered = tuple(w.name for w in robot.wheels if w.type == WheelKind.STEERED)
    names = set(robot.wheel_names)
    for name in header:
        prefix, _, wheel = name.partition("_")
        if prefix in KINDS + ("steer",) and wheel and wheel not in names:
            close = did_you_mean(wheel, names)
            raise LogFileError(f"column {name!r} names no wheel of robot {robot.name!r}", source=source, line=1,
                               hint=f"did you mean {prefix}_{close[0]}?" if close else "wheels: " + ", ".join(robot.wheel_names))
    kinds = [k for k in KINDS if any(f"{k}_{w}" in col for w in driven)]
    if not kinds:
        raise LogFileError("no wheel columns: give angle_<wheel> (rad), ticks_<wheel> or omega_<wheel> (rad/s) "
                           "for " + ", ".join(driven), source=source, line=1)
    if len(kinds) > 1:
        raise LogFileError(f"mixed wheel columns ({' and '.join(k + '_' for k in kinds)}): give one kind for all wheels",
                           source=source, line=1)
    kind = kinds[0]
    if counter_bits is not None and kind != "ticks":
        raise LogFileError(f"{source} has {kind}_ columns ({_UNITS[kind]}), not ticks_: a counter width would be "
                           "ignored", source="counter_bits", hint="leave it out, or name the columns ticks_<wheel> "
                           "if they hold counts")
    missing = [w for w in driven if f"{kind}_{w}" not in col]
    if missing:
        raise LogFileError(f"no {kind}_{missing[0]} column (the log has {kind}_ columns for the other wheels)",
                           source=source, line=1)
    missing = [w for w in steered if f"steer_{w}" not in col]
    if missing:
        raise LogFileError(f"steered wheel {missing[0]!r} has no steer_{missing[0]} column (rad)", source=source,
                           line=1, hint="a steered robot's log needs each module's steering angle")
    has_truth = all(c in col for c in ("x", "y", "psi"))
    if need_truth and not has_truth:
        raise LogFileError("no ground-truth x,y,psi columns (m, m, rad)", source=source, line=1,
                           hint="calibration compares odometry with measured poses (mocap): add x,y,psi")
    if len(data) < 2:
        raise LogFileError("the log needs at least two rows (one step)", source=source, line=2)
    t = data[:, col["t"]]
    dt = np.diff(t)
    if not np.all(dt > 0):
        k = int(np.argmax(~(dt > 0)))
        if dt[k] == 0 and _differ(rows, k, col["t"]):
            raise LogFileError(f"times {_cell(rows, k, col['t'])} and {_cell(rows, k + 1, col['t'])} differ in the "
                               f"file but not as float64 numbers (about 16 digits; {float(np.spacing(abs(t[k])))!r} "
                               "apart there)", source=source, field="t", line=k + 3,
                               hint="give t in seconds: nanoseconds since an epoch? subtract the first and divide by 1e9")
        raise LogFileError(f"time does not increase (t = {float(t[k + 1])!r} after {float(t[k])!r})", source=source,
                           field="t", line=k + 3, hint="rows must be in time order, without repeated times")
    if has_truth:
        _check_truth(data, [col["x"], col["y"], col["psi"]], source)
    values = data[:, [col[f"{kind}_{w}"] for w in driven]]
    if kind == "ticks":
        values = _unwrap(values, counter_bits, source, [f"ticks_{w}" for w in driven])
    return EncoderLog(source, kind, driven, t.copy(), values,
                      steered, data[:, [col[f"steer_{w}"] for w in steered]] if steered else None,
                      data[:, [col["x"], col["y"], col["psi"]]] if has_truth else None)


def _cell(rows: list[str], k: int, c: int) -> str:
    return rows[k].split(",")[c].strip()


def _differ(rows: list[str], k: int, c: int) -> bool:
    """Whether the time cells of data rows k and k + 1 are different numbers as written."""
    try:
        return Decimal(_cell(rows, k, c)) != Decimal(_cell(rows, k + 1, c))
    except InvalidOperation:  # a form float() reads and Decimal does not (e.g. '1_000'): no claim
        return False


def _check_truth(data: np.ndarray, columns: list[int], source: str) -> None:
    """Refuse ground-truth poses beyond the scale wheelsim models (|x|, |y| <= MAX_SIZE m,
    |psi| <= MAX_HEADING rad), at the first such line."""
    for c, name, bound in zip(columns, ("x", "y", "psi"), (MAX_SIZE, MAX_SIZE, MAX_HEADING)):
        far = np.abs(data[:, c]) > bound
        if far.any():
            r = int(np.argmax(far))
            unit = "rad" if name == "psi" else "m"
            hint = ("psi is in radians (unwrapped)" if name == "psi" else
                    "positions are in metres, within 10 km of the origin: subtract a local origin first, e.g. from UTM")
            raise LogFileError(f"{name} = {float(data[r, c])!r} {unit} is beyond the {bound:g} {unit} wheelsim models",
                               source=source, field=name, line=r + 2, hint=hint)


def _unwrap(ticks: np.ndarray, bits: int | None, source: str, columns: list[str]) -> np.ndarray:
    """Counter values (N+1, n) -> continuous tick counts, unwrapping modulo 2^bits."""
    if np.any(ticks != np.round(ticks)):
        r, c = np.argwhere(ticks != np.round(ticks))[0]
        raise LogFileError(f"tick count {float(ticks[r, c])!r} is not a whole number", source=source,
                           field=columns[c], line=int(r) + 2)
    step = np.diff(ticks, axis=0)
    if bits is None:
        big = np.abs(step) >= 2**15
        if big.any():
            r, c = np.argwhere(big)[0]
            jump = abs(float(step[r, c]))
            width = next((b for b in COUNTER_BITS if jump < 2**b), None)
            what = f"a {width}-bit counter wrapping" if width else "not a counter wrap (more than 2^32)"
            raise LogFileError(
                f"the counter jumps by {int(step[r, c])} ticks between two rows: {what}, "
                f"or a wheel turning thousands of revolutions in one row", source=source, field=columns[c],
                line=int(r) + 3, hint=f"give --counter-bits {width} to unwrap it" if width else "log cumulative counts")
        return ticks
    low, high = -(2 ** (bits - 1)), 2**bits
    outside = (ticks < low) | (ticks >= high)
    if outside.any():
        r, c = np.argwhere(outside)[0]
        raise LogFileError(f"tick count {int(ticks[r, c])} does not fit a {bits}-bit counter", source=source,
                           field=columns[c], line=int(r) + 2)
    half, span = 2 ** (bits - 1), 2**bits
    step = np.mod(step + half, span) - half
    out = np.empty_like(ticks)
    out[0] = ticks[0]
    np.cumsum(step, axis=0, out=out[1:])
    out[1:] += ticks[0]
    return out


def _read_table(source: str) -> tuple[list[str], np.ndarray, list[str]]:
    """Header names, (rows, columns) floats and the data lines of a numeric CSV, refusing what
    is malformed."""
    lines = read_text(source, LogFileError, "encoder log", MAX_LOG_BYTES).splitlines()
    if not lines or not lines[0].strip():
        raise LogFileError("empty: no header line", source=source, line=1, hint="header: t,angle_<wheel>,...")
    header = [h.strip() for h in lines[0].split(",")]
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise LogFileError(f"column {dup!r} appears twice", source=source, line=1)
    rows = lines[1:]
    while rows and not rows[-1].strip():
        rows.pop()
    data = np.empty((len(rows), len(header)))
    convert = float if plain("\n".join(rows)) else number  # one check of the whole text: float() on the fast path
    for i, line in enumerate(rows):
        cells = line.split(",")
        if len(cells) != len(header):
            raise LogFileError(f"row has {len(cells)} values, the header has {len(header)}", source=source, line=i + 2)
        try:
            data[i] = [convert(c) for c in cells]
        except ValueError:
            j = next(j for j, c in enumerate(cells) if not is_number(c))
            raise LogFileError(f"{cells[j].strip()!r} is not a number", source=source, field=header[j],
                               line=i + 2) from None
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise LogFileError("a value is not finite", source=source, field=header[c], line=int(r) + 2)
    return header, data, rows
