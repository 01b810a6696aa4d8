"""The continuous-time loop of the play engine for the one play of a call, in floats.

:class:`OnePlay` holds ``_run_one``, the method of
:class:`~ddr_escape.sim._flow.Flow` (a mixin) that plays a single play: the same loop as
:meth:`~ddr_escape.sim._flow.Flow.run` (the same steps, tests and events; docs/game.md, "The
play engine"), its hot path on Python floats.
"""

from __future__ import annotations

import math

import numpy as np

from . import _events as events
from ._continuous import MAX_MOVE, MAX_TURN, RTOL, dense_coefficients, rate_one, rk_step_one
from ._dop853 import clear_of_escape_one, dop853_step_one, next_mode
from ._dop853_dense import dense8_one
from ._record import Piece
from ._stiff import step_factor_one
from ._turning import frame_rate_one

__all__ = ["OnePlay"]


class OnePlay:
    """The one-play loop, for :class:`~ddr_escape.sim._flow.Flow`."""

    def _run_one(self) -> None:
        """:meth:`run` for one play: the same loop, its hot path in floats.

        Stepping, the error test, the switch test and the bisection run on Python floats
        (numpy's per-call cost would be most of a one-play step); the rare events (an
        escape near the circle, a located switch, sliding, a breakpoint, a hold) go
        through the same methods as many plays, on one row.
        """
        game, out = self.game, self.out
        row = np.array([0])
        horizon = float(self.horizon[0])
        scale = [RTOL * v for v in self.scale]
        rd = game.detection_radius
        speed_max = game.evader_speed + game.pursuer_speed
        h = 1e-3 * self.unit
        lo = hi = 0.0
        locating = False
        z_lo = f_lo = c_lo = q_lo = None
        w_lo = 0.0
        guide = None
        work = 0
        mode5 = int(self.mode5[0])  # 5(4) steps before the next 8th-order one (_dop853)
        rejected = bool(self.rejected[0])  # the last explicit trial failed (Flow.run)
        h_back = events.KINK_STEP * self.kink_band * self.unit
        while np.isnan(out.escape[0]):
            t = float(out.t[0])
            if t >= horizon * (1 - 4e-16):
                break
            work += 1
            if work >= self.max_steps:
                raise ValueError(
                    f"max_steps: a play needs more than {self.max_steps} steps of the "
                    f"continuous-time engine by t = {t:.6g} s (at most "
                    "ddr_escape.model._policy.MAX_PLAY_STEPS); give a shorter max_time or a "
                    "control_period")
            if self.progress is not None and work % self.progress_steps == 0:
                self.progress(t, horizon)
            z = self.z[0].tolist()
            f0 = self.f0[0].tolist()
            c0 = self.c0[0].tolist()
            stiff = bool(self.stiff[0])
            w = 0.0 if stiff else frame_rate_one(z, f0)  # the step's frame (Flow._cap)
            move = math.hypot(f0[0] - w * z[1], f0[1] + w * z[0])
            free_turn = self.slide[0] >= 0 and bool(self.slide8[self.slide[0]])  # (Flow._cap)
            cap = min(MAX_MOVE * rd / move if move > 0 else math.inf,
                      MAX_TURN / abs(f0[2]) if f0[2] != 0 and not free_turn else math.inf)
            nxt = float(self.breaks[np.searchsorted(self.breaks, t, side="right")])
            cap = min(cap, nxt - t)
            h_prop = self._probe(lo, hi, guide) if locating else h
            kink, left = math.inf, 0.0  # a cut short of the edge of flee's band (Flow.run)
            if self.kink_band > 0 and self.slide[0] < 0 and not locating:
                kink, left = events.kink_time(self.kink_band, self.unit, z[0], z[1], f0[0], f0[1],
                                              f0[2])
            kinked = kink < min(cap, horizon - t, h_prop)
            cap = min(cap, kink)
            cut = h_prop > min(cap, horizon - t) and self.slide[0] < 0  # (Flow.run)
            h_try = min(h_prop, cap, horizon - t)
            at_break = h_try >= nxt - t
            t_cap = math.nextafter(nxt, -math.inf) if at_break else math.inf
            one = self.controls_one(0)
            # the 8th-order step where it needs no extension (Flow.run, _dop853)
            order8 = (self.order8 and not stiff and not locating
                      and bool(self.slide8[self.slide[0]]) and not at_break and mode5 == 0)
            if stiff:
                z1, err, cs, f1, q1 = self._implicit_one(one, t, z, f0, h_try, t_cap)
                ks = None
                w1 = 0.0  # the rate of the extension's turning frame (Lawson's step)
            elif order8:
                z1, err, cs, f1, ks = dop853_step_one(game, one, t, z, f0, h_try, t_cap,
                                                      scale)
                q1 = None
                w1 = w
            else:
                z1, err, cs, f1, ks = rk_step_one(game, one, t, z, f0, h_try, t_cap)
                q1 = None
                w1 = w
            moved = events.change_one(game, c0, cs)
            jump = moved > 1.0
            enorm = max(abs(e) / sc for e, sc in zip(err, scale, strict=True))
            if not math.isfinite(enorm):
                enorm = math.inf
            ok = enorm <= 1.0
            if locating:
                if ok and not jump:
                    lo, z_lo, f_lo, c_lo, w_lo = h_try, z1, f1, cs[-1], w1
                    q_lo = q1 if stiff else dense_coefficients(np.array([ks]))[0]
                else:
                    hi = h_try
                guide = self._guide(guide, z1, ok and not jump)
                if hi - lo <= self.tol_t:
                    locating = False
                    self.lo[0], self.hi[0] = lo, hi
                    self.z_lo[0], self.f_lo[0], self.c_lo[0] = z_lo, f_lo, c_lo
                    if q_lo is not None:
                        self.q_lo[0] = q_lo
                        self.w_lo[0] = w_lo
                    self._cross(row)
                    lo = hi = 0.0
                continue
            if self.order8 and not stiff:
                mode5 = next_mode(mode5, order8, jump, ok, enorm, cut)
                self.mode5[0] = mode5
            if jump and order8:  # tried again as Dormand-Prince 5(4), the same length
                continue
            if jump:  # located if the step is accurate, crosses a declared surface, or
                guide = self._start_guide(z, z1)  # jumps once and cleanly
                if ok or guide is not None or events.clean_jump_one(game, c0, cs):
                    locating, lo, hi = True, 0.0, h_try
                    z_lo, f_lo, c_lo, q_lo = z, f0, c0, None
                    continue
            if ok:
                r0, r1 = math.hypot(z[0], z[1]), math.hypot(z1[0], z1[1])
                if order8:  # the extension where the escape is not excluded (_dop853)
                    near = not clear_of_escape_one(rd, speed_max, z[0], z[1], z1[0], z1[1],
                                                   h_try)
                    if near:  # (a sliding play keeps its weight at the step's end)
                        keep = self.alpha[0]
                        q1 = np.array(dense8_one(game, one, t, z, h_try, ks, w1, t_cap))
                        self.alpha[0] = keep
                else:
                    near = max(r0, r1) + 0.5 * h_try * speed_max >= rd or at_break
                if near:
                    if q1 is None:
                        q1 = dense_coefficients(np.array([ks]))[0]
                    self._accept(row, np.array([h_try]), np.array([z1]), np.array([f1]),
                                 np.array([cs[-1]]), np.array([q1]), np.array([w1]),
                                 np.array([at_break]), np.array([nxt]))
                else:  # the common step: no escape possible, no event
                    out.phase_one(0, c0, h_try)
                    if out.tracks is not None:
                        out.tracks[0].pieces.append(Piece(
                            "rk", t, h_try, np.array(z), None, np.array(z1),
                            (np.array(f0), np.array(f1))))
                    out.t[0] = t + h_try
                    self.z[0], self.c0[0], self.f0[0] = z1, cs[-1], f1
                    if self.slide[0] >= 0:  # on the surface still, or off it (_accept's rule)
                        a = self.alpha[0]
                        if 0 < a < 1:
                            fresh = self._project(row).size > 0
                        else:
                            self.slide[0] = -1
                            fresh = True
                        if fresh:
                            c = self.controls_one(0)(t + h_try, self.z[0].tolist())
                            self.c0[0] = c
                            self.f0[0] = rate_one(game, self.z[0].tolist(), c)
            h = h_try * step_factor_one(enorm, stiff, self.last_iter, order8)
            if self.order8 and not stiff:  # no growth right after a rejection (Flow.run)
                if ok and rejected:
                    h = min(h, h_try)
                rejected = not ok
                self.rejected[0] = rejected
            if ok:  # smooth controls stay below the switch threshold
                h = min(h, events.smooth_cap_one(h_try, moved))
                if kinked:  # the step after a cut at a kink: the band's (Flow.run)
                    h = max(min(h, 2 * left), h_back)
                if stiff:
                    self._implicit_done(row, out.t[row], self.z[row], np.array([q1]),
                                        np.array([h_try]), np.array([h]))
                else:
                    self._explicit_done_one(ks, order8)
                    if (self.kink_band > 0 and not self.stiff[0] and self.slide[0] < 0
                            and events.band_stiff(self.kink_band, self.unit,
                                                  float(self.z[0, 0]), float(self.z[0, 1]),
                                                  h)):  # flee's band (Flow.run)
                        self.stiff[0] = True
                        self.suspect[0] = 0
                        self.calm[0] = 0
                        self._stale(0)
