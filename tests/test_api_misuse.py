"""Misuse of the Python API gets the project's own error, in the API's words (never a flag
name like --dt, never a raw numpy ValueError/TypeError/AttributeError)."""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest

import wheelsim
from wheelsim import Kinematics, WheelsimError, simulate
from wheelsim.follow.path import load_path
from wheelsim.odometry.errorfile import load_errors
from wheelsim.odometry.logfile import read_log
from wheelsim.odometry.study import drift
from wheelsim.pictures.plot import write_layout_png
from wheelsim.simulation.integrate import integrate
from wheelsim.simulation.schedule_files import load_schedule

R = wheelsim.parse_robot("""\
name: m
wheels:
  - {name: a, a: 0.3, dx: 0.3,  dy: 0.2,  phi: 45}
  - {name: b, a: 0.3, dx: -0.3, dy: 0.2,  phi: -45}
  - {name: c, a: 0.3, dx: -0.3, dy: -0.2, phi: 45}
  - {name: d, a: 0.3, dx: 0.3,  dy: -0.2, phi: -45}
""")
CAR = wheelsim.load_robot("robots/car.yaml")
DIFF = wheelsim.load_robot("robots/differential.yaml")
ERRORS = "errors/differential_radius.yaml"
ONES = [1.0, 1.0, 1.0, 1.0]
RUN = simulate(R, omega=ONES, duration=1.0, dt=0.5)
PNG, GIF, HTML = (os.path.join(tempfile.gettempdir(), f"wheelsim-misuse.{ext}") for ext in ("png", "gif", "html"))

