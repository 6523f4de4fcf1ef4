"""The PNG: where the robot went, how it was turned, and what each wheel did.

Left panel: the path in the ground frame with the robot's footprint (body and wheels to
scale) at the start, at the end and as faint ghosts along the way, heading marks, equal
axes in metres. Right panels, sharing the time axis: the wheel speeds (rad/s), the body
velocity u, v (m/s), the yaw rate r (rad/s, its own panel so it never hides u or v) and, for
robots with steered wheels or castors, their angles (deg).

Colours follow :mod:`colours` (one meaning each). Fonts, margins and line widths follow the
picture's size. What is drawn is decimated first (:mod:`decimate`): the path to a pixel (a
retraced lap drawn once), the panels to a few points per pixel column, so the cost does not
grow with the run's length.

matplotlib is imported inside the functions (Agg canvas, no pyplot, no global state), so
importing this module costs nothing and ``wheelsim matrix`` never loads matplotlib.
Output is deterministic: no date or version in the file.
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import OptionError, OutputError
from ..model.robot import Robot, WheelKind
from ..output.atomic import atomic_file
from ..simulation.trajectory import Trajectory
from . import colours as C
from . import decimate, draw

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

DPI = 100
GHOSTS = 5
"""Faint footprints drawn between the start and the end of the path in the PNG."""
X_LABEL = "x [m]  (ground frame, east)"
Y_LABEL = "y [m]  (north)"
"""REP-103 ground frame names: x east, y north, yaw counter-clockwise from x."""
MAX_COORD = 1e12
"""Poses farther than this (m) from the origin are refused: no picture can show a robot there."""
MIN_WHEEL_PX = 7.0
"""Wheels shorter than this on screen are drawn enlarged to it (and the picture says so)."""
PATH_TOL_PX = 0.5
"""Each stretch of the drawn path stays within this many pixels of the full one (what a
retraced lap adds is dropped within 1 px in all: decimate.path_pieces)."""
SKID_TOL = draw.SKID
NARROW_TYRE_PX = 6.0
"""Tyres narrower than this are drawn without stripes or paper edge, with a slim spin arrow."""
REFERENCE_WIDTH = 3.0
"""Points: how wide the path asked for (``follow``) is drawn under the trail, at scale 1."""

# Kept for callers of the old names; every colour comes from colours.py.
PATH = C.MOTION
BODY_FILL = C.BODY_FILL
BODY_EDGE = C.BODY_EDGE
HEADING = C.HEADING
SKID = C.SLIP
STRIPE = C.STRIPE
GHOST = C.GHOST
LINESTYLES = C.LINESTYLES
rgb = C.mpl


def check_size(size: tuple[int, int], option: str, minimum: int = 120, maximum: int = 4096) -> tuple[int, int]:
    """A picture size (width, height) in pixels, refused outside [minimum, maximum]."""
    try:
        w, h = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise OptionError(f"size {size!r} is not two whole numbers", source=option, hint="e.g. 480,480") from None
    if w != size[0] or h != size[1] or not (minimum <= w <= maximum and minimum <= h <= maximum):
        raise OptionError(f"size {size[0]}x{size[1]} is outside {minimum}..{maximum} pixels", source=option)
    return w, h


def check_extension(path: str | os.PathLike[str], ext: str, option: str) -> str:
    """Refuse a picture path whose extension names another format (``--png out.jpg``).

    A path without an extension is taken as it is; ``ext`` is e.g. ".png" (case ignored).
    """
    text = os.fspath(path)
    given = os.path.splitext(text)[1]
    if given and given.lower() != ext:
        raise OptionError(f"{text!r} ends in {given} but this writes {ext[1:].upper()} bytes", source=option,
                          hint=f"give a path ending in {ext}")
    return text


UNDRAWABLE = "cannot draw the run"
"""How the message of a run no picture can show begins (``run`` and ``follow`` add how to skip them)."""


def check_picture_inputs(traj: Trajectory, robot: Robot, theta: np.ndarray | None = None,
                         reference: np.ndarray | None = None) -> np.ndarray | None:
    """Refuse (OptionError naming ``traj``, ``robot``, ``theta`` or ``reference``) what a picture
    cannot draw: something that is not a Trajectory or a Robot, a run whose wheels the robot does
    not have, wheel angles that are not (N+1, n) numbers, or a reference path that is not (P, 2+)
    finite numbers in m. Returns the reference as a float array (or None)."""
    from ..model.arrays import real_array

    if not isinstance(traj, Trajectory):
        raise OptionError(f"expected a Trajectory (what simulate returns), got {type(traj).__name__}", source="traj")
    if not isinstance(robot, Robot):
        raise OptionError(f"expected a Robot, got {type(robot).__name__}", source="robot",
                          hint="load it with wheelsim.load_robot(path)")
    names = set(robot.wheel_names)
    run_wheels = list(traj.wheels) + list(traj.steer_wheels or ()) + list(traj.castor_wheels or ())
    missing = [w for w in run_wheels if w not in names]
    if missing:
        raise OptionError(f"the run (robot {traj.robot!r}) has wheel {missing[0]!r}, which robot "
                          f"{robot.name!r} does not have", source="robot",
                          hint="draw a run with the robot that made it")
    if theta is not None:
        angles = real_array(theta, "theta", "wheel angles (rad), one row per state and one column per wheel")
        if angles.shape != (len(traj.t), len(robot.wheels)) or not np.all(np.isfinite(angles)):
            raise OptionError(f"expected ({len(traj.t)}, {len(robot.wheels)}) finite wheel angles (rad), got shape "
                              f"{angles.shape}", source="theta")
    if reference is None:
        return None
    path = real_array(reference, "reference", "a path of (x, y) points in m, shape (P, 2)")
    if path.ndim != 2 or path.shape[1] < 2 or not np.all(np.isfinite(path[:, :2])):
        raise OptionError(f"expected (P, 2) finite points (x, y) in m, got shape {path.shape}", source="reference")
    return path


def check_drawable(traj: Trajectory, path: str | os.PathLike[str] | None = None) -> None:
    """Refuse a run no picture can show: non-finite poses, or poses beyond :data:`MAX_COORD` m (OutputError).

    The error names no file: the CLI writes pictures through temporary files, and the fault
    is the run's, whichever picture meets it first. ``path`` is accepted for callers' symmetry.
    """
    pose = traj.pose
    if pose.ndim != 2:
        raise OutputError(f"a picture draws one robot's run, and this is the run of a batch of {pose.shape[0]}",
                          hint="draw one member: traj.member(i)")
    if pose.size == 0:
        raise OutputError("the run has no poses to draw")
    # chunked, so a long run's check costs no copy of the whole pose array
    for start in range(0, len(pose), decimate.CHUNK):
        part = pose[start: start + decimate.CHUNK]
        low, high = float(part.min()), float(part.max())  # NaN if any is
        if max(-low, high) <= MAX_COORD:
            continue  # the usual case, in two passes: everything finite and near enough
        if not np.all(np.isfinite(part)):
            k = start + int(np.flatnonzero(~np.all(np.isfinite(part), axis=1))[0])
            raise OutputError(f"{UNDRAWABLE}: the pose at t = {traj.t[k]:g} s is not finite "
                              f"({', '.join(f'{v:g}' for v in pose[k])})")
        far = np.abs(part[:, :2]) > MAX_COORD
        if far.any():
            k = start + int(np.flatnonzero(far.any(axis=1))[0])
            raise OutputError(f"{UNDRAWABLE}: it reaches x = {pose[k, 0]:.3g} m, y = {pose[k, 1]:.3g} m, "
                              f"and a picture cannot show a robot beyond {MAX_COORD:g} m from the origin")


def new_figure(size: tuple[int, int]) -> Any:
    """A matplotlib Figure of ``size`` pixels on an Agg canvas (no pyplot, no GUI backend)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def font_scale(size: tuple[int, int], base: tuple[int, int]) -> float:
    """How much larger than at ``base`` size fonts and lines are drawn (0.55 .. 3)."""
    return float(np.clip(min(size[0] / base[0], size[1] / base[1]), 0.55, 3.0))


