"""Parameter sweeps, Section VI: the characterization tabulated over a grid of (ρ_v, ρ_l).

:func:`sweep` tabulates the region fractions (:mod:`ddr_escape.solution._regions`)
and the baselines (:mod:`ddr_escape.analysis._baselines`) over a grid of
(ρ_v, ρ_l), vectorised per game, optionally with a tqdm progress bar and on a
Dask cluster; :func:`write_csv` saves the table. The heatmaps are drawn by
:func:`ddr_escape.viz.sweep_figures`.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..model import _policy as policy
from ..model._atomic import atomic_write
from ..model._parameters import GameParameters as Game
from ..solution._regions import region_fractions, usable_fraction
from ._baselines import disk_samples, time_saved

__all__ = ["SWEEP_COLUMNS", "sweep", "write_csv"]

#: Columns of the table returned by :func:`sweep`, in order.
SWEEP_COLUMNS: tuple[str, ...] = (
    "rho_v",
    "rho_l",
    "rotation_fraction",
    "primary_fraction",
    "usable_fraction",
    "mean_value",
    "mean_saved_flee",
    "max_saved_flee",
    "mean_saved_straight",
    "max_saved_straight",
)

_SWEEP_DTYPE = np.dtype([(name, np.float64) for name in SWEEP_COLUMNS])


def _sweep_cell(rho_v: float, rho_l: float, n_states: int) -> tuple[float, ...]:
    """One row of the sweep table (see :data:`SWEEP_COLUMNS`)."""
    game = Game.from_ratios(rho_v, rho_l)
    frac = region_fractions(game)
    x, y = disk_samples(game, n_states)
    saved = time_saved(game, x, y)
    return (
        float(rho_v),
        float(rho_l),
        frac["rotation"],
        frac["primary"],
        usable_fraction(game),
        float(np.mean(saved["value"])),
        float(np.mean(saved["flee"])),
        float(np.max(saved["flee"])),
        float(np.mean(saved["straight"])),
        float(np.max(saved["straight"])),
    )


def _sweep_row(rho_v: float, rho_l_values: Sequence[float], n_states: int) -> list[tuple]:
    """All cells of one ρ_v row of the grid: the unit of work sent to a Dask worker."""
    return [_sweep_cell(rho_v, rl, n_states) for rl in rho_l_values]


def _progress_bar(total: int, enabled: bool | None, work: float) -> Any:
    """A tqdm bar, or None (disabled, not installed, or short work in auto mode)."""
    if enabled is False or (enabled is None and work < 1e7):
        return None
    try:
        from tqdm.auto import tqdm  # deferred: the optional progress extra
    except ImportError:
        return None
    return tqdm(total=total, desc="sweep", unit="row")


def sweep(
    rho_v_values: Iterable[float],
    rho_l_values: Iterable[float],
    *,
    n_states: int = 20_000,
    progress: bool | None = None,
    client: Any = None,
) -> np.ndarray:
    """Tabulate the characterization over a grid of (ρ_v, ρ_l).

    Every game is ``Game.from_ratios(rho_v, rho_l)`` (V_r^max = 1 m/s, b = 1 m,
    so times are in units of b / V_r^max). For each: the exact region fractions
    (:func:`region_fractions`), the usable fraction of the circle
    (:func:`usable_fraction`), and over ``n_states`` equal-area states of the disk
    (:func:`disk_samples`) the mean value and the mean and max time saved by
    optimal play over :func:`~ddr_escape.analysis.flee_time` and
    :func:`~ddr_escape.analysis.straight_time` (closed forms
    against the pursuer's best response; see those functions). The max is over
    the samples, so it slightly underestimates the supremum.

    Parameters
    ----------
    rho_v_values : iterable of float
        ρ_v values, each in [0, 1).
    rho_l_values : iterable of float
        ρ_l values, each > 1.
    n_states : int
        Sample states per game (default 20 000; about 0.03 s per game).
    progress : bool or None
        Show a tqdm progress bar over the ρ_v rows (tqdm is optional: the
        ``progress`` extra; without it nothing is shown). None (default) shows it
        when the sweep is long (more than 1e7 states in all, about 15 s).
    client : dask.distributed.Client, optional
        If given, each ρ_v row of the grid is computed by a task on the cluster
        (the ``distributed`` extra). The result is the same as the local run.

    Returns
    -------
    ndarray
        Structured array with fields :data:`SWEEP_COLUMNS` (float64), one row per
        (ρ_v, ρ_l), ρ_v major, in the order given. Columns: ``rho_v``, ``rho_l``;
        ``rotation_fraction``, ``primary_fraction`` (of the disk's area);
        ``usable_fraction`` (of the circle); ``mean_value`` (s); ``mean_saved_flee``,
        ``max_saved_flee``, ``mean_saved_straight``, ``max_saved_straight`` (s).
        Save it with :func:`write_csv`.

    Raises
    ------
    ValueError
        If a ratio is out of range, a grid is empty, or the sweep is larger than
        :data:`~ddr_escape.model._policy.MAX_SWEEP_GAMES` games or
        :data:`~ddr_escape.model._policy.MAX_SWEEP_STATES` states in all.
    """
    rvs = [float(v) for v in rho_v_values]
    rls = [float(v) for v in rho_l_values]
    if not rvs or not rls:
        raise ValueError("rho_v_values and rho_l_values must not be empty")
    # validate every ratio before any work (each game pairs one of each)
    for rv in rvs:
        Game.from_ratios(rv, rls[0])
    for rl in rls:
        Game.from_ratios(rvs[0], rl)
    n_states = int(n_states)
    if n_states < 2:
        raise ValueError(f"n_states must be >= 2, got {n_states!r}")
    games = len(rvs) * len(rls)
    if games > policy.MAX_SWEEP_GAMES:
        raise ValueError(f"rho_v_values and rho_l_values: at most {policy.MAX_SWEEP_GAMES} games "
                         f"(values of rho_v times values of rho_l), got {len(rvs)} x {len(rls)}")
    if games * n_states > policy.MAX_SWEEP_STATES:
        raise ValueError(f"n_states: at most {policy.MAX_SWEEP_STATES} states in all (games "
                         f"times n_states), got {games} x {n_states}")
    bar = _progress_bar(len(rvs), progress, float(len(rvs) * len(rls) * n_states))
    rows: list[list[tuple]] = [[] for _ in rvs]
    try:
        if client is None:
            for i, rv in enumerate(rvs):
                rows[i] = _sweep_row(rv, rls, n_states)
                if bar is not None:
                    bar.update(1)
        else:
            from dask.distributed import as_completed  # deferred: the distributed extra

            futures = client.map(_sweep_row, rvs, rho_l_values=rls, n_states=n_states, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in as_completed(futures):
                rows[index[fut.key]] = fut.result()
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return np.array([cell for row in rows for cell in row], dtype=_SWEEP_DTYPE)


def write_csv(table: np.ndarray, path: str | Path) -> Path:
    """Write a :func:`sweep` table (or any structured array) to CSV with a header row.

    Floats are written with ``repr`` precision, so reading back gives the same
    numbers. Returns the path.
    """
    path = Path(path)
    names = table.dtype.names
    if names is None:
        raise ValueError("table must be a structured array (as returned by sweep)")
    with atomic_write(path, newline="") as fh:  # whole or not at all
        writer = csv.writer(fh)
        writer.writerow(names)
        for row in table:
            writer.writerow([repr(float(row[n])) for n in names])
    return path
