"""Atomic output: a run stopped half-way leaves no partial file and no temporary file.

Real runs are interrupted with SIGINT and SIGTERM while they are writing (a CSV of half a
million rows, a GIF of 2000 frames): the test waits until the temporary file
``.wheelsim-*.tmp`` has bytes in it, then sends the signal. Afterwards the directory
holds exactly what it held before, byte for byte. Unit tests interrupt
:func:`wheelsim.output.atomic.atomic_file` mid-write with KeyboardInterrupt and SystemExit.
"""

from __future__ import annotations

import errno
import fcntl
import os
import signal
import stat
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS, ROOT, SCRIPT
from wheelsim.errors import OutputError
from wheelsim.output.atomic import TEMP_PREFIX, atomic_file

BEFORE = b"t,x,y\n0,0,0\n# an earlier run's file: it must survive an interrupted one\n"
MECANUM = str(ROBOTS / "mecanum.yaml")


def _temporaries(directory: Path) -> list[Path]:
    return sorted(p for p in directory.iterdir() if p.name.startswith(TEMP_PREFIX))


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


def _default_sigint() -> None:  # a child of a shell's background job may inherit SIGINT ignored
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _gif_under_way(temporaries: list[Path]) -> bool:
    """A run's PNG is complete in its set's temporary file and a GIF's temporary has data."""
    sizes = {p.name: p.stat().st_size for p in temporaries if p.exists()}
    return any(n.endswith(".tmp.png") and s for n, s in sizes.items()) and \
        any(n.endswith(".tmp") and s for n, s in sizes.items())


def interrupt_while_writing(args: list[str], directory: Path, sig: int, timeout: float = 60,
                            gif_only: bool = False) -> subprocess.CompletedProcess:
    """Start ``wheelsim ARGS``, wait until a temporary file in ``directory`` has data, send ``sig``.

    With ``gif_only``: wait until the run's CSV and PNG are complete and its GIF is being written.
    """
    proc = subprocess.Popen([str(SCRIPT), *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    deadline = time.monotonic() + timeout
    try:
        while True:
            if proc.poll() is not None:
                out, err = proc.communicate()
                pytest.fail(f"wheelsim finished (exit {proc.returncode}) before it could be interrupted: {err}")
            try:
                temporaries = _temporaries(directory) if directory.exists() else []
                if _gif_under_way(temporaries) if gif_only else any(p.stat().st_size > 0 for p in temporaries):
                    break
            except FileNotFoundError:  # renamed while we looked
                pass
            if time.monotonic() > deadline:
                pytest.fail("no temporary file appeared")
            time.sleep(0.005)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _assert_interrupted_cleanly(result: subprocess.CompletedProcess, directory: Path,
                                before: dict[str, bytes]) -> None:
    assert result.returncode != 0, "the run was interrupted, so it must not report success"
    assert "Traceback" not in result.stderr, result.stderr
    assert _temporaries(directory) == []
    assert _snapshot(directory) == before, "files changed: " + ", ".join(sorted(set(_snapshot(directory)) ^ set(before)))


SIGNALS = [pytest.param(signal.SIGINT, id="SIGINT"), pytest.param(signal.SIGTERM, id="SIGTERM")]


@pytest.mark.parametrize("sig", SIGNALS)
def test_interrupted_run_leaves_no_partial_csv(sig: int, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "mecanum.csv").write_bytes(BEFORE)
    (out / "notes.txt").write_bytes(b"unrelated\n")
    before = _snapshot(out)
    result = interrupt_while_writing(
        ["run", MECANUM, "--omega", "1.5,-1,1.5,-1", "--duration", "5000", "--dt", "0.01", "--out", str(out),
         "--no-png", "--no-gif"],
        out, sig)
    _assert_interrupted_cleanly(result, out, before)


@pytest.mark.parametrize("sig", SIGNALS)
def test_interrupted_gif_leaves_no_partial_file(sig: int, tmp_path: Path) -> None:
    csv = tmp_path / "run.csv"
    made = subprocess.run([str(SCRIPT), "run", MECANUM, "--omega", "1.5,-1,1.5,-1", "--duration", "200",
                           "--csv", str(csv), "--no-png", "--no-gif"], capture_output=True, text=True, cwd=ROOT)
    assert made.returncode == 0, made.stderr
    gifs = tmp_path / "gifs"
    gifs.mkdir()
    (gifs / "run.gif").write_bytes(b"GIF89a an earlier, complete animation\n")
    before = _snapshot(gifs)
    result = interrupt_while_writing(
        ["animate", str(csv), "--robot", MECANUM, "--max-frames", "2000", "--gif", str(gifs / "run.gif")], gifs, sig)
    _assert_interrupted_cleanly(result, gifs, before)


@pytest.mark.parametrize("sig", SIGNALS)
def test_interrupted_run_gif_leaves_no_partial_file(sig: int, tmp_path: Path) -> None:
    """run writes its CSV (elsewhere), then the GIF: stopped mid-GIF, the GIF's directory is as before."""
    gifs = tmp_path / "gifs"
    gifs.mkdir()
    (gifs / "mecanum.gif").write_bytes(b"GIF89a an earlier, complete animation\n")
    before = _snapshot(gifs)
    result = interrupt_while_writing(
        ["run", MECANUM, "--omega", "1.5,-1,1.5,-1", "--duration", "200", "--csv", str(tmp_path / "run.csv"),
         "--no-png", "--max-frames", "2000", "--gif", str(gifs / "mecanum.gif")], gifs, sig)
    _assert_interrupted_cleanly(result, gifs, before)


# -------------------------------------------------------------------------------------
# atomic_file itself


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit, ValueError])
def test_atomic_file_interrupted_mid_write_keeps_old_file(exc: type[BaseException], tmp_path: Path) -> None:
    target = tmp_path / "result.csv"
    target.write_bytes(BEFORE)
    with pytest.raises(exc):
        with atomic_file(str(target), "w") as f:
            f.write("t,x,y\n" * 10_000)
            f.flush()
            assert len(_temporaries(tmp_path)) == 1, "the data goes to a temporary file beside the target"
            raise exc()
    assert target.read_bytes() == BEFORE
    assert _temporaries(tmp_path) == []


