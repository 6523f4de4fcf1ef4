"""Commands that bridge to the ecosystem: export (ros2_controllers parameters), import (URDF)."""

from __future__ import annotations

import os
from typing import Annotated, Optional

import typer

from ..errors import OptionError, RobotFileError, UrdfError, WheelsimError
from ..model.robotfile import load_robot
from ..model.textfile import read_text
from ..output.outputset import OutputSet
from ..output.table import write_text
from . import app
from .common import printable, warn, wrote

EXPORT_TARGETS = ("ros2",)


@app.command("export")
def export_command(
    robot: Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/mecanum_x.yaml.",
                                         show_default=False)],
    to: Annotated[str, typer.Option("--to", metavar="ros2", help="Target: ros2 (the ros2_controllers controller "
                                    "that matches the layout).", show_default=False)],
    out: Annotated[Optional[str], typer.Option("--out", "-o", metavar="FILE.yaml", help="Write here instead of to "
                                               "stdout; a folder (DIR/) gets DIR/<robot name>_ros2.yaml.",
                                               show_default=False)] = None,
) -> None:
    """Write the parameter file of the ros2_controllers controller that drives this robot.

    diff_drive_controller, mecanum_drive_controller, omni_wheel_drive_controller or a
    steering controller (bicycle, tricycle, Ackermann), chosen by the layout, with that
    controller's parameter names, joint order and units (m, rad). A layout the controller
    cannot express exactly is refused with the reason.

    Example: wheelsim export robots/mecanum_x.yaml --to ros2 --out mecanum_x_controllers.yaml
    """
    if to not in EXPORT_TARGETS:
        raise OptionError(f"unknown target {to!r}", source="--to", hint="choose one of " + ", ".join(EXPORT_TARGETS))
    from ..bridges.ros2 import export_ros2, to_yaml

    rob = load_robot(robot)
    try:
        text = to_yaml(export_ros2(rob), robot)
    except WheelsimError as exc:
        raise exc.where(robot) from None
    if out is None:
        typer.echo(text, nl=False)
        return
    # the set (which creates --out's folders) only once there is something to write: a refused
    # export leaves no empty folder behind; an --out that is the robot file itself is refused
    _commit(OutputSet({"YAML": _target(out, f"{rob.name}_ros2.yaml")}, {"robot file": robot}), "YAML", text)


