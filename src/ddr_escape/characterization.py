"""Characterization of the solution, Section VI: region sizes, baselines and sweeps.

The paper's Section VI describes how the partition of the reduced space into the
primary region (blue) and the rotation region (golden) changes with the speed
ratio ρ_v = V_d^max / V_r^max and the size ratio ρ_l = r_d / b (Figs. 2-3). This
module makes that quantitative:

* :func:`rotation_lobe` and :func:`region_polygons` build the two regions as
  polygons from the exact geometry: the transition surface (the switch points of
  eq. 18 at τ_s of eq. 20), the x-axis (the dispersal surface) and arcs of the
  terminal circle (eq. 4);
* :func:`region_fractions` integrates the area of the rotation region by Green's
  theorem along that exact boundary (adaptive quadrature along the transition
  curve in closed form, exact on the arc and the axis);
* :func:`straight_time` and :func:`flee_time` are the closed-form escape times of
  two simple evader strategies against the pursuer's best response, and
  :func:`time_saved` compares them with the value V of optimal play;
* :func:`sweep` tabulates all of that over a grid of (ρ_v, ρ_l), vectorised per
  game, optionally with a tqdm progress bar and on a Dask cluster;
  :func:`write_csv` saves the table and :func:`sweep_figures` draws heatmaps.

Geometry used (the quadrant x >= 0, y >= 0; the rest by the two mirror
symmetries). The terminal angles s in (s_c, s_d) of
:func:`ddr_escape.value.rotation_range` are the ones whose trajectories switch
to a rotation in place inside the disk. Their switch points, with
τ_s = b cos s / (V_r sin s) in eq. (18), are

    x_s(s) = r_d sin s + ρ_v b cos s,
    y_s(s) = r_d cos s - b cot s (1 - ρ_v cos s),

a curve from the x-axis (s = s_c) to the circle (s = s_d). The rotation region
is bounded by that curve, the arc of the circle from its end down to (r_d, 0),
and the x-axis back to the curve's foot. (Its rotation trajectories end on the
x-axis or leave the disk through that arc, which is not usable.) The primary
region is the rest of the disk.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.integrate import quad

from ._validation import as_real_array, broadcast
from .construction import switch_state, switch_state_derivative
from .game import Game
from .value import rotation_range, value

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

__all__ = [
    "SWEEP_COLUMNS",
    "disk_samples",
    "flee_time",
    "region_fractions",
    "region_polygons",
    "rotation_area",
    "rotation_lobe",
    "straight_time",
    "sweep",
    "sweep_figures",
    "time_saved",
    "usable_fraction",
    "write_csv",
]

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


# ---------------------------------------------------------------------- geometry


def _spaced(lo: float, hi: float, n: int) -> np.ndarray:
    """n points from lo to hi, clustered at both ends (Chebyshev-Lobatto spacing)."""
    t = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, n))
    return lo + (hi - lo) * t


def rotation_lobe(game: Game, n: int = 400) -> tuple[np.ndarray, np.ndarray] | None:
    """The rotation region in the quadrant x >= 0, y >= 0 as a closed polygon, m.

    The boundary is traversed foot of the transition surface -> transition
    surface (s from s_c to s_d, :func:`ddr_escape.construction.switch_state`) -> arc of the terminal
    circle down to (r_d, 0) -> x-axis back to the foot. The polygon is not
    repeated at its end.

    Parameters
    ----------
    game : Game
    n : int
        Points on the transition curve (the arc gets a proportional number).

    Returns
    -------
    (x, y) or None
        Vertex arrays, m; ``None`` if no trajectory rotates (s_c == s_d).
    """
    n = int(n)
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        return None
    s = _spaced(s_c, s_d, n)
    x, y = switch_state(game, s)
    y[0] = 0.0  # the foot lies on the x-axis (y_s(s_c) = 0 up to rounding)
    # arc of the circle from the curve's end (clockwise angle β_d) to β = π/2
    rd = game.detection_radius
    beta_d = math.atan2(x[-1], y[-1])
    m = max(2, int(math.ceil(n * (np.pi / 2 - beta_d) / (np.pi / 2))))
    beta = np.linspace(beta_d, np.pi / 2, m)[1:]
    xa, ya = rd * np.sin(beta), rd * np.cos(beta)
    ya[-1] = 0.0
    return np.concatenate([x, xa]), np.concatenate([y, ya])


def region_polygons(game: Game, n: int = 400) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """The primary and rotation regions of the whole disk as filled polygons, m.

    Parameters
    ----------
    game : Game
    n : int
        Points per quarter of the transition surface.

    Returns
    -------
    dict
        ``"rotation"``: two polygons (the lobes about the positive and the
        negative x-axis, each the union of two mirrored :func:`rotation_lobe`);
        ``"primary"``: one simple polygon, the disk minus both lobes (the whole
        disk if nothing rotates). Each polygon is a pair of vertex arrays (x, y),
        closed implicitly.
    """
    rd = game.detection_radius
    lobe = rotation_lobe(game, n)
    if lobe is None:
        t = np.linspace(0.0, 2 * np.pi, 4 * int(n), endpoint=False)
        return {"primary": [(rd * np.sin(t), rd * np.cos(t))], "rotation": []}
    s_c, s_d = rotation_range(game)
    s = _spaced(s_c, s_d, int(n))
    cx, cy = switch_state(game, s)  # Q1 transition curve, foot -> circle
    cy[0] = 0.0
    lx, ly = lobe
    # Right lobe: Q1 lobe boundary (foot -> curve -> arc -> (r_d, 0)) then the
    # mirror of the arc and curve below the axis back to the foot.
    arc_x, arc_y = lx[cx.size :], ly[cx.size :]  # arc without its first point, ends at (r_d, 0)
    right_x = np.concatenate([cx, arc_x, arc_x[-2::-1], cx[:0:-1]])
    right_y = np.concatenate([cy, arc_y, -arc_y[-2::-1], -cy[:0:-1]])
    rotation = [(right_x, right_y), (-right_x, right_y)]
    # Primary: from the Q1 circle point counter-clockwise over the top, down the
    # Q2 curve to its foot, the Q3 curve to the circle, under the bottom, up the
    # Q4 curve and the Q1 curve back. In clockwise angles β from +y:
    beta_d = math.atan2(cx[-1], cy[-1])
    m = max(2, int(math.ceil(2 * int(n) * beta_d / (np.pi / 2))))
    top = np.linspace(beta_d, -beta_d, m)[1:-1]  # over +y (β through 0)
    bottom = np.linspace(np.pi + beta_d, np.pi - beta_d, m)[1:-1]  # under -y (β through π)
    px = np.concatenate(
        [
            [cx[-1]],
            rd * np.sin(top),
            -cx[::-1],  # Q2 curve circle -> foot
            -cx[1:],  # Q3 curve foot -> circle
            rd * np.sin(bottom),
            cx[::-1],  # Q4 curve circle -> foot
            cx[1:-1],  # Q1 curve foot -> (just before) circle
        ]
    )
    py = np.concatenate(
        [
            [cy[-1]],
            rd * np.cos(top),
            cy[::-1],
            -cy[1:],
            rd * np.cos(bottom),
            -cy[::-1],
            cy[1:-1],
        ]
    )
    return {"primary": [(px, py)], "rotation": rotation}


def rotation_area(game: Game) -> float:
    """Area of the rotation region in the quadrant x >= 0, y >= 0, m².

    Green's theorem, A = |½ ∮ (x dy - y dx)|, along the boundary of
    :func:`rotation_lobe`: adaptive Gauss-Kronrod quadrature on the transition
    curve, whose derivative is in closed form
    (:func:`ddr_escape.construction.switch_state_derivative`), plus
    the exact contribution ½ r_d² Δθ of the circular arc; the x-axis adds 0.
    The relative error is about 1e-12.
    """
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        return 0.0

    def integrand(s: float) -> float:
        x, y = switch_state(game, s)
        dx, dy = switch_state_derivative(game, s)
        return 0.5 * (float(x) * dy - float(y) * dx)

    curve, _ = quad(integrand, s_c, s_d, epsabs=0.0, epsrel=1e-12, limit=200)
    xd, yd = switch_state(game, s_d)
    theta_d = math.atan2(max(float(yd), 0.0), float(xd))  # counter-clockwise from +x
    arc = -0.5 * game.detection_radius**2 * theta_d  # from θ_d down to 0
    return abs(curve + arc)


def region_fractions(game: Game) -> dict[str, float]:
    """Fractions of the disk x² + y² < r_d² covered by each region (Figs. 2-3).

    Parameters
    ----------
    game : Game

    Returns
    -------
    dict
        ``{"rotation": a, "primary": 1 - a}`` with a = 4 A / (π r_d²) and A the
        exact area of one quarter of the rotation region (:func:`rotation_area`).
        The transition and dispersal surfaces have zero area. Dimensionless; exact
        to about 1e-12.

    Examples
    --------
    >>> from ddr_escape import Game
    >>> round(region_fractions(Game.from_ratios(0.0, 4.0))["rotation"], 4)
    0.3366
    """
    a = 4.0 * rotation_area(game) / (np.pi * game.detection_radius**2)
    a = min(max(a, 0.0), 1.0)
    return {"rotation": a, "primary": 1.0 - a}


def usable_fraction(game: Game) -> float:
    """Fraction of the terminal circle that is usable part, eq. (7): 2 arccos(ρ_v) / π."""
    return 2.0 * math.acos(game.rho_v) / math.pi


# ---------------------------------------------------------------------- baselines


def straight_time(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """Escape time, s, of the evader that translates straight along its heading.

    The evader drives at full speed V_r^max along its current heading: backward
    if the centre of the region is ahead (y > 0), forward if it is behind (y < 0;
    either at y = 0). The time is that of the pursuer's *best response* to this
    open-loop path: the largest exit time any admissible pursuer can force. For a
    straight evader path e(t) the pursuer cannot do better than the distance
    |e(t) - p_0| - V_d t from its start p_0, and heading straight at the exit
    point achieves it (the distance is convex in t), so T is the positive root of

        (V_r² - V_d²) T² + 2 (V_r |y| - r_d V_d) T + (x² + y² - r_d²) = 0,

    the same quadratic as the primary solution (eq. 18): in the primary region
    this strategy is optimal and T = V.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; broadcast. 0 outside the disk; NaN for non-finite input.

    Returns
    -------
    ndarray
        T, s.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    a = vr * vr - vd * vd
    with np.errstate(invalid="ignore"):
        r = np.hypot(x, y)
        half_b = vr * np.abs(y) - rd * vd
        c = (r - rd) * (r + rd)
        disc = np.sqrt(np.maximum(half_b * half_b - a * c, 0.0))
        with np.errstate(divide="ignore"):
            t = np.where(half_b > 0, -c / (half_b + disc), (disc - half_b) / a)
        t = np.where(r >= rd, 0.0, np.maximum(t, 0.0))
    return np.where(np.isfinite(x) & np.isfinite(y), t, np.nan)


