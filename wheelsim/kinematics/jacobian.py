"""Wheel Jacobians: Robot -> M, W, their analysis, forward and inverse kinematics.

Pure numpy: no I/O, no printing. Shapes: twists zeta = (u, v, r) are (3,) (or (..., 3)),
wheel speeds omega are (n,), M is (n, 3), W is (3, n). Units: u, v in m/s, r in rad/s,
omega in rad/s. Frames: everything here is in the body frame B (x forward, y left).

Each wheel i contributes through its contact-point velocity in its own frame c_i
(docs/design.md, The model)::

    (xdot_c, ydot_c) = R(theta)^T [[1, 0, -dy], [0, 1, dx]] zeta    =  (X_i zeta, Y_i zeta)

A roller wheel rolls: a omega = xdot_c + tan(phi) ydot_c (the seed's eq. 2.7). A fixed or
steered wheel rolls a omega = xdot_c and cannot slide: ydot_c = 0. The rolling rows of the
driven wheels stacked are M; the sliding rows (scaled by 1/a, so everything is in rad/s)
are S. Forward kinematics is least squares over all rows, so for roller wheels alone
W = pinv(M) exactly as the seed has it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from ..errors import KinematicsError, OptionError
from ..model.arrays import real_array
from ..model.batch import RobotBatch
from ..model.robot import Robot, WheelArrays

RANK_TOL = 1e-10
"""A singular value below RANK_TOL * largest counts as zero."""
FEASIBLE_TOL = 1e-9
"""A twist is feasible when zeta - W M zeta is below this (relative to 1 + |zeta|)."""
ILL_CONDITIONED = 10.0
"""Warn when the length-scaled condition number exceeds this."""
AXES = ("u", "v", "r")
AXIS_WORDS = {"u": "forward u", "v": "lateral v", "r": "yaw r"}


def snap(x: np.ndarray) -> np.ndarray:
    """Snap values within 4 ulp of 0, +-1/2, +-1 to them exactly.

    cos(90 deg) is 6e-17 and tan(45 deg) 0.9999999999999999 in floating point; a wheel
    matrix printed for firmware should read 0 and 1.
    """
    half = np.round(x * 2.0) / 2.0
    return np.where(np.abs(x - half) <= 4 * np.finfo(float).eps * np.maximum(1.0, np.abs(half)), half, x)


def contact_rows(theta: np.ndarray, dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows X, Y of shape (..., n, 3) with (xdot_c, ydot_c) = (X zeta, Y zeta) for each wheel.

    theta, dx, dy broadcast together (radians, m). xdot_c is along the wheel's drive axis,
    ydot_c across it, both in m/s, in the wheel frame c_i.
    """
    theta, dx, dy = np.broadcast_arrays(np.asarray(theta, float), np.asarray(dx, float), np.asarray(dy, float))
    c, s = snap(np.cos(theta)), snap(np.sin(theta))
    X = np.stack([c, s, s * dx - c * dy], axis=-1)
    Y = np.stack([-s, c, c * dx + s * dy], axis=-1)
    return X, Y


