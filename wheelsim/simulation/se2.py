"""The SE(2) step: where a held body twist takes a pose in time t (pure numpy).

Written with the heading at mid-step, psi_m = psi + r t / 2, a constant body twist
(u, v, r) moves the body origin by ``t sinc(r t / 2) R(psi_m) (u, v)`` in the ground frame
and turns it by r t. That is the exponential of the twist (a circular arc, a line when
r = 0), the form ``(sin th / th, (1 - cos th) / th)`` takes rotated by half a step:
no cancelling ``1 - cos`` and no special case at r = 0 beyond sinc's own. The exact
integrator, the closed-form arc and the world-frame schedule segments all use it.
"""

from __future__ import annotations

import math

import numpy as np

SINC_POLY_LIMIT = 0.25
"""|h| up to which sinc(h) is the Taylor polynomial below (next term < 1e-20)."""
# sin(h)/h = sum_k (-1)^k h^(2k) / (2k+1)!, in Horner form in z = h^2, highest first.
_SINC_COEFFS = tuple((-1) ** k / math.factorial(2 * k + 1) for k in range(7, -1, -1))


def _first_term(top: float) -> int:
    """Index into _SINC_COEFFS of the highest term that matters for |h| <= top.

    Term k is h^(2k) / (2k+1)!. Terms below 2^-80 of the leading 1 are dropped: that is
    2^-27 of the last bit, so the result is the full polynomial's bit for bit except in about
    one step in 10^8 (a term of 2^-60 already changed one result in ~130).
    """
    needed = 1
    while needed < len(_SINC_COEFFS) and top ** (2 * needed) / math.factorial(2 * needed + 1) >= 2.0 ** -80:
        needed += 1
    return len(_SINC_COEFFS) - needed


def sinc(h: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """sin(h) / h elementwise (1 at h = 0), to the last bit. ``h`` in radians, any shape."""
    h = np.asarray(h, dtype=float)
    if out is None:
        out = np.empty_like(h)
    top = float(max(np.max(h), -np.min(h))) if h.size else 0.0
    if top <= SINC_POLY_LIMIT:
        z = np.multiply(h, h)
        # only the terms that can reach the last bit at this |h|: a small step (r dt / 2 ~ 1e-3)
        # needs 3 of the 8, and the polynomial is most of the exact integrator's elementwise work
        coeffs = _SINC_COEFFS[_first_term(top):]
        out.fill(coeffs[0])
        for coeff in coeffs[1:]:
            out *= z
            out += coeff
        return out
    np.sin(h, out=out)
    zero = h == 0
    np.divide(out, h, out=out, where=~zero)
    out[zero] = 1.0
    return out


def ground_velocity_to_body(world: np.ndarray, heading: float, steps: int, dt: float) -> np.ndarray:
    """Held body twists (steps, 3) whose exact steps move along a ground-frame twist's line.

    ``world`` = (xdot m/s, ydot m/s, r rad/s) in the ground frame, ``heading`` (rad) at the
    first step's start. Each step's chord must be dt (xdot, ydot): inverting the SE(2) step,
    (u, v) = R(-psi_m) (xdot, ydot) / sinc(r dt / 2) with psi_m the step's mid heading.
    """
    xd, yd, r = (float(c) for c in world)
    scale = float(sinc(np.array(0.5 * r * dt)))
    mid = np.arange(steps, dtype=float)
    mid *= r * dt
    mid += heading + 0.5 * r * dt
    c, s = np.cos(mid), np.sin(mid)
    out = np.empty((steps, 3))
    np.multiply(c, xd / scale, out=out[:, 0])
    out[:, 0] += s * (yd / scale)
    np.multiply(c, yd / scale, out=out[:, 1])
    out[:, 1] -= s * (xd / scale)
    out[:, 2] = r
    return out
