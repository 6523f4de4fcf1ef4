"""A run's outputs commit as a set (issue 10, part 4 and defects 2 to 5).

- An interrupted (SIGINT, SIGTERM, SIGHUP) or failed run leaves every file of the previous
  run byte for byte as it was, no temporary file, and says so honestly.
- Concurrent runs into one folder leave one run's complete set, never a mix.
- An output path equal to an input or to another output is refused before any work.
- A symlink at an output path is replaced, its target untouched.
- A temporary file of a killed run is removed by the next run into that folder.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from tests.cli_helpers import ROBOTS, ROOT, SCRIPT
from tests.test_bad_inputs import run_main
from tests.test_interrupt import interrupt_while_writing
from wheelsim.errors import OutputError
from wheelsim.output.outputset import OutputSet, clean_stale

MECANUM = str(ROBOTS / "mecanum.yaml")
OLD = {"mecanum.csv": b"t,x,y\n0,0,0\n# the previous run's CSV\n", "mecanum.png": b"\x89PNG previous picture\n",
       "mecanum.gif": b"GIF89a previous animation\n"}


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _previous_run(folder: Path) -> dict[str, bytes]:
    folder.mkdir(exist_ok=True)
    for name, data in OLD.items():
        (folder / name).write_bytes(data)
    return _snapshot(folder)


# --------------------------------------------------------------------------------------
# the set itself

def test_nothing_changes_until_commit_then_everything_does(tmp_path: Path) -> None:
    before = _previous_run(tmp_path)
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png", "gif")}
    with OutputSet(targets) as outs:
        for key in targets:
            Path(outs.temp(key)).write_bytes(b"new " + key.encode())
        assert _snapshot(tmp_path) == {**before, **{Path(outs.temp(k)).name: b"new " + k.encode() for k in targets}}
        written = outs.commit()
    assert written == targets
    assert _snapshot(tmp_path) == {f"mecanum.{k}": b"new " + k.encode() for k in targets}


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), OutputError("disk full")], ids=["interrupt", "error"])
def test_a_set_left_without_commit_changes_nothing(exc: BaseException, tmp_path: Path) -> None:
    before = _previous_run(tmp_path)
    with pytest.raises(type(exc)):
        with OutputSet({k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png", "gif")}) as outs:
            Path(outs.temp("csv")).write_bytes(b"new csv")
            Path(outs.temp("png")).write_bytes(b"new png")
            raise exc
    assert _snapshot(tmp_path) == before


def test_commit_waits_for_another_commit_into_the_folder(tmp_path: Path) -> None:
    """The renames of a set happen under an exclusive flock of the folder."""
    outs = OutputSet({"csv": str(tmp_path / "a.csv"), "png": str(tmp_path / "a.png")})
    Path(outs.temp("csv")).write_bytes(b"csv")
    Path(outs.temp("png")).write_bytes(b"png")
    fd = os.open(tmp_path, os.O_RDONLY | os.O_DIRECTORY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # another run is committing
    done = threading.Event()
    worker = threading.Thread(target=lambda: (outs.commit(), done.set()))
    worker.start()
    time.sleep(0.3)
    assert not done.is_set() and not (tmp_path / "a.csv").exists(), "commit did not wait for the lock"
    os.close(fd)
    worker.join(10)
    assert done.is_set() and (tmp_path / "a.csv").read_bytes() == b"csv"


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path: Path) -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".wheelsim-{dead.pid}-0a1b2c.tmp"
    stale_png = tmp_path / f".wheelsim-{dead.pid}-0a1b2d.tmp.png"
    live = tmp_path / ".wheelsim-1-0a1b2c.tmp"  # pid 1 runs: a concurrent run's file is kept
    unrelated = tmp_path / ".wheelsim-notes.tmp"
    for p in (stale, stale_png, live, unrelated):
        p.write_bytes(b"x")
    assert sorted(clean_stale(str(tmp_path))) == sorted([str(stale), str(stale_png)])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, unrelated.name])


def test_a_run_removes_a_killed_runs_temporary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    out.mkdir()
    killed = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    (out / f".wheelsim-{killed.pid}-deadbeef0000.tmp").write_bytes(b"half a CSV")
    killed.kill()
    killed.wait()
    code, _, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--out", str(out),
                             "--no-png", "--no-gif"], capsys)
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["mecanum.csv"]


# --------------------------------------------------------------------------------------
# paths refused before any work

def _robot_copy(tmp_path: Path) -> Path:
    robot = tmp_path / "mecanum.yaml"
    shutil.copy(MECANUM, robot)
    return robot


@pytest.mark.parametrize("option", ["--csv", "--png", "--gif"])
def test_an_output_cannot_overwrite_the_robot_file(option: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    robot = _robot_copy(tmp_path)
    before = robot.read_bytes()
    code, out, err = run_main(["run", str(robot), "--omega", "1,1,1,1", "--out", str(tmp_path / "out"),
                               option, str(robot)], capsys)
    assert code == 1 and "robot file" in err and "overwrite" in err and "Traceback" not in err, err
    assert robot.read_bytes() == before
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_an_output_cannot_overwrite_the_robot_file_by_another_name(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    robot = _robot_copy(tmp_path)
    (tmp_path / "alias.yaml").symlink_to(robot)
    before = robot.read_bytes()
    for args in (["--csv", str(tmp_path / "sub" / ".." / "mecanum.yaml")], ["--csv", str(robot)]):
        code, _, err = run_main(["run", str(tmp_path / "alias.yaml"), "--omega", "1,1,1,1", "--no-png", "--no-gif",
                                 "--out", str(tmp_path), *args], capsys)
        assert code == 1 and "robot file" in err, err
    assert robot.read_bytes() == before


def test_an_output_cannot_overwrite_the_schedule(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    schedule = tmp_path / "plan.yaml"
    schedule.write_text("- {duration: 1, omega: [1, 1, 1, 1]}\n")
    before = schedule.read_bytes()
    code, _, err = run_main(["run", MECANUM, "--schedule", str(schedule), "--out", str(tmp_path),
                             "--gif", str(schedule)], capsys)
    assert code == 1 and "schedule" in err, err
    assert schedule.read_bytes() == before


def test_two_outputs_cannot_share_a_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--csv", str(tmp_path / "p"),
                               "--png", str(tmp_path / "p"), "--no-gif"], capsys)
    assert code == 1 and "both the CSV and the PNG" in err, err
    assert out == "" and list(tmp_path.iterdir()) == []


def test_info_and_plot_cannot_overwrite_their_inputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = _robot_copy(tmp_path)
    before = robot.read_bytes()
    code, _, err = run_main(["info", str(robot), "--png", str(robot)], capsys)
    assert code == 1 and "robot file" in err, err
    assert robot.read_bytes() == before
    csv = tmp_path / "run.csv"
    code, _, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--csv", str(csv),
                             "--no-png", "--no-gif"], capsys)
    assert code == 0, err
    data = csv.read_bytes()
    for command, option in (("plot", "--png"), ("animate", "--gif")):
        code, _, err = run_main([command, str(csv), "--robot", MECANUM, option, str(csv)], capsys)
        assert code == 1 and "would overwrite the CSV" in err, err
        assert csv.read_bytes() == data


def test_a_symlink_at_an_output_is_replaced_not_followed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_bytes(b"not a CSV; the link's target must survive\n")
    os.chmod(secret, 0o600)
    out = tmp_path / "out"
    out.mkdir()
    (out / "mecanum.csv").symlink_to(secret)
    code, _, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--out", str(out),
                             "--no-png", "--no-gif"], capsys)
    assert code == 0, err
    assert secret.read_bytes() == b"not a CSV; the link's target must survive\n"
    assert stat.S_IMODE(secret.stat().st_mode) == 0o600
    link = out / "mecanum.csv"
    assert not link.is_symlink() and link.read_text().startswith("t,x,y,psi")
    assert stat.S_IMODE(link.stat().st_mode) == 0o600, "not wider than the file the link showed"


# --------------------------------------------------------------------------------------
# interrupted and failed runs

SIGNALS = [pytest.param(signal.SIGINT, id="SIGINT"), pytest.param(signal.SIGHUP, id="SIGHUP")]


@pytest.mark.parametrize("sig", SIGNALS)
def test_interrupted_during_the_gif_the_previous_set_survives(sig: int, tmp_path: Path) -> None:
    """The CSV and PNG are complete (in temporary files) when the GIF is interrupted: none is kept."""
    out = tmp_path / "out"
    before = _previous_run(out)
    result = interrupt_while_writing(["run", MECANUM, "--omega", "1.5,-1,1.5,-1", "--duration", "60", "--out",
                                      str(out), "--max-frames", "600"], out, sig, gif_only=True)
    assert result.returncode == 128 + sig, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    assert "nothing was written, the previous files are unchanged" in result.stderr, result.stderr
    assert _snapshot(out) == before


def test_a_run_failing_at_the_gif_keeps_the_previous_set(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    import wheelsim.pictures.animate as animate

    def full_disk(traj: Any, robot: Any, path: str, **options: Any) -> None:
        with open(path, "wb") as f:
            f.write(b"GIF89a half")
        raise OutputError("cannot write: No space left on device", source=path)

    monkeypatch.setattr(animate, "write_gif", full_disk)
    out = tmp_path / "out"
    before = _previous_run(out)
    code, stdout, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--out", str(out)], capsys)
    assert code == 1 and "No space left" in err and stdout == "", err
    assert _snapshot(out) == before


def test_concurrent_runs_into_one_folder_never_mix(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Each run alone gives a reference set; two at once into one folder leave exactly one of them."""
    speeds = ["1.5,-1.5,1.5,-1.5", "1,1,1,1"]
    common = ["--duration", "1", "--max-frames", "4", "--no-png"]
    refs = []
    for i, omega in enumerate(speeds):
        code, _, err = run_main(["run", MECANUM, "--omega", omega, *common, "--out", str(tmp_path / f"ref{i}")], capsys)
        assert code == 0, err
        refs.append(_snapshot(tmp_path / f"ref{i}"))
    assert refs[0] != refs[1]
    shared = tmp_path / "shared"
    command = [str(SCRIPT)] if SCRIPT.exists() else [sys.executable, "-m", "wheelsim"]
    procs = [subprocess.Popen(command + ["run", MECANUM, "--omega", omega, *common, "--out", str(shared)],
                              cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for omega in speeds]
    for proc in procs:
        assert proc.wait(120) == 0, proc.stderr.read() if proc.stderr else ""
        if proc.stderr:
            proc.stderr.close()
    assert _snapshot(shared) in refs


STARTUP_BOMB = """
import os, signal, sys

TARGET = sys.argv[1]

class Bomb:  # sends this process SIGINT when the named module starts to load
    def find_spec(self, name, path=None, target=None):
        if name == TARGET:
            sys.meta_path.remove(self)
            os.kill(os.getpid(), signal.SIGINT)
        return None

sys.meta_path.insert(0, Bomb())
import wheelsim_start
sys.argv = ["wheelsim", "info", sys.argv[2]]
wheelsim_start.main()
"""


@pytest.mark.parametrize("module", ["numpy", "pydantic", "typer", "wheelsim.cli.robot_commands", "wheelsim.kinematics.jacobian"])
def test_ctrl_c_while_starting_prints_no_traceback(module: str) -> None:
    """SIGINT while the package's imports load (numpy, pydantic, typer, the commands): one
    line, exit 130, no traceback. (A signal during the interpreter's own start-up, before
    any wheelsim code runs, is Python's to report.)"""
    result = subprocess.run([sys.executable, "-c", STARTUP_BOMB, module, MECANUM], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 130, result.stderr
    assert "Traceback" not in result.stderr and result.stdout == "", result.stderr
    assert result.stderr.startswith("wheelsim: interrupted (SIGINT)") and "nothing was written" in result.stderr


# --------------------------------------------------------------------------------------
# export and import write through the output set too

URDF = ROOT / "tests" / "urdf" / "turtlebot3_burger.urdf"


@pytest.mark.parametrize("command", ["export", "import"])
def test_export_and_import_cannot_overwrite_their_input(command: str, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    if command == "export":
        source = tmp_path / "mecanum_x.yaml"  # an X layout: one the controller takes
        shutil.copy(ROBOTS / "mecanum_x.yaml", source)
        args = ["export", str(source), "--to", "ros2"]
        what = "robot file"
    else:
        source = tmp_path / "burger.urdf"
        shutil.copy(URDF, source)
        args = ["import", str(source)]
        what = "URDF"
    before = source.read_bytes()
    (tmp_path / "sub").mkdir()
    for out in (str(source), str(tmp_path / "sub" / ".." / source.name)):
        code, stdout, err = run_main([*args, "--out", out], capsys)
        assert code == 1 and f"would overwrite the {what}" in err and "Traceback" not in err, err
        assert stdout == "" and source.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([source.name, "sub"]), "no temporary left"


def test_export_replaces_a_symlink_and_cleans_a_killed_runs_temporary(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    secret = tmp_path / "secret.yaml"
    secret.write_bytes(b"# not a parameter file; the link's target must survive\n")
    out = tmp_path / "out"
    out.mkdir()
    target = out / "params.yaml"
    target.symlink_to(secret)
    killed = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    (out / f".wheelsim-{killed.pid}-deadbeef0000.tmp").write_bytes(b"half a file")
    killed.kill()
    killed.wait()
    code, stdout, err = run_main(["export", str(ROBOTS / "mecanum_x.yaml"), "--to", "ros2", "--out", str(target)],
                                 capsys)
    assert code == 0, err
    assert secret.read_bytes() == b"# not a parameter file; the link's target must survive\n"
    assert not target.is_symlink() and "mecanum_drive_controller" in target.read_text()
    assert sorted(p.name for p in out.iterdir()) == ["params.yaml"], "the killed run's temporary is removed"
    assert [line for line in stdout.splitlines() if line.startswith("wrote:")] == [f"wrote: {target}"
                                                                                    " (replaced the previous file)"]
