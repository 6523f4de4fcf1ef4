"""``wheelsim run``: simulate a robot and write its trajectory (CSV; pictures plug in here).

The command only parses options, calls :func:`wheelsim.simulation.simulate`, runs the output
writers and prints a summary. :func:`plan_outputs` lists the files to write, one
:class:`Output` each (CSV, PNG, GIF), checked before anything is simulated.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer

from ..errors import OptionError, OutputError
from ..kinematics.jacobian import Kinematics, analyze
from ..model.robot import Robot, WheelKind
from ..model.robotfile import load_robot
from ..output.budget import check_run, parse_size
from ..output.outputset import OutputSet
from ..simulation.timegrid import DEFAULT_DT, DEFAULT_DURATION
from ..simulation.trajectory import column_bound
from . import app, background, progress, report
from .common import echo, echo_json, parse_floats, warn, wrote

if TYPE_CHECKING:  # the simulator is imported when a run starts, so `wheelsim matrix` starts fast
    from ..simulation.trajectory import Trajectory


SLIP_WARN = 1e-9
"""Slip (rad/s) above which the wheels are said to fight."""


@dataclass(frozen=True)
class Output:
    """One file ``run`` writes: its key in the summary/JSON, its path and how to write it."""

    key: str
    path: str
    write: Callable[[Trajectory, Robot, str], object]


@app.command()
def run(
    robot: Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/mecanum.yaml.",
                                         show_default=False)],
    omega: Annotated[str | None, typer.Option(
        "--omega", metavar="W1,W2,...", help="Constant wheel speeds, rad/s, one per driven wheel in the robot file's order.",
        show_default=False)] = None,
    twist: Annotated[str | None, typer.Option(
        "--twist", metavar="U,V,R", help="Constant body twist u,v,r (m/s, m/s, rad/s), turned into wheel speeds; "
                        "refused if the robot cannot make it.", show_default=False)] = None,
    schedule: Annotated[str | None, typer.Option(
        "--schedule", metavar="FILE", help="Schedule file: YAML segments (duration + omega or twist) or CSV t,<wheel names>.",
        show_default=False)] = None,
    steer: Annotated[str | None, typer.Option(
        "--steer", metavar="DEG1,DEG2,...", help="With --omega: steering angles of the steered wheels, DEGREES, file order "
                        "[default: their theta in the robot file].", show_default=False)] = None,
    duration: Annotated[float | None, typer.Option(
        "--duration", metavar="SECONDS", help=f"Seconds to simulate [default: {DEFAULT_DURATION:g}; a schedule's own length].",
        show_default=False)] = None,
    dt: Annotated[float, typer.Option(
        "--dt", metavar="SECONDS", help="Time step, s; --duration must be a whole number of steps.")] = DEFAULT_DT,
    initial: Annotated[str, typer.Option(
        "--initial", metavar="X,Y,PSI", help="Initial pose x,y,psi: x and y in m, psi in DEGREES (counter-clockwise from x).")] = "0,0,0",
    integrator: Annotated[str | None, typer.Option(
        "--integrator", metavar="exact|euler|rk4", help="exact (SE(2) arcs, default), euler (the seed's loop) or rk4 "
                             "(default with --interp linear).", show_default=False)] = None,
    interp: Annotated[str | None, typer.Option(
        "--interp", metavar="hold|linear", help="CSV schedules: hold (default) or linear between rows.", show_default=False)] = None,
    out: Annotated[str, typer.Option("--out", metavar="DIR", help="Directory for output files.")] = "out",
    csv: Annotated[str | None, typer.Option(
        "--csv", metavar="PATH", help="CSV path [default: OUT/<robot name>.csv].", show_default=False)] = None,
    png: Annotated[str | None, typer.Option(
        "--png", metavar="PATH", help="PNG path [default: OUT/<robot name>.png].", show_default=False)] = None,
    gif: Annotated[str | None, typer.Option(
        "--gif", metavar="PATH", help="GIF path [default: OUT/<robot name>.gif].", show_default=False)] = None,
    every: Annotated[int, typer.Option("--every", metavar="K", help="Write every K-th time step to the CSV "
                                       "(the last step always); the pictures use every step.")] = 1,
    no_csv: Annotated[bool, typer.Option("--no-csv", help="Do not write the CSV.")] = False,
    html: Annotated[str | None, typer.Option(
        "--html", metavar="PATH", help="Also write a self-contained HTML page that plays the run (slider, speed, panels).",
        show_default=False)] = None,
    no_png: Annotated[bool, typer.Option("--no-png", help="Do not draw the PNG.")] = False,
    no_gif: Annotated[bool, typer.Option("--no-gif", help="Do not animate the GIF.")] = False,
    fps: Annotated[float | None, typer.Option(
        "--fps", metavar="FPS", help="GIF frames per second [default: real time, at most 50].", show_default=False)] = None,
    max_frames: Annotated[int, typer.Option("--max-frames", metavar="N", help="Most GIF frames; longer runs are subsampled.")] = 500,
    speed: Annotated[float | None, typer.Option(
        "--speed", metavar="X", help="GIF plays X times faster than real time (its clock shows simulated time) "
                                     "[default: 1, or faster for runs over 60 s, saying so].", show_default=False)] = None,
    max_memory: Annotated[str | None, typer.Option(
        "--max-memory", metavar="SIZE", help="Refuse a run estimated to need more memory than this, e.g. 2G "
                                             "[default: what the machine has available].", show_default=False)] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of text.")] = False,
) -> None:
    """Simulate a robot from wheel speeds, a twist or a schedule; write CSV, PNG and GIF.

    Poses are (x, y, psi) in the ground frame, twists (u, v, r) in the body frame; the CSV
    has one row per time step: t,x,y,psi,u,v,r,omega_<wheel>... (psi in radians there).
    The files of a run are put in place together when all are complete: an interrupted or
    failed run leaves the previous ones unchanged.

    Example: wheelsim run robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5
    """
    from ..simulation.simulator import simulate

    rob = load_robot(robot)
    kin = Kinematics.of(rob)
    pose0 = parse_floats(initial, "--initial", 3, "numbers x,y,psi (m, m, degrees)")
    pose0[2] = math.radians(pose0[2])
    # Flags become the library's values; the library checks counts, driven wheels and steering
    # and names its parameters, which the CLI's error handler maps back to these flags.
    omega_v = None if omega is None else parse_floats(omega, "--omega", what="wheel speeds (rad/s)")
    twist_v = None if twist is None else parse_floats(twist, "--twist", 3, "numbers u,v,r")
    steer_v = None if steer is None else np.radians(parse_floats(steer, "--steer", what="steering angles (degrees)"))
    steered = [w.name for w in rob.wheels if w.type is WheelKind.STEERED]
    if steered and omega is not None and steer is None:
        warn(f"{robot}: steered wheels {', '.join(steered)} are held at their theta in the robot file; "
             "give --steer (degrees) or drive with --twist")
    psi_given = math.degrees(pose0[2])
    if _looks_like_radians(psi_given):
        warn(f"--initial psi is in degrees, and {psi_given:g} deg is a tiny angle; if you meant {psi_given:g} rad, "
             f"give {math.degrees(psi_given):.6g}")
    if every < 1:
        raise OptionError(f"must be a whole number of steps, at least 1, got {every}", source="--every")
    outputs = plan_outputs(rob, out, None if no_csv else csv or "", None if no_png else png or "",
                           None if no_gif else gif or "", fps, max_frames, every=every, speed=speed, html=html)
    outs = OutputSet({item.key: item.path for item in outputs}, {"robot file": robot, "schedule": schedule})
    check_picture_paths(outputs)
    steps = _planned_steps(duration, dt, schedule, interp)
    if steps is not None:  # else simulate() refuses the grid itself, in its own words
        check_run(steps, column_bound(rob), wheels=len(rob.wheels),
                  pictures=not (no_png and no_gif) or html is not None,
                  available=None if max_memory is None else parse_size(max_memory),
                  source="--duration")
    with progress.phase("simulating"):
        traj = simulate(rob, omega=omega_v, twist=twist_v, schedule=schedule, duration=duration, dt=dt,
                        initial=pose0, integrator=integrator, interp=interp, steer=steer_v)
    source = "--omega" if omega is not None else "--twist" if twist is not None else str(schedule)
    require_finite(traj, source)
    files = write_outputs(outputs, outs, traj, rob)
    if json_out:
        echo_json(summary_dict(traj, files))
    else:
        echo(summary_text(traj, files))
    wrote([p for p in files.values() if p], outs.replaced, to_stderr=json_out)
    for text in report.unit_warnings(rob) + run_warnings(kin, traj):
        warn(f"{robot}: {text}")
    for text in speed_warnings(rob, traj, source):
        warn(text)


def _planned_steps(duration: float | None, dt: float, schedule: str | None, interp: str | None) -> int | None:
    """The run's step count, known before simulating, or None if the inputs do not give one
    (a bad dt, a broken schedule: simulate() then says what is wrong)."""
    from ..errors import WheelsimError
    from ..simulation.timegrid import DEFAULT_DURATION, step_count

    try:
        if duration is None and schedule is not None:
            from ..simulation.schedule_files import load_schedule

            duration = load_schedule(schedule, interp).duration
        return step_count(DEFAULT_DURATION if duration is None else duration, dt)
    except WheelsimError:
        return None


def _looks_like_radians(psi_deg: float) -> bool:
    """A heading like 1.5708 or 3.1416 given where degrees are expected: a multiple of 45
    degrees written in radians to 4 or more digits."""
    eighths = psi_deg / (math.pi / 4)
    return 0 < abs(psi_deg) <= 2 * math.pi + 1e-3 and round(eighths) != 0 and abs(eighths - round(eighths)) < 2e-4


@contextlib.contextmanager
def _skip_hint() -> Iterator[None]:
    """A run no picture can show: run and follow (which have --no-png and --no-gif) say how to skip them."""
    from ..pictures.plot import UNDRAWABLE

    try:
        yield
    except OutputError as exc:
        if exc.message.startswith(UNDRAWABLE) and exc.hint is None:
            exc.hint = "--no-png --no-gif skip the pictures"
        raise


def plan_outputs(rob: Robot, out: str, csv: str | None, png: str | None, gif: str | None,
                 fps: float | None, max_frames: int, *, every: int = 1, speed: float | None = None,
                 html: str | None = None, stem: str | None = None, reference: np.ndarray | None = None,
                 title: str | None = None, columns: Callable[[], dict[str, np.ndarray]] | None = None
                 ) -> list[Output]:
    """The files to write, their options checked before anything is simulated.

    ``csv`` / ``png`` / ``gif``: None to skip, "" for ``OUT/<stem>.<ext>`` (stem: the robot's
    name); ``html``: None to skip, else its path. The paths themselves are checked by the
    :class:`OutputSet` the run writes them through, a picture path's extension by
    :func:`check_picture_paths`. ``follow`` adds ``reference`` (P, 2), m, the path drawn
    under the trail, the page's ``title``, and ``columns()``: extra CSV columns, asked for
    when the CSV is written (the run they describe does not exist yet).
    """
    def path(given: str | None, ext: str) -> str:
        return given if given else os.path.join(out, f"{stem or rob.name}.{ext}")

    def write_gif(traj: Trajectory, robot: Robot, file: str) -> None:
        from ..pictures.animate import write_gif as animate  # matplotlib only for runs that draw
        from .picture_commands import announce_gif, fps_warning, gif_progress

        fps_warning(fps, traj)
        with _skip_hint():
            announce_gif(animate(traj, robot, file, fps=fps, max_frames=max_frames, progress=gif_progress(),
                                 speed=speed, reference=reference))

    def write_png(traj: Trajectory, robot: Robot, file: str) -> None:
        from ..pictures.plot import write_png as plot

        with progress.phase("PNG"), _skip_hint():
            plot(traj, robot, file, reference=reference)

    def write_csv(traj: Trajectory, robot: Robot, file: str) -> None:
        from ..output.csvfile import write_csv as write

        write(traj, file, None if columns is None else columns(), every=every, progress=progress.bar("CSV", "rows"))

    def write_html(traj: Trajectory, robot: Robot, file: str) -> None:
        from ..pictures.html import write_html as page

        page(traj, robot, file, reference=reference, title=title)

    outputs = []
    if csv is not None:
        outputs.append(Output("csv", path(csv, "csv"), write_csv))
    if png is not None:
        outputs.append(Output("png", path(png, "png"), write_png))
    if gif is not None:
        outputs.append(Output("gif", path(gif, "gif"), write_gif))
    if html is not None:
        outputs.append(Output("html", html, write_html))
    if gif is not None:
        from ..pictures.animate import check_frame_options  # no matplotlib: the module draws lazily

        check_frame_options(fps, max_frames, speed)
    return outputs


def write_outputs(outputs: list[Output], outs: OutputSet, traj: Trajectory, rob: Robot) -> dict[str, str | None]:
    """Write every planned output into the set's temporaries, commit them together, and
    return the summary's files (csv, png, gif: the path written, or None)."""
    files: dict[str, str | None] = {"csv": None, "png": None, "gif": None}
    with outs:
        temps = {item.key: outs.temp(item.key) for item in outputs}
        here = [item for item in outputs if item.key == "csv"]
        drawn = [item for item in outputs if item.key != "csv"]
        if here and drawn and background.can_fork():  # the CSV here, the pictures beside it
            child = background.Background([(functools.partial(item.write, traj, rob), temps[item.key])
                                           for item in drawn])
            try:
                for item in here:
                    item.write(traj, rob, temps[item.key])
                child.finish()
            except BaseException:  # an interrupt or a failure here: the child's work is moot
                child.stop()
                raise
        else:
            for item in outputs:
                item.write(traj, rob, temps[item.key])
        files.update(outs.commit())
    return files


