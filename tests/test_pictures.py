"""Pictures: decode the PNG and GIF with Pillow and check what a person would see.

Trajectories are built here from closed-form poses (constant twist, exact arcs), so these
tests depend only on the drawing code, not on the simulator.
"""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image, ImageSequence

from wheelsim.errors import OptionError, OutputError
from wheelsim.kinematics.jacobian import Kinematics
from wheelsim.model.robotfile import parse_robot
from wheelsim.pictures import draw
from wheelsim.pictures.animate import COLOURS, MAX_FPS, GifInfo, plan_frames, write_gif
from wheelsim.pictures.plot import write_png
from wheelsim.simulation.trajectory import Trajectory

MECANUM = """
name: mecanum
body: {length: 0.8, width: 0.6}
wheels:
  - {name: front_left,  a: 0.3, theta: 0, dx: 0.3,  dy: 0.2,  phi: 45}
  - {name: rear_left,   a: 0.3, theta: 0, dx: -0.3, dy: 0.2,  phi: -45}
  - {name: rear_right,  a: 0.3, theta: 0, dx: -0.3, dy: -0.2, phi: 45}
  - {name: front_right, a: 0.3, theta: 0, dx: 0.3,  dy: -0.2, phi: -45}
"""
CASTOR = """
name: castor_bot
wheels:
  - {name: left,  type: fixed, a: 0.1, dx: 0, dy: 0.2}
  - {name: right, type: fixed, a: 0.1, dx: 0, dy: -0.2}
  - {name: back,  type: castor, a: 0.05, dx: -0.3, dy: 0, d: 0.04}
"""
STRAFE = [1.5, -1.5, 1.5, -1.5]
SMALL = (160, 160)


def closed_form(robot_text: str, omega: list[float], T: float = 10.0, dt: float = 0.1) -> tuple[Trajectory, object]:
    """Constant wheel speeds -> the exact SE(2) arc at t_k = k dt, as a Trajectory."""
    robot = parse_robot(robot_text)
    kin = Kinematics.of(robot)
    w = np.asarray(omega, float)
    u, v, r = kin.forward(w)[0]
    N = int(round(T / dt))
    t = np.arange(N + 1) * dt
    th = r * t
    if abs(r) < 1e-12:
        bx, by = u * t, v * t
    else:
        bx = (u * np.sin(th) - v * (1 - np.cos(th))) / r
        by = (u * (1 - np.cos(th)) + v * np.sin(th)) / r
    pose = np.stack([bx, by, th], axis=-1)
    ones = np.ones((N + 1, 1))
    return Trajectory(robot.name, kin.wheels, t, pose, ones * [u, v, r], ones * w), robot


def frames_of(data: bytes) -> tuple[list[np.ndarray], list[int]]:
    im = Image.open(io.BytesIO(data))
    frames, delays = [], []
    for frame in ImageSequence.Iterator(im):
        frames.append(np.asarray(frame.convert("RGB")))
        delays.append(frame.info["duration"])
    return frames, delays


def centroid(rgb: np.ndarray, colour: tuple[int, int, int]) -> np.ndarray:
    ys, xs = np.nonzero(np.all(rgb == colour, axis=-1))
    assert xs.size > 20, "robot body not found in the frame"
    return np.array([xs.mean(), ys.mean()])


# -- frame plan ---------------------------------------------------------------------------

def test_every_row_is_a_frame_at_the_simulation_rate() -> None:
    plan = plan_frames(np.arange(101) * 0.1)
    assert len(plan.rows) == 101 and plan.reason is None
    assert plan.rows[0] == 0 and plan.rows[-1] == 100
    assert plan.delays.sum() == 1000  # 10 s in centiseconds, exactly
    assert set(plan.delays.tolist()) <= {9, 10}


def test_fast_runs_are_capped_at_50_fps_and_max_frames() -> None:
    t = np.arange(2001) * 0.01  # 100 rows per second
    capped = plan_frames(t, max_frames=100_000)
    assert len(capped.rows) == 20 * MAX_FPS and capped.reason == "50 fps cap"
    assert capped.delays.min() >= 2 and capped.delays.sum() == 2000
    limited = plan_frames(t, max_frames=37)
    assert len(limited.rows) == 37 and "max-frames" in (limited.reason or "")
    assert limited.delays.sum() == 2000 and limited.rows[-1] == 2000
    slow = plan_frames(t, fps=5)
    assert len(slow.rows) == 101 and slow.delays.sum() == 2000


@pytest.mark.parametrize("fps, max_frames", [(0, 10), (-1, 10), (float("nan"), 10), (None, 0), (None, 2.5)])
def test_bad_frame_options_are_refused(fps: float | None, max_frames: int) -> None:
    with pytest.raises(OptionError):
        plan_frames(np.arange(11) * 0.1, fps=fps, max_frames=max_frames)  # type: ignore[arg-type]


