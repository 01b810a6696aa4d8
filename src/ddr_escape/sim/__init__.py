"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`._strategies`), both players of a
play (:mod:`._pair`), and the one play engine (:mod:`._engine`) behind every door: its
held arcs and their exits (:mod:`._arcs`), its continuous-time steps (explicit
:mod:`._continuous`, implicit :mod:`._radau` where the play is stiff, chosen by :mod:`._stiff`),
loop (:mod:`._flow`, :mod:`._flow_one`), events (:mod:`._events`) and sliding modes
(:mod:`._sliding`), what it
records (:mod:`._record`), and the escape rule (:mod:`ddr_escape.sim._escape`). One play
sampled for output: :func:`~ddr_escape.sim.simulate` (result
:class:`~ddr_escape.sim.SimulationResult` and its files); many plays at once:
:func:`simulate_many` (:mod:`._many`, result :class:`~._many_result.BatchPlays`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""

from .._lazy import public

_PUBLIC = {
    "BatchPlays": "._many_result",
    "CallableStrategy": "._strategy",
    "EscapeNodeLogic": "._escape_node",
    "EscapeNodeSettings": "._escape_node",
    "NodeStatus": "._escape_node",
    "EvaderController": "._controllers",
    "METHODS": "._engine",
    "Pair": "._pair",
    "PursuerController": "._controllers",
    "SimulationResult": "._result",
    "Strategy": "._strategy",
    "as_strategy": "._strategy",
    "builtin_names": "._strategy",
    "escape_many": "._arcs",
    "play": "._engine",
    "propagate_many": "._arcs",
    "simulate": "._simulator",
    "simulate_many": "._many",
    "step_many": "._arcs",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
