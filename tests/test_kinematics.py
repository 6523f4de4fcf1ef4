"""The wheel model against closed forms: the seed's eq. 3.4 and 3.6, hand-derived rows for
rotated wheels, published robots (ros2_controllers, WPILib, Modern Robotics ch. 13), and
properties that hold for every layout."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wheelsim import Kinematics, KinematicsError, analyze, parse_robot
from wheelsim.kinematics.jacobian import roller_rows


def robot(wheels: list[dict], angle_unit: str = "deg", name: str = "r") -> Kinematics:
    rows = "\n".join("  - {" + ", ".join(f"{k}: {v}" for k, v in w.items()) + "}" for w in wheels)
    return Kinematics.of(parse_robot(f"name: {name}\nangle_unit: {angle_unit}\nwheels:\n{rows}\n"))


def seed_mecanum(a: float, d: float, l: float) -> Kinematics:
    """The seed's chapter 3 robot, in its matrices' wheel order and roller signs."""
    return robot([dict(name="w1", a=a, dx=l, dy=d, phi=45), dict(name="w2", a=a, dx=-l, dy=d, phi=-45),
                  dict(name="w3", a=a, dx=-l, dy=-d, phi=45), dict(name="w4", a=a, dx=l, dy=-d, phi=-45)])


DIMENSIONS = [(0.3, 0.2, 0.3), (0.05, 0.15, 0.25), (1.0, 0.5, 0.1), (0.1, 0.3, 0.7)]


@pytest.mark.parametrize("a,d,l", DIMENSIONS)
def test_differential_drive_is_eq_3_4(a: float, d: float, l: float) -> None:
    kin = robot([dict(name="left", a=a, dx=0, dy=d), dict(name="right", a=a, dx=0, dy=-d)])
    W = np.array([[a / 2, a / 2], [0, 0], [-a / (2 * d), a / (2 * d)]])
    np.testing.assert_allclose(kin.W, W, rtol=0, atol=1e-12)
    np.testing.assert_allclose(kin.M, [[1 / a, 0, -d / a], [1 / a, 0, d / a]], atol=1e-12)


@pytest.mark.parametrize("a,d,l", DIMENSIONS)
def test_seed_mecanum_is_eq_3_5_and_3_6(a: float, d: float, l: float) -> None:
    kin = seed_mecanum(a, d, l)
    M = np.array([[1, 1, -d + l], [1, -1, -d + l], [1, 1, d - l], [1, -1, d - l]]) / a
    k = 1 / (d - l)
    W = a / 4 * np.array([[1, 1, 1, 1], [1, -1, 1, -1], [-k, -k, k, k]])
    np.testing.assert_allclose(kin.M, M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(kin.W, W, rtol=0, atol=1e-12 * max(1, abs(k)))


def test_seed_strafe_is_pure_lateral() -> None:
    twist, slip, _ = seed_mecanum(0.3, 0.2, 0.3).forward(np.array([1.5, -1.5, 1.5, -1.5]))
    np.testing.assert_allclose(twist, [0, 0.45, 0], atol=1e-15)
    np.testing.assert_allclose(slip, 0, atol=1e-14)


@pytest.mark.parametrize("theta,phi,expected", [
    # Hand-derived: xdot_c = cos(th)(u - r dy) + sin(th)(v + r dx), ydot_c = -sin(th)(u - r dy) + cos(th)(v + r dx)
    (90, 0, lambda dx, dy, t: [0, 1, dx]),
    (90, 30, lambda dx, dy, t: [-t, 1, dx + t * dy]),
    (180, 0, lambda dx, dy, t: [-1, 0, dy]),
    (-90, 0, lambda dx, dy, t: [0, -1, -dx]),
    (45, 0, lambda dx, dy, t: [1 / math.sqrt(2), 1 / math.sqrt(2), (dx - dy) / math.sqrt(2)]),
    (0, -45, lambda dx, dy, t: [1, -1, -dx - dy]),
])
def test_rotated_wheel_rows_by_hand(theta: float, phi: float, expected) -> None:
    a, dx, dy = 0.07, 0.31, -0.22
    kin = robot([dict(name="w", a=a, theta=theta, dx=dx, dy=dy, phi=phi)])
    np.testing.assert_allclose(kin.M[0], np.array(expected(dx, dy, math.tan(math.radians(phi)))) / a, atol=1e-12)


def test_radians_and_degrees_give_the_same_matrix() -> None:
    deg = robot([dict(name="w", a=0.1, theta=30, dx=0.2, dy=0.1, phi=20)])
    rad = robot([dict(name="w", a=0.1, theta=math.radians(30), dx=0.2, dy=0.1, phi=math.radians(20))], "rad")
    np.testing.assert_allclose(deg.M, rad.M, atol=1e-14)


def test_common_angles_give_exact_entries() -> None:
    """cos(90 deg) and tan(45 deg) are exact, so firmware matrices read 0 and 1."""
    kin = robot([dict(name="w", a=1, theta=90, dx=0, dy=0, phi=45)])
    assert kin.M[0].tolist() == [-1.0, 1.0, 0.0]


# Published robots ------------------------------------------------------------------------

def ros2_mecanum() -> Kinematics:
    """ros2_controllers mecanum_drive_controller test: wheels_radius 0.5, lx + ly = 1.0."""
    return robot([dict(name="front_left", a=0.5, dx=0.5, dy=0.5, phi=-45),
                  dict(name="front_right", a=0.5, dx=0.5, dy=-0.5, phi=45),
                  dict(name="rear_right", a=0.5, dx=-0.5, dy=-0.5, phi=-45),
                  dict(name="rear_left", a=0.5, dx=-0.5, dy=0.5, phi=45)])


def test_ros2_controllers_mecanum_inverse() -> None:
    # test_mecanum_drive_controller.cpp: twist (10, 5, 3) -> FL 4, FR 36, RR 16, RL 24 rad/s
    np.testing.assert_allclose(ros2_mecanum().inverse(np.array([10.0, 5.0, 3.0])), [4, 36, 16, 24], atol=1e-12)
    np.testing.assert_allclose(ros2_mecanum().inverse(np.array([1.5, 0, 0])), [3, 3, 3, 3], atol=1e-12)


def test_ros2_controllers_mecanum_forward_is_its_odometry_formula() -> None:
    fl, fr, rr, rl = 1.3, -0.4, 2.2, 0.9
    r, k = 0.5, 1.0
    expected = [r / 4 * (fl + rl + rr + fr), r / 4 * (-fl + rl - rr + fr), r / (4 * k) * (-fl - rl + rr + fr)]
    np.testing.assert_allclose(ros2_mecanum().forward(np.array([fl, fr, rr, rl]))[0], expected, atol=1e-12)


def wpilib_mecanum() -> Kinematics:
    """WPILib MecanumDriveKinematicsTest: modules at (+-12, +-12), order FL FR RL RR, a = 1."""
    return robot([dict(name="fl", a=1, dx=12, dy=12, phi=-45), dict(name="fr", a=1, dx=12, dy=-12, phi=45),
                  dict(name="rl", a=1, dx=-12, dy=12, phi=45), dict(name="rr", a=1, dx=-12, dy=-12, phi=-45)])


@pytest.mark.parametrize("twist,speeds", [
    ((5, 0, 0), (5, 5, 5, 5)),
    ((0, 4, 0), (-4, 4, 4, -4)),
    ((0, 0, 2 * math.pi), (-150.79645, 150.79645, -150.79645, 150.79645)),
    ((2, 3, 1), (-25, 29, -19, 23)),
    ((12, -12, 1), (0, 24, -24, 48)),   # (0, 0, 1) about FL (12, 12), moved to the body origin
    ((17, -10, 1), (3, 31, -17, 51)),   # (5, 2, 1) about FL
])
def test_wpilib_mecanum_inverse(twist, speeds) -> None:
    np.testing.assert_allclose(wpilib_mecanum().inverse(np.array(twist, float)), speeds, atol=1e-4)


@pytest.mark.parametrize("speeds,twist", [
    ((3.536, 3.536, 3.536, 3.536), (3.536, 0, 0)),
    ((-2.828427, 2.828427, 2.828427, -2.828427), (0, 2.828427, 0)),
    ((-150.79645, 150.79645, -150.79645, 150.79645), (0, 0, 2 * math.pi)),
])
def test_wpilib_mecanum_forward(speeds, twist) -> None:
    np.testing.assert_allclose(wpilib_mecanum().forward(np.array(speeds))[0], twist, atol=1e-5)


def test_modern_robotics_youbot_h0_and_f() -> None:
    """Modern Robotics ch. 13: H(0) and F = pinv(H(0)) of the youBot, columns reordered to (u, v, r)."""
    r, l, w = 0.0475, 0.235, 0.15
    kin = robot([dict(name="w1", a=r, dx=l, dy=w, phi=-45), dict(name="w2", a=r, dx=l, dy=-w, phi=45),
                 dict(name="w3", a=r, dx=-l, dy=-w, phi=-45), dict(name="w4", a=r, dx=-l, dy=w, phi=45)])
    H0 = np.array([[-l - w, 1, -1], [l + w, 1, 1], [l + w, 1, -1], [-l - w, 1, 1]]) / r   # (omega, vx, vy)
    F = r / 4 * np.array([[-1 / (l + w), 1 / (l + w), 1 / (l + w), -1 / (l + w)], [1, 1, 1, 1], [-1, 1, -1, 1]])
    np.testing.assert_allclose(kin.M, H0[:, [1, 2, 0]], atol=1e-12)
    np.testing.assert_allclose(kin.W, F[[1, 2, 0]], atol=1e-12)
    # Capstone milestone 1: (-10, 10, 10, -10) rad/s for 1 s spins 0.0475 * 40 / (4 * 0.385) rad
    assert kin.forward(np.array([-10.0, 10, 10, -10]))[0][2] == pytest.approx(0.0475 * 40 / (4 * 0.385), abs=1e-12)


def test_modern_robotics_kiwi_h0() -> None:
    r, d = 0.05, 0.2
    s = math.sin(math.pi / 3)
    kin = robot([dict(name="w1", a=r, theta=0, dx=0, dy=d), dict(name="w2", a=r, theta=240, dx=d * s, dy=-d / 2),
                 dict(name="w3", a=r, theta=120, dx=-d * s, dy=-d / 2)])
    H0 = np.array([[-d, 1, 0], [-d, -0.5, -s], [-d, -0.5, s]]) / r
    np.testing.assert_allclose(kin.M, H0[:, [1, 2, 0]], atol=1e-12)
    np.testing.assert_allclose(kin.W @ kin.M, np.eye(3), atol=1e-12)


# Analysis ----------------------------------------------------------------------------------

def test_differential_drive_loses_v_and_refuses_it() -> None:
    kin = robot([dict(name="left", a=0.3, dx=0, dy=0.2), dict(name="right", a=0.3, dx=0, dy=-0.2)])
    an = analyze(kin)
    assert an.rank == 2 and not an.holonomic
    np.testing.assert_allclose(an.lost, [[0, 1, 0]], atol=1e-12)
    with pytest.raises(KinematicsError, match="lateral v"):
        kin.inverse(np.array([0, 0.45, 0]))
    np.testing.assert_allclose(kin.inverse(np.array([0.3, 0, 1.5])), [(0.3 - 1.5 * 0.2) / 0.3, (0.3 + 1.5 * 0.2) / 0.3], atol=1e-12)


def test_square_o_layout_is_singular_in_yaw() -> None:
    an = analyze(seed_mecanum(0.05, 0.2, 0.2))
    assert an.rank == 2
    np.testing.assert_allclose(an.lost, [[0, 0, 1]], atol=1e-12)


def test_mecanum_fighting_direction() -> None:
    """Four wheels, three motions: the left null space of the seed's M is (1, -1, -1, 1) / 2."""
    an = analyze(seed_mecanum(0.3, 0.2, 0.3))
    np.testing.assert_allclose(an.fighting, [[0.5, -0.5, -0.5, 0.5]], atol=1e-12)
    _, slip, _ = seed_mecanum(0.3, 0.2, 0.3).forward(np.array([1.0, -1, -1, 1]))
    np.testing.assert_allclose(slip, [1, -1, -1, 1], atol=1e-12)


