"""`wheelsim export --to ros2`: each export, run back through its controller's own equations.

The controller equations below are written here, in the test, from ros2_controllers' sources
at commit 94e74de35f9d04f313aca8f29df66c3a76004aa7 (docs/provenance.md lists the files), not
from wheelsim's code: diff_drive_controller/src/odometry.cpp (update_from_vel) with the side
means of diff_drive_controller.cpp; mecanum_drive_controller/src/odometry.cpp (update);
omni_wheel_drive_controller/src/odometry.cpp (compute_robot_velocity); and
steering_controllers_library/src/steering_kinematics.cpp (update_from_velocity).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

import wheelsim
from wheelsim.bridges.ros2 import export_ros2, to_yaml
from wheelsim.errors import ExportError

# Parameter names each controller declares (its generate_parameter_library definition file at
# the commit above: diff_drive_controller/src/diff_drive_controller_parameter.yaml,
# mecanum_drive_controller/src/mecanum_drive_controller.yaml,
# omni_wheel_drive_controller/src/omni_wheel_drive_controller_parameters.yaml,
# steering_controllers_library/src/steering_controllers_library.yaml plus
# {bicycle,tricycle,ackermann}_steering_controller/src/*_steering_controller.yaml).
DECLARED = {
    "diff_drive_controller": {"left_wheel_names", "right_wheel_names", "wheel_separation", "wheel_radius",
                              "wheel_separation_multiplier", "left_wheel_radius_multiplier",
                              "right_wheel_radius_multiplier"},
    "mecanum_drive_controller": {"front_left_wheel_command_joint_name", "front_right_wheel_command_joint_name",
                                 "rear_right_wheel_command_joint_name", "rear_left_wheel_command_joint_name",
                                 "kinematics.base_frame_offset.x", "kinematics.base_frame_offset.y",
                                 "kinematics.base_frame_offset.theta", "kinematics.wheels_radius",
                                 "kinematics.sum_of_robot_center_projection_on_X_Y_axis"},
    "omni_wheel_drive_controller": {"wheel_names", "wheel_offset", "robot_radius", "wheel_radius"},
    "bicycle_steering_controller": {"traction_joints_names", "steering_joints_names", "wheelbase",
                                    "traction_wheel_radius"},
    "tricycle_steering_controller": {"traction_joints_names", "steering_joints_names", "wheelbase",
                                     "traction_track_width", "traction_wheels_radius"},
    "ackermann_steering_controller": {"traction_joints_names", "steering_joints_names", "wheelbase",
                                      "traction_track_width", "steering_track_width", "traction_wheels_radius"},
}


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def _exported(robot: wheelsim.Robot) -> tuple[str, dict]:
    doc = yaml.safe_load(to_yaml(export_ros2(robot), "test"))
    (name,) = [k for k in doc if k != "controller_manager"]
    assert doc["controller_manager"]["ros__parameters"][name]["type"].startswith(name + "/")
    params = _flat(doc[name]["ros__parameters"])
    assert set(params) <= DECLARED[name], set(params) - DECLARED[name]
    return name, params


# ---------------------------------------------------------------- the controllers' equations

def diff_drive_odometry(p: dict, speed: dict) -> np.ndarray:
    """diff_drive_controller.cpp: mean joint speed per side; odometry.cpp update_from_vel."""
    left = np.mean([speed[n] for n in p["left_wheel_names"]])
    right = np.mean([speed[n] for n in p["right_wheel_names"]])
    separation = p["wheel_separation_multiplier"] * p["wheel_separation"]
    r_l = p["left_wheel_radius_multiplier"] * p["wheel_radius"]
    r_r = p["right_wheel_radius_multiplier"] * p["wheel_radius"]
    linear = (left * r_l + right * r_r) * 0.5
    angular = (right * r_r - left * r_l) / separation
    return np.array([linear, 0.0, angular])


def mecanum_odometry(p: dict, speed: dict) -> np.ndarray:
    """mecanum_drive_controller/src/odometry.cpp, Odometry::update (tf2 rotations written out)."""
    fl = speed[p["front_left_wheel_command_joint_name"]]
    fr = speed[p["front_right_wheel_command_joint_name"]]
    rr = speed[p["rear_right_wheel_command_joint_name"]]
    rl = speed[p["rear_left_wheel_command_joint_name"]]
    r, L = p["kinematics.wheels_radius"], p["kinematics.sum_of_robot_center_projection_on_X_Y_axis"]
    ox, oy, th = (p[f"kinematics.base_frame_offset.{k}"] for k in ("x", "y", "theta"))
    vx = 0.25 * r * (fl + rl + rr + fr)
    vy = 0.25 * r * (-fl + rl - rr + fr)
    wz = 0.25 * r / L * (-fl - rl + rr + fr)
    c, s = math.cos(-th), math.sin(-th)  # setRPY(0, 0, -theta)
    vcx, vcy = c * vx - s * vy, s * vx + c * vy
    ltx, lty = c * -ox - s * -oy, s * -ox + c * -oy
    return np.array([vcx + lty * wz, vcy - ltx * wz, wz])


def omni_odometry(p: dict, speed: dict) -> np.ndarray:
    """omni_wheel_drive_controller/src/odometry.cpp, compute_robot_velocity (SVD solve)."""
    omega = np.array([speed[n] for n in p["wheel_names"]])
    n = len(omega)
    theta = 2 * math.pi / n * np.arange(n) + p["wheel_offset"]
    A = np.stack([np.sin(theta), -np.cos(theta), np.full(n, -p["robot_radius"])], axis=1)
    return np.linalg.lstsq(A, omega * p["wheel_radius"], rcond=None)[0]


def steering_odometry(name: str, p: dict, speed: dict, steer: dict) -> np.ndarray:
    """steering_kinematics.cpp, update_from_velocity for 1, 2 or 2+2 joints (lists right, left)."""
    L = p["wheelbase"]
    tr, st = p["traction_joints_names"], p["steering_joints_names"]
    if name == "bicycle_steering_controller":
        linear = speed[tr[0]] * p["traction_wheel_radius"]
        return np.array([linear, 0.0, math.tan(steer[st[0]]) * linear / L])
    if name == "tricycle_steering_controller":
        phi = steer[st[0]]
    else:
        ws = p["steering_track_width"]
        right = math.atan(L * math.tan(steer[st[0]]) / (L - ws / 2 * math.tan(steer[st[0]])))
        left = math.atan(L * math.tan(steer[st[1]]) / (L + ws / 2 * math.tan(steer[st[1]])))
        phi = (right + left) * 0.5
    r, track = p["traction_wheels_radius"], p["traction_track_width"]
    vel_r, vel_l = speed[tr[0]] * r, speed[tr[1]] * r
    radius = L / math.tan(phi) if math.tan(phi) != 0 else math.inf
    if math.isinf(radius):
        linear = (vel_r + vel_l) * 0.5
    else:
        linear = (vel_r * radius / (radius + track * 0.5) + vel_l * radius / (radius - track * 0.5)) * 0.5
    return np.array([linear, 0.0, math.tan(phi) * linear / L])


# ---------------------------------------------------------------- robots to export

def robot(text: str) -> wheelsim.Robot:
    return wheelsim.parse_robot(text)


def omni_cw(n: int, R: float, a: float, offset_deg: float, order: list[int]) -> wheelsim.Robot:
    """n omni wheels on a circle, driving clockwise (theta = position angle - 90), listed in ``order``."""
    wheels = []
    for i in order:
        alpha = offset_deg + 360.0 * i / n
        wheels.append(f"  - {{name: w{i}, a: {a}, theta: {alpha - 90}, dx: {R * math.cos(math.radians(alpha))!r}, "
                      f"dy: {R * math.sin(math.radians(alpha))!r}, phi: 0}}")
    return robot(f"name: omni{n}cw\nwheels:\n" + "\n".join(wheels))


MECANUM_OFFSET = robot("""
name: mecanum_offset
wheels:
  - {name: rl, a: 0.05, dx: -0.1, dy: 0.25, phi: 45}
  - {name: fl, a: 0.05, dx: 0.5,  dy: 0.25, phi: -45}
  - {name: fr, a: 0.05, dx: 0.5,  dy: -0.15, phi: 45}
  - {name: rr, a: 0.05, dx: -0.1, dy: -0.15, phi: -45}
