"""Pictures: the mission's run (CSV + PNG + GIF) against a plain matplotlib GIF, and a long GIF.

In one run, each as a fresh subprocess so interpreter start-up and imports count the same way:

(a) baseline: a plain matplotlib script, FuncAnimation + PillowWriter, writing a GIF of the
    same 101 frames at 480 x 480 of the mission's mecanum strafe (no wheelsim import);
(b) wheelsim: ``wheelsim run robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5 --out TMP`` when
    ``run`` writes pictures, else a script doing the same through the Python API
    (simulate or a closed-form trajectory, CSV if available, write_png, write_gif);
(c) a 2,000-frame GIF request (40 s at 50 fps) through the API: time and peak RSS;
(d) drawing cost against the run's length (issue 10): the mecanum driving a circle for 1e3,
    1e5 and 1e7 steps, simulated, then the PNG and the GIF (500 frames) drawn, each timed
    in the same process; and ``wheelsim run --no-csv`` (PNG and GIF) when ``run`` has that
    flag. The pictures are decimated first, so their time should barely grow with N.

The target (issue 4) is (b) <= (a) / 3. Prints the best of REPEAT runs of (a) and (b).
Run: make bench (or .venv/bin/python bench/bench_pictures.py).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REPEAT = 3
WHEELSIM = Path(sys.executable).parent / "wheelsim"
OMEGA = "1.5,-1.5,1.5,-1.5"

BASELINE = textwrap.dedent('''
    # A plain matplotlib animation of the mecanum strafe: full redraw per frame.
    import sys
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Polygon

    t = np.arange(101) * 0.1
    x, y, psi = np.zeros_like(t), 0.45 * t, np.zeros_like(t)   # omega 1.5,-1.5,1.5,-1.5: v = 0.45 m/s
    body = np.array([[0.4, 0.3], [-0.4, 0.3], [-0.4, -0.3], [0.4, -0.3]])
    wheels = [np.array([[dx + 0.3, dy + 0.06], [dx - 0.3, dy + 0.06], [dx - 0.3, dy - 0.06], [dx + 0.3, dy - 0.06]])
              for dx, dy in [(0.3, 0.2), (-0.3, 0.2), (-0.3, -0.2), (0.3, -0.2)]]

    fig, ax = plt.subplots(figsize=(4.8, 4.8), dpi=100)
    ax.set_aspect("equal")
    ax.set_xlim(-3, 3)
    ax.set_ylim(-1, 5.2)
    ax.grid(True)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.plot(x, y, "--", alpha=0.3)
    trail, = ax.plot([], [], "-")
    patches = [ax.add_patch(Polygon(body, closed=True, fc="lightsteelblue", ec="k"))]
    patches += [ax.add_patch(Polygon(w, closed=True, fc="tab:green", ec="k")) for w in wheels]
    clock = ax.text(0.02, 0.95, "", transform=ax.transAxes)

    def place(shape, k):
        c, s = np.cos(psi[k]), np.sin(psi[k])
        return np.c_[x[k] + c * shape[:, 0] - s * shape[:, 1], y[k] + s * shape[:, 0] + c * shape[:, 1]]

    def update(k):
        trail.set_data(x[: k + 1], y[: k + 1])
        for patch, shape in zip(patches, [body] + wheels):
            patch.set_xy(place(shape, k))
        clock.set_text(f"t = {t[k]:.2f} s")
        return [trail, clock, *patches]

    FuncAnimation(fig, update, frames=len(t)).save(sys.argv[1], writer=PillowWriter(fps=10))
''')

API_RUN = textwrap.dedent('''
    # wheelsim's mission run through the Python API (for when `run` does not draw yet).
    import os, sys
    import numpy as np
    from wheelsim.model.robotfile import load_robot
    from wheelsim.kinematics.jacobian import Kinematics
    from wheelsim.simulation.trajectory import Trajectory
    from wheelsim.pictures.plot import write_png
    from wheelsim.pictures.animate import write_gif
    out, omega, T, dt, fps, max_frames = sys.argv[1], [float(w) for w in sys.argv[2].split(",")], *map(float, sys.argv[3:7])
    robot = load_robot(os.path.join("robots", sys.argv[7] + ".yaml"))
    try:
        from wheelsim.simulation.simulator import simulate
        traj = simulate(robot, omega=omega, duration=T, dt=dt)
    except ImportError:
        k = Kinematics.of(robot)
        zeta = k.forward(np.asarray(omega))[0]
        N = int(round(T / dt)); t = np.arange(N + 1) * dt
        pose = np.c_[zeta[0] * t, zeta[1] * t, zeta[2] * t]   # the strafe has r = 0
        traj = Trajectory(robot.name, k.wheels, t, pose, np.tile(zeta, (N + 1, 1)), np.tile(omega, (N + 1, 1)))
    try:
        from wheelsim.output.csvfile import write_csv
        write_csv(traj, os.path.join(out, robot.name + ".csv"))
    except ImportError:
        pass
    if max_frames < 1000:   # the mission run: the PNG too
        write_png(traj, robot, os.path.join(out, robot.name + ".png"))
    info = write_gif(traj, robot, os.path.join(out, robot.name + ".gif"), fps=fps or None, max_frames=int(max_frames))
    print(info.frames, file=sys.stderr)
''')


SCALING = textwrap.dedent('''
    # simulate N steps, then time write_png and write_gif on the result (one process)
    import resource, sys, time
    import wheelsim
    from wheelsim.simulation.simulator import simulate
    from wheelsim.pictures.plot import write_png
    from wheelsim.pictures.animate import write_gif
    out, n = sys.argv[1], int(float(sys.argv[2]))
    robot = wheelsim.load_robot("robots/mecanum.yaml")
    t0 = time.perf_counter()
    traj = simulate(robot, twist=[0.5, 0.0, 0.3], duration=n * 0.01, dt=0.01)
    t1 = time.perf_counter()
    write_png(traj, robot, out + "/s.png")
    t2 = time.perf_counter()
    info = write_gif(traj, robot, out + "/s.gif")
    t3 = time.perf_counter()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f} {rss} {info.frames}")
''')


def scaling(tmp: Path) -> None:
    """(d): drawing time at 1e3, 1e5, 1e7 steps."""
    script = tmp / "scaling.py"
    script.write_text(SCALING)
    help_text = subprocess.run([str(WHEELSIM), "run", "--help"], cwd=ROOT, capture_output=True, text=True).stdout
    cli = "--no-csv" in help_text
    print("(d) drawing cost against run length (mecanum, twist 0.5,0,0.3, dt 0.01; GIF 500 frames)")
    print(f"  {'steps':>10s} {'simulate':>9s} {'PNG':>7s} {'GIF':>7s} {'peak RSS':>9s}" + ("  run --no-csv" if cli else ""))
    for n in (1e3, 1e5, 1e7):
        proc = subprocess.run([sys.executable, str(script), str(tmp), str(n)], cwd=ROOT, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(proc.stderr)
        sim, png, gif, rss, _frames = proc.stdout.split()
        line = f"  {n:10.0e} {float(sim):8.2f}s {float(png):6.2f}s {float(gif):6.2f}s {int(rss):6d} MiB"
        if cli:
            wall, peak = timed([str(WHEELSIM), "run", "robots/mecanum.yaml", "--twist", "0.5,0,0.3", "--dt", "0.01",
                                "--duration", f"{n * 0.01:g}", "--no-csv", "--out", str(tmp)])
            line += f"  {wall:6.2f}s {peak:6d} MiB"
        print(line)
    if not cli:
        print("  (wheelsim run has no --no-csv yet: the CLI column is left out)")


def timed(command: list[str]) -> tuple[float, int]:
    """Wall-clock seconds and peak RSS (MiB) of one subprocess (its own rusage, via wait4)."""
    start = time.perf_counter()
    proc = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    assert proc.stderr is not None
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(command)}\n{err.decode(errors='replace')}")
    return elapsed, usage.ru_maxrss // 1024


def run_draws_pictures() -> bool:
    """True when `wheelsim run` exists and writes a GIF (then (b) times the real command)."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([str(WHEELSIM), "run", "robots/mecanum.yaml", "--omega", OMEGA, "--out", tmp],
                              cwd=ROOT, capture_output=True)
        return proc.returncode == 0 and any(name.endswith(".gif") for name in os.listdir(tmp))


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base_script = Path(tmp) / "baseline.py"
        base_script.write_text(BASELINE)
        api_script = Path(tmp) / "api_run.py"
        api_script.write_text(API_RUN)
        out = Path(tmp) / "out"
        out.mkdir()
        use_cli = run_draws_pictures()
        if use_cli:
            ours_cmd = [str(WHEELSIM), "run", "robots/mecanum.yaml", "--omega", OMEGA, "--out", str(out)]
            ours_name = f"wheelsim run robots/mecanum.yaml --omega {OMEGA}"
        else:
            ours_cmd = [sys.executable, str(api_script), str(out), OMEGA, "10", "0.1", "0", "500", "mecanum"]
            ours_name = "API: CSV? + write_png + write_gif (run does not draw yet)"
        base = [timed([sys.executable, str(base_script), str(Path(tmp) / "baseline.gif")]) for _ in range(REPEAT)]
        ours = [timed(ours_cmd) for _ in range(REPEAT)]
        long_cmd = [sys.executable, str(api_script), str(out), OMEGA, "40", "0.02", "50", "2000", "mecanum"]
        long_t, long_rss = timed(long_cmd)
        long_size = (out / "mecanum.gif").stat().st_size
        b, o = min(t for t, _ in base), min(t for t, _ in ours)
        print(f"pictures, best of {REPEAT} runs (wall clock, whole process)")
        print(f"  {'what':60s} {'time':>8s} {'peak RSS':>9s}")
        print(f"  {'(a) matplotlib FuncAnimation + PillowWriter, 101 frames':60s} {b:7.2f}s {max(r for _, r in base):6d} MiB")
        print(f"  {'(b) ' + ours_name:60s} {o:7.2f}s {max(r for _, r in ours):6d} MiB")
        print(f"  {'(c) 2000-frame GIF (40 s at 50 fps, 480x480)':60s} {long_t:7.2f}s {long_rss:6d} MiB"
              f"  ({long_size / 1e6:.1f} MB file)")
        verdict = "meets" if o <= b / 3 else "MISSES"
        print(f"  (b)/(a) = {o / b:.2f}: {verdict} the target of <= 0.33")
        scaling(Path(tmp))


if __name__ == "__main__":
    main()
