"""Robot + input -> Trajectory: the simulator, one path for every kind of input.

    traj = simulate(robot, omega=[1.5, -1.5, 1.5, -1.5], duration=10.0, dt=0.1)
    traj = simulate(robot, WheelSpeeds(omega_per_step), dt=0.01)
    traj = simulate(batch, omega=[...], duration=10, dt=0.01)      # a RobotBatch: (B, N+1, 3) poses

Flow: the input (keyword forms become the typed inputs of :mod:`wheelsim.simulation.inputs`)
is resolved into a per-step :class:`~wheelsim.simulation.plan.Plan` (wheel speeds, twists,
steering angles), the twists are integrated into poses (:mod:`wheelsim.simulation.integrate`),
and the wheels' disagreement is reported as slip. Memory: besides the Trajectory's own arrays
(t, pose, twist, omega and any slip, (N+1) rows each) only O(block) temporaries and the plan's
(N, 3) twists are allocated.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

import numpy as np

from ..errors import OptionError, WheelsimError
from ..kinematics.castor import castor_swivel
from ..kinematics.drive import Drive
from ..kinematics.jacobian import ROWS_PER_BLOCK, Kinematics, analyze, apply
from ..kinematics.limits import Limits
from ..model.batch import RobotBatch
from ..model.robot import Robot
from ..model.robotfile import load_robot
from .inputs import Input, Twists, WheelSpeeds
from .integrate import METHODS, arc, integrate, integrate_constant
from .limiting import limit_commands
from .plan import Plan, extend, make_plan, resolve
from .schedule_files import SegmentSchedule, TableSchedule, load_schedule
from .timegrid import DEFAULT_DT, DEFAULT_DURATION, GRID_TOL, MAX_STEPS, check_dt, check_values, grid_times, step_count
from .trajectory import Trajectory, column_bound


def simulate(
    robot: Robot | RobotBatch | str | os.PathLike[str],
    inputs: Input | None = None,
    *,
    omega: Any = None,
    twist: Any = None,
    schedule: SegmentSchedule | TableSchedule | str | os.PathLike[str] | None = None,
    duration: float | None = None,
    dt: float = DEFAULT_DT,
    initial: Any = (0.0, 0.0, 0.0),
    integrator: str | None = None,
    interp: str | None = None,
    steer: Any = None,
) -> Trajectory:
    """Simulate a robot (or a batch of robots) driven by wheel speeds, a twist or a schedule.

    Args:
        robot: a :class:`Robot`, a :class:`RobotBatch` of B robots, or a robot file's path.
        inputs: a typed input (WheelSpeeds, Twists, a schedule); or use one keyword form:
        omega: wheel speeds, rad/s: (n,) constant, one per driven wheel in file order; (N, n),
            row k held over step k; (B, N, n) per member of a batch.
        twist: body twist (u m/s, v m/s, r rad/s): (3,) constant, (N, 3) per step or (B, N, 3);
            turned into wheel speeds with each robot's M; KinematicsError if it cannot make it.
            Steered wheels turn along the twist (flip rule: never more than 90 degrees at once).
        schedule: a schedule (:mod:`wheelsim.simulation.schedule_files`) or a YAML/CSV path.
        duration: s. Default: 10 s for constant inputs, N dt for per-step arrays, the whole
            schedule for a schedule (a shorter duration runs its start).
        dt: step, s. ``duration`` must be a whole number of steps.
        initial: pose at t = 0, (x m, y m, psi **radians**), ground frame; (B, 3) for a batch.
        integrator: ``exact`` (default for held speeds), ``euler`` or ``rk4`` (default for
            linearly interpolated CSV schedules, which ``exact`` cannot integrate).
        interp: ``hold`` or ``linear``, for CSV schedules (overrides the file's setting).
        steer: with ``omega``, the steered wheels' angles, **radians** from body x: (m,)
            constant or (N, m) per step; default their theta in the robot file.

    Returns:
        Trajectory with t (N+1,), pose (N+1, 3), twist (N+1, 3), omega (N+1, n); slip
        (N+1, n) when the wheels can fight (more driven wheels than independent motions),
        side_slip (N+1, k) when some wheels cannot slide; for a batch every array but t has
        a leading axis B. Errors are WheelsimErrors naming these parameters.
    """
    rob = _robot(robot)
    inp = _input(inputs, omega, twist, schedule, steer, interp)
    if integrator is not None and integrator not in METHODS:
        raise OptionError(f"unknown integrator {integrator!r}", source="integrator", hint="choose exact, euler or rk4")
    if duration is not None:
        step_count(duration, dt)
    check_dt(dt)
    size = len(rob) if isinstance(rob, RobotBatch) else None
    eta0 = _initial(initial, size)
    layout = rob.robot if isinstance(rob, RobotBatch) else rob
    steps, columns, blame = _rows(inp, duration, float(dt)), column_bound(layout), \
        "duration" if duration is not None else _input_name(inp)
    check_values(steps, columns, size or 1, blame)
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            if isinstance(rob, RobotBatch):
                traj = _simulate_batch(rob, inp, duration, float(dt), eta0, integrator)
            else:
                traj = _simulate_one(rob, inp, duration, float(dt), eta0, integrator)
    except MemoryError:  # within the bound, but this machine (or its ulimit) has less
        need = (size or 1) * (steps + 1) * columns * 8
        raise OptionError(f"not enough memory for this run: its trajectory alone is {need / 2**30:.3g} GiB",
                          source=blame, hint="a larger dt, a shorter duration" +
                          (" or fewer robots" if size else "")) from None
    # A non-finite twist anywhere reaches the last pose (cumulative sums carry inf and NaN)
    if not np.isfinite(traj.pose[..., -1, :]).all():
        raise OptionError("the motion overflows: wheel speeds or twists this large leave no finite pose",
                          source=_input_name(inp), hint="use physical speeds (rad/s, m/s)")
    return traj


def _robot(robot: object) -> Robot | RobotBatch:
    if isinstance(robot, (Robot, RobotBatch)):
        return robot
    if isinstance(robot, (str, os.PathLike)):
        return load_robot(robot)
    raise OptionError(f"expected a Robot, a RobotBatch or a robot file's path, got {type(robot).__name__}",
                      source="robot")


def _input(inputs: object, omega: Any, twist: Any, schedule: Any, steer: Any, interp: str | None) -> Input:
    """The one input, from the typed form or exactly one keyword form."""
    given = [name for name, value in (("inputs", inputs), ("omega", omega), ("twist", twist), ("schedule", schedule))
             if value is not None]
    if len(given) != 1:
        raise OptionError("give exactly one of omega, twist or schedule" +
                          (f" (got {' and '.join(given)})" if len(given) > 1 else ""),
                          source=given[1] if len(given) > 1 else "omega",
                          hint="pass one of omega=..., twist=... or schedule=...")
    if interp is not None and interp not in ("hold", "linear"):
        raise OptionError(f"unknown interpolation {interp!r}", source="interp", hint="choose hold or linear")
    if steer is not None and omega is None:
        raise OptionError("steering angles go with wheel speeds (omega); twists and schedules steer the wheels "
                          "themselves", source="steer")
    result: Input
    if inputs is not None:
        if not isinstance(inputs, (WheelSpeeds, Twists, SegmentSchedule, TableSchedule)):
            raise OptionError(f"expected WheelSpeeds, Twists or a schedule, got {type(inputs).__name__}",
                              source="inputs", hint="or pass omega=..., twist=... or schedule=...")
        result = inputs
    elif omega is not None:
        result = WheelSpeeds(omega, steer)
    elif twist is not None:
        result = Twists(twist)
    elif isinstance(schedule, (str, os.PathLike)):
        result = load_schedule(schedule, interp)
    elif isinstance(schedule, (SegmentSchedule, TableSchedule)):
        result = schedule
    else:
        raise OptionError(f"expected a schedule or a schedule file's path, got {type(schedule).__name__}",
                          source="schedule")
    if interp is not None:
        if not isinstance(result, TableSchedule):
            raise OptionError("interp applies to CSV schedules only", source="interp")
        result = dataclasses.replace(result, interp="linear" if interp == "linear" else "hold")
    return result


def _input_name(inp: Input) -> str:
    return "omega" if isinstance(inp, WheelSpeeds) else "twist" if isinstance(inp, Twists) else "schedule"


def _initial(initial: Any, size: int | None) -> np.ndarray:
    """The initial pose (3,), or (B, 3) for a batch (a single pose is shared)."""
    shape = "(x m, y m, psi rad)" + (f", or ({size}, 3)" if size else "")
    if isinstance(initial, (str, bytes, dict)):
        raise OptionError(f"initial pose must be 3 numbers {shape}, got {initial!r}", source="initial")
    try:
        eta0 = np.array(initial, dtype=float)
    except (TypeError, ValueError):
        raise OptionError(f"initial pose must be 3 numbers {shape}, got {initial!r:.60}", source="initial") from None
    ok = eta0.shape == (3,) or (size is not None and eta0.shape == (size, 3))
    if not ok or not np.all(np.isfinite(eta0)):
        raise OptionError(f"initial pose must be 3 finite numbers {shape}, got {initial!r:.60}", source="initial")
    return eta0 if size is None else np.array(np.broadcast_to(eta0, (size, 3)))


def _rows(inp: Input, duration: float | None, dt: float) -> int:
    """N, the run's steps, known before any work (a schedule's to the step above)."""
    steps = _steps_of(inp, duration, dt)
    if steps is not None:
        return steps
    if isinstance(inp, (WheelSpeeds, Twists)):  # per-step rows
        return int((inp.omega if isinstance(inp, WheelSpeeds) else inp.twist).shape[-2])
    ratio = inp.duration / dt
    # beyond MAX_STEPS the schedule's own step count refuses it, naming the segment: 0 here
    return max(1, math.ceil(ratio - GRID_TOL)) if ratio <= MAX_STEPS else 0


def _steps_of(inp: Input, duration: float | None, dt: float) -> int | None:
    """N when the duration decides it (given, or the default for constant inputs)."""
    constant = isinstance(inp, (WheelSpeeds, Twists)) and not inp.per_step
    if duration is None and not constant:
        return None
    return step_count(DEFAULT_DURATION if duration is None else duration, dt)


def _total(inp: Input, plan: Plan, duration: float | None, dt: float) -> float:
    """The run's length, s, checking a duration given with per-step inputs agrees with N dt."""
    if duration is not None:
        if isinstance(inp, (WheelSpeeds, Twists)) and inp.per_step and step_count(duration, dt) != plan.steps:
            raise OptionError(f"{plan.steps} rows of per-step inputs at dt {dt:g} s last {plan.steps * dt:g} s, "
                              f"not duration {duration:g} s", source="duration",
                              hint="omit duration, or give one row per step")
        return float(duration)
    if isinstance(inp, (SegmentSchedule, TableSchedule)):
        return inp.duration
    if isinstance(inp, (WheelSpeeds, Twists)) and not inp.per_step:
        return DEFAULT_DURATION
    return plan.steps * dt


