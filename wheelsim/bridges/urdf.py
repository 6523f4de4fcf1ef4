"""A URDF -> a wheelsim robot file, through urdf_parser_py (the optional extra ``wheelsim[urdf]``).

The wheels are the ``continuous`` joints hanging from the rigid body of the base link (the
links joined to it by ``fixed`` joints, in either direction). Each wheel's centre and axis
are carried into the base frame through that chain of fixed joints (URDF origins: xyz, then
rpy as R = Rz(yaw) Ry(pitch) Rx(roll)); its radius is the child link's cylinder or sphere
collision geometry (a visual one if it has no collision geometry, said in its comment).

wheelsim's convention: a positive wheel speed drives the wheel's x_c axis forward. A wheel
spinning at omega about its joint axis k rolls its centre at omega a (k x z), so its drive
direction is k x z and theta = atan2(-k_x, k_y) in the base frame; a standard left wheel
(k = +y) drives forward, theta = 0. Every number's origin is written beside it as a comment.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import UrdfError
from ..model.robot import NAME_PATTERN

MAX_URDF_BYTES = 16 * 1024 * 1024
AXIS_TILT = 0.05
"""A continuous joint whose axis has a vertical component above this (about 3 degrees) is no wheel."""
NAME_CHARS = re.compile(r"[^A-Za-z0-9_-]")


@dataclass(frozen=True)
class UrdfWheel:
    """One imported wheel: the robot-file values (m, degrees) and where each came from."""

    name: str
    joint: str
    a: float
    theta: float
    dx: float
    dy: float
    kind: str
    phi: float | None
    notes: tuple[str, ...]


@dataclass(frozen=True)
class UrdfRobot:
    """What ``wheelsim import`` read: name, base link, wheels, optional body box and notes."""

    name: str
    base: str
    wheels: tuple[UrdfWheel, ...]
    body: tuple[float, float, float, float] | None  # length, width, dx, dy (m)
    body_note: str
    notes: tuple[str, ...]


def _parser() -> Any:
    try:
        from urdf_parser_py import urdf, xml_reflection
    except ImportError:
        raise UrdfError("reading a URDF needs the optional URDF parser (urdf_parser_py)",
                        hint="install it with: pip install 'wheelsim[urdf]'") from None
    return urdf, xml_reflection


def read_urdf(text: str, source: str, base: str | None = None, roller: dict[str, float] | None = None,
              roller_all: float | None = None) -> UrdfRobot:
    """Parse URDF ``text`` and find the wheels of ``base`` (default base_link, else the root link).

    ``roller`` maps wheel (joint) names to roller angles phi (degrees) for wheels imported
    as ``roller``; ``roller_all`` gives every wheel that angle. Others are ``fixed``.
    Raises :class:`UrdfError` naming the file, and the joint or link where it knows it.
    """
    if "<!ENTITY" in text:
        raise UrdfError("the URDF declares XML entities, which wheelsim does not expand", source=source,
                        hint="expand the file first (e.g. xacro) into plain URDF")
    urdf, xmlr = _parser()
    messages: list[str] = []
    saved = (xmlr.on_error, xmlr.core.on_error)
    xmlr.on_error = xmlr.core.on_error = messages.append  # its warnings (unknown gazebo tags...) are not ours
    try:
        model = urdf.URDF.from_xml_string(text.encode())
    except Exception as exc:  # lxml's and the parser's own exceptions, as one UrdfError
        reason = " ".join(str(exc).split())[:300] or type(exc).__name__
        raise UrdfError(f"not a URDF the parser can read: {reason}", source=source) from None
    finally:
        xmlr.on_error, xmlr.core.on_error = saved
    links = {link.name: link for link in model.links}
    if not links:
        raise UrdfError("the URDF has no links", source=source)
    if base is None:
        base = "base_link" if "base_link" in links else model.get_root()
    if base not in links:
        raise UrdfError(f"no link named {base!r}", source=source, field="--base",
                        hint="links: " + ", ".join(sorted(links)[:12]))
    frames, via = _rigid_body(model, base)
    wheels: list[UrdfWheel] = []
    notes: list[str] = []
    for joint in model.joints:
        if joint.parent not in frames or joint.child in frames:
            continue
        if joint.type != "continuous":
            if joint.type in ("revolute", "prismatic", "floating", "planar"):
                notes.append(f"joint {joint.name!r} ({joint.type}) is not followed: wheels below it are not imported")
            continue
        wheel = _wheel(joint, frames[joint.parent], via[joint.parent], links, base, source, roller, roller_all)
        if isinstance(wheel, str):
            notes.append(wheel)
        else:
            wheels.append(wheel)
    if not wheels:
        raise UrdfError(f"no continuous wheel joint hangs from {base!r} (or a link fixed to it)", source=source,
                        field="--base", hint="name the link the wheels are on with --base")
    seen: dict[str, str] = {}
    for w in wheels:
        if w.name in seen:
            raise UrdfError(f"joints {seen[w.name]!r} and {w.joint!r} both become the wheel name {w.name!r}",
                            source=source, field=f"joint {w.joint!r}",
                            hint="rename one of the joints: wheel names are letters, digits, - and _")
        seen[w.name] = w.joint
    if roller:
        unknown = sorted(set(roller) - {w.name for w in wheels} - {w.joint for w in wheels})
        if unknown:
            raise UrdfError(f"no wheel named {unknown[0]!r}", source=source, field="--wheels",
                            hint="wheels: " + ", ".join(w.name for w in wheels))
    name = NAME_CHARS.sub("_", model.name or "robot")[:64] or "robot"
    body, body_note = _body(links[base], frames[base], base)
    return UrdfRobot(name, base, tuple(wheels), body, body_note, tuple(notes))


def _rigid_body(model: Any, base: str) -> tuple[dict[str, np.ndarray], dict[str, list[str]]]:
    """Transforms (4, 4) base <- link of every link fixed to ``base``, and the joints on the way."""
    frames = {base: np.eye(4)}
    via: dict[str, list[str]] = {base: []}
    todo = [base]
    while todo:
        link = todo.pop()
        for joint in model.joints:
            if joint.type != "fixed":
                continue
            if joint.parent == link and joint.child not in frames:
                frames[joint.child] = frames[link] @ _origin(joint.origin)
                via[joint.child] = via[link] + [joint.name]
                todo.append(joint.child)
            elif joint.child == link and joint.parent not in frames:
                frames[joint.parent] = frames[link] @ np.linalg.inv(_origin(joint.origin))
                via[joint.parent] = via[link] + [joint.name]
                todo.append(joint.parent)
    return frames, via


def _origin(pose: Any) -> np.ndarray:
    """A URDF <origin> as a 4 x 4 transform: R = Rz(yaw) Ry(pitch) Rx(roll), then xyz."""
    xyz = [0.0, 0.0, 0.0] if pose is None or pose.xyz is None else list(pose.xyz)
    roll, pitch, yaw = [0.0, 0.0, 0.0] if pose is None or pose.rpy is None else list(pose.rpy)
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    T = np.eye(4)
    T[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    T[:3, 3] = xyz
    return T


def _wheel(joint: Any, parent: np.ndarray, chain: list[str], links: dict[str, Any], base: str, source: str,
           roller: dict[str, float] | None, roller_all: float | None) -> UrdfWheel | str:
    """The wheel of a continuous joint, or a note saying why it is not one."""
    T = parent @ _origin(joint.origin)
    axis = np.array(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], float)
    if not np.linalg.norm(axis):
        raise UrdfError("the joint axis is zero", source=source, field=f"joint {joint.name}")
    k = T[:3, :3] @ (axis / np.linalg.norm(axis))
    if abs(k[2]) > AXIS_TILT:
        return (f"joint {joint.name!r} turns about an axis {abs(math.degrees(math.asin(min(1.0, abs(k[2]))))):.3g} deg "
                "from horizontal: not a wheel (a castor swivel?), not imported")
    link = links.get(joint.child)
    a, where = _radius(link, T, k, joint.child, source, joint.name)
    theta = math.degrees(math.atan2(-k[0], k[1]))
    name = NAME_CHARS.sub("_", joint.name)[:64]
    if not re.fullmatch(NAME_PATTERN, name):
        raise UrdfError(f"joint name {joint.name!r} cannot be a wheel name", source=source)
    phi = None
    if roller_all is not None:
        phi = roller_all
    elif roller and (name in roller or joint.name in roller):
        phi = roller.get(name, roller.get(joint.name))
    centre = T[:3, 3]
    through = f" via {', '.join(chain)} (fixed)" if chain else ""
    notes = [f"joint {joint.name!r} ({joint.parent} -> {joint.child})" + ("" if name == joint.name else f", named {name!r}"),
             f"centre ({_num(centre[0])}, {_num(centre[1])}, {_num(centre[2])}) m in {base}{through}; "
             "dx, dy are its x, y (z is not used: the model is planar)",
             f"axis ({_num(k[0], 6)}, {_num(k[1], 6)}, {_num(k[2], 6)}) in {base}: a positive speed drives along "
             f"theta = {_num(theta, 9)} deg", f"a = {_num(a)} m: {where}"]
    if phi is not None:
        notes.append(f"type roller, phi = {phi:g} deg: from the command line (a URDF does not describe rollers)")
    else:
        notes.append("type fixed: the default (a standard wheel); --type roller --phi PHI --wheels NAMES to change it")
    return UrdfWheel(name, joint.name, _clean(a), _round_angle(theta), _clean(centre[0]),
                     _clean(centre[1]), "fixed" if phi is None else "roller", phi, tuple(notes))


def _radius(link: Any, T: np.ndarray, k: np.ndarray, name: str, source: str, joint: str) -> tuple[float, str]:
    """The wheel's radius from its link's cylinder or sphere (collision first, then visual)."""
    if link is None:
        raise UrdfError(f"link {name!r} of joint {joint!r} is missing", source=source)
    for kind, shapes in (("collision", link.collisions), ("visual", link.visuals)):
        for shape in shapes or []:
            geometry = shape.geometry
            kind_name = type(geometry).__name__.lower()
            if kind_name == "sphere":
                return float(geometry.radius), f"{name} {kind} sphere radius"
            if kind_name == "cylinder":
                R = T[:3, :3] @ _origin(shape.origin)[:3, :3]
                along = abs(float(R[:, 2] @ k))
                if along < 0.99:
                    raise UrdfError(f"the {kind} cylinder of link {name!r} is not along its joint's axis "
                                    f"(they are {math.degrees(math.acos(min(1.0, along))):.3g} deg apart)",
                                    source=source, field=f"joint {joint}",
                                    hint="a wheel's cylinder has its axis (its z) along the joint axis")
                note = f"{name} {kind} cylinder radius"
                return float(geometry.radius), note + ("" if kind == "collision" else " (the link has no collision cylinder)")
    raise UrdfError(f"link {name!r} of wheel joint {joint!r} has no cylinder or sphere geometry to take its radius from",
                    source=source, hint="give the wheel link a <collision> cylinder (length, radius)")


def _body(link: Any, T: np.ndarray, base: str) -> tuple[tuple[float, float, float, float] | None, str]:
    """The base link's first collision box, as the drawn body (length, width, centre dx, dy)."""
    for shape in link.collisions or []:
        if type(shape.geometry).__name__.lower() == "box":
            size = list(shape.geometry.size)
            centre = (T @ _origin(shape.origin))[:3, 3]
            return ((_clean(size[0]), _clean(size[1]), _clean(centre[0]), _clean(centre[1])),
                    f"{base} collision box {' x '.join(_num(s) for s in size)} m centred at "
                    f"({_num(centre[0])}, {_num(centre[1])})")
    return None, ""


