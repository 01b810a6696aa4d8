"""The native vector environment: :class:`EscapeVectorEnv` steps N plays at once in numpy.

Each sub-environment is an :class:`~ddr_escape.envs.EscapeEnv` (same settings,
spaces, rewards and ``info`` keys, as arrays of shape (N,)); the N plays are held
as one (N, 5) array of realistic states and stepped together by
:func:`ddr_escape.sim.step_many` (exact arcs, the escape located inside the
step); the optimal play at the N new states comes from one vectorised
:func:`ddr_escape.solution.solve`. Sub-environment i is seeded with
``seed + i`` and draws its starts exactly as an ``EscapeEnv`` reset with that
seed, so the trajectories are those of N separate environments (tested).

Autoreset is Gymnasium's default "next step" mode: the step after a
sub-environment ends resets it (reward 0, its action ignored). Opponents are the
built-in names only: "optimal" (the regret is never negative: for an evader agent the
optimal pursuer's certified one-period reply of :mod:`ddr_escape.envs._period_reply`, the
whole step one compiled call, :func:`ddr_escape.envs._fused.step_rows`, whose reply also gives
the optimal play at the new states, so that the step needs no separate solve; for a pursuer
agent the optimal evader's continuous-time reply of
:func:`ddr_escape.envs._reply.reply_many`), "held-optimal" (sampled and held, the regret not
bounded: docs/benchmarks.md),
and the other built-in strategies of the opponent's role (held for the period).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..model._constants import TWO_PI
from ..model._frames import reduced_rows
from ..model._parameters import GameParameters
from ..model._policy import EPS, MAX_ENVS
from ..sim._arcs import step_many
from ..sim._strategies import as_strategy, builtin_names
from ..solution._feedback import solution_controls
from ..solution._guess import guess_table
from ..solution._value import solve
from . import _fused as fused
from . import _period_reply as period_reply
from ._core import HELD_OPTIMAL, REGIONS, check_actions, world_of_reduced
from ._escape import ROLES, check_settings
from ._reply import reply_many
from ._spaces import (
    OBSERVATIONS,
    START_REGIONS,
    action_space,
    check_choice,
    draw_start,
    observation_space,
    raw_start,
)

__all__ = ["EscapeVectorEnv"]

_OPPONENTS = {"evader": (*builtin_names("pursuer"), HELD_OPTIMAL),
              "pursuer": (*builtin_names("evader"), HELD_OPTIMAL)}
"""The opponents of each role: every built-in strategy of the other role, and the held
optimal feedback."""
_NAMES = np.array(REGIONS)
_NAME_ROWS = _NAMES.view(np.uint32).reshape(len(REGIONS), -1)  # each name's code points
_CODE = np.array([0, 1, 2, 3, 4, 0], dtype=np.int8)  # Region codes; INVALID (-1) -> escaped


class EscapeVectorEnv(VectorEnv):
    """N escape games stepped together (module docstring).

    Parameters
    ----------
    num_envs : int
        N, >= 1.
    game, role, observation, control_period, max_episode_time, dispersal
        As :class:`~ddr_escape.envs.EscapeEnv`.
    opponent : str
        A built-in opponent name (module docstring).
    region : {"any", "primary", "rotation"}
        Where the starts are drawn (as ``options={"region": ...}`` of ``EscapeEnv``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        game: GameParameters | None = None,
        *,
        role: str = "evader",
        opponent: str = "optimal",
        observation: str = "reduced",
        control_period: float = 0.05,
        max_episode_time: float | None = None,
        dispersal: str = "upper",
        region: str = "any",
    ) -> None:
        if (isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer)
                or not 1 <= num_envs <= MAX_ENVS):
            raise ValueError(f"num_envs must be an integer in [1, {MAX_ENVS}] "
                             f"(ddr_escape.model._policy.MAX_ENVS), got {num_envs!r}")
        game, period, horizon, dispersal = check_settings(game, control_period,
                                                          max_episode_time, dispersal)
        self.role = check_choice("role", role, ROLES)
        self.opponent = check_choice("opponent", opponent, _OPPONENTS[self.role])
        other = "pursuer" if self.role == "evader" else "evader"
        self._opponent = as_strategy(
            game, "optimal" if self.opponent == HELD_OPTIMAL else self.opponent, other, dispersal)
        self.observation = check_choice("observation", observation, OBSERVATIONS)
        self.region = check_choice("region", region, START_REGIONS)
        self.game, self.period, self.max_time, self.dispersal = game, period, horizon, dispersal
        self.num_envs = int(num_envs)
        self.single_action_space = action_space()
        self.single_observation_space = observation_space(game, self.observation)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        n = self.num_envs
        self.states = np.zeros((n, 5))
        self.times = np.zeros(n)
        self.optimal_time = np.full(n, np.nan)
        self._done = np.zeros(n, dtype=bool)
        self._restarts = False  # whether a play ended at the last step (fused step)
        self._rngs: list[np.random.Generator] = []
        self._new = np.zeros(0, dtype=int)
        # the evader agent against the optimal pursuer: the fused one-period reply
        # (period_reply), which also returns the optimal play at the new states
        self._fused = self.role == "evader" and self.opponent == "optimal"
        self._held = np.zeros((2, n))
        self._every = np.ones(n, dtype=bool)
        self._every.flags.writeable = False
        self._none = np.zeros(n, dtype=bool)  # no play ended (never written)
        self._none.flags.writeable = False
        if self._fused:
            form = {"reduced": fused.REDUCED, "normalized": fused.NORMALIZED}.get(
                self.observation, fused.WORLD)
            self._params = fused.parameters(game, period, horizon, dispersal, form)
            self._table = guess_table(game)

    # ------------------------------------------------------------------ the API
    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        """Reset every sub-environment; ``seed`` an int (sub-env i gets seed + i) or a list.

        ``options`` is not used: where the starts are drawn is the ``region`` argument of
        the constructor.
        """
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or {self.num_envs} seeds, got {seed!r}")
        if seed is not None or not self._rngs:
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self._start(np.arange(self.num_envs))
        self._solve()
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._restarts = False
        return self._observe(), self._info()

    def step(self, actions):
        if self._fused:
            return self._step_fused(actions)
        a = np.clip(check_actions(actions, (self.num_envs, 2), "actions"), -1.0, 1.0)
        g = self.game
        s = self.states
        controls = np.empty((self.num_envs, 4))
        if self.role == "evader":
            controls[:, :2] = g.evader_speed * a
            controls[:, 2:] = self._pursuer_now()
        else:
            norm = np.hypot(a[:, 0], a[:, 1])
            controls[:, 2] = g.pursuer_speed * np.minimum(norm, 1.0)
            controls[:, 3] = np.where(norm > 0, np.mod(s[:, 4] - np.arctan2(a[:, 0], a[:, 1]),
                                                       TWO_PI), 0.0)
            controls[:, :2] = self._evader_now()
        duration = np.minimum(self.period, self.max_time - self.times)
        live = ~self._done
        if self.opponent == "optimal":  # the continuous-time reply to the held actions
            rows = np.nonzero(live)[0]
            new, elapsed, escaped = s.copy(), np.zeros(self.num_envs), np.zeros(
                self.num_envs, dtype=bool)
            held = controls[rows, :2] if self.role == "evader" else controls[rows, 2:]
            new[rows], elapsed[rows], escaped[rows] = reply_many(
                g, s[rows], held, self.role, duration[rows], self.dispersal)
        else:
            new, elapsed, escaped = step_many(g, s, controls, duration)
        self.states = np.where(live[:, None], new, s)
        elapsed = np.where(live, elapsed, 0.0)
        self.times = self.times + elapsed
        terminated = live & escaped
        truncated = live & ~escaped & (self.times >= self.max_time * (1.0 - 4 * EPS))
        restart = np.nonzero(self._done)[0]
        if restart.size:
            self._start(restart)
        self._solve()
        # the game is over at an escape, whatever the rounding of the state on the circle
        self._value = np.where(terminated, 0.0, self._value)
        self._region = np.where(terminated, 0, self._region)
        ended = terminated | truncated
        info = self._info(ended, terminated)
        self._done = ended
        reward = -elapsed if self.role == "evader" else elapsed
        return self._observe(), reward, terminated, truncated, info

    def _step_fused(self, actions) -> tuple:
        """:meth:`step` of an evader agent against the optimal pursuer: one compiled pass
        (:func:`ddr_escape.envs._fused.step_rows`) into fresh arrays, then the rare rows
        that the continuous reply plays and the restarts."""
        if not (type(actions) is np.ndarray and actions.dtype.kind == "f"
                and actions.shape == (self.num_envs, 2)):
            actions = check_actions(actions, (self.num_envs, 2), "actions")
        actions = np.ascontiguousarray(actions, dtype=float)  # float32 samples: one copy
        out = fused.Outputs(self.num_envs)
        bad, fallbacks, ended_count = fused.step(
            actions, self.states, self.times, self._done, self._held, self._value,
            self.optimal_time, self._params, self._table, out)
        if bad:  # a non-finite action: the check's ValueError, nothing changed
            check_actions(actions, (self.num_envs, 2), "actions")
        if fallbacks:
            fused.finish_fallback(self.game, self.dispersal, actions, self.states, self.times,
                                  self._params, out)
        restart = np.flatnonzero(self._done) if self._restarts else None
        self.states, self.times = out.states, out.times
        self._xy, self._value, self._region = out.xy, out.value, out.region
        self._action, self._held = out.action, out.held
        if restart is not None:
            self._start(restart)
            self._solve_rows(restart)
            if self.observation != "world":
                scale = 1.0 if self.observation == "reduced" else self.game.detection_radius
                out.obs[restart] = self._xy[restart] / scale
        ended = None
        if ended_count or fallbacks:
            ended = out.terminated | out.truncated
        self._restarts = ended is not None and bool(ended.any())
        self._done = ended if self._restarts else self._none
        obs = self._observe() if self.observation == "world" else out.obs
        return obs, out.reward, out.terminated, out.truncated, self._info(ended, out.terminated)

    # ------------------------------------------------------------------ helpers
    def _start(self, rows: np.ndarray) -> None:
        """New starts for ``rows`` (then :meth:`_solve`, which sets their optimal time)."""
        g = self.game
        for i in rows:
            if self.region == "any":
                # the draw of _spaces.draw_start, whose check (V > 0) is done after the solve
                x, y, th = raw_start(g, self._rngs[i])
                self.states[i] = world_of_reduced(x, y, th)
            else:
                self.states[i] = draw_start(g, self._rngs[i], self.region, self.dispersal)
        self.times[rows] = 0.0
        self._new = rows

    def _solve(self, only: np.ndarray | None = None) -> None:
        """The optimal play at every state (or at the rows ``only``, the fused step's restarts)."""
        if only is not None:
            return self._solve_rows(only)
        x, y = self._reduced(self.states)
        sol = solve(self.game, x, y, dispersal=self.dispersal)
        rows = self._new
        if rows.size:
            bad = rows[~(sol.value[rows] > 0)]
            if bad.size:  # as draw_start: draw again from the same generator
                for i in bad:
                    self.states[i] = draw_start(self.game, self._rngs[i], self.region,
                                                self.dispersal)
                x, y = self._reduced(self.states)
                sol = solve(self.game, x, y, dispersal=self.dispersal)
            self.optimal_time[rows] = sol.value[rows]
            self._new = rows[:0]
        self._xy = np.column_stack([x, y])
        self._value = sol.value
        self._region = _CODE[sol.region]
        self._opt = solution_controls(self.game, sol, x, y)
        self._action = self._optimal_action()
        if self._fused:
            self._held = period_reply.held_directions(self.states, self._opt[3])

    def _solve_rows(self, rows: np.ndarray) -> None:
        """:meth:`_solve` of the new starts ``rows`` only (the others come from the reply)."""
        g = self.game
        for _ in range(1000):  # as draw_start: draw again (V <= 0) from the same generator
            play = period_reply.play_at(g, self.states[rows], self.dispersal)
            bad = rows[~(play[2] > 0)]
            if bad.size == 0:
                break
            for i in bad:
                self.states[i] = draw_start(g, self._rngs[i], self.region, self.dispersal)
        self.optimal_time[rows] = play[2]
        self._new = rows[:0]
        self._xy[rows] = play[:2].T
        self._value[rows] = play[2]
        self._region[rows] = _CODE[play[3].astype(np.intp)]
        self._action[rows] = play[4:6].T / g.evader_speed
        self._held[:, rows] = play[6:]

    @staticmethod
    def _reduced(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return reduced_rows(states)

    def _pursuer_now(self) -> np.ndarray:
        s = self.states
        if self.opponent == "optimal":  # replaced by the reply (reply_many)
            return np.zeros((self.num_envs, 2))
        if self.opponent == HELD_OPTIMAL:  # from the solve every step does anyway
            return np.column_stack([self._opt[2], np.mod(s[:, 4] - self._opt[3], TWO_PI)])
        return self._opponent.many(0.0, s)

    def _evader_now(self) -> np.ndarray:
        if self.opponent == "optimal":  # replaced by the reply (reply_many)
            return np.zeros((self.num_envs, 2))
        if self.opponent == HELD_OPTIMAL:
            return np.column_stack(self._opt[:2])
        return self._opponent.many(0.0, self.states)

    def _observe(self) -> np.ndarray:
        if self.observation == "reduced":
            return self._xy.copy()
        if self.observation == "normalized":
            return self._xy / self.game.detection_radius
        out = self.states.copy()
        out[:, 4] -= TWO_PI * np.round(out[:, 4] / TWO_PI)  # as _spaces.observe
        return out

    def _optimal_action(self) -> np.ndarray:
        """The agent's optimal action at the states, from the solve's controls."""
        u1, u2, _, v2 = self._opt
        if self.role == "evader":
            return (np.column_stack([u1, u2]) / self.game.evader_speed)
        if self.game.pursuer_speed == 0.0:
            return np.zeros((self.num_envs, 2))
        return np.column_stack([np.sin(v2), np.cos(v2)])

    def _info(self, ended: np.ndarray | None = None,
              terminated: np.ndarray | None = None) -> dict[str, Any]:
        every = self._every
        info: dict[str, Any] = {
            "optimal_time": self.optimal_time.copy(), "_optimal_time": every,
            "value": self._value, "_value": every,
            "region": _region_names(self._region), "_region": every,
            "optimal_action": self._action, "_optimal_action": every,
            "time": self.times.copy(), "_time": every,
        }
        if ended is not None and ended.any():
            escape = np.where(terminated, self.times, np.nan)
            info["escape_time"], info["_escape_time"] = escape, ended
            info["regret"], info["_regret"] = escape - self.optimal_time, ended
        return info


def _region_names(codes: np.ndarray) -> np.ndarray:
    """``_NAMES[codes]`` (the names of :data:`~ddr_escape.envs._core.REGIONS`, dtype <U10), by
    rows of code points: a third of the time of indexing the strings at N = 4096."""
    return np.take(_NAME_ROWS, codes, axis=0).view(_NAMES.dtype).reshape(-1)
