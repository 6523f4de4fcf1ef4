"""The GIF: the robot's body and every wheel to scale, rollers at phi, spin shown, moving along
its trail with a clock, in real time.

Speed is the point, so matplotlib draws only what does not move, once: grid, axes, labels and
the whole path, faint. That picture is quantized once to a fixed palette (P mode) whose last
:data:`RESERVED` entries are the moving things' colours. Each frame then copies that
background and draws the robot, its stripes, spin arrows, trail and clock straight in
palette indices with PIL.ImageDraw, through the axes' data->pixel map computed once.

Frames are streamed to the file one at a time: each is LZW-encoded (Pillow's GIF encoder,
through ``GifImagePlugin.getdata``) as the rectangle that changed since the previous frame
and written at once, so memory stays at a few frame buffers however long the run.
(``Image.save(save_all=True)`` would first copy every frame into a list.)

Timing (DESIGN.md sec. 6): the F frames share the played duration T / speed equally (speed 1
is real time; the clock always shows simulated time), frame delays are whole centiseconds
(the GIF unit) that add up to round(100 T / speed) exactly, and F is capped so no delay is
below 2 cs (players play faster GIFs slowly; 50 fps is the ceiling). A run longer than
:data:`REAL_TIME_MAX` s plays faster by default (:func:`auto_speed`), and a frame may not
last longer than the GIF's 655.35 s.

Cost does not grow with N: only the F frame rows (and about a thousand rows for the extent)
are turned into shapes, and the trail is the path decimated to half a pixel.
"""

from __future__ import annotations

import math
import os
import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO, Any

import numpy as np

from ..errors import OptionError
from ..model.robot import Robot
from ..output.atomic import atomic_file
from ..simulation.trajectory import Trajectory
from . import colours as C
from . import draw, plot

DEFAULT_SIZE = (480, 480)
DEFAULT_MAX_FRAMES = 500
"""Longer runs are subsampled to this many frames unless asked otherwise."""
MAX_FPS = 50.0
"""GIF players cap frame rates near 50 fps (2 cs delays); more frames would play slowly."""
HARD_MAX_FRAMES = 100_000

MAX_DELAY_CS = 65535
"""The longest frame a GIF can hold (its delay field is 16 bits of centiseconds)."""
REAL_TIME_MAX = 60.0
"""Runs up to this long (s) play in real time by default; longer ones faster (auto_speed)."""

NARROW_TYRE_PX = 8.0
"""Tyres narrower than this in a GIF get no roller stripes and a slimmer spin arrow (PNG: plot.NARROW_TYRE_PX)."""
RESERVED = 16
"""Palette entries at the top (256 - RESERVED ...) kept for the moving things' colours."""
_DYNAMIC = {
    "body": C.BODY_FILL,
    "edge": C.BODY_EDGE,
    "heading": C.HEADING,
    "wheel": C.WHEEL,
    "free": C.WHEEL_FREE,
    "spin": C.SPIN,
    "stripe": C.STRIPE,
    "trail": C.MOTION,
    "text": C.INK,
    "paper": C.PAPER,
    "skid": C.SLIP,
}
INDEX = {name: 256 - RESERVED + i for i, name in enumerate(_DYNAMIC)}
"""Palette index of each moving thing's colour in every frame (e.g. INDEX["body"])."""
COLOURS = dict(_DYNAMIC)
"""RGB of each moving thing's colour, by the same names as INDEX."""

ProgressCallback = Callable[[int, int], None]
"""progress(frames_done, frames_total), called after each frame is written."""


@dataclass(frozen=True)
class FramePlan:
    """Which trajectory rows become frames, and for how long each is shown.

    Attributes:
        rows: (F,) indices into the trajectory, increasing, first and last row included.
        delays: (F,) centiseconds per frame; sum is round(100 T) exactly.
        reason: why rows were dropped (None when every row is a frame).
    """

    rows: np.ndarray
    delays: np.ndarray
    reason: str | None


