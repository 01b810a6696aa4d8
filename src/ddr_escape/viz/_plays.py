"""Drawings of a play, and the paper's Figs. 4-6 of the Section VII play.

:func:`draw_reduced_play` and :func:`draw_realistic_play` draw any
:class:`~ddr_escape.sim.SimulationResult` in the paper's colour code
(:mod:`ddr_escape.viz._style`); :func:`figure4`, :func:`figure5` and
:func:`figure6` are the paper's figures of the play of
:mod:`ddr_escape.analysis._section7`.

Figures are drawn with whatever matplotlib backend is active (Agg on a machine
without a display); the module does not switch it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from ..analysis._section7 import (  # noqa: F401  (re-exported: the old section7 path)
    PAPER_ESCAPE_TIME,
    PAPER_TERMINAL_ANGLE,
    paper_game,
    paper_initial_reduced,
    paper_initial_state,
    paper_play,
)
from ..model._terminal import usable_part
from ..sim._result import SimulationResult
from ._style import PRIMARY_LINE_COLOR, PURSUER_COLOR, ROBOT_COLOR, ROTATION_COLOR

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "draw_realistic_play",
    "draw_reduced_play",
    "figure4",
    "figure5",
    "figure6",
]


# ---------------------------------------------------------------------------- figures
def _phase_masks(result: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    """Samples where the evader rotates in place (u1 = -u2 != 0), and the others.

    Taken from the applied controls, so it holds for any play; both curves share
    the samples where the motion changes, so that they join.
    """
    u1, u2 = result.controls[:, 0], result.controls[:, 1]
    scale = result.game.evader_speed
    rot = (np.abs(u1 + u2) <= 1e-12 * scale) & (np.abs(u1) > 1e-12 * scale)
    prim = ~rot
    change = np.nonzero(rot[:-1] != rot[1:])[0]
    rot[change + 1] |= rot[change]
    prim[change] |= prim[change + 1]
    return rot, prim


def figure4(result: SimulationResult | None = None) -> Figure:
    """Fig. 4: the trajectory in reduced space (eq. 2).

    Black circle: the detection region's boundary (r_d); bold arcs: the usable
    part (eq. 7); dashed circle: the evader's radius b; blue: the primary
    portion; golden: the rotation-in-place portion.
    """
    result = paper_play() if result is None else result
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    draw_reduced_play(ax, result)
    ax.set_title("Reduced space (Fig. 4)")
    fig.tight_layout()
    return fig


def draw_reduced_play(ax: Axes, result: SimulationResult) -> None:
    """Draw a play in reduced space on ``ax``, in the paper's colour code (Fig. 4).

    Black circle r_d, bold usable arcs, dashed circle b; golden where the evader
    rotates in place, blue where it translates.
    """
    game = result.game
    a = np.linspace(0, 2 * np.pi, 721)
    rd, b = game.detection_radius, game.half_axle
    ax.plot(rd * np.sin(a), rd * np.cos(a), color="black", lw=1.0)
    for lo, hi in usable_part(game):
        s = np.linspace(lo, hi, 200)
        ax.plot(rd * np.sin(s), rd * np.cos(s), color="black", lw=4.0, solid_capstyle="butt")
    ax.plot(b * np.sin(a), b * np.cos(a), color="black", lw=1.0, ls="--")
    rot, prim = _phase_masks(result)
    x, y = result.reduced[:, 0], result.reduced[:, 1]
    ax.plot(x[rot], y[rot], color=ROTATION_COLOR, lw=2.5, label="rotation in place")
    ax.plot(x[prim], y[prim], color=PRIMARY_LINE_COLOR, lw=2.5, label="primary (translation)")
    ax.plot(x[0], y[0], "o", color="black", ms=5)
    ax.annotate("start", (x[0], y[0]), textcoords="offset points", xytext=(6, -12))
    ax.plot(x[-1], y[-1], "x", color="black", ms=8)
    # the label toward the centre, so that it stays inside the axes wherever the escape is
    ix = -1.0 if x[-1] > 0 else 1.0
    iy = -1.0 if y[-1] > 0 else 1.0
    end = "escape" if result.escape_time is not None else "end (no escape)"
    ax.annotate(end, (x[-1], y[-1]), textcoords="offset points", xytext=(7 * ix, 7 * iy),
                ha="left" if ix > 0 else "right", va="bottom" if iy > 0 else "top")
    ax.plot(0, 0, "^", color=ROBOT_COLOR, ms=7)
    ax.axhline(0, color="0.85", lw=0.7, zorder=0)
    ax.axvline(0, color="0.85", lw=0.7, zorder=0)
    ax.set_aspect("equal")
    lim = 1.15 * rd
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="lower left", fontsize=8)


def _arrow(ax, x, y, angle, length, color):
    ax.annotate(
        "",
        xy=(x + length * np.cos(angle), y + length * np.sin(angle)),
        xytext=(x, y),
        arrowprops={"arrowstyle": "->", "color": color, "lw": 1.3},
    )


def _world_limits(result: SimulationResult, margin: float) -> tuple[float, float, float, float]:
    st = result.states
    rd = result.game.detection_radius
    xs = np.concatenate([st[:, 0] - rd, st[:, 0] + rd, st[:, 2]])
    ys = np.concatenate([st[:, 1] - rd, st[:, 1] + rd, st[:, 3]])
    return xs.min() - margin, xs.max() + margin, ys.min() - margin, ys.max() + margin


def figure5(result: SimulationResult | None = None, markers: int = 9) -> Figure:
    """Fig. 5: the players' trajectories in realistic space (eq. 1).

    Blue squares and arrows: the pursuer's positions and motion directions; red
    dots and arrows: the evader's positions and headings (the arrow shows the
    heading θ_e; during the backward translation it points away from the
    direction of motion). Circles: the detection region, centred at the
    pursuer, at the start and at the escape.
    """
    result = paper_play() if result is None else result
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    draw_realistic_play(ax, result, markers)
    title = "Realistic space (Fig. 5)"
    if result.escape_time is not None:
        title += f": escape at t = {result.escape_time:.4f} s"
    ax.set_title(title)
    fig.tight_layout()
    return fig


def draw_realistic_play(ax: Axes, result: SimulationResult, markers: int = 9) -> None:
    """Draw a play in realistic space on ``ax`` (Fig. 5).

    Blue squares and arrows: the pursuer; red dots and arrows: the evader and its
    heading; circles: the detection region at the start (solid) and at the end
    (dashed).
    """
    game = result.game
    st = result.states
    ax.plot(st[:, 0], st[:, 1], color=PURSUER_COLOR, lw=1.2)
    ax.plot(st[:, 2], st[:, 3], color=ROBOT_COLOR, lw=1.2)
    idx = np.unique(np.linspace(0, result.times.size - 1, markers).round().astype(int))
    if result.switch_times.size:
        k = int(np.argmin(np.abs(result.times - result.switch_times[0])))
        idx = np.union1d(idx, [k])
    arrow = 0.35 * game.half_axle
    for k in idx:
        ax.plot(st[k, 0], st[k, 1], "s", color=PURSUER_COLOR, ms=6)
        if result.controls[k, 2] > 0:
            _arrow(ax, st[k, 0], st[k, 1], result.controls[k, 3], arrow, PURSUER_COLOR)
        ax.plot(st[k, 2], st[k, 3], "o", color=ROBOT_COLOR, ms=5)
        _arrow(ax, st[k, 2], st[k, 3], st[k, 4], arrow, ROBOT_COLOR)
    for k, ls in ((0, "-"), (-1, "--")):
        ax.add_patch(
            Circle((st[k, 0], st[k, 1]), game.detection_radius, fill=False, color="black",
                   lw=1.0, ls=ls)
        )
    x0, x1, y0, y1 = _world_limits(result, 0.3)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.plot([], [], "s", color=PURSUER_COLOR, label="pursuer (region centre)")
    ax.plot([], [], "o", color=ROBOT_COLOR, label="evader (robot), arrow = heading")
    ax.plot([], [], "-", color="black", lw=1.0, label="detection region at start")
    ax.plot([], [], "--", color="black", lw=1.0, label="detection region at the end")
    ax.legend(loc="best", fontsize=7)


def figure6(result: SimulationResult | None = None, times: tuple[float, ...] = (0.0, 1.0, 2.0)
            ) -> Figure:
    """Fig. 6: snapshots at t = 0, 1, 2 s and at the escape.

    Blue square: the pursuer; red dot with arrow: the evader and its heading;
    dashed circle: the detection region, centred at the pursuer (the paper's
    caption says "centered at the evader's position", but the region is the
    pursuer's). Blue and red curves: the full trajectories.
    """
    result = paper_play() if result is None else result
    game = result.game
    st = result.states
    end = result.escape_time if result.escape_time is not None else float(result.times[-1])
    snaps = [t for t in times if t <= end] + [end]
    n = len(snaps)
    cols = 2
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(8, 4 * rows), squeeze=False)
    lims = _world_limits(result, 0.3)
    for ax, t in zip(axes.ravel(), snaps, strict=False):
        k = int(np.argmin(np.abs(result.times - t)))
        ax.plot(st[:, 0], st[:, 1], color=PURSUER_COLOR, lw=1.0)
        ax.plot(st[:, 2], st[:, 3], color=ROBOT_COLOR, lw=1.0)
        ax.add_patch(Circle((st[k, 0], st[k, 1]), game.detection_radius, fill=False,
                            color="black", lw=1.0, ls="--"))
        ax.plot(st[k, 0], st[k, 1], "s", color=PURSUER_COLOR, ms=8)
        ax.plot(st[k, 2], st[k, 3], "o", color=ROBOT_COLOR, ms=7)
        _arrow(ax, st[k, 2], st[k, 3], st[k, 4], 0.5 * game.half_axle, ROBOT_COLOR)
        ax.set_xlim(lims[0], lims[1])
        ax.set_ylim(lims[2], lims[3])
        ax.set_aspect("equal")
        label = f"t = {result.times[k]:.2f} s"
        if t == end and result.escape_time is not None:
            label += " (escape)"
        ax.set_title(f"{label}, {result.phases[k]}", fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle("Snapshots in realistic space (Fig. 6)")
    fig.tight_layout()
    return fig
