"""Plots of the solution: the colour code, partitions of the reduced space, Figs. 1-3.

The colour code of the paper's Figs. 2-5 lives in :data:`COLORS` (and the
``*_COLOR`` constants): the primary region is blue, the rotation region
goldenrod, the transition surface red, the dispersal surface green, the
detection circle black (bold where it is usable part) and the evader's circle
(radius b) dashed.

* :func:`plot_partition` / :func:`partition_figure` draw the partition of the
  reduced space for any game: both regions as filled polygons from the exact
  geometry (:func:`ddr_escape.characterization.region_polygons`, not a raster),
  the singular surfaces, and optionally contours of the value V and arrows of
  the optimal motion;
* :func:`partition_grid` puts several games side by side (Figs. 2 and 3);
* :func:`figure1` is the schematic of Fig. 1, :func:`figure2` and
  :func:`figure3` the partitions of Section VI.

Lengths are in m, angles in the paper's conventions: counter-clockwise from the
world x-axis in realistic space, clockwise from the robot's heading (+y) in
reduced space.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .characterization import region_polygons
from .surfaces import dispersal_segments, transition_surface
from .terminal import usable_part

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .game import Game

__all__ = [
    "CIRCLE_COLOR",
    "COLORS",
    "DISPERSAL_COLOR",
    "EVADER_CIRCLE_STYLE",
    "PRIMARY_COLOR",
    "ROTATION_COLOR",
    "TRANSITION_COLOR",
    "figure1",
    "figure2",
    "figure3",
    "partition_figure",
    "partition_grid",
    "partition_legend_handles",
    "plot_partition",
]

#: Fill of the primary region (both players translate at full speed).
PRIMARY_COLOR = "#7fa7dc"
#: Fill of the rotation region (the evader first rotates in place).
ROTATION_COLOR = "goldenrod"
#: The transition surface (the evader switches from rotation to translation).
TRANSITION_COLOR = "red"
#: The dispersal surface (the x-axis).
DISPERSAL_COLOR = "green"
#: The detection circle (the target set, eq. 4); bold on the usable part.
CIRCLE_COLOR = "black"
#: Line style of the evader's circle of radius b.
EVADER_CIRCLE_STYLE = "--"

#: The colour code in one place.
COLORS: dict[str, str] = {
    "primary": PRIMARY_COLOR,
    "rotation": ROTATION_COLOR,
    "transition": TRANSITION_COLOR,
    "dispersal": DISPERSAL_COLOR,
    "circle": CIRCLE_COLOR,
    "evader": "dimgray",
    "pursuer": "tab:blue",
    "robot": "tab:red",
}

_USABLE_WIDTH = 4.0
_CIRCLE_WIDTH = 1.2
_SURFACE_WIDTH = 2.0


def partition_legend_handles() -> list[Any]:
    """Legend proxies of the colour code, in the order of the paper's caption."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    return [
        Line2D([], [], color=CIRCLE_COLOR, lw=_CIRCLE_WIDTH, label="detection circle"),
        Line2D([], [], color=CIRCLE_COLOR, lw=_USABLE_WIDTH, label="usable part (UP)"),
        Line2D(
            [],
            [],
            color=COLORS["evader"],
            lw=1.0,
            ls=EVADER_CIRCLE_STYLE,
            label="evader's radius b",
        ),
        Patch(facecolor=PRIMARY_COLOR, edgecolor="none", label="primary region"),
        Patch(facecolor=ROTATION_COLOR, edgecolor="none", label="rotation region"),
        Line2D([], [], color=TRANSITION_COLOR, lw=_SURFACE_WIDTH, label="transition surface"),
        Line2D([], [], color=DISPERSAL_COLOR, lw=_SURFACE_WIDTH, label="dispersal surface"),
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
    from matplotlib.ticker import MaxNLocator

    levels = MaxNLocator(nbins=n + 1, steps=[1, 2, 2.5, 5, 10]).tick_values(0.0, vmax)
    return levels[(levels > 0) & (levels < vmax)]


