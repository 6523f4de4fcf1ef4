"""`wheelsim import ROBOT.urdf`: URDFs of real robots -> robot files with the hand-written robot's M.

tests/urdf/ holds the URDFs, each with a comment giving the source of its numbers, and the
robot files written by hand from the same published numbers (robots/mecanum_x.yaml for the
youBot-sized mecanum base).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import wheelsim
from tests.cli_helpers import run_main
from wheelsim.bridges.ros2 import export_ros2
from wheelsim.bridges.urdf import read_urdf, robot_yaml

URDF = Path(__file__).parent / "urdf"
ROBOTS = Path(__file__).parent.parent / "robots"
MECANUM = ["--type", "roller", "--phi", "-45,45,45,-45", "--wheels", "front_left,front_right,rear_left,rear_right"]


def imported(tmp_path: Path, capsys: pytest.CaptureFixture[str], urdf: str, *extra: str) -> tuple[wheelsim.Robot, str]:
    out = tmp_path / (Path(urdf).stem + ".yaml")
    code, stdout, err = run_main(["import", str(URDF / urdf), "--out", str(out), *extra], capsys)
    assert code == 0, err
    assert stdout == f"wrote: {out}\n"
    return wheelsim.load_robot(out), out.read_text()


@pytest.mark.parametrize("urdf,hand,extra", [
    ("turtlebot3_burger.urdf", URDF / "turtlebot3_burger.yaml", []),
    ("husky.urdf", URDF / "husky.yaml", []),
    ("youbot_base.urdf", ROBOTS / "mecanum_x.yaml", MECANUM),
])
def test_round_trip_gives_the_hand_written_robots_matrices(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           urdf: str, hand: Path, extra: list[str]) -> None:
    robot, _ = imported(tmp_path, capsys, urdf, *extra)
    expected = wheelsim.load_robot(hand)
    got, want = wheelsim.Kinematics.of(robot), wheelsim.Kinematics.of(expected)
    assert got.M.shape == want.M.shape
    np.testing.assert_allclose(got.M, want.M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.S, want.S, rtol=0, atol=1e-12)
    assert [w.type for w in robot.wheels] == [w.type for w in expected.wheels]


def test_every_wheel_says_where_its_numbers_came_from(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _, text = imported(tmp_path, capsys, "youbot_base.urdf", *MECANUM)
    blocks = text.split("\n  - {")
    assert "centre (-0.235, 0.15, 0) m in base_link via rear_axle_joint (fixed)" in text
    assert "a = 0.0475 m: wheel_fl collision sphere radius" in text
    assert "a = 0.0475 m: wheel_fr visual cylinder radius (the link has no collision cylinder)" in text
    assert "phi = -45 deg: from the command line" in text
    assert len(blocks) == 5 and all("# axis (" in b for b in blocks[:4])  # each wheel's comments precede it
    _, burger = imported(tmp_path, capsys, "turtlebot3_burger.urdf")
    assert "a = 0.033 m: wheel_left_link collision cylinder radius" in burger
    assert "type fixed: the default" in burger
    assert "body: {length: 0.14, width: 0.14, dx: -0.032, dy: 0}" in burger


def test_burger_exports_the_published_diff_drive_parameters(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """URDF -> robot file -> ros2 parameters: ROBOTIS' turtlebot3_bringup/param/burger.yaml (da785b7) has
    wheels.separation 0.160 and wheels.radius 0.033."""
    robot, _ = imported(tmp_path, capsys, "turtlebot3_burger.urdf")
    export = export_ros2(robot)
    assert export.controller == "diff_drive_controller"
    assert export.value("wheel_separation") == pytest.approx(0.160, abs=1e-15)
    assert export.value("wheel_radius") == 0.033
    assert export.value("left_wheel_names") == ["wheel_left_joint"]


def test_axes_and_mounting_through_turned_frames() -> None:
    """A wheel whose joint axis points right (-y) drives backwards for a positive speed: theta = 180."""
    text = (URDF / "husky.urdf").read_text().replace('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>', 1)
    robot = read_urdf(text, "husky-flipped")
    assert robot.wheels[0].theta in (180.0, -180.0) and robot.wheels[1].theta == 0.0
    bot = wheelsim.parse_robot(robot_yaml(robot, "husky-flipped"))
    kin = wheelsim.Kinematics.of(bot)
    assert kin.M[0, 0] == pytest.approx(-1 / 0.1651)  # forward motion spins it backwards


def _refused(capsys: pytest.CaptureFixture[str], args: list[str], *words: str) -> None:
    code, out, err = run_main(args, capsys)
    assert code == 1 and out == "" and "Traceback" not in err, err
    assert err.count("\n") == 1 and err.startswith("wheelsim: error: "), err
    for word in words:
        assert word in err, err


def test_bad_urdfs_and_options_are_refused_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    burger = str(URDF / "turtlebot3_burger.urdf")
    _refused(capsys, ["import", burger, "--base", "chassis"], "no link named 'chassis'", "--base")
    _refused(capsys, ["import", burger, "--base", "wheel_left_link"], "no continuous wheel joint")
    _refused(capsys, ["import", burger, "--type", "roller"], "--phi")
    _refused(capsys, ["import", burger, "--type", "roller", "--phi", "45", "--wheels", "nope"], "no wheel named 'nope'")
    _refused(capsys, ["import", burger, "--phi", "45"], "--type roller")
    _refused(capsys, ["import", str(tmp_path / "missing.urdf")], "missing.urdf", "URDF not found")
    cases = {
        "not_xml.urdf": ("this is not xml", "not a URDF"),
        "entity.urdf": ('<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="r"/>', "entities"),
        "mesh_wheel.urdf": ((URDF / "turtlebot3_burger.urdf").read_text().replace(
            '<geometry><cylinder length="0.018" radius="0.033"/></geometry>',
            '<geometry><mesh filename="tire.stl"/></geometry>', 1), "no cylinder or sphere"),
        "tilted.urdf": ((URDF / "husky.urdf").read_text().replace('rpy="1.570795 0 0"', 'rpy="0 0 0"', 1),
                        "not along its joint's axis"),
    }
    for name, (text, words) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        _refused(capsys, ["import", str(path), "--out", str(tmp_path / "out.yaml")], str(path), words)
        assert not (tmp_path / "out.yaml").exists()


def test_a_castor_swivel_is_not_a_wheel() -> None:
    swivel = """<robot name="r"><link name="base_link"/>
      <joint name="l" type="continuous"><parent link="base_link"/><child link="lw"/><origin xyz="0 0.2 0"/>
        <axis xyz="0 1 0"/></joint><link name="lw"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="r" type="continuous"><parent link="base_link"/><child link="rw"/><origin xyz="0 -0.2 0"/>
        <axis xyz="0 1 0"/></joint><link name="rw"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="swivel" type="continuous"><parent link="base_link"/><child link="fork"/><origin xyz="-0.3 0 0"/>
        <axis xyz="0 0 1"/></joint><link name="fork"/>
      <joint name="steer" type="revolute"><parent link="base_link"/><child link="knuckle"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="knuckle"/></robot>"""
    robot = read_urdf(swivel, "swivel.urdf")
    assert [w.name for w in robot.wheels] == ["l", "r"]
    assert [n for n in robot.warnings if "'swivel'" in n and "not a wheel" in n]  # the CLI prints warnings
    assert any("'steer' (revolute) is not followed" in n for n in robot.notes)
    assert "# warning: joint 'swivel'" in robot_yaml(robot, "swivel.urdf")


def test_without_the_parser_it_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "urdf_parser_py", None)  # import fails as if not installed
    _refused(capsys, ["import", str(URDF / "husky.urdf")], "pip install 'wheelsim[urdf]'")


def test_stdout_is_the_robot_file(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_main(["import", str(URDF / "husky.urdf")], capsys)
    assert code == 0, err
    doc = yaml.safe_load(out)
    assert doc["name"] == "husky" and len(doc["wheels"]) == 4
    assert doc["body"] == {"length": 0.9874, "width": 0.5709, "dx": 0, "dy": 0}


def test_turned_wheels_of_a_kiwi_drive(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """robots/omni3.yaml's kiwi drive (omni wheels 120 degrees apart on a 0.2 m circle, a = 0.05 m) as a
    URDF: each joint turned by yaw alpha at L (cos alpha, sin alpha), its axis pointing to the centre,
    so the wheel drives anticlockwise (theta = alpha + 90 deg)."""
    joints = []
    for name, alpha in (("front_left", 60.0), ("rear", 180.0), ("front_right", 300.0)):
        rad = np.radians(alpha)
        joints.append(f'<joint name="{name}" type="continuous"><parent link="base_link"/><child link="{name}_w"/>'
                      f'<origin xyz="{float(0.2 * np.cos(rad))!r} {float(0.2 * np.sin(rad))!r} 0" rpy="0 0 {float(rad)!r}"/>'
                      f'<axis xyz="-1 0 0"/></joint><link name="{name}_w"><collision><origin rpy="0 1.5707963267948966 0"/>'
                      '<geometry><cylinder radius="0.05" length="0.02"/></geometry></collision></link>')
    path = tmp_path / "kiwi.urdf"
    path.write_text('<robot name="kiwi"><link name="base_link"/>' + "".join(joints) + "</robot>")
    code, out, err = run_main(["import", str(path), "--type", "roller", "--phi", "0"], capsys)
    assert code == 0, err
    robot = wheelsim.parse_robot(out)
    assert [w.theta for w in robot.wheels] == [150.0, -90.0, 30.0]  # alpha + 90, wrapped to (-180, 180]
    np.testing.assert_allclose(wheelsim.Kinematics.of(robot).M, wheelsim.Kinematics.of(
        wheelsim.load_robot(ROBOTS / "omni3.yaml")).M, rtol=0, atol=1e-12)


def test_chains_of_fixed_joints_compose_in_order() -> None:
    """base -> A (fixed: 1 m ahead, turned 90 deg) -> B (fixed: 0.5 m along A's y) -> wheel at B's origin,
    axis B's y. By hand: B is at (1, 0) + Rz(90) (0, 0.5) = (0.5, 0); the axis is Rz(90) (0, 1, 0) = (-1, 0, 0),
    so the wheel drives along k x z = (0, 1, 0): theta = 90 deg."""
    text = """<robot name="chain"><link name="base"/><link name="A"/><link name="B"/>
      <joint name="ja" type="fixed"><parent link="base"/><child link="A"/><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
      <joint name="jb" type="fixed"><parent link="A"/><child link="B"/><origin xyz="0 0.5 0"/></joint>
      <joint name="w" type="continuous"><parent link="B"/><child link="wl"/><axis xyz="0 1 0"/></joint>
      <link name="wl"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="w2" type="continuous"><parent link="base"/><child link="wl2"/><origin xyz="0 0.3 0"/>
        <axis xyz="0 1 0"/></joint>
      <link name="wl2"><collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>"""
    wheel, other = read_urdf(text, "chain.urdf", base="base").wheels
    assert (wheel.dx, wheel.dy, wheel.theta) == (0.5, 0.0, 90.0)
    assert (other.dx, other.dy, other.theta) == (0.0, 0.3, 0.0)
    # From B (up the chain): the first wheel sits at B's origin driving along B's x; the second, at
    # (0, 0.3) of base, is Rz(-90) ((0, 0.3) - (0.5, 0)) = (0.3, 0.5) in B, its axis Rz(-90) (0, 1) = (1, 0):
    # it drives along (1, 0, 0) x z = (0, -1, 0), theta = -90 deg.
    again, other = read_urdf(text, "chain.urdf", base="B").wheels
    assert (again.dx, again.dy, again.theta) == (0.0, 0.0, 0.0)
    assert (other.dx, other.dy, other.theta) == (0.3, 0.5, -90.0)


def test_rpy_is_urdfs_fixed_axis_roll_pitch_yaw() -> None:
    """URDF's rpy is R = Rz(yaw) Ry(pitch) Rx(roll): scipy's extrinsic 'xyz' Euler angles."""
    from scipy.spatial.transform import Rotation

    from wheelsim.bridges.urdf import _origin

    class Pose:
        xyz = [0.1, -0.2, 0.3]
        rpy = [0.3, -0.7, 1.9]

    T = _origin(Pose())
    np.testing.assert_allclose(T[:3, :3], Rotation.from_euler("xyz", Pose.rpy).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], Pose.xyz)


def test_a_base_below_the_wheels_link_finds_them_upwards(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The Husky's wheels hang from base_link; base_footprint (its fixed child) sees the same wheels."""
    robot, _ = imported(tmp_path, capsys, "husky.urdf", "--base", "base_footprint")
    np.testing.assert_allclose(wheelsim.Kinematics.of(robot).M,
                               wheelsim.Kinematics.of(wheelsim.load_robot(URDF / "husky.yaml")).M, atol=1e-12)


def _two_wheels(left: str, right: str, link: str = "lw") -> str:
    return f"""<robot name="r"><link name="base_link"/>
      <joint name="{left}" type="continuous"><parent link="base_link"/><child link="{link}"/><origin xyz="0 0.2 0"/>
        <axis xyz="0 1 0"/></joint><link name="{link}"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <joint name="{right}" type="continuous"><parent link="base_link"/><child link="rw"/><origin xyz="0 -0.2 0"/>
        <axis xyz="0 1 0"/></joint><link name="rw"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      </robot>"""


def test_joints_that_become_one_wheel_name_are_the_urdfs_fault(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """'a b' and 'a_b' both become wheel a_b: the error names the URDF and both joints, not an
    output file that was never written."""
    path = tmp_path / "twins.urdf"
    path.write_text(_two_wheels("a b", "a_b"))
    out = tmp_path / "out.yaml"
    line = _line_of(path.read_text(), '<joint name="a_b"')
    _refused(capsys, ["import", str(path), "--out", str(out)], f"{path}:{line}: joint 'a_b'", "joints 'a b' and 'a_b'")
    assert not out.exists()
    code, _, err = run_main(["import", str(path), "--out", str(out)], capsys)
    assert "out.yaml" not in err, err


def test_names_with_line_breaks_stay_inside_their_comments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A link named with &#10; (a newline) and YAML's other line breaks must not end a comment."""
    path = tmp_path / "odd.urdf"
    path.write_text(_two_wheels("l", "r", link="lw&#10;name: evil&#133;x&#8232;y&#13;z"))
    out = tmp_path / "odd.yaml"
    code, _, err = run_main(["import", str(path), "--out", str(out)], capsys)
    assert code == 0, err
    robot = wheelsim.load_robot(out)
    assert robot.name == "r" and [w.name for w in robot.wheels] == ["l", "r"]
    text = out.read_text()
    assert "lw\\nname: evil\\x85x\\u2028y\\rz" in text
    assert not any(line.startswith("name: evil") for line in text.splitlines())


BURGER = (URDF / "turtlebot3_burger.urdf").read_text()
_COMMENT = re.compile(r"<!--.*?-->", re.S)
LEFT_PARENT = '<parent link="base_link"/>\n    <child link="wheel_left_link"/>'
LEFT_AXIS = '<axis xyz="0 0 1"/>'  # the first axis in the file is wheel_left_joint's


def _line_of(text: str, needle: str) -> int:
    """The 1-based line of ``needle``'s first occurrence in ``text``."""
    return text[:text.index(needle)].count("\n") + 1


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("name,text,joint,words", [
    ("cycle.urdf", BURGER.replace("</robot>", '<joint name="loop" type="fixed"><parent link="wheel_left_link"/>'
                                  '<child link="base_footprint"/></joint></robot>'),
     "loop", ["'base_joint', 'wheel_left_joint', 'loop' form a loop"]),
    ("twoparents.urdf", BURGER.replace("</robot>", '<joint name="twoparents" type="fixed"><parent link="base_scan"/>'
                                       '<child link="wheel_left_link"/></joint></robot>'),
     "twoparents", ["link 'wheel_left_link' already hangs from joint 'wheel_left_joint'", "one parent"]),
    ("chain.urdf", BURGER.replace(LEFT_PARENT, LEFT_PARENT.replace("base_link", "wheel_right_link")),
     "wheel_left_joint", ["hangs from link 'wheel_right_link'", "turns with wheel joint 'wheel_right_joint'"]),
    ("samejoint.urdf", BURGER.replace('<joint name="wheel_right_joint"', '<joint name="wheel_left_joint"'),
     "wheel_left_joint", ["two joints have the same name 'wheel_left_joint'"]),
    ("samelink.urdf", BURGER.replace('<link name="base_scan">', '<link name="base_link">').replace(
        '<child link="base_scan"/>', '<child link="base_link"/>'), None, ["two links have the same name 'base_link'"]),
])
def test_invalid_trees_are_refused_naming_the_joint_and_its_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                 name: str, text: str, joint: str | None,
                                                                 words: list[str]) -> None:
    """A loop, a link with two parents, a wheel on another wheel's link, two joints (links) of one
    name: each refused at the joint that makes it so (the last one in the file), with its line."""
    path = _write(tmp_path, name, text)
    out = tmp_path / "new" / "out.yaml"
    tag, name = ("link", "base_link") if joint is None else ("joint", joint)
    last = text.rindex(f'<{tag} name="{name}"')  # the joint (link) that makes the tree invalid is the later one
    where = f"{path}:{text[:last].count(chr(10)) + 1}: {tag} '{name}'"
    _refused(capsys, ["import", str(path), "--out", str(out)], where, *words)
    assert not out.parent.exists()  # nothing written, not even the folder


def _warnings(err: str) -> list[str]:
    lines = err.splitlines()
    assert all(line.startswith("wheelsim: warning: ") for line in lines), err
    return lines


def test_a_tilted_wheel_is_warned_about_and_counted(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The left axis tilted 45 degrees: not a wheel, said on stderr (one line) and in the file, and that
    1 of the 2 continuous joints became a wheel. The right wheel keeps the URDF's numbers."""
    path = URDF / "turtlebot3_burger_tilted.urdf"  # the README's example
    fixture = path.read_text()
    assert _COMMENT.sub("", fixture) == _COMMENT.sub("", BURGER.replace(LEFT_AXIS, '<axis xyz="0 0.7 0.7"/>', 1))
    out = tmp_path / "tilt.yaml"
    code, stdout, err = run_main(["import", str(path), "--out", str(out)], capsys)
    assert code == 0 and stdout == f"wrote: {out}\n", err
    tilt, count = _warnings(err)
    assert f"{path}: joint 'wheel_left_joint' turns about an axis 45 deg from horizontal" in tilt
    assert count == f"wheelsim: warning: {path}: 1 of the URDF's 2 continuous joints became wheels " \
                    "(the others: see the warnings above)"
    assert "# warning: joint 'wheel_left_joint' turns about an axis 45 deg" in out.read_text()
    (wheel,) = wheelsim.load_robot(out).wheels
    assert (wheel.name, wheel.a, wheel.dx, wheel.dy) == ("wheel_right_joint", 0.033, 0.0, -0.08)


def test_wheels_below_steering_and_castor_joints_are_warned_about(capsys: pytest.CaptureFixture[str],
                                                                   tmp_path: Path) -> None:
    """A car-like URDF: two rear wheels on the base, a front wheel below a revolute steering joint, and a
    castor wheel below its vertical swivel. Two wheels; three warnings and the count on stderr."""
    wheel = ('<joint name="{j}" type="continuous"><parent link="{p}"/><child link="{j}_l"/><origin xyz="{x} {y} 0"/>'
             '<axis xyz="0 1 0"/></joint><link name="{j}_l"><collision><geometry><sphere radius="0.1"/></geometry>'
             '</collision></link>')
    text = ('<robot name="car"><link name="base_link"/><link name="knuckle"/><link name="fork"/>'
            + wheel.format(j="rl", p="base_link", x=0, y=0.3) + wheel.format(j="rr", p="base_link", x=0, y=-0.3)
            + '<joint name="steer" type="revolute"><parent link="base_link"/><child link="knuckle"/><origin xyz="1 0 0"/>'
              '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            + wheel.format(j="front", p="knuckle", x=0, y=0)
            + '<joint name="swivel" type="continuous"><parent link="base_link"/><child link="fork"/>'
              '<origin xyz="-0.5 0 0"/><axis xyz="0 0 1"/></joint>'
            + wheel.format(j="castor", p="fork", x=-0.05, y=0) + "</robot>")
    path = _write(tmp_path, "car.urdf", text)
    code, stdout, err = run_main(["import", str(path)], capsys)
    assert code == 0, err
    assert [(w.name, w.dx, w.dy) for w in wheelsim.parse_robot(stdout).wheels] == [("rl", 0.0, 0.3), ("rr", 0.0, -0.3)]
    lines = _warnings(err)
    assert len(lines) == 4, err
    assert "joint 'front' (continuous) hangs below joint 'steer' (revolute)" in lines[0]
    assert "joint 'swivel' turns about an axis 90 deg from horizontal" in lines[1]
    assert "joint 'castor' (continuous) hangs below joint 'swivel' (continuous, not a wheel)" in lines[2]
    assert "2 of the URDF's 5 continuous joints became wheels" in lines[3]


def test_a_mimic_wheel_is_imported_as_its_own_wheel_with_a_warning(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    text = BURGER.replace(LEFT_AXIS, LEFT_AXIS + '<mimic joint="wheel_right_joint" multiplier="-1"/>', 1)
    code, stdout, err = run_main(["import", str(_write(tmp_path, "mimic.urdf", text))], capsys)
    assert code == 0, err
    (line,) = _warnings(err)
    assert "joint 'wheel_left_joint' mimics joint 'wheel_right_joint' (multiplier -1, offset 0 rad)" in line
    assert "a robot file cannot tie one wheel's speed to another's" in line
    robot = wheelsim.parse_robot(stdout)
    assert [(w.name, w.a, w.dy) for w in robot.wheels] == [("wheel_left_joint", 0.033, 0.08),
                                                           ("wheel_right_joint", 0.033, -0.08)]
    assert "# warning: joint 'wheel_left_joint' mimics" in stdout


WHEEL_ORIGIN = '<origin xyz="0.0 0.08 0.023" rpy="-1.57 0 0"/>'


@pytest.mark.parametrize("old,new,where,words", [
    ('radius="0.033"', 'radius="nan"', "link 'wheel_left_link'", "collision cylinder radius (nan) is not finite"),
    (WHEEL_ORIGIN, WHEEL_ORIGIN.replace("-1.57 0 0", "-1.57 0 nan"), "joint 'wheel_left_joint'",
     "origin rpy (-1.57, 0, nan) is not finite"),
    (WHEEL_ORIGIN, WHEEL_ORIGIN.replace("0.0 0.08", "0.0 1e400"), "joint 'wheel_left_joint'",
     "origin xyz (0, inf, 0.023) is not finite"),
    (LEFT_AXIS, '<axis xyz="0 -inf 1"/>', "joint 'wheel_left_joint'", "axis xyz (0, -inf, 1) is not finite"),
    ('<box size="0.140 0.140 0.143"/>', '<box size="0.140 inf 0.143"/>', "link 'base_link'",
     "collision box size (0.14, inf, 0.143) is not finite"),
])
def test_numbers_that_are_not_finite_are_refused_with_no_warning(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                 old: str, new: str, where: str, words: str) -> None:
    import warnings

    text = BURGER.replace(old, new, 1)
    path = _write(tmp_path, "nan.urdf", text)
    tag = where.split()[0]
    line = text[:text.index(f'<{tag} name="{where.split(chr(39))[1]}"')].count("\n") + 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning from numpy would be raised, and fail the test
        _refused(capsys, ["import", str(path)], f"{path}:{line}: {where}: {words}")


def test_an_origin_beyond_floating_point_warns_nothing_in_a_fresh_process(tmp_path: Path) -> None:
    """`python -W error`: xyz 1e400 refused in one line, no RuntimeWarning (it leaked from the matmul); two
    finite origins of 1e308 in a row overflow when composed: refused, no warning either."""
    import subprocess

    inf = _write(tmp_path, "inf.urdf", BURGER.replace(WHEEL_ORIGIN, WHEEL_ORIGIN.replace("0.0 0.08", "0.0 1e400"), 1))
    far = _write(tmp_path, "far.urdf", BURGER.replace('<origin xyz="0.0 0.0 0.010" rpy="0 0 0"/>',
                                                      '<origin xyz="0 -1e308 0" rpy="0 0 0"/>').replace(
        WHEEL_ORIGIN, WHEEL_ORIGIN.replace("0.0 0.08", "0.0 -1e308"), 1))
    for path, words in ((inf, "origin xyz (0, inf, 0.023) is not finite"), (far, "overflow floating point")):
        run = subprocess.run([sys.executable, "-W", "error", "-m", "wheelsim", "import", str(path), "--base",
                              "base_footprint"], capture_output=True, text=True)
        assert run.returncode == 1 and run.stdout == "", run.stderr
        assert run.stderr.count("\n") == 1 and run.stderr.startswith(f"wheelsim: error: {path}"), run.stderr
        assert words in run.stderr, run.stderr


@pytest.mark.parametrize("old,new,found", [
    ('radius="0.033"', 'radius="${r}"', "'${'"),
    ("<robot name=\"turtlebot3_burger\">", '<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro">',
     "'xmlns:xacro'"),
    ("</robot>", '<xacro:include filename="wheel.xacro"/></robot>', "'<xacro:'"),
    ('radius="0.033"', 'radius="$(arg r)"', "'$('"),
])
def test_xacro_input_says_to_run_xacro_first(tmp_path: Path, capsys: pytest.CaptureFixture[str], old: str, new: str,
                                             found: str) -> None:
    text = BURGER.replace(old, new, 1)
    path = _write(tmp_path, "robot.urdf.xacro", text)
    _refused(capsys, ["import", str(path)], f"{path}:{_line_of(text, new)}: this is xacro, not plain URDF (it has {found})",
             "run xacro first")


def test_xacro_syntax_inside_a_comment_is_plain_urdf(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "c.urdf", BURGER.replace("<robot ", "<!-- made from ${name}.xacro by <xacro:macro> -->\n<robot "))
    code, stdout, err = run_main(["import", str(path)], capsys)
    assert code == 0 and err == "", err
    assert len(wheelsim.parse_robot(stdout).wheels) == 2


def test_a_wheel_named_twice_in_wheels_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    burger = str(URDF / "turtlebot3_burger.urdf")
    _refused(capsys, ["import", burger, "--type", "roller", "--phi", "45", "--wheels", "wheel_left_joint,wheel_left_joint"],
             "--wheels: 'wheel_left_joint' is named twice")
    _refused(capsys, ["import", burger, "--type", "roller", "--phi", "45", "--wheels", "wheel_left_joint,"],
             "--wheels: name 2 is empty")


def test_out_as_a_folder_is_named_after_the_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--out DIR/ (created) or an existing folder: DIR/<the URDF's robot name>.yaml, as run --out DIR names its files."""
    folder = tmp_path / "new"
    for given in (f"{folder}/", str(folder)):
        code, stdout, err = run_main(["import", str(URDF / "husky.urdf"), "--out", given], capsys)
        assert code == 0, err
        assert stdout.startswith(f"wrote: {os.path.join(given, 'husky.yaml')}")
        assert os.listdir(folder) == ["husky.yaml"]
    assert len(wheelsim.load_robot(folder / "husky.yaml").wheels) == 4


def test_the_api_raises_urdf_errors_in_its_own_words() -> None:
    """read_urdf names its parameters (base, roller), not the command line's flags, and the joint at fault."""
    from wheelsim.errors import UrdfError

    with pytest.raises(UrdfError) as err:
        read_urdf(BURGER, "b.urdf", base="chassis")
    assert err.value.field == "base" and "--" not in str(err.value)
    with pytest.raises(UrdfError) as err:
        read_urdf(BURGER, "b.urdf", roller={"nope": 45.0})
    assert err.value.field == "roller" and err.value.message == "no wheel named 'nope'"
    chain = BURGER.replace(LEFT_PARENT, LEFT_PARENT.replace("base_link", "wheel_right_link"))
    with pytest.raises(UrdfError) as err:
        read_urdf(chain, "chain.urdf")
    assert (err.value.source, err.value.field, err.value.line) == ("chain.urdf", "joint 'wheel_left_joint'",
                                                                  _line_of(chain, '<joint name="wheel_left_joint"'))
    tilted = read_urdf(BURGER.replace(LEFT_AXIS, '<axis xyz="0 0.7 0.7"/>', 1), "t.urdf")
    assert [w.joint for w in tilted.wheels] == ["wheel_right_joint"] and len(tilted.warnings) == 2
