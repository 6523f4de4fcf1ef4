"""A robot -> the parameter file of the ros2_controllers controller that drives it.

Every parameter name, unit, wheel order and sign convention below was read from
ros2_controllers itself (commit and files in docs/provenance.md), not from memory:

- ``diff_drive_controller``: left_wheel_names / right_wheel_names (equal counts; the odometry
  averages each side's joint speeds), wheel_separation, wheel_radius, the multipliers.
  Odometry (src/odometry.cpp, update_from_vel): u = (a_l w_l + a_r w_r) / 2,
  r = (a_r w_r - a_l w_l) / (wheel_separation_multiplier * wheel_separation).
- ``mecanum_drive_controller``: one joint per corner (FL, FR, RR, RL); kinematics.wheels_radius,
  kinematics.sum_of_robot_center_projection_on_X_Y_axis = lx + ly (not the distance to a wheel),
  kinematics.base_frame_offset (the base frame's position in the wheels' centre frame).
  IK (update_and_write_commands): w_FL = (u - v - L r) / a, w_FR = (u + v + L r) / a,
  w_RR = (u - v + L r) / a, w_RL = (u + v - L r) / a: an X roller layout.
- ``omni_wheel_drive_controller``: wheel_names anticlockwise from the wheel at wheel_offset
  (radians) from +x, robot_radius, wheel_radius. IK: w_i = (sin t_i u - cos t_i v - R r) / a with
  t_i = wheel_offset + 2 pi i / n: a positive joint speed drives the wheel clockwise about the centre.
- ``bicycle_ / tricycle_ / ackermann_steering_controller`` (steering_controllers_library): the
  base frame is the middle of the rear traction axle, the steering axle is ``wheelbase`` ahead;
  joint lists in the order right, left; traction_wheel(s)_radius, traction_track_width,
  steering_track_width (Ackermann). Odometry in src/steering_kinematics.cpp.

A layout the controller cannot express is refused (:class:`ExportError`) with the reason and
how far off the controller would be; nothing is exported "nearly right", because a parameter
file that is silently a few percent off is exactly the bug this bridge exists to prevent.
Pure numpy and strings; no I/O.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ExportError
from ..kinematics.jacobian import Kinematics
from ..kinematics.steering import kinematics_at, steering_angles
from ..model.robot import Robot, WheelArrays, WheelKind

ROS2_CONTROLLERS_COMMIT = "94e74de35f9d04f313aca8f29df66c3a76004aa7"
"""The ros2_controllers commit whose sources the parameter names and equations were read from."""

TOL = 1e-9
"""Relative agreement required between the controller's equations and wheelsim's kinematics."""
_GEOM = 1e-12
"""Two lengths (m) or angles (rad) closer than this count as equal."""


@dataclass(frozen=True)
class Param:
    """One ros__parameters entry: a dotted key (``kinematics.wheels_radius``), its value, a comment."""

    key: str
    value: Any
    comment: str = ""


@dataclass(frozen=True)
class Ros2Export:
    """The parameters of one ros2_controllers controller for a robot.

    Attributes:
        robot: the robot's name.
        controller: the controller's package and default node name, e.g. ``diff_drive_controller``.
        plugin: its pluginlib class, e.g. ``diff_drive_controller/DiffDriveController``.
        params: the ros__parameters in the order written (lengths m, angles rad).
        notes: comment lines for the file's header (wheel order, conventions).
        joints: the controller's joint order as wheel names (what each speed slot is).
    """

    robot: str
    controller: str
    plugin: str
    params: tuple[Param, ...]
    notes: tuple[str, ...] = field(default=())
    joints: tuple[str, ...] = field(default=())

    def value(self, key: str) -> Any:
        """The value of the parameter with dotted ``key``."""
        for p in self.params:
            if p.key == key:
                return p.value
        raise KeyError(key)


def export_ros2(robot: Robot) -> Ros2Export:
    """The ros2_controllers parameters for ``robot``; ExportError if no controller expresses it exactly.

    The controller is chosen by the layout: steered wheels -> a steering controller (by the
    counts of traction and steered wheels); four 45-degree roller wheels -> mecanum; omni
    wheels (phi = 0) not all facing forward -> omni; wheels facing forward -> diff drive.
    """
    w = robot.arrays()
    kinds = {k for k, d in zip(w.kind, w.driven) if d}
    if w.steered.any():
        return _steering(robot, w)
    drive = w.driven
    if not drive.any():
        raise _refuse(robot, "it has no driven wheels, so no controller has joints to command")
    rollers = w.roller & drive
    tilted = rollers & (np.abs(np.tan(w.phi)) > _GEOM)
    if tilted.any():
        return _mecanum(robot, w)
    if kinds <= {WheelKind.ROLLER} and np.any(np.abs(_wrap(w.theta[drive])) > _GEOM):
        return _omni(robot, w)
    return _diff_drive(robot, w)


# ---------------------------------------------------------------- diff_drive_controller

def _diff_drive(robot: Robot, w: WheelArrays) -> Ros2Export:
    name = "diff_drive_controller"
    drive = np.flatnonzero(w.driven)
    _only_castors_besides(robot, w, drive, name)
    for i in drive:
        if abs(_wrap(w.theta[i])) > _GEOM:
            raise _refuse(robot, f"wheel {w.names[i]!r} is mounted at theta = {math.degrees(w.theta[i]):g} deg; "
                          f"{name} assumes every wheel drives along body x (theta = 0)", name)
    left = [int(i) for i in drive if w.dy[i] > _GEOM]
    right = [int(i) for i in drive if w.dy[i] < -_GEOM]
    middle = [w.names[i] for i in drive if abs(w.dy[i]) <= _GEOM]
    if middle:
        raise _refuse(robot, f"wheel {middle[0]!r} is on the centre line (dy = 0); {name} needs every driven "
                      "wheel on the left (dy > 0) or right (dy < 0) side", name)
    if len(left) != len(right) or not left:
        raise _refuse(robot, f"it has {len(left)} driven wheels on the left and {len(right)} on the right; "
                      f"{name} requires the same number on each side (it averages each side's speeds)", name)
    for side, idx in (("left", left), ("right", right)):
        radii = w.a[idx]
        if np.ptp(radii) > _GEOM * radii.max():
            raise _refuse(robot, f"the {side} wheels have different radii ({', '.join(f'{x:g}' for x in radii)} m); "
                          f"{name} has one radius per side (wheel_radius times {side}_wheel_radius_multiplier)", name)
    a_l, a_r = float(w.a[left[0]]), float(w.a[right[0]])
    y_l, y_r = float(np.mean(w.dy[left])), float(np.mean(w.dy[right]))
    if abs(y_l + y_r) > _GEOM * (y_l - y_r):
        raise _refuse(robot, f"its origin is not midway between the sides (left wheels at y = {y_l:g} m, right at "
                      f"{y_r:g} m); {name} reports the twist of the midpoint, so its forward speed u would be off by "
                      f"{abs(y_l + y_r) / 2:g} m times the yaw rate", name,
                      hint=f"move the robot's origin (base_link) to the midpoint: add {-(y_l + y_r) / 2:g} m to every dy")
    fixed = [i for i in drive if w.kind[i] == WheelKind.FIXED]
    axle = float(np.mean(w.dx[fixed])) if fixed else 0.0
    if abs(axle) > _GEOM:
        raise _refuse(robot, f"its axle is at x = {axle:g} m and its wheels cannot slide sideways, so its origin moves "
                      f"sideways when it turns (v = {-axle:g} m times r); {name} reports the twist of the point "
                      "between the wheels, with v = 0", name,
                      hint=f"move the robot's origin (base_link) onto the axle: add {-axle:g} m to every dx")
    separation = y_l - y_r
    kin = Kinematics.of(robot)
    n_side = len(left)
    # wheelsim's yaw rate per right-wheel speed is a_r / (n_side * k * separation): solve for k
    yaw_per_right = float(kin.W[2, list(kin.wheels).index(w.names[right[0]])])
    if yaw_per_right <= 0:
        raise _refuse(robot, "its right wheels do not turn it to the left; the wheel speeds' signs do not follow "
                      f"{name}'s convention", name)
    multiplier = a_r / (n_side * separation * yaw_per_right)
    order = list(kin.wheels)
    W_ctrl = np.zeros((3, len(order)))
    k_sep = multiplier * separation
    for j in left:
        W_ctrl[0, order.index(w.names[j])] = a_l / (2 * n_side)
        W_ctrl[2, order.index(w.names[j])] = -a_l / (n_side * k_sep)
    for j in right:
        W_ctrl[0, order.index(w.names[j])] = a_r / (2 * n_side)
        W_ctrl[2, order.index(w.names[j])] = a_r / (n_side * k_sep)
    _agree(robot, kin.W, W_ctrl, order, name)
    mult_note = ("wheelsim's skid model: effective track / wheel track" if robot.skid is not None else
                 "1: wheelsim's kinematics of these wheels turn exactly like the geometric track"
                 if abs(multiplier - 1) < 1e-12 else
                 "wheelsim's least-squares turning of wheels that skid: effective track / geometric track")
    params = (
        Param("left_wheel_names", [w.names[i] for i in left], "joints of the left wheels (wheel names)"),
        Param("right_wheel_names", [w.names[i] for i in right], "joints of the right wheels"),
        Param("wheel_separation", separation, f"m, mean left dy {y_l:g} - mean right dy {y_r:g}"),
        Param("wheel_radius", a_l, "m, radius a of the left wheels"),
        Param("wheel_separation_multiplier", _clean(multiplier), mult_note),
        Param("left_wheel_radius_multiplier", 1.0, ""),
        Param("right_wheel_radius_multiplier", _clean(a_r / a_l), "right wheels' a / left wheels' a"),
    )
    return Ros2Export(robot.name, name, "diff_drive_controller/DiffDriveController", params,
                      ("joint speeds rad/s; each side's joint speeds are averaged by the controller",),
                      tuple(w.names[i] for i in left + right))


# ---------------------------------------------------------------- mecanum_drive_controller

_CORNERS = ("front_left", "front_right", "rear_right", "rear_left")
"""The controller's joint slots (its WheelIndex enum order)."""
_X_ROLLERS = {"front_left": -1.0, "front_right": 1.0, "rear_right": -1.0, "rear_left": 1.0}
"""tan(phi) of each corner in the controller's IK: the v coefficient of its wheel speed."""


