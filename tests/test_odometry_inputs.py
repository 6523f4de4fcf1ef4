"""Error files and encoder logs: what they mean, and clean one-line refusals of bad ones.

A clean refusal (as in tests/test_bad_inputs.py): exit 1, one ``wheelsim: error:`` line on
stderr naming the file, the field and the line, no traceback, nothing on stdout, no output.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS, ROOT, run_main
from wheelsim.errors import ErrorFileError, LogFileError
from wheelsim.model.robotfile import load_robot
from wheelsim.odometry.errorfile import load_errors, parse_errors
from wheelsim.odometry.logfile import read_log


def assert_refused(code: int, out: str, err: str, *needles: str) -> None:
    assert code == 1, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("wheelsim: error: "), err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert out == ""


# --------------------------------------------------------------------------------------
# the error file


def test_error_file_means_what_design_says() -> None:
    """`all` reaches every wheel, a name overrides it per parameter, a number is a sigma,
    angles are in the robot's unit (degrees here) and come out in radians."""
    robot = load_robot(ROBOTS / "differential.yaml")
    tol = parse_errors("seed: 3\nwheels:\n  all: {a: 0.0002, dy: 0.001}\n"
                       "  left: {a: {bias: 0.0005, sigma: 0.0001}, theta: 2}\n"
                       "encoders: {ticks_per_rev: 1000, noise: 0.5}\nslip: {k: 1.0e-4}\n").resolve(robot)
    a, theta, dx, dy = 0, 1, 2, 3
    assert tol.bias[a].tolist() == [0.0005, 0.0]
    assert tol.sigma[a].tolist() == [0.0001, 0.0002]
    assert tol.sigma[dy].tolist() == [0.001, 0.001]
    assert tol.sigma[theta, 0] == pytest.approx(2 * math.pi / 180)
    assert tol.sigma[dx].tolist() == [0.0, 0.0]
    assert tol.tick == pytest.approx(2 * math.pi / 1000) and tol.noise == 0.5 and tol.k == 1e-4


BAD_ERRORS = [
    ("sed: 1\n", ["errors.yaml:1", "sed", "did you mean 'seed'"]),
    ("wheels:\n  all: {radius: 0.1}\n", ["errors.yaml:2", "wheels.all.radius", "did you mean 'a'"]),
    ("wheels:\n  left:\n    a: {bias: 0, sigmaa: 1}\n", ["errors.yaml:3", "wheels.left.a.sigmaa", "'sigma'"]),
    ("wheels:\n  lft: {a: 0.1}\n", ["errors.yaml:2", "wheels.lft", "no wheel 'lft'", "did you mean 'left'"]),
    ("wheels:\n  left: {a: -0.001}\n", ["errors.yaml:2", "wheels.left.a.sigma", "at least 0", "bias"]),
    ("wheels:\n  left: {a: fast}\n", ["errors.yaml:2", "wheels.left.a", "bias", "sigma"]),
    ("encoders: {noise: 1}\n", ["errors.yaml:1", "encoders.noise", "ticks_per_rev"]),
    ("encoders: {ticks_per_rev: 0}\n", ["errors.yaml:1", "encoders.ticks_per_rev", "greater than 0"]),
    ("encoders: {ticks_per_rev: 10.5}\n", ["encoders.ticks_per_rev", "whole number"]),
    ("slip: {k: .nan}\n", ["errors.yaml:1", "slip.k", "finite"]),
    ("- 1\n- 2\n", ["errors.yaml:1", "mapping"]),
    ("wheels: {left: {a: 0.1}\n", ["errors.yaml", "YAML syntax"]),
]


@pytest.mark.parametrize("text,needles", BAD_ERRORS, ids=[t.split(":")[0].strip() + str(i) for i, (t, _) in
                                                           enumerate(BAD_ERRORS)])
def test_bad_error_file_is_one_line(text: str, needles: list[str], tmp_path: Path) -> None:
    path = tmp_path / "errors.yaml"
    path.write_text(text)
    with pytest.raises(ErrorFileError) as exc:
        load_errors(path).resolve(load_robot(ROBOTS / "differential.yaml"))
    line = str(exc.value)
    assert "\n" not in line and line.startswith(str(path))
    for needle in needles:
        assert needle in line, (needle, line)


