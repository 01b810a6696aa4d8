"""Layer 4, analysis: studies built on the solution and the simulator.

The paper's Section VII play (:mod:`.section7`), closed-form baselines
(:mod:`.baselines`), parameter sweeps (:mod:`.sweep`), timing
(:mod:`.benchmarking`), tables of results (:mod:`.tables`) and the regret
leaderboard of a policy in the environments (:mod:`.leaderboard`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`,
:mod:`ddr_escape.sim`; tqdm and dask only where deferred (extras ``progress``,
``distributed``).
"""