def _mecanum(robot: Robot, w: WheelArrays) -> Ros2Export:
    name = "mecanum_drive_controller"
    drive = np.flatnonzero(w.driven)
    _only_castors_besides(robot, w, drive, name)
    if len(drive) != 4 or any(w.kind[i] != WheelKind.ROLLER for i in drive):
        raise _refuse(robot, f"it has {len(drive)} driven wheels; {name} drives exactly four mecanum (roller) wheels",
                      name)
    for i in drive:
        if abs(_wrap(w.theta[i])) > _GEOM:
            raise _refuse(robot, f"wheel {w.names[i]!r} is mounted at theta = {math.degrees(w.theta[i]):g} deg; "
                          f"{name} assumes every wheel drives along body x", name)
        if abs(abs(math.tan(w.phi[i])) - 1) > 1e-12:
            raise _refuse(robot, f"wheel {w.names[i]!r} has rollers at {math.degrees(w.phi[i]):g} deg; {name}'s "
                          "equations assume rollers at 45 degrees", name)
    radii = w.a[drive]
    if np.ptp(radii) > _GEOM * radii.max():
        raise _refuse(robot, f"its wheels have different radii ({', '.join(f'{x:g}' for x in radii)} m); "
                      f"{name} has one kinematics.wheels_radius", name)
    cx, cy = float(np.mean(w.dx[drive])), float(np.mean(w.dy[drive]))
    corner: dict[str, int] = {}
    for i in drive:
        ex, ey = w.dx[i] - cx, w.dy[i] - cy
        if abs(ex) <= _GEOM or abs(ey) <= _GEOM:
            raise _refuse(robot, f"wheel {w.names[i]!r} is not at a corner of the wheels' rectangle", name)
        key = ("front" if ex > 0 else "rear") + "_" + ("left" if ey > 0 else "right")
        if key in corner:
            raise _refuse(robot, f"wheels {w.names[corner[key]]!r} and {w.names[i]!r} are both at the {key} "
                          f"corner; {name} needs one wheel per corner", name)
        corner[key] = int(i)
    lx = np.abs(w.dx[drive] - cx)
    ly = np.abs(w.dy[drive] - cy)
    if np.ptp(lx) > _GEOM or np.ptp(ly) > _GEOM:
        raise _refuse(robot, f"its wheels are not on a rectangle (half wheelbases {', '.join(f'{x:g}' for x in lx)} m, "
                      f"half tracks {', '.join(f'{y:g}' for y in ly)} m); {name} has one lx + ly for every wheel", name)
    lx0, ly0 = float(lx[0]), float(ly[0])
    signs = {k: float(np.sign(math.tan(w.phi[corner[k]]))) for k in _CORNERS}
    if all(signs[k] == -_X_ROLLERS[k] for k in _CORNERS):
        raise _refuse(
            robot, f"its rollers form an O seen from above, and {name}'s equations assume an X (in wheelsim's phi: "
            "front-left -45, front-right +45, rear-left +45, rear-right -45 deg). With an O the yaw column is "
            f"+-(lx - ly) = +-{abs(lx0 - ly0):g} m instead of lx + ly = {lx0 + ly0:g} m and the lateral signs are "
            "mirrored: the controller would strafe it the wrong way and misjudge its turning", name,
            hint="for the controller, build (and describe) the base with its rollers in an X, as robots/mecanum_x.yaml")
    if any(signs[k] != _X_ROLLERS[k] for k in _CORNERS):
        wrong = [k for k in _CORNERS if signs[k] != _X_ROLLERS[k]]
        raise _refuse(robot, f"the rollers at {', '.join(wrong)} point the other way from {name}'s X layout "
                      "(front-left -45, front-right +45, rear-left +45, rear-right -45 deg)", name)
    L = lx0 + ly0
    a = float(radii[0])
    kin = Kinematics.of(robot)
    order = list(kin.wheels)
    ox, oy = -cx, -cy  # the base frame (wheelsim's origin) in the wheels' centre frame
    W_ctrl = np.zeros((3, 4))
    fk = {"front_left": (1, -1, -1), "rear_left": (1, 1, -1), "rear_right": (1, -1, 1), "front_right": (1, 1, 1)}
    for k, (cu, cv, cr) in fk.items():
        j = order.index(w.names[corner[k]])
        u_c, v_c, r_c = a / 4 * cu, a / 4 * cv, a / (4 * L) * cr
        # odometry.cpp: base twist = centre twist + r x (base - centre), theta offset 0
        W_ctrl[:, j] = (u_c - oy * r_c, v_c + ox * r_c, r_c)
    _agree(robot, kin.W, W_ctrl, order, name)
    params = [Param(f"{k}_wheel_command_joint_name", w.names[corner[k]],
                    f"wheels[{corner[k]}] at ({w.dx[corner[k]]:g}, {w.dy[corner[k]]:g}) m") for k in _CORNERS]
    params += [
        Param("kinematics.base_frame_offset.x", _clean(ox), "m, base_link in the wheels' centre frame"),
        Param("kinematics.base_frame_offset.y", _clean(oy), "m"),
        Param("kinematics.base_frame_offset.theta", 0.0, "rad"),
        Param("kinematics.wheels_radius", a, "m, radius a of every wheel"),
        Param("kinematics.sum_of_robot_center_projection_on_X_Y_axis", _clean(L),
              f"m, lx + ly = {lx0:g} + {ly0:g} (not the distance to a wheel)"),
    ]
    return Ros2Export(robot.name, name, "mecanum_drive_controller/MecanumDriveController", tuple(params),
                      ("joint speeds rad/s; the controller's joint order is front_left, front_right, rear_right, "
                       "rear_left", "rollers in an X seen from above, as the controller's equations assume"),
                      tuple(w.names[corner[k]] for k in _CORNERS))


