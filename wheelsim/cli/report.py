"""Text forms of matrices and layouts: aligned tables, CSV, C arrays, JSON-ready dicts.

Pure string and dict builders; the CLI prints them. Numbers in machine formats (CSV, JSON,
C) keep full precision (repr, which round-trips); text tables are rounded for reading.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from ..kinematics.jacobian import AXES, Analysis, Kinematics, describe
from ..kinematics.limits import Extent, Limits
from ..kinematics.mobility import mobility
from ..model.robot import Robot
from .common import printable

MATRIX_FORMATS = ("text", "json", "csv", "c")
TWIST_UNITS = ("m/s", "m/s", "rad/s")
POSE_UNITS = ("m", "m", "rad")


def _num(x: float) -> str:
    """Shortest text that reads back as the same float; -0.0 is written 0."""
    x = float(x)
    return "0" if x == 0 else repr(x)


def table(rows: list[list[str]], header: list[str], right: set[int] | None = None) -> str:
    """An aligned plain-text table; columns in ``right`` are right-aligned."""
    right = right if right is not None else set(range(1, len(header)))
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    lines = []
    for r in [header] + rows:
        cells = [str(c).rjust(w) if i in right else str(c).ljust(w) for i, (c, w) in enumerate(zip(r, widths))]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)


def _fmt(x: float) -> str:
    return f"{0.0 if abs(x) < 5e-16 else x:.6g}"


def matrix_dict(kin: Kinematics) -> dict[str, Any]:
    """The ``matrix --json`` document (its keys are what scripts rely on; README, Outputs)."""
    return {"robot": kin.robot, "wheels": list(kin.wheels), "columns": list(AXES),
            "M": kin.M.tolist(), "W": kin.W.tolist()}


def matrix_text(kin: Kinematics, show_m: bool) -> str:
    """W (and M) as aligned tables with wheel names and u, v, r labels."""
    w_rows = [[f"{axis}", *[_fmt(x) for x in kin.W[i]]] for i, axis in enumerate(AXES)]
    out = [f"W (twist = W omega; rows u [m/s], v [m/s], r [rad/s]; columns wheel speeds [rad/s]) of {kin.robot}:",
           table(w_rows, ["", *kin.wheels])]
    if show_m:
        m_rows = [[name, *[_fmt(x) for x in kin.M[i]]] for i, name in enumerate(kin.wheels)]
        out += ["", "M (omega = M twist; rows wheel speeds [rad/s]):", table(m_rows, ["wheel", *AXES])]
        if len(kin.S):
            s_rows = [[name, *[_fmt(x) for x in kin.S[i]]] for i, name in enumerate(kin.sliding_wheels)]
            out += ["", "S (side slip = S twist, must be 0; ydot_c / a [rad/s]):", table(s_rows, ["wheel", *AXES])]
    return "\n".join(out)


def matrix_csv(kin: Kinematics, which: str) -> str:
    """W or M as CSV with a header row; full precision."""
    if which == "W":
        lines = ["twist," + ",".join(kin.wheels)]
        lines += [axis + "," + ",".join(_num(x) for x in kin.W[i]) for i, axis in enumerate(AXES)]
    else:
        lines = ["wheel," + ",".join(AXES)]
        lines += [name + "," + ",".join(_num(x) for x in kin.M[i]) for i, name in enumerate(kin.wheels)]
    return "\n".join(lines)


def c_identifier(name: str) -> str:
    """The C prefix of a robot's arrays: distinct for distinct names, never a reserved identifier.

    A name of lower-case letters, digits and ``_`` that starts with a letter is upper-cased
    (``skid_steer`` -> ``SKID_STEER``). Any other name (``123``, ``a-b``, ``Mecanum``) becomes
    ``r`` plus its letters and digits as written, ``_`` as ``_u`` and ``-`` as ``_h``
    (``a-b`` -> ``ra_hb``, ``123`` -> ``r123``): it contains a lower-case letter, which an
    upper-cased name never does, and it decodes back to the name, so two robots never clash.
    """
    if re.fullmatch(r"[a-z][a-z0-9_]*", name):
        return name.upper()
    return "r" + "".join({"_": "_u", "-": "_h"}.get(ch, ch) for ch in name)


def matrix_c(kin: Kinematics, show_m: bool) -> str:
    """A C header for firmware: row-major double arrays with a named size.

    Single-header style: every file that includes it sees ``extern`` declarations, and the one
    .c file that defines ``NAME_KINEMATICS_IMPLEMENTATION`` before including it gets the
    definitions, so the header links from any number of files and compiles cleanly with
    ``cc -Wall -Werror`` either way. Numbers are Python's repr, the shortest decimal that a
    correctly rounding C parser reads back as the same double.
    """
    ident = c_identifier(kin.robot)
    n = len(kin.wheels)
    order = ", ".join(f"{i}: {w}" for i, w in enumerate(kin.wheels))
    w_decl = f"const double {ident}_W[3][{ident}_WHEELS]"
    m_decl = f"const double {ident}_M[{ident}_WHEELS][3]"
    out = [f"/* wheelsim: kinematics of robot '{kin.robot}'. Wheel order {order}.",
           f"   Include it anywhere; in exactly one .c file #define {ident}_KINEMATICS_IMPLEMENTATION first. */",
           f"#ifndef {ident}_KINEMATICS_H",
           f"#define {ident}_KINEMATICS_H",
           f"#define {ident}_WHEELS {n}",
           "/* twist = W * omega: u, v [m/s], r [rad/s] from wheel speeds [rad/s]. */",
           f"extern {w_decl};"]
    if show_m:
        out += ["/* omega = M * twist: wheel speeds [rad/s] from u, v [m/s], r [rad/s]. */", f"extern {m_decl};"]
    out += [f"#ifdef {ident}_KINEMATICS_IMPLEMENTATION", f"{w_decl} = {{"]
    out += [f"    {{{', '.join(_num(x) for x in kin.W[i])}}},  /* {axis} */" for i, axis in enumerate(AXES)]
    out.append("};")
    if show_m:
        out.append(f"{m_decl} = {{")
        out += [f"    {{{', '.join(_num(x) for x in kin.M[i])}}},  /* {w} */" for i, w in enumerate(kin.wheels)]
        out.append("};")
    out += [f"#endif /* {ident}_KINEMATICS_IMPLEMENTATION */", f"#endif /* {ident}_KINEMATICS_H */"]
    return "\n".join(out)


def wheel_table(robot: Robot) -> str:
    """The robot's wheels as read, with units, so a wrong angle unit shows."""
    unit = "deg" if robot.angle_unit == "deg" else "rad"
    rows = []
    for i, w in enumerate(robot.wheels):
        phi = "-" if w.phi is None else _fmt(w.phi)
        kind = w.type.value + ("" if w.driven else " (passive)")
        rows.append([str(i), w.name, kind, _fmt(w.a), _fmt(w.theta), _fmt(w.dx), _fmt(w.dy), phi,
                     "-" if w.d is None else _fmt(w.d)])
    header = ["#", "wheel", "type", "a [m]", f"theta [{unit}]", "dx [m]", "dy [m]", f"phi [{unit}]", "d [m]"]
    if all(w.d is None for w in robot.wheels):  # the castor offset column only where there is a castor
        rows, header = [r[:-1] for r in rows], header[:-1]
    # limit columns only where some wheel gives that limit, so robots without limits read as before
    for key, title in (("max_speed", "max_speed [rad/s]"), ("max_accel", "max_accel [rad/s^2]"),
                       ("max_steer", f"max_steer [{unit}]"), ("max_steer_rate", f"max_steer_rate [{unit}/s]")):
        values = [getattr(w, key) for w in robot.wheels]
        if any(v is not None for v in values):
            header.append(title)
            for row, v in zip(rows, values):
                row.append("-" if v is None else _fmt(v))
    return table(rows, header, right=set(range(len(header))) - {1, 2})


