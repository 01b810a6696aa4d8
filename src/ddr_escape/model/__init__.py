"""Layer 1, the model: the game as the paper states it, before anything is solved.

Parameters and their validation (:mod:`.parameters`, :mod:`.validation`), the
policy numbers (:mod:`.policy`: defaults, supported ranges, tolerances),
realistic and reduced frames (:mod:`.frames`, eq. 2), the equations of motion
and the exact motion under constant controls (:mod:`.dynamics`, eqs. 1, 3, 17),
the terminal conditions and the usable part (:mod:`.terminal`, eqs. 4-8) and
the Hamiltonian (:mod:`.hamiltonian`, eqs. 9-16).

May use: numpy only. Nothing else of the package.
"""
