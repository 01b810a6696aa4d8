"""Layer 2, the solution: Isaacs' construction inverted into the value at every state.

The retro-time construction (:mod:`._construction`, eqs. 18-24, Table I), the
rotation region's inverse problem (:mod:`._rotation`), the value and the optimal
play (:mod:`._value`) with its single-state twin (:mod:`._scalar`), the optimal
feedback (:mod:`._feedback`), the singular surfaces (:mod:`._surfaces`), numerical
characteristics for cross-checks (:mod:`._characteristics`) and the exact region
geometry of Section VI (:mod:`._regions`).

May use: :mod:`ddr_escape.model`; numpy; scipy only where deferred.
"""

from .._lazy import public

_PUBLIC = {
    "Barrier": "._surfaces",
    "Characteristic": "._characteristics",
    "OptimalPlay": "._scalar",
    "Region": "._value",
    "Solution": "._value",
    "barrier": "._surfaces",
    "dispersal_segments": "._surfaces",
    "end_of_validity": "._construction",
    "evader_control": "._feedback",
    "integrate_characteristic": "._characteristics",
    "play_at": "._scalar",
    "pursuer_control": "._feedback",
    "realistic_feedback": "._feedback",
    "region": "._value",
    "region_fractions": "._regions",
    "region_polygons": "._regions",
    "retro_state": "._construction",
    "rotation_range": "._rotation",
    "solve": "._value",
    "switch_time": "._construction",
    "transition_surface": "._surfaces",
    "value_and_gradient": "._value",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
