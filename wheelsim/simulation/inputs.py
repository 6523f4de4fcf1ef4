"""The ways to drive a robot, as types: wheel speeds, twists, or a schedule.

Each input checks its own shape and values when made, and speaks the API's words
(``omega``, ``twist``, ``steer``). :func:`wheelsim.simulation.plan.make_plan` resolves any
of them into per-step wheel speeds and twists.

    WheelSpeeds(omega)            omega (n,) constant, (N, n) per step (row k held over step k),
                                  or (B, N, n) per robot of a batch and step; rad/s, one column
                                  per driven wheel in file order. ``steer``: steered wheels'
                                  angles, rad, (m,) or (N, m).
    Twists(twist)                 body twist (u m/s, v m/s, r rad/s): (3,), (N, 3) or (B, N, 3).
    SegmentSchedule, TableSchedule  schedule files (:mod:`wheelsim.simulation.schedule_files`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from ..errors import OptionError
from ..model.arrays import real_array
from .schedule_files import SegmentSchedule, TableSchedule
from .timegrid import MAX_STEPS


def _numbers(value: object, name: str, what: str) -> np.ndarray:
    """value as a float array, refusing strings, booleans, complex numbers, ragged lists and mappings."""
    a = real_array(value, name, what)  # no copy of a float array: per-step inputs can be large
    if a.ndim == 0:
        raise OptionError(f"expected {what}, got one number {float(a):g}", source=name)
    # one sum is far cheaper than an elementwise mask; only a non-finite sum needs the full check
    with np.errstate(over="ignore", invalid="ignore"):  # a sum of huge finite values may overflow
        total = a.sum()
    if not np.isfinite(total) and not np.all(np.isfinite(a)):
        raise OptionError("values must be finite", source=name)
    if a.ndim >= 2 and a.shape[-2] > MAX_STEPS:
        raise OptionError(f"{a.shape[-2]:,} steps; at most {MAX_STEPS:,} are allowed", source=name)
    if a.ndim >= 2 and a.shape[-2] < 1:
        raise OptionError("per-step values need at least one row", source=name)
    return a


@dataclass(frozen=True, eq=False)
class WheelSpeeds:
    """Wheel speeds, rad/s: (n,) constant, (N, n) per step, (B, N, n) per batch member and step.

    ``steer`` (steered wheels only): their angles, rad from body x, (m,) constant or (N, m)
    per step; default their theta in the robot file.
    """

    omega: np.ndarray
    steer: np.ndarray | None = None

    def __init__(self, omega: object, steer: object | None = None) -> None:
        w = _numbers(omega, "omega", "wheel speeds (rad/s), one per driven wheel")
        if w.ndim > 3:
            raise OptionError(f"expected (n,), (N, n) or (B, N, n) wheel speeds, got shape {w.shape}", source="omega")
        s = None if steer is None else _numbers(steer, "steer", "steering angles (rad), one per steered wheel")
        if s is not None and (s.ndim > 2 or (s.ndim == 2 and (w.ndim != 2 or len(s) != len(w)))):
            raise OptionError(f"steering angles of shape {s.shape} do not match wheel speeds of shape {w.shape}: "
                              "give (m,) angles, or (N, m) with one row per row of omega", source="steer")
        object.__setattr__(self, "omega", w)
        object.__setattr__(self, "steer", s)

    @property
    def per_step(self) -> bool:
        return self.omega.ndim >= 2


@dataclass(frozen=True, eq=False)
class Twists:
    """Body twists (u m/s, v m/s, r rad/s): (3,) constant, (N, 3) per step, (B, N, 3) per member."""

    twist: np.ndarray

    def __init__(self, twist: object) -> None:
        z = _numbers(twist, "twist", "a body twist u, v, r (m/s, m/s, rad/s)")
        if z.shape[-1] != 3 or z.ndim > 3:
            raise OptionError(f"a twist is (u, v, r): shape (3,), (N, 3) or (B, N, 3), got {z.shape}", source="twist")
        object.__setattr__(self, "twist", z)

    @property
    def per_step(self) -> bool:
        return self.twist.ndim >= 2


Input = Union[WheelSpeeds, Twists, SegmentSchedule, TableSchedule]
"""Anything :func:`wheelsim.simulate` can drive a robot with."""
