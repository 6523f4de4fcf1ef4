"""`matrix --format c`: C that compiles with `cc -Wall -Werror`, names that never clash, exact numbers."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.cli_helpers import ROBOTS, wheelsim
from wheelsim import Kinematics, load_robot
from wheelsim.cli.report import c_identifier


def cc() -> str:
    """The C compiler; never a skip: without one these tests fail and say what to install."""
    found = shutil.which("cc")
    if found is None:
        pytest.fail("the C tests need a C compiler, cc, on PATH (apt install gcc)")
    return found
ROBOT_FILES = sorted(ROBOTS.glob("*.yaml"))


def c_of(path: Path | str, *extra: str) -> str:
    run = wheelsim("matrix", str(path), "--format", "c", *extra)
    assert run.returncode == 0, run.stderr
    return run.stdout


def compile_c(tmp_path: Path, text: str, name: str = "unit.c") -> subprocess.CompletedProcess[str]:
    source = tmp_path / name
    source.write_text(text)
    return subprocess.run([cc(), "-Wall", "-Werror", "-c", str(source), "-o", str(tmp_path / "unit.o")],
                          capture_output=True, text=True)


def c_text(path: Path | str) -> str:
    """What ``matrix --format c --m`` prints (the same function, without a process per robot)."""
    import wheelsim
    from wheelsim.cli.report import matrix_c

    return matrix_c(wheelsim.Kinematics.of(wheelsim.load_robot(path)), True) + "\n"


def implementation(text: str) -> str:
    """``text`` (a header) as the one .c file that defines its arrays."""
    ident = re.search(r"#ifdef (\w+_KINEMATICS_IMPLEMENTATION)", text)
    assert ident is not None, text
    return f"#define {ident.group(1)}\n{text}"


def test_every_robot_compiles_alone_and_all_together(tmp_path: Path) -> None:
    assert c_of(ROBOTS / "mecanum_x.yaml", "--m") == c_text(ROBOTS / "mecanum_x.yaml")  # the CLI prints this text
    texts = [c_text(path) for path in ROBOT_FILES]
    for text in (texts[0], implementation(texts[0])):  # as a header, and as the file that defines the arrays
        alone = compile_c(tmp_path, text)
        assert alone.returncode == 0, alone.stderr
    together = compile_c(tmp_path, "\n".join(implementation(t) for t in texts))  # every robot: no clashes
    assert together.returncode == 0, together.stderr


def test_the_header_links_from_several_files(tmp_path: Path) -> None:
    """Included by two .c files, one of which defines the arrays: one program, the arrays once."""
    (tmp_path / "kin.h").write_text(c_text(ROBOTS / "mecanum_x.yaml"))
    (tmp_path / "a.c").write_text("#define MECANUM_X_KINEMATICS_IMPLEMENTATION\n#include \"kin.h\"\n"
                                  "double first(void) { return MECANUM_X_W[0][0]; }\n")
    (tmp_path / "b.c").write_text("#include \"kin.h\"\n#include <stdio.h>\ndouble first(void);\n"
                                  "int main(void) { printf(\"%a %a\\n\", first(), MECANUM_X_M[3][2]); return 0; }\n")
    build = subprocess.run([cc(), "-Wall", "-Werror", "a.c", "b.c", "-o", "kin"], cwd=tmp_path,
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    printed = subprocess.run([str(tmp_path / "kin")], capture_output=True, text=True, check=True).stdout.split()
    kin = Kinematics.of(load_robot(ROBOTS / "mecanum_x.yaml"))
    assert [float.fromhex(x) for x in printed] == [kin.W[0, 0], kin.M[3, 2]]


AWKWARD = ["123", "a-b", "a_b", "A_b", "a_hb", "ra_hb", "x-", "_", "-", "r123", "R123"]


def test_awkward_names_compile_side_by_side(tmp_path: Path) -> None:
    texts = []
    for name in AWKWARD:
        robot = tmp_path / f"robot{len(texts)}.yaml"
        robot.write_text(f"name: '{name}'\nwheels:\n  - {{name: '{name}', a: 0.1, dx: 0, dy: 0.2}}\n"
                         "  - {name: r, a: 0.1, dx: 0, dy: -0.2}\n")
        texts.append(c_text(robot))
    result = compile_c(tmp_path, "\n".join(implementation(t) for t in texts))
    assert result.returncode == 0, result.stderr
    idents = [c_identifier(n) for n in AWKWARD]
    assert len(set(idents)) == len(idents)
    assert c_identifier("123") == "r123" and c_identifier("a-b") == "ra_hb" and c_identifier("a_b") == "A_B"


@given(st.lists(st.from_regex(r"[A-Za-z0-9_-]{1,12}", fullmatch=True), min_size=2, max_size=6, unique=True))
def test_identifiers_are_distinct_valid_and_unreserved(names: list[str]) -> None:
    idents = [c_identifier(n) for n in names]
    assert len(set(idents)) == len(idents)
    for ident in idents:
        assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", ident), ident  # never a leading digit or underscore


def test_the_seeds_w_is_exact_once_compiled(tmp_path: Path) -> None:
    """Chapter 3: W = (a/4) [[1, 1, 1, 1], [1, -1, 1, -1], [1/(l - d)] * [1, 1, -1, -1]] with the
    seed's a = 0.3, l = 0.3, d = 0.2 (robots/mecanum.yaml). Each entry must be the double
    nearest its exact value (0.075 and 0.75: a/4 = 3/40, a/(4 (l - d)) = 3/4), as C reads it."""
    a, l, d = Fraction("0.3"), Fraction("0.3"), Fraction("0.2")
    exact = [[a / 4] * 4, [a / 4, -a / 4, a / 4, -a / 4],
             [a / (4 * (l - d)), a / (4 * (l - d)), -a / (4 * (l - d)), -a / (4 * (l - d))]]
    text = c_of(ROBOTS / "mecanum.yaml")
    program = implementation(text) + """
#include <stdio.h>
int main(void) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < MECANUM_WHEELS; j++)
            printf("%a\\n", MECANUM_W[i][j]);
    return 0;
}
"""
    (tmp_path / "seed.c").write_text(program)
    build = subprocess.run([cc(), "-Wall", "-Werror", str(tmp_path / "seed.c"), "-o", str(tmp_path / "seed")],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    printed = [float.fromhex(x) for x in subprocess.run([str(tmp_path / "seed")], capture_output=True,
                                                        text=True, check=True).stdout.split()]
    assert printed == [float(x) for row in exact for x in row]
    assert "0.75, 0.75, -0.75, -0.75" in text  # the r row, as a person reads it


def test_matrix_json_has_design_keys() -> None:
    run = wheelsim("matrix", "robots/mecanum.yaml", "--json")
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    assert list(data) == ["robot", "wheels", "columns", "M", "W"]
    assert data["W"][2] == [0.75, 0.75, -0.75, -0.75]
    assert data == json.loads(wheelsim("matrix", "robots/mecanum.yaml", "--format", "json").stdout)


def test_c_of_a_robot_without_driven_wheels_is_refused() -> None:
    run = wheelsim("matrix", "tests/bad/degenerate/rank0_no_driven.yaml", "--format", "c")
    assert run.returncode == 1 and "no driven wheels" in run.stderr and run.stdout == ""
