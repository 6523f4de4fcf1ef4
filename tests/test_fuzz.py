"""Fuzzing: random robot documents, YAML text, schedules and option values never crash.

In-process, every refusal is a :class:`wheelsim.errors.WheelsimError` (nothing else may
escape parse_robot, the schedule parsers or Kinematics). Through ``wheelsim.cli.main``
the exit code is only ever 0, 1 or 2, an exit 1 prints exactly one ``wheelsim: error:``
line, and no exception escapes (a traceback would). About 200 examples in all, so the
whole file takes a few seconds.

A fuzz test that refuses every example proves nothing about the code behind the checks, so
the generators are mostly sound with some fuzz in each part, and the tests count: enough
random robot documents must reach Kinematics, and enough ``run`` examples must exit 0, each
then checked against the closed-form arc of its constant twist.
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

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wheelsim
from wheelsim.errors import WheelsimError
from wheelsim.kinematics.jacobian import Kinematics, analyze
from wheelsim.simulation.schedule_files import parse_csv_schedule, parse_yaml_schedule

ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def fast(examples: int) -> settings:
    """Few examples, reproducible (derandomized, no example database), no deadline."""
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# -------------------------------------------------------------------------------------
# strategies

WHEEL_KEYS = ["name", "type", "driven", "a", "theta", "dx", "dy", "phi", "d", "width"]
ROBOT_KEYS = ["name", "description", "angle_unit", "body", "wheels"]
UNKNOWN_KEYS = ["radius", "x", "wheel", "units"]  # near misses, added to one document in four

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


SOUND_WHEEL = {
    "name": st.sampled_from(["w0", "w1", "w2", "left", "right"]), "type": st.sampled_from(["roller", "fixed"]),
    "driven": st.booleans(), "a": st.floats(0.01, 1.0),
    "theta": st.floats(-180, 180), "phi": st.floats(-60, 60), "width": st.floats(0.01, 0.2),
}
SOUND_ROBOT = {
    "name": st.sampled_from(["fuzz", "b-2", "c_3"]), "description": st.text(max_size=12), "angle_unit": st.just("deg"),
    "body": st.fixed_dictionaries({"length": st.floats(0.1, 2), "width": st.floats(0.1, 2)}),
}


MOSTLY = st.sampled_from([True, True, True, False])
"""True three times in four (hypothesis leans towards the first element, so a little more)."""


def _sound_or_fuzz(draw: Any, sound: Any) -> Any:
    """A sound value three times in four (when the key has one), else anything at all."""
    if sound is not None and draw(MOSTLY):
        return draw(sound)
    return draw(st.one_of(numbers, scalars, anything))


@st.composite
def wheels(draw: Any) -> dict[str, Any]:
    """A wheel that is often right: known keys with mostly sound values, sometimes odd ones."""
    keys = draw(st.lists(st.sampled_from(WHEEL_KEYS), unique=True, max_size=6))
    wheel: dict[str, Any] = {"name": draw(st.sampled_from(["w0", "w1", "w2", "left", "right", "w0"]))}
    wheel.update({"a": 0.1, "dx": draw(st.floats(-1, 1)), "dy": draw(st.floats(-1, 1))})
    for key in keys:
        wheel[key] = _sound_or_fuzz(draw, SOUND_WHEEL.get(key))
    if wheel.get("type") == "fixed":
        wheel.pop("phi", None)  # a fixed wheel has no rollers; keeping phi would refuse most fixed wheels
    return wheel


@st.composite
def robot_documents(draw: Any) -> Any:
    wheel_list = draw(st.lists(wheels(), min_size=0 if not draw(MOSTLY) else 1, max_size=5))
    if draw(MOSTLY):  # mostly distinct names, so that many documents are valid robots
        for i, wheel in enumerate(wheel_list):
            wheel["name"] = f"w{i}"
    doc: dict[str, Any] = {"name": "fuzz", "wheels": wheel_list}
    for key in draw(st.lists(st.sampled_from(ROBOT_KEYS), unique=True, max_size=3)):
        doc[key] = _sound_or_fuzz(draw, SOUND_ROBOT.get(key))
    if not draw(MOSTLY):  # one near-miss key, in the document or in one of its wheels
        target = draw(st.sampled_from([doc, *wheel_list]))
        target[draw(st.sampled_from(UNKNOWN_KEYS))] = draw(scalars)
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

def _check_robot_text(text: str) -> bool:
    """Parse, build and analyse; True when the text was a robot whose M, W and analysis were checked."""
    try:
        robot = wheelsim.parse_robot(text, "fuzz.yaml")
    except WheelsimError as exc:
        assert str(exc).startswith("fuzz.yaml"), str(exc)
        assert "\n" not in str(exc).strip() or "YAML" in str(exc), str(exc)
        return False
    try:
        kin = Kinematics.of(robot)
        an = analyze(kin)
    except WheelsimError as exc:
        assert str(exc), robot  # a refusal of a valid robot still says why
        return False
    for x in [*kin.M.ravel(), *kin.W.ravel(), *an.singular_values]:
        assert math.isfinite(x), (robot, kin.M, kin.W)
    assert kin.M.shape == (len(kin.wheels), 3) and kin.W.shape == (3, len(kin.wheels))
    return True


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

def test_random_robot_documents() -> None:
    """Random robot documents: a clean refusal or a robot with finite M, W; many are robots (counted)."""
    robots: list[bool] = []

    @fast(70)
    @given(robot_documents())
    def one_document(doc: Any) -> None:
        robots.append(_check_robot_text(yaml.safe_dump(doc, allow_unicode=True)))

    one_document()
    assert len(robots) == 70 and robots.count(True) >= 14, f"only {robots.count(True)} of {len(robots)} reached Kinematics"


@pytest.mark.parametrize("key", ["\n", " name", "", "\t", "a\u2028b"])
def test_odd_keys_are_named_on_one_line(key: str) -> None:
    """Found by the fuzzer: an unknown key '\\n' put a raw newline into the message's field."""
    text = yaml.safe_dump({"name": "odd", "wheels": [{"name": "w", "a": 0.1, "dx": 0, "dy": 0}], key: 1})
    with pytest.raises(WheelsimError) as info:
        wheelsim.parse_robot(text, "odd.yaml")
    message = str(info.value)
    assert message.startswith("odd.yaml:") and "unknown key" in message
    assert message.isprintable(), repr(message)


