"""Inputs -> a per-step plan: the wheel speeds, twists and steering angles of every step.

Every way to drive a robot (docs/design.md, The one path) is a typed input of
:mod:`wheelsim.simulation.inputs`: constant or per-step wheel speeds, constant or per-step
body twists, a YAML segment schedule or a CSV table. :func:`make_plan` resolves any of
them, for a robot's kinematics and a time step, into one :class:`Plan`, which the simulator
integrates. Twists become wheel speeds through M (refused when the robot cannot make
them); wheel speeds become twists through W.

World-frame twist segments: ``frame: world`` is (xdot m/s, ydot m/s, r rad/s) in the ground
frame: the robot's centre moves on a straight ground line at constant velocity while it
turns at r. Wheel speeds are held over each step, chosen so that the *exact* integrator
lands on the ground line at every t_k (the SE(2) step inverted,
:func:`wheelsim.simulation.se2.ground_velocity_to_body`); ``euler`` and ``rk4`` integrate the
same held speeds, so they come close to the line, not onto it.

Every segment's duration must be a whole number of steps of dt (to 1e-9 relative): a
speed change between grid points would not be a held step. A CSV table's rows: ``hold``
applies row i's speeds from t_i until t_{i+1}, each step taking the speeds in force at its
start; ``linear`` samples the speeds, linear between rows, at every t_k.

Pure numpy. Errors name the API's parameters (``omega``, ``twist``, ``schedule``) or the
schedule file's fields and lines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import KinematicsError, OptionError, ScheduleError
from ..kinematics.drive import Drive
from ..kinematics.jacobian import ROWS_PER_BLOCK, Kinematics
from ..kinematics.steering import kinematics_at, steered_kinematics
from .inputs import Input, Twists, WheelSpeeds
from .schedule_files import Schedule, SegmentSchedule, TableSchedule, cell_text
from .se2 import ground_velocity_to_body
from .timegrid import GRID_TOL, MAX_STEPS, step_count

__all__ = ["Plan", "Twists", "WheelSpeeds", "extend", "make_plan", "resolve"]

@dataclass(frozen=True)
class Plan:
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


def make_plan(inputs: Input, kin: Kinematics, dt: float, steps: int | None, psi0: float = 0.0,
              drive: Drive | None = None) -> tuple[Plan, Kinematics]:
    """Any input -> the per-step plan for one robot, and the kinematics to report slip with.

    ``steps`` (N) is the run's length when the caller gave a duration (None: constant inputs
    need one; per-step inputs and schedules supply their own). ``psi0`` (rad) is the initial
    heading (world-frame segments need it). ``drive`` is given for robots with steered wheels.
    The kinematics returned are the robot's, or for constant steering those at its angles.
    """
    if isinstance(inputs, (SegmentSchedule, TableSchedule)):
        return resolve(inputs, kin, dt, steps, psi0, drive), kin
    if isinstance(inputs, WheelSpeeds):
        kin.require_driven()
        n = len(kin.wheels)
        w = inputs.omega
        if w.ndim == 3:
            raise OptionError(f"wheel speeds of shape {w.shape} are per batch member; simulate a RobotBatch with them",
                              source="omega")
        if w.shape[-1] != n:
            raise OptionError(f"expected {n} wheel speeds{' per row' if w.ndim == 2 else ''} (one per driven wheel: "
                              f"{', '.join(kin.wheels)}), "
                              f"got {w.shape[-1]}", source="omega")
        steer = _steering(inputs.steer, drive, w)
        if w.ndim == 1:
            if drive is not None:
                kin = kinematics_at(drive.robot, drive.rest if steer is None else steer)
                steer = drive.rest if steer is None else steer
            return Plan(w, w @ kin.W.T, _steps(steps), "constant", steer), kin
        if drive is not None:
            angles = np.broadcast_to(drive.rest if steer is None else steer, (len(w), len(drive.steered)))
            return Plan(w, drive.twist_of(w, angles), len(w), "hold", angles), kin
        # the hot path: speeds copied and twists made block by block, straight into the (N+1)-row
        # buffers the Trajectory keeps (see extend), each block read once while in cache
        rows = len(w)
        omega, twist = np.empty((rows + 1, n)), np.empty((rows + 1, 3))
        Wt = np.ascontiguousarray(kin.W.T)
        for k0 in range(0, rows, ROWS_PER_BLOCK):
            k1 = min(k0 + ROWS_PER_BLOCK, rows)
            omega[k0:k1] = w[k0:k1]
            np.matmul(omega[k0:k1], Wt, out=twist[k0:k1])
        omega[-1], twist[-1] = omega[-2], twist[-2]
        return Plan(omega[:-1], twist[:-1], rows, "hold"), kin
    z = inputs.twist
    if z.ndim == 3:
        raise OptionError(f"twists of shape {z.shape} are per batch member; simulate a RobotBatch with them",
                          source="twist")
    try:
        if z.ndim == 1:
            if drive is not None:
                kin, angles = steered_kinematics(drive.robot, z)
                return Plan(kin.inverse(z), z, _steps(steps), "constant", angles), kin
            return Plan(kin.inverse(z), z, _steps(steps), "constant"), kin
        if drive is not None:
            omega, steer = drive.omega_of(z)
            return Plan(omega, z, len(z), "hold", steer), kin
        return Plan(kin.inverse(z), z, len(z), "hold"), kin
    except KinematicsError as exc:
        raise exc.where("twist") from None


def _steps(steps: int | None) -> int:
    if steps is None:  # the simulator always gives constant inputs a length
        raise OptionError("constant inputs need a duration", source="duration")
    return steps


def _steering(steer: np.ndarray | None, drive: Drive | None, omega: np.ndarray) -> np.ndarray | None:
    """Steering angles (m,) or (N, m), rad, checked against the robot's steered wheels."""
    if steer is None:
        return None
    if drive is None:
        raise OptionError("this robot has no steered wheels, so it takes no steering angles", source="steer")
    m = len(drive.steered)
    if steer.shape[-1] != m:
        raise OptionError(f"expected {m} steering angles (one per steered wheel: {', '.join(drive.steered)}), "
                          f"got {steer.shape[-1]}", source="steer")
    if steer.ndim == 2 and omega.ndim == 1:
        raise OptionError("per-step steering angles go with per-step wheel speeds", source="steer")
    return steer


