"""``wheelsim follow``: controllers, limits in the loop, paths.

Geometry is checked against the path itself (distance from a circle's centre, from a
square's sides), computed here, not against the controller's own cross-track numbers.
"""

from __future__ import annotations

import json
import math
from pathlib import Path as FsPath

import numpy as np
import pytest

from tests.cli_helpers import ROOT, assert_clean_refusal, wheelsim
from wheelsim import simulate
from wheelsim.errors import KinematicsError, OptionError, PathFileError
from wheelsim.follow.loop import _step, _Wheels, follow
from wheelsim.follow.path import load_path, make_path
from wheelsim.kinematics.drive import Drive
from wheelsim.kinematics.jacobian import Kinematics
from wheelsim.kinematics.limits import Limits
from wheelsim.kinematics.steering import steering_angles
from wheelsim.model.robotfile import parse_robot
from wheelsim.output.csvfile import read_csv
from wheelsim.simulation.integrate import arc

DIFF = parse_robot("""\
name: diff
wheels:
  - {name: left,  type: fixed, a: 0.1, dx: 0, dy: 0.2, max_speed: 8}
  - {name: right, type: fixed, a: 0.1, dx: 0, dy: -0.2, max_speed: 8}
""", "<diff>")

X_MECANUM = parse_robot("""\
name: x
wheels:
  - {name: fl, a: 0.05, dx: 0.2,  dy: 0.15,  phi: -45, max_speed: 20, max_accel: 60}
  - {name: fr, a: 0.05, dx: 0.2,  dy: -0.15, phi: 45,  max_speed: 20, max_accel: 60}
  - {name: rl, a: 0.05, dx: -0.2, dy: 0.15,  phi: 45,  max_speed: 20, max_accel: 60}
  - {name: rr, a: 0.05, dx: -0.2, dy: -0.15, phi: -45, max_speed: 20, max_accel: 60}
""", "<x>")

CAR_TEXT = """\
name: car
wheels:
  - {name: rear_left,   type: fixed,   a: 0.05, dx: 0.0, dy: 0.1, max_speed: 20}
  - {name: rear_right,  type: fixed,   a: 0.05, dx: 0.0, dy: -0.1, max_speed: 20}
  - {name: front_left,  type: steered, driven: false, a: 0.05, dx: 0.3, dy: 0.1, max_steer: 30}
  - {name: front_right, type: steered, driven: false, a: 0.05, dx: 0.3, dy: -0.1, max_steer: 30}
"""


def circle(radius: float, points: int = 400, laps: float = 1.0) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi * laps, int(points * laps) + 1)
    return np.stack([radius * np.sin(t), radius * (1 - np.cos(t))], axis=1)  # starts at 0,0 heading +x, centre (0, R)


def test_pure_pursuit_settles_onto_a_circle() -> None:
    R = 1.5
    path = make_path(circle(R, laps=2.0))
    # start 0.3 m off the circle (outside), facing along it
    res = follow(DIFF, path, speed=0.4, lookahead=0.4, initial=(0.0, -0.3, 0.0), dt=0.02)
    assert res.controller == "pure-pursuit" and res.reached
    pose = res.trajectory.pose
    radius = np.hypot(pose[:, 0], pose[:, 1] - R)  # distance from the circle's centre
    assert abs(radius[0] - (R + 0.3)) < 1e-12
    second_lap = res.trajectory.t > res.time / 2
    assert np.max(np.abs(radius[second_lap] - R)) < 2e-3


def square_distance(xy: np.ndarray, side: float) -> np.ndarray:
    """Distance of points from the boundary of the square [0, side]^2."""
    x, y = xy[:, 0], xy[:, 1]
    inside = (x >= 0) & (x <= side) & (y >= 0) & (y <= side)
    to_edge = np.minimum.reduce([np.abs(x), np.abs(x - side), np.abs(y), np.abs(y - side)])
    outside = np.hypot(np.maximum(0, np.maximum(-x, x - side)), np.maximum(0, np.maximum(-y, y - side)))
    return np.where(inside, to_edge, outside)


