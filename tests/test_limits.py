"""Motor limits and the achievable twist set, against closed forms.

Every expected number here is derived by hand in the test (or published: WPILib's tests of
desaturateWheelSpeeds, see docs/provenance.md), never taken from the code's own output.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.cli_helpers import wheelsim
from wheelsim.errors import RobotFileError
from wheelsim.kinematics.drive import Drive
from wheelsim.kinematics.limits import (
    Limits,
    bounding_box,
    clip_speeds,
    desaturate,
    desaturate_twist,
    extent,
    polytope_vertices,
    slew,
    slew_step,
    slice_polygon,
    turning_radius,
    twist_set,
)
from wheelsim.model.robot import Robot
from wheelsim.model.robotfile import parse_robot


def x_mecanum(a: float, l: float, d: float, w: float) -> Robot:
    """A standard X-layout mecanum (rollers -45/+45/+45/-45 at FL/FR/RL/RR), every wheel limited to w."""
    return parse_robot(f"""\
name: x
wheels:
  - {{name: fl, a: {a}, dx: {l},  dy: {d},  phi: -45, max_speed: {w}}}
  - {{name: fr, a: {a}, dx: {l},  dy: {-d}, phi: 45,  max_speed: {w}}}
  - {{name: rl, a: {a}, dx: {-l}, dy: {d},  phi: 45,  max_speed: {w}}}
  - {{name: rr, a: {a}, dx: {-l}, dy: {-d}, phi: -45, max_speed: {w}}}
""", "<x>")


def differential(a: float, d: float, w_left: float, w_right: float) -> Robot:
    return parse_robot(f"""\
name: diff
wheels:
  - {{name: left,  a: {a}, dx: 0, dy: {d},  max_speed: {w_left}}}
  - {{name: right, a: {a}, dx: 0, dy: {-d}, max_speed: {w_right}}}
""", "<diff>")


# ---- robot files ---------------------------------------------------------------------------

LIMITED = """\
name: lim
wheels:
  - {name: rl, type: fixed, a: 0.05, dx: 0, dy: 0.1, max_speed: 20, max_accel: 40}
  - {name: rr, type: fixed, a: 0.05, dx: 0, dy: -0.1, max_speed: 20}
  - {name: fl, type: steered, driven: false, a: 0.05, dx: 0.3, dy: 0.1, max_steer: 30, max_steer_rate: 90}
  - {name: fr, type: steered, driven: false, a: 0.05, dx: 0.3, dy: -0.1, max_steer: 30}
