"""The value of folded states: the closed form and the rotation solve both value paths share.

By the game's two mirror symmetries V(x, y) = V(|x|, |y|), so every state is folded
into the quadrant x >= 0, y >= 0, whose optimal trajectories end at
s in (0, arccos ρ_v) with the evader driving backward. :func:`solve_folded` solves 1-D
arrays of folded states inside the disk in the units of
:func:`~ddr_escape.model.unit_game`: the primary region in closed form
(eq. 18's quadratic), the rotation region by :mod:`._rotation`, started from the game's
table of solutions (:mod:`ddr_escape.solution._guess`).

Two kernels do this work and agree to a few ulps (tests/solution/test_kernels.py): the
numpy path here, and the compiled loop of :mod:`ddr_escape.solution._compiled` (the
``fast`` extra), which :func:`solve_folded` uses when it is ready.

**The twins, side by side.** The one-state kernel (:mod:`ddr_escape.solution._kernel` and
its rotation half :mod:`ddr_escape.solution._kernel_rotation`: plain floats, what numba
compiles) and the numpy arrays (this module and :mod:`ddr_escape.solution._rotation`) are
the same algorithm, function by function; the dispatcher is :func:`solve_folded` (the
compiled loop or the arrays). :data:`TWINS` lists the pairs, and
tests/solution/test_twins.py checks every pair on the same random states:

==============================================  ============================================
one state (``kernel``, ``kernel_rotation``)     arrays (``folded``, ``rotation``, ``guess``)
==============================================  ============================================
``_kernel.fold_one``                            :func:`fold`
``_kernel.primary_one``                         :func:`primary`
``_kernel.onto_circle_one``                     :func:`onto_circle`
``_kernel_rotation.rotation_one``               :func:`rotation`
``_kernel_rotation.solve_rotation_one``         ``_rotation.solve_unit``
``_kernel_rotation.residual``                   ``_rotation.residual``
``_kernel_rotation.excess_of``                  ``_rotation.excess_of``
``_kernel_rotation.guess_at``                   ``_guess.initial_guess``
==============================================  ============================================
"""

from __future__ import annotations

import numpy as np

from ..model._parameters import GameParameters as Game
from ..model._parameters import unit_game
from ..model._policy import EPS, NEAR_CIRCLE, ROTATION_SNAP, TRANSITION_TOL
from . import _compiled as compiled
from ._compensated import circle_gap, product_difference
from ._guess import game_constants, initial_guess, table_for
from ._rotation import excess_of, rotation_bracket, solve_unit

__all__ = [
    "at_centre",
    "centre_value",
    "count_evaluations",
    "evaluation_counts",
    "fold",
    "onto_circle",
    "primary",
    "rotation",
    "solve_folded",
    "TWINS",
]

TWINS: tuple[tuple[str, str], ...] = (
    ("_kernel.fold_one", "_folded.fold"),
    ("_kernel.primary_one", "_folded.primary"),
    ("_kernel.onto_circle_one", "_folded.onto_circle"),
    ("_kernel_rotation.rotation_one", "_folded.rotation"),
    ("_kernel_rotation.solve_rotation_one", "_rotation.solve_unit"),
    ("_kernel_rotation.residual", "_rotation.residual"),
    ("_kernel_rotation.excess_of", "_rotation.excess_of"),
    ("_kernel_rotation.guess_at", "_guess.initial_guess"),
)
"""The value's twins: (one-state function, its array twin), modules of ``ddr_escape.solution``."""

_COUNTS = [0, 0]  # rotation states, residual evaluations: diagnostics for the benchmarks


def count_evaluations(rotating: int, evaluations: int) -> None:
    """Add to :func:`evaluation_counts` (the kernels call this once per chunk)."""
    _COUNTS[0] += rotating
    _COUNTS[1] += evaluations


def evaluation_counts(reset: bool = False) -> tuple[int, int]:
    """(rotation states solved, residual evaluations) since the last reset, both kernels."""
    counts = (_COUNTS[0], _COUNTS[1])
    if reset:
        _COUNTS[0] = _COUNTS[1] = 0
    return counts