def test_holonomic_robot_follows_a_square_keeping_psi(tmp_path: FsPath) -> None:
    file = tmp_path / "square.yaml"
    file.write_text("- [0, 0, 30]\n- [2, 0, 30]\n- {x: 2, y: 2, psi: 30}\n- [0, 2, 30]\n- [0, 0, 30]\n")
    path = load_path(file)
    assert path.psi == pytest.approx(np.full(5, math.radians(30)))
    res = follow(X_MECANUM, path, speed=0.4, tolerance=0.02)
    assert res.controller == "pose" and res.reached
    pose = res.trajectory.pose
    assert np.max(np.abs(np.degrees(pose[:, 2]) - 30.0)) < 1e-9  # starts at psi 30 and never turns
    # started facing 0 instead, it turns to the asked 30 degrees and keeps them round the corners
    turned = follow(X_MECANUM, path, speed=0.4, tolerance=0.02, initial=(0.0, 0.0, 0.0))
    late = turned.trajectory.t > 3.0
    assert turned.reached and np.max(np.abs(np.degrees(turned.trajectory.pose[late, 2]) - 30.0)) < 0.5
    # on the square within a few centimetres (sharp corners: the robot rounds them slightly)
    assert np.max(square_distance(pose[:, :2], 2.0)) < 0.05
    # the motor limits hold at every step, and max_accel slews: |delta omega| <= 60 dt
    omega = res.trajectory.omega
    assert np.max(np.abs(omega)) <= 20 + 1e-9
    assert np.max(np.abs(np.diff(omega, axis=0))) <= 60 * 0.01 + 1e-9


def test_a_closed_path_returns_to_the_start(tmp_path: FsPath) -> None:
    path = load_path(ROOT / "paths" / "figure8.csv")
    assert path.closed
    for robot in (DIFF, X_MECANUM):
        res = follow(robot, path, speed=0.5, tolerance=0.05)
        assert res.reached
        end = res.trajectory.pose[-1, :2]
        assert math.dist(end, path.xy[0]) <= 0.05
        assert res.trajectory.distance > 0.9 * path.length  # it went round, not stopped at the start


def test_a_path_that_retraces_itself_is_followed_through_its_cusps() -> None:
    """Out along x, back, and out again: on the overlapping legs the nearest path point is
    as near on the leg behind as on the leg ahead, and progress must take the one ahead."""
    path = make_path(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 0.0]]), None, "<retrace>")
    res = follow(X_MECANUM, path, speed=0.5, tolerance=0.05)
    assert res.reached
    x = res.trajectory.pose[:, 0]
    assert np.max(x) > 0.95 and np.min(x[np.argmax(x > 0.95):]) < 0.05  # went out to x = 1 and came back to 0
    assert res.trajectory.distance > 0.9 * path.length and res.time < 3 * path.length / 0.5


def test_a_lookahead_shorter_than_one_step_is_refused() -> None:
    path = load_path(ROOT / "paths" / "figure8.csv")
    with pytest.raises(OptionError, match="lookahead") as caught:
        follow(DIFF, path, speed=0.5, lookahead=1e-9, dt=0.01)
    assert caught.value.source == "lookahead" and "0.005" in caught.value.message


def test_car_refuses_a_corner_tighter_than_its_minimum_radius(tmp_path: FsPath) -> None:
    car = parse_robot(CAR_TEXT, "<car>")
    square = make_path([[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]], source="square")
    with pytest.raises(KinematicsError) as err:
        follow(car, square, lookahead=0.5)
    # R_min = 0.3 / tan 30 deg + 0.1 = 0.6196 m; a right-angle corner at lookahead 0.5 m asks for 0.5 / sqrt(2)
    assert "0.62 m" in str(err.value) and "0.354 m" in str(err.value), str(err.value)
    # with a lookahead of sqrt(2) R_min or more the corner is a turn it can make
    res = follow(car, square, lookahead=0.9)
    assert res.reached and res.min_radius == pytest.approx(0.3 / math.tan(math.radians(30)) + 0.1)
    steer = np.degrees(res.trajectory.steer)
    assert np.max(np.abs((steer + 90) % 180 - 90)) <= 30 + 1e-9


