"""Published odometry / trajectory cases, run end to end through ``wheelsim.simulate``.

tests/test_kinematics.py and tests/test_wheel_types.py check the published M and W matrices;
this file checks the *poses* that the published odometry tests assert, so that the wheel
rows, the least-squares forward kinematics and the exact SE(2) integrator are tested
together against numbers that did not come from wheelsim.

Every case converts its source to our convention (docs/design.md, Conventions): body x forward,
y left, yaw counter-clockwise positive, SI units, wheel speeds in rad/s, wheels in the
order of the ``wheels:`` list. Expected values are the source's own numbers (or the
closed form its code evaluates, written out here from the source, never from wheelsim).
Where the source itself is exact we compare to 1e-8; where it is rounded we use the
source's own tolerance and say why. Sources were read in the stored copies of
ros-controls/ros2_controllers and wpilibsuite/allwpilib; Modern Robotics values are quoted
through public capstone implementations. docs/provenance.md gives each number's file, commit
and line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelsim import parse_robot, simulate
from wheelsim.kinematics.steering import steered_kinematics

EXACT = 1e-8


def pose_close(traj, expected, atol: float) -> None:
    np.testing.assert_allclose(traj.pose[-1], expected, rtol=0, atol=atol)


# Modern Robotics (Lynch & Park), ch. 13: KUKA youBot ------------------------------------------

# r = 0.0475, l = 0.47/2, w = 0.3/2; wheels 1 FL gamma -45, 2 FR +45, 3 RR -45, 4 RL +45, all
# beta = 0 (MR's beta is our theta, its gamma our phi, same sign; docs/provenance.md).
YOUBOT = parse_robot("""\
name: youbot
wheels:
  - {name: w1_front_left,  a: 0.0475, theta: 0, dx:  0.235, dy:  0.15, phi: -45}
  - {name: w2_front_right, a: 0.0475, theta: 0, dx:  0.235, dy: -0.15, phi:  45}
  - {name: w3_rear_right,  a: 0.0475, theta: 0, dx: -0.235, dy: -0.15, phi: -45}
  - {name: w4_rear_left,   a: 0.0475, theta: 0, dx: -0.235, dy:  0.15, phi:  45}