# ---------------------------------------------------------------- omni_wheel_drive_controller

def _omni(robot: Robot, w: WheelArrays) -> Ros2Export:
    name = "omni_wheel_drive_controller"
    drive = np.flatnonzero(w.driven)
    _only_castors_besides(robot, w, drive, name)
    n = len(drive)
    if n < 3:
        raise _refuse(robot, f"it has {n} driven omni wheels; {name} needs three or more", name)
    radii = w.a[drive]
    if np.ptp(radii) > _GEOM * radii.max():
        raise _refuse(robot, f"its wheels have different radii ({', '.join(f'{x:g}' for x in radii)} m); "
                      f"{name} has one wheel_radius", name)
    dist = np.hypot(w.dx[drive], w.dy[drive])
    if np.ptp(dist) > 1e-9 * dist.max():
        raise _refuse(robot, f"its wheels are at different distances from the origin ({', '.join(f'{x:g}' for x in dist)} m); "
                      f"{name} puts every wheel on one circle of robot_radius about base_link", name)
    alpha = np.arctan2(w.dy[drive], w.dx[drive])
    rel = np.mod(alpha - alpha[0], 2 * np.pi)
    rel[np.abs(rel - 2 * np.pi) < 1e-9] = 0.0
    ccw = np.argsort(rel, kind="stable")
    spacing = rel[ccw] - 2 * np.pi * np.arange(n) / n
    if np.max(np.abs(spacing)) > 1e-9:
        raise _refuse(robot, f"its wheels are not evenly spaced around the centre (every {360 / n:g} deg); "
                      f"{name} places wheel i at wheel_offset + 360 i / n deg", name)
    facing = _wrap(w.theta[drive] - (alpha - np.pi / 2))
    if np.all(np.abs(_wrap(facing - np.pi)) < 1e-9):
        raise _refuse(
            robot, f"its wheels drive anticlockwise about the centre for a positive speed (theta = position angle "
            f"+ 90 deg), and {name}'s positive joint speed drives each wheel clockwise (w_i = (sin t_i u - cos t_i v "
            "- R r) / a): every wheel speed would have the opposite sign", name,
            hint="turn every wheel's theta by 180 deg in the robot file (and the wheel joints' axes in the URDF) "
                 "so that a positive speed drives clockwise")
    if np.max(np.abs(facing)) > 1e-9:
        raise _refuse(robot, f"its wheels do not all drive along the tangent of their circle; {name} assumes "
                      "they do", name)
    R = float(dist[0])
    a = float(radii[0])
    offset = float(alpha[0])
    kin = Kinematics.of(robot)
    order = list(kin.wheels)
    t = offset + 2 * np.pi * np.arange(n) / n
    A = np.stack([np.sin(t), -np.cos(t), np.full(n, -R)], axis=1)
    W_slot = a * np.linalg.pinv(A)  # odometry.cpp: SVD solve of A V = a omega
    W_ctrl = np.zeros((3, n))
    for slot, i in enumerate(drive[ccw]):
        W_ctrl[:, order.index(w.names[i])] = W_slot[:, slot]
    _agree(robot, kin.W, W_ctrl, order, name)
    joints = [w.names[i] for i in drive[ccw]]
    params = (
        Param("wheel_names", joints, "anticlockwise from the first wheel"),
        Param("wheel_offset", _clean(offset), f"rad ({math.degrees(offset):g} deg), position angle of {joints[0]!r} from +x"),
        Param("robot_radius", R, "m, distance from base_link to every wheel"),
        Param("wheel_radius", a, "m"),
    )
    return Ros2Export(robot.name, name, "omni_wheel_drive_controller/OmniWheelDriveController", params,
                      ("joint speeds rad/s; a positive speed drives a wheel clockwise about the centre",),
                      tuple(joints))


