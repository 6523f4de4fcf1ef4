"""The robot commands as a user runs them (installed script, subprocess): one test per
README example, numbers checked against the seed's closed forms."""

from __future__ import annotations

import json
import re

import numpy as np

from tests.cli_helpers import assert_clean_refusal, wheelsim

A, D, L = 0.3, 0.2, 0.3   # robots/mecanum.yaml: the seed's a, half track d, half wheelbase l
SEED_W = A / 4 * np.array([[1, 1, 1, 1], [1, -1, 1, -1], [-1 / (D - L), -1 / (D - L), 1 / (D - L), 1 / (D - L)]])


def test_matrix_json_is_eq_3_6() -> None:
    result = wheelsim("matrix", "robots/mecanum.yaml", "--format", "json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["wheels"] == ["front_left", "rear_left", "rear_right", "front_right"]
    assert data["columns"] == ["u", "v", "r"]
    np.testing.assert_allclose(data["W"], SEED_W, atol=1e-12)


def test_matrix_json_of_the_differential_is_eq_3_4() -> None:
    data = json.loads(wheelsim("matrix", "robots/differential.yaml", "--format", "json").stdout)
    np.testing.assert_allclose(data["W"], [[A / 2, A / 2], [0, 0], [-A / (2 * D), A / (2 * D)]], atol=1e-12)


def test_matrix_csv_and_c_carry_the_same_numbers() -> None:
    csv = wheelsim("matrix", "robots/mecanum.yaml", "--format", "csv").stdout.splitlines()
    assert csv[0] == "twist,front_left,rear_left,rear_right,front_right"
    np.testing.assert_allclose([[float(x) for x in line.split(",")[1:]] for line in csv[1:]], SEED_W, atol=1e-12)
    c = wheelsim("matrix", "robots/mecanum.yaml", "--format", "c").stdout
    assert "#define MECANUM_WHEELS 4" in c and "const double MECANUM_W[3][MECANUM_WHEELS]" in c
    rows = re.findall(r"\{([^{}]+)\},\s*/\* [uvr] \*/", c)
    np.testing.assert_allclose([[float(x) for x in row.split(",")] for row in rows], SEED_W, atol=1e-12)


def test_inverse_gives_the_strafe_speeds() -> None:
    data = json.loads(wheelsim("inverse", "robots/mecanum.yaml", "--twist", "0,0.45,0", "--json").stdout)
    np.testing.assert_allclose(data["omega"], [1.5, -1.5, 1.5, -1.5], atol=1e-12)


def test_inverse_refuses_a_sideways_differential() -> None:
    result = wheelsim("inverse", "robots/differential.yaml", "--twist", "0,0.45,0")
    assert_clean_refusal(result, 1, "--twist", "lateral v")


def test_info_warns_about_the_square_o_layout() -> None:
    result = wheelsim("info", "robots/mecanum_o_square.yaml", "--json")
    assert result.returncode == 0
    data = json.loads(result.stdout)
    assert data["rank"] == 2 and not data["holonomic"]
    np.testing.assert_allclose(data["lost_directions"], [[0, 0, 1]], atol=1e-12)
    assert "yaw r" in result.stderr and "singular" in result.stderr


def test_schema_describes_every_wheel_field() -> None:
    schema = json.loads(wheelsim("schema").stdout)
    wheel = schema["$defs"]["Wheel"]
    assert wheel["additionalProperties"] is False
    assert set(wheel["required"]) == {"name", "a", "dx", "dy"}
    assert all(prop.get("description") for prop in wheel["properties"].values())