""")
MR_R, MR_L, MR_W = 0.0475, 0.47 / 2, 0.3 / 2
# MR eq. (13.33): V_b = F dtheta, rows (omega_bz, v_bx, v_by).
MR_F = (MR_R / 4) * np.array([[-1 / (MR_L + MR_W), 1 / (MR_L + MR_W), 1 / (MR_L + MR_W), -1 / (MR_L + MR_W)],
                              [1, 1, 1, 1],
                              [-1, 1, -1, 1]])


@pytest.mark.parametrize("u,expected,published", [
    ((10, 10, 10, 10), (MR_R * 10, 0, 0), (0.475, 0, 0)),
    ((-10, 10, -10, 10), (0, MR_R * 10, 0), (0, 0.475, 0)),
    ((-10, 10, 10, -10), (0, 0, MR_R * 40 / (4 * (MR_L + MR_W))), (0, 0, 1.234)),
], ids=["forward", "sideways", "spin"])
def test_modern_robotics_capstone_milestone1(u, expected, published) -> None:
    """Modern Robotics ch. 13, Mobile Manipulation Capstone, Milestone 1 (NextState), as
    quoted by capstone solutions citing hades.mech.northwestern.edu/index.php/
    Mobile_Manipulation_Capstone: wheel speeds u (rad/s) held for 1 s (100 steps of 0.01 s)
    drive the chassis +x 0.475 m, +y 0.475 m, or spin it CCW 1.234 rad.

    The page's numbers are rounded to 3 decimals (1e-3); the exact values are F u with
    MR's F (0.0475 * 10 and 0.0475 * 40 / (4 * 0.385) = 1.2337662...), compared to 1e-8.
    MR's q = (phi, x, y) is our (x, y, psi) reordered.
    """
    traj = simulate(YOUBOT, omega=np.array(u, float), duration=1.0, dt=0.01)
    pose_close(traj, published, atol=1e-3)
    pose_close(traj, expected, atol=EXACT)
    twist = MR_F @ np.array(u, float)              # (omega_bz, v_bx, v_by)
    np.testing.assert_allclose(traj.twist[0], twist[[1, 2, 0]], rtol=0, atol=1e-12)


def mr_odometry_step(q: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """MR section 13.4 odometry, Delta t = 1, written out from the book's formula.

    q = (phi, x, y); V_b = F dtheta; dq_b from the constant-twist arc; dq = R(phi_k) dq_b.
    """
    wbz, vbx, vby = MR_F @ dtheta
    if wbz == 0:
        dqb = np.array([0.0, vbx, vby])
    else:
        dqb = np.array([wbz,
                        (vbx * math.sin(wbz) + vby * (math.cos(wbz) - 1)) / wbz,
                        (vby * math.sin(wbz) + vbx * (1 - math.cos(wbz))) / wbz])
    phi = q[0]
    rot = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    return q + rot @ dqb


def test_modern_robotics_odometry_formula_equals_exact_integrator() -> None:
    """Modern Robotics ch. 13.4 (odometry; the capstone's NextState uses it with
    dtheta = u dt): for wheel-angle increments held over Delta t = 1 the chassis moves on
    the arc of the constant twist V_b = F dtheta. Two successive increments from a
    non-zero start (phi, x, y) = (0.4, 0.3, -0.2), both with rotation, must equal
    simulate's exact integrator with dt = 1 (our pose (x, y, psi) = MR's (x, y, phi)).

    The increments are not in the column space of H(0) (4 wheels, 3 twist components),
    so this also checks that our least-squares W is MR's F = pinv(H(0)).
    """
    steps = np.array([[-5.0, 10.0, 15.0, 2.5], [20.0, -7.5, 12.5, 15.0]])
    q = np.array([0.4, 0.3, -0.2])
    expected = [q]
    for d in steps:
        expected.append(mr_odometry_step(expected[-1], d))
    expected = np.array(expected)[:, [1, 2, 0]]    # (phi, x, y) -> (x, y, psi)
    assert np.all(np.abs(np.diff(expected[:, 2])) > 0.05)   # both steps really turn

    traj = simulate(YOUBOT, omega=steps, dt=1.0, initial=(0.3, -0.2, 0.4))
    np.testing.assert_allclose(traj.pose, expected, rtol=0, atol=EXACT)


# ros2_controllers: diff_drive_controller ------------------------------------------------------

# test_odometry.cpp: setWheelParams(separation 1.0, left radius 1.0, right radius 1.0);
# order left, right. A plain wheel: `fixed` (a roller with phi = 0 gives the same rows here).
ROS_DIFF = parse_robot("""\
name: ros2_diff_drive_test_odometry
wheels:
  - {name: left,  type: fixed, a: 1.0, theta: 0, dx: 0, dy:  0.5}
  - {name: right, type: fixed, a: 1.0, theta: 0, dx: 0, dy: -0.5}
