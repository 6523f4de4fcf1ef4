"""Many robots of one layout at once: forward maps W (B, 3, n) and exact integration of
per-step displacements (B, N, 3). Pure numpy, one array operation over the batch axis.

The maps are the core's batched Jacobians (:class:`~wheelsim.kinematics.jacobian.Kinematics`
of a :class:`~wheelsim.model.batch.RobotBatch`): the model of docs/design.md.

Integration is the ``exact`` scheme: a step's body displacement (du, dv, dpsi) (a twist
times its step) is an SE(2) exponential, the ground displacement
``sinc(dpsi / 2) R(psi_k + dpsi / 2) (du, dv)``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import KinematicsError
from ..kinematics.jacobian import Kinematics
from ..model.robot import Robot

SINC_TERMS = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(12))
"""Taylor coefficients of sin(h)/h in h^2: sum_k (-1)^k h^(2k) / (2k+1)!."""


def forward_maps(robot: Robot, params: np.ndarray) -> np.ndarray:
    """W (B, 3, n_driven) for parameter sets ``params`` (B, 5, n): a, theta, dx, dy, phi (m, rad),
    the core's batched Jacobians of a RobotBatch of ``robot``'s layout.

    Refuses robots whose forward map is not the least-squares one (a measured skid model)
    or depends on steering angles (steered wheels).
    """
    from ..model.batch import RobotBatch

    if robot.skid is not None or any(w.type == "steered" for w in robot.wheels):
        what = "a measured skid model" if robot.skid is not None else "steered wheels"
        raise KinematicsError(f"robot {robot.name!r} has {what}; drift studies take robots whose wheels are "
                              "fixed, rollers or castors", source="robot")
    batch = RobotBatch.of(robot, size=len(params), a=params[:, 0], theta=params[:, 1], dx=params[:, 2],
                          dy=params[:, 3], phi=params[:, 4])
    return Kinematics.of(batch).W


def sinc(h: np.ndarray) -> np.ndarray:
    """sin(h) / h elementwise (1 at 0). Per-step angles are small, so the Taylor series is
    cut after the first term below 1e-17 at max |h| (two or three terms for a typical step):
    exact to the last bit at a fraction of the cost of sin and a division."""
    top = float(np.max(np.abs(h))) if h.size else 0.0
    if top > 0.5:
        out = np.ones_like(h)
        np.divide(np.sin(h), h, out=out, where=h != 0)
        return out
    terms = next((k for k in range(1, len(SINC_TERMS)) if top ** (2 * k) * abs(SINC_TERMS[k]) < 1e-17),
                 len(SINC_TERMS))
    z = h * h
    out = np.full_like(h, SINC_TERMS[terms - 1])
    for coeff in reversed(SINC_TERMS[:terms - 1]):
        out *= z
        out += coeff
    return out


def integrate_components(du: np.ndarray, dv: np.ndarray | None, dpsi: np.ndarray, x0: Any = 0.0, y0: Any = 0.0,
                         psi0: Any = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, y, psi (B, N+1) from per-step body displacements du, dv (m) and dpsi (rad), each
    (B, N) with contiguous rows (dv None: no lateral motion, a differential drive's case);
    start x0, y0, psi0 scalars or (B, 1). Ground frame."""
    m, n = dpsi.shape
    psi = np.empty((m, n + 1))
    psi[:, :1] = psi0
    np.cumsum(dpsi, axis=1, out=psi[:, 1:])
    psi[:, 1:] += psi[:, :1]
    half = dpsi * 0.5
    scale = sinc(half)
    half += psi[:, :-1]  # the heading at mid-step
    c = np.cos(half)
    s = np.sin(half, out=half)
    x = np.empty((m, n + 1))
    y = np.empty((m, n + 1))
    x[:, :1], y[:, :1] = x0, y0
    xs, ys = x[:, 1:], y[:, 1:]
    u = np.multiply(du, scale, out=scale if dv is None else None)
    np.multiply(u, c, out=xs)
    np.multiply(u, s, out=ys)
    if dv is not None:
        v = np.multiply(dv, scale, out=scale)
        s *= v
        xs -= s
        c *= v
        ys += c
    np.cumsum(xs, axis=1, out=xs)
    np.cumsum(ys, axis=1, out=ys)
    xs += x[:, :1]
    ys += y[:, :1]
    return x, y, psi


def integrate_steps(d: np.ndarray, initial: np.ndarray) -> np.ndarray:
    """Poses (B, N+1, 3) from per-step body displacements d (B, N, 3) = (du m, dv m, dpsi rad),
    starting at ``initial`` (3,) (x m, y m, psi rad), ground frame."""
    eta0 = np.asarray(initial, float)
    x, y, psi = integrate_components(np.ascontiguousarray(d[..., 0]), np.ascontiguousarray(d[..., 1]),
                                     np.ascontiguousarray(d[..., 2]), eta0[0], eta0[1], eta0[2])
    return np.stack([x, y, psi], axis=-1)
