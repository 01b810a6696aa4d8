"""The paper's Figs. 1-6 written to files: drawn once per session (the ``paper_figures``
fixture of conftest.py) and checked here; the vector formats drawn once each."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pytest

from ddr_escape.viz import _figures as figures

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_figures_1_to_6_are_written_as_png(paper_figures):
    paths, messages = paper_figures
    assert [p.name for p in paths] == [f"fig{i}.png" for i in range(1, 7)]
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
        assert p.stat().st_size > 10_000
    assert "writing fig2.png" in messages and "writing fig6.png" in messages
    assert "computing the Section VII play" in messages
    assert plt.get_fignums() == []  # every figure closed after saving


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["svg", "PDF"])
def test_vector_formats(tmp_path, fmt):
    paths = figures.write_paper_figures(tmp_path, fmt=fmt)
    assert [p.suffix for p in paths] == [f".{fmt.lower()}"] * 6
    head = paths[1].read_bytes()[:200]
    assert (b"<svg" in head or b"<?xml" in head) if fmt == "svg" else head.startswith(b"%PDF")


def test_unknown_format(tmp_path):
    with pytest.raises(ValueError, match="fmt"):
        figures.write_paper_figures(tmp_path, fmt="bmp")
