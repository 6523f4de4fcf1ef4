"""The time grid: t_k = k dt for k = 0..N, and the checks that make it a whole number of steps.

Shared by schedules (segment durations) and integration; pure Python and numpy.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import OptionError, shown

MAX_STEPS = 50_000_000
"""Most steps one run may have: (N+1) poses, twists and wheel speeds are ~3 GB there."""
MAX_VALUES = 950_000_000
"""Most numbers one run may hold, 7.1 GiB of doubles: MAX_STEPS steps of the 4-wheel
mecanum's 19 columns (:func:`~wheelsim.simulation.trajectory.column_bound`: t..r, omega_, cmd_
and slip_ of each wheel). A robot with more columns, or a batch, gets proportionally fewer
steps."""
DEFAULT_DURATION = 10.0
"""Seconds simulated for constant inputs when no duration is given (the seed's 10 s)."""
DEFAULT_DT = 0.1
"""simulate's default time step, s."""
GRID_TOL = 1e-9
"""duration / dt must be within this (relative) of a whole number."""


def _seconds(name: str, value: object) -> float:
    if not isinstance(value, (int, float, np.floating, np.integer)) or isinstance(value, bool):
        raise OptionError(f"must be a number of seconds, got {shown(value)}", source=name)
    try:
        seconds = float(value)
    except OverflowError:  # a Python int beyond the float range
        raise OptionError(f"must be a positive number of seconds, got an integer of {len(str(value)):,} digits",
                          source=name) from None
    if not math.isfinite(seconds) or seconds <= 0:
        raise OptionError(f"must be a positive number of seconds, got {shown(value)}", source=name)
    return seconds


def _num(x: float) -> str:
    """``x`` short (``%g``) when that is exact, else every digit: 0.1 as a float32 is 0.10000000149011612."""
    text = f"{x:g}"
    return text if float(text) == x else repr(x)


def count_text(x: float) -> str:
    """A step count for a message: digits with commas, or 1.2e+301 for one too long to read."""
    return f"{x:,.0f}" if x < 1e15 else f"{x:.3g}"


def check_dt(dt: object) -> float:
    """dt as a positive finite number of seconds, or an OptionError naming ``dt``."""
    return _seconds("dt", dt)


def step_count(duration: float, dt: float) -> int:
    """N = duration / dt, refusing what is not a positive whole number of steps.

    Raises OptionError (naming ``duration`` or ``dt``) for non-finite or non-positive values,
    a ratio that is not a whole number to 1e-9 relative, or more than :data:`MAX_STEPS`
    steps (before anything is allocated, saying how many steps were asked for).
    """
    total, step = _seconds("duration", duration), check_dt(dt)
    ratio = total / step
    if not ratio <= MAX_STEPS:  # also an overflow to inf
        # Name the value further from an ordinary run (10 s at 0.1 s): --duration 1e300 is the
        # duration's fault, --dt 1e-300 the step's.
        blame = "duration" if total / DEFAULT_DURATION >= DEFAULT_DT / step else "dt"
        asked = (f"duration {total:g} s / dt {step:g} s overflows" if not math.isfinite(ratio) else
                 f"duration {total:g} s at dt {step:g} s asks for {count_text(ratio)} steps")
        raise OptionError(f"{asked}; at most {MAX_STEPS:,} steps are allowed", source=blame,
                          hint="use a larger dt or a shorter duration")
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > GRID_TOL * ratio:
        near = max(1, steps)
        meant = float(f"{step:g}")
        why = (f"; dt is {step!r}: {step:g} as a float32, give it as a Python float"
               if meant != step and float(np.float32(meant)) == step else "")
        raise OptionError(
            f"duration {_num(total)} s is not a whole number of steps of dt {_num(step)} s ({ratio:.10g} steps){why}",
            source="dt", hint=f"e.g. dt={total / near:.6g} ({near} steps) or duration={near * step:.6g}")
    return steps


def check_values(steps: int, columns: int, batch: int, source: str) -> None:
    """Refuse (OptionError naming ``source``) a run whose ``steps`` rows of ``columns`` numbers, for
    ``batch`` robots, are more than :data:`MAX_VALUES`: before anything that size is allocated."""
    values = batch * steps * columns
    if values > MAX_VALUES:
        fit = MAX_VALUES // max(1, batch * columns)
        who = f"{batch:,} robots x " if batch > 1 else ""
        raise OptionError(f"{who}{steps:,} steps x {columns} columns are {values:,} numbers "
                          f"({values * 8 / 2**30:.3g} GiB); at most {MAX_VALUES:,} are allowed in one run",
                          source=source, hint=f"at most {fit:,} steps " + ("for this batch" if batch > 1 else
                                                                           "for this robot") +
                          ": a larger dt, a shorter duration" + (" or fewer robots" if batch > 1 else ""))


def time_grid(duration: float, dt: float) -> np.ndarray:
    """The times t_k = k dt, k = 0..N, shape (N+1,), in s. N as :func:`step_count` checks.

    Computed as ``k * duration / N`` (multiply, then one division), so t_k is the float
    nearest the decimal k * dt the user meant (0.3, not 0.30000000000000004) and t_N is
    exactly ``duration``.
    """
    return grid_times(step_count(duration, dt), float(duration))


def grid_times(steps: int, total: float) -> np.ndarray:
    """t_k = k total / N for k = 0..N, (N+1,) s: t_N is exactly ``total``."""
    t = np.arange(steps + 1, dtype=float)
    t *= total
    t /= steps
    return t
