"""Isaacs' retro-time construction, Section V: primary solution and rotation in place.

Every optimal trajectory is built backward from its terminal angle s in the
usable part. In retro time τ = t_f - t:

* **Primary phase** (eqs. 15, 18): the costate is constant, the evader translates
  at full speed (backward if cos s > 0, forward if cos s < 0) and the pursuer moves
  straight at the evader, so the reduced state moves on a straight line.
* **Switch** (eq. 20, Table I): one switching function (which one is derived from
  :func:`ddr_escape.model._hamiltonian.switching_functions`) crosses zero at τ_s; that
  wheel reverses and the evader rotates in place at ω = ±V_r/b.
* **Rotation phase** (eqs. 21-24): the costate turns at -ω, the pursuer keeps its
  world heading, the reduced state moves on (22).

A trajectory is optimal up to its *end of validity*: the first retro time at which
it reaches the x-axis (the dispersal surface; τ_i of eq. 19 in the primary phase)
or leaves the disk x² + y² <= r_d². The formulas here go on past that time;
:func:`end_of_validity` tells where to stop.

Notation: φ(τ) is the costate angle, λ = -μ (sin φ, cos φ), with the scale
μ = 1/(V_r |cos s| - V_d) that makes H = 0 (so λ is the value's gradient).

The module is a little over 400 lines because it is the whole of Section V, one
closed form per function, each the paper's equation it names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import wrap_angle
from ..model._hamiltonian import switching_functions
from ..model._terminal import in_usable_part
from ..model._validation import as_real_array, broadcast, quiet

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = [
    "Validity",
    "axis_time_rotation",
    "costate_scale",
    "exit_time_primary",
    "exit_time_rotation",
    "end_of_validity",
    "heading_change",
    "intersection_time",
    "primary_state",
    "pursuer_heading_offset",
    "retro_controls",
    "retro_costate",
    "retro_state",
    "rotation_rate",
    "rotation_state",
    "switch_state",
    "switch_state_derivative",
    "switch_time",
    "switching_wheel",
    "terminal_wheel_speed",
    "validity",
]


def _usable_s(game: Game, s: ArrayLike) -> np.ndarray:
    """Terminal angles reduced to [0, 2π); raise if any is outside the usable part."""
    s = as_real_array("s", s)
    bad = ~in_usable_part(game, s)
    if np.any(bad):
        first = float(np.asarray(s)[bad].flat[0])
        a = float(np.arccos(game.rho_v))
        raise ValueError(
            f"s must lie in the usable part |cos s| > rho_v = {game.rho_v:.6g} "
            f"(s in [0, {a:.6g}) ∪ ({np.pi - a:.6g}, {np.pi + a:.6g}) ∪ "
            f"({2 * np.pi - a:.6g}, 2π)), got s = {first!r}"
        )
    return wrap_angle(s)


@quiet
def terminal_wheel_speed(game: Game, s: ArrayLike) -> np.ndarray:
    """The wheel speed u1 = u2 (m/s) at the end of the game: -sgn(cos s) V_r^max (Sec. IV)."""
    s = _usable_s(game, s)
    return -np.sign(np.cos(s)) * game.evader_speed


@quiet
def costate_scale(game: Game, s: ArrayLike) -> np.ndarray:
    """μ(s) = 1/(V_r^max |cos s| - V_d^max), s/m: the factor that makes H = 0.

    The paper's eq. (15) gives λ(0) = (-sin s, -cos s); the transversality
    condition fixes only its direction. Scaled by μ it is the value's gradient.
    """
    s = _usable_s(game, s)
    return 1.0 / (game.evader_speed * np.abs(np.cos(s)) - game.pursuer_speed)


@quiet
def primary_state(game: Game, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The primary solution, eq. (18), in m.

    ``x = (r_d + τ V_d) sin s`` and ``y = (r_d + τ V_d) cos s + τ u_T`` with
    u_T = -sgn(cos s) V_r the terminal wheel speed: the ∓ of eq. (18).
    """
    s = _usable_s(game, s)
    s, tau = broadcast(s=s, tau=as_real_array("tau", tau))
    reach = game.detection_radius + tau * game.pursuer_speed
    return reach * np.sin(s), reach * np.cos(s) + tau * terminal_wheel_speed(game, s)


