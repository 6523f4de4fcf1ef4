"""The batch axis: a RobotBatch runs as one array operation and each member equals its own run."""

from __future__ import annotations

import numpy as np
import pytest

import wheelsim
from tests.cli_helpers import ROBOTS
from wheelsim import RobotBatch, simulate
from wheelsim.errors import OptionError
from wheelsim.kinematics.jacobian import Kinematics


def _perturbed(robot: wheelsim.Robot, size: int, seed: int = 3) -> RobotBatch:
    rng = np.random.default_rng(seed)
    n = len(robot.wheels)
    base = robot.arrays()
    return RobotBatch.of(robot, size, a=base.a * (1 + 0.01 * rng.standard_normal((size, n))),
                         dx=base.dx + 0.002 * rng.standard_normal((size, n)),
                         dy=base.dy + 0.002 * rng.standard_normal((size, n)),
                         theta=base.theta + 0.001 * rng.standard_normal((size, n)))


@pytest.mark.parametrize("name", ["mecanum", "mecanum_x", "differential", "omni3", "skid_steer", "skid_steer_measured"])
@pytest.mark.parametrize("form", ["omega", "omega_steps", "twist", "twist_steps", "member_omega"])
def test_member_equals_its_own_run(name: str, form: str) -> None:
    robot = wheelsim.load_robot(ROBOTS / f"{name}.yaml")
    batch = _perturbed(robot, 5)
    n = len(Kinematics.of(robot).wheels)
    rng = np.random.default_rng(1)
    steps = rng.uniform(-2, 2, (40, n))
    inputs = {"omega": dict(omega=np.linspace(0.5, 1.5, n), duration=2.0),
              "omega_steps": dict(omega=steps),
              "twist": dict(twist=[0.2, 0.0, 0.3], duration=2.0),
              "twist_steps": dict(twist=np.column_stack([np.linspace(0, 0.3, 40), np.zeros(40), np.linspace(0.5, -0.5, 40)])),
              "member_omega": dict(omega=rng.uniform(-2, 2, (5, 40, n)))}[form]
    if name in ("differential", "skid_steer", "skid_steer_measured") and form.startswith("twist"):
        inputs.pop("twist")
        inputs["omega"] = steps if form == "twist_steps" else np.linspace(0.5, 1.5, n)
        inputs.setdefault("duration", None)
    initial = np.array([[0.1 * i, -0.2, 0.05 * i] for i in range(5)])
    traj = simulate(batch, dt=0.05, initial=initial, **inputs)
    assert traj.pose.shape == (5, len(traj.t), 3) and traj.batch_size == 5
    for i in range(5):
        one_inputs = dict(inputs)
        if form == "member_omega":
            one_inputs["omega"] = inputs["omega"][i]
        one = simulate(batch[i], dt=0.05, initial=initial[i], **one_inputs)
        member = traj.member(i)
        np.testing.assert_allclose(member.pose, one.pose, rtol=0, atol=1e-12)
        np.testing.assert_allclose(member.twist, one.twist, rtol=0, atol=1e-12)
        np.testing.assert_allclose(member.omega, one.omega, rtol=0, atol=1e-12)
        assert (member.slip is None) == (one.slip is None)
        if one.slip is not None:
            np.testing.assert_allclose(member.slip, one.slip, rtol=0, atol=1e-12)
    # the members really differ: a batch that ignored its numbers would pass the loop above only by luck
    assert np.ptp(traj.pose[:, -1, :2] - initial[:, :2], axis=0).max() > 1e-4


@pytest.mark.parametrize("name", ["car", "swerve", "differential_castor"])
def test_turning_wheels_run_member_by_member(name: str) -> None:
    robot = wheelsim.load_robot(ROBOTS / f"{name}.yaml")
    batch = _perturbed(robot, 3)
    n = len(Kinematics.of(robot).wheels)
    traj = simulate(batch, omega=np.full(n, 1.0), duration=1.0, dt=0.1)
    for i in range(3):
        np.testing.assert_allclose(traj.member(i).pose, simulate(batch[i], omega=np.full(n, 1.0), duration=1.0,
                                                                 dt=0.1).pose, rtol=0, atol=1e-12)