"""


def test_limits_are_read_in_si_units_and_radians() -> None:
    lim = Limits.of(parse_robot(LIMITED, "<lim>"))
    assert lim.wheels == ("rl", "rr") and lim.steer_wheels == ("fl", "fr")
    assert lim.max_speed.tolist() == [20.0, 20.0]
    assert lim.max_accel[0] == 40.0 and math.isinf(lim.max_accel[1])
    assert lim.max_steer == pytest.approx([math.pi / 6, math.pi / 6], abs=1e-15)
    assert lim.max_steer_rate[0] == pytest.approx(math.pi / 2) and math.isinf(lim.max_steer_rate[1])


@pytest.mark.parametrize(("wheel", "words"), [
    ("{name: c, type: castor, a: 0.1, dx: 0, dy: 0, d: 0.02, max_speed: 3}", ["max_speed", "castor has no motor"]),
    ("{name: c, type: steered, driven: false, a: 0.1, dx: 0, dy: 0, max_accel: 3}", ["max_accel", "undriven"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_steer: 30}", ["max_steer", "roller wheel does not steer"]),
    ("{name: c, type: fixed, a: 0.1, dx: 0, dy: 0, max_steer_rate: 30}", ["max_steer_rate", "fixed wheel"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_speed: -3}", ["max_speed", "greater than 0"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_speed: 0}", ["max_speed", "greater than 0"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_speed: .inf}", ["max_speed", "finite"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_accel: .nan}", ["max_accel", "finite"]),
    ("{name: c, a: 0.1, dx: 0, dy: 0, max_speed: fast}", ["max_speed"]),
    ("{name: c, type: steered, a: 0.1, dx: 0, dy: 0, max_steer: 200}", ["max_steer", "half a turn"]),
])
def test_limits_where_they_mean_nothing_are_refused(wheel: str, words: list[str]) -> None:
    with pytest.raises(RobotFileError) as err:
        parse_robot(f"name: r\nwheels:\n  - {wheel}\n", "<r>")
    text = str(err.value)
    assert "wheels[0]." in text and "<r>:3" in text, text
    for word in words:
        assert word in text, text


def test_schema_describes_the_limits() -> None:
    schema = Robot.model_json_schema()
    props = schema["$defs"]["Wheel"]["properties"]
    for key, unit in (("max_speed", "rad/s"), ("max_accel", "rad/s^2"), ("max_steer", "angle_unit"),
                      ("max_steer_rate", "per second")):
        assert unit in props[key]["description"], (key, props[key])


def test_info_shows_limits_in_the_wheel_table() -> None:
    from wheelsim.cli.report import wheel_table

    text = wheel_table(parse_robot(LIMITED, "<lim>"))
    header = text.splitlines()[0]
    for title in ("max_speed [rad/s]", "max_accel [rad/s^2]", "max_steer [deg]", "max_steer_rate [deg/s]"):
        assert title in header
    rows = text.splitlines()[1:]
    assert rows[0].split()[-4:] == ["20", "40", "-", "-"]
    assert rows[2].split()[-4:] == ["-", "-", "30", "90"]


# ---- closed forms ------------------------------------------------------------------------------


@pytest.mark.parametrize(("a", "l", "d", "w"), [(0.0475, 0.235, 0.15, 10.0), (0.1, 0.3, 0.3, 3.0), (0.05, 0.1, 0.4, 7.5)])
def test_x_mecanum_reaches_a_w_forward_and_sideways_and_a_w_over_l_plus_d_in_yaw(a: float, l: float, d: float,
                                                                                 w: float) -> None:
    # omega = (u -+ v -+ (l + d) r) / a: u alone needs u / a <= w, r alone (l + d) r / a <= w
    ext = extent(twist_set(x_mecanum(a, l, d, w)))
    assert ext.pure["u"] == pytest.approx((-a * w, a * w), rel=1e-12)
    assert ext.pure["v"] == pytest.approx((-a * w, a * w), rel=1e-12)
    assert ext.pure["r"] == pytest.approx((-a * w / (l + d), a * w / (l + d)), rel=1e-12)
    # |u| + |v| + (l + d)|r| <= a w: the box is the pure motions (an octahedron)
    for axis in "uvr":
        assert ext.box[axis] == pytest.approx(ext.pure[axis], rel=1e-9)
    # u-v slice: the square |u| + |v| <= a w with corners on the axes
    uv = slice_polygon(twist_set(x_mecanum(a, l, d, w)), (0, 1))
    assert uv is not None and len(uv) == 4
    expected = {(a * w, 0.0), (0.0, a * w), (-a * w, 0.0), (0.0, -a * w)}
    for p in uv:
        assert min(math.dist(p, e) for e in expected) < 1e-12


@pytest.mark.parametrize(("a", "d", "wl", "wr"), [(0.3, 0.2, 10.0, 10.0), (0.1, 0.25, 4.0, 6.0)])
def test_differential_set_is_a_rhombus_in_u_r(a: float, d: float, wl: float, wr: float) -> None:
    # omega_L = (u - d r) / a, omega_R = (u + d r) / a: |u - d r| <= a wL, |u + d r| <= a wR.
    ts = twist_set(differential(a, d, wl, wr))
    assert ts.dimension == 2
    poly = slice_polygon(ts, (0, 2))
    assert poly is not None and len(poly) == 4
    # corners where both wheels are at their limit: u -+ d r = +-a wL, u + d r = +-a wR
    corners = []
    for sl in (1, -1):
        for sr in (1, -1):
            u = (sl * a * wl + sr * a * wr) / 2
            r = (sr * a * wr - sl * a * wl) / (2 * d)
            corners.append((u, r))
    for c in corners:
        assert min(math.dist(c, p) for p in poly) < 1e-12, (c, poly)
    ext = extent(ts)
    assert ext.pure["v"] == (0.0, 0.0)  # a differential drive cannot move sideways
    assert ext.pure["u"] == pytest.approx((-a * min(wl, wr), a * min(wl, wr)), rel=1e-12)
    assert ext.pure["r"] == pytest.approx((-a * min(wl, wr) / d, a * min(wl, wr) / d), rel=1e-12)
    # the box: u reaches a (wL + wR)/2 ... no: u is largest with r helping, at a corner
    assert ext.box["u"][1] == pytest.approx(max(c[0] for c in corners), rel=1e-12)
    assert ext.box["r"][1] == pytest.approx(max(c[1] for c in corners), rel=1e-12)


def test_kiwi_extent_from_its_geometry() -> None:
    # Omni wheels at angles alpha = 0, 120, 240 deg on a circle of radius L, driving tangentially
    # (theta = alpha + 90): omega_i = (-sin(alpha_i) u + cos(alpha_i) v + L r) / a.
    a, L, w = 0.05, 0.2, 12.0
    rows = []
    for alpha in (0, 120, 240):
        x, y = L * math.cos(math.radians(alpha)), L * math.sin(math.radians(alpha))
        rows.append(f"  - {{name: w{alpha}, a: {a}, theta: {alpha + 90}, dx: {x!r}, dy: {y!r}, phi: 0, max_speed: {w}}}")
    ts = twist_set(parse_robot("name: kiwi\nwheels:\n" + "\n".join(rows) + "\n", "<kiwi>"))
    ext = extent(ts)
    c = a * w
    # u alone: the busiest wheel has |sin alpha| = sin 120 = sqrt(3)/2
    assert ext.pure["u"] == pytest.approx((-2 * c / math.sqrt(3), 2 * c / math.sqrt(3)), rel=1e-12)
    # v alone: the wheel at alpha = 0 has |cos alpha| = 1
    assert ext.pure["v"] == pytest.approx((-c, c), rel=1e-12)
    # r alone: every wheel at L r / a
    assert ext.pure["r"] == pytest.approx((-c / L, c / L), rel=1e-12)
    # v with r helping (u = 0): v + L r <= c and -v/2 + L r >= -c give 3 v / 2 <= 2 c: v <= 4 c / 3,
    # reached at L r = -c / 3 (by symmetry the same bound holds for -v)
    assert ext.box["v"] == pytest.approx((-4 * c / 3, 4 * c / 3), rel=1e-9)
    # u with r helping: rows -+sqrt(3)/2 u - v/2 + L r; at v = 0 both are at the limit
    # with L r = 0 -> u = 2c/sqrt(3); the wheel at alpha = 0 allows v + L r free: u cannot do better
    assert ext.box["u"] == pytest.approx((-2 * c / math.sqrt(3), 2 * c / math.sqrt(3)), rel=1e-9)


def test_car_turning_radius_is_the_ackermann_closed_form() -> None:
    # Inner front wheel at (L, t/2): tan(delta) = L kappa / (1 - kappa t/2), so
    # R_min = 1 / kappa = L / tan(max_steer) + t / 2 = 0.3 / tan 30 deg + 0.1.
    ts = twist_set(parse_robot(LIMITED, "<lim>"))
    left, right = turning_radius(ts)  # type: ignore[misc]
    expected = 0.3 / math.tan(math.radians(30)) + 0.1
    assert left == pytest.approx(expected, rel=1e-12) and right == pytest.approx(expected, rel=1e-12)
    ext = extent(ts)
    assert ext.pure["r"] == (0.0, 0.0)  # a car cannot turn on the spot
    assert ext.pure["u"] == pytest.approx((-1.0, 1.0), rel=1e-12)  # a w = 0.05 * 20


def test_swerve_speed_limit_is_a_disk() -> None:
    # a module drives at |contact velocity| / a: translating in any direction, every module at c = a w
    robot = parse_robot("""\