@app.command("import")
def import_command(
    urdf: Annotated[str, typer.Argument(metavar="ROBOT.urdf", help="A URDF file (plain URDF; expand xacro first).",
                                        show_default=False)],
    base: Annotated[Optional[str], typer.Option("--base", metavar="LINK", help="The body's link [default: base_link, "
                                                "else the root link].", show_default=False)] = None,
    kind: Annotated[str, typer.Option("--type", metavar="fixed|roller", help="Wheel type of the wheels in --wheels "
                                      "(all wheels without --wheels).")] = "fixed",
    phi: Annotated[Optional[str], typer.Option("--phi", metavar="DEG[,DEG...]", help="Roller angle(s) in degrees for "
                                               "--type roller: one for all, or one per --wheels name.",
                                               show_default=False)] = None,
    wheels: Annotated[Optional[str], typer.Option("--wheels", metavar="NAME,NAME...", help="The wheels (joint names) "
                                                  "that --type applies to [default: all].", show_default=False)] = None,
    out: Annotated[Optional[str], typer.Option("--out", "-o", metavar="ROBOT.yaml", help="Write here instead of "
                                               "to stdout; a folder (DIR/) gets DIR/<the URDF's robot name>.yaml.",
                                               show_default=False)] = None,
) -> None:
    """Write a robot file from a URDF: its continuous wheel joints, positions, axes and radii.

    The wheels are the continuous joints hanging from the base link (through fixed joints);
    their centres and axes are taken into the base frame, their radii from the wheel links'
    cylinder or sphere collision geometry. Each wheel is `fixed` (a standard wheel) unless
    --type roller --phi gives it rollers. A comment beside each number says where it came from.
    Needs the optional URDF parser: pip install 'wheelsim[urdf]'.

    Example: wheelsim import tests/urdf/turtlebot3_burger.urdf --out burger.yaml
    """
    from ..bridges.urdf import MAX_URDF_BYTES, read_urdf, robot_yaml
    from ..model.robotfile import parse_robot
    from .common import parse_floats

    if kind not in ("fixed", "roller"):
        raise OptionError(f"unknown wheel type {kind!r}", source="--type", hint="fixed or roller")
    if kind == "fixed" and phi is not None:
        raise OptionError("--phi is for --type roller", source="--phi", hint="add --type roller")
    if kind == "roller" and phi is None:
        raise OptionError("--type roller needs the roller angle", source="--type", hint="add --phi 45 (degrees)")
    names = [n.strip() for n in wheels.split(",")] if wheels else None
    for i, name in enumerate(names or []):
        if not name:
            raise OptionError(f"name {i + 1} is empty", source="--wheels", hint="give wheel names separated by commas")
        if (names or []).index(name) < i:
            raise OptionError(f"{name!r} is named twice", source="--wheels", hint="name each wheel once")
    roller: dict[str, float] | None = None
    roller_all: float | None = None
    if kind == "roller" and phi is not None:
        angles = parse_floats(phi, "--phi", None, "roller angles in degrees")
        if names is None:
            if len(angles) != 1:
                raise OptionError(f"{len(angles)} angles for all wheels", source="--phi",
                                  hint="give one angle, or name the wheels with --wheels")
            roller_all = float(angles[0])
        else:
            if len(angles) not in (1, len(names)):
                raise OptionError(f"{len(angles)} angles for {len(names)} wheels", source="--phi",
                                  hint="one angle for all of --wheels, or one per wheel")
            roller = {n: float(angles[0] if len(angles) == 1 else angles[i]) for i, n in enumerate(names)}
    elif names is not None:
        raise OptionError("--wheels names the wheels --type roller applies to", source="--wheels",
                          hint="add --type roller --phi DEG")
    text = read_text(urdf, OptionError, "URDF", MAX_URDF_BYTES)
    try:
        result = read_urdf(text, urdf, base, roller, roller_all)
    except UrdfError as exc:  # the library names its parameters; here they are flags
        exc.field = {"base": "--base", "roller": "--wheels"}.get(exc.field or "", exc.field)
        raise
    document = robot_yaml(result, urdf)
    try:  # what is written must be a valid robot file; if not, the fault is the URDF's, not the unwritten file's
        parse_robot(document, "<imported robot>")
    except RobotFileError as exc:
        raise UrdfError(f"the robot file made from it would not load: {exc.field + ': ' if exc.field else ''}"
                        f"{exc.message}", source=urdf, hint=exc.hint) from None
    if out is None:
        typer.echo(document, nl=False)
    else:  # the set (which creates --out's folders) only now: a refused import leaves no empty folder
        _commit(OutputSet({"YAML": _target(out, f"{result.name}.yaml")}, {"URDF": urdf}), "YAML", document)
    for line in result.warnings:  # also in the file, as comments; said here so that none is missed
        warn(printable(f"{urdf}: {line}"))


def _target(out: str, name: str) -> str:
    """``--out`` as ``run --out`` takes a folder: a path ending in ``/`` (or naming an existing
    folder) is the folder the file goes into, as ``name``; anything else is the file itself."""
    if out.endswith(("/", os.sep)) or os.path.isdir(out):
        return os.path.join(out, name)
    return out


def _commit(outs: OutputSet, key: str, text: str) -> None:
    """Write ``text`` as the set's one output and put it in place (as ``run`` does its set)."""
    with outs:
        write_text(outs.temp(key), text)
        outs.commit()
    wrote(list(outs.targets.values()), outs.replaced)
