"""The drift study's PNG: where the real robot ends up around where its odometry says it is.

Three panels: (1) the odometry's path with the 95 % ellipses of the true position around it
at a few times, Monte Carlo (solid) and first-order prediction (dashed), magnified by a
stated factor when they would be too small to see; (2) the end, to true scale in mm: the
cloud of true end positions around the odometry's mean end, with both ellipses; (3) the
error's standard deviations against time, Monte Carlo (solid) and predicted (dashed), x, y
and psi each in its own small panel (so no colour has to tell them apart).

Colours are :mod:`colours`' (one meaning each): the odometry, which is the robot's motion as it
believes it, in blue; everything else ink (black ellipses and lines, told apart by line
style; grey for the truth's mean path and the cloud). Fonts and lines follow the size.
matplotlib is imported inside the function; output is deterministic (no metadata).
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from ..output.atomic import atomic_file
from . import colours as C
from .plot import DPI, font_scale, new_figure

CLOUD_POINTS = 5000
"""Most true end poses drawn (an evenly spaced subset of the runs beyond that)."""
MARKS = 6
"""Times along the path where ellipses are drawn (besides the end)."""
CHI2_95 = 5.991464547107979


def _ellipse(cov: np.ndarray, centre: np.ndarray, scale: float = 1.0, points: int = 90) -> np.ndarray:
    """(points, 2) outline of the 95 % ellipse of ``cov`` (2, 2) around ``centre``."""
    values, vectors = np.linalg.eigh(cov[:2, :2])
    radii = np.sqrt(CHI2_95 * np.clip(values, 0.0, None)) * scale
    angle = np.linspace(0.0, 2 * math.pi, points)
    circle = np.stack([np.cos(angle) * radii[0], np.sin(angle) * radii[1]], axis=1)
    return centre[:2] + circle @ vectors.T


def write_drift_png(path: str | os.PathLike[str], robot_name: str, t: np.ndarray, odometry: np.ndarray,
                    error_mean: np.ndarray, cov: np.ndarray, predicted: np.ndarray, truth_end: np.ndarray,
                    *, size: tuple[int, int] = (1500, 520)) -> None:
    """Write the drift PNG atomically.

    Args:
        t: (N+1,) s. odometry: (N+1, 3) mean odometry pose. error_mean: (N+1, 3) mean of
        odometry - truth. cov, predicted: (N+1, 3, 3) Monte Carlo and first-order error
        covariances. truth_end: (B, 3) true end poses. Ground frame, m and rad.
    """
    fig = new_figure(size)
    k = font_scale(size, (1500, 520))
    fs, lw = 9.0 * k, k
    ink, muted, motion = C.mpl(C.INK), C.mpl(C.MUTED), C.mpl(C.MOTION)
    axes = [fig.add_axes(box) for box in ((0.05, 0.12, 0.27, 0.78), (0.38, 0.12, 0.27, 0.78))]
    # three stacked panels sharing t: sd x, sd y (mm), sd psi (deg)
    gap, bottom, top = 0.035, 0.12, 0.90
    hgt = (top - bottom - 2 * gap) / 3
    sd_axes: list[Any] = []
    for i in range(3):
        sd_axes.append(fig.add_axes((0.72, top - (i + 1) * hgt - i * gap, 0.26, hgt),
                                    sharex=sd_axes[0] if sd_axes else None))
    truth_mean = odometry - error_mean
    n = len(t) - 1
    marks = sorted({int(round(i * n / MARKS)) for i in range(1, MARKS + 1)})
    styles = (("-", "Monte Carlo 95 %", 1.2), ("--", "first-order 95 %", 1.0))
    # (1) path and magnified ellipses
    ax = axes[0]
    ax.plot(odometry[:, 0], odometry[:, 1], color=motion, lw=1.6 * lw, label="odometry (mean)")
    ax.plot(truth_mean[:, 0], truth_mean[:, 1], ":", color=muted, lw=1.2 * lw, label="truth (mean)")
    span = float(np.ptp(odometry[:, :2], axis=0).max()) or 1.0
    biggest = max(float(np.sqrt(CHI2_95 * np.linalg.eigvalsh(c[:2, :2]).max())) for c in (cov[-1], predicted[-1]))
    scale = 1.0
    if biggest > 0 and biggest < 0.05 * span:
        scale = float(10 ** math.floor(math.log10(0.1 * span / biggest)))
    for j, k_mark in enumerate(marks):
        for c, (style, label, width) in zip((cov[k_mark], predicted[k_mark]), styles, strict=True):
            e = _ellipse(c, truth_mean[k_mark], scale)
            ax.plot(e[:, 0], e[:, 1], style, color=ink, lw=width * lw, label=label if j == 0 else None)
    ax.plot(*odometry[0, :2], "o", color=motion, ms=4 * lw)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{robot_name}: true position around the odometry" + (f" (ellipses x{scale:g})" if scale != 1 else ""),
                 fontsize=fs)
    ax.set_xlabel("x [m]", fontsize=fs)
    ax.set_ylabel("y [m]", fontsize=fs)
    ax.legend(fontsize=fs * 0.8, loc="best", framealpha=0.9)
    # (2) the end, true scale, mm around the odometry's mean end
    ax = axes[1]
    end = odometry[-1, :2]
    step = max(1, len(truth_end) // CLOUD_POINTS)
    cloud = (truth_end[::step, :2] - end) * 1000.0
    ax.plot(cloud[:, 0], cloud[:, 1], ".", ms=2 * lw, color=muted, alpha=0.4, label=f"true end poses ({len(truth_end)} runs)")
    for c, (style, label, width) in zip((cov[-1], predicted[-1]), styles, strict=True):
        e = (_ellipse(c, truth_mean[-1]) - end) * 1000.0
        ax.plot(e[:, 0], e[:, 1], style, color=ink, lw=(width + 0.2) * lw, label=label)
    # a filled plus with a white rim, on top: it stays visible inside the cloud
    ax.plot(0, 0, "P", color=motion, ms=11 * lw, mec=C.mpl(C.PAPER), mew=1.2 * lw, zorder=5, label="odometry's end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"the end, t = {t[-1]:g} s (true scale)", fontsize=fs)
    ax.set_xlabel("x - x_odometry [mm]", fontsize=fs)
    ax.set_ylabel("y - y_odometry [mm]", fontsize=fs)
    ax.legend(fontsize=fs * 0.8, loc="best", framealpha=0.9)
    # (3) standard deviations over time, one quantity per panel
    for i, (a, unit, factor) in enumerate(zip(sd_axes, ("sd x [mm]", "sd y [mm]", "sd psi [deg]"),
                                              (1000.0, 1000.0, 180.0 / math.pi), strict=True)):
        a.plot(t, np.sqrt(cov[:, i, i]) * factor, "-", color=ink, lw=1.2 * lw, label="Monte Carlo")
        a.plot(t, np.sqrt(predicted[:, i, i]) * factor, "--", color=ink, lw=1.0 * lw, label="first order")
        a.set_ylabel(unit, fontsize=fs * 0.9)
        a.set_ylim(bottom=0.0)
        if i < 2:
            a.tick_params(labelbottom=False)
    sd_axes[0].set_title("error sd: Monte Carlo (solid), first-order (dashed)", fontsize=fs)
    sd_axes[0].legend(fontsize=fs * 0.75, loc="upper left", frameon=False)
    sd_axes[-1].set_xlabel("t [s]", fontsize=fs)
    for a in axes + sd_axes:
        a.grid(True, color=C.mpl(C.GRID), linewidth=0.8 * lw)
        a.set_axisbelow(True)
        a.tick_params(labelsize=fs * 0.85)
    with atomic_file(os.fspath(path), "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
