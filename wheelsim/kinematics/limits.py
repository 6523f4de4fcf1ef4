"""Motor limits and the twists a robot can make (docs/design.md and the README's limits section).

Pure numpy; scipy (linprog, SLSQP) is imported inside the functions that need it, and only for
robots with steered wheels (or when asked for the LP cross-check): a polytope needs none.
Frames and units: twists zeta = (u, v, r) in the body frame B (m/s, m/s, rad/s), wheel
speeds in rad/s, angles in radians. Shapes: twists (3,) or (N, 3), wheel speeds (n,) or (N, n).

The achievable set is every twist the wheels can make without skidding, with every driven
wheel within its ``max_speed``::

    T = {zeta in A : |omega_i(zeta)| <= max_speed_i for every limited driven wheel i,
                     |steering angle_j(zeta) - theta_j| <= max_steer_j (flip rule) for steered wheels j}

where A is the subspace of twists the wheels can make at all (``Kinematics.inverse`` accepts
them; fixed wheels' sliding rows are zero; steered wheels steer, so their sliding rows are
satisfied by turning). For wheels that do not steer omega_i = M_i zeta is linear and T is a
convex polytope: its slices and bounding box are computed exactly (
numpy vertex enumeration; linear programming as a cross-check). A driven steered wheel's speed is
|contact velocity| / a, a second-order cone, and a steering limit splits the set into
forward and reversed branches; those parts use exact ray scaling (every boundary point is
exact; curves are drawn through many of them) and convex optimisation per branch.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..model.robot import Robot, WheelKind
from .drive import Drive
from .jacobian import AXES, RANK_TOL, Kinematics, contact_rows

TIGHT = 1e-9
"""A wheel whose speed is within this fraction of the busiest one is also named as limiting."""


@dataclass(frozen=True)
class Limits:
    """A robot's motor and steering limits as arrays, SI units and radians; inf where none.

    Attributes:
        wheels: driven wheel names (the columns of wheel-speed arrays).
        max_speed: (n,) rad/s.
        max_accel: (n,) rad/s^2.
        steer_wheels: steered wheel names (the columns of steering arrays).
        max_steer: (m,) rad either side of each steered wheel's theta.
        max_steer_rate: (m,) rad/s.
    """

    wheels: tuple[str, ...]
    max_speed: np.ndarray
    max_accel: np.ndarray
    steer_wheels: tuple[str, ...]
    max_steer: np.ndarray
    max_steer_rate: np.ndarray

    @classmethod
    def of(cls, robot: Robot) -> Limits:
        """The limits of ``robot``'s wheels, in file order within each group.

        The driven wheels (castors never are) give ``wheels``, ``max_speed`` (rad/s) and
        ``max_accel`` (rad/s^2), the steered wheels ``steer_wheels``, ``max_steer`` (rad) and
        ``max_steer_rate`` (rad/s): the file's ``angle_unit`` (degrees or radians, and per
        second) converted to radians. A limit the file leaves out is inf.
        """
        scale = math.radians(1.0) if robot.angle_unit == "deg" else 1.0
        driven = [w for w in robot.wheels if w.driven and w.type.can_drive]
        steered = [w for w in robot.wheels if w.type is WheelKind.STEERED]

        def arr(values: list[float | None], k: float = 1.0) -> np.ndarray:
            return np.array([math.inf if v is None else v * k for v in values], dtype=float)

        return cls(tuple(w.name for w in driven), arr([w.max_speed for w in driven]), arr([w.max_accel for w in driven]),
                   tuple(w.name for w in steered), arr([w.max_steer for w in steered], scale),
                   arr([w.max_steer_rate for w in steered], scale))

    @property
    def speed_limited(self) -> bool:
        return bool(np.isfinite(self.max_speed).any())

    @property
    def accel_limited(self) -> bool:
        return bool(np.isfinite(self.max_accel).any())

    @property
    def steer_limited(self) -> bool:
        return bool(np.isfinite(self.max_steer).any() or np.isfinite(self.max_steer_rate).any())

    @property
    def any(self) -> bool:
        return self.speed_limited or self.accel_limited or self.steer_limited


# --------------------------------------------------------------------------------------
# per-wheel limits on commands


def desaturate(omega: np.ndarray, max_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scale whole rows of wheel speeds so the busiest wheel sits exactly at its limit.

    WPILib's ``desaturateWheelSpeeds`` with a limit per wheel: ``s = min(1, min_i max_i / |omega_i|)``.
    Scaling every wheel by one factor keeps the twist's direction (omega = M zeta is linear,
    and a steered wheel's angle does not change when its contact velocity is scaled).

    Args:
        omega: (n,) or (N, n) wheel speeds, rad/s (a steered wheel's after the flip rule:
            its sign says forward or reversed, its magnitude is what the motor turns).
        max_speed: (n,) rad/s, inf for a wheel without a limit.

    Returns:
        (scaled omega like ``omega``, scale (N,) or () in (0, 1], limiting (N, n) or (n,) bool:
        the wheels at their limit after scaling; all False where the row was within limits).
    """
    w = np.asarray(omega, dtype=float)
    limit = np.asarray(max_speed, dtype=float)
    ratio = np.abs(w) / limit
    worst = np.max(ratio, axis=-1, initial=0.0)
    scale = np.where(worst > 1.0, 1.0 / np.where(worst > 1.0, worst, 1.0), 1.0)
    limiting = (ratio >= worst[..., None] * (1 - TIGHT)) & (worst[..., None] > 1.0)
    out = w * scale[..., None]
    # the busiest wheel lands exactly on its limit (1 / ratio * omega can round one ulp over)
    out = np.where(limiting, np.sign(w) * limit, out)
    return out, scale, limiting


