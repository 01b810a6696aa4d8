"""Layer 5, pictures: everything drawn, in the paper's colour code.

The colour code (:mod:`.style`), partitions of the reduced space and Figs. 2-3
(:mod:`.partition`), the schematic of Fig. 1 (:mod:`.schematic`), drawings of a
play and Figs. 4-6 (:mod:`.plays`), sweep heatmaps (:mod:`.sweep_plots`), all
the paper's figures to files (:mod:`.figures`) and animations (:mod:`.animation`).

May use: every layer below (model, solution, sim, analysis) and matplotlib.
Importing this package does not import matplotlib; its modules do.
"""