name: sw
wheels:
  - {name: fl, type: steered, a: 0.05, dx: 0.25, dy: 0.25, max_speed: 10}
  - {name: fr, type: steered, a: 0.05, dx: 0.25, dy: -0.25, max_speed: 10}
  - {name: rl, type: steered, a: 0.05, dx: -0.25, dy: 0.25, max_speed: 10}
  - {name: rr, type: steered, a: 0.05, dx: -0.25, dy: -0.25, max_speed: 10}
""", "<sw>")
    ts = twist_set(robot)
    uv = slice_polygon(ts, (0, 1))
    assert uv is not None
    assert np.hypot(uv[:, 0], uv[:, 1]) == pytest.approx(np.full(len(uv), 0.5), rel=1e-12)
    ext = extent(ts)
    assert ext.pure["r"][1] == pytest.approx(0.5 / math.hypot(0.25, 0.25), rel=1e-12)
    # box u: (u - r dy)^2 + (v + r dx)^2 <= c^2 for all four; r and v cannot help u (symmetry)
    assert ext.box["u"][1] == pytest.approx(0.5, rel=1e-6)


def test_box_by_linear_programming_equals_the_vertices_extremes() -> None:
    # two methods: scipy's LP (bounding_box method="lp") and vertex enumeration (polytope_vertices)
    robot = parse_robot("""\
