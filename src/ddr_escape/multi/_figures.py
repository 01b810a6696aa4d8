"""Figures of the several-regions game in the paper's colour code (:mod:`ddr_escape.viz._style`).

* :func:`slice_figure`: 2-D slices of the value with the second centre fixed, the
  lower bound, the numerical (HJI) value and the upper bound side by side;
* :func:`gap_figure`: a map of the bound gap, upper - lower;
* :func:`animate_play`: a GIF of a two-region play in the world (regions blue,
  robot red with its heading, trails).

Every file is written through :func:`ddr_escape.model._atomic.atomic_path`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.patches import Circle

from ..model._atomic import atomic_path
from ..viz._style import CIRCLE_COLOR, CIRCLE_WIDTH, PURSUER_COLOR, ROBOT_COLOR

__all__ = ["animate_play", "gap_figure", "save", "slice_figure"]


def _circles(ax: Any, game: Any, centres: np.ndarray, fixed_only: bool = False) -> None:
    for i, (c, r) in enumerate(zip(centres, game.radii, strict=True)):
        if fixed_only and i == 0:
            continue
        ax.add_patch(Circle(c, r, fill=False, color=PURSUER_COLOR, lw=CIRCLE_WIDTH, ls="--"))
        ax.plot(*c, "s", color=PURSUER_COLOR, ms=5)
    ax.plot(0, 0, "o", color=ROBOT_COLOR, ms=5)
    ax.annotate("", xy=(0, 0.5), xytext=(0, 0),
                arrowprops={"arrowstyle": "->", "color": ROBOT_COLOR})


def _slice_grid(game: Any, second: np.ndarray, axis: np.ndarray) -> np.ndarray:
    X, Y = np.meshgrid(axis, axis, indexing="ij")
    c = np.empty(X.shape + (2, 2))
    c[..., 0, 0], c[..., 0, 1] = X, Y
    c[..., 1, :] = second
    return c


def slice_figure(
    game: Any, second: Any, hji: Any = None, n: int = 161, label: str = "HJI (numerical)"
) -> plt.Figure:
    """Lower bound, a numerical value (if ``hji``: an :class:`~ddr_escape.multi._hji.HJIValue`,
    a :class:`~ddr_escape.multi._numerical.NumericalValue` or anything with ``value(centres)``,
    titled ``label``) and upper bound over the first centre (x1, y1), with the second centre
    fixed at ``second``.

    Time to escape in s on a shared colour scale; dashed circle: region 2 at its
    fixed centre; the robot at the origin heading +y (red arrow).
    """
    second = np.asarray(second, dtype=float)
    L = 1.05 * float(game.radii[0])
    axis = np.linspace(-L, L, n)
    c = _slice_grid(game, second, axis)
    lower, upper = game.bounds(c)
    panels = [("lower bound max_i V_i", lower)]
    if hji is not None:
        panels.append((label, hji.value(c)))
    panels.append(("upper bound (open-loop plan)", upper))
    vmax = float(np.nanmax(upper))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.0), sharey=True)
    for ax, (title, data) in zip(axes, panels, strict=True):
        mesh = ax.pcolormesh(axis, axis, data.T, shading="auto", cmap="viridis", vmin=0, vmax=vmax)
        ax.contour(axis, axis, data.T, levels=8, colors="white", linewidths=0.5)
        ax.add_patch(Circle((0, 0), game.radii[0], fill=False, color=CIRCLE_COLOR,
                            lw=CIRCLE_WIDTH))
        _circles(ax, game, np.array([[0.0, 0.0], second]), fixed_only=True)
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlim(-L, L)
        ax.set_ylim(-L, L)
        ax.set_xlabel("x1 (m)")
    axes[0].set_ylabel("y1 (m)")
    fig.colorbar(mesh, ax=axes, label="time to escape (s)", shrink=0.85)
    fig.suptitle(f"region 2 fixed at ({second[0]:g}, {second[1]:g}) m; "
                 "black circle: where region 1's centre holds the robot", fontsize=10)
    return fig


def gap_figure(game: Any, second: Any, n: int = 241) -> plt.Figure:
    """Map of the bound gap upper - lower (s) over (x1, y1), the second centre fixed."""
    second = np.asarray(second, dtype=float)
    L = 1.05 * float(game.radii[0])
    axis = np.linspace(-L, L, n)
    lower, upper = game.bounds(_slice_grid(game, second, axis))
    gap = upper - lower
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    mesh = ax.pcolormesh(axis, axis, gap.T, shading="auto", cmap="magma")
    ax.contour(axis, axis, (gap <= 1e-12).T.astype(float), levels=[0.5], colors="cyan",
               linewidths=1.0)
    ax.add_patch(Circle((0, 0), game.radii[0], fill=False, color=CIRCLE_COLOR, lw=CIRCLE_WIDTH))
    _circles(ax, game, np.array([[0.0, 0.0], second]), fixed_only=True)
    ax.set_aspect("equal")
    ax.set_xlim(-L, L)
    ax.set_ylim(-L, L)
    ax.set_xlabel("x1 (m)")
    ax.set_ylabel("y1 (m)")
    ax.set_title("bound gap upper - lower (s); cyan: where both bounds agree", fontsize=10)
    fig.colorbar(mesh, ax=ax, label="s")
    return fig


def save(fig: plt.Figure, path: Any) -> Path:
    """Save and close a figure atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def animate_play(game: Any, result: Any, path: Any, *, frames: int = 60, fps: int = 15) -> Path:
    """A GIF of a play (:class:`~ddr_escape.multi.MultiPlay`) in the world frame."""
    t = result.times
    end = result.escape_time if result.escaped else t[-1]
    ts = np.linspace(0.0, end, frames)
    robot = np.stack([np.interp(ts, t, result.robot[:, k]) for k in range(3)], -1)
    cen = np.stack([
        np.stack([np.interp(ts, t, result.centres[:, i, k]) for k in range(2)], -1)
        for i in range(game.n_regions)
    ], axis=1)
    allx = np.concatenate([result.robot[:, 0], result.centres[..., 0].ravel()])
    ally = np.concatenate([result.robot[:, 1], result.centres[..., 1].ravel()])
    pad = float(game.radii.max()) + 0.3
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.set_xlim(allx.min() - pad, allx.max() + pad)
    ax.set_ylim(ally.min() - pad, ally.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    circles = [ax.add_patch(Circle(cen[0, i], r, fill=False, color=PURSUER_COLOR, lw=1.5))
               for i, r in enumerate(game.radii)]
    marks = [ax.plot([], [], "s", color=PURSUER_COLOR)[0] for _ in range(game.n_regions)]
    trails = [ax.plot([], [], "-", color=PURSUER_COLOR, lw=0.8)[0] for _ in range(game.n_regions)]
    (dot,) = ax.plot([], [], "o", color=ROBOT_COLOR)
    (trail,) = ax.plot([], [], "-", color=ROBOT_COLOR, lw=1.0)
    (head,) = ax.plot([], [], "-", color=ROBOT_COLOR, lw=2.0)
    title = ax.set_title("")

    def draw(k: int):
        for i in range(game.n_regions):
            circles[i].center = tuple(cen[k, i])
            marks[i].set_data([cen[k, i, 0]], [cen[k, i, 1]])
            trails[i].set_data(cen[: k + 1, i, 0], cen[: k + 1, i, 1])
        x, y, th = robot[k]
        dot.set_data([x], [y])
        trail.set_data(robot[: k + 1, 0], robot[: k + 1, 1])
        head.set_data([x, x + 0.5 * math.cos(th)], [y, y + 0.5 * math.sin(th)])
        title.set_text(f"{result.evader} vs {result.pursuers}: t = {ts[k]:.2f} s"
                       + (" (escaped)" if k == frames - 1 and result.escaped else ""))
        return [*circles, *marks, *trails, dot, trail, head, title]

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    path = Path(path)
    with atomic_path(path) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps), dpi=72)
    plt.close(fig)
    return path
