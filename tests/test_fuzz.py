"""Fuzzing: random robot documents, YAML text, schedules and option values never crash.

In-process, every refusal is a :class:`wheelsim.errors.WheelsimError` (nothing else may
escape parse_robot, the schedule parsers or Kinematics). Through ``wheelsim.cli.main``
the exit code is only ever 0, 1 or 2, an exit 1 prints exactly one ``wheelsim: error:``
line, and no exception escapes (a traceback would). About 300 examples in all, so the
whole file takes a few seconds.

A fuzz test that refuses every example proves nothing about the code behind the checks, so
the generators are mostly sound with some fuzz in each part, and the tests count: enough
random robot documents must reach Kinematics, enough robot texts must load, enough
schedules must resolve to a plan, enough ``inverse`` and ``run`` examples must exit 0.
What gets through is checked against values derived in this file, never the code's own:
a robot's wheel names and M (design.md's roller row) against the document the generator
wrote, or PyYAML's reading of a corrupted text; a schedule's per-step plan against one
resolved here by hand; ``inverse``'s wheel speeds against M twist and the max_speed scaling
worked out here; ``run``'s last pose against the closed-form arc of its constant twist.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wheelsim
from wheelsim.errors import KinematicsError, RobotFileError, ScheduleError, WheelsimError
from wheelsim.kinematics.jacobian import Kinematics, analyze
from wheelsim.simulation.schedule_files import (
    SegmentSchedule,
    TableSchedule,
    parse_csv_schedule,
    parse_yaml_schedule,
)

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


# -------------------------------------------------------------------------------------
# Robot text, schedules and inverse: mostly sound inputs, written out by the generator (so it
# knows what they say), then corrupted now and then. What gets through is checked against
# the generator's values, or against PyYAML's own reading of the corrupted text, with M
# built here from design.md's row; what is refused must be refused the documented way.

def _corrupt(draw: Any, text: str, bits: list[str]) -> str:
    """One to three random edits: a digit changed (the text often stays valid, saying something else),
    a bit inserted, a span deleted, a line doubled, a character replaced."""
    for _ in range(draw(st.integers(1, 3))):
        at = draw(st.integers(0, len(text)))
        edit = draw(st.sampled_from(["digit", "insert", "delete", "double", "replace"]))
        digits = [i for i, ch in enumerate(text) if ch.isdigit()]
        if edit == "digit" and digits:
            at = digits[draw(st.integers(0, len(digits) - 1))]
            text = text[:at] + draw(st.sampled_from("0123456789")) + text[at + 1:]
        elif edit == "insert":
            text = text[:at] + draw(st.sampled_from(bits)) + text[at:]
        elif edit == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 8)):]
        elif edit == "double":
            lines = text.splitlines(keepends=True) or [""]
            i = draw(st.integers(0, len(lines) - 1))
            text = "".join(lines[:i + 1] + lines[i:])
        else:
            text = text[:at] + draw(st.characters(max_codepoint=0x2FFF)) + text[at + 1:]
    return text


def _one_line(exc: WheelsimError, source: str) -> None:
    """A refusal the documented way: the project's error, naming the source, in one printable line."""
    message = str(exc)
    assert message.startswith(source), message
    assert message.isprintable() and "Traceback" not in message, repr(message)


def model_m(doc: Any) -> np.ndarray | None:
    """M from a robot document's numbers (design.md, The model: roller row (1/a) [1 tan phi] R(theta)^T
    [[1, 0, -dy], [0, 1, dx]]); None unless every wheel is a driven roller wheel with plain numbers."""
    unit = doc.get("angle_unit", "deg")
    if unit not in ("deg", "rad"):
        return None
    rows = []
    for wheel in doc["wheels"]:
        if wheel.get("type", "roller") != "roller" or wheel.get("driven", True) is not True:
            return None
        try:
            values = {k: float(wheel.get(k, 0.0)) for k in ("a", "theta", "dx", "dy", "phi")}
        except (TypeError, ValueError):
            return None
        if unit == "rad":  # seed_row takes degrees
            values["theta"], values["phi"] = math.degrees(values["theta"]), math.degrees(values["phi"])
        rows.append(seed_row(values))
    return np.array(rows)


