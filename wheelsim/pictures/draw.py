"""The robot's shapes, shared by the PNG and the GIF: pure numpy polygons in metres.

Nothing here draws; it only says where things are. Shapes are built once in the body frame
B (x forward, y left) as a :class:`Footprint`, then placed in the ground frame by a pose
(x, y, psi) with :func:`to_world`, for one pose (3,) or many (F, 3) at once, so a whole
animation's polygons are a few array operations.

Each wheel is a rectangle 2a long (along its drive axis x_c, at angle theta from body x) and
``width`` wide, centred at (dx, dy) (for a castor, trailing its swivel axis by d). Roller
wheels carry stripes along the axes of the rollers touching the ground, at angle phi from
x_c: phi = 0 (omni) stripes run along the wheel, mecanum stripes run at +-45 degrees.
Fixed, steered and castor wheels have a plain tyre (no stripes).

Every function that places wheels takes an optional per-wheel angle override ``theta`` of
shape (n,) or (F, n) in radians (absolute, from body x), so steering angles and castor
swivels fit without changing the shapes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..kinematics.steering import hold_while_still, steering_angles
from ..model.robot import Robot, WheelKind
from ..simulation.trajectory import Trajectory

SKID = 1e-6
"""Side slip (rad/s) above which a wheel is drawn as skidding."""

DEFAULT_WIDTH = 0.4
"""A wheel's drawn width when the file gives none, as a fraction of its radius a."""
BODY_MARGIN = 0.15
"""A fitted body reaches this fraction of the wheels' extent beyond them, each side."""
STRIPES_MAX = 9
"""At most this many roller stripes per wheel (more would be a grey blur at GIF scale)."""


@dataclass(frozen=True)
class Footprint:
    """A robot's drawable shapes in the body frame B (x forward, y left), metres, radians.

    Attributes:
        names: wheel names, file order (n,).
        kind: wheel types, file order.
        driven: (n,) bool, wheels with a motor.
        centre: (n, 2) wheel centres (dx, dy); a castor's swivel axis.
        offset: (n,) castor trail d (0 for other wheels): the wheel sits d behind its centre
            along -x_c.
        half: (n, 2) half length a and half width of each wheel rectangle.
        theta: (n,) mounting angles from body x.
        stripes: (n, K, 2, 2) roller stripe segments in each wheel's own frame (x_c, y_c),
            NaN where a wheel has fewer than K stripes.
        body: (4, 2) body rectangle corners, counter-clockwise from front-left.
        heading: (3, 2) a triangle pointing along +x near the body's front.
        size: a characteristic length of the robot (m): the body's diagonal.
    """

    names: tuple[str, ...]
    kind: tuple[WheelKind, ...]
    driven: np.ndarray
    centre: np.ndarray
    offset: np.ndarray
    half: np.ndarray
    theta: np.ndarray
    stripes: np.ndarray
    body: np.ndarray
    heading: np.ndarray
    size: float

    @property
    def n(self) -> int:
        return len(self.names)


def footprint(robot: Robot) -> Footprint:
    """The robot's shapes in B: ``robot.body`` if given, else a rectangle fitted around its wheels."""
    w = robot.arrays()
    widths = np.array([wh.width if wh.width is not None else DEFAULT_WIDTH * wh.a for wh in robot.wheels], float)
    half = np.stack([w.a, widths / 2.0], axis=-1)
    centre = np.stack([w.dx, w.dy], axis=-1)
    if robot.body is not None:
        hl, hw = robot.body.length / 2.0, robot.body.width / 2.0
        cx, cy = robot.body.dx, robot.body.dy
    else:
        corners = _wheel_corners(centre, w.offset, half, w.theta).reshape(-1, 2)
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        # Centred on the wheels (a car's origin is its rear axle, not its middle), reaching
        # past the farthest wheel on each axis, never smaller than a tenth of a metre.
        cx, cy = ((lo + hi) / 2).tolist()
        hl, hw = (np.maximum((hi - lo) / 2 * (1.0 + BODY_MARGIN), 0.05)).tolist()
    body = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]], float) + [cx, cy]
    # A slim arrowhead (apex about 33 deg): a near-equilateral one reads as pointing along
    # whichever edge looks upright once the body is turned.
    tip = 0.9 * hl
    length = 0.4 * min(2 * hl, 2 * hw)
    base, half_base = tip - length, 0.3 * length
    heading = np.array([[tip, 0.0], [base, half_base], [base, -half_base]], float) + [cx, cy]
    stripes = np.stack([_stripes(half[i], w.phi[i]) if k == WheelKind.ROLLER else _no_stripes()
                        for i, k in enumerate(w.kind)]) if len(w.kind) else np.zeros((0, STRIPES_MAX, 2, 2))
    return Footprint(
        names=w.names, kind=w.kind, driven=w.driven, centre=centre, offset=w.offset, half=half,
        theta=w.theta, stripes=stripes, body=body, heading=heading, size=float(np.hypot(2 * hl, 2 * hw)),
    )


