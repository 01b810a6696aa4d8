"""Exact optimisation of the upper bound's turn α: every candidate root certified and bracketed.

The plan "turn in place by α, then drive straight at V_r" (:mod:`._bounds`) has
the escape time T(α) = τ + σ*(α), τ = |α| b / V_r. On each of the four
*branches* (turn sign x direction, with m = |α| in [0, π/2]) region k's
condition along the straight part is the quadratic

    f_k(σ) = A_k σ² - 2 B_k(m) σ + C_k(m) > 0,
    A_k = V_r² - V_k²,  B_k = V_r p_k·u + a_k V_k,  C_k = |p_k|² - a_k²,
    a_k = r_k + V_k τ,  u = direction (sgn α sin m, cos m),

and σ* is the first σ >= 0 outside every interval {f_k <= 0}. docs/multi.md
("How the bound is optimised") proves that the infimum of T over a branch is
T at (or arbitrarily close to) one of

* the ends m = 0 and m = π/2;
* a stationary point of a region's exit time g_k = τ + hi_k (hi_k the larger
  root of f_k): a root of ``S_k = 4 D_k E_k² - D_k'²`` with D = B² - A C and
  E = A b / V_r + B' (the squared, root-free form of g_k' = 0);
* an *event*, where an end of one region's interval meets an end of another's
  (a crossing hi_j = hi_k, a kink of T, or a touch lo_j = hi_k, a jump of T): a
  root of the resultant ``Res_jk = P² - 4 Q R`` of f_j and f_k, with
  P = A_j C_k - A_k C_j, Q = A_j B_k - A_k B_j, R = B_j C_k - B_k C_j.

Both are analytic in m. :func:`best_turn` isolates every root of every one of
them on [0, π/2] by certified subdivision (:func:`._roots.isolate_roots`): on a cell of centre c and
half-width h, with a bound M2 >= |F''| over the branch (majorants of the
coefficients, computed per state), Taylor's theorem gives

* no root if |F(c)| > |F'(c)| h + M2 h² / 2 (+ rounding bounds);
* F strictly monotone, hence at most one root, decided by the signs at the
  cell's ends, if |F'(c)| > M2 h (+ rounding bound);

otherwise the cell is halved. Each bracketed root is solved to rounding by a
safeguarded Newton iteration. Rounding is accounted for by the a-priori bound
64 ε |F|_abs, |F|_abs being F evaluated with every term's absolute value
(Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1), over the branch
and, for a cell that bound leaves undecided, at the cell's centre. A cell still
undecided at width π / 2^41 (36 halvings of the 16 initial cells: a double
root or two roots closer than that), or of a problem that reached
``policy.MAX_ROOT_CELLS`` cells (a root of multiplicity three or more), gives
its centre and ends as candidates.

Certified pruning drops the cells that cannot beat the best plan known so far:
T >= w m0 + hi_i(a_i(m0), min p_i·u) on a cell [m0, m1] for every region i that
holds the robot (:mod:`._pruning`), and g_k cannot be stationary where p_k·u
does not fall.

Angles are the paper's: clockwise from the robot's initial heading +y.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model._policy import MULTI_WORK_NUMBERS
from ._kernels import compiled, point_fn
from ._pruning import exit_bound, first_point_bound, lower_bound
from ._roots import CELLS as _CELLS
from ._roots import isolate_roots

__all__ = ["BRANCH_DIRECTIONS", "BRANCH_SIGNS", "best_turn"]

BRANCH_SIGNS = np.array([1.0, -1.0, 1.0, -1.0])
"""Sign of the turn α on each of the four branches."""
BRANCH_DIRECTIONS = np.array([1.0, 1.0, -1.0, -1.0])
"""Direction of the straight run on each branch: +1 forward, -1 backward."""

_HALF_PI = 0.5 * np.pi
_EPS = np.finfo(float).eps
# Offsets (multiples of 2^-52 rad) at which T is evaluated around an event: at a touch
# lo_j = hi_k T jumps, and its infimum is the limit from the side where the window opens.
_EVENT_OFFSETS = np.array([0.0, -4.0, 4.0, -64.0, 64.0, -1024.0, 1024.0, -16384.0, 16384.0]) * _EPS


class _Branches:
    """Coefficients of B_k(m) and C_k(m) for a chunk of states, every branch and region.

    B_k = b1 sin m + b2 cos m + b3 + b4 m (b1, b2 of shape (S, 4, N); b3, b4 (N,));
    C_k = |p_k|² - (r_k + κ_k m)², κ_k = V_k b / V_r.
    """

    def __init__(self, game: Any, P: np.ndarray) -> None:
        vr, b = float(game.evader_speed), float(game.half_axle)
        V, r = np.asarray(game.speeds, float), np.asarray(game.radii, float)
        self.w = b / vr
        self.A = (vr - V) * (vr + V)
        self.kappa = V * self.w
        self.r, self.V = r, V
        self.b3 = r * V
        self.b4 = V * self.kappa
        x, y = P[..., 0], P[..., 1]
        scale = vr * BRANCH_DIRECTIONS[None, :, None]
        self.b1 = scale * BRANCH_SIGNS[None, :, None] * x[:, None, :]
        self.b2 = scale * y[:, None, :]
        self.p2 = x * x + y * y
        self.x, self.y = x, y
        self.vr = vr

    def quadratics(self, s, q, k) -> dict[str, np.ndarray]:
        """Region k's coefficients for the problems (state s, branch q), flat arrays."""
        return {
            "b1": self.b1[s, q, k], "b2": self.b2[s, q, k], "b3": self.b3[k], "b4": self.b4[k],
            "kap": self.kappa[k], "r": self.r[k], "p2": self.p2[s, k], "A": self.A[k],
        }


