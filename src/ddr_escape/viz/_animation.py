"""Animations of a simulated play (:class:`~ddr_escape.sim.SimulationResult`).

:func:`animate` draws two panels. On the left is the realistic space (eq. 1): the
pursuer (blue square) with its detection circle (dashed, centred at the pursuer,
radius r_d), the evader (red dot) with a heading arrow, the trails of both and a
legend. On the right is the reduced space in the paper's colour code (golden
rotation, blue translation, bold usable arcs), with the state moving along it.
Each panel's width follows its data's aspect ratio, so neither wastes space.

**Speed.** The static part of the figure (axes, partition, full trajectories) is
drawn once; each frame restores that background and draws only the moving
artists (blitting), then the frames go to Pillow (GIF, one shared palette) or to
an ``ffmpeg`` pipe (MP4). The demo's GIF takes well under 5 s
(docs/benchmarks.md, ``benchmarks/bench_animation.py``). Files are written
atomically (:mod:`ddr_escape.model._atomic`).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from PIL import Image

from ..model._atomic import atomic_path
from ._plays import draw_reduced_play
from ._style import PURSUER_COLOR, ROBOT_COLOR

if TYPE_CHECKING:
    import os

    from ..sim._result import SimulationResult

__all__ = ["DEFAULT_DPI", "DEFAULT_FPS", "animate", "check_animation_path"]

DEFAULT_FPS = 20
"""Frames per second of the file."""
DEFAULT_DPI = 80
"""Pixels per inch: the default figure is about 880 x 400 px, with 11-13 px text."""
_HEIGHT = 5.0  # figure height, inches


def check_animation_path(path: str | os.PathLike) -> Path:
    """The animation's path if it can be written: ``.gif``, or ``.mp4`` with ffmpeg on PATH.

    Raises
    ------
    ValueError
        For another suffix, or ``.mp4`` without an ``ffmpeg`` executable.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"path must end in .gif or .mp4, got {path.name!r}")
    if suffix == ".mp4" and _ffmpeg() is None:
        raise ValueError(
            "writing .mp4 needs ffmpeg, which was not found on PATH; write a .gif instead"
        )
    return path


def _ffmpeg() -> str | None:
    return shutil.which(matplotlib.rcParams["animation.ffmpeg_path"])


