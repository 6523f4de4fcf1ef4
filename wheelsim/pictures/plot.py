"""The PNG: where the robot went, how it was turned, and what each wheel did.

Left panel: the path in the ground frame with the robot's footprint (body and wheels to
scale) at the start, at the end and as faint ghosts along the way, heading marks, equal
axes in metres. Right panels: the wheel speeds (rad/s) and the body twist (u, v in m/s,
r in rad/s) against time.

matplotlib is imported inside the functions (Agg canvas, no pyplot, no global state), so
importing this module costs nothing and ``wheelsim matrix`` never loads matplotlib.
Output is deterministic: no date or version in the file.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import OptionError
from ..model.robot import Robot
from ..output.atomic import atomic_file
from ..simulation.trajectory import Trajectory
from . import draw

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

DPI = 100
GHOSTS = 5
"""Faint footprints drawn between the start and the end of the path in the PNG."""
X_LABEL = "x [m]  (ground frame, east)"
Y_LABEL = "y [m]  (north)"
"""REP-103 ground frame names: x east, y north, yaw counter-clockwise from x."""

# Colours (RGB 0-255) shared with the GIF so both pictures read the same way.
PATH = (31, 119, 180)
BODY_FILL = (176, 196, 222)
BODY_EDGE = (40, 60, 90)
HEADING = (255, 127, 14)
SPIN_FORWARD = (44, 160, 44)
SPIN_BACKWARD = (214, 39, 40)
SPIN_NONE = (127, 127, 127)
SKID = (230, 0, 180)
"""Outline of a wheel that slides sideways (a skid-steer turning, a car asked to strafe)."""
STRIPE = (25, 25, 25)
GHOST = (150, 150, 150)
LINESTYLES = ("-", "--", ":", "-.")
"""Wheels with equal speeds (a strafe) would hide each other's lines; styles keep all visible."""


def rgb(c: tuple[int, int, int]) -> tuple[float, float, float]:
    """0-255 RGB -> matplotlib's 0-1 floats."""
    return (c[0] / 255.0, c[1] / 255.0, c[2] / 255.0)


def check_size(size: tuple[int, int], option: str, minimum: int = 120, maximum: int = 4096) -> tuple[int, int]:
    """A picture size (width, height) in pixels, refused outside [minimum, maximum]."""
    try:
        w, h = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise OptionError(f"size {size!r} is not two whole numbers", source=option, hint="e.g. 480,480") from None
    if w != size[0] or h != size[1] or not (minimum <= w <= maximum and minimum <= h <= maximum):
        raise OptionError(f"size {size[0]}x{size[1]} is outside {minimum}..{maximum} pixels", source=option)
    return w, h


