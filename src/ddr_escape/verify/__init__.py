"""Layer 5, verification: independent numerical methods that check the exact solution.

The HJI grid solver (:mod:`._hji`, extra ``hji``: jax and hj_reachability,
imported only when it runs).

May use: every layer below the pictures (model, solution, sim, analysis).
"""

from .._lazy import public

_PUBLIC = {
    "hji_time_to_escape": "._hji",
    "time_to_escape_upper_bound": "._hji",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
