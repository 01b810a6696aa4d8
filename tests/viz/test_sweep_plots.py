"""Sweep heatmaps: cells on index positions with tick labels, text colour from luminance."""

from __future__ import annotations

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh

from ddr_escape.analysis._sweep import sweep
from ddr_escape.viz._sweep_plots import sweep_figures, text_color

matplotlib.use("Agg")


def luminance(rgba) -> float:
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3]]
    return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]


def contrast(a: float, b: float) -> float:
    return (max(a, b) + 0.05) / (min(a, b) + 0.05)


@pytest.mark.parametrize(
    ("rgba", "want"),
    [((1, 1, 1, 1), "black"), ((0, 0, 0, 1), "white"), ((1, 1, 0.6, 1), "black"),
     ((0.05, 0.1, 0.45, 1), "white"), ((0.0, 0.8, 0.0, 1), "black"), ((0.8, 0, 0, 1), "white")],
)
def test_text_colour_is_the_one_of_higher_contrast(rgba, want):
    assert text_color(rgba) == want
    lum = luminance(rgba)
    best = "black" if contrast(lum, 0.0) >= contrast(lum, 1.0) else "white"
    assert text_color(rgba) == best


@pytest.fixture(scope="module")
def figures():
    table = sweep([0.0, 0.3, 0.6, 0.9], [1.5, 2.0, 4.0, 8.0], n_states=200, progress=False)
    figs = sweep_figures(table)
    yield figs
    for fig in figs:
        plt.close(fig)


def heatmaps(fig):
    """(axes, mesh) of each heatmap of a figure (not the colour bars)."""
    out = [(ax, c) for ax in fig.axes for c in ax.collections
           if isinstance(c, QuadMesh) and "rho_l" in ax.get_xlabel()]
    assert len(out) == 2
    return out


def test_cells_are_even_and_labelled_by_the_values(figures):
    for fig in figures:
        for ax, mesh in heatmaps(fig):
            coords = mesh.get_coordinates()
            widths = np.diff(coords[0, :, 0])
            heights = np.diff(coords[:, 0, 1])
            np.testing.assert_allclose(widths, 1.0)  # uneven rho_l, even cells
            np.testing.assert_allclose(heights, 1.0)
            assert [t.get_text() for t in ax.get_xticklabels()] == ["1.5", "2", "4", "8"]
            assert [t.get_text() for t in ax.get_yticklabels()] == ["0", "0.3", "0.6", "0.9"]


def test_every_cell_label_reads_against_its_cell(figures):
    for fig in figures:
        for ax, mesh in heatmaps(fig):
            z = np.asarray(mesh.get_array()).reshape(4, 4)
            assert len(ax.texts) == 16
            for text in ax.texts:
                j, i = (int(round(v)) for v in text.get_position())
                cell = mesh.cmap(mesh.norm(z[i, j]))
                lum = luminance(cell)
                colour = matplotlib.colors.to_rgb(text.get_color())
                other = 1.0 - luminance(colour)  # the rejected choice
                assert contrast(lum, luminance(colour)) >= contrast(lum, other)
