"""Every command in README.md, run as written (in a copy of the repository), like typer's docs tests.

Commands are the indented code lines that start with ``wheelsim`` or ``$ wheelsim`` (a
trailing backslash continues a line). A command whose next README line is a ``wheelsim:
error:`` line must fail with exit 1 and that message's start; every other one must succeed.
Synopsis lines (with placeholders such as ROBOT or [--...]) and the two illustrative broken
files of the Errors section are listed in NOT_COMMANDS, so nothing is skipped silently.
The tour then must leave the copy's git status clean: .gitignore ignores what it writes.
"""

from __future__ import annotations

import re
import shlex
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOT_COMMANDS = {
    "wheelsim info broken.yaml", "wheelsim info typo.yaml",  # illustrate messages of files not in the repository
    "wheelsim run m.yaml --omega 1,1,1,1 --csv m.yaml",     # illustrates the refusal of an output that is an input
}


def readme_commands() -> list[tuple[str, str | None]]:
    """(command, expected error start or None), in README order."""
    lines = (ROOT / "README.md").read_text().splitlines()
    out: list[tuple[str, str | None]] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^ {4}(?:\$ )?(wheelsim .*)$", line)
        i += 1
        if not m:
            continue
        command = m.group(1)
        while command.rstrip().endswith("\\") and i < len(lines):
            command = command.rstrip()[:-1] + " " + lines[i].strip()
            i += 1
        command = re.sub(r"\s+#.*$", "", command).strip()
        if command in NOT_COMMANDS or re.search(r"\b[A-Z]{3,}\b(?!\.)|\[--|\(--", command):
            continue  # a synopsis: ROBOT, ERRORS, [--option], (--omega | --twist)
        after = lines[i].strip() if i < len(lines) else ""
        out.append((command, after if after.startswith("wheelsim: error:") else None))
    return out


COMMANDS = readme_commands()


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tracked files in a fresh git repository, so the tour's writes can be checked against .gitignore."""
    dest = tmp_path_factory.mktemp("readme")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run(git + ["init", "-q"], cwd=dest, check=True)
    subprocess.run(git + ["add", "-A"], cwd=dest, check=True)
    subprocess.run(git + ["commit", "-q", "-m", "copy"], cwd=dest, check=True)
    return dest


def test_the_readme_has_its_examples() -> None:
    text = " ".join(c for c, _ in COMMANDS)
    for command in ("run", "plot", "animate", "export", "import", "matrix", "inverse", "info", "schema"):
        assert f"wheelsim {command} " in text + " ", command
    assert len(COMMANDS) >= 30


@pytest.mark.parametrize("command,error", COMMANDS, ids=[c[:70] for c, _ in COMMANDS])
def test_readme_command(repo_copy: Path, command: str, error: str | None, monkeypatch: pytest.MonkeyPatch,
                        capsys: pytest.CaptureFixture[str]) -> None:
    """In-process (``wheelsim.cli.main`` with the command's argv), so the suite pays no start-up per example;
    the installed script itself is run by the CLI tests."""
    from wheelsim.cli import main

    argv = shlex.split(command)
    target = None
    if ">" in argv:
        k = argv.index(">")
        argv, target = argv[:k], argv[k + 1]
    monkeypatch.chdir(repo_copy)
    monkeypatch.setenv("COLUMNS", "100")
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    code = 0
    try:
        main(argv[1:])
    except SystemExit as exc:
        code = int(exc.code or 0)
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
    out, err = capsys.readouterr()
    if error is None:
        assert code == 0, err
        assert "Traceback" not in err
    else:
        assert code == 1, (code, err)
        shown = error.rstrip(".").split("...")[0].strip()
        assert err.startswith(shown[: min(len(shown), 90)]), (shown, err)
    if target:
        (repo_copy / target).write_text(out)


def test_the_tour_writes_only_ignored_files(repo_copy: Path) -> None:
    """Runs after the commands (file order): the copy's git status is clean, and the real repository
    ignores none of its tracked files."""
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=repo_copy,
                            capture_output=True, text=True, check=True).stdout
    assert status == "", status
    ignored = subprocess.run(["git", "ls-files", "-ci", "--exclude-standard"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout
    assert ignored == "", ignored
    assert (repo_copy / "out" / "mecanum.csv").exists() and (repo_copy / "robot.schema.json").exists()