def require_finite(traj: Trajectory, source: str) -> None:
    """Refuse a run whose numbers overflowed (a pose of 1e308 m, a heading of inf): they
    cannot be written to a CSV that reads back, nor drawn."""
    for name in ("pose", "twist", "omega"):
        values = getattr(traj, name)
        if values.size == 0 or math.isfinite(float(np.max(values))) and math.isfinite(float(np.min(values))):
            continue  # one pass each, no (N, k) mask: the usual case (max and min are NaN if any is)
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argmax(bad.any(axis=-1)))
            raise OptionError(f"the run overflows: its {name} is not finite from t = {traj.t[k]:g} s on",
                              source=source, hint="the speeds are too large for float64; check their units")


def _largest(values: np.ndarray) -> np.ndarray:
    """Each column's largest magnitude, (N, k) -> (k,), without an (N, k) array of magnitudes."""
    return np.maximum(np.max(values, axis=0), -np.min(values, axis=0))


FAST_WHEEL = 300.0
"""rad/s (2865 rpm) above which a wheel speed is probably rpm, or degrees per second."""


def speed_warnings(rob: Robot, traj: Trajectory, source: str) -> list[str]:
    """A wheel speed so high it was probably given in rpm (or deg/s) instead of rad/s."""
    if not traj.omega.size:
        return []
    # the speeds as given: motor limits may have clipped what the wheels turned
    given = traj.omega if traj.command is None else traj.command
    worst = _largest(given)
    i = int(np.argmax(worst))
    top = float(worst[i])
    if top <= FAST_WHEEL:
        return []
    if source == "--twist":  # the user gave m/s and rad/s, not wheel speeds: no rpm to suspect
        if traj.limit_notes:  # the motor limits scaled it down, and said so
            return []
        return [f"--twist: wheel {traj.wheels[i]!r} turns at {top:.4g} rad/s for it: a twist is u, v in m/s "
                "and r in rad/s"]
    rpm = top * 30 / math.pi
    return [f"{source}: wheel {traj.wheels[i]!r} turns at {top:.4g} rad/s ({rpm:.4g} rpm): wheel speeds are rad/s; "
            f"if you meant {top:.4g} rpm, that is {top * math.pi / 30:.4g} rad/s"]