def hand_arc(pose: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """The pose a held body twist reaches in dt, in the textbook (sin th / th, (1 - cos th) / th)
    form (Lynch & Park, Modern Robotics, eq. 13.35), not the mid-step chord form the code uses."""
    x, y, psi = pose
    u, v, r = twist
    th = r * dt
    if abs(th) < 1e-12:
        dxb, dyb = u * dt, v * dt
    else:
        dxb = (u * math.sin(th) + v * (math.cos(th) - 1)) / r
        dyb = (u * (1 - math.cos(th)) + v * math.sin(th)) / r
    c, s = math.cos(psi), math.sin(psi)
    return np.array([x + c * dxb - s * dyb, y + s * dxb + c * dyb, psi + th])


def test_written_poses_are_exact_arcs_of_the_applied_twists_and_the_poses_the_loop_saw() -> None:
    R = 1.0
    res = follow(DIFF, make_path(circle(R)), speed=0.5)
    traj = res.trajectory
    dt = float(traj.t[1] - traj.t[0])
    arcs = np.array([hand_arc(traj.pose[k], traj.twist[k], dt) for k in range(traj.steps)])
    np.testing.assert_allclose(traj.pose[1:], arcs, rtol=0, atol=1e-12)
    # the controller measured its cross-track error from the poses its own step reached: from the
    # written poses it is the distance to the path's polyline, left positive (computed here)
    xy = make_path(circle(R)).xy
    a, d = xy[:-1], np.diff(xy, axis=0)
    rel = traj.pose[:, None, :2] - a[None]
    f = np.clip(np.einsum("kij,ij->ki", rel, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    gap = rel - f[..., None] * d[None]
    dist = np.hypot(gap[..., 0], gap[..., 1])
    j = np.argmin(dist, axis=1)
    k = np.arange(len(j))
    side = np.sign(d[j, 0] * gap[k, j, 1] - d[j, 1] * gap[k, j, 0])
    np.testing.assert_allclose(res.cross_track, side * dist[k, j], rtol=0, atol=1e-9)
    assert np.max(np.abs(res.cross_track)) > 1e-3  # not trivially zero


def test_the_loop_step_is_integrate_s_arc_to_the_bit() -> None:
    rng = np.random.default_rng(7)
    for _ in range(2000):
        pose = rng.normal(size=3) * (3.0, 3.0, 10.0)
        twist = rng.normal(size=3) * (1.0, 1.0, float(rng.choice([0.0, 1e-9, 1e-3, 1.0, 30.0])))
        dt = float(rng.choice([0.01, 0.02, 0.1]))
        assert _step(*pose, *twist, dt) == tuple(arc(twist, np.array([dt]), pose)[0])


SWERVE_60 = parse_robot("""\
name: swerve60
wheels:
""" + "".join(f"  - {{name: m{i}, type: steered, a: 0.05, dx: {dx}, dy: {dy}, theta: 60, max_steer: 45}}\n"
              for i, (dx, dy) in enumerate(((0.25, 0.25), (0.25, -0.25), (-0.25, 0.25), (-0.25, -0.25)))), "<swerve60>")
"""Swerve modules at rest at 60 degrees, steering +-45 about it: at such a rest angle rounding
``steer - delta + delta`` moves about a fifth of the angles within the limit by one ulp."""


def test_steering_within_max_steer_is_not_touched_and_the_twist_is_the_one_asked() -> None:
    """Steering inside max_steer is not clipped: the angle comes out as the flip rule gave it, bit
    for bit, and the step is exact: its twist is the controller's own (no least squares)."""
    rng = np.random.default_rng(3)
    heading = np.radians(rng.uniform(40.0, 80.0, 3000))
    speed = rng.uniform(0.1, 0.8, 3000)
    zetas = np.stack([speed * np.cos(heading), speed * np.sin(heading), rng.uniform(-0.2, 0.2, 3000)], axis=1)
    w = SWERVE_60.arrays()
    # module i's contact velocity (u - r dy, v + r dx) points within 45 degrees of 60: not clipped
    angles = np.arctan2(zetas[:, 1:2] + zetas[:, 2:3] * w.dx, zetas[:, 0:1] - zetas[:, 2:3] * w.dy)
    zetas = zetas[np.all(np.abs(angles - math.radians(60)) < math.radians(40), axis=1)]
    assert len(zetas) > 1500
    wheels = _Wheels(SWERVE_60, Kinematics.of(SWERVE_60), Limits.of(SWERVE_60), 0.01)
    command, omega = np.empty(4), np.empty(4)
    for zeta in zetas:
        before = wheels.steer.copy()
        applied, scaled = wheels.step(zeta, command, omega)
        assert not scaled
        assert np.array_equal(wheels.steer, steering_angles(w, zeta, before))
        assert np.array_equal(applied, zeta)
    # end to end, along an arc whose direction turns from 20 to 100 degrees (the heading held at
    # 0, so the modules sweep 20..100 degrees, inside 60 +- 45): every steering angle recorded is
    # the flip rule of the twist recorded, bit for bit, and atan2(v + r dx, u - r dy) to round-off
    tau = np.radians(np.linspace(20.0, 100.0, 200))
    bend = make_path(1.5 * np.stack([np.sin(tau) - np.sin(tau[0]), np.cos(tau[0]) - np.cos(tau)], axis=1))
    tr = follow(SWERVE_60, bend, speed=0.4, initial=(0.0, 0.0, 0.0)).trajectory
    flip = np.array([steering_angles(w, tr.twist[k], tr.steer[k - 1] if k else np.full(4, math.pi / 3))
                     for k in range(tr.steps)])
    assert np.array_equal(tr.steer[:-1], flip)
    z = tr.twist[:-1]
    hand = np.arctan2(z[:, 1:2] + z[:, 2:3] * w.dx, z[:, 0:1] - z[:, 2:3] * w.dy)
    np.testing.assert_allclose(tr.steer[:-1], hand, rtol=0, atol=1e-12)
    assert np.degrees(np.ptp(tr.steer)) > 60  # it steered through most of the range


def test_where_the_wheels_lag_the_twist_is_the_simulator_s_forward_kinematics() -> None:
    """From rest, max_accel holds a swerve's first step to a fraction f = max_accel dt / max|omega|
    of the wheel speeds asked; the modules are already turned along the twist, so the wheels make
    f zeta (hand-derived), and the twist applied is Drive.twist_of of them (run's forward map)."""
    text = (ROOT / "robots" / "swerve.yaml").read_text()  # max_accel 200 rad/s^2; steering not rate-limited here
    swerve = parse_robot(text.replace(", max_steer_rate: 1780", ""), "<swerve>")
    assert "max_steer_rate" not in swerve.model_dump_json() or not np.isfinite(Limits.of(swerve).max_steer_rate).any()
    dt = 0.01
    drive = Drive(swerve)
    rng = np.random.default_rng(5)
    for _ in range(200):
        zeta = rng.uniform(-1.0, 1.0, 3) * (0.8, 0.8, 2.0)
        wheels = _Wheels(swerve, Kinematics.of(swerve), Limits.of(swerve), dt)
        command, omega = np.empty(4), np.empty(4)
        applied, _ = wheels.step(zeta, command, omega)
        f = 200 * dt / np.max(np.abs(command))
        assert f < 1
        np.testing.assert_allclose(applied, f * zeta, rtol=1e-12, atol=1e-15)
        assert np.array_equal(applied, drive.twist_of(omega[None], wheels.steer[None])[0])


CASTOR_TEXT = """\
name: dc
wheels:
  - {name: left,   type: fixed,  a: 0.1,  dx: 0.0,  dy: 0.2, max_speed: 20.9, max_accel: 40}
  - {name: right,  type: fixed,  a: 0.1,  dx: 0.0,  dy: -0.2, max_speed: 20.9, max_accel: 40}
  - {name: castor, type: castor, a: 0.03, dx: -0.3, dy: 0.0, d: 0.04, theta: 90}
"""


def test_follow_writes_the_castor_swivel_as_run_does() -> None:
    """A castor trailing d behind its axis obeys sigma' = (v_p . e_perp(sigma)) / d - r with
    v_p = (u - r dy, v + r dx) its axis's velocity (docs/design.md; README, Castors).
    Straight (r = v = 0): sigma' = -u sin(sigma) / d, so tan(sigma / 2) = tan(sigma_0 / 2) exp(-s / d)
    with s the distance driven, whatever u(t) was. On a steady turn it settles where sigma' = 0:
    |v_p| sin(beta - sigma) = r d, sigma = beta - asin(r d / |v_p|), beta = atan2(v + r dx, u - r dy);
    only a castor with d = 0 points along its axis's velocity, sigma = beta."""
    dc = parse_robot(CASTOR_TEXT, "<dc>")
    straight = follow(dc, make_path([[0, 0], [1, 0]]), speed=0.5, lookahead=0.3).trajectory
    assert straight.castor_wheels == ("castor",) and "swivel_castor" in straight.columns()
    assert np.all(straight.twist[:, 1:] == 0)  # the premise: a straight run, no turn
    s = straight.pose[:, 0]
    sigma = 2 * np.arctan(math.tan(math.radians(90) / 2) * np.exp(-s / 0.04))
    np.testing.assert_allclose(straight.swivel[:, 0], sigma, rtol=0, atol=1e-9)
    assert straight.swivel[0, 0] == pytest.approx(math.pi / 2) and abs(straight.swivel[-1, 0]) < 1e-6
    # a turn: settled on a circle of 1.5 m, at the steady angle of the twist of the moment
    turn = follow(dc, make_path(circle(1.5, laps=1.0)), speed=0.5).trajectory
    late = turn.t > 5.0
    u, v, r = (turn.twist[late, j] for j in range(3))
    vpx, vpy = u - r * 0.0, v + r * (-0.3)
    steady = np.arctan2(vpy, vpx) - np.arcsin(r * 0.04 / np.hypot(vpx, vpy))
    swivel = (turn.swivel[late, 0] + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(swivel - steady)) < 2e-3
    assert np.min(np.abs(np.arcsin(r * 0.04 / np.hypot(vpx, vpy)))) > 0.01  # d's share is resolved
    # with d = 0 the castor points along v_p at once: sigma_k+1 = beta of step k's twist
    zero = follow(parse_robot(CASTOR_TEXT.replace("d: 0.04", "d: 0"), "<dc0>"), make_path(circle(1.5)),
                  speed=0.5).trajectory
    u, v, r = (zero.twist[:-1, j] for j in range(3))
    beta = np.arctan2(v + r * (-0.3), u - r * 0.0)
    gap = (zero.swivel[1:, 0] - beta + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(gap, 0.0, atol=1e-12)


def test_follow_s_trajectory_is_run_s_of_the_wheel_speeds_and_steering_it_applied() -> None:
    """The same columns as run for the same robot, and the same numbers as simulate() of the
    wheel speeds and steering angles follow applied (a second path: run's plan and integrator),
    on the limit-free twin of each robot (follow already applied the limits)."""
    import re

    for name, path, kw in (("swerve", "figure8.csv", {}), ("car", "square.yaml", {"lookahead": 0.9}),
                           ("differential_castor", "slalom.csv", {})):
        text = (ROOT / "robots" / f"{name}.yaml").read_text()
        robot = parse_robot(text, name)
        free = parse_robot(re.sub(r",\s*max_\w+:\s*[-\d.e]+", "", text), name)
        assert not Limits.of(free).any
        tr = follow(robot, load_path(ROOT / "paths" / path), speed=0.5, **kw).trajectory
        ref = simulate(free, omega=tr.omega[:-1], steer=None if tr.steer is None else tr.steer[:-1],
                       dt=float(tr.t[1] - tr.t[0]), initial=tr.pose[0])
        assert [c for c in tr.columns() if not c.startswith("cmd_")] == ref.columns(), name
        for field in ("twist", "pose", "slip", "side_slip", "steer", "swivel"):
            a, b = getattr(tr, field), getattr(ref, field)
            assert (a is None) == (b is None), (name, field)
            if a is not None:
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-9, err_msg=f"{name} {field}")


def test_follow_names_wheel_kinds_by_the_enum_not_by_strings() -> None:
    """Wheel kinds are WheelKind members and WheelArrays masks; a string compared with a kind
    (``== "steered"``) would silently never match after a rename."""
    import re

    for file in sorted((ROOT / "wheelsim" / "follow").glob("*.py")):
        text = file.read_text()
        found = re.findall(r"""[=!]=\s*["'](?:roller|fixed|steered|castor)["']|["'](?:roller|fixed|steered|castor)["']\s*[=!]=""", text)
        assert not found, (file.name, found)


def test_commands_the_limits_changed_are_kept_as_run_keeps_them() -> None:
    """Asked for 1.2 m/s with 0.8 m/s wheels (max_speed 8 rad/s x a 0.1 m), every step's
    wheel speeds are desaturated: the Trajectory keeps what the controller asked (cmd_
    columns, the limited bands in the pictures), parallel to what the wheels did and beyond
    the limit, while the wheels sit at it. Within the limits there are no commands."""
    fast = follow(DIFF, make_path(circle(2.0)), speed=1.2, duration=3.0).trajectory
    assert fast.command is not None and fast.command.shape == fast.omega.shape
    asked, done = fast.command[:-1], fast.omega[:-1]
    np.testing.assert_allclose(np.max(np.abs(done), axis=1), 8.0, rtol=1e-12)
    assert np.all(np.max(np.abs(asked), axis=1) > 8.0)
    np.testing.assert_allclose(asked[:, 0] * done[:, 1] - asked[:, 1] * done[:, 0], 0.0, atol=1e-9)
    assert "cmd_left" in fast.columns()
    slow = follow(DIFF, make_path(circle(2.0)), speed=0.5, duration=3.0).trajectory
    assert slow.command is None


def test_run_csv_is_a_path_and_errors_name_file_and_line(tmp_path: FsPath) -> None:
    result = wheelsim("run", "robots/differential.yaml", "--omega", "1,2", "--duration", "3", "--no-png", "--no-gif",
                      "--csv", str(tmp_path / "run.csv"))
    assert result.returncode == 0, result.stderr
    path = load_path(tmp_path / "run.csv")
    assert len(path.xy) == 31 and path.psi is not None
    bad = tmp_path / "bad.yaml"
    bad.write_text("- [0, 0]\n- [1, x]\n")
    with pytest.raises(PathFileError) as err:
        load_path(bad)
    assert "bad.yaml:2" in str(err.value) and "[1]" in str(err.value)
    nocols = tmp_path / "p.csv"
    nocols.write_text("a,b\n1,2\n")
    with pytest.raises(PathFileError, match="no x and y"):
        load_path(nocols)
    one = tmp_path / "one.csv"
    one.write_text("x,y\n1,1\n1,1\n")
    with pytest.raises(PathFileError, match="two distinct points"):
        load_path(one)


def test_cli_follow_writes_run_outputs_and_json(tmp_path: FsPath) -> None:
    robot = tmp_path / "x.yaml"
    robot.write_text("name: x\nwheels:\n" + "\n".join(
        f"  - {{name: {n}, a: 0.05, dx: {dx}, dy: {dy}, phi: {phi}, max_speed: 20}}"
        for n, dx, dy, phi in (("fl", 0.2, 0.15, -45), ("fr", 0.2, -0.15, 45), ("rl", -0.2, 0.15, 45),
                               ("rr", -0.2, -0.15, -45))) + "\n")
    result = wheelsim("follow", str(robot), "--path", "paths/square.yaml", "--out", str(tmp_path), "--json",
                      "--no-gif", "--dt", "0.02")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["reached"] is True and doc["controller"] == "pose"
    assert 0 < doc["max_cross_track"] < 0.05 and 0 < doc["rms_cross_track"] <= doc["max_cross_track"]
    csv = FsPath(doc["files"]["csv"])
    header = csv.read_text().splitlines()[0].split(",")
    assert header[-4:] == ["ref_x", "ref_y", "ref_psi", "cross_track"]
    traj = read_csv(csv, robot="x")  # plot and animate can read it back
    assert traj.steps == doc["steps"]
    from PIL import Image

    with Image.open(doc["files"]["png"]) as im:
        assert im.size == (1280, 640)
    # a goal not reached in time: said on stderr, reached false
    late = wheelsim("follow", str(robot), "--path", "paths/square.yaml", "--out", str(tmp_path), "--json",
                    "--no-gif", "--no-png", "--duration", "2")
    assert late.returncode == 0 and json.loads(late.stdout)["reached"] is False
    assert "goal not reached within 2 s" in late.stderr


def test_cli_follow_refusals_are_one_line(tmp_path: FsPath) -> None:
    car = tmp_path / "car.yaml"
    car.write_text(CAR_TEXT)
    result = wheelsim("follow", str(car), "--path", "paths/square.yaml", "--out", str(tmp_path), "--lookahead", "0.5")
    assert_clean_refusal(result, 1, "paths/square.yaml", "minimum turning radius")
    assert not any(tmp_path.glob("*.csv"))
    result = wheelsim("follow", str(car), "--path", "paths/square.yaml", "--controller", "pose", "--out", str(tmp_path))
    assert_clean_refusal(result, 1, "--controller", "pose controller")
    result = wheelsim("follow", str(car), "--path", "paths/square.yaml", "--speed", "-1", "--out", str(tmp_path))
    assert_clean_refusal(result, 1, "--speed")
    result = wheelsim("follow", str(car), "--path", str(tmp_path / "missing.csv"), "--out", str(tmp_path))
    assert_clean_refusal(result, 1, "missing.csv", "not found")


def test_follow_outputs_are_one_set_and_never_overwrite_an_input(tmp_path: FsPath, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.cli_helpers import run_main

    path = tmp_path / "square.yaml"
    path.write_bytes((ROOT / "paths" / "square.yaml").read_bytes())
    before = path.read_bytes()
    robot = str(ROOT / "robots" / "mecanum_x.yaml")
    # the CSV, a picture or the page named as the path file (or the robot file): refused
    # before anything is simulated or written, the inputs byte for byte as they were
    for flag, target, what in (("--csv", path, "path"), ("--png", path, "path"), ("--html", path, "path"),
                               ("--html", FsPath(robot), "robot file")):
        code, out, err = run_main(["follow", robot, "--path", str(path), "--out", str(tmp_path / "o"), "--no-gif",
                                   flag, str(target)], capsys)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 1 and out == "" and len(lines) == 1 and lines[0].startswith("wheelsim: error: "), err
        assert str(target) in lines[0] and f"would overwrite the {what}" in lines[0]
        assert path.read_bytes() == before
        assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())  # not even the CSV
    # an output that is a symlink is replaced by a regular file; the link's target is left alone
    (tmp_path / "o").mkdir(exist_ok=True)
    keep = tmp_path / "keep.txt"
    keep.write_text("mine")
    link = tmp_path / "o" / "run.csv"
    link.symlink_to(keep)
    code, out, err = run_main(["follow", robot, "--path", str(path), "--out", str(tmp_path / "o"), "--no-gif",
                               "--no-png", "--csv", str(link), "--dt", "0.05"], capsys)
    assert code == 0, err
    assert not link.is_symlink() and link.read_text().startswith("t,x,y,psi") and keep.read_text() == "mine"
    written = [ln for ln in out.splitlines() if ln.startswith("wrote:")]
    assert len(written) == 1 and written[0].startswith(f"wrote: {link} ")  # one line per file, saying it replaced one


@pytest.mark.parametrize("robot", ["differential", "car"])
def test_pure_pursuit_refuses_a_path_that_turns_back_on_itself(robot: str) -> None:
    """At an exact cusp the lookahead target is straight behind, where 2 y_B / d^2 = 0: the
    differential drove on 10 m past a 1 m path's end, the car 13 m. Refused, naming the cusp."""
    rob = parse_robot((ROOT / "robots" / f"{robot}.yaml").read_text())
    path = make_path(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), None, "cob.csv")
    with pytest.raises(KinematicsError, match=r"turns back on itself near \(1, 0\) m") as info:
        follow(rob, path, speed=0.5)
    assert info.value.source == "cob.csv"
    bend = make_path(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]]), None, "bend")  # 153 degrees: not a cusp
    assert math.degrees(math.pi - math.atan2(0.5, 1.0)) < 170
    if robot == "differential":  # (the car's turning radius refuses this bend on its own)
        assert follow(rob, bend, speed=0.5, lookahead=0.3).reached


