"""Layer 5, reinforcement-learning environments with the exact optimum as the yardstick.

Every pursuit-evasion benchmark for reinforcement learning lacks the optimal
return; this game has it at every state. The environments report, for each
episode, the **regret**: the escape time minus the optimal time V(s_0), and the
optimal action at every step.

* :class:`EscapeEnv` (:mod:`.escape`), a ``gymnasium.Env``, registered as
  ``"ddr_escape/Escape-v0"`` when this package is imported;
* :func:`parallel_env` (:mod:`.parallel`), a PettingZoo ``ParallelEnv`` with
  agents "evader" and "pursuer";
* :class:`EscapeVectorEnv` (:mod:`.vector`), a ``gymnasium.vector.VectorEnv``
  stepping N plays at once in numpy (:mod:`ddr_escape.sim.arcs`).

The engine (:mod:`.core`), observation forms and starts (:mod:`.spaces`) and
frames (:mod:`.render`) are shared.

**Why the regret is exact.** Inside a step the controls are constant, so the
motion is the closed-form arc of :func:`ddr_escape.model.dynamics.propagate`, not
an integration; the escape is located inside the step to a few ulps
(:mod:`ddr_escape.sim.arcs`), and the escaping step is rewarded only for the time
before the escape. The return is then minus the true escape time of the
sampled-data play to rounding, and V(s_0) is exact to rounding
(:mod:`ddr_escape.solution.value`). What remains in the regret is the policy's
own loss (and, for a policy that plays the optimal action, the loss of holding
it for the control period, which vanishes with the period).

Needs the extra ``rl`` (gymnasium, pettingzoo); ``import ddr_escape`` does not
import this package. May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`,
:mod:`ddr_escape.sim`, :mod:`ddr_escape.analysis`, :mod:`ddr_escape.viz`;
gymnasium, pettingzoo, numpy, matplotlib.
"""

from __future__ import annotations

import gymnasium

from .escape import EscapeEnv
from .parallel import EscapeParallelEnv, parallel_env
from .vector import EscapeVectorEnv

__all__ = ["ENV_ID", "EscapeEnv", "EscapeParallelEnv", "EscapeVectorEnv", "parallel_env"]

ENV_ID = "ddr_escape/Escape-v0"
"""The Gymnasium id of :class:`EscapeEnv`."""

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ddr_escape.envs.escape:EscapeEnv")
