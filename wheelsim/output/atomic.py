"""Atomic output files: written to a temporary file beside the target, renamed into place.

A run stopped half-way (an error, SIGINT, SIGTERM) leaves neither a partial file nor a
temporary one, and an existing file is only ever replaced by a complete one.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from typing import IO, Any

from ..errors import OutputError

TEMP_PREFIX = ".wheelsim-"


def prepare_dir(path: str) -> None:
    """Make sure ``path`` is (or can become) a writable directory."""
    if os.path.exists(path) and not os.path.isdir(path):
        raise OutputError("exists and is not a directory", source=path, hint="choose another output path")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create directory: {exc.strerror}", source=path) from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError("directory is not writable", source=path, hint="choose another output path")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_target(path: str) -> None:
    """Refuse an output path that is a directory, before any work is done."""
    if os.path.isdir(path):
        raise OutputError("is a directory, not a file name", source=path, hint="name the file, e.g. DIR/run.csv")


@contextlib.contextmanager
def atomic_file(path: str, mode: str = "w", **open_args: object) -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path``; on success rename it onto ``path``.

    On any exception (KeyboardInterrupt and SystemExit included) the temporary file is
    removed and the target is left as it was. A symlink is written through (the link
    stays, its target is replaced). An existing device or pipe (``/dev/null``, a FIFO)
    is written into, never replaced: renaming over ``/dev/null`` would destroy it. A
    failed write (disk full, I/O error) is an :class:`OutputError`.
    """
    target = os.path.realpath(path) if os.path.islink(path) else path
    if os.path.isdir(target):
        raise OutputError("is a directory", source=path)
    if os.path.exists(target) and not os.path.isfile(target):
        with _write_errors(path):
            with open(target, mode, **open_args) as stream:  # type: ignore[call-overload]
                yield stream
        return
    directory = os.path.dirname(os.path.abspath(target))
    try:
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=".tmp", dir=directory)
    except OSError as exc:
        raise OutputError(f"cannot write here: {exc.strerror}", source=path) from None
    try:
        with _write_errors(path):
            with os.fdopen(fd, mode, **open_args) as f:  # type: ignore[call-overload]
                yield f
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def _write_errors(path: str) -> Iterator[None]:
    """OSError while writing ``path`` (ENOSPC, EIO, EPIPE, ...) -> OutputError."""
    try:
        yield
    except OSError as exc:
        raise OutputError(f"cannot write: {exc.strerror or exc}", source=path) from None