def test_a_lookahead_longer_than_the_path_is_refused_and_the_default_never_is() -> None:
    """Every target past the path's end is the goal, so the robot stopped at once ('starts at the
    goal') or crawled; a given lookahead is refused naming it, the default is kept to the path."""
    square = load_path(ROOT / "paths" / "square.yaml")
    with pytest.raises(OptionError, match=r"9 m is longer than the path \(8 m\)") as info:
        follow(DIFF, square, lookahead=9.0)
    assert info.value.source == "lookahead"
    short = make_path(np.array([[0.0, 0.0], [0.3, 0.0]]), None, "short")
    res = follow(DIFF, short, speed=0.5)
    assert res.reached and res.lookahead == 0.3
    with pytest.raises(OptionError, match="more than the default lookahead") as fast:
        follow(DIFF, square, speed=1e9)
    assert fast.value.source == "speed"


def test_a_path_csv_names_a_repeated_column_and_a_value_not_finite(tmp_path: FsPath) -> None:
    for text, words in (("x,x,y\n0,0,0\n1,5,0\n", "column 'x' appears 2 times"), ("x,y\n0,0\n1,nan\n", "y = nan")):
        bad = tmp_path / "p.csv"
        bad.write_text(text)
        with pytest.raises(PathFileError, match=words):
            load_path(bad)


