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
    assert len(limited.rows) == 37 and limited.reason == "max_frames=37"  # the API's words; the CLI's --max-frames 37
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


def test_gif_draws_the_path_asked_for_under_the_trail_and_keeps_it_in_view(tmp_path) -> None:
    from wheelsim.pictures import colours as C

    traj, robot = closed_form(MECANUM, STRAFE, T=4.0)  # strafes 1.8 m up from the origin
    asked = np.array([[3.0, 1.0], [4.0, 1.0], [5.0, 1.0]])  # 2 m east-west, beyond where the robot goes
    write_gif(traj, robot, tmp_path / "f.gif", size=(240, 240), max_frames=2, reference=asked)
    write_gif(traj, robot, tmp_path / "plain.gif", size=(240, 240), max_frames=2)
    (first, _last), _ = frames_of((tmp_path / "f.gif").read_bytes())
    ghost = lambda rgb: np.all(np.abs(rgb.astype(int) - C.GHOST) <= 6, axis=-1)  # noqa: E731
    # the asked path is the one long pale grey line: the image row with most of its colour
    mask = ghost(first)
    row = int(np.argmax(mask.sum(axis=1)))
    xs = np.flatnonzero(mask[row])
    pieces = np.split(xs, np.flatnonzero(np.diff(xs) > 2) + 1)  # the line, not a stray grey pixel of a label
    xs = max(pieces, key=len)
    assert xs.size > 40 and ghost(frames_of((tmp_path / "plain.gif").read_bytes())[0][0]).sum(axis=1).max() < xs.size // 3
    # where it is, in units of its own 2 m length, from the body at the origin: centred 4 m east, 1 m north
    start = centroid(first, COLOURS["body"])
    ppm = (xs.max() - xs.min()) / 2.0
    assert (xs.min() + xs.max()) / 2 - start[0] == pytest.approx(4.0 * ppm, rel=0.05)
    assert start[1] - row == pytest.approx(1.0 * ppm, rel=0.1)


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
    assert done.stdout.strip() == f"wrote: {tmp_path / 'mecanum.png'}"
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


# -- decimation (issue 10: pictures whose cost does not grow with N) ---------------------

