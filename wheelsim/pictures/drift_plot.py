"""The drift study's PNG: where the real robot ends up around where its odometry says it is.

Three panels: (1) the odometry's path with the 95 % ellipses of the true position around it
at a few times, Monte Carlo (solid) and first-order prediction (dashed), magnified by a
stated factor when they would be too small to see; (2) the end, to true scale in mm: the
cloud of true end positions around the odometry's mean end, with both ellipses; (3) the
error's standard deviations against time, Monte Carlo and predicted.

matplotlib is imported inside the function; output is deterministic (no metadata).
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..output.atomic import atomic_file
from .plot import DPI, PATH, new_figure, rgb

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
    axes = [fig.add_axes(box) for box in ((0.05, 0.12, 0.27, 0.78), (0.38, 0.12, 0.27, 0.78), (0.70, 0.12, 0.245, 0.78))]
    truth_mean = odometry - error_mean
    n = len(t) - 1
    marks = sorted({int(round(i * n / MARKS)) for i in range(1, MARKS + 1)})
    # (1) path and magnified ellipses
    ax = axes[0]
    ax.plot(odometry[:, 0], odometry[:, 1], color=rgb(PATH), lw=1.5, label="odometry (mean)")
    ax.plot(truth_mean[:, 0], truth_mean[:, 1], "--", color="grey", lw=1.0, label="truth (mean)")
    span = float(np.ptp(odometry[:, :2], axis=0).max()) or 1.0
    biggest = max(float(np.sqrt(CHI2_95 * np.linalg.eigvalsh(c[:2, :2]).max())) for c in (cov[-1], predicted[-1]))
    scale = 1.0
    if biggest > 0 and biggest < 0.05 * span:
        scale = float(10 ** math.floor(math.log10(0.1 * span / biggest)))
    for j, k in enumerate(marks):
        for c, style, label in ((cov[k], "-", "Monte Carlo 95 %"), (predicted[k], "--", "first-order 95 %")):
            e = _ellipse(c, truth_mean[k], scale)
            ax.plot(e[:, 0], e[:, 1], style, color="crimson" if style == "-" else "black", lw=1.0,
                    label=label if j == 0 else None)
    ax.plot(*odometry[0, :2], "o", color=rgb(PATH), ms=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{robot_name}: true position around the odometry" + (f" (ellipses x{scale:g})" if scale != 1 else ""),
                 fontsize=9)
    ax.set_xlabel("x [m]", fontsize=9)
    ax.set_ylabel("y [m]", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    # (2) the end, true scale, mm around the odometry's mean end
    ax = axes[1]
    end = odometry[-1, :2]
    step = max(1, len(truth_end) // CLOUD_POINTS)
    cloud = (truth_end[::step, :2] - end) * 1000.0
    ax.plot(cloud[:, 0], cloud[:, 1], ".", ms=2, color="grey", alpha=0.5, label=f"true end poses ({len(truth_end)} runs)")
    for c, style, label in ((cov[-1], "-", "Monte Carlo 95 %"), (predicted[-1], "--", "first-order 95 %")):
        e = (_ellipse(c, truth_mean[-1]) - end) * 1000.0
        ax.plot(e[:, 0], e[:, 1], style, color="crimson" if style == "-" else "black", lw=1.2, label=label)
    ax.plot(0, 0, "+", color=rgb(PATH), ms=10, mew=2, label="odometry's end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"the end, t = {t[-1]:g} s (true scale)", fontsize=9)
    ax.set_xlabel("x - x_odometry [mm]", fontsize=9)
    ax.set_ylabel("y - y_odometry [mm]", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    # (3) standard deviations over time
    ax = axes[2]
    twin = ax.twinx()
    for i, (name, colour) in enumerate((("x", "tab:blue"), ("y", "tab:green"))):
        ax.plot(t, np.sqrt(cov[:, i, i]) * 1000, "-", color=colour, lw=1.2, label=f"sd {name} [mm]")
        ax.plot(t, np.sqrt(predicted[:, i, i]) * 1000, "--", color=colour, lw=1.0)
    twin.plot(t, np.degrees(np.sqrt(cov[:, 2, 2])), "-", color="tab:orange", lw=1.2, label="sd psi [deg]")
    twin.plot(t, np.degrees(np.sqrt(predicted[:, 2, 2])), "--", color="tab:orange", lw=1.0)
    ax.set_xlabel("t [s]", fontsize=9)
    ax.set_ylabel("sd x, y [mm]", fontsize=9)
    twin.set_ylabel("sd psi [deg]", fontsize=9)
    ax.set_title("error sd: Monte Carlo (solid), first-order (dashed)", fontsize=9)
    ax.grid(True, alpha=0.3)
    lines = ax.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="upper left")
    for a in axes + [twin]:
        a.tick_params(labelsize=8)
    with atomic_file(os.fspath(path), "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
