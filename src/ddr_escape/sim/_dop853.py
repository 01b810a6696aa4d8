"""The 8th-order explicit step of the continuous-time engine on smooth stretches (DOP853).

Dormand and Prince's 8(5,3) pair as Hairer gives it in DOP853 (Hairer, Nørsett and
Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993, Sec. II.10;
the tableau from Prince and Dormand, "High order embedded Runge-Kutta formulae", J. Comp.
Appl. Math. 7, 1981, as revised in Hairer's code): twelve stages, the 8th-order solution,
and the rate at the new point as a 13th stage ("first same as last", the next step's
first, as Dormand-Prince 5(4)'s seventh), so a step costs twelve evaluations of the
strategies against six of :func:`._continuous.rk_step`'s, and at :data:`~._continuous.RTOL`
= 1e-11 it is several times as long (docs/game.md, "The 8th-order step").

**Where.** The engine (the three loops: :mod:`._flow`, :mod:`._flow_one`,
:mod:`._flow_kernels`) takes this step for a play that is explicit (not stiff), not
locating a switch, not sliding or sliding on the dispersal surface y = 0 (Filippov's field
at its stages, :func:`._sliding.high_order_surfaces`), whose step does not end at a
breakpoint and whose last trial did not hand the step to the 5(4) pair (:func:`next_mode`;
a sliding play's caps do not: its 5(4) step at the turn cap reads the pursuer's world
velocity turning between its wider-spaced stages as a switch); the Dormand-Prince 5(4)
step everywhere else, as before (switches are located on its trial steps and its quartic
extension). A trial of this step whose stages show a jump of the controls
(:func:`._events.change`, the stages in the order of their times, :data:`TIME_ORDER`) is
not used: the play tries the same step again as Dormand-Prince 5(4), whose rules locate
the switch. Where the caps, not the error control, set the length, the 5(4) step is half
the cost for the same step (:data:`EASY_8`, :data:`EASY_5`).

**The escape.** With the gaps g = r_d - |(x, y)| at the step's ends and |d/dt (x, y)| .
(x, y)/|(x, y)| <= V_r + V_d (the rotation term ω (y, -x) is orthogonal to (x, y)),
g0 + g1 > (V_r + V_d) h + :data:`GAP_MARGIN` r_d proves |(x, y)| < r_d over the whole step
(:func:`clear_of_escape`): most steps, which need no continuous extension (output samples
use the cubic Hermite interpolant of the ends). An accepted step that fails the test gets
Hairer's continuous extension of order 7 (three more evaluations,
:mod:`._dop853_dense`), on which the escape is looked for and located as on any step's
(:func:`._events.escape_in_step`). The proof alone would not do: the bound V_r + V_d is
far above the radial speed of most plays, and an 8th-order step at RTOL is several times
a 5(4) step, so that half the steps of the plays that run near the circle (the optimal
pursuer's) fail it; falling back on the 5(4) step there would give most of the gain away.

**Lawson's frame.** As :func:`._continuous.rk_step`: stage i's (x, y) is Q(ω0 c_i h) p_i,
its rate turned back (:mod:`._continuous`'s docstring; any tableau keeps its order).

**Error.** Hairer's combined estimate: e5 = h Σ E5_i k_i (5th order) and e3 = h Σ E3_i k_i
(3rd order), turned to the actual frame; with their norms n5, n3 (max over components of
|e_c| / tol_c), the step's error norm is n5² / sqrt(n5² + 0.01 n3²), O(h^8) for small h.
The step returns e5 times n5 / sqrt(n5² + 0.01 n3²) (:func:`combined`), whose norm is that,
so that the loops' error test is unchanged; the step factor is 0.9 enorm^(-1/8)
(:func:`._stiff.step_factor`).

**Stiffness.** Stages 12 and 13 are both at c = 1 (Hairer's test in DOP853):
‖k13 - k12‖ / ‖Y13 - Y12‖ estimates |λ|, Y13 - Y12 = h Σ_j (b_j - a_12,j) k_j
(:func:`stiffness8`); the bound is :data:`~ddr_escape.model._policy.STIFF_RATIO_8`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ._continuous import _combine, as_rows, lawson_stage, one_play, rate_one
from ._turning import frame_rate_one, lawson_start, turn, unturn

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["EASY_5", "EASY_8", "FALLBACK", "GAP_MARGIN", "NODES", "TIME_ORDER",
           "clear_of_escape", "clear_of_escape_one", "combined", "combined_one", "dop853_step",
           "dop853_step_one", "next_mode", "next_modes", "stiffness8", "stiffness8_one"]

GAP_MARGIN = 1e-8
"""Of r_d: the gap to the circle beyond (V_r + V_d) h that a step needs to be proved free
of the escape (:func:`clear_of_escape`): far above the step's error and rounding."""
EASY_8 = 1e-4
"""An accepted 8th-order step that the caps cut, with its error norm at most this (in
tolerances): the error control does not set the length, so the next step is a 5(4) step,
at half the cost (:func:`next_mode`)."""
EASY_5 = 1e-3
"""A 5(4) step taken for that reason stays so while its error norm is at most this or the
caps cut it (:func:`next_mode`)."""
FALLBACK = 2
"""5(4) steps after a rejected 8th-order trial (a kink of the controls, where the high
order does not pay, or an overshoot: :func:`next_mode`)."""