@st.composite
def sound_robots(draw: Any) -> dict[str, Any]:
    """A valid robot of 1 to 5 driven roller wheels, angles in degrees or radians."""
    unit = draw(st.sampled_from(["deg", "rad", None]))
    k = math.pi / 180 if unit == "rad" else 1.0
    count = draw(st.integers(1, 5))
    names = draw(st.lists(st.from_regex(r"[a-z][a-z0-9_-]{0,7}", fullmatch=True), min_size=count, max_size=count,
                          unique=True))
    wheel_list = []
    for name in names:
        wheel: dict[str, Any] = {"name": name, "a": draw(st.floats(0.01, 1.0)), "dx": draw(st.floats(-1, 1)),
                                 "dy": draw(st.floats(-1, 1))}
        if draw(MOSTLY):
            wheel["theta"] = draw(st.floats(-180, 180)) * k
        if draw(MOSTLY):
            wheel["phi"] = draw(st.floats(-60, 60)) * k
        if draw(st.booleans()):
            wheel["max_speed"] = draw(st.floats(1, 50))
        wheel_list.append(wheel)
    doc: dict[str, Any] = {"name": draw(st.from_regex(r"[a-z][a-z0-9_]{0,7}", fullmatch=True)), "wheels": wheel_list}
    if unit is not None:
        doc["angle_unit"] = unit
    if draw(st.booleans()):
        doc["description"] = draw(st.text(max_size=12))
    if draw(st.booleans()):
        doc["body"] = {"length": draw(st.floats(0.1, 2)), "width": draw(st.floats(0.1, 2))}
    return doc


@st.composite
def robot_texts(draw: Any) -> tuple[str, dict[str, Any] | None, str]:
    """(text, the document it says, kind): a sound robot written as YAML half the time; the document
    is None when the text has been ``corrupted`` (a third) or is YAML-ish ``noise`` (a sixth)."""
    kind = draw(st.sampled_from(["corrupted", "sound", "noise", "sound", "corrupted", "sound"]))
    if kind == "noise":
        return draw(yaml_texts), None, kind
    doc = draw(sound_robots())
    text = yaml.safe_dump(doc, default_flow_style=draw(st.sampled_from([False, None, True])),
                          sort_keys=draw(st.booleans()), allow_unicode=True)
    if draw(st.booleans()):
        text = "# a robot\n" + text
    if kind == "corrupted":
        return _corrupt(draw, text, YAML_BITS), None, kind
    return text, doc, kind


