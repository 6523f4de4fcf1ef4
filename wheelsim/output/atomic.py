"""Atomic output files: written to a temporary file beside the target, renamed into place.

A write stopped half-way (an error, SIGINT, SIGTERM, SIGHUP) leaves neither a partial file
nor a temporary one, and an existing file is only ever replaced by a complete one. The
temporary file is named ``.wheelsim-<pid>-<token>.tmp`` so that one left by a killed
process can be recognised and removed later (:func:`wheelsim.output.outputset.clean_stale`);
an output set's temporaries end in their target's extension instead (``.tmp.png``, or
``-tmp``, no extension at all, for a target without one), and the previous files it keeps
while its set is renamed into place in ``.bak``.
Several files that must change together go through :class:`~wheelsim.output.outputset.OutputSet`.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
from collections.abc import Iterator
from typing import IO, Any

from ..errors import OutputError

TEMP_PREFIX = ".wheelsim-"
TEMP_NAME = re.compile(r"^\.wheelsim-(\d+)-[A-Za-z0-9_]+(?:\.tmp(?:\.[A-Za-z0-9_]+)?|-tmp|\.bak)$")
"""The name of every temporary or backup file wheelsim writes; group 1 is the pid of its writer."""


def temp_name(pid: int | None = None, ext: str | None = None) -> str:
    """A fresh temporary file name (no folder) for process ``pid`` (default: this one).

    ``ext=None``: ``.wheelsim-<pid>-<token>.tmp``. Otherwise the name ends in exactly that
    extension, so a writer that checks its path's extension accepts it as it would the
    target: ``.wheelsim-<pid>-<token>.tmp.png`` for ``"png"``, and for ``""`` (a target with
    no extension) ``.wheelsim-<pid>-<token>-tmp``, which has none.
    """
    pid = os.getpid() if pid is None else pid
    stem = f"{TEMP_PREFIX}{pid}-{secrets.token_hex(6)}"
    if ext is None:
        return f"{stem}.tmp"
    return f"{stem}.tmp.{ext}" if ext else f"{stem}-tmp"


def backup_name(pid: int | None = None) -> str:
    """A fresh name (no folder) for a previous file kept while a set replaces it: ``.wheelsim-<pid>-<token>.bak``."""
    pid = os.getpid() if pid is None else pid
    return f"{TEMP_PREFIX}{pid}-{secrets.token_hex(6)}.bak"


def prepare_dir(path: str, create: bool = True) -> str | None:
    """Make sure ``path`` is (or, with ``create`` False, can become) a writable directory.

    Returns the outermost folder this made (None if none), so that a caller that then writes
    nothing can take it away again. Without ``create`` nothing is made: the nearest folder that
    exists must be one this process can write into.
    """
    if os.path.islink(path) and not os.path.exists(path):
        raise OutputError(f"is a symlink to {os.readlink(path)!r}, which does not exist", source=path,
                          hint="create its target, or choose another output path")
    if os.path.exists(path) and not os.path.isdir(path):
        raise OutputError("exists and is not a directory", source=path, hint="choose another output path")
    outermost, existing = None, os.path.abspath(path)
    while not os.path.lexists(existing) and os.path.dirname(existing) != existing:
        outermost, existing = existing, os.path.dirname(existing)
    if outermost is not None and not create:
        if not os.path.isdir(existing):
            raise OutputError(f"cannot create directory: {existing} is a file, not a directory", source=path,
                              hint="choose another output path")
        if not os.access(existing, os.W_OK | os.X_OK):
            raise OutputError(f"cannot create directory: {existing} is not writable", source=path)
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create directory: {exc.strerror}", source=path) from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError("directory is not writable", source=path, hint="choose another output path")
    return outermost


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def new_mode(target: str) -> int:
    """Permissions for a file about to replace ``target``: what a plain ``open()`` would give
    (0666 less the umask), never wider than the file it replaces (followed through a symlink,
    whose target shows what the user chose)."""
    mode = 0o666 & ~_umask()
    with contextlib.suppress(OSError):
        st = os.stat(target)
        if stat.S_ISREG(st.st_mode):
            mode &= stat.S_IMODE(st.st_mode)
    return mode


def is_special(path: str) -> bool:
    """Whether ``path`` is written into rather than replaced: a device, FIFO or socket, or a
    symlink to one (``/dev/stdout`` to a pipe or terminal), or a symlink to an open file
    descriptor (``/dev/stdout`` -> ``/proc/self/fd/1``, whatever fd 1 is). Renaming over such
    a link would destroy it (``/dev/stdout`` for every later program) and send nothing to
    where it points."""
    try:
        mode = os.lstat(path).st_mode
    except OSError:
        return False
    if not stat.S_ISLNK(mode):
        return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))
    if _through_descriptor(path):
        return True
    try:
        mode = os.stat(path).st_mode
    except OSError:  # a dangling or looping link: not written through
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


_DESCRIPTOR = re.compile(r"/(?:proc/(?:self|thread-self|\d+)|dev)/fd/\d+")
MAX_LINKS = 40
"""Symlinks followed at most when looking for a descriptor link (Linux's own limit)."""


def _through_descriptor(path: str) -> bool:
    """Whether ``path`` or a link on its way is a file descriptor's entry (/proc/self/fd/N, /dev/fd/N)."""
    current = os.path.abspath(path)
    for _ in range(MAX_LINKS):
        if _DESCRIPTOR.fullmatch(os.path.normpath(current)):
            return True
        try:
            target = os.readlink(current)
        except OSError:
            return False
        current = os.path.join(os.path.dirname(current), target)
    return False


def check_target(path: str) -> None:
    """Refuse an output path that is a directory, before any work is done."""
    if os.path.isdir(path) and not os.path.islink(path):
        raise OutputError("is a directory, not a file name", source=path, hint="name the file, e.g. DIR/run.csv")


@contextlib.contextmanager
def atomic_file(path: str, mode: str = "w", **open_args: object) -> Iterator[IO[Any]]:
    """Open a temporary file next to ``path``; on success rename it onto ``path``.

    On any exception (KeyboardInterrupt and SystemExit included) the temporary file is
    removed and the target is left as it was. A symlink at ``path`` is replaced by the new
    file (its target is left untouched). The new file's permissions are never wider than
    those of the file it replaces. An existing device or pipe (``/dev/null``, a FIFO) is
    written into, never replaced: renaming over ``/dev/null`` would destroy it. A failed
    write (disk full, I/O error) is an :class:`OutputError`.
    """
    if os.path.isdir(path) and not os.path.islink(path):
        raise OutputError("is a directory", source=path)
    if is_special(path):
        with _write_errors(path):
            with open(path, mode, **open_args) as stream:  # type: ignore[call-overload]
                yield stream
        return
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = _create_temp(directory, path)
    try:
        with _write_errors(path):
            with os.fdopen(fd, mode, **open_args) as f:  # type: ignore[call-overload]
                yield f
            os.chmod(tmp, new_mode(path))
            os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _create_temp(directory: str, path: str) -> tuple[int, str]:
    for _ in range(100):
        tmp = os.path.join(directory, temp_name())
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), tmp
        except FileExistsError:
            continue
        except OSError as exc:
            raise OutputError(f"cannot write here: {exc.strerror}", source=path) from None
    raise OutputError("cannot find a free temporary file name", source=path)  # pragma: no cover


@contextlib.contextmanager
def _write_errors(path: str) -> Iterator[None]:
    """OSError while writing ``path`` (ENOSPC, EIO, EPIPE, ...) -> OutputError."""
    try:
        yield
    except OSError as exc:
        raise OutputError(f"cannot write: {exc.strerror or exc}", source=path) from None
