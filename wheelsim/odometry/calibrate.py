"""Calibration: the wheel parameters that make a log's odometry match its ground truth.

Nonlinear least squares (scipy.optimize.least_squares, trust-region reflective) over chosen
parameters and the start pose: the residuals are odometry - truth at every log row, x and y in
m and psi times the robot's characteristic length L (its RMS wheel distance from the origin),
so a heading error weighs like the position error it causes at the wheels. Standard errors
come from the Jacobian at the solution, cov = s^2 (J^T J)^-1 with s^2 = RSS / (m - p): they
hold when the truth's errors are independent with sd s in x, y and s / L in psi.

A fit that does not converge, or whose residuals or standard errors are not finite, is
refused (LogFileError naming the log): its estimate would be no calibration, and a file
written from it would be the nominal one relabelled.

A parameter set the log cannot separate (a rank-deficient Jacobian: two radii from a log that
never turns the wheels differently, dx of a wheel of a robot that never yaws) is refused,
naming the parameters of the null direction.

Parameters: ``a``, ``theta``, ``dx``, ``dy``, ``phi`` (every wheel that has it) or
``a.<wheel>`` (one wheel). Values in SI units and radians inside; reported in the robot file's
units (angles in its angle_unit). A steered wheel's theta is an offset of its logged angles.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from ..errors import LogFileError, OptionError, WheelsimError
from ..kinematics.jacobian import Kinematics
from ..model.robot import Robot, WheelKind
from .deadreckon import dead_reckon
from .errorfile import ANGLES, PARAMETERS
from .logfile import EncoderLog

RANK_TOL = 1e-7
"""Smallest singular value of the column-normalised Jacobian, relative to its largest."""


@dataclass(frozen=True)
class Calibration:
    """A finished fit.

    Attributes:
        names: the fitted parameters, e.g. ``a.left``.
        nominal, estimate, stderr: (p,) in the robot file's units (m, angle_unit).
        start: (3,) fitted start pose (x m, y m, psi rad).
        rms_before, rms_after: (2,) RMS position residual (m) and heading residual (rad),
            with the file's parameters from the log's first true pose, and after the fit.
        robot: the calibrated robot.
        source: the log the fit was made to (for messages).
    """

    names: tuple[str, ...]
    nominal: np.ndarray
    estimate: np.ndarray
    stderr: np.ndarray
    start: np.ndarray
    rms_before: np.ndarray
    rms_after: np.ndarray
    robot: Robot
    source: str = "<log>"

    @property
    def worse(self) -> tuple[str, ...]:
        """``position`` and/or ``heading`` when the fit left that RMS residual larger than the
        file's parameters did (the fit minimises their weighted sum, so one can grow when the
        log's units are off, e.g. psi in degrees)."""
        # a relative margin: a residual already at round-off may move by round-off either way
        return tuple(name for name, b, a in zip(("position", "heading"), self.rms_before, self.rms_after)
                     if a > b * (1 + 1e-9) + 1e-12)


def parameters(robot: Robot, fit: str) -> list[tuple[str, int]]:
    """``"a,dy.left"`` -> [(parameter, wheel index), ...] for every named parameter."""
    names = robot.wheel_names
    kinds = [w.type for w in robot.wheels]
    out: list[tuple[str, int]] = []
    for item in [p.strip() for p in fit.split(",") if p.strip()]:
        param, _, wheel = item.partition(".")
        if param not in PARAMETERS:
            raise OptionError(f"unknown parameter {param!r}", source="fit", hint="choose from " + ", ".join(PARAMETERS)
                              + ", each alone (every wheel) or as PARAM.WHEEL")
        if wheel and wheel not in names:
            raise OptionError(f"robot {robot.name!r} has no wheel {wheel!r}", source="fit",
                              hint="wheels: " + ", ".join(names))
        if param == "phi" and wheel and kinds[names.index(wheel)] != WheelKind.ROLLER:
            raise OptionError(f"wheel {wheel!r} is a {kinds[names.index(wheel)]} wheel and has no rollers",
                              source="fit", hint="phi (the roller angle) applies to roller wheels only")
        for i, name in enumerate(names):
            if wheel in ("", name) and not (param == "phi" and kinds[i] != WheelKind.ROLLER) and (param, i) not in out:
                if kinds[i] == WheelKind.CASTOR and not wheel:
                    continue  # a castor moves nothing the log can see
                out.append((param, i))
    if not out:
        if any(p.strip().partition(".")[0] == "phi" for p in fit.split(",")) and WheelKind.ROLLER not in kinds:
            raise OptionError(f"robot {robot.name!r} has no roller wheels: phi (the roller angle) applies to roller "
                              "wheels only", source="fit", hint="fit a, theta, dx or dy, e.g. --fit a,dy")
        raise OptionError(f"nothing to fit in {fit!r}", source="fit", hint="e.g. --fit a,dy")
    return out