def new_figure(size: tuple[int, int]) -> Any:
    """A matplotlib Figure of ``size`` pixels on an Agg canvas (no pyplot, no GUI backend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def path_axes(ax: Axes, traj: Trajectory, limits: tuple[float, float, float, float], *,
              faint: bool = False, fontsize: float = 9.0) -> None:
    """Draw what the PNG and the GIF share in the path panel: grid, REP-103 labels, the path.

    ``limits`` (xmin, xmax, ymin, ymax) in m are applied as given: the caller made them
    equal-scale for the axes' shape, so aspect stays 'auto' and matplotlib moves nothing.
    """
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_xlabel(X_LABEL, fontsize=fontsize)
    ax.set_ylabel(Y_LABEL, fontsize=fontsize)
    ax.tick_params(labelsize=fontsize * 0.85)
    ax.grid(True, color="0.88", linewidth=0.8)
    ax.set_axisbelow(True)
    xy = traj.pose[:, :2]
    ax.plot(xy[:, 0], xy[:, 1], color=rgb(PATH), linewidth=1.0 if faint else 1.6,
            alpha=0.35 if faint else 1.0, linestyle="--" if faint else "-", zorder=1)
    ax.plot([xy[0, 0]], [xy[0, 1]], marker="o", markersize=4, color=rgb(PATH), zorder=1)


def _draw_footprint(ax: Axes, fp: draw.Footprint, pose: np.ndarray, *, theta: np.ndarray | None,
                    signs: np.ndarray | None, alpha: float, wheel_colours: list[Any] | None, zorder: float) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    body = draw.to_world(fp.body, pose)
    wheels = draw.to_world(draw.wheel_polygons(fp, theta), pose)
    ghost = wheel_colours is None
    ax.add_collection(PolyCollection([body], facecolors=[rgb(GHOST if ghost else BODY_FILL)],
                                     edgecolors=[rgb(GHOST if ghost else BODY_EDGE)], linewidths=0.8,
                                     alpha=alpha, zorder=zorder))
    wc = [rgb(SPIN_NONE)] * fp.n if ghost else wheel_colours
    ax.add_collection(PolyCollection(list(wheels), facecolors=wc, edgecolors=[rgb(STRIPE)] * fp.n,
                                     linewidths=0.6, alpha=alpha, zorder=zorder + 0.1))
    stripes = draw.to_world(draw.wheel_stripes(fp, theta), pose).reshape(-1, 2, 2)
    stripes = stripes[np.isfinite(stripes).all(axis=(1, 2))]
    if len(stripes):
        ax.add_collection(LineCollection(list(stripes), colors=[rgb(STRIPE)], linewidths=0.5,
                                         alpha=alpha, zorder=zorder + 0.2))
    ax.add_collection(PolyCollection([draw.to_world(fp.heading, pose)], facecolors=[rgb(HEADING)],
                                     edgecolors="none", alpha=alpha, zorder=zorder + 0.3))
    if signs is not None:
        arrows = draw.to_world(draw.spin_arrows(fp, signs, theta), pose)
        keep = np.isfinite(arrows).all(axis=(1, 2))
        colours = [rgb(SPIN_FORWARD if s > 0 else SPIN_BACKWARD) for s in signs[keep]]
        if keep.any():
            ax.add_collection(PolyCollection(list(arrows[keep]), facecolors=colours, edgecolors="none",
                                             alpha=alpha, zorder=zorder + 0.4))


def figure_png(traj: Trajectory, robot: Robot, size: tuple[int, int] = (1280, 640),
               theta: np.ndarray | None = None, path: np.ndarray | None = None) -> Any:
    """The PNG's matplotlib Figure (for callers that want to add to it before saving).

    ``theta`` optionally gives per-state wheel angles (N+1, n) in radians (steering).
    ``path`` optionally gives a path (P, 2) in m to draw under the trail (``wheelsim follow``).
    """
    fp = draw.footprint(robot)
    n_states = len(traj.t)
    angles = draw.trajectory_angles(robot, fp, traj) if theta is None else draw.path_angles(robot, fp, traj.twist, theta)
    signs = draw.wheel_signs(fp, traj.wheels, traj.omega)
    fig = new_figure(size)
    # Path panel on the left, square-ish; two time panels stacked on the right.
    grid = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.05], left=0.07, right=0.93, bottom=0.09,
                            top=0.90, wspace=0.28, hspace=0.42)
    ax = fig.add_subplot(grid[:, 0])
    # The gridspec fixes the axes' box (no layout engine), so its shape is known before drawing.
    pos = ax.get_position()
    box = draw.extent(fp, traj.pose, angles)
    if path is not None:  # the asked path stays in view even where the robot did not get
        box = (min(box[0], float(path[:, 0].min())), max(box[1], float(path[:, 0].max())),
               min(box[2], float(path[:, 1].min())), max(box[3], float(path[:, 1].max())))
    limits = draw.equal_limits(box, (pos.width * size[0]) / (pos.height * size[1]), minimum=4 * fp.size / 3)
    path_axes(ax, traj, limits)
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], color="0.55", linewidth=3.0, alpha=0.45, zorder=0.5, label="path asked")
    ax.set_title("path (footprint to scale; start, ghosts, end)", fontsize=9)

    import matplotlib as mpl

    cycle = [c["color"] for c in mpl.rcParams["axes.prop_cycle"]]
    wheel_colours = [cycle[i % len(cycle)] for i in range(fp.n)]
    # Ghosts and heading marks only where the robot has moved clear of itself: a path shorter
    # than the robot would just stack them into a dark smudge.
    steps = np.diff(traj.pose, axis=0)
    travel = float(np.sum(np.hypot(steps[:, 0], steps[:, 1])) + np.sum(np.abs(steps[:, 2])) * fp.size / 2)
    clear = int(np.clip(np.floor(travel / fp.size), 0, GHOSTS))
    ghosts = np.unique(np.round(np.linspace(0, n_states - 1, clear + 2)).astype(int))[1:-1] if clear else []
    for k in ghosts:
        _draw_footprint(ax, fp, traj.pose[k], theta=angles[k], signs=None, alpha=0.3, wheel_colours=None, zorder=2)
    _draw_footprint(ax, fp, traj.pose[0], theta=angles[0], signs=None, alpha=0.55, wheel_colours=None, zorder=3)
    _draw_footprint(ax, fp, traj.pose[-1], theta=angles[-1], signs=signs[-1], alpha=1.0,
                    wheel_colours=wheel_colours, zorder=4)
    # Heading marks along the path: short arrows in the direction the body faces.
    n_marks = int(np.clip(np.floor(2 * travel / fp.size), 0, 12))
    if n_marks >= 2:
        marks = np.unique(np.round(np.linspace(0, n_states - 1, n_marks + 1)).astype(int))
        length = 0.3 * fp.size
        psi = traj.pose[marks, 2]
        ax.quiver(traj.pose[marks, 0], traj.pose[marks, 1], np.cos(psi) * length, np.sin(psi) * length,
                  angles="xy", scale_units="xy", scale=1.0, color=rgb(HEADING), width=0.004, zorder=5)
    ax.annotate("start", traj.pose[0, :2], xytext=(-6, -10), textcoords="offset points", fontsize=8,
                ha="right", color="0.3", zorder=6)

    t = traj.t
    ws = fig.add_subplot(grid[0, 1])
    col = {name: j for j, name in enumerate(traj.wheels)}
    for i, name in enumerate(fp.names):
        if name in col:
            ws.plot(t, traj.omega[:, col[name]], color=wheel_colours[i], linewidth=1.4,
                    label=f"{i} {name}", drawstyle="steps-post", linestyle=LINESTYLES[i % len(LINESTYLES)])
    ws.set_title("wheel speeds", fontsize=9)
    ws.set_ylabel("omega [rad/s]", fontsize=9)
    ws.set_xlabel("t [s]", fontsize=9)
    _time_axes(ws, t)
    if traj.wheels:
        ws.legend(fontsize=7, loc="best", ncol=2 if len(traj.wheels) > 3 else 1, framealpha=0.8)

    tw = fig.add_subplot(grid[1, 1], sharex=ws)
    tw.plot(t, traj.twist[:, 0], color="tab:blue", linewidth=1.4, label="u forward [m/s]", drawstyle="steps-post")
    tw.plot(t, traj.twist[:, 1], color="tab:orange", linewidth=1.4, label="v left [m/s]", drawstyle="steps-post")
    tw.set_ylabel("u, v [m/s]", fontsize=9)
    tw.set_xlabel("t [s]", fontsize=9)
    tw.set_title("body twist", fontsize=9)
    _time_axes(tw, t)
    yaw = tw.twinx()
    yaw.plot(t, traj.twist[:, 2], color="tab:green", linewidth=1.4, linestyle="--", label="r yaw [rad/s]",
             drawstyle="steps-post")
    yaw.set_ylabel("r [rad/s]", fontsize=9)
    yaw.tick_params(labelsize=8)
    _align_zero(tw, yaw, traj.twist[:, 2])
    lines = tw.get_lines() + yaw.get_lines()
    tw.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="best", framealpha=0.8)

    x, y, psi_end = traj.pose[-1]
    fig.suptitle(f"{robot.name}: {traj.duration:g} s, final pose x = {_fixed(x, 3)} m, y = {_fixed(y, 3)} m, "
                 f"psi = {_fixed(np.degrees(psi_end), 1)} deg", fontsize=11)
    return fig


def _fixed(value: float, digits: int) -> str:
    """``value`` to ``digits`` decimals without a minus sign on a rounded zero ("-0.000")."""
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _time_axes(ax: Axes, t: np.ndarray) -> None:
    ax.grid(True, color="0.9", linewidth=0.8)
    ax.tick_params(labelsize=8)
    if len(t) > 1 and t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    values = np.concatenate([np.asarray(ln.get_ydata(), float) for ln in ax.get_lines()] or [np.zeros(1)])
    _pad_limits(ax, values)


def _pad_limits(ax: Axes, values: np.ndarray) -> None:
    """y limits that show constant lines clearly instead of matplotlib's 1e-16 zoom."""
    values = values[np.isfinite(values)] if values.size else np.zeros(1)
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 0.0)
    lo, hi = min(lo, 0.0), max(hi, 0.0)  # zero stays in view: a speed's sign matters
    span = max(hi - lo, 0.1)
    ax.set_ylim(lo - 0.12 * span, hi + 0.12 * span)


