"""``wheelsim follow``: drive a robot along a path with a controller; write CSV, PNG, GIF and HTML like ``run``.

The outputs go through ``run``'s :class:`~wheelsim.output.outputset.OutputSet` and
:func:`~wheelsim.cli.run_command.write_outputs`: checked before anything is simulated (an
output that is the robot file, the path file or another output is refused), written to
temporaries, put in place together, one ``wrote:`` line per file.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

from ..errors import WheelsimError
from ..model.robot import Robot
from ..model.robotfile import load_robot
from ..output.outputset import OutputSet
from . import app, progress, report
from .common import echo, echo_json, parse_floats, warn, wrote
from .run_command import Output, _show, check_picture_paths, write_outputs
from .run_command import plan_outputs as run_plan

if TYPE_CHECKING:  # pragma: no cover
    from ..follow.loop import FollowResult
    from ..follow.path import Path

OPTION_NAMES = {"speed": "--speed", "lookahead": "--lookahead", "tolerance": "--tolerance", "dt": "--dt",
                "duration": "--duration", "controller": "--controller", "initial": "--initial",
                "--duration": "--duration", "--dt": "--dt"}
"""Library parameter names -> this command's flags, for error messages."""


@app.command("follow")
def follow_command(
    robot: Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/mecanum_x.yaml.",
                                         show_default=False)],
    path: Annotated[str, typer.Option("--path", metavar="FILE", help="Path: CSV x,y[,psi] (psi in rad; a run's CSV "
                                      "works) or YAML waypoints [x, y] / [x, y, psi] (psi in DEGREES).",
                                      show_default=False)],
    controller: Annotated[str, typer.Option("--controller", metavar="auto|pure-pursuit|pose",
                                            help="auto: pose for robots that make every twist (mecanum, omni, swerve), "
                                                 "else pure-pursuit (differential, car).")] = "auto",
    speed: Annotated[float, typer.Option("--speed", metavar="M/S", help="Speed along the path, m/s (the motor limits "
                                         "may scale it down).")] = 0.5,
    lookahead: Annotated[float | None, typer.Option("--lookahead", metavar="M", help="Lookahead distance along the "
                                                    "path, m [default: from the robot's size].", show_default=False)] = None,
    tolerance: Annotated[float, typer.Option("--tolerance", metavar="M", help="Goal reached within this distance, m.")] = 0.05,
    duration: Annotated[float | None, typer.Option("--duration", metavar="SECONDS", help="The longest it may try, s "
                                                   "[default: 3 x the path at the speed + 10 s].", show_default=False)] = None,
    dt: Annotated[float, typer.Option("--dt", metavar="SECONDS", help="Control and integration step, s.")] = 0.01,
    initial: Annotated[str | None, typer.Option("--initial", metavar="X,Y,PSI", help="Start pose: x, y in m, psi in "
                                                "DEGREES [default: the path's start, facing along it].",
                                                show_default=False)] = None,
    out: Annotated[str, typer.Option("--out", metavar="DIR", help="Directory for output files.")] = "out",
    csv: Annotated[str | None, typer.Option("--csv", metavar="PATH", help="CSV path [default: OUT/<robot>-follow.csv].",
                                            show_default=False)] = None,
    png: Annotated[str | None, typer.Option("--png", metavar="PATH", help="PNG path [default: OUT/<robot>-follow.png].",
                                            show_default=False)] = None,
    gif: Annotated[str | None, typer.Option("--gif", metavar="PATH", help="GIF path [default: OUT/<robot>-follow.gif].",
                                            show_default=False)] = None,
    html: Annotated[str | None, typer.Option("--html", metavar="PATH", help="Also write a self-contained HTML page "
                                             "that plays the run over the path (slider, speed, panels).",
                                             show_default=False)] = None,
    no_png: Annotated[bool, typer.Option("--no-png", help="Do not draw the PNG.")] = False,
    no_gif: Annotated[bool, typer.Option("--no-gif", help="Do not animate the GIF.")] = False,
    fps: Annotated[float | None, typer.Option("--fps", metavar="FPS", help="GIF frames per second [default: real time, "
                                              "at most 50].", show_default=False)] = None,
    max_frames: Annotated[int, typer.Option("--max-frames", metavar="N", help="Most GIF frames.")] = 500,
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of text.")] = False,
) -> None:
    """Drive a robot along a path: a controller's twist every step, the motor limits, the exact integrator.

    Pure pursuit (differential drives, cars) or a pose controller that also keeps the path's
    psi (omnidirectional robots). The CSV is run's plus the nearest path point (ref_x, ref_y,
    ref_psi) and the signed cross-track error (m, left positive); the PNG, the GIF and the
    HTML page (--html) draw the path under the trail. A car asked for a turn tighter than its minimum radius is refused; a
    goal not reached within --duration is said on stderr (and "reached": false in --json).

    Example: wheelsim follow robots/mecanum_x.yaml --path paths/figure8.csv --speed 0.5
    """
    from ..follow.loop import follow
    from ..follow.path import load_path

    rob = load_robot(robot)
    course = load_path(path)
    pose0 = None
    if initial is not None:
        pose0 = parse_floats(initial, "--initial", 3, "numbers x,y,psi (m, m, degrees)")
        pose0[2] = math.radians(pose0[2])
    found: dict[str, Any] = {}  # the result, for the writers (they run after follow())
    outputs = plan_outputs(rob, course, found, out, csv, None if no_png else png or "",
                           None if no_gif else gif or "", html, fps, max_frames)
    outs = OutputSet({item.key: item.path for item in outputs}, {"robot file": robot, "path": path})
    check_picture_paths(outputs)
    try:
        with progress.phase("following"):
            res = follow(rob, course, controller=controller, speed=speed, lookahead=lookahead, tolerance=tolerance,
                         duration=duration, dt=dt, initial=pose0)
    except WheelsimError as exc:
        if exc.source in OPTION_NAMES:
            exc.source = OPTION_NAMES[exc.source]
        elif exc.source is None or exc.source == "path":
            exc.source = path
        raise
    found["result"] = res
    traj = res.trajectory
    files = write_outputs(outputs, outs, traj, rob)
    doc = summary(res, course.source, course.length, files)
    if json_out:
        echo_json(doc)
    else:
        echo(summary_text(doc))
    wrote([p for p in files.values() if p], outs.replaced, to_stderr=json_out)
    if not res.reached:
        to_goal = float(np.hypot(*(traj.pose[-1, :2] - course.xy[-1])))
        warn(f"{path}: goal not reached within {res.time:g} s (the robot ended {to_goal:.3g} m from it, tolerance "
             f"{tolerance:g} m); give a longer --duration, a higher --speed or a larger --tolerance")
    for text in report.unit_warnings(rob):
        warn(f"{robot}: {text}")


