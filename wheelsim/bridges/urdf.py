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

No wheel is lost silently: a continuous joint that does not become a wheel (a tilted axis,
a joint below a steering or swivel joint) and a wheel that ``<mimic>``s another joint are
warnings of the result (the command line prints them; the file has them as comments). What
cannot be read truthfully is refused: xacro, a tree that is not one, a NaN or infinite
number, and a wheel hung from another wheel's link (its centre turns with that wheel).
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
    """What ``wheelsim import`` read: name, base link, wheels, optional body box, notes and warnings."""

    name: str
    base: str
    wheels: tuple[UrdfWheel, ...]
    body: tuple[float, float, float, float] | None  # length, width, dx, dy (m)
    body_note: str
    notes: tuple[str, ...]
    warnings: tuple[str, ...] = ()
    """What the user must hear (on stderr from the command line; in the file too): continuous
    joints that did not become wheels, wheels that mimic another joint."""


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
    Raises :class:`UrdfError` naming the file, and the joint or link (or the parameter ``base`` or
    ``roller``) where it knows it: for
    xacro input, an invalid tree (a link with two parents, a loop, two joints or links of one
    name), a number that is not finite, and a wheel hung from another wheel's link.
    Continuous joints that do not become wheels, and wheels that ``<mimic>`` another joint,
    are in the result's ``warnings``.
    """
    lines = _Lines(text)
    _check_plain(text, lines, source)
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
    parent_of = _check_tree(model, links, source, lines)
    _check_finite(model, source, lines)
    if base is None:
        base = "base_link" if "base_link" in links else model.get_root()
    if base not in links:
        raise UrdfError(f"no link named {base!r}", source=source, field="base",
                        hint="links: " + ", ".join(sorted(links)[:12]))
    try:
        # finite inputs can still overflow when composed (1e308 + 1e308): refused, never a RuntimeWarning
        with np.errstate(all="raise"):
            return _robot(model, links, parent_of, base, source, lines, roller, roller_all)
    except (FloatingPointError, OverflowError, np.linalg.LinAlgError):
        raise UrdfError("its joint origins overflow floating point when composed into the base frame",
                        source=source, hint="write the origins in metres and radians of a real robot") from None


def _robot(model: Any, links: dict[str, Any], parent_of: dict[str, Any], base: str, source: str, lines: _Lines,
           roller: dict[str, float] | None, roller_all: float | None) -> UrdfRobot:
    """The wheels of the body of ``base``, the notes and the warnings (the tree already checked)."""
    frames, via = _rigid_body(model, base)
    wheels: list[UrdfWheel] = []
    notes: list[str] = []
    warnings: list[str] = []
    skipped: dict[str, str] = {}  # continuous joints on the body that are not wheels: why
    for joint in model.joints:
        if joint.parent not in frames or joint.child in frames:
            continue
        if joint.type != "continuous":
            if joint.type in ("revolute", "prismatic", "floating", "planar"):
                notes.append(f"joint {joint.name!r} ({joint.type}) is not followed: wheels below it are not imported")
            continue
        wheel = _wheel(joint, frames[joint.parent], via[joint.parent], links, base, source, roller, roller_all)
        if isinstance(wheel, str):
            skipped[joint.name] = wheel
        else:
            wheels.append(wheel)
    by_joint = {w.joint: w for w in wheels}
    continuous = [j for j in model.joints if j.type == "continuous"]
    for joint in continuous:
        if joint.name in by_joint:
            mimic = getattr(joint, "mimic", None)
            if mimic is not None:
                warnings.append(_mimic_warning(joint.name, mimic))
        elif joint.name in skipped:
            warnings.append(skipped[joint.name])
        else:
            warnings.append(_unreached(joint, frames, parent_of, by_joint, base, source, lines))
    if not wheels:
        raise UrdfError(f"no continuous wheel joint hangs from {base!r} (or a link fixed to it)", source=source,
                        field="base", hint="give the link the wheels are on as the base")
    if len(wheels) < len(continuous):
        warnings.append(f"{len(wheels)} of the URDF's {len(continuous)} continuous joints became wheels "
                        "(the others: see the warnings above)")
    seen: dict[str, str] = {}
    for w in wheels:
        if w.name in seen:
            raise UrdfError(f"joints {seen[w.name]!r} and {w.joint!r} both become the wheel name {w.name!r}",
                            source=source, field=f"joint {w.joint!r}", line=lines.of("joint", w.joint),
                            hint="rename one of the joints: wheel names are letters, digits, - and _")
        seen[w.name] = w.joint
    if roller:
        unknown = sorted(set(roller) - {w.name for w in wheels} - {w.joint for w in wheels})
        if unknown:
            raise UrdfError(f"no wheel named {unknown[0]!r}", source=source, field="roller",
                            hint="wheels: " + ", ".join(w.name for w in wheels))
    name = NAME_CHARS.sub("_", model.name or "robot")[:64] or "robot"
    body, body_note = _body(links[base], frames[base], base)
    return UrdfRobot(name, base, tuple(wheels), body, body_note, tuple(notes), tuple(warnings))


def _mimic_warning(joint: str, mimic: Any) -> str:
    """What a wheel that ``<mimic>``s another joint becomes: an independent wheel, said so."""
    multiplier = 1.0 if mimic.multiplier is None else float(mimic.multiplier)
    offset = 0.0 if mimic.offset is None else float(mimic.offset)
    return (f"joint {joint!r} mimics joint {mimic.joint!r} (multiplier {multiplier:g}, offset {offset:g} rad): "
            "imported as an independent driven wheel, because a robot file cannot tie one wheel's speed to "
            f"another's; give it {multiplier:g} x {mimic.joint}'s speed yourself")


def _unreached(joint: Any, frames: dict[str, np.ndarray], parent_of: dict[str, Any], wheels: dict[str, UrdfWheel],
               base: str, source: str, lines: _Lines) -> str:
    """Why continuous ``joint`` is not on the body of ``base``: the warning, or an error for a wheel
    carried by another wheel (its position would turn with that wheel: no robot file can say it)."""
    if joint.child in frames:
        return f"joint {joint.name!r} (continuous) carries the base link {base!r}: not a wheel of it, not imported"
    gate = None  # the joint nearest the body on the way up that is not fixed: what holds this one off it
    link = joint.parent
    while link not in frames and link in parent_of:
        above = parent_of[link]
        if above.type != "fixed":
            gate = above
        link = above.parent
    if link not in frames:
        return f"joint {joint.name!r} (continuous) does not hang from {base!r} or a link fixed to it: not imported"
    assert gate is not None  # a chain of fixed joints only would have put joint.parent on the body
    if gate.name in wheels:
        raise UrdfError(f"the wheel joint hangs from link {joint.parent!r}, which turns with wheel joint "
                        f"{gate.name!r}: a wheel carried by another wheel moves as that one spins, which a "
                        "robot file cannot describe", source=source, field=f"joint {joint.name!r}",
                        line=lines.of("joint", joint.name),
                        hint="hang each wheel from the base link or a link fixed to it")
    kind = "continuous, not a wheel" if gate.type == "continuous" else gate.type
    return (f"joint {joint.name!r} (continuous) hangs below joint {gate.name!r} ({kind}), which wheelsim does "
            "not follow (only fixed joints join links to the body): not imported")


XACRO = re.compile(r"<xacro:|xmlns:xacro|\$\{|\$\(")
_COMMENT = re.compile(r"<!--.*?-->", re.S)


def _check_plain(text: str, lines: _Lines, source: str) -> None:
    """Refuse what is not plain URDF before parsing: xacro (its tags, ``${...}``, ``$(...)``; not in
    comments) and entities."""
    plain = lines.text
    found = XACRO.search(plain)
    if found:
        raise UrdfError(f"this is xacro, not plain URDF (it has {found.group()!r}): wheelsim reads plain URDF",
                        source=source, line=plain.count("\n", 0, found.start()) + 1,
                        hint="run xacro first: xacro ROBOT.urdf.xacro > ROBOT.urdf")
    if "<!ENTITY" in text:
        raise UrdfError("the URDF declares XML entities, which wheelsim does not expand", source=source,
                        hint="expand the file first (e.g. xacro) into plain URDF")


class _Lines:
    """Line numbers of a URDF's ``<joint name=...>`` and ``<link name=...>`` elements (comments skipped)."""

    def __init__(self, text: str) -> None:
        self.text = _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), text)

    def of(self, tag: str, name: str, nth: int = 0) -> int | None:
        """The line of the ``nth`` (0-based) ``<tag name="name">``, or None (a name written with escapes)."""
        pattern = re.compile(rf"<{tag}\b[^>]*?\bname\s*=\s*(\"{re.escape(name)}\"|'{re.escape(name)}')")
        for i, found in enumerate(pattern.finditer(self.text)):
            if i == nth:
                return self.text.count("\n", 0, found.start()) + 1
        return None


