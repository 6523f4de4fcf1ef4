"""Schedules: YAML segments, CSV tables, world-frame twists, and their refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wheelsim.errors import KinematicsError, OptionError, ScheduleError
from wheelsim.kinematics.jacobian import Kinematics
from wheelsim.model.robotfile import parse_robot
from wheelsim.simulation.inputs import Twists, WheelSpeeds
from wheelsim.simulation.plan import make_plan, resolve
from wheelsim.simulation.schedule_files import load_schedule, parse_csv_schedule, parse_yaml_schedule
from wheelsim.simulation.simulator import simulate

# Seed mecanum (conftest): u = a/4 (w1 + w2 + w3 + w4), v = a/4 (w1 - w2 + w3 - w4) with a = 0.3.


@pytest.fixture()
def mkin(mecanum):
    return Kinematics.of(mecanum)


@pytest.fixture()
def dkin(differential):
    return Kinematics.of(differential)


def test_yaml_segments_held_per_step(mkin):
    sched = parse_yaml_schedule("""\
- {duration: 0.3, omega: [1.5, -1.5, 1.5, -1.5]}
- duration: 0.2
  twist: [0.3, 0.0, 0.0]
""", "s.yaml")
    assert sched.duration == pytest.approx(0.5)
    inputs = resolve(sched, mkin, 0.1)
    assert inputs.mode == "hold" and inputs.steps == 5
    assert np.allclose(inputs.twist[:3], [0.0, 0.45, 0.0], atol=1e-15)
    assert np.allclose(inputs.twist[3:], [0.3, 0.0, 0.0])
    assert np.allclose(inputs.omega[3:], 1.0)  # u / a for every wheel


def test_yaml_mapping_form_and_truncation(mkin):
    sched = parse_yaml_schedule("segments:\n  - {duration: 1, omega: [1, 1, 1, 1]}\n"
                                "  - {duration: 1, omega: [2, 2, 2, 2]}\n", "s.yaml")
    inputs = resolve(sched, mkin, 0.5, steps=3)
    assert inputs.omega[:, 0].tolist() == [1, 1, 2]


@pytest.mark.parametrize("text, field, line, needle", [
    ("- {duration: 1, omega: [1, 1, 1, 1]}\n- {duration: -2, omega: [1, 1, 1, 1]}\n",
     "segments[1].duration", 2, "positive"),
    ("- {duration: 1, omega: [1, 1, 1, 1]}\n- {duration: 0, omega: [1, 1, 1, 1]}\n",
     "segments[1].duration", 2, "positive"),
    ("- {duration: 1, omega: [1, 1, 1, 1]}\n\n- duration: 1\n  speed: [1, 1]\n",
     "segments[1].speed", 4, "unknown key"),
    ("- {duration: 1, omega: [1, 1, 1, 1], twist: [0, 0, 0]}\n", "segments[0]", 1, "not both"),
    ("- {duration: 1}\n", "segments[0]", 1, "exactly one"),
    ("- {duration: 1, twist: [0, 0]}\n", "segments[0].twist", 1, "3 values"),
    ("- {duration: 1, omega: [1, 1, 1, 1], frame: world}\n", "segments[0].frame", 1, "frame"),
    ("- {duration: 1, twist: [1, 0, 0], frame: ground}\n", "segments[0].frame", 1, "'body' or 'world'"),
    ("- {duration: 1, omega: [1, x, 1, 1]}\n", "segments[0].omega[1]", 1, "finite number"),
    ("- {duration: '1', omega: [1, 1, 1, 1]}\n", "segments[0].duration", 1, "number of seconds"),
    ("- {omega: [1, 1, 1, 1]}\n", "segments[0]", 1, "duration"),
    ("[]\n", "segments", 1, "non-empty list"),
])
def test_yaml_refusals_name_field_and_line(text, field, line, needle):
    with pytest.raises(ScheduleError) as info:
        parse_yaml_schedule(text, "s.yaml")
    err = info.value
    assert err.source == "s.yaml" and err.field == field and err.line == line, str(err)
    assert needle in str(err)


def test_segment_not_whole_number_of_steps(mkin):
    sched = parse_yaml_schedule("- {duration: 1, omega: [1, 1, 1, 1]}\n- {duration: 0.25, omega: [1, 1, 1, 1]}\n",
                                "s.yaml")
    with pytest.raises(ScheduleError, match=r"not a whole number of steps of dt 0.1 s \(2.5 steps\)") as info:
        resolve(sched, mkin, 0.1)
    assert info.value.field == "segments[1].duration" and info.value.line == 2


def test_segment_wrong_wheel_count(mkin):
    sched = parse_yaml_schedule("- {duration: 1, omega: [1, 1, 1, 1]}\n- {duration: 1, omega: [1, 1]}\n", "s.yaml")
    with pytest.raises(ScheduleError, match="2 wheel speeds for 4 driven wheels") as info:
        resolve(sched, mkin, 0.1)
    assert info.value.line == 2


def test_infeasible_twist_segment_names_segment(dkin):
    sched = parse_yaml_schedule("- {duration: 1, twist: [1, 0, 0]}\n- {duration: 1, twist: [0, 0.5, 0]}\n", "s.yaml")
    with pytest.raises(KinematicsError, match="lateral v") as info:
        resolve(sched, dkin, 0.1)
    assert info.value.field == "segments[1].twist" and info.value.line == 2 and info.value.source == "s.yaml"


def test_duration_past_the_end_is_refused(mkin):
    sched = parse_yaml_schedule("- {duration: 1, omega: [1, 1, 1, 1]}\n", "s.yaml")
    with pytest.raises(ScheduleError, match="past the end"):
        resolve(sched, mkin, 0.1, steps=11)


def test_world_frame_twist_without_rotation_follows_ground_velocity(mecanum):
    # heading 90 deg: a ground-frame +x velocity is a body -v (rightward) motion
    sched = parse_yaml_schedule("- {duration: 2, twist: [0.5, 0, 0], frame: world}\n", "s.yaml")
    traj = simulate(mecanum, schedule=sched, dt=0.1, initial=(0, 0, math.pi / 2))
    assert np.allclose(traj.twist[:, :2], [0.0, -0.5], atol=1e-12)
    assert np.allclose(traj.pose[-1], [1.0, 0.0, math.pi / 2], atol=1e-12)


def test_world_frame_twist_with_rotation_moves_on_a_straight_line(mecanum):
    # translate along ground (0.3, 0.1) m/s while spinning at 0.05 rad/s: within reach of the
    # seed's weak-yaw mecanum; the exact integrator lands on the line at every step
    sched = parse_yaml_schedule("- {duration: 1, omega: [0, 0, 0, 0]}\n"
                                "- {duration: 4, twist: [0.3, 0.1, 0.05], frame: world}\n", "s.yaml")
    traj = simulate(mecanum, schedule=sched, dt=0.05, initial=(1.0, 2.0, 0.4))
    k = np.arange(81)
    t = k * 0.05
    assert np.allclose(traj.pose[20:, 0], 1.0 + 0.3 * t, atol=1e-12)
    assert np.allclose(traj.pose[20:, 1], 2.0 + 0.1 * t, atol=1e-12)
    assert np.allclose(traj.pose[20:, 2], 0.4 + 0.05 * t, atol=1e-12)


def test_world_frame_needs_feasible_body_twists(differential):
    sched = parse_yaml_schedule("- {duration: 1, twist: [0.5, 0.0, 0.0], frame: world}\n", "s.yaml")
    simulate(differential, schedule=sched)  # along its heading: fine
    with pytest.raises(KinematicsError):
        simulate(differential, schedule=sched, initial=(0, 0, 0.5))  # sideways in the body


# --------------------------------------------------------------------------------------
# CSV tables


CSV = """\
# a ramp: left speeds up, right holds
t,right,left
0,1.0,0.0
1,1.0,2.0
2,1.0,2.0
"""


def test_csv_hold_samples_at_step_start(dkin):
    sched = parse_csv_schedule(CSV, "s.csv")
    assert sched.columns == ("right", "left") and sched.interp == "hold"
    inputs = resolve(sched, dkin, 0.5)
    assert inputs.steps == 4
    assert inputs.omega.tolist() == [[0, 1], [0, 1], [2, 1], [2, 1]]  # reordered to left, right


def test_csv_linear_knots(dkin):
    sched = parse_csv_schedule(CSV, "s.csv", "linear")
    inputs = resolve(sched, dkin, 0.5)
    assert inputs.mode == "linear" and inputs.omega.shape == (5, 2)
    assert inputs.omega[:, 0].tolist() == [0, 1, 2, 2, 2]


def test_csv_directive_sets_interpolation(dkin):
    sched = parse_csv_schedule("# interpolate: linear\n" + CSV, "s.csv")
    assert sched.interp == "linear"
    assert parse_csv_schedule("# interpolate: linear\n" + CSV, "s.csv", "hold").interp == "hold"


def test_csv_grid_times_are_not_missed_by_round_off(dkin):
    # 0.1 * 3 is 0.30000000000000004: the row at t = 0.3 must still apply from step 3
    sched = parse_csv_schedule("t,left,right\n0,0,0\n0.3,1,1\n0.6,1,1\n", "s.csv")
    assert resolve(sched, dkin, 0.1).omega[:, 0].tolist() == [0, 0, 0, 1, 1, 1]


@pytest.mark.parametrize("text, line, needle", [
    ("t,left,right\n0,1,1\n1,1,1\n0.5,1,1\n", 4, "does not increase"),
    ("t,left,right\n0,1,1\n1,1,1\n1,1,1\n", 4, "does not increase"),
    ("t,left,right\n0.5,1,1\n1,1,1\n", 2, "t = 0"),
    ("t,left,right\n0,1,1\n1,1\n", 3, "2 values"),
    ("t,left,right\n0,1,abc\n1,1,1\n", 2, "'abc' is not a number"),
    ("t,left,right\n0,1,nan\n1,1,1\n", 2, "not finite"),
    ("time,left,right\n0,1,1\n", 1, "first column must be 't'"),
    ("t,left,left\n0,1,1\n", 1, "twice"),
    ("t,left,right\n0,1,1\n", 2, "at least two rows"),
])
def test_csv_refusals(text, line, needle):
    with pytest.raises(ScheduleError) as info:
        parse_csv_schedule(text, "s.csv")
    assert info.value.line == line and info.value.source == "s.csv", str(info.value)
    assert needle in str(info.value)


def test_csv_unknown_and_missing_wheels(dkin):
    with pytest.raises(ScheduleError, match="'Left' is not a driven wheel") as info:
        resolve(parse_csv_schedule("t,Left,right\n0,1,1\n1,1,1\n", "s.csv"), dkin, 0.1)
    assert "did you mean 'left'" in str(info.value) and info.value.line == 1
    with pytest.raises(ScheduleError, match="no column for wheel 'right'"):
        resolve(parse_csv_schedule("t,left\n0,1\n1,1\n", "s.csv"), dkin, 0.1)


def test_csv_end_off_the_grid(dkin):
    with pytest.raises(ScheduleError, match="not a whole number of steps") as info:
        resolve(parse_csv_schedule("t,left,right\n0,1,1\n0.95,1,1\n", "s.csv"), dkin, 0.1)
    assert info.value.line == 3


def test_load_schedule_files(tmp_path, dkin):
    (tmp_path / "a.csv").write_text(CSV)
    (tmp_path / "a.yaml").write_text("- {duration: 1, omega: [1, 2]}\n")
    assert load_schedule(tmp_path / "a.csv").columns == ("right", "left")
    assert len(load_schedule(tmp_path / "a.yaml").segments) == 1
    with pytest.raises(ScheduleError, match="CSV schedules"):
        load_schedule(tmp_path / "a.yaml", "linear")
    with pytest.raises(ScheduleError, match="not found"):
        load_schedule(tmp_path / "missing.yaml")
    (tmp_path / "bad.yaml").write_text("- {duration: 1, omega: [1, 2]\n")
    with pytest.raises(ScheduleError, match="YAML syntax"):
        load_schedule(tmp_path / "bad.yaml")


def test_constant_inputs(mkin, dkin):
    plan, _ = make_plan(WheelSpeeds([1.5, -1.5, 1.5, -1.5]), mkin, 0.1, 10)
    assert plan.mode == "constant" and np.allclose(plan.twist, [0, 0.45, 0], atol=1e-15)
    plan, _ = make_plan(Twists([0.3, 0, 1.0]), dkin, 0.1, 10)
    assert np.allclose(plan.omega, [(0.3 - 0.2) / 0.3, (0.3 + 0.2) / 0.3])
    with pytest.raises(OptionError, match="expected 4 wheel speeds") as info:
        make_plan(WheelSpeeds([1, 2]), mkin, 0.1, 10)
    assert info.value.source == "omega"
    with pytest.raises(KinematicsError, match="lateral v") as kinfo:
        make_plan(Twists([0, 1, 0]), dkin, 0.1, 10)
    assert kinfo.value.source == "twist"


# --------------------------------------------------------------------------------------
# the example schedules in schedules/


def test_example_schedules_run(mecanum, differential):
    from tests.cli_helpers import ROOT

    square = simulate(mecanum, schedule=ROOT / "schedules" / "mecanum_square.yaml")
    assert np.allclose(square.pose[-1], 0.0, atol=1e-12)  # 0.6 m forward, left, back, right
    assert square.distance == pytest.approx(2.4, abs=1e-12)
    spin = simulate(mecanum, schedule=ROOT / "schedules" / "mecanum_spin_straight.yaml")
    assert np.allclose(spin.pose[50], [1.0, 0.5, 0.5], atol=1e-12)  # 5 s of (0.2, 0.1) m/s while turning
    ramp = simulate(differential, schedule=ROOT / "schedules" / "differential_ramp.csv")
    assert ramp.interp == "linear" and ramp.integrator == "rk4" and ramp.t[-1] == 6.0
    # r = a/(2d) (w_right - w_left) = 0, 0, 1.5, 0 rad/s at the rows, linear between: psi = 1.5 + 1.5 = 3
    assert ramp.pose[-1, 2] == pytest.approx(3.0, abs=1e-12)


def test_a_recorded_csv_table_larger_than_a_yaml_file_loads(tmp_path) -> None:
    """Ten minutes of 100 Hz commands (60,001 rows, over 1 MiB) is an ordinary CSV schedule; a
    YAML schedule keeps its 1 MiB bound."""
    rows = 60_001
    path = tmp_path / "recorded.csv"
    path.write_text("t,left,right\n" + "".join(f"{i / 100:.2f},{(i % 7) * 0.25:.4f},1.0000\n" for i in range(rows)))
    assert path.stat().st_size > 1 << 20
    table = load_schedule(path)
    assert table.columns == ("left", "right") and table.times.shape == (rows,)
    assert table.times[-1] == 600.0 and table.values[-2].tolist() == [((rows - 2) % 7) * 0.25, 1.0]
    big_yaml = tmp_path / "big.yaml"
    big_yaml.write_text("segments:\n" + "  - {duration: 0.1, omega: [1, 1]}\n" * 40_000)
    with pytest.raises(ScheduleError, match="larger than 1 MiB"):
        load_schedule(big_yaml)


def test_a_segment_too_long_to_simulate_is_said_once_with_the_right_fix() -> None:
    schedule = parse_yaml_schedule("segments:\n  - {duration: 1e300, omega: [1, 1]}\n", "s.yaml")
    with pytest.raises(ScheduleError) as info:
        simulate(parse_robot("name: d\nwheels:\n  - {name: l, a: 0.1, dx: 0, dy: 0.2}\n  - {name: r, a: 0.1, dx: 0, dy: -0.2}\n"),
                 schedule=schedule, dt=0.1)
    text = str(info.value)
    assert text.count("1e+300") == 1 and "at most 50,000,000 steps" in text, text
    assert info.value.line == 2 and info.value.hint == "a shorter schedule or a larger dt"