def test_coordinates_too_large_to_resolve_a_step_are_refused() -> None:
    """At 1e15 m float64 numbers are 0.125 m apart (2^-52 x 2^49), while a step of 0.5 m/s x
    0.01 s is 5 mm: the robot stood still and reported nonsense. 1e9 m (1.2e-7 m apart) is fine."""
    far = make_path(np.array([[1e15, 0.0], [1e15 + 2.0, 0.0]]), None, "far.csv")
    with pytest.raises(OptionError, match="0.125 m apart") as info:
        follow(X_MECANUM, far, speed=0.5)
    assert info.value.source == "far.csv" and math.ulp(1e15) == 0.125
    near = make_path(np.array([[1e9, 0.0], [1e9 + 2.0, 0.0]]), None, "near.csv")
    assert follow(X_MECANUM, near, speed=0.5).reached
    with pytest.raises(OptionError) as start:
        follow(X_MECANUM, near, speed=0.5, initial=(1e300, 0.0, 0.0))
    assert start.value.source == "initial"


def test_a_path_too_long_for_the_default_duration_is_blamed_not_the_duration() -> None:
    """No duration given: the default, 3 x 30 km / 0.5 m/s + 10 s = 180,010 s, is 18,001,000 steps of
    0.01 s, over the 2,000,000 allowed; the path (and its fix) is named, not --duration."""
    path = make_path(np.array([[0.0, 0.0], [30_000.0, 0.0]]), None, "p30k.csv")
    with pytest.raises(OptionError, match="takes up to 180010 s .*18,001,000 control steps") as info:
        follow(X_MECANUM, path, speed=0.5)
    assert info.value.source == "p30k.csv"
    with pytest.raises(OptionError) as given:
        follow(X_MECANUM, path, speed=0.5, duration=100_000.0)
    assert given.value.source == "duration"
