"""UMBmark: Borenstein and Feng's bidirectional square test, and its correction of a
differential drive's two dominant systematic errors (Borenstein & Feng 1996, "Measurement
and correction of systematic odometry errors in mobile robots", IEEE Transactions on
Robotics and Automation 12(6), 869-880; the derivation in our frame is docs/provenance.md).

One robot (the error file's first true robot: file + bias + one draw of the spread) drives a
square of side L five times clockwise and five times counter-clockwise, each run with fresh
slip and encoder noise. Its controller and its odometry use the file's parameters, so the
odometry believes every run closed the square. The return error of a run is
eps = (x, y)_true - (x, y)_odometry (the paper's absolute minus calculated).

    centroids  c_cw, c_ccw = mean eps of each direction;  E_max,syst = max(|c_cw|, |c_ccw|)
    alpha = (x_cw + x_ccw) / (-4 L) = (y_cw - y_ccw) / (-4 L)   turn error per corner, rad
    beta  = (x_cw - x_ccw) / (-4 L) = (y_cw + y_ccw) / (-4 L)   heading curl per leg, rad
    E_b = (pi/2) / (pi/2 - alpha)                              true / nominal track
    R = (L / 2) / sin(beta / 2);  E_d = (R + b/2) / (R - b/2)  right / left wheel diameter
    corrected: a_L = (a_L + a_R) / (E_d + 1), a_R = (a_L + a_R) E_d / (E_d + 1), dy *= E_b

alpha and beta are each the mean of their x and y estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import KinematicsError, OptionError
from ..kinematics.jacobian import Kinematics
from ..kinematics.limits import Limits, desaturate
from ..model.robot import Robot
from ..simulation.timegrid import count_text
from .batchmotion import check_batchable
from .drift import Study, drive_runs
from .errorfile import Tolerances
from .perturb import ENCODERS, SLIP, check_seed, draw_block, generator

MAX_STEPS = 5_000_000
"""Most steps of one square (each way)."""
RUNS = 5
"""Runs each way (Borenstein and Feng's protocol)."""


@dataclass(frozen=True)
class Umbmark:
    """The outcome of the test.

    Attributes:
        cw, ccw: (runs, 2) return errors (true - odometry), m.
        side: L, m.
        alpha, beta: rad (None unless a differential drive); e_d, e_b likewise.
        corrected: the corrected robot (None unless a differential drive).
    """

    cw: np.ndarray
    ccw: np.ndarray
    side: float
    alpha: float | None
    beta: float | None
    e_d: float | None
    e_b: float | None
    corrected: Robot | None

    @property
    def cw_centroid(self) -> np.ndarray:
        return self.cw.mean(axis=0)

    @property
    def ccw_centroid(self) -> np.ndarray:
        return self.ccw.mean(axis=0)

    @property
    def e_max_syst(self) -> float:
        """Borenstein and Feng's measure of systematic odometry error, m."""
        return float(max(np.hypot(*self.cw_centroid), np.hypot(*self.ccw_centroid)))


def square_steps(robot: Robot, side: float, direction: int, speed: float, turn_rate: float, dt: float) -> np.ndarray:
    """Wheel angles per step (N, n) of the nominal square: forward ``side`` m, turn 90 degrees
    (left for direction +1, right for -1), four times; speeds from the robot file's M."""
    for value, name in ((side, "side"), (speed, "speed"), (turn_rate, "turn_rate"), (dt, "dt")):
        if not (math.isfinite(value) and value > 0):
            raise OptionError(f"must be a positive number, got {value!r}", source=name)
    kin = Kinematics.of(robot)
    size = 2 * kin.length
    if side < size:
        raise OptionError(f"a square of side {side:g} m is smaller than robot {robot.name!r} ({size:.3g} m across "
                          "its wheels): UMBmark's small-error model needs a square several times its size", source="side",
                          hint="e.g. side=4, Borenstein and Feng's square")
    _within_limits(robot, kin, np.array([speed, 0.0, 0.0]), "speed", "drives straight at", "m/s")
    _within_limits(robot, kin, np.array([0.0, 0.0, turn_rate]), "turn_rate", "turns on the spot at", "rad/s")
    leg_steps, turn_steps = side / speed / dt, (math.pi / 2) / turn_rate / dt
    if not 4 * (leg_steps + turn_steps) <= MAX_STEPS:  # also an overflow to inf
        # name the value furthest from its default in the direction that adds steps (--side 1e9: side)
        growth = {"side": side / 4.0, "speed": 0.4 / speed, "turn_rate": 0.5 / turn_rate, "dt": 0.01 / dt}
        blame = max(growth, key=lambda k: growth[k])
        total = 4 * (leg_steps + turn_steps)
        count = count_text(total) if math.isfinite(total) else "more than 1e308"
        raise OptionError(f"a square of side {side:g} m at {speed:g} m/s, turning at {turn_rate:g} rad/s, takes "
                          f"{count} steps of dt {dt:g} s; at most {MAX_STEPS:,} are allowed", source=blame,
                          hint="a smaller side, a faster speed or turn rate, or a larger dt")
    legs = max(1, round(leg_steps))
    turns = max(1, round(turn_steps))
    forward = kin.inverse(np.array([side / (legs * dt), 0.0, 0.0])) * dt
    turn = kin.inverse(np.array([0.0, 0.0, direction * (math.pi / 2) / (turns * dt)])) * dt
    one = np.vstack([np.tile(forward, (legs, 1)), np.tile(turn, (turns, 1))])
    return np.tile(one, (4, 1))


def _within_limits(robot: Robot, kin: Kinematics, twist: np.ndarray, name: str, motion: str, unit: str) -> None:
    """Refuse a square's speed or turn rate (the ``name`` component of ``twist``) that needs a
    wheel beyond its max_speed: the test is of the motion asked for, which the robot cannot make.
    (A drift study's command is clipped, as a motor controller clips it, and said so.)"""
    lim = Limits.of(robot)
    if not lim.speed_limited:
        return
    column = {w: i for i, w in enumerate(kin.wheels)}
    omega = kin.inverse(twist)[[column[w] for w in lim.wheels]]
    _, scale, limiting = desaturate(omega, lim.max_speed)
    if float(scale) >= 1.0:
        return
    i = int(np.argmax(limiting))
    value = float(np.max(np.abs(twist)))
    raise OptionError(f"{value:g} {unit} needs wheel {lim.wheels[i]!r} at {abs(float(omega[i])):.4g} rad/s, "
                      f"beyond its max_speed {float(lim.max_speed[i]):.4g} rad/s: robot {robot.name!r} {motion} "
                      f"{value * float(scale):.4g} {unit} at most", source=name)


def differential_pair(robot: Robot) -> tuple[int, int] | None:
    """(left, right) wheel indices of a differential drive (two driven wheels on one axle,
    rolling along body x, on either side), else None."""
    w = robot.arrays()
    idx = [i for i in range(len(w.names)) if w.driven[i]]
    if len(idx) != 2:
        return None
    i, j = idx
    if not (np.allclose(w.theta[idx], 0) and np.allclose(w.phi[idx], 0) and abs(w.dx[i] - w.dx[j]) < 1e-12):
        return None
    if w.dy[i] * w.dy[j] >= 0:
        return None
    return (i, j) if w.dy[i] > 0 else (j, i)


def umbmark(robot: Robot, tol: Tolerances, seed: int, side: float = 4.0, runs: int = RUNS, speed: float = 0.4,
            turn_rate: float = 0.5, dt: float = 0.01) -> Umbmark:
    """Run the bidirectional square test on the error file's first true robot."""
    if isinstance(runs, bool) or not 1 <= runs <= 1000:
        raise OptionError(f"runs each way must be from 1 to 1000, got {runs!r}", source="runs")
    seed = check_seed(seed)
    check_batchable(robot)  # before the square's inverse kinematics, which a steered robot fails
    params = np.repeat(draw_block(robot, tol, seed, 0, 1), runs, axis=0)  # one robot, driven again and again
    errors = []
    for stream, direction in ((0, -1), (1, +1)):
        dphi = square_steps(robot, side, direction, speed, turn_rate, dt)
        study = Study(robot, tol, seed, dphi, dt)
        # noise of the cw runs from block 1's streams, ccw from block 2's (block 0 drew the robot)
        truth, odometry = drive_runs(study, params, generator(seed, 1 + stream, SLIP),
                                     generator(seed, 1 + stream, ENCODERS))
        errors.append(truth[:, -1, :2] - np.broadcast_to(odometry, truth.shape)[:, -1, :2])
    cw, ccw = errors
    pair = differential_pair(robot)
    if pair is None:
        return Umbmark(cw, ccw, side, None, None, None, None, None)
    (xc, yc), (xa, ya) = (float(v) for v in cw.mean(axis=0)), (float(v) for v in ccw.mean(axis=0))
    alpha = 0.5 * ((xc + xa) / (-4 * side) + (yc - ya) / (-4 * side))
    beta = 0.5 * ((xc - xa) / (-4 * side) + (yc + ya) / (-4 * side))
    left, right = pair
    w = robot.arrays()
    track = float(w.dy[left] - w.dy[right])
    e_b = (math.pi / 2) / (math.pi / 2 - alpha)
    if abs(beta) < 1e-15:
        e_d = 1.0
    else:
        radius = (side / 2) / math.sin(beta / 2)
        if abs(radius) <= track / 2:
            raise KinematicsError(f"the square of side {side:g} m curls by {math.degrees(beta):.3g} degrees per leg: "
                                  "too much for UMBmark's small-error model", source=tol.source,
                                  hint="check the biases of the radii and the slip; UMBmark assumes errors that "
                                       "bend each leg by a few degrees at most")
        e_d = (radius + track / 2) / (radius - track / 2)
    return Umbmark(cw, ccw, side, alpha, beta, e_d, e_b, corrected(robot, pair, e_d, e_b))


def corrected(robot: Robot, pair: tuple[int, int], e_d: float, e_b: float) -> Robot:
    """The robot file with Borenstein and Feng's corrections: the radii split by E_d (their
    sum kept) and the track scaled by E_b (its centre kept)."""
    left, right = pair
    data = robot.model_dump(exclude_none=True)
    wheels = data["wheels"]
    total = wheels[left]["a"] + wheels[right]["a"]
    centre = 0.5 * (wheels[left]["dy"] + wheels[right]["dy"])
    new = {left: total / (e_d + 1), right: total * e_d / (e_d + 1)}
    for i in (left, right):
        wheels[i]["a"] = new[i]
        wheels[i]["dy"] = centre + e_b * (wheels[i]["dy"] - centre)
    return Robot.model_validate(data)
