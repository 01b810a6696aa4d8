"""The two-player environment: :func:`parallel_env`, a PettingZoo ``ParallelEnv``.

Agents "evader" and "pursuer" act at the same sampling instants (:func:`env` gives the
AEC form, PettingZoo's ``parallel_to_aec`` of it); the stepping,
observations and ``info`` are those of :class:`~ddr_escape.envs.EscapeEnv` (each
agent's ``optimal_action`` in its own action units). The rewards are zero-sum:
minus the elapsed time (s) for the evader, plus for the pursuer, only the time up
to the escape on the escaping step. Both players are learners here and both hold their
actions for the period, so neither bound of the regret holds (each can gain from the
other's hold); for the bound, play one side against the optimal opponent of
:class:`~ddr_escape.envs.EscapeEnv`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from ..model._parameters import GameParameters
from ._core import Play, evader_action, pursuer_action
from ._escape import check_settings
from ._render import Rendering
from ._spaces import (
    OBSERVATIONS,
    action_space,
    check_choice,
    observation_space,
    observe,
    start_of,
)

__all__ = ["EscapeParallelEnv", "env", "parallel_env"]

AGENTS = ("evader", "pursuer")


class EscapeParallelEnv(Rendering, ParallelEnv):
    """Both players of the escape game as PettingZoo agents (module docstring).

    Parameters
    ----------
    game, observation, control_period, max_episode_time, dispersal, render_mode
        As :class:`~ddr_escape.envs.EscapeEnv`.
    """

    metadata = {"name": "ddr_escape_v0", "render_modes": ["rgb_array", "human"],
                "render_fps": 20, "is_parallelizable": True}

    def __init__(self, game: GameParameters | None = None, *, observation: str = "reduced",
                 control_period: float = 0.05, max_episode_time: float | None = None,
                 dispersal: str = "upper", render_mode: str | None = None) -> None:
        game, period, horizon, dispersal = check_settings(game, control_period,
                                                          max_episode_time, dispersal)
        self.observation = check_choice("observation", observation, OBSERVATIONS)
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        self.game = game
        self.render_mode = render_mode
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.play = Play(game, period, horizon, dispersal)
        self._obs_space = observation_space(game, self.observation)
        self._act_space = action_space()
        self._rng, _ = seeding.np_random()
        self._trail: list[tuple[float, float]] = []

    def observation_space(self, agent: str):
        return self._obs_space

    def action_space(self, agent: str):
        return self._act_space

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng, _ = seeding.np_random(seed)
            self._act_space.seed(seed)
        self.play.start(start_of(self.game, self._rng, options, self.play.dispersal))
        self.agents = list(AGENTS)
        self._trail = [self.play.reduced]
        return self._observations(), self._infos(False)

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        if not isinstance(actions, dict):
            raise ValueError(f"actions must be a dict {{agent: action}} for the agents "
                             f"{list(AGENTS)}, got {type(actions).__name__}")
        missing = [a for a in AGENTS if a not in actions]
        if missing:
            raise ValueError(f"actions must hold an action for each agent, missing {missing}")
        unknown = [a for a in actions if a not in AGENTS]
        if unknown:
            raise ValueError(f"actions has unknown agents {unknown}; the agents are "
                             f"{list(AGENTS)}")
        play = self.play
        u1, u2 = evader_action(self.game, actions["evader"])
        vp, psi = pursuer_action(self.game, actions["pursuer"], play.state[4])
        elapsed, terminated, truncated = play.advance(u1, u2, vp, psi)
        done = terminated or truncated
        if self.render_mode is not None:
            self._trail.append(play.reduced)
            if self.render_mode == "human":
                self.render()
        obs, infos = self._observations(), self._infos(done)
        rewards = {"evader": -elapsed, "pursuer": elapsed}
        terms = dict.fromkeys(AGENTS, terminated)
        truncs = dict.fromkeys(AGENTS, truncated)
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def render(self):
        if self.render_mode is None:
            return None
        return self._frame()

    def _observations(self) -> dict[str, np.ndarray]:
        x, y = self.play.reduced
        obs = observe(self.game, self.observation, self.play.state, x, y)
        return {"evader": obs, "pursuer": obs.copy()}

    def _infos(self, done: bool) -> dict[str, dict[str, Any]]:
        return {agent: self.play.info(agent, done) for agent in AGENTS}

def parallel_env(**kwargs: Any) -> EscapeParallelEnv:
    """A new :class:`EscapeParallelEnv`; keyword arguments as its constructor."""
    return EscapeParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The same game as a PettingZoo AEC environment (agents act in turn: the evader, then
    the pursuer; the play advances once both have acted), by PettingZoo's own
    ``parallel_to_aec``; keyword arguments as :class:`EscapeParallelEnv`."""
    return parallel_to_aec(parallel_env(**kwargs))
