"""Integration benchmark: steps per second and peak memory per step, against the seed's loop.

    .venv/bin/python bench/bench_integrate.py [--max 1e7] [--loop-max 1e6]

For N = 1e3 .. 1e7 steps of the seed's mecanum robot with wheel speeds that change every
step (random (N, 4) omega, rad/s), it times, in this one process so the ratios hold on a
noisy machine:

- ``simulate()`` with each integrator (exact, euler, rk4): twists from wheel speeds, poses,
  slip, the whole Trajectory;
- the bare ``integrate()`` call (exact) on precomputed (N, 3) twists;
- a per-step Python loop written as the seed writes it (J(psi) built each step,
  zeta = W omega, eta += dt J zeta), measured only up to ``--loop-max`` steps (it is slow);
  larger N reuse the rate of the largest loop measured, marked with '*';
- at N = 1e6, where simulate's time goes: each stage of its path timed alone, against the
  time that 80x the loop's rate allows (issue 9's target).

Peak memory is tracemalloc's peak during ``simulate(..., integrator="exact")`` divided by N,
outputs included (the input omega array is allocated before tracing starts). Times are the
best of several repeats for small N; the first touch of fresh memory (page faults) counts.
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import platform
import sys
import time
import tracemalloc

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)

from wheelsim.kinematics.jacobian import Kinematics  # noqa: E402
from wheelsim.model.robotfile import load_robot  # noqa: E402
from wheelsim.simulation.integrate import integrate  # noqa: E402
from wheelsim.simulation.simulator import simulate  # noqa: E402

ROBOT = os.path.join(ROOT, "robots", "mecanum.yaml")  # the seed's chapter 3 mecanum
DT = 1e-3


def seed_loop(W: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
    """The seed's MATLAB loop, ported step by step (what the integrators replace)."""
    n = len(omega)
    eta = np.zeros((3, n + 1))
    for i in range(n):
        psi = eta[2, i]
        j_psi = np.array([[math.cos(psi), -math.sin(psi), 0.0],
                          [math.sin(psi), math.cos(psi), 0.0],
                          [0.0, 0.0, 1.0]])
        zeta = W @ omega[i]
        eta_dot = j_psi @ zeta
        eta[:, i + 1] = eta[:, i] + dt * eta_dot
    return eta.T


