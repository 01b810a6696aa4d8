"""Heatmaps of a parameter sweep (:func:`ddr_escape.analysis.sweep.sweep`) over (ρ_l, ρ_v)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["sweep_figures"]


def _grid(table: np.ndarray, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique ρ_v, unique ρ_l and the column as a (n_v, n_l) array (NaN where missing)."""
    rv = np.unique(table["rho_v"])
    rl = np.unique(table["rho_l"])
    z = np.full((rv.size, rl.size), np.nan)
    i = np.searchsorted(rv, table["rho_v"])
    j = np.searchsorted(rl, table["rho_l"])
    z[i, j] = table[column]
    return rv, rl, z


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres v (midpoints; half a step beyond the ends)."""
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _heatmap(
    ax, table: np.ndarray, column: str, title: str, label: str, cmap: str, log: bool
) -> None:

    rv, rl, z = _grid(table, column)
    norm = None
    positive = z[np.isfinite(z) & (z > 0)]
    if log and positive.size == np.isfinite(z).sum() and positive.size:
        if positive.max() > 100 * positive.min():
            norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    mesh = ax.pcolormesh(_edges(rl), _edges(rv), z, cmap=cmap, norm=norm, shading="flat")
    cbar = ax.figure.colorbar(mesh, ax=ax)
    cbar.set_label(label)
    if z.size <= 64:
        for i, v in enumerate(rv):
            for j, w in enumerate(rl):
                if np.isfinite(z[i, j]):
                    light = mesh.norm(z[i, j]) > 0.6
                    ax.text(
                        w,
                        v,
                        f"{z[i, j]:.2f}",
                        ha="center",
                        va="center",
                        fontsize=7,
                        color="black" if light else "white",
                    )
    ax.set_xlabel(r"$\rho_l = r_d / b$")
    ax.set_ylabel(r"$\rho_v = V_d^{\max} / V_r^{\max}$")
    ax.set_title(title)


def sweep_figures(table: np.ndarray) -> list[Figure]:
    """Heatmaps of a :func:`sweep` table over the (ρ_l, ρ_v) grid.

    Returns three figures: (1) the rotation fraction of the disk and the usable
    fraction of the circle; (2) the mean and max time saved by optimal play over
    ``flee``; (3) the same over ``straight``. The games are those of :func:`sweep`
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
