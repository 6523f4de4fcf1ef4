"""Drift studies against Siegwart's closed form, their prediction, and their reproducibility.

Siegwart & Nourbakhsh, Introduction to Autonomous Mobile Robots (2004), sec. 5.2.4, eq. 5.8:
for a differential drive with k_r = k_l = k, track b, driving straight a distance s, to first
order sigma_x^2 = k s / 2, sigma_y^2 = 2 k s^3 / (3 b^2), sigma_psi^2 = 2 k s / b^2
(each wheel's travel has variance k s; x is their mean, psi their difference over b, y the
integral of s' psi(s')). See docs/provenance.md.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.cli_helpers import ROBOTS
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim import simulate
from wheelsim.model.robotfile import load_robot, parse_robot
from wheelsim.odometry.drift import Study, blocks_of, combine, run_blocks, sub_batch
from wheelsim.odometry.errorfile import parse_errors
from wheelsim.odometry.normals import Normals
from wheelsim.odometry.perturb import ENCODERS, SLIP, generator, perturb
from wheelsim.odometry.propagate import predicted_covariance

TRACK, RADIUS = 0.5, 0.1
DIFF = parse_robot(f"name: d\nwheels:\n  - {{name: left, a: {RADIUS}, dx: 0, dy: {TRACK / 2}}}\n"
                   f"  - {{name: right, a: {RADIUS}, dx: 0, dy: {-TRACK / 2}}}\n")


def _straight(k: float, s: float, steps: int) -> tuple[Study, np.ndarray]:
    tol = parse_errors(f"slip: {{k: {k}}}\n").resolve(DIFF)
    dphi = np.full((steps, 2), s / RADIUS / steps)
    closed = np.array([k * s / 2, 2 * k * s**3 / (3 * TRACK**2), 2 * k * s / TRACK**2])
    return Study(DIFF, tol, 11, dphi, 0.01), closed


def test_straight_run_matches_siegwart() -> None:
    """20,000 runs: each variance within 4 of its sampling standard errors (sqrt(2 / (B - 1))
    relative, for a normal error) of the closed form; the prediction equal to it. k is small
    so that second-order effects (x shortened by cos psi) stay far below the sampling error."""
    study, closed = _straight(1e-5, 2.0, 100)
    runs = 20_000
    mc = np.diag(combine(run_blocks(study, blocks_of(runs))).cov[-1])
    assert np.all(np.abs(mc / closed - 1) < 4 * math.sqrt(2 / (runs - 1))), mc / closed
    predicted = np.diag(predicted_covariance(DIFF, study.tol, study.dphi)[0][-1])
    # a sum over N steps: y's sum_k (s - s_k)^2 ds is s^3 / 3 (1 - 1 / (4 N^2)) at mid-steps
    assert predicted == pytest.approx(closed, rel=1e-4)


def test_prediction_matches_monte_carlo_for_any_layout() -> None:
    """The X mecanum strafing and turning, with slip, encoder ticks and noise and spreads of
    every parameter: the first-order covariance within sampling error of 4,000 runs."""
    robot = load_robot(ROBOTS / "mecanum_x.yaml")
    tol = parse_errors("slip: {k: 1.0e-5}\nencoders: {ticks_per_rev: 2048, noise: 0.5}\n"
                       "wheels:\n  all: {a: 0.0001, dx: 0.001, dy: 0.001, phi: 0.2}\n  front_left: {theta: 0.3}\n"
                       ).resolve(robot)
    from wheelsim import Kinematics

    dphi = np.tile(Kinematics.of(robot).inverse(np.array([0.1, 0.3, 0.2])) * 0.05, (120, 1))
    runs = 4000
    mc = combine(run_blocks(Study(robot, tol, 5, dphi, 0.05), blocks_of(runs))).cov
    predicted = predicted_covariance(robot, tol, dphi)[0]
    for k in (40, 120):
        sd = np.sqrt(np.diag(predicted[k]))
        # correlations and variances alike: relative to the predicted sds
        assert np.all(np.abs(mc[k] - predicted[k]) / np.outer(sd, sd) < 5 * math.sqrt(2 / runs)), mc[k] / predicted[k]


def test_no_errors_no_drift_and_a_bias_shows_in_the_mean() -> None:
    zero = Study(DIFF, parse_errors("seed: 1\n").resolve(DIFF), 1, np.full((50, 2), 0.3), 0.1)
    m = combine(run_blocks(zero, blocks_of(30)))
    assert np.all(m.error_mean == 0) and np.all(m.error_m2 == 0)
    # a left wheel 1 mm too large: the truth turns right of the odometry by
    # dpsi = -(da / a) s_left / b, s_left = a * angle (hand-derived, first order)
    tol = parse_errors("wheels:\n  left: {a: {bias: 0.001}}\n").resolve(DIFF)
    m = combine(run_blocks(Study(DIFF, tol, 1, np.full((50, 2), 0.2), 0.1), blocks_of(3)))
    travel = RADIUS * 0.2 * 50
    assert m.error_mean[-1, 2] == pytest.approx((0.001 / RADIUS) * travel / TRACK, rel=1e-2)
    assert np.all(m.error_m2 < 1e-20)


def test_same_seed_same_numbers_whatever_the_chunking() -> None:
    study, _ = _straight(1e-4, 1.0, 20)
    study = Study(study.robot, parse_errors("slip: {k: 1.0e-4}\nencoders: {ticks_per_rev: 512, noise: 1}\n"
                                            "wheels: {all: {a: 0.001}}\n").resolve(DIFF), 3, study.dphi, 0.01)
    blocks = blocks_of(2500)
    whole = combine(run_blocks(study, blocks))
    pieces = combine(run_blocks(study, blocks[:1]) + run_blocks(study, blocks[1:2]) + run_blocks(study, blocks[2:]))
    assert np.array_equal(whole.cov, pieces.cov) and np.array_equal(whole.final_truth, pieces.final_truth)
    # a study of fewer runs is the start of a study of more
    fewer = combine(run_blocks(study, blocks_of(1200)))
    assert np.array_equal(fewer.final_truth, whole.final_truth[:1200])
    other = combine(run_blocks(Study(study.robot, study.tol, 4, study.dphi, 0.01), blocks))
    assert not np.array_equal(other.final_truth, whole.final_truth)


def test_every_run_is_its_true_robot_simulated_alone() -> None:
    """The batched study (sub-batches, one integrator call for truth and odometry, the last
    sub-batch short) against a second method built from the documented model and streams:
    each run's true robot (wheelsim.perturb) simulated alone by wheelsim.simulate on its
    rolled wheel angles, the odometry by simulate of the nominal robot on its readings, and
    the moments by numpy."""
    tol = parse_errors("slip: {k: 1.0e-4}\nencoders: {ticks_per_rev: 512, noise: 0.7}\n"
                       "wheels: {all: {a: 0.001, dy: 0.002}}\n").resolve(DIFF)
    steps, dt, runs, seed = 3000, 0.01, 12, 6
    k = np.arange(steps)
    dphi = np.stack([0.02 + 0.01 * np.sin(k / 50), np.full(steps, 0.025)], axis=1)
    study = Study(DIFF, tol, seed, dphi, dt)
    assert runs % sub_batch(study) != 0 and runs > sub_batch(study)   # several sub-batches, the last one short
    m = combine(run_blocks(study, blocks_of(runs)))
    true_robots = perturb(DIFF, tol, runs, seed)
    # the documented draws (wheelsim.odometry.normals, tested against N(0, 1) on its own), run by run,
    # wheel by wheel, from each block's streams
    slip, enc = np.empty((runs, 2, steps)), np.empty((runs, 2, steps + 1))
    Normals(slip.size).fill(generator(seed, 0, SLIP), slip)
    Normals(enc.size).fill(generator(seed, 0, ENCODERS), enc)
    tick = 2 * math.pi / 512
    angle = np.vstack([np.zeros((1, 2)), np.cumsum(dphi, axis=0)]).T      # (2, N+1) rad
    truth, odometry = np.empty((runs, steps + 1, 3)), np.empty((runs, steps + 1, 3))
    for i in range(runs):
        robot = true_robots[i]
        radii = np.array([w.a for w in robot.wheels])[:, None]
        rolled = dphi.T + slip[i] * np.sqrt(1.0e-4 * np.abs(dphi.T) / radii)  # ground slip k |a dphi|, in angle
        truth[i] = simulate(robot, omega=rolled.T / dt, dt=dt).pose
        read = np.diff(np.floor(angle / tick + 0.7 * enc[i]), axis=1) * tick
        odometry[i] = simulate(DIFF, omega=read.T / dt, dt=dt).pose
    error = odometry - truth
    assert np.allclose(m.final_truth, truth[:, -1], rtol=0, atol=1e-12)
    assert np.allclose(m.final_odometry, odometry[:, -1], rtol=0, atol=1e-12)
    assert np.allclose(m.odometry_mean, odometry.mean(axis=0), rtol=0, atol=1e-12)
    assert np.allclose(m.error_mean, error.mean(axis=0), rtol=0, atol=1e-13)
    for j in (1, steps // 3, steps):
        assert np.allclose(m.cov[j], np.cov(error[:, j].T), rtol=1e-8, atol=1e-18), j


def test_drift_command_writes_what_design_says(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    errors = tmp_path / "errors.yaml"
    errors.write_text("seed: 2\nwheels: {all: {a: 0.0002}}\nencoders: {ticks_per_rev: 1024}\nslip: {k: 1.0e-4}\n")
    args = ["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--twist", "0.5,0,0.1",
            "--duration", "2", "--dt", "0.02", "--runs", "300", "--out", str(tmp_path / "out"), "--json"]
    code, out, err = run_main(args, capsys)
    assert code == 0, err
    result = json.loads(out)
    for key in ("runs", "final_error_mean", "final_error_cov", "predicted_cov", "ellipse_95"):
        assert key in result
    assert result["runs"] == 300 and len(result["final_error_mean"]) == 3
    assert np.array(result["final_error_cov"]).shape == (3, 3) and np.array(result["predicted_cov"]).shape == (3, 3)
    assert set(result["ellipse_95"]) == {"a", "b", "angle"} and result["ellipse_95"]["a"] >= result["ellipse_95"]["b"]
    assert json.loads(Path(result["files"]["json"]).read_text())["final_error_cov"] == result["final_error_cov"]
    header = Path(result["files"]["csv"]).read_text().splitlines()
    assert header[0].startswith("t,mean_x,mean_y,mean_psi,sd_x") and len(header) == 101 + 1
    with Image.open(result["files"]["png"]) as img:
        assert img.size == (1500, 520)
    first = Path(result["files"]["csv"]).read_bytes()
    code, out2, _ = run_main(args + ["--no-png"], capsys)
    assert code == 0 and json.loads(out2)["final_error_cov"] == result["final_error_cov"]
    assert Path(result["files"]["csv"]).read_bytes() == first


@pytest.mark.parametrize("extra,needles", [
    (["--runs", "1"], ["--runs", "at least 2"]),
    (["--workers", "2", "--scheduler", "tcp://x:1"], ["--workers", "not both"]),
    (["--omega", "1,1", "--twist", "1,0,0"], ["exactly one"]),
])
def test_drift_refusals(extra: list[str], needles: list[str], tmp_path: Path,
                        capsys: pytest.CaptureFixture[str]) -> None:
    errors = tmp_path / "errors.yaml"
    errors.write_text("slip: {k: 1.0e-4}\n")
    args = ["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--out", str(tmp_path / "out")]
    if "--omega" not in extra:
        args += ["--omega", "1,1"]
    code, out, err = run_main(args + extra, capsys)
    assert_refused(code, out, err, *needles)


def test_drift_names_a_bad_error_file_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    errors = tmp_path / "errors.yaml"
    errors.write_text("seed: 1\nwheels:\n  lefty: {a: 0.001}\n")
    code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--omega", "1,1",
                               "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, f"{errors}:3", "wheels.lefty", "did you mean 'left'")
    assert not (tmp_path / "out").exists()


def test_drift_refuses_steered_robots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    errors = tmp_path / "errors.yaml"
    errors.write_text("slip: {k: 1.0e-4}\n")
    code, out, err = run_main(["drift", str(ROBOTS / "swerve.yaml"), "--errors", str(errors), "--twist", "0.1,0,0",
                               "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, "swerve", "steered wheels")
    assert not list((tmp_path / "out").glob("*"))


def test_wheel_speeds_beyond_max_speed_are_clipped_and_said(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """robots/differential.yaml's wheels turn at most 6.28 rad/s: --omega 100,100 for 2 s is
    the motion of 6.28 rad/s, 6.28 * 0.3 m * 2 s = 3.768 m straight (the odometry's, exact
    without errors), said on stderr as run says it and under motor_limits in the JSON."""
    errors = tmp_path / "errors.yaml"
    errors.write_text("seed: 1\n")
    args = ["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--duration", "2", "--dt", "0.05",
            "--runs", "2", "--no-png", "--out", str(tmp_path / "out"), "--json"]
    code, out, err = run_main(args + ["--omega", "100,100"], capsys)
    assert code == 0, err
    result = json.loads(out)
    assert result["final_odometry_mean"][0] == pytest.approx(6.28 * 0.3 * 2, rel=1e-12)
    assert len(result["motor_limits"]) == 1 and "clipped" in result["motor_limits"][0]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "warning:" in lines[0] and "motor limits: wheel speeds beyond max_speed" in lines[0]
    assert json.loads((tmp_path / "out" / "differential_drift.json").read_text())["motor_limits"] == \
        result["motor_limits"]
    code, out, err = run_main(args + ["--omega", "1,1"], capsys)
    assert code == 0 and err == "" and json.loads(out)["motor_limits"] == []
    code, out, err = run_main(args[:-1] + ["--omega", "100,100"], capsys)
    assert code == 0 and "motor limits:" in err and "motor limits" not in out


def test_a_study_beyond_an_hour_of_work_is_refused_before_it_starts(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str],
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """The probe's 1e7 runs x 1e5 steps (1e12 run-steps: 1e12 / 7.3e6 / 3600 = 38.05 hours) is
    refused naming --runs, with what fits: 2.5e10 / 1e5 = 250,000 runs."""
    def started(*args: object) -> None:  # should the limit go, fail here rather than run for a day
        raise AssertionError("the study started")

    monkeypatch.setattr("wheelsim.odometry.study.run_study", started)
    errors = tmp_path / "errors.yaml"
    errors.write_text("slip: {k: 1.0e-4}\n")
    code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--omega", "1,1",
                               "--runs", "10000000", "--duration", "1000", "--dt", "0.01", "--no-png",
                               "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, "--runs", "10,000,000 runs x 100,000 steps", "1e+12 run-steps",
                   "38.1 hours", "at most --runs 250000")
    assert not list((tmp_path / "out").glob("*"))
    from wheelsim.errors import OptionError
    from wheelsim.odometry.study import check_work

    check_work(250_000, 100_000)  # exactly the limit
    with pytest.raises(OptionError) as exc:
        check_work(250_001, 100_000)
    assert exc.value.source == "runs"
    monkeypatch.setattr("os.cpu_count", lambda: 4)
    check_work(1_000_000, 100_000, workers=4)   # four cores, four hours' worth of one
    with pytest.raises(OptionError, match="on 4 cores"):
        check_work(1_000_001, 100_000, workers=8)  # more workers than cores add nothing
    check_work(25_000_000, 100_000, scheduler="tcp://x:1")  # a cluster: 100 cores assumed