# The nodes of the twelve stages and of the rate at the new point (the 13th, c = 1).
NODES = (0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274,
         0.2816496580927726, 1 / 3, 0.25, 4 / 13, 127 / 195, 0.6, 6 / 7, 1.0, 1.0)
# a_ij of stages 1..11 (0-based), their nonzero entries as (j, a_ij)
ROWS = (
    (),
    ((0, 5.26001519587677318785587544488e-2),),
    ((0, 1.97250569845378994544595329183e-2), (1, 5.91751709536136983633785987549e-2)),
    ((0, 2.95875854768068491816892993775e-2), (2, 8.87627564304205475450678981324e-2)),
    ((0, 2.41365134159266685502369798665e-1), (2, -8.84549479328286085344864962717e-1),
     (3, 9.24834003261792003115737966543e-1)),
    ((0, 3.7037037037037037037037037037e-2), (3, 1.70828608729473871279604482173e-1),
     (4, 1.25467687566822425016691814123e-1)),
    ((0, 3.7109375e-2), (3, 1.70252211019544039314978060272e-1),
     (4, 6.02165389804559606850219397283e-2), (5, -1.7578125e-2)),
    ((0, 3.70920001185047927108779319836e-2), (3, 1.70383925712239993810214054705e-1),
     (4, 1.07262030446373284651809199168e-1), (5, -1.53194377486244017527936158236e-2),
     (6, 8.27378916381402288758473766002e-3)),
    ((0, 6.24110958716075717114429577812e-1), (3, -3.36089262944694129406857109825),
     (4, -8.68219346841726006818189891453e-1), (5, 2.75920996994467083049415600797e1),
     (6, 2.01540675504778934086186788979e1), (7, -4.34898841810699588477366255144e1)),
    ((0, 4.77662536438264365890433908527e-1), (3, -2.48811461997166764192642586468),
     (4, -5.90290826836842996371446475743e-1), (5, 2.12300514481811942347288949897e1),
     (6, 1.52792336328824235832596922938e1), (7, -3.32882109689848629194453265587e1),
     (8, -2.03312017085086261358222928593e-2)),
    ((0, -9.3714243008598732571704021658e-1), (3, 5.18637242884406370830023853209),
     (4, 1.09143734899672957818500254654), (5, -8.14978701074692612513997267357),
     (6, -1.85200656599969598641566180701e1), (7, 2.27394870993505042818970056734e1),
     (8, 2.49360555267965238987089396762), (9, -3.0467644718982195003823669022)),
    ((0, 2.27331014751653820792359768449), (3, -1.05344954667372501984066689879e1),
     (4, -2.00087205822486249909675718444), (5, -1.79589318631187989172765950534e1),
     (6, 2.79488845294199600508499808837e1), (7, -2.85899827713502369474065508674),
     (8, -8.87285693353062954433549289258), (9, 1.23605671757943030647266201528e1),
     (10, 6.43392746015763530355970484046e-1)),
)
# the 8th-order weights b_j (the 13th stage's row)
WEIGHTS = ((0, 5.42937341165687622380535766363e-2), (5, 4.45031289275240888144113950566),
           (6, 1.89151789931450038304281599044), (7, -5.8012039600105847814672114227),
           (8, 3.1116436695781989440891606237e-1), (9, -1.52160949662516078556178806805e-1),
           (10, 2.01365400804030348374776537501e-1), (11, 4.47106157277725905176885569043e-2))
