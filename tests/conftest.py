"""Shared fixtures: the parameter sets every verification runs over, and the paper's
figures drawn once per session.

Figures are drawn with the Agg backend (no screen needed); the library itself
never switches the user's backend.

Hypothesis runs derandomized (the profile ``deterministic``): the same examples on every
run and machine, so that a failure in CI is a failure on every clone. To search afresh,
run with ``HYPOTHESIS_PROFILE=explore`` (random examples; a failure found is stored in
``.hypothesis/`` and replayed first next time).
"""

from __future__ import annotations

import importlib.abc
import os
import sys
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import pytest
from hypothesis import settings

from ddr_escape import Game
from ddr_escape.analysis._section7 import paper_play
from ddr_escape.viz._figures import paper_figures_1_to_3, write_paper_figures
from ddr_escape.viz._plays import figure4, figure5, figure6

from parameter_sets import GAMES

matplotlib.use("Agg")

settings.register_profile("deterministic", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))


class _WithoutFastExtra(importlib.abc.MetaPathFinder):
    """Hides numba, as on a machine without the ``fast`` extra (``make test``'s second pass)."""

    def find_spec(self, name, path=None, target=None):
        if name == "numba" or name.startswith("numba."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


if os.environ.get("DDR_ESCAPE_TEST_WITHOUT_FAST"):
    sys.meta_path.insert(0, _WithoutFastExtra())


@pytest.fixture(params=list(GAMES), ids=list(GAMES))
def game(request) -> Game:
    return GAMES[request.param]


@pytest.fixture(scope="session")
def paper_figures(tmp_path_factory) -> tuple[list[Path], list[str]]:
    """Figs. 1-6 of the paper as PNG files, drawn once: (paths, progress messages)."""
    messages: list[str] = []
    out = tmp_path_factory.mktemp("paper_figures")
    return write_paper_figures(out, progress=messages.append, dpi=60), messages


@pytest.fixture(scope="session")
def paper_figure_objects() -> dict:
    """Figs. 1-6 as matplotlib Figures, drawn once per session: {"fig1": Figure, ...}."""
    drawn = {stem: build() for stem, build in paper_figures_1_to_3().items()}
    play = paper_play()
    drawn.update(fig4=figure4(play), fig5=figure5(play), fig6=figure6(play))
    for fig in drawn.values():
        plt.close(fig)  # out of pyplot's registry; the Figure itself stays usable
    return drawn