def info_dict(robot: Robot, kin: Kinematics, an: Analysis) -> dict[str, Any]:
    """The ``info --json`` document."""
    mob = mobility(robot)
    return {
        "robot": robot.name,
        "description": robot.description,
        "wheels": list(robot.wheel_names),
        "driven_wheels": list(kin.wheels),
        "rank": an.rank,
        "holonomic": an.holonomic,
        "singular_values": an.singular_values.tolist(),
        "condition": an.condition if math.isfinite(an.condition) else None,
        "scaled_condition": an.scaled_condition if math.isfinite(an.scaled_condition) else None,
        "characteristic_length": kin.length,
        "lost_directions": an.lost.tolist(),
        "forbidden_directions": an.forbidden.tolist(),
        "fighting_combinations": an.fighting.tolist(),
        "undriven_directions": an.undriven.tolist(),
        "weakest_direction": an.weakest.tolist(),
        "mobility": {"degree_of_mobility": mob.mobility, "steerability": mob.steerability,
                     "maneuverability": mob.maneuverability, "class": mob.label},
        "skid_model": None if robot.skid is None else robot.skid.model_dump(),
        "warnings": warnings(kin, an),
        "units": {"characteristic_length": "m", "directions": "twists (u m/s, v m/s, r rad/s), unit length"},
    }


