"""The paper's Section VII simulation: its initial state, the play, and Figs. 4-6.

Parameters (Sec. VII): V_r^max = 1 m/s, V_d^max = 0.6 m/s, b = 1 m, r_d = 2 m,
terminal angle s = 0.3 rad. The paper's last snapshot (Fig. 6) is at 3.84 s.

**Initial state.** The trajectory ending at s = 0.3 rotates in place first
(τ_s = 3.2327 s < τ_i) and stops being optimal where it reaches the x-axis, the
dispersal surface, at retro time ``end_of_validity(game, 0.3)`` = 3.83666 s,
which rounds to the paper's 3.84 s. The play starts exactly there: at the reduced
state (x_0, 0) = ``retro_state(game, 0.3, τ_0)`` with τ_0 the end of validity and
y set to exactly 0. On the dispersal surface both mirror plays are optimal; the
``"upper"`` choice follows the s = 0.3 trajectory, rotation in place for
0.6039 s then backward translation, escaping at 3.83666 s. Starting at
τ_0 = 3.84 s instead would put the state 0.004 m past the x-axis, where the optimal
play heads for the mirror arc s = π - 0.3 and escapes sooner (3.8264 s): the
s = 0.3 characteristic is no longer optimal there, so that start does not
reproduce the paper's play.

The evader starts at the world origin heading +y (θ_e = π/2); the pursuer is
placed by :func:`ddr_escape.frames.reduced_to_realistic` (eq. 2).

Figures are drawn with whatever matplotlib backend is active (Agg on a machine
without a display); the module does not switch it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from .construction import end_of_validity, retro_state
from .frames import reduced_to_realistic
from .game import Game
from .plotting import ROTATION_COLOR
from .simulation import SimulationResult, simulate
from .terminal import usable_part

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "PAPER_ESCAPE_TIME",
    "draw_realistic_play",
    "draw_reduced_play",
    "PAPER_TERMINAL_ANGLE",
    "figure4",
    "figure5",
    "figure6",
    "paper_game",
    "paper_initial_reduced",
    "paper_initial_state",
    "paper_play",
]

PAPER_TERMINAL_ANGLE = 0.3
"""s of Sec. VII, rad."""
PAPER_ESCAPE_TIME = 3.84
"""The time of the paper's last snapshot (Fig. 6d), s."""

BLUE = "tab:blue"
GOLD = ROTATION_COLOR
RED = "tab:red"


def paper_game() -> Game:
    """The game of Sec. VII: V_r = 1 m/s, V_d = 0.6 m/s, b = 1 m, r_d = 2 m."""
    return Game.paper()


def paper_initial_reduced() -> tuple[float, float]:
    """The reduced start (x_0, y_0) in m: on the dispersal surface, y_0 = 0.

    ``retro_state(game, 0.3, end_of_validity(game, 0.3))`` with y set to 0 (it is
    -2e-16 by rounding); see the module docstring.
    """
    game = paper_game()
    tau0 = float(end_of_validity(game, PAPER_TERMINAL_ANGLE))
    x0, _ = retro_state(game, PAPER_TERMINAL_ANGLE, tau0)
    return float(x0), 0.0


def paper_initial_state() -> np.ndarray:
    """Realistic start (x_p, y_p, x_e, y_e, θ_e) of Sec. VII: evader at the origin heading +y."""
    x0, y0 = paper_initial_reduced()
    xe, ye, th = 0.0, 0.0, np.pi / 2
    xp, yp = reduced_to_realistic(x0, y0, xe, ye, th)
    return np.array([float(xp), float(yp), xe, ye, th])


def paper_play(samples: int = 400) -> SimulationResult:
    """Optimal vs optimal from :func:`paper_initial_state` (exact integrator).

    Escapes at 3.83666 s (the paper: 3.84 s) at s = 0.3 rad.
    """
    return simulate(paper_game(), paper_initial_state(), samples=samples, dispersal="upper")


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
    ax.plot(x[rot], y[rot], color=GOLD, lw=2.5, label="rotation in place")
    ax.plot(x[prim], y[prim], color=BLUE, lw=2.5, label="primary (translation)")
    ax.plot(x[0], y[0], "o", color="black", ms=5)
    ax.annotate("start", (x[0], y[0]), textcoords="offset points", xytext=(6, -12))
    ax.plot(x[-1], y[-1], "x", color="black", ms=8)
    ax.annotate("escape", (x[-1], y[-1]), textcoords="offset points", xytext=(6, 4))
    ax.plot(0, 0, "^", color=RED, ms=7)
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
    ax.plot(st[:, 0], st[:, 1], color=BLUE, lw=1.2)
    ax.plot(st[:, 2], st[:, 3], color=RED, lw=1.2)
    idx = np.unique(np.linspace(0, result.times.size - 1, markers).round().astype(int))
    if result.switch_times.size:
        k = int(np.argmin(np.abs(result.times - result.switch_times[0])))
        idx = np.union1d(idx, [k])
    arrow = 0.35 * game.half_axle
    for k in idx:
        ax.plot(st[k, 0], st[k, 1], "s", color=BLUE, ms=6)
        if result.controls[k, 2] > 0:
            _arrow(ax, st[k, 0], st[k, 1], result.controls[k, 3], arrow, BLUE)
        ax.plot(st[k, 2], st[k, 3], "o", color=RED, ms=5)
        _arrow(ax, st[k, 2], st[k, 3], st[k, 4], arrow, RED)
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
    ax.plot([], [], "s", color=BLUE, label="pursuer (region centre)")
    ax.plot([], [], "o", color=RED, label="evader (robot), arrow = heading")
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
        ax.plot(st[:, 0], st[:, 1], color=BLUE, lw=1.0)
        ax.plot(st[:, 2], st[:, 3], color=RED, lw=1.0)
        ax.add_patch(Circle((st[k, 0], st[k, 1]), game.detection_radius, fill=False,
                            color="black", lw=1.0, ls="--"))
        ax.plot(st[k, 0], st[k, 1], "s", color=BLUE, ms=8)
        ax.plot(st[k, 2], st[k, 3], "o", color=RED, ms=7)
        _arrow(ax, st[k, 2], st[k, 3], st[k, 4], 0.5 * game.half_axle, RED)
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
