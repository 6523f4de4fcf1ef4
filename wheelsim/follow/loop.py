"""The closed loop: every control step a controller's twist, inverse kinematics with the motor
limits, and one exact SE(2) step (docs/design.md, Integration).

Pure numpy and math; no I/O. Frames: poses (x, y, psi) in the ground frame I (m, m, rad),
twists (u, v, r) in the body frame B. The loop is per step by nature (the next twist depends
on the pose the last one reached), so each step is kept to a few scalar operations and
small array products, each the simulator's own formula: the flip rule, the steering clip and
slew, the forward map W, and the SE(2) step (``integrate.arc``'s operations, to the bit).
The Trajectory is then assembled by the simulator from the applied wheel speeds, twists and
steering (``simulator._run``: ``integrate``'s poses, slip, steering and castor swivel
angles), so ``follow`` writes the columns ``run`` writes for the same robot.

Controllers:

``pure-pursuit`` (differential drives, cars, anything that moves along its x axis)
    Aim at the path point a lookahead L further along the path than the nearest point;
    drive the arc through it tangent to the heading, curvature kappa = 2 y_B / d^2 (y_B the
    point's body-frame lateral offset, d its distance). A car's steering limits bound kappa
    (its minimum turning radius); a path that needs a tighter turn is refused up front.
``pose`` (omnidirectional robots: mecanum, omni, swerve)
    Translate toward the same lookahead point at the asked speed and turn the heading
    toward the path's psi (or hold the start heading when the path gives none) with a
    proportional gain: r = K_PSI * (psi_ref - psi), wrapped to half a turn.

Both slow down over the last lookahead before the goal (to at least MIN_SPEED_FRACTION
of the speed) and stop when the goal is within the tolerance.

Limits, every step: the controller's twist is desaturated as a whole into max_speed
(WPILib's desaturateWheelSpeeds); steering angles are clipped to max_steer and slewed at
max_steer_rate; the change of wheel speeds is scaled as a whole to stay within max_accel
(the controller plans within the motors' acceleration, so the twist changes along the asked
direction). Where steering or acceleration kept the wheels from the asked twist, the twist
applied is the least-squares twist of what the wheels do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import KinematicsError, OptionError
from ..kinematics.drive import Drive
from ..kinematics.jacobian import Kinematics
from ..kinematics.limits import Limits, curvature_limits, slew_step, twist_set
from ..kinematics.steering import steering_angles
from ..model.robot import Robot
from ..simulation.limiting import _clip_steer
from ..simulation.plan import Plan, extend
from ..simulation.se2 import sinc
from ..simulation.simulator import _run
from ..simulation.timegrid import count_text, step_count
from ..simulation.trajectory import Trajectory
from .path import Path

CONTROLLERS = ("auto", "pure-pursuit", "pose")
K_PSI = 2.0
"""Heading gain of the pose controller, rad/s per rad of heading error."""
MIN_SPEED_FRACTION = 0.1
"""Near the goal the speed falls in proportion to the distance left, but not below this fraction."""
MAX_FOLLOW_STEPS = 2_000_000
"""Most control steps one follow may take."""


@dataclass(frozen=True)
class FollowResult:
    """A followed path.

    Attributes:
        trajectory: the run (t, pose, twist, omega, steer...), as ``run`` makes it.
        reference: (N+1, 3) the nearest path point (x, y, m) and the path's psi there (rad; NaN
            when the path gives none) at each state.
        cross_track: (N+1,) signed distance from the path, m, left of it positive.
        reached: whether the goal came within the tolerance.
        time: s, when it was reached (else the last time simulated).
        controller: the controller used; lookahead: m; speed: m/s asked.
        desaturated: steps whose twist was scaled into the speed limits.
        min_radius: the robot's minimum turning radius (m), inf when unlimited.
    """

    trajectory: Trajectory
    reference: np.ndarray
    cross_track: np.ndarray
    reached: bool
    time: float
    controller: str
    lookahead: float
    speed: float
    desaturated: int
    min_radius: float

    @property
    def max_cross_track(self) -> float:
        return float(np.max(np.abs(self.cross_track)))

    @property
    def rms_cross_track(self) -> float:
        return float(np.sqrt(np.mean(self.cross_track**2)))


def default_lookahead(robot: Robot, speed: float) -> float:
    """The default lookahead, m: twice the robot's characteristic length, or one second of travel
    at the speed (up to four lengths) if that is longer, and at least 0.2 m: long enough to be
    smooth, short enough to keep to the path."""
    kin = Kinematics.of(robot)
    return max(0.2, 2.0 * kin.length, min(speed * 1.0, 4.0 * kin.length))


def follow(robot: Robot, path: Path, *, controller: str = "auto", speed: float = 0.5, lookahead: float | None = None,
           tolerance: float = 0.05, duration: float | None = None, dt: float = 0.01,
           initial: tuple[float, float, float] | np.ndarray | None = None) -> FollowResult:
    """Drive ``robot`` along ``path`` until the goal is within ``tolerance`` or ``duration`` runs out.

    Args:
        robot: the robot (its limits in the file apply).
        path: the path (ground frame).
        controller: ``auto`` (``pose`` for robots that can make every twist, else
            ``pure-pursuit``), ``pure-pursuit`` or ``pose``.
        speed: m/s asked along the path (limits may scale it down).
        lookahead: m (default :func:`default_lookahead`).
        tolerance: m, how close to the goal counts as reached.
        duration: s, the longest it may try (default: three times the path at the speed, plus 10 s).
        dt: control and integration step, s.
        initial: start pose (x m, y m, psi rad); default the path's first point, heading along
            its first segment (or the path's psi there).

    Raises:
        KinematicsError: the robot cannot follow this path (a turn tighter than its minimum
            radius, a controller it cannot use). OptionError: bad values.
    """
    L, n_max = _options(robot, path, controller, speed, lookahead, tolerance, duration, dt)
    kin = Kinematics.of(robot)
    kin.require_driven()
    ctl = _controller(robot, kin, path, controller, L)
    if ctl.kind == "pure-pursuit":
        _refuse_cusps(robot, path)
    eta = _initial(path, initial)
    _check_resolution(path, eta, speed, dt)
    wheels = _Wheels(robot, kin, Limits.of(robot), dt)
    run = _drive(path, ctl, wheels, eta, n_max, speed, L, tolerance, dt)
    if run.steps == 0:
        raise KinematicsError(f"the robot starts at the goal of {path.source} (within {tolerance:g} m): nothing to follow",
                              source="path")
    traj = _trajectory(robot, kin, wheels.drive, eta, run, dt)
    return FollowResult(traj, run.refs, run.cross, run.reached, float(traj.t[-1]), ctl.kind, L, float(speed),
                        run.desaturated, ctl.min_radius if ctl.min_radius > 0 else math.inf)


CUSP_COS = math.cos(math.radians(170.0))
"""A path that turns by more than 170 degrees at a point turns back on itself there (a cusp)."""


def _refuse_cusps(robot: Robot, path: Path) -> None:
    """Refuse (KinematicsError naming ``path``) a path that turns back on itself, for pure pursuit.

    At a cusp the target a lookahead further along lies behind the robot, where pure pursuit's
    curvature 2 y_B / d^2 tends to 0: a differential drive or a car drives on, away from the
    path, or circles a target that sits on itself. The pose controller (robots that can make
    every twist) goes through cusps.
    """
    step = np.diff(path.xy, axis=0)
    length = np.hypot(step[:, 0], step[:, 1])
    keep = length > 1e-12 * max(1.0, path.length)  # repeated points make no direction
    if np.count_nonzero(keep) < 2:
        return
    unit, ends = step[keep] / length[keep, None], path.xy[1:][keep]
    turn = np.einsum("ij,ij->i", unit[:-1], unit[1:])
    if np.any(turn < CUSP_COS):
        at = ends[int(np.argmax(turn < CUSP_COS))]
        raise KinematicsError(f"the path turns back on itself near ({at[0]:.4g}, {at[1]:.4g}) m: robot "
                              f"{robot.name!r} follows by pure pursuit, which cannot take a cusp",
                              source=path.source, hint="split the path at the cusp and follow each part")


def _options(robot: Robot, path: Path, controller: str, speed: float, lookahead: float | None, tolerance: float,
             duration: float | None, dt: float) -> tuple[float, int]:
    """The options checked: the lookahead (m) and the most control steps the run may take."""
    for name, value in (("speed", speed), ("tolerance", tolerance), ("dt", dt)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise OptionError(f"must be a positive number, got {value!r}", source=name)
    if controller not in CONTROLLERS:
        raise OptionError(f"unknown controller {controller!r}", source="controller",
                          hint="choose " + ", ".join(CONTROLLERS))
    # the default never reaches past the path's end: a short path is followed to its goal
    L = min(default_lookahead(robot, speed), path.length) if lookahead is None else float(lookahead)
    if not (math.isfinite(L) and L > 0):
        raise OptionError(f"must be a positive distance, got {lookahead!r}", source="lookahead")
    if lookahead is not None and L > path.length:  # every target would be the goal: it ends where it starts
        raise OptionError(f"{L:.3g} m is longer than the path ({path.length:.3g} m)", source="lookahead",
                          hint=f"a lookahead under {path.length:.3g} m")
    if L < speed * dt:  # a target nearer than one step's travel is overshot every step: the robot chatters
        if lookahead is None:
            raise OptionError(f"{speed:g} m/s travels {speed * dt:.3g} m a step (dt {dt:g} s), more than the default "
                              f"lookahead of {L:.3g} m", source="speed", hint="a lower speed, a smaller dt, or a "
                              "longer lookahead")
        raise OptionError(f"{L:.3g} m is less than one step's travel (speed {speed:g} m/s x dt {dt:g} s = "
                          f"{speed * dt:.3g} m)", source="lookahead", hint="a longer lookahead, or a smaller dt")
    total = 3.0 * path.length / speed + 10.0 if duration is None else float(duration)
    if duration is None and not total / dt <= MAX_FOLLOW_STEPS:  # no duration given: the path's length decides
        raise OptionError(f"following {path.length:.6g} m at {speed:g} m/s takes up to {total:.6g} s (three times "
                          f"the path at the speed, plus 10 s), {count_text(total / dt)} control steps of dt {dt:g} s; "
                          f"at most {MAX_FOLLOW_STEPS:,}", source=path.source,
                          hint="a shorter path, a higher speed or a larger dt")
    n_max = step_count(round(total / dt) * dt if duration is None else total, dt)
    if n_max > MAX_FOLLOW_STEPS:
        raise OptionError(f"{n_max:,} control steps; at most {MAX_FOLLOW_STEPS:,}", source="duration",
                          hint="a larger dt or a shorter duration")
    return L, n_max


@dataclass(frozen=True)
class _Controller:
    """The controller chosen for a robot: its kind, the twists it may ask for, the curvature bounds.

    basis (3, k): the robot's twist set; ur (2, k) its u and r rows; k_lo, k_hi: curvature
    bounds, 1/m (+-inf when unlimited); min_radius: m (0 when unlimited).
    """

    kind: str
    basis: np.ndarray
    ur: np.ndarray
    k_lo: float
    k_hi: float
    min_radius: float


def _controller(robot: Robot, kin: Kinematics, path: Path, controller: str, L: float) -> _Controller:
    """The controller for this robot, refusing one it cannot use and a path tighter than it can turn."""
    ts = twist_set(robot, kin)
    basis = ts.basis
    kind = ("pose" if ts.dimension == 3 else "pure-pursuit") if controller == "auto" else controller
    if kind == "pose" and ts.dimension < 3:
        raise KinematicsError(f"robot {robot.name!r} cannot make every twist (it moves in {ts.dimension} of 3 "
                              "directions), so the pose controller cannot steer it", source="controller",
                              hint="use --controller pure-pursuit")
    ur = basis[[0, 2], :]
    if kind == "pure-pursuit" and np.linalg.matrix_rank(ur, tol=1e-9) < 2:
        raise KinematicsError(f"robot {robot.name!r} cannot drive forward and turn independently, so pure "
                              "pursuit cannot steer it", source="controller")
    forward = np.array([1.0, 0.0, 0.0])
    k_lo, k_hi = curvature_limits(ts, forward) if len(ts.G) else (-math.inf, math.inf)
    # the larger of the left and right minimum radii (equal for a symmetric car)
    min_radius = max(1.0 / k_hi if math.isfinite(k_hi) else 0.0, -1.0 / k_lo if math.isfinite(k_lo) else 0.0)
    if kind == "pure-pursuit" and min_radius > 0:
        need, where = path.tightest_turn(L)
        if need < min_radius * (1 - 1e-6):
            raise KinematicsError(
                f"robot {robot.name!r} cannot follow {path.source}: near ({round(where[0], 6) + 0.0:.3g}, "
                f"{round(where[1], 6) + 0.0:.3g}) m the path "
                f"turns with a radius of {need:.3g} m at lookahead {L:.3g} m, tighter than its minimum turning radius "
                f"{min_radius:.3g} m (set by max_steer)", source="path",
                hint=f"a smoother path, or a longer --lookahead (a right-angle corner needs at least "
                     f"{math.sqrt(2) * min_radius:.3g} m)")
    return _Controller(kind, basis, ur, k_lo, k_hi, min_radius)


@dataclass
class _Run:
    """What the loop did: per step the applied twist (steps, 3), the wheel speeds (steps, n) and
    those the controller asked for before the limits, the steering angles (steps, m) or None;
    per state (steps + 1 rows) the reference and the cross-track error."""

    twists: np.ndarray
    omegas: np.ndarray
    commands: np.ndarray
    steers: np.ndarray | None
    refs: np.ndarray
    cross: np.ndarray
    steps: int
    reached: bool
    desaturated: int


def _drive(path: Path, ctl: _Controller, wheels: _Wheels, eta: np.ndarray, n_max: int, speed: float, L: float,
           tolerance: float, dt: float) -> _Run:
    """The closed loop, one control step at a time (the next twist depends on the pose the last reached)."""
    n = len(wheels.kin.wheels)
    twists = np.empty((n_max, 3))
    omegas = np.empty((n_max, n))
    commands = np.empty((n_max, n))  # the wheel speeds the controller's twist asked for, before the limits
    steers = None if wheels.drive is None else np.empty((n_max, len(wheels.drive.steered)))
    refs = np.full((n_max + 1, 3), np.nan)
    cross = np.empty(n_max + 1)
    k_ct = 2.0 * speed / L
    goal = path.xy[-1]
    x, y, psi = (float(c) for c in eta)
    psi_hold = psi
    prog = 0.0
    desaturated = 0
    reached = False
    lstsq_ur = np.linalg.pinv(ctl.ur)  # (k, 2): the twist in the set's subspace with given u, r
    steps = n_max
    for k in range(n_max + 1):
        s_near, ref, ct = _nearest(path, x, y, prog, L)
        prog = s_near
        refs[k, :2] = ref
        cross[k] = ct
        psi_ref = path.at(s_near)[1] if path.psi is not None else None
        if psi_ref is not None:
            refs[k, 2] = psi_ref
        remaining = path.length - s_near
        to_goal = math.hypot(goal[0] - x, goal[1] - y)
        if remaining <= L + tolerance and to_goal <= tolerance:
            reached, steps = True, k
            break
        if k == n_max:
            break
        target, _ = path.at(s_near + L)
        v_ask = speed * (min(1.0, max(MIN_SPEED_FRACTION, to_goal / L)) if remaining <= L else 1.0)
        if ctl.kind == "pure-pursuit":
            zeta = _pure_pursuit(ctl, lstsq_ur, x, y, psi, target, v_ask)
        else:
            # the last stretch straight for the goal, before it along the path's tangent
            aim = (goal[0], goal[1]) if remaining <= L else None
            zeta = _pose_control(path, x, y, psi, s_near, ref, aim, v_ask, k_ct, psi_hold if psi_ref is None else psi_ref)
        applied, scaled = wheels.step(zeta, commands[k], omegas[k])
        desaturated += scaled
        twists[k] = applied
        if steers is not None:
            steers[k] = wheels.steer
        x, y, psi = _step(x, y, psi, float(applied[0]), float(applied[1]), float(applied[2]), dt)
    return _Run(twists[:steps], omegas[:steps], commands[:steps], None if steers is None else steers[:steps],
                refs[:steps + 1], cross[:steps + 1], steps, reached, desaturated)


def _pure_pursuit(ctl: _Controller, lstsq_ur: np.ndarray, x: float, y: float, psi: float,
                  target: tuple[float, float], v_ask: float) -> np.ndarray:
    """Pure pursuit's twist (3,): the arc tangent to the heading through ``target`` (m, ground
    frame), curvature kappa = 2 y_B / d^2 kept within the robot's bounds, at v_ask m/s; the
    twist of the robot's set with that u and r = kappa u (``lstsq_ur`` (k, 2): pinv of the set's u, r rows)."""
    c, s = math.cos(psi), math.sin(psi)
    ex, ey = target[0] - x, target[1] - y
    xb, yb = c * ex + s * ey, -s * ex + c * ey
    d2 = xb * xb + yb * yb
    kappa = 2.0 * yb / d2 if d2 > 1e-18 else 0.0
    kappa = min(max(kappa, ctl.k_lo * (1 - 1e-9)), ctl.k_hi * (1 - 1e-9))
    return ctl.basis @ (lstsq_ur @ np.array([v_ask, kappa * v_ask]))


def _pose_control(path: Path, x: float, y: float, psi: float, s_near: float, ref: np.ndarray,
                  goal: tuple[float, float] | None, v_ask: float, k_ct: float, want: float) -> np.ndarray:
    """The pose controller's twist (3,): at v_ask m/s straight for ``goal`` when given (the last
    stretch), else along the path's tangent at s_near pulled back toward ``ref`` (the nearest
    point) at k_ct 1/s; the heading turned toward ``want`` (rad) at K_PSI."""
    if goal is not None:
        gx, gy = goal[0] - x, goal[1] - y
        dist = math.hypot(gx, gy)
        vx, vy = (v_ask * gx / dist, v_ask * gy / dist) if dist > 1e-12 else (0.0, 0.0)
    else:
        tx, ty = path.tangent(s_near)
        vx = v_ask * tx + k_ct * (ref[0] - x)
        vy = v_ask * ty + k_ct * (ref[1] - y)
    err = (want - psi + math.pi) % (2 * math.pi) - math.pi
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * vx + s * vy, -s * vx + c * vy, K_PSI * err])


class _Wheels:
    """The wheels' side of a control step, each piece the simulator's own (one formula each).

    Inverse kinematics: kin.M, and for steered wheels the flip rule
    (:func:`~wheelsim.kinematics.steering.steering_angles`) and their rolling speed at those angles. Steering limits: the simulator's
    clip (``limiting._clip_steer``) and the one step of its slew (``limits.slew_step``). Forward
    kinematics where the wheels could not do what was asked: ``Drive.twist_of`` (the one builder
    of W at the steering angles), or kin.W.

    State between steps: ``steer`` (m,) the steering angles (rad; (0,) without steered wheels),
    ``omega`` (n,) the last wheel speeds (rad/s), from rest.
    """

    def __init__(self, robot: Robot, kin: Kinematics, lim: Limits, dt: float) -> None:
        self.kin = kin
        self.lim = lim
        self.arrays = robot.arrays()
        self.drive = Drive(robot) if self.arrays.steered.any() else None
        self.steer: np.ndarray = np.zeros(0) if self.drive is None else self.drive.rest.copy()
        self.omega = np.zeros(len(kin.wheels))
        self.accel = lim.max_accel * dt
        self.steer_rate = lim.max_steer_rate * dt
        self.steer_slewed = bool(np.isfinite(lim.max_steer_rate).any())
        # driven wheels (kin.wheels order) that steer
        self._driven_steered = self.arrays.steered[np.asarray(self.arrays.driven, dtype=bool)]

    def step(self, zeta: np.ndarray, command: np.ndarray, omega_out: np.ndarray) -> tuple[np.ndarray, bool]:
        """One step for the controller's twist zeta (3,): the twist applied (3,) and whether it was
        desaturated. Writes the wheel speeds asked for (before the limits) into ``command`` and
        those turned into ``omega_out`` (n,); updates ``steer`` and ``omega``."""
        lim = self.lim
        exact = True  # the wheels make zeta (times the desaturation scale) exactly
        omega = self.kin.M @ zeta
        if self.drive is not None:
            target = steering_angles(self.arrays, zeta, self.steer)
            if self._driven_steered.any():
                # a steered wheel's speed: its contact velocity along its drive axis, turned to
                # ``target`` (the row of jacobian.system at that angle, for one twist: building the
                # whole system every step would double a control step's time)
                u, v, r = float(zeta[0]), float(zeta[1]), float(zeta[2])
                w = self.arrays
                st = w.steered
                vx, vy = u - r * w.dy[st], v + r * w.dx[st]
                rolling = (np.cos(target) * vx + np.sin(target) * vy) / w.a[st]
                omega[self._driven_steered] = rolling[w.driven[st]]
            limited = _clip_steer(target, self.drive.rest, lim.max_steer)
            if self.steer_slewed:
                limited = slew_step(self.steer, limited, self.steer_rate)
            exact = bool(np.all(limited == target))
            self.steer = limited
        command[:] = omega
        worst = float(np.max(np.abs(omega) / lim.max_speed)) if lim.speed_limited else 0.0
        scale = 1.0
        if worst > 1.0:
            scale = 1.0 / worst
            omega = omega * scale
        if lim.accel_limited:
            # the controller asks for no more than max_accel allows: the whole change of wheel
            # speeds is scaled by one factor (desaturation of the acceleration), so the twist
            # changes along the asked direction instead of wheel by wheel
            gap = omega - self.omega
            over = float(np.max(np.abs(gap) / self.accel))
            if over > 1.0:
                omega = self.omega + gap / over
                exact = False
        self.omega = omega
        omega_out[:] = omega
        if exact:
            return zeta * scale, worst > 1.0
        if self.drive is None:
            return self.kin.W @ omega, worst > 1.0
        # the wheels did not do what was asked: the least-squares twist of what they do
        return self.drive.twist_of(omega[None], self.steer[None])[0], worst > 1.0


def _initial(path: Path, initial: tuple[float, float, float] | np.ndarray | None) -> np.ndarray:
    if initial is not None:
        eta = np.asarray(initial, dtype=float)
        if eta.shape != (3,) or not np.all(np.isfinite(eta)):
            raise OptionError(f"initial pose must be 3 finite numbers (x m, y m, psi rad), got {initial!r}",
                              source="initial")
        return eta
    d = path.xy[1] - path.xy[0]
    psi = float(path.psi[0]) if path.psi is not None else math.atan2(d[1], d[0])
    return np.array([path.xy[0, 0], path.xy[0, 1], psi])


STEP_RESOLUTION = 1e-3
"""The float64 spacing of the run's coordinates may be at most this fraction of one step's travel."""


def _check_resolution(path: Path, eta: np.ndarray, speed: float, dt: float) -> None:
    """Refuse (OptionError naming ``path``, or ``initial`` when the start is the far one) coordinates
    so large that float64 cannot resolve a step's travel there: at 1e15 m its spacing is 0.125 m,
    and a robot moving 5 mm a step stood still, 'ended 10 m from the goal' of a 2 m path."""
    far_path = float(np.max(np.abs(path.xy)))
    far = max(far_path, abs(float(eta[0])), abs(float(eta[1])))
    spacing = math.ulp(far)
    if spacing > STEP_RESOLUTION * speed * dt:
        raise OptionError(f"coordinates reach {far:.3g} m, where float64 numbers are {spacing:.3g} m apart: more than "
                          f"{STEP_RESOLUTION:g} of a step's travel ({speed * dt:.3g} m)",
                          source=path.source if far_path >= far else "initial",
                          hint="subtract a local origin from the path and the start")


def _step(x: float, y: float, psi: float, u: float, v: float, r: float, dt: float) -> tuple[float, float, float]:
    """One exact SE(2) step of a held twist, in scalars: the chord ``dt sinc(r dt / 2) R(psi_m) (u, v)``
    with se2's sinc and the heading at mid-step psi_m = psi + r dt / 2, operation for operation
    what :func:`wheelsim.simulation.integrate.arc` computes for one step (a test checks they agree
    to the bit), without its array set-up, which would be most of a control step's time."""
    h = 0.5 * r * dt
    k = float(sinc(np.array(h))) * dt
    m = psi + h
    c, s = math.cos(m), math.sin(m)
    return (c * u - s * v) * k + x, (s * u + c * v) * k + y, dt * r + psi


