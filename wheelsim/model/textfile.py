"""Reading an input file: one way for every file wheelsim reads (robots, schedules, paths,
logs, trajectory CSVs, URDFs).

Refused with the caller's error class, naming the file: an empty path, a missing file, a
directory, anything that is not a regular file (a FIFO would block the read forever, a
device might never end), a file over the size its kind can have, binary data, and text that
is not UTF-8. A byte-order mark is dropped.
"""

from __future__ import annotations

import os
import stat

from ..errors import WheelsimError, shown


def file_path(path: object, error: type[WheelsimError], what: str, param: str = "path") -> str:
    """``path`` (str or os.PathLike) as the str that names the file in messages; anything
    else, bytes paths included, refused with ``error`` naming the API parameter ``param``."""
    a = article(what)
    if not isinstance(path, (str, os.PathLike)):
        raise error(f"expected the path of {a} {what}, got {type(path).__name__} {shown(path)}", source=param)
    source = os.fspath(path)
    if isinstance(source, bytes):
        raise error(f"expected the path of {a} {what} as text, got bytes {shown(source)}", source=param,
                    hint="decode it first: os.fsdecode(path)")
    return source


def read_text(path: str | os.PathLike[str], error: type[WheelsimError], what: str, limit: int,
              note: str = "") -> str:
    """The UTF-8 text of an input file of at most ``limit`` bytes.

    ``what`` names the file's role in messages ("robot file", "encoder log"); ``note`` is
    added to the too-large message ("a robot file is a few KiB").
    """
    source = file_path(path, error, what)
    if not source:
        raise error(f"no {what} given: the path is empty", source="''")
    a = article(what)
    if "\0" in source:
        raise error("a path cannot contain a NUL character", source=repr(source))
    try:
        st = os.stat(source)
    except FileNotFoundError:
        raise error(f"{what} not found", source=source, hint="check the path") from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", source=source) from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"is a directory, not {a} {what}", source=source)
    if not stat.S_ISREG(st.st_mode):
        raise error(f"is not a regular file (a pipe, device or socket), not {a} {what}", source=source)
    if st.st_size > limit:  # refused before reading: a log can be large, and this one is larger
        raise error(f"file is larger than {_size(limit)}" + (f"; {note}" if note else ""), source=source)
    try:
        with open(source, "rb") as f:
            raw = f.read(limit + 1)
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror}", source=source) from None
    if len(raw) > limit:  # grew while being read
        raise error(f"file is larger than {_size(limit)}" + (f"; {note}" if note else ""), source=source)
    if b"\0" in raw:
        raise error(f"binary data, not {a} {what} (text)", source=source)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"not UTF-8 text (byte {exc.start})", source=source) from None


def article(noun: str) -> str:
    """'a' or 'an' before ``noun`` ("an error file", "a robot file")."""
    return "an" if noun[:1].lower() in "aeiou" else "a"


def _size(limit: int) -> str:
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if limit >= 1 << shift:
            return f"{limit / (1 << shift):g} {unit}"
    return f"{limit} bytes"


def plain(text: str) -> bool:
    """Whether ``text`` has no character that float() would read as part of a number but no
    file or option of this project means as one: digit-group underscores (float("1_0") is 10)
    and anything outside ASCII (float("\u0661") is 1, an Arabic-Indic digit)."""
    return "_" not in text and text.isascii()


def number(cell: str) -> float:
    """A CSV cell or a command-line value as a float: 1, -2.5e3, .5, nan, inf (surrounding
    spaces allowed); ValueError for anything else, "1_0" and non-ASCII digits included."""
    if not plain(cell):
        raise ValueError(f"not a plain number: {cell!r}")
    return float(cell)


def is_number(cell: str) -> bool:
    """Whether :func:`number` reads ``cell``."""
    try:
        number(cell)
    except ValueError:
        return False
    return True
