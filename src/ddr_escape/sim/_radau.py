"""The play engine's stiff step: the 3-stage Radau IIA collocation method, order 5.

Some feedbacks make the closed loop *stiff*: ``flee``'s steering band is a loop of gain
V_r/(b band) = 100 V_r/b, so once the robot is aligned its heading error decays at that
rate, and an explicit step is unstable beyond h ≈ 3.3/100 b/V_r however smooth the play
is. Where that happens (:mod:`._stiff` decides) the engine takes this step instead, in
the same coordinates z = (x, y, θ_e, x_e, y_e) as :mod:`._continuous`.

**The method** is the Radau IIA collocation method with three stages (Ehle 1969; Hairer
and Wanner, *Solving Ordinary Differential Equations II*, 1996, Sec. IV.5, Table 5.6,
the coefficients below): order 5 at the step's end, stage order 3, A-stable and
L-stable (its stability function is the (2, 3) Padé approximant of e^z, which vanishes
at infinity), and stiffly accurate (the new point is the last stage). The stage
increments Z_i = Y_i - z0 solve Z = h (A ⊗ I) F(z0 + Z), by simplified Newton
iterations with the matrix I - h A ⊗ J, J the closed loop's Jacobian by forward
differences of the strategies as black boxes (:func:`jacobian`: central, for the kinks
of the field that plays converge onto). The iterations
converge to the collocation solution whatever the accuracy of J (only their rate
depends on it) and stop when their remaining error, estimated from the contraction,
is :data:`~ddr_escape.model._policy.NEWTON_SHARE` of the local error tolerance, or fail
(the step is then retried shorter) if they do not contract within
:data:`~ddr_escape.model._policy.MAX_NEWTON_ITERATIONS`.

*The rounding floor.* The strategies read the world coordinates (eq. 1), and the rates
they give carry those coordinates' rounding: ε (|x_e| + |y_e| + |(x, y)|) on the
pursuer's position relative to the robot, which a steering gain amplifies (``flee``
running from a centre in line behind it, 20 m out and 0.25 m behind: a heading error of
1 ulp/0.25 m, ω = 100 e, over a step of 4 s: 0.1-0.3 of the tolerance on θ_e). No
iteration resolves a correction below that: its ratios are then noise, not a
contraction (about 1: the steps failed, were halved, and failed again). So the
iterations also stop, converged, where the correction of every coordinate c (at every
stage) is below :data:`~ddr_escape.model._policy.NEWTON_NOISE` times h Σ_j |J_cj| ε m_j
(:func:`newton_floor`: m_j the size of what coordinate j is rounded with; each coordinate
its own floor, so that x, whose rate is the rounding's source and not its receiver, is
held to its own), Hairer and Wanner's floor 10 uround/rtol of RADAU5's
Newton tolerance with the rounding carried through the step's Jacobian. It is below the
tolerance wherever h |J| ε |z| is, and the explicit step's own rounding is the same.

*One ratio forgiven.* Where the stages straddle a kink of the field (the same ``flee``
play: x at the rounding of 0, V_r - b|ω| kinked there), the first correction of x moves
y, x_e, y_e by the kink's slope times it, which no Jacobian predicts (the central
difference's mean slope is the best one): the second correction can be as large as the
first, and the third is the contraction's again once x has converged. So the first ratio
of a step that fails the tests (θ >= 1, or too slow for the iterations left) is forgiven:
the iterations go on (at most the :data:`~ddr_escape.model._policy.MAX_NEWTON_ITERATIONS`)
and the contraction estimate keeps its last value; a second such ratio fails the step.

**The error estimate** is Hairer and Wanner's (Sec. IV.8, eq. 8.20): the difference
between the solution and an embedded third-order one, filtered by (I - γ0 h J)^-1 so
that it stays bounded for stiff components; it is O(h^4), and the step size follows
it with the exponent 1/4.

**Dense output.** The collocation polynomial u (cubic in the fraction θ of the step,
u(0) = z0, u(c_i) = z0 + Z_i) is the step's continuous extension; it is returned as
coefficients (:func:`~ddr_escape.sim._continuous.dense_poly`), the form in which the
escape is located on any step (:func:`~ddr_escape.sim._events.escape_in_step`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._policy import MAX_NEWTON_ITERATIONS, NEWTON_NOISE, NEWTON_SHARE
from ._continuous import rate, rate_one

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["A", "C", "E", "GAMMA0", "jacobian", "jacobian_one", "newton_floor",
           "newton_floor_one", "radau_step", "radau_step_one", "spectral_radius"]

_S6 = math.sqrt(6.0)
C = np.array([(4 - _S6) / 10, (4 + _S6) / 10, 1.0])
"""The collocation nodes: the zeros of the Radau right polynomial (fractions of the step)."""
A = np.array([
    [(88 - 7 * _S6) / 360, (296 - 169 * _S6) / 1800, (-2 + 3 * _S6) / 225],
    [(296 + 169 * _S6) / 1800, (88 + 7 * _S6) / 360, (-2 - 3 * _S6) / 225],
    [(16 - _S6) / 36, (16 + _S6) / 36, 1 / 9],
])
"""The Runge-Kutta matrix: A[i, j] is the integral over [0, C[i]] of the j-th Lagrange
polynomial on the nodes; the last row is the weights b."""
GAMMA0 = 1.0 / (3.0 + 3.0 ** (2 / 3) - 3.0 ** (1 / 3))
"""γ0: the real eigenvalue of A (the inverse of A's real eigenvalue 1/γ0 in Hairer's notation:
the embedded method's implicit weight)."""
E = GAMMA0 * np.array([-(13 + 7 * _S6) / 3, (-13 + 7 * _S6) / 3, -1 / 3])
"""The error estimate's weights on the stage increments (Hairer and Wanner, IV.8)."""
# The collocation polynomial's coefficients: u(θ) - z0 = Σ_j θ^j q_j (j = 1..3) with
# Σ_j C_i^j q_j = Z_i, so q = V^-1 Z with V[i, j] = C_i^(j+1).
_VINV = np.linalg.inv(np.vander(C, 4, increasing=True)[:, 1:])
_KRON_I = np.eye(15)
_C_LIST = [float(c) for c in C]
_EPS = float(np.finfo(float).eps)


def spectral_radius(jac: np.ndarray) -> np.ndarray:
    """The largest |eigenvalue| (M,) of Jacobians (M, 5, 5), 1/s."""
    return np.max(np.abs(np.linalg.eigvals(jac)), axis=1)


def jacobian(game: Game, controls, t: np.ndarray, z: np.ndarray, f0: np.ndarray,
             scale: np.ndarray) -> np.ndarray:
    """The closed loop's Jacobian d(dz/dt)/dz (M, 5, 5) at (t, z), by central differences.

    ``controls(rows (K,), t (K,), z (K, 5)) -> (K, 4)`` are the clipped controls of the
    steps' rows ``rows`` (indices into the M rows; the strategies as black boxes, called once
    on the 10 M perturbed states); ``f0`` (M, 5) the rates at z (unused by the central
    difference; kept for the callers), ``scale`` (5,) the coordinates' units (r_d and
    1 rad). Column j is (f(z + δ e_j) - f(z - δ e_j)) / (2δ), δ = 1e-8 of max(|z_j|, its
    unit) (the increments actually made, after rounding).

    *Why central.* A play often converges onto a kink of its field, where the controls
    are continuous and their rate is not: ``flee``'s forward speed V_r - b|ω| at ω = 0,
    the robot running straight away from a centre in line behind it (x -> 0, the heading
    error decaying at about -V_r/(b band)). There a forward difference takes the slope of
    one side (|x| << δ), which is wrong by the whole jump on the other; the simplified
    Newton iterations then predict the reaction of y, x_e, y_e to each correction of x with
    the wrong sign and contract at about 1 (the steps failed, a Jacobian and 7 iterations
    each, then halved). The central difference takes the mean of the two sides' slopes,
    the point of the kink's generalized Jacobian that is nearest both, and the iterations
    contract as fast as x converges. On a smooth field it is a second-order difference.
    """
    m = z.shape[0]
    step = 1e-8 * np.maximum(np.abs(z), scale)  # (M, 5)
    idx = np.arange(5)
    up = np.repeat(z[:, None, :], 5, axis=1)  # (M, 5 perturbations, 5)
    down = up.copy()
    up[:, idx, idx] += step
    down[:, idx, idx] -= step
    span = up[:, idx, idx] - down[:, idx, idx]  # the increments actually made (rounding)
    flat = np.concatenate([up.reshape(5 * m, 5), down.reshape(5 * m, 5)])
    rows = np.tile(np.repeat(np.arange(m), 5), 2)
    f = rate(game, flat, controls(rows, np.tile(np.repeat(t, 5), 2), flat))
    f = f.reshape(2, m, 5, 5)
    # f[., m, j, :] is the rate with coordinate j moved: column j of the Jacobian
    return np.transpose((f[0] - f[1]) / span[:, :, None], (0, 2, 1))


def newton_floor(jac: np.ndarray, z: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The Newton iterations' rounding floor (M, 5) of each coordinate (module docstring).

    NEWTON_NOISE h Σ_j |J_cj| ε m_j (m, rad), m_j = |x| + |y| + |x_e| + |y_e| (m) for the
    positions (j != 2), max(|θ_e|, 1) (rad) for the heading; ``jac`` (M, 5, 5), ``z``
    (M, 5), ``h`` (M,) s.
    """
    a = np.abs(z)
    w = a[:, 0] + a[:, 1] + a[:, 3] + a[:, 4]
    m = np.stack([w, w, np.maximum(a[:, 2], 1.0), w, w], axis=1)  # (M, 5)
    noise = np.einsum("mcj,mj->mc", np.abs(jac), m) * (h * _EPS)[:, None]
    return NEWTON_NOISE * noise


def newton_floor_one(jac: np.ndarray, z, h: float) -> list[float]:
    """:func:`newton_floor` for one play, in floats (the same sums, in the same order)."""
    w = abs(z[0]) + abs(z[1]) + abs(z[3]) + abs(z[4])
    m = (w, w, max(abs(z[2]), 1.0), w, w)
    out = []
    for c in range(5):
        acc = 0.0
        for j in range(5):
            acc += abs(float(jac[c, j])) * m[j]
        out.append(NEWTON_NOISE * (acc * (h * _EPS)))
    return out


def radau_step(game: Game, controls, t: np.ndarray, z: np.ndarray, f0: np.ndarray,
               h: np.ndarray, jac: np.ndarray, tol: np.ndarray, t_cap: np.ndarray | None,
               guess: np.ndarray | None = None, eta: np.ndarray | None = None):
    """One Radau IIA step of length h (M,) from (t, z) (M, 5) with rate f0 (module docstring).

    Parameters
    ----------
    controls : callable
        ``controls(rows (K,), t (K,), z (K, 5)) -> (K, 4)``: the clipped controls of the
        steps' rows ``rows`` (indices into the M rows) at (t, z).
    jac : ndarray (M, 5, 5)
        The Jacobian used by the Newton iterations and the error estimate (:func:`jacobian`).
    tol : ndarray (5,)
        The local error tolerance of each coordinate (m, rad): the unit of ``err``.
    t_cap : ndarray (M,) or None
        Stage times are kept below it (a breakpoint: the controls on the left).
    guess : ndarray (M, 3, 5) or None
        A starting value of the stage increments Z (else 0).
    eta : ndarray (M,) or None
        The last step's Newton contraction estimate θ/(1-θ) (else 1).

    Returns
    -------
    z_new : ndarray (M, 5)
    err : ndarray (M, 5)
        The error estimate (m, rad); +inf on the rows whose Newton iterations failed.
    controls : list of 4 ndarrays (M, 4)
        The controls at the three stages (the last at t + h, z_new, read there after the
        iterations: the next step's first).
    f_new : ndarray (M, 5)
        The rate at z_new.
    q : ndarray (M, 4, 5)
        The collocation polynomial: z(t + θh) = z + h Σ_j θ^j q[:, j-1] (the 4th is 0).
    stats : tuple (iterations (int), eta (M,), theta (M,))
        Newton's iterations taken, its last contraction estimate and its last ratio above
        the rounding floor (0 if none).
    """
    m = z.shape[0]
    hh = h[:, None, None]
    kron = np.einsum("ij,mab->miajb", A, jac).reshape(m, 15, 15)
    newton = np.linalg.inv(_KRON_I - h[:, None, None] * kron)
    ts = t[:, None] + C[None, :] * h[:, None]  # (M, 3)
    if t_cap is not None:
        ts = np.minimum(ts, t_cap[:, None])
    every = np.arange(m)
    zs = np.zeros((m, 3, 5)) if guess is None else guess.copy()
    eta = np.ones(m) if eta is None else np.maximum(eta, 1e-16) ** 0.8
    done = np.zeros(m, dtype=bool)
    failed = np.zeros(m, dtype=bool)
    theta = np.zeros(m)
    last = np.full(m, np.inf)
    cs = np.empty((m, 3, 4))
    iterations = 0
    floor = newton_floor(jac, z, h)[:, None, :]  # (M, 1, 5)
    forgiven = np.zeros(m, dtype=bool)
    for it in range(MAX_NEWTON_ITERATIONS):
        a = np.nonzero(~(done | failed))[0]  # the rows still iterating
        if a.size == 0:
            break
        iterations = it + 1
        ys = (z[a, None, :] + zs[a]).reshape(3 * a.size, 5)
        c = controls(np.repeat(a, 3), ts[a].reshape(-1), ys)
        f = rate(game, ys, c).reshape(a.size, 3, 5)
        cs[a] = c.reshape(a.size, 3, 4)
        resid = -zs[a] + hh[a] * np.einsum("ij,mjc->mic", A, f)
        dz = (newton[a] @ resid.reshape(a.size, 15, 1)).reshape(a.size, 3, 5)
        size = np.max(np.abs(dz) / tol, axis=(1, 2))
        size = np.where(np.isfinite(size), size, np.inf)
        ea = eta[a]
        bad = np.zeros(a.size, dtype=bool)
        # every correction at its coordinate's rounding floor: converged (module docstring)
        quiet = np.all(np.abs(dz) <= floor[a], axis=(1, 2))
        if it > 0:
            prev = last[a]
            with np.errstate(divide="ignore", invalid="ignore"):
                th = np.where(prev > 0, size / prev, 0.0)
            theta[a] = np.where(quiet, theta[a], th)  # (a ratio at the floor is noise)
            # diverging, or not converging within the iterations left
            bad = (th >= 1.0) | (th ** (MAX_NEWTON_ITERATIONS - 1 - it)
                                 / np.maximum(1 - th, 1e-300) * size > NEWTON_SHARE)
            bad &= ~quiet
            spare = bad & ~forgiven[a]  # the first ratio that fails is forgiven (a kink)
            forgiven[a[spare]] = True
            bad &= ~spare
            ea = np.where((th < 1) & ~spare, th / np.maximum(1 - th, 1e-300), ea)
            eta[a] = ea
        failed[a[bad]] = True
        ok = a[~bad]
        zs[ok] += dz[~bad]
        done[ok] = ((ea * size <= NEWTON_SHARE) | quiet)[~bad]
        last[a] = size
    failed |= ~done
    z_new = z + zs[:, 2]
    t_end = t + h if t_cap is None else np.minimum(t + h, t_cap)
    err = np.full((m, 5), np.inf)
    c_new = cs[:, 2].copy()
    f_new = np.full((m, 5), np.nan)
    g = every[~failed]
    if g.size:
        # the error estimate (Hairer and Wanner IV.8): (I - γ0 h J)^-1 (γ0 h f0 + Σ E_i Z_i)
        filt = np.linalg.inv(np.eye(5) - (GAMMA0 * h[g])[:, None, None] * jac[g])
        ez = np.einsum("i,mic->mc", E, zs[g])
        eg = (filt @ (GAMMA0 * h[g, None] * f0[g] + ez)[:, :, None])[:, :, 0]
        big = np.max(np.abs(eg) / tol, axis=1) > 1.0
        if big.any():  # refined: the first estimate of a stiff component is too pessimistic
            zb = z[g[big]] + eg[big]
            fb = rate(game, zb, controls(g[big], t[g[big]], zb))
            eg[big] = (filt[big] @ (GAMMA0 * h[g[big], None] * fb + ez[big])[:, :, None])[
                :, :, 0]
        err[g] = eg
        # the controls at the new point last (a sliding play's weight α is read there)
        c_new[g] = controls(g, t_end[g], z_new[g])
        f_new[g] = rate(game, z_new[g], c_new[g])
    q = np.zeros((m, 4, 5))
    q[:, :3] = np.einsum("ji,mic->mjc", _VINV, zs) / h[:, None, None]
    stage_controls = [cs[:, 0], cs[:, 1], c_new]
    return z_new, err, stage_controls, f_new, q, (iterations, eta, theta)


def jacobian_one(game: Game, controls_one, t: float, z, f0, scale) -> np.ndarray:
    """:func:`jacobian` for one play: ``controls_one(t, z) -> 4 floats``, z and f0 sequences
    of 5 floats; the Jacobian (5, 5) (the same central differences and increments)."""
    jac = np.empty((5, 5))
    for j in range(5):
        zu, zd = list(z), list(z)
        d = 1e-8 * max(abs(z[j]), scale[j])
        zu[j] = z[j] + d
        zd[j] = z[j] - d
        span = zu[j] - zd[j]
        fu = rate_one(game, zu, controls_one(t, zu))
        fd = rate_one(game, zd, controls_one(t, zd))
        for i in range(5):
            jac[i, j] = (fu[i] - fd[i]) / span
    return jac


def radau_step_one(game: Game, controls_one, t: float, z, f0, h: float, jac: np.ndarray,
                   tol: np.ndarray, t_cap: float, guess: np.ndarray | None = None,
                   eta: float = 1.0):
    """:func:`radau_step` for one play, the strategies called on floats (the same method).

    ``controls_one(t, z) -> 4 floats``; z, f0 sequences of 5 floats; ``jac`` (5, 5);
    ``guess`` (3, 5) or None. Returns (z_new, err, [controls at the 3 stages], f_new as
    lists; q (4, 5); (iterations, eta, theta)); err is +inf where the iterations failed.
    """
    z_arr = np.array(z, dtype=float)
    newton = np.linalg.inv(_KRON_I - h * np.kron(A, jac))
    ts = [min(t + c * h, t_cap) for c in _C_LIST]
    zs = np.zeros((3, 5)) if guess is None else np.array(guess, dtype=float)
    ha = h * A
    eta = max(eta, 1e-16) ** 0.8
    theta, last, done, iterations = 0.0, math.inf, False, 0
    cs = None
    floor = np.array(newton_floor_one(jac, z, h))
    forgiven = False
    for it in range(MAX_NEWTON_ITERATIONS):
        iterations = it + 1
        ys = (z_arr + zs).tolist()
        cs = [controls_one(ts[i], ys[i]) for i in range(3)]
        f = np.array([rate_one(game, ys[i], cs[i]) for i in range(3)])
        dz = (newton @ (ha @ f - zs).reshape(15)).reshape(3, 5)
        size = float(np.max(np.abs(dz) / tol))
        if not math.isfinite(size):
            break
        # every correction at its coordinate's rounding floor: converged (module docstring)
        quiet = bool(np.all(np.abs(dz) <= floor))
        if it > 0:
            ratio = size / last if last > 0 else 0.0
            if not quiet:  # (a ratio at the floor is noise)
                theta = ratio
            if not quiet and (ratio >= 1.0 or ratio ** (MAX_NEWTON_ITERATIONS - 1 - it)
                              / (1 - ratio) * size > NEWTON_SHARE):
                if forgiven:
                    break
                forgiven = True  # the first ratio that fails is forgiven (a kink)
            elif ratio < 1.0:
                eta = ratio / (1 - ratio)
        zs = zs + dz
        last = size
        if quiet or eta * size <= NEWTON_SHARE:
            done = True
            break
    z_new = (z_arr + zs[2]).tolist()
    if not done:
        inf = [math.inf] * 5
        return z_new, inf, [cs[0], cs[1], cs[2]], [math.nan] * 5, np.zeros((4, 5)), (
            iterations, eta, theta)
    filt = np.linalg.inv(np.eye(5) - (GAMMA0 * h) * jac)
    ez = E @ zs
    err = filt @ (GAMMA0 * h * np.asarray(f0) + ez)
    if np.max(np.abs(err) / tol) > 1.0:  # refined, as in radau_step
        zb = (z_arr + err).tolist()
        fb = np.array(rate_one(game, zb, controls_one(t, zb)))
        err = filt @ (GAMMA0 * h * fb + ez)
    t_end = min(t + h, t_cap)
    c_new = controls_one(t_end, z_new)
    f_new = rate_one(game, z_new, c_new)
    q = np.zeros((4, 5))
    q[:3] = (_VINV @ zs) / h
    return z_new, err.tolist(), [cs[0], cs[1], c_new], f_new, q, (iterations, eta, theta)