def check_picture_paths(outputs: list[Output]) -> None:
    """Refuse a picture path whose extension names another format (--png out.jpg), before any work.

    Checked after the OutputSet, so a path that would overwrite an input says that first.
    """
    from ..pictures.plot import check_extension  # no matplotlib: the module draws lazily

    for item in outputs:
        if item.key in ("png", "gif") or (item.key == "html" and not item.path.lower().endswith(".htm")):
            check_extension(item.path, f".{item.key}", f"--{item.key}")


def summary_dict(traj: Trajectory, files: dict[str, str | None]) -> dict[str, object]:
    """The ``run`` JSON: the keys scripts rely on (README, Outputs) and a few extra."""
    return {
        "robot": traj.robot,
        "final_time": float(traj.t[-1]),
        "final_pose": [float(x) for x in traj.final_pose],
        "distance": traj.distance,
        "max_slip": traj.max_slip,
        "files": files,
        "steps": traj.steps,
        "dt": traj.duration / traj.steps,
        "integrator": traj.integrator,
        "wheels": list(traj.wheels),
        "units": {"final_time": "s", "final_pose": ["m", "m", "rad"], "distance": "m", "max_slip": "rad/s", "dt": "s"},
    }


def _show(x: float, digits: int = 6) -> str:
    """A number for people: 6 significant digits, round-off below 1e-12 shown as 0."""
    return "0" if abs(x) < 1e-12 else f"{x:.{digits}g}"


