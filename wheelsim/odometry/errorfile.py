"""The error file (README, Odometry): how a real robot differs from its file, and how its
encoders read.

    seed: 1
    wheels:                         # per wheel name, or `all`
      all: {a: 0.0002, dy: 0.001}     # a number is a 1-sigma spread
      front_left: {a: {bias: 0.0005, sigma: 0.0002}}   # a mapping adds a systematic offset
    encoders: {ticks_per_rev: 4096, noise: 0.5}        # quantisation; noise in ticks, 1 sigma
    slip: {k: 1.0e-4}               # Siegwart's k: variance of a wheel's travel, m^2 per m

Lengths in m, angles (theta, phi) in the robot file's ``angle_unit``. A wheel named both under
``all`` and by name gets the named entry for the parameters it names and ``all`` for the
rest. ``all: {phi: ...}`` applies to roller wheels only (the others have no rollers).

Validated like robot files: one :class:`~wheelsim.errors.ErrorFileError` naming file, line
and field, unknown keys with a did-you-mean, wheel names checked against the robot.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator
from pydantic_core import PydanticCustomError

from ..errors import ErrorFileError
from ..model.robot import Robot, WheelKind
from ..model.robotfile import did_you_mean, translate
from ..model.textfile import file_path
from ..model.yamlfile import Path, field_name, line_of, parse_yaml, read_text

PARAMETERS = ("a", "theta", "dx", "dy", "phi")
"""The wheel parameters an error file perturbs, in the order of their arrays."""
ANGLES = ("theta", "phi")

_STRICT = ConfigDict(extra="forbid", frozen=True, strict=True)
Finite = Annotated[float, Field(allow_inf_nan=False, ge=-1e4, le=1e4)]
Sigma = Annotated[float, Field(allow_inf_nan=False, ge=0, le=1e4)]


MAX_TICKS = 1 << 31
"""Most encoder ticks per wheel revolution (a 32-bit counter's half range)."""
_HINTS = {
    "angle": "angles theta and phi are in the robot file's angle_unit",
    "k": "k is Siegwart's slip variance of a wheel's travel per metre travelled, m^2/m, e.g. 1.0e-4",
    "noise": "noise is in encoder ticks, 1 sigma, e.g. 0.5",
    "ticks_per_rev": f"encoder ticks per wheel revolution, a whole number from 1 to {MAX_TICKS}",
}


def _is_length(field_path: str | None) -> bool:
    parts = (field_path or "").split(".")
    return parts[0] == "wheels" and len(parts) >= 3 and parts[2] in ("a", "dx", "dy")


def _kind_of(field_path: str | None) -> str:
    """Which of :data:`_HINTS` explains the error-file field ``field_path`` (``''`` if none)."""
    parts = (field_path or "").split(".")
    if parts[0] == "wheels" and len(parts) >= 3 and parts[2] in ANGLES:
        return "angle"
    return parts[-1] if parts[0] in ("slip", "encoders") else ""


class Spread(BaseModel):
    """A systematic offset and a 1-sigma random spread, in the parameter's unit."""

    model_config = _STRICT

    bias: Finite = Field(0.0, description="systematic offset added to the file's value (m, or angle_unit)")
    sigma: Sigma = Field(0.0, description="1-sigma spread of a normal draw around file value + bias")


def _number_is_sigma(value: Any) -> Any:
    # `a: 0.0002` is shorthand for `a: {sigma: 0.0002}`
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {"sigma": value}
    return value


class WheelErrors(BaseModel):
    """Spreads of one wheel's parameters (or of every wheel's, under ``all``)."""

    model_config = _STRICT

    a: Spread | None = Field(None, description="radius, m")
    theta: Spread | None = Field(None, description="mounting angle, angle_unit")
    dx: Spread | None = Field(None, description="position along body x, m")
    dy: Spread | None = Field(None, description="position along body y, m")
    phi: Spread | None = Field(None, description="roller angle, angle_unit (roller wheels only)")

    @field_validator(*PARAMETERS, mode="before")
    @classmethod
    def _numbers(cls, value: Any) -> Any:
        return _number_is_sigma(value)


class Encoders(BaseModel):
    """The wheel encoders: ``ticks_per_rev`` quantises (none: ideal), ``noise`` in ticks, 1 sigma."""

    model_config = _STRICT

    ticks_per_rev: Annotated[int, Field(gt=0, le=MAX_TICKS)] | None = Field(
        None, description="encoder ticks per wheel revolution (none: the angle is read exactly)")
    noise: Sigma = Field(0.0, description="reading noise, ticks, 1 sigma (needs ticks_per_rev)")

    @model_validator(mode="after")
    def _noise_needs_ticks(self) -> Encoders:
        if self.noise > 0 and self.ticks_per_rev is None:
            raise PydanticCustomError("encoder_noise", "noise is in ticks: give ticks_per_rev too",
                                      {"path": ("encoders", "noise")})
        return self


class Slip(BaseModel):
    """Wheel slip: each wheel's travel over a step has variance k |travel| (Siegwart eq. 5.7)."""

    model_config = _STRICT

    k: Sigma = Field(0.0, description="Siegwart's k: variance of a wheel's travel per metre travelled, m^2/m")


class ErrorModel(BaseModel):
    """An error file, validated (wheel names are checked against a robot by :meth:`resolve`)."""

    model_config = _STRICT

    seed: Annotated[int, Field(ge=0, lt=1 << 63)] = Field(0, description="seed of the random draws")
    wheels: dict[str, WheelErrors] = Field(default_factory=dict,
                                           description="spreads per wheel name, or 'all' for every wheel")
    encoders: Encoders = Field(default_factory=Encoders, description="encoder resolution and noise")
    slip: Slip = Field(default_factory=Slip, description="wheel slip variance per metre")

    _source: str = PrivateAttr("<errors>")
    _lines: dict[Path, int] = PrivateAttr(default_factory=dict)

    def resolve(self, robot: Robot) -> Tolerances:
        """Bias and sigma of every wheel parameter of ``robot``, SI units and radians.

        Raises ErrorFileError for a wheel name the robot does not have (with the nearest
        name), or a roller angle given for a wheel without rollers.
        """
        names = robot.wheel_names
        unit = math.pi / 180 if robot.angle_unit == "deg" else 1.0
        bias = np.zeros((len(PARAMETERS), len(names)))
        sigma = np.zeros_like(bias)
        for key in self.wheels:
            if key != "all" and key not in names:
                close = did_you_mean(key, set(names))
                raise self._error(f"robot {robot.name!r} has no wheel {key!r}", ("wheels", key),
                                  f"did you mean {close[0]!r}?" if close else "its wheels: " + ", ".join(names) + ", or all")
        rollers = [w.type == WheelKind.ROLLER for w in robot.wheels]
        origin: dict[tuple[int, int], tuple[str, int | None]] = {}
        for key in ("all",) + names:
            entry = self.wheels.get(key)
            if entry is None:
                continue
            for p, param in enumerate(PARAMETERS):
                spread = getattr(entry, param)
                if spread is None:
                    continue
                scale = unit if param in ANGLES else 1.0
                for i, name in enumerate(names):
                    if key not in ("all", name):
                        continue
                    if param == "phi" and not rollers[i]:
                        if key == "all":
                            continue  # `all` reaches the roller wheels only
                        raise self._error(f"wheel {name!r} is a {robot.wheels[i].type} wheel and has no rollers",
                                          ("wheels", key, "phi"), "remove phi; it applies to roller wheels")
                    bias[p, i] = spread.bias * scale
                    sigma[p, i] = spread.sigma * scale
                    path = ("wheels", key, param)
                    origin[p, i] = (field_name(path), line_of(self._lines, path))
        return Tolerances(names, bias, sigma, self.encoders.ticks_per_rev, self.encoders.noise, self.slip.k,
                          self._source, origin)

    def _error(self, message: str, path: Path, hint: str | None = None) -> ErrorFileError:
        return ErrorFileError(message, source=self._source, field=field_name(path), line=line_of(self._lines, path),
                              hint=hint)


@dataclass(frozen=True)
class Tolerances:
    """An error model resolved against one robot.

    Attributes:
        wheels: the robot's wheel names (all wheels, file order).
        bias, sigma: (5, n) offsets and 1-sigma spreads of a, theta, dx, dy, phi (m, rad).
        ticks_per_rev: encoder ticks per revolution, or None for exact readings.
        noise: encoder noise, ticks, 1 sigma.
        k: slip variance of a wheel's travel per metre travelled, m.
        source: the error file, for messages.
        origin: (parameter index, wheel index) -> (field, line) in the error file that set it.
    """

    wheels: tuple[str, ...]
    bias: np.ndarray
    sigma: np.ndarray
    ticks_per_rev: int | None
    noise: float
    k: float
    source: str = "<errors>"
    origin: dict[tuple[int, int], tuple[str, int | None]] = field(default_factory=dict)

    def error(self, message: str, param: int, wheel: int, hint: str | None = None) -> ErrorFileError:
        """An ErrorFileError at the error file's entry that set parameter ``param`` of wheel ``wheel``."""
        where, line = self.origin.get((param, wheel), (f"wheels.{self.wheels[wheel]}.{PARAMETERS[param]}", None))
        return ErrorFileError(message, source=self.source, field=where, line=line, hint=hint)

    @property
    def tick(self) -> float:
        """One encoder tick, rad (0 for exact readings)."""
        return 0.0 if self.ticks_per_rev is None else 2 * math.pi / self.ticks_per_rev


def _known_at(path: Path) -> set[str]:
    """Keys allowed in the mapping that holds ``path`` (for did-you-mean)."""
    if path[:1] == ("wheels",):
        return set(WheelErrors.model_fields) if len(path) == 3 else set(Spread.model_fields)
    if path[:1] == ("encoders",):
        return set(Encoders.model_fields)
    if path[:1] == ("slip",):
        return set(Slip.model_fields)
    return set(ErrorModel.model_fields)


def load_errors(path: str | os.PathLike[str]) -> ErrorModel:
    """Read and validate an error file. Raises :class:`ErrorFileError` naming file, field, line."""
    source = file_path(path, ErrorFileError, "error file", "errors")
    return parse_errors(read_text(source, ErrorFileError, "error file"), source)


def parse_errors(text: str, source: str = "<errors>") -> ErrorModel:
    """Validate error-file YAML text; ``source`` names it in messages."""
    data, lines = parse_yaml(text, source, ErrorFileError)
    if not isinstance(data, dict):
        raise ErrorFileError("the top level must be a mapping (seed:, wheels:, encoders:, slip:)", source=source, line=1)
    wheels = data.get("wheels")
    if isinstance(wheels, dict) and any(not isinstance(k, str) for k in wheels):
        bad = next(k for k in wheels if not isinstance(k, str))
        raise ErrorFileError(f"wheel key {bad!r} is not a wheel name", source=source, field="wheels",
                             line=line_of(lines, ("wheels",)), hint="name a wheel of the robot, or all")
    try:
        model = ErrorModel.model_validate(data)
    except ValidationError as exc:
        err = translate(exc, data, lines, source, ErrorFileError, _known_at)
        if err.field and err.field.split(".")[-1] in PARAMETERS and "mapping" in err.message:
            err.hint = "give a number (1-sigma spread) or {bias: ..., sigma: ...}"
        elif err.field and err.field.endswith(".sigma") and "at least" in err.message:
            err.hint = "a number is a 1-sigma spread (>= 0); a signed offset is {bias: ...}"
        elif err.hint and err.hint.startswith("lengths are in metres") and not _is_length(err.field):
            err.hint = _HINTS.get(_kind_of(err.field))  # the robot file's hint, about lengths, does not apply
        ticks = data.get("encoders", {}).get("ticks_per_rev") if isinstance(data.get("encoders"), dict) else None
        if (err.field == "encoders.ticks_per_rev" and isinstance(ticks, float) and math.isfinite(ticks)
                and ticks.is_integer() and ticks > MAX_TICKS):
            err.message = f"{ticks:g} ticks per revolution is too large: at most {MAX_TICKS}"
            err.hint = _HINTS["ticks_per_rev"]
        raise err from None
    model._source, model._lines = source, lines
    return model
