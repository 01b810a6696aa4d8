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

The module is a little over 400 lines because :func:`step_rows` is one compiled loop (about
230 lines: the step's stages must share one call, since each call between them costs the
reference counts of its arrays, a tenth of the step), with the rare plays' tail
(:func:`settle_deferred`, :func:`finish_fallback`) beside it.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._parameters import GameParameters
from ..model._policy import EPS, REPLY_CERTIFICATE_TOL, REPLY_ITERATIONS
from ..solution import _compiled as compiled
from ..solution._guess import game_constants, guess_table
from ._period_batch import (
    _ACTIVE,
    _C,
    _CHORD,
    _CM,
    _CP,
    _CS,
    _DUR,
    _DX,
    _DY,
    _EX,
    _EY,
    _HARD,
    _HM,
    _HP,
    _LIVE,
    _P,
    _PM,
    _PP,
    _SN,
    _TH,
    _U1,
    _U2,
    _XP,
    _YP,
    BLOCK,
    WORK_ROWS,
    arc_pass,
    direction_hard,
    direction_pass,
    evaluate_pass,
    rotation_finish,
    rotation_pass,
    rotation_start,
)
from ._period_kernel import evaluate
from ._period_reply import (
    DEFERRED,
    ESCAPED,
    FALLBACK,
    _candidate,
    held_candidate,
    play_at,
    reply_arc,
    reply_settle,
)
from ._reply import reply_many as continuous_many

__all__ = ["BLOCK", "INLINE", "NORMALIZED", "REDUCED", "WORK_ROWS", "WORLD", "Outputs", "build",
           "finish_fallback", "parameters", "settle_deferred", "step", "step_rows"]

REDUCED, NORMALIZED, WORLD = 0, 1, 2
"""Observation forms of :func:`step_rows` (``params[11]``): reduced (x, y) m, the same over
r_d, or none (the world form is built by the caller from the new states)."""
INLINE = ("arc_pass", "arc_poly", "reply_arc", "arc_frame", "turn", "turn_poly", "sincos",
          "sincos_poly", "sinc_one", "held_candidate", "reply_settle", "arc_at", "_candidate",
          "direction_guess", "evaluate", "primary_one", "residual", "radius", "onto_circle_one",
          "unfold", "guess_at", "excess_of", "circle_gap", "product_difference", "_two_product",
          "_two_sum", "residual_poly", "atan2_pos", "atan_pos", "acos_poly", "rotation_start",
          "rotation_pass", "rotation_finish", "evaluate_start", "evaluate_rotation",
          "newton_step", "rising_of", "rotation_inputs", "direction_hard", "direction_start",
          "direction_rotation", "direction_heading", "rotation_angles", "_inputs", "_frame",
          "_candidate_at", "_play_at", "_evaluate_rows", "_put_play")
"""The callees numba inlines into :func:`step_rows` (by
:func:`ddr_escape.solution._compiled.function`): its passes' bodies, down to the residual of the
rotation solve, and :func:`~ddr_escape.envs._period_reply.reply_settle` (called there without
the guess table: a compiled call, and an inlined one too, increments and decrements the
reference count of an array it takes, two atomic operations, a tenth of the step when every
play did it; the rare plays that need the table go to :func:`settle_deferred`); not the
rotation solve's loop, nor :func:`~ddr_escape.envs._period_reply.reply_finish`. The same bits
(docs/benchmarks.md)."""
_UINT = np.uint64
"""The type of step_rows's row index n: numba adds a branch-free fix for negative indices to
every access with a signed index (a few instructions per array and play), none with an
unsigned one (CPython indexes with it as with an int)."""
_TRUNCATE = 1.0 - 4 * EPS  # a play is truncated once its clock is this fraction of the horizon


def parameters(game: GameParameters, period: float, max_time: float, dispersal: str,
               observation: int) -> np.ndarray:
    """The float parameters of :func:`step_rows` in one array (one argument to dispatch)."""
    _, rho, s_c, s_d = game_constants(game)
    return np.array([game.evader_speed, game.pursuer_speed, game.half_axle,
                     game.detection_radius, rho, s_c, s_d, period, max_time,
                     max_time * _TRUNCATE, REPLY_CERTIFICATE_TOL, float(observation),
                     1.0 if dispersal == "upper" else 0.0])