def em_px(fontsize: float) -> float:
    """A font size in points -> pixels at :data:`DPI`."""
    return fontsize * DPI / 72.0


def path_rows(traj: Trajectory, limits: tuple[float, float, float, float],
              box_px: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Rows of the path to draw in an axes of ``box_px`` pixels showing ``limits``, and the
    segments between them not drawn (a retraced lap): :func:`decimate.path_pieces`, within 1 px."""
    scale = box_px[0] / (limits[1] - limits[0])
    return decimate.path_pieces(traj.pose[:, :2], scale, PATH_TOL_PX, limits)


def broken_line(xy: np.ndarray, breaks: np.ndarray | None) -> np.ndarray:
    """Points (M, 2) with a NaN row after every segment start whose segment is not drawn (matplotlib lifts the pen)."""
    if breaks is None or not breaks.any():
        return xy
    at = np.flatnonzero(breaks) + 1
    return np.insert(np.asarray(xy, float), at, np.nan, axis=0)


def path_axes(ax: Axes, traj: Trajectory, limits: tuple[float, float, float, float], *,
              faint: bool = False, fontsize: float = 9.0, rows: np.ndarray | None = None, lw: float = 1.0,
              breaks: np.ndarray | None = None) -> None:
    """Draw what the PNG and the GIF share in the path panel: grid, REP-103 labels, the path.

    ``limits`` (xmin, xmax, ymin, ymax) in m are applied as given: the caller made them
    equal-scale for the axes' shape, so aspect stays 'auto' and matplotlib moves nothing.
    ``rows`` are the path's rows to draw (decimated; default all); ``breaks`` (len(rows) - 1,)
    marks the segments between them not to draw (:func:`path_rows`).
    """
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_xlabel(X_LABEL, fontsize=fontsize)
    ax.set_ylabel(Y_LABEL, fontsize=fontsize)
    ax.tick_params(labelsize=fontsize * 0.85, width=0.8 * lw, length=3.5 * lw)
    ax.grid(True, color=C.mpl(C.GRID), linewidth=0.8 * lw)
    ax.set_axisbelow(True)
    for spine in ax.spines.values():
        spine.set_linewidth(0.8 * lw)
    xy = traj.pose[:, :2] if rows is None else traj.pose[rows, :2]
    line = broken_line(xy, breaks)
    ax.plot(line[:, 0], line[:, 1], color=C.mpl(C.MOTION), linewidth=(1.0 if faint else 1.6) * lw,
            alpha=0.45 if faint else 1.0, linestyle="--" if faint else "-", zorder=1)
    ax.plot([xy[0, 0]], [xy[0, 1]], marker="o", markersize=4 * lw, color=C.mpl(C.MOTION), zorder=1)


def include_path(box: tuple[float, float, float, float],
                 path: np.ndarray | None) -> tuple[float, float, float, float]:
    """The extent ``box`` (xmin, xmax, ymin, ymax, m) grown to hold ``path`` (P, 2+): a path
    asked for stays in view even where the robot did not get."""
    if path is None or not len(path):
        return box
    xy = np.asarray(path, float)[:, :2]
    return (min(box[0], float(np.min(xy[:, 0]))), max(box[1], float(np.max(xy[:, 0]))),
            min(box[2], float(np.min(xy[:, 1]))), max(box[3], float(np.max(xy[:, 1]))))


def reference_line(ax: Axes, path: np.ndarray | None, limits: tuple[float, float, float, float],
                   width_px: float, lw: float) -> None:
    """The path asked for (``follow``): wide, pale grey, under everything, decimated to half a pixel.

    ``limits`` are the axes' (m), ``width_px`` their width in pixels.
    """
    if path is None or not len(path):
        return
    asked = np.asarray(path, float)[:, :2]
    keep = decimate.path_rows(asked * (width_px / (limits[1] - limits[0])), PATH_TOL_PX)
    ax.plot(asked[keep, 0], asked[keep, 1], color=C.mpl(C.GHOST), linewidth=REFERENCE_WIDTH * lw, zorder=0.5,
            solid_capstyle="round", solid_joinstyle="round", label="path asked for")


def _draw_footprint(ax: Axes, fp: draw.Footprint, pose: np.ndarray, *, theta: np.ndarray | None,
                    signs: np.ndarray | None, skid: np.ndarray | None, style: str, zorder: float, lw: float,
                    narrow: bool = False) -> None:
    """One footprint: style 'end' (full ink), 'start' (pale, or outline only) or 'ghost'.

    ``narrow``: the tyres are a few pixels wide: no stripes, no paper edge, a slim spin arrow
    (as the GIF draws them), so they still read as dark tyres.
    """
    from matplotlib.collections import LineCollection, PolyCollection

    body = draw.to_world(fp.body, pose)
    wheels = draw.to_world(draw.wheel_polygons(fp, theta), pose)
    if style == "end":
        fill, edge, alpha = C.BODY_FILL, C.BODY_EDGE, 1.0
        tyres = [C.mpl(C.WHEEL if d else C.WHEEL_FREE) for d in fp.driven]
    elif style == "start":
        fill, edge, alpha = C.PAPER, C.MUTED, 0.9
        tyres = [C.mpl(C.GHOST)] * fp.n
    else:
        fill, edge, alpha = C.GHOST, C.GHOST, 0.35
        tyres = [C.mpl(C.GHOST)] * fp.n
    dashed = "--" if style == "start" else "-"
    # the start is an outline only: the path and the end footprint stay visible through it
    ax.add_collection(PolyCollection([body], facecolors=["none" if style == "start" else C.mpl(fill)],
                                     edgecolors=[C.mpl(edge)], linewidths=0.9 * lw,
                                     linestyles=dashed, alpha=alpha, zorder=zorder))
    # tyres that touch (the seed's mecanum) stay apart by a thin paper-white edge
    edges = [C.mpl(C.SLIP) if skid is not None and skid[i] else tyres[i] if narrow
             else C.mpl(C.PAPER if style == "end" else C.GHOST) for i in range(fp.n)]
    widths = [2.2 * lw if skid is not None and skid[i] else 0.6 * lw for i in range(fp.n)]
    ax.add_collection(PolyCollection(list(wheels), facecolors=tyres, edgecolors=edges, linewidths=widths,
                                     alpha=alpha, zorder=zorder + 0.1))
    if style == "end":
        stripes = draw.to_world(draw.wheel_stripes(fp, theta), pose).reshape(-1, 2, 2)
        stripes = stripes[np.isfinite(stripes).all(axis=(1, 2))]
        if len(stripes) and not narrow:
            ax.add_collection(LineCollection(list(stripes), colors=[C.mpl(C.STRIPE)], linewidths=0.5 * lw,
                                             zorder=zorder + 0.2))
        if signs is not None:
            arrows = draw.to_world(draw.spin_arrows(fp, signs, theta, spread=0.35 if narrow else 0.7), pose)
            keep = np.isfinite(arrows).all(axis=(1, 2))
            if keep.any():
                ax.add_collection(PolyCollection(list(arrows[keep]), facecolors=[C.mpl(C.SPIN)], edgecolors="none",
                                                 zorder=zorder + 0.4))
    ax.add_collection(PolyCollection([draw.to_world(fp.heading, pose)],
                                     facecolors=[C.mpl(C.HEADING if style == "end" else C.GHOST if style == "ghost"
                                                       else C.MUTED)],
                                     edgecolors="none", alpha=alpha, zorder=zorder + 0.3))


def _travel(pose: np.ndarray, size: float, enough: float = math.inf) -> float:
    """Path length plus heading change times half the robot's size (m), in chunks; stops
    counting once past ``enough`` (what decides the ghosts and marks needs no more)."""
    total = 0.0
    for start in range(0, len(pose) - 1, decimate.CHUNK):
        d = np.diff(pose[start: start + decimate.CHUNK + 1], axis=0)
        total += float(np.sum(np.hypot(d[:, 0], d[:, 1])) + np.sum(np.abs(d[:, 2])) * size / 2)
        if total > enough:
            break
    return total


def _boxes_overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def _bbox(points: np.ndarray) -> tuple[float, float, float, float]:
    p = points.reshape(-1, 2)
    p = p[np.isfinite(p).all(axis=1)]
    return float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()), float(p[:, 1].max())


def _place_label(ax: Axes, text: str, around: tuple[float, float, float, float],
                 avoid: list[tuple[float, float, float, float]], mpp: float, fontsize: float,
                 colour: Any) -> tuple[float, float, float, float]:
    """Put ``text`` just outside the box ``around`` (below, above, left, right: the first free side).

    ``avoid`` are boxes (data units) the label must not cover; ``mpp`` is metres per pixel.
    Returns the label's box (data units), for the next label to avoid.
    """
    w = (0.6 * len(text) + 0.8) * em_px(fontsize) * mpp
    h = 1.4 * em_px(fontsize) * mpp
    cx, cy = (around[0] + around[1]) / 2, (around[2] + around[3]) / 2
    pad = 0.4 * em_px(fontsize) * mpp
    candidates = [
        (cx, around[2] - pad - h / 2),   # below
        (cx, around[3] + pad + h / 2),   # above
        (around[0] - pad - w / 2, cy),   # left
        (around[1] + pad + w / 2, cy),   # right
    ]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    best = candidates[0]
    for x, y in candidates:
        box = (x - w / 2, x + w / 2, y - h / 2, y + h / 2)
        inside = xlim[0] <= box[0] and box[1] <= xlim[1] and ylim[0] <= box[2] and box[3] <= ylim[1]
        if inside and not any(_boxes_overlap(box, b) for b in avoid):
            best = (x, y)
            break
    else:  # no side free of everything: the side that covers the least of it
        def covered(c: tuple[float, float]) -> float:
            box = (c[0] - w / 2, c[0] + w / 2, c[1] - h / 2, c[1] + h / 2)
            return sum(max(0.0, min(box[1], b[1]) - max(box[0], b[0])) * max(0.0, min(box[3], b[3]) - max(box[2], b[2]))
                       for b in avoid)
        best = min(candidates, key=covered)
    ax.text(best[0], best[1], text, ha="center", va="center", fontsize=fontsize, color=colour, zorder=7,
            bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})
    return (best[0] - w / 2, best[0] + w / 2, best[1] - h / 2, best[1] + h / 2)


def _group_equal(values: np.ndarray, tol: float = 1e-9) -> list[list[int]]:
    """Columns of ``values`` (R, k) that are equal (to ``tol`` times their scale), grouped, first-seen order."""
    groups: list[list[int]] = []
    scale = max(1.0, float(np.nanmax(np.abs(values)))) if values.size else 1.0
    for j in range(values.shape[1]):
        for g in groups:
            if np.allclose(values[:, g[0]], values[:, j], rtol=0.0, atol=tol * scale, equal_nan=True):
                g.append(j)
                break
        else:
            groups.append([j])
    return groups


def _series(ax: Axes, t: np.ndarray, values: np.ndarray, labels: list[str], *, drawstyle: str, lw: float,
            fontsize: float, legend_x: float) -> None:
    """Draw series (R, k) told apart by line style and markers; equal ones as one line labelled 'a = b'."""
    groups = _group_equal(values)
    for n, g in enumerate(groups):
        style = C.LINESTYLES[n % len(C.LINESTYLES)]
        marker = C.MARKERS[n % len(C.MARKERS)] if len(groups) > len(C.LINESTYLES) else ""
        label = "\n= ".join(labels[j] for j in g)  # equal lines: one line, every name
        ax.plot(t, values[:, g[0]], color=C.mpl(C.INK), linewidth=1.3 * lw, linestyle=style, label=label,
                drawstyle=drawstyle, marker=marker or None, markersize=3.5 * lw,
                markevery=(n / max(1, len(groups)) * 0.1 + 0.02, 0.1) if marker else None)
    _pad_limits(ax, values)
    _legend(ax, fontsize, legend_x)


def _legend(ax: Axes, fontsize: float, legend_x: float) -> None:
    """The panel's key, outside it on the right, every labelled line and band."""
    ax.legend(fontsize=fontsize * 0.8, loc="upper left", bbox_to_anchor=(legend_x, 1.0), frameon=False,
              borderaxespad=0.0, handlelength=2.6)


def limited_rows(omega: np.ndarray, command: np.ndarray | None) -> np.ndarray | None:
    """(N+1, n) bool: where the motor limits changed wheel j's command (omega differs from it),
    or None for a run the limits did not touch. Computed in chunks (no (N+1, n) float temporary)."""
    if command is None or not omega.size:
        return None
    out = np.zeros(omega.shape, bool)
    for start in range(0, len(omega), decimate.CHUNK):
        c, w = command[start: start + decimate.CHUNK], omega[start: start + decimate.CHUNK]
        # clipped and slewed values differ from the command by far more than round-off
        out[start: start + decimate.CHUNK] = np.abs(c - w) > 1e-9 * np.maximum(1.0, np.abs(c))
    return out


def limited_spans(t: np.ndarray, limited: np.ndarray, columns: int) -> list[tuple[float, float]]:
    """Time spans (s) where any wheel was limited, merged where closer than one of ``columns`` pixel columns.

    Row k limited marks [t_k, t_k+1] (the step it applies over; the last row a point). At
    most about ``columns`` / 2 spans, however long the run, each at least a column wide.
    """
    rows = limited.any(axis=1) if limited.ndim == 2 else limited
    if not rows.any():
        return []
    edges = np.flatnonzero(np.diff(np.r_[np.int8(0), rows.astype(np.int8), np.int8(0)]))
    first, last = edges[0::2], edges[1::2] - 1  # runs of limited rows, inclusive
    t0 = t[first]
    t1 = t[np.minimum(last + 1, len(t) - 1)]
    col = (float(t[-1] - t[0]) / max(1, columns)) if len(t) > 1 else 0.0
    keep = np.r_[True, t0[1:] - t1[:-1] >= col]  # a gap narrower than a column joins its neighbours
    starts = t0[keep]
    ends = t1[np.r_[keep[1:], True]]
    ends = np.maximum(ends, starts + col)  # a single limited step still shows
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _limited_marks(ax: Axes, t: np.ndarray, rows: np.ndarray, command: np.ndarray, limited: np.ndarray,
                   order: list[int], groups: list[list[int]], columns: int, lw: float, drawstyle: str) -> None:
    """Shade where the limits acted (yellow) and draw each limited wheel's command thin and grey
    there, in its wheel's line style; ``rows`` are the decimated rows, ``order`` the columns drawn."""
    for k, (a, b) in enumerate(limited_spans(t, limited, columns)):
        ax.axvspan(a, b, facecolor=C.mpl(C.LIMITED), alpha=C.LIMITED_ALPHA, edgecolor="none", zorder=0.2,
                   label="limited" if k == 0 else None)
    drawn = False
    for n, g in enumerate(groups):
        for j in (order[i] for i in g):
            mask = limited[rows, j]
            if not mask.any():
                continue
            # a held step from row k to k+1 needs both ends: show the command up to the next row
            show = mask | np.r_[False, mask[:-1]]
            y = np.where(show, command[rows, j], np.nan)
            ax.plot(t[rows], y, color=C.mpl(C.MUTED), linewidth=1.0 * lw, linestyle=C.LINESTYLES[n % 4],
                    drawstyle=drawstyle, zorder=1.8, label=None if drawn else "commanded")  # above the grid (1.5)
            drawn = True


def _pad_limits(ax: Axes, values: np.ndarray) -> None:
    """y limits that show constant lines clearly instead of matplotlib's 1e-16 zoom."""
    values = values[np.isfinite(values)] if values.size else np.zeros(1)
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 0.0)
    lo, hi = min(lo, 0.0), max(hi, 0.0)  # zero stays in view: a speed's sign matters
    span = max(hi - lo, 0.1)
    ax.set_ylim(lo - 0.12 * span, hi + 0.12 * span)


