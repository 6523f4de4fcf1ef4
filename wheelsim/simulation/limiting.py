"""Motor limits applied to a run's per-step commands (DESIGN.md section 13), before integration.

Pure numpy. The simulator resolves any input into per-step wheel speeds, twists and steering
angles (the plan); this module turns those *commands* into what limited motors do:

- wheel speeds beyond ``max_speed`` (from ``omega`` or omega segments/tables) clip wheel by
  wheel, as a motor controller does (the motion is then not the one the speeds asked for);
- twists beyond ``max_speed`` (from ``twist`` or twist segments) are desaturated as a whole,
  keeping their direction (WPILib's desaturateWheelSpeeds);
- steering angles clip to ``max_steer`` and turn at most ``max_steer_rate``;
- each wheel slews toward its command at ``max_accel``, starting from rest.

Slewing uses :func:`wheelsim.kinematics.limits.slew`: one closed-form ramp per run of equal
command rows (a constant input or a schedule of S segments costs S array operations), or for
commands that change every step one pass per lag episode of each wheel, never a loop per step
where the wheels keep up. Rows whose wheel speeds or steering changed get the least-squares twist of
what the wheels do; rows only scaled by desaturation keep their (scaled) twist. When no
limit changes anything the plan is returned as it was, so runs within the limits are
bit-for-bit what they were without limits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..kinematics.limits import Limits, slew

__all__ = ["Limited", "limit_commands"]


@dataclass(frozen=True)
class Limited:
    """Commands after the limits.

    Attributes:
        omega: (..., R, n) wheel speeds the motors turn, rad/s.
        twist: (..., R, 3) the twists they make.
        steer: (..., R, m) steering angles, rad, or None.
        command: (..., R, n) the wheel speeds commanded (the input's, before the limits).
        notes: what the limits changed, one sentence each (for a warning).
    """

    omega: np.ndarray
    twist: np.ndarray
    steer: np.ndarray | None
    command: np.ndarray
    notes: tuple[str, ...]


def limit_commands(omega: np.ndarray, twist: np.ndarray, from_twist: np.ndarray | bool, lim: Limits, dt: float,
                   forward: Callable[[np.ndarray, np.ndarray | None], np.ndarray],
                   steer: np.ndarray | None = None, rest: np.ndarray | None = None, repeat: int = 1
                   ) -> Limited | None:
    """Apply the limits to per-step commands; None when they change nothing.

    Args:
        omega: (..., R, n) commanded wheel speeds, rows held over steps (or samples at t_k).
        twist: (..., R, 3) the twists of those rows.
        from_twist: bool, broadcastable to (..., R): rows that came from a twist (desaturated
            as a whole) rather than from wheel speeds (clipped wheel by wheel).
        lim: the robot's limits.
        dt: s between rows.
        forward: (omega (..., R, n), steer (..., R, m) or None) -> twists (..., R, 3) of what the
            wheels do (least squares); used on the rows the limits changed.
        steer: (..., R, m) commanded steering angles (rad) or None; ``rest`` (m,) their rest angles.
        repeat: steps each row stands for (a constant input's one row holds for every step), for the notes.
    """
    if not lim.accel_limited and (steer is None or not lim.steer_limited) and _within_speed(omega, lim):
        return None  # the common case, commands within max_speed: no (N, n) copies or ratios
    w = np.array(omega, dtype=float)
    z = np.array(twist, dtype=float)
    rows = w.shape[:-1]
    total = (rows[-1] if rows else 1) * repeat
    src = np.broadcast_to(np.asarray(from_twist, dtype=bool), rows)
    touched = np.zeros(rows, dtype=bool)
    notes: list[str] = []
    changed = False
    if lim.speed_limited:
        ratio = np.abs(w) / lim.max_speed
        worst = np.max(ratio, axis=-1)
        over = worst > 1.0
        scaled = over & src
        if scaled.any():
            factor = np.where(scaled, 1.0 / np.where(scaled, worst, 1.0), 1.0)
            w = w * factor[..., None]
            z = z * factor[..., None]
            busiest = np.argmax(np.where(scaled[..., None], ratio, -1.0).reshape(-1, w.shape[-1]).max(axis=0))
            notes.append(f"twists beyond max_speed were scaled down as a whole (direction kept) on "
                         f"{_steps(scaled, total)}, to {float(factor.min()):.3g} of the asked twist at worst "
                         f"(wheel {lim.wheels[int(busiest)]!r} at its {lim.max_speed[int(busiest)]:g} rad/s)")
            changed = True
        clipped = over & ~src
        if clipped.any():
            before = w
            w = np.where(clipped[..., None], np.clip(w, -lim.max_speed, lim.max_speed), w)
            touched |= clipped
            hit = np.any((before != w).reshape(-1, w.shape[-1]), axis=0)
            worst_cmd = np.max(np.abs(before).reshape(-1, w.shape[-1]), axis=0)
            parts = [f"{name!r} asked up to {worst_cmd[j]:.4g} rad/s, max_speed {lim.max_speed[j]:g}"
                     for j, name in enumerate(lim.wheels) if hit[j]]
            notes.append(f"wheel speeds beyond max_speed were clipped wheel by wheel on {_steps(clipped, total)} "
                         f"({'; '.join(parts)}): the motion is not the one those speeds ask for")
            changed = True
    st = steer
    if st is not None and rest is not None and lim.steer_limited:
        limited = _clip_steer(st, rest, lim.max_steer)
        if np.isfinite(lim.max_steer_rate).any():
            limited = _slew_rows(limited, dt, lim.max_steer_rate, rest)
        moved = np.any(limited != st, axis=-1)
        if moved.any():
            notes.append(f"steering held to max_steer / max_steer_rate on {_steps(moved, total)}")
            touched |= moved
            st = limited
            changed = True
    if lim.accel_limited:
        slewed = _slew_rows(w, dt, lim.max_accel, np.zeros(w.shape[-1]))
        moved = np.any(slewed != w, axis=-1)
        if moved.any():
            notes.append(f"max_accel ramped the wheels toward their commands (from rest at t = 0) on "
                         f"{_steps(moved, total)}")
            touched |= moved
            w = slewed
            changed = True
    if not changed:
        return None
    if touched.any():
        z = np.where(touched[..., None], forward(w, st), z)
    return Limited(w, z, st, np.broadcast_to(np.asarray(omega, dtype=float), w.shape), tuple(notes))


def _within_speed(omega: np.ndarray, lim: Limits) -> bool:
    """True when no commanded wheel speed exceeds its max_speed (per-wheel extremes, no temporaries)."""
    if not lim.speed_limited or omega.size == 0:
        return True
    # whole-array extremes first: contiguous reductions are ~20x faster than per-column ones
    # (a column's max over (N, n) strides through memory), and they settle the common case
    if max(float(np.max(omega)), -float(np.min(omega))) <= float(np.min(lim.max_speed)):
        return True
    axes = tuple(range(omega.ndim - 1))
    return bool(np.all(np.max(omega, axis=axes) <= lim.max_speed) and np.all(-np.min(omega, axis=axes) <= lim.max_speed))


def _steps(mask: np.ndarray, total: int) -> str:
    per_row = total // max(mask.shape[-1], 1)
    if mask.ndim > 1:
        return f"{int(np.any(mask, axis=tuple(range(mask.ndim - 1))).sum()) * per_row} of {total} steps (in some members)"
    return f"{int(mask.sum()) * per_row} of {total} steps"


def _clip_steer(steer: np.ndarray, rest: np.ndarray, max_steer: np.ndarray) -> np.ndarray:
    """Steering angles within rest +- max_steer, modulo half a turn (a reversed wheel is straight)."""
    delta = (steer - rest + np.pi / 2) % np.pi - np.pi / 2
    clipped = np.clip(delta, -max_steer, max_steer)
    return np.where(clipped == delta, steer, steer - delta + clipped)


def _slew_rows(values: np.ndarray, dt: float, rate: np.ndarray, start: np.ndarray) -> np.ndarray:
    """:func:`slew` along the row axis of (..., R, c) values (a batch's members side by side)."""
    if values.ndim == 2:
        return slew(values, dt, rate, start)
    lead = values.shape[:-2]
    R, c = values.shape[-2:]
    stacked = np.moveaxis(values.reshape(-1, R, c), 0, 1).reshape(R, -1)  # (R, members * c)
    members = stacked.shape[1] // c
    out = slew(stacked, dt, np.tile(rate, members), np.tile(start, members))
    return np.moveaxis(out.reshape(R, members, c), 1, 0).reshape(lead + (R, c))
