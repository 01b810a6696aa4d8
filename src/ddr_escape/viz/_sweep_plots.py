"""Heatmaps of a parameter sweep (:func:`ddr_escape.sweep`) over (ρ_l, ρ_v).

The cells sit on index positions (one cell per value, of equal width whatever the
spacing of the values), with the values as tick labels; the numbers in the cells
are black or white by the luminance of the cell's colour (:func:`text_color`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["sweep_figures", "text_color"]


def _grid(table: np.ndarray, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique ρ_v, unique ρ_l and the column as a (n_v, n_l) array (NaN where missing)."""
    rv = np.unique(table["rho_v"])
    rl = np.unique(table["rho_l"])
    z = np.full((rv.size, rl.size), np.nan)
    i = np.searchsorted(rv, table["rho_v"])
    j = np.searchsorted(rl, table["rho_l"])
    z[i, j] = table[column]
    return rv, rl, z


def text_color(rgba: tuple[float, ...]) -> str:
    """Black or white, whichever reads better on a cell of colour ``rgba``.

    Uses the relative luminance of sRGB (WCAG 2: L = 0.2126 R + 0.7152 G + 0.0722 B
    of the linearised channels): black text on cells with L > 0.179, white below,
    the threshold at which both contrast ratios are equal.
    """
    def linear(c: float) -> float:
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (linear(float(c)) for c in rgba[:3])
    return "black" if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.179 else "white"


def _heatmap(
    ax, table: np.ndarray, column: str, title: str, label: str, cmap: str, log: bool
) -> None:
    """One heatmap: cells on index positions (even widths), ticks labelled by the ratios."""
    rv, rl, z = _grid(table, column)
    norm = None
    positive = z[np.isfinite(z) & (z > 0)]
    if log and positive.size == np.isfinite(z).sum() and positive.size:
        if positive.max() > 100 * positive.min():
            norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    mesh = ax.pcolormesh(np.arange(rl.size + 1) - 0.5, np.arange(rv.size + 1) - 0.5, z,
                         cmap=cmap, norm=norm, shading="flat")
    cbar = ax.figure.colorbar(mesh, ax=ax)
    cbar.set_label(label)
    if z.size <= 64:
        for i in range(rv.size):
            for j in range(rl.size):
                if np.isfinite(z[i, j]):
                    ax.text(j, i, f"{z[i, j]:.2f}", ha="center", va="center", fontsize=7,
                            color=text_color(mesh.cmap(mesh.norm(z[i, j]))))
    step_l = max(1, int(np.ceil(rl.size / 12)))  # at most about 12 labels per axis
    step_v = max(1, int(np.ceil(rv.size / 12)))
    ax.set_xticks(np.arange(0, rl.size, step_l), [f"{v:g}" for v in rl[::step_l]])
    ax.set_yticks(np.arange(0, rv.size, step_v), [f"{v:.3g}" for v in rv[::step_v]])
    ax.set_xlabel(r"$\rho_l = r_d / b$")
    ax.set_ylabel(r"$\rho_v = V_d^{\max} / V_r^{\max}$")
    ax.set_title(title)


def sweep_figures(table: np.ndarray) -> list[Figure]:
    """Heatmaps of a :func:`~ddr_escape.sweep` table over the (ρ_l, ρ_v) grid.

    Returns three figures: (1) the rotation fraction of the disk and the usable
    fraction of the circle; (2) the mean and max time saved by optimal play over
    ``flee``; (3) the same over ``straight``. The games are those of
    :func:`~ddr_escape.sweep`
    (V_r^max = 1 m/s, b = 1 m), so times are in s; time scales are logarithmic
    when they span more than two decades.
    """

    saved = "time saved (s)"
    specs: list[tuple[str, list[tuple[str, str, str, str]]]] = [
        (
            "Size of the rotation region and of the usable part",
            [
                ("rotation_fraction", "Rotation region (golden)", "fraction of the disk", "YlOrBr"),
                ("usable_fraction", "Usable part", "fraction of the circle", "Blues"),
            ],
        ),
        (
            "Time saved by optimal play over flee (turn away, then drive)",
            [
                ("mean_saved_flee", "Mean over the disk", saved, "viridis"),
                ("max_saved_flee", "Max over the disk", saved, "viridis"),
            ],
        ),
        (
            "Time saved by optimal play over straight (drive along the heading)",
            [
                ("mean_saved_straight", "Mean over the disk", saved, "magma"),
                ("max_saved_straight", "Max over the disk", saved, "magma"),
            ],
        ),
    ]
    figures = []
    for suptitle, spec in specs:
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.4), layout="constrained")
        for ax, (column, title, label, cmap) in zip(axes, spec, strict=True):
            _heatmap(ax, table, column, title, label, cmap, log=label == saved)
        fig.suptitle(rf"{suptitle}; $V_r^{{\max}}$ = 1 m/s, b = 1 m")
        figures.append(fig)
    return figures
