"""Speed of the limits features: ``follow`` of a 60 s figure-8 at dt 0.01 (6,000 control steps),
the achievable set of a 64-wheel robot with limits (the ``info`` polytope), and ``slew``
(max_accel) on per-step commands: 1e6 steps of white noise below max_accel dt (the wheel
tracks), a ramp-heavy square wave (1,000 ramps of 250 steps a wheel), noise above max_accel dt
(the wheel lags and turns back nearly every step: the worst case), and the review's
``simulate`` of a differential drive with max_accel 40 on a random (200000, 2) omega.

Prints the best of REPEAT wall-clock runs of each (the library calls, no process start-up).
Run: make bench (or .venv/bin/python bench/bench_limits.py).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from wheelsim.follow.loop import follow
from wheelsim.follow.path import load_path
from wheelsim.kinematics.limits import extent, slew, slice_polygon, twist_set
from wheelsim.model.robotfile import load_robot, parse_robot
from wheelsim.simulation.simulator import simulate

ROOT = Path(__file__).resolve().parent.parent
REPEAT = 3


def best(run) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(REPEAT):
        start = time.perf_counter()
        out = run()
        times.append(time.perf_counter() - start)
    return min(times), out


def ring(n: int) -> str:
    """n roller wheels (phi 30) on a 0.5 m circle, each with its own max_speed."""
    lines = ["name: ring64", "wheels:"]
    for i in range(n):
        a = 2 * math.pi * i / n
        lines.append(f"  - {{name: w{i}, a: 0.05, theta: {math.degrees(a) + 90:.6f}, dx: {0.5 * math.cos(a):.6f}, "
                     f"dy: {0.5 * math.sin(a):.6f}, phi: 30, max_speed: {10 + i % 7}}}")
    return "\n".join(lines) + "\n"


def main() -> None:
    path = load_path(ROOT / "paths" / "figure8.csv")
    speed = path.length / 60.0  # the figure-8 in about 60 s
    print(f"follow paths/figure8.csv ({path.length:.2f} m at {speed:.3f} m/s, dt 0.01), best of {REPEAT}")
    for name in ("mecanum_x", "differential", "swerve", "car"):
        robot = load_robot(ROOT / "robots" / f"{name}.yaml")
        seconds, res = best(lambda robot=robot: follow(robot, path, speed=speed, dt=0.01, duration=70.0))
        steps = res.trajectory.steps  # type: ignore[attr-defined]
        print(f"  {name:13s} {steps:6d} steps  {seconds:6.3f} s  ({seconds / steps * 1e6:5.1f} us/step, "
              f"reached {res.reached}, rms cross-track {res.rms_cross_track * 1000:.2f} mm)")  # type: ignore[attr-defined]
    robot = parse_robot(ring(64), "<ring64>")

    def polytope() -> object:
        ts = twist_set(robot)
        return extent(ts), slice_polygon(ts, (0, 2))

    seconds, _ = best(polytope)
    print(f"info polytope of a 64-wheel robot (twist set, extent, box, both slices): {seconds:.3f} s")
    slews()


def slews() -> None:
    """slew on (N, 2) per-step commands at max_accel 40 rad/s^2, dt 0.01: d = 0.4 rad/s a step."""
    rng = np.random.default_rng(1)
    dt, accel = 0.01, np.array([40.0, 40.0])
    d = 40.0 * dt
    n = 1_000_000
    noise = 2.0 + rng.uniform(-0.4 * d, 0.4 * d, (n, 2))  # steps of at most 0.8 d: tracked
    square = np.where((np.arange(n) // 1000) % 2 == 0, 50.0, -50.0)[:, None] + rng.uniform(-0.2 * d, 0.2 * d, (n, 2))
    wild = rng.uniform(-2 * d, 2 * d, (100_000, 2))  # steps up to 4 d: lagging, turning back
    print(f"slew, per-step commands (N, 2), max_accel 40 rad/s^2, dt {dt} (d = {d:g} rad/s a step), best of {REPEAT}")
    for label, cmd in (("1e6 steps, white noise of amplitude 0.4 d (tracks)", noise),
                       ("1e6 steps, square wave +-50 every 1000 steps (ramps of 250)", square),
                       ("1e5 steps, white noise of amplitude 2 d (lags, worst case)", wild)):
        seconds, _ = best(lambda cmd=cmd: slew(cmd, dt, accel))
        print(f"  {label:62s} {seconds:7.3f} s  ({seconds / len(cmd) * 1e9:6.1f} ns/step)")
    robot = parse_robot((ROOT / "robots" / "differential.yaml").read_text().replace("max_speed: 6.28}", "max_speed: 6.28, max_accel: 40}"),
                        "<differential, max_accel 40>")
    omega = rng.uniform(-1.5, 1.5, (200_000, 2))  # steps below max_accel dt = 4 rad/s at dt 0.1
    seconds, _ = best(lambda: simulate(robot, omega=omega, dt=0.1))
    plain = parse_robot((ROOT / "robots" / "differential.yaml").read_text(), "<differential>")
    free, _ = best(lambda: simulate(plain, omega=omega, dt=0.1))
    print(f"simulate differential + max_accel 40, random (200000, 2) omega (+-1.5 rad/s, dt 0.1): {seconds:.3f} s "
          f"(without max_accel {free:.3f} s)")


if __name__ == "__main__":
    main()
