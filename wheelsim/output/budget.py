"""What a run will allocate, known before it starts, and the refusal when it will not fit.

A run holds its trajectory in memory: N+1 rows of every CSV column (t, pose, twist, wheel
speeds, slips, steering), plus the simulation's temporaries while it integrates, plus what
drawing needs. Writing the CSV costs no memory per step (it formats 1024 rows at a time).
The coefficients below were measured on the project's machine with ``ru_maxrss`` around
``simulate`` and the writers (bench/bench_outputs.py prints them again):

- simulate: 10.3 bytes per column and step with 4 wheels (15 columns), 11.9 with 64
  wheels (135 columns);
- PNG and GIF: what they draw is bounded by their pixels (pictures/decimate.py), and what
  they hold per step while choosing it is a mask and a column copy or two: 8.5 to 9.2 bytes
  per step measured at 1e7 steps (peak RSS of ``run --no-csv`` with and without pictures,
  a strafe at dt 0.001 and a circle retraced 4,800 times), whatever the wheel count.

:func:`check_run` refuses a run whose estimate exceeds the memory available (Linux's
``MemAvailable``, or a limit the caller gives), saying how many steps would fit. It also
caps the steps by the number of columns, so the step limit scales with the wheel count.
"""

from __future__ import annotations

import math

from ..errors import OptionError
from ..simulation.timegrid import MAX_VALUES

BASE_BYTES = 200 * 2**20
"""The interpreter with numpy, pydantic and matplotlib loaded (measured ~140 MB), rounded up."""
SIM_BYTES_PER_VALUE = 13
"""Peak bytes per CSV column per step while simulating (measured 10.3 to 11.9), rounded up."""
PICTURE_BYTES_PER_STEP = 16
"""Peak bytes per step the PNG and GIF add to a run (measured 8.5 to 9.2), rounded up."""


def picture_bytes_per_step(wheels: int) -> int:
    """Peak bytes per step of drawing a run's PNG or GIF: the same with any number of ``wheels``."""
    return PICTURE_BYTES_PER_STEP


def _per_step(columns: int, wheels: int, batch: int, pictures: bool) -> int:
    return batch * (columns * SIM_BYTES_PER_VALUE + (picture_bytes_per_step(wheels) if pictures else 0))


def run_bytes(steps: int, columns: int, *, wheels: int = 4, batch: int = 1, pictures: bool = True) -> int:
    """Estimated peak bytes of a run of ``steps`` steps with ``columns`` CSV columns.

    ``wheels``: the robot's wheel count; ``batch`` robots at once multiply the trajectory;
    ``pictures``: a PNG or GIF is drawn.
    """
    return BASE_BYTES + (steps + 1) * _per_step(columns, wheels, batch, pictures)


def step_limit(columns: int, *, batch: int = 1) -> int:
    """Most steps a run may have: :data:`MAX_VALUES` shared by its columns (and batch)."""
    return max(1, MAX_VALUES // max(1, columns * batch))


def available_memory(meminfo: str = "/proc/meminfo") -> int | None:
    """Bytes of memory available to a new process (Linux's MemAvailable), or None if unknown."""
    try:
        with open(meminfo, encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def steps_that_fit(available: int, columns: int, *, wheels: int = 4, batch: int = 1, pictures: bool = True) -> int:
    """The most steps whose :func:`run_bytes` is within ``available`` (0 if none)."""
    return max(0, (available - BASE_BYTES) // _per_step(columns, wheels, batch, pictures) - 1)


def _size(n: float) -> str:
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 2**10:.3g} KiB"


def check_run(steps: int, columns: int, *, wheels: int = 4, batch: int = 1, pictures: bool = True,
              available: int | None = None, source: str = "duration") -> int:
    """Refuse, before any work, a run that exceeds the step limit or the memory; returns its estimate (bytes).

    ``available``: bytes the run may use; None reads MemAvailable (no refusal for memory
    when that is unknown). The :class:`OptionError` names ``source`` and says how many
    steps would fit.
    """
    limit = step_limit(columns, batch=batch)
    if steps > limit:
        raise OptionError(f"{steps:,} steps of {columns} columns are more than the {limit:,} steps allowed for "
                          f"this robot ({MAX_VALUES:,} numbers in all)", source=source,
                          hint=f"at most {limit:,} steps: a larger dt or a shorter duration")
    need = run_bytes(steps, columns, wheels=wheels, batch=batch, pictures=pictures)
    have = available_memory() if available is None else available
    if have is not None and need > have:
        fit = min(limit, steps_that_fit(have, columns, wheels=wheels, batch=batch, pictures=pictures))
        what = "with pictures" if pictures else "without pictures"
        raise OptionError(f"{steps:,} steps of {columns} columns {what} need about {_size(need)} of memory; "
                          f"{_size(have)} is available", source=source,
                          hint=f"at most {fit:,} steps fit" + ("" if not pictures or fit == 0 else
                                                                 f" ({steps_that_fit(have, columns, batch=batch, pictures=False):,} "
                                                                 "without PNG and GIF)"))
    return need


def parse_size(text: str) -> int:
    """``"2G"``, ``"512M"``, ``"1.5GiB"``, ``"800000000"`` -> bytes (binary units)."""
    t = text.strip().lower().removesuffix("ib").removesuffix("b")
    scale = {"k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}.get(t[-1:], 1)
    number = t[:-1] if t[-1:] in "kmgt" and t else t
    try:
        value = float(number)
    except ValueError:
        raise OptionError(f"{text!r} is not a size", source="--max-memory", hint="e.g. 2G or 512M") from None
    if not math.isfinite(value) or value <= 0:
        raise OptionError(f"{text!r} is not a positive size", source="--max-memory", hint="e.g. 2G or 512M")
    return int(value * scale)
