"""drift on Dask: a real dask.distributed LocalCluster (2 worker processes) gives the very
numbers of the in-process run; without dask the command says how to install it."""

from __future__ import annotations

import contextlib
import socket
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS
from tests.test_drift import DIFF
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim.errors import OptionError
from wheelsim.odometry.distribute import _connect, run_study
from wheelsim.odometry.drift import Study
from wheelsim.odometry.errorfile import parse_errors


def test_local_cluster_gives_the_in_process_numbers() -> None:
    import distributed  # noqa: F401  (wheelsim[dask] is in the test extras: missing, this fails, it never skips)

    tol = parse_errors("slip: {k: 1.0e-4}\nencoders: {ticks_per_rev: 1024, noise: 0.5}\n"
                       "wheels: {all: {a: 0.0005, dy: 0.002}}\n").resolve(DIFF)
    study = Study(DIFF, tol, 9, np.tile([0.2, 0.25], (50, 1)), 0.02)
    runs = 3500  # four blocks, the last one short: chunks of unequal size
    here = run_study(study, runs)
    there = run_study(study, runs, workers=2)
    assert there.count == runs
    for name in ("error_mean", "error_m2", "odometry_mean", "final_truth", "final_odometry"):
        assert np.array_equal(getattr(here, name), getattr(there, name)), name


def test_without_dask_the_command_says_how_to_install_it(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # `import distributed` raises ImportError
    errors = tmp_path / "errors.yaml"
    errors.write_text("slip: {k: 1.0e-4}\n")
    code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--omega", "1,1",
                               "--runs", "10", "--workers", "2", "--out", str(tmp_path / "out")], capsys)
    assert_refused(code, out, err, "--workers", "dask", "pip install 'wheelsim[dask]'")


class _Server:
    """A TCP server on localhost that is not Dask: it answers every connection with ``reply``
    (an HTTP error), or with nothing while holding it open (``reply`` None)."""

    def __init__(self, reply: bytes | None) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.reply, self.held = reply, []  # type: tuple[bytes | None, list[socket.socket]]
        threading.Thread(target=self._serve, daemon=True).start()

    @property
    def address(self) -> str:
        return f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"

    def _serve(self) -> None:
        with contextlib.suppress(OSError):
            while True:
                conn, _ = self.sock.accept()
                if self.reply is None:
                    self.held.append(conn)
                else:
                    conn.sendall(self.reply)
                    conn.close()

    def close(self) -> None:
        self.sock.close()
        for conn in self.held:
            conn.close()


def test_a_server_that_is_not_dask_is_refused_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Its reply read as a frame length had asked for 3 EiB (a traceback); now one line naming --scheduler."""
    server = _Server(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
    try:
        errors = tmp_path / "errors.yaml"
        errors.write_text("slip: {k: 1.0e-4}\n")
        code, out, err = run_main(["drift", str(ROBOTS / "differential.yaml"), "--errors", str(errors), "--omega",
                                   "1,1", "--runs", "10", "--no-png", "--out", str(tmp_path / "out"),
                                   "--scheduler", server.address], capsys)
        assert_refused(code, out, err, "--scheduler", server.address, "not Dask's protocol")
        assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())
    finally:
        server.close()


def test_a_silent_server_is_given_up_on_after_the_handshake_deadline() -> None:
    """A server that accepts and says nothing (any HTTP server) had hung the study for ever."""
    import distributed

    server = _Server(None)
    try:
        start = time.monotonic()
        with pytest.raises(OptionError, match="no Dask handshake within 3 s") as info:
            _connect(distributed, server.address, seconds=1.0)
        assert info.value.source == "scheduler" and time.monotonic() - start < 10
    finally:
        server.close()
