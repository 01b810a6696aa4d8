"""Our own sine, cosine and arctangent, in plain float arithmetic (no libm call).

For the one-period reply's kernels (:mod:`._period_kernel`, :mod:`._period_rotation`,
:mod:`._period_batch`), which numba compiles and CPython runs with the same bits (plain
arithmetic and ``math.sqrt`` are correctly rounded in both). A call of libm's sin, cos, asin
or atan2 costs about what these do for one point, but it is a call: a loop that makes one
does not vectorise, and the batched rotation solve of the fused step
(:func:`ddr_escape.envs._period_batch.rotation_pass`) is such a loop.

* :func:`sincos_poly` (and :func:`sincos`): sin x and cos x together, one reduction by π/2
  (Cody and Waite's), within an ulp of libm's;
* :func:`atan_pos`, :func:`atan2_pos`, :func:`acos_poly`: the arctangent (a reduction by
  the tangents of multiples of π/12 and atan's Taylor series: within 2 ulps of libm's), the
  first quadrant's atan2 from it, and acos r on [0, 1]; without a branch, so that a loop
  over many points vectorises.
"""

from __future__ import annotations

import math

__all__ = ["SINCOS_LIMIT", "acos_poly", "atan2_pos", "atan_pos", "sincos", "sincos_poly"]

SINCOS_LIMIT = 1.0e5
"""|x| (rad) up to which :func:`sincos` reduces x by π/2 in plain arithmetic (the quotient
below 2^16, so that its products with the three parts of π/2 are exact); beyond it, libm."""
# Cody and Waite's reduction by π/2 with π/2 in three parts (its digits split here: the first
# two of 33 bits, so that their products with the quotient n, |n| < 2^16, are exact), then
# the Taylor polynomials of sin and cos on [-π/4, π/4] (the terms left out below 1e-19)
_INV_PIO2 = 0.6366197723675814  # 2/π
_PIO2_1 = 1.5707963267341256  # π/2 to 33 bits
_PIO2_2 = 6.077100506303966e-11  # the next 33 bits
_PIO2_3 = 2.0222662487959506e-21  # the rest, to double precision
_TO_INT = 6755399441055744.0  # 1.5 * 2**52: (x + _TO_INT) - _TO_INT rounds x to an integer
_SIN_R = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 9))  # r^3 .. r^17
_COS_R = tuple((-1.0) ** k / math.factorial(2 * k) for k in range(2, 10))  # r^4 .. r^18
# the arctangent: atan t = atan c + atan((t - c)/(1 + c t)) for the c = tan(jπ/12) (j = 0 ..
# 5, rounded) nearest t (cut at tan((2j - 1)π/24)), and atan t = π/2 + atan(-1/t) beyond
# tan(11π/24), so that the reduced argument is at most tan(π/24) = 0.1317 in magnitude; atan c
# of each rounded c in two parts (computed with mpmath at 200 bits), and atan's Taylor
# series there to the term u^17 (the first term left out, u^19/19, below 1e-17 of u)
_ATAN_C = (0.0, 0.2679491924311227, 0.5773502691896257, 1.0, 1.7320508075688772,
           3.732050807568877)
_ATAN_CUT = (0.13165249758739586, 0.41421356237309503, 0.7673269879789604,
             1.3032253728412058, 2.414213562373095, 7.59575411272515)
_ATAN_HI = (0.0, 0.2617993877991494, 0.5235987755982988, 0.7853981633974483,
            1.0471975511965976, 1.3089969389957472, 1.5707963267948966)
_ATAN_LO = (0.0, 1.8752499114174e-17, 3.2330503585443845e-17, 3.061616997868383e-17,
            8.974871772540495e-17, -2.9710150126899374e-17, 6.123233995736766e-17)
_ATAN_T = tuple((-1.0) ** k / (2 * k + 1) for k in range(1, 9))  # u^3 .. u^17, over u


