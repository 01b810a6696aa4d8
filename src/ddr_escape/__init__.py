"""ddr-escape: the exact solution of a differential-drive robot escaping a circular region.

Reference implementation of U. Ruiz, "Minimum Time Strategies for a Differential
Drive Robot Escaping from a Circular Detection Region" (arXiv 2501.18899). Start
from :class:`Game`; each equation of the paper lives in one module:

========================  ==============================================
module                    paper
========================  ==============================================
:mod:`.frames`            eq. (2), realistic <-> reduced space
:mod:`.dynamics`          eqs. (1), (3), (17)
:mod:`.terminal`          eqs. (4)-(8), usable part and its boundary
:mod:`.hamiltonian`       eqs. (9)-(16)
:mod:`.construction`      eqs. (18)-(24), Table I
:mod:`.surfaces`          transition and dispersal surfaces, barrier
:mod:`.value`             the value and optimal play at every state
:mod:`.feedback`          optimal feedback strategies
:mod:`.simulation`        closed-loop plays in realistic space (Sec. VII)
:mod:`.strategies`        built-in strategies for the simulator
:mod:`.characterization`  Sec. VI: region fractions and parameter sweeps
:mod:`.plotting`          partition plots and Figs. 1-3
:mod:`.section7`          the Section VII play and Figs. 4-6
:mod:`.figures`           every paper figure to files
:mod:`.animation`         GIF/MP4 of a play
:mod:`.hji`               independent HJI grid cross-check (extra ``hji``)
========================  ==============================================

Plotting modules import matplotlib only when they draw. The value function is
``Game.value`` (or :func:`ddr_escape.value.value`).
"""

from .characterization import region_fractions, sweep, write_csv
from .feedback import evader_control, feedback, pursuer_control, realistic_feedback
from .frames import realistic_to_reduced, reduced_to_realistic, wrap_angle
from .game import Game
from .simulation import SimulationResult, simulate
from .strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES
from .value import Region, Solution, rotation_range, solve, value_and_gradient

__all__ = [
    "EVADER_STRATEGIES",
    "PURSUER_STRATEGIES",
    "Game",
    "Region",
    "SimulationResult",
    "Solution",
    "evader_control",
    "feedback",
    "pursuer_control",
    "realistic_feedback",
    "realistic_to_reduced",
    "reduced_to_realistic",
    "region_fractions",
    "rotation_range",
    "simulate",
    "solve",
    "sweep",
    "value_and_gradient",
    "wrap_angle",
    "write_csv",
]

__version__ = "0.1.0"