def _robot_with(robot: Robot, chosen: list[tuple[str, int]], values: np.ndarray) -> Robot:
    data = robot.model_dump(mode="json", exclude_none=True)
    to_file = math.degrees if robot.angle_unit == "deg" else float
    for (param, i), value in zip(chosen, values):
        data["wheels"][i][param] = to_file(float(value)) if param in ANGLES else float(value)
    return Robot.model_validate(data)


def calibrate(robot: Robot, log: EncoderLog, fit: str = "a", ticks_per_rev: int | None = None) -> Calibration:
    """Fit ``fit``'s parameters of ``robot`` (and the start pose) to ``log``'s ground truth."""
    from scipy.optimize import least_squares

    if log.truth is None:
        raise LogFileError("no ground-truth x,y,psi columns", source=log.source, line=1)
    chosen = parameters(robot, fit)
    labels = tuple(f"{p}.{robot.wheel_names[i]}" for p, i in chosen)
    w = robot.arrays()
    file_values = np.array([getattr(w, p)[i] for p, i in chosen])
    steps = log.increments(ticks_per_rev)
    truth = log.truth
    length = Kinematics.of(robot).length
    steered = [k == WheelKind.STEERED for k in w.kind]
    steer_col = {name: j for j, name in enumerate(log.steer_wheels)}

    def poses(x: np.ndarray) -> np.ndarray:
        values, start = x[:-3], x[-3:]
        try:
            candidate = _robot_with(robot, chosen, values)
        except (ValidationError, WheelsimError):  # a step of the solver left the valid robots (a radius <= 0)
            raise _Invalid(", ".join(f"{n} = {v:.3g}" for n, v in zip(labels, values))) from None
        used = log
        if log.steer is not None:  # a steered wheel's theta shifts its logged steering angles
            steer = log.steer.copy()
            for (param, i), value, base in zip(chosen, values, file_values):
                if param == "theta" and steered[i]:
                    steer[:, steer_col[robot.wheel_names[i]]] += value - base
            used = dataclasses.replace(log, steer=steer)
        return dead_reckon(candidate, used, increments=steps, initial=start).pose

    def residuals(x: np.ndarray) -> np.ndarray:
        r = poses(x) - truth
        # headings compared on the circle: a log's psi wrapped to (-pi, pi] (most mocap systems)
        # differs from the odometry's unwrapped one by whole turns, which are no error
        r[:, 2] = (r[:, 2] + math.pi) % (2 * math.pi) - math.pi
        r[:, 2] *= length
        return r.ravel()

    x0 = np.concatenate([file_values, truth[0]])
    scale = np.array([max(abs(v), 1e-3) if p not in ANGLES else 0.01 for (p, _), v in zip(chosen, file_values)]
                     + [1.0, 1.0, 0.1])
    before = residuals(x0)
    if not _finite_sum_of_squares(before):
        raise LogFileError("the odometry's residuals against the ground truth are too large to fit (their sum of "
                           "squares is not finite)", source=log.source,
                           hint="x, y in metres and psi in radians, within the 10 km wheelsim models")
    _check_rank(_jacobian(residuals, x0, scale) * scale, labels)
    try:
        # scipy's own overflow warnings are no message for a user: the result is checked below
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            result = least_squares(residuals, x0, method="trf", x_scale=scale, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    except _Invalid as exc:
        raise LogFileError(f"the fit left the robots wheelsim can model (at {exc}): the log does not fit this robot",
                           source=log.source, hint=_UNITS_HINT) from None
    if not result.success:
        raise LogFileError(f"the fit did not converge ({result.message})", source=log.source, hint=_UNITS_HINT)
    J = result.jac
    if not (np.all(np.isfinite(J)) and _finite_sum_of_squares(result.fun)):
        raise LogFileError("the fit's residuals are not finite", source=log.source, hint=_UNITS_HINT)
    _check_rank(J * scale, labels)
    dof = max(len(result.fun) - len(x0), 1)
    s2 = float(result.fun @ result.fun) / dof
    with np.errstate(all="ignore"):
        cov = np.linalg.inv(J.T @ J) * s2
        stderr = np.sqrt(np.diag(cov))[:-3]
    if not np.all(np.isfinite(stderr)):
        raise LogFileError("the fit's standard errors are not finite", source=log.source, hint=_UNITS_HINT)
    unit = np.array([math.degrees(1.0) if p in ANGLES and robot.angle_unit == "deg" else 1.0 for p, _ in chosen])
    return Calibration(labels, file_values * unit, result.x[:-3] * unit, stderr * unit, result.x[-3:],
                       _rms(before, length), _rms(result.fun, length), _robot_with(robot, chosen, result.x[:-3]),
                       log.source)


_UNITS_HINT = "check the log's units (x, y in m, psi in rad) and its ground truth, or fit fewer parameters"


class _Invalid(Exception):
    """A parameter vector that is no valid robot (raised through least_squares, caught around it)."""


def _finite_sum_of_squares(r: np.ndarray) -> bool:
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.all(np.isfinite(r))) and math.isfinite(float(r @ r))