def _stationary_fn(stat: dict[str, np.ndarray], w: float, absolute: bool, kern):
    """``fn(rows, m)`` -> (S_k, S_k') at m: the compiled loop if ``kern``, else numpy."""
    if kern is None:
        return lambda rows, m: _stationary(_take(stat, rows), w, m, absolute)
    return point_fn(kern, "stationary", (stat["b1"], stat["b2"], stat["p2"]) + tuple(
        float(stat[key]) for key in ("b3", "b4", "kap", "r", "A")) + (float(w), absolute))


def _resultant_fn(pair: dict[str, np.ndarray], absolute: bool, kern):
    """``fn(rows, m)`` -> (Res_jk, Res_jk') at m: the compiled loop if ``kern``, else numpy."""
    if kern is None:
        return lambda rows, m: _resultant(_take(pair, rows), m, absolute)
    return point_fn(kern, "resultant", tuple(
        pair[key] for key in ("b1", "b2", "p2", "d1", "d2", "dp2")) + tuple(
        float(pair[key]) for key in ("b3", "b4", "kap", "r", "A", "d3", "d4", "dr", "dk",
                                     "rk", "kapk", "dA")) + (absolute,))


def _take(problems: dict[str, np.ndarray], rows) -> dict[str, np.ndarray]:
    """The problems ``rows``: array entries gathered, scalar ones (a region's constants) kept."""
    return {key: value[rows] if np.ndim(value) else value for key, value in problems.items()}


def _jets(c: dict[str, np.ndarray], m, sin, cos, absolute=False):
    """(B, B', B'') and (C, C', C'') at m; with ``absolute`` every term's absolute value."""
    b1, b2, b3, b4, kap = c["b1"], c["b2"], c["b3"], c["b4"], c["kap"]
    a = c["r"] + kap * m
    if absolute:
        b1, b2 = np.abs(b1), np.abs(b2)
        return ((b1 * sin + b2 * cos + b3 + b4 * m, b1 * cos + b2 * sin + b4, b1 * sin + b2 * cos),
                (c["p2"] + a * a, 2 * a * kap, 2 * kap * kap))
    return ((b1 * sin + b2 * cos + b3 + b4 * m, b1 * cos - b2 * sin + b4, -b1 * sin - b2 * cos),
            (c["p2"] - a * a, -2 * a * kap, -2 * kap * kap))


