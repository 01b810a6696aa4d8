"""Layer 2, the solution: Isaacs' construction inverted into the value at every state.

The retro-time construction (:mod:`.construction`, eqs. 18-24, Table I), the
rotation region's inverse problem (:mod:`.rotation`), the value and the optimal
play (:mod:`.value`) with its single-state twin (:mod:`.scalar`), the optimal
feedback (:mod:`.feedback`), the singular surfaces (:mod:`.surfaces`), numerical
characteristics for cross-checks (:mod:`.characteristics`) and the exact region
geometry of Section VI (:mod:`.regions`).

May use: :mod:`ddr_escape.model`; numpy; scipy only where deferred.
"""
