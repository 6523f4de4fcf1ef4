"""The broken-input corpus (tests/bad/cases.yaml): every case is a clean refusal.

A clean refusal: the expected exit code (1 for a bad file or value, 2 for typer's usage
errors), exactly one ``wheelsim: error:`` line on stderr naming the file or option, the
field and (where known) the line, no traceback, nothing on stdout, nothing left in --out
and no temporary file anywhere, and a pre-existing file untouched.

Most cases run in-process through ``wheelsim.cli.main`` (the one place that turns a
WheelsimError into the message and exit 1), a handful through the installed script.
Degenerate but valid robots (tests/bad/degenerate) must work, warn, and print valid JSON.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import pytest
import yaml

from tests.cli_helpers import ROBOTS, run_main, wheelsim

BAD = Path(__file__).resolve().parent / "bad"
CASES: list[dict[str, Any]] = yaml.safe_load((BAD / "cases.yaml").read_text())
KEEP = b"a file that was here before; it must survive a refused run\n"
BIG_BYTES = 30 * 1024 * 1024


def _param(case: dict[str, Any]) -> Any:
    marks = []
    if case.get("xfail"):
        marks.append(pytest.mark.xfail(reason=case["xfail"], strict=True))
        marks.append(pytest.mark.filterwarnings("ignore::RuntimeWarning"))
    return pytest.param(case, id=case["id"], marks=marks)


def _expand(args: list[str], tmp: Path) -> list[str]:
    values = {"bad": str(BAD), "robots": str(ROBOTS), "tmp": str(tmp), "out": str(tmp / "out")}
    return [a.format(**values) for a in args]


def _make(kind: str | None, tmp: Path) -> None:
    if kind == "big":
        with open(tmp / "big.yaml", "wb") as f:
            f.write(b"name: big\nwheels:\n  - {name: w, a: 0.1, dx: 0, dy: 0}\n")
            chunk = b"# padding " + b"x" * 1013 + b"\n"
            for _ in range(BIG_BYTES // len(chunk)):
                f.write(chunk)
    elif kind == "file":
        (tmp / "file").write_bytes(KEEP)
    elif kind == "fifo":  # read as a file, a FIFO without a writer blocks forever
        os.mkfifo(tmp / "fifo")
    elif kind is not None:
        raise AssertionError(f"unknown make: {kind}")


def check_refusal(case: dict[str, Any], code: int, out: str, err: str) -> None:
    assert "Traceback" not in err, err
    assert code == case["code"], (code, err)
    if code == 2:
        for needle in case["expect"]:
            assert needle in err, (needle, err)
        return
    lines = [line for line in err.splitlines() if line.strip() and "wheelsim: warning:" not in line]
    assert len(lines) == 1, err
    assert lines[0].startswith("wheelsim: error: "), lines[0]
    for needle in case["expect"]:
        assert needle in lines[0], (needle, lines[0])
    assert len(lines[0]) < 600, "a refusal is one short line"
    assert out == "", out


def check_nothing_left(case: dict[str, Any], tmp: Path) -> None:
    out = tmp / "out"
    if out.exists():
        assert out.is_dir() and not list(out.iterdir()), list(out.iterdir())
    temporary = [p for p in tmp.rglob("*") if p.name.startswith(".wheelsim-")]
    assert not temporary, temporary
    if case.get("make") == "file":
        assert (tmp / "file").read_bytes() == KEEP


def test_corpus_is_big_enough() -> None:
    ids = [c["id"] for c in CASES]
    assert len(ids) == len(set(ids)), "case ids must be unique"
    assert len(CASES) >= 40
    files = {p.name for p in (BAD / "robots").iterdir()} | {p.name for p in (BAD / "schedules").iterdir()}
    named = " ".join(" ".join(c["args"]) for c in CASES)
    unused = sorted(f for f in files if f not in named)
    assert not unused, f"corpus files no case uses: {unused}"


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_refused_cleanly(case: dict[str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _make(case.get("make"), tmp_path)
    args = _expand(case["args"], tmp_path)
    if case.get("subprocess"):
        result = wheelsim(*args)
        code, out, err = result.returncode, result.stdout, result.stderr
    else:
        code, out, err = run_main(args, capsys)
    check_refusal(case, code, out, err)
    check_nothing_left(case, tmp_path)


def test_python_tag_runs_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The !!python/object/apply case would write /tmp/wheelsim-owned if it were ever built."""
    marker = Path("/tmp/wheelsim-owned")
    marker.unlink(missing_ok=True)
    code, _, _ = run_main(["info", str(BAD / "robots" / "python_object.yaml")], capsys)
    assert code == 1 and not marker.exists()