# the error weights: 8th-order minus 5th-order, and 8th-order minus 3rd-order solution
E5 = ((0, 0.1312004499419488073250102996e-1), (5, -0.1225156446376204440720569753e1),
      (6, -0.4957589496572501915214079952), (7, 0.1664377182454986536961530415e1),
      (8, -0.3503288487499736816886487290), (9, 0.3341791187130174790297318841),
      (10, 0.8192320648511571246570742613e-1), (11, -0.2235530786388629525884427845e-1))
_B3 = {0: 0.244094488188976377952755905512, 8: 0.733846688281611857341361741547,
       11: 0.220588235294117647058823529412e-1}  # the 3rd-order solution's weights
E3 = tuple((j, b - _B3.get(j, 0.0)) for j, b in WEIGHTS)
# Y13 - Y12 = h Σ_j (b_j - a_12,j) k_j (the stiffness estimate's denominator)
DSTIFF = tuple((j, dict(WEIGHTS).get(j, 0.0) - dict(ROWS[11]).get(j, 0.0)) for j in range(12)
               if j in dict(WEIGHTS) or j in dict(ROWS[11]))
TIME_ORDER = (1, 2, 3, 6, 4, 7, 5, 9, 8, 10, 11, 12)
"""The stages after the first (0-based; 12: the rate at the new point) in the order of
their nodes (c_6 = 1/4 < c_4 = 0.28 < c_7 = 4/13 < c_5 = 1/3, c_9 = 0.6 < c_8 = 0.651), the
order in which the switch test (:func:`._events.change`) reads their controls; the widest
gap between neighbours is 0.27 of the step (0.33 to 0.6)."""


def next_mode(mode: int, order8: bool, jump: bool, ok: bool, enorm: float, cut: bool) -> int:
    """The count of 5(4) steps a play takes before its next 8th-order one, after a trial.

    ``mode`` the count before the trial (0: the 8th-order step is taken where allowed),
    ``order8`` whether the trial was one, ``jump`` whether its stages jumped, ``ok``
    whether it passed the error test (``enorm``, in tolerances), ``cut`` whether the caps
    or the horizon cut it below the proposed length. An 8th-order trial that jumps: 1 (the
    same step as 5(4), which locates the switch); that fails: :data:`FALLBACK`; accepted,
    cut and within :data:`EASY_8`: 1. An accepted 5(4) step counts down, but not below 1 while it
    is cut or within :data:`EASY_5`. Plays start at 1 (the first steps are short: their
    length is the growth limit's). The rule of the three loops (the compiled loop has it
    inline).
    """
    if order8:
        if jump:
            return 1
        if not ok:
            return FALLBACK
        return 1 if cut and enorm <= EASY_8 else 0
    if jump or not ok or mode == 0:
        return mode
    return max(mode - 1, 1) if (cut or enorm <= EASY_5) else mode - 1


def next_modes(mode: np.ndarray, order8: np.ndarray, jump: np.ndarray, ok: np.ndarray,
               enorm: np.ndarray, cut: np.ndarray) -> np.ndarray:
    """:func:`next_mode` of trials (M,), the same rule (int64)."""
    five = np.where(jump | ~ok | (mode == 0), mode,
                    np.where(cut | (enorm <= EASY_5), np.maximum(mode - 1, 1), mode - 1))
    eight = np.where(jump, 1, np.where(~ok, FALLBACK, np.where(cut & (enorm <= EASY_8), 1, 0)))
    return np.where(order8, eight, five).astype(np.int64)