def _distance_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance of each point (M, 2) to the nearest segment of ``line`` (K, 2), by brute force."""
    a, b = line[:-1], line[1:]
    if len(line) == 1:
        return np.hypot(*(points - line[0]).T)
    d = b - a
    L2 = np.maximum((d ** 2).sum(axis=1), 1e-300)
    p = points[:, None, :]
    s = np.clip(((p - a) * d).sum(axis=2) / L2, 0.0, 1.0)
    nearest = a + s[..., None] * d
    return np.sqrt(((p - nearest) ** 2).sum(axis=2)).min(axis=1)


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 3000), tol=st.sampled_from([0.25, 0.5, 2.0]),
       kind=st.sampled_from(["walk", "circle", "jitter"]))
def test_decimated_path_stays_within_its_pixel_bound(seed: int, n: int, tol: float, kind: str) -> None:
    from wheelsim.pictures.decimate import path_rows

    rng = np.random.default_rng(seed)
    if kind == "walk":
        px = np.cumsum(rng.normal(scale=rng.uniform(0.01, 3.0), size=(n, 2)), axis=0)
    elif kind == "circle":
        th = np.linspace(0, rng.uniform(1, 60), n)
        px = 100 * np.stack([np.cos(th), np.sin(th)], axis=-1) + rng.normal(scale=0.05, size=(n, 2))
    else:  # back and forth on a line: a path that doubles back must keep its turning points
        px = np.stack([np.sin(np.linspace(0, rng.uniform(1, 200), n)) * 50, np.zeros(n)], axis=-1)
    rows = path_rows(px, tol)
    assert rows[0] == 0 and rows[-1] == n - 1 and np.all(np.diff(rows) > 0)
    err = _distance_to_polyline(px, px[rows])
    assert err.max() <= tol * (1 + 1e-9)


def test_decimation_keeps_few_points_of_a_long_smooth_path() -> None:
    from wheelsim.pictures.decimate import path_rows

    th = np.linspace(0, 2 * np.pi, 200_001)
    px = 200 * np.stack([np.cos(th), np.sin(th)], axis=-1)  # a 1257-pixel circle in 200,001 points
    rows = path_rows(px, 0.5)
    assert len(rows) < 200  # sagitta 0.5 px on r = 200 px: a chord every 0.14 rad, about 45 of them


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(5, 20000), columns=st.integers(1, 300))
def test_column_decimation_keeps_every_columns_extremes(seed: int, n: int, columns: int) -> None:
    from wheelsim.pictures.decimate import column_rows

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 10, n))
    t[0], t[-1] = 0.0, 10.0
    v = np.cumsum(rng.normal(size=(n, 2)), axis=0)
    rows = column_rows(t, v, columns)
    assert rows[0] == 0 and rows[-1] == n - 1 and np.all(np.diff(rows) > 0)
    assert len(rows) <= max(4 * columns, 2 + 6 * columns + 2)
    if n > 4 * columns:
        col = np.minimum((t / 10 * columns).astype(int), columns - 1)
        for c in np.unique(col):
            full = v[col == c]
            kept = v[rows][col[rows] == c]
            np.testing.assert_array_equal(kept.min(axis=0), full.min(axis=0))
            np.testing.assert_array_equal(kept.max(axis=0), full.max(axis=0))


def test_extent_places_the_outline_at_a_bounded_number_of_poses(monkeypatch) -> None:
    fp = draw.footprint(parse_robot(MECANUM))
    n = 200_001
    pose = np.zeros((n, 3))
    pose[:, 0] = np.linspace(0, 10, n)
    pose[:, 2] = np.linspace(0, 50, n)
    seen: list[tuple[int, ...]] = []
    real = draw.to_world

    def spy(points, poses, per_pose=False):  # type: ignore[no-untyped-def]
        out = real(points, poses, per_pose)
        seen.append(out.shape)
        return out

    monkeypatch.setattr(draw, "to_world", spy)
    box = draw.extent(fp, pose)
    assert max(s[0] for s in seen) <= draw.EXTENT_SAMPLES + 4
    # the robot turns while driving along x: its half-diagonal pokes out on every side
    half = np.hypot(*np.max(np.abs(draw.outline_points(fp)), axis=0))
    assert box[0] < -0.3 and box[1] > 10.3 and box[3] > 0.3 and box[1] <= 10 + half + 1e-9


# -- defects of issue 10 -----------------------------------------------------------------

def test_frames_longer_than_a_gif_can_hold_are_refused_with_a_speed_up() -> None:
    t = np.linspace(0, 656, 11)
    with pytest.raises(OptionError) as err:
        plan_frames(t, max_frames=1, speed=1.0)  # one 656 s frame: over the 655.35 s a GIF can hold
    assert "655.35" in str(err.value) and err.value.source == "speed"
    assert err.value.hint == "give speed=20, or more frames: max_frames=2", err.value.hint
    from wheelsim.cli.common import in_cli_words  # the library's words; the command line's are flags:

    assert str(in_cli_words(err.value)).startswith("--speed: ")
    assert err.value.hint == "give --speed 20, or more frames: --max-frames 2", err.value.hint
    plan = plan_frames(t, max_frames=1, speed=2.0)
    assert plan.delays.tolist() == [32800]


def test_long_runs_play_faster_by_default_and_say_so(tmp_path) -> None:
    from wheelsim.pictures.animate import auto_speed

    assert auto_speed(10) == 1.0 and auto_speed(60) == 1.0
    assert auto_speed(600) == 10.0 and auto_speed(656) == 20.0 and auto_speed(3.3e5) == 10_000.0
    traj, robot = closed_form(MECANUM, STRAFE, T=600.0, dt=1.0)
    info = write_gif(traj, robot, tmp_path / "long.gif", size=SMALL, max_frames=30)
    assert info.speed == 10.0 and info.speed_note and info.noteworthy
    assert "10x faster" in info.describe()
    assert "max_frames=30" in info.describe() and "speed=1: real time" in info.describe() and "--" not in info.describe()
    frames, delays = frames_of((tmp_path / "long.gif").read_bytes())
    assert len(frames) == 30 and sum(delays) == 60_000  # 600 s played in 60 s
    fast = write_gif(traj, robot, tmp_path / "fast.gif", size=SMALL, max_frames=30, speed=100)
    assert fast.speed_note is None and fast.delay_cs == 600


def test_speed_plays_a_gif_faster_with_the_same_frames(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, STRAFE, T=4.0)
    info = write_gif(traj, robot, tmp_path / "x4.gif", size=SMALL, speed=4)
    frames, delays = frames_of((tmp_path / "x4.gif").read_bytes())
    assert info.frames == len(frames) == 41 and sum(delays) == 1000  # 4 s played in 1 s
    with pytest.raises(OptionError):
        write_gif(traj, robot, tmp_path / "bad.gif", size=SMALL, speed=0)


@pytest.mark.parametrize("x", [1e300, 1e308, float("inf"), float("nan")])
def test_huge_or_non_finite_poses_are_refused_without_warnings(tmp_path, x: float) -> None:
    import warnings

    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    pose = traj.pose.copy()
    pose[:, 0] += x
    bad = Trajectory(traj.robot, traj.wheels, traj.t, pose, traj.twist, traj.omega)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(OutputError, match="cannot draw"):
            write_png(bad, robot, tmp_path / "a.png", size=(320, 200))
        with pytest.raises(OutputError, match="cannot draw"):
            write_gif(bad, robot, tmp_path / "a.gif", size=SMALL)
    assert list(tmp_path.iterdir()) == []


def test_far_but_drawable_poses_draw_without_warnings(tmp_path) -> None:
    import warnings

    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    pose = traj.pose.copy()
    pose[:, :2] += 1e9  # a million km out: still a picture, with an offset on the axes
    far = Trajectory(traj.robot, traj.wheels, traj.t, pose, traj.twist, traj.omega)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_png(far, robot, tmp_path / "a.png", size=(320, 200))
        write_gif(far, robot, tmp_path / "a.gif", size=SMALL)
    assert Image.open(tmp_path / "a.png").size == (320, 200)


@pytest.mark.parametrize("writer, name", [("png", "out.jpg"), ("png", "out.gif"), ("gif", "out.png"), ("gif", "x.GIFF")])
def test_mismatched_picture_extensions_are_refused(tmp_path, writer: str, name: str) -> None:
    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    with pytest.raises(OptionError, match="bytes"):
        if writer == "png":
            write_png(traj, robot, tmp_path / name, size=(320, 200))
        else:
            write_gif(traj, robot, tmp_path / name, size=SMALL)
    assert list(tmp_path.iterdir()) == []
    write_png(traj, robot, tmp_path / "UPPER.PNG", size=(320, 200))  # case does not matter


def test_run_refuses_mismatched_extensions_before_simulating(tmp_path) -> None:
    for flag, name in (("--png", "out.jpg"), ("--gif", "out.png")):
        done = _cli("run", "robots/mecanum.yaml", "--omega", "1.5,-1.5,1.5,-1.5", "--out", str(tmp_path),
                    flag, str(tmp_path / name))
        assert done.returncode == 1 and flag in done.stderr and "Traceback" not in done.stderr
        assert list(tmp_path.iterdir()) == []  # refused before anything was written


def test_decimation_bound_holds_for_points_crowded_into_one_pixel() -> None:
    from wheelsim.pictures.decimate import path_rows

    rng = np.random.default_rng(7)
    # a run that dithers inside one half-pixel square between two nearly equal points, then leaves:
    # only the grid pass sees the dithering points, so its cell size is what bounds their error
    px = np.vstack([[0.0, 0.0], rng.uniform(0, 0.499, size=(2000, 2)), [0.0, 0.001], [-30.0, 0.0]])
    rows = path_rows(px, 0.5)
    assert _distance_to_polyline(px, px[rows]).max() <= 0.5



# -- a path that retraces itself is drawn once (issue 10: drawing bounded by the pixels) ---

def _pieces_bound(tol: float) -> float:
    from wheelsim.pictures import decimate

    return tol + 2 * np.sqrt(2) * decimate.RETRACE_CELL + decimate.RETRACE_SPACING / 2


def _drawn_segments(px: np.ndarray, rows: np.ndarray, breaks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) ends of the drawn segments of path_pieces' answer, and the row where each ends."""
    good = ~breaks
    return np.stack([px[rows[:-1][good]], px[rows[1:][good]]], axis=1), rows[1:][good]