# ---------------------------------------------------------------- steering controllers

def _steering(robot: Robot, w: WheelArrays) -> Ros2Export:
    traction = [i for i in range(len(w.names)) if w.driven[i] and w.kind[i] == WheelKind.FIXED]
    steer = [i for i in range(len(w.names)) if w.kind[i] == WheelKind.STEERED]
    others = [w.names[i] for i in range(len(w.names)) if i not in traction + steer and w.kind[i] != WheelKind.CASTOR]
    if any(w.driven[i] for i in steer):
        raise _refuse(robot, "its steered wheels are driven; the ros2_controllers steering controllers drive the "
                      "unsteered rear axle and steer the front one (their front_steering option was removed, "
                      "ros2_controllers #1166), and no controller there drives swerve modules")
    if others:
        raise _refuse(robot, f"wheel {others[0]!r} is neither a driven fixed traction wheel nor a steered wheel; "
                      "the steering controllers know only those")
    name = {(1, 1): "bicycle_steering_controller", (2, 1): "tricycle_steering_controller",
            (2, 2): "ackermann_steering_controller"}.get((len(traction), len(steer)))
    if name is None:
        raise _refuse(robot, f"it has {len(traction)} driven fixed wheels and {len(steer)} steered ones; ros2_controllers "
                      "has bicycle (1 and 1), tricycle (2 and 1) and Ackermann (2 and 2) steering controllers")
    for i in traction + steer:
        if abs(_wrap(w.theta[i])) > _GEOM:
            raise _refuse(robot, f"wheel {w.names[i]!r} points at theta = {math.degrees(w.theta[i]):g} deg at rest; "
                          f"{name} measures steering from straight ahead", name)
    if any(abs(w.dx[i]) > _GEOM for i in traction):
        x = float(np.mean(w.dx[traction]))
        raise _refuse(robot, f"its traction axle is at x = {x:g} m; {name}'s base frame is the middle of the traction "
                      "axle, so its twist would be that point's, not the robot origin's", name,
                      hint=f"move the robot's origin to the rear axle: add {-x:g} m to every dx")
    base = float(w.dx[steer[0]])
    if any(abs(w.dx[i] - base) > _GEOM for i in steer) or base <= 0:
        raise _refuse(robot, f"its steered wheels are not on one axle ahead of the traction axle; {name} has one "
                      "wheelbase", name)

    def pair(idx: list[int], what: str) -> tuple[int, int, float]:
        right, left = sorted(idx, key=lambda i: w.dy[i])
        if not (w.dy[left] > 0 > w.dy[right]) or abs(w.dy[left] + w.dy[right]) > _GEOM:
            raise _refuse(robot, f"its {what} wheels are not placed symmetrically about the centre line; "
                          f"{name} has one {what} track", name)
        return right, left, float(w.dy[left] - w.dy[right])

    radii = w.a[traction]
    if np.ptp(radii) > _GEOM * radii.max():
        raise _refuse(robot, f"its traction wheels have different radii; {name} has one radius", name)
    a = float(radii[0])
    params: list[Param] = []
    if len(traction) == 1:
        if abs(w.dy[traction[0]]) > _GEOM or abs(w.dy[steer[0]]) > _GEOM:
            raise _refuse(robot, f"its wheels are not on the centre line; {name} is a bicycle", name)
        joints = [w.names[traction[0]], w.names[steer[0]]]
        params += [Param("traction_joints_names", [w.names[traction[0]]], ""),
                   Param("steering_joints_names", [w.names[steer[0]]], "")]
    else:
        r, l, track = pair(traction, "traction")
        params += [Param("traction_joints_names", [w.names[r], w.names[l]], "right, left (the controller's order)")]
        joints = [w.names[r], w.names[l]]
        if len(steer) == 1:
            if abs(w.dy[steer[0]]) > _GEOM:
                raise _refuse(robot, f"its steered wheel is off the centre line; {name} steers one wheel on it", name)
            params += [Param("steering_joints_names", [w.names[steer[0]]], "")]
            joints += [w.names[steer[0]]]
        else:
            sr, sl, s_track = pair(steer, "steering")
            params += [Param("steering_joints_names", [w.names[sr], w.names[sl]], "right, left (the controller's order)")]
            joints += [w.names[sr], w.names[sl]]
    params.append(Param("wheelbase", base, "m, traction axle to steering axle"))
    if len(traction) == 1:
        params.append(Param("traction_wheel_radius", a, "m"))
    else:
        params.append(Param("traction_track_width", track, "m, between the traction wheels"))
        if len(steer) == 2:
            params.append(Param("steering_track_width", s_track, "m, between the steering pivots"))
        params.append(Param("traction_wheels_radius", a, "m"))
    export = Ros2Export(robot.name, name, f"{name}/{_camel(name)}", tuple(params),
                        ("traction joint speeds rad/s, steering positions rad (positive turns left, REP-103)",
                         "base_link is the middle of the traction axle"), tuple(joints))
    worst = max(float(np.max(np.abs(steering_twist(export, robot, *case) - wheelsim_twist(robot, *case))))
                for case in _steering_cases(robot))
    if worst > TOL:
        raise _refuse(robot, f"{name}'s odometry differs from wheelsim's kinematics by up to {worst:.3g} "
                      "(m/s or rad/s, for unit traction speeds)", name)
    return export