def combined_one(e5, e3, tol) -> list[float]:
    """Hairer's combined estimate (module docstring) for one step: e5 scaled so that its
    norm max |e_c| / tol_c is n5² / sqrt(n5² + 0.01 n3²) (e5 itself where both are 0)."""
    n5 = n3 = 0.0
    for c in range(5):
        q5 = abs(e5[c]) / tol[c]
        q3 = abs(e3[c]) / tol[c]
        if math.isnan(q5) or math.isnan(q3):  # (numpy's max: NaN if one is)
            return [math.nan] * 5
        n5 = max(n5, q5)
        n3 = max(n3, q3)
    den = math.sqrt(n5 * n5 + 0.01 * (n3 * n3))
    f = n5 / den if den > 0 else 1.0
    return [e * f for e in e5]


def combined(e5: np.ndarray, e3: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """:func:`combined_one` of steps (M, 5), ``tol`` (5,)."""
    n5 = np.max(np.abs(e5) / tol, axis=1)
    n3 = np.max(np.abs(e3) / tol, axis=1)
    den = np.sqrt(n5 * n5 + 0.01 * (n3 * n3))
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(den > 0, n5 / den, 1.0)
    f = np.where(np.isnan(n5) | np.isnan(n3), np.nan, f)
    return e5 * f[:, None]


def clear_of_escape_one(rd: float, speed: float, x0: float, y0: float, x1: float, y1: float,
                        h: float) -> bool:
    """Whether a step of length h (s) from reduced (x0, y0) to (x1, y1) stayed inside the
    circle: g0 + g1 > ``speed`` h + GAP_MARGIN r_d with g = r_d - |(x, y)|, ``speed`` =
    V_r + V_d (module docstring)."""
    g0 = rd - math.sqrt(x0 * x0 + y0 * y0)
    g1 = rd - math.sqrt(x1 * x1 + y1 * y1)
    return g0 + g1 > speed * h + GAP_MARGIN * rd


def clear_of_escape(game: Game, z0: np.ndarray, z1: np.ndarray, h: np.ndarray) -> np.ndarray:
    """:func:`clear_of_escape_one` of steps (M,) from z0 to z1 (M, 5): the same operations."""
    rd = game.detection_radius
    speed = game.evader_speed + game.pursuer_speed
    g0 = rd - np.sqrt(z0[:, 0] * z0[:, 0] + z0[:, 1] * z0[:, 1])
    g1 = rd - np.sqrt(z1[:, 0] * z1[:, 0] + z1[:, 1] * z1[:, 1])
    return g0 + g1 > speed * h + GAP_MARGIN * rd


def dop853_step_one(game: Game, controls_one, t: float, z, f0, h: float, t_cap: float, tol):
    """One DOP853 step of one play in floats (module docstring), from (t, z) with rate f0.

    ``controls_one(t, z) -> 4 floats``; stage times are kept below ``t_cap``; ``tol``
    (5,) the error's units (RTOL times the scale). Returns ``(z_new, err, controls,
    f_new, k)`` as lists: ``err`` the combined estimate (:func:`combined_one`) in the
    actual frame, ``controls`` the twelve stages' after the first in the order of their
    times (:data:`TIME_ORDER`, the last at z_new), ``k`` the thirteen stage rates in the
    frame turning at ω0 = :func:`._turning.frame_rate_one`.
    """
    w = frame_rate_one(z, f0)
    k = [list(f0) if w == 0.0 else [f0[0] - w * z[1], f0[1] + w * z[0], f0[2], f0[3], f0[4]]]
    cs = [None] * 13
    co, si = 1.0, 0.0
    zi = fi = z
    for i in range(1, 13):
        a0, a1, a2, a3, a4 = _combine(ROWS[i] if i < 12 else WEIGHTS, k)
        x, y = z[0] + h * a0, z[1] + h * a1
        if w != 0.0:
            if i < 12:  # stages 12 and 13 are both at c = 1
                phi = (NODES[i] * h) * w
                co, si = math.cos(phi), math.sin(phi)
            x, y = turn(co, si, x, y)
        zi = [x, y, z[2] + h * a2, z[3] + h * a3, z[4] + h * a4]
        ci = controls_one(min(t + NODES[i] * h, t_cap), zi)
        cs[i] = ci
        fi = rate_one(game, zi, ci)
        if w != 0.0:
            kx, ky = unturn(co, si, fi[0] - w * y, fi[1] + w * x)
            k.append([kx, ky, fi[2], fi[3], fi[4]])
        else:
            k.append(fi)
    e5 = [h * e for e in _combine(E5, k)]
    e3 = [h * e for e in _combine(E3, k)]
    if w != 0.0:
        e5[0], e5[1] = turn(co, si, e5[0], e5[1])
        e3[0], e3[1] = turn(co, si, e3[0], e3[1])
    return zi, combined_one(e5, e3, tol), [cs[i] for i in TIME_ORDER], fi, k


def dop853_step(game: Game, controls_at, t: np.ndarray, z: np.ndarray, f0: np.ndarray,
                h: np.ndarray, tol: np.ndarray, t_cap: np.ndarray | None = None,
                controls_one=None):
    """One DOP853 step of length h (M,) of plays from (t, z) (M, 5) with rates f0.

    :func:`dop853_step_one` on all of them at once, the same operations (one play:
    through it, on floats): ``controls_at(t (M,), z (M, 5)) -> (M, 4)``, or
    ``controls_one`` for one play. Returns (z_new (M, 5), err (M, 5), controls (12
    arrays (M, 4), in the order of the stages' times, the last at z_new), f_new (M, 5),
    k (M, 13, 5)).
    """
    if z.shape[0] == 1:
        cap = math.inf if t_cap is None else float(t_cap[0])
        return as_rows(dop853_step_one(game, one_play(controls_at, controls_one), float(t[0]),
                                       z[0].tolist(), f0[0].tolist(), float(h[0]), cap, tol))
    rot, wr, k0 = lawson_start(z, f0)
    k = [k0]
    cs = [None] * 13
    co = si = None
    for i in range(1, 13):
        acc = np.zeros(z.shape)
        for j, a in ROWS[i] if i < 12 else WEIGHTS:
            acc += a * k[j]
        zi = z + h[:, None] * acc
        # (stages 12 and 13 are both at c = 1: the same turn)
        cs[i], fi, ki, co, si = lawson_stage(game, controls_at, t, NODES[i], h, zi, rot, wr,
                                             co, si, i < 12, t_cap)
        k.append(ki)
    errs = []
    for pairs in (E5, E3):
        acc = np.zeros(z.shape)
        for j, a in pairs:
            acc += a * k[j]
        e = h[:, None] * acc
        if rot.size:
            e[rot, 0], e[rot, 1] = turn(co, si, e[rot, 0], e[rot, 1])
        errs.append(e)
    return (zi, combined(errs[0], errs[1], tol), [cs[i] for i in TIME_ORDER], fi,
            np.stack(k, axis=1))


def stiffness8(k: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """h |λ| (M,) seen by DOP853 steps from their stage rates k (M, 13, 5) (module
    docstring; :func:`._stiff.stiffness`'s norm). 0 where the two stages coincide."""
    num = np.sqrt(np.sum(((k[:, 12] - k[:, 11]) / scale) ** 2, axis=1))
    dy = np.zeros((k.shape[0], 5))
    for j, d in DSTIFF:
        dy += d * k[:, j]
    den = np.sqrt(np.sum((dy / scale) ** 2, axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / den, 0.0)


def stiffness8_one(k, scale) -> float:
    """:func:`stiffness8` for one step in floats (``scale`` a sequence of 5 floats)."""
    num = den = 0.0
    for c in range(5):
        dy = 0.0
        for j, d in DSTIFF:
            dy += d * k[j][c]
        s = scale[c]
        num += ((k[12][c] - k[11][c]) / s) ** 2
        den += (dy / s) ** 2
    return math.sqrt(num) / math.sqrt(den) if den > 0 else 0.0