def clip_speeds(omega: np.ndarray, max_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clip each wheel to +-max_speed, as a motor controller does: (clipped, changed mask)."""
    w = np.asarray(omega, dtype=float)
    limit = np.asarray(max_speed, dtype=float)
    clipped = np.clip(w, -limit, limit)
    return clipped, clipped != w


def slew(command: np.ndarray, dt: float, max_accel: np.ndarray, start: np.ndarray | None = None,
         method: Literal["auto", "runs", "episodes"] = "auto") -> np.ndarray:
    """Wheel speeds (N, n) that follow per-step commands (N, n) at no more than max_accel.

    Row k is the speed held over step k: ``omega_k = omega_{k-1} + clip(cmd_k - omega_{k-1},
    -max_accel dt, max_accel dt)`` with ``omega_{-1} = start`` (default: at rest, zeros), each
    wheel (column) on its own. Units: rad/s and rad/s^2 (or rad and rad/s for steering), dt in s.

    Where the wheel is on its command the speed is exactly the command (bit for bit); where it
    lags, it ramps at full rate, ``base + sign * steps * max_accel dt`` counted from the speed
    where the ramp (or its run of equal commands) began: a product, never a sum repeated per
    step, so it differs from the recurrence by round-off only. Two evaluations give these
    values, and the cheaper is picked per call:

    - per run of equal command rows (:func:`_slew_runs`): one closed-form ramp-and-hold
      over all wheels at once; S constant segments cost S array operations;
    - per lag episode of each wheel (:func:`_slew_episodes`): commands that change every
      step (interpolated CSV schedules, per-step omega) cost array work over the steps and a
      Python iteration only where a wheel falls behind its command, not once per step.

    ``method="auto"`` picks the second when the command rows change more often than the
    wheels can fall behind (a step bigger than max_accel dt, or a first command out of reach
    of ``start``), weighted by ``EPISODE_COST``; ``"runs"`` or ``"episodes"`` forces one (the
    tests compare both with the step recurrence). Both give the same speeds up to round-off of the ramps. Only commands
    the wheels lag behind at almost every step (noise bigger than max_accel dt) still cost a
    Python iteration a step.
    """
    cmd = np.asarray(command, dtype=float)
    n_steps, n = cmd.shape
    rate = np.broadcast_to(np.asarray(max_accel, dtype=float) * float(dt), (n,))
    current = np.zeros(n) if start is None else np.broadcast_to(np.asarray(start, dtype=float), (n,)).copy()
    if n_steps == 0:
        return np.empty_like(cmd)
    changed = np.any(cmd[1:] != cmd[:-1], axis=1)  # (N - 1,): row k + 1 starts a new run
    runs = 1 + int(np.count_nonzero(changed))
    if method == "runs" or (method == "auto" and runs <= n):
        return _slew_runs(cmd, rate, current, changed)
    # a wheel on its command can only fall behind where the command moves by more than a step
    # allows; each such step starts at most one lag episode (or turns one back), so their count,
    # with one for each wheel that has any, bounds the episodes' Python iterations
    with np.errstate(invalid="ignore"):
        jumps = np.abs(np.diff(cmd, axis=0)) > rate  # (N - 1, n)
        behind = ~(np.abs(cmd[0] - current) <= rate)
    active = np.flatnonzero(behind | np.any(jumps, axis=0))
    iterations = int(np.count_nonzero(jumps)) + int(np.count_nonzero(behind)) + len(active)
    if method == "auto" and runs <= EPISODE_COST * iterations:
        return _slew_runs(cmd, rate, current, changed)
    return _slew_episodes(cmd, rate, current, jumps, active)


def _slew_runs(cmd: np.ndarray, rate: np.ndarray, current: np.ndarray, changed: np.ndarray) -> np.ndarray:
    """:func:`slew` evaluated once per run of equal command rows (N, n), all wheels at once.

    Within a run the speed ramps linearly from the run's first speed to the command and then
    holds it; ``rate`` (n,) is max_accel dt, ``current`` (n,) the speed before row 0,
    ``changed`` (N - 1,) where row k + 1 differs from row k.
    """
    n_steps = len(cmd)
    out = np.empty_like(cmd)
    current = current.copy()
    bounds = np.concatenate([[0], np.flatnonzero(changed) + 1, [n_steps]])
    for k0, k1 in zip(bounds[:-1], bounds[1:]):
        target = cmd[k0]
        gap = target - current
        steps = np.arange(1, k1 - k0 + 1, dtype=float)[:, None]
        ramp = steps * rate
        # once the ramp has covered the gap the wheel is at the command exactly (no round-off)
        with np.errstate(invalid="ignore"):
            block = np.where(ramp >= np.abs(gap), target, current + np.sign(gap) * ramp)
        out[k0:k1] = block
        current = block[-1].copy()
    return out


EPISODE_COST = 0.5
"""About how many runs of :func:`_slew_runs` one counted iteration of :func:`_slew_episodes`
costs (a step beyond max_accel dt, or a wheel to start): measured 0.3-0.6 for 2 wheels and 1.2
for 400 side by side, whose columns are read strided; :func:`slew` picks the cheaper."""

FIRST_WINDOW = 256
"""Steps a lag episode's end is first looked for in; the window doubles until it is found."""


def _slew_episodes(cmd: np.ndarray, rate: np.ndarray, current: np.ndarray, jumps: np.ndarray,
                   active: np.ndarray) -> np.ndarray:
    """:func:`slew` evaluated once per lag episode of each wheel; returns (N, n).

    ``cmd`` (N, n) are the commands, ``rate`` (n,) max_accel dt, ``current`` (n,) the speeds
    before step 0, ``jumps`` (N - 1, n) where a command moves by more than ``rate`` from one
    step to the next, ``active`` the wheels that ever lag (a jump, or a first command out of
    reach of ``current``); the others are their commands throughout. Each wheel's column is
    read and written in place (strided): its windows are small, so no transposed copies.
    """
    out = cmd.copy()  # a wheel on its command is its command, bit for bit
    for c in active:
        _lag_episodes(cmd[:, c], float(rate[c]), float(current[c]), np.flatnonzero(jumps[:, c]) + 1, out[:, c])
    return out


def _lag_episodes(x: np.ndarray, d: float, y0: float, jumps: np.ndarray, y: np.ndarray) -> None:
    """Write into ``y`` (a copy of the commands ``x`` (N,)) the ramps of one wheel's lag episodes.

    On its command (y_{k-1} = x_{k-1}) the wheel stays on it, y_k = x_k, until the next step
    k in ``jumps`` (|x_k - x_{k-1}| > d). From there it ramps, y_j = base + s d (j - k + 1)
    with base = y_{k-1} and s = sign(x_k - base), up to the first j with
    s (x_j - y_{j-1}) <= d: there either |x_j - y_{j-1}| <= d and y_j = x_j (back on the
    command), or the command lies more than d the other way and a ramp in the other direction
    starts at j. That j is searched for in windows of 256, 512, ... steps (``FIRST_WINDOW``),
    so an episode costs array work in proportion to its length. The start y_{-1} = y0 may
    open the first episode.
    """
    n_steps = len(x)
    # reach[i] = (i + 1) d, how far i + 1 steps at full rate go: the same products whatever its
    # length, so it grows (doubling) with the longest episode and is never summed step by step
    reach = np.arange(1, min(n_steps, FIRST_WINDOW) + 1, dtype=float) * d
    on: int | None = 0 if abs(x[0] - y0) <= d else None  # the wheel is on its command at step `on`
    k, base = 0, y0  # else a ramp from speed `base` starts at step k
    while True:
        if on is not None:  # on the command: it stays there until the next jump
            i = int(np.searchsorted(jumps, on + 1))
            if i == len(jumps):
                return
            k, on = int(jumps[i]), None
            base = float(x[k - 1])
        up = bool(x[k] > base)
        end, lo, width = n_steps, k + 1, FIRST_WINDOW
        while lo < n_steps:
            hi = min(n_steps, lo + width)
            if hi - k > len(reach):
                reach = np.arange(1, min(n_steps, 2 * (hi - k)) + 1, dtype=float) * d
            ahead = reach[lo - k - 1:hi - k - 1]  # y_{j-1} = base +- ahead on the ramp
            # s (x_j - y_{j-1}) <= d, written per direction (the same roundings as base + s ahead)
            stop = (x[lo:hi] - (base + ahead) <= d) if up else ((base - ahead) - x[lo:hi] <= d)
            first = int(np.argmax(stop))
            if stop[first]:
                end = lo + first
                break
            lo, width = hi, 2 * width
        y[k:end] = base + reach[:end - k] if up else base - reach[:end - k]
        if end == n_steps:
            return
        last = base + reach[end - k - 1] if up else base - reach[end - k - 1]  # y_{end-1}, as written
        if abs(x[end] - last) <= d:
            on = end  # back on the command (y[end] is x[end] already)
        else:
            k, base = end, float(last)  # the command lies the other way: the next ramp starts here


def slew_step(previous: np.ndarray, command: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """One step of :func:`slew`: previous + clip(command - previous, -limit, limit), exactly the
    command once it is within reach (limit = max_accel dt; rad/s, or rad for steering).

    The library's own runs use :func:`slew` over whole arrays; this is the step-wise form for a
    closed loop that decides each step's command from the last step's state (``follow``), and
    the recurrence the tests compare :func:`slew` with. Shapes: (n,) or anything broadcasting.
    """
    gap = command - previous
    return np.where(np.abs(gap) <= limit, command, previous + np.clip(gap, -limit, limit))


# --------------------------------------------------------------------------------------
# the achievable set


@dataclass(frozen=True)
class TwistSet:
    """The achievable twist set of a robot (see the module docstring).

    Attributes:
        robot: name.
        basis: (3, k) orthonormal basis of the twists the wheels can make; k = 0..3.
        A: (p, 3) rows with |A zeta| <= 1: M_i / max_speed_i of limited non-steered driven wheels.
        A_names: wheel name of each row of A.
        C: (q, 2, 3): |C_j zeta| <= 1 for limited driven steered wheels (contact velocity / (a max_speed)).
        C_names: wheel name of each C_j.
        G: (s, 2, 3) rows (along theta_j, across theta_j) of the contact velocity of steered wheels
            with a steering limit; ``tan_steer`` (s,) the tangent of each limit (below 90 degrees).
        G_names: wheel name of each G_j.
    """

    robot: str
    basis: np.ndarray
    A: np.ndarray
    A_names: tuple[str, ...]
    C: np.ndarray
    C_names: tuple[str, ...]
    G: np.ndarray
    tan_steer: np.ndarray
    G_names: tuple[str, ...]
    _cache: dict[str, object] = field(default_factory=dict, compare=False, repr=False)

    @property
    def dimension(self) -> int:
        return int(self.basis.shape[1])

    @property
    def polytope(self) -> bool:
        """True when every constraint is linear: the set is one convex polytope."""
        return len(self.C) == 0 and len(self.G) == 0

    def gauge(self, zeta: np.ndarray) -> np.ndarray:
        """How far twists (..., 3) use the limits: the largest speed / max_speed over the wheels.

        1 on the boundary, < 1 inside; inf for a twist the wheels cannot make (outside the
        subspace, or a steered wheel past its steering limit); 0 when no limit applies.
        Positively homogeneous: gauge(s zeta) = s gauge(zeta) for s > 0.
        """
        z = np.asarray(zeta, dtype=float)
        g = np.zeros(z.shape[:-1])
        if len(self.A):
            g = np.maximum(g, np.max(np.abs(z @ self.A.T), axis=-1))
        if len(self.C):
            g = np.maximum(g, np.max(np.linalg.norm(np.einsum("jab,...b->...ja", self.C, z), axis=-1), axis=-1))
        outside = ~self.makes(z)
        return np.where(outside, np.inf, g)

    def makes(self, zeta: np.ndarray) -> np.ndarray:
        """Whether the wheels can make twists (..., 3) at some speed (in the subspace, steering within limits)."""
        z = np.asarray(zeta, dtype=float)
        size = np.linalg.norm(z, axis=-1)
        inside = np.linalg.norm(z - (z @ self.basis) @ self.basis.T, axis=-1) <= 1e-9 * np.maximum(size, 1e-300)
        if len(self.G):
            c = np.einsum("jab,...b->...ja", self.G, z)
            along, across = np.abs(c[..., 0]), np.abs(c[..., 1])
            ok = across <= self.tan_steer * along + 1e-12 * (along + across)
            inside &= np.all(ok, axis=-1)
        return inside

    def reach(self, direction: np.ndarray) -> np.ndarray:
        """The largest s >= 0 with s d in the set, for directions (..., 3); inf if unbounded."""
        g = self.gauge(direction)
        with np.errstate(divide="ignore"):
            return np.where(np.isinf(g), 0.0, 1.0 / g)


def twist_set(robot: Robot, kin: Kinematics | None = None) -> TwistSet:
    """The achievable twist set of ``robot`` from its wheels and limits."""
    kin = Kinematics.of(robot) if kin is None else kin
    lim = Limits.of(robot)
    w = robot.arrays()
    steered = w.steered
    driven = w.driven
    if not steered.any():
        # the twists inverse accepts: W M zeta = zeta (W M is not a projector for wheels that skid)
        basis = _null_basis(kin.W @ kin.M - np.eye(3)) if len(kin.M) else np.zeros((3, 0))
        rows, speeds, names = kin.M, lim.max_speed, kin.wheels
    else:
        X, Y = contact_rows(w.theta, w.dx, w.dy)
        fixed = w.mask(WheelKind.FIXED)
        nonsteered_driven = driven & ~steered
        # drivable: rolling rows of unsteered driven wheels, both contact rows of steered driven ones
        M_all = kin.M  # rows of the driven wheels in file order, at rest
        d_index = np.flatnonzero(driven)
        keep = nonsteered_driven[d_index]
        D = np.vstack([M_all[keep], X[driven & steered], Y[driven & steered]])
        N = _null_basis(Y[fixed] / w.a[fixed][:, None]) if fixed.any() else np.eye(3)
        basis = N @ _range_basis((D @ N).T @ (D @ N)) if len(D) and N.shape[1] else np.zeros((3, 0))
        rows = M_all[keep]
        speeds = lim.max_speed[keep]
        names = tuple(n for n, k in zip(kin.wheels, keep) if k)
    finite = np.isfinite(speeds)
    A = rows[finite] / speeds[finite][:, None]
    A_names = tuple(n for n, f in zip(names, finite) if f)
    C = np.zeros((0, 2, 3))
    C_names: tuple[str, ...] = ()
    G = np.zeros((0, 2, 3))
    tan: np.ndarray = np.zeros(0)
    G_names: tuple[str, ...] = ()
    if steered.any():
        X, Y = contact_rows(w.theta, w.dx, w.dy)
        sd = driven & steered
        speed_of = dict(zip(lim.wheels, lim.max_speed))
        lim_c = np.array([speed_of.get(nm, math.inf) for nm, s in zip(w.names, sd) if s])
        if len(lim_c):
            pairs = np.stack([X[sd], Y[sd]], axis=1) / (w.a[sd] * np.where(np.isfinite(lim_c), lim_c, 1.0))[:, None, None]
            C = pairs[np.isfinite(lim_c)]
            C_names = tuple(nm for nm, f in zip([n for n, s in zip(w.names, sd) if s], np.isfinite(lim_c)) if f)
        limited = lim.max_steer < math.pi / 2
        if limited.any():
            st = np.flatnonzero(steered)[limited]
            G = np.stack([X[st], Y[st]], axis=1)
            tan = np.tan(lim.max_steer[limited])
            G_names = tuple(w.names[i] for i in st)
    return TwistSet(robot.name, basis, A, A_names, C, C_names, G, tan, G_names)


def _range_basis(P: np.ndarray) -> np.ndarray:
    """Orthonormal basis (3, k) of the range of a 3x3 matrix."""
    u, s, _ = np.linalg.svd(P)
    tol = RANK_TOL * (s[0] if len(s) and s[0] > 0 else 1.0)
    return _tidy(u[:, s > tol])


def _null_basis(A: np.ndarray) -> np.ndarray:
    """Orthonormal basis (3, k) of the null space of rows A (p, 3)."""
    _, s, vt = np.linalg.svd(A)
    # relative to the entries' scale, never to s[0] alone: W M - I of a holonomic robot is
    # round-off (1e-16) and must count as zero, not as a full-rank matrix of tiny values
    tol = 1e-9 * max(1.0, float(np.abs(A).max(initial=0.0)))
    rank = int(np.sum(s > tol))
    return _tidy(vt[rank:].T)


def _tidy(B: np.ndarray) -> np.ndarray:
    """A basis with round-off entries (1e-17) set to zero, so axis-aligned subspaces are exact."""
    B = np.where(np.abs(B) < 1e-14, 0.0, B)
    if B.shape[1]:
        B = B / np.linalg.norm(B, axis=0)
    return B


# --------------------------------------------------------------------------------------
# extent, polygons, box


@dataclass(frozen=True)
class Extent:
    """The pure motions at full speed and the set's bounding box.

    Attributes:
        pure: {"u": (min, max), "v": ..., "r": ...}: each component alone, the others zero
            (m/s, m/s, rad/s); (0, 0) for a motion the robot cannot make; inf if unlimited.
        box: the same for the bounding box (a component may reach further when the others help).
        fastest: (u, v) of the fastest translation (r = 0), m/s, or None if unbounded.
    """

    pure: dict[str, tuple[float, float]]
    box: dict[str, tuple[float, float]]
    fastest: tuple[float, float] | None

    @property
    def fastest_speed(self) -> float:
        return math.inf if self.fastest is None else math.hypot(*self.fastest)


def extent(ts: TwistSet) -> Extent:
    """Pure-motion extents (exact ray scaling), bounding box and fastest translation."""
    eye = np.eye(3)
    pure = {}
    for i, axis in enumerate(AXES):
        pure[axis] = (0.0 - float(ts.reach(-eye[i])), float(ts.reach(eye[i])))
    box = bounding_box(ts)
    uv = slice_polygon(ts, (0, 1))
    if uv is None:
        fastest = None
    elif len(uv):
        # the farthest corner; among equally far ones the most forward, then the most leftward
        norm = np.hypot(uv[:, 0], uv[:, 1])
        near = np.flatnonzero(norm >= norm.max() * (1 - 1e-9))
        k = near[np.lexsort((-uv[near, 1], -uv[near, 0]))[0]]
        fastest = (float(uv[k, 0]) + 0.0, float(uv[k, 1]) + 0.0)
    else:
        fastest = (0.0, 0.0)
    return Extent(pure, box, fastest)


def bounding_box(ts: TwistSet, method: str = "auto") -> dict[str, tuple[float, float]]:
    """The set's bounding box per component.

    A polytope's box is the extremes of its vertices (``method="auto"``) or six linear
    programs (``method="lp"``, scipy's HiGHS; the two agree, which a test checks). Sets with
    steering limits: a linear program per steering branch; with a driven steered wheel's
    speed cone: SLSQP per branch (convex, so its optimum is the global one).
    """
    if ts.polytope and method == "auto":
        v = polytope_vertices(ts)
        if v is not None:
            return {axis: (float(v[:, i].min()) + 0.0, float(v[:, i].max()) + 0.0) for i, axis in enumerate(AXES)}
        # unbounded: the LPs say which way
    out = {}
    for i, axis in enumerate(AXES):
        lo = -_maximise(ts, -np.eye(3)[i])
        hi = _maximise(ts, np.eye(3)[i])
        out[axis] = (lo, hi)
    return out


def _branches(ts: TwistSet) -> list[np.ndarray]:
    """Linear inequality rows (b, 3), each row g with g zeta <= 0, one set per steering branch.

    A steered wheel within its limit either rolls forward (along >= 0, |across| <= t along)
    or reversed (along <= 0, |across| <= -t along): the union of two convex cones.
    """
    if not len(ts.G):
        return [np.zeros((0, 3))]
    out = []
    for signs in itertools.product((1.0, -1.0), repeat=len(ts.G)):
        rows = []
        for sg, g, t in zip(signs, ts.G, ts.tan_steer):
            along, across = sg * g[0], g[1]
            rows += [-along, across - t * along, -across - t * along]
        out.append(np.array(rows))
    return out


def _maximise(ts: TwistSet, c: np.ndarray) -> float:
    """max c . zeta over the set (0 if the set is {0} along c; inf if unbounded)."""
    k = ts.dimension
    if k == 0:
        return 0.0
    B = ts.basis
    cz = c @ B
    if np.allclose(cz, 0.0, atol=1e-15):
        return 0.0
    best = -math.inf
    for rows in _branches(ts):
        best = max(best, _maximise_branch(ts, cz, rows @ B if len(rows) else np.zeros((0, k))))
    return max(best, 0.0)


def _maximise_branch(ts: TwistSet, cz: np.ndarray, cone: np.ndarray) -> float:
    k = ts.dimension
    B = ts.basis
    AB = ts.A @ B
    if not len(ts.C):
        from scipy.optimize import linprog

        A_ub = np.vstack([AB, -AB, cone]) if len(AB) or len(cone) else np.zeros((0, k))
        b_ub = np.concatenate([np.ones(2 * len(AB)), np.zeros(len(cone))])
        problem = {"A_ub": A_ub if len(A_ub) else None, "b_ub": b_ub if len(A_ub) else None,
                   "bounds": [(None, None)] * k, "method": "highs"}
        res = linprog(-cz, **problem)
        if res.status == 2:  # the origin is feasible: HiGHS's presolve misreads some unbounded slabs as infeasible
            res = linprog(-cz, **problem, options={"presolve": False})
        if res.status == 3:
            return math.inf
        if res.status != 0:  # an empty branch (infeasible only if it excluded the origin; it never does)
            return 0.0
        return float(-res.fun)
    from scipy.optimize import minimize

    CB = np.einsum("jab,bk->jak", ts.C, B)

    def cone_fun(y: np.ndarray) -> np.ndarray:
        return 1.0 - np.sum(np.einsum("jak,k->ja", CB, y) ** 2, axis=1)

    def cone_jac(y: np.ndarray) -> np.ndarray:
        return -2.0 * np.einsum("ja,jak->jk", np.einsum("jak,k->ja", CB, y), CB)

    cons = [{"type": "ineq", "fun": cone_fun, "jac": cone_jac}]
    if len(AB):
        cons.append({"type": "ineq", "fun": lambda y: np.concatenate([1.0 - AB @ y, 1.0 + AB @ y]),
                     "jac": lambda y: np.vstack([-AB, AB])})
    if len(cone):
        cons.append({"type": "ineq", "fun": lambda y: -(cone @ y), "jac": lambda y: -cone})
    seen = np.vstack([AB, CB.reshape(-1, k)])
    if np.linalg.matrix_rank(seen) < k:
        return math.inf
    # convex (cones and half-spaces), so SLSQP's local optimum is the global one
    res = minimize(lambda y: -float(cz @ y), np.zeros(k), jac=lambda y: -cz, constraints=cons, method="SLSQP",
                   options={"ftol": 1e-14, "maxiter": 500})
    return float(-res.fun)


def slice_polygon(ts: TwistSet, axes: tuple[int, int], rays: int = 720) -> np.ndarray | None:
    """The set's slice in the plane of two twist components (the third zero), as a polygon.

    ``axes`` (0, 1) is the u-v slice (r = 0), (0, 2) the u-r slice (v = 0). Returns the
    vertices (m, 2) counter-clockwise in those components (m = 2 for a segment, 0 when only
    zero twist is in the plane), or None when the slice is unbounded (a wheel without a limit).
    For a polytope the vertices are exact (vertex enumeration); otherwise they are ``rays``
    exact boundary points, plus every steering-limit edge and polytope corner exactly.
    """
    P = np.zeros((3, 2))
    P[axes[0], 0] = 1.0
    P[axes[1], 1] = 1.0
    # the slice's subspace: plane P intersected with the set's subspace (P a = B b)
    if ts.dimension:
        pairs = _null_basis(np.hstack([P, -ts.basis]))
        inter = P @ pairs[:2]
        inter = _range_basis(inter @ inter.T) if inter.size else np.zeros((3, 0))
    else:
        inter = np.zeros((3, 0))
    k = inter.shape[1]
    if k == 0:
        return np.zeros((0, 2))
    if k == 1:
        d = inter[:, 0]
        hi, lo = float(ts.reach(d)), float(ts.reach(-d))
        if math.isinf(hi) or math.isinf(lo):
            return None
        return np.array([(-lo * d) @ P, (hi * d) @ P])
    # k == 2: the plane itself
    vertices = _polytope_vertices_2d(ts.A @ P)
    if ts.polytope:
        return vertices
    angles = np.linspace(-math.pi, math.pi, rays, endpoint=False)
    extra = []
    if vertices is not None:
        extra.append(np.arctan2(vertices[:, 1], vertices[:, 0]))
    for g, t in zip(ts.G, ts.tan_steer):
        gp = g @ P  # (2, 2): along, across as rows over the plane's coordinates
        for sign in (1.0, -1.0):
            row = gp[1] - sign * t * gp[0]  # across = +-t along: a line through the origin
            if np.linalg.norm(row) > 0:
                a = math.atan2(-row[0], row[1])
                extra.append(np.array([a, a + math.pi]))
    if extra:
        angles = np.unique((np.concatenate([angles, *extra]) + math.pi) % (2 * math.pi) - math.pi)
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    radius = ts.reach(dirs @ P.T)
    if np.isinf(radius).any():
        return None
    return dirs * radius[:, None]


def _polytope_vertices_2d(rows: np.ndarray) -> np.ndarray | None:
    """Vertices (m, 2), counter-clockwise, of {y : |rows y| <= 1}; None if unbounded."""
    v = _vertices(rows)
    if v is None:
        return None
    order = np.argsort(np.arctan2(v[:, 1], v[:, 0]))
    return v[order]


BRUTE_FORCE_ROWS = 16
"""Up to this many constraint rows vertices are enumerated in numpy; beyond, scipy's convex hull."""
VERTEX_BLOCK = 4096
"""Row subsets solved at a time in vertex enumeration (bounds the temporaries)."""


def _vertices(rows: np.ndarray) -> np.ndarray | None:
    """Vertices (m, k) of the polytope {y in R^k : |rows y| <= 1}, rows (p, k), k = 1..3; None if unbounded.

    Vertex enumeration: every vertex of a k-dimensional polytope is where k independent
    constraints hold with equality, so each k-subset of rows and each choice of signs is
    solved (rows_sub y = signs) and the solutions inside every constraint are kept. Exact up
    to the linear solves' round-off; no sampling. p rows give C(p, k) 2^k candidates, solved
    in blocks as one batched inverse each (64 wheels in 3-D: 333,312 candidates).
    """
    p, k = rows.shape
    scale = max(1.0, float(np.abs(rows).max(initial=0.0)))
    if p == 0 or np.linalg.matrix_rank(rows, tol=1e-12 * scale) < k:
        return None
    rows = rows[np.linalg.norm(rows, axis=1) > 1e-14 * scale]
    if len(rows) > BRUTE_FORCE_ROWS and k >= 2:
        return _vertices_by_hull(rows)
    signs = np.array(list(itertools.product((1.0, -1.0), repeat=k))).T  # (k, 2^k)
    subsets = np.array(list(itertools.combinations(range(len(rows)), k)), dtype=np.intp)
    found = []
    for c0 in range(0, len(subsets), VERTEX_BLOCK):
        sub = rows[subsets[c0:c0 + VERTEX_BLOCK]]  # (c, k, k)
        det = np.linalg.det(sub)
        ok = np.abs(det) > 1e-12 * scale**k
        if not ok.any():
            continue
        y = np.linalg.solve(sub[ok], np.broadcast_to(signs, (int(ok.sum()),) + signs.shape))  # (c, k, 2^k)
        y = np.moveaxis(y, 1, 2).reshape(-1, k)
        inside = np.all(np.abs(y @ rows.T) <= 1 + 1e-9, axis=1)
        found.append(y[inside])
    return _dedupe(np.vstack(found)) if found else np.zeros((0, k))


def _vertices_by_hull(rows: np.ndarray) -> np.ndarray:
    """:func:`_vertices` for many rows, by polarity: {y : |rows y| <= 1} is the polar of
    conv(+-rows), so each facet n . x = h of that hull (h > 0; scipy's Qhull) is the vertex n / h."""
    from scipy.spatial import ConvexHull

    k = rows.shape[1]
    hull = ConvexHull(np.vstack([rows, -rows]))
    normals, offsets = hull.equations[:, :k], hull.equations[:, k]
    return _dedupe(normals / (-offsets)[:, None])


def polytope_vertices(ts: TwistSet) -> np.ndarray | None:
    """Vertices (m, 3) of a polytope set (all constraints linear), exact; None if unbounded.

    Works in the set's own subspace (dimension k = 1, 2 or 3): the vertices of
    {y : |A B y| <= 1} by :func:`_vertices`, mapped back to twists by B.
    """
    if not ts.polytope:
        raise ValueError("polytope_vertices needs a set without steered-wheel constraints")
    k = ts.dimension
    if k == 0:
        return np.zeros((1, 3))
    v = _vertices(ts.A @ ts.basis)
    return None if v is None else v @ ts.basis.T


def _dedupe(v: np.ndarray) -> np.ndarray:
    """Rows of v with near-duplicates (triangulated coplanar facets) merged."""
    scale = max(1.0, float(np.abs(v).max()))
    key = np.round(v / scale, 9)
    _, first = np.unique(key, axis=0, return_index=True)
    return v[np.sort(first)]


# --------------------------------------------------------------------------------------
# curvature limits of a car


def curvature_limits(ts: TwistSet, forward: np.ndarray) -> tuple[float, float]:
    """The most negative and most positive curvature kappa = r / |(u, v)| of twists
    ``forward + (0, 0, kappa)`` scaled by the speed, that the steering limits allow, 1/m.

    ``forward`` is a unit translation (3,) in the set's subspace with r = 0 (a car's
    (1, 0, 0)). For steering wheel j the contact velocity is linear in kappa:
    (along, across) = g0 + kappa g1; the limit |across| <= tan(max_steer) |along| holds on an
    interval around kappa = 0, whose ends solve across = +-tan along. The minimum turning radius
    is 1 / max(|kappa_min|, kappa_max). Without steering limits: (-inf, inf).
    """
    lo, hi = -math.inf, math.inf
    f = np.asarray(forward, dtype=float)
    yaw = np.array([0.0, 0.0, 1.0])
    for g, t in zip(ts.G, ts.tan_steer):
        a0, c0 = g @ f
        a1, c1 = g @ yaw
        for sign in (1.0, -1.0):
            # c0 + k c1 = sign t (a0 + k a1)  ->  k = (sign t a0 - c0) / (c1 - sign t a1)
            den = c1 - sign * t * a1
            if abs(den) < 1e-15:
                continue
            k = (sign * t * a0 - c0) / den
            if k > 0:
                hi = min(hi, k)
            elif k < 0:
                lo = max(lo, k)
    return lo, hi


# --------------------------------------------------------------------------------------
# a twist within the limits


@dataclass(frozen=True)
class Desaturated:
    """A twist scaled into the speed limits (see :func:`desaturate_twist`).

    Attributes:
        twist: (3,) or (N, 3) the scaled twist (m/s, m/s, rad/s).
        omega: (n,) or (N, n) its wheel speeds, rad/s.
        steer: (m,) or (N, m) steering angles, rad (None without steered wheels).
        scale: () or (N,) factor in (0, 1]; 1 where the twist was within the limits.
        limiting: (n,) or (N, n) bool, the wheels at their limit where scale < 1.
    """

    twist: np.ndarray
    omega: np.ndarray
    steer: np.ndarray | None
    scale: np.ndarray
    limiting: np.ndarray


def steer_excess(limits: Limits, rest: np.ndarray, steer: np.ndarray) -> np.ndarray:
    """How far (rad, >= 0) each steered wheel's angle (..., m) lies beyond its max_steer.

    The angle is measured from the wheel's rest angle ``rest`` (m,) modulo half a turn: a
    wheel reversed by the flip rule (steer = theta + pi) is straight again.
    """
    delta = (np.asarray(steer, dtype=float) - rest + np.pi / 2) % np.pi - np.pi / 2
    return np.maximum(np.abs(delta) - limits.max_steer, 0.0)


def desaturate_twist(drive: Drive, limits: Limits, twist: np.ndarray, current: np.ndarray | None = None
                     ) -> Desaturated:
    """Inverse kinematics of twists (3,) or (N, 3), each scaled as a whole into the speed limits.

    The wheel speeds come from ``drive.omega_of`` (steered wheels by the flip rule, from
    ``current`` (m,) steering angles); then :func:`desaturate` scales each row by the one
    factor that puts its busiest wheel at its limit. Raises KinematicsError (from the
    inverse) for a twist the wheels cannot make. Steering limits are not checked here
    (:func:`steer_excess` says by how much a twist violates them).
    """
    zeta = np.asarray(twist, dtype=float)
    omega, steer = drive.omega_of(np.atleast_2d(zeta), current)
    scaled, scale, limiting = desaturate(omega, limits.max_speed)
    out = np.atleast_2d(zeta) * scale[:, None]
    if zeta.ndim == 1:
        return Desaturated(out[0], scaled[0], None if steer is None else steer[0], scale[0], limiting[0])
    return Desaturated(out, scaled, steer, scale, limiting)


def turning_radius(ts: TwistSet) -> tuple[float, float] | None:
    """Smallest turning radii (left, right), m, of the body origin moving forward, set by the
    steering limits; None when no steered wheel has a max_steer (or forward u is impossible)."""
    if not len(ts.G):
        return None
    forward = np.array([1.0, 0.0, 0.0])
    if not bool(ts.makes(forward)):
        return None
    lo, hi = curvature_limits(ts, forward)
    return (math.inf if hi == 0 else 1.0 / hi, math.inf if lo == 0 else -1.0 / lo)
