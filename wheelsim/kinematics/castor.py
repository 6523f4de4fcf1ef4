"""Castors: the swivel angle of each passive, off-centred wheel as the body moves (pure numpy)."""

from __future__ import annotations

import numpy as np

from ..model.robot import WheelArrays
from .steering import STILL, hold_while_still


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
