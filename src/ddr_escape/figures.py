"""All of the paper's figures, written to files in one call.

Figs. 1-3 come from :mod:`ddr_escape.plotting` (the schematic and the partitions
of Section VI); Figs. 4-6 (the simulation of Section VII) from
:mod:`ddr_escape.section7`, imported only when needed, which plays the game of
the paper once (:func:`ddr_escape.section7.paper_play`) and draws the three
figures from that one result.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIGURE_FORMATS", "paper_figures_1_to_3", "write_paper_figures"]

#: File formats accepted by :func:`write_paper_figures`.
FIGURE_FORMATS: tuple[str, ...] = ("png", "svg", "pdf")


def paper_figures_1_to_3() -> dict[str, Callable[[], Figure]]:
    """Builders of Figs. 1-3 by file stem: ``{"fig1": figure1, "fig2": ..., "fig3": ...}``."""
    from .plotting import figure1, figure2, figure3

    return {"fig1": figure1, "fig2": figure2, "fig3": figure3}


def write_paper_figures(
    out_dir: str | Path,
    fmt: str = "png",
    progress: Callable[[str], object] | None = None,
    *,
    dpi: int = 150,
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

    Returns
    -------
    list of Path
        The files written, in order. Figs. 4-6 are written only if
        :mod:`ddr_escape.section7` exists; otherwise the list ends with
        ``fig3`` (and ``progress`` is told why).

    Raises
    ------
    ValueError
        If ``fmt`` is not one of :data:`FIGURE_FORMATS`.
    """
    fmt = str(fmt).lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"fmt must be one of {FIGURE_FORMATS}, got {fmt!r}")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    def say(message: str) -> None:
        if progress is not None:
            progress(message)

    written: list[Path] = []

    def save(stem: str, fig: Figure) -> None:
        path = out / f"{stem}.{fmt}"
        say(f"writing {path.name}")
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        written.append(path)

    for stem, build in paper_figures_1_to_3().items():
        say(f"drawing {stem}")
        save(stem, build())
    if importlib.util.find_spec(f"{__package__}.section7") is None:
        say("skipping fig4-fig6: ddr_escape.section7 is not available")
        return written
    section7 = importlib.import_module(f"{__package__}.section7")
    say("computing the Section VII play")
    result = section7.paper_play()
    for stem, build in (
        ("fig4", section7.figure4),
        ("fig5", section7.figure5),
        ("fig6", section7.figure6),
    ):
        say(f"drawing {stem}")
        save(stem, build(result))
    return written