""")


@pytest.mark.parametrize("left,right,pose,twist", [
    (1.0, 1.0, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
    (-1.0, 1.0, (0.0, 0.0, 2.0), (0.0, 0.0, 2.0)),
    (1.0, 2.0, (1.5 * math.sin(1.0), -1.5 * (math.cos(1.0) - 1.0), 1.0), (1.5, 0.0, 1.0)),
], ids=["TestLinearMotion", "TestPureRotation", "TestCurvedMotion_ExactArc"])
def test_ros2_diff_drive_odometry(left, right, pose, twist) -> None:
    """ros-controls/ros2_controllers, diff_drive_controller/test/test_odometry.cpp,
    TestLinearMotion / TestPureRotation / TestCurvedMotion_ExactArc:
    odometry_.update_from_vel(left, right, dt = 1.0) with wheel speeds in rad/s.

    How they integrate: update_from_vel calls Odometry::integrate (src/odometry.cpp), which
    takes the exact arc (x += v/w (sin h1 - sin h0), y -= v/w (cos h1 - cos h0)) unless
    |w dt| < 1e-6, where it moves straight along the heading -- also exact, since then
    w = 0 exactly in these cases. (The Runge-Kutta 2 path is only in the deprecated
    integrateExact for |w| < 1e-6.) So the reference is exact and we compare our exact
    integrator to 1e-8 (their test asserts the arc case to 1e-5, the others DOUBLE_EQ).
    Their getLinear / getAngular are our twist u and r.
    """
    traj = simulate(ROS_DIFF, omega=[left, right], duration=1.0, dt=1.0)
    pose_close(traj, pose, atol=EXACT)
    np.testing.assert_allclose(traj.twist[0], twist, rtol=0, atol=EXACT)


def test_ros2_diff_drive_open_loop() -> None:
    """ros-controls/ros2_controllers, diff_drive_controller/test/test_odometry.cpp,
    TestOpenLoopUpdate: try_update_open_loop(v = 2.0, w = 0.5, dt = 1.0) ends at
    x = 4 sin 0.5, y = -4 (cos 0.5 - 1), heading 0.5 (the exact arc of Odometry::integrate).
    The open-loop input is a twist, so we give simulate the twist (2, 0, 0.5).
    """
    traj = simulate(ROS_DIFF, twist=[2.0, 0.0, 0.5], duration=1.0, dt=1.0)
    pose_close(traj, (4 * math.sin(0.5), -4 * (math.cos(0.5) - 1.0), 0.5), atol=EXACT)


# ros2_controllers: steering_controllers_library -----------------------------------------------

STEER = 0.1      # rad, steering angle of test_steering_odometry.cpp


def ros_steering_pose(v: float, delta: float, wheelbase: float, dt: float) -> np.ndarray:
    """SteeringOdometry::integrate_fk (src/steering_odometry.cpp) from a zero pose, with
    angular = tan(delta) v / wheelbase (convert_steering_angle_to_angular_velocity):
    the exact arc R = v dt / (w dt), x = R sin(w dt), y = R (1 - cos(w dt))."""
    w = math.tan(delta) * v / wheelbase
    h = w * dt
    return np.array([v * dt / h * math.sin(h), v * dt / h * (1 - math.cos(h)), h])


def test_ros2_bicycle_odometry() -> None:
    """ros-controls/ros2_controllers, steering_controllers_library/test/
    test_steering_odometry.cpp, bicycle_odometry: set_wheel_params(radius 1, wheelbase 1,
    track 1), BICYCLE_CONFIG, update_from_velocity(traction 1 rad/s, steer 0.1 rad,
    dt 0.1) -> linear 1.0, angular 0.1, x 0.1, heading 0.01, each to 1e-3.

    Conversion: base_link is the rear (traction) wheel; the front wheel, wheelbase 1 ahead,
    is steered by 0.1 rad and rolls freely (`steered`, driven: false, theta = steer).
    The published numbers are rounded (their angular is tan(0.1) = 0.10033, not 0.1), so
    they are checked to their 1e-3; the code's own closed form (integrate_fk's exact arc
    with w = tan(0.1)) is checked to 1e-8.
    """
    robot = parse_robot(f"""\
name: ros2_bicycle
angle_unit: rad
wheels:
  - {{name: rear,  type: fixed,   a: 1.0, theta: 0,       dx: 0.0, dy: 0.0}}
  - {{name: front, type: steered, a: 1.0, theta: {STEER!r}, dx: 1.0, dy: 0.0, driven: false}}
