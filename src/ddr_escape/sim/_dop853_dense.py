"""The continuous extension of the 8th-order step (DOP853's dense output), for the escape.

Hairer's dense output of DOP853 (Hairer, Nørsett and Wanner I, Sec. II.6 and the code
DOP853, its coefficients from Dormand and Prince): three more evaluations of the
strategies (stages 14-16, at c = 0.1, 0.2, 7/9, from the step's thirteen stage rates) give
a polynomial of degree 7 in the fraction θ of the step, of order 7, that meets the step's
ends and their rates,

    p(θ) = p0 + θ (F0 + (1-θ) (F1 + θ (F2 + (1-θ) (F3 + θ (F4 + (1-θ) (F5 + θ F6)))))),

F0 = Δp, F1 = h k1 - Δp, F2 = 2 Δp - h (k1 + k13), F3..F6 = h Σ_j D_ij k_j (j = 1..16).
The engine computes it only for an accepted 8th-order step that might contain the escape
(:func:`._dop853.clear_of_escape` false), and takes it in the monomial form of every
extension of the engine, z0 + h Σ_{j=1..7} θ^j q_j (:func:`._continuous.dense_poly`,
:func:`._events.escape_in_step`), in the step's turning frame (Lawson's, as the step).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ._continuous import lawson_stage, rate_one
from ._dop853 import WEIGHTS, _combine
from ._turning import turn, unturn

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["EXTRA_NODES", "EXTRA_ROWS", "dense8", "dense8_one", "monomial"]

EXTRA_NODES = (0.1, 0.2, 7 / 9)
EXTRA_ROWS = (
    ((0, 5.61675022830479523392909219681e-2), (6, 2.53500210216624811088794765333e-1),
     (7, -2.46239037470802489917441475441e-1), (8, -1.24191423263816360469010140626e-1),
     (9, 1.5329179827876569731206322685e-1), (10, 8.20105229563468988491666602057e-3),
     (11, 7.56789766054569976138603589584e-3), (12, -8.298e-3)),
    ((0, 3.18346481635021405060768473261e-2), (5, 2.83009096723667755288322961402e-2),
     (6, 5.35419883074385676223797384372e-2), (7, -5.49237485713909884646569340306e-2),
     (10, -1.08347328697249322858509316994e-4), (11, 3.82571090835658412954920192323e-4),
     (12, -3.40465008687404560802977114492e-4), (13, 1.41312443674632500278074618366e-1)),
    ((0, -4.28896301583791923408573538692e-1), (5, -4.69762141536116384314449447206),
     (6, 7.68342119606259904184240953878), (7, 4.06898981839711007970213554331),
     (8, 3.56727187455281109270669543021e-1), (12, -1.39902416515901462129418009734e-3),
     (13, 2.9475147891527723389556272149), (14, -9.15095847217987001081870187138)),
)
D = (
    ((0, -0.84289382761090128651353491142e1), (5, 0.56671495351937776962531783590),
     (6, -0.30689499459498916912797304727e1), (7, 0.23846676565120698287728149680e1),
     (8, 0.21170345824450282767155149946e1), (9, -0.87139158377797299206789907490),
     (10, 0.22404374302607882758541771650e1), (11, 0.63157877876946881815570249290),
     (12, -0.88990336451333310820698117400e-1), (13, 0.18148505520854727256656404962e2),
     (14, -0.91946323924783554000451984436e1), (15, -0.44360363875948939664310572000e1)),
    ((0, 0.10427508642579134603413151009e2), (5, 0.24228349177525818288430175319e3),
     (6, 0.16520045171727028198505394887e3), (7, -0.37454675472269020279518312152e3),
     (8, -0.22113666853125306036270938578e2), (9, 0.77334326684722638389603898808e1),
     (10, -0.30674084731089398182061213626e2), (11, -0.93321305264302278729567221706e1),
     (12, 0.15697238121770843886131091075e2), (13, -0.31139403219565177677282850411e2),
     (14, -0.93529243588444783865713862664e1), (15, 0.35816841486394083752465898540e2)),
    ((0, 0.19985053242002433820987653617e2), (5, -0.38703730874935176555105901742e3),
     (6, -0.18917813819516756882830838328e3), (7, 0.52780815920542364900561016686e3),
     (8, -0.11573902539959630126141871134e2), (9, 0.68812326946963000169666922661e1),
     (10, -0.10006050966910838403183860980e1), (11, 0.77771377980534432092869265740),
     (12, -0.27782057523535084065932004339e1), (13, -0.60196695231264120758267380846e2),
     (14, 0.84320405506677161018159903784e2), (15, 0.11992291136182789328035130030e2)),
    ((0, -0.25693933462703749003312586129e2), (5, -0.15418974869023643374053993627e3),
     (6, -0.23152937917604549567536039109e3), (7, 0.35763911791061412378285349910e3),
     (8, 0.93405324183624310003907691704e2), (9, -0.37458323136451633156875139351e2),
     (10, 0.10409964950896230045147246184e3), (11, 0.29840293426660503123344363579e2),
     (12, -0.43533456590011143754432175058e2), (13, 0.96324553959188282948394950600e2),
     (14, -0.39177261675615439165231486172e2), (15, -0.14972683625798562581422125276e3)),
)


def _nested_to_monomial() -> np.ndarray:
    """M (7, 7): the monomial coefficients of θ^1..θ^7 of the nested form (module
    docstring) are M @ (F0..F6); small integers."""
    out = np.zeros((7, 7))
    for i in range(7):
        poly = np.zeros(8)  # coefficients of θ^0..θ^7, from the innermost term out
        poly[0] = 1.0  # F_i alone
        for level in range(i, -1, -1):  # multiply by θ (even levels) or 1 - θ (odd ones)
            if level % 2 == 0:
                poly = np.concatenate([[0.0], poly[:-1]])
            else:
                poly = poly - np.concatenate([[0.0], poly[:-1]])
        out[:, i] = poly[1:]
    return out


MONOMIAL = _nested_to_monomial()
"""The nested form's monomial coefficients (:func:`_nested_to_monomial`)."""