@quiet
def switch_time(game: Game, s: ArrayLike) -> np.ndarray:
    """τ_s = |b cos s / (V_r^max sin s)|, eq. (20), in s; inf where sin s = 0."""
    s = _usable_s(game, s)
    sin = np.abs(np.sin(s))
    num = game.half_axle * np.abs(np.cos(s))
    with np.errstate(divide="ignore"):
        return np.where(sin > 0, num / (game.evader_speed * sin), np.inf)


@quiet
def intersection_time(game: Game, s: ArrayLike) -> np.ndarray:
    """τ_i = r_d |cos s| / (V_r^max - V_d^max |cos s|), eq. (19), in s.

    The retro time at which the primary line of eq. (18) reaches the x-axis.
    """
    s = _usable_s(game, s)
    c = np.abs(np.cos(s))
    return game.detection_radius * c / (game.evader_speed - game.pursuer_speed * c)


@quiet
def exit_time_primary(game: Game, s: ArrayLike) -> np.ndarray:
    """Retro time (s) at which the primary line leaves the disk again (not in the paper).

    |x_R|² = r_d² + 2 τ r_d (V_d - V_r|cos s|) + τ² (V_r² + V_d² - 2 V_r V_d |cos s|),
    whose positive root is ``2 r_d (V_r|cos s| - V_d) / (V_r² + V_d² - 2 V_r V_d |cos s|)``.
    The denominator is evaluated as (V_r - V_d)² + 4 V_r V_d sin²(s'/2), with s' the
    angle folded into [0, π/2], which does not cancel as ρ_v -> 1.
    """
    s = _usable_s(game, s)
    c = np.abs(np.cos(s))
    half = np.sin(0.5 * _folded(game, s))
    vr, vd = game.evader_speed, game.pursuer_speed
    den = (vr - vd) ** 2 + 4 * vr * vd * half * half
    return 2 * game.detection_radius * (vr * c - vd) / den


@quiet
def switching_wheel(game: Game, s: ArrayLike) -> np.ndarray:
    """Which wheel switches first on the primary trajectory ending at s: 1, 2 or 0 (Table I).

    Derived from the switching functions, not from the table: along the primary
    line the costate is constant and both S_i are affine in τ; the wheel whose S_i
    moves toward zero (S_i(0) dS_i/dτ < 0) switches. 0 means neither does
    (s = 0 or π, where τ_s is infinite).
    """
    s = _usable_s(game, s)
    lx, ly = -np.sin(s), -np.cos(s)
    s1_0, s2_0 = switching_functions(game, *primary_state(game, s, 0.0), lx, ly)
    s1_1, s2_1 = switching_functions(game, *primary_state(game, s, 1.0), lx, ly)
    # Relative threshold: at s = 0 or π the slopes vanish up to rounding.
    scale = game.evader_speed / game.half_axle * 1e-12 + 0.0 * s
    d1, d2 = s1_1 - s1_0, s2_1 - s2_0
    one = (s1_0 * d1 < 0) & (np.abs(d1) > scale)
    two = (s2_0 * d2 < 0) & (np.abs(d2) > scale)
    return np.where(one, 1, np.where(two, 2, 0))


@quiet
def rotation_rate(game: Game, s: ArrayLike) -> np.ndarray:
    """ω = (u2* - u1*)/(2b) after the switch (rad/s), the factor in eqs. (21)-(24).

    The switching wheel reverses from the terminal speed u_T, the other keeps it.
    The result is ±V_r/b; 0 where no wheel switches.
    """
    s = _usable_s(game, s)
    wheel = switching_wheel(game, s)
    u_t = terminal_wheel_speed(game, s)
    u1 = np.where(wheel == 1, -u_t, u_t)
    u2 = np.where(wheel == 2, -u_t, u_t)
    return (u2 - u1) / (2 * game.half_axle)