def _majorants_B(c: dict[str, np.ndarray], vr: float):
    """Bounds of the absolute values of B and its first three derivatives on [0, π/2]."""
    h = vr * np.sqrt(c["p2"])
    return h + c["b3"] + c["b4"] * _HALF_PI, h + c["b4"], h, h


def _majorants_C(c: dict[str, np.ndarray]):
    """Bounds of the absolute values of C and its first two derivatives on [0, π/2]."""
    kap = c["kap"]
    amax = c["r"] + kap * _HALF_PI
    return c["p2"] + amax * amax, 2 * amax * kap, 2 * kap * kap  # p2 + a²: the abs evaluation


# -------------------------------------------------------------------- stationary points
def _stationary(c: dict[str, np.ndarray], w: float, m, absolute=False):
    """S_k = 4 D E² - D'² and its derivative at m (D = B² - A C, E = A b / V_r + B')."""
    sin, cos = np.sin(m), np.cos(m)
    (B0, B1, B2), (C0, C1, C2) = _jets(c, m, sin, cos, absolute)
    A = c["A"]
    sub = np.add if absolute else np.subtract
    D0 = sub(B0 * B0, A * C0)
    D1 = sub(2 * B0 * B1, A * C1)
    D2 = sub(2 * (B1 * B1 + B0 * B2), A * C2)
    E0 = w * A + B1
    E1 = B2
    F = sub(4 * D0 * E0 * E0, D1 * D1)
    F1 = sub(4 * D1 * E0 * E0 + 8 * D0 * E0 * E1, 2 * D1 * D2)
    if absolute:
        return np.abs(F), np.abs(F1)
    return F, F1


def _stationary_majorants(c: dict[str, np.ndarray], w: float, vr: float):
    """Bounds of S_k and S_k' (absolute-value evaluation) and of S_k'' over the branch."""
    mb0, mb1, mb2, mb3 = _majorants_B(c, vr)
    mc0, mc1, mc2 = _majorants_C(c)
    A = c["A"]
    md0 = mb0 * mb0 + A * mc0
    md1 = 2 * mb0 * mb1 + A * mc1
    md2 = 2 * (mb1 * mb1 + mb0 * mb2) + A * mc2
    md3 = 6 * mb1 * mb2 + 2 * mb0 * mb3
    me0, me1, me2 = w * A + mb1, mb2, mb3
    m0 = 4 * md0 * me0 * me0 + md1 * md1
    m1 = 4 * md1 * me0 * me0 + 8 * md0 * me0 * me1 + 2 * md1 * md2
    m2 = (4 * md2 * me0 * me0 + 16 * md1 * me0 * me1 + 8 * md0 * me1 * me1
          + 8 * md0 * me0 * me2 + 2 * md2 * md2 + 2 * md1 * md3)
    return m0, m1, m2


# -------------------------------------------------------------------- events
def _pair(cf: _Branches, s, q, j, k) -> dict[str, np.ndarray]:
    """Region j's coefficients and the differences k - j, for the problems (s, q)."""
    c = cf.quadratics(s, q, j)
    dx, dy = cf.x[s, k] - cf.x[s, j], cf.y[s, k] - cf.y[s, j]  # exact when close (Sterbenz)
    c.update(
        d1=(cf.vr * BRANCH_DIRECTIONS[q] * BRANCH_SIGNS[q]) * dx,
        d2=(cf.vr * BRANCH_DIRECTIONS[q]) * dy,
        d3=cf.b3[k] - cf.b3[j], d4=cf.b4[k] - cf.b4[j],
        dp2=dx * (cf.x[s, k] + cf.x[s, j]) + dy * (cf.y[s, k] + cf.y[s, j]),
        dr=cf.r[k] - cf.r[j], dk=cf.kappa[k] - cf.kappa[j],
        rk=cf.r[k], kapk=cf.kappa[k], dA=cf.A[j] - cf.A[k], hd=cf.vr * np.hypot(dx, dy),
    )
    return c