def _check_tree(model: Any, links: dict[str, Any], source: str, lines: _Lines) -> dict[str, Any]:
    """Refuse what is not a URDF tree; returns {link: the joint it hangs from}.

    A URDF's links form a tree: names unique, each joint's links present, each link the child
    of at most one joint, and no loop.
    """
    for tag, items in (("link", model.links), ("joint", model.joints)):
        named: set[str] = set()
        for item in items:
            if item.name in named:
                raise UrdfError(f"two {tag}s have the same name {item.name!r}", source=source,
                                field=f"{tag} {item.name!r}", line=lines.of(tag, item.name, 1),
                                hint=f"give each {tag} its own name")
            named.add(item.name)
    parent_of: dict[str, Any] = {}
    for joint in model.joints:
        for end in (joint.parent, joint.child):
            if end not in links:
                raise UrdfError(f"link {end!r} of joint {joint.name!r} is missing", source=source,
                                field=f"joint {joint.name!r}", line=lines.of("joint", joint.name))
        if joint.child in parent_of:
            raise UrdfError(f"link {joint.child!r} already hangs from joint {parent_of[joint.child].name!r}: "
                            "a link has one parent in a URDF (its links form a tree)", source=source,
                            field=f"joint {joint.name!r}", line=lines.of("joint", joint.name))
        parent_of[joint.child] = joint
    order = {joint.name: i for i, joint in enumerate(model.joints)}
    done: set[str] = set()
    for start in links:
        path: list[str] = []
        link = start
        while link in parent_of and link not in done and link not in path:
            path.append(link)
            link = parent_of[link].parent
        if link in path:  # walked back onto itself: the joints from there on form a loop
            loop = [parent_of[x] for x in path[path.index(link):]]
            last = max(loop, key=lambda j: order[j.name])  # the one the file adds last closes it
            raise UrdfError(f"joints {', '.join(repr(j.name) for j in sorted(loop, key=lambda j: order[j.name]))} "
                            "form a loop: a URDF's links form a tree", source=source, field=f"joint {last.name!r}",
                            line=lines.of("joint", last.name))
        done.update(path)
    return parent_of


