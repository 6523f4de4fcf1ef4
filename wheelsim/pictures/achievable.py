"""The achievable twists as a PNG: the u-v slice (r = 0) and the u-r slice (v = 0) side by side.

Drawn by ``wheelsim info ROBOT --png FILE`` for a robot with max_speed limits, next to the
layout picture (FILE's name with ``-limits``). matplotlib is imported inside the function.
Colours as :mod:`colours`: the achievable set in blue (motion), marks in black ink.
The u-r panel shows r with its length scaled by the robot's characteristic length L, so
1 rad/s is drawn as long as L m/s: a layout that turns weakly (the seed's mecanum) reads
as a tall, thin set next to one that turns well, instead of every rhombus filling its box.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..kinematics.limits import Extent, TwistSet, slice_polygon
from ..model.robot import Robot
from ..output.atomic import atomic_file
from . import colours as C
from .plot import DPI, PATH, new_figure, rgb


def limits_png_path(layout_png: str) -> str:
    """``out/robot.png`` -> ``out/robot-limits.png``."""
    root, ext = os.path.splitext(layout_png)
    return f"{root}-limits{ext or '.png'}"


def write_limits_png(robot: Robot, ts: TwistSet, ext: Extent, path: str | os.PathLike[str], *,
                     length: float, size: tuple[int, int] = (1100, 560)) -> None:
    """Write the two slices of the achievable twist set to ``path`` (atomically).

    Filled polygons are the slices (exact vertices for a polytope); dots on the axes are the
    pure motions each alone; the arrow in the u-v panel is the fastest translation.
    """
    fig = new_figure(size)
    panels = [((0, 1), "u-v slice (r = 0): translations", "v [m/s]  (left)", 1.0),
              ((0, 2), f"u-r slice (v = 0); r drawn at L = {length:.3g} m per rad/s", "r [rad/s]  (counter-clockwise)",
               length)]
    for i, (axes, title, ylabel, aspect) in enumerate(panels):
        ax = fig.add_axes((0.08 + 0.5 * i, 0.12, 0.39, 0.74))
        poly = slice_polygon(ts, axes)
        ax.axhline(0.0, color="0.6", linewidth=0.8, zorder=0)
        ax.axvline(0.0, color="0.6", linewidth=0.8, zorder=0)
        if poly is None:
            ax.text(0.5, 0.5, "unbounded: some wheel has no max_speed", transform=ax.transAxes, ha="center")
            reach = 1.0
        else:
            if len(poly) >= 3:
                ax.fill(poly[:, 0], poly[:, 1], color=rgb(PATH), alpha=0.25, zorder=1)
                closed = np.vstack([poly, poly[:1]])
                ax.plot(closed[:, 0], closed[:, 1], color=rgb(PATH), linewidth=1.6, zorder=2)
            elif len(poly) == 2:
                ax.plot(poly[:, 0], poly[:, 1], color=rgb(PATH), linewidth=3.0, zorder=2,
                        solid_capstyle="butt")
            reach = float(np.max(np.abs(poly))) if len(poly) else 1.0
        names = ("u", "v", "r")
        pts = []
        for j in axes:
            lo, hi = ext.pure[names[j]]
            for value in (lo, hi):
                if math.isfinite(value) and value != 0.0:
                    p = [0.0, 0.0]
                    p[axes.index(j)] = value
                    pts.append(p)
        if pts:
            q = np.array(pts)
            ax.plot(q[:, 0], q[:, 1], "o", color=rgb(C.INK), markersize=5, zorder=3, label="each motion alone")
            ax.legend(fontsize=8, loc="best", framealpha=0.85)
        if i == 0 and ext.fastest is not None and ext.fastest_speed > 0:
            ax.annotate("", xy=ext.fastest, xytext=(0, 0), zorder=4,
                        arrowprops={"arrowstyle": "-|>", "color": rgb(C.INK), "linewidth": 1.6})
            ax.annotate(f"fastest {ext.fastest_speed:.3g} m/s", ext.fastest, xytext=(4, 4),
                        textcoords="offset points", fontsize=8, color=rgb(C.INK))
        reach = reach if reach > 0 else 1.0
        ax.set_xlim(-1.2 * reach if i == 0 else -1.2 * max(abs(ext.pure["u"][0]), ext.pure["u"][1], 1e-9),
                    1.2 * reach if i == 0 else 1.2 * max(abs(ext.pure["u"][0]), ext.pure["u"][1], 1e-9))
        if i == 0:
            ax.set_ylim(-1.2 * reach, 1.2 * reach)
        else:
            r_reach = float(np.max(np.abs(poly[:, 1]))) if poly is not None and len(poly) else 1.0
            ax.set_ylim(-1.2 * (r_reach or 1.0), 1.2 * (r_reach or 1.0))
        ax.set_aspect(aspect, adjustable="box")
        ax.set_xlabel("u [m/s]  (forward)", fontsize=9)
        ax.set_ylabel(ylabel, fontsize=9)
        ax.set_title(title, fontsize=9)
        ax.grid(True, color="0.9", linewidth=0.8)
        ax.tick_params(labelsize=8)
    fig.suptitle(f"{robot.name}: twists its wheels make within max_speed", fontsize=11)
    with atomic_file(os.fspath(path), "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
