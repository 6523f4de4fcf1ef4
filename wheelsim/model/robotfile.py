"""Robot file (YAML text) -> validated :class:`Robot`, with a line number for every error."""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable
from typing import Any

from pydantic import ValidationError

from ..errors import RobotFileError, WheelsimError, shown
from .robot import MAX_RATE, MAX_SIZE, Body, Robot, Skid, Wheel
from .textfile import file_path
from .yamlfile import Path, field_name, line_of, parse_yaml, read_text

_FIELDS: dict[str, set[str]] = {
    "robot": set(Robot.model_fields),
    "wheel": set(Wheel.model_fields),
    "body": set(Body.model_fields),
    "skid": set(Skid.model_fields),
}


def load_robot(path: str | os.PathLike[str]) -> Robot:
    """Read and validate a robot file. Raises :class:`RobotFileError` naming file, field, line."""
    source = file_path(path, RobotFileError, "robot file")
    return parse_robot(read_text(source, RobotFileError, "robot file"), source)


def parse_robot(text: str, source: str = "<robot>") -> Robot:
    """Validate robot-file YAML text; ``source`` names it in error messages."""
    if not isinstance(text, str):
        raise RobotFileError(f"expected the text of a robot file (a str), got {type(text).__name__} {shown(text)}",
                             source="text", hint="decode bytes first; load_robot(path) reads a file")
    first = text.lstrip().split("\n", 1)[0].replace(" ", "")
    if first.startswith("t,") or source.lower().endswith(".csv"):
        raise RobotFileError("this looks like a CSV (a run's trajectory or a schedule), not a robot file",
                             source=source, line=1, hint="a robot file is YAML with name: and wheels:")
    data, lines = parse_yaml(text, source, RobotFileError)
    if _looks_like_schedule(data):
        raise RobotFileError("this looks like a schedule (segments with durations), not a robot file", source=source,
                             line=1, hint="give it with --schedule, and a robot file (name:, wheels:) as the robot")
    if not isinstance(data, dict):
        raise RobotFileError(f"the top level must be a mapping (name:, wheels:), not {_kind(data)}",
                             source=source, line=1)
    try:
        return Robot.model_validate(data)
    except ValidationError as exc:
        raise _translate(exc, data, lines, source) from None


def _translate(exc: ValidationError, data: Any, lines: dict[Path, int], source: str) -> WheelsimError:
    """The first pydantic error as one RobotFileError with field path, line and a hint."""
    return translate(exc, data, lines, source)


def _bound_hint(bound: float) -> str | None:
    """What a value beyond one of the robot file's bounds may have meant: the length bound
    (+-MAX_SIZE) and the rate bound (MAX_RATE) each have their own units."""
    if abs(bound) == MAX_SIZE:
        return "lengths are in metres; wheelsim models robots up to 10 km across"
    if bound == MAX_RATE:
        return "speeds are rad/s, accelerations rad/s^2, steering rates angle_unit per second"
    return None


