"""Held wheels against the optimal pursuer's feedback in continuous time, for N plays.

The many-play reply of :mod:`ddr_escape.envs._reply` for an evader agent: with the wheel speeds
(u1, u2) fixed for the period, the robot's pose is the closed-form arc, and only the reduced
state (x, y) of eq. (2) is integrated,

    ẋ = ω y + V_d sin v2*(x, y),   ẏ = -ω x - v + V_d cos v2*(x, y)   (v2* of eq. 13),

by Dormand-Prince 5(4) steps (:func:`ddr_escape.sim._continuous.rk_step`) with a local error
below :data:`RTOL` r_d, each play with its own step size. The escape and the crossings of the
dispersal surface y = 0 are located on the integrator's own steps (Newton's method on the step
length, kept in its bracket). On y = 0 the pursuer's feedback jumps: the two branches' v2* are
mirror images (the same sin, opposite cos) and both push into the surface. A play on it crosses
to the side its normal rate takes it, or, where the robot's normal rate -ω x - v is smaller
than V_d |cos v2*|, slides on it with the pursuer's Filippov velocity (V_d sin v2*, ω x + v)
in the reduced frame, admissible because (ω x + v)² <= V_d² cos² v2*, until that stops.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import wrap_angle
from ..sim._arcs import propagate_many
from ..sim._continuous import rate, realistic_rows, reduced_coordinates, rk_step
from ..solution import _scalar as _scalar
from ..solution._feedback import solution_controls
from ..solution._value import solve

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["RTOL", "HeldWheels", "solve_controls"]

RTOL = 1e-12
"""Local error of one Runge-Kutta step, relative to r_d."""
_MAX_ITER = 100_000  # steps of one call at most (a work limit)
_LOCATE = 64  # Newton iterations of an event at most
_FLOOR = 1e-14  # a located event: |y| <= this r_d, |x² + y² - r_d²| <= this r_d²
_TINY = 1e-300  # of r_d: just off the dispersal surface, on the side the state goes


_FEW = 64  # at most this many rows: the scalar solve, row by row (numpy's fixed cost is more)


def solve_controls(game: Game, x: np.ndarray, y: np.ndarray, dispersal: str = "upper"):
    """Both players' optimal (u1, u2, v1, v2) at reduced states (x, y) (M,)."""
    if x.size <= _FEW:
        out = np.array([_scalar.play_at(game, float(a), float(b), dispersal)[2:]
                        for a, b in zip(x, y, strict=True)]).reshape(-1, 4)
        return out[:, 0], out[:, 1], out[:, 2], out[:, 3]
    sol = solve(game, x, y, dispersal=dispersal)
    return solution_controls(game, sol, x, y)