@dataclass(frozen=True)
class GifInfo:
    """What :func:`write_gif` wrote.

    Attributes:
        path: the file.
        frames: number of frames F.
        states: rows in the trajectory (N+1).
        size: (width, height) in pixels.
        duration: simulated time T covered, s.
        delay_cs: total of the frame delays, centiseconds (= round(100 T / speed)).
        fps: frames per simulated second, F / T.
        reason: why the run was subsampled, or None when every row became a frame.
        speed: how many times faster than real time the GIF plays.
        speed_note: why that speed, when it was not asked for (a long run), else None.
        enlarged: how many times larger than to scale the wheels are drawn (1 = to scale).
    """

    path: str
    frames: int
    states: int
    size: tuple[int, int]
    duration: float
    delay_cs: int
    fps: float
    reason: str | None
    speed: float = 1.0
    speed_note: str | None = None
    enlarged: float = 1.0

    @property
    def subsampled(self) -> bool:
        return self.frames < self.states

    @property
    def noteworthy(self) -> bool:
        """True when the CLI should say something: frames dropped, or a speed-up it chose."""
        return self.subsampled or self.speed_note is not None or self.enlarged > 1.0

    def describe(self) -> str:
        """One line, e.g. 'GIF: 2001 states subsampled to 500 frames (50.0 fps; max_frames=500)', in the
        API's words (the command line says --max-frames 500)."""
        if not self.subsampled:
            text = f"GIF: {self.frames} frames at {self.fps:.3g} fps, {self.duration:g} s"
        else:
            text = (f"GIF: {self.states} states subsampled to {self.frames} frames "
                    f"({self.fps:.3g} fps, {self.duration:g} s; {self.reason})")
        if self.speed != 1.0:
            text += f"; plays {self.speed:g}x faster than real time ({self.delay_cs / 100:g} s)"
            if self.speed_note:
                text += f", {self.speed_note}"
        if self.enlarged > 1.0:
            text += f"; wheels drawn {self.enlarged:.3g}x larger to be seen"
        return text


def check_frame_options(fps: float | None, max_frames: int, speed: float | None = None) -> None:
    """Refuse a frame rate, frame count or speed-up that cannot make a GIF (OptionError)."""
    if fps is not None and not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise OptionError(f"frame rate {fps!r} must be a positive number of frames per second", source="fps")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) or not 1 <= max_frames <= HARD_MAX_FRAMES:
        raise OptionError(f"{max_frames!r} must be a whole number from 1 to {HARD_MAX_FRAMES}", source="max_frames")
    if speed is not None and not (isinstance(speed, (int, float)) and math.isfinite(speed) and 0 < speed <= 1e9):
        raise OptionError(f"speed {speed!r} must be a positive number (times faster than real time), at most 1e9",
                          source="speed")


def auto_speed(duration: float) -> float:
    """The default speed-up for a run of ``duration`` s: 1 up to REAL_TIME_MAX s, else the
    smallest of 2, 5, 10, 20, 50, ... that plays it in at most REAL_TIME_MAX s."""
    if not duration > REAL_TIME_MAX:
        return 1.0
    need = duration / REAL_TIME_MAX
    k = math.floor(math.log10(need))
    for base in (1, 2, 5, 10):
        if base * 10.0 ** k >= need * (1 - 1e-12):
            return float(base * 10.0 ** k)
    return float(10.0 ** (k + 1))  # pragma: no cover - the loop always returns


