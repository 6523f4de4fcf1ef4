"""A run's output files, written as one set: all of them, or none.

Every output of one command (a run's CSV, PNG and GIF) is first written to a temporary
file in its target's folder, named ``.wheelsim-<pid>-<token>.tmp[.<ext>]``. Only when all
of them are complete does :meth:`OutputSet.commit` rename them onto their targets, holding
an exclusive ``flock`` on each target folder (so two runs committing into one folder never
interleave) with SIGINT, SIGTERM and SIGHUP held back until the last rename. A command that
fails or is interrupted before that removes its temporary files and leaves every file of
the previous run exactly as it was. A temporary file left by a killed process (SIGKILL, a
power cut) is recognised by the pid in its name and removed by the next set written into
that folder, once that pid is no longer running.

Paths are checked before any work: an output that is the same file as an input (the robot
file, a schedule, the CSV being plotted) or as another output is refused. An output path
that is a symlink is replaced by a regular file (the link's target is left alone), and a
replaced file keeps permissions no wider than it had. An existing device or FIFO
(``/dev/null``) is written into at commit, never replaced.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import signal
import stat
import tempfile
from collections.abc import Iterator, Mapping
from types import TracebackType

from ..errors import OutputError
from .atomic import TEMP_NAME, is_special, new_mode, prepare_dir, temp_name

HELD_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})
"""Signals held back while a set is renamed into place, so an interruption never splits it."""


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (a process of another user counts as alive)."""
    if pid <= 0:
        return True  # never guess about a nonsense pid: keep its file
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(folder: str) -> list[str]:
    """Remove temporary files in ``folder`` whose process is gone; returns the paths removed.

    Only names of the form ``.wheelsim-<pid>-<token>.tmp[.ext]`` are touched, only regular
    files, and only when no process ``pid`` exists. Files of live processes (a concurrent
    run) are kept. Returns nothing when the folder cannot be listed.
    """
    removed: list[str] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    me = os.getpid()
    for name in names:
        match = TEMP_NAME.match(name)
        if not match or int(match.group(1)) == me or pid_alive(int(match.group(1))):
            continue
        path = os.path.join(folder, name)
        with contextlib.suppress(OSError):  # gone already (another cleaner), or not ours to remove
            if stat.S_ISREG(os.lstat(path).st_mode):
                os.unlink(path)
                removed.append(path)
    return removed


def _entry(path: str) -> str:
    """The directory entry ``path`` names, with its folder resolved but not the entry itself.

    Two paths with the same entry are the same output; a symlink's entry is the link.
    """
    folder, name = os.path.split(os.path.abspath(path))
    return os.path.join(os.path.realpath(folder), name)