def _steering_cases(robot: Robot) -> list[tuple[float, float]]:
    """(forward speed m/s, curvature 1/m) pairs at which the export is checked: straight and turns."""
    base = float(max(wh.dx for wh in robot.wheels))
    return [(1.0, k / base) for k in (0.0, 0.3, -0.5, 1.0)]


def wheelsim_twist(robot: Robot, u: float, curvature: float) -> np.ndarray:
    """wheelsim's forward twist (3,) from the wheel speeds and steering angles of the rolling motion (u, 0, u k)."""
    twist = np.array([u, 0.0, u * curvature])
    steer = steering_angles(robot.arrays(), twist)
    kin = kinematics_at(robot, steer)
    return kin.forward(kin.inverse(twist))[0]


def steering_twist(export: Ros2Export, robot: Robot, u: float, curvature: float) -> np.ndarray:
    """The steering controller's odometry twist (u, 0, r) for the joints of the rolling motion (u, 0, u k).

    Joint values are wheelsim's (rolling wheel speeds, steering angles); the equations are
    steering_kinematics.cpp's update_from_velocity for the controller's joint count.
    """
    twist = np.array([u, 0.0, u * curvature])
    names = [wh.name for wh in robot.wheels if wh.type == WheelKind.STEERED]
    steer = dict(zip(names, steering_angles(robot.arrays(), twist)))
    kin = kinematics_at(robot, np.array([steer[n] for n in names]))
    speed = dict(zip(kin.wheels, kin.inverse(twist)))
    L = export.value("wheelbase")
    tr = export.value("traction_joints_names")
    st = export.value("steering_joints_names")
    if export.controller == "bicycle_steering_controller":
        v = speed[tr[0]] * export.value("traction_wheel_radius")
        return np.array([v, 0.0, math.tan(steer[st[0]]) * v / L])
    a, T = export.value("traction_wheels_radius"), export.value("traction_track_width")
    if export.controller == "tricycle_steering_controller":
        phi = steer[st[0]]
    else:
        Ts = export.value("steering_track_width")
        tr_r, tl = math.tan(steer[st[0]]), math.tan(steer[st[1]])
        phi = (math.atan(L * tr_r / (L - Ts / 2 * tr_r)) + math.atan(L * tl / (L + Ts / 2 * tl))) / 2
    vr, vl = speed[tr[0]] * a, speed[tr[1]] * a
    if abs(math.tan(phi)) < 1e-300:
        v = (vr + vl) / 2
    else:
        R = L / math.tan(phi)
        v = (vr * R / (R + T / 2) + vl * R / (R - T / 2)) / 2
    return np.array([v, 0.0, math.tan(phi) * v / L])


