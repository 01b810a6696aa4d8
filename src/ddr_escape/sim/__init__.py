"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`.strategies`), both players of a
play (:mod:`.pair`), and the one play engine (:mod:`.engine`) behind every door: its
held arcs and their exits (:mod:`.arcs`), its continuous-time steps (explicit
:mod:`.continuous`, implicit :mod:`.radau` where the play is stiff, chosen by :mod:`.stiff`),
loop (:mod:`.flow`, :mod:`.flow_one`), events (:mod:`.events`) and sliding modes
(:mod:`.sliding`), what it
records (:mod:`.record`), and the escape rule (:mod:`ddr_escape.sim.escape`). One play
sampled for output: :func:`~ddr_escape.sim.simulator.simulate` (result
:class:`~ddr_escape.sim.result.SimulationResult` and its files); many plays at once:
:func:`simulate_many` (:mod:`.many`, result :class:`~.many_result.BatchPlays`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""

from .._lazy import public

_PUBLIC = {
    "BatchPlays": ".many_result",
    "CallableStrategy": ".strategy",
    "EscapeNodeLogic": ".escape_node",
    "EvaderController": ".controllers",
    "METHODS": ".engine",
    "Pair": ".pair",
    "PursuerController": ".controllers",
    "SimulationResult": ".result",
    "Strategy": ".strategy",
    "as_strategy": ".strategy",
    "builtin_names": ".strategy",
    "escape_many": ".arcs",
    "play": ".engine",
    "propagate_many": ".arcs",
    "simulate": ".simulator",
    "simulate_many": ".many",
    "step_many": ".arcs",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
