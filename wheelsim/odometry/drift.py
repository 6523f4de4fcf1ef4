"""The drift study: Monte Carlo of odometry error on the batch axis (README, Odometry).

Per run, in one array operation over a block of runs:

1. the true robot: the file's parameters + bias + a draw of the spread (:mod:`.perturb`);
2. its wheels turn by the commanded angles dphi (N, n) (motors follow their speed command);
3. they slip: over each step wheel i rolls a ground distance a_i dphi_i + e with
   e ~ N(0, k |a_i dphi_i|) (Siegwart's model, variance k per metre travelled), and the true
   robot moves by its own least-squares map of those rolled angles;
4. the encoders read the true wheel angles (not the slip), quantised to ticks with noise:
   ticks_k = floor(phi_k / q + noise z_k);
5. the odometry integrates the readings' increments with the file's (nominal) parameters.

The error is odometry minus truth, ground frame (x m, y m, psi rad), at every t_k. Its mean
and covariance over runs are accumulated block by block (Chan's parallel update, in block
order), so results are identical for any grouping of blocks into chunks or workers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.robot import Robot
from ..simulation.integrate import integrate
from .batchmotion import forward_maps
from .errorfile import Tolerances
from .perturb import ENCODERS, SLIP, block_sizes, draw_block, generator, nominal

SUB_ELEMENTS = 1 << 20
"""Run-steps processed at once inside a block (memory: a few arrays of this many x 3 floats)."""
CHI2_95 = 5.991464547107979
"""chi-square quantile, 2 degrees of freedom, 0.95: the 95 % ellipse is x^T C^-1 x <= this."""


@dataclass(frozen=True)
class Study:
    """What a drift study runs: a robot, its tolerances, a seed and per-step wheel angles.

    Attributes:
        robot: the nominal robot (the odometry's parameters).
        tol: its tolerances (:meth:`ErrorModel.resolve`).
        seed: the study's seed.
        dphi: (N, n) wheel angle turned over each step, rad, driven wheels in file order.
        dt: step, s (for the time column only: the motion depends on dphi).
        initial: (3,) start pose, x m, y m, psi rad.
    """

    robot: Robot
    tol: Tolerances
    seed: int
    dphi: np.ndarray
    dt: float
    initial: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def steps(self) -> int:
        return len(self.dphi)


@dataclass
class Moments:
    """Count, means and centred second moments of a set of runs, per time step.

    Attributes:
        count: runs.
        error_mean: (N+1, 3) mean error (odometry - truth).
        error_m2: (N+1, 3, 3) sum of outer products of the error's deviations from its mean.
        odometry_mean: (N+1, 3) mean odometry pose.
        final_truth: (count, 3) true end poses; final_odometry (count, 3) the odometry's.
    """

    count: int
    error_mean: np.ndarray
    error_m2: np.ndarray
    odometry_mean: np.ndarray
    final_truth: np.ndarray
    final_odometry: np.ndarray

    def merge(self, other: Moments) -> Moments:
        """Both sets together (Chan, Golub and LeVeque's pairwise update)."""
        n = self.count + other.count
        delta = other.error_mean - self.error_mean
        f = other.count / n
        m2 = self.error_m2 + other.error_m2 + (delta[:, :, None] * delta[:, None, :]) * (self.count * f)
        return Moments(n, self.error_mean + delta * f, m2,
                       self.odometry_mean + (other.odometry_mean - self.odometry_mean) * f,
                       np.concatenate([self.final_truth, other.final_truth]),
                       np.concatenate([self.final_odometry, other.final_odometry]))

    @property
    def cov(self) -> np.ndarray:
        """(N+1, 3, 3) sample covariance of the error."""
        return self.error_m2 / max(self.count - 1, 1)


def _moments(truth: np.ndarray, odometry: np.ndarray) -> Moments:
    """Moments of the runs' poses (m, N+1, 3); odometry may be (1, N+1, 3), shared by all."""
    m = len(truth)
    # components apart and contiguous: each product below is one pass over (m, N+1)
    error = np.moveaxis(odometry - truth, 2, 0).copy()
    mean = error.mean(axis=1)                                # (3, N+1)
    error -= mean[:, None, :]
    m2 = np.empty((error.shape[2], 3, 3))
    for i in range(3):
        for j in range(i, 3):
            m2[:, i, j] = m2[:, j, i] = np.einsum("rk,rk->k", error[i], error[j])
    shared = np.broadcast_to(odometry, truth.shape)
    return Moments(m, mean.T.copy(), m2, shared.mean(axis=0), truth[:, -1].copy(), shared[:, -1].copy())


def drive_runs(study: Study, params: np.ndarray, slip_rng: np.random.Generator, enc_rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray]:
    """True and odometry poses (m, N+1, 3) of robots with parameters ``params`` (m, 5, n)
    driving ``study``'s wheel angles, with noise from the two generators (drawn in run order:
    slip (m, n, N), encoders (m, n, N+1)). The odometry is (1, N+1, 3) when its readings are
    noise-free, hence the same for every run."""
    robot, tol, dphi = study.robot, study.tol, study.dphi
    m, (steps, n) = len(params), dphi.shape
    W_true = forward_maps(robot, params)                 # (m, 3, n)
    W_nom = forward_maps(robot, nominal(robot)[None])[0]
    rolled = np.zeros((m, n, steps))
    if tol.k > 0:
        # ground travel a dphi + e, e ~ N(0, k |a dphi|): in angle, e / a
        slip_rng.standard_normal(out=rolled)
        a = params[:, 0][:, robot.arrays().driven]       # (m, n)
        rolled *= np.sqrt(tol.k * np.abs(dphi.T))[None] / np.sqrt(a)[:, :, None]
    rolled += dphi.T[None]
    # each step's body displacement, integrated as a twist held for one unit of time
    truth = integrate(_body(W_true, rolled), 1.0, study.initial)
    if tol.ticks_per_rev is None or tol.noise == 0:
        # readings without noise are the same for every run: one odometry serves them all
        read = dphi.T[None] if tol.ticks_per_rev is None else _quantised(dphi, tol.tick)[None]
        return truth, integrate(_body(W_nom[None], read), 1.0, study.initial)
    angle = np.vstack([np.zeros((1, n)), np.cumsum(dphi, axis=0)]).T / tol.tick   # (n, N+1) in ticks
    ticks = enc_rng.standard_normal((m, n, steps + 1))
    ticks *= tol.noise
    ticks += angle[None]
    np.floor(ticks, out=ticks)
    read = np.diff(ticks, axis=2)
    read *= tol.tick
    return truth, integrate(_body(W_nom[None], read), 1.0, study.initial)


def _quantised(dphi: np.ndarray, tick: float) -> np.ndarray:
    """(n, N) increments of noise-free readings floor(angle / tick) tick."""
    angle = np.vstack([np.zeros((1, dphi.shape[1])), np.cumsum(dphi, axis=0)]).T
    return np.diff(np.floor(angle / tick), axis=1) * tick


def _body(W: np.ndarray, rolled: np.ndarray) -> np.ndarray:
    """Body displacements (m, N, 3) = W (m, 3, n) applied to wheel angles rolled (m, n, N)."""
    m, n, steps = rolled.shape
    out = np.zeros((max(m, len(W)), steps, 3))
    for row in range(3):
        for i in range(n):
            w = W[:, row, i]
            if np.any(w):  # a differential drive's v row is zero: skip it
                out[:, :, row] += w[:, None] * rolled[:, i]
    return out


def run_block(study: Study, block: int, size: int) -> Moments:
    """The moments of block ``block`` (``size`` runs) of ``study``: the same numbers wherever
    and with whatever else it is run."""
    params = draw_block(study.robot, study.tol, study.seed, block, size)
    slip_rng, enc_rng = generator(study.seed, block, SLIP), generator(study.seed, block, ENCODERS)
    sub = max(1, SUB_ELEMENTS // max(study.steps, 1))
    result: Moments | None = None
    for r0 in range(0, size, sub):
        part = _moments(*drive_runs(study, params[r0:r0 + sub], slip_rng, enc_rng))
        result = part if result is None else result.merge(part)
    assert result is not None
    return result


def run_blocks(study: Study, blocks: list[tuple[int, int]]) -> list[Moments]:
    """The moments of each (block, size), in order (a chunk of work for one process)."""
    return [run_block(study, b, size) for b, size in blocks]


def blocks_of(runs: int) -> list[tuple[int, int]]:
    """(block index, runs in it) for a study of ``runs`` runs."""
    return list(enumerate(block_sizes(runs)))


def combine(parts: list[Moments]) -> Moments:
    """Moments of all blocks, merged in block order (so independent of who computed them)."""
    total = parts[0]
    for part in parts[1:]:
        total = total.merge(part)
    return total


def ellipse_95(cov: np.ndarray) -> dict[str, float]:
    """The 95 % ellipse of a 2-D normal with covariance ``cov`` (2, 2): semi-axes a >= b (m),
    and the angle of a from the ground x axis (rad, in (-pi/2, pi/2])."""
    values, vectors = np.linalg.eigh(np.asarray(cov, float)[:2, :2])
    values = np.clip(values, 0.0, None)
    angle = float(np.arctan2(vectors[1, 1], vectors[0, 1]))
    if angle <= -np.pi / 2:
        angle += np.pi
    elif angle > np.pi / 2:
        angle -= np.pi
    return {"a": float(np.sqrt(CHI2_95 * values[1])), "b": float(np.sqrt(CHI2_95 * values[0])), "angle": angle}
