"""Commands that read a robot and report on it: matrix, inverse, info, schema."""

from __future__ import annotations

import json
from typing import Annotated

import numpy as np
import typer

from ..errors import KinematicsError, OptionError
from ..kinematics.jacobian import Kinematics, analyze
from ..kinematics.limits import Limits, desaturate, extent, steer_excess, turning_radius, twist_set
from ..kinematics.steering import steered_kinematics
from ..model.robot import WheelKind
from ..model.robotfile import load_robot
from ..output.outputset import OutputSet
from . import app, report
from .common import echo, echo_json, parse_floats, warn, wrote

RobotArg = Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/mecanum.yaml.", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of text.")]


@app.command()
def matrix(
    robot: RobotArg,
    format: Annotated[str, typer.Option("--format", "-f", metavar="text|json|csv|c",
                                        help="text, json, csv or c (C arrays for firmware).")] = "text",
    show_m: Annotated[bool, typer.Option("--m/--no-m", help="Also print M (omega = M twist). Always in json.")] = False,
    which: Annotated[str, typer.Option("--which", metavar="W|M", help="With --format csv: W or M.")] = "W",
    json_out: Annotated[bool, typer.Option("--json", help="Print JSON for scripts (the same as --format json).")] = False,
) -> None:
    """Print W (twist = W omega) and, with --m, M (omega = M twist) of a robot.

    Rows of M and columns of W follow the order of the robot file's wheels; twists are
    (u, v, r) in m/s, m/s, rad/s; wheel speeds in rad/s.

    Example: wheelsim matrix robots/mecanum.yaml --format c --m
    """
    if format not in report.MATRIX_FORMATS:
        raise OptionError(f"unknown format {format!r}", source="--format",
                          hint="choose one of " + ", ".join(report.MATRIX_FORMATS))
    if which not in ("W", "M"):
        raise OptionError(f"{which!r} is not W or M", source="--which")
    if json_out and format not in ("text", "json"):
        raise OptionError(f"--json asks for JSON and --format for {format}", source="--json", hint="give one of them")
    format = "json" if json_out else format
    kin = Kinematics.of(load_robot(robot))
    if format == "c" and not kin.wheels:
        raise KinematicsError(f"robot {kin.robot!r} has no driven wheels, so there is no W for firmware",
                              source=robot, hint="a wheel with a motor has driven: true (castors never do)")
    if format == "json":
        echo_json(report.matrix_dict(kin))
    elif format == "csv":
        echo(report.matrix_csv(kin, which))
    elif format == "c":
        echo(report.matrix_c(kin, show_m))
    else:
        echo(report.matrix_text(kin, show_m))


