"""The HTML page: one self-contained file (no network) that plays a run.

The page draws the robot to scale (body, tyres, roller stripes, spin arrows, heading, slip
outline: the colours of :mod:`colours`) on its path, and plays the run with play/pause, a
time slider and a speed control; beside it the wheel-speed, u/v, r (and steering) panels
with a cursor at the current time. Everything it needs is inlined: the data as JSON, the
drawing as a small script, no fonts or libraries fetched.

Runs of any length: the slider steps through at most :data:`MAX_FRAMES` rows of the run
(every row when it has fewer), each drawn exactly at that row's pose; the path is decimated
as the PNG's (decimate.path_pieces: half a pixel of a :data:`PATH_VIEW_PX` view for each
stretch, a lap retraced not drawn again, a null in the page's path where the pen lifts),
and the panels to :data:`PANEL_COLUMNS` columns with every column's extremes kept, as the
PNG is. A test drives it in headless Chromium (tests/test_html.py).

For scripts and tests the page exposes ``window.wheelsim``: ``frames`` (count),
``setFrame(k)``, ``state()`` ({row, t, x, y, psi} of the frame drawn), ``toPixel(x, y)`` and
``toWorld(px, py)`` (canvas pixels of the robot layer), and ``play()`` / ``pause()``.
"""

from __future__ import annotations

import html as _html
import json
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.robot import Robot
from ..output.atomic import atomic_file
from ..simulation.trajectory import Trajectory
from . import colours as C
from . import decimate, draw, plot
from .animate import auto_speed

MAX_FRAMES = 2000
"""At most this many rows of a run become slider positions."""
PANEL_COLUMNS = 460
"""Panels are decimated to this many columns (extremes kept): the panels' plot width in pixels."""
PATH_VIEW_PX = 600.0
"""The path is decimated to half a pixel of a view this wide (the page's view is 560 pixels)."""
MAX_PATH_POINTS = 20_000
"""A path that still has more points (hundreds of laps of one circle) is decimated coarser
until it fits; the page then says to how many pixels it is drawn."""


@dataclass(frozen=True)
class HtmlInfo:
    """What :func:`write_html` wrote: path, frames (slider positions), states (N+1), speed (default playback)."""

    path: str
    frames: int
    states: int
    speed: float


def _round(a: np.ndarray, digits: int = 6) -> list[Any]:
    """Arrays as JSON lists with ``digits`` significant digits (the page draws, it does not compute)."""
    a = np.asarray(a, float)
    flat: list[Any] = [float(f"{v:.{digits}g}") if np.isfinite(v) else None for v in a.ravel().tolist()]
    if a.ndim > 1:
        nested: list[Any] = np.array(flat, dtype=object).reshape(a.shape).tolist()
        return nested
    return flat


