"""Shared fixtures: the parameter sets every verification runs over."""

from __future__ import annotations

import pytest

from ddr_escape import Game

from parameter_sets import GAMES


@pytest.fixture(params=list(GAMES), ids=list(GAMES))
def game(request) -> Game:
    return GAMES[request.param]
