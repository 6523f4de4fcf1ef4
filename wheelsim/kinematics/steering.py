"""Steered wheels: steering angles for a twist (the flip rule), and kinematics at those angles.

Pure numpy. Angles in radians, body frame B. A steered wheel (a swerve module, a car's front
wheel) points its drive axis x_c along the velocity of its contact point,
``(u - r dy, v + r dx)``; its steering angle replaces its mounting angle theta in the
wheel rows of kinematics.
"""

from __future__ import annotations

import numpy as np

from ..model.robot import Robot, WheelArrays
from .jacobian import Kinematics

STILL = 1e-12
"""Contact speeds (m/s) below this leave a module's angle where it is."""


def hold_while_still(angles: np.ndarray, moving: np.ndarray, start: np.ndarray) -> np.ndarray:
    """angles (N, m) where ``moving`` (N, m), else the last moving row's angle (``start`` (m,)
    before the first): a wheel that stands still keeps the angle it had."""
    seq = np.vstack([start[None, :], angles])
    index = np.where(np.vstack([np.ones((1, len(start)), bool), moving]), np.arange(len(seq))[:, None], 0)
    np.maximum.accumulate(index, axis=0, out=index)
    return np.take_along_axis(seq, index, axis=0)[1:]


def steering_angles(w: WheelArrays, twist: np.ndarray, current: np.ndarray | None = None) -> np.ndarray:
    """Steering angles (..., m) of the steered wheels for twists (..., 3), radians.

    The flip rule: a module never turns more than 90 degrees from ``current`` (its present
    angle, (m,); default its mounting angle); it reverses its wheel instead, which the wheel
    speed from kinematics then shows as a negative omega. At zero contact speed a module
    keeps its angle. For a sequence of twists (N, 3) each row starts from the previous
    row's angles, so modules turn continuously.
    """
    steered = w.steered
    zeta = np.asarray(twist, float)
    vx = zeta[..., 0:1] - zeta[..., 2:3] * w.dy[steered]
    vy = zeta[..., 1:2] + zeta[..., 2:3] * w.dx[steered]
    start = w.theta[steered] if current is None else np.asarray(current, float)
    raw = np.arctan2(vy, vx)
    moving = np.hypot(vx, vy) > STILL
    if zeta.ndim == 1:
        return np.where(moving, _nearest(raw, start), start)
    seq = np.vstack([start[None, :], hold_while_still(raw, moving, start)])
    # Modules may flip by 180 degrees: unwrapping with period pi keeps every turn within 90.
    return np.unwrap(seq, period=np.pi, axis=0)[1:]


def _nearest(raw: np.ndarray, start: np.ndarray) -> np.ndarray:
    """raw or raw + pi, whichever is within 90 degrees of start (wrapped like start)."""
    delta = (raw - start + np.pi / 2) % np.pi - np.pi / 2
    return start + delta


def steered_kinematics(robot: Robot, twist: np.ndarray, current: np.ndarray | None = None
                       ) -> tuple[Kinematics, np.ndarray]:
    """Kinematics with every steered wheel turned for ``twist`` (3,), and those angles (m,)."""
    steer = steering_angles(robot.arrays(), twist, current)
    return kinematics_at(robot, steer), steer


def kinematics_at(robot: Robot, steer: np.ndarray) -> Kinematics:
    """Kinematics with the steered wheels at angles ``steer`` (m,), rad."""
    w = robot.arrays()
    theta = w.theta.copy()
    theta[w.steered] = steer
    return Kinematics.of(robot, theta)