def test_a_run_of_one_row_is_one_frame() -> None:
    plan = plan_frames(np.zeros(1))
    assert plan.rows.tolist() == [0] and plan.delays.tolist() == [0]


# -- shapes -------------------------------------------------------------------------------

def test_stripes_lie_inside_their_wheels_at_phi() -> None:
    robot = parse_robot(MECANUM)
    fp = draw.footprint(robot)
    s = fp.stripes[0]
    s = s[np.isfinite(s[:, 0, 0])]
    assert len(s) >= 2
    assert np.all(np.abs(s[..., 0]) <= fp.half[0, 0] + 1e-12) and np.all(np.abs(s[..., 1]) <= fp.half[0, 1] + 1e-12)
    d = s[:, 1] - s[:, 0]
    np.testing.assert_allclose(np.degrees(np.arctan2(d[:, 1], d[:, 0])), 45.0)


def test_wheel_angle_override_turns_the_wheel_about_its_centre() -> None:
    fp = draw.footprint(parse_robot(MECANUM))
    turned = draw.wheel_polygons(fp, np.full(4, np.pi / 2))
    np.testing.assert_allclose(turned.mean(axis=1), fp.centre, atol=1e-12)
    span = turned[0].max(axis=0) - turned[0].min(axis=0)
    np.testing.assert_allclose(span, [2 * fp.half[0, 1], 2 * fp.half[0, 0]])
    per_frame = draw.wheel_polygons(fp, np.zeros((7, 4)))
    assert per_frame.shape == (7, 4, 4, 2)


def test_castors_trail_the_motion_of_their_swivel() -> None:
    fp = draw.footprint(parse_robot(CASTOR))
    twist = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0, 0], [-0.5, 0, 0]], float)
    angles = draw.castor_angles(fp, twist)
    np.testing.assert_allclose(angles[:, 2], [0, 0, 0, np.pi])
    np.testing.assert_allclose(angles[:, :2], 0)


def test_to_world_rotates_then_translates() -> None:
    pts = np.array([[1.0, 0.0]])
    np.testing.assert_allclose(draw.to_world(pts, np.array([1.0, 2.0, np.pi / 2])), [[1.0, 3.0]], atol=1e-12)
    many = draw.to_world(pts, np.array([[0, 0, 0], [0, 0, np.pi]], float))
    np.testing.assert_allclose(many, [[[1, 0]], [[-1, 0]]], atol=1e-12)


# -- GIF ----------------------------------------------------------------------------------

def test_strafe_gif_moves_up_in_real_time(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, STRAFE)
    assert traj.pose[-1, 1] == pytest.approx(4.5)  # the mission's +y strafe
    seen: list[tuple[int, int]] = []
    info = write_gif(traj, robot, tmp_path / "m.gif", size=SMALL, progress=lambda d, n: seen.append((d, n)))
    assert isinstance(info, GifInfo) and info.frames == 101 and not info.subsampled
    assert seen[-1] == (101, 101) and len(seen) == 101
    data = (tmp_path / "m.gif").read_bytes()
    frames, delays = frames_of(data)
    assert Image.open(io.BytesIO(data)).size == SMALL
    assert len(frames) == 101
    assert sum(delays) == 10_000  # ms, read back from centiseconds: 1000 cs = the 10 s run
    assert all(not np.array_equal(a, b) for a, b in zip(frames, frames[1:]))
    start, end = centroid(frames[0], COLOURS["body"]), centroid(frames[-1], COLOURS["body"])
    assert end[1] < start[1] - 0.5 * SMALL[1]  # up the picture: +y is north
    assert abs(end[0] - start[0]) < 2.0
    # the same run gives the same bytes
    write_gif(traj, robot, tmp_path / "again.gif", size=SMALL)
    assert (tmp_path / "again.gif").read_bytes() == data


def test_diagonal_moves_at_45_degrees_on_equal_axes(tmp_path) -> None:
    robot_text = MECANUM
    kin = Kinematics.of(parse_robot(robot_text))
    omega = kin.inverse(np.array([0.1, 0.1, 0.0])).tolist()  # the seed's chapter 1: to (1, 1) in 10 s
    traj, robot = closed_form(robot_text, omega)
    write_gif(traj, robot, tmp_path / "d.gif", size=(240, 160), fps=2)
    frames, delays = frames_of((tmp_path / "d.gif").read_bytes())
    assert len(frames) == 21 and sum(delays) == 10_000 and frames[0].shape == (160, 240, 3)
    move = centroid(frames[-1], COLOURS["body"]) - centroid(frames[0], COLOURS["body"])
    assert move[0] > 10 and move[1] == pytest.approx(-move[0], rel=0.05)


