"""The one exception family of wheelsim.

Every user error (a broken robot file, a bad option value, a twist the robot cannot make)
is a :class:`WheelsimError`. Each knows where it came from (file, field, line) so the
command line can print it as one line, ``file:line: field: message (hint)``, and exit 1.
"""

from __future__ import annotations

MAX_CHARS = 560
"""The longest message: past it, its middle is cut (the file, field and hint at its ends stay),
so that with "wheelsim: error: " the line stays under 600 characters."""


def shown(value: object, limit: int = 40) -> str:
    """``repr(value)`` for a message, cut to about ``limit`` characters with its full length said,
    so that a megabyte-long name or a 300-digit number still makes a one-line error."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:max(limit - 20, 8)]}... ({len(text):,} characters)"


class WheelsimError(Exception):
    """Base of every error wheelsim raises on purpose.

    Attributes:
        message: what is wrong, in a sentence.
        source: the file (or option, e.g. ``--omega``) the bad value came from.
        field: the field path inside it, e.g. ``wheels[2].phi``.
        line: 1-based line in the source file, when known.
        hint: what would be right, when known.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        field: str | None = None,
        line: int | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.source = source
        self.field = field
        self.line = line
        self.hint = hint

    def where(self, source: str | None = None, field: str | None = None) -> WheelsimError:
        """Fill in the source and field if they are not known yet; returns self."""
        self.source = self.source or source
        self.field = self.field or field
        return self

    def __str__(self) -> str:
        parts = []
        if self.source:
            parts.append(self.source if self.line is None else f"{self.source}:{self.line}")
        if self.field:
            parts.append(self.field)
        text = ": ".join(parts + [self.message])
        text = f"{text} ({self.hint})" if self.hint else text
        if len(text) > MAX_CHARS:  # a value echoed whole (a 900,000-character name): still one readable line
            cut = len(text) - MAX_CHARS + 40
            keep = (len(text) - cut) // 2
            text = f"{text[:keep]} ...[{cut:,} characters]... {text[-keep:]}"
        return text


class RobotFileError(WheelsimError):
    """A robot file that cannot be read, parsed or validated."""


class ScheduleError(WheelsimError):
    """A wheel-speed schedule (file or options) that cannot be used."""


class TrajectoryFileError(WheelsimError):
    """A trajectory CSV (a run's output, read back by plot or animate) that cannot be used."""


class KinematicsError(WheelsimError):
    """A motion the robot's wheels cannot produce, or a layout that cannot do what is asked."""


class OptionError(WheelsimError):
    """A command-line or API value that is out of range (dt, duration, counts, paths)."""


class OutputError(WheelsimError):
    """An output file or directory that cannot be written."""


class ExportError(WheelsimError):
    """A robot that a target format (a ros2_controllers controller, a URDF import) cannot express."""


class ErrorFileError(WheelsimError):
    """An odometry error file (tolerances, encoders, slip) that cannot be read, validated or
    matched to its robot."""


class LogFileError(WheelsimError):
    """An encoder log (CSV of time and wheel angles, ticks or speeds) that cannot be used."""


class PathFileError(WheelsimError):
    """A path file (CSV x,y[,psi] or YAML waypoints, for ``follow``) that cannot be used."""


class UrdfError(WheelsimError):
    """A URDF that cannot be read, or whose wheels cannot be found or described."""