NOISE = 1e-9  # |value| below this on a twist panel is rounding noise


def _align_zero(left: Axes, right: Axes, values: np.ndarray) -> None:
    """Scale the right axis so both zero lines are one line and both data sets fill the panel.

    The right values are mapped onto the left scale by the ratio of the largest magnitudes,
    the left limits are padded around both, and the right limits are the left ones scaled back.
    """
    lvals = np.concatenate([np.asarray(ln.get_ydata(), float) for ln in left.get_lines()] or [np.zeros(1)])
    lvals, values = lvals[np.isfinite(lvals)], values[np.isfinite(values)]
    lmax = float(np.max(np.abs(lvals))) if lvals.size else 0.0
    rmax = float(np.max(np.abs(values))) if values.size else 0.0
    # rounding noise (r ~ 1e-16 from pinv on a straight run) is zero, not a scale to blow up
    lmax, rmax = (0.0 if m < NOISE else m for m in (lmax, rmax))
    if lmax > 0 and rmax > 0:
        k = rmax / lmax
    elif rmax > 0:
        k = rmax / 0.1  # no translation: the left scale is _pad_limits' +-0.1 default
    else:
        k = 1.0
    _pad_limits(left, np.concatenate([lvals, values / k]))
    lo, hi = left.get_ylim()
    right.set_ylim(lo * k, hi * k)


