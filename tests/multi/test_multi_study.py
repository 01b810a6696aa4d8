"""Tables and figures of the several-regions game (ddr_escape.multi._study, .figures)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from ddr_escape.multi import MultiGame, play
from ddr_escape.multi._figures import animate_play, gap_figure, save, slice_figure
from ddr_escape.multi._study import cooperation_table, gap_table, random_starts, strategy_table

MG = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def test_random_starts_are_seeded_and_hold_the_robot():
    a, b = random_starts(MG, 50, seed=3), random_starts(MG, 50, seed=3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (50, 2, 2)
    assert (np.linalg.norm(a, axis=-1) < MG.radii).any(axis=-1).all()


def test_gap_table_agrees_with_the_bounds():
    rows = gap_table({"g": MG}, count=500, seed=1)
    lo, up = MG.bounds(random_starts(MG, 500, seed=1))
    assert rows[0]["mean gap (s)"] == pytest.approx(float(np.mean(up - lo)))
    assert float(rows[0]["exact (gap <= 1e-12 s)"]) == pytest.approx(
        np.mean(up - lo <= 1e-12), abs=1e-3
    )


def test_strategy_and_cooperation_tables_are_plays():
    rows = strategy_table(MG, count=2, seed=0)
    plan_ind = next(r for r in rows if r["evader"] == "plan" and r["regions"] == "independent")
    starts = random_starts(MG, 2, 0)
    times = [play(MG, c, evader="plan", pursuers="independent").escape_time for c in starts]
    assert plan_ind["mean escape (s)"] == pytest.approx(np.mean(times))
    coop = cooperation_table(separations=(1.0,), rho_vs=(0.5,), count=2)
    assert coop[0]["gain (s)"] == pytest.approx(coop[0]["guard (s)"] - coop[0]["independent (s)"])
    assert coop[0]["bound gap (s)"] >= 0


def test_figures_are_written(tmp_path):
    save(slice_figure(MG, [1.5, 0.0], n=41), tmp_path / "slice.png")
    save(gap_figure(MG, [1.5, 0.0], n=41), tmp_path / "gap.png")
    result = play(MG, [[0.3, 1.0], [1.5, -0.5]], evader="plan", pursuers="guard")
    animate_play(MG, result, tmp_path / "play.gif", frames=8)
    for name in ("slice.png", "gap.png"):
        with Image.open(tmp_path / name) as im:
            assert im.format == "PNG" and im.width > 300
    with Image.open(tmp_path / "play.gif") as im:
        assert im.format == "GIF" and im.n_frames == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gap.png", "play.gif", "slice.png"]