# ---------------------------------------------------------------- shared

def _only_castors_besides(robot: Robot, w: WheelArrays, drive: np.ndarray, controller: str) -> None:
    """Refuse undriven wheels that constrain the body (a passive fixed wheel); castors are free."""
    for i in range(len(w.names)):
        if i not in drive and w.kind[i] == WheelKind.FIXED:
            raise _refuse(robot, f"wheel {w.names[i]!r} is a passive fixed wheel; {controller} knows only its driven "
                          "wheels, and this one constrains the motion", controller)


def _agree(robot: Robot, W: np.ndarray, W_ctrl: np.ndarray, order: list[str], controller: str) -> None:
    """Refuse when the controller's forward map differs from wheelsim's W (3, n), saying by how much."""
    scale = float(np.max(np.abs(W))) or 1.0
    diff = np.abs(W_ctrl - W)
    if float(diff.max()) > TOL * scale:
        axis, j = np.unravel_index(int(np.argmax(diff)), diff.shape)
        unit = "rad/s" if axis == 2 else "m/s"
        raise _refuse(robot, f"{controller}'s equations would give a twist off by up to {diff.max():.3g} {unit} in "
                      f"{'uvr'[axis]} per rad/s of wheel {order[j]!r} (wheelsim's W has {W[axis, j]:.6g}, the controller "
                      f"{W_ctrl[axis, j]:.6g})", controller)


