"""Robot + wheel-speed input -> Trajectory: the simulator (pure numpy apart from loading files).

    traj = simulate(robot, omega=[1.5, -1.5, 1.5, -1.5], duration=10.0, dt=0.1)

Flow: the input (constant wheel speeds, a constant twist, per-step arrays or a schedule)
becomes wheel speeds and body twists per step (:mod:`wheelsim.schedule`), the twists are
integrated into poses (:mod:`wheelsim.integrate`), and the wheels' disagreement is reported
as slip. Memory: besides the Trajectory's own arrays (t, pose, twist, omega and any slip,
(N+1) rows each) only O(block) temporaries are allocated for per-step wheel speeds.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any

import numpy as np

from ..errors import OptionError
from ..kinematics.drive import Drive
from ..kinematics.jacobian import Kinematics, analyze
from ..kinematics.steering import castor_swivel, kinematics_at, steered_kinematics
from ..model.robot import Robot
from ..model.robotfile import load_robot
from .integrate import CHUNK, METHODS, arc, integrate, integrate_constant
from .schedule import (
    Inputs,
    Schedule,
    TableSchedule,
    constant_omega,
    constant_twist,
    load_schedule,
    per_step_omega,
    per_step_twist,
    resolve,
)
from .timegrid import grid_times, step_count
from .trajectory import Trajectory

DEFAULT_DURATION = 10.0
"""Seconds simulated for constant inputs when no duration is given (the seed's 10 s)."""


def simulate(
    robot: Robot | str | os.PathLike[str],
    omega: Any = None,
    twist: Any = None,
    schedule: Schedule | str | os.PathLike[str] | None = None,
    duration: float | None = None,
    dt: float = 0.1,
    initial: Any = (0.0, 0.0, 0.0),
    integrator: str | None = None,
    interp: str | None = None,
    steer: Any = None,
) -> Trajectory:
    """Simulate a robot driven by wheel speeds, a twist or a schedule.

    Args:
        robot: a :class:`Robot` or the path of a robot file.
        omega: wheel speeds, rad/s: (n,) constant, one per driven wheel in file order, or
            (N, n), row k held over step k.
        twist: body twist (u m/s, v m/s, r rad/s): (3,) constant or (N, 3) per step, turned
            into wheel speeds with M; KinematicsError if the robot cannot make it. Steered
            wheels turn along the twist (flip rule: never more than 90 degrees at once).
        schedule: a Schedule (:mod:`wheelsim.schedule`) or the path of a YAML/CSV schedule.
        duration: s. Default: 10 s for constant inputs, N dt for per-step arrays, the whole
            schedule for a schedule (a shorter duration runs its start).
        dt: step, s. ``duration`` must be a whole number of steps.
        initial: pose at t = 0, (x m, y m, psi **radians**), ground frame.
        steer: with ``omega``, the steered wheels' angles, **radians** from body x: (m,)
            constant or (N, m) per step; default their theta in the robot file.
        integrator: ``exact`` (default for held speeds), ``euler`` or ``rk4`` (default for
            linearly interpolated CSV schedules, which ``exact`` cannot integrate).
        interp: ``hold`` or ``linear``, for CSV schedules (overrides the file's setting).

    Returns:
        Trajectory with t (N+1,), pose (N+1, 3), twist (N+1, 3), omega (N+1, n); slip
        (N+1, n) when the robot has wheel-speed combinations its wheels cannot all roll
        (more driven wheels than independent motions, e.g. 4 mecanum wheels for 3 twist
        components), else None; side_slip (N+1, k) when some wheels have a sliding
        constraint (fixed or steered wheels).
    """
    with np.errstate(over="ignore", invalid="ignore"):
        traj = _simulate(robot, omega, twist, schedule, duration, dt, initial, integrator, interp, steer)
    # A non-finite twist anywhere reaches the last pose (cumulative sums carry inf and NaN)
    if not np.isfinite(traj.pose[-1]).all():
        source = "--omega" if omega is not None else "--twist" if twist is not None else "--schedule"
        raise OptionError("the motion overflows: wheel speeds or twists this large leave no finite pose",
                          source=source, hint="use physical speeds (rad/s, m/s)")
    return traj


def _simulate(robot: Robot | str | os.PathLike[str], omega: Any, twist: Any, schedule: Any, duration: float | None,
              dt: float, initial: Any, integrator: str | None, interp: str | None, steer: Any) -> Trajectory:
    rob = robot if isinstance(robot, Robot) else load_robot(robot)
    given = [name for name, value in (("omega", omega), ("twist", twist), ("schedule", schedule))
             if value is not None]
    if len(given) != 1:
        raise OptionError("give exactly one of omega, twist or schedule" +
                          (f" (got {' and '.join(given)})" if given else ""),
                          source="--" + given[1] if len(given) > 1 else "--omega",
                          hint="e.g. --omega 1.5,-1.5,1.5,-1.5, --twist 0,0.45,0 or --schedule FILE")
    if integrator is not None and integrator not in METHODS:
        raise OptionError(f"unknown integrator {integrator!r}", source="--integrator",
                          hint="choose exact, euler or rk4")
    if interp is not None and interp not in ("hold", "linear"):
        raise OptionError(f"unknown interpolation {interp!r}", source="--interp", hint="choose hold or linear")
    if interp is not None and schedule is None:
        raise OptionError("--interp applies to CSV schedules only", source="--interp")
    eta0 = _initial(initial)
    kin = Kinematics.of(rob)
    if omega is not None:
        kin.require_driven()
    drive = Drive(rob) if rob.arrays().steered.any() else None
    if steer is not None and (drive is None or omega is None):
        raise OptionError("steering angles go with wheel speeds of a robot with steered wheels"
                          if drive is not None else f"robot {rob.name!r} has no steered wheels", source="--steer")
    steer_v = None if steer is None else _angles(steer, len(drive.steered), np.ndim(omega) == 2)

    if schedule is not None:
        sched = load_schedule(schedule, interp) if isinstance(schedule, (str, os.PathLike)) else schedule
        if interp is not None and isinstance(sched, TableSchedule):
            sched = dataclasses.replace(sched, interp=interp)
        steps = None if duration is None else step_count(duration, dt)
        step_count(dt, dt)  # validates dt before the schedule is cut into steps of it
        inputs = resolve(sched, kin, float(dt), steps, float(eta0[2]), drive)
        total = sched.duration if duration is None else float(duration)
        return _run(rob, kin, inputs, total, float(dt), eta0, integrator, drive)

    value = np.asarray(omega if omega is not None else twist, dtype=float)
    if value.ndim == 1:
        angles = None
        if drive is not None:
            if twist is not None:
                kin, angles = steered_kinematics(rob, value)
            else:
                angles = drive.rest if steer_v is None else steer_v
                kin = kinematics_at(rob, angles)
        inputs = constant_omega(kin, value, "--omega") if omega is not None else constant_twist(kin, value, "--twist")
        total = DEFAULT_DURATION if duration is None else float(duration)
        inputs = dataclasses.replace(inputs, steps=step_count(total, dt), steer=angles)
        return _run(rob, kin, inputs, total, float(dt), eta0, integrator, drive)

    if omega is not None and drive is None:
        return _per_step_omega(rob, kin, value, duration, float(dt) if _number(dt) else dt, eta0, integrator)
    if omega is not None:
        inputs = per_step_omega(kin, value, "--omega")
        angles = np.broadcast_to(drive.rest if steer_v is None else steer_v, (inputs.steps, len(drive.steered)))
        inputs = dataclasses.replace(inputs, twist=drive.twist_of(inputs.omega, angles), steer=angles)
    else:
        inputs = per_step_twist(kin, value, "--twist", drive)
    total = _per_step_duration(inputs.steps, duration, dt)
    return _run(rob, kin, inputs, total, float(dt), eta0, integrator, drive)


def _angles(steer: Any, m: int, per_step: bool) -> np.ndarray:
    """Steering angles as (m,) or (N, m) finite floats, rad."""
    try:
        a = np.array(steer, dtype=float)
    except (TypeError, ValueError):
        raise OptionError(f"steering angles must be numbers, got {steer!r}", source="--steer") from None
    if a.shape[-1:] != (m,) or a.ndim > (2 if per_step else 1) or not np.all(np.isfinite(a)):
        raise OptionError(f"expected {m} finite steering angles (one per steered wheel)"
                          + (" per step" if a.ndim == 2 else "") + f", got shape {a.shape}", source="--steer")
    return a


def _number(x: Any) -> bool:
    return isinstance(x, (int, float, np.floating, np.integer)) and not isinstance(x, bool)


def _initial(initial: Any) -> np.ndarray:
    try:
        eta0 = np.array(initial, dtype=float)
    except (TypeError, ValueError):
        raise OptionError(f"initial pose must be 3 numbers (x m, y m, psi rad), got {initial!r}",
                          source="--initial") from None
    if eta0.shape != (3,) or not np.all(np.isfinite(eta0)):
        raise OptionError(f"initial pose must be 3 finite numbers (x m, y m, psi rad), got {initial!r}",
                          source="--initial")
    return eta0


def _per_step_duration(steps: int, duration: float | None, dt: float) -> float:
    """The duration of N per-step rows, checking a given duration agrees with N dt."""
    total = steps * dt if duration is None else duration
    if step_count(total, dt) != steps:
        raise OptionError(f"{steps} rows of per-step speeds at dt {dt:g} s last {steps * dt:g} s, "
                          f"not duration {duration:g} s", source="--duration",
                          hint="omit duration or give one row per step")
    return float(total)


def _fights(kin: Kinematics) -> bool:
    """True when some wheel-speed combinations cannot all be rolled: slip is worth reporting."""
    return len(kin.M) > 0 and analyze(kin).fighting.shape[0] > 0


def _run(rob: Robot, kin: Kinematics, inputs: Inputs, total: float, dt: float, eta0: np.ndarray,
         integrator: str | None, drive: Drive | None = None) -> Trajectory:
    n_steps = inputs.steps
    method = integrator or ("rk4" if inputs.mode == "linear" else "exact")
    t = grid_times(n_steps, total)
    if inputs.mode == "constant":
        if method == "exact":
            # the closed-form arc at the grid times themselves (t_3 = 0.3, not 3 * 0.1)
            pose = arc(inputs.twist, t, eta0)
        else:
            pose = integrate_constant(inputs.twist, n_steps, dt, eta0, method)
        omega = np.empty((n_steps + 1, len(kin.wheels)))
        omega[:] = inputs.omega
        twist = np.empty((n_steps + 1, 3))
        twist[:] = inputs.twist
        steer = None if inputs.steer is None else np.broadcast_to(inputs.steer, (n_steps + 1, len(inputs.steer)))
    elif inputs.mode == "hold":
        pose = integrate(inputs.twist, dt, eta0, method)
        omega = _extend(inputs.omega)
        twist = _extend(inputs.twist)
        steer = None if inputs.steer is None else _extend(inputs.steer)
    else:
        pose = integrate(inputs.twist, dt, eta0, method, interp="linear")
        omega, twist, steer = inputs.omega, inputs.twist, inputs.steer
    traj = _trajectory(rob, kin, t, pose, twist, omega, method, inputs.mode)
    return _with_wheel_angles(traj, rob, drive, steer, dt)


def _with_wheel_angles(traj: Trajectory, rob: Robot, drive: Drive | None, steer: np.ndarray | None,
                       dt: float) -> Trajectory:
    """Add steering angles (and slip at them) and castor swivel angles to a trajectory."""
    w = rob.arrays()
    changes: dict[str, Any] = {}
    if drive is not None:
        steer = np.broadcast_to(drive.rest, (len(traj.t), len(drive.steered))) if steer is None else steer
        changes.update(steer_wheels=drive.steered, steer=np.ascontiguousarray(steer))
        slip, side = drive.slips(traj.omega, traj.twist, steer)
        if traj.slip is not None:
            changes["slip"] = slip
        if traj.side_slip is not None:
            changes["side_slip"] = side
    castors = tuple(n for n, c in zip(w.names, w.castor) if c)
    if castors:
        changes.update(castor_wheels=castors, swivel=castor_swivel(w, traj.twist[:-1], dt))
    return dataclasses.replace(traj, **changes) if changes else traj


def _extend(rows: np.ndarray) -> np.ndarray:
    """(N, c) held values -> (N+1, c), the last row repeated (the Trajectory's convention)."""
    out = np.empty((len(rows) + 1, rows.shape[1]))
    out[:-1] = rows
    out[-1] = rows[-1]
    return out


def _per_step_omega(rob: Robot, kin: Kinematics, omega: np.ndarray, duration: float | None, dt: float,
                    eta0: np.ndarray, integrator: str | None) -> Trajectory:
    """The hot path for (N, n) wheel speeds: twists computed straight into the output array."""
    n = len(kin.wheels)
    if omega.ndim != 2 or omega.shape[1] != n or len(omega) < 1:
        raise OptionError(f"expected (N, {n}) wheel speeds (one row per step, one column per driven wheel: "
                          f"{', '.join(kin.wheels)}), got shape {omega.shape}", source="omega")
    # one sum is far cheaper than an (N, n) mask; only a non-finite sum needs the full check
    if not np.isfinite(omega.sum()) and not np.all(np.isfinite(omega)):
        raise OptionError("wheel speeds must be finite", source="omega")
    steps = len(omega)
    total = _per_step_duration(steps, duration, dt)
    method = integrator or "exact"
    omega_out = np.empty((steps + 1, n))
    twist = np.empty((steps + 1, 3))
    slip = np.empty((steps + 1, n)) if _fights(kin) else None
    Wt = np.ascontiguousarray(kin.W.T)
    # slip = omega - M W omega = (I - M W) omega: one product with the projection onto the
    # fighting directions instead of two products and a difference
    Pt = np.ascontiguousarray((np.eye(n) - kin.M @ kin.W).T)
    # block by block, so each block of speeds is read from memory once and stays in cache
    # while its twist and slip are made
    for k0 in range(0, steps, CHUNK):
        k1 = min(k0 + CHUNK, steps)
        w = omega[k0:k1]
        omega_out[k0:k1] = w
        np.matmul(w, Wt, out=twist[k0:k1])
        if slip is not None:
            np.matmul(w, Pt, out=slip[k0:k1])
    omega_out[-1], twist[-1] = omega_out[-2], twist[-2]
    if slip is not None:
        slip[-1] = slip[-2]
    pose = integrate(twist[:-1], dt, eta0, method)
    return _trajectory(rob, kin, grid_times(steps, total), pose, twist, omega_out, method, "hold", slip)


def _trajectory(rob: Robot, kin: Kinematics, t: np.ndarray, pose: np.ndarray, twist: np.ndarray,
                omega: np.ndarray, method: str, mode: str, slip: np.ndarray | None = None) -> Trajectory:
    if slip is None and _fights(kin):
        # slip = omega - M zeta, written into one buffer (no (N+1, n) temporary)
        slip = np.empty_like(omega)
        np.matmul(twist, kin.M.T, out=slip)
        np.subtract(omega, slip, out=slip)
    side = None
    if len(kin.S):
        side = np.empty((len(t), len(kin.S)))
        np.matmul(twist, kin.S.T, out=side)
    return Trajectory(rob.name, tuple(str(w) for w in kin.wheels), t, pose, twist, omega, slip,
                      tuple(str(w) for w in kin.sliding_wheels), side,
                      integrator=method, interp="linear" if mode == "linear" else "hold")