HINTS = [
    # (text, in the line, not in the line): hints about lengths only for lengths
    ("slip: {k: 1e10}\n", ["slip.k", "at most", "m^2/m"], ["lengths"]),
    ("encoders: {ticks_per_rev: 1e12}\n", ["encoders.ticks_per_rev", "1e+12 ticks per revolution is too large",
                                          "2147483648"], ["whole number, got", "lengths"]),
    ("encoders: {ticks_per_rev: 1000000000000}\n", ["encoders.ticks_per_rev", "at most 2147483648"], ["lengths"]),
    ("encoders: {ticks_per_rev: 8, noise: 1e9}\n", ["encoders.noise", "ticks"], ["lengths"]),
    ("wheels:\n  all: {theta: 1e9}\n", ["wheels.all.theta.sigma", "angle_unit"], ["lengths"]),
    ("wheels:\n  all: {dy: {bias: -1e9}}\n", ["wheels.all.dy.bias", "lengths are in metres"], []),
]


@pytest.mark.parametrize("text,present,absent", HINTS, ids=[str(i) for i in range(len(HINTS))])
def test_error_file_hints_fit_the_field(text: str, present: list[str], absent: list[str], tmp_path: Path) -> None:
    path = tmp_path / "errors.yaml"
    path.write_text(text)
    with pytest.raises(ErrorFileError) as exc:
        load_errors(path)
    line = str(exc.value)
    for needle in present:
        assert needle in line, (needle, line)
    for needle in absent:
        assert needle not in line, (needle, line)


def test_phi_of_a_wheel_without_rollers_is_refused() -> None:
    robot = load_robot(ROBOTS / "swerve.yaml")
    with pytest.raises(ErrorFileError, match="no rollers") as exc:
        parse_errors("wheels:\n  front_left: {phi: 1}\n", "e.yaml").resolve(robot)
    assert exc.value.line == 2 and exc.value.field == "wheels.front_left.phi"
    tol = parse_errors("wheels:\n  all: {phi: 1, a: 0.001}\n", "e.yaml").resolve(robot)  # `all` skips them
    assert not tol.sigma[4].any() and tol.sigma[0].all()


# --------------------------------------------------------------------------------------
# encoder logs


def _write(path: Path, header: str, rows: list[list[float]]) -> Path:
    path.write_text(header + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in rows))
    return path


BAD_LOGS = [
    ("t,angle_left,angle_right", [[0, 0, 0], [0.2, 1, 1], [0.1, 2, 2]], [],
     ["log.csv:4", "t", "time does not increase"]),
    ("t,angle_left,angle_right", [[0, 0, 0], [0.1, 1, 1], [0.1, 2, 2]], [],
     ["log.csv:4", "time does not increase (t = 0.1 after 0.1)"]),
    ("t,angle_left,angle_right", [[0, 0, 0], [1, 1e308, 1e308], [2, -1e308, -1e308]], [],
     ["log.csv:4", "angle_left", "more than a float can hold"]),
    ("t,angle_left", [[0, 0], [0.1, 1]], [], ["log.csv:1", "angle_right"]),
    ("t,angle_left,omega_right", [[0, 0, 0], [0.1, 1, 1]], [], ["log.csv:1", "mixed"]),
    ("t,angle_left,angle_rihgt", [[0, 0, 0], [0.1, 1, 1]], [], ["log.csv:1", "angle_rihgt", "angle_right"]),
    ("angle_left,angle_right", [[0, 0], [1, 1]], [], ["log.csv:1", "'t'"]),
    ("t,ticks_left,ticks_right", [[0, 65530, 100], [0.1, 3, 200]], ["--ticks-per-rev", "1000"],
     ["log.csv:3", "ticks_left", "16-bit", "--counter-bits 16"]),
    ("t,ticks_left,ticks_right", [[0, 4294967290, 100], [0.1, 3, 200]], ["--ticks-per-rev", "1000"],
     ["log.csv:3", "ticks_left", "32-bit", "--counter-bits 32"]),
    ("t,ticks_left,ticks_right", [[0, 70000, 100], [0.1, 70001, 200]],
     ["--ticks-per-rev", "1000", "--counter-bits", "16"], ["log.csv:2", "ticks_left", "16-bit"]),
    ("t,ticks_left,ticks_right", [[0, 1.5, 100], [0.1, 3, 200]], ["--ticks-per-rev", "1000"],
     ["log.csv:2", "tick count 1.5 is not a whole number"]),
    ("t,ticks_left,ticks_right", [[0, 1, 100], [0.1, 3, 200]], [], ["--ticks-per-rev"]),
    ("t,angle_left,angle_right", [[0, 0, 0]], [], ["at least two rows"]),
    # options for ticks given with a log of angles or speeds would be ignored
    ("t,angle_left,angle_right", [[0, 0, 0], [0.1, 1, 1]], ["--ticks-per-rev", "4096"],
     ["--ticks-per-rev", "angle_ columns", "ignored"]),
    ("t,omega_left,omega_right", [[0, 0, 0], [0.1, 1, 1]], ["--counter-bits", "16"],
     ["--counter-bits", "omega_ columns", "ignored"]),
    ("t,x,y,psi,angle_left,angle_right", [[0, 0, 0, 0, 0, 0], [0.1, 0, 2e4, 0, 1, 1]], [],
     ["log.csv:3", "y", "y = 20000.0 m is beyond the 10000 m"]),
]


