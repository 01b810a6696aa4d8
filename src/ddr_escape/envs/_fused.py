"""The vector environment's fused step: N evader plays against the certified reply, one pass.

:class:`ddr_escape.envs.EscapeVectorEnv` with an evader agent against the optimal pursuer
steps each play by :func:`ddr_escape.envs._period_reply.reply_one` (the certified one-period
reply to held wheels, theorem 3 of docs/environments.md). :func:`step_rows` runs it over the
N plays in one compiled loop and does there, per play, what the step did around it in
numpy: the action's check (finite) and clip, the wheels, the period left before the
horizon, the clock, the reward, termination and truncation, the observation, and the
``info`` of the new state (its value, region code and optimal action, from the reply's own
solve at the state it chose: no second solve), written into arrays the caller allocates
(fresh each step, so that what a step returned never changes later). The arithmetic of each
quantity is the numpy step's (the same operations in the same order), so the two agree
bit for bit (tested). The plays the reply leaves to the continuous-time reply (status
:data:`~ddr_escape.envs._period_reply.FALLBACK`, rare) are finished by :func:`finish_fallback`.

Without numba, CPython runs the same loop (the same bits, slowly), as for
:func:`~ddr_escape.envs._period_reply.reply_rows`.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._parameters import GameParameters
from ..model._policy import EPS, REPLY_CERTIFICATE_TOL, REPLY_ITERATIONS
from ..solution import _compiled as compiled
from ..solution._guess import game_constants, guess_table
from ._period_kernel import evaluate
from ._period_reply import ESCAPED, FALLBACK, play_at, reply_arc, reply_direction, reply_finish
from ._reply import reply_many as continuous_many

__all__ = ["INLINE", "NORMALIZED", "REDUCED", "WORLD", "Outputs", "build", "finish_fallback",
           "parameters", "step", "step_rows"]

REDUCED, NORMALIZED, WORLD = 0, 1, 2
"""Observation forms of :func:`step_rows` (``params[11]``): reduced (x, y) m, the same over
r_d, or none (the world form is built by the caller from the new states)."""
BLOCK = 256
"""Plays per block of :func:`step_rows` (its passes run block by block; ``work`` has this many
rows)."""
INLINE = ("reply_arc", "reply_direction", "arc_at", "_candidate", "direction_guess", "evaluate",
          "primary_one", "residual", "radius", "onto_circle_one", "unfold", "guess_at",
          "excess_of", "circle_gap", "product_difference", "_two_product", "_two_sum")
"""The callees numba inlines into :func:`step_rows` (by
:func:`ddr_escape.solution._compiled.function`): its passes' bodies, down to the residual of the
rotation solve; not the rotation solve's loop, nor
:func:`~ddr_escape.envs._period_reply.reply_finish` (whose rare branches would only lengthen the
compilation). About a fifth off the step (docs/benchmarks.md), the same bits."""
_TRUNCATE = 1.0 - 4 * EPS  # a play is truncated once its clock is this fraction of the horizon


def parameters(game: GameParameters, period: float, max_time: float, dispersal: str,
               observation: int) -> np.ndarray:
    """The float parameters of :func:`step_rows` in one array (one argument to dispatch)."""
    _, rho, s_c, s_d = game_constants(game)
    return np.array([game.evader_speed, game.pursuer_speed, game.half_axle,
                     game.detection_radius, rho, s_c, s_d, period, max_time,
                     max_time * _TRUNCATE, REPLY_CERTIFICATE_TOL, float(observation),
                     1.0 if dispersal == "upper" else 0.0])


def step_rows(actions, states, times, done, held, value, optimal, params, table,
              iterations: int, out_states, out_times, out_reward, out_terminated,
              out_truncated, out_xy, out_obs, out_value, out_region, out_action, out_held,
              out_status, work):
    """One step of N plays (module docstring), written into the ``out_`` arrays.

    ``actions`` (N, 2) the agent's raw actions (float64: the environment converts others);
    ``states`` (N, 5), ``times`` (N,) s and ``done`` (N,) bool (ended at the last step: not
    played now, reset by the caller) the plays; ``held`` (2, N) the optimal pursuer's world
    direction at the states, ``value`` V there and ``optimal`` V(s_0) (s); ``params`` from
    :func:`parameters`; ``table`` the game's guess table. Outputs: the new states (N, 5)
    and clocks (N,), the reward (-elapsed s), terminated and truncated (bool), the reduced
    new state (N, 2) and the observation (N, 2) (untouched in the world form), V, the
    region code (int8), the optimal action (N, 2), the next held direction (2, N) and the
    reply's status (int8); ``work`` (min(N, ``BLOCK``), 17) is scratch.

    Returns ``(bad, fallbacks, ended)``: 1 if an action is not finite (then nothing is
    written), the number of rows with status ``FALLBACK``, and of rows that ended.
    """
    n_rows = states.shape[0]
    for n in range(n_rows):
        if not (math.isfinite(actions[n, 0]) and math.isfinite(actions[n, 1])):
            return 1, 0, 0
    vr, vd, b, rd, rho, s_c, s_d = (params[0], params[1], params[2], params[3], params[4],
                                    params[5], params[6])
    period, horizon, truncate_at, tol, form = (params[7], params[8], params[9], params[10],
                                               params[11])
    upper = params[12] != 0.0
    # reply_one's stages in passes over the rows (each a short chain, so that the processor
    # overlaps the rows; the same operations as reply_one row by row, the same bits):
    # work[n - lo] holds reply_arc's 5 floats, reply_direction's 6, evaluate's 6
    fallbacks = 0
    ended = 0
    for lo in range(0, n_rows, BLOCK):  # blocks whose work rows stay in the cache
        hi = min(lo + BLOCK, n_rows)
        for n in range(lo, hi):
            if done[n]:
                continue
            u1 = vr * min(max(float(actions[n, 0]), -1.0), 1.0)
            u2 = vr * min(max(float(actions[n, 1]), -1.0), 1.0)
            e = reply_arc(states[n, 0], states[n, 1], states[n, 2], states[n, 3], states[n, 4],
                          u1, u2, min(period, horizon - times[n]), b)
            for j in range(5):
                work[n - lo, j] = e[j]
        for n in range(lo, hi):
            if done[n]:
                continue
            w = work[n - lo]
            c = reply_direction(states[n, 0], states[n, 1], min(period, horizon - times[n]),
                                held[0, n], held[1, n], w[0], w[1], w[3], w[4], vd, b, rd, rho,
                                s_c, s_d, upper, table, iterations)
            for j in range(6):
                work[n - lo, 5 + j] = c[j]
        for n in range(lo, hi):
            if done[n]:
                continue
            p = evaluate(work[n - lo, 9], work[n - lo, 10], vr, vd, b, rd, rho, s_c, s_d, upper,
                         table)
            work[n - lo, 11] = p[0]
            work[n - lo, 12] = p[1]
            work[n - lo, 13] = p[2]
            work[n - lo, 14] = p[3]
            work[n - lo, 15] = p[4]
            work[n - lo, 16] = p[5]
        for n in range(lo, hi):
            if done[n]:  # not played (about to reset): as it is, as reply_rows leaves it
                for j in range(5):
                    out_states[n, j] = states[n, j]
                out_times[n] = times[n]
                out_reward[n] = -0.0
                out_terminated[n] = False
                out_truncated[n] = False
                out_xy[n, 0] = 0.0
                out_xy[n, 1] = 0.0
                if form != WORLD:
                    out_obs[n, 0] = 0.0
                    out_obs[n, 1] = 0.0
                out_value[n] = 0.0
                out_region[n] = 0
                out_action[n, 0] = 0.0
                out_action[n, 1] = 0.0
                out_held[0, n] = 0.0
                out_held[1, n] = 0.0
                out_status[n] = 0
                continue
            u1 = vr * min(max(float(actions[n, 0]), -1.0), 1.0)
            u2 = vr * min(max(float(actions[n, 1]), -1.0), 1.0)
            dur = min(period, horizon - times[n])
            w = work[n - lo]
            r = reply_finish(states[n, 0], states[n, 1], states[n, 2], states[n, 3], states[n, 4],
                             u1, u2, dur, held[0, n], held[1, n], value[n], times[n], optimal[n],
                             vr, vd, b, rd, rho, s_c, s_d, upper, table, tol,
                             (w[0], w[1], w[2], w[3], w[4]), (w[5], w[6], w[7], w[8], w[9], w[10]),
                             (w[11], int(w[12]), w[13], w[14], w[15], w[16]))
            out_states[n, 0] = r[0]
            out_states[n, 1] = r[1]
            out_states[n, 2] = r[2]
            out_states[n, 3] = r[3]
            out_states[n, 4] = r[4]
            clock = times[n] + r[7]
            out_times[n] = clock
            out_reward[n] = -r[7]
            status = r[14]
            out_status[n] = status
            escaped = status == ESCAPED
            out_terminated[n] = escaped
            out_truncated[n] = (not escaped) and clock >= truncate_at
            if status == FALLBACK:
                fallbacks += 1
            elif escaped or clock >= truncate_at:
                ended += 1
            out_xy[n, 0] = r[5]
            out_xy[n, 1] = r[6]
            if form == REDUCED:
                out_obs[n, 0] = r[5]
                out_obs[n, 1] = r[6]
            elif form == NORMALIZED:
                out_obs[n, 0] = r[5] / rd
                out_obs[n, 1] = r[6] / rd
            out_value[n] = r[8]
            out_region[n] = r[9] if r[9] >= 0 else 0  # INVALID (-1): escaped
            out_action[n, 0] = r[10] / vr
            out_action[n, 1] = r[11] / vr
            out_held[0, n] = r[12]
            out_held[1, n] = r[13]
    return 0, fallbacks, ended


class Outputs:
    """The arrays one :func:`step` writes (fresh each step: a step's results never change)."""

    __slots__ = ("action", "held", "obs", "region", "reward", "states", "status", "terminated",
                 "times", "truncated", "value", "work", "xy")

    def __init__(self, n: int) -> None:
        self.states, self.times, self.reward = np.empty((n, 5)), np.empty(n), np.empty(n)
        self.terminated, self.truncated = np.empty(n, dtype=bool), np.empty(n, dtype=bool)
        self.xy, self.obs, self.value = np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
        self.region, self.status = np.empty(n, dtype=np.int8), np.empty(n, dtype=np.int8)
        self.action, self.held = np.empty((n, 2)), np.empty((2, n))
        self.work = np.empty((min(n, BLOCK), 17))  # step_rows's stages (internal)


def step(actions: np.ndarray, states: np.ndarray, times: np.ndarray, done: np.ndarray,
         held: np.ndarray, value: np.ndarray, optimal: np.ndarray, params: np.ndarray,
         table: np.ndarray, out: Outputs) -> tuple[int, int, int]:
    """:func:`step_rows` compiled (or by CPython without the compiled kernel) into ``out``."""
    fused = compiled.function(step_rows, INLINE)
    return (fused or step_rows)(actions, states, times, done, held, value, optimal, params,
                                table, REPLY_ITERATIONS, out.states, out.times, out.reward,
                                out.terminated, out.truncated, out.xy, out.obs, out.value,
                                out.region, out.action, out.held, out.status, out.work)


def finish_fallback(game: GameParameters, dispersal: str, actions: np.ndarray, states: np.ndarray,
                    times: np.ndarray, params: np.ndarray, out: Outputs) -> None:
    """The rows of ``out`` with status FALLBACK: their period by the continuous-time reply
    (:func:`ddr_escape.envs._reply.reply_many`, theorem 1) and the play at their new states,
    as :func:`ddr_escape.envs._period_reply.reply_many` does them."""
    back = np.flatnonzero(out.status == FALLBACK)
    vr, period, horizon, truncate_at = params[0], params[7], params[8], params[9]
    wheels = vr * np.clip(actions[back], -1.0, 1.0).astype(float)
    dur = np.minimum(period, horizon - times[back])
    new, elapsed, escaped = continuous_many(game, states[back], wheels, "evader", dur,
                                            dispersal)
    play = play_at(game, new, dispersal)
    play[2:4, escaped] = 0.0  # the game is over, whatever the rounding on the circle
    out.states[back] = new
    out.times[back] = times[back] + elapsed
    out.reward[back] = -elapsed
    out.terminated[back] = escaped
    out.truncated[back] = ~escaped & (out.times[back] >= truncate_at)
    out.xy[back] = play[:2].T
    if params[11] == REDUCED:
        out.obs[back] = play[:2].T
    elif params[11] == NORMALIZED:
        out.obs[back] = play[:2].T / params[3]
    out.value[back] = play[2]
    out.region[back] = np.where(play[3] >= 0, play[3], 0)
    out.action[back] = play[4:6].T / vr
    out.held[:, back] = play[6:]


def build() -> bool:
    """Compile :func:`step_rows` now (or load it from numba's cache) for the argument types
    the vector environment passes (float64 actions, C order); for ``ddr-escape kernel
    --build``. Returns whether it is compiled."""
    if compiled.function(step_rows, INLINE) is None:
        return False
    game = GameParameters.paper()
    state = np.array([[0.5, 1.0, 0.0, 0.0, 0.3]])
    play = play_at(game, state)
    params = parameters(game, 0.05, 10.0, "upper", REDUCED)
    step(np.array([[1.0, 0.5]]), state, np.zeros(1), np.zeros(1, dtype=bool), play[6:],
         play[2], play[2], params, guess_table(game), Outputs(1))
    return True
