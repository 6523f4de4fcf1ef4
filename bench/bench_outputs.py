"""Outputs (issue 10): CSV speed, and what the pictures add to a long run.

(a) CSV formatting: ns per number of the old route (Python's repr through %-formatting)
    and of format_rows (pydantic-core's shortest digits, repr where the layouts differ), on
    a long run's own numbers; both give the same bytes, checked here on 20 million random
    float64 bit patterns too.
(b) ``wheelsim run robots/mecanum.yaml`` for 600 s at dt 0.001 (600,000 steps) with CSV,
    PNG and GIF against the same run with --no-png --no-gif: wall time, and peak memory as the
    PSS of the run's processes together (the pictures are drawn in a second process beside
    the CSV). Target: both ratios at most 1.5.
(c) ``run --no-csv`` (PNG and GIF) at 1e3, 1e5 and 1e7 steps: wall time and peak RSS.
(d) the same for a path that retraces itself: the mecanum driving a 1.67 m circle (twist
    0.5, 0, 0.3; dt 0.01), 1e7 steps being 4,800 laps; beside it, ``simulate`` alone in a
    fresh process, so "beyond the simulation" is the run's wall time minus that, and the same
    run with --no-png --no-gif, so "pictures" is what they add (best of two runs each).
    Target: that difference grows no more than 3x from 1e3 to 1e7 steps.

Run: make bench (or .venv/bin/python bench/bench_outputs.py [--quick] [--part b] [--part d] ...:
only the parts named, e.g. ``--part b`` for the 600 s run alone).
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


def _pss_kb(pid: int) -> int:
    """Proportional set size of a process, kB (shared pages split between their sharers)."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("Pss:"))
    except (OSError, StopIteration):  # the process has just ended
        return 0


def _tree_pss_kb(pid: int) -> int:
    """PSS of a run and of the process drawing its pictures beside it (cli/background.py)."""
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            children = [int(c) for c in f.read().split()]
    except OSError:
        children = []
    return _pss_kb(pid) + sum(_pss_kb(c) for c in children)


def timed_run(args: list[str], tree: bool = False) -> tuple[float, float]:
    """(wall s, peak memory MB) of ``wheelsim ARGS`` in a fresh process: wait4's ru_maxrss, or
    with ``tree`` the peak of the run's and its picture process's PSS together, sampled every
    5 ms (a run that draws beside its CSV holds memory in two processes at once; ru_maxrss
    would report only the larger)."""
    t = time.perf_counter()
    proc = subprocess.Popen([str(SCRIPT), *args], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    peak = 0
    while tree and proc.poll() is None:
        peak = max(peak, _tree_pss_kb(proc.pid))
        time.sleep(0.005)
    _, status, usage = os.wait4(proc.pid, 0) if not tree else (proc.pid, proc.returncode << 8, None)
    wall = time.perf_counter() - t
    err = proc.stderr.read().decode() if proc.stderr else ""
    if proc.stderr:
        proc.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"wheelsim {' '.join(args)} failed: {err}")
    return wall, (peak if tree else usage.ru_maxrss) / 1024


def run_costs(quick: bool, steps_too: bool = True) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base = ["run", MECANUM, "--omega", "1.5,-1.5,1.5,-1.5", "--duration", "600", "--dt", "0.001", "--out", tmp]
        plain = min(timed_run(base + ["--no-png", "--no-gif"]) for _ in range(2))
        full = min(timed_run(base) for _ in range(2))
        plain_mem = max(timed_run(base + ["--no-png", "--no-gif"], tree=True)[1] for _ in range(2))
        full_mem = max(timed_run(base, tree=True)[1] for _ in range(2))
        print("(b) run, 600 s at dt 0.001 (600,000 steps), mecanum (best of 2 for time; memory: peak PSS of the"
              " run's processes together, sampled, worst of 2):")
        print(f"    --no-png --no-gif   {plain[0]:6.1f} s  {plain_mem:7.0f} MB")
        print(f"    CSV + PNG + GIF     {full[0]:6.1f} s  {full_mem:7.0f} MB   ratios: time {full[0] / plain[0]:.2f}, "
              f"memory {full_mem / plain_mem:.2f} (target <= 1.5)")
        if not steps_too:
            return
        print("(c) run --no-csv (PNG + GIF), mecanum, dt 0.001:")
        for steps in (1_000, 100_000) if quick else (1_000, 100_000, 10_000_000):
            wall, rss = timed_run(["run", MECANUM, "--omega", "1.5,-1.5,1.5,-1.5", "--duration", f"{steps * 0.001:g}",
                                   "--dt", "0.001", "--out", tmp, "--no-csv"])
            print(f"    {steps:>10,} steps   {wall:6.1f} s  {rss:7.0f} MB")


