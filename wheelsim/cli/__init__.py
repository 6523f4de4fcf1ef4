"""The command line: the only place that reads argv, prints, or sets the exit code.

Commands are thin: parse options, call the library, print. Every user error is a
WheelsimError, caught once here and printed as one line on stderr with exit code 1;
typer/click usage errors exit 2.
"""

from __future__ import annotations

import signal
import sys
from typing import Annotated, Any

import typer
import typer.main
from typer.core import TyperArgument

from ..errors import WheelsimError
from .common import in_cli_words


class _Argument(TyperArgument):
    """A positional argument shown by what it takes: ``ROBOT.yaml``, not typer's ``{ROBOT}`` and ``<str>``."""

    def _usage_display_name(self) -> str:
        name = self.display_name_raw if self.required else f"[{self.display_name_raw}]"
        return name + ("..." if self.nargs != 1 else "")

    def display_type(self, ctx: Any) -> str:
        return "" if self.metavar else super().display_type(ctx)


setattr(typer.main, "TyperArgument", _Argument)  # noqa: B010  (typer builds every argument through this name; mypy sees no such export)

app = typer.Typer(
    name="wheelsim",
    help="Kinematics of wheeled mobile robots: wheel Jacobians, exact pose integration, CSV, PNG and GIF.",
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        print(f"wheelsim {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No 'wrote:' lines, notes or progress; results, "
                                        "warnings and errors still print.")] = False,
) -> None:
    """Kinematics of wheeled mobile robots: wheel Jacobians, exact pose integration, CSV, PNG and GIF.

    Every command takes -h/--help, with an example.
    """
    common.QUIET[0] = quiet

from . import common  # noqa: E402

COMMANDS: dict[str, str] = {
    "matrix": "robot_commands", "inverse": "robot_commands", "info": "robot_commands", "schema": "robot_commands",
    "run": "run_command", "follow": "follow_command", "plot": "picture_commands", "animate": "picture_commands",
    "odometry": "odometry_commands", "drift": "odometry_commands", "umbmark": "odometry_commands",
    "calibrate": "odometry_commands", "export": "bridge_commands", "import": "bridge_commands",
}
"""Each command's module, in the order ``--help`` lists them (tests/test_cli_native.py checks it
against what the modules register)."""


def register(argv: list[str]) -> None:
    """Import the module of the command ``argv`` names, or all of them (help, completion, a typo).

    A command's module brings the library it calls (limits, pictures, odometry, bridges):
    importing only the one asked for keeps ``wheelsim matrix`` near the cost of its
    dependencies' imports, instead of everything's.
    """
    import importlib
    import os

    words = [a for a in argv if not a.startswith("-")]  # the global options take no values
    completing = any(k.startswith("_WHEELSIM_COMPLETE") for k in os.environ)
    if words and words[0] in COMMANDS and not completing:
        importlib.import_module(f"{__name__}.{COMMANDS[words[0]]}")
        return
    for module in dict.fromkeys(COMMANDS.values()):
        importlib.import_module(f"{__name__}.{module}")
    order = list(COMMANDS)

    def rank(command: Any) -> int:
        name = command.name or getattr(command.callback, "__name__", "")
        return order.index(name) if name in order else len(order)

    app.registered_commands.sort(key=rank)


INTERRUPTS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Signals that stop a command cleanly: temporary files removed, a line on stderr, exit 128 + signal."""


class Interrupted(BaseException):
    """Raised by the signal handler. Not a KeyboardInterrupt, so typer/click do not turn it
    into their own exit, and not an Exception, so no ``except Exception`` swallows it."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


_STOPPING: list[int] = []
"""The signal being reported, or 0 once the command's outcome is decided (empty while it runs)."""


def _interrupted(signum: int, frame: object) -> None:
    # Unwinding removes every temporary file (atomic_file, OutputSet); main() then says so.
    if _STOPPING:
        # a second signal while the first unwinds (or after the outcome is settled): raising
        # again would abandon the clean-up half-way and end in a traceback; the first is reported
        return
    _STOPPING.append(signum)
    raise Interrupted(signum)


def _say(text: str) -> None:
    try:  # after SIGHUP the terminal may be gone
        print(text, file=sys.stderr)
    except OSError:
        pass


def _written() -> list[str]:
    """What this command put in place: every output set's committed paths, once each in order."""
    outputset = sys.modules.get("wheelsim.output.outputset")  # not loaded: no set was committed
    committed: list[str] = outputset.COMMITTED if outputset is not None else []
    return list(dict.fromkeys(committed))


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``wheelsim`` script and ``python -m wheelsim``.

    A WheelsimError is printed as one line, exit 1; usage errors are typer's (exit 2);
    SIGINT, SIGTERM and SIGHUP say on stderr what was and was not written and exit
    128 + the signal's number (130, 143, 129). A signal that comes while another is being
    reported, or after the outcome is settled, is ignored: one message, the first one's
    exit code. With ``argv`` None (this process is the command) the three signals are
    blocked once the outcome is settled, because the interpreter's shutdown puts their
    default actions back and one arriving then would kill the process, its exit code lost.
    """
    _STOPPING.clear()
    for sig in INTERRUPTS:
        signal.signal(sig, _interrupted)
    outputset = sys.modules.get("wheelsim.output.outputset")
    if outputset is not None:  # an earlier command in this process (a test, a caller of main)
        outputset.COMMITTED.clear()
    common.QUIET[0] = False
    code: str | int | None = 0
    try:
        try:
            register(sys.argv[1:] if argv is None else argv)
            app(args=argv, prog_name="wheelsim")
        except SystemExit as exc:  # how click ends every command, successful or not
            code = exc.code
        except WheelsimError as exc:
            print(f"wheelsim: error: {in_cli_words(exc)}", file=sys.stderr)
            code = 1
        _settled(argv)
    except (Interrupted, KeyboardInterrupt) as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else signal.SIGINT  # a KeyboardInterrupt of our own
        _settled(argv)
        name = signal.Signals(signum).name
        written = _written()
        if written:
            _say(f"wheelsim: interrupted ({name}) after writing {', '.join(written)}")
        else:
            _say(f"wheelsim: interrupted ({name}); nothing was written, the previous files are unchanged")
        code = 128 + signum
    sys.exit(code)


def _settled(argv: list[str] | None) -> None:
    """The outcome is decided: later signals are ignored (or, in the command's own process, blocked)."""
    if not _STOPPING:
        _STOPPING.append(0)
    if argv is None:
        signal.pthread_sigmask(signal.SIG_BLOCK, INTERRUPTS)
