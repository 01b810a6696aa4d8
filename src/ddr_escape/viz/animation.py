"""Animations of a simulated play (:class:`~ddr_escape.sim.simulator.SimulationResult`).

:func:`animate` draws two panels. On the left is the realistic space (eq. 1): the
pursuer (blue square) with its detection circle (centred at the pursuer, radius
r_d), the evader (red dot) with a heading arrow, and the trails of both. On the
right is the reduced space in the paper's colour code (golden rotation, blue
translation, bold usable arcs), with the state moving along it. GIFs are written with matplotlib's
``PillowWriter`` (Pillow is a matplotlib dependency); MP4s with ``FFMpegWriter``
when an ``ffmpeg`` executable is available.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
from matplotlib.patches import Circle

from .plays import draw_reduced_play
from .style import PURSUER_COLOR, ROBOT_COLOR

if TYPE_CHECKING:
    import os

    from ..sim.simulator import SimulationResult

__all__ = ["animate"]


def animate(
    result: SimulationResult,
    path: str | os.PathLike,
    fps: int = 20,
    *,
    speed: float = 1.0,
    max_frames: int = 80,
    dpi: int = 64,
) -> Path:
    """Write an animation of ``result`` to ``path`` (.gif or .mp4).

    Parameters
    ----------
    result : SimulationResult
    path : str or path-like
        Output file; the suffix chooses the format: ``.gif`` (Pillow) or
        ``.mp4`` (ffmpeg).
    fps : int, optional
        Frames per second of the file (default 20).
    speed : float, optional
        Play-back speed: simulated seconds per second of video (default 1).
    max_frames : int, optional
        Upper bound on the number of frames (default 80), to keep it fast.
    dpi : int, optional
        Resolution (default 64).

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        For an unsupported suffix, ``.mp4`` without ffmpeg, or invalid ``fps``,
        ``speed`` or ``max_frames``.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"path must end in .gif or .mp4, got {path.name!r}")
    if isinstance(fps, bool) or not isinstance(fps, int | np.integer) or fps < 1:
        raise ValueError(f"fps must be an integer >= 1, got {fps!r}")
    if not (isinstance(speed, int | float) and np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be finite and > 0, got {speed!r}")
    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 2:
        raise ValueError(f"max_frames must be an integer >= 2, got {max_frames!r}")
    if suffix == ".mp4":
        if shutil.which(matplotlib.rcParams["animation.ffmpeg_path"]) is None:
            raise ValueError(
                "writing .mp4 needs ffmpeg, which was not found on PATH; write a .gif instead"
            )
        writer = FFMpegWriter(fps=fps)
    else:
        writer = PillowWriter(fps=fps)

    times, st = result.times, result.states
    t_end = float(times[-1])
    n = int(min(max_frames, max(2, np.ceil(t_end / speed * fps) + 1)))
    frame_times = np.linspace(0.0, t_end, n)
    cols = [np.interp(frame_times, times, st[:, j]) for j in range(4)]
    # headings: interpolate the unwrapped angle
    th = np.interp(frame_times, times, np.unwrap(st[:, 4]))
    xp, yp, xe, ye = cols
    rd, b = result.game.detection_radius, result.game.half_axle


    fig, (ax_w, ax_r) = plt.subplots(1, 2, figsize=(9, 4.5))
    # right: reduced space in the paper's colour code, with a moving marker
    draw_reduced_play(ax_r, result)
    ax_r.set_title("reduced space")
    xr = np.interp(frame_times, times, result.reduced[:, 0])
    yr = np.interp(frame_times, times, result.reduced[:, 1])
    (dot_r,) = ax_r.plot([], [], "s", color=PURSUER_COLOR, ms=7, zorder=5)
    # left: realistic space
    ax = ax_w
    pad = rd + 0.3
    ax.set_xlim(min(xp.min(), xe.min()) - pad, max(xp.max(), xe.max()) + pad)
    ax.set_ylim(min(yp.min(), ye.min()) - pad, max(yp.max(), ye.max()) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    (trail_p,) = ax.plot([], [], color=PURSUER_COLOR, lw=1.0)
    (trail_e,) = ax.plot([], [], color=ROBOT_COLOR, lw=1.0)
    (dot_p,) = ax.plot([], [], "s", color=PURSUER_COLOR, ms=7)
    (dot_e,) = ax.plot([], [], "o", color=ROBOT_COLOR, ms=6)
    (head,) = ax.plot([], [], color=ROBOT_COLOR, lw=2.0)
    circle = Circle((xp[0], yp[0]), rd, fill=False, ls="--", color="black")
    ax.add_patch(circle)
    label = ax.set_title("realistic space, t = 0.00 s")
    fig.tight_layout()  # once: a layout engine would run again on every frame

    def draw(i):
        trail_p.set_data(xp[: i + 1], yp[: i + 1])
        trail_e.set_data(xe[: i + 1], ye[: i + 1])
        dot_p.set_data([xp[i]], [yp[i]])
        dot_e.set_data([xe[i]], [ye[i]])
        head.set_data([xe[i], xe[i] + 0.6 * b * np.cos(th[i])],
                      [ye[i], ye[i] + 0.6 * b * np.sin(th[i])])
        circle.center = (xp[i], yp[i])
        dot_r.set_data([xr[i]], [yr[i]])
        label.set_text(f"realistic space, t = {frame_times[i]:.2f} s")
        return trail_p, trail_e, dot_p, dot_e, head, circle, dot_r, label

    anim = FuncAnimation(fig, draw, frames=n, blit=True)
    try:
        anim.save(str(path), writer=writer, dpi=dpi)
    finally:
        plt.close(fig)
    return path