def warnings(kin: Kinematics, an: Analysis, lateral_by_design: bool = False) -> list[str]:
    """What an engineer should be told about a layout, one sentence each.

    ``lateral_by_design``: say nothing when the only undriven motion is lateral v (a
    differential drive's design, not a fault; said once by ``info``, not on every run).
    """
    out = []
    lateral_only = an.undriven.shape == (1, 3) and np.allclose(np.abs(an.undriven), [[0.0, 1.0, 0.0]])
    if len(an.undriven) and not (lateral_by_design and lateral_only):
        free = "; ".join(describe(v) for v in an.undriven)
        out.append(f"singular layout: rank {an.rank} < 3, no wheel speed commands {free} "
                   "(and no wheel forbids it)")
    if an.ill_conditioned:
        out.append(f"ill-conditioned layout: scaled condition number {an.scaled_condition:.3g} > 10; "
                   f"it is weak in {describe(an.weakest)} (small wheel-speed errors give large twist errors there)")
    return out


def unit_warnings(robot: Robot) -> list[str]:
    """Numbers that look like the wrong unit: radians in a degree file, millimetres for metres."""
    out = []
    angles = [x for w in robot.wheels for x in (w.theta, w.phi or 0.0) if x != 0.0]
    if robot.angle_unit == "deg" and angles and all(abs(x) <= 6.2832 for x in angles) \
            and any(abs(x - round(x)) > 1e-6 for x in angles):
        out.append("every angle is within +-2 pi and some are not whole degrees: are they radians? "
                   "Angles are degrees unless the file says 'angle_unit: rad'")
    big = max(max(w.a for w in robot.wheels), max(max(abs(w.dx), abs(w.dy)) for w in robot.wheels))
    if big > 20:
        out.append(f"a length of {big:g} m: lengths are metres (millimetres would be 1000 times too large)")
    return out


