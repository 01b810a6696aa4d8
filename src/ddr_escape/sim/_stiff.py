"""Which step a play of the engine takes: explicit where it can, implicit where it is stiff.

The methods here are those of :class:`~ddr_escape.sim._flow.Flow` (a mixin) that choose,
play by play, between the Dormand-Prince step (:mod:`._continuous`, cheap: six
evaluations of the strategies) and the Radau IIA step (:mod:`._radau`, stable for any
step length on a decaying mode, but a Jacobian and Newton's iterations), LSODA's idea
(Petzold 1983) with the tests of Hairer and Wanner (II, Sec. IV.2):

* **explicit to implicit.** After each accepted explicit step, h |λ| is estimated from
  the step's own last two stages (:func:`stiffness`). Beyond
  :data:`~ddr_escape.model._policy.STIFF_RATIO` the step length is set by the explicit
  method's stability, not by its accuracy; after
  :data:`~ddr_escape.model._policy.STIFF_STEPS` such steps (a run that
  :data:`~ddr_escape.model._policy.STIFF_CALM_STEPS` steps below the ratio clear), the
  play is *stiff* and takes implicit steps.
* **implicit to explicit.** Each Jacobian's spectral radius ρ is kept; after
  :data:`~ddr_escape.model._policy.STIFF_BACK_STEPS` accepted implicit steps whose next
  length h has h ρ <= STIFF_RATIO / 2 (the explicit step would be stable there with room
  to spare, and it is cheaper), the play takes explicit steps again.

Every other rule of the engine (the error test, the switch test on the stages' controls,
the location of switches by bisection of the step length, sliding, holds, breakpoints,
the escape on the step's continuous extension) is the same whichever step is in force:
each step gives the same things (the new point, an error estimate, the stages' controls,
the rate at the new point and its continuous extension as polynomial coefficients).

The Jacobian is recomputed when a play turns stiff, after a switch is crossed, when a hold
starts, when Newton's iterations fail, after an accepted step whose iterations contracted
slowly (their last ratio θ above :data:`~ddr_escape.model._policy.JACOBIAN_THETA`:
RADAU5's rule, with its threshold θ = 0.001 raised to 0.2, a Jacobian being 10 evaluations
of the strategies; none where the first iteration converged), and at least every
:data:`~ddr_escape.model._policy.JACOBIAN_AGE` implicit steps. (The ``flee`` robot
running from a chasing centre 0.1 mm behind it: the heading error's rate grows as 1/|y|
while |y| doubles in a few steps; the stale Jacobian's iterations contracted at 0.4-0.6
and then failed.)
"""

from __future__ import annotations

import math

import numpy as np

from ..model._policy import (
    JACOBIAN_AGE,
    JACOBIAN_THETA,
    MAX_NEWTON_ITERATIONS,
    STIFF_BACK_STEPS,
    STIFF_CALM_STEPS,
    STIFF_RATIO,
    STIFF_RATIO_8,
    STIFF_STEPS,
)
from ._continuous import _DSTIFF, _DSTIFF_NZ, dense_coefficients, rk_step
from ._dop853 import dop853_step, stiffness8, stiffness8_one
from ._radau import C, jacobian, jacobian_one, radau_step, radau_step_one, spectral_radius
from ._turning import frame_rate

__all__ = ["Stiff", "step_factor", "step_factor_one", "stiffness", "stiffness_one"]


def step_factor(enorm: np.ndarray, stiff: np.ndarray, iterations: int = 0,
                order8: np.ndarray | None = None) -> np.ndarray:
    """The next step length over this one (M,), from the error norms (1 = the tolerance).

    0.9 enorm^(-1/5) for an explicit step (its estimate is O(h^5)), 0.9 enorm^(-1/8) for
    the 8th-order one where ``order8`` (:mod:`._dop853`, its combined estimate O(h^8));
    for an implicit step
    enorm^(-1/4) (O(h^4)) times a safety factor that shrinks with Newton's iterations
    (0.9 (2 n_max + 1) / (2 n_max + n), Hairer and Wanner's RADAU5), and 0.5 after
    iterations that failed (an infinite norm). Between 0.2 and 5.
    """
    e = np.where(enorm > 0, enorm, 1e-10)
    n_max = MAX_NEWTON_ITERATIONS
    safety = 0.9 * (2 * n_max + 1) / (2 * n_max + max(iterations, 1))
    with np.errstate(divide="ignore", over="ignore"):
        fac = np.where(stiff, safety * e ** -0.25, 0.9 * e ** -0.2)
        if order8 is not None and order8.any():
            fac = np.where(order8, 0.9 * e ** -0.125, fac)
    fac = np.where(stiff & ~np.isfinite(enorm), 0.5, fac)
    return np.clip(fac, 0.2, 5.0)