SIMULATE_ONLY = """
import sys, time
import wheelsim
robot = wheelsim.load_robot(sys.argv[1])
t = time.perf_counter()
wheelsim.simulate(robot, twist=[0.5, 0.0, 0.3], duration=int(sys.argv[2]) * 0.01, dt=0.01)
print(time.perf_counter() - t)
"""


def retraced(quick: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        print("(d) run --no-csv (PNG + GIF) of a circle retraced (mecanum, twist 0.5,0,0.3, dt 0.01):")
        print(f"    {'steps':>10s} {'laps':>6s} {'wall':>7s} {'simulate':>9s} {'beyond':>7s} {'peak RSS':>9s}"
              f"   {'no pictures':>11s} {'pictures':>9s}")
        first = None
        for steps in (1_000, 100_000) if quick else (1_000, 100_000, 10_000_000):
            sim = float(subprocess.run([sys.executable, "-c", SIMULATE_ONLY, MECANUM, str(steps)], cwd=ROOT,
                                       capture_output=True, text=True, check=True).stdout)
            args = ["run", MECANUM, "--twist", "0.5,0,0.3", "--dt", "0.01", "--duration", f"{steps * 0.01:g}",
                    "--out", tmp, "--no-csv"]
            # best of two (the machine is shared): the run, and the same run without its pictures
            (wall, rss), (plain, plain_rss) = (min(timed_run(a) for _ in range(2)) for a in
                                               (args, args + ["--no-png", "--no-gif"]))
            beyond = wall - sim
            first = first or beyond
            laps = steps * 0.01 * 0.3 / (2 * np.pi)
            print(f"    {steps:>10,} {laps:6.0f} {wall:6.1f}s {sim:8.2f}s {beyond:6.1f}s {rss:7.0f} MB"
                  f"   {plain:10.1f}s {wall - plain:8.1f}s   ({beyond / first:.2f}x the 1e3 run beyond the "
                  "simulation; target <= 3)")
        from wheelsim.output.budget import PICTURE_BYTES_PER_STEP

        print(f"    pictures add {(rss - plain_rss) * 2**20 / steps:.1f} bytes a step at {steps:,} steps "
              f"(budget.PICTURE_BYTES_PER_STEP = {PICTURE_BYTES_PER_STEP})")


def parts(argv: list[str]) -> set[str]:
    """The parts ``--part X`` names (a, b, c, d; (b) and (c) are one pass), or all of them."""
    named = {argv[i + 1] for i, arg in enumerate(argv[:-1]) if arg == "--part"}
    unknown = named - set("abcd")
    if unknown:
        raise SystemExit(f"bench_outputs: no part {', '.join(sorted(unknown))} (parts: a, b, c, d)")
    return named or set("abcd")


def main() -> None:
    quick = "--quick" in sys.argv
    chosen = parts(sys.argv[1:])
    if chosen & {"b", "c"}:
        run_costs(quick, "c" in chosen)  # first: a child's ru_maxrss counts the parent's pages it was forked with
    if "d" in chosen:
        retraced(quick)
    if "a" in chosen:
        csv_speed(quick)


if __name__ == "__main__":
    main()
