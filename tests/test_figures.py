"""Tests of ddr_escape.figures: the paper's Figs. 1-6 written to files."""

from __future__ import annotations

import importlib.util

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from ddr_escape import figures  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _without_section7(monkeypatch):
    real = importlib.util.find_spec

    def find_spec(name, *args, **kwargs):
        if name.endswith(".section7"):
            return None
        return real(name, *args, **kwargs)

    monkeypatch.setattr(figures.importlib.util, "find_spec", find_spec)


def test_figures_1_to_3_are_written_as_png(tmp_path, monkeypatch):
    _without_section7(monkeypatch)
    messages: list[str] = []
    paths = figures.write_paper_figures(tmp_path / "out", progress=messages.append, dpi=60)
    assert [p.name for p in paths] == ["fig1.png", "fig2.png", "fig3.png"]
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
        assert p.stat().st_size > 10_000
    assert "writing fig2.png" in messages
    assert any("section7" in m for m in messages)  # says why Figs. 4-6 are missing
    assert plt.get_fignums() == []  # every figure closed after saving


@pytest.mark.parametrize("fmt", ["svg", "PDF"])
def test_vector_formats(tmp_path, monkeypatch, fmt):
    _without_section7(monkeypatch)
    paths = figures.write_paper_figures(tmp_path, fmt=fmt)
    assert [p.suffix for p in paths] == [f".{fmt.lower()}"] * 3
    head = paths[1].read_bytes()[:200]
    assert (b"<svg" in head or b"<?xml" in head) if fmt == "svg" else head.startswith(b"%PDF")


def test_unknown_format(tmp_path):
    with pytest.raises(ValueError, match="fmt"):
        figures.write_paper_figures(tmp_path, fmt="bmp")


def test_figures_4_to_6_from_section7(tmp_path):
    pytest.importorskip("ddr_escape.section7")
    messages: list[str] = []
    paths = figures.write_paper_figures(tmp_path, progress=messages.append, dpi=60)
    assert [p.name for p in paths] == [f"fig{i}.png" for i in range(1, 7)]
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
    assert "writing fig6.png" in messages
