"""YAML text -> plain Python data, safely, with the line of every value.

Robot files and schedule files are read through here. Only YAML's core types are built
(mappings, sequences, strings, numbers, booleans, null): no tags that construct objects.
Sizes are bounded so a small hostile file (an alias "billion laughs", deep nesting, tens of
megabytes) is refused quickly instead of taking memory or minutes. Duplicate keys, which
PyYAML would silently resolve to the last one, are refused.
"""

from __future__ import annotations

import os
import re
from typing import Any

import yaml

from ..errors import RobotFileError, ScheduleError, WheelsimError
from . import textfile

MAX_BYTES = 1 << 20
"""Largest file read (1 MiB); robot and schedule files are a few kilobytes."""
MAX_NODES = 200_000
"""Most values visited, counting every expansion of an alias."""
MAX_DEPTH = 64
"""Deepest nesting of mappings and sequences."""

Path = tuple[str | int, ...]


class _TooDeep(Exception):
    def __init__(self, mark: yaml.Mark | None) -> None:
        super().__init__()
        self.mark = mark


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, also reading ``1e-3`` as a number (YAML 1.2), not a string.

    Composing stops at MAX_DEPTH levels: deeper nesting is refused at once, with its line,
    instead of recursing until Python's limit (PyYAML's scanner slows quadratically there).
    """

    _depth = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH + 1:
                raise _TooDeep(self.peek_event().start_mark)  # type: ignore[no-untyped-call]
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)
_CORE = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_CORE + t for t in ("str", "int", "float", "bool", "null")}


def read_text(path: str | os.PathLike[str], error: type[WheelsimError], what: str) -> str:
    """Read a small UTF-8 text file (at most MAX_BYTES), refusing what is missing, a
    directory, not a regular file, huge or binary. ``what`` names the file's role in messages
    ("robot file", "schedule")."""
    return textfile.read_text(path, error, what, MAX_BYTES, note=f"{textfile.article(what)} {what} is a few KiB")


EMPTY_HINTS: dict[type[WheelsimError], str] = {
    RobotFileError: "a robot file needs at least 'name' and 'wheels'",
    ScheduleError: "a schedule is a list of segments, e.g. - {duration: 2, omega: [1, 1, 1, 1]}",
}
"""What an empty file of each kind (told apart by its error class) should hold."""


def parse_yaml(text: str, source: str, error: type[WheelsimError]) -> tuple[Any, dict[Path, int]]:
    """Parse one YAML document into plain data and a map from value path to 1-based line.

    A path is a tuple of mapping keys and sequence indices, e.g. ``("wheels", 2, "phi")``.
    """
    if not text.strip():
        raise error("file is empty", source=source, hint=EMPTY_HINTS.get(error))
    try:
        node = yaml.compose(text, Loader=_Loader)
    except _TooDeep as exc:
        raise error(f"YAML nested too deeply (more than {MAX_DEPTH} levels)", source=source,
                    line=exc.mark.line + 1 if exc.mark else None) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or exc.context or "invalid YAML"
        hint = "YAML indents with spaces, never tabs" if "\\t" in problem or "tab" in problem else None
        raise error(f"YAML syntax error: {problem}", source=source, line=line, hint=hint) from None
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow: no mark, a position
        line = text.count("\n", 0, exc.position) + 1 if isinstance(exc.position, int) else None
        char = exc.character if isinstance(exc.character, int) else None
        what = "a character" if char is None else f"character U+{char:04X}"
        raise error(f"{what} is not allowed in YAML", source=source, line=line,
                    hint="remove control characters; YAML takes printable text, tabs and line breaks") from None
    except yaml.YAMLError as exc:
        raise error(f"YAML error: {' '.join(str(exc).split())}", source=source) from None
    except RecursionError:
        raise error(f"YAML nested too deeply (more than {MAX_DEPTH} levels)", source=source) from None
    if node is None:
        raise error("file holds no YAML document", source=source)
    builder = _Builder(source, error)
    return builder.build(node, (), 0), builder.lines


def line_of(lines: dict[Path, int], path: Path) -> int | None:
    """The line of ``path`` or, for a missing key, of the nearest enclosing value."""
    for end in range(len(path), -1, -1):
        if path[:end] in lines:
            return lines[path[:end]]
    return None


def field_name(path: Path) -> str:
    """``("wheels", 2, "phi")`` -> ``"wheels[2].phi"``.

    A key that is not a plain printable word (a newline, blanks at either end, nothing) is
    shown quoted, ``["\\n"]``, so a message stays one readable line.
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        elif not part or not part.isprintable() or part != part.strip():
            out += f"[{part!r}]"
        else:
            out += f".{part}" if out else part
    return out


