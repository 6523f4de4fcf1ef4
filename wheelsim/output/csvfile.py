"""A Trajectory as CSV: write it (byte-reproducible) and read it back.

The header is :meth:`Trajectory.columns`; one row per t_k; every number in its shortest
round-trip form. Reading errors are :class:`~wheelsim.errors.TrajectoryFileError` naming
the file and line.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Iterator

import numpy as np

from ..errors import OptionError, OutputError, TrajectoryFileError
from ..model.robot import Robot
from ..model.textfile import file_path, is_number, number, plain, read_text
from ..simulation.trajectory import BASE_COLUMNS, Trajectory
from .atomic import atomic_file

MAX_CSV_BYTES = 4 << 30
"""Largest trajectory CSV read (4 GiB, about 15 million rows of a 4-wheel run); read whole."""

CSV_BLOCK = 1 << 10
"""Rows formatted at a time: the text of a block stays in the CPU cache (measured fastest
between 512 and 2048 rows), and only a block's text, never the file's, is in memory."""

ProgressCallback = Callable[[int, int], None]
"""progress(done, total): called after each block of rows, with rows written and to write."""


def write_csv(traj: Trajectory, path: str | os.PathLike[str],
              extra: dict[str, np.ndarray] | None = None, *, every: int = 1,
              progress: ProgressCallback | None = None) -> str:
    """Write ``traj`` as CSV to ``path`` atomically; returns the path written.

    One header line (:meth:`Trajectory.columns`), then one row per t_k (with ``every=K``:
    rows 0, K, 2K, ... and always the last row). Every number is written with the fewest
    digits that read back to the same float64 (Python's repr), -0.0 as 0.0; no index
    column, ``\n`` line ends. The bytes depend only on the numbers, so two runs of the same
    simulation give identical files.

    ``extra`` appends columns (name -> (N+1,) values) after the trajectory's, e.g. the
    reference point and cross-track error of ``wheelsim follow`` (names in EXTRA_COLUMNS,
    which :func:`read_csv` accepts and ignores).
    """
    if not isinstance(traj, Trajectory):
        raise OptionError(f"expected a Trajectory (from simulate or read_csv), got {type(traj).__name__}",
                          source="traj")
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise OptionError(f"must be a whole number of rows, at least 1, got {every!r}", source="every")
    target = file_path(path, OptionError, "CSV")
    if traj.batch_size is not None:
        raise OutputError(f"a CSV holds one robot's run, and this is a batch of {traj.batch_size}",
                          source=target, hint="write one member: write_csv(traj.member(i), path)")
    extra = extra or {}
    rows = csv_rows(len(traj.t), int(every))
    with atomic_file(target, "wb") as f:
        f.write((",".join(traj.columns() + list(extra)) + "\n").encode("ascii"))
        for done, text in _csv_blocks(traj, rows, [np.asarray(v, dtype=float).reshape(-1, 1) for v in extra.values()]):
            f.write(text)
            if progress is not None:
                progress(done, len(rows))
    return target


def csv_rows(count: int, every: int) -> np.ndarray:
    """The row indices written with ``every``: 0, K, 2K, ... and the last one, (m,) int."""
    rows = np.arange(0, count, every)
    if rows[-1] != count - 1:
        rows = np.append(rows, count - 1)
    return rows


def _csv_blocks(traj: Trajectory, rows: np.ndarray, extra: list[np.ndarray] | None = None) -> Iterator[tuple[int, bytes]]:
    parts = [traj.t[:, None], traj.pose, traj.twist, traj.omega]
    if traj.command is not None:
        parts.append(traj.command)
    if traj.slip is not None:
        parts.append(traj.slip)
    if traj.side_slip is not None:
        parts.append(traj.side_slip)
    parts += [a for a in (traj.steer, traj.swivel) if a is not None]
    parts += extra or []
    width = sum(p.shape[1] for p in parts)
    every_row = len(rows) == len(traj.t)
    block = np.empty((min(CSV_BLOCK, len(rows)), width))
    for r0 in range(0, len(rows), CSV_BLOCK):
        r1 = min(r0 + CSV_BLOCK, len(rows))
        pick = slice(r0, r1) if every_row else rows[r0:r1]
        b = block[: r1 - r0]
        c = 0
        for p in parts:
            b[:, c:c + p.shape[1]] = p[pick]
            c += p.shape[1]
        b += 0.0  # -0.0 + 0.0 is 0.0: no "-0.0" cells
        yield r1, format_rows(b)


def format_rows(block: np.ndarray) -> bytes:
    """Rows of floats (m, c) as CSV bytes, each number as Python's repr writes it.

    Byte for byte what :func:`format_rows_repr` gives, about 4x faster: the numbers go
    through pydantic-core's JSON writer (Rust, shortest round-trip digits, the same digits
    as repr) and only the layout differs from repr's in two ranges, which are written by
    repr itself: 1e-10 <= |x| < 1e-4 (JSON writes 0.00001 for 1e-05 and 1e-7 for 1e-07)
    and non-finite numbers. The equivalence is checked on first use against repr (a
    pydantic-core that formats differently falls back to repr) and by the test suite on
    millions of random and adversarial floats.
    """
    if not block.size or not _fast_path_agrees():
        return format_rows_repr(block)
    return _format_fast(block)


def format_rows_repr(block: np.ndarray) -> bytes:
    """The reference: Python's repr of every number, ``,`` between, ``\n`` after each row.

    About 0.5 us a number; :func:`format_rows` is the fast route to the same bytes.
    """
    if not block.shape[0]:
        return b""
    fmt = ",".join(["%r"] * block.shape[1]) + "\n"
    return ((fmt * len(block)) % tuple(block.ravel().tolist())).encode("ascii")


def _format_fast(block: np.ndarray) -> bytes:
    import pydantic_core

    a = np.abs(block)
    with np.errstate(invalid="ignore"):
        odd = ~((a < 1e-10) | ((a >= 1e-4) & (a < 1e16)))  # NaN compares False: odd too
    rows = block.tolist()
    reprs: list[bytes] = []
    if odd.any():
        ii, jj = np.nonzero(odd)
        for i, j in zip(ii.tolist(), jj.tolist()):
            row = rows[i]
            reprs.append(repr(row[j]).encode("ascii"))
            row[j] = None  # JSON null: a placeholder no number can be mistaken for
    text = pydantic_core.to_json(rows)[2:-2].replace(b"],[", b"\n")
    if reprs:
        pieces = text.split(b"null")
        out = [b""] * (2 * len(pieces) - 1)
        out[::2] = pieces
        out[1::2] = reprs
        text = b"".join(out)
    return text + b"\n"


@functools.cache
def _fast_path_agrees() -> bool:
    """Whether the fast route writes what repr writes on a probe of awkward numbers."""
    probe = np.array([0.0, 1.0, -1.5, 0.1, 1 / 3, 2 / 3, 1e-4, 9.999999999999999e-05, 1e-5, 1.5e-5, 1e-7, 1e-9,
                      1e-10, 1.2345e-11, 5e-324, 2.2250738585072014e-308, 1e15, 9999999999999998.0, 1e16,
                      1.2345678901234568e17, 1e22, 1.7976931348623157e308, 123456.789, -0.000123, 4.35, 0.3,
                      float("inf"), float("-inf"), float("nan")])
    block = np.concatenate([probe, -probe])[None, :]
    try:
        return _format_fast(block) == format_rows_repr(block)
    except (ImportError, TypeError, ValueError):  # an incompatible pydantic-core: repr is always right
        return False


def read_csv(path: str | os.PathLike[str], robot: str | Robot = "") -> Trajectory:
    """Read a CSV written by :func:`write_csv` back into a Trajectory.

    The robot is not in the file (the CSV stays a plain table): pass its name as ``robot``, or
    the Robot itself, whose driven wheels the CSV's ``omega_`` columns must then be (file
    order). Wheel names come from the ``omega_`` columns. Raises TrajectoryFileError naming
    the file and line for anything malformed.
    """
    if not isinstance(robot, (str, Robot)):
        raise OptionError(f"expected a robot's name or a Robot, got {type(robot).__name__}", source="robot")
    source = file_path(path, TrajectoryFileError, "trajectory CSV")
    header_text, _, body = read_text(source, TrajectoryFileError, "trajectory CSV", MAX_CSV_BYTES).partition("\n")
    header = header_text.strip().split(",")
    groups = _parse_header(header, source)
    lines = body.splitlines()
    data = np.empty((len(lines), len(header)))
    convert = float if plain(body) else number  # one check of the whole text keeps float() on the fast path
    for i, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != len(header):
            raise TrajectoryFileError(f"row has {len(cells)} values, the header has {len(header)}",
                                source=source, line=i + 2)
        try:
            data[i] = [convert(c) for c in cells]
        except ValueError:
            bad = next(c for c in cells if not is_number(c))
            raise TrajectoryFileError(f"{bad!r} is not a number", source=source, line=i + 2) from None
    if not len(data):
        raise TrajectoryFileError("no rows after the header", source=source, line=2)
    if not np.all(np.isfinite(data)):
        row = int(np.argmax(~np.all(np.isfinite(data), axis=1)))
        raise TrajectoryFileError("a value is not finite", source=source, line=row + 2)
    if len(data) > 1 and not np.all(np.diff(data[:, 0]) > 0):
        row = int(np.argmax(~(np.diff(data[:, 0]) > 0))) + 1
        raise TrajectoryFileError("time does not increase", source=source, field="t", line=row + 2)
    arrays: dict[str, np.ndarray | None] = {}
    c = 7
    for prefix in _GROUPS:
        names = groups[prefix]
        arrays[prefix] = data[:, c:c + len(names)].copy() if names else None
        c += len(names)
    wheels = tuple(groups["omega_"])
    if isinstance(robot, Robot):
        driven = tuple(w.name for w in robot.wheels if w.driven)
        if wheels != driven:
            raise TrajectoryFileError(f"the CSV's wheels ({', '.join(wheels) or 'none'}) are not the driven wheels "
                                      f"of robot {robot.name!r} ({', '.join(driven) or 'none'})", source=source,
                                      line=1, hint="give the robot file the run was made with")
    name = robot.name if isinstance(robot, Robot) else robot
    return Trajectory(name, wheels, data[:, 0].copy(), data[:, 1:4].copy(), data[:, 4:7].copy(),
                      arrays["omega_"] if arrays["omega_"] is not None else np.empty((len(data), 0)),
                      arrays["slip_"], tuple(groups["side_slip_"]), arrays["side_slip_"],
                      tuple(groups["steer_"]), arrays["steer_"], tuple(groups["swivel_"]), arrays["swivel_"],
                      command=arrays["cmd_"])


EXTRA_COLUMNS = ("ref_x", "ref_y", "ref_psi", "cross_track")
"""Trailing columns ``wheelsim follow`` adds (m, m, rad, m); read_csv skips them."""

_GROUPS = ("omega_", "cmd_", "slip_", "side_slip_", "steer_", "swivel_")
"""Column groups after t,x,y,psi,u,v,r, in the order write_csv puts them."""


def _parse_header(header: list[str], source: str) -> dict[str, list[str]]:
    """The wheel names of each column group (omega_, slip_, ...), checking the layout."""
    if tuple(header[:7]) != BASE_COLUMNS:
        raise TrajectoryFileError(f"header must start with {','.join(BASE_COLUMNS)}", source=source, line=1)
    rest = header[7:]
    while rest and rest[-1] in EXTRA_COLUMNS:  # a follow's reference columns: not part of the run
        rest.pop()
    groups: dict[str, list[str]] = {}
    for prefix in _GROUPS:
        names = []
        # "side_slip_x" also starts with... nothing else; "slip_" must not swallow "side_slip_"
        while rest and rest[0].startswith(prefix):
            names.append(rest.pop(0)[len(prefix):])
        if len(set(names)) != len(names):
            raise TrajectoryFileError(f"a {prefix} column appears twice", source=source, line=1)
        groups[prefix] = names
    if rest:
        raise TrajectoryFileError(f"unexpected column {rest[0]!r}", source=source, line=1,
                            hint="columns: t,x,y,psi,u,v,r,omega_*,cmd_*,slip_*,side_slip_*,steer_*,swivel_*")
    if groups["cmd_"] and groups["cmd_"] != groups["omega_"]:
        raise TrajectoryFileError("cmd_ columns must name the omega_ wheels in the same order", source=source, line=1)
    if groups["slip_"] and groups["slip_"] != groups["omega_"]:
        raise TrajectoryFileError("slip_ columns must name the omega_ wheels in the same order", source=source, line=1)
    return groups
