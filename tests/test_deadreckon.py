"""Dead reckoning: a run's own wheel angles give back its poses; ticks err as quantisation says."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS
from tests.test_odometry_inputs import run_main
from wheelsim.model.robotfile import load_robot
from wheelsim.odometry.deadreckon import dead_reckon
from wheelsim.odometry.logfile import read_log


def _angle_log(path: Path, run_csv: Path, robot: str, jitter: bool = False) -> np.ndarray:
    """A log of cumulative wheel angles (rad) from a run CSV's held wheel speeds; returns its poses."""
    import wheelsim

    traj = wheelsim.read_csv(run_csv)
    angles = np.vstack([np.zeros(traj.omega.shape[1]), np.cumsum(traj.omega[:-1] * np.diff(traj.t)[:, None], axis=0)])
    cols = ["t"] + [f"angle_{w}" for w in traj.wheels]
    parts = [traj.t[:, None], angles]
    if traj.steer is not None:
        cols += [f"steer_{w}" for w in traj.steer_wheels]
        parts.append(traj.steer)
    table = np.hstack(parts)
    path.write_text(",".join(cols) + "\n" + "".join(",".join(map(repr, row)) + "\n" for row in table.tolist()))
    return traj.pose


SCHEDULES = {  # speeds that change, so a row held over the wrong step would show
    "differential.yaml": "segments:\n  - {duration: 1, omega: [2, 3]}\n  - {duration: 1, omega: [3, -1]}\n"
                         "  - {duration: 2, omega: [1, 1.5]}\n",
    "mecanum_x.yaml": "segments:\n  - {duration: 2, twist: [0.3, 0.2, 0.4]}\n  - {duration: 2, twist: [0, -0.3, -0.5]}\n",
    "swerve.yaml": "segments:\n  - {duration: 1, twist: [0.2, 0.3, 0.6]}\n  - {duration: 1, twist: [0.3, -0.1, 0]}\n"
                   "  - {duration: 2, twist: [0.1, 0.3, -0.4], frame: world}\n",
}


@pytest.mark.parametrize("robot", sorted(SCHEDULES))
def test_a_runs_own_wheel_angles_give_back_its_poses(robot: str, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "drive.yaml").write_text(SCHEDULES[robot])
    drive = ["--schedule", str(tmp_path / "drive.yaml")]
    code, _, err = run_main(["run", str(ROBOTS / robot), *drive, "--duration", "4", "--dt", "0.02",
                             "--out", str(tmp_path), "--no-png", "--no-gif", "--csv", str(tmp_path / "run.csv")], capsys)
    assert code == 0, err
    truth = _angle_log(tmp_path / "log.csv", tmp_path / "run.csv", robot)
    code, out, err = run_main(["odometry", str(ROBOTS / robot), "--log", str(tmp_path / "log.csv"), "--json",
                               "--out", str(tmp_path / "o")], capsys)
    assert code == 0, err
    result = json.loads(out)
    import wheelsim

    odo = wheelsim.read_csv(result["files"]["csv"])
    assert np.max(np.abs(odo.pose - truth)) < 1e-12
    assert Path(result["files"]["png"]).stat().st_size > 1000
    # the run CSV itself is an omega_ log, and gives the same poses
    code, out, err = run_main(["odometry", str(ROBOTS / robot), "--log", str(tmp_path / "run.csv"), "--json",
                               "--no-png", "--out", str(tmp_path / "p")], capsys)
    assert code == 0, err
    assert max(abs(e) for e in json.loads(out)["final_error"]) < 1e-12


def test_uneven_time_stamps_are_integrated_exactly(tmp_path: Path) -> None:
    """A differential drive turning on one circle, sampled at random times: each row's pose is
    on the closed-form circle (R = d (wR + wL)/(wR - wL), psi = a (wR - wL) t / (2 d))."""
    a, d, wl, wr = 0.3, 0.2, 2.0, 3.0
    t = np.sort(np.concatenate([[0.0], np.random.default_rng(4).uniform(0, 5, 60)]))
    rows = np.stack([t, wl * t, wr * t], axis=1)
    (tmp_path / "log.csv").write_text("t,angle_left,angle_right\n" + "".join(
        ",".join(map(repr, r)) + "\n" for r in rows.tolist()))
    traj = dead_reckon(load_robot(ROBOTS / "differential.yaml"), read_log(tmp_path / "log.csv",
                                                                        load_robot(ROBOTS / "differential.yaml")))
    psi = a * (wr - wl) * t / (2 * d)
    radius = d * (wr + wl) / (wr - wl)
    assert np.allclose(traj.pose[:, 2], psi, atol=1e-13)
    assert np.allclose(traj.pose[:, 0], radius * np.sin(psi), atol=1e-13)
    assert np.allclose(traj.pose[:, 1], radius * (1 - np.cos(psi)), atol=1e-13)