def step_factor_one(enorm: float, stiff: bool, iterations: int = 0,
                    order8: bool = False) -> float:
    """:func:`step_factor` for one step, in floats (the same rule)."""
    if stiff:
        if not math.isfinite(enorm):
            return 0.5
        n_max = MAX_NEWTON_ITERATIONS
        fac = 0.9 * (2 * n_max + 1) / (2 * n_max + max(iterations, 1)) * (
            enorm if enorm > 0 else 1e-10) ** -0.25
    elif order8:
        fac = 0.9 * (enorm if enorm > 0 else 1e-10) ** -0.125
    else:
        fac = 0.9 * (enorm if enorm > 0 else 1e-10) ** -0.2
    return min(max(fac, 0.2), 5.0)


class Stiff:
    """The choice of step and the implicit step's state, for :class:`~ddr_escape.sim._flow.Flow`."""

    def _stiff_setup(self, n: int) -> None:
        self.stiff = np.zeros(n, dtype=bool)  # the play takes implicit steps
        self.suspect = np.zeros(n, dtype=np.int64)  # explicit steps beyond the ratio
        self.calm = np.zeros(n, dtype=np.int64)  # steps below it since
        self.jac = np.zeros((n, 5, 5))
        self.jac_age = np.full(n, JACOBIAN_AGE, dtype=np.int64)  # >= JACOBIAN_AGE: stale
        self.rho = np.zeros(n)  # the spectral radius of the play's Jacobian, 1/s
        self.eta = np.ones(n)  # Newton's last contraction estimate
        self.theta = np.zeros(n)  # its last ratio in the last implicit step (0: none)
        self.last_iter = 0  # Newton's iterations in the last implicit step
        # the last accepted implicit step, for the next one's starting value
        self.g_t = np.full(n, np.nan)
        self.g_z = np.zeros((n, 5))
        self.g_q = np.zeros((n, 3, 5))
        self.g_h = np.ones(n)
        self.tol = self.scale * self.rtol
        self.scale_list = self.scale.tolist()

    def _stale(self, rows) -> None:
        """The Jacobians of plays ``rows`` are recomputed before their next implicit step."""
        self.jac_age[rows] = JACOBIAN_AGE

    def _implicit(self, rows: np.ndarray, t: np.ndarray, z: np.ndarray, f0: np.ndarray,
                  h: np.ndarray, t_cap: np.ndarray, controls):
        """One Radau step of plays ``rows`` (:func:`._radau.radau_step`); ``controls(i, t, z)``
        with i indices into ``rows``. Returns (z_new, err, [controls at the 3 stages],
        f_new, q)."""
        need = self.jac_age[rows] >= JACOBIAN_AGE
        if need.any():
            i = np.nonzero(need)[0]
            jac = jacobian(self.game, lambda j, tt, zz: controls(i[j], tt, zz), t[i], z[i],
                           f0[i], self.scale)
            self.jac[rows[i]] = jac
            self.rho[rows[i]] = spectral_radius(jac)
            self.jac_age[rows[i]] = 0
        # the starting value: the last step's collocation polynomial, extended
        guess = np.zeros((rows.size, 3, 5))
        same = (self.g_t[rows] == t) & np.all(self.g_z[rows] == z, axis=1)
        if same.any():
            r = rows[same]
            th = 1.0 + C[None, :] * (h[same] / self.g_h[r])[:, None]  # (K, 3)
            pw = np.stack([th - 1, th ** 2 - 1, th ** 3 - 1], axis=2)  # (K, 3, 3)
            guess[same] = self.g_h[r][:, None, None] * np.einsum("kij,kjc->kic", pw,
                                                                  self.g_q[r])
        z1, err, cs, f1, q, (its, eta, theta) = radau_step(
            self.game, controls, t, z, f0, h, self.jac[rows], self.tol, t_cap, guess,
            self.eta[rows])
        self.eta[rows] = eta
        self.theta[rows] = theta
        self.last_iter = its
        failed = ~np.isfinite(err).all(axis=1)
        self._stale(rows[failed])
        return z1, err, cs, f1, q

    def _implicit_one(self, one, t: float, z, f0, h: float, t_cap: float):
        """:meth:`_implicit` for the one play of a call, on floats
        (:func:`._radau.radau_step_one`): ``one(t, z) -> 4 floats``; the results as lists
        (the extension's coefficients an array (4, 5))."""
        if self.jac_age[0] >= JACOBIAN_AGE:
            jac = jacobian_one(self.game, one, t, z, f0, self.scale_list)
            self.jac[0] = jac
            self.rho[0] = spectral_radius(jac[None])[0]
            self.jac_age[0] = 0
        guess = None
        if self.g_t[0] == t and self.g_z[0].tolist() == z:
            th = 1.0 + C * (h / self.g_h[0])
            pw = np.stack([th - 1, th ** 2 - 1, th ** 3 - 1], axis=1)  # (3, 3)
            guess = self.g_h[0] * (pw @ self.g_q[0])
        z1, err, cs, f1, q, (its, eta, theta) = radau_step_one(
            self.game, one, t, z, f0, h, self.jac[0], self.tol, t_cap, guess,
            float(self.eta[0]))
        self.eta[0] = eta
        self.theta[0] = theta
        self.last_iter = its
        if not math.isfinite(err[0]):
            self._stale(0)
        return z1, err, cs, f1, q

    def _explicit_done_one(self, k, order8: bool = False) -> None:
        """:meth:`_explicit_done` for the one play of a call (stage rates ``k`` as lists,
        thirteen of an 8th-order step where ``order8``)."""
        if (stiffness8_one(k, self.scale_list) > STIFF_RATIO_8 if order8
                else stiffness_one(k, self.scale_list) > STIFF_RATIO):
            self.suspect[0] += 1
            self.calm[0] = 0
            if self.suspect[0] >= STIFF_STEPS:
                self.stiff[0] = True
                self.suspect[0] = 0
                self._stale(0)
        else:
            self.calm[0] += 1
            if self.calm[0] >= STIFF_CALM_STEPS:
                self.suspect[0] = 0

    def _implicit_done(self, rows, t_new, z_new, q, h, h_next) -> None:
        """Accepted implicit steps of plays ``rows``: the next starting value, the way back."""
        self.g_t[rows] = t_new
        self.g_z[rows] = z_new
        self.g_q[rows] = q[:, :3]
        self.g_h[rows] = h
        self.jac_age[rows] += 1
        self._stale(rows[self.theta[rows] > JACOBIAN_THETA])  # a slow contraction: J anew
        calm = h_next * self.rho[rows] <= 0.5 * STIFF_RATIO
        self.calm[rows] = np.where(calm, self.calm[rows] + 1, 0)
        back = rows[self.calm[rows] >= STIFF_BACK_STEPS]
        if back.size:
            self.stiff[back] = False
            self.calm[back] = 0
            self.suspect[back] = 0

    def _explicit_done(self, rows, limited) -> None:
        """Accepted explicit steps of plays ``rows``, ``limited`` (M,) where h |λ| is beyond
        the step's bound (:meth:`_step`): the stiffness test (module docstring)."""
        self.suspect[rows] = np.where(limited, self.suspect[rows] + 1, self.suspect[rows])
        self.calm[rows] = np.where(limited, 0, self.calm[rows] + 1)
        self.suspect[rows[self.calm[rows] >= STIFF_CALM_STEPS]] = 0
        turn = rows[self.suspect[rows] >= STIFF_STEPS]
        if turn.size:
            self.stiff[turn] = True
            self.suspect[turn] = 0
            self.calm[turn] = 0
            self._stale(turn)

    def _step(self, rows, st, tr, zr, h_try, t_cap, e8=None):
        """One trial step of plays ``rows``: explicit, or implicit where ``st`` (:mod:`._stiff`),
        the 8th-order explicit step where ``e8`` (:mod:`._dop853`).

        Returns (z_new, err, the stages' controls (the last at z_new; 6 arrays, or 12 where
        any row takes the 8th-order step: a shorter step's last stage repeated, which adds
        no move to the switch test), f_new, the extensions' coefficients q (0 for the
        8th-order rows, which need none), the explicit rows' stiffness test (M,) bools: h |λ|
        beyond STIFF_RATIO (STIFF_RATIO_8), the rates ω0 (M,) of the extensions' turning
        frames: :func:`._continuous.frame_rate` for an explicit step (Lawson's), 0 for an
        implicit one), the 8th-order rows' stage rates k (M, 13, 5) (None if there are none;
        their extension is made from them where needed, :func:`._dop853_dense.dense8`).
        """
        game, f0 = self.game, self.f0[rows]
        m = rows.size
        if e8 is None:
            e8 = np.zeros(m, dtype=bool)
        n_cs = 12 if e8.any() else 6
        z1, err, f1 = np.empty((m, 5)), np.empty((m, 5)), np.empty((m, 5))
        qs = np.zeros((m, 4, 5))
        cs = [np.empty((m, 4)) for _ in range(n_cs)]
        limited = np.zeros(m, dtype=bool)
        k8 = np.zeros((m, 13, 5)) if e8.any() else None
        ex = ~st & ~e8
        for group in (ex, e8):
            if not group.any():
                continue
            r = rows[group]
            one = self.controls_one(r[0]) if r.size == 1 else None
            controls = lambda tt, zz, r=r: self.controls_at(r, tt, zz)  # noqa: E731
            if group is e8:
                z1[group], err[group], c_g, f1[group], ks = dop853_step(
                    game, controls, tr[group], zr[group], f0[group], h_try[group], self.tol,
                    t_cap[group], one)
                limited[group] = stiffness8(ks, self.scale) > STIFF_RATIO_8
                k8[group] = ks
            else:
                z1[group], err[group], c_g, f1[group], ks = rk_step(
                    game, controls, tr[group], zr[group], f0[group], h_try[group],
                    t_cap[group], one)
                qs[group] = dense_coefficients(ks)
                limited[group] = stiffness(ks, self.scale) > STIFF_RATIO
            for j in range(n_cs):
                cs[j][group] = c_g[min(j, len(c_g) - 1)]
        if st.any():
            r = rows[st]
            z1[st], err[st], c_im, f1[st], qs[st] = self._implicit(
                r, tr[st], zr[st], f0[st], h_try[st], t_cap[st],
                lambda i, tt, zz: self.controls_at(r[i], tt, zz))
            for j in range(n_cs):
                cs[j][st] = c_im[min(j, 2)]
        return z1, err, cs, f1, qs, limited, np.where(st, 0.0, frame_rate(zr, f0)), k8