def roller_rows(a: np.ndarray, theta: np.ndarray, dx: np.ndarray, dy: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The seed's eq. 2.7 for every wheel: M rows (..., n, 3), omega_i = M_i zeta (rad/s)."""
    X, Y = contact_rows(theta, dx, dy)
    t = snap(np.tan(np.asarray(phi, float)))[..., None]
    return (X + t * Y) / np.asarray(a, float)[..., None]


def system(w: WheelArrays, theta: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The rolling rows M (..., n_driven, 3) and sliding rows S (..., k, 3) of a wheel set.

    ``theta`` (..., n) replaces the mounting angles, for steered wheels at a steering angle.
    Rows are in rad/s per unit twist: each is divided by its wheel's radius.
    """
    mounting = theta is None
    theta = w.theta if theta is None else theta
    # a fixed or steered wheel rolls like a roller wheel with phi = 0, and cannot slide
    phi = np.where(w.roller, w.phi, 0.0)
    rolling = roller_rows(w.a, theta, w.dx, w.dy, phi)
    _, Y = contact_rows(theta, w.dx, w.dy)
    across = Y / w.a[..., None]
    if mounting and rolling.ndim == 2:
        _decimal_levers(w, phi, rolling, across)
    return rolling[..., w.driven, :], across[..., w.sliding, :]


def _decimal_levers(w: WheelArrays, phi: np.ndarray, rolling: np.ndarray, across: np.ndarray) -> None:
    """Recompute the r column of wheels at right angles from the file's decimals, rounding once.

    For a wheel whose cos, sin and tan are all 0, +-1/2 or +-1, the lever arms
    s dx - c dy + t (c dx + s dy) and c dx + s dy are sums of the file's numbers: summed in
    binary they carry the inputs' representation error (the seed's l - d is 0.3 - 0.2 =
    0.09999999999999998, exactly the difference of the two stored doubles, and its W read
    0.7500000000000002 where (a/4)/(l - d) is 0.75). Summed in decimal from each number's
    shortest repr they are the decimal the file says, rounded once. Rows (n, 3) change in place.
    """
    c, s, t = snap(np.cos(w.theta)), snap(np.sin(w.theta)), snap(np.tan(phi))
    for i in range(len(w.a)):
        if all(float(x) * 2 == round(float(x) * 2) for x in (c[i], s[i], t[i])):
            dx, dy = Decimal(repr(float(w.dx[i]))), Decimal(repr(float(w.dy[i])))
            ci, si, ti = (Decimal(float(x)) for x in (c[i], s[i], t[i]))
            lever = ci * dx + si * dy
            rolling[i, 2] = float(si * dx - ci * dy + ti * lever) / w.a[i]
            across[i, 2] = float(lever) / w.a[i]


def least_squares_map(A: np.ndarray) -> np.ndarray:
    """pinv(A) (..., 3, p) for stacks of rows A (..., p, 3): the one builder of W.

    Singular values below :data:`RANK_TOL` times the largest count as zero, the tolerance
    :func:`analyze` counts rank with, so a direction ``info`` calls lost is one the simulator
    never produces. Where A's columns are mutually orthogonal in floating point (A^T A
    diagonal: the seed's robots, symmetric mecanum, omni and differential layouts), the
    pseudo-inverse is exactly ``A^T / |c_j|^2`` row by row (pinv of orthogonal columns), and
    that closed form is used: it gives W's entries to the last bit (0.075, not
    0.07499999999999998), where an SVD leaves ~1e-16 residue. Otherwise numpy's SVD-based
    pinv (never the normal equations, which square the condition number).
    """
    A = np.asarray(A, dtype=float)
    out_shape = A.shape[:-2] + (3, A.shape[-2])
    if A.shape[-2] == 0:
        return np.zeros(out_shape)
    gram = np.swapaxes(A, -1, -2) @ A                                # (..., 3, 3)
    diag = np.diagonal(gram, axis1=-2, axis2=-1)                      # |c_j|^2
    orthogonal = np.all((gram == 0) | np.eye(3, dtype=bool), axis=(-2, -1))
    # singular values of orthogonal columns are the column norms: the same cutoff as pinv's
    keep = diag > (RANK_TOL ** 2) * np.max(diag, axis=-1, keepdims=True)
    closed = np.where(keep, 1.0 / np.where(keep, diag, 1.0), 0.0)[..., :, None] * np.swapaxes(A, -1, -2)
    if np.all(orthogonal):
        return closed
    general = np.linalg.pinv(A, rcond=RANK_TOL)
    return np.where(orthogonal[..., None, None], closed, general)


def forward_map(rolling: np.ndarray, sliding: np.ndarray, a_rolling: np.ndarray, a_sliding: np.ndarray) -> np.ndarray:
    """W (..., 3, n) from the rolling rows (..., n, 3) and sliding rows (..., k, 3) of a wheel set.

    Least squares over all rows (sliding rows ask for zero). Where all these wheels share one
    radius (per batch member), it is factored out first, so the seed's W = (a/4)[...] comes
    out exact: the rows times a are small integers and l, d.
    """
    rows = np.concatenate([rolling, sliding], axis=-2)
    radius = np.concatenate([a_rolling, a_sliding], axis=-1)
    if radius.shape[-1] == 0:
        return np.zeros(rolling.shape[:-2] + (3, rolling.shape[-2]))
    first = radius[..., :1]
    common = np.where(np.all(radius == first, axis=-1, keepdims=True), first, 1.0)   # (..., 1)
    W = least_squares_map(rows * common[..., None])[..., :, : rolling.shape[-2]]
    return W * common[..., None]


def skid_maps(w: WheelArrays, track_factor: float | None, y_left: float | None, y_right: float | None,
              x_icr: float) -> tuple[np.ndarray, np.ndarray]:
    """M (..., n, 3) and W (..., 3, n) of a skid-steer moving as a differential drive of its tracks.

    The driven wheels with dy > 0 form the left track, dy < 0 the right; each track's rim
    speed is the mean of a omega over its wheels. With ``track_factor`` k the ICRs are at
    y = k * (mean dy of each side), x = 0; else at (x_icr, y_left) and (x_icr, y_right).
    Arrays of ``w`` may carry a leading batch axis.
    """
    dy, a = w.dy[..., w.driven], w.a[..., w.driven]
    left, right = dy > 0, dy < 0
    n_left = np.maximum(left.sum(axis=-1, keepdims=True), 1)
    n_right = np.maximum(right.sum(axis=-1, keepdims=True), 1)
    if track_factor is not None:
        y_l = track_factor * np.where(left, dy, 0.0).sum(axis=-1, keepdims=True) / n_left
        y_r = track_factor * np.where(right, dy, 0.0).sum(axis=-1, keepdims=True) / n_right
        x = np.zeros_like(y_l)
    elif y_left is not None and y_right is not None:
        y_l, y_r, x = (np.full(dy.shape[:-1] + (1,), float(v)) for v in (y_left, y_right, x_icr))
    else:  # a validated Skid has one model or the other
        raise KinematicsError("a skid model needs track_factor, or y_left and y_right")
    M = np.zeros(dy.shape + (3,))
    M[..., 0] = 1.0 / a
    M[..., 2] = np.where(left, -y_l, np.where(right, -y_r, 0.0)) / a
    # rim speed of each track as a row over omega: v_L = sum(a omega over left) / n_left
    v_left = np.where(left, a / n_left, 0.0)
    v_right = np.where(right, a / n_right, 0.0)
    span = y_l - y_r
    r = (v_right - v_left) / span
    W = np.stack([(v_right * y_l - v_left * y_r) / span, -x * r, r], axis=-2)
    return M, W


def null_basis(A: np.ndarray, rank: int) -> np.ndarray:
    """Orthonormal-ish readable basis (k, m) of the null space of A (p, m), k = m - rank.

    Rows are brought to reduced row echelon form and normalised, so a null space that is an
    axis reads as that axis (e.g. (0, 1, 0) for a differential drive's lost v).
    """
    _, _, vt = np.linalg.svd(A) if A.size else (None, None, np.eye(A.shape[1]))
    basis = vt[rank:]
    if len(basis) == 0:
        return basis
    basis = _rref(basis)
    return basis / np.linalg.norm(basis, axis=1, keepdims=True)


def _rref(B: np.ndarray) -> np.ndarray:
    B = B.copy()
    row = 0
    for col in range(B.shape[1]):
        if row == len(B):
            break
        pivot = row + int(np.argmax(np.abs(B[row:, col])))
        if abs(B[pivot, col]) < 1e-12:
            continue
        B[[row, pivot]] = B[[pivot, row]]
        B[row] /= B[row, col]
        others = np.arange(len(B)) != row
        B[others] -= np.outer(B[others, col], B[row])
        row += 1
    B[np.abs(B) < 1e-13] = 0.0
    return B


ROWS_PER_BLOCK = 1 << 15
"""Rows multiplied at a time: BLAS on a few thousand short rows is 20x faster here than one
product over a million (which numpy hands to a slow path for these skinny shapes)."""


def _rows_times(x: np.ndarray, At: np.ndarray) -> np.ndarray:
    """x (m, c) @ At (c, r), block by block into one (m, r) result."""
    out = np.empty((len(x), At.shape[1]))
    for k0 in range(0, len(x), ROWS_PER_BLOCK):
        np.matmul(x[k0:k0 + ROWS_PER_BLOCK], At, out=out[k0:k0 + ROWS_PER_BLOCK])
    return out


def apply(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Rows x (..., c) through a matrix A (r, c), or through a stack A (B, r, c) with x (B, ..., c).

    Returns (..., r), resp. (B, ..., r). Rows shared by every member (x broadcast along B,
    as ``np.broadcast_to`` makes them) go through one product with all B matrices at once.
    """
    x = np.asarray(x, dtype=float)
    r, c = A.shape[-2], A.shape[-1]
    if c == 0 or x.size == 0:  # no wheels to read (or no rows): the products are zeros
        return np.zeros(x.shape[:-1] + (r,))
    if A.ndim == 2:
        return _rows_times(x.reshape(-1, c), np.ascontiguousarray(A.T)).reshape(x.shape[:-1] + (r,))
    size = A.shape[0]
    if x.ndim < 2 or x.shape[0] != size:
        raise KinematicsError(f"a batch of {size} needs values of shape ({size}, ..., {c}), got {x.shape}")
    if x.strides[0] == 0:  # the same rows for every member: one product with a block of members' matrices
        rows = x[0].reshape(-1, c)
        out = np.empty((size, len(rows), r))
        step = max(1, ROWS_PER_BLOCK // max(len(rows), 1))   # members per block: results stay in cache
        for b0 in range(0, size, step):
            b1 = min(b0 + step, size)
            y = rows @ np.ascontiguousarray(A[b0:b1].reshape((b1 - b0) * r, c).T)     # (m, members r)
            out[b0:b1] = y.reshape(len(rows), b1 - b0, r).transpose(1, 0, 2)
        return out.reshape((size,) + x.shape[1:-1] + (r,))
    flat = x.reshape(size, -1, c)
    return np.matmul(flat, np.swapaxes(A, -1, -2)).reshape(x.shape[:-1] + (r,))


def describe(vector: np.ndarray, names: tuple[str, ...] = AXES) -> str:
    """A direction as words: ``lateral v`` for an axis, else ``0.707 u - 0.707 r``."""
    nz = [i for i, x in enumerate(vector) if abs(x) > 1e-9]
    if len(nz) == 1 and names is AXES:
        return AXIS_WORDS[names[nz[0]]]
    if len(nz) == 1:
        return names[nz[0]]
    terms = [names[i] if abs(vector[i]) == 1 else f"{abs(vector[i]):.3g} {names[i]}" for i in nz]
    signs = ["-" if vector[i] < 0 else "+" for i in nz]
    text = ("-" if signs[0] == "-" else "") + terms[0]
    for sign, term in zip(signs[1:], terms[1:]):
        text += f" {sign} {term}"
    return text


@dataclass(frozen=True)
class Kinematics:
    """A robot's wheel Jacobians at its mounting (or given steering) angles.

    Attributes:
        robot: the robot's name.
        wheels: names of the driven wheels, in file order: the rows of M, columns of W.
        sliding_wheels: names of the wheels with a sliding constraint: the rows of S.
        M: (n, 3) rolling rows, omega = M zeta (rad/s).
        S: (k, 3) sliding rows, 0 = S zeta when no wheel skids (rad/s equivalent: ydot_c/a).
        W: (3, n) least-squares forward map, zeta = W omega; pinv(M) for roller wheels.
        length: characteristic length (m), the RMS distance of wheels from the origin; the
            yaw column is scaled by it for a unit-free condition number.
    """

    robot: str
    wheels: tuple[str, ...]
    sliding_wheels: tuple[str, ...]
    M: np.ndarray
    S: np.ndarray
    W: np.ndarray
    length: float

    @classmethod
    def of(cls, robot: Robot | RobotBatch, theta: np.ndarray | None = None) -> Kinematics:
        """The Jacobians of a robot ((n, 3) M) or of a batch ((B, n, 3) M, (B, 3, n) W).

        ``theta`` (n,) or (B, n), rad, replaces the mounting angles (steered wheels at a
        steering angle). A robot file's path is loaded first, as :func:`wheelsim.simulate` does.
        """
        if isinstance(robot, (str, os.PathLike)):
            from ..model.robotfile import load_robot

            robot = load_robot(robot)
        if not isinstance(robot, (Robot, RobotBatch)):
            raise OptionError(f"expected a Robot, a RobotBatch or a robot file's path, got {type(robot).__name__}",
                              source="robot")
        w = robot.arrays()
        M, S = system(w, theta)
        if not (np.isfinite(M).all() and np.isfinite(S).all()):  # a validated Robot cannot get here
            raise KinematicsError(f"robot {robot.robot.name if isinstance(robot, RobotBatch) else robot.name!r}: "
                                  "the wheel matrix has non-finite entries",
                                  hint="wheel radii, positions and roller angles must be moderate numbers")
        W = forward_map(M, S, w.a[..., w.driven], w.a[..., w.sliding])
        layout = robot.robot if isinstance(robot, RobotBatch) else robot
        if layout.skid is not None:
            M, W = skid_maps(w, layout.skid.track_factor, layout.skid.y_left, layout.skid.y_right, layout.skid.x_icr)
        sliding = tuple(n for n, s in zip(w.names, w.sliding) if s)
        length = float(np.sqrt(np.mean(w.dx**2 + w.dy**2))) or float(np.mean(w.a))
        driven = tuple(n for n, d in zip(w.names, w.driven) if d)
        return cls(layout.name, driven, sliding, M, S, W, length)

    @property
    def batched(self) -> bool:
        """True when M is (B, n, 3): the Jacobians of a RobotBatch."""
        return self.M.ndim == 3

    def require_driven(self) -> None:
        """Raise KinematicsError when there are no wheel speeds to give (no driven wheel)."""
        if not self.wheels:
            raise KinematicsError(f"robot {self.robot!r} has no driven wheels, so it takes no wheel speeds",
                                  source="omega", hint="a wheel with a motor has driven: true (castors never do)")

    def forward(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Wheel speeds (..., n) rad/s -> twist (..., 3), rolling slip (..., n), side slip (..., k).

        For a batch, omega is (B, ..., n). Rolling slip is omega - M zeta: what each wheel's
        speed asks beyond the motion it gets; side slip is S zeta. Both are rad/s and zero
        when the wheels agree. Raises KinematicsError for a wrong shape or non-finite speeds.
        """
        omega = self._rows(omega, len(self.wheels), "omega", "wheel speeds (rad/s), one per driven wheel")
        zeta = apply(self.W, omega)
        return zeta, omega - apply(self.M, zeta), apply(self.S, zeta)

    def _rows(self, value: object, width: int, name: str, what: str) -> np.ndarray:
        """value as finite floats (..., width) (for a batch (B, ..., width)), or a KinematicsError."""
        try:  # text, booleans and complex numbers refused, not converted
            x = real_array(value, name, what)
        except OptionError as exc:
            raise KinematicsError(exc.message, source=name, hint=exc.hint) from None
        least = 2 if self.batched else 1
        if x.ndim < least or x.shape[-1] != width or (self.batched and x.shape[0] != self.M.shape[0]):
            lead = f"({self.M.shape[0]}, ..., {width})" if self.batched else f"({width},) or (N, {width})"
            raise KinematicsError(f"expected {what}: shape {lead}, got {x.shape}", source=name)
        if not np.all(np.isfinite(x)):
            raise KinematicsError("values must be finite", source=name)
        return x

    def inverse(self, twist: np.ndarray) -> np.ndarray:
        """Body twist (..., 3) -> wheel speeds (..., n), refusing what the robot cannot do.

        For a batch, twist is (B, ..., 3). Raises KinematicsError naming the lost (null(M))
        or forbidden (sliding) direction of the first twist the robot cannot make.
        """
        zeta = self._rows(twist, 3, "twist", "a body twist (u m/s, v m/s, r rad/s)")
        # The test runs on zeta / s with s = max(1, max |zeta|): the same inequality as
        # |residual| > tol (1 + |zeta|), without overflow for a twist of 1e300.
        scale = np.maximum(1.0, np.max(np.abs(zeta), axis=-1, keepdims=True, initial=0.0))
        unit = zeta / scale
        residual = unit - apply(self.W, apply(self.M, unit))
        bound = FEASIBLE_TOL * (1.0 / scale[..., 0] + np.linalg.norm(unit, axis=-1))
        bad = np.linalg.norm(residual, axis=-1) > bound
        if np.any(bad):
            k = np.unravel_index(int(np.argmax(bad)), bad.shape)
            member = self if not self.batched else self.member(int(k[0]))
            raise member._refusal(zeta[k], unit[k], residual[k], float(scale[k][0]))
        with np.errstate(over="ignore", invalid="ignore"):
            omega = apply(self.M, zeta)
        if not np.all(np.isfinite(omega)):
            k = np.unravel_index(int(np.argmax(~np.all(np.isfinite(omega), axis=-1))), omega.shape[:-1])
            raise KinematicsError(
                f"robot {self.robot!r}: twist ({', '.join(f'{x:g}' for x in zeta[k])}) needs wheel speeds "
                f"too large for floating point", source="twist", hint="give a twist of physical size (m/s, rad/s)")
        return omega

    def member(self, i: int) -> Kinematics:
        """The Kinematics of member i of a batch."""
        return Kinematics(self.robot, self.wheels, self.sliding_wheels, self.M[i], self.S[i], self.W[i], self.length)

    def _refusal(self, zeta: np.ndarray, unit: np.ndarray, residual: np.ndarray, scale: float) -> KinematicsError:
        """The refusal of twist ``zeta`` = ``scale * unit``; ``residual`` is unit's unreachable part."""
        shown = "(" + ", ".join(f"{x:g}" for x in zeta) + ")"
        side = unit @ self.S.T
        if self.S.size and np.max(np.abs(side)) > FEASIBLE_TOL * (1.0 / scale + np.linalg.norm(unit)):
            i = int(np.argmax(np.abs(side)))
            row = self.S[i] / np.abs(self.S[i]).max()
            return KinematicsError(
                f"robot {self.robot!r} cannot make twist {shown}: wheel {self.sliding_wheels[i]!r} would have "
                f"to slide sideways (its side-slip constraint forbids it)",
                hint=f"that wheel allows only twists with {describe(row)} = 0 (u, v in m/s, r in rad/s); "
                     "fixed and steered wheels cannot move across their axis")
        direction = residual / np.linalg.norm(residual)
        return KinematicsError(
            f"robot {self.robot!r} cannot make twist {shown} (u m/s, v m/s, r rad/s): its wheels cannot "
            f"produce {describe(direction)}",
            hint="see the lost directions in 'wheelsim info'; the nearest twist it can make is ("
                 + ", ".join(f"{x:.6g}" for x in (unit - residual) * scale) + ")")


@dataclass(frozen=True)
class Analysis:
    """What a wheel layout can and cannot do.

    Attributes:
        rank: rank of M (how many independent twists wheel speeds command).
        singular_values: of M, descending (rad/s per unit twist; mixed units).
        condition: s_max / s_min of M (inf when rank < 3).
        scaled_condition: the same with r scaled by the characteristic length, unit-free.
        lost: (3 - rank, 3) twist directions the wheels cannot produce (null space of M).
        forbidden: (rank S, 3) twist directions the sliding constraints forbid.
        fighting: (m, n) wheel-speed combinations that cannot all be rolled without slip.
        weakest: (3,) the twist direction of the smallest singular value.
        undriven: (k, 3) twists no wheel forbids and no wheel speed commands: the body is
            free to drift along them (null space of M and S together). Empty for a sound layout.
    """

    rank: int
    singular_values: np.ndarray
    condition: float
    scaled_condition: float
    lost: np.ndarray
    forbidden: np.ndarray
    fighting: np.ndarray
    weakest: np.ndarray
    undriven: np.ndarray

    @property
    def holonomic(self) -> bool:
        return self.rank == 3 and len(self.forbidden) == 0

    @property
    def ill_conditioned(self) -> bool:
        return self.rank == 3 and self.scaled_condition > ILL_CONDITIONED


def analyze(kin: Kinematics) -> Analysis:
    """Rank, conditioning, lost, forbidden and fighting directions of a layout."""
    if not isinstance(kin, Kinematics):
        raise OptionError(f"expected a Kinematics (Kinematics.of(robot)), got {type(kin).__name__}", source="kin")
    if kin.batched:
        raise OptionError(f"analyze takes one robot's Kinematics, and these are of a batch of {len(kin.M)}",
                          source="kin", hint="analyze each member: analyze(Kinematics.of(batch[i]))")
    M, S = kin.M, kin.S
    n = len(M)
    s = np.linalg.svd(M, compute_uv=False) if n else np.zeros(0)
    s = np.concatenate([s, np.zeros(3 - len(s))]) if len(s) < 3 else s
    tol = RANK_TOL * (s[0] if len(s) and s[0] > 0 else 1.0)
    rank = int(np.sum(s > tol))
    scaled = M * np.array([1.0, 1.0, 1.0 / kin.length]) if n else M
    ss = np.linalg.svd(scaled, compute_uv=False) if n else np.zeros(3)
    ss = np.concatenate([ss, np.zeros(3 - len(ss))]) if len(ss) < 3 else ss
    condition = float(s[0] / s[2]) if rank == 3 else float("inf")
    scaled_condition = float(ss[0] / ss[2]) if rank == 3 else float("inf")
    _, _, vt = np.linalg.svd(M if n else np.zeros((1, 3)))
    weakest = vt[-1] * np.sign(vt[-1][np.argmax(np.abs(vt[-1]))])
    lost = null_basis(M if n else np.zeros((0, 3)), rank)
    s_rank = int(np.linalg.matrix_rank(S, tol=RANK_TOL * max(1.0, float(np.abs(S).max()))) if S.size else 0)
    forbidden = _rref(np.linalg.svd(S)[2][:s_rank]) if s_rank else np.zeros((0, 3))
    if len(forbidden):
        forbidden = forbidden / np.linalg.norm(forbidden, axis=1, keepdims=True)
    # Wheel speeds the robot can roll without slip are M applied to the allowed twists.
    allowed = null_basis(S, s_rank) if S.size else np.eye(3)
    reachable = allowed @ M.T if n else np.zeros((0, 0))
    r_rank = int(np.linalg.matrix_rank(reachable, tol=RANK_TOL * max(1.0, float(np.abs(reachable).max(initial=0))))) \
        if reachable.size else 0
    fighting = null_basis(reachable, r_rank) if n and reachable.size else np.eye(n)
    both = np.vstack([M, S])
    b_rank = int(np.linalg.matrix_rank(both, tol=RANK_TOL * max(1.0, float(np.abs(both).max(initial=0))))) \
        if both.size else 0
    undriven = null_basis(both, b_rank) if both.size else np.eye(3)
    return Analysis(rank, s[:3], condition, scaled_condition, lost, forbidden, fighting, weakest, undriven)
