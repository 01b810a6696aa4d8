"""Certified isolation of every root of a smooth function on an interval, vectorised.

:func:`isolate_roots` serves the exact optimisation of the upper bound's turn
(:mod:`._turn`, docs/multi.md "How the bound is optimised"). For each of many
problems it takes F and F' at any points and three bounds over the interval:
M0 and M1 for F and F' evaluated with every term's absolute value, and
M2 >= |F''|. On a cell of centre c and half-width h, Taylor's theorem gives

* no root if |F(c)| > (|F'(c)| + ε₁) h + M2 h² / 2 + ε₀;
* F strictly monotone (one root or none, decided by the signs at the ends) if
  |F'(c)| > M2 h + ε₁;

otherwise the cell is halved. ε₀ = 64 ε M0 and ε₁ = 64 ε M1 bound the rounding
errors (the a-priori bound of Higham, *Accuracy and Stability of Numerical
Algorithms*, §3.1); a cell they leave undecided is tested again with the same bound
at its centre (``fn_abs``), and a problem stops halving at ``policy.MAX_ROOT_CELLS``
cells (the work limit). Each bracket is then solved to a 16-ulp bracket by
safeguarded Newton (``_solve``).
"""

from __future__ import annotations

import numpy as np

from ..model._policy import MAX_ROOT_CELLS, ROOT_BLOCK

__all__ = ["CELLS", "MAX_DEPTH", "NEWTON_STEPS", "isolate_roots"]

CELLS = 16
"""Initial cells of the interval."""
MAX_DEPTH = 36
"""Halvings before a cell is given up as undecided (then its ends and centre are candidates)."""

_EPS = np.finfo(float).eps
_ROUND = 64 * _EPS  # a-priori rounding bound, relative to the absolute-value evaluation
NEWTON_STEPS = 120
"""At most this many safeguarded Newton / Illinois steps per root."""


