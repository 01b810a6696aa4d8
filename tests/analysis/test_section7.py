"""The paper's Section VII play (ddr_escape.analysis._section7) and its Figs. 4-6."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

from ddr_escape.analysis._section7 import (
    PAPER_ESCAPE_TIME,
    paper_game,
    paper_initial_reduced,
    paper_initial_state,
    paper_play,
)
from ddr_escape.solution._construction import end_of_validity


@pytest.fixture(scope="module")
def play():
    return paper_play()


def test_initial_state_on_dispersal_surface():
    x0, y0 = paper_initial_reduced()
    assert y0 == 0.0 and 1.5 < x0 < 1.6
    s = paper_initial_state()
    assert s[2:4].tolist() == [0.0, 0.0] and s[4] == pytest.approx(np.pi / 2)


def test_play_matches_paper(play):
    game = paper_game()
    assert play.escape_time == pytest.approx(float(end_of_validity(game, 0.3)), abs=1e-9)
    assert round(play.escape_time, 2) == PAPER_ESCAPE_TIME
    assert play.escape_angle == pytest.approx(0.3, abs=1e-9)
    # rotation in place first, then backward translation at full speed (the paper's text)
    assert play.controls[0, :2].tolist() == [1.0, -1.0]
    assert play.controls[-1, :2].tolist() == [-1.0, -1.0]
    assert play.switch_times.size == 1 and 0.60 < play.switch_times[0] < 0.61
    # the pursuer keeps one straight line at full speed
    assert np.ptp(play.controls[:, 3]) < 1e-12 and np.all(play.controls[:, 2] == 0.6)


def test_figures_render(paper_figure_objects, tmp_path):
    assert matplotlib.get_backend().lower() == "agg"
    for stem in ("fig4", "fig5", "fig6"):
        path = tmp_path / f"{stem}.png"
        paper_figure_objects[stem].savefig(path)
        assert path.stat().st_size > 5000
    assert len([a for a in paper_figure_objects["fig6"].axes if a.get_visible()]) == 4
