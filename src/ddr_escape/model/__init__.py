"""Layer 1, the model: the game as the paper states it, before anything is solved.

Parameters and their validation (:mod:`._parameters`, :mod:`._validation`), the
policy numbers (:mod:`._policy`: defaults, supported ranges, tolerances),
realistic and reduced frames (:mod:`._frames`, eq. 2), the equations of motion
and the exact motion under constant controls (:mod:`._dynamics`, eqs. 1, 3, 17),
the terminal conditions and the usable part (:mod:`._terminal`, eqs. 4-8) and
the Hamiltonian (:mod:`._hamiltonian`, eqs. 9-16).

May use: numpy only. Nothing else of the package.
"""

from .._lazy import public

_PUBLIC = {
    "GameParameters": "._parameters",
    "NODE_DEFAULTS": "._policy",
    "TWO_PI": "._constants",
    "in_usable_part": "._terminal",
    "minmax_hamiltonian": "._hamiltonian",
    "optimal_evader_controls": "._hamiltonian",
    "optimal_pursuer_controls": "._hamiltonian",
    "propagate": "._dynamics",
    "realistic_dynamics": "._dynamics",
    "realistic_to_reduced": "._frames",
    "reduced_dynamics": "._dynamics",
    "reduced_to_realistic": "._frames",
    "terminal_point": "._terminal",
    "unit_game": "._parameters",
    "usable_part": "._terminal",
    "usable_part_boundary": "._terminal",
    "wrap_angle": "._frames",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