def page_data(traj: Trajectory, robot: Robot, theta: np.ndarray | None = None,
              reference: np.ndarray | None = None) -> dict[str, object]:
    """Everything the page draws, as JSON-ready data (decimated; bounded whatever N)."""
    fp = draw.footprint(robot)
    n_states = len(traj.t)
    rows = (np.arange(n_states) if n_states <= MAX_FRAMES
            else np.unique(np.round(np.linspace(0, n_states - 1, MAX_FRAMES)).astype(np.int64)))

    def angles_at(r: np.ndarray) -> np.ndarray:
        if theta is None:
            return draw.trajectory_angles(robot, fp, traj, r)
        return draw.path_angles(robot, fp, traj.twist[r], np.asarray(theta)[r])

    ext_rows = draw.extent_rows(traj.pose)
    box = plot.include_path(draw.extent(fp, traj.pose[ext_rows], angles_at(ext_rows)), reference)
    span = max(box[1] - box[0], box[3] - box[2], 4 * fp.size / 3)
    # as the PNG and GIF: a lap retraced is not drawn again (breaks), so the page is bounded by its view
    tol = plot.PATH_TOL_PX
    path_idx, breaks = decimate.path_pieces(traj.pose[:, :2], PATH_VIEW_PX / span, tol, box)
    while len(path_idx) > MAX_PATH_POINTS:  # a path that still covers much of the view: coarser
        tol *= 2.0
        path_idx, breaks = decimate.path_pieces(traj.pose[:, :2], PATH_VIEW_PX / span, tol, box)
    # the points with a null after each one whose segment is not drawn (the page lifts the pen there)
    gaps = np.r_[0, np.cumsum(breaks), int(breaks.sum())]  # breaks after the points before index j
    trail = np.searchsorted(path_idx, rows, side="right")
    path_points: list[object] = list(_round(traj.pose[path_idx, :2], 7))
    for i in np.flatnonzero(breaks)[::-1]:
        path_points.insert(int(i) + 1, None)
    t = traj.t
    drawstyle = "line" if traj.interp == "linear" else "step"
    col = {name: j for j, name in enumerate(traj.wheels)}
    driven = [i for i, name in enumerate(fp.names) if name in col]
    panels: list[dict[str, object]] = []
    if driven:
        cols = [col[fp.names[i]] for i in driven]
        om = traj.omega[:, cols]
        r_om = decimate.column_rows(t, om, PANEL_COLUMNS)
        limited = plot.limited_rows(traj.omega, traj.command)
        wheel_panel: dict[str, object] = {"title": "wheel speeds", "unit": "rad/s", "style": drawstyle}
        series: list[dict[str, object]] = []
        if limited is not None and traj.command is not None and limited.any():
            # the commands the limits changed: their extremes kept too, shown only where limited
            r_om = np.union1d(r_om, decimate.column_rows(t, traj.command, PANEL_COLUMNS))
            wheel_panel["limited"] = [[float(f"{a:.9g}"), float(f"{b:.9g}")]
                                      for a, b in plot.limited_spans(t, limited, PANEL_COLUMNS)]
            for j, i in enumerate(driven):
                mask = limited[r_om, cols[j]]
                show = mask | np.r_[False, mask[:-1]]  # a held step needs its next row
                cmd = np.where(show, traj.command[r_om, cols[j]], np.nan)
                series.append({"label": f"{i} {fp.names[i]}", "y": _round(om[r_om, j]),
                               "cmd": _round(cmd) if mask.any() else None})
        else:
            series = [{"label": f"{i} {fp.names[i]}", "y": _round(om[r_om, j])} for j, i in enumerate(driven)]
        wheel_panel["t"] = _round(t[r_om])
        wheel_panel["series"] = series
        panels.append(wheel_panel)
    r_tw = decimate.column_rows(t, traj.twist, PANEL_COLUMNS)
    panels.append({"title": "body velocity", "unit": "m/s", "style": drawstyle, "t": _round(t[r_tw]),
                   "series": [{"label": "u forward", "y": _round(traj.twist[r_tw, 0])},
                              {"label": "v left", "y": _round(traj.twist[r_tw, 1])}]})
    panels.append({"title": "yaw rate", "unit": "rad/s", "style": drawstyle, "t": _round(t[r_tw]),
                   "series": [{"label": "r yaw", "y": _round(traj.twist[r_tw, 2])}]})
    steer_cols = plot.steering_columns(robot, fp)
    if steer_cols:
        st = np.degrees(angles_at(r_tw))
        panels.append({"title": "steering", "unit": "deg", "style": "line", "t": _round(t[r_tw]),
                       "series": [{"label": f"{i} {fp.names[i]}", "y": _round(st[:, i])} for i in steer_cols]})
    a = angles_at(rows)
    stripes = [[seg for seg in fp.stripes[i].tolist() if all(np.isfinite(np.ravel(seg)))] for i in range(fp.n)]
    data: dict[str, object] = {
        "name": robot.name,
        "duration": traj.duration,
        "speed": auto_speed(traj.duration),
        "box": list(box),
        "robot": {
            "body": fp.body.tolist(), "heading": fp.heading.tolist(), "names": list(fp.names),
            "kind": list(fp.kind), "driven": [bool(d) for d in fp.driven], "centre": fp.centre.tolist(),
            "offset": fp.offset.tolist(), "half": fp.half.tolist(), "stripes": stripes, "size": fp.size,
        },
        "frames": {
            "row": rows.tolist(), "t": traj.t[rows].tolist(), "pose": traj.pose[rows].tolist(),
            "angle": _round(a), "sign": draw.wheel_signs(fp, traj.wheels, traj.omega[rows]).astype(int).tolist(),
            "skid": draw.skidding(robot, traj, rows).astype(int).tolist(),
            # how many path points lie at or before each frame's row: the trail so far
            # (entries of "path", its nulls included; past the null when the robot is on a retraced stretch)
            "trail": (trail + gaps[trail]).tolist(),
        },
        "path": path_points,
        "path_tol_px": 0.0 if tol == plot.PATH_TOL_PX else (tol + decimate.RETRACE_BOUND) * 560.0 / PATH_VIEW_PX,
        "panels": panels,
        "colours": {k: C.css(v) for k, v in {
            "motion": C.MOTION, "slip": C.SLIP, "body": C.BODY_FILL, "edge": C.BODY_EDGE, "wheel": C.WHEEL,
            "free": C.WHEEL_FREE, "stripe": C.STRIPE, "spin": C.SPIN, "heading": C.HEADING, "ghost": C.GHOST,
            "ink": C.INK, "muted": C.MUTED, "paper": C.PAPER, "grid": C.GRID, "limited": C.LIMITED}.items()},
        "limited_alpha": C.LIMITED_ALPHA,
    }
    if reference is not None and len(reference):
        ref = np.asarray(reference, float)[:, :2]
        data["reference"] = _round(ref[decimate.path_rows(ref * (PATH_VIEW_PX / span), plot.PATH_TOL_PX)], 9)
    return data