class _Builder:
    """Walks a composed YAML node graph into plain data, counting every value it visits."""

    def __init__(self, source: str, error: type[WheelsimError]) -> None:
        self.source, self.error = source, error
        self.lines: dict[Path, int] = {}
        self.budget = MAX_NODES
        self.scalars = _Loader("")  # the safe constructor turns resolved scalars into values

    def fail(self, message: str, node: yaml.Node, path: Path = (), hint: str | None = None) -> WheelsimError:
        return self.error(message, source=self.source, field=field_name(path) or None,
                          line=node.start_mark.line + 1, hint=hint)

    def build(self, node: yaml.Node, path: Path, depth: int) -> Any:
        self.budget -= 1
        if self.budget < 0:
            raise self.fail(f"more than {MAX_NODES} values (an alias expansion bomb?)", node)
        if depth > MAX_DEPTH:
            raise self.fail(f"YAML nested too deeply (more than {MAX_DEPTH} levels)", node)
        self.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, yaml.ScalarNode):
            if node.tag not in _SCALAR_TAGS:
                raise self.fail(f"YAML tag {node.tag!r} is not allowed; only plain values are", node, path)
            return self.scalar(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _CORE + "seq":
                raise self.fail(f"YAML tag {node.tag!r} is not allowed", node, path)
            return [self.build(item, path + (i,), depth + 1) for i, item in enumerate(node.value)]
        if node.tag != _CORE + "map" or not isinstance(node, yaml.MappingNode):
            raise self.fail(f"YAML tag {node.tag!r} is not allowed", node, path)
        out: dict[str, Any] = {}
        for key_node, value_node in self.merged(node):
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag not in _SCALAR_TAGS - {_CORE + "null"}:
                raise self.fail("a mapping key must be a plain name", key_node, path)
            self.scalar(key_node, path)  # refuses what a value would refuse (e.g. a 5000-digit number)
            key = key_node.value  # as written: 'true' stays 'true', '1.50' stays '1.50'
            if key in out:
                raise self.fail(f"duplicate key {key!r}", key_node, path + (key,), "each key may appear once")
            self.lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = self.build(value_node, path + (key,), depth + 1)
        return out

    def scalar(self, node: yaml.ScalarNode, path: Path) -> Any:
        """The value of a plain scalar; a number too long to convert is refused, not raised.

        Numbers that YAML 1.1 (PyYAML) reads differently from YAML 1.2 and from what people
        mean are refused with what was probably meant: ``045`` (octal 37), ``0b11`` (binary
        3), ``1:30`` (base 60: 90). An integer beyond float64 is refused here too.
        """
        if node.tag in (_CORE + "int", _CORE + "float") and node.style is None:
            meant = _yaml11_number(node.value)
            if meant is not None:
                raise self.fail(meant, node, path, "quote it if it is text")
        try:
            value = self.scalars.construct_object(node)
        except (ValueError, OverflowError):
            raise self.fail(f"cannot read {_clip(node.value)!r} ({len(node.value)} characters) as a number",
                            node, path, "write at most a few hundred digits") from None
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _FLOAT_MAX_INT:
            raise self.fail(f"the integer {_clip(node.value)!r} ({len(node.value)} digits) is too large for a number",
                            node, path, "numbers must be below about 1.8e308") from None
        return value

    def merged(self, node: yaml.MappingNode, depth: int = 0,
               within: frozenset[int] = frozenset()) -> list[tuple[yaml.Node, yaml.Node]]:
        """The key/value pairs of a mapping with YAML merge keys (``<<: *wheel``) expanded.

        Every merged pair is charged to the value budget and merges nest at most MAX_DEPTH
        deep, so merge keys can neither bomb nor recurse (``&a {<<: *a}``).
        """
        if depth > MAX_DEPTH or id(node) in within:
            raise self.fail("a merge key (<<) refers to its own mapping or nests too deeply", node)
        within = within | {id(node)}
        own, inherited = [], []
        for key_node, value_node in node.value:
            if key_node.tag != _CORE + "merge":
                own.append((key_node, value_node))
                continue
            parents = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
            for parent in parents:
                if not isinstance(parent, yaml.MappingNode):
                    raise self.fail("a merge key (<<) takes a mapping", parent)
                inherited.extend(self.merged(parent, depth + 1, within))
        self.budget -= len(inherited) + 1
        if self.budget < 0:
            raise self.fail(f"more than {MAX_NODES} values (an alias expansion bomb?)", node)
        seen = {_key_text(k) for k, _ in own}
        out = []
        for key_node, value_node in inherited:  # earlier merges win, the mapping's own keys over all
            if _key_text(key_node) not in seen:
                seen.add(_key_text(key_node))
                out.append((key_node, value_node))
        return out + own


_FLOAT_MAX_INT = int(1.7976931348623157e308)
"""Integers larger than this have no float64: float() of them raises OverflowError."""
_OCTAL = re.compile(r"^([-+]?)0([0-7_]+)$")
_BINARY = re.compile(r"^([-+]?)0b([01_]+)$")
_SEXAGESIMAL = re.compile(r"^[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?$")


def _yaml11_number(text: str) -> str | None:
    """Why a YAML 1.1 number would be misread, and what was probably meant, or None."""
    if m := _OCTAL.match(text):
        digits = m.group(2).replace("_", "").lstrip("0") or "0"
        return (f"{text} has a leading zero, which YAML 1.1 reads as octal ({int(m.group(1) + m.group(2), 8)}); "
                f"did you mean {m.group(1)}{digits}?")
    if m := _BINARY.match(text):
        return f"{text} is a YAML 1.1 binary number ({int(text.replace('_', ''), 0)}); write it in decimal"
    if _SEXAGESIMAL.match(text):
        parts = text.lstrip("+-").split(":")
        value = 0.0
        for part in parts:
            value = value * 60 + float(part.replace("_", ""))
        value = -value if text.startswith("-") else value
        return f"{text} is a YAML 1.1 base-60 number ({value:g}); write the number you mean, e.g. {value:g}"
    return None


def _key_text(node: yaml.Node) -> object:
    """A key node's text, or the node itself for a (refused later) non-scalar key."""
    return node.value if isinstance(node, yaml.ScalarNode) else id(node)


def _clip(text: str, size: int = 40) -> str:
    return text if len(text) <= size else text[: size - 3] + "..."
