"""Shared fixtures: the parameter sets every verification runs over.

Figures are drawn with the Agg backend (no screen needed); the library itself
never switches the user's backend.
"""

from __future__ import annotations

import matplotlib
import pytest

from ddr_escape import Game

from parameter_sets import GAMES

matplotlib.use("Agg")


@pytest.fixture(params=list(GAMES), ids=list(GAMES))
def game(request) -> Game:
    return GAMES[request.param]