CASES = [
    ("ragged omega", lambda: simulate(R, omega=[[1, 1, 1, 1], [1, 1]]), "omega"),
    ("string omega", lambda: simulate(R, omega="1,1,1,1"), "omega"),
    ("complex omega", lambda: simulate(R, omega=np.array([1j, 1, 1, 1])), "omega"),
    ("dict omega", lambda: simulate(R, omega={"a": 1}), "omega"),
    ("scalar omega", lambda: simulate(R, omega=1.0), "omega"),
    ("nan omega", lambda: simulate(R, omega=[np.nan, 1, 1, 1]), "omega"),
    ("wrong count", lambda: simulate(R, omega=[1, 1]), "omega"),
    ("4-d omega", lambda: simulate(R, omega=np.ones((1, 1, 1, 4))), "omega"),
    ("dt None", lambda: simulate(R, omega=ONES, dt=None), "dt"),
    ("dt string", lambda: simulate(R, omega=ONES, dt="0.1"), "dt"),
    ("dt negative", lambda: simulate(R, omega=ONES, dt=-0.1), "dt"),
    ("dt off grid", lambda: simulate(R, omega=ONES, dt=0.3), "dt"),
    ("duration True", lambda: simulate(R, omega=ONES, duration=True), "duration"),
    ("duration nan", lambda: simulate(R, omega=ONES, duration=float("nan")), "duration"),
    ("per-step duration mismatch", lambda: simulate(R, omega=np.ones((5, 4)), duration=1.0), "duration"),
    ("two inputs", lambda: simulate(R, omega=ONES, twist=[0, 0, 0]), "twist"),
    ("no input", lambda: simulate(R), "omega"),
    ("schedule 5", lambda: simulate(R, schedule=5), "schedule"),
    ("schedule missing", lambda: simulate(R, schedule="/nonexistent.yaml"), "/nonexistent.yaml"),
    ("inputs list", lambda: simulate(R, [1, 1, 1, 1]), "inputs"),
    ("robot None", lambda: simulate(None, omega=ONES), "robot"),
    ("robot int", lambda: simulate(3, omega=ONES), "robot"),
    ("integrator", lambda: simulate(R, omega=ONES, integrator="verlet"), "integrator"),
    ("interp without csv", lambda: simulate(R, omega=ONES, interp="linear"), "interp"),
    ("interp unknown", lambda: simulate(R, omega=ONES, interp="cubic"), "interp"),
    ("initial short", lambda: simulate(R, omega=ONES, initial=(0, 0)), "initial"),
    ("initial string", lambda: simulate(R, omega=ONES, initial="0,0,0"), "initial"),
    ("initial inf", lambda: simulate(R, omega=ONES, initial=(0, np.inf, 0)), "initial"),
    ("steer without steered wheels", lambda: simulate(R, omega=ONES, steer=[0.1]), "steer"),
    ("steer with twist", lambda: simulate(CAR, twist=[0.1, 0, 0], steer=[0.1, 0.1]), "steer"),
    ("steer rows mismatch", lambda: simulate(CAR, omega=np.ones((5, 2)), steer=np.zeros((4, 2))), "steer"),
    ("steer count", lambda: simulate(CAR, omega=np.ones(2), steer=[0.1, 0.2, 0.3]), "steer"),
    ("twist impossible", lambda: simulate(wheelsim.load_robot("robots/differential.yaml"), twist=[0, 1, 0]), "twist"),
    ("twist wrong shape", lambda: simulate(R, twist=[1, 2]), "twist"),
    ("overflow", lambda: simulate(R, omega=[1e308, 1e308, -1e308, 1e308]), "omega"),
    ("load_robot None", lambda: wheelsim.load_robot(None), None),
    ("load_robot int", lambda: wheelsim.load_robot(5), None),
    ("forward wrong shape", lambda: Kinematics.of(R).forward([1, 2]), "omega"),
    ("forward nan", lambda: Kinematics.of(R).forward([np.nan, 1, 1, 1]), "omega"),
    ("forward string", lambda: Kinematics.of(R).forward("x"), "omega"),
    ("forward booleans", lambda: Kinematics.of(R).forward(np.ones(4, bool)), "omega"),
    ("forward complex list", lambda: Kinematics.of(R).forward([1j, 1, 1, 1]), "omega"),
    ("inverse text", lambda: Kinematics.of(R).inverse(["0.1", "0", "0"]), "twist"),
    ("inverse wrong shape", lambda: Kinematics.of(R).inverse([1, 2]), "twist"),
    ("inverse nan", lambda: Kinematics.of(R).inverse([np.nan, 0, 0]), "twist"),
    ("integrate bad dt", lambda: integrate(np.zeros((3, 3)), 0.0), "dt"),
    ("integrate bad shape", lambda: integrate(np.zeros((3, 2)), 0.1), "twists"),
    ("integrate bad method", lambda: integrate(np.zeros((3, 3)), 0.1, method="x"), "method"),
    ("batch of non-robots", lambda: wheelsim.RobotBatch.stack([1, 2]), "robots"),
    ("batch of nothing", lambda: wheelsim.RobotBatch.stack([]), "robots"),
    ("duration 10**400", lambda: simulate(R, omega=ONES, duration=10**400), "duration"),
    ("dt 10**400", lambda: simulate(R, omega=ONES, dt=10**400), "dt"),
    ("duration 1e300", lambda: simulate(R, omega=ONES, duration=1e300), "duration"),
    ("dt 1e-300", lambda: simulate(R, omega=ONES, dt=1e-300), "dt"),
    ("omega 10**400", lambda: simulate(R, omega=[10**400, 1, 1, 1]), "omega"),
    ("boolean omega", lambda: simulate(R, omega=np.array([True] * 4)), "omega"),
    ("masked omega", lambda: simulate(R, omega=np.ma.masked_array(ONES, [0, 1, 0, 0])), "omega"),
    ("text in an object array", lambda: simulate(R, omega=np.array(["1", 1, 1, 1], dtype=object)), "omega"),
    ("batch a string", lambda: wheelsim.RobotBatch.of(R, 3, a="0.1"), "a"),
    ("batch a complex", lambda: wheelsim.RobotBatch.of(R, 3, a=np.full((3, 4), 0.3 + 1j)), "a"),
    ("batch a booleans", lambda: wheelsim.RobotBatch.of(R, 3, a=np.ones((3, 4), bool)), "a"),
    ("batch size 10**9", lambda: wheelsim.RobotBatch.of(R, 10**9), "size"),
    ("a batch whose trajectory is 1.4 TiB", lambda: simulate(wheelsim.RobotBatch.of(R, 10**5), omega=ONES,
                                                              duration=1000, dt=0.01), "duration"),
    ("per-step rows of a batch too large to hold", lambda: simulate(wheelsim.RobotBatch.of(R, 10**6),
                                                                    omega=ONES, dt=0.1), "omega"),
    ("load_robot NUL", lambda: wheelsim.load_robot("robots/\0mecanum.yaml"), None),
    ("load_robot bytes", lambda: wheelsim.load_robot(b"robots/mecanum.yaml"), "path"),
    ("load_robot int", lambda: wheelsim.load_robot(5), "path"),
    ("load_errors bytes", lambda: load_errors(b"errors/differential_radius.yaml"), "errors"),
    ("load_schedule bytes", lambda: load_schedule(b"schedules/mecanum_square.yaml"), "schedule"),
    ("simulate schedule bytes", lambda: simulate(R, schedule=b"schedules/mecanum_square.yaml"), "schedule"),
    ("load_path bytes", lambda: load_path(b"paths/figure8.csv"), "path"),
    ("load_path None", lambda: load_path(None), "path"),
    ("read_csv bytes", lambda: wheelsim.read_csv(b"run.csv"), "path"),
    ("read_log bytes", lambda: read_log(b"log.csv", DIFF), "path"),
    ("parse_robot int", lambda: wheelsim.parse_robot(5), "text"),
    ("parse_robot bytes", lambda: wheelsim.parse_robot(b"name: x\n"), "text"),
    ("Kinematics of None", lambda: Kinematics.of(None), "robot"),
    ("analyze None", lambda: wheelsim.analyze(None), "kin"),
    ("analyze a batch", lambda: wheelsim.analyze(Kinematics.of(wheelsim.RobotBatch.of(R, 3))), "kin"),
    ("perturb errors None", lambda: wheelsim.perturb(DIFF, None, 10, 1), "errors"),
    ("perturb errors dict", lambda: wheelsim.perturb(DIFF, {"seed": 1}, 10, 1), "errors"),
    ("perturb robot None", lambda: wheelsim.perturb(None, ERRORS, 10, 1), "robot"),
    ("png size 0", lambda: wheelsim.write_png(RUN, R, PNG, size=(0, 0)), "size"),
    ("png of another robot's run", lambda: wheelsim.write_png(RUN, DIFF, PNG), "robot"),
    ("png of no run", lambda: wheelsim.write_png(None, R, PNG), "traj"),
    ("png theta of the wrong shape", lambda: wheelsim.write_png(RUN, R, PNG, theta=np.zeros((2, 4))), "theta"),
    ("gif fps 0", lambda: wheelsim.write_gif(RUN, R, GIF, fps=0), "fps"),
    ("gif max_frames 0", lambda: wheelsim.write_gif(RUN, R, GIF, max_frames=0), "max_frames"),
    ("gif size negative", lambda: wheelsim.write_gif(RUN, R, GIF, size=(-1, 5)), "size"),
    ("gif speed nan", lambda: wheelsim.write_gif(RUN, R, GIF, speed=float("nan")), "speed"),
    ("gif reference text", lambda: wheelsim.write_gif(RUN, R, GIF, reference="abc"), "reference"),
    ("html reference text", lambda: wheelsim.write_html(RUN, R, HTML, reference="abc"), "reference"),
    ("html reference of the wrong shape", lambda: wheelsim.write_html(RUN, R, HTML, reference=[1, 2, 3]), "reference"),
    ("layout of no robot", lambda: write_layout_png(None, PNG), "robot"),
    ("perturb negative seed", lambda: wheelsim.perturb(DIFF, ERRORS, 10, -1), "seed"),
    ("perturb seed 2**70", lambda: wheelsim.perturb(DIFF, ERRORS, 10, 2**70), "seed"),
    ("perturb float seed", lambda: wheelsim.perturb(DIFF, ERRORS, 10, 1.5), "seed"),
    ("perturb boolean seed", lambda: wheelsim.perturb(DIFF, ERRORS, 10, True), "seed"),
    ("drift negative seed", lambda: drift(DIFF, ERRORS, omega=[1, 1], duration=0.1, runs=2, seed=-1), "seed"),
]