def _candidate_pass(work, count: int, vd: float, rd: float, row: int) -> None:
    """The candidate of the direction (work[_DX], work[_DY]) into rows row .. row + 5 for the
    active plays (``_candidate``'s operations, vectorised); the others keep theirs."""
    for k in range(count):
        step = vd * work[_DUR, k]
        c = _candidate(work[_XP, k], work[_YP, k], step, work[_DX, k], work[_DY, k],
                       work[_SN, k], work[_CS, k], work[_EX, k], work[_EY, k])
        keep = work[_ACTIVE, k] == 0.0
        for j in range(6):
            work[row + j, k] = work[row + j, k] if keep else c[j]


def _frame(work, k):
    """(x_p, y_p, x_e, y_e, sin, cos) of play k of the block: the pursuer's position and the
    robot's end frame (its position and the sine and cosine of its end heading) in ``work``."""
    return (work[_XP, k], work[_YP, k], work[_EX, k], work[_EY, k], work[_SN, k],
            work[_CS, k])


def _candidate_at(work, row: int, k: int):
    """The candidate (wx, wy, x_p, y_p, x, y) in rows row .. row + 5, column k of ``work``."""
    return (work[row, k], work[row + 1, k], work[row + 2, k], work[row + 3, k],
            work[row + 4, k], work[row + 5, k])


def _play_at(work, row: int, k: int):
    """The play (value, region, u1, u2, p_x, p_y) in rows row .. row + 5, column k of
    ``work`` (the region as an int)."""
    return (work[row, k], int(work[row + 1, k]), work[row + 2, k], work[row + 3, k],
            work[row + 4, k], work[row + 5, k])