@fast(40)
@given(yaml_texts)
def test_random_yaml_text(text: str) -> None:
    _check_robot_text(text)


@fast(30)
@given(st.one_of(yaml_texts, anything.map(lambda d: yaml.safe_dump(d))), csv_texts)
def test_random_schedules(yaml_text: str, csv_text: str) -> None:
    for parse, text in ((parse_yaml_schedule, yaml_text), (parse_csv_schedule, csv_text)):
        try:
            parse(text, "fuzz-schedule")
        except WheelsimError as exc:
            assert str(exc).startswith("fuzz-schedule"), str(exc)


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


# -------------------------------------------------------------------------------------
# run: mostly sound options with some fuzz in each, so that a healthy share of the examples
# gets through the option checks into simulate and writes a trajectory we can check.

RUN_ROBOTS = ["mecanum", "differential", "omni3"]
GOOD_DT = ["0.1", "0.05", "0.25", "0.5"]


def seed_row(wheel: dict[str, float]) -> np.ndarray:
    """One roller wheel's row of M (1/a) [1 tan phi] R(theta)^T [[1, 0, -dy], [0, 1, dx]] (seed eq. 2.7), degrees."""
    th, phi = math.radians(wheel.get("theta", 0.0)), math.radians(wheel.get("phi", 0.0))
    rot_t = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    lever = np.array([[1.0, 0.0, -wheel["dy"]], [0.0, 1.0, wheel["dx"]]])
    return np.array([1.0, math.tan(phi)]) @ rot_t @ lever / wheel["a"]


def seed_m(robot: str) -> np.ndarray:
    """M of a robot in robots/, built here from the file's numbers (all roller wheels, angles in degrees)."""
    doc = yaml.safe_load((ROBOTS / f"{robot}.yaml").read_text())
    assert doc.get("angle_unit", "deg") == "deg" and all(w.get("type", "roller") == "roller" for w in doc["wheels"])
    return np.array([seed_row(w) for w in doc["wheels"]])


def arc(twist: np.ndarray, t: float, start: tuple[float, float, float]) -> np.ndarray:
    """Pose after time t at a constant body twist from ``start``: the closed-form circular arc (or line)."""
    u, v, r = twist
    x0, y0, p0 = start
    if abs(r) < 1e-14:
        return np.array([x0 + t * (u * math.cos(p0) - v * math.sin(p0)), y0 + t * (u * math.sin(p0) + v * math.cos(p0)), p0])
    p = p0 + r * t
    return np.array([x0 + (u * (math.sin(p) - math.sin(p0)) + v * (math.cos(p) - math.cos(p0))) / r,
                     y0 - (u * (math.cos(p) - math.cos(p0)) - v * (math.sin(p) - math.sin(p0))) / r, p])