def test_atomic_file_interrupted_leaves_no_new_file(tmp_path: Path) -> None:
    target = tmp_path / "new.gif"
    with pytest.raises(KeyboardInterrupt):
        with atomic_file(str(target), "wb") as f:
            f.write(b"GIF89a")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_atomic_file_replaces_only_when_complete(tmp_path: Path) -> None:
    target = tmp_path / "result.csv"
    target.write_bytes(BEFORE)
    with atomic_file(str(target), "w") as f:
        f.write("new\n")
        assert target.read_bytes() == BEFORE, "the old file stays until the new one is complete"
    assert target.read_text() == "new\n"
    assert _temporaries(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask, "permissions as a plain open() would give"


def test_atomic_file_refuses_unwritable_places(tmp_path: Path) -> None:
    (tmp_path / "file").write_bytes(b"x")
    with pytest.raises(OutputError):
        with atomic_file(str(tmp_path), "w"):
            pass
    for place in [tmp_path / "file" / "out.csv", tmp_path / "missing" / "out.csv", Path("/proc/wheelsim.csv")]:
        with pytest.raises(OutputError) as info:
            with atomic_file(str(place), "w"):
                pass
        assert info.value.source == str(place)
    assert (tmp_path / "file").read_bytes() == b"x"


def test_atomic_file_disk_full_is_an_output_error(tmp_path: Path) -> None:
    target = tmp_path / "result.csv"
    target.write_bytes(BEFORE)
    with pytest.raises(OutputError) as info:
        with atomic_file(str(target), "w") as f:
            f.write("half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert "No space left" in str(info.value) and info.value.source == str(target)
    assert target.read_bytes() == BEFORE
    assert _temporaries(tmp_path) == []


def test_atomic_file_writes_into_a_pipe_without_replacing_it(tmp_path: Path) -> None:
    """A FIFO (like /dev/null, a device) is written into; renaming over it would destroy it."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        with atomic_file(str(fifo), "w") as f:
            f.write("t,x\n")
        assert os.read(reader, 100) == b"t,x\n"
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert _temporaries(tmp_path) == []


def test_atomic_file_replaces_a_symlink_not_its_target(tmp_path: Path) -> None:
    """A link planted at an output path is replaced by the new file; what it points at is
    left as it was, mode included (issue 10, defect 4)."""
    (tmp_path / "real.csv").write_bytes(BEFORE)
    os.chmod(tmp_path / "real.csv", 0o600)
    (tmp_path / "link.csv").symlink_to(tmp_path / "real.csv")
    with atomic_file(str(tmp_path / "link.csv"), "w") as f:
        f.write("new\n")
    assert not (tmp_path / "link.csv").is_symlink()
    assert (tmp_path / "link.csv").read_text() == "new\n"
    assert (tmp_path / "real.csv").read_bytes() == BEFORE
    assert stat.S_IMODE((tmp_path / "real.csv").stat().st_mode) == 0o600
    assert stat.S_IMODE((tmp_path / "link.csv").stat().st_mode) == 0o600, "not wider than the file the link showed"


def test_atomic_file_does_not_widen_a_replaced_files_mode(tmp_path: Path) -> None:
    target = tmp_path / "private.csv"
    target.write_bytes(BEFORE)
    os.chmod(target, 0o600)
    with atomic_file(str(target), "w") as f:
        f.write("new\n")
    assert stat.S_IMODE(target.stat().st_mode) == 0o600


# -------------------------------------------------------------------------------------
# signals while a set is put in place (probe, section 2)

def _waiting_for_a_lock(pid: int) -> bool:
    """Whether process ``pid`` is blocked in flock (Linux lists waiters in /proc/locks as ``->``)."""
    with open("/proc/locks") as locks:
        return any(line.split()[1] == "->" and line.split()[5] == str(pid) for line in locks
                   if len(line.split()) > 5)


@pytest.mark.parametrize("second", [None, signal.SIGTERM], ids=["SIGINT", "SIGINT-then-SIGTERM"])
def test_a_run_waiting_for_the_folders_lock_can_be_interrupted(second: int | None, tmp_path: Path) -> None:
    """Another run holds the folder's lock: SIGINT ends the waiting run at once (not when the
    lock is freed), with the previous files unchanged and saying so; a SIGTERM right after it
    changes neither the message nor the exit code, and prints no traceback."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "mecanum.csv").write_bytes(BEFORE)
    before = _snapshot(out)
    fd = os.open(out, os.O_RDONLY | os.O_DIRECTORY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # another run committing into the same folder
    proc = subprocess.Popen([str(SCRIPT), "run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--out", str(out),
                             "--no-gif"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    try:
        deadline = time.monotonic() + 60
        while not _waiting_for_a_lock(proc.pid):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the run never waited for the lock"
            time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        if second is not None:
            time.sleep(0.05)
            proc.send_signal(second)
        out_text, err = proc.communicate(timeout=5)  # the lock is still held: only an interruptible wait ends
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        os.close(fd)
    assert proc.returncode == 130, err
    assert err.splitlines() == ["wheelsim: interrupted (SIGINT); nothing was written, the previous files are unchanged"]
    assert "wrote:" not in out_text
    assert _snapshot(out) == before


def _signals_at_the_first_rename(monkeypatch: pytest.MonkeyPatch, target: Path, *signals: int) -> None:
    """When the set renames ``target`` into place, send this thread ``signals`` (held back there)."""
    import threading

    import wheelsim.output.outputset as outputset

    real = os.replace

    def replace(src: str, dst: str) -> None:
        if os.fspath(dst) == str(target):
            for sig in signals:
                signal.pthread_kill(threading.get_ident(), sig)
        real(src, dst)

    monkeypatch.setattr(outputset.os, "replace", replace)


@pytest.fixture
def own_handlers() -> Iterator[None]:
    """main() installs its handlers in this process: put pytest's back afterwards."""
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    yield
    for sig, handler in saved.items():
        signal.signal(sig, handler)


@pytest.mark.parametrize("signals", [(signal.SIGINT,), (signal.SIGTERM,), (signal.SIGINT, signal.SIGTERM)],
                         ids=["SIGINT", "SIGTERM", "SIGINT-and-SIGTERM"])
def test_a_signal_during_the_renames_reports_the_files_written(
        signals: tuple[int, ...], tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch, own_handlers: None) -> None:
    """Held back until the whole set is in place, the signal then ends the run: it says which
    files it wrote (not "nothing was written"), exits 128 + the first signal, one line, no traceback."""
    from tests.cli_helpers import run_main

    out = tmp_path / "out"
    out.mkdir()
    (out / "mecanum.csv").write_bytes(BEFORE)
    _signals_at_the_first_rename(monkeypatch, out / "mecanum.csv", *signals)
    code, stdout, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--out", str(out),
                                  "--no-gif"], capsys)
    name = signal.Signals(signals[0]).name
    assert code == 128 + signals[0], err
    assert err.splitlines() == [f"wheelsim: interrupted ({name}) after writing {out / 'mecanum.csv'}, "
                                f"{out / 'mecanum.png'}"], err
    assert (out / "mecanum.csv").read_bytes() != BEFORE and (out / "mecanum.png").exists()
    assert sorted(p.name for p in out.iterdir()) == ["mecanum.csv", "mecanum.png"]


def test_in_process_runs_give_the_test_session_its_signal_handlers_back(capsys: pytest.CaptureFixture[str]) -> None:
    """main() leaves handlers that ignore late signals; run_main puts pytest's back (Ctrl-C works)."""
    from tests.cli_helpers import run_main

    before = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    assert run_main(["schema"], capsys)[0] == 0
    assert {sig: signal.getsignal(sig) for sig in before} == before
