"""Shared fixtures: the seed's robots as inline robot-file text (independent of robots/*.yaml)."""

from __future__ import annotations

import pytest

from wheelsim.model.robot import Robot
from wheelsim.model.robotfile import parse_robot

# The seed's chapter 3 mecanum: a = 0.3, wheels at (l, d), (-l, d), (-l, -d), (l, -d) with
# l = 0.3, d = 0.2 and rollers +45, -45, +45, -45 (its eq. 3.5).
MECANUM_TEXT = """\
name: mecanum
wheels:
  - {name: front_left,  a: 0.3, dx: 0.3,  dy: 0.2,  phi: 45}
  - {name: rear_left,   a: 0.3, dx: -0.3, dy: 0.2,  phi: -45}
  - {name: rear_right,  a: 0.3, dx: -0.3, dy: -0.2, phi: 45}
  - {name: front_right, a: 0.3, dx: 0.3,  dy: -0.2, phi: -45}
"""

# The seed's chapter 3 differential drive: a = 0.3, wheels 2d = 0.4 apart, phi = 0.
DIFFERENTIAL_TEXT = """\
name: differential
wheels:
  - {name: left,  a: 0.3, dx: 0, dy: 0.2}
  - {name: right, a: 0.3, dx: 0, dy: -0.2}
"""

# A skid-steer with fixed (non-sliding) wheels: turning makes them skid sideways.
SKID_TEXT = """\
name: skid
wheels:
  - {name: fl, type: fixed, a: 0.1, dx: 0.2,  dy: 0.2}
  - {name: rl, type: fixed, a: 0.1, dx: -0.2, dy: 0.2}
  - {name: rr, type: fixed, a: 0.1, dx: -0.2, dy: -0.2}
  - {name: fr, type: fixed, a: 0.1, dx: 0.2,  dy: -0.2}
"""


@pytest.fixture(scope="session")
def mecanum() -> Robot:
    return parse_robot(MECANUM_TEXT, "<mecanum>")


@pytest.fixture(scope="session")
def differential() -> Robot:
    return parse_robot(DIFFERENTIAL_TEXT, "<differential>")


@pytest.fixture(scope="session")
def skid() -> Robot:
    return parse_robot(SKID_TEXT, "<skid>")
