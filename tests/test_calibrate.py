"""calibrate recovers the known parameters of a perturbed robot from its own run CSV with
noise added to the poses, within two standard errors; it refuses what a log cannot separate."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim.model.robotfile import load_robot, robot_text

CASES = {
    # robot file: (true changes {wheel: {param: value}}, --fit, schedule)
    "differential.yaml": ({"left": {"a": 0.3015, "dy": 0.204}}, "a,dy",
                          "segments:\n  - {duration: 4, twist: [0.5, 0, 0]}\n  - {duration: 3, twist: [0, 0, 0.5236]}\n"
                          "  - {duration: 4, twist: [0.5, 0, 0]}\n  - {duration: 3, twist: [0.3, 0, -0.5]}\n"),
    "mecanum_x.yaml": ({"front_left": {"a": 0.048}, "rear_right": {"a": 0.0472}}, "a",
                       "segments:\n  - {duration: 3, twist: [0.3, 0, 0]}\n  - {duration: 3, twist: [0, 0.3, 0.4]}\n"
                       "  - {duration: 3, twist: [-0.2, 0.1, -0.6]}\n"),
    # all four radii of a square swerve cannot be fitted (see the refusal test): three can
    "swerve.yaml": ({"front_right": {"a": 0.0506}, "rear_left": {"a": 0.0497}}, "a.front_left,a.front_right,a.rear_left",
                    "segments:\n  - {duration: 3, twist: [0.4, 0, 0]}\n  - {duration: 3, twist: [0, 0.3, 0.5]}\n"
                    "  - {duration: 3, twist: [0.3, -0.2, 0], frame: world}\n"),
}
SD_POSITION = 0.001  # m, the mocap's noise; heading noise SD_POSITION / L (L the robot's characteristic length)


def _true_robot(tmp: Path, robot: str, changes: dict[str, dict[str, float]]) -> Path:
    nominal = load_robot(ROBOTS / robot)
    data = nominal.model_dump(mode="json", exclude_none=True)
    for wheel in data["wheels"]:
        wheel.update(changes.get(wheel["name"], {}))
    from wheelsim.model.robot import Robot

    path = tmp / "true.yaml"
    path.write_text(robot_text(Robot.model_validate(data)))
    return path


def _noisy_log(run_csv: Path, out: Path, length: float, seed: int) -> None:
    lines = run_csv.read_text().splitlines()
    data = np.array([[float(c) for c in line.split(",")] for line in lines[1:]])
    rng = np.random.default_rng(seed)
    data[:, 1:3] += rng.normal(0.0, SD_POSITION, (len(data), 2))
    data[:, 3] += rng.normal(0.0, SD_POSITION / length, len(data))
    out.write_text(lines[0] + "\n" + "".join(",".join(map(repr, row)) + "\n" for row in data.tolist()))


@pytest.mark.parametrize("robot", sorted(CASES))
def test_recovers_known_parameters(robot: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    changes, fit, schedule = CASES[robot]
    true = _true_robot(tmp_path, robot, changes)
    (tmp_path / "drive.yaml").write_text(schedule)
    code, _, err = run_main(["run", str(true), "--schedule", str(tmp_path / "drive.yaml"), "--dt", "0.02",
                             "--out", str(tmp_path), "--no-png", "--no-gif", "--csv", str(tmp_path / "run.csv")], capsys)
    assert code == 0, err
    from wheelsim import Kinematics

    _noisy_log(tmp_path / "run.csv", tmp_path / "log.csv", Kinematics.of(load_robot(ROBOTS / robot)).length, 7)
    code, out, err = run_main(["calibrate", str(ROBOTS / robot), "--log", str(tmp_path / "log.csv"), "--fit", fit,
                               "--json", "--write", str(tmp_path / "calibrated.yaml")], capsys)
    assert code == 0, err
    result = json.loads(out)
    truth = load_robot(true)
    expected = [getattr(truth.wheels[truth.wheel_names.index(name.split(".")[1])], name.split(".")[0])
                for name in result["fit"]]
    estimate, stderr = np.array(result["estimate"]), np.array(result["stderr"])
    assert np.all(np.abs(estimate - expected) < 2 * stderr), (estimate - expected) / stderr
    assert np.all(stderr < 0.002 * np.abs(expected))  # the fit is informative, not vacuously wide
    assert result["residual_after"]["position"] < 1.6 * SD_POSITION < result["residual_before"]["position"]
    calibrated = load_robot(tmp_path / "calibrated.yaml")
    assert [w.name for w in calibrated.wheels] == list(truth.wheel_names)


def test_refuses_what_the_log_cannot_separate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Driving straight on equal radii, a differential drive's path does not depend on its
    wheels' dy at all (u = a omega, r = 0 whatever the track): refused, naming them."""
    (tmp_path / "drive.yaml").write_text("segments:\n  - {duration: 4, omega: [2, 2]}\n")
    code, _, err = run_main(["run", str(ROBOTS / "differential.yaml"), "--schedule", str(tmp_path / "drive.yaml"),
                             "--dt", "0.05", "--out", str(tmp_path), "--no-png", "--no-gif",
                             "--csv", str(tmp_path / "run.csv")], capsys)
    assert code == 0, err
    args = ["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(tmp_path / "run.csv")]
    code, out, err = run_main(args + ["--fit", "dy"], capsys)
    assert_refused(code, out, err, "--fit", "dy.left", "dy.right")
    # a square swerve's radii changed by (+e, -e, -e, +e) (front_left, front_right, rear_left,
    # rear_right) change no twist at all: with v_i = (u - r dy_i, v + r dx_i) the least-squares
    # twist's changes mean(e_i v_i) and sum(e_i (dx_i v_iy - dy_i v_ix)) vanish for that pattern
    (tmp_path / "s.yaml").write_text("segments:\n  - {duration: 2, twist: [0.3, 0, 0.5]}\n"
                                     "  - {duration: 2, twist: [0, 0.3, -0.4]}\n")
    # ideal modules: robots/swerve.yaml's max_accel and max_steer_rate make its modules lag the
    # twist for a step at each change, and the skid that lag causes would tell the radii apart
    ideal = tmp_path / "swerve.yaml"
    ideal.write_text(re.sub(r", max_speed: [^,}]+|, max_accel: [^,}]+|, max_steer_rate: [^,}]+", "",
                            (ROBOTS / "swerve.yaml").read_text()))
    code, _, err = run_main(["run", str(ideal), "--schedule", str(tmp_path / "s.yaml"),
                             "--dt", "0.05", "--out", str(tmp_path), "--no-png", "--no-gif",
                             "--csv", str(tmp_path / "s.csv")], capsys)
    assert code == 0, err
    code, out, err = run_main(["calibrate", str(ideal), "--log", str(tmp_path / "s.csv"),
                               "--fit", "a"], capsys)
    assert_refused(code, out, err, "--fit", "cannot separate", "a.front_left", "a.front_right", "a.rear_left",
                   "a.rear_right")


def test_calibrate_needs_ground_truth(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "log.csv").write_text("t,angle_left,angle_right\n0,0,0\n0.1,1,1\n")
    code, out, err = run_main(["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(tmp_path / "log.csv")],
                              capsys)
    assert_refused(code, out, err, "log.csv:1", "x,y,psi")