def test_api_refusals_are_wheelsim_errors() -> None:
    """The same files through the Python API raise the project's error, with its parts set."""
    import wheelsim
    from wheelsim.errors import RobotFileError

    for path in sorted((BAD / "robots").iterdir()):
        with pytest.raises(RobotFileError) as exc:
            wheelsim.load_robot(path)
        assert exc.value.source == str(path)
        assert exc.value.message


# --------------------------------------------------------------------------------------
# degenerate robots: they work, warn on stderr naming what is lost, and print valid JSON

DEGENERATE = sorted((BAD / "degenerate").glob("*.yaml"))
LOST = {  # robot file -> words the singular-layout warning must contain
    "rank0_no_driven.yaml": ["rank 0", "forward u", "lateral v", "yaw r"],
    "rank1_one_point.yaml": ["rank 1", "lateral v"],
    "rank2_all_at_origin.yaml": ["rank 2", "yaw r"],
    "rank2_parallel.yaml": ["rank 2", "lateral v"],
    "single_wheel.yaml": ["rank 1", "lateral v", "yaw r"],
    "phi_near_90.yaml": ["ill-conditioned", "forward u"],
    "phi_last_float_below_90.yaml": ["rank 2", "forward u"],
    "extreme_scales.yaml": ["rank"],
}


def _strict_json(text: str) -> Any:
    def refuse(name: str) -> Any:
        raise AssertionError(f"{name} in JSON output")
    return json.loads(text, parse_constant=refuse)


def _all_finite(x: Any) -> bool:
    if isinstance(x, dict):
        return all(_all_finite(v) for v in x.values())
    if isinstance(x, list):
        return all(_all_finite(v) for v in x)
    return not isinstance(x, float) or math.isfinite(x)


def test_every_degenerate_robot_has_expectations() -> None:
    assert sorted(LOST) == sorted(p.name for p in DEGENERATE)


@pytest.mark.parametrize("path", DEGENERATE, ids=[p.stem for p in DEGENERATE])
def test_degenerate_info_warns(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["info", str(path)], capsys)
    assert code == 0, err
    assert "Traceback" not in err and "RuntimeWarning" not in err, err
    warnings = [line for line in err.splitlines() if line.startswith("wheelsim: warning: ")]
    assert len(warnings) >= 1, err
    text = " ".join(warnings)
    assert path.name in text
    for word in LOST[path.name]:
        assert word in text, (word, text)
    assert out.strip()


