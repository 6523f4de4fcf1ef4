"""Machine output in one unit: every JSON angle is radians and its unit is named under "units"."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tests.cli_helpers import ROBOTS, wheelsim


def _json(*args: str) -> dict:
    run = wheelsim(*args, "--json")
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def test_inverse_steering_angles_are_radians_whatever_the_file_unit(tmp_path: Path) -> None:
    """car.yaml (degrees): turning radius R = u/r = 0.5 m, wheelbase L = 0.3, track T = 0.2:
    tan(delta_left) = L / (R - T/2) = 0.75, tan(delta_right) = L / (R + T/2) = 0.5."""
    expected = {"front_left": math.atan(0.75), "front_right": math.atan(0.5)}
    deg = _json("inverse", str(ROBOTS / "car.yaml"), "--twist", "1,0,2")
    assert deg["units"]["steer"] == "rad" and deg["units"]["twist"] == ["m/s", "m/s", "rad/s"]
    for name, angle in expected.items():
        assert abs(deg["steer"][name] - angle) < 1e-12
    rad_file = tmp_path / "car_rad.yaml"
    rad_file.write_text((ROBOTS / "car.yaml").read_text().replace("name: car\n", "name: car\nangle_unit: rad\n")
                        .replace("max_steer: 40", f"max_steer: {math.radians(40)!r}"))
    rad = _json("inverse", str(rad_file), "--twist", "1,0,2")
    assert rad["steer"] == deg["steer"]
    text = wheelsim("inverse", str(ROBOTS / "car.yaml"), "--twist", "1,0,2").stdout
    assert f"{math.degrees(math.atan(0.75)):.6g}" in text and "steer [deg]" in text  # people keep degrees


def test_run_json_pose_is_radians_and_says_so(tmp_path: Path) -> None:
    """The seed's differential (a = 0.3, track 0.4) with omega = (-1, 1): r = a (1 + 1) / 0.4 = 1.5 rad/s;
    after 1 s psi = 1.5 rad (85.9 degrees)."""
    data = _json("run", str(ROBOTS / "differential.yaml"), "--omega", "-1,1", "--duration", "1", "--dt", "0.1",
                 "--out", str(tmp_path), "--no-png", "--no-gif")
    assert data["units"]["final_pose"] == ["m", "m", "rad"]
    assert abs(data["final_pose"][2] - 1.5) < 1e-12
    header, *rows = (tmp_path / "differential.csv").read_text().splitlines()
    psi = header.split(",").index("psi")
    assert abs(float(rows[-1].split(",")[psi]) - 1.5) < 1e-12


def test_run_steer_columns_are_radians(tmp_path: Path) -> None:
    data = _json("run", str(ROBOTS / "swerve.yaml"), "--omega", "10,10,10,10", "--steer", "30,30,30,30",
                 "--duration", "0.2", "--out", str(tmp_path), "--no-png", "--no-gif")
    header, *rows = Path(data["files"]["csv"]).read_text().splitlines()
    cols = [i for i, c in enumerate(header.split(",")) if c.startswith("steer_")]
    assert len(cols) == 4
    np.testing.assert_allclose([float(rows[-1].split(",")[i]) for i in cols], [math.radians(30)] * 4, atol=1e-12)