@quiet
def switch_state(game: Game, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(x_s, y_s): the point of the transition surface of the trajectory ending at s, m.

    NaN where τ_s is infinite.
    """
    s = _usable_s(game, s)
    ts = switch_time(game, s)
    x, y = primary_state(game, s, np.where(np.isfinite(ts), ts, 0.0))
    bad = ~np.isfinite(ts)
    return np.where(bad, np.nan, x), np.where(bad, np.nan, y)


@quiet
def switch_state_derivative(game: Game, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """d(x_s, y_s)/ds, m/rad, of :func:`switch_state`, for s in (0, arccos ρ_v).

    For such s, eqs. (18) and (20) simplify to x_s = r_d sin s + ρ_v b cos s and
    y_s = r_d cos s - b cot s (1 - ρ_v cos s), whose derivatives are returned
    (the other arcs follow by the mirror symmetries).
    """
    s = _usable_s(game, s)
    rd, b, rv = game.detection_radius, game.half_axle, game.rho_v
    c, sn = np.cos(s), np.sin(s)
    return rd * c - rv * b * sn, -rd * sn + b * (1.0 - rv * c) / (sn * sn) - rv * b * c


def _phase_times(game: Game, s: np.ndarray, tau: np.ndarray):
    s, tau = broadcast(s=s, tau=tau)
    ts = switch_time(game, s)
    rot = tau - ts
    rot = np.where(rot > 0, rot, 0.0)
    return s, tau, ts, rot


@quiet
def rotation_state(game: Game, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The rotation phase, eq. (22) as corrected here, in m, for τ >= τ_s.

    With T = τ - τ_s, ω from :func:`rotation_rate` and φ = s - ω T (eq. 21):

        x = x_s cos ωT - y_s sin ωT + V_d T sin φ
        y = x_s sin ωT + y_s cos ωT + V_d T cos φ

    The paper's eq. (22) has the opposite sign on the V_d terms; see
    docs/paper-notes.md. For τ < τ_s this returns the switch point.
    """
    s = _usable_s(game, s)
    s, tau, ts, T = _phase_times(game, s, as_real_array("tau", tau))
    w = rotation_rate(game, s)
    xs, ys = primary_state(game, s, np.where(np.isfinite(ts), ts, 0.0))
    phi = s - w * T
    c, sn = np.cos(w * T), np.sin(w * T)
    vd = game.pursuer_speed
    return xs * c - ys * sn + vd * T * np.sin(phi), xs * sn + ys * c + vd * T * np.cos(phi)


@quiet
def retro_state(game: Game, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The reduced state (x, y), m, of the optimal trajectory ending at s, τ s before the end.

    Primary solution (eq. 18) for τ <= τ_s, rotation in place (eq. 22, corrected)
    after. Vectorised: ``s`` and ``tau`` broadcast.

    The formulas are continued past the trajectory's end of validity (its first
    meeting with the x-axis or its exit from the disk, :func:`end_of_validity`);
    there they describe a characteristic that is no longer optimal.

    Parameters
    ----------
    game : Game
    s : array_like
        Terminal angle, rad, clockwise from +y; must lie in the usable part.
    tau : array_like
        Retro time τ = t_f - t >= 0, s.

    Raises
    ------
    ValueError
        If some s is outside the usable part (eq. 7).
    """
    s = _usable_s(game, s)
    s, tau, ts, _ = _phase_times(game, s, as_real_array("tau", tau))
    xp, yp = primary_state(game, s, tau)
    xr, yr = rotation_state(game, s, tau)
    prim = tau <= ts
    return np.where(prim, xp, xr), np.where(prim, yp, yr)


@quiet
def costate_angle(game: Game, s: ArrayLike, tau: ArrayLike) -> np.ndarray:
    """φ(τ): λ = -μ (sin φ, cos φ); φ = s before the switch, s - ω(τ - τ_s) after (eq. 21)."""
    s = _usable_s(game, s)
    s, tau, ts, T = _phase_times(game, s, as_real_array("tau", tau))
    return s - rotation_rate(game, s) * T


@quiet
def retro_costate(game: Game, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Costate (λ_x, λ_y) along the trajectory, s/m, scaled so that H = 0.

    ``λ = -μ (sin φ, cos φ)`` with μ from :func:`costate_scale` and φ from
    ``costate_angle`` (eqs. 15, 16, 21). It equals the value's gradient.
    """
    phi = costate_angle(game, s, tau)
    mu = costate_scale(game, np.broadcast_to(as_real_array("s", s), phi.shape))
    return -mu * np.sin(phi), -mu * np.cos(phi)


@quiet
def retro_controls(
    game: Game, s: ArrayLike, tau: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Both players' controls (u1, u2, v1, v2) along the trajectory, at retro time τ.

    u in m/s (Table I: the switching wheel reverses for τ > τ_s), v1 = V_d^max in
    m/s and v2 = φ + π (mod 2π) in rad: the pursuer heads at the evader in the
    primary phase. (The paper writes v2* = s and eq. (24) v2* = s - ω(τ - τ_s);
    see docs/paper-notes.md.)
    """
    s = _usable_s(game, s)
    s, tau, ts, _ = _phase_times(game, s, as_real_array("tau", tau))
    u_t = terminal_wheel_speed(game, s)
    wheel = switching_wheel(game, s)
    rot = tau > ts
    u1 = np.where(rot & (wheel == 1), -u_t, u_t)
    u2 = np.where(rot & (wheel == 2), -u_t, u_t)
    v2 = wrap_angle(costate_angle(game, s, tau) + np.pi)
    return u1, u2, np.full_like(v2, game.pursuer_speed), v2


@quiet
def heading_change(game: Game, s: ArrayLike, tau: ArrayLike) -> np.ndarray:
    """θ_e(τ) - θ_e(0), rad: the evader's world heading relative to its final one (eq. 23).

    0 in the primary phase; -ω (τ - τ_s) in the rotation phase.
    """
    s = _usable_s(game, s)
    s, tau, ts, T = _phase_times(game, s, as_real_array("tau", tau))
    return -rotation_rate(game, s) * T


@quiet
def pursuer_heading_offset(game: Game, s: ArrayLike) -> np.ndarray:
    """ψ_p - θ_e(0), rad in [0, 2π): the pursuer's constant world heading (eq. 24 ff.).

    ψ_p = θ_e - v2 is the same in both phases: the pursuer moves on one straight
    line for the whole game. It equals -(s + π); the paper states θ_e^s - s.
    """
    s = _usable_s(game, s)
    return wrap_angle(-(s + np.pi))


@quiet
def exit_time_rotation(game: Game, s: ArrayLike) -> np.ndarray:
    """Rotation time T = τ - τ_s (s) at which the rotation phase leaves the disk.

    In the rotation phase w = z e^{iφ} (z = x + i y) moves on a vertical line,
    w = w_s + i V_d T, so |z|² = |z_s|² + 2 V_d p T + V_d² T² with
    p = Im(z_s e^{is}); the radius grows and reaches r_d at the positive root.
    inf for V_d = 0 (the radius is then constant) or where τ_s is infinite.
    """
    s = _usable_s(game, s)
    xs, ys = switch_state(game, s)
    p = xs * np.sin(s) + ys * np.cos(s)
    gap = game.detection_radius**2 - (xs * xs + ys * ys)
    vd = game.pursuer_speed
    if vd == 0:
        return np.full_like(s, np.inf)
    with np.errstate(invalid="ignore", over="ignore"):
        # (-p + sqrt(p² + gap)) / vd, written without cancellation.
        root = gap / (p + np.sqrt(p * p + gap)) / vd
    return np.where(np.isfinite(xs), root, np.inf)


def _folded(game: Game, s: np.ndarray) -> np.ndarray:
    """The angle in [0, π/2] with the same |sin s| and |cos s| (by the game's symmetries)."""
    return np.arctan2(np.abs(np.sin(s)), np.abs(np.cos(s)))


@quiet
def axis_time_rotation(game: Game, s: ArrayLike) -> np.ndarray:
    """Rotation time T = τ - τ_s (s) at which the rotation phase reaches the x-axis.

    By symmetry take s in (0, π/2): then ω = -V_r/b, φ = s + (V_r/b) T and
    y = (R + V_d T) cos φ - b cos s sin φ with R = Im(z_s e^{is}), which decreases
    strictly on φ in [s, π/2] and is -b cos s < 0 at φ = π/2: a unique root,
    found by bisection to machine precision. NaN where the switch point is not
    above the x-axis (y_s <= 0, that is τ_i <= τ_s) or τ_s is infinite.
    """
    s = _usable_s(game, s)
    f = _folded(game, s)
    ts = switch_time(game, f)
    k = game.turn_rate
    fin = np.isfinite(ts)
    tsf = np.where(fin, ts, 0.0)
    reach = game.detection_radius + tsf * game.pursuer_speed
    big_r = reach - tsf * game.evader_speed * np.cos(f)
    bc = game.half_axle * np.cos(f)
    vd = game.pursuer_speed

    def y_of(T):
        phi = f + k * T
        return (big_r + vd * T) * np.cos(phi) - bc * np.sin(phi)

    lo = np.zeros_like(f)
    hi = (np.pi / 2 - f) / k
    ok = fin & (y_of(lo) > 0)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        pos = y_of(mid) > 0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return np.where(ok, 0.5 * (lo + hi), np.nan)


@dataclass(frozen=True)
class Validity:
    """Where and why the trajectories ending at s stop being optimal.

    Attributes
    ----------
    end : ndarray
        Retro time (s) of the end of validity.
    in_rotation : ndarray of bool
        Whether the end falls in the rotation phase (τ_s < end).
    reaches_axis : ndarray of bool
        True where the trajectory ends on the x-axis (the dispersal surface),
        False where it leaves the disk first.
    """

    end: np.ndarray
    in_rotation: np.ndarray
    reaches_axis: np.ndarray


@quiet
def validity(game: Game, s: ArrayLike) -> Validity:
    """End of validity of the trajectories ending at s, and its cause.

    A trajectory stops being optimal at the first τ > 0 at which it reaches the
    x-axis (where it meets its mirror image: the dispersal surface) or leaves the
    disk (the playing space). The paper considers only the first; for s near the
    boundary of the usable part the second comes first, in the primary or in the
    rotation phase (see docs/paper-notes.md). The second switch that the
    switching functions would call for in the rotation phase always comes later
    (tested in tests/test_construction.py).
    """
    s = _usable_s(game, s)
    ts = switch_time(game, s)
    ti = intersection_time(game, s)
    te = exit_time_primary(game, s)
    prim_end = np.minimum(ti, te)
    in_rot = ts < prim_end
    t_axis = axis_time_rotation(game, s)
    t_exit = exit_time_rotation(game, s)
    t_axis_f = np.where(np.isnan(t_axis), np.inf, t_axis)
    rot_end = ts + np.minimum(t_axis_f, t_exit)
    end = np.where(in_rot, rot_end, prim_end)
    axis = np.where(in_rot, t_axis_f <= t_exit, ti <= te)
    return Validity(end=end, in_rotation=in_rot, reaches_axis=axis)


@quiet
def end_of_validity(game: Game, s: ArrayLike) -> np.ndarray:
    """Retro time (s) at which the trajectory ending at s stops being optimal.

    See :func:`validity` for the cause (x-axis or exit from the disk).
    """
    return validity(game, s).end