@pytest.mark.parametrize("times, rate", [
    (np.concatenate([np.arange(101) * 0.01, 3.0 + np.arange(101) * 0.01]), 4.0),  # 100 Hz, a 2 s dropout
    (np.array([0.0, 2.0, 4.0]), 5.0),                                          # 0.5 Hz
])
def test_odometry_integrates_what_the_encoders_measured_whatever_the_motor_limits(
        times: np.ndarray, rate: float, tmp_path: Path) -> None:
    """The robot file's max_speed (6.28 rad/s) limits commands, not measurements: a straight run
    logged sparsely (a row's angle change is more than 6.28 rad) is a = 0.3 m times the angle."""
    rows = np.stack([times, rate * times, rate * times], axis=1)
    (tmp_path / "log.csv").write_text("t,angle_left,angle_right\n" + "".join(
        ",".join(map(repr, r)) + "\n" for r in rows.tolist()))
    robot = load_robot(ROBOTS / "differential.yaml")
    assert robot.wheels[0].max_speed == 6.28
    traj = dead_reckon(robot, read_log(tmp_path / "log.csv", robot))
    assert np.allclose(traj.pose[:, 0], 0.3 * rate * times, rtol=0, atol=1e-12)
    assert np.allclose(traj.pose[:, 1:], 0.0, atol=1e-12)
    assert np.allclose(traj.omega, rate, rtol=1e-12) and traj.command is None and not traj.limit_notes


def _ticks_log(path: Path, t: np.ndarray, angles: np.ndarray, tpr: int) -> None:
    ticks = np.floor(angles * tpr / (2 * math.pi))
    path.write_text("t,ticks_left,ticks_right\n" + "".join(
        f"{ti!r},{int(a)},{int(b)}\n" for ti, (a, b) in zip(t.tolist(), ticks.tolist())))


def test_quantised_ticks_err_by_the_quantisation(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Driving straight, both wheels read the same floor(phi / q) q, so the odometry stays on
    the line and is short by exactly a (phi - q floor(phi / q)) at every row; spinning in place
    (where the two readings round differently, so the odometry also wanders), the heading errs
    by a (e_R - e_L) / (2 d) with e the readings' quantisation errors."""
    a, d, tpr = 0.3, 0.2, 1000
    q = 2 * math.pi / tpr
    robot = load_robot(ROBOTS / "differential.yaml")
    t = np.linspace(0.0, 3.0, 301)
    phi = 2.345 * t
    _ticks_log(tmp_path / "straight.csv", t, np.stack([phi, phi], axis=1), tpr)
    code, out, err = run_main(["odometry", str(ROBOTS / "differential.yaml"), "--log", str(tmp_path / "straight.csv"),
                               "--ticks-per-rev", str(tpr), "--json", "--no-png", "--out", str(tmp_path)], capsys)
    assert code == 0, err
    import wheelsim

    odo = wheelsim.read_csv(json.loads(out)["files"]["csv"])
    read = q * np.floor(phi / q)
    assert np.allclose(odo.pose[:, 0] - a * phi, a * (read - phi), atol=1e-12)
    assert np.all(np.abs(odo.pose[:, 1:]) < 1e-12)
    assert np.all(odo.pose[1:, 0] - a * phi[1:] <= 0) and np.max(a * phi - odo.pose[:, 0]) > 0.5 * a * q

    spin = np.stack([-phi, phi], axis=1)
    _ticks_log(tmp_path / "spin.csv", t, spin, tpr)
    traj = dead_reckon(robot, read_log(tmp_path / "spin.csv", robot), tpr)
    e = q * np.floor(spin / q) - spin
    assert np.allclose(traj.pose[:, 2] - a * phi / d, a * (e[:, 1] - e[:, 0]) / (2 * d), atol=1e-12)


def test_the_error_against_a_wrapped_truth_heading_is_taken_on_the_circle(tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """A run's CSV whose psi is wrapped to (-pi, pi] (as motion capture gives it): its own wheel
    speeds dead-reckon its poses, so the final error is 0, not a whole number of turns."""
    code, _, err = run_main(["run", str(ROBOTS / "differential.yaml"), "--omega", "1,2", "--duration", "20",
                             "--out", str(tmp_path), "--no-png", "--no-gif", "--csv", str(tmp_path / "run.csv")], capsys)
    assert code == 0, err
    lines = (tmp_path / "run.csv").read_text().splitlines()
    c = lines[0].split(",").index("psi")
    rows = [line.split(",") for line in lines[1:]]
    assert float(rows[-1][c]) > 2 * math.pi  # r = a (2 - 1) / b = 0.75 rad/s for 20 s: 15 rad
    for cells in rows:
        cells[c] = repr(math.remainder(float(cells[c]), 2 * math.pi))
    (tmp_path / "wrapped.csv").write_text(lines[0] + "\n" + "".join(",".join(r) + "\n" for r in rows))
    code, out, err = run_main(["odometry", str(ROBOTS / "differential.yaml"), "--log", str(tmp_path / "wrapped.csv"),
                               "--json", "--no-png", "--out", str(tmp_path / "o")], capsys)
    assert code == 0, err
    assert max(abs(e) for e in json.loads(out)["final_error"]) < 1e-9
