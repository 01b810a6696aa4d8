"""All of the paper's figures, written to files in one call.

Fig. 1 comes from :mod:`ddr_escape.viz._schematic`, Figs. 2-3 (the partitions of
Section VI) from :mod:`ddr_escape.viz._partition`, and Figs. 4-6 (the simulation of
Section VII) from :mod:`ddr_escape.viz._plays`, which plays the game of the paper
once (:func:`ddr_escape.analysis.paper_play`, or a result passed in) and
draws the three figures from that one result. Each file is written atomically.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt

from ..analysis._section7 import paper_play
from ..model._atomic import atomic_path
from ..model._policy import FIGURE_FORMATS
from ._partition import figure2, figure3
from ._plays import figure4, figure5, figure6
from ._schematic import figure1

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..sim._result import SimulationResult

__all__ = ["FIGURE_FORMATS", "paper_figures_1_to_3", "write_paper_figures"]



def paper_figures_1_to_3() -> dict[str, Callable[[], Figure]]:
    """Builders of Figs. 1-3 by file stem: ``{"fig1": figure1, "fig2": ..., "fig3": ...}``."""
    return {"fig1": figure1, "fig2": figure2, "fig3": figure3}


def write_paper_figures(
    out_dir: str | Path,
    fmt: str = "png",
    progress: Callable[[str], object] | None = None,
    *,
    dpi: int = 150,
    result: SimulationResult | None = None,
) -> list[Path]:
    """Write the paper's Figs. 1-6 as ``fig1.<fmt>`` ... ``fig6.<fmt>`` in ``out_dir``.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the files; created if missing.
    fmt : {"png", "svg", "pdf"}
        File format.
    progress : callable(str), optional
        Called with a short message before each step (e.g. ``"writing fig2.png"``).
    dpi : int
        Resolution of raster output.
    result : SimulationResult, optional
        The Section VII play (:func:`~ddr_escape.analysis.paper_play`),
        if the caller has it already; computed here otherwise.

    Returns
    -------
    list of Path
        The files written, in order.

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FIGURE_FORMATS`.
    """
    fmt = str(fmt).lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"fmt must be one of {FIGURE_FORMATS}, got {fmt!r}")

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    def say(message: str) -> None:
        if progress is not None:
            progress(message)

    written: list[Path] = []

    def save(stem: str, fig: Figure) -> None:
        path = out / f"{stem}.{fmt}"
        say(f"writing {path.name}")
        try:
            with atomic_path(path) as tmp:
                fig.savefig(tmp, dpi=dpi, format=fmt)
        finally:
            plt.close(fig)
        written.append(path)

    for stem, build in paper_figures_1_to_3().items():
        say(f"drawing {stem}")
        save(stem, build())
    if result is None:
        say("computing the Section VII play")
        result = paper_play()
    for stem, build in (("fig4", figure4), ("fig5", figure5), ("fig6", figure6)):
        say(f"drawing {stem}")
        save(stem, build(result))
    return written