def plan_outputs(rob: Robot, course: Path, found: dict[str, Any], out: str, csv: str | None, png: str | None,
                 gif: str | None, html: str | None, fps: float | None, max_frames: int) -> list[Output]:
    """The files ``follow`` writes: ``run``'s, named ``OUT/<robot>-follow.<ext>`` (CSV always),
    every picture drawing ``course`` under the trail, the CSV gaining the reference columns
    of the follow result the command leaves in ``found["result"]``."""
    def columns() -> dict[str, np.ndarray]:
        res: FollowResult = found["result"]
        extra = {"ref_x": res.reference[:, 0], "ref_y": res.reference[:, 1], "ref_psi": res.reference[:, 2],
                 "cross_track": res.cross_track}
        if course.psi is None:
            del extra["ref_psi"]
        return extra

    return run_plan(rob, out, csv or "", png, gif, fps, max_frames, html=html, stem=f"{rob.name}-follow",
                    reference=course.xy, title=f"wheelsim follow: {rob.name} on {course.source}", columns=columns)


def summary(res: Any, source: str, length: float, files: dict[str, str | None]) -> dict[str, Any]:
    """The ``follow --json`` document: run's keys plus reached, time, max and rms cross-track."""
    traj = res.trajectory
    return {
        "robot": traj.robot,
        "path": source,
        "path_length": length,
        "controller": res.controller,
        "lookahead": res.lookahead,
        "speed": res.speed,
        "reached": res.reached,
        "time": res.time,
        "max_cross_track": res.max_cross_track,
        "rms_cross_track": res.rms_cross_track,
        "desaturated_steps": res.desaturated,
        "min_turning_radius": res.min_radius if math.isfinite(res.min_radius) else None,
        "final_time": float(traj.t[-1]),
        "final_pose": [float(x) for x in traj.final_pose],
        "distance": traj.distance,
        "max_slip": traj.max_slip,
        "steps": traj.steps,
        "dt": traj.duration / traj.steps,
        "wheels": list(traj.wheels),
        "files": files,
        "units": {"path_length": "m", "lookahead": "m", "speed": "m/s", "time": "s", "max_cross_track": "m",
                  "rms_cross_track": "m", "min_turning_radius": "m", "final_time": "s", "final_pose": ["m", "m", "rad"],
                  "distance": "m", "max_slip": "rad/s", "dt": "s"},
    }


def summary_text(doc: dict[str, Any]) -> str:
    x, y, psi = doc["final_pose"]
    reached = f"yes, at t = {_show(doc['time'])} s" if doc["reached"] else f"NO (gave up at t = {_show(doc['time'])} s)"
    lines = [
        f"robot:        {doc['robot']} ({doc['controller']} controller, lookahead {_show(doc['lookahead'], 3)} m, "
        f"{doc['steps']} steps of {_show(doc['dt'])} s)",
        f"path:         {doc['path']} ({_show(doc['path_length'], 4)} m)",
        f"reached:      {reached}",
        f"cross-track:  max {_show(doc['max_cross_track'], 3)} m, rms {_show(doc['rms_cross_track'], 3)} m",
        f"final pose:   x = {_show(x)} m, y = {_show(y)} m, psi = {_show(math.degrees(psi))} deg",
        f"distance:     {_show(doc['distance'])} m",
    ]
    if doc["desaturated_steps"]:
        lines.append(f"limits:       the twist was scaled into max_speed on {doc['desaturated_steps']} of "
                     f"{doc['steps']} steps")
    if doc["min_turning_radius"] is not None:
        lines.append(f"turning:      minimum radius {_show(doc['min_turning_radius'], 4)} m (max_steer)")
    return "\n".join(lines)
