"""The GIF: drawn once and blitted, --fps and --dpi honoured, a legend, both panels used."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from ddr_escape.analysis._section7 import paper_play
from ddr_escape.viz import _animation as animation
from ddr_escape.viz._animation import animate, check_animation_path

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def play():
    return paper_play()


def test_background_drawn_once_and_frames_move(play, tmp_path, monkeypatch):
    calls = []
    real = FigureCanvasAgg.draw

    def counting(self, *args, **kwargs):
        calls.append(1)
        return real(self, *args, **kwargs)

    monkeypatch.setattr(FigureCanvasAgg, "draw", counting)
    path = animate(play, tmp_path / "p.gif", max_frames=12, dpi=40)
    assert len(calls) == 1  # one full draw for 12 frames: the rest is blitting
    with Image.open(path) as im:
        assert im.n_frames == 12
        frames = []
        for k in (0, 11):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    assert np.abs(frames[0] - frames[1]).sum() > 0


@pytest.mark.parametrize(("fps", "dpi"), [(10, 40), (25, 60)])
def test_fps_and_dpi(play, tmp_path, fps, dpi):
    path = animate(play, tmp_path / "p.gif", fps=fps, dpi=dpi, max_frames=5)
    with Image.open(path) as im:
        assert im.info["duration"] == round(1000 / fps)
        assert im.size[1] == round(5 * dpi)  # the figure is 5 inches high


def test_default_is_legible_and_has_a_legend(play, tmp_path, monkeypatch):
    seen = {}
    real = animation.plt.close

    def measure(fig):  # just before the animation closes its figure
        renderer = fig.canvas.get_renderer()
        ax_w, ax_r = fig.axes[:2]
        seen["legend"] = [t.get_text() for t in ax_w.get_legend().get_texts()]
        seen["heights"] = [ax.get_window_extent(renderer).height / fig.bbox.height
                           for ax in (ax_w, ax_r)]
        seen["tick_px"] = ax_w.get_xticklabels()[0].get_fontsize() * fig.dpi / 72
        return real(fig)

    monkeypatch.setattr(animation.plt, "close", measure)
    path = animate(play, tmp_path / "p.gif", max_frames=3)
    assert any("pursuer" in t for t in seen["legend"])
    assert any("robot" in t for t in seen["legend"])
    assert min(seen["heights"]) > 0.7  # both panels fill the height: no wasted half
    assert seen["tick_px"] >= 11  # legible text
    with Image.open(path) as im:
        assert im.size[1] >= 400


def test_mp4_without_ffmpeg_is_refused_up_front(monkeypatch, tmp_path):
    monkeypatch.setattr(animation, "_ffmpeg", lambda: None)
    with pytest.raises(ValueError, match="ffmpeg"):
        check_animation_path(tmp_path / "x.mp4")
    assert check_animation_path(tmp_path / "x.gif").name == "x.gif"
