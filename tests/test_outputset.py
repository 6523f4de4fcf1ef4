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

from tests.cli_helpers import ROBOTS, ROOT, SCRIPT, wheelsim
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


# --------------------------------------------------------------------------------------
# a set whose renames fail part-way is rolled back (probe, section 3)

def _failing_replace(monkeypatch: pytest.MonkeyPatch, fail_on: str, error: int = 1) -> None:
    """os.replace (as the output set calls it) fails with ``error`` when it would put the new
    ``fail_on`` in place (putting a backup back works)."""
    import wheelsim.output.outputset as outputset

    real = os.replace

    def replace(src: Any, dst: Any) -> None:
        if os.path.basename(os.fspath(dst)) == fail_on and not os.fspath(src).endswith(".bak"):
            raise PermissionError(error, os.strerror(error), os.fspath(dst))
        real(src, dst)

    monkeypatch.setattr(outputset.os, "replace", replace)


def _no_hard_links(monkeypatch: pytest.MonkeyPatch) -> None:
    """A file system without hard links (FAT, some network ones): the set moves files aside instead."""
    import wheelsim.output.outputset as outputset

    def link(src: str, dst: str, **options: Any) -> None:
        raise PermissionError(1, os.strerror(1), src)

    monkeypatch.setattr(outputset.os, "link", link)


