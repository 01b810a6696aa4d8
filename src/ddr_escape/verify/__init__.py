"""Layer 5, verification: independent numerical methods that check the exact solution.

The HJI grid solver (:mod:`.hji`, extra ``hji``: jax and hj_reachability,
imported only when it runs).

May use: every layer below the pictures (model, solution, sim, analysis).
"""