def _draw_arrows(ax: Axes, game: Game, mode: str, n: int) -> None:
    from .dynamics import reduced_dynamics
    from .feedback import feedback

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
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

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
            lw=_SURFACE_WIDTH,
            zorder=4,
            solid_capstyle="butt",
        )
    for tx, ty in transition_surface(game, n):
        ax.plot(tx, ty, color=TRANSITION_COLOR, lw=_SURFACE_WIDTH, zorder=4)
    t = np.linspace(0.0, 2 * np.pi, 721)
    ax.plot(rd * np.sin(t), rd * np.cos(t), color=CIRCLE_COLOR, lw=_CIRCLE_WIDTH, zorder=6)
    for lo, hi in usable_part(game):
        s = np.linspace(lo, hi, max(2, int(180 * (hi - lo) / np.pi)))
        ax.plot(
            rd * np.sin(s),
            rd * np.cos(s),
            color=CIRCLE_COLOR,
            lw=_USABLE_WIDTH,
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
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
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
    import matplotlib.pyplot as plt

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
    import matplotlib.pyplot as plt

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
    from .game import Game

    rvs = (0.2, 0.4, 0.6, 0.8)
    games = [Game.from_ratios(rv, 4.0) for rv in rvs]
    titles = [rf"({c}) $\rho_v = {rv}$" for c, rv in zip("abcd", rvs, strict=True)]
    return partition_grid(
        games, titles, suptitle=r"Partition of the reduced space, $\rho_l = 4$", **kwargs
    )


def figure3(**kwargs: Any) -> Figure:
    """Fig. 3: the partition for ρ_v = 0 and ρ_l = 2, 4, 6, 8 (panels a-d)."""
    from .game import Game

    rls = (2, 4, 6, 8)
    games = [Game.from_ratios(0.0, rl) for rl in rls]
    titles = [rf"({c}) $\rho_l = {rl}$" for c, rl in zip("abcd", rls, strict=True)]
    return partition_grid(
        games, titles, suptitle=r"Partition of the reduced space, $\rho_v = 0$", **kwargs
    )


# ---------------------------------------------------------------------- Fig. 1


def _robot(ax: Axes, x: float, y: float, heading: float, b: float, color: str) -> None:
    """A differential-drive robot: body, two wheels at ±b on the axle, heading arrow.

    ``heading`` is the plot angle (rad, counter-clockwise from the plot's +x).
    """
    from matplotlib.patches import Circle, FancyArrowPatch, Rectangle
    from matplotlib.transforms import Affine2D

    ax.add_patch(Circle((x, y), 0.82 * b, facecolor="mistyrose", edgecolor=color, lw=1.4, zorder=6))
    hx, hy = np.cos(heading), np.sin(heading)
    nx, ny = -hy, hx  # left of the heading
    wl, ww = 0.55 * b, 0.2 * b
    for side in (1.0, -1.0):
        cx, cy = x + side * b * nx, y + side * b * ny
        rect = Rectangle((-wl / 2, -ww / 2), wl, ww, facecolor="0.25", edgecolor="none", zorder=7)
        rect.set_transform(Affine2D().rotate(heading).translate(cx, cy) + ax.transData)
        ax.add_patch(rect)
    ax.plot([x - b * nx, x + b * nx], [y - b * ny, y + b * ny], color="0.25", lw=1.0, zorder=7)
    ax.add_patch(
        FancyArrowPatch(
            (x, y),
            (x + 1.5 * b * hx, y + 1.5 * b * hy),
            arrowstyle="-|>",
            mutation_scale=14,
            color=color,
            lw=1.8,
            zorder=8,
        )
    )
    ax.plot([x], [y], "o", color=color, ms=4, zorder=9)


def _angle_arc(
    ax: Axes,
    x: float,
    y: float,
    a0: float,
    a1: float,
    radius: float,
    label: str,
    color: str = "0.1",
    label_radius: float | None = None,
    fontsize: int = 11,
) -> None:
    """An arc with an arrow head from plot angle a0 to a1 (rad) about (x, y), labelled."""
    from matplotlib.patches import FancyArrowPatch

    t = np.linspace(a0, a1, 60)
    ax.plot(x + radius * np.cos(t[:-2]), y + radius * np.sin(t[:-2]), color=color, lw=1.0, zorder=8)
    ax.add_patch(
        FancyArrowPatch(
            (x + radius * np.cos(t[-3]), y + radius * np.sin(t[-3])),
            (x + radius * np.cos(t[-1]), y + radius * np.sin(t[-1])),
            arrowstyle="-|>",
            mutation_scale=9,
            color=color,
            lw=1.0,
            zorder=8,
        )
    )
    lr = 1.28 * radius if label_radius is None else label_radius
    am = 0.5 * (a0 + a1)
    ax.text(
        x + lr * np.cos(am),
        y + lr * np.sin(am),
        label,
        ha="center",
        va="center",
        fontsize=fontsize,
        color=color,
        zorder=9,
    )


def _arrow(ax: Axes, p0, p1, color: str, lw: float = 1.6, style: str = "-|>", **kw) -> None:
    from matplotlib.patches import FancyArrowPatch

    ax.add_patch(
        FancyArrowPatch(
            p0,
            p1,
            arrowstyle=style,
            mutation_scale=14,
            color=color,
            lw=lw,
            zorder=kw.pop("zorder", 8),
            **kw,
        )
    )


def _pursuer(ax: Axes, x: float, y: float) -> None:
    ax.plot([x], [y], "s", color=COLORS["pursuer"], ms=9, zorder=9)


def figure1() -> Figure:
    """Fig. 1: the game in realistic space (a) and in reduced space (b); a schematic.

    (a) The world frame: the detection region of radius r_d centred at the
    pursuer (blue square) moving with speed v_p at heading ψ_p, and the
    differential-drive robot (the evader) at (x_e, y_e) with heading θ_e and its
    wheels at distance b from its centre; angles counter-clockwise from the
    world x-axis (eq. 1). (b) The robot's body frame (eq. 2): the robot at the
    origin heading +y, the terminal circle of radius r_d about it (eq. 4), the
    pursuer at (x, y) with heading v2 and the terminal angle s, both clockwise
    from +y. The numbers are illustrative (r_d = 2 m, b = 0.4 m).
    """
    import matplotlib.pyplot as plt

    from .frames import reduced_to_realistic

    rd, b = 2.0, 0.4
    theta_e = np.deg2rad(70.0)  # robot heading, counter-clockwise from world x
    xe, ye = 2.5, 2.6
    px_r, py_r = 1.3, 0.5  # pursuer in reduced space (clockwise angle s from +y)
    v2 = np.deg2rad(205.0)  # pursuer heading in reduced space, clockwise from +y
    psi = float(np.mod(theta_e - v2, 2 * np.pi))  # eq. (2): v2 = θ_e - ψ_p
    xp, yp = (float(v) for v in reduced_to_realistic(px_r, py_r, xe, ye, theta_e))

    fig, (ax1, ax2) = plt.subplots(
        1, 2, figsize=(11.5, 5.4), layout="constrained", width_ratios=[1.15, 1.0]
    )
    circle = np.linspace(0, 2 * np.pi, 361)
    # ---------------------------------------------------------------- (a) realistic
    ax = ax1
    ax.fill(
        xp + rd * np.cos(circle),
        yp + rd * np.sin(circle),
        color=PRIMARY_COLOR,
        alpha=0.25,
        lw=0,
        zorder=1,
    )
    ax.plot(
        xp + rd * np.cos(circle),
        yp + rd * np.sin(circle),
        color=CIRCLE_COLOR,
        lw=_CIRCLE_WIDTH,
        zorder=2,
    )
    ax.text(
        xp + 1.05 * rd * np.cos(0.9),
        yp + 1.05 * rd * np.sin(0.9),
        "detection region",
        fontsize=9,
        rotation=-38,
        ha="left",
        va="bottom",
        color="0.2",
    )
    _arrow(ax, (-0.2, 0), (6.9, 0), "0.3", lw=1.0, style="->")
    _arrow(ax, (0, -0.2), (0, 5.2), "0.3", lw=1.0, style="->")
    ax.text(6.9, -0.1, "x", ha="right", va="top", fontsize=11)
    ax.text(-0.1, 5.2, "y", ha="right", va="top", fontsize=11)
    _pursuer(ax, xp, yp)
    ax.text(
        xp + 0.2,
        yp - 0.15,
        "pursuer\n" + r"$(x_p, y_p)$",
        fontsize=9,
        color=COLORS["pursuer"],
        va="top",
    )
    # r_d radius
    ar = np.deg2rad(58.0)
    ax.plot([xp, xp + rd * np.cos(ar)], [yp, yp + rd * np.sin(ar)], color="0.2", lw=1.0)
    ax.text(
        xp + 0.55 * rd * np.cos(ar) + 0.2,
        yp + 0.55 * rd * np.sin(ar) - 0.05,
        r"$r_d$",
        fontsize=12,
        ha="center",
    )
    # pursuer velocity and ψ_p
    ax.plot([xp, xp + 0.9], [yp, yp], color="0.5", lw=0.8, ls=":", zorder=3)
    _arrow(
        ax, (xp, yp), (xp + 1.2 * np.cos(psi), yp + 1.2 * np.sin(psi)), COLORS["pursuer"], lw=2.0
    )
    ax.text(
        xp + 1.2 * np.cos(psi) + 0.05,
        yp + 1.2 * np.sin(psi) - 0.2,
        r"$v_p$",
        fontsize=11,
        color=COLORS["pursuer"],
        ha="center",
        va="center",
    )
    _angle_arc(ax, xp, yp, 0.0, psi, 0.5, r"$\psi_p$", color=COLORS["pursuer"], label_radius=0.72)
    # the robot, θ_e and b
    _robot(ax, xe, ye, theta_e, b, COLORS["robot"])
    ax.plot([xe, xe + 0.95], [ye, ye], color="0.5", lw=0.8, ls=":", zorder=3)
    _angle_arc(
        ax, xe, ye, 0.0, theta_e, 0.75, r"$\theta_e$", color=COLORS["robot"], label_radius=0.95
    )
    ax.text(
        xe,
        ye - 0.55,
        "evader (DDR)\n" + r"$(x_e, y_e)$",
        fontsize=9,
        color=COLORS["robot"],
        ha="center",
        va="top",
    )
    nx, ny = -np.sin(theta_e), np.cos(theta_e)
    ax.annotate(
        "",
        (xe + b * nx, ye + b * ny),
        (xe, ye),
        arrowprops={"arrowstyle": "<->", "color": "0.1", "lw": 0.9, "shrinkA": 0, "shrinkB": 0},
        zorder=10,
    )
    ax.text(
        xe + 1.75 * b * nx,
        ye + 1.75 * b * ny,
        r"$b$",
        fontsize=12,
        ha="center",
        va="center",
        zorder=10,
    )
    ax.set_xlim(-0.4, 7.0)
    ax.set_ylim(-0.4, 5.4)
    ax.set_aspect("equal")
    ax.set_title("(a) Realistic space")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    # ---------------------------------------------------------------- (b) reduced
    ax = ax2
    ax.fill(
        rd * np.cos(circle), rd * np.sin(circle), color=PRIMARY_COLOR, alpha=0.25, lw=0, zorder=1
    )
    ax.plot(
        rd * np.cos(circle), rd * np.sin(circle), color=CIRCLE_COLOR, lw=_CIRCLE_WIDTH, zorder=2
    )
    ax.text(
        0.03,
        0.97,
        r"$\mathcal{T}: x^2 + y^2 = r_d^2$",
        fontsize=10,
        ha="left",
        va="top",
        color="0.2",
        transform=ax.transAxes,
    )
    lim = rd + 0.45
    _arrow(ax, (-lim, 0), (lim, 0), "0.3", lw=1.0, style="->", zorder=3)
    _arrow(ax, (0, -lim), (0, lim), "0.3", lw=1.0, style="->", zorder=3)
    ax.text(lim, -0.1, "x", ha="right", va="top", fontsize=11)
    ax.text(-0.1, lim, "y", ha="right", va="top", fontsize=11)
    _robot(ax, 0.0, 0.0, np.pi / 2, b, COLORS["robot"])
    # s: the terminal angle of the ray through the pursuer, clockwise from +y
    s = float(np.arctan2(px_r, py_r))
    ax.plot([0, rd * np.sin(s)], [0, rd * np.cos(s)], color="0.2", lw=0.9, zorder=4)
    ax.plot([rd * np.sin(s)], [rd * np.cos(s)], "o", color="0.1", ms=4, zorder=5)
    _angle_arc(ax, 0.0, 0.0, np.pi / 2, np.pi / 2 - s, 0.95, r"$s$", label_radius=1.12)
    # r_d radius
    ar = np.deg2rad(225.0)
    ax.plot([0, rd * np.cos(ar)], [0, rd * np.sin(ar)], color="0.2", lw=1.0, zorder=4)
    ax.text(
        0.6 * rd * np.cos(ar) - 0.12,
        0.6 * rd * np.sin(ar) + 0.12,
        r"$r_d$",
        fontsize=12,
        ha="center",
    )
    # the pursuer and v2 (clockwise from +y)
    _pursuer(ax, px_r, py_r)
    ax.text(
        px_r - 0.08,
        py_r + 0.45,
        "pursuer\n" + r"$(x, y)$",
        fontsize=9,
        color=COLORS["pursuer"],
        ha="right",
        va="bottom",
    )
    ax.plot([px_r, px_r], [py_r, py_r + 0.7], color="0.5", lw=0.8, ls=":", zorder=3)
    _arrow(
        ax,
        (px_r, py_r),
        (px_r + 1.0 * np.sin(v2), py_r + 1.0 * np.cos(v2)),
        COLORS["pursuer"],
        lw=2.0,
    )
    ax.text(
        px_r + 1.0 * np.sin(v2) + 0.22,
        py_r + 1.0 * np.cos(v2),
        r"$v_1$",
        fontsize=11,
        color=COLORS["pursuer"],
        ha="center",
        va="center",
    )
    _angle_arc(
        ax,
        px_r,
        py_r,
        np.pi / 2,
        np.pi / 2 - v2,
        0.36,
        r"$v_2$",
        color=COLORS["pursuer"],
        label_radius=0.52,
    )
    ax.text(0.0, -0.62, "evader", fontsize=9, color=COLORS["robot"], ha="center", va="top")
    ax.set_xlim(-lim - 0.1, lim + 0.1)
    ax.set_ylim(-lim - 0.1, lim + 0.1)
    ax.set_aspect("equal")
    ax.set_title("(b) Reduced space (robot's frame)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.suptitle("Game representation")
    return fig
