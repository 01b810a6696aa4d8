"""Layer 5, pictures: everything drawn, in the paper's colour code.

The colour code (:mod:`.style`), partitions of the reduced space and Figs. 2-3
(:mod:`.partition`), the schematic of Fig. 1 (:mod:`.schematic`), drawings of a
play and Figs. 4-6 (:mod:`.plays`), sweep heatmaps (:mod:`.sweep_plots`), all
the paper's figures to files (:mod:`.figures`) and animations (:mod:`.animation`).

May use: every layer below (model, solution, sim, analysis) and matplotlib.
Importing this package does not import matplotlib; its modules do.
"""

from .._lazy import public

_PUBLIC = {
    "COLORS": ".style",
    "animate": ".animation",
    "draw_realistic_play": ".plays",
    "draw_reduced_play": ".plays",
    "figure1": ".schematic",
    "figure2": ".partition",
    "figure3": ".partition",
    "figure4": ".plays",
    "figure5": ".plays",
    "figure6": ".plays",
    "plot_partition": ".partition",
    "sweep_figures": ".sweep_plots",
    "write_paper_figures": ".figures",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