def _resultant(c: dict[str, np.ndarray], m, absolute=False):
    """Res_jk = P² - 4 Q R and its derivative at m (the resultant of f_j and f_k)."""
    sin, cos = np.sin(m), np.cos(m)
    (Bj0, Bj1, _), (Cj0, Cj1, _) = _jets(c, m, sin, cos, absolute)
    d1, d2, d3, d4, dp2, dk, dA = (c[key] for key in ("d1", "d2", "d3", "d4", "dp2", "dk", "dA"))
    da = c["dr"] + dk * m  # a_k - a_j
    aj = c["r"] + c["kap"] * m
    sa = c["rk"] + c["kapk"] * m + aj  # a_k + a_j
    if absolute:
        d1, d2, d3, d4, dp2, da, dk, dA = (
            np.abs(v) for v in (d1, d2, d3, d4, dp2, da, dk, dA))
        dB0, dB1 = d1 * sin + d2 * cos + d3 + d4 * m, d1 * cos + d2 * sin + d4
        dC0, dC1 = dp2 + da * sa, 2 * (da * c["kapk"] + aj * dk)
        sub = np.add
    else:
        dB0, dB1 = d1 * sin + d2 * cos + d3 + d4 * m, d1 * cos - d2 * sin + d4
        dC0, dC1 = dp2 - da * sa, -2 * (da * c["kapk"] + aj * dk)
        sub = np.subtract
    Aj = c["A"]
    P0, P1 = Aj * dC0 + dA * Cj0, Aj * dC1 + dA * Cj1
    Q0, Q1 = Aj * dB0 + dA * Bj0, Aj * dB1 + dA * Bj1
    R0 = sub(Bj0 * dC0, dB0 * Cj0)
    R1 = sub(Bj1 * dC0 + Bj0 * dC1, dB1 * Cj0 + dB0 * Cj1)
    F = sub(P0 * P0, 4 * Q0 * R0)
    F1 = sub(2 * P0 * P1, 4 * (Q1 * R0 + Q0 * R1))
    if absolute:
        return np.abs(F), np.abs(F1)
    return F, F1


def _resultant_majorants(c: dict[str, np.ndarray], vr: float):
    """Bounds of Res_jk and Res_jk' (absolute-value evaluation) and of Res_jk''."""
    mbj = _majorants_B(c, vr)
    mcj = _majorants_C(c)
    hd, d3, d4 = c["hd"], np.abs(c["d3"]), np.abs(c["d4"])
    mdb = (hd + d3 + d4 * _HALF_PI, hd + d4, hd)
    dk = np.abs(c["dk"])
    ak = c["rk"] + c["kapk"] * _HALF_PI
    aj = c["r"] + c["kap"] * _HALF_PI
    da = np.abs(c["dr"]) + dk * _HALF_PI
    mdc = (np.abs(c["dp2"]) + da * (ak + aj), 2 * (da * c["kapk"] + aj * dk),
           2 * np.abs(c["kapk"] ** 2 - c["kap"] ** 2))
    Aj, dA = c["A"], np.abs(c["dA"])
    mp = [Aj * mdc[i] + dA * mcj[i] for i in range(3)]
    mq = [Aj * mdb[i] + dA * mbj[i] for i in range(3)]
    mr0 = mbj[0] * mdc[0] + mdb[0] * mcj[0]
    mr1 = mbj[1] * mdc[0] + mbj[0] * mdc[1] + mdb[1] * mcj[0] + mdb[0] * mcj[1]
    mr2 = (mbj[2] * mdc[0] + 2 * mbj[1] * mdc[1] + mbj[0] * mdc[2]
           + mdb[2] * mcj[0] + 2 * mdb[1] * mcj[1] + mdb[0] * mcj[2])
    m0 = mp[0] * mp[0] + 4 * mq[0] * mr0
    m1 = 2 * mp[0] * mp[1] + 4 * (mq[1] * mr0 + mq[0] * mr1)
    m2 = (2 * mp[1] * mp[1] + 2 * mp[0] * mp[2]
          + 4 * (mq[2] * mr0 + 2 * mq[1] * mr1 + mq[0] * mr2))
    return m0, m1, m2