def plan_frames(t: np.ndarray, fps: float | None = None, max_frames: int = DEFAULT_MAX_FRAMES,
                speed: float = 1.0) -> FramePlan:
    """Choose the frames of a run with times ``t`` (N+1,) s, played ``speed`` times faster than real time.

    ``fps`` None means one frame per row (the simulation's own rate), capped at
    :data:`MAX_FPS` of played time; otherwise about fps frames per simulated second (never more
    than there are rows: frames are not interpolated). At most ``max_frames`` frames. A frame
    that would last longer than a GIF can hold (655.35 s) is an OptionError naming the speed.
    """
    check_frame_options(fps, max_frames, speed)
    t = np.asarray(t, float)
    states = len(t)
    T = float(t[-1] - t[0]) if states else 0.0
    total = int(round(100.0 * T / speed))
    limits = {"every row": states}
    if fps is not None:
        limits[f"fps={fps:g}"] = int(min(math.floor(T * fps + 1e-9) + 1, HARD_MAX_FRAMES + 1))
    limits[f"max_frames={max_frames}"] = int(max_frames)
    limits[f"{MAX_FPS:g} fps cap"] = max(1, total // 2)
    reason = min(limits, key=lambda k: (limits[k], k != "every row"))
    frames = max(1, min(limits.values()))
    if -(-total // frames) > MAX_DELAY_CS:
        need = -(-total // MAX_DELAY_CS)  # frames short enough at this speed, if the run has rows for them
        more = f", or more frames: max_frames={need}" if need <= min(states, HARD_MAX_FRAMES) else ""
        raise OptionError(f"a GIF frame lasts at most {MAX_DELAY_CS / 100:g} s, and at speed {speed:g} each of the "
                          f"{frames} frame{'s' if frames > 1 else ''} of this {T:g} s run would last "
                          f"{total / frames / 100:g} s", source="speed",
                          hint=f"give speed={auto_speed(T) if auto_speed(T) > speed else speed * 10:g}" + more)
    rows = np.round(np.linspace(0, states - 1, frames)).astype(int) if frames > 1 else np.zeros(1, int)
    bounds = np.round(np.arange(frames + 1) * (total / frames)).astype(int)
    return FramePlan(rows=rows, delays=np.diff(bounds), reason=None if frames == states else reason)


class _PixelMap:
    """Ground-frame metres -> image pixels (x right, y down) for linear equal axes."""

    def __init__(self, x0: float, sx: float, y0: float, sy: float) -> None:
        self.x0, self.sx, self.y0, self.sy = x0, sx, y0, sy

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        out = np.empty_like(xy, dtype=float)
        out[..., 0] = self.x0 + self.sx * xy[..., 0]
        out[..., 1] = self.y0 - self.sy * xy[..., 1]
        return out


FRAME_PAD_PX = 2.0
"""Every label of the still picture stays at least this many pixels inside the frame."""


def still_figure(traj: Trajectory, robot: Robot, fp: draw.Footprint, angles: np.ndarray, ext_rows: np.ndarray,
                 size: tuple[int, int], reference: np.ndarray | None = None, clock_px: float = 0.0
                 ) -> tuple[Any, Any, tuple[float, float, float, float], float, float, np.ndarray, np.ndarray]:
    """The GIF's still picture, drawn: (figure, path axes, limits (m), axes width (px), font scale,
    the path's rows and the breaks between them (:func:`plot.path_rows`)).

    Margins start from the font's size and are then widened by what the drawn labels need
    (tick labels, axis labels, the title), measured, so every label is inside the frame at
    any size, 120 x 120 to 4096 x 4096 pixels: at small sizes matplotlib's fixed paddings
    (in points) outgrow margins scaled by the font alone. The title (the robot's name) ends
    before the ``clock_px`` pixels the frames' clock takes at the top right, shortened with
    an ellipsis when the name is too long for that.
    """
    w, h = size
    k = plot.font_scale(size, (480, 480))
    fontsize = 9.0 * k
    em = plot.em_px(fontsize)
    # margins in pixels: left, bottom, right, top (tick labels, axis labels, the title band)
    margins = [5.6 * em, 3.4 * em, 1.2 * em, 2.2 * em]
    for attempt in range(3):
        fig = plot.new_figure(size)
        left, bottom, right, top = margins[0] / w, margins[1] / h, margins[2] / w, margins[3] / h
        ax = fig.add_axes((left, bottom, 1 - left - right, 1 - bottom - top))
        aw, ah = (1 - left - right) * w, (1 - bottom - top) * h
        box = plot.include_path(draw.extent(fp, traj.pose[ext_rows], angles), reference)
        limits = draw.equal_limits(box, aw / ah, minimum=4 * fp.size / 3)
        rows, breaks = plot.path_rows(traj, limits, (aw, ah))
        plot.path_axes(ax, traj, limits, faint=True, fontsize=fontsize, rows=rows, lw=k, breaks=breaks)
        plot.reference_line(ax, reference, limits, aw, k)
        title = fig.text(left, 1 - 0.3 * em / h, robot.name, fontsize=fontsize * 1.1, ha="left", va="top")
        _fit_title(fig, title, robot.name, w - clock_px - 0.5 * em)
        fig.canvas.draw()
        tight = ax.get_tightbbox(fig.canvas.get_renderer())
        # how far the axes' labels reach beyond the frame (less the pad), each side, in pixels
        over = [FRAME_PAD_PX - tight.x0, FRAME_PAD_PX - tight.y0, tight.x1 - (w - FRAME_PAD_PX),
                tight.y1 - (h - margins[3] + 0.2 * em)]
        if max(over) <= 0 or attempt == 2:
            break
        margins = [m + max(0.0, o) for m, o in zip(margins, over, strict=True)]
    return fig, ax, limits, aw, k, rows, breaks


def _fit_title(fig: Any, title: Any, name: str, right_px: float) -> None:
    """Shorten ``title`` (a figure text showing ``name``) with an ellipsis until it ends left of ``right_px``."""
    renderer = fig.canvas.get_renderer()
    text = name
    while len(text) > 1 and title.get_window_extent(renderer).x1 > right_px:
        text = text[:-1]
        title.set_text(text.rstrip() + "\u2026")


def _background(traj: Trajectory, robot: Robot, fp: draw.Footprint, angles: np.ndarray, ext_rows: np.ndarray,
                size: tuple[int, int], reference: np.ndarray | None = None, clock_px: float = 0.0
                ) -> tuple[Any, _PixelMap, float, float, np.ndarray, np.ndarray]:
    """Render the still parts once with matplotlib.

    Returns the P-mode background, the pixel map, the font scale, metres per pixel, the
    path's rows decimated to a pixel and the segments between them not drawn (a retraced
    lap): drawn faint here, and as the trail by the frames.
    ``angles`` are the wheel angles at ``ext_rows`` (for the extent); ``reference`` (P, 2+)
    is a path asked for (``follow``), drawn wide and pale under everything and kept in view.
    """
    from PIL import Image

    w, h = size
    fig, ax, limits, aw, k, rows, breaks = still_figure(traj, robot, fp, angles, ext_rows, size, reference, clock_px)
    rgba = np.asarray(fig.canvas.buffer_rgba())
    if rgba.shape[:2] != (h, w):  # pragma: no cover - Agg renders exactly figsize * dpi
        raise OptionError(f"rendered {rgba.shape[1]}x{rgba.shape[0]} instead of {w}x{h}", source="size")
    (px0, py0), (px1, py1) = ax.transData.transform([(0.0, 0.0), (1.0, 1.0)])
    pixmap = _PixelMap(px0, px1 - px0, h - py0, py1 - py0)  # display y runs up, image y down

    rgb = Image.fromarray(np.ascontiguousarray(rgba[..., :3]))
    # One fixed palette for every frame: the background's own colours, then the reserved ones.
    bg = rgb.quantize(colors=256 - RESERVED, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    palette = (bg.getpalette() or [])[: 3 * (256 - RESERVED)]
    palette += [0] * (3 * (256 - RESERVED) - len(palette))
    for c in _DYNAMIC.values():
        palette += list(c)
    palette += [0] * (768 - len(palette))
    bg.putpalette(palette)
    return bg, pixmap, k, (limits[1] - limits[0]) / aw, rows, breaks


def _flat(points: np.ndarray) -> list[float]:
    return points.ravel().tolist()


def write_gif(traj: Trajectory, robot: Robot, path: str | os.PathLike[str], *, fps: float | None = None,
              max_frames: int = DEFAULT_MAX_FRAMES, size: tuple[int, int] = DEFAULT_SIZE,
              progress: ProgressCallback | None = None, theta: np.ndarray | None = None,
              speed: float | None = None, reference: np.ndarray | None = None) -> GifInfo:
    """Write the animated GIF of a run to ``path`` atomically, frame by frame.

    Args:
        traj: the run: t (N+1,) s, pose (N+1, 3) ground frame, twist, omega (N+1, n) rad/s.
        robot: the robot that made it (shapes, wheel names).
        path: target file ending in .gif (or no extension; another is an OptionError);
            temporary file beside it, renamed when complete (OutputError if it cannot be written).
        fps: frames per simulated second; None = one per trajectory row, capped at 50 per played second.
        max_frames: at most this many frames; longer runs are subsampled evenly in time.
        size: (width, height) in pixels; fonts and lines scale with it.
        progress: called as progress(done, total) after each frame.
        theta: optional per-row wheel angles (N+1, n), radians from body x; default the
            run's steering and castor angles (or, without them, steering along the twist).
            A wheel that slips (sideways, or fighting the others) is outlined in the slip colour.
        speed: play this many times faster than real time (the clock shows simulated time);
            None = :func:`auto_speed` (real time up to 60 s, faster for longer runs).
        reference: optional (P, 2+) ground-frame path in m drawn under the trail, wide and
            pale (``wheelsim follow``'s path), and kept in view.

    Returns:
        GifInfo: frames, states, timing and why it was subsampled (for the CLI's stderr note).

    Raises:
        OutputError: the run cannot be drawn (non-finite poses, or beyond 1e12 m).
        OptionError: a bad option, or a frame longer than a GIF can hold at this speed.
    """
    from PIL import ImageDraw, ImageFont

    size = plot.check_size(size, "size")
    plot.check_extension(path, ".gif", "path")
    check_frame_options(fps, max_frames, speed)
    reference = plot.check_picture_inputs(traj, robot, theta, reference)
    plot.check_drawable(traj, path)
    T = traj.duration
    played = auto_speed(T) if speed is None else float(speed)
    note = None if speed is not None or played == 1.0 else f"as the run is longer than {REAL_TIME_MAX:g} s (speed=1: real time)"
    plan = plan_frames(traj.t, fps, max_frames, played)
    fp = draw.footprint(robot)
    rows = plan.rows
    ext_rows = draw.extent_rows(traj.pose)

    def angles_at(r: np.ndarray) -> np.ndarray:
        if theta is None:
            return draw.trajectory_angles(robot, fp, traj, r)
        return draw.path_angles(robot, fp, traj.twist[r], np.asarray(theta)[r])

    scale = plot.font_scale(size, (480, 480))
    font = ImageFont.load_default(size=max(8, round(14 * scale)))
    # The clock sits in the title band at the top right, clear of the axes and their ticks;
    # the title keeps clear of its widest reading.
    clock_right = (size[0] - round(6 * scale), round(4 * scale))
    suffix = f"  ({played:g}x)" if played != 1.0 else ""
    widest = max((f"t = {traj.t[r]:.2f} s{suffix}" for r in (0, -1)), key=lambda text: font.getlength(text))
    clock_px = font.getlength(widest) + 6 * scale + 3
    bg, pix, scale, mpp, trail_rows, trail_breaks = _background(traj, robot, fp, angles_at(ext_rows), ext_rows,
                                                                size, reference, clock_px)
    factor = draw.enlargement(fp, mpp, min(size), plot.MIN_WHEEL_PX)
    fpd = draw.enlarged(fp, factor)

    # Everything that moves, for every frame at once, already in pixels: (F, ...) arrays.
    poses = traj.pose[rows]
    a = angles_at(rows)
    signs = draw.wheel_signs(fp, traj.wheels, traj.omega[rows])
    body = pix(draw.to_world(fp.body, poses))                                      # (F, 4, 2)
    heading = pix(draw.to_world(fp.heading, poses))                                # (F, 3, 2)
    wheels = pix(draw.to_world(draw.wheel_polygons(fpd, a), poses, per_pose=True))                 # (F, n, 4, 2)
    stripes = pix(draw.to_world(draw.wheel_stripes(fpd, a), poses, per_pose=True))                 # (F, n, K, 2, 2)
    # tyres a few pixels wide: a slim spin arrow and no stripes, or nothing dark is left to see
    narrow = draw.narrow_tyres(fpd, mpp, NARROW_TYRE_PX)
    arrows = pix(draw.to_world(draw.spin_arrows(fpd, signs, a, spread=0.35 if narrow else 0.7), poses,
                               per_pose=True))                                                       # (F, n, 3, 2)
    # The trail: the path decimated to a pixel (once, by the background), plus each frame's own pose.
    # A retraced lap is not drawn again (trail_breaks): it goes over trail drawn already.
    trail = pix(traj.pose[trail_rows, :2])
    piece_end = np.r_[np.flatnonzero(trail_breaks), len(trail_rows) - 1]  # last trail index of each piece
    has_stripe = np.isfinite(stripes[..., 0, 0]) & (not narrow)
    has_arrow = np.isfinite(arrows[..., 0, 0])
    tyre = [INDEX["wheel"] if d else INDEX["free"] for d in fp.driven]
    # tyres that touch (the seed's mecanum) stay apart by a thin paper-white edge
    # (a narrow tyre keeps its own colour to the edge: a paper edge would leave no dark tyre)
    edge = np.array([t if narrow else INDEX["paper"] for t in tyre], np.int64)
    outline = np.where(draw.skidding(robot, traj, rows), INDEX["skid"], edge[None, :])
    skid_width = max(2, round(3 * scale))
    trail_width = max(1, round(2 * scale))

    canvas = bg.copy()  # background plus the trail so far
    previous: np.ndarray | None = None
    total = len(rows)
    kept = 0  # trail rows drawn onto the canvas so far
    last_xy: list[float] | None = None
    with atomic_file(os.fspath(path), "wb") as f:
        _write_header(f, size, bg.getpalette() or [])
        for k, row in enumerate(rows):
            upto = int(np.searchsorted(trail_rows, row, side="right"))  # trail rows <= this row
            if upto > kept:
                start = max(kept - 1, 0)
                # one line per piece: no segment across a break
                cuts = piece_end[(piece_end >= start) & (piece_end < upto - 1)] + 1
                for a, b in zip(np.r_[start, cuts], np.r_[cuts, upto], strict=True):
                    if b - a > 1:
                        ImageDraw.Draw(canvas).line(_flat(trail[a:b]), fill=INDEX["trail"], width=trail_width,
                                                    joint="curve")
                kept = int(upto)
            frame = canvas.copy()
            d = ImageDraw.Draw(frame)
            here = pix(traj.pose[row, :2])
            # from the last trail point to the robot, unless the robot is on a retraced stretch
            if kept == 0 or kept == len(trail_rows) or not trail_breaks[kept - 1]:
                last_xy = _flat(trail[kept - 1]) if kept else _flat(here)
                d.line(last_xy + _flat(here), fill=INDEX["trail"], width=trail_width)
            d.polygon(_flat(body[k]), fill=INDEX["body"], outline=INDEX["edge"])
            for i in range(fp.n):
                skids = outline[k, i] == INDEX["skid"]
                d.polygon(_flat(wheels[k, i]), fill=tyre[i], outline=int(outline[k, i]),
                          width=skid_width if skids else 1)
                for j in np.flatnonzero(has_stripe[k, i]):
                    d.line(_flat(stripes[k, i, j]), fill=INDEX["stripe"], width=1)
            for j in np.flatnonzero(has_arrow[k]):
                d.polygon(_flat(arrows[k, j]), fill=INDEX["spin"])
            d.polygon(_flat(heading[k]), fill=INDEX["heading"])
            text = f"t = {traj.t[row]:.2f} s{suffix}"
            box = d.textbbox(clock_right, text, font=font, anchor="ra")
            d.rectangle((box[0] - 3, box[1] - 2, box[2] + 3, box[3] + 2), fill=INDEX["paper"])
            d.text(clock_right, text, fill=INDEX["text"], font=font, anchor="ra")
            previous = _write_frame(f, frame, previous, int(plan.delays[k]))
            if progress is not None:
                progress(k + 1, total)
        f.write(b";")
    return GifInfo(path=os.fspath(path), frames=total, states=len(traj.t), size=size, duration=T,
                   delay_cs=int(plan.delays.sum()), fps=total / T if T > 0 else 0.0, reason=plan.reason,
                   speed=played, speed_note=note, enlarged=factor)


def _write_header(f: IO[bytes], size: tuple[int, int], palette: list[int]) -> None:
    """GIF89a header, a 256-colour global palette and the NETSCAPE2.0 loop-forever block."""
    table = bytes(palette[:768]) + bytes(768 - min(len(palette), 768))
    f.write(b"GIF89a" + struct.pack("<HHBBB", size[0], size[1], 0xF7, 0, 0) + table)
    f.write(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")


def _write_frame(f: IO[bytes], frame: Any, previous: np.ndarray | None, delay_cs: int) -> np.ndarray:
    """Encode one frame as the rectangle that changed since ``previous`` (disposal 1: keep).

    Returns this frame's pixels for the next comparison. A frame identical to the one
    before still gets a 1x1 image so frame count and delays stay as planned.
    """
    from PIL import GifImagePlugin

    now = np.asarray(frame)
    if previous is None:
        box = (0, 0, now.shape[1], now.shape[0])
    else:
        changed = now != previous
        ys = np.flatnonzero(changed.any(axis=1))
        if ys.size == 0:
            box = (0, 0, 1, 1)
        else:
            xs = np.flatnonzero(changed[ys[0]: ys[-1] + 1].any(axis=0))
            box = (int(xs[0]), int(ys[0]), int(xs[-1]) + 1, int(ys[-1]) + 1)
    part = frame.crop(box) if box != (0, 0, now.shape[1], now.shape[0]) else frame
    # getdata writes the graphic control block (delay in ms -> cs, disposal) and LZW data.
    for chunk in GifImagePlugin.getdata(part, offset=box[:2], duration=delay_cs * 10, disposal=1):
        f.write(chunk)
    return now
