"""Pictures drawn in a second process while the first writes the CSV (two cores, one run).

A long run's CSV (formatting numbers) and its pictures (matplotlib, a GIF's frames) each
take about a second at 600,000 steps, and neither needs the other: drawn side by side they
cost the longer of the two instead of the sum. The child is a ``fork`` of this process, so
it reads the Trajectory's arrays where they are (copy-on-write, nothing pickled or copied);
it writes only into the output set's temporary files, which this process already made and
will commit or remove. Its stderr (notes, warnings) is kept and replayed here when it ends,
so the order of a run's messages does not depend on which process finished first; its
progress bars are off (its stderr is not a terminal).

Used only where it is safe and useful: ``os.fork`` exists, there are two or more CPUs, and
this process runs a single thread (forking a threaded process can leave a lock held in the
child). Otherwise the outputs are written one after the other, as before.

Memory (issue 10 asks the run with pictures for at most 1.5x the peak of the run without):
the two processes share every page of the fork until one of them writes to it, and each
page written is then held twice. So, before forking, the free pages of the C heap are given
back (``malloc_trim``) and the Python objects are frozen (``gc.freeze``: no collection in
either process walks them, so none of their pages is copied just to mark them; unfrozen
when the child has been collected). After it, both processes have glibc serve large blocks
(this one from 128 KiB, the child from 1 MiB) from fresh mappings returned when freed
(``mallopt(M_MMAP_THRESHOLD)``; by default the threshold grows with the largest block
freed, a column of the run, and the CSV's and the pictures' buffers would then be cut from
the shared heap and kept resident),
and the child collects between pictures (a matplotlib figure is a reference cycle: without
it the PNG's is still held while the GIF is drawn). Measured with ``bench/bench_outputs.py
--part b``: the 600 s run with pictures 194 MB -> 176 MB (124 MB without them; 198 to 202 MB
before this and the pictures' smaller chunks). What is left is mostly importing matplotlib
(about 34 MB, that only the child does) and its drawing. Where the C library has no
``mallopt`` or ``malloc_trim`` (not glibc) those steps are skipped.
"""

from __future__ import annotations

import gc
import io
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

from ..errors import WheelsimError

Writer = Callable[[str], object]
"""Writes one output to the temporary path it is given."""


def can_fork() -> bool:
    """Whether a second process may draw: fork exists, 2+ CPUs, and no other thread runs here."""
    return hasattr(os, "fork") and (os.cpu_count() or 1) > 1 and threading.active_count() == 1


class Background:
    """Writers run in a forked child; :meth:`finish` waits for it and raises what it raised."""

    def __init__(self, writers: Sequence[tuple[Writer, str]]) -> None:
        sys.stdout.flush()
        sys.stderr.flush()
        read, write = os.pipe()
        parent = os.getpid()
        _malloc("malloc_trim", 0)  # free heap pages shared by the fork would be copied to be reused
        gc.freeze()
        try:
            pid = os.fork()
        except BaseException:
            gc.unfreeze()
            os.close(read)
            os.close(write)
            raise
        if pid == 0:  # the child: never returns
            os.close(read)
            _child(writers, write, parent)
        os.close(write)
        _malloc("mallopt", M_MMAP_THRESHOLD, CSV_MMAP_THRESHOLD)
        self.pid, self._read, self._done = pid, read, False

    def finish(self) -> None:
        """Wait for the child; replay its stderr; re-raise its WheelsimError (or fail loudly)."""
        read, self._read = self._read, -1  # the file object below owns (and closes) it
        with os.fdopen(read, "rb") as pipe:
            data = pipe.read()
        _, status = os.waitpid(self.pid, 0)
        self._done = True
        gc.unfreeze()
        if not data:
            raise RuntimeError(f"the picture process ended without a word (wait status {status})")
        err_text, error, crash = pickle.loads(data)
        if err_text:
            sys.stderr.write(err_text)
            sys.stderr.flush()
        if error is not None:
            raise error
        if crash is not None:  # a bug, not bad input: shown as the traceback it was
            raise RuntimeError(f"drawing the pictures failed in the picture process:\n{crash}")

    def stop(self) -> None:
        """End the child now (this process was interrupted or failed); its files are temporaries
        the output set removes. Nothing to do once :meth:`finish` has collected it."""
        if self._done:
            return
        self._done = True
        gc.unfreeze()
        # not yet collected, so the pid is still the child's; SIGTERM lets it unwind and remove
        # the temporaries its writers made (a GIF is written through its own atomic file)
        os.kill(self.pid, signal.SIGTERM)
        deadline = time.monotonic() + STOP_WAIT
        while os.waitpid(self.pid, os.WNOHANG) == (0, 0):
            if time.monotonic() > deadline:
                os.kill(self.pid, signal.SIGKILL)
                os.waitpid(self.pid, 0)
                break
            time.sleep(0.005)
        if self._read >= 0:
            os.close(self._read)