def _numbers(count: int, low: float, high: float) -> Any:
    return st.lists(st.floats(low, high), min_size=count, max_size=count).map(lambda xs: ",".join(map(repr, xs)))


@st.composite
def run_arguments(draw: Any) -> tuple[str, str, str, str, str]:
    """(robot, option, value, dt, duration): each part sound three times in four, else fuzz."""
    robot = draw(st.sampled_from(RUN_ROBOTS))
    option = draw(st.sampled_from(["--omega", "--twist", "--initial"]))
    wheels = len(seed_m(robot))
    good = {"--omega": _numbers(wheels, -3, 3), "--initial": _numbers(3, -5, 5),
            "--twist": st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-2, 2)).map(
                lambda t: f"{t[0]!r},{0.0 if robot == 'differential' else t[1]!r},{t[2]!r}")}[option]
    value = draw(good if draw(MOSTLY) else OPTION_VALUES)
    dt = draw(st.sampled_from(GOOD_DT) if draw(MOSTLY) else DT)
    if draw(MOSTLY) and dt in GOOD_DT:
        duration = f"{draw(st.integers(1, 30)) * float(dt):g}"
    else:
        duration = draw(DURATION)
    return robot, option, value, dt, duration


def _check_run_outputs(robot: str, option: str, value: str, dt: str, duration: str, out: Path, stdout: str) -> None:
    """A successful run: its CSV has the grid of --duration/--dt and ends on the closed-form arc."""
    summary = json.loads(stdout)
    csv_path = out / f"{robot}.csv"
    assert summary["files"]["csv"] == str(csv_path) and sorted(p.name for p in out.iterdir()) == [csv_path.name]
    table = np.loadtxt(csv_path, delimiter=",", skiprows=1, ndmin=2)
    steps = round(float(duration) / float(dt))
    assert table.shape[0] == steps + 1 == summary["steps"] + 1
    np.testing.assert_allclose(table[:, 0], np.arange(steps + 1) * float(duration) / steps, rtol=1e-12, atol=1e-12)
    assert summary["final_time"] == pytest.approx(float(duration), rel=1e-12)
    assert list(table[-1, 1:4]) == summary["final_pose"]  # the CSV round-trips what the summary printed
    numbers = np.array([float(x) for x in value.split(",")])
    if option == "--initial":
        start, twist = (numbers[0], numbers[1], math.radians(numbers[2])), np.array([0.1, 0.0, 0.0])
    elif option == "--twist":
        start, twist = (0.0, 0.0, 0.0), numbers
    else:  # least-squares twist of the wheel speeds (differential: v is lost, the minimum-norm twist has v = 0)
        start, twist = (0.0, 0.0, 0.0), np.linalg.lstsq(seed_m(robot), numbers, rcond=None)[0]
    np.testing.assert_allclose(table[0, 1:4], start, rtol=0, atol=1e-12)
    np.testing.assert_allclose(table[0, 4:7], twist, rtol=0, atol=1e-9 * (1 + np.abs(twist).max()))
    expected = arc(twist, float(duration), start)
    np.testing.assert_allclose(table[-1, 1:4], expected, rtol=0, atol=1e-8 * (1 + np.abs(expected).max()))


def test_random_run_options_reach_the_simulator() -> None:
    """Fuzzed ``run`` options: never a crash; a healthy share gets through to simulate and is checked."""
    codes: list[int] = []

    @fast(30)
    @given(run_arguments())
    def one_run(arguments: tuple[str, str, str, str, str]) -> None:
        robot, option, value, dt, duration = arguments
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "out"
            args = ["run", str(ROBOTS / f"{robot}.yaml"), "--dt", dt, "--duration", duration,
                    "--out", str(out), "--no-png", "--no-gif", "--json"]
            args += [option, value] if option != "--initial" else ["--initial", value, "--twist", "0.1,0,0"]
            code, stdout, _ = _check_cli(args)
            codes.append(code)
            leftovers = list(Path(tmp).rglob(".wheelsim-*"))
            assert not leftovers, leftovers
            if code == 0:
                _check_run_outputs(robot, option, value, dt, duration, out, stdout)
            else:
                assert not out.exists() or not list(out.iterdir()), list(out.iterdir())

    one_run()
    # 30 derandomized examples (the same ones every run): about half reach simulate (16 with
    # hypothesis 6.17x), about a quarter are refused with exit 1, the rest are typer's exit 2.
    assert len(codes) == 30, codes
    assert codes.count(0) >= 8, f"only {codes.count(0)} of {len(codes)} runs reached the simulator: {codes}"
    assert codes.count(1) >= 4, f"only {codes.count(1)} of {len(codes)} runs were refused: {codes}"