def _distance_to_segments(points: np.ndarray, seg: np.ndarray) -> np.ndarray:
    a, d = seg[:, 0], seg[:, 1] - seg[:, 0]
    L2 = np.maximum((d ** 2).sum(axis=1), 1e-300)
    p = points[:, None, :]
    s = np.clip(((p - a) * d).sum(axis=2) / L2, 0.0, 1.0)
    return np.sqrt(((p - (a + s[..., None] * d)) ** 2).sum(axis=2)).min(axis=1)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 2000), tol=st.sampled_from([0.25, 0.5, 1.0]),
       kind=st.sampled_from(["walk", "laps", "drifting laps", "back and forth"]),
       chunk=st.sampled_from([None, 7, 100]), part=st.sampled_from([None, 3, 50]),
       grid=st.sampled_from([None, 50]))
def test_pieces_stay_within_their_bound_at_every_time(seed: int, n: int, tol: float, kind: str,
                                                      chunk: int | None, part: int | None, grid: int | None) -> None:
    """Every point of the path is within the bound of the pieces drawn up to its own row
    (the GIF's trail at that time), whatever was dropped as retraced. Small chunks and parts
    make a short path cross as many of their boundaries as a run of millions of steps."""
    from wheelsim.pictures import decimate

    with pytest.MonkeyPatch.context() as mp:
        if chunk:
            mp.setattr(decimate, "RETRACE_CHUNK", chunk)
        if part:
            mp.setattr(decimate, "RETRACE_PART", part)
        if grid:  # the grid pass in chunks of 50 rows, skipped when its first 120 would keep most of theirs
            mp.setattr(decimate, "CHUNK", grid)
            mp.setattr(decimate, "GRID_TRIAL", 120)
        _check_pieces(seed, n, tol, kind)


def _check_pieces(seed: int, n: int, tol: float, kind: str) -> None:
    from wheelsim.pictures.decimate import path_pieces

    rng = np.random.default_rng(seed)
    if kind == "walk":
        px = np.cumsum(rng.normal(scale=rng.uniform(0.01, 3.0), size=(n, 2)), axis=0)
    elif kind in ("laps", "drifting laps"):
        laps = rng.uniform(1, 40)
        th = np.linspace(0, 2 * np.pi * laps, n)
        # a slow drift: each lap a little off the last; a chain of laps each hiding the next must not hide it
        drift = rng.uniform(0.05, 0.5) * th / (2 * np.pi) if kind == "drifting laps" else 0.0
        px = rng.uniform(5, 150) * np.stack([np.cos(th), np.sin(th)], axis=-1) + rng.normal(scale=0.02, size=(n, 2))
        px[:, 0] += drift
    else:
        px = np.stack([np.sin(np.linspace(0, rng.uniform(1, 200), n)) * 50, np.zeros(n)], axis=-1)
    scale = rng.uniform(0.5, 4.0)
    rows, breaks = path_pieces(px / scale, scale, tol)  # metres in, pixels out
    assert rows[0] == 0 and rows[-1] == n - 1 and np.all(np.diff(rows) > 0) and len(breaks) == len(rows) - 1
    bound = _pieces_bound(tol) * (1 + 1e-9)
    seg, ends = _drawn_segments(px, rows, breaks)
    if len(seg) == 0:  # everything is one point: a single row or all rows in one place
        assert np.hypot(*(px - px[0]).T).max() <= bound
        return
    assert _distance_to_segments(px, seg).max() <= bound
    for i in np.unique(np.linspace(0, n - 1, 6).astype(int)):
        last = rows[rows <= i][-1]  # the trail so far: every segment ending by then
        if (ends <= last).any():
            assert _distance_to_segments(px[:last + 1], seg[ends <= last]).max() <= bound


@pytest.mark.parametrize("chunk", [7, None])
def test_laps_that_drift_a_little_each_time_are_all_drawn(chunk: int | None, monkeypatch) -> None:
    """40 laps, each 0.05 px beside the last (2 px in all): each lap is close to the one
    before, so only a drawn lap may hide another, never a dropped one (no chain)."""
    from wheelsim.pictures import decimate

    if chunk:
        monkeypatch.setattr(decimate, "RETRACE_CHUNK", chunk)
        monkeypatch.setattr(decimate, "RETRACE_PART", 3)
    th = np.linspace(0, 2 * np.pi * 40, 8_000)
    px = 50 * np.stack([np.cos(th), np.sin(th)], axis=-1)
    px[:, 0] += 0.05 * th / (2 * np.pi)
    rows, breaks = decimate.path_pieces(px, 1.0, 0.5)
    seg, _ = _drawn_segments(px, rows, breaks)
    assert _distance_to_segments(px, seg).max() <= _pieces_bound(0.5)


def test_a_circle_retraced_many_times_keeps_about_one_lap() -> None:
    from wheelsim.pictures.decimate import path_pieces

    def kept(laps: float) -> int:
        th = np.linspace(0, 2 * np.pi * laps, int(4000 * laps) + 1)  # 4,000 points a lap (0.16 px apart)
        rows, _ = path_pieces(100 * np.stack([np.cos(th), np.sin(th)], axis=-1), 1.0)
        return len(rows)

    one, many = kept(1.0), kept(200.0)
    assert one < 100  # RDP on one lap: a chord every 0.2 rad or so
    assert many <= one + 10, (one, many)  # the 199 retraced laps add nothing


def _ink(rgb: np.ndarray, colour: tuple[int, int, int], within: float) -> np.ndarray:
    return np.argwhere(np.abs(rgb.astype(int) - colour).max(axis=-1) <= within)


