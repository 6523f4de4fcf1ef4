"""Commands that redraw a run from its CSV: ``plot`` (PNG) and ``animate`` (GIF).

The picture modules (and with them matplotlib and Pillow) are imported inside the command
functions, so other commands never pay for them. :func:`gif_progress` and
:func:`announce_gif` are shared with ``run``: a progress bar on stderr while a GIF renders
(only when stderr is a terminal) and one stderr line when a run was subsampled.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from ..errors import OptionError, OutputError
from ..output.outputset import OutputSet
from . import app, progress
from .common import _ASSIGNMENT, FLAGS, note, warn, wrote

if TYPE_CHECKING:  # pragma: no cover
    from ..model.robot import Robot
    from ..pictures.animate import GifInfo
    from ..simulation.trajectory import Trajectory

CsvArg = Annotated[str, typer.Argument(metavar="RUN.csv", help="A run's CSV, as written by 'wheelsim run'.", show_default=False)]
RobotOpt = Annotated[str, typer.Option("--robot", "-r", metavar="ROBOT",
                                       help="The robot file the run was made with, e.g. robots/mecanum.yaml.",
                                       show_default=False)]


def parse_size(text: str, option: str) -> tuple[int, int]:
    """``"480x480"`` or ``"480,480"`` -> (width, height) in pixels."""
    parts = text.lower().replace(",", "x").split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        return int(parts[0]), int(parts[1])
    except ValueError:
        raise OptionError(f"{text!r} is not WIDTHxHEIGHT in pixels", source=option, hint="e.g. 480x480") from None


def default_path(csv: str, ext: str) -> str:
    """The CSV's path with its extension swapped: out/mecanum.csv -> out/mecanum.gif."""
    root, _ = os.path.splitext(csv)
    return root + ext


def gif_progress(label: str = "GIF") -> Optional[Callable[[int, int], None]]:
    """A write_gif progress callback drawing a bar on stderr, or None when stderr is not a terminal."""
    return progress.bar(label, "frames")


def fps_warning(fps: float | None, traj: Trajectory) -> None:
    """Warn when --fps asks for more frames per second than the run has rows: the GIF
    cannot show a frame between two rows, so the extra frame rate would be ignored."""
    if fps is None or traj.steps < 1 or traj.duration <= 0:
        return
    rate = traj.steps / traj.duration
    if fps > rate * (1 + 1e-9):
        warn(f"--fps {fps:g} is more than the run's {rate:.4g} rows per second; the GIF has at most one frame "
             f"per row, so it plays at {rate:.4g} frames per second (a smaller --dt gives more rows)")


def announce_gif(info: GifInfo) -> None:
    """One stderr line when the GIF has fewer frames than the run has rows, or plays faster than asked (and why)."""
    if info.noteworthy:  # the library names its parameters (max_frames=500); here they are flags
        note(_ASSIGNMENT.sub(lambda m: f"{FLAGS[m.group(1)]} {m.group(2)}", info.describe()))


def _load(csv: str, robot: str) -> tuple[Trajectory, Robot]:
    """The run of a CSV and the robot file it was made with, refused unless their wheels agree
    and a picture can show the run (an error naming the CSV)."""
    from ..model.robotfile import load_robot
    from ..output.csvfile import read_csv
    from ..pictures.plot import check_drawable

    bot = load_robot(robot)
    traj = read_csv(csv, robot=bot)
    try:
        check_drawable(traj)
    except OutputError as exc:  # says what in the run cannot be drawn; the CSV is where it is
        raise exc.where(csv) from None
    return traj, bot


@app.command("plot")
def plot_command(
    csv: CsvArg,
    robot: RobotOpt,
    png: Annotated[Optional[str], typer.Option("--png", metavar="PATH",
                                               help="Where to write the PNG [default: the CSV's name, .png].")] = None,
    size: Annotated[str, typer.Option("--size", metavar="WxH", help="PNG size in pixels.")] = "1280x640",
    html: Annotated[Optional[str], typer.Option("--html", metavar="PATH", help="Also write a self-contained HTML "
                                                "page that plays the run.", show_default=False)] = None,
) -> None:
    """Draw a run's PNG from its CSV: path and footprints, wheel speeds and twist against time.

    Example: wheelsim plot out/mecanum.csv --robot robots/mecanum.yaml --html out/mecanum.html
    """
    from ..pictures.plot import check_extension, check_size, write_png

    path = png or default_path(csv, ".png")
    dims = parse_size(size, "--size")
    check_size(dims, "--size")
    outs = OutputSet({"png": path} | ({"html": html} if html is not None else {}), {"CSV": csv, "robot file": robot})
    check_extension(path, ".png", "--png")  # after the OutputSet: overwriting an input is said first
    if html is not None and not html.lower().endswith(".htm"):
        check_extension(html, ".html", "--html")
    traj, bot = _load(csv, robot)
    with outs:
        with progress.phase("PNG"):
            write_png(traj, bot, outs.temp("png"), size=dims)
        if html is not None:
            from ..pictures.html import write_html

            with progress.phase("HTML"):
                write_html(traj, bot, outs.temp("html"))
        written = outs.commit()
    wrote(list(written.values()), outs.replaced)


@app.command("animate")
def animate_command(
    csv: CsvArg,
    robot: RobotOpt,
    gif: Annotated[Optional[str], typer.Option("--gif", metavar="PATH",
                                               help="Where to write the GIF [default: the CSV's name, .gif].")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", help="Frames per simulated second [default: one frame per "
                                                 "CSV row, at most 50]. Plays in real time either way.")] = None,
    max_frames: Annotated[int, typer.Option("--max-frames", help="At most this many frames; longer runs are subsampled "
                                            "evenly in time (stderr says so).")] = 500,
    size: Annotated[str, typer.Option("--size", metavar="WxH", help="GIF size in pixels.")] = "480x480",
    speed: Annotated[Optional[float], typer.Option("--speed", metavar="X", help="Play X times faster than real time "
                                                   "(the clock shows simulated time) [default: 1, or faster for runs "
                                                   "over 60 s, saying so].", show_default=False)] = None,
) -> None:
    """Animate a run from its CSV: body and wheels to scale, rollers, spin, trail and clock.

    Frame delays add up to the run's duration (real time). A progress bar shows on stderr
    when it is a terminal.

    Example: wheelsim animate out/mecanum.csv --robot robots/mecanum.yaml --fps 5
    """
    from ..pictures.animate import check_frame_options, write_gif
    from ..pictures.plot import check_extension, check_size

    path = gif or default_path(csv, ".gif")
    dims = parse_size(size, "--size")
    check_size(dims, "--size")
    check_frame_options(fps, max_frames, speed)
    outs = OutputSet({"gif": path}, {"CSV": csv, "robot file": robot})
    check_extension(path, ".gif", "--gif")  # after the OutputSet: overwriting an input is said first
    traj, bot = _load(csv, robot)
    fps_warning(fps, traj)
    with outs:
        info = write_gif(traj, bot, outs.temp("gif"), fps=fps, max_frames=max_frames, size=dims,
                         progress=gif_progress(), speed=speed)
        outs.commit()
    announce_gif(info)
    wrote([path], outs.replaced)
