"""Layer 5, pictures: everything drawn, in the paper's colour code.

The colour code (:mod:`._style`), partitions of the reduced space and Figs. 2-3
(:mod:`._partition`), the schematic of Fig. 1 (:mod:`._schematic`), drawings of a
play and Figs. 4-6 (:mod:`._plays`), sweep heatmaps (:mod:`._sweep_plots`), all
the paper's figures to files (:mod:`._figures`) and animations (:mod:`._animation`).

May use: every layer below (model, solution, sim, analysis) and matplotlib.
Importing this package does not import matplotlib; its modules do.
"""

from .._lazy import public

_PUBLIC = {
    "COLORS": "._style",
    "animate": "._animation",
    "draw_realistic_play": "._plays",
    "draw_reduced_play": "._plays",
    "figure1": "._schematic",
    "figure2": "._partition",
    "figure3": "._partition",
    "figure4": "._plays",
    "figure5": "._plays",
    "figure6": "._plays",
    "plot_partition": "._partition",
    "sweep_figures": "._sweep_plots",
    "write_paper_figures": "._figures",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
