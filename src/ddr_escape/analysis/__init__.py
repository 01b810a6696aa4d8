"""Layer 4, analysis: studies built on the solution and the simulator.

The paper's Section VII play (:mod:`.section7`), closed-form baselines
(:mod:`.baselines`), parameter sweeps (:mod:`.sweep`), timing
(:mod:`.benchmarking`), tables of results (:mod:`.tables`) and the regret
leaderboard of a policy in the environments (:mod:`.leaderboard`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`,
:mod:`ddr_escape.sim`; tqdm and dask only where deferred (extras ``progress``,
``distributed``).
"""

from .._lazy import public

_PUBLIC = {
    "flee_time": ".baselines",
    "paper_game": ".section7",
    "paper_initial_state": ".section7",
    "paper_play": ".section7",
    "run_benchmarks": ".benchmarking",
    "straight_time": ".baselines",
    "time_saved": ".baselines",
    "write_csv": ".sweep",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