def atan_pos(t: float) -> float:
    """atan t (rad) for t >= 0 or inf, without a branch (selects): within 2 ulps of libm's.

    The reduction of the module's constants (t' = (t - c)/(1 + c t) with |t'| <= 0.1317, or
    -1/t beyond tan(11π/24)), then atan t' = t' + t' z P(z), z = t'², P the Taylor series
    of (atan u - u)/u³ to z^7 (Horner), and atan c added in two parts, the small terms
    first."""
    cut = _ATAN_CUT
    j = ((t >= cut[0]) * 1 + (t >= cut[1]) * 1 + (t >= cut[2]) * 1 + (t >= cut[3]) * 1
         + (t >= cut[4]) * 1 + (t >= cut[5]) * 1)
    c = _ATAN_C
    cj = c[5] if j >= 5 else (c[4] if j == 4 else (c[3] if j == 3 else (
        c[2] if j == 2 else (c[1] if j == 1 else c[0]))))
    far = j == 6
    u = (-1.0 if far else t - cj) / (t if far else 1.0 + cj * t)  # (t / 1.0 is t)
    z = u * u
    k = _ATAN_T
    p = k[0] + z * (k[1] + z * (k[2] + z * (k[3] + z * (k[4] + z * (k[5] + z * (
        k[6] + z * k[7]))))))
    h = _ATAN_HI
    lo = _ATAN_LO
    hi = h[6] if far else (h[5] if j == 5 else (h[4] if j == 4 else (h[3] if j == 3 else (
        h[2] if j == 2 else (h[1] if j == 1 else h[0])))))
    low = lo[6] if far else (lo[5] if j == 5 else (lo[4] if j == 4 else (
        lo[3] if j == 3 else (lo[2] if j == 2 else (lo[1] if j == 1 else lo[0])))))
    return hi + (u + (u * z * p + low))


def atan2_pos(y: float, x: float) -> float:
    """atan2(y, x) (rad, in [0, π/2]) for y >= 0, x >= 0 finite, not both 0: atan of y/x
    (:func:`atan_pos`; inf where x is 0)."""
    return atan_pos(y / x if x > 0.0 else math.inf)


def acos_poly(r: float) -> float:
    """acos r (rad) for r in [0, 1]: atan2(√((1 − r)(1 + r)), r)."""
    return atan2_pos(math.sqrt((1.0 - r) * (1.0 + r)), r)


def sincos_poly(x: float):
    """(sin x, cos x) of x (rad), |x| <= ``SINCOS_LIMIT``, without a branch (selects).

    x = n π/2 + r with n the nearest integer to 2x/π and r in [-π/4, π/4] to about 2^-100
    relative: x - n P1 is exact (n P1 is, and the two are within a factor 2: Sterbenz's
    lemma), n P2 is exact, and the rounding of their difference is kept as a tail t with the
    third part n P3 (Dekker's two-sum). Then sin r and cos r by their Taylor polynomials in
    z = r² (Horner), the tail by its first-order term, the leading 1 of cos r added last with
    the rounding of 1 - z/2 kept; and the quadrant of n picks ±sin, ±cos. Within an ulp of
    libm's (random x up to the limit, and next to the multiples of π/2:
    tests/envs/test_period_reply.py). Plain float arithmetic, so CPython and the compiled
    code give the same bits."""
    n = (x * _INV_PIO2 + _TO_INT) - _TO_INT  # the nearest integer to 2x/π
    a = x - n * _PIO2_1  # exact
    b = n * _PIO2_2  # exact
    hi = a - b
    tail = ((a - hi) - b) - n * _PIO2_3  # a - b's rounding, and the third part
    r = hi + tail
    t = (hi - r) + tail  # r + t = the reduced argument
    z = r * r
    ks = _SIN_R
    ps = ks[0] + z * (ks[1] + z * (ks[2] + z * (ks[3] + z * (ks[4] + z * (ks[5] + z * (
        ks[6] + z * ks[7]))))))
    s = r + (r * z * ps + t * (1.0 - 0.5 * z))  # sin(r + t) = sin r + t cos r
    kc = _COS_R
    pc = kc[0] + z * (kc[1] + z * (kc[2] + z * (kc[3] + z * (kc[4] + z * (kc[5] + z * (
        kc[6] + z * kc[7]))))))
    half = 0.5 * z
    w = 1.0 - half
    c = w + (((1.0 - w) - half) + (z * z * pc - r * t))  # cos(r + t) = cos r - t sin r
    q = n - 4.0 * ((n * 0.25 + _TO_INT) - _TO_INT)  # n mod 4, in -2 .. 2 (-1 is 3)
    odd = (q == 1.0) | (q == -1.0)
    sv = c if odd else s
    cv = s if odd else c
    return (-sv if (q > 1.5) | (q < -0.5) else sv), (-cv if (q > 0.5) | (q < -1.5) else cv)


def sincos(x: float):
    """(sin x, cos x) of x (rad): :func:`sincos_poly` where it holds, else libm's."""
    if abs(x) <= SINCOS_LIMIT:
        return sincos_poly(x)
    return math.sin(x), math.cos(x)