def _pursuer_reduced(game: Game, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The optimal pursuer's velocity in the reduced frame (m/s): V_d (sin v2*, cos v2*)."""
    _, _, v1, v2 = solve_controls(game, x, y)
    return v1 * np.sin(v2), v1 * np.cos(v2)


class HeldWheels:
    """N plays of held wheels against the optimal pursuer (module docstring).

    ``HeldWheels(game, states (N, 5), wheels (N, 2) m/s, duration (N,) s).run()`` returns
    (states (N, 5), elapsed (N,) s, escaped (N,) bool).
    """

    def __init__(self, game: Game, states: np.ndarray, wheels: np.ndarray,
                 duration: np.ndarray) -> None:
        self.game = game
        self.n = states.shape[0]
        self.states0 = states
        self.z = reduced_coordinates(states)
        self.wheels = np.asarray(wheels, dtype=float)
        self.v = 0.5 * (self.wheels[:, 0] + self.wheels[:, 1])
        self.w = (self.wheels[:, 1] - self.wheels[:, 0]) / (2.0 * game.half_axle)
        self.duration = duration
        self.t = np.zeros(self.n)
        self.slide = np.zeros(self.n, dtype=bool)
        self.side = np.ones(self.n)
        self.escaped = np.zeros(self.n, dtype=bool)
        self.rd = game.detection_radius
        self.f0 = np.zeros((self.n, 5))
        self.fresh = np.zeros(self.n, dtype=bool)  # f0 is the rate at z (first same as last)

    def controls(self, rows: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The controls (u1, u2, v_p, ψ_p) of ``rows`` at reduced coordinates z (M, 5)."""
        x, y, th = z[:, 0], z[:, 1], z[:, 2]
        sl = self.slide[rows]
        # each row reads the pursuer's branch of the side it starts the step on (the
        # stages of a step that reaches y = 0 may overshoot it by a little)
        side = np.where(sl, 1.0, self.side[rows])
        px, py = _pursuer_reduced(self.game, x, side * np.maximum(np.abs(y), _TINY * self.rd))
        # sliding: the Filippov velocity that keeps y = 0
        py = np.where(sl, self.w[rows] * x + self.v[rows], py)
        out = np.empty((rows.size, 4))
        out[:, :2] = self.wheels[rows]
        out[:, 2] = np.hypot(px, py)
        out[:, 3] = wrap_angle(th - np.arctan2(px, py))
        return out

    def step(self, rows: np.ndarray, z: np.ndarray, h: np.ndarray, f0=None):
        """One Dormand-Prince step of rows from z with lengths h: (z1, error (M,) of r_d, f1)."""
        if f0 is None:
            f0 = rate(self.game, z, self.controls(rows, z))
        z1, err, _, f1, _ = rk_step(self.game, lambda tt, zz: self.controls(rows, zz),
                                 np.zeros(rows.size), z, f0, h)
        z1[:, 1] = np.where(self.slide[rows], 0.0, z1[:, 1])
        return z1, np.max(np.abs(err[:, :2]), axis=1) / self.rd, f1

    def classify(self, rows: np.ndarray) -> None:
        """Rows on y = 0: slide, or start just off the surface on the side they go."""
        z = self.z[rows]
        x = z[:, 0]
        _, py = _pursuer_reduced(self.game, x, np.full(rows.size, _TINY * self.rd))
        robot = -self.w[rows] * x - self.v[rows]
        up = robot + py  # the normal rate with the upper branch (py <= 0: it pushes down)
        down = robot - py  # with the lower branch (its mirror image)
        self.slide[rows] = (up <= 0.0) & (down >= 0.0)
        z[:, 1] = np.where(up > 0, _TINY * self.rd, np.where(down < 0, -_TINY * self.rd, 0.0))
        self.z[rows] = z
        self.fresh[rows] = False

    def slack(self, rows: np.ndarray, z: np.ndarray) -> np.ndarray:
        """V_d |cos v2*| - |ω x + v| on y = 0 (m/s): >= 0 while the sliding lasts."""
        x = z[:, 0]
        _, py = _pursuer_reduced(self.game, x, np.full(rows.size, _TINY * self.rd))
        return np.abs(py) - np.abs(self.w[rows] * x + self.v[rows])

    def locate(self, rows, z0, f0, h, fn, floor: float) -> np.ndarray:
        """The step length in (0, h] at which fn (< 0 at 0, >= 0 at h) reaches 0.

        ``fn(rows, z, f) -> (value, d value/dt)`` (the derivative NaN if unknown). Newton's
        method on the integrator's own steps, kept inside the bracket (regula falsi, then
        bisection, when it leaves it), until |value| <= ``floor``.
        """
        lo, hi = np.zeros(rows.size), h.copy()
        f_lo = fn(rows, z0, f0)[0]
        z1, _, f1 = self.step(rows, z0, hi, f0)
        f_hi, d_hi = fn(rows, z1, f1)
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = np.where(np.isfinite(d_hi) & (d_hi > 0), hi - f_hi / d_hi, np.nan)
        live = np.abs(f_hi) > floor
        out = hi.copy()
        for _ in range(_LOCATE):
            live &= hi - lo > 4e-16 * hi
            if not live.any():
                break
            k = np.nonzero(live)[0]
            with np.errstate(divide="ignore", invalid="ignore"):
                secant = lo[k] - f_lo[k] * (hi[k] - lo[k]) / (f_hi[k] - f_lo[k])
            tk = np.where((tau[k] > lo[k]) & (tau[k] < hi[k]), tau[k], secant)
            tk = np.where((tk > lo[k]) & (tk < hi[k]), tk, 0.5 * (lo[k] + hi[k]))
            zk, _, fk = self.step(rows[k], z0[k], tk, f0[k])
            val, der = fn(rows[k], zk, fk)
            neg = val < 0
            lo[k] = np.where(neg, tk, lo[k])
            f_lo[k] = np.where(neg, val, f_lo[k])
            hi[k] = np.where(neg, hi[k], tk)
            f_hi[k] = np.where(neg, f_hi[k], val)
            out[k] = tk
            with np.errstate(divide="ignore", invalid="ignore"):
                tau[k] = np.where(np.isfinite(der) & (der != 0), tk - val / der, np.nan)
            live[k] = np.abs(val) > floor
        return out

    def gap(self, rows, z, f):
        """x² + y² - r_d² (m²) and its rate."""
        return (z[:, 0] ** 2 + z[:, 1] ** 2 - self.rd**2,
                2.0 * (z[:, 0] * f[:, 0] + z[:, 1] * f[:, 1]))

    def run(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        game = self.game
        unit = game.half_axle / game.evader_speed
        h = np.minimum(self.duration, 0.05 * unit)
        live = np.nonzero(self.duration > 0)[0]
        floors = (_FLOOR * self.rd, _FLOOR * self.rd**2, _FLOOR * game.evader_speed)
        for _ in range(_MAX_ITER):
            live = live[(self.t[live] < self.duration[live]) & ~self.escaped[live]]
            if live.size == 0:
                break
            on = live[(self.z[live, 1] == 0.0) & ~self.slide[live]]
            if on.size:
                self.classify(on)
            rows = live
            z0 = self.z[rows]
            self.side[rows] = np.where(z0[:, 1] < 0, -1.0, 1.0)
            stale = ~self.fresh[rows]
            if stale.any():
                r = rows[stale]
                self.f0[r] = rate(game, z0[stale], self.controls(r, z0[stale]))
            f0 = self.f0[rows]
            h_try = np.minimum(h[rows], self.duration[rows] - self.t[rows])
            z1, enorm, f1 = self.step(rows, z0, h_try, f0)
            enorm = enorm / RTOL
            sl = self.slide[rows]
            y0, y1 = z0[:, 1], z1[:, 1]
            # a crossing of the dispersal surface, or the end of a sliding mode: located
            # whatever the error (the one-sided field is smooth up to the surface)
            cross = ~sl & (y0 != 0.0) & ((y1 == 0.0) | ((y0 > 0) != (y1 > 0)))
            stop = np.zeros(rows.size, dtype=bool)
            if sl.any():
                stop[sl] = self.slack(rows[sl], z1[sl]) < 0.0
            ev = cross | stop
            length = h_try.copy()
            if ev.any():
                ei = rows[ev]
                sign = np.where(y0[ev] > 0, 1.0, -1.0)
                slid = sl[ev]

                def fn(r, zz, ff, sign=sign, slid=slid, ei=ei):
                    pick = np.searchsorted(ei, r)
                    sp, sg = slid[pick], sign[pick]
                    val = -sg * zz[:, 1]
                    if sp.any():
                        val[sp] = -self.slack(r[sp], zz[sp])
                    return val, np.where(sp, np.nan, -sg * ff[:, 1])

                floor = np.where(slid, floors[2], floors[0])
                tau = self.locate(ei, z0[ev], f0[ev], h_try[ev], fn, float(np.min(floor)))
                z_ev, e_ev, f_ev = self.step(ei, z0[ev], tau, f0[ev])
                length[ev] = tau
                z1[ev], f1[ev] = z_ev, f_ev
                enorm[ev] = e_ev / RTOL
            ok = enorm <= 1.0
            fac = np.clip(0.9 * np.maximum(enorm, 1e-10) ** -0.2, 0.2, 5.0)
            h[rows] = np.maximum(np.where(ok & ev, h_try, length) * fac, 1e-14 * unit)
            if not ok.any():
                continue
            acc, z0, z1, f0, f1 = rows[ok], z0[ok], z1[ok], f0[ok], f1[ok]
            length, ev, cross, stop = length[ok], ev[ok], cross[ok], stop[ok]
            z1[cross, 1] = 0.0  # on the surface: classified at the next step
            # the escape inside the (possibly shortened) step
            out = self.gap(acc, z1, f1)[0] > 0.0
            if out.any():
                oi = acc[out]
                tau = self.locate(oi, z0[out], f0[out], length[out], self.gap, floors[1])
                length[out] = tau
                z1[out] = self.step(oi, z0[out], tau, f0[out])[0]
                self.escaped[oi] = True
            if stop.any():
                self.slide[acc[stop]] = False
                z1[stop, 1] = 0.0  # leaves the surface: classified at the next step
            self.z[acc] = z1
            self.f0[acc] = f1
            self.fresh[acc] = ~(ev | out)
            t = self.t[acc] + length
            end = ~self.escaped[acc] & (t >= self.duration[acc] * (1 - 4e-16))
            self.t[acc] = np.where(end, self.duration[acc], t)
        else:
            raise ValueError(f"the optimal pursuer's reply needs more than {_MAX_ITER} steps")
        elapsed = np.where(self.escaped, self.t, self.duration)
        # the robot's pose in closed form (the arc of the held wheels), the pursuer at the
        # integrated reduced (x, y) from it
        robot = propagate_many(self.game, self.states0, np.column_stack(
            [self.wheels, np.zeros((self.n, 2))]), elapsed)
        z = self.z.copy()
        z[:, 2], z[:, 3], z[:, 4] = robot[:, 4], robot[:, 2], robot[:, 3]
        return realistic_rows(z), elapsed, self.escaped.copy()
