"""Issue 10's defects that end in a warning or an escaped text rather than a refusal."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS
from tests.test_bad_inputs import run_main

MECANUM = str(ROBOTS / "mecanum.yaml")


def test_info_escapes_control_characters_of_a_description(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = tmp_path / "r.yaml"
    text = (ROBOTS / "mecanum.yaml").read_text()
    text = "\n".join(line for line in text.splitlines() if not line.startswith("description:"))
    robot.write_text('description: "red \\e[31m bell \\a flip \\u202e end"\n' + text + "\n")
    code, out, err = run_main(["info", str(robot)], capsys)
    assert code == 0, err
    assert "\x1b" not in out and "\x07" not in out and "\u202e" not in out
    assert "red \\x1b[31m bell \\x07 flip \\u202e end" in out.splitlines()[0]


def test_rpm_given_as_rad_per_s_warns(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["run", MECANUM, "--duration", "1", "--out", str(tmp_path), "--no-png", "--no-gif"]
    code, _, err = run_main(args + ["--omega", "3000,-3000,3000,-3000"], capsys)
    assert code == 0, err
    assert "wheelsim: warning: --omega: wheel 'front_left' turns at 3000 rad/s" in err
    assert "3000 rpm, that is 314.2 rad/s" in err
    code, _, err = run_main(args + ["--omega", "30,-30,30,-30"], capsys)
    assert code == 0 and "rpm" not in err, err


def test_a_fast_twist_gets_no_rpm_hint(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A twist is m/s and rad/s: a wheel speed it asks for is no sign of rpm. Scaled down by the
    limits it is said once, by them; on a robot without limits the twist's units are recalled."""
    args = ["run", "--duration", "1", "--out", str(tmp_path), "--no-png", "--no-gif", "--twist", "100,0,0"]
    code, _, err = run_main(args[:1] + [MECANUM] + args[1:], capsys)
    assert code == 0 and "rpm" not in err and "scaled down" in err, err
    free = tmp_path / "free.yaml"
    free.write_text("name: free\nwheels:\n  - {name: l, a: 0.1, dx: 0, dy: 0.2}\n  - {name: r, a: 0.1, dx: 0, dy: -0.2}\n")
    code, _, err = run_main(args[:1] + [str(free)] + args[1:], capsys)
    assert code == 0 and "rpm" not in err, err
    assert "--twist: wheel 'l' turns at 1000 rad/s for it: a twist is u, v in m/s and r in rad/s" in err, err


def test_fps_above_the_row_rate_warns(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "run.csv"
    code, _, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "2", "--dt", "0.1",
                             "--csv", str(csv), "--no-png", "--gif", str(tmp_path / "run.gif"), "--fps", "25"], capsys)
    assert code == 0, err
    assert "--fps 25 is more than the run's 10 rows per second" in err
    code, _, err = run_main(["animate", str(csv), "--robot", MECANUM, "--fps", "25", "--size", "160x160"], capsys)
    assert code == 0 and "--fps 25 is more than the run's 10 rows per second" in err, err
    code, _, err = run_main(["animate", str(csv), "--robot", MECANUM, "--fps", "5", "--size", "160x160"], capsys)
    assert code == 0 and "more than the run's" not in err, err


def test_animate_help_example_does_something(capsys: pytest.CaptureFixture[str]) -> None:
    """The example in animate --help asks for fewer frames per second than a default run has rows."""
    code, out, _ = run_main(["animate", "--help"], capsys)
    example = " ".join(out.split("Example:")[1].split())
    fps = float(example.split("--fps")[1].split()[0])
    assert fps <= 10, "a default run (dt 0.1) has 10 rows per second"
