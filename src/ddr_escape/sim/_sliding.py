"""Sliding modes of the play engine: Filippov's rule on declared surfaces, holds elsewhere.

The methods here are those of :class:`~ddr_escape.sim._flow.Flow` (a mixin) that follow a
play on a switching surface:

* where both sides' fields push the state into a declared surface
  (:meth:`~ddr_escape.sim.Strategy.surfaces`), the play follows Filippov's
  field: the one-sided controls are read at :data:`SIDE` r_d on each side, their normal
  rates a (below) and b (above) give the weight α = b / (b - a) of the lower side, and
  the evader's wheel speeds and the pursuer's velocity vector are combined with it;
  after each step the play is projected back onto the surface (docs/game.md, "The play
  engine");
* a switch on a declared surface is located, for one play, by regula falsi on σ
  (Illinois) instead of bisection;
* on a surface that no strategy declares, the play is held at a short period for a
  window (exact arcs, :data:`~ddr_escape.sim._events.HOLD_PERIOD`), the period and the
  window doubling while the sliding lasts.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._controls import dispersal_surface
from ..model._frames import world_of_reduced
from . import _events as events
from ._arcs import step_many, step_one
from ._continuous import rate, rate_one, realistic_rows, reduced_coordinates
from ._record import controls_of

__all__ = ["SIDE", "Sliding", "high_order_surfaces"]

SIDE = 1e-9
"""Of r_d: how far off a surface its one-sided controls are read."""
_ON_SURFACE = 1e-8  # of r_d: a located switch this close to a declared surface is on it
_KEEP = 1e-13  # of r_d: a projection shorter than this keeps the step's end controls


def high_order_surfaces(surfaces) -> np.ndarray:
    """Bools (len(surfaces) + 1,): may a play sliding on surface j take the 8th-order step
    (:mod:`._dop853`)? Item -1 (True) is a play that does not slide.

    Only on the dispersal surface y = 0 (:func:`~ddr_escape.model._controls.dispersal_surface`,
    the compiled loop's code 0): there a play slides for seconds (the ``flee`` robot turning
    in place with the optimal centre at its side) and the high order pays as on any smooth
    stretch (issue 21: 5(4) steps of 0.3 s at the tolerance, 8th-order ones of 0.8-2 s).
    Not on the on-top circle of radius 1e-6 b (:func:`~._strategies.on_top_surface`), where
    a step is a few µs and the 8th-order trials overshoot and fall back (more trials).
    """
    return np.array([fn is dispersal_surface for fn in surfaces] + [True])


class Sliding:
    """Filippov's rule and the holds, for :class:`~ddr_escape.sim._flow.Flow`."""

    def _filippov_one(self, row: int, surface, t: float, z) -> tuple[float, ...]:
        """:meth:`_filippov` for one play, in floats (the same formulas)."""
        x, y, th, xe, ye = z
        sig, gx, gy = (float(v[0]) for v in surface(np.array([x]), np.array([y])))
        norm = math.hypot(gx, gy)
        nx, ny = gx / norm, gy / norm
        d = sig / norm
        eps = SIDE * self.game.detection_radius
        one = self.pair.one
        lo = one(t, world_of_reduced(x - (d + eps) * nx, y - (d + eps) * ny, xe, ye, th))
        hi = one(t, world_of_reduced(x - (d - eps) * nx, y - (d - eps) * ny, xe, ye, th))
        f_lo, f_hi = rate_one(self.game, z, lo), rate_one(self.game, z, hi)
        a = nx * f_lo[0] + ny * f_lo[1]
        b = nx * f_hi[0] + ny * f_hi[1]
        if a > 0 > b:
            alpha = b / (b - a)
        else:
            alpha = 1.0 if b < 0 else 0.0 if a > 0 else (1.0 if d <= 0 else 0.0)
        self.alpha[row] = alpha
        vx = alpha * lo[2] * math.cos(lo[3]) + (1 - alpha) * hi[2] * math.cos(hi[3])
        vy = alpha * lo[2] * math.sin(lo[3]) + (1 - alpha) * hi[2] * math.sin(hi[3])
        return (alpha * lo[0] + (1 - alpha) * hi[0], alpha * lo[1] + (1 - alpha) * hi[1],
                math.hypot(vx, vy), math.atan2(vy, vx) % (2 * math.pi))

    def _sides(self, j: int, t: np.ndarray, z: np.ndarray):
        """One-sided controls and the normal rates (a below, b above) on surface j at z."""
        sig, gx, gy = self.pair.surfaces[j](z[:, 0], z[:, 1])
        norm = np.hypot(gx, gy)
        nx, ny = gx / norm, gy / norm
        d = sig / norm  # signed distance to the surface (first order), m
        eps = SIDE * self.game.detection_radius
        below, above = z.copy(), z.copy()
        below[:, 0] -= (d + eps) * nx
        below[:, 1] -= (d + eps) * ny
        above[:, 0] -= (d - eps) * nx
        above[:, 1] -= (d - eps) * ny
        c_lo = controls_of(self.pair, t, realistic_rows(below))
        c_hi = controls_of(self.pair, t, realistic_rows(above))
        f_lo, f_hi = rate(self.game, z, c_lo), rate(self.game, z, c_hi)
        a = nx * f_lo[:, 0] + ny * f_lo[:, 1]
        b = nx * f_hi[:, 0] + ny * f_hi[:, 1]
        return c_lo, c_hi, a, b, d, nx, ny

    def _filippov(self, j: int, t: np.ndarray, z: np.ndarray):
        """Filippov's controls on surface j: (controls (M, 4), weight α of the lower side)."""
        c_lo, c_hi, a, b, d, _, _ = self._sides(j, t, z)
        with np.errstate(divide="ignore", invalid="ignore"):
            alpha = np.where((a > 0) & (b < 0), b / (b - a),
                             np.where(b < 0, 1.0, np.where(a > 0, 0.0,
                                                           np.where(d <= 0, 1.0, 0.0))))
        out = np.empty(c_lo.shape)
        out[:, :2] = alpha[:, None] * c_lo[:, :2] + (1 - alpha)[:, None] * c_hi[:, :2]
        vx = alpha * c_lo[:, 2] * np.cos(c_lo[:, 3]) + (1 - alpha) * c_hi[:, 2] * np.cos(
            c_hi[:, 3])
        vy = alpha * c_lo[:, 2] * np.sin(c_lo[:, 3]) + (1 - alpha) * c_hi[:, 2] * np.sin(
            c_hi[:, 3])
        out[:, 2] = np.hypot(vx, vy)
        out[:, 3] = np.mod(np.arctan2(vy, vx), 2 * np.pi)
        return out, alpha

    def _project(self, rows: np.ndarray) -> np.ndarray:
        """Put sliding plays back on their surface (the drift of one step).

        Returns the plays that moved by more than :data:`_KEEP` r_d (the others keep the
        controls and rate of their step's end: the move is rounding, typically 1e-16 r_d,
        and changes the rate by less than the step's error tolerance).
        """
        moved = np.zeros(rows.size, dtype=bool)
        for j in np.unique(self.slide[rows]):
            m = self.slide[rows] == j
            r = rows[m]
            sig, gx, gy = self.pair.surfaces[j](self.z[r, 0], self.z[r, 1])
            g2 = gx * gx + gy * gy
            dx, dy = sig * gx / g2, sig * gy / g2
            self.z[r, 0] -= dx
            self.z[r, 1] -= dy
            moved[m] = np.hypot(dx, dy) > _KEEP * self.game.detection_radius
        return rows[moved]

    def _enter_sliding(self, di) -> None:
        """Plays on a declared surface whose both sides push in start sliding on it."""
        rd = self.game.detection_radius
        for j in range(len(self.pair.surfaces)):
            cand = di[self.slide[di] < 0]
            if cand.size == 0:
                return
            _, _, a, b, d, _, _ = self._sides(j, self.out.t[cand], self.z[cand])
            on = (np.abs(d) <= _ON_SURFACE * rd) & (a > 0) & (b < 0)
            self.slide[cand[on]] = j
            self._project(cand[on])

    def _hold(self, si: np.ndarray) -> None:
        """Start a window of short holds for plays ``si`` (exact arcs, :meth:`_hold_period`).

        Each play's window is its own: :data:`~._events.HOLD_STEPS` periods of
        :data:`~._events.HOLD_PERIOD` times its level, the level doubling (up to
        :data:`~._events.HOLD_GROWTH`) for a sliding mode that resumes right after its
        window. Many plays take their periods in the main loop, together; one play takes
        its window here, at once.
        """
        out = self.out
        again = out.t[si] - self.hold_end[si] < events.ZENO_GAP * self.unit * 1e3
        self.hold_level[si] = np.where(again, np.minimum(self.hold_level[si] * 2,
                                                         events.HOLD_GROWTH), 1)
        self.hold_period[si] = events.HOLD_PERIOD * self.unit * self.hold_level[si]
        self.hold_left[si] = (events.HOLD_STEPS * self.hold_level[si]).astype(np.int64)
        self.hold_state[si] = realistic_rows(self.z[si])
        self._stale(si)  # the implicit step's Jacobian, if it is in force (.stiff)
        if out.tracks is not None:
            for r in si:
                out.tracks[r].holds.append((float(out.t[r]), float(self.hold_period[r])))
        if self.z.shape[0] == 1:
            self._hold_one()

    def _hold_one(self) -> None:
        """:meth:`_hold_period` for the one play of a call, its whole window, in floats."""
        game, out = self.game, self.out
        state = tuple(self.hold_state[0].tolist())
        t, horizon, period = float(out.t[0]), float(self.horizon[0]), float(self.hold_period[0])
        row = np.array([0])
        hit = False
        for _ in range(int(self.hold_left[0])):
            if t >= horizon:
                break
            c = self.pair.one(t, state)
            new, elapsed, hit = step_one(game, state, c, min(period, horizon - t))
            out.phase_one(0, c, elapsed)
            if out.tracks is not None:
                out.arcs(row, [t], np.array([state]), np.array([c]), [elapsed], "hold")
            t, state = t + elapsed, new
            if hit:
                break
        out.t[0] = t
        self.hold_state[0] = state
        self.z[0] = reduced_coordinates(np.array([state]))[0]
        if hit:
            out.escape[0] = t
        self.hold_left[0] = 0
        self.hold_end[0] = t
        if not hit:
            self._refresh(row)

    def _hold_period(self, rows: np.ndarray) -> None:
        """One period of hold for plays ``rows``; a window's end refreshes their controls."""
        game, out = self.game, self.out
        t, z = out.t, self.z
        states = self.hold_state[rows]
        controls = controls_of(self.pair, t[rows], states)
        length = np.minimum(self.hold_period[rows], self.horizon[rows] - t[rows])
        new, elapsed, hit = step_many(game, states, controls, length)
        out.phases(rows, controls, elapsed)
        out.arcs(rows, t[rows], states, controls, elapsed, "hold")
        t[rows] = t[rows] + elapsed
        self.hold_state[rows] = new  # z follows at the window's end
        out.escape[rows[hit]] = t[rows[hit]]
        self.hold_left[rows] -= 1
        end = rows[hit | (self.hold_left[rows] <= 0) | (t[rows] >= self.horizon[rows])]
        if end.size:
            self.hold_left[end] = 0
            self.hold_end[end] = t[end]
            z[end] = reduced_coordinates(self.hold_state[end])
            live = end[np.isnan(out.escape[end])]
            if live.size:
                self._refresh(live)

    # -- the one-play location of a switch on a declared surface: regula falsi (Illinois)
    def _sigma(self, j: int, z) -> float:
        return float(self.pair.surfaces[j](np.array([z[0]]), np.array([z[1]]))[0][0])

    def _crosses(self, z0: np.ndarray, z1: np.ndarray) -> np.ndarray:
        """Whether a declared surface's σ changes sign from z0 to z1 (M, 5): (M,) bools."""
        out = np.zeros(z0.shape[0], dtype=bool)
        for surface in self.pair.surfaces:
            a = surface(z0[:, 0], z0[:, 1])[0]
            b = surface(z1[:, 0], z1[:, 1])[0]
            out |= (a < 0) != (b < 0)
        return out

    def _start_guide(self, z0, z1):
        """[j, σ(lo), σ(hi), lo, hi, side kept twice] if surface j changes sign in the step."""
        for j in range(len(self.pair.surfaces)):
            a, b = self._sigma(j, z0), self._sigma(j, z1)
            if (a < 0) != (b < 0):
                return [j, a, b, None]
        return None

    def _probe(self, lo: float, hi: float, guide) -> float:
        """The next trial step length inside [lo, hi]: regula falsi on σ, else bisection."""
        if guide is None:
            return 0.5 * (lo + hi)
        _, a, b, _ = guide
        tau = lo + (hi - lo) * a / (a - b) if a != b else 0.5 * (lo + hi)
        width = hi - lo
        return min(max(tau, lo + 1e-3 * width), hi - 1e-3 * width)

    def _guide(self, guide, z_end, moved_lo: bool):
        """Update the regula falsi after a trial (Illinois: halve the end kept twice)."""
        if guide is None:
            return None
        j, a, b, kept = guide
        sig = self._sigma(j, z_end)
        if moved_lo:
            if (sig < 0) != (a < 0):
                return None  # σ and the controls disagree: bisect instead
            a = sig
            if kept == "hi":
                b *= 0.5
            kept = "hi"
        else:
            if (sig < 0) != (b < 0):
                return None
            b = sig
            if kept == "lo":
                a *= 0.5
            kept = "lo"
        return [j, a, b, kept]
