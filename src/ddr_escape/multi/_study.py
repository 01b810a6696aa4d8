"""Tables of the several-regions game from seeded random starts (docs/multi.md).

* :func:`strategy_table`: mean escape time of each (evader, regions) pair;
* :func:`gap_table`: the gap between the certified bounds;
* :func:`cooperation_table`: what the cooperative heuristic gains over independent
  play against the replanned plan, by separation of the regions and ρ_v.

Every row is reproducible from its seed. The plays use the exact simulator of
:mod:`ddr_escape.multi._simulator`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._game import MultiGame
from ._simulator import play
from ._strategies import HJIGradientPursuers, HJIGreedyEvader

__all__ = ["cooperation_table", "gap_table", "random_starts", "strategy_table"]


def random_starts(game: MultiGame, count: int, seed: int, spread: float = 1.2) -> np.ndarray:
    """``count`` reduced states (count, N, 2) with the robot inside at least one region.

    Every centre is uniform in the square [-spread r_i, spread r_i]^2 (m); states
    where the robot is outside every region are redrawn.
    """
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        c = rng.uniform(-1.0, 1.0, (4 * count, game.n_regions, 2)) * (spread * game.radii)[
            :, None
        ]
        held = (np.linalg.norm(c, axis=-1) < game.radii).any(axis=-1)
        out.extend(c[held])
    return np.array(out[:count])


def _mean(values: list[float]) -> tuple[float, int]:
    """Mean of the finite values and how many were not finite (no escape by the horizon)."""
    arr = np.array(values)
    ok = np.isfinite(arr)
    return (float(arr[ok].mean()) if ok.any() else math.nan), int((~ok).sum())


def strategy_table(
    game: MultiGame,
    count: int = 12,
    seed: int = 0,
    *,
    hji: Any = None,
    control_period: float = 0.05,
) -> list[dict[str, object]]:
    """Mean escape time (s) of every pair of strategies over seeded random starts.

    Evaders: ``plan`` and ``straight`` (and ``hji``-greedy with a stored N = 2
    solution ``hji``, an :class:`~ddr_escape.multi._hji.HJIValue`); regions:
    ``independent``, ``guard``, ``chase``, ``stationary`` (and ``hji``). The
    horizon is the upper bound + 10 s; plays that have not ended by then are
    counted in ``no escape``.
    """
    starts = random_starts(game, count, seed)
    lower, upper = game.bounds(starts)
    evaders: dict[str, Any] = {"plan": "plan", "straight": "straight"}
    regions: dict[str, Any] = {n: n for n in ("independent", "guard", "chase", "stationary")}
    if hji is not None:
        evaders["hji"] = lambda: HJIGreedyEvader(game, hji)
        regions["hji"] = lambda: HJIGradientPursuers(game, hji)
    rows = []
    for ev_name, ev in evaders.items():
        for pu_name, pu in regions.items():
            times = []
            for c, up in zip(starts, upper, strict=True):
                r = play(game, c, evader=ev() if callable(ev) else ev,
                         pursuers=pu() if callable(pu) else pu,
                         control_period=control_period, max_time=float(up) + 10.0)
                times.append(r.escape_time)
            mean, missing = _mean(times)
            rows.append({"evader": ev_name, "regions": pu_name, "mean escape (s)": mean,
                         "no escape": missing})
    rows.append({"evader": "(bounds)", "regions": "lower / upper",
                 "mean escape (s)": f"{lower.mean():.4g} / {upper.mean():.4g}", "no escape": ""})
    return rows


def gap_table(games: dict[str, MultiGame], count: int = 20000, seed: int = 0):
    """The bound gap upper - lower over seeded random starts, for each game."""
    rows = []
    for name, game in games.items():
        starts = random_starts(game, count, seed)
        lower, upper = game.bounds(starts)
        gap = upper - lower
        rows.append({
            "game": name,
            "exact (gap <= 1e-12 s)": f"{np.mean(gap <= 1e-12):.3f}",
            "mean gap (s)": float(gap.mean()),
            "max gap (s)": float(gap.max()),
            "mean gap / lower": float(np.mean(gap / lower)),
        })
    return rows


def cooperation_table(
    separations: tuple[float, ...] = (0.5, 1.5, 2.5),
    rho_vs: tuple[float, ...] = (0.2, 0.5, 0.8),
    count: int = 6,
    seed: int = 0,
    *,
    radius: float = 2.0,
    control_period: float = 0.1,
) -> list[dict[str, object]]:
    """Cooperation's gain: escape time against ``guard`` minus against ``independent``.

    Two identical regions (speed ρ_v, radius ``radius`` m; V_r = b = 1) with
    centres ``separation`` m apart, their midpoint uniform in the unit disc
    around the robot and the pair at a uniform angle (seeded). The evader is the
    replanned plan. Also the mean bound gap, the room cooperation has at most.
    """
    rows = []
    for rho_v in rho_vs:
        game = MultiGame(1.0, 1.0, [(rho_v, radius), (rho_v, radius)])
        for d in separations:
            rng = np.random.default_rng(seed)
            r = np.sqrt(rng.uniform(0, 1, count))
            a = rng.uniform(0, 2 * np.pi, count)
            phi = rng.uniform(0, np.pi, count)
            mid = np.stack([r * np.sin(a), r * np.cos(a)], -1)
            off = 0.5 * d * np.stack([np.cos(phi), np.sin(phi)], -1)
            starts = np.stack([mid + off, mid - off], axis=1)
            lower, upper = game.bounds(starts)
            gains, ind, coop = [], [], []
            for c, up in zip(starts, upper, strict=True):
                t_ind = play(game, c, evader="plan", pursuers="independent",
                             control_period=control_period, max_time=float(up) + 10).escape_time
                t_coop = play(game, c, evader="plan", pursuers="guard",
                              control_period=control_period, max_time=float(up) + 10).escape_time
                ind.append(t_ind)
                coop.append(t_coop)
                gains.append(t_coop - t_ind)
            rows.append({
                "rho_v": rho_v, "separation (m)": d,
                "independent (s)": float(np.mean(ind)), "guard (s)": float(np.mean(coop)),
                "gain (s)": float(np.mean(gains)), "max gain (s)": float(np.max(gains)),
                "bound gap (s)": float(np.mean(upper - lower)),
            })
    return rows
