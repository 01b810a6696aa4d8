"""simulate_many and the RL vector environment share their batched step: the same plays.

An :class:`~ddr_escape.envs.EscapeVectorEnv` whose agent takes the optimal action
against the sampled optimal opponent ("held-optimal") plays optimal against optimal under
zero-order hold, so its episodes must end at the escape times of ``simulate_many`` in the
sampled mode from the same starts (and of a chasing or stationary opponent likewise). The
environment's default optimal opponent replies in continuous time inside each period
(issue 22): its episodes are tested in tests/envs.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import simulate_many  # noqa: E402
from ddr_escape.envs import EscapeVectorEnv  # noqa: E402

from parameter_sets import GAMES  # noqa: E402

N = 16


@pytest.mark.parametrize("name, opponent, period", [
    ("paper", "held-optimal", 0.05), ("small_l", "held-optimal", 0.02), ("paper", "chase", 0.05),
    ("stationary", "stationary", 0.1),
])
def test_optimal_episodes_of_the_vector_env_are_simulate_many_plays(name, opponent, period):
    game = GAMES[name]
    env = EscapeVectorEnv(N, game, opponent=opponent, control_period=period)
    _, info = env.reset(seed=5)
    starts = env.states.copy()
    ended = np.full(N, np.nan)
    for _ in range(int(env.max_time / period) + 2):
        _, _, term, trunc, info = env.step(info["optimal_action"])
        first = (term | trunc) & np.isnan(ended)
        if first.any():  # info has "escape_time" when an episode ended at this step
            ended[first & term] = info["escape_time"][first & term]
            ended[first & trunc] = np.inf
        if not np.isnan(ended).any():
            break
    assert np.isfinite(ended).all()  # every episode ended in an escape
    pursuer = "optimal" if opponent == "held-optimal" else opponent
    plays = simulate_many(game, starts, "optimal", pursuer, env.max_time, period)
    assert plays.escaped.all()
    np.testing.assert_allclose(ended, plays.escape_time, rtol=1e-9, atol=1e-12)