def test_long_runs_are_subsampled_and_say_so(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, [1.0, 2.0, 2.0, 1.0], T=20.0, dt=0.01)
    info = write_gif(traj, robot, tmp_path / "long.gif", size=SMALL, max_frames=40)
    assert info.frames == 40 and info.states == 2001 and info.subsampled
    assert "2001" in info.describe() and "40" in info.describe()
    frames, delays = frames_of((tmp_path / "long.gif").read_bytes())
    assert len(frames) == 40 and sum(delays) == 20_000


def test_turning_robots_with_castors_and_fixed_wheels_draw(tmp_path) -> None:
    traj, robot = closed_form(CASTOR, [2.0, 3.0], T=4.0)
    info = write_gif(traj, robot, tmp_path / "c.gif", size=SMALL)
    frames, _ = frames_of((tmp_path / "c.gif").read_bytes())
    assert info.frames == len(frames) == 41
    write_png(traj, robot, tmp_path / "c.png", size=(400, 240))


def test_unwritable_gif_path_is_an_output_error(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    with pytest.raises(OutputError):
        write_gif(traj, robot, tmp_path / "missing" / "m.gif", size=SMALL)
    with pytest.raises(OptionError):
        write_gif(traj, robot, tmp_path / "m.gif", size=(10, 10))
    assert list(tmp_path.iterdir()) == []  # no temporary files left behind


# -- PNG ----------------------------------------------------------------------------------

def test_png_has_its_size_and_the_same_bytes_every_time(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, STRAFE)
    write_png(traj, robot, tmp_path / "a.png", size=(640, 320))
    write_png(traj, robot, tmp_path / "b.png", size=(640, 320))
    a = (tmp_path / "a.png").read_bytes()
    assert a == (tmp_path / "b.png").read_bytes()
    im = Image.open(io.BytesIO(a))
    assert im.size == (640, 320)
    assert "Software" not in im.info and b"matplotlib" not in a


def test_unwritable_png_path_is_an_output_error(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    with pytest.raises(OutputError):
        write_png(traj, robot, tmp_path / "missing" / "m.png", size=(320, 200))


def test_picture_modules_import_matplotlib_only_when_drawing() -> None:
    code = ("import sys, wheelsim.pictures.draw, wheelsim.pictures.plot, wheelsim.pictures.animate; "
            "print('matplotlib' in sys.modules, 'PIL' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_steered_wheels_are_drawn_along_their_contact_velocity() -> None:
    robot = parse_robot("""
name: swerve
body: {length: 0.6, width: 0.6}
wheels:
  - {name: fl, type: steered, a: 0.05, dx: 0.25, dy: 0.25}
  - {name: rr, type: steered, a: 0.05, dx: -0.25, dy: -0.25}
""")
    fp = draw.footprint(robot)
    angles = draw.path_angles(robot, fp, np.array([[0.3, 0.3, 0.0], [0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(angles, np.full((2, 2), np.pi / 4))  # still: keeps its angle
    given = draw.path_angles(robot, fp, np.zeros((2, 3)), theta=np.full((2, 2), 0.3))
    np.testing.assert_allclose(given, 0.3)


# -- commands -----------------------------------------------------------------------------

def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wheelsim", *args], capture_output=True, text=True)


def test_plot_and_animate_redraw_from_a_csv(tmp_path) -> None:
    from wheelsim.output import csvfile

    traj, _robot = closed_form(MECANUM, STRAFE, T=2.0)
    robot_file = tmp_path / "mecanum.yaml"
    robot_file.write_text(MECANUM)
    csv = tmp_path / "mecanum.csv"
    csvfile.write_csv(traj, csv)
    done = _cli("plot", str(csv), "--robot", str(robot_file), "--size", "400x240")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == str(tmp_path / "mecanum.png")
    assert Image.open(tmp_path / "mecanum.png").size == (400, 240)
    done = _cli("animate", str(csv), "-r", str(robot_file), "--gif", str(tmp_path / "a.gif"),
                "--max-frames", "5", "--size", "160x160")
    assert done.returncode == 0, done.stderr
    assert "subsampled to 5 frames" in done.stderr  # stderr is a pipe here: no progress bar
    frames, delays = frames_of((tmp_path / "a.gif").read_bytes())
    assert len(frames) == 5 and sum(delays) == 2000
    wrong = _cli("animate", str(csv), "-r", "robots/differential.yaml", "--gif", str(tmp_path / "b.gif"))
    assert wrong.returncode == 1 and "driven wheels" in wrong.stderr and "Traceback" not in wrong.stderr


def test_layout_png_draws_every_robot_type(tmp_path) -> None:
    from wheelsim.pictures.plot import write_layout_png

    for i, text in enumerate([MECANUM, CASTOR]):
        write_layout_png(parse_robot(text), tmp_path / f"{i}.png", size=(320, 320))
        assert Image.open(tmp_path / f"{i}.png").size == (320, 320)
