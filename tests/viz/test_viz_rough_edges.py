"""Small things a new user hit: one unit style, the demo's one play, the ignored sweep folder."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.pyplot as plt

from ddr_escape import Game
from ddr_escape.analysis._section7 import paper_play
from ddr_escape.viz import _figures as figures
from ddr_escape.viz._partition import partition_figure

ROOT = Path(__file__).resolve().parents[2]


def _labels(fig):
    for ax in fig.axes:
        yield ax.get_xlabel()
        yield ax.get_ylabel()


def test_one_unit_style_in_every_figure(paper_figure_objects):
    figs = [*paper_figure_objects.values(), partition_figure(Game.paper(), contours=3)]
    seen = 0
    for fig in figs:
        for label in _labels(fig):
            assert not re.search(r"\[(m|s|rad|m/s)\]", label), label
            seen += "(m)" in label
    plt.close(figs[-1])
    assert seen >= 6


def test_paper_figures_reuse_a_given_play(tmp_path, monkeypatch):
    play = paper_play()
    monkeypatch.setattr(figures, "paper_play", lambda: (_ for _ in ()).throw(
        AssertionError("played again")))
    written = figures.write_paper_figures(tmp_path, dpi=30, result=play)
    assert [p.name for p in written] == [f"fig{k}.png" for k in range(1, 7)]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary files


def test_default_sweep_folder_is_ignored():
    ignored = (ROOT / ".gitignore").read_text().split()
    assert "ddr-escape-sweep/" in ignored and "ddr-escape-output/" in ignored
