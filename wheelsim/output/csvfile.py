"""A Trajectory as CSV: write it (byte-reproducible) and read it back.

The header is :meth:`Trajectory.columns`; one row per t_k; every number in its shortest
round-trip form. Reading errors are :class:`~wheelsim.errors.TrajectoryFileError` naming
the file and line.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import numpy as np

from ..errors import OutputError, TrajectoryFileError
from ..simulation.trajectory import BASE_COLUMNS, Trajectory
from .atomic import atomic_file

CSV_BLOCK = 1 << 14
"""Rows formatted at a time: keeps the text of a block, not of the file, in memory."""



def write_csv(traj: Trajectory, path: str | os.PathLike[str],
              extra: dict[str, np.ndarray] | None = None) -> str:
    """Write ``traj`` as CSV to ``path`` atomically; returns the path written.

    One header line (:meth:`Trajectory.columns`), then one row per t_k. Every number is
    written with the fewest digits that read back to the same float64 (Python's repr),
    -0.0 as 0.0; no index column, ``\n`` line ends. The bytes depend only on the numbers,
    so two runs of the same simulation give identical files.

    ``extra`` appends columns (name -> (N+1,) values) after the trajectory's, e.g. the
    reference point and cross-track error of ``wheelsim follow`` (names in EXTRA_COLUMNS,
    which :func:`read_csv` accepts and ignores).
    """
    target = os.fspath(path)
    if traj.batch_size is not None:
        raise OutputError(f"a CSV holds one robot's run, and this is a batch of {traj.batch_size}",
                          source=target, hint="write one member: write_csv(traj.member(i), path)")
    extra = extra or {}
    with atomic_file(target, "w", encoding="ascii", newline="\n") as f:
        f.write(",".join(traj.columns() + list(extra)) + "\n")
        for text in _csv_blocks(traj, [np.asarray(v, dtype=float).reshape(-1, 1) for v in extra.values()]):
            f.write(text)
    return target


def _csv_blocks(traj: Trajectory, extra: list[np.ndarray] | None = None) -> Iterator[str]:
    parts = [traj.t[:, None], traj.pose, traj.twist, traj.omega]
    if traj.slip is not None:
        parts.append(traj.slip)
    if traj.side_slip is not None:
        parts.append(traj.side_slip)
    parts += [a for a in (traj.steer, traj.swivel) if a is not None]
    parts += extra or []
    width = sum(p.shape[1] for p in parts)
    rows = len(traj.t)
    block = np.empty((min(CSV_BLOCK, rows), width))
    for r0 in range(0, rows, CSV_BLOCK):
        r1 = min(r0 + CSV_BLOCK, rows)
        b = block[: r1 - r0]
        c = 0
        for p in parts:
            b[:, c:c + p.shape[1]] = p[r0:r1]
            c += p.shape[1]
        b += 0.0  # -0.0 + 0.0 is 0.0: no "-0.0" cells
        yield format_rows(b)


def format_rows(block: np.ndarray) -> str:
    """Rows of floats (m, c) as CSV text, each number in its shortest round-trip form.

    Python's repr of each float. (A vectorised Ryu in numpy was measured at only 1.4x
    faster for 290 lines of intricate code, and dropped: ~0.5 us a number it is.)
    """
    fmt = ",".join(["%r"] * block.shape[1]) + "\n"
    return (fmt * len(block)) % tuple(block.ravel().tolist())


def read_csv(path: str | os.PathLike[str], robot: str = "") -> Trajectory:
    """Read a CSV written by :func:`write_csv` back into a Trajectory.

    The robot's name is not in the file (the CSV stays a plain table); pass it as
    ``robot``. Wheel names come from the ``omega_`` columns. Raises TrajectoryFileError naming
    the file and line for anything malformed.
    """
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as f:
            header_text = f.readline()
            body = f.read()
    except FileNotFoundError:
        raise TrajectoryFileError("trajectory CSV not found", source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TrajectoryFileError(f"cannot read: {exc}", source=source) from None
    header = header_text.strip().split(",")
    groups = _parse_header(header, source)
    lines = body.splitlines()
    data = np.empty((len(lines), len(header)))
    for i, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != len(header):
            raise TrajectoryFileError(f"row has {len(cells)} values, the header has {len(header)}",
                                source=source, line=i + 2)
        try:
            data[i] = [float(c) for c in cells]
        except ValueError:
            bad = next(c for c in cells if not _is_float(c))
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
    return Trajectory(robot, tuple(groups["omega_"]), data[:, 0].copy(), data[:, 1:4].copy(), data[:, 4:7].copy(),
                      arrays["omega_"] if arrays["omega_"] is not None else np.empty((len(data), 0)),
                      arrays["slip_"], tuple(groups["side_slip_"]), arrays["side_slip_"],
                      tuple(groups["steer_"]), arrays["steer_"], tuple(groups["swivel_"]), arrays["swivel_"])


EXTRA_COLUMNS = ("ref_x", "ref_y", "ref_psi", "cross_track")
"""Trailing columns ``wheelsim follow`` adds (m, m, rad, m); read_csv skips them."""

_GROUPS = ("omega_", "slip_", "side_slip_", "steer_", "swivel_")
"""Column groups after t,x,y,psi,u,v,r, in the order write_csv puts them."""


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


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
                            hint="columns: t,x,y,psi,u,v,r,omega_*,slip_*,side_slip_*,steer_*,swivel_*")
    if groups["slip_"] and groups["slip_"] != groups["omega_"]:
        raise TrajectoryFileError("slip_ columns must name the omega_ wheels in the same order", source=source, line=1)
    return groups
