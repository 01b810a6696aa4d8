"""Layer 2, the solution: Isaacs' construction inverted into the value at every state.

The retro-time construction (:mod:`.construction`, eqs. 18-24, Table I), the
rotation region's inverse problem (:mod:`.rotation`), the value and the optimal
play (:mod:`.value`) with its single-state twin (:mod:`.scalar`), the optimal
feedback (:mod:`.feedback`), the singular surfaces (:mod:`.surfaces`), numerical
characteristics for cross-checks (:mod:`.characteristics`) and the exact region
geometry of Section VI (:mod:`.regions`).

May use: :mod:`ddr_escape.model`; numpy; scipy only where deferred.
"""

from .._lazy import public

_PUBLIC = {
    "Barrier": ".surfaces",
    "Characteristic": ".characteristics",
    "OptimalPlay": ".scalar",
    "Region": ".value",
    "Solution": ".value",
    "barrier": ".surfaces",
    "dispersal_segments": ".surfaces",
    "end_of_validity": ".construction",
    "evader_control": ".feedback",
    "integrate_characteristic": ".characteristics",
    "play_at": ".scalar",
    "pursuer_control": ".feedback",
    "realistic_feedback": ".feedback",
    "region": ".value",
    "region_fractions": ".regions",
    "region_polygons": ".regions",
    "retro_state": ".construction",
    "rotation_range": ".rotation",
    "solve": ".value",
    "switch_time": ".construction",
    "transition_surface": ".surfaces",
    "value_and_gradient": ".value",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