def _refuse(robot: Robot, why: str, controller: str | None = None, hint: str | None = None) -> ExportError:
    target = controller or "ros2_controllers"
    return ExportError(f"robot {robot.name!r} cannot be exported to {target}: {why}", hint=hint)


def _wrap(x: Any) -> Any:
    """Angles (rad) wrapped into [-pi, pi)."""
    return np.mod(np.asarray(x, float) + np.pi, 2 * np.pi) - np.pi


def _clean(x: float) -> float:
    """Snap round-off (within 4 ulp) off a derived number, so 1.0000000000000002 prints as 1.0."""
    for digits in range(1, 16):
        y = round(x, digits)
        if abs(y - x) <= 4 * np.finfo(float).eps * max(1.0, abs(x)):
            return y
    return x


def _camel(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def to_yaml(export: Ros2Export, source: str) -> str:
    """The parameter file: a controller_manager entry and the controller's ros__parameters, commented."""
    lines = [f"# ros2_controllers parameters for wheelsim robot {export.robot!r} (from {source})",
             f"# controller: {export.controller} ({export.plugin})",
             f"# parameter names and equations read from ros2_controllers {ROS2_CONTROLLERS_COMMIT[:12]}",
             "# joint names are the robot file's wheel names: rename them to your URDF's joints",
             "# units: lengths m, angles rad"]
    lines += [f"# {note}" for note in export.notes]
    lines += ["controller_manager:", "  ros__parameters:", f"    {export.controller}:",
              f"      type: {export.plugin}", "", f"{export.controller}:", "  ros__parameters:"]
    opened: list[str] = []
    for p in export.params:
        *groups, key = p.key.split(".")
        common = 0
        while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
            common += 1
        opened = opened[:common]
        for g in groups[common:]:
            lines.append("    " + "  " * len(opened) + f"{g}:")
            opened.append(g)
        text = "    " + "  " * len(opened) + f"{key}: {_yaml_value(p.value)}"
        lines.append(text + (f"  # {p.comment}" if p.comment else ""))
    return "\n".join(lines) + "\n"


def _yaml_value(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value)  # quoted: a joint named 123 or "on" stays a string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return "0.0" if value == 0 else repr(float(value))
    return str(value)