@pytest.mark.parametrize("what, call, source", CASES, ids=[c[0] for c in CASES])
def test_misuse_raises_the_projects_error_in_api_words(what, call, source) -> None:
    with pytest.raises(WheelsimError) as info:
        call()
    err = info.value
    assert "--" not in str(err), str(err)          # no flag names in the library's words
    if source is not None:
        assert err.source == source, (err.source, str(err))
    assert err.message and len(str(err).splitlines()) == 1


def test_a_float32_dt_says_why_it_is_off_the_grid() -> None:
    with pytest.raises(WheelsimError) as info:
        simulate(R, omega=ONES, dt=np.float32(0.1))
    assert "float32" in str(info.value) and "0.10000000149011612" in str(info.value), str(info.value)
    with pytest.raises(WheelsimError) as info:  # an ordinary off-grid dt says nothing of float32
        simulate(R, omega=ONES, dt=0.3)
    assert "float32" not in str(info.value)


def test_huge_values_are_shortened_in_messages() -> None:
    with pytest.raises(WheelsimError) as info:
        simulate(R, omega=ONES, dt=1e-300)
    assert len(str(info.value)) < 200, str(info.value)
    with pytest.raises(WheelsimError) as info:
        wheelsim.perturb(DIFF, ERRORS, 10, 10**900)
    assert len(str(info.value)) < 200 and "901 characters" in str(info.value), str(info.value)


def test_kinematics_of_a_path_loads_it_as_simulate_does() -> None:
    assert Kinematics.of("robots/car.yaml").wheels == Kinematics.of(CAR).wheels


def test_a_900000_character_name_makes_a_short_one_line_error() -> None:
    with pytest.raises(WheelsimError) as info:
        wheelsim.parse_robot("name: " + "x" * 900_000 + "\nwheels:\n  - {name: w, a: 0.1, dx: 0, dy: 0}\n")
    assert len(str(info.value)) < 300 and "not a plain name" in str(info.value), str(info.value)[:300]


def test_any_overlong_message_is_cut_in_its_middle_keeping_both_ends() -> None:
    err = wheelsim.errors.OptionError("x" * 10_000 + " the end", source="omega", hint="the hint")
    text = str(err)
    assert len(text) <= wheelsim.errors.MAX_CHARS and text.startswith("omega: xxx") and text.endswith("(the hint)")
    assert "characters]" in text and len(text.splitlines()) == 1
