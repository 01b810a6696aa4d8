"""The value (time to escape) and the optimal play from every reduced state.

This inverts the retro-time construction of :mod:`ddr_escape.solution._construction`. By
the game's two mirror symmetries, V(x, y) = V(|x|, |y|), so every state is
folded into the quadrant x >= 0, y >= 0, whose optimal trajectories end at
s in (0, arccos ρ_v) with the evader driving backward.

* **Primary region.** The state lies on the primary line of eq. (18) for the
  positive root τ of (V_r² - V_d²) τ² + 2 (y V_r - r_d V_d) τ + (x² + y² - r_d²) = 0,
  with sin s = x / (r_d + τ V_d); it is primary when τ <= τ_s(s) (eq. 20).
* **Rotation region.** The state lies on the rotation trajectory of the
  terminal angle s that solves G(s) = 0 (:mod:`ddr_escape.solution._rotation`);
  then V = τ_s(s) + T with T the remaining rotation time.

No grid or interpolation is involved: the result is exact to rounding.
"""

from __future__ import annotations

import enum
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import wrap_angle
from ..model._parameters import GameParameters as Game
from ..model._parameters import unit_game
from ..model._policy import CIRCLE_ULPS, EPS, WORKER_THREADS
from ..model._validation import as_real_array, broadcast
from . import _compiled as compiled
from ._folded import at_centre, count_evaluations, onto_circle, solve_folded
from ._guess import game_constants, table_for
from ._rotation import rotation_range

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = [
    "Region",
    "Solution",
    "region",
    "rotation_range",
    "unit_game",
    "solve",
    "value",
    "value_and_gradient",
]


class Region(enum.IntEnum):
    """Labels of :func:`region`: where a reduced state lies in the solution."""

    INVALID = -1
    """A non-finite input."""
    ESCAPED = 0
    """Outside the disk, or on the usable part: the game is over (V = 0)."""
    PRIMARY = 1
    """Blue in the paper: both players translate at full speed until the end."""
    ROTATION = 2
    """Golden: the evader first rotates in place, then translates."""
    TRANSITION = 3
    """On the transition surface (red): the evader switches from rotation to translation."""
    DISPERSAL = 4
    """On the x-axis (green): two optimal plays of equal time."""


@dataclass(frozen=True)
class Solution:
    """Optimal play from reduced states (all arrays of the broadcast input shape).

    For scalar input every field is a numpy scalar (``np.float64``), as numpy's ufuncs
    give, except ``region``, a :class:`Region` (an ``int`` subclass).

    Attributes
    ----------
    value : ndarray
        V, the time to escape under optimal play, s.
    region : ndarray of int8 or Region
        :class:`Region` codes; a :class:`Region` for one state.
    terminal_angle : ndarray
        s, rad in [0, 2π): where the optimal play meets the usable part. NaN
        where the game is over or the input is not finite.
    rotation_time : ndarray
        Remaining time of the rotation in place, s (0 in the primary region).
    translation_time : ndarray
        Remaining time of the final full-speed translation, s.
    costate_angle : ndarray
        φ, rad: the gradient of V is -μ (sin φ, cos φ).
    gradient_x, gradient_y : ndarray
        ∂V/∂x and ∂V/∂y, s/m: the costate of eqs. (14)-(16), scaled so that H = 0.
    rotation_rate : ndarray
        The evader's turn rate during the rotation, rad/s (±V_r/b, or 0).
    """

    value: np.ndarray
    region: np.ndarray | Region
    terminal_angle: np.ndarray
    rotation_time: np.ndarray
    translation_time: np.ndarray
    costate_angle: np.ndarray
    gradient_x: np.ndarray
    gradient_y: np.ndarray
    rotation_rate: np.ndarray