M_MMAP_THRESHOLD = -3
"""glibc's ``mallopt`` parameter: blocks at least this large are mmapped (malloc.h)."""
CSV_MMAP_THRESHOLD = 128 * 1024
"""This process's, held fixed (fixing it turns off its growth): glibc's own starting value, so
the CSV's blocks of text (about 150 KB) are fresh pages too, not cut from the shared heap."""
PICTURE_MMAP_THRESHOLD = 1 << 20
"""The child's: at 128 KiB it spent 0.14 s more CPU time (a GIF frame's arrays, 230 KB, mapped
and faulted in afresh every frame), at 1 MiB nothing measurable, for the same memory."""


def _libc(name: str) -> Callable[..., int] | None:
    """The C library's function ``name``, or None where it has none (glibc has ``malloc_trim``,
    ``mallopt``; Linux ``prctl``)."""
    import ctypes  # only for a run that forks: ``wheelsim matrix`` starts without it

    try:
        libc = ctypes.CDLL(None)  # this process's own symbols, the C library's among them
    except OSError:  # pragma: no cover - dlopen(NULL) fails on no POSIX system that forks
        return None
    return getattr(libc, name, None)


def _malloc(name: str, *args: int) -> None:
    """Call the C library's ``name(*args)`` if it has one."""
    function = _libc(name)
    if function is not None:
        function(*args)


STOP_WAIT = 5.0
"""Seconds a stopped child has to remove its temporaries before it is killed."""


class _Stopped(BaseException):
    """Raised in the child by a signal: unwinds its writers (removing their temporaries)."""


def _stopped(signum: int, frame: object) -> None:
    raise _Stopped(signum)


PR_SET_PDEATHSIG = 1
"""Linux ``prctl`` option: the signal this process gets when the thread that forked it ends (linux/prctl.h)."""


def _die_with(parent: int) -> None:
    """Have the kernel SIGKILL this child when ``parent`` ends, however it ends (Linux only).

    A parent stopped by SIGINT or SIGTERM stops its child itself (:meth:`Background.stop`);
    a SIGKILLed one cannot, and the child would draw on for seconds with parent pid 1, its
    files never to be committed. Elsewhere (no ``prctl``) nothing is done. The parent forks
    only when it runs a single thread (:func:`can_fork`), and the signal follows the thread.
    """
    prctl = _libc("prctl")
    if prctl is None or prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
        return
    if os.getppid() != parent:  # the parent ended before prctl took effect: no signal will come
        os._exit(1)


def _child(writers: Sequence[tuple[Writer, str]], fd: int, parent: int) -> None:
    status = 0
    try:
        _die_with(parent)
        _malloc("mallopt", M_MMAP_THRESHOLD, PICTURE_MMAP_THRESHOLD)
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, _stopped)  # the parent reports the interruption; the child unwinds and ends
        captured = io.StringIO()
        sys.stdout = sys.stderr = captured
        error: WheelsimError | None = None
        crash: str | None = None
        try:
            for k, (write, path) in enumerate(writers):
                if k:
                    gc.collect()  # the last picture's figure (a cycle), before this one is drawn
                write(path)
        except WheelsimError as exc:
            error = exc
        except Exception:  # noqa: BLE001  (reported to the parent as a traceback, never swallowed)
            crash = traceback.format_exc()
        payload: Any = (captured.getvalue(), error, crash)
        with os.fdopen(fd, "wb") as pipe:
            pipe.write(pickle.dumps(payload))
    except BaseException:  # noqa: BLE001  (anything else: the parent sees an empty pipe and says so)
        status = 1
    finally:
        os._exit(status)
