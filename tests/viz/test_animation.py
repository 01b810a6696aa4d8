"""Tests of ddr_escape.animation."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from ddr_escape import Game
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._simulator import simulate
from ddr_escape.viz._animation import animate


@pytest.fixture(scope="module")
def result():
    g = Game.paper()
    xp, yp = reduced_to_realistic(1.2, 0.5, 0.0, 0.0, 0.0)
    return simulate(g, (float(xp), float(yp), 0.0, 0.0, 0.0), samples=60)


def test_gif_has_several_frames(result, tmp_path):
    path = animate(result, tmp_path / "play.gif", fps=5, max_frames=8, dpi=40)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames >= 5


def test_bad_suffix_and_missing_ffmpeg(result, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        animate(result, tmp_path / "play.avi")
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(ValueError, match="ffmpeg"):
        animate(result, tmp_path / "play.mp4")
    assert not np.isnan(result.escape_time)