""")  # centre (0.2, 0.05): base_link is 0.2 m behind and 0.05 m right of it
DIFF_RADII = robot("""
name: diff_radii
wheels:
  - {name: l, type: fixed, a: 0.1, dx: 0, dy: 0.2}
  - {name: r, type: fixed, a: 0.11, dx: 0, dy: -0.2}
  - {name: c, type: castor, a: 0.02, dx: -0.2, dy: 0, d: 0.03}
""")
SIX_WHEEL = robot("""
name: six
wheels:
  - {name: fl, type: fixed, a: 0.1, dx: 0.3, dy: 0.3}
  - {name: ml, type: fixed, a: 0.1, dx: 0.0, dy: 0.3}
  - {name: rl, type: fixed, a: 0.1, dx: -0.3, dy: 0.3}
  - {name: fr, type: fixed, a: 0.1, dx: 0.3, dy: -0.3}
  - {name: mr, type: fixed, a: 0.1, dx: 0.0, dy: -0.3}
  - {name: rr, type: fixed, a: 0.1, dx: -0.3, dy: -0.3}
""")
BICYCLE = robot("""
name: bike
wheels:
  - {name: rear, type: fixed, a: 0.3, dx: 0, dy: 0}
  - {name: front, type: steered, driven: false, a: 0.3, dx: 1.1, dy: 0}