def _evaluate_rows(work, src: int, dst: int, hard: int, count: int, vr: float, b: float,
                   rd: float, rho: float, upper: bool) -> None:
    """:func:`~ddr_escape.envs._period_batch.evaluate_pass` at the candidates of rows src ..
    src + 5 (their reduced points, rows src + 4 and src + 5), the plays into rows dst .. dst
    + 5, the points it leaves flagged in row ``hard``; columns 0 .. count - 1."""
    evaluate_pass(work[src + 4], work[src + 5], count, vr, b, rd, rho, upper, work[dst],
                  work[dst + 1], work[dst + 2], work[dst + 3], work[dst + 4], work[dst + 5],
                  work[hard])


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
    reply's status (int8); ``work`` (``WORK_ROWS``, ``BLOCK``), C order, is scratch.

    Returns ``(bad, fallbacks, ended)``: 1 if an action is not finite (then nothing is
    written), the number of rows with status ``FALLBACK``, and of rows that ended.
    """
    n_rows = states.shape[0]
    for i in range(n_rows):
        if not (math.isfinite(actions[i, 0]) and math.isfinite(actions[i, 1])):
            return 1, 0, 0
    vr, vd, b, rd, rho, s_c, s_d = (params[0], params[1], params[2], params[3], params[4],
                                    params[5], params[6])
    period, horizon, truncate_at, tol, form = (params[7], params[8], params[9], params[10],
                                               params[11])
    upper = params[12] != 0.0
    centre = evaluate(0.0, 0.0, vr, vd, b, rd, rho, s_c, s_d, upper, table)  # a constant
    flat = work.reshape(WORK_ROWS * BLOCK)  # the same memory, for the arc pass
    # reply_one's stages in passes over a block of plays, one quantity per row of ``work``:
    # the inputs gathered play by play, the arc by polynomials and the closed forms of the
    # primary region in batched passes (_period_batch: vectorised, the same bits), the points
    # they leave to the scalar functions, and the choice, the certificate and the outputs play
    # by play
    fallbacks = 0
    ended = 0
    for lo in range(0, n_rows, BLOCK):  # blocks whose work rows stay in the cache
        hi = min(lo + BLOCK, n_rows)
        m = hi - lo
        for k in range(m):  # the arc pass's inputs: the state, the wheels, the held direction
            n = _UINT(lo + k)  # (unsigned: numba indexes without the negative-index fix)
            if done[n]:
                work[_LIVE, k] = 0.0
                work[_ACTIVE, k] = 0.0
                for j in range(_XP, _DUR + 1):
                    work[j, k] = 0.0
                work[_DX, k] = 0.0
                work[_DY, k] = 0.0
                continue
            work[_XP, k] = states[n, 0]
            work[_YP, k] = states[n, 1]
            work[_EX, k] = states[n, 2]
            work[_EY, k] = states[n, 3]
            work[_TH, k] = states[n, 4]
            work[_U1, k] = vr * min(max(float(actions[n, 0]), -1.0), 1.0)
            work[_U2, k] = vr * min(max(float(actions[n, 1]), -1.0), 1.0)
            work[_DUR, k] = min(period, horizon - times[n])
            work[_DX, k] = held[0, n]
            work[_DY, k] = held[1, n]
            work[_LIVE, k] = 1.0
            work[_ACTIVE, k] = 1.0
        # the arc, its end frame and the held direction's candidate, by polynomials (batched:
        # vectorised), then by the scalar functions where they do not hold (a long turn)
        arc_pass(flat, m, b, vd)
        for k in range(m):
            if work[_HARD, k] != 0.0:
                n = _UINT(lo + k)
                dur = work[_DUR, k]
                e = reply_arc(states[n, 0], states[n, 1], states[n, 2], states[n, 3],
                              states[n, 4], work[_U1, k], work[_U2, k], dur, b)
                c = held_candidate(states[n, 0], states[n, 1], dur, held[0, n], held[1, n],
                                   e[0], e[1], e[3], e[4], vd)
                for j in range(5):
                    work[_EX + j, k] = e[j]
                for j in range(6):
                    work[_C + j, k] = c[j]
        for _ in range(iterations):  # reply_direction's fixed-point steps, batched
            for k in range(m):  # a play out of the disk keeps its direction from then on
                inside = (work[_C + 4, k] * work[_C + 4, k] + work[_C + 5, k] * work[_C + 5, k]
                          < rd * rd)
                work[_ACTIVE, k] = work[_ACTIVE, k] if inside else 0.0
            direction_pass(work[_C + 4], work[_C + 5], m, b, rd, rho, upper, work[_DX],
                                 work[_DY], work[_HARD])
            direction_hard(flat, _ACTIVE * BLOCK, _HARD * BLOCK, m, (_C + 4) * BLOCK,
                           _DX * BLOCK, b, rd, rho, s_c, s_d, upper, table)
            _candidate_pass(work, m, vd, rd, _C)
        _evaluate_rows(work, _C, _P, _HARD, m, vr, b, rd, rho, upper)  # the play there
        # the points it leaves: by the scalar function, but the rotation region's solves,
        # which go to the lanes of one batched solve (with the chord ends' below)
        lanes = 0
        for k in range(m):
            if work[_LIVE, k] != 0.0 and work[_HARD, k] != 0.0:
                lanes = rotation_start(flat, lanes, _C * BLOCK + k, _P * BLOCK + k, vr, vd, b,
                                       rd, rho, s_c, s_d, upper, table)
        # the dispersal chord's ends (reply_finish's candidates on the ridge of V), for the
        # plays whose disk meets it (a few in a hundred): packed into the columns 0 .. chords
        # of their rows, work[_CHORD, k] the play's column there (-1: none)
        chords = 0
        for k in range(m):
            step = vd * work[_DUR, k]
            xp, yp, ex, ey, sn, cs = _frame(work, k)
            y0 = (xp - ex) * cs + (yp - ey) * sn
            work[_CHORD, k] = -1.0
            if work[_LIVE, k] != 0.0 and abs(y0) < step:  # (then step > 0)
                half_chord = math.sqrt((step - y0) * (step + y0))
                p = _candidate(xp, yp, step, 1.0 * half_chord / step, -y0 / step, sn, cs, ex,
                               ey)
                q = _candidate(xp, yp, step, -1.0 * half_chord / step, -y0 / step, sn, cs, ex,
                               ey)
                work[_CHORD, k] = chords
                for j in range(6):
                    work[_CP + j, chords] = p[j]
                    work[_CM + j, chords] = q[j]
                chords += 1
        _evaluate_rows(work, _CP, _PP, _HP, chords, vr, b, rd, rho, upper)
        _evaluate_rows(work, _CM, _PM, _HM, chords, vr, b, rd, rho, upper)
        for j in range(chords):
            if work[_HP, j] != 0.0:
                lanes = rotation_start(flat, lanes, _CP * BLOCK + j, _PP * BLOCK + j, vr, vd,
                                       b, rd, rho, s_c, s_d, upper, table)
            if work[_HM, j] != 0.0:
                lanes = rotation_start(flat, lanes, _CM * BLOCK + j, _PM * BLOCK + j, vr, vd,
                                       b, rd, rho, s_c, s_d, upper, table)
        rotation_pass(flat, lanes, rd / b, rho, s_c, s_d, table)
        rotation_finish(flat, lanes, vr, b, upper)
        for k in range(m):  # the choice (as reply_finish's), the certificate, the outputs
            n = _UINT(lo + k)  # (unsigned: numba indexes without the negative-index fix)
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
            u1 = work[_U1, k]
            u2 = work[_U2, k]
            dur = work[_DUR, k]
            xp, yp, ex, ey, sn, cs = _frame(work, k)
            e = (ex, ey, work[_TH, k], sn, cs)
            c = _candidate_at(work, _C, k)
            play = _play_at(work, _P, k)
            speed = vd
            j = int(work[_CHORD, k])
            if j >= 0:
                if work[_PP, j] > play[0]:
                    play = _play_at(work, _PP, j)
                    c = _candidate_at(work, _CP, j)
                if work[_PM, j] > play[0]:
                    play = _play_at(work, _PM, j)
                    c = _candidate_at(work, _CM, j)
            step = vd * dur
            y0 = (xp - ex) * cs + (yp - ey) * sn
            x0 = (xp - ex) * sn - (yp - ey) * cs
            if x0 * x0 + y0 * y0 < step * step:  # the disk holds the centre, where V is largest
                gap = math.sqrt((ex - xp) * (ex - xp) + (ey - yp) * (ey - yp))
                if centre[0] > play[0] and gap > 0.0:
                    play = centre  # the pursuer ends on the robot: at the speed gap / T
                    c = ((ex - xp) / gap, (ey - yp) / gap, ex, ey, 0.0, 0.0)
                    speed = gap / dur
            r = reply_settle(xp, yp, states[n, 2], states[n, 3], states[n, 4], u1, u2, dur,
                             held[0, n], held[1, n], value[n], times[n], optimal[n], vr, vd, b,
                             rd, rho, s_c, s_d, upper, None, tol, e, c, play, speed)
            if r[14] == DEFERRED:  # rare: the branches that take the table (not inlined)
                r = settle_deferred(xp, yp, states[n, 2], states[n, 3], states[n, 4], u1, u2,
                                    dur, held[0, n], held[1, n], value[n], times[n],
                                    optimal[n], vr, vd, b, rd, rho, s_c, s_d, upper, table,
                                    tol, e, c, play, speed)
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


def settle_deferred(xp: float, yp: float, xe: float, ye: float, th: float, u1: float,
                    u2: float, dur: float, cx: float, cy: float, value: float, time: float,
                    optimal: float, vr: float, vd: float, b: float, rd: float, rho: float,
                    s_c: float, s_d: float, upper: bool, table, tol: float, e, c, play,
                    speed: float):
    """:func:`~ddr_escape.envs._period_reply.reply_settle` with the guess table, for a play
    whose table-free settle (:func:`step_rows`'s common path) returned
    :data:`~ddr_escape.envs._period_reply.DEFERRED`: a compiled call of its own, so that
    the table's reference count is touched for these plays only."""
    return reply_settle(xp, yp, xe, ye, th, u1, u2, dur, cx, cy, value, time, optimal, vr, vd,
                        b, rd, rho, s_c, s_d, upper, table, tol, e, c, play, speed)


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
        self.work = np.empty((WORK_ROWS, BLOCK))  # step_rows's stages (internal)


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