def _fixed(value: float, digits: int) -> str:
    """``value`` to ``digits`` decimals without a minus sign on a rounded zero ("-0.000")."""
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def steering_columns(robot: Robot, fp: draw.Footprint) -> list[int]:
    """Wheels whose angle changes along a run: steered wheels and castors (file order)."""
    return [i for i, k in enumerate(fp.kind) if k in (WheelKind.STEERED, WheelKind.CASTOR)]


def figure_png(traj: Trajectory, robot: Robot, size: tuple[int, int] = (1280, 640),
               theta: np.ndarray | None = None, path: np.ndarray | None = None) -> Any:
    """The PNG's matplotlib Figure (for callers that want to add to it before saving).

    ``theta`` optionally gives per-state wheel angles (N+1, n) in radians (steering).
    ``path`` optionally gives a path (P, 2) in m to draw under the trail (``wheelsim follow``).
    Below about 3/4 of the default size matplotlib's fixed paddings (points, not scaled with
    the font) outgrow the margins: there the axis labels are measured once and the margins
    widened until they are inside the picture.
    """
    fig = _figure_png(traj, robot, size, theta, path, (0.0, 0.0))
    if min(size[0] / 1280, size[1] / 640) >= 0.75:
        return fig
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    labels = [a.xaxis.label for a in fig.axes if a.get_xlabel()]
    ylabels = [a.yaxis.label for a in fig.axes if a.get_ylabel()]
    low = min((t.get_window_extent(renderer).y0 for t in labels), default=FRAME_PAD_PX)
    west = min((t.get_window_extent(renderer).x0 for t in ylabels), default=FRAME_PAD_PX)
    extra = (max(0.0, FRAME_PAD_PX - west), max(0.0, FRAME_PAD_PX - low))
    return fig if max(extra) <= 0 else _figure_png(traj, robot, size, theta, path, extra)