def stiffness(k: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """h |λ| (M,) seen by Dormand-Prince steps: Hairer and Wanner's estimate (II, IV.2).

    Stages 6 and 7 are at the same time t + h, so ‖k7 - k6‖ / ‖Y7 - Y6‖ estimates the
    largest |eigenvalue| of the field's Jacobian (a power iteration's step), and
    Y7 - Y6 = h Σ_j (a_7j - a_6j) k_j: the product with h is a ratio of the stage rates
    alone. ``scale`` (5,) the coordinates' units (the norm is the scaled Euclidean one).
    0 where the two stages coincide.
    """
    num = np.sqrt(np.sum(((k[:, 6] - k[:, 5]) / scale) ** 2, axis=1))
    dy = np.einsum("j,mjc->mc", _DSTIFF, k[:, :6])
    den = np.sqrt(np.sum((dy / scale) ** 2, axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / den, 0.0)


def stiffness_one(k, scale) -> float:
    """:func:`stiffness` for one step in floats (``scale`` a sequence of 5 floats)."""
    num = den = 0.0
    k6, k7 = k[5], k[6]
    for c in range(5):
        dy = 0.0
        for j, d in _DSTIFF_NZ:
            dy += d * k[j][c]
        s = scale[c]
        num += ((k7[c] - k6[c]) / s) ** 2
        den += (dy / s) ** 2
    return math.sqrt(num / den) if den > 0 else 0.0
