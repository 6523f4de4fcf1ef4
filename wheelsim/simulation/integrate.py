"""Body twists per step -> poses: three integrators (pure numpy; the grid is timegrid.py).

Frames and units: a twist zeta = (u, v, r) is in the body frame B (u forward, v left, m/s;
r yaw rate, rad/s); a pose eta = (x, y, psi) is in the ground frame I (m, m, rad, psi
unwrapped). Shapes: twists (N, 3) or (N+1, 3), poses (N+1, 3), row k at t_k = k dt; with a leading
batch axis (B, N, 3) -> (B, N+1, 3) for B robots at once (one code path: a single run is a
batch of one).
No I/O, no printing; the only errors are :class:`~wheelsim.errors.OptionError`, naming the
API's parameters (``dt``, ``twists``, ``initial``, ``method``).

The integrators (docs/design.md, Integration):

``exact``
    Wheel speeds, hence the twist, are held over each step (zero-order hold), so each step
    is an SE(2) exponential (:mod:`wheelsim.simulation.se2`): the robot moves on a circular
    arc (a line when r = 0), its ground displacement ``dt * sinc(r dt / 2) * R(psi_m) (u, v)``
    with psi_m the heading at mid-step.
``euler``
    ``eta_{k+1} = eta_k + dt J(psi_k) zeta_k``, the seed's MATLAB loop, computed in the
    same floating-point order so it reproduces a literal transcription of the loop.
``rk4``
    Classic fourth-order Runge-Kutta, for twists interpolated linearly between knots (or
    held). psi' = r does not depend on x, y, so every stage of every step is known once the
    headings are summed: the whole scheme is array operations.

Round-off. A run is a cumulative sum, so naive summation over N steps can lose about
N * eps * |psi| (1e7 steps at psi ~ 1e3 rad: ~1e-6 rad). ``exact`` and ``rk4`` therefore
sum in blocks of :data:`CHUNK` steps: inside a block a plain cumulative sum of small
numbers, across blocks a compensated (double-double) running total, so the error stays
near the last bit of the result plus ~CHUNK * eps of a block's own travel. ``euler`` keeps
the seed's plain left-to-right sums on purpose (it exists to reproduce the seed's numbers).
A constant twist (:func:`integrate_constant`) uses the closed-form arc at every t_k and
accumulates nothing.

Speed and memory: the per-step work is three sines/cosines (``exact``) or eight (``rk4``)
plus a few multiply-adds, done block by block in preallocated buffers, so temporaries are
O(CHUNK) whatever N and B are and the only O(N) allocation is the (N+1, 3) result. Sines and
cosines are taken of block-relative angles (small, so numpy skips its slow argument
reduction) and the block's start heading is rotated in by the angle-addition formulas.
Headings within a block are summed with a vectorised compensated (TwoSum) cumulative sum.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from typing import Literal

import numpy as np

from ..errors import OptionError
from .se2 import sinc
from .timegrid import MAX_STEPS

Method = Literal["exact", "euler", "rk4"]
METHODS: tuple[str, ...] = ("exact", "euler", "rk4")
Interp = Literal["hold", "linear"]

CHUNK = 1 << 15
"""Numbers per block and component (B robots x steps): large enough to hide numpy's per-call
cost, small enough for cache."""
MIN_BLOCK = 16
"""Fewest steps per block, however large the batch."""


def integrate(
    twists: np.ndarray,
    dt: float,
    initial: np.ndarray | tuple[float, float, float] = (0.0, 0.0, 0.0),
    method: str = "exact",
    *,
    interp: str = "hold",
) -> np.ndarray:
    """Integrate body twists into ground-frame poses.

    Args:
        twists: with ``interp="hold"``, (N, 3) or (B, N, 3): row k = (u, v, r) held over
            [t_k, t_k+1). With ``interp="linear"``, (N+1, 3) or (B, N+1, 3): row k is the twist
            *at* t_k and the twist varies linearly between rows (``euler`` samples it at t_k;
            ``exact`` refuses, as a linearly varying twist has no closed-form step; use ``rk4``).
        dt: step, s (positive, finite).
        initial: pose at t_0, (x m, y m, psi rad), ground frame: (3,), or (B, 3) per robot.
        method: ``"exact"``, ``"euler"`` or ``"rk4"``.
        interp: ``"hold"`` or ``"linear"``, as above.

    Returns:
        (N+1, 3) poses (x, y, psi), or (B, N+1, 3); row 0 is ``initial``; psi unwrapped.
    """
    z, h, eta0, single = _check(twists, dt, initial, method, interp)
    if interp == "linear":
        if method == "exact":
            raise OptionError("the exact integrator needs wheel speeds held over each step, and these twists "
                              "vary linearly between steps", source="method",
                              hint="use method rk4, or hold each row's speeds (interp hold)")
        start, end = z[:, :-1], z[:, 1:]
        out = _by_groups(_euler, (start,), h, eta0) if method == "euler" else \
            _by_groups(_rk4, (start, end), h, eta0)
    elif method == "exact":
        out = _by_groups(_exact, (z,), h, eta0)
    elif method == "euler":
        out = _by_groups(_euler, (z,), h, eta0)
    else:
        out = _by_groups(_rk4, (z, z), h, eta0)
    return out[0] if single else out


def integrate_constant(
    twist: np.ndarray | tuple[float, float, float],
    steps: int,
    dt: float,
    initial: np.ndarray | tuple[float, float, float] = (0.0, 0.0, 0.0),
    method: str = "exact",
) -> np.ndarray:
    """Integrate one constant body twist (3,) (or one per robot, (B, 3)) for ``steps`` steps.

    Returns (steps+1, 3) poses, or (B, steps+1, 3). ``exact`` evaluates the closed-form arc
    at each t_k = k dt (see :func:`arc`), so nothing accumulates; ``euler`` and ``rk4`` run
    their general schemes on the repeated twist (broadcast, not copied).
    """
    zeta = np.asarray(twist, dtype=float)
    if zeta.shape[-1:] != (3,) or zeta.ndim > 2:
        raise OptionError(f"a twist is (u, v, r), 3 values (or (B, 3)); got shape {zeta.shape}", source="twist")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or not 1 <= steps <= MAX_STEPS:
        raise OptionError(f"steps must be a whole number from 1 to {MAX_STEPS:,}, got {steps!r}", source="steps")
    if method == "exact":
        _check(zeta[..., None, :], dt, initial, method, "hold")
        t = np.arange(int(steps) + 1, dtype=float)
        t *= float(dt)
        return arc(zeta, t, initial)
    return integrate(np.broadcast_to(zeta[..., None, :], zeta.shape[:-1] + (int(steps), 3)), dt, initial, method)


def arc(
    twist: np.ndarray | tuple[float, float, float],
    t: np.ndarray,
    initial: np.ndarray | tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """The pose (m, 3) reached after times t (s, (m,)) at a constant body twist (3,).

    With a twist (B, 3) (and initial (3,) or (B, 3)), poses (B, m, 3). The SE(2)
    exponential: psi = psi0 + r t and the ground displacement is the chord
    ``t * sinc(r t / 2) * R(psi0 + r t / 2) (u, v)``, so a full circle closes to round-off.
    """
    zeta = np.asarray(twist, dtype=float)
    single = zeta.ndim == 1
    zeta = zeta.reshape(-1, 3)
    eta0 = np.broadcast_to(np.asarray(initial, dtype=float), zeta.shape)
    t = np.asarray(t, dtype=float)
    out = np.empty((len(zeta), len(t), 3))
    u, v, r = (zeta[:, j:j + 1] for j in range(3))
    x0, y0, psi0 = (eta0[:, j:j + 1] for j in range(3))
    half = t * (0.5 * r)
    mid = half + psi0
    scale = sinc(half)
    scale *= t
    c, s = np.cos(mid), np.sin(mid)
    np.multiply(c, u, out=out[..., 0])
    out[..., 0] -= s * v
    out[..., 0] *= scale
    out[..., 0] += x0
    np.multiply(s, u, out=out[..., 1])
    out[..., 1] += c * v
    out[..., 1] *= scale
    out[..., 1] += y0
    np.multiply(t, r, out=out[..., 2])
    out[..., 2] += psi0
    return out[0] if single else out


# --------------------------------------------------------------------------------------
# internals: every array has a leading batch axis B (1 for a single run)


def _check(twists: np.ndarray, dt: float, initial: object, method: str, interp: str
           ) -> tuple[np.ndarray, float, np.ndarray, bool]:
    if method not in METHODS:
        raise OptionError(f"unknown integrator {method!r}", source="method", hint="choose exact, euler or rk4")
    if interp not in ("hold", "linear"):
        raise OptionError(f"unknown interpolation {interp!r}", source="interp", hint="choose hold or linear")
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)) \
            or not math.isfinite(dt) or dt <= 0:
        raise OptionError(f"must be a positive number of seconds, got {dt!r}", source="dt")
    try:
        z = np.asarray(twists, dtype=float)
    except (TypeError, ValueError):
        raise OptionError(f"expected twists as numbers, got {type(twists).__name__}", source="twists") from None
    minimum = 2 if interp == "linear" else 1
    single = z.ndim == 2
    if z.ndim not in (2, 3) or z.shape[-1] != 3 or z.shape[-2] < minimum or (z.ndim == 3 and len(z) < 1):
        want = "(N+1, 3) knot twists, N >= 1" if interp == "linear" else "(N, 3) twists, N >= 1"
        raise OptionError(f"expected {want} (or with a leading batch axis); got shape {z.shape}", source="twists")
    if z.shape[-2] - (interp == "linear") > MAX_STEPS:
        raise OptionError(f"{z.shape[-2]:,} steps asked for; at most {MAX_STEPS:,} are allowed", source="twists")
    z = z[None] if single else z
    try:
        eta0 = np.array(np.broadcast_to(np.asarray(initial, dtype=float), (len(z), 3)))
    except (TypeError, ValueError):
        raise OptionError(f"initial pose must be 3 values (x, y, psi), or (B, 3); got {initial!r}",
                          source="initial") from None
    if not np.all(np.isfinite(eta0)):
        raise OptionError(f"initial pose must be finite; got {initial!r}", source="initial")
    return z, float(dt), eta0, single


class _Sum:
    """Compensated (double-double) running totals, one per robot, carried across blocks."""

    __slots__ = ("hi", "lo")

    def __init__(self, value: np.ndarray) -> None:
        self.hi, self.lo = np.array(value, dtype=float), np.zeros(len(value))

    def apply(self, local: np.ndarray, out: np.ndarray) -> None:
        """out = total + local, rounded once (local (B, k) is small next to the total)."""
        np.add(local, self.lo[:, None], out=out)
        out += self.hi[:, None]

    def advance(self, b: np.ndarray) -> None:
        """total += b (B,), keeping the rounding error (Knuth's TwoSum: s + err == hi + b)."""
        s = self.hi + b
        bb = s - self.hi
        err = (self.hi - (s - bb)) + (b - bb)
        self.hi, self.lo = s, self.lo + err


GROUP = CHUNK // 64
"""Most robots integrated side by side: a larger batch goes group by group, so a block's
buffers (members x steps) stay at CHUNK numbers with 64 steps per row instead of growing
with B (B = 1e4 x N = 1e3: 1.4 s in one group, 0.84 s in groups of 512, 1.1 s of 2048)."""


def _by_groups(scheme: Callable[..., np.ndarray], twists: tuple[np.ndarray, ...], h: float,
               eta0: np.ndarray) -> np.ndarray:
    """Run ``scheme(*twists, h, eta0, out)`` on members in groups of GROUP into one (B, N+1, 3)."""
    nb, n = twists[0].shape[0], twists[0].shape[1]
    out = np.empty((nb, n + 1, 3))
    for g0 in range(0, nb, GROUP):
        g = slice(g0, min(g0 + GROUP, nb))
        sliced: dict[int, np.ndarray] = {}  # one slice per distinct array: rk4 of held twists passes z twice
        scheme(*(sliced.setdefault(id(z), z[g]) for z in twists), h, eta0[g], out[g])
    return out


_SCRATCH = threading.local()
SCRATCH_SETS = 2
"""Sets of scratch buffers kept per thread (a batch's full groups and its last one)."""


def _scratch(key: tuple[object, ...], make: Callable[[], tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """The scratch buffers of ``key`` (scheme and shape), made once per thread and reused by
    the next call of the same shape. Callers that integrate many small batches (a drift study:
    thousands of calls) would otherwise get fresh memory from the system each call, and its
    page faults cost a quarter of their time. At most SCRATCH_SETS sets of ~CHUNK numbers each
    are kept; every buffer is overwritten before it is read."""
    cache: dict[tuple[object, ...], tuple[np.ndarray, ...]] = _SCRATCH.__dict__.setdefault("sets", {})
    found = cache.get(key)
    if found is None:
        if len(cache) >= SCRATCH_SETS:
            cache.pop(next(iter(cache)))
        found = cache[key] = make()
    return found


def _blocks(batch: int, n: int) -> tuple[int, range]:
    """Steps per block m for B robots (B m ~ CHUNK numbers), and the block starts."""
    m = max(MIN_BLOCK, CHUNK // max(batch, 1))
    return min(m, n), range(0, n, m)


def _compensated_cumsum(a: np.ndarray, out: np.ndarray, work: np.ndarray, err: np.ndarray) -> None:
    """out[:, 0] = 0, out[:, 1:] = cumulative sums of a (B, k) along the steps, with each
    addition's rounding error recovered (TwoSum, vectorised: both operands of every addition
    are known once the plain cumulative sum exists) and added back, so out is accurate to
    ~eps |out|, not k eps |out|. ``work`` and ``err`` are (B, k) scratch buffers.
    """
    out[:, 0] = 0.0
    total = out[:, 1:]
    np.cumsum(a, axis=1, out=total)
    prev = out[:, :-1]
    np.subtract(total, prev, out=work)        # bb = s - prev
    np.subtract(total, work, out=err)         # s - bb
    np.subtract(prev, err, out=err)           # prev - (s - bb)
    np.add(err, a, out=err)
    np.subtract(err, work, out=err)           # err = (prev - (s - bb)) + (a - bb)
    np.cumsum(err, axis=1, out=err)
    total += err


def _turn(local: np.ndarray, base: _Sum, c: np.ndarray, s: np.ndarray, work: np.ndarray) -> None:
    """c, s = cos, sin of (base + local), local (B, k) being the angle from the block's start.

    numpy's sine and cosine of small arguments are 2-3x faster than of large ones (no
    argument reduction), and an unwrapped heading grows without bound; so trigonometry is
    done on block-relative angles and the block's start angle rotated in once by the
    angle-addition formulas (the same rounding as a direct cos(psi), ~eps absolute).
    ``local`` is overwritten.
    """
    hi, lo = base.hi, base.lo
    cb = (np.cos(hi) - np.sin(hi) * lo)[:, None]  # cos, sin of hi + lo to first order in lo (|lo| < ulp)
    sb = (np.sin(hi) + np.cos(hi) * lo)[:, None]
    np.cos(local, out=c)
    np.sin(local, out=s)
    np.multiply(s, sb, out=work)   # sb sl
    np.multiply(c, sb, out=local)  # sb cl
    c *= cb
    c -= work                      # cos(b + l) = cb cl - sb sl
    s *= cb
    s += local                     # sin(b + l) = cb sl + sb cl


def _exact(z: np.ndarray, h: float, eta0: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Held twists (B, N, 3) -> poses (B, N+1, 3), one SE(2) exponential per step.

    In complex form the step's ground displacement is ``dt sinc(th/2) e^{i psi_m} (u + i v)``;
    a complex product and one complex cumulative sum do x and y together.
    """
    nb, n = z.shape[0], z.shape[1]
    out[:, 0] = eta0
    psi, xs, ys = _Sum(eta0[:, 2]), _Sum(eta0[:, 0]), _Sum(eta0[:, 1])
    m, starts = _blocks(nb, n)
    # cum: heading change from block start, at step starts and the block end; block: poses of
    # a block, copied out in one write
    cum, half, scale, loc, c, s, work, rot, disp, block = _scratch(("exact", nb, m), lambda: (
        np.empty((nb, m + 1)), *(np.empty((nb, m)) for _ in range(6)),
        np.empty((nb, m), complex), np.empty((nb, m), complex), np.empty((nb, m, 3))))
    # u and v side by side in memory read as one complex u + i v, with no copy
    uv = z[..., :2].view(complex)[..., 0] if z.strides[-1] == z.itemsize else None
    for k0 in starts:
        k1 = min(k0 + m, n)
        k = k1 - k0
        half_, scale_, loc_, c_, s_, work_, rot_, disp_ = (
            a[:, :k] for a in (half, scale, loc, c, s, work, rot, disp))
        np.multiply(z[:, k0:k1, 2], h, out=half_)        # th = r dt ...
        _compensated_cumsum(half_, cum[:, :k + 1], c_, s_)  # ... summed within the block
        half_ *= 0.5                                      # th / 2
        sinc(half_, out=scale_)
        scale_ *= h                                       # dt sinc(th / 2)
        np.add(cum[:, :k], half_, out=loc_)               # psi_m - psi_block: mid-step heading in the block
        _turn(loc_, psi, c_, s_, work_)                   # cos, sin of the absolute psi_m
        psi.apply(cum[:, 1:k + 1], block[:, :k, 2])
        psi.advance(cum[:, k])
        np.multiply(c_, scale_, out=rot_.real)            # rot = dt sinc(th/2) e^{i psi_m}
        np.multiply(s_, scale_, out=rot_.imag)
        if uv is None:
            disp_.real[:] = z[:, k0:k1, 0]                # u + i v
            disp_.imag[:] = z[:, k0:k1, 1]
            disp_ *= rot_
        else:
            np.multiply(uv[:, k0:k1], rot_, out=disp_)
        np.cumsum(disp_, axis=1, out=disp_)
        xs.apply(disp_.real, block[:, :k, 0])
        xs.advance(disp_[:, -1].real)
        ys.apply(disp_.imag, block[:, :k, 1])
        ys.advance(disp_[:, -1].imag)
        out[:, k0 + 1:k1 + 1] = block[:, :k]
    return out


def _euler(z: np.ndarray, h: float, eta0: np.ndarray, out: np.ndarray) -> np.ndarray:
    """The seed's loop: each sum is sequential, left to right, exactly as the loop adds.

    ``x[k+1] = x[k] + dt * (cos(psi[k]) u - sin(psi[k]) v)`` is a cumulative sum of the
    terms after the first is added to the running value, so blocks continue bit for bit.
    """
    nb, n = z.shape[0], z.shape[1]
    out[:, 0] = eta0
    m, starts = _blocks(nb, n)
    c, s, d, tmp = (np.empty((nb, m)) for _ in range(4))
    block = np.empty((nb, m + 1, 3))  # row 0: the pose the block starts from
    block[:, 0] = eta0
    for k0 in starts:
        k1 = min(k0 + m, n)
        k = k1 - k0
        u, v, r = z[:, k0:k1, 0], z[:, k0:k1, 1], z[:, k0:k1, 2]
        c_, s_, d_, tmp_ = (a[:, :k] for a in (c, s, d, tmp))
        np.multiply(r, h, out=d_)                         # dt * r
        d_[:, 0] += block[:, 0, 2]
        np.cumsum(d_, axis=1, out=block[:, 1:k + 1, 2])   # psi_{k+1} = psi_k + dt r_k
        np.cos(block[:, :k, 2], out=c_)
        np.sin(block[:, :k, 2], out=s_)
        for col, (a, b, sign) in ((0, (c_, s_, -1.0)), (1, (s_, c_, 1.0))):
            # x: cos u - sin v; y: sin u + cos v (J(psi) zeta, the seed's eq. 1.1)
            np.multiply(a, u, out=d_)
            np.multiply(b, v, out=tmp_)
            if sign < 0:
                d_ -= tmp_
            else:
                d_ += tmp_
            d_ *= h
            d_[:, 0] += block[:, 0, col]
            np.cumsum(d_, axis=1, out=block[:, 1:k + 1, col])
        out[:, k0 + 1:k1 + 1] = block[:, 1:k + 1]
        block[:, 0] = block[:, k]
    return out


def _rk4(z0: np.ndarray, z1: np.ndarray, h: float, eta0: np.ndarray, out: np.ndarray) -> np.ndarray:
    """RK4 for eta' = J(psi) zeta(t), zeta linear over each step from z0[:, k] to z1[:, k].

    Stages: zeta at t_k, t_k + h/2 (the mean of the ends), t_k + h. Heading stages
    psi_k, psi_k + h/2 r0, psi_k + h/2 rm, psi_k + h rm; psi_{k+1} = psi_k + h/6 (r0 + 4 rm + r1),
    which is exact for linear r. Held twists pass z0 is z1.
    """
    nb, n = z0.shape[0], z0.shape[1]
    held = z0 is z1
    out[:, 0] = eta0
    psi, xs, ys = _Sum(eta0[:, 2]), _Sum(eta0[:, 0]), _Sum(eta0[:, 1])
    m, starts = _blocks(nb, n)
    cum = np.empty((nb, m + 1))
    base, ang, c, s, dx, dy, tmp, um, vm, rm = (np.empty((nb, m)) for _ in range(10))
    block = np.empty((nb, m, 3))
    for k0 in starts:
        k1 = min(k0 + m, n)
        k = k1 - k0
        a = slice(k0, k1)
        base_, ang_, c_, s_, dx_, dy_, tmp_, um_, vm_, rm_ = (
            q[:, :k] for q in (base, ang, c, s, dx, dy, tmp, um, vm, rm))
        u0, v0, r0 = z0[:, a, 0], z0[:, a, 1], z0[:, a, 2]
        u1, v1, r1 = z1[:, a, 0], z1[:, a, 1], z1[:, a, 2]
        if held:
            um_, vm_, rm_ = u0, v0, r0
        else:
            np.add(u0, u1, out=um_)
            um_ *= 0.5
            np.add(v0, v1, out=vm_)
            vm_ *= 0.5
            np.add(r0, r1, out=rm_)
            rm_ *= 0.5
        # heading increment per step, h/6 (r0 + 4 rm + r1), summed within the block
        np.multiply(rm_, 4.0, out=tmp_)
        tmp_ += r0
        tmp_ += r1
        tmp_ *= h / 6.0
        _compensated_cumsum(tmp_, cum[:, :k + 1], c_, s_)
        base_[:] = cum[:, :k]                             # psi_k - psi_block, block-relative
        psi.apply(cum[:, 1:k + 1], block[:, :k, 2])
        dx_.fill(0.0)
        dy_.fill(0.0)
        stages = ((None, 0.0, u0, v0, 1.0), (r0, 0.5, um_, vm_, 2.0),
                  (rm_, 0.5, um_, vm_, 2.0), (rm_, 1.0, u1, v1, 1.0))
        for rate, frac, uu, vv, weight in stages:
            if rate is None:
                ang_[:] = base_
            else:
                np.multiply(rate, frac * h, out=ang_)
                ang_ += base_
            _turn(ang_, psi, c_, s_, tmp_)                # cos, sin of the absolute stage heading
            # weight * J(angle) (uu, vv): x += w (c uu - s vv), y += w (s uu + c vv)
            for acc, trig, comp, sign in ((dx_, c_, uu, 1.0), (dx_, s_, vv, -1.0), (dy_, s_, uu, 1.0), (dy_, c_, vv, 1.0)):
                np.multiply(trig, comp, out=tmp_)
                if weight != 1.0:
                    tmp_ *= weight
                if sign > 0:
                    acc += tmp_
                else:
                    acc -= tmp_
        psi.advance(cum[:, k])
        dx_ *= h / 6.0
        dy_ *= h / 6.0
        np.cumsum(dx_, axis=1, out=dx_)
        np.cumsum(dy_, axis=1, out=dy_)
        xs.apply(dx_, block[:, :k, 0])
        xs.advance(dx_[:, -1])
        ys.apply(dy_, block[:, :k, 1])
        ys.advance(dy_[:, -1])
        out[:, k0 + 1:k1 + 1] = block[:, :k]
    return out