def isolate_roots(fn, majorants, lo, hi, cells: int = CELLS, keep=None, fn_abs=None):
    """Every root of F on [lo, hi], bracketed and solved to rounding (vectorised).

    Parameters
    ----------
    fn : callable
        ``fn(rows, m)`` -> (F, F') at m for the problems ``rows`` (int array); if it has
        an attribute ``newton(rows, a, b, fa, fb)``, that solves the brackets (the same
        steps as ``_solve``, compiled).
    majorants : tuple of ndarray, shape (R,) each
        (M0, M1, M2): bounds over [lo, hi] of F and F' evaluated with every term's
        absolute value (their rounding errors are at most 64 ε M0 and 64 ε M1) and
        of |F''|, for each of the R problems.
    lo, hi : float
        The interval (the same for every problem).
    cells : int
        Initial cells.
    keep : ndarray of bool, shape (R * cells,), optional
        False for the initial cells in which no root can matter (the caller's
        certified pruning); they are dropped.
    fn_abs : callable, optional
        ``fn_abs(rows, m)`` -> (|F|_abs, |F'|_abs) at m: F and F' evaluated with
        every term's absolute value. A cell that the bounds ε₀, ε₁ of the whole
        interval leave undecided is tested again with the local bounds
        64 ε |F(c)|_abs and 64 ε |F'(c)|_abs. Near a multiple root where the
        terms themselves vanish (two identical regions placed symmetrically: a
        triple root of Res at m = 0) the global bounds leave a zone of width
        about (ε₀ / |F'''|)^(1/3) undecided, and its cells doubled at every depth.

    Returns
    -------
    roots_row, roots : ndarray
        Problem index and abscissa of every root found (a root at a cell end may
        appear twice).
    undecided_row, undecided_lo, undecided_hi : ndarray
        Cells still undecided after ``MAX_DEPTH`` halvings, or when their problem
        would have more than :data:`~ddr_escape.model._policy.MAX_ROOT_CELLS` live
        cells (their ends and centre are the caller's candidates).
    """
    m0, m1, m2 = majorants
    R = m2.shape[0]
    edges = np.linspace(lo, hi, cells + 1)
    rows = np.repeat(np.arange(R), cells)
    a = np.tile(edges[:-1], R)
    b = np.tile(edges[1:], R)
    out_row, out_a, out_b, out_fa, out_fb = [], [], [], [], []
    exact_row, exact_x = [], []
    und_row, und_a, und_b = [], [], []
    if keep is not None:
        rows, a, b = rows[keep], a[keep], b[keep]
    for depth in range(MAX_DEPTH + 1):
        if rows.size == 0:
            break
        c = 0.5 * (a + b)
        h = 0.5 * (b - a)
        F, F1 = _blocked(fn, rows, c)
        M, errF, errF1 = m2[rows], _ROUND * m0[rows], _ROUND * m1[rows]
        err_end = errF
        aF1 = np.abs(F1)
        excluded = np.abs(F) > (aF1 + errF1) * h + 0.5 * M * h * h + errF
        monotone = ~excluded & (aF1 > M * h + errF1)
        if fn_abs is not None:
            # the local rounding bounds can only decide a cell that exact arithmetic would
            again = ~excluded & ~monotone
            again &= (np.abs(F) > aF1 * h + 0.5 * M * h * h) | (aF1 > M * h)
            again = np.nonzero(again)[0]
            if again.size:
                Fa, F1a = _blocked(fn_abs, rows[again], c[again])
                e0, e1, hh, mm = _ROUND * Fa, _ROUND * F1a, h[again], M[again]
                ex = np.abs(F[again]) > (aF1[again] + e1) * hh + 0.5 * mm * hh * hh + e0
                excluded[again] = ex
                monotone[again] = ~ex & (aF1[again] > mm * hh + e1)
                errF = errF.copy()
                errF[again] = e0
        if monotone.any():
            r, ma, mb = rows[monotone], a[monotone], b[monotone]
            fab = _blocked(fn, np.repeat(r, 2), _interleave(ma, mb))[0]
            fa, fb = fab[0::2], fab[1::2]
            err = err_end[monotone]
            at_a, at_b = np.abs(fa) <= err, np.abs(fb) <= err
            inside = np.sign(fa) * np.sign(fb) < 0  # and an end within rounding of 0 is kept too
            out_row.append(r[inside])
            out_a.append(ma[inside])
            out_b.append(mb[inside])
            out_fa.append(fa[inside])
            out_fb.append(fb[inside])
            exact_row += [r[at_a], r[at_b]]
            exact_x += [ma[at_a], mb[at_b]]
        split = ~excluded & ~monotone
        if depth == MAX_DEPTH:
            stop = split
        elif np.count_nonzero(split) > MAX_ROOT_CELLS // 2:
            # the work limit: a problem with too many live cells stops here
            live = np.bincount(rows[split], minlength=R)
            stop = split & (live[rows] > MAX_ROOT_CELLS // 2)
        else:
            stop = np.zeros_like(split)  # too few cells in all to reach the limit
        if stop.any():
            und_row.append(rows[stop])
            und_a.append(a[stop])
            und_b.append(b[stop])
            split &= ~stop
        if depth == MAX_DEPTH:
            break
        # halves side by side: the rows stay sorted, and the gathers of the problems'
        # coefficients in ``fn`` run through memory in order (several times faster)
        rows = np.repeat(rows[split], 2)
        cs = c[split]
        a = _interleave(a[split], cs)
        b = _interleave(cs, b[split])
    cat = np.concatenate
    br, ba, bb, bfa, bfb = (
        cat(v) if v else np.zeros(0) for v in (out_row, out_a, out_b, out_fa, out_fb))
    br = br.astype(np.intp)
    order = np.argsort(br, kind="stable")  # sorted rows: ordered gathers (see above)
    br, ba, bb, bfa, bfb = br[order], ba[order], bb[order], bfa[order], bfb[order]
    x = _solve(fn, br, ba, bb, bfa, bfb)
    roots_row = cat([br] + exact_row).astype(np.intp) if exact_row else br
    roots = cat([x] + exact_x) if exact_x else x
    if und_row:
        return roots_row, roots, cat(und_row).astype(np.intp), cat(und_a), cat(und_b)
    empty = np.zeros(0)
    return roots_row, roots, empty.astype(np.intp), empty, empty


def _interleave(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x[0], y[0], x[1], y[1], ...: two arrays of one size side by side."""
    out = np.empty(2 * x.size)
    out[0::2] = x
    out[1::2] = y
    return out


def _blocked(fn, rows, m):
    """``fn(rows, m)`` in blocks of at most ROOT_BLOCK rows (bounds the temporaries)."""
    if rows.size <= ROOT_BLOCK:
        return fn(rows, m)
    parts = [fn(rows[i : i + ROOT_BLOCK], m[i : i + ROOT_BLOCK])
             for i in range(0, rows.size, ROOT_BLOCK)]
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(len(parts[0])))


def _solve(fn, rows, a, b, fa, fb):
    """Safeguarded Newton on brackets [a, b] with a sign change (F(a) = fa, F(b) = fb).

    Newton steps while they stay inside the bracket, Illinois (regula falsi with
    the stale end's value halved) otherwise; each evaluation's sign moves one end,
    and a converged Newton step is pushed 4 ulp past the root so that the other
    end follows. It stops where F is exactly 0 or the bracket is 16 ulp wide: the
    root to rounding.
    """
    newton = getattr(fn, "newton", None)
    if newton is not None:  # the same steps, compiled (multi._kernels.newton_many)
        return newton(rows, a, b, fa, fb)
    x = 0.5 * (a + b)
    active = np.arange(rows.size)
    for _ in range(NEWTON_STEPS):
        if active.size == 0:
            break
        xa, aa, ba, fa_, fb_ = x[active], a[active], b[active], fa[active], fb[active]
        F, F1 = _blocked(fn, rows[active], xa)
        left = np.sign(F) == np.sign(fa_)  # the root lies right of xa
        # Illinois: the end that stays keeps half its value
        fa_, fb_ = np.where(left, F, 0.5 * fa_), np.where(left, 0.5 * fb_, F)
        aa, ba = np.where(left, xa, aa), np.where(left, ba, xa)
        ulp = _EPS * np.maximum(np.maximum(np.abs(aa), np.abs(ba)), 1e-300)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = xa - F / F1
            falsi = (aa * fb_ - ba * fa_) / (fb_ - fa_)
        # a converged step is pushed 4 ulp past the root, so that the bracket closes
        push = np.abs(step - xa) < 4 * ulp
        step = np.where(push, xa + np.where(step >= xa, 4.0, -4.0) * ulp, step)
        mid = 0.5 * (aa + ba)
        falsi = np.where(np.isfinite(falsi) & (falsi > aa) & (falsi < ba), falsi, mid)
        new = np.where(np.isfinite(step) & (step > aa) & (step < ba), step, falsi)
        done = (F == 0) | ((ba - aa) <= 16 * ulp)
        x[active] = np.where(F == 0, xa, np.where(done, mid, new))
        a[active], b[active], fa[active], fb[active] = aa, ba, fa_, fb_
        active = active[~done]
    return x
