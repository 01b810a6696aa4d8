"""The continuous-time loop of the play engine: any strategies, switches and sliding modes.

:class:`Flow` advances a chunk of plays with the adaptive steps of :mod:`._continuous`
(explicit) and :mod:`._radau` (implicit, where a play is stiff: :mod:`._stiff` chooses),
each play with its own step size and step, until its escape or its horizon. Each loop
iteration tries one step for every running play (one play alone: :mod:`._flow_one`, the
same loop in floats); a play is in one of three states:

* **stepping**: a step whose error is within tolerance and that contains no switch
  is accepted (the escape is looked for inside it, :func:`._events.escape_in_step`);
* **locating** a switch: the step length is bisected (:mod:`._events`, item 2), then
  the play advances to the switch and crosses it;
* **sliding** on a declared surface (:meth:`~ddr_escape.sim.Strategy.surfaces`): where
  both sides' fields push into the surface, the play follows Filippov's field (the
  convex combination of the two one-sided fields tangent to the surface: the
  evader's wheel speeds and the pursuer's velocity vector are combined with the same
  weight α), projected back onto the surface after each step. The field is
  continuous where a side stops pushing in (α reaches 0 or 1), so the play leaves the
  surface without an event.

Switches that come back at once on a surface that no strategy declared are a sliding
mode the engine cannot see: it follows it by short holds (:data:`._events.HOLD_PERIOD`).
Filippov's rule and the holds are in :mod:`._sliding`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..model import _policy as policy
from ..model._frames import world_of_reduced
from ..model._policy import MAX_PLAY_STEPS, PROGRESS_STEPS
from . import _events as events
from . import _flow_kernels as flow_kernels
from ._continuous import MAX_MOVE, MAX_TURN, RTOL, rate, realistic_rows, reduced_coordinates
from ._dop853 import clear_of_escape, next_modes
from ._dop853_dense import dense8
from ._flow_one import OnePlay
from ._record import controls_of
from ._sliding import SIDE, Sliding, high_order_surfaces
from ._stiff import Stiff, step_factor
from ._turning import frame_rate

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game
    from ._pair import Pair
    from ._record import Out

__all__ = ["MAX_MOVE", "MAX_TURN", "RTOL", "SIDE", "Flow"]




class Flow(OnePlay, Sliding, Stiff):
    """The continuous-time loop on one chunk of plays (module docstring)."""

    def __init__(self, game: Game, pair: Pair, s0: np.ndarray, horizon: np.ndarray,
                 out: Out, max_steps: int = MAX_PLAY_STEPS, progress=None) -> None:
        self.game, self.pair, self.out = game, pair, out
        self.max_steps = max_steps
        self.progress = progress  # progress(t, horizon) every PROGRESS_STEPS steps
        self.progress_steps = PROGRESS_STEPS
        self.unit = game.half_axle / game.evader_speed
        self.horizon = horizon
        rd = game.detection_radius
        self.scale = np.array([rd, rd, 1.0, rd, rd])
        self.breaks = np.array(pair.breakpoints(float(np.max(horizon)) if horizon.size
                                                else 0.0) + [np.inf])
        self.z = reduced_coordinates(s0)
        n = s0.shape[0]
        self.slide = np.full(n, -1)  # the surface a play slides on, -1 for none
        self.alpha = np.full(n, np.nan)
        self.hold_level = np.ones(n)
        self.hold_end = np.full(n, -np.inf)
        self.hold_left = np.zeros(n, dtype=np.int64)  # periods left in a window of holds
        self.hold_period = np.zeros(n)
        self.hold_state = np.zeros((n, 5))  # the realistic state of a held play
        self.c0 = np.zeros((n, 4))
        self.f0 = np.zeros((n, 5))
        self.rtol = RTOL
        # the 8th-order step on smooth stretches (:mod:`._dop853`), read once per flow
        self.order8 = bool(policy.HIGH_ORDER_STEP)
        self.slide8 = high_order_surfaces(pair.surfaces)  # (sliding: only on y = 0)
        self.mode5 = np.ones(n, dtype=np.int64)  # 5(4) steps before the next 8th-order one
        self.rejected = np.zeros(n, dtype=bool)  # the last explicit trial failed (no growth)
        self.kink_band = pair.kink_band()  # flee's steering band, rad, or 0 (_events.kink_time)
        self._stiff_setup(n)

    # ------------------------------------------------------------------ controls
    def controls_at(self, rows: np.ndarray, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The controls of plays ``rows`` at (t, z): the pair's, or Filippov's where sliding."""
        sl = self.slide[rows]
        if not (sl >= 0).any():
            return controls_of(self.pair, t, realistic_rows(z))
        out = np.empty((rows.size, 4))
        free = sl < 0
        if free.any():
            out[free] = controls_of(self.pair, t[free], realistic_rows(z[free]))
        for j in np.unique(sl[~free]):
            m = sl == j
            out[m], self.alpha[rows[m]] = self._filippov(j, t[m], z[m])
        return out

    def controls_one(self, row: int):
        """The one-play twin of :meth:`controls_at` for play ``row``: (t, z) -> 4 floats."""
        one = self.pair.one
        if self.slide[row] >= 0:
            surface = self.pair.surfaces[self.slide[row]]
            return lambda t, z: self._filippov_one(row, surface, t, z)

        def controls(t: float, z) -> tuple[float, float, float, float]:
            x, y, th, xe, ye = z
            return one(t, world_of_reduced(x, y, xe, ye, th))

        return controls

    def _refresh(self, rows: np.ndarray) -> None:
        t = self.out.t
        self.c0[rows] = self.controls_at(rows, t[rows], self.z[rows])
        self.f0[rows] = rate(self.game, self.z[rows], self.c0[rows])

    def _cap(self, t: np.ndarray, z: np.ndarray, f: np.ndarray, stiff: np.ndarray,
             free_turn: np.ndarray | None = None):
        """The longest step (s) of each row: a bounded move and turn, the next breakpoint.

        No turn cap where ``free_turn``: a play sliding on the dispersal surface y = 0
        (:func:`._sliding.high_order_surfaces`), the ``flee`` robot turning in place with the
        optimal centre at its side for up to hundreds of seconds. There the turn cap would
        set the step (2 rad, the 8th-order step's error 1e-7 of the tolerance); the
        smooth-controls cap (:func:`._events.smooth_cap`) bounds the pursuer's world
        velocity's turn between stages, which the turn cap keeps from being read as a switch
        elsewhere, and the error control the rest (Lawson's frame is the reduced one there:
        (x, y) at rest, θ_e linear).

        The move is that of (x, y) in the step's frame (Lawson's step,
        :func:`._continuous.frame_rate`: the rate less the rotation at ω0, which the step
        integrates exactly and which leaves |(x, y)| as it is), the plain rate for a stiff
        row's Radau step (no turning frame)."""
        w = np.where(stiff, 0.0, frame_rate(z, f))
        speed = np.hypot(f[:, 0] - w * z[:, 1], f[:, 1] + w * z[:, 0])
        turn = np.abs(f[:, 2])
        with np.errstate(divide="ignore"):
            cap = np.minimum(MAX_MOVE * self.game.detection_radius / speed,
                             np.where(free_turn, np.inf, MAX_TURN / turn)
                             if free_turn is not None else MAX_TURN / turn)
        nxt = self.breaks[np.searchsorted(self.breaks, t, side="right")]
        return np.minimum(cap, nxt - t), nxt

    def _kink_cap(self, rows: np.ndarray, z: np.ndarray, f: np.ndarray,
                  locating: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The step (s) to just short of the edge of the ``flee`` evader's steering band of
        each row, or inf, and the time left past it (:func:`._events.kink_time`; none for
        a sliding or locating play or another evader)."""
        return events.kink_caps(self.kink_band, self.unit, z, f,
                                (self.slide[rows] < 0) & ~locating)

    # ------------------------------------------------------------------ the loop
    def run(self) -> None:
        """Play every running play to its escape or its horizon (module docstring)."""
        game, out, unit = self.game, self.out, self.unit
        n = self.z.shape[0]
        if n == 1 and np.isnan(out.escape[0]):
            self._setup(n)
            self._refresh(np.array([0]))
            self._run_one()
            if out.steps[0] > 0:
                out.final[0] = realistic_rows(self.z)[0]
            return
        rows = np.nonzero(np.isnan(out.escape))[0]
        t, z = out.t, self.z
        if rows.size:
            self._refresh(rows)
        h = np.full(n, 1e-3 * unit)
        self._setup(n)
        work = np.zeros(n, dtype=np.int64)
        # the compiled loop if both strategies have compiled twins (and numba runs), or None
        fast = flow_kernels.stepper(self, RTOL * self.scale, MAX_MOVE, MAX_TURN)
        while rows.size:
            rows = rows[t[rows] < self.horizon[rows] * (1 - 4e-16)]
            if rows.size == 0:
                break
            if fast is not None and fast(rows, h, work):  # to the next switches, crossed
                rows = rows[np.isnan(out.escape[rows])]
                continue
            running = rows
            held = self.hold_left[rows] > 0
            if held.any():  # plays in a window of holds take one period, all at once
                self._hold_period(rows[held])
                rows = rows[~held]
                if rows.size == 0:
                    rows = running[np.isnan(out.escape[running])]
                    continue
            if np.any(work[rows] >= self.max_steps):
                raise ValueError(
                    f"max_steps: a play needs more than {self.max_steps} steps of the "
                    f"continuous-time engine by t = {float(np.max(t[rows])):.6g} s (at most "
                    "ddr_escape.model._policy.MAX_PLAY_STEPS); give a shorter max_time or a "
                    "control_period")
            work[rows] += 1
            if self.progress is not None and work[rows[0]] % self.progress_steps == 0:
                self.progress(float(np.min(t[rows])), float(np.max(self.horizon[rows])))
            tr, zr = t[rows], z[rows]
            st = self.stiff[rows]
            sl = self.slide[rows]
            cap, nxt = self._cap(tr, zr, self.f0[rows], st, (sl >= 0) & self.slide8[sl])
            lr = self.loc[rows]
            kink, left = self._kink_cap(rows, zr, self.f0[rows], lr)
            room = self.horizon[rows] - tr
            h_try = np.where(lr, 0.5 * (self.lo[rows] + self.hi[rows]), h[rows])
            kinked = kink < np.minimum(np.minimum(cap, room), h_try)  # cut at a kink
            h_back = events.KINK_STEP * self.kink_band * self.unit
            cap = np.minimum(cap, kink)
            # (the 8th-order step's choice, _dop853; a sliding play's caps do not hand its
            # steps to the 5(4) pair, _dop853.next_mode)
            cut = (h_try > np.minimum(cap, room)) & (self.slide[rows] < 0)
            h_try = np.minimum(h_try, np.minimum(cap, room))
            at_break = h_try >= nxt - tr
            t_cap = np.where(at_break, np.nextafter(nxt, -np.inf), np.inf)
            e8 = None
            if self.order8:  # the 8th-order step on smooth stretches (_dop853)
                e8 = (~st & ~lr & self.slide8[self.slide[rows]] & ~at_break
                      & (self.mode5[rows] == 0))
            z1, err, cs, f1, qs, limited, ws, k8 = self._step(rows, st, tr, zr, h_try, t_cap,
                                                              e8)
            moved = events.change(game, self.c0[rows], cs)
            jump = moved > 1.0
            if e8 is None:
                e8 = np.zeros(rows.size, dtype=bool)
            again = e8 & jump  # tried again as Dormand-Prince 5(4), the same length
            enorm = np.max(np.abs(err) / (RTOL * self.scale), axis=1)
            enorm = np.where(np.isfinite(enorm), enorm, np.inf)
            if lr.any():
                self._bisect(rows[lr], h_try[lr], ~jump[lr] & (enorm[lr] <= 1.0),
                             z1[lr], f1[lr], cs[-1][lr], qs[lr], ws[lr])
            nr = ~lr
            accept = nr & (enorm <= 1.0) & ~jump
            if self.order8:
                free = nr & ~st
                self.mode5[rows[free]] = next_modes(self.mode5[rows[free]], e8[free], jump[free],
                                                    enorm[free] <= 1.0, enorm[free], cut[free])
            start = nr & jump & ~e8 & ((enorm <= 1.0) | self._crosses(zr, z1)
                                       | events.clean_jump(game, self.c0[rows], cs))
            if start.any():
                si = rows[start]
                self.loc[si] = True
                self.lo[si], self.hi[si] = 0.0, h_try[start]
                self.z_lo[si], self.f_lo[si], self.c_lo[si] = z[si], self.f0[si], self.c0[si]
            if accept.any():
                a8, near8, q8 = e8[accept], None, None
                if a8.any():  # the 8th-order steps that might contain the escape: extended
                    ia = np.nonzero(accept)[0]
                    near8 = a8 & ~clear_of_escape(game, zr[ia], z1[ia], h_try[ia])
                    if near8.any():
                        j = ia[near8]
                        keep = self.alpha[rows[j]]  # (a sliding play's weight at the step's
                        q8 = dense8(game, lambda tt, zz, rj=rows[j]: self.controls_at(rj, tt, zz),
                                    tr[j], zr[j], h_try[j], k8[j], ws[j], t_cap[j])
                        self.alpha[rows[j]] = keep  # end, not the extension's inner stages)
                self._accept(rows[accept], h_try[accept], z1[accept], f1[accept],
                             cs[-1][accept], qs[accept], ws[accept], at_break[accept],
                             nxt[accept], a8, near8, q8)
            fac = step_factor(enorm, st, self.last_iter, e8)
            grow = nr & ~start & ~again
            h_new = h_try * fac
            h_new = np.where(accept, np.minimum(h_new, events.smooth_cap(h_try, moved)), h_new)
            if self.order8:  # no growth right after a rejection (Hairer, Nørsett and Wanner I,
                free = grow & ~st  # II.4), with the 8th-order step
                h_new = np.where(free & accept & self.rejected[rows], np.minimum(h_new, h_try),
                                 h_new)
                self.rejected[rows[free]] = ~accept[free]
            # the step after a cut at a kink: the band's, not grown from the cut's
            h_new = np.where(accept & kinked, np.maximum(np.minimum(h_new, 2 * left), h_back),
                             h_new)
            h[rows[grow]] = h_new[grow]
            ae, ai = accept & ~st, accept & st
            if ae.any():
                self._explicit_done(rows[ae], limited[ae])
                if self.kink_band > 0:  # flee's band, a known stiff mode (events.band_stiff)
                    ra = rows[ae]
                    ra = ra[~self.stiff[ra] & (self.slide[ra] < 0)]
                    quick = np.array([events.band_stiff(self.kink_band, self.unit,
                                                        float(z[r, 0]), float(z[r, 1]),
                                                        float(h[r])) for r in ra], dtype=bool)
                    if quick.any():
                        rf = ra[quick]
                        self.stiff[rf] = True
                        self.suspect[rf] = 0
                        self.calm[rf] = 0
                        self._stale(rf)
            if ai.any():
                ri = rows[ai]
                self._implicit_done(ri, t[ri], z[ri], qs[ai], h_try[ai], h_new[ai])
            rows = running[np.isnan(out.escape[running])]
        moved = out.steps > 0
        out.final[moved] = realistic_rows(z[moved])

    def _setup(self, n: int) -> None:
        self.loc = np.zeros(n, dtype=bool)
        self.lo, self.hi = np.zeros(n), np.zeros(n)
        self.z_lo, self.f_lo, self.c_lo = self.z.copy(), self.f0.copy(), self.c0.copy()
        self.q_lo = np.zeros((n, 4, 5))
        self.w_lo = np.zeros(n)  # the rate of q_lo's turning frame (Lawson's step)
        self.last_switch = np.full(n, -np.inf)
        self.fast = np.zeros(n, dtype=np.int64)
        self.tol_t = events.LOCATE_TOL * self.unit

    def _bisect(self, li, h_try, ok, z1, f1, c1, q1, w1) -> None:
        """One bisection of the switch brackets of plays ``li``; cross those located."""
        self.lo[li] = np.where(ok, h_try, self.lo[li])
        self.hi[li] = np.where(ok, self.hi[li], h_try)
        self.z_lo[li] = np.where(ok[:, None], z1, self.z_lo[li])
        self.f_lo[li] = np.where(ok[:, None], f1, self.f_lo[li])
        self.c_lo[li] = np.where(ok[:, None], c1, self.c_lo[li])
        self.q_lo[li] = np.where(ok[:, None, None], q1, self.q_lo[li])
        self.w_lo[li] = np.where(ok, w1, self.w_lo[li])
        done = self.hi[li] - self.lo[li] <= self.tol_t
        if done.any():
            self._cross(li[done])

    def _accept(self, ai, hh, z1, f1, c1, q1, w1, at_break, nxt, e8=None, near8=None,
                q8=None) -> None:
        """Accept steps of plays ``ai``: the escape inside them, the breakpoints, sliding.

        ``q1``, ``w1`` the steps' continuous extensions and the rates of their turning
        frames (:func:`._continuous.dense_poly`). ``e8`` (bools) the 8th-order steps, whose
        ``q1`` is not used: the escape is looked for on those of ``near8`` (the others
        are proved free of it, :func:`._dop853.clear_of_escape`), on their extensions
        ``q8`` (:func:`._dop853_dense.dense8`, one per row of ``near8``)."""
        game, out = self.game, self.out
        t, z = out.t, self.z
        if e8 is None or not e8.any():
            dt, zesc = events.escape_in_step(game, t[ai], z[ai], z1, q1, hh, w1)
        else:
            dt, zesc = np.full(ai.size, np.nan), z1.copy()
            for look, q in ((~e8, None), (near8, q8)):
                if look is not None and look.any():
                    dt[look], zesc[look] = events.escape_in_step(
                        game, t[ai[look]], z[ai[look]], z1[look],
                        q1[look] if q is None else q, hh[look], w1[look])
        esc = ~np.isnan(dt)
        length = np.where(esc, dt, hh)
        out.phases(ai, self.c0[ai], length)
        end = np.where(esc[:, None], zesc, z1)
        out.rk(ai, t[ai], z[ai], end, self.f0[ai], np.where(esc[:, None], self.f0[ai], f1),
               length)
        t[ai] = t[ai] + length
        t[ai[at_break & ~esc]] = nxt[at_break & ~esc]
        z[ai] = end
        out.escape[ai[esc]] = t[ai[esc]]
        live = ~esc
        self.c0[ai[live]], self.f0[ai[live]] = c1[live], f1[live]
        was = live & (self.slide[ai] >= 0)
        sliding = ai[was]
        if sliding.size:
            a = self.alpha[sliding]
            off = ~((a > 0) & (a < 1))
            self.slide[sliding[off]] = -1  # a side stopped pushing in: off the surface
            moved = self._project(sliding[~off])
            sliding = np.concatenate([sliding[off], moved])  # those whose controls change
        fresh = np.union1d(ai[live & at_break], sliding)
        if fresh.size:
            self._refresh(fresh)

    def _cross(self, di) -> None:
        """Plays whose switch is located: advance to it, then cross it or slide on it."""
        out = self.out
        t, z = out.t, self.z
        part = self.lo[di]
        moved = part > 0
        if moved.any():
            mi = di[moved]
            self._accept(mi, part[moved], self.z_lo[mi], self.f_lo[mi], self.c_lo[mi],
                         self.q_lo[mi], self.w_lo[mi],
                         np.zeros(mi.size, dtype=bool), np.full(mi.size, np.inf))
        di = di[np.isnan(out.escape[di])]
        self.loc[di] = False
        if di.size == 0:
            return
        self._stale(di)  # the field changes across the switch
        # the sliver to the switch, at the controls in force, and as much again across it
        sliver = self.hi[di] - self.lo[di] + self.tol_t
        z[di] = z[di] + sliver[:, None] * self.f0[di]
        t[di] = t[di] + sliver
        if out.tracks is not None:
            for r in di:
                out.tracks[r].switches.append(float(t[r]))
        self._enter_sliding(di)
        self._refresh(di)
        free = di[self.slide[di] < 0]
        quick = t[free] - self.last_switch[free] < events.ZENO_GAP * self.unit
        self.fast[free] = np.where(quick, self.fast[free] + 1, 0)
        self.last_switch[free] = t[free]
        zeno = free[self.fast[free] >= events.ZENO_COUNT]
        if zeno.size:
            self.fast[zeno] = 0
            self._hold(zeno)

