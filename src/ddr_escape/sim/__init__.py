"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`.strategies`), the closed-loop
simulator (:mod:`.simulator`) with its exact, sampled-data and ODE integrators
(:mod:`.integrators`), and the result of a play with its files (:mod:`.result`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""