name: odd
wheels:
  - {name: a, a: 0.05, theta: 10, dx: 0.3, dy: 0.1, phi: 30, max_speed: 8}
  - {name: b, a: 0.07, theta: 100, dx: -0.2, dy: 0.25, phi: -20, max_speed: 12}
  - {name: c, a: 0.05, theta: 220, dx: -0.1, dy: -0.3, phi: 10, max_speed: 9}
  - {name: d, a: 0.06, theta: 300, dx: 0.2, dy: -0.2, phi: 0, max_speed: 11}
""", "<odd>")
    ts = twist_set(robot)
    vertices = polytope_vertices(ts)
    assert vertices is not None
    box = bounding_box(ts, method="lp")
    for i, axis in enumerate("uvr"):
        assert box[axis][0] == pytest.approx(vertices[:, i].min(), rel=1e-7)
        assert box[axis][1] == pytest.approx(vertices[:, i].max(), rel=1e-7)


# ---- desaturation --------------------------------------------------------------------------


def test_desaturate_wpilib_published_cases() -> None:
    # wpilibsuite/allwpilib SwerveDriveKinematicsTest.testDesaturate (see docs/provenance.md):
    # speeds 5, 6, 4, 7 with attainable max 5.5 are all scaled by 5.5 / 7
    out, scale, limiting = desaturate(np.array([5.0, 6.0, 4.0, 7.0]), np.full(4, 5.5))
    factor = 5.5 / 7.0
    assert out == pytest.approx([5 * factor, 6 * factor, 4 * factor, 7 * factor], abs=1e-9)
    assert float(scale) == pytest.approx(factor) and limiting.tolist() == [False, False, False, True]
    # testDesaturateNegativeSpeed: 1, 1, -2, -2 with max 1 -> 0.5, 0.5, -1, -1
    out, scale, limiting = desaturate(np.array([1.0, 1.0, -2.0, -2.0]), np.ones(4))
    assert out.tolist() == [0.5, 0.5, -1.0, -1.0]
    assert limiting.tolist() == [False, False, True, True]


def test_desaturate_by_hand_with_different_limits_per_wheel() -> None:
    # ratios 12/10 = 1.2, 9/5 = 1.8, 3/inf = 0: the second wheel sets the scale 1/1.8
    out, scale, limiting = desaturate(np.array([[12.0, -9.0, 3.0], [1.0, 1.0, 1.0]]), np.array([10.0, 5.0, math.inf]))
    assert scale.tolist() == pytest.approx([1 / 1.8, 1.0])
    assert out[0].tolist() == pytest.approx([12 / 1.8, -5.0, 3 / 1.8])
    assert out[0, 1] == -5.0  # exactly at the limit
    assert out[1].tolist() == [1.0, 1.0, 1.0]
    assert limiting.tolist() == [[False, True, False], [False, False, False]]


def test_desaturated_twist_of_an_x_mecanum() -> None:
    # u = 1, v = 0.5, r = 0 with a = 0.05, l + d = 0.4: front_left (u - v)/a = 10, front_right
    # (u + v)/a = 30: w = 15 -> scale 1/2, twist (0.5, 0.25, 0)
    robot = x_mecanum(0.05, 0.2, 0.2, 15.0)
    out = desaturate_twist(Drive(robot), Limits.of(robot), np.array([1.0, 0.5, 0.0]))
    assert float(out.scale) == pytest.approx(0.5)
    assert out.twist.tolist() == pytest.approx([0.5, 0.25, 0.0])
    assert out.limiting.tolist() == [False, True, True, False]


finite = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.02, 0.2), l=st.floats(0.05, 0.5), d=st.floats(0.05, 0.5),
       w=st.lists(st.floats(1, 50), min_size=4, max_size=4), zeta=st.tuples(finite, finite, finite))
def test_desaturation_keeps_direction_and_limits(a: float, l: float, d: float, w: list[float],
                                                 zeta: tuple[float, float, float]) -> None:
    robot = parse_robot(f"""\
