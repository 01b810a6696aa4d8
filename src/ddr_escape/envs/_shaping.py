"""Potential-based reward shaping with the exact value: a dense reward, the same regret.

:class:`ValueShaping` wraps an :class:`~ddr_escape.envs.EscapeEnv` (or any
environment whose ``info`` carries ``value``, V at the current state in s) and
replaces its reward r (minus the elapsed time for the evader, plus for the pursuer) by

    r' = c (r + γ Φ(s') - Φ(s)),   Φ(s) = σ V(s),   Φ = 0 once the episode is terminated,

with σ = -1 for the evader and +1 for the pursuer (the sign of r), γ ``gamma`` and
c ``scale`` > 0. This is the shaping of Ng, Harada and Russell (1999, "Policy
invariance under reward transformations"): for every γ in (0, 1] the optimal policies
of the shaped and of the original discounted problem are the same, and with γ = 1 the
shaped return of an episode that escapes is exactly

    c (σ · (escape time) - σ V(s_0)) = σ c · regret   (-c · regret for the evader),

since the return of the rewards r is σ · (escape time) and the potentials telescope
to Φ(end) - Φ(s_0) = -σ V(s_0). A step of the optimal play scores 0 (up to the loss of
holding the action for the period), a worse step scores less: the reward is dense,
where the original one is -T at every step until an escape that exploration rarely
finds. Only the reward changes: observations, termination, truncation and ``info``
(``regret``, ``escape_time``, ``optimal_time``) are the wrapped environment's, so
the exact regret that a leaderboard reads is untouched.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym

from ..model._validation import check_real_scalar

__all__ = ["ValueShaping"]


class ValueShaping(gym.Wrapper):
    """The reward shaped by the exact value (module docstring): r' = c (r + γ Φ(s') - Φ(s)).

    Parameters
    ----------
    env : gymnasium.Env
        An :class:`~ddr_escape.envs.EscapeEnv` (or a wrapper of one): its
        ``info["value"]`` (s) is read at reset and after every step, and its
        ``role`` ("evader" or "pursuer") sets the sign of Φ.
    gamma : float
        γ in (0, 1], the learner's discount (1: the shaped return is ∓ c · regret).
    scale : float
        c > 0, a constant factor, 1/s (e.g. 1 / control_period: one unit per period).
    """

    def __init__(self, env: gym.Env, *, gamma: float = 1.0, scale: float = 1.0) -> None:
        super().__init__(env)
        gamma = check_real_scalar("gamma", gamma)
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma!r}")
        scale = check_real_scalar("scale", scale)
        if not scale > 0.0:
            raise ValueError(f"scale must be finite and > 0, got {scale!r}")
        role = getattr(env.unwrapped, "role", None)
        if role not in ("evader", "pursuer"):
            raise ValueError(f"env must be an EscapeEnv (role 'evader' or 'pursuer'), got {env!r}")
        self.gamma, self.scale = gamma, scale
        self._sign = -1.0 if role == "evader" else 1.0
        self._potential = math.nan

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._potential = self._sign * float(info["value"])
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        after = 0.0 if terminated else self._sign * float(info["value"])
        shaped = self.scale * (float(reward) + self.gamma * after - self._potential)
        self._potential = after
        return obs, shaped, terminated, truncated, info
