"""Layer 5, reinforcement-learning environments with the exact optimum as the yardstick.

Every pursuit-evasion benchmark for reinforcement learning lacks the optimal
return; this game has it at every state. The environments report, for each
episode, the **regret**: the escape time minus the optimal time V(s_0), and the
optimal action at every step.

* :class:`EscapeEnv` (:mod:`._escape`), a ``gymnasium.Env``, registered as
  ``"ddr_escape/Escape-v0"`` when this package is imported;
* :func:`parallel_env` (:mod:`._parallel`), a PettingZoo ``ParallelEnv`` with
  agents "evader" and "pursuer", and :func:`env`, its AEC form;
* :class:`EscapeVectorEnv` (:mod:`._vector`), a ``gymnasium.vector.VectorEnv``
  stepping N plays at once in numpy (:mod:`ddr_escape.sim._arcs`), which
  ``gymnasium.make_vec("ddr_escape/Escape-v0", num_envs=N)`` returns;
* :class:`ValueShaping` (:mod:`._shaping`), a wrapper that shapes the reward with the
  exact value (potential-based: a dense reward, the same optimal policies and the
  same measured regret).

The engine (:mod:`._core`), observation forms and starts (:mod:`._spaces`) and
frames (:mod:`._render`) are shared.

**Why the regret is exact and never negative.** The agent holds its action for the
control period; the built-in optimal opponent replies to it without a hold of its own
(:mod:`._period_reply`: the certified one-period best reply to held wheels;
:mod:`._reply`: the optimal feedback in continuous time), so the saddle point holds for
every policy: escape time >= V(s_0) for any evader agent against the optimal
pursuer, <= V(s_0) for the optimal evader against any pursuer agent
(docs/environments.md has the proof). The escape is located inside the step and
the escaping step is rewarded only for the time before it; V(s_0) is exact to
rounding (:mod:`ddr_escape.solution._value`). What remains in the regret is the
policy's own loss (for a policy that plays the optimal action, the loss of holding
it, which vanishes with the period). The opponent "held-optimal" (sampled and
held, as in 0.2) gives no such bound.

Needs the extra ``rl`` (gymnasium, pettingzoo); ``import ddr_escape`` does not
import this package. May use: :mod:`ddr_escape.model`, :mod:`ddr_escape.solution`,
:mod:`ddr_escape.sim`, :mod:`ddr_escape.analysis`, :mod:`ddr_escape.viz`;
gymnasium, pettingzoo, numpy, matplotlib.
"""

from __future__ import annotations

import gymnasium

from ._escape import EscapeEnv
from ._parallel import EscapeParallelEnv, env, parallel_env
from ._shaping import ValueShaping
from ._vector import EscapeVectorEnv

__all__ = ["ENV_ID", "EscapeEnv", "EscapeParallelEnv", "EscapeVectorEnv", "ValueShaping", "env",
           "parallel_env"]

ENV_ID = "ddr_escape/Escape-v0"
"""The Gymnasium id of :class:`EscapeEnv`."""

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ddr_escape.envs:EscapeEnv",
                       vector_entry_point="ddr_escape.envs:EscapeVectorEnv")