def _simulate_one(rob: Robot, inp: Input, duration: float | None, dt: float, eta0: np.ndarray,
                  integrator: str | None) -> Trajectory:
    kin = Kinematics.of(rob)
    drive = Drive(rob) if rob.arrays().steered.any() else None
    plan, kin = make_plan(inp, kin, dt, _steps_of(inp, duration, dt), float(eta0[2]), drive)
    total = _total(inp, plan, duration, dt)
    lim = Limits.of(rob)
    command: np.ndarray | None = None
    notes: tuple[str, ...] = ()
    if lim.any:  # the one place motor limits meet the commands: after the plan, before integration
        plan, command, notes = _limit_plan(plan, inp, kin, drive, lim, dt)
    traj = _run(rob, kin, plan, total, dt, eta0, integrator, drive)
    if command is None:
        return traj
    rows = np.broadcast_to(command, traj.omega.shape) if command.ndim == 1 else \
        command if plan.mode == "linear" else extend(command)
    return dataclasses.replace(traj, command=np.ascontiguousarray(rows), limit_notes=notes)


def _twist_rows(inp: Input, dt: float, rows: int) -> np.ndarray | bool:
    """Which plan rows came from twists (desaturated as a whole) rather than wheel speeds (clipped)."""
    if isinstance(inp, Twists):
        return True
    if not isinstance(inp, SegmentSchedule):
        return False
    mask = np.concatenate([np.full(round(seg.duration / dt), seg.twist is not None) for seg in inp.segments])
    return mask[:rows]


