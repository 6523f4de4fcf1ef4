"""Fuzzing: random robot documents, YAML text, schedules and option values never crash.

In-process, every refusal is a :class:`wheelsim.errors.WheelsimError` (nothing else may
escape parse_robot, the schedule parsers or Kinematics). Through ``wheelsim.cli.main``
the exit code is only ever 0, 1 or 2, an exit 1 prints exactly one ``wheelsim: error:``
line, and no exception escapes (a traceback would). About 200 examples in all, so the
whole file takes a few seconds.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
import tempfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wheelsim
from wheelsim.errors import WheelsimError
from wheelsim.kinematics.jacobian import Kinematics, analyze

ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def fast(examples: int) -> settings:
    """Few examples, reproducible (derandomized, no example database), no deadline."""
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# -------------------------------------------------------------------------------------
# strategies

WHEEL_KEYS = ["name", "type", "driven", "a", "theta", "dx", "dy", "phi", "d", "width", "radius", "x"]
ROBOT_KEYS = ["name", "description", "angle_unit", "body", "wheels", "wheel", "units"]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-2, max_value=2),
    st.sampled_from([0, 0.0, -0.0, 90, -90, 89.9999999, 1.5707963267948966, 1e-320, 1e308, 10**400]),
    st.integers(min_value=-10**6, max_value=10**6),
)
scalars = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=12),
                    st.sampled_from(["deg", "rad", "roller", "fixed", "steered", "castor", "w", "", "a/b", ".."]))
anything = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)), max_leaves=12)


@st.composite
def wheels(draw: Any) -> dict[str, Any]:
    """A wheel that is often nearly right: mostly known keys, sometimes odd values."""
    keys = draw(st.lists(st.sampled_from(WHEEL_KEYS), unique=True, max_size=8))
    wheel: dict[str, Any] = {"name": draw(st.sampled_from(["w0", "w1", "w2", "left", "right", "w0"]))}
    wheel.update({"a": 0.1, "dx": draw(st.floats(-1, 1)), "dy": draw(st.floats(-1, 1))})
    for key in keys:
        wheel[key] = draw(st.one_of(numbers, scalars, anything))
    return wheel


@st.composite
def robot_documents(draw: Any) -> Any:
    doc: dict[str, Any] = {"name": "fuzz", "wheels": draw(st.lists(wheels(), min_size=0, max_size=5))}
    for key in draw(st.lists(st.sampled_from(ROBOT_KEYS), unique=True, max_size=3)):
        doc[key] = draw(anything)
    return draw(st.one_of(st.just(doc), st.just(doc), st.just(doc), anything))


YAML_BITS = ["name: x\n", "wheels:\n", "  - ", "{", "}", "[", "]", ": ", ", ", "\t", "&a ", "*a ", "<<: ", "!!python/object ",
             "!!binary ", "? ", "---\n", "...\n", "'", '"', "#", "\n", "  ", "a: 0.1", "dx: 0", "phi: 90", "1e999", ".nan",
             "- ", "|\n", ">\n", "%YAML 1.1\n", "\x00", "\ufeff", "é"]
yaml_texts = st.one_of(st.text(max_size=80), st.lists(st.sampled_from(YAML_BITS), max_size=30).map("".join))

CSV_BITS = ["t", ",", "front_left", "rear_left", "rear_right", "front_right", "0", "1", "-1", "0.5", "nan", "x", "\n",
            "# interpolate: linear\n", "#", " ", "1e999", "t,front_left,rear_left,rear_right,front_right\n"]
csv_texts = st.one_of(st.text(max_size=60), st.lists(st.sampled_from(CSV_BITS), max_size=40).map("".join))

OPTION_VALUES = st.one_of(
    st.text(max_size=20),
    st.lists(st.sampled_from(["1", "-1.5", "0", "nan", "inf", "1e999", "x", "", " ", "1e300", "0.45"]),
             min_size=1, max_size=6).map(",".join),
)
DT = st.sampled_from(["0.1", "0.05", "0.5", "0", "-0.1", "nan", "inf", "1e-300", "fast", "", "1e308"])
DURATION = st.sampled_from(["1", "2", "0.5", "0", "-1", "1.05", "inf", "nan", "1e308", "x", ""])


# -------------------------------------------------------------------------------------
# helpers

def _check_robot_text(text: str) -> None:
    try:
        robot = wheelsim.parse_robot(text, "fuzz.yaml")
    except WheelsimError as exc:
        assert str(exc).startswith("fuzz.yaml"), str(exc)
        assert "\n" not in str(exc).strip() or "YAML" in str(exc), str(exc)
        return
    try:
        kin = Kinematics.of(robot)
        an = analyze(kin)
    except WheelsimError:
        return
    for x in [*kin.M.ravel(), *kin.W.ravel(), *an.singular_values]:
        assert math.isfinite(x), (robot, kin.M, kin.W)


def run_main(args: list[str]) -> tuple[int, str, str]:
    from wheelsim.cli import main

    out, err = io.StringIO(), io.StringIO()
    before = signal.getsignal(signal.SIGTERM)
    code: Any = 0
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            main(args)
    except SystemExit as exc:
        code = exc.code
    finally:
        signal.signal(signal.SIGTERM, before)
    return int(code or 0), out.getvalue(), err.getvalue()


def _check_cli(args: list[str]) -> tuple[int, str, str]:
    code, out, err = run_main(args)
    assert code in (0, 1, 2), (code, args, err)
    assert "Traceback" not in err, err
    if code == 1:
        errors = [line for line in err.splitlines() if line.startswith("wheelsim: error: ")]
        others = [line for line in err.splitlines() if line.strip() and not line.startswith("wheelsim: ")]
        assert len(errors) == 1 and not others, (args, err)
    if code == 0 and "--json" in args:
        json.loads(out, parse_constant=lambda name: pytest.fail(f"{name} in JSON: {args}"))
    return code, out, err


# -------------------------------------------------------------------------------------
# tests

@fast(70)
@given(robot_documents())
def test_random_robot_documents(doc: Any) -> None:
    _check_robot_text(yaml.safe_dump(doc, allow_unicode=True))


@fast(40)
@given(yaml_texts)
def test_random_yaml_text(text: str) -> None:
    _check_robot_text(text)


@fast(30)
@given(st.one_of(yaml_texts, anything.map(lambda d: yaml.safe_dump(d))), csv_texts)
def test_random_schedules(yaml_text: str, csv_text: str) -> None:
    from wheelsim.simulation import schedule_files as schedule

    for parse, text in ((schedule.parse_yaml_schedule, yaml_text), (schedule.parse_csv_schedule, csv_text)):
        try:
            parse(text, "fuzz-schedule")
        except WheelsimError:
            pass


@fast(30)
@given(st.sampled_from(["matrix", "inverse", "info"]), OPTION_VALUES, st.sampled_from(
    ["mecanum", "differential", "omni3", "skid_steer"]), st.sampled_from(["text", "json", "csv", "c", "xml", ""]))
def test_random_robot_command_options(command: str, value: str, robot: str, fmt: str) -> None:
    args = [command, str(ROBOTS / f"{robot}.yaml")]
    if command == "inverse":
        args += ["--twist", value, "--json"]
    elif command == "matrix":
        args += ["--format", fmt]
    else:
        args += ["--json"]
    _check_cli(args)


RUN_EXISTS = (Path(__file__).resolve().parent.parent / "wheelsim" / "cli" / "run_command.py").exists()


@pytest.mark.skipif(not RUN_EXISTS, reason="the run command does not exist yet")
@fast(30)
@given(st.sampled_from(["--omega", "--twist", "--initial"]), OPTION_VALUES, DT, DURATION,
       st.sampled_from(["mecanum", "differential", "omni3"]))
def test_random_run_options(option: str, value: str, dt: str, duration: str, robot: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        args = ["run", str(ROBOTS / f"{robot}.yaml"), "--dt", dt, "--duration", duration,
                "--out", str(Path(tmp) / "out"), "--max-frames", "3", "--size", "64x64", "--json"]
        args += [option, value] if option != "--initial" else ["--initial", value, "--twist", "0.1,0,0"]
        code, _, _ = _check_cli(args)
        leftovers = [p for p in Path(tmp).rglob(".wheelsim-*")]
        assert not leftovers, leftovers
        if code != 0:
            out = Path(tmp) / "out"
            assert not out.exists() or not list(out.iterdir()), list(out.iterdir())