def centre_value(game: Game) -> float:
    """V(0, 0) = r_d / (V_r - V_d), s: the value where the pursuer stands on the robot.

    The closed form, one subtraction and one division: it is the correctly rounded
    value whenever V_r - V_d is exact (by Sterbenz' lemma when V_d >= V_r / 2, as in
    the paper's game, where it gives 5.0 for 2 / (1 - 0.6)), and within about 1.5 ulp
    otherwise; the quadratic of eq. (18) at the centre loses a few more ulps
    (4.999999999999999 for the paper's game).

    Why it is the value (docs/game.md, "The value at the centre"): the distance
    between the two players grows at most at V_r - V_d while the pursuer heads at
    the robot, so no escape takes less than r_d / (V_r - V_d); and a robot that
    drives straight (forward or backward, no rotation: it starts on its own axis)
    gains at least V_r - V_d per second whatever the pursuer does.
    """
    return game.detection_radius / (game.evader_speed - game.pursuer_speed)


def at_centre(game: Game, x: np.ndarray, y: np.ndarray, *outs: np.ndarray) -> None:
    """Write :func:`centre_value` into ``outs`` where (x, y) is exactly (0, 0)."""
    centre = (x == 0) & (y == 0)
    if centre.any():
        v = centre_value(game)
        for out in outs:
            out[centre] = v


def solve_folded(game: Game, X: np.ndarray, Y: np.ndarray, full: bool = True,
                 counted: bool = False):
    """Solve 1-D arrays of folded states X, Y >= 0 inside the disk (or on its circle).

    The radius is computed in the game's units (X/b, Y/b), so that a rescaled game gives
    the same play. With ``full=False`` only the value is computed (the hot path of
    :func:`~ddr_escape.solution._value.value`). Otherwise returns (value, s, rotation
    time, translation time, φ, μ, primary, transition). ``counted`` is not used (until
    0.3 it counted the states toward building the compiled kernel).
    """
    b, time_unit = game.half_axle, game.half_axle / game.evader_speed
    unit = unit_game(game)
    Xu, Yu = X / b, Y / b
    ru = np.sqrt(Xu * Xu + Yu * Yu)  # as _kernel.radius
    kern = compiled.fold_many()
    if kern is None:
        out = fold(unit, Xu, Yu, ru, full)
    else:
        out = _compiled_kernel(kern, unit, Xu, Yu, ru, full)
    if not full:
        return out * time_unit
    value, s, rot_t, trans_t, cosine, flags = out
    with np.errstate(divide="ignore"):
        # μ = 1/(V_r cos s − V_d), eq. (15) scaled
        mu = 1.0 / (cosine - unit.pursuer_speed) / game.evader_speed
    return (
        value * time_unit, s, rot_t * time_unit, trans_t * time_unit, s + rot_t, mu,
        (flags & 1) == 1, flags >= 2,
    )


def _compiled_kernel(kern, game: Game, X, Y, r, full: bool):
    rd, rho, s_c, s_d = game_constants(game)
    table = table_for(game, X.size)
    n = X.size
    value = np.empty(n)
    if full:
        outs = [np.empty(n) for _ in range(4)] + [np.empty(n, dtype=np.int8)]
    else:
        outs = [np.empty(0) for _ in range(4)] + [np.empty(0, dtype=np.int8)]
    count_evaluations(*kern(X, Y, r, rd, rho, s_c, s_d, table, value, *outs))
    return (value, *outs) if full else value


def fold(game: Game, X, Y, r, full: bool = True):
    """The array twin of :func:`ddr_escape.solution._kernel.fold_one` (unit ``game``).

    Returns (value, s, rotation time, translation time, cos s, flags) as 1-D arrays
    (times in b/V_r), or the value alone with ``full=False``.
    """
    tau_p, s, cos_p, flags, is_primary = primary(game, X, Y, r, full)
    todo = np.nonzero(~is_primary)[0]
    if not full:
        if todo.size:
            tau_p[todo] = rotation(game, r[todo], X[todo], Y[todo], X.size)[0]
        return tau_p
    rot_t = np.zeros(X.size)
    trans_t = tau_p
    value = tau_p.copy()
    cosine = cos_p
    if todo.size:
        v, T, tau_s, sr = rotation(game, r[todo], X[todo], Y[todo], X.size)
        value[todo] = v
        flags[todo] = np.where(T == 0, 2, 0)
        s[todo] = sr
        rot_t[todo] = T
        trans_t[todo] = tau_s
        cosine[todo] = np.cos(sr)
    return value, s, rot_t, trans_t, cosine, flags


