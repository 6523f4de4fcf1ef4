"""Motor limits in runs (DESIGN.md section 13): wheel speeds clip, twists desaturate, wheels slew.

Expected motions are derived by hand from the limited wheel speeds (closed-form arcs and
sums), independent of the code under test.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import wheelsim
from tests.cli_helpers import wheelsim as cli
from wheelsim.model.robotfile import parse_robot
from wheelsim.output.csvfile import read_csv

A, D = 0.1, 0.2  # wheel radius, half track (m)


def diff(max_speed: float = 5.0, max_accel: float | None = None) -> wheelsim.Robot:
    accel = "" if max_accel is None else f", max_accel: {max_accel}"
    return parse_robot(f"""\
name: diff
wheels:
  - {{name: left,  type: fixed, a: {A}, dx: 0, dy: {D},  max_speed: {max_speed}{accel}}}
  - {{name: right, type: fixed, a: {A}, dx: 0, dy: {-D}, max_speed: {max_speed}{accel}}}
""", "<diff>")


def arc_end(u: float, r: float, T: float) -> np.ndarray:
    """End pose of the constant twist (u, 0, r) for T seconds from the origin (closed form)."""
    if r == 0:
        return np.array([u * T, 0.0, 0.0])
    return np.array([u / r * math.sin(r * T), u / r * (1 - math.cos(r * T)), r * T])


def test_omega_beyond_max_speed_clips_wheel_by_wheel() -> None:
    traj = wheelsim.simulate(diff(5.0), omega=[8.0, 2.0], duration=2.0, dt=0.1)
    assert traj.omega[:, 0].tolist() == [5.0] * 21 and traj.omega[:, 1].tolist() == [2.0] * 21
    assert traj.command is not None and traj.command[0].tolist() == [8.0, 2.0]
    # the motion of the clipped speeds: u = a (wL + wR)/2, r = a (wR - wL)/(2 d)
    u, r = A * (5 + 2) / 2, A * (2 - 5) / (2 * D)
    assert np.allclose(traj.pose[-1], arc_end(u, r, 2.0), atol=1e-12)
    assert len(traj.t) == 21  # no time step lost
    assert any("clipped wheel by wheel" in note and "'left' asked up to 8" in note for note in traj.limit_notes)


def test_twist_beyond_max_speed_is_desaturated_as_a_whole() -> None:
    # u = 1 m/s needs 10 rad/s on both wheels with r = 0; limit 5 -> half the twist; with r = 2.5
    # the right wheel needs (1 + 0.2 * 2.5)/0.1 = 15 rad/s: scale 1/3, direction kept
    traj = wheelsim.simulate(diff(5.0), twist=[1.0, 0.0, 2.5], duration=1.0, dt=0.1)
    assert np.allclose(traj.twist[0], [1 / 3, 0.0, 2.5 / 3], atol=1e-15)
    assert np.allclose(traj.pose[-1], arc_end(1 / 3, 2.5 / 3, 1.0), atol=1e-12)
    assert np.max(np.abs(traj.omega)) == pytest.approx(5.0)
    assert traj.command is not None and traj.command[0] == pytest.approx([(1 - 0.5) / A, (1 + 0.5) / A])


def test_max_accel_ramps_from_rest_in_closed_form() -> None:
    # 10 rad/s^2 at dt 0.1: 1, 2, 2, ... rad/s; distance a * dt * (1 + 2 (N - 1))
    traj = wheelsim.simulate(diff(5.0, 10.0), omega=[2.0, 2.0], duration=1.0, dt=0.1)
    assert traj.omega[:4, 0].tolist() == [1.0, 2.0, 2.0, 2.0]
    assert traj.pose[-1, 0] == pytest.approx(A * 0.1 * (1 + 2 * 9), abs=1e-12)
    assert traj.pose[-1, 1] == pytest.approx(0.0, abs=1e-15)
    # a schedule whose segments change speed: each ramp closed-form, then held
    sched = wheelsim.simulate(diff(5.0, 10.0), omega=np.array([[3.0, 3.0]] * 5 + [[0.0, 0.0]] * 5), dt=0.1)
    assert sched.omega[:-1, 0] == pytest.approx([1, 2, 3, 3, 3, 2, 1, 0, 0, 0], abs=1e-12)


def test_mixed_schedule_desaturates_twist_segments_and_clips_omega_segments(tmp_path: Path) -> None:
    file = tmp_path / "mixed.yaml"
    file.write_text("segments:\n  - {duration: 1.0, twist: [1.0, 0.0, 0.0]}\n  - {duration: 1.0, omega: [7.0, 3.0]}\n")
    traj = wheelsim.simulate(diff(5.0), schedule=str(file), dt=0.1)
    assert traj.omega[:10].tolist() == [[5.0, 5.0]] * 10          # twist (1, 0, 0) scaled to 0.5 m/s
    assert traj.omega[10:20].tolist() == [[5.0, 3.0]] * 10        # (7, 3) clipped to (5, 3)
    u1, (u2, r2) = 0.5, (A * 4.0, A * (3 - 5) / (2 * D))
    first = arc_end(u1, 0.0, 1.0)
    second = arc_end(u2, r2, 1.0)
    end = first + np.array([second[0], second[1], second[2]])  # first leg straight along x, psi 0
    assert np.allclose(traj.pose[-1], end, atol=1e-12)


def test_runs_within_the_limits_are_unchanged() -> None:
    robot = wheelsim.load_robot(Path(__file__).resolve().parent.parent / "robots" / "mecanum.yaml")
    traj = wheelsim.simulate(robot, omega=[1.5, -1.5, 1.5, -1.5], duration=10.0, dt=0.1)
    assert traj.command is None and traj.limit_notes == ()
    assert traj.pose[-1] == pytest.approx([0.0, 4.5, 0.0], abs=1e-12)


def test_cli_run_warns_and_writes_cmd_columns(tmp_path: Path) -> None:
    robot = tmp_path / "diff.yaml"
    robot.write_text(f"name: diff\nwheels:\n  - {{name: left, type: fixed, a: {A}, dx: 0, dy: {D}, max_speed: 5}}\n"
                     f"  - {{name: right, type: fixed, a: {A}, dx: 0, dy: {-D}, max_speed: 5}}\n")
    csv = tmp_path / "run.csv"
    result = cli("run", str(robot), "--omega", "8,2", "--duration", "1", "--no-png", "--no-gif", "--csv", str(csv))
    assert result.returncode == 0, result.stderr
    assert "motor limits: wheel speeds beyond max_speed were clipped" in result.stderr
    header = csv.read_text().splitlines()[0].split(",")
    assert header[7:11] == ["omega_left", "omega_right", "cmd_left", "cmd_right"]
    back = read_csv(csv, robot="diff")
    assert back.command is not None and back.command[0].tolist() == [8.0, 2.0] and back.omega[0].tolist() == [5.0, 2.0]