def _limit_plan(plan: Plan, inp: Input, kin: Kinematics, drive: Drive | None, lim: Limits, dt: float
                ) -> tuple[Plan, np.ndarray | None, tuple[str, ...]]:
    """The plan after the motor limits, the commanded wheel speeds (None if nothing changed) and notes."""
    constant = plan.mode == "constant"
    # a constant input stays one row unless something ramps (acceleration, steering rate)
    ramps = lim.accel_limited or (plan.steer is not None and bool(np.isfinite(lim.max_steer_rate).any()))
    if constant:
        reps = plan.steps if ramps else 1
        omega = np.broadcast_to(plan.omega, (reps, len(plan.omega)))
        twist = np.broadcast_to(plan.twist, (reps, 3))
        steer = None if plan.steer is None else np.broadcast_to(plan.steer, (reps, len(plan.steer)))
    else:
        omega, twist, steer = plan.omega, plan.twist, plan.steer

    def forward(w: np.ndarray, s: np.ndarray | None) -> np.ndarray:
        if drive is None or s is None:
            return w @ kin.W.T
        return drive.twist_of(w, s)

    res = limit_commands(omega, twist, _twist_rows(inp, dt, len(omega)), lim, dt, forward, steer,
                         None if drive is None else drive.rest, repeat=plan.steps if constant and not ramps else 1)
    if res is None:
        return plan, None, ()
    if constant and not ramps:
        out = Plan(res.omega[0], res.twist[0], plan.steps, "constant", None if res.steer is None else res.steer[0])
        return out, res.command[0], res.notes
    mode = "hold" if constant else plan.mode
    return Plan(res.omega, res.twist, plan.steps, mode, res.steer), res.command, res.notes


