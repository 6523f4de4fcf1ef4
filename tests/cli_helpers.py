"""Running the installed ``wheelsim`` script as a user would, for the CLI tests."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"
SCRIPT = Path(sys.executable).parent / "wheelsim"


def wheelsim(*args: str, cwd: Path | str = ROOT, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run ``wheelsim ARGS`` (the console script installed beside this Python)."""
    assert SCRIPT.exists(), f"no console script {SCRIPT}: install the project (make test does) before its CLI tests"
    env = {**os.environ, "COLUMNS": "100", "PYTHONHASHSEED": "0"}
    return subprocess.run([str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def assert_clean_refusal(result: subprocess.CompletedProcess[str], code: int = 1, *needles: str) -> None:
    """Exit ``code``, one line on stderr containing every needle, no traceback, nothing on stdout."""
    assert result.returncode == code, (result.returncode, result.stderr)
    assert "Traceback" not in result.stderr, result.stderr
    if code == 1:
        lines = [line for line in result.stderr.splitlines() if line.strip() and "warning:" not in line]
        assert len(lines) == 1, result.stderr
        assert lines[0].startswith("wheelsim: error: "), lines[0]
        for needle in needles:
            assert needle in lines[0], (needle, lines[0])


def run_main(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``wheelsim ARGS`` in-process, no interpreter start-up: (exit code, stdout, stderr).
    Exceptions other than SystemExit propagate (a traceback fails the test that sees it)."""
    from wheelsim.cli import main

    # main() installs its own handlers, which ignore signals once it has finished: put the
    # test session's back, or a Ctrl-C of pytest would be ignored after the first such test
    caught = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    before = {sig: signal.getsignal(sig) for sig in caught}
    code: Any = 0
    try:
        main(args)
    except SystemExit as exc:
        code = exc.code
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)
    out, err = capsys.readouterr()
    return int(code or 0), out, err
