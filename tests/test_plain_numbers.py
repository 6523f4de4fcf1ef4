"""Numbers in CSV files and option lists are plain ASCII numbers, never guessed.

Python's float() also reads "1_0" as 10 (digit-group underscores) and digits of other
scripts ("\u0661" Arabic-Indic one, "\uff11" full-width one); no file or option of wheelsim
means those as numbers, so every reader refuses them, naming the file, line and column.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS, run_main
from tests.test_odometry_inputs import assert_refused
from wheelsim.errors import LogFileError, PathFileError, ScheduleError, TrajectoryFileError
from wheelsim.model.robotfile import load_robot
from wheelsim.model.textfile import is_number, number

NOT_PLAIN = ["1_0", "\u0661", "\uff11", "2\u00b3"]


@pytest.mark.parametrize("cell, value", [("1", 1.0), ("-2.5e3", -2500.0), (".5", 0.5), ("5.", 5.0), (" 7 ", 7.0),
                                         ("+1E-3", 1e-3)])
def test_plain_numbers_are_read(cell: str, value: float) -> None:
    assert number(cell) == value and is_number(cell)


@pytest.mark.parametrize("cell", NOT_PLAIN + ["", "1,0", "0x10", "one"])
def test_what_float_would_guess_is_not_a_number(cell: str) -> None:
    assert not is_number(cell)
    with pytest.raises(ValueError):
        number(cell)


@pytest.mark.parametrize("cell", NOT_PLAIN)
def test_option_lists_refuse_them(cell: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["run", str(ROBOTS / "mecanum.yaml"), "--twist", f"{cell},0,0", "--no-png", "--no-gif",
                               "--out", str(tmp_path)], capsys)
    assert_refused(code, out, err, "--twist", "value 1", "not a number")


@pytest.mark.parametrize("cell", NOT_PLAIN)
def test_every_csv_reader_refuses_them(cell: str, tmp_path: Path) -> None:
    import wheelsim
    from wheelsim.follow.path import load_path
    from wheelsim.odometry.logfile import read_log
    from wheelsim.simulation.schedule_files import load_schedule

    robot = load_robot(ROBOTS / "differential.yaml")
    files = {
        "schedule.csv": ("t,left,right\n0,1,1\n1,{c},1\n", lambda p: load_schedule(p), ScheduleError, ":3: left:"),
        "log.csv": ("t,angle_left,angle_right\n0,0,0\n1,{c},1\n", lambda p: read_log(p, robot), LogFileError,
                    ":3: angle_left:"),
        "path.csv": ("x,y\n0,0\n{c},1\n", lambda p: load_path(p), PathFileError, ":3:"),
        "run.csv": ("t,x,y,psi,u,v,r,omega_left,omega_right\n0,0,0,0,0,0,0,1,1\n0.1,{c},0,0,0,0,0,1,1\n",
                    lambda p: wheelsim.read_csv(p), TrajectoryFileError, ":3:"),
    }
    for name, (text, read, error, where) in files.items():
        path = tmp_path / name
        path.write_text(text.format(c=cell), encoding="utf-8")
        with pytest.raises(error) as caught:
            read(path)
        assert f"{name}{where}" in str(caught.value) and "not a number" in str(caught.value), (name, str(caught.value))
        path.write_text(text.format(c="1"), encoding="utf-8")
        read(path)  # the same file with a plain 1 reads
