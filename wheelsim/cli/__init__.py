"""The command line: the only place that reads argv, prints, or sets the exit code.

Commands are thin: parse options, call the library, print. Every user error is a
WheelsimError, caught once here and printed as one line on stderr with exit code 1;
typer/click usage errors exit 2.
"""

from __future__ import annotations

import signal
import sys

import typer

from ..errors import WheelsimError
from .common import in_cli_words

app = typer.Typer(
    name="wheelsim",
    help="Kinematics of wheeled mobile robots: wheel Jacobians, exact pose integration, CSV, PNG and GIF.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

from . import (
    bridge_commands,  # noqa: E402,F401  (export, import)
    follow_command,  # noqa: E402,F401  (registers follow)
    odometry_commands,  # noqa: E402,F401  (odometry, drift, umbmark, calibrate)
    picture_commands,  # noqa: E402,F401
    robot_commands,  # noqa: E402,F401  (registers matrix, inverse, info, schema)
    run_command,  # noqa: E402,F401
)


def _interrupted(signum: int, frame: object) -> None:
    # Ctrl-C and SIGTERM unwind as KeyboardInterrupt, so atomic writers remove their
    # temporary files; typer then exits 130.
    print(f"wheelsim: interrupted ({signal.Signals(signum).name}); no output file was left half-written",
          file=sys.stderr)
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``wheelsim`` script and ``python -m wheelsim``.

    A WheelsimError is printed as one line, exit 1; usage errors are typer's (exit 2);
    Ctrl-C and SIGTERM say so on stderr and exit 130.
    """
    signal.signal(signal.SIGINT, _interrupted)
    signal.signal(signal.SIGTERM, _interrupted)
    try:
        app(args=argv, prog_name="wheelsim")
    except WheelsimError as exc:
        print(f"wheelsim: error: {in_cli_words(exc)}", file=sys.stderr)
        sys.exit(1)