def _jacobian(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Central differences of f at x, steps 1e-6 of each parameter's scale."""
    columns = []
    for j in range(len(x)):
        h = np.zeros_like(x)
        h[j] = 1e-6 * scale[j]
        columns.append((f(x + h) - f(x - h)) / (2 * h[j]))
    return np.stack(columns, axis=1)


def _rms(r: np.ndarray, length: float) -> np.ndarray:
    rows = r.reshape(-1, 3)
    return np.array([math.sqrt(float(np.mean(rows[:, 0] ** 2 + rows[:, 1] ** 2))),
                     math.sqrt(float(np.mean(rows[:, 2] ** 2))) / length])


def _check_rank(J: np.ndarray, labels: tuple[str, ...]) -> None:
    """Refuse a Jacobian (m, p + 3), its columns scaled by typical parameter changes, whose
    fitted parameters the log cannot separate."""
    norms = np.linalg.norm(J, axis=0)
    names = list(labels) + ["start x", "start y", "start psi"]
    dead = [names[j] for j in range(len(labels)) if norms[j] <= RANK_TOL * norms.max()]
    if dead:
        raise OptionError(f"the log does not depend on {', '.join(dead)} at all: it cannot be fitted",
                          source="fit", hint="drive the robot so that those parameters change the path")
    _, s, vt = np.linalg.svd(J / np.where(norms > 0, norms, 1.0), full_matrices=False)
    if s[-1] < RANK_TOL * s[0]:
        null = vt[-1]
        involved = [names[j] for j in np.argsort(-np.abs(null)) if abs(null[j]) > 0.2]
        raise OptionError(f"the log cannot separate {', '.join(involved)} (their effects on the path are "
                          "the same, to first order)", source="fit",
                          hint="fit fewer of them, or use a log that drives the robot differently (turns, strafes)")