@pytest.mark.parametrize("path", DEGENERATE, ids=[p.stem for p in DEGENERATE])
@pytest.mark.parametrize("args", [["info", "--json"], ["matrix", "--format", "json"]], ids=["info", "matrix"])
def test_degenerate_json_is_valid(path: Path, args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main([args[0], str(path), *args[1:]], capsys)
    assert code == 0, err
    assert "RuntimeWarning" not in err, err
    data = _strict_json(out)
    assert _all_finite(data)
    if args[0] == "info":
        assert data["rank"] < 3 or data["scaled_condition"] is None or data["scaled_condition"] > 10
        assert data["warnings"], "the JSON carries the warnings too"


@pytest.mark.parametrize("path", DEGENERATE, ids=[p.stem for p in DEGENERATE])
@pytest.mark.parametrize("fmt", ["text", "csv", "c"])
def test_degenerate_matrix_formats_are_finite(path: Path, fmt: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["matrix", str(path), "--format", fmt, "--m"], capsys)
    if fmt == "c" and path.stem == "rank0_no_driven":  # a zero-length C array is not C: refused instead
        assert code == 1 and "no driven wheels" in err and out == "", err
        return
    assert code == 0, err
    words = set(out.replace(",", " ").replace("{", " ").replace("}", " ").lower().split())
    assert not words & {"nan", "inf", "-inf"}, out


def test_degenerate_inverse_refuses_lost_direction(capsys: pytest.CaptureFixture[str]) -> None:
    robot = str(BAD / "degenerate" / "rank2_all_at_origin.yaml")
    code, out, err = run_main(["inverse", robot, "--twist", "0.1,0,0"], capsys)
    assert code == 0 and "nan" not in out.lower(), err
    code, out, err = run_main(["inverse", robot, "--twist", "0,0,1"], capsys)
    assert code == 1 and "yaw r" in err and "Traceback" not in err
    code, out, err = run_main(["inverse", str(BAD / "degenerate" / "rank0_no_driven.yaml"), "--twist", "0,0,0"],
                              capsys)
    assert code == 0, err


@pytest.mark.parametrize("name,omega", [("rank0_no_driven.yaml", None), ("rank1_one_point.yaml", "1,1,1"),
                                        ("rank2_all_at_origin.yaml", "1,-0.5,-0.5"),
                                        ("phi_near_90.yaml", "1,-1,1,-1")])
def test_degenerate_run_simulates_and_warns(name: str, omega: str | None, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """run does what the wheels can: finite numbers, a warning naming the lost directions."""
    args = ["run", str(BAD / "degenerate" / name), "--duration", "1", "--dt", "0.1",
            "--out", str(tmp_path / "out"), "--csv", str(tmp_path / "run.csv"), "--max-frames", "5", "--json"]
    args += ["--twist", "0,0,0"] if omega is None else ["--omega", omega]
    code, out, err = run_main(args, capsys)
    assert code == 0, err
    assert "Traceback" not in err and "RuntimeWarning" not in err, err
    if name != "phi_near_90.yaml":
        assert "wheelsim: warning:" in err, err
    assert _all_finite(_strict_json(out))
    text = (tmp_path / "run.csv").read_text().lower()
    assert "nan" not in text and "inf" not in text


def test_undrawable_run_hints_at_skipping_pictures_only_where_it_can(tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """run (which has --no-png --no-gif) says how to skip the pictures; plot (which has not) does not."""
    robot = str(BAD / "valid" / "no_limits_mecanum.yaml")
    far = ["run", robot, "--twist", "1e13,0,0", "--duration", "1", "--dt", "0.5", "--out", str(tmp_path / "o")]
    code, _, err = run_main(far + ["--no-gif"], capsys)
    assert code == 1 and "cannot draw the run" in err and "(--no-png --no-gif skip the pictures)" in err, err
    code, _, err = run_main(far + ["--no-png", "--no-gif", "--csv", str(tmp_path / "far.csv")], capsys)
    assert code == 0, err
    code, _, err = run_main(["plot", str(tmp_path / "far.csv"), "--robot", robot, "--png", str(tmp_path / "p.png")],
                            capsys)
    assert code == 1 and "cannot draw the run" in err and "--no-png" not in err, err
    assert err.startswith(f"wheelsim: error: {tmp_path / 'far.csv'}: cannot draw the run"), err  # names the CSV


@pytest.mark.parametrize("wheel, hint", [
    ("{name: a, a: 0.1, dx: 1e5, dy: 0.2}", "lengths are in metres"),
    ("{name: a, a: 0.1, dx: 0, dy: 0.2, max_speed: 1e300}", "speeds are rad/s"),
    ("{name: a, a: 0.1, dx: 0, dy: 0.2, max_accel: 1e9}", "accelerations rad/s^2"),
])
def test_a_value_beyond_a_bound_gets_the_hint_of_its_own_units(wheel: str, hint: str) -> None:
    from wheelsim.errors import RobotFileError
    from wheelsim.model.robotfile import parse_robot

    with pytest.raises(RobotFileError) as info:
        parse_robot(f"name: m\nwheels:\n  - {wheel}\n  - {{name: b, a: 0.1, dx: 0, dy: -0.2}}\n", "m.yaml")
    assert info.value.hint is not None and hint in info.value.hint, info.value.hint
