"""Shared fixtures: the parameter sets every verification runs over."""

from __future__ import annotations

import pytest

from parameter_sets import GAMES

from ddr_escape import Game



@pytest.fixture(params=list(GAMES), ids=list(GAMES))
def game(request) -> Game:
    return GAMES[request.param]
