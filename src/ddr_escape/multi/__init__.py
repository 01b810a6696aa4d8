"""Layer 5, multi: beyond the paper, several detection regions that cooperate.

The paper's future work: N >= 1 circular regions (radius r_i, speed V_i < V_r)
keep one differential-drive robot under surveillance while it is inside at
least one of them; it escapes when it is outside all of them at once.

* :mod:`._game`: :class:`MultiGame`, the validated parameters, and its bounds;
* :mod:`._bounds`: the certified lower and upper bounds on the value, vectorised;
* :mod:`._turn`, :mod:`._roots` and :mod:`._pruning`: the exact optimisation of the
  upper bound's turn (every candidate root bracketed by certified subdivision);
* :mod:`._strategies`: the evaders and the regions' (independent, cooperative) strategies;
* :mod:`._simulator`: closed-loop plays on the play engine's rules (exact arcs, clipping);
* :mod:`._union`: the exit from the union of the disks in a held segment, from each disk's
  exit by the engine's rule (regions may take the robot back);
* :mod:`._hji`: the numerical N = 2 solution (4-D HJI, extra ``hji``), stored as npz;
* :mod:`._numerical`, :mod:`._semi_lagrangian` and :mod:`._grid_data`: the numerical value
  (N = 1, 2), a monotone semi-Lagrangian scheme inside the certified bounds (numpy/scipy);
* :mod:`._cooperation`: cooperative region strategies read off the numerical value;
* :mod:`._study` and :mod:`._figures`: seeded tables and figures (matplotlib).

Proofs, tables and figures: docs/multi.md.

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`, :mod:`ddr_escape.sim`,
:mod:`ddr_escape.analysis`, :mod:`ddr_escape.viz`, :mod:`ddr_escape.verify`
(never the :class:`ddr_escape.Game` facade); jax and hj_reachability only where
deferred (extra ``hji``).
"""

from ._bounds import OpenLoopPlan, lower_bound, open_loop_plan, plan_times
from ._game import MultiGame
from ._simulator import MultiPlay, play
from ._strategies import EVADERS, PURSUERS

__all__ = [
    "EVADERS",
    "PURSUERS",
    "MultiGame",
    "MultiPlay",
    "OpenLoopPlan",
    "lower_bound",
    "open_loop_plan",
    "play",
    "plan_times",
]