def translate(exc: ValidationError, data: Any, lines: dict[Path, int], source: str,
              error: type[WheelsimError] = RobotFileError,
              known_at: Callable[[Path], set[str]] | None = None) -> WheelsimError:
    """The first pydantic error of any YAML file's model as one ``error`` (field path, line, hint).

    ``known_at(path)`` gives the keys allowed in the mapping that holds ``path``, for the
    did-you-mean of an unknown key; by default the robot file's models.
    """
    errors = exc.errors(include_url=False)
    # A misspelt key also makes the right one missing: report the misspelling, it is the cause.
    err = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    path: Path = tuple(err.get("ctx", {}).get("path", err["loc"]))
    kind, value, hint = err["type"], err.get("input"), None
    message = err["msg"]
    if kind == "extra_forbidden":
        known = _FIELDS[_model_at(path)] if known_at is None else known_at(path)
        key, model = str(path[-1]), _model_at(path) if known_at is None else ""
        close = did_you_mean(key, known)
        message = f"unknown key {key!r}"
        hint = f"did you mean {close[0]!r}?" if close else "known keys: " + ", ".join(sorted(known))
        if model == "wheel" and key in _FIELDS["robot"] - known:
            hint = f"{key!r} is a robot key: move it to the top level of the file"
        elif model == "robot" and key in _FIELDS["wheel"] - known:
            hint = f"{key!r} is a wheel key: put it inside a wheel, under wheels:"
    elif kind == "missing":
        if message == "Field required":
            message = f"required key {path[-1]!r} is missing"
        hint = _MISSING_HINTS.get(str(path[-1])) if known_at is None else None
    elif kind == "string_pattern_mismatch":
        message = f"{_show(value)} is not a plain name"
        hint = "use letters, digits, '-' and '_' only (1 to 64); names become file names and CSV columns"
    elif kind in ("finite_number",):
        message = f"{value!r} is not a finite number"
    elif kind in ("float_type", "int_type", "bool_type", "string_type", "list_type", "model_type", "dict_type"):
        wanted = {"float_type": "a number", "int_type": "a whole number", "bool_type": "true or false",
                  "string_type": "a string", "list_type": "a list", "model_type": "a mapping",
                  "dict_type": "a mapping"}[kind]
        message = f"expected {wanted}, got {_kind(value)}" + ("" if value is None else f" {_show(value)}")
        if kind == "float_type" and isinstance(value, int) and not isinstance(value, bool):
            message = f"number {_show(value)} is too large"
        if kind == "float_type" and isinstance(value, str):
            hint = "write the number without quotes or units (SI: m, rad/s; angles per angle_unit)"
    elif kind == "greater_than":
        message = f"must be greater than {err['ctx']['gt']}, got {_show(value)}"
    elif kind == "greater_than_equal":
        message = f"must be at least {err['ctx']['ge']}, got {_show(value)}"
        hint = _bound_hint(err["ctx"]["ge"])
    elif kind == "string_unicode":
        message = "the text is not valid Unicode (it holds a lone surrogate, e.g. \\ud800)"
        hint = "write the character itself, or a pair of surrogates for one beyond U+FFFF"
    elif kind == "less_than":
        message = f"must be less than {err['ctx']['lt']}, got {_show(value)}"
    elif kind == "less_than_equal":
        message = f"must be at most {err['ctx']['le']}, got {_show(value)}"
        hint = _bound_hint(err["ctx"]["le"])
    elif kind == "enum":
        message = f"{_show(value)} is not one of {err['ctx']['expected']}"
    elif kind == "literal_error":
        message = f"{_show(value)} is not one of {err['ctx']['expected']}"
    elif kind == "too_short" and path == ("wheels",):
        message = "a robot needs at least one wheel"
    elif kind == "too_long":
        message = f"at most {err['ctx']['max_length']} items, got {err['ctx']['actual_length']}"
    if path[:1] == ("wheels",) and len(path) >= 2 and isinstance(path[1], int):
        wheels = data.get("wheels")
        if isinstance(wheels, list) and path[1] < len(wheels) and isinstance(wheels[path[1]], dict):
            name = wheels[path[1]].get("name")
            if isinstance(name, str) and path[2:] != ("name",):
                message = f"(wheel {name!r}) {message}"
    return error(message, source=source, field=field_name(path) or None, line=line_of(lines, path), hint=hint)


_SYNONYMS = {"radius": "a", "r": "a", "x": "dx", "y": "dy", "angle": "theta", "roller": "phi",
             "roller_angle": "phi", "kind": "type", "unit": "angle_unit", "units": "angle_unit",
             "wheel": "wheels", "offset": "d"}

_MISSING_HINTS = {
    "name": "give the robot (or wheel) a name of letters, digits, - and _",
    "wheels": "list the wheels: wheels: [{name: left, a: 0.1, dx: 0, dy: 0.2}, ...]",
    "a": "the wheel radius in metres",
    "dx": "the wheel's x position in the body frame, metres (forward positive)",
    "dy": "the wheel's y position in the body frame, metres (left positive)",
}


def did_you_mean(key: str, known: set[str]) -> list[str]:
    """The known key a mistyped ``key`` most likely meant: a synonym ('radius' -> 'a'), a
    near spelling of a key or of a synonym ('rdius' -> 'a'), else nothing."""
    synonyms = {word: target for word, target in _SYNONYMS.items() if target in known}
    candidates = sorted(known | set(synonyms))
    for word in [key, key.lower()] + difflib.get_close_matches(key.lower(), candidates, n=1, cutoff=0.6):
        if word in synonyms:
            return [synonyms[word]]
        if word in known:
            return [word]
    return []


def _model_at(path: Path) -> str:
    if path[:1] == ("wheels",) and len(path) == 3:
        return "wheel"
    if path[:1] in (("body",), ("skid",)) and len(path) == 2:
        return str(path[0])
    return "robot"


def _looks_like_schedule(data: Any) -> bool:
    """A schedule document: ``segments:`` without ``wheels:``, or a list of mappings with ``duration``."""
    if isinstance(data, dict):
        return "segments" in data and "wheels" not in data
    return isinstance(data, list) and bool(data) and all(isinstance(x, dict) and "duration" in x for x in data)


def _kind(value: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean", int: "a number",
            float: "a number", type(None): "nothing (null)"}.get(type(value), type(value).__name__)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def robot_text(robot: Robot, comment: str = "") -> str:
    """A robot file (YAML text) that loads back to ``robot``: every number written to round-trip,
    one wheel per line, ``comment`` lines first (each prefixed with ``# ``)."""
    import yaml

    data = robot.model_dump(mode="json", exclude_none=True)
    wheels = data.pop("wheels")
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=1000)
    rows = "".join("  - " + yaml.safe_dump(w, sort_keys=False, default_flow_style=True, width=1000).strip() + "\n"
                   for w in wheels)
    return head + body + "wheels:\n" + rows
