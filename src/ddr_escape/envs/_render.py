"""Frames of an environment's play in the paper's colour code (:mod:`ddr_escape.viz._style`).

A frame is the partition of the reduced space (:func:`ddr_escape.viz.plot_partition`:
blue primary region, golden rotation region, red transition surface, green
dispersal surface, the detection circle bold on its usable part, the dashed
circle of radius b) with the play on it: the robot (red) at the origin heading
+y, the region's centre (blue) at the reduced state (x, y) and its trail so
far. Axes in m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..viz._partition import plot_partition
from ..viz._style import PURSUER_COLOR, ROBOT_COLOR
from ._core import REGIONS

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game
    from ._core import Play

__all__ = ["Renderer", "Rendering"]


class Renderer:
    """Draws frames of one environment; ``mode`` is "rgb_array" or "human" (a window).

    Parameters
    ----------
    game : Game
    mode : {"rgb_array", "human"}
    size : float
        Figure side, inches (at 80 dpi).
    """

    def __init__(self, game: Game, mode: str, size: float = 5.0) -> None:
        self.mode = mode
        if mode == "human":
            import matplotlib.pyplot as plt  # deferred: a window only when asked for

            plt.ion()
            self.fig = plt.figure(figsize=(size, size), dpi=80)
            self._plt = plt
        else:
            self.fig = Figure(figsize=(size, size), dpi=80)
            FigureCanvasAgg(self.fig)
        ax = self.fig.add_subplot()
        plot_partition(game, ax, n=120)
        rd = game.detection_radius
        ax.set_xlim(-1.1 * rd, 1.1 * rd)
        ax.set_ylim(-1.1 * rd, 1.1 * rd)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.plot([0.0], [0.0], marker="o", color=ROBOT_COLOR, markersize=9, zorder=5)
        ax.annotate("", xy=(0.0, 0.25 * rd), xytext=(0.0, 0.0), zorder=5,
                    arrowprops={"arrowstyle": "->", "color": ROBOT_COLOR, "lw": 2})
        (self._trail,) = ax.plot([], [], color=PURSUER_COLOR, lw=1.5, zorder=6)
        (self._dot,) = ax.plot([], [], marker="o", color=PURSUER_COLOR, markersize=9, zorder=7)
        self._title = ax.set_title("")
        self.ax = ax

    def draw(self, play: Play, trail: list[tuple[float, float]]) -> np.ndarray | None:
        """Draw the play now; an (H, W, 3) uint8 array in "rgb_array" mode, else None."""
        pts = np.asarray(trail, dtype=float).reshape(-1, 2)
        self._trail.set_data(pts[:, 0], pts[:, 1])
        x, y = play.reduced
        self._dot.set_data([x], [y])
        self._title.set_text(
            f"t = {play.time:.2f} s   V = {play.opt[0]:.3f} s   ({REGIONS[play.opt[1]]})"
        )
        self.fig.canvas.draw()
        if self.mode == "human":
            self._plt.pause(0.001)
            return None
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        """Release the figure (and its window)."""
        if self.mode == "human":
            self._plt.close(self.fig)


class Rendering:
    """``render()`` and ``close()`` of an environment with ``game``, ``render_mode``,
    ``play`` and ``_trail``: one :class:`Renderer`, made on the first frame."""

    _renderer: Renderer | None = None

    def _frame(self):
        if self._renderer is None:
            self._renderer = Renderer(self.game, self.render_mode)
        return self._renderer.draw(self.play, self._trail)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
