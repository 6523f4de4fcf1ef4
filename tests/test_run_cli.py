"""``wheelsim run`` through the installed console script, as a user runs it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.cli_helpers import ROOT, assert_clean_refusal, wheelsim
from tests.conftest import DIFFERENTIAL_TEXT, MECANUM_TEXT


@pytest.fixture()
def robots(tmp_path):
    (tmp_path / "mecanum.yaml").write_text(MECANUM_TEXT)
    (tmp_path / "differential.yaml").write_text(DIFFERENTIAL_TEXT)
    return tmp_path


def last_row(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    return dict(zip(header, map(float, lines[-1].split(",")))), len(lines) - 1


def test_mission_example_verbatim(tmp_path):
    result = wheelsim("run", str(ROOT / "robots" / "mecanum.yaml"), "--omega", "1.5,-1.5,1.5,-1.5", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "y = 4.5 m" in result.stdout and "psi = 0 deg" in result.stdout
    assert "out/mecanum.csv" in result.stdout
    row, rows = last_row(tmp_path / "out" / "mecanum.csv")
    assert rows == 101
    assert row["t"] == 10.0 and abs(row["x"]) < 1e-12 and abs(row["y"] - 4.5) < 1e-12 and abs(row["psi"]) < 1e-12


def test_seed_chapter1_ends_at_1_1_0(robots):
    result = wheelsim("run", "mecanum.yaml", "--twist", "0.1,0.1,0", "--duration", "10", "--dt", "0.1", "--json",
                      cwd=robots)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert set(data) >= {"robot", "final_time", "final_pose", "distance", "max_slip", "files"}
    assert data["robot"] == "mecanum" and data["final_time"] == 10.0
    assert np.allclose(data["final_pose"], [1.0, 1.0, 0.0], atol=1e-12)
    assert data["distance"] == pytest.approx(math.sqrt(2), abs=1e-12)
    assert data["files"] == {"csv": "out/mecanum.csv", "png": "out/mecanum.png", "gif": "out/mecanum.gif"}


def test_differential_equal_speeds_go_straight(robots):
    result = wheelsim("run", "differential.yaml", "--omega", "2,2", "--csv", "straight.csv", cwd=robots)
    assert result.returncode == 0, result.stderr
    row, _ = last_row(robots / "straight.csv")
    assert row["x"] == pytest.approx(6.0, abs=1e-12)  # u = a/2 (2 + 2) = 0.6 m/s for 10 s
    assert abs(row["y"]) < 1e-12 and abs(row["psi"]) < 1e-12
    assert result.stderr == ""  # losing v is a differential drive's design, not worth a warning


def test_singular_layout_runs_and_names_the_lost_direction(robots):
    result = wheelsim("run", str(ROOT / "robots" / "mecanum_o_square.yaml"), "--omega", "1,1,1,1", "--no-png", "--no-gif",
                      cwd=robots)
    assert result.returncode == 0, result.stderr
    assert "rank 2 < 3" in result.stderr and "yaw r" in result.stderr  # told on stderr, one line
    assert len(result.stderr.strip().splitlines()) == 1


def test_differential_refuses_sideways_twist(robots):
    result = wheelsim("run", "differential.yaml", "--twist", "0,0.2,0", cwd=robots)
    assert_clean_refusal(result, 1, "lateral v")
    assert not (robots / "out" / "differential.csv").exists()


@pytest.mark.parametrize("args", [[], ["--omega", "1,1", "--twist", "1,0,0"]])
def test_exactly_one_input(robots, args):
    assert_clean_refusal(wheelsim("run", "differential.yaml", *args, cwd=robots), 1, "exactly one of")


@pytest.mark.parametrize("args, needle", [
    (["--omega", "1,1,1"], "expected 2"),
    (["--omega", "1,1", "--dt", "0.3"], "not a whole number of steps"),
    (["--omega", "1,1", "--initial", "0,0"], "--initial"),
    (["--omega", "1,1", "--integrator", "verlet"], "exact, euler or rk4"),
])
def test_bad_options_exit_1(robots, args, needle):
    assert_clean_refusal(wheelsim("run", "differential.yaml", *args, cwd=robots), 1, needle)


def test_initial_heading_in_degrees(robots):
    result = wheelsim("run", "differential.yaml", "--omega", "1,1", "--duration", "2", "--initial", "1,2,90", "--json",
                      cwd=robots)
    data = json.loads(result.stdout)
    # u = 0.3 m/s along a heading of 90 degrees: +y
    assert np.allclose(data["final_pose"], [1.0, 2.6, math.pi / 2], atol=1e-12)


def test_schedule_file_and_its_errors(robots):
    (robots / "s.yaml").write_text("- {duration: 1, omega: [1, 1]}\n- {duration: 2, twist: [0, 0, 0.5]}\n")
    result = wheelsim("run", "differential.yaml", "--schedule", "s.yaml", "--json", cwd=robots)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["final_time"] == 3.0
    assert np.allclose(data["final_pose"], [0.3, 0.0, 1.0], atol=1e-12)
    (robots / "bad.yaml").write_text("- {duration: 1, omega: [1, 1]}\n- {duration: -1, omega: [1, 1]}\n")
    assert_clean_refusal(wheelsim("run", "differential.yaml", "--schedule", "bad.yaml", cwd=robots), 1,
                         "bad.yaml:2", "segments[1].duration")


def test_csv_is_byte_identical_across_runs(robots):
    args = ["run", "mecanum.yaml", "--omega", "1,2,3,4", "--dt", "0.05", "--integrator", "rk4"]
    assert wheelsim(*args, "--csv", "a.csv", cwd=robots).returncode == 0
    assert wheelsim(*args, "--csv", "b.csv", cwd=robots).returncode == 0
    assert (robots / "a.csv").read_bytes() == (robots / "b.csv").read_bytes()


def test_help_has_the_example_and_degrees():
    result = wheelsim("run", "--help")
    assert result.returncode == 0
    assert "wheelsim run robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5" in result.stdout
    assert "DEGREES" in result.stdout


def test_wheels_that_slip_equally_are_named_in_file_order(tmp_path) -> None:
    """omni4 with its fourth motor dead: omega = (-5, -5, 5, 0) projects on the fight direction
    (1, -1, 1, -1)/2 as 2.5, so every wheel slips by 1.25 rad/s (signs +, -, +, -). Which |slip| is
    largest is then the last bits of four sums; the warning names the first wheel in the file."""
    run = wheelsim("run", "robots/omni4.yaml", "--omega", "-5,-5,5,0", "--duration", "5", "--no-png", "--no-gif",
                   "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    assert "max slip 1.25 rad/s at wheel 'front_left'" in run.stderr, run.stderr
