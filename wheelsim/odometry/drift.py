"""The drift study: Monte Carlo of odometry error on the batch axis (README, Odometry).

Per run, in array operations over a sub-batch of runs (:data:`SUB_ELEMENTS`):

1. the true robot: the file's parameters + bias + a draw of the spread (:mod:`.perturb`);
2. its wheels turn by the commanded angles dphi (N, n) (motors follow their speed command);
3. they slip: over each step wheel i rolls a ground distance a_i dphi_i + e with
   e ~ N(0, k |a_i dphi_i|) (Siegwart's model, variance k per metre travelled), and the true
   robot moves by its own least-squares map of those rolled angles;
4. the encoders read the true wheel angles (not the slip), quantised to ticks with noise:
   ticks_k = floor(phi_k / q + noise z_k);
5. the odometry integrates the readings' increments with the file's (nominal) parameters.

The error is odometry minus truth, ground frame (x m, y m, psi rad), at every t_k. Its mean
and covariance over runs are accumulated sub-batch by sub-batch and block by block (Chan's
parallel update, in order), so results are identical for any grouping of blocks into chunks
or workers. A run's numbers do not depend on the others either: a study of fewer runs is the
start of one of more.

Speed (bench/bench_odometry.py): per run-step, four normal draws (slip and encoder, two
wheels) and two exact integrations (truth and odometry) are the floor; everything else works
in place on buffers of one sub-batch that stay in cache.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.robot import Robot
from ..simulation.integrate import CHUNK, integrate
from .batchmotion import forward_maps
from .errorfile import Tolerances
from .normals import Normals
from .perturb import BLOCK, ENCODERS, SLIP, block_sizes, draw_block, generator, nominal

SUB_ELEMENTS = CHUNK // 2
"""Run-steps driven at once inside a block. The truth and odometry rows of a sub-batch are
then one block of the core integrator (CHUNK numbers a component, its fastest size), and the
buffers (about ten arrays of this many floats) are reused from one sub-batch to the next, in
cache. A constant, so a block is always cut into the same sub-batches and gives the same
numbers wherever it runs."""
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
        """N: time steps of each run (rows of dphi)."""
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
        return combine([self, other])

    @property
    def cov(self) -> np.ndarray:
        """(N+1, 3, 3) sample covariance of the error."""
        return self.error_m2 / max(self.count - 1, 1)


def _chan(count: int, mean: np.ndarray, m2: np.ndarray, odo: np.ndarray,
          n_b: int, mean_b: np.ndarray, m2_b: np.ndarray, odo_b: np.ndarray
          ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Count, error mean, m2 and odometry mean of two sets of runs together (Chan, Golub and
    LeVeque's pairwise update; the first set's arrays are updated in place)."""
    n = count + n_b
    delta = mean_b - mean
    f = n_b / n
    m2 += m2_b
    m2 += (delta[:, :, None] * delta[:, None, :]) * (count * f)
    delta *= f
    mean += delta
    odo += (odo_b - odo) * f
    return n, mean, m2, odo