""")
TRICYCLE = robot("""
name: trike
wheels:
  - {name: front, type: steered, driven: false, a: 0.1, dx: 0.5, dy: 0}
  - {name: left, type: fixed, a: 0.12, dx: 0, dy: 0.2}
  - {name: right, type: fixed, a: 0.12, dx: 0, dy: -0.2}
""")
ACKERMANN_WIDE = robot("""
name: car_wide
wheels:
  - {name: rl, type: fixed, a: 0.3, dx: 0, dy: 0.8}
  - {name: rr, type: fixed, a: 0.3, dx: 0, dy: -0.8}
  - {name: fl, type: steered, driven: false, a: 0.3, dx: 2.5, dy: 0.7}
  - {name: fr, type: steered, driven: false, a: 0.3, dx: 2.5, dy: -0.7}
""")  # steering pivots 1.4 m apart, traction wheels 1.6 m: steering_track_width differs

SPEEDS = np.array([[1.0, 1.0, 1.0, 1.0, 1.0, 1.0], [1.5, -1.5, 1.5, -1.5, 0.5, -2.0],
                   [0.3, 2.0, -1.1, 0.7, 3.0, 0.1], [-2.0, 0.5, 0.25, 4.0, -1.0, 1.0]])
"""Wheel-speed vectors (rad/s), cut to each robot's wheel count; some make the wheels fight."""


@pytest.mark.parametrize("case", ["robots/differential.yaml", "robots/differential_castor.yaml",
                                  "robots/skid_steer.yaml", "robots/skid_steer_fixed.yaml",
                                  "robots/skid_steer_measured.yaml", "robots/mecanum_x.yaml",
                                  "diff_radii", "six", "mecanum_offset", "omni3cw", "omni4cw", "omni5cw"])