FRAME_PAD_PX = 2.0
"""Axis labels stay at least this many pixels inside the picture."""


def _figure_png(traj: Trajectory, robot: Robot, size: tuple[int, int], theta: np.ndarray | None,
                path: np.ndarray | None, extra: tuple[float, float]) -> Any:
    """:func:`figure_png` with ``extra`` (left, bottom) pixels of margin."""
    w_px, h_px = size
    k = font_scale(size, (1280, 640))
    fs = 9.0 * k
    lw = k
    em = em_px(fs)
    fp = draw.footprint(robot)
    n_states = len(traj.t)
    ext_rows = draw.extent_rows(traj.pose)
    ext_angles = (draw.trajectory_angles(robot, fp, traj, ext_rows) if theta is None
                  else draw.path_angles(robot, fp, traj.twist[ext_rows], np.asarray(theta)[ext_rows]))
    fig = new_figure(size)

    steer_cols = steering_columns(robot, fp)
    panels = ["omega", "uv", "r"] + (["steer"] if steer_cols else [])
    labels_w = [f"{i} {name}" for i, name in enumerate(fp.names)]
    longest = max([len(s) for s in labels_w] + [14])
    legend_w = min(0.3 * w_px, (0.5 * (longest + 2) + 3.5) * em * 0.8)
    top, bottom = 4.4 * em, 3.3 * em + extra[1]
    left = 6.2 * em + extra[0]
    split = 0.46 * w_px
    # Path panel: left part, square-ish, equal axes.
    path_box = (left, bottom, split - left - 1.0 * em, h_px - top - bottom)
    ax = fig.add_axes((path_box[0] / w_px, path_box[1] / h_px, path_box[2] / w_px, path_box[3] / h_px))
    aspect = path_box[2] / path_box[3]
    box = include_path(draw.extent(fp, traj.pose[ext_rows], ext_angles), path)
    limits = draw.equal_limits(box, aspect, minimum=4 * fp.size / 3)
    mpp = (limits[1] - limits[0]) / path_box[2]  # metres per pixel
    factor = draw.enlargement(fp, mpp, min(path_box[2], path_box[3]), MIN_WHEEL_PX)
    fp_draw = draw.enlarged(fp, factor)
    rows, breaks = path_rows(traj, limits, (path_box[2], path_box[3]))
    path_axes(ax, traj, limits, fontsize=fs, rows=rows, lw=lw, breaks=breaks)
    reference_line(ax, path, limits, path_box[2], lw)
    title = "path: footprint to scale at start (dashed), ghosts, end"
    if factor > 1.0:
        title = f"path: wheels drawn {factor:.3g}x larger to be seen"
    if path is not None and len(path):
        title += "; wide grey: the path asked for"
    ax.set_title(title, fontsize=fs, loc="left")

    steps = traj.pose
    travel = _travel(steps, fp.size, enough=(GHOSTS + 7) * fp.size)  # past it: every ghost and mark
    clear = int(np.clip(np.floor(travel / fp.size), 0, GHOSTS))
    ghosts: np.ndarray = (np.unique(np.round(np.linspace(0, n_states - 1, clear + 2)).astype(int))[1:-1] if clear
                          else np.zeros(0, int))
    marks_rows = np.unique(np.r_[0, n_states - 1, ghosts]).astype(np.int64)
    angles = (draw.trajectory_angles(robot, fp, traj, marks_rows) if theta is None
              else draw.path_angles(robot, fp, traj.twist[marks_rows], np.asarray(theta)[marks_rows]))
    at = {int(r): i for i, r in enumerate(marks_rows)}
    signs_end = draw.wheel_signs(fp, traj.wheels, traj.omega[-1:])[0]
    skid_end = draw.skidding(robot, traj, np.array([n_states - 1]))[0]
    for g in ghosts:
        _draw_footprint(ax, fp_draw, traj.pose[g], theta=angles[at[int(g)]], signs=None, skid=None, style="ghost",
                        zorder=2, lw=lw)
    _draw_footprint(ax, fp_draw, traj.pose[0], theta=angles[0], signs=None, skid=None, style="start", zorder=3, lw=lw)
    narrow = draw.narrow_tyres(fp_draw, mpp, NARROW_TYRE_PX)
    _draw_footprint(ax, fp_draw, traj.pose[-1], theta=angles[-1], signs=signs_end, skid=skid_end, style="end",
                    narrow=narrow,
                    zorder=4, lw=lw)
    start_box = _bbox(draw.to_world(draw.outline_points(fp_draw, angles[0]), traj.pose[0]))
    end_box = _bbox(draw.to_world(draw.outline_points(fp_draw, angles[-1]), traj.pose[-1]))
    # Heading marks along the path, away from the start and end footprints they would cover.
    n_marks = int(np.clip(np.floor(2 * travel / fp.size), 0, 12))
    if n_marks >= 2:
        marks = np.unique(np.round(np.linspace(0, n_states - 1, n_marks + 1)).astype(int))
        xy = traj.pose[marks, :2]
        free = np.array([not any(b[0] <= p[0] <= b[1] and b[2] <= p[1] <= b[3] for b in (start_box, end_box)) for p in xy])
        marks = marks[free]
        if len(marks):
            length = 0.3 * fp.size
            psi = traj.pose[marks, 2]
            ax.quiver(traj.pose[marks, 0], traj.pose[marks, 1], np.cos(psi) * length, np.sin(psi) * length,
                      angles="xy", scale_units="xy", scale=1.0, color=C.mpl(C.HEADING), width=0.004, zorder=5)
    start_label = _place_label(ax, "start", start_box, [end_box], mpp, fs * 0.9, C.mpl(C.MUTED))
    _place_label(ax, "end", end_box, [start_box, start_label], mpp, fs * 0.9, C.mpl(C.INK))

    # Time panels, stacked on the right, sharing t; only the lowest shows the t ticks.
    x0 = split + 5.6 * em
    width = w_px - x0 - legend_w - 0.8 * em
    gap = 1.1 * em
    weights = {"omega": 1.4, "uv": 1.0, "r": 0.8, "steer": 1.0}
    total = sum(weights[p] for p in panels)
    avail = h_px - top - bottom - gap * (len(panels) - 1)
    y = h_px - top
    axes: dict[str, Axes] = {}
    for p in panels:
        hgt = avail * weights[p] / total
        y -= hgt
        axes[p] = fig.add_axes((x0 / w_px, y / h_px, width / w_px, hgt / h_px),
                               sharex=axes.get("omega"))
        y -= gap
    cols = max(1, int(width))
    t = traj.t
    drawstyle = "default" if traj.interp == "linear" else "steps-post"
    legend_x = 1.0 + 0.6 * em / width

    ws = axes["omega"]
    if traj.wheels:
        r_om = decimate.column_rows(t, traj.omega, cols)
        col = {name: j for j, name in enumerate(traj.wheels)}
        order = [i for i, name in enumerate(fp.names) if name in col]
        columns = [col[fp.names[i]] for i in order]
        shown = traj.omega[r_om][:, columns]
        _series(ws, t[r_om], shown, [labels_w[i] for i in order],
                drawstyle=drawstyle, lw=lw, fontsize=fs, legend_x=legend_x)
        limited = limited_rows(traj.omega, traj.command)
        if limited is not None and traj.command is not None and limited.any():
            r_cmd = np.union1d(r_om, decimate.column_rows(t, traj.command, cols))
            _limited_marks(ws, t, r_cmd, traj.command, limited, columns, _group_equal(shown), cols, lw, drawstyle)
            asked = traj.command[r_cmd][:, columns]
            top = float(np.max(np.abs(shown))) if shown.size else 0.0
            if np.all(np.isfinite(asked)) and float(np.max(np.abs(asked))) <= 3.0 * max(top, 0.1):
                _pad_limits(ws, np.vstack([shown, asked]))  # commands in view unless far beyond the limits
            _legend(ws, fs, legend_x)
            ws.set_title("wheel speeds; yellow: the motor limits changed the command (thin grey)", fontsize=fs,
                         loc="left")
    ws.set_ylabel("omega [rad/s]", fontsize=fs)
    if not ws.get_title(loc="left"):
        ws.set_title("wheel speeds" + ("" if drawstyle == "steps-post" else " (interpolated linearly)"), fontsize=fs,
                     loc="left")
    r_tw = decimate.column_rows(t, traj.twist, cols)
    _series(axes["uv"], t[r_tw], traj.twist[r_tw][:, :2], ["u forward", "v left"], drawstyle=drawstyle, lw=lw,
            fontsize=fs, legend_x=legend_x)
    axes["uv"].set_ylabel("u, v [m/s]", fontsize=fs)
    _series(axes["r"], t[r_tw], traj.twist[r_tw][:, 2:3], ["r yaw"], drawstyle=drawstyle, lw=lw, fontsize=fs,
            legend_x=legend_x)
    axes["r"].set_ylabel("r [rad/s]", fontsize=fs)
    if steer_cols:
        r_st = decimate.column_rows(t, traj.twist, cols)
        st = (draw.trajectory_angles(robot, fp, traj, r_st) if theta is None
              else draw.path_angles(robot, fp, traj.twist[r_st], np.asarray(theta)[r_st]))
        _series(axes["steer"], t[r_st], np.degrees(st[:, steer_cols]), [labels_w[i] for i in steer_cols],
                drawstyle="default", lw=lw, fontsize=fs, legend_x=legend_x)
        axes["steer"].set_ylabel("steering [deg]", fontsize=fs)
    for p, a in axes.items():
        a.grid(True, color=C.mpl(C.GRID), linewidth=0.8 * lw)
        a.tick_params(labelsize=fs * 0.85, width=0.8 * lw, length=3.5 * lw)
        for spine in a.spines.values():
            spine.set_linewidth(0.8 * lw)
        if len(t) > 1 and t[-1] > t[0]:
            a.set_xlim(t[0], t[-1])
        if p != panels[-1]:
            a.tick_params(labelbottom=False)
    axes[panels[-1]].set_xlabel("t [s]", fontsize=fs)

    x, y_end, psi_end = traj.pose[-1]
    fig.suptitle(f"{robot.name}: {traj.duration:g} s, final pose x = {_fixed(x, 3)} m, y = {_fixed(y_end, 3)} m, "
                 f"psi = {_fixed(np.degrees(psi_end), 1)} deg", fontsize=fs * 1.2, y=1 - 0.35 * em / h_px, va="top")
    return fig


