"""Layer 1, the model: the game as the paper states it, before anything is solved.

Parameters and their validation (:mod:`.parameters`, :mod:`.validation`), the
policy numbers (:mod:`.policy`: defaults, supported ranges, tolerances),
realistic and reduced frames (:mod:`.frames`, eq. 2), the equations of motion
and the exact motion under constant controls (:mod:`.dynamics`, eqs. 1, 3, 17),
the terminal conditions and the usable part (:mod:`.terminal`, eqs. 4-8) and
the Hamiltonian (:mod:`.hamiltonian`, eqs. 9-16).

May use: numpy only. Nothing else of the package.
"""

from .._lazy import public

_PUBLIC = {
    "GameParameters": ".parameters",
    "TWO_PI": ".constants",
    "in_usable_part": ".terminal",
    "minmax_hamiltonian": ".hamiltonian",
    "optimal_evader_controls": ".hamiltonian",
    "optimal_pursuer_controls": ".hamiltonian",
    "propagate": ".dynamics",
    "realistic_dynamics": ".dynamics",
    "realistic_to_reduced": ".frames",
    "reduced_dynamics": ".dynamics",
    "reduced_to_realistic": ".frames",
    "terminal_point": ".terminal",
    "unit_game": ".parameters",
    "usable_part": ".terminal",
    "usable_part_boundary": ".terminal",
    "wrap_angle": ".frames",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
