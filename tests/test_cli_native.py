"""A command line that feels native: --version, -h, completion, wrote: lines, --quiet, NO_COLOR,
help metavars, and robot files and schedules told apart."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import wheelsim
from tests.cli_helpers import ROBOTS
from tests.cli_helpers import wheelsim as run_cli

ROOT = Path(__file__).resolve().parent.parent
ANSI = re.compile(r"\x1b\[[0-9;]*m")


class Done:
    def __init__(self, returncode: int, stdout: str, stderr: str) -> None:
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def main(*args: str) -> Done:
    """``wheelsim ARGS`` in-process (no interpreter start-up per call); the script itself is run below."""
    import io
    from contextlib import redirect_stderr, redirect_stdout

    from wheelsim.cli import main as cli_main

    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    out, err, code = io.StringIO(), io.StringIO(), 0
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        with redirect_stdout(out), redirect_stderr(err):
            cli_main(list(args))
    except SystemExit as exc:
        code = int(exc.code or 0)
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return Done(code, out.getvalue(), err.getvalue())


def test_version_and_short_help() -> None:
    v = main("--version")
    assert v.returncode == 0 and v.stdout == f"wheelsim {wheelsim.__version__}\n"
    for args in (["-h"], ["run", "-h"], ["export", "-h"]):
        short, long = main(*args), main(*args[:-1], "--help")
        assert short.returncode == 0 and short.stdout == long.stdout and "Usage: wheelsim" in short.stdout


def test_completion_is_typers() -> None:
    top = run_cli("--help").stdout
    assert "--install-completion" in top and "--show-completion" in top
    env = {**os.environ, "_WHEELSIM_COMPLETE": "complete_bash", "COMP_WORDS": "wheelsim ex", "COMP_CWORD": "1"}
    done = subprocess.run([str(Path(sys.executable).parent / "wheelsim")], capture_output=True, text=True, env=env)
    assert "export" in done.stdout.split(), done.stdout


def test_help_says_what_arguments_take() -> None:
    for command, metavar in [("run", "ROBOT.yaml"), ("info", "ROBOT.yaml"), ("plot", "RUN.csv"),
                             ("import", "ROBOT.urdf"), ("follow", "ROBOT.yaml"), ("drift", "ROBOT.yaml")]:
        text = main(command, "--help").stdout
        assert f"Usage: wheelsim {command} [OPTIONS] {metavar}" in text, text[:200]
        assert "<str>" not in text and "{" not in text.split("\n")[0], text[:300]
        assert re.search(rf"^  {re.escape(metavar)}\s+\S", text, re.M), text


def test_no_colour_codes_even_when_forced() -> None:
    env = {**os.environ, "NO_COLOR": "1", "FORCE_COLOR": "1", "TERM": "xterm-256color"}
    for args in (["--help"], ["run", "--help"], ["info", str(ROBOTS / "mecanum.yaml")]):
        done = subprocess.run([str(Path(sys.executable).parent / "wheelsim"), *args], capture_output=True,
                              text=True, env=env)
        assert done.returncode == 0 and not ANSI.search(done.stdout + done.stderr), (args, done.stdout[:200])


def test_wrote_lines_say_what_was_replaced_and_quiet_drops_them(tmp_path: Path) -> None:
    args = [str(ROBOTS / "differential.yaml"), "--omega", "1,1", "--duration", "0.2", "--out", str(tmp_path),
            "--no-gif"]
    first = main("run", *args)
    csv, png = tmp_path / "differential.csv", tmp_path / "differential.png"
    assert first.returncode == 0, first.stderr
    assert f"wrote: {csv}\nwrote: {png}\n" in first.stdout and "replaced" not in first.stdout
    again = main("run", *args)
    assert f"wrote: {csv} (replaced the previous file)\n" in again.stdout
    as_json = main("run", *args, "--json")
    assert as_json.stdout.lstrip().startswith("{") and f"wrote: {csv} (replaced the previous file)" in as_json.stderr
    quiet = main("--quiet", "run", *args)
    assert quiet.returncode == 0 and "wrote:" not in quiet.stdout + quiet.stderr and "final pose" in quiet.stdout
    plot = main("plot", str(csv), "--robot", str(ROBOTS / "differential.yaml"), "--png", str(tmp_path / "p.png"))
    assert plot.stdout == f"wrote: {tmp_path / 'p.png'}\n"
    exported = main("export", str(ROBOTS / "car.yaml"), "--to", "ros2", "--out", str(tmp_path / "p.png"))
    assert exported.stdout == f"wrote: {tmp_path / 'p.png'} (replaced the previous file)\n"


def test_a_schedule_where_a_robot_belongs_and_the_reverse() -> None:
    swapped = main("run", str(ROOT / "schedules" / "mecanum_square.yaml"), "--omega", "1,1,1,1")
    assert swapped.returncode == 1 and "this looks like a schedule" in swapped.stderr and "--schedule" in swapped.stderr
    reverse = main("run", str(ROBOTS / "mecanum.yaml"), "--schedule", str(ROBOTS / "mecanum.yaml"))
    assert reverse.returncode == 1 and "this looks like a robot file" in reverse.stderr
    table = main("info", str(ROOT / "schedules" / "differential_ramp.csv"))
    assert table.returncode == 1 and "this looks like a CSV" in table.stderr
    for done in (swapped, reverse, table):
        assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr


def test_each_command_loads_only_its_module_and_the_table_matches_what_registers() -> None:
    """``wheelsim matrix`` imports the robot commands, not run's, follow's, the pictures' or
    odometry's modules; and COMMANDS names, in help order, every command the modules register
    (a command missing from it would still run, but import everything first)."""
    probe = ("import sys; from wheelsim.cli import main\n"
             "try:\n    main(['matrix', sys.argv[1]])\nexcept SystemExit:\n    pass\n"
             "print(sorted(m for m in sys.modules if m.startswith('wheelsim.cli.')))")
    out = subprocess.run([sys.executable, "-c", probe, str(ROBOTS / "mecanum.yaml")], capture_output=True,
                         text=True, check=True, cwd=ROOT).stdout.splitlines()[-1]
    loaded = set(eval(out))  # a printed list of module names
    assert "wheelsim.cli.robot_commands" in loaded
    assert not loaded & {f"wheelsim.cli.{m}" for m in ("run_command", "follow_command", "picture_commands",
                                                        "odometry_commands", "bridge_commands")}
    from wheelsim.cli import COMMANDS, app, register

    register([])
    registered = [(c.name or c.callback.__name__, c.callback.__module__.rsplit(".", 1)[-1])
                  for c in app.registered_commands if c.callback is not None]
    assert registered == list(COMMANDS.items())
    listed = re.findall(r"^  (\w+) ", main("--help").stdout.split("Commands:")[1], flags=re.M)
    assert listed == list(COMMANDS)