def info_text(robot: Robot, kin: Kinematics, an: Analysis) -> str:
    """The human ``info`` report."""
    out = [f"robot {robot.name}" + (f": {printable(robot.description)}" if robot.description else ""),
           f"angles in {'degrees' if robot.angle_unit == 'deg' else 'radians'}; lengths in metres", "",
           wheel_table(robot), ""]
    sv = ", ".join(_fmt(s) for s in an.singular_values)
    out.append(f"rank of M:          {an.rank} of 3 ({'holonomic' if an.holonomic else 'not holonomic'})")
    out.append(f"singular values:    {sv}")
    cond = "inf" if not math.isfinite(an.condition) else f"{an.condition:.4g}"
    scond = "inf" if not math.isfinite(an.scaled_condition) else f"{an.scaled_condition:.4g}"
    out.append(f"condition number:   {cond} (with r scaled by {kin.length:.4g} m: {scond})")
    out.append("lost directions:    " + (", ".join(describe(v) for v in an.lost) or "none (every twist can be made)"))
    if len(kin.S):
        out.append("forbidden:          " + ", ".join(describe(v) for v in an.forbidden)
                   + " (fixed and steered wheels cannot slide sideways)")
    if len(an.fighting):
        out.append("wheels fight along: " + "; ".join(describe(v, kin.wheels) for v in an.fighting)
                   + " (wheel speeds with these components slip)")
    else:
        out.append("wheels fight along: none (every wheel-speed vector rolls without slip)")
    out.append(f"weakest direction:  {describe(an.weakest)}")
    mob = mobility(robot)
    out.append(f"mobility:           degree {mob.mobility}, steerability {mob.steerability}, "
               f"maneuverability {mob.maneuverability}: class {mob.label}")
    if an.rank < mob.mobility and not robot.arrays().steered.any():
        out.append(f"                    (no wheel forbids those {mob.mobility} motions, but its driven wheels "
                   f"command only {an.rank})")
    if robot.arrays().steered.any():
        out.append("                    (rank and directions above are at the steering angles in the file)")
    if robot.skid is not None:
        model = (f"track factor {robot.skid.track_factor:g}" if robot.skid.track_factor is not None else
                 f"ICRs at y = {robot.skid.y_left:g} / {robot.skid.y_right:g} m, x = {robot.skid.x_icr:g} m")
        out.append(f"skid model:         {model}: the twist comes from this measured model, not least "
                   "squares; runs report the side slip")
    return "\n".join(out)


def inverse_dict(kin: Kinematics, twist: np.ndarray, omega: np.ndarray,
                 steer: dict[str, float] | None = None, scale: float = 1.0,
                 limited_by: list[str] | None = None, asked: np.ndarray | None = None) -> dict[str, Any]:
    """The ``inverse --json`` document; ``steer`` maps steered wheels to angles in radians.

    ``twist`` is the twist the wheel speeds make: ``asked`` scaled by ``scale`` (1.0 within
    the limits), ``limited_by`` the wheels at their max_speed. Machine output is in one unit
    system whatever the robot file's angle_unit: angles in radians, named in ``units``.
    """
    out: dict[str, Any] = {"robot": kin.robot, "wheels": list(kin.wheels), "twist": twist.tolist(),
                           "omega": omega.tolist()}
    if steer:
        out["steer"] = steer
    out["scale"] = float(scale)
    out["limited_by"] = list(limited_by or [])
    out["asked"] = (twist if asked is None else asked).tolist()
    out["units"] = {"twist": list(TWIST_UNITS), "omega": "rad/s", "asked": list(TWIST_UNITS),
                    **({"steer": "rad"} if steer else {})}
    return out


def inverse_text(kin: Kinematics, twist: np.ndarray, omega: np.ndarray,
                 steer: dict[str, float] | None = None, unit: str = "deg") -> str:
    head = f"wheel speeds of {kin.robot} for u = {twist[0]:g} m/s, v = {twist[1]:g} m/s, r = {twist[2]:g} rad/s:"
    speeds = dict(zip(kin.wheels, omega))
    names = list(dict.fromkeys([*kin.wheels, *(steer or {})]))
    rows = [[n, _fmt(speeds[n]) if n in speeds else "free",
             _fmt(steer[n]) if steer and n in steer else "-"] for n in names]
    if steer:
        return head + "\n" + table(rows, ["wheel", "omega [rad/s]", f"steer [{unit}]"])
    return head + "\n" + table([r[:2] for r in rows], ["wheel", "omega [rad/s]"])


