"""``wheelsim odometry``, ``drift``, ``umbmark``, ``calibrate``: odometry from encoders, its
drift, and the parameters that make it drift less (DESIGN.md section 15)."""

from __future__ import annotations

import math
import os
from typing import Annotated

import numpy as np
import typer

from ..errors import OptionError
from ..model.robotfile import load_robot
from . import app
from .common import echo, echo_json, parse_floats
from .run_command import plan_outputs, summary_dict, summary_text

RobotArg = Annotated[str, typer.Argument(metavar="ROBOT", help="Robot file (YAML), e.g. robots/differential.yaml.",
                                         show_default=False)]
LogOpt = Annotated[str, typer.Option("--log", metavar="FILE", show_default=False,
                                     help="Encoder log CSV: t and per wheel angle_<name> (rad, cumulative), "
                                          "ticks_<name> or omega_<name> (rad/s); steer_<name> for steered wheels.")]
TicksOpt = Annotated[int | None, typer.Option("--ticks-per-rev", metavar="N", show_default=False,
                                              help="Encoder ticks per wheel revolution, for ticks_ columns.")]
BitsOpt = Annotated[int | None, typer.Option("--counter-bits", metavar="16|32", show_default=False,
                                             help="Unwrap tick counters that wrap at 16 or 32 bits "
                                                  "[default: refuse a wrap].")]
OutOpt = Annotated[str, typer.Option("--out", metavar="DIR", help="Directory for output files.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of text.")]


def _initial_pose(text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    pose = parse_floats(text, "--initial", 3, "numbers x,y,psi (m, m, degrees)")
    pose[2] = math.radians(pose[2])
    return pose


def _ticks(value: int | None) -> int | None:
    if value is not None and value <= 0:
        raise OptionError(f"must be a positive whole number, got {value}", source="--ticks-per-rev")
    return value


@app.command()
def odometry(
    robot: RobotArg,
    log: LogOpt,
    ticks_per_rev: TicksOpt = None,
    counter_bits: BitsOpt = None,
    initial: Annotated[str | None, typer.Option(
        "--initial", metavar="X,Y,PSI", show_default=False,
        help="Start pose x,y,psi (m, m, DEGREES) [default: the log's first x,y,psi, else the origin].")] = None,
    out: OutOpt = "out",
    csv: Annotated[str | None, typer.Option("--csv", metavar="PATH", show_default=False,
                                            help="CSV path [default: OUT/<robot name>_odometry.csv].")] = None,
    png: Annotated[str | None, typer.Option("--png", metavar="PATH", show_default=False,
                                            help="PNG path [default: OUT/<robot name>_odometry.png].")] = None,
    no_png: Annotated[bool, typer.Option("--no-png", help="Do not draw the PNG.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """Dead reckoning: integrate an encoder log into poses; write CSV and PNG as run does.

    The robot file's (nominal) parameters turn each row's wheel angle increments into a body
    displacement, integrated exactly (SE(2) arcs), whatever the spacing of the time stamps.
    A log with ground-truth x,y,psi columns also gets the odometry's error against them.

    Example: wheelsim odometry robots/differential.yaml --log encoders.csv --ticks-per-rev 4096
    """
    from ..odometry.deadreckon import dead_reckon
    from ..odometry.logfile import read_log

    rob = load_robot(robot)
    tpr = _ticks(ticks_per_rev)
    pose0 = _initial_pose(initial)
    stem = f"{rob.name}_odometry"
    outputs = plan_outputs(rob, out, csv or os.path.join(out, f"{stem}.csv"),
                           None if no_png else png or os.path.join(out, f"{stem}.png"), None, None, 500)
    enc = read_log(log, rob, counter_bits)
    if enc.kind == "ticks" and tpr is None:
        raise OptionError(f"{log} has ticks_ columns: give the encoder resolution", source="--ticks-per-rev",
                          hint="e.g. --ticks-per-rev 4096")
    traj = dead_reckon(rob, enc, tpr, pose0)
    files: dict[str, str | None] = {"csv": None, "png": None, "gif": None}
    for item in outputs:
        item.write(traj, rob, item.path)
        files[item.key] = item.path
    result = summary_dict(traj, files)
    error = None if enc.truth is None else traj.pose[-1] - enc.truth[-1]
    if error is not None:
        result["final_error"] = [float(x) for x in error]
    if json_out:
        echo_json(result)
        return
    text = summary_text(traj, files)
    if error is not None:
        text += (f"\nvs truth:    final error x = {error[0]:.6g} m, y = {error[1]:.6g} m, "
                 f"psi = {math.degrees(error[2]):.6g} deg")
    echo(text)