def html_page(traj: Trajectory, robot: Robot, *, theta: np.ndarray | None = None,
              reference: np.ndarray | None = None, title: str | None = None) -> str:
    """The page's text (see :func:`write_html`)."""
    data = page_data(traj, robot, theta, reference)
    # "</" cannot end the script early; JSON allows "<\/" as the same string
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    name = _html.escape(title or f"wheelsim: {robot.name}")
    return (_TEMPLATE.replace("@TITLE@", name).replace("@DATA@", blob)
            .replace("@CSS_MOTION@", C.css(C.MOTION)).replace("@CSS_SLIP@", C.css(C.SLIP)))


def write_html(traj: Trajectory, robot: Robot, path: str | os.PathLike[str], *, theta: np.ndarray | None = None,
               reference: np.ndarray | None = None, title: str | None = None) -> HtmlInfo:
    """Write the self-contained HTML player of a run to ``path`` atomically.

    Args:
        traj: the run (t, pose, twist, omega of its driven wheels; steering and slip if any).
        robot: the robot that made it (shapes, wheel names).
        path: target file ending in .html or .htm (or no extension; another is an OptionError).
        theta: optional per-row wheel angles (N+1, n), radians from body x.
        reference: optional (M, 2+) ground-frame path drawn under the run (``follow``'s
            reference path), m.
        title: the page's title [default "wheelsim: <robot name>"].

    Returns:
        HtmlInfo: frames the slider steps through, states, default speed-up.

    Raises:
        OutputError: the run cannot be drawn (non-finite poses, or beyond 1e12 m), or the
            file cannot be written.
    """
    text = os.fspath(path)
    if os.path.splitext(text)[1].lower() != ".htm":
        plot.check_extension(text, ".html", "path")
    reference = plot.check_picture_inputs(traj, robot, theta, reference)
    plot.check_drawable(traj, path)
    page = html_page(traj, robot, theta=theta, reference=reference, title=title)
    with atomic_file(text, "wb") as f:
        f.write(page.encode("utf-8"))
    frames = min(len(traj.t), MAX_FRAMES)
    return HtmlInfo(path=text, frames=frames, states=len(traj.t), speed=auto_speed(traj.duration))


_TEMPLATE = r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy"
      content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:">
