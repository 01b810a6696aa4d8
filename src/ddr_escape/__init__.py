"""ddr-escape: the exact solution of a differential-drive robot escaping a circular region.

Reference implementation of U. Ruiz, "Minimum Time Strategies for a Differential
Drive Robot Escaping from a Circular Detection Region" (arXiv 2501.18899). Start
from :class:`Game`, the front door. The house has one floor per layer, and a
module imports only from the floors below its own:

=====================  ===============================================================
layer                  what it holds
=====================  ===============================================================
:mod:`.model`          parameters and policy, frames (eq. 2), dynamics (eqs. 1, 3, 17),
                       terminal conditions (eqs. 4-8), the Hamiltonian (eqs. 9-16)
:mod:`.solution`       the construction (eqs. 18-24), the value, feedback, surfaces,
                       characteristics, region geometry
:mod:`.sim`            strategies, the closed-loop simulator, its result, many plays
                       at once (:func:`simulate_many`)
:mod:`.analysis`       the Section VII play, baselines, sweeps, benchmarks
:mod:`.viz`            the colour code, partitions, the paper's figures, animation
:mod:`.verify`         the independent HJI cross-check (extra ``hji``)
:mod:`.envs`           Gymnasium and PettingZoo environments (extra ``rl``)
:mod:`.multi`          several cooperating regions: bounds, plays, HJI for N = 2
:class:`Game`          the front door (:mod:`.game`)
:mod:`.web`            the explorer in the browser (``ddr-escape explore``)
:mod:`.cli`            the ``ddr-escape`` command line
=====================  ===============================================================

``import ddr_escape`` loads numpy only; scipy and matplotlib load when first
needed. The value function is ``Game.value`` (or
:func:`ddr_escape.solution._value.value`).
"""

from . import _compat
from ._version import __version__
from .analysis._sweep import sweep, write_csv
from .game import Game
from .model._frames import realistic_to_reduced, reduced_to_realistic, wrap_angle
from .model._parameters import GameParameters
from .sim._controllers import EvaderController, PursuerController
from .sim._many import BatchPlays, simulate_many
from .sim._result import SimulationResult
from .sim._simulator import simulate
from .sim._strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES
from .solution._feedback import evader_control, feedback, pursuer_control, realistic_feedback
from .solution._regions import region_fractions
from .solution._rotation import rotation_range
from .solution._value import Region, Solution, solve, value_and_gradient

__all__ = [
    "BatchPlays",
    "EVADER_STRATEGIES",
    "EvaderController",
    "PURSUER_STRATEGIES",
    "PursuerController",
    "Game",
    "GameParameters",
    "Region",
    "SimulationResult",
    "Solution",
    "__version__",
    "evader_control",
    "feedback",
    "pursuer_control",
    "realistic_feedback",
    "realistic_to_reduced",
    "reduced_to_realistic",
    "region_fractions",
    "rotation_range",
    "simulate",
    "simulate_many",
    "solve",
    "sweep",
    "value_and_gradient",
    "wrap_angle",
    "write_csv",
]

_compat.install()
