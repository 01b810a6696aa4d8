"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`.strategies`), both players of a
play (:mod:`.pair`), and the one play engine (:mod:`.engine`) behind every door: its
held arcs and their exits (:mod:`.arcs`), its continuous-time step
(:mod:`.continuous`), loop (:mod:`.flow`) and events (:mod:`.events`), what it
records (:mod:`.record`), and the escape rule (:mod:`ddr_escape.sim.escape`). One play
sampled for output: :func:`~ddr_escape.sim.simulator.simulate` (result
:class:`~ddr_escape.sim.result.SimulationResult` and its files); many plays at once:
:func:`simulate_many` (:mod:`.many`, result :class:`~.many_result.BatchPlays`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""

from .many import BatchPlays, simulate_many

__all__ = ["BatchPlays", "simulate_many"]
