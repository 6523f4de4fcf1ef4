"""Many robots of one layout at once: forward maps W (B, 3, n) and exact integration of
per-step displacements (B, N, 3). Pure numpy, one array operation over the batch axis.

The maps are the model of DESIGN.md sections 3 and 11 (rolling rows of the driven wheels,
sliding rows of fixed and steered wheels scaled by 1/a, least squares over all rows), built
with the same row functions as :class:`~wheelsim.kinematics.jacobian.Kinematics`, for B
parameter sets at once.

Integration is the ``exact`` scheme: a step's body displacement (du, dv, dpsi) (a twist
times its step) is an SE(2) exponential, the ground displacement
``sinc(dpsi / 2) R(psi_k + dpsi / 2) (du, dv)``.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import KinematicsError
from ..kinematics.jacobian import contact_rows, roller_rows
from ..model.robot import Robot

# sin(h)/h = sum_k (-1)^k h^(2k) / (2k+1)!, Horner in h^2, highest first; exact to the last
# bit for |h| <= 0.25 (the next term is below 1e-20)
_SINC = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(7, -1, -1))


def forward_maps(robot: Robot, params: np.ndarray) -> np.ndarray:
    """W (B, 3, n_driven) for parameter sets ``params`` (B, 5, n): a, theta, dx, dy, phi (m, rad).

    Refuses robots whose forward map is not the least-squares one (a measured skid model)
    or depends on steering angles (steered wheels).
    """
    w = robot.arrays()
    if robot.skid is not None or any(k == "steered" for k in w.kind):
        what = "a measured skid model" if robot.skid is not None else "steered wheels"
        raise KinematicsError(f"robot {robot.name!r} has {what}; drift studies take robots whose wheels are "
                              "fixed, rollers or castors", source="robot")
    a, theta, dx, dy, phi = (params[:, i] for i in range(5))
    roller = np.array([k == "roller" for k in w.kind])
    rolling = roller_rows(a, theta, dx, dy, np.where(roller, phi, 0.0))[:, w.driven]
    sliding = np.array([k == "fixed" for k in w.kind])
    _, Y = contact_rows(theta, dx, dy)
    rows = np.concatenate([rolling, (Y / a[..., None])[:, sliding]], axis=1)
    return np.linalg.pinv(rows)[:, :, : rolling.shape[1]]


def _sinc(h: np.ndarray) -> np.ndarray:
    if h.size and float(np.max(np.abs(h))) <= 0.25:
        z = h * h
        out = np.full_like(h, _SINC[0])
        for coeff in _SINC[1:]:
            out *= z
            out += coeff
        return out
    out = np.ones_like(h)
    np.divide(np.sin(h), h, out=out, where=h != 0)
    return out


def integrate_steps(d: np.ndarray, initial: np.ndarray) -> np.ndarray:
    """Poses (B, N+1, 3) from per-step body displacements d (B, N, 3) = (du m, dv m, dpsi rad),
    starting at ``initial`` (3,) or (B, 3) (x m, y m, psi rad), ground frame."""
    m, n, _ = d.shape
    out = np.empty((m, n + 1, 3))
    out[:, 0] = initial
    psi = out[:, 1:, 2]
    np.cumsum(d[..., 2], axis=1, out=psi)
    psi += out[:, :1, 2]
    half = 0.5 * d[..., 2]
    scale = _sinc(half)
    half += out[:, :-1, 2]  # heading at mid-step
    c, s = np.cos(half), np.sin(half)
    u = d[..., 0] * scale
    v = d[..., 1] * scale
    x = out[:, 1:, 0]
    np.multiply(u, c, out=x)
    x -= v * s
    np.cumsum(x, axis=1, out=x)
    x += out[:, :1, 0]
    y = out[:, 1:, 1]
    np.multiply(u, s, out=y)
    y += v * c
    np.cumsum(y, axis=1, out=y)
    y += out[:, :1, 1]
    return out
