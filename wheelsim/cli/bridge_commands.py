"""Commands that bridge to the ecosystem: export (ros2_controllers parameters), import (URDF)."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from ..errors import OptionError, WheelsimError
from ..model.robotfile import load_robot
from ..output.atomic import atomic_file, check_target
from . import app
from .common import echo

EXPORT_TARGETS = ("ros2",)


@app.command("export")
def export_command(
    robot: Annotated[str, typer.Argument(metavar="ROBOT.yaml", help="Robot file (YAML), e.g. robots/mecanum_x.yaml.",
                                         show_default=False)],
    to: Annotated[str, typer.Option("--to", metavar="ros2", help="Target: ros2 (the ros2_controllers controller "
                                    "that matches the layout).", show_default=False)],
    out: Annotated[Optional[str], typer.Option("--out", "-o", metavar="FILE.yaml",
                                               help="Write here instead of to stdout.", show_default=False)] = None,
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
    if out:
        check_target(out)
    from ..bridges.ros2 import export_ros2, to_yaml

    rob = load_robot(robot)
    try:
        text = to_yaml(export_ros2(rob), robot)
    except WheelsimError as exc:
        raise exc.where(robot) from None
    if out is None:
        typer.echo(text, nl=False)
        return
    with atomic_file(out) as f:
        f.write(text)
    echo(f"wrote: {out}")
