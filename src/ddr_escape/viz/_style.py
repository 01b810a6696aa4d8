"""The paper's colour code: one place for every colour and line style of every figure.

Blue is the primary region, golden the rotation in place, red the transition
surface and green the dispersal surface; the detection circle is black, bold
on the usable part, and the evader's circle of radius b is dashed. In realistic
space the pursuer is blue and the robot red.
"""

from __future__ import annotations

from typing import Any

from matplotlib.lines import Line2D
from matplotlib.patches import Patch

__all__ = [
    "CIRCLE_COLOR",
    "CIRCLE_WIDTH",
    "COLORS",
    "DISPERSAL_COLOR",
    "EVADER_CIRCLE_COLOR",
    "EVADER_CIRCLE_STYLE",
    "PRIMARY_COLOR",
    "PRIMARY_LINE_COLOR",
    "PURSUER_COLOR",
    "ROBOT_COLOR",
    "ROTATION_COLOR",
    "SURFACE_WIDTH",
    "TRANSITION_COLOR",
    "USABLE_WIDTH",
    "partition_legend_handles",
]

#: Fill of the primary region (both players translate at full speed).
PRIMARY_COLOR = "#7fa7dc"
#: Fill of the rotation region (the evader first rotates in place).
ROTATION_COLOR = "goldenrod"
#: The transition surface (the evader switches from rotation to translation).
TRANSITION_COLOR = "red"
#: The dispersal surface (the x-axis).
DISPERSAL_COLOR = "green"
#: The detection circle (the target set, eq. 4); bold on the usable part.
CIRCLE_COLOR = "black"
#: Line style of the evader's circle of radius b.
EVADER_CIRCLE_STYLE = "--"

#: Lines of primary (translation) motion in a play, and the pursuer's marks.
PRIMARY_LINE_COLOR = "tab:blue"
#: The pursuer (the detection region's centre) in realistic space.
PURSUER_COLOR = "tab:blue"
#: The robot (the evader) in realistic space.
ROBOT_COLOR = "tab:red"
#: The evader's circle of radius b in reduced space.
EVADER_CIRCLE_COLOR = "dimgray"

#: The colour code in one place.
COLORS: dict[str, str] = {
    "primary": PRIMARY_COLOR,
    "rotation": ROTATION_COLOR,
    "transition": TRANSITION_COLOR,
    "dispersal": DISPERSAL_COLOR,
    "circle": CIRCLE_COLOR,
    "evader": EVADER_CIRCLE_COLOR,
    "pursuer": PURSUER_COLOR,
    "robot": ROBOT_COLOR,
}

#: Line width of the usable part (bold arcs of the circle).
USABLE_WIDTH = 4.0
#: Line width of the detection circle.
CIRCLE_WIDTH = 1.2
#: Line width of the singular surfaces.
SURFACE_WIDTH = 2.0


def partition_legend_handles() -> list[Any]:
    """Legend proxies of the colour code, in the order of the paper's caption."""

    return [
        Line2D([], [], color=CIRCLE_COLOR, lw=CIRCLE_WIDTH, label="detection circle"),
        Line2D([], [], color=CIRCLE_COLOR, lw=USABLE_WIDTH, label="usable part (UP)"),
        Line2D(
            [],
            [],
            color=COLORS["evader"],
            lw=1.0,
            ls=EVADER_CIRCLE_STYLE,
            label="evader's radius b",
        ),
        Patch(facecolor=PRIMARY_COLOR, edgecolor="none", label="primary region"),
        Patch(facecolor=ROTATION_COLOR, edgecolor="none", label="rotation region"),
        Line2D([], [], color=TRANSITION_COLOR, lw=SURFACE_WIDTH, label="transition surface"),
        Line2D([], [], color=DISPERSAL_COLOR, lw=SURFACE_WIDTH, label="dispersal surface"),
    ]