def _run(rob: Robot, kin: Kinematics, plan: Plan, total: float, dt: float, eta0: np.ndarray,
         integrator: str | None, drive: Drive | None) -> Trajectory:
    n_steps = plan.steps
    method = integrator or ("rk4" if plan.mode == "linear" else "exact")
    t = grid_times(n_steps, total)
    steer = plan.steer
    if plan.mode == "constant":
        # the exact closed-form arc at the grid times themselves (t_3 = 0.3, not 3 * 0.1)
        pose = arc(plan.twist, t, eta0) if method == "exact" else \
            integrate_constant(plan.twist, n_steps, dt, eta0, method)
        omega = np.empty((n_steps + 1, len(kin.wheels)))
        omega[:] = plan.omega
        twist = np.empty((n_steps + 1, 3))
        twist[:] = plan.twist
        steer = None if steer is None else np.broadcast_to(steer, (n_steps + 1, len(steer)))
    elif plan.mode == "hold":
        pose = integrate(plan.twist, dt, eta0, method)
        omega, twist = extend(plan.omega), extend(plan.twist)
        steer = None if steer is None else extend(steer)
    else:
        pose = integrate(plan.twist, dt, eta0, method, interp="linear")
        omega, twist = plan.omega, plan.twist
    traj = _trajectory(rob.name, kin, t, pose, twist, omega, method, plan.mode)
    return _with_wheel_angles(traj, rob, drive, steer, dt)


def _fights(kin: Kinematics) -> bool:
    """True when some wheel-speed combinations cannot all be rolled: slip is worth reporting."""
    single = kin.member(0) if kin.batched else kin
    return len(kin.wheels) > 0 and analyze(single).fighting.shape[0] > 0