def _no_stripes() -> np.ndarray:
    return np.full((STRIPES_MAX, 2, 2), np.nan)


def _stripes(half: np.ndarray, phi: float) -> np.ndarray:
    """Roller stripes of one wheel in its own frame: segments along (cos phi, sin phi),
    evenly spaced across the rectangle |x| <= half[0], |y| <= half[1], clipped to it.

    Returns (STRIPES_MAX, 2, 2), NaN-padded.
    """
    ha, hw = float(half[0]), float(half[1])
    d = np.array([np.cos(phi), np.sin(phi)])
    normal = np.array([-d[1], d[0]])
    reach = ha * abs(d[1]) + hw * abs(d[0])  # half extent of the rectangle along the normal
    count = int(np.clip(np.floor(2 * reach / hw), 2, STRIPES_MAX))  # about one stripe per half width
    c = reach * (2.0 * np.arange(1, count + 1) / (count + 1) - 1.0)
    # Liang-Barsky clip of p(s) = c normal + s d to the rectangle; |cos phi| > 0 always (|phi| < 90).
    lo = np.full(count, -np.inf)
    hi = np.full(count, np.inf)
    for axis, bound in ((0, ha), (1, hw)):
        p0 = c * normal[axis]
        if abs(d[axis]) < 1e-12:
            continue  # the stripe runs parallel to this side; c < reach keeps it inside
        s1, s2 = (-bound - p0) / d[axis], (bound - p0) / d[axis]
        lo, hi = np.maximum(lo, np.minimum(s1, s2)), np.minimum(hi, np.maximum(s1, s2))
    seg = np.stack([c[:, None] * normal + lo[:, None] * d, c[:, None] * normal + hi[:, None] * d], axis=1)
    out = _no_stripes()
    out[:count] = seg
    return out


def rotation(angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 2, 2) for angles (...) in radians, counter-clockwise."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)