def test_seed_mecanum_condition_number() -> None:
    """M^T M = diag(4, 4, 4 (d - l)^2) / a^2, so cond(M) = 1 / |d - l|."""
    an = analyze(seed_mecanum(0.3, 0.2, 0.3))
    assert an.condition == pytest.approx(1 / 0.1, rel=1e-12)


# Properties ----------------------------------------------------------------------------------

finite = st.floats(-2, 2, allow_nan=False)
wheel = st.fixed_dictionaries({
    "a": st.floats(0.01, 0.5), "theta": st.floats(-180, 180), "dx": finite, "dy": finite,
    "phi": st.floats(-80, 80)})


@settings(max_examples=60, deadline=None)
@given(st.lists(wheel, min_size=1, max_size=6))
def test_w_is_a_generalised_inverse(wheels: list[dict]) -> None:
    kin = robot([dict(name=f"w{i}", **w) for i, w in enumerate(wheels)])
    scale = max(1.0, float(np.abs(kin.M).max()))
    np.testing.assert_allclose(kin.M @ kin.W @ kin.M, kin.M, atol=1e-8 * scale)
    if analyze(kin).rank == 3 and analyze(kin).condition < 1e6:
        np.testing.assert_allclose(kin.W @ kin.M, np.eye(3), atol=1e-8)
        zeta = np.array([0.3, -0.2, 0.7])
        np.testing.assert_allclose(kin.forward(kin.inverse(zeta))[0], zeta, atol=1e-8)