def test_export_reproduces_wheelsims_forward_kinematics(case: str) -> None:
    """Every wheel-speed vector (fighting ones too) gives wheelsim's twist through the controller's equations."""
    extra = {"diff_radii": DIFF_RADII, "six": SIX_WHEEL, "mecanum_offset": MECANUM_OFFSET,
             "omni3cw": omni_cw(3, 0.2, 0.05, 0.0, [0, 1, 2]),
             "omni4cw": omni_cw(4, 0.25, 0.05, 45.0, [2, 0, 3, 1]),  # file order is not the controller's
             "omni5cw": omni_cw(5, 0.3, 0.04, -100.0, [0, 1, 2, 3, 4])}
    bot = extra[case] if case in extra else wheelsim.load_robot(case)
    name, params = _exported(bot)
    kin = wheelsim.Kinematics.of(bot)
    odometry = {"diff_drive_controller": diff_drive_odometry, "mecanum_drive_controller": mecanum_odometry,
                "omni_wheel_drive_controller": omni_odometry}[name]
    rng = np.random.default_rng(7)
    vectors = [row[: len(kin.wheels)] for row in SPEEDS] + list(rng.normal(size=(4, len(kin.wheels))))
    for omega in vectors:
        expected = kin.forward(omega)[0]
        got = odometry(params, dict(zip(kin.wheels, omega)))
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_skid_steer_multiplier_is_the_least_squares_track() -> None:
    """skid_steer_fixed: wheelsim turns at r = a d dw / (2 (d^2 + l^2)), so the multiplier is (d^2 + l^2) / d^2."""
    _, params = _exported(wheelsim.load_robot("robots/skid_steer_fixed.yaml"))
    d, l = 0.25, 0.2
    assert params["wheel_separation"] == pytest.approx(2 * d, abs=1e-15)
    assert params["wheel_separation_multiplier"] == pytest.approx((d * d + l * l) / (d * d), abs=1e-12)