def test_batch_of_schedules_equals_members(mecanum) -> None:
    from tests.cli_helpers import ROOT

    batch = _perturbed(mecanum, 4)
    square = ROOT / "schedules" / "mecanum_square.yaml"   # twist segments: member by member
    table = ROOT / "schedules" / "differential_ramp.csv"
    traj = simulate(batch, schedule=square)
    for i in range(4):
        np.testing.assert_allclose(traj.member(i).pose, simulate(batch[i], schedule=square).pose, rtol=0, atol=1e-12)
    diff = wheelsim.load_robot(ROBOTS / "differential.yaml")
    dbatch = _perturbed(diff, 3)
    traj = simulate(dbatch, schedule=table)
    assert traj.interp == "linear"
    for i in range(3):
        np.testing.assert_allclose(traj.member(i).pose, simulate(dbatch[i], schedule=table).pose, rtol=0, atol=1e-12)


def test_stack_and_index_round_trip(mecanum) -> None:
    batch = _perturbed(mecanum, 3)
    again = RobotBatch.stack([batch[0], batch[1], batch[2]])
    for name in ("a", "theta", "dx", "dy", "phi"):
        np.testing.assert_allclose(getattr(again, name), getattr(batch, name), rtol=1e-15, atol=1e-15)
    assert batch[-1] == batch[2]


def test_batch_refuses_misuse(mecanum, differential) -> None:
    with pytest.raises(OptionError, match="layout"):
        RobotBatch.stack([mecanum, differential])
    with pytest.raises(OptionError) as info:
        RobotBatch.of(mecanum, 2, a=[0.1, 0.2])
    assert info.value.source == "a"
    with pytest.raises(OptionError, match="radii"):
        RobotBatch.of(mecanum, 2, a=-0.1)
    with pytest.raises(OptionError, match="roller"):
        RobotBatch.of(mecanum, 1, phi=np.pi / 2)
    batch = RobotBatch.of(mecanum, 2)
    with pytest.raises(OptionError) as info:
        simulate(batch, omega=np.ones((3, 10, 4)), dt=0.1)
    assert info.value.source == "omega"
    with pytest.raises(OptionError, match="batch"):
        simulate(mecanum, omega=np.ones((3, 10, 4)), dt=0.1)
    with pytest.raises(OptionError):
        batch[2]
    with pytest.raises(wheelsim.OutputError, match="member"):
        from wheelsim.output.csvfile import write_csv

        write_csv(simulate(batch, omega=[1, 1, 1, 1], duration=1), "/tmp/never-written.csv")


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_batch_larger_than_one_integration_group(mecanum, method: str) -> None:
    """A batch bigger than the integrator's member group (GROUP) runs group by group: the
    members on both sides of each group boundary still equal their own runs."""
    from wheelsim.simulation.integrate import GROUP

    size = 2 * GROUP + 3
    rng = np.random.default_rng(5)
    base = mecanum.arrays()
    batch = RobotBatch.of(mecanum, size, a=base.a * (1 + 0.01 * rng.standard_normal((size, 4))))
    omega = rng.uniform(-2.0, 2.0, size=(size, 7, 4))
    initial = rng.uniform(-1.0, 1.0, size=(size, 3))
    traj = simulate(batch, omega=omega, dt=0.1, integrator=method, initial=initial)
    for i in (0, GROUP - 1, GROUP, 2 * GROUP, size - 1):
        own = simulate(batch[i], omega=omega[i], dt=0.1, integrator=method, initial=initial[i])
        np.testing.assert_allclose(traj.pose[i], own.pose, rtol=0, atol=1e-12)
