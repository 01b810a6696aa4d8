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
========================  ==============================================
"""

from .game import Game
from .value import Region, Solution

__all__ = ["Game", "Region", "Solution"]

__version__ = "0.1.0"