def write_png(traj: Trajectory, robot: Robot, path: str | os.PathLike[str], *,
              size: tuple[int, int] = (1280, 640), theta: np.ndarray | None = None,
              reference: np.ndarray | None = None) -> None:
    """Write the PNG of a run to ``path`` atomically (temporary file beside it, then rename).

    Args:
        traj: the run (t, pose, twist, omega of its driven wheels).
        robot: the robot that made it (shapes and wheel names).
        path: target file ending in .png (or no extension); its directory must exist and be
            writable (else OutputError). Another extension is an OptionError.
        size: (width, height) in pixels; fonts and lines scale with it.
        theta: optional per-state wheel angles (N+1, n), radians, for steered wheels.
        reference: optional path (P, 2), m, drawn under the trail (``wheelsim follow``).

    Raises:
        OutputError: the run cannot be drawn (non-finite poses, or beyond 1e12 m).
    """
    size = check_size(size, "size")
    check_extension(path, ".png", "path")
    reference = check_picture_inputs(traj, robot, theta, reference)
    check_drawable(traj, path)
    fig = figure_png(traj, robot, size, theta, reference)
    with atomic_file(os.fspath(path), "wb") as f:
        # No Software/date chunks: the same run gives the same bytes.
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})


# -- the layout picture: arrows and labels placed where they hide nothing -------------------