def _check_robot_yaml(text: str, sound: dict[str, Any] | None) -> bool:
    """A sound text must load as the robot it says; any text is a clean refusal or a robot whose
    wheels, names and M are what PyYAML reads in the same text. True when it loaded."""
    try:
        robot = wheelsim.parse_robot(text, "fuzz.yaml")
    except WheelsimError as exc:
        assert sound is None, f"a sound robot was refused: {exc}\n{text}"
        assert isinstance(exc, RobotFileError), repr(exc)
        assert str(exc).startswith("fuzz.yaml"), str(exc)
        assert "\n" not in str(exc).strip() or "YAML" in str(exc), str(exc)
        return False
    doc = sound if sound is not None else yaml.safe_load(text)
    assert isinstance(doc, dict) and isinstance(doc.get("wheels"), list), (text, doc)
    assert robot.name == str(doc["name"])
    assert [w.name for w in robot.wheels] == [str(w["name"]) for w in doc["wheels"]], (text, robot)
    kin = Kinematics.of(robot)
    expected = model_m(doc)
    if expected is not None:
        assert list(kin.wheels) == [str(w["name"]) for w in doc["wheels"]]
        np.testing.assert_allclose(kin.M, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    elif sound is not None:
        pytest.fail(f"a sound robot has no M built here: {doc}")
    return True


def test_random_yaml_text() -> None:
    """Robot YAML, sound or corrupted: a sound one is the robot it says (names, M from design.md's row);
    anything else is a clean RobotFileError or a robot as PyYAML reads the text. Many load (counted)."""
    loaded: list[tuple[str, bool]] = []

    @fast(40)
    @given(robot_texts())
    def one_text(case: tuple[str, dict[str, Any] | None, str]) -> None:
        text, doc, kind = case
        loaded.append((kind, _check_robot_yaml(text, doc)))

    one_text()
    assert len(loaded) == 40, len(loaded)
    sound, refused = loaded.count(("sound", True)), [ok for _, ok in loaded].count(False)
    assert sound >= 12, f"only {sound} sound texts of 40 loaded: {loaded}"
    corrupted = loaded.count(("corrupted", True))
    assert corrupted >= 2, f"only {corrupted} corrupted texts of 40 loaded (checked against PyYAML): {loaded}"
    assert refused >= 6, f"only {refused} of 40 texts were refused: {loaded}"


SCHEDULE_ROBOTS = ["mecanum", "differential", "omni3"]
SCHEDULE_DT = [0.1, 0.25, 0.5]


def wheel_names(robot: str) -> list[str]:
    """The wheel names of a robot in robots/, in file order, read here from the file."""
    return [str(w["name"]) for w in yaml.safe_load((ROBOTS / f"{robot}.yaml").read_text())["wheels"]]


@dataclass
class ScheduleCase:
    """A generated schedule: its text, and what the generator knows about it.

    ``plan`` is what the text says when it is sound (the segments as dicts, or the table as
    step counts and values); ``broken`` names a deliberate break the contract refuses, with
    the field the refusal must name; ``corrupted``: random edits, outcome unknown.
    """

    robot: str
    dt: float
    text: str
    plan: Any
    broken: tuple[str, str] | None = None
    corrupted: bool = False
    table: bool = False


def _twist_for(draw: Any, robot: str) -> list[float]:
    v = 0.0 if robot == "differential" else draw(st.floats(-1, 1))  # differential: v is a lost direction
    return [draw(st.floats(-1, 1)), v, draw(st.floats(-2, 2))]


CASE_KINDS = ["sound", "broken", "sound", "corrupted", "sound", "broken"]
"""Half sound, a third broken on purpose, a sixth corrupted at random."""
SEGMENT_BREAKS = ["duration", "negative", "off grid", "count", "both", "unknown", "text", "empty"]
TABLE_BREAKS = ["first", "order", "twice", "missing", "stranger", "text", "short", "one row", "off grid"]


@st.composite
def segment_schedules(draw: Any, kinds: list[str] = CASE_KINDS, breaks: list[str] = SEGMENT_BREAKS) -> ScheduleCase:
    """YAML segments (wheel speeds, body twists, world-frame twists), each a whole number of steps of dt."""
    robot, dt = draw(st.sampled_from(SCHEDULE_ROBOTS)), draw(st.sampled_from(SCHEDULE_DT))
    n = len(wheel_names(robot))
    segments: list[dict[str, Any]] = []
    for _ in range(draw(st.integers(1, 4))):
        seg: dict[str, Any] = {"duration": round(draw(st.integers(1, 6)) * dt, 12)}
        kind = draw(st.sampled_from(["omega", "twist", "world"] if robot != "differential" else ["omega", "twist"]))
        if kind == "omega":
            seg["omega"] = draw(st.lists(st.floats(-3, 3), min_size=n, max_size=n))
        elif kind == "twist":
            seg["twist"] = _twist_for(draw, robot)
            if draw(st.booleans()):
                seg["frame"] = "body"
        else:
            seg["twist"], seg["frame"] = [draw(st.floats(-1, 1)), draw(st.floats(-1, 1)), draw(st.floats(-2, 2))], "world"
        segments.append(seg)
    sound = [dict(seg) for seg in segments]
    broken = None
    kind = draw(st.sampled_from(kinds))
    if kind == "broken":  # a break the contract refuses, and the field the refusal must name
        i = draw(st.integers(0, len(segments) - 1))
        seg, name = segments[i], f"segments[{i}]"
        key = "omega" if "omega" in seg else "twist"
        how = draw(st.sampled_from(breaks))
        if how == "duration":
            del seg["duration"]
            broken = (how, name)
        elif how == "negative":
            seg["duration"] = -seg["duration"]
            broken = (how, f"{name}.duration")
        elif how == "off grid":
            seg["duration"] += dt / 3
            broken = (how, f"{name}.duration")
        elif how == "count":
            seg.pop("twist", None), seg.pop("frame", None)
            seg["omega"] = [1.0] * (n + draw(st.sampled_from([1, -1])))
            broken = (how, f"{name}.omega")
        elif how == "both":
            seg["omega" if key == "twist" else "twist"] = [0.0] * (3 if key == "omega" else n)
            broken = (how, name)
        elif how == "unknown":
            seg[draw(st.sampled_from(["speed", "t", "omegas", "Duration"]))] = 1
            broken = (how, name)
        elif how == "text":
            j = draw(st.integers(0, len(seg[key]) - 1))
            seg[key][j] = draw(st.sampled_from(["x", None, True, [1], float("nan"), float("inf")]))
            broken = (how, f"{name}.{key}[{j}]")
        else:
            segments = []
            broken = (how, "segments")
    doc: Any = segments
    if draw(st.booleans()):
        doc = {"segments": segments, **({"description": draw(st.text(max_size=10))} if draw(st.booleans()) else {})}
    text = yaml.safe_dump(doc, default_flow_style=draw(st.sampled_from([False, None, True])), allow_unicode=True)
    if kind == "corrupted":
        return ScheduleCase(robot, dt, _corrupt(draw, text, YAML_BITS), None, corrupted=True)
    return ScheduleCase(robot, dt, text, None if broken else sound, broken)


def hand_segment_plan(robot: str, segments: list[dict[str, Any]], dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-step wheel speeds (N, n) and twists (N, 3) of YAML segments, resolved here by hand: M from
    the file's numbers (design.md's row), W = pinv(M) for roller wheels; a world-frame (xdot, ydot, r)
    is held per step as (u, v) = R(-psi_mid) (xdot, ydot) / sinc(r dt / 2), psi_mid the step's mid
    heading (schedule_files' docstring), the heading starting at the one the segments before reached."""
    m = seed_m(robot)
    w_map = np.linalg.pinv(m)
    omegas, twists, heading = [], [], 0.0
    for seg in segments:
        steps = round(float(seg["duration"]) / dt)
        if "omega" in seg:
            omega = np.array(seg["omega"], dtype=float)
            twist = w_map @ omega
        elif seg.get("frame", "body") == "world":
            xdot, ydot, r = (float(x) for x in seg["twist"])
            h = r * dt / 2
            scale = math.sin(h) / h if h else 1.0
            for k in range(steps):
                mid = heading + (k + 0.5) * r * dt
                c, s = math.cos(mid), math.sin(mid)
                twist = np.array([(c * xdot + s * ydot) / scale, (-s * xdot + c * ydot) / scale, r])
                omegas.append(m @ twist)
                twists.append(twist)
            heading += steps * dt * r
            continue
        else:
            twist = np.array(seg["twist"], dtype=float)
            omega = m @ twist
        omegas += [omega] * steps
        twists += [twist] * steps
        heading += steps * dt * float(twist[2])
    return np.array(omegas), np.array(twists)


@st.composite
def table_schedules(draw: Any, kinds: list[str] = CASE_KINDS, breaks: list[str] = TABLE_BREAKS) -> ScheduleCase:
    """CSV tables: wheel columns in any order, rows on the grid of dt, hold or linear."""
    robot, dt = draw(st.sampled_from(SCHEDULE_ROBOTS)), draw(st.sampled_from(SCHEDULE_DT))
    columns = list(draw(st.permutations(wheel_names(robot))))
    rows = draw(st.integers(2, 5))
    steps = [0]
    for _ in range(rows - 1):
        steps.append(steps[-1] + draw(st.integers(1, 4)))
    values = [draw(st.lists(st.floats(-3, 3), min_size=len(columns), max_size=len(columns))) for _ in steps]
    interp = draw(st.sampled_from([None, "hold", "linear"]))
    header, times = ["t", *columns], [repr(round(k * dt, 12)) for k in steps]
    cells = [[t, *map(repr, row)] for t, row in zip(times, values)]
    broken = None
    kind = draw(st.sampled_from(kinds))
    if kind == "broken":
        how = draw(st.sampled_from(breaks))
        i = draw(st.integers(1, rows - 1))
        if how == "first":
            cells[0][0] = repr(dt)
            broken = (how, "t")
        elif how == "order":
            cells[i][0] = cells[i - 1][0]
            broken = (how, "t")
        elif how == "twice":
            header[-1] = header[1]
            broken = (how, header[1])
        elif how == "missing":
            header, cells = header[:-1], [row[:-1] for row in cells]
            broken = (how, "")
        elif how == "stranger":
            header[-1] = header[-1].upper()
            broken = (how, header[-1])
        elif how == "text":
            j = draw(st.integers(1, len(header) - 1))
            cells[i][j] = draw(st.sampled_from(["x", "nan", "inf", "1e999", "1_0", "", "0x10"]))
            broken = (how, header[j])
        elif how == "short":
            cells[i] = cells[i][:-1]
            broken = (how, "")
        elif how == "one row":
            cells = cells[:1]
            broken = (how, "")
        else:
            cells[i][0] = repr(round((steps[i] + 1 / 3) * dt, 12))  # held rows must start on the grid
            interp = "hold"
            broken = (how, "t")
    lines = [",".join(header)] + [",".join(row) for row in cells]
    if draw(st.booleans()):  # comments and blank lines are ignored
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(["", "# a note", "   ", "#t,x"])))
    if interp is not None:
        lines.insert(draw(st.integers(0, len(lines))), f"# interpolate: {interp}")
    text = "\n".join(lines) + draw(st.sampled_from(["\n", "", "\n\n"]))
    plan = (columns, steps, [float(t) for t in times], values, interp or "hold")
    if kind == "corrupted":
        return ScheduleCase(robot, dt, _corrupt(draw, text, CSV_BITS), None, corrupted=True, table=True)
    return ScheduleCase(robot, dt, text, None if broken else plan, broken, table=True)