def _trajectory(name: str, kin: Kinematics, t: np.ndarray, pose: np.ndarray, twist: np.ndarray,
                omega: np.ndarray, method: str, mode: str) -> Trajectory:
    slip = None
    fights = _fights(kin)  # an SVD-based analysis: once, not per branch (half of a short run's time)
    if fights and kin.batched and omega.strides[0] == 0:
        # wheel speeds shared by every member, twist = W omega: slip = (I - M W) omega, one product
        projection = np.eye(len(kin.wheels)) - kin.M @ kin.W
        slip = apply(projection, omega)
    elif fights and kin.batched:
        slip = np.subtract(omega, apply(kin.M, twist))
    elif fights:
        # slip = omega - M zeta, block by block into one buffer (no (N+1, n) temporary)
        slip = np.empty(omega.shape)
        Mt = np.ascontiguousarray(kin.M.T)
        for k0 in range(0, len(slip), ROWS_PER_BLOCK):
            k1 = min(k0 + ROWS_PER_BLOCK, len(slip))
            np.matmul(twist[k0:k1], Mt, out=slip[k0:k1])
            np.subtract(omega[k0:k1], slip[k0:k1], out=slip[k0:k1])
    side = apply(kin.S, twist) if kin.S.shape[-2] else None
    return Trajectory(name, tuple(str(w) for w in kin.wheels), t, pose, twist, omega, slip,
                      tuple(str(w) for w in kin.sliding_wheels), side,
                      integrator=method, interp="linear" if mode == "linear" else "hold")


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


# --------------------------------------------------------------------------------------
# batches


def _simulate_batch(batch: RobotBatch, inp: Input, duration: float | None, dt: float, eta0: np.ndarray,
                    integrator: str | None) -> Trajectory:
    """B robots at once: one array operation per stage, never a loop over members, except for
    layouts whose wheels turn (steered wheels, castors) and schedules with twist segments,
    whose per-step systems differ member by member; those run member by member."""
    arrays = batch.arrays()
    per_member = arrays.steered.any() or arrays.castor.any() or (
        isinstance(inp, SegmentSchedule) and any(seg.twist is not None for seg in inp.segments))
    if per_member:
        return _stack([_simulate_one(batch[i], _member_input(inp, i, len(batch)), duration, dt, eta0[i], integrator)
                       for i in range(len(batch))])
    kin = Kinematics.of(batch)
    size, n = len(batch), len(kin.wheels)
    layout = Kinematics.of(batch.robot)
    inp_w: WheelSpeeds | Twists
    if isinstance(inp, (SegmentSchedule, TableSchedule)):
        plan = resolve(inp, layout, dt, _steps_of(inp, duration, dt), 0.0)
        inp_w = WheelSpeeds(plan.omega)
        linear = plan.mode == "linear"
    else:
        inp_w, linear = inp, False
    steps = _steps_of(inp_w, duration, dt)
    if isinstance(inp_w, WheelSpeeds):
        kin.require_driven()
        w = inp_w.omega
        if w.shape[-1] != n or (w.ndim == 3 and len(w) != size):
            raise OptionError(f"expected wheel speeds of shape ({n},), (N, {n}) or ({size}, N, {n}), got {w.shape}",
                              source="omega")
        if w.ndim == 2:
            w = np.broadcast_to(w, (size,) + w.shape)
        omega = np.broadcast_to(w, (size, n)) if w.ndim == 1 else w
        twist = apply(kin.W, omega)
    else:
        z = inp_w.twist
        if z.ndim == 3 and len(z) != size:
            raise OptionError(f"expected twists of shape (3,), (N, 3) or ({size}, N, 3), got {z.shape}", source="twist")
        twist = np.broadcast_to(z, (size,) + z.shape) if z.ndim < 3 else z
        try:
            omega = kin.inverse(twist)
        except WheelsimError as exc:
            raise exc.where("twist") from None
    lim = Limits.of(batch.robot)
    command: np.ndarray | None = None
    notes: tuple[str, ...] = ()
    constant_total = None
    if lim.any:  # as _simulate_one: the motor limits between the commands and the integration
        ramps = lim.accel_limited
        rows = omega[:, None, :] if omega.ndim == 2 else omega
        zrows = twist[:, None, :] if twist.ndim == 2 else twist
        n_const = int(steps) if steps is not None else step_count(DEFAULT_DURATION, dt)
        if omega.ndim == 2 and ramps:
            rows = np.broadcast_to(rows, (size, n_const, n))
            zrows = np.broadcast_to(zrows, (size, n_const, 3))
        res = limit_commands(rows, zrows, isinstance(inp_w, Twists), lim, dt, lambda w, _s: apply(kin.W, w),
                             repeat=n_const if omega.ndim == 2 and not ramps else 1)
        if res is not None:
            notes = res.notes
            if omega.ndim == 2 and not ramps:
                omega, twist, command = res.omega[:, 0], res.twist[:, 0], res.command[:, 0]
            else:
                if omega.ndim == 2:
                    constant_total = DEFAULT_DURATION if duration is None else float(duration)
                omega, twist, command = res.omega, res.twist, res.command
    method = integrator or ("rk4" if linear else "exact")
    if omega.ndim == 2:  # constant inputs
        n_steps = int(steps) if steps is not None else step_count(DEFAULT_DURATION, dt)
        total = DEFAULT_DURATION if duration is None else float(duration)
        t = grid_times(n_steps, total)
        pose = arc(twist, t, eta0) if method == "exact" else integrate_constant(twist, n_steps, dt, eta0, method)
        omega_rows = np.broadcast_to(omega[:, None, :], (size, n_steps + 1, n))
        twist_rows = np.broadcast_to(twist[:, None, :], (size, n_steps + 1, 3))
    else:
        n_steps = omega.shape[1] - (1 if linear else 0)
        if duration is not None and step_count(duration, dt) != n_steps:
            raise OptionError(f"{n_steps} rows of per-step inputs at dt {dt:g} s last {n_steps * dt:g} s, "
                              f"not duration {duration:g} s", source="duration", hint="omit duration, or give one row per step")
        total = float(duration) if duration is not None else constant_total if constant_total is not None else \
            inp.duration if isinstance(inp, (SegmentSchedule, TableSchedule)) else n_steps * dt
        t = grid_times(n_steps, total)
        pose = integrate(twist, dt, eta0, method, interp="linear" if linear else "hold")
        omega_rows = omega if linear else _extend_batch(omega)
        twist_rows = twist if linear else _extend_batch(twist)
    traj = _trajectory(batch.robot.name, kin, t, pose, twist_rows, omega_rows, method, "linear" if linear else "hold")
    if command is None:
        return traj
    rows_cmd = np.broadcast_to(command[:, None, :], omega_rows.shape) if command.ndim == 2 else \
        command if linear else _extend_batch(command)
    return dataclasses.replace(traj, command=np.ascontiguousarray(rows_cmd), limit_notes=notes)