def test_mecanum_sum_is_lx_plus_ly_and_offset_places_base_link() -> None:
    _, x = _exported(wheelsim.load_robot("robots/mecanum_x.yaml"))
    assert x["kinematics.sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(0.235 + 0.15, abs=1e-15)
    assert x["front_left_wheel_command_joint_name"] == "front_left"
    assert x["rear_right_wheel_command_joint_name"] == "rear_right"
    _, o = _exported(MECANUM_OFFSET)
    assert (o["kinematics.base_frame_offset.x"], o["kinematics.base_frame_offset.y"]) == pytest.approx((-0.2, -0.05))
    assert o["kinematics.sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(0.3 + 0.2)
    assert o["front_left_wheel_command_joint_name"] == "fl" and o["rear_left_wheel_command_joint_name"] == "rl"


def test_omni_wheel_order_is_anticlockwise_from_the_offset() -> None:
    _, p = _exported(omni_cw(4, 0.25, 0.05, 45.0, [2, 0, 3, 1]))
    assert p["wheel_names"] == ["w2", "w3", "w0", "w1"]  # the file's first wheel, then anticlockwise
    assert p["wheel_offset"] == pytest.approx(math.radians(225.0 - 360.0))
    assert p["robot_radius"] == pytest.approx(0.25)


def _rolling(bot: wheelsim.Robot, u: float, k: float) -> tuple[dict, dict]:
    """Steering angles (closed form: each wheel points along its contact velocity) and wheel speeds
    of the motion (u, 0, u k) with no slip: v_i = (u - r dy_i, r dx_i), omega_i = |v_i| / a_i."""
    r = u * k
    steer, speed = {}, {}
    for wh in bot.wheels:
        vx, vy = u - r * wh.dy, r * wh.dx
        if wh.type == "steered":
            steer[wh.name] = math.atan2(vy, vx)
        elif wh.driven:
            speed[wh.name] = vx / wh.a  # a fixed wheel on the rear axle (dx = 0): vy = 0
    return steer, speed


@pytest.mark.parametrize("bot", [wheelsim.load_robot("robots/car.yaml"), BICYCLE, TRICYCLE, ACKERMANN_WIDE],
                         ids=lambda b: b.name)
def test_steering_export_reproduces_wheelsims_twist(bot: wheelsim.Robot) -> None:
    """For rolling motions (straight, left and right turns, forward and back), with the steering angles
    and wheel speeds of that motion, the controller's odometry equals wheelsim's forward kinematics."""
    name, params = _exported(bot)
    assert name == {"car": "ackermann_steering_controller", "car_wide": "ackermann_steering_controller",
                    "bike": "bicycle_steering_controller", "trike": "tricycle_steering_controller"}[bot.name]
    steered = [wh.name for wh in bot.wheels if wh.type == "steered"]
    for u, k in [(1.0, 0.0), (0.8, 0.5), (1.3, -0.9), (-0.6, 0.4), (2.0, 1.5)]:
        steer, speed = _rolling(bot, u, k)
        if u < 0:  # reversing: the wheels point forward and roll backwards
            steer = {n: math.atan2(math.sin(x), math.cos(x)) - math.copysign(math.pi, x) for n, x in steer.items()}
        kin = wheelsim.Kinematics.of(bot, _theta(bot, steer))
        expected = kin.forward(np.array([speed[n] for n in kin.wheels]))[0]
        np.testing.assert_allclose(expected, [u, 0.0, u * k], atol=1e-12)  # the motion rolls in wheelsim too
        got = steering_odometry(name, params, speed, {n: steer[n] for n in steered})
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def _theta(bot: wheelsim.Robot, steer: dict) -> np.ndarray:
    return np.array([steer.get(wh.name, 0.0) for wh in bot.wheels])


def test_ackermann_joint_lists_are_right_then_left() -> None:
    _, p = _exported(wheelsim.load_robot("robots/car.yaml"))
    assert p["traction_joints_names"] == ["rear_right", "rear_left"]
    assert p["steering_joints_names"] == ["front_right", "front_left"]
    assert (p["wheelbase"], p["traction_track_width"], p["traction_wheels_radius"]) == (0.3, 0.2, 0.05)
    _, w = _exported(ACKERMANN_WIDE)
    assert (w["traction_track_width"], w["steering_track_width"]) == pytest.approx((1.6, 1.4))


@pytest.mark.parametrize("case,words", [
    ("robots/mecanum.yaml", ["O seen from above", "lx - ly) = +-0.1 m", "lx + ly = 0.5 m"]),
    ("robots/mecanum_o_square.yaml", ["O seen from above"]),
    ("robots/omni3.yaml", ["anticlockwise", "opposite sign"]),
    ("robots/differential_offset.yaml", ["axle is at x = -0.15 m", "add 0.15 m to every dx"]),
    ("robots/swerve.yaml", ["steered wheels are driven"]),
])
def test_layouts_the_controllers_cannot_express_are_refused(case: str, words: list[str]) -> None:
    with pytest.raises(ExportError) as err:
        export_ros2(wheelsim.load_robot(case))
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize("text,words", [
    ("""name: m
wheels:
  - {name: fl, a: 0.05, dx: 0.2, dy: 0.2, phi: -45}
  - {name: fr, a: 0.06, dx: 0.2, dy: -0.2, phi: 45}
  - {name: rl, a: 0.05, dx: -0.2, dy: 0.2, phi: 45}
  - {name: rr, a: 0.05, dx: -0.2, dy: -0.2, phi: -45}""", ["different radii"]),
    ("""name: m
wheels:
  - {name: fl, a: 0.05, dx: 0.25, dy: 0.2, phi: -45}
  - {name: fr, a: 0.05, dx: 0.2, dy: -0.2, phi: 45}
  - {name: rl, a: 0.05, dx: -0.2, dy: 0.2, phi: 45}
  - {name: rr, a: 0.05, dx: -0.2, dy: -0.2, phi: -45}""", ["not on a rectangle"]),
    ("""name: m
wheels:
  - {name: fl, a: 0.05, dx: 0.2, dy: 0.2, phi: -30}
  - {name: fr, a: 0.05, dx: 0.2, dy: -0.2, phi: 30}
  - {name: rl, a: 0.05, dx: -0.2, dy: 0.2, phi: 30}
  - {name: rr, a: 0.05, dx: -0.2, dy: -0.2, phi: -30}""", ["45 degrees"]),
    ("""name: d
wheels:
  - {name: l, type: fixed, a: 0.1, dx: 0, dy: 0.25}
  - {name: r, type: fixed, a: 0.1, dx: 0, dy: -0.15}""", ["not midway", "add -0.05 m to every dy"]),
    ("""name: d
wheels:
  - {name: l1, type: fixed, a: 0.1, dx: 0.1, dy: 0.2}
  - {name: l2, type: fixed, a: 0.12, dx: -0.1, dy: 0.2}
  - {name: r1, type: fixed, a: 0.1, dx: 0.1, dy: -0.2}
  - {name: r2, type: fixed, a: 0.1, dx: -0.1, dy: -0.2}""", ["left wheels have different radii"]),
    ("""name: o
wheels:
  - {name: a, a: 0.05, theta: -90, dx: 0.2, dy: 0, phi: 0}
  - {name: b, a: 0.05, theta: 30, dx: -0.1, dy: 0.17320508075688773, phi: 0}
  - {name: c, a: 0.05, theta: 150, dx: -0.1, dy: -0.17320508075688773, phi: 0}
  - {name: d, a: 0.05, theta: 0, dx: 0.0, dy: 0.3, phi: 0}""", ["different distances"]),
])
def test_wheels_off_their_assumed_place_are_refused(text: str, words: list[str]) -> None:
    with pytest.raises(ExportError) as err:
        export_ros2(robot(text))
    for word in words:
        assert word in str(err.value)


def test_cli_writes_the_file_and_refuses_in_one_line(tmp_path) -> None:
    out = tmp_path / "car.yaml"
    run = subprocess.run([sys.executable, "-m", "wheelsim", "export", "robots/car.yaml", "--to", "ros2", "--out",
                          str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout == f"wrote: {out}\n"
    assert yaml.safe_load(out.read_text())["ackermann_steering_controller"]["ros__parameters"]["wheelbase"] == 0.3
    bad = subprocess.run([sys.executable, "-m", "wheelsim", "export", "robots/mecanum.yaml", "--to", "ros2", "--out",
                          str(tmp_path / "m.yaml")], capture_output=True, text=True)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
    assert bad.stderr.startswith("wheelsim: error: robots/mecanum.yaml: robot 'mecanum' cannot be exported")
    assert not (tmp_path / "m.yaml").exists()


def test_out_as_a_folder_and_a_refusal_that_leaves_no_folder(tmp_path, capsys) -> None:
    """--out DIR/ is a folder, as run's --out DIR: the file is DIR/<robot name>_ros2.yaml (it was an
    error that left DIR behind, empty). A refused export creates no folder at all."""
    from tests.cli_helpers import run_main

    folder = tmp_path / "o_exp"
    code, out, err = run_main(["export", "robots/differential.yaml", "--to", "ros2", "--out", f"{folder}/"], capsys)
    assert code == 0 and err == "", err
    assert out == f"wrote: {folder}/differential_ros2.yaml\n"
    params = yaml.safe_load((folder / "differential_ros2.yaml").read_text())["diff_drive_controller"]["ros__parameters"]
    # robots/differential.yaml: wheels at dy = +-0.2 m, a = 0.3 m
    assert (params["wheel_separation"], params["wheel_radius"]) == (0.4, 0.3)
    code, out, err = run_main(["export", "robots/car.yaml", "--to", "ros2", "--out", str(folder)], capsys)
    assert code == 0 and out == f"wrote: {folder}/car_ros2.yaml\n", err  # an existing folder, no slash
    for given in (f"{tmp_path}/new/", f"{tmp_path}/new2/m.yaml"):
        code, out, err = run_main(["export", "robots/mecanum.yaml", "--to", "ros2", "--out", given], capsys)
        assert code == 1 and "cannot be exported" in err, err
    assert sorted(os.listdir(tmp_path)) == ["o_exp"]
