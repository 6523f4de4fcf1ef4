"""Drift benchmark: Monte Carlo of odometry error on the batch axis, one core and on Dask.

    .venv/bin/python bench/bench_odometry.py [--runs 10000] [--steps 1000] [--dask-runs 100000] [--no-dask]

The seed's differential drive, wheel speeds (1, 1.2) rad/s at dt = 0.01 s, with noise on
every step: slip (k = 1e-4 m), encoders of 4096 ticks with 0.5 tick noise, and spreads of
the radii and wheel positions. It times, best of ``--repeat`` rounds (each round runs all three, so ratios compare runs made
under the same load), in this one process:

- ``drift``: the whole study (perturbed robots, slip and encoder draws, truth and odometry
  integrated, moments accumulated) for ``--runs`` x ``--steps``, single-threaded;
- ``batch simulation``: the true robots' noise-free motion alone (forward maps and exact
  integration of the same runs, in calls of as many rows as the study's, its fastest), the
  floor a study cannot go below: a study integrates twice (truth and odometry) and draws
  slip and encoder noise on top;
- ``simulate(batch)``: ``wheelsim.simulate`` of a RobotBatch of the same size (block by block,
  1000 robots at a time), which also computes every member's twists, wheel speeds and slip;
- the floor no study can go below: the batch simulation twice (truth and odometry) plus the
  four normal draws per run-step alone, against ``simulate(batch)`` (issue 12's 2x target);
- ``--workers 2``: ``--dask-runs`` runs on a 2-process LocalCluster (cluster start included)
  against the same runs in this process, best of ``--dask-repeat`` (needs dask.distributed,
  the ``wheelsim[dask]`` extra; without it the bench says so and skips this part).

The machine's load average is printed before and after: on a shared machine the numbers are
only as good as the quiet they were measured in.
"""

from __future__ import annotations

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core: no BLAS threads behind numpy's back

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)

from wheelsim.model.batch import RobotBatch  # noqa: E402
from wheelsim.model.robotfile import load_robot  # noqa: E402
from wheelsim.odometry.batchmotion import forward_maps  # noqa: E402
from wheelsim.odometry.distribute import INSTALL_HINT, run_study  # noqa: E402
from wheelsim.odometry.drift import Study, blocks_of, sub_batch  # noqa: E402
from wheelsim.odometry.errorfile import parse_errors  # noqa: E402
from wheelsim.odometry.normals import Normals  # noqa: E402
from wheelsim.odometry.perturb import draw_block  # noqa: E402
from wheelsim.simulation.integrate import integrate  # noqa: E402
from wheelsim.simulation.simulator import simulate  # noqa: E402

ERRORS = """seed: 1
wheels:
  all: {a: 0.0003, dy: 0.002}
encoders: {ticks_per_rev: 4096, noise: 0.5}
slip: {k: 1.0e-4}
"""


def load() -> str:
    """The 1, 5 and 15 minute load averages (Linux), or a dash."""
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "-"


def best_of(fns: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """The best wall time of each function over ``repeat`` rounds, each round running them all."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeat):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {name: min(values) for name, values in times.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--dask-runs", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--dask-repeat", type=int, default=1)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    robot = load_robot(os.path.join(ROOT, "robots", "differential.yaml"))
    tol = parse_errors(ERRORS).resolve(robot)
    dt = 0.01
    dphi = np.tile([1.0 * dt, 1.2 * dt], (args.steps, 1))
    study = Study(robot, tol, 1, dphi, dt)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}; load average {load()}")
    print(f"drift of robots/differential.yaml: {args.runs:,} runs x {args.steps:,} steps, slip + encoder noise "
          "every step, one core")

    rows = 2 * sub_batch(study)  # the study integrates truth and odometry rows of a sub-batch in one call

    def batch_alone() -> None:
        for b, size in blocks_of(args.runs):
            W = forward_maps(robot, draw_block(robot, tol, 1, b, size)).transpose(0, 2, 1)
            for r0 in range(0, size, rows):
                integrate(np.matmul(dphi, W[r0:r0 + rows]), 1.0, study.initial)

    def core_batch() -> None:
        for b, size in blocks_of(args.runs):
            params = draw_block(robot, tol, 1, b, size)
            batch = RobotBatch.of(robot, size=size, a=params[:, 0], theta=params[:, 1], dx=params[:, 2],
                                  dy=params[:, 3], phi=params[:, 4])
            simulate(batch, omega=dphi / dt, dt=dt)

    sub, n = sub_batch(study), dphi.shape[1]
    slip_buf, enc_buf = np.empty((sub, n, args.steps)), np.empty((sub, n, args.steps + 1))
    normals = Normals(enc_buf.size)

    def draws_alone() -> None:
        """The study's four normal draws per run-step (slip and encoder, two wheels), nothing else."""
        rng = np.random.default_rng(1)
        for _, size in blocks_of(args.runs):
            for r0 in range(0, size, sub):
                normals.fill(rng, slip_buf[:min(sub, size - r0)])
                normals.fill(rng, enc_buf[:min(sub, size - r0)])

    # interleaved, so that a ratio compares runs made under the same load
    t = best_of({"drift": lambda: run_study(study, args.runs), "batch": batch_alone, "core": core_batch,
                 "draws": draws_alone}, args.repeat)
    steps = args.runs * args.steps
    print(f"  drift                {t['drift']:7.2f} s   {steps / t['drift'] / 1e6:6.2f} M run-steps/s")
    print(f"  batch simulation     {t['batch']:7.2f} s   {steps / t['batch'] / 1e6:6.2f} M run-steps/s   "
          f"drift / batch = {t['drift'] / t['batch']:.2f}")
    print(f"  simulate(batch)      {t['core']:7.2f} s   {steps / t['core'] / 1e6:6.2f} M run-steps/s   "
          f"drift / simulate(batch) = {t['drift'] / t['core']:.2f}")
    floor = 2 * t["batch"] + t["draws"]
    print(f"  floor: two batch simulations (truth and odometry) + the noise draws ({t['draws']:.2f} s) = {floor:.2f} s,"
          f" {floor / t['core']:.2f}x simulate(batch); the study's own work (maps, encoders, moments) adds "
          f"{t['drift'] - floor:.2f} s")
    print(f"  load average {load()}")
    if args.no_dask:
        return
    print(f"--workers 2 against one process, {args.dask_runs:,} runs x {args.steps:,} steps:")
    try:
        import distributed  # noqa: F401
    except ImportError:
        print(f"  --workers 2          not measured: dask.distributed is not installed ({INSTALL_HINT})")
        return
    t = best_of({"one": lambda: run_study(study, args.dask_runs),
                 "two": lambda: run_study(study, args.dask_runs, workers=2)}, args.dask_repeat)
    t_one, t_two = t["one"], t["two"]
    print(f"  one process          {t_one:7.2f} s")
    print(f"  --workers 2          {t_two:7.2f} s   (LocalCluster start included)   speed-up {t_one / t_two:.2f}x")
    print(f"  load average {load()}")


if __name__ == "__main__":
    main()