@pytest.mark.parametrize("header,rows,extra,needles", BAD_LOGS, ids=[str(i) for i in range(len(BAD_LOGS))])
def test_bad_log_is_one_line(header: str, rows: list[list[float]], extra: list[str], needles: list[str],
                             tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = _write(tmp_path / "log.csv", header, rows)
    code, out, err = run_main(["odometry", str(ROBOTS / "differential.yaml"), "--log", str(log), *extra,
                               "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, *needles)
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_nanosecond_times_are_said_to_be_too_fine_for_float64(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    """ROS stamps in nanoseconds: 1700000000000000000 and ...001 are one float64 (its spacing
    there is 2^(60-52) = 256); the message says so and asks for seconds. The same time
    written twice ("0.1", "0.10") is still just a time that does not increase."""
    log = tmp_path / "log.csv"
    log.write_text("t,angle_left,angle_right\n1700000000000000000,0,0\n1700000000000000001,1,1\n")
    code, out, err = run_main(["odometry", str(ROBOTS / "differential.yaml"), "--log", str(log), "--no-png",
                               "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, f"{log}:3", "t", "1700000000000000000 and 1700000000000000001",
                   "float64", f"{2.0 ** (60 - 52)!r} apart", "seconds")
    log.write_text("t,angle_left,angle_right\n0,0,0\n0.1,1,1\n0.10,2,2\n")
    with pytest.raises(LogFileError, match=r"time does not increase \(t = 0.1 after 0.1\)"):
        read_log(log, load_robot(ROBOTS / "differential.yaml"))


def test_ticks_options_with_angles_are_refused_in_the_apis_words(tmp_path: Path) -> None:
    robot = load_robot(ROBOTS / "differential.yaml")
    path = _write(tmp_path / "log.csv", "t,angle_left,angle_right", [[0, 0, 0], [0.1, 1, 1]])
    with pytest.raises(LogFileError) as exc:
        read_log(path, robot, counter_bits=32)
    assert exc.value.source == "counter_bits"
    with pytest.raises(LogFileError) as exc:
        read_log(path, robot).increments(4096)
    assert exc.value.source == "ticks_per_rev"
    assert read_log(path, robot).increments().tolist() == [[1.0, 1.0]]


def test_overflowing_increments_are_refused_without_a_numpy_warning(tmp_path: Path) -> None:
    import warnings

    log = read_log(_write(tmp_path / "log.csv", "t,angle_left,angle_right", [[0, 0, 0], [1, 1e308, -1e308],
                                                                           [2, -1e308, 1e308]]),
                   load_robot(ROBOTS / "differential.yaml"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(LogFileError, match="more than a float can hold"):
            log.increments()


def test_log_refusals_name_a_bad_cell(tmp_path: Path) -> None:
    (tmp_path / "log.csv").write_text("t,angle_left,angle_right\n0,0,0\n0.1,x,1\n")
    with pytest.raises(LogFileError) as exc:
        read_log(tmp_path / "log.csv", load_robot(ROBOTS / "differential.yaml"))
    assert (exc.value.line, exc.value.field) == (3, "angle_left")


def test_counters_unwrap_both_ways(tmp_path: Path) -> None:
    """A 16-bit counter climbing through 65535 -> 0 and a signed one falling through -32768 ->
    32767 read as the continuous counts they are (hand-unwrapped values)."""
    rows = [[0, 65534, -32767], [0.1, 65535, -32768], [0.2, 0, 32767], [0.3, 2, 32766]]
    log = read_log(_write(tmp_path / "log.csv", "t,ticks_left,ticks_right", rows),
                   load_robot(ROBOTS / "differential.yaml"), counter_bits=16)
    assert log.values[:, 0].tolist() == [65534, 65535, 65536, 65538]
    assert log.values[:, 1].tolist() == [-32767, -32768, -32769, -32770]
    assert np.allclose(log.increments(65536)[:, 0], np.array([1, 1, 2]) * 2 * math.pi / 65536)


def test_perturb_draws_the_file_plus_bias_plus_spread() -> None:
    """wheelsim.perturb: the sample mean and sd of each parameter within 4 standard errors of
    file + bias and sigma; angles converted from the file's degrees; same seed, same robots."""
    import wheelsim

    robot = load_robot(ROBOTS / "mecanum_x.yaml")
    errors = parse_errors("seed: 5\nwheels:\n  all: {dx: 0.002, phi: 1.5}\n  rear_left: {a: {bias: 0.001, sigma: 0.0004}}\n")
    runs = 20_000
    batch = wheelsim.perturb(robot, errors, runs=runs)
    assert len(batch) == runs and batch.a.shape == (runs, 4)
    i = robot.wheel_names.index("rear_left")
    assert abs(batch.a[:, i].mean() - 0.0485) < 4 * 0.0004 / math.sqrt(runs)
    assert batch.a[:, i].std() == pytest.approx(0.0004, rel=4 * math.sqrt(0.5 / runs))
    assert np.all(batch.a[:, [0, 1, 3]] == 0.0475)
    assert batch.dx[:, 0].std() == pytest.approx(0.002, rel=4 * math.sqrt(0.5 / runs))
    assert batch.phi[:, 0].std() == pytest.approx(math.radians(1.5), rel=4 * math.sqrt(0.5 / runs))
    assert abs(batch.phi[:, 0].mean() - math.radians(-45)) < 4 * math.radians(1.5) / math.sqrt(runs)
    again = wheelsim.perturb(robot, errors, runs=1500)
    assert np.array_equal(again.dx, batch.dx[:1500])
    assert not np.array_equal(wheelsim.perturb(robot, errors, runs=1500, seed=6).dx, again.dx)
    assert batch[3].wheels[i].a == batch.a[3, i]


@pytest.mark.parametrize("errors,robot", [("differential_radius.yaml", "differential.yaml"),
                                          ("mecanum_x.yaml", "mecanum_x.yaml")])
def test_shipped_error_files_fit_their_robots(errors: str, robot: str) -> None:
    model = load_errors(ROBOTS.parent / "errors" / errors)
    tol = model.resolve(load_robot(ROBOTS / robot))
    assert tol.bias.any() or tol.sigma.any()


def test_a_directory_given_as_a_log_or_error_file_is_named_in_good_english(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "d"
    folder.mkdir()
    code, out, err = run_main(["odometry", str(ROBOTS / "differential.yaml"), "--log", str(folder)], capsys)
    assert_refused(code, out, err, "is a directory, not an encoder log")
    code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors", str(folder), "--omega", "1,1",
                               "--runs", "5"], capsys)
    assert_refused(code, out, err, "is a directory, not an error file")


def test_a_bad_seed_is_said_as_the_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors",
                               str(ROOT / "errors" / "differential_radius.yaml"), "--omega", "1,1", "--runs", "5",
                               "--seed", "-5", "--out", str(tmp_path)], capsys)
    assert_refused(code, out, err, "--seed: -5 is outside")


def test_a_path_with_a_nul_character_is_refused_by_every_reader() -> None:
    import wheelsim
    from wheelsim.errors import PathFileError, ScheduleError, TrajectoryFileError
    from wheelsim.follow.path import load_path
    from wheelsim.simulation.schedule_files import load_schedule

    robot = load_robot(ROBOTS / "differential.yaml")
    for read, error in ((lambda p: read_log(p, robot), LogFileError), (load_path, PathFileError),
                        (load_schedule, ScheduleError), (wheelsim.read_csv, TrajectoryFileError)):
        with pytest.raises(error, match="NUL"):
            read("bad\0name.csv")