name: x
wheels:
  - {{name: fl, a: {a}, dx: {l},  dy: {d},  phi: -45, max_speed: {w[0]}}}
  - {{name: fr, a: {a}, dx: {l},  dy: {-d}, phi: 45,  max_speed: {w[1]}}}
  - {{name: rl, a: {a}, dx: {-l}, dy: {d},  phi: 45,  max_speed: {w[2]}}}
  - {{name: rr, a: {a}, dx: {-l}, dy: {-d}, phi: -45, max_speed: {w[3]}}}
""", "<x>")
    z = np.array(zeta)
    out = desaturate_twist(Drive(robot), Limits.of(robot), z)
    s = float(out.scale)
    assert 0 < s <= 1
    # same direction: the scaled twist is s times the asked one
    assert out.twist == pytest.approx(s * z, abs=1e-12)
    # no wheel beyond its limit; the busiest exactly at it when scaled
    ratio = np.abs(out.omega) / np.array(w)
    assert ratio.max() <= 1 + 1e-12
    if s < 1:
        assert ratio.max() == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(3, 6), data=st.data())
def test_every_vertex_puts_three_constraints_at_their_limits(n: int, data: st.DataObject) -> None:
    wheels = []
    for i in range(n):
        theta = data.draw(st.floats(0, 359), label="theta")
        dx, dy = data.draw(st.floats(-0.5, 0.5), label="dx"), data.draw(st.floats(-0.5, 0.5), label="dy")
        phi = data.draw(st.floats(-60, 60), label="phi")
        w = data.draw(st.floats(1, 30), label="w")
        wheels.append(f"  - {{name: w{i}, a: 0.05, theta: {theta}, dx: {dx}, dy: {dy}, phi: {phi}, max_speed: {w}}}")
    robot = parse_robot("name: r\nwheels:\n" + "\n".join(wheels) + "\n", "<r>")
    ts = twist_set(robot)
    vertices = polytope_vertices(ts)
    if vertices is None or ts.dimension < 3:
        return  # a degenerate draw (rank < 3 or an unbounded direction): the next test covers rank 2
    scale = np.abs(ts.A @ vertices.T)  # (p, m): |M_i zeta| / max_speed_i at each vertex
    assert scale.max() <= 1 + 1e-8  # every vertex is inside every constraint
    active = np.sum(scale >= 1 - 1e-8, axis=0)
    assert np.all(active >= 3), active


@settings(max_examples=25, deadline=None)
@given(a=st.floats(0.02, 0.3), d=st.floats(0.05, 0.5), wl=st.floats(1, 30), wr=st.floats(1, 30))
def test_every_vertex_of_a_differential_set_puts_two_constraints_at_their_limits(a: float, d: float, wl: float,
                                                                                wr: float) -> None:
    ts = twist_set(differential(a, d, wl, wr))
    vertices = polytope_vertices(ts)
    assert vertices is not None and len(vertices) == 4
    active = np.sum(np.abs(ts.A @ vertices.T) >= 1 - 1e-9, axis=0)
    assert np.all(active >= 2)


# ---- clipping and slewing ---------------------------------------------------------------------


def test_clip_speeds_wheel_by_wheel() -> None:
    clipped, changed = clip_speeds(np.array([[3.0, -7.0, 1.0]]), np.array([2.0, 5.0, math.inf]))
    assert clipped.tolist() == [[2.0, -5.0, 1.0]] and changed.tolist() == [[True, True, False]]


def test_slew_ramps_at_max_accel_and_matches_the_step_recurrence() -> None:
    # from rest, command 3 rad/s at 10 rad/s^2, dt 0.1: 1, 2, 3, 3, ... then -1: 2, 1, 0, -1, -1
    cmd = np.array([[3.0]] * 5 + [[-1.0]] * 5)
    out = slew(cmd, 0.1, np.array([10.0]))
    assert out[:, 0] == pytest.approx([1, 2, 3, 3, 3, 2, 1, 0, -1, -1], abs=1e-12)
    # a second method: the recurrence, step by step, on commands that change often
    rng = np.random.default_rng(3)
    cmd = np.repeat(rng.uniform(-5, 5, (40, 3)), rng.integers(1, 6, 40), axis=0)
    limit = np.array([4.0, 20.0, math.inf])
    fast = slew(cmd, 0.05, limit, start=np.array([1.0, -1.0, 0.0]))
    prev = np.array([1.0, -1.0, 0.0])
    for k in range(len(cmd)):
        prev = prev + np.clip(cmd[k] - prev, -limit * 0.05, limit * 0.05)
        assert fast[k] == pytest.approx(prev, abs=1e-12)
    assert fast[:, 2].tolist() == cmd[:, 2].tolist()  # no limit: the command itself


@st.composite
def slew_commands(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(commands (N, n), max_accel (n,), start (n,)) at dt 0.1, each wheel's command a chain of
    segments of mixed kinds: held steps, ramps slower and faster than d = max_accel dt (and at
    exactly d), white noise of amplitude below d/2 (steps under d: tracked) and above d, and
    jumps that turn back before the wheel has got there (a sign flip while lagging)."""
    n = draw(st.integers(1, 3))
    accel = np.array([draw(st.sampled_from([0.5, 3.0, 10.0, 25.0, math.inf])) for _ in range(n)])
    start = np.array([draw(st.sampled_from([0.0, 0.0, 7.5, -3.25])) for _ in range(n)])
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    columns = []
    for j in range(n):
        d = accel[j] * 0.1 if math.isfinite(accel[j]) else 1.0
        value, parts = float(start[j]), []
        for _ in range(draw(st.integers(1, 6))):
            kind = draw(st.sampled_from(["step", "ramp", "noise", "flip"]))
            length = draw(st.integers(1, 60))
            if kind == "step":
                value = draw(st.floats(-40, 40))
                part = np.full(length, value)
            elif kind == "ramp":
                slope = draw(st.sampled_from([0.3, 0.9, 1.0, 1.2, 4.0])) * d * draw(st.sampled_from([1.0, -1.0]))
                part = value + slope * np.arange(1, length + 1)
            elif kind == "noise":
                amplitude = draw(st.sampled_from([0.05, 0.45, 0.8, 3.0])) * d
                part = value + rng.uniform(-amplitude, amplitude, length)
            else:
                far = draw(st.floats(5, 30)) * d
                away = draw(st.integers(1, 4))  # fewer steps than the 5+ the wheel needs to get there
                part = np.concatenate([np.full(away, value + far), np.full(length, value - far)])
            parts.append(part)
            value = float(part[-1])
        columns.append(np.concatenate(parts))
    steps = max(len(c) for c in columns)
    cmd = np.stack([np.concatenate([c, np.full(steps - len(c), c[-1])]) for c in columns], axis=1)
    return cmd, accel, start