def best_time(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        gc.collect()
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def peak_bytes(fn) -> int:
    gc.collect()
    tracemalloc.start()
    try:
        result = fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    del result
    return peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max", type=float, default=1e7, help="largest N (default 1e7)")
    parser.add_argument("--loop-max", type=float, default=1e6, help="largest N for the Python loop (default 1e6)")
    parser.add_argument("--batch", type=int, default=10_000, help="batch size B for the batch comparison")
    parser.add_argument("--batch-steps", type=int, default=1_000, help="steps N of the batch comparison")
    args = parser.parse_args()
    robot = load_robot(ROBOT)
    kin = Kinematics.of(robot)
    rng = np.random.default_rng(2024)
    sizes = [n for n in (10**3, 10**4, 10**5, 10**6, 10**7) if n <= args.max]

    print(f"# wheelsim integration benchmark: mecanum (4 wheels), dt = {DT} s, wheel speeds change every step")
    print(f"# {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}, numpy {np.__version__}")
    print("# rates in million steps per second; '*' = loop rate extrapolated from the largest N measured")
    header = (f"{'N':>9} {'exact':>7} {'euler':>7} {'rk4':>7} {'bare':>7} {'loop':>7} "
              f"{'exact/loop':>11} {'B/step':>7}")
    print(header)
    print("-" * len(header))
    loop_rate = None
    for n in sizes:
        omega = rng.uniform(-3.0, 3.0, size=(n, 4))
        twists = omega @ kin.W.T
        repeats = 7 if n <= 10**5 else (3 if n <= 10**6 else 2)
        # warm up once at this size (imports, caches), untimed
        simulate(robot, omega=omega[: min(n, 1000)], dt=DT)
        runs = {method: (lambda m=method, w=omega: simulate(robot, omega=w, dt=DT, integrator=m))
                for method in ("exact", "euler", "rk4")}
        runs["bare"] = lambda z=twists: integrate(z, DT)
        measured = n <= args.loop_max
        if measured:
            runs["loop"] = lambda w=omega: seed_loop(kin.W, w, DT)
        # round-robin repeats, best of each: a burst of load elsewhere hits all alike
        best = {name: math.inf for name in runs}
        for i in range(repeats):
            for name, fn in runs.items():
                if name == "loop" and i >= (1 if n >= 10**6 else 2 if n >= 10**5 else repeats):
                    continue
                best[name] = min(best[name], best_time(fn, 1))
        rates = {name: n / t for name, t in best.items()}
        if measured:
            loop_rate = rates["loop"]
        peak = peak_bytes(lambda w=omega: simulate(robot, omega=w, dt=DT, integrator="exact"))
        mark = " " if measured else "*"
        ratio = rates["exact"] / loop_rate if loop_rate else float("nan")
        print(f"{n:>9.0e} {rates['exact'] / 1e6:7.2f} {rates['euler'] / 1e6:7.2f} {rates['rk4'] / 1e6:7.2f} "
              f"{rates['bare'] / 1e6:7.2f} {loop_rate / 1e6:6.3f}{mark} {ratio:10.0f}{mark} {peak / n:7.1f}",
              flush=True)
        del omega, twists, runs  # free this size before allocating the next
    print("# B/step: tracemalloc peak of simulate(exact) / N; the Trajectory alone is "
          "t 8 + pose 24 + twist 24 + omega 32 + slip 32 = 120 B/step")
    if loop_rate is not None and max(sizes) >= 10**6:
        breakdown(robot, kin, rng.uniform(-3.0, 3.0, size=(10**6, 4)), loop_rate)
    batch_vs_single(robot, rng, args.batch, args.batch_steps)


def breakdown(robot, kin: Kinematics, omega: np.ndarray, loop_rate: float) -> None:
    """Where simulate's time goes at N = 1e6: each stage of its one path timed alone (best of
    five, in the order simulate runs them), against the time 80x the seed's loop allows."""
    from wheelsim.kinematics.limits import Limits
    from wheelsim.simulation import simulator
    from wheelsim.simulation.inputs import WheelSpeeds
    from wheelsim.simulation.limiting import limit_commands
    from wheelsim.simulation.plan import extend, make_plan
    from wheelsim.simulation.timegrid import grid_times

    n = len(omega)
    inp = WheelSpeeds(omega)
    plan, _ = make_plan(inp, kin, DT, None)
    lim = Limits.of(robot)
    pose = integrate(plan.twist, DT)
    t = grid_times(n, n * DT)
    rows, twist = extend(plan.omega), extend(plan.twist)
    stages = {
        "input check (WheelSpeeds: shape, finite)": lambda: WheelSpeeds(omega),
        "plan (wheel speeds copied, twists W omega)": lambda: make_plan(inp, kin, DT, None),
        "motor limits (all within max_speed?)": lambda: limit_commands(plan.omega, plan.twist, False, lim, DT,
                                                                      lambda w, _s: w @ kin.W.T),
        "integration (exact)": lambda: integrate(plan.twist, DT),
        "time grid": lambda: grid_times(n, n * DT),
        "slip (omega - M zeta) and the Trajectory": lambda: simulator._trajectory(
            robot.name, kin, t, pose, twist, rows, "exact", "hold"),
        "simulate(), all of it": lambda: simulate(robot, omega=omega, dt=DT),
    }
    times = {name: best_time(fn, 5) for name, fn in stages.items()}
    budget = n / (80 * loop_rate)
    print(f"# where simulate's time goes, N = 1e6 (ms, best of 5); 80x the loop allows {budget * 1e3:.1f} ms:")
    for name, seconds in times.items():
        print(f"#   {name:<46} {seconds * 1e3:6.1f}")
    whole = times.pop("simulate(), all of it")
    parts = sum(times.values())
    print(f"#   the stages alone add up to {parts * 1e3:.1f} ms (each repeated on warm caches and reused memory); "
          f"in one simulate() every array is new: {whole * 1e3:.1f} ms")
    print(f"#   the integration alone leaves {(budget - times['integration (exact)']) * 1e3:.1f} ms of the 80x budget "
          f"for the other stages, which take {(parts - times['integration (exact)']) * 1e3:.1f} ms alone")


def batch_vs_single(robot, rng: np.random.Generator, size: int, steps: int) -> None:
    """Robot-steps per second of a batch (B perturbed mecanums, (N, 4) wheel speeds shared)
    against the steps per second of one run of B * N steps, measured back to back."""
    from wheelsim import RobotBatch

    base = robot.arrays()
    batch = RobotBatch.of(robot, size, a=base.a * (1 + 0.005 * rng.standard_normal((size, 4))))
    omega = rng.uniform(-3.0, 3.0, size=(steps, 4))
    long = rng.uniform(-3.0, 3.0, size=(size * steps, 4))
    simulate(batch, omega=omega[:10], dt=DT)
    best_b = best_s = math.inf
    for _ in range(3):
        best_b = min(best_b, best_time(lambda: simulate(batch, omega=omega, dt=DT), 1))
        best_s = min(best_s, best_time(lambda: simulate(robot, omega=long, dt=DT), 1))
    rb, rs = size * steps / best_b, size * steps / best_s
    print(f"# batch B = {size:.0e} x N = {steps:.0e}: {rb / 1e6:.2f} M robot-steps/s; one run of {size * steps:.0e} steps: "
          f"{rs / 1e6:.2f} M steps/s; single / batch = {rs / rb:.2f} (target <= 1.5)")


if __name__ == "__main__":
    main()
