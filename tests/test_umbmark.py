"""UMBmark (Borenstein & Feng 1996): a robot with known E_d and E_b gives them back, and its
correction shrinks E_max,syst by far more than 10x (docs/provenance.md has the formulas)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim.model.robotfile import load_robot

A, D = 0.3, 0.2  # robots/differential.yaml: radius, half track


def _errors(path: Path, e_d: float, e_b: float, left_a: float = A, left_dy: float = D, right_a: float = A,
            right_dy: float = -D) -> Path:
    """An error file whose true robot has diameters in the ratio e_d (their sum 4 A kept) and a
    track of e_b * 2 D, as biases from the given nominal values."""
    true_l, true_r = 2 * A / (e_d + 1), 2 * A * e_d / (e_d + 1)
    path.write_text(f"seed: 4\nwheels:\n  left: {{a: {{bias: {true_l - left_a!r}}}, dy: {{bias: {e_b * D - left_dy!r}}}}}\n"
                    f"  right: {{a: {{bias: {true_r - right_a!r}}}, dy: {{bias: {-e_b * D - right_dy!r}}}}}\n")
    return path


def _umbmark(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, object]:
    code, out, err = run_main(["umbmark", *args, "--json"], capsys)
    assert code == 0, err
    return dict(json.loads(out))


def test_known_errors_come_back_and_the_correction_removes_them(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    e_d, e_b = 1.002, 1.01
    robot = str(ROBOTS / "differential.yaml")
    result = _umbmark(capsys, robot, "--errors", str(_errors(tmp_path / "e.yaml", e_d, e_b)), "--side", "4",
                      "--write", str(tmp_path / "fixed.yaml"))
    assert set(result) >= {"cw_centroid", "ccw_centroid", "e_max_syst", "e_d", "e_b", "corrected"}
    assert abs(result["e_d"] - e_d) < 0.03 * (e_d - 1)  # type: ignore[operator]
    assert abs(result["e_b"] - e_b) < 0.03 * (e_b - 1)  # type: ignore[operator]
    # the first-order effect of a turn error alpha and a curl beta per leg, derived by hand
    # (docs/provenance.md): cw returns at -2L(beta + alpha) (1, 1), ccw at 2L(beta - alpha) (1, -1)
    alpha = math.pi / 2 * (1 - 1 / e_b)
    side = 4.0
    beta = 2 * side * (e_d - 1) / (e_d + 1) / (2 * D * e_b)  # (s_R - s_L) / b_true on a leg: s = side a / A
    # x and y carry second-order terms of opposite sign (about 7 % each here); their mean is
    # first-order to a per cent or two
    (xc, yc), (xa, ya) = result["cw_centroid"], result["ccw_centroid"]  # type: ignore[misc]
    assert (xc + yc) / 2 == pytest.approx(-2 * side * (beta + alpha), rel=0.03)
    assert (xa - ya) / 2 == pytest.approx(2 * side * (beta - alpha), rel=0.03)
    assert [xc, yc] == pytest.approx([-2 * side * (beta + alpha)] * 2, rel=0.1)
    assert [xa, -ya] == pytest.approx([2 * side * (beta - alpha)] * 2, rel=0.1)
    fixed = load_robot(tmp_path / "fixed.yaml")
    left, right = fixed.wheels
    assert right.a / left.a == pytest.approx(result["e_d"]) and left.a + right.a == pytest.approx(2 * A)
    assert left.dy - right.dy == pytest.approx(2 * D * result["e_b"])  # type: ignore[operator]
    # the same true robot, now with the corrected file as its controller's and odometry's model
    again = _umbmark(capsys, str(tmp_path / "fixed.yaml"), "--errors",
                     str(_errors(tmp_path / "e2.yaml", e_d, e_b, left.a, left.dy, right.a, right.dy)), "--side", "4")
    assert again["e_max_syst"] < result["e_max_syst"] / 10  # type: ignore[operator]


def test_a_layout_that_is_not_a_differential_drive_gets_centroids_only(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    errors = tmp_path / "e.yaml"
    errors.write_text("wheels:\n  front_left: {a: {bias: 0.0002}}\n")
    result = _umbmark(capsys, str(ROBOTS / "mecanum_x.yaml"), "--errors", str(errors), "--side", "1")
    assert result["e_d"] is None and result["e_b"] is None and result["corrected"] is None
    assert result["e_max_syst"] > 0  # type: ignore[operator]
    code, out, err = run_main(["umbmark", str(ROBOTS / "mecanum_x.yaml"), "--errors", str(errors), "--side", "1",
                               "--write", str(tmp_path / "x.yaml")], capsys)
    assert_refused(code, out, err, "--write", "not a differential drive")
    assert not (tmp_path / "x.yaml").exists()


def test_umbmark_never_overwrites_its_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = tmp_path / "robot.yaml"
    robot.write_text((ROBOTS / "differential.yaml").read_text())
    before = robot.read_bytes()
    code, out, err = run_main(["umbmark", str(robot), "--errors", str(_errors(tmp_path / "e.yaml", 1.002, 1.0)),
                               "--write", str(robot)], capsys)
    assert_refused(code, out, err, "would overwrite the robot file")
    assert robot.read_bytes() == before


def test_a_side_smaller_than_the_robot_is_blamed_on_side(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """robots/differential.yaml's wheels are 0.2 m either side of the origin: 0.4 m across (2 L,
    L the RMS wheel distance). A smaller square (the probe's 1e-9 m) is refused naming --side,
    not the error file's biases; 0.4 m itself is driven."""
    errors = str(_errors(tmp_path / "e.yaml", 1.002, 1.0))
    for side in ("1e-9", "0.39"):
        code, out, err = run_main(["umbmark", str(ROBOTS / "differential.yaml"), "--errors", errors, "--side", side,
                                   "--dt", "0.05"], capsys)
        assert_refused(code, out, err, "--side", f"side {float(side):g} m",
                       "robot 'differential' (0.4 m across its wheels)")
        assert "bias" not in err
    _umbmark(capsys, str(ROBOTS / "differential.yaml"), "--errors", errors, "--side", "0.4", "--dt", "0.05")


@pytest.mark.parametrize("option,ok,bad,most", [
    # max_speed 6.28 rad/s, a = 0.3 m: straight at up to 6.28 * 0.3 = 1.884 m/s; on the spot each
    # wheel turns at r d / a (d = 0.2 m), so r up to 6.28 * 0.3 / 0.2 = 9.42 rad/s
    ("--speed", "1.88", "1.9", "drives straight at 1.884 m/s at most"),
    ("--turn-rate", "9.4", "9.5", "turns on the spot at 9.42 rad/s at most"),
])
def test_a_square_faster_than_the_motors_is_refused(option: str, ok: str, bad: str, most: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    errors = str(_errors(tmp_path / "e.yaml", 1.002, 1.0))
    args = ["umbmark", str(ROBOTS / "differential.yaml"), "--errors", errors, "--side", "1", "--dt", "0.05"]
    code, out, err = run_main(args + [option, bad], capsys)
    assert_refused(code, out, err, option, "max_speed 6.28 rad/s", most)
    _umbmark(capsys, *args[1:], option, ok)
