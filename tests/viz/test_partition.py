"""Tests of ddr_escape.plotting: the colour code, partition plots and Figs. 1-3."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.patches import Polygon

from ddr_escape import Game, Region
from ddr_escape.solution._feedback import feedback
from ddr_escape.solution._regions import region_fractions
from ddr_escape.solution._value import solve
from ddr_escape.viz._partition import (
    partition_figure,
    partition_grid,
    plot_partition,
)
from ddr_escape.viz._style import (
    CIRCLE_COLOR,
    COLORS,
    DISPERSAL_COLOR,
    PRIMARY_COLOR,
    ROTATION_COLOR,
    TRANSITION_COLOR,
    partition_legend_handles,
)

from parameter_sets import GAMES


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def polygons(ax, color) -> list[np.ndarray]:
    rgba = to_rgba(color)
    return [
        p.get_xy()
        for p in ax.patches
        if isinstance(p, Polygon) and np.allclose(p.get_facecolor(), rgba)
    ]


def area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def lines(ax, color) -> list:
    rgba = to_rgba(color)
    return [ln for ln in ax.lines if np.allclose(to_rgba(ln.get_color()), rgba)]


def test_colour_code_in_one_place():
    assert COLORS["primary"] == PRIMARY_COLOR
    assert ROTATION_COLOR == COLORS["rotation"] == "goldenrod"
    assert to_rgba(TRANSITION_COLOR) == to_rgba("red")
    assert to_rgba(DISPERSAL_COLOR) == to_rgba("green")
    assert to_rgba(CIRCLE_COLOR) == to_rgba("black")
    r, g, b, _ = to_rgba(PRIMARY_COLOR)
    assert b > r and b > g  # blue
    labels = [h.get_label() for h in partition_legend_handles()]
    assert "primary region" in labels and "rotation region" in labels
    assert len(labels) == 7


def test_partition_is_drawn_from_exact_polygons(game):
    ax = plot_partition(game)
    rd, b = game.detection_radius, game.half_axle
    gold = polygons(ax, ROTATION_COLOR)
    blue = polygons(ax, PRIMARY_COLOR)
    assert len(gold) == 2 and len(blue) == 1
    assert not ax.images  # vector polygons, not a raster
    disk = np.pi * rd**2
    assert sum(map(area, gold)) / disk == pytest.approx(
        region_fractions(game)["rotation"], abs=1e-4
    )
    assert (sum(map(area, gold)) + area(blue[0])) / disk == pytest.approx(1.0, abs=1e-4)
    # the golden lobes hug the x-axis beyond the evader circle, one on each side
    for xy in gold:
        assert np.all(np.abs(xy[:, 0]) >= b * (1 - 1e-9))
        assert np.all(np.hypot(xy[:, 0], xy[:, 1]) <= rd * (1 + 1e-12))
        assert np.min(np.abs(xy[:, 0])) == pytest.approx(b, rel=1e-9)
        assert np.max(np.abs(xy[:, 0])) == pytest.approx(rd, rel=1e-12)
    # a point inside each polygon is in that region of the solution
    for xy, want in [(gold[0], Region.ROTATION), (blue[0], Region.PRIMARY)]:
        cx = 0.5 * (np.min(xy[:, 0]) + np.max(xy[:, 0])) if want == Region.ROTATION else 0.0
        cy = 0.25 * np.max(xy[:, 1]) if want == Region.ROTATION else 0.5 * rd
        assert solve(game, cx, cy).region == want


def test_partition_surfaces_and_circles():
    game = GAMES["paper"]
    ax = plot_partition(game)
    rd, b = game.detection_radius, game.half_axle
    red = lines(ax, TRANSITION_COLOR)
    assert len(red) == 4  # one transition curve per quadrant
    green = lines(ax, DISPERSAL_COLOR)
    assert len(green) == 2
    for ln in green:
        assert np.all(np.asarray(ln.get_ydata()) == 0)
    black = lines(ax, CIRCLE_COLOR)
    bold = [ln for ln in black if ln.get_linewidth() > 2]
    assert len(bold) == len(game.usable_part())
    for ln in bold:  # usable arcs: |cos s| > ρ_v on the circle
        x, y = np.asarray(ln.get_xdata()), np.asarray(ln.get_ydata())
        assert np.allclose(np.hypot(x, y), rd)
        assert np.all(np.abs(y) / rd >= game.rho_v - 1e-12)
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert len(dashed) == 1
    assert np.allclose(np.hypot(dashed[0].get_xdata(), dashed[0].get_ydata()), b)
    assert ax.get_aspect() == 1.0
    assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel()


def test_partition_contours_and_arrows():
    game = GAMES["paper"]
    ax = plot_partition(game, contours=6, arrows=True)
    from matplotlib.contour import ContourSet
    from matplotlib.quiver import Quiver

    cs = [c for c in ax.collections if isinstance(c, ContourSet)]
    assert len(cs) == 1
    levels = cs[0].levels
    vmax = float(game.value(0.0, 0.0))
    assert 3 <= len(levels) <= 12 and np.all((levels > 0) & (levels < vmax))
    q = [c for c in ax.collections if isinstance(c, Quiver)]
    assert len(q) == 1
    # arrows="pursuer" draws the pursuer's optimal heading v2 (clockwise from +y)
    ax2 = plot_partition(game, arrows="pursuer", contours=[1.0, 2.0])
    (qp,) = [c for c in ax2.collections if isinstance(c, Quiver)]
    x, y = qp.X, qp.Y
    _, _, _, v2 = feedback(game, x, y)
    assert np.allclose(qp.U, np.sin(v2)) and np.allclose(qp.V, np.cos(v2))
    with pytest.raises(ValueError):
        plot_partition(game, arrows="sideways")


def test_velocity_arrows_point_along_the_reduced_dynamics():
    from matplotlib.quiver import Quiver

    from ddr_escape.model._dynamics import reduced_dynamics

    game = GAMES["stationary"]
    ax = plot_partition(game, arrows="velocity", arrow_grid=9)
    (q,) = [c for c in ax.collections if isinstance(c, Quiver)]
    dx, dy = reduced_dynamics(game, q.X, q.Y, *feedback(game, q.X, q.Y))
    norm = np.hypot(dx, dy)
    assert np.allclose(q.U, dx / norm) and np.allclose(q.V, dy / norm)


def test_partition_figure_and_grid():
    fig = partition_figure(Game.from_ratios(0.3, 3.0), contours=True)
    assert fig.axes[0].get_legend() is not None
    games = [Game.from_ratios(rv, 4.0) for rv in (0.2, 0.5, 0.8)]
    grid = partition_grid(games, ncols=2)
    visible = [ax for ax in grid.axes if ax.get_visible()]
    assert len(visible) == 3
    assert len(grid.legends) == 1


def golden_fraction(ax) -> float:
    gold = polygons(ax, ROTATION_COLOR)
    (blue,) = polygons(ax, PRIMARY_COLOR)
    g = sum(map(area, gold))
    return g / (g + area(blue))


def test_figure2_golden_region_grows_with_rho_v(paper_figure_objects):
    fig = paper_figure_objects["fig2"]
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    assert [ax.get_title() for ax in axes] == [
        r"(a) $\rho_v = 0.2$",
        r"(b) $\rho_v = 0.4$",
        r"(c) $\rho_v = 0.6$",
        r"(d) $\rho_v = 0.8$",
    ]
    fr = [golden_fraction(ax) for ax in axes]
    assert np.all(np.diff(fr) > 0)
    # and the bold usable arcs shrink
    bold = [
        sum(len(ln.get_xdata()) for ln in lines(ax, "black") if ln.get_linewidth() > 2)
        for ax in axes
    ]
    assert np.all(np.diff(bold) < 0)


def test_figure3_golden_region_grows_with_rho_l(paper_figure_objects):
    fig = paper_figure_objects["fig3"]
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    fr = [golden_fraction(ax) for ax in axes]
    assert np.all(np.diff(fr) > 0)
    for ax, rl in zip(axes, (2, 4, 6, 8), strict=True):
        assert ax.get_xlim()[1] > rl  # each panel at its own scale (b = 1 m)


def test_figure1_schematic_shows_the_paper_quantities(paper_figure_objects):
    fig = paper_figure_objects["fig1"]
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    for symbol in (r"\theta_e", r"\psi_p", "v_2", "$s$", "r_d", "$b$", "(x_p, y_p)", "(x, y)"):
        assert symbol in texts, symbol
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("(a) Realistic") and titles[1].startswith("(b) Reduced")
    for ax in fig.axes:
        assert ax.get_aspect() == 1.0