def _extend_batch(rows: np.ndarray) -> np.ndarray:
    """(B, N, c) held values -> (B, N+1, c), the last row repeated.

    Rows shared by every member (a broadcast view) stay one view of the (N+1, c) rows.
    """
    if rows.strides[0] == 0:
        return np.broadcast_to(extend(rows[0]), (rows.shape[0], rows.shape[1] + 1, rows.shape[2]))
    out = np.empty((rows.shape[0], rows.shape[1] + 1, rows.shape[2]))
    out[:, :-1] = rows
    out[:, -1] = rows[:, -1]
    return out


def _member_input(inp: Input, i: int, size: int) -> Input:
    """Member i's share of an input given per member ((B, N, ...) arrays), else the input itself."""
    if isinstance(inp, WheelSpeeds) and inp.omega.ndim == 3:
        return WheelSpeeds(inp.omega[i], inp.steer)
    if isinstance(inp, Twists) and inp.twist.ndim == 3:
        return Twists(inp.twist[i])
    return inp


def _stack(members: list[Trajectory]) -> Trajectory:
    """Member trajectories of one layout and grid -> one batched Trajectory."""
    first = members[0]
    arrays: dict[str, Any] = {}
    for field in ("pose", "twist", "omega", "slip", "side_slip", "steer", "swivel"):
        value = getattr(first, field)
        arrays[field] = None if value is None else np.stack([getattr(m, field) for m in members])
    return dataclasses.replace(first, **arrays)
