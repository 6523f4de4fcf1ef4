"""Outputs (issue 10): CSV speed, and what the pictures add to a long run.

(a) CSV formatting: ns per number of the old route (Python's repr through %-formatting)
    and of format_rows (pydantic-core's shortest digits, repr where the layouts differ), on
    a long run's own numbers; both give the same bytes, checked here on 20 million random
    float64 bit patterns too.
(b) ``wheelsim run robots/mecanum.yaml`` for 600 s at dt 0.001 (600,000 steps) with CSV,
    PNG and GIF against the same run with --no-png --no-gif: wall time and peak RSS (each a
    fresh subprocess, peak from wait4's ru_maxrss). Target: both ratios at most 1.5.
(c) ``run --no-csv`` (PNG and GIF) at 1e3, 1e5 and 1e7 steps: wall time and peak RSS.

Run: make bench (or .venv/bin/python bench/bench_outputs.py [--quick]).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
SCRIPT = Path(sys.executable).parent / "wheelsim"
MECANUM = str(ROOT / "robots" / "mecanum.yaml")


def cpu_ns_per_number(fn, block: np.ndarray, repeat: int = 5) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn(block)
        best = min(best, time.process_time() - t)
    return best / block.size * 1e9


def csv_speed(quick: bool) -> None:
    import wheelsim
    from wheelsim.output import csvfile

    robot = wheelsim.load_robot(MECANUM)
    traj = wheelsim.simulate(robot, omega=[1.5, -1.0, 1.2, -0.7], duration=60, dt=0.001)
    rows = np.column_stack([traj.t, traj.pose, traj.twist, traj.omega] + ([traj.slip] if traj.slip is not None else []))
    block = rows[:20_000] + 0.0
    blocks = [block[i:i + csvfile.CSV_BLOCK] for i in range(0, len(block), csvfile.CSV_BLOCK)]

    def old(b: np.ndarray) -> None:
        for part in blocks:
            csvfile.format_rows_repr(part)

    def new(b: np.ndarray) -> None:
        for part in blocks:
            csvfile.format_rows(part)

    slow, fast = cpu_ns_per_number(old, block), cpu_ns_per_number(new, block)
    print(f"(a) CSV formatting, {block.size:,} numbers of a mecanum run (CPU time, best of 5):")
    print(f"    repr route {slow:6.0f} ns/number   format_rows {fast:6.0f} ns/number   {slow / fast:.1f}x faster")
    rng = np.random.default_rng(1)
    count = 2_000_000 if quick else 20_000_000
    for _ in range(count // 1_000_000):
        bits = rng.integers(0, 2**64, size=(100_000, 10), dtype=np.uint64).view(np.float64)
        bits[~np.isfinite(bits)] = 1.0
        bits += 0.0
        assert csvfile._format_fast(bits) == csvfile.format_rows_repr(bits)
    print(f"    same bytes as repr on {count:,} random float64 bit patterns: yes")


def timed_run(args: list[str]) -> tuple[float, float]:
    """(wall s, peak RSS MB) of ``wheelsim ARGS`` in a fresh process."""
    t = time.perf_counter()
    proc = subprocess.Popen([str(SCRIPT), *args], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    err = proc.stderr.read().decode() if proc.stderr else ""
    if proc.stderr:
        proc.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"wheelsim {' '.join(args)} failed: {err}")
    return wall, usage.ru_maxrss / 1024


def run_costs(quick: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base = ["run", MECANUM, "--omega", "1.5,-1.5,1.5,-1.5", "--duration", "600", "--dt", "0.001", "--out", tmp]
        plain = timed_run(base + ["--no-png", "--no-gif"])
        full = timed_run(base)
        print("(b) run, 600 s at dt 0.001 (600,000 steps), mecanum:")
        print(f"    --no-png --no-gif   {plain[0]:6.1f} s  {plain[1]:7.0f} MB")
        print(f"    CSV + PNG + GIF     {full[0]:6.1f} s  {full[1]:7.0f} MB   ratios: time {full[0] / plain[0]:.2f}, "
              f"memory {full[1] / plain[1]:.2f} (target <= 1.5)")
        print("(c) run --no-csv (PNG + GIF), mecanum, dt 0.001:")
        for steps in (1_000, 100_000) if quick else (1_000, 100_000, 10_000_000):
            wall, rss = timed_run(["run", MECANUM, "--omega", "1.5,-1.5,1.5,-1.5", "--duration", f"{steps * 0.001:g}",
                                   "--dt", "0.001", "--out", tmp, "--no-csv"])
            print(f"    {steps:>10,} steps   {wall:6.1f} s  {rss:7.0f} MB")


def main() -> None:
    quick = "--quick" in sys.argv
    run_costs(quick)  # first: a child's ru_maxrss counts the parent's pages it was forked with
    csv_speed(quick)


if __name__ == "__main__":
    main()
