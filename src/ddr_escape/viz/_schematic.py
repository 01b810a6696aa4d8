"""The schematic of the paper's Fig. 1: the game in realistic space and in reduced space.

A differential-drive robot (red) inside the detection region of an
omnidirectional pursuer (blue), with the angles of eqs. (1)-(2), beside the same
state in the robot's frame. Drawn in the paper's colour code
(:mod:`ddr_escape.viz._style`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle
from matplotlib.transforms import Affine2D

from ..model._frames import reduced_to_realistic
from ._style import CIRCLE_COLOR, CIRCLE_WIDTH, COLORS, PRIMARY_COLOR

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["figure1"]


def _robot(ax: Axes, x: float, y: float, heading: float, b: float, color: str) -> None:
    """A differential-drive robot: body, two wheels at ±b on the axle, heading arrow.

    ``heading`` is the plot angle (rad, counter-clockwise from the plot's +x).
    """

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
        lw=CIRCLE_WIDTH,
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
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    # ---------------------------------------------------------------- (b) reduced
    ax = ax2
    ax.fill(
        rd * np.cos(circle), rd * np.sin(circle), color=PRIMARY_COLOR, alpha=0.25, lw=0, zorder=1
    )
    ax.plot(
        rd * np.cos(circle), rd * np.sin(circle), color=CIRCLE_COLOR, lw=CIRCLE_WIDTH, zorder=2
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
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.suptitle("Game representation")
    return fig