def _slip_parts(traj: Trajectory) -> str:
    """' (rolling X, side Y)' when the run has both kinds of slip, so the two are not confused."""
    if traj.slip is None or traj.side_slip is None:
        return ""
    rolling = float(np.max(np.abs(traj.slip))) if traj.slip.size else 0.0
    side = float(np.max(np.abs(traj.side_slip))) if traj.side_slip.size else 0.0
    return f" (rolling {_show(rolling, 3)}, side {_show(side, 3)})"


def summary_text(traj: Trajectory, files: dict[str, str | None]) -> str:
    """The short human summary on stdout."""
    x, y, psi = traj.final_pose
    dt = traj.duration / traj.steps
    lines = [
        f"robot:       {traj.robot} ({traj.steps} steps of {_show(dt)} s, {traj.integrator})",
        f"final time:  {_show(float(traj.t[-1]))} s",
        f"final pose:  x = {_show(x)} m, y = {_show(y)} m, psi = {_show(math.degrees(psi))} deg "
        f"({_show(psi)} rad)",
        f"distance:    {_show(traj.distance)} m",
        f"max slip:    {_show(traj.max_slip, 3)} rad/s" + _slip_parts(traj),
    ]
    if not any(files.values()):
        lines.append("wrote:       nothing")
    return "\n".join(lines)


