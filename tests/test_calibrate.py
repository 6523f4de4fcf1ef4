"""calibrate recovers the known parameters of a perturbed robot from its own run CSV with
noise added to the poses, within two standard errors; it refuses what a log cannot separate."""

from __future__ import annotations

import dataclasses
import json
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS, ROOT
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim.errors import LogFileError
from wheelsim.model.robotfile import load_robot, robot_text
from wheelsim.odometry.calibrate import calibrate
from wheelsim.odometry.logfile import read_log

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


# --------------------------------------------------------------------------------------
# logs that cannot be fitted, and fits that did not work: refused, never "+- inf" and a file


def _square_log(tmp: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    """A mocap log: a run of the robot as built (left radius 0.3015 m) driven by wheel speeds,
    so the nominal robot's odometry of it is the nominal robot's run of the same speeds."""
    (tmp / "drive.yaml").write_text(DRIVE)
    code, _, err = run_main(["run", str(ROOT / "examples" / "differential_as_built.yaml"), "--schedule",
                             str(tmp / "drive.yaml"), "--dt", "0.05", "--out", str(tmp), "--no-png", "--no-gif",
                             "--csv", str(tmp / "mocap.csv")], capsys)
    assert code == 0, err
    return tmp / "mocap.csv"


DRIVE = "segments:\n  - {duration: 2, omega: [2, 2]}\n  - {duration: 1, omega: [-1, 1]}\n  - {duration: 2, omega: [2, 1.5]}\n"


def _with_cell(log: Path, out: Path, row: int, column: str, value: str | None = None, scale: float = 1.0) -> Path:
    lines = log.read_text().splitlines()
    c = lines[0].split(",").index(column)
    for k in range(1, len(lines)):
        cells = lines[k].split(",")
        if value is not None and k == row:
            cells[c] = value
        elif value is None:
            cells[c] = repr(float(cells[c]) * scale)
        lines[k] = ",".join(cells)
    out.write_text("\n".join(lines) + "\n")
    return out


def test_an_absurd_truth_value_is_refused_at_its_line_and_nothing_is_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """One x of 1e300 m (the probe's log): refused at its line, naming x, no scipy warning
    (warnings are errors here), no calibrated file; positions at the 1e4 m scale bound pass."""
    log = _with_cell(_square_log(tmp_path, capsys), tmp_path / "bad.csv", 50, "x", "1e300")
    args = ["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(log), "--fit", "a",
            "--write", str(tmp_path / "cal.yaml")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, out, err = run_main(args, capsys)
    assert_refused(code, out, err, f"{log}:51", "x", "1e+300", "10000 m")  # data row 50 is line 51
    assert not (tmp_path / "cal.yaml").exists()
    for column, value, ok in (("y", "-2e4", False), ("psi", "2e6", False), ("y", "-9999", True)):
        log = _with_cell(tmp_path / "mocap.csv", tmp_path / "edge.csv", 5, column, value)
        if ok:
            assert read_log(log, load_robot(ROBOTS / "differential.yaml")).truth is not None
        else:
            with pytest.raises(LogFileError) as exc:
                read_log(log, load_robot(ROBOTS / "differential.yaml"))
            assert (exc.value.line, exc.value.field) == (6, column)


def test_a_fit_whose_residuals_overflow_is_refused_in_the_apis_words(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """A log built in Python (no reader to bound it) with a truth of 1e300 m: the sum of squares
    overflows, so the fit is refused (LogFileError naming the log), with no RuntimeWarning."""
    robot = load_robot(ROBOTS / "differential.yaml")
    log = read_log(_square_log(tmp_path, capsys), robot)
    assert log.truth is not None
    truth = log.truth.copy()
    truth[50, 0] = 1e300
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(LogFileError) as exc:
            calibrate(robot, dataclasses.replace(log, truth=truth), "a")
    assert exc.value.source == log.source and "not finite" in exc.value.message


def test_a_fit_that_did_not_converge_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """scipy's solver stopping without converging (forced here: it is told to stop after one
    evaluation) is refused, and --write writes no file."""
    import scipy.optimize

    real = scipy.optimize.least_squares
    monkeypatch.setattr(scipy.optimize, "least_squares", lambda *a, **k: real(*a, **{**k, "max_nfev": 1}))
    log = _square_log(tmp_path, capsys)
    code, out, err = run_main(["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(log), "--fit", "a",
                               "--write", str(tmp_path / "cal.yaml")], capsys)
    assert_refused(code, out, err, str(log), "did not converge")
    assert not (tmp_path / "cal.yaml").exists()


def test_a_fit_that_makes_the_position_residual_larger_is_warned(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """psi logged in degrees (the probe's log): the fit trades position for heading. The RMS
    position residual before the fit is that of the nominal robot's own run of the same wheel
    speeds against the as-built one's (computed here from the two runs, not by calibrate), and
    the warning says it grew from that; a log in radians gets no warning."""
    log = _square_log(tmp_path, capsys)
    (tmp_path / "n").mkdir()
    code, _, err = run_main(["run", str(ROBOTS / "differential.yaml"), "--schedule", str(tmp_path / "drive.yaml"),
                             "--dt", "0.05", "--out", str(tmp_path / "n"), "--no-png", "--no-gif",
                             "--csv", str(tmp_path / "n" / "nominal.csv")], capsys)
    assert code == 0, err

    def xy(path: Path) -> np.ndarray:
        lines = path.read_text().splitlines()
        h = lines[0].split(",")
        rows = np.array([[float(c) for c in line.split(",")] for line in lines[1:]])
        return rows[:, [h.index("x"), h.index("y")]]

    before = math.sqrt(float(np.mean(np.sum((xy(tmp_path / "n" / "nominal.csv") - xy(log)) ** 2, axis=1))))
    code, out, err = run_main(["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(log), "--fit", "a"], capsys)
    assert code == 0 and "warning" not in err, err
    assert f"before {before * 1000:.4g} mm" in out
    degrees = _with_cell(log, tmp_path / "deg.csv", 0, "psi", scale=math.degrees(1.0))
    code, out, err = run_main(["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(degrees), "--fit", "a"],
                              capsys)
    assert code == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"wheelsim: warning: {degrees}: "), err
    assert "position residual larger" in lines[0] and f"position {before * 1000:.4g} ->" in lines[0]
    assert "psi in rad" in lines[0]


def test_phi_on_a_robot_without_roller_wheels_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "log.csv").write_text("t,angle_rear_left,angle_rear_right,steer_front_left,steer_front_right,x,y,psi\n"
                                      "0,0,0,0,0,0,0,0\n0.1,1,1,0,0,0.05,0,0\n")
    for fit, needles in (("phi", ["--fit", "'car' has no roller wheels", "phi"]),
                         ("a,phi.rear_left", ["--fit", "'rear_left' is a fixed wheel", "no rollers"])):
        code, out, err = run_main(["calibrate", str(ROBOTS / "car.yaml"), "--log", str(tmp_path / "log.csv"),
                                   "--fit", fit], capsys)
        assert_refused(code, out, err, *needles)


def test_a_log_whose_heading_wraps_at_pi_calibrates_as_the_unwrapped_one(tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Most motion capture reports psi in (-pi, pi]. Round the 4 m square the heading passes pi,
    and a wrapped log differs from the odometry by whole turns, which are no error: the same fit."""
    code, _, err = run_main(["run", str(ROOT / "examples" / "differential_as_built.yaml"), "--schedule",
                             str(ROOT / "schedules" / "differential_square.yaml"), "--dt", "0.05", "--out",
                             str(tmp_path), "--no-png", "--no-gif", "--csv", str(tmp_path / "mocap.csv")], capsys)
    assert code == 0, err
    lines = (tmp_path / "mocap.csv").read_text().splitlines()
    c = lines[0].split(",").index("psi")
    psi = np.array([float(line.split(",")[c]) for line in lines[1:]])
    assert psi.max() > 1.5 * math.pi  # the square does turn past pi
    wrapped = [lines[0]]
    for line in lines[1:]:
        cells = line.split(",")
        cells[c] = repr(math.remainder(float(cells[c]), 2 * math.pi))
        wrapped.append(",".join(cells))
    (tmp_path / "wrapped.csv").write_text("\n".join(wrapped) + "\n")
    results = []
    for log in ("mocap.csv", "wrapped.csv"):
        code, out, err = run_main(["calibrate", str(ROBOTS / "differential.yaml"), "--log", str(tmp_path / log),
                                   "--fit", "a,dy", "--json"], capsys)
        assert code == 0, err
        results.append(json.loads(out))
    assert np.allclose(results[0]["estimate"], [0.3015, 0.3, 0.2, -0.2], atol=1e-9)
    assert np.allclose(results[1]["estimate"], results[0]["estimate"], atol=1e-9)
    assert results[1]["residual_after"]["heading"] < 1e-9
