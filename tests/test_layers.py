"""The architecture of docs/design.md, read from the source: who may import whom.

Data flows one way, so each folder of wheelsim/ imports only the folders before it in
LAYERS; only cli/ imports typer, prints or exits; matplotlib and Pillow are imported only
inside functions of pictures/ (so commands that do not draw start fast); the numerical
folders import neither yaml nor anything that draws. A new folder must be placed in LAYERS
(and in docs/design.md) before it can land.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "wheelsim"

# In flow order. errors is a module every folder may use; the folders still to come are placed
# where docs/design.md puts them, so they can land without editing this list.
LAYERS = ["errors", "model", "kinematics", "simulation", "odometry", "follow", "output", "pictures", "bridges", "cli"]
NUMERIC = {"kinematics", "simulation"}
DRAWING = {"matplotlib", "PIL"}


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _folder(path: Path) -> str:
    parts = path.relative_to(PACKAGE).parts
    return parts[0] if len(parts) > 1 else parts[0].removesuffix(".py")


def _imports(path: Path) -> list[tuple[str, bool, int]]:
    """(what it names, run at import time?, line): wheelsim folders as 'wheelsim.<folder>', others by top name.

    Imports under ``if TYPE_CHECKING:`` are not run, so they are not import-time (they still count for layering).
    """
    tree = ast.parse(path.read_text(), str(path))
    depth = len(path.relative_to(PACKAGE).parts) - 1  # 0 for wheelsim/x.py, 1 for wheelsim/folder/x.py
    top_level = {id(node) for node in tree.body}
    out = []
    for node in ast.walk(tree):
        at_top = id(node) in top_level
        if isinstance(node, ast.Import):
            out += [(alias.name.split(".")[0], at_top, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level == 0:
                name = module.split(".")
                out.append((f"wheelsim.{name[1]}" if name[0] == "wheelsim" and len(name) > 1 else name[0], at_top, node.lineno))
            elif node.level > depth:  # reaches the package root: names a folder (or a module) of wheelsim
                targets = [module.split(".")[0]] if module else [alias.name for alias in node.names]
                out += [(f"wheelsim.{t}", at_top, node.lineno) for t in targets]
            # level <= depth: inside its own folder
    return out


def test_every_folder_has_a_place_in_the_flow() -> None:
    folders = {_folder(p) for p in _modules()} - {"__init__", "__main__"}
    assert folders <= set(LAYERS), f"place {sorted(folders - set(LAYERS))} in LAYERS here and in docs/design.md"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_follow_the_flow(path: Path) -> None:
    folder = _folder(path)
    problems = []
    for name, at_import_time, line in _imports(path):
        where = f"{path.relative_to(PACKAGE.parent)}:{line}"
        if name.startswith("wheelsim.") and folder in LAYERS:
            target = name.split(".")[1]
            if target in LAYERS and LAYERS.index(target) > LAYERS.index(folder):
                problems.append(f"{where}: {folder}/ imports {target}/, which comes after it")
        if name in ("typer", "click") and folder != "cli":
            problems.append(f"{where}: only cli/ imports {name}")
        if name in DRAWING and (folder != "pictures" or at_import_time):
            problems.append(f"{where}: {name} only inside the drawing functions of pictures/")
        if folder in NUMERIC and name in {"yaml", *DRAWING}:
            problems.append(f"{where}: {folder}/ is pure numpy; it imports {name}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", [p for p in _modules() if _folder(p) not in ("cli", "__main__")],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_only_the_cli_prints_or_exits(path: Path) -> None:
    tree = ast.parse(path.read_text(), str(path))
    problems = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else (f"{f.value.id}.{f.attr}" if isinstance(f, ast.Attribute)
                                                         and isinstance(f.value, ast.Name) else "")
            if name in ("print", "exit", "quit", "sys.exit", "os._exit", "input"):
                problems.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {name}()")
    assert not problems, "\n".join(problems)
