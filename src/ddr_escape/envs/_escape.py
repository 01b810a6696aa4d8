"""The single-agent environment: :class:`EscapeEnv`, a ``gymnasium.Env``.

The agent plays one side of the game (the evader by default) against a chosen
opponent, with the exact optimum reported at every step (see the package
docstring, :mod:`ddr_escape.envs`, for why the regret is exact).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from ..model._parameters import GameParameters
from ..model._validation import check_real_scalar
from ._core import Play, evader_action, pursuer_action, resolve_opponent
from ._render import Rendering
from ._spaces import (
    OBSERVATIONS,
    action_space,
    check_choice,
    observation_space,
    observe,
    start_of,
)

__all__ = ["EscapeEnv", "check_settings", "default_max_time"]

ROLES = ("evader", "pursuer")


def default_max_time(game: GameParameters) -> float:
    """10 r_d / (V_r - V_d), s: ten times the value at the centre of the disk."""
    return 10.0 * game.detection_radius / (game.evader_speed - game.pursuer_speed)


def check_settings(game: object, control_period: object, max_episode_time: object,
                   dispersal: object) -> tuple[GameParameters, float, float, str]:
    """The validated (game, control period s, horizon s, dispersal) of an environment."""
    if game is None:
        game = GameParameters.paper()
    if not isinstance(game, GameParameters):
        raise ValueError(f"game must be a GameParameters (or ddr_escape.Game), got {game!r}")
    period = check_real_scalar("control_period", control_period)
    if not period > 0:
        raise ValueError(f"control_period must be finite and > 0 (s), got {period!r}")
    horizon = default_max_time(game) if max_episode_time is None else check_real_scalar(
        "max_episode_time", max_episode_time)
    if not horizon > 0:
        raise ValueError(f"max_episode_time must be finite and > 0 (s), got {horizon!r}")
    check_choice("dispersal", dispersal, ("upper", "lower"))
    return game, period, horizon, dispersal  # type: ignore[return-value]


class EscapeEnv(Rendering, gym.Env):
    """The escape game as a Gymnasium environment, with the exact optimum as the yardstick.

    Parameters
    ----------
    game : GameParameters, optional
        The game (default: the paper's Section VII game, V_r = 1 m/s,
        V_d = 0.6 m/s, b = 1 m, r_d = 2 m).
    role : {"evader", "pursuer"}
        The agent's side. The evader's action is the wheel speeds
        V_r (a_1, a_2); the pursuer's a velocity V_d (a_x, a_y) in the robot's
        body frame, norm clipped to V_d (see :mod:`ddr_escape.envs._core`).
    opponent : str or callable
        The other side: "optimal" (default): against held wheels the optimal
        pursuer's certified one-period reply (:mod:`ddr_escape.envs._period_reply`),
        against a held pursuer velocity the optimal evader's feedback in continuous time
        (:mod:`ddr_escape.envs._reply`), so that the regret is >= 0 for an evader agent
        and <= 0 for a pursuer agent, for every policy (docs/environments.md);
        "held-optimal": the optimal feedback sampled at each step and held for the
        period, whose regret is *not* bounded (an agent gains from the hold); for an
        evader agent "chase" or "stationary", for a pursuer agent "flee" or "straight";
        or a strategy callable ``(t, state) -> pair`` of :mod:`ddr_escape.sim._strategies`
        (outputs clipped to the admissible sets, held for the period).
    observation : {"reduced", "normalized", "world"}
        The observation form (:mod:`ddr_escape.envs._spaces`, with units).
    control_period : float
        T, s (default 0.05): each action is held for T; the motion in between is exact.
    max_episode_time : float, optional
        Horizon, s: ``truncated`` when the clock reaches it (default 10 r_d / (V_r - V_d)).
    dispersal : {"upper", "lower"}
        The optimal players' choice on the dispersal surface y = 0.
    render_mode : {"rgb_array", "human"}, optional

    Notes
    -----
    Reward: minus the elapsed time (s) for the evader, plus for the pursuer. On
    the escaping step only the time up to the escape counts, so the return is
    exactly minus (plus) the escape time. ``info`` holds ``optimal_time`` (V at
    the start, s), ``value`` (V now, s), ``region`` (name of the region now),
    ``optimal_action`` (the agent's optimal action now, action units), ``time``
    (s) and, when the episode ends, ``escape_time`` (s, NaN if truncated) and
    ``regret`` = escape time - optimal time (s, NaN if truncated): >= 0 against
    the optimal pursuer, <= 0 against the optimal evader, whatever the policy.

    ``reset(options=...)``: ``{"state": s}`` starts at ``s`` (reduced (x, y) or
    realistic 5 numbers, V(s) > 0); ``{"region": "primary" | "rotation"}`` draws
    the start only from that region.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(
        self,
        game: GameParameters | None = None,
        *,
        role: str = "evader",
        opponent: str | Callable = "optimal",
        observation: str = "reduced",
        control_period: float = 0.05,
        max_episode_time: float | None = None,
        dispersal: str = "upper",
        render_mode: str | None = None,
    ) -> None:
        game, period, horizon, dispersal = check_settings(game, control_period,
                                                          max_episode_time, dispersal)
        self.role = check_choice("role", role, ROLES)
        self.observation = check_choice("observation", observation, OBSERVATIONS)
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]))
        other = "pursuer" if self.role == "evader" else "evader"
        self._opponent = resolve_opponent(game, other, opponent, dispersal)
        self.game = game
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / period))}
        self.play = Play(game, period, horizon, dispersal)
        self.action_space = action_space()
        self.observation_space = observation_space(game, self.observation)
        self._trail: list[tuple[float, float]] = []
        self._done = True

    # ------------------------------------------------------------------ the API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.play.start(start_of(self.game, self.np_random, options, self.play.dispersal))
        self._done = False
        self._trail = [self.play.reduced]
        if self.render_mode == "human":
            self.render()
        return self._observe(), self._info(False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._done:
            raise RuntimeError("the episode is over: call reset() before step()")
        play, game = self.play, self.game
        if self.role == "evader":
            u1, u2 = evader_action(game, action)
            if self._opponent is None:
                out = play.reply("evader", (u1, u2))
            else:
                out = play.advance(u1, u2, *self._pursuer_now())
        else:
            vp, psi = pursuer_action(game, action, play.state[4])
            if self._opponent is None:
                out = play.reply("pursuer", (vp, psi))
            else:
                out = play.advance(*self._evader_now(), vp, psi)
        elapsed, terminated, truncated = out
        self._done = terminated or truncated
        if self.render_mode is not None:
            self._trail.append(play.reduced)
            if self.render_mode == "human":
                self.render()
        reward = -elapsed if self.role == "evader" else elapsed
        return self._observe(), reward, terminated, truncated, self._info(self._done)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        return self._frame()

    # ------------------------------------------------------------------ helpers
    def _pursuer_now(self) -> tuple[float, float]:
        vp, psi = _pair(self._opponent(self.play.time, np.array(self.play.state)), "pursuer")
        return min(max(vp, 0.0), self.game.pursuer_speed), psi % (2 * math.pi)

    def _evader_now(self) -> tuple[float, float]:
        u1, u2 = _pair(self._opponent(self.play.time, np.array(self.play.state)), "evader")
        vr = self.game.evader_speed
        return min(max(u1, -vr), vr), min(max(u2, -vr), vr)

    def _observe(self) -> np.ndarray:
        x, y = self.play.reduced
        return observe(self.game, self.observation, self.play.state, x, y)

    def _info(self, done: bool) -> dict[str, Any]:
        return self.play.info(self.role, done)

def _pair(out: object, role: str) -> tuple[float, float]:
    try:
        a, b = out  # type: ignore[misc]
        a, b = float(a), float(b)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"the {role} opponent must return two real numbers, got {out!r}") from exc
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"the {role} opponent returned a non-finite control {out!r}")
    return a, b