""")
    traj = simulate(robot, omega=[1.0], duration=0.1, dt=0.1)
    np.testing.assert_allclose(traj.twist[0][[0, 2]], (1.0, 0.1), rtol=0, atol=1e-3)
    np.testing.assert_allclose(traj.pose[-1][[0, 2]], (0.1, 0.01), rtol=0, atol=1e-3)
    np.testing.assert_allclose(traj.twist[0], (1.0, 0.0, math.tan(STEER)), rtol=0, atol=EXACT)
    pose_close(traj, ros_steering_pose(1.0, STEER, 1.0, 0.1), atol=EXACT)


def ros_traction_commands(v: float, delta: float, wheelbase: float, track: float) -> tuple[float, float]:
    """SteeringOdometry::get_commands, TRICYCLE/ACKERMANN traction: Ws = v / r (r = 1),
    R = wheelbase / tan(delta), Wr = Ws (R + T/2) / R, Wl = Ws (R - T/2) / R."""
    R = wheelbase / math.tan(delta)
    return v * (R + track / 2) / R, v * (R - track / 2) / R


def test_ros2_tricycle_consistent_speeds() -> None:
    """ros-controls/ros2_controllers, steering_controllers_library: the tricycle setup of
    test_steering_odometry.cpp tricycle_odometry (radius 1, wheelbase 1, track 1, steer
    0.1 rad, dt 0.1) with *consistent* rear wheel speeds.

    The published case feeds equal rear speeds (1, 1) with 0.1 rad of steer, which no
    rolling tricycle can do; ROS trusts the steer angle, our least squares weighs the
    contradiction, so that case is not a wheel-only golden value (docs/provenance.md).
    Instead the rear speeds are the ones ROS's own get_commands(v 1, steer 0.1) produces,
    Wr, Wl = 1 +- 0.5 tan(0.1). Fed back to ROS's update_from_velocity(right, left, steer,
    dt), get_linear_velocity_double_traction_axle gives exactly v = 1 and w = tan(0.1), so
    the expected pose is integrate_fk's exact arc (derived from the source code, not a
    number printed in a test).
    """
    wr, wl = ros_traction_commands(1.0, STEER, 1.0, 1.0)
    robot = parse_robot(f"""\
name: ros2_tricycle
angle_unit: rad
wheels:
  - {{name: rear_left,  type: fixed,   a: 1.0, theta: 0, dx: 0.0, dy:  0.5}}
  - {{name: rear_right, type: fixed,   a: 1.0, theta: 0, dx: 0.0, dy: -0.5}}
  - {{name: front,      type: steered, a: 1.0, theta: {STEER!r}, dx: 1.0, dy: 0.0, driven: false}}
""")
    traj = simulate(robot, omega=[wl, wr], duration=0.1, dt=0.1)
    np.testing.assert_allclose(traj.twist[0], (1.0, 0.0, math.tan(STEER)), rtol=0, atol=EXACT)
    pose_close(traj, ros_steering_pose(1.0, STEER, 1.0, 0.1), atol=EXACT)
    np.testing.assert_allclose(traj.side_slip[0], 0.0, atol=EXACT)


def test_ros2_ackermann_consistent_speeds_and_angles() -> None:
    """ros-controls/ros2_controllers, steering_controllers_library: the Ackermann setup of
    test_steering_odometry.cpp ackermann_odometry (radius 1, wheelbase 1, both tracks 1,
    dt 0.1), with the rear speeds *and* the two front steering angles that ROS's
    get_commands(v 1, steer 0.1) produces for ACKERMANN_CONFIG:
    alpha_r,l = atan2(2 L sin(phi), 2 L cos(phi) +- T sin(phi)).

    (As for the tricycle, the published case's equal speeds and equal 0.1 rad angles are
    not a consistent rolling state.) ROS's 5-argument update_from_velocity recovers
    steer_pos = 0.1 exactly from these angles and v = 1, so w = tan(0.1) and the pose is
    integrate_fk's exact arc. Front wheels: `steered`, passive, at (1, +-0.5).
    """
    wr, wl = ros_traction_commands(1.0, STEER, 1.0, 1.0)
    L, T = 1.0, 1.0
    alpha_r = math.atan2(2 * L * math.sin(STEER), 2 * L * math.cos(STEER) + T * math.sin(STEER))
    alpha_l = math.atan2(2 * L * math.sin(STEER), 2 * L * math.cos(STEER) - T * math.sin(STEER))
    robot = parse_robot(f"""\