def monomial(g) -> list[list[float]]:
    """The coefficients q (7 rows of 5) of θ^1..θ^7 from G = F / h (7 rows of 5), in floats:
    q_j = Σ_i M[j, i] G_i over M's nonzero entries, in the order of i."""
    out = []
    for j in range(7):
        row = [0.0] * 5
        for i in range(7):
            m = MONOMIAL[j, i]
            if m != 0.0:
                for c in range(5):
                    row[c] += m * g[i][c]
        out.append(row)
    return out


def dense8_one(game: Game, controls_one, t: float, z, h: float, k, w: float,
               t_cap: float) -> list[list[float]]:
    """The extension's coefficients q (7 lists of 5) of one accepted 8th-order step from
    (t, z) of length h, its thirteen stage rates ``k`` in the frame turning at ``w``
    (:func:`._dop853.dop853_step_one`); three evaluations of ``controls_one``."""
    k = list(k)
    co, si = 1.0, 0.0
    for node, row in zip(EXTRA_NODES, EXTRA_ROWS, strict=True):
        a0, a1, a2, a3, a4 = _combine(row, k)
        x, y = z[0] + h * a0, z[1] + h * a1
        if w != 0.0:
            phi = (node * h) * w
            co, si = math.cos(phi), math.sin(phi)
            x, y = turn(co, si, x, y)
        zi = [x, y, z[2] + h * a2, z[3] + h * a3, z[4] + h * a4]
        fi = rate_one(game, zi, controls_one(min(t + node * h, t_cap), zi))
        if w != 0.0:
            kx, ky = unturn(co, si, fi[0] - w * y, fi[1] + w * x)
            fi = [kx, ky, fi[2], fi[3], fi[4]]
        k.append(fi)
    d = _combine(WEIGHTS, k)  # Δp / h
    g = [d, [k[0][c] - d[c] for c in range(5)],
         [2.0 * d[c] - (k[0][c] + k[12][c]) for c in range(5)]]
    g.extend(_combine(row, k) for row in D)
    return monomial(g)


def dense8(game: Game, controls_at, t: np.ndarray, z: np.ndarray, h: np.ndarray,
           k: np.ndarray, w: np.ndarray, t_cap: np.ndarray | None = None) -> np.ndarray:
    """:func:`dense8_one` of steps (M,): q (M, 7, 5), the same operations (one step:
    through it); ``controls_at(t (M,), z (M, 5)) -> (M, 4)``, ``k`` (M, 13, 5)."""
    if z.shape[0] == 1:
        def one(tt, zz):
            return tuple(controls_at(np.array([tt]), np.array([zz]))[0])

        cap = math.inf if t_cap is None else float(t_cap[0])
        return np.array([dense8_one(game, one, float(t[0]), z[0].tolist(), float(h[0]),
                                    k[0].tolist(), float(w[0]), cap)])
    ks = [k[:, j] for j in range(13)]
    rot = np.nonzero(w != 0.0)[0]
    wr = w[rot]
    for node, row in zip(EXTRA_NODES, EXTRA_ROWS, strict=True):
        acc = np.zeros(z.shape)
        for j, a in row:
            acc += a * ks[j]
        zi = z + h[:, None] * acc
        _, _, ki, _, _ = lawson_stage(game, controls_at, t, node, h, zi, rot, wr, None, None,
                                      True, t_cap)
        ks.append(ki)

    def comb(pairs):
        acc = np.zeros(z.shape)
        for j, a in pairs:
            acc += a * ks[j]
        return acc

    d = comb(WEIGHTS)
    g = [d, ks[0] - d, 2.0 * d - (ks[0] + ks[12])] + [comb(row) for row in D]
    q = np.zeros((z.shape[0], 7, 5))
    for j in range(7):
        for i in range(7):
            m = MONOMIAL[j, i]
            if m != 0.0:
                q[:, j] += m * g[i]
    return q
