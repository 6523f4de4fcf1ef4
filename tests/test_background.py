"""Pictures drawn in a second process while the CSV is written (wheelsim/cli/background.py)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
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
