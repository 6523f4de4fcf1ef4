"""Steered wheels and mobility: steering angles for a twist, and Campion's mobility indices.

Pure numpy. Angles in radians, body frame B. A steered wheel (a swerve module, a car's front
wheel) points its drive axis x_c along the velocity of its contact point,
``(u - r dy, v + r dx)``; its steering angle replaces its mounting angle theta in the
wheel rows of kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.robot import Robot, WheelArrays
from .jacobian import RANK_TOL, Kinematics, system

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


@dataclass(frozen=True)
class Mobility:
    """Campion, Bastin & d'Andrea-Novel (1996) indices of a wheel layout.

    Attributes:
        mobility: degree of mobility delta_m = 3 - rank of the sliding rows of fixed and
            steered wheels (how many twist directions the body can move in right now).
        steerability: delta_s = rank of the steered wheels' sliding rows.
        maneuverability: delta_M = delta_m + delta_s.
    """

    mobility: int
    steerability: int

    @property
    def maneuverability(self) -> int:
        return self.mobility + self.steerability

    @property
    def label(self) -> str:
        """The class (delta_m, delta_s) with its usual name."""
        names = {(3, 0): "omnidirectional", (2, 0): "differential", (2, 1): "steered differential",
                 (1, 1): "car-like", (1, 2): "two-steer"}
        name = names.get((self.mobility, self.steerability),
                         "over-constrained: it can only turn by skidding" if self.mobility < 2 and not self.steerability
                         else "unusual")
        return f"({self.mobility},{self.steerability}) {name}"


def mobility(robot: Robot) -> Mobility:
    """The mobility indices at the robot's mounting (and zero-steering) angles."""
    w = robot.arrays()
    _, S = system(w)
    S_steered = S[w.steered[w.sliding]]

    def rank(A: np.ndarray) -> int:
        return int(np.linalg.matrix_rank(A, tol=RANK_TOL * max(1.0, float(np.abs(A).max())))) if A.size else 0

    return Mobility(3 - rank(S), rank(S_steered))


def castor_swivel(w: WheelArrays, twist: np.ndarray, dt: float, initial: np.ndarray | None = None) -> np.ndarray:
    """Swivel angles (N+1, c) of the castors (radians, body frame) for twists (N, 3) held over steps.

    A castor's wheel trails its swivel axis (dx, dy) by d along its heading sigma and cannot
    slide sideways, so sigma' = (v_p . e_perp(sigma)) / d - r with v_p = (u - r dy, v + r dx)
    the swivel axis's velocity. In z = exp(i sigma) that is a Riccati equation,
    z' = v_p/(2d) - i r z - conj(v_p)/(2d) z^2, whose flow over a step of constant twist is a
    Moebius map with a closed-form 2x2 matrix; the steps compose by a parallel prefix product
    (log2 N array passes), so there is no loop per step. ``initial`` defaults to the
    castors' mounting angles theta. A castor with d = 0 points along v_p at once.
    """
    castor = w.castor
    zeta = np.asarray(twist, float).reshape(-1, 3)
    start = w.theta[castor] if initial is None else np.asarray(initial, float)
    if not castor.any() or len(zeta) == 0:
        return np.broadcast_to(start, (len(zeta) + 1, len(start))).copy()
    u, v, r = zeta[:, 0:1], zeta[:, 1:2], zeta[:, 2:3]
    vp = (u - r * w.dy[castor]) + 1j * (v + r * w.dx[castor])                     # (N, c)
    d = w.offset[castor]
    trailing = d > 0
    out = np.empty((len(zeta) + 1, len(start)))
    out[0] = start
    if trailing.any():
        out[1:, trailing] = _riccati_flow(vp[:, trailing], r, d[trailing], dt, start[trailing])
    if (~trailing).any():
        out[1:, ~trailing] = hold_while_still(np.angle(vp[:, ~trailing]), np.abs(vp[:, ~trailing]) > STILL,
                                              start[~trailing])
    return np.unwrap(out, axis=0)


def _riccati_flow(vp: np.ndarray, r: np.ndarray, d: np.ndarray, dt: float, start: np.ndarray) -> np.ndarray:
    """sigma after each step (N, c) for the castor Riccati equation (see castor_swivel)."""
    a = vp / (2 * d)
    b = -1j * np.broadcast_to(r, vp.shape)
    c = -np.conj(vp) / (2 * d)
    # exp(dt G) for the traceless G = [[b/2, a], [-c, -b/2]]: G^2 = (b^2/4 - a c) I.
    mu = dt * np.sqrt(b * b / 4 - a * c + 0j)
    small = np.abs(mu) < 1e-4
    mu_safe = np.where(small, 1.0, mu)
    cosh = np.where(small, 1 + mu * mu / 2, np.cosh(mu_safe))
    sinhc = np.where(small, 1 + mu * mu / 6, np.sinh(mu_safe) / mu_safe)
    P = np.empty(vp.shape + (2, 2), complex)
    P[..., 0, 0] = cosh + sinhc * dt * b / 2
    P[..., 0, 1] = sinhc * dt * a
    P[..., 1, 0] = -sinhc * dt * c
    P[..., 1, 1] = cosh - sinhc * dt * b / 2
    # Inclusive prefix product, later steps on the left (Hillis-Steele doubling).
    shift = 1
    while shift < len(P):
        P[shift:] = P[shift:] @ P[:-shift]
        P /= np.abs(P).max(axis=(-2, -1), keepdims=True)  # a Moebius map ignores scale
        shift *= 2
    z0 = np.exp(1j * start)
    z = (P[..., 0, 0] * z0 + P[..., 0, 1]) / (P[..., 1, 0] * z0 + P[..., 1, 1])
    return np.angle(z)
