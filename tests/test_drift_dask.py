"""drift on Dask: a real dask.distributed LocalCluster (2 worker processes) gives the very
numbers of the in-process run; without dask the command says how to install it."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROBOTS
from tests.test_drift import DIFF
from tests.test_odometry_inputs import assert_refused, run_main
from wheelsim.odometry.distribute import run_study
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
