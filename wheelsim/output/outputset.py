"""A run's output files, written as one set: all of them, or none.

Every output of one command (a run's CSV, PNG and GIF) is first written to a temporary
file in its target's folder, named ``.wheelsim-<pid>-<token>.tmp.<ext>`` after its target's
extension (``.wheelsim-<pid>-<token>-tmp``, no extension, for a target without one, so a
writer checking its path's extension judges the temporary as it would the target). Only
when all of them are complete does :meth:`OutputSet.commit` rename them onto their targets,
holding an exclusive ``flock`` on each target folder (so two runs committing into one folder
never interleave). Waiting for that lock can be interrupted (nothing has changed yet);
SIGINT, SIGTERM and SIGHUP are held back from the first rename to the last, and the paths
put in place are recorded in :data:`COMMITTED` before they are let through, so whoever
reports the interruption knows what was written. Each file a rename replaces is kept as a
hidden backup in its folder (``.wheelsim-<pid>-<token>.bak``, a hard link where the file
system has them) until the whole set is in place: if one rename fails, the files already
renamed are put back, so the folder holds the previous set or the new one, never a mix.
A command that fails or is interrupted before its commit removes its temporary files and
leaves every file of the previous run exactly as it was. A temporary or backup file left by
a killed process (SIGKILL, a power cut) is recognised by the pid in its name and removed by
the next set written into that folder, once that pid is no longer running.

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

from ..errors import OutputError, WheelsimError
from .atomic import TEMP_NAME, backup_name, is_special, new_mode, prepare_dir, temp_name

HELD_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGHUP})
"""Signals held back while a set is renamed into place, so an interruption never splits it."""

COMMITTED: list[str] = []
"""Every target any output set of this process has put in place, in order, recorded before a
held signal is let through: the command line reads it to say what an interrupted command
wrote (it clears it when a command starts)."""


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

    Only names of the form ``.wheelsim-<pid>-<token>.tmp[.ext]``, ``-tmp`` or ``.bak`` are
    touched, only regular files and symlinks (a backup of a replaced link is a link; removing
    it leaves the link's target alone), and only when no process ``pid`` exists. Files of live processes (a concurrent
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
            mode = os.lstat(path).st_mode
            if stat.S_ISREG(mode) or stat.S_ISLNK(mode):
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
    old = signal.pthread_sigmask(signal.SIG_BLOCK, ())  # the mask as it is, changing nothing
    try:
        # inside the try: Python runs a handler for a signal that came just before the mask
        # changed as this call returns, and if it raises the mask must still be restored
        signal.pthread_sigmask(signal.SIG_BLOCK, HELD_SIGNALS)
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
        self._made: list[str] = []
        """Folders made for the outputs, taken away again (when still empty) if nothing is committed."""
        self.committed = False
        self.replaced: set[str] = set()
        """Targets that were regular files before :meth:`commit` replaced them (what a run overwrote)."""
        self._check()
        for folder in sorted({os.path.dirname(os.path.abspath(p)) for p in self.targets.values()
                              if not is_special(p)}):
            if os.path.isdir(folder):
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
            if path.endswith(os.sep) or (os.altsep is not None and path.endswith(os.altsep)):
                raise OutputError("ends in a slash, so it names a folder, not a file", source=path,
                                  hint="name the file, e.g. DIR/run.csv")
            if not is_special(path):  # checked now, made when its first file is written (temp)
                prepare_dir(os.path.dirname(path) or ".", create=False)

    def temp(self, key: str) -> str:
        """The temporary path to write output ``key`` to (created empty, mode 0600)."""
        if key in self._temps:
            return self._temps[key]
        target = self.targets[key]
        ext = os.path.splitext(target)[1].lstrip(".")
        ext = ext if re.fullmatch(r"[A-Za-z0-9_]{1,16}", ext) else ""  # else no extension (or an odd one: none)
        folder = tempfile.gettempdir() if is_special(target) else os.path.dirname(os.path.abspath(target))
        made = prepare_dir(folder)
        if made is not None:
            self._made.append(made)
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
        untouched). The renames happen under an exclusive lock on each folder (the wait for
        it can be interrupted: nothing has changed yet) with SIGINT/SIGTERM/SIGHUP held back
        from the first rename to the last; devices and FIFOs are written into afterwards.
        Each path is added to :data:`COMMITTED` once it is in place.

        Raises:
            OutputError: a rename failed. The files already renamed have been put back (the
                message says the previous files are as they were), or, where putting one back
                failed too, the message names each file that holds this run's version and
                where its previous version is kept.
        """
        plain = {k: t for k, t in self._temps.items() if not is_special(self.targets[k])}
        special = {k: t for k, t in self._temps.items() if k not in plain}
        modes = {k: new_mode(self.targets[k]) for k in plain}
        with _locked({os.path.dirname(os.path.abspath(self.targets[k])) for k in plain}), _signals_held():
            backups = self._rename_all(plain, modes)
            self.committed = True
            COMMITTED.extend(self.targets[k] for k in plain)  # before a held signal can stop us
            for backup in backups:
                # the set is in place; a backup that cannot be removed now is removed by the
                # next set written into its folder (clean_stale), once this process has ended
                with contextlib.suppress(OSError):
                    os.unlink(backup)
        written = {k: self.targets[k] for k in self._temps}
        self._temps = dict(special)  # the renamed ones are gone; a failed copy below still cleans up
        for key, tmp in special.items():
            _copy_into(tmp, self.targets[key])
            COMMITTED.append(self.targets[key])
        self._temps.clear()
        return written

    def _rename_all(self, plain: Mapping[str, str], modes: Mapping[str, int]) -> list[str]:
        """Rename each temporary onto its target, keeping what it replaces; returns the backups.

        On a failure, every target renamed so far gets its previous entry back (or is
        removed if there was none), and an OutputError says how that went.
        """
        done: list[tuple[str, str | None]] = []  # (target, its previous entry's backup or None)
        for key, tmp in plain.items():
            target = self.targets[key]
            was_file = os.path.isfile(target)  # a regular file, or a link to one
            try:
                backup = _backup(target)
            except OSError as exc:
                raise self._undo(done, target, exc) from None
            done.append((target, backup))
            try:
                os.chmod(tmp, modes[key])
                os.replace(tmp, target)
            except OSError as exc:
                raise self._undo(done, target, exc) from None
            if was_file:
                self.replaced.add(target)
        return [backup for _, backup in done if backup is not None]

    def _undo(self, done: list[tuple[str, str | None]], failed: str, exc: OSError) -> OutputError:
        """Put back what ``done`` replaced, latest first; the error to raise for ``failed``."""
        self.replaced.clear()
        stuck: list[str] = []
        for target, backup in reversed(done):
            try:
                if backup is not None and _same_entry(backup, target):
                    os.unlink(backup)  # its rename failed: the target is still the backup's hard link
                elif backup is not None:
                    os.replace(backup, target)
                elif os.path.lexists(target) and target != failed:
                    os.unlink(target)  # nothing was there before this set
            except OSError as again:
                kept = f" (the previous one is kept as {backup})" if backup else ""
                stuck.append(f"{target} holds this run's file: {again.strerror}{kept}")
        message = f"cannot put the file in place: {exc.strerror}"
        if not stuck:
            return OutputError(f"{message}; nothing of this run was kept: the previous files are as they were",
                               source=failed)
        return OutputError(f"{message}, and undoing the files already renamed failed: {'; '.join(stuck)}; "
                           "the other files are the previous ones", source=failed)

    def discard(self) -> None:
        """Remove every temporary file (what leaving the block without commit does)."""
        for tmp in list(self._temps.values()):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        self._temps.clear()
        if not self.committed:
            for folder in reversed(self._made):
                _remove_empty_tree(folder)
            self._made.clear()

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if isinstance(exc, WheelsimError) and not self.committed:
            # a writer fails on its temporary file (a full disk): say which output, and that none was kept
            for key, tmp in self._temps.items():
                if exc.source == tmp:
                    exc.source = self.targets[key]
                    exc.hint = exc.hint or "nothing of this run was kept; the previous files are unchanged"
        self.discard()


def _remove_empty_tree(folder: str) -> None:
    """Remove ``folder`` and the empty folders below it, deepest first; a folder with a file in it stays."""
    for root, _dirs, _files in os.walk(folder, topdown=False):
        with contextlib.suppress(OSError):  # not empty (another process's file), or gone: left as it is
            os.rmdir(root)


def _same_entry(a: str, b: str) -> bool:
    """Whether paths ``a`` and ``b`` are hard links to one inode (symlinks not followed)."""
    try:
        return os.path.samestat(os.lstat(a), os.lstat(b))
    except OSError:
        return False


def _backup(target: str) -> str | None:
    """Keep ``target``'s current entry under a hidden name in its folder; None if there is none.

    A hard link where the file system allows it, so the target never disappears for a
    reader; otherwise (FAT, some network file systems) the entry is renamed aside. A symlink
    is kept as the link, not its target. Raises OSError when neither works (an immutable file).
    """
    if not os.path.lexists(target):
        return None
    backup = os.path.join(os.path.dirname(os.path.abspath(target)), backup_name())
    try:
        os.link(target, backup, follow_symlinks=False)
    except (OSError, NotImplementedError):  # NotImplementedError: no linkat, so no linking a symlink itself
        os.rename(target, backup)
    return backup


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
