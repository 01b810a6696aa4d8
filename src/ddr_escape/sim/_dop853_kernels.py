"""The compiled twin of the 8th-order step's continuous extension (the ``fast`` extra).

:func:`extension8` is :func:`._dop853_dense.dense8_one` in plain floats for numba, called by
the compiled loop (:func:`._flow_kernels.advance`) for an accepted 8th-order step that
might contain the escape: its three more stages and the coefficients of the degree-7
polynomial, in the order of operations of the numpy original, which stays the reference
(tests/sim/test_flow_kernels.py). The step itself is in the loop (as the Dormand-Prince
5(4) step is).
"""

from __future__ import annotations

import math

import numpy as np

from ._dop853 import WEIGHTS
from ._dop853_dense import EXTRA_NODES, EXTRA_ROWS, MONOMIAL, D
from ._step_kernels import evaluate_values
from ._turning import turn, unturn

__all__ = ["extension8"]

_ROWS = np.zeros((3, 16))
for _i, _row in enumerate(EXTRA_ROWS):
    for _j, _a in _row:
        _ROWS[_i, _j] = _a
_NODES = np.array(EXTRA_NODES)
_B = np.zeros(16)
for _j, _a in WEIGHTS:
    _B[_j] = _a
_D = np.zeros((4, 16))
for _i, _row in enumerate(D):
    for _j, _a in _row:
        _D[_i, _j] = _a
_MONO = np.array(MONOMIAL)


def extension8(surf: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, z0,
               h: float, w0: float, k, g, q, zi, cp) -> None:
    """The extension's coefficients into ``q`` (7, 5) of an 8th-order step from z0 (5,) of
    length h (s) in the frame turning at ``w0``: ``k`` (16, 5) its stage rates (the first
    13 given, rows 13-15 filled here: three evaluations of the pair's controls, Filippov's
    on surface ``surf`` of a sliding play, off any surface for surf < 0; their weights are not
    kept: the play's is that of the step's end); ``g`` (7, 5), ``zi`` (5,), ``cp`` (4,)
    work rows."""
    for s in range(3):
        for c in range(5):
            acc = 0.0
            for j in range(13 + s):
                a = _ROWS[s, j]
                if a != 0.0:
                    acc += a * k[j, c]
            zi[c] = z0[c] + h * acc
        co = 1.0
        si = 0.0
        if w0 != 0.0:
            phi = (_NODES[s] * h) * w0
            co = math.cos(phi)
            si = math.sin(phi)
            zi[0], zi[1] = turn(co, si, zi[0], zi[1])
        i = 13 + s
        (_, cp[0], cp[1], cp[2], cp[3], k[i, 0], k[i, 1], k[i, 2], k[i, 3],
         k[i, 4], _, _) = evaluate_values(surf, ev, pe, pu, pp, table, scode, sparam, b, eps,
                                          zi[0], zi[1], zi[2], zi[3], zi[4])
        if w0 != 0.0:
            k[i, 0], k[i, 1] = unturn(co, si, k[i, 0] - w0 * zi[1], k[i, 1] + w0 * zi[0])
    for c in range(5):
        d = 0.0
        for j in range(12):
            if _B[j] != 0.0:
                d += _B[j] * k[j, c]
        g[0, c] = d
        g[1, c] = k[0, c] - d
        g[2, c] = 2.0 * d - (k[0, c] + k[12, c])
        for i in range(4):
            acc = 0.0
            for j in range(16):
                if _D[i, j] != 0.0:
                    acc += _D[i, j] * k[j, c]
            g[3 + i, c] = acc
    for j in range(7):
        for c in range(5):
            acc = 0.0
            for i in range(7):
                m = _MONO[j, i]
                if m != 0.0:
                    acc += m * g[i, c]
            q[j, c] = acc