def _path_ink(rgb: np.ndarray, without: np.ndarray) -> np.ndarray:
    """Pixels (y, x) where the path changed the picture: against the same picture drawn without it."""
    return np.argwhere(np.abs(rgb.astype(int) - without.astype(int)).max(axis=-1) > 40)


def _farthest(a: np.ndarray, b: np.ndarray) -> float:
    """The largest distance (px) from a pixel of ``a`` to the nearest pixel of ``b``."""
    worst = 0.0
    for i in range(0, len(a), 2000):
        d = np.sqrt(((a[i:i + 2000, None, :] - b[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
        worst = max(worst, float(d.max()))
    return worst


def test_retraced_laps_look_like_the_undecimated_drawing(tmp_path, monkeypatch) -> None:
    """PNG and GIF of 12 laps, drawn with and without the decimation: the path's pixels
    of each are within about a pixel of the other's, and the GIF's trail draws no chord.
    (Drawn 12 times over, the undecimated line looks bolder: its antialiased edges add up,
    so its faint fringe, and where ghosts cover it, reach up to 2 sqrt 2 px beyond the line
    drawn once: that side's bound is 3 px. A lap dropped wrongly would be tens of pixels.)"""
    from wheelsim.pictures import decimate

    traj, robot = closed_form(MECANUM, [1.0, 1.0, 1.0, 1.0], T=1.0, dt=1.0)  # the robot only
    t = np.arange(12_001) * 0.025
    r, u = 0.3, 0.5
    pose = np.stack([u / r * np.sin(r * t), u / r * (1 - np.cos(r * t)), r * t], axis=-1)  # 12 laps of 21 s
    ones = np.ones((len(t), 1))
    traj = Trajectory(robot.name, traj.wheels, t, pose, ones * [u, 0.0, r], ones * traj.omega[0])
    write_png(traj, robot, tmp_path / "new.png")
    write_gif(traj, robot, tmp_path / "new.gif", max_frames=40, speed=100)
    monkeypatch.setattr(decimate, "path_pieces",
                        lambda xy, *args: (np.arange(len(xy)), np.zeros(len(xy) - 1, bool)))
    write_png(traj, robot, tmp_path / "full.png")
    write_gif(traj, robot, tmp_path / "full.gif", max_frames=40, speed=100)
    monkeypatch.setattr(decimate, "path_pieces", lambda xy, *args: (np.zeros(1, int), np.zeros(0, bool)))
    write_png(traj, robot, tmp_path / "none.png")  # the same picture without its path
    new, full, none = (np.asarray(Image.open(tmp_path / f"{k}.png").convert("RGB")) for k in ("new", "full", "none"))
    a, b = _path_ink(new, none), _path_ink(full, none)
    assert len(a) > 1000 and len(b) > 1000
    assert _farthest(a, b) <= 1.5 and _farthest(b, a) <= 3.0
    for k in (10, 25, 39):  # frames on later laps: the robot on a stretch drawn already
        fa, fb = (frames_of((tmp_path / f"{name}.gif").read_bytes())[0][k] for name in ("new", "full"))
        a, b = _ink(fa, COLOURS["trail"], 0), _ink(fb, COLOURS["trail"], 0)
        assert len(a) > 300 and len(b) > 300
        assert _farthest(a, b) <= 1.5 and _farthest(b, a) <= 1.5, k


# -- one colour language (issue 14) -------------------------------------------------------

def test_deuteranopia_simulation_merges_red_and_green_but_not_our_colours() -> None:
    from wheelsim.pictures import colours as C

    # Machado's matrices keep white white and black black (each row sums to 1)
    np.testing.assert_allclose(C.DEUTERANOPIA.sum(axis=1), 1.0, atol=1e-5)
    np.testing.assert_array_equal(C.deuteranopia(np.array([255, 255, 255])), [255, 255, 255])
    seen = lambda a, b: float(np.linalg.norm(C.deuteranopia(np.array(a)).astype(float)  # noqa: E731
                                             - C.deuteranopia(np.array(b)).astype(float)))
    # the old palette's spin colours (green 44,160,44 forward, red 214,39,40 backward) nearly merge
    assert seen((44, 160, 44), (214, 39, 40)) < 0.4 * np.linalg.norm(np.subtract((44, 160, 44), (214, 39, 40)))
    meaning = [C.MOTION, C.SLIP, C.BODY_FILL, C.WHEEL, C.HEADING, C.PAPER, C.WHEEL_FREE, C.LIMITED]
    for i, a in enumerate(meaning):
        for b in meaning[i + 1:]:
            assert seen(a, b) > 45, (a, b)
    # the limited band as drawn (yellow at LIMITED_ALPHA over the white panel) against the paper
    # and the grey of the commands drawn on it
    band = tuple(np.round(255 - C.LIMITED_ALPHA * (255 - np.array(C.LIMITED))).astype(int))
    assert seen(band, C.PAPER) > 45 and seen(band, C.MUTED) > 45 and seen(band, C.GRID) > 45


def _count(rgb: np.ndarray, colour: tuple[int, int, int]) -> int:
    return int(np.all(rgb[..., :3] == colour, axis=-1).sum())


def test_slip_colour_marks_skidding_wheels_and_nothing_else(tmp_path) -> None:
    from wheelsim.pictures import colours as C
    from wheelsim.simulation.simulator import simulate

    skid = parse_robot(open("robots/skid_steer_fixed.yaml").read())
    traj = simulate(skid, omega=[2, 2, 5, 5], duration=2.0, dt=0.1)
    write_png(traj, skid, tmp_path / "skid.png", size=(640, 320))
    write_gif(traj, skid, tmp_path / "skid.gif", size=SMALL)
    strafe, robot = closed_form(MECANUM, STRAFE, T=2.0)
    write_png(strafe, robot, tmp_path / "strafe.png", size=(640, 320))
    write_gif(strafe, robot, tmp_path / "strafe.gif", size=SMALL)
    png = lambda name: np.asarray(Image.open(tmp_path / name).convert("RGB"))  # noqa: E731
    assert _count(png("skid.png"), C.SLIP) > 20 and _count(png("strafe.png"), C.SLIP) == 0
    skid_frames, _ = frames_of((tmp_path / "skid.gif").read_bytes())
    strafe_frames, _ = frames_of((tmp_path / "strafe.gif").read_bytes())
    assert all(_count(f, C.SLIP) > 10 for f in skid_frames[1:])
    assert all(_count(f, C.SLIP) == 0 for f in strafe_frames)
    # the trail is blue, the spin arrows white inside dark tyres; no green or red anywhere
    last = strafe_frames[-1]
    assert _count(last, C.MOTION) > 20 and _count(last, C.WHEEL) > 20 and _count(last, C.SPIN) > 0
    for old in ((44, 160, 44), (214, 39, 40), (230, 0, 180), (255, 127, 14)):
        assert _count(last, old) == 0 and _count(png("strafe.png"), old) == 0


def test_spin_arrows_fit_inside_their_tyres() -> None:
    from matplotlib.path import Path as MPath

    fp = draw.footprint(parse_robot(MECANUM))
    arrows = draw.spin_arrows(fp, np.array([1, -1, 1, -1]))
    tyres = draw.wheel_polygons(fp)
    for i in range(fp.n):
        assert MPath(tyres[i]).contains_points(arrows[i], radius=1e-9).all()
    # forward points along +x_c, backward along -x_c
    assert arrows[0, 0, 0] > fp.centre[0, 0] and arrows[1, 0, 0] < fp.centre[1, 0]


def test_public_drawing_api_loads_lazily() -> None:
    code = ("import sys, wheelsim; before = 'matplotlib' in sys.modules or 'wheelsim.pictures.plot' in sys.modules; "
            "from wheelsim.pictures import plot, animate, html; "
            "print(before, wheelsim.write_png is plot.write_png, wheelsim.write_gif is animate.write_gif, "
            "wheelsim.write_html is html.write_html, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "True", "True", "True", "False"]


def test_run_writes_the_html_page_and_plays_fast_gifs(tmp_path) -> None:
    done = _cli("run", "robots/mecanum.yaml", "--omega", "1.5,-1.5,1.5,-1.5", "--duration", "120", "--dt", "1",
                "--out", str(tmp_path), "--html", str(tmp_path / "m.html"), "--json", "--no-png")
    assert done.returncode == 0, done.stderr
    import json

    files = json.loads(done.stdout)["files"]
    assert files["html"] == str(tmp_path / "m.html") and (tmp_path / "m.html").read_text().startswith("<!DOCTYPE html>")
    assert "2x faster than real time" in done.stderr and "--speed 1" in done.stderr  # 120 s plays in 60 s
    _, delays = frames_of((tmp_path / "mecanum.gif").read_bytes())
    assert sum(delays) == 60_000
    slow = _cli("run", "robots/mecanum.yaml", "--omega", "1.5,-1.5,1.5,-1.5", "--duration", "120", "--dt", "1",
                "--out", str(tmp_path / "b"), "--no-png", "--speed", "1", "--max-frames", "1")
    assert slow.returncode == 0, slow.stderr  # one 120 s frame: within what a GIF can hold
    _, delays = frames_of((tmp_path / "b" / "mecanum.gif").read_bytes())
    assert delays == [120_000]
    bad = _cli("run", "robots/mecanum.yaml", "--omega", "1,1,1,1", "--out", str(tmp_path / "c"), "--html", "x.png")
    assert bad.returncode == 1 and "--html" in bad.stderr
    assert not (tmp_path / "c").exists() or not list((tmp_path / "c").iterdir())  # nothing written


def test_a_png_of_a_long_run_draws(tmp_path) -> None:
    traj, robot = closed_form(MECANUM, [1.0, 2.0, 2.0, 1.0], T=30.0, dt=0.01)  # 3001 rows: extent samples them
    write_png(traj, robot, tmp_path / "long.png", size=(640, 320))
    assert Image.open(tmp_path / "long.png").size == (640, 320)


# -- nothing hides anything (issue 14) -----------------------------------------------------

def _right_panels(fig) -> list:  # type: ignore[no-untyped-def]
    return sorted([a for a in fig.axes if a.get_ylabel() and "[m]" not in a.get_ylabel()],
                  key=lambda a: -a.get_position().y0)


def test_equal_wheel_lines_are_one_line_naming_every_wheel_and_r_has_its_own_panel() -> None:
    from wheelsim.pictures.plot import figure_png

    traj, robot = closed_form(MECANUM, STRAFE, T=2.0)
    fig = figure_png(traj, robot, (800, 400))
    omega, uv, r = _right_panels(fig)
    labels = [t.get_text() for t in omega.get_legend().get_texts()]
    assert labels == ["0 front_left\n= 2 rear_right", "1 rear_left\n= 3 front_right"]
    assert len(omega.get_lines()) == 2  # 4 wheels, two speeds: two lines, none hidden under another
    assert [t.get_text() for t in uv.get_legend().get_texts()] == ["u forward", "v left"]
    assert r.get_ylabel().startswith("r ") and [ln.get_label() for ln in r.get_lines()] == ["r yaw"]
    assert r.get_ylim() != uv.get_ylim()


def test_steered_robots_get_a_steering_panel_and_linear_inputs_are_lines() -> None:
    from dataclasses import replace

    from wheelsim.pictures.plot import figure_png
    from wheelsim.simulation.simulator import simulate

    car = parse_robot(open("robots/car.yaml").read())
    traj = simulate(car, twist=[1.0, 0.0, 0.5], duration=2.0, dt=0.1)
    panels = _right_panels(figure_png(traj, car, (800, 400)))
    assert [p.get_ylabel() for p in panels] == ["omega [rad/s]", "u, v [m/s]", "r [rad/s]", "steering [deg]"]
    steer = panels[-1]
    drawn = sorted(float(np.mean(ln.get_ydata())) for ln in steer.get_lines())
    expected = sorted(np.degrees(traj.steer[-1]).tolist())
    np.testing.assert_allclose(drawn, expected, rtol=1e-6)
    assert all(ln.get_drawstyle() == "steps-post" for ln in panels[0].get_lines())
    linear = replace(traj, interp="linear")
    assert all(ln.get_drawstyle() == "default" for ln in _right_panels(figure_png(linear, car, (800, 400)))[0].get_lines())
    strafe, robot = closed_form(MECANUM, STRAFE, T=1.0)
    assert len(_right_panels(figure_png(strafe, robot, (800, 400)))) == 3  # no steering panel without steering


def test_fonts_follow_the_picture_size() -> None:
    from wheelsim.pictures.plot import figure_png

    traj, robot = closed_form(MECANUM, STRAFE, T=1.0)
    small, big = figure_png(traj, robot, (640, 320)), figure_png(traj, robot, (1920, 1080))
    size = lambda fig: fig.axes[0].xaxis.label.get_fontsize()  # noqa: E731
    # 1920x1080 is 1.5 times the default 1280x640 (the lesser ratio); 640x320 would be 0.5, floored at 0.55
    assert size(big) == pytest.approx(9.0 * 1.5) and size(small) == pytest.approx(9.0 * 0.55)
    assert big.axes[-1].xaxis.label.get_fontsize() == pytest.approx(9.0 * 1.5)


def test_start_and_end_labels_do_not_cover_each_others_footprint() -> None:
    from wheelsim.pictures.plot import figure_png

    traj, robot = closed_form(MECANUM, [1.0, 1.0, 1.0, 1.0], T=1.0)  # drives 0.3 m: the end overlaps the start
    fig = figure_png(traj, robot, (800, 400))
    fig.canvas.draw()
    ax = fig.axes[0]
    texts = {t.get_text(): t.get_window_extent() for t in ax.texts}
    assert set(texts) >= {"start", "end"}
    fp = draw.footprint(robot)
    for pose in (traj.pose[0], traj.pose[-1]):  # no turning: each footprint is its bounding box
        corners = ax.transData.transform(draw.to_world(draw.outline_points(fp), pose))
        (x0, y0), (x1, y1) = corners.min(axis=0), corners.max(axis=0)
        for box in texts.values():
            assert box.x1 <= x0 or box.x0 >= x1 or box.y1 <= y0 or box.y0 >= y1, (box, (x0, y0, x1, y1))
    assert not texts["start"].overlaps(texts["end"])


def test_a_batch_run_is_refused_with_the_way_to_draw_a_member(tmp_path) -> None:
    import wheelsim

    robot = parse_robot(MECANUM)
    batch = wheelsim.RobotBatch.of(robot, 2)
    traj = wheelsim.simulate(batch, omega=STRAFE, duration=1.0, dt=0.1)
    with pytest.raises(OutputError, match="member"):
        write_png(traj, robot, tmp_path / "b.png", size=(320, 200))
    write_png(traj.member(1), robot, tmp_path / "b.png", size=(320, 200))


# -- where the motor limits acted (issue 11) ------------------------------------------------

def _limited_run() -> tuple[Trajectory, object]:
    """A run whose commands the limits changed at t in [1, 2) (wheel 0) and [3, 3.2) (wheel 2)."""
    from dataclasses import replace

    traj, robot = closed_form(MECANUM, [1.0, 1.0, 1.0, 1.0], T=4.0, dt=0.01)
    omega = traj.omega.copy()
    omega[100:200, 0] = 0.6   # clipped to a max_speed of 0.6
    omega[300:320, 2] = 0.8
    return replace(traj, omega=omega, command=traj.omega.copy()), robot


def test_png_marks_where_the_limits_changed_a_command() -> None:
    from wheelsim.pictures import colours as C
    from wheelsim.pictures.plot import figure_png

    traj, robot = _limited_run()
    fig = figure_png(traj, robot, (800, 400))
    omega = _right_panels(fig)[0]
    bands = [p for p in omega.patches if np.allclose(p.get_facecolor()[:3], C.mpl(C.LIMITED))]
    spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in bands)
    np.testing.assert_allclose(spans, [(1.0, 2.0), (3.0, 3.2)], atol=1e-9)
    # the command drawn beside the achieved speed where it was changed, and only there
    cmd = [ln for ln in omega.get_lines() if np.allclose(ln.get_color(), C.mpl(C.MUTED))]
    assert len(cmd) == 2
    for line, (a, b) in zip(sorted(cmd, key=lambda ln: np.nanmin(np.where(np.isfinite(ln.get_ydata()),
                                                                            ln.get_xdata(), np.nan))), spans):
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata(), float)
        shown = np.isfinite(y)
        assert x[shown].min() == pytest.approx(a) and x[shown].max() == pytest.approx(b) and np.all(y[shown] == 1.0)
    labels = [t.get_text() for t in omega.get_legend().get_texts()]
    assert "limited" in labels and "commanded" in labels
    # and a person sees it: the panel is yellow at t = 1.3 s and white at t = 0.3 s (between grid lines)
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)
    (x_in, y0), (x_out, y1) = omega.transData.transform([(1.3, omega.get_ylim()[0]), (0.3, omega.get_ylim()[1])])
    h = rgb.shape[0]
    col = lambda x: rgb[int(h - y1) + 3: int(h - y0) - 3, int(x)]  # noqa: E731
    band = np.round(255 - C.LIMITED_ALPHA * (255 - np.array(C.LIMITED)))
    near = lambda px: np.all(np.abs(px - band) <= 3, axis=-1).mean()  # noqa: E731
    assert near(col(x_in)) > 0.6 and near(col(x_out)) == 0.0
    # a run the limits did not touch has no marks
    plain, robot = closed_form(MECANUM, [1.0, 1.0, 1.0, 1.0], T=4.0, dt=0.01)
    omega = _right_panels(figure_png(plain, robot, (800, 400)))[0]
    assert not omega.patches and "limited" not in omega.get_title(loc="left")


def test_limited_spans_merge_within_a_pixel_column_and_stay_bounded() -> None:
    from wheelsim.pictures.plot import limited_spans

    t = np.arange(100_001) * 0.001  # 100 s
    every_other = (np.arange(100_001) % 2 == 0)
    assert limited_spans(t, every_other, 400) == [(0.0, 100.0)]  # gaps of 1 ms, a column is 0.25 s
    mask = np.zeros(100_001, bool)
    mask[10_000:10_001] = True  # one step: still at least a column wide
    mask[50_000:60_000] = True
    spans = limited_spans(t, mask, 400)
    assert spans[0] == pytest.approx((10.0, 10.25)) and spans[1] == pytest.approx((50.0, 60.0))
    rng = np.random.default_rng(1)
    assert len(limited_spans(t, rng.random(100_001) < 0.001, 400)) <= 200


def test_drift_png_speaks_the_palette_only(tmp_path) -> None:
    """Every coloured pixel of the drift PNG is the motion blue (or its blend with white or grey):
    the old crimson, green and orange are gone, and x, y, psi are told apart by panel, not colour."""
    from wheelsim.pictures import colours as C
    from wheelsim.pictures.drift_plot import write_drift_png

    t = np.linspace(0.0, 10.0, 201)
    odo = np.stack([np.zeros_like(t), 0.3 * t, np.zeros_like(t)], axis=1)
    growth = (t / 10.0)[:, None, None] * np.eye(3)
    cov = growth * np.array([1e-2, 1e-3, 1e-3])
    rng = np.random.default_rng(0)
    ends = odo[-1] + rng.normal(size=(500, 3)) * np.sqrt([1e-2, 1e-3, 1e-3])
    write_drift_png(tmp_path / "d.png", "bot", t, odo, np.zeros_like(odo), cov, cov * 1.05, ends, size=(900, 320))
    rgb = np.asarray(Image.open(tmp_path / "d.png").convert("RGB")).reshape(-1, 3).astype(float)
    chroma = rgb.max(axis=1) - rgb.min(axis=1)
    coloured = rgb[chroma > 30]
    assert len(coloured) > 100  # the odometry's path and end are blue
    # hue of each coloured pixel against the motion blue's (blends with white or grey keep the hue)
    import colorsys

    hue = lambda c: colorsys.rgb_to_hsv(*(np.asarray(c, float) / 255.0))[0]  # noqa: E731
    hues = np.array([hue(c) for c in coloured[:: max(1, len(coloured) // 2000)]])
    assert np.all(np.abs(hues - hue(C.MOTION)) < 0.03), sorted(set(np.round(hues, 2)))


@pytest.mark.parametrize("size", [(200, 200), (1920, 1080), (120, 120), (400, 130)])
def test_every_gif_label_is_inside_the_frame(tmp_path, size: tuple[int, int]) -> None:
    from wheelsim.pictures.animate import still_figure

    traj, robot = closed_form(MECANUM, [1.0, 2.0, 2.0, 1.0], T=3.0)
    robot = robot.model_copy(update={"name": "a_robot_with_a_long_name"})
    write_gif(traj, robot, tmp_path / "g.gif", size=size, max_frames=2)
    (first, last), _ = frames_of((tmp_path / "g.gif").read_bytes())
    # nothing drawn touches the frame's edge: a clipped label would (its glyphs cut at the border)
    for frame in (first, last):
        edges = np.concatenate([frame[0], frame[-1], frame[:, 0], frame[:, -1]])
        assert np.all(edges == 255), size
    # and every text of the still picture lies inside it, the title clear of the clock's corner
    fp = draw.footprint(robot)
    rows = draw.extent_rows(traj.pose)
    fig, ax, *_ = still_figure(traj, robot, fp, draw.trajectory_angles(robot, fp, traj, rows), rows, size,
                               clock_px=60.0)
    renderer = fig.canvas.get_renderer()
    texts = [ax.xaxis.label, ax.yaxis.label, *fig.texts]
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):  # the ticks in view are drawn
        texts += [tick.label1 for tick in axis.get_major_ticks() if lo <= tick.get_loc() <= hi and tick.label1.get_text()]
    for text in texts:
        box = text.get_window_extent(renderer)
        assert 0 <= box.x0 and box.x1 <= size[0] and 0 <= box.y0 and box.y1 <= size[1], (text.get_text(), box, size)
    assert fig.texts[0].get_window_extent(renderer).x1 <= size[0] - 60.0


@pytest.mark.parametrize("name", sorted(p.stem for p in __import__("pathlib").Path("robots").glob("*.yaml")))
def test_layout_arrows_and_labels_hide_no_wheel_label_or_other_arrow(name: str) -> None:
    """Every robots/ layout, measured on the drawn figure with matplotlib's own path geometry:
    a push arrow crosses no wheel but its own and no other arrow; a wheel label covers no
    wheel and no arrow, and no other label."""
    from matplotlib.collections import PolyCollection
    from matplotlib.path import Path as MPath
    from matplotlib.text import Annotation

    from wheelsim.pictures import colours as C
    from wheelsim.pictures.plot import figure_layout

    robot = parse_robot(open(f"robots/{name}.yaml").read())
    fig = figure_layout(robot)
    fig.canvas.draw()
    ax = fig.axes[0]
    to_px = ax.transData.transform
    tyres = [c for c in ax.collections if isinstance(c, PolyCollection) and c.get_zorder() == 2][0]
    wheels = [MPath(to_px(p.vertices)) for p in tyres.get_paths()]
    w = robot.arrays()
    centres = to_px(np.stack([w.dx, w.dy], axis=1))
    arrows = [a for a in ax.texts if isinstance(a, Annotation) and a.arrow_patch is not None
              and np.allclose(a.arrow_patch.get_edgecolor()[:3], C.mpl(C.MOTION))]
    assert len(arrows) == sum(w.driven and w.type.value != "castor" for w in robot.wheels)
    segments = [to_px(np.array([a.xyann, a.xy], float)) for a in arrows]
    for seg in segments:
        line = MPath(seg)
        own = int(np.argmin([np.min(np.hypot(*(np.linspace(seg[0], seg[1], 50) - c).T)) for c in centres]))
        for j, wheel in enumerate(wheels):
            if j != own:
                assert not line.intersects_path(wheel, filled=True), (name, own, j)
    for i, s in enumerate(segments):
        for t in segments[i + 1:]:
            assert not MPath(s).intersects_path(MPath(t), filled=False), name
    labels = [t.get_bbox_patch().get_window_extent() for t in ax.texts
              if not isinstance(t, Annotation) and t.get_bbox_patch() is not None]
    assert len(labels) == len(robot.wheels)
    for k, box in enumerate(labels):
        outline = MPath([(box.x0, box.y0), (box.x1, box.y0), (box.x1, box.y1), (box.x0, box.y1), (box.x0, box.y0)])
        for wheel in wheels:
            assert not outline.intersects_path(wheel, filled=True), (name, k)
        for seg in segments:
            assert not MPath(seg).intersects_bbox(box, filled=True), (name, k)
        for other in labels[k + 1:]:
            assert not box.overlaps(other), (name, k)


def test_narrow_tyres_stay_dark_enough_to_see_in_a_gif(tmp_path) -> None:
    """mecanum_x's tyres are about 4 pixels wide in a 480 x 480 GIF: drawn without a paper edge
    or stripes and with a slim spin arrow, they show most of their area in the tyre colour
    (with both, less than half of it was left)."""
    from wheelsim.pictures import colours as C
    from wheelsim.simulation.simulator import simulate

    robot = parse_robot(open("robots/mecanum_x.yaml").read())
    traj = simulate(robot, twist=[0.0, 0.3, 0.0], duration=2.0, dt=0.1)
    write_gif(traj, robot, tmp_path / "x.gif", max_frames=2)
    (_, last), _ = frames_of((tmp_path / "x.gif").read_bytes())
    count = lambda c: int(np.all(last == c, axis=-1).sum())  # noqa: E731
    drawn = count(C.BODY_FILL) + count(C.WHEEL) + count(C.HEADING)  # the body's area, all it covers
    w = robot.arrays()
    share = float(np.sum(2 * w.a * 0.4 * w.a)) / (robot.body.length * robot.body.width)  # tyres (2a x 0.4a) / body
    assert count(C.WHEEL) >= 0.8 * share * drawn, (count(C.WHEEL), share * drawn)
    # the PNG's end footprint likewise, where its tyres are as narrow (640 x 320)
    write_png(traj, robot, tmp_path / "x.png", size=(640, 320))
    png = np.asarray(Image.open(tmp_path / "x.png").convert("RGB"))
    count = lambda c: int(np.all(png == c, axis=-1).sum())  # noqa: E731
    assert count(C.WHEEL) >= 0.8 * share * (count(C.BODY_FILL) + count(C.WHEEL)), (count(C.WHEEL), count(C.BODY_FILL))


@pytest.mark.parametrize("size", [(400, 200), (200, 200), (1920, 1080)])
def test_every_png_axis_label_is_inside_the_picture(size: tuple[int, int]) -> None:
    from wheelsim.pictures.plot import figure_png

    traj, robot = closed_form(MECANUM, [1.0, 2.0, 2.0, 1.0], T=3.0)
    fig = figure_png(traj, robot, size)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    labels = [a.xaxis.label for a in fig.axes if a.get_xlabel()] + [a.yaxis.label for a in fig.axes if a.get_ylabel()]
    assert len(labels) >= 5
    for text in labels:
        box = text.get_window_extent(renderer)
        assert 0 <= box.x0 and box.x1 <= size[0] and 0 <= box.y0 and box.y1 <= size[1], (text.get_text(), box, size)


MIXED = """
name: mixed
wheels:
  - {name: l, a: 1e-6, dx: 0, dy: 10000}
  - {name: r, a: 10000, dx: 0, dy: -1e-6}
"""


def test_a_robot_with_1_um_and_10_km_wheels_draws(tmp_path) -> None:
    """Both ends of the documented 1 um..10 km range in one robot: enlarging the tiny wheel to be
    seen would draw the big one 1e10 times larger, and the labels beside it overflowed FreeType."""
    from wheelsim import simulate
    from wheelsim.pictures.plot import write_layout_png

    robot = parse_robot(MIXED)
    traj = simulate(robot, omega=[1.0, 2.0], duration=1.0, dt=0.5)
    write_png(traj, robot, tmp_path / "a.png", size=(640, 320))
    write_gif(traj, robot, tmp_path / "a.gif", size=SMALL)
    write_layout_png(robot, tmp_path / "l.png", size=(320, 320))
    assert Image.open(tmp_path / "a.png").size == (640, 320)
    assert Image.open(tmp_path / "l.png").size == (320, 320)


def test_enlargement_shows_small_wheels_but_keeps_big_ones_inside_the_view() -> None:
    fp = draw.footprint(parse_robot(MIXED))
    # 40 km over 400 px: the 2 um wheel is 2e-8 px, the 20 km one 200 px
    factor = draw.enlargement(fp, 100.0, 400.0, 7.0)
    assert factor == 1.0  # 200 px is already past a quarter of the view: no room to enlarge
    fp_small = draw.footprint(parse_robot(MECANUM))  # 0.6 m wheels at 1 m/px: 0.6 px, to 7 px
    assert draw.enlargement(fp_small, 1.0, 400.0, 7.0) == pytest.approx(7.0 / 0.6)
    # capped: the largest wheel (also the smallest here) ends at 0.25 * 20 px = 5 px
    assert draw.enlargement(fp_small, 1.0, 20.0, 7.0) == pytest.approx(5.0 / 0.6)


def test_gif_note_on_the_command_line_names_flags(tmp_path, capsys) -> None:
    from tests.cli_helpers import ROBOTS, run_main

    code, _, err = run_main(["run", str(ROBOTS / "mecanum.yaml"), "--omega", "1,1,1,1", "--duration", "70",
                             "--dt", "1", "--max-frames", "7", "--no-png", "--out", str(tmp_path / "o")], capsys)
    assert code == 0, err
    assert "--max-frames 7)" in err and "(--speed 1: real time)" in err and "max_frames=" not in err, err
