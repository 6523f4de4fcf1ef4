"""The Trajectory: the arrays of a simulated run (their CSV form is wheelsim.output.csvfile).

Shapes: t (N+1,), pose (N+1, 3) = (x m, y m, psi rad) in the ground frame with psi
unwrapped; twist (N+1, 3) = (u m/s, v m/s, r rad/s) in the body frame; omega (N+1, n) in
rad/s, one column per driven wheel in file order. Row k is the state at t_k. For held
(zero-order hold) wheel speeds, twist and omega in row k are the values applied over
[t_k, t_k+1); the last row repeats the last step's values so every column has N+1 rows.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import OptionError
from ..kinematics.limits import Limits
from ..model.robot import Robot

BASE_COLUMNS = ("t", "x", "y", "psi", "u", "v", "r")


@dataclass(frozen=True)
class Trajectory:
    """A simulated run (of one robot, or of a RobotBatch: then every array but t has a leading B).

    Attributes:
        robot: robot name.
        wheels: names of the driven wheels, the columns of omega and slip.
        t: (N+1,) s.
        pose: (N+1, 3) x, y (m), psi (rad, unwrapped), ground frame.
        twist: (N+1, 3) u, v (m/s), r (rad/s), body frame.
        omega: (N+1, n) wheel speeds, rad/s.
        slip: (N+1, n) rolling slip omega - M zeta, rad/s, or None when the wheels cannot fight.
        side_wheels: names of wheels with a sliding constraint, the columns of side_slip.
        side_slip: (N+1, k) side slip ydot_c / a, rad/s, or None.
        steer_wheels: names of the steered wheels, the columns of steer.
        steer: (N+1, m) steering angles, rad from body x, or None for robots without steered wheels.
        castor_wheels: names of the castors, the columns of swivel.
        swivel: (N+1, c) castor swivel angles (heading of the castor wheel), rad, or None.
        integrator: the scheme that made ``pose``: exact, euler or rk4 (metadata).
        interp: ``hold`` (row k of twist/omega applies over [t_k, t_k+1)) or ``linear``
            (row k is the value at t_k, linear in between).
    """

    robot: str
    wheels: tuple[str, ...]
    t: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    omega: np.ndarray
    slip: np.ndarray | None = None
    side_wheels: tuple[str, ...] = ()
    side_slip: np.ndarray | None = None
    steer_wheels: tuple[str, ...] = ()
    steer: np.ndarray | None = None
    castor_wheels: tuple[str, ...] = ()
    swivel: np.ndarray | None = None
    integrator: str = "exact"
    interp: str = "hold"
    command: np.ndarray | None = None
    """(N+1, n) wheel speeds commanded before the motor limits (rad/s), when the limits changed the run."""
    limit_notes: tuple[str, ...] = ()
    """What the motor limits changed in this run, one sentence each (empty when nothing)."""

    @property
    def batch_size(self) -> int | None:
        """B for the run of a RobotBatch (pose (B, N+1, 3)), None for a single robot."""
        return int(self.pose.shape[0]) if self.pose.ndim == 3 else None

    def member(self, i: int) -> Trajectory:
        """The single-robot Trajectory of member i of a batched run."""
        if self.batch_size is None:
            raise OptionError("this trajectory is of one robot, not a batch", source="index")
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not -self.batch_size <= i < self.batch_size:
            raise OptionError(f"member {i!r} of a batch of {self.batch_size}", source="index")
        def pick(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else np.ascontiguousarray(a[i])

        return replace(self, pose=np.ascontiguousarray(self.pose[i]), twist=np.ascontiguousarray(self.twist[i]),
                       omega=np.ascontiguousarray(self.omega[i]), slip=pick(self.slip), side_slip=pick(self.side_slip),
                       steer=pick(self.steer), swivel=pick(self.swivel), command=pick(self.command))

    @property
    def steps(self) -> int:
        """N, the number of integration steps."""
        return len(self.t) - 1

    @property
    def duration(self) -> float:
        """Time from the first row to the last, s."""
        return float(self.t[-1] - self.t[0])

    @property
    def final_pose(self) -> np.ndarray:
        """(3,) x m, y m, psi rad at t_N ((B, 3) for a batch)."""
        return self.pose[..., -1, :].copy()

    @property
    def distance(self) -> float:
        """Path length of the body origin, m: the integral of |(u, v)| over time.

        Exact for held twists (the speed is constant over each step, on a line or an arc);
        the trapezoidal rule for linear ones. Not the chord sum of the poses, which would cut
        the corners of coarse arcs.
        """
        n = self.steps
        if n < 1:
            return 0.0
        speed = np.hypot(self.twist[:, 0], self.twist[:, 1])
        dt = np.diff(self.t)
        if self.interp == "linear":
            return float(0.5 * (dt @ speed[:-1] + dt @ speed[1:]))
        return float(dt @ speed[:-1])

    @property
    def max_slip(self) -> float:
        """Largest |rolling slip| or |side slip| of any wheel at any step, rad/s (0 if none)."""
        worst = 0.0
        for a in (self.slip, self.side_slip):
            if a is not None and a.size:  # extremes, not max(|a|): no (N+1, n) temporary
                worst = max(worst, float(np.max(a)), -float(np.min(a)))
        return worst

    def columns(self) -> list[str]:
        """CSV header: t,x,y,psi,u,v,r,omega_<wheel>...,[cmd_<wheel>...,]slip_<wheel>...,side_slip_<wheel>...,
        steer_<wheel>...,swivel_<castor>... (angles in radians, like psi)."""
        cols = list(BASE_COLUMNS) + [f"omega_{w}" for w in self.wheels]
        if self.command is not None:
            cols += [f"cmd_{w}" for w in self.wheels]
        if self.slip is not None:
            cols += [f"slip_{w}" for w in self.wheels]
        if self.side_slip is not None:
            cols += [f"side_slip_{w}" for w in self.side_wheels]
        if self.steer is not None:
            cols += [f"steer_{w}" for w in self.steer_wheels]
        if self.swivel is not None:
            cols += [f"swivel_{w}" for w in self.castor_wheels]
        return cols


def column_bound(robot: Robot) -> int:
    """The CSV columns of a run of ``robot`` (:meth:`Trajectory.columns`), at most.

    t, x, y, psi, u, v, r; per driven wheel omega_ and slip_, and cmd_ when the robot has a
    motor or steering limit; per fixed or steered wheel side_slip_ (and steer_ when steered);
    per castor swivel_. slip_ and cmd_ are absent from a run whose wheels cannot fight or whose
    commands no limit changed.
    """
    w = robot.arrays()
    driven = int(w.driven.sum())
    return 7 + (3 if Limits.of(robot).any else 2) * driven + int(w.sliding.sum()) + int(w.steered.sum()) \
        + int(w.castor.sum())