def _label(key: str) -> str:
    """"csv" -> "CSV"; a key with capitals ("limits PNG") is already a label."""
    return key if key != key.lower() else key.upper()


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """SIGINT, SIGTERM and SIGHUP are delivered after the block, not inside it."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class OutputSet:
    """The files one command writes, committed together.

    ``targets`` maps a key ("csv", "png", "gif") to its path; ``inputs`` maps what an input
    is ("robot file", "schedule", ...) to its path. Paths are checked at construction,
    before any work (an :class:`OutputError` names the path), the target folders are
    created, and stale temporary files there are removed. Use as a context manager::

        with OutputSet({"csv": "out/r.csv", "png": "out/r.png"}, {"robot file": "r.yaml"}) as outs:
            write_csv(traj, outs.temp("csv"))
            write_png(traj, robot, outs.temp("png"))
            outs.commit()

    Leaving the block without :meth:`commit` (an exception, an interruption) removes every
    temporary file: the targets are as they were.
    """

    def __init__(self, targets: Mapping[str, str | os.PathLike[str]],
                 inputs: Mapping[str, str | os.PathLike[str] | None] | None = None) -> None:
        self.targets = {key: os.fspath(path) for key, path in targets.items()}
        self.inputs = {what: os.fspath(path) for what, path in (inputs or {}).items() if path}
        self._temps: dict[str, str] = {}
        self._extra: list[str] = []
        self.committed = False
        self.replaced: set[str] = set()
        """Targets that were regular files before :meth:`commit` replaced them (what a run overwrote)."""
        self._check()
        for folder in sorted({os.path.dirname(os.path.abspath(p)) for p in self.targets.values()
                              if not is_special(p)}):
            clean_stale(folder)

    def _check(self) -> None:
        seen: dict[str, str] = {}
        for key, path in self.targets.items():
            if not path:
                raise OutputError("the output path is empty", source=f"{key} ''")
            if os.path.isdir(path) and not os.path.islink(path):
                raise OutputError("is a directory, not a file name", source=path, hint="name the file, e.g. DIR/run.csv")
            entry = _entry(path)
            for other_key, other in seen.items():
                if entry == other or (not os.path.islink(path) and _same_file(path, self.targets[other_key])):
                    raise OutputError(f"is given as both the {_label(other_key)} and the {_label(key)} output",
                                      source=path, hint="give each output its own path")
            seen[key] = entry
            for what, given in self.inputs.items():
                same = entry in (_entry(given), os.path.realpath(given))
                if same or (not os.path.islink(path) and _same_file(path, given)):
                    raise OutputError(f"the {_label(key)} output would overwrite the {what} ({given})", source=path,
                                      hint="choose another output path")
            if not is_special(path):
                prepare_dir(os.path.dirname(path) or ".")

    def temp(self, key: str) -> str:
        """The temporary path to write output ``key`` to (created empty, mode 0600)."""
        if key in self._temps:
            return self._temps[key]
        target = self.targets[key]
        ext = os.path.splitext(target)[1].lstrip(".")
        ext = ext if re.fullmatch(r"[A-Za-z0-9_]{1,16}", ext) else ""
        folder = tempfile.gettempdir() if is_special(target) else os.path.dirname(os.path.abspath(target))
        for _ in range(100):
            path = os.path.join(folder, temp_name(ext=ext))
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            except FileExistsError:
                continue
            except OSError as exc:
                raise OutputError(f"cannot write here: {exc.strerror}", source=target) from None
            os.close(fd)
            self._temps[key] = path
            return path
        raise OutputError("cannot find a free temporary file name", source=target)  # pragma: no cover

    def commit(self) -> dict[str, str]:
        """Put every written output in place at once; returns {key: path} of what was written.

        Outputs whose :meth:`temp` was never asked for are not written (their targets are
        untouched). The renames happen under an exclusive lock on each folder with
        SIGINT/SIGTERM/SIGHUP held back; devices and FIFOs are written into afterwards.
        """
        plain = {k: t for k, t in self._temps.items() if not is_special(self.targets[k])}
        special = {k: t for k, t in self._temps.items() if k not in plain}
        modes = {k: new_mode(self.targets[k]) for k in plain}
        with _signals_held():
            with _locked({os.path.dirname(os.path.abspath(self.targets[k])) for k in plain}):
                for key, tmp in plain.items():
                    target = self.targets[key]
                    if os.path.isfile(target):
                        self.replaced.add(target)
                    try:
                        os.chmod(tmp, modes[key])
                        os.replace(tmp, target)
                    except OSError as exc:
                        raise OutputError(f"cannot put the file in place: {exc.strerror}", source=target) from None
                self.committed = True
        written = {k: self.targets[k] for k in self._temps}
        self._temps = dict(special)  # the renamed ones are gone; a failed copy below still cleans up
        for key, tmp in special.items():
            _copy_into(tmp, self.targets[key])
        self._temps.clear()
        return written

    def discard(self) -> None:
        """Remove every temporary file (what leaving the block without commit does)."""
        for tmp in list(self._temps.values()):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        self._temps.clear()

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.discard()


@contextlib.contextmanager
def _locked(folders: set[str]) -> Iterator[None]:
    """An exclusive flock on each folder (in a fixed order, so two sets never deadlock)."""
    fds: list[int] = []
    try:
        for folder in sorted(os.path.realpath(f) for f in folders):
            try:
                fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
            except OSError as exc:
                raise OutputError(f"cannot open the folder to lock it: {exc.strerror}", source=folder) from None
            fds.append(fd)
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        for fd in fds:
            os.close(fd)  # closing releases the lock


def _copy_into(tmp: str, target: str) -> None:
    """Write the bytes of ``tmp`` into an existing device or FIFO, then remove ``tmp``."""
    try:
        with open(tmp, "rb") as src, open(target, "wb") as dst:
            while chunk := src.read(1 << 20):
                dst.write(chunk)
    except OSError as exc:
        raise OutputError(f"cannot write: {exc.strerror or exc}", source=target) from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
