"""Layer 5, multi: beyond the paper, several detection regions that cooperate.

The paper's future work: N >= 1 circular regions (radius r_i, speed V_i < V_r)
keep one differential-drive robot under surveillance while it is inside at
least one of them; it escapes when it is outside all of them at once.

* :mod:`.game`: :class:`MultiGame`, the validated parameters, and its bounds;
* :mod:`.bounds`: the certified lower and upper bounds on the value, vectorised;
* :mod:`.turn`, :mod:`.roots` and :mod:`.pruning`: the exact optimisation of the
  upper bound's turn (every candidate root bracketed by certified subdivision);
* :mod:`.strategies`: the evaders and the regions' (independent, cooperative) strategies;
* :mod:`.simulator`: closed-loop plays on the play engine's rules (exact arcs, clipping);
* :mod:`.union`: the exit from the union of the disks in a held segment, from each disk's
  exit by the engine's rule (regions may take the robot back);
* :mod:`.hji`: the numerical N = 2 solution (4-D HJI, extra ``hji``), stored as npz;
* :mod:`.numerical`, :mod:`.semi_lagrangian` and :mod:`.grid_data`: the numerical value
  (N = 1, 2), a monotone semi-Lagrangian scheme inside the certified bounds (numpy/scipy);
* :mod:`.cooperation`: cooperative region strategies read off the numerical value;
* :mod:`.study` and :mod:`.figures`: seeded tables and figures (matplotlib).

Proofs, tables and figures: docs/multi.md.

May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`, :mod:`ddr_escape.sim`,
:mod:`ddr_escape.analysis`, :mod:`ddr_escape.viz`, :mod:`ddr_escape.verify`
(never the :class:`ddr_escape.Game` facade); jax and hj_reachability only where
deferred (extra ``hji``).
"""

from .bounds import OpenLoopPlan, lower_bound, open_loop_plan, plan_times
from .game import MultiGame
from .simulator import MultiPlay, play
from .strategies import EVADERS, PURSUERS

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