def flee_time(game: Game, x: ArrayLike, y: ArrayLike, *, allow_reverse: bool = False) -> np.ndarray:
    """Escape time, s, of the evader that turns its back on the centre and flees.

    The evader rotates in place at full rate V_r^max / b, the shorter way, until
    the region's centre is straight behind it (angle α = π - |β| with
    β = atan2(x, y) the centre's bearing clockwise from the heading, so for
    t_r = α b / V_r), then drives forward at V_r^max. With ``allow_reverse`` it
    instead turns by the smaller of α and π - α, until the centre is straight
    behind or straight ahead, and drives away forward or backward.

    The time is that of the pursuer's *best response* to this open-loop path.
    The evader then moves on the ray from the centre's start p_0 through its own
    start, so the problem is one-dimensional: with q(t) the centre's progress
    along that ray (|q̇| <= V_d), the gap is g(t) = r + V_r (t - t_r)^+ - q(t) and
    the game ends when |g| reaches r_d. The best response runs along the ray at
    full speed; during the rotation it may pass the evader but not by r_d or
    more, so at the end of the rotation the gap is g_r = r - min(V_d t_r, r + r_d)
    and

        T = t_r + (r_d - g_r) / (V_r - V_d),

    which is (r_d - r + V_r t_r) / (V_r - V_d) unless the centre could pass the
    evader by r_d during the rotation (then it stops just short of that; T is the
    supremum). If r = 0 the evader flees at once: T = r_d / (V_r - V_d).

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; broadcast. 0 outside the disk; NaN for non-finite input.
    allow_reverse : bool
        Whether the evader may flee backward (see above). Default False.

    Returns
    -------
    ndarray
        T, s.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    vr, vd, rd, b = (
        game.evader_speed,
        game.pursuer_speed,
        game.detection_radius,
        game.half_axle,
    )
    with np.errstate(invalid="ignore"):
        r = np.hypot(x, y)
        alpha = np.pi - np.abs(np.arctan2(x, y))
        if allow_reverse:
            alpha = np.minimum(alpha, np.pi - alpha)
        alpha = np.where(r > 0, alpha, 0.0)
        t_r = alpha * b / vr
        gap = r - np.minimum(vd * t_r, r + rd)
        t = t_r + (rd - gap) / (vr - vd)
        t = np.where(r >= rd, 0.0, t)
    return np.where(np.isfinite(x) & np.isfinite(y), t, np.nan)


def time_saved(game: Game, x: ArrayLike, y: ArrayLike) -> dict[str, np.ndarray]:
    """Time saved by optimal play over the baselines, s, at reduced states (x, y) in m.

    Returns
    -------
    dict
        ``"value"``: V(x, y); ``"flee"``: :func:`flee_time` - V;
        ``"straight"``: :func:`straight_time` - V. Both differences are >= 0: the
        baselines' times are against the pursuer's best response, which is at
        least what the optimal pursuer guarantees against any evader, V.
    """
    v = value(game, x, y)
    return {
        "value": v,
        "flee": flee_time(game, x, y) - v,
        "straight": straight_time(game, x, y) - v,
    }


def disk_samples(game: Game, n_states: int) -> tuple[np.ndarray, np.ndarray]:
    """Equal-area midpoint samples of the half-disk x >= 0, about n_states of them.

    The half-disk is cut into n_r rings of equal area (uniform in r²) and n_β
    sectors (uniform in β, the clockwise angle from +y, over [0, π]), with
    n_β ≈ 2 n_r; each cell contributes its midpoint. Every sample stands for the
    same area, so plain means over them are area means over the disk (all the
    quantities used here are mirror symmetric in x). Deterministic.

    Returns
    -------
    x, y : ndarray
        1-D, m.
    """
    n_states = int(n_states)
    if n_states < 2:
        raise ValueError(f"n_states must be >= 2, got {n_states!r}")
    n_r = max(1, round(math.sqrt(n_states / 2)))
    n_b = max(2, round(n_states / n_r))
    rd = game.detection_radius
    r = rd * np.sqrt((np.arange(n_r) + 0.5) / n_r)
    beta = np.pi * (np.arange(n_b) + 0.5) / n_b
    rr, bb = np.meshgrid(r, beta, indexing="ij")
    return (rr * np.sin(bb)).ravel(), (rr * np.cos(bb)).ravel()


# ---------------------------------------------------------------------- sweep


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
        from tqdm.auto import tqdm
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
    optimal play over :func:`flee_time` and :func:`straight_time` (closed forms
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
        If a ratio is out of range or a grid is empty.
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
    bar = _progress_bar(len(rvs), progress, float(len(rvs) * len(rls) * n_states))
    rows: list[list[tuple]] = [[] for _ in rvs]
    try:
        if client is None:
            for i, rv in enumerate(rvs):
                rows[i] = _sweep_row(rv, rls, n_states)
                if bar is not None:
                    bar.update(1)
        else:
            from dask.distributed import as_completed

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
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for row in table:
            writer.writerow([repr(float(row[n])) for n in names])
    return path


def _grid(table: np.ndarray, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique ρ_v, unique ρ_l and the column as a (n_v, n_l) array (NaN where missing)."""
    rv = np.unique(table["rho_v"])
    rl = np.unique(table["rho_l"])
    z = np.full((rv.size, rl.size), np.nan)
    i = np.searchsorted(rv, table["rho_v"])
    j = np.searchsorted(rl, table["rho_l"])
    z[i, j] = table[column]
    return rv, rl, z


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres v (midpoints; half a step beyond the ends)."""
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _heatmap(
    ax, table: np.ndarray, column: str, title: str, label: str, cmap: str, log: bool
) -> None:
    from matplotlib.colors import LogNorm

    rv, rl, z = _grid(table, column)
    norm = None
    positive = z[np.isfinite(z) & (z > 0)]
    if log and positive.size == np.isfinite(z).sum() and positive.size:
        if positive.max() > 100 * positive.min():
            norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    mesh = ax.pcolormesh(_edges(rl), _edges(rv), z, cmap=cmap, norm=norm, shading="flat")
    cbar = ax.figure.colorbar(mesh, ax=ax)
    cbar.set_label(label)
    if z.size <= 64:
        for i, v in enumerate(rv):
            for j, w in enumerate(rl):
                if np.isfinite(z[i, j]):
                    light = mesh.norm(z[i, j]) > 0.6
                    ax.text(
                        w,
                        v,
                        f"{z[i, j]:.2f}",
                        ha="center",
                        va="center",
                        fontsize=7,
                        color="black" if light else "white",
                    )
    ax.set_xlabel(r"$\rho_l = r_d / b$")
    ax.set_ylabel(r"$\rho_v = V_d^{\max} / V_r^{\max}$")
    ax.set_title(title)


def sweep_figures(table: np.ndarray) -> list[Figure]:
    """Heatmaps of a :func:`sweep` table over the (ρ_l, ρ_v) grid.

    Returns three figures: (1) the rotation fraction of the disk and the usable
    fraction of the circle; (2) the mean and max time saved by optimal play over
    ``flee``; (3) the same over ``straight``. The games are those of :func:`sweep`
    (V_r^max = 1 m/s, b = 1 m), so times are in s; time scales are logarithmic
    when they span more than two decades.
    """
    import matplotlib.pyplot as plt

    saved = "time saved [s]"
    specs: list[tuple[str, list[tuple[str, str, str, str]]]] = [
        (
            "Size of the rotation region and of the usable part",
            [
                ("rotation_fraction", "Rotation region (golden)", "fraction of the disk", "YlOrBr"),
                ("usable_fraction", "Usable part", "fraction of the circle", "Blues"),
            ],
        ),
        (
            "Time saved by optimal play over flee (turn away, then drive)",
            [
                ("mean_saved_flee", "Mean over the disk", saved, "viridis"),
                ("max_saved_flee", "Max over the disk", saved, "viridis"),
            ],
        ),
        (
            "Time saved by optimal play over straight (drive along the heading)",
            [
                ("mean_saved_straight", "Mean over the disk", saved, "magma"),
                ("max_saved_straight", "Max over the disk", saved, "magma"),
            ],
        ),
    ]
    figures = []
    for suptitle, spec in specs:
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.4), layout="constrained")
        for ax, (column, title, label, cmap) in zip(axes, spec, strict=True):
            _heatmap(ax, table, column, title, label, cmap, log=label == saved)
        fig.suptitle(rf"{suptitle}; $V_r^{{\max}}$ = 1 m/s, b = 1 m")
        figures.append(fig)
    return figures