def hand_table_plan(robot: str, plan: Any) -> tuple[np.ndarray, str]:
    """Wheel speeds of a table at every step, in the robot's wheel order, resolved here by hand from
    the rows' step numbers: ``hold`` (N, n), the row in force at each step's start; ``linear``
    (N+1, n), the straight line between the rows around each t_k."""
    columns, steps, _, values, interp = plan
    order = [columns.index(name) for name in wheel_names(robot)]
    rows = np.array(values)[:, order]
    total = steps[-1]
    if interp == "hold":
        return np.array([rows[max(i for i, k0 in enumerate(steps) if k0 <= k)] for k in range(total)]), interp
    out = []
    for k in range(total + 1):
        i = min(max(i for i, k0 in enumerate(steps) if k0 <= k), len(steps) - 2)
        f = (k - steps[i]) / (steps[i + 1] - steps[i])
        out.append(rows[i] + f * (rows[i + 1] - rows[i]))
    return np.array(out), interp


def _refused(exc: WheelsimError, case: ScheduleCase) -> None:
    """A schedule refused the documented way: a ScheduleError (or, for a twist the robot cannot
    make, a KinematicsError) naming the schedule, on one line; a deliberate break names its field."""
    assert isinstance(exc, (ScheduleError, KinematicsError)), repr(exc)
    _one_line(exc, "fuzz-schedule")
    assert exc.source == "fuzz-schedule", (exc.source, str(exc))
    if case.broken is not None and case.broken[1]:
        assert (exc.field or "").startswith(case.broken[1]), (case.broken, str(exc), case.text)