def _nearest(path: Path, x: float, y: float, prog: float, L: float) -> tuple[float, np.ndarray, float]:
    """Nearest path point to (x, y) among segments near the progress ``prog`` (m of arclength):
    (its arclength, the point (2,), signed cross-track distance, left positive).

    Searching only from a lookahead behind to two ahead keeps a figure-8's crossing from
    jumping the robot to the other loop.
    """
    s = path.s
    i0 = path.segment(prog - L)
    i1 = max(min(path.segment(prog + 2 * L + 1e-9) + 1, len(s) - 1), i0 + 1)
    a = path.xy[i0:i1]
    d = path.xy[i0 + 1:i1 + 1] - a
    seg2 = np.einsum("ij,ij->i", d, d)
    px, py = x - a[:, 0], y - a[:, 1]
    f = np.clip((px * d[:, 0] + py * d[:, 1]) / seg2, 0.0, 1.0)
    qx, qy = a[:, 0] + f * d[:, 0], a[:, 1] + f * d[:, 1]
    dist2 = (x - qx) ** 2 + (y - qy) ** 2
    j = int(np.argmin(dist2))
    near = np.flatnonzero(dist2 <= (math.sqrt(float(dist2[j])) + 1e-9) ** 2)
    if len(near) > 1:
        # Where legs overlap (a path that retraces itself) a point is as near on several legs:
        # take the one whose arclength is nearest the progress, and of two as near the one
        # ahead, so progress neither turns back at a cusp nor jumps a leg ahead.
        arc = s[i0 + near] + f[near] * np.sqrt(seg2[near])
        gap = np.abs(arc - prog)
        ties = np.flatnonzero(gap <= float(np.min(gap)) + 1e-9)
        j = int(near[ties[np.argmax(arc[ties])]])
    side = d[j, 0] * (y - qy[j]) - d[j, 1] * (x - qx[j])
    dist = math.sqrt(float(dist2[j]))
    return float(s[i0 + j] + f[j] * math.sqrt(seg2[j])), np.array([qx[j], qy[j]]), dist if side >= 0 else -dist


def _trajectory(robot: Robot, kin: Kinematics, drive: Drive | None, eta: np.ndarray, run: _Run, dt: float) -> Trajectory:
    """The Trajectory of the applied twists, assembled by the simulator itself (``simulator._run``:
    ``integrate``'s exact poses, slip where the wheels can fight, steering and castor swivel
    angles), so ``follow`` carries the columns ``run`` does for the same robot."""
    plan = Plan(run.omegas, run.twists, run.steps, "hold", run.steers)
    traj = _run(robot, kin, plan, run.steps * dt, dt, eta, "exact", drive)
    if not np.array_equal(run.commands, run.omegas):  # the limits changed something: say where, as run does
        traj = replace(traj, command=extend(run.commands))
    return traj
