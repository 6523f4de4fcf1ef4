"""Helpers shared by the commands: option parsing, printing, warnings."""

from __future__ import annotations

import json
import math
import re
import sys
import unicodedata
from typing import Any

import numpy as np

from ..errors import OptionError, WheelsimError
from ..model import textfile

QUIET = [False]
"""--quiet: no ``wrote:`` lines, notes or progress (results, warnings and errors still print)."""


def parse_floats(text: str, option: str, count: int | None = None, what: str = "values") -> np.ndarray:
    """``"1.5,-1.5"`` -> array; refuses non-numbers, non-finite values and a wrong count."""
    parts = [p.strip() for p in text.replace(";", ",").split(",")]
    values = []
    for i, part in enumerate(parts):
        try:
            value = textfile.number(part)
        except ValueError:
            raise OptionError(f"value {i + 1} ({part!r}) is not a number", source=option,
                              hint=f"give {what} separated by commas, without spaces or units") from None
        if not math.isfinite(value):
            raise OptionError(f"value {i + 1} ({part!r}) is not finite", source=option)
        values.append(value)
    if count is not None and len(values) != count:
        raise OptionError(f"expected {count} {what}, got {len(values)}", source=option)
    return np.array(values, dtype=float)


def printable(text: str) -> str:
    """``text`` safe for a terminal: control and format characters (ESC, BEL, newlines,
    U+202E right-to-left override, zero-width marks) written as escapes like ``\\x1b``."""
    return "".join(ch if ch == " " or unicodedata.category(ch)[0] not in "CZ"
                   else ch.encode("unicode_escape").decode("ascii") for ch in text)


def echo(text: str = "") -> None:
    """Print to stdout: results only, so output can be piped."""
    print(text)


def wrote(paths: Any, replaced: Any = (), to_stderr: bool = False) -> None:
    """One ``wrote: PATH`` line per file a command put in place, the same from every command.

    A file that was there before says so (``replaced the previous file``), so a run never
    overwrites another's output silently. ``to_stderr`` keeps stdout pure for ``--json``.
    Nothing with --quiet.
    """
    if QUIET[0]:
        return
    old = {str(p) for p in replaced}
    for path in paths:
        text = f"wrote: {path}" + (" (replaced the previous file)" if str(path) in old else "")
        print(text, file=sys.stderr if to_stderr else sys.stdout)


def note(text: str) -> None:
    """An informational line on stderr (``wheelsim: note: ...``); nothing with --quiet."""
    if not QUIET[0]:
        print(f"wheelsim: note: {text}", file=sys.stderr)


def warn(text: str) -> None:
    """One warning line on stderr."""
    print(f"wheelsim: warning: {text}", file=sys.stderr)


def echo_json(data: Any) -> None:
    """Print JSON for scripts: keys in a fixed order, infinities as null."""
    print(json.dumps(_plain(data), indent=2, allow_nan=False))


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        x = float(x)
        return x if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


FLAGS = {
    "omega": "--omega", "twist": "--twist", "schedule": "--schedule", "steer": "--steer",
    "duration": "--duration", "dt": "--dt", "initial": "--initial", "integrator": "--integrator",
    "method": "--integrator", "interp": "--interp", "fps": "--fps", "max_frames": "--max-frames",
    "runs": "--runs", "workers": "--workers", "scheduler": "--scheduler", "side": "--side", "speed": "--speed",
    "turn_rate": "--turn-rate", "fit": "--fit", "seed": "--seed", "ticks_per_rev": "--ticks-per-rev", "counter_bits": "--counter-bits",
}
"""The library's parameter names and the command-line flags that set them."""
_ASSIGNMENT = re.compile(r"\b(" + "|".join(FLAGS) + r")=(\S+?)(?=[\s,;)]|$)")


def in_cli_words(exc: WheelsimError) -> WheelsimError:
    """The error as the command line says it: ``dt`` becomes ``--dt``, ``dt=0.05`` ``--dt 0.05``.

    The library names its own parameters; only here, where flags exist, are they translated.
    """
    if exc.source in FLAGS:
        exc.source = FLAGS[exc.source]
    if exc.hint:
        exc.hint = _ASSIGNMENT.sub(lambda m: f"{FLAGS[m.group(1)]} {m.group(2)}", exc.hint)
    return exc