def _as_float(x: Any) -> float:
    return float(x)  # PyYAML reads 1e-3 as a string, the project's loader as a number


def _read_table(text: str) -> tuple[list[str], None, list[float], list[list[float]], None]:
    """A CSV schedule read here the plain way (blank and # lines skipped, cells split on commas)."""
    lines = [[c.strip() for c in line.split(",")] for line in text.splitlines()
             if line.strip() and not line.strip().startswith("#")]
    rows = [[float(c) for c in row] for row in lines[1:]]
    return lines[0][1:], None, [row[0] for row in rows], [row[1:] for row in rows], None


def _check_schedule(case: ScheduleCase) -> bool:
    """Parse and resolve; True when a plan came out and was checked against the hand-resolved one."""
    from wheelsim.simulation.plan import resolve  # what run and simulate use to turn a schedule into steps

    table = case.table
    parse = parse_csv_schedule if table else parse_yaml_schedule
    try:
        schedule = parse(case.text, "fuzz-schedule")
        plan = resolve(schedule, Kinematics.of(wheelsim.load_robot(ROBOTS / f"{case.robot}.yaml")), case.dt)
    except WheelsimError as exc:
        assert case.plan is None, f"a sound schedule was refused: {exc}\n{case.text}"
        _refused(exc, case)
        return False
    assert case.broken is None, f"{case.broken[0]!r} was not refused: {case.text!r}"
    m_pinv = np.linalg.pinv(seed_m(case.robot))
    if table:
        columns, _, times, values, _ = case.plan if case.plan is not None else _read_table(case.text)
        assert isinstance(schedule, TableSchedule)
        assert list(schedule.columns) == columns and list(schedule.times) == times, (schedule, case.text)
        np.testing.assert_array_equal(schedule.values, np.array(values))
        if case.plan is None:
            return True  # corrupted: read the same as by hand; its steps are the sound tables' job
        omega, mode = hand_table_plan(case.robot, case.plan)
        assert schedule.interp == mode and plan.mode == mode and plan.steps == case.plan[1][-1]
        np.testing.assert_allclose(plan.omega, omega, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(plan.twist, omega @ m_pinv.T, rtol=1e-9, atol=1e-12)
        return True
    assert isinstance(schedule, SegmentSchedule)
    segments = case.plan
    if segments is None:  # corrupted but accepted: it must say what PyYAML reads in the same text
        seen = yaml.safe_load(case.text)
        segments = seen["segments"] if isinstance(seen, dict) else seen
    assert len(schedule.segments) == len(segments), (schedule, segments)
    for got, seg in zip(schedule.segments, segments):
        assert got.duration == _as_float(seg["duration"])
        assert got.omega == (None if "omega" not in seg else tuple(map(_as_float, seg["omega"])))
        assert got.twist == (None if "twist" not in seg else tuple(map(_as_float, seg["twist"])))
        assert got.frame == seg.get("frame", "body")
    omega, twist = hand_segment_plan(case.robot, segments, case.dt)
    assert plan.mode == "hold" and plan.steps == len(omega), (plan.steps, len(omega))
    np.testing.assert_allclose(plan.omega, omega, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(plan.twist, twist, rtol=1e-9, atol=1e-9)
    return True


def test_random_schedules() -> None:
    """YAML segments and CSV tables, sound, broken on purpose or corrupted: a sound one resolves to
    the plan resolved here by hand, a broken one is refused naming its field, anything else is a
    clean ScheduleError or what PyYAML / a plain CSV reading sees in the text. Counted."""
    seen: list[tuple[str, str, bool]] = []

    @fast(30)
    @given(segment_schedules(), table_schedules())
    def one_pair(segments: ScheduleCase, table: ScheduleCase) -> None:
        for case in (segments, table):
            kind = "corrupted" if case.corrupted else "broken" if case.broken else "sound"
            seen.append(("csv" if case.table else "yaml", case.broken[0] if case.broken else kind, _check_schedule(case)))

    one_pair()
    assert len(seen) == 60, len(seen)
    for kind in ("yaml", "csv"):
        planned = seen.count((kind, "sound", True))
        refused = sum(1 for k, _, ok in seen if k == kind and not ok)
        # 15-17 of 30 of each when this file runs alone, 8 seen in one run beside other files
        assert planned >= 6, f"only {planned} of 30 {kind} schedules were resolved and checked: {seen}"
        assert refused >= 3, f"only {refused} of 30 {kind} schedules were refused: {seen}"


@pytest.mark.parametrize("table, how", [(False, how) for how in SEGMENT_BREAKS] + [(True, how) for how in TABLE_BREAKS])
def test_every_schedule_break_is_refused_naming_its_field(table: bool, how: str) -> None:
    """Each deliberate break (the fuzz above draws some of them), three random schedules each."""
    refused: list[bool] = []

    @fast(3)
    @given((table_schedules if table else segment_schedules)(kinds=["broken"], breaks=[how]))
    def one_case(case: ScheduleCase) -> None:
        assert case.broken is not None and case.broken[0] == how
        refused.append(not _check_schedule(case))

    one_case()
    assert refused == [True] * 3, refused


INVERSE_ROBOTS = ["mecanum", "differential", "omni3", "skid_steer"]
LOST_V = {"differential", "skid_steer"}
"""Robots whose M has a zero v column (every wheel at theta 0, phi 0): a twist with v != 0 is lost."""


def max_speeds(robot: str) -> np.ndarray:
    """The wheels' max_speed (rad/s) as the file gives them (inf where it gives none)."""
    doc = yaml.safe_load((ROBOTS / f"{robot}.yaml").read_text())
    return np.array([float(w.get("max_speed", math.inf)) for w in doc["wheels"]])


@st.composite
def inverse_arguments(draw: Any) -> tuple[str, str, np.ndarray | None, bool]:
    """(robot, --twist value, the twist it says or None for fuzz, --strict): mostly sound twists,
    some with a v the robot has lost, some needing a wheel past its max_speed, some fuzz."""
    robot = draw(st.sampled_from(INVERSE_ROBOTS))
    kind = draw(st.sampled_from(["fast", "sound", "lost", "sound", "fuzz", "sound"]))
    if kind == "fuzz":
        return robot, draw(OPTION_VALUES), None, draw(st.booleans())
    twist = [draw(st.floats(-1, 1)), draw(st.floats(-1, 1)), draw(st.floats(-2, 2))]
    if robot in LOST_V:
        twist[1] = draw(st.sampled_from([-1.0, 1.0])) * draw(st.floats(0.01, 1)) if kind == "lost" else 0.0
    if kind == "fast":
        twist = [x * draw(st.floats(5, 20)) for x in twist]
        twist[0] = twist[0] or 3.0
    text = ",".join(draw(st.sampled_from([repr, lambda x: f"{x:.6g}", lambda x: f" {x!r}"]))(x) for x in twist)
    return robot, text, np.array([float(x) for x in text.split(",")]), draw(st.booleans())


def _check_inverse(robot: str, value: str, twist: np.ndarray | None, strict: bool) -> str:
    """Run ``inverse --json``; a twist the robot can make comes back as omega = M twist with M built
    here from the file (scaled down as a whole to the busiest wheel's max_speed unless --strict).
    Returns what happened: ``omega`` or ``scaled`` (checked), ``lost`` or ``over`` (refused as they
    must be), ``fuzz <exit code>``."""
    args = ["inverse", str(ROBOTS / f"{robot}.yaml"), "--twist", value, "--json"] + (["--strict"] if strict else [])
    code, out, err = _check_cli(args)
    assert code != 2 or twist is None, (args, err)  # a well-formed twist is never a usage error
    if twist is None:
        if code == 0:  # fuzz that parsed: it must still be three finite numbers, as the option says
            assert np.isfinite(json.loads(out)["asked"]).all()
        return f"fuzz {code}"
    m, top = seed_m(robot), max_speeds(robot)
    need = m @ twist
    scale = min(1.0, float(np.min(top / np.maximum(np.abs(need), 1e-300))))
    if robot in LOST_V and twist[1] != 0:
        assert code == 1 and "--twist" in err and "lateral v" in err, (args, err)  # refused, never projected
        return "lost"
    if strict and scale < 1 - 1e-9:
        assert code == 1 and "--twist" in err and "max_speed" in err, (args, err)
        return "over"
    assert code == 0 and not err, (args, err)
    result = json.loads(out)
    assert result["wheels"] == wheel_names(robot) and result["asked"] == list(twist)
    np.testing.assert_allclose(result["scale"], scale, rtol=1e-12)
    np.testing.assert_allclose(result["twist"], scale * twist, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(result["omega"], scale * need, rtol=1e-9, atol=1e-12)
    busiest = wheel_names(robot)[int(np.argmax(np.abs(need) / top))]
    assert (busiest in result["limited_by"]) == (scale < 1), (result, busiest, scale)
    return "scaled" if scale < 1 else "omega"


def test_random_twists_reach_inverse() -> None:
    """Fuzzed ``inverse --twist``: never a crash; most examples exit 0 and are omega = M twist by hand."""
    seen: list[str] = []

    @fast(30)
    @given(inverse_arguments())
    def one_twist(arguments: tuple[str, str, np.ndarray | None, bool]) -> None:
        seen.append(_check_inverse(*arguments))

    one_twist()
    assert len(seen) == 30, seen
    reached = seen.count("omega") + seen.count("scaled")
    assert reached >= 12, f"only {reached} of 30 inverse runs gave wheel speeds checked by hand: {seen}"
    assert seen.count("scaled") >= 2 and seen.count("lost") + seen.count("over") >= 2, seen


@fast(20)
@given(st.sampled_from(["matrix", "info"]), st.sampled_from(["mecanum", "differential", "omni3", "skid_steer"]),
       st.sampled_from(["json", "text", "json", "csv", "c", "xml", "", "JSON"]))
def test_random_robot_command_options(command: str, robot: str, fmt: str) -> None:
    """``matrix --format`` and ``info``: never a crash; matrix's JSON M is the one built here from the file."""
    args = [command, str(ROBOTS / f"{robot}.yaml")] + (["--format", fmt] if command == "matrix" else ["--json"])
    code, out, err = _check_cli(args)
    if command == "matrix" and fmt not in ("json", "text", "csv", "c"):
        assert code == 1 and err.startswith("wheelsim: error: --format: unknown format"), (args, code, err)
        return
    assert code == 0, (args, code, err)
    if command == "matrix" and fmt == "json":
        result = json.loads(out)
        np.testing.assert_allclose(result["M"], seed_m(robot), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.array(result["W"]) @ seed_m(robot) @ [1, 0, 0], [1, 0, 0], atol=1e-12)
    elif command == "info":
        assert json.loads(out)["wheels"] == wheel_names(robot)
