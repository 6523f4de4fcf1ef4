"""Dead reckoning: wheel angle increments -> poses, by the simulator's exact integration.

Each step's wheel angle increments (rad) over its own duration t_{k+1} - t_k give a body
displacement W dphi (or a steered robot's W at that step's steering angles), integrated as an
SE(2) exponential. The exact step depends only on the displacement, not on how long it took,
so the simulator is run on the increments as speeds over steps of 1 "second" and its rates
(twist, wheel speeds, slip) are divided by each step's real duration afterwards: uneven time
stamps are integrated exactly, with the very code ``wheelsim run`` uses. The robot file's
motor and steering limits are left out: they bound what a controller may command, and
odometry integrates what the encoders measured (an increment over a 1 s step of the
simulator is no speed, and a sparse log's would otherwise be clipped).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..model.robot import Robot
from ..simulation.trajectory import Trajectory
from .logfile import EncoderLog


def dead_reckon(robot: Robot, log: EncoderLog, ticks_per_rev: int | None = None, initial: Any = None,
                increments: np.ndarray | None = None) -> Trajectory:
    """The odometry of ``log``: poses (N+1, 3) at the log's times, ground frame.

    Args:
        robot: the robot whose (nominal) parameters turn wheel angles into motion.
        log: the encoder log (see :mod:`wheelsim.odometry.logfile`).
        ticks_per_rev: for a log of ticks.
        initial: start pose (x m, y m, psi rad); default the log's first ground-truth pose,
            else the origin.
        increments: (N, n) wheel angle increments, rad, instead of the log's (calibration
            reuses one log with corrected readings).

    Returns:
        A Trajectory like a run's: t the log's times, twist (N+1, 3) and omega (N+1, n) the
        mean rates over each step (row k over [t_k, t_k+1), the last row repeated), steer the
        logged angles.
    """
    from ..simulation.simulator import simulate

    step = log.increments(ticks_per_rev) if increments is None else increments
    if initial is None:
        initial = log.truth[0] if log.truth is not None else (0.0, 0.0, 0.0)
    steer = None if log.steer is None else log.steer[:-1]
    traj = simulate(unlimited(robot), omega=step, dt=1.0, initial=initial, steer=steer)
    return rescale(traj, log.t)


LIMITS = ("max_speed", "max_accel", "max_steer", "max_steer_rate")


def unlimited(robot: Robot) -> Robot:
    """The robot without its motor and steering limits (only limits are removed: no validation
    is needed, the copy is the same valid robot)."""
    if not any(getattr(w, name) is not None for w in robot.wheels for name in LIMITS):
        return robot
    wheels = [w.model_copy(update=dict.fromkeys(LIMITS)) for w in robot.wheels]
    return robot.model_copy(update={"wheels": wheels})


def rescale(traj: Trajectory, t: np.ndarray) -> Trajectory:
    """A trajectory simulated on steps of 1 s, put on the real times ``t`` (N+1,): every rate
    (twist, wheel speeds, slips) of step k divided by t_{k+1} - t_k."""
    dt = np.diff(t)
    per_row = np.append(dt, dt[-1])[:, None]
    changes: dict[str, Any] = {"t": np.asarray(t, float).copy()}
    for name in ("twist", "omega", "slip", "side_slip"):
        value = getattr(traj, name)
        if value is not None:
            changes[name] = value / per_row
    return dataclasses.replace(traj, **changes)
