"""A per-game table of the rotation solve's answer, the starting point of its Newton steps.

The rotation region's inverse problem (:mod:`._rotation`) is one smooth equation per
state. Started from the bracket's midpoint it takes 6-15 residual evaluations; started
from a bilinear estimate on a 128 x 128 table of its own solutions it takes 2-2.1
(docs/benchmarks.md, with the last-step rule of the solve). The table holds 1/s, not s:
far from the circle s falls off about as 1/(r_d − r) (ρ_l 100: s from 0.9 down to 0.004),
so 1/s is nearly linear in r, and the solve's stopping rule asks for a relative accuracy
of s (at ρ_l 100, on uniform states of the rotation region, the estimate's median
relative error is 3e-9 and its 90th percentile 4e-7, against 1e-4 and 2e-3 for a table
of s; 2.005 evaluations instead of 2.47). The table only chooses
where Newton starts: the bracket and the stopping rule are the same, so the answer is
the same to a few ulps, and a poor estimate costs iterations, never accuracy.

The table covers the box r in [r_min, r_d], β in [β_min, π/2] that holds the rotation
region, found from its trajectories (eq. 22, corrected); it is built once a call
has enough states to pay for it (:data:`GUESS_MIN_STATES`; a one-state command never
builds it), in the units of :func:`~ddr_escape.model.unit_game` (games with
the same ρ_v and ρ_l share it), and cached. Row 0 of the array holds
(r_min, 1/Δr, β_min, 1/Δβ), rows 1.. the reciprocal 1/s of the terminal angle s at the
nodes (1/rad), as :func:`ddr_escape.solution._kernel.guess_at` reads it.
"""

from __future__ import annotations

import numpy as np

from ..model._parameters import GameParameters, unit_game
from ._construction import rotation_state, switch_time, validity
from ._rotation import rotation_bracket, rotation_range, solve_rotation

__all__ = [
    "GUESS_MIN_STATES",
    "GUESS_NODES",
    "game_constants",
    "guess_table",
    "initial_guess",
    "table_for",
]

GUESS_NODES = 128
"""Nodes of the table along r and along β."""
GUESS_MIN_STATES = 2048
"""A call with this many states (or rotation states) builds the game's table."""
_NODE_ITERATIONS = 12  # the nodes need only be good starts


def guess_table(game: GameParameters) -> np.ndarray:
    """The table of 1/s (1/rad) for ``game``, shape (GUESS_NODES + 1, GUESS_NODES);
    read-only."""
    return table_for(game, GUESS_MIN_STATES)


_CONSTANTS: dict[tuple[float, float, float, float], tuple[float, float, float, float]] = {}
_TABLES: dict[tuple[float, float], np.ndarray] = {}


def game_constants(game: GameParameters) -> tuple[float, float, float, float]:
    """(ρ_l, ρ_v, s_c, s_d): what the kernels need of a game, cached per game.

    A dictionary keyed by the four parameters (cheaper than hashing the game), so that a
    one-state call pays about 0.2 µs for it.
    """
    key = (game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius)
    found = _CONSTANTS.get(key)
    if found is None:
        unit = unit_game(game)
        if len(_CONSTANTS) >= 256:
            _CONSTANTS.clear()
        found = _CONSTANTS[key] = (unit.detection_radius, unit.pursuer_speed,
                                   *rotation_range(unit))
    return found


def table_for(game: GameParameters, rotation_states: int) -> np.ndarray | None:
    """The game's table if it pays for a call of ``rotation_states`` states, else None.

    None means: start Newton midway in the bracket. Building the table costs 10-50 ms
    once per game; it saves about 3-9 evaluations per rotation state, so a call of
    :data:`GUESS_MIN_STATES` states or more uses it (and builds it the first time).
    A smaller call never uses it, even once it exists: the start, and so the last ulps
    of the answer, depend on the call alone, never on what the process ran before (the
    same request gives the same bytes in any worker process).
    """
    if rotation_states < GUESS_MIN_STATES:
        return None
    key = (game.rho_v, game.rho_l)
    table = _TABLES.get(key)
    if table is None:
        if len(_TABLES) >= 64:
            _TABLES.clear()
        table = _TABLES[key] = _table(unit_game(game))
    return table


def _table(game: GameParameters) -> np.ndarray:
    s_c, s_d = rotation_range(game)
    n = GUESS_NODES
    r_min, r_max, b_min = _box(game, s_c, s_d)
    dr = (r_max - r_min) / (n - 1)
    db = (0.5 * np.pi - b_min) / (n - 1)
    r = np.repeat(r_min + dr * np.arange(n), n)
    beta = np.tile(b_min + db * np.arange(n), n)
    lo, hi = rotation_bracket(game, r)
    s = solve_rotation(game, lo, hi, r, beta, 0.5 * (lo + hi), iterations=_NODE_ITERATIONS)
    table = np.empty((n + 1, n))
    table[0, :] = 0.0
    table[0, :4] = (r_min, 1.0 / dr, b_min, 1.0 / db)
    table[1:] = (1.0 / np.maximum(s, np.finfo(float).tiny)).reshape(n, n)
    table.flags.writeable = False
    return table


def _box(game: GameParameters, s_c: float, s_d: float) -> tuple[float, float, float]:
    """(r_min, r_max, β_min) of the rotation region, from its trajectories (unit game)."""
    rd = game.detection_radius
    if not s_c < s_d:
        return 1.0, max(rd, 1.0 + 1e-9), 0.0
    # dense near s_c, where the switch point sweeps from the x-axis out to the circle
    s = s_c + (s_d - s_c) * np.linspace(0.0, 1.0, 129) ** 3
    ts = switch_time(game, s)
    end = validity(game, s).end
    frac = np.linspace(0.0, 1.0, 33)
    tau = ts[:, None] + (end - ts)[:, None] * frac
    x, y = rotation_state(game, np.broadcast_to(s[:, None], tau.shape), tau)
    radius = np.hypot(x, y)
    ok = np.isfinite(radius)
    if not np.any(ok):
        return 1.0, max(rd, 1.0 + 1e-9), 0.0
    beta = np.arctan2(np.abs(x), np.abs(y))
    r_min = max(float(radius[ok].min()) * (1 - 1e-3), 0.0)
    b_min = max(float(beta[ok].min()) - 1e-3, 0.0)
    return min(r_min, rd * (1 - 1e-9)), rd, min(b_min, 0.5 * np.pi * (1 - 1e-9))


def initial_guess(table: np.ndarray, r: np.ndarray, beta: np.ndarray, lo: np.ndarray,
                  hi: np.ndarray) -> np.ndarray:
    """Bilinear estimates of s at (r, β), kept in [lo, hi]: the array twin of ``guess_at``."""
    nr, nb = table.shape[0] - 1, table.shape[1]
    u = np.clip((r - table[0, 0]) * table[0, 1], 0.0, nr - 1.000001)
    v = np.clip((beta - table[0, 2]) * table[0, 3], 0.0, nb - 1.000001)
    i = u.astype(np.intp)
    j = v.astype(np.intp)
    fu = u - i
    fv = v - j
    nodes = table[1:]
    a = nodes[i, j] + fv * (nodes[i, j + 1] - nodes[i, j])
    c = nodes[i + 1, j] + fv * (nodes[i + 1, j + 1] - nodes[i + 1, j])
    return np.minimum(np.maximum(1.0 / (a + fu * (c - a)), lo), hi)