def write_png(traj: Trajectory, robot: Robot, path: str | os.PathLike[str], *,
              size: tuple[int, int] = (1280, 640), theta: np.ndarray | None = None,
              follow_path: np.ndarray | None = None) -> None:
    """Write the PNG of a run to ``path`` atomically (temporary file beside it, then rename).

    Args:
        traj: the run (t, pose, twist, omega of its driven wheels).
        robot: the robot that made it (shapes and wheel names).
        path: target file; its directory must exist and be writable (else OutputError).
        size: (width, height) in pixels.
        theta: optional per-state wheel angles (N+1, n), radians, for steered wheels.
        follow_path: optional path (P, 2), m, drawn under the trail (``wheelsim follow``).
    """
    size = check_size(size, "--png-size")
    fig = figure_png(traj, robot, size, theta, follow_path)
    with atomic_file(os.fspath(path), "wb") as f:
        # No Software/date chunks: the same run gives the same bytes.
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})


def write_layout_png(robot: Robot, path: str | os.PathLike[str], *, size: tuple[int, int] = (640, 640)) -> None:
    """Write the robot's layout seen from above (for ``wheelsim info ROBOT --png FILE``), atomically.

    Body frame B drawn with x (forward) to the right and y (left) up. Each wheel
    to scale at (dx, dy, theta) with its roller stripes, its number and name (file order =
    matrix rows = --omega order), and an arrow for the direction its contact patch pushes the
    body when it spins forward (positive omega): along x_c + tan(phi) y_c for rollers (the
    direction of its row of M), along x_c for fixed and steered wheels. Castors push nothing.
    """
    from matplotlib.collections import LineCollection, PolyCollection

    size = check_size(size, "--png-size")
    fp = draw.footprint(robot)
    fig = new_figure(size)
    ax = fig.add_axes((0.12, 0.1, 0.84, 0.8))
    pos = ax.get_position()
    reach = float(np.max(np.abs(draw.outline_points(fp)))) * 1.6
    limits = draw.equal_limits((-reach, reach, -reach, reach), (pos.width * size[0]) / (pos.height * size[1]),
                               margin=0.02, minimum=0.0)
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_xlabel("x_B [m]  (forward)", fontsize=9)
    ax.set_ylabel("y_B [m]  (left)", fontsize=9)
    ax.grid(True, color="0.9", linewidth=0.8)
    ax.set_axisbelow(True)
    ax.add_collection(PolyCollection([fp.body], facecolors=[rgb(BODY_FILL)], edgecolors=[rgb(BODY_EDGE)], linewidths=1.0))
    ax.add_collection(PolyCollection([fp.heading], facecolors=[rgb(HEADING)], edgecolors="none"))
    import matplotlib as mpl

    cycle = [c["color"] for c in mpl.rcParams["axes.prop_cycle"]]
    ax.add_collection(PolyCollection(list(draw.wheel_polygons(fp)), facecolors=[cycle[i % len(cycle)] for i in range(fp.n)],
                                     edgecolors=[rgb(STRIPE)] * fp.n, linewidths=0.8, alpha=0.9))
    stripes = draw.wheel_stripes(fp).reshape(-1, 2, 2)
    stripes = stripes[np.isfinite(stripes).all(axis=(1, 2))]
    if len(stripes):
        ax.add_collection(LineCollection(list(stripes), colors=[rgb(STRIPE)], linewidths=0.7))
    w = robot.arrays()
    length = 0.45 * reach
    for i, name in enumerate(fp.names):
        cx, cy = fp.centre[i]
        if fp.kind[i] != "castor" and fp.driven[i]:
            local = np.array([1.0, np.tan(w.phi[i]) if fp.kind[i] == "roller" else 0.0])
            c, s = np.cos(fp.theta[i]), np.sin(fp.theta[i])
            push = np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])
            push = push / np.linalg.norm(push) * length
            ax.annotate("", xy=(cx + push[0], cy + push[1]), xytext=(cx, cy),
                        arrowprops={"arrowstyle": "-|>", "color": rgb(SPIN_FORWARD), "linewidth": 1.6}, zorder=5)
        out = np.array([cx, cy]) / (np.hypot(cx, cy) or 1.0)
        ax.annotate(f"{i} {name}\n({fp.kind[i]}{'' if fp.driven[i] else ', free'})", (cx, cy),
                    xytext=(cx + out[0] * 0.35 * reach, cy + out[1] * 0.35 * reach - 0.12 * reach),
                    fontsize=8, ha="center", va="center", color="0.15", zorder=6)
    ax.annotate("", xy=(0.3 * reach, 0), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "0.3"})
    ax.annotate("", xy=(0, 0.3 * reach), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "0.3"})
    ax.set_title(f"{robot.name}: wheels in file order; green arrows: push on the body for omega > 0", fontsize=9)
    with atomic_file(os.fspath(path), "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
