"""The package as a user gets it: the built wheel, installed into a fresh environment.

The suite itself runs against an editable install, which would hide a subpackage that the
wheel leaves out, a missing console script or a version written twice. So these tests build
the wheel from the source tree, compare its contents with the tree, install it into a new
virtual environment and run the ``wheelsim`` script found there. (.ci/run goes further and
installs the wheel with its dependencies from the package index.)
"""

from __future__ import annotations

import email
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

import wheelsim
from tests.cli_helpers import ROOT

LEFT_BEHIND = shutil.ignore_patterns(".git", ".venv", "build", "dist", "out", "*.egg-info", "__pycache__", ".hypothesis",
                                     ".pytest_cache", ".mypy_cache", ".ruff_cache")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The wheel built from a clean copy of this tree.

    A copy, because setuptools reuses a build/ directory left in the tree, whose stale files
    would hide a package the configuration no longer includes. No build isolation: the test
    environment's setuptools and wheel build it, so no download is needed.
    """
    tree = tmp_path_factory.mktemp("tree") / "wheelsim"
    shutil.copytree(ROOT, tree, ignore=LEFT_BEHIND)
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--quiet",
                    "--wheel-dir", str(out), str(tree)], check=True, capture_output=True, text=True, timeout=180)
    (found,) = out.glob("wheelsim-*.whl")
    return found


def _source_modules() -> set[str]:
    """Every module of the package on disk, as a path inside the wheel (walked, not listed by hand),
    and the top-level wheelsim*.py modules beside it (the script's entry point)."""
    inside = {str(p.relative_to(ROOT)) for p in (ROOT / "wheelsim").rglob("*.py") if "__pycache__" not in p.parts}
    return inside | {p.name for p in ROOT.glob("wheelsim*.py")}


def test_wheel_holds_every_module_of_the_tree(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = _source_modules()
    packages = {str(Path(m).parent) for m in modules if m.endswith("__init__.py")}
    assert {"wheelsim/model", "wheelsim/kinematics", "wheelsim/simulation", "wheelsim/output", "wheelsim/pictures",
            "wheelsim/cli"} <= packages
    assert modules <= names, sorted(modules - names)
    # and nothing but the package: no tests, robots or benchmarks shipped as top-level packages
    tops = {n.split("/")[0] for n in names if not n.startswith("wheelsim-")}
    assert tops == {"wheelsim"} | {p.name for p in ROOT.glob("wheelsim*.py")}, tops


def test_wheel_metadata_is_the_projects(wheel: Path) -> None:
    declared = metadata.requires("wheelsim") or []  # pyproject's, through the test environment's install
    with zipfile.ZipFile(wheel) as z:
        info = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        meta = email.message_from_bytes(z.read(info))
        entry_points = z.read(info.replace("METADATA", "entry_points.txt")).decode()
        licence = [n for n in z.namelist() if n.endswith("LICENSE")]
    assert meta["Version"] == wheelsim.__version__  # the one version, read from wheelsim/__init__.py
    (script,) = metadata.entry_points(group="console_scripts", name="wheelsim")  # as pyproject declares it
    assert re.search(rf"^wheelsim = {re.escape(script.value)}$", entry_points, re.M), entry_points
    assert sorted(meta.get_all("Requires-Dist")) == sorted(declared)
    assert licence, "LICENSE is not in the wheel"


def test_wheel_installed_in_a_fresh_venv_runs(wheel: Path, tmp_path: Path) -> None:
    """Install the wheel alone into a new venv and run its script from an unrelated directory.

    The venv is empty (no pip, nothing of the source tree on its path); the wheel's
    dependencies are borrowed read-only from the test environment through a .pth file, so
    this takes seconds. The wheelsim that runs must be the one inside the new venv.
    """
    venv = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps", "--no-index",
                    str(wheel)], check=True, capture_output=True, text=True, timeout=180)
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    (Path(purelib) / "borrowed-dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    run = tmp_path / "elsewhere"
    run.mkdir()
    where = subprocess.run([str(python), "-c", "import wheelsim, wheelsim.cli; print(wheelsim.__file__)"],
                           cwd=run, env=env, check=True, capture_output=True, text=True).stdout.strip()
    assert Path(where).is_relative_to(venv), where
    script = venv / "bin" / "wheelsim"
    help_ = subprocess.run([str(script), "--help"], cwd=run, env=env, capture_output=True, text=True, timeout=60)
    assert help_.returncode == 0, help_.stderr
    for command in ("run", "matrix", "inverse", "info"):
        assert command in help_.stdout
    matrix = subprocess.run([str(script), "matrix", str(ROOT / "robots" / "mecanum.yaml"), "--format", "json"],
                            cwd=run, env=env, capture_output=True, text=True, timeout=60)
    assert matrix.returncode == 0, matrix.stderr
    assert '"W"' in matrix.stdout