def test_a_set_replaces_files_where_there_are_no_hard_links(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _previous_run(tmp_path)
    _no_hard_links(monkeypatch)
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png", "gif")}
    with OutputSet(targets) as outs:
        for key in targets:
            Path(outs.temp(key)).write_bytes(b"new " + key.encode())
        outs.commit()
    assert _snapshot(tmp_path) == {f"mecanum.{k}": b"new " + k.encode() for k in targets}
    assert outs.replaced == set(targets.values())


@pytest.mark.parametrize("links", [True, False], ids=["hard-links", "no-hard-links"])
@pytest.mark.parametrize("fail_on", ["mecanum.png", "mecanum.gif"])
def test_a_rename_failing_part_way_restores_the_files_already_replaced(
        fail_on: str, links: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The CSV (and PNG) are in place when the next rename fails: they are put back, and no
    backup or temporary is left; the error says the previous files are unchanged."""
    before = _previous_run(tmp_path)
    if not links:
        _no_hard_links(monkeypatch)
    (tmp_path / "mecanum.csv").chmod(0o640)
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png", "gif")}
    _failing_replace(monkeypatch, fail_on)
    with pytest.raises(OutputError) as caught:
        with OutputSet(targets) as outs:
            for key in targets:
                Path(outs.temp(key)).write_bytes(b"new " + key.encode())
            outs.commit()
    assert _snapshot(tmp_path) == before, "the previous set, whole, and nothing else"
    assert stat.S_IMODE((tmp_path / "mecanum.csv").stat().st_mode) == 0o640, "the previous file itself, not a copy"
    assert caught.value.source == targets[fail_on.split(".")[1]]
    assert "Operation not permitted" in str(caught.value)
    assert "the previous files are as they were" in str(caught.value), str(caught.value)
    assert not outs.committed and outs.replaced == set()


def test_a_new_file_of_a_failed_set_is_removed_where_there_was_none(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """A first run into a folder: the CSV put in place before the PNG failed is removed again."""
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png")}
    _failing_replace(monkeypatch, "mecanum.png")
    with pytest.raises(OutputError, match="the previous files are as they were"):
        with OutputSet(targets) as outs:
            for key in targets:
                Path(outs.temp(key)).write_bytes(b"new")
            outs.commit()
    assert list(tmp_path.iterdir()) == []


def test_a_symlink_replaced_by_a_failed_set_is_put_back(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    secret = tmp_path / "elsewhere.csv"
    secret.write_bytes(b"the link's target\n")
    (tmp_path / "mecanum.csv").symlink_to(secret)
    (tmp_path / "mecanum.png").write_bytes(b"old png")
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png")}
    _failing_replace(monkeypatch, "mecanum.png")
    with pytest.raises(OutputError):
        with OutputSet(targets) as outs:
            for key in targets:
                Path(outs.temp(key)).write_bytes(b"new")
            outs.commit()
    assert os.readlink(tmp_path / "mecanum.csv") == str(secret)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere.csv", "mecanum.csv", "mecanum.png"]
    assert secret.read_bytes() == b"the link's target\n" and (tmp_path / "mecanum.png").read_bytes() == b"old png"


def test_a_rollback_that_fails_says_which_files_are_new(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Putting the previous CSV back fails too: the error names the CSV as this run's and
    where the previous one is kept, instead of claiming the previous set is intact."""
    import wheelsim.output.outputset as outputset

    before = _previous_run(tmp_path)
    targets = {k: str(tmp_path / f"mecanum.{k}") for k in ("csv", "png", "gif")}
    real = os.replace

    def replace(src: Any, dst: Any) -> None:
        name = os.path.basename(os.fspath(dst))
        if name == "mecanum.png" or (name == "mecanum.csv" and ".wheelsim-" in os.fspath(src)
                                     and os.fspath(src).endswith(".bak")):
            raise PermissionError(1, os.strerror(1), os.fspath(dst))
        real(src, dst)

    monkeypatch.setattr(outputset.os, "replace", replace)
    with pytest.raises(OutputError) as caught:
        with OutputSet(targets) as outs:
            for key in targets:
                Path(outs.temp(key)).write_bytes(b"new " + key.encode())
            outs.commit()
    text = str(caught.value)
    assert "the previous files are as they were" not in text
    assert f"{targets['csv']} holds this run's file" in text, text
    kept = [p for p in tmp_path.iterdir() if p.name.startswith(".wheelsim-")]
    assert len(kept) == 1 and kept[0].read_bytes() == before["mecanum.csv"] and kept[0].name in text
    assert (tmp_path / "mecanum.csv").read_bytes() == b"new csv"
    assert (tmp_path / "mecanum.png").read_bytes() == before["mecanum.png"]
    assert (tmp_path / "mecanum.gif").read_bytes() == before["mecanum.gif"]


def test_an_unwritable_png_leaves_the_previous_run_whole(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The probe's case through the command line: the PNG cannot be replaced (there, chattr +i)."""
    out = tmp_path / "out"
    before = _previous_run(out)
    _failing_replace(monkeypatch, "mecanum.png")
    code, stdout, err = run_main(["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--max-frames", "3",
                                  "--out", str(out)], capsys)
    assert code == 1 and stdout == "" and "Traceback" not in err, err
    lines = [line for line in err.splitlines() if "note:" not in line]
    assert len(lines) == 1 and lines[0].startswith(f"wheelsim: error: {out / 'mecanum.png'}: cannot put the file in "
                                                   "place: Operation not permitted"), err
    assert lines[0].endswith("the previous files are as they were"), err
    assert _snapshot(out) == before


# --------------------------------------------------------------------------------------
# a path without an extension, or a device, takes a picture (probe, section 5)

def _png(path: Path) -> bool:
    return path.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_pictures_to_paths_without_an_extension(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """README: "a path without an extension is taken as it is"."""
    run = ["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--max-frames", "3"]
    code, _, err = run_main([*run, "--png", str(tmp_path / "plotfile"), "--gif", str(tmp_path / "anim"),
                             "--html", str(tmp_path / "page"), "--csv", str(tmp_path / "table")], capsys)
    assert code == 0, err
    assert _png(tmp_path / "plotfile") and (tmp_path / "anim").read_bytes().startswith(b"GIF89a")
    assert (tmp_path / "page").read_text().startswith("<!DOCTYPE html>")
    assert (tmp_path / "table").read_text().startswith("t,x,y,psi")
    code, _, err = run_main(["info", MECANUM, "--png", str(tmp_path / "layoutx")], capsys)
    assert code == 0, err
    assert _png(tmp_path / "layoutx")
    code, _, err = run_main(["plot", str(tmp_path / "table"), "--robot", MECANUM, "--png", str(tmp_path / "again"),
                             "--html", str(tmp_path / "again_page")], capsys)
    assert code == 0, err
    assert _png(tmp_path / "again") and (tmp_path / "again_page").read_text().startswith("<!DOCTYPE html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again", "again_page", "anim", "layoutx",
                                                         "layoutx-limits.png", "page", "plotfile", "table"]


def test_pictures_into_a_device_and_a_fifo(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """README: "/dev/null is written into"; a FIFO without an extension gets the PNG's bytes."""
    run = ["run", MECANUM, "--omega", "1,1,1,1", "--duration", "1", "--max-frames", "3"]
    # one picture each: /dev/null twice in one set is refused as a clash
    for pictures in (["--png", "/dev/null", "--no-gif"], ["--gif", "/dev/null", "--no-png"],
                     ["--html", "/dev/null", "--no-png", "--no-gif"]):
        code, _, err = run_main([*run, *pictures, "--csv", str(tmp_path / "r.csv")], capsys)
        assert code == 0, (pictures, err)
    for command in (["plot", str(tmp_path / "r.csv"), "--png", "/dev/null"],
                    ["animate", str(tmp_path / "r.csv"), "--gif", "/dev/null", "--max-frames", "3"],
                    ["info", MECANUM, "--png", "/dev/null"]):
        code, _, err = run_main([*command, "--robot", MECANUM] if command[0] != "info" else command, capsys)
        assert code == 0, (command, err)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    code, _, err = run_main(["info", MECANUM, "--png", str(fifo)], capsys)
    reader.join(10)
    assert code == 0, err
    assert got and got[0].startswith(b"\x89PNG\r\n\x1a\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe", "pipe-limits.png", "r.csv"]


def test_an_out_folder_that_is_a_dangling_symlink_is_named_as_one(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "out").symlink_to(tmp_path / "gone")
    code, out, err = run_main(["run", str(ROBOTS / "mecanum.yaml"), "--omega", "1,1,1,1", "--out",
                               str(tmp_path / "out")], capsys)
    assert code == 1 and "is a symlink to" in err and "which does not exist" in err and "File exists" not in err
    assert not (tmp_path / "gone").exists()


def test_a_link_to_a_file_descriptor_is_written_through_never_replaced(tmp_path: Path) -> None:
    """``--csv /dev/stdout`` (a link to /proc/self/fd/1): the CSV goes down the pipe and the link
    stays. Renaming over it had replaced the system's /dev/stdout with a regular file. Tried on
    private links to the same targets, so a regression cannot break the machine's /dev."""
    reference = tmp_path / "ref.csv"
    args = ["-q", "run", MECANUM, "--omega", "1,1,1,1", "--duration", "0.3", "--no-png", "--no-gif", "--csv"]
    assert wheelsim(*args, str(reference)).returncode == 0
    for name, target in (("stdout", "/proc/self/fd/1"), ("chained", "/dev/stdout"), ("fd", "/dev/fd/1")):
        link = tmp_path / name
        link.symlink_to(target)
        result = wheelsim(*args, str(link))
        assert result.returncode == 0, result.stderr
        assert result.stdout.startswith(reference.read_text()), name  # then the summary
        assert link.is_symlink() and os.readlink(link) == target, name
    direct = wheelsim(*args, "/proc/self/fd/1")
    assert direct.returncode == 0 and direct.stdout.startswith(reference.read_text()), direct.stderr


def test_a_write_that_fails_names_the_output_not_its_temporary_file(tmp_path: Path) -> None:
    """A full disk fails the writer on its temporary file (``.wheelsim-....tmp.gif``); the error
    names the output the user asked for and says that nothing was kept."""
    target = tmp_path / "run.gif"
    target.write_bytes(b"old")
    with pytest.raises(OutputError) as info:
        with OutputSet({"gif": str(target)}) as outs:
            raise OutputError("cannot write: No space left on device", source=outs.temp("gif"))
    assert info.value.source == str(target)
    assert str(info.value) == f"{target}: cannot write: No space left on device (nothing of this run was kept; " \
        "the previous files are unchanged)"
    assert target.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["run.gif"]


def test_a_refused_or_failed_run_leaves_no_folder_behind(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Folders for the outputs are made when their first file is written and taken away again
    (when still empty) if nothing is committed: a refusal before the work (memory), a path that
    names a folder (trailing slash), a failed write. A folder that existed stays."""
    base = ["run", MECANUM, "--omega", "1,1,1,1"]
    code, _, err = run_main(base + ["--out", str(tmp_path / "new" / "deeper"), "--max-memory", "1M"], capsys)
    assert code == 1 and "memory" in err, err
    code, _, err = run_main(base + ["--csv", str(tmp_path / "o_csv") + "/"], capsys)
    assert code == 1 and "ends in a slash" in err, err
    with pytest.raises(OutputError):
        with OutputSet({"csv": str(tmp_path / "made" / "r.csv")}) as outs:
            Path(outs.temp("csv")).write_text("half")
            raise OutputError("cannot write: No space left on device", source=outs.temp("csv"))
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    (tmp_path / "kept").mkdir()
    with pytest.raises(OutputError):
        with OutputSet({"csv": str(tmp_path / "kept" / "r.csv")}) as outs:
            raise OutputError("cannot write", source=outs.temp("csv"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept"] and not list((tmp_path / "kept").iterdir())
    code, _, err = run_main(base + ["--duration", "0.2", "--no-gif", "--no-png", "--out", str(tmp_path / "a" / "b")],
                            capsys)
    assert code == 0 and (tmp_path / "a" / "b" / "mecanum.csv").exists(), err