name: ros2_ackermann
angle_unit: rad
wheels:
  - {{name: rear_left,   type: fixed,   a: 1.0, theta: 0, dx: 0.0, dy:  0.5}}
  - {{name: rear_right,  type: fixed,   a: 1.0, theta: 0, dx: 0.0, dy: -0.5}}
  - {{name: front_left,  type: steered, a: 1.0, theta: {alpha_l!r}, dx: 1.0, dy:  0.5, driven: false}}
  - {{name: front_right, type: steered, a: 1.0, theta: {alpha_r!r}, dx: 1.0, dy: -0.5, driven: false}}
""")
    traj = simulate(robot, omega=[wl, wr], duration=0.1, dt=0.1)
    np.testing.assert_allclose(traj.twist[0], (1.0, 0.0, math.tan(STEER)), rtol=0, atol=EXACT)
    pose_close(traj, ros_steering_pose(1.0, STEER, 1.0, 0.1), atol=EXACT)
    np.testing.assert_allclose(traj.side_slip[0], 0.0, atol=EXACT)


# WPILib: swerve --------------------------------------------------------------------------------

def wpilib_swerve(angles_deg) -> object:
    """SwerveDriveOdometryTest: modules FL (12, 12), FR (12, -12), BL (-12, 12), BR (-12, -12),
    order FL FR BL BR; each module a `steered` wheel with theta = module angle. WPILib's
    module positions are distances (m); with a = 1 a distance over 1 s is omega in rad/s."""
    fl, fr, bl, br = (repr(float(a)) for a in angles_deg)
    return parse_robot(f"""\
name: wpilib_swerve
wheels:
  - {{name: front_left,  type: steered, a: 1.0, theta: {fl}, dx:  12, dy:  12}}
  - {{name: front_right, type: steered, a: 1.0, theta: {fr}, dx:  12, dy: -12}}
  - {{name: back_left,   type: steered, a: 1.0, theta: {bl}, dx: -12, dy:  12}}
  - {{name: back_right,  type: steered, a: 1.0, theta: {br}, dx: -12, dy: -12}}