@settings(max_examples=40, deadline=None)
@given(st.lists(wheel, min_size=3, max_size=5), st.floats(-180, 180))
def test_rotating_the_layout_rotates_the_twists(wheels: list[dict], beta: float) -> None:
    """Turning every wheel's position and angle by beta about the origin gives W' = R(beta) W."""
    b = math.radians(beta)
    c, s = math.cos(b), math.sin(b)
    turned = [dict(w, dx=c * w["dx"] - s * w["dy"], dy=s * w["dx"] + c * w["dy"], theta=w["theta"] + beta)
              for w in wheels]
    kin = robot([dict(name=f"w{i}", **w) for i, w in enumerate(wheels)])
    kin2 = robot([dict(name=f"w{i}", **w) for i, w in enumerate(turned)])
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(kin2.M, kin.M @ R.T, atol=1e-9 * max(1.0, float(np.abs(kin.M).max())))
    if analyze(kin).rank == 3 and analyze(kin).condition < 1e6:
        np.testing.assert_allclose(kin2.W, R @ kin.W, atol=1e-8 * max(1.0, float(np.abs(kin.W).max())))


@settings(max_examples=40, deadline=None)
@given(wheel)
def test_roller_rows_match_the_seed_formula(w: dict) -> None:
    """Vectorised rows against eq. 2.7 multiplied out with explicit matrices."""
    th, ph = math.radians(w["theta"]), math.radians(w["phi"])
    R_T = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    P = np.array([[1, 0, -w["dy"]], [0, 1, w["dx"]]])
    expected = np.array([1, math.tan(ph)]) @ R_T @ P / w["a"]
    got = roller_rows(np.array([w["a"]]), np.array([th]), np.array([w["dx"]]), np.array([w["dy"]]), np.array([ph]))
    np.testing.assert_allclose(got[0], expected, atol=1e-9 * max(1.0, float(np.abs(expected).max())))