# -------------------------------------------------------------------- the optimum
def best_turn(game: Any, P: np.ndarray, evaluate, evaluate_grid,
              best: np.ndarray | None = None):
    """The plan of least escape time, over every turn and direction (docs/multi.md).

    Parameters
    ----------
    game : MultiGame
    P : ndarray, shape (S, N, 2)
        Reduced centres, m; the robot is inside some region.
    evaluate : callable
        ``evaluate(state, turn, direction)`` -> T, the plans' escape times
        (:func:`ddr_escape.multi.plan_times` on flat candidate lists).
    evaluate_grid : callable
        ``evaluate_grid(turns, directions)`` -> T of shape (S, K): the same turns
        for every state (plan_times on ``P``).
    best : ndarray, shape (S,), optional
        Times already achieved by known plans (e.g. the single-region seeds); cells
        whose certified lower bound exceeds them are pruned.

    Returns
    -------
    time, turn, direction : ndarray, shape (S,)
        The smallest T among the candidates: the ends of every branch, the
        stationary points of every region's exit time and the events (each event
        with T evaluated a few ulp to either side, to take the limit at a jump).
        ``time`` is inf where ``best`` was already at least as good.
    """
    S, N = P.shape[0], game.n_regions
    kern = compiled()
    cf = _Branches(game, P)
    held = cf.p2 <= cf.r * cf.r
    nq = len(BRANCH_SIGNS)
    time = np.full(S, np.inf)
    turn = np.zeros(S)
    direction = np.zeros(S)
    bar = np.full(S, np.inf) if best is None else np.asarray(best, float).copy()

    block = max(1024, MULTI_WORK_NUMBERS // (2 * N))  # candidates evaluated at once

    def offer(s_idx, q_idx, m):
        m = np.clip(m, 0.0, _HALF_PI)
        a, d = BRANCH_SIGNS[q_idx] * m, BRANCH_DIRECTIONS[q_idx]
        T = np.concatenate([evaluate(s_idx[i : i + block], a[i : i + block], d[i : i + block])
                            for i in range(0, s_idx.size, block)] or [np.zeros(0)])
        if kern is not None:  # one pass, the first smallest time per state (multi._kernels)
            kern["improve_many"](s_idx, T, a, np.asarray(d, dtype=float), time, turn,
                                 direction)
            np.minimum(bar, time, out=bar)
            return
        order = np.lexsort((T, s_idx))
        ordered = s_idx[order]
        first = np.ones(order.size, dtype=bool)
        first[1:] = ordered[1:] != ordered[:-1]
        pick = order[first]
        st = s_idx[pick]
        better = T[pick] < time[st]
        st, pick = st[better], pick[better]
        time[st], turn[st], direction[st] = T[pick], a[pick], d[pick]
        np.minimum(bar, time, out=bar)

    s_all = np.repeat(np.arange(S), nq)
    q_all = np.tile(np.arange(nq), S)
    # the ends of every branch, and the edges of the initial cells (for a good bar early)
    edges = np.linspace(0.0, _HALF_PI, _CELLS + 1)
    grid_turn = (BRANCH_SIGNS[:, None] * edges[::4]).ravel()
    grid_dir = np.repeat(BRANCH_DIRECTIONS, edges[::4].size)
    T = evaluate_grid(np.broadcast_to(grid_turn, (S, grid_turn.size)), grid_dir[None, :])
    k = np.argmin(T, axis=1)
    time[:], turn[:], direction[:] = T[np.arange(S), k], grid_turn[k], grid_dir[k]
    np.minimum(bar, time, out=bar)
    exits = exit_bound(cf, edges)  # (S, 4, N, cells)
    lb = lower_bound(cf, held, exits, edges) * (1 - 1e-12)  # (S, 4, cells), rounding margin

    def pruner(s_idx, q_idx):
        """Keep the initial cells whose lower bound does not exceed the best time yet."""
        return (lb[s_idx, q_idx] <= bar[s_idx, None]).ravel()

    # stationary points of every region's exit time (one problem per state, branch, region),
    # one region at a time: its constants (r_k, V_k, A_k, ...) are then scalars, not gathered
    keep_all = pruner(s_all, q_all)
    for k in range(N):
        stat = cf.quadratics(s_all, q_all, k)
        # g_k = τ + hi_k grows wherever p_k·u does not fall (hi_k grows with a_k and with
        # p_k·u): a stationary point needs d(p_k·u)/dm < 0 somewhere in the cell. That
        # derivative is a sinusoid with at most one zero on [0, π/2], so it is negative
        # somewhere in a cell if and only if it is at one of the cell's ends.
        slope = stat["b1"][:, None] * np.cos(edges) - stat["b2"][:, None] * np.sin(edges)
        margin = 1e-12 * cf.vr * np.sqrt(stat["p2"])[:, None]
        falling = np.minimum(slope[:, :-1], slope[:, 1:]) < margin
        # a stationary point of g_k only matters where k binds, and there T = g_k
        own = (cf.w * edges[:-1] + exits[s_all, q_all, k]) * (1 - 1e-12) <= bar[s_all, None]
        keep = keep_all & falling.ravel() & own.ravel()
        if not keep.any():
            continue
        rr, x, ur, ua, ub = isolate_roots(
            _stationary_fn(stat, cf.w, False, kern),
            _stationary_majorants(stat, cf.w, cf.vr), 0.0, _HALF_PI, keep=keep,
            fn_abs=_stationary_fn(stat, cf.w, True, kern),
        )
        offer(np.concatenate([s_all[rr]] + [s_all[ur]] * 3),
              np.concatenate([q_all[rr]] + [q_all[ur]] * 3),
              np.concatenate([x, ua, ub, 0.5 * (ua + ub)]))
    # events: an end of one interval meets an end of another (one problem per state, branch
    # and pair), one pair at a time
    n_off = _EVENT_OFFSETS.size
    first = first_point_bound(cf, edges) if N > 1 else None
    keep_all = pruner(s_all, q_all)
    for j in range(N):
        for k in range(j + 1, N):
            live = np.ones(S, dtype=bool)
            if game.regions[j] == game.regions[k]:  # identical regions: Res = 0, no event
                live = (cf.x[:, j] != cf.x[:, k]) | (cf.y[:, j] != cf.y[:, k])
            live = np.repeat(live, nq)
            s_idx, q_idx = s_all[live], q_all[live]
            # an event matters only at a common root σ_e <= σ*, so T there >= τ + σ_e, and
            # σ_e lies in both intervals (docs/multi.md, "Pruning")
            sigma = np.maximum(first[s_idx, q_idx, j], first[s_idx, q_idx, k])
            reach = (cf.w * edges[:-1] + sigma) * (1 - 1e-12) <= bar[s_idx, None]
            keep = keep_all.reshape(-1, _CELLS)[live].ravel() & reach.ravel()
            if not keep.any():
                continue
            pair = _pair(cf, s_idx, q_idx, j, k)
            rr, x, ur, ua, ub = isolate_roots(
                _resultant_fn(pair, False, kern),
                _resultant_majorants(pair, cf.vr), 0.0, _HALF_PI, keep=keep,
                fn_abs=_resultant_fn(pair, True, kern),
            )
            # offered pair by pair: the next pairs are pruned against the better bar, and
            # the candidate lists stay those of one pair
            offer(np.concatenate([np.repeat(s_idx[rr], n_off)] + [s_idx[ur]] * 3),
                  np.concatenate([np.repeat(q_idx[rr], n_off)] + [q_idx[ur]] * 3),
                  np.concatenate([(x[:, None] + _EVENT_OFFSETS).ravel(), ua, ub,
                                  0.5 * (ua + ub)]))
    return time, turn, direction
