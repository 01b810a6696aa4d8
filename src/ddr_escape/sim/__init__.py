"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`.strategies`), the closed-loop
simulator (:mod:`.simulator`) with its exact and sampled-data integrators
(:mod:`.integrators`), its ODE integrator (:mod:`.ode`) and its escape rule
(:mod:`.escape`), and the result of a play with its files (:mod:`.result`).
Many plays at once: :func:`simulate_many` (:mod:`.many`, result
:class:`~.many_result.BatchPlays`) on the batched step of :mod:`.batch` and the
vectorised strategies of :mod:`.many_strategies`.

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""

from .many import BatchPlays, simulate_many

__all__ = ["BatchPlays", "simulate_many"]
