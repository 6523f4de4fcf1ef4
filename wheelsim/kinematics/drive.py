"""Per-step forward and inverse kinematics for any robot, steered wheels included.

Pure numpy. A :class:`Drive` turns held wheel speeds (N, n) rad/s and steering angles
(N, m) rad into body twists (N, 3), and twists into wheel speeds and steering angles. For a
robot without steered wheels it is one matrix product with W or M. With steered wheels the
system depends on the steering angles: it is built once per distinct set of angles (once
per segment of constant steering), never once per step unless the angles change every step.
"""

from __future__ import annotations

import numpy as np

from ..model.robot import Robot
from .jacobian import FEASIBLE_TOL, Kinematics, forward_map, system
from .steering import steering_angles


class Drive:
    """A robot's kinematics as a function of its steering angles.

    Attributes:
        kin: Kinematics at the file's angles (names, M, S, W for unsteered robots).
        steered: names of the steered wheels (the columns of steering arrays), file order.
        rest: (m,) steering angles at rest (their theta in the file), rad.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.arrays = robot.arrays()
        self.kin = Kinematics.of(robot)
        self._mask = self.arrays.steered
        self.steered = tuple(n for n, s in zip(self.arrays.names, self._mask) if s)
        self.rest = self.arrays.theta[self._mask]

    @property
    def wheels(self) -> tuple[str, ...]:
        return self.kin.wheels

    def _systems(self, steer: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """M, S, W for each distinct row of steer (N, m), and each row's index into them."""
        if len(steer) and np.all(steer == steer[0]):  # constant steering: skip sorting N rows
            unique, index = steer[:1], np.zeros(len(steer), dtype=np.intp)
        else:
            unique, index = np.unique(steer, axis=0, return_inverse=True)
        theta = np.broadcast_to(self.arrays.theta, (len(unique), len(self.arrays.theta))).copy()
        theta[:, self._mask] = unique
        M, S = system(self.arrays, theta)
        # one stacked least-squares map for all distinct steerings (no loop per step)
        w = self.arrays
        W = forward_map(M, S, np.broadcast_to(w.a[w.driven], M.shape[:-1]), np.broadcast_to(w.a[w.sliding], S.shape[:-1]))
        return M, S, W, index.reshape(-1)

    def twist_of(self, omega: np.ndarray, steer: np.ndarray | None = None) -> np.ndarray:
        """Wheel speeds (N, n) at steering angles (N, m) (default: at rest) -> twists (N, 3)."""
        omega = np.asarray(omega, float)
        if not self.steered or steer is None:
            return omega @ self.kin.W.T
        _, _, W, index = self._systems(np.asarray(steer, float))
        return np.einsum("nij,nj->ni", W[index], omega)

    def omega_of(self, twist: np.ndarray, current: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """Twists (N, 3) -> wheel speeds (N, n) and steering angles (N, m) (None if unsteered).

        Steered wheels turn along their contact velocity by the flip rule, starting from
        ``current`` (m,) (default: at rest). Raises KinematicsError for a twist the robot
        cannot make, naming the lost or forbidden direction.
        """
        twist = np.atleast_2d(np.asarray(twist, float))
        if not self.steered:
            return self.kin.inverse(twist), None
        steer = steering_angles(self.arrays, twist, self.rest if current is None else current)
        M, S, W, index = self._systems(steer)
        omega = np.einsum("nij,nj->ni", M[index], twist)
        residual = twist - np.einsum("nij,nj->ni", W[index], omega)
        bad = np.linalg.norm(residual, axis=1) > FEASIBLE_TOL * (1 + np.linalg.norm(twist, axis=1))
        if bad.any():  # the first impossible step, refused with the usual message
            k = int(np.argmax(bad))
            j = index[k]
            Kinematics(self.kin.robot, self.kin.wheels, self.kin.sliding_wheels, M[j], S[j], W[j],
                       self.kin.length).inverse(twist[k])
        return omega, steer

    def slips(self, omega: np.ndarray, twist: np.ndarray, steer: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """Rolling slip omega - M zeta (N, n) and side slip S zeta (N, k), rad/s."""
        if not self.steered or steer is None:
            return omega - twist @ self.kin.M.T, twist @ self.kin.S.T
        M, S, _, index = self._systems(np.asarray(steer, float))
        return omega - np.einsum("nij,nj->ni", M[index], twist), np.einsum("nij,nj->ni", S[index], twist)

