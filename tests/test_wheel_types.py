"""Fixed, steered and castor wheels (docs/design.md, "The model") against hand derivations and
closed forms: Ackermann angles, swerve modules tangent to their circle, the flip rule, a
skid-steer's least-squares turn rate, an offset axle's sideways motion, mobility classes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS
from wheelsim import Kinematics, KinematicsError, load_robot, parse_robot
from wheelsim.kinematics.mobility import mobility
from wheelsim.kinematics.steering import steered_kinematics, steering_angles


def one(text: str) -> Kinematics:
    return Kinematics.of(parse_robot("name: r\nwheels:\n" + text))


@pytest.mark.parametrize("theta", [0.0, 30.0, 90.0, -135.0])
def test_fixed_wheel_rows_by_hand(theta: float) -> None:
    """Rolling: a omega = xdot_c; sliding: ydot_c = 0; both rows divided by a."""
    a, dx, dy = 0.08, 0.25, -0.1
    kin = one(f"  - {{name: w, type: fixed, a: {a}, theta: {theta}, dx: {dx}, dy: {dy}}}\n")
    c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
    # xdot_c = c (u - r dy) + s (v + r dx); ydot_c = -s (u - r dy) + c (v + r dx)
    np.testing.assert_allclose(kin.M, [[c / a, s / a, (-c * dy + s * dx) / a]], atol=1e-12)
    np.testing.assert_allclose(kin.S, [[-s / a, c / a, (s * dy + c * dx) / a]], atol=1e-12)


def test_passive_and_castor_wheels_add_no_rolling_row() -> None:
    kin = one("  - {name: l, type: fixed, a: 0.1, dx: 0, dy: 0.2}\n"
              "  - {name: p, type: fixed, driven: false, a: 0.1, dx: 0.3, dy: 0}\n"
              "  - {name: c, type: castor, a: 0.03, dx: -0.3, dy: 0, d: 0.04}\n")
    assert kin.wheels == ("l",) and kin.sliding_wheels == ("l", "p")
    assert kin.M.shape == (1, 3) and kin.S.shape == (2, 3)


def test_roller_robot_is_unchanged_by_the_sliding_machinery() -> None:
    kin = Kinematics.of(load_robot(ROBOTS / "mecanum.yaml"))
    assert kin.S.shape == (0, 3)
    np.testing.assert_allclose(kin.W, np.linalg.pinv(kin.M), atol=1e-14)


def test_ackermann_angles_are_the_closed_form() -> None:
    car = load_robot(ROBOTS / "car.yaml")
    L, track, a = 0.3, 0.2, 0.05
    for u, r in [(1.0, 2.0), (0.5, -0.8), (2.0, 0.3)]:
        R = u / r
        kin, steer = steered_kinematics(car, np.array([u, 0, r]))
        np.testing.assert_allclose(steer, [math.atan(L / (R - track / 2)), math.atan(L / (R + track / 2))],
                                   atol=1e-12)
        np.testing.assert_allclose(kin.inverse(np.array([u, 0, r])), [(u - r * track / 2) / a, (u + r * track / 2) / a],
                                   atol=1e-12)


def test_car_cannot_move_sideways() -> None:
    kin, _ = steered_kinematics(load_robot(ROBOTS / "car.yaml"), np.array([0.0, 1.0, 0.0]))
    with pytest.raises(KinematicsError, match="slide sideways"):
        kin.inverse(np.array([0.0, 1.0, 0.0]))


def test_swerve_rotating_in_place_is_tangent() -> None:
    swerve = load_robot(ROBOTS / "swerve.yaml")
    w = swerve.arrays()
    kin, steer = steered_kinematics(swerve, np.array([0.0, 0.0, 1.0]))
    # Each module's drive axis is perpendicular to its position vector (up to a flip).
    np.testing.assert_allclose(np.cos(steer) * w.dx + np.sin(steer) * w.dy, 0, atol=1e-12)
    omega = kin.inverse(np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(np.abs(omega), math.hypot(0.25, 0.25) / 0.05, atol=1e-12)
    twist, slip, side = kin.forward(omega)
    np.testing.assert_allclose(twist, [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(side, 0, atol=1e-12)


def test_flip_rule() -> None:
    """Driving backwards does not turn a module by 180 degrees: it reverses the wheel."""
    swerve = load_robot(ROBOTS / "swerve.yaml")
    kin, steer = steered_kinematics(swerve, np.array([-1.0, 0.0, 0.0]))
    np.testing.assert_allclose(steer, 0, atol=1e-12)
    np.testing.assert_allclose(kin.inverse(np.array([-1.0, 0.0, 0.0])), -20, atol=1e-12)
    # From 80 degrees a twist asking for -80 turns to 100 (20 degrees) and reverses.
    w = swerve.arrays()
    steer = steering_angles(w, np.array([math.cos(math.radians(-80)), math.sin(math.radians(-80)), 0]),
                            np.full(4, math.radians(80)))
    np.testing.assert_allclose(np.degrees(steer), 100, atol=1e-9)
    # A standing module keeps its angle.
    np.testing.assert_allclose(steering_angles(w, np.zeros(3), np.full(4, 0.7)), 0.7)


def test_flip_rule_over_a_sequence_never_turns_more_than_90_degrees() -> None:
    w = load_robot(ROBOTS / "swerve.yaml").arrays()
    heading = np.linspace(0, 4 * math.pi, 400)
    twists = np.stack([np.cos(heading), np.sin(heading), np.zeros_like(heading)], axis=1)
    twists[100:120] = 0.0  # standing still keeps the angle
    steer = steering_angles(w, twists)
    assert np.all(np.abs(np.diff(steer, axis=0)) <= math.pi / 2 + 1e-12)
    np.testing.assert_allclose(steer[100:120], np.broadcast_to(steer[99], (20, 4)), atol=1e-12)


def test_skid_steer_turn_rate_is_the_least_squares_closed_form() -> None:
    """Minimising all rolling and sliding residuals: r = a d (wR - wL) / (2 (d^2 + l^2)), v = 0."""
    kin = Kinematics.of(load_robot(ROBOTS / "skid_steer_fixed.yaml"))
    a, l, d = 0.1, 0.2, 0.25
    wl, wr = 2.0, 5.0
    twist, slip, side = kin.forward(np.array([wl, wl, wr, wr]))
    np.testing.assert_allclose(twist, [a * (wl + wr) / 2, 0, a * d * (wr - wl) / (2 * (d**2 + l**2))], atol=1e-12)
    assert np.abs(side).max() > 0.1  # it turns only by skidding, and says so


def test_offset_axle_moves_the_origin_sideways() -> None:
    """Axle 0.15 m behind the origin: no side slip at the wheels means v = 0.15 r."""
    kin = Kinematics.of(load_robot(ROBOTS / "differential_offset.yaml"))
    a, d = 0.1, 0.2
    wl, wr = 1.0, 3.0
    r = a * (wr - wl) / (2 * d)
    twist, slip, side = kin.forward(np.array([wl, wr]))
    np.testing.assert_allclose(twist, [a * (wl + wr) / 2, 0.15 * r, r], atol=1e-12)
    np.testing.assert_allclose(side, 0, atol=1e-12)
    np.testing.assert_allclose(slip, 0, atol=1e-12)


@pytest.mark.parametrize("name,cls", [
    ("mecanum", (3, 0)), ("mecanum_x", (3, 0)), ("omni3", (3, 0)), ("omni4", (3, 0)),
    ("differential", (3, 0)),          # the seed's model: rollers with phi = 0 slide freely
    ("differential_offset", (2, 0)), ("differential_castor", (2, 0)),
    ("car", (1, 1)), ("swerve", (1, 2)), ("skid_steer_fixed", (1, 0)),
])
def test_mobility_classes(name: str, cls: tuple[int, int]) -> None:
    mob = mobility(load_robot(ROBOTS / f"{name}.yaml"))
    assert (mob.mobility, mob.steerability) == cls


def test_validation_knows_each_types_fields() -> None:
    from wheelsim import RobotFileError
    with pytest.raises(RobotFileError, match="phi"):
        parse_robot("name: r\nwheels: [{name: w, type: fixed, a: 1, dx: 0, dy: 0, phi: 10}]")
    with pytest.raises(RobotFileError, match="wheels\\[0\\].d"):
        parse_robot("name: r\nwheels: [{name: w, type: castor, a: 1, dx: 0, dy: 0}]")
    with pytest.raises(RobotFileError, match="only castors"):
        parse_robot("name: r\nwheels: [{name: w, a: 1, dx: 0, dy: 0, d: 0.1}]")


# Steering and castors through simulate -----------------------------------------------------

def test_castor_swivel_matches_a_fine_reference() -> None:
    """The prefix-product Moebius flow against RK4 at 50 substeps per step, written out here."""
    from wheelsim.kinematics.castor import castor_swivel
    w = load_robot(ROBOTS / "differential_castor.yaml").arrays()
    n, dt = 300, 0.02
    t = np.arange(n) * dt
    twist = np.stack([0.3 + 0.2 * np.sin(t), 0 * t, 1.5 * np.cos(2 * t)], axis=1)
    got = castor_swivel(w, twist, dt, np.array([2.5]))[:, 0]
    dx, dy, d = -0.3, 0.0, 0.04
    s, ref = 2.5, [2.5]
    def swivel_rate(x: float, vx: float, vy: float, r: float) -> float:
        return (-vx * math.sin(x) + vy * math.cos(x)) / d - r

    for u, v, r in twist:
        vx, vy = u - r * dy, v + r * dx
        h = dt / 50
        for _ in range(50):
            k1 = swivel_rate(s, vx, vy, r)
            k2 = swivel_rate(s + h / 2 * k1, vx, vy, r)
            k3 = swivel_rate(s + h / 2 * k2, vx, vy, r)
            k4 = swivel_rate(s + h * k3, vx, vy, r)
            s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ref.append(s)
    np.testing.assert_allclose(got, ref, atol=1e-9)


def test_castor_settles_behind_its_axis_when_driving_straight() -> None:
    """Driving forward, a castor turned sideways swings round to trail: sigma -> 0."""
    from wheelsim.kinematics.castor import castor_swivel
    w = load_robot(ROBOTS / "differential_castor.yaml").arrays()
    sigma = castor_swivel(w, np.tile([0.5, 0, 0], (400, 1)), 0.01, np.array([1.5]))
    assert abs(sigma[-1, 0]) < 1e-6 and abs(sigma[0, 0] - 1.5) < 1e-15


def test_castor_robot_trajectory_has_swivel_column(tmp_path) -> None:
    from wheelsim import read_csv, simulate, write_csv
    traj = simulate(load_robot(ROBOTS / "differential_castor.yaml"), omega=[1.0, 2.0], duration=2.0)
    assert traj.castor_wheels == ("castor",) and traj.swivel.shape == (21, 1)
    write_csv(traj, tmp_path / "c.csv")
    assert (tmp_path / "c.csv").read_text().splitlines()[0].endswith(",swivel_castor")
    back = read_csv(tmp_path / "c.csv", "differential_castor")
    np.testing.assert_array_equal(back.swivel, traj.swivel)


def test_swerve_steered_by_omega_and_steer() -> None:
    """All modules at 30 degrees, 10 rad/s, a = 0.05: (u, v) = 0.5 (cos 30, sin 30) m/s, r = 0."""
    from wheelsim import simulate
    traj = simulate(load_robot(ROBOTS / "swerve.yaml"), omega=[10.0] * 4, steer=[math.radians(30)] * 4,
                    duration=1.0)
    np.testing.assert_allclose(traj.twist[0], [0.5 * math.cos(math.radians(30)), 0.5 * math.sin(math.radians(30)), 0],
                               atol=1e-12)
    np.testing.assert_allclose(traj.pose[-1], [0.5 * math.cos(math.radians(30)), 0.25, 0], atol=1e-12)
    np.testing.assert_allclose(traj.steer, math.radians(30))
    np.testing.assert_allclose(traj.side_slip, 0, atol=1e-12)


def test_swerve_per_step_twists_steer_every_step() -> None:
    from wheelsim import simulate
    n = 50
    heading = np.linspace(0, math.pi, n)
    twists = np.stack([0.4 * np.cos(heading), 0.4 * np.sin(heading), np.zeros(n)], axis=1)
    traj = simulate(load_robot(ROBOTS / "swerve.yaml"), twist=twists, dt=0.1)
    # a module never turns more than 90 degrees in one step, and each drives along its velocity
    assert np.all(np.abs(np.diff(traj.steer, axis=0)) <= math.pi / 2 + 1e-12)
    speed = np.abs(traj.omega[:-1]) * 0.05
    np.testing.assert_allclose(speed, 0.4, atol=1e-12)
    np.testing.assert_allclose(traj.side_slip, 0, atol=1e-12)


def test_car_schedule_with_steer_segments(tmp_path) -> None:
    """Rear wheels at the Ackermann speeds and front wheels at the Ackermann angles for R = 0.5 m
    roll without slip and turn at u / R."""
    from wheelsim import simulate
    L, track, a, u, R = 0.3, 0.2, 0.05, 0.5, 0.5
    wl, wr = u * (R - track / 2) / R / a, u * (R + track / 2) / R / a
    dl, dr = math.degrees(math.atan(L / (R - track / 2))), math.degrees(math.atan(L / (R + track / 2)))
    (tmp_path / "s.yaml").write_text(f"- {{duration: 1.0, omega: [{wl!r}, {wr!r}], steer: [{dl!r}, {dr!r}]}}\n"
                                     f"- {{duration: 1.0, twist: [0.5, 0, 0]}}\n")
    traj = simulate(load_robot(ROBOTS / "car.yaml"), schedule=tmp_path / "s.yaml")
    np.testing.assert_allclose(traj.twist[0], [u, 0, u / R], atol=1e-12)
    np.testing.assert_allclose(traj.side_slip, 0, atol=1e-12)
    np.testing.assert_allclose(np.degrees(traj.steer[5]), [dl, dr], atol=1e-9)
    np.testing.assert_allclose(traj.steer[-1], 0, atol=1e-12)  # straight again in the twist segment


def test_steer_columns_in_a_csv_schedule(tmp_path) -> None:
    from wheelsim import simulate
    (tmp_path / "s.csv").write_text("t,rear_left,rear_right,steer_front_left,steer_front_right\n"
                                    "0,10,10,0,0\n1,10,10,0,0\n")
    traj = simulate(load_robot(ROBOTS / "car.yaml"), schedule=tmp_path / "s.csv")
    np.testing.assert_allclose(traj.pose[-1], [0.5, 0, 0], atol=1e-12)
    from wheelsim import ScheduleError
    (tmp_path / "bad.csv").write_text("t,rear_left,rear_right,steer_rear_left\n0,1,1,0\n1,1,1,0\n")
    with pytest.raises(ScheduleError, match="steer_rear_left"):
        simulate(load_robot(ROBOTS / "car.yaml"), schedule=tmp_path / "bad.csv")


def test_run_steer_option_through_the_cli(tmp_path) -> None:
    from tests.cli_helpers import wheelsim
    result = wheelsim("run", str(ROBOTS / "swerve.yaml"), "--omega", "10,10,10,10", "--steer", "90,90,90,90",
                      "--duration", "1", "--no-png", "--no-gif", "--json", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    import json
    np.testing.assert_allclose(json.loads(result.stdout)["final_pose"], [0, 0.5, 0], atol=1e-12)
    bad = wheelsim("run", str(ROBOTS / "mecanum.yaml"), "--omega", "1,1,1,1", "--steer", "10",
                   "--no-png", "--no-gif", "--out", str(tmp_path))
    assert bad.returncode == 1 and "--steer" in bad.stderr and "Traceback" not in bad.stderr


# Measured skid-steer models ----------------------------------------------------------------

def skid(model: str) -> Kinematics:
    return Kinematics.of(parse_robot(
        f"name: s\nskid: {model}\nwheels:\n"
        "  - {name: fl, type: fixed, a: 0.1, dx: 0.2, dy: 0.25}\n  - {name: rl, type: fixed, a: 0.1, dx: -0.2, dy: 0.25}\n"
        "  - {name: rr, type: fixed, a: 0.1, dx: -0.2, dy: -0.25}\n  - {name: fr, type: fixed, a: 0.1, dx: 0.2, dy: -0.25}\n"))


def test_track_factor_is_a_wider_differential_drive() -> None:
    """ros2_controllers: r = (v_R - v_L) / (wheel_separation * multiplier), u = (v_L + v_R) / 2."""
    kin = skid("{track_factor: 1.5}")
    wl, wr, a, track = 2.0, 5.0, 0.1, 0.5
    twist, slip, side = kin.forward(np.array([wl, wl, wr, wr]))
    np.testing.assert_allclose(twist, [a * (wl + wr) / 2, 0, a * (wr - wl) / (1.5 * track)], atol=1e-12)
    np.testing.assert_allclose(slip, 0, atol=1e-12)
    assert np.abs(side).max() > 0  # it still skids, and says so
    np.testing.assert_allclose(kin.inverse(twist), [wl, wl, wr, wr], atol=1e-12)


def test_icr_model_of_mandow() -> None:
    """Tracks' ICRs at y_l = 0.4, y_r = -0.3, x = 0.05: v_L = u - r y_l, v_R = u - r y_r, v = -x r."""
    kin = skid("{y_left: 0.4, y_right: -0.3, x_icr: 0.05}")
    vl, vr = 0.2, 0.5
    r = (vr - vl) / 0.7
    u = (vr * 0.4 - vl * -0.3) / 0.7
    np.testing.assert_allclose(kin.forward(np.array([vl, vl, vr, vr]) / 0.1)[0], [u, -0.05 * r, r], atol=1e-12)
    assert u - r * 0.4 == pytest.approx(vl) and u - r * -0.3 == pytest.approx(vr)


def test_least_squares_skid_steer_is_track_factor_d2_plus_l2_over_d2() -> None:
    np.testing.assert_allclose(skid("{track_factor: 1.64}").W,
                               Kinematics.of(load_robot(ROBOTS / "skid_steer_fixed.yaml")).W, atol=1e-12)


@pytest.mark.parametrize("model,needle", [
    ("{track_factor: 1.5, y_left: 0.3, y_right: -0.3}", "either track_factor"),
    ("{y_left: 0.3}", "both needed"),
    ("{y_left: -0.3, y_right: 0.3}", "y_left > y_right"),
    ("{track_factor: 0}", "greater than"),
])
def test_skid_model_validation(model: str, needle: str) -> None:
    from wheelsim import RobotFileError
    with pytest.raises(RobotFileError, match=needle):
        skid(model)
    with pytest.raises(RobotFileError, match="both sides"):
        parse_robot("name: s\nskid: {track_factor: 1.5}\nwheels: [{name: w, type: fixed, a: 0.1, dx: 0, dy: 0.2}]")
