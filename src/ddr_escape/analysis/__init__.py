"""Layer 4, analysis: studies built on the solution and the simulator.

The paper's Section VII play (:mod:`._section7`), closed-form baselines
(:mod:`._baselines`), parameter sweeps (:mod:`._sweep`), timing
(:mod:`._benchmarking`), tables of results (:mod:`._tables`) and the regret
leaderboard of a policy in the environments (:mod:`._leaderboard`).

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`,
:mod:`ddr_escape.sim`; tqdm and dask only where deferred (extras ``progress``,
``distributed``).
"""

from .._lazy import public

_PUBLIC = {
    "flee_time": "._baselines",
    "paper_game": "._section7",
    "paper_initial_state": "._section7",
    "paper_play": "._section7",
    "run_benchmarks": "._benchmarking",
    "straight_time": "._baselines",
    "time_saved": "._baselines",
    "write_csv": "._sweep",
}
"""The subpackage's public names and the modules that define them (loaded on first use)."""

__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = public(__name__, _PUBLIC)