def _check_int(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


def animate(
    result: SimulationResult,
    path: str | os.PathLike,
    fps: int = DEFAULT_FPS,
    *,
    speed: float = 1.0,
    max_frames: int = 80,
    dpi: int = DEFAULT_DPI,
) -> Path:
    """Write an animation of ``result`` to ``path`` (.gif or .mp4).

    Parameters
    ----------
    result : SimulationResult
    path : str or path-like
        Output file; the suffix chooses the format: ``.gif`` (Pillow) or
        ``.mp4`` (ffmpeg).
    fps : int, optional
        Frames per second of the file, 1 to 100 (default 20).
    speed : float, optional
        Play-back speed: simulated seconds per second of video (default 1).
    max_frames : int, optional
        Upper bound on the number of frames, 2 to 10000 (default 80).
    dpi : int, optional
        Pixels per inch, 20 to 600 (default :data:`DEFAULT_DPI`); the figure is
        5 inches high.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValueError
        For an unsupported suffix, ``.mp4`` without ffmpeg, or invalid ``fps``,
        ``speed``, ``max_frames`` or ``dpi``.
    """
    path = check_animation_path(path)
    fps = _check_int("fps", fps, 1, 100)
    max_frames = _check_int("max_frames", max_frames, 2, 10_000)
    dpi = _check_int("dpi", dpi, 20, 600)
    if not (isinstance(speed, int | float) and np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be finite and > 0, got {speed!r}")

    times, st = result.times, result.states
    t_end = float(times[-1])
    n = int(min(max_frames, max(2, np.ceil(t_end / speed * fps) + 1)))
    frame_times = np.linspace(0.0, t_end, n)
    xp, yp, xe, ye = (np.interp(frame_times, times, st[:, j]) for j in range(4))
    th = np.interp(frame_times, times, np.unwrap(st[:, 4]))  # the unwrapped heading
    xr = np.interp(frame_times, times, result.reduced[:, 0])
    yr = np.interp(frame_times, times, result.reduced[:, 1])
    rd, b = result.game.detection_radius, result.game.half_axle

    # panel widths from the data's aspect ratios, so that both fill the height
    pad = 0.15 * rd
    wx = (min(xp.min(), xe.min()) - rd - pad, max(xp.max(), xe.max()) + rd + pad)
    wy = (min(yp.min(), ye.min()) - rd - pad, max(yp.max(), ye.max()) + rd + pad)
    aspect = float(np.clip((wx[1] - wx[0]) / (wy[1] - wy[0]), 0.5, 3.0))
    fig = plt.figure(figsize=(_HEIGHT * (aspect + 1.0) * 0.86 + 0.6, _HEIGHT), dpi=dpi)
    grid = fig.add_gridspec(1, 2, width_ratios=[aspect, 1.0], left=0.07, right=0.985,
                            bottom=0.2, top=0.92, wspace=0.17)
    ax_w, ax_r = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])

    draw_reduced_play(ax_r, result)
    ax_r.set_title("reduced space (robot's frame)", fontsize=12)
    # legends below the panels: they never hide a player
    below = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.11), "ncol": 2, "fontsize": 9,
             "frameon": False}
    ax_r.legend(*ax_r.get_legend_handles_labels(), **below)
    (dot_r,) = ax_r.plot([], [], "s", color=PURSUER_COLOR, ms=8, zorder=5, animated=True)

    ax_w.set_xlim(*wx)
    ax_w.set_ylim(*wy)
    ax_w.set_aspect("equal")
    ax_w.set_xlabel("x (m)")
    ax_w.set_ylabel("y (m)")
    ax_w.plot(st[:, 0], st[:, 1], color=PURSUER_COLOR, lw=0.8, alpha=0.25)
    ax_w.plot(st[:, 2], st[:, 3], color=ROBOT_COLOR, lw=0.8, alpha=0.25)
    ax_w.legend(
        handles=[
            Line2D([], [], marker="s", ls="", color=PURSUER_COLOR, label="pursuer"),
            Line2D([], [], ls="--", color="black", lw=1.0,
                   label=f"detection region (r_d = {rd:g} m)"),
            Line2D([], [], marker="o", ls="-", color=ROBOT_COLOR, label="robot and heading"),
        ],
        **{**below, "ncol": 3},
    )
    escape = result.escape_time
    ax_w.set_title(
        "realistic space" + ("" if escape is None else f": escape at {escape:.2f} s"), fontsize=12
    )

    def moving(artist):
        artist.set_animated(True)
        return artist

    trail_p = moving(ax_w.plot([], [], color=PURSUER_COLOR, lw=1.5)[0])
    trail_e = moving(ax_w.plot([], [], color=ROBOT_COLOR, lw=1.5)[0])
    dot_p = moving(ax_w.plot([], [], "s", color=PURSUER_COLOR, ms=8)[0])
    dot_e = moving(ax_w.plot([], [], "o", color=ROBOT_COLOR, ms=7)[0])
    head = moving(ax_w.plot([], [], color=ROBOT_COLOR, lw=2.5)[0])
    circle = moving(Circle((xp[0], yp[0]), rd, fill=False, ls="--", color="black"))
    ax_w.add_patch(circle)
    clock = moving(ax_w.text(0.98, 0.03, "", transform=ax_w.transAxes, ha="right",
                             fontsize=12, family="monospace"))
    artists = [(ax_w, trail_p), (ax_w, trail_e), (ax_w, circle), (ax_w, head), (ax_w, dot_p),
               (ax_w, dot_e), (ax_w, clock), (ax_r, dot_r)]

    canvas = fig.canvas
    canvas.draw()  # the static background, once
    background = canvas.copy_from_bbox(fig.bbox)
    frames = []
    try:
        for i in range(n):
            canvas.restore_region(background)
            trail_p.set_data(xp[: i + 1], yp[: i + 1])
            trail_e.set_data(xe[: i + 1], ye[: i + 1])
            dot_p.set_data([xp[i]], [yp[i]])
            dot_e.set_data([xe[i]], [ye[i]])
            head.set_data([xe[i], xe[i] + 0.6 * b * np.cos(th[i])],
                          [ye[i], ye[i] + 0.6 * b * np.sin(th[i])])
            circle.center = (xp[i], yp[i])
            dot_r.set_data([xr[i]], [yr[i]])
            clock.set_text(f"t = {frame_times[i]:5.2f} s")
            for ax, artist in artists:
                ax.draw_artist(artist)
            frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    finally:
        plt.close(fig)
    if path.suffix.lower() == ".gif":
        _write_gif(frames, path, fps)
    else:
        _write_mp4(frames, path, fps)
    return path


def _write_gif(frames: list[np.ndarray], path: Path, fps: int) -> None:
    """Frames to a looping GIF with one palette (taken from the first frame)."""
    first = Image.fromarray(frames[0]).quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    images = [first] + [
        Image.fromarray(f).quantize(palette=first, dither=Image.Dither.NONE) for f in frames[1:]
    ]
    with atomic_path(path) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=round(1000 / fps), loop=0)


def _write_mp4(frames: list[np.ndarray], path: Path, fps: int) -> None:
    """Frames to an H.264 MP4 through an ffmpeg pipe (even pixel sizes)."""
    h, w = (d - d % 2 for d in frames[0].shape[:2])
    with atomic_path(path) as tmp:
        cmd = [_ffmpeg() or "ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo",
               "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", str(fps), "-i", "-",
               "-pix_fmt", "yuv420p", "-f", "mp4", str(tmp)]
        proc = subprocess.run(cmd, input=b"".join(np.ascontiguousarray(f[:h, :w]).tobytes()
                                                   for f in frames),
                              capture_output=True, check=False)
        if proc.returncode != 0:
            raise OSError(f"ffmpeg failed: {proc.stderr.decode(errors='replace').strip()}")
