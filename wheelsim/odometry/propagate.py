"""First-order prediction of the odometry error's covariance (Siegwart eq. 5.8, any layout).

Linearised about the nominal path eta_k (N+1, 3), a perturbation of step k's wheel angles
by e (n,) moves the pose after the step by B_k e (B_k = d eta_{k+1} / d dphi_k, 3 x n), and
a pose error at t_j reaches t_m through Phi(m, j) = [[1, 0, -(y_m - y_j)], [0, 1, x_m - x_j],
[0, 0, 1]] (the heading error swings the later path about the point where it happened).
So every source of error is a sum over steps of Phi(m, k+1) B_k e_k, and since Phi(m, j)
depends on m only through p_m = (x_m, y_m), each covariance is a handful of cumulative sums:
no loop over steps. Sources, independent of each other:

- slip: e_k ~ N(0, diag(k |a_i dphi_ik|) / a_i^2) on each step (Siegwart's Sigma_Delta);
- encoders: each reading errs by an independent e_j of variance q^2 (noise^2 + 1/12) (ticks of
  q rad: noise plus the uniform quantisation), and step k sees e_{k+1} - e_k;
- parameters: d eta_m / d p by central differences of the nominal path, times the spreads.

Units: poses x, y m, psi rad; covariances in their products.
"""

from __future__ import annotations

import numpy as np

from ..model.robot import Robot
from ..simulation.integrate import integrate
from .batchmotion import forward_maps
from .errorfile import PARAMETERS, Tolerances
from .perturb import nominal

STEP = {"a": 1e-7, "theta": 1e-7, "dx": 1e-7, "dy": 1e-7, "phi": 1e-7}
"""Central-difference steps (m or rad): truncation ~ step^2, round-off ~ eps / step."""


def _step_jacobian(d: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """(N, 3, 3): d (ground step of pose) / d (body displacement du, dv, dpsi) at heading psi_k."""
    du, dv, th = d[:, 0], d[:, 1], d[:, 2]
    small = np.abs(th) < 1e-4
    safe = np.where(small, 1.0, th)
    s = np.where(small, 1 - th**2 / 6, np.sin(safe) / safe)            # sin th / th
    c = np.where(small, th / 2 - th**3 / 24, (1 - np.cos(safe)) / safe)  # (1 - cos th) / th
    ds = np.where(small, -th / 3 + th**3 / 30, (safe * np.cos(safe) - np.sin(safe)) / safe**2)
    dc = np.where(small, 0.5 - th**2 / 8, (safe * np.sin(safe) - (1 - np.cos(safe))) / safe**2)
    # body-frame step of the exact integrator (docs/design.md, Integration): (du s - dv c, du c + dv s)
    body = np.zeros((len(d), 3, 3))
    body[:, 0, 0], body[:, 0, 1], body[:, 0, 2] = s, -c, du * ds - dv * dc
    body[:, 1, 0], body[:, 1, 1], body[:, 1, 2] = c, s, du * dc + dv * ds
    body[:, 2, 2] = 1.0
    rot = np.zeros((len(d), 3, 3))
    cp, sp = np.cos(psi), np.sin(psi)
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = cp, -sp, sp, cp, 1.0
    return rot @ body


def _spread(A: np.ndarray, V: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-step terms of sum_k (A_k + e V_k) diag(Q_k) (A_k + e V_k)^T, e a 3-vector:
    A Q A^T (K, 3, 3), A Q V^T (K, 3), V Q V^T (K,)."""
    AQ = A * Q[:, None, :]
    return AQ @ A.transpose(0, 2, 1), np.einsum("kin,kn->ki", AQ, V), np.einsum("kn,kn->k", V * Q, V)


def _assemble(P: np.ndarray, c: np.ndarray, s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """P + e c^T + c e^T + s e e^T for each row (K, ...)."""
    return P + e[:, :, None] * c[:, None, :] + c[:, :, None] * e[:, None, :] + s[:, None, None] * (
        e[:, :, None] * e[:, None, :])


def _cumulative(x: np.ndarray) -> np.ndarray:
    """Exclusive prefix sums along axis 0: row m holds the sum of rows < m (len + 1 rows)."""
    out = np.zeros((len(x) + 1,) + x.shape[1:])
    np.cumsum(x, axis=0, out=out[1:])
    return out


def predicted_covariance(robot: Robot, tol: Tolerances, dphi: np.ndarray,
                         initial: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """First-order covariance (N+1, 3, 3) of the odometry error at every t_k, and the nominal
    path (N+1, 3), for wheel angles dphi (N, n) per step (rad)."""
    eta0 = np.zeros(3) if initial is None else np.asarray(initial, float)
    p0 = nominal(robot)
    W = forward_maps(robot, p0[None])[0]
    d = dphi @ W.T
    path = integrate(d, 1.0, eta0)
    n_steps = len(dphi)
    B = _step_jacobian(d, path[:-1, 2]) @ W                     # (N, 3, n)
    # e(p) = (J p, 0) with J the quarter turn: Phi(m, j) v = v + (e(p_m) - e(p_j)) v_psi
    e = np.zeros((n_steps + 1, 3))
    e[:, 0], e[:, 1] = -path[:, 1], path[:, 0]
    V = B[:, 2, :]                                              # heading row of each step, (N, n)
    A = B - e[1:, :, None] * V[:, None, :]                      # L_k^(m) = A_k + e(p_m) V_k, k < m
    cov = np.zeros((n_steps + 1, 3, 3))
    driven = robot.arrays().driven
    a = p0[0][driven]
    if tol.k > 0:
        Q = tol.k * np.abs(dphi) / a                            # rad^2: k |a dphi| / a^2
        P, c, s = (_cumulative(x) for x in _spread(A, V, Q))
        cov += _assemble(P, c, s, e)
    if tol.ticks_per_rev is not None:
        # reading j enters steps j-1 (+) and j (-): sum_j (L_{j-1} - L_j) Q (...)^T, j < m, with
        # L_{-1} = 0, plus reading m itself, which only step m-1 has seen (L_{m-1})
        var = tol.tick**2 * (tol.noise**2 + 1.0 / 12.0)
        Q = np.full(dphi.shape, var)
        A_prev = np.vstack([np.zeros((1,) + A.shape[1:]), A[:-1]])
        V_prev = np.vstack([np.zeros((1, V.shape[1])), V[:-1]])
        P, c, s = (_cumulative(x) for x in _spread(A_prev - A, V_prev - V, Q))
        cov += _assemble(P, c, s, e)
        P1, c1, s1 = _spread(A, V, Q)                           # the term of reading m, from step m-1
        cov[1:] += _assemble(P1, c1, s1, e[1:])
    spread = tol.sigma > 0
    if spread.any():
        pairs = np.argwhere(spread)
        h = np.array([STEP[PARAMETERS[p]] for p, _ in pairs])
        params = np.repeat(p0[None], 2 * len(pairs), axis=0)
        for j, (p, i) in enumerate(pairs):
            params[2 * j, p, i] += h[j]
            params[2 * j + 1, p, i] -= h[j]
        paths = integrate(np.matmul(dphi, forward_maps(robot, params).transpose(0, 2, 1)), 1.0, eta0)
        S = (paths[0::2] - paths[1::2]) / (2 * h[:, None, None])    # (P, N+1, 3) d eta / d p
        sig = tol.sigma[spread]
        S *= sig[:, None, None]
        cov += np.einsum("pki,pkj->kij", S, S)
    return cov, path
