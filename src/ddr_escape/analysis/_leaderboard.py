"""The regret leaderboard: a policy's exact regret over seeded starts, by start region.

:func:`evaluate_policy` plays one episode per seed of an environment of
:mod:`ddr_escape.envs` (any Gymnasium-style environment whose ``info`` carries the
keys of :class:`ddr_escape.envs.EscapeEnv`: ``optimal_time`` and ``region`` at
reset, ``time`` at every step and ``regret`` at the end), the episodes stepped in
lockstep so that a policy sees all the live observations at once (one forward
pass of a neural network per step, not one per episode). :func:`summarize` turns
the episodes into the leaderboard's rows: the number of starts, the mean and the
95th percentile of the regret (escape time - V(s_0), s) and the number of
episodes not escaped within the horizon, for all starts and by start region
(primary, rotation). :func:`leaderboard_table` writes rows as Markdown.

An episode not escaped within the horizon (truncated) has no escape time. It
counts with ``time - optimal_time`` = horizon - V(s_0), a lower bound of its
regret; the mean and the percentile of a group with such an episode are then
lower bounds too (both are non-decreasing in every entry), and the table prints
them as ">= value".

This module imports neither gymnasium nor the environments: it relies only on
the environment's methods ``reset(seed=...)`` and ``step(action)`` and on the
``info`` keys above.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._tables import format_table

__all__ = [
    "Episodes",
    "PERCENTILE",
    "evaluate_policy",
    "leaderboard_table",
    "summarize",
]

PERCENTILE = 95.0
"""The percentile of the leaderboard's second column (numpy's linear interpolation)."""

REGION_ROWS: tuple[str, ...] = ("primary", "rotation")
"""The start regions that get a row of their own (the other regions have measure zero)."""


@dataclass(frozen=True)
class Episodes:
    """One evaluation: one episode per seed, arrays indexed like ``seeds``.

    Attributes
    ----------
    seeds : ndarray of int
        The seeds passed to ``reset``.
    region : ndarray of str
        ``info["region"]`` at reset: the region of the start.
    optimal_time : ndarray of float
        V(s_0), s.
    time : ndarray of float
        The time at the end of the episode, s: the escape time if escaped, the
        horizon if not.
    escaped : ndarray of bool
        Whether the episode ended by escaping (``terminated``), not by the horizon.
    regret : ndarray of float
        Escape time - V(s_0), s, if escaped; ``time - optimal_time`` (a lower bound
        of the regret) if not.
    """

    seeds: np.ndarray
    region: np.ndarray
    optimal_time: np.ndarray
    time: np.ndarray
    escaped: np.ndarray
    regret: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.seeds)
        for name in ("region", "optimal_time", "time", "escaped", "regret"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"Episodes.{name} must have one entry per seed ({n}), "
                                 f"got {len(getattr(self, name))}")
        if not np.all(np.isfinite(self.regret)):
            raise ValueError("Episodes.regret must be finite (a truncated episode counts with "
                             "time - optimal_time)")


def evaluate_policy(make_env: Callable[[], Any], policy: Callable[..., Any],
                    seeds: Iterable[int], *, max_steps: int = 1_000_000) -> Episodes:
    """Play one episode per seed and record its exact regret.

    Parameters
    ----------
    make_env : callable
        ``make_env()`` returns a new environment (called once per seed), e.g.
        ``lambda: EscapeEnv(observation="normalized", max_episode_time=30.0)``.
    policy : callable
        ``policy(observations, infos)``: observations of the live episodes
        stacked along a first axis of length n, with their latest ``info``
        dicts; returns n actions (array-like, first axis n). A Stable-Baselines3
        model is ``lambda obs, infos: model.predict(obs, deterministic=True)[0]``;
        the optimal action is ``lambda obs, infos: [i["optimal_action"] for i in infos]``.
    seeds : iterable of int
        One episode per seed, started by ``reset(seed=seed)``.
    max_steps : int
        A limit on the steps of one episode, beyond the environment's own horizon
        (which ends every episode first); reaching it raises ``RuntimeError``.

    Returns
    -------
    Episodes
    """
    seeds = np.array([int(s) for s in seeds], dtype=np.int64)
    if seeds.size == 0:
        raise ValueError("seeds must hold at least one seed")
    if not (isinstance(max_steps, int) and max_steps > 0):
        raise ValueError(f"max_steps must be an int > 0, got {max_steps!r}")
    n = seeds.size
    envs = [make_env() for _ in range(n)]
    obs, infos = [], []
    for env, seed in zip(envs, seeds, strict=True):
        o, info = env.reset(seed=int(seed))
        obs.append(o)
        infos.append(info)
    region = np.array([str(info["region"]) for info in infos])
    optimal_time = np.array([float(info["optimal_time"]) for info in infos])
    time = np.full(n, math.nan)
    escaped = np.zeros(n, dtype=bool)
    regret = np.full(n, math.nan)
    live = list(range(n))
    for _ in range(max_steps):
        if not live:
            break
        actions = policy(np.stack([obs[i] for i in live]), [infos[i] for i in live])
        if len(actions) != len(live):
            raise ValueError(f"the policy must return one action per observation "
                             f"({len(live)}), got {len(actions)}")
        still = []
        for i, action in zip(live, actions, strict=True):
            obs[i], _, terminated, truncated, infos[i] = envs[i].step(action)
            if terminated or truncated:
                time[i] = float(infos[i]["time"])
                escaped[i] = bool(terminated)
                regret[i] = (float(infos[i]["regret"]) if terminated
                             else time[i] - optimal_time[i])
            else:
                still.append(i)
        live = still
    else:
        if live:
            raise RuntimeError(f"{len(live)} episodes still running after max_steps = "
                               f"{max_steps} steps")
    for env in envs:
        env.close()
    return Episodes(seeds, region, optimal_time, time, escaped, regret)


def summarize(episodes: Episodes, *, regions: Sequence[str] = REGION_ROWS,
              **labels: object) -> list[dict[str, object]]:
    """The leaderboard's rows of one evaluation: all starts, then one row per region.

    Parameters
    ----------
    episodes : Episodes
    regions : sequence of str
        The start regions with a row of their own (default primary, rotation); a
        region without starts gets a row with 0 starts and NaN statistics.
    **labels
        Columns put first in every row (e.g. ``algorithm="PPO", seed=0``).

    Returns
    -------
    list of dict
        Keys: the labels, then ``"start region"``, ``"starts"``, ``"mean regret (s)"``,
        ``"p95 regret (s)"``, ``"not escaped"`` and ``"lower bound"`` (whether some
        episode of the group was not escaped, so that the two statistics are lower
        bounds).
    """
    rows = []
    for name in ("all", *regions):
        mask = (np.ones(len(episodes.seeds), dtype=bool) if name == "all"
                else episodes.region == name)
        r = episodes.regret[mask]
        failures = int((~episodes.escaped[mask]).sum())
        rows.append({
            **labels,
            "start region": name,
            "starts": int(mask.sum()),
            "mean regret (s)": float(r.mean()) if r.size else math.nan,
            "p95 regret (s)": float(np.percentile(r, PERCENTILE)) if r.size else math.nan,
            "not escaped": failures,
            "lower bound": failures > 0,
        })
    return rows


def leaderboard_table(rows: Sequence[Mapping[str, object]], *, digits: int = 4) -> str:
    """Rows of :func:`summarize` as a Markdown table.

    The statistics are printed with ``digits`` decimals (a value that rounds to zero as
    "0.0000", whatever its sign), prefixed with ">= " when
    the row's ``"lower bound"`` is true; the ``"lower bound"`` column itself is
    left out.
    """
    out = []
    for row in rows:
        bound = bool(row.get("lower bound", False))
        shown = {}
        for key, value in row.items():
            if key == "lower bound":
                continue
            if key in ("mean regret (s)", "p95 regret (s)"):
                v = float(value)  # type: ignore[arg-type]
                # + 0.0 after rounding: a rounding error below the last digit (-4e-15) is 0
                value = ("n/a" if math.isnan(v)
                         else f"{'>= ' if bound else ''}{round(v, digits) + 0.0:.{digits}f}")
            shown[key] = value
        out.append(shown)
    return format_table(out, markdown=True)