def _wheel_corners(centre: np.ndarray, offset: np.ndarray, half: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Wheel rectangles (..., n, 4, 2) in B for angles theta (..., n)."""
    local = np.stack([half * [1, 1], half * [-1, 1], half * [-1, -1], half * [1, -1]], axis=-2)  # (n, 4, 2)
    local = local - np.stack([offset, np.zeros_like(offset)], axis=-1)[:, None, :]
    R = rotation(theta)  # (..., n, 2, 2)
    return np.einsum("...nij,nkj->...nki", R, local) + centre[:, None, :]


def wheel_angles(fp: Footprint, theta: np.ndarray | None = None) -> np.ndarray:
    """Each wheel's drive-axis angle from body x (rad): ``theta`` (n,) or (F, n) if given, else the mounting angles."""
    return fp.theta if theta is None else np.asarray(theta, float)


def wheel_polygons(fp: Footprint, theta: np.ndarray | None = None) -> np.ndarray:
    """Wheel rectangles in B, (n, 4, 2) or (F, n, 4, 2) for per-frame angles (F, n)."""
    return _wheel_corners(fp.centre, fp.offset, fp.half, wheel_angles(fp, theta))


def wheel_stripes(fp: Footprint, theta: np.ndarray | None = None) -> np.ndarray:
    """Roller stripe segments in B, (n, K, 2, 2) or (F, n, K, 2, 2); NaN rows are absent stripes."""
    ang = wheel_angles(fp, theta)
    R = rotation(ang)  # (..., n, 2, 2)
    centre = fp.centre - np.einsum("...nij,nj->...ni", R, np.stack([fp.offset, np.zeros_like(fp.offset)], axis=-1))
    return np.einsum("...nij,nksj->...nksi", R, fp.stripes) + centre[..., :, None, None, :]


def spin_arrows(fp: Footprint, sign: np.ndarray, theta: np.ndarray | None = None, spread: float = 0.7) -> np.ndarray:
    """Triangles (..., n, 3, 2) in B inside each tyre, pointing along +x_c or -x_c by the sign of its speed.

    ``sign`` is (n,) or (F, n) in {-1, 0, +1}; a wheel at rest (0) gets NaN (nothing to draw).
    The arrow shows which way the wheel's contact patch drives (a positive omega drives the
    wheel's x_c forward, DESIGN.md sec. 2). It lies inside the tyre's rectangle, so arrows of
    wheels that touch never overlap; its base spans ``spread`` of the tyre's width (a slimmer
    arrow leaves a narrow tyre dark enough to see).
    """
    sign = np.asarray(sign, float)
    ang = wheel_angles(fp, theta)
    ha, hw = fp.half[:, 0], fp.half[:, 1]
    tip_x = 0.8 * ha
    base_x = -0.45 * ha
    local = np.stack([np.stack([tip_x, np.zeros_like(ha)], -1),
                      np.stack([base_x, spread * hw], -1),
                      np.stack([base_x, -spread * hw], -1)], axis=-2)  # (n, 3, 2)
    s = np.where(sign == 0, np.nan, np.sign(sign))
    local = local * s[..., None, None]  # flips x and y together: a point reflection, still a triangle
    local = local - np.stack([fp.offset, np.zeros_like(fp.offset)], axis=-1)[:, None, :]
    R = rotation(ang)
    return np.einsum("...nij,...nkj->...nki", R, local) + fp.centre[:, None, :]


def enlarged(fp: Footprint, factor: float) -> Footprint:
    """The footprint with every wheel (tyre, stripes, castor trail) ``factor`` times larger about its centre.

    For pictures whose scale would draw the wheels too small to read; the caller says so.
    """
    if factor <= 1.0:
        return fp
    return replace(fp, half=fp.half * factor, offset=fp.offset * factor, stripes=fp.stripes * factor)


def enlargement(fp: Footprint, metres_per_pixel: float, view_px: float, minimum_px: float) -> float:
    """The factor (>= 1) that draws the smallest wheel at least ``minimum_px`` long, capped so that
    the largest wheel is drawn no longer than a quarter of the view (``view_px``, its smaller side).

    Without the cap, a robot whose wheels differ by orders of magnitude (a 1 um wheel beside a
    10 km one) would have its big wheels drawn 1e10 times larger, far outside the picture, where
    the labels placed beside them overflow the font rasteriser. With it, such a small wheel is
    just drawn as small as it is.
    """
    if not fp.n:
        return 1.0
    small = wheel_pixels(fp, metres_per_pixel)
    if small >= minimum_px:
        return 1.0
    large = float(np.max(2 * fp.half[:, 0])) / metres_per_pixel
    return max(1.0, min(minimum_px / small, 0.25 * view_px / large))


def narrow_tyres(fp: Footprint, metres_per_pixel: float, limit_px: float) -> bool:
    """Whether the narrowest tyre (its width) is drawn less than ``limit_px`` pixels wide."""
    return bool(fp.n) and float(np.min(2 * fp.half[:, 1])) / metres_per_pixel < limit_px


def wheel_pixels(fp: Footprint, metres_per_pixel: float) -> float:
    """Length in pixels of the smallest wheel (2a) at that scale."""
    return float(np.min(2 * fp.half[:, 0])) / metres_per_pixel if fp.n else float("inf")


def castor_angles(fp: Footprint, twist: np.ndarray, theta: np.ndarray | None = None) -> np.ndarray:
    """Wheel angles (F, n) with every castor turned to trail the motion of its swivel axis.

    ``twist`` is (F, 3) body twists (u, v, r). A castor's drive axis x_c is drawn along the
    velocity of its swivel point, (u - r dy, v + r dx): an approximation for trajectories
    without swivel angles (a CSV of a robot without castors, say); a simulated run carries
    the castor's true swivel (wheelsim.steering.castor_swivel) and is drawn with that. While that point is still it keeps its
    previous angle (its mounting angle at first). Other wheels keep ``theta`` or their
    mounting angles.
    """
    twist = np.asarray(twist, float)
    base = np.broadcast_to(wheel_angles(fp, theta), (len(twist), fp.n)).copy()
    castors = np.flatnonzero(np.array([k == WheelKind.CASTOR for k in fp.kind], bool))
    if castors.size == 0 or len(twist) == 0:
        return base
    u, v, r = twist[:, 0:1], twist[:, 1:2], twist[:, 2:3]
    vx = u - r * fp.centre[castors, 1]
    vy = v + r * fp.centre[castors, 0]
    base[:, castors] = hold_while_still(np.arctan2(vy, vx), np.hypot(vx, vy) > 1e-9, base[0, castors])
    return base


def path_angles(robot: Robot, fp: Footprint, twist: np.ndarray, theta: np.ndarray | None = None) -> np.ndarray:
    """Every wheel's drawn angle (F, n), radians from body x, along a run with twists (F, 3).

    ``theta`` (n,) or (F, n), when given, is used as is for fixed, roller and steered wheels
    (a schedule that names its steering angles). Otherwise steered wheels point along their
    contact velocity by the steering module's flip rule (wheelsim.steering). Castors always
    swivel to trail their motion.
    """
    twist = np.asarray(twist, float).reshape(-1, 3)
    if theta is None and any(k == WheelKind.STEERED for k in fp.kind) and len(twist):
        w = robot.arrays()
        full = np.broadcast_to(fp.theta, (len(twist), fp.n)).copy()
        steered = np.array([k == WheelKind.STEERED for k in fp.kind])
        full[:, steered] = steering_angles(w, twist)
        theta = full
    return castor_angles(fp, twist, theta)


def trajectory_angles(robot: Robot, fp: Footprint, traj: Trajectory, rows: np.ndarray | None = None) -> np.ndarray:
    """Every wheel's drawn angle (R, n), radians, at ``rows`` of the run (default all N+1):
    the run's own steering and castor swivel angles where the trajectory has them (from a
    simulation or a CSV), else path_angles of the twists at those rows."""
    take = slice(None) if rows is None else rows
    column = {name: i for i, name in enumerate(robot.wheel_names)}
    twist = traj.twist[take]
    theta = None
    if traj.steer is not None:  # the run's own steering: nothing to recompute from the twist
        theta = np.broadcast_to(fp.theta, (len(twist), fp.n)).copy()
        theta[:, [column[n] for n in traj.steer_wheels]] = traj.steer[take]
    angles = path_angles(robot, fp, twist, theta)
    if traj.swivel is not None:
        angles[:, [column[n] for n in traj.castor_wheels]] = traj.swivel[take]
    return angles


def skidding(robot: Robot, traj: Trajectory, rows: np.ndarray | None = None) -> np.ndarray:
    """(R, n) True where a wheel slips at ``rows`` (default all): it slides sideways
    (|side slip| > SKID rad/s) or fights the others along its rolling direction (|slip| > SKID)."""
    take = slice(None) if rows is None else rows
    out = np.zeros((len(traj.t[take]), len(robot.wheels)), bool)
    column = {name: i for i, name in enumerate(robot.wheel_names)}
    if traj.side_slip is not None:
        out[:, [column[n] for n in traj.side_wheels]] |= np.abs(traj.side_slip[take]) > SKID
    if traj.slip is not None and traj.slip.shape[-1] == len(traj.wheels):
        out[:, [column[n] for n in traj.wheels]] |= np.abs(traj.slip[take]) > SKID
    return out


def to_world(points: np.ndarray, pose: np.ndarray, per_pose: bool = False) -> np.ndarray:
    """Body-frame points placed in the ground frame I (x east, y north, psi CCW from x).

    - pose (3,): points (..., 2) -> (..., 2).
    - poses (F, 3): points (..., 2) -> (F, ..., 2), the same shape at every pose; or with
      ``per_pose`` points (F, ..., 2) already carrying one shape per pose -> (F, ..., 2).
    """
    points = np.asarray(points, float)
    pose = np.asarray(pose, float)
    if pose.ndim == 1:
        c, s = np.cos(pose[2]), np.sin(pose[2])
        x, y = points[..., 0], points[..., 1]
        return np.stack([pose[0] + c * x - s * y, pose[1] + s * x + c * y], axis=-1)
    extra = (1,) * (points.ndim - 2 if per_pose else points.ndim - 1)
    c = np.cos(pose[:, 2]).reshape(-1, *extra)
    s = np.sin(pose[:, 2]).reshape(-1, *extra)
    x0 = pose[:, 0].reshape(-1, *extra)
    y0 = pose[:, 1].reshape(-1, *extra)
    x, y = points[..., 0], points[..., 1]
    return np.stack([x0 + c * x - s * y, y0 + s * x + c * y], axis=-1)


def outline_points(fp: Footprint, theta: np.ndarray | None = None) -> np.ndarray:
    """Every corner that bounds the drawn robot in B: (P, 2), or (F, P, 2) for per-frame angles."""
    wheels = wheel_polygons(fp, theta)
    body = fp.body if wheels.ndim == 3 else np.broadcast_to(fp.body, (*wheels.shape[:-3], 4, 2))
    return np.concatenate([body, wheels.reshape(*wheels.shape[:-3], -1, 2)], axis=-2)


EXTENT_SAMPLES = 1024
"""Poses at which :func:`extent` places the whole outline (plus the path's extreme rows)."""


def extent_rows(poses: np.ndarray, samples: int = EXTENT_SAMPLES) -> np.ndarray:
    """Rows of a path (N, 3) that bound it: evenly spaced ones and those of its extreme x and y."""
    n = len(poses)
    if n <= samples:
        return np.arange(n)
    even = np.round(np.linspace(0, n - 1, samples)).astype(np.int64)
    ends = []
    for column in (0, 1):  # a contiguous copy of one column: argmin of a strided one is several times slower
        values = np.ascontiguousarray(poses[:, column])
        ends += [int(np.argmin(values)), int(np.argmax(values))]
        del values
    return np.unique(np.concatenate([even, np.array(ends, np.int64)]))


def extent(fp: Footprint, poses: np.ndarray, theta: np.ndarray | None = None) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) in m of the robot drawn along a path with poses (F, 3).

    ``theta`` may be None (mounting angles), (n,) or (F, n) per-pose wheel angles. The
    outline is placed at :func:`extent_rows` only (at most about 1000 poses, never an
    (F, points, 2) array), so the box may miss a part of the robot that pokes out between
    two sampled poses away from the path's extremes; the path itself is always inside.
    """
    poses = np.asarray(poses, float).reshape(-1, 3)
    rows = extent_rows(poses)
    per_pose = theta is not None and np.ndim(theta) == 2
    if per_pose and len(np.asarray(theta)) != len(poses):
        raise ValueError(f"extent: {len(np.asarray(theta))} rows of wheel angles for {len(poses)} poses")
    angles = None if theta is None else (np.asarray(theta)[rows] if per_pose else theta)
    world = to_world(outline_points(fp, angles), poses[rows], per_pose=per_pose)  # (R, P, 2)
    x, y = poses[:, 0], poses[:, 1]
    return (float(min(np.nanmin(world[..., 0]), np.min(x))), float(max(np.nanmax(world[..., 0]), np.max(x))),
            float(min(np.nanmin(world[..., 1]), np.min(y))), float(max(np.nanmax(world[..., 1]), np.max(y))))


def equal_limits(box: tuple[float, float, float, float], aspect: float, margin: float = 0.08,
                 minimum: float = 1.0) -> tuple[float, float, float, float]:
    """Axis limits around ``box`` with equal scale on x and y for a plot area ``aspect`` = width/height.

    The box grows by ``margin`` of its size on every side and to at least ``minimum`` metres
    across, then the short side grows until the metres-per-pixel match.
    """
    xmin, xmax, ymin, ymax = box
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    w = max(xmax - xmin, minimum) * (1 + 2 * margin)
    h = max(ymax - ymin, minimum) * (1 + 2 * margin)
    if w / h < aspect:
        w = h * aspect
    else:
        h = w / aspect
    return cx - w / 2, cx + w / 2, cy - h / 2, cy + h / 2


def wheel_signs(fp: Footprint, wheels: tuple[str, ...], omega: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Spin signs (F, n) in {-1, 0, 1} for every wheel of the footprint.

    ``omega`` (F, m) has one column per name in ``wheels`` (a trajectory's driven wheels);
    wheels without a column (undriven, castors) are 0.
    """
    omega = np.atleast_2d(np.asarray(omega, float))
    out = np.zeros((len(omega), fp.n))
    col = {name: j for j, name in enumerate(wheels)}
    for i, name in enumerate(fp.names):
        if name in col:
            o = omega[:, col[name]]
            out[:, i] = np.where(np.abs(o) > tol, np.sign(o), 0.0)
    return out