def extend(rows: np.ndarray) -> np.ndarray:
    """(N, c) held values -> (N+1, c), the last row repeated (the Trajectory's convention).

    Rows that are the first N rows of an (N+1, c) buffer whose last row already repeats
    (the plan's hot path) are returned as that buffer, not copied.
    """
    base = rows.base
    if (isinstance(base, np.ndarray) and base.ndim == 2 and base.shape == (len(rows) + 1, rows.shape[1])
            and base.__array_interface__["data"][0] == rows.__array_interface__["data"][0]
            and np.array_equal(base[-1], rows[-1])):
        return base
    out = np.empty((len(rows) + 1, rows.shape[1]))
    out[:-1] = rows
    out[-1] = rows[-1]
    return out


def resolve(schedule: Schedule, kin: Kinematics, dt: float, steps: int | None = None,
            psi0: float = 0.0, drive: Drive | None = None) -> Plan:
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
    """timegrid.step_count of a schedule's duration, its refusal naming the schedule's field and line."""
    try:
        return step_count(duration, dt)
    except OptionError as exc:
        # step_count's message starts "duration X s": said once, after what the duration is of
        message = exc.message if what == "duration" else f"{what} {duration:g} s: {exc.message}"
        too_long = not duration / dt <= MAX_STEPS
        hint = "a shorter schedule or a larger dt" if too_long else \
            "make every segment a whole number of steps of dt, or choose a dt that divides them"
        raise ScheduleError(message, source=source, field=field, line=line, hint=hint) from None


def _too_long(schedule: Schedule, steps: int, available: int, dt: float) -> ScheduleError:
    return ScheduleError(
        f"duration {steps * dt:g} s runs past the end of the schedule at {available * dt:g} s",
        source=schedule.source, hint="omit duration to run the whole schedule, or extend the schedule")


def _resolve_segments(schedule: SegmentSchedule, kin: Kinematics, dt: float, steps: int | None,
                      psi0: float, drive: Drive | None = None) -> Plan:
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
                    assert steer is not None and current is not None  # both exist with a drive
                    twist[k0:k1] = drive.twist_of(w[None, :], current[None, :])[0]
                    steer[k0:k1] = current
            elif drive is not None:
                assert steer is not None
                z = np.array(seg.twist)[None, :] if seg.frame == "body" else \
                    ground_velocity_to_body(np.array(seg.twist), heading, m, dt)
                om, st = drive.omega_of(z, current)
                assert st is not None  # a drive with steered wheels always steers
                omega[k0:k1], twist[k0:k1], steer[k0:k1] = om, z, st
                current = st[-1]
            elif seg.frame == "body":
                z = np.array(seg.twist)
                omega[k0:k1] = kin.inverse(z)
                twist[k0:k1] = z
            else:
                z = ground_velocity_to_body(np.array(seg.twist), heading, m, dt)
                omega[k0:k1] = kin.inverse(z)
                twist[k0:k1] = z
        except KinematicsError as exc:
            exc.line = exc.line or seg.line
            raise exc.where(src, seg.field + (".omega" if seg.omega is not None else ".twist")) from None
        # heading at the next segment's start: r is constant over a segment's steps
        heading += count * (float(twist[k0, 2]) * dt)
        k0 = k1
    return Plan(omega, twist, n_steps, "hold", steer)


def _resolve_table(schedule: TableSchedule, kin: Kinematics, dt: float, steps: int | None,
                   drive: Drive | None = None) -> Plan:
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
                hint="put rows on multiples of dt, choose a dt that divides them, or interpolate linearly")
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
        return Plan(omega, omega @ kin.W.T, steps, mode)  # type: ignore[arg-type]
    steer = sampled[:, len(wheels):]
    return Plan(omega, drive.twist_of(omega, steer), steps, mode, steer)  # type: ignore[arg-type]
