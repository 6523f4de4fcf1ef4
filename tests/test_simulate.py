"""simulate(): inputs to Trajectory, slip, the seed's runs, and the trajectory CSV."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import ROOT
from wheelsim.errors import KinematicsError, OptionError, TrajectoryFileError
from wheelsim.output.csvfile import read_csv, write_csv
from wheelsim.simulation.simulator import simulate


def seed_mecanum_loop(omega, a=0.3, l_total=0.6, w_total=0.4, dt=0.1, ts=10.0):
    """The seed's chapter 3 Mecanum function and its call, transcribed literally."""
    t = [i * dt for i in range(int(round(ts / dt)) + 1)]  # t = 0:dt:ts
    lw, dw = l_total / 2, w_total / 2
    W = [[a / 4 * c for c in row] for row in
         ([1, 1, 1, 1], [1, -1, 1, -1], [-1 / (dw - lw), -1 / (dw - lw), 1 / (dw - lw), 1 / (dw - lw)])]
    eta = [[0.0, 0.0, 0.0]]
    for i in range(len(t)):
        psi = eta[i][2]
        J = [[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]
        zeta = [sum(W[r][j] * omega[j] for j in range(4)) for r in range(3)]
        eta_dot = [J[r][0] * zeta[0] + J[r][1] * zeta[1] + J[r][2] * zeta[2] for r in range(3)]
        eta.append([eta[i][r] + dt * eta_dot[r] for r in range(3)])
    return np.array(eta[:len(t)])  # plot(eta(1, 1:length(t)), ...)


def test_seed_chapter1_twist_ends_at_1_1(mecanum):
    traj = simulate(mecanum, twist=[0.1, 0.1, 0.0], duration=10.0, dt=0.1)
    assert traj.pose.shape == (101, 3)
    assert np.allclose(traj.pose[-1], [1.0, 1.0, 0.0], atol=1e-12)


def test_mission_example_strafes_4_5_m(mecanum):
    traj = simulate(mecanum, omega=[1.5, -1.5, 1.5, -1.5], duration=10.0, dt=0.1)
    # v = a/4 (w1 - w2 + w3 - w4) = 0.075 * 6 = 0.45 m/s; u = r = 0
    assert np.allclose(traj.pose[:, 0], 0.0, atol=1e-12)
    assert np.allclose(traj.pose[:, 2], 0.0, atol=1e-12)
    assert np.allclose(traj.pose[:, 1], 0.45 * traj.t, atol=1e-12)
    assert traj.pose[-1, 1] == pytest.approx(4.5, abs=1e-12)
    assert traj.distance == pytest.approx(4.5, abs=1e-12)
    assert traj.slip is not None and traj.max_slip < 1e-12  # 4 wheels, rank 3: slip reported, none here


def test_differential_equal_speeds_go_straight(differential):
    traj = simulate(differential, omega=[2.0, 2.0], duration=5.0, dt=0.1)
    # u = a/2 (w1 + w2) = 0.6 m/s
    assert np.allclose(traj.pose[-1], [3.0, 0.0, 0.0], atol=1e-12)
    assert traj.slip is None and traj.side_slip is None


def test_differential_turns_on_the_right_circle(differential):
    # left 1, right 2 rad/s: u = 0.45 m/s, r = a/(2d) (w2 - w1) = 0.75 rad/s, radius 0.6 m
    traj = simulate(differential, omega=[1.0, 2.0], duration=2 * math.pi / 0.75, dt=2 * math.pi / 0.75 / 100)
    assert np.allclose(traj.pose[-1, :2], 0.0, atol=1e-12)
    assert np.allclose(np.hypot(traj.pose[:, 0], traj.pose[:, 1] - 0.6), 0.6, atol=1e-12)
    assert traj.distance == pytest.approx(2 * math.pi * 0.6, abs=1e-12)


def test_differential_refuses_sideways_twist(differential):
    with pytest.raises(KinematicsError, match="lateral v"):
        simulate(differential, twist=[0.0, 0.2, 0.0])


def test_euler_reproduces_seed_mecanum_loop(mecanum):
    omega = [1.0, 2.0, 3.0, 4.0]  # fighting speeds that also turn (r = -3 rad/s)
    ref = seed_mecanum_loop(omega)
    traj = simulate(mecanum, omega=omega, duration=10.0, dt=0.1, integrator="euler")
    assert np.max(np.abs(traj.pose - ref)) <= 1e-12


def test_fighting_wheels_report_slip(mecanum):
    traj = simulate(mecanum, omega=[1.0, 0.0, 0.0, 0.0], duration=1.0)
    # a M rows are (1, 1, 0.1), (1, -1, 0.1), (1, 1, -0.1), (1, -1, -0.1): the wheel speeds no
    # twist makes are along c = (1, -1, -1, 1)/2; (1, 0, 0, 0) has 1/2 of c, slip = c/2
    assert np.allclose(traj.slip, [0.25, -0.25, -0.25, 0.25], atol=1e-12)
    assert traj.max_slip == pytest.approx(0.25)



def test_max_slip_is_the_largest_magnitude_of_either_sign():
    from wheelsim import Trajectory

    t = np.array([0.0, 1.0])
    base = dict(robot="r", wheels=("a", "b"), t=t, pose=np.zeros((2, 3)), twist=np.zeros((2, 3)),
                omega=np.zeros((2, 2)))
    assert Trajectory(**base, slip=np.array([[0.1, -0.7], [0.3, 0.2]])).max_slip == 0.7
    assert Trajectory(**base, slip=np.array([[0.1, 0.2], [0.3, -0.2]]), side_wheels=("a",),
                      side_slip=np.array([[-0.9], [0.0]])).max_slip == 0.9
    assert Trajectory(**base).max_slip == 0.0


def test_skid_steer_turning_skids_sideways(skid):
    traj = simulate(skid, omega=[-1.0, -1.0, 1.0, 1.0], duration=1.0)
    assert traj.side_slip is not None and traj.side_wheels == ("fl", "rl", "rr", "fr")
    assert traj.max_slip > 0.1


def test_per_step_omega_and_twist(mecanum):
    rng = np.random.default_rng(0)
    omega = rng.normal(size=(50, 4))
    traj = simulate(mecanum, omega=omega, dt=0.02)
    assert traj.t[-1] == pytest.approx(1.0) and traj.omega.shape == (51, 4)
    assert np.array_equal(traj.omega[:50], omega) and np.array_equal(traj.omega[50], omega[49])
    const = simulate(mecanum, omega=np.tile([1.5, -1.5, 1.5, -1.5], (100, 1)), dt=0.1)
    assert np.allclose(const.pose[-1], [0.0, 4.5, 0.0], atol=1e-12)
    twists = np.tile([0.2, 0.1, 0.05], (20, 1))
    again = simulate(mecanum, twist=twists, dt=0.1)
    # closed-form arc of (u, v, r) from the origin: psi = r t, x + i y = (u + i v)(e^{i r t} - 1) / (i r)
    t = np.arange(21) * 0.1
    xy = (0.2 + 0.1j) * (np.exp(1j * 0.05 * t) - 1) / (1j * 0.05)
    np.testing.assert_allclose(again.pose, np.stack([xy.real, xy.imag, 0.05 * t], axis=1), atol=1e-12)
    with pytest.raises(OptionError, match="not duration"):
        simulate(mecanum, omega=omega, dt=0.02, duration=2.0)


def test_initial_pose_is_radians_and_row_zero(mecanum):
    traj = simulate(mecanum, twist=[0.5, 0.0, 0.0], duration=2.0, initial=(1.0, -1.0, math.pi / 2))
    assert traj.pose[0].tolist() == [1.0, -1.0, math.pi / 2]
    assert np.allclose(traj.pose[-1], [1.0, 0.0, math.pi / 2], atol=1e-12)


@pytest.mark.parametrize("kwargs", [{}, {"omega": [1, 1, 1, 1], "twist": [0, 0, 0]}])
def test_exactly_one_input(mecanum, kwargs):
    with pytest.raises(OptionError, match="exactly one"):
        simulate(mecanum, **kwargs)


def test_bad_values_are_refused(mecanum):
    with pytest.raises(OptionError, match="whole number"):
        simulate(mecanum, omega=[1, 1, 1, 1], dt=0.3)
    with pytest.raises(OptionError):
        simulate(mecanum, omega=[1, 1, 1, 1], integrator="verlet")
    with pytest.raises(OptionError, match="expected 4 wheel speeds"):
        simulate(mecanum, omega=[1, 1])
    with pytest.raises(OptionError, match="initial"):
        simulate(mecanum, omega=[1, 1, 1, 1], initial=(0, 0))


def test_linear_csv_schedule_defaults_to_rk4(differential, tmp_path):
    path = tmp_path / "ramp.csv"
    path.write_text("t,left,right\n0,0,0\n2,2,2\n")
    traj = simulate(differential, schedule=path, dt=0.1, interp="linear")
    assert traj.integrator == "rk4" and traj.interp == "linear"
    # u = 0.15 (w1 + w2) = 0.3 t: x = 0.15 t^2 = 0.6 at t = 2 (rk4 exact for this polynomial)
    assert traj.pose[-1, 0] == pytest.approx(0.6, abs=1e-12)
    with pytest.raises(OptionError, match="rk4"):
        simulate(differential, schedule=path, dt=0.1, interp="linear", integrator="exact")


# --------------------------------------------------------------------------------------
# CSV


def test_csv_round_trip_and_header(mecanum, tmp_path):
    rng = np.random.default_rng(5)
    traj = simulate(mecanum, omega=rng.normal(size=(300, 4)), dt=0.01, initial=(0.1, -0.2, 3.0))
    path = tmp_path / "m.csv"
    write_csv(traj, path)
    lines = path.read_text().splitlines()
    assert lines[0] == ("t,x,y,psi,u,v,r,omega_front_left,omega_rear_left,omega_rear_right,omega_front_right,"
                        "slip_front_left,slip_rear_left,slip_rear_right,slip_front_right")
    assert len(lines) == 302
    back = read_csv(path, "mecanum")
    for name in ("t", "pose", "twist", "omega", "slip"):
        assert np.array_equal(getattr(back, name), getattr(traj, name)), name
    assert back.wheels == traj.wheels and back.side_slip is None


def test_csv_is_byte_identical_across_runs(skid, tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    write_csv(simulate(skid, omega=[-1.0, -1.0, 1.5, 1.5], duration=3.0), a)
    write_csv(simulate(skid, omega=[-1.0, -1.0, 1.5, 1.5], duration=3.0), b)
    assert a.read_bytes() == b.read_bytes()
    header = a.read_text().splitlines()[0]
    assert header.endswith("side_slip_fl,side_slip_rl,side_slip_rr,side_slip_fr")


def test_csv_numbers_are_short_and_never_negative_zero(mecanum, tmp_path):
    path = tmp_path / "m.csv"
    write_csv(simulate(mecanum, twist=[-0.0, 0.1, -0.0], duration=0.3), path)
    rows = path.read_text().splitlines()
    assert rows[4].split(",")[:4] == ["0.3", "0.0", "0.03", "0.0"]
    assert "-0.0," not in path.read_text()


@pytest.mark.parametrize("text, line, needle", [
    ("t,x,y\n0,0,0\n", 1, "header"),
    ("t,x,y,psi,u,v,r,omega_a\n0,0,0,0,0,0,0,1\n0.1,0,0,0,0,0,0\n", 3, "row has 7 values"),
    ("t,x,y,psi,u,v,r,omega_a\n0,0,0,0,0,0,0,zz\n", 2, "'zz' is not a number"),
    ("t,x,y,psi,u,v,r,omega_a,extra\n0,0,0,0,0,0,0,1,1\n", 1, "unexpected column"),
    ("t,x,y,psi,u,v,r,omega_a\n0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n", 3, "time does not increase"),
])
def test_read_csv_refuses_malformed(tmp_path, text, line, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TrajectoryFileError) as info:
        read_csv(path)
    assert info.value.line == line and needle in str(info.value), str(info.value)


def test_public_simulate_is_the_function_even_after_its_module_loads():
    import wheelsim
    import wheelsim.simulation.simulator
    assert wheelsim.simulate is wheelsim.simulation.simulator.simulate


def test_write_csv_of_something_else_names_what_it_wanted(tmp_path: Path) -> None:
    for thing in (None, "run.csv", np.zeros((3, 7))):
        with pytest.raises(OptionError, match="expected a Trajectory") as caught:
            write_csv(thing, tmp_path / "x.csv")  # type: ignore[arg-type]
        assert caught.value.source == "traj"
    assert not (tmp_path / "x.csv").exists()


def test_a_wrong_count_of_constant_wheel_speeds_is_not_said_per_row() -> None:
    from tests.cli_helpers import ROBOTS
    from wheelsim.model.robotfile import load_robot

    robot = load_robot(ROBOTS / "mecanum.yaml")
    with pytest.raises(OptionError) as caught:
        simulate(robot, omega=[1, 1, 1], duration=1, dt=0.1)
    assert caught.value.message.startswith("expected 4 wheel speeds (one per driven wheel") and "row" not in caught.value.message
    with pytest.raises(OptionError, match="expected 4 wheel speeds per row"):
        simulate(robot, omega=np.ones((5, 3)), dt=0.1)


def test_a_run_is_refused_before_it_allocates_more_than_max_values() -> None:
    """B x N x columns is bounded as the command line bounds it (50 million steps of the limited
    mecanum's 19 columns), before any array that size exists; the bound's edge is allowed."""
    from wheelsim.simulation.timegrid import MAX_STEPS, MAX_VALUES, check_values

    assert MAX_VALUES == MAX_STEPS * 19
    check_values(MAX_STEPS, 19, 1, "duration")
    check_values(MAX_VALUES // (19 * 1000), 19, 1000, "duration")
    with pytest.raises(OptionError, match="at most 2,631,578 steps for this batch") as info:
        check_values(2_631_579, 19, 19, "duration")
    assert info.value.source == "duration"


def test_a_run_this_machine_cannot_hold_is_the_projects_error(tmp_path) -> None:
    """Within the bound but beyond the memory a process may have (an address-space limit here):
    an OptionError saying how large the trajectory is, not numpy's MemoryError."""
    script = ("import resource, wheelsim\n"
              "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
              "robot = wheelsim.load_robot('robots/mecanum.yaml')\n"
              "try:\n"
              "    wheelsim.simulate(robot, omega=[1, 1, 1, 1], duration=5e5, dt=0.01)\n"
              "except wheelsim.WheelsimError as exc:\n"
              "    print(type(exc).__name__, exc.source, exc.message)\n")
    result = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.stdout.strip() == "OptionError duration not enough memory for this run: its trajectory alone " \
        "is 7.08 GiB", result.stderr
