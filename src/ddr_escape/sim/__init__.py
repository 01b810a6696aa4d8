"""Layer 3, simulation: plays of the game in realistic space with any strategies.

What a strategy is and the built-in ones (:mod:`.strategies`), the closed-loop
simulator (:mod:`.simulator`) with its exact and sampled-data integrators
(:mod:`.integrators`), its ODE integrator (:mod:`.ode`) and its escape rule
(:mod:`.escape`), and the result of a play with its files (:mod:`.result`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`; numpy; scipy only
where deferred.
"""
