"""Partitions of the reduced space: the regions, the singular surfaces, Figs. 2-3.

Drawn in the paper's colour code (:mod:`ddr_escape.viz._style`).

* :func:`plot_partition` / :func:`partition_figure` draw the partition of the
  reduced space for any game: both regions as filled polygons from the exact
  geometry (:func:`ddr_escape.solution.region_polygons`, not a raster),
  the singular surfaces, and optionally contours of the value V and arrows of
  the optimal motion;
* :func:`partition_grid` puts several games side by side (Figs. 2 and 3);
* :func:`figure2` and :func:`figure3` are the partitions of Section VI (the
  schematic of Fig. 1 is :func:`ddr_escape.viz.figure1`).

Lengths are in m, angles in the paper's conventions: counter-clockwise from the
world x-axis in realistic space, clockwise from the robot's heading (+y) in
reduced space.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon
from matplotlib.ticker import MaxNLocator

from ..model._dynamics import reduced_dynamics
from ..model._parameters import GameParameters as Game
from ..model._terminal import usable_part
from ..solution._feedback import feedback
from ..solution._regions import region_polygons
from ..solution._surfaces import dispersal_segments, transition_surface
from ._style import (  # noqa: F401  (the colour code, re-exported for the old plotting path)
    CIRCLE_COLOR,
    CIRCLE_WIDTH,
    COLORS,
    DISPERSAL_COLOR,
    EVADER_CIRCLE_STYLE,
    PRIMARY_COLOR,
    ROTATION_COLOR,
    SURFACE_WIDTH,
    TRANSITION_COLOR,
    USABLE_WIDTH,
    partition_legend_handles,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


__all__ = [
    "figure2",
    "figure3",
    "partition_figure",
    "partition_grid",
    "plot_partition",
]

def _contour_levels(contours: bool | int | Sequence[float], vmax: float) -> np.ndarray | None:
    if contours is False or contours is None:
        return None
    if contours is True:
        n = 10
    elif isinstance(contours, int | np.integer):
        n = int(contours)
        if n <= 0:
            return None
    else:
        levels = np.asarray(contours, dtype=float)
        return levels if levels.size else None

    levels = MaxNLocator(nbins=n + 1, steps=[1, 2, 2.5, 5, 10]).tick_values(0.0, vmax)
    return levels[(levels > 0) & (levels < vmax)]


def _draw_arrows(ax: Axes, game: Game, mode: str, n: int) -> None:

    rd = game.detection_radius
    g = np.linspace(-rd, rd, n + 2)[1:-1]
    x, y = np.meshgrid(g, g)
    inside = x * x + y * y < (0.97 * rd) ** 2
    x, y = x[inside], y[inside]
    u1, u2, v1, v2 = feedback(game, x, y)
    if mode == "pursuer":
        # the pursuer's heading in reduced space: v2 clockwise from +y
        dx, dy = np.sin(v2), np.cos(v2)
        color = "midnightblue"
    else:
        dx, dy = reduced_dynamics(game, x, y, u1, u2, v1, v2)
        norm = np.hypot(dx, dy)
        norm = np.where(norm > 0, norm, 1.0)
        dx, dy = dx / norm, dy / norm
        color = "0.15"
    ax.quiver(
        x,
        y,
        dx,
        dy,
        color=color,
        angles="xy",
        scale_units="xy",
        scale=1.6 * n / (2 * rd),
        width=0.004,
        headwidth=4,
        zorder=5,
        alpha=0.8,
    )


def plot_partition(
    game: Game,
    ax: Axes | None = None,
    *,
    contours: bool | int | Sequence[float] = False,
    arrows: bool | str = False,
    legend: bool = False,
    n: int = 400,
    title: str | None = None,
    arrow_grid: int = 15,
) -> Axes:
    """Draw the partition of the reduced space (the paper's Figs. 2-3) on ``ax``.

    Draws the primary region (blue) and the rotation region (golden) as filled
    polygons from the exact geometry, the transition surface (red), the
    dispersal surface (green, the x-axis), the detection circle (black, bold on
    the usable part, eq. 7) and the evader's circle of radius b (dashed).

    Parameters
    ----------
    game : Game
    ax : matplotlib Axes, optional
        Where to draw; a new figure is made if None.
    contours : bool, int or sequence of float
        Contours of the value V (time to escape, s): True for 10 levels, an int
        for that many, a sequence for those levels; False or 0 for none.
    arrows : bool or {"velocity", "pursuer"}
        Arrows of the optimal motion on a grid: ``"velocity"`` (or True) is the
        reduced-space velocity (eq. 3) under both players' optimal controls,
        i.e. where the pursuer moves relative to the robot; ``"pursuer"`` is the
        pursuer's optimal heading v2* (eq. 13). False for none.
    legend : bool
        Add a legend of the colour code.
    n : int
        Points per quarter of the transition surface.
    title : str, optional
        Axes title; default states ρ_v and ρ_l.
    arrow_grid : int
        Arrows per row of the grid.

    Returns
    -------
    Axes
    """

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6), layout="constrained")
    if arrows is True:
        arrows = "velocity"
    if arrows not in (False, None, "velocity", "pursuer"):
        raise ValueError(f"arrows must be False, True, 'velocity' or 'pursuer', got {arrows!r}")
    rd, b = game.detection_radius, game.half_axle
    polys = region_polygons(game, n)
    for key, color in (("primary", PRIMARY_COLOR), ("rotation", ROTATION_COLOR)):
        for px, py in polys[key]:
            ax.add_patch(
                Polygon(
                    np.column_stack([px, py]),
                    closed=True,
                    facecolor=color,
                    edgecolor="none",
                    zorder=1,
                )
            )
    levels = _contour_levels(contours, 1.0)
    if levels is not None:
        m = 401
        g = np.linspace(-rd, rd, m)
        xg, yg = np.meshgrid(g, g)
        vg = game.value(xg, yg)
        vg = np.where(xg * xg + yg * yg <= rd * rd, vg, np.nan)
        if contours is True or isinstance(contours, int | np.integer):
            levels = _contour_levels(contours, float(np.nanmax(vg)))
        cs = ax.contour(xg, yg, vg, levels=levels, colors="0.2", linewidths=0.7, zorder=3)
        ax.clabel(cs, fmt="%g s", fontsize=7, inline=True)
    for (x0, y0), (x1, y1) in dispersal_segments(game):
        ax.plot(
            [x0, x1],
            [y0, y1],
            color=DISPERSAL_COLOR,
            lw=SURFACE_WIDTH,
            zorder=4,
            solid_capstyle="butt",
        )
    for tx, ty in transition_surface(game, n):
        ax.plot(tx, ty, color=TRANSITION_COLOR, lw=SURFACE_WIDTH, zorder=4)
    t = np.linspace(0.0, 2 * np.pi, 721)
    ax.plot(rd * np.sin(t), rd * np.cos(t), color=CIRCLE_COLOR, lw=CIRCLE_WIDTH, zorder=6)
    for lo, hi in usable_part(game):
        s = np.linspace(lo, hi, max(2, int(180 * (hi - lo) / np.pi)))
        ax.plot(
            rd * np.sin(s),
            rd * np.cos(s),
            color=CIRCLE_COLOR,
            lw=USABLE_WIDTH,
            solid_capstyle="butt",
            zorder=6,
        )
    ax.plot(
        b * np.sin(t),
        b * np.cos(t),
        color=COLORS["evader"],
        lw=1.0,
        ls=EVADER_CIRCLE_STYLE,
        zorder=6,
    )
    if arrows:
        _draw_arrows(ax, game, str(arrows), int(arrow_grid))
    pad = 0.08 * rd
    ax.set_xlim(-rd - pad, rd + pad)
    ax.set_ylim(-rd - pad, rd + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title is None:
        title = rf"$\rho_v = {game.rho_v:.3g}$, $\rho_l = {game.rho_l:.3g}$"
    ax.set_title(title)
    if legend:
        ax.legend(
            handles=partition_legend_handles(),
            loc="upper left",
            bbox_to_anchor=(1.02, 1.0),
            fontsize=8,
            frameon=False,
        )
    return ax


def partition_figure(
    game: Game,
    *,
    contours: bool | int | Sequence[float] = False,
    arrows: bool | str = False,
    legend: bool = True,
    n: int = 400,
    title: str | None = None,
) -> Figure:
    """A figure with :func:`plot_partition` of one game and the colour-code legend.

    Parameters are those of :func:`plot_partition`. Returns the Figure.
    """

    fig, ax = plt.subplots(figsize=(7.6 if legend else 5.6, 5.6), layout="constrained")
    plot_partition(game, ax, contours=contours, arrows=arrows, legend=legend, n=n, title=title)
    return fig


def partition_grid(
    games: Sequence[Game],
    titles: Sequence[str] | None = None,
    *,
    ncols: int = 2,
    suptitle: str | None = None,
    **kwargs: Any,
) -> Figure:
    """Partitions of several games in a grid of panels with one shared legend.

    Parameters
    ----------
    games : sequence of Game
    titles : sequence of str, optional
        Panel titles (default: ρ_v and ρ_l of each game).
    ncols : int
        Panels per row.
    suptitle : str, optional
        Figure title.
    **kwargs
        Passed to :func:`plot_partition` (``contours``, ``arrows``, ``n``).
    """

    games = list(games)
    nrows = int(np.ceil(len(games) / ncols))
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(4.1 * ncols, 4.1 * nrows + 0.9),
        layout="constrained",
        squeeze=False,
    )
    for i, ax in enumerate(axes.flat):
        if i >= len(games):
            ax.set_visible(False)
            continue
        title = None if titles is None else titles[i]
        plot_partition(games[i], ax, title=title, **kwargs)
    fig.legend(
        handles=partition_legend_handles(),
        loc="outside lower center",
        ncols=4,
        fontsize=8,
        frameon=False,
    )
    if suptitle:
        fig.suptitle(suptitle)
    return fig


def figure2(**kwargs: Any) -> Figure:
    """Fig. 2: the partition for ρ_l = 4 and ρ_v = 0.2, 0.4, 0.6, 0.8 (panels a-d)."""
    rvs = (0.2, 0.4, 0.6, 0.8)
    games = [Game.from_ratios(rv, 4.0) for rv in rvs]
    titles = [rf"({c}) $\rho_v = {rv}$" for c, rv in zip("abcd", rvs, strict=True)]
    return partition_grid(
        games, titles, suptitle=r"Partition of the reduced space, $\rho_l = 4$", **kwargs
    )


def figure3(**kwargs: Any) -> Figure:
    """Fig. 3: the partition for ρ_v = 0 and ρ_l = 2, 4, 6, 8 (panels a-d)."""
    rls = (2, 4, 6, 8)
    games = [Game.from_ratios(0.0, rl) for rl in rls]
    titles = [rf"({c}) $\rho_l = {rl}$" for c, rl in zip("abcd", rls, strict=True)]
    return partition_grid(
        games, titles, suptitle=r"Partition of the reduced space, $\rho_v = 0$", **kwargs
    )