def _clean(x: float) -> float:
    """A length (m) without transform round-off: 15 significant digits, and below 1e-15 m it is 0."""
    value = float(f"{round(float(x), 15):.15g}")
    return 0.0 if value == 0 else value


def _round_angle(deg: float) -> float:
    """An angle (degrees) to 1e-9 degree: 1.57 written for pi/2 still shows, 1e-14 round-off does not."""
    value = float(f"{round(deg, 9):.15g}")
    return 0.0 if value == 0 else value


def _num(x: float, digits: int = 12) -> str:
    value = round(float(x), digits)
    return "0" if value == 0 else f"{value:g}" if abs(value) >= 1e-4 or digits < 9 else repr(value)


def robot_yaml(robot: UrdfRobot, source: str) -> str:
    """The robot file: every wheel as one flow mapping, with comments saying where each number came from."""
    lines = [f"# wheelsim robot file imported from the URDF {_c(source)} by `wheelsim import`",
             f"# base link: {_c(robot.base)}; wheels: the continuous joints hanging from it (through fixed joints),",
             "# in the URDF's joint order. Lengths in metres, angles in degrees.",
             *[f"# note: {_c(n)}" for n in robot.notes],
             f"name: {robot.name}",
             f"description: {json.dumps('imported from ' + source, ensure_ascii=False)}"]
    if robot.body is not None:
        length, width, bx, by = robot.body
        lines.append(f"body: {{length: {_y(length)}, width: {_y(width)}, dx: {_y(bx)}, dy: {_y(by)}}}"
                     f"  # {_c(robot.body_note)}")
    lines.append("wheels:")
    for w in robot.wheels:
        lines += [f"  # {_c(n)}" for n in w.notes]
        fields = [f"name: {w.name}", f"type: {w.kind}", f"a: {_y(w.a)}", f"theta: {_y(w.theta)}",
                  f"dx: {_y(w.dx)}", f"dy: {_y(w.dy)}"]
        if w.phi is not None:
            fields.append(f"phi: {_y(w.phi)}")
        lines.append("  - {" + ", ".join(fields) + "}")
    return "\n".join(lines) + "\n"


_BREAKS = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")


def _c(text: str) -> str:
    """``text`` for a YAML comment: on one line, whatever a URDF's names hold (a link named with
    ``&#10;`` is a newline, which would end the comment and start YAML). Control characters and
    YAML's line breaks are written as escapes (``\\n``)."""
    return _BREAKS.sub(lambda m: repr(m.group())[1:-1], text)


def _y(x: float) -> str:
    return "0" if x == 0 else repr(float(x))
