"""The memory budget of a run (issue 10, part 2): known before work, refused with what fits."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli_helpers import ROBOTS
from tests.test_bad_inputs import run_main
from wheelsim import load_robot, parse_robot, simulate
from wheelsim.errors import OptionError
from wheelsim.output import budget
from wheelsim.simulation.trajectory import column_bound


def test_estimate_is_linear_in_steps_columns_and_batch() -> None:
    one = budget.run_bytes(1_000_000, 15, pictures=False) - budget.BASE_BYTES
    assert one == 1_000_001 * 15 * budget.SIM_BYTES_PER_VALUE
    assert budget.run_bytes(1_000_000, 15, batch=3, pictures=False) - budget.BASE_BYTES == 3 * one
    assert budget.run_bytes(1_000_000, 15, pictures=True) > budget.run_bytes(1_000_000, 15, pictures=False)


def test_pictures_cost_the_same_per_step_whatever_the_wheel_count() -> None:
    """What the PNG and GIF draw is bounded by their pixels (footprints at a bounded number of
    poses, the path decimated), so per step they hold a mask and a column copy or two: their
    share of the estimate is the same for 4 and 64 wheels, and well under the trajectory's."""
    extra = {w: budget.run_bytes(10**6, 15, wheels=w) - budget.run_bytes(10**6, 15, wheels=w, pictures=False)
             for w in (1, 4, 64)}
    assert extra[1] == extra[4] == extra[64] == (10**6 + 1) * budget.PICTURE_BYTES_PER_STEP
    assert budget.PICTURE_BYTES_PER_STEP < 2 * budget.SIM_BYTES_PER_VALUE


@pytest.mark.parametrize("path", sorted(ROBOTS.glob("*.yaml")), ids=lambda p: p.stem)
def test_columns_are_those_a_run_writes(path: Path) -> None:
    """The bound against the columns of a real run that hits the motor limits (so cmd_ columns are
    written): equal, but for the slip_ columns of a robot whose wheels cannot fight."""
    robot = load_robot(path)
    traj = simulate(robot, twist=[50.0, 0.0, 0.0], duration=0.2, dt=0.1)
    assert traj.command is not None
    assert column_bound(robot) == len(traj.columns()) + (len(traj.wheels) if traj.slip is None else 0)


def test_columns_of_a_64_wheel_robot_without_limits() -> None:
    wheels = "\n".join(f"  - {{name: w{i}, a: 0.1, theta: {i * 5.625}, dx: 1, dy: 0, phi: 45}}" for i in range(64))
    robot = parse_robot(f"name: many\nwheels:\n{wheels}\n")
    assert column_bound(robot) == 7 + 64 * 2  # t..r, 64 omega_, 64 slip_


def test_refused_with_the_steps_that_fit() -> None:
    have = 1 << 30
    fit = budget.steps_that_fit(have, 15, pictures=False)
    assert budget.run_bytes(fit, 15, pictures=False) <= have < budget.run_bytes(fit + 1, 15, pictures=False)
    budget.check_run(fit, 15, pictures=False, available=have)
    with pytest.raises(OptionError) as info:
        budget.check_run(fit + 1, 15, pictures=False, available=have)
    assert f"at most {fit:,} steps fit" in str(info.value) and "1 GiB is available" in str(info.value)


def test_step_limit_scales_with_the_wheel_count() -> None:
    assert budget.step_limit(19) == 50_000_000
    assert budget.step_limit(135) == 950_000_000 // 135
    with pytest.raises(OptionError, match="more than the 7,037,037 steps allowed"):
        budget.check_run(50_000_000, 135, available=1 << 50)


def test_meminfo_is_read(tmp_path: Path) -> None:
    fake = tmp_path / "meminfo"
    fake.write_text("MemTotal:       24000000 kB\nMemFree:  100 kB\nMemAvailable:   2000000 kB\n")
    assert budget.available_memory(str(fake)) == 2_000_000 * 1024
    assert budget.available_memory(str(tmp_path / "none")) is None


@pytest.mark.parametrize("text,size", [("2G", 2 << 30), ("512M", 512 << 20), ("1.5GiB", 3 << 29), ("1000", 1000)])
def test_sizes(text: str, size: int) -> None:
    assert budget.parse_size(text) == size


def test_run_refuses_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    args = ["run", str(ROBOTS / "mecanum.yaml"), "--omega", "1,1,1,1", "--duration", "600", "--dt", "0.001",
            "--out", str(out)]
    code, stdout, err = run_main(args + ["--max-memory", "256M"], capsys)
    assert code == 1 and stdout == "", err
    assert "600,000 steps of 19 columns with pictures need about" in err and "256 MiB is available" in err, err
    assert not out.exists() or not list(out.iterdir())
    code, _, err = run_main(["run", str(ROBOTS / "mecanum.yaml"), "--omega", "1,1,1,1", "--duration", "1",
                             "--out", str(out), "--max-memory", "1G", "--no-png", "--no-gif"], capsys)
    assert code == 0, err