class _Runs:
    """Drives sub-batches of up to ``size`` runs of one study, in reused buffers.

    Per run-step this is: the slip draws scaled into rolled angles, the true body
    displacements W_true rolled, the encoder draws quantised and differenced, the odometry's
    displacements W_nominal read, both integrated by the core's exact integrator in one call
    (truth rows first, odometry rows after), and the error's moments. Wheel angles are
    (rows, n, N) and twists (rows, 3, N), a run's component a contiguous row: the maps are one
    stacked matrix product (rows of (3, n) @ (n, N), 6x faster than a multiply-add per wheel),
    and the twists reach the integrator as a (rows, N, 3) view.
    """

    def __init__(self, study: Study, size: int) -> None:
        robot, tol, dphi = study.robot, study.tol, study.dphi
        self.study, self.size = study, size
        steps, n = dphi.shape
        self.driven = robot.arrays().driven
        self.dphi_t = np.ascontiguousarray(dphi.T)                        # (n, N)
        # slip: ground travel a dphi + e, e ~ N(0, k |a dphi|): in angle, e / a = z sqrt(k |dphi|) / sqrt(a)
        self.slip_scale = np.sqrt(tol.k * np.abs(self.dphi_t)) if tol.k > 0 else None
        w_nom = forward_maps(robot, nominal(robot)[None])               # (1, 3, n)
        self.noisy = tol.ticks_per_rev is not None and tol.noise != 0
        self.shared: np.ndarray | None = None
        if self.noisy:
            angle = np.vstack([np.zeros((1, n)), np.cumsum(dphi, axis=0)]).T / tol.tick   # (n, N+1) in ticks
            self.angle = angle
            self.read_map = w_nom * tol.tick                             # ticks -> body displacement
            self.enc = np.empty((size, n, steps + 1))
            self.read = np.empty((size, n, steps))
        else:
            # readings without noise are the same for every run: one odometry serves them all.
            # It is integrated as the truth is, in a call of as many rows, so that a robot
            # without errors has exactly the odometry's poses.
            read = self.dphi_t if tol.ticks_per_rev is None else _quantised(dphi, tol.tick)
            twist = np.matmul(w_nom, read[None])                          # (1, 3, N)
            rows = np.broadcast_to(twist.transpose(0, 2, 1), (size, steps, 3))
            self.shared = integrate(rows, 1.0, study.initial)[:1]           # (1, N+1, 3)
        self.slip = np.empty((size, n, steps)) if self.slip_scale is not None else None
        self.normals = Normals(size * n * (steps + 1))
        self.twist = np.zeros((2 * size if self.noisy else size, 3, steps))
        self.tmp = np.empty((size, steps + 1))
        self.error = np.empty((3, size, steps + 1))

    def poses(self, params: np.ndarray, W: np.ndarray, slip_rng: np.random.Generator,
              enc_rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """True poses (m, N+1, 3) and the odometry's ((m, N+1, 3), or (1, N+1, 3) when shared)
        of robots ``params`` (m, 5, n), m <= size, whose forward maps are W (m, 3, n_driven),
        with noise drawn in run order."""
        m, size = len(params), self.size
        # The integrator always gets all rows, the ones past m stale but finite: how it blocks
        # its sums depends on how many rows it is given, and a run's poses must not depend on
        # how many others share its sub-batch (a study of fewer runs is the start of one of more).
        twist = self.twist
        if self.slip is not None and self.slip_scale is not None:
            rolled = self.slip[:m]
            self.normals.fill(slip_rng, rolled)
            rolled *= self.slip_scale
            rolled *= (1.0 / np.sqrt(params[:, 0][:, self.driven]))[:, :, None]
            rolled += self.dphi_t
        else:
            rolled = self.dphi_t[None]
        np.matmul(W, rolled, out=twist[:m])                              # true body displacements
        if self.noisy:
            ticks, read = self.enc[:m], self.read[:m]
            self.normals.fill(enc_rng, ticks)
            ticks *= self.study.tol.noise
            ticks += self.angle
            np.floor(ticks, out=ticks)
            np.subtract(ticks[:, :, 1:], ticks[:, :, :-1], out=read)
            np.matmul(self.read_map, read, out=twist[size:size + m])       # the odometry's
        poses = integrate(twist.transpose(0, 2, 1), 1.0, self.study.initial)
        if self.shared is not None:
            return poses[:m], self.shared
        return poses[:m], poses[size:size + m]

    def moments(self, truth: np.ndarray, odometry: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Error mean (3, N+1), its m2 (N+1, 3, 3) and the odometry mean (N+1, 3) of m runs."""
        m, points = truth.shape[0], truth.shape[1]
        error, tmp = self.error[:, :m], self.tmp[:m]
        for c in range(3):
            np.subtract(odometry[:, :, c], truth[:, :, c], out=error[c])
        mean = error.mean(axis=1)                                        # (3, N+1)
        error -= mean[:, None, :]
        m2 = np.empty((points, 3, 3))
        for i in range(3):
            for j in range(i, 3):
                np.multiply(error[i], error[j], out=tmp)
                m2[:, i, j] = m2[:, j, i] = tmp.sum(axis=0)
        return mean, m2, odometry.mean(axis=0)


def drive_runs(study: Study, params: np.ndarray, slip_rng: np.random.Generator, enc_rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray]:
    """True and odometry poses (m, N+1, 3) of robots with parameters ``params`` (m, 5, n)
    driving ``study``'s wheel angles, with noise from the two generators (drawn in run order:
    slip (m, n, N), encoders (m, n, N+1)). The odometry is (1, N+1, 3) when its readings are
    noise-free, hence the same for every run."""
    return _Runs(study, len(params)).poses(params, forward_maps(study.robot, params), slip_rng, enc_rng)


def _quantised(dphi: np.ndarray, tick: float) -> np.ndarray:
    """(n, N) increments of noise-free readings floor(angle / tick) tick."""
    angle = np.vstack([np.zeros((1, dphi.shape[1])), np.cumsum(dphi, axis=0)]).T
    return np.diff(np.floor(angle / tick), axis=1) * tick


def sub_batch(study: Study) -> int:
    """Runs driven at once: the same for every block of a study."""
    return min(BLOCK, max(1, SUB_ELEMENTS // max(study.steps, 1)))


def run_block(study: Study, block: int, size: int, runs: _Runs | None = None) -> Moments:
    """The moments of block ``block`` (``size`` runs) of ``study``: the same numbers wherever
    and with whatever else it is run. ``runs``: buffers to reuse (from another block of it)."""
    params = draw_block(study.robot, study.tol, study.seed, block, size)
    slip_rng, enc_rng = generator(study.seed, block, SLIP), generator(study.seed, block, ENCODERS)
    runs = _Runs(study, sub_batch(study)) if runs is None else runs
    sub = runs.size
    W = forward_maps(study.robot, params)                                # (size, 3, n): one call per block
    final_truth, final_odometry = np.empty((size, 3)), np.empty((size, 3))
    total: tuple[int, np.ndarray, np.ndarray, np.ndarray] | None = None
    for r0 in range(0, size, sub):
        truth, odometry = runs.poses(params[r0:r0 + sub], W[r0:r0 + sub], slip_rng, enc_rng)
        m = len(truth)
        final_truth[r0:r0 + m] = truth[:, -1]
        final_odometry[r0:r0 + m] = odometry[:, -1]
        mean, m2, odo = runs.moments(truth, odometry)
        total = (m, mean.T.copy(), m2, odo) if total is None else _chan(*total, m, mean.T, m2, odo)
    assert total is not None
    count, mean, m2, odo = total
    return Moments(count, mean, m2, odo, final_truth, final_odometry)


def run_blocks(study: Study, blocks: list[tuple[int, int]]) -> list[Moments]:
    """The moments of each (block, size), in order (a chunk of work for one process)."""
    runs = _Runs(study, sub_batch(study))
    return [run_block(study, b, size, runs) for b, size in blocks]


def blocks_of(runs: int) -> list[tuple[int, int]]:
    """(block index, runs in it) for a study of ``runs`` runs."""
    return list(enumerate(block_sizes(runs)))


def combine(parts: list[Moments]) -> Moments:
    """Moments of all parts, merged in their order (so independent of who computed them)."""
    first = parts[0]
    total = (first.count, first.error_mean.copy(), first.error_m2.copy(), first.odometry_mean.copy())
    for part in parts[1:]:
        total = _chan(*total, part.count, part.error_mean, part.error_m2, part.odometry_mean)
    return Moments(*total, np.concatenate([p.final_truth for p in parts]),
                   np.concatenate([p.final_odometry for p in parts]))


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