def solve(game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper") -> Solution:
    """Optimal play from reduced states (x, y): value, region, phases, gradient.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m (the pursuer in the evader's body frame); broadcast.
    dispersal : {"upper", "lower"}
        On the dispersal surface (y = 0) two plays are optimal: toward the usable
        arc at y > 0 (``"upper"``, the default) or at y < 0 (``"lower"``). The
        choice sets ``terminal_angle``, ``costate_angle``, the gradient and the
        rotation direction there; the value is the same. Likewise x = 0 counts as
        x > 0.

    Returns
    -------
    Solution
        Non-finite inputs give NaN (and region INVALID).

    Raises
    ------
    ValueError
        If x or y is not real-valued or they do not broadcast, or ``dispersal``
        is unknown.
    """
    if dispersal not in ("upper", "lower"):
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    shape = x.shape
    xf, yf = x.ravel(), y.ravel()
    outs = [np.empty(xf.size) for _ in _FIELDS[:-1]] + [np.empty(xf.size, dtype=np.int8)]
    run_chunks(xf.size, lambda i, j: _solve_chunk(
        game, xf[i:j], yf[i:j], dispersal, [o[i:j] for o in outs]
    ))
    fields = dict(zip(_FIELDS, (o.reshape(shape)[()] for o in outs), strict=True))
    if not shape:  # one state: a Region, as region() gives
        fields["region"] = Region(int(fields["region"]))
    return Solution(**fields)


_FIELDS = ("value", "terminal_angle", "rotation_time", "translation_time", "costate_angle",
           "gradient_x", "gradient_y", "rotation_rate", "region")


def _solve_chunk(game: Game, x: np.ndarray, y: np.ndarray, dispersal: str, outs) -> None:
    """:func:`solve` of one flat chunk of states, written into ``outs`` (_FIELDS order)."""
    n = x.size
    rd = game.detection_radius
    finite = np.isfinite(x) & np.isfinite(y)
    X = np.abs(x)
    Y = np.abs(y)
    with np.errstate(invalid="ignore", over="ignore"):  # huge states are outside
        radius = np.sqrt(X * X + Y * Y)  # as the compiled kernel (_kernel.radius)
        inside = finite & (radius < rd)
        # within 4 ulp of the circle counts as on it (rounding of r_d (sin s, cos s))
        on_circle = finite & ~inside & (radius <= rd * (1 + CIRCLE_ULPS * EPS))
    # Points on the circle are solved like inside ones: 0 on the usable part,
    # the limit from inside elsewhere.
    todo = inside | on_circle
    X[todo], Y[todo], radius[todo] = onto_circle(X[todo], Y[todo], radius[todo], rd)
    value = np.where(finite, 0.0, np.nan)
    s = np.full(n, np.nan)
    rot_t = np.where(finite, 0.0, np.nan)
    trans_t = rot_t.copy()
    phi = np.full(n, np.nan)
    mu = np.full(n, np.nan)
    reg = np.where(finite, Region.ESCAPED, Region.INVALID).astype(np.int8)
    idx = np.nonzero(todo)[0]
    if idx.size:
        v, sf, rt, tt, ph, m, prim, trans = solve_folded(game, X[idx], Y[idx])
        escaped = v <= 0
        value[idx] = v
        rot_t[idx] = rt
        trans_t[idx] = tt
        sx = np.where(x[idx] < 0, -1.0, 1.0)
        if dispersal == "upper":
            sy = np.where(y[idx] < 0, -1.0, 1.0)
        else:
            sy = np.where(y[idx] > 0, 1.0, -1.0)
        s_un = wrap_angle(np.arctan2(sx * np.sin(sf), sy * np.cos(sf)))
        phi_un = np.arctan2(sx * np.sin(ph), sy * np.cos(ph))
        s[idx] = np.where(escaped, np.nan, s_un)
        phi[idx] = np.where(escaped, np.nan, phi_un)
        mu[idx] = np.where(escaped, np.nan, m)
        lab = np.where(prim, Region.PRIMARY, Region.ROTATION)
        lab = np.where(trans, Region.TRANSITION, lab)
        lab = np.where(y[idx] == 0, Region.DISPERSAL, lab)
        lab = np.where(escaped, Region.ESCAPED, lab)
        reg[idx] = lab
        at_centre(game, x, y, value, trans_t)  # r_d / (V_r - V_d): translation only
    # Rotation direction (eqs. 21-24): -V_r/b sgn(sin 2s) for a rotation to come.
    with np.errstate(invalid="ignore"):
        w = np.where(rot_t > 0, -game.turn_rate * np.sign(np.sin(2 * s)), 0.0)
    w = np.where(finite, np.nan_to_num(w), np.nan)
    gx = -mu * np.sin(phi)
    gy = -mu * np.cos(phi)
    # Where the game is over the gradient is not defined; report 0 outside, NaN for bad input.
    gx = np.where(finite & np.isnan(gx), 0.0, gx)
    gy = np.where(finite & np.isnan(gy), 0.0, gy)

    for out, field in zip(outs, (value, s, rot_t, trans_t, phi, gx, gy, w, reg), strict=True):
        out[:] = field


def value(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """Time to escape under optimal play from reduced states (x, y), in s.

    Exact (absolute error about 1e-15 s times the scale of the game): closed form
    in the primary region, a bracketed 1-D solve in the rotation region; see the
    module docstring. 0 outside the disk x² + y² > r_d² and on the usable part of
    the circle; on the rest of the circle, the limit from inside.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; they broadcast. Non-finite entries give NaN.

    Returns
    -------
    ndarray
        V(x, y), s, with the broadcast shape.

    Raises
    ------
    ValueError
        If x or y is not real-valued or the shapes do not broadcast.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    shape = x.shape
    xf, yf = x.ravel(), y.ravel()
    out = np.empty(xf.size)
    run_chunks(xf.size, lambda i, j: _value_chunk(game, xf[i:j], yf[i:j], out[i:j]))
    return out.reshape(shape)[()]  # scalar in, numpy scalar out, as numpy's ufuncs do


_CHUNK = 1 << 16
_WORKERS = max(1, min(os.cpu_count() or 1, WORKER_THREADS))
_pool: ThreadPoolExecutor | None = None
_pool_lock = threading.Lock()


def _thread_pool() -> ThreadPoolExecutor:
    """The process's one pool of worker threads, created on first use."""
    global _pool
    with _pool_lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(max_workers=_WORKERS, thread_name_prefix="ddr-escape")
        return _pool


def _forget_pool_in_child() -> None:
    """After ``fork``, in the child: drop the parent's pool, whose threads did not come along.

    A forked child inherits the pool object but none of its threads, so work handed to it
    would wait forever (multiprocessing's default start method on Linux). The child builds
    its own pool on first use; the lock is new too, in case a parent's thread held it.
    """
    global _pool, _pool_lock
    _pool = None
    _pool_lock = threading.Lock()


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_forget_pool_in_child)


def run_chunks(n: int, work) -> None:
    """Call ``work(i, j)`` on consecutive chunks [i, j) of n states, on a thread pool.

    numpy and the compiled kernel release the GIL: chunks run in parallel, and the
    temporaries stay small (bounded memory whatever the input size). Inputs of at most
    two chunks stay on the calling thread, where handing work over costs more than it
    gains; larger ones go to one persistent pool (not one pool per call).
    """
    starts = range(0, n, _CHUNK)
    if n <= 2 * _CHUNK or _WORKERS == 1 or threading.current_thread().name.startswith(
            "ddr-escape"):
        for i in starts:
            work(i, min(i + _CHUNK, n))
        return
    list(_thread_pool().map(lambda i: work(i, min(i + _CHUNK, n)), starts))


def _value_chunk(game: Game, x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    """The value of one flat chunk of states, written into ``out``."""
    kern = compiled.value_many()
    if kern is not None:
        _, rho, s_c, s_d = game_constants(game)
        table = table_for(game, x.size)
        counts = kern(x, y, game.half_axle, game.detection_radius, rho, s_c, s_d, table,
                      game.half_axle / game.evader_speed, out)
        count_evaluations(*counts)
        at_centre(game, x, y, out)
        return
    X = np.abs(x)
    Y = np.abs(y)
    rd = game.detection_radius
    with np.errstate(invalid="ignore", over="ignore"):  # huge states are outside
        radius = np.sqrt(X * X + Y * Y)
        todo = radius <= rd * (1 + CIRCLE_ULPS * EPS)
    out[:] = np.where(np.isfinite(X) & np.isfinite(Y), 0.0, np.nan)
    if todo.all():
        out[:] = solve_folded(game, *onto_circle(X, Y, radius, rd)[:2], full=False,
                              counted=True)
    else:
        idx = np.nonzero(todo)[0]
        if idx.size:
            Xi, Yi, _ = onto_circle(X[idx], Y[idx], radius[idx], rd)
            out[idx] = solve_folded(game, Xi, Yi, full=False, counted=True)
    at_centre(game, x, y, out)  # the closed form r_d / (V_r - V_d), exact in floating point


def value_and_gradient(
    game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V and its gradient (∂V/∂x, ∂V/∂y), in s and s/m.

    The gradient is the costate λ of the construction scaled so that
    min_u max_v H = 0 (eqs. 11, 14-16). On the dispersal surface and the y-axis,
    where V has a kink, it is the one-sided gradient chosen by ``dispersal``
    (see :func:`solve`). Outside the disk it is 0.
    """
    sol = solve(game, x, y, dispersal=dispersal)
    return sol.value, sol.gradient_x, sol.gradient_y


def region(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray | Region:
    """:class:`Region` codes (int8) of reduced states (x, y) in m; a :class:`Region` for scalars."""
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    xf, yf = x.ravel(), y.ravel()
    out = np.empty(xf.size, dtype=np.int8)

    def work(i: int, j: int) -> None:
        outs = [np.empty(j - i) for _ in _FIELDS[:-1]] + [out[i:j]]
        _solve_chunk(game, xf[i:j], yf[i:j], "upper", outs)

    run_chunks(xf.size, work)
    codes = out.reshape(x.shape)
    return Region(int(codes)) if codes.ndim == 0 else codes
