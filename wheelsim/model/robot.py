"""The validated robot: pydantic models of a robot file.

A :class:`Robot` is frozen and refuses unknown keys, so once it exists it is right: every
number finite, every radius positive, every roller angle inside (-90, 90) degrees, every
wheel name a plain word that is unique. Angles are kept in the file's unit
(``angle_unit``); :meth:`Robot.arrays` hands kinematics plain numpy arrays in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

NAME_PATTERN = r"^[A-Za-z0-9_-]{1,64}$"
"""Robot and wheel names become CSV columns and file names: letters, digits, - and _."""

MAX_SIZE = 1e4
"""Largest position, radius or size, m (10 km). Bounds keep M's entries far from overflow."""
MIN_SIZE = 1e-6
"""Smallest radius or size, m (a micrometre); 1/a must stay finite (a = 1e-320 is not)."""


def _not_tiny(value: float) -> float:
    if value < MIN_SIZE:
        raise PydanticCustomError("too_small", "must be at least {min} m (a micrometre), got {value}",
                                  {"min": MIN_SIZE, "value": value})
    return value


class WheelKind(str, Enum):
    """What a wheel's contact does (docs/design.md, The model; Siegwart & Nourbakhsh sec. 3.2.3).

    A ``str`` enum, so it reads and prints as the word in the robot file.
    """

    ROLLER = "roller"
    """The seed's wheel: rolls along x_c, its rollers at phi let it slide (phi = 0: omni)."""
    FIXED = "fixed"
    """A standard wheel: rolls along x_c and cannot slide across it."""
    STEERED = "steered"
    """A fixed wheel whose angle theta is set by steering (swerve module, car front wheel)."""
    CASTOR = "castor"
    """Passive, its contact trailing its swivel axis by d; no constraint on the body."""

    def __str__(self) -> str:
        return self.value

    @property
    def slides(self) -> bool:
        """True when the wheel has a sliding constraint (its ydot_c must be 0)."""
        return self in (WheelKind.FIXED, WheelKind.STEERED)

    @property
    def can_drive(self) -> bool:
        """False for castors, which never have a motor."""
        return self is not WheelKind.CASTOR


Finite = Annotated[float, Field(allow_inf_nan=False)]
Length = Annotated[float, Field(ge=-MAX_SIZE, le=MAX_SIZE, allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, le=MAX_SIZE, allow_inf_nan=False), AfterValidator(_not_tiny)]
Name = Annotated[str, Field(pattern=NAME_PATTERN)]
MAX_RATE = 1e6
"""Largest speed, acceleration or steering rate a limit may give (per second, or per second squared)."""
Rate = Annotated[float, Field(gt=0, le=MAX_RATE, allow_inf_nan=False)]

_STRICT = ConfigDict(extra="forbid", frozen=True, strict=True)