""")


def test_wpilib_swerve_two_iterations() -> None:
    """wpilibsuite/allwpilib, wpimath/src/test/java/edu/wpi/first/math/kinematics/
    SwerveDriveOdometryTest.java, testTwoIterations: an update with zero deltas, then one
    with 4 x (0.5 m @ 0 deg) -> (0.5, 0, 0 deg) (their tolerance 0.01; the case is exact).
    Two steps of 1 s: omega rows (0,0,0,0) and (0.5,0.5,0.5,0.5) rad/s."""
    traj = simulate(wpilib_swerve([0, 0, 0, 0]), omega=[[0.0] * 4, [0.5] * 4], dt=1.0)
    pose_close(traj, (0.5, 0.0, 0.0), atol=EXACT)


SWERVE_90_ANGLES = (90.0, 26.565051177077986, -90.0, -26.565051177077986)
SWERVE_90_SPEEDS = (18.84955592153876, 42.14888838624436, 18.84955592153876, 42.14888838624436)


def test_wpilib_swerve_90_degree_turn_published_deltas() -> None:
    """wpilibsuite/allwpilib, SwerveDriveOdometryTest.java, test90degreeTurn: after a zero
    update, deltas (18.85 @ 90, 42.15 @ 26.565, 18.85 @ -90, 42.15 @ -26.565) with the gyro
    at 90 deg give (12, 12, 90 deg) to 0.01.

    WPILib takes the heading from the gyro; this case is still a wheel-only golden value
    because the wheels' own d(theta) is pi/2 too. The deltas are rounded to 4
    digits, so the source is only good to its 0.01 (m and deg): compared at that.
    """
    traj = simulate(wpilib_swerve((90.0, 26.565, -90.0, -26.565)),
                    omega=[[0.0] * 4, [18.85, 42.15, 18.85, 42.15]], dt=1.0)
    np.testing.assert_allclose(traj.pose[-1][:2], (12.0, 12.0), rtol=0, atol=0.01)
    assert math.degrees(traj.pose[-1][2]) == pytest.approx(90.0, abs=0.01)


def test_wpilib_swerve_90_degree_turn_full_precision() -> None:
    """wpilibsuite/allwpilib, SwerveDriveOdometryTest.java, test90degreeTurn, using the
    full-precision module states printed in the test's comment ("a 90-degree turn about the
    point between front left and rear left wheels", i.e. about (0, 12)):
    18.84955592153876 @ 90.0, 42.14888838624436 @ 26.565051177077986, 18.84955592153876 @
    -90.0, 42.14888838624436 @ -26.565051177077986, held 1 s. A quarter turn about (0, 12)
    from the origin ends exactly at (12, 12, pi/2): compared to 1e-8.
    """
    traj = simulate(wpilib_swerve(SWERVE_90_ANGLES), omega=[[0.0] * 4, list(SWERVE_90_SPEEDS)], dt=1.0)
    pose_close(traj, (12.0, 12.0, math.pi / 2), atol=EXACT)
    np.testing.assert_allclose(traj.side_slip[-1], 0.0, atol=EXACT)


def test_wpilib_swerve_90_degree_turn_from_the_twist() -> None:
    """The same test90degreeTurn case driven by its twist: turning CCW at pi/2 rad/s about
    (0, 12) is the body twist (12 * pi/2, 0, pi/2). steered_kinematics must point the
    modules at the comment's angles (mod 180 deg: a module may flip and reverse) with the
    comment's speeds, and simulate(twist=...) must end at (12, 12, pi/2)."""
    robot = wpilib_swerve(SWERVE_90_ANGLES)
    twist = np.array([12 * math.pi / 2, 0.0, math.pi / 2])
    kin, steer = steered_kinematics(robot, twist)
    np.testing.assert_allclose(np.degrees(steer), SWERVE_90_ANGLES, rtol=0, atol=1e-9)
    np.testing.assert_allclose(kin.inverse(twist), SWERVE_90_SPEEDS, rtol=0, atol=1e-9)
    traj = simulate(robot, twist=twist, duration=1.0, dt=1.0)
    pose_close(traj, (12.0, 12.0, math.pi / 2), atol=EXACT)
    np.testing.assert_allclose(traj.omega[0], SWERVE_90_SPEEDS, rtol=0, atol=1e-9)


# WPILib: mecanum -------------------------------------------------------------------------------

def test_wpilib_mecanum_two_iterations() -> None:
    """wpilibsuite/allwpilib, wpimath/src/test/java/edu/wpi/first/math/kinematics/
    MecanumDriveOdometryTest.java, testTwoIterations: reset, an update with zero wheel
    positions, then one with all four at 0.3536 m -> (0.3536, 0, 0 deg) (their tolerance
    0.01; equal wheel distances are a pure forward move, so the case is exact).

    Conversion: wheels FL (12, 12), FR (12, -12), RL (-12, 12), RR (-12, -12), order
    FL FR RL RR, rollers FL -45, FR +45, RL +45, RR -45 (docs/provenance.md), a = 1 so
    0.3536 m in 1 s is 0.3536 rad/s. test90degreeTurn is left out on purpose: its deltas
    only reach 90 deg through the gyro (the wheels alone turn 1.1107 rad), so it is not a
    wheel-only golden value.
    """
    robot = parse_robot("""\
name: wpilib_mecanum
wheels:
  - {name: front_left,  a: 1.0, theta: 0, dx:  12, dy:  12, phi: -45}
  - {name: front_right, a: 1.0, theta: 0, dx:  12, dy: -12, phi:  45}
  - {name: rear_left,   a: 1.0, theta: 0, dx: -12, dy:  12, phi:  45}
  - {name: rear_right,  a: 1.0, theta: 0, dx: -12, dy: -12, phi: -45}
""")
    traj = simulate(robot, omega=[[0.0] * 4, [0.3536] * 4], dt=1.0)
    pose_close(traj, (0.3536, 0.0, 0.0), atol=EXACT)
    np.testing.assert_allclose(traj.slip[-1], 0.0, atol=EXACT)