def primary(game: Game, X, Y, r, full: bool = True):
    """The array twin of :func:`ddr_escape.solution._kernel.primary_one` (unit ``game``).

    Returns (τ, s, cos s, flags, primary) for every state: the closed form of eq. (18)'s
    quadratic (b/V_r), its terminal angle (rad) and cosine, the flags (primary +
    2 transition), and whether the state is primary; where it is not, the other entries
    are those of the primary candidate, not the state's. With ``full=False``, s, cos s
    and the flags are None (the value's hot path).
    """
    rho, rd = game.pursuer_speed, game.detection_radius
    A = (1.0 - rho) * (1.0 + rho)
    half_b = Y - rd * rho
    # <= 0, without cancellation; clipped, for states put on the circle up to rounding
    c = np.minimum((r - rd) * (r + rd), 0.0)
    near = np.nonzero(r > NEAR_CIRCLE * rd)[0]
    if near.size:
        # next to the circle both cancel: compensated arithmetic
        c[near] = np.minimum(circle_gap(X[near], Y[near], rd), 0.0)
        half_b[near] = product_difference(Y[near], rd, rho)
    disc = np.sqrt(np.maximum(half_b * half_b - A * c, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        tau_p = np.where(half_b > 0, -c / (half_b + disc), (disc - half_b) / A)
    # On the circle at the boundary of the usable part both c and half_b vanish.
    tau_p = np.where((c == 0) & (half_b >= 0), 0.0, tau_p)
    reach = rd + tau_p * rho
    # primary iff cos s > ρ_v and τ <= τ_s (τ sin s <= cos s), both times reach > 0
    along = Y + tau_p
    slack = along - tau_p * X
    # states within rounding of the transition surface count as on it (both sides agree)
    tol = TRANSITION_TOL * (1.0 + rd) * reach
    is_primary = ((along > rho * reach) & (slack >= -tol)) | (tau_p == 0)
    if not full:
        return tau_p, None, None, None, is_primary
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_p = along / reach
        s = np.arctan2(X / reach, cos_p)
    flags = (is_primary + 2 * (is_primary & (np.abs(slack) <= tol) & (tau_p > 0))).astype(np.int8)
    return tau_p, s, cos_p, flags, is_primary


def rotation(game: Game, r: np.ndarray, X: np.ndarray, Y: np.ndarray, states: int):
    """Value, rotation time, switch time and terminal angle of rotation-region states.

    The array twin of :func:`ddr_escape.solution._kernel_rotation.rotation_one` (unit
    ``game``), with Newton's start chosen here. ``states`` is the size of the whole call:
    whether Newton starts from the game's table depends on it, as in the compiled kernel
    (:func:`~ddr_escape.solution._guess.table_for`).
    """
    beta = np.arctan2(X, Y)
    lo, hi = rotation_bracket(game, r)
    table = table_for(game, states)
    start = 0.5 * (lo + hi) if table is None else initial_guess(table, r, beta, lo, hi)
    excess = excess_of(X, Y, r, game.detection_radius)
    s, T, tau_s, evals = solve_unit(game, lo, hi, r, beta, start, excess=excess)
    count_evaluations(r.size, evals)
    T = np.maximum(T, 0.0)
    V = tau_s + T
    # a rotation shorter than the state's rounding: the state is on the transition surface,
    # the play translates at once; the value keeps the short rotation's time (as kernel)
    snap = T <= ROTATION_SNAP * EPS * (1.0 + r)
    return V, np.where(snap, 0.0, T), np.where(snap, V, tau_s), s


def onto_circle(X, Y, radius, rd):
    """Points within 4 ulp outside the circle moved onto it (rounding of r_d (sin s, cos s)).

    The array twin of :func:`ddr_escape.solution._kernel.onto_circle_one`.

    Returns (X, Y, radius), the radius recomputed where points moved.
    """
    out = np.nonzero(radius > rd)[0]
    if out.size:
        X, Y, radius = X.copy(), Y.copy(), radius.copy()
        scale = rd / radius[out]
        xo, yo = X[out] * scale, Y[out] * scale
        ro = np.sqrt(xo * xo + yo * yo)
        X[out] = np.where(ro > rd, np.nextafter(xo, 0), xo)
        Y[out] = yo
        radius[out] = np.sqrt(X[out] ** 2 + Y[out] ** 2)
    return X, Y, radius