def _check_finite(model: Any, source: str, lines: _Lines) -> None:
    """Refuse a NaN or infinite number (``nan``, ``inf``, ``1e400``) in what import reads."""
    def check(values: Any, what: str, tag: str, name: str) -> None:
        if values is None:
            return
        numbers = [float(v) for v in (values if isinstance(values, (list, tuple)) else [values])]
        if not all(math.isfinite(v) for v in numbers):
            huge = "; a number beyond 1.8e308, such as 1e400, reads as infinite" if any(map(math.isinf, numbers)) else ""
            raise UrdfError(f"{what} ({', '.join(f'{v:g}' for v in numbers)}) is not finite", source=source,
                            field=f"{tag} {name!r}", line=lines.of(tag, name),
                            hint="write finite numbers, in metres and radians" + huge)

    def pose(origin: Any, what: str, tag: str, name: str) -> None:
        if origin is not None:
            check(origin.xyz, f"{what}origin xyz", tag, name)
            check(origin.rpy, f"{what}origin rpy", tag, name)

    for joint in model.joints:
        pose(joint.origin, "", "joint", joint.name)
        check(joint.axis, "axis xyz", "joint", joint.name)
    for link in model.links:
        for kind, shapes in (("collision", link.collisions), ("visual", link.visuals)):
            for shape in shapes or []:
                pose(shape.origin, f"{kind} ", "link", link.name)
                geometry = shape.geometry
                shape_name = type(geometry).__name__.lower()
                for attribute in ("radius", "length", "size"):
                    check(getattr(geometry, attribute, None), f"{kind} {shape_name} {attribute}", "link", link.name)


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
             *[f"# warning: {_c(n)}" for n in robot.warnings],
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
