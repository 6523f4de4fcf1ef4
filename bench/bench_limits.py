"""Speed of the limits features: ``follow`` of a 60 s figure-8 at dt 0.01 (6,000 control steps)
and the achievable set of a 64-wheel robot with limits (the ``info`` polytope).

Prints the best of REPEAT wall-clock runs of each (the library calls, no process start-up).
Run: make bench (or .venv/bin/python bench/bench_limits.py).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from wheelsim.follow.loop import follow
from wheelsim.follow.path import load_path
from wheelsim.kinematics.limits import extent, slice_polygon, twist_set
from wheelsim.model.robotfile import load_robot, parse_robot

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


if __name__ == "__main__":
    main()