def _first_largest(values: np.ndarray) -> int:
    """The first index whose value equals the largest to round-off (1e-9 relative): wheels that
    slip equally are named in file order, not by the last bits of their sums."""
    return int(np.flatnonzero(values >= values.max() * (1 - 1e-9))[0])


def run_warnings(kin: Kinematics, traj: Trajectory) -> list[str]:
    """What the user should know about this run: the layout's faults, fighting wheels, skids."""
    out = report.warnings(kin, analyze(kin), lateral_by_design=True)
    out += [f"motor limits: {note}" for note in traj.limit_notes]
    if traj.slip is not None and traj.slip.size:
        worst = _largest(traj.slip)
        if worst.max() > SLIP_WARN:
            i = _first_largest(worst)
            out.append(f"wheels fight: the speeds cannot all roll without slipping; max slip "
                       f"{worst[i]:.3g} rad/s at wheel {traj.wheels[i]!r} (the twist is their least-squares compromise)")
    if traj.side_slip is not None and traj.side_slip.size:
        worst = _largest(traj.side_slip)
        if worst.max() > SLIP_WARN:
            i = _first_largest(worst)
            out.append(f"wheels skid sideways: max side slip {worst[i]:.3g} rad/s at wheel {traj.side_wheels[i]!r}")
    return out