<title>@TITLE@</title>
<style>
  body { font: 14px/1.4 system-ui, sans-serif; margin: 12px; color: #000; background: #fff; }
  h1 { font-size: 17px; margin: 0 0 8px; font-weight: 600; }
  #main { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
  #view { position: relative; width: 560px; height: 560px; border: 1px solid #ccc; }
  #view canvas { position: absolute; left: 0; top: 0; }
  #panels { display: flex; flex-direction: column; gap: 6px; }
  #panels canvas { border: 1px solid #eee; }
  .legend { font-size: 11px; display: flex; gap: 12px; flex-wrap: wrap; margin: -2px 0 4px 56px; }
  #controls { display: flex; gap: 10px; align-items: center; margin: 10px 0; flex-wrap: wrap; }
  #slider { width: 420px; }
  #readout { font-variant-numeric: tabular-nums; }
  .key { color: #555; font-size: 12px; margin-top: 6px; max-width: 900px; }
  .motion { color: @CSS_MOTION@; font-weight: 600; } .slip { color: @CSS_SLIP@; font-weight: 600; }
</style>
</head>
<body>
<h1 id="title"></h1>
<div id="controls">
  <button id="play" type="button">play</button>
  <input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="time">
  <label>speed <select id="speed"></select></label>
  <span id="readout"></span>
</div>
<div id="main">
  <div id="view"><canvas id="scene"></canvas><canvas id="robot"></canvas></div>
  <div id="panels"></div>
</div>
<p class="key">Drawn to scale from above, x east, y north (metres). <span class="motion">Blue</span>: the path
(faint ahead, solid behind). Grey body, black heading mark; dark tyres (pale without a motor) with roller
stripes and a white arrow for the way each wheel spins; a <span class="slip">vermillion</span> outline: the
wheel slips. The clock shows simulated time; the speed plays it faster or slower.<span id="refkey"></span></p>
<script id="wheelsim-data" type="application/json">@DATA@</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("wheelsim-data").textContent);
  const R = D.robot, F = D.frames, K = D.colours;
  const nF = F.t.length;
  if (D.reference) document.getElementById("refkey").textContent = " Wide pale grey: the path asked for.";
  document.getElementById("title").textContent = D.name + ": " + D.duration + " s" +
    (D.path_tol_px ? " (path drawn to " + D.path_tol_px.toFixed(1) + " px: it has too many laps for more)" : "");
  const scene = document.getElementById("scene"), layer = document.getElementById("robot");
  const W = 560, H = 560, M = 36;
  for (const c of [scene, layer]) { c.width = W; c.height = H; }
  // equal scale: the run's box in metres into the square view, margin M pixels
  const box = D.box, minSpan = 4 * R.size / 3;
  let bw = Math.max(box[1] - box[0], minSpan), bh = Math.max(box[3] - box[2], minSpan);
  const s = Math.min((W - 2 * M) / bw, (H - 2 * M) / bh) / 1.08;
  const cx = (box[0] + box[1]) / 2, cy = (box[2] + box[3]) / 2;
  const toPixel = (x, y) => [W / 2 + (x - cx) * s, H / 2 - (y - cy) * s];
  const toWorld = (px, py) => [cx + (px - W / 2) / s, cy - (py - H / 2) / s];

  function niceStep(span, n) {
    const raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  }
  function drawScene() {
    const g = scene.getContext("2d");
    g.fillStyle = K.paper; g.fillRect(0, 0, W, H);
    const [x0, y1] = toWorld(0, 0), [x1, y0] = toWorld(W, H);
    const step = niceStep(Math.max(x1 - x0, y1 - y0), 8);
    g.strokeStyle = K.grid; g.lineWidth = 1; g.fillStyle = K.muted; g.font = "11px sans-serif";
    for (let i = Math.ceil(x0 / step); i * step <= x1; i++) { const x = i * step;  // multiples, not sums: 0 stays 0
      const [px] = toPixel(x, 0); g.beginPath(); g.moveTo(px, 0); g.lineTo(px, H); g.stroke();
      if (px > 30) g.fillText(+x.toPrecision(6) + "", px + 2, H - 4);
    }
    for (let i = Math.ceil(y0 / step); i * step <= y1; i++) { const y = i * step;
      const [, py] = toPixel(0, y); g.beginPath(); g.moveTo(0, py); g.lineTo(W, py); g.stroke();
      if (py < H - 18) g.fillText(+y.toPrecision(6) + "", 2, py - 2);  // clear of the x labels
    }
    // the path asked for (follow): wide and pale under everything, as in the PNG and GIF
    if (D.reference) { g.save(); g.lineCap = "round"; g.lineJoin = "round";
      polyline(g, D.reference, D.reference.length, K.ghost, 5); g.restore(); }
    polyline(g, D.path, D.path.length, K.motion, 1.2, [5, 4], 0.45);
  }
  function polyline(g, pts, n, colour, width, dash, alpha) {
    if (n < 1) return;
    g.save(); g.strokeStyle = colour; g.lineWidth = width; g.setLineDash(dash || []);
    g.globalAlpha = alpha === undefined ? 1 : alpha;
    g.beginPath();
    let pen = false;  // a null lifts the pen: the path goes over ground it has drawn already
    for (let i = 0; i < n; i++) {
      if (pts[i] === null) { pen = false; continue; }
      const [px, py] = toPixel(pts[i][0], pts[i][1]);
      if (pen) g.lineTo(px, py); else g.moveTo(px, py);
      pen = true;
    }
    g.stroke(); g.restore();
  }
  // body-frame point -> world, at pose (x, y, psi)
  const place = (p, pose) => {
    const c = Math.cos(pose[2]), sn = Math.sin(pose[2]);
    return toPixel(pose[0] + c * p[0] - sn * p[1], pose[1] + sn * p[0] + c * p[1]);
  };
  // a wheel's local point (along x_c, y_c) -> body frame, at drive angle a
  const wheelPoint = (i, q, a) => {
    const c = Math.cos(a), sn = Math.sin(a), lx = q[0] - R.offset[i], ly = q[1];
    return [R.centre[i][0] + c * lx - sn * ly, R.centre[i][1] + sn * lx + c * ly];
  };
  function poly(g, pts, fill, stroke, width) {
    g.beginPath(); pts.forEach((p, i) => i ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])); g.closePath();
    if (fill) { g.fillStyle = fill; g.fill(); }
    if (stroke) { g.strokeStyle = stroke; g.lineWidth = width || 1; g.stroke(); }
  }
  // tyres shorter than 7 pixels are drawn that long, and the title says so
  const grow = R.half.length ? Math.max(1, 7 / (2 * Math.min(...R.half.map(h => h[0])) * s)) : 1;
  if (grow > 1) document.getElementById("title").textContent += " (wheels drawn " + grow.toPrecision(3) + "x larger to be seen)";
  function drawRobot(k) {
    const g = layer.getContext("2d");
    g.clearRect(0, 0, W, H);
    const pose = F.pose[k];
    // the trail so far, solid, on this layer under the robot (path rows up to this frame's row)
    const trail = D.path.slice(0, F.trail[k]).concat([[pose[0], pose[1]]]);
    polyline(g, trail, trail.length, K.motion, 2);
    poly(g, R.body.map(p => place(p, pose)), K.body, K.edge, 1);
    for (let i = 0; i < R.names.length; i++) {
      const a = F.angle[k][i], h = [R.half[i][0] * grow, R.half[i][1] * grow];
      const corners = [[h[0], h[1]], [-h[0], h[1]], [-h[0], -h[1]], [h[0], -h[1]]];
      const skid = F.skid[k][i] === 1;
      poly(g, corners.map(q => place(wheelPoint(i, q, a), pose)), R.driven[i] ? K.wheel : K.free,
           skid ? K.slip : K.paper, skid ? 3 : 1);
      g.strokeStyle = K.stripe; g.lineWidth = 1;
      for (const seg of R.stripes[i]) {
        const p0 = place(wheelPoint(i, [seg[0][0] * grow, seg[0][1] * grow], a), pose);
        const p1 = place(wheelPoint(i, [seg[1][0] * grow, seg[1][1] * grow], a), pose);
        g.beginPath(); g.moveTo(p0[0], p0[1]); g.lineTo(p1[0], p1[1]); g.stroke();
      }
      const sg = F.sign[k][i];
      if (sg !== 0) {
        const tri = [[0.8 * h[0], 0], [-0.45 * h[0], 0.7 * h[1]], [-0.45 * h[0], -0.7 * h[1]]].map(q => [q[0] * sg, q[1] * sg]);
        poly(g, tri.map(q => place(wheelPoint(i, q, a), pose)), K.spin);
      }
    }
    poly(g, R.heading.map(p => place(p, pose)), K.heading);
  }
  // panels: one canvas each, lines told apart by dash pattern, a cursor at the current time
  const dashes = [[], [6, 3], [2, 3], [8, 3, 2, 3]];
  const PW = 520, PH = 130, PL = 56, PR = 8, PT = 18, PB = 20;
  const panelBox = document.getElementById("panels");
  const panels = D.panels.map(p => {
    const wrap = document.createElement("div"); wrap.style.position = "relative";
    wrap.style.width = PW + "px"; wrap.style.height = PH + "px";
    const base = document.createElement("canvas"), cur = document.createElement("canvas");
    for (const c of [base, cur]) { c.width = PW; c.height = PH; c.style.position = "absolute"; c.style.left = "0"; c.style.top = "0"; }
    cur.className = "cursor";
    wrap.appendChild(base); wrap.appendChild(cur); panelBox.appendChild(wrap);
    let lo = 0, hi = 0;
    for (const sr of p.series) for (const v of sr.y) if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    // commands the limits changed stay in view unless far beyond what the wheels did
    const top = Math.max(Math.abs(lo), Math.abs(hi), 0.1);
    for (const sr of p.series) for (const v of (sr.cmd || [])) if (v !== null && Math.abs(v) <= 3 * top) {
      lo = Math.min(lo, v); hi = Math.max(hi, v); }
    const pad = Math.max(hi - lo, 0.1) * 0.12; lo -= pad; hi += pad;
    const t0 = F.t[0], t1 = F.t[nF - 1] > t0 ? F.t[nF - 1] : t0 + 1;
    const X = t => PL + (t - t0) / (t1 - t0) * (PW - PL - PR);
    const Y = v => PT + (hi - v) / (hi - lo) * (PH - PT - PB);
    const g = base.getContext("2d");
    g.fillStyle = K.paper; g.fillRect(0, 0, PW, PH);
    g.strokeStyle = K.grid; g.strokeRect(PL, PT, PW - PL - PR, PH - PT - PB);
    g.fillStyle = K.ink; g.font = "12px sans-serif"; g.fillText(p.title + " [" + p.unit + "]", PL, 13);
    // yellow bands: where the motor limits changed a command (behind the grid and the lines)
    g.save(); g.fillStyle = K.limited; g.globalAlpha = D.limited_alpha;
    for (const [a, b] of (p.limited || [])) g.fillRect(X(a), PT, Math.max(1, X(b) - X(a)), PH - PT - PB);
    g.restore();
    g.fillStyle = K.muted; g.font = "10px sans-serif";
    const vs = niceStep(hi - lo, 4);
    for (let i = Math.ceil(lo / vs); i * vs <= hi; i++) { const v = i * vs;
      g.strokeStyle = K.grid; g.beginPath(); g.moveTo(PL, Y(v)); g.lineTo(PW - PR, Y(v)); g.stroke();
      g.fillText(+v.toPrecision(4) + "", 4, Y(v) + 3);
    }
    const ts = niceStep(t1 - t0, 6);
    g.textAlign = "center";
    for (let i = Math.ceil(t0 / ts); i * ts <= t1; i++) {
      const t = i * ts; g.fillText(+t.toPrecision(6) + "", Math.min(X(t), PW - 16), PH - 6);
    }
    g.textAlign = "start";
    // equal series are one line labelled with every name
    const groups = [];
    p.series.forEach(sr => {
      const same = groups.find(gr => gr.y.length === sr.y.length &&
        gr.y.every((v, i) => Math.abs(v - sr.y[i]) <= 1e-9 * Math.max(1, Math.abs(v))));
      if (same) { same.label += " = " + sr.label; same.cmds.push(sr.cmd); }
      else groups.push({ label: sr.label, y: sr.y, cmds: [sr.cmd] });
    });
    const clip = (y) => Math.max(PT, Math.min(PH - PB, y));
    const legend = document.createElement("div"); legend.className = "legend";
    groups.forEach((gr, j) => {
      g.save(); g.strokeStyle = K.ink; g.lineWidth = 1.3; g.setLineDash(dashes[j % dashes.length]);
      g.beginPath();
      for (let i = 0; i < p.t.length; i++) {
        const x = X(p.t[i]), y = Y(gr.y[i] === null ? 0 : gr.y[i]);
        if (i === 0) g.moveTo(x, y);
        else { if (p.style === "step") g.lineTo(x, Y(gr.y[i - 1] === null ? 0 : gr.y[i - 1])); g.lineTo(x, y); }
      }
      g.stroke(); g.restore();
      // the command, thin and grey in the wheel's dash, where the limits changed it
      for (const cmd of gr.cmds) {
        if (!cmd) continue;
        g.save(); g.strokeStyle = K.muted; g.lineWidth = 1; g.setLineDash(dashes[j % dashes.length]);
        g.beginPath(); let on = false;
        for (let i = 0; i < p.t.length; i++) {
          if (cmd[i] === null) { on = false; continue; }
          const x = X(p.t[i]), y = clip(Y(cmd[i]));
          if (!on) { g.moveTo(x, y); on = true; }
          else { if (p.style === "step") g.lineTo(x, clip(Y(cmd[i - 1]))); g.lineTo(x, y); }
        }
        g.stroke(); g.restore();
      }
      // the key sits under the panel, never over its lines
      const item = document.createElement("span");
      const ns = "http://www.w3.org/2000/svg", svg = document.createElementNS(ns, "svg"), ln = document.createElementNS(ns, "line");
      svg.setAttribute("width", "26"); svg.setAttribute("height", "8");
      ln.setAttribute("x1", "0"); ln.setAttribute("y1", "4"); ln.setAttribute("x2", "26"); ln.setAttribute("y2", "4");
      ln.setAttribute("stroke", K.ink); ln.setAttribute("stroke-width", "1.5");
      if (dashes[j % dashes.length].length) ln.setAttribute("stroke-dasharray", dashes[j % dashes.length].join(" "));
      svg.appendChild(ln); item.appendChild(svg); item.appendChild(document.createTextNode(" " + gr.label));
      legend.appendChild(item);
    });
    if (p.limited && p.limited.length) {
      const item = document.createElement("span");
      item.innerHTML = '<span style="display:inline-block;width:22px;height:9px;background:' + K.limited +
        ';opacity:' + D.limited_alpha + '"></span> limited: the motor limits changed the command ' +
        '(<span style="color:' + K.muted + '">thin grey</span>)';
      legend.appendChild(item);
    }
    panelBox.appendChild(legend);
    return { cur, X };
  });
  function drawCursors(t) {
    for (const p of panels) {
      const g = p.cur.getContext("2d"); g.clearRect(0, 0, PW, PH);
      g.strokeStyle = K.motion; g.lineWidth = 1.5; g.beginPath();
      const x = Math.round(p.X(t)) + 0.5; g.moveTo(x, PT); g.lineTo(x, PH - PB); g.stroke();
    }
  }
  // controls
  const slider = document.getElementById("slider"), readout = document.getElementById("readout");
  const speedSel = document.getElementById("speed"), playBtn = document.getElementById("play");
  slider.max = String(nF - 1);
  const speeds = [0.1, 0.25, 0.5, 1, 2, 5, 10, 20, 50, 100, 1000, 10000];
  if (!speeds.includes(D.speed)) speeds.push(D.speed);
  speeds.sort((a, b) => a - b).forEach(v => {
    const o = document.createElement("option"); o.value = String(v); o.textContent = v + "x";
    if (v === D.speed) o.selected = true; speedSel.appendChild(o);
  });
  let frame = 0, playing = false, simT = F.t[0], last = null;
  const deg = r => r * 180 / Math.PI;
  function show(k) {
    frame = Math.max(0, Math.min(nF - 1, k | 0));
    slider.value = String(frame);
    const p = F.pose[frame];
    drawRobot(frame); drawCursors(F.t[frame]);
    readout.textContent = "t = " + F.t[frame].toFixed(2) + " s   x = " + p[0].toFixed(3) + " m   y = " +
      p[1].toFixed(3) + " m   psi = " + deg(p[2]).toFixed(1) + " deg";
  }
  function frameAt(t) {  // the last frame at or before simulated time t
    let lo = 0, hi = nF - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (F.t[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  function tick(now) {
    if (!playing) return;
    if (last !== null) simT += (now - last) / 1000 * Number(speedSel.value);
    last = now;
    if (simT >= F.t[nF - 1]) { simT = F.t[nF - 1]; show(nF - 1); pause(); return; }
    show(frameAt(simT));
    requestAnimationFrame(tick);
  }
  function play() {
    if (frame >= nF - 1) { frame = 0; }
    simT = F.t[frame]; playing = true; last = null; playBtn.textContent = "pause"; requestAnimationFrame(tick);
  }
  function pause() { playing = false; playBtn.textContent = "play"; }
  playBtn.addEventListener("click", () => (playing ? pause() : play()));
  slider.addEventListener("input", () => { pause(); show(Number(slider.value)); });
  drawScene(); show(0);
  window.wheelsim = {
    frames: nF, setFrame: show, play, pause, toPixel, toWorld,
    state: () => ({ row: F.row[frame], t: F.t[frame], x: F.pose[frame][0], y: F.pose[frame][1], psi: F.pose[frame][2], frame }),
    playing: () => playing,
  };
})();
</script>
</body>
</html>
"""