class Wheel(BaseModel):
    """One wheel, in the body frame B (x forward, y left), SI units, angles in the file's unit.

    Fields:
        name: unique plain word; it names the wheel's CSV columns.
        type: ``roller`` (the seed's model; ``phi`` = 0 is an omni wheel), ``fixed``
            (a standard wheel that cannot slide sideways), ``steered`` (a fixed wheel whose
            ``theta`` is a steering angle) or ``castor`` (passive, offset ``d``, swivels).
        driven: False for a wheel that rolls freely (no motor; no rolling equation).
            A castor is never driven.
        a: radius, m.
        theta: mounting angle of the wheel's drive axis x_c from body x, CCW positive.
        dx, dy: centre of the wheel (contact point; for a castor, its swivel axis) in B, m.
        phi: roller angle (roller wheels only), strictly between -90 and 90 degrees.
        d: castor offset from swivel axis to contact point, m (castors only).
        width: drawn width of the wheel, m (drawing only; default 0.4 a).
        max_speed: the motor's largest wheel speed either way, rad/s (driven wheels only).
        max_accel: the largest change of wheel speed, rad/s^2 (driven wheels only).
        max_steer: the largest steering angle either side of ``theta``, in the file's angle
            unit, above 0 and at most 180 degrees (steered wheels only; a car's sets its
            minimum turning radius).
        max_steer_rate: how fast a steered wheel turns, angle unit per second (steered wheels only).
    """

    model_config = _STRICT

    name: Name = Field(description="unique wheel name (letters, digits, - and _); names CSV columns")
    type: WheelKind = Field(WheelKind.ROLLER, strict=False,
                            description="roller (the seed's model), fixed, steered or castor")
    driven: bool = Field(True, description="false for a wheel without a motor (no rolling equation); castors never are")
    a: Positive = Field(description="wheel radius, m")
    theta: Finite = Field(0.0, description="drive-axis angle from body x, CCW positive, in angle_unit "
                                           "(a steered wheel's angle at rest)")
    dx: Length = Field(description="wheel centre (a castor's swivel axis), body x forward, m")
    dy: Length = Field(description="wheel centre (a castor's swivel axis), body y left, m")
    phi: Finite | None = Field(default=None, validate_default=True,
                               description="roller angle (roller wheels only), in angle_unit, strictly between "
                                           "-90 and 90 degrees; 0 is an omni wheel")
    d: Annotated[float, Field(ge=0, le=MAX_SIZE, allow_inf_nan=False)] | None = Field(
        default=None, validate_default=True, description="castor offset from swivel axis to contact point, m")
    width: Positive | None = Field(None, description="drawn wheel width, m (default 0.4 a)")
    max_speed: Rate | None = Field(None, description="motor limit: largest wheel speed either way, rad/s "
                                                     "(driven wheels only)")
    max_accel: Rate | None = Field(None, description="motor limit: largest wheel acceleration, rad/s^2 "
                                                     "(driven wheels only)")
    max_steer: Rate | None = Field(None, description="largest steering angle either side of theta, in angle_unit, "
                                                     "above 0 and at most 180 degrees (steered wheels only)")
    max_steer_rate: Rate | None = Field(None, description="largest steering rate, angle_unit per second "
                                                          "(steered wheels only)")

    @model_validator(mode="before")
    @classmethod
    def _castors_undriven(cls, data: Any) -> Any:
        # A castor has no motor: undriven by construction, so no consumer has to exclude it.
        if isinstance(data, dict) and data.get("type") in (WheelKind.CASTOR, "castor") and "driven" not in data:
            return {**data, "driven": False}
        return data

    @field_validator("phi")
    @classmethod
    def _phi_for_rollers_only(cls, value: float | None, info: ValidationInfo) -> float | None:
        kind = info.data.get("type", WheelKind.ROLLER)
        if kind is WheelKind.ROLLER:
            return 0.0 if value is None else value
        if value is not None:
            raise PydanticCustomError("wheel_type", f"a {kind} wheel has no rollers; remove phi")
        return None

    @field_validator("driven")
    @classmethod
    def _castors_are_passive(cls, value: bool, info: ValidationInfo) -> bool:
        if value and info.data.get("type") is WheelKind.CASTOR:
            raise PydanticCustomError("wheel_type", "a castor has no motor; remove 'driven: true'")
        return value

    @field_validator("d")
    @classmethod
    def _offset_for_castors_only(cls, value: float | None, info: ValidationInfo) -> float | None:
        kind = info.data.get("type", WheelKind.ROLLER)
        if kind is WheelKind.CASTOR:
            if value is None:
                raise PydanticCustomError("missing", "a castor needs its offset d (m, swivel axis to contact)")
            return value
        if value is not None:
            raise PydanticCustomError("wheel_type", f"only castors have an offset d; a {kind} wheel does not")
        return None


    @field_validator("max_speed", "max_accel")
    @classmethod
    def _motor_limits_for_driven_wheels(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is None:
            return None
        kind = info.data.get("type", WheelKind.ROLLER)
        if kind == WheelKind.CASTOR:
            raise PydanticCustomError("wheel_type", f"a castor has no motor, so no {info.field_name}; remove it")
        if not info.data.get("driven", True):
            raise PydanticCustomError("wheel_type", f"an undriven wheel (driven: false) has no motor, so no "
                                                    f"{info.field_name}; remove it or make the wheel driven")
        return value

    @field_validator("max_steer", "max_steer_rate")
    @classmethod
    def _steering_limits_for_steered_wheels(cls, value: float | None, info: ValidationInfo) -> float | None:
        kind = info.data.get("type", WheelKind.ROLLER)
        if value is not None and kind != WheelKind.STEERED:
            raise PydanticCustomError("wheel_type", f"only steered wheels have {info.field_name}; a {kind} wheel "
                                                    "does not steer")
        return value


class Body(BaseModel):
    """The drawn footprint: a length x width rectangle centred at (dx, dy) in B, m.

    The centre defaults to the body origin; a car whose origin is its rear axle says
    ``dx: 0.15`` to centre the body between its axles.
    """

    model_config = _STRICT

    length: Positive = Field(description="drawn body length along x, m")
    width: Positive = Field(description="drawn body width along y, m")
    dx: Length = Field(0.0, description="body centre, body x, m")
    dy: Length = Field(0.0, description="body centre, body y, m")


class Skid(BaseModel):
    """A measured skid-steer model, used for the twist instead of least squares.

    Either ``track_factor`` (ros2_controllers' wheel_separation_multiplier: the effective
    track is this times the wheels' track) or the tracks' instantaneous centres of rotation
    (Mandow et al. 2007): ``y_left`` > ``y_right`` (m, body y of the left and right ICRs)
    and ``x_icr`` (m, the ICRs' body x). The robot then moves as a differential drive of
    those tracks: u = (v_R y_l - v_L y_r) / (y_l - y_r), r = (v_R - v_L) / (y_l - y_r),
    v = -x_icr r, with v_L, v_R the mean rim speeds a omega of the left and right driven wheels.
    """

    model_config = _STRICT

    track_factor: Positive | None = Field(None, description="effective track / wheel track "
                                                            "(ros2_controllers' wheel_separation_multiplier)")
    y_left: Length | None = Field(None, description="body y of the left track's ICR, m")
    y_right: Length | None = Field(None, description="body y of the right track's ICR, m")
    x_icr: Length = Field(0.0, description="body x of the tracks' ICRs, m")

    @model_validator(mode="after")
    def _one_model(self) -> Skid:
        icr = self.y_left is not None or self.y_right is not None
        if (self.track_factor is None) == (not icr):
            raise PydanticCustomError("skid_model", "give either track_factor, or y_left and y_right (and x_icr)")
        if icr and (self.y_left is None or self.y_right is None or self.y_left <= self.y_right):
            raise PydanticCustomError("skid_model", "y_left and y_right are both needed, with y_left > y_right")
        if icr and self.y_left is not None and self.y_right is not None and self.y_left - self.y_right < MIN_SIZE:
            # r = (v_R - v_L) / (y_l - y_r): a span of 1e-300 m makes r 1e300 times the speeds
            raise PydanticCustomError("skid_model", "y_left - y_right is {span} m; the ICRs must be at least {min} m "
                                      "(a micrometre) apart", {"span": self.y_left - self.y_right, "min": MIN_SIZE,
                                                               "path": ("skid", "y_left")})

        if self.track_factor is not None and self.x_icr != 0.0:
            raise PydanticCustomError("skid_model", "x_icr goes with y_left and y_right, not track_factor")
        return self


class Robot(BaseModel):
    """A robot file, validated. Wheel order is matrix row order and ``--omega`` order."""

    model_config = _STRICT

    name: Name = Field(description="robot name (letters, digits, - and _); names output files")
    description: str = Field("", description="free text")
    angle_unit: Literal["deg", "rad"] = Field("deg", description="unit of theta and phi")
    body: Body | None = Field(None, description="drawn footprint; default: fitted around the wheels")
    skid: Skid | None = Field(None, description="measured skid-steer model, used instead of least squares")
    wheels: Annotated[list[Wheel], Field(min_length=1, max_length=64)] = Field(
        description="the wheels; their order is the order of matrix rows, --omega values and CSV columns")

    @field_validator("wheels", mode="before")
    @classmethod
    def _wheels_is_a_list(cls, value: Any) -> Any:
        if isinstance(value, tuple):
            return list(value)
        return value

    @model_validator(mode="after")
    def _check_wheels(self) -> Robot:
        seen: dict[str, int] = {}
        limit = 90.0 if self.angle_unit == "deg" else math.pi / 2
        for i, wheel in enumerate(self.wheels):
            if wheel.name in seen:
                raise PydanticCustomError(
                    "duplicate_name", "wheel name '{name}' is used twice (also by wheels[{first}]); names must be unique",
                    {"path": ("wheels", i, "name"), "name": wheel.name, "first": seen[wheel.name]})
            seen[wheel.name] = i
            if wheel.phi is not None and abs(wheel.phi) >= limit:
                raise PydanticCustomError(
                    "phi_range", "roller angle {phi} {unit} is not strictly between -{limit} and {limit}: "
                    "at 90 degrees the rollers are parallel to the drive direction and the wheel cannot push",
                    {"path": ("wheels", i, "phi"), "phi": wheel.phi, "unit": self.angle_unit,
                     "limit": "90" if self.angle_unit == "deg" else "pi/2"})
            half_turn = 180.0 if self.angle_unit == "deg" else math.pi
            if wheel.max_steer is not None and wheel.max_steer > half_turn:
                raise PydanticCustomError(
                    "steer_range", "max_steer {value} {unit} is more than half a turn ({limit} {unit}); "
                    "a wheel that may steer past that is unlimited: remove max_steer",
                    {"path": ("wheels", i, "max_steer"), "value": wheel.max_steer, "unit": self.angle_unit,
                     "limit": "180" if self.angle_unit == "deg" else "pi"})
        steered = {w.name for w in self.wheels if w.type == WheelKind.STEERED}
        for i, wheel in enumerate(self.wheels):
            # a schedule CSV has a column per wheel and steer_<name> per steered wheel
            if wheel.name.startswith("steer_") and wheel.name[len("steer_"):] in steered:
                raise PydanticCustomError(
                    "name_clash", "wheel name '{name}' is also the schedule column for the angle of steered wheel "
                    "'{other}'; rename one of them",
                    {"path": ("wheels", i, "name"), "name": wheel.name, "other": wheel.name[len("steer_"):]})
        driven_dy = [w.dy for w in self.wheels if w.driven]
        if self.skid is not None and not (any(y > 0 for y in driven_dy) and any(y < 0 for y in driven_dy)):
            raise PydanticCustomError("skid_sides", "a skid model needs driven wheels on both sides (dy > 0 and dy < 0)",
                                      {"path": ("skid",)})
        return self

    @property
    def wheel_names(self) -> tuple[str, ...]:
        return tuple(w.name for w in self.wheels)

    def arrays(self) -> WheelArrays:
        """The wheels as plain numpy arrays (n,) in SI units and radians, for kinematics."""
        rad = np.deg2rad if self.angle_unit == "deg" else np.asarray
        ws = self.wheels
        return WheelArrays(
            names=self.wheel_names,
            kind=tuple(w.type for w in ws),
            a=np.array([w.a for w in ws], dtype=float),
            theta=np.asarray(rad(np.array([w.theta for w in ws], dtype=float)), dtype=float),
            dx=np.array([w.dx for w in ws], dtype=float),
            dy=np.array([w.dy for w in ws], dtype=float),
            phi=np.asarray(rad(np.array([w.phi or 0.0 for w in ws], dtype=float)), dtype=float),
            offset=np.array([w.d or 0.0 for w in ws], dtype=float),
            driven=np.array([w.driven for w in ws], dtype=bool),
        )


@dataclass(frozen=True)
class WheelArrays:
    """A robot's wheels as arrays, SI units, angles in radians (body frame B).

    ``a``, ``theta``, ``dx``, ``dy``, ``phi`` and ``offset`` are (n,) for one robot or
    (B, n) for a batch of B robots of one layout. The names, kinds and masks (n,) are
    shared by every member, computed once here.
    """

    names: tuple[str, ...]
    kind: tuple[WheelKind, ...]
    a: np.ndarray
    theta: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    phi: np.ndarray
    offset: np.ndarray
    driven: np.ndarray
    """(n,) bool: the wheel has a motor (a rolling row in M). Castors never do."""

    def mask(self, *kinds: WheelKind) -> np.ndarray:
        """(n,) bool: the wheels of any of these kinds."""
        return np.array([k in kinds for k in self.kind], dtype=bool)

    @property
    def sliding(self) -> np.ndarray:
        """(n,) bool: wheels with a sliding constraint (fixed and steered): the rows of S."""
        return np.array([k.slides for k in self.kind], dtype=bool)

    @property
    def steered(self) -> np.ndarray:
        """(n,) bool: steered wheels, whose theta is a steering angle."""
        return self.mask(WheelKind.STEERED)

    @property
    def castor(self) -> np.ndarray:
        """(n,) bool: castors."""
        return self.mask(WheelKind.CASTOR)

    @property
    def roller(self) -> np.ndarray:
        """(n,) bool: roller wheels (their phi counts)."""
        return self.mask(WheelKind.ROLLER)
