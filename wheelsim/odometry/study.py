"""``drift``: the Python API of a drift study, from wheel speeds, a twist or a schedule to its
statistics beside their first-order prediction.

    result = drift(robot, "errors.yaml", twist=[0.5, 0, 0], duration=8, dt=0.01, runs=10000)
    result.summary()["final_error_cov"]     # (3, 3) Monte Carlo, x m, y m, psi rad
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import OptionError
from ..model.robot import Robot
from .distribute import run_study
from .drift import Moments, Study, ellipse_95
from .errorfile import ErrorModel, Tolerances
from .perturb import check_runs, check_seed, resolve_errors
from .propagate import predicted_covariance


@dataclass(frozen=True)
class DriftResult:
    """A finished drift study.

    Attributes:
        robot: robot name. runs, seed: as run. t: (N+1,) s.
        moments: the Monte Carlo moments (error mean (N+1, 3), covariance via .cov).
        predicted: (N+1, 3, 3) first-order covariance. nominal: (N+1, 3) the error-free path.
        limit_notes: what the robot's motor limits changed in the drive, one sentence each
            (as ``Trajectory.limit_notes``; empty when the wheels turned as commanded).
    """

    robot: str
    runs: int
    seed: int
    t: np.ndarray
    moments: Moments
    predicted: np.ndarray
    nominal: np.ndarray
    limit_notes: tuple[str, ...] = ()

    def summary(self) -> dict[str, Any]:
        """The JSON document of the study (README, Odometry, lists its keys)."""
        cov = self.moments.cov[-1]
        return {
            "robot": self.robot,
            "runs": self.runs,
            "seed": self.seed,
            "final_time": float(self.t[-1]),
            "final_error_mean": self.moments.error_mean[-1].tolist(),
            "final_error_cov": cov.tolist(),
            "predicted_cov": self.predicted[-1].tolist(),
            "ellipse_95": ellipse_95(cov),
            "predicted_ellipse_95": ellipse_95(self.predicted[-1]),
            "final_odometry_mean": self.moments.odometry_mean[-1].tolist(),
            "motor_limits": list(self.limit_notes),
        }

    def table(self) -> tuple[list[str], np.ndarray]:
        """Error statistics at every t_k: columns and rows (N+1, 20)."""
        cov, pred = self.moments.cov, self.predicted
        cols = ["t", "mean_x", "mean_y", "mean_psi", "sd_x", "sd_y", "sd_psi", "cov_xy", "cov_xpsi", "cov_ypsi",
                "pred_sd_x", "pred_sd_y", "pred_sd_psi", "pred_cov_xy", "pred_cov_xpsi", "pred_cov_ypsi",
                "odometry_x", "odometry_y", "odometry_psi"]
        parts = [self.t[:, None], self.moments.error_mean]
        for c in (cov, pred):
            parts += [np.sqrt(np.stack([c[:, 0, 0], c[:, 1, 1], c[:, 2, 2]], axis=1)),
                      np.stack([c[:, 0, 1], c[:, 0, 2], c[:, 1, 2]], axis=1)]
        parts.append(self.moments.odometry_mean)
        return cols, np.hstack(parts)


def wheel_steps(robot: Robot, omega: Any = None, twist: Any = None, schedule: Any = None,
                duration: float | None = None, dt: float = 0.01, initial: Any = (0.0, 0.0, 0.0)
                ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Per-step wheel angles (N, n) rad and the times (N+1,) of a drive, as ``simulate`` plans
    it (after the robot's motor limits), and what those limits changed (``limit_notes``)."""
    from ..simulation.simulator import simulate

    traj = simulate(robot, omega=omega, twist=twist, schedule=schedule, duration=duration, dt=dt, initial=initial)
    if traj.interp != "hold":
        raise OptionError("a drift study holds wheel speeds over each step; this schedule interpolates them",
                          source="schedule", hint="use a schedule with held rows (interp hold)")
    return traj.omega[:-1] * np.diff(traj.t)[:, None], traj.t, traj.limit_notes


RUN_STEPS_PER_SECOND = 7.3e6
"""One core's drift speed, bench/bench_odometry.py (README, Performance), for the estimate."""
MAX_RUN_STEPS = 25_000_000_000
"""Most run-steps (runs x steps) of a study on one core: about an hour at the 7.3 M run-steps/s
measured by bench/bench_odometry.py (README, Performance). A study beyond it is more likely a
slip of the finger (--runs 10000000 --dt 0.001) than a plan, and would run for hours with no
word; it is refused before any work, with what fits."""
SCHEDULER_CORES = 100
"""The cores a study on a Dask scheduler may assume (its size is known only once connected):
the limit there is this many times one core's."""


def check_work(runs: int, steps: int, workers: int | None = None, scheduler: str | None = None) -> None:
    """Refuse a study of more than :data:`MAX_RUN_STEPS` run-steps per core (OptionError naming
    ``runs``). ``workers`` local processes scale the limit by as many cores as they get (at
    most the machine's); a ``scheduler`` by :data:`SCHEDULER_CORES`."""
    cores = SCHEDULER_CORES if scheduler is not None else 1 if workers is None else \
        max(1, min(int(workers), os.cpu_count() or 1))
    limit = MAX_RUN_STEPS * cores
    work = runs * steps
    if work <= limit:
        return
    fits = limit // max(steps, 1)
    more = scheduler is None and cores < (os.cpu_count() or 1)  # workers beyond the cores add no speed
    where = "one core" if cores == 1 else f"{cores} cores"
    raise OptionError(f"{runs:,} runs x {steps:,} steps is {work:.3g} run-steps, about "
                      f"{work / RUN_STEPS_PER_SECOND / cores / 3600:.3g} hours on {where} at the measured "
                      f"{RUN_STEPS_PER_SECOND / 1e6:g} M run-steps/s a core; at most {limit:.3g} are allowed",
                      source="runs", hint=f"at most runs={fits} at these steps; or fewer steps, with a shorter "
                      "duration or a larger dt" + ("; or more workers" if more else ""))


def drift(robot: Robot, errors: ErrorModel | Tolerances | str | os.PathLike[str], *, omega: Any = None,
          twist: Any = None, schedule: Any = None, duration: float | None = None, dt: float = 0.01,
          runs: int = 1000, seed: int | None = None, initial: Any = (0.0, 0.0, 0.0), workers: int | None = None,
          scheduler: str | None = None) -> DriftResult:
    """Monte Carlo of the odometry error of ``runs`` true robots driven by the same input.

    Wheel speeds, twist or schedule as for ``simulate`` (a twist becomes wheel speeds through
    the nominal robot's M, as its controller would); ``initial`` (x m, y m, psi rad).
    ``seed`` overrides the error file's; ``workers`` / ``scheduler`` hand blocks to Dask.
    The robot's motor limits apply to the drive as in ``simulate`` (``limit_notes`` says what
    they changed); a study beyond :func:`check_work`'s limit is refused before any work.
    """
    check_runs(runs)
    if runs < 2:
        raise OptionError("a covariance needs at least 2 runs", source="runs")
    tol, file_seed = resolve_errors(robot, errors)
    seed = file_seed if seed is None else check_seed(seed)
    dphi, t, notes = wheel_steps(robot, omega, twist, schedule, duration, dt, initial)
    check_work(runs, len(dphi), workers, scheduler)
    eta0 = np.asarray(initial, float)
    study = Study(robot, tol, seed, dphi, float(dt), eta0)
    moments = run_study(study, runs, workers, scheduler)
    predicted, path = predicted_covariance(robot, tol, dphi, eta0)
    return DriftResult(robot.name, runs, seed, t, moments, predicted, path, notes)
