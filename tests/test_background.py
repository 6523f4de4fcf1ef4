"""Pictures drawn in a second process while the CSV is written (wheelsim/cli/background.py)."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
import time
import weakref
from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS, ROOT
from wheelsim.cli.background import Background
from wheelsim.errors import OutputError


def _pid_writer(path: str) -> None:
    Path(path).write_text(str(os.getpid()))
    print("wheelsim: note: from the child", file=sys.stderr)


def test_writers_run_in_another_process_and_their_stderr_is_replayed(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "pid.txt"
    child = Background([(_pid_writer, str(target))])
    child.finish()
    assert int(target.read_text()) not in (os.getpid(), 0)
    assert capsys.readouterr().err == "wheelsim: note: from the child\n"


def _refuses(path: str) -> None:
    raise OutputError("cannot draw the run", source=path, hint="--no-png")


def _crashes(path: str) -> None:
    raise ZeroDivisionError("a bug")


def test_a_childs_error_is_raised_here_as_itself_and_a_crash_as_its_traceback(tmp_path: Path) -> None:
    child = Background([(_refuses, str(tmp_path / "a.png"))])
    with pytest.raises(OutputError) as caught:
        child.finish()
    assert caught.value.source == str(tmp_path / "a.png") and caught.value.hint == "--no-png"
    child = Background([(_crashes, str(tmp_path / "b.png"))])
    with pytest.raises(RuntimeError, match="ZeroDivisionError: a bug"):
        child.finish()


def _slow(path: str) -> None:
    with open(path + ".partial", "w") as f:
        try:
            f.write("x")
            time.sleep(30)
        finally:  # what an atomic file does on the way out
            os.unlink(path + ".partial")


def test_stop_lets_the_child_remove_its_temporaries(tmp_path: Path) -> None:
    target = tmp_path / "c.gif"
    child = Background([(_slow, str(target))])
    partial = Path(str(target) + ".partial")
    for _ in range(400):
        if partial.exists():
            break
        time.sleep(0.01)
    assert partial.exists()
    child.stop()
    assert not partial.exists()
    child.stop()  # a second stop (or one after finish) does nothing


def _freeze_count(path: str) -> None:
    Path(path).write_text(str(gc.get_freeze_count()))


def test_objects_are_frozen_while_the_child_lives_and_thawed_after(tmp_path: Path) -> None:
    """Frozen, no collection in either process walks (and so copies) the pages they share;
    once the child is collected, or stopped, this process's objects are collected again."""
    assert gc.get_freeze_count() == 0
    child = Background([(_freeze_count, str(tmp_path / "count"))])
    assert gc.get_freeze_count() > 0
    child.finish()
    assert gc.get_freeze_count() == 0
    assert int((tmp_path / "count").read_text()) > 0  # the child drew with them frozen too
    child = Background([(_slow, str(tmp_path / "slow.gif"))])
    assert gc.get_freeze_count() > 0
    child.stop()
    assert gc.get_freeze_count() == 0


def _rss() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _big_block_returned(path: str) -> None:
    import numpy as np

    column = np.ones(2 << 20)  # 16 MB, like a column of a long run; glibc's default would
    del column                 # now cut blocks up to 16 MB from the heap and keep them
    before = _rss()
    block = np.ones(1 << 19)  # 4 MB, like a picture's buffer
    held = _rss() - before
    del block
    Path(path).write_text(f"{held} {_rss() - before}")


FRESH = """
import sys
from tests.test_background import _big_block_returned, _rss
from wheelsim.cli.background import Background
if sys.argv[2] == "trim":
    blocks = [bytes(64 << 10) for _ in range(320)]  # 20 MB cut from the heap (each under glibc's 128 KiB)
    del blocks[:-1]  # freed, but held by the process: the last block keeps them from the heap's top
before = _rss()
child = Background([(_big_block_returned, sys.argv[1])])
print(before - _rss())
_big_block_returned(sys.argv[1] + ".parent")
child.finish()
"""


def _fresh(*args: str) -> str:
    """Run FRESH in a new process (this one's malloc was set by the children forked before)."""
    return subprocess.run([sys.executable, "-c", FRESH, *args], cwd=ROOT, check=True, timeout=60,
                          capture_output=True, text=True).stdout


