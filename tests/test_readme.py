"""The README's Python tour runs, and the numbers it quotes are what the code gives."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_the_python_tour_runs():
    blocks = python_blocks()
    assert blocks
    namespace: dict = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), namespace)  # noqa: S102
    game = namespace["game"]
    assert game.value(0.0, 0.0) == 5.0  # the closed form r_d / (V_r - V_d), exactly
    # the RL tour counts the episodes that never escaped (NaN regret) instead of dropping them
    regrets, failed = namespace["regrets"], namespace["failed"]
    assert failed.tolist() == np.isnan(regrets).tolist() and failed.size == 30
    assert "nanmean" not in README.read_text(encoding="utf-8")
    assert float(game.switch_time(0.3)) == pytest.approx(3.23, abs=0.005)
    assert float(game.end_of_validity(0.3)) == pytest.approx(3.837, abs=0.0005)
    a = np.arccos(0.6)
    assert np.allclose(np.array(game.usable_part()), [(0, a), (np.pi - a, np.pi + a),
                                                      (2 * np.pi - a, 2 * np.pi)])
    assert np.round(game.usable_part()[1], 3).tolist() == [2.214, 4.069]


def test_the_figures_it_shows_exist():
    for name in re.findall(r"\]\((docs/figures/[^)]+)\)", README.read_text(encoding="utf-8")):
        assert (README.parent / name).is_file(), name