def _pair(lo: float, hi: float) -> list[float | None]:
    return [lo + 0.0 if math.isfinite(lo) else None, hi + 0.0 if math.isfinite(hi) else None]


def limits_dict(ext: Extent, radius: tuple[float, float] | None) -> dict[str, Any]:
    """The ``info --json`` keys of a robot with speed limits: limits, box, fastest (and turning radius).

    Unlimited values (a wheel without max_speed leaves a direction unbounded) are null.
    """
    out: dict[str, Any] = {
        "limits": {axis: _pair(*ext.pure[axis]) for axis in AXES},
        "box": {axis: _pair(*ext.box[axis]) for axis in AXES},
        "fastest": None if ext.fastest is None else
        {"u": ext.fastest[0], "v": ext.fastest[1], "speed": ext.fastest_speed,
         "heading": math.atan2(ext.fastest[1], ext.fastest[0])},
        "units": {"limits": ["m/s", "m/s", "rad/s"], "box": ["m/s", "m/s", "rad/s"], "fastest": "m/s, heading rad"},
    }
    if radius is not None:
        out["min_turning_radius"] = {"left": radius[0] if math.isfinite(radius[0]) else None,
                                     "right": radius[1] if math.isfinite(radius[1]) else None}
        out["units"]["min_turning_radius"] = "m"
    return out


def _speed(x: float, unit: str) -> str:
    return "unlimited" if not math.isfinite(x) else f"{_fmt(abs(x))} {unit}"


def limits_text(ext: Extent, radius: tuple[float, float] | None) -> str:
    """The extent of the achievable twists, for ``info``."""
    u, v, r = ext.pure["u"], ext.pure["v"], ext.pure["r"]
    lines = ["achievable twists (wheel speeds within max_speed; each motion alone, the others zero):",
             f"  forward u:        {_speed(u[1], 'm/s')} forward, {_speed(u[0], 'm/s')} backward",
             f"  lateral v:        {_speed(v[1], 'm/s')} left, {_speed(v[0], 'm/s')} right",
             f"  yaw r:            {_speed(r[1], 'rad/s')} counter-clockwise, {_speed(r[0], 'rad/s')} clockwise"]
    if ext.fastest is None:
        lines.append("  fastest:          unlimited (some direction has no wheel with a max_speed)")
    else:
        fu, fv = ext.fastest
        heading = math.degrees(math.atan2(fv, fu)) if ext.fastest_speed > 0 else 0.0
        lines.append(f"  fastest:          {_fmt(ext.fastest_speed)} m/s translating at {_fmt(heading + 0.0)} deg "
                     f"from forward (u = {_fmt(fu)}, v = {_fmt(fv)} m/s, r = 0)")
    box = ", ".join(f"{axis} [{_fmt(lo) if math.isfinite(lo) else '-inf'}, {_fmt(hi) if math.isfinite(hi) else 'inf'}]"
                    for axis, (lo, hi) in ext.box.items())
    lines.append(f"  bounding box:     {box} (m/s, m/s, rad/s; a component may reach further when the others help)")
    if radius is not None:
        lines.append(f"  turning radius:   at least {_speed(radius[0], 'm')} turning left, {_speed(radius[1], 'm')} "
                     "turning right (max_steer)")
    return "\n".join(lines)


def desaturation_text(limits: Limits, scale: float, limiting: np.ndarray) -> str:
    """One line saying how a twist was scaled into the speed limits."""
    names = [n for n, x in zip(limits.wheels, limiting) if x]
    at = ", ".join(f"{n} ({_fmt(float(limits.max_speed[limits.wheels.index(n)]))} rad/s)" for n in names)
    return (f"scaled by {scale:.6g} to stay within max_speed (direction kept): limited by {at}")