@app.command()
def inverse(
    robot: RobotArg,
    twist: Annotated[str, typer.Option("--twist", metavar="U,V,R", help="Body twist u,v,r in m/s, m/s, rad/s.", show_default=False)],
    json_out: JsonOpt = False,
    strict: Annotated[bool, typer.Option("--strict", help="Refuse a twist beyond the wheels' max_speed instead of "
                                                          "scaling it down.")] = False,
) -> None:
    """Print the wheel speeds (rad/s) that make a body twist; refuse a twist the robot cannot make.

    Steered wheels are turned along their contact velocity (never more than 90 degrees from
    their angle in the file: past that they reverse); their angles are printed too. A twist
    that needs a wheel beyond its max_speed is scaled down as a whole, keeping its
    direction, so the busiest wheel sits at its limit (JSON "scale" and "limited_by");
    --strict refuses it instead. A steering angle beyond max_steer is always refused.

    Example: wheelsim inverse robots/mecanum.yaml --twist 0,0.45,0
    """
    rob = load_robot(robot)
    zeta = parse_floats(twist, "--twist", 3, "numbers u,v,r")
    kin, angles = steered_kinematics(rob, zeta)
    try:
        omega = kin.inverse(zeta)
    except KinematicsError as exc:
        raise exc.where("--twist") from None
    lim = Limits.of(rob)
    names = [w.name for w in rob.wheels if w.type is WheelKind.STEERED]
    rest = rob.arrays().theta[[w.type is WheelKind.STEERED for w in rob.wheels]]
    excess = steer_excess(lim, rest, angles)
    if np.any(excess > 1e-9):
        j = int(np.argmax(excess))
        unit = rob.angle_unit
        k = 180 / np.pi if unit == "deg" else 1.0
        raise KinematicsError(
            f"robot {rob.name!r} cannot make twist ({', '.join(f'{x:g}' for x in zeta)}): wheel {names[j]!r} would "
            f"steer {float(excess[j] + lim.max_steer[j]) * k:.4g} {unit} from its rest angle, beyond its max_steer "
            f"{float(lim.max_steer[j]) * k:g} {unit}", source="--twist",
            hint="turn less sharply for the speed (a smaller r for the same u), or see the turning radius in 'wheelsim info'")
    scaled, scale, limiting = desaturate(omega, lim.max_speed)
    s = float(scale)
    if s < 1.0 and strict:
        i = int(np.argmax(np.abs(omega) / lim.max_speed))
        raise KinematicsError(
            f"twist ({', '.join(f'{x:g}' for x in zeta)}) needs wheel {kin.wheels[i]!r} at {abs(omega[i]):.6g} rad/s, "
            f"beyond its max_speed {lim.max_speed[i]:g} rad/s", source="--twist",
            hint=f"the largest twist in this direction is ({', '.join(f'{x:.6g}' for x in zeta * s)}); "
                 "without --strict it is scaled to that")
    limited = [n for n, x in zip(kin.wheels, limiting) if x]
    if json_out:  # machine output: radians, whatever the file's unit
        echo_json(report.inverse_dict(kin, zeta * s, scaled, {n: float(x) for n, x in zip(names, angles)}, s,
                                      limited, zeta))
    else:
        steer = {n: float(np.degrees(x) if rob.angle_unit == "deg" else x) for n, x in zip(names, angles)}
        echo(report.inverse_text(kin, zeta * s, scaled, steer, rob.angle_unit))
        if s < 1.0:
            echo(report.desaturation_text(lim, s, limiting) + f"; asked for u = {zeta[0]:g} m/s, v = {zeta[1]:g} m/s, "
                 f"r = {zeta[2]:g} rad/s")


@app.command()
def info(
    robot: RobotArg,
    json_out: JsonOpt = False,
    png: Annotated[str | None, typer.Option("--png", metavar="PATH", help="Also draw the layout from above to this PNG.",
                                            show_default=False)] = None,
) -> None:
    """Print the wheel table, rank, holonomy, lost and fighting directions and condition number.

    Warns on stderr about a singular or ill-conditioned layout. With --png, draws the layout:
    wheel names and order, roller directions and the direction each wheel pushes the body.

    Example: wheelsim info robots/mecanum.yaml --png mecanum-layout.png
    """
    rob = load_robot(robot)
    kin = Kinematics.of(rob)
    lim = Limits.of(rob)
    targets = {} if not png else {"png": png}
    if png and lim.speed_limited:
        from ..pictures.achievable import limits_png_path

        targets["limits PNG"] = limits_png_path(png)
    outs = OutputSet(targets, {"robot file": robot})  # checked before anything is drawn
    ext = radius = ts = None
    if lim.speed_limited:
        ts = twist_set(rob, kin)
        ext = extent(ts)
        radius = turning_radius(ts)
    if png:
        from ..pictures.plot import write_layout_png

        with outs:
            write_layout_png(rob, outs.temp("png"))
            if ts is not None and ext is not None:
                from ..pictures.achievable import write_limits_png

                write_limits_png(rob, ts, ext, outs.temp("limits PNG"), length=kin.length)
            written = outs.commit()
        wrote(list(written.values()), outs.replaced, to_stderr=json_out)
    an = analyze(kin)
    if json_out:
        doc = report.info_dict(rob, kin, an)
        if ext is not None:
            limits = report.limits_dict(ext, radius)
            doc.update({**limits, "units": {**doc["units"], **limits["units"]}})
        echo_json(doc)
    else:
        text = report.info_text(rob, kin, an)
        echo(text if ext is None else text + "\n" + report.limits_text(ext, radius))
    for text in report.unit_warnings(rob) + report.warnings(kin, an):
        warn(f"{robot}: {text}")


@app.command()
def schema() -> None:
    """Print the JSON Schema of robot files, for editors to validate and complete them.

    Example: wheelsim schema > robot.schema.json
    """
    from ..model.robot import Robot

    echo(json.dumps(Robot.model_json_schema(), indent=2))