Segment = tuple[np.ndarray, np.ndarray]
Box = tuple[float, float, float, float]
"""xmin, xmax, ymin, ymax (m, body frame)."""


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-300), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * ab))))


def _segments_cross(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> bool:
    def side(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    return side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0


def segment_distance(s: Segment, t: Segment) -> float:
    """Shortest distance between two segments (0 when they cross), m."""
    if _segments_cross(s[0], s[1], t[0], t[1]):
        return 0.0
    return min(_point_segment(s[0], *t), _point_segment(s[1], *t), _point_segment(t[0], *s), _point_segment(t[1], *s))


def _inside(p: np.ndarray, poly: np.ndarray) -> bool:
    """Whether ``p`` is inside the convex polygon ``poly`` (either winding)."""
    e = np.roll(poly, -1, axis=0) - poly
    cross = e[:, 0] * (p[1] - poly[:, 1]) - e[:, 1] * (p[0] - poly[:, 0])
    return bool(np.all(cross >= 0) or np.all(cross <= 0))


def polygon_distance(s: Segment, poly: np.ndarray) -> float:
    """Shortest distance from segment ``s`` to the convex polygon ``poly`` (0 when they meet), m."""
    if _inside(s[0], poly) or _inside(s[1], poly):
        return 0.0
    return min(segment_distance(s, (poly[i], poly[(i + 1) % len(poly)])) for i in range(len(poly)))


def _box_polygon(b: Box) -> np.ndarray:
    return np.array([[b[0], b[2]], [b[1], b[2]], [b[1], b[3]], [b[0], b[3]]])


def _near(b: Box, points: np.ndarray, margin: float) -> bool:
    """Whether the bounding box of ``points`` (P, 2) comes within ``margin`` of box ``b`` (a cheap first test)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    return bool(lo[0] - margin < b[1] and b[0] < hi[0] + margin and lo[1] - margin < b[3] and b[2] < hi[1] + margin)


def _box_meets(b: Box, poly: np.ndarray, margin: float) -> bool:
    """Whether box ``b`` comes within ``margin`` of the convex polygon ``poly``."""
    if not _near(b, poly, margin):
        return False
    corners = _box_polygon(b)
    if any(_inside(c, poly) for c in corners) or any(_inside(v, corners) for v in poly):
        return True
    return any(polygon_distance((poly[i], poly[(i + 1) % len(poly)]), corners) < margin for i in range(len(poly)))


ARROW_SCALES = (1.0, 0.85, 0.7, 0.55, 0.45, 0.35)
"""Lengths tried for the push arrows, as fractions of the nominal one (longest first)."""


def place_arrows(centres: np.ndarray, dirs: dict[int, np.ndarray], wheels: np.ndarray, nominal: float,
                 margin: float, obstacles: list[np.ndarray], limits: Box) -> dict[int, Segment]:
    """Push arrows (tail, tip) in B for the wheels in ``dirs`` (unit directions), hiding nothing.

    An arrow starts at its wheel's centre and points along its push; no arrow may come within
    ``margin`` of another wheel (``wheels`` (n, 4, 2)), of another arrow or of an
    ``obstacles`` polygon (the body axes' labels), nor leave ``limits``. All arrows share one
    length when one fits (the longest of :data:`ARROW_SCALES` x ``nominal``); otherwise each
    takes, in file order, the first free placement of: shorter from its centre, ending at its
    centre (the tail outside), centred on it; the least crowded one when none is free.
    """
    def tip_segment(i: int, scale: float, mode: str) -> Segment:
        c, d, L = centres[i], dirs[i], nominal * scale
        if mode == "to":
            return (c - d * L, c.copy())
        if mode == "through":
            return (c - d * L / 2, c + d * L / 2)
        return (c.copy(), c + d * L)

    def clashes(i: int, seg: Segment, placed: dict[int, Segment]) -> int:
        n = sum(polygon_distance(seg, wheels[j]) < margin for j in range(len(wheels)) if j != i)
        n += sum(segment_distance(seg, other) < margin for other in placed.values())
        n += sum(polygon_distance(seg, poly) < margin for poly in obstacles)
        inside = all(limits[0] <= p[0] <= limits[1] and limits[2] <= p[1] <= limits[3] for p in seg)
        return n + (0 if inside else 1)

    for scale in ARROW_SCALES:  # one length for all, from their centres: the picture stays regular
        placed: dict[int, Segment] = {}
        for i in dirs:
            seg = tip_segment(i, scale, "from")
            if clashes(i, seg, placed):
                break
            placed[i] = seg
        else:
            return placed
    options = [(s, "from") for s in ARROW_SCALES[:3]] + [(s, m) for s in ARROW_SCALES[:3] for m in ("to", "through")]
    options += [(s, m) for s in ARROW_SCALES[3:] for m in ("from", "to", "through")]
    placed = {}
    for i in dirs:
        scored = [(clashes(i, tip_segment(i, s, m), placed), k) for k, (s, m) in enumerate(options)]
        best = min(scored)[1]
        placed[i] = tip_segment(i, *options[best])
    return placed


def place_labels(centres: np.ndarray, sizes: list[tuple[float, float]], wheels: np.ndarray,
                 arrows: list[Segment], obstacles: list[np.ndarray], reach: float, margin: float,
                 limits: Box, body: np.ndarray | None = None) -> list[Box]:
    """A box (m, B) for each wheel's label: beside its wheel, as far outward as it can be,
    clear of every wheel, arrow, obstacle polygon and earlier label, nearer its own wheel than
    any other, inside ``limits``; the least crowded spot when no spot is clear."""
    boxes: list[Box] = []
    outward_all = centres / np.maximum(np.hypot(centres[:, 0], centres[:, 1]), 1e-12)[:, None]
    for i, (w, h) in enumerate(sizes):
        c = centres[i]
        outward = outward_all[i] if np.hypot(*c) > 1e-12 else np.array([0.0, 1.0])
        best: tuple[float, Box] | None = None
        for r in (0.2, 0.27, 0.34, 0.42, 0.5):
            for ang in np.radians(np.arange(0, 360, 15)):
                d = np.array([math.cos(ang), math.sin(ang)])
                p = c + d * r * reach
                box = (p[0] - w / 2, p[0] + w / 2, p[1] - h / 2, p[1] + h / 2)
                # off the body where there is room: it reads better against white
                on_body = body is not None and _box_meets(box, body, 0.0)
                score = -float(np.dot(d, outward)) + 0.8 * r + 0.6 * on_body
                if best is not None and best[0] < 10.0 and score >= best[0]:
                    continue  # a clear spot is found and this one cannot beat it even if clear
                crowd = _crowding(i, box, p, centres, wheels, arrows, obstacles, boxes, margin, limits,
                                  stop=best is not None and best[0] < 10.0)
                score += 10.0 * crowd
                if best is None or score < best[0]:
                    best = (score, box)
        assert best is not None
        boxes.append(best[1])
    return boxes


def _crowding(i: int, box: Box, p: np.ndarray, centres: np.ndarray, wheels: np.ndarray, arrows: list[Segment],
              obstacles: list[np.ndarray], boxes: list[Box], margin: float, limits: Box, stop: bool) -> int:
    """How many things label box ``box`` of wheel ``i`` (centred at ``p``) would hide or leave;
    with ``stop``, 1 at the first (only whether it is clear matters then)."""
    n = int(not (limits[0] <= box[0] and box[1] <= limits[1] and limits[2] <= box[2] and box[3] <= limits[3]))
    n += int(np.argmin(np.hypot(*(centres - p).T)) != i)  # a label belongs to the wheel it is nearest
    if n and stop:
        return n
    corners: np.ndarray | None = None
    for other in boxes:
        n += int(_boxes_overlap(box, other))
    if n and stop:
        return n
    for poly in list(wheels) + obstacles:
        n += int(_box_meets(box, poly, margin))
        if n and stop:
            return n
    for a in arrows:
        if _near(box, np.array(a), margin):
            corners = _box_polygon(box) if corners is None else corners
            n += int(polygon_distance(a, corners) < margin)
            if n and stop:
                return n
    return n


def figure_layout(robot: Robot, size: tuple[int, int] = (640, 640)) -> Any:
    """The layout picture's matplotlib Figure (see :func:`write_layout_png`)."""
    from matplotlib.collections import LineCollection, PolyCollection

    k = font_scale(size, (640, 640))
    fs, lw = 9.0 * k, k
    fp = draw.footprint(robot)
    fig = new_figure(size)
    ax = fig.add_axes((0.12, 0.1, 0.84, 0.8))
    pos = ax.get_position()
    reach = float(np.max(np.abs(draw.outline_points(fp)))) * 1.7
    limits = draw.equal_limits((-reach, reach, -reach, reach), (pos.width * size[0]) / (pos.height * size[1]),
                               margin=0.02, minimum=0.0)
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_xlabel("x_B [m]  (forward)", fontsize=fs)
    ax.set_ylabel("y_B [m]  (left)", fontsize=fs)
    ax.tick_params(labelsize=fs * 0.85)
    ax.grid(True, color=C.mpl(C.GRID), linewidth=0.8 * lw)
    ax.set_axisbelow(True)
    mpp = (limits[1] - limits[0]) / (pos.width * size[0])
    factor = draw.enlargement(fp, mpp, min(pos.width * size[0], pos.height * size[1]), MIN_WHEEL_PX)
    fpd = draw.enlarged(fp, factor)
    polys = draw.wheel_polygons(fpd)
    ax.add_collection(PolyCollection([fp.body], facecolors=[C.mpl(C.BODY_FILL)], edgecolors=[C.mpl(C.BODY_EDGE)],
                                     linewidths=1.0 * lw))
    ax.add_collection(PolyCollection(list(polys),
                                     facecolors=[C.mpl(C.WHEEL if d else C.WHEEL_FREE) for d in fp.driven],
                                     edgecolors=[C.mpl(C.PAPER)] * fp.n, linewidths=0.8 * lw, zorder=2))
    stripes = draw.wheel_stripes(fpd).reshape(-1, 2, 2)
    stripes = stripes[np.isfinite(stripes).all(axis=(1, 2))]
    if len(stripes):
        ax.add_collection(LineCollection(list(stripes), colors=[C.mpl(C.STRIPE)], linewidths=0.7 * lw, zorder=2.1))
    em = em_px(fs) * mpp  # one font height, m
    margin = 4.0 * mpp  # pixels between things that must not touch
    box_limits = (limits[0] + margin, limits[1] - margin, limits[2] + margin, limits[3] - margin)
    # body axes from the origin, each ending before the first wheel on its way, labelled at the tip
    axis_labels: list[np.ndarray] = []
    for vec, name in ((np.array([1.0, 0.0]), "x_B"), (np.array([0.0, 1.0]), "y_B")):
        length = 0.28 * reach
        for scale in np.linspace(1.0, 0.3, 8):
            tip = vec * 0.28 * reach * scale
            label = _axis_label_box(tip, vec, name, 0.85 * em)
            if not any(polygon_distance((np.zeros(2), tip), pg) < margin or _box_meets(label, pg, margin)
                       for pg in polys):
                length = 0.28 * reach * scale
                break
        tip = vec * length
        label = _axis_label_box(tip, vec, name, 0.85 * em)
        axis_labels.append(_box_polygon(label))
        ax.annotate("", xy=tuple(tip), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": C.mpl(C.MUTED),
                                                                  "linewidth": 1.0 * lw}, zorder=3)
        ax.text((label[0] + label[1]) / 2, (label[2] + label[3]) / 2, name, fontsize=fs * 0.85, color=C.mpl(C.MUTED),
                ha="center", va="center", zorder=3)
    w = robot.arrays()
    dirs: dict[int, np.ndarray] = {}
    for i in range(fp.n):
        if fp.kind[i] != WheelKind.CASTOR and fp.driven[i]:
            local = np.array([1.0, np.tan(w.phi[i]) if fp.kind[i] == WheelKind.ROLLER else 0.0])
            c, sn = np.cos(fp.theta[i]), np.sin(fp.theta[i])
            push = np.array([c * local[0] - sn * local[1], sn * local[0] + c * local[1]])
            dirs[i] = push / np.linalg.norm(push)
    arrows = place_arrows(fp.centre, dirs, polys, 0.42 * reach, margin, axis_labels, box_limits)
    for seg in arrows.values():
        ax.annotate("", xy=tuple(seg[1]), xytext=tuple(seg[0]),
                    arrowprops={"arrowstyle": "-|>", "color": C.mpl(C.MOTION), "linewidth": 1.8 * lw,
                                "shrinkA": 0, "shrinkB": 0}, zorder=5)
    labels = [ax.text(0.0, 0.0, f"{i} {name}\n({fp.kind[i]}{'' if fp.driven[i] else ', free'})", fontsize=fs * 0.85,
                      ha="center", va="center", color=C.mpl(C.INK), zorder=6,
                      bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.8})
              for i, name in enumerate(fp.names)]
    renderer = fig.canvas.get_renderer()
    pad = 2 * 0.15 * em_px(fs * 0.85)  # the white box's padding, both sides, pixels
    sizes = [((t.get_window_extent(renderer).width + pad) * mpp, (t.get_window_extent(renderer).height + pad) * mpp)
             for t in labels]  # measured as drawn, in metres
    boxes = place_labels(fp.centre, sizes, polys, list(arrows.values()), axis_labels, reach, margin, box_limits,
                         fp.body)
    for t, b in zip(labels, boxes, strict=True):
        t.set_position(((b[0] + b[1]) / 2, (b[2] + b[3]) / 2))
    note = f"; wheels drawn {factor:.3g}x larger" if factor > 1 else ""
    ax.set_title(f"{robot.name}: wheels in file order; blue arrows: push on the body for omega > 0{note}",
                 fontsize=fs)
    return fig


def _axis_label_box(tip: np.ndarray, vec: np.ndarray, name: str, em: float) -> Box:
    """Where a body axis's name goes (m): past the x axis's tip, beside the y axis's."""
    w, h = (0.6 * len(name) + 0.6) * em, 1.3 * em
    if vec[0]:
        x, y = tip[0] + 0.3 * em + w / 2, tip[1]
    else:
        x, y = tip[0] + 0.4 * em + w / 2, tip[1] - 0.2 * em
    return (x - w / 2, x + w / 2, y - h / 2, y + h / 2)


def write_layout_png(robot: Robot, path: str | os.PathLike[str], *, size: tuple[int, int] = (640, 640)) -> None:
    """Write the robot's layout seen from above (for ``wheelsim info ROBOT --png FILE``), atomically.

    Body frame B drawn with x (forward) to the right and y (left) up. Each wheel
    to scale at (dx, dy, theta) with its roller stripes, its number and name (file order =
    matrix rows = --omega order), and a blue arrow for the direction its contact patch pushes
    the body when it spins forward (positive omega): along x_c + tan(phi) y_c for rollers (the
    direction of its row of M), along x_c for fixed and steered wheels. Castors push nothing.
    Arrows and labels are placed so none crosses another wheel, arrow or label
    (:func:`place_arrows`, :func:`place_labels`).
    """
    size = check_size(size, "size")
    check_extension(path, ".png", "path")
    if not isinstance(robot, Robot):
        raise OptionError(f"expected a Robot, got {type(robot).__name__}", source="robot",
                          hint="load it with wheelsim.load_robot(path)")
    fig = figure_layout(robot, size)
    with atomic_file(os.fspath(path), "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