def test_large_blocks_go_back_to_the_system_when_freed_in_both_processes(tmp_path: Path) -> None:
    """After the fork, a block of 4 MB (the CSV's, a picture's buffer) is returned when freed,
    in the child and here, even after a 16 MB one was (glibc's default would then keep it)."""
    _fresh(str(tmp_path / "rss"), "blocks")
    for name in ("rss", "rss.parent"):
        held, left = (int(v) for v in (tmp_path / name).read_text().split())
        assert held >= 3 << 20, name  # it was there (touched) while in use
        assert left < 1 << 20, name   # and no longer once freed


def test_the_heaps_free_pages_are_given_back_before_the_fork(tmp_path: Path) -> None:
    assert int(_fresh(str(tmp_path / "rss"), "trim")) > 10 << 20  # most of the 20 MB


_CYCLES: list[weakref.ref[object]] = []


class _Node:
    me: object


def _leave_a_cycle(path: str) -> None:
    node = _Node()
    node.me = node  # a figure is such a cycle: only the collector frees it
    _CYCLES.append(weakref.ref(node))


def _cycle_gone(path: str) -> None:
    Path(path).write_text(str(_CYCLES[-1]() is None))


def test_a_pictures_garbage_is_collected_before_the_next_is_drawn(tmp_path: Path) -> None:
    child = Background([(_leave_a_cycle, str(tmp_path / "a")), (_cycle_gone, str(tmp_path / "b"))])
    child.finish()
    assert (tmp_path / "b").read_text() == "True"


PROBE = """
import sys
from wheelsim.cli import background, main
made = []
original = background.Background.__init__
def counting(self, writers):
    made.append(len(writers))
    original(self, writers)
background.Background.__init__ = counting
try:
    main(sys.argv[1:])
except SystemExit as exc:
    assert not exc.code, exc.code
print(made, file=sys.stderr)
"""


def test_run_draws_beside_the_csv_and_the_files_are_the_sequential_ones(tmp_path: Path) -> None:
    """One run with CSV, PNG and GIF forks one child for the two pictures; the same run without
    the CSV writes them one after the other here: the pictures are the same bytes, the CSV
    the bytes of a run without pictures, and the notes the same lines."""
    args = ["run", str(ROBOTS / "mecanum.yaml"), "--omega", "1.5,-1,1.5,-1", "--duration", "61", "--dt", "0.1"]

    def run(out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-c", PROBE, *args, "--out", str(out), *extra], cwd=ROOT,
                              capture_output=True, text=True, timeout=120, check=True)

    both = run(tmp_path / "both")
    assert both.stderr.splitlines()[-1] == "[2]", both.stderr
    pictures = run(tmp_path / "pictures", "--no-csv")
    table = run(tmp_path / "table", "--no-png", "--no-gif")
    assert pictures.stderr.splitlines()[-1] == "[]" and table.stderr.splitlines()[-1] == "[]"
    for name in ("mecanum.png", "mecanum.gif"):
        assert (tmp_path / "both" / name).read_bytes() == (tmp_path / "pictures" / name).read_bytes(), name
    assert (tmp_path / "both" / "mecanum.csv").read_bytes() == (tmp_path / "table" / "mecanum.csv").read_bytes()
    notes = [line for line in both.stderr.splitlines() if "note:" in line]
    assert notes and notes == [line for line in pictures.stderr.splitlines() if "note:" in line]


ORPHAN = """
import time
from wheelsim.cli.background import Background

def _sleepy(path):
    time.sleep(30)

child = Background([(_sleepy, "unused")])
print(child.pid, flush=True)
time.sleep(30)
"""


def _ended(pid: int) -> bool:
    """Whether process ``pid`` is gone or a zombie (dead, not yet reaped by its new parent)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


def test_the_picture_process_ends_with_a_killed_parent() -> None:
    """SIGKILL of the run (no handler runs, nothing stops the child): the kernel ends its
    picture process too, at once, instead of leaving it drawing with parent pid 1."""
    parent = subprocess.Popen([sys.executable, "-c", ORPHAN], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    pid = int(parent.stdout.readline())
    try:
        assert not _ended(pid), "the child should be drawing (sleeping) now"
        parent.kill()
        parent.wait(10)
        deadline = time.monotonic() + 3
        while not _ended(pid) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _ended(pid), "the picture process outlived its SIGKILLed parent"
    finally:
        parent.stdout.close()
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        if not _ended(pid):
            os.kill(pid, signal.SIGKILL)