def test_slew_is_the_step_recurrence_on_mixed_commands() -> None:
    """Both evaluations of slew (per run, per lag episode) and the automatic choice, against a
    plain loop of slew_step (the second method), on random commands of mixed kinds.

    Tolerance: the loop rounds about once a step (prev +- d, or the gap that decides), each
    closed-form ramp value twice (steps * d, then base +); the recurrence is 1-Lipschitz in the
    previous speed and continuous where it switches (|gap| = d), so round-off does not grow
    and the two stay within the sum of their roundings, <= 4 N eps M (M = the largest |speed|);
    8 N eps M is asserted. Where the loop is on the command with a margin wider than that, the
    speed must be the command bit for bit.
    """
    eps = np.finfo(float).eps
    seen = {"tracks": 0, "lags": 0, "back": 0, "flips": 0}

    @settings(max_examples=150, deadline=None, derandomize=True, database=None)
    @given(slew_commands())
    def one(case: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        cmd, accel, start = case
        limit = accel * 0.1
        ref = np.empty_like(cmd)
        gaps = np.empty_like(cmd)
        prev = start.copy()
        for k in range(len(cmd)):
            gaps[k] = cmd[k] - prev
            prev = slew_step(prev, cmd[k], limit)
            ref[k] = prev
        tol = 8 * len(cmd) * eps * max(float(np.abs(cmd).max()), float(np.abs(start).max()), 1.0)
        sure = np.abs(gaps) <= limit - 2 * tol  # on the command, whatever the round-off
        for method in ("runs", "episodes", "auto"):
            out = slew(cmd, 0.1, accel, start=start, method=method)  # type: ignore[arg-type]
            assert out.shape == cmd.shape
            assert np.abs(out - ref).max() <= tol, (method, np.abs(out - ref).max(), tol)
            assert np.array_equal(out[sure], cmd[sure]), method
        lag = np.abs(gaps) > limit + 2 * tol
        seen["tracks"] += bool(sure.any())
        seen["lags"] += bool(lag.any())
        seen["back"] += bool((lag[:-1] & sure[1:]).any())  # a lag that ends on the command
        direction = np.sign(gaps) * lag
        seen["flips"] += bool((direction[:-1] * direction[1:] < 0).any())  # lagging, then lagging the other way

    one()
    # both paths of the episode evaluation are reached, often: on the command and ramping
    assert seen["tracks"] >= 110 and seen["lags"] >= 90, seen
    assert seen["back"] >= 70 and seen["flips"] >= 50, seen


def test_slew_episodes_longer_than_a_window_end_at_every_step() -> None:
    # wheel c ramps from rest to about (200 + c) d (d = 0.1) under noise smaller than d/2: its
    # lag episode ends at step ~200 + c, so ends fall on every step across the first windows'
    # edges (256, 256 + 512) and beyond; then it tracks the noisy command exactly
    rng = np.random.default_rng(5)
    wheels, steps = 1100, 1400
    target = (200 + np.arange(wheels) + 0.5) * 0.1 * np.where(np.arange(wheels) % 2, 1.0, -1.0)
    cmd = target + rng.uniform(-0.04, 0.04, (steps, wheels))
    accel = np.full(wheels, 1.0)
    out = slew(cmd, 0.1, accel, method="episodes")
    prev, limit, ref = np.zeros(wheels), accel * 0.1, np.empty_like(cmd)
    for k in range(steps):
        prev = slew_step(prev, cmd[k], limit)
        ref[k] = prev
    tol = 8 * steps * np.finfo(float).eps * float(np.abs(cmd).max())
    assert np.abs(out - ref).max() <= tol
    ends = np.argmax(ref == cmd, axis=0)  # the first step on the command
    assert set(range(255, 260)) | set(range(766, 771)) <= set(ends.tolist())
    after = np.arange(steps)[:, None] > ends  # (at the end itself round-off may decide either way)
    assert np.array_equal(out[after], cmd[after])


def test_slew_step_is_one_step_of_slew() -> None:
    # d = 0.5: within reach -> the command exactly; beyond -> previous +- d
    out = slew_step(np.array([1.0, 1.0, 1.0, 1.0]), np.array([1.3, 0.5, 4.0, -2.0]), np.array([0.5, 0.5, 0.5, 0.5]))
    assert out.tolist() == [1.3, 0.5, 1.5, 0.5]


# ---- command line ---------------------------------------------------------------------------


@pytest.fixture()
def limited_x(tmp_path):  # type: ignore[no-untyped-def]
    path = tmp_path / "x.yaml"
    path.write_text("""\
name: x
wheels:
  - {name: fl, a: 0.05, dx: 0.2,  dy: 0.2,  phi: -45, max_speed: 15}
  - {name: fr, a: 0.05, dx: 0.2,  dy: -0.2, phi: 45,  max_speed: 15}
  - {name: rl, a: 0.05, dx: -0.2, dy: 0.2,  phi: 45,  max_speed: 15}
  - {name: rr, a: 0.05, dx: -0.2, dy: -0.2, phi: -45, max_speed: 15}
""")
    return path


def test_cli_inverse_desaturates_and_strict_refuses(limited_x) -> None:  # type: ignore[no-untyped-def]
    result = wheelsim("inverse", str(limited_x), "--twist", "1,0.5,0", "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["scale"] == pytest.approx(0.5) and doc["limited_by"] == ["fr", "rl"]
    assert doc["twist"] == pytest.approx([0.5, 0.25, 0.0]) and doc["asked"] == [1.0, 0.5, 0.0]
    assert max(abs(x) for x in doc["omega"]) == pytest.approx(15.0)
    within = json.loads(wheelsim("inverse", str(limited_x), "--twist", "0.1,0,0", "--json").stdout)
    assert within["scale"] == 1.0 and within["limited_by"] == []
    refused = wheelsim("inverse", str(limited_x), "--twist", "1,0.5,0", "--strict")
    assert refused.returncode == 1 and "max_speed 15" in refused.stderr and "Traceback" not in refused.stderr


def test_cli_info_limits_json_and_png(limited_x, tmp_path) -> None:  # type: ignore[no-untyped-def]
    result = wheelsim("info", str(limited_x), "--json")
    doc = json.loads(result.stdout)
    c = 0.05 * 15
    assert doc["limits"]["u"] == pytest.approx([-c, c]) and doc["limits"]["v"] == pytest.approx([-c, c])
    assert doc["limits"]["r"] == pytest.approx([-c / 0.4, c / 0.4])
    assert doc["box"]["r"] == pytest.approx([-c / 0.4, c / 0.4])
    text = wheelsim("info", str(limited_x)).stdout
    assert "achievable twists" in text and "0.75 m/s forward" in text
    png = tmp_path / "layout.png"
    result = wheelsim("info", str(limited_x), "--png", str(png))
    assert result.returncode == 0, result.stderr
    from PIL import Image

    with Image.open(tmp_path / "layout-limits.png") as im:
        assert im.size == (1100, 560)
        pixels = np.asarray(im.convert("RGB"), dtype=float)
    assert pixels.std() > 10  # something is drawn


def test_vertex_enumeration_and_convex_hull_agree() -> None:
    # two exact methods: numpy enumeration of constraint triples (<= 16 rows) and Qhull by polarity
    from wheelsim.kinematics.limits import _vertices, _vertices_by_hull

    rng = np.random.default_rng(11)
    rows = rng.normal(size=(14, 3))
    a, b = _vertices(rows), _vertices_by_hull(rows)
    assert a is not None and len(a) == len(b) >= 4
    for v in a:
        assert np.min(np.linalg.norm(b - v, axis=1)) < 1e-9


def test_one_limited_wheel_of_four_bounds_no_component_of_the_box() -> None:
    """A mecanum with max_speed on one wheel only: the set is the slab |M_fl zeta| <= 10, and
    M_fl = (1/a)(1, tan(-45 deg), dx tan - dy) = 20 (1, -1, -0.4) has a nonzero entry in every
    component, so each of u, v, r is unbounded both ways (move along it, and cancel in the
    others). HiGHS's presolve had called half of these linear programs infeasible: u [0, inf]."""
    robot = parse_robot("name: m\nwheels:\n"
                        "  - {name: fl, a: 0.05, dx: 0.2, dy: 0.2, phi: -45, max_speed: 10}\n"
                        "  - {name: fr, a: 0.05, dx: 0.2, dy: -0.2, phi: 45}\n"
                        "  - {name: rl, a: 0.05, dx: -0.2, dy: 0.2, phi: 45}\n"
                        "  - {name: rr, a: 0.05, dx: -0.2, dy: -0.2, phi: -45}\n")
    ts = twist_set(robot)
    assert np.allclose(ts.A, [[2.0, -2.0, -0.8]])  # M_fl / max_speed
    for method in ("auto", "lp"):
        assert bounding_box(ts, method) == {axis: (-math.inf, math.inf) for axis in ("u", "v", "r")}, method
