"""The one colour language of every picture (PNG, GIF, layout PNG, HTML page) and the README.

One meaning per colour, chosen from the Okabe-Ito set so it reads the same with red-green
colour blindness (tests/test_pictures.py checks the pairs under a simulated deuteranopia):

- blue: motion of the body: the path, the GIF's trail, a layout's push arrows.
- vermillion: slip, and nothing else: a wheel that skids sideways or fights the others.
- yellow: limited, and nothing else: a stretch of time where the motor limits (max_speed,
  max_accel) changed a wheel's command, shaded like a highlighter behind the wheel-speed
  panel (the command itself is drawn there as a thin grey line beside the achieved speed).
- black and greys: ink: the body (light grey, dark edge), the wheels (dark grey tyres), the
  heading mark (black), text, ghosts (pale grey). Wheel identity is told by label and line
  style, never by colour; spin direction by the shape of the white arrow inside each tyre
  (it points the way the contact patch drives: +x_c for omega > 0), no arrow when idle.

Values are 0-255 RGB; :func:`mpl` gives matplotlib's 0-1 floats, :func:`css` a CSS colour.
"""

from __future__ import annotations

import numpy as np

MOTION = (0, 114, 178)
"""Okabe-Ito blue: the path, the trail, push arrows."""
SLIP = (213, 94, 0)
"""Okabe-Ito vermillion: a skidding or fighting wheel (outline), slip in panels."""
LIMITED = (240, 228, 66)
"""Okabe-Ito yellow: where the motor limits changed a wheel's command (a band behind the wheel panel)."""
LIMITED_ALPHA = 0.45
"""The band's opacity over the white panel."""
BODY_FILL = (222, 222, 222)
BODY_EDGE = (64, 64, 64)
WHEEL = (72, 72, 72)
"""Every wheel's tyre, driven or not."""
WHEEL_FREE = (150, 150, 150)
"""A wheel without a motor (castor, passive steered wheel): a paler tyre."""
STRIPE = (165, 165, 165)
"""Roller stripes, drawn on the dark tyre."""
SPIN = (255, 255, 255)
"""The spin arrow inside a tyre."""
HEADING = (0, 0, 0)
GHOST = (200, 200, 200)
INK = (0, 0, 0)
MUTED = (90, 90, 90)
PAPER = (255, 255, 255)
GRID = (225, 225, 225)

LINESTYLES = ("-", "--", ":", "-.")
"""Series in a panel are told apart by line style (and markers past four), not colour."""
MARKERS = ("", "", "", "", "o", "s", "^", "v", "D", "x", "+", "*")


def mpl(c: tuple[int, int, int]) -> tuple[float, float, float]:
    """0-255 RGB -> matplotlib's 0-1 floats."""
    return (c[0] / 255.0, c[1] / 255.0, c[2] / 255.0)


def css(c: tuple[int, int, int]) -> str:
    """0-255 RGB -> '#rrggbb'."""
    return "#{:02x}{:02x}{:02x}".format(*c)


# Machado, Oliveira and Fernandes (2009), "A physiologically-based model for simulation of
# color vision deficiency", IEEE TVCG 15(6), table for deuteranopia at severity 1.0; it acts
# on linear RGB.
DEUTERANOPIA = np.array([
    [0.367322, 0.860646, -0.227968],
    [0.280085, 0.672501, 0.047413],
    [-0.011820, 0.042940, 0.968881],
])


def _to_linear(c: np.ndarray) -> np.ndarray:
    c = c / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _to_srgb(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return 255.0 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def deuteranopia(rgb: np.ndarray) -> np.ndarray:
    """Simulate deuteranopia on 0-255 RGB values (..., 3): the same shape, uint8."""
    lin = _to_linear(np.asarray(rgb, float)[..., :3])
    return np.round(_to_srgb(lin @ DEUTERANOPIA.T)).astype(np.uint8)
