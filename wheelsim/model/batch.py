"""Many robots of one layout at once: :class:`RobotBatch`, B parameter sets as (B, n) arrays.

Every study of a real robot (tolerances, noise, calibration) runs the same input on many
slightly different robots. A batch keeps one layout (wheel names, kinds, order, body, limits:
its ``robot``) and per-member numbers: radius ``a``, mounting angle ``theta``, position
``dx``, ``dy`` and roller angle ``phi``, each (B, n), SI units, angles in RADIANS (whatever the
robot file's ``angle_unit``). ``batch[i]`` is a plain, validated :class:`Robot`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..errors import OptionError, shown
from .arrays import real_array
from .robot import MAX_SIZE, MIN_SIZE, Robot, WheelArrays

PARAMETERS = ("a", "theta", "dx", "dy", "phi")
"""The per-wheel numbers a batch varies, in the order of :meth:`RobotBatch.of`'s keywords."""
MAX_BATCH = 10_000_000
"""Most robots in one batch: 5 parameters of 4 wheels of so many robots are 1.6 GB already
(the most runs a drift study takes, each block of 1000 its own batch)."""


@dataclass(frozen=True, eq=False)
class RobotBatch:
    """B robots of one layout.

    Attributes:
        robot: the layout: names, kinds, order, driven flags, castor offsets, body, skid model.
            Its own numbers are not used by the batch (member 0 need not equal it).
        a: (B, n) wheel radii, m.
        theta: (B, n) mounting angles, rad (steered wheels: their angle at rest).
        dx, dy: (B, n) wheel positions in the body frame, m.
        phi: (B, n) roller angles, rad (0 for wheels without rollers).
    """

    robot: Robot
    a: np.ndarray
    theta: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    phi: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.robot.wheels)
        arrays = {name: getattr(self, name) for name in PARAMETERS}
        shape = arrays["a"].shape
        for name, value in arrays.items():
            if value.shape != shape or value.ndim != 2 or value.shape[1] != n or value.shape[0] < 1:
                raise OptionError(f"expected (B, {n}) arrays (B >= 1 robots, one column per wheel of robot "
                                  f"{self.robot.name!r}), got shape {value.shape}", source=name)
            if not np.all(np.isfinite(value)):
                raise OptionError("values must be finite", source=name)
            value.setflags(write=False)
        if not np.all((arrays["a"] >= MIN_SIZE) & (arrays["a"] <= MAX_SIZE)):
            raise OptionError(f"wheel radii must be from {MIN_SIZE:g} to {MAX_SIZE:g} m", source="a")
        for name in ("dx", "dy"):
            if not np.all(np.abs(arrays[name]) <= MAX_SIZE):
                raise OptionError(f"positions must be within {MAX_SIZE:g} m of the origin", source=name)
        if not np.all(np.abs(arrays["phi"]) < math.pi / 2):
            raise OptionError("roller angles must be strictly between -pi/2 and pi/2 rad", source="phi")
        if np.any(arrays["phi"][:, ~self._layout().roller] != 0.0):
            raise OptionError("only roller wheels have a roller angle; phi must be 0 for the others", source="phi")

    def _layout(self) -> WheelArrays:
        return self.robot.arrays()

    @classmethod
    def of(cls, robot: Robot, size: int | None = None, **values: Any) -> RobotBatch:
        """A batch of ``robot``'s layout with per-member numbers.

        Args:
            robot: the layout, and the value of every parameter not given.
            size: B; default the batch size the given arrays imply (1 if none is given).
            a, theta, dx, dy, phi: arrays broadcasting to (B, n): radii and positions in m,
                angles in radians.
        """
        if not isinstance(robot, Robot):
            raise OptionError(f"expected a Robot, got {type(robot).__name__}", source="robot")
        unknown = sorted(set(values) - set(PARAMETERS))
        if unknown:
            raise OptionError(f"unknown parameter {unknown[0]!r}", source=unknown[0],
                              hint="a batch varies " + ", ".join(PARAMETERS))
        base = robot.arrays()
        given: dict[str, np.ndarray] = {}
        for name, value in values.items():
            if value is None:
                continue
            given[name] = real_array(value, name, "numbers (m, or rad for angles), broadcasting to (B, n)")
        n = len(robot.wheels)
        if size is None:
            size = max([int(np.prod(v.shape[:-1])) if v.ndim == 2 else 1 for v in given.values()] or [1])
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise OptionError(f"batch size must be a whole number >= 1, got {shown(size)}", source="size")
        if size > MAX_BATCH:
            raise OptionError(f"batch size {size:,} is more than {MAX_BATCH:,} robots", source="size",
                              hint="simulate a large study in batches (wheelsim.drift draws its runs 1000 at a time)")
        out: dict[str, np.ndarray] = {}
        for name in PARAMETERS:
            value = given.get(name, getattr(base, name))
            try:
                out[name] = np.broadcast_to(value, (int(size), n)).copy()
            except ValueError:
                raise OptionError(f"shape {np.shape(value)} does not broadcast to ({size}, {n}) "
                                  f"(B robots, one column per wheel)", source=name) from None
        return cls(robot, **out)

    @classmethod
    def stack(cls, robots: Sequence[Robot]) -> RobotBatch:
        """One batch of robots that share a layout (same wheel names, kinds and order)."""
        if isinstance(robots, Robot) or not isinstance(robots, Sequence) or not robots:
            raise OptionError("expected a non-empty list of robots", source="robots")
        first = robots[0]
        if not all(isinstance(r, Robot) for r in robots):
            raise OptionError("every member must be a Robot", source="robots")
        layout = _layout_key(first)
        for i, r in enumerate(robots[1:], start=1):
            if _layout_key(r) != layout:
                raise OptionError(f"robot {i} ({r.name!r}) does not share the layout of robot 0 ({first.name!r}): "
                                  "a batch needs the same wheel names, kinds, driven flags and order", source="robots")
        arrays = [r.arrays() for r in robots]
        return cls(first, **{name: np.stack([getattr(w, name) for w in arrays]) for name in PARAMETERS})

    @classmethod
    def repeat(cls, robot: Robot, size: int) -> RobotBatch:
        """``size`` copies of ``robot``."""
        return cls.of(robot, size)

    def __len__(self) -> int:
        return int(self.a.shape[0])

    @property
    def size(self) -> int:
        """B, the number of robots."""
        return len(self)

    @property
    def wheel_names(self) -> tuple[str, ...]:
        return self.robot.wheel_names

    def __getitem__(self, i: int) -> Robot:
        """Member i as a plain Robot (angles back in the robot file's unit)."""
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise OptionError(f"a batch member is chosen by a whole number, got {i!r}", source="index")
        if not -len(self) <= i < len(self):
            raise OptionError(f"member {i} of a batch of {len(self)}", source="index")
        deg = self.robot.angle_unit == "deg"

        def angle(x: float) -> float:
            return math.degrees(x) if deg else x

        wheels = []
        for j, w in enumerate(self.robot.wheels):
            data = w.model_dump()
            data.update(a=float(self.a[i, j]), theta=angle(float(self.theta[i, j])),
                        dx=float(self.dx[i, j]), dy=float(self.dy[i, j]))
            if w.phi is not None:
                data["phi"] = angle(float(self.phi[i, j]))
            wheels.append(data)
        try:
            return Robot.model_validate({**self.robot.model_dump(), "wheels": wheels})
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            raise OptionError(f"member {i} is not a valid robot: {first['msg']}", source="index") from None

    def arrays(self) -> WheelArrays:
        """The batch's wheels as arrays (B, n) (names, kinds and masks (n,) shared)."""
        return replace(self._layout(), a=self.a, theta=self.theta, dx=self.dx, dy=self.dy, phi=self.phi)


def _layout_key(robot: Robot) -> tuple[Any, ...]:
    return tuple((w.name, w.type, w.driven, w.d) for w in robot.wheels) + (robot.skid,)
